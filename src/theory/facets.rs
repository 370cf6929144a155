//! Faceted (stretching-dominated) ribbons: the geometric rule for the facet angle.

/// theta_c = 2 arccos((2R - w)/(2R + w)), eq. (theta): the angular extent of the region
/// bounded by the outer edge and a tangent to the inner edge, which can bend into a tube
/// without stretching. Depends only on R/w.
pub fn facet_angle_rad(mid_radius_mm: f64, width_mm: f64) -> f64 {
    let r = mid_radius_mm;
    let w = width_mm;
    2.0 * ((2.0 * r - w) / (2.0 * r + w)).clamp(-1.0, 1.0).acos()
}

/// The predicted number of sides: theta0 / theta_c for an arc, 2 pi / theta_c for a ring
/// (the paper's Fig. 4f). Returned unrounded; callers round as they need.
pub fn predicted_sides(span_rad: f64, mid_radius_mm: f64, width_mm: f64) -> f64 {
    span_rad / facet_angle_rad(mid_radius_mm, width_mm)
}
