//! The PLA route: read the G-code back with the crate's own reader and measure what would be
//! printed — layer heights, heaters, bed limits, feed rates, extruded volume per layer,
//! first-layer coverage at a 0.1 mm raster, spill past the ribbon's edge, how radial the
//! active layers are and their pitch at every radius — on a half-ring, a 30 deg arc, a closed
//! ring, R/w = 2 and R/w = 40. Plus Timoshenko limits, determinism and a bad-spec table run
//! through the CLI.

use crate::common;
use ribbonfab::geom::Point;
use ribbonfab::print::parse::{self, Gcode, Move};
use ribbonfab::print::{self, flow, hilbert, plan, Sector};
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;
use std::f64::consts::PI;

fn spec(ribbon: &str, print_extra: &str) -> Spec {
    let text = format!(
        "[ribbon]\n{ribbon}\nkappa_per_mm = 0.157\n[print]\nprinter = \"prusa-mk3s\"\nmaterial = \"pla\"\npassive_layer_mm = 0.15\nactive_layer_mm = 0.05\n{print_extra}\n"
    );
    Spec::parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn example() -> Spec {
    Spec::load(&common::root().join("examples/half-ring.toml"))
        .unwrap()
        .0
}

/// Signed distance to the ribbon's boundary (negative inside), part frame.
fn signed_distance(s: &Sector, p: [f64; 2]) -> f64 {
    let p = Point::new(p[0], p[1]);
    let out = s.outside_distance_mm(p);
    if out > 0.0 {
        return out;
    }
    let (r, t) = (p.radius_mm(), s.angle_from_mid_rad(p));
    let mut d = (r - s.r_in_mm).min(s.r_out_mm - r);
    if !s.closed {
        d = d.min(r * (0.5 * s.opening_rad - t.abs()).sin());
    }
    -d
}

fn seg_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// What the checks measured, for the per-case assertions.
struct Measured {
    retractions: usize,
}

fn local(m: &Move, c: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    (
        [m.from[0] - c[0], m.from[1] - c[1]],
        [m.to[0] - c[0], m.to[1] - c[1]],
    )
}

/// Fraction of the ribbon's 0.1 mm raster points that lie under a bead of `layer`: over the
/// whole ribbon, and within 0.5 mm of its edge (where a clipped fill leaves gaps).
fn coverage(g: &Gcode, layer: usize, s: &Sector, c: [f64; 2]) -> (f64, f64) {
    let b = s.bounds_mm();
    let step = 0.1;
    let nx = ((b[2] - b[0]) / step).ceil() as usize + 1;
    let ny = ((b[3] - b[1]) / step).ceil() as usize + 1;
    let mut hit = vec![false; nx * ny];
    for m in g
        .moves
        .iter()
        .filter(|m| m.layer == Some(layer) && m.is_extrusion())
    {
        let (a, e) = local(m, c);
        let r = 0.5 * m.width_mm.expect("every extrusion has a ;WIDTH:");
        let i0 = (((a[0].min(e[0]) - r - b[0]) / step).floor().max(0.0)) as usize;
        let i1 = ((((a[0].max(e[0]) + r - b[0]) / step).ceil()) as usize).min(nx - 1);
        let j0 = (((a[1].min(e[1]) - r - b[1]) / step).floor().max(0.0)) as usize;
        let j1 = ((((a[1].max(e[1]) + r - b[1]) / step).ceil()) as usize).min(ny - 1);
        for j in j0..=j1 {
            for i in i0..=i1 {
                let p = [b[0] + i as f64 * step, b[1] + j as f64 * step];
                if seg_distance(p, a, e) <= r {
                    hit[j * nx + i] = true;
                }
            }
        }
    }
    let (mut inside, mut covered, mut edge, mut edge_covered) = (0usize, 0usize, 0usize, 0usize);
    for j in 0..ny {
        for i in 0..nx {
            let p = [b[0] + i as f64 * step, b[1] + j as f64 * step];
            if s.contains(Point::new(p[0], p[1])) {
                inside += 1;
                covered += hit[j * nx + i] as usize;
                if signed_distance(s, p) > -0.5 {
                    edge += 1;
                    edge_covered += hit[j * nx + i] as usize;
                }
            }
        }
    }
    (
        covered as f64 / inside as f64,
        edge_covered as f64 / edge as f64,
    )
}

/// Smallest and largest radius of the active layers' bead ends (part frame).
fn active_extent(g: &Gcode, c: [f64; 2]) -> (f64, f64) {
    g.moves
        .iter()
        .filter(|m| m.layer.is_some_and(|k| k > 0) && m.is_extrusion())
        .flat_map(|m| {
            let (a, b) = local(m, c);
            [a[0].hypot(a[1]), b[0].hypot(b[1])]
        })
        .fold((f64::INFINITY, 0.0), |(lo, hi), r| (lo.min(r), hi.max(r)))
}

/// Every fabrication check on one spec; returns the measured numbers.
fn check(name: &str, spec: &Spec) -> Measured {
    let profiles = ProfileSet::bundled();
    let printed = print::generate(spec, &profiles).unwrap_or_else(|e| panic!("{name}: {e}"));
    let plan = &printed.plan;
    let pr = &plan.printer;
    let g = parse::parse(&printed.gcode.text).unwrap();
    let s = Sector::of(&spec.ribbon);
    let c = [plan.centre_mm.x_mm, plan.centre_mm.y_mm];
    let n = plan.active_layers as usize;
    let e_nom = plan.extrusion_width_mm;

    // Layer heights: 0.15, then n x 0.05, with Z climbing by each height.
    assert_eq!(g.layers.len(), 1 + n, "{name}");
    let mut z = 0.0;
    for (k, l) in g.layers.iter().enumerate() {
        let h = if k == 0 { 0.15 } else { 0.05 };
        z += h;
        assert!(
            (l.height_mm - h).abs() < 1e-9,
            "{name}: layer {k} height {}",
            l.height_mm
        );
        assert!((l.z_mm - z).abs() < 1e-9, "{name}: layer {k} z {}", l.z_mm);
        for m in g
            .moves
            .iter()
            .filter(|m| m.layer == Some(k) && m.is_extrusion())
        {
            assert!(
                (m.to[2] - z).abs() < 1e-9,
                "{name}: extrusion at z {} in layer {k}",
                m.to[2]
            );
        }
    }

    // Heaters set and waited for before anything is extruded.
    let first = g.first_extrusion_line().unwrap();
    for (set, wait, t) in [
        ("M140", "M190", plan.bed_temp_c),
        ("M104", "M109", plan.nozzle_temp_c),
    ] {
        let ws = g
            .heaters
            .iter()
            .find(|h| h.code == wait)
            .unwrap_or_else(|| panic!("{name}: no {wait}"));
        let ss = g.heaters.iter().find(|h| h.code == set).unwrap();
        assert!(
            ss.line < ws.line && ws.line < first,
            "{name}: {set}/{wait} before line {first}"
        );
        assert_eq!(ws.temp_c, t);
    }
    for code in [
        "M862.3", "M862.1", "M115", "G28", "G80", "M83", "M201", "M204", "M205", "M84",
    ] {
        assert!(g.first(code).is_some(), "{name}: no {code}");
    }
    // M203 only where the profile asks for it (a viewer may read it in mm/min).
    assert_eq!(
        g.first("M203").is_some(),
        pr.write_max_feedrates.unwrap_or(true),
        "{name}: M203"
    );
    assert!(g.first("M83").unwrap() < first && g.first("G80").unwrap() < first);
    assert!(!printed.gcode.text.contains("PrusaSlicer"));

    // On the bed (the purge line runs in front of it, down to travel_min_y); feed rates within M203.
    let l = &pr.limits;
    for m in &g.moves {
        let [x, y, zz] = m.to;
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
        assert!((0.0..=pr.max_z_mm).contains(&zz), "{name}: z {zz}");
        if m.is_extrusion() && m.layer.is_some() {
            assert!(y >= 0.0, "{name}: y {y} printed off the bed");
        }
        let xy = m.xy_length_mm();
        let dz = (m.to[2] - m.from[2]).abs();
        if xy > 0.0 {
            assert!(
                m.feed_mm_s <= l.max_feedrate_x_mm_s.min(l.max_feedrate_y_mm_s) + 1e-9,
                "{name}: F line {}",
                m.line
            );
        } else if dz > 0.0 {
            assert!(
                m.feed_mm_s <= l.max_feedrate_z_mm_s + 1e-9,
                "{name}: Z feed line {}",
                m.line
            );
        } else {
            assert!(
                m.feed_mm_s <= l.max_feedrate_e_mm_s + 1e-9,
                "{name}: E feed line {}",
                m.line
            );
        }
    }

    // Volume per layer: extruded filament vs ribbon area x layer height; the active layers
    // against the annulus between their innermost and outermost bead ends (they stop inside
    // the passive layer's edge).
    let volume_ratios = print::inspect::volume_ratios(&g, &s, pr.filament_diameter_mm);
    let (a_lo, a_hi) = active_extent(&g, c);
    let active_area = 0.5 * s.opening_rad * (a_hi * a_hi - a_lo * a_lo);
    for (k, r) in volume_ratios.iter().enumerate() {
        let r = if k == 0 {
            *r
        } else {
            r * s.area_mm2() / active_area
        };
        assert!(
            (r - 1.0).abs() <= 0.03,
            "{name}: layer {k} volume ratio {r}"
        );
    }

    // Spill: bead centre lines stay inside the ribbon, so no bead reaches more than half its
    // width past the edge (the radial lines end inside the edges; the Hilbert cells stop s/2
    // short).
    let mut spill: f64 = f64::NEG_INFINITY;
    let mut widest: f64 = 0.0;
    for m in g
        .moves
        .iter()
        .filter(|m| m.layer.is_some() && m.is_extrusion())
    {
        let (a, b) = local(m, c);
        let w = m.width_mm.unwrap();
        widest = widest.max(w);
        let k = (m.xy_length_mm() / 0.05).ceil().max(1.0) as usize;
        for i in 0..=k {
            let t = i as f64 / k as f64;
            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let d = signed_distance(&s, p);
            assert!(
                d <= 1e-3,
                "{name}: bead centre {d} mm outside, line {}",
                m.line
            );
            spill = spill.max(d + 0.5 * w);
        }
    }
    assert!(
        spill <= 0.5 * widest + 1e-3,
        "{name}: beads spill {spill} mm past the edge"
    );

    // First layer: coverage at a 0.1 mm raster; bead widths near nominal where cells stretch.
    let (cov, edge_cov) = coverage(&g, 0, &s, c);
    // The library's own measure (what the CLI reports) agrees with this independent one.
    let lib_cov = print::inspect::coverage(&g, 0, &s, plan.centre_mm, 0.1);
    assert!((lib_cov - cov).abs() < 1e-3, "{name}: {lib_cov} vs {cov}");
    let lib_vol = print::inspect::volume_ratios(&g, &s, pr.filament_diameter_mm);
    for (a, b) in lib_vol.iter().zip(&volume_ratios) {
        assert!((a - b).abs() < 1e-9);
    }
    assert!(cov >= 0.97, "{name}: first-layer coverage {cov}");
    assert!(
        edge_cov >= 0.97,
        "{name}: first-layer coverage within 0.5 mm of the edge {edge_cov}"
    );
    for m in g
        .moves
        .iter()
        .filter(|m| m.layer == Some(0) && m.is_extrusion())
    {
        let w = m.width_mm.unwrap();
        assert!(
            (0.85..=1.15).contains(&(w / e_nom)),
            "{name}: passive width {w}"
        );
    }

    // Active layers: >= 95% of the extruded length within 10 deg of radial; pitch at every
    // radius (arc length / lines crossing it) within [0.85, 1.15] of the bead width while one
    // fan stays that close (w / 2R <= 0.12), else within the spacings of the printer's bead
    // width range.
    let (p_lo, p_hi) = if s.width_mm() <= 0.24 * s.mid_radius_mm() {
        (0.85, 1.15)
    } else {
        let (lo, hi) = plan.spacing_range_mm(plan.active_layer_mm);
        (lo / e_nom - 1e-9, hi / e_nom + 1e-9)
    };
    let mut radial_fraction = Vec::new();
    for k in 1..=n {
        let ext: Vec<&Move> = g
            .moves
            .iter()
            .filter(|m| m.layer == Some(k) && m.is_extrusion())
            .collect();
        let (mut total, mut radial) = (0.0, 0.0);
        for m in &ext {
            let (a, b) = local(m, c);
            let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let cos = (dx * mid[0] + dy * mid[1]).abs() / (dx.hypot(dy) * mid[0].hypot(mid[1]));
            total += m.xy_length_mm();
            if cos >= (10.0f64).to_radians().cos() {
                radial += m.xy_length_mm();
            }
        }
        let f = radial / total;
        assert!(f >= 0.95, "{name}: layer {k} radial fraction {f}");
        radial_fraction.push(f);
        for i in 0..40 {
            let r = a_lo + (i as f64 + 0.5) / 40.0 * (a_hi - a_lo);
            let crossing = ext
                .iter()
                .filter(|m| {
                    let (a, b) = local(m, c);
                    let (ra, rb) = (a[0].hypot(a[1]), b[0].hypot(b[1]));
                    ra.min(rb) <= r && r < ra.max(rb)
                })
                .count();
            let pitch = s.opening_rad * r / crossing as f64;
            assert!(
                (p_lo..=p_hi).contains(&(pitch / e_nom)),
                "{name}: layer {k} pitch {pitch} at r = {r} ({crossing} lines)"
            );
        }
    }
    assert_eq!(g.retractions(), printed.gcode.stats.retractions);
    // The passive layer is one continuous bead per band of the Hilbert construction.
    let bands = hilbert::bands(&s, plan.spacing_mm(0.15)).1.len();
    let layer0: Vec<&Move> = g.moves.iter().filter(|m| m.layer == Some(0)).collect();
    let first_ext = layer0.iter().position(|m| m.is_extrusion()).unwrap();
    let breaks = layer0[first_ext..]
        .iter()
        .filter(|m| !m.is_extrusion() && m.xy_length_mm() > 0.0)
        .count();
    assert!(
        breaks < bands,
        "{name}: {breaks} travels in a {bands}-band passive layer"
    );
    eprintln!(
        "{name}: coverage {cov:.4} (edge band {edge_cov:.4}), volume ratios {volume_ratios:.4?}, bead spill {spill:.3} mm, radial {radial_fraction:.3?}, retractions {}, {} G-code bytes",
        g.retractions(),
        printed.gcode.text.len()
    );
    Measured {
        retractions: g.retractions(),
    }
}

#[test]
fn half_ring_example_prints_as_specified() {
    let m = check("half-ring", &example());
    // PrusaSlicer's clipped Hilbert fill of this part needs ~90 retractions.
    assert!(m.retractions <= 3, "{} retractions", m.retractions);
}

#[test]
fn short_arc_prints_as_specified() {
    let m = check(
        "30 deg",
        &spec(
            "mid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 30.0",
            "active_layers = 2",
        ),
    );
    assert!(m.retractions <= 3);
}

#[test]
fn closed_ring_prints_as_specified() {
    let ring = spec(
        "mid_radius_mm = 40.0\nwidth_mm = 8.0\nclosed = true",
        "active_layers = 3",
    );
    let m = check("ring", &ring);
    assert!(m.retractions <= 4);
    // The Hilbert curve of a ring ends one cell from its start, across the seam: the bead
    // closes the loop instead of leaving a gap there.
    let (p, _) = plan::plan(&ring, &ProfileSet::bundled()).unwrap();
    let passive = &print::part(&ring, &p).layers[0];
    assert_eq!(passive.strokes.len(), 1);
    let s = &passive.strokes[0];
    assert!(s.first().dist_mm(&s.last()) < 1e-9);
}

#[test]
fn wide_ribbon_r_over_w_2_prints_as_specified() {
    let m = check(
        "R/w=2",
        &spec(
            "mid_radius_mm = 20.0\nwidth_mm = 10.0\nopening_deg = 180.0",
            "active_layers = 2",
        ),
    );
    // The shorter outer lines join their neighbours by travels over the part: no retraction.
    assert!(m.retractions <= 3, "{} retractions", m.retractions);
}

#[test]
fn slender_arc_r_over_w_40_prints_as_specified() {
    let m = check(
        "R/w=40",
        &spec(
            "mid_radius_mm = 200.0\nwidth_mm = 5.0\nopening_deg = 40.0",
            "active_layers = 2",
        ),
    );
    assert!(m.retractions <= 3);
}

#[test]
fn generalized_hilbert_visits_each_cell_once_by_unit_steps() {
    for (c, r) in [
        (2, 2),
        (8, 4),
        (420, 22),
        (22, 420),
        (30, 12),
        (7, 6),
        (6, 7),
        (100, 2),
        (838, 24),
        (100, 5),
        (838, 23),
        (30, 7),
        (4, 1),
    ] {
        let p = hilbert::gilbert(c, r);
        assert_eq!(p.len(), c * r);
        let mut seen = vec![false; c * r];
        for &(i, j) in &p {
            let k = j as usize * c + i as usize;
            assert!(!seen[k], "{c}x{r}: ({i},{j}) twice");
            seen[k] = true;
        }
        // Only an odd long side forces a (single) diagonal step; the layers use even sizes.
        let mut diagonals = 0;
        for w in p.windows(2) {
            let (di, dj) = ((w[0].0 - w[1].0).abs(), (w[0].1 - w[1].1).abs());
            assert!(
                di <= 1 && dj <= 1 && di + dj >= 1,
                "{c}x{r}: step {:?} -> {:?}",
                w[0],
                w[1]
            );
            diagonals += (di + dj == 2) as usize;
        }
        let limit = if c.max(r) % 2 == 0 { 0 } else { 1 };
        assert!(diagonals <= limit, "{c}x{r}: {diagonals} diagonal steps");
    }
}

#[test]
fn timoshenko_equal_thickness_limit_and_layer_choice() {
    // m = 1, n = 1: kappa = 6 de 4 / (h (12 + 2 x 2)) = 3 de / (2 h).
    let k = plan::bilayer_kappa_per_mm(0.15, -0.05, 0.15, -0.10);
    assert!((k - 1.5 * 0.05 / 0.30).abs() < 1e-12, "{k}");
    // Linear in the mismatch.
    let k2 = plan::bilayer_kappa_per_mm(0.15, -0.05, 0.15, -0.25);
    assert!((k2 - 4.0 * k).abs() < 1e-12);
    // kappa(n) is not monotonic: it peaks at a few layers and decays like 1/h for many.
    let kn = |n: u32| plan::bilayer_kappa_per_mm(0.15, -0.05, n as f64 * 0.05, -0.1);
    assert!(kn(2) > kn(1) && kn(2) > kn(12));
    // The chosen n is the best in the range, by brute force.
    for target in [0.05, 0.1, 0.157, 0.2, 0.25, 0.29, 1.0] {
        let n = plan::choose_active_layers(target, 0.15, -0.05, 0.05, -0.1, 1..=12);
        for m in 1..=12 {
            assert!(
                (kn(n) - target).abs() <= (kn(m) - target).abs(),
                "target {target}: {n} vs {m}"
            );
        }
    }
}

#[test]
fn layers_chosen_from_kappa_when_absent_and_reported() {
    let d = common::tempdir("print-auto");
    let specf = d.join("auto.toml");
    let text = std::fs::read_to_string(common::root().join("examples/half-ring.toml"))
        .unwrap()
        .replace("active_layers = 2\n", "");
    std::fs::write(&specf, text).unwrap();
    let out = d.join("auto.gcode");
    let o = std::process::Command::new(common::bin())
        .args([
            "print",
            specf.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let spec = Spec::load(&specf).unwrap().0;
    let (p, warnings) = plan::plan(&spec, &ProfileSet::bundled()).unwrap();
    let best = plan::choose_active_layers(0.157, 0.15, -0.05, 0.05, -0.10, plan::AUTO_LAYERS);
    assert!(p.layers_from_kappa && p.active_layers == best);
    assert!(stdout.contains("chosen from kappa"), "{stdout}");
    assert!(
        stdout.contains(&format!("{:.4} 1/mm", p.kappa_per_mm())),
        "{stdout}"
    );
    // thickness_mm = 0.25 no longer matches the chosen layers: a warning names both.
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("thickness_mm = 0.25") && warnings.len() == 1,
        "{stderr}"
    );
    let g = parse::parse(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(g.layers.len(), 1 + best as usize);
}

#[test]
fn output_is_byte_identical_for_the_same_spec() {
    let d = common::tempdir("print-det");
    let run = |name: &str| {
        let out = d.join(name);
        let o = std::process::Command::new(common::bin())
            .args([
                "print",
                "examples/half-ring.toml",
                "-o",
                out.to_str().unwrap(),
            ])
            .current_dir(common::root())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out).unwrap()
    };
    let (a, b) = (run("a.gcode"), run("b.gcode"));
    assert!(!a.is_empty() && a == b);
    let lib = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    assert_eq!(lib.gcode.text.as_bytes(), &a[..]);
}

#[test]
fn reader_round_trips_the_filament_and_footer() {
    let printed = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    let g = parse::parse(&printed.gcode.text).unwrap();
    let e: f64 = g.moves.iter().map(|m| m.e_mm).sum();
    assert!(
        (e - printed.gcode.stats.filament_mm).abs() < 0.01,
        "{e} vs {}",
        printed.gcode.stats.filament_mm
    );
    let f: f64 = g.footer["filament used [mm]"].parse().unwrap();
    assert!((f - e).abs() < 0.01);
    // The stroke model and the file agree: E per layer from the part's own strokes.
    let plan = &printed.plan;
    for (k, layer) in printed.part.layers.iter().enumerate() {
        let want: f64 = layer
            .strokes
            .iter()
            .flat_map(|s| {
                s.points.windows(2).zip(&s.spacings_mm).map(|(p, sp)| {
                    let len = p[1].dist_mm(&p[0]);
                    flow::e_mm(
                        len,
                        flow::width_from_spacing_mm(*sp, layer.height_mm),
                        layer.height_mm,
                        plan.printer.filament_diameter_mm,
                    )
                })
            })
            .sum();
        let got: f64 = g
            .moves
            .iter()
            .filter(|m| m.layer == Some(k) && m.is_extrusion())
            .map(|m| m.e_mm)
            .sum();
        assert!(
            (want - got).abs() < 1e-3 * want,
            "layer {k}: {want} vs {got}"
        );
    }
    // Extrusion cross-section is Slic3r's h (w - h (1 - pi/4)).
    let s = flow::section_mm2(0.45, 0.2);
    assert!((s - 0.2 * (0.45 - 0.2 * (1.0 - PI / 4.0))).abs() < 1e-15);
}

#[test]
fn several_parts_print_on_one_bed() {
    let a = spec(
        "mid_radius_mm = 40.0\nwidth_mm = 6.0\nopening_deg = 60.0",
        "active_layers = 2\ncentre_mm = [70.0, 40.0]",
    );
    let (plan, _) = plan::plan(&a, &ProfileSet::bundled()).unwrap();
    let p1 = print::part(&a, &plan);
    let mut p2 = p1.clone();
    p2.offset_mm = Point::new(170.0, 60.0);
    let both = print::gcode::emit(&[p1.clone(), p2], &plan).unwrap();
    let one = print::gcode::emit(&[p1], &plan).unwrap();
    let (gb, g1) = (
        parse::parse(&both.text).unwrap(),
        parse::parse(&one.text).unwrap(),
    );
    assert_eq!(gb.layers.len(), g1.layers.len());
    for k in 0..g1.layers.len() {
        let e = |g: &Gcode| -> f64 {
            g.moves
                .iter()
                .filter(|m| m.layer == Some(k) && m.is_extrusion())
                .map(|m| m.e_mm)
                .sum()
        };
        assert!((e(&gb) - 2.0 * e(&g1)).abs() < 1e-3 * e(&g1), "layer {k}");
    }
    // A part pushed off the bed is refused.
    let mut off = print::part(&a, &plan);
    off.offset_mm = Point::new(240.0, 40.0);
    assert!(print::gcode::emit(&[off], &plan).is_err());
}

/// (replacement applied to the example spec, text stderr must contain)
const BAD: &[(&str, &str, &str)] = &[
    ("width_mm = 10.0", "width_mm = 120.0", "ribbon.width_mm"),
    ("width_mm = 10.0", "width_mm = 0.0", "ribbon.width_mm"),
    ("width_mm = 10.0", "width_mm = -2.0", "ribbon.width_mm"),
    (
        "opening_deg = 180.0",
        "opening_deg = 400.0",
        "ribbon.opening_deg",
    ),
    (
        "opening_deg = 180.0",
        "opening_deg = 180.0\nclosed = true",
        "ribbon.closed",
    ),
    (
        "mid_radius_mm = 60.0",
        "mid_radius_mm = nan",
        "ribbon.mid_radius_mm",
    ),
    (
        "kappa_per_mm = 0.157",
        "kappa_per_mm = nan",
        "ribbon.kappa_per_mm",
    ),
    (
        "poisson = 0.36",
        "poisson = 0.36\ncolour = \"red\"",
        "colour",
    ),
    (
        "mid_radius_mm = 60.0",
        "mid_radius_mm = 150.0",
        "bed is 250 x 210 mm",
    ),
    (
        "centre_mm = [125.0, 105.0]",
        "centre_mm = [30.0, 105.0]",
        "print.centre_mm",
    ),
    (
        "active_layer_mm = 0.05",
        "active_layer_mm = 0.01",
        "print.active_layer_mm",
    ),
    (
        "passive_layer_mm = 0.15",
        "passive_layer_mm = 0.5",
        "print.passive_layer_mm",
    ),
    (
        "active_layers = 2",
        "active_layers = 2\nnozzle_temp_c = 260.0",
        "print.nozzle_temp_c",
    ),
    (
        "active_layers = 2",
        "active_layers = 2\nnozzle_temp_c = 150.0",
        "print.nozzle_temp_c",
    ),
    (
        "active_layers = 2",
        "active_layers = 2\nbed_temp_c = 110.0",
        "print.bed_temp_c",
    ),
    (
        "active_layers = 2",
        "active_layers = 2\nextrusion_width_mm = 0.2",
        "print.extrusion_width_mm",
    ),
    (
        "active_layers = 2",
        "active_layers = 2\nprint_speed_mm_s = 500.0",
        "print.print_speed_mm_s",
    ),
    (
        "active_layers = 2",
        "active_layers = 2\nactive_strain = -0.01",
        "print.active_strain",
    ),
    (
        "material = \"pla\"",
        "material = \"unobtainium\"",
        "unobtainium",
    ),
    (
        "material = \"pla\"",
        "material = \"latex\"",
        "print.material",
    ),
    (
        "printer = \"prusa-mk3s\"",
        "printer = \"../etc\"",
        "print.printer",
    ),
    (
        "active_layers = 2",
        "active_layers = 0",
        "print.active_layers",
    ),
    ("[print]", "[printt]", "printt"),
];

#[test]
fn bad_specs_exit_nonzero_with_one_message_and_no_file() {
    assert!(BAD.len() >= 15);
    let good = std::fs::read_to_string(common::root().join("examples/half-ring.toml")).unwrap();
    let d = common::tempdir("print-bad");
    for (i, (from, to, needle)) in BAD.iter().enumerate() {
        assert!(good.contains(from), "{from:?} not in the example");
        let specf = d.join(format!("bad{i}.toml"));
        std::fs::write(&specf, good.replacen(from, to, 1)).unwrap();
        let out = d.join(format!("bad{i}.gcode"));
        let o = std::process::Command::new(common::bin())
            .args([
                "print",
                specf.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{to:?} was accepted");
        assert!(
            stderr.contains(needle),
            "{to:?}: {stderr:?} does not name {needle:?}"
        );
        assert_eq!(stderr.trim().lines().count(), 1, "{to:?}: {stderr:?}");
        assert!(stderr.starts_with("error: "), "{stderr:?}");
        assert!(!out.exists(), "{to:?} wrote {}", out.display());
        let leftovers = std::fs::read_dir(&d)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "gcode" || x == "tmp")
            })
            .count();
        assert_eq!(leftovers, 0, "{to:?} left a file behind");
    }
    // A spec without [print] cannot be printed.
    let specf = d.join("noprint.toml");
    std::fs::write(&specf, &good[..good.find("[print]").unwrap()]).unwrap();
    let out = d.join("noprint.gcode");
    let o = std::process::Command::new(common::bin())
        .args([
            "print",
            specf.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("`print`"));
    assert!(!out.exists());
}

#[test]
fn sweep_of_shapes_keeps_every_check() {
    // Narrow, wide, short, long, odd sizes: every check of `check` holds on each.
    for (r, w, open) in [
        (15.0, 10.0, "opening_deg = 120.0"),
        (25.0, 3.3, "opening_deg = 77.0"),
        (80.0, 7.7, "opening_deg = 90.0"),
        (12.0, 8.0, "closed = true"),
        (30.0, 2.0, "opening_deg = 200.0"),
        (100.0, 20.0, "opening_deg = 45.0"),
    ] {
        let name = format!("R={r} w={w} {open}");
        let s = spec(
            &format!("mid_radius_mm = {r}\nwidth_mm = {w}\n{open}"),
            "active_layers = 2",
        );
        let m = check(&name, &s);
        assert!(m.retractions <= 3, "{name}: {} retractions", m.retractions);
    }
}

#[test]
fn time_estimate_grows_by_length_over_speed() {
    // Finite difference: lengthening one straight first-layer bead by dL adds dL / v.
    let a = spec(
        "mid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0",
        "active_layers = 1",
    );
    let (plan, _) = plan::plan(&a, &ProfileSet::bundled()).unwrap();
    let time = |len: f64| {
        let layer = |z: f64, h: f64, role| print::Layer {
            z_mm: z,
            height_mm: h,
            role,
            strokes: vec![print::Stroke {
                points: vec![Point::new(0.0, 0.0), Point::new(len, 0.0)],
                spacings_mm: vec![0.42],
            }],
        };
        let part = print::PlacedPart {
            name: "line".into(),
            offset_mm: Point::new(20.0, 100.0),
            layers: vec![
                layer(0.15, 0.15, print::Role::Passive),
                layer(0.2, 0.05, print::Role::Active),
            ],
            footprint: None,
        };
        print::gcode::emit(&[part], &plan).unwrap().stats.time_s
    };
    let (t1, t2) = (time(50.0), time(150.0));
    // Two beads (one per layer), each 100 mm longer, at 20 and 50 mm/s, and the travel back
    // to the second bead's start, 100 mm longer, at the travel speed.
    let want = 100.0 / plan.first_layer_speed_mm_s
        + 100.0 / plan.print_speed_mm_s
        + 100.0 / plan.printer.travel_speed_mm_s;
    assert!(
        ((t2 - t1) - want).abs() < 1e-6 * want,
        "{} vs {want}",
        t2 - t1
    );
}

#[test]
fn a_new_material_is_a_new_file_next_to_the_spec() {
    let d = common::tempdir("print-profile");
    std::fs::create_dir_all(d.join("profiles/materials")).unwrap();
    let pla = std::fs::read_to_string(common::root().join("profiles/materials/pla.toml")).unwrap();
    let hot = pla
        .replace("nozzle_temp_c = 200.0", "nozzle_temp_c = 215.0")
        .replace("bed_temp_c = 60.0", "bed_temp_c = 55.0");
    std::fs::write(d.join("profiles/materials/pla-hot.toml"), hot).unwrap();
    let spec_text = std::fs::read_to_string(common::root().join("examples/half-ring.toml"))
        .unwrap()
        .replace("material = \"pla\"", "material = \"pla-hot\"");
    let specf = d.join("hot.toml");
    std::fs::write(&specf, spec_text).unwrap();
    let out = d.join("hot.gcode");
    let o = std::process::Command::new(common::bin())
        .args([
            "print",
            specf.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let g = parse::parse(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let t = |code: &str| g.heaters.iter().find(|h| h.code == code).unwrap().temp_c;
    assert_eq!((t("M109"), t("M190")), (215.0, 55.0));
}

#[test]
fn numbers_are_written_like_prusaslicer_writes_them() {
    use print::gcode::num;
    let cases = [
        (0.15, 3, "0.15"),
        (12.0, 3, "12"),
        (-0.0001, 3, "0"),
        (-1.05, 2, "-1.05"),
        (0.00012, 5, "0.00012"),
        (180.2085, 3, "180.209"),
        (10800.0, 0, "10800"),
    ];
    for (v, d, want) in cases {
        assert_eq!(num(v, d), want, "{v} to {d} places");
        // Read back, the number is v to within half a unit of the last place.
        let back: f64 = num(v, d).parse().unwrap();
        assert!((back - v).abs() <= 0.5 * 10f64.powi(-(d as i32)) + 1e-12);
    }
}

#[test]
fn warnings_for_a_kappa_the_layers_miss_and_for_a_too_narrow_ribbon() {
    let p = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    // 2 layers at -0.10 give 0.288 1/mm for a 0.157 target: the user is told, with the fix.
    assert!(
        p.warnings
            .iter()
            .any(|w| w.contains("+83%") && w.contains("omit print.active_layers")),
        "{:?}",
        p.warnings
    );
    let narrow = spec(
        "mid_radius_mm = 10.0\nwidth_mm = 0.3\nopening_deg = 10.0",
        "active_layers = 2",
    );
    let p = print::generate(&narrow, &ProfileSet::bundled()).unwrap();
    assert!(
        p.warnings
            .iter()
            .any(|w| w.contains("small for whole lines")),
        "{:?}",
        p.warnings
    );
    // The half-ring's beads are all near nominal: no such warning.
    let fine = print::generate(&example(), &ProfileSet::bundled()).unwrap();
    assert!(!fine
        .warnings
        .iter()
        .any(|w| w.contains("small for whole lines")));
}

#[test]
fn shorter_outer_lines_keep_local_gaps_bounded() {
    // R/w = 2: the base fan opens from s to 1.67 s; added lines start where the mean pitch
    // reaches s, so no local gap between neighbours exceeds the base fan's own opening.
    let s = Sector {
        r_in_mm: 15.0,
        r_out_mm: 25.0,
        opening_rad: PI,
        start_rad: 0.0,
        closed: false,
    };
    let pitch = 0.44;
    let lines = print::radial::radial_lines(&s, pitch, (0.33, 0.69));
    let mut worst: f64 = 0.0;
    for i in 0..50 {
        let r = s.r_in_mm + (i as f64 + 0.5) / 50.0 * s.width_mm();
        let mut t: Vec<f64> = lines
            .iter()
            .filter(|l| l.r_start_mm <= r)
            .map(|l| l.theta_rad)
            .collect();
        t.sort_by(f64::total_cmp);
        let gap = t.windows(2).map(|w| (w[1] - w[0]) * r).fold(0.0, f64::max);
        worst = worst.max(gap / pitch);
    }
    eprintln!("R/w=2: widest local gap {worst:.2} x pitch");
    assert!(worst <= s.r_out_mm / s.r_in_mm + 0.05, "{worst}");
}
