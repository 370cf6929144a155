//! The ribbon spec: parse a TOML file ([`raw`]), validate every value ([`validate`]) and
//! hand the rest of the crate typed, unit-named values ([`Spec`]).
//!
//! The ribbon is the paper's curved strip (eq. abbb): mid-radius R, width w, polar
//! coordinates `R - w/2 <= R + u <= R + w/2`, `-theta0/2 <= theta <= theta0/2` (or a closed
//! ring), reference metric `diag(1, (R+u)^2)` and reference curvature `diag(kappa, 0)`.

#![warn(missing_docs)]

pub(crate) mod raw;
mod solver;
mod validate;

pub(crate) use validate::validate;
pub use validate::Warning;
// The solver's own types, named by the spec as they are: the spec parses into them.
pub use crate::shell::{Initial, Span};

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The validated target ribbon.
#[derive(Debug, Clone, PartialEq)]
pub struct Ribbon {
    /// R: radius of the midline in the flat reference state.
    pub mid_radius_mm: f64,
    /// w: width, across the ribbon.
    pub width_mm: f64,
    /// The arc or ring.
    pub span: Span,
    /// t: total thickness of the actuated bilayer, when the spec gives it.
    pub thickness_mm: Option<f64>,
    /// kappa: target radial reference curvature.
    pub kappa_per_mm: f64,
    /// nu, when the spec gives it (else the material's).
    pub poisson: Option<f64>,
    /// Y, when the spec gives it (else the material's). Only scales the energy.
    pub young_mpa: Option<f64>,
}

impl Ribbon {
    /// kappa * w, the total radial rotation angle.
    pub fn kappa_w(&self) -> f64 {
        self.kappa_per_mm * self.width_mm
    }
    /// R - w/2.
    pub fn inner_radius_mm(&self) -> f64 {
        self.mid_radius_mm - 0.5 * self.width_mm
    }
    /// R + w/2.
    pub fn outer_radius_mm(&self) -> f64 {
        self.mid_radius_mm + 0.5 * self.width_mm
    }
}

/// Validated `[print]` settings (profile-dependent checks happen when the plan is made).
#[derive(Debug, Clone, PartialEq)]
pub struct PrintSettings {
    /// The printer profile's name.
    pub printer: String,
    /// The filament profile's name.
    pub material: String,
    /// Height of the passive (first) layer.
    pub passive_layer_mm: f64,
    /// Height of each active layer.
    pub active_layer_mm: f64,
    /// How many active layers; None derives it from kappa.
    pub active_layers: Option<u32>,
    /// Where the ribbon's centre sits on the bed, when given.
    pub centre_mm: Option<[f64; 2]>,
    /// Bead width (else the printer's).
    pub extrusion_width_mm: Option<f64>,
    /// Nozzle temperature (else the material's).
    pub nozzle_temp_c: Option<f64>,
    /// Bed temperature (else the material's).
    pub bed_temp_c: Option<f64>,
    /// Print speed (else the material's).
    pub print_speed_mm_s: Option<f64>,
    /// First-layer speed (else the material's).
    pub first_layer_speed_mm_s: Option<f64>,
    /// The active layers' along-line shrink strain (negative), over the material's.
    pub active_strain: Option<f64>,
    /// The passive layer's isotropic shrink strain (negative), over the material's.
    pub passive_strain: Option<f64>,
}

/// Validated `[cut]` settings.
#[derive(Debug, Clone, PartialEq)]
pub struct CutSettings {
    /// The laser profile's name.
    pub laser: String,
    /// The stretched (active) sheet's material profile.
    pub active: String,
    /// The unstretched (passive) sheet's material profile.
    pub passive: String,
    /// Angular pitch of the strips.
    pub strip_pitch_deg: Option<f64>,
    /// Inner radius of the strain profile, when given.
    pub r_min_mm: Option<f64>,
    /// Outer radius of the strain profile, when given.
    pub r_max_mm: Option<f64>,
    /// Radius of the circular stretching frame, when given.
    pub frame_radius_mm: Option<f64>,
    /// Active sheet thickness (else the material's).
    pub active_thickness_mm: Option<f64>,
    /// Passive sheet thickness (else the material's).
    pub passive_thickness_mm: Option<f64>,
}

/// Which curvature the prediction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// The target kappa of `[ribbon]`.
    Target,
    /// The kappa the chosen PLA layers give (Timoshenko).
    Print,
    /// The latex strain profile kappa(r).
    Cut,
}

/// Validated `[solver]` settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSettings {
    /// The mesh's triangle count when no mesh size is given.
    pub target_triangles: usize,
    /// The mesh's edge length, over `target_triangles`.
    pub mesh_size_mm: Option<f64>,
    /// Newton stops at |g| / |g0| below this.
    pub tolerance: f64,
    /// The Newton budget.
    pub max_iterations: usize,
    /// The start when the spec names one.
    pub initial: Initial,
    /// True when the spec names no `initial`: the prediction then chooses the initial
    /// states itself (one solve, from the torus for an arc above the intermediate band; near
    /// or in the faceted regime flat, overcurved and polygon seeds).
    pub auto_initial: bool,
    /// The relative error on lambda the prediction may have: the mesh is chosen for it.
    pub tolerance_overcurvature: Option<f64>,
    /// True when the spec names `target_triangles` or `mesh_size_mm` (then
    /// `tolerance_overcurvature` does not choose the mesh).
    pub resolution_given: bool,
    /// Which curvature the prediction uses (else the spec's fabrication route).
    pub route: Option<Route>,
    /// Y, when given (it only scales the energy, like `ribbon.young_mpa`).
    pub young_mpa: Option<f64>,
    /// Columns graded at the corners of each faceted state (`solver.grading = "corners"`)
    /// instead of equal columns.
    pub graded: bool,
    /// Also predict on the reference fields the written files give (the G-code, or the latex
    /// route's slits; `as_built = true`, [`crate::predict::asbuilt`]).
    pub as_built: bool,
    /// At most this many polygon seeds past the edge of the nucleation range, one at a
    /// time, while the lowest state has as many sides as the most-sided seed tried (or as
    /// few as the fewest) (`solver.extra_seeds`; 0, the default, keeps the range).
    pub extra_seeds: usize,
    /// Triangle factors (over `target_triangles`) of the finer meshes, graded at each
    /// state's own corners, on which the close faceted states are re-solved, each from the
    /// previous one's solution, and ranked by the last (`solver.rank_refinement`; empty,
    /// the default, ranks on the target mesh).
    pub rank_refinement: Vec<f64>,
    /// The relative gap to the lowest state's U within which faceted states are re-solved
    /// on the finer meshes (`solver.rank_within`).
    pub rank_within: f64,
}

/// Faceted states within this fraction of the lowest state's U are re-solved on the finer
/// meshes of `solver.rank_refinement` before they are ranked: the states of a thin ring lie
/// a few percent apart, as close as the target mesh's error on their corners.
pub const RANK_WITHIN_DEFAULT: f64 = 0.05;

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            target_triangles: 3500,
            mesh_size_mm: None,
            tolerance: 1e-8,
            // Thin, strongly curved ribbons crawl from a flat start (several hundred Newton
            // iterations near t/w = 0.005, kappa w = pi, over a thousand on tight radii at
            // t/w = 1e-3): the budget leaves them room.
            max_iterations: 2000,
            initial: Initial::Flat,
            auto_initial: true,
            tolerance_overcurvature: None,
            resolution_given: false,
            route: None,
            young_mpa: None,
            graded: false,
            as_built: false,
            extra_seeds: 0,
            rank_refinement: Vec::new(),
            rank_within: RANK_WITHIN_DEFAULT,
        }
    }
}

/// A validated spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// Names reports and output files.
    pub name: String,
    /// `[ribbon]`.
    pub ribbon: Ribbon,
    /// `[print]`, the PLA route.
    pub print: Option<PrintSettings>,
    /// `[cut]`, the latex route.
    pub cut: Option<CutSettings>,
    /// `[solver]`.
    pub solver: SolverSettings,
    /// Where the spec came from (profiles are looked up next to it).
    pub source: Option<PathBuf>,
}

/// Parse TOML text into the raw structs; `origin` names the source in messages. The message
/// names the dotted key (`print.active_layers`) and the line where toml saw the problem.
pub(crate) fn parse_str(text: &str, origin: &str) -> Result<raw::SpecFile> {
    toml::from_str::<raw::SpecFile>(text).map_err(|e| {
        let mut message = e.message().trim().to_string();
        if let Some(span) = e.span() {
            let start = span.start.min(text.len());
            let line_no = text[..start].matches('\n').count() + 1;
            let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
            if let Some((key, _)) = line.split_once('=') {
                let table = text[..start]
                    .lines()
                    .rev()
                    .map(str::trim)
                    .find(|l| l.starts_with('[') && l.ends_with(']'))
                    .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
                let key = key.trim();
                let dotted = match table {
                    Some(t) => format!("{t}.{key}"),
                    None => key.to_string(),
                };
                message = format!("`{dotted}`: {message}");
            }
            message = format!("{message} (line {line_no})");
        }
        Error::Parse {
            path: origin.to_string(),
            message,
        }
    })
}

impl Spec {
    /// Parse and validate TOML text. Warnings (e.g. a thickness that the layers override)
    /// are returned beside the spec.
    pub fn from_str_with_warnings(text: &str, origin: &str) -> Result<(Spec, Vec<Warning>)> {
        let raw = parse_str(text, origin)?;
        validate(&raw, origin)
    }

    /// Parse and validate TOML text, dropping warnings.
    pub fn parse(text: &str) -> Result<Spec> {
        Self::from_str_with_warnings(text, "<spec>").map(|(s, _)| s)
    }

    /// Read, parse and validate a spec file.
    pub fn load(path: &Path) -> Result<(Spec, Vec<Warning>)> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let (mut spec, w) = Self::from_str_with_warnings(&text, &path.display().to_string())?;
        spec.source = Some(path.to_path_buf());
        if spec.name.is_empty() {
            spec.name = crate::io::name_from_stem(path, "ribbon");
        }
        Ok((spec, w))
    }
}
