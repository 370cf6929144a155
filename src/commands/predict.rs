//! `ribbonfab predict`.

use super::{Context, Outcome};
use crate::error::{Error, Result};
use std::path::Path;

/// Run `ribbonfab predict`. Not built yet: returns an error rather than writing anything.
pub fn run(_spec: &Path, _out: Option<&Path>, _ctx: &Context) -> Result<Outcome> {
    Err(Error::Solver("`predict` is not implemented yet".into()))
}

/// `ribbonfab predict` with `--json`: the JSON goes into the summary.
pub fn run_with(spec: &Path, out: Option<&Path>, _json: bool, ctx: &Context) -> Result<Outcome> {
    run(spec, out, ctx)
}
