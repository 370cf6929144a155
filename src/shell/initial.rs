//! Initial states of the solve (the paper's "Numerical methods": flat arc by default, the
//! toroidal ansatz, a flat arc pre-overcurved by lambda(kappa w), and a flat arc with a
//! periodic out-of-plane perturbation of n0 lobes to nucleate facets).

use super::model::{Geometry, Model};
use crate::theory::overcurvature;

/// Initial state of the shell solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Initial {
    /// The flat arc (the paper's default).
    Flat,
    /// The paper's toroidal ansatz with lambda = 1.
    Toroidal,
    /// A flat arc pre-overcurved by lambda(kappa w) (eq. lambda).
    Overcurved,
    /// A flat arc with a periodic out-of-plane perturbation of `lobes` lobes (facet nucleation).
    Lobes {
        /// Lobes along the ribbon.
        lobes: u32,
        /// Out-of-plane amplitude; `None` lets the solver pick a fraction of the width.
        amplitude_mm: Option<f64>,
    },
    /// The faceted ansatz: a polygon of `sides` straight tubes, each rolled to the reference
    /// curvature across its width and mitred into the next ("Shape transitions": the
    /// stretching-dominated shape is piecewise tubular).
    Polygon {
        /// Straight tubes around the polygon.
        sides: u32,
    },
}

/// `sin(k u) / k` and `(1 - cos(k u)) / k`, continuous at k = 0.
fn roll(kappa: f64, u: f64) -> (f64, f64) {
    if (kappa * u).abs() < 1e-8 {
        (u, 0.5 * kappa * u * u)
    } else {
        ((kappa * u).sin() / kappa, (1.0 - (kappa * u).cos()) / kappa)
    }
}

/// The initial DOF vector (positions; edge angles start at 0). `kappa_mid` is kappa at the
/// midline, `span_rad` the coordinate span (theta0 or 2 pi), `width_mm` scales the lobes.
pub fn state(
    model: &Model,
    initial: Initial,
    kappa_mid: f64,
    span_rad: f64,
    width_mm: f64,
) -> Vec<f64> {
    let mut q = model.flat_state();
    let closed = model.mesh.closed;
    for (v, c) in model.mesh.coords.iter().enumerate() {
        let (u, s) = (c[0], c[1]);
        let p: [f64; 3] = match (model.geometry, initial) {
            (_, Initial::Flat) => continue,
            (Geometry::Arc { mid_radius_mm: r }, Initial::Toroidal) => {
                // eq. (torus) with lambda = 1, rolled towards +n (the sign of bbar).
                let (sx, sz) = roll(kappa_mid, u);
                [(r + sx) * s.cos(), (r + sx) * s.sin(), sz]
            }
            (Geometry::Straight, Initial::Toroidal) => {
                let (sx, sz) = roll(kappa_mid, u);
                [sx, s, sz]
            }
            (Geometry::Arc { mid_radius_mm: r }, Initial::Overcurved) => {
                if closed {
                    continue;
                }
                let l = overcurvature(kappa_mid * width_mm);
                [
                    (r / l + u) * (l * s).cos(),
                    (r / l + u) * (l * s).sin(),
                    0.0,
                ]
            }
            (Geometry::Straight, Initial::Overcurved) => continue,
            (Geometry::Arc { mid_radius_mm: r }, Initial::Polygon { sides }) => {
                polygon_point(r, kappa_mid, span_rad, closed, sides, u, s)
            }
            (Geometry::Straight, Initial::Polygon { .. }) => {
                let (sx, sz) = roll(kappa_mid, u);
                [sx, s, sz]
            }
            (
                g,
                Initial::Lobes {
                    lobes,
                    amplitude_mm,
                },
            ) => {
                let a = amplitude_mm.unwrap_or(0.1 * width_mm);
                let span = match g {
                    Geometry::Arc { .. } => span_rad,
                    Geometry::Straight => span_rad.max(1e-300),
                };
                let z = a * (std::f64::consts::TAU * lobes as f64 * s / span).cos();
                let base = g.point(*c);
                [base[0], base[1], z]
            }
        };
        q[3 * v..3 * v + 3].copy_from_slice(&p);
    }
    q
}

/// A point of the faceted ansatz: the span is cut into `sides` equal sectors, each a straight
/// tube whose axis is a side of the polygon with the ribbon's midline length (apothem
/// `a = R (d/2) / tan(d/2)` for a sector of angle d) and whose cross-section is rolled to
/// curvature kappa (offset `sx` in the plane, `sz` out of it). The midline keeps its length
/// (arclength `R (theta - phi)` along the side); a point at offset `sx` is placed at
/// `(a + sx) (n + R (theta - phi) / a t)`, so the tubes meet exactly on each corner's mitre
/// (its bisector) and the state is continuous. Sectors wider than 120 degrees are split (a
/// side must subtend well under 180 degrees).
fn polygon_point(
    r: f64,
    kappa: f64,
    span_rad: f64,
    closed: bool,
    sides: u32,
    u: f64,
    theta: f64,
) -> [f64; 3] {
    let (n, d, start) = sectors(span_rad, closed, sides);
    let k = ((theta - start) / d).floor().clamp(0.0, n - 1.0);
    let phi = start + (k + 0.5) * d;
    let apothem = r * (0.5 * d) / (0.5 * d).tan();
    let (sx, sz) = roll(kappa, u);
    let along = r * (theta - phi) / apothem;
    let (c, s) = (phi.cos(), phi.sin());
    let scale = apothem + sx;
    [scale * (c - along * s), scale * (s + along * c), sz]
}

/// The sectors of the faceted ansatz: their number (`sides`, or more where a sector would
/// span over 120 degrees), their angle and where the first one starts.
fn sectors(span_rad: f64, closed: bool, sides: u32) -> (f64, f64, f64) {
    let n = (sides as f64).max((span_rad / (std::f64::consts::TAU / 3.0)).ceil());
    let start = if closed { 0.0 } else { -0.5 * span_rad };
    (n, span_rad / n, start)
}

/// theta (rad) of the corners an initial state puts in the ribbon, increasing: the mitres
/// between the sectors of a polygon (an open arc's free ends are not corners), none for the
/// smooth starts.
pub fn corners_rad(initial: Initial, span_rad: f64, closed: bool) -> Vec<f64> {
    let Initial::Polygon { sides } = initial else {
        return Vec::new();
    };
    let (n, d, start) = sectors(span_rad, closed, sides);
    let n = n as usize;
    let first = if closed { 0 } else { 1 };
    (first..n).map(|k| start + k as f64 * d).collect()
}

/// Six coordinates that pin the rigid motions: all of vertex A, the two coordinates of B
/// other than the dominant direction of AB, and the coordinate of C most normal to ABC.
pub(crate) fn rigid_fix(q: &[f64], a: usize, b: usize, c: usize) -> Vec<usize> {
    let p = |v: usize| [q[3 * v], q[3 * v + 1], q[3 * v + 2]];
    let (pa, pb, pc) = (p(a), p(b), p(c));
    let ab = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
    let ac = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
    let n = [
        ab[1] * ac[2] - ab[2] * ac[1],
        ab[2] * ac[0] - ab[0] * ac[2],
        ab[0] * ac[1] - ab[1] * ac[0],
    ];
    let argmax = |v: [f64; 3]| {
        (0..3)
            .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
            .unwrap_or(0)
    };
    let dom = argmax(ab);
    let mut fixed = vec![3 * a, 3 * a + 1, 3 * a + 2];
    fixed.extend((0..3).filter(|&k| k != dom).map(|k| 3 * b + k));
    fixed.push(3 * c + argmax(n));
    fixed.sort_unstable();
    fixed
}
