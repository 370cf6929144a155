//! The paper's analytic predictions for one ribbon, side by side with the solver's.

use crate::shell::Problem;
use crate::theory::transitions::{self, Calibration, Regime};
use crate::theory::{facet_angle_rad, overcurvature};
use serde::{Deserialize, Serialize};

/// The transition model's constants fitted to the solver sweeps (half-rings, R/w = 10,
/// 3500 triangles, 7000 at kappa w = 12; eight sweeps merged, 99 rows: the sweeps, their
/// boundary points and the fit are in `docs/calibration.md`): `X_b = kappa w
/// sqrt(f(kappa w)) / k`, faceted below X_b, intermediate up to `band * X_b`. k is the
/// geometric mean of `Y sqrt(f(Y)) / X_b` over the ten boundary points from kappa w = 0.25
/// to 12, which the model matches to within a factor 1.32; it implies eq. trans1's
/// c1 = 3.40 and eq. trans2's c2 = 0.427 (`Calibration::c1`, `c2`).
pub const CALIBRATION: Calibration = Calibration {
    k: 0.123,
    band: 2.37,
};

/// The analytic model's view of a ribbon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analytic {
    /// kappa w.
    pub kappa_w: f64,
    /// R t kappa^2, the phase diagram's other axis.
    pub rtk2: f64,
    /// eq. (lambda).
    pub lambda: f64,
    /// lambda of the best surface of revolution at this R, w, t, nu and kappa(u)
    /// ([`crate::theory::revolution`]): eq. (energy) in full, where eq. (lambda) keeps only
    /// the R >> w hoop stretching. None for a closed ring, which cannot overcurve, and where
    /// the reduction does not converge (past the closed torus, or thin and tightly curved).
    pub lambda_revolution: Option<f64>,
    /// eq. (theta).
    pub theta_c_rad: f64,
    /// theta_c in degrees.
    pub theta_c_deg: f64,
    /// theta0/theta_c (arc) or 2 pi/theta_c (ring), unrounded.
    pub sides: f64,
    /// eq. (trans1): w1 = c1 (t R / kappa)^(1/3), c1 from the calibration (`Calibration::c1`).
    pub transition_width_small_mm: f64,
    /// eq. (trans2): w = c2 t R kappa, c2 from the calibration (`Calibration::c2`).
    pub transition_width_large_mm: f64,
    /// The regime the calibrated transition model predicts.
    pub regime: Regime,
    /// The faceted boundary X_b at this kappa w (`transitions::boundary_x`).
    pub faceted_below_rtk2: f64,
    /// What to change to move regime, at fixed R, w and kappa: the ribbon is faceted for
    /// t below `X_b / (R kappa^2)` ...
    pub faceted_below_thickness_mm: f64,
    /// ... and toroidal for t above `band X_b / (R kappa^2)` (X = R t kappa^2 is linear in t).
    pub toroidal_above_thickness_mm: f64,
}

/// Evaluate the analytic model of `problem` (kappa at the midline for the closed forms).
pub fn analytic(problem: &Problem) -> Analytic {
    let Problem {
        mid_radius_mm,
        width_mm,
        thickness_mm,
        span,
        ..
    } = *problem;
    let kappa_per_mm = problem.kappa.at(mid_radius_mm, 0.0);
    let kw = kappa_per_mm * width_mm;
    let rtk2 = mid_radius_mm * thickness_mm * kappa_per_mm * kappa_per_mm;
    let tc = facet_angle_rad(mid_radius_mm, width_mm);
    let cal = CALIBRATION;
    let xb = transitions::boundary_x(&cal, kw);
    let r_kappa2 = mid_radius_mm * kappa_per_mm * kappa_per_mm;
    let lambda_revolution = problem
        .toroidal_state()
        .filter(|r| r.converged)
        .map(|r| r.overcurvature);
    Analytic {
        kappa_w: kw,
        rtk2,
        lambda: overcurvature(kw),
        lambda_revolution,
        theta_c_rad: tc,
        theta_c_deg: tc.to_degrees(),
        sides: span.angle_rad() / tc,
        transition_width_small_mm: transitions::transition_width_small_mm(
            &cal,
            thickness_mm,
            mid_radius_mm,
            kappa_per_mm,
        ),
        transition_width_large_mm: transitions::transition_width_large_mm(
            &cal,
            thickness_mm,
            mid_radius_mm,
            kappa_per_mm,
        ),
        regime: transitions::regime_beside(&cal, rtk2, xb),
        faceted_below_rtk2: xb,
        faceted_below_thickness_mm: xb / r_kappa2,
        toroidal_above_thickness_mm: cal.band * xb / r_kappa2,
    }
}

/// How far the ribbon sits above the faceted boundary: `ln(X / X_b)` (0 on the boundary,
/// `ln band` at the toroidal edge of the intermediate band). The nucleation strategy uses it.
pub fn boundary_distance(a: &Analytic) -> f64 {
    (a.rtk2 / a.faceted_below_rtk2).ln()
}

/// Whether the calibrated model puts the ribbon beyond the intermediate band, on its
/// toroidal side: no facets to nucleate there, one start is enough.
pub fn beyond_band(a: &Analytic) -> bool {
    boundary_distance(a) >= CALIBRATION.band.ln()
}
