//! Newton's method on the discrete energy, with a sparse Cholesky factorisation from faer.
//!
//! Each iteration assembles per-face Hessians — Gauss-Newton `J^T Q J` away from the
//! minimum (PSD by construction, since the energy is a PSD quadratic form Q in the strains)
//! and the true Hessian near it, where Newton converges quadratically — factors the free
//! block (`cholesky`: symbolic analysis once, a diagonal shift when the true Hessian is
//! indefinite) and takes an Armijo step (`linesearch`), optionally along the parabola of
//! the step's geodesic acceleration (`system`): the linearised strains miss the
//! second-order stretch of a large rotation, which is what a thin ribbon's rolling is made
//! of, and the straight step is cut back to 1e-3..1e-2 there. It stops at the tolerance on
//! |g| / |g0| or at the round-off floor below which the tolerance cannot be met
//! (`converge`).
//!
//! A stationary point is not always a minimum: at convergence the true Hessian is tested
//! and a saddle is left along its direction of negative curvature (`saddle`;
//! [`NewtonResult::stable`] reports the test). Six coordinates of three vertices are held
//! fixed to remove rigid motions.

mod cholesky;
mod converge;
mod linesearch;
mod pattern;
mod saddle;
mod system;
mod timings;

pub(crate) use cholesky::analyse as analyse_pattern;
pub use converge::StopReason;
pub(crate) use pattern::columns as upper_columns;
pub use timings::Timings;

use super::element::HessianKind;
use super::model::Model;
use crate::error::{Error, Result};
use system::System;
use timings::{clock, Clocks};

/// How the Hessian is made PSD away from the minimum. Gauss-Newton is the one kept: true
/// per-face Hessians with their negative eigenvalues clamped or mirrored, and a trust
/// region on the true global Hessian, all took more time to the same minimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convexify {
    /// Gauss-Newton J^T Q J per face.
    GaussNewton,
}

impl Convexify {
    /// The per-face Hessian this choice assembles away from the minimum.
    fn hessian(self) -> HessianKind {
        match self {
            Convexify::GaussNewton => HessianKind::GaussNewton,
        }
    }
}

/// Newton settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonSettings {
    /// Stop when |g| / |g0| falls below this.
    pub tolerance: f64,
    /// The iteration budget. Thin ribbons on tight radii roll their cross-section from a
    /// flat start by Gauss-Newton steps cut to 1e-3..1e-2 and need over a thousand
    /// iterations (docs/solver.md, "Robustness: the stress corners").
    pub max_iterations: usize,
    /// How the Hessian is made PSD away from the minimum.
    pub convexify: Convexify,
    /// Use the true Hessian once |g| / |g0| is below this.
    pub exact_below: f64,
    /// At convergence, test the true Hessian and leave saddle points along their direction of
    /// negative curvature at most this many times (0: accept any stationary point).
    pub max_saddle_escapes: usize,
    /// Bend every step, Gauss-Newton and true-Hessian, along its geodesic acceleration (the
    /// second-order correction that keeps the strains of a large rotation unchanged). Off
    /// by default: it halves the iterations of toroidal arcs and cuts those of thin ribbons
    /// from flat sixfold, but reaches other, slightly higher minima there and is slower
    /// from polygon seeds.
    pub geodesic: bool,
    /// Bend Gauss-Newton steps along their geodesic acceleration only once straight ones
    /// stall: after [`STALL_STEPS`] straight steps in a row cut to [`STALL_LENGTH`] or less,
    /// every further Gauss-Newton step of the solve is bent, so a solve whose straight steps
    /// pass is unchanged. Off by default: it shortens a thin ribbon's rolling from flat
    /// severalfold but, like `geodesic`, can end in another nearby minimum, and changes the
    /// state some polygon seeds reach (docs/solver.md, "The rolling phase").
    pub geodesic_on_stall: bool,
    /// Bend the true-Hessian steps along their geodesic acceleration, the Gauss-Newton
    /// steps as `geodesic` and `geodesic_on_stall` say. Near a faceted ring's minimum,
    /// straight true-Hessian steps are taken in full yet creep along a soft curved valley
    /// (the corners moving along the ring); bent, they follow it. The Gauss-Newton phase
    /// before, which forms the corners of a polygon seed, stays straight: bent, it carries
    /// a seed off to another state. Off by default.
    pub geodesic_exact: bool,
    /// The |g0| the tolerance is relative to, when given: a warm start (a state carried over
    /// from another mesh) begins near a minimum, and a tolerance relative to its own small
    /// first gradient would ask for far more than the cold solve did.
    pub reference_gradient: Option<f64>,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings {
            tolerance: 1e-8,
            max_iterations: 2000,
            convexify: Convexify::GaussNewton,
            exact_below: 1e-2,
            max_saddle_escapes: 8,
            geodesic: false,
            geodesic_on_stall: false,
            geodesic_exact: false,
            reference_gradient: None,
        }
    }
}

/// Straight steps in a row (Gauss-Newton or true-Hessian) cut to [`STALL_LENGTH`] or less
/// after which [`NewtonSettings::geodesic_on_stall`] bends the Gauss-Newton steps: a few, so
/// that an occasional cut step does not switch a path whose steps are otherwise full.
pub const STALL_STEPS: usize = 3;

/// The step length at or below which a straight step counts as stalled: the rolling of a
/// thin ribbon cuts Gauss-Newton steps far below it.
pub const STALL_LENGTH: f64 = 0.125;

/// One iteration's state, for progress reporting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Iterations taken so far.
    pub iteration: usize,
    /// U at this iteration's state.
    pub energy: f64,
    /// |g| / |g0|.
    pub gradient_norm: f64,
}

/// What Newton returns.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonResult {
    /// The final state (positions, then edge angles).
    pub state: Vec<f64>,
    /// Why the iteration stopped.
    pub stop: StopReason,
    /// Newton iterations taken, saddle escapes included.
    pub iterations: usize,
    /// |g| / |g0| at the end.
    pub relative_gradient: f64,
    /// |g| at the end (free DOFs, of U).
    pub gradient_norm: f64,
    /// U after each accepted iteration, starting with the initial state.
    pub energy_history: Vec<f64>,
    /// Steps taken along a direction of negative curvature to leave a saddle point.
    pub saddle_escapes: usize,
    /// Whether the true Hessian at the final state factored as positive definite (a strict
    /// local minimum); None when the solve did not converge.
    pub stable: Option<bool>,
    /// Where the time went.
    pub timings: Timings,
}

/// The progress callback of a solve.
type Report<'a> = Option<&'a (dyn Fn(Progress) + Sync)>;

/// Minimise U over the free DOFs starting from `q0`; `fixed` lists the held DOFs.
pub fn minimize(
    model: &Model,
    q0: Vec<f64>,
    fixed: &[usize],
    settings: &NewtonSettings,
    progress: Report<'_>,
) -> Result<NewtonResult> {
    let clocks = Clocks::default();
    let mut sys = {
        let _c = clock(&clocks.setup);
        System::new(model, fixed)?
    };
    let total = |q: &[f64]| {
        let (s, b) = model.energy(q);
        s + b
    };
    let mut run = Run::start(q0, &total, sys.n())?;
    run.g0 = settings
        .reference_gradient
        .filter(|g| *g > 0.0 && g.is_finite());
    for it in 0..=settings.max_iterations {
        crate::interrupt::check()?;
        let exact = run.rel < settings.exact_below;
        if run.measure(&mut sys, it, exact, settings, &clocks, progress)? {
            let _c = clock(&clocks.checks);
            if run.leave_saddle(&mut sys, it, settings, &total) {
                continue;
            }
            break;
        }
        if it == settings.max_iterations {
            if run.at_gradient_floor(&mut sys, &clocks) {
                run.stop = StopReason::Converged;
            }
            break;
        }
        run.iterations = it + 1;
        // A large mesh's assembly, factorisation and line search are each long: a Ctrl-C
        // is honoured between them, not only once per iteration.
        crate::interrupt::check()?;
        let (d, slope, shift) = sys.newton_direction(&run.g, run.gnorm, &clocks)?;
        if converge::at_energy_floor(exact, shift, slope, run.energy) {
            // Already as low as U resolves: no step can pass Armijo, so take none.
            run.iterations = it;
            let _c = clock(&clocks.checks);
            if run.leave_saddle(&mut sys, it, settings, &total) {
                continue;
            }
            break;
        }
        // Near a closed ring's minimum the true-Hessian steps follow long curved valleys of
        // nearly isometric motion, where straight steps creep; a stall-triggered bend keeps
        // them straight unless `geodesic_exact` says otherwise.
        let stalled = settings.geodesic_on_stall && run.stalled_steps >= STALL_STEPS;
        let bend = settings.geodesic || (exact && settings.geodesic_exact) || (stalled && !exact);
        let accel = bend.then(|| {
            let _c = clock(&clocks.solve);
            sys.acceleration(&run.q, &d)
        });
        let path = linesearch::Path {
            d: &d,
            a: accel.as_deref(),
        };
        crate::interrupt::check()?;
        let step = {
            let _c = clock(&clocks.line_search);
            linesearch::search(&run.q, run.energy, &sys.free, path, slope, &total)
        };
        if accel.is_none() {
            // A bent path is not a straight one stalling: once bending, the count stays.
            run.stalled_steps = if step.t <= STALL_LENGTH {
                run.stalled_steps + 1
            } else {
                0
            };
        }
        match step.energy {
            Some(e) if !step.stalled(run.energy) => run.accept(step.state, e),
            _ => {
                let floor = converge::at_energy_floor(exact, shift, slope, run.energy);
                run.stop = converge::stalled(floor, || run.at_gradient_floor(&mut sys, &clocks));
                break;
            }
        }
    }
    let mut timings = clocks.timings();
    timings.factorisations = sys.chol.factorisations;
    Ok(run.finish(timings))
}

/// The iterate and what has been learnt about it.
struct Run {
    q: Vec<f64>,
    energy: f64,
    history: Vec<f64>,
    /// The free-DOF gradient at `q`.
    g: Vec<f64>,
    gnorm: f64,
    /// |g| of the first full assembly.
    g0: Option<f64>,
    /// |g| / |g0|, infinite until measured (and after a saddle escape, so that Newton
    /// restarts from Gauss-Newton).
    rel: f64,
    iterations: usize,
    stop: StopReason,
    escapes: usize,
    stable: Option<bool>,
    /// Straight steps in a row cut to [`STALL_LENGTH`] or less.
    stalled_steps: usize,
}

impl Run {
    /// The start at `q0`; an error when its energy is not finite.
    fn start(q0: Vec<f64>, total: &dyn Fn(&[f64]) -> f64, n: usize) -> Result<Run> {
        let energy = total(&q0);
        if !energy.is_finite() {
            return Err(Error::Solver(
                "the initial state has a non-finite energy (a degenerate triangle: a rolled \
                 start such as solver.initial = \"toroidal\" can fold a mesh cell onto itself \
                 when kappa times the cell width nears 2 pi; refine solver.target_triangles or \
                 start \"flat\")"
                    .into(),
            ));
        }
        Ok(Run {
            q: q0,
            energy,
            history: vec![energy],
            g: vec![0.0; n],
            gnorm: f64::INFINITY,
            g0: None,
            rel: f64::INFINITY,
            iterations: 0,
            stop: StopReason::MaxIterations,
            escapes: 0,
            stable: None,
            stalled_steps: 0,
        })
    }

    /// Evaluate the gradient (and, unless it already meets the tolerance, the Hessian) at
    /// `q`, report progress, and say whether the tolerance is met. In the true-Hessian
    /// phase convergence is likely, so the (cheaper) gradient is tested first.
    fn measure(
        &mut self,
        sys: &mut System<'_>,
        it: usize,
        exact: bool,
        settings: &NewtonSettings,
        clocks: &Clocks,
        progress: Report<'_>,
    ) -> Result<bool> {
        let report = |rel: f64| {
            if let Some(p) = progress {
                p(Progress {
                    iteration: it,
                    energy: self.energy,
                    gradient_norm: rel,
                });
            }
        };
        if exact {
            self.gnorm = {
                let _c = clock(&clocks.assembly);
                sys.gradient(&self.q, &mut self.g)
            };
            let g0 = self.g0.unwrap_or(self.gnorm);
            if converge::within_tolerance(self.gnorm, g0, settings.tolerance) {
                self.rel = converge::relative(self.gnorm, g0);
                report(self.rel);
                return Ok(true);
            }
        }
        let kind = if exact {
            HessianKind::Exact
        } else {
            settings.convexify.hessian()
        };
        self.gnorm = {
            let _c = clock(&clocks.assembly);
            sys.assemble(&self.q, kind, &mut self.g)
        };
        if !self.gnorm.is_finite() {
            return Err(Error::Solver(format!(
                "non-finite gradient at iteration {it}"
            )));
        }
        let g0 = *self.g0.get_or_insert(self.gnorm);
        self.rel = converge::relative(self.gnorm, g0);
        report(self.rel);
        Ok(self.rel < settings.tolerance || self.gnorm == 0.0)
    }

    /// At a stationary point: converged, unless the true Hessian has a negative mode and
    /// an escape along it lowers U (then true: iterate on from there).
    fn leave_saddle(
        &mut self,
        sys: &mut System<'_>,
        it: usize,
        settings: &NewtonSettings,
        total: &dyn Fn(&[f64]) -> f64,
    ) -> bool {
        self.stop = StopReason::Converged;
        if settings.max_saddle_escapes == 0 {
            return false;
        }
        if sys.hessian != Some(HessianKind::Exact) {
            sys.assemble(&self.q, HessianKind::Exact, &mut self.g);
        }
        let Some((_, mode)) =
            saddle::negative_mode(&sys.pattern, &sys.symbolic, &mut sys.chol, &sys.values)
        else {
            self.stable = Some(true);
            return false;
        };
        self.stable = Some(false);
        if self.escapes == settings.max_saddle_escapes || it == settings.max_iterations {
            return false;
        }
        let escaped = saddle::escape(
            &self.q,
            self.energy,
            &sys.free,
            &self.g,
            &mode,
            sys.length_mm,
            total,
        );
        let Some((q, e)) = escaped else {
            return false;
        };
        self.stop = StopReason::MaxIterations;
        self.stable = None;
        self.escapes += 1;
        self.iterations = it + 1;
        self.accept(q, e);
        self.rel = f64::INFINITY;
        true
    }

    /// Whether |g| is at its round-off floor ([`converge::at_gradient_floor`]), probed by
    /// the gradient at a rigidly translated copy of `q`.
    fn at_gradient_floor(&self, sys: &mut System<'_>, clocks: &Clocks) -> bool {
        let _c = clock(&clocks.checks);
        let moved = converge::translated(&self.q, sys.model.vertex_count(), sys.length_mm);
        let mut gt = vec![0.0; sys.n()];
        sys.gradient(&moved, &mut gt);
        converge::at_gradient_floor(&self.g, &gt, self.gnorm, self.g0.unwrap_or(self.gnorm))
    }

    fn accept(&mut self, q: Vec<f64>, energy: f64) {
        self.q = q;
        self.energy = energy;
        self.history.push(energy);
    }

    fn finish(self, timings: Timings) -> NewtonResult {
        NewtonResult {
            state: self.q,
            stop: self.stop,
            iterations: self.iterations,
            relative_gradient: self.rel,
            gradient_norm: self.gnorm,
            energy_history: self.history,
            saddle_escapes: self.escapes,
            stable: self.stable,
            timings,
        }
    }
}
