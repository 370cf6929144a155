//! DXF R12 (AC1009), written directly as group-code text so that every byte is ours to
//! check: only LINE, ARC and CIRCLE entities, one layer per operation (`CUT` ACI 1,
//! `SCORE` ACI 5) with BYLAYER entity colours, the drawing placed in the positive quadrant
//! (the sheet's centre at (size/2, size/2), y up).
//!
//! R12 has no units variable (`$INSUNITS` and `$MEASUREMENT` came with R2000 / R14); the
//! coordinates are millimetres, which is what laser software assumes for unitless DXF and
//! what `$LIMMAX` / `$EXTMAX` (the sheet size in mm) state.

use super::geom::{Drawing, Edge, Operation, Point, Shape};
use super::num;

struct Writer {
    out: String,
}

impl Writer {
    fn pair(&mut self, code: i32, value: &str) {
        self.out.push_str(&format!("{code:>3}\r\n{value}\r\n"));
    }
    fn real(&mut self, code: i32, v: f64) {
        self.pair(code, &num(v));
    }
    fn int(&mut self, code: i32, v: i32) {
        self.pair(code, &v.to_string());
    }
    fn point(&mut self, code: i32, p: Point) {
        self.real(code, p.x_mm);
        self.real(code + 10, p.y_mm);
        self.real(code + 20, 0.0);
    }
    fn entity(&mut self, kind: &str, op: Operation) {
        self.pair(0, kind);
        self.pair(8, op.layer());
        // BYLAYER.
        self.int(62, 256);
    }
    fn line(&mut self, op: Operation, a: Point, b: Point) {
        self.entity("LINE", op);
        self.point(10, a);
        self.point(11, b);
    }
}

fn deg(a_rad: f64) -> f64 {
    a_rad.to_degrees().rem_euclid(360.0)
}

/// Render one drawing as DXF R12 text.
pub fn render(drawing: &Drawing) -> String {
    let s = drawing.size_mm;
    let shift = |p: Point| Point::new(p.x_mm + 0.5 * s, p.y_mm + 0.5 * s);
    let mut w = Writer { out: String::new() };

    w.pair(0, "SECTION");
    w.pair(2, "HEADER");
    w.pair(9, "$ACADVER");
    w.pair(1, "AC1009");
    w.pair(9, "$INSBASE");
    w.point(10, Point::new(0.0, 0.0));
    w.pair(9, "$EXTMIN");
    w.point(10, Point::new(0.0, 0.0));
    w.pair(9, "$EXTMAX");
    w.point(10, Point::new(s, s));
    w.pair(9, "$LIMMIN");
    w.real(10, 0.0);
    w.real(20, 0.0);
    w.pair(9, "$LIMMAX");
    w.real(10, s);
    w.real(20, s);
    // Decimal linear units.
    w.pair(9, "$LUNITS");
    w.int(70, 2);
    w.pair(0, "ENDSEC");

    w.pair(0, "SECTION");
    w.pair(2, "TABLES");
    w.pair(0, "TABLE");
    w.pair(2, "LTYPE");
    w.int(70, 1);
    w.pair(0, "LTYPE");
    w.pair(2, "CONTINUOUS");
    w.int(70, 0);
    w.pair(3, "Solid line");
    w.int(72, 65);
    w.int(73, 0);
    w.real(40, 0.0);
    w.pair(0, "ENDTAB");
    w.pair(0, "TABLE");
    w.pair(2, "LAYER");
    w.int(70, 3);
    for (name, aci) in [
        ("0", 7),
        (Operation::Cut.layer(), Operation::Cut.aci()),
        (Operation::Score.layer(), Operation::Score.aci()),
    ] {
        w.pair(0, "LAYER");
        w.pair(2, name);
        w.int(70, 0);
        w.int(62, aci);
        w.pair(6, "CONTINUOUS");
    }
    w.pair(0, "ENDTAB");
    w.pair(0, "ENDSEC");

    w.pair(0, "SECTION");
    w.pair(2, "BLOCKS");
    w.pair(0, "ENDSEC");

    w.pair(0, "SECTION");
    w.pair(2, "ENTITIES");
    for g in &drawing.groups {
        let op = g.operation;
        for shape in &g.shapes {
            match shape {
                Shape::Line(l) => w.line(op, shift(l.from), shift(l.to)),
                Shape::Circle(c) => {
                    w.entity("CIRCLE", op);
                    w.point(10, shift(c.centre));
                    w.real(40, c.radius_mm);
                }
                Shape::Outline(edges) => {
                    for e in edges {
                        match e {
                            Edge::Line(l) => w.line(op, shift(l.from), shift(l.to)),
                            Edge::Arc { arc, .. } => {
                                w.entity("ARC", op);
                                w.point(10, shift(arc.centre));
                                w.real(40, arc.radius_mm);
                                w.real(50, deg(arc.start_rad));
                                w.real(51, deg(arc.end_rad));
                            }
                        }
                    }
                }
            }
        }
    }
    w.pair(0, "ENDSEC");
    w.pair(0, "EOF");
    w.out
}
