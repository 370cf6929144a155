//! The ladder of runs: every reference case over mesh sizes and Newton tolerances, each run's
//! measured quantity set against the Richardson estimate of its converged value.
//!
//! Meshes are given by the number of cells across the width (even, so a vertex row lies on
//! the midline); the mesh size is h = w / across and the cells along follow from it (or,
//! for a [`Rungs::Continued`] case, from the default mesh's cell aspect), so the triangle
//! count grows as across^2. The converged value is extrapolated (see
//! [`super::richardson`]) from the three finest meshes at the tightest tolerance; the
//! extrapolation of the three meshes before those gives a second estimate, and the gap
//! between the two says how far to trust the first.

use super::cases::{Case, Quantity, Rungs};
use super::richardson::{self, Extrapolation};
use crate::error::{Error, Result};
use crate::shell::{self, SolveOptions, StopReason};

/// Which meshes and tolerances to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Cells across the width, coarsest first (even numbers).
    pub across: Vec<usize>,
    /// Newton tolerances |g|/|g0| tried on every mesh, loosest first; the last is the
    /// reference tolerance.
    pub tolerances: Vec<f64>,
    /// Tolerances other than the reference one are only run on meshes up to this many cells
    /// across (the tolerance error does not depend much on the mesh; the time does).
    pub tolerance_sweep_max_across: usize,
    /// The finest mesh of a slow case (cells across).
    pub slow_max_across: usize,
    /// The Newton budget of every rung.
    pub max_iterations: usize,
}

impl Plan {
    /// The default ladder: about 250 to 36 000 triangles on the half-rings (h ratio 1.33 to
    /// 2), within the time budget of `ribbonfab bench` (minutes).
    pub fn standard() -> Plan {
        Plan {
            across: vec![2, 4, 6, 8, 12, 16, 24],
            tolerances: vec![1e-2, 1e-4, 1e-9],
            tolerance_sweep_max_across: 12,
            slow_max_across: 24,
            max_iterations: 200,
        }
    }
    /// A short ladder (`--quick`).
    pub fn quick() -> Plan {
        Plan {
            across: vec![2, 4, 6, 8, 12],
            tolerances: vec![1e-3, 1e-9],
            tolerance_sweep_max_across: 8,
            slow_max_across: 6,
            max_iterations: 200,
        }
    }
    /// The full ladder, to about 65 000 triangles on the half-rings (`--full`; slow).
    pub fn full() -> Plan {
        Plan {
            across: vec![2, 4, 6, 8, 12, 16, 24, 32],
            tolerances: vec![1e-2, 1e-4, 1e-6, 1e-9],
            tolerance_sweep_max_across: 16,
            slow_max_across: 32,
            max_iterations: 200,
        }
    }
}

/// One solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Cells across the width (0: the mesh came from the default triangle count).
    pub across: usize,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// The Newton tolerance |g|/|g0|.
    pub tolerance: f64,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Wall time of the solve.
    pub wall_s: f64,
    /// Why the solve stopped.
    pub stop: StopReason,
    /// lambda (arcs) or None.
    pub overcurvature: Option<f64>,
    /// The total energy U.
    pub energy: f64,
    /// The facets the solver counted (rings).
    pub facets: Option<usize>,
    /// The case's measured quantity.
    pub value: f64,
}

/// The estimate of the converged value of one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The quantity's symbol.
    pub symbol: &'static str,
    /// From the three finest meshes.
    pub finest: Extrapolation,
    /// From the three meshes one step coarser (None if the ladder is too short or the values
    /// are not monotone).
    pub coarser: Option<Extrapolation>,
}

impl Estimate {
    /// Relative gap between the two estimates (how far the extrapolated value is trusted).
    pub fn uncertainty(&self) -> Option<f64> {
        self.coarser
            .map(|c| ((c.value - self.finest.value) / self.finest.value).abs())
    }
}

/// The finest mesh as the reference of a ladder that does not converge monotonically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinestReference<'a> {
    /// The finest reference-tolerance run.
    pub run: &'a Run,
    /// Its relative difference from the next finest.
    pub gap: f64,
    /// The next finest run's cells across.
    pub next_across: usize,
}

/// All runs of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// The reference ribbon.
    pub case: Case,
    /// The ladder's solves, in the order run.
    pub runs: Vec<Run>,
    /// The measured quantity's converged estimate (None if the ladder did not converge
    /// monotonically, in which case errors are not reported).
    pub estimate: Option<Estimate>,
    /// The energy's estimate (the same as `estimate` for energy cases).
    pub energy_estimate: Option<Estimate>,
    /// The solve with the spec defaults (`target_triangles = 3500`, tolerance 1e-8, and for
    /// a [`Rungs::Continued`] case `predict`'s rows), for comparison with the ladder (its
    /// `across` is 0: the mesh comes from the target count).
    pub default_run: Run,
}

impl CaseResult {
    /// The reference-tolerance runs, coarsest first.
    pub(crate) fn reference_runs(&self) -> Vec<&Run> {
        let tol = self
            .runs
            .iter()
            .map(|r| r.tolerance)
            .fold(f64::INFINITY, f64::min);
        self.runs.iter().filter(|r| r.tolerance == tol).collect()
    }

    /// Relative error of a run's measured quantity against the estimate; without one,
    /// against the finest mesh ([`CaseResult::finest_reference`]), whose own error is not
    /// known (None).
    pub fn error(&self, run: &Run) -> Option<f64> {
        let reference = match self.estimate {
            Some(e) => e.finest.value,
            None => {
                let f = self.finest_reference()?;
                if std::ptr::eq(run, f.run) {
                    return None;
                }
                f.run.value
            }
        };
        Some(((run.value - reference) / reference).abs())
    }

    /// Where the ladder does not converge monotonically (a faceted state's energy can move
    /// between nearby minima from one mesh to the next), no extrapolation holds: the finest
    /// reference-tolerance run is then the reference, and its relative gap to the next finest
    /// says how far it is trusted. None with fewer than two reference runs.
    pub fn finest_reference(&self) -> Option<FinestReference<'_>> {
        let refs = self.reference_runs();
        let [.., next, run] = refs[..] else {
            return None;
        };
        Some(FinestReference {
            run,
            gap: ((next.value - run.value) / run.value).abs(),
            next_across: next.across,
        })
    }

    /// The power law `relative error = C n^(-p)` in the cells across the width n, fitted by
    /// least squares in log-log to the reference-tolerance runs with n >= 4 (the coarsest
    /// are pre-asymptotic) except the three that made the estimate (their errors are set by
    /// the extrapolation itself). Returns (C, p); None with fewer than two usable runs, or
    /// when the errors do not fall with n (no power law describes them).
    pub fn error_model(&self) -> Option<(f64, f64)> {
        // Errors against a finest mesh that is not converged have no power law to fit.
        self.estimate?;
        let refs = self.reference_runs();
        let usable = refs.len().saturating_sub(3);
        let pts: Vec<(f64, f64)> = refs[..usable]
            .iter()
            .filter(|r| r.across >= 4)
            .filter_map(|r| {
                self.error(r)
                    .filter(|e| *e > 0.0)
                    .map(|e| ((r.across as f64).ln(), e.ln()))
            })
            .collect();
        if pts.len() < 2 {
            return None;
        }
        let n = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
        let sxy: f64 = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = pts.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
        let slope = sxy / sxx;
        (slope < 0.0).then(|| ((my - slope * mx).exp(), -slope))
    }

    /// Indices of the runs on the Pareto front of (wall time, error): no other run is both
    /// faster and more accurate.
    pub fn pareto(&self) -> Vec<usize> {
        let pts: Vec<(f64, f64)> = self
            .runs
            .iter()
            .map(|r| (r.wall_s, self.error(r).unwrap_or(f64::NAN)))
            .collect();
        (0..pts.len())
            .filter(|&i| {
                let (ti, ei) = pts[i];
                ei.is_finite()
                    && !pts.iter().enumerate().any(|(j, &(tj, ej))| {
                        j != i && tj <= ti && ej <= ei && (tj < ti || ej < ei)
                    })
            })
            .collect()
    }
}

fn estimate(runs: &[&Run], symbol: &'static str, get: impl Fn(&Run) -> f64) -> Option<Estimate> {
    let n = runs.len();
    if n < 3 {
        return None;
    }
    let fit = |k: usize| -> Option<Extrapolation> {
        let r = &runs[k - 3..k];
        richardson::extrapolate(
            [0, 1, 2].map(|i| richardson::mesh_size(r[i].triangles)),
            [0, 1, 2].map(|i| get(r[i])),
        )
    };
    Some(Estimate {
        symbol,
        finest: fit(n)?,
        coarser: if n >= 4 { fit(n - 1) } else { None },
    })
}

/// Run one case over a plan. `each` is called after every solve (progress output).
pub fn run_case(case: &Case, plan: &Plan, each: &mut dyn FnMut(&Run)) -> Result<CaseResult> {
    let (runs, default_run) = match case.rungs {
        Rungs::Cold => {
            let runs = cold_runs(case, plan, each)?;
            let default_run = solve_with(case, 0, &default_options(case))?;
            each(&default_run);
            (runs, default_run)
        }
        Rungs::Continued => continued_runs(case, plan, each)?,
    };
    let mut res = CaseResult {
        case: case.clone(),
        runs,
        estimate: None,
        energy_estimate: None,
        default_run,
    };
    let reference: Vec<&Run> = res.reference_runs();
    let est = estimate(&reference, case.quantity.symbol(), |r| r.value);
    let energy_est = match case.quantity {
        Quantity::Energy => est,
        Quantity::Overcurvature => estimate(&reference, "U", |r| r.energy),
    };
    res.estimate = est;
    res.energy_estimate = energy_est;
    Ok(res)
}

fn reference_tolerance(plan: &Plan) -> f64 {
    plan.tolerances
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// The Newton budget of a case's rungs: a slow case needs hundreds of iterations per rung,
/// and an unconverged rung would put Newton's error into the extrapolation, so it gets the
/// solver's own budget.
fn budget(case: &Case, plan: &Plan) -> usize {
    if case.slow {
        plan.max_iterations
            .max(SolveOptions::default().max_iterations)
    } else {
        plan.max_iterations
    }
}

/// The cells across of the plan's meshes for this case, coarsest first.
fn ladder_across(case: &Case, plan: &Plan) -> Vec<usize> {
    plan.across
        .iter()
        .copied()
        .filter(|&n| !case.slow || n <= plan.slow_max_across)
        .collect()
}

fn cold_runs(case: &Case, plan: &Plan, each: &mut dyn FnMut(&Run)) -> Result<Vec<Run>> {
    let mut runs = Vec::new();
    let reference_tol = reference_tolerance(plan);
    for across in ladder_across(case, plan) {
        for &tol in &plan.tolerances {
            if tol != reference_tol && (case.slow || across > plan.tolerance_sweep_max_across) {
                continue;
            }
            let run = solve_one(case, across, tol, budget(case, plan))?;
            each(&run);
            runs.push(run);
        }
    }
    Ok(runs)
}

/// The default solve, then every rung at the reference tolerance started from the default's
/// state carried over (the rung of the default's own cells across polishes it). A rung's
/// iterations and time include the default solve's: they are what its answer cost. Returns
/// the runs, coarsest first, and the default run.
fn continued_runs(case: &Case, plan: &Plan, each: &mut dyn FnMut(&Run)) -> Result<(Vec<Run>, Run)> {
    let p = &case.problem;
    let default = default_options(case);
    let first = shell::solve(p, &default)?;
    let default_run = run_of(case, 0, &default, &first)?;
    each(&default_run);
    let (n0, c0) = shell::budget::cells(p, &default);
    let mut runs = Vec::new();
    for n in ladder_across(case, plan) {
        let o = SolveOptions {
            target_triangles: 2 * n * scaled_columns(n, (n0, c0), p.span.is_closed()),
            mesh_size_mm: None,
            min_across: n,
            tolerance: reference_tolerance(plan),
            max_iterations: budget(case, plan),
            ..default.clone()
        };
        let sol = shell::solve_prolonged(p, (&first, &default, &[]), &o, &[], None)?;
        let run = run_of(case, n, &o, &sol)?;
        each(&run);
        runs.push(run);
    }
    Ok((runs, default_run))
}

/// The columns of a rung of `n` cells across that keep the cell aspect of a mesh of `n0`
/// by `c0` cells: the nearest count, even around a ring (which the mesh requires).
fn scaled_columns(n: usize, (n0, c0): (usize, usize), closed: bool) -> usize {
    let c = n as f64 * c0 as f64 / n0 as f64;
    if closed {
        (2.0 * (0.5 * c).round()).max(4.0) as usize
    } else {
        c.round().max(2.0) as usize
    }
}

/// The solve options of one rung.
pub(crate) fn options(
    case: &Case,
    across: usize,
    tolerance: f64,
    max_iterations: usize,
) -> SolveOptions {
    SolveOptions {
        mesh_size_mm: Some(case.problem.width_mm / across as f64),
        tolerance,
        max_iterations,
        initial: case.initial,
        grading: shell::Grading::SeedCorners(shell::Refinement::DEFAULT),
        ..SolveOptions::default()
    }
}

/// The spec-default solve options with the case's initial state: a [`Rungs::Cold`] case's
/// graded at the seed's corners, a [`Rungs::Continued`] case's `predict`'s own default mesh
/// (equal columns, its rows across a ring that can facet).
pub(crate) fn default_options(case: &Case) -> SolveOptions {
    let o = SolveOptions {
        initial: case.initial,
        ..SolveOptions::default()
    };
    match case.rungs {
        Rungs::Cold => SolveOptions {
            grading: shell::Grading::SeedCorners(shell::Refinement::DEFAULT),
            ..o
        },
        Rungs::Continued => crate::predict::resolve::default_mesh(&case.problem, &o),
    }
}

/// One solve of a case on a mesh of `across` cells across the width.
pub(crate) fn solve_one(
    case: &Case,
    across: usize,
    tolerance: f64,
    max_iterations: usize,
) -> Result<Run> {
    solve_with(
        case,
        across,
        &options(case, across, tolerance, max_iterations),
    )
}

/// The facets of a solve started from a polygon seed, as the prediction's classifier counts
/// them (it bins by angle, so graded columns weigh as equal ones do).
fn facets(case: &Case, sol: &shell::Solution) -> Option<usize> {
    let p = &case.problem;
    let corners = shell::initial::corners_rad(case.initial, p.span.angle_rad(), p.span.is_closed());
    if corners.is_empty() {
        return sol.facets;
    }
    crate::predict::solve::classify_solution(sol, p.span, p.mid_radius_mm, p.width_mm).facets
}

fn solve_with(case: &Case, across: usize, o: &SolveOptions) -> Result<Run> {
    run_of(case, across, o, &shell::solve(&case.problem, o)?)
}

fn run_of(case: &Case, across: usize, o: &SolveOptions, sol: &shell::Solution) -> Result<Run> {
    let value = match case.quantity {
        Quantity::Energy => sol.energy.total,
        Quantity::Overcurvature => sol
            .overcurvature
            .ok_or_else(|| Error::Solver(format!("{}: the solve measured no lambda", case.id)))?,
    };
    Ok(Run {
        across,
        triangles: sol.triangles,
        tolerance: o.tolerance,
        iterations: sol.iterations,
        wall_s: sol.wall_s,
        stop: sol.stop,
        overcurvature: sol.overcurvature,
        energy: sol.energy.total,
        facets: facets(case, sol),
        value,
    })
}
