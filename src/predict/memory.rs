//! Whether a prediction fits in memory, judged before any solve: the prediction's peak is
//! [`crate::shell::budget`]'s estimate of one solve times the starts solved at once. A
//! prediction that would not fit is refused with the estimate, the memory available and the
//! largest `solver.target_triangles` that fits; after the solve the record sets the process's
//! measured peak beside the estimate.

use super::resolve::Inputs;
use crate::error::{Error, Result};
use crate::shell::budget::{self, Estimate};
use crate::shell::SolveOptions;
use serde::{Deserialize, Serialize};

/// The environment variable that sets the memory a prediction may use, in MiB (it replaces
/// the system's available memory; for tests and shared machines).
pub const LIMIT_ENV: &str = "RIBBONFAB_MEMORY_LIMIT_MB";

/// The share of the system's available memory a prediction may plan to use: the rest is
/// the margin for the estimate's error and for other programs.
const AVAILABLE_SHARE: f64 = 0.8;

/// Resident bytes of the process before any solve (binary, thread stacks, spec, profiles).
const BASE_BYTES: u64 = 8 << 20;

/// What `predict --json` reports under `memory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MemoryRecord {
    /// The prediction's estimated peak resident memory, in bytes.
    pub estimated_peak_bytes: u64,
    /// The process's peak resident memory after the solve (Linux `VmHWM`), in bytes; null
    /// where the system does not report it.
    pub measured_peak_bytes: Option<u64>,
    /// The estimated wall time of the prediction, in seconds (a typical iteration count:
    /// within a factor of a few).
    pub estimated_s: f64,
}

/// The cost of a whole prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// One solve's estimate.
    pub solve: Estimate,
    /// Solves running at once (the starts solved in parallel).
    pub concurrent: usize,
    /// Peak resident bytes of the prediction.
    pub peak_bytes: u64,
    /// Estimated wall time, in seconds.
    pub seconds: f64,
}

/// Starts solved at once, and rounds of them (a fallback start is one more round).
fn parallelism(i: &Inputs) -> (usize, usize) {
    let threads = rayon::current_num_threads().max(1);
    let starts = i.candidates.len().max(1);
    let concurrent = starts.min(threads);
    let rounds = starts.div_ceil(threads) + usize::from(i.fallback.is_some());
    (concurrent, rounds)
}

fn cost(i: &Inputs, solve: Estimate) -> Cost {
    let (concurrent, rounds) = parallelism(i);
    Cost {
        solve,
        concurrent,
        peak_bytes: BASE_BYTES + concurrent as u64 * solve.peak_bytes,
        seconds: rounds as f64 * solve.solve_s(),
    }
}

/// The estimate of a prediction from the mesh, pattern and symbolic factorisation.
pub fn estimate(i: &Inputs) -> Result<Cost> {
    Ok(cost(i, budget::estimate(&i.problem, &i.options)?))
}

/// The estimate of a prediction from the mesh resolution alone.
pub fn closed_form(i: &Inputs) -> Cost {
    cost(i, budget::closed_form(&i.problem, &i.options))
}

/// The memory a prediction may use, in bytes: [`LIMIT_ENV`] when set, else a share of the
/// system's available memory; None when neither is known (then nothing is refused).
pub fn limit_bytes() -> Result<Option<u64>> {
    if let Ok(text) = std::env::var(LIMIT_ENV) {
        return match text.trim().parse::<f64>() {
            Ok(mb) if mb.is_finite() && mb > 0.0 => Ok(Some((mb * 1048576.0) as u64)),
            _ => Err(Error::invalid(
                LIMIT_ENV,
                text,
                "expected a positive number of MiB, e.g. 2048",
            )),
        };
    }
    Ok(proc_field("/proc/meminfo", "MemAvailable:").map(|b| (AVAILABLE_SHARE * b as f64) as u64))
}

/// The process's peak resident memory so far (Linux `VmHWM`), in bytes.
pub fn measured_peak_bytes() -> Option<u64> {
    proc_field("/proc/self/status", "VmHWM:")
}

/// A `name:  N kB` line of a /proc file, in bytes.
fn proc_field(path: &str, name: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kb: u64 = line[name.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// The prediction's cost, or the refusal when it does not fit in `limit` bytes. A request
/// whose closed form is over a gigabyte is judged by it alone, without building anything.
pub fn check(i: &Inputs, limit: Option<u64>) -> Result<Cost> {
    let Some(limit) = limit else {
        return estimate(i);
    };
    let rough = closed_form(i);
    // A large request is judged by the closed form with a safety factor: its exact estimate
    // would build the model and order the pattern, gigabytes and minutes of its own.
    let cost = if rough.peak_bytes > EXACT_CHECK_MAX_BYTES {
        Cost {
            peak_bytes: (CLOSED_FORM_SAFETY * rough.peak_bytes as f64) as u64,
            ..rough
        }
    } else {
        estimate(i)?
    };
    if cost.peak_bytes <= limit {
        return Ok(cost);
    }
    let scale = cost.peak_bytes as f64 / rough.peak_bytes as f64;
    Err(Error::Memory {
        key: "solver.target_triangles".into(),
        triangles: cost.solve.triangles,
        estimated_bytes: cost.peak_bytes,
        available_bytes: limit,
        fits: largest_fitting(i, limit, scale)?,
    })
}

/// Above this closed-form size the suggested mesh is not checked by the exact estimate:
/// building its model, pattern and ordering would itself cost what the refusal saves.
const EXACT_CHECK_MAX_BYTES: u64 = 1 << 30;

/// How far the closed form may fall below the exact estimate (the tests bound the ratio by
/// this factor), applied where only the closed form is computed.
const CLOSED_FORM_SAFETY: f64 = 2.0;

/// The share of the limit a suggestion aims at when only the closed form judges it.
const ROUGH_MARGIN: f64 = 0.9;

/// The largest `target_triangles` whose estimate fits in `limit` (at least the spec's
/// smallest mesh): bisection on the closed form scaled by `scale` (the exact estimate over
/// the closed form at the request), then, for a mesh small enough to check cheaply, shrunk
/// until the exact estimate fits; a larger one aims at [`ROUGH_MARGIN`] of the limit.
pub fn largest_fitting(i: &Inputs, limit: u64, scale: f64) -> Result<usize> {
    const SMALLEST: usize = 50;
    let with = |t: usize| {
        let mut j = i.clone();
        j.options = SolveOptions {
            target_triangles: t,
            mesh_size_mm: None,
            ..i.options.clone()
        };
        j
    };
    let rough = |t: usize| scale * closed_form(&with(t)).peak_bytes as f64;
    let largest_rough = |budget: f64| {
        let (mut lo, mut hi) = (SMALLEST, i.options.target_triangles.max(2 * SMALLEST));
        while rough(hi) <= budget && hi < 1 << 26 {
            hi *= 2;
        }
        while hi - lo > 1 + lo / 100 {
            let mid = lo + (hi - lo) / 2;
            if rough(mid) <= budget {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    };
    let mut t = largest_rough(limit as f64);
    if rough(t) > EXACT_CHECK_MAX_BYTES as f64 {
        return Ok(largest_rough(ROUGH_MARGIN * limit as f64));
    }
    while t > SMALLEST && estimate(&with(t))?.peak_bytes > limit {
        t = (t * 9 / 10).max(SMALLEST);
    }
    Ok(t)
}

/// The record's `memory` for a prediction of estimated `cost`, measured now.
pub fn record(cost: &Cost) -> MemoryRecord {
    MemoryRecord {
        estimated_peak_bytes: cost.peak_bytes,
        measured_peak_bytes: measured_peak_bytes(),
        estimated_s: cost.seconds,
    }
}
