//! Scenes: one or more ribbons and the outputs wanted from them.
//!
//! ```toml
//! name = "regimes"
//! outputs = ["predict", "report"]   # any of "gcode", "cut", "predict", "report"
//!
//! [[ribbons]]
//! spec = "half-ring.toml"            # a spec file, relative to the scene file
//!
//! [[ribbons]]                        # or a spec inline
//! name = "thin-ring"
//! [ribbons.ribbon]
//! mid_radius_mm = 30.0
//! # ...
//! ```
//!
//! A scene computes exactly what its outputs need: a cut-only scene never meshes or solves;
//! a prediction is cached under the output folder by a content hash of everything the solve
//! depends on (the prediction's cache), so changing only print settings reuses it.
#![warn(missing_docs)]

mod execute;

pub use execute::{execute, Options, SceneReport, Silent, Solver};

use crate::error::{Error, Result};
use crate::spec::raw::{CutToml, PrintToml, RibbonToml, SolverToml, SpecFile};
use crate::spec::{self, Spec};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    name: Option<String>,
    outputs: Option<Vec<String>>,
    ribbons: Option<Vec<SceneRibbonToml>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneRibbonToml {
    spec: Option<String>,
    name: Option<String>,
    ribbon: Option<RibbonToml>,
    print: Option<PrintToml>,
    cut: Option<CutToml>,
    solver: Option<SolverToml>,
}

/// What a scene can produce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Output {
    /// MK3S G-code of the PLA ribbons.
    Gcode,
    /// Laser files of the latex ribbons.
    Cut,
    /// `prediction.json` and the actuated mesh of every ribbon.
    Predict,
    /// The figures and `report.html`.
    Report,
}

impl Output {
    fn parse(s: &str) -> Option<Output> {
        Some(match s {
            "gcode" => Output::Gcode,
            "cut" => Output::Cut,
            "predict" | "prediction" => Output::Predict,
            "report" => Output::Report,
            _ => return None,
        })
    }
}

/// A validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Names the combined G-code file and the report.
    pub name: String,
    /// What to produce, sorted, each once.
    pub outputs: Vec<Output>,
    /// The ribbons, each a validated spec with a unique name.
    pub ribbons: Vec<Spec>,
    /// The scene file (inline ribbons find their profiles beside it).
    pub source: PathBuf,
    /// Remarks from loading the ribbons' specs, each naming its ribbon.
    pub warnings: Vec<String>,
}

impl Scene {
    /// Whether the scene asks for `o`.
    pub fn wants(&self, o: Output) -> bool {
        self.outputs.contains(&o)
    }

    /// Read and validate a scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Validate a scene's text as if read from `path` (which names it in errors and anchors
    /// the specs it refers to).
    pub fn parse(text: &str, path: &Path) -> Result<Scene> {
        let origin = path.display().to_string();
        let raw: SceneToml = toml::from_str(text).map_err(|e| Error::Parse {
            path: origin.clone(),
            message: e.message().to_string(),
        })?;
        let outputs = outputs(raw.outputs)?;
        let list = raw.ribbons.unwrap_or_default();
        if list.is_empty() {
            return Err(Error::Missing {
                key: "ribbons".into(),
                hint: "add at least one [[ribbons]] entry (spec = \"file.toml\" or inline tables)"
                    .into(),
            });
        }
        let mut ribbons: Vec<Spec> = Vec::new();
        let mut warnings = Vec::new();
        for (i, r) in list.into_iter().enumerate() {
            let s = ribbon(path, i, r, &mut warnings)?;
            if ribbons.iter().any(|o| o.name == s.name) {
                return Err(Error::invalid(
                    &format!("ribbons[{i}].name"),
                    format!("{:?}", s.name),
                    "ribbon names must be unique within a scene",
                ));
            }
            ribbons.push(s);
        }
        let name = match raw.name {
            Some(n) => {
                crate::io::check_name("name", &n)?;
                n
            }
            None => crate::io::name_from_stem(path, "scene"),
        };
        let scene = Scene {
            name,
            outputs,
            ribbons,
            source: path.to_path_buf(),
            warnings,
        };
        if scene.wants(Output::Gcode) && !scene.ribbons.iter().any(|r| r.print.is_some()) {
            return Err(Error::invalid(
                "outputs",
                "\"gcode\"",
                "no ribbon in the scene has a [print] table",
            ));
        }
        if scene.wants(Output::Cut) && !scene.ribbons.iter().any(|r| r.cut.is_some()) {
            return Err(Error::invalid(
                "outputs",
                "\"cut\"",
                "no ribbon in the scene has a [cut] table",
            ));
        }
        Ok(scene)
    }
}

/// The `outputs` list, parsed, each once, sorted.
fn outputs(raw: Option<Vec<String>>) -> Result<Vec<Output>> {
    let outputs_raw = raw.ok_or_else(|| Error::Missing {
        key: "outputs".into(),
        hint: "list what the scene should produce, e.g. outputs = [\"gcode\", \"predict\", \"report\"]".into(),
    })?;
    let mut outputs = Vec::new();
    for o in &outputs_raw {
        let v = Output::parse(o).ok_or_else(|| {
            Error::invalid(
                "outputs",
                format!("{o:?}"),
                "each output is one of \"gcode\", \"cut\", \"predict\", \"report\"",
            )
        })?;
        if !outputs.contains(&v) {
            outputs.push(v);
        }
    }
    if outputs.is_empty() {
        return Err(Error::invalid("outputs", "[]", "at least one output"));
    }
    outputs.sort();
    Ok(outputs)
}

/// Ribbon `i` of the scene file at `path`: its spec file or inline tables, validated and
/// named; its warnings are prefixed with where they come from.
fn ribbon(path: &Path, i: usize, r: SceneRibbonToml, warnings: &mut Vec<String>) -> Result<Spec> {
    let key = format!("ribbons[{i}]");
    let dir = path.parent().unwrap_or(Path::new("."));
    let inline = r.ribbon.is_some() || r.print.is_some() || r.cut.is_some() || r.solver.is_some();
    let mut s = match (&r.spec, inline) {
        (Some(_), true) => {
            return Err(Error::Conflict {
                first: format!("{key}.spec"),
                second: format!("{key}.ribbon"),
                why: "give either a spec file or inline tables".into(),
            })
        }
        (Some(p), false) => {
            let sp = dir.join(p);
            let (s, w) = Spec::load(&sp)?;
            warnings.extend(w.into_iter().map(|w| format!("{}: {w}", sp.display())));
            s
        }
        (None, true) => {
            let file = SpecFile {
                name: r.name.clone(),
                ribbon: r.ribbon,
                print: r.print,
                cut: r.cut,
                solver: r.solver,
            };
            let origin = path.display().to_string();
            let (mut s, w) = spec::validate(&file, &format!("{origin} {key}"))?;
            warnings.extend(w.into_iter().map(|w| format!("{key}: {w}")));
            s.source = Some(path.to_path_buf());
            s
        }
        (None, false) => {
            return Err(Error::Missing {
                key: format!("{key}.spec"),
                hint: "each ribbon needs spec = \"file.toml\" or a [ribbons.ribbon] table".into(),
            })
        }
    };
    if let Some(n) = r.name {
        s.name = n;
    }
    if s.name.is_empty() {
        s.name = format!("ribbon-{}", i + 1);
    }
    crate::io::check_name(&format!("{key}.name"), &s.name)?;
    Ok(s)
}
