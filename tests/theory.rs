//! The paper's closed forms against values computed by hand.

use ribbonfab::theory::timoshenko::{Bilayer, Layer};
use ribbonfab::theory::{facet_angle_rad, overcurvature};
use std::f64::consts::PI;

#[test]
fn overcurvature_matches_the_paper() {
    // eq. (lambda): kappa w = pi gives 4/pi; kappa w -> 0 gives 1.
    assert!((overcurvature(PI) - 4.0 / PI).abs() < 1e-12);
    assert!((overcurvature(1e-6) - 1.0).abs() < 1e-9);
    // The series and the closed form agree where they meet.
    let x: f64 = 1.0001e-2;
    let closed = (4.0 * (0.5 * x).sin() - 2.0 * x * (0.5 * x).cos()) / (x - x.sin());
    assert!((overcurvature(x) - closed).abs() < 1e-7);
    // kappa w = pi/2: the issue quotes 1.0634 for the formula.
    assert!((overcurvature(PI / 2.0) - 1.0634).abs() < 5e-4);
}

#[test]
fn facet_angle_limits() {
    // theta_c -> 0 as w/R -> 0, like 4 sqrt(w / (2R)) ... and equals pi at R = 1.5 w... check
    // against the closed form directly at R/w = 3: arccos(5/7).
    let tc = facet_angle_rad(3.0, 1.0);
    assert!((tc - 2.0 * (5.0f64 / 7.0).acos()).abs() < 1e-12);
    // Small w/R: theta_c ~ 2 sqrt(2 w / R).
    let tc = facet_angle_rad(1000.0, 1.0);
    assert!((tc / (2.0 * (2.0f64 / 1000.0).sqrt()) - 1.0).abs() < 1e-3);
}

#[test]
fn timoshenko_equal_layers() {
    // m = n = 1: kappa = 6 de 4 / (h (12 + 2 * 2)) = 1.5 de / h.
    let b = Bilayer {
        first: Layer {
            thickness_mm: 0.1,
            young_mpa: 3.0,
        },
        second: Layer {
            thickness_mm: 0.1,
            young_mpa: 3.0,
        },
    };
    assert!((b.curvature_per_mm(0.1) - 1.5 * 0.1 / 0.2).abs() < 1e-12);
    assert!((b.mismatch_for(b.curvature_per_mm(0.037)) - 0.037).abs() < 1e-15);
    // Swapping the layers changes nothing.
    let a = Bilayer {
        first: Layer {
            thickness_mm: 0.15,
            young_mpa: 1.5,
        },
        second: Layer {
            thickness_mm: 0.05,
            young_mpa: 1500.0,
        },
    };
    let s = Bilayer {
        first: a.second,
        second: a.first,
    };
    assert!((a.gain_per_mm() - s.gain_per_mm()).abs() < 1e-12 * a.gain_per_mm());
}

#[test]
fn regime_bands_follow_the_calibrated_laws() {
    use ribbonfab::theory::transitions::{boundary_x, regime, Calibration, Regime};
    let cal = Calibration {
        c1: 3.0,
        c2: 10.0,
        band: 3.0,
    };
    // Below the crossover Y* = sqrt(c1^3/c2) = 1.64 the slope-3 law holds, above it slope 1.
    assert!((boundary_x(&cal, 0.3) - 0.001).abs() < 1e-15);
    assert!((boundary_x(&cal, 4.0) - 0.4).abs() < 1e-15);
    let d_ln =
        |y1: f64, y2: f64| (boundary_x(&cal, y2) / boundary_x(&cal, y1)).ln() / (y2 / y1).ln();
    assert!((d_ln(0.1, 0.2) - 3.0).abs() < 1e-12);
    assert!((d_ln(3.0, 6.0) - 1.0).abs() < 1e-12);
    assert_eq!(regime(&cal, 0.0009, 0.3), Regime::Faceted);
    assert_eq!(regime(&cal, 0.002, 0.3), Regime::Intermediate);
    assert_eq!(regime(&cal, 0.0031, 0.3), Regime::Toroidal);
}
