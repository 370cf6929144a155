//! Timoshenko's bilayer formula (Timoshenko 1925, cited in the paper for both routes):
//!
//! `kappa = 6 de (1+m)^2 / (h (3(1+m)^2 + (1+mn)(m^2 + 1/(mn))))`
//!
//! with `de` the mismatch strain between the layers, `m = t1/t2` the thickness ratio,
//! `n = E1/E2` the modulus ratio and `h = t1 + t2`. The formula is symmetric under swapping
//! the layers (m -> 1/m, n -> 1/n), and linear in `de`, so inverting it for `de` is exact.

/// One ply of a bilayer: a bonded sheet or a stack of printed layers, as thick and as stiff
/// as the formula needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ply {
    /// t1 or t2.
    pub thickness_mm: f64,
    /// E1 or E2; only the ratio n enters kappa.
    pub young_mpa: f64,
}

/// Two bonded layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bilayer {
    /// The ply of thickness t1 and modulus E1.
    pub first: Ply,
    /// The ply of thickness t2 and modulus E2.
    pub second: Ply,
}

impl Bilayer {
    /// Total thickness h.
    pub fn thickness_mm(&self) -> f64 {
        self.first.thickness_mm + self.second.thickness_mm
    }

    /// kappa per unit mismatch strain: `kappa = gain * de`.
    pub fn gain_per_mm(&self) -> f64 {
        let m = self.first.thickness_mm / self.second.thickness_mm;
        let n = self.first.young_mpa / self.second.young_mpa;
        let h = self.thickness_mm();
        let p = (1.0 + m) * (1.0 + m);
        6.0 * p / (h * (3.0 * p + (1.0 + m * n) * (m * m + 1.0 / (m * n))))
    }

    /// The curvature a mismatch strain `de` gives (sign follows `de`).
    pub fn curvature_per_mm(&self, mismatch_strain: f64) -> f64 {
        self.gain_per_mm() * mismatch_strain
    }

    /// The mismatch strain needed for curvature `kappa`.
    pub fn mismatch_for(&self, kappa_per_mm: f64) -> f64 {
        kappa_per_mm / self.gain_per_mm()
    }
}
