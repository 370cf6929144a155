//! Prolongation of a state between two meshes of the same coordinate domain: a solve on
//! one mesh warm-starts the solve on another (coarse-to-fine continuation, or a faceted
//! state moved onto columns graded at its own corners).
//!
//! The positions are interpolated by cubic Hermite splines in u and in theta (tangents from
//! the parabola through each knot and its neighbours, one-sided at an arc's ends and the
//! width's edges).
//! Piecewise-linear interpolation would put the fine vertices inside a coarse cell on its
//! chords: a rolled cross-section turning by 20 degrees per cell then loses 0.5% of its
//! length to the chord, a membrane strain whose energy exceeds the whole converged energy
//! of a thin ribbon, and a fold carried by one coarse column lands on two fine edges as
//! kinks; the cubic keeps both smooth, so Newton starts near the minimum.

use super::model::Model;

/// The knots of one axis, and the period when it wraps (a ring's theta).
struct Axis {
    knots: Vec<f64>,
    period: Option<f64>,
}

impl Axis {
    /// The cell holding `x`: its first knot, and the fraction across it (clamped to the
    /// end cells of an open axis).
    fn locate(&self, x: f64) -> (isize, f64) {
        let k = &self.knots;
        let n = k.len();
        if let Some(p) = self.period {
            let x = k[0] + (x - k[0]).rem_euclid(p);
            let i = k.partition_point(|&v| v <= x).saturating_sub(1);
            let (a, b) = (self.at(i as isize), self.at(i as isize + 1));
            return (i as isize, ((x - a) / (b - a)).clamp(0.0, 1.0));
        }
        let i = k.partition_point(|&v| v <= x).saturating_sub(1).min(n - 2);
        (i as isize, ((x - k[i]) / (k[i + 1] - k[i])).clamp(0.0, 1.0))
    }

    /// The coordinate of knot `i`, unwrapped past either end of a periodic axis; None
    /// outside an open axis.
    fn get(&self, i: isize) -> Option<f64> {
        let n = self.knots.len() as isize;
        match self.period {
            Some(p) => {
                let turns = i.div_euclid(n);
                Some(self.knots[i.rem_euclid(n) as usize] + turns as f64 * p)
            }
            None => (0..n).contains(&i).then(|| self.knots[i as usize]),
        }
    }

    fn at(&self, i: isize) -> f64 {
        self.get(i).unwrap_or(f64::NAN)
    }

    /// The stored index of knot `i` (wrapped on a periodic axis).
    fn index(&self, i: isize) -> usize {
        i.rem_euclid(self.knots.len() as isize) as usize
    }

    /// The cubic Hermite interpolant at fraction `f` of cell `i`, of the values `p(k)` at the
    /// knots (stored indices).
    fn interpolate(&self, i: isize, f: f64, p: &dyn Fn(usize) -> [f64; 3]) -> [f64; 3] {
        let (x0, x1) = (self.at(i), self.at(i + 1));
        let h = x1 - x0;
        let (p0, p1) = (p(self.index(i)), p(self.index(i + 1)));
        // The slope at knot j: the derivative of the parabola through it and its two
        // neighbours (the next two at an open end), second order on any spacing.
        let slope = |j: isize, pj: [f64; 3]| -> [f64; 3] {
            let picks = match (self.get(j - 1), self.get(j + 1)) {
                (Some(_), Some(_)) => [j - 1, j, j + 1],
                (None, Some(_)) if self.get(j + 2).is_some() => [j, j + 1, j + 2],
                (Some(_), None) if self.get(j - 2).is_some() => [j - 2, j - 1, j],
                // Two knots only: the chord.
                (None, Some(_)) => {
                    return chord(self.at(j), pj, self.at(j + 1), p(self.index(j + 1)))
                }
                (Some(_), None) => {
                    return chord(self.at(j - 1), p(self.index(j - 1)), self.at(j), pj)
                }
                (None, None) => return [0.0; 3],
            };
            let xs = picks.map(|k| self.at(k));
            let ps = picks.map(|k| if k == j { pj } else { p(self.index(k)) });
            parabola_slope(xs, ps, self.at(j))
        };
        let (m0, m1) = (slope(i, p0), slope(i + 1, p1));
        let (f2, f3) = (f * f, f * f * f);
        let h00 = 2.0 * f3 - 3.0 * f2 + 1.0;
        let h10 = f3 - 2.0 * f2 + f;
        let h01 = -2.0 * f3 + 3.0 * f2;
        let h11 = f3 - f2;
        std::array::from_fn(|c| h00 * p0[c] + h10 * h * m0[c] + h01 * p1[c] + h11 * h * m1[c])
    }
}

/// The slope of the chord from (xa, pa) to (xb, pb).
fn chord(xa: f64, pa: [f64; 3], xb: f64, pb: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|c| (pb[c] - pa[c]) / (xb - xa))
}

/// The derivative at `x` of the parabola through three points (Lagrange form).
fn parabola_slope(xs: [f64; 3], ps: [[f64; 3]; 3], x: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..3 {
        let (l, m) = ((k + 1) % 3, (k + 2) % 3);
        let w = ((x - xs[l]) + (x - xs[m])) / ((xs[k] - xs[l]) * (xs[k] - xs[m]));
        for c in 0..3 {
            out[c] += w * ps[k][c];
        }
    }
    out
}

/// The state of `coarse` (`q`) carried onto `fine`: each fine vertex gets the bicubic
/// Hermite interpolation of the coarse grid positions at its (u, theta), and the edge
/// director angles start at zero (the director of the averaged normals), which Newton
/// corrects in a few iterations. Both models must grid the same coordinate domain.
pub fn prolong(coarse: &Model, q: &[f64], fine: &Model) -> Vec<f64> {
    let cm = &coarse.mesh;
    let u = Axis {
        knots: (0..cm.nu).map(|i| cm.coords[i][0]).collect(),
        period: None,
    };
    let theta = Axis {
        knots: (0..cm.nt).map(|j| cm.coords[j * cm.nu][1]).collect(),
        // A ring's theta runs over the whole turn, however its columns are spaced.
        period: cm.closed.then_some(std::f64::consts::TAU),
    };
    let at = |i: usize, j: usize| -> [f64; 3] {
        let v = 3 * (j * cm.nu + i);
        [q[v], q[v + 1], q[v + 2]]
    };
    let mut out = fine.flat_state();
    for (v, c) in fine.mesh.coords.iter().enumerate() {
        let (i, fu) = u.locate(c[0]);
        let (j, fs) = theta.locate(c[1]);
        // Along u on each column the theta spline needs, then along theta.
        let column = |jj: usize| u.interpolate(i, fu, &|ii| at(ii, jj));
        let p = theta.interpolate(j, fs, &column);
        out[3 * v..3 * v + 3].copy_from_slice(&p);
    }
    out
}
