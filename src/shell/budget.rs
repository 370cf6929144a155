//! What one solve will cost, known before it runs: its peak memory and its time.
//!
//! The exact estimate builds what the solve builds first — the mesh, the model, the
//! Hessian's sparsity pattern and faer's symbolic Cholesky (AMD ordering, supernodes) — and
//! adds up the buffers the solve then allocates: the Hessian's values and their shifted
//! copy, the factor's fill (`len_val`), faer's scratch, and the per-face and per-edge
//! evaluation buffers. No numeric factorisation is done. The closed form needs nothing but
//! the mesh resolution, so a huge request can be judged without building anything.
//!
//! Both sums are the bytes the solve's own data structures hold; [`OVERHEAD`] scales them
//! to resident memory (allocator slack, vectors grown by doubling, thread stacks), and the
//! time model's constants are calibrated on the mesh ladder of `docs/memory.md`.

use super::element::{FaceOut, FaceRef, NDOF};
use super::hinge::Hinge;
use super::mesh;
use super::model::Model;
use super::newton::{analyse_pattern, upper_columns};
use super::options::SolveOptions;
use super::problem::Problem;
use crate::error::Result;
use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};
use faer::sparse::SymbolicSparseColMat;
use faer::Par;
use std::mem::size_of;

/// Resident bytes per byte of the solve's data structures (calibrated on the ladder).
pub const OVERHEAD: f64 = 1.0;

/// Seconds per assembled face per Newton iteration (gradient and Hessian, on one core).
const ASSEMBLY_S_PER_FACE: f64 = 2.0e-6;
/// Seconds per floating-point operation of the supernodal factorisation.
const FACTOR_S_PER_FLOP: f64 = 3.5e-10;
/// Factorisations of a typical solve: its Newton iterations (Gauss-Newton then true
/// Hessian) and the stability test at the end. Solves that buckle, leave saddles or shift
/// an indefinite Hessian take several times more, which makes the time a rough guide.
pub const TYPICAL_ITERATIONS: f64 = 8.0;
/// Fill of the factor per free DOF and per log2 of the DOF count, for the closed form
/// (the structured meshes' AMD fill grows like n log n).
const FILL_PER_DOF_LOG: f64 = 9.0;
/// Hessian entries (upper triangle) per free DOF, for the closed form.
const PATTERN_PER_DOF: f64 = 30.0;

/// What one solve will cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Triangles of the mesh the solve will build.
    pub triangles: usize,
    /// Free DOFs (vertex coordinates and edge angles).
    pub dofs: usize,
    /// Entries of the Hessian's upper triangle.
    pub hessian_entries: usize,
    /// Entries of the Cholesky factor (the fill of the symbolic analysis).
    pub factor_entries: usize,
    /// Floating-point operations of one numeric factorisation.
    pub factor_flops: f64,
    /// Peak resident bytes of the solve.
    pub peak_bytes: u64,
    /// Seconds of one Newton iteration (assembly, factorisation, solve).
    pub iteration_s: f64,
}

impl Estimate {
    /// Seconds of a solve taking [`TYPICAL_ITERATIONS`] Newton iterations.
    pub fn solve_s(&self) -> f64 {
        TYPICAL_ITERATIONS * self.iteration_s
    }
}

/// Cells (across, along) of the uniform mesh a solve of `problem` with `options` builds.
pub fn cells(problem: &Problem, options: &SolveOptions) -> (usize, usize) {
    let span = problem.span.angle_rad();
    mesh::resolution(
        problem.width_mm,
        problem.mid_radius_mm * span,
        options.target_triangles,
        options.mesh_size_mm,
        options.min_across,
        problem.span.is_closed(),
    )
}

/// Vertices, edges and faces of a grid of `across` x `along` cells.
fn counts(across: usize, along: usize, closed: bool) -> (usize, usize, usize) {
    let nt = if closed { along } else { along + 1 };
    let v = (across + 1) * nt;
    let f = 2 * across * along;
    // Each cell adds its diagonal, its bottom and its left edge; then the open sides.
    let e = 3 * across * along + along + if closed { 0 } else { across };
    (v, e, f)
}

/// The estimate from the mesh resolution alone: nothing is built, so it is safe for any
/// request. Pattern and fill are modelled (`PATTERN_PER_DOF`, `FILL_PER_DOF_LOG`).
pub fn closed_form(problem: &Problem, options: &SolveOptions) -> Estimate {
    let (across, along) = cells(problem, options);
    let (v, e, f) = counts(across, along, problem.span.is_closed());
    let n = 3 * v + e;
    let p = (PATTERN_PER_DOF * n as f64) as usize;
    let l = (FILL_PER_DOF_LOG * n as f64 * (n.max(2) as f64).log2()) as usize;
    // A supernodal factor's flops are about (fill)^2 / n for fronts of similar size.
    let flops = l as f64 * l as f64 / n.max(1) as f64;
    let bytes = mesh_bytes(v, e, f) + pattern_bytes(n, p, f) + 8 * l + 16 * n;
    finish(f, n, p, l, flops, bytes as f64)
}

/// The estimate from the mesh, pattern and symbolic factorisation the solve would build.
/// Costs a model build and an AMD ordering, far less than one numeric factorisation; call
/// [`closed_form`] first for a request that may not fit.
pub fn estimate(problem: &Problem, options: &SolveOptions) -> Result<Estimate> {
    let model = super::build_model(problem, options)?;
    estimate_model(&model)
}

/// The estimate of a solve of `model` (all DOFs counted free: six more than the solve).
pub fn estimate_model(model: &Model) -> Result<Estimate> {
    let m = &model.mesh;
    let (v, e, f) = (m.vertex_count(), m.edges.len(), m.faces.len());
    let n = model.dof_count();
    let free_of: Vec<usize> = (0..n).collect();
    let (col_ptr, row_idx) = upper_columns(&model.face_dofs, &free_of, n);
    let p = row_idx.len();
    let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    let symbolic = analyse_pattern(pattern.as_ref())?;
    drop(pattern);
    let l = symbolic.len_val();
    let scratch = symbolic
        .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
        .unaligned_bytes_required()
        + symbolic
            .solve_in_place_scratch::<f64>(1, Par::Seq)
            .unaligned_bytes_required();
    let (flops, structure) = supernodal_cost(&symbolic);
    let bytes = mesh_bytes(v, e, f) + pattern_bytes(n, p, f) + 8 * l + scratch + structure + 16 * n;
    Ok(finish(f, n, p, l, flops, bytes as f64))
}

/// Flops of one numeric factorisation and the bytes of the symbolic structure. Per
/// supernode of `w` columns with `b` rows below: w^3/3 for its diagonal block, b w^2 for
/// the panel below it and b^2 w for the update it sends to its ancestors.
fn supernodal_cost(symbolic: &SymbolicCholesky<usize>) -> (f64, usize) {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(s) => {
            let (begin, end) = (s.supernode_begin(), s.supernode_end());
            let rows = s.col_ptr_for_row_idx();
            let flops = (0..s.n_supernodes())
                .map(|k| {
                    let w = (end[k] - begin[k]) as f64;
                    let b = (rows[k + 1] - rows[k]) as f64;
                    w * w * w / 3.0 + b * w * w + b * b * w
                })
                .sum();
            let structure = 8 * (s.row_idx().len() + 4 * s.n_supernodes() + 2 * s.nrows());
            (flops, structure)
        }
        SymbolicCholeskyRaw::Simplicial(s) => {
            let l = s.len_val() as f64;
            (
                l * l / s.nrows().max(1) as f64,
                8 * (s.len_val() + 2 * s.nrows()),
            )
        }
    }
}

/// Bytes of the mesh, the model and the evaluation buffers (live through the solve).
fn mesh_bytes(v: usize, e: usize, f: usize) -> usize {
    let mesh = 16 * v + f * (24 + 24 + 24 + 3) + e * (16 + 16);
    let model = f * (size_of::<FaceRef>() + 8 * NDOF) + e * size_of::<Option<[usize; 4]>>();
    // The workspace's per-face results and per-edge hinges; the finished solution's mesh.
    let workspace = f * size_of::<FaceOut>() + e * size_of::<Option<Hinge>>();
    let solution = 40 * v + 40 * f;
    mesh + model + workspace + solution
}

/// Bytes of the free-DOF Hessian: its pattern (and faer's copy of it), each face's value
/// slots, the values and the shifted copy the factorisation tries.
fn pattern_bytes(n: usize, p: usize, f: usize) -> usize {
    let structure = 2 * (8 * (n + 1) + 8 * p) + 8 * n;
    let face_slots = f * 4 * NDOF * NDOF;
    structure + face_slots + 2 * 8 * p
}

fn finish(f: usize, n: usize, p: usize, l: usize, flops: f64, bytes: f64) -> Estimate {
    Estimate {
        triangles: f,
        dofs: n,
        hessian_entries: p,
        factor_entries: l,
        factor_flops: flops,
        peak_bytes: (OVERHEAD * bytes) as u64,
        // Two triangular solves read the factor twice.
        iteration_s: ASSEMBLY_S_PER_FACE * f as f64 + FACTOR_S_PER_FLOP * (flops + 4.0 * l as f64),
    }
}
