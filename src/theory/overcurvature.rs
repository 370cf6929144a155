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
