//! Calibration coupons: straight bilayer strips printed like a ribbon (a Hilbert-filled
//! passive layer, then active lines, here along the strip), so that each curls into an arc
//! whose radius measures Timoshenko's curvature for its layer count (Materials and Methods,
//! "Shape memory 3D-printed PLA"). Coupon k carries k square teeth on its upper long edge,
//! part of the passive layer's outline, so it can be told apart after the bath.
//!
//! All coupons form one [`PlacedPart`] in the bed frame (offset 0): a coupon with fewer
//! active layers than the tallest simply has no strokes in the layers above its own, so the
//! ribbon's emitter ([`super::gcode::emit`]) writes the bed unchanged.

use super::hilbert::gilbert;
use super::path::{Layer, PlacedPart, Role, Stroke};
use super::plan::Plan;
use crate::geom::Point;

/// Columns of one tooth (cells along the strip); even, so the curve ends on its bottom row.
const TOOTH_COLS: usize = 4;
/// Rows of one tooth (cells across the strip).
const TOOTH_ROWS: usize = 3;
/// Cells between two teeth.
const TOOTH_GAP_COLS: usize = 3;

/// Passive-grid columns that `k` teeth and the gaps between them take along the strip.
pub fn teeth_cols(k: u32) -> usize {
    let k = k as usize;
    k * TOOTH_COLS + k.saturating_sub(1) * TOOTH_GAP_COLS
}

/// One strip on the bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupon {
    /// 1-based number; also the number of teeth it carries.
    pub id: u32,
    /// Active layers printed over its passive layer.
    pub active_layers: u32,
    /// Lower-left corner of the strip's body, bed frame.
    pub origin_mm: Point,
    /// Body length (along x, the direction of the active lines).
    pub length_mm: f64,
    /// Body width (along y).
    pub width_mm: f64,
}

/// The passive layer's grid over one coupon: cell sizes along and across the strip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Cells along the strip (even).
    pub cols: usize,
    /// Cells across the strip.
    pub rows: usize,
    /// Cell length along x.
    pub sx_mm: f64,
    /// Cell width along y.
    pub sy_mm: f64,
}

impl Coupon {
    /// The passive layer's grid for nominal flow spacing `spacing_mm`.
    pub fn grid(&self, spacing_mm: f64) -> Grid {
        let cols = 2 * ((0.5 * self.length_mm / spacing_mm).round().max(1.0) as usize);
        let rows = ((self.width_mm / spacing_mm).round() as usize).max(1);
        Grid {
            cols,
            rows,
            sx_mm: self.length_mm / cols as f64,
            sy_mm: self.width_mm / rows as f64,
        }
    }

    /// The teeth as rectangles `[x0, y0, x1, y1]` (bed frame), on the upper long edge and
    /// centred along it; they share the body's cell columns.
    pub fn teeth_mm(&self, spacing_mm: f64) -> Vec<[f64; 4]> {
        let g = self.grid(spacing_mm);
        let k = self.id as usize;
        let span = teeth_cols(self.id);
        let first = g.cols.saturating_sub(span) / 2;
        let y0 = self.origin_mm.y_mm + self.width_mm;
        (0..k)
            .map(|t| {
                let c = first + t * (TOOTH_COLS + TOOTH_GAP_COLS);
                let x0 = self.origin_mm.x_mm + c as f64 * g.sx_mm;
                [
                    x0,
                    y0,
                    x0 + TOOTH_COLS as f64 * g.sx_mm,
                    y0 + TOOTH_ROWS as f64 * g.sy_mm,
                ]
            })
            .collect()
    }

    /// Area of the passive layer: body and teeth.
    pub fn passive_area_mm2(&self, spacing_mm: f64) -> f64 {
        let teeth: f64 = self
            .teeth_mm(spacing_mm)
            .iter()
            .map(|t| (t[2] - t[0]) * (t[3] - t[1]))
            .sum();
        self.length_mm * self.width_mm + teeth
    }

    /// The rectangle `[x0, y0, x1, y1]` the active lines' centre lines span: the full width,
    /// and the length less `inset_mm` plus half a bead at each end, so that each bead's
    /// rounded end stops `inset_mm` inside the strip's end (as on a ribbon).
    pub fn active_rect_mm(&self, inset_mm: f64, bead_width_mm: f64) -> [f64; 4] {
        let e = (inset_mm + 0.5 * bead_width_mm).min(0.25 * self.length_mm);
        let o = self.origin_mm;
        [
            o.x_mm + e,
            o.y_mm,
            o.x_mm + self.length_mm - e,
            o.y_mm + self.width_mm,
        ]
    }
}

/// A Hilbert curve over a `cols x rows` block of cells `sx x sy` whose lower-left corner is
/// `corner`: one stroke through the cell centres, each step's spacing the cell size across
/// it, and both ends pushed out half a cell to the block's edge so the bead lays the whole
/// block's area x h (Slic3r's flow model).
fn block_stroke(corner: Point, cols: usize, rows: usize, sx: f64, sy: f64) -> Stroke {
    let cells = gilbert(cols, rows);
    let at = |(i, j): (i64, i64)| {
        Point::new(
            corner.x_mm + (i as f64 + 0.5) * sx,
            corner.y_mm + (j as f64 + 0.5) * sy,
        )
    };
    let mut points: Vec<Point> = cells.iter().map(|&c| at(c)).collect();
    let spacings_mm: Vec<f64> = cells
        .windows(2)
        .map(|w| if w[0].1 == w[1].1 { sy } else { sx })
        .collect();
    let n = points.len();
    if n >= 2 {
        // The curve enters and leaves at corner cells, so either end, continued along its
        // own step, runs straight out through the block's edge.
        let push = |p: Point, q: Point| {
            let (dx, dy) = (p.x_mm - q.x_mm, p.y_mm - q.y_mm);
            let l = dx.hypot(dy);
            let half = if dy.abs() < 1e-12 { 0.5 * sx } else { 0.5 * sy };
            Point::new(p.x_mm + dx / l * half, p.y_mm + dy / l * half)
        };
        points[0] = push(points[0], points[1]);
        points[n - 1] = push(points[n - 1], points[n - 2]);
    }
    Stroke {
        points,
        spacings_mm,
    }
}

/// One coupon's passive strokes: the body, then its teeth from right to left (the body's
/// curve ends at its lower right corner).
fn passive_strokes(c: &Coupon, spacing_mm: f64) -> Vec<Stroke> {
    let g = c.grid(spacing_mm);
    let mut out = vec![block_stroke(c.origin_mm, g.cols, g.rows, g.sx_mm, g.sy_mm)];
    for t in c.teeth_mm(spacing_mm).iter().rev() {
        let corner = Point::new(t[0], t[1]);
        out.push(block_stroke(
            corner, TOOTH_COLS, TOOTH_ROWS, g.sx_mm, g.sy_mm,
        ));
    }
    out
}

/// One coupon's active lines along x, pitched evenly across the width, alternating in
/// direction; the first starts at the end nearer `pen`.
fn active_strokes(rect: [f64; 4], spacing_mm: f64, pen: Point) -> Vec<Stroke> {
    let width = rect[3] - rect[1];
    let n = ((width / spacing_mm).round() as usize).max(1);
    let pitch = width / n as f64;
    let from_top = (pen.y_mm - rect[3]).abs() < (pen.y_mm - rect[1]).abs();
    let mut left_first = (pen.x_mm - rect[0]).abs() <= (pen.x_mm - rect[2]).abs();
    (0..n)
        .map(|k| {
            let j = if from_top { n - 1 - k } else { k };
            let y = rect[1] + (j as f64 + 0.5) * pitch;
            let (a, b) = if left_first {
                (rect[0], rect[2])
            } else {
                (rect[2], rect[0])
            };
            left_first = !left_first;
            Stroke {
                points: vec![Point::new(a, y), Point::new(b, y)],
                spacings_mm: vec![pitch],
            }
        })
        .collect()
}

/// Every coupon's layers, bed frame: the passive layer under all of them, then active layer
/// `k` over the coupons that have at least `k`.
pub fn coupon_layers(coupons: &[Coupon], plan: &Plan) -> Vec<Layer> {
    let h0 = plan.passive_layer_mm;
    let s0 = plan.spacing_mm(h0);
    let strokes: Vec<Stroke> = coupons
        .iter()
        .flat_map(|c| passive_strokes(c, s0))
        .collect();
    let mut pen = strokes.last().map_or(Point::new(0.0, 0.0), |s| s.last());
    let mut out = vec![Layer {
        z_mm: h0,
        height_mm: h0,
        role: Role::Passive,
        strokes,
    }];
    let ha = plan.active_layer_mm;
    let tallest = coupons.iter().map(|c| c.active_layers).max().unwrap_or(0);
    for k in 1..=tallest {
        let mut strokes = Vec::new();
        // Alternate the order of the coupons layer by layer: each layer starts where the
        // previous one ended.
        let mut order: Vec<&Coupon> = coupons.iter().filter(|c| c.active_layers >= k).collect();
        if let (Some(f), Some(l)) = (order.first(), order.last()) {
            if l.origin_mm.dist_mm(&pen) < f.origin_mm.dist_mm(&pen) {
                order.reverse();
            }
        }
        for c in order {
            let rect = c.active_rect_mm(plan.active_inset_mm, plan.extrusion_width_mm);
            let lines = active_strokes(rect, plan.spacing_mm(ha), pen);
            pen = lines.last().map_or(pen, |s| s.last());
            strokes.extend(lines);
        }
        out.push(Layer {
            z_mm: h0 + k as f64 * ha,
            height_mm: ha,
            role: Role::Active,
            strokes,
        });
    }
    out
}

/// The coupons as one part for [`super::gcode::emit`].
pub fn coupons_part(coupons: &[Coupon], plan: &Plan) -> PlacedPart {
    PlacedPart {
        name: "coupons".into(),
        offset_mm: Point::new(0.0, 0.0),
        layers: coupon_layers(coupons, plan),
        footprint: None,
    }
}
