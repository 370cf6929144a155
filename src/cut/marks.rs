//! Registration marks, scored on both sheets at the same place so the two jobs line up:
//! a centre crosshair, an L-shaped flag at theta = 0 (a radial tick with a foot pointing
//! counter-clockwise: a mirrored sheet shows the foot pointing the other way, a rotated one
//! shows the flag away from +x), and the frame circle. Inner marks first.

use super::geom::{Circle, Line, Point, Shape};
use super::plan::Plan;

/// Half-length of the crosshair's arms, at most.
pub(crate) const CROSS_ARM_MM: f64 = 5.0;
/// The flag's radial tick runs from `frame - FLAG_INSET_MM` to `frame - FLAG_GAP_MM`.
pub(crate) const FLAG_INSET_MM: f64 = 8.0;
pub(crate) const FLAG_GAP_MM: f64 = 2.0;
/// Length of the flag's counter-clockwise foot.
pub(crate) const FLAG_FOOT_MM: f64 = 3.0;

/// The marks, in cutting order.
pub fn registration(plan: &Plan) -> Vec<Shape> {
    let arm = CROSS_ARM_MM.min(0.5 * plan.r_min_mm);
    let f = plan.frame_radius_mm;
    let line = |a: (f64, f64), b: (f64, f64)| {
        Shape::Line(Line {
            from: Point::new(a.0, a.1),
            to: Point::new(b.0, b.1),
        })
    };
    vec![
        line((-arm, 0.0), (arm, 0.0)),
        line((0.0, -arm), (0.0, arm)),
        line((f - FLAG_INSET_MM, 0.0), (f - FLAG_GAP_MM, 0.0)),
        line((f - FLAG_INSET_MM, 0.0), (f - FLAG_INSET_MM, FLAG_FOOT_MM)),
        Shape::Circle(Circle {
            centre: Point::new(0.0, 0.0),
            radius_mm: f,
        }),
    ]
}
