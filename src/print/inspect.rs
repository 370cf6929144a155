//! Measure what a G-code file would print, read back with [`super::parse`]: extruded volume
//! per layer against the ribbon's area x layer height (Slic3r's flow model makes them equal),
//! and how much of the ribbon the first layer's beads cover. A bead is modelled as the set of
//! points within half its `;WIDTH:` of its centre line (a capsule). The CLI reports these for
//! the file it wrote; a scene's checks can run them on each placed ribbon.

use super::flow;
use super::parse::Gcode;
use super::sector::Sector;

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

fn seg_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Fraction of the ribbon's raster points (pitch `raster_mm`) under some bead of `layer`.
pub fn coverage(
    g: &Gcode,
    layer: usize,
    sector: &Sector,
    centre_mm: [f64; 2],
    raster_mm: f64,
) -> f64 {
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
        let a = [m.from[0] - centre_mm[0], m.from[1] - centre_mm[1]];
        let e = [m.to[0] - centre_mm[0], m.to[1] - centre_mm[1]];
        let r = 0.5 * m.width_mm.unwrap_or(0.0);
        let i0 = cell(a[0].min(e[0]) - r, b[0], nx).floor() as usize;
        let i1 = cell(a[0].max(e[0]) + r, b[0], nx).ceil() as usize;
        let j0 = cell(a[1].min(e[1]) - r, b[1], ny).floor() as usize;
        let j1 = cell(a[1].max(e[1]) + r, b[1], ny).ceil() as usize;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let p = [b[0] + i as f64 * raster_mm, b[1] + j as f64 * raster_mm];
                if !hit[j * nx + i] && seg_distance(p, a, e) <= r {
                    hit[j * nx + i] = true;
                }
            }
        }
    }
    let (mut inside, mut covered) = (0usize, 0usize);
    for j in 0..ny {
        for i in 0..nx {
            let p = [b[0] + i as f64 * raster_mm, b[1] + j as f64 * raster_mm];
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
