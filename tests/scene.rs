//! Scenes compute what they ask for and nothing more; predictions are cached by content.

use ribbonfab::scene::{self, Scene};
use std::path::Path;

const RIBBON: &str = r#"
[ribbons.ribbon]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 120.0
thickness_mm = 0.25
kappa_per_mm = 0.157
poisson = 0.36
[ribbons.print]
active_layers = 2
print_speed_mm_s = 50.0
[ribbons.solver]
target_triangles = 300
initial = "flat"
"#;

fn scene(dir: &Path, outputs: &str, body: &str) -> std::path::PathBuf {
    let p = dir.join("scene.toml");
    std::fs::write(
        &p,
        format!("name = \"s\"\noutputs = {outputs}\n[[ribbons]]\nname = \"a\"\n{body}"),
    )
    .unwrap();
    p
}

/// No progress display and only the bundled profiles.
fn quiet() -> scene::Options<'static> {
    scene::Options::default()
}

#[test]
fn cache_reuses_unchanged_solves_and_redoes_changed_ones() {
    let d = crate::common::tempdir("scene-cache");
    let out = d.join("out");
    let p = scene(&d, "[\"predict\", \"gcode\"]", RIBBON);
    let r1 = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!((r1.solves_run, r1.solves_cached), (1, 0));
    let json1 = std::fs::read_to_string(out.join("a/prediction.json")).unwrap();
    // Unchanged: no solve.
    let r2 = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!((r2.solves_run, r2.solves_cached), (0, 1));
    assert_eq!(
        std::fs::read_to_string(out.join("a/prediction.json")).unwrap(),
        json1
    );
    // Print speed only: G-code changes, the prediction is reused.
    let p = scene(
        &d,
        "[\"predict\", \"gcode\"]",
        &RIBBON.replace("print_speed_mm_s = 50.0", "print_speed_mm_s = 40.0"),
    );
    let r3 = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!((r3.solves_run, r3.solves_cached), (0, 1));
    // A solver input (the layers change kappa; the mesh size changes the discretisation).
    let p = scene(
        &d,
        "[\"predict\"]",
        &RIBBON.replace("target_triangles = 300", "target_triangles = 320"),
    );
    let r4 = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!((r4.solves_run, r4.solves_cached), (1, 0));
    let p = scene(
        &d,
        "[\"predict\"]",
        &RIBBON.replace("active_layers = 2", "active_layers = 3"),
    );
    let r5 = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!((r5.solves_run, r5.solves_cached), (1, 0));
}

#[test]
fn cut_only_scene_never_solves() {
    let d = crate::common::tempdir("scene-cut");
    let out = d.join("out");
    let body = r#"
[ribbons.ribbon]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 180.0
kappa_per_mm = 0.157
[ribbons.cut]
r_min_mm = 50.0
r_max_mm = 70.0
"#;
    let p = scene(&d, "[\"cut\"]", body);
    let r = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!((r.solves_run, r.solves_cached), (0, 0));
    for f in ["strips.svg", "strips.dxf", "ribbon.svg", "ribbon.dxf"] {
        assert!(out.join("a").join(f).is_file(), "{f}");
    }
    assert!(
        !out.join(".cache").exists(),
        "a cut-only scene must not touch the solver cache"
    );
}

#[test]
fn report_scene_writes_valid_pictures_and_page() {
    let d = crate::common::tempdir("scene-report");
    let out = d.join("out");
    let p = scene(&d, "[\"report\"]", RIBBON);
    let r = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!(r.solves_run, 1);
    for f in ["shape.svg", "lambda.svg", "phase.svg"] {
        let t = std::fs::read_to_string(out.join("a").join(f)).unwrap();
        let doc = roxmltree::Document::parse(&t).unwrap();
        let w: f64 = doc
            .root_element()
            .attribute("width")
            .unwrap()
            .parse()
            .unwrap();
        assert!(w >= 600.0, "{f} width {w}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert_eq!(html.matches("<svg").count(), 3);
    assert!(
        !html.contains("<script src")
            && !html.contains("src=\"http")
            && !html.contains("href=\"http")
    );
}

#[test]
fn two_pla_ribbons_share_one_bed() {
    let d = crate::common::tempdir("scene-bed");
    let out = d.join("out");
    let body = format!("{RIBBON}\n[[ribbons]]\nname = \"b\"\n{RIBBON}");
    let p = scene(&d, "[\"gcode\"]", &body);
    let r = scene::execute(&Scene::load(&p).unwrap(), &out, &quiet()).unwrap();
    assert_eq!(r.solves_run, 0);
    let g = std::fs::read_to_string(out.join("s.gcode")).unwrap();
    let parsed = ribbonfab::print::parse::parse(&g).unwrap();
    // Both parts are printed: extrusion on both sides of the bed's middle, all on the bed.
    let xs: Vec<f64> = parsed
        .moves
        .iter()
        .filter(|m| m.is_extrusion())
        .map(|m| m.to[0])
        .collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    assert!(lo >= 0.0 && hi <= 250.0, "{lo} {hi}");
    assert!(
        hi - lo > 2.0 * 60.0,
        "two ribbons side by side span {}",
        hi - lo
    );
}

#[test]
fn bad_scenes_are_refused() {
    let d = crate::common::tempdir("scene-bad");
    for (outputs, body, needle) in [
        (
            "[\"gcode\"]",
            RIBBON.replace("[ribbons.print]", "[ribbons.nothing]"),
            "nothing",
        ),
        ("[\"pictures\"]", RIBBON.to_string(), "outputs"),
        ("[]", RIBBON.to_string(), "outputs"),
        ("[\"cut\"]", RIBBON.to_string(), "cut"),
        (
            "[\"predict\"]",
            "spec = \"missing.toml\"".to_string(),
            "missing.toml",
        ),
    ] {
        let p = scene(&d, outputs, &body);
        let e = Scene::load(&p).unwrap_err().to_string();
        assert!(e.contains(needle), "{e} should name {needle}");
    }
}
