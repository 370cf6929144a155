//! Drawing primitives in millimetres, in the sheet's own frame: origin at the frame centre,
//! x to the right, y up (the DXF convention; the SVG writer mirrors y). Points and angles
//! follow [`crate::geom`]: radians, counter-clockwise from +x.

pub use crate::geom::Point;

/// A straight segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Where the beam starts.
    pub from: Point,
    /// Where it stops.
    pub to: Point,
}

/// A circular arc swept counter-clockwise from `start_rad` to `end_rad`
/// (`end_rad > start_rad`, sweep below 2 pi).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    /// Centre of the circle.
    pub centre: Point,
    /// Its radius.
    pub radius_mm: f64,
    /// Angle of the counter-clockwise sweep's first end.
    pub start_rad: f64,
    /// Angle of its last end.
    pub end_rad: f64,
}

impl Arc {
    /// The point at `start_rad`.
    pub fn start(&self) -> Point {
        self.centre
            .plus(Point::polar(self.radius_mm, self.start_rad))
    }
    /// The point at `end_rad`.
    pub fn end(&self) -> Point {
        self.centre.plus(Point::polar(self.radius_mm, self.end_rad))
    }
    /// Angle swept.
    pub(crate) fn sweep_rad(&self) -> f64 {
        self.end_rad - self.start_rad
    }
}

/// A full circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Its centre.
    pub centre: Point,
    /// Its radius.
    pub radius_mm: f64,
}

/// One element of a closed outline, traversed in order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Edge {
    /// A straight edge.
    Line(Line),
    /// An arc, traversed counter-clockwise (`reversed = false`) or clockwise.
    Arc {
        /// The arc as drawn counter-clockwise.
        arc: Arc,
        /// Traversed from its end back to its start.
        reversed: bool,
    },
}

impl Edge {
    /// Where the traversal starts.
    pub fn start(&self) -> Point {
        match self {
            Edge::Line(l) => l.from,
            Edge::Arc { arc, reversed } => {
                if *reversed {
                    arc.end()
                } else {
                    arc.start()
                }
            }
        }
    }
    /// Where it ends.
    pub fn end(&self) -> Point {
        match self {
            Edge::Line(l) => l.to,
            Edge::Arc { arc, reversed } => {
                if *reversed {
                    arc.start()
                } else {
                    arc.end()
                }
            }
        }
    }
}

/// What the laser draws.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// An open cut or score.
    Line(Line),
    /// A full circle.
    Circle(Circle),
    /// A closed chain of edges; each edge ends where the next starts.
    Outline(Vec<Edge>),
}

/// A laser operation; each gets its own SVG group, colour and DXF layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Operation {
    /// Marks scored on the surface (registration), done first so the sheet has not moved.
    Score,
    /// Through cuts.
    Cut,
}

impl Operation {
    /// DXF layer name.
    pub fn layer(&self) -> &'static str {
        match self {
            Operation::Score => "SCORE",
            Operation::Cut => "CUT",
        }
    }
    /// AutoCAD colour index of the layer: 1 red for cuts, 5 blue for scores.
    pub(crate) fn aci(&self) -> i32 {
        match self {
            Operation::Score => 5,
            Operation::Cut => 1,
        }
    }
    /// SVG group id.
    pub fn id(&self) -> &'static str {
        match self {
            Operation::Score => "score",
            Operation::Cut => "cut",
        }
    }
}

/// The shapes of one operation, in the order the laser should run them.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// What the laser does to these shapes.
    pub operation: Operation,
    /// The shapes, in order.
    pub shapes: Vec<Shape>,
}

/// One cutting job: a square sheet of side `size_mm` whose centre is the frame centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// Side of the square sheet.
    pub size_mm: f64,
    /// Operations, in the order the laser runs them.
    pub groups: Vec<Group>,
}
