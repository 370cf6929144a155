//! What the MK3S firmware and PrusaSlicer's viewer are told beside the moves, read back from
//! the G-code: the final retraction before the lift, flow, linear advance, first-layer
//! acceleration and fan per layer from the profiles, M73 progress for both modes, the units
//! the viewer reads the limits in, and the default placement on the bed.

use crate::common;
use ribbonfab::print::{self, parse, plan};
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;

fn example() -> Spec {
    Spec::load(&common::root().join("examples/half-ring.toml"))
        .unwrap()
        .0
}

fn spec(ribbon: &str, print_extra: &str) -> Spec {
    let text = format!(
        "[ribbon]\n{ribbon}\nkappa_per_mm = 0.157\n[print]\nprinter = \"prusa-mk3s\"\nmaterial = \"pla\"\npassive_layer_mm = 0.15\nactive_layer_mm = 0.05\n{print_extra}\n"
    );
    Spec::parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The numeric value of `letter` on a command line such as `M221 S95 ; ...`.
fn arg(line: &str, letter: char) -> Option<f64> {
    let code = line.split(';').next().unwrap_or("");
    code.split_whitespace()
        .skip(1)
        .find(|w| w.starts_with(letter))
        .and_then(|w| w[1..].parse().ok())
}

/// Values of `code`'s `letter` in force at each layer's first bead.
fn at_first_bead(text: &str, code: &str, letter: char, initial: Option<f64>) -> Vec<Option<f64>> {
    let mut out = Vec::new();
    let mut now = initial;
    let mut in_layer = false;
    let mut seen_bead = false;
    for line in text.lines() {
        if line == ";LAYER_CHANGE" {
            in_layer = true;
            seen_bead = false;
            continue;
        }
        let word = line.split_whitespace().next().unwrap_or("");
        if word == code {
            now = arg(line, letter);
        }
        if in_layer && !seen_bead && word == "G1" && arg(line, 'E').is_some_and(|e| e > 0.0) {
            out.push(now);
            seen_bead = true;
        }
    }
    out
}

#[test]
fn the_end_retracts_before_the_final_lift() {
    let printed = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    let p = &printed.plan.printer;
    let g = parse::parse(&printed.gcode.text).unwrap();
    let (last, lift) = common::last_bead_and_lift(&g);
    let z = g.moves[last].to[2];
    let between = &g.moves[last + 1..lift];
    let pulled: f64 = between.iter().map(|m| m.e_mm).sum();
    assert!(
        (pulled + p.retract_length_mm).abs() < 1e-4,
        "{pulled} mm pulled back before the lift, want {}",
        -p.retract_length_mm
    );
    assert!(between.iter().all(|m| (m.to[2] - z).abs() < 1e-9));
    // The wipe runs back over the last bead: its moves stay on that bead's line.
    let bead = &g.moves[last];
    let wiped: f64 = between.iter().map(|m| m.xy_length_mm()).sum();
    if p.wipe.unwrap_or(false) {
        assert!(wiped > 0.0);
        let dir = [bead.to[0] - bead.from[0], bead.to[1] - bead.from[1]];
        let len = dir[0].hypot(dir[1]);
        for m in between {
            let off = ((m.to[0] - bead.from[0]) * dir[1] - (m.to[1] - bead.from[1]) * dir[0]) / len;
            assert!(off.abs() < 0.01, "wipe leaves the last bead by {off} mm");
        }
        let want = p.retract_length_mm / p.retract_speed_mm_s * 0.8 * p.travel_speed_mm_s;
        assert!(
            wiped <= want + 1e-3,
            "wiped {wiped} mm, want at most {want}"
        );
    }
    assert!(g.moves[lift].to[2] >= z + 1.0);
}

#[test]
fn flow_linear_advance_acceleration_and_fan_are_the_profiles() {
    let printed = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    let (p, m) = (&printed.plan.printer, &printed.plan.material);
    let text = &printed.gcode.text;
    let g = parse::parse(text).unwrap();
    let heights: Vec<f64> = g.layers.iter().map(|l| l.height_mm).collect();
    assert!(heights.len() >= 3);
    // Flow: the profile's multiplier for layers at least flow_min_layer_mm thick, 100% below.
    let flows = at_first_bead(text, "M221", 'S', None);
    assert_eq!(flows.len(), heights.len());
    for (h, f) in heights.iter().zip(&flows) {
        let want = if *h >= p.flow_min_layer_mm.unwrap() {
            p.flow_percent.unwrap()
        } else {
            100.0
        };
        assert_eq!(*f, Some(want), "flow of the {h} mm layer");
    }
    assert!(flows.contains(&Some(95.0)) && flows.contains(&Some(100.0)));
    // Linear advance: both K values before the first layer, the 1.5 one first.
    let first = g.layers[0].line;
    let ks: Vec<(usize, f64)> = text
        .lines()
        .enumerate()
        .filter(|(i, l)| l.starts_with("M900") && i + 1 < first)
        .map(|(i, l)| (i, arg(l, 'K').unwrap()))
        .collect();
    let want_k = [
        m.linear_advance_k.unwrap(),
        m.linear_advance_k_la10.unwrap(),
    ];
    assert_eq!(ks.iter().map(|k| k.1).collect::<Vec<_>>(), want_k);
    // Acceleration: the first layer's, then the print acceleration again.
    let accels = at_first_bead(text, "M204", 'P', None);
    assert_eq!(accels[0], p.first_layer_acceleration_mm_s2);
    for a in &accels[1..] {
        assert_eq!(*a, Some(p.limits.acceleration_print_mm_s2));
    }
    // Fan: off on the first layer, then ramped to full at fan_full_layer (1-based).
    let fans = at_first_bead(text, "M106", 'S', Some(0.0));
    let off = m.fan_off_layers.unwrap() as usize;
    let full = m.fan_full_layer.unwrap() as usize;
    for (li, f) in fans.iter().enumerate() {
        let pct = if li < off {
            0.0
        } else {
            (100.0 * ((li + 1 - off) as f64 / (full - off) as f64).min(1.0)).round()
        };
        let want = if li < off {
            0.0
        } else {
            ((255.0 * pct) / 100.0).round()
        };
        let got = if li < off { 0.0 } else { f.unwrap() };
        assert!(
            (got - want).abs() <= 1.0,
            "layer {li}: fan S{got}, want S{want}"
        );
    }
    assert!(
        fans[1].unwrap() < 255.0,
        "the fan ramps, it does not jump to full"
    );
    // Extruder current: set at the start, reset at the end.
    let e: Vec<f64> = text
        .lines()
        .filter(|l| l.starts_with("M907"))
        .map(|l| arg(l, 'E').unwrap())
        .collect();
    let want_e = [
        p.extruder_current.unwrap(),
        p.extruder_current_reset.unwrap(),
    ];
    assert_eq!(e, want_e.map(f64::from));
}

#[test]
fn progress_every_percent_in_both_modes() {
    let printed = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    let text = &printed.gcode.text;
    let lines: Vec<&str> = text.lines().collect();
    let mut normal = Vec::new();
    let mut silent = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        if l.starts_with("M73 P") {
            normal.push((arg(l, 'P').unwrap(), arg(l, 'R').unwrap()));
            // Prusa writes the stealth-mode mark right after the normal one.
            assert!(lines[i + 1].starts_with("M73 Q"), "line {}", i + 2);
        }
        if l.starts_with("M73 Q") {
            silent.push((arg(l, 'Q').unwrap(), arg(l, 'S').unwrap()));
        }
    }
    for marks in [&normal, &silent] {
        assert_eq!(marks.first().unwrap().0, 0.0);
        assert_eq!(*marks.last().unwrap(), (100.0, 0.0));
        for w in marks.windows(2) {
            assert!(
                w[1].0 >= w[0].0 && w[1].0 - w[0].0 <= 1.0,
                "{:?} then {:?}",
                w[0],
                w[1]
            );
            assert!(w[1].1 <= w[0].1);
        }
    }
    // The normal-mode total is the file's own estimate; stealth mode is slower.
    let total_min = (printed.gcode.stats.time_s / 60.0).ceil();
    assert_eq!(normal[0].1, total_min);
    assert!(silent[0].1 >= normal[0].1);
}

#[test]
fn the_viewer_reads_the_limits_in_the_units_the_firmware_does() {
    // PrusaSlicer's viewer takes a file that does not say it was generated by PrusaSlicer for
    // RepRap/Sprinter firmware and reads M203 in mm/min; M201, M204 and M205 it reads alike
    // for every flavour. So the file either claims no M203 or every feed rate it writes stays
    // under the M203 values read as mm/min.
    let printed = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    let text = &printed.gcode.text;
    assert!(!text.contains("generated by PrusaSlicer"));
    let g = parse::parse(text).unwrap();
    let m203 = text.lines().find(|l| l.starts_with("M203"));
    if let Some(line) = m203 {
        let viewer_x = arg(line, 'X').unwrap() / 60.0;
        for m in g.moves.iter().filter(|m| m.xy_length_mm() > 0.0) {
            assert!(m.feed_mm_s <= viewer_x, "line {} would be slowed", m.line);
        }
    }
    let l = &printed.plan.printer.limits;
    let m201 = text.lines().find(|l| l.starts_with("M201")).unwrap();
    assert_eq!(arg(m201, 'X'), Some(l.max_acceleration_x_mm_s2));
    let m205 = text.lines().find(|l| l.starts_with("M205 X")).unwrap();
    assert_eq!(arg(m205, 'X'), Some(l.jerk_x_mm_s));
}

#[test]
fn without_centre_the_part_is_centred_and_a_long_arc_fits() {
    // R = 110, 180 deg: with its circle centre on the bed's centre the arch runs off the back.
    let ribbon = "mid_radius_mm = 110.0\nwidth_mm = 10.0\nopening_deg = 180.0";
    let refused = plan::plan(
        &spec(ribbon, "active_layers = 2\ncentre_mm = [125.0, 105.0]"),
        &ProfileSet::bundled(),
    );
    let e = refused.unwrap_err().to_string();
    assert!(e.contains("print.centre_mm"), "{e}");
    let printed =
        print::generate(&spec(ribbon, "active_layers = 2"), &ProfileSet::bundled()).unwrap();
    let p = &printed.plan.printer;
    let g = parse::parse(&printed.gcode.text).unwrap();
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for m in g
        .moves
        .iter()
        .filter(|m| m.is_extrusion() && m.layer.is_some())
    {
        for q in [m.from, m.to] {
            b = [
                b[0].min(q[0]),
                b[1].min(q[1]),
                b[2].max(q[0]),
                b[3].max(q[1]),
            ];
        }
    }
    let centre = [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
    assert!((centre[0] - p.bed_x_mm / 2.0).abs() < 0.5, "{centre:?}");
    assert!((centre[1] - p.bed_y_mm / 2.0).abs() < 0.5, "{centre:?}");
    assert!(b[0] >= 0.0 && b[1] >= 0.0 && b[2] <= p.bed_x_mm && b[3] <= p.bed_y_mm);
}
