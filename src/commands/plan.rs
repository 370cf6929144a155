//! `ribbonfab plan SCENE -o DIR`: run a scene.

use super::{Context, Outcome};
use crate::error::Result;
use crate::scene::{self, Scene};
use std::path::Path;

/// Run a scene and say what it wrote and what it reused.
pub fn run(scene_path: &Path, out: &Path, ctx: &Context) -> Result<Outcome> {
    let scene = Scene::load(scene_path)?;
    let rep = scene::execute(&scene, out, &ctx.scene_options())?;
    let mut summary = rep.summary.clone();
    summary.push(format!(
        "{} file(s) in {}; solves: {} run, {} from the cache",
        rep.files.len(),
        out.display(),
        rep.solves_run,
        rep.solves_cached
    ));
    Ok(Outcome {
        warnings: rep.warnings,
        summary,
    })
}
