//! `cargo bench --bench solver`: the half-ring overcurvature case (R = 100, w = 10,
//! theta0 = 180 deg, t = 0.5, nu = 0.5, kappa w = pi/2) at 900, 3500 and 14000 triangles:
//! wall time, Newton iterations and lambda. Pass triangle counts as arguments to override,
//! `--kw X` for another kappa w, `--t T` for another thickness, `--nu N` for another Poisson ratio, `--r R` for another
//! mid-radius, `--closed` for a ring, `--opening-deg D` for another arc, `--exact-below X`
//! for the true-Hessian switch, `--max-it N` for the iteration
//! budget, `--once` for one run instead of three, `--toroidal` / `--overcurved` / `--polygon N` for the
//! initial state, `--descent N` for N steps of steepest descent (the paper's method) with
//! lambda along the way, `--coarse N` to solve on N triangles first and prolongate that
//! state to each target mesh (coarse-to-fine continuation), `--geodesic` for
//! every step (Gauss-Newton and true-Hessian) along its geodesic acceleration,
//! `--geodesic-on-stall` for the Gauss-Newton steps only once straight ones stall,
//! `--geodesic-exact` for the true-Hessian steps only (what `predict` does on a closed
//! ring's polygon seeds), `--tol X` for Newton's tolerance, `--history` for U every 10
//! iterations. Staged solves: `--coarse-geodesic` bends only the coarse stage of `--coarse`,
//! `--fine-exact-below X` sets the second stage's switch to the true Hessian, `--t-from T`
//! solves at thickness T first and then at `--t` from there (continuation in thickness).
//! `--buckle A K` adds an out-of-plane `A cos(K theta)` (mm) to the initial state (a
//! polygon seed buckled into a saddle for K = 2; docs/solver.md, "Faceted rings").
//! `--across N` puts at least N cells across the width, with fewer columns for the same
//! triangles (docs/solver.md, "Rows across a faceted ring").
use ribbonfab::shell::{solve, Initial, Kappa, Problem, Solution, SolveOptions, Span};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut sizes = Vec::new();
    let mut kw = std::f64::consts::FRAC_PI_2;
    let mut thickness_mm = 0.5;
    let mut poisson = 0.5;
    let mut mid_radius_mm = 100.0;
    let mut closed = false;
    let mut opening_deg = 180.0;
    let mut max_iterations = SolveOptions::default().max_iterations;
    let mut runs = 3;
    let mut descent = None;
    let mut exact_below = SolveOptions::default().exact_below;
    let mut initial = Initial::Flat;
    let mut coarse = None;
    let mut history = false;
    let mut geodesic = SolveOptions::default().geodesic;
    let mut geodesic_on_stall = SolveOptions::default().geodesic_on_stall;
    let mut geodesic_exact = SolveOptions::default().geodesic_exact;
    let mut tolerance = SolveOptions::default().tolerance;
    let mut stage = Stage::default();
    let mut buckle: Option<(f64, f64)> = None;
    let mut min_across = SolveOptions::default().min_across;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--kw" => {
                kw = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("--kw needs a number")
            }
            "--t" => {
                thickness_mm = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("--t needs a number")
            }
            "--exact-below" => {
                exact_below = it.next().and_then(|v| v.parse().ok()).expect("a number")
            }
            "--nu" => poisson = it.next().and_then(|v| v.parse().ok()).expect("a number"),
            "--r" => mid_radius_mm = it.next().and_then(|v| v.parse().ok()).expect("a number"),
            "--closed" => closed = true,
            "--opening-deg" => {
                opening_deg = it.next().and_then(|v| v.parse().ok()).expect("a number")
            }
            "--max-it" => {
                max_iterations = it.next().and_then(|v| v.parse().ok()).expect("a number")
            }
            "--once" => runs = 1,
            "--history" => history = true,
            "--geodesic" => geodesic = true,
            "--geodesic-on-stall" => geodesic_on_stall = true,
            "--geodesic-exact" => geodesic_exact = true,
            "--tol" => tolerance = it.next().and_then(|v| v.parse().ok()).expect("a number"),
            "--coarse" => coarse = it.next().and_then(|v| v.parse().ok()),
            "--coarse-geodesic" => stage.coarse_geodesic = true,
            "--fine-exact-below" => stage.fine_exact_below = it.next().and_then(|v| v.parse().ok()),
            "--t-from" => stage.t_from = it.next().and_then(|v| v.parse().ok()),
            "--buckle" => {
                let mut number = || it.next().and_then(|v| v.parse().ok());
                buckle = Some((
                    number().expect("--buckle needs an amplitude (mm)"),
                    number().expect("--buckle needs a lobe count"),
                ))
            }
            "--across" => {
                min_across = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("--across needs a cell count")
            }
            "--descent" => descent = it.next().and_then(|v| v.parse().ok()),
            "--toroidal" => initial = Initial::Toroidal,
            "--overcurved" => initial = Initial::Overcurved,
            "--polygon" => {
                initial = Initial::Polygon {
                    sides: it
                        .next()
                        .and_then(|v| v.parse().ok())
                        .expect("a side count"),
                }
            }
            "--bench" => {}
            s => {
                if let Ok(n) = s.parse::<usize>() {
                    sizes.push(n)
                }
            }
        }
    }
    if sizes.is_empty() {
        sizes = vec![900, 3500, 14000];
    }
    let problem = Problem {
        mid_radius_mm,
        width_mm: 10.0,
        span: if closed {
            Span::Closed
        } else {
            Span::Arc {
                opening_rad: f64::to_radians(opening_deg),
            }
        },
        thickness_mm,
        poisson,
        kappa: Kappa::Constant(kw / 10.0),
    };
    let start = std::time::Instant::now();
    let torus = problem.toroidal_state();
    println!(
        "kappa w = {kw:.4}, lambda formula = {:.4}; surface of revolution: {}",
        ribbonfab::theory::overcurvature(kw),
        torus.map_or("none (a ring)".into(), |t| format!(
            "lambda = {:.5}, U = {:.4e} (S {:.4e}, B {:.4e}), {} steps{}, {:.3} s",
            t.overcurvature,
            t.stretching + t.bending,
            t.stretching,
            t.bending,
            t.iterations,
            if t.converged { "" } else { ", not converged" },
            start.elapsed().as_secs_f64()
        ))
    );
    if let Some(max) = descent {
        return descend(&problem, sizes[0], max, initial);
    }
    println!("| target | triangles | wall (s), min / median of 3 | Newton iterations | lambda | stop | energy U, cross-section curvature |");
    println!("|---|---|---|---|---|---|---|");
    let mut profile = Vec::new();
    for n in sizes {
        let opts = SolveOptions {
            target_triangles: n,
            min_across,
            initial,
            exact_below,
            max_iterations,
            geodesic,
            geodesic_on_stall,
            geodesic_exact,
            tolerance,
            ..SolveOptions::default()
        };
        // Three runs: the machine is shared, so report the fastest and the median wall time.
        let runs: Vec<_> = (0..runs)
            .map(|_| match coarse {
                Some(c) => coarse_to_fine(&problem, &opts, c, &stage),
                None if stage.t_from.is_some() => thin_from_thick(&problem, &opts, &stage),
                None => match buckle {
                    Some(b) => buckled(&problem, &opts, b),
                    None => solve(&problem, &opts),
                },
            })
            .collect();
        match &runs[0] {
            Ok(s) => {
                eprintln!(
                    "{} triangles: facets {:?}, stable {:?}, |g|/|g0| {:.2e}, {} factorisations",
                    s.triangles, s.facets, s.stable, s.gradient_norm, s.timings.factorisations
                );
                if history {
                    let h = &s.energy_history;
                    let u = *h.last().unwrap_or(&f64::NAN);
                    for (k, e) in h.iter().enumerate().step_by(10) {
                        eprintln!("  iteration {k}: U = {e:.6e}, U - U_final = {:.3e}", e - u);
                    }
                }
                let mut walls: Vec<f64> = runs
                    .iter()
                    .map(|r| r.as_ref().map_or(f64::NAN, |s| s.wall_s))
                    .collect();
                walls.sort_by(f64::total_cmp);
                // The phase split of the fastest run.
                if let Some(f) = runs
                    .iter()
                    .flatten()
                    .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
                {
                    let parts = f.timings.parts();
                    let rest = f.wall_s - parts.iter().map(|p| p.1).sum::<f64>();
                    let cell = |v: f64| format!("{v:.3} ({:.0}%)", 100.0 * v / f.wall_s);
                    profile.push(format!(
                        "| {} | {:.3} | {} | {} |",
                        f.triangles,
                        f.wall_s,
                        parts
                            .iter()
                            .map(|&(_, v)| cell(v))
                            .collect::<Vec<_>>()
                            .join(" | "),
                        cell(rest)
                    ));
                }
                println!(
                    "| {n} | {} | {:.3} / {:.3} | {} | {:.5} | {} | U = {:.4e} (S {:.4e}, B {:.4e}), {:.4}/mm |",
                    s.triangles,
                    walls[0],
                    walls[walls.len() / 2],
                    s.iterations,
                    s.overcurvature.unwrap_or(f64::NAN),
                    s.stop.as_str(),
                    s.energy.total,
                    s.energy.stretching,
                    s.energy.bending,
                    s.cross_section_curvature_per_mm
                )
            }
            Err(e) => println!("| {n} | error: {e} |"),
        }
    }
    if !profile.is_empty() {
        println!();
        println!("Where the time goes (fastest run; s and % of its wall time):");
        println!();
        let names: Vec<&str> = ribbonfab::shell::Timings::default()
            .parts()
            .iter()
            .map(|p| p.0)
            .collect();
        println!(
            "| triangles | wall | {} | mesh, model, measure |",
            names.join(" | ")
        );
        println!("|---|---|{}---|", "---|".repeat(names.len()));
        for row in profile {
            println!("{row}");
        }
    }
}

/// `--descent N`: steepest descent (the paper's method) for up to N steps on the first mesh
/// size, printing lambda and |g|/|g0| at every power of two, then Newton's converged lambda.
fn descend(problem: &Problem, triangles: usize, max: usize, initial: Initial) {
    use ribbonfab::shell::{build_model, descent, initial as init, measure, rigid_fixed};
    let opts = SolveOptions {
        target_triangles: triangles,
        initial,
        ..SolveOptions::default()
    };
    let model = build_model(problem, &opts).expect("model");
    let theta0 = problem.span.angle_rad();
    let q0 = init::state(
        &model,
        initial,
        problem.kappa.at(problem.mid_radius_mm, 0.0),
        theta0,
        problem.width_mm,
    );
    let fixed = rigid_fixed(&model, &q0);
    let lambda = |q: &[f64]| {
        measure::overcurvature(&measure::midline(&model, q), theta0).unwrap_or(f64::NAN)
    };
    println!("| descent steps | |g|/|g0| | U | lambda |");
    println!("|---|---|---|---|");
    let start = std::time::Instant::now();
    let mut next = 1;
    descent::descend(&model, q0, &fixed, max, &mut |k, q, rel| {
        if k == next || k == max {
            let (s, b) = model.energy(q);
            println!("| {k} | {rel:.2e} | {:.6e} | {:.5} |", s + b, lambda(q));
            next *= 2;
        }
        true
    });
    let newton = solve(problem, &opts).expect("solve");
    println!(
        "descent: {:.1} s; Newton: {} iterations, U = {:.6e}, lambda = {:.5}",
        start.elapsed().as_secs_f64(),
        newton.iterations,
        newton.energy.total,
        newton.overcurvature.unwrap_or(f64::NAN)
    );
}

/// `--coarse N`: solve on N triangles, prolongate to the target mesh and solve there; the
/// wall time and iteration count are those of both solves.
fn coarse_to_fine(
    problem: &Problem,
    opts: &SolveOptions,
    coarse: usize,
    stage: &Stage,
) -> ribbonfab::error::Result<Solution> {
    use ribbonfab::shell::{build_model, prolong::prolong, solve_model};
    let start = std::time::Instant::now();
    let copts = SolveOptions {
        target_triangles: coarse,
        geodesic: opts.geodesic || stage.coarse_geodesic,
        ..opts.clone()
    };
    let cm = build_model(problem, &copts)?;
    let c = solve(problem, &copts)?;
    let fm = build_model(problem, opts)?;
    let q0 = prolong(&cm, &c.state, &fm);
    let fopts = SolveOptions {
        exact_below: stage.fine_exact_below.unwrap_or(opts.exact_below),
        ..opts.clone()
    };
    let s = solve_model(&fm, q0, &fopts, None)?;
    eprintln!(
        "coarse {} triangles: {} iterations, {:.3} s, U = {:.4e}; fine {} iterations",
        c.triangles, c.iterations, c.wall_s, c.energy.total, s.iterations
    );
    Ok(second_stage(problem, &fm, s, &c, start))
}

/// `--buckle A K`: the initial state with `A cos(K theta)` added to every vertex's height.
fn buckled(
    problem: &Problem,
    opts: &SolveOptions,
    (amplitude_mm, lobes): (f64, f64),
) -> ribbonfab::error::Result<Solution> {
    use ribbonfab::shell::{build_model, initial, solve_model};
    let start = std::time::Instant::now();
    let model = build_model(problem, opts)?;
    let kappa = problem.kappa.at(problem.mid_radius_mm, 0.0);
    let span = problem.span.angle_rad();
    let mut q0 = initial::state(&model, opts.initial, kappa, span, problem.width_mm);
    for (v, c) in model.mesh.coords.iter().enumerate() {
        q0[3 * v + 2] += amplitude_mm * (lobes * c[1]).cos();
    }
    let mut s = solve_model(&model, q0, opts, None)?;
    s.wall_s = start.elapsed().as_secs_f64();
    Ok(s)
}

/// A staged solve's second stage `s` on `fm`, with its lambda measured and the first
/// stage's iterations and the whole wall time since `start` counted in.
fn second_stage(
    problem: &Problem,
    fm: &ribbonfab::shell::model::Model,
    mut s: Solution,
    first: &Solution,
    start: std::time::Instant,
) -> Solution {
    let mid = ribbonfab::shell::measure::midline(fm, &s.state);
    s.overcurvature = match problem.span {
        Span::Arc { opening_rad } => ribbonfab::shell::measure::overcurvature(&mid, opening_rad),
        Span::Closed => None,
    };
    s.iterations += first.iterations;
    s.wall_s = start.elapsed().as_secs_f64();
    s
}

/// What the staged solves (`--coarse`, `--t-from`) change between their stages.
#[derive(Default)]
struct Stage {
    /// `--coarse-geodesic`: the coarse stage bends its steps along the geodesic
    /// acceleration, the fine one does not (unless `--geodesic`).
    coarse_geodesic: bool,
    /// `--fine-exact-below X`: the second stage's switch to the true Hessian.
    fine_exact_below: Option<f64>,
    /// `--t-from T`: solve at thickness T first (with the geodesic acceleration when
    /// `--coarse-geodesic`), then at the target thickness from there on the same mesh.
    t_from: Option<f64>,
}

/// `--t-from T`: continuation in thickness, one thick stage then the target.
fn thin_from_thick(
    problem: &Problem,
    opts: &SolveOptions,
    stage: &Stage,
) -> ribbonfab::error::Result<Solution> {
    use ribbonfab::shell::{build_model, solve_model};
    let start = std::time::Instant::now();
    let thick = Problem {
        thickness_mm: stage.t_from.unwrap_or(problem.thickness_mm),
        ..problem.clone()
    };
    let topts = SolveOptions {
        geodesic: opts.geodesic || stage.coarse_geodesic,
        ..opts.clone()
    };
    let c = solve(&thick, &topts)?;
    let fm = build_model(problem, opts)?;
    let fopts = SolveOptions {
        exact_below: stage.fine_exact_below.unwrap_or(opts.exact_below),
        ..opts.clone()
    };
    let s = solve_model(&fm, c.state.clone(), &fopts, None)?;
    eprintln!(
        "thick t = {} mm: {} iterations, U = {:.4e}; thin {} iterations",
        thick.thickness_mm, c.iterations, c.energy.total, s.iterations
    );
    Ok(second_stage(problem, &fm, s, &c, start))
}
