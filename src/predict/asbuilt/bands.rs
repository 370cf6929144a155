//! The toolpaths a print-route spec really writes, measured band by band: its G-code
//! ([`crate::print::generate`]) read back ([`crate::print::parse`]), each layer's filament
//! volume per unit area over its height in equal radial bands, and how closely the active
//! beads follow the radial direction along which kappa is programmed. Timoshenko's formula
//! ([`crate::theory::timoshenko`], with equal moduli as [`crate::print::plan`] uses it)
//! turns each band's plies into its reference curvature and its mid-surface shrink.

use crate::geom::Point;
use crate::print::parse::Gcode;
use crate::print::{flow, Plan, Role, Sector};
use crate::theory::{Bilayer, Ply};
use serde::{Deserialize, Serialize};

/// Width of a band, as near as equal bands across the ribbon allow.
pub const BAND_MM: f64 = 1.0;

/// One radial band of the printed ribbon and what its layers hold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Inner and outer radius of the band (flat part frame).
    pub r_mm: [f64; 2],
    /// The passive layer's volume over band area x layer height (1 = a full layer).
    pub passive_volume: f64,
    /// Each active layer's volume over band area x layer height.
    pub active_volume: Vec<f64>,
    /// The active beads' volume-weighted mean cos^2 of their angle to the radial direction
    /// (1 = radial lines): the share of their shrink that acts along u.
    pub radial_alignment: f64,
    /// Timoshenko's curvature of the band's plies.
    pub kappa_per_mm: f64,
    /// The mid-surface strain along u (the plies' thickness-weighted shrink).
    pub radial_strain: f64,
    /// The mid-surface strain along the ribbon.
    pub hoop_strain: f64,
}

/// Volume (mm^3) and volume x cos^2 (to radial) that one layer lays in each band.
struct Deposit {
    volume: Vec<f64>,
    radial: Vec<f64>,
}

/// Equal bands across a sector.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Grid {
    pub r_in_mm: f64,
    pub dr_mm: f64,
    pub n: usize,
}

impl Grid {
    pub(crate) fn of(sector: &Sector, most: usize) -> Grid {
        let n = ((sector.width_mm() / BAND_MM).round() as usize).clamp(1, most);
        Grid {
            r_in_mm: sector.r_in_mm,
            dr_mm: sector.width_mm() / n as f64,
            n,
        }
    }

    fn area_mm2(&self, sector: &Sector, j: usize) -> f64 {
        let (a, b) = (
            self.r_in_mm + j as f64 * self.dr_mm,
            self.r_in_mm + (j + 1) as f64 * self.dr_mm,
        );
        0.5 * sector.opening_rad * (b * b - a * a)
    }

    /// Add `v` spread evenly over radii [a, b] (a point when a = b); what falls outside
    /// the ribbon goes to its edge band, so no filament is lost.
    fn add(&self, out: &mut [f64], a: f64, b: f64, v: f64) {
        let x = |r: f64| ((r - self.r_in_mm) / self.dr_mm).clamp(0.0, self.n as f64);
        let (xa, xb) = (x(a), x(b));
        if xb - xa <= 1e-12 {
            out[(xa as usize).min(self.n - 1)] += v;
            return;
        }
        let mut lo = xa;
        while lo < xb {
            let j = (lo.floor() as usize).min(self.n - 1);
            let hi = ((j + 1) as f64).min(xb);
            out[j] += v * (hi - lo) / (xb - xa);
            if hi <= lo {
                break;
            }
            lo = hi;
        }
    }
}

/// Pieces each move is cut into per band it crosses (the bands' radii change along it).
const PIECES_PER_BAND: f64 = 50.0;

/// What layer `layer`'s `role` beads lay per band. Each piece of a bead spreads its
/// filament across the bead's width, over the radii that width spans.
fn deposit(g: &Gcode, layer: usize, role: Role, centre: Point, grid: &Grid, fa: f64) -> Deposit {
    let mut d = Deposit {
        volume: vec![0.0; grid.n],
        radial: vec![0.0; grid.n],
    };
    let kind = role.gcode_type();
    let moves = g
        .moves
        .iter()
        .filter(|m| m.layer == Some(layer) && m.is_extrusion() && m.role.as_deref() == Some(kind));
    for m in moves {
        let a = Point::new(m.from[0], m.from[1]).minus(centre);
        let b = Point::new(m.to[0], m.to[1]).minus(centre);
        let len = a.dist_mm(&b);
        let dir = [(b.x_mm - a.x_mm) / len, (b.y_mm - a.y_mm) / len];
        let half_w = 0.5 * m.width_mm.unwrap_or(0.0);
        let k = (PIECES_PER_BAND * len / grid.dr_mm).ceil().max(1.0) as usize;
        let v = m.e_mm * fa / k as f64;
        for i in 0..k {
            let t = (i as f64 + 0.5) / k as f64;
            let p = Point::new(
                a.x_mm + t * (b.x_mm - a.x_mm),
                a.y_mm + t * (b.y_mm - a.y_mm),
            );
            let r = p.radius_mm();
            let cos = (dir[0] * p.x_mm + dir[1] * p.y_mm) / r;
            let spread = half_w * (1.0 - cos * cos).max(0.0).sqrt();
            grid.add(&mut d.volume, r - spread, r + spread, v);
            grid.add(&mut d.radial, r - spread, r + spread, v * cos * cos);
        }
    }
    d
}

/// The bands of a print's G-code `g`, read back for one ribbon over `sector` whose centre
/// of curvature is at `centre` on the bed, with at most `most` bands.
pub fn measure(g: &Gcode, plan: &Plan, sector: &Sector, centre: Point, most: usize) -> Vec<Band> {
    let grid = Grid::of(sector, most);
    let fa = flow::filament_area_mm2(plan.printer.filament_diameter_mm);
    let per_area = |d: &Deposit, h: f64| -> Vec<f64> {
        (0..grid.n)
            .map(|j| d.volume[j] / (grid.area_mm2(sector, j) * h))
            .collect()
    };
    let passive = deposit(g, 0, Role::Passive, centre, &grid, fa);
    let passive_v = per_area(&passive, plan.passive_layer_mm);
    let active: Vec<Deposit> = (1..g.layers.len())
        .map(|k| deposit(g, k, Role::Active, centre, &grid, fa))
        .collect();
    let active_v: Vec<Vec<f64>> = active
        .iter()
        .map(|d| per_area(d, plan.active_layer_mm))
        .collect();
    (0..grid.n)
        .map(|j| {
            let vol: f64 = active.iter().map(|d| d.volume[j]).sum();
            let rad: f64 = active.iter().map(|d| d.radial[j]).sum();
            let align = if vol > 0.0 { rad / vol } else { 1.0 };
            let layers: Vec<f64> = active_v.iter().map(|v| v[j]).collect();
            let plies = Plies {
                passive_mm: plan.passive_layer_mm * passive_v[j],
                active_mm: plan.active_layer_mm * layers.iter().sum::<f64>(),
                passive_strain: plan.passive_strain,
                active_strain: plan.active_strain,
                radial_alignment: align,
            };
            let [er, eh] = plies.mid_surface_strain();
            Band {
                r_mm: [
                    grid.r_in_mm + j as f64 * grid.dr_mm,
                    grid.r_in_mm + (j + 1) as f64 * grid.dr_mm,
                ],
                passive_volume: passive_v[j],
                active_volume: layers,
                radial_alignment: align,
                kappa_per_mm: plies.kappa_per_mm(),
                radial_strain: er,
                hoop_strain: eh,
            }
        })
        .collect()
}

/// A band's two plies, as the G-code laid them: thickness is the material per unit area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plies {
    /// The passive ply's thickness (its volume per unit area).
    pub passive_mm: f64,
    /// The active plies' total thickness.
    pub active_mm: f64,
    /// The passive ply's isotropic shrink.
    pub passive_strain: f64,
    /// The active lines' shrink along the line.
    pub active_strain: f64,
    /// The share of the active shrink along u (cos^2 of the lines' angle to radial).
    pub radial_alignment: f64,
}

impl Plies {
    /// Timoshenko's curvature along u, positive towards the active side as the plan's is;
    /// zero where one ply is missing (nothing to bend against).
    pub fn kappa_per_mm(&self) -> f64 {
        if self.passive_mm <= 0.0 || self.active_mm <= 0.0 {
            return 0.0;
        }
        let b = Bilayer {
            first: Ply {
                thickness_mm: self.passive_mm,
                young_mpa: 1.0,
            },
            second: Ply {
                thickness_mm: self.active_mm,
                young_mpa: 1.0,
            },
        };
        let along = self.active_strain * self.radial_alignment;
        let sign = (self.passive_strain - self.active_strain).signum();
        sign * b.curvature_per_mm(self.passive_strain - along)
    }

    /// The mid-surface's (radial, hoop) strain: with equal moduli, force balance makes it
    /// the thickness-weighted mean of the plies' free shrink. The active lines shrink only
    /// along themselves, so their hoop share is what their angle to radial gives.
    pub fn mid_surface_strain(&self) -> [f64; 2] {
        let h = self.passive_mm + self.active_mm;
        if h <= 0.0 {
            return [0.0, 0.0];
        }
        let p = self.passive_mm * self.passive_strain;
        let a = self.active_mm * self.active_strain;
        [
            (p + a * self.radial_alignment) / h,
            (p + a * (1.0 - self.radial_alignment)) / h,
        ]
    }
}
