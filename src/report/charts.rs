//! The report's charts: lambda(kappa w) with the analytic line (eq. lambda) and the phase
//! diagram on the (R t kappa^2, kappa w) plane with the calibrated regime regions; a
//! ribbon's prediction over its material's strain range is drawn on both, as a band along
//! lambda and as a segment on the phase plane.

use super::plot::{Axis, Chart, Scale};
use crate::predict::uncertainty::Uncertainty;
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

/// A ribbon at one end of its material's strain range (or at its nominal strain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct End {
    /// kappa w.
    pub kappa_w: f64,
    /// R t kappa^2.
    pub rtk2: f64,
    /// The solved overcurvature there, if any.
    pub lambda: Option<f64>,
    /// The solved regime there.
    pub regime: Regime,
}

/// A ribbon's prediction over its material's strain range, [low, nominal, high]: drawn as a
/// band along the lambda curve and as a segment on the phase plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The low-curvature end, the nominal strain, the high-curvature end.
    pub ends: [End; 3],
}

/// Colour of the strain ranges.
pub const RANGE_COLOUR: &str = "#9467bd";

impl Range {
    /// The range of a ribbon whose nominal prediction is `nominal`, from its record's
    /// `uncertainty`. The thickness is the same G-code's at every end, so kappa w scales
    /// as kappa and R t kappa^2 as its square.
    pub fn of(u: &Uncertainty, nominal: &Point) -> Range {
        let k_nom = u.kappa_per_mm[1];
        let ends = std::array::from_fn(|i| {
            let ratio = if k_nom != 0.0 {
                u.kappa_per_mm[i] / k_nom
            } else {
                1.0
            };
            End {
                kappa_w: nominal.kappa_w * ratio,
                rtk2: nominal.rtk2 * ratio * ratio,
                lambda: u.overcurvature[i],
                regime: u.regimes[i],
            }
        });
        Range { ends }
    }
}

/// The lambda chart's axes, `[[kappa w min, max], [lambda min, max]]`: kappa w up to the
/// largest point or range end (at least 2 pi, at most 4 pi), plus 5%.
pub fn lambda_axes(points: &[Point], ranges: &[Range]) -> [[f64; 2]; 2] {
    let max_kw = points
        .iter()
        .map(|p| p.kappa_w)
        .chain(ranges.iter().flat_map(|r| r.ends.map(|e| e.kappa_w)))
        .fold(2.0 * PI, f64::max)
        .min(4.0 * PI);
    [[0.0, max_kw * 1.05], [0.0, 2.2]]
}

/// The phase diagram's axes, `[[R t kappa^2 min, max], [kappa w min, max]]` (both log):
/// R t kappa^2 over 1e-4..1e2, widened to a factor 3 beyond every point and range end.
pub fn phase_axes(points: &[Point], ranges: &[Range]) -> [[f64; 2]; 2] {
    let mut x: [f64; 2] = [1e-4, 1e2];
    let ends = ranges.iter().flat_map(|r| r.ends.map(|e| e.rtk2));
    for v in points.iter().map(|p| p.rtk2).chain(ends) {
        if v > 0.0 {
            x = [x[0].min(v / 3.0), x[1].max(v * 3.0)];
        }
    }
    [x, [0.05, 4.0 * PI * 1.2]]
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
    lambda_chart_with_ranges(points, &[], at_thickness)
}

/// [`lambda_chart`] with each range drawn as a band through its ends' solved lambda (low,
/// nominal, high), under the solver points.
pub fn lambda_chart_with_ranges(
    points: &[Point],
    ranges: &[Range],
    at_thickness: &[(f64, f64)],
) -> String {
    let [[x0, x1], [y0, y1]] = lambda_axes(points, ranges);
    let mut c = Chart::new(
        "Overcurvature lambda(kappa w)",
        Axis {
            min: x0,
            max: x1,
            scale: Scale::Linear,
            label: "kappa w (rad)".into(),
        },
        Axis {
            min: y0,
            max: y1,
            scale: Scale::Linear,
            label: "lambda".into(),
        },
        640.0,
        420.0,
    );
    let curve: Vec<(f64, f64)> = (0..=400)
        .map(|i| {
            let x = x1 * i as f64 / 400.0;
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
    for (k, r) in ranges.iter().enumerate() {
        let band: Vec<(f64, f64)> = r
            .ends
            .iter()
            .filter_map(|e| e.lambda.map(|l| (e.kappa_w, l)))
            .collect();
        let label = (k == 0).then_some("solver over the material's strain range");
        c.line(&band, RANGE_COLOUR, 5.0, label);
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
    phase_chart_with_ranges(cal, points, &[])
}

/// [`phase_chart`] with each range drawn as the segment its ribbon covers, from the low to
/// the high kappa (straight on the log-log plane: kappa w goes as kappa, R t kappa^2 as its
/// square), its ends marked in their solved regime's colour.
pub fn phase_chart_with_ranges(cal: &Calibration, points: &[Point], ranges: &[Range]) -> String {
    let [[xmin, xmax], [ymin, ymax]] = phase_axes(points, ranges);
    let mut c = Chart::new(
        "Phase diagram (model: eq. trans1, trans2)",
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
    phase_ranges(&mut c, ranges);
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

/// Each range on the phase plane: the segment from its low to its high end, the ends marked
/// in their regimes' colours.
fn phase_ranges(c: &mut Chart, ranges: &[Range]) {
    for (k, r) in ranges.iter().enumerate() {
        let [lo, _, hi] = r.ends;
        let label = (k == 0).then_some("ribbon over the material's strain range");
        c.line(
            &[(lo.rtk2, lo.kappa_w), (hi.rtk2, hi.kappa_w)],
            RANGE_COLOUR,
            3.0,
            label,
        );
        for e in [lo, hi] {
            c.markers(&[(e.rtk2, e.kappa_w)], regime_colour(e.regime), 3.0, None);
        }
    }
}
