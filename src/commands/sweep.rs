//! `ribbonfab sweep SWEEP -o DIR [--shard K/N]` and `ribbonfab merge`.

use super::{Context, Outcome};
use crate::error::{Error, Result};
use crate::report::number::num;
use crate::report::phase::phase_svg;
use crate::sweep::{
    fit, row, runner, solve_point, solve_point_from, Row, Shard, Sweep, SweepPoint, Warm,
};
use crate::theory::transitions::{boundary_x, Calibration};
use std::path::{Path, PathBuf};

/// The transition slopes of a sweep's boundary, measured and as the transition model
/// predicts through the same kappa w, over the paper's two ranges (below kappa w = 1, where
/// eq. trans1 says 3; above, where eq. trans2 says 1), with the closed torus kappa w = 2 pi
/// splitting the second (the model's slope stays near 3 below it); then the fitted constants
/// and each boundary point beside the fitted model.
///
/// A slope or a constant is stated only from [`MIN_FIT_POINTS`] boundary points or more:
/// a line through two points, or a constant from one, has no residual to judge it by.
pub fn slope_lines(rows: &[Row], hint: &str) -> Vec<String> {
    let b = fit::boundary(rows);
    let tau = std::f64::consts::TAU;
    let range = |lo: f64, hi: f64| fit::within(&b, lo, hi);
    let line = |pts: &[fit::BoundaryPoint], what: &str| {
        match fit::slope(pts) {
        Some(s) if pts.len() >= MIN_FIT_POINTS => format!(
            "transition slope {what}: {:.2} from {} boundary points (model: {:.2})",
            s.slope,
            s.points,
            fit::model_slope(pts).map_or(f64::NAN, |m| m.slope)
        ),
        _ => format!(
            "transition slope {what}: not fitted, {} boundary point(s) (a fit needs {MIN_FIT_POINTS})",
            pts.len()
        ),
    }
    };
    if b.len() < MIN_FIT_POINTS {
        return vec![format!(
            "transition model: not fitted, {} boundary point(s) between the faceted and toroidal \
             rows (a fit needs {MIN_FIT_POINTS}){hint}",
            b.len()
        )];
    }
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

/// Fewest boundary points a slope or the model's constant is fitted from.
const MIN_FIT_POINTS: usize = 3;

/// Read the rows of `csv` back and draw their phase diagram beside it (same name, `.svg`).
fn draw_phase(csv: &Path) -> Result<(Vec<Row>, PathBuf)> {
    let rows = row::read_rows(&std::fs::read_to_string(csv).map_err(|e| Error::io(csv, e))?);
    let samples: Vec<_> = rows.iter().map(Row::phase_sample).collect();
    let svg_path = csv.with_extension("svg");
    crate::io::write_atomic(&svg_path, phase_svg(&samples).as_bytes())?;
    Ok((rows, svg_path))
}

/// Run a sweep (or one shard of it).
pub fn run(path: &Path, out: &Path, shard: Option<&str>, ctx: &Context) -> Result<Outcome> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let sweep = Sweep::parse(&text, &path.display().to_string())?;
    let shard: Option<Shard> = shard.map(str::parse).transpose()?;
    let total = sweep
        .points
        .iter()
        .filter(|p| shard.is_none_or(|s| s.contains(p.index)))
        .count();
    let bar = crate::commands::progress::bar(total as u64, "sweep", ctx);
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let sum = if sweep.warm_start {
        let solve = |p: &SweepPoint, from: Option<&Warm>| {
            let r = solve_point_from(p, &sweep.solver, from);
            tick();
            r
        };
        runner::run_warm(&sweep, out, shard, &solve)?
    } else {
        let solve = |p: &SweepPoint| {
            let r = solve_point(p, &sweep.solver);
            tick();
            r
        };
        runner::run(&sweep, out, shard, &solve)?
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let (rows, svg_path) = draw_phase(&sum.csv)?;
    let mut summary = vec![format!(
        "{}: {} point(s) solved ({} converged, {} stopped short), {} already done, {} failed; \
         phase diagram {}",
        sum.csv.display(),
        sum.ran,
        sum.converged,
        sum.stopped.len(),
        sum.skipped,
        sum.failed.len(),
        svg_path.display()
    )];
    let skipped: Vec<_> = sweep
        .skipped
        .iter()
        .filter(|p| shard.is_none_or(|s| s.contains(p.index)))
        .collect();
    if !skipped.is_empty() {
        summary.push(format!(
            "{} grid point(s) not solved (outside thin-shell theory or the mesh):",
            skipped.len()
        ));
        summary.extend(skipped.iter().map(|p| {
            format!(
                "  point {}: kappa w = {}, R t kappa^2 = {}, t = {} mm: {}",
                p.index,
                num(p.kappa_w, 4),
                num(p.rtk2, 4),
                num(p.thickness_mm, 4),
                p.reason
            )
        }));
    }
    let hint = if shard.is_some() {
        "; merge the shards (`ribbonfab merge`) to fit the whole sweep"
    } else {
        ""
    };
    summary.extend(slope_lines(&rows, hint));
    let mut warnings: Vec<String> = sum
        .stopped
        .iter()
        .map(|(i, stop)| {
            format!("point {i}: stopped ({stop}) before converging; its row is kept, marked converged = false")
        })
        .collect();
    warnings.extend(sum.failed.iter().map(|(i, e)| format!("point {i}: {e}")));
    Ok(Outcome { warnings, summary })
}

/// Merge shard CSVs.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<Outcome> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let n = runner::merge(inputs, out)?;
    let (rows, svg_path) = draw_phase(out)?;
    let mut summary = vec![format!(
        "{}: {n} rows from {} file(s); phase diagram {}",
        out.display(),
        inputs.len(),
        svg_path.display()
    )];
    summary.extend(slope_lines(&rows, ""));
    Ok(Outcome {
        warnings: vec![],
        summary,
    })
}
