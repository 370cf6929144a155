//! As-built prediction: the reference fields of the toolpaths ribbonfab really writes, not
//! of the plan's nominal layers. The print route's G-code is generated and read back
//! ([`bands`]) into cells of about 1 mm across by one mesh column or more along the ribbon
//! (so an arc's ends, a ring's seam or a gap in a layer are seen where they are); each
//! cell's plies give, by Timoshenko, a local kappa along the active lines' mean direction
//! and the mid-surface's radial, hoop and shear strain, which change bbar and abar of eq.
//! abbb face by face ([`crate::shell::ReferenceField`]). Each band's cells summed along the
//! ribbon are its summary. The ribbon is solved twice more on the nominal mesh
//! from the nominal starts: on the measured curvature alone, and with the in-plane shrink as
//! well, so that the record can say which of the two moves the shape. The latex route's
//! fields come from its cut files instead ([`slits`]): the slits' kerf narrows the strips,
//! which changes both their strain and the share of the active sheet that pulls; they are
//! measured band by band only (one bin along the ribbon).

pub mod bands;
mod causes;
pub mod slits;

pub use bands::{Band, Cells, Measured, Plies};

use super::analytic::analytic;
use super::resolve::{default_route, Inputs};
use super::{Prediction, Record};
use crate::error::{Error, Result};
use crate::profile::ProfileSet;
use crate::shell::{Kappa, ReferenceField, FIELD_BINS, TABLE_BANDS};
use crate::spec::{Route, Spec};
use crate::theory::transitions::Regime;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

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
    /// What each radial band of the G-code holds over the whole length, inner edge first.
    pub bands: Vec<Band>,
    /// What each cell holds: the fields the as-built solves used, face by face.
    pub cells: Cells,
    /// The nominal plan's kappa (what the nominal prediction used); for the latex route,
    /// whose kappa(r) varies across the width, its area-weighted mean over the bands.
    pub nominal_kappa_per_mm: f64,
    /// The smallest and largest band kappa (band summaries).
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
    let (m, nominal) = measure_cells(spec, profiles, 1)?;
    Ok((m.bands, nominal))
}

/// [`measure`] with the print route's bands cut into `bins` cells along the ribbon (the
/// latex route's slits are measured in bands only).
pub fn measure_cells(spec: &Spec, profiles: &ProfileSet, bins: usize) -> Result<(Measured, f64)> {
    let sector = crate::print::Sector::of(&spec.ribbon);
    match route_of(spec)? {
        Route::Cut => {
            let plan = crate::cut::plan(spec, profiles)?;
            let bands = slits::measure(&plan, &sector, TABLE_BANDS);
            let nominal = slits::nominal_mean_kappa_per_mm(&plan, &bands);
            let theta = if sector.closed {
                [0.0, sector.opening_rad]
            } else {
                [-0.5 * sector.opening_rad, 0.5 * sector.opening_rad]
            };
            let cells = Cells::of_bands(&bands, sector.closed, theta);
            Ok((Measured { bands, cells }, nominal))
        }
        _ => {
            let printed = crate::print::generate(spec, profiles)?;
            let g = crate::print::parse::parse(&printed.gcode.text)
                .map_err(|message| Error::ReadBack { message })?;
            let plan = &printed.plan;
            let m = bands::measure_cells(&g, plan, &sector, plan.centre_mm, TABLE_BANDS, bins);
            Ok((m, plan.kappa_per_mm()))
        }
    }
}

/// The bins along the ribbon for a solve with `inputs`: one per column of its uniform
/// mesh, so that a cell is never smaller than a column (finer cells would only be averaged
/// again by the faces).
pub fn bins_for(inputs: &Inputs) -> usize {
    inputs.resolution().1.clamp(1, FIELD_BINS)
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

/// The fields of the bands alone (no variation along the ribbon): the curvature alone, and
/// the curvature with the shrink.
pub fn tables(bands: &[Band], mid_radius_mm: f64) -> (ReferenceField, ReferenceField) {
    let u = [
        bands.first().map_or(0.0, |b| b.r_mm[0]) - mid_radius_mm,
        bands.last().map_or(0.0, |b| b.r_mm[1]) - mid_radius_mm,
    ];
    let kappa: Vec<f64> = bands.iter().map(|b| b.kappa_per_mm).collect();
    let er: Vec<f64> = bands.iter().map(|b| b.radial_strain).collect();
    let eh: Vec<f64> = bands.iter().map(|b| b.hoop_strain).collect();
    let full = ReferenceField::radial(u, &kappa, &er, &eh);
    (full.without_strain(), full)
}

/// The fields of the cells: the curvature alone, and the curvature with the shrink.
pub fn fields(cells: &Cells, mid_radius_mm: f64) -> (ReferenceField, ReferenceField) {
    let full = cells.field(mid_radius_mm);
    (full.without_strain(), full)
}

/// `nominal` with the reference fields `field`, on the nominal mesh from its starts.
pub fn inputs_with(nominal: &Inputs, field: ReferenceField) -> Inputs {
    let mut i = nominal.clone();
    i.problem.kappa = Kappa::Field(Arc::new(field));
    i.analytic = analytic(&i.problem);
    i
}

/// The measured bands, the nominal kappa, and the inputs of the two as-built solves
/// (curvature alone, curvature and shrink).
pub struct Prepared {
    /// What each band and cell of the G-code holds.
    pub measured: Measured,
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
    let (measured, nominal_kappa_per_mm) = measure_cells(spec, profiles, bins_for(nominal_inputs))?;
    let (curv, full) = fields(&measured.cells, spec.ribbon.mid_radius_mm);
    Ok(Prepared {
        route,
        curvature_only: inputs_with(nominal_inputs, curv),
        full: inputs_with(nominal_inputs, full),
        measured,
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
        measured: Measured { bands, cells },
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
        cells,
    };
    a.causes = causes::list(&a, &inputs.problem, route);
    a
}

/// The text lines of the summary.
pub fn lines(a: &AsBuilt) -> Vec<String> {
    causes::lines(a)
}
