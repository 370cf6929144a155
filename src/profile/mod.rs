//! Printer, material and laser profiles: TOML files under `profiles/printers`,
//! `profiles/materials` and `profiles/lasers`. A user adds a machine or material by adding a
//! file. Lookup order: the directory given with `--profiles` (or `RIBBONFAB_PROFILES`), a
//! `profiles/` folder next to the spec file, `./profiles`, then the profiles bundled into the
//! binary (so an installed `ribbonfab` works anywhere).

#![warn(missing_docs)]

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A 3D printer.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Printer {
    /// Display name.
    pub name: String,
    /// Model for the G-code's printer check (M862.3).
    pub model: String,
    /// Firmware version for the G-code's firmware check (M115 U).
    pub firmware: String,
    /// Printable width: X in 0..bed_x_mm.
    pub bed_x_mm: f64,
    /// Printable depth: Y in 0..bed_y_mm.
    pub bed_y_mm: f64,
    /// Printable height.
    pub max_z_mm: f64,
    /// Lowest Y a travel may reach (the purge line runs in front of the bed).
    pub travel_min_y_mm: f64,
    /// Nozzle bore.
    pub nozzle_diameter_mm: f64,
    /// Filament diameter (extrusion lengths follow from it).
    pub filament_diameter_mm: f64,
    /// Thinnest layer the printer lays.
    pub min_layer_height_mm: f64,
    /// Thickest layer the printer lays.
    pub max_layer_height_mm: f64,
    /// Hottest nozzle allowed.
    pub max_nozzle_temp_c: f64,
    /// Hottest bed allowed.
    pub max_bed_temp_c: f64,
    /// Speed of moves without extrusion.
    pub travel_speed_mm_s: f64,
    /// Speed of Z moves.
    pub z_speed_mm_s: f64,
    /// Filament pulled back before a travel.
    pub retract_length_mm: f64,
    /// Speed of the retraction.
    pub retract_speed_mm_s: f64,
    /// Speed of the push back after it.
    pub deretract_speed_mm_s: f64,
    /// Lift of the nozzle over a travel.
    pub z_hop_mm: f64,
    /// Travels shorter than this need no retraction.
    pub retract_before_travel_mm: f64,
    /// Where the head parks at the end, X.
    pub park_x_mm: f64,
    /// Where the head parks at the end, Y.
    pub park_y_mm: f64,
    /// Default bead width (else 1.125 x nozzle, as PrusaSlicer's MK3S profile uses).
    pub extrusion_width_mm: Option<f64>,
    /// Narrowest bead the active layers may lay (default 0.85 x nozzle): a bead much
    /// narrower than the bore is not shaped by the nozzle, so its width stops following its
    /// flow.
    pub min_extrusion_width_mm: Option<f64>,
    /// Widest bead the active layers may lay (default 1.75 x nozzle).
    pub max_extrusion_width_mm: Option<f64>,
    /// How far inside the ribbon's edge the active beads' rounded ends stop (default 0).
    pub active_inset_mm: Option<f64>,
    /// The firmware refuses to extrude below this nozzle temperature.
    pub min_extrude_temp_c: Option<f64>,
    /// Skip the retraction on a long travel that stays over the part (default false).
    pub only_retract_when_crossing_edges: Option<bool>,
    /// Firmware machine limits, written into `{limits}`.
    pub limits: MachineLimits,
    /// The firmware's stealth-mode limits: when given, `M73 Q.. S..` progress for that mode
    /// is written beside `M73 P.. R..`.
    pub silent_limits: Option<MachineLimits>,
    /// Write `M203` into `{limits}` (default true). A viewer that cannot tell the firmware
    /// flavour may read its values in other units.
    pub write_max_feedrates: Option<bool>,
    /// Flow multiplier (`M221 S`) for layers at least `flow_min_layer_mm` thick (default 100).
    pub flow_percent: Option<f64>,
    /// Thinner layers print at 100% flow (default 0: every layer at `flow_percent`).
    pub flow_min_layer_mm: Option<f64>,
    /// Print acceleration (`M204 P`) of the first layer (default: the print acceleration).
    pub first_layer_acceleration_mm_s2: Option<f64>,
    /// Extruder motor current (`M907 E`) while printing; needs `extruder_current_reset`.
    pub extruder_current: Option<u32>,
    /// Extruder motor current restored at the end.
    pub extruder_current_reset: Option<u32>,
    /// Pressure advance (`M572 S`) for firmware that has it instead of linear advance; when
    /// given, the material's `M900` values are not written.
    pub pressure_advance: Option<f64>,
    /// Wipe: at the end, move back along the last bead while retracting (default false).
    pub wipe: Option<bool>,
    /// Start template; `{name}` placeholders are filled from the plan.
    pub start_gcode: String,
    /// End template, filled likewise.
    pub end_gcode: String,
}

/// Firmware machine limits (M201 / M203 / M204 / M205).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MachineLimits {
    /// M201 X.
    pub max_acceleration_x_mm_s2: f64,
    /// M201 Y.
    pub max_acceleration_y_mm_s2: f64,
    /// M201 Z.
    pub max_acceleration_z_mm_s2: f64,
    /// M201 E.
    pub max_acceleration_e_mm_s2: f64,
    /// M203 X.
    pub max_feedrate_x_mm_s: f64,
    /// M203 Y.
    pub max_feedrate_y_mm_s: f64,
    /// M203 Z.
    pub max_feedrate_z_mm_s: f64,
    /// M203 E.
    pub max_feedrate_e_mm_s: f64,
    /// M204 P.
    pub acceleration_print_mm_s2: f64,
    /// M204 R.
    pub acceleration_retract_mm_s2: f64,
    /// M204 T.
    pub acceleration_travel_mm_s2: f64,
    /// M205 X.
    pub jerk_x_mm_s: f64,
    /// M205 Y.
    pub jerk_y_mm_s: f64,
    /// M205 Z.
    pub jerk_z_mm_s: f64,
    /// M205 E.
    pub jerk_e_mm_s: f64,
}

/// A material: a filament (PLA) or a sheet (latex, polypropylene). Fields that only make
/// sense for one kind are optional.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Display name.
    pub name: String,
    /// "filament" or "sheet".
    pub kind: String,
    /// Young's modulus Y.
    pub young_mpa: f64,
    /// Poisson ratio nu.
    pub poisson: f64,
    /// Density.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_g_cm3: Option<f64>,
    /// Default nozzle temperature.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nozzle_temp_c: Option<f64>,
    /// Default bed temperature.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bed_temp_c: Option<f64>,
    /// Hottest nozzle the material takes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_nozzle_temp_c: Option<f64>,
    /// Hottest bed the material takes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_bed_temp_c: Option<f64>,
    /// Default print speed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub print_speed_mm_s: Option<f64>,
    /// Default first-layer speed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_layer_speed_mm_s: Option<f64>,
    /// Part-cooling fan.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fan_percent: Option<u32>,
    /// Layers printed with the fan off (default 1: the first layer).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fan_off_layers: Option<u32>,
    /// 1-based layer from which the fan runs at `fan_percent`; it ramps up linearly from
    /// `fan_off_layers` to this layer (default: full at once after `fan_off_layers`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fan_full_layer: Option<u32>,
    /// Linear advance K for firmware with linear advance 1.5 (`M900 K`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_advance_k: Option<f64>,
    /// K for firmware with linear advance 1.0, written after the 1.5 value (firmware that
    /// took the first one ignores the second).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_advance_k_la10: Option<f64>,
    /// Bath temperature that actuates the print.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub activation_temp_c: Option<f64>,
    /// Isotropic shrink strain of the passive layer (negative).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive_strain: Option<f64>,
    /// Along-line shrink strain of the active layers (negative).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub active_strain: Option<f64>,
    /// Most negative along-line strain the material reaches.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub active_strain_min: Option<f64>,
    /// Least negative along-line strain the material reaches.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub active_strain_max: Option<f64>,
    /// One standard error of `passive_strain` (a calibrated profile's fit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passive_strain_se: Option<f64>,
    /// One standard error of `active_strain` (a calibrated profile's fit); predictions then
    /// span two standard errors of the mismatch either side of the nominal curvature.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub active_strain_se: Option<f64>,
    /// A sheet stretched as the active layer: its measured curvature per unit pre-stretch
    /// over Timoshenko's for the same sheets (a calibrated latex profile's fit; 1 when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curvature_gain_factor: Option<f64>,
    /// One standard error of `curvature_gain_factor`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curvature_gain_factor_se: Option<f64>,
    /// Sheet thickness.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thickness_mm: Option<f64>,
    /// Largest pre-stretch the sheet takes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_strain: Option<f64>,
}

/// A laser cutter.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Laser {
    /// Display name.
    pub name: String,
    /// Bed width.
    pub bed_x_mm: f64,
    /// Bed depth.
    pub bed_y_mm: f64,
    /// Width the beam removes.
    pub kerf_mm: f64,
    /// Narrowest strip the laser leaves standing.
    pub min_feature_mm: f64,
    /// SVG stroke width the laser software reads as a vector cut.
    pub hairline_mm: f64,
    /// Stroke colour of cuts.
    pub cut_colour: String,
    /// Stroke colour of scores.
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
        "printers",
        "prusa-mk4s",
        include_str!("../../profiles/printers/prusa-mk4s.toml"),
    ),
    (
        "printers",
        "prusa-mk4",
        include_str!("../../profiles/printers/prusa-mk4.toml"),
    ),
    (
        "printers",
        "prusa-mini",
        include_str!("../../profiles/printers/prusa-mini.toml"),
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

    /// The printer profile `name`.
    pub fn printer(&self, name: &str) -> Result<Printer> {
        self.load("printers", "printer", name)
    }
    /// The material profile `name`.
    pub fn material(&self, name: &str) -> Result<Material> {
        self.load("materials", "material", name)
    }
    /// The laser profile `name`.
    pub fn laser(&self, name: &str) -> Result<Laser> {
        self.load("lasers", "laser", name)
    }
}
