//! As-built prediction: the reference fields of the toolpaths ribbonfab really writes, not
//! of the plan's nominal layers. The print route's G-code is generated and read back
//! ([`bands`]); each radial band's plies give, by Timoshenko, a local kappa(u) and the
//! mid-surface's radial and hoop shrink, which change bbar and abar of eq. abbb
//! ([`crate::shell::RadialTable`]). The ribbon is solved twice more on the nominal mesh
//! from the nominal starts: on the measured curvature alone, and with the in-plane shrink as
//! well, so that the record can say which of the two moves the shape. The latex route's
//! fields come from its cut files instead ([`slits`]): the slits' kerf narrows the strips,
//! which changes both their strain and the share of the active sheet that pulls.

pub mod bands;
mod causes;
pub mod slits;

pub use bands::{Band, Plies};

use super::analytic::analytic;
use super::resolve::{default_route, Inputs};
use super::{Prediction, Record};
use crate::error::{Error, Result};
use crate::profile::ProfileSet;
use crate::shell::{Kappa, RadialTable, TABLE_BANDS};
use crate::spec::{Route, Spec};
use crate::theory::transitions::Regime;
use serde::{Deserialize, Serialize};

/// The shape one set of reference fields gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    /// lambda (eq. lambda); null for rings.
    pub overcurvature: Option<f64>,
    /// Tubular sections, when faceted.
    pub facets: Option<usize>,
    /// The classified regime.
    pub regime: Regime,
    /// Whether the solve reached the tolerance.
    pub converged: bool,
}

impl Shape {
    fn of(r: &Record) -> Shape {
        Shape {
            overcurvature: r.overcurvature,
            facets: r.facets,
            regime: r.regime,
            converged: r.converged,
        }
    }
}

/// The as-built prediction beside the nominal one (JSON `as_built`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AsBuilt {
    /// Where the fields come from.
    pub source: String,
    /// What each radial band of the G-code holds, inner edge first.
    pub bands: Vec<Band>,
    /// The nominal plan's kappa (what the nominal prediction used); for the latex route,
    /// whose kappa(r) varies across the width, its area-weighted mean over the bands.
    pub nominal_kappa_per_mm: f64,
    /// The smallest and largest band kappa the as-built solves used.
    pub kappa_per_mm: [f64; 2],
    /// The area-weighted mean of the band kappas.
    pub kappa_mean_per_mm: f64,
    /// Area-weighted mean mid-surface (radial, hoop) strain.
    pub in_plane_strain: [f64; 2],
    /// The nominal prediction's shape.
    pub nominal: Shape,
    /// The shape on the measured curvature alone (flat reference metric).
    pub curvature_only: Shape,
    /// The shape on the measured curvature and the in-plane shrink: the as-built prediction.
    pub shape: Shape,
    /// (as built - nominal) / nominal lambda; null for rings.
    pub overcurvature_change: Option<f64>,
    /// The part of that change the curvature field alone makes.
    pub overcurvature_change_curvature: Option<f64>,
    /// Whether the number of sides differs from the nominal prediction.
    pub facets_change: bool,
    /// Whether the regime differs from the nominal prediction.
    pub regime_change: bool,
    /// Which features of the toolpaths cause the difference, largest first.
    pub causes: Vec<String>,
}

/// The measured bands of what `spec`'s route writes (the print route's G-code, or the latex
/// route's slits) and the nominal kappa they are compared with.
pub fn measure(spec: &Spec, profiles: &ProfileSet) -> Result<(Vec<Band>, f64)> {
    match route_of(spec)? {
        Route::Cut => {
            let plan = crate::cut::plan(spec, profiles)?;
            let sector = crate::print::Sector::of(&spec.ribbon);
            let bands = slits::measure(&plan, &sector, TABLE_BANDS);
            let nominal = slits::nominal_mean_kappa_per_mm(&plan, &bands);
            Ok((bands, nominal))
        }
        _ => {
            let printed = crate::print::generate(spec, profiles)?;
            let g = crate::print::parse::parse(&printed.gcode.text)
                .map_err(|message| Error::ReadBack { message })?;
            let sector = crate::print::Sector::of(&spec.ribbon);
            let plan = &printed.plan;
            let bands = bands::measure(&g, plan, &sector, plan.centre_mm, TABLE_BANDS);
            Ok((bands, plan.kappa_per_mm()))
        }
    }
}

/// The route whose files the as-built prediction reads: print or cut, not the target.
fn route_of(spec: &Spec) -> Result<Route> {
    let route = spec.solver.route.unwrap_or_else(|| default_route(spec));
    if route == Route::Target {
        return Err(Error::invalid(
            "solver.route",
            format!("\"{}\"", super::record::route_name(route)),
            "--as-built reads back what a fabrication route writes: give a [print] table \
             (G-code) or a [cut] table (laser files)",
        ));
    }
    Ok(route)
}

/// The tables of the bands: the curvature alone, and the curvature with the shrink.
pub fn tables(bands: &[Band], mid_radius_mm: f64) -> (RadialTable, RadialTable) {
    let u = [
        bands.first().map_or(0.0, |b| b.r_mm[0]) - mid_radius_mm,
        bands.last().map_or(0.0, |b| b.r_mm[1]) - mid_radius_mm,
    ];
    let kappa: Vec<f64> = bands.iter().map(|b| b.kappa_per_mm).collect();
    let zero = vec![0.0; bands.len()];
    let er: Vec<f64> = bands.iter().map(|b| b.radial_strain).collect();
    let eh: Vec<f64> = bands.iter().map(|b| b.hoop_strain).collect();
    (
        RadialTable::new(u, &kappa, &zero, &zero),
        RadialTable::new(u, &kappa, &er, &eh),
    )
}

/// `nominal` with the reference curvature `table`, on the nominal mesh from its starts.
pub fn inputs_with(nominal: &Inputs, table: RadialTable) -> Inputs {
    let mut i = nominal.clone();
    i.problem.kappa = Kappa::Table(table);
    i.analytic = analytic(&i.problem);
    i
}

/// The measured bands, the nominal kappa, and the inputs of the two as-built solves
/// (curvature alone, curvature and shrink).
pub struct Prepared {
    /// What each band of the G-code holds.
    pub bands: Vec<Band>,
    /// The plan's kappa.
    pub nominal_kappa_per_mm: f64,
    /// The solve on the measured curvature alone.
    pub curvature_only: Inputs,
    /// The solve on the curvature and the in-plane shrink.
    pub full: Inputs,
    /// The route whose files were measured.
    pub route: Route,
}

/// Measure `spec`'s G-code and set up the two as-built solves beside `nominal_inputs`.
pub fn prepare(spec: &Spec, profiles: &ProfileSet, nominal_inputs: &Inputs) -> Result<Prepared> {
    let route = route_of(spec)?;
    let (bands, nominal_kappa_per_mm) = measure(spec, profiles)?;
    let (curv, full) = tables(&bands, spec.ribbon.mid_radius_mm);
    Ok(Prepared {
        route,
        curvature_only: inputs_with(nominal_inputs, curv),
        full: inputs_with(nominal_inputs, full),
        bands,
        nominal_kappa_per_mm,
    })
}

/// Solve the as-built fields of `spec` with `solve` (both solves in parallel) and compare
/// them with the nominal prediction `nominal`.
pub fn predict<F>(
    spec: &Spec,
    profiles: &ProfileSet,
    nominal_inputs: &Inputs,
    nominal: &Record,
    solve: F,
) -> Result<AsBuilt>
where
    F: Fn(&Inputs) -> Result<Prediction> + Sync,
{
    let p = prepare(spec, profiles, nominal_inputs)?;
    let (c, f) = rayon::join(|| solve(&p.curvature_only), || solve(&p.full));
    let (c, f) = (c?.record, f?.record);
    Ok(compare(p, nominal, &c, &f))
}

/// The record of the two as-built solves `c` (curvature only) and `f` (curvature and
/// shrink) beside `nominal`.
pub fn compare(p: Prepared, nominal: &Record, c: &Record, f: &Record) -> AsBuilt {
    let Prepared {
        bands,
        nominal_kappa_per_mm: nominal_kappa,
        full: inputs,
        route,
        ..
    } = p;
    let area = |b: &Band| b.r_mm[1] * b.r_mm[1] - b.r_mm[0] * b.r_mm[0];
    let total: f64 = bands.iter().map(area).sum();
    let mean = |v: &dyn Fn(&Band) -> f64| bands.iter().map(|b| v(b) * area(b)).sum::<f64>() / total;
    let kappa = bands.iter().map(|b| b.kappa_per_mm);
    let range = [
        kappa.clone().fold(f64::INFINITY, f64::min),
        kappa.fold(f64::NEG_INFINITY, f64::max),
    ];
    let rel = |r: &Record| {
        nominal
            .overcurvature
            .zip(r.overcurvature)
            .map(|(n, a)| (a - n) / n)
    };
    let mut a = AsBuilt {
        source: match route {
            Route::Cut => "the latex route's slits, as the strips job cuts them".into(),
            _ => "the print route's G-code, read back".into(),
        },
        nominal_kappa_per_mm: nominal_kappa,
        kappa_per_mm: range,
        kappa_mean_per_mm: mean(&|b| b.kappa_per_mm),
        in_plane_strain: [mean(&|b| b.radial_strain), mean(&|b| b.hoop_strain)],
        nominal: Shape::of(nominal),
        curvature_only: Shape::of(c),
        shape: Shape::of(f),
        overcurvature_change: rel(f),
        overcurvature_change_curvature: rel(c),
        facets_change: f.facets != nominal.facets,
        regime_change: f.regime != nominal.regime,
        causes: Vec::new(),
        bands,
    };
    a.causes = causes::list(&a, &inputs.problem, route);
    a
}

/// The text lines of the summary.
pub fn lines(a: &AsBuilt) -> Vec<String> {
    causes::lines(a)
}
