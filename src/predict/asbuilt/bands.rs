//! The toolpaths a print-route spec really writes, measured cell by cell: its G-code
//! ([`crate::print::generate`]) read back ([`crate::print::parse`]), each layer's filament
//! volume per unit area over its height in cells of equal radial bands by equal bins along
//! the ribbon, and the active beads' mean direction (their doubled angle, a line having no
//! sense) and how closely they keep to it. Timoshenko's formula
//! ([`crate::theory::timoshenko`], with equal moduli as [`crate::print::plan`] uses it)
//! turns each cell's plies into its reference curvature along the lines and its
//! mid-surface strain; a band's summary is its cells summed along the ribbon, with the
//! lines' mean cos^2 to radial as the share of their shrink along u.

use crate::geom::Point;
use crate::print::parse::Gcode;
use crate::print::{flow, Plan, Role, Sector};
use crate::shell::{Cell, ReferenceField};
use crate::theory::{Bilayer, Ply};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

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

/// Volume (mm^3), volume x cos^2 and volume x sin 2phi (phi the bead's angle from radial,
/// towards increasing theta) that one layer lays in each cell, at `k * n + j`.
struct Deposit {
    volume: Vec<f64>,
    radial: Vec<f64>,
    skew: Vec<f64>,
}

/// Equal bands across a sector, and equal bins along it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Grid {
    pub r_in_mm: f64,
    pub dr_mm: f64,
    pub n: usize,
    /// Bins along the ribbon.
    pub bins: usize,
    /// Where the bins start in the shell's theta (an arc's -theta0/2, a ring's 0) and the
    /// bed angle of that theta = 0.
    theta_lo_rad: f64,
    theta0_bed_rad: f64,
    opening_rad: f64,
    closed: bool,
}

/// Add `v` spread evenly over [xa, xb] (in units of bins; a point when xa = xb) to
/// `emit(bin, share)`.
fn spread(xa: f64, xb: f64, n: usize, wrap: bool, emit: &mut dyn FnMut(usize, f64)) {
    let bin = |x: f64| {
        if wrap {
            (x.floor() as i64).rem_euclid(n as i64) as usize
        } else {
            (x.floor().max(0.0) as usize).min(n - 1)
        }
    };
    if xb - xa <= 1e-12 {
        emit(bin(xa), 1.0);
        return;
    }
    let mut lo = xa;
    while lo < xb {
        let hi = (lo.floor() + 1.0).min(xb);
        emit(bin(lo), (hi - lo) / (xb - xa));
        if hi <= lo {
            break;
        }
        lo = hi;
    }
}

impl Grid {
    /// Bands of about [`BAND_MM`] (at most `most`) and `bins` bins along the ribbon.
    pub(crate) fn of(sector: &Sector, most: usize, bins: usize) -> Grid {
        let n = ((sector.width_mm() / BAND_MM).round() as usize).clamp(1, most);
        let (theta_lo_rad, theta0_bed_rad) = if sector.closed {
            (0.0, sector.start_rad)
        } else {
            (
                -0.5 * sector.opening_rad,
                sector.start_rad + 0.5 * sector.opening_rad,
            )
        };
        Grid {
            r_in_mm: sector.r_in_mm,
            dr_mm: sector.width_mm() / n as f64,
            n,
            bins: bins.max(1),
            theta_lo_rad,
            theta0_bed_rad,
            opening_rad: sector.opening_rad,
            closed: sector.closed,
        }
    }

    fn cells(&self) -> usize {
        self.n * self.bins
    }

    fn area_mm2(&self, j: usize) -> f64 {
        let (a, b) = (
            self.r_in_mm + j as f64 * self.dr_mm,
            self.r_in_mm + (j + 1) as f64 * self.dr_mm,
        );
        0.5 * self.opening_rad / self.bins as f64 * (b * b - a * a)
    }

    /// The shell's theta of the bed direction `angle_rad` (from the centre).
    fn theta_rad(&self, angle_rad: f64) -> f64 {
        let d = angle_rad - self.theta0_bed_rad;
        if self.closed {
            d.rem_euclid(TAU)
        } else {
            (d + PI).rem_euclid(TAU) - PI
        }
    }

    /// Add `v` spread evenly over radii [ra, rb] and shell angles [ta, tb]; what falls
    /// outside the ribbon goes to its edge cells (round a ring it wraps), so no filament
    /// is lost.
    fn add(&self, out: &mut [f64], r: [f64; 2], t: [f64; 2], v: f64) {
        let x = |r: f64| ((r - self.r_in_mm) / self.dr_mm).clamp(0.0, self.n as f64);
        let dt = self.opening_rad / self.bins as f64;
        let y = |t: f64| {
            let y = (t - self.theta_lo_rad) / dt;
            if self.closed {
                y
            } else {
                y.clamp(0.0, self.bins as f64)
            }
        };
        let (n, bins, closed) = (self.n, self.bins, self.closed);
        spread(x(r[0]), x(r[1]), n, false, &mut |j, fj| {
            spread(y(t[0]), y(t[1]), bins, closed, &mut |k, fk| {
                out[k * n + j] += v * fj * fk;
            });
        });
    }
}

/// Pieces each move is cut into per cell it crosses (the direction to the centre changes
/// along it).
const PIECES_PER_CELL: f64 = 4.0;

/// What layer `layer`'s `role` beads lay per cell. Each piece of a bead spreads its
/// filament across the bead's width, over the radii and angles that width spans.
fn deposit(g: &Gcode, layer: usize, role: Role, centre: Point, grid: &Grid, fa: f64) -> Deposit {
    let mut d = Deposit {
        volume: vec![0.0; grid.cells()],
        radial: vec![0.0; grid.cells()],
        skew: vec![0.0; grid.cells()],
    };
    let kind = role.gcode_type();
    let moves = g
        .moves
        .iter()
        .filter(|m| m.layer == Some(layer) && m.is_extrusion() && m.role.as_deref() == Some(kind));
    let dt = grid.opening_rad / grid.bins as f64;
    for m in moves {
        let a = Point::new(m.from[0], m.from[1]).minus(centre);
        let b = Point::new(m.to[0], m.to[1]).minus(centre);
        let len = a.dist_mm(&b);
        let dir = [(b.x_mm - a.x_mm) / len, (b.y_mm - a.y_mm) / len];
        let half_w = 0.5 * m.width_mm.unwrap_or(0.0);
        let k = (PIECES_PER_CELL * len / grid.dr_mm.min(grid.r_in_mm * dt))
            .ceil()
            .max(1.0) as usize;
        let v = m.e_mm * fa / k as f64;
        let at = |t: f64| {
            Point::new(
                a.x_mm + t * (b.x_mm - a.x_mm),
                a.y_mm + t * (b.y_mm - a.y_mm),
            )
        };
        for i in 0..k {
            let (p0, p1) = (at(i as f64 / k as f64), at((i + 1) as f64 / k as f64));
            let p = at((i as f64 + 0.5) / k as f64);
            let r = p.radius_mm();
            let cos = (dir[0] * p.x_mm + dir[1] * p.y_mm) / r;
            let sin = (dir[1] * p.x_mm - dir[0] * p.y_mm) / r;
            // The piece covers the radii and angles between its ends, widened by the
            // bead's half-width across them, so a line's filament lands in every cell in
            // proportion to the length inside it.
            let spread_r = half_w * (1.0 - cos * cos).max(0.0).sqrt();
            let spread_t = half_w * cos.abs() / r;
            let (r0, r1) = (p0.radius_mm(), p1.radius_mm());
            let half_t = 0.5 * (p1.angle_rad() - p0.angle_rad() + PI).rem_euclid(TAU) - 0.5 * PI;
            let theta = grid.theta_rad(p.angle_rad());
            let rs = [r0.min(r1) - spread_r, r0.max(r1) + spread_r];
            let ts = [
                theta - half_t.abs() - spread_t,
                theta + half_t.abs() + spread_t,
            ];
            grid.add(&mut d.volume, rs, ts, v);
            grid.add(&mut d.radial, rs, ts, v * cos * cos);
            grid.add(&mut d.skew, rs, ts, v * 2.0 * sin * cos);
        }
    }
    d
}

/// What one print's G-code lays: the bands across the width (each over the whole length)
/// and the cells of those bands cut along the ribbon.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Band by band, inner edge first.
    pub bands: Vec<Band>,
    /// Cell by cell.
    pub cells: Cells,
}

/// The bands of a print's G-code `g`, read back for one ribbon over `sector` whose centre
/// of curvature is at `centre` on the bed, with at most `most` bands.
pub fn measure(g: &Gcode, plan: &Plan, sector: &Sector, centre: Point, most: usize) -> Vec<Band> {
    measure_cells(g, plan, sector, centre, most, 1).bands
}

/// [`measure`], and each band cut into `bins` equal cells along the ribbon.
pub fn measure_cells(
    g: &Gcode,
    plan: &Plan,
    sector: &Sector,
    centre: Point,
    most: usize,
    bins: usize,
) -> Measured {
    let grid = Grid::of(sector, most, bins);
    let fa = flow::filament_area_mm2(plan.printer.filament_diameter_mm);
    let passive = deposit(g, 0, Role::Passive, centre, &grid, fa);
    let active: Vec<Deposit> = (1..g.layers.len())
        .map(|k| deposit(g, k, Role::Active, centre, &grid, fa))
        .collect();
    // A band is its cells summed along the ribbon.
    let band_sum = |v: &[f64], j: usize| (0..grid.bins).map(|k| v[k * grid.n + j]).sum::<f64>();
    let bands = (0..grid.n)
        .map(|j| {
            let area = grid.area_mm2(j) * grid.bins as f64;
            let of = |d: &Deposit| Deposit {
                volume: vec![band_sum(&d.volume, j)],
                radial: vec![band_sum(&d.radial, j)],
                skew: vec![band_sum(&d.skew, j)],
            };
            let (p, a): (Deposit, Vec<Deposit>) = (of(&passive), active.iter().map(of).collect());
            let m = plies_of(plan, &p, &a, 0, area);
            Band {
                r_mm: [
                    grid.r_in_mm + j as f64 * grid.dr_mm,
                    grid.r_in_mm + (j + 1) as f64 * grid.dr_mm,
                ],
                passive_volume: m.passive_volume,
                active_volume: m.active_volume,
                radial_alignment: m.plies.radial_alignment,
                kappa_per_mm: m.plies.kappa_per_mm(),
                radial_strain: m.strain[0],
                hoop_strain: m.strain[1],
            }
        })
        .collect();
    let mut cells = Cells {
        r_mm: [sector.r_in_mm, sector.r_out_mm],
        theta_rad: [grid.theta_lo_rad, grid.theta_lo_rad + grid.opening_rad],
        closed: grid.closed,
        n_r: grid.n,
        n_theta: grid.bins,
        kappa_per_mm: Vec::new(),
        line_deg: Vec::new(),
        radial_strain: Vec::new(),
        hoop_strain: Vec::new(),
        shear_strain: Vec::new(),
        passive_volume: Vec::new(),
        active_volume: vec![Vec::new(); active.len()],
    };
    for i in 0..grid.cells() {
        let m = plies_of(plan, &passive, &active, i, grid.area_mm2(i % grid.n));
        // Timoshenko along the lines' mean direction: the share of their shrink along it.
        let plies = Plies {
            radial_alignment: 0.5 * (1.0 + m.order),
            ..m.plies
        };
        cells.kappa_per_mm.push(plies.kappa_per_mm());
        cells.line_deg.push(m.line_rad.to_degrees());
        cells.radial_strain.push(m.strain[0]);
        cells.hoop_strain.push(m.strain[1]);
        cells.shear_strain.push(m.strain[2]);
        cells.passive_volume.push(m.passive_volume);
        for (l, v) in cells.active_volume.iter_mut().zip(&m.active_volume) {
            l.push(*v);
        }
    }
    Measured { bands, cells }
}

/// What the deposits hold in their entry `i` of area `area_mm2`.
struct Laid {
    passive_volume: f64,
    active_volume: Vec<f64>,
    /// The plies with the active lines' mean cos^2 to radial as their alignment.
    plies: Plies,
    /// The lines' mean direction from radial, and how well they keep to it (|<e^{2i phi}>|,
    /// 1 = all parallel).
    line_rad: f64,
    order: f64,
    /// Mid-surface (radial, hoop, shear) strain.
    strain: [f64; 3],
}

fn plies_of(plan: &Plan, passive: &Deposit, active: &[Deposit], i: usize, area_mm2: f64) -> Laid {
    let passive_volume = passive.volume[i] / (area_mm2 * plan.passive_layer_mm);
    let active_volume: Vec<f64> = active
        .iter()
        .map(|d| d.volume[i] / (area_mm2 * plan.active_layer_mm))
        .collect();
    let vol: f64 = active.iter().map(|d| d.volume[i]).sum();
    let rad: f64 = active.iter().map(|d| d.radial[i]).sum();
    let skew: f64 = active.iter().map(|d| d.skew[i]).sum();
    let (align, c2, s2) = if vol > 0.0 {
        (rad / vol, 2.0 * rad / vol - 1.0, skew / vol)
    } else {
        (1.0, 1.0, 0.0)
    };
    let plies = Plies {
        passive_mm: plan.passive_layer_mm * passive_volume,
        active_mm: plan.active_layer_mm * active_volume.iter().sum::<f64>(),
        passive_strain: plan.passive_strain,
        active_strain: plan.active_strain,
        radial_alignment: align,
    };
    let [er, eh] = plies.mid_surface_strain();
    let h = plies.passive_mm + plies.active_mm;
    let erh = if h > 0.0 {
        0.5 * plies.active_mm * plies.active_strain * s2 / h
    } else {
        0.0
    };
    Laid {
        passive_volume,
        active_volume,
        plies,
        line_rad: if s2 == 0.0 { 0.0 } else { 0.5 * s2.atan2(c2) },
        order: (c2 * c2 + s2 * s2).sqrt().min(1.0),
        strain: [er, eh, erh],
    }
}

/// The cells of one print, cell (band j, bin k) at `k * n_r + j` in every list (JSON
/// `as_built.cells`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cells {
    /// Inner and outer radius (flat part frame).
    pub r_mm: [f64; 2],
    /// The shell's theta range the bins cover: an arc's [-theta0/2, theta0/2] (theta from
    /// the arc's middle, counter-clockwise on the bed), a ring's [0, 2 pi] from its seam.
    pub theta_rad: [f64; 2],
    /// A closed ring.
    pub closed: bool,
    /// Bands across the width.
    pub n_r: usize,
    /// Bins along the ribbon.
    pub n_theta: usize,
    /// Timoshenko's curvature along the lines' mean direction.
    #[serde(serialize_with = "compact::list")]
    pub kappa_per_mm: Vec<f64>,
    /// The active lines' mean direction from radial, towards increasing theta.
    #[serde(serialize_with = "compact::list")]
    pub line_deg: Vec<f64>,
    /// Mid-surface strain along u.
    #[serde(serialize_with = "compact::list")]
    pub radial_strain: Vec<f64>,
    /// Mid-surface strain along the ribbon.
    #[serde(serialize_with = "compact::list")]
    pub hoop_strain: Vec<f64>,
    /// Mid-surface shear strain (radial, hoop).
    #[serde(serialize_with = "compact::list")]
    pub shear_strain: Vec<f64>,
    /// The passive layer's volume over cell area x layer height.
    #[serde(serialize_with = "compact::list")]
    pub passive_volume: Vec<f64>,
    /// Each active layer's volume over cell area x layer height, layer by layer.
    #[serde(serialize_with = "compact::lists")]
    pub active_volume: Vec<Vec<f64>>,
}

impl Cells {
    /// The shell's reference field of these cells for a ribbon of mid-radius R.
    pub fn field(&self, mid_radius_mm: f64) -> ReferenceField {
        let cells = (0..self.kappa_per_mm.len())
            .map(|i| Cell {
                kappa_per_mm: self.kappa_per_mm[i],
                line_rad: self.line_deg[i].to_radians(),
                radial_strain: self.radial_strain[i],
                hoop_strain: self.hoop_strain[i],
                shear_strain: self.shear_strain[i],
            })
            .collect();
        ReferenceField::new(
            [self.r_mm[0] - mid_radius_mm, self.r_mm[1] - mid_radius_mm],
            self.theta_rad,
            self.closed,
            self.n_r,
            cells,
        )
    }

    /// The cells of bands that do not vary along the ribbon (one bin).
    pub fn of_bands(bands: &[Band], closed: bool, theta_rad: [f64; 2]) -> Cells {
        let r = |b: Option<&Band>, i: usize| b.map_or(0.0, |b| b.r_mm[i]);
        let layers = bands.first().map_or(0, |b| b.active_volume.len());
        Cells {
            r_mm: [r(bands.first(), 0), r(bands.last(), 1)],
            theta_rad,
            closed,
            n_r: bands.len(),
            n_theta: 1,
            kappa_per_mm: bands.iter().map(|b| b.kappa_per_mm).collect(),
            line_deg: vec![0.0; bands.len()],
            radial_strain: bands.iter().map(|b| b.radial_strain).collect(),
            hoop_strain: bands.iter().map(|b| b.hoop_strain).collect(),
            shear_strain: vec![0.0; bands.len()],
            passive_volume: bands.iter().map(|b| b.passive_volume).collect(),
            active_volume: (0..layers)
                .map(|l| bands.iter().map(|b| b.active_volume[l]).collect())
                .collect(),
        }
    }

    /// The (band j, bin k) index.
    pub fn index(&self, j: usize, k: usize) -> usize {
        k * self.n_r + j
    }

    /// The mean over the active layers of cell `i`'s volume.
    pub fn mean_active(&self, i: usize) -> f64 {
        let n = self.active_volume.len().max(1) as f64;
        self.active_volume.iter().map(|l| l[i]).sum::<f64>() / n
    }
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

/// The cells' numbers to five significant digits in JSON: they come from beads a tenth of a
/// millimetre wide, so further digits are noise, and a ribbon has thousands of cells.
mod compact {
    use serde::ser::{SerializeSeq, Serializer};

    fn round(v: f64) -> f64 {
        if v == 0.0 || !v.is_finite() {
            return v;
        }
        format!("{v:.4e}").parse().unwrap_or(v)
    }

    pub fn list<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(v.len()))?;
        for &x in v {
            seq.serialize_element(&round(x))?;
        }
        seq.end()
    }

    pub fn lists<S: Serializer>(v: &[Vec<f64>], s: S) -> Result<S::Ok, S::Error> {
        let rounded: Vec<Vec<f64>> = v
            .iter()
            .map(|l| l.iter().map(|&x| round(x)).collect())
            .collect();
        serde::Serialize::serialize(&rounded, s)
    }
}
