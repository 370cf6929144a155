//! The interactive 3-D view of `report.html`: the actuated shape on a 2-D canvas, faces
//! painted back to front (painter's algorithm) and coloured by a chosen energy density, the
//! flat ribbon behind it as a pale ghost; drag to turn, wheel or pinch to zoom.
//!
//! A canvas 2-D painter of our own rather than WebGL or a bundled three.js: it draws the same
//! in every browser with no GPU, driver or flag (headless Chromium included), needs no
//! licence notice, and the whole viewer is a few kilobytes of script where three.js would add
//! over half a megabyte to every report. The mesh travels as base64 little-endian float32 /
//! uint32 arrays and the face colours are computed here with the report's colour map, so the
//! page and `shape.svg` agree colour for colour.

use super::html::escape;
use super::number::num;
use super::shape::{colour_map, colour_top};

/// Plain words and units of the two energy densities (eq. energy: the energy per unit area
/// is `Y t / 8(1 - nu^2)` times `E_S + t^2/3 E_B`).
pub const BENDING_LABEL: &str =
    "bending energy per unit area, in units of Y t / 8(1 - nu^2) (eq. energy)";
/// See [`BENDING_LABEL`].
pub const STRETCHING_LABEL: &str =
    "stretching energy per unit area, in units of Y t / 8(1 - nu^2) (eq. energy)";

/// The viewer's script, included once per page.
pub(crate) const SCRIPT: &str = include_str!("view3d.js");

/// A scalar per face that the view can be coloured by.
pub struct Field<'a> {
    /// What it is and its unit, in plain words.
    pub label: &'a str,
    /// One value per face.
    pub face_value: &'a [f64],
}

/// What one 3-D view shows.
pub struct View<'a> {
    /// Actuated vertex positions (mm).
    pub positions_mm: &'a [[f64; 3]],
    /// The same vertices in the flat ribbon (mm), drawn as the ghost.
    pub flat_mm: &'a [[f64; 3]],
    /// Triangles as vertex indices.
    pub faces: &'a [[usize; 3]],
    /// The fields offered, the first shown.
    pub fields: &'a [Field<'a>],
}

/// `from` moved rigidly onto `to` in the least-squares sense (Kabsch: the rotation from the
/// SVD of the cross-covariance, a reflection excluded), so the ghost lies where the shape is
/// and the difference between the two is the deformation alone.
pub fn rigid_fit(from: &[[f64; 3]], to: &[[f64; 3]]) -> Vec<[f64; 3]> {
    use nalgebra::{Matrix3, Vector3};
    let n = from.len().min(to.len()).max(1) as f64;
    let centre = |p: &[[f64; 3]]| {
        p.iter()
            .fold(Vector3::zeros(), |a, q| a + Vector3::from(*q))
            / n
    };
    let (cf, ct) = (centre(from), centre(to));
    let mut h = Matrix3::zeros();
    for (a, b) in from.iter().zip(to) {
        h += (Vector3::from(*a) - cf) * (Vector3::from(*b) - ct).transpose();
    }
    let svd = h.svd(true, true);
    let rotation = match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => {
            let v = v_t.transpose();
            let d = (v * u.transpose()).determinant().signum();
            v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose()
        }
        _ => Matrix3::identity(),
    };
    let ok = rotation.iter().all(|x| x.is_finite());
    from.iter()
        .map(|p| {
            let q = if ok {
                rotation * (Vector3::from(*p) - cf) + ct
            } else {
                Vector3::from(*p)
            };
            [q[0], q[1], q[2]]
        })
        .collect()
}

/// Standard base64 (RFC 4648, with padding).
pub(crate) fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= c.len() {
                out.push(ABC[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn f32s(points: &[[f64; 3]]) -> String {
    let bytes: Vec<u8> = points
        .iter()
        .flatten()
        .flat_map(|&c| (if c.is_finite() { c as f32 } else { 0.0 }).to_le_bytes())
        .collect();
    base64(&bytes)
}

/// Face colours as RGB bytes, the colour map scaled to the 98th percentile (as `shape.svg`).
fn colours(values: &[f64]) -> (String, f64) {
    let top = colour_top(values);
    let bytes: Vec<u8> = values
        .iter()
        .flat_map(|&v| colour_map(v / top).map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8))
        .collect();
    (base64(&bytes), top)
}

/// The colour map as a CSS gradient, for the view's colour bar.
fn gradient() -> String {
    let stops: Vec<String> = (0..=8)
        .map(|i| {
            let c = colour_map(i as f64 / 8.0).map(|c| (c * 255.0).round() as u8);
            format!("rgb({},{},{})", c[0], c[1], c[2])
        })
        .collect();
    format!("linear-gradient(to right,{})", stops.join(","))
}

/// The view's HTML: a canvas with id `shape3d-canvas-<n>`, its controls, and the mesh as JSON.
pub fn html(v: &View, n: usize) -> String {
    let faces: Vec<u8> = v
        .faces
        .iter()
        .flatten()
        .flat_map(|&k| (k as u32).to_le_bytes())
        .collect();
    let mut fields = Vec::new();
    let mut options = String::new();
    for (i, f) in v.fields.iter().enumerate() {
        let (c, top) = colours(f.face_value);
        fields.push(serde_json::json!({"colours": c, "top": num(top, 3), "label": f.label}));
        options.push_str(&format!(
            "<option value=\"{i}\">{}</option>",
            escape(f.label)
        ));
    }
    let data = serde_json::json!({
        "positions": f32s(v.positions_mm),
        "flat": f32s(v.flat_mm),
        "faces": base64(&faces),
        "fields": fields,
    });
    // `</` cannot occur in base64 or in the labels' JSON escapes, but is escaped anyway so
    // the script element always closes where it should.
    let data = data.to_string().replace("</", "<\\/");
    format!(
        "<div class=\"view3d\" id=\"shape3d-{n}\">\n\
         <canvas id=\"shape3d-canvas-{n}\" width=\"720\" height=\"480\" \
         aria-label=\"actuated shape, interactive 3-D view\"></canvas>\n\
         <div class=\"ctl\"><label>colour: <select>{options}</select></label> \
         <label><input type=\"checkbox\" checked> flat ribbon (grey ghost)</label> \
         <button type=\"button\">reset view</button> \
         <span class=\"hint\">drag to turn, wheel or pinch to zoom</span></div>\n\
         <div class=\"bar\" style=\"background:{}\"></div>\n\
         <div class=\"barlabel\"><span>0</span><span class=\"top\"></span></div>\n\
         <div class=\"fieldname\"></div>\n\
         <script type=\"application/json\">{data}</script>\n</div>\n",
        gradient()
    )
}
