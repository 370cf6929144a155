//! As-built prediction for the latex route: the reference fields of the slits the strips job
//! cuts. With no kerf the strips are the plan's and so is kappa(r); a kerf narrows every strip
//! by the same width, most in proportion where they are narrowest (the inner edge), and
//! kappa and lambda move as Timoshenko's formula on the narrowed strips says.

use crate::asbuilt::lambdas;
use ribbonfab::cut;
use ribbonfab::predict::asbuilt::{self, slits, Band};
use ribbonfab::print::Sector;
use ribbonfab::profile::ProfileSet;
use ribbonfab::shell::TABLE_BANDS;
use ribbonfab::spec::Spec;
use ribbonfab::theory::{Bilayer, Ply};

const SPEC: &str =
    "name = \"al\"\n[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\n\
    kappa_per_mm = 0.157\n[cut]\nlaser = \"generic\"\nactive = \"latex\"\npassive = \"latex\"\n\
    strip_pitch_deg = 2.0\nr_min_mm = 50.0\nr_max_mm = 70.0\nframe_radius_mm = 90.0\n\
    [solver]\ntarget_triangles = 900\n";

fn spec() -> Spec {
    Spec::parse(SPEC).unwrap()
}

/// The cut plan of the spec with the laser's kerf set to `kerf_mm`, and its bands.
fn bands_with_kerf(spec: &Spec, kerf_mm: f64) -> (cut::Plan, Vec<Band>) {
    let mut plan = cut::plan(spec, &ProfileSet::bundled()).unwrap();
    plan.laser.kerf_mm = kerf_mm;
    let bands = slits::measure(&plan, &Sector::of(&spec.ribbon), TABLE_BANDS);
    (plan, bands)
}

fn mid(b: &Band) -> f64 {
    0.5 * (b.r_mm[0] + b.r_mm[1])
}

#[test]
fn slits_without_kerf_give_the_plans_kappa_and_lambda() {
    let spec = spec();
    let (plan, bands) = bands_with_kerf(&spec, 0.0);
    assert_eq!(bands.len(), 10);
    for b in &bands {
        assert_eq!(b.active_volume, vec![1.0], "{b:?}");
        // A band's mean of kappa ~ 1/r is kappa at its centre to O((dr / r)^2).
        let rel = b.kappa_per_mm / plan.kappa_per_mm(mid(b)) - 1.0;
        assert!(rel.abs() < 1e-4, "kappa {rel:+e} off in {:?}", b.r_mm);
        // The released strips pull the passive sheet in by the stiffness-weighted strain.
        let [a, p] = [plan.bilayer.first, plan.bilayer.second];
        let eps = plan.curvature.profile.strain(mid(b));
        let want = -a.young_mpa * a.thickness_mm * eps
            / (a.young_mpa * a.thickness_mm + p.young_mpa * p.thickness_mm);
        assert!(
            (b.radial_strain / want - 1.0).abs() < 1e-3,
            "{b:?} vs {want}"
        );
        assert_eq!(b.hoop_strain, 0.0);
    }
    let mean = slits::nominal_mean_kappa_per_mm(&plan, &bands);
    assert!(
        (mean / spec.ribbon.kappa_per_mm - 1.0).abs() < 0.01,
        "{mean}"
    );
    let (nominal, built) = lambdas(&spec, &bands);
    assert!(
        (built / nominal - 1.0).abs() < 0.005,
        "lambda nominal {nominal} vs as built {built}"
    );
}

#[test]
fn a_wider_kerf_moves_kappa_and_lambda_as_timoshenko_says() {
    let spec = spec();
    let kerf = 0.6;
    let (plan, bands) = bands_with_kerf(&spec, kerf);
    let g = plan.pitch_rad;
    let (r_min, r_max) = (plan.r_min_mm, plan.r_max_mm);
    // Strips r g - k wide carry one pull each; their strain integrates to delta.
    let pull = plan.displacement_mm() * g / ((r_max * g - kerf) / (r_min * g - kerf)).ln();
    let gain_factor = plan.curvature.gain_per_mm / plan.bilayer.gain_per_mm();
    let mut change = Vec::new();
    for b in &bands {
        let r = mid(b);
        let c = 1.0 - kerf / (r * g);
        assert!((b.active_volume[0] - c).abs() < 1e-3, "{b:?} vs {c}");
        let active = Ply {
            young_mpa: c * plan.bilayer.first.young_mpa,
            ..plan.bilayer.first
        };
        let cut_bilayer = Bilayer {
            first: active,
            second: plan.bilayer.second,
        };
        let want = gain_factor * cut_bilayer.gain_per_mm() * pull / (r * g - kerf);
        assert!(
            (b.kappa_per_mm / want - 1.0).abs() < 1e-3,
            "{b:?} vs {want}"
        );
        change.push(b.kappa_per_mm / plan.kappa_per_mm(r) - 1.0);
    }
    // The slits are densest against the strip width at the inner edge: coverage rises
    // outward, and the kerf changes kappa most at the edges, in opposite senses there (the
    // narrow inner strips stretch more, the pull that is left is smaller).
    for w in bands.windows(2) {
        assert!(w[0].active_volume[0] < w[1].active_volume[0]);
    }
    let (inner, outer) = (change[0], change[change.len() - 1]);
    assert!(inner > 0.0 && outer < 0.0, "{change:?}");
    assert!(change
        .iter()
        .all(|d| d.abs() <= inner.abs().max(outer.abs())));
    // lambda follows the width-mean kappa in the toroidal regime (eq. lambda).
    let mean = asbuilt_mean(&bands) / slits::nominal_mean_kappa_per_mm(&plan, &bands) - 1.0;
    assert!(mean.abs() > 0.005, "{mean}");
    let (nominal, built) = lambdas(&spec, &bands);
    assert_eq!(
        (built - nominal).signum(),
        mean.signum(),
        "{nominal} -> {built}"
    );
    assert!((built / nominal - 1.0).abs() > 5e-4, "{nominal} -> {built}");
}

fn asbuilt_mean(bands: &[Band]) -> f64 {
    let area = |b: &Band| b.r_mm[1].powi(2) - b.r_mm[0].powi(2);
    bands.iter().map(|b| b.kappa_per_mm * area(b)).sum::<f64>()
        / bands.iter().map(area).sum::<f64>()
}

#[test]
fn the_spec_measures_the_slits_it_cuts_and_a_target_spec_is_refused() {
    let spec = spec();
    let (bands, nominal) = asbuilt::measure(&spec, &ProfileSet::bundled()).unwrap();
    let plan = cut::plan(&spec, &ProfileSet::bundled()).unwrap();
    for b in &bands {
        let c = 1.0 - plan.laser.kerf_mm / (mid(b) * plan.pitch_rad);
        assert!((b.active_volume[0] - c).abs() < 1e-3, "{b:?} vs {c}");
    }
    assert_eq!(nominal, slits::nominal_mean_kappa_per_mm(&plan, &bands));
    let target = Spec::parse(
        "name = \"t\"\n[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\n\
         kappa_per_mm = 0.157\nthickness_mm = 0.5\npoisson = 0.5\n",
    )
    .unwrap();
    let e = asbuilt::measure(&target, &ProfileSet::bundled()).unwrap_err();
    assert!(e.to_string().contains("solver.route"), "{e}");
}
