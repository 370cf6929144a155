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

/// Fraction of the ribbon's raster points (pitch `raster_mm`) under some bead of `layer`.
pub fn coverage(g: &Gcode, layer: usize, sector: &Sector, centre_mm: Point, raster_mm: f64) -> f64 {
    let b = sector.bounds_mm();
    let nx = ((b[2] - b[0]) / raster_mm).ceil() as usize + 1;
    let ny = ((b[3] - b[1]) / raster_mm).ceil() as usize + 1;
    let mut hit = vec![false; nx * ny];
    let cell = |v: f64, lo: f64, n: usize| ((v - lo) / raster_mm).clamp(0.0, (n - 1) as f64);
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
                let p = Point::new(b[0] + i as f64 * raster_mm, b[1] + j as f64 * raster_mm);
                if !hit[j * nx + i] && segment_distance_mm(p, a, e) <= r {
                    hit[j * nx + i] = true;
                }
            }
        }
    }
    let (mut inside, mut covered) = (0usize, 0usize);
    for j in 0..ny {
        for i in 0..nx {
            let p = Point::new(b[0] + i as f64 * raster_mm, b[1] + j as f64 * raster_mm);
            if sector.contains(p) {
                inside += 1;
                covered += hit[j * nx + i] as usize;
            }
        }
    }
    if inside == 0 {
        return 0.0;
    }
    covered as f64 / inside as f64
}
