//! A mesh too coarse for the ribbon is refused before the solve, with the setting and a
//! value that works, instead of a Newton budget spent on a shape the mesh cannot hold.
//!
//! Two rules. Cells along the midline at most [`ASPECT_MAX`] times longer than across: the
//! thin, strongly frustrated corners of the stress sweep whose cells were 250 times longer
//! than wide stopped unconverged from flat, while cells 60 times longer still converge. And
//! a ribbon that can facet (the calibrated model puts it below the toroidal edge of the
//! intermediate band) takes the shape of tubular sections each spanning the facet angle
//! theta_c (eq. theta), `R theta_c` long: the cells must draw a section with its two
//! corners, at least [`CELLS_PER_FACET_MIN`] cells each.

use super::analytic::{boundary_distance, Analytic, CALIBRATION};
use crate::error::{Error, Result};
use crate::shell::mesh::cell_size_mm;
use crate::shell::{Problem, SolveOptions};

/// Cells along the midline per facet length `R theta_c`, at least.
pub(crate) const CELLS_PER_FACET_MIN: f64 = 2.0;

/// Cell length along the midline over its width across, at most.
pub(crate) const ASPECT_MAX: f64 = 100.0;

/// The longest cell along the midline (mm) that resolves this ribbon's facets, or None when
/// the ribbon cannot facet (toroidal beyond the intermediate band).
fn longest_facet_cell_mm(problem: &Problem, an: &Analytic) -> Option<f64> {
    (boundary_distance(an) < CALIBRATION.band.ln())
        .then(|| problem.mid_radius_mm * an.theta_c_rad / CELLS_PER_FACET_MIN)
}

/// Why a grid is too coarse, or None.
fn too_coarse(
    problem: &Problem,
    an: &Analytic,
    target_triangles: usize,
    mesh_size_mm: Option<f64>,
) -> Option<String> {
    let length = problem.mid_radius_mm * problem.span.angle_rad();
    let (across, along) = cell_size_mm(
        problem.width_mm,
        length,
        target_triangles,
        mesh_size_mm,
        problem.span.is_closed(),
    );
    if along > ASPECT_MAX * across {
        return Some(format!(
            "the cells are {along:.3} mm along the midline and {across:.3} mm across, more than \
             {ASPECT_MAX} times longer than wide"
        ));
    }
    let longest = longest_facet_cell_mm(problem, an)?;
    (along > longest).then(|| {
        format!(
            "the cells are {along:.3} mm long along the midline, and this ribbon can facet into \
             sections R theta_c = {:.3} mm long (eq. theta): at least {CELLS_PER_FACET_MIN} cells \
             per section are needed",
            problem.mid_radius_mm * an.theta_c_rad
        )
    })
}

/// Refuse `options`' mesh when it is too coarse for the ribbon (the module's two rules).
pub(crate) fn check(problem: &Problem, options: &SolveOptions, an: &Analytic) -> Result<()> {
    let Some(why) = too_coarse(problem, an, options.target_triangles, options.mesh_size_mm) else {
        return Ok(());
    };
    // The fewest triangles (in steps of a tenth) whose grid passes, for the message.
    let mut n = options.target_triangles.max(100);
    while too_coarse(problem, an, n, None).is_some() && n < 5_000_000 {
        n += n.div_ceil(10);
    }
    let (key, value) = match options.mesh_size_mm {
        Some(h) => ("solver.mesh_size_mm", format!("{h}")),
        None => (
            "solver.target_triangles",
            options.target_triangles.to_string(),
        ),
    };
    Err(Error::invalid(
        key,
        value,
        format!(
            "{why}; set solver.target_triangles = {n} or solver.mesh_size_mm = {:.3}",
            passing_mesh_size(problem, an)
        ),
    ))
}

/// A `mesh_size_mm`, to three decimals as the message prints it, whose grid passes (the
/// grid rounds the cell counts, so its cells can come out a little longer than asked).
fn passing_mesh_size(problem: &Problem, an: &Analytic) -> f64 {
    let start = longest_facet_cell_mm(problem, an).unwrap_or(f64::INFINITY);
    let mut h = (start.min(0.5 * problem.width_mm) * 1000.0).floor() / 1000.0;
    while h > 0.001 && too_coarse(problem, an, 0, Some(h)).is_some() {
        h = ((0.99 * h) * 1000.0).floor() / 1000.0;
    }
    h
}
