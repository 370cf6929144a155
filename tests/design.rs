//! Inverse design: the shape measurements `predict --json` reports (on analytic shapes), and
//! `ribbonfab design` checked by running `predict` on the spec it writes.

use crate::common;
use ribbonfab::design::target::Target;
use ribbonfab::predict::ShapeMeasures;
use ribbonfab::shell::{measure, ActuatedMesh, Span};
use std::f64::consts::PI;
use std::path::Path;

/// A mesh on the (u, theta) grid with vertices at `pos(u, theta)`.
fn grid_mesh(us: &[f64], thetas: &[f64], pos: &dyn Fn(f64, f64) -> [f64; 3]) -> ActuatedMesh {
    let mut coords = Vec::new();
    let mut positions = Vec::new();
    for &u in us {
        for &th in thetas {
            coords.push([u, th]);
            positions.push(pos(u, th));
        }
    }
    ActuatedMesh {
        positions,
        faces: Vec::new(),
        coords,
        stretching_density: Vec::new(),
        bending_density: Vec::new(),
    }
}

fn lin(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

#[test]
fn torus_arc_measures_its_radii_and_arc() {
    // A torus arc: midline radius 37, cross-section an arc of radius 5.5 through the
    // midline, the reference opening 80 deg overcurved by lambda = 1.1 (88 deg actuated).
    let (rm, rho, lambda) = (37.0, 5.5, 1.1);
    let th0 = 80f64.to_radians();
    let us = lin(-4.0, 4.0, 9);
    let ths = lin(-0.5 * th0, 0.5 * th0, 61);
    let mesh = grid_mesh(&us, &ths, &|u, th| {
        let r = rm + rho * (u / rho).sin();
        let z = rho * (1.0 - (u / rho).cos());
        let phi = lambda * th;
        // Rotated and shifted off the origin: the fit must not rely on the frame.
        [r * phi.cos() + 3.0, z - 2.0, r * phi.sin() + 1.0]
    });
    let m = ShapeMeasures::measure(&mesh, Span::Arc { opening_rad: th0 }, 1.0 / rho, &[]);
    assert!((m.midline_radius_mm.unwrap() / rm - 1.0).abs() < 1e-9);
    assert!((m.arc_deg.unwrap() / (lambda * 80.0) - 1.0).abs() < 1e-9);
    assert!((m.tube_radius_mm.unwrap() / rho - 1.0).abs() < 1e-12);
    assert_eq!(m.circumradius_mm, None);
    // The swept angle stays right past a half turn.
    let ths = lin(-0.5 * 1.9 * PI, 0.5 * 1.9 * PI, 201);
    let mesh = grid_mesh(&[0.0], &ths, &|_, th| [rm * th.cos(), rm * th.sin(), 0.0]);
    let c = measure::fit_circle(&mesh.positions).unwrap();
    assert!((c.swept_rad / (1.9 * PI) - 1.0).abs() < 1e-9);
}

#[test]
fn regular_polygon_ring_measures_its_circumradius() {
    // A closed midline on a regular pentagon of circumradius 42 whose corners sit at
    // theta = 2 pi k / 5, each side sampled at equal steps in theta.
    let (n, rc) = (5usize, 42.0);
    let per_side = 24;
    let ths: Vec<f64> = (0..n * per_side)
        .map(|i| 2.0 * PI * i as f64 / (n * per_side) as f64)
        .collect();
    let corner = |k: usize| {
        let a = 2.0 * PI * k as f64 / n as f64;
        [rc * a.cos(), rc * a.sin()]
    };
    let mesh = grid_mesh(&[-1.0, 0.0, 1.0], &ths, &|u, th| {
        let k = (th / (2.0 * PI / n as f64)).floor() as usize;
        let f = th / (2.0 * PI / n as f64) - k as f64;
        let (a, b) = (corner(k % n), corner((k + 1) % n));
        [
            a[0] + f * (b[0] - a[0]) + u,
            a[1] + f * (b[1] - a[1]),
            10.0 * u,
        ]
    });
    let corners: Vec<f64> = (0..n).map(|k| 2.0 * PI * k as f64 / n as f64).collect();
    let m = ShapeMeasures::measure(&mesh, Span::Closed, 0.2, &corners);
    assert!((m.circumradius_mm.unwrap() / rc - 1.0).abs() < 1e-9);
    assert_eq!(m.arc_deg, None);
    // The flat sides pull the best-fit circle inside the corners.
    assert!(m.midline_radius_mm.unwrap() < rc);
    // Without corners there is nothing to measure.
    let m = ShapeMeasures::measure(&mesh, Span::Closed, 0.2, &[]);
    assert_eq!(m.circumradius_mm, None);
}

fn design_cmd(target: &str, dir: &Path) -> std::process::Output {
    let file = dir.join("target.toml");
    std::fs::write(&file, target).unwrap();
    std::process::Command::new(common::bin())
        .args(["design", file.to_str().unwrap(), "--json", "-o"])
        .arg(dir.join("out"))
        .current_dir(common::root())
        .output()
        .unwrap()
}

/// `ribbonfab predict SPEC [extra]`'s stdout; the command must succeed.
fn predict_stdout(spec: &Path, extra: &[&str]) -> Vec<u8> {
    let out = std::process::Command::new(common::bin())
        .arg("predict")
        .arg(spec)
        .args(extra)
        .current_dir(common::root())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn predict_json(spec: &Path) -> serde_json::Value {
    serde_json::from_slice(&predict_stdout(spec, &["--json"])).unwrap()
}

fn predict_text(spec: &Path) -> String {
    String::from_utf8(predict_stdout(spec, &[])).unwrap()
}

#[test]
fn torus_design_meets_its_target_in_a_separate_predict() {
    let dir = common::tempdir("design-torus");
    let out = design_cmd(
        "name = \"t40\"\n[target]\nshape = \"torus\"\nmidline_radius_mm = 40.0\ntube_radius_mm = 6.0\narc_deg = 90.0\n[make]\nroute = \"print\"\n[limits]\nmax_width_mm = 30.0\nthickness_mm = [0.2, 0.6]\n[solver]\ntarget_triangles = 1200\n",
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "target",
        "spec",
        "predicted",
        "error",
        "forward_solves",
        "wall_s",
    ] {
        assert!(doc.get(key).is_some(), "missing {key}");
    }
    let out_dir = dir.join("out");
    for f in [
        "spec.toml",
        "t40.gcode",
        "prediction.json",
        "report.md",
        "design.json",
    ] {
        assert!(out_dir.join(f).is_file(), "missing {f}");
    }
    // The forward command alone, on the written spec, meets the target.
    let p = predict_json(&out_dir.join("spec.toml"));
    let get = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("no {k}"));
    assert!(
        (get("midline_radius_mm") / 40.0 - 1.0).abs() < 0.01,
        "{}",
        p["midline_radius_mm"]
    );
    assert!(
        (get("arc_deg") / 90.0 - 1.0).abs() < 0.01,
        "{}",
        p["arc_deg"]
    );
    assert!(
        (get("tube_radius_mm") / 6.0 - 1.0).abs() < 0.05,
        "{}",
        p["tube_radius_mm"]
    );
    assert_eq!(p["regime"], "toroidal");
    // The text table carries the same shape measures, one row each where they apply.
    let text = predict_text(&out_dir.join("spec.toml"));
    for (label, key) in [
        ("midline radius (mm)", "midline_radius_mm"),
        ("arc (deg)", "arc_deg"),
        ("tube radius (mm)", "tube_radius_mm"),
    ] {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{label}: ")))
            .unwrap_or_else(|| panic!("no {label} row in\n{text}"));
        let v: f64 = line[label.len() + 2..].trim().parse().unwrap();
        assert!((v - get(key)).abs() <= 5e-4, "{line} against {}", p[key]);
    }
    assert!(!text.contains("circumradius (mm)"), "{text}");
    // The G-code's layers are the spec's: its thickness is within the limits.
    let t = get("thickness_mm");
    assert!((0.2..=0.6).contains(&t), "{t}");
}

fn assert_refused(target: &str, tag: &str, limit: &str) {
    let dir = common::tempdir(tag);
    let out = design_cmd(target, &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains(limit), "{err}");
    assert!(err.contains("nearest feasible"), "{err}");
    assert!(!dir.join("out").exists(), "something was written");
}

#[test]
fn infeasible_targets_name_the_binding_limit_and_write_nothing() {
    assert_refused(
        "[target]\nshape = \"polygon\"\nsides = 2\ncircumradius_mm = 40.0\n",
        "design-2",
        "target.sides",
    );
    assert_refused(
        "[target]\nshape = \"polygon\"\nsides = 6\ncircumradius_mm = 150.0\n",
        "design-bed",
        "bed",
    );
    assert_refused(
        "[target]\nshape = \"polygon\"\nsides = 6\ncircumradius_mm = 50.0\n[limits]\nmax_width_mm = 5.0\n",
        "design-width",
        "limits.max_width_mm",
    );
    assert_refused(
        "[target]\nshape = \"torus\"\nmidline_radius_mm = 40.0\ntube_radius_mm = 400.0\narc_deg = 90.0\n[limits]\nthickness_mm = [0.2, 0.6]\n",
        "design-tube",
        "limits.thickness_mm",
    );
}

#[test]
fn target_errors_name_the_field() {
    let e = Target::parse(
        "[target]\nshape = \"torus\"\ntube_radius_mm = 6.0\narc_deg = 90.0\n",
        "t",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("target.midline_radius_mm"), "{e}");
    let e = Target::parse("[target]\nshape = \"cube\"\n", "t")
        .unwrap_err()
        .to_string();
    assert!(e.contains("target.shape"), "{e}");
    let e = Target::parse(
        "[target]\nshape = \"polygon\"\nsides = 5\ncircumradius_mm = -3.0\n",
        "t",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("target.circumradius_mm"), "{e}");
    // side_mm is the polygon's side: circumradius = side / (2 sin(pi/n)).
    let t = Target::parse(
        "[target]\nshape = \"polygon\"\nsides = 6\nside_mm = 30.0\n",
        "t",
    )
    .unwrap();
    match t.shape {
        ribbonfab::design::target::Shape::Polygon {
            circumradius_mm, ..
        } => {
            assert!((circumradius_mm - 30.0).abs() < 1e-12)
        }
        _ => panic!("not a polygon"),
    }
}

/// Design a `sides`-gon of circumradius `rc` (on `triangles`, else the default mesh) and
/// check the written spec with `predict`: its lowest-energy state found has exactly that
/// many sides, with seeds on both sides of the count tried, and the circumradius is within 3%.
fn polygon_case(sides: u32, rc: f64, triangles: Option<usize>) {
    let dir = common::tempdir(&format!("design-poly{sides}"));
    let mesh = triangles.map_or(String::new(), |n| {
        format!("[solver]\ntarget_triangles = {n}\n")
    });
    let out = design_cmd(
        &format!(
            "name = \"p{sides}\"\n[target]\nshape = \"polygon\"\nsides = {sides}\ncircumradius_mm = {rc}\n[make]\nroute = \"print\"\n{mesh}"
        ),
        &dir,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The design's claim is the nominal prediction; the range's ends are other ribbons.
    let p: serde_json::Value = serde_json::from_slice(&predict_stdout(
        &dir.join("out").join("spec.toml"),
        &["--json", "--no-range"],
    ))
    .unwrap();
    assert_eq!(p["regime"], "faceted");
    assert_eq!(p["facets"], sides);
    // The kept solution is the lowest of the distinct states found, and seeds with fewer
    // and with more sides were tried (the edge rule's promise: not the edge of the range).
    assert_eq!(p["states"][0]["facets"], sides);
    let seeded: Vec<u32> = p["attempts"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|a| {
            a["initial"]
                .as_str()?
                .strip_prefix("polygon=")?
                .parse()
                .ok()
        })
        .collect();
    assert!(
        seeded.iter().any(|&m| m < sides) && seeded.iter().any(|&m| m > sides),
        "{seeded:?}"
    );
    let spec = std::fs::read_to_string(dir.join("out").join("spec.toml")).unwrap();
    assert_eq!(
        spec.contains("target_triangles"),
        triangles.is_some(),
        "{spec}"
    );
    let c = p["circumradius_mm"].as_f64().unwrap();
    assert!((c / rc - 1.0).abs() < 0.03, "{c}");
}

#[test]
fn square_design_has_four_sides_and_its_circumradius() {
    polygon_case(4, 30.0, Some(1000));
}

#[test]
fn pentagon_heptagon_and_octagon_designs_have_their_sides_and_circumradius() {
    for (n, rc) in [(5, 60.0), (7, 60.0), (8, 80.0)] {
        polygon_case(n, rc, None);
    }
}

#[test]
#[ignore = "faceted forward solves take minutes; docs/design.md has the command"]
fn hexagon_and_coarse_mesh_designs_have_their_sides_and_circumradius() {
    polygon_case(6, 60.0, None);
    for n in [5, 7] {
        polygon_case(n, 60.0, Some(1000));
    }
}

/// After its first round a polygon's search moves R/w alone: the ring for another count
/// keeps kappa w and, where its layers' strain range reaches the new kappa, the bilayer; its
/// re-solved active strain gives the ring's kappa (Timoshenko, as the print plan computes
/// it).
#[test]
fn the_polygon_search_holds_kappa_w_and_the_bilayer() {
    use ribbonfab::design::{correct, guess, Designer};
    use ribbonfab::print::plan::bilayer_kappa_per_mm;
    use ribbonfab::profile::ProfileSet;
    let text =
        std::fs::read_to_string(common::root().join("examples/designs/octagon.toml")).unwrap();
    let target = Target::parse(&text, "octagon.toml").unwrap();
    let profiles = ProfileSet::bundled();
    let d = Designer::new(&target, &profiles).unwrap();
    let passive = profiles.material("pla").unwrap().passive_strain.unwrap();
    let (first, s) = correct::ring(&d, 8, 80.0, 6.0, 80.0).unwrap();
    let kw0 = first.kappa_per_mm * first.width_mm;
    // A wider ring has a smaller kappa: the first stack's layers may need a thicker split.
    let (p, s) = correct::ring_held(&d, 8, 80.0, 5.6, 80.0, (&first, s.as_ref())).unwrap();
    let s = s.unwrap();
    for (sides, (q, t)) in [5.6, 5.8, 6.4].map(|n| {
        (
            n,
            correct::ring_held(&d, 8, 80.0, n, 80.0, (&p, Some(&s))).unwrap(),
        )
    }) {
        let t = t.unwrap();
        let rw = q.mid_radius_mm / q.width_mm;
        assert!((rw / guess::r_over_w(sides) - 1.0).abs() < 1e-12, "{rw}");
        let kw = q.kappa_per_mm * q.width_mm;
        assert!((kw / kw0 - 1.0).abs() < 1e-12, "{kw} {kw0}");
        assert_eq!(t.thickness_mm, s.thickness_mm, "{sides}");
        let k = bilayer_kappa_per_mm(
            t.passive_layer_mm,
            passive,
            t.active_layers as f64 * t.active_layer_mm,
            t.active_strain,
        );
        assert!(
            (k / q.kappa_per_mm - 1.0).abs() < 1e-9,
            "{k} {}",
            q.kappa_per_mm
        );
    }
}
