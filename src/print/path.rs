//! Toolpath types. A layer is a list of strokes (continuous extrusions); the G-code emitter
//! joins consecutive strokes with travels and decides where a travel needs a retraction.
//! Coordinates are in the part's own frame ([`crate::geom`]): the centre of curvature at the
//! origin, angles from +x.

use super::sector::Sector;
use crate::geom::Point;

/// What a layer is for; the emitter maps it to a `;TYPE:` name PrusaSlicer's viewer knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The thick, Hilbert-filled first layer that barely shrinks.
    Passive,
    /// The thin radial lines that shrink along the line on actuation.
    Active,
}

impl Role {
    /// PrusaSlicer's role name for `;TYPE:`.
    pub(crate) fn gcode_type(self) -> &'static str {
        match self {
            Role::Passive => "Solid infill",
            Role::Active => "Internal infill",
        }
    }
}

/// One continuous extrusion: `points[0]` then a bead to each following point; segment `k`
/// (from `points[k]` to `points[k+1]`) has centre-line spacing `spacings_mm[k]` to its
/// neighbours (the bead width follows from the flow model).
#[derive(Debug, Clone, PartialEq)]
pub struct Stroke {
    /// The bead's centre line, part frame.
    pub points: Vec<Point>,
    /// Centre-line spacing of each segment to its neighbours.
    pub spacings_mm: Vec<f64>,
}

impl Stroke {
    /// Extruded length.
    pub fn length_mm(&self) -> f64 {
        self.points.windows(2).map(|p| p[0].dist_mm(&p[1])).sum()
    }
    /// Where the bead starts.
    pub fn first(&self) -> Point {
        self.points[0]
    }
    /// Where the bead ends.
    pub fn last(&self) -> Point {
        self.points[self.points.len() - 1]
    }
    /// The same bead laid in the other direction.
    pub fn reversed(&self) -> Stroke {
        let mut points = self.points.clone();
        points.reverse();
        let mut spacings_mm = self.spacings_mm.clone();
        spacings_mm.reverse();
        Stroke {
            points,
            spacings_mm,
        }
    }
}

/// One printed layer of one part.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Nozzle height of this layer's top.
    pub z_mm: f64,
    /// Layer height (the bead's thickness).
    pub height_mm: f64,
    /// What the layer is for.
    pub role: Role,
    /// The beads, in printing order.
    pub strokes: Vec<Stroke>,
}

/// A part's layers placed on the bed: its own frame shifted by `offset_mm` (where its centre of
/// curvature sits). Several placed parts print together, layer by layer, in one file.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedPart {
    /// The ribbon's name, for messages.
    pub name: String,
    /// Where the part frame's origin sits on the bed.
    pub offset_mm: Point,
    /// The part's layers, bottom first.
    pub layers: Vec<Layer>,
    /// The region the part covers (part frame): a travel that stays over it leaves any ooze
    /// on the part, so it needs no retraction (PrusaSlicer's "only retract when crossing
    /// perimeters"), when the printer profile allows that.
    pub footprint: Option<Sector>,
}
