//! `ribbonfab design TARGET -o DIR`: from the shape a user wants to a spec, its fabrication
//! files, its prediction and a report of target against achieved, written all or none.

use super::{Context, Outcome};
use crate::design::{self, target::Make, target::Target};
use crate::error::{Error, Result};
use crate::predict::record;
use std::path::{Path, PathBuf};

/// Run `ribbonfab design`; with `json` the summary is the design as one JSON document.
pub fn run(target_path: &Path, out: &Path, json: bool, ctx: &Context) -> Result<Outcome> {
    let target = Target::load(target_path)?;
    crate::io::remove_stale_temps(out);
    let file = |name: &str| crate::io::inside(out, Path::new(name));
    // Where every file goes is settled before any solve, so a refused path costs none.
    let name = target.name.clone();
    let paths = [
        file("spec.toml")?,
        file("prediction.json")?,
        file("design.json")?,
        file("report.md")?,
        file(&format!("{name}.ply"))?,
    ];
    let profiles = ctx.profiles(target_path);
    let d = design::design(&target, &profiles)?;
    let doc = d.json();
    let prediction = pretty("the prediction", &d.prediction.record)?;
    let design_text = pretty("the design", &doc)?;
    let mut files: Vec<(PathBuf, Vec<u8>)> = vec![
        (paths[0].clone(), d.spec_text.clone().into_bytes()),
        (paths[1].clone(), prediction.into_bytes()),
        (paths[2].clone(), design_text.clone().into_bytes()),
        (paths[3].clone(), d.report_md().into_bytes()),
        (paths[4].clone(), record::ply(&d.prediction).into_bytes()),
    ];
    let mut warnings = Vec::new();
    match target.make {
        Make::Print => {
            let printed = crate::print::generate(&d.spec, &profiles)?;
            warnings.extend(printed.warnings.iter().cloned());
            files.push((
                file(&format!("{name}.gcode"))?,
                printed.gcode.text.into_bytes(),
            ));
        }
        Make::Cut => {
            let plan = crate::cut::plan(&d.spec, &profiles)?;
            warnings.extend(plan.warnings.iter().cloned());
            for (f, text) in crate::cut::render_files(&plan) {
                files.push((file(f)?, text.into_bytes()));
            }
        }
    }
    crate::io::write_all_atomic(&files)?;
    let summary = if json {
        vec![design_text]
    } else {
        let mut s = vec![format!(
            "wrote {}: spec.toml, the {} files, prediction.json, {name}.ply, design.json, report.md ({} forward solves, {:.1} s)",
            out.display(),
            crate::design::feasible::route_key(target.make),
            d.forward_solves,
            d.wall_s
        )];
        s.extend(
            d.rows()
                .iter()
                .map(|[q, t, a, e]| format!("{q}: target {t}, achieved {a} {e}")),
        );
        s
    };
    Ok(Outcome { warnings, summary })
}

/// Pretty JSON with the crate's error.
fn pretty<T: serde::Serialize>(what: &str, v: &T) -> Result<String> {
    serde_json::to_string_pretty(v).map_err(|source| Error::Json {
        what: what.into(),
        source,
    })
}
