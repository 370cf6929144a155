//! PLA route (Materials and Methods, "Shape memory 3D-printed PLA"): a thick passive first
//! layer filled along a Hilbert curve (isotropic shrink ~ -0.05), then thin active layers of
//! radial lines that shrink along the line (-0.1 to -0.3) and so program the radial reference
//! curvature kappa; Prusa MK3S G-code.
//!
//! Flow: spec -> [`plan()`] (profiles, checks, kappa -> layers) -> [`layers`] (toolpaths
//! in the part frame: [`hilbert`], [`radial`]) -> [`gcode::emit`] (placed parts on one bed).
//! [`parse`] reads G-code back; [`inspect`] measures volume and coverage from it.

#![warn(missing_docs)]

pub mod bed;
pub mod coupon;
mod firmware;
pub mod flow;
pub mod gcode;
pub mod hilbert;
pub mod inspect;
pub mod parse;
pub mod path;
pub mod plan;
pub mod radial;
pub mod sector;

pub use path::{Layer, PlacedPart, Role, Stroke};
pub use plan::{plan, Plan};
pub use sector::Sector;

use crate::error::Result;
use crate::geom::Point;
use crate::profile::ProfileSet;
use crate::spec::Spec;

/// The layers of one ribbon, in its own frame: the Hilbert-filled passive layer, then the
/// active layers, each starting where the previous one ended, their beads ending the
/// printer's `active_inset_mm` inside the ribbon's edge.
pub fn layers(sector: &Sector, plan: &Plan) -> Vec<Layer> {
    let h0 = plan.passive_layer_mm;
    let first = hilbert::passive_layer(sector, plan.spacing_mm(h0), h0, h0);
    let mut pen = first
        .strokes
        .last()
        .map_or(Point::new(0.0, 0.0), |s| s.last());
    let mut out = vec![first];
    let ha = plan.active_layer_mm;
    let active = radial::active_sector(sector, plan.active_inset_mm, plan.extrusion_width_mm);
    for k in 1..=plan.active_layers {
        let z = h0 + k as f64 * ha;
        let range = plan.spacing_range_mm(ha);
        let l = radial::active_layer(&active, plan.spacing_mm(ha), range, ha, z, pen);
        pen = l.strokes.last().map_or(pen, |s| s.last());
        out.push(l);
    }
    out
}

/// The spec's ribbon placed where its plan puts it.
pub fn part(spec: &Spec, plan: &Plan) -> PlacedPart {
    PlacedPart {
        name: if spec.name.is_empty() {
            "ribbon".into()
        } else {
            spec.name.clone()
        },
        offset_mm: plan.centre_mm,
        layers: layers(&Sector::of(&spec.ribbon), plan),
        footprint: Some(Sector::of(&spec.ribbon)),
    }
}

/// A spec turned into G-code.
#[derive(Debug, Clone)]
pub struct Printed {
    /// The plan the G-code follows.
    pub plan: Plan,
    /// The ribbon's toolpaths, placed on the bed.
    pub part: PlacedPart,
    /// The file and its totals.
    pub gcode: gcode::Output,
    /// What the plan and the bead widths warn about.
    pub warnings: Vec<String>,
}

/// Plan, lay out and emit one ribbon.
pub fn generate(spec: &Spec, profiles: &ProfileSet) -> Result<Printed> {
    let (plan, mut warnings) = plan(spec, profiles)?;
    let part = part(spec, &plan);
    // Passive beads far from the nominal width, or active beads outside the printer's range,
    // mean the ribbon is too narrow or short for whole lines.
    let nominal = plan.extrusion_width_mm;
    for layer in &part.layers {
        let widths = layer
            .strokes
            .iter()
            .flat_map(|s| &s.spacings_mm)
            .map(|sp| flow::width_from_spacing_mm(*sp, layer.height_mm) / nominal);
        let (lo, hi) = widths.fold((f64::INFINITY, 0.0f64), |(a, b), w| (a.min(w), b.max(w)));
        let (min, max) = match layer.role {
            Role::Passive => (0.85, 1.15),
            Role::Active => (
                plan.min_extrusion_width_mm / nominal - 1e-9,
                plan.max_extrusion_width_mm / nominal + 1e-9,
            ),
        };
        if lo < min || hi > max {
            warnings.push(format!(
                "the {} mm layer's beads range from {:.2} to {:.2} x the {nominal} mm extrusion width: the ribbon is small for whole lines of that width",
                layer.height_mm, lo, hi
            ));
            break;
        }
    }
    let gcode = gcode::emit(std::slice::from_ref(&part), &plan)?;
    Ok(Printed {
        plan,
        part,
        gcode,
        warnings,
    })
}
