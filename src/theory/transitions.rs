//! Shape transitions between the bending-dominated (toroidal) and stretching-dominated
//! (faceted) regimes, "Shape transitions" in the paper.
//!
//! Balancing the corner bending energy of the faceted state, `U_B ~ t^2 kappa^2`
//! (eq. bending), against the stretching energy of the toroidal state (eq. toroid,
//! eq. toroid2) gives the transition widths
//! - `w1 ~ (t R / kappa)^(1/3)` for `kappa w < 1` (eq. trans1),
//! - `w ~ t R kappa` for `kappa w ~ 1` (eq. trans2).
//!
//! On the plane `X = R t kappa^2`, `Y = kappa w` these are the lines `X = Y^3 / c1^3`
//! (slope 3 in `d ln X / d ln Y`) and `X = Y / c2` (slope 1). Ribbons below the boundary
//! X_b (thin, wide) are faceted; above it they are intermediate up to `band * X_b`, and
//! toroidal beyond. The prefactors `c1`, `c2` and the band are not given by the scaling
//! argument: they are [`Calibration`] values fitted to solver sweeps.

/// Prefactors of the transition laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// `w1 = c1 (t R / kappa)^(1/3)`.
    pub c1: f64,
    /// `w = c2 t R kappa`, i.e. the line `X = Y / c2` on the phase plane.
    pub c2: f64,
    /// The intermediate band spans `X_b .. band * X_b` above the faceted boundary X_b.
    pub band: f64,
}

/// The paper's regimes (Fig. 2a).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Regime {
    Toroidal,
    Intermediate,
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

/// eq. trans1: `w1 = c1 (t R / kappa)^(1/3)`.
pub fn transition_width_small_mm(
    cal: &Calibration,
    thickness_mm: f64,
    mid_radius_mm: f64,
    kappa_per_mm: f64,
) -> f64 {
    cal.c1 * (thickness_mm * mid_radius_mm / kappa_per_mm).cbrt()
}

/// eq. trans2: `w = c2 t R kappa`, i.e. `X = Y / c2` on the phase plane.
pub fn transition_width_large_mm(
    cal: &Calibration,
    thickness_mm: f64,
    mid_radius_mm: f64,
    kappa_per_mm: f64,
) -> f64 {
    cal.c2 * thickness_mm * mid_radius_mm * kappa_per_mm
}

/// The boundary `X_b(Y)` on the phase plane: the smaller of the two laws' X, i.e. the
/// slope-3 law below the crossover `Y* = sqrt(c1^3 / c2)` and the slope-1 law above it.
pub fn boundary_x(cal: &Calibration, kappa_w: f64) -> f64 {
    let y = kappa_w;
    let small = y.powi(3) / cal.c1.powi(3);
    let large = y / cal.c2;
    small.min(large)
}

/// The regime the analytic model predicts for `X = R t kappa^2`, `Y = kappa w`.
pub fn regime(cal: &Calibration, rtk2: f64, kappa_w: f64) -> Regime {
    let xb = boundary_x(cal, kappa_w);
    if rtk2 < xb {
        Regime::Faceted
    } else if rtk2 < xb * cal.band {
        Regime::Intermediate
    } else {
        Regime::Toroidal
    }
}
