//! What the toolpaths deposit across the width, measured on the written G-code read back
//! ([`crate::print::inspect`]): each active layer's extruded volume per unit area over its
//! height, in radial bins of one line width from the inner to the outer edge (1 where the
//! layer lays area x h, so the radial reference curvature of eq. abbb is even), with the 3%
//! band it must stay in, and the fraction of the ribbon the first layer's beads cover.

use super::plot::{Axis, Chart, Scale};
use crate::print::inspect::{self, RadialBin};
use crate::print::parse::Gcode;
use crate::print::{Plan, Sector};

/// Allowed departure of an active bin from 1.
pub const BAND: f64 = 0.03;

/// Raster pitch (mm) of the first-layer coverage.
const RASTER_MM: f64 = 0.1;

/// The measured curves: (label, bins), first layer first, then each active layer.
pub fn curves(g: &Gcode, plan: &Plan, sector: &Sector) -> Vec<(String, Vec<RadialBin>)> {
    let bin = plan.extrusion_width_mm;
    let mut out = vec![(
        "first layer cover".to_string(),
        inspect::coverage_by_radius(g, 0, sector, plan.centre_mm, RASTER_MM, bin),
    )];
    for k in 1..=plan.active_layers as usize {
        let bins = inspect::volume_by_radius(
            g,
            k,
            sector,
            plan.centre_mm,
            plan.printer.filament_diameter_mm,
            bin,
        );
        out.push((format!("layer {k} volume"), bins));
    }
    out
}

/// Smallest and largest value of a curve.
pub fn extremes(bins: &[RadialBin]) -> (f64, f64) {
    bins.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| {
            (lo.min(b.value), hi.max(b.value))
        })
}

/// Line colours: the first layer grey, the active layers along a blue-to-red ramp.
fn colour(k: usize, n: usize) -> String {
    if k == 0 {
        return "#555555".into();
    }
    let t = if n > 1 {
        (k - 1) as f64 / (n - 1) as f64
    } else {
        0.0
    };
    let (r, b) = ((40.0 + 200.0 * t) as u8, (220.0 - 180.0 * t) as u8);
    format!("#{r:02x}50{b:02x}")
}

/// The chart as an SVG document: one step curve per layer, each labelled with its extremes,
/// over the 1 +- [`BAND`] band.
pub fn coverage_svg(g: &Gcode, plan: &Plan, sector: &Sector) -> String {
    let curves = curves(g, plan, sector);
    let (lo, hi) = curves
        .iter()
        .map(|(_, b)| extremes(b))
        .fold((1.0 - 2.0 * BAND, 1.0 + 2.0 * BAND), |(a, b), (l, h)| {
            (a.min(l), b.max(h))
        });
    let pad = 0.1 * (hi - lo);
    let mut c = Chart::new(
        "What the G-code deposits across the width",
        Axis {
            min: sector.r_in_mm,
            max: sector.r_out_mm,
            scale: Scale::Linear,
            label: "radius r (mm), inner to outer edge".into(),
        },
        Axis {
            min: lo - pad,
            max: hi + 2.5 * pad,
            scale: Scale::Linear,
            label: "volume / (area x height); area covered".into(),
        },
        720.0,
        440.0,
    );
    let (r0, r1) = (sector.r_in_mm, sector.r_out_mm);
    c.region(
        &[
            (r0, 1.0 - BAND),
            (r1, 1.0 - BAND),
            (r1, 1.0 + BAND),
            (r0, 1.0 + BAND),
        ],
        "#2ca02c",
        0.15,
        Some("target for the volume: 1 +- 3%"),
    );
    let n = curves.len() - 1;
    for (k, (label, bins)) in curves.iter().enumerate() {
        let steps: Vec<(f64, f64)> = bins
            .iter()
            .flat_map(|b| [(b.r_lo_mm, b.value), (b.r_hi_mm, b.value)])
            .collect();
        let (l, h) = extremes(bins);
        let text = format!("{label}: {l:.3} to {h:.3}");
        c.line(&steps, &colour(k, n), 1.6, Some(&text));
    }
    c.finish().to_string()
}
