//! The benchmark's outputs: a markdown document (the tables of `docs/benchmarks.md`) and an
//! SVG plot of relative error against wall time with each case's Pareto front.

use super::ladder::{CaseResult, Estimate, Run};
use crate::report::plot::{Axis, Chart, Scale};
use std::fmt::Write;

/// Where and how the benchmark ran (the machine line of the document).
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    /// The CPU model.
    pub cpu: String,
    /// The cores the OS gives this process.
    pub cores: usize,
    /// `rustc --version`.
    pub rustc: String,
    /// The command that produced the document.
    pub command: String,
}

impl Machine {
    /// What this process can find out about the machine: the CPU model from
    /// /proc/cpuinfo, the core count the OS gives, and `rustc --version`.
    pub fn detect(command: &str) -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        let rustc = std::process::Command::new("rustc")
            .arg("--version")
            .output()
            .ok()
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .map(|s| s.trim().to_string())
            .unwrap_or_else(|| "unknown".into());
        Machine {
            cpu,
            cores,
            rustc,
            command: command.into(),
        }
    }
}

fn fmt_err(e: Option<f64>) -> String {
    match e {
        Some(e) => format!("{:.2e}", e),
        None => "-".into(),
    }
}

/// Seven significant digits, plain for values of order one, scientific for small ones.
fn fmt_value(v: f64) -> String {
    if v.abs() >= 1e-2 {
        format!("{v:.7}")
    } else {
        format!("{v:.6e}")
    }
}

fn estimate_line(r: &CaseResult, e: &Option<Estimate>) -> String {
    match e {
        Some(e) => format!(
            "{} = {} (observed order p = {:.2} in h; the three coarser meshes give {}, a relative gap of {})",
            e.symbol,
            fmt_value(e.finest.value),
            e.finest.order,
            e.coarser.map_or("no monotone estimate".into(), |c| format!(
                "{}, p = {:.2}",
                fmt_value(c.value),
                c.order
            )),
            fmt_err(e.uncertainty())
        ),
        None => match r.finest_reference().filter(|_| r.estimate.is_none()) {
            Some(f) => format!(
                "no monotone Richardson estimate (the ladder does not converge monotonically): \
                 errors are relative to the finest mesh, {} = {} on {} triangles ({} cells \
                 across), which differs from {} cells across by {}",
                r.case.quantity.symbol(),
                fmt_value(f.run.value),
                f.run.triangles,
                f.run.across,
                f.next_across,
                fmt_err(Some(f.gap))
            ),
            None => "no monotone Richardson estimate (the ladder does not converge monotonically)"
                .into(),
        },
    }
}

/// The independent reference for an open arc: the minimum of the same energy over surfaces
/// of revolution (`theory::revolution`), beside the ladder's extrapolated values.
fn revolution_line(r: &CaseResult) -> Option<String> {
    let t = r.case.problem.toroidal_state()?;
    if !t.converged {
        return None;
    }
    let u = t.stretching + t.bending;
    let rel = |e: &Option<Estimate>, v: f64| {
        e.map_or("-".into(), |e| format!("{:+.2e}", e.finest.value / v - 1.0))
    };
    Some(format!(
        "surface of revolution (`theory::revolution`: the same energy over tori, no mesh; \
         exact for an arc whose ends do not matter): lambda = {}, U = {}; the extrapolated \
         shell differs by {} in lambda and {} in U (its free ends relax)",
        fmt_value(t.overcurvature),
        fmt_value(u),
        rel(&r.estimate, t.overcurvature),
        rel(&r.energy_estimate, u)
    ))
}

fn run_row(out: &mut String, res: &CaseResult, r: &Run, pareto: bool, label: &str) {
    let _ = writeln!(
        out,
        "| {} | {} | {:.0e} | {} | {:.3} | {} | {:.7e} | {} | {} | {} | {} |",
        label,
        r.triangles,
        r.tolerance,
        r.iterations,
        r.wall_s,
        fmt_value(r.value),
        r.energy,
        fmt_err(res.error(r)),
        r.facets.map_or("-".into(), |f| f.to_string()),
        r.stop.as_str(),
        if pareto { "*" } else { "" }
    );
}

/// The markdown document. `plot` is the SVG's file name (linked from the document).
pub fn markdown(results: &[CaseResult], machine: &Machine, plot: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Benchmarks: run time against error\n");
    let _ = writeln!(
        s,
        "Produced by `{}`. Machine: {} ({} cores available), {}. Wall times are single \
         solves on a machine shared with other jobs; errors are relative to the Richardson \
         estimate of the converged value (from the three finest meshes at the tightest \
         tolerance; see `src/bench/`).\n",
        machine.command, machine.cpu, machine.cores, machine.rustc
    );
    let _ = writeln!(s, "![error against wall time]({plot})\n");
    let _ = writeln!(s, "{METHOD}");
    let _ = writeln!(s, "## Summary\n");
    let _ = writeln!(
        s,
        "| case | quantity | extrapolated | order p | default mesh (3500 target): triangles, time (s), error |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for r in results {
        let (v, p) = match (r.estimate, r.finest_reference()) {
            (Some(e), _) => (fmt_value(e.finest.value), format!("{:.2}", e.finest.order)),
            (None, Some(f)) => (
                format!(
                    "none; finest mesh {} (gap {})",
                    fmt_value(f.run.value),
                    fmt_err(Some(f.gap))
                ),
                "not monotone".into(),
            ),
            (None, None) => ("-".into(), "-".into()),
        };
        let d = &r.default_run;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {}, {:.3}, {} |",
            r.case.id,
            r.case.quantity.symbol(),
            v,
            p,
            d.triangles,
            d.wall_s,
            fmt_err(r.error(d))
        );
    }
    let _ = writeln!(s);
    for r in results {
        let _ = writeln!(s, "## {}: {}\n", r.case.id, r.case.title);
        let _ = writeln!(s, "- {}", estimate_line(r, &r.estimate));
        if r.case.quantity.symbol() != "U" {
            let _ = writeln!(s, "- {}", estimate_line(r, &r.energy_estimate));
            if let Some(line) = revolution_line(r) {
                let _ = writeln!(s, "- {line}");
            }
        }
        match r.error_model() {
            Some((c, p)) => {
                let _ = writeln!(
                    s,
                    "- error model (least squares over the meshes with 4 or more cells across, \
                     the three finest excluded): relative error = {c:.4} n^(-{p:.3}), n the \
                     cells across the width"
                );
            }
            None if r.estimate.is_some() => {
                let _ = writeln!(
                    s,
                    "- no error model: the errors of the coarser meshes (n = 4 to the fourth \
                     finest) do not fall with n"
                );
            }
            None => {}
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "| cells across | triangles | tolerance | iterations | wall (s) | {} | U | rel. error | facets | stop | Pareto |",
            r.case.quantity.symbol()
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
        let front = r.pareto();
        for (i, run) in r.runs.iter().enumerate() {
            run_row(&mut s, r, run, front.contains(&i), &run.across.to_string());
        }
        run_row(&mut s, r, &r.default_run, false, "default");
        let _ = writeln!(s);
    }
    s
}

/// How the numbers are made (the document's method section).
const METHOD: &str = "## Method\n\n\
- Each case is solved on a ladder of structured meshes given by n, the cells across the \
width (mesh size h = w/n, so the triangle count grows as n^2), and at several Newton \
tolerances |g|/|g0| (the tolerance sweep runs on the smaller meshes only).\n\
- The faceted ring is meshed as `predict` meshes it by default (equal columns, more rows \
across than near-square cells: docs/solver.md, \"Rows across a faceted ring\"), every rung \
with the default mesh's cell aspect, and every rung starts from the default solve's state \
carried over: a thin ring has many stable states within a few percent of one another, and a \
cold start on each mesh would land in whichever is nearest. Its rungs' iterations and times \
include the default solve's.\n\
- The converged value is the Richardson extrapolation of the three finest meshes at the \
tightest tolerance, with the observed order p solved from \
(f1-f2)/(f2-f3) = (h1^p-h2^p)/(h2^p-h3^p), h = N^(-1/2) for N triangles (for a constant \
ratio r this is p = ln((f1-f2)/(f2-f3))/ln r). The three meshes one step coarser give a \
second estimate; their gap bounds the estimate's own error.\n\
- Errors are relative to that estimate; a run is on the Pareto front (*) when no other run \
of the case is both faster and more accurate. Wall time is one solve (mesh, model, Newton, \
measurements), and for a faceted rung the default solve before it.\n\
- Where the three finest meshes do not converge monotonically (a faceted state's energy can \
move between nearby minima from one mesh to the next), there is no extrapolation: errors \
are then relative to the finest mesh, whose gap to the next finest says how far that is \
trusted, and no error model is fitted.\n\
- The error model fitted here (relative error = C n^(-p)) is the one \
`[solver] tolerance_overcurvature` uses (`src/predict/accuracy.rs`).\n";

const COLOURS: [&str; 6] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
];

/// The SVG plot: relative error against wall time, log-log, one colour per case; the Pareto
/// front of each case joined by a line.
pub fn plot(results: &[CaseResult]) -> String {
    let pts: Vec<(f64, f64)> = results
        .iter()
        .flat_map(|r| {
            r.runs
                .iter()
                .filter_map(move |run| r.error(run).map(|e| (run.wall_s, e)))
        })
        .filter(|(t, e)| *t > 0.0 && *e > 0.0 && t.is_finite() && e.is_finite())
        .collect();
    let decade = |v: f64, up: bool| {
        let l = v.log10();
        10f64.powf(if up { l.ceil() } else { l.floor() })
    };
    let (tmin, tmax, emin, emax) = pts.iter().fold(
        (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64),
        |(a, b, c, d), &(t, e)| (a.min(t), b.max(t), c.min(e), d.max(e)),
    );
    let (tmin, tmax, emin, emax) = if pts.is_empty() {
        (1e-3, 1.0, 1e-6, 1.0)
    } else {
        (
            decade(tmin, false),
            decade(tmax, true).max(10.0 * decade(tmin, false)),
            decade(emin, false),
            decade(emax, true).max(10.0 * decade(emin, false)),
        )
    };
    let mut c = Chart::new(
        "Relative error against wall time",
        Axis {
            min: tmin,
            max: tmax,
            scale: Scale::Log10,
            label: "wall time (s)".into(),
        },
        Axis {
            min: emin,
            max: emax,
            scale: Scale::Log10,
            label: "relative error vs Richardson estimate".into(),
        },
        720.0,
        480.0,
    );
    for (k, r) in results.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let mine: Vec<(f64, f64)> = r
            .runs
            .iter()
            .filter_map(|run| r.error(run).map(|e| (run.wall_s, e)))
            .filter(|(t, e)| *t > 0.0 && *e > 0.0)
            .collect();
        let mut front: Vec<(f64, f64)> = r
            .pareto()
            .into_iter()
            .map(|i| (r.runs[i].wall_s, r.error(&r.runs[i]).unwrap_or(f64::NAN)))
            .filter(|(t, e)| *t > 0.0 && *e > 0.0)
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        c.line(&front, colour, 1.5, None);
        let label = format!("{} ({})", r.case.id, r.case.quantity.symbol());
        c.markers(&mine, colour, 3.5, Some(&label));
    }
    c.finish().to_string()
}
