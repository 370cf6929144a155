//! `ribbonfab predict`: solve the thin-shell problem of a spec — with the curvature its
//! fabrication route really produces, and with facet nucleation where the ribbon may facet —
//! and report the actuated shape beside the paper's analytic model (human summary or JSON),
//! optionally writing the mesh as PLY and OBJ.

use super::{Context, Outcome};
use crate::error::{Error, Result};
use crate::predict::run::{self as prun, Prediction};
use crate::spec::Spec;
use std::path::Path;

/// Run `ribbonfab predict` with a human summary.
pub fn run(spec: &Path, out: Option<&Path>, ctx: &Context) -> Result<Outcome> {
    run_with(spec, out, false, ctx)
}

/// `ribbonfab predict`; with `json` the summary is one JSON document ([`prun::Record`]).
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
    let (inputs, w) = prun::inputs(&spec, &ctx.profiles(spec_path))?;
    outcome.warnings.extend(w);
    let p = super::progress::solve_with_bar(&inputs, ctx)?;
    if let Some(dir) = out {
        let files = vec![
            (
                dir.join(format!("{}.ply", spec.name)),
                prun::ply(&p).into_bytes(),
            ),
            (
                dir.join(format!("{}.obj", spec.name)),
                prun::obj(&p).into_bytes(),
            ),
        ];
        crate::io::write_all_atomic(&files)?;
    }
    let r = &p.record;
    if !r.converged {
        let hint = match r.stop.as_str() {
            "max_iterations" => format!(
                "; raise solver.max_iterations (now {}), or try another solver.initial",
                spec.solver.max_iterations
            ),
            "line_search" => "; no step along the Newton direction lowered the energy: try \
                              another solver.initial or a finer mesh (solver.target_triangles)"
                .to_string(),
            _ => String::new(),
        };
        outcome.warnings.push(format!(
            "the solve stopped before converging ({}): |g|/|g0| = {:.2e} after {} iterations; \
             the last accepted state is what is reported and written{hint}",
            r.stop, r.gradient_norm, r.iterations
        ));
    }
    if r.stable == Some(false) {
        outcome.warnings.push(
            "the converged state is a saddle point (its true Hessian is indefinite) that the \
             solver could not leave: the shape may buckle further; try another solver.initial \
             (\"toroidal\", { polygon = n }) or a finer mesh"
                .into(),
        );
    }
    if json {
        let text = serde_json::to_string_pretty(r).map_err(|e| Error::Solver(e.to_string()))?;
        outcome.summary.push(text);
    } else {
        outcome.summary = summary(&spec, &p);
    }
    Ok(outcome)
}

fn summary(spec: &Spec, p: &Prediction) -> Vec<String> {
    let r = &p.record;
    let a = &r.analytic;
    let mut lines = vec![
        format!(
            "{}: {} after {} Newton iterations ({} triangles, {:.2} s), |g|/|g0| = {:.1e}",
            spec.name,
            if r.converged {
                "converged"
            } else {
                r.stop.as_str()
            },
            r.iterations,
            r.triangles,
            r.wall_s,
            r.gradient_norm
        ),
        format!(
            "regime: {} (analytic model: {}; R t kappa^2 = {:.3e}, kappa w = {:.3})",
            r.regime, a.regime, a.rtk2, a.kappa_w
        ),
        format!(
            "to change regime (analytic model, same R, w, kappa): faceted below t = {:.4} mm, toroidal above t = {:.4} mm (t = {:.4} mm here)",
            a.faceted_below_thickness_mm, a.toroidal_above_thickness_mm, r.thickness_mm
        ),
        format!(
            "energy density U = {:.6e} (stretching {:.6e}, bending {:.6e})",
            r.energy.total, r.energy.stretching, r.energy.bending
        ),
        format!(
            "kappa: {:.5} /mm used ({} route), target {:.5} /mm ({:+.1}%)",
            r.kappa.used_per_mm[1],
            r.kappa.route,
            r.kappa.target_per_mm,
            100.0 * r.kappa.relative_to_target
        ),
    ];
    if let Some(l) = r.overcurvature {
        lines.push(match a.lambda_revolution {
            Some(lr) => format!(
                "overcurvature lambda = {l:.4} (best surface of revolution at this t: {lr:.4}; eq. lambda, R >> w: {:.4})",
                a.lambda
            ),
            None => format!("overcurvature lambda = {l:.4} (eq. lambda: {:.4})", a.lambda),
        });
    }
    lines.push(format!(
        "cross-section curvature = {:.5} /mm",
        r.cross_section_curvature_per_mm
    ));
    lines.push(match r.facets {
        Some(n) => format!(
            "facets: {n} tubular sections (eq. theta: theta_c = {:.1} deg, {:.2} sides)",
            a.theta_c_deg, a.sides
        ),
        None if !r.corners_deg.is_empty() => {
            format!("facets: none; {} localised defects", r.corners_deg.len())
        }
        None => "facets: none".into(),
    });
    if r.attempts.len() > 1 {
        lines.push(format!(
            "initial states tried (lowest energy kept): {}",
            r.attempts
                .iter()
                .map(|t| format!(
                    "{} U = {:.4e}{}",
                    t.initial,
                    t.energy_total,
                    if t.converged { "" } else { " (not converged)" }
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    lines
}
