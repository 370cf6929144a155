//! `cargo bench --bench solver_ladder`: the time-against-error ladder (the quick plan of
//! `ribbonfab bench`), printed as markdown. `-- --solve N` instead solves the kappa w = pi/2
//! half-ring once at a target of N triangles and prints the time per Newton iteration (a
//! fixed workload to run under `perf record`).

use ribbonfab::bench::{cases, ladder, report};
use ribbonfab::shell::{self, SolveOptions};
use std::sync::Mutex;
use std::time::Instant;

fn solve_once(triangles: usize) {
    let case = cases::half_ring_half_pi();
    let o = SolveOptions {
        target_triangles: triangles,
        initial: case.initial,
        ..SolveOptions::default()
    };
    let start = Instant::now();
    let stamps = Mutex::new(Vec::new());
    let progress = |_: shell::Progress| stamps.lock().unwrap().push(start.elapsed().as_secs_f64());
    let sol = shell::solve_with_progress(&case.problem, &o, Some(&progress)).expect("solve");
    let stamps = stamps.into_inner().unwrap();
    let per_it: Vec<String> = stamps
        .windows(2)
        .map(|w| format!("{:.3}", w[1] - w[0]))
        .collect();
    println!(
        "{} triangles: {} iterations, {:.3} s total, setup (mesh, model, first assembly) {:.3} s, per iteration (s): {}",
        sol.triangles,
        sol.iterations,
        sol.wall_s,
        stamps.first().copied().unwrap_or(0.0),
        per_it.join(" ")
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--solve") {
        let n = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(3500);
        solve_once(n);
        return;
    }
    let plan = ladder::Plan::quick();
    let mut results = Vec::new();
    for case in cases::all().expect("reference cases") {
        let mut each = |r: &ladder::Run| {
            eprintln!(
                "{}: {} triangles, tol {:.0e}: {:.3} s",
                case.id, r.triangles, r.tolerance, r.wall_s
            )
        };
        results.push(ladder::run_case(&case, &plan, &mut each).expect("ladder"));
    }
    let machine = report::Machine::detect("cargo bench --bench solver_ladder");
    println!("{}", report::markdown(&results, &machine, "benchmarks.svg"));
}
