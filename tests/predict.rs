//! Predictions users act on: regimes and facet counts of solved ribbons against the paper.

use ribbonfab::predict::{inputs, predict};
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;
use ribbonfab::theory::transitions::Regime;
use ribbonfab::theory::{facet_angle_rad, overcurvature};

fn ring_spec(r_over_w: f64, triangles: usize) -> Spec {
    let w = 10.0;
    Spec::parse(&format!(
        "[ribbon]\nmid_radius_mm = {}\nwidth_mm = {w}\nclosed = true\nthickness_mm = {}\nkappa_w = {}\npoisson = 0.5\n[solver]\ntarget_triangles = {triangles}\nmax_iterations = 400\n",
        r_over_w * w,
        0.005 * w,
        std::f64::consts::PI
    ))
    .unwrap()
}

/// A closed ring in the stretching-dominated regime (t/w = 0.005, kappa w = pi) facets with
/// a number of sides within 1 of 2 pi / theta_c (eq. theta), converged to a strict local
/// minimum; facets nucleate from the faceted seeds the prediction adds by itself.
fn check_ring(r_over_w: f64, triangles: usize) {
    let spec = ring_spec(r_over_w, triangles);
    let (i, _) = inputs(&spec, &ProfileSet::bundled()).unwrap();
    assert!(i.candidates.len() > 1, "a thin ring gets faceted seeds");
    let p = predict(&i, None).unwrap();
    assert!(
        p.record.converged && p.record.stable == Some(true),
        "R/w = {r_over_w}: {} after {} iterations, stable {:?}",
        p.record.stop.as_str(),
        p.record.iterations,
        p.record.stable
    );
    let sides = std::f64::consts::TAU / facet_angle_rad(10.0 * r_over_w, 10.0);
    assert_eq!(
        p.record.regime,
        Regime::Faceted,
        "R/w = {r_over_w}: {:?}",
        p.record
    );
    let n = p.record.facets.unwrap() as f64;
    assert!(
        (n - sides).abs() <= 1.0,
        "R/w = {r_over_w}: {n} facets, eq. theta gives {sides:.2}"
    );
}

#[test]
fn ring_r_over_w_3_facets_as_eq_theta_predicts() {
    check_ring(3.0, 1500);
}

#[test]
fn ring_r_over_w_5_facets_as_eq_theta_predicts() {
    check_ring(5.0, 1500);
}

/// R/w = 10 (7.1 sides predicted) needs the faceted seeds: lobed seeds did not converge in
/// 400 iterations; the 7-sided polygon converges in 135 at this mesh.
#[test]
fn ring_r_over_w_10_facets_as_eq_theta_predicts() {
    check_ring(10.0, 3000);
}

/// Near or in the faceted regime an open arc is also started overcurved (the paper's check),
/// a ring is not (it cannot overcurve in plane). An arc gets polygons of n - 1 to n + 1
/// sides, a ring of n and n + 1: its seed with one side fewer never gave the lowest state.
#[test]
fn faceted_arcs_also_start_overcurved_and_rings_do_not() {
    use ribbonfab::spec::Initial;
    let arc = Spec::parse(
        "[ribbon]\nmid_radius_mm = 100\nwidth_mm = 10\nopening_deg = 180\nthickness_mm = 0.05\nkappa_w = 3.141592653589793\npoisson = 0.5\n",
    )
    .unwrap();
    let (i, _) = inputs(&arc, &ProfileSet::bundled()).unwrap();
    // theta0 / theta_c = 3.57 sides (eq. theta): polygons of 3, 4 and 5.
    let polygons = [3, 4, 5].map(|sides| Initial::Polygon { sides });
    let mut expected = vec![Initial::Flat, Initial::Overcurved];
    expected.extend(polygons);
    assert_eq!(i.candidates, expected);
    let (ring, _) = inputs(&ring_spec(10.0, 3000), &ProfileSet::bundled()).unwrap();
    assert!(!ring.candidates.contains(&Initial::Overcurved));
    assert_eq!(ring.candidates[0], Initial::Flat);
    // 2 pi / theta_c = 7.14 sides: polygons of 7 and 8.
    let mut expected = vec![Initial::Flat];
    expected.extend([7, 8].map(|sides| Initial::Polygon { sides }));
    assert_eq!(ring.candidates, expected);
}

/// An intermediate ring's flat start converges: near its minimum the straight true-Hessian
/// steps run along a long curved valley and creep (at 1200 triangles they had not converged
/// after 1500 iterations); bent along their geodesic acceleration, as a closed ring's flat
/// start is, they follow it. The ring (R/w = 10, kappa w = 2, X = R t kappa^2 = 0.56) is
/// toroidal by the transition model, so the flat start is the only one solved.
#[test]
fn an_intermediate_rings_flat_start_converges_along_its_valley() {
    use ribbonfab::spec::Initial;
    let spec = Spec::parse(
        "[ribbon]\nmid_radius_mm = 100\nwidth_mm = 10\nclosed = true\nthickness_mm = 0.140585325\nkappa_w = 2\npoisson = 0.5\n[solver]\ntarget_triangles = 1200\nmax_iterations = 400\n",
    )
    .unwrap();
    let (i, _) = inputs(&spec, &ProfileSet::bundled()).unwrap();
    assert_eq!(i.candidates, vec![Initial::Flat]);
    let p = predict(&i, None).unwrap();
    assert!(
        p.record.converged && p.record.stable == Some(true),
        "{} after {} iterations, stable {:?}",
        p.record.stop.as_str(),
        p.record.iterations,
        p.record.stable
    );
    // Not faceted; the cross-section rolls to about the reference kappa (0.2 /mm).
    assert_ne!(p.record.regime, Regime::Faceted);
    let kappa = p.record.cross_section_curvature_per_mm;
    assert!(
        (kappa - 0.2).abs() < 0.02,
        "cross-section curvature {kappa}"
    );
}

/// The reference half-ring (R = 100, w = 10, t = 0.5, kappa w = pi/2, nu = 0.5) with
/// `solver` appended to its spec, resolved to solve inputs.
fn reference_half_ring(solver: &str) -> ribbonfab::predict::Inputs {
    let spec = Spec::parse(&format!(
        "[ribbon]\nmid_radius_mm = 100\nwidth_mm = 10\nopening_deg = 180\nthickness_mm = 0.5\nkappa_w = 1.5707963267948966\npoisson = 0.5\n{solver}"
    ))
    .unwrap();
    inputs(&spec, &ProfileSet::bundled()).unwrap().0
}

#[test]
fn narrow_thick_ribbon_is_toroidal_with_the_formula_lambda() {
    // R t kappa^2 = 1.2 at kappa w = pi/2: deep in the bending-dominated regime, one solve.
    let i = reference_half_ring("");
    assert_eq!(
        i.candidates,
        vec![ribbonfab::spec::Initial::Toroidal],
        "no nucleation deep in the toroidal regime: one solve from the torus"
    );
    let p = predict(&i, None).unwrap();
    assert_eq!(p.record.attempts.len(), 1);
    assert!(p.record.attempts[0].converged);
    // The same minimum as from flat (the default start), in fewer iterations.
    let f = predict(&reference_half_ring("[solver]\ninitial = \"flat\"\n"), None).unwrap();
    assert!(p.record.iterations < f.record.iterations);
    assert!((p.record.energy.total / f.record.energy.total - 1.0).abs() < 1e-9);
    assert!((p.record.overcurvature.unwrap() / f.record.overcurvature.unwrap() - 1.0).abs() < 1e-7);
    assert_eq!(p.record.regime, Regime::Toroidal);
    assert_eq!(p.record.facets, None);
    let l = p.record.overcurvature.unwrap();
    let f = overcurvature(std::f64::consts::FRAC_PI_2);
    assert!((l / f - 1.0).abs() < 0.005, "lambda {l} vs eq. lambda {f}");
    assert!((p.record.analytic.lambda - f).abs() < 1e-15);
}

#[test]
fn print_route_solves_with_the_kappa_the_layers_give() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/half-ring.toml");
    let (spec, _) = Spec::load(std::path::Path::new(path)).unwrap();
    let (i, warnings) = inputs(&spec, &ProfileSet::bundled()).unwrap();
    let (plan, _) = ribbonfab::print::plan(&spec, &ProfileSet::bundled()).unwrap();
    match i.problem.kappa {
        ribbonfab::shell::Kappa::Constant(k) => assert_eq!(k, plan.kappa_per_mm()),
        other => panic!("{other:?}"),
    }
    assert_eq!(i.problem.thickness_mm, plan.thickness_mm());
    assert!(
        warnings.iter().any(|w| w.contains("from the target")),
        "{warnings:?}"
    );
}

#[test]
fn cut_route_solves_with_the_latex_profile() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/latex-half-ring.toml");
    let (spec, _) = Spec::load(std::path::Path::new(path)).unwrap();
    let (i, _) = inputs(&spec, &ProfileSet::bundled()).unwrap();
    let lc = ribbonfab::cut::latex_curvature(&spec, &ProfileSet::bundled()).unwrap();
    let k = |u: f64| i.problem.kappa.at(60.0, u);
    assert!((k(0.0) - 0.157).abs() < 1e-9, "kappa(R) is the target");
    assert!((k(-5.0) - lc.kappa_per_mm(55.0)).abs() < 1e-15);
    assert!(k(-5.0) > k(0.0) && k(0.0) > k(5.0), "kappa falls like 1/r");
    // Latex's Poisson ratio from the material profile.
    assert_eq!(i.problem.poisson, 0.5);
}

/// The analytic model tells the user which thickness moves the ribbon to another regime: the
/// thresholds are where X = R t kappa^2 crosses X_b and band X_b, so re-evaluating the model
/// just either side of them gives the regimes they name.
#[test]
fn analytic_thickness_thresholds_change_the_regime() {
    use ribbonfab::predict::analytic::analytic;
    use ribbonfab::shell::{Kappa, Problem};
    use ribbonfab::spec::Span;
    let at_t = |thickness_mm: f64| {
        analytic(&Problem {
            mid_radius_mm: 60.0,
            width_mm: 10.0,
            span: Span::Arc {
                opening_rad: std::f64::consts::PI,
            },
            thickness_mm,
            poisson: 0.5,
            kappa: Kappa::Constant(0.2),
        })
    };
    let a = at_t(0.3);
    assert!(a.faceted_below_thickness_mm < a.toroidal_above_thickness_mm);
    let at = |t: f64| at_t(t).regime;
    assert_eq!(at(0.99 * a.faceted_below_thickness_mm), Regime::Faceted);
    assert_eq!(
        at(1.01 * a.faceted_below_thickness_mm),
        Regime::Intermediate
    );
    assert_eq!(
        at(0.99 * a.toroidal_above_thickness_mm),
        Regime::Intermediate
    );
    assert_eq!(at(1.01 * a.toroidal_above_thickness_mm), Regime::Toroidal);
    // The thresholds do not depend on the thickness asked about.
    let b = at_t(0.05);
    assert_eq!(b.faceted_below_thickness_mm, a.faceted_below_thickness_mm);
}

/// A solve cut short by the iteration budget still reports and writes its last state, and
/// the warning names the setting to change.
#[test]
fn unconverged_prediction_names_the_fix_and_still_writes_the_mesh() {
    use ribbonfab::commands::{predict, Context};
    let d = crate::common::tempdir("predict-budget");
    let spec = d.join("budget.toml");
    std::fs::write(
        &spec,
        "name = \"budget\"\n[ribbon]\nmid_radius_mm = 100.0\nwidth_mm = 10.0\nopening_deg = 180.0\nthickness_mm = 0.5\nkappa_w = 1.5\npoisson = 0.5\n[solver]\ntarget_triangles = 300\nmax_iterations = 2\n",
    )
    .unwrap();
    let out = d.join("out");
    let ctx = Context {
        profiles_dir: None,
        quiet: true,
    };
    let o = predict::run(&spec, Some(&out), &ctx).unwrap();
    let w = o.warnings.join("\n");
    assert!(w.contains("max_iterations"), "{w}");
    assert!(w.contains("raise solver.max_iterations (now 2)"), "{w}");
    let ply = std::fs::read_to_string(out.join("budget.ply")).unwrap();
    assert!(ply.starts_with("ply"), "{}", &ply[..20]);
    assert!(out.join("budget.obj").exists());
}

/// A toroidal-regime arc starts from the torus; when that start does not converge, the
/// prediction solves from flat as well and keeps the better of the two.
#[test]
fn an_unconverged_torus_start_falls_back_to_flat() {
    let tried = |solver: &str| {
        let p = predict(&reference_half_ring(solver), None).unwrap();
        assert!(p.record.attempts.iter().all(|a| !a.converged));
        p.record
            .attempts
            .iter()
            .map(|a| ribbonfab::predict::record::initial_name(&a.initial))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        reference_half_ring("").candidates,
        vec![ribbonfab::spec::Initial::Toroidal]
    );
    assert_eq!(
        tried("[solver]\nmax_iterations = 2\n"),
        ["toroidal", "flat"]
    );
    // A spec that names its start gets that start alone.
    assert_eq!(
        tried("[solver]\nmax_iterations = 2\ninitial = \"toroidal\"\n"),
        ["toroidal"]
    );
}
