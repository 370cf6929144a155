//! `ribbonfab bench`: the time-against-error ladder over the reference cases, written as
//! `benchmarks.md` and `benchmarks.svg` into the output folder.

use super::{Context, Outcome};
use crate::bench::{cases, ladder, report};
use crate::error::Result;
use std::path::Path;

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
pub fn run(out: &Path, size: Size, ctx: &Context) -> Result<Outcome> {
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
    let command = format!("ribbonfab bench{flag} -o {}", out.display());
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
    std::fs::create_dir_all(out).map_err(|e| crate::error::Error::io(out, e))?;
    crate::io::write_all_atomic(&[
        (out.join("benchmarks.md"), md.into_bytes()),
        (out.join("benchmarks.svg"), svg.into_bytes()),
    ])?;
    summary.push(format!(
        "wrote {} and {}",
        out.join("benchmarks.md").display(),
        out.join("benchmarks.svg").display()
    ));
    Ok(Outcome {
        warnings: Vec::new(),
        summary,
    })
}
