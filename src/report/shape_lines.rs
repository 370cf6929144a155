//! The lines `shape.svg` draws over its faces when it knows the reference geometry: the
//! midline seen from above beside the flat ribbon's (their curvatures differ by the
//! overcurvature lambda, eq. lambda), and the cross-section at mid-length beside the flat
//! one (it rolls to about the reference curvature kappa).

use super::shape::{Panel, Reference, PANEL, PANEL_TOP};
use crate::numeric::{cross3, dot3, sub3};
use svg::node::element::{Group, Line, Polyline, Text};

/// Vertex indices of the midline (the vertex nearest u = 0 in every column), in order of s.
fn midline(r: &Reference) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..r.coords.len()).collect();
    idx.sort_by(|&a, &b| {
        let (ca, cb) = (r.coords[a], r.coords[b]);
        ca[1]
            .total_cmp(&cb[1])
            .then(ca[0].abs().total_cmp(&cb[0].abs()))
            .then(a.cmp(&b))
    });
    idx.dedup_by(|b, a| (r.coords[*a][1] - r.coords[*b][1]).abs() < 1e-12);
    idx
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = dot3(v, v).sqrt().max(1e-300);
    [v[0] / l, v[1] / l, v[2] / l]
}

/// The tangent of a polyline at its vertex `k` (central difference).
fn tangent(line: &[[f64; 3]], k: usize) -> [f64; 3] {
    let (a, b) = (k.saturating_sub(1), (k + 1).min(line.len() - 1));
    unit(sub3(line[b], line[a]))
}

fn polyline(points: &[(f64, f64)], colour: &str, dashed: bool) -> Polyline {
    let pts: Vec<String> = points
        .iter()
        .map(|(a, b)| format!("{a:.1},{b:.1}"))
        .collect();
    let l = Polyline::new()
        .set("points", pts.join(" "))
        .set("fill", "none")
        .set("stroke", colour)
        .set("stroke-width", 1.6);
    if dashed {
        l.set("stroke-dasharray", "5 3")
    } else {
        l
    }
}

/// The actuated midline (black) and the flat ribbon's (dashed), the flat one turned and moved
/// so that the two touch at mid-length with the same tangent: away from there the tighter
/// coil of an overcurved ribbon pulls its midline inside the dashed one.
pub(crate) fn midlines(r: &Reference, positions: &[[f64; 3]], panel: &Panel) -> Group {
    let ids = midline(r);
    if ids.len() < 3 {
        return Group::new();
    }
    let shape: Vec<[f64; 3]> = ids.iter().map(|&k| positions[k]).collect();
    let flat: Vec<[f64; 3]> = ids.iter().map(|&k| r.flat_mm[k]).collect();
    let m = ids.len() / 2;
    let (ts, tf) = (tangent(&shape, m), tangent(&flat, m));
    let turn = ts[1].atan2(ts[0]) - tf[1].atan2(tf[0]);
    let (c, s) = (turn.cos(), turn.sin());
    let aligned: Vec<[f64; 3]> = flat
        .iter()
        .map(|p| {
            let d = sub3(*p, flat[m]);
            [
                shape[m][0] + c * d[0] - s * d[1],
                shape[m][1] + s * d[0] + c * d[1],
                shape[m][2] + d[2],
            ]
        })
        .collect();
    let px = |l: &[[f64; 3]]| -> Vec<(f64, f64)> {
        l.iter()
            .map(|&p| {
                let (a, b, _) = panel.px(p);
                (a, b)
            })
            .collect()
    };
    Group::new()
        .add(polyline(&px(&aligned), "#555", true))
        .add(polyline(&px(&shape), "black", false))
}

/// The cross-section at mid-length in its own plane (across the width, and along the
/// surface normal), enlarged to the panel, over the flat cross-section (dashed); the title
/// gives its curvature through its two edges and its middle.
pub(crate) fn cross_section(r: &Reference, positions: &[[f64; 3]], ox: f64) -> (Group, String) {
    let ids = midline(r);
    let title = "cross-section at mid-length".to_string();
    if ids.len() < 3 {
        return (Group::new(), title);
    }
    let m = ids.len() / 2;
    let s_mid = r.coords[ids[m]][1];
    let mut col: Vec<usize> = (0..r.coords.len())
        .filter(|&k| (r.coords[k][1] - s_mid).abs() < 1e-12)
        .collect();
    col.sort_by(|&a, &b| r.coords[a][0].total_cmp(&r.coords[b][0]).then(a.cmp(&b)));
    if col.len() < 3 {
        return (Group::new(), title);
    }
    let shape: Vec<[f64; 3]> = ids.iter().map(|&k| positions[k]).collect();
    let et = tangent(&shape, m);
    let p: Vec<[f64; 3]> = col.iter().map(|&k| positions[k]).collect();
    let chord = sub3(p[p.len() - 1], p[0]);
    let along = dot3(chord, et);
    let e1 = unit(sub3(chord, [et[0] * along, et[1] * along, et[2] * along]));
    let mut e2 = cross3(et, e1);
    let centre = [
        0.5 * (p[0][0] + p[p.len() - 1][0]),
        0.5 * (p[0][1] + p[p.len() - 1][1]),
        0.5 * (p[0][2] + p[p.len() - 1][2]),
    ];
    let mid = sub3(p[p.len() / 2], centre);
    if dot3(mid, e2) < 0.0 {
        e2 = [-e2[0], -e2[1], -e2[2]];
    }
    let local: Vec<(f64, f64)> = p
        .iter()
        .map(|&q| (dot3(sub3(q, centre), e1), dot3(sub3(q, centre), e2)))
        .collect();
    let width = r.coords[col[col.len() - 1]][0] - r.coords[col[0]][0];
    let scale = (PANEL - 60.0) / width.max(1e-9);
    let to_px = |(a, b): (f64, f64)| {
        (
            ox + PANEL / 2.0 + a * scale,
            PANEL_TOP + PANEL * 0.6 - b * scale,
        )
    };
    let curve: Vec<(f64, f64)> = local.iter().map(|&q| to_px(q)).collect();
    let flat = [to_px((-width / 2.0, 0.0)), to_px((width / 2.0, 0.0))];
    let k = three_point_curvature(p[0], p[p.len() / 2], p[p.len() - 1]);
    let g = Group::new()
        .add(polyline(&flat, "#555", true))
        .add(polyline(&curve, "black", false))
        .add(
            Line::new()
                .set("x1", ox + 30.0)
                .set("x2", ox + 30.0 + scale * bar_mm(width))
                .set("y1", PANEL_TOP + PANEL - 30.0)
                .set("y2", PANEL_TOP + PANEL - 30.0)
                .set("stroke", "black")
                .set("stroke-width", 3),
        )
        .add(
            Text::new(format!(
                "{} mm; curvature {} /mm (dashed: flat)",
                bar_mm(width),
                super::number::num(k, 3)
            ))
            .set("x", ox + 30.0)
            .set("y", PANEL_TOP + PANEL - 12.0)
            .set("font-family", "sans-serif")
            .set("font-size", 11),
        );
    (g, title)
}

/// A round length near a third of `width`.
fn bar_mm(width: f64) -> f64 {
    let target = width / 3.0;
    let mag = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0]
        .iter()
        .map(|m| m * mag)
        .find(|b| *b <= target)
        .unwrap_or(mag)
}

/// 1 / circumradius of three points (0 when they are in line).
fn three_point_curvature(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let (ab, bc, ca) = (sub3(b, a), sub3(c, b), sub3(a, c));
    let area2 = dot3(cross3(ab, sub3(c, a)), cross3(ab, sub3(c, a))).sqrt();
    let l = (dot3(ab, ab) * dot3(bc, bc) * dot3(ca, ca)).sqrt();
    if l > 0.0 {
        2.0 * area2 / l
    } else {
        0.0
    }
}
