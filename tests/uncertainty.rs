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

/// The cut route: a calibrated latex profile's `curvature_gain_factor_se` spans two
/// standard errors of the gain either side on the same strips (one pre-stretch), so kappa
/// scales with the gain and lambda grows with it (eq. lambda); the bundled latex profile
/// states no uncertainty, so its cut has no range.
#[test]
fn a_calibrated_latex_gain_gives_the_cut_route_a_kappa_range() {
    let dir = common::tempdir("uncertainty-latex");
    std::fs::create_dir_all(dir.join("profiles/materials")).unwrap();
    let base =
        std::fs::read_to_string(common::root().join("profiles/materials/latex.toml")).unwrap();
    std::fs::write(
        dir.join("profiles/materials/latex-cal.toml"),
        format!("{base}\ncurvature_gain_factor = 0.9\ncurvature_gain_factor_se = 0.05\n"),
    )
    .unwrap();
    let text = "name = \"unc\"\n[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\nkappa_per_mm = 0.157\n\
                [cut]\nlaser = \"generic\"\nactive = \"latex-cal\"\npassive = \"latex\"\nr_min_mm = 50.0\nr_max_mm = 70.0\n\
                [solver]\ntarget_triangles = 400\n";
    std::fs::write(dir.join("unc.toml"), text).unwrap();
    let r = json_record(&dir);
    let u = r
        .uncertainty
        .clone()
        .expect("a latex profile with curvature_gain_factor_se has a range");
    let g = u
        .curvature_gain_factor
        .expect("the cut route's range is the gain's");
    let d = SPAN_STANDARD_ERRORS * 0.05;
    for (k, want) in [0.9 - d, 0.9, 0.9 + d].iter().enumerate() {
        assert!((g[k] - want).abs() < 1e-12, "{k}: gain {}", g[k]);
        let ratio = u.kappa_per_mm[k] / u.kappa_per_mm[1];
        assert!(
            (ratio - g[k] / g[1]).abs() < 1e-12,
            "{k}: kappa ratio {ratio}"
        );
    }
    // One pre-stretch for the three: the cut files are the same.
    let spec = Spec::parse(text).unwrap();
    let profiles = ProfileSet::new(Some(&dir.join("profiles")), None);
    let eps0 = ribbonfab::cut::latex_curvature(&spec, &profiles)
        .unwrap()
        .profile
        .eps0;
    assert_eq!(u.active_strain, [eps0; 3]);
    assert_eq!(u.kappa_per_mm[1], r.kappa.used_per_mm[1]);
    assert_eq!(u.overcurvature[1], r.overcurvature);
    let lam = u.overcurvature.map(|l| l.expect("an arc has a lambda"));
    assert!(lam[0] < lam[1] && lam[1] < lam[2], "lambda {lam:?}");
    let (bundled, _) = Spec::load(&common::root().join("examples/latex-half-ring.toml")).unwrap();
    assert!(uncertainty::strain_range(&bundled, &ProfileSet::bundled())
        .unwrap()
        .is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A profile's stated uncertainty that cannot be a range is refused by its field name, not
/// solved into a nonsense range.
#[test]
fn a_range_that_is_not_a_range_is_refused_by_name() {
    let dir = common::tempdir("uncertainty-bad");
    std::fs::create_dir_all(dir.join("profiles/materials")).unwrap();
    let base = std::fs::read_to_string(common::root().join("profiles/materials/pla.toml")).unwrap();
    let profiles = ProfileSet::new(Some(&dir.join("profiles")), None);
    let cases = [
        (
            format!("{base}\nactive_strain_se = -0.01\n"),
            "active_strain_se = -0.01",
        ),
        (
            format!("{base}\nactive_strain_se = 0.01\npassive_strain_se = nan\n"),
            "passive_strain_se = NaN",
        ),
        (
            base.replace("active_strain_min = -0.30", "active_strain_min = 0.30"),
            "active_strain_min..active_strain_max = 0.3..-0.1",
        ),
    ];
    for (text, field) in cases {
        std::fs::write(dir.join("profiles/materials/pla-bad.toml"), text).unwrap();
        let spec = Spec::parse(&spec_text("pla-bad")).unwrap();
        let err = uncertainty::strain_range(&spec, &profiles)
            .expect_err("a bad range is refused")
            .to_string();
        assert!(err.contains(field) && err.contains("pla-bad"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

mod charts {
    use ribbonfab::predict::uncertainty::Uncertainty;
    use ribbonfab::report::charts::{
        lambda_axes, lambda_chart_with_ranges, phase_axes, phase_chart_with_ranges, Point, Range,
        RANGE_COLOUR,
    };
    use ribbonfab::theory::transitions::{Calibration, Regime};

    /// The pla-half-ring's range: R = 60, w = 10, t = 0.45 mm, kappa 0.148 .. 0.148 .. 0.741.
    fn range() -> (Point, Range, Uncertainty) {
        let k = [0.1481, 0.1481, 0.7407];
        let u = Uncertainty {
            source: "test".into(),
            active_strain: [-0.10, -0.10, -0.30],
            curvature_gain_factor: None,
            kappa_per_mm: k,
            overcurvature: [Some(1.056), Some(1.056), Some(1.273)],
            facets: [None, None, None],
            regimes: [Regime::Toroidal, Regime::Toroidal, Regime::Intermediate],
            overcurvature_of_states: [None; 3],
            triangles: [3500; 3],
            iterations: [4, 4, 84],
            starts: Default::default(),
            estimated_error_overcurvature: [None; 3],
        };
        let nominal = Point {
            kappa_w: k[1] * 10.0,
            rtk2: 60.0 * 0.45 * k[1] * k[1],
            lambda: Some(1.056),
            regime: Some(Regime::Toroidal),
            label: "pla-half-ring".into(),
        };
        let r = Range::of(&u, &nominal);
        (nominal, r, u)
    }

    /// The plotting area `[left, top, width, height]` and the points of the polyline drawn in
    /// the range's colour.
    fn parse(svg: &str) -> ([f64; 4], Vec<(f64, f64)>) {
        let doc = roxmltree::Document::parse(svg).unwrap();
        let num =
            |n: &roxmltree::Node, a: &str| -> f64 { n.attribute(a).unwrap().parse().unwrap() };
        let clip = doc
            .descendants()
            .find(|n| n.tag_name().name() == "clipPath")
            .unwrap()
            .first_element_child()
            .unwrap();
        let area = ["x", "y", "width", "height"].map(|a| num(&clip, a));
        let lines: Vec<_> = doc
            .descendants()
            .filter(|n| {
                n.tag_name().name() == "polyline" && n.attribute("stroke") == Some(RANGE_COLOUR)
            })
            .collect();
        assert_eq!(lines.len(), 1, "one range, one line");
        let pts = lines[0]
            .attribute("points")
            .unwrap()
            .split_whitespace()
            .map(|p| {
                let (a, b) = p.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
        (area, pts)
    }

    /// Pixel back to data on an axis `[min, max]` spanning `[p0, p0 + len]` (`flip` for the
    /// vertical axis, which grows upwards).
    fn back(px: f64, p0: f64, len: f64, axis: [f64; 2], log: bool, flip: bool) -> f64 {
        let mut u = (px - p0) / len;
        if flip {
            u = 1.0 - u;
        }
        if log {
            10f64.powf(axis[0].log10() + u * (axis[1].log10() - axis[0].log10()))
        } else {
            axis[0] + u * (axis[1] - axis[0])
        }
    }

    #[test]
    fn the_ends_scale_with_kappa_at_the_same_thickness() {
        let (nominal, r, _) = range();
        let [lo, nom, hi] = r.ends;
        assert_eq!(nom.kappa_w, nominal.kappa_w);
        assert!((hi.kappa_w - 7.407).abs() < 1e-9);
        assert!((hi.rtk2 - 60.0 * 0.45 * 0.7407f64.powi(2)).abs() < 1e-9);
        assert!((lo.rtk2 - nominal.rtk2).abs() < 1e-12);
        assert_eq!(hi.regime, Regime::Intermediate);
    }

    #[test]
    fn the_lambda_chart_draws_the_range_through_its_ends() {
        let (nominal, r, u) = range();
        let points = [nominal];
        let svg = lambda_chart_with_ranges(&points, &[r], &[]);
        let (area, pts) = parse(&svg);
        let [ax, ay] = lambda_axes(&points, &[r]);
        // The high end's kappa w (7.4) lies inside the axis.
        assert!(ax[1] > 7.407);
        assert_eq!(pts.len(), 3);
        for (i, &(px, py)) in pts.iter().enumerate() {
            let kw = back(px, area[0], area[2], ax, false, false);
            let lam = back(py, area[1], area[3], ay, false, true);
            let want_kw = u.kappa_per_mm[i] * 10.0;
            let want_lam = u.overcurvature[i].unwrap();
            // Coordinates are written to 0.01 px.
            assert!(
                (kw - want_kw).abs() < 0.01 * (ax[1] - ax[0]) / area[2] + 1e-9,
                "{i}: kappa w {kw} vs {want_kw}"
            );
            assert!(
                (lam - want_lam).abs() < 0.01 * (ay[1] - ay[0]) / area[3] + 1e-9,
                "{i}: lambda {lam} vs {want_lam}"
            );
        }
        assert!(svg.contains("strain range"), "the range has a legend");
    }

    #[test]
    fn the_phase_diagram_draws_the_ribbon_as_a_segment_from_low_to_high_kappa() {
        let (nominal, r, u) = range();
        let points = [nominal.clone()];
        let cal = Calibration { k: 0.1, band: 2.0 };
        let svg = phase_chart_with_ranges(&cal, &points, &[r]);
        let (area, pts) = parse(&svg);
        let [ax, ay] = phase_axes(&points, &[r]);
        assert_eq!(pts.len(), 2, "a segment");
        for (&(px, py), i) in pts.iter().zip([0, 2]) {
            let x = back(px, area[0], area[2], ax, true, false);
            let y = back(py, area[1], area[3], ay, true, true);
            let k = u.kappa_per_mm[i];
            let (want_x, want_y) = (60.0 * 0.45 * k * k, 10.0 * k);
            // 0.01 px on a log axis is a relative error of ln(max/min) x 0.01 / length.
            let tol = |a: [f64; 2], len: f64| (a[1] / a[0]).ln() * 0.01 / len + 1e-9;
            assert!(
                (x / want_x - 1.0).abs() < tol(ax, area[2]),
                "end {i}: R t kappa^2 {x} vs {want_x}"
            );
            assert!(
                (y / want_y - 1.0).abs() < tol(ay, area[3]),
                "end {i}: kappa w {y} vs {want_y}"
            );
        }
        // The ends are marked in their regimes' colours: orange (intermediate) at the high end.
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let orange = doc
            .descendants()
            .filter(|n| n.tag_name().name() == "circle" && n.attribute("fill") == Some("#ff7f0e"))
            .count();
        assert_eq!(orange, 1);
    }
}

/// The bundled half-ring's spec and profiles, its strain range, its nominal inputs and the
/// range's high end.
struct BundledRange {
    spec: Spec,
    profiles: ProfileSet,
    range: uncertainty::Range,
    nominal: ribbonfab::predict::Inputs,
    high: ribbonfab::predict::Inputs,
}

fn bundled_range() -> BundledRange {
    let (spec, _) = Spec::load(&common::root().join("examples/pla-half-ring.toml")).unwrap();
    let profiles = ProfileSet::bundled();
    let (nominal, _) = inputs(&spec, &profiles).unwrap();
    let range = uncertainty::strain_range(&spec, &profiles)
        .unwrap()
        .unwrap();
    let [_, high] = uncertainty::end_inputs(&spec, &profiles, &range, &nominal).unwrap();
    BundledRange {
        high: high.expect("the bundled PLA's range has a high end"),
        spec,
        profiles,
        range,
        nominal,
    }
}

/// The bundled half-ring's nominal inputs and its strain range's high end.
fn bundled_high_end() -> (ribbonfab::predict::Inputs, ribbonfab::predict::Inputs) {
    let b = bundled_range();
    (b.nominal, b.high)
}

/// The range's high end of the bundled half-ring (kappa w = 7.4, intermediate) solved from
/// the nominal's start (a torus rolled to the end's kappa) on the nominal's mesh against a warm start
/// from the nominal solution (kappa w = 1.48): the nominal shape is nearly flat beside the
/// end's, so continuing from it reaches the end by the flat start's path, to a state of
/// higher energy. Slow; it prints the iterations and wall times of both:
/// `cargo test --release warm_start_against_cold -- --ignored --nocapture`.
#[test]
#[ignore]
fn warm_start_against_cold() {
    use ribbonfab::predict::states::SAME_STATE_RELATIVE;
    use ribbonfab::shell;
    let (nominal, high) = bundled_high_end();
    let mut o = nominal.options.clone();
    o.initial = nominal.candidates[0];
    let t = std::time::Instant::now();
    let nom = shell::solve(&nominal.problem, &o).unwrap();
    println!(
        "nominal: {} it, {:.2} s, lambda {:?}",
        nom.iterations,
        t.elapsed().as_secs_f64(),
        nom.overcurvature
    );
    // The end on the nominal's mesh from the nominal's start, as the range solved it before
    // it took the end's own start.
    let mut oh = nominal.options.clone();
    oh.initial = nominal.candidates[0];
    let t = std::time::Instant::now();
    let cold = shell::solve(&high.problem, &oh).unwrap();
    println!(
        "cold end: {} it, {:.2} s, lambda {:?}, U {}",
        cold.iterations,
        t.elapsed().as_secs_f64(),
        cold.overcurvature,
        cold.energy.total
    );
    let model = shell::build_model(&high.problem, &oh).unwrap();
    let t = std::time::Instant::now();
    let warm = shell::solve_model(&model, nom.state.clone(), &oh, None).unwrap();
    let mid = shell::measure::midline(&model, &warm.state);
    let lam = shell::measure::overcurvature(&mid, std::f64::consts::PI);
    println!(
        "warm end: {} it, {:.2} s, lambda {:?}, U {}",
        warm.iterations,
        t.elapsed().as_secs_f64(),
        lam,
        warm.energy.total
    );
    assert!(cold.converged && warm.converged);
    assert!(
        cold.energy.total <= warm.energy.total * (1.0 + SAME_STATE_RELATIVE),
        "the end's own seed reaches U = {}, the warm start {}",
        cold.energy.total,
        warm.energy.total
    );
}

/// A toroidal end is solved on the error model's mesh for `END_TOLERANCE_OVERCURVATURE`,
/// coarser than the nominal's: its lambda is within that of the same end on a mesh twice
/// as fine as the nominal's, and the end that can facet keeps the nominal mesh.
#[test]
fn a_toroidal_end_on_its_coarser_mesh_is_within_the_stated_accuracy() {
    use ribbonfab::predict::uncertainty::END_TOLERANCE_OVERCURVATURE;
    let dir = setup("uncertainty-coarse-end");
    let profiles = ProfileSet::new(Some(&dir.join("profiles")), None);
    // 8 cells across the width: finer than the 6 the error model needs for 0.5%.
    let text = spec_text("pla-se").replace("target_triangles = 400", "target_triangles = 1500");
    let spec = Spec::parse(&text).unwrap();
    let (nominal, _) = inputs(&spec, &profiles).unwrap();
    let range = uncertainty::strain_range(&spec, &profiles)
        .unwrap()
        .unwrap();
    let ends = uncertainty::end_inputs(&spec, &profiles, &range, &nominal).unwrap();
    for (k, end) in ends.iter().enumerate() {
        let end = end.as_ref().expect("a calibrated range has two ends");
        let c = end
            .accuracy
            .expect("a toroidal end is on the error model's mesh");
        assert_eq!(end.options.mesh_size_mm, Some(c.mesh_size_mm));
        let cheap = predict(end, None).unwrap().record;
        assert!(cheap.converged, "end {k}");
        assert!(
            cheap.triangles < 1500,
            "end {k}: {} triangles",
            cheap.triangles
        );
        let mut fine = end.clone();
        fine.options.mesh_size_mm = Some(10.0 / 16.0);
        fine.options.tolerance = nominal.options.tolerance;
        let full = predict(&fine, None).unwrap().record;
        let (a, b) = (cheap.overcurvature.unwrap(), full.overcurvature.unwrap());
        assert!(
            (a / b - 1.0).abs() <= END_TOLERANCE_OVERCURVATURE,
            "end {k}: lambda {a} on {} triangles against {b} on {}",
            cheap.triangles,
            full.triangles
        );
        assert_eq!(cheap.regime, full.regime, "end {k}");
    }
    // A narrow range (a tenth of the standard error): the ends lie closer to the nominal in
    // eq. lambda than the coarser mesh's error, so they keep the nominal's mesh.
    let base = std::fs::read_to_string(common::root().join("profiles/materials/pla.toml")).unwrap();
    std::fs::write(
        dir.join("profiles/materials/pla-narrow.toml"),
        format!("{base}\nactive_strain_se = {}\n", 0.1 * SE),
    )
    .unwrap();
    let spec = Spec::parse(&text.replace("pla-se", "pla-narrow")).unwrap();
    let (nominal, _) = inputs(&spec, &profiles).unwrap();
    let range = uncertainty::strain_range(&spec, &profiles)
        .unwrap()
        .unwrap();
    for end in uncertainty::end_inputs(&spec, &profiles, &range, &nominal).unwrap() {
        let end = end.unwrap();
        assert!(uncertainty::end_tolerance(&end, &nominal) < END_TOLERANCE_OVERCURVATURE);
        assert_eq!(end.options, nominal.options);
    }
    // The bundled PLA's high end (kappa w = 7.4) can facet: no lambda accuracy is promised
    // for it (`the_bundled_high_end_shows_its_regime_from_the_flat_start`).
    let (spec, _) = Spec::load(&common::root().join("examples/pla-half-ring.toml")).unwrap();
    let bundled = ProfileSet::bundled();
    let (nominal, _) = inputs(&spec, &bundled).unwrap();
    let range = uncertainty::strain_range(&spec, &bundled).unwrap().unwrap();
    let [low, high] = uncertainty::end_inputs(&spec, &bundled, &range, &nominal).unwrap();
    assert!(
        low.is_none(),
        "the bundled range starts at its nominal strain"
    );
    let high = high.unwrap();
    assert!(uncertainty::end_mesh(&high, &nominal).is_none());
    assert!(high.accuracy.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The bundled half-ring's high end (kappa w = 7.4, intermediate) on meshes of 300 to 3500
/// triangles from its torus seed, and each solve carried onto the next finer mesh
/// ([`ribbonfab::shell::prolong`]): lambda and U differ from mesh to mesh by far more than
/// the 0.5% a coarser end would promise (different states, not one state's discretisation
/// error): no mesh gives that end a lambda to an accuracy. Slow; it prints the
/// triangles, iterations, factorisations, lambda, U and wall time of each:
/// `cargo test --release --test tests intermediate_end_by_mesh -- --ignored --nocapture`.
#[test]
#[ignore]
fn intermediate_end_by_mesh() {
    use ribbonfab::shell;
    let (_, high) = bundled_high_end();
    let mut previous: Option<(shell::model::Model, Vec<f64>)> = None;
    let mut lambdas = Vec::new();
    for n in [300, 500, 800, 1200, 2000, 3500] {
        let mut o = high.options.clone();
        o.initial = ribbonfab::spec::Initial::Toroidal;
        o.target_triangles = n;
        let t = std::time::Instant::now();
        let s = shell::solve(&high.problem, &o).unwrap();
        println!(
            "seed: {} triangles, {} it, {} factorisations, converged {}, lambda {:?}, U {:.4e}, {:.2} s",
            s.triangles,
            s.iterations,
            s.timings.factorisations,
            s.converged,
            s.overcurvature,
            s.energy.total,
            t.elapsed().as_secs_f64()
        );
        lambdas.push(s.overcurvature.unwrap());
        let model = shell::build_model(&high.problem, &o).unwrap();
        if let Some((coarse, q)) = &previous {
            let q0 = shell::prolong::prolong(coarse, q, &model);
            let t = std::time::Instant::now();
            let w = shell::solve_model(&model, q0, &o, None).unwrap();
            let mid = shell::measure::midline(&model, &w.state);
            println!(
                "  from the coarser solve: {} it, {} factorisations, converged {}, lambda {:?}, U {:.4e}, {:.2} s",
                w.iterations,
                w.timings.factorisations,
                w.converged,
                shell::measure::overcurvature(&mid, std::f64::consts::PI),
                w.energy.total,
                t.elapsed().as_secs_f64()
            );
        }
        previous = Some((model, s.state));
    }
    let hi = lambdas.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = lambdas.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        hi / lo - 1.0 > 0.005,
        "lambda {lo} .. {hi} across the meshes"
    );
}

/// The bundled half-ring's range ends in the intermediate band (kappa w = 7.4) where the
/// nominal is toroidal: the high end is solved from its flat start alone on the coarse
/// intermediate mesh (6 cells across), and reports the regime and facets that the end's full
/// nucleation set finds on the same mesh (every start agrees there), with a lambda the
/// summary calls one state's.
#[test]
fn the_bundled_high_end_shows_its_regime_from_the_flat_start() {
    use ribbonfab::predict::uncertainty::INTERMEDIATE_END_ACROSS;
    use ribbonfab::spec::Initial;
    use ribbonfab::theory::transitions::Regime;
    let BundledRange {
        spec,
        profiles,
        range,
        nominal,
        high,
    } = bundled_range();
    assert_eq!(high.candidates, vec![Initial::Flat]);
    assert_eq!(
        (high.fallback, high.extra_seeds),
        (Some(Initial::Overcurved), 0)
    );
    let p = &high.problem;
    let length = p.mid_radius_mm * p.span.angle_rad();
    let across = |o: &ribbonfab::shell::SolveOptions| {
        ribbonfab::shell::mesh::resolution(
            p.width_mm,
            length,
            o.target_triangles,
            o.mesh_size_mm,
            o.min_across,
            false,
        )
        .0
    };
    assert_eq!(across(&high.options), INTERMEDIATE_END_ACROSS);
    assert!(across(&nominal.options) > INTERMEDIATE_END_ACROSS);
    let (p_nom, u) = uncertainty::with_range(&spec, &profiles, &range, &nominal, || {
        predict(&nominal, None)
    })
    .unwrap();
    assert_eq!(
        u.regimes,
        [Regime::Toroidal, Regime::Toroidal, Regime::Intermediate]
    );
    assert_eq!(u.facets, [None; 3]);
    assert_eq!(u.starts[2], vec!["flat".to_string()]);
    assert_eq!(u.starts[1], vec!["toroidal".to_string()]);
    assert!(u.triangles[2] < u.triangles[1]);
    assert_eq!(u.estimated_error_overcurvature[2], None);
    // The end overcurves more than the nominal does (eq. lambda grows with kappa w).
    assert!(u.overcurvature[2].unwrap() > p_nom.record.overcurvature.unwrap());
    // The end's own nucleation set (flat, pre-overcurved, polygons) on the same mesh: its
    // lowest state, and every other, is in the same regime with the same facets.
    let mut full = high.clone();
    full.candidates = ribbonfab::predict::nucleation_candidates(&high.analytic, p.span).0;
    assert!(full.candidates.len() > 2);
    let all = predict(&full, None).unwrap().record;
    assert_eq!((all.regime, all.facets), (u.regimes[2], u.facets[2]));
    for s in &all.states {
        assert_eq!((s.regime, s.facets), (u.regimes[2], u.facets[2]), "{s:?}");
    }
    let text = uncertainty::lines(&u).join("\n");
    assert!(
        text.contains("high end: intermediate, not faceted, from the flat start")
            && text.contains("not a single number"),
        "{text}"
    );
}

/// A faceted end has no lambda in the range (tubular sections joined at corners), and the
/// summary says so with its facets.
#[test]
fn a_faceted_end_says_lambda_is_not_defined() {
    use ribbonfab::predict::uncertainty::Uncertainty;
    use ribbonfab::theory::transitions::Regime;
    let u = Uncertainty {
        source: "test".into(),
        active_strain: [-0.10, -0.10, -0.30],
        curvature_gain_factor: None,
        kappa_per_mm: [0.1, 0.1, 0.5],
        overcurvature: [Some(1.05), Some(1.05), None],
        overcurvature_of_states: [None; 3],
        facets: [None, None, Some(3)],
        regimes: [Regime::Toroidal, Regime::Toroidal, Regime::Faceted],
        triangles: [3500; 3],
        iterations: [4, 4, 30],
        starts: [vec![], vec![], vec!["flat".into(), "polygon=3".into()]],
        estimated_error_overcurvature: [None; 3],
    };
    let text = uncertainty::lines(&u).join("\n");
    assert!(
        text.contains(
            "high end: faceted, 3 facets, the lowest state of 2 starts (flat, polygon=3)"
        ) && text.contains("lambda is not defined"),
        "{text}"
    );
    assert!(text.contains("lambda 1.050 .. 1.050 .. -"), "{text}");
    assert!(!text.contains("low end"), "{text}");
}
