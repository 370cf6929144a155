//! Leaving saddle points. A stationary point is not always a minimum: a symmetric state may
//! be a saddle that would rather buckle. At convergence the true Hessian is tested (a
//! Cholesky succeeds only when it is positive definite); at a saddle its lowest mode is
//! found by shifted inverse iteration and a step is taken along it.

use super::cholesky::Cholesky;
use super::pattern::Pattern;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};

/// The lowest eigenpair (mu, unit v) of the symmetric matrix `values` when mu is clearly
/// negative, else None (the matrix factors, or its lowest eigenvalue is round-off).
///
/// The shift sigma at which H + sigma I first factors brackets -mu; a few bisections put it
/// within a few percent, so inverse iteration with H + sigma I converges in a handful of
/// solves (the ratio of its two smallest eigenvalues is then small).
pub(crate) fn negative_mode(
    pattern: &Pattern,
    symbolic: &SymbolicSparseColMat<usize>,
    chol: &mut Cholesky,
    values: &[f64],
) -> Option<(f64, Vec<f64>)> {
    if chol.factor(SparseColMatRef::new(symbolic.as_ref(), values)) {
        return None;
    }
    let scale = pattern.mean_diagonal(values).max(1e-300);
    let sigma = factoring_shift(pattern, symbolic, chol, values, scale)?;
    // Leave the factor of H + sigma I in `chol` for the inverse iteration.
    if !chol.factor_with_shift(symbolic.as_ref(), &pattern.diag_pos, values, sigma) {
        return None;
    }
    let (mu, v) = inverse_iteration(pattern, chol, values)?;
    (mu < -1e-9 * scale).then_some((mu, v))
}

/// A shift sigma, a little above -mu, at which H + sigma I factors: tenfold steps from
/// 1e-12 of `scale` bracket it, eight geometric bisections narrow it. None when no shift up
/// to 1e6 of `scale` factors.
fn factoring_shift(
    pattern: &Pattern,
    symbolic: &SymbolicSparseColMat<usize>,
    chol: &mut Cholesky,
    values: &[f64],
    scale: f64,
) -> Option<f64> {
    let factors_at = |sigma: f64, chol: &mut Cholesky| {
        chol.factor_with_shift(symbolic.as_ref(), &pattern.diag_pos, values, sigma)
    };
    let (mut lo, mut hi) = (0.0, 1e-12 * scale);
    while !factors_at(hi, chol) {
        lo = hi;
        hi *= 10.0;
        if hi > 1e6 * scale {
            return None;
        }
    }
    for _ in 0..8 {
        let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
        if factors_at(mid, chol) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// Inverse iteration with the factor in `chol`, from a deterministic start with every
/// component non-zero, until the Rayleigh quotient mu of `values` settles to 1e-6.
fn inverse_iteration(
    pattern: &Pattern,
    chol: &mut Cholesky,
    values: &[f64],
) -> Option<(f64, Vec<f64>)> {
    let n = pattern.n;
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
        pattern.sym_matvec(values, &v, &mut hv);
        let next: f64 = v.iter().zip(&hv).map(|(a, b)| a * b).sum();
        let converged = (next - mu).abs() <= 1e-6 * next.abs();
        mu = next;
        if converged {
            break;
        }
        v = chol.solve_vec(&v);
    }
    Some((mu, v))
}

/// A step from a saddle along the unit direction of negative curvature `mode` (signed to
/// go downhill against the gradient `g`): scan step lengths from a tenth of the model's
/// size `length_mm` (times the root of the vertex count, as `mode` is a unit vector over
/// all of them) down by halves and keep the lowest energy. None when no length lowers it.
pub(crate) fn escape(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_iteration_finds_the_negative_mode_of_a_saddle() {
        // diag(2, -1, 3): the mode is the second axis, its eigenvalue -1.
        let pattern = Pattern::diagonal(3);
        let symbolic = pattern.symbolic();
        let mut chol = Cholesky::new(symbolic.as_ref()).unwrap();
        let values = [2.0, -1.0, 3.0];
        let (mu, v) = negative_mode(&pattern, &symbolic, &mut chol, &values).unwrap();
        assert!((mu + 1.0).abs() < 1e-6, "mu {mu}");
        assert!(v[1].abs() > 0.999, "{v:?}");
        // A positive definite matrix has no negative mode.
        assert!(negative_mode(&pattern, &symbolic, &mut chol, &[2.0, 1.0, 3.0]).is_none());
    }

    #[test]
    fn the_escape_goes_downhill_along_the_mode() {
        // U = x^2 - y^2 near the saddle at 0, walled at |y| = 1.
        let u = |q: &[f64]| {
            if q[1].abs() > 1.0 {
                f64::INFINITY
            } else {
                q[0] * q[0] - q[1] * q[1]
            }
        };
        let (q, e) = escape(&[0.0, 0.0], 0.0, &[0, 1], &[0.0, 0.0], &[0.0, 1.0], 3.0, &u).unwrap();
        assert!(e < 0.0 && q[0] == 0.0 && q[1].abs() <= 1.0);
    }
}
