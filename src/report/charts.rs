//! The report's charts: lambda(kappa w) with the analytic line (eq. lambda) and the phase
//! diagram on the (R t kappa^2, kappa w) plane with the calibrated regime regions.

use super::plot::{Axis, Chart, Scale};
use crate::theory::overcurvature;
use crate::theory::revolution::{toroidal_state, Ribbon};
use crate::theory::transitions::{boundary_x, Calibration, Regime};
use rayon::prelude::*;
use std::f64::consts::PI;

/// A solver result placed on a chart.
#[derive(Debug, Clone)]
pub struct Point {
    /// kappa w, the phase diagram's horizontal axis.
    pub kappa_w: f64,
    /// R t kappa^2, its vertical axis.
    pub rtk2: f64,
    /// The solved overcurvature (eq. lambda), if any.
    pub lambda: Option<f64>,
    /// The solved regime; None draws the point hollow (no reliable shape).
    pub regime: Option<Regime>,
    /// Shown beside the point (empty for none).
    pub label: String,
}

/// Colour of a regime (the paper's Fig. 2a: blue, orange, green).
pub(crate) fn regime_colour(r: Regime) -> &'static str {
    match r {
        Regime::Toroidal => "#1f77b4",
        Regime::Intermediate => "#ff7f0e",
        Regime::Faceted => "#2ca02c",
    }
}

/// lambda(kappa w) of the best surface of revolution at a fixed R, w, t and nu (constant
/// kappa = kappa w / w): eq. (energy) in full where eq. (lambda) keeps only the R >> w hoop
/// stretching ([`crate::theory::revolution`]). `samples` points up to `max_kappa_w`; those
/// that do not converge are left out, so the curve stops where no torus is the shape.
pub fn revolution_curve(ribbon: &Ribbon, max_kappa_w: f64, samples: usize) -> Vec<(f64, f64)> {
    (1..=samples)
        .into_par_iter()
        .filter_map(|i| {
            let kw = max_kappa_w * i as f64 / samples as f64;
            let k = kw / ribbon.width_mm;
            let t = toroidal_state(ribbon, &|_| k);
            t.converged.then_some((kw, t.overcurvature))
        })
        .collect()
}

/// lambda against kappa w: the analytic curve, optionally the surface-of-revolution curve at
/// the ribbon's own thickness ([`revolution_curve`]), and the given solver points.
pub fn lambda_chart(points: &[Point], at_thickness: &[(f64, f64)]) -> String {
    let max_kw = points
        .iter()
        .map(|p| p.kappa_w)
        .fold(2.0 * PI, f64::max)
        .min(4.0 * PI);
    let mut c = Chart::new(
        "Overcurvature lambda(kappa w)",
        Axis {
            min: 0.0,
            max: max_kw * 1.05,
            scale: Scale::Linear,
            label: "kappa w (rad)".into(),
        },
        Axis {
            min: 0.0,
            max: 2.2,
            scale: Scale::Linear,
            label: "lambda".into(),
        },
        640.0,
        420.0,
    );
    let curve: Vec<(f64, f64)> = (0..=400)
        .map(|i| {
            let x = max_kw * 1.05 * i as f64 / 400.0;
            (x, overcurvature(x))
        })
        .collect();
    c.line(&curve, "black", 1.5, Some("eq. (lambda)"));
    if !at_thickness.is_empty() {
        c.line(
            at_thickness,
            "#1f77b4",
            1.5,
            Some("surface of revolution at this t"),
        );
    }
    let solved: Vec<(f64, f64)> = points
        .iter()
        .filter_map(|p| p.lambda.map(|l| (p.kappa_w, l)))
        .collect();
    c.markers(
        &solved,
        "#d62728",
        5.0,
        (!solved.is_empty()).then_some("solver"),
    );
    for p in points {
        if let Some(l) = p.lambda {
            c.note(p.kappa_w, l, &format!("{} ({:.4})", p.label, l));
        }
    }
    c.finish().to_string()
}

/// The phase diagram: kappa w against R t kappa^2 (log-log), regions from the calibrated
/// boundary, and the given points coloured by their solved regime.
pub fn phase_chart(cal: &Calibration, points: &[Point]) -> String {
    let (ymin, ymax) = (0.05, 4.0 * PI * 1.2);
    let mut xmin: f64 = 1e-4;
    let mut xmax: f64 = 1e2;
    for p in points {
        if p.rtk2 > 0.0 {
            xmin = xmin.min(p.rtk2 / 3.0);
            xmax = xmax.max(p.rtk2 * 3.0);
        }
    }
    let mut c = Chart::new(
        "Phase diagram (shading: the calibrated model, eq. trans1 and trans2)",
        Axis {
            min: xmin,
            max: xmax,
            scale: Scale::Log10,
            label: "R t kappa^2".into(),
        },
        Axis {
            min: ymin,
            max: ymax,
            scale: Scale::Log10,
            label: "kappa w".into(),
        },
        640.0,
        480.0,
    );
    let ys: Vec<f64> = (0..=200)
        .map(|i| ymin * (ymax / ymin).powf(i as f64 / 200.0))
        .collect();
    let lo: Vec<(f64, f64)> = ys.iter().map(|&y| (boundary_x(cal, y), y)).collect();
    let hi: Vec<(f64, f64)> = lo.iter().map(|&(x, y)| (x * cal.band, y)).collect();
    // Faceted: left of the low edge; toroidal: right of the high edge.
    let mut faceted = vec![(xmin, ymin)];
    faceted.extend(lo.iter().map(|&(x, y)| (x.max(xmin), y)));
    faceted.push((xmin, ymax));
    let mut band: Vec<(f64, f64)> = lo.clone();
    band.extend(hi.iter().rev().cloned());
    let mut toroidal: Vec<(f64, f64)> = hi.iter().map(|&(x, y)| (x.min(xmax), y)).collect();
    toroidal.push((xmax, ymax));
    toroidal.push((xmax, ymin));
    c.region(
        &faceted,
        regime_colour(Regime::Faceted),
        0.25,
        Some("model: faceted"),
    );
    c.region(
        &band,
        regime_colour(Regime::Intermediate),
        0.25,
        Some("model: intermediate band"),
    );
    c.region(
        &toroidal,
        regime_colour(Regime::Toroidal),
        0.25,
        Some("model: toroidal"),
    );
    for r in [Regime::Toroidal, Regime::Intermediate, Regime::Faceted] {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.regime == Some(r))
            .map(|p| (p.rtk2, p.kappa_w))
            .collect();
        if !pts.is_empty() {
            let label = format!("solver: {r}");
            c.markers(&pts, regime_colour(r), 5.0, Some(&label));
        }
    }
    let unsolved: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.regime.is_none())
        .map(|p| (p.rtk2, p.kappa_w))
        .collect();
    c.markers(
        &unsolved,
        "white",
        5.0,
        (!unsolved.is_empty()).then_some("not converged"),
    );
    if points.len() <= 12 {
        for p in points {
            c.note(p.rtk2, p.kappa_w, &p.label);
        }
    }
    c.finish().to_string()
}
