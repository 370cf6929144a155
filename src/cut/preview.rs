//! A preview of each laser job for people: the same geometry as the cutting file, drawn with
//! lines a browser or an image viewer shows (a laser's hairline renders as nothing at screen
//! scale), the registration marks named, and a title block saying which job, material,
//! sheet and pre-stretch it is and which side faces up. The cutting files stay hairline; a
//! preview is never sent to the laser, so it says so.

use super::geom::{Drawing, Operation, Point};
use super::marks::{CROSS_ARM_MM, FLAG_FOOT_MM, FLAG_INSET_MM};
use super::num;
use super::plan::Plan;
use super::svg as laser_svg;
use svg::node::element::{Group, Line, Rectangle, Text};
use svg::Document;

/// Which of the two jobs a preview shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Job {
    /// The radial slits in the active sheet, before it is stretched.
    Strips,
    /// The ribbon cut out of the cured bilayer.
    Ribbon,
}

impl Job {
    /// What the job is, in the order of the route.
    fn title(self) -> &'static str {
        match self {
            Job::Strips => {
                "job 1 of 2: strips (cut the active sheet, then stretch it on the frame)"
            }
            Job::Ribbon => "job 2 of 2: ribbon (cut out of the cured bilayer, still on the frame)",
        }
    }

    /// Which side faces the laser, and how to tell from the marks.
    fn side(self) -> &'static str {
        match self {
            Job::Strips => "side up: the active latex sheet as it lies on the bed",
            Job::Ribbon => "side up: the passive sheet (glued on after stretching) faces the laser",
        }
    }
}

/// Height of the title block under the sheet, in sheet widths.
const TITLE_BLOCK: f64 = 0.17;

/// The preview SVG of `drawing`, a job of `plan` named `name` (the spec's name).
pub fn render(drawing: &Drawing, plan: &Plan, job: Job, name: &str) -> String {
    let s = drawing.size_mm;
    let h = s * (1.0 + TITLE_BLOCK);
    // Lines and text scale with the sheet so a 100 mm and a 600 mm sheet read alike.
    let line_w = s / 400.0;
    let font = s / 70.0;
    let mut doc = Document::new()
        .set("width", format!("{}mm", num(s)))
        .set("height", format!("{}mm", num(h)))
        .set("viewBox", format!("0 0 {} {}", num(s), num(h)))
        .add(
            Rectangle::new()
                .set("width", num(s))
                .set("height", num(h))
                .set("fill", "white"),
        )
        .add(
            Rectangle::new()
                .set("width", num(s))
                .set("height", num(s))
                .set("fill", "none")
                .set("stroke", "#888888")
                .set("stroke-width", num(line_w)),
        );
    for g in &drawing.groups {
        let (c, w) = match g.operation {
            Operation::Cut => (plan.laser.cut_colour.as_str(), 1.5 * line_w),
            Operation::Score => (plan.laser.score_colour.as_str(), line_w),
        };
        doc = doc.add(
            laser_svg::group(g, s, c, &num(w)).set("id", format!("preview-{}", g.operation.id())),
        );
    }
    doc = doc.add(mark_labels(plan, s, font));
    doc = doc.add(title_block(plan, job, name, s, font));
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{doc}\n")
}

/// A text element at sheet coordinates `p` (y up, origin at the frame centre).
fn text_at(p: Point, size_mm: f64, font: f64, anchor: &str, words: &str) -> Text {
    let (x, y) = laser_svg::to_svg(p, size_mm);
    Text::new(words)
        .set("x", x)
        .set("y", y)
        .set("font-family", "sans-serif")
        .set("font-size", num(font))
        .set("text-anchor", anchor)
        .set("fill", "#222222")
}

/// The three registration marks, named: the crosshair beside it, the flag and the frame
/// circle in the sheet's corners outside the frame (where nothing is cut), with leader lines.
fn mark_labels(plan: &Plan, s: f64, font: f64) -> Group {
    let arm = CROSS_ARM_MM.min(0.5 * plan.r_min_mm);
    let f = plan.frame_radius_mm;
    let corner = 0.5 * s - 0.5 * font;
    let flag_label = Point::new(corner, -corner + 0.4 * font);
    let frame_label = Point::new(corner, corner - 1.2 * font);
    let frame_at = Point::polar(f, 0.25 * std::f64::consts::PI);
    let leader = |from: Point, to: Point| {
        let (x1, y1) = laser_svg::to_svg(from, s);
        let (x2, y2) = laser_svg::to_svg(to, s);
        Line::new()
            .set("x1", x1)
            .set("y1", y1)
            .set("x2", x2)
            .set("y2", y2)
            .set("stroke", "#888888")
            .set("stroke-width", num(0.08 * font))
    };
    Group::new()
        .set("id", "preview-mark-names")
        .add(text_at(
            Point::new(arm + 0.3 * font, arm + 0.3 * font),
            s,
            font,
            "start",
            "centre crosshair",
        ))
        .add(leader(
            Point::new(f - FLAG_INSET_MM, -0.3 * font),
            Point::new(flag_label.x_mm - 2.0 * font, flag_label.y_mm + 3.2 * font),
        ))
        .add(flag_words(flag_label, s, font))
        .add(leader(
            frame_at,
            Point::new(frame_label.x_mm - 2.0 * font, frame_label.y_mm - 0.3 * font),
        ))
        .add(text_at(
            frame_label,
            s,
            font,
            "end",
            &format!("frame circle, r = {} mm", num(f)),
        ))
}

/// The flag's name in short lines stacked up from `at` (the sheet's corner outside the frame
/// circle is narrow).
fn flag_words(at: Point, s: f64, font: f64) -> Group {
    let lines = [
        "theta = 0 flag:".to_string(),
        format!("its {FLAG_FOOT_MM} mm foot points"),
        "counter-clockwise when".to_string(),
        "the sheet is right way up".to_string(),
    ];
    let mut g = Group::new();
    for (k, line) in lines.iter().rev().enumerate() {
        let p = Point::new(at.x_mm, at.y_mm + 1.2 * font * k as f64);
        g = g.add(text_at(p, s, font, "end", line));
    }
    g
}

/// The lines of the title block: which job, material, sheet, pre-stretch, side up, legend.
pub fn title_lines(plan: &Plan, job: Job, name: &str) -> Vec<String> {
    vec![
        format!("ribbonfab: {name}, {}", job.title()),
        format!(
            "material: {} {} mm (active) / {} {} mm (passive); laser profile {}",
            plan.active.name,
            num(plan.bilayer.first.thickness_mm),
            plan.passive.name,
            num(plan.bilayer.second.thickness_mm),
            plan.laser.name
        ),
        format!(
            "sheet {} x {} mm; pre-stretch delta = {:.3} mm radially at the frame (eps0 = {:.4}); slits r = {} .. {} mm",
            num(plan.sheet_size_mm),
            num(plan.sheet_size_mm),
            plan.displacement_mm(),
            plan.eps0(),
            num(plan.r_min_mm),
            num(plan.r_max_mm)
        ),
        job.side().to_string(),
        "A preview for people: send the job's own .svg or .dxf (hairline) to the laser.".into(),
    ]
}

/// The legend: a swatch of each operation's colour and what it does.
fn legend(plan: &Plan, s: f64, font: f64, y: f64) -> Group {
    let mut g = Group::new().set("id", "preview-legend");
    let items = [
        (plan.laser.cut_colour.as_str(), "cut through"),
        (
            plan.laser.score_colour.as_str(),
            "scored (registration marks)",
        ),
    ];
    for (i, (colour, words)) in items.iter().enumerate() {
        let x = font + i as f64 * 0.4 * s;
        g = g
            .add(
                Line::new()
                    .set("x1", num(x))
                    .set("y1", num(y - 0.35 * font))
                    .set("x2", num(x + 2.0 * font))
                    .set("y2", num(y - 0.35 * font))
                    .set("stroke", *colour)
                    .set("stroke-width", num(0.3 * font)),
            )
            .add(
                Text::new(*words)
                    .set("x", num(x + 2.5 * font))
                    .set("y", num(y))
                    .set("font-family", "sans-serif")
                    .set("font-size", num(font))
                    .set("fill", "#222222"),
            );
    }
    g
}

fn title_block(plan: &Plan, job: Job, name: &str, s: f64, font: f64) -> Group {
    let mut g = Group::new().set("id", "preview-title");
    let lines = title_lines(plan, job, name);
    let y_legend = s + (1.6 + 1.5 * lines.len() as f64) * font;
    g = g.add(legend(plan, s, font, y_legend));
    for (i, line) in lines.iter().enumerate() {
        let y = s + (1.6 + 1.5 * i as f64) * font;
        g = g.add(
            Text::new(line.as_str())
                .set("x", num(font))
                .set("y", num(y))
                .set("font-family", "sans-serif")
                .set("font-size", num(if i == 0 { 1.15 * font } else { font }))
                .set("fill", "#222222"),
        );
    }
    g
}
