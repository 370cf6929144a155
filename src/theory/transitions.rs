//! Shape transitions between the bending-dominated (toroidal) and stretching-dominated
//! (faceted) regimes, "Shape transitions" in the paper.
//!
//! The paper balances the corner bending energy of the faceted state, `U_B ~ t^2 kappa^2`
//! (eq. bending), against the stretching energy of the toroidal state, and evaluates the
//! latter in two limits: `w^6 kappa^4 / R^2` for `kappa w < 1` (eq. toroid) and `w^2 / R^2`
//! for `kappa w ~ 1` (eq. toroid2). That gives the transition widths
//! - `w1 ~ (t R / kappa)^(1/3)` (eq. trans1): on the plane `X = R t kappa^2`, `Y = kappa w`
//!   the line `X = (Y / c1)^3`, slope 3 in `d ln X / d ln Y`;
//! - `w ~ t R kappa` (eq. trans2): the line `X = Y / c2`, slope 1.
//!
//! Here the same balance is made with the toroidal stretching energy itself rather than its
//! limits: `U_S = (w / R)^2 f(kappa w)`, with `f` the mean squared hoop strain of the
//! toroidal ansatz at the optimal overcurvature (eq. lambda and the strain after
//! eq. curvatures; [`toroidal_stretching`]). Setting `U_S = (t kappa k)^2` gives one
//! boundary,
//!
//! `X_b(Y) = Y sqrt(f(Y)) / k`,
//!
//! with a single prefactor `k`. It contains both of the paper's laws: `f -> Y^4 / 100800`
//! as `Y -> 0` gives eq. trans1 with `c1^3 = sqrt(100800) k`, and `f -> 1/12` (the strain
//! of a straight tube, `u / R`) gives eq. trans2 with `c2 = sqrt(12) k`. What it adds is
//! where the second takes over: `f` keeps growing about as fast as `Y^4` (local slope 3.0
//! to 3.4) up to the closed torus at `kappa w = 2 pi`, and saturates only beyond, where
//! the slope drops to about 1. Ribbons below X_b (thin, wide) are faceted; above it they are
//! intermediate up to `band * X_b`, and toroidal beyond. `k` and `band` are
//! [`Calibration`] values fitted to solver sweeps.

/// Fitted constants of the transition model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// The boundary is `X_b = kappa w sqrt(f(kappa w)) / k` (see the module docs).
    pub k: f64,
    /// The intermediate band spans `X_b .. band * X_b` above the faceted boundary X_b.
    pub band: f64,
}

/// `f(Y) / Y^4` as `Y -> 0`: the Gram determinant of `u` and `-u^3/6` over the unit width,
/// divided by `<u^2> = 1/12`.
pub(crate) const SMALL_KW_STRETCHING: f64 = 1.0 / 100_800.0;

/// `f(Y)` as `Y -> infinity` on average: `<u^2> = 1/12` over the unit width.
pub(crate) const LARGE_KW_STRETCHING: f64 = 1.0 / 12.0;

impl Calibration {
    /// eq. trans1's prefactor implied by `k`: `w1 = c1 (t R / kappa)^(1/3)`.
    pub fn c1(&self) -> f64 {
        (self.k / SMALL_KW_STRETCHING.sqrt()).cbrt()
    }

    /// eq. trans2's prefactor implied by `k`: `w = c2 t R kappa`.
    pub fn c2(&self) -> f64 {
        self.k / LARGE_KW_STRETCHING.sqrt()
    }
}

/// The paper's regimes (Fig. 2a).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Regime {
    /// Bending-dominated: a torus-like surface of revolution (eq. lambda).
    Toroidal,
    /// Between the two, beside the boundary.
    Intermediate,
    /// Stretching-dominated: developable facets (eq. theta).
    Faceted,
}

impl std::fmt::Display for Regime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Regime::Toroidal => "toroidal",
            Regime::Intermediate => "intermediate",
            Regime::Faceted => "faceted",
        })
    }
}

/// `f(kappa w) = (R / w)^2 U_S` of the toroidal state: the mean over the width of the
/// squared hoop strain `eps(u) = (lambda sin(kappa u) / kappa - u) / R` (after
/// eq. curvatures) at the lambda that minimises it (eq. lambda), in the small-strain limit
/// `R >> w`.
///
/// With `s = sin(Y x) / Y` on the unit width `x in [-1/2, 1/2]`, the minimum over lambda of
/// `<(lambda s - x)^2>` is the Gram determinant `<x^2><s^2> - <x s>^2` over `<s^2>`. Written
/// with `p = (s - x) / Y^2` the determinant is `Y^4 (<x^2><p^2> - <x p>^2)`, which has no
/// cancellation as `Y -> 0` (p is evaluated from its series where `Y x` is small).
/// The means are composite Simpson sums over 2048 intervals; they match the closed form to
/// 1e-10 (relative) from kappa w = 1 to 12 (`tests/theory.rs`).
pub fn toroidal_stretching(kappa_w: f64) -> f64 {
    let y = kappa_w.abs();
    if y == 0.0 {
        return 0.0;
    }
    let p = |x: f64| -> f64 {
        let z = y * x;
        if z.abs() < 0.1 {
            // (sin z - z) / z^3 * x^3, to z^8 (truncation below 1e-16 relative).
            let z2 = z * z;
            x.powi(3)
                * (-1.0 / 6.0 + z2 * (1.0 / 120.0 + z2 * (-1.0 / 5040.0 + z2 * (1.0 / 362_880.0))))
        } else {
            (z.sin() / y - x) / (y * y)
        }
    };
    const N: usize = 2048;
    let h = 1.0 / N as f64;
    let (mut xx, mut pp, mut xp, mut ss) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..=N {
        let x = -0.5 + i as f64 * h;
        let wgt = if i == 0 || i == N {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let pv = p(x);
        let s = x + y * y * pv;
        xx += wgt * x * x;
        pp += wgt * pv * pv;
        xp += wgt * x * pv;
        ss += wgt * s * s;
    }
    let scale = h / 3.0;
    let (xx, pp, xp, ss) = (xx * scale, pp * scale, xp * scale, ss * scale);
    (y.powi(4) * (xx * pp - xp * xp) / ss).max(0.0)
}

/// eq. trans1: `w1 = c1 (t R / kappa)^(1/3)`.
pub fn transition_width_small_mm(
    cal: &Calibration,
    thickness_mm: f64,
    mid_radius_mm: f64,
    kappa_per_mm: f64,
) -> f64 {
    cal.c1() * (thickness_mm * mid_radius_mm / kappa_per_mm).cbrt()
}

/// eq. trans2: `w = c2 t R kappa`, i.e. `X = Y / c2` on the phase plane.
pub fn transition_width_large_mm(
    cal: &Calibration,
    thickness_mm: f64,
    mid_radius_mm: f64,
    kappa_per_mm: f64,
) -> f64 {
    cal.c2() * thickness_mm * mid_radius_mm * kappa_per_mm
}

/// The boundary's shape without its constant, `Y sqrt(f(Y))`: `X_b = unit_boundary_x / k`.
/// What the fit divides by X_b to estimate k, and what fixes the boundary's slope.
pub fn unit_boundary_x(kappa_w: f64) -> f64 {
    kappa_w.abs() * toroidal_stretching(kappa_w).sqrt()
}

/// The faceted boundary `X_b(Y) = Y sqrt(f(Y)) / k` on the phase plane (module docs).
pub fn boundary_x(cal: &Calibration, kappa_w: f64) -> f64 {
    unit_boundary_x(kappa_w) / cal.k
}

/// The local slope `d ln X_b / d ln Y` of the boundary at `kappa_w` (centred difference);
/// k drops out.
pub fn boundary_slope(kappa_w: f64) -> f64 {
    let h: f64 = 1e-3;
    let (lo, hi) = (kappa_w * (-h).exp(), kappa_w * h.exp());
    (unit_boundary_x(hi) / unit_boundary_x(lo)).ln() / (2.0 * h)
}

/// The regime the analytic model predicts for `X = R t kappa^2`, `Y = kappa w`.
pub fn regime(cal: &Calibration, rtk2: f64, kappa_w: f64) -> Regime {
    regime_beside(cal, rtk2, boundary_x(cal, kappa_w))
}

/// [`regime`] for a boundary `xb = boundary_x(cal, kappa_w)` already evaluated.
pub fn regime_beside(cal: &Calibration, rtk2: f64, xb: f64) -> Regime {
    if rtk2 < xb {
        Regime::Faceted
    } else if rtk2 < xb * cal.band {
        Regime::Intermediate
    } else {
        Regime::Toroidal
    }
}
