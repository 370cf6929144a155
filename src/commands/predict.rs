//! `ribbonfab predict`: solve the thin-shell problem of a spec and report the actuated
//! shape (human summary or JSON), optionally writing the mesh as PLY and OBJ.

use super::{Context, Outcome};
use crate::error::Result;
use crate::shell::{self, Problem, Progress, Solution, SolveOptions};
use crate::spec::{Route, Spec};
use std::io::IsTerminal;
use std::path::Path;

/// Run `ribbonfab predict` with a human summary.
pub fn run(spec: &Path, out: Option<&Path>, ctx: &Context) -> Result<Outcome> {
    run_with(spec, out, false, ctx)
}

/// `ribbonfab predict`; with `json` the summary is one JSON document.
pub fn run_with(
    spec_path: &Path,
    out: Option<&Path>,
    json: bool,
    ctx: &Context,
) -> Result<Outcome> {
    let (spec, warnings) = Spec::load(spec_path)?;
    let mut outcome = Outcome {
        warnings: warnings.iter().map(|w| w.to_string()).collect(),
        summary: Vec::new(),
    };
    if matches!(spec.solver.route, Some(Route::Print | Route::Cut)) {
        outcome.warnings.push(
            "`solver.route` other than \"target\" is not supported by predict yet; using the target kappa"
                .into(),
        );
    }
    let problem = Problem::from_spec(&spec)?;
    let options = SolveOptions::from(&spec.solver);
    let show_progress = !ctx.quiet && std::io::stderr().is_terminal();
    let solution = if show_progress {
        let bar = indicatif::ProgressBar::new_spinner();
        let report = |p: Progress| {
            bar.set_message(format!(
                "Newton iteration {}: U = {:.6e}, |g|/|g0| = {:.2e}",
                p.iteration, p.energy, p.gradient_norm
            ));
            bar.tick();
        };
        let s = shell::solve_with_progress(&problem, &options, Some(&report));
        bar.finish_and_clear();
        s?
    } else {
        shell::solve(&problem, &options)?
    };
    if let Some(dir) = out {
        let comment = format!("ribbonfab predict {}", spec.name);
        let files = vec![
            (
                dir.join(format!("{}.ply", spec.name)),
                shell::export::ply(&solution.mesh, &comment).into_bytes(),
            ),
            (
                dir.join(format!("{}.obj", spec.name)),
                shell::export::obj(&solution.mesh, &comment).into_bytes(),
            ),
        ];
        crate::io::write_all_atomic(&files)?;
    }
    if !solution.converged {
        outcome.warnings.push(format!(
            "the solve stopped before converging ({}): |g|/|g0| = {:.2e} after {} iterations",
            solution.stop.as_str(),
            solution.gradient_norm,
            solution.iterations
        ));
    }
    let lambda_formula = crate::theory::overcurvature(spec.ribbon.kappa_w());
    if json {
        outcome
            .summary
            .push(to_json(&spec, &solution, lambda_formula).to_string());
    } else {
        outcome.summary = summary(&spec, &solution, lambda_formula);
    }
    Ok(outcome)
}

/// The JSON report (keys of issue 4, plus `stop`, `lambda_formula`, `name`).
pub fn to_json(spec: &Spec, s: &Solution, lambda_formula: f64) -> serde_json::Value {
    serde_json::json!({
        "name": spec.name,
        "converged": s.converged,
        "stop": s.stop.as_str(),
        "iterations": s.iterations,
        "gradient_norm": s.gradient_norm,
        "gradient_norm_absolute": s.gradient_norm_absolute,
        "triangles": s.triangles,
        "wall_s": s.wall_s,
        "energy": {
            "stretching": s.energy.stretching,
            "bending": s.energy.bending,
            "total": s.energy.total,
        },
        "overcurvature": s.overcurvature,
        "lambda_formula": if spec.ribbon.span.is_closed() { None } else { Some(lambda_formula) },
        "cross_section_curvature_per_mm": s.cross_section_curvature_per_mm,
        "facets": s.facets,
    })
}

fn summary(spec: &Spec, s: &Solution, lambda_formula: f64) -> Vec<String> {
    let mut lines = vec![
        format!(
            "{}: {} after {} Newton iterations ({} triangles, {:.2} s), |g|/|g0| = {:.1e}",
            spec.name,
            if s.converged {
                "converged"
            } else {
                s.stop.as_str()
            },
            s.iterations,
            s.triangles,
            s.wall_s,
            s.gradient_norm
        ),
        format!(
            "energy density U = {:.6e} (stretching {:.6e}, bending {:.6e})",
            s.energy.total, s.energy.stretching, s.energy.bending
        ),
    ];
    if let Some(l) = s.overcurvature {
        lines.push(format!(
            "overcurvature lambda = {l:.4} (eq. lambda: {lambda_formula:.4})"
        ));
    }
    lines.push(format!(
        "cross-section curvature = {:.5} /mm (target kappa = {:.5} /mm)",
        s.cross_section_curvature_per_mm, spec.ribbon.kappa_per_mm
    ));
    lines.push(match s.facets {
        Some(n) => format!("facets: {n} tubular sections"),
        None => "facets: none (toroidal)".into(),
    });
    lines
}
