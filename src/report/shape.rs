//! The actuated shape in three views (from above, oblique, and from the side or, given the
//! reference geometry, the cross-section at mid-length), faces flat-shaded and coloured by
//! bending-energy density, with a colour bar and a scale bar in mm. Painter's algorithm per
//! view (faces sorted back to front), so any SVG viewer shows it right.

use crate::numeric::{cross3 as cross, sub3 as sub};
use svg::node::element::{Group, Line, Polygon, Rectangle, Text};
use svg::Document;

/// A triangle mesh with one scalar per face.
pub struct ShapeView<'a> {
    /// Vertex positions.
    pub positions_mm: &'a [[f64; 3]],
    /// Triangles as vertex indices.
    pub faces: &'a [[usize; 3]],
    /// The value each face is coloured by.
    pub face_value: &'a [f64],
    /// What the value is, for the colour bar.
    pub value_label: &'a str,
}

/// Viridis-like colour map on [0, 1].
pub(crate) fn colour_map(t: f64) -> [f64; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [0.267, 0.005, 0.329],
        [0.231, 0.322, 0.545],
        [0.129, 0.569, 0.549],
        [0.369, 0.788, 0.384],
        [0.993, 0.906, 0.144],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [
        a[0] + f * (b[0] - a[0]),
        a[1] + f * (b[1] - a[1]),
        a[2] + f * (b[2] - a[2]),
    ]
}

fn hex(c: [f64; 3]) -> String {
    let q = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", q(c[0]), q(c[1]), q(c[2]))
}

/// Panel side and padding of the figure, in px.
pub(crate) const PANEL: f64 = 300.0;
pub(crate) const PAD: f64 = 20.0;
/// Top of the panels, below the title.
pub(crate) const PANEL_TOP: f64 = 40.0;

/// What the reference geometry adds to the views: with it the first panel draws the midline
/// over the flat ribbon's (so the overcurvature shows) and the third is the cross-section.
pub struct Reference<'a> {
    /// (u, s) of each vertex: across the width (mm) and along the ribbon.
    pub coords: &'a [[f64; 2]],
    /// The flat ribbon's position of each vertex (mm).
    pub flat_mm: &'a [[f64; 3]],
}

/// A projection: a point to (horizontal, vertical, depth towards the eye), all in mm.
type Projection = Box<dyn Fn([f64; 3]) -> [f64; 3]>;

/// The oblique view: turned by `yaw` about z, then tilted by `pitch` towards the eye.
fn oblique(yaw: f64, pitch: f64) -> Projection {
    let (cy, sy, cp, sp) = (yaw.cos(), yaw.sin(), pitch.cos(), pitch.sin());
    Box::new(move |p: [f64; 3]| {
        let (x1, y1) = (cy * p[0] - sy * p[1], sy * p[0] + cy * p[1]);
        [x1, cp * y1 - sp * p[2], sp * y1 + cp * p[2]]
    })
}

fn axes(h: usize, v: usize, d: usize) -> Projection {
    Box::new(move |p: [f64; 3]| [p[h], p[v], p[d]])
}

/// Render three views: from above, oblique and from the side. Colours are scaled to the
/// 98th percentile of the face values so that one corner does not wash out the rest.
pub fn shape_svg(v: &ShapeView, title: &str) -> String {
    shape_svg_with(v, None, title)
}

/// [`shape_svg`]; with a [`Reference`] the view from above carries the midline over the flat
/// ribbon's and the side view gives way to the cross-section at mid-length.
pub fn shape_svg_with(v: &ShapeView, reference: Option<&Reference>, title: &str) -> String {
    let (width, height) = (3.0 * PANEL + 4.0 * PAD, PANEL + 150.0);
    let vmax = colour_top(v.face_value);
    let third = if reference.is_some() {
        None
    } else {
        Some((axes(1, 2, 0), "from the side (y-z)"))
    };
    let mut views: Vec<(Projection, &str)> = vec![
        (axes(0, 1, 2), "from above (x-y)"),
        (oblique(-0.6, 1.0), "oblique"),
    ];
    views.extend(third);
    // One scale for every face view, so the scale bar holds for all of them.
    let extent = views
        .iter()
        .map(|(f, _)| {
            let (lo, hi) = bounds(&v.positions_mm.iter().map(|&p| f(p)).collect::<Vec<_>>());
            (hi[0] - lo[0]).max(hi[1] - lo[1])
        })
        .fold(1e-9, f64::max);
    let scale = (PANEL - 20.0) / extent;
    let mut doc = Document::new()
        .set("xmlns", "http://www.w3.org/2000/svg")
        .set("width", width)
        .set("height", height)
        .set("viewBox", (0, 0, width as i64, height as i64))
        .add(
            Rectangle::new()
                .set("width", "100%")
                .set("height", "100%")
                .set("fill", "white"),
        )
        .add(
            Text::new(title)
                .set("x", PAD)
                .set("y", 22)
                .set("font-family", "sans-serif")
                .set("font-size", 15)
                .set("font-weight", "bold"),
        );
    for vi in 0..3 {
        let ox = PAD + vi as f64 * (PANEL + PAD);
        doc = doc.add(
            Rectangle::new()
                .set("x", ox)
                .set("y", PANEL_TOP)
                .set("width", PANEL)
                .set("height", PANEL)
                .set("fill", "#f7f7f7")
                .set("stroke", "#999"),
        );
        let (g, name) = match (views.get(vi), reference) {
            (Some((f, name)), _) => {
                let panel = Panel::new(v.positions_mm, f.as_ref(), ox, scale);
                let mut g = view_faces(v, &panel, vmax);
                if let (0, Some(r)) = (vi, reference) {
                    g = g.add(super::shape_lines::midlines(r, v.positions_mm, &panel));
                }
                let name = match (vi, reference) {
                    (0, Some(_)) => "from above; midline (black), flat ribbon's (dashed)",
                    _ => name,
                };
                (g, name.to_string())
            }
            (None, Some(r)) => super::shape_lines::cross_section(r, v.positions_mm, ox),
            (None, None) => (Group::new(), String::new()),
        };
        doc = doc.add(g).add(
            Text::new(name)
                .set("x", ox + 6.0)
                .set("y", PANEL_TOP + 16.0)
                .set("font-family", "sans-serif")
                .set("font-size", 12),
        );
    }
    let y0 = PANEL_TOP + PANEL + 30.0;
    let doc = scale_bar(doc, scale, y0);
    colour_bar(doc, vmax, v.value_label, y0).to_string()
}

/// One panel's mapping from mm to px: a projection, centred in the panel at a given scale.
pub(crate) struct Panel<'a> {
    project: &'a dyn Fn([f64; 3]) -> [f64; 3],
    centre: [f64; 2],
    ox: f64,
    scale: f64,
}

impl<'a> Panel<'a> {
    fn new(
        positions: &[[f64; 3]],
        project: &'a dyn Fn([f64; 3]) -> [f64; 3],
        ox: f64,
        scale: f64,
    ) -> Self {
        let (lo, hi) = bounds(&positions.iter().map(|&p| project(p)).collect::<Vec<_>>());
        Panel {
            project,
            centre: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])],
            ox,
            scale,
        }
    }

    /// A point's pixel position and its depth towards the eye.
    pub(crate) fn px(&self, p: [f64; 3]) -> (f64, f64, f64) {
        let q = (self.project)(p);
        (
            self.ox + PANEL / 2.0 + (q[0] - self.centre[0]) * self.scale,
            PANEL_TOP + PANEL / 2.0 - (q[1] - self.centre[1]) * self.scale,
            q[2],
        )
    }
}

/// Per-axis minimum and maximum of the positions.
pub(crate) fn bounds(positions: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// The value at the top of the colour map: the 98th percentile of the finite values.
pub(crate) fn colour_top(values: &[f64]) -> f64 {
    let mut vals: Vec<f64> = values.iter().cloned().filter(|x| x.is_finite()).collect();
    vals.sort_by(|a, b| a.total_cmp(b));
    if vals.is_empty() {
        1.0
    } else {
        vals[((vals.len() - 1) as f64 * 0.98) as usize].max(1e-300)
    }
}

/// One view's faces, painted back to front and shaded by how squarely they face the eye.
fn view_faces(v: &ShapeView, panel: &Panel, vmax: f64) -> Group {
    let projected: Vec<(f64, f64, f64)> = v.positions_mm.iter().map(|&p| panel.px(p)).collect();
    let mut order: Vec<(f64, usize)> = v
        .faces
        .iter()
        .enumerate()
        .map(|(i, f)| (f.iter().map(|&k| projected[k].2).sum::<f64>() / 3.0, i))
        .collect();
    // Back to front: smaller depth first (the viewer sits at +depth). Ties by index.
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut g = Group::new()
        .set("stroke-width", 0.2)
        .set("stroke-linejoin", "round");
    for (_, i) in order {
        let f = v.faces[i];
        let p = f.map(|k| projected[k]);
        // The normal in screen space; its depth part says how squarely the face looks at us.
        let n = cross(
            sub(
                [p[1].0, p[1].1, p[1].2 * panel.scale],
                [p[0].0, p[0].1, p[0].2 * panel.scale],
            ),
            sub(
                [p[2].0, p[2].1, p[2].2 * panel.scale],
                [p[0].0, p[0].1, p[0].2 * panel.scale],
            ),
        );
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(1e-300);
        let shade = 0.45 + 0.55 * (n[2] / len).abs();
        let c = colour_map(v.face_value[i] / vmax);
        let col = hex([c[0] * shade, c[1] * shade, c[2] * shade]);
        let pts = p
            .iter()
            .map(|&(a, b, _)| format!("{a:.1},{b:.1}"))
            .collect::<Vec<_>>()
            .join(" ");
        g = g.add(
            Polygon::new()
                .set("points", pts)
                .set("fill", col.clone())
                .set("stroke", col),
        );
    }
    g
}

/// A round length near a quarter of a panel, drawn under the first view.
fn scale_bar(doc: Document, scale: f64, y0: f64) -> Document {
    let target_mm = (PANEL / 4.0) / scale;
    let mag = 10f64.powf(target_mm.log10().floor());
    let bar_mm = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .rfind(|b| *b <= target_mm)
        .unwrap_or(mag);
    doc.add(
        Line::new()
            .set("x1", PAD)
            .set("x2", PAD + bar_mm * scale)
            .set("y1", y0)
            .set("y2", y0)
            .set("stroke", "black")
            .set("stroke-width", 3),
    )
    .add(
        Text::new(format!("{bar_mm} mm"))
            .set("x", PAD)
            .set("y", y0 + 18.0)
            .set("font-family", "sans-serif")
            .set("font-size", 12),
    )
}

/// The colour map from 0 to `vmax`, under the other two views.
fn colour_bar(doc: Document, vmax: f64, label: &str, y0: f64) -> Document {
    let bx = PAD + PANEL + PAD;
    let bw = 2.0 * PANEL;
    let mut bar = Group::new();
    for i in 0..64 {
        let t = i as f64 / 63.0;
        bar = bar.add(
            Rectangle::new()
                .set("x", format!("{:.2}", bx + t * bw * 63.0 / 64.0))
                .set("y", y0 - 8.0)
                .set("width", format!("{:.2}", bw / 64.0 + 0.5))
                .set("height", 14)
                .set("fill", hex(colour_map(t))),
        );
    }
    let text = |t: String, dy: f64| {
        Text::new(t)
            .set("x", bx)
            .set("y", y0 + dy)
            .set("font-family", "sans-serif")
            .set("font-size", 12)
    };
    doc.add(bar)
        .add(text(format!("colour: {label}"), 26.0))
        .add(text(
            format!(
                "from 0 (dark) to {} (yellow: the 98th percentile and above)",
                super::number::num(vmax, 3)
            ),
            42.0,
        ))
}
