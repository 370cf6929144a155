//! `ribbonfab predict`: solve the thin-shell problem of a spec — with the curvature its
//! fabrication route really produces, and with facet nucleation where the ribbon may facet —
//! and report the actuated shape beside the paper's analytic model (human summary or JSON),
//! optionally writing the mesh as PLY, OBJ and binary glTF.

use super::{Context, Outcome};
use crate::error::{Error, Result};
use crate::predict::{self, record, Record};
use crate::report::table;
use crate::shell::StopReason;
use crate::spec::Spec;
use std::path::Path;

/// Run `ribbonfab predict` with a human summary.
pub fn run(spec: &Path, out: Option<&Path>, ctx: &Context) -> Result<Outcome> {
    run_with(spec, out, false, ctx)
}

/// `ribbonfab predict`; with `json` the summary is one JSON document ([`Record`]).
pub fn run_with(
    spec_path: &Path,
    out: Option<&Path>,
    json: bool,
    ctx: &Context,
) -> Result<Outcome> {
    run_with_flags(spec_path, out, json, (false, true), ctx)
}

/// [`run_with`] with `(as_built, range)`: `as_built` adds the prediction on the reference
/// fields of the files the spec writes ([`predict::asbuilt`], JSON key `as_built`);
/// without `range` the material's strain range is not solved (no `uncertainty`).
pub fn run_with_flags(
    spec_path: &Path,
    out: Option<&Path>,
    json: bool,
    (as_built, range): (bool, bool),
    ctx: &Context,
) -> Result<Outcome> {
    let (spec, warnings) = Spec::load(spec_path)?;
    let mut outcome = Outcome {
        warnings: super::lines(warnings),
        summary: Vec::new(),
    };
    // Where the meshes go is settled before the solve, so a refused path costs no solve.
    let mesh_paths = out
        .map(|dir| -> Result<_> {
            crate::io::remove_stale_temps(dir);
            let file =
                |ext: &str| crate::io::inside(dir, Path::new(&format!("{}.{ext}", spec.name)));
            Ok((file("ply")?, file("obj")?, file("glb")?))
        })
        .transpose()?;
    let profiles = ctx.profiles(spec_path);
    let (inputs, w) = predict::inputs(&spec, &profiles)?;
    outcome.warnings.extend(w);
    let solve = || super::progress::solve_with_bar(&inputs, ctx);
    let wanted = if range {
        predict::uncertainty::strain_range(&spec, &profiles)?
    } else {
        None
    };
    let (p, range) = match wanted {
        Some(range) => {
            let (mut p, u) =
                predict::uncertainty::with_range(&spec, &profiles, &range, &inputs, solve)?;
            p.record.uncertainty = Some(u);
            (p, true)
        }
        None => (solve()?, false),
    };
    let built = as_built
        .then(|| {
            predict::asbuilt::predict(&spec, &profiles, &inputs, &p.record, |i| {
                super::progress::solve_with_bar(i, ctx)
            })
        })
        .transpose()?;
    if let Some((ply, obj, glb)) = mesh_paths {
        crate::io::write_all_atomic(&[
            (ply, record::ply(&p).into_bytes()),
            (obj, record::obj(&p).into_bytes()),
            (glb, crate::report::gltf::glb(&p.mesh, &spec.name)),
        ])?;
    }
    let r = &p.record;
    outcome.warnings.extend(solve_warnings(&spec, r));
    if json {
        let text = json_text(r, built.as_ref()).map_err(|source| Error::Json {
            what: format!("the prediction of {}", spec.name),
            source,
        })?;
        outcome.summary.push(text);
    } else {
        outcome
            .summary
            .push(format!("{}: {}", spec.name, table::status(r)));
        outcome
            .summary
            .extend(table::lines(&table::prediction_rows(&spec.ribbon, r)));
        if let Some(u) = r.uncertainty.as_ref().filter(|_| range) {
            outcome.summary.extend(predict::uncertainty::lines(u));
        }
        if let Some(a) = &built {
            outcome.summary.extend(predict::asbuilt::lines(a));
        }
    }
    Ok(outcome)
}

/// The record as JSON, with the as-built prediction under `as_built` when there is one
/// (after the record's own keys, in their order).
fn json_text(
    r: &Record,
    built: Option<&predict::asbuilt::AsBuilt>,
) -> std::result::Result<String, serde_json::Error> {
    #[derive(serde::Serialize)]
    struct WithAsBuilt<'a> {
        #[serde(flatten)]
        record: &'a Record,
        as_built: &'a predict::asbuilt::AsBuilt,
    }
    match built {
        Some(a) => serde_json::to_string_pretty(&WithAsBuilt {
            record: r,
            as_built: a,
        }),
        None => serde_json::to_string_pretty(r),
    }
}
/// What the user should know about how the solve ended, and which setting to change.
fn solve_warnings(spec: &Spec, r: &Record) -> Vec<String> {
    let mut warnings = Vec::new();
    if !r.converged {
        let hint = match r.stop {
            StopReason::MaxIterations => format!(
                "; raise solver.max_iterations (now {}), or try another solver.initial",
                spec.solver.max_iterations
            ),
            StopReason::LineSearch => "; no step along the Newton direction lowered the energy: \
                                       try another solver.initial or a finer mesh \
                                       (solver.target_triangles)"
                .to_string(),
            StopReason::Converged => String::new(),
        };
        warnings.push(format!(
            "the solve stopped before converging ({}): |g|/|g0| = {:.2e} after {} iterations; \
             the last accepted state is what is reported and written{hint}",
            r.stop.as_str(),
            r.gradient_norm,
            r.iterations
        ));
    }
    if r.stable == Some(false) {
        warnings.push(
            "the converged state is a saddle point (its true Hessian is indefinite) that the \
             solver could not leave: the shape may buckle further; try another solver.initial \
             (\"toroidal\", { polygon = n }) or a finer mesh"
                .into(),
        );
    }
    warnings
}
