//! The regime classifier on synthetic bending-density profiles.

use ribbonfab::predict::classify::{classify, classify_columns, FaceSample};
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
    assert_eq!(c.corners_rad.len(), 2);
    // Two straight tubes cannot close a ring: two corners are defects, not two facets.
    assert_eq!(c.regime, Regime::Intermediate);
    assert_eq!(c.facets, None);
}

/// A ring with one or two sharp corners over a small background is no polygon (straight
/// tubes close into a ring only as three or more); three corners are a triangle.
#[test]
fn a_ring_needs_three_corners_to_be_faceted() {
    for (count, facets) in [(1, None), (2, None), (3, Some(3))] {
        let f = ring(
            |t| {
                let mut v = 0.05;
                for k in 0..count {
                    let c = (k as f64 + 0.3) * TAU / count as f64;
                    let d = (t - c + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0;
                    v += (-(d / 0.03).powi(2)).exp();
                }
                v
            },
            3000,
        );
        let c = classify(&f, 0.0, TAU, true, 180, 0.1, 1.0, 0.1);
        assert_eq!(c.corners_rad.len(), count);
        assert_eq!(c.facets, facets, "{count} corners");
        let regime = if facets.is_some() {
            Regime::Faceted
        } else {
            Regime::Intermediate
        };
        assert_eq!(c.regime, regime, "{count} corners");
    }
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

/// On a graded mesh the classifier bins by the mesh's own columns: five corners, each under
/// a cluster of narrow columns, are five facets, though the narrow columns around them
/// outnumber the wide ones (a count-based median would sit in a corner's flank and hide
/// them), and their thetas are the peak columns'.
#[test]
fn graded_columns_show_their_corners_and_a_width_weighted_median() {
    let corners: Vec<f64> = (0..5).map(|k| (k as f64 + 0.3) * TAU / 5.0).collect();
    let near = |t: f64| {
        corners
            .iter()
            .map(|c| ((t - c + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0).abs())
            .fold(f64::INFINITY, f64::min)
    };
    // Columns 0.002 rad wide within 0.06 of a corner, up to 0.1 wide elsewhere.
    let mut edges = vec![0.0];
    while *edges.last().unwrap() < TAU - 1e-9 {
        let t: f64 = *edges.last().unwrap();
        // Wide columns shrink as they approach a corner's zone, so none spans a corner.
        let h: f64 = if near(t) < 0.06 {
            0.002
        } else {
            (near(t) - 0.058).clamp(0.002, 0.1)
        };
        edges.push((t + h).min(TAU));
    }
    let narrow = edges.windows(2).filter(|w| w[1] - w[0] < 0.01).count();
    assert!(2 * narrow > edges.len(), "most columns are narrow");
    let faces: Vec<FaceSample> = edges
        .windows(2)
        .map(|w| {
            let t = 0.5 * (w[0] + w[1]);
            FaceSample {
                theta_rad: t,
                area_mm2: w[1] - w[0],
                bending_density: 0.05 + (-(near(t) / 0.04).powi(2)).exp(),
            }
        })
        .collect();
    let c = classify_columns(&faces, &edges, true, 0.1, 1.0, 0.3);
    assert_eq!(c.facets, Some(5), "{:?}", c.corners_rad);
    for (found, want) in c.corners_rad.iter().zip(&corners) {
        assert!((found - want).abs() < 0.003, "{found} vs {want}");
    }
}
