//! Accuracy on demand: `[solver] tolerance_overcurvature = 0.005` asks for lambda
//! (eq. lambda) within 0.5% of its converged value instead of naming a mesh. The measured
//! error model of the benchmark ladder (`docs/benchmarks.md`, `ribbonfab bench`) gives the
//! coarsest mesh and the loosest Newton tolerance that meet it, so nothing finer than needed
//! is computed.
//!
//! The discretisation error of lambda is a power law in the number n of cells across the
//! width (the bending happens across the width; refining along the ribbon matters much
//! less: the default 3504-triangle mesh, 8 across and 15% coarser along than the
//! 4016-triangle one, differs from it by 9e-5 in lambda): `relative error = C n^(-p)`. The
//! Newton tolerance adds little: on the reference ladders loosening |g|/|g0| from 1e-9 to
//! 1e-4 moved lambda by at most 1.2e-5 relative (to 1e-2: 6.5e-5), so 1e-4 is taken unless
//! the target is so tight that this would be a tenth of it.

use crate::shell::SolveOptions;

/// `relative error of lambda = coefficient * n^(-order)`, n the cells across the width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorModel {
    /// C of `C n^(-p)`.
    pub coefficient: f64,
    /// p of `C n^(-p)`.
    pub order: f64,
}

impl ErrorModel {
    /// The modelled relative error with n cells across.
    pub fn error(&self, across: usize) -> f64 {
        self.coefficient * (across as f64).powf(-self.order)
    }
}

/// The fit printed for the kappa w = pi/2 half-ring in `docs/benchmarks.md` (n = 4, 6, 8).
/// Its errors are the largest of the reference cases at every n >= 4 (the latex ribbon's fit
/// is 0.0585 n^-1.644; the kappa w = pi half-ring's errors are below 1.2e-3 from n = 4 on,
/// though not monotone in n), so it bounds them.
pub const LAMBDA_MODEL: ErrorModel = ErrorModel {
    coefficient: 0.0694,
    order: 1.683,
};

/// The model must promise this factor better than asked (the fit's scatter about the
/// ladder's points is a few percent; the rest covers ribbons between the reference cases).
pub const SAFETY: f64 = 1.25;

/// The Newton tolerance used when the accuracy is asked for (see the module doc) ...
pub const NEWTON_TOLERANCE: f64 = 1e-4;
/// ... the largest relative change of lambda it made on the ladders ...
pub const NEWTON_TOLERANCE_ERROR: f64 = 1.2e-5;
/// ... and the tolerance for targets tighter than ten times that.
pub const TIGHT_NEWTON_TOLERANCE: f64 = 1e-9;

/// The finest mesh the chooser will pick (cells across the width).
pub const MAX_ACROSS: usize = 128;

/// What the chooser picked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// Cells across the width (even, so a vertex row lies on the midline).
    pub across: usize,
    /// The mesh size that gives `across` cells over the width.
    pub mesh_size_mm: f64,
    /// The Newton tolerance |g|/|g0|.
    pub tolerance: f64,
    /// The model's relative error of lambda for this mesh.
    pub estimated_error: f64,
    /// False when even [`MAX_ACROSS`] does not meet the target (the finest is returned).
    pub meets_target: bool,
}

/// The coarsest even n whose modelled error times [`SAFETY`] is within `target` (relative).
pub fn choose(target: f64, width_mm: f64) -> Choice {
    let mut across = 2;
    while across < MAX_ACROSS && SAFETY * LAMBDA_MODEL.error(across) > target {
        across += 2;
    }
    let estimated_error = LAMBDA_MODEL.error(across);
    Choice {
        across,
        mesh_size_mm: width_mm / across as f64,
        tolerance: if target >= 10.0 * NEWTON_TOLERANCE_ERROR {
            NEWTON_TOLERANCE
        } else {
            TIGHT_NEWTON_TOLERANCE
        },
        estimated_error,
        meets_target: SAFETY * estimated_error <= target,
    }
}

impl Choice {
    /// Set the mesh and tolerance of solve options.
    pub fn apply(&self, options: &mut SolveOptions) {
        options.mesh_size_mm = Some(self.mesh_size_mm);
        options.tolerance = self.tolerance;
    }

    /// A line for the user.
    pub fn describe(&self, target: f64) -> String {
        format!(
            "tolerance_overcurvature = {target}: chose {} cells across the width (mesh size {:.3} mm) and Newton tolerance {:.0e}; estimated error of lambda {:.2}%{}",
            self.across,
            self.mesh_size_mm,
            self.tolerance,
            100.0 * self.estimated_error,
            if self.meets_target {
                String::new()
            } else {
                format!(" (the finest mesh allowed, {MAX_ACROSS} across, does not meet the target)")
            }
        )
    }
}
