//! Second-order forward-mode dual numbers over `N` variables: value, gradient and (full,
//! symmetric) Hessian carried through every operation.
//!
//! Meant for small kernels (the shell's hinge angle over 9 relative coordinates, the face
//! metric and altitudes over 6, the surface of revolution's strain integrals), where the
//! dense `N x N` Hessian stays cheap; larger derivatives are assembled from these pieces by
//! the chain rule.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic the geometric kernels need, implemented for plain `f64` (energy only) and
/// for [`Dual2`] (energy, gradient and Hessian), so each kernel is written once.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
{
    /// A constant (zero derivatives).
    fn cst(v: f64) -> Self;
    /// The value, derivatives dropped.
    fn value(&self) -> f64;
    /// The square root.
    fn sqrt(self) -> Self;
    /// atan2(self, x).
    fn atan2(self, x: Self) -> Self;
}

impl Scalar for f64 {
    fn cst(v: f64) -> Self {
        v
    }
    fn value(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
}

/// A value with its gradient and Hessian with respect to `N` variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual2<const N: usize> {
    /// The value.
    pub v: f64,
    /// The gradient.
    pub g: [f64; N],
    /// The Hessian (symmetric).
    pub h: [[f64; N]; N],
}

impl<const N: usize> Dual2<N> {
    /// Variable number `i` with value `v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        Dual2 {
            v,
            g,
            h: [[0.0; N]; N],
        }
    }

    /// `f(self)` given f, f' and f'' at `self.v`.
    #[inline(always)]
    fn chain(self, f: f64, d1: f64, d2: f64) -> Self {
        let mut out = Dual2 {
            v: f,
            g: [0.0; N],
            h: [[0.0; N]; N],
        };
        for i in 0..N {
            out.g[i] = d1 * self.g[i];
            for j in 0..N {
                out.h[i][j] = d1 * self.h[i][j] + d2 * self.g[i] * self.g[j];
            }
        }
        out
    }
}

impl<const N: usize> Add for Dual2<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for i in 0..N {
            self.g[i] += o.g[i];
            for j in 0..N {
                self.h[i][j] += o.h[i][j];
            }
        }
        self
    }
}

impl<const N: usize> Sub for Dual2<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: Self) -> Self {
        self.v -= o.v;
        for i in 0..N {
            self.g[i] -= o.g[i];
            for j in 0..N {
                self.h[i][j] -= o.h[i][j];
            }
        }
        self
    }
}

impl<const N: usize> Neg for Dual2<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl<const N: usize> Mul<f64> for Dual2<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(mut self, s: f64) -> Self {
        self.v *= s;
        for i in 0..N {
            self.g[i] *= s;
            for j in 0..N {
                self.h[i][j] *= s;
            }
        }
        self
    }
}

impl<const N: usize> Mul for Dual2<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut out = Dual2 {
            v: self.v * o.v,
            g: [0.0; N],
            h: [[0.0; N]; N],
        };
        for i in 0..N {
            out.g[i] = self.v * o.g[i] + o.v * self.g[i];
            for j in 0..N {
                out.h[i][j] = self.v * o.h[i][j]
                    + o.v * self.h[i][j]
                    + self.g[i] * o.g[j]
                    + o.g[i] * self.g[j];
            }
        }
        out
    }
}

impl<const N: usize> Div for Dual2<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = o.chain(1.0 / o.v, -1.0 / (o.v * o.v), 2.0 / (o.v * o.v * o.v));
        self * inv
    }
}

impl<const N: usize> Scalar for Dual2<N> {
    fn cst(v: f64) -> Self {
        Dual2 {
            v,
            g: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
    fn value(&self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        // Partials of phi(y, x) = atan2(y, x), valid for any quadrant (no y/x division).
        let (y, xv) = (self.v, x.v);
        let r2 = y * y + xv * xv;
        let r4 = r2 * r2;
        let (py, px) = (xv / r2, -y / r2);
        let (pyy, pxx, pxy) = (
            -2.0 * xv * y / r4,
            2.0 * xv * y / r4,
            (y * y - xv * xv) / r4,
        );
        let mut out = Dual2 {
            v: y.atan2(xv),
            g: [0.0; N],
            h: [[0.0; N]; N],
        };
        for i in 0..N {
            out.g[i] = py * self.g[i] + px * x.g[i];
            for j in 0..N {
                out.h[i][j] = py * self.h[i][j]
                    + px * x.h[i][j]
                    + pyy * self.g[i] * self.g[j]
                    + pxx * x.g[i] * x.g[j]
                    + pxy * (x.g[i] * self.g[j] + self.g[i] * x.g[j]);
            }
        }
        out
    }
}

/// A value with its gradient with respect to `N` variables (first order only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual1<const N: usize> {
    /// The value.
    pub v: f64,
    /// The gradient.
    pub g: [f64; N],
}

impl<const N: usize> Dual1<N> {
    /// Variable number `i` with value `v`.
    pub fn var(v: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        Dual1 { v, g }
    }
    #[inline(always)]
    fn chain(self, f: f64, d1: f64) -> Self {
        Dual1 {
            v: f,
            g: self.g.map(|x| d1 * x),
        }
    }
}

impl<const N: usize> Add for Dual1<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for i in 0..N {
            self.g[i] += o.g[i];
        }
        self
    }
}

impl<const N: usize> Sub for Dual1<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, o: Self) -> Self {
        self.v -= o.v;
        for i in 0..N {
            self.g[i] -= o.g[i];
        }
        self
    }
}

impl<const N: usize> Neg for Dual1<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl<const N: usize> Mul<f64> for Dual1<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(mut self, s: f64) -> Self {
        self.v *= s;
        for i in 0..N {
            self.g[i] *= s;
        }
        self
    }
}

impl<const N: usize> Mul for Dual1<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let mut g = [0.0; N];
        for (i, gi) in g.iter_mut().enumerate() {
            *gi = self.v * o.g[i] + o.v * self.g[i];
        }
        Dual1 { v: self.v * o.v, g }
    }
}

impl<const N: usize> Div for Dual1<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let mut g = [0.0; N];
        let inv = 1.0 / o.v;
        let q = self.v * inv;
        for (i, gi) in g.iter_mut().enumerate() {
            *gi = (self.g[i] - q * o.g[i]) * inv;
        }
        Dual1 { v: q, g }
    }
}

impl<const N: usize> Scalar for Dual1<N> {
    fn cst(v: f64) -> Self {
        Dual1 { v, g: [0.0; N] }
    }
    fn value(&self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        let r2 = self.v * self.v + x.v * x.v;
        let mut g = [0.0; N];
        for (i, gi) in g.iter_mut().enumerate() {
            *gi = (x.v * self.g[i] - self.v * x.g[i]) / r2;
        }
        Dual1 {
            v: self.v.atan2(x.v),
            g,
        }
    }
}
