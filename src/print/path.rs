//! Toolpath types. A layer is a list of strokes (continuous extrusions); the G-code emitter
//! joins consecutive strokes with travels and decides where a travel needs a retraction.
//! Coordinates are in the part's own frame: the centre of curvature at the origin, the
//! ribbon's midline direction theta = 0 along +y.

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
    pub fn gcode_type(self) -> &'static str {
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
    pub points: Vec<[f64; 2]>,
    pub spacings_mm: Vec<f64>,
}

impl Stroke {
    /// Extruded length.
    pub fn length_mm(&self) -> f64 {
        self.points.windows(2).map(|p| dist(p[0], p[1])).sum()
    }
    pub fn first(&self) -> [f64; 2] {
        self.points[0]
    }
    pub fn last(&self) -> [f64; 2] {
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
    pub height_mm: f64,
    pub role: Role,
    pub strokes: Vec<Stroke>,
}

/// A part's layers placed on the bed: its own frame shifted by `offset_mm` (where its centre of
/// curvature sits). Several placed parts print together, layer by layer, in one file.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedPart {
    pub name: String,
    pub offset_mm: [f64; 2],
    pub layers: Vec<Layer>,
    /// The region the part covers (part frame): a travel that stays over it leaves any ooze
    /// on the part, so it needs no retraction (PrusaSlicer's "only retract when crossing
    /// perimeters"), when the printer profile allows that.
    pub footprint: Option<super::sector::Sector>,
}

/// Distance between two points.
pub fn dist_mm(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

pub(crate) use dist_mm as dist;

/// Polar (r, theta) of the ribbon to the part frame: theta = 0 points along +y.
pub fn polar_to_xy(r_mm: f64, theta_rad: f64) -> [f64; 2] {
    [-r_mm * theta_rad.sin(), r_mm * theta_rad.cos()]
}

/// Part frame to polar (r, theta), theta in (-pi, pi].
pub fn xy_to_polar(p: [f64; 2]) -> (f64, f64) {
    (p[0].hypot(p[1]), (-p[0]).atan2(p[1]))
}
