//! Every printer profile under `profiles/printers/` prints the same ribbon through the same
//! checks, read back from its G-code: the printer check lines it expects (before anything is
//! extruded), heaters set and waited for before the first extrusion, every move on its bed,
//! the layer heights, each layer's volume against area x height, the first-layer print area it
//! probes, its pressure or linear advance, and a retraction before the final lift.

use crate::common;
use ribbonfab::print::parse::{self, Gcode};
use ribbonfab::print::{self, inspect, Sector};
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;

/// The start lines each printer's firmware expects, as prefixes of whole lines.
fn expected_checks(profile: &str) -> Option<&'static [&'static str]> {
    Some(match profile {
        "prusa-mk3s" => &[
            "M862.3 P \"MK3S\"",
            "M862.1 P0.4",
            "M115 U3.14.1",
            "G28 W",
            "G80",
        ],
        "prusa-mk4s" => &[
            "M862.1 P0.4 A0 F0",
            "M862.3 P \"MK4S\"",
            "M862.5 P2",
            "M862.6 P\"Input shaper\"",
            "M115 U6.2.6+8948",
            "M555 X",
            "G28",
            "G29 P1",
            "G29 A",
        ],
        "prusa-mk4" => &[
            "M862.1 P0.4 A0 F0",
            "M862.3 P \"MK4\"",
            "M862.5 P2",
            "M862.6 P\"Input shaper\"",
            "M115 U6.2.6+8948",
            "M555 X",
            "G28",
            "G29 P1",
            "G29 A",
        ],
        "prusa-mini" => &[
            "M862.3 P \"MINI\"",
            "M862.1 P0.4 A0 F0",
            "M862.5 P2",
            "M862.6 P\"Input shaper\"",
            "M115 U6.2.6+8948",
            "G28",
            "G29",
        ],
        _ => return None,
    })
}

/// The profile names in `profiles/printers/`.
fn profiles() -> Vec<String> {
    let dir = common::root().join("profiles/printers");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            (p.extension()? == "toml").then(|| p.file_stem().unwrap().to_string_lossy().into())
        })
        .collect();
    names.sort();
    names
}

fn spec(printer: &str) -> Spec {
    let text = format!(
        "[ribbon]\nmid_radius_mm = 40.0\nwidth_mm = 8.0\nopening_deg = 180.0\nkappa_per_mm = 0.157\n[print]\nprinter = \"{printer}\"\nmaterial = \"pla\"\npassive_layer_mm = 0.15\nactive_layer_mm = 0.05\nactive_layers = 3\n"
    );
    Spec::parse(&text).unwrap()
}

/// A numeric argument of a G-code line.
fn arg(line: &str, letter: char) -> Option<f64> {
    let code = line.split(';').next()?;
    code.split_whitespace()
        .skip(1)
        .find_map(|w| w.strip_prefix(letter)?.parse().ok())
}

fn lines_before(text: &str, line: usize) -> Vec<&str> {
    text.lines().take(line - 1).collect()
}

fn check_heaters(name: &str, g: &Gcode, bed: f64, nozzle: f64) {
    let first = g.first_extrusion_line().unwrap();
    for (set, wait, t) in [("M140", "M190", bed), ("M104", "M109", nozzle)] {
        let before: Vec<_> = g.heaters.iter().filter(|h| h.line < first).collect();
        let last_wait = before
            .iter()
            .rev()
            .find(|h| h.code == wait)
            .unwrap_or_else(|| panic!("{name}: no {wait} before line {first}"));
        assert_eq!(
            last_wait.temp_c, t,
            "{name}: {wait} line {}",
            last_wait.line
        );
        assert!(
            before
                .iter()
                .any(|h| h.code == set && h.temp_c == t && h.line < last_wait.line),
            "{name}: no {set} S{t} before its wait"
        );
    }
}

fn check_on_bed(name: &str, g: &Gcode, pr: &ribbonfab::profile::Printer) {
    for m in &g.moves {
        let [x, y, z] = m.to;
        assert!(
            (0.0..=pr.bed_x_mm).contains(&x),
            "{name}: x {x} line {}",
            m.line
        );
        assert!(
            (pr.travel_min_y_mm..=pr.bed_y_mm).contains(&y),
            "{name}: y {y} line {}",
            m.line
        );
        assert!(
            (0.0..=pr.max_z_mm).contains(&z),
            "{name}: z {z} line {}",
            m.line
        );
        if m.is_extrusion() && m.layer.is_some() {
            assert!(y >= 0.0, "{name}: printed at y {y}, off the bed");
        }
    }
}

fn check_layers(name: &str, g: &Gcode, n: usize) {
    assert_eq!(g.layers.len(), 1 + n, "{name}");
    let mut z = 0.0;
    for (k, l) in g.layers.iter().enumerate() {
        let h = if k == 0 { 0.15 } else { 0.05 };
        z += h;
        assert!(
            (l.height_mm - h).abs() < 1e-9 && (l.z_mm - z).abs() < 1e-9,
            "{name}: layer {k}"
        );
        for m in g
            .moves
            .iter()
            .filter(|m| m.layer == Some(k) && m.is_extrusion())
        {
            assert!(
                (m.to[2] - z).abs() < 1e-9,
                "{name}: layer {k} bead at z {}",
                m.to[2]
            );
        }
    }
}

/// `M555 X Y W H` must enclose every first-layer bead end (the printer probes only there).
fn check_print_area(name: &str, text: &str, g: &Gcode) {
    let Some(line) = text.lines().find(|l| l.starts_with("M555 ")) else {
        return;
    };
    let v = |c| arg(line, c).unwrap_or_else(|| panic!("{name}: `{line}` lacks {c}"));
    let (x, y, w, h) = (v('X'), v('Y'), v('W'), v('H'));
    assert!(w > 0.0 && h > 0.0, "{name}: {line}");
    for m in g
        .moves
        .iter()
        .filter(|m| m.layer == Some(0) && m.is_extrusion())
    {
        for p in [m.from, m.to] {
            assert!(
                p[0] >= x - 0.01
                    && p[0] <= x + w + 0.01
                    && p[1] >= y - 0.01
                    && p[1] <= y + h + 0.01,
                "{name}: first-layer point ({}, {}) outside `{line}`",
                p[0],
                p[1]
            );
        }
    }
}

fn check_advance(name: &str, text: &str, printed: &print::Printed) {
    let pa: Vec<f64> = text
        .lines()
        .filter(|l| l.starts_with("M572 S"))
        .filter_map(|l| arg(l, 'S'))
        .collect();
    let la = text.lines().filter(|l| l.starts_with("M900 K")).count();
    match printed.plan.printer.pressure_advance {
        Some(k) => {
            // Set once before the first layer, reset to 0 at the end; no M900 at all.
            assert_eq!(pa, vec![k, 0.0], "{name}: M572 S values");
            assert_eq!(la, 0, "{name}: M900 on a pressure-advance printer");
        }
        None => {
            assert!(pa.is_empty(), "{name}: M572 {pa:?}");
            assert!(la >= 1, "{name}: no M900");
        }
    }
}

fn check_final_retraction(name: &str, g: &Gcode, retract_mm: f64) {
    let (last, lift) = common::last_bead_and_lift(g);
    let z = g.moves[last].to[2];
    let pulled: f64 = g.moves[last + 1..lift].iter().map(|m| m.e_mm).sum();
    assert!(
        (pulled + retract_mm).abs() < 1e-4,
        "{name}: {pulled} mm pulled back before the lift"
    );
    assert!(g.moves[lift].to[2] >= z + 1.0, "{name}: final lift");
}

#[test]
fn every_printer_profile_passes_the_same_gcode_checks() {
    let names = profiles();
    assert!(names.len() >= 4, "{names:?}");
    for name in &names {
        let checks = expected_checks(name)
            .unwrap_or_else(|| panic!("{name}: add its expected check lines to this test"));
        let spec = spec(name);
        let printed = print::generate(&spec, &ProfileSet::bundled())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let text = &printed.gcode.text;
        let g = parse::parse(text).unwrap();
        let plan = &printed.plan;
        let pr = &plan.printer;
        // The bundled copy is the file in profiles/printers/.
        let from_dir = ProfileSet::new(Some(&common::root().join("profiles")), None)
            .printer(name)
            .unwrap();
        assert_eq!(
            &from_dir, pr,
            "{name}: bundled profile differs from the file"
        );

        let first = g.first_extrusion_line().unwrap();
        let head = lines_before(text, first);
        for c in checks {
            assert!(
                head.iter().any(|l| l.starts_with(c)),
                "{name}: no line starting `{c}` before the first extrusion (line {first})"
            );
        }
        assert!(
            head.iter()
                .any(|l| l.starts_with(&format!("M115 U{}", pr.firmware))),
            "{name}: M115"
        );
        assert!(
            !text.contains('{') && !text.contains('}'),
            "{name}: unfilled placeholder"
        );
        check_heaters(name, &g, plan.bed_temp_c, plan.nozzle_temp_c);
        check_on_bed(name, &g, pr);
        check_layers(name, &g, plan.active_layers as usize);
        check_print_area(name, text, &g);
        check_advance(name, text, &printed);
        check_final_retraction(name, &g, pr.retract_length_mm);

        // Volume: the first layer lays the ribbon's area x height; each active layer the
        // annulus its beads span x height, evenly across the width.
        let s = Sector::of(&spec.ribbon);
        let ratios = inspect::volume_ratios(&g, &s, pr.filament_diameter_mm);
        assert!(
            (ratios[0] - 1.0).abs() < 1e-3,
            "{name}: first layer volume {}",
            ratios[0]
        );
        for k in 1..=plan.active_layers as usize {
            let bins = inspect::volume_by_radius(
                &g,
                k,
                &s,
                plan.centre_mm,
                pr.filament_diameter_mm,
                plan.extrusion_width_mm,
            );
            let worst = bins
                .iter()
                .map(|b| (b.value - 1.0).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 0.03, "{name}: layer {k} worst bin {worst}");
        }
        let cov = inspect::coverage(&g, 0, &s, plan.centre_mm, 0.1);
        assert!(cov >= 0.97, "{name}: first-layer coverage {cov}");
        eprintln!(
            "{name}: {} lines, {} retractions, {}, first-layer coverage {cov:.4}",
            text.lines().count(),
            printed.gcode.stats.retractions,
            print::gcode::duration(printed.gcode.stats.time_s)
        );
    }
}

/// A printer is chosen by name, and a name that is not a profile lists the known ones.
#[test]
fn a_spec_selects_a_printer_by_name() {
    let p = ProfileSet::bundled();
    for (name, model) in [
        ("prusa-mk4s", "MK4S"),
        ("prusa-mk4", "MK4"),
        ("prusa-mini", "MINI"),
    ] {
        let printed = print::generate(&spec(name), &p).unwrap();
        assert_eq!(printed.plan.printer.model, model);
        assert!(printed
            .gcode
            .text
            .contains(&format!("M862.3 P \"{model}\"")));
    }
    let err = print::generate(&spec("prusa-xl"), &p)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("prusa-mk4s") && err.contains("prusa-mini"),
        "{err}"
    );
}
