//! The solve's settings: mesh resolution, Newton's stopping rule and the initial state.

use super::grade::Grading;
use super::initial::Initial;
use super::newton::{Convexify, NewtonSettings};

/// Solver options (what the spec's `[solver]` converts into, and the Newton switches it
/// does not expose).
#[derive(Debug, Clone, PartialEq)]
pub struct SolveOptions {
    /// Triangles the mesh aims at (the resolution when `mesh_size_mm` is not given).
    pub target_triangles: usize,
    /// Edge length across the width, when given (overrides `target_triangles`).
    pub mesh_size_mm: Option<f64>,
    /// Cells across the width at least this many (0: near-square cells), with fewer columns
    /// for the same `target_triangles`; ignored when `mesh_size_mm` is given.
    pub min_across: usize,
    /// Stop when |g| / |g0| falls below this.
    pub tolerance: f64,
    /// Newton's iteration budget.
    pub max_iterations: usize,
    /// The state Newton starts from.
    pub initial: Initial,
    /// How the columns along the ribbon are spaced (equal by default; the budget is the
    /// same either way).
    pub grading: Grading,
    /// How Newton makes the Hessian PSD away from the minimum.
    pub convexify: Convexify,
    /// Switch to the true Hessian below this relative gradient.
    pub exact_below: f64,
    /// Saddle points left along negative curvature before giving up (0: no Hessian test).
    pub max_saddle_escapes: usize,
    /// Bend every step, Gauss-Newton and true-Hessian, along its geodesic acceleration (off
    /// by default); see [`NewtonSettings::geodesic`].
    pub geodesic: bool,
    /// Bend the Gauss-Newton steps only once straight ones stall (off by default); see
    /// [`NewtonSettings::geodesic_on_stall`].
    pub geodesic_on_stall: bool,
    /// Bend the true-Hessian steps (off by default); see
    /// [`NewtonSettings::geodesic_exact`].
    pub geodesic_exact: bool,
    /// The |g0| the tolerance is relative to (None: the first iterate's); see
    /// [`NewtonSettings::reference_gradient`].
    pub reference_gradient: Option<f64>,
}

impl Default for SolveOptions {
    /// The spec's defaults: 3500 triangles from a flat start, Newton's own settings.
    fn default() -> Self {
        let d = NewtonSettings::default();
        SolveOptions {
            target_triangles: 3500,
            mesh_size_mm: None,
            min_across: 0,
            tolerance: d.tolerance,
            max_iterations: d.max_iterations,
            initial: Initial::Flat,
            grading: Grading::default(),
            convexify: d.convexify,
            exact_below: d.exact_below,
            max_saddle_escapes: d.max_saddle_escapes,
            geodesic: d.geodesic,
            geodesic_on_stall: d.geodesic_on_stall,
            geodesic_exact: d.geodesic_exact,
            reference_gradient: d.reference_gradient,
        }
    }
}

impl SolveOptions {
    /// Newton's settings for these options.
    pub(crate) fn newton(&self) -> NewtonSettings {
        NewtonSettings {
            tolerance: self.tolerance,
            max_iterations: self.max_iterations,
            convexify: self.convexify,
            exact_below: self.exact_below,
            max_saddle_escapes: self.max_saddle_escapes,
            geodesic: self.geodesic,
            geodesic_on_stall: self.geodesic_on_stall,
            geodesic_exact: self.geodesic_exact,
            reference_gradient: self.reference_gradient,
        }
    }
}
