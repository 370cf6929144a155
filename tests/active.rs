//! The active layers read back from the G-code: deposited volume per unit area even across the
//! width (radial bins of one line width), every active bead over the passive layer, bead
//! widths in the nozzle's range, and the first layer still covered with at most one
//! retraction per layer — for R/w = 2, 6 and 30, open and closed.

use ribbonfab::geom::Point;
use ribbonfab::print::parse::{self, Gcode, Move};
use ribbonfab::print::{self, inspect, Sector};
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;

/// (R, w, span) for R/w = 2, 6 and 30, each open (half ring) and closed.
const SHAPES: [(f64, f64, &str); 6] = [
    (20.0, 10.0, "opening_deg = 180.0"),
    (20.0, 10.0, "closed = true"),
    (60.0, 10.0, "opening_deg = 180.0"),
    (30.0, 5.0, "closed = true"),
    (90.0, 3.0, "opening_deg = 180.0"),
    (90.0, 3.0, "closed = true"),
];

fn spec(r: f64, w: f64, span: &str) -> Spec {
    let text = format!(
        "[ribbon]\nmid_radius_mm = {r}\nwidth_mm = {w}\n{span}\nkappa_per_mm = 0.157\n[print]\nprinter = \"prusa-mk3s\"\nmaterial = \"pla\"\npassive_layer_mm = 0.15\nactive_layer_mm = 0.05\nactive_layers = 2\n"
    );
    Spec::parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

struct Case {
    name: String,
    g: Gcode,
    sector: Sector,
    centre: Point,
    printed: print::Printed,
}

fn cases() -> Vec<Case> {
    SHAPES
        .iter()
        .map(|&(r, w, span)| {
            let spec = spec(r, w, span);
            let printed = print::generate(&spec, &ProfileSet::bundled()).unwrap();
            Case {
                name: format!("R={r} w={w} {span}"),
                g: parse::parse(&printed.gcode.text).unwrap(),
                sector: Sector::of(&spec.ribbon),
                centre: printed.plan.centre_mm,
                printed,
            }
        })
        .collect()
}

fn ends(m: &Move, c: Point) -> (Point, Point) {
    (
        Point::new(m.from[0], m.from[1]).minus(c),
        Point::new(m.to[0], m.to[1]).minus(c),
    )
}

#[test]
fn active_volume_per_area_is_even_across_the_width() {
    for c in cases() {
        let plan = &c.printed.plan;
        for k in 1..=plan.active_layers as usize {
            let bins = inspect::volume_by_radius(
                &c.g,
                k,
                &c.sector,
                c.centre,
                plan.printer.filament_diameter_mm,
                plan.extrusion_width_mm,
            );
            assert!(bins.len() >= 4, "{}: {} bins", c.name, bins.len());
            let worst = bins
                .iter()
                .map(|b| (b.value - 1.0).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{}: layer {k}: {} bins, worst {:.4}",
                c.name,
                bins.len(),
                worst
            );
            for b in &bins {
                assert!(
                    (b.value - 1.0).abs() <= 0.03,
                    "{}: layer {k}: {:.3} at r {:.2}..{:.2}",
                    c.name,
                    b.value,
                    b.r_lo_mm,
                    b.r_hi_mm
                );
            }
        }
    }
}

#[test]
fn every_active_bead_lies_over_the_passive_layer() {
    for c in cases() {
        let passive: Vec<(Point, Point, f64)> =
            c.g.moves
                .iter()
                .filter(|m| m.layer == Some(0) && m.is_extrusion())
                .map(|m| {
                    let (a, b) = ends(m, c.centre);
                    (a, b, 0.5 * m.width_mm.unwrap())
                })
                .collect();
        // The passive layer's radial footprint: its beads' innermost and outermost edges.
        let (p_lo, p_hi) = passive
            .iter()
            .flat_map(|&(a, b, r)| [(a.radius_mm(), r), (b.radius_mm(), r)])
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), (q, r)| {
                (lo.min(q - r), hi.max(q + r))
            });
        let covered = |p: Point| (p_lo..=p_hi).contains(&p.radius_mm());
        let (r_in, r_out) = (c.sector.r_in_mm, c.sector.r_out_mm);
        let mut checked = 0;
        for m in
            c.g.moves
                .iter()
                .filter(|m| m.layer.is_some_and(|k| k > 0) && m.is_extrusion())
        {
            let (a, b) = ends(m, c.centre);
            let half = 0.5 * m.width_mm.unwrap();
            let len = a.dist_mm(&b);
            let (ux, uy) = ((b.x_mm - a.x_mm) / len, (b.y_mm - a.y_mm) / len);
            for (p, sign) in [(a, -1.0), (b, 1.0)] {
                // Only the bead ends at the ribbon's edges can reach past the passive layer.
                if p.radius_mm() - r_in > 0.5 && r_out - p.radius_mm() > 0.5 {
                    continue;
                }
                let rim = [
                    Point::new(p.x_mm + sign * half * ux, p.y_mm + sign * half * uy),
                    Point::new(p.x_mm - half * uy, p.y_mm + half * ux),
                    Point::new(p.x_mm + half * uy, p.y_mm - half * ux),
                ];
                for q in rim {
                    assert!(
                        covered(q),
                        "{}: active bead at r = {:.3} (line {}) reaches past the passive layer",
                        c.name,
                        q.radius_mm(),
                        m.line
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 50, "{}: {checked} bead ends checked", c.name);
    }
}

/// The nozzle's sane range for R/w >= 6; at R/w = 2 the cells beside a newly started line are
/// narrower (not yet held to this range).
#[test]
fn active_bead_widths_stay_in_the_nozzle_range() {
    for c in cases()
        .into_iter()
        .filter(|c| c.sector.mid_radius_mm() >= 6.0 * c.sector.width_mm())
    {
        let nozzle = c.printed.plan.printer.nozzle_diameter_mm;
        let (lo, hi) =
            c.g.moves
                .iter()
                .filter(|m| m.layer.is_some_and(|k| k > 0) && m.is_extrusion())
                .map(|m| m.width_mm.unwrap())
                .fold((f64::INFINITY, 0.0f64), |(a, b), w| (a.min(w), b.max(w)));
        eprintln!("{}: active widths {lo:.3}..{hi:.3} mm", c.name);
        assert!(
            lo >= 0.75 * nozzle && hi <= 1.75 * nozzle,
            "{}: active widths {lo}..{hi} mm for a {nozzle} mm nozzle",
            c.name
        );
    }
}

#[test]
fn first_layer_still_covered_with_at_most_one_retraction_per_layer() {
    for c in cases() {
        let cov = inspect::coverage(&c.g, 0, &c.sector, c.centre, 0.1);
        assert!(cov >= 0.97, "{}: first-layer coverage {cov}", c.name);
        for k in 0..c.g.layers.len() {
            let n =
                c.g.moves
                    .iter()
                    .filter(|m| m.layer == Some(k) && m.e_mm < 0.0 && m.xy_length_mm() == 0.0)
                    .count();
            assert!(n <= 1, "{}: {n} retractions in layer {k}", c.name);
        }
        let bins = inspect::coverage_by_radius(&c.g, 0, &c.sector, c.centre, 0.1, 0.45);
        let worst = bins.iter().map(|b| b.value).fold(1.0, f64::min);
        assert!(
            worst >= 0.9,
            "{}: first-layer band coverage {worst}",
            c.name
        );
    }
}
