//! The prediction over the material's strain uncertainty: the printed curvature is
//! Timoshenko's, linear in the mismatch `e_p - e_a` ([`crate::theory::Bilayer`]), so the
//! spread of the active strain becomes a kappa range; the ribbon is solved at its low and
//! high ends beside the nominal one, in parallel, and the record says whether the regime or
//! the number of sides can change within it.
//!
//! The range, for the print route: a calibrated profile's `active_strain_se` (and
//! `passive_strain_se`) give the mismatch's standard error `sqrt(se_a^2 + se_p^2)`, and the
//! range spans two of them either side; otherwise the profile's `active_strain_min` to
//! `active_strain_max` (the bundled PLA: the paper's -0.30 to -0.10, with the nominal -0.10
//! at its low-curvature end). For the cut route the pre-stretch is imposed, and what is
//! uncertain is the curvature it gives: a calibrated latex profile's
//! `curvature_gain_factor_se` (the fit of measured curvature against imposed pre-stretch,
//! [`crate::calibrate::gain`]) spans two standard errors of the gain either side, kappa
//! being linear in it (Timoshenko's, as in the paper's Materials and Methods, "Stretched
//! Latex bilayers"), on the same strips. The target route, and
//! a profile with neither, state no uncertainty.
//!
//! Each end is the prediction of its strain: it is solved from its own starts (those a
//! prediction of that strain alone would try, so its lowest state is the one reported), on
//! the nominal's mesh unless it needs less. The ends need far less accuracy than the
//! nominal: the range spans tens of percent in lambda, so an end whose ribbon is toroidal
//! (beyond the intermediate band of the analytic model) is solved on the coarsest mesh the
//! lambda error model ([`super::accuracy`]) gives for [`END_TOLERANCE_OVERCURVATURE`] (or a
//! quarter of the end's distance from the nominal in eq. lambda, [`end_tolerance`], so a
//! narrow range keeps its order), when that is coarser than the nominal's. An arc's end in
//! the intermediate band whose nominal is toroidal needs no lambda at all, only its regime
//! and facets, which every start agrees on there: it is solved from the flat start on a
//! coarse mesh ([`INTERMEDIATE_END_ACROSS`]), and its lambda is reported as one state's.
//! A faceted entry has no lambda (null). Any other end that can facet keeps the nominal's
//! mesh and its own nucleation seeds.

use super::accuracy::{self, Choice};
use super::analytic::{analytic, beyond_band, boundary_distance};
use super::resolve::{default_route, inputs, Inputs};
use super::solve::predict;
use super::{Prediction, Record};
use crate::error::{Error, Result};
use crate::profile::ProfileSet;
use crate::shell::Kappa;
use crate::spec::{Route, Spec};
use crate::theory::transitions::Regime;
use serde::{Deserialize, Serialize};

/// Standard errors either side of the nominal mismatch that a calibrated range spans.
pub const SPAN_STANDARD_ERRORS: f64 = 2.0;

/// The relative accuracy of lambda a toroidal end is solved to, at most (a range spans
/// tens of percent) ...
pub const END_TOLERANCE_OVERCURVATURE: f64 = 0.005;

/// ... and at most this fraction of the end's distance from the nominal in eq. lambda, so
/// that a narrow range (a well-calibrated profile) keeps its order: an end whose mesh cannot
/// be coarser for that keeps the nominal's.
pub const END_TOLERANCE_OF_SPAN: f64 = 0.25;

/// The prediction at the low, nominal and high ends of the curvature range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    /// Where the range comes from, e.g. "material active_strain_min..active_strain_max".
    pub source: String,
    /// The active strain at [low, nominal, high] curvature (the cut route: the strips'
    /// pre-stretch eps0, the same at every end).
    pub active_strain: [f64; 3],
    /// The cut route's curvature gain factor at [low, nominal, high]; absent for the print
    /// route.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curvature_gain_factor: Option<[f64; 3]>,
    /// The curvature at the midline.
    pub kappa_per_mm: [f64; 3],
    /// lambda (eq. lambda); null for rings, and for a faceted entry (tubular sections
    /// joined at corners: no torus to overcurve).
    pub overcurvature: [Option<f64>; 3],
    /// The lowest and highest lambda over the distinct states of an entry's solve, when it
    /// found two or more with a lambda: an entry outside the toroidal regime has no single
    /// lambda, and this is how far apart its states lie.
    #[serde(default)]
    pub overcurvature_of_states: [Option<[f64; 2]>; 3],
    /// Tubular sections, when faceted.
    pub facets: [Option<usize>; 3],
    /// The classified regimes.
    pub regimes: [Regime; 3],
    /// Triangles of each solve (an end on a coarser mesh than the nominal has fewer).
    #[serde(default)]
    pub triangles: [usize; 3],
    /// Newton iterations of each solve (of its lowest state).
    #[serde(default)]
    pub iterations: [usize; 3],
    /// The starts each solve tried (its reported state is the lowest of them).
    #[serde(default)]
    pub starts: [Vec<String>; 3],
    /// The lambda error model's relative error for each entry whose mesh it chose (a
    /// toroidal end's, [`END_TOLERANCE_OVERCURVATURE`]; the nominal's when the spec asks
    /// for an accuracy); null on a mesh the spec or the nominal named.
    #[serde(default)]
    pub estimated_error_overcurvature: [Option<f64>; 3],
}

impl Uncertainty {
    /// Whether the regime differs anywhere in the range.
    pub fn regime_can_change(&self) -> bool {
        self.regimes.iter().any(|r| *r != self.regimes[1])
    }
    /// Whether the number of sides differs anywhere in the range.
    pub fn sides_can_change(&self) -> bool {
        self.facets.iter().any(|f| *f != self.facets[1])
    }
}

/// The strain range of a print- or cut-route spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Range {
    /// The active strain at [low, nominal, high] curvature (the cut route: the strips'
    /// pre-stretch, the same at every end).
    pub active_strain: [f64; 3],
    /// The nominal plan's active layers (the range varies the strain of the same G-code;
    /// print route).
    pub active_layers: u32,
    /// The cut route: the active sheet's curvature gain factor at [low, nominal, high] (the
    /// same pre-stretch, the same cut files); None for the print route.
    pub gain_factor: Option<[f64; 3]>,
    /// Where the range comes from.
    pub source: String,
}

/// The active strains (print route) or curvature gains (cut route) at the low and high
/// curvature ends, with the range's source; None when the route or the profile gives no
/// range.
pub fn strain_range(spec: &Spec, profiles: &ProfileSet) -> Result<Option<Range>> {
    let route = spec.solver.route.unwrap_or_else(|| default_route(spec));
    if route == Route::Cut {
        return gain_range(spec, profiles);
    }
    let Some(print) = spec.print.as_ref().filter(|_| route == Route::Print) else {
        return Ok(None);
    };
    let (plan, _) = crate::print::plan(spec, profiles)?;
    let m = profiles.material(&print.material)?;
    let (ep, ea) = (plan.passive_strain, plan.active_strain);
    let n = plan.active_layers;
    for (field, se) in [
        ("active_strain_se", m.active_strain_se),
        ("passive_strain_se", m.passive_strain_se),
    ] {
        if let Some(se) = se {
            standard_error(
                &print.material,
                field,
                se,
                "calibrate fit",
                "the profile's min..max range",
            )?;
        }
    }
    if let (Some(lo), Some(hi)) = (m.active_strain_min, m.active_strain_max) {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(profile_error(&print.material, format!(
                "active_strain_min..active_strain_max = {lo}..{hi} must be finite with min <= max (e.g. the paper's -0.30..-0.10)"
            )));
        }
    }
    let range = if let Some(se_a) = m.active_strain_se {
        let se = se_a.hypot(m.passive_strain_se.unwrap_or(0.0));
        let d = SPAN_STANDARD_ERRORS * se;
        // A more negative active strain is a larger mismatch, so a larger kappa; the low end
        // keeps a positive mismatch.
        let low = (ea + d).min(ep - 0.05 * (ep - ea));
        Some(Range {
            active_strain: [low, ea, ea - d],
            active_layers: n,
            gain_factor: None,
            source: format!(
                "material `{}`: active_strain {ea} +- {SPAN_STANDARD_ERRORS} x {se:.4} (standard error of the mismatch)",
                print.material
            ),
        })
    } else if let (Some(lo), Some(hi)) = (m.active_strain_min, m.active_strain_max) {
        Some(Range {
            active_strain: [hi.min(ep - 0.05 * (ep - ea)), ea, lo],
            active_layers: n,
            gain_factor: None,
            source: format!(
                "material `{}`: active_strain_min..active_strain_max = {lo}..{hi}",
                print.material
            ),
        })
    } else {
        None
    };
    Ok(range)
}

fn profile_error(material: &str, message: String) -> Error {
    Error::Profile {
        kind: "material".into(),
        name: material.into(),
        message,
    }
}

/// A stated standard error must be a spread: finite and not negative. `refit` is the
/// `ribbonfab` command that writes it, `without` what the profile gives with it removed.
fn standard_error(material: &str, field: &str, se: f64, refit: &str, without: &str) -> Result<()> {
    if se.is_finite() && se >= 0.0 {
        return Ok(());
    }
    Err(profile_error(
        material,
        format!("{field} = {se} must be finite and >= 0 (refit it with `ribbonfab {refit}`, or remove it for {without})"),
    ))
}

/// The cut route's range: the active sheet's calibrated curvature gain factor, two standard
/// errors either side (the low end keeps a positive gain); None without
/// `curvature_gain_factor_se`.
fn gain_range(spec: &Spec, profiles: &ProfileSet) -> Result<Option<Range>> {
    let Some(cut) = spec.cut.as_ref() else {
        return Ok(None);
    };
    let m = profiles.material(&cut.active)?;
    let Some(se) = m.curvature_gain_factor_se else {
        return Ok(None);
    };
    let f = m.curvature_gain_factor.unwrap_or(1.0);
    standard_error(
        &cut.active,
        "curvature_gain_factor_se",
        se,
        "calibrate fit --material latex",
        "no range",
    )?;
    let d = SPAN_STANDARD_ERRORS * se;
    let eps0 = crate::cut::latex_curvature(spec, profiles)?.profile.eps0;
    Ok(Some(Range {
        active_strain: [eps0; 3],
        active_layers: 0,
        gain_factor: Some([(f - d).max(0.05 * f), f, f + d]),
        source: format!(
            "material `{}`: curvature_gain_factor {f} +- {SPAN_STANDARD_ERRORS} x {se:.4} (standard error of the fit)",
            cut.active
        ),
    }))
}

/// Whether end `k` of the range (0 low, 2 high) is the nominal.
fn coincides(range: &Range, k: usize) -> bool {
    let same = |a: &[f64; 3]| (a[k] - a[1]).abs() <= 1e-12;
    same(&range.active_strain) && range.gain_factor.as_ref().is_none_or(same)
}

/// The inputs of `spec` printed with `nominal`'s layers (the G-code is the same, only its
/// strain differs) and the active strain `ea`: the end's own starts (a range end is the
/// prediction of that strain, so its lowest state over the seeds a prediction of it would
/// try), on `nominal`'s mesh, or on a coarser one where its regime or its lambda allows:
/// the error model's for a toroidal end ([`end_mesh`]), [`intermediate_end`]'s for an arc
/// whose end lies in the intermediate band and whose nominal is toroidal. A nominal mesh too
/// coarse for an end's curl is refined for that end only.
fn inputs_at(
    spec: &Spec,
    profiles: &ProfileSet,
    range: &Range,
    nominal: &Inputs,
    k: usize,
) -> Result<Inputs> {
    let mut s = spec.clone();
    if let (Some(p), None) = (s.print.as_mut(), range.gain_factor) {
        p.active_layers = Some(range.active_layers);
        p.active_strain = Some(range.active_strain[k]);
    }
    // An end curls more than the nominal does: where the nominal mesh is too coarse for
    // its rolled cross-section, the end takes the fewest triangles (in steps of a quarter)
    // that hold it, rather than failing the whole prediction.
    let mut triangles = nominal.options.target_triangles;
    let mut i = loop {
        s.solver.target_triangles = triangles;
        match end_resolved(&s, profiles, range, k) {
            Ok(i) => break i,
            Err(Error::Invalid { key, .. })
                if key == "solver.target_triangles" && triangles < 2_000_000 =>
            {
                triangles += triangles.div_ceil(4);
            }
            Err(e) => return Err(e),
        }
    };
    i.options = crate::shell::SolveOptions {
        target_triangles: triangles,
        ..nominal.options.clone()
    };
    i.accuracy = None;
    if let Some(c) = end_mesh(&i, nominal) {
        c.apply(&mut i.options);
        // Never a looser Newton tolerance than the error model's, never a tighter one than
        // the nominal's.
        i.options.tolerance = nominal.options.tolerance.max(c.tolerance);
        i.accuracy = Some(c);
    } else if spec.solver.auto_initial {
        intermediate_end(&mut i, nominal);
    }
    Ok(i)
}

/// Cells across the width of an intermediate end's mesh ([`intermediate_end`]) ...
pub const INTERMEDIATE_END_ACROSS: usize = 6;
/// ... and how many times longer than wide its cells are.
pub const INTERMEDIATE_END_ASPECT: f64 = 2.0;

/// The factor within which the calibrated faceted boundary X_b matches the solver's
/// boundary points ([`CALIBRATION`](super::analytic::CALIBRATION)).
pub const BOUNDARY_SCATTER: f64 = 1.32;

/// An arc's end in the intermediate band of the calibrated model (eq. trans1, trans2), or
/// below its faceted boundary by no more than the model's scatter ([`BOUNDARY_SCATTER`]),
/// where the nominal cannot facet (toroidal beyond the band). What the user learns there is
/// that the regime changes and whether the end facets, and every start agrees on both
/// there; its lambda is no single number, as the band's states lie within a few percent in
/// energy of one another, far apart in lambda, and which is lowest changes with the mesh
/// (docs/making.md, step 6). So the end is solved from the flat start only (the cheapest
/// of its starts to converge; the pre-overcurved arc if it does not), with no extra seeds,
/// on [`INTERMEDIATE_END_ACROSS`] cells across, [`INTERMEDIATE_END_ASPECT`] times as long,
/// when that is coarser than the end's mesh: the coarsest on which every start's state was
/// classified as on the finer meshes.
/// Other ends keep their own starts and mesh: deeper in the faceted regime the polygon
/// seeds are what find the faceted states.
fn intermediate_end(end: &mut Inputs, nominal: &Inputs) {
    let p = &end.problem;
    let arc = matches!(p.span, crate::spec::Span::Arc { .. });
    if !arc
        || beyond_band(&end.analytic)
        || boundary_distance(&end.analytic) < -BOUNDARY_SCATTER.ln()
        || !beyond_band(&nominal.analytic)
    {
        return;
    }
    if !end.candidates.contains(&crate::spec::Initial::Flat) {
        return;
    }
    end.candidates = vec![crate::spec::Initial::Flat];
    // Should the flat start not converge, the regime is not read off its last iterate.
    end.fallback = Some(crate::spec::Initial::Overcurved);
    end.extra_seeds = 0;
    let length = p.mid_radius_mm * p.span.angle_rad();
    let o = &end.options;
    let (across, _) = crate::shell::mesh::resolution(
        p.width_mm,
        length,
        o.target_triangles,
        o.mesh_size_mm,
        o.min_across,
        false,
    );
    let cell_along_mm = INTERMEDIATE_END_ASPECT * p.width_mm / INTERMEDIATE_END_ACROSS as f64;
    let along = (length / cell_along_mm).ceil() as usize;
    let coarse = crate::shell::SolveOptions {
        target_triangles: 2 * INTERMEDIATE_END_ACROSS * along,
        mesh_size_mm: None,
        ..o.clone()
    };
    if INTERMEDIATE_END_ACROSS < across && super::coarse::passes(p, &coarse, &end.analytic) {
        end.options = coarse;
    }
}

/// The relative accuracy of lambda an end is solved to: [`END_TOLERANCE_OVERCURVATURE`], or
/// [`END_TOLERANCE_OF_SPAN`] of its distance from the nominal in eq. lambda when that is
/// tighter (an arc's; a ring reports no lambda).
pub fn end_tolerance(end: &Inputs, nominal: &Inputs) -> f64 {
    let span = (end.analytic.lambda / nominal.analytic.lambda - 1.0).abs();
    match end.problem.span {
        crate::spec::Span::Arc { .. } => {
            END_TOLERANCE_OVERCURVATURE.min(END_TOLERANCE_OF_SPAN * span)
        }
        crate::spec::Span::Closed => END_TOLERANCE_OVERCURVATURE,
    }
}

/// `spec`'s inputs at end `k`: the cut route's curvature scaled by the end's gain factor over
/// the nominal's (the same strips, the same pre-stretch), its analytic model and mesh check
/// redone for it.
fn end_resolved(spec: &Spec, profiles: &ProfileSet, range: &Range, k: usize) -> Result<Inputs> {
    let (mut i, _) = inputs(spec, profiles)?;
    if let (Some(f), Kappa::Latex(lc)) = (range.gain_factor, &mut i.problem.kappa) {
        lc.gain_per_mm *= f[k] / f[1];
        i.analytic = analytic(&i.problem);
        super::coarse::check(&i.problem, &i.options, &i.analytic)?;
    }
    Ok(i)
}

/// The mesh of [`end_tolerance`] for an end whose ribbon is toroidal beyond the
/// intermediate band, when it has fewer cells across than the end's mesh (and the mesh
/// checks pass on it); None otherwise.
pub fn end_mesh(end: &Inputs, nominal: &Inputs) -> Option<Choice> {
    let p = &end.problem;
    if !beyond_band(&end.analytic) {
        return None;
    }
    let c = accuracy::choose(end_tolerance(end, nominal), p.width_mm);
    let o = &end.options;
    let (across, _) = end.resolution();
    let mut coarse = o.clone();
    c.apply(&mut coarse);
    (c.meets_target && c.across < across && super::coarse::passes(p, &coarse, &end.analytic))
        .then_some(c)
}

/// The inputs of the range's low and high ends; None for an end that coincides with the
/// nominal strain (its prediction is the nominal one).
pub fn end_inputs(
    spec: &Spec,
    profiles: &ProfileSet,
    range: &Range,
    nominal: &Inputs,
) -> Result<[Option<Inputs>; 2]> {
    let end = |k: usize| -> Result<Option<Inputs>> {
        if coincides(range, k) {
            return Ok(None);
        }
        inputs_at(spec, profiles, range, nominal, k).map(Some)
    };
    Ok([end(0)?, end(2)?])
}

/// The range's summary from the [low, nominal, high] records and the inputs they were
/// solved from.
pub fn summarize(range: &Range, records: [&Record; 3], inputs: [&Inputs; 3]) -> Uncertainty {
    Uncertainty {
        source: range.source.clone(),
        active_strain: range.active_strain,
        curvature_gain_factor: range.gain_factor,
        kappa_per_mm: records.map(|r| r.kappa.used_per_mm[1]),
        overcurvature: records.map(|r| r.overcurvature.filter(|_| r.regime != Regime::Faceted)),
        overcurvature_of_states: records.map(states_overcurvature),
        facets: records.map(|r| r.facets),
        regimes: records.map(|r| r.regime),
        triangles: records.map(|r| r.triangles),
        iterations: records.map(|r| r.iterations),
        starts: records.map(|r| {
            r.attempts
                .iter()
                .map(|a| super::record::initial_name(&a.initial))
                .collect()
        }),
        estimated_error_overcurvature: inputs.map(|i| i.accuracy.map(|c| c.estimated_error)),
    }
}

/// The lowest and highest lambda over a record's distinct states, when two or more have one.
fn states_overcurvature(r: &Record) -> Option<[f64; 2]> {
    let l: Vec<f64> = r.states.iter().filter_map(|s| s.overcurvature).collect();
    (l.len() >= 2).then(|| {
        [
            l.iter().copied().fold(f64::INFINITY, f64::min),
            l.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ]
    })
}

/// Solve the range's ends beside `nominal` (the caller's solve), all three in parallel.
pub fn with_range<F>(
    spec: &Spec,
    profiles: &ProfileSet,
    range: &Range,
    nominal_inputs: &Inputs,
    nominal: F,
) -> Result<(Prediction, Uncertainty)>
where
    F: FnOnce() -> Result<Prediction> + Send,
{
    let [low_in, high_in] = end_inputs(spec, profiles, range, nominal_inputs)?;
    let end = |i: &Option<Inputs>| i.as_ref().map(|i| predict(i, None)).transpose();
    let (nom, (low, high)) =
        rayon::join(nominal, || rayon::join(|| end(&low_in), || end(&high_in)));
    let nom = nom?;
    let (low, high) = (low?, high?);
    let u = summarize(
        range,
        [
            pick(&low, &nom.record),
            &nom.record,
            pick(&high, &nom.record),
        ],
        [
            low_in.as_ref().unwrap_or(nominal_inputs),
            nominal_inputs,
            high_in.as_ref().unwrap_or(nominal_inputs),
        ],
    );
    Ok((nom, u))
}

/// An end's record, or the nominal one where the end coincides with it.
fn pick<'a>(end: &'a Option<Prediction>, nominal: &'a Record) -> &'a Record {
    end.as_ref().map_or(nominal, |p| &p.record)
}

/// The text lines for the summary: the kappa and lambda ranges, and what can change.
pub fn lines(u: &Uncertainty) -> Vec<String> {
    let lam = |v: Option<f64>| v.map_or("-".to_string(), |l| format!("{l:.3}"));
    let sides = |v: Option<usize>| v.map_or("-".to_string(), |n| n.to_string());
    let mut out = vec![
        format!(
            "uncertainty ({}): kappa {:.4} .. {:.4} .. {:.4} /mm (low, nominal, high)",
            u.source, u.kappa_per_mm[0], u.kappa_per_mm[1], u.kappa_per_mm[2]
        ),
        format!(
            "  lambda {} .. {} .. {}; facets {} .. {} .. {}; regime {} .. {} .. {}",
            lam(u.overcurvature[0]),
            lam(u.overcurvature[1]),
            lam(u.overcurvature[2]),
            sides(u.facets[0]),
            sides(u.facets[1]),
            sides(u.facets[2]),
            u.regimes[0],
            u.regimes[1],
            u.regimes[2]
        ),
        format!(
            "  within this range the regime {} and the number of sides {}",
            if u.regime_can_change() {
                "can change"
            } else {
                "stays the same"
            },
            if u.sides_can_change() {
                "can change"
            } else {
                "stays the same"
            }
        ),
    ];
    for (k, name) in [(0, "low"), (2, "high")] {
        if let Some(line) = end_line(u, k, name) {
            out.push(line);
        }
    }
    out
}

/// What an end outside the toroidal regime shows, where its regime is not the nominal's:
/// its facets, and why its lambda is no single number (or none).
fn end_line(u: &Uncertainty, k: usize, name: &str) -> Option<String> {
    let regime = u.regimes[k];
    if regime == Regime::Toroidal || regime == u.regimes[1] {
        return None;
    }
    let facets = u.facets[k].map_or("not faceted".to_string(), |n| format!("{n} facets"));
    let starts = match u.starts[k].as_slice() {
        [one] => format!("from the {one} start on {} triangles", u.triangles[k]),
        many => format!(
            "the lowest state of {} starts ({}) on {} triangles",
            many.len(),
            many.join(", "),
            u.triangles[k]
        ),
    };
    let lambda = match (u.overcurvature[k], u.overcurvature_of_states[k]) {
        (None, _) if regime == Regime::Faceted => {
            "lambda is not defined there (tubular sections joined at corners)".to_string()
        }
        (None, _) => "no lambda (a closed ring)".to_string(),
        (Some(l), Some([lo, hi])) => {
            format!("lambda {l:.3} is no single number there: its states span {lo:.3} .. {hi:.3}")
        }
        (Some(l), None) => {
            format!("lambda {l:.3} is one state's, not a single number outside the toroidal regime")
        }
    };
    Some(format!(
        "  {name} end: {regime}, {facets}, {starts}; {lambda}"
    ))
}
