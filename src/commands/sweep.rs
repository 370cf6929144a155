//! `ribbonfab sweep SWEEP -o DIR [--shard K/N]` and `ribbonfab merge`.

use super::{Context, Outcome};
use crate::error::{Error, Result};
use crate::predict::analytic::{analytic, CALIBRATION};
use crate::predict::{nucleation_candidates, predict, Inputs};
use crate::report::charts::{phase_chart, Point};
use crate::shell::{Kappa, Problem, SolveOptions};
use crate::spec::Route;
use crate::sweep::{fit, row, runner, Row, Shard, Sweep, SweepPoint};
use crate::theory::transitions::{boundary_x, Calibration};
use std::path::{Path, PathBuf};

/// Solve one sweep point as a prediction does: the starts [`nucleation_candidates`] picks from
/// the analytic model ([`crate::predict::predict`]), lowest energy kept.
pub fn solve_point(p: &SweepPoint, base: &SolveOptions) -> Result<Row> {
    let problem = Problem {
        mid_radius_mm: p.mid_radius_mm,
        width_mm: p.width_mm,
        span: p.span,
        thickness_mm: p.thickness_mm,
        poisson: p.poisson,
        kappa: Kappa::Constant(p.kappa_per_mm),
    };
    let an = analytic(&problem);
    let (candidates, fallback) = nucleation_candidates(&an, p.span);
    let inputs = Inputs {
        name: format!("point-{}", p.index),
        problem,
        options: base.clone(),
        route: Route::Target,
        kappa_target_per_mm: p.kappa_per_mm,
        candidates,
        fallback,
        analytic: an,
        accuracy: None,
    };
    let r = predict(&inputs, None)?.record;
    Ok(Row {
        index: p.index,
        kappa_w: p.kappa_w,
        rtk2: p.rtk2,
        mid_radius_mm: p.mid_radius_mm,
        width_mm: p.width_mm,
        thickness_mm: p.thickness_mm,
        kappa_per_mm: p.kappa_per_mm,
        poisson: p.poisson,
        closed: p.span.is_closed(),
        converged: r.converged,
        stop: r.stop.as_str().to_string(),
        iterations: r.iterations,
        triangles: r.triangles,
        wall_s: r.wall_s,
        lambda: r.overcurvature,
        energy_stretching: r.energy.stretching,
        energy_bending: r.energy.bending,
        energy_total: r.energy.total,
        regime: r.regime.to_string(),
        facets: r.facets,
        analytic_regime: r.analytic.regime.to_string(),
        analytic_lambda: r.analytic.lambda,
        analytic_sides: r.analytic.sides,
    })
}

/// The phase diagram of a set of rows.
pub fn phase_svg(rows: &[Row]) -> String {
    let pts: Vec<Point> = rows
        .iter()
        .map(|r| Point {
            kappa_w: r.kappa_w,
            rtk2: r.rtk2,
            lambda: r.lambda,
            // A solve that did not converge has no reliable shape: drawn hollow.
            regime: match r.regime.as_str() {
                _ if !r.converged => None,
                "toroidal" => Some(crate::theory::transitions::Regime::Toroidal),
                "intermediate" => Some(crate::theory::transitions::Regime::Intermediate),
                "faceted" => Some(crate::theory::transitions::Regime::Faceted),
                _ => None,
            },
            label: String::new(),
        })
        .collect();
    phase_chart(&CALIBRATION, &pts)
}

/// The transition slopes of a sweep's boundary, measured and as the transition model
/// predicts through the same kappa w, over the paper's two ranges (below kappa w = 1, where
/// eq. trans1 says 3; above, where eq. trans2 says 1), with the closed torus kappa w = 2 pi
/// splitting the second (the model's slope stays near 3 below it); then the fitted constants
/// and each boundary point beside the fitted model.
fn slope_lines(rows: &[Row]) -> Vec<String> {
    let b = fit::boundary(rows);
    let tau = std::f64::consts::TAU;
    let range = |lo: f64, hi: f64| fit::within(&b, lo, hi);
    let line = |pts: &[fit::BoundaryPoint], what: &str| match fit::slope(pts) {
        Some(s) => format!(
            "transition slope {what}: {:.2} from {} boundary points (model: {:.2})",
            s.slope,
            s.points,
            fit::model_slope(pts).map_or(f64::NAN, |m| m.slope)
        ),
        None => format!("transition slope {what}: not enough boundary points"),
    };
    let k = fit::prefactor(&b);
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
    let cal = k.map(|k| Calibration { k, band: 1.0 });
    let mut lines = vec![
        line(&range(0.0, 1.0), "for kappa w < 1 (paper: 3)"),
        line(&range(1.0, f64::INFINITY), "for kappa w >= 1 (paper: 1)"),
        line(&range(1.0, tau), "for 1 <= kappa w < 2 pi"),
        line(&range(tau, f64::INFINITY), "for kappa w >= 2 pi"),
        line(&b, "over every boundary point"),
        format!(
            "fitted model: k = {} (X_b = kappa w sqrt(f(kappa w)) / k; c1 = {}, c2 = {}), band = {}",
            opt(k),
            opt(cal.map(|c| c.c1())),
            opt(cal.map(|c| c.c2())),
            opt(fit::band(rows))
        ),
    ];
    for p in &b {
        let model = cal.map_or(String::new(), |c| {
            format!(" (model {:.4e})", boundary_x(&c, p.kappa_w))
        });
        lines.push(format!(
            "  boundary: kappa w = {:.4}, R t kappa^2 = {:.4e}{model}",
            p.kappa_w, p.rtk2
        ));
    }
    lines
}

/// Run a sweep (or one shard of it).
pub fn run(path: &Path, out: &Path, shard: Option<&str>, ctx: &Context) -> Result<Outcome> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let sweep = Sweep::parse(&text, &path.display().to_string())?;
    let shard: Option<Shard> = shard.map(str::parse).transpose()?;
    let base = SolveOptions::from(&sweep.solver);
    let total = sweep
        .points
        .iter()
        .filter(|p| shard.is_none_or(|s| s.contains(p.index)))
        .count();
    let bar = crate::commands::progress::bar(total as u64, "sweep", ctx);
    let solve = |p: &SweepPoint| {
        let r = solve_point(p, &base);
        if let Some(b) = &bar {
            b.inc(1);
        }
        r
    };
    let sum = runner::run(&sweep, out, shard, &solve)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let rows =
        row::read_rows(&std::fs::read_to_string(&sum.csv).map_err(|e| Error::io(&sum.csv, e))?);
    let svg_path = sum.csv.with_extension("svg");
    crate::io::write_atomic(&svg_path, phase_svg(&rows).as_bytes())?;
    let mut summary = vec![format!(
        "{}: {} point(s) solved, {} already done, {} failed; phase diagram {}",
        sum.csv.display(),
        sum.ran,
        sum.skipped,
        sum.failed.len(),
        svg_path.display()
    )];
    summary.extend(slope_lines(&rows));
    let warnings = sum
        .failed
        .iter()
        .map(|(i, e)| format!("point {i}: {e}"))
        .collect();
    Ok(Outcome { warnings, summary })
}

/// Merge shard CSVs.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<Outcome> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let n = runner::merge(inputs, out)?;
    let rows = row::read_rows(&std::fs::read_to_string(out).map_err(|e| Error::io(out, e))?);
    let svg_path = out.with_extension("svg");
    crate::io::write_atomic(&svg_path, phase_svg(&rows).as_bytes())?;
    let mut summary = vec![format!(
        "{}: {n} rows from {} file(s); phase diagram {}",
        out.display(),
        inputs.len(),
        svg_path.display()
    )];
    summary.extend(slope_lines(&rows));
    Ok(Outcome {
        warnings: vec![],
        summary,
    })
}
