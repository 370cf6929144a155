//! `ribbonfab cut`.

use super::{Context, Outcome};
use crate::error::{Error, Result};
use std::path::Path;

/// Run `ribbonfab cut`. Not built yet: returns an error rather than writing anything.
pub fn run(_spec: &Path, _out: Option<&Path>, _ctx: &Context) -> Result<Outcome> {
    Err(Error::Solver("`cut` is not implemented yet".into()))
}
