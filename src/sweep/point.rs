//! One sweep point solved exactly as `ribbonfab predict` solves a spec: the point becomes the
//! spec of its ribbon (the target route, the sweep's `[solver]` table) and goes through the
//! prediction's own [`inputs`] and [`predict`], so a sweep row and a prediction of the same
//! ribbon cannot drift apart.

use super::grid::SweepPoint;
use super::row::Row;
use crate::error::Result;
use crate::predict::{inputs, predict, Record};
use crate::profile::ProfileSet;
use crate::spec::{Ribbon, SolverSettings, Spec};

impl SweepPoint {
    /// The spec of this point's ribbon: curvature, thickness and Poisson ratio given, no
    /// fabrication route (so the prediction takes the target route and needs no profile).
    pub(crate) fn spec(&self, solver: &SolverSettings) -> Spec {
        Spec {
            name: format!("point-{}", self.index),
            ribbon: Ribbon {
                mid_radius_mm: self.mid_radius_mm,
                width_mm: self.width_mm,
                span: self.span,
                thickness_mm: Some(self.thickness_mm),
                kappa_per_mm: self.kappa_per_mm,
                poisson: Some(self.poisson),
                young_mpa: None,
            },
            print: None,
            cut: None,
            solver: solver.clone(),
            source: None,
        }
    }
}

/// Solve one sweep point as a prediction of [`SweepPoint::spec`]: the same initial states
/// (facet nucleation where the analytic model says it can matter), lowest energy kept.
pub fn solve_point(p: &SweepPoint, solver: &SolverSettings) -> Result<Row> {
    // The target route reads no profile, so the bundled set is only a formality.
    let (inputs, _) = inputs(&p.spec(solver), &ProfileSet::bundled())?;
    let record = predict(&inputs, None)?.record;
    Ok(row(p, &record))
}

/// The CSV row of a point and its prediction.
fn row(p: &SweepPoint, r: &Record) -> Row {
    Row {
        index: p.index,
        kappa_w: p.kappa_w,
        rtk2: p.rtk2,
        mid_radius_mm: p.mid_radius_mm,
        width_mm: p.width_mm,
        thickness_mm: p.thickness_mm,
        kappa_per_mm: p.kappa_per_mm,
        poisson: p.poisson,
        closed: p.span.is_closed(),
        converged: r.converged,
        stop: r.stop.as_str().to_string(),
        iterations: r.iterations,
        triangles: r.triangles,
        wall_s: r.wall_s,
        lambda: r.overcurvature,
        energy_stretching: r.energy.stretching,
        energy_bending: r.energy.bending,
        energy_total: r.energy.total,
        regime: r.regime,
        facets: r.facets,
        analytic_regime: r.analytic.regime,
        analytic_lambda: r.analytic.lambda,
        analytic_sides: r.analytic.sides,
    }
}
