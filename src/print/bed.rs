//! Several parts on one bed: which plans can share a print, and a shelf packing of the
//! parts' bounding boxes that places them.

use super::{PlacedPart, Plan};

/// Space left between parts and around the block, in mm.
const GAP_MM: f64 = 5.0;

/// Whether two plans can print in one job: same printer, material and layer stack (a bed
/// runs one G-code program, one temperature and one layer height at a time).
pub(crate) fn same_print_settings(a: &Plan, b: &Plan) -> bool {
    a.printer == b.printer
        && a.material == b.material
        && a.passive_layer_mm == b.passive_layer_mm
        && a.active_layer_mm == b.active_layer_mm
        && a.active_layers == b.active_layers
}

/// Shelf packing of the parts' bounding boxes on the bed, [`GAP_MM`] apart, centred as a
/// block. None when they do not fit.
pub(crate) fn layout(parts: &[PlacedPart], plan: &Plan) -> Option<Vec<PlacedPart>> {
    let gap = GAP_MM;
    let (bx, by) = (plan.printer.bed_x_mm, plan.printer.bed_y_mm);
    let mut placed = Vec::new();
    let (mut x, mut y, mut row_h, mut width_used) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for p in parts {
        let b = bbox(p);
        let (w, h) = (b[2] - b[0], b[3] - b[1]);
        if x > 0.0 && x + w > bx - 2.0 * gap {
            x = 0.0;
            y += row_h + gap;
            row_h = 0.0;
        }
        if x + w > bx - 2.0 * gap || y + h > by - 2.0 * gap {
            return None;
        }
        placed.push((p.clone(), [x - b[0], y - b[1]]));
        width_used = width_used.max(x + w);
        x += w + gap;
        row_h = row_h.max(h);
    }
    let (ox, oy) = ((bx - width_used) / 2.0, (by - (y + row_h)) / 2.0);
    Some(
        placed
            .into_iter()
            .map(|(mut p, o)| {
                p.offset_mm = crate::geom::Point::new(o[0] + ox, o[1] + oy);
                p
            })
            .collect(),
    )
}

/// Bounding box of a part in its own frame: [xmin, ymin, xmax, ymax].
fn bbox(p: &PlacedPart) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for q in p
        .layers
        .iter()
        .flat_map(|l| &l.strokes)
        .flat_map(|s| &s.points)
    {
        b[0] = b[0].min(q.x_mm);
        b[1] = b[1].min(q.y_mm);
        b[2] = b[2].max(q.x_mm);
        b[3] = b[3].max(q.y_mm);
    }
    b
}
