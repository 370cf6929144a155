//! Newton's method on the discrete energy, with a sparse Cholesky factorisation from faer.
//!
//! Each iteration assembles per-face Hessians — Gauss-Newton `J^T Q J` (PSD by construction,
//! since the energy is a PSD quadratic form Q in the strains) or per-face eigen-clamped true
//! Hessians, away from the minimum, and the true Hessian near it, where it converges
//! quadratically — factors the free block with a Cholesky whose symbolic analysis (ordering,
//! elimination tree, supernodes) is computed once, and takes an Armijo backtracking step.
//! A factorisation that fails (an indefinite true Hessian) is retried with growing diagonal
//! shifts; measured on the thin R/w = 10 ring, keeping the shifted true Hessian converges in
//! 173 iterations from the same 7-sided seed where falling back to Gauss-Newton took 304.
//!
//! A stationary point is not always a minimum: a symmetric state may be a saddle that would
//! rather buckle. At convergence the true Hessian is tested (a Cholesky succeeds only when it
//! is positive definite); at a saddle the lowest mode is found by shifted inverse iteration,
//! a step is taken along it, and Newton goes on ([`NewtonResult::stable`] reports the test).
//! Six coordinates of three vertices are held fixed to remove rigid motions.

use super::element::{HessianKind, NDOF};
use super::mesh::NONE;
use super::model::{Model, Workspace};
use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Mat, Par, Side};
use std::cell::Cell;
use std::time::Instant;

/// Sparse Cholesky with the symbolic analysis (AMD ordering, supernodes) done once and the
/// numeric factorisation refilled per iteration. Supernodal is forced: faer's automatic
/// choice picks the simplicial kernel for these meshes, which measured ~3x slower. Runs
/// sequentially, so the factors are bit-for-bit reproducible.
struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
}

impl Cholesky {
    fn new(pattern: faer::sparse::SymbolicSparseColMatRef<'_, usize>) -> Result<Cholesky> {
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(pattern, Side::Upper, SymmetricOrdering::Amd, params)
                .map_err(|e| Error::Solver(format!("symbolic Cholesky failed: {e:?}")))?;
        let factor_mem = MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        let solve_mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        Ok(Cholesky {
            values: vec![0.0; symbolic.len_val()],
            symbolic,
            factor_mem,
            solve_mem,
        })
    }

    /// Factor `a`; false when it is not numerically positive definite.
    fn factor(&mut self, a: SparseColMatRef<'_, usize, f64>) -> bool {
        self.symbolic
            .factorize_numeric_llt(
                &mut self.values,
                a,
                Side::Upper,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut self.factor_mem),
                Default::default(),
            )
            .is_ok()
    }

    /// Solve with the last successful factorisation.
    fn solve(&mut self, rhs: &mut Mat<f64>) {
        faer::sparse::linalg::cholesky::LltRef::new(&self.symbolic, &self.values)
            .solve_in_place_with_conj(
                Conj::No,
                rhs.as_mut(),
                Par::Seq,
                MemStack::new(&mut self.solve_mem),
            );
    }
}

/// How the Hessian is made PSD away from the minimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convexify {
    /// Gauss-Newton J^T Q J per face.
    GaussNewton,
    /// True per-face Hessian with negative eigenvalues clamped (21 x 21 eigendecomposition).
    Clamp,
    /// True per-face Hessian with negative eigenvalues mirrored to |lambda|.
    Mirror,
    /// True global Hessian with an adaptive Marquardt shift `mu diag|H|` (a trust region):
    /// the shift grows when the quadratic model mispredicts the energy and shrinks when it
    /// predicts well, so steps follow the true curvature (membrane stiffening under tension,
    /// softening under compression) that Gauss-Newton leaves out.
    TrustRegion,
}

/// Newton settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonSettings {
    /// Stop when |g| / |g0| falls below this.
    pub tolerance: f64,
    pub max_iterations: usize,
    pub convexify: Convexify,
    /// Use the true Hessian once |g| / |g0| is below this.
    pub exact_below: f64,
    /// At convergence, test the true Hessian and leave saddle points along their direction of
    /// negative curvature at most this many times (0: accept any stationary point).
    pub max_saddle_escapes: usize,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings {
            tolerance: 1e-8,
            max_iterations: 1000,
            convexify: Convexify::GaussNewton,
            exact_below: 1e-2,
            max_saddle_escapes: 8,
        }
    }
}

/// Why Newton stopped. In JSON as `as_str` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Relative gradient norm below the tolerance, or the gradient at its round-off floor (no
    /// smaller than its change under a rigid translation of the state, which leaves U
    /// unchanged): the tolerance cannot be met in double precision, as on nearly
    /// unfrustrated ribbons whose U is 1e-20.
    Converged,
    /// Iteration budget spent.
    MaxIterations,
    /// No step decreased the energy (the energy is at round-off level of its minimum).
    LineSearch,
}

impl StopReason {
    pub fn as_str(&self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::MaxIterations => "max_iterations",
            StopReason::LineSearch => "line_search",
        }
    }
}

/// One iteration's state, for progress reporting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    pub iteration: usize,
    pub energy: f64,
    /// |g| / |g0|.
    pub gradient_norm: f64,
}

/// Where a solve's time went, in seconds (wall clock; assembly runs in parallel).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Sparsity pattern and symbolic Cholesky (ordering, supernodes), once per solve.
    pub setup_s: f64,
    /// Element energies, gradients and Hessians, and their scatter into the sparse system.
    pub assembly_s: f64,
    /// Numeric Cholesky factorisations, shifted retries included (and, for the trust
    /// region, its whole step).
    pub factorisation_s: f64,
    /// Triangular solves for the Newton direction.
    pub solve_s: f64,
    /// Energy evaluations of the backtracking line search and the step expansion.
    pub line_search_s: f64,
    /// The stability test at convergence, saddle escapes and round-off probes.
    pub checks_s: f64,
}

impl Timings {
    /// The phases with their names, in the order the solve meets them.
    pub fn parts(&self) -> [(&'static str, f64); 6] {
        [
            ("symbolic setup", self.setup_s),
            ("assembly", self.assembly_s),
            ("factorisation", self.factorisation_s),
            ("triangular solves", self.solve_s),
            ("line search", self.line_search_s),
            ("checks", self.checks_s),
        ]
    }
}

/// Adds the time until it is dropped to a running total.
struct Clock<'a>(&'a Cell<f64>, Instant);

impl Drop for Clock<'_> {
    fn drop(&mut self) {
        self.0.set(self.0.get() + self.1.elapsed().as_secs_f64());
    }
}

fn clock(total: &Cell<f64>) -> Clock<'_> {
    Clock(total, Instant::now())
}

/// Running totals behind [`Timings`].
#[derive(Default)]
struct Clocks {
    setup: Cell<f64>,
    assembly: Cell<f64>,
    factorisation: Cell<f64>,
    solve: Cell<f64>,
    line_search: Cell<f64>,
    checks: Cell<f64>,
}

impl Clocks {
    fn timings(&self) -> Timings {
        Timings {
            setup_s: self.setup.get(),
            assembly_s: self.assembly.get(),
            factorisation_s: self.factorisation.get(),
            solve_s: self.solve.get(),
            line_search_s: self.line_search.get(),
            checks_s: self.checks.get(),
        }
    }
}

/// What Newton returns.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonResult {
    pub state: Vec<f64>,
    pub stop: StopReason,
    pub iterations: usize,
    /// |g| / |g0| at the end.
    pub relative_gradient: f64,
    /// |g| at the end (free DOFs, of U).
    pub gradient_norm: f64,
    /// U after each accepted iteration, starting with the initial state.
    pub energy_history: Vec<f64>,
    /// Steps taken along a direction of negative curvature to leave a saddle point.
    pub saddle_escapes: usize,
    /// Whether the true Hessian at the final state factored as positive definite (a strict
    /// local minimum); None when the solve did not converge.
    pub stable: Option<bool>,
    pub timings: Timings,
}

/// The sparsity pattern of the free-DOF Hessian (upper triangle, CSC) and, per face, the
/// value slot of each local (k, l >= k) pair.
struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    face_pos: Vec<[u32; NDOF * NDOF]>,
    diag_pos: Vec<usize>,
}

impl Pattern {
    fn new(model: &Model, free_of: &[usize], n: usize) -> Pattern {
        // Rows of each column (upper triangle), sorted and deduplicated per column: many
        // small sorts are much cheaper than one sort of every face pair.
        let mut cols: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
        for dofs in &model.face_dofs {
            let fr: Vec<usize> = dofs
                .iter()
                .filter(|&&g| g != NONE && free_of[g] != NONE)
                .map(|&g| free_of[g])
                .collect();
            for &c in &fr {
                cols[c].extend(fr.iter().copied().filter(|&r| r < c));
            }
        }
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::new();
        for (c, rows) in cols.iter_mut().enumerate() {
            rows.sort_unstable();
            rows.dedup();
            row_idx.extend_from_slice(rows);
            col_ptr[c + 1] = row_idx.len();
        }
        drop(cols);
        let find = |r: usize, c: usize| -> usize {
            let rows = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            col_ptr[c]
                + rows
                    .binary_search(&r)
                    .expect("pattern holds every face pair")
        };
        let face_pos = model
            .face_dofs
            .iter()
            .map(|dofs| {
                let mut pos = [u32::MAX; NDOF * NDOF];
                for k in 0..NDOF {
                    for l in k..NDOF {
                        let (gk, gl) = (dofs[k], dofs[l]);
                        if gk == NONE || gl == NONE {
                            continue;
                        }
                        let (fk, fl) = (free_of[gk], free_of[gl]);
                        if fk != NONE && fl != NONE {
                            pos[k * NDOF + l] = find(fk.min(fl), fk.max(fl)) as u32;
                        }
                    }
                }
                pos
            })
            .collect();
        let diag_pos = (0..n).map(|i| find(i, i)).collect();
        Pattern {
            n,
            col_ptr,
            row_idx,
            face_pos,
            diag_pos,
        }
    }

    fn symbolic(&self) -> SymbolicSparseColMat<usize> {
        SymbolicSparseColMat::new_checked(
            self.n,
            self.n,
            self.col_ptr.clone(),
            None,
            self.row_idx.clone(),
        )
    }
}

/// Minimise U over the free DOFs starting from `q0`; `fixed` lists the held DOFs.
pub fn minimize(
    model: &Model,
    q0: Vec<f64>,
    fixed: &[usize],
    settings: &NewtonSettings,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
) -> Result<NewtonResult> {
    let ndof = model.dof_count();
    let mut free_of = vec![0usize; ndof];
    for &d in fixed {
        free_of[d] = NONE;
    }
    let mut free = Vec::with_capacity(ndof);
    for (d, slot) in free_of.iter_mut().enumerate() {
        if *slot != NONE {
            *slot = free.len();
            free.push(d);
        }
    }
    let n = free.len();
    let clocks = Clocks::default();
    let (pattern, symbolic, mut chol) = {
        let _c = clock(&clocks.setup);
        let pattern = Pattern::new(model, &free_of, n);
        let symbolic = pattern.symbolic();
        let chol = Cholesky::new(symbolic.as_ref())?;
        (pattern, symbolic, chol)
    };

    let total = |q: &[f64]| {
        let (s, b) = model.energy(q);
        s + b
    };
    let mut q = q0;
    let mut energy = total(&q);
    if !energy.is_finite() {
        return Err(Error::Solver(
            "the initial state has a non-finite energy (a degenerate triangle: a rolled start \
             such as solver.initial = \"toroidal\" can fold a mesh cell onto itself when kappa \
             times the cell width nears 2 pi; refine solver.target_triangles or start \"flat\")"
                .into(),
        ));
    }
    let mut history = vec![energy];
    let mut g0_norm = None;
    let mut values = vec![0.0; pattern.row_idx.len()];
    let mut stop = StopReason::MaxIterations;
    let mut rel = f64::INFINITY;
    let mut gnorm = f64::INFINITY;
    let mut iterations = 0;
    let mut ws = Workspace::default();
    let report = |iteration: usize, energy: f64, gradient_norm: f64| {
        if let Some(p) = progress {
            p(Progress {
                iteration,
                energy,
                gradient_norm,
            });
        }
    };
    // Scatter per-face gradients (and Hessians) into the free-DOF system, serially in face
    // order (deterministic); returns |g|.
    let scatter = |ws: &Workspace, g: &mut [f64], mut values: Option<&mut Vec<f64>>| -> f64 {
        g.iter_mut().for_each(|v| *v = 0.0);
        for (f, o) in ws.faces.iter().enumerate() {
            let dofs = &model.face_dofs[f];
            let pos = &pattern.face_pos[f];
            for k in 0..NDOF {
                let gk = dofs[k];
                if gk == NONE || free_of[gk] == NONE {
                    continue;
                }
                g[free_of[gk]] += o.grad[k];
                if let Some(vals) = values.as_deref_mut() {
                    for l in k..NDOF {
                        let p = pos[k * NDOF + l];
                        if p != u32::MAX {
                            vals[p as usize] += o.hess[k][l];
                        }
                    }
                }
            }
        }
        g.iter().map(|v| v * v).sum::<f64>().sqrt()
    };

    // The gradient's round-off floor (`g` is the gradient at `q`, already evaluated). U is
    // invariant under translation, so the gradient at a translated copy of the state differs
    // from `g` only by round-off (positions of size R carry an absolute error eps R, which the
    // strains divide by the edge length): a gradient within a few times that difference
    // cannot be reduced in f64, and the state is as converged as double precision resolves.
    let length_mm = model_length_mm(model);
    let nv = model.vertex_count();
    let at_round_off = |q: &[f64], g: &[f64], gnorm: f64, g0: f64, ws: &mut Workspace| -> bool {
        let _c = clock(&clocks.checks);
        let mut moved = q.to_vec();
        for p in moved[..3 * nv].chunks_exact_mut(3) {
            p[0] += 0.37 * length_mm;
            p[1] -= 0.29 * length_mm;
            p[2] += 0.23 * length_mm;
        }
        let mut gt = vec![0.0; n];
        model.evaluate_into(&moved, HessianKind::None, ws);
        scatter(ws, &mut gt, None);
        let noise = g
            .iter()
            .zip(&gt)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        // A floor within 100x of the initial gradient is no floor but a broken state (nearly
        // degenerate triangles amplify round-off without bound).
        gnorm.is_finite() && gnorm <= 4.0 * noise && noise <= 1e-2 * g0
    };

    let mut escapes = 0;
    let mut stable = None;
    let mut mu = 1e-4;
    for it in 0..=settings.max_iterations {
        let trust = settings.convexify == Convexify::TrustRegion;
        let exact = rel < settings.exact_below;
        let kind = if exact {
            HessianKind::Exact
        } else {
            match settings.convexify {
                Convexify::GaussNewton => HessianKind::GaussNewton,
                Convexify::Clamp => HessianKind::Projected,
                Convexify::Mirror => HessianKind::Mirrored,
                Convexify::TrustRegion => HessianKind::GaussNewton,
            }
        };
        // In the true-Hessian phase convergence is likely: test it on the (cheaper)
        // gradient before paying for second derivatives.
        let mut g = vec![0.0; n];
        let mut converged = false;
        let mut assembled = None;
        if exact {
            {
                let _c = clock(&clocks.assembly);
                model.evaluate_into(&q, HessianKind::None, &mut ws);
                gnorm = scatter(&ws, &mut g, None);
            }
            let g0 = g0_norm.unwrap_or(gnorm);
            if g0 == 0.0 || gnorm / g0 < settings.tolerance {
                rel = if g0 > 0.0 { gnorm / g0 } else { 0.0 };
                report(it, energy, rel);
                converged = true;
            }
        }
        if !converged {
            {
                let _c = clock(&clocks.assembly);
                model.evaluate_into(&q, kind, &mut ws);
                values.iter_mut().for_each(|v| *v = 0.0);
                gnorm = scatter(&ws, &mut g, Some(&mut values));
            }
            assembled = Some(kind);
            if !gnorm.is_finite() {
                return Err(Error::Solver(format!(
                    "non-finite gradient at iteration {it}"
                )));
            }
            let g0 = *g0_norm.get_or_insert(gnorm);
            rel = if g0 > 0.0 { gnorm / g0 } else { 0.0 };
            report(it, energy, rel);
            converged = rel < settings.tolerance || gnorm == 0.0;
        }
        if converged {
            let _c = clock(&clocks.checks);
            stop = StopReason::Converged;
            if settings.max_saddle_escapes == 0 {
                break;
            }
            // A stationary point: is it a minimum? Test the true Hessian; at a saddle (a
            // symmetric state that would rather buckle, say) step along the direction of
            // negative curvature and go on.
            if assembled != Some(HessianKind::Exact) {
                model.evaluate_into(&q, HessianKind::Exact, &mut ws);
                values.iter_mut().for_each(|v| *v = 0.0);
                scatter(&ws, &mut g, Some(&mut values));
            }
            let Some((_, mode)) = negative_mode(&pattern, &symbolic, &mut chol, &values) else {
                stable = Some(true);
                break;
            };
            stable = Some(false);
            if escapes == settings.max_saddle_escapes || it == settings.max_iterations {
                break;
            }
            let Some((qn, en)) = escape(&q, energy, &free, &g, &mode, length_mm, &total) else {
                break;
            };
            stop = StopReason::MaxIterations;
            stable = None;
            escapes += 1;
            iterations = it + 1;
            q = qn;
            energy = en;
            history.push(en);
            rel = f64::INFINITY;
            continue;
        }
        if it == settings.max_iterations {
            if at_round_off(&q, &g, gnorm, g0_norm.unwrap_or(gnorm), &mut ws) {
                stop = StopReason::Converged;
            }
            break;
        }
        iterations = it + 1;

        if trust {
            let _c = clock(&clocks.factorisation);
            match trust_step(
                &TrustSystem {
                    pattern: &pattern,
                    symbolic: &symbolic,
                    values: &values,
                    free: &free,
                },
                &mut chol,
                &q,
                energy,
                &g,
                &mut mu,
                &total,
            ) {
                Some((qn, en)) => {
                    q = qn;
                    energy = en;
                    history.push(en);
                }
                None => {
                    stop = StopReason::LineSearch;
                    break;
                }
            }
            continue;
        }

        // Factor; on failure shift the diagonal (a true Hessian that is indefinite first
        // falls back to the PSD one on the next iteration).
        let mean_diag = pattern
            .diag_pos
            .iter()
            .map(|&p| values[p].abs())
            .sum::<f64>()
            / n as f64;
        let mut shift = 0.0;
        let mut shifted = Vec::new();
        loop {
            let vals: &[f64] = if shift > 0.0 {
                shifted.clone_from(&values);
                for &p in &pattern.diag_pos {
                    shifted[p] += shift;
                }
                &shifted
            } else {
                &values
            };
            let mat = SparseColMatRef::new(symbolic.as_ref(), vals);
            let factored = {
                let _c = clock(&clocks.factorisation);
                chol.factor(mat)
            };
            match factored {
                true => break,
                false => {
                    shift = if shift == 0.0 {
                        1e-10 * mean_diag.max(1e-300)
                    } else {
                        shift * 10.0
                    };
                    if shift > 1e10 * mean_diag.max(1e-300) {
                        return Err(Error::Solver("Hessian factorisation failed".into()));
                    }
                }
            }
        }
        let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| -g[i]);
        {
            let _c = clock(&clocks.solve);
            chol.solve(&mut rhs);
        }
        let mut d: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        let mut slope: f64 = d.iter().zip(&g).map(|(a, b)| a * b).sum();
        if slope.is_nan() || slope >= 0.0 || d.iter().any(|v| !v.is_finite()) {
            d = g.iter().map(|v| -v).collect();
            slope = -gnorm * gnorm;
        }

        // Armijo backtracking.
        let line_search = clock(&clocks.line_search);
        let mut t = 1.0;
        let mut accepted = None;
        let mut trial = q.clone();
        for _ in 0..40 {
            for (i, &gi) in free.iter().enumerate() {
                trial[gi] = q[gi] + t * d[i];
            }
            let e = total(&trial);
            if e.is_finite() && e <= energy + 1e-4 * t * slope {
                accepted = Some(e);
                break;
            }
            // Round-off floor: the decrease Newton predicts is below what the energy can
            // resolve, so Armijo cannot be met; accept a full step that does not raise the
            // energy at all (an accepted step never raises it, not even by round-off).
            if t == 1.0 && e.is_finite() && (-slope) < 1e-13 * energy.abs() && e <= energy {
                accepted = Some(e);
                break;
            }
            t *= 0.5;
        }
        // Expansion: a full step that lowers U by about as much as the linear model says
        // (a quadratic model would give half) has found no curvature along d, as on the soft
        // near-zero modes of long thick arcs, where the true Hessian is singular to
        // round-off and shifted steps of a few mm each lower U by 1e-12 for hundreds of
        // iterations. Doubling the step while U keeps falling costs one energy each.
        if let Some(mut best) = accepted {
            if t == 1.0 && energy - best > 0.9 * (-slope) {
                let mut longer = trial.clone();
                let mut tk = 1.0;
                for _ in 0..10 {
                    tk *= 2.0;
                    for (i, &gi) in free.iter().enumerate() {
                        longer[gi] = q[gi] + tk * d[i];
                    }
                    let e = total(&longer);
                    if !(e.is_finite() && e < best) {
                        break;
                    }
                    best = e;
                    std::mem::swap(&mut trial, &mut longer);
                }
                accepted = Some(best);
            }
        }
        drop(line_search);
        // The energy's round-off floor: with the true Hessian positive definite (no shift),
        // the most the quadratic model says U can still fall, half the Newton decrement
        // -g.d, lies below what U resolves in f64. Measured on a thin ring (R/w = 0.6,
        // t/w = 1e-3, kappa w = pi): -g.d = 9e-23 at U = 1.25e-6 with a 2e-8 mm step, where
        // U's round-off is 3e-21, so no step can pass Armijo though |g| / |g0| is 1e-6.
        let decrement_floor = exact && shift == 0.0 && -slope <= 1e-14 * energy.abs();
        match accepted {
            // A backtracked step that leaves U unchanged is no progress: the line search has
            // stalled (at the round-off floor, or not).
            Some(e) if t < 1.0 && e >= energy => {
                stop = if decrement_floor
                    || at_round_off(&q, &g, gnorm, g0_norm.unwrap_or(gnorm), &mut ws)
                {
                    StopReason::Converged
                } else {
                    StopReason::LineSearch
                };
                break;
            }
            Some(e) => {
                q = trial;
                energy = e;
                history.push(e);
            }
            None => {
                stop = if decrement_floor
                    || at_round_off(&q, &g, gnorm, g0_norm.unwrap_or(gnorm), &mut ws)
                {
                    StopReason::Converged
                } else {
                    StopReason::LineSearch
                };
                break;
            }
        }
    }
    Ok(NewtonResult {
        state: q,
        stop,
        iterations,
        relative_gradient: rel,
        gradient_norm: gnorm,
        energy_history: history,
        saddle_escapes: escapes,
        stable,
        timings: clocks.timings(),
    })
}

/// The model's largest coordinate extent in mm (scales the saddle escape step).
fn model_length_mm(model: &Model) -> f64 {
    let q = model.flat_state();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in q[..3 * model.vertex_count()].chunks_exact(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-12)
}

/// y = H x for a symmetric matrix stored as its upper triangle in `pattern`.
fn sym_matvec(pattern: &Pattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for c in 0..pattern.n {
        let range = pattern.col_ptr[c]..pattern.col_ptr[c + 1];
        for (&r, &v) in pattern.row_idx[range.clone()].iter().zip(&values[range]) {
            y[r] += v * x[c];
            if r != c {
                y[c] += v * x[r];
            }
        }
    }
}

/// The lowest eigenpair (mu, unit v) of the symmetric matrix `values` when mu is clearly
/// negative, else None (the matrix factors, or its lowest eigenvalue is round-off).
///
/// The shift sigma at which H + sigma I first factors brackets -mu; a few bisections put it
/// within a few percent, so inverse iteration with H + sigma I converges in a handful of
/// solves (the ratio of its two smallest eigenvalues is then small).
fn negative_mode(
    pattern: &Pattern,
    symbolic: &SymbolicSparseColMat<usize>,
    chol: &mut Cholesky,
    values: &[f64],
) -> Option<(f64, Vec<f64>)> {
    if chol.factor(SparseColMatRef::new(symbolic.as_ref(), values)) {
        return None;
    }
    let n = pattern.n;
    let scale = (pattern
        .diag_pos
        .iter()
        .map(|&p| values[p].abs())
        .sum::<f64>()
        / n as f64)
        .max(1e-300);
    let mut shifted = values.to_vec();
    let mut factor_at = |sigma: f64, chol: &mut Cholesky| -> bool {
        shifted.copy_from_slice(values);
        for &p in &pattern.diag_pos {
            shifted[p] += sigma;
        }
        chol.factor(SparseColMatRef::new(symbolic.as_ref(), &shifted))
    };
    let (mut lo, mut hi) = (0.0, 1e-12 * scale);
    while !factor_at(hi, chol) {
        lo = hi;
        hi *= 10.0;
        if hi > 1e6 * scale {
            return None;
        }
    }
    for _ in 0..8 {
        let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
        if factor_at(mid, chol) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    if !factor_at(hi, chol) {
        return None;
    }
    // Deterministic start with every component non-zero.
    let mut v: Vec<f64> = (0..n)
        .map(|i| 1.0 + 0.5 * ((i as f64 * 0.618_033_988_75).fract() - 0.5))
        .collect();
    let mut hv = vec![0.0; n];
    let mut mu = f64::INFINITY;
    for _ in 0..40 {
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v.iter_mut().for_each(|x| *x /= norm);
        sym_matvec(pattern, values, &v, &mut hv);
        let next: f64 = v.iter().zip(&hv).map(|(a, b)| a * b).sum();
        let converged = (next - mu).abs() <= 1e-6 * next.abs();
        mu = next;
        if converged {
            break;
        }
        let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| v[i]);
        chol.solve(&mut rhs);
        v = (0..n).map(|i| rhs[(i, 0)]).collect();
    }
    (mu < -1e-9 * scale).then_some((mu, v))
}

/// A step from a saddle along the unit direction of negative curvature `mode` (signed to
/// go downhill): scan step lengths from a tenth of the model's size down by halves and keep
/// the lowest energy. None when no length lowers the energy.
#[allow(clippy::too_many_arguments)]
fn escape(
    q: &[f64],
    energy: f64,
    free: &[usize],
    g: &[f64],
    mode: &[f64],
    length_mm: f64,
    total: &dyn Fn(&[f64]) -> f64,
) -> Option<(Vec<f64>, f64)> {
    let slope: f64 = mode.iter().zip(g).map(|(a, b)| a * b).sum();
    let sign = if slope > 0.0 { -1.0 } else { 1.0 };
    let mut best: Option<(f64, f64)> = None;
    let mut trial = q.to_vec();
    let mut alpha = 0.1 * length_mm * (free.len() as f64 / 3.0).sqrt();
    for _ in 0..40 {
        for (i, &gi) in free.iter().enumerate() {
            trial[gi] = q[gi] + sign * alpha * mode[i];
        }
        let e = total(&trial);
        if e.is_finite() && e < energy && best.is_none_or(|(_, b)| e < b) {
            best = Some((alpha, e));
        }
        alpha *= 0.5;
    }
    let (alpha, e) = best?;
    for (i, &gi) in free.iter().enumerate() {
        trial[gi] = q[gi] + sign * alpha * mode[i];
    }
    Some((trial, e))
}

/// The assembled system a trust-region step works on.
struct TrustSystem<'a> {
    pattern: &'a Pattern,
    symbolic: &'a SymbolicSparseColMat<usize>,
    /// The true Hessian (upper triangle in `pattern`).
    values: &'a [f64],
    free: &'a [usize],
}

/// One accepted trust-region step from `q`: solve (H + mu D) d = -g with D = diag|H|,
/// compare the energy drop with the quadratic model's `-(g.d + d.H d / 2)`, and adapt mu
/// (x4 on a poor or failed step, /3 on a good one). None when no shift gives a decrease.
#[allow(clippy::too_many_arguments)]
fn trust_step(
    sys: &TrustSystem<'_>,
    chol: &mut Cholesky,
    q: &[f64],
    energy: f64,
    g: &[f64],
    mu: &mut f64,
    total: &dyn Fn(&[f64]) -> f64,
) -> Option<(Vec<f64>, f64)> {
    let (pattern, values) = (sys.pattern, sys.values);
    let n = pattern.n;
    let diag: Vec<f64> = pattern.diag_pos.iter().map(|&p| values[p].abs()).collect();
    let floor = 1e-12 * diag.iter().fold(0.0f64, |m, &v| m.max(v)).max(1e-300);
    let mut shifted = values.to_vec();
    let mut trial = q.to_vec();
    let mut hd = vec![0.0; n];
    for _ in 0..60 {
        shifted.copy_from_slice(values);
        for (i, &p) in pattern.diag_pos.iter().enumerate() {
            shifted[p] += *mu * diag[i].max(floor);
        }
        if !chol.factor(SparseColMatRef::new(sys.symbolic.as_ref(), &shifted)) {
            *mu = (*mu * 4.0).max(1e-8);
            continue;
        }
        let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| -g[i]);
        chol.solve(&mut rhs);
        let d: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        sym_matvec(pattern, values, &d, &mut hd);
        let gd: f64 = g.iter().zip(&d).map(|(a, b)| a * b).sum();
        let dhd: f64 = d.iter().zip(&hd).map(|(a, b)| a * b).sum();
        let predicted = -(gd + 0.5 * dhd);
        for (i, &gi) in sys.free.iter().enumerate() {
            trial[gi] = q[gi] + d[i];
        }
        let e = total(&trial);
        if !(e.is_finite() && predicted.is_finite() && predicted > 0.0) {
            *mu = (*mu * 4.0).max(1e-8);
            continue;
        }
        // At the round-off floor the model's decrease is below what U resolves: accept a
        // step that does not raise U at all.
        let floor_step = predicted < 1e-13 * energy.abs() && e <= energy;
        let rho = (energy - e) / predicted;
        if floor_step || (rho > 1e-4 && e < energy) {
            if rho > 0.75 {
                *mu = (*mu / 3.0).max(1e-12);
            } else if rho < 0.25 {
                *mu *= 2.0;
            }
            return Some((trial, e));
        }
        *mu = (*mu * 4.0).max(1e-8);
        if *mu > 1e12 {
            return None;
        }
    }
    None
}
