//! The spec in the solver's terms: the ribbon as a [`shell::Problem`] and `[solver]` as
//! [`shell::SolveOptions`]. The shell knows nothing of specs; this is where the two meet.

use super::{SolverSettings, Spec};
use crate::error::{Error, Result};
use crate::shell::{self, Kappa, Problem, SolveOptions};

impl Spec {
    /// The shell problem of a validated spec: thickness from `ribbon.thickness_mm`, Poisson
    /// ratio from `ribbon.poisson`, kappa the spec's target.
    pub fn problem(&self) -> Result<Problem> {
        let r = &self.ribbon;
        let thickness_mm = r.thickness_mm.ok_or_else(|| Error::Missing {
            key: "ribbon.thickness_mm".into(),
            hint: "the shell solver needs the actuated thickness t (mm)".into(),
        })?;
        let poisson = r.poisson.ok_or_else(|| Error::Missing {
            key: "ribbon.poisson".into(),
            hint: "the shell solver needs the Poisson ratio nu in [0, 0.5]".into(),
        })?;
        Ok(Problem {
            mid_radius_mm: r.mid_radius_mm,
            width_mm: r.width_mm,
            span: r.span,
            thickness_mm,
            poisson,
            kappa: Kappa::Constant(r.kappa_per_mm),
        })
    }
}

/// The spec's `[solver]` settings; what the spec does not expose (how Newton convexifies,
/// when it switches to the true Hessian, how many saddles it leaves) keeps the solver's
/// defaults.
impl From<&SolverSettings> for SolveOptions {
    fn from(s: &SolverSettings) -> Self {
        SolveOptions {
            target_triangles: s.target_triangles,
            mesh_size_mm: s.mesh_size_mm,
            tolerance: s.tolerance,
            max_iterations: s.max_iterations,
            initial: s.initial,
            // Graded: a polygon seed's mesh at its corners, where bending concentrates, and
            // every faceted state re-solved at its own (predict).
            grading: if s.graded {
                shell::Grading::SeedCorners(shell::Refinement::DEFAULT)
            } else {
                shell::Grading::Uniform
            },
            ..shell::SolveOptions::default()
        }
    }
}
