//! The measuring sheet: an A4 SVG at 1:1 (1 user unit = 1 mm) with two families of
//! concentric half circles of labelled radii, a 100 mm scale bar to check that it printed at
//! full size, and the instructions. A coupon laid on its side over the arcs matches the arc
//! of its concave face's radius.

use crate::print::gcode::num;

/// Sheet size (A4 portrait).
pub const SHEET_MM: (f64, f64) = (210.0, 297.0);

/// Radii of the small family (mm).
pub const SMALL_RADII_MM: &[f64] = &[1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0];
/// Radii of the large family (mm).
pub const LARGE_RADII_MM: &[f64] = &[12.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 80.0];

/// Length of the scale bar.
pub const SCALE_BAR_MM: f64 = 100.0;

fn text(x: f64, y: f64, size: f64, s: &str) -> String {
    let esc = s
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!(
        "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"{}\">{esc}</text>\n",
        num(x, 2),
        num(y, 2),
        num(size, 2)
    )
}

/// Half circles (opening up) of `radii` about (cx, cy) (SVG frame, y down), each labelled at
/// its right end.
fn family(cx: f64, cy: f64, radii: &[f64]) -> String {
    let mut out = String::new();
    for (k, &r) in radii.iter().enumerate() {
        out.push_str(&format!(
            "<path d=\"M {} {} A {r} {r} 0 0 1 {} {}\" fill=\"none\" stroke=\"black\" stroke-width=\"0.2\"/>\n",
            num(cx - r, 3),
            num(cy, 3),
            num(cx + r, 3),
            num(cy, 3),
            r = num(r, 3),
        ));
        // Labels alternate above and below the base line so neighbours do not overlap.
        let dy = if k % 2 == 0 { 3.5 } else { 6.5 };
        out.push_str(&text(cx + r - 1.0, cy + dy, 2.2, &num(r, 1)));
    }
    out.push_str(&format!(
        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\" stroke-width=\"0.1\"/>\n",
        num(cx - radii.last().copied().unwrap_or(0.0), 3),
        num(cy, 3),
        num(cx + radii.last().copied().unwrap_or(0.0), 3),
        num(cy, 3)
    ));
    out
}

/// The scale bar: 100 mm with a tick every 10 mm.
fn scale_bar(x: f64, y: f64) -> String {
    let mut out = format!(
        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\" stroke-width=\"0.3\"/>\n",
        num(x, 3),
        num(y, 3),
        num(x + SCALE_BAR_MM, 3),
        num(y, 3)
    );
    for k in 0..=10 {
        let xi = x + k as f64 * SCALE_BAR_MM / 10.0;
        let h = if k % 5 == 0 { 4.0 } else { 2.0 };
        out.push_str(&format!(
            "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"black\" stroke-width=\"0.2\"/>\n",
            num(xi, 3),
            num(y, 3),
            num(y - h, 3)
        ));
    }
    out.push_str(&text(
        x,
        y + 5.0,
        3.0,
        "100 mm: measure this bar; if it is not 100 mm, print again at 100% (actual size)",
    ));
    out
}

/// The instructions, one line each.
pub fn instructions() -> Vec<&'static str> {
    vec![
        "ribbonfab calibration sheet (print at 100%, actual size)",
        "1. Print coupons.gcode; take the coupons off the bed flat, in order.",
        "2. Count the teeth on each coupon's edge: k teeth = coupon k (see measuring.csv).",
        "3. Actuate them in the bath as you would a ribbon (same water, temperature, time).",
        "4. Dry them flat on their side. Lay each coupon on its edge over the arcs and find",
        "   the arc that follows its concave (inner) face: write that radius in radius_mm.",
        "   A coupon between arcs: take the nearer, or measure chord_mm and sagitta_mm.",
        "5. If you can, lay a paper strip along the convex face from end to end and write",
        "   its length in length_after_mm (it separates the passive from the active strain).",
        "6. ribbonfab calibrate fit measuring.csv --material pla -o profiles/materials/my-pla.toml",
    ]
}

/// The sheet's SVG text.
pub fn render() -> String {
    let (w, h) = SHEET_MM;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}mm\" height=\"{h}mm\" viewBox=\"0 0 {w} {h}\">\n"
    );
    let mut y = 15.0;
    for (k, line) in instructions().iter().enumerate() {
        let size = if k == 0 { 4.5 } else { 3.2 };
        out.push_str(&text(15.0, y, size, line));
        y += if k == 0 { 7.0 } else { 5.0 };
    }
    out.push_str(&text(15.0, 85.0, 3.2, "radii in mm (concave face)"));
    out.push_str(&family(55.0, 110.0, SMALL_RADII_MM));
    out.push_str(&family(105.0, 215.0, LARGE_RADII_MM));
    out.push_str(&scale_bar(55.0, 265.0));
    out.push_str("</svg>\n");
    out
}
