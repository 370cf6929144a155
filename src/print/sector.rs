//! The flat ribbon as a plane region: the annular sector `r_in <= r <= r_out`,
//! `|theta| <= theta0/2` (eq. abbb's domain, `r = R + u`), or the full annulus of a ring.

use super::path::{polar_to_xy, xy_to_polar};
use crate::spec::{Ribbon, Span};
use std::f64::consts::PI;

/// An annular sector centred on theta = 0 (+y), or a full annulus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sector {
    pub r_in_mm: f64,
    pub r_out_mm: f64,
    /// theta0; 2 pi for a ring.
    pub opening_rad: f64,
    pub closed: bool,
}

impl Sector {
    pub fn of(ribbon: &Ribbon) -> Sector {
        Sector {
            r_in_mm: ribbon.inner_radius_mm(),
            r_out_mm: ribbon.outer_radius_mm(),
            opening_rad: ribbon.span.angle_rad(),
            closed: matches!(ribbon.span, Span::Closed),
        }
    }

    pub fn width_mm(&self) -> f64 {
        self.r_out_mm - self.r_in_mm
    }
    pub fn mid_radius_mm(&self) -> f64 {
        0.5 * (self.r_in_mm + self.r_out_mm)
    }
    /// Lowest theta: -theta0/2 (-pi for a ring).
    pub fn theta_min_rad(&self) -> f64 {
        -0.5 * self.opening_rad
    }
    pub fn area_mm2(&self) -> f64 {
        0.5 * self.opening_rad * (self.r_out_mm.powi(2) - self.r_in_mm.powi(2))
    }

    /// Distance from `p` (part frame) to the region; 0 inside.
    pub fn outside_distance_mm(&self, p: [f64; 2]) -> f64 {
        let (r, theta) = xy_to_polar(p);
        if self.closed || theta.abs() <= 0.5 * self.opening_rad {
            return (self.r_in_mm - r).max(r - self.r_out_mm).max(0.0);
        }
        // Beyond an end: the nearest point is on that end's radial edge segment.
        let end = 0.5 * self.opening_rad * theta.signum();
        let a = polar_to_xy(self.r_in_mm, end);
        let b = polar_to_xy(self.r_out_mm, end);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
    }

    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.outside_distance_mm(p) == 0.0
    }

    /// Axis-aligned bounding box [xmin, ymin, xmax, ymax] in the part frame.
    pub fn bounds_mm(&self) -> [f64; 4] {
        if self.closed {
            let r = self.r_out_mm;
            return [-r, -r, r, r];
        }
        let h = 0.5 * self.opening_rad;
        let mut pts = vec![
            polar_to_xy(self.r_in_mm, -h),
            polar_to_xy(self.r_in_mm, h),
            polar_to_xy(self.r_out_mm, -h),
            polar_to_xy(self.r_out_mm, h),
        ];
        // Extreme directions of the outer arc that the sector contains.
        for k in -2..=2 {
            let t = 0.5 * PI * k as f64;
            if t.abs() <= h {
                pts.push(polar_to_xy(self.r_out_mm, t));
            }
        }
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in pts {
            b[0] = b[0].min(p[0]);
            b[1] = b[1].min(p[1]);
            b[2] = b[2].max(p[0]);
            b[3] = b[3].max(p[1]);
        }
        b
    }
}
