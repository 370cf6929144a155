//! The ribbon's cut path on the cured bilayer (second job), kerf-compensated (see
//! [`super::kerf`]): two circles for a closed ring (inner first, so the part is still held
//! while its inside is cut), or one closed outline of two arcs and two end lines for an arc
//! of opening theta0 centred on the plan's mid angle.

use super::geom::{Arc, Circle, Edge, Line, Point, Shape};
use super::kerf::{end_angle_rad, offset_radius_mm};
use super::plan::Plan;
use crate::spec::Span;

/// The ribbon's cut shapes, in cutting order.
pub fn ribbon(plan: &Plan) -> Vec<Shape> {
    let k = plan.laser.kerf_mm;
    let centre = Point::new(0.0, 0.0);
    let r_in = offset_radius_mm(plan.ribbon.inner_radius_mm(), k, false);
    let r_out = offset_radius_mm(plan.ribbon.outer_radius_mm(), k, true);
    match plan.ribbon.span {
        Span::Closed => vec![
            Shape::Circle(Circle {
                centre,
                radius_mm: r_in,
            }),
            Shape::Circle(Circle {
                centre,
                radius_mm: r_out,
            }),
        ],
        Span::Arc { opening_rad } => {
            let lo = plan.mid_angle_rad - 0.5 * opening_rad;
            let hi = plan.mid_angle_rad + 0.5 * opening_rad;
            let arc = |r: f64| Arc {
                centre,
                radius_mm: r,
                start_rad: end_angle_rad(lo, r, k, -1.0),
                end_rad: end_angle_rad(hi, r, k, 1.0),
            };
            let inner = arc(r_in);
            let outer = arc(r_out);
            vec![Shape::Outline(vec![
                Edge::Arc {
                    arc: inner,
                    reversed: false,
                },
                Edge::Line(Line {
                    from: inner.end(),
                    to: outer.end(),
                }),
                Edge::Arc {
                    arc: outer,
                    reversed: true,
                },
                Edge::Line(Line {
                    from: outer.start(),
                    to: inner.start(),
                }),
            ])]
        }
    }
}
