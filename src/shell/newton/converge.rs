//! When Newton stops: the tolerance on |g| / |g0|, and the two round-off floors below which
//! the tolerance cannot be met in double precision (the gradient's, probed by a rigid
//! translation, and the energy's, read from the Newton decrement).

/// Why Newton stopped. In JSON as `as_str` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Relative gradient norm below the tolerance, or the gradient at its round-off floor (no
    /// smaller than its change under a rigid translation of the state, which leaves U
    /// unchanged): the tolerance cannot be met in double precision, as on nearly
    /// unfrustrated ribbons whose U is itself at round-off level.
    Converged,
    /// Iteration budget spent.
    MaxIterations,
    /// No step decreased the energy (the energy is at round-off level of its minimum).
    LineSearch,
}

impl StopReason {
    /// The name the JSON output and reports use.
    pub fn as_str(&self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::MaxIterations => "max_iterations",
            StopReason::LineSearch => "line_search",
        }
    }
}

/// The relative gradient |g| / |g0| (0 when the first gradient already vanished).
pub(crate) fn relative(gnorm: f64, g0: f64) -> f64 {
    if g0 > 0.0 {
        gnorm / g0
    } else {
        0.0
    }
}

/// Whether |g| meets the tolerance.
pub(crate) fn within_tolerance(gnorm: f64, g0: f64, tolerance: f64) -> bool {
    g0 == 0.0 || gnorm / g0 < tolerance
}

/// The translation of the gradient probe, per coordinate as a fraction of the model's size:
/// unequal and irrational-looking so that no coordinate's round-off cancels.
const PROBE_SHIFT: [f64; 3] = [0.37, -0.29, 0.23];

/// `q` with its first `nv` vertices translated rigidly by [`PROBE_SHIFT`] times
/// `length_mm` (edge angles untouched).
pub(crate) fn translated(q: &[f64], nv: usize, length_mm: f64) -> Vec<f64> {
    let mut moved = q.to_vec();
    for p in moved[..3 * nv].chunks_exact_mut(3) {
        for k in 0..3 {
            p[k] += PROBE_SHIFT[k] * length_mm;
        }
    }
    moved
}

/// The gradient's round-off floor. U is invariant under translation, so the gradient `gt`
/// at a translated copy of the state differs from `g` only by round-off (positions of size
/// R carry an absolute error eps R, which the strains divide by the edge length): a
/// gradient within a few times that difference cannot be reduced in f64, and the state is
/// as converged as double precision resolves. A floor within 100x of the initial gradient
/// `g0` is no floor but a broken state (nearly degenerate triangles amplify round-off
/// without bound).
pub(crate) fn at_gradient_floor(g: &[f64], gt: &[f64], gnorm: f64, g0: f64) -> bool {
    let noise = g
        .iter()
        .zip(gt)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    gnorm.is_finite() && gnorm <= 4.0 * noise && noise <= 1e-2 * g0
}

/// The energy's round-off floor: with the true Hessian positive definite (`exact` and no
/// `shift`), the most the quadratic model says U can still fall, half the Newton decrement
/// -g.d (`-slope`), lies below what U resolves in f64. On thin strongly curved rings this
/// happens with |g| / |g0| still far above the tolerance: no step can pass Armijo there.
pub(crate) fn at_energy_floor(exact: bool, shift: f64, slope: f64, energy: f64) -> bool {
    exact && shift == 0.0 && -slope <= 1e-14 * energy.abs()
}

/// The stop reason of a stalled line search: converged when either floor is reached
/// (`gradient_floor` is only asked when the energy's is not), else a line-search failure.
pub(crate) fn stalled(energy_floor: bool, gradient_floor: impl FnOnce() -> bool) -> StopReason {
    if energy_floor || gradient_floor() {
        StopReason::Converged
    } else {
        StopReason::LineSearch
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_probe_translates_vertices_rigidly_and_leaves_angles() {
        let q = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.5];
        let m = translated(&q, 2, 10.0);
        assert_eq!(m[6], 0.5);
        for v in 0..2 {
            for k in 0..3 {
                let moved = m[3 * v + k] - q[3 * v + k];
                assert!((moved - 10.0 * PROBE_SHIFT[k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn a_gradient_no_larger_than_its_translation_noise_is_at_its_floor() {
        let g0 = 1.0;
        // |g| = 1e-9 with noise 1e-9: at the floor.
        assert!(at_gradient_floor(&[1e-9, 0.0], &[0.0, 0.0], 1e-9, g0));
        // |g| = 1e-6 with noise 1e-9: still reducible.
        assert!(!at_gradient_floor(
            &[1e-6, 0.0],
            &[1e-6 - 1e-9, 0.0],
            1e-6,
            g0
        ));
        // Noise near the initial gradient: a broken state, not a floor.
        assert!(!at_gradient_floor(&[0.5, 0.0], &[0.0, 0.0], 0.5, g0));
    }

    #[test]
    fn the_energy_floor_needs_the_unshifted_true_hessian() {
        assert!(at_energy_floor(true, 0.0, -1e-20, 1.0));
        assert!(!at_energy_floor(true, 1e-6, -1e-20, 1.0));
        assert!(!at_energy_floor(false, 0.0, -1e-20, 1.0));
        assert!(!at_energy_floor(true, 0.0, -1e-10, 1.0));
    }

    #[test]
    fn a_stall_at_a_floor_converges_and_elsewhere_fails() {
        assert_eq!(stalled(true, || unreachable!()), StopReason::Converged);
        assert_eq!(stalled(false, || true), StopReason::Converged);
        assert_eq!(stalled(false, || false), StopReason::LineSearch);
    }
}
