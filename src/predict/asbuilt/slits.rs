//! The latex route's reference fields as its cut files make them: the radial slits the strips
//! job draws ([`crate::cut::strips::slits`], the list the SVG and DXF writers emit) measured in
//! the same radial bands as the print route's G-code.
//!
//! A slit of kerf k removes a groove k wide from the active sheet, so between two slits a
//! pitch dtheta apart the strip is `r dtheta - k` wide, not `r dtheta`: in the hoop direction
//! the active sheet covers `c(r) = 1 - k / (r dtheta)` of the ribbon. The strips carry one
//! pull F each, so their strain is `eps(r) = F / (E t (r dtheta - k))`, normalised as the
//! plan's profile is so that it integrates to the imposed displacement delta over
//! `[r_min, r_max]` (Materials and Methods, "Stretched Latex bilayers", with the kerf kept).
//! A strip covering c of the width carries c of the force a full sheet would, so Timoshenko's
//! formula ([`crate::theory::timoshenko`]) sees an active ply of modulus `c E`; its gain is
//! scaled by the sheet's calibration factor as the plan's is. With k = 0 this is the plan's
//! `kappa(r) = gain eps(r)` exactly.
//!
//! In-plane, the released strips pull the passive sheet in radially: by force balance the
//! plies' stiffness-weighted mean free strain, `-c E_a t_a eps / (c E_a t_a + E_p t_p)`. The
//! strips are stretched along r only and their Poisson narrowing is neglected, as the plan's
//! kappa(r) neglects it, so the model gives no hoop strain.

use super::bands::{Band, Grid};
use crate::cut::geom::Shape;
use crate::cut::Plan;
use crate::print::Sector;
use crate::theory::{Bilayer, Ply};
use std::f64::consts::{PI, TAU};

/// One slit as cut: its polar angle and its radial extent.
#[derive(Debug, Clone, Copy)]
struct Slit {
    angle_rad: f64,
    r_mm: [f64; 2],
}

/// The slits of the strips job, by angle from the fan's middle (so that an arc's fan is
/// never split where the angle wraps).
fn slits_of(plan: &Plan) -> Vec<Slit> {
    let from_mid = |a: f64| {
        let d = (a - plan.mid_angle_rad).rem_euclid(TAU);
        if d > PI {
            d - TAU
        } else {
            d
        }
    };
    let mut v: Vec<Slit> = crate::cut::strips::slits(plan)
        .iter()
        .filter_map(|s| match s {
            Shape::Line(l) => {
                let (a, b) = (l.from.radius_mm(), l.to.radius_mm());
                Some(Slit {
                    angle_rad: from_mid(l.from.angle_rad()),
                    r_mm: [a.min(b), a.max(b)],
                })
            }
            _ => None,
        })
        .collect();
    v.sort_by(|x, y| x.angle_rad.total_cmp(&y.angle_rad));
    v
}

/// The strips between neighbouring slits: (angular gap, the two slits), the wrap-around gap
/// included when the slits go all round.
fn strips(slits: &[Slit], closed: bool) -> Vec<(f64, Slit, Slit)> {
    let mut v: Vec<(f64, Slit, Slit)> = slits
        .windows(2)
        .map(|w| (w[1].angle_rad - w[0].angle_rad, w[0], w[1]))
        .collect();
    if let (true, Some(first), Some(last)) = (closed, slits.first(), slits.last()) {
        v.push((first.angle_rad + TAU - last.angle_rad, *last, *first));
    }
    v
}

fn overlap_mm(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[1].min(b[1]) - a[0].max(b[0])).max(0.0)
}

/// The active sheet's coverage of radii `band` in the hoop direction: what the strips'
/// kerf leaves of their cells, each slit's groove shared by the two strips beside it.
fn coverage(strips: &[(f64, Slit, Slit)], band: [f64; 2], kerf_mm: f64) -> f64 {
    let ring = 0.5 * (band[1] * band[1] - band[0] * band[0]);
    let (cut, area) = strips.iter().fold((0.0, 0.0), |(cut, area), (gap, a, b)| {
        let grooves = 0.5 * kerf_mm * (overlap_mm(a.r_mm, band) + overlap_mm(b.r_mm, band));
        (cut + grooves, area + gap * ring)
    });
    if area > 0.0 {
        (1.0 - cut / area).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// `int dr / (r g - k)` over `[a, b]`.
fn strip_integral(a: f64, b: f64, pitch_rad: f64, kerf_mm: f64) -> f64 {
    ((b * pitch_rad - kerf_mm) / (a * pitch_rad - kerf_mm)).ln() / pitch_rad
}

/// The bands of the latex route's cut files for a ribbon over `sector`, with at most
/// `most` bands.
pub fn measure(plan: &Plan, sector: &Sector, most: usize) -> Vec<Band> {
    let grid = Grid::of(sector, most, 1);
    let slits = slits_of(plan);
    let strips = strips(&slits, plan.slits_closed);
    let k = plan.laser.kerf_mm;
    // The fan's mean pitch and reach, as cut.
    let pitch_rad = strips.iter().map(|s| s.0).sum::<f64>() / strips.len().max(1) as f64;
    let reach = [
        slits
            .iter()
            .map(|s| s.r_mm[0])
            .fold(f64::INFINITY, f64::min),
        slits.iter().map(|s| s.r_mm[1]).fold(0.0, f64::max),
    ];
    // eps(r) = C / (r g - k), C set by int eps dr = delta.
    let pull = plan.displacement_mm() / strip_integral(reach[0], reach[1], pitch_rad, k);
    let gain_factor = plan.curvature.gain_per_mm / plan.bilayer.gain_per_mm();
    let (active, passive) = (plan.bilayer.first, plan.bilayer.second);
    (0..grid.n)
        .map(|j| {
            let r = [
                grid.r_in_mm + j as f64 * grid.dr_mm,
                grid.r_in_mm + (j + 1) as f64 * grid.dr_mm,
            ];
            let c = coverage(&strips, r, k);
            // The band's mean strain; none where the strips do not reach.
            let inside = [r[0].max(reach[0]), r[1].min(reach[1])];
            let eps = if inside[1] > inside[0] {
                pull * strip_integral(inside[0], inside[1], pitch_rad, k) / (r[1] - r[0])
            } else {
                0.0
            };
            let cut = Bilayer {
                first: Ply {
                    thickness_mm: active.thickness_mm,
                    young_mpa: c * active.young_mpa,
                },
                second: passive,
            };
            let kappa = if c > 0.0 {
                gain_factor * cut.gain_per_mm() * eps
            } else {
                0.0
            };
            let pull_a = c * active.young_mpa * active.thickness_mm;
            let radial = -pull_a * eps / (pull_a + passive.young_mpa * passive.thickness_mm);
            Band {
                r_mm: r,
                passive_volume: 1.0,
                active_volume: vec![c],
                radial_alignment: 1.0,
                kappa_per_mm: kappa,
                radial_strain: radial,
                hoop_strain: 0.0,
            }
        })
        .collect()
}

/// The plan's own kappa(r), averaged over `bands` by area: what the nominal prediction uses
/// across the same width.
pub fn nominal_mean_kappa_per_mm(plan: &Plan, bands: &[Band]) -> f64 {
    // kappa ~ 1/r, so its area integral over a band is gain eps0' (b - a) in closed form.
    let area: f64 = bands
        .iter()
        .map(|b| b.r_mm[1].powi(2) - b.r_mm[0].powi(2))
        .sum();
    let k_r = plan.kappa_per_mm(1.0);
    let integral: f64 = bands
        .iter()
        .map(|b| 2.0 * k_r * (b.r_mm[1] - b.r_mm[0]))
        .sum();
    integral / area
}
