//! The signed bend angle across an interior edge and its first and second derivatives.
//!
//! Edge a -> b as traversed by its first face f = (a, b, o_f); the second face g = (b, a, o_g)
//! traverses it the other way. With E = b - a, N_f = E x (o_f - a) and N_g = (o_g - a) x E,
//! `alpha = atan2(E/|E| . (N_g x N_f), N_g . N_f)`: the angle by which g's normal tilts
//! away from f's towards f's interior, positive when the surface bends towards its normal
//! (so z = c x^2 / 2 with normal +z has alpha > 0 for c > 0). The formula is symmetric in
//! (f, g), so both faces of an edge see the same alpha.

// Explicit index loops mirror the block structure of the derivative maps.
#![allow(clippy::needless_range_loop)]

use crate::numeric::{cross3, dot3, norm3, sub3, Dual1, Dual2, Scalar, V3};

/// alpha and its derivatives with respect to (a, b, o_f, o_g), 12 coordinates in that order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hinge {
    /// alpha, the bend angle across the edge.
    pub angle: f64,
    /// d alpha / d(a, b, o_f, o_g).
    pub grad: [f64; 12],
    /// The Hessian of alpha in the same order.
    pub hess: [[f64; 12]; 12],
}

/// alpha from the three edge vectors relative to a: `e = b - a`, `f = o_f - a`, `g = o_g - a`.
pub(crate) fn angle_rel<T: Scalar>(e: V3<T>, f: V3<T>, g: V3<T>) -> T {
    let nf = cross3(e, f);
    let ng = cross3(g, e);
    let y = dot3(e, cross3(ng, nf)) / norm3(e);
    let x = dot3(ng, nf);
    y.atan2(x)
}

/// alpha of the hinge (a, b, o_f, o_g) in plain arithmetic.
pub fn angle(a: [f64; 3], b: [f64; 3], of: [f64; 3], og: [f64; 3]) -> f64 {
    angle_rel(sub3(b, a), sub3(of, a), sub3(og, a))
}

/// alpha with its gradient only (first-order duals: what Gauss-Newton iterations need).
pub(crate) fn hinge_gradient(a: [f64; 3], b: [f64; 3], of: [f64; 3], og: [f64; 3]) -> Hinge {
    let rel = [sub3(b, a), sub3(of, a), sub3(og, a)];
    let v = |k: usize, c: usize| Dual1::<9>::var(rel[k][c], 3 * k + c);
    let e = [v(0, 0), v(0, 1), v(0, 2)];
    let f = [v(1, 0), v(1, 1), v(1, 2)];
    let g = [v(2, 0), v(2, 1), v(2, 2)];
    let d = angle_rel(e, f, g);
    let mut grad = [0.0; 12];
    grad[3..12].copy_from_slice(&d.g);
    for r in 0..9 {
        grad[r % 3] -= d.g[r];
    }
    Hinge {
        angle: d.v,
        grad,
        hess: [[0.0; 12]; 12],
    }
}

/// alpha with gradient and Hessian. Differentiated over the 9 relative coordinates (fewer
/// dual components than 12), then mapped back: d/da = -(d/de + d/df + d/dg).
pub fn hinge(a: [f64; 3], b: [f64; 3], of: [f64; 3], og: [f64; 3]) -> Hinge {
    let rel = [sub3(b, a), sub3(of, a), sub3(og, a)];
    let v = |k: usize, c: usize| Dual2::<9>::var(rel[k][c], 3 * k + c);
    let e = [v(0, 0), v(0, 1), v(0, 2)];
    let f = [v(1, 0), v(1, 1), v(1, 2)];
    let g = [v(2, 0), v(2, 1), v(2, 2)];
    let d = angle_rel(e, f, g);
    // Relative coordinate r (0..9) = column 3 + r of the 12 minus column c (0..3) of a.
    let mut grad = [0.0; 12];
    let mut hess = [[0.0; 12]; 12];
    grad[3..12].copy_from_slice(&d.g);
    for r in 0..9 {
        grad[r % 3] -= d.g[r];
    }
    // H12 = T^T H9 T with T = [-I -I -I; I 0 0; 0 I 0; 0 0 I]^T blocks.
    for r in 0..9 {
        for s in 0..9 {
            let h = d.h[r][s];
            hess[3 + r][3 + s] += h;
            hess[r % 3][3 + s] -= h;
            hess[3 + r][s % 3] -= h;
            hess[r % 3][s % 3] += h;
        }
    }
    Hinge {
        angle: d.v,
        grad,
        hess,
    }
}
