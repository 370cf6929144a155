//! SVG for laser software: `width`/`height` in mm with a `viewBox` of 1 unit = 1 mm, one
//! `<g>` per operation (score first, then cut), every element `fill="none"` with a hairline
//! stroke in the operation's colour. SVG's y axis points down, so y is mirrored about the
//! sheet's centre line: the SVG and the DXF show the same part the same way round.

use super::geom::{Drawing, Edge, Operation, Point, Shape};
use super::num;
use crate::profile::Laser;
use svg::node::element::{Circle, Group, Line, Path};
use svg::Document;

/// Sheet coordinates (y up, origin at the centre) to SVG user units (y down, origin at the
/// top-left corner).
pub(crate) fn to_svg(p: Point, size_mm: f64) -> (String, String) {
    (num(0.5 * size_mm + p.x_mm), num(0.5 * size_mm - p.y_mm))
}

fn colour(op: Operation, laser: &Laser) -> &str {
    match op {
        Operation::Cut => &laser.cut_colour,
        Operation::Score => &laser.score_colour,
    }
}

/// Path data of a closed outline. A counter-clockwise arc (y up) is drawn with SVG
/// sweep-flag 0 once y is mirrored.
fn outline_data(edges: &[Edge], size_mm: f64) -> String {
    let mut d = String::new();
    if let Some(first) = edges.first() {
        let (x, y) = to_svg(first.start(), size_mm);
        d.push_str(&format!("M {x} {y}"));
    }
    for e in edges {
        let (x, y) = to_svg(e.end(), size_mm);
        match e {
            Edge::Line(_) => d.push_str(&format!(" L {x} {y}")),
            Edge::Arc { arc, reversed } => {
                let r = num(arc.radius_mm);
                let large = u8::from(arc.sweep_rad() > std::f64::consts::PI);
                let sweep = u8::from(*reversed);
                d.push_str(&format!(" A {r} {r} 0 {large} {sweep} {x} {y}"));
            }
        }
    }
    d.push_str(" Z");
    d
}

/// Render one drawing.
pub fn render(drawing: &Drawing, laser: &Laser) -> String {
    let s = drawing.size_mm;
    let mut doc = Document::new()
        .set("width", format!("{}mm", num(s)))
        .set("height", format!("{}mm", num(s)))
        .set("viewBox", format!("0 0 {} {}", num(s), num(s)));
    let stroke_w = num(laser.hairline_mm);
    for g in &drawing.groups {
        let c = colour(g.operation, laser).to_string();
        doc = doc.add(group(g, s, &c, &stroke_w).set("id", g.operation.id()));
    }
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{doc}\n")
}

/// One operation's shapes as an SVG group, stroked in `c` at `stroke_w` (user units, mm).
pub(crate) fn group(g: &super::geom::Group, size_mm: f64, c: &str, stroke_w: &str) -> Group {
    let s = size_mm;
    let mut group = Group::new();
    for shape in &g.shapes {
        match shape {
            Shape::Line(l) => {
                let (x1, y1) = to_svg(l.from, s);
                let (x2, y2) = to_svg(l.to, s);
                group = group.add(
                    Line::new()
                        .set("x1", x1)
                        .set("y1", y1)
                        .set("x2", x2)
                        .set("y2", y2)
                        .set("fill", "none")
                        .set("stroke", c)
                        .set("stroke-width", stroke_w),
                );
            }
            Shape::Circle(ci) => {
                let (cx, cy) = to_svg(ci.centre, s);
                group = group.add(
                    Circle::new()
                        .set("cx", cx)
                        .set("cy", cy)
                        .set("r", num(ci.radius_mm))
                        .set("fill", "none")
                        .set("stroke", c)
                        .set("stroke-width", stroke_w),
                );
            }
            Shape::Outline(edges) => {
                group = group.add(
                    Path::new()
                        .set("d", outline_data(edges, s))
                        .set("fill", "none")
                        .set("stroke", c)
                        .set("stroke-width", stroke_w),
                );
            }
        }
    }
    group
}
