//! One sweep point solved exactly as `ribbonfab predict` solves a spec: the point becomes the
//! spec of its ribbon (the target route, the sweep's `[solver]` table) and goes through the
//! prediction's own [`inputs`] and [`predict`], so a sweep row and a prediction of the same
//! ribbon cannot drift apart.

use super::grid::SweepPoint;
use super::row::Row;
use crate::error::Result;
use crate::predict::analytic::{beyond_band, Analytic};
use crate::predict::solve::classify_solution;
use crate::predict::{inputs, predict, Inputs, Record};
use crate::profile::ProfileSet;
use crate::shell;
use crate::spec::{Ribbon, SolverSettings, Span, Spec};
use crate::theory::transitions::Regime;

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
        ..row_of(p, &r.analytic)
    }
}

/// The point's own columns and the analytic model's; the solve's columns empty.
fn row_of(p: &SweepPoint, a: &Analytic) -> Row {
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
        converged: false,
        stop: String::new(),
        iterations: 0,
        triangles: 0,
        wall_s: 0.0,
        lambda: None,
        energy_stretching: 0.0,
        energy_bending: 0.0,
        energy_total: 0.0,
        regime: a.regime,
        facets: None,
        analytic_regime: a.regime,
        analytic_lambda: a.lambda,
        analytic_sides: a.sides,
    }
}

/// A solved point's shape, for the next point along its kappa w row to start from: the
/// solver state on the sweep's mesh (every point of a sweep shares it: the mesh depends on
/// R, w, the span and the `[solver]` resolution only).
#[derive(Debug, Clone)]
pub struct Warm {
    /// Positions, then edge director angles (empty when only the positions are known, as
    /// after a prediction, which returns the mesh: the angles then start at zero).
    state: Vec<f64>,
    /// Whether the shape was toroidal, the only regime a neighbour starts from.
    toroidal: bool,
    /// Whether this solve itself started from its neighbour (else it was solved cold).
    pub started_warm: bool,
}

/// Whether a point may start from a neighbour: the calibrated model puts it beyond the
/// intermediate band, where the cold prediction solves from one start (no facets to
/// nucleate, one minimum), so a toroidal neighbour's shape starts in the same basin and
/// only the thickness or curvature step is left to solve.
fn warm_eligible(i: &Inputs) -> bool {
    beyond_band(&i.analytic)
}

/// Solve one sweep point, from `from` (a solved neighbour) where [`warm_eligible`]
/// allows and the warm solve converges to a toroidal shape; otherwise, or if it does not,
/// exactly as [`solve_point`]. Returns the row and the shape for the next point.
pub fn solve_point_from(
    p: &SweepPoint,
    solver: &SolverSettings,
    from: Option<&Warm>,
) -> Result<(Row, Warm)> {
    let (inputs, _) = inputs(&p.spec(solver), &ProfileSet::bundled())?;
    if let Some(w) = from.filter(|w| w.toroidal && warm_eligible(&inputs)) {
        if let Some(done) = solve_warm(p, &inputs, w)? {
            return Ok(done);
        }
    }
    let pred = predict(&inputs, None)?;
    // A prediction keeps no director angles: they start at zero (the averaged normals).
    let state: Vec<f64> = pred.mesh.positions.iter().flatten().copied().collect();
    let warm = Warm {
        state,
        toroidal: pred.record.regime == Regime::Toroidal && pred.record.converged,
        started_warm: false,
    };
    Ok((row(p, &pred.record), warm))
}

/// The warm solve: None when it does not converge to a toroidal shape (the caller solves
/// cold).
fn solve_warm(p: &SweepPoint, i: &Inputs, from: &Warm) -> Result<Option<(Row, Warm)>> {
    let start = std::time::Instant::now();
    let model = shell::build_model(&i.problem, &i.options)?;
    let n = model.dof_count();
    let nv3 = 3 * model.vertex_count();
    if from.state.len() != n && from.state.len() != nv3 {
        return Ok(None);
    }
    let mut q0 = from.state.clone();
    q0.resize(n, 0.0);
    let mut sol = shell::solve_model(&model, q0, &i.options, None)?;
    if let Span::Arc { opening_rad } = i.problem.span {
        let mid = shell::measure::midline(&model, &sol.state);
        sol.overcurvature = shell::measure::overcurvature(&mid, opening_rad);
    }
    let ip = &i.problem;
    let cls = classify_solution(&sol, ip.span, ip.mid_radius_mm, ip.width_mm);
    if !sol.converged || cls.regime != Regime::Toroidal {
        return Ok(None);
    }
    let r = Row {
        converged: true,
        stop: sol.stop.as_str().to_string(),
        iterations: sol.iterations,
        triangles: sol.triangles,
        wall_s: start.elapsed().as_secs_f64(),
        lambda: sol.overcurvature,
        energy_stretching: sol.energy.stretching,
        energy_bending: sol.energy.bending,
        energy_total: sol.energy.total,
        regime: cls.regime,
        facets: cls.facets,
        ..row_of(p, &i.analytic)
    };
    let warm = Warm {
        state: sol.state,
        toroidal: true,
        started_warm: true,
    };
    Ok(Some((r, warm)))
}
