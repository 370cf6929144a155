//! Columns graded along the ribbon: fine at the corners of a faceted shape, coarse along its
//! tubular sections.
//!
//! A faceted ribbon is piecewise tubular ("Shape transitions"): between corners the sections
//! are straight tubes, rolled across the width and flat along it, so they need few columns;
//! the bending concentrates in corners about `sqrt(t w)` wide (the boundary layer where the
//! rolled cross-section unrolls to turn the tube's axis), which a uniform mesh of the default
//! budget does not resolve. The graded knots keep the column count of the uniform mesh and
//! move columns from the sections into the corners: a uniformly fine core around each
//! corner, cell sizes growing geometrically away from it (neighbours differ by at most the
//! growth factor, so no cell sees an abrupt change), capped in the sections.
//!
//! The knots equidistribute the size function `h(theta) = min(h_max, h_core + (g - 1) d)`,
//! d the distance beyond the core: each cell covers one unit of `integral dtheta / h`, and
//! h_core is set (by bisection) so that the unit count is the column budget.

/// How the columns along the ribbon are spaced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Grading {
    /// Equal columns.
    Uniform,
    /// Columns concentrated at the corners of the initial state (a polygon seed's mitres);
    /// equal columns where the start has no corners.
    SeedCorners(Refinement),
}

impl Default for Grading {
    /// Equal columns: `predict` keeps them until graded seeds are measured to find the
    /// same states (on 1520 triangles at R/w = 5 they did not).
    fn default() -> Self {
        Grading::Uniform
    }
}

/// The shape of the grading around each corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refinement {
    /// Half-width of the uniformly fine core on each side of a corner, in corner widths
    /// `sqrt(t w)`.
    pub core_half_widths: f64,
    /// Size ratio between neighbouring columns outside the core, at most.
    pub growth: f64,
    /// The largest column, in columns of the uniform mesh of the same budget.
    pub coarse_max: f64,
}

impl Refinement {
    /// The default grading.
    pub const DEFAULT: Refinement = Refinement {
        core_half_widths: 1.5,
        growth: 1.25,
        coarse_max: 4.0,
    };
}

/// Cells across the width per radian the cross-section turns (kappa w radians across):
/// the rolled cross-section of each tubular section turns by kappa w, and three cells per
/// radian keep each cell's turn near 20 degrees.
pub const CELLS_PER_RADIAN: f64 = 3.0;

/// (cells across, columns along) of a graded mesh for a budget of `target_triangles`: at
/// least [`CELLS_PER_RADIAN`] kappa w cells across (even, so the midline is a vertex row)
/// and the columns the budget leaves (even on a closed ring).
pub fn budget(
    across: usize,
    kappa_w: f64,
    target_triangles: usize,
    closed: bool,
) -> (usize, usize) {
    let turn = (CELLS_PER_RADIAN * kappa_w / 2.0).ceil() as usize * 2;
    let across = across.max(turn).max(2);
    let mut along = ((target_triangles as f64 / (2.0 * across as f64)).round() as usize)
        .max(if closed { 4 } else { 2 });
    if closed && along % 2 == 1 {
        along += 1;
    }
    (across, along)
}

/// Samples of the size function per column in the quadrature (h_core is well above the
/// sample spacing for any grading whose core is narrower than the span).
const SAMPLES_PER_CELL: usize = 256;

/// The size function at distance `dist` from the nearest corner.
fn size(dist: f64, core: f64, h_core: f64, growth: f64, h_max: f64) -> f64 {
    (h_core + (growth - 1.0) * (dist - core).max(0.0)).min(h_max.max(h_core))
}

/// Distance from `x` to the nearest of `corners` (periodic with `period` when given).
fn distance(x: f64, corners: &[f64], period: Option<f64>) -> f64 {
    corners
        .iter()
        .map(|c| {
            let d = (x - c).abs();
            match period {
                Some(p) => {
                    let d = d.rem_euclid(p);
                    d.min(p - d)
                }
                None => d,
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// Knots of `cells` columns over `range` (closed: `cells` knots, the last cell wrapping to
/// the first knot one period on; open: `cells + 1` knots from end to end), concentrated at
/// `corners`, whose fine cores are `core` wide on each side (coordinate units). With no
/// corners the knots are equally spaced.
pub fn knots(
    range: [f64; 2],
    closed: bool,
    cells: usize,
    corners: &[f64],
    core: f64,
    refinement: &Refinement,
) -> Vec<f64> {
    let span = range[1] - range[0];
    let count = if closed { cells } else { cells + 1 };
    let uniform = span / cells as f64;
    if corners.is_empty() || cells < 2 {
        return (0..count).map(|j| range[0] + j as f64 * uniform).collect();
    }
    let period = closed.then_some(span);
    let m = SAMPLES_PER_CELL * cells;
    let dx = span / m as f64;
    let dist: Vec<f64> = (0..m)
        .map(|i| distance(range[0] + (i as f64 + 0.5) * dx, corners, period))
        .collect();
    let h_max = refinement.coarse_max * uniform;
    let columns = |h_core: f64| -> f64 {
        dist.iter()
            .map(|&d| dx / size(d, core, h_core, refinement.growth, h_max))
            .sum()
    };
    // columns() falls as h_core grows and is at most `cells` at the uniform size.
    let (mut lo, mut hi) = (1e-6 * uniform, uniform);
    for _ in 0..100 {
        let mid = (lo * hi).sqrt();
        if columns(mid) > cells as f64 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let h_core = hi;
    // Cumulative columns at each sample boundary, scaled to exactly `cells`.
    let mut cumulative = Vec::with_capacity(m + 1);
    cumulative.push(0.0);
    for &d in &dist {
        let last = cumulative[cumulative.len() - 1];
        cumulative.push(last + dx / size(d, core, h_core, refinement.growth, h_max));
    }
    let scale = cells as f64 / cumulative[m];
    let mut out = Vec::with_capacity(count);
    let mut i = 0;
    for j in 0..count {
        let target = j as f64 / scale;
        while i + 1 < m && cumulative[i + 1] < target {
            i += 1;
        }
        let f = ((target - cumulative[i]) / (cumulative[i + 1] - cumulative[i])).clamp(0.0, 1.0);
        out.push(range[0] + (i as f64 + f) * dx);
    }
    out[0] = range[0];
    if !closed {
        out[count - 1] = range[1];
    }
    out
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn knots_keep_the_budget_refine_the_corners_and_grow_smoothly() {
        let tau = std::f64::consts::TAU;
        let corners: Vec<f64> = (0..6).map(|k| k as f64 * tau / 6.0).collect();
        let r = Refinement::DEFAULT;
        let k = knots([0.0, tau], true, 220, &corners, 0.02, &r);
        assert_eq!(k.len(), 220);
        let mut h: Vec<f64> = k.windows(2).map(|w| w[1] - w[0]).collect();
        h.push(tau - k[219]);
        assert!(h.iter().all(|&x| x > 0.0));
        let (hmin, hmax) = h
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let uniform = tau / 220.0;
        assert!(
            hmin < 0.5 * uniform && hmax > 2.0 * uniform,
            "{hmin} {hmax}"
        );
        for j in 0..220 {
            let ratio = h[j] / h[(j + 1) % 220];
            assert!(ratio < 1.3 && ratio > 1.0 / 1.3, "column {j}: {ratio}");
        }
        // The finest columns sit at the corners.
        let at = |theta: f64| {
            let j = k.partition_point(|&x| x <= theta) - 1;
            h[j]
        };
        assert!(at(tau / 6.0 + 1e-9) < 1.01 * hmin);
        assert!(at(tau / 12.0) > 0.9 * hmax);
    }
}
