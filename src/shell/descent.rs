//! Plain steepest descent on the discrete energy, the paper's in-house method ("Numerical
//! methods": gradient descent from a flat arc). Not a solver here — Newton
//! ([`super::newton`]) is — but the way to see what a descent-based reference reports when it
//! stops: lambda lives in the softest mode (the global in-plane coiling), which descent
//! converges last, so a descent stopped at a finite gradient reports lambda short of the
//! minimum's. `cargo bench --bench solver -- --descent` prints lambda along the way.

use super::model::Model;

/// Steepest descent from `q` with an Armijo line search whose first trial doubles the last
/// accepted step. `fixed` DOFs do not move. `visit(iteration, state, |g| / |g0|)` is called
/// after every step; it returns false to stop. Returns the final state.
pub fn descend(
    model: &Model,
    mut q: Vec<f64>,
    fixed: &[usize],
    max_iterations: usize,
    visit: &mut dyn FnMut(usize, &[f64], f64) -> bool,
) -> Vec<f64> {
    let mut held = vec![false; q.len()];
    for &d in fixed {
        held[d] = true;
    }
    let gradient = |q: &[f64]| -> Vec<f64> {
        let mut g = model.gradient(q);
        for (gi, &h) in g.iter_mut().zip(&held) {
            if h {
                *gi = 0.0;
            }
        }
        g
    };
    let total = |q: &[f64]| {
        let (s, b) = model.energy(q);
        s + b
    };
    let mut energy = total(&q);
    let mut step = 1.0;
    let mut g0 = None;
    for it in 0..max_iterations {
        let g = gradient(&q);
        let gg: f64 = g.iter().map(|v| v * v).sum();
        let g0 = *g0.get_or_insert(gg.sqrt());
        if gg == 0.0 {
            break;
        }
        let mut t = 2.0 * step;
        let mut trial = q.clone();
        let mut accepted = false;
        for _ in 0..60 {
            for (x, (&q0, &gi)) in trial.iter_mut().zip(q.iter().zip(&g)) {
                *x = q0 - t * gi;
            }
            let e = total(&trial);
            if e.is_finite() && e <= energy - 1e-4 * t * gg {
                energy = e;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            break;
        }
        step = t;
        q = trial;
        if !visit(it + 1, &q, gg.sqrt() / g0) {
            break;
        }
    }
    q
}
