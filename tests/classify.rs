//! The regime classifier on synthetic bending-density profiles.

use ribbonfab::predict::classify::{classify, FaceSample};
use ribbonfab::theory::transitions::Regime;
use std::f64::consts::TAU;

fn ring(profile: impl Fn(f64) -> f64, n: usize) -> Vec<FaceSample> {
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64 * TAU;
            FaceSample {
                theta_rad: t,
                area_mm2: 1.0,
                bending_density: profile(t),
            }
        })
        .collect()
}

#[test]
fn smooth_ring_is_toroidal() {
    let f = ring(|t| 1.0 + 0.1 * (3.0 * t).cos(), 2000);
    let c = classify(&f, 0.0, TAU, true, 120, 10.0, 1.0, 0.1);
    assert_eq!(c.regime, Regime::Toroidal);
    assert_eq!(c.facets, None);
}

#[test]
fn five_corners_make_five_facets() {
    // Sharp Gaussian peaks at 5 equally spaced angles over a small background.
    let f = ring(
        |t| {
            let mut v = 0.05;
            for k in 0..5 {
                let c = (k as f64 + 0.3) * TAU / 5.0;
                let d = (t - c + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0;
                v += (-(d / 0.03).powi(2)).exp();
            }
            v
        },
        3000,
    );
    let c = classify(&f, 0.0, TAU, true, 180, 0.1, 1.0, 0.1);
    assert_eq!(c.regime, Regime::Faceted);
    assert_eq!(c.facets, Some(5));
    // Corners where we put them.
    for (k, t) in c.corners_rad.iter().enumerate() {
        let want = (k as f64 + 0.3) * TAU / 5.0;
        assert!((t - want).abs() < TAU / 180.0 * 1.5, "{t} vs {want}");
    }
    // Same corners but stretching-dominated energy: intermediate.
    let c = classify(&f, 0.0, TAU, true, 180, 5.0, 1.0, 0.1);
    assert_eq!(c.regime, Regime::Intermediate);
    assert_eq!(c.facets, None);
    assert_eq!(c.corners_rad.len(), 5);
    // Corners closer than the separation merge into one.
    let c = classify(&f, 0.0, TAU, true, 180, 0.1, 1.0, 1.3);
    // Equal peaks 2 pi/5 = 1.257 rad apart with a 1.3 rad separation: the first is kept, its
    // neighbours on both sides are suppressed, the next one survives: 2 of 5.
    assert_eq!(c.facets, Some(2));
}

#[test]
fn arc_sections_are_corners_plus_one() {
    let n = 2000;
    let span = std::f64::consts::PI;
    let f: Vec<FaceSample> = (0..n)
        .map(|i| {
            let t = -span / 2.0 + (i as f64 + 0.5) / n as f64 * span;
            let v = 0.02 + (-(t / 0.02).powi(2)).exp() + (-((t - 1.0) / 0.02).powi(2)).exp();
            FaceSample {
                theta_rad: t,
                area_mm2: 1.0,
                bending_density: v,
            }
        })
        .collect();
    let c = classify(&f, -span / 2.0, span, false, 150, 0.0, 1.0, 0.1);
    assert_eq!(c.facets, Some(3));
}
