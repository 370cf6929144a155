//! The spec file exactly as written: serde structs that reject unknown keys. Nothing here is
//! validated; [`super::validate`] turns it into typed values.

use serde::Deserialize;

/// A whole spec file: one ribbon and the fabrication / solver settings for it.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    /// Optional name used in reports and file names.
    pub name: Option<String>,
    pub ribbon: Option<RibbonToml>,
    pub print: Option<PrintToml>,
    pub cut: Option<CutToml>,
    pub solver: Option<SolverToml>,
}

/// `[ribbon]`: the target geometry.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RibbonToml {
    pub mid_radius_mm: Option<f64>,
    pub width_mm: Option<f64>,
    pub opening_deg: Option<f64>,
    pub closed: Option<bool>,
    pub thickness_mm: Option<f64>,
    pub kappa_per_mm: Option<f64>,
    pub kappa_w: Option<f64>,
    pub poisson: Option<f64>,
    pub young_mpa: Option<f64>,
}

/// `[print]`: the PLA route.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PrintToml {
    pub printer: Option<String>,
    pub material: Option<String>,
    pub passive_layer_mm: Option<f64>,
    pub active_layer_mm: Option<f64>,
    pub active_layers: Option<i64>,
    pub centre_mm: Option<Vec<f64>>,
    pub extrusion_width_mm: Option<f64>,
    pub nozzle_temp_c: Option<f64>,
    pub bed_temp_c: Option<f64>,
    pub print_speed_mm_s: Option<f64>,
    pub first_layer_speed_mm_s: Option<f64>,
    /// Overrides the material's along-line shrink strain of the active layers (negative).
    pub active_strain: Option<f64>,
    /// Overrides the material's isotropic shrink strain of the passive layer (negative).
    pub passive_strain: Option<f64>,
}

/// `[cut]`: the stretched-latex route.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CutToml {
    pub laser: Option<String>,
    pub active: Option<String>,
    pub passive: Option<String>,
    pub strip_pitch_deg: Option<f64>,
    pub r_min_mm: Option<f64>,
    pub r_max_mm: Option<f64>,
    pub frame_radius_mm: Option<f64>,
    pub active_thickness_mm: Option<f64>,
    pub passive_thickness_mm: Option<f64>,
}

/// `[solver]`: the thin-shell prediction.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SolverToml {
    pub target_triangles: Option<i64>,
    pub mesh_size_mm: Option<f64>,
    pub tolerance: Option<f64>,
    pub max_iterations: Option<i64>,
    pub initial: Option<InitialToml>,
    pub tolerance_overcurvature: Option<f64>,
    /// Which fabricated curvature the solve uses: "target" (default when no route),
    /// "print" or "cut".
    pub route: Option<String>,
    pub young_mpa: Option<f64>,
    /// "uniform" (default) or "corners": columns graded at each faceted state's corners.
    pub grading: Option<String>,
    /// Also predict on the reference fields the G-code really lays (print route).
    pub as_built: Option<bool>,
    /// Polygon seeds past the edge of the nucleation range while the lowest state sits there.
    pub extra_seeds: Option<i64>,
    /// Triangle factors of the finer meshes close faceted states are re-solved on before
    /// they are ranked.
    pub rank_refinement: Option<Vec<f64>>,
    /// The relative energy gap to the lowest state within which a state is a close call.
    pub rank_within: Option<f64>,
}

/// `initial = "flat" | "toroidal" | "overcurved"`, `initial = { lobes = 5, amplitude_mm = 0.5 }`
/// or `initial = { polygon = 7 }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum InitialToml {
    Name(String),
    Lobes(LobesToml),
    Polygon(PolygonToml),
}

/// `initial = { polygon = 7 }`: the faceted ansatz with that many sides.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonToml {
    pub polygon: i64,
}

/// The lobed initial state's parameters.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LobesToml {
    pub lobes: i64,
    pub amplitude_mm: Option<f64>,
}
