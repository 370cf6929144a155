//! A grid too coarse for the ribbon is refused before the solve, naming the setting and a
//! value that works, instead of a Newton budget spent on a shape the grid cannot hold.
//!
//! Two rules, both on the uniform grid [`super::mesh::resolution`] builds (grading only adds
//! rows across, so it never makes a passing grid fail):
//!
//! - Rows across a rolled cross-section: the cross-section rolls to the reference curvature
//!   kappa (eq. abbb), turning by kappa w across the width; each row of cells is a straight
//!   chord of that arc, so a row may turn it by at most [`TURN_PER_ROW_MAX`].
//! - Cell aspect: cells along the midline at most [`ASPECT_MAX`] times longer than across
//!   once the ribbon is frustrated (kappa w at least [`FRUSTRATED_KAPPA_W`]); an unfrustrated
//!   ribbon stays flat and any cell holds it.
//!
//! The thresholds are measured (docs/solver.md, "Robustness: the stress corners").

use super::mesh::resolution;
use super::problem::Problem;
use super::SolveOptions;
use crate::error::{Error, Result};

/// Cell length along the midline over its width across, at most (frustrated ribbons).
pub(crate) const ASPECT_MAX: f64 = 100.0;

/// The cross-section's turn (rad) across one row of cells, at most (115 deg): the stress
/// corners that turn by more stop unconverged; a printed ribbon's strain-range ends run
/// just below it on their nominal mesh (docs/solver.md has the measurement, and what a
/// stricter rule would cost in accuracy).
pub(crate) const TURN_PER_ROW_MAX: f64 = 2.0;

/// kappa w from which the aspect rule applies.
pub(crate) const FRUSTRATED_KAPPA_W: f64 = 1.0;

/// The largest |kappa| w across the width (the turn the cross-section must take).
pub(crate) fn kappa_w(problem: &Problem) -> f64 {
    let (r, h) = (problem.mid_radius_mm, 0.5 * problem.width_mm);
    [-h, 0.0, h]
        .iter()
        .map(|&u| problem.kappa.at(r, u).abs())
        .fold(0.0, f64::max)
        * problem.width_mm
}

/// Why the grid of these settings is too coarse for the ribbon, or None.
pub(crate) fn too_coarse(
    problem: &Problem,
    target_triangles: usize,
    mesh_size_mm: Option<f64>,
    min_across: usize,
) -> Option<String> {
    let length = problem.mid_radius_mm * problem.span.angle_rad();
    let closed = problem.span.is_closed();
    let (n_across, n_along) = resolution(
        problem.width_mm,
        length,
        target_triangles,
        mesh_size_mm,
        min_across,
        closed,
    );
    let kw = kappa_w(problem);
    let turn = kw / n_across as f64;
    if turn > TURN_PER_ROW_MAX {
        return Some(format!(
            "the cross-section turns by kappa w = {kw:.3} rad across {n_across} rows of cells, \
             {:.0} deg per row; a rolled cross-section needs at most {:.0} deg per row",
            turn.to_degrees(),
            TURN_PER_ROW_MAX.to_degrees()
        ));
    }
    let (across, along) = (problem.width_mm / n_across as f64, length / n_along as f64);
    (kw >= FRUSTRATED_KAPPA_W && along > ASPECT_MAX * across).then(|| {
        format!(
            "the cells are {along:.3} mm along the midline and {across:.3} mm across, more than \
             {ASPECT_MAX} times longer than wide for a frustrated ribbon (kappa w = {kw:.3})"
        )
    })
}

/// Refuse `options`' grid when [`too_coarse`] says so, with a value of each setting that
/// passes. `passes(n, h)` is the full test a suggestion must pass (the caller may add rules).
pub(crate) fn refusal(
    problem: &Problem,
    options: &SolveOptions,
    why: String,
    passes: &dyn Fn(usize, Option<f64>) -> bool,
) -> Error {
    // The fewest triangles (in steps of a tenth) whose grid passes.
    let mut n = options.target_triangles.max(100);
    while !passes(n, None) && n < 5_000_000 {
        n += n.div_ceil(10);
    }
    // A mesh size, to three decimals as the message prints it (the grid rounds the cell
    // counts, so its cells can come out a little longer than asked).
    let mut h = (0.5 * problem.width_mm * 1000.0).floor() / 1000.0;
    while h > 0.001 && !passes(0, Some(h)) {
        h = ((0.99 * h) * 1000.0).floor() / 1000.0;
    }
    let (key, value) = match options.mesh_size_mm {
        Some(h) => ("solver.mesh_size_mm", format!("{h}")),
        None => (
            "solver.target_triangles",
            options.target_triangles.to_string(),
        ),
    };
    Error::invalid(
        key,
        value,
        format!("{why}; set solver.target_triangles = {n} or solver.mesh_size_mm = {h:.3}"),
    )
}

/// Refuse a grid too coarse for the ribbon (the module's rules).
pub(crate) fn check(problem: &Problem, options: &SolveOptions) -> Result<()> {
    let rows = options.min_across;
    match too_coarse(
        problem,
        options.target_triangles,
        options.mesh_size_mm,
        rows,
    ) {
        None => Ok(()),
        Some(why) => Err(refusal(problem, options, why, &|n, h| {
            too_coarse(problem, n, h, rows).is_none()
        })),
    }
}
