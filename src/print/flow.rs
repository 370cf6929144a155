//! Slic3r's flow model (as PrusaSlicer uses it): an extruded bead of height `h` and width `w`
//! is a rectangle with semicircular sides, of cross-section `h (w - h (1 - pi/4))`. Two
//! neighbouring beads tile the plane when their centre lines are `spacing = w - h (1 - pi/4)`
//! apart, so the section is also `h * spacing`: the volume laid over an area is area x h.

use std::f64::consts::PI;

/// How much narrower the spacing is than the bead's outer width, for layer height `h`.
fn rounding_mm(height_mm: f64) -> f64 {
    height_mm * (1.0 - 0.25 * PI)
}

/// Cross-section of a bead (mm^2): `h (w - h (1 - pi/4))`.
pub fn section_mm2(width_mm: f64, height_mm: f64) -> f64 {
    height_mm * (width_mm - rounding_mm(height_mm))
}

/// Centre-line spacing at which beads of this width and height just touch.
pub(crate) fn spacing_from_width_mm(width_mm: f64, height_mm: f64) -> f64 {
    width_mm - rounding_mm(height_mm)
}

/// Bead width whose spacing is `spacing_mm`.
pub fn width_from_spacing_mm(spacing_mm: f64, height_mm: f64) -> f64 {
    spacing_mm + rounding_mm(height_mm)
}

/// Filament cross-section (mm^2).
pub(crate) fn filament_area_mm2(filament_diameter_mm: f64) -> f64 {
    0.25 * PI * filament_diameter_mm * filament_diameter_mm
}

/// Filament length (mm of E) for a bead of `length_mm` laid at this width and height.
pub fn e_mm(length_mm: f64, width_mm: f64, height_mm: f64, filament_diameter_mm: f64) -> f64 {
    section_mm2(width_mm, height_mm) * length_mm / filament_area_mm2(filament_diameter_mm)
}
