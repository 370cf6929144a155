//! Overcurvature of bending-dominated (toroidal) ribbons.

/// lambda(kappa w), eq. (lambda):
/// `lambda = (4 sin(kw/2) - 2 kw cos(kw/2)) / (kw - sin kw)`.
///
/// It follows from minimising the hoop stretching energy of the toroidal ansatz over
/// lambda; valid for R >> w. lambda -> 1 as kappa w -> 0 (series `1 + (kw)^2/40`, used
/// below 1e-2 where the closed form cancels catastrophically), peaks at 2 at kappa w = 2 pi
/// (the closed torus) and falls after: below 1 (undercurving) beyond kappa w = 8.07.
pub fn overcurvature(kappa_w: f64) -> f64 {
    let x = kappa_w.abs();
    if x < 1e-2 {
        return 1.0 + x * x / 40.0;
    }
    (4.0 * (0.5 * x).sin() - 2.0 * x * (0.5 * x).cos()) / (x - x.sin())
}

/// The hoop strain of the toroidal ansatz in the small-strain limit:
/// `eps(u) = (lambda sin(kappa u)/kappa - u) / R` (text after eq. curvatures).
pub fn hoop_strain(u_mm: f64, kappa_per_mm: f64, lambda: f64, mid_radius_mm: f64) -> f64 {
    let s = if kappa_per_mm.abs() < 1e-12 {
        u_mm
    } else {
        (kappa_per_mm * u_mm).sin() / kappa_per_mm
    };
    (lambda * s - u_mm) / mid_radius_mm
}

/// lambda of a thick toroidal ribbon for R >> w: eq. (lambda) divided by
/// `1 + (t kappa)^2 / 12`.
///
/// Not in the paper; it follows from its own argument with eq. (energy)'s bending term kept.
/// For R >> w the cross-section keeps kappa and both energies are O(1/R^2): the hoop strain
/// of the text after eq. (curvatures), `eps = (lambda sin(kappa u)/kappa - u)/R`, costs
/// `(1 - nu^2) 4 eps^2` and the hoop curvature `lambda sin(kappa u)/R` costs
/// `(1 - nu^2) t^2/3 (lambda sin(kappa u)/R)^2` (the width relaxes both ways by -nu). Both
/// are quadratic in lambda with the same `<sin^2>`, so the bending term only adds
/// `(t kappa)^2/12` to the stretching's curvature in lambda.
/// [`super::revolution`] reaches this limit at R/w = 1000 (tests/theory.rs).
pub fn overcurvature_at_thickness(kappa_w: f64, thickness_kappa: f64) -> f64 {
    overcurvature(kappa_w) / (1.0 + thickness_kappa * thickness_kappa / 12.0)
}
