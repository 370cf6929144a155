//! The radial slits of the active sheet (first job): one straight cut per slit angle, from
//! r_min to r_max, uncompensated (a slit is a line, the kerf is its width). Slits run in
//! angular order and alternate direction, so each travel move is one pitch long.

use super::geom::{Line, Point, Shape};
use super::plan::Plan;

/// The slits, in cutting order.
pub fn slits(plan: &Plan) -> Vec<Shape> {
    plan.slit_angles_rad()
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            let inner = Point::polar(plan.r_min_mm, a);
            let outer = Point::polar(plan.r_max_mm, a);
            let (from, to) = if i % 2 == 0 {
                (inner, outer)
            } else {
                (outer, inner)
            };
            Shape::Line(Line { from, to })
        })
        .collect()
}
