//! The stretched-latex route (Materials and Methods, "Stretched Latex bilayers"): laser
//! files for the two cutting jobs.
//!
//! 1. `strips`: radial slits from r_min to r_max every dtheta in the active latex sheet,
//!    which is then stretched radially by delta and clamped on the frame;
//! 2. `ribbon`: after the passive sheet is glued on and cured, the ribbon (mid-radius R,
//!    width w, an arc or a ring inside the slit band) cut out of the bilayer.
//!
//! Both jobs carry the same registration marks. [`plan()`] checks the spec against the
//! laser and material profiles and computes the pre-stretch; [`strips_drawing`] and
//! [`ribbon_drawing`] build the geometry; [`svg`] and [`dxf`] write it, and [`preview`]
//! draws each job for people to read.
//! [`Plan::curvature`] is the curvature profile kappa(r) the released ribbon takes, for the
//! shell solver.

#![warn(missing_docs)]

pub mod dxf;
pub mod geom;
pub mod kerf;
pub mod marks;
pub mod outline;
pub mod plan;
pub mod preview;
pub mod strips;
pub mod svg;

pub use plan::{plan, Plan};

use crate::error::Result;
use crate::profile::ProfileSet;
use crate::spec::Spec;
use crate::theory::latex::LatexCurvature;
use geom::{Drawing, Group, Operation};

/// Coordinates are written with 8 decimals (10 nm), trailing zeros dropped: fixed
/// precision keeps the files byte-identical for the same spec.
pub(crate) fn num(v: f64) -> String {
    let s = format!("{v:.8}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// The first job: registration marks and the radial slits, on the active sheet.
pub(crate) fn strips_drawing(plan: &Plan) -> Drawing {
    job(plan, strips::slits(plan))
}

/// The second job: the same marks and the kerf-compensated ribbon, on the cured bilayer.
pub(crate) fn ribbon_drawing(plan: &Plan) -> Drawing {
    job(plan, outline::ribbon(plan))
}

/// A job on the plan's sheet: the registration marks scored first (the sheet has not moved
/// yet), then `cuts`.
fn job(plan: &Plan, cuts: Vec<geom::Shape>) -> Drawing {
    Drawing {
        size_mm: plan.sheet_size_mm,
        groups: vec![
            Group {
                operation: Operation::Score,
                shapes: marks::registration(plan),
            },
            Group {
                operation: Operation::Cut,
                shapes: cuts,
            },
        ],
    }
}

/// The four files, by name: `strips.svg`, `strips.dxf`, `ribbon.svg`, `ribbon.dxf`.
pub fn render_files(plan: &Plan) -> Vec<(&'static str, String)> {
    let strips = strips_drawing(plan);
    let ribbon = ribbon_drawing(plan);
    vec![
        ("strips.svg", svg::render(&strips, &plan.laser)),
        ("strips.dxf", dxf::render(&strips)),
        ("ribbon.svg", svg::render(&ribbon, &plan.laser)),
        ("ribbon.dxf", dxf::render(&ribbon)),
    ]
}

/// The two previews, by name: `strips-preview.svg`, `ribbon-preview.svg` (for people; see
/// [`preview`]). `name` is the job's name (the spec's).
pub fn preview_files(plan: &Plan, name: &str) -> Vec<(&'static str, String)> {
    vec![
        (
            "strips-preview.svg",
            preview::render(&strips_drawing(plan), plan, preview::Job::Strips, name),
        ),
        (
            "ribbon-preview.svg",
            preview::render(&ribbon_drawing(plan), plan, preview::Job::Ribbon, name),
        ),
    ]
}

/// The latex ribbon's reference curvature kappa(r) for `spec` (with a `[cut]` table), as
/// the cut would make it.
pub fn latex_curvature(spec: &Spec, profiles: &ProfileSet) -> Result<LatexCurvature> {
    Ok(plan(spec, profiles)?.curvature())
}
