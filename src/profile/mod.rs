//! Printer, material and laser profiles: TOML files under `profiles/printers`,
//! `profiles/materials` and `profiles/lasers`. A user adds a machine or material by adding a
//! file. Lookup order: the directory given with `--profiles` (or `RIBBONFAB_PROFILES`), a
//! `profiles/` folder next to the spec file, `./profiles`, then the profiles bundled into the
//! binary (so an installed `ribbonfab` works anywhere).

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A 3D printer.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Printer {
    pub name: String,
    pub model: String,
    pub firmware: String,
    pub bed_x_mm: f64,
    pub bed_y_mm: f64,
    pub max_z_mm: f64,
    pub travel_min_y_mm: f64,
    pub nozzle_diameter_mm: f64,
    pub filament_diameter_mm: f64,
    pub min_layer_height_mm: f64,
    pub max_layer_height_mm: f64,
    pub max_nozzle_temp_c: f64,
    pub max_bed_temp_c: f64,
    pub travel_speed_mm_s: f64,
    pub z_speed_mm_s: f64,
    pub retract_length_mm: f64,
    pub retract_speed_mm_s: f64,
    pub deretract_speed_mm_s: f64,
    pub z_hop_mm: f64,
    pub retract_before_travel_mm: f64,
    pub park_x_mm: f64,
    pub park_y_mm: f64,
    /// Default bead width (else 1.125 x nozzle, as PrusaSlicer's MK3S profile uses).
    pub extrusion_width_mm: Option<f64>,
    /// The firmware refuses to extrude below this nozzle temperature.
    pub min_extrude_temp_c: Option<f64>,
    /// Skip the retraction on a long travel that stays over the part (default false).
    pub only_retract_when_crossing_edges: Option<bool>,
    pub limits: MachineLimits,
    pub start_gcode: String,
    pub end_gcode: String,
}

/// Firmware machine limits (M201 / M203 / M204 / M205).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MachineLimits {
    pub max_acceleration_x_mm_s2: f64,
    pub max_acceleration_y_mm_s2: f64,
    pub max_acceleration_z_mm_s2: f64,
    pub max_acceleration_e_mm_s2: f64,
    pub max_feedrate_x_mm_s: f64,
    pub max_feedrate_y_mm_s: f64,
    pub max_feedrate_z_mm_s: f64,
    pub max_feedrate_e_mm_s: f64,
    pub acceleration_print_mm_s2: f64,
    pub acceleration_retract_mm_s2: f64,
    pub acceleration_travel_mm_s2: f64,
    pub jerk_x_mm_s: f64,
    pub jerk_y_mm_s: f64,
    pub jerk_z_mm_s: f64,
    pub jerk_e_mm_s: f64,
}

/// A material: a filament (PLA) or a sheet (latex, polypropylene). Fields that only make
/// sense for one kind are optional.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub name: String,
    /// "filament" or "sheet".
    pub kind: String,
    pub young_mpa: f64,
    pub poisson: f64,
    pub density_g_cm3: Option<f64>,
    pub nozzle_temp_c: Option<f64>,
    pub bed_temp_c: Option<f64>,
    pub max_nozzle_temp_c: Option<f64>,
    pub max_bed_temp_c: Option<f64>,
    pub print_speed_mm_s: Option<f64>,
    pub first_layer_speed_mm_s: Option<f64>,
    pub fan_percent: Option<u32>,
    pub activation_temp_c: Option<f64>,
    pub passive_strain: Option<f64>,
    pub active_strain: Option<f64>,
    pub active_strain_min: Option<f64>,
    pub active_strain_max: Option<f64>,
    pub thickness_mm: Option<f64>,
    pub max_strain: Option<f64>,
}

/// A laser cutter.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Laser {
    pub name: String,
    pub bed_x_mm: f64,
    pub bed_y_mm: f64,
    pub kerf_mm: f64,
    pub min_feature_mm: f64,
    pub hairline_mm: f64,
    pub cut_colour: String,
    pub score_colour: String,
}

/// Profiles compiled into the binary: (kind folder, name, text).
const BUNDLED: &[(&str, &str, &str)] = &[
    (
        "printers",
        "prusa-mk3s",
        include_str!("../../profiles/printers/prusa-mk3s.toml"),
    ),
    (
        "materials",
        "pla",
        include_str!("../../profiles/materials/pla.toml"),
    ),
    (
        "materials",
        "latex",
        include_str!("../../profiles/materials/latex.toml"),
    ),
    (
        "materials",
        "polypropylene",
        include_str!("../../profiles/materials/polypropylene.toml"),
    ),
    (
        "lasers",
        "generic",
        include_str!("../../profiles/lasers/generic.toml"),
    ),
];

/// Where profiles are looked up.
#[derive(Debug, Clone, Default)]
pub struct ProfileSet {
    dirs: Vec<PathBuf>,
}

impl ProfileSet {
    /// Search `explicit` (if any), `$RIBBONFAB_PROFILES`, `profiles/` beside `spec_path`,
    /// `./profiles`, then the bundled profiles.
    pub fn new(explicit: Option<&Path>, spec_path: Option<&Path>) -> Self {
        let mut dirs = Vec::new();
        if let Some(d) = explicit {
            dirs.push(d.to_path_buf());
        }
        if let Ok(d) = std::env::var("RIBBONFAB_PROFILES") {
            if !d.is_empty() {
                dirs.push(PathBuf::from(d));
            }
        }
        if let Some(parent) = spec_path.and_then(|p| p.parent()) {
            dirs.push(parent.join("profiles"));
            if let Some(gp) = parent.parent() {
                dirs.push(gp.join("profiles"));
            }
        }
        dirs.push(PathBuf::from("profiles"));
        ProfileSet { dirs }
    }

    /// Only the bundled profiles (tests, library use).
    pub fn bundled() -> Self {
        ProfileSet { dirs: Vec::new() }
    }

    fn load<T: DeserializeOwned>(&self, folder: &str, kind: &str, name: &str) -> Result<T> {
        for d in &self.dirs {
            let p = d.join(folder).join(format!("{name}.toml"));
            if p.is_file() {
                let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
                return toml::from_str(&text).map_err(|e| Error::Profile {
                    kind: kind.into(),
                    name: name.into(),
                    message: format!("{}: {}", p.display(), e.message()),
                });
            }
        }
        if let Some((_, _, text)) = BUNDLED.iter().find(|(f, n, _)| *f == folder && *n == name) {
            return toml::from_str(text).map_err(|e| Error::Profile {
                kind: kind.into(),
                name: name.into(),
                message: format!("bundled profile is invalid: {}", e.message()),
            });
        }
        let mut known: Vec<String> = BUNDLED
            .iter()
            .filter(|(f, _, _)| *f == folder)
            .map(|(_, n, _)| n.to_string())
            .collect();
        for d in &self.dirs {
            if let Ok(rd) = std::fs::read_dir(d.join(folder)) {
                for e in rd.flatten() {
                    let p = e.path();
                    if p.extension().is_some_and(|x| x == "toml") {
                        if let Some(s) = p.file_stem() {
                            known.push(s.to_string_lossy().to_string());
                        }
                    }
                }
            }
        }
        known.sort();
        known.dedup();
        Err(Error::Profile {
            kind: kind.into(),
            name: name.into(),
            message: format!(
                "not found; known: {}. Add profiles/{folder}/{name}.toml to define it",
                known.join(", ")
            ),
        })
    }

    pub fn printer(&self, name: &str) -> Result<Printer> {
        self.load("printers", "printer", name)
    }
    pub fn material(&self, name: &str) -> Result<Material> {
        self.load("materials", "material", name)
    }
    pub fn laser(&self, name: &str) -> Result<Laser> {
        self.load("lasers", "laser", name)
    }
}
