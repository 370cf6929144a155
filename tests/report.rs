//! Report pictures are valid SVG/HTML of the promised size and show what they claim.

use ribbonfab::report::charts::{lambda_chart, phase_chart, revolution_curve, Point};
use ribbonfab::report::html::{page, Section};
use ribbonfab::report::shape::{shape_svg, ShapeView};
use ribbonfab::theory::transitions::{Calibration, Regime};

fn parse_size(svg: &str) -> (f64, f64, usize) {
    let doc = roxmltree::Document::parse(svg).expect("valid XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let w: f64 = root.attribute("width").unwrap().parse().unwrap();
    let h: f64 = root.attribute("height").unwrap().parse().unwrap();
    let polys = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "polygon")
        .count();
    (w, h, polys)
}

#[test]
fn charts_are_valid_svg() {
    let pts = vec![Point {
        kappa_w: std::f64::consts::PI / 2.0,
        rtk2: 0.5 * 100.0 * 0.157f64.powi(2),
        lambda: Some(1.0629),
        regime: Some(Regime::Toroidal),
        label: "half-ring".into(),
    }];
    let (w, h, _) = parse_size(&lambda_chart(&pts, &[]));
    assert_eq!((w, h), (640.0, 420.0));
    let cal = Calibration { k: 0.1, band: 2.0 };
    let svg = phase_chart(&cal, &pts);
    let (w, h, polys) = parse_size(&svg);
    assert_eq!((w, h), (640.0, 480.0));
    assert_eq!(polys, 3, "three regime regions");
}

#[test]
fn shape_view_has_three_views_of_every_face() {
    // A small tetrahedron-ish fan.
    let pos = [
        [0.0, 0.0, 0.0],
        [10.0, 0.0, 0.0],
        [0.0, 10.0, 0.0],
        [0.0, 0.0, 10.0],
    ];
    let faces = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]];
    let vals = [0.0, 1.0, 2.0, 3.0];
    let svg = shape_svg(
        &ShapeView {
            positions_mm: &pos,
            faces: &faces,
            face_value: &vals,
            value_label: "bending density",
        },
        "test",
    );
    let (_, _, polys) = parse_size(&svg);
    assert_eq!(polys, 12);
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let scale_bar = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "text")
        .filter_map(|n| n.text())
        .any(|t| t.trim().ends_with(" mm"));
    assert!(scale_bar, "scale bar label");
}

#[test]
fn html_is_self_contained() {
    let s = Section {
        heading: "a <b>".into(),
        rows: vec![("lambda".into(), "1.06".into())],
        figures: vec![
            "<?xml version=\"1.0\"?><svg xmlns=\"http://www.w3.org/2000/svg\"></svg>".into(),
        ],
        notes: vec![],
    };
    let h = page("r & d", &[s]);
    assert!(h.starts_with("<!DOCTYPE html>"));
    assert!(h.contains("a &lt;b&gt;") && h.contains("r &amp; d"));
    assert!(!h.contains("<?xml"));
    assert!(!h.contains("http://") || !h.contains("src=\"http"));
    assert!(!h.contains("<script"));
}

/// The lambda chart's finite-thickness curve is the surface of revolution of the ribbon: at
/// the reference half-ring it passes through that model's 1.06246 (kappa w = pi/2) and 1.26309
/// (pi), below eq. (lambda), and the chart draws it as one more line with its legend.
#[test]
fn lambda_chart_draws_the_ribbon_s_own_thickness_curve() {
    use ribbonfab::theory::revolution::Ribbon;
    use std::f64::consts::PI;
    let ribbon = Ribbon {
        mid_radius_mm: 100.0,
        width_mm: 10.0,
        thickness_mm: 0.5,
        poisson: 0.5,
    };
    let curve = revolution_curve(&ribbon, 2.0 * PI, 48);
    let at = |kw: f64| {
        curve
            .iter()
            .find(|p| (p.0 - kw).abs() < 1e-9)
            .map(|p| p.1)
            .unwrap()
    };
    assert!((at(PI / 2.0) - 1.06246).abs() < 1e-4);
    assert!((at(PI) - 1.26309).abs() < 1e-4);
    // Below eq. (lambda) all the way, and rising to the closed torus.
    assert!(curve.len() >= 40, "{} of 48 converged", curve.len());
    for w in curve.windows(2) {
        assert!(w[1].1 > w[0].1, "{:?}", w);
    }
    for &(kw, l) in &curve {
        assert!(l < ribbonfab::theory::overcurvature(kw), "kappa w = {kw}");
    }
    let lines = |svg: &str| {
        roxmltree::Document::parse(svg)
            .unwrap()
            .descendants()
            .filter(|n| n.tag_name().name() == "polyline")
            .count()
    };
    let (with, without) = (lambda_chart(&[], &curve), lambda_chart(&[], &[]));
    assert_eq!(lines(&with), lines(&without) + 1);
    assert!(with.contains("surface of revolution at this t"));
    // The curves rise to the upper right, so the legend's card moves to the upper left.
    let doc = roxmltree::Document::parse(&with).unwrap();
    let card = doc
        .descendants()
        .find(|n| n.tag_name().name() == "rect" && n.attribute("fill-opacity").is_some())
        .unwrap();
    let x: f64 = card.attribute("x").unwrap().parse().unwrap();
    let y: f64 = card.attribute("y").unwrap().parse().unwrap();
    assert!(x < 320.0 && y < 210.0, "legend at ({x}, {y})");
}
