//! Spec parsing and validation: good specs give the right typed values; every bad value is
//! refused with a message naming the key.

use ribbonfab::spec::{Span, Spec};
use ribbonfab::Error;

const GOOD: &str = r#"
[ribbon]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 180.0
thickness_mm = 0.25
kappa_per_mm = 0.157
poisson = 0.36
[print]
printer = "prusa-mk3s"
material = "pla"
passive_layer_mm = 0.15
active_layer_mm = 0.05
active_layers = 2
centre_mm = [125.0, 105.0]
"#;

#[test]
fn good_spec_parses_to_typed_values() {
    let (s, warnings) = Spec::from_str_with_warnings(GOOD, "good").unwrap();
    assert_eq!(s.ribbon.mid_radius_mm, 60.0);
    assert_eq!(s.ribbon.width_mm, 10.0);
    match s.ribbon.span {
        Span::Arc { opening_rad } => assert!((opening_rad - std::f64::consts::PI).abs() < 1e-12),
        _ => panic!("expected an arc"),
    }
    assert!((s.ribbon.kappa_w() - 1.57).abs() < 1e-12);
    let p = s.print.unwrap();
    assert_eq!(p.active_layers, Some(2));
    assert_eq!(p.centre_mm, Some([125.0, 105.0]));
    assert!(warnings.is_empty(), "{warnings:?}");
}

#[test]
fn kappa_w_and_closed_are_accepted() {
    let s = Spec::parse(
        "[ribbon]\nmid_radius_mm = 30\nwidth_mm = 6\nclosed = true\nkappa_w = 3.0\nthickness_mm = 0.1\n",
    )
    .unwrap();
    assert_eq!(s.ribbon.span, Span::Closed);
    assert!((s.ribbon.kappa_per_mm - 0.5).abs() < 1e-12);
}

#[test]
fn thickness_disagreeing_with_layers_warns_naming_both() {
    let text = GOOD.replace("thickness_mm = 0.25", "thickness_mm = 0.4");
    let (_, warnings) = Spec::from_str_with_warnings(&text, "t").unwrap();
    assert_eq!(warnings.len(), 1);
    let w = &warnings[0].0;
    assert!(
        w.contains("thickness_mm = 0.4") && w.contains("0.250"),
        "{w}"
    );
}

/// (replacement applied to GOOD, text the error must contain)
const BAD: &[(&str, &str, &str)] = &[
    ("width_mm = 10.0", "width_mm = 120.0", "ribbon.width_mm"),
    ("width_mm = 10.0", "width_mm = 0.0", "ribbon.width_mm"),
    ("width_mm = 10.0", "width_mm = -3.0", "ribbon.width_mm"),
    ("width_mm = 10.0", "width_mm = nan", "ribbon.width_mm"),
    (
        "opening_deg = 180.0",
        "opening_deg = 400.0",
        "ribbon.opening_deg",
    ),
    (
        "opening_deg = 180.0",
        "opening_deg = 0.0",
        "ribbon.opening_deg",
    ),
    (
        "opening_deg = 180.0",
        "opening_deg = 180.0\nclosed = true",
        "ribbon.closed",
    ),
    ("opening_deg = 180.0", "", "ribbon.opening_deg"),
    (
        "mid_radius_mm = 60.0",
        "mid_radius_mm = inf",
        "ribbon.mid_radius_mm",
    ),
    ("mid_radius_mm = 60.0", "", "ribbon.mid_radius_mm"),
    (
        "kappa_per_mm = 0.157",
        "kappa_per_mm = -0.1",
        "ribbon.kappa_per_mm",
    ),
    (
        "kappa_per_mm = 0.157",
        "kappa_per_mm = 0.157\nkappa_w = 1.57",
        "ribbon.kappa_w",
    ),
    (
        "kappa_per_mm = 0.157",
        "kappa_per_mm = 5.0",
        "ribbon.kappa_per_mm",
    ),
    ("kappa_per_mm = 0.157", "", "ribbon.kappa_per_mm"),
    ("poisson = 0.36", "poisson = 0.7", "ribbon.poisson"),
    (
        "thickness_mm = 0.25",
        "thickness_mm = 0.0",
        "ribbon.thickness_mm",
    ),
    (
        "active_layers = 2",
        "active_layers = 0",
        "print.active_layers",
    ),
    ("active_layers = 2", "active_layers = 2.5", "active_layers"),
    (
        "centre_mm = [125.0, 105.0]",
        "centre_mm = [125.0]",
        "print.centre_mm",
    ),
    (
        "passive_layer_mm = 0.15",
        "passive_layer_mm = -0.15",
        "print.passive_layer_mm",
    ),
    (
        "printer = \"prusa-mk3s\"",
        "printer = \"../etc/passwd\"",
        "print.printer",
    ),
    (
        "poisson = 0.36",
        "poisson = 0.36\ncolour = \"red\"",
        "colour",
    ),
    ("[print]", "[printt]", "printt"),
    ("width_mm = 10.0", "width_mm = \"ten\"", "width_mm"),
];

#[test]
fn bad_specs_are_refused_naming_the_key() {
    assert!(BAD.len() >= 15);
    for (from, to, needle) in BAD {
        assert!(
            GOOD.contains(from),
            "table entry {from:?} does not match GOOD"
        );
        let text = GOOD.replacen(from, to, 1);
        let err = Spec::from_str_with_warnings(&text, "bad.toml").expect_err(to);
        let msg = err.to_string();
        assert!(
            msg.contains(needle),
            "for {to:?}: message {msg:?} does not name {needle:?}"
        );
        match err {
            Error::Parse { .. }
            | Error::Invalid { .. }
            | Error::Missing { .. }
            | Error::Conflict { .. } => {}
            other => panic!("unexpected error kind {other:?}"),
        }
    }
}

#[test]
fn truncated_toml_is_a_parse_error_with_a_line() {
    let cut = &GOOD[..GOOD.find("kappa_per_mm").unwrap() + 8];
    let err = Spec::parse(cut).unwrap_err().to_string();
    assert!(err.contains("line"), "{err}");
}

/// Every bundled example loads as what its folder says it is: ribbon specs in `examples/`,
/// scenes in `examples/scenes/`, sweeps in `examples/sweeps/`. A sweep's name is its file
/// stem, so `ribbonfab sweep examples/sweeps/X.toml -o out/X` writes `out/X/X.csv`, the path
/// docs/calibration.md merges.
#[test]
fn every_bundled_example_loads() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let tomls = |dir: &std::path::Path| -> Vec<std::path::PathBuf> {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        v.sort();
        v
    };
    let specs = tomls(&root);
    assert!(specs.len() >= 3, "{specs:?}");
    for p in &specs {
        Spec::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    let scenes = tomls(&root.join("scenes"));
    assert!(scenes.len() >= 3, "one scene per regime: {scenes:?}");
    for p in &scenes {
        ribbonfab::scene::Scene::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    let sweeps = tomls(&root.join("sweeps"));
    assert!(!sweeps.is_empty());
    for p in &sweeps {
        let text = std::fs::read_to_string(p).unwrap();
        let s = ribbonfab::sweep::grid::Sweep::parse(&text, &p.display().to_string())
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(!s.points.is_empty(), "{}: no point", p.display());
        assert_eq!(s.name, p.file_stem().unwrap().to_str().unwrap());
    }
}
