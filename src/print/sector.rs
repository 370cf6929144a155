//! The flat ribbon as a plane region: the annular sector `r_in <= r <= r_out`,
//! `start <= theta <= start + theta0` (eq. abbb's domain, `r = R + u`, theta from +x as in
//! [`crate::geom`]), or the full annulus of a ring. An arc's middle points along
//! [`ARC_MID_ANGLE_RAD`], as the laser route's does.

use crate::geom::{segment_distance_mm, Point, ARC_MID_ANGLE_RAD};
use crate::spec::{Ribbon, Span};
use std::f64::consts::{PI, TAU};

/// An annular sector, or a full annulus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sector {
    /// Inner edge radius R - w/2.
    pub r_in_mm: f64,
    /// Outer edge radius R + w/2.
    pub r_out_mm: f64,
    /// theta0; 2 pi for a ring.
    pub opening_rad: f64,
    /// Where the sector starts (its clockwise end; a ring's seam).
    pub start_rad: f64,
    /// A full ring.
    pub closed: bool,
}

impl Sector {
    /// The flat ribbon of `ribbon`, its middle at [`ARC_MID_ANGLE_RAD`].
    pub fn of(ribbon: &Ribbon) -> Sector {
        let opening_rad = ribbon.span.angle_rad();
        Sector {
            r_in_mm: ribbon.inner_radius_mm(),
            r_out_mm: ribbon.outer_radius_mm(),
            opening_rad,
            start_rad: ARC_MID_ANGLE_RAD - 0.5 * opening_rad,
            closed: matches!(ribbon.span, Span::Closed),
        }
    }

    /// w.
    pub fn width_mm(&self) -> f64 {
        self.r_out_mm - self.r_in_mm
    }
    /// R.
    pub fn mid_radius_mm(&self) -> f64 {
        0.5 * (self.r_in_mm + self.r_out_mm)
    }
    /// Direction of the sector's middle.
    pub(crate) fn mid_rad(&self) -> f64 {
        self.start_rad + 0.5 * self.opening_rad
    }
    /// The angle of `p` from the sector's middle, in (-pi, pi].
    pub fn angle_from_mid_rad(&self, p: Point) -> f64 {
        let t = (p.angle_rad() - self.mid_rad()).rem_euclid(TAU);
        if t > PI {
            t - TAU
        } else {
            t
        }
    }
    /// Flat area.
    pub fn area_mm2(&self) -> f64 {
        0.5 * self.opening_rad * (self.r_out_mm.powi(2) - self.r_in_mm.powi(2))
    }

    /// Distance from `p` (part frame) to the region; 0 inside.
    pub fn outside_distance_mm(&self, p: Point) -> f64 {
        let r = p.radius_mm();
        let theta = self.angle_from_mid_rad(p);
        if self.closed || theta.abs() <= 0.5 * self.opening_rad {
            return (self.r_in_mm - r).max(r - self.r_out_mm).max(0.0);
        }
        // Beyond an end: the nearest point is on that end's radial edge segment.
        let end = self.mid_rad() + 0.5 * self.opening_rad * theta.signum();
        let a = Point::polar(self.r_in_mm, end);
        let b = Point::polar(self.r_out_mm, end);
        segment_distance_mm(p, a, b)
    }

    /// Whether `p` (part frame) is on the ribbon.
    pub fn contains(&self, p: Point) -> bool {
        self.outside_distance_mm(p) == 0.0
    }

    /// Axis-aligned bounding box [xmin, ymin, xmax, ymax] in the part frame.
    pub fn bounds_mm(&self) -> [f64; 4] {
        if self.closed {
            let r = self.r_out_mm;
            return [-r, -r, r, r];
        }
        let (lo, hi) = (self.start_rad, self.start_rad + self.opening_rad);
        let mut pts = vec![
            Point::polar(self.r_in_mm, lo),
            Point::polar(self.r_in_mm, hi),
            Point::polar(self.r_out_mm, lo),
            Point::polar(self.r_out_mm, hi),
        ];
        // Extreme directions of the outer arc that the sector contains.
        for k in -4..=4 {
            let t = 0.5 * PI * k as f64;
            if (lo..=hi).contains(&t) {
                pts.push(Point::polar(self.r_out_mm, t));
            }
        }
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in pts {
            b[0] = b[0].min(p.x_mm);
            b[1] = b[1].min(p.y_mm);
            b[2] = b[2].max(p.x_mm);
            b[3] = b[3].max(p.y_mm);
        }
        b
    }
}
