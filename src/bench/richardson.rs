//! Richardson extrapolation from three meshes.
//!
//! A discretisation error that behaves as `f(h) = f* + C h^p` is removed by fitting the three
//! unknowns (f*, C, p) to three meshes h1 > h2 > h3. With a constant refinement ratio
//! r = h1/h2 = h2/h3 the observed order is the closed form p = ln((f1-f2)/(f2-f3)) / ln r;
//! for unequal ratios (a structured mesh rounds its cell counts) the same equation
//! `(f1-f2)/(f2-f3) = (h1^p - h2^p)/(h2^p - h3^p)` is solved for p by bisection (its right
//! side grows monotonically with p). The mesh size is taken as h = N^(-1/2) for N triangles,
//! which is what a quasi-uniform triangulation of a fixed domain gives up to a constant.

/// The extrapolated value and the observed order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extrapolation {
    /// The estimate of the converged value f*.
    pub value: f64,
    /// The observed order of convergence in h.
    pub order: f64,
}

/// The range of orders accepted: outside it the three values are not in the asymptotic
/// range (or are at round-off level) and extrapolating would invent accuracy.
pub(crate) const ORDER_RANGE: (f64, f64) = (0.25, 8.0);

fn ratio_of(h: [f64; 3], p: f64) -> f64 {
    (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p))
}

/// Extrapolate from `(h, f)` on three meshes, coarsest first. `None` when the differences
/// change sign (no monotone convergence), vanish, or give an order outside [`ORDER_RANGE`].
pub fn extrapolate(h: [f64; 3], f: [f64; 3]) -> Option<Extrapolation> {
    if !(h[0] > h[1] && h[1] > h[2] && h[2] > 0.0) || f.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let (d12, d23) = (f[0] - f[1], f[1] - f[2]);
    if d12 == 0.0 || d23 == 0.0 || (d12 > 0.0) != (d23 > 0.0) {
        return None;
    }
    let target = d12 / d23;
    let (mut lo, mut hi) = ORDER_RANGE;
    if !(ratio_of(h, lo) <= target && target <= ratio_of(h, hi)) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio_of(h, mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    let p = 0.5 * (lo + hi);
    // f3 - f* = C h3^p and f2 - f3 = C (h2^p - h3^p).
    let c = d23 / (h[1].powf(p) - h[2].powf(p));
    Some(Extrapolation {
        value: f[2] - c * h[2].powf(p),
        order: p,
    })
}

/// The mesh size of an N-triangle mesh of a fixed domain, up to a constant.
pub fn mesh_size(triangles: usize) -> f64 {
    (triangles as f64).powf(-0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_power_law_with_unequal_ratios() {
        let h = [1.0, 0.6, 0.37];
        let f = h.map(|x: f64| 2.5 - 0.3 * x.powf(1.7));
        let e = extrapolate(h, f).unwrap();
        assert!((e.order - 1.7).abs() < 1e-9, "{e:?}");
        assert!((e.value - 2.5).abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn constant_ratio_matches_the_closed_form() {
        let h = [0.4, 0.2, 0.1];
        let f = [1.10, 1.04, 1.025];
        let e = extrapolate(h, f).unwrap();
        let p = ((f[0] - f[1]) / (f[1] - f[2])).ln() / 2f64.ln();
        assert!((e.order - p).abs() < 1e-9);
        let fstar = f[2] + (f[2] - f[1]) / (2f64.powf(p) - 1.0);
        assert!((e.value - fstar).abs() < 1e-12);
    }

    #[test]
    fn refuses_oscillation() {
        assert!(extrapolate([0.4, 0.2, 0.1], [1.0, 1.1, 1.05]).is_none());
    }
}
