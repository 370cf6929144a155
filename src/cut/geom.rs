//! Drawing primitives in millimetres, in the sheet's own frame: origin at the frame centre,
//! x to the right, y up (the DXF convention; the SVG writer mirrors y). Angles are radians,
//! counter-clockwise from +x.

/// A point in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub x_mm: f64,
    pub y_mm: f64,
}

impl Point {
    pub fn new(x_mm: f64, y_mm: f64) -> Self {
        Point { x_mm, y_mm }
    }

    /// The point at radius `r_mm` and angle `theta_rad`.
    pub fn polar(r_mm: f64, theta_rad: f64) -> Self {
        Point::new(r_mm * theta_rad.cos(), r_mm * theta_rad.sin())
    }

    pub fn radius_mm(&self) -> f64 {
        self.x_mm.hypot(self.y_mm)
    }

    pub fn dist_mm(&self, o: &Point) -> f64 {
        (self.x_mm - o.x_mm).hypot(self.y_mm - o.y_mm)
    }
}

/// A straight segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub from: Point,
    pub to: Point,
}

/// A circular arc swept counter-clockwise from `start_rad` to `end_rad`
/// (`end_rad > start_rad`, sweep below 2 pi).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    pub centre: Point,
    pub radius_mm: f64,
    pub start_rad: f64,
    pub end_rad: f64,
}

impl Arc {
    pub fn start(&self) -> Point {
        let p = Point::polar(self.radius_mm, self.start_rad);
        Point::new(self.centre.x_mm + p.x_mm, self.centre.y_mm + p.y_mm)
    }
    pub fn end(&self) -> Point {
        let p = Point::polar(self.radius_mm, self.end_rad);
        Point::new(self.centre.x_mm + p.x_mm, self.centre.y_mm + p.y_mm)
    }
    pub fn sweep_rad(&self) -> f64 {
        self.end_rad - self.start_rad
    }
}

/// A full circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub centre: Point,
    pub radius_mm: f64,
}

/// One element of a closed outline, traversed in order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Edge {
    Line(Line),
    /// An arc, traversed counter-clockwise (`reversed = false`) or clockwise.
    Arc {
        arc: Arc,
        reversed: bool,
    },
}

impl Edge {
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
    Line(Line),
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
    pub fn aci(&self) -> i32 {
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
    pub operation: Operation,
    pub shapes: Vec<Shape>,
}

/// One cutting job: a square sheet of side `size_mm` whose centre is the frame centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    pub size_mm: f64,
    pub groups: Vec<Group>,
}
