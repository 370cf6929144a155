//! Run the points of a sweep (or of one shard) in parallel, appending each finished row.

use super::grid::{Shard, Sweep, SweepPoint};
use super::point::Warm;
use super::row::{self, Row};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The CSV a sweep (or shard) writes into `dir`.
fn csv_path(dir: &Path, sweep: &Sweep, shard: Option<Shard>) -> PathBuf {
    match shard {
        None => dir.join(format!("{}.csv", sweep.name)),
        Some(s) => dir.join(format!("{}.shard-{}-of-{}.csv", sweep.name, s.k, s.n)),
    }
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// The CSV written.
    pub csv: PathBuf,
    /// Points solved by this run (converged or stopped).
    pub ran: usize,
    /// Of those, the points whose kept solve converged.
    pub converged: usize,
    /// Of those, the points whose kept solve stopped short (index, stop reason), by index:
    /// a row is written, but its shape is not a minimum.
    pub stopped: Vec<(usize, String)>,
    /// Points the CSV already held.
    pub skipped: usize,
    /// Points whose solve failed: (index, error), by index.
    pub failed: Vec<(usize, String)>,
}

/// Run every point of `sweep` in `shard` that `csv` does not hold yet. `solve` computes one
/// row; it runs in parallel.
pub fn run(
    sweep: &Sweep,
    dir: &Path,
    shard: Option<Shard>,
    solve: &(dyn Fn(&SweepPoint) -> Result<Row> + Sync),
) -> Result<RunSummary> {
    run_groups(sweep, dir, shard, false, &|p, _| {
        solve(p).map(|r| (r, None))
    })
}

/// A point's solve that may start from the shape of the point solved before it.
pub type WarmSolve<'a> = &'a (dyn Fn(&SweepPoint, Option<&Warm>) -> Result<(Row, Warm)> + Sync);

/// Run like [`run`], but each kappa w row of the grid in order of its X values, every point
/// handed the shape of the one solved before it (`solve` decides whether to start from it,
/// as [`super::solve_point_from`] does); the kappa w rows run in parallel. A point whose
/// neighbour this run did not solve (it was in the CSV already, or failed) starts cold.
pub fn run_warm(
    sweep: &Sweep,
    dir: &Path,
    shard: Option<Shard>,
    solve: WarmSolve,
) -> Result<RunSummary> {
    run_groups(sweep, dir, shard, true, &|p, w| {
        solve(p, w).map(|(r, w)| (r, Some(w)))
    })
}

/// One point's solve as the runner calls it: the row, and the shape for the next point.
type GroupSolve<'a> =
    &'a (dyn Fn(&SweepPoint, Option<&Warm>) -> Result<(Row, Option<Warm>)> + Sync);

/// The todo points in groups solved one after another: a kappa w row each when `chained`,
/// else one point each. Groups keep index order, so rows keep the grid's X order.
fn groups<'a>(todo: &[&'a SweepPoint], chained: bool) -> Vec<Vec<&'a SweepPoint>> {
    let mut out: Vec<Vec<&SweepPoint>> = Vec::new();
    for &p in todo {
        match out.last_mut() {
            Some(g) if chained && g[0].kappa_w.to_bits() == p.kappa_w.to_bits() => g.push(p),
            _ => out.push(vec![p]),
        }
    }
    out
}

fn run_groups(
    sweep: &Sweep,
    dir: &Path,
    shard: Option<Shard>,
    chained: bool,
    solve: GroupSolve,
) -> Result<RunSummary> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    crate::io::remove_stale_temps(dir);
    let csv = csv_path(dir, sweep, shard);
    let done: Vec<Row> = std::fs::read_to_string(&csv)
        .map(|t| row::read_rows(&t))
        .unwrap_or_default();
    // Rewrite the file clean (drops a partial last line), then append to it.
    crate::io::write_atomic(&csv, row::write_rows(&done).as_bytes())?;
    let todo: Vec<&SweepPoint> = sweep
        .points
        .iter()
        .filter(|p| shard.is_none_or(|s| s.contains(p.index)))
        .filter(|p| !done.iter().any(|r| r.index == p.index))
        .collect();
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv)
        .map_err(|e| Error::io(&csv, e))?;
    let file = Mutex::new(file);
    let failed = Mutex::new(Vec::new());
    groups(&todo, chained).par_iter().for_each(|g| {
        let mut warm: Option<Warm> = None;
        for p in g {
            warm = match solve(p, warm.as_ref()) {
                Ok((r, w)) => {
                    let mut f = file.lock().unwrap_or_else(|e| e.into_inner());
                    let _ = writeln!(f, "{}", r.to_csv());
                    let _ = f.flush();
                    w
                }
                // A point cut short by a stop request is not a failure: the rerun solves it.
                Err(_) if crate::interrupt::requested() => None,
                Err(e) => {
                    failed
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push((p.index, e.to_string()));
                    None
                }
            };
        }
    });
    let mut failed = failed.into_inner().unwrap_or_default();
    failed.sort();
    summarise(csv, &todo, done.len(), failed)
}

/// Leave the CSV sorted by index (so that reruns and merges are byte-stable) and count what
/// this run did.
fn summarise(
    csv: PathBuf,
    todo: &[&SweepPoint],
    skipped: usize,
    failed: Vec<(usize, String)>,
) -> Result<RunSummary> {
    let rows = row::read_rows(&std::fs::read_to_string(&csv).map_err(|e| Error::io(&csv, e))?);
    crate::io::write_atomic(&csv, row::write_rows(&rows).as_bytes())?;
    crate::interrupt::check()?;
    let this_run: Vec<&Row> = rows
        .iter()
        .filter(|r| todo.iter().any(|p| p.index == r.index))
        .collect();
    let stopped = this_run
        .iter()
        .filter(|r| !r.converged)
        .map(|r| (r.index, r.stop.clone()))
        .collect();
    Ok(RunSummary {
        csv,
        ran: this_run.len(),
        converged: this_run.iter().filter(|r| r.converged).count(),
        stopped,
        skipped,
        failed,
    })
}

/// The same ribbon on the phase plane, up to the rounding of X in a sweep file.
fn same_point(a: &Row, b: &Row) -> bool {
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-5 * x.abs().max(y.abs());
    a.closed == b.closed
        && close(a.kappa_w, b.kappa_w)
        && close(a.rtk2, b.rtk2)
        && close(a.mid_radius_mm, b.mid_radius_mm)
        && close(a.width_mm, b.width_mm)
        && close(a.poisson, b.poisson)
        && a.triangles == b.triangles
}

/// Join shard CSVs (or sweeps over interleaved grids) into one; a row present twice keeps its
/// first copy, and a converged re-run of a ribbon replaces a row that did not converge.
pub fn merge(inputs: &[PathBuf], output: &Path) -> Result<usize> {
    let mut rows: Vec<Row> = Vec::new();
    for p in inputs {
        let t = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
        for r in row::read_rows(&t) {
            // A point is its index within one sweep and its place on the phase plane, so the
            // shards of one sweep join and so do sweeps over interleaved grids.
            let same = |o: &Row| o.index == r.index && o.kappa_w == r.kappa_w && o.rtk2 == r.rtk2;
            if let Some(k) = rows.iter().position(same) {
                // The same sweep run again with a larger budget: its converged row counts.
                if !rows[k].converged && r.converged {
                    rows[k] = r;
                }
                continue;
            }
            // A re-run of a point that did not converge (another sweep, a larger iteration
            // budget) supersedes it; an unconverged re-run of a converged point adds nothing.
            match rows.iter().position(|o| same_point(o, &r)) {
                Some(k) if !rows[k].converged && r.converged => rows[k] = r,
                Some(k) if rows[k].converged && !r.converged => {}
                _ => rows.push(r),
            }
        }
    }
    crate::io::write_atomic(output, row::write_rows(&rows).as_bytes())?;
    Ok(rows.len())
}
