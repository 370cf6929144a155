//! 3-vector helpers generic over [`Scalar`], so one geometric kernel serves plain `f64`
//! and dual numbers alike.

use super::dual::Scalar;

/// 3-vectors of scalars.
pub type V3<T> = [T; 3];

/// a - b.
pub fn sub3<T: Scalar>(a: V3<T>, b: V3<T>) -> V3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a . b.
pub fn dot3<T: Scalar>(a: V3<T>, b: V3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a x b.
pub fn cross3<T: Scalar>(a: V3<T>, b: V3<T>) -> V3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// |a|.
pub fn norm3<T: Scalar>(a: V3<T>) -> T {
    dot3(a, a).sqrt()
}
