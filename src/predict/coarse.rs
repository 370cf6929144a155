//! A mesh too coarse for the ribbon is refused before the solve, with the setting and a
//! value that works, instead of a Newton budget spent on a shape the mesh cannot hold.
//!
//! The shell's own rules ([`crate::shell::check`]: rows across a rolled cross-section, cell
//! aspect) run first; the solve applies them too. The prediction adds one it alone can
//! judge, as it needs the calibrated model: a ribbon that can facet (below the toroidal edge
//! of the intermediate band) takes the shape of tubular sections each spanning the facet
//! angle theta_c (eq. theta), `R theta_c` long: the cells must draw a section with its two
//! corners, at least [`CELLS_PER_FACET_MIN`] cells each.

use super::analytic::{beyond_band, Analytic};
use crate::error::Result;
use crate::shell::check::{refusal, too_coarse as shell_too_coarse};
use crate::shell::mesh::cell_size_mm;
use crate::shell::{Problem, SolveOptions};

/// Cells along the midline per facet length `R theta_c`, at least.
pub(crate) const CELLS_PER_FACET_MIN: f64 = 2.0;

/// The longest cell along the midline (mm) that resolves this ribbon's facets, or None when
/// the ribbon cannot facet (toroidal beyond the intermediate band).
fn longest_facet_cell_mm(problem: &Problem, an: &Analytic) -> Option<f64> {
    (!beyond_band(an)).then(|| problem.mid_radius_mm * an.theta_c_rad / CELLS_PER_FACET_MIN)
}

/// Why a grid is too coarse, or None.
fn too_coarse(
    problem: &Problem,
    an: &Analytic,
    target_triangles: usize,
    mesh_size_mm: Option<f64>,
    min_across: usize,
) -> Option<String> {
    if let Some(why) = shell_too_coarse(problem, target_triangles, mesh_size_mm, min_across) {
        return Some(why);
    }
    let length = problem.mid_radius_mm * problem.span.angle_rad();
    let (_, along) = cell_size_mm(
        problem.width_mm,
        length,
        target_triangles,
        mesh_size_mm,
        min_across,
        problem.span.is_closed(),
    );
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

/// Whether `options`' mesh passes [`check`] (without building the refusal and its
/// suggestions).
pub(crate) fn passes(problem: &Problem, options: &SolveOptions, an: &Analytic) -> bool {
    too_coarse(
        problem,
        an,
        options.target_triangles,
        options.mesh_size_mm,
        options.min_across,
    )
    .is_none()
}

/// Refuse `options`' mesh when it is too coarse for the ribbon (the shell's rules and the
/// facet rule).
pub(crate) fn check(problem: &Problem, options: &SolveOptions, an: &Analytic) -> Result<()> {
    let rows = options.min_across;
    match too_coarse(
        problem,
        an,
        options.target_triangles,
        options.mesh_size_mm,
        rows,
    ) {
        None => Ok(()),
        Some(why) => Err(refusal(problem, options, why, &|n, h| {
            too_coarse(problem, an, n, h, rows).is_none()
        })),
    }
}
