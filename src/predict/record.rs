//! What a prediction reports: the record `predict --json` prints and `plan` writes as
//! `prediction.json`, and the actuated mesh beside it. The solver's own types
//! ([`StopReason`], [`Energy`], [`ActuatedMesh`]) go into the JSON as they are; the starts
//! and the route are the spec's types, spelled in JSON as the spec spells them.

use super::analytic::Analytic;
use super::memory::MemoryRecord;
use super::states::State;
use crate::shell::{self, ActuatedMesh, Energy, StopReason};
use crate::spec::{Initial, Route, Span};
use crate::theory::transitions::Regime;
use serde::{Deserialize, Serialize};

/// One tried initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    /// The start, as a spec names it (`"flat"`, `"polygon=5"`, ...).
    #[serde(with = "initial_text")]
    pub initial: Initial,
    /// Whether this start reached the tolerance.
    pub converged: bool,
    /// Why its Newton iteration stopped.
    pub stop: StopReason,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Its final total energy U.
    pub energy_total: f64,
    /// Facets as the classifier counts them on this start's result.
    pub facets: Option<usize>,
}

/// The curvature the solve used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KappaRecord {
    /// Which curvature: the target, the print layers' or the latex profile's.
    #[serde(with = "route_text")]
    pub route: Route,
    /// The spec's target kappa.
    pub target_per_mm: f64,
    /// At the inner edge, the midline and the outer edge.
    pub used_per_mm: [f64; 3],
    /// (used at the midline - target) / target.
    pub relative_to_target: f64,
}

/// What `predict --json` prints (and the cache stores).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The spec's (or scene ribbon's) name.
    pub name: String,
    /// Whether the kept solution reached the tolerance.
    pub converged: bool,
    /// Why the kept solution's Newton iteration stopped.
    pub stop: StopReason,
    /// Newton iterations of the kept solution.
    pub iterations: usize,
    /// |g| / |g0| at the end.
    pub gradient_norm: f64,
    /// The converged state is a strict local minimum (positive definite true Hessian);
    /// null when not converged.
    pub stable: Option<bool>,
    /// Steps taken out of saddle points (symmetric states that buckle) on the way.
    pub saddle_escapes: usize,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Wall time of the whole prediction (every start), in seconds.
    pub wall_s: f64,
    /// The dimensionless energy density U and its parts.
    pub energy: Energy,
    /// lambda (eq. lambda); null for rings.
    pub overcurvature: Option<f64>,
    /// Mean curvature across the width at the midline.
    pub cross_section_curvature_per_mm: f64,
    /// Tubular sections, when the shape is faceted.
    pub facets: Option<usize>,
    /// The classified regime of the kept solution.
    pub regime: Regime,
    /// Corners (localised bending peaks), in degrees along the ribbon.
    pub corners_deg: Vec<f64>,
    /// The actuated thickness t the solve used.
    pub thickness_mm: f64,
    /// The Poisson ratio the solve used.
    pub poisson: f64,
    /// The curvature the solve used.
    pub kappa: KappaRecord,
    /// The paper's analytic model for the same ribbon.
    pub analytic: Analytic,
    /// Every start tried, in order.
    pub attempts: Vec<Attempt>,
    /// Every distinct converged state found, lowest energy first (the top-level keys
    /// describe the first when it converged).
    #[serde(default)]
    pub states: Vec<State>,
    /// The estimated peak memory and time beside the measured peak.
    #[serde(default)]
    pub memory: MemoryRecord,
    /// The measurements a design target is stated in (top-level keys in JSON).
    #[serde(flatten)]
    pub shape: ShapeMeasures,
    /// The prediction over the material's strain range, when its profile states one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<super::uncertainty::Uncertainty>,
}

/// The actuated shape in the units a user states a target in, measured on the kept
/// solution's mesh ([`shell::measure`]): what `ribbonfab design` aims at, so that a design
/// can be checked with `predict` alone.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ShapeMeasures {
    /// Radius of the best-fit circle of the actuated midline (R / lambda for the toroidal
    /// shape, eq. lambda).
    #[serde(default)]
    pub midline_radius_mm: Option<f64>,
    /// The angle the actuated midline subtends about that circle's centre (lambda theta0);
    /// open arcs only.
    #[serde(default)]
    pub arc_deg: Option<f64>,
    /// 1 / the cross-section curvature: the tube radius of the toroidal shape.
    #[serde(default)]
    pub tube_radius_mm: Option<f64>,
    /// Faceted rings: the mean distance from the midline's centroid to its corners.
    #[serde(default)]
    pub circumradius_mm: Option<f64>,
}

impl ShapeMeasures {
    /// Measure `mesh` (solved on `span`); `corners_rad` are the classifier's corner angles
    /// along the ribbon and `cross_section_curvature_per_mm` the solver's mean.
    pub fn measure(
        mesh: &ActuatedMesh,
        span: Span,
        cross_section_curvature_per_mm: f64,
        corners_rad: &[f64],
    ) -> ShapeMeasures {
        let mid = shell::measure::actuated_midline(&mesh.coords, &mesh.positions);
        let points: Vec<[f64; 3]> = mid.iter().map(|m| m.1).collect();
        let circle = shell::measure::fit_circle(&points);
        let closed = span.is_closed();
        ShapeMeasures {
            midline_radius_mm: circle.map(|c| c.radius),
            arc_deg: circle.filter(|_| !closed).map(|c| c.swept_rad.to_degrees()),
            tube_radius_mm: shell::measure::tube_radius_mm(cross_section_curvature_per_mm),
            circumradius_mm: if closed {
                shell::measure::circumradius_mm(&mid, corners_rad)
            } else {
                None
            },
        }
    }
}

/// A finished prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// The numbers.
    pub record: Record,
    /// The actuated mesh, for pictures and PLY/OBJ.
    pub mesh: ActuatedMesh,
}

/// A start as a spec names it: `flat`, `toroidal`, `overcurved`, `lobes=N`, `polygon=N`.
pub fn initial_name(i: &Initial) -> String {
    match i {
        Initial::Flat => "flat".into(),
        Initial::Toroidal => "toroidal".into(),
        Initial::Overcurved => "overcurved".into(),
        Initial::Lobes { lobes, .. } => format!("lobes={lobes}"),
        Initial::Polygon { sides } => format!("polygon={sides}"),
    }
}

/// The inverse of [`initial_name`] (a lobed start's amplitude is not in the name: the
/// solver's default is read back).
fn parse_initial(s: &str) -> Option<Initial> {
    let count = |n: &str| n.parse::<u32>().ok();
    Some(match s.split_once('=') {
        None => match s {
            "flat" => Initial::Flat,
            "toroidal" => Initial::Toroidal,
            "overcurved" => Initial::Overcurved,
            _ => return None,
        },
        Some(("lobes", n)) => Initial::Lobes {
            lobes: count(n)?,
            amplitude_mm: None,
        },
        Some(("polygon", n)) => Initial::Polygon { sides: count(n)? },
        Some(_) => return None,
    })
}

/// The route as `[solver] route` spells it.
pub fn route_name(r: Route) -> &'static str {
    match r {
        Route::Target => "target",
        Route::Print => "print",
        Route::Cut => "cut",
    }
}

mod initial_text {
    use crate::spec::Initial;
    use serde::{Deserialize, Deserializer, Serializer};

    pub(super) fn serialize<S: Serializer>(i: &Initial, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&super::initial_name(i))
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Initial, D::Error> {
        let text = String::deserialize(d)?;
        super::parse_initial(&text)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown initial state {text:?}")))
    }
}

/// A list of starts, each spelled as [`initial_name`] spells it.
pub(crate) mod initial_text_list {
    use crate::spec::Initial;
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &[Initial], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(super::initial_name))
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Initial>, D::Error> {
        Vec::<String>::deserialize(d)?
            .iter()
            .map(|t| {
                super::parse_initial(t)
                    .ok_or_else(|| serde::de::Error::custom(format!("unknown initial state {t:?}")))
            })
            .collect()
    }
}

mod route_text {
    use crate::spec::Route;
    use serde::{Deserialize, Deserializer, Serializer};

    pub(super) fn serialize<S: Serializer>(r: &Route, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(super::route_name(*r))
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Route, D::Error> {
        let text = String::deserialize(d)?;
        [Route::Target, Route::Print, Route::Cut]
            .into_iter()
            .find(|r| super::route_name(*r) == text)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown route {text:?}")))
    }
}

fn mesh_comment(p: &Prediction) -> String {
    format!(
        "ribbonfab {}: {} {}, lambda {}, U = {:e}",
        env!("CARGO_PKG_VERSION"),
        p.record.name,
        p.record.regime,
        p.record
            .overcurvature
            .map_or("-".into(), |l| format!("{l:.5}")),
        p.record.energy.total
    )
}

/// The actuated mesh as ASCII PLY with per-face energy densities.
pub(crate) fn ply(p: &Prediction) -> String {
    shell::export::ply(&p.mesh, &mesh_comment(p))
}

/// The actuated mesh as OBJ.
pub(crate) fn obj(p: &Prediction) -> String {
    shell::export::obj(&p.mesh, &mesh_comment(p))
}
