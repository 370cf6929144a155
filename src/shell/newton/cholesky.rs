//! Sparse Cholesky from faer: symbolic analysis once per solve, numeric factorisation per
//! iteration, and a growing diagonal shift when the matrix is not positive definite.

use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};

/// Sparse Cholesky with the symbolic analysis (AMD ordering, supernodes) done once and the
/// numeric factorisation refilled per iteration. Supernodal is forced: faer's automatic
/// choice picks the simplicial kernel for these meshes, which is markedly slower here. Runs
/// sequentially, so the factors are bit-for-bit reproducible.
pub(crate) struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
    /// Scratch for shifted copies of the matrix.
    shifted: Vec<f64>,
    /// The ladder rung of the last [`Cholesky::factor_shifted`] when it needed a shift.
    last_rung: Option<usize>,
    /// The rung of the last shifted factorisation, kept across unshifted ones.
    recent_rung: Option<usize>,
    /// Numeric factorisations attempted, failed ones included.
    pub(crate) factorisations: usize,
}

/// The shifts `factor_shifted` tries: tenfold from 1e-10 of `floor` while at most 1e10 of
/// it (built by repeated multiplication, so every rung is the same number on every call).
fn ladder(floor: f64) -> Vec<f64> {
    let mut rungs = Vec::with_capacity(21);
    let mut sigma = 1e-10 * floor;
    while sigma <= 1e10 * floor {
        rungs.push(sigma);
        sigma *= 10.0;
    }
    rungs
}

/// The symbolic analysis the solve uses (AMD ordering, forced supernodal) of `pattern`
/// (upper triangle): shared with the cost estimate, so the fill it counts is the solve's.
pub(crate) fn analyse(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> Result<SymbolicCholesky<usize>> {
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    factorize_symbolic_cholesky(pattern, Side::Upper, SymmetricOrdering::Amd, params)
        .map_err(|e| Error::Solver(format!("symbolic Cholesky failed: {e:?}")))
}

impl Cholesky {
    /// The symbolic analysis of `pattern` (upper triangle).
    pub(crate) fn new(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Cholesky> {
        let symbolic = analyse(pattern)?;
        let factor_mem = MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        let solve_mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        Ok(Cholesky {
            values: vec![0.0; symbolic.len_val()],
            symbolic,
            factor_mem,
            solve_mem,
            shifted: Vec::new(),
            last_rung: None,
            recent_rung: None,
            factorisations: 0,
        })
    }

    /// Factor `a`; false when it is not numerically positive definite.
    pub(crate) fn factor(&mut self, a: SparseColMatRef<'_, usize, f64>) -> bool {
        self.factorisations += 1;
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

    /// Factor `values + sigma I` (`diag_pos`: the diagonal's slots in `values`).
    pub(crate) fn factor_with_shift(
        &mut self,
        pattern: SymbolicSparseColMatRef<'_, usize>,
        diag_pos: &[usize],
        values: &[f64],
        sigma: f64,
    ) -> bool {
        let mut shifted = std::mem::take(&mut self.shifted);
        shifted.clear();
        shifted.extend_from_slice(values);
        for &p in diag_pos {
            shifted[p] += sigma;
        }
        let ok = self.factor(SparseColMatRef::new(pattern, &shifted));
        self.shifted = shifted;
        ok
    }

    /// Factor `values`, or when it is not positive definite `values + sigma I` with sigma
    /// the smallest rung of a tenfold ladder from 1e-10 of `scale` (the mean |diagonal|) up
    /// to 1e10 of it. An indefinite true Hessian is thus kept, shifted, rather than swapped
    /// for Gauss-Newton: on thin rings that converges in far fewer iterations. Returns the
    /// shift used (0 when none was needed); an error when even the largest shift fails.
    ///
    /// Successive Hessians of a solve need about the same shift, and a failed factorisation
    /// costs as much as one that succeeds: after a shifted factorisation at rung k the next
    /// call starts by testing rung k - 1. When that fails, the climb starts at rung k
    /// (success is monotone in sigma, so no lower rung can succeed): two factorisations
    /// instead of k + 2. When it succeeds, the shift fell and [`Cholesky::descend`] finds
    /// how far, so the shift is the smallest that works either way. After unshifted
    /// factorisations, an indefinite matrix is probed the same way next to the rung last
    /// needed rather than climbed to from the bottom: indefinite steps come in runs of
    /// about the same shift, with unshifted ones between.
    pub(crate) fn factor_shifted(
        &mut self,
        pattern: SymbolicSparseColMatRef<'_, usize>,
        diag_pos: &[usize],
        values: &[f64],
        scale: f64,
    ) -> Result<f64> {
        let rungs = ladder(scale.max(1e-300));
        let mut from = 0;
        if let Some(k) = self.last_rung.filter(|&k| k > 0 && k <= rungs.len()) {
            if !self.factor_with_shift(pattern, diag_pos, values, rungs[k - 1]) {
                from = k;
            } else {
                // The shift fell; it often falls to zero at once.
                self.last_rung = None;
                if self.factor(SparseColMatRef::new(pattern, values)) {
                    return Ok(0.0);
                }
                return Ok(self.descend(pattern, diag_pos, values, &rungs, k - 1, false));
            }
        }
        self.last_rung = None;
        if from == 0 {
            if self.factor(SparseColMatRef::new(pattern, values)) {
                return Ok(0.0);
            }
            if let Some(m) = self.recent_rung.filter(|&m| m > 0 && m < rungs.len()) {
                if self.factor_with_shift(pattern, diag_pos, values, rungs[m - 1]) {
                    return Ok(self.descend(pattern, diag_pos, values, &rungs, m - 1, true));
                }
                from = m;
            }
        }
        for (k, &sigma) in rungs.iter().enumerate().skip(from) {
            if self.factor_with_shift(pattern, diag_pos, values, sigma) {
                self.last_rung = Some(k);
                self.recent_rung = Some(k);
                return Ok(sigma);
            }
        }
        Err(Error::Solver("Hessian factorisation failed".into()))
    }

    /// The smallest shift that factors when rung `ok` is known to and the unshifted matrix
    /// does not: down the ladder from `ok` while rungs factor, the factor of the shift
    /// returned left in place (`in_place`: rung `ok`'s factor is the one held now).
    fn descend(
        &mut self,
        pattern: SymbolicSparseColMatRef<'_, usize>,
        diag_pos: &[usize],
        values: &[f64],
        rungs: &[f64],
        ok: usize,
        mut in_place: bool,
    ) -> f64 {
        let mut lowest = ok;
        while lowest > 0 {
            in_place = self.factor_with_shift(pattern, diag_pos, values, rungs[lowest - 1]);
            if !in_place {
                break;
            }
            lowest -= 1;
        }
        if !in_place {
            // The last factorisation tried failed: redo the lowest that succeeded.
            self.factor_with_shift(pattern, diag_pos, values, rungs[lowest]);
        }
        self.last_rung = Some(lowest);
        self.recent_rung = Some(lowest);
        rungs[lowest]
    }

    /// Solve `A x = rhs` in place with the last successful factorisation.
    pub(crate) fn solve(&mut self, rhs: &mut Mat<f64>) {
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut self.solve_mem),
        );
    }

    /// `A x = b` for a vector, with the last successful factorisation.
    pub(crate) fn solve_vec(&mut self, b: &[f64]) -> Vec<f64> {
        let mut rhs = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
        self.solve(&mut rhs);
        (0..b.len()).map(|i| rhs[(i, 0)]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::SymbolicSparseColMat;

    /// The upper triangle of the symmetric 2 x 2 matrix [[a, b], [b, c]].
    fn two_by_two() -> SymbolicSparseColMat<usize> {
        SymbolicSparseColMat::new_checked(2, 2, vec![0, 1, 3], None, vec![0, 0, 1])
    }

    #[test]
    fn a_positive_definite_matrix_factors_unshifted_and_solves() {
        let pattern = two_by_two();
        let mut chol = Cholesky::new(pattern.as_ref()).unwrap();
        let values = [4.0, 1.0, 3.0];
        let shift = chol
            .factor_shifted(pattern.as_ref(), &[0, 2], &values, 3.5)
            .unwrap();
        assert_eq!(shift, 0.0);
        let x = chol.solve_vec(&[1.0, 2.0]);
        assert!((4.0 * x[0] + x[1] - 1.0).abs() < 1e-12);
        assert!((x[0] + 3.0 * x[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn an_indefinite_matrix_factors_with_the_smallest_tenfold_shift_that_works() {
        // Eigenvalues 4 and -2: shifts 1e-10 .. 1 of the scale fail, 10 succeeds.
        let pattern = two_by_two();
        let mut chol = Cholesky::new(pattern.as_ref()).unwrap();
        let values = [1.0, 3.0, 1.0];
        let shift = chol
            .factor_shifted(pattern.as_ref(), &[0, 2], &values, 1.0)
            .unwrap();
        assert!((shift - 10.0).abs() < 1e-9, "shift {shift}");
        // The solve is with the shifted matrix [[11, 3], [3, 11]].
        let x = chol.solve_vec(&[14.0, 14.0]);
        assert!((x[0] - 1.0).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12);
    }

    /// Factor `values` with a fresh ladder and with `chol`'s remembered one: the shifts must
    /// agree. Returns the factorisations `chol` spent.
    fn same_shift_as_fresh(chol: &mut Cholesky, values: &[f64]) -> usize {
        let pattern = two_by_two();
        let mut fresh = Cholesky::new(pattern.as_ref()).unwrap();
        let expected = fresh
            .factor_shifted(pattern.as_ref(), &[0, 2], values, 1.0)
            .unwrap();
        let before = chol.factorisations;
        let shift = chol
            .factor_shifted(pattern.as_ref(), &[0, 2], values, 1.0)
            .unwrap();
        assert_eq!(shift, expected, "{values:?}");
        // The factor left in place is that of the shifted matrix.
        let x = chol.solve_vec(&[values[0] + shift + values[1], values[1] + values[2] + shift]);
        assert!(
            (x[0] - 1.0).abs() < 1e-9 && (x[1] - 1.0).abs() < 1e-9,
            "{x:?}"
        );
        chol.factorisations - before
    }

    #[test]
    fn the_shift_search_starts_next_to_the_last_shift_and_finds_the_same_one() {
        let pattern = two_by_two();
        let mut chol = Cholesky::new(pattern.as_ref()).unwrap();
        // Lowest eigenvalue -2: rung 1e1 factors (the unshifted try and 11 rungs first).
        let deep = [1.0, 3.0, 1.0];
        assert_eq!(same_shift_as_fresh(&mut chol, &deep), 13);
        // The same matrix again: the rung below fails, the rung itself succeeds.
        assert_eq!(same_shift_as_fresh(&mut chol, &deep), 2);
        // A milder one (lowest eigenvalue -0.02, rung 1e-1): found going down.
        let mild = [1.0, 1.02, 1.0];
        same_shift_as_fresh(&mut chol, &mild);
        // A deeper one than last time: found going up.
        same_shift_as_fresh(&mut chol, &deep);
        // Positive definite after a shift: unshifted.
        let pd = [4.0, 1.0, 3.0];
        assert_eq!(same_shift_as_fresh(&mut chol, &pd), 2);
        assert_eq!(same_shift_as_fresh(&mut chol, &pd), 1);
        // Indefinite again after unshifted steps: the unshifted try, then next to the rung
        // last needed (its lower neighbour fails, it succeeds), not the climb from 1e-10.
        assert_eq!(same_shift_as_fresh(&mut chol, &deep), 3);
        same_shift_as_fresh(&mut chol, &pd);
        // A milder one after unshifted steps: found going down from there.
        same_shift_as_fresh(&mut chol, &mild);
    }

    #[test]
    fn a_matrix_no_shift_mends_is_an_error() {
        let pattern = two_by_two();
        let mut chol = Cholesky::new(pattern.as_ref()).unwrap();
        let values = [f64::NAN, 0.0, 1.0];
        assert!(chol
            .factor_shifted(pattern.as_ref(), &[0, 2], &values, 1.0)
            .is_err());
    }
}
