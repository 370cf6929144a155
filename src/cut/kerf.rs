//! Kerf compensation of the ribbon outline. The beam removes a groove `kerf_mm` wide
//! centred on its path, so to keep the part exact the path runs `kerf/2` outside it: the
//! outer edge at `R + w/2 + k/2`, the inner edge at `R - w/2 - k/2` and each end a radial
//! line moved `k/2` away from the part. The corners stay sharp (the offset edges are
//! intersected, not rounded), so the cut part has the ribbon's exact corners.

/// Radius of the cut path for an edge of radius `edge_mm`, moved `kerf/2` away from the
/// part: outward for an outer edge, inward for an inner one.
pub(crate) fn offset_radius_mm(edge_mm: f64, kerf_mm: f64, outer: bool) -> f64 {
    if outer {
        edge_mm + 0.5 * kerf_mm
    } else {
        edge_mm - 0.5 * kerf_mm
    }
}

/// Where the end line at polar angle `end_rad`, moved a perpendicular distance `kerf/2`
/// away from the part, meets the circle of radius `radius_mm`: the angle
/// `end_rad + side asin(kerf / (2 radius))`, with `side = +1` for the counter-clockwise
/// end and `-1` for the clockwise one.
pub(crate) fn end_angle_rad(end_rad: f64, radius_mm: f64, kerf_mm: f64, side: f64) -> f64 {
    end_rad + side * (0.5 * kerf_mm / radius_mm).asin()
}
