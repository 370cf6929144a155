//! The reference ribbons of the benchmark.
//!
//! The two half-rings are the solver's reference (R = 100, w = 10, theta0 = 180 deg, t = 0.5,
//! nu = 0.5, kappa w = pi/2 and pi); their measured quantity is the overcurvature lambda
//! (eq. lambda). The faceted ring (R = 50, w = 10, closed, t = 0.05, kappa w = pi) has no
//! lambda, so its measured quantity is the energy U (eq. energy); it is seeded with the
//! faceted ansatz of six sides, as facet nucleation needs (it reaches the lowest energy of
//! the 4-, 5- and 6-sided seeds, where a lobed seed leaves the ladder without a monotone
//! energy). Its meshes keep the cells of `predict`'s default mesh, and each starts from
//! the default mesh's solved state ([`Rungs::Continued`]). The latex ribbon is the example spec
//! `examples/latex-half-ring.toml` with the radial curvature kappa(r) of its stretched strips.

use crate::error::Result;
use crate::profile::ProfileSet;
use crate::shell::{Kappa, Problem};
use crate::spec::{Initial, Span, Spec};
use std::f64::consts::PI;

/// The example latex spec, bundled so that the benchmark runs from any folder.
const LATEX_SPEC: &str = include_str!("../../examples/latex-half-ring.toml");

/// What a case measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The overcurvature lambda of an open arc.
    Overcurvature,
    /// The total dimensionless energy U.
    Energy,
}

impl Quantity {
    /// The quantity's symbol in tables and messages.
    pub fn symbol(&self) -> &'static str {
        match self {
            Quantity::Overcurvature => "lambda",
            Quantity::Energy => "U",
        }
    }
}

/// One reference ribbon.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Short identifier (file names, table rows).
    pub id: &'static str,
    /// Human description.
    pub title: String,
    /// The shell problem solved on every rung.
    pub problem: Problem,
    /// The start every rung solves from.
    pub initial: Initial,
    /// What the case measures.
    pub quantity: Quantity,
    /// A slow case (hundreds of Newton iterations per solve): the ladder stops at
    /// [`super::ladder::Plan::slow_max_across`] and skips the tolerance sweep.
    pub slow: bool,
    /// How the rungs are meshed and started.
    pub rungs: Rungs,
}

/// How a case's rungs are meshed and where each starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rungs {
    /// Near-square cells graded at the seed's corners, every rung solved from the case's
    /// initial state.
    Cold,
    /// The cells of `predict`'s default mesh (its rows across a ring that can facet) scaled,
    /// their aspect kept, every rung started from the default solve's state carried over
    /// (`shell::solve_prolonged`). A thin ring has many stable states within a few percent
    /// of one another, and a cold start on each mesh lands in whichever is nearest; carried
    /// over, each rung re-solves the state `predict` finds, as far as its mesh keeps it.
    Continued,
}

fn half_ring(kappa_w: f64) -> Problem {
    let w = 10.0;
    Problem {
        mid_radius_mm: 100.0,
        width_mm: w,
        span: Span::Arc { opening_rad: PI },
        thickness_mm: 0.5,
        poisson: 0.5,
        kappa: Kappa::Constant(kappa_w / w),
    }
}

/// The kappa w = pi/2 half-ring (toroidal regime).
pub fn half_ring_half_pi() -> Case {
    Case {
        id: "half-ring-pi-2",
        title: "half-ring R=100 w=10 t=0.5 nu=0.5, kappa w = pi/2".into(),
        problem: half_ring(0.5 * PI),
        initial: Initial::Flat,
        quantity: Quantity::Overcurvature,
        slow: false,
        rungs: Rungs::Cold,
    }
}

/// The kappa w = pi half-ring.
pub(crate) fn half_ring_pi() -> Case {
    Case {
        id: "half-ring-pi",
        title: "half-ring R=100 w=10 t=0.5 nu=0.5, kappa w = pi".into(),
        problem: half_ring(PI),
        initial: Initial::Flat,
        quantity: Quantity::Overcurvature,
        slow: false,
        rungs: Rungs::Cold,
    }
}

/// The faceted ring, measured by its energy.
pub(crate) fn faceted_ring() -> Case {
    let w = 10.0;
    Case {
        id: "faceted-ring",
        title: "closed ring R=50 w=10 t=0.05 nu=0.5, kappa w = pi (6-sided polygon seed; the default mesh's cells, each mesh started from its state)".into(),
        problem: Problem {
            mid_radius_mm: 50.0,
            width_mm: w,
            span: Span::Closed,
            thickness_mm: 0.05,
            poisson: 0.5,
            kappa: Kappa::Constant(PI / w),
        },
        initial: Initial::Polygon { sides: 6 },
        quantity: Quantity::Energy,
        slow: true,
        rungs: Rungs::Continued,
    }
}

/// The latex half-ring of `examples/latex-half-ring.toml`: kappa(r) from its strips, t the
/// bilayer thickness, nu = 0.5 (rubber).
pub(crate) fn latex_half_ring() -> Result<Case> {
    let (spec, _) = Spec::from_str_with_warnings(LATEX_SPEC, "examples/latex-half-ring.toml")?;
    let lc = crate::cut::latex_curvature(&spec, &ProfileSet::bundled())?;
    let r = &spec.ribbon;
    Ok(Case {
        id: "latex-half-ring",
        title: format!(
            "latex half-ring R={} w={} t={:.3}, kappa(r) from the strips",
            r.mid_radius_mm,
            r.width_mm,
            lc.bilayer.thickness_mm()
        ),
        problem: Problem {
            mid_radius_mm: r.mid_radius_mm,
            width_mm: r.width_mm,
            span: r.span,
            thickness_mm: lc.bilayer.thickness_mm(),
            poisson: 0.5,
            kappa: Kappa::Latex(lc),
        },
        initial: Initial::Flat,
        quantity: Quantity::Overcurvature,
        slow: false,
        rungs: Rungs::Cold,
    })
}

/// All reference cases, in table order.
pub fn all() -> Result<Vec<Case>> {
    Ok(vec![
        half_ring_half_pi(),
        half_ring_pi(),
        faceted_ring(),
        latex_half_ring()?,
    ])
}
