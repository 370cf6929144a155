//! The toroidal state at finite thickness and width: eq. (energy) restricted to surfaces of
//! revolution.
//!
//! Eq. (lambda) minimises only the hoop stretching of a torus whose cross-section keeps the
//! curvature kappa, in the limit R >> w. This module minimises the whole energy, with the
//! reference tensors of eq. (abbb), `abar = diag(1, (R + u)^2)`, `bbar = diag(kappa(u), 0)`,
//! over every surface of revolution
//! `x(u, theta) = (rho(u) cos(lambda theta), rho(u) sin(lambda theta), z(u))`:
//! the profile's stretch s(u) = |(rho', z')| and angle psi(u), where it sits, and lambda. With the normal (-sin psi, cos psi) in the (rho, z) plane,
//!
//! ```text
//! a = diag(s^2, lambda^2 rho^2),   b = diag(s psi', lambda^2 rho sin psi),
//! ```
//!
//! and `U = 1/(w R) int (R + u) [E_S + t^2/3 E_B] du`, eq. (energy)'s density per unit
//! reference area, the same U the shell solver reports. It is the exact energy of an arc
//! long enough that its ends do not matter, and a reference for the shell solver that shares
//! none of its discretisation: on a long half-ring the shell converges to it as its mesh
//! refines (tests/shell.rs pins how closely).
//!
//! Discretisation: psi at N + 1 nodes, s on the N intervals, every term at the interval
//! midpoints (second order in h = w / N). The axis is carried as c = lambda / R, the
//! profile as its offset p(u) = rho(u) - 1/c from the circle of radius 1/c, so that
//! `lambda^2 rho^2 = R^2 (1 + c p)^2` and `lambda^2 rho = c R^2 (1 + c p)` stay regular
//! through lambda = 0 (a cylinder, eq. lambda's value near kappa w = 9) and beyond (lambda < 0
//! towards kappa w = 4 pi). Newton's method on U with its exact gradient and Hessian
//! (forward-mode [`Dual2`] per interval, chained through p), Levenberg-damped where the
//! Hessian is not positive definite, converges in a few steps per solve from the paper's
//! torus, which is already close.

use crate::numeric::{Dual2, Scalar};
use nalgebra::{DMatrix, DVector};

/// The minimising surface of revolution.
#[derive(Debug, Clone, PartialEq)]
pub struct Revolution {
    /// lambda: the azimuth the arc spans over its reference opening.
    pub overcurvature: f64,
    /// Stretching part of U.
    pub stretching: f64,
    /// Bending part of U.
    pub bending: f64,
    /// The cross-section's mean curvature `int s psi' du / int s du` (1/mm).
    pub cross_section_curvature_per_mm: f64,
    /// Newton steps taken (both solves for [`toroidal_state`]).
    pub iterations: usize,
    /// Whether the Newton decrement fell to round-off before the step budget ran out.
    pub converged: bool,
}

/// The ribbon the reduction is solved for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ribbon {
    pub mid_radius_mm: f64,
    pub width_mm: f64,
    pub thickness_mm: f64,
    pub poisson: f64,
}

/// Intervals across the width of the finer of [`toroidal_state`]'s two solves.
pub const INTERVALS: usize = 128;

/// Newton steps per solve before giving up.
const MAX_STEPS: usize = 100;

/// The minimising surface of revolution of `ribbon` with radial reference curvature
/// `kappa_per_mm(u)`: solved on [`INTERVALS`] and half as many intervals and extrapolated
/// (Richardson, second order). One solve's error grows as (kappa w / N)^2; the
/// extrapolation cancels that leading term (tests/theory.rs pins what is left).
/// When the two solves disagree by more than 1% in lambda (they found different shapes), the
/// finer one is returned as it is; when the finer one does not converge, it is returned
/// unconverged. That happens at or past the closed torus (kappa w >= 2 pi) and on the
/// thinnest, most tightly curved ribbons: where no torus is the shape.
pub fn toroidal_state(ribbon: &Ribbon, kappa_per_mm: &dyn Fn(f64) -> f64) -> Revolution {
    let fine = toroidal_state_on(ribbon, kappa_per_mm, INTERVALS, None);
    if !fine.converged {
        return fine;
    }
    let coarse = toroidal_state_on(ribbon, kappa_per_mm, INTERVALS / 2, None);
    let iterations = fine.iterations + coarse.iterations;
    let same = (fine.overcurvature - coarse.overcurvature).abs()
        <= 1e-2 * fine.overcurvature.abs().max(1.0);
    if !same {
        return Revolution { iterations, ..fine };
    }
    let x = |f: f64, c: f64| f + (f - c) / 3.0;
    Revolution {
        overcurvature: x(fine.overcurvature, coarse.overcurvature),
        stretching: x(fine.stretching, coarse.stretching),
        bending: x(fine.bending, coarse.bending),
        cross_section_curvature_per_mm: x(
            fine.cross_section_curvature_per_mm,
            coarse.cross_section_curvature_per_mm,
        ),
        iterations,
        converged: coarse.converged,
    }
}

/// As [`toroidal_state`] on `intervals` intervals; with `lambda = Some(l)` lambda is held at
/// l and only the profile relaxes (the energy of the best torus with that overcurvature).
pub fn toroidal_state_on(
    ribbon: &Ribbon,
    kappa_per_mm: &dyn Fn(f64) -> f64,
    intervals: usize,
    lambda: Option<f64>,
) -> Revolution {
    let p = Profile::new(ribbon, kappa_per_mm, intervals.max(2));
    let mut x = p.start(lambda);
    let free = if lambda.is_some() { p.n - 1 } else { p.n };
    let mut energy = p.energy(&x);
    let mut mu = 0.0;
    let mut converged = false;
    let mut iterations = 0;
    while iterations < MAX_STEPS && !converged {
        iterations += 1;
        let (g, h) = p.derivatives(&x);
        let gf = g.rows(0, free).into_owned();
        let mut accepted = false;
        // Damp until the step is a descent that lowers U (or U is at round-off).
        for _ in 0..60 {
            let mut m = h.view((0, 0), (free, free)).into_owned();
            for k in 0..free {
                m[(k, k)] += mu * h[(k, k)].abs().max(1e-12);
            }
            let Some(ch) = m.cholesky() else {
                mu = (mu * 10.0).max(1e-8);
                continue;
            };
            let step = ch.solve(&(-&gf));
            let decrement = -gf.dot(&step);
            // Strains carry round-off of ~1e-16, so U's own floor is ~1e-32.
            if decrement <= 1e-14 * energy + 1e-30 {
                converged = true;
                break;
            }
            let mut trial = x.clone();
            for k in 0..free {
                trial[k] += step[k];
            }
            let et = p.energy(&trial);
            if et <= energy {
                x = trial;
                energy = et;
                mu *= 0.1;
                if mu < 1e-10 {
                    mu = 0.0;
                }
                accepted = true;
                break;
            }
            mu = (mu * 10.0).max(1e-8);
        }
        if !accepted && !converged {
            break;
        }
    }
    p.measure(&x, iterations, converged)
}

/// The discretised profile: unknowns `[psi_0..psi_N, s_0..s_{N-1}, p_0, c]`.
struct Profile {
    intervals: usize,
    n: usize,
    h: f64,
    /// (R + u)^2 at the interval midpoints.
    g2: Vec<f64>,
    kappa_mid: Vec<f64>,
    kappa_node: Vec<f64>,
    /// h (R + u) / (w R): the midpoint rule's weight for U per unit reference area.
    weight: Vec<f64>,
    ribbon: Ribbon,
}

impl Profile {
    fn new(ribbon: &Ribbon, kappa: &dyn Fn(f64) -> f64, intervals: usize) -> Profile {
        let (w, r) = (ribbon.width_mm, ribbon.mid_radius_mm);
        let h = w / intervals as f64;
        let u_mid: Vec<f64> = (0..intervals)
            .map(|i| -0.5 * w + h * (i as f64 + 0.5))
            .collect();
        Profile {
            intervals,
            n: 2 * intervals + 3,
            h,
            g2: u_mid.iter().map(|u| (r + u) * (r + u)).collect(),
            kappa_mid: u_mid.iter().map(|&u| kappa(u)).collect(),
            kappa_node: (0..=intervals)
                .map(|i| kappa(-0.5 * w + h * i as f64))
                .collect(),
            weight: u_mid.iter().map(|u| h * (r + u) / (w * r)).collect(),
            ribbon: *ribbon,
        }
    }

    fn s(&self, x: &DVector<f64>, i: usize) -> f64 {
        x[self.intervals + 1 + i]
    }

    fn c(&self, x: &DVector<f64>) -> f64 {
        x[2 * self.intervals + 2]
    }

    /// The paper's torus: the cross-section bent to kappa(u) about its midline, lambda from
    /// eq. (lambda) at the mean kappa w (or the held value), the midline on the circle 1/c.
    fn start(&self, lambda: Option<f64>) -> DVector<f64> {
        let nn = self.intervals;
        let mut x = DVector::zeros(self.n);
        // psi(u) = int_0^u kappa, by the trapezoid rule.
        let mut psi = vec![0.0; nn + 1];
        for i in 0..nn {
            psi[i + 1] = psi[i] + 0.5 * self.h * (self.kappa_node[i] + self.kappa_node[i + 1]);
        }
        let mid = if nn.is_multiple_of(2) {
            psi[nn / 2]
        } else {
            0.5 * (psi[nn / 2] + psi[nn / 2 + 1])
        };
        let l = lambda.unwrap_or_else(|| super::overcurvature(psi[nn] - psi[0]));
        let mut across = 0.0;
        for i in 0..nn {
            across += self.h * (0.5 * (psi[i] + psi[i + 1]) - mid).cos();
        }
        for (i, p) in psi.iter().enumerate() {
            x[i] = p - mid;
        }
        for i in 0..nn {
            x[nn + 1 + i] = 1.0;
        }
        x[2 * nn + 1] = -0.5 * across;
        x[2 * nn + 2] = l / self.ribbon.mid_radius_mm;
        x
    }

    /// p at the interval midpoints, and each interval's run h s cos(psi_mid).
    fn offsets(&self, x: &DVector<f64>) -> Vec<f64> {
        let nn = self.intervals;
        let mut p = x[2 * nn + 1];
        (0..nn)
            .map(|i| {
                let run = self.h * self.s(x, i) * (0.5 * (x[i] + x[i + 1])).cos();
                let m = p + 0.5 * run;
                p += run;
                m
            })
            .collect()
    }

    /// One interval's (stretching, bending) shares of U as functions of its locals
    /// (psi_i, psi_i+1, s_i, p_i, c), for any scalar: f64 for U, [`Dual2`] for its
    /// derivatives. `sin_mid` is sin of the midpoint angle (psi_i + psi_i+1)/2.
    fn kernel<T: Scalar>(&self, i: usize, [pa, pb, s, p, c]: [T; 5], sin_mid: T) -> (T, T) {
        let nu = self.ribbon.poisson;
        let q2 = 1.0 - nu * nu;
        let tb2 = self.ribbon.thickness_mm.powi(2) / 3.0;
        let r2 = self.ribbon.mid_radius_mm.powi(2) / self.g2[i];
        let a = T::cst(1.0) + c * p;
        let m11 = s * s - T::cst(1.0);
        let m22 = a * a * r2 - T::cst(1.0);
        let n11 = s * (pb - pa) * (1.0 / self.h) - T::cst(self.kappa_mid[i]);
        let n22 = c * a * sin_mid * r2;
        let w = self.weight[i];
        let (sm, sb) = (m11 + m22 * nu, n11 + n22 * nu);
        (
            (sm * sm + m22 * m22 * q2) * w,
            (sb * sb + n22 * n22 * q2) * (w * tb2),
        )
    }

    fn locals(&self, x: &DVector<f64>, i: usize, p: f64) -> [f64; 5] {
        [x[i], x[i + 1], self.s(x, i), p, self.c(x)]
    }

    fn energy(&self, x: &DVector<f64>) -> f64 {
        let p = self.offsets(x);
        (0..self.intervals)
            .map(|i| {
                let sin_mid = (0.5 * (x[i] + x[i + 1])).sin();
                let (a, b) = self.kernel(i, self.locals(x, i, p[i]), sin_mid);
                a + b
            })
            .sum()
    }

    /// U's gradient and exact Hessian. Each interval's share is differentiated in its five
    /// locals by [`Dual2`]; p_i = p_0 + sum_{j<i} run_j + run_i / 2 with
    /// run_j = h s_j cos(psi_mid_j) carries it to every unknown before i: dp_i/dx is built up
    /// interval by interval, and p's own second derivatives are weighted by the suffix sums of
    /// dU/dp (the adjoint).
    fn derivatives(&self, x: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
        let nn = self.intervals;
        let (p0, ci) = (2 * nn + 1, 2 * nn + 2);
        let p = self.offsets(x);
        let mut g = DVector::zeros(self.n);
        let mut h = DMatrix::zeros(self.n, self.n);
        let mut d_p = vec![0.0; nn];
        let mut dp = DVector::<f64>::zeros(self.n);
        dp[p0] = 1.0;
        for i in 0..nn {
            let loc = self.locals(x, i, p[i]);
            let y: [Dual2<5>; 5] = std::array::from_fn(|k| Dual2::var(loc[k], k));
            let pm = 0.5 * (loc[0] + loc[1]);
            let (sn, cs) = pm.sin_cos();
            let mut sin_mid = Dual2::<5>::cst(sn);
            sin_mid.g[0] = 0.5 * cs;
            sin_mid.g[1] = 0.5 * cs;
            for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                sin_mid.h[a][b] = -0.25 * sn;
            }
            let (ea, eb) = self.kernel(i, y, sin_mid);
            let e = ea + eb;
            // dp_i/dx: the runs before i in full, run_i by half.
            let run = [
                (nn + 1 + i, self.h * cs),
                (i, -0.5 * self.h * loc[2] * sn),
                (i + 1, -0.5 * self.h * loc[2] * sn),
            ];
            for &(k, v) in &run {
                dp[k] += 0.5 * v;
            }
            let unit = [i, i + 1, nn + 1 + i, ci];
            let li = [0, 1, 2, 4];
            for (a, &ka) in unit.iter().enumerate() {
                g[ka] += e.g[li[a]];
                for (b, &kb) in unit.iter().enumerate() {
                    h[(ka, kb)] += e.h[li[a]][li[b]];
                }
                let cross = e.h[li[a]][3];
                for k in 0..self.n {
                    let v = cross * dp[k];
                    h[(ka, k)] += v;
                    h[(k, ka)] += v;
                }
            }
            g.axpy(e.g[3], &dp, 1.0);
            h.ger(e.h[3][3], &dp, &dp, 1.0);
            d_p[i] = e.g[3];
            for &(k, v) in &run {
                dp[k] += 0.5 * v;
            }
        }
        // p's second derivatives: run_j's Hessian in (s_j, psi_j, psi_j+1), weighted by
        // dU/dp summed over the intervals whose p it enters (in full after j, half at j).
        let mut later = 0.0;
        for j in (0..nn).rev() {
            let wgt = later + 0.5 * d_p[j];
            later += d_p[j];
            let pm = 0.5 * (x[j] + x[j + 1]);
            let (sn, cs) = pm.sin_cos();
            let sj = nn + 1 + j;
            let sp = -0.5 * self.h * sn * wgt;
            let pp = -0.25 * self.h * self.s(x, j) * cs * wgt;
            for k in [j, j + 1] {
                h[(sj, k)] += sp;
                h[(k, sj)] += sp;
                for l in [j, j + 1] {
                    h[(k, l)] += pp;
                }
            }
        }
        (g, h)
    }

    fn measure(&self, x: &DVector<f64>, iterations: usize, converged: bool) -> Revolution {
        let p = self.offsets(x);
        let (mut stretching, mut bending, mut bent, mut length) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..self.intervals {
            let sin_mid = (0.5 * (x[i] + x[i + 1])).sin();
            let (a, b) = self.kernel(i, self.locals(x, i, p[i]), sin_mid);
            stretching += a;
            bending += b;
            let s = self.s(x, i);
            bent += s * (x[i + 1] - x[i]);
            length += s * self.h;
        }
        Revolution {
            overcurvature: self.c(x) * self.ribbon.mid_radius_mm,
            stretching,
            bending,
            cross_section_curvature_per_mm: bent / length,
            iterations,
            converged,
        }
    }
}

/// Step of the finite differences for unknown k: relative to its scale (1 for psi and s,
/// w for p_0, 1/R for c).
fn fd_step(p: &Profile, x: &DVector<f64>, k: usize) -> f64 {
    let nn = p.intervals;
    let scale = if k == 2 * nn + 1 {
        p.ribbon.width_mm
    } else if k == 2 * nn + 2 {
        1.0 / p.ribbon.mid_radius_mm
    } else {
        1.0
    };
    1e-5 * x[k].abs().max(scale)
}

/// U's analytic gradient and Hessian beside their centred finite differences (of U, and of
/// the analytic gradient), at the start state moved by `perturb(k)` (c's move in units of
/// 1/R): (gradient, its differences, Hessian rows, their differences). For tests/theory.rs.
#[doc(hidden)]
#[allow(clippy::type_complexity)]
pub fn derivative_check(
    ribbon: &Ribbon,
    kappa_per_mm: &dyn Fn(f64) -> f64,
    intervals: usize,
    perturb: &dyn Fn(usize) -> f64,
) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let p = Profile::new(ribbon, kappa_per_mm, intervals);
    let mut x = p.start(None);
    for k in 0..p.n {
        let unit = if k + 1 == p.n {
            1.0 / ribbon.mid_radius_mm
        } else {
            1.0
        };
        x[k] += perturb(k) * unit;
    }
    let (g, h) = p.derivatives(&x);
    let moved = |k: usize, e: f64| {
        let mut y = x.clone();
        y[k] += e;
        y
    };
    let mut g_fd = Vec::new();
    let mut h_fd = Vec::new();
    for k in 0..p.n {
        let e = fd_step(&p, &x, k);
        let (a, b) = (moved(k, e), moved(k, -e));
        g_fd.push((p.energy(&a) - p.energy(&b)) / (2.0 * e));
        let col = (p.derivatives(&a).0 - p.derivatives(&b).0) / (2.0 * e);
        h_fd.push(col.iter().copied().collect());
    }
    let rows = (0..p.n)
        .map(|k| h.row(k).iter().copied().collect())
        .collect();
    (g.iter().copied().collect(), g_fd, rows, h_fd)
}
