//! Numerical stability over the corners of the parameter space: t/w from
//! 1e-3 to 0.2, kappa w from 1e-3 to 4 pi, R/w from 0.6 to 1000, nu from 0 to 0.5, open arcs
//! from 5 to 359 deg and closed rings. Every solve must: not panic, return finite positions,
//! energies and lambda, never raise the energy between accepted Newton steps, either converge
//! or name why it stopped, and give bit-identical results when run twice. A grid too coarse
//! for the corner is refused up front, naming the setting and a value that works.
//!
//! The fast part (CI) solves each corner on a small mesh and the 72 crossed corners on 200
//! triangles; the long sweep (`cargo test --release --test tests -- --ignored stress_sweep`)
//! adds the large meshes and solves each refused grid past its refusal, printing a summary:
//! every corner converges or is refused.

use ribbonfab::shell::{self, Kappa, Problem, Solution, SolveOptions, StopReason};
use ribbonfab::spec::{Initial, Span};
use std::f64::consts::PI;

/// One corner of the parameter space.
#[derive(Debug, Clone, Copy)]
struct Corner {
    t_over_w: f64,
    kappa_w: f64,
    r_over_w: f64,
    nu: f64,
    /// None: closed ring.
    opening_deg: Option<f64>,
    triangles: usize,
}

const BASE: Corner = Corner {
    t_over_w: 0.05,
    kappa_w: 0.5 * PI,
    r_over_w: 10.0,
    nu: 0.5,
    opening_deg: Some(180.0),
    triangles: 400,
};

const W_MM: f64 = 10.0;

fn problem(c: &Corner) -> Problem {
    Problem {
        mid_radius_mm: c.r_over_w * W_MM,
        width_mm: W_MM,
        span: match c.opening_deg {
            Some(d) => Span::Arc {
                opening_rad: d.to_radians(),
            },
            None => Span::Closed,
        },
        thickness_mm: c.t_over_w * W_MM,
        poisson: c.nu,
        kappa: Kappa::Constant(c.kappa_w / W_MM),
    }
}

fn options(c: &Corner) -> SolveOptions {
    SolveOptions {
        target_triangles: c.triangles,
        initial: Initial::Flat,
        ..SolveOptions::default()
    }
}

/// What went wrong with one solve (empty: nothing).
fn violations(sol: &Solution) -> Vec<String> {
    let mut v = Vec::new();
    if sol.mesh.positions.iter().flatten().any(|x| !x.is_finite()) {
        v.push("non-finite position".into());
    }
    let e = &sol.energy;
    if !(e.total.is_finite() && e.stretching.is_finite() && e.bending.is_finite()) {
        v.push(format!("non-finite energy {e:?}"));
    }
    if e.stretching < 0.0 || e.bending < 0.0 {
        v.push(format!("negative energy part {e:?}"));
    }
    if let Some(l) = sol.overcurvature {
        if !l.is_finite() {
            v.push(format!("non-finite lambda {l}"));
        }
    }
    if sol.energy_history.iter().any(|u| !u.is_finite()) {
        v.push("non-finite energy in the history".into());
    }
    for (k, w) in sol.energy_history.windows(2).enumerate() {
        if w[1] > w[0] {
            v.push(format!(
                "energy rose at accepted step {}: {:e} -> {:e}",
                k + 1,
                w[0],
                w[1]
            ));
            break;
        }
    }
    // The reported state is the last accepted one: its energy is the last in the history.
    if let Some(&last) = sol.energy_history.last() {
        let rel = (last - e.total).abs() / e.total.abs().max(f64::MIN_POSITIVE);
        if rel > 1e-9 {
            v.push(format!(
                "reported energy {:e} is not the last accepted one {last:e}",
                e.total
            ));
        }
    }
    if sol.converged != (sol.stop == StopReason::Converged) {
        v.push(format!(
            "converged = {} but stop = {}",
            sol.converged,
            sol.stop.as_str()
        ));
    }
    if !sol.gradient_norm.is_finite() {
        v.push("non-finite gradient norm".into());
    }
    v
}

fn same_bits(a: &Solution, b: &Solution) -> bool {
    let bits = |s: &Solution| -> Vec<u64> {
        s.mesh
            .positions
            .iter()
            .flatten()
            .chain(s.energy_history.iter())
            .chain(
                [
                    s.energy.total,
                    s.gradient_norm,
                    s.overcurvature.unwrap_or(0.0),
                ]
                .iter(),
            )
            .map(|x| x.to_bits())
            .collect()
    };
    a.iterations == b.iterations && a.stop == b.stop && bits(a) == bits(b)
}

/// The outcome of one corner.
#[derive(Debug)]
enum Outcome {
    Ok(Box<Solution>),
    /// The grid was refused up front as too coarse (the message, naming the setting and a
    /// value that works).
    Refused(String),
    /// The solver returned any other error (what it said).
    Error(String),
    /// The solver panicked.
    Panic(String),
}

fn run(c: &Corner) -> Outcome {
    run_with(c, &options(c))
}

/// [`run`] with other solver options.
fn run_with(c: &Corner, o: &SolveOptions) -> Outcome {
    let p = problem(c);
    match std::panic::catch_unwind(|| shell::solve(&p, o)) {
        Ok(Ok(s)) => Outcome::Ok(Box::new(s)),
        Ok(Err(e)) => refused(&e.to_string()).map_or(Outcome::Error(e.to_string()), |m| {
            Outcome::Refused(m.to_string())
        }),
        Err(e) => Outcome::Panic(
            e.downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default(),
        ),
    }
}

/// A too-coarse refusal: it names the setting given (`solver.target_triangles` or
/// `solver.mesh_size_mm`) and a value of both that works.
fn refused(message: &str) -> Option<&str> {
    let names_key = message.starts_with("`solver.target_triangles`")
        || message.starts_with("`solver.mesh_size_mm`");
    let suggests = message.contains("set solver.target_triangles = ")
        && message.contains(" or solver.mesh_size_mm = ");
    (names_key && suggests).then_some(message)
}

/// The triangles a refusal suggests.
fn suggested_triangles(message: &str) -> usize {
    let rest = message
        .rsplit_once("set solver.target_triangles = ")
        .expect("a suggestion")
        .1;
    rest.split(|c: char| !c.is_ascii_digit())
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// Solve a corner twice and assert every property.
fn check(c: Corner) -> Solution {
    check_with(c, &options(&c))
}

/// [`check`] with other solver options.
fn check_with(c: Corner, o: &SolveOptions) -> Solution {
    let a = match run_with(&c, o) {
        Outcome::Ok(s) => *s,
        other => panic!("{c:?}: {other:?}"),
    };
    let v = violations(&a);
    assert!(v.is_empty(), "{c:?}: {v:?}");
    let b = match run_with(&c, o) {
        Outcome::Ok(s) => *s,
        other => panic!("{c:?} (second run): {other:?}"),
    };
    assert!(same_bits(&a, &b), "{c:?}: two runs differ");
    a
}

fn with(f: impl FnOnce(&mut Corner)) -> Corner {
    let mut c = BASE;
    f(&mut c);
    c
}

#[test]
fn stress_base_converges_near_the_analytic_lambda() {
    let s = check(BASE);
    assert!(s.converged, "{:?}", s.stop);
    let l = s.overcurvature.unwrap();
    // eq. lambda gives 1.063 for kappa w = pi/2; a 400-triangle mesh is within a few percent.
    let analytic = ribbonfab::theory::overcurvature(BASE.kappa_w);
    assert!((l - analytic).abs() < 0.03, "lambda {l} vs {analytic}");
}

#[test]
fn stress_thin() {
    check(with(|c| c.t_over_w = 1e-3));
}

#[test]
fn stress_thick() {
    check(with(|c| c.t_over_w = 0.2));
}

#[test]
fn stress_nearly_flat_reference_gives_lambda_one() {
    // kappa w -> 0: no frustration, lambda -> 1 (eq. lambda, 1 + (kw)^2/40).
    let s = check(with(|c| c.kappa_w = 1e-3));
    let l = s.overcurvature.unwrap();
    assert!((l - 1.0).abs() < 1e-3, "lambda {l}");
}

// kappa w = 4 pi (t/w = 0.05, R/w = 10, half-ring, 400 triangles) once caught newton.rs's
// round-off branch accepting a step that raised U by 1e-14 relative (step 64,
// 2.3662570599995245e-3 -> 2.3662570599995263e-3); that branch now requires no rise.
#[test]
fn stress_strongly_curved() {
    check_refused_then_suggested(with(|c| c.kappa_w = 4.0 * PI));
}

/// A corner whose grid is too coarse for its rolled cross-section is refused up front, and
/// the grid the refusal suggests is accepted and solves with every property.
fn check_refused_then_suggested(c: Corner) -> Solution {
    let m = match run(&c) {
        Outcome::Refused(m) => m,
        other => panic!("{c:?}: expected a refusal, got {other:?}"),
    };
    let n = suggested_triangles(&m);
    assert!(n > c.triangles, "{c:?}: suggests {n} triangles: {m}");
    // A refusal promises an accepted grid, not convergence: the thin ring's suggested grid
    // does not converge (docs/solver.md), and its properties are checked within a budget
    // of 1000 iterations, solved twice, rather than the default's.
    let fixed = Corner { triangles: n, ..c };
    let o = SolveOptions {
        max_iterations: 1000,
        ..options(&fixed)
    };
    let s = check_with(fixed, &o);
    eprintln!(
        "{fixed:?}: {} in {} iterations",
        s.stop.as_str(),
        s.iterations
    );
    s
}

// kappa w = 1e-3 on a 359-degree arc of R = 10 m: U falls to 6e-20, where the gradient is
// round-off (positions of size R carry errors of eps R) and no step can lower U; the solver
// recognises the floor (the gradient at a translated copy differs by as much as the gradient
// itself) and reports convergence instead of a stalled line search.
#[test]
fn stress_unfrustrated_huge_arc_converges_at_the_round_off_floor() {
    let s = check(with(|c| {
        c.t_over_w = 1e-3;
        c.kappa_w = 1e-3;
        c.r_over_w = 1000.0;
        c.opening_deg = Some(359.0);
        c.triangles = 200;
    }));
    assert_converged_at_a_floor(&s);
    let l = s.overcurvature.unwrap();
    assert!((l - 1.0).abs() < 1e-3, "lambda {l}");
}

// A thin tight ring (R/w = 0.6, t/w = 1e-3, kappa w = pi, nu = 0.5) reaches, after about
// 1250 iterations (within the default budget), a state where the true Hessian factors and
// the Newton decrement -g.d lies under U's round-off: no step can pass Armijo though
// |g| / |g0| is near 1e-6. The solver reports that energy floor as convergence.
#[test]
fn stress_energy_round_off_floor_converges() {
    let c = with(|c| {
        c.t_over_w = 1e-3;
        c.r_over_w = 0.6;
        c.kappa_w = PI;
        c.opening_deg = None;
        c.triangles = 200;
    });
    let s = shell::solve(&problem(&c), &options(&c)).unwrap();
    let v = violations(&s);
    assert!(v.is_empty(), "{v:?}");
    assert_converged_at_a_floor(&s);
}

/// Converged, but not by the gradient tolerance (1e-8): by a round-off floor.
fn assert_converged_at_a_floor(s: &Solution) {
    assert!(
        s.converged,
        "{:?} after {} iterations",
        s.stop, s.iterations
    );
    assert!(
        s.gradient_norm > 1e-8,
        "the tolerance itself was met: {}",
        s.gradient_norm
    );
}

// The floor test must not pass off an unfinished solve as converged.
#[test]
fn stress_iteration_limit_is_not_mistaken_for_the_round_off_floor() {
    let o = SolveOptions {
        max_iterations: 3,
        ..options(&BASE)
    };
    let s = shell::solve(&problem(&BASE), &o).unwrap();
    assert_eq!(s.stop, StopReason::MaxIterations);
    assert!(!s.converged);
}

#[test]
fn stress_tight_radius() {
    check(with(|c| c.r_over_w = 0.6));
}

#[test]
fn stress_huge_radius() {
    check(with(|c| c.r_over_w = 1000.0));
}

#[test]
fn stress_poisson_zero() {
    check(with(|c| c.nu = 0.0));
}

#[test]
fn stress_short_arc() {
    check(with(|c| c.opening_deg = Some(5.0)));
}

#[test]
fn stress_nearly_closed_arc() {
    check(with(|c| c.opening_deg = Some(359.0)));
}

#[test]
fn stress_closed_ring() {
    check(with(|c| c.opening_deg = None));
}

#[test]
fn stress_coarsest_mesh() {
    check(with(|c| c.triangles = 200));
}

#[test]
fn stress_thin_strongly_curved_ring() {
    check_refused_then_suggested(with(|c| {
        c.t_over_w = 1e-3;
        c.kappa_w = 4.0 * PI;
        c.opening_deg = None;
    }));
}

#[test]
fn stress_thick_tight_short_arc() {
    check(with(|c| {
        c.t_over_w = 0.2;
        c.r_over_w = 0.6;
        c.opening_deg = Some(5.0);
        c.nu = 0.0;
    }));
}

/// The 72 crossed corners on 200 triangles (t/w, kappa w, R/w, nu, arc or ring), in a fixed
/// order.
fn crossed_corners() -> Vec<Corner> {
    let mut corners = Vec::new();
    for &t_over_w in &[1e-3, 0.2] {
        for &kappa_w in &[1e-3, PI, 4.0 * PI] {
            for &r_over_w in &[0.6, 1000.0] {
                for &nu in &[0.0, 0.5] {
                    for &opening_deg in &[Some(5.0), Some(359.0), None] {
                        corners.push(Corner {
                            t_over_w,
                            kappa_w,
                            r_over_w,
                            nu,
                            opening_deg,
                            triangles: 200,
                        });
                    }
                }
            }
        }
    }
    corners
}

/// What a sweep of corners did, one line each.
#[derive(Default)]
struct SweepSummary {
    converged: usize,
    /// Refused up front, with the refusal.
    refused: Vec<String>,
    /// Ran and stopped short with a named reason.
    stopped: Vec<String>,
    /// A violation, an error that is not a refusal, or a panic.
    failed: Vec<String>,
}

/// Solve each corner (the small ones twice, for determinism), print a line per corner and
/// a summary. A refusal must name a triangle count whose grid the solver accepts; with
/// `probe_refused`, the refused grid is solved anyway and its stop printed.
fn sweep(corners: &[Corner], probe_refused: bool) -> SweepSummary {
    let mut sum = SweepSummary::default();
    for (k, c) in corners.iter().enumerate() {
        let start = std::time::Instant::now();
        let line = match run(c) {
            Outcome::Ok(s) => {
                let mut v = violations(&s);
                // Determinism on the small corners (a second solve of the big ones is slow).
                if c.triangles <= 1000 {
                    if let Outcome::Ok(b) = run(c) {
                        if !same_bits(&s, &b) {
                            v.push("two runs differ".into());
                        }
                    }
                }
                let desc = format!(
                    "{}, {} it, |g|/|g0| = {:.1e}, U = {:.3e}, lambda = {}",
                    s.stop.as_str(),
                    s.iterations,
                    s.gradient_norm,
                    s.energy.total,
                    s.overcurvature.map_or("-".into(), |l| format!("{l:.4}"))
                );
                if !v.is_empty() {
                    sum.failed.push(format!("{c:?}: {desc}: {v:?}"));
                } else if s.converged {
                    sum.converged += 1;
                } else {
                    sum.stopped.push(format!("{c:?}: {desc}"));
                }
                desc
            }
            Outcome::Refused(m) => {
                let n = suggested_triangles(&m);
                let fixed = Corner { triangles: n, ..*c };
                match shell::build_model(&problem(&fixed), &options(&fixed)) {
                    Ok(_) => sum.refused.push(format!("{c:?}: {m}")),
                    Err(e) => sum.failed.push(format!(
                        "{c:?}: the suggested {n} triangles are refused: {e}"
                    )),
                }
                let unrefused = if probe_refused {
                    let s = solve_refused_grid(c);
                    format!(
                        " [on the refused grid: {}, {} it]",
                        s.stop.as_str(),
                        s.iterations
                    )
                } else {
                    String::new()
                };
                format!("refused: {m}{unrefused}")
            }
            Outcome::Error(e) => {
                sum.failed.push(format!("{c:?}: error: {e}"));
                format!("error: {e}")
            }
            Outcome::Panic(e) => {
                sum.failed.push(format!("{c:?}: panic: {e}"));
                format!("panic: {e}")
            }
        };
        eprintln!(
            "[{}/{}] {c:?}: {line} ({:.2} s)",
            k + 1,
            corners.len(),
            start.elapsed().as_secs_f64()
        );
    }
    eprintln!(
        "stress sweep: {} corners, {} converged, {} refused up front, {} stopped with a reason, \
         {} failed",
        corners.len(),
        sum.converged,
        sum.refused.len(),
        sum.stopped.len(),
        sum.failed.len()
    );
    for s in &sum.refused {
        eprintln!("  refused: {s}");
    }
    for s in &sum.stopped {
        eprintln!("  stopped: {s}");
    }
    for f in &sum.failed {
        eprintln!("  FAILED: {f}");
    }
    sum
}

/// The crossed corners in CI: each converges or is refused up front, with a triangle count
/// the solver accepts.
#[test]
fn stress_crossed_corners_converge_or_are_refused() {
    let corners = crossed_corners();
    assert!(corners.len() >= 20);
    let sum = sweep(&corners, false);
    assert!(sum.failed.is_empty(), "{:?}", sum.failed);
    assert!(sum.stopped.is_empty(), "{:?}", sum.stopped);
    // Both outcomes are exercised: the subset is not all refusals.
    assert!(sum.converged >= 20 && !sum.refused.is_empty());
}

/// The long sweep: the corners crossed, plus the largest meshes. Prints a summary; fails on
/// any violation (panic, NaN, energy rise, non-determinism) and on any corner that neither
/// converges nor is refused up front.
#[test]
#[ignore]
fn stress_sweep() {
    let mut corners = crossed_corners();
    for triangles in [20_000, 100_000] {
        corners.push(Corner { triangles, ..BASE });
    }
    let sum = sweep(&corners, true);
    assert!(sum.failed.is_empty(), "{} corners failed", sum.failed.len());
    assert!(
        sum.stopped.is_empty(),
        "{} corners stopped short",
        sum.stopped.len()
    );
}

/// A corner solved on a uniform grid of `across` x `along` cells chosen directly (the
/// solver's own grid rule couples them), bypassing the too-coarse refusal: the measurement
/// the refusal's thresholds come from.
fn solve_on_grid(c: &Corner, across: usize, along: usize) -> Solution {
    solve_on_grid_with(c, across, along, &options(c))
}

/// [`solve_on_grid`] with other solver options.
fn solve_on_grid_with(c: &Corner, across: usize, along: usize, o: &SolveOptions) -> Solution {
    use ribbonfab::shell::mesh::Mesh;
    use ribbonfab::shell::model::{Geometry, Model};
    let p = problem(c);
    let span = p.span.angle_rad();
    let closed = p.span.is_closed();
    let (s_range, nt) = if closed {
        ([0.0, span], along)
    } else {
        ([-0.5 * span, 0.5 * span], along + 1)
    };
    let half_w = 0.5 * p.width_mm;
    let mesh = Mesh::grid(across + 1, nt, [-half_w, half_w], s_range, closed);
    let r = p.mid_radius_mm;
    let kappa = &p.kappa;
    let model = Model::new(
        mesh,
        Geometry::Arc { mid_radius_mm: r },
        &|u| kappa.at(r, u),
        p.poisson,
        p.thickness_mm,
    );
    let q0 =
        ribbonfab::shell::initial::state(&model, o.initial, kappa.at(r, 0.0), span, p.width_mm);
    shell::solve_model(&model, q0, o, None).unwrap()
}

/// A corner solved on the grid the solver would build for it, past the refusal.
fn solve_refused_grid(c: &Corner) -> Solution {
    let p = problem(c);
    let (across, along) = shell::mesh::resolution(
        p.width_mm,
        p.mid_radius_mm * p.span.angle_rad(),
        c.triangles,
        None,
        0,
        p.span.is_closed(),
    );
    solve_on_grid(c, across, along)
}

/// The measurement behind the refusal's two thresholds: corners solved from flat on grids
/// of chosen rows across and cell aspect, printing the stop, the iterations, the cross-section
/// turn per row (kappa w / rows) and the cell aspect (length along / width across). With the
/// budget of 1000 iterations the thresholds were measured with (docs/solver.md).
#[test]
#[ignore]
fn stress_rows_and_aspect_measurement() {
    let mut runs: Vec<(Corner, usize, usize)> = Vec::new();
    // Rows across a rolled cross-section: thick, strongly curved corners on square-ish cells.
    for &(t_over_w, r_over_w, opening_deg) in &[
        (0.2, 0.6, None),
        (0.2, 10.0, Some(180.0)),
        (0.05, 10.0, Some(180.0)),
        (1e-3, 10.0, Some(180.0)),
    ] {
        for &kappa_w in &[PI, 2.0 * PI, 4.0 * PI] {
            for across in [2usize, 4, 6, 8, 12] {
                let c = Corner {
                    t_over_w,
                    kappa_w,
                    r_over_w,
                    opening_deg,
                    ..BASE
                };
                let length = r_over_w * opening_deg.map_or(2.0 * PI, f64::to_radians);
                // Square cells, capped at 60 along to keep the measurement small.
                let mut along = ((length * across as f64).round() as usize).clamp(4, 60);
                if opening_deg.is_none() && along % 2 == 1 {
                    along += 1;
                }
                runs.push((c, across, along));
            }
        }
    }
    // Cell aspect: a thin and a thick corner at R/w = 1000, 2 rows, ever longer cells.
    for &t_over_w in &[1e-3, 0.05, 0.2] {
        for &kappa_w in &[1.0, PI] {
            for along in [50usize, 125, 250, 500, 1250] {
                let c = Corner {
                    t_over_w,
                    kappa_w,
                    r_over_w: 1000.0,
                    opening_deg: Some(359.0),
                    ..BASE
                };
                runs.push((c, 2, along));
            }
        }
    }
    for (c, across, along) in runs {
        let start = std::time::Instant::now();
        let o = SolveOptions {
            max_iterations: 1000,
            ..options(&c)
        };
        let s = solve_on_grid_with(&c, across, along, &o);
        let length = c.r_over_w * c.opening_deg.map_or(2.0 * PI, f64::to_radians);
        eprintln!(
            "t/w {:.0e} kw {:.3} R/w {} {:?}: {across} x {along} cells, turn {:.0} deg/row, \
             aspect {:.1}: {} in {} it, U {:.4e} ({:.1} s)",
            c.t_over_w,
            c.kappa_w,
            c.r_over_w,
            c.opening_deg,
            (c.kappa_w / across as f64).to_degrees(),
            (length / along as f64) / (1.0 / across as f64),
            s.stop.as_str(),
            s.iterations,
            s.energy.total,
            start.elapsed().as_secs_f64()
        );
    }
}

/// The slowest crossed corners, thin (t/w = 1e-3) and tight (R/w = 0.6): the nu = 0.5
/// ring at kappa w = pi and the 5-degree arcs at kappa w = 4 pi. Each on the solver's grid
/// with a budget far above the default (how many iterations it needs from flat), with the
/// geodesic acceleration (on every Gauss-Newton step, and only once straight steps stall)
/// and from the toroidal start (whether the straight steps or the start are what costs), and
/// the ring and the nu = 0 arc on other grids.
#[test]
#[ignore]
fn stress_slow_corners_measurement() {
    let ring = Corner {
        t_over_w: 1e-3,
        kappa_w: PI,
        r_over_w: 0.6,
        nu: 0.5,
        opening_deg: None,
        triangles: 200,
    };
    let arc = Corner {
        kappa_w: 4.0 * PI,
        opening_deg: Some(5.0),
        nu: 0.0,
        ..ring
    };
    let arc_nu = Corner { nu: 0.5, ..arc };
    let grid = |c: &Corner| {
        let p = problem(c);
        shell::mesh::resolution(
            p.width_mm,
            p.mid_radius_mm * p.span.angle_rad(),
            c.triangles,
            None,
            0,
            p.span.is_closed(),
        )
    };
    let mut runs: Vec<(Corner, usize, usize, &str)> = Vec::new();
    for c in [ring, arc, arc_nu] {
        let (across, along) = grid(&c);
        for how in [
            "straight",
            "geodesic",
            "geodesic on stall",
            "toroidal start",
        ] {
            runs.push((c, across, along, how));
        }
    }
    for (c, across, along) in [
        (ring, 12, 36),
        (arc, 22, 2),
        (arc, 88, 2),
        (arc, 44, 4),
        (arc, 44, 8),
    ] {
        runs.push((c, across, along, "straight"));
    }
    for (c, across, along, how) in runs {
        let o = SolveOptions {
            max_iterations: 20_000,
            geodesic: how == "geodesic",
            geodesic_on_stall: how == "geodesic on stall",
            initial: if how == "toroidal start" {
                Initial::Toroidal
            } else {
                Initial::Flat
            },
            ..options(&c)
        };
        let start = std::time::Instant::now();
        let s = solve_on_grid_with(&c, across, along, &o);
        eprintln!(
            "{c:?}: {across} x {along} cells, {how}: {} in {} it, |g|/|g0| = {:.1e}, \
             U {:.6e}, lambda {}, stable {:?} ({:.1} s)",
            s.stop.as_str(),
            s.iterations,
            s.gradient_norm,
            s.energy.total,
            s.overcurvature.map_or("-".into(), |l| format!("{l:.6}")),
            s.stable,
            start.elapsed().as_secs_f64()
        );
    }
}

/// Bad input everywhere: random valid specs give G-code, laser files and a
/// prediction that pass their invariants; random broken spec files give a clean error and
/// leave no file behind.
mod props {
    use proptest::prelude::*;
    use ribbonfab::commands::{self, Context};
    use ribbonfab::predict::{inputs, predict};
    use ribbonfab::profile::ProfileSet;
    use ribbonfab::spec::{Span, Spec};

    fn print_spec(r: f64, w: f64, open_deg: Option<f64>, kw: f64) -> String {
        let span = open_deg.map_or("closed = true".into(), |d| format!("opening_deg = {d:?}"));
        format!(
            "name = \"p\"\n[ribbon]\nmid_radius_mm = {r:?}\nwidth_mm = {w:?}\n{span}\nkappa_w = {kw:?}\npoisson = 0.36\n\
             [print]\nprinter = \"prusa-mk3s\"\nmaterial = \"pla\"\npassive_layer_mm = 0.15\nactive_layer_mm = 0.05\n\
             centre_mm = [125.0, 105.0]\n"
        )
    }

    fn cut_spec(r: f64, w: f64, open_deg: Option<f64>, kw: f64) -> String {
        let span = open_deg.map_or("closed = true".into(), |d| format!("opening_deg = {d:?}"));
        format!(
            "name = \"c\"\n[ribbon]\nmid_radius_mm = {r:?}\nwidth_mm = {w:?}\n{span}\nkappa_w = {kw:?}\n\
             [cut]\nlaser = \"generic\"\nactive = \"latex\"\npassive = \"latex\"\n"
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

        /// G-code that reads back, lays material, and puts it where the ribbon is: every
        /// extrusion within the ribbon's annulus about the centre (plus a line width), and
        /// the outermost extrusion reaching its outer edge.
        #[test]
        fn random_print_specs_give_gcode_on_the_ribbon(
            r in 30.0f64..80.0, w in 5.0f64..15.0,
            open in proptest::option::of(30.0f64..330.0), kw in 0.5f64..3.0,
        ) {
            let spec = Spec::parse(&print_spec(r, w, open, kw)).unwrap();
            let printed = ribbonfab::print::generate(&spec, &ProfileSet::bundled())
                .map_err(|e| TestCaseError::fail(format!("{e}")))?;
            let g = ribbonfab::print::parse::parse(&printed.gcode.text)
                .map_err(TestCaseError::fail)?;
            // The part's extrusions (the printer's intro line comes before the first layer).
            let ext: Vec<_> = g.moves.iter().filter(|m| m.is_extrusion() && m.layer.is_some()).collect();
            prop_assert!(!ext.is_empty());
            let mut r_max: f64 = 0.0;
            for m in &ext {
                for p in [m.from, m.to] {
                    prop_assert!(p.iter().all(|v| v.is_finite()));
                    let rho = (p[0] - 125.0).hypot(p[1] - 105.0);
                    prop_assert!(rho > r - 0.5 * w - 1.0 && rho < r + 0.5 * w + 1.0,
                        "extrusion at radius {} outside [{}, {}]", rho, r - 0.5 * w, r + 0.5 * w);
                    r_max = r_max.max(rho);
                }
            }
            prop_assert!(r_max > r + 0.5 * w - 1.0, "outer edge {} not reached", r_max);
            prop_assert!(g.layers.len() >= 2, "a bilayer has at least two layers");
        }

        /// Laser files that a strict XML reader and the DXF reader load.
        #[test]
        fn random_cut_specs_give_files_that_load(
            r in 40.0f64..90.0, w in 5.0f64..20.0,
            open in proptest::option::of(30.0f64..330.0), kw in 0.3f64..2.0,
        ) {
            let spec = Spec::parse(&cut_spec(r, w, open, kw)).unwrap();
            let plan = match ribbonfab::cut::plan(&spec, &ProfileSet::bundled()) {
                Ok(p) => p,
                // A clean refusal (sheet too large, strain too high) names the key.
                Err(e) => { prop_assert!(!e.to_string().is_empty()); return Ok(()); }
            };
            let files = ribbonfab::cut::render_files(&plan);
            prop_assert_eq!(files.len(), 4);
            for (name, text) in files {
                if name.ends_with(".svg") {
                    prop_assert!(roxmltree::Document::parse(&text).is_ok(), "{} does not parse", name);
                } else {
                    let d = dxf::Drawing::load(&mut std::io::Cursor::new(text.as_bytes()));
                    prop_assert!(d.is_ok(), "{} does not load", name);
                    prop_assert!(d.unwrap().entities().count() > 0);
                }
            }
        }
    }

    /// How many files `cut` writes for the intact spec the broken files are made from.
    fn intact_cut_files() -> usize {
        let dir = crate::common::tempdir("intact-spec");
        let spec_path = dir.join("spec.toml");
        std::fs::write(&spec_path, cut_spec(60.0, 10.0, Some(180.0), 1.57)).unwrap();
        let out = dir.join("out");
        std::fs::create_dir_all(&out).unwrap();
        let ctx = Context {
            profiles_dir: None,
            quiet: true,
        };
        commands::cut::run(&spec_path, Some(&out), &ctx).expect("the intact spec cuts");
        let n = std::fs::read_dir(&out).unwrap().count();
        let _ = std::fs::remove_dir_all(&dir);
        n
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

        /// A small prediction with finite outputs, lambda near eq. lambda's range.
        #[test]
        fn random_target_specs_give_a_finite_prediction(
            r in 20.0f64..200.0, w in 5.0f64..15.0,
            open in proptest::option::of(30.0f64..330.0), kw in 0.1f64..4.0,
            t_frac in 0.01f64..0.1, nu in 0.0f64..0.5,
        ) {
            let span = open.map_or("closed = true".into(), |d| format!("opening_deg = {d:?}"));
            let text = format!(
                "name = \"t\"\n[ribbon]\nmid_radius_mm = {r:?}\nwidth_mm = {w:?}\n{span}\nkappa_w = {kw:?}\n\
                 thickness_mm = {:?}\npoisson = {nu:?}\n[solver]\ntarget_triangles = 200\ninitial = \"flat\"\nmax_iterations = 60\n",
                t_frac * w
            );
            let mut spec = Spec::parse(&text).unwrap();
            // A grid too coarse for the ribbon is refused, naming a triangle count that
            // passes: the prediction is made there.
            let (i, _) = match inputs(&spec, &ProfileSet::bundled()) {
                Ok(v) => v,
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(super::refused(&m).is_some(), "{}", m);
                    let n = super::suggested_triangles(&m);
                    spec = Spec::parse(&text.replace("target_triangles = 200", &format!("target_triangles = {n}"))).unwrap();
                    inputs(&spec, &ProfileSet::bundled()).unwrap()
                }
            };
            let p = predict(&i, None).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            let rec = &p.record;
            prop_assert!(rec.energy.total.is_finite() && rec.energy.total >= 0.0);
            prop_assert!(p.mesh.positions.iter().flatten().all(|v| v.is_finite()));
            match spec.ribbon.span {
                Span::Arc { .. } => {
                    let l = rec.overcurvature.expect("an arc has a lambda");
                    // Frustration only ever over-curves (eq. lambda >= 1), never past 2.5.
                    prop_assert!(l.is_finite() && l > 0.95 && l < 2.5, "lambda {}", l);
                }
                Span::Closed => prop_assert!(rec.overcurvature.is_none()),
            }
        }

        /// Truncated or byte-mutated spec files: `cut` and `print` fail cleanly or succeed,
        /// never panic, and a failure writes nothing.
        #[test]
        fn broken_spec_files_give_a_clean_error_and_no_file(cut in 0usize..600, pos in 0usize..600, byte in any::<u8>()) {
            let text = cut_spec(60.0, 10.0, Some(180.0), 1.57);
            let mut bytes = text.clone().into_bytes();
            bytes.truncate(cut.min(bytes.len()));
            if !bytes.is_empty() {
                let p = pos % bytes.len();
                bytes[p] = byte;
            }
            let dir = crate::common::tempdir("broken-spec");
            let spec_path = dir.join("spec.toml");
            std::fs::write(&spec_path, &bytes).unwrap();
            let out = dir.join("out");
            std::fs::create_dir_all(&out).unwrap();
            let ctx = Context { profiles_dir: None, quiet: true };
            let res = std::panic::catch_unwind(|| commands::cut::run(&spec_path, Some(&out), &ctx));
            prop_assert!(res.is_ok(), "cut panicked");
            let written = std::fs::read_dir(&out).unwrap().count();
            match res.unwrap() {
                // A cut that succeeds writes what the intact spec's cut writes.
                Ok(_) => prop_assert_eq!(written, intact_cut_files()),
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    prop_assert_eq!(written, 0, "a failed cut left files");
                }
            }
            let gcode = dir.join("out.gcode");
            let res = std::panic::catch_unwind(|| commands::print::run(&spec_path, Some(&gcode), &ctx));
            prop_assert!(res.is_ok(), "print panicked");
            if res.unwrap().is_err() {
                prop_assert!(!gcode.exists(), "a failed print left a file");
            }
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}
