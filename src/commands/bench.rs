//! `ribbonfab bench`: the time-against-error ladder over the reference cases, written as
//! `benchmarks.md` and `benchmarks.svg` into the output folder.
//!
//! The folder is a new one unless the user names it, and a named folder's earlier results
//! are replaced only with `--overwrite`: the repository's own docs/benchmarks.md is such a
//! folder's file, and a run from the checkout must not silently rewrite it.

use super::{Context, Outcome};
use crate::bench::{cases, ladder, report};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The files a bench writes.
const FILES: [&str; 2] = ["benchmarks.md", "benchmarks.svg"];

/// The first `ribbonfab-bench-N` (N = 1, 2, ...) in `parent` that does not exist yet.
pub fn fresh_folder(parent: &Path) -> PathBuf {
    (1..)
        .map(|n| parent.join(format!("ribbonfab-bench-{n}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| parent.join("ribbonfab-bench"))
}

/// Where to write: the named folder (refused up front, before a minute of solving, when it
/// already holds results and `overwrite` is off) or a fresh one in the current folder.
fn output_folder(out: Option<&Path>, overwrite: bool) -> Result<PathBuf> {
    let Some(out) = out else {
        return Ok(fresh_folder(Path::new(".")));
    };
    if !overwrite {
        if let Some(f) = FILES.iter().map(|f| out.join(f)).find(|p| p.exists()) {
            return Err(Error::invalid(
                "--output",
                out.display(),
                format!(
                    "{} holds earlier results; add --overwrite to replace them, or name a new folder",
                    f.display()
                ),
            ));
        }
    }
    Ok(out.to_path_buf())
}

/// How long a ladder to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Size {
    /// `--quick`: a short ladder.
    Quick,
    /// The default ladder.
    #[default]
    Standard,
    /// `--full`: up to the finest meshes.
    Full,
}

/// Run the ladder and write the document and the plot (atomically, both or neither).
pub fn run(out: Option<&Path>, overwrite: bool, size: Size, ctx: &Context) -> Result<Outcome> {
    let out = output_folder(out, overwrite)?;
    let out = out.as_path();
    let plan = match size {
        Size::Quick => ladder::Plan::quick(),
        Size::Standard => ladder::Plan::standard(),
        Size::Full => ladder::Plan::full(),
    };
    let flag = match size {
        Size::Quick => " --quick",
        Size::Standard => "",
        Size::Full => " --full",
    };
    let replace = if overwrite { " --overwrite" } else { "" };
    let command = format!("ribbonfab bench{flag} -o {}{replace}", out.display());
    let mut results = Vec::new();
    let mut summary = Vec::new();
    for case in cases::all()? {
        let quiet = ctx.quiet;
        let id = case.id;
        let mut each = |r: &ladder::Run| {
            if !quiet {
                eprintln!(
                    "{id}: {} triangles, tol {:.0e}: {} it, {:.3} s, value {:.7}, {}",
                    r.triangles,
                    r.tolerance,
                    r.iterations,
                    r.wall_s,
                    r.value,
                    r.stop.as_str()
                );
            }
        };
        let res = ladder::run_case(&case, &plan, &mut each)?;
        summary.push(match res.estimate {
            Some(e) => format!(
                "{}: {} -> {:.7} (order {:.2}); default mesh {} triangles in {:.3} s, error {:.2e}",
                case.id,
                case.quantity.symbol(),
                e.finest.value,
                e.finest.order,
                res.default_run.triangles,
                res.default_run.wall_s,
                res.error(&res.default_run).unwrap_or(f64::NAN)
            ),
            None => format!("{}: no monotone Richardson estimate", case.id),
        });
        results.push(res);
    }
    let machine = report::Machine::detect(&command);
    let md = report::markdown(&results, &machine, "benchmarks.svg");
    let svg = report::plot(&results);
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    crate::io::write_all_atomic(&[
        (out.join(FILES[0]), md.into_bytes()),
        (out.join(FILES[1]), svg.into_bytes()),
    ])?;
    summary.push(format!(
        "wrote {} and {}",
        out.join(FILES[0]).display(),
        out.join(FILES[1]).display()
    ));
    Ok(Outcome {
        warnings: Vec::new(),
        summary,
    })
}
