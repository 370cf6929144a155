//! The phase diagram of a sweep: every solved ribbon on the paper's (R t kappa^2, kappa w)
//! plane (Fig. 2a), coloured by its regime, over the transition model's boundaries
//! (eq. trans1 and eq. trans2 at the calibrated constants).

use crate::predict::analytic::CALIBRATION;
use crate::report::charts::{phase_chart, Point};
use crate::theory::transitions::Regime;

/// One solved ribbon on the phase plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSample {
    /// kappa w, the vertical axis.
    pub kappa_w: f64,
    /// R t kappa^2, the horizontal axis.
    pub rtk2: f64,
    /// The measured overcurvature, when the solve has one.
    pub lambda: Option<f64>,
    /// The regime the solved shape was classified as.
    pub regime: Regime,
    /// Whether the solve converged.
    pub converged: bool,
}

/// The phase diagram of `samples` as SVG.
pub fn phase_svg(samples: &[PhaseSample]) -> String {
    let points: Vec<Point> = samples
        .iter()
        .map(|s| Point {
            kappa_w: s.kappa_w,
            rtk2: s.rtk2,
            lambda: s.lambda,
            // A solve that did not converge has no reliable shape: drawn hollow.
            regime: s.converged.then_some(s.regime),
            label: String::new(),
        })
        .collect();
    phase_chart(&CALIBRATION, &points)
}
