//! The step along a Newton direction: Armijo backtracking, a full step accepted at the
//! energy's round-off floor, and doubling of a full step that met no curvature.

/// What the line search found along `d` from `q`.
pub(crate) struct Step {
    /// The step length tried last (1 for a full step; the expansion is not counted).
    pub(crate) t: f64,
    /// The accepted state's energy, None when no length was accepted.
    pub(crate) energy: Option<f64>,
    /// The accepted state (the last trial when none was).
    pub(crate) state: Vec<f64>,
}

impl Step {
    /// A backtracked step that leaves U unchanged is no progress: the search has stalled
    /// (at the round-off floor, or not), as when no step was accepted at all.
    pub(crate) fn stalled(&self, energy: f64) -> bool {
        match self.energy {
            Some(e) => self.t < 1.0 && e >= energy,
            None => true,
        }
    }
}

/// The path a search follows: the line `q + t d`, or with an acceleration `a` the
/// parabola `q + t d + t^2/2 a` (whose tangent at t = 0 is still d).
#[derive(Clone, Copy)]
pub(crate) struct Path<'a> {
    /// The direction, over the free DOFs.
    pub(crate) d: &'a [f64],
    /// The second-order correction, when there is one.
    pub(crate) a: Option<&'a [f64]>,
}

/// `q` with its free DOFs moved to the point `t` of `path` (`free[i]`: the global DOF of
/// free DOF i).
fn place(out: &mut [f64], q: &[f64], free: &[usize], t: f64, path: Path<'_>) {
    match path.a {
        None => {
            for (i, &gi) in free.iter().enumerate() {
                out[gi] = q[gi] + t * path.d[i];
            }
        }
        Some(a) => {
            let half_t2 = 0.5 * t * t;
            for (i, &gi) in free.iter().enumerate() {
                out[gi] = q[gi] + t * path.d[i] + half_t2 * a[i];
            }
        }
    }
}

/// Armijo backtracking from `q` (energy `energy`) along `path`, whose slope g.d is
/// `slope` < 0, halving from a full step; then, for an accepted full step, the expansion.
pub(crate) fn search(
    q: &[f64],
    energy: f64,
    free: &[usize],
    path: Path<'_>,
    slope: f64,
    total: &dyn Fn(&[f64]) -> f64,
) -> Step {
    let mut step = backtrack(q, energy, free, path, slope, total);
    if let Some(e) = step.energy {
        if step.t == 1.0 && energy - e > 0.9 * (-slope) {
            step.energy = Some(expand(q, e, free, path, &mut step.state, total));
        }
    }
    step
}

/// Halve t from 1 until `U(q + t d) <= U(q) + 1e-4 t g.d`, at most 40 times.
fn backtrack(
    q: &[f64],
    energy: f64,
    free: &[usize],
    path: Path<'_>,
    slope: f64,
    total: &dyn Fn(&[f64]) -> f64,
) -> Step {
    let mut t = 1.0;
    let mut trial = q.to_vec();
    for _ in 0..40 {
        place(&mut trial, q, free, t, path);
        let e = total(&trial);
        if e.is_finite() && e <= energy + 1e-4 * t * slope {
            return Step {
                t,
                energy: Some(e),
                state: trial,
            };
        }
        // Round-off floor: the decrease Newton predicts is below what the energy can
        // resolve, so Armijo cannot be met; accept a full step that does not raise the
        // energy at all (an accepted step never raises it, not even by round-off).
        if t == 1.0 && e.is_finite() && (-slope) < 1e-13 * energy.abs() && e <= energy {
            return Step {
                t,
                energy: Some(e),
                state: trial,
            };
        }
        t *= 0.5;
    }
    // The loop halved once more after its last trial; report the length tried last.
    Step {
        t: 2.0 * t,
        energy: None,
        state: trial,
    }
}

/// A full step that lowers U by about as much as the linear model says (a quadratic model
/// would give half) has found no curvature along d, as on the soft near-zero modes of long
/// thick arcs, where the true Hessian is singular to round-off and shifted steps crawl.
/// Doubling the step while U keeps falling costs one energy each, at most 10 doublings.
/// `state` holds the full step on entry and the best step on return; returns its energy.
fn expand(
    q: &[f64],
    mut best: f64,
    free: &[usize],
    path: Path<'_>,
    state: &mut Vec<f64>,
    total: &dyn Fn(&[f64]) -> f64,
) -> f64 {
    let mut longer = state.clone();
    let mut tk = 1.0;
    for _ in 0..10 {
        tk *= 2.0;
        place(&mut longer, q, free, tk, path);
        let e = total(&longer);
        if !(e.is_finite() && e < best) {
            break;
        }
        best = e;
        std::mem::swap(state, &mut longer);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(d: &[f64]) -> Path<'_> {
        Path { d, a: None }
    }

    /// U = |q - c|^2 / 2, whose Newton step from anywhere is exactly c - q.
    fn bowl(q: &[f64]) -> f64 {
        0.5 * ((q[0] - 1.0).powi(2) + (q[1] + 2.0).powi(2))
    }

    #[test]
    fn the_newton_step_on_a_quadratic_is_taken_in_full() {
        let q = [0.0, 0.0];
        let d = [1.0, -2.0];
        let slope = -(1.0 + 4.0);
        let step = search(&q, bowl(&q), &[0, 1], line(&d), slope, &bowl);
        assert_eq!(step.t, 1.0);
        assert_eq!(step.energy, Some(0.0));
        assert_eq!(step.state, vec![1.0, -2.0]);
        assert!(!step.stalled(bowl(&q)));
    }

    #[test]
    fn an_overlong_step_is_halved_until_armijo_holds() {
        let q = [0.0, 0.0];
        let d = [4.0, -8.0];
        let step = search(&q, bowl(&q), &[0, 1], line(&d), -20.0, &bowl);
        assert_eq!(step.t, 0.25);
        assert_eq!(step.state, vec![1.0, -2.0]);
    }

    #[test]
    fn a_full_step_along_a_direction_without_curvature_is_doubled() {
        // U linear in q[0] down to a wall at 5: the doubled steps 2 and 4 keep lowering it,
        // 8 is past the wall.
        let ramp = |q: &[f64]| if q[0] > 5.0 { f64::INFINITY } else { -q[0] };
        let step = search(&[0.0], 0.0, &[0], line(&[1.0]), -1.0, &ramp);
        assert_eq!(step.t, 1.0);
        assert_eq!(step.energy, Some(-4.0));
        assert_eq!(step.state, vec![4.0]);
    }

    #[test]
    fn an_ascent_direction_stalls() {
        let q = [0.0, 0.0];
        let step = search(&q, bowl(&q), &[0, 1], line(&[-1.0, 2.0]), -5.0, &bowl);
        assert_eq!(step.energy, None);
        assert!(step.stalled(bowl(&q)));
    }
}
