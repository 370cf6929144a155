//! What a solve returns: the energy split, the actuated mesh and the measurements.

use super::StopReason;
use super::Timings;

/// The dimensionless energy density U = 8 (1 - nu^2) / (Y t S) E, split in two.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Energy {
    /// The stretching part, from E_S.
    pub stretching: f64,
    /// The bending part, from t^2/3 E_B.
    pub bending: f64,
    /// Their sum, U.
    pub total: f64,
}

/// The actuated mesh.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatedMesh {
    /// Vertex positions (mm).
    #[serde(rename = "positions_mm")]
    pub positions: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub faces: Vec<[usize; 3]>,
    /// (u, theta) of each vertex.
    pub coords: Vec<[f64; 2]>,
    /// E_S per face (per unit reference area).
    pub stretching_density: Vec<f64>,
    /// t^2/3 E_B per face.
    pub bending_density: Vec<f64>,
}

/// The result of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Whether Newton stopped [`StopReason::Converged`].
    pub converged: bool,
    /// Why Newton stopped.
    pub stop: StopReason,
    /// Newton iterations taken.
    pub iterations: usize,
    /// |g| / |g0| (what the tolerance is compared with).
    pub gradient_norm: f64,
    /// |g| of U over the free DOFs.
    pub gradient_norm_absolute: f64,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Wall time of the whole solve, mesh and measurements included.
    pub wall_s: f64,
    /// U at the final state.
    pub energy: Energy,
    /// lambda (None for rings).
    pub overcurvature: Option<f64>,
    /// The area-weighted mean normal curvature across the width (kappa for the toroidal
    /// shape, eq. curvatures).
    pub cross_section_curvature_per_mm: f64,
    /// Tubular sections counted from peaks of the bending density along the ribbon; None
    /// when it has none.
    pub facets: Option<usize>,
    /// U after each accepted Newton step, from the initial state on.
    pub energy_history: Vec<f64>,
    /// Steps taken out of saddle points along negative curvature.
    pub saddle_escapes: usize,
    /// Whether the converged state is a strict local minimum (the true Hessian is positive
    /// definite there); None when not converged or not tested.
    pub stable: Option<bool>,
    /// The actuated mesh with its energy densities.
    pub mesh: ActuatedMesh,
    /// The full final state (positions, then one director angle per edge): a warm start.
    pub state: Vec<f64>,
    /// Where the Newton solve's time went.
    pub timings: Timings,
}

impl ActuatedMesh {
    /// Whether the arrays agree (every face names existing vertices, one density of each kind
    /// per face, one (u, theta) per vertex) and every number is finite: what the mesh
    /// writers and the pictures rely on, checked on a mesh read back from a file.
    pub fn is_consistent(&self) -> bool {
        let n = self.positions.len();
        self.coords.len() == n
            && self.stretching_density.len() == self.faces.len()
            && self.bending_density.len() == self.faces.len()
            && self.faces.iter().flatten().all(|&v| v < n)
            && self.positions.iter().flatten().all(|x| x.is_finite())
            && self.coords.iter().flatten().all(|x| x.is_finite())
            && self
                .stretching_density
                .iter()
                .chain(&self.bending_density)
                .all(|x| x.is_finite())
    }
}
