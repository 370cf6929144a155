//! The passive first layer: a generalized Hilbert curve laid over the ribbon's own (u, theta)
//! rectangle, so that rows become arcs and columns radial segments and the curve fills the
//! annular sector with one continuous bead — no clipping at the edges, hence no travel.
//!
//! The curve on a `cols x rows` grid of any size is built by recursive halving (the
//! "generalized Hilbert" construction described by J. Červený): a long rectangle is cut in
//! two along its long side, a squarish one into three parts (lower half, upper-left and
//! upper-right turned back), with halves nudged to even sizes so that every step joins
//! 4-neighbours. Cells are `s` wide radially and `r dtheta` along the arc; where the arc width
//! differs from `s` the bead width follows the cell (so the laid volume is area x h, Slic3r's
//! flow model). When the ratio r_out/r_in is large the sector is cut into radial bands, each with
//! its own dtheta, so that every cell stays within ~12% of square.

use super::path::{Layer, Role, Stroke};
use super::sector::Sector;
use crate::geom::Point;

/// Largest radius ratio r_b/r_a inside one band: keeps arc-wise cell sizes within
/// [1/sqrt(1.25), sqrt(1.25)] = [0.89, 1.12] of the band's mean.
const MAX_BAND_RATIO: f64 = 1.25;

/// Visit every cell of a `cols x rows` grid once, starting at (0, 0), each step to a
/// 4-neighbour; only an odd long side forces one diagonal step (the layers use even sizes).
pub fn gilbert(cols: usize, rows: usize) -> Vec<(i64, i64)> {
    let mut out = Vec::with_capacity(cols * rows);
    let (c, r) = (cols as i64, rows as i64);
    if cols == 0 || rows == 0 {
        return out;
    }
    if c >= r {
        recurse(&mut out, (0, 0), (c, 0), (0, r));
    } else {
        recurse(&mut out, (0, 0), (0, r), (c, 0));
    }
    out
}

/// Fill the parallelogram at `p` spanned by the major axis `a` and the minor axis `b` (both
/// axis-aligned integer vectors), entering at `p` and leaving at the far end of `a`.
fn recurse(out: &mut Vec<(i64, i64)>, p: (i64, i64), a: (i64, i64), b: (i64, i64)) {
    let w = (a.0 + a.1).abs();
    let h = (b.0 + b.1).abs();
    let da = (a.0.signum(), a.1.signum());
    let db = (b.0.signum(), b.1.signum());
    if h == 1 || w == 1 {
        // A single row or column: walk it.
        let (n, d) = if h == 1 { (w, da) } else { (h, db) };
        let mut q = p;
        for _ in 0..n {
            out.push(q);
            q = (q.0 + d.0, q.1 + d.1);
        }
        return;
    }
    let half = |v: (i64, i64)| (v.0.div_euclid(2), v.1.div_euclid(2));
    let mut a2 = half(a);
    let mut b2 = half(b);
    let w2 = (a2.0 + a2.1).abs();
    let h2 = (b2.0 + b2.1).abs();
    if 2 * w > 3 * h {
        // Long: two halves side by side along a; keep the first half's length even.
        if w2 % 2 != 0 && w > 2 {
            a2 = (a2.0 + da.0, a2.1 + da.1);
        }
        recurse(out, p, a2, b);
        recurse(out, (p.0 + a2.0, p.1 + a2.1), (a.0 - a2.0, a.1 - a2.1), b);
    } else {
        // Squarish: up the lower half of b, across the top, back down the far part.
        if h2 % 2 != 0 && h > 2 {
            b2 = (b2.0 + db.0, b2.1 + db.1);
        }
        recurse(out, p, b2, a2);
        recurse(out, (p.0 + b2.0, p.1 + b2.1), a, (b.0 - b2.0, b.1 - b2.1));
        recurse(
            out,
            (
                p.0 + (a.0 - da.0) + (b2.0 - db.0),
                p.1 + (a.1 - da.1) + (b2.1 - db.1),
            ),
            (-b2.0, -b2.1),
            (-(a.0 - a2.0), -(a.1 - a2.1)),
        );
    }
}

/// A radial band of the sector: cell rows `r_a + (j + 1/2) s` for `j < rows`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Inner radius of the band.
    pub r_a_mm: f64,
    /// Cells across the band, radially.
    pub rows: usize,
    /// Cells along the arc (even, so the curve takes unit steps).
    pub cols: usize,
    /// Angle of one cell.
    pub dtheta_rad: f64,
}

fn even_at_least_2(x: f64) -> usize {
    let n = (0.5 * x).round().max(1.0) as usize;
    2 * n
}

/// Split the sector into bands for cells of radial size ~`spacing_mm`.
pub fn bands(sector: &Sector, spacing_mm: f64) -> (f64, Vec<Band>) {
    // Any row count works (only the long side, the columns, must be even for unit steps).
    let rows_total = ((sector.width_mm() / spacing_mm).round() as usize).max(1);
    let s = sector.width_mm() / rows_total as f64;
    let ratio = sector.r_out_mm / sector.r_in_mm;
    let mut k = (ratio.ln() / MAX_BAND_RATIO.ln()).ceil().max(1.0) as usize;
    k = k.min(rows_total / 2).max(1);
    // Geometric band edges snapped to even row counts.
    let mut edges = vec![0usize];
    for i in 1..k {
        let r = sector.r_in_mm * ratio.powf(i as f64 / k as f64);
        let j = 2 * ((r - sector.r_in_mm) / s / 2.0).round() as usize;
        let last = *edges.last().unwrap_or(&0);
        if j > last && j + 2 <= rows_total {
            edges.push(j);
        }
    }
    edges.push(rows_total);
    let out = edges
        .windows(2)
        .map(|e| {
            let r_a = sector.r_in_mm + e[0] as f64 * s;
            let r_b = sector.r_in_mm + e[1] as f64 * s;
            let r_g = (r_a * r_b).sqrt();
            let cols = even_at_least_2(sector.opening_rad * r_g / s);
            Band {
                r_a_mm: r_a,
                rows: e[1] - e[0],
                cols,
                dtheta_rad: sector.opening_rad / cols as f64,
            }
        })
        .collect();
    (s, out)
}

/// Cell centre (r, theta) of cell (i, j) of a band.
fn centre(sector: &Sector, band: &Band, s: f64, i: i64, j: i64) -> (f64, f64) {
    (
        band.r_a_mm + (j as f64 + 0.5) * s,
        sector.start_rad + (i as f64 + 0.5) * band.dtheta_rad,
    )
}

/// The bead spacing of a step between two cells: radial size `s` for a step along the arc,
/// the local arc width for a radial step.
fn step_spacing(band: &Band, s: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let radial = (a.0 - b.0).abs() > 1e-9;
    let along = (a.1 - b.1).abs() > 1e-12;
    let arc = 0.5 * (a.0 + b.0) * band.dtheta_rad;
    match (radial, along) {
        (true, false) => arc,
        (false, _) => s,
        (true, true) => 0.5 * (arc + s),
    }
}

/// The passive layer at height `z_mm`: Hilbert curves over the sector's bands, joined into
/// as few strokes as possible (one for a single band).
pub(crate) fn passive_layer(sector: &Sector, spacing_mm: f64, height_mm: f64, z_mm: f64) -> Layer {
    let (s, bands) = bands(sector, spacing_mm);
    let mut strokes: Vec<Stroke> = Vec::new();
    let mut cur: Option<Stroke> = None;
    for band in &bands {
        let cells = gilbert(band.cols, band.rows);
        // Of the four mirror images pick the one starting nearest the current end.
        let (ci, cj) = (band.cols as i64 - 1, band.rows as i64 - 1);
        let variants = [(false, false), (true, false), (false, true), (true, true)];
        let map = |(mi, mj): (bool, bool), (i, j): (i64, i64)| {
            (if mi { ci - i } else { i }, if mj { cj - j } else { j })
        };
        let here = cur.as_ref().map(|c| c.last());
        let choice = variants
            .iter()
            .copied()
            .min_by(|x, y| {
                let d = |v| {
                    here.map_or(0.0, |h| {
                        let (r, t) = {
                            let (i, j) = map(v, cells[0]);
                            centre(sector, band, s, i, j)
                        };
                        h.dist_mm(&Point::polar(r, t))
                    })
                };
                d(*x).total_cmp(&d(*y))
            })
            .unwrap_or((false, false));
        let polar: Vec<(f64, f64)> = cells
            .iter()
            .map(|&c| {
                let (i, j) = map(choice, c);
                centre(sector, band, s, i, j)
            })
            .collect();
        let start = Point::polar(polar[0].0, polar[0].1);
        // Join to the previous band when its end is a neighbouring cell; else a new stroke.
        let join = cur
            .as_ref()
            .is_some_and(|c| c.last().dist_mm(&start) <= 1.5 * s.max(band.dtheta_rad * polar[0].0));
        let mut stroke = match cur.take() {
            Some(mut c) if join => {
                let (r0, _) = polar[0];
                c.spacings_mm.push(0.5 * (s + r0 * band.dtheta_rad));
                c.points.push(start);
                c
            }
            Some(c) => {
                strokes.push(c);
                Stroke {
                    points: vec![start],
                    spacings_mm: vec![],
                }
            }
            None => Stroke {
                points: vec![start],
                spacings_mm: vec![],
            },
        };
        for w in polar.windows(2) {
            stroke.spacings_mm.push(step_spacing(band, s, w[0], w[1]));
            stroke.points.push(Point::polar(w[1].0, w[1].1));
        }
        // A ring's band ends next to its start across the seam: close the loop.
        if sector.closed && bands.len() == 1 {
            let (a, b) = (polar[polar.len() - 1], polar[0]);
            let across_seam =
                ((a.1 - b.1).abs() - (band.cols as f64 - 1.0) * band.dtheta_rad).abs() < 1e-9;
            if (a.0 - b.0).abs() < 1e-9 && across_seam {
                stroke.spacings_mm.push(s);
                stroke.points.push(Point::polar(b.0, b.1));
            }
        }
        cur = Some(stroke);
    }
    strokes.extend(cur);
    Layer {
        z_mm,
        height_mm,
        role: Role::Passive,
        strokes,
    }
}
