//! Measure what a G-code file would print, read back with [`super::parse`]: extruded volume
//! per layer against the ribbon's area x layer height (Slic3r's flow model makes them equal),
//! and how much of the ribbon the first layer's beads cover. A bead is modelled as the set of
//! points within half its `;WIDTH:` of its centre line (a capsule). The CLI reports these for
//! the file it wrote; a scene's checks can run them on each placed ribbon.

use super::flow;
use super::parse::Gcode;
use super::sector::Sector;
use crate::geom::{segment_distance_mm, Point};

/// Extruded filament volume of each `;LAYER_CHANGE` layer over `sector.area x height`, for a
/// file that prints this one ribbon.
pub fn volume_ratios(g: &Gcode, sector: &Sector, filament_diameter_mm: f64) -> Vec<f64> {
    let fa = flow::filament_area_mm2(filament_diameter_mm);
    g.layers
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let e: f64 = g
                .moves
                .iter()
                .filter(|m| m.layer == Some(k) && m.is_extrusion())
                .map(|m| m.e_mm)
                .sum();
            e * fa / (sector.area_mm2() * l.height_mm)
        })
        .collect()
}

/// The ribbon's raster points (pitch `raster_mm`, part frame), each with whether some bead of
/// `layer` covers it.
fn raster_hits(
    g: &Gcode,
    layer: usize,
    sector: &Sector,
    centre_mm: Point,
    raster_mm: f64,
) -> Vec<(Point, bool)> {
    let b = sector.bounds_mm();
    let nx = ((b[2] - b[0]) / raster_mm).ceil() as usize + 1;
    let ny = ((b[3] - b[1]) / raster_mm).ceil() as usize + 1;
    let mut hit = vec![false; nx * ny];
    let cell = |v: f64, lo: f64, n: usize| ((v - lo) / raster_mm).clamp(0.0, (n - 1) as f64);
    let at =
        |i: usize, j: usize| Point::new(b[0] + i as f64 * raster_mm, b[1] + j as f64 * raster_mm);
    for m in g
        .moves
        .iter()
        .filter(|m| m.layer == Some(layer) && m.is_extrusion())
    {
        let a = Point::new(m.from[0], m.from[1]).minus(centre_mm);
        let e = Point::new(m.to[0], m.to[1]).minus(centre_mm);
        let r = 0.5 * m.width_mm.unwrap_or(0.0);
        let i0 = cell(a.x_mm.min(e.x_mm) - r, b[0], nx).floor() as usize;
        let i1 = cell(a.x_mm.max(e.x_mm) + r, b[0], nx).ceil() as usize;
        let j0 = cell(a.y_mm.min(e.y_mm) - r, b[1], ny).floor() as usize;
        let j1 = cell(a.y_mm.max(e.y_mm) + r, b[1], ny).ceil() as usize;
        for j in j0..=j1 {
            for i in i0..=i1 {
                if !hit[j * nx + i] && segment_distance_mm(at(i, j), a, e) <= r {
                    hit[j * nx + i] = true;
                }
            }
        }
    }
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let p = at(i, j);
            if sector.contains(p) {
                out.push((p, hit[j * nx + i]));
            }
        }
    }
    out
}

/// Fraction of the ribbon's raster points (pitch `raster_mm`) under some bead of `layer`.
pub fn coverage(g: &Gcode, layer: usize, sector: &Sector, centre_mm: Point, raster_mm: f64) -> f64 {
    let pts = raster_hits(g, layer, sector, centre_mm, raster_mm);
    if pts.is_empty() {
        return 0.0;
    }
    pts.iter().filter(|p| p.1).count() as f64 / pts.len() as f64
}

/// [`coverage`] in `bin_mm` wide radial bands from the ribbon's inner to its outer edge.
pub fn coverage_by_radius(
    g: &Gcode,
    layer: usize,
    sector: &Sector,
    centre_mm: Point,
    raster_mm: f64,
    bin_mm: f64,
) -> Vec<RadialBin> {
    let n = (sector.width_mm() / bin_mm).round().max(1.0) as usize;
    let dr = sector.width_mm() / n as f64;
    let mut counts = vec![(0usize, 0usize); n];
    for (p, hit) in raster_hits(g, layer, sector, centre_mm, raster_mm) {
        let j = (((p.radius_mm() - sector.r_in_mm) / dr).max(0.0) as usize).min(n - 1);
        counts[j].0 += 1;
        counts[j].1 += hit as usize;
    }
    counts
        .iter()
        .enumerate()
        .map(|(j, &(all, hit))| RadialBin {
            r_lo_mm: sector.r_in_mm + j as f64 * dr,
            r_hi_mm: sector.r_in_mm + (j + 1) as f64 * dr,
            value: if all == 0 {
                0.0
            } else {
                hit as f64 / all as f64
            },
        })
        .collect()
}

/// One radial band of the ribbon, `r_lo <= r < r_hi` (part frame), and what was measured in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialBin {
    /// Inner radius of the band.
    pub r_lo_mm: f64,
    /// Outer radius of the band.
    pub r_hi_mm: f64,
    /// The measured value (a ratio: 1 is nominal).
    pub value: f64,
}

/// Extruded volume of `layer` per unit area over its height, in `bin_mm` wide radial bands
/// from the innermost to the outermost bead end of that layer: 1 where the layer lays area x h
/// (Slic3r's flow model, volume along each bead's centre line). Each move's filament is spread
/// evenly along it and binned by radius in pieces of a fiftieth of a band.
pub fn volume_by_radius(
    g: &Gcode,
    layer: usize,
    sector: &Sector,
    centre_mm: Point,
    filament_diameter_mm: f64,
    bin_mm: f64,
) -> Vec<RadialBin> {
    let fa = flow::filament_area_mm2(filament_diameter_mm);
    let moves: Vec<(Point, Point, f64)> = g
        .moves
        .iter()
        .filter(|m| m.layer == Some(layer) && m.is_extrusion())
        .map(|m| {
            let a = Point::new(m.from[0], m.from[1]).minus(centre_mm);
            let b = Point::new(m.to[0], m.to[1]).minus(centre_mm);
            (a, b, m.e_mm * fa)
        })
        .collect();
    let (lo, hi) = moves.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), m| {
        let (ra, rb) = (m.0.radius_mm(), m.1.radius_mm());
        (lo.min(ra).min(rb), hi.max(ra).max(rb))
    });
    let Some(height) = g.layers.get(layer).map(|l| l.height_mm) else {
        return Vec::new();
    };
    if moves.is_empty() || hi <= lo {
        return Vec::new();
    }
    let n = ((hi - lo) / bin_mm).round().max(1.0) as usize;
    let dr = (hi - lo) / n as f64;
    let mut v = vec![0.0; n];
    for (a, b, vol) in moves {
        let k = (50.0 * a.dist_mm(&b) / dr).ceil().max(1.0) as usize;
        for i in 0..k {
            let t = (i as f64 + 0.5) / k as f64;
            let p = Point::new(
                a.x_mm + t * (b.x_mm - a.x_mm),
                a.y_mm + t * (b.y_mm - a.y_mm),
            );
            let j = (((p.radius_mm() - lo) / dr) as usize).min(n - 1);
            v[j] += vol / k as f64;
        }
    }
    (0..n)
        .map(|j| {
            let (r_lo, r_hi) = (lo + j as f64 * dr, lo + (j + 1) as f64 * dr);
            let area = 0.5 * sector.opening_rad * (r_hi * r_hi - r_lo * r_lo);
            RadialBin {
                r_lo_mm: r_lo,
                r_hi_mm: r_hi,
                value: v[j] / (area * height),
            }
        })
        .collect()
}
