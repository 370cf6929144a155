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

/// Every active bead, R/w = 2 included, within the printer's [min, max] extrusion width.
#[test]
fn active_bead_widths_stay_in_the_printers_range() {
    for c in cases() {
        let plan = &c.printed.plan;
        let (min, max) = (plan.min_extrusion_width_mm, plan.max_extrusion_width_mm);
        assert!(min < plan.extrusion_width_mm && plan.extrusion_width_mm < max);
        let (lo, hi) =
            c.g.moves
                .iter()
                .filter(|m| m.layer.is_some_and(|k| k > 0) && m.is_extrusion())
                .map(|m| m.width_mm.unwrap())
                .fold((f64::INFINITY, 0.0f64), |(a, b), w| (a.min(w), b.max(w)));
        eprintln!(
            "{}: active widths {lo:.3}..{hi:.3} mm in [{min}, {max}]",
            c.name
        );
        // ;WIDTH: is written to 3 decimals.
        assert!(
            lo >= min - 5e-4 && hi <= max + 5e-4,
            "{}: active widths {lo}..{hi} mm outside [{min}, {max}]",
            c.name
        );
        assert!(
            !c.printed
                .warnings
                .iter()
                .any(|w| w.contains("small for whole lines")),
            "{}: {:?}",
            c.name,
            c.printed.warnings
        );
    }
}

/// Past where one fan fits (R/w = 1: the gaps would grow threefold), added lines start only
/// where the gap they halve is twice the narrowest spacing, and the layer stays even.
#[test]
fn added_lines_never_start_narrower_than_the_minimum() {
    let spec = spec(10.0, 10.0, "opening_deg = 180.0");
    let printed = print::generate(&spec, &ProfileSet::bundled()).unwrap();
    let g = parse::parse(&printed.gcode.text).unwrap();
    let plan = &printed.plan;
    let sector = Sector::of(&spec.ribbon);
    let lo = g
        .moves
        .iter()
        .filter(|m| m.layer.is_some_and(|k| k > 0) && m.is_extrusion())
        .map(|m| m.width_mm.unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(lo >= plan.min_extrusion_width_mm - 5e-4, "narrowest {lo}");
    let bins = inspect::volume_by_radius(
        &g,
        1,
        &sector,
        plan.centre_mm,
        plan.printer.filament_diameter_mm,
        plan.extrusion_width_mm,
    );
    let worst = bins
        .iter()
        .map(|b| (b.value - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!("R/w=1: narrowest active bead {lo:.3} mm, worst bin {worst:.4}");
    assert!(worst <= 0.03, "worst bin {worst}");
}

/// `print --report` writes the coverage chart beside the G-code; it is well-formed SVG whose
/// legend gives each curve's extremes as inspect measures them on the written file, and whose
/// step curves sit at those values against the 1 +- 3% band drawn with them.
#[test]
fn the_coverage_report_draws_what_the_gcode_deposits() {
    let dir = crate::common::tempdir("coverage-report");
    let spec_path = crate::common::root().join("examples/pla-half-ring.toml");
    let gcode = dir.join("ring.gcode");
    let out = std::process::Command::new(crate::common::bin())
        .args(["print", "--report", "-o"])
        .arg(&gcode)
        .arg(&spec_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg_path = dir.join("ring.coverage.svg");
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");

    let (spec, _) = Spec::load(&spec_path).unwrap();
    let text = std::fs::read_to_string(&gcode).unwrap();
    let g = parse::parse(&text).unwrap();
    let printed = print::generate(&spec, &ProfileSet::bundled()).unwrap();
    assert_eq!(printed.gcode.text, text);
    let plan = &printed.plan;
    let sector = Sector::of(&spec.ribbon);
    let bin = plan.extrusion_width_mm;
    let mut want = vec![inspect::coverage_by_radius(
        &g,
        0,
        &sector,
        plan.centre_mm,
        0.1,
        bin,
    )];
    for k in 1..=plan.active_layers as usize {
        want.push(inspect::volume_by_radius(
            &g,
            k,
            &sector,
            plan.centre_mm,
            plan.printer.filament_diameter_mm,
            bin,
        ));
    }
    let extremes = |b: &[inspect::RadialBin]| {
        b.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(x.value), h.max(x.value))
            })
    };

    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect();
    // The band: its polygon's top and bottom edges are 1.03 and 0.97 in pixels.
    let band = doc
        .descendants()
        .find(|n| n.has_tag_name("polygon"))
        .expect("band");
    let ys: Vec<f64> = band
        .attribute("points")
        .unwrap()
        .split_whitespace()
        .map(|p| p.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    let (y_hi, y_lo) = (
        ys.iter().cloned().fold(f64::INFINITY, f64::min),
        ys.iter().cloned().fold(0.0, f64::max),
    );
    let value_at = |py: f64| 0.97 + 0.06 * (y_lo - py) / (y_lo - y_hi);
    let lines: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke-width") == Some("1.6"))
        .collect();
    assert_eq!(lines.len(), want.len(), "one curve per layer");
    for (k, (line, bins)) in lines.iter().zip(&want).enumerate() {
        let (lo, hi) = extremes(bins);
        let label = if k == 0 {
            format!("first layer cover: {lo:.3} to {hi:.3}")
        } else {
            format!("layer {k} volume: {lo:.3} to {hi:.3}")
        };
        assert!(texts.contains(&label), "no legend `{label}` in {texts:?}");
        let py: Vec<f64> = line
            .attribute("points")
            .unwrap()
            .split_whitespace()
            .map(|p| p.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        assert_eq!(py.len(), 2 * bins.len(), "layer {k}: a step per bin");
        let drawn_lo = value_at(py.iter().cloned().fold(0.0, f64::max));
        let drawn_hi = value_at(py.iter().cloned().fold(f64::INFINITY, f64::min));
        assert!(
            (drawn_lo - lo).abs() < 2e-3 && (drawn_hi - hi).abs() < 2e-3,
            "layer {k}: drawn {drawn_lo}..{drawn_hi}, measured {lo}..{hi}"
        );
        if k > 0 {
            assert!(lo >= 0.97 && hi <= 1.03, "layer {k}: {lo}..{hi}");
        } else {
            assert!(lo >= 0.9, "first layer band coverage {lo}");
        }
    }
}
