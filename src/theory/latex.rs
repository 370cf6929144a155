//! The stretched-latex strain profile (Materials and Methods, "Stretched Latex bilayers").
//!
//! A strip cut between r_min and r_max every dtheta has width r dtheta, so a uniform pull
//! F gives `eps(r) = F / (E t r dtheta)`. With the imposed displacement
//! `delta = eps0 (r_max - r_min) = int eps dr`:
//!
//! `eps(r) = eps0 (r_max - r_min) / (r ln(r_max / r_min))`
//!
//! and, since the bilayer curvature is linear in the mismatch strain (Timoshenko),
//! `kappa(r) = gain * eps(r)`, with Timoshenko's gain for the two sheets or the one a
//! calibration measured (`ribbonfab calibrate fit` on latex coupons).

use super::timoshenko::Bilayer;

/// The radial strip band and its average strain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainProfile {
    /// Inner end of the strips.
    pub r_min_mm: f64,
    /// Outer end of the strips.
    pub r_max_mm: f64,
    /// eps0, the average imposed strain.
    pub eps0: f64,
}

impl StrainProfile {
    /// eps(r).
    pub fn strain(&self, r_mm: f64) -> f64 {
        self.eps0 * (self.r_max_mm - self.r_min_mm) / (r_mm * (self.r_max_mm / self.r_min_mm).ln())
    }

    /// delta = eps0 (r_max - r_min), the radial displacement imposed on the strips' ends.
    pub fn displacement_mm(&self) -> f64 {
        self.eps0 * (self.r_max_mm - self.r_min_mm)
    }

    /// The eps0 that gives strain `eps_at_r` at radius `r_mm`.
    pub(crate) fn eps0_for(r_min_mm: f64, r_max_mm: f64, r_mm: f64, eps_at_r: f64) -> f64 {
        eps_at_r * r_mm * (r_max_mm / r_min_mm).ln() / (r_max_mm - r_min_mm)
    }
}

/// kappa(r) of a latex bilayer: the curvature profile the shell solver uses as the latex
/// ribbon's reference curvature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatexCurvature {
    /// eps(r) of the stretched strips.
    pub profile: StrainProfile,
    /// The two sheets.
    pub bilayer: Bilayer,
    /// kappa per unit strain: the sheets' Timoshenko gain, or a calibrated one (the fit of
    /// measured curvature against imposed pre-stretch).
    pub gain_per_mm: f64,
}

impl LatexCurvature {
    /// Choose eps0 so that the curvature at the midline radius equals `kappa_per_mm`, with
    /// the sheets' Timoshenko gain.
    pub fn for_target(
        bilayer: Bilayer,
        r_min_mm: f64,
        r_max_mm: f64,
        mid_radius_mm: f64,
        kappa_per_mm: f64,
    ) -> Self {
        let gain = bilayer.gain_per_mm();
        Self::for_target_with_gain(
            bilayer,
            gain,
            [r_min_mm, r_max_mm],
            mid_radius_mm,
            kappa_per_mm,
        )
    }

    /// As [`Self::for_target`] with the gain `gain_per_mm` in place of Timoshenko's: kappa
    /// stays linear in the strain, only its slope is the measured one.
    pub fn for_target_with_gain(
        bilayer: Bilayer,
        gain_per_mm: f64,
        band_mm: [f64; 2],
        mid_radius_mm: f64,
        kappa_per_mm: f64,
    ) -> Self {
        let [r_min_mm, r_max_mm] = band_mm;
        let eps_mid = kappa_per_mm / gain_per_mm;
        let eps0 = StrainProfile::eps0_for(r_min_mm, r_max_mm, mid_radius_mm, eps_mid);
        LatexCurvature {
            profile: StrainProfile {
                r_min_mm,
                r_max_mm,
                eps0,
            },
            bilayer,
            gain_per_mm,
        }
    }

    /// kappa at radius r.
    pub fn kappa_per_mm(&self, r_mm: f64) -> f64 {
        self.gain_per_mm * self.profile.strain(r_mm)
    }
}
