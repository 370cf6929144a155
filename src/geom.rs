//! Plane geometry shared by the fabrication routes ([`crate::print`], [`crate::cut`]): one
//! point type and one angle convention. Coordinates are millimetres with the centre of
//! curvature of the flat ribbon at the origin; angles are radians, counter-clockwise from +x.
//! Both routes place the middle of an open arc at [`ARC_MID_ANGLE_RAD`] (+y), so a half ring
//! reads as an arch on the bed and on the sheet alike.

use std::f64::consts::FRAC_PI_2;

/// Where the middle of an open arc points: up (+y).
pub const ARC_MID_ANGLE_RAD: f64 = FRAC_PI_2;

/// A point (or a displacement) in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// x, mm.
    pub x_mm: f64,
    /// y, mm.
    pub y_mm: f64,
}

impl Point {
    /// The point `(x_mm, y_mm)`.
    pub fn new(x_mm: f64, y_mm: f64) -> Self {
        Point { x_mm, y_mm }
    }

    /// The point at radius `r_mm` and angle `theta_rad` from +x.
    pub fn polar(r_mm: f64, theta_rad: f64) -> Self {
        Point::new(r_mm * theta_rad.cos(), r_mm * theta_rad.sin())
    }

    /// Distance from the origin.
    pub fn radius_mm(&self) -> f64 {
        self.x_mm.hypot(self.y_mm)
    }

    /// Angle from +x, in (-pi, pi].
    pub fn angle_rad(&self) -> f64 {
        self.y_mm.atan2(self.x_mm)
    }

    /// Distance to `o`.
    pub fn dist_mm(&self, o: &Point) -> f64 {
        (self.x_mm - o.x_mm).hypot(self.y_mm - o.y_mm)
    }

    /// This point shifted by `d`.
    pub fn plus(&self, d: Point) -> Point {
        Point::new(self.x_mm + d.x_mm, self.y_mm + d.y_mm)
    }

    /// The displacement from `o` to this point.
    pub fn minus(&self, o: Point) -> Point {
        Point::new(self.x_mm - o.x_mm, self.y_mm - o.y_mm)
    }
}

/// Distance from `p` to the segment `a`-`b` (to `a` when the segment is a point).
pub fn segment_distance_mm(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b.x_mm - a.x_mm, b.y_mm - a.y_mm);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p.x_mm - a.x_mm) * dx + (p.y_mm - a.y_mm) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.x_mm - a.x_mm - t * dx).hypot(p.y_mm - a.y_mm - t * dy)
}
