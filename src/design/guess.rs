//! First guesses from the paper's closed forms: eq. lambda inverted for a torus segment,
//! eq. theta inverted for a polygon with the calibrated transition model (eq. trans1 and
//! eq. trans2 in one law, [`crate::theory::transitions`]) placing the ribbon inside the
//! faceted regime.

use crate::predict::analytic::CALIBRATION;
use crate::theory::overcurvature_at_thickness;
use crate::theory::transitions::boundary_x;
use std::f64::consts::{PI, TAU};

/// How far above the toroidal edge of the intermediate band a torus is placed: `R t kappa^2
/// >= TOROIDAL_MARGIN band X_b`.
pub const TOROIDAL_MARGIN: f64 = 2.0;

/// How far below the faceted boundary a polygon is placed: `R t kappa^2 <= X_b /
/// FACETED_MARGIN`.
pub const FACETED_MARGIN: f64 = 2.0;

/// The kappa w a torus is given when the limits allow it: wide enough that the ribbon
/// overcurves visibly (lambda = 1.056), narrow enough to stay far from faceting.
pub const TORUS_KAPPA_W: f64 = 1.5;

/// The kappa w range a polygon's facets are chosen in: from the paper's faceted examples
/// (pi) to a cross-section rolled once around its tube (2 pi).
pub const POLYGON_KAPPA_W: [f64; 2] = [PI, TAU];

/// The ribbon's design variables.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Params {
    /// R.
    pub mid_radius_mm: f64,
    /// w.
    pub width_mm: f64,
    /// theta0 in degrees; `None` for a closed ring.
    pub opening_deg: Option<f64>,
    /// kappa (the route is asked for this at the midline).
    pub kappa_per_mm: f64,
}

/// The largest kappa w at which a ribbon of this R, t and kappa is still
/// `TOROIDAL_MARGIN` above the intermediate band, at most `cap`: X_b grows with kappa w,
/// so the condition is a bisection on it.
pub fn toroidal_kappa_w(mid_radius_mm: f64, thickness_mm: f64, kappa: f64, cap: f64) -> f64 {
    let x = mid_radius_mm * thickness_mm * kappa * kappa;
    let ok = |y: f64| x >= TOROIDAL_MARGIN * CALIBRATION.band * boundary_x(&CALIBRATION, y);
    if ok(cap) {
        return cap;
    }
    let (mut lo, mut hi) = (0.0, cap);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// eq. lambda inverted: the reference ribbon whose torus has midline radius `midline_mm`
/// (R / lambda) and subtends `arc_deg` (lambda theta0), for kappa w = `kappa_w` at thickness
/// `t` (lambda with its thickness correction). A closed ring cannot overcurve: R is the
/// midline radius.
pub fn torus(
    midline_mm: f64,
    arc_deg: Option<f64>,
    kappa: f64,
    kappa_w: f64,
    thickness_mm: f64,
) -> Params {
    let lambda = match arc_deg {
        Some(_) => overcurvature_at_thickness(kappa_w, thickness_mm * kappa),
        None => 1.0,
    };
    Params {
        mid_radius_mm: midline_mm * lambda,
        width_mm: kappa_w / kappa,
        opening_deg: arc_deg.map(|a| a / lambda),
        kappa_per_mm: kappa,
    }
}

/// eq. theta inverted: the R/w at which a closed ring's facet angle theta_c is 2 pi / sides.
/// `sides` may be fractional (the correction moves it between integers).
pub fn r_over_w(sides: f64) -> f64 {
    let c = (PI / sides).cos();
    (1.0 + c) / (2.0 * (1.0 - c))
}

/// `X / X_b` of a ring (the faceted boundary at 1): `k t kappa w (R/w)^2 / (R sqrt f)`.
pub fn boundary_ratio(mid_radius_mm: f64, width_mm: f64, thickness_mm: f64, kappa_w: f64) -> f64 {
    let kappa = kappa_w / width_mm;
    mid_radius_mm * thickness_mm * kappa * kappa / boundary_x(&CALIBRATION, kappa_w)
}

/// The smallest R at which a ring of `R/w = rw` and thickness t is `FACETED_MARGIN` below the
/// faceted boundary at `kappa_w`: `X / X_b` falls as 1 / R at fixed R/w.
pub fn faceted_min_radius_mm(rw: f64, thickness_mm: f64, kappa_w: f64) -> f64 {
    // X/X_b at R = 1 mm (w = 1/rw) times R is X/X_b at R.
    FACETED_MARGIN * boundary_ratio(1.0, 1.0 / rw, thickness_mm, kappa_w)
}
