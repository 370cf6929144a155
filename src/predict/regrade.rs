//! A faceted state is only as accurate as its corners are resolved: bending concentrates in
//! a boundary layer `sqrt(t w)` wide at each corner ("Shape transitions"), far narrower than
//! an equal column. A solve graded at its seed's corners can still end with corners
//! elsewhere (a square seed that becomes a hexagon), and a flat start has no grading at all;
//! under-resolved corners cost less energy than resolved ones, so such a state would be
//! compared unfairly with the others. Each faceted state is therefore re-solved on a mesh
//! graded at its own corners until they sit in the fine cores.

use super::resolve::Inputs;
use super::solve::classify_solution;
use crate::error::Result;
use crate::shell::{self, Grading, Solution};
use crate::theory::transitions::Regime;

/// Re-grading rounds per start, at most (corners move little once resolved).
const MAX_ROUNDS: usize = 2;

/// Whether every corner in `found` lies within `core_rad` of a corner the mesh is graded at,
/// one for one.
pub(crate) fn resolved(found: &[f64], graded_at: &[f64], core_rad: f64, closed: bool) -> bool {
    let dist = |a: f64, b: f64| {
        let d = (a - b).abs();
        if closed {
            d.min(std::f64::consts::TAU - d)
        } else {
            d
        }
    };
    found.len() == graded_at.len()
        && found
            .iter()
            .all(|&c| graded_at.iter().any(|&g| dist(c, g) <= core_rad))
}

/// A solution and the mesh it is on: the options that built it and the corners (theta,
/// rad) its columns are graded at, which a finer re-solve prolongs it from.
#[derive(Debug, Clone)]
pub(crate) struct OnMesh {
    pub(crate) sol: Solution,
    pub(crate) options: shell::SolveOptions,
    pub(crate) graded_at: Vec<f64>,
}

/// `sol` (solved with `options`), re-solved on meshes graded at its own corners while it is
/// a converged faceted state whose corners the mesh does not resolve.
pub(crate) fn regraded(
    i: &Inputs,
    options: &shell::SolveOptions,
    mut sol: Solution,
    progress: Option<super::solve::ProgressFn>,
) -> Result<OnMesh> {
    let p = &i.problem;
    let refinement = match options.grading {
        Grading::SeedCorners(r) => r,
        Grading::Uniform => {
            return Ok(OnMesh {
                sol,
                options: options.clone(),
                graded_at: Vec::new(),
            })
        }
    };
    let core_rad = refinement.core_half_widths * shell::corner_width_mm(p) / p.mid_radius_mm;
    let mut graded_at = shell::graded_corners(p, options);
    let mut opts = options.clone();
    for _ in 0..MAX_ROUNDS {
        let cls = classify_solution(&sol, p.span, p.mid_radius_mm, p.width_mm);
        if !sol.converged
            || cls.regime != Regime::Faceted
            || resolved(&cls.corners_rad, &graded_at, core_rad, p.span.is_closed())
        {
            break;
        }
        sol = shell::solve_regraded(p, &opts, (&sol, &graded_at), &cls.corners_rad, progress)?;
        // The next round starts from this mesh, graded at this round's corners.
        opts = shell::regrading(&opts);
        graded_at = cls.corners_rad;
    }
    Ok(OnMesh {
        sol,
        options: opts,
        graded_at,
    })
}
