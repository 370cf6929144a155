//! The active layers: straight radial lines across the width, which shrink along their length
//! on actuation and so program the radial reference curvature kappa (Materials and Methods,
//! "Shape memory 3D-printed PLA"). Consecutive lines alternate direction, so the nozzle only
//! steps one line pitch along the edge between them.
//!
//! The pitch between lines at radius r is r dtheta. While r_out/r_in is small one fan of
//! lines, pitched `s` at the mid radius, stays within ~12% of `s` everywhere. For a small R/w
//! the fan opens too much: then the base fan is pitched `s` at the inner edge and shorter
//! lines start further out, one at a time — the k-th at the radius where the number of lines
//! crossing that radius, theta0 r / s, reaches N0 + k - 1/2 — splitting gaps in bit-reversed
//! order so that the added lines spread evenly over the arc.

use super::path::{Layer, Role, Stroke};
use super::sector::Sector;
use crate::geom::Point;

/// Largest relative pitch deviation of a single fan, +-(w / 2R).
const MAX_FAN_DEVIATION: f64 = 0.12;

/// One radial line: angle, and radial extent (the bead runs from `r_start` to the outer edge).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialLine {
    /// Its angle, from +x.
    pub theta_rad: f64,
    /// Where the bead starts (the inner edge, or further out for an added line).
    pub r_start_mm: f64,
    /// Its centre-line spacing to the neighbours.
    pub spacing_mm: f64,
}

/// Indices 0..n in bit-reversed order (van der Corput): spreads successive picks evenly.
fn spread_order(n: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let bits = usize::BITS - (n - 1).leading_zeros();
    let mut idx: Vec<usize> = (0..(1usize << bits))
        .map(|i| {
            if bits == 0 {
                0
            } else {
                i.reverse_bits() >> (usize::BITS - bits)
            }
        })
        .filter(|&i| i < n)
        .collect();
    idx.dedup();
    idx
}

/// The lines of one active layer for nominal flow spacing `s`, sorted by angle.
pub fn radial_lines(sector: &Sector, s: f64) -> Vec<RadialLine> {
    let (r_in, r_out, r_mid) = (sector.r_in_mm, sector.r_out_mm, sector.mid_radius_mm());
    let theta0 = sector.opening_rad;
    let t_min = sector.start_rad;
    if sector.width_mm() / (2.0 * r_mid) <= MAX_FAN_DEVIATION {
        let n = ((theta0 * r_mid / s).round() as usize).max(1);
        let dt = theta0 / n as f64;
        // Pitch exactly R dtheta so that the layer's volume is its area x h.
        return (0..n)
            .map(|i| RadialLine {
                theta_rad: t_min + (i as f64 + 0.5) * dt,
                r_start_mm: r_in,
                spacing_mm: r_mid * dt,
            })
            .collect();
    }
    let n0 = ((theta0 * r_in / s).round() as usize).max(2);
    let mut angles: Vec<f64> = (0..n0)
        .map(|i| t_min + (i as f64 + 0.5) * theta0 / n0 as f64)
        .collect();
    let mut lines: Vec<RadialLine> = angles
        .iter()
        .map(|&t| RadialLine {
            theta_rad: t,
            r_start_mm: r_in,
            spacing_mm: s,
        })
        .collect();
    let mut k = 1usize;
    'generations: loop {
        // Gaps between neighbouring lines (cyclic for a ring), as (left angle, width).
        let mut gaps: Vec<(f64, f64)> = angles.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
        if sector.closed {
            let (first, last) = (angles[0], angles[angles.len() - 1]);
            gaps.push((last, first + theta0 - last));
        }
        for g in spread_order(gaps.len()) {
            let r_k = s * (n0 as f64 + k as f64 - 0.5) / theta0;
            // Lines shorter than two pitches add nothing a neighbour's bead does not cover.
            if r_k > r_out - 2.0 * s {
                break 'generations;
            }
            let (left, width) = gaps[g];
            let mut t = left + 0.5 * width;
            if t > t_min + theta0 {
                t -= theta0;
            }
            lines.push(RadialLine {
                theta_rad: t,
                r_start_mm: r_k,
                spacing_mm: s,
            });
            angles.push(t);
            k += 1;
        }
        angles.sort_by(f64::total_cmp);
    }
    lines.sort_by(|a, b| a.theta_rad.total_cmp(&b.theta_rad));
    lines
}

/// One active layer: every line once, consecutive lines in alternating direction. The layer
/// starts at whichever end of the fan is nearer `start_near` (where the nozzle is).
pub(crate) fn active_layer(
    sector: &Sector,
    s: f64,
    height_mm: f64,
    z_mm: f64,
    start_near: Point,
) -> Layer {
    let mut lines = radial_lines(sector, s);
    let ends = |l: &RadialLine| {
        (
            Point::polar(l.r_start_mm, l.theta_rad),
            Point::polar(sector.r_out_mm, l.theta_rad),
        )
    };
    let near = |l: &RadialLine| {
        let (a, b) = ends(l);
        a.dist_mm(&start_near).min(b.dist_mm(&start_near))
    };
    if let (Some(f), Some(l)) = (lines.first(), lines.last()) {
        if near(l) < near(f) {
            lines.reverse();
        }
    }
    let mut pen = start_near;
    let strokes = lines
        .iter()
        .map(|l| {
            let (a, b) = ends(l);
            let (p, q) = if a.dist_mm(&pen) <= b.dist_mm(&pen) {
                (a, b)
            } else {
                (b, a)
            };
            pen = q;
            Stroke {
                points: vec![p, q],
                spacings_mm: vec![l.spacing_mm],
            }
        })
        .collect();
    Layer {
        z_mm,
        height_mm,
        role: Role::Active,
        strokes,
    }
}
