//! The prediction over a material's strain uncertainty: the kappa range is Timoshenko's at
//! the range's ends, each end is the prediction of that strain, and the nominal entry is the
//! record itself.

use crate::common;
use ribbonfab::commands::{self, Context};
use ribbonfab::predict::uncertainty::{self, SPAN_STANDARD_ERRORS};
use ribbonfab::predict::{inputs, predict, Record};
use ribbonfab::print::plan::bilayer_kappa_per_mm;
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;

const SE: f64 = 0.01;

fn spec_text(material: &str) -> String {
    format!(
        "name = \"unc\"\n[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\nkappa_per_mm = 0.157\npoisson = 0.36\n\
         [print]\nprinter = \"prusa-mk3s\"\nmaterial = \"{material}\"\npassive_layer_mm = 0.15\nactive_layer_mm = 0.05\n\
         [solver]\ntarget_triangles = 400\n"
    )
}

/// A folder with a spec and a calibrated PLA profile whose active strain has standard error
/// `SE`.
fn setup(tag: &str) -> std::path::PathBuf {
    let dir = common::tempdir(tag);
    std::fs::create_dir_all(dir.join("profiles/materials")).unwrap();
    let base = std::fs::read_to_string(common::root().join("profiles/materials/pla.toml")).unwrap();
    std::fs::write(
        dir.join("profiles/materials/pla-se.toml"),
        format!("{base}\nactive_strain_se = {SE}\n"),
    )
    .unwrap();
    std::fs::write(dir.join("unc.toml"), spec_text("pla-se")).unwrap();
    dir
}

fn json_record(dir: &std::path::Path) -> Record {
    let out = commands::predict::run_with(&dir.join("unc.toml"), None, true, &Context::default())
        .unwrap();
    serde_json::from_str(&out.summary[0]).unwrap()
}

#[test]
fn the_kappa_range_is_timoshenkos_at_two_standard_errors() {
    let dir = setup("uncertainty-se");
    let r = json_record(&dir);
    let u = r
        .uncertainty
        .clone()
        .expect("a profile with active_strain_se has a range");
    // The pla profile: passive -0.05, active -0.10; the layers are the nominal choice.
    let n = ((r.thickness_mm - 0.15) / 0.05).round();
    let d = SPAN_STANDARD_ERRORS * SE;
    for (k, ea) in [-0.10 + d, -0.10, -0.10 - d].iter().enumerate() {
        let want = bilayer_kappa_per_mm(0.15, -0.05, n * 0.05, *ea);
        assert!(
            (u.kappa_per_mm[k] - want).abs() < 1e-12,
            "{k}: {} vs {want}",
            u.kappa_per_mm[k]
        );
        assert!((u.active_strain[k] - ea).abs() < 1e-12);
    }
    // The nominal entry is the record's own prediction.
    assert_eq!(u.kappa_per_mm[1], r.kappa.used_per_mm[1]);
    assert_eq!(u.overcurvature[1], r.overcurvature);
    assert_eq!(u.facets[1], r.facets);
    assert_eq!(u.regimes[1], r.regime);
    // The high end is what a prediction at that strain gives ...
    let mut spec = Spec::parse(&spec_text("pla-se")).unwrap();
    let print = spec.print.as_mut().unwrap();
    print.active_strain = Some(-0.10 - d);
    // The same G-code: the nominal plan's layers, whatever the strain would choose.
    print.active_layers = Some(n as u32);
    let profiles = ProfileSet::new(Some(&dir.join("profiles")), None);
    let (mut i, _) = inputs(&spec, &profiles).unwrap();
    // ... on the nominal solve's mesh, from its starts.
    let nominal = Spec::parse(&spec_text("pla-se")).unwrap();
    let (n_in, _) = inputs(&nominal, &profiles).unwrap();
    i.options = n_in.options.clone();
    i.candidates = n_in.candidates.clone();
    i.fallback = n_in.fallback;
    let high = predict(&i, None).unwrap().record;
    assert_eq!(high.triangles, r.triangles);
    assert_eq!(u.overcurvature[2], high.overcurvature);
    assert_eq!(u.regimes[2], high.regime);
    let text = uncertainty::lines(&u).join("\n");
    let said = if u.regime_can_change() {
        "regime can change"
    } else {
        "regime stays the same"
    };
    assert!(text.contains(said), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_bundled_pla_range_runs_from_its_nominal_strain_to_the_papers_most_negative() {
    let spec = Spec::parse(&spec_text("pla")).unwrap();
    let r = uncertainty::strain_range(&spec, &ProfileSet::bundled())
        .unwrap()
        .expect("the bundled PLA states a range");
    assert_eq!(r.active_strain, [-0.10, -0.10, -0.30]);
    assert!(r.source.contains("active_strain_min"), "{}", r.source);
}

#[test]
fn a_target_route_has_no_range() {
    let spec = Spec::parse(
        "[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\nkappa_per_mm = 0.157\nthickness_mm = 0.45\npoisson = 0.36\n",
    )
    .unwrap();
    assert!(uncertainty::strain_range(&spec, &ProfileSet::bundled())
        .unwrap()
        .is_none());
}
