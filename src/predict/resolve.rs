//! From a spec to what a solve depends on: the curvature the fabrication route really
//! produces, the shell problem, the mesh the accuracy target needs, and the initial states
//! (facet nucleation only where it can matter).

use super::accuracy::{self, Choice};
use super::analytic::{analytic, beyond_band, Analytic};
use crate::error::{Error, Result};
use crate::profile::ProfileSet;
use crate::shell::{Kappa, Problem, SolveOptions};
use crate::spec::{Initial, Route, Span, Spec};

/// Everything a solve depends on, resolved from a spec and its profiles.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// The spec's name, carried into the record.
    pub name: String,
    /// The shell problem.
    pub problem: Problem,
    /// Mesh and Newton settings.
    pub options: SolveOptions,
    /// Which curvature the problem uses.
    pub route: Route,
    /// The spec's target kappa (the record compares the used one with it).
    pub kappa_target_per_mm: f64,
    /// The initial states to try (one unless nucleation is needed).
    pub candidates: Vec<Initial>,
    /// The start to solve as well when none of `candidates` converges (the flat default
    /// behind a shortcut start; None when the spec names its start).
    pub fallback: Option<Initial>,
    /// Polygon seeds a prediction may add past the edge of `candidates`' polygon range
    /// (`solver.extra_seeds`; 0 when the spec names its start).
    pub extra_seeds: usize,
    /// Triangle factors of the finer meshes the close faceted states are ranked on
    /// (`solver.rank_refinement`; empty: ranked on the target mesh).
    pub rank_refinement: Vec<f64>,
    /// The relative gap within which a faceted state is a close call (`solver.rank_within`).
    pub rank_within: f64,
    /// The paper's analytic model of the same ribbon.
    pub analytic: Analytic,
    /// The mesh and tolerance chosen for `solver.tolerance_overcurvature` (None when the spec
    /// names the mesh, or asks for no accuracy).
    pub accuracy: Option<Choice>,
}

impl Inputs {
    /// The uniform mesh's cells (across the width, along the ribbon) these inputs ask for.
    pub fn resolution(&self) -> (usize, usize) {
        crate::shell::budget::cells(&self.problem, &self.options)
    }

    /// How many polygon seeds the candidates hold (two or more: a nucleation range).
    pub(crate) fn polygon_candidates(&self) -> usize {
        self.candidates
            .iter()
            .filter(|c| matches!(c, Initial::Polygon { .. }))
            .count()
    }
}

/// The route a spec's prediction uses when `[solver] route` is not given: the fabrication
/// route the spec describes, else the target.
pub(crate) fn default_route(spec: &Spec) -> Route {
    match (&spec.print, &spec.cut) {
        (Some(_), _) => Route::Print,
        (None, Some(_)) => Route::Cut,
        (None, None) => Route::Target,
    }
}

/// The curvature, actuated thickness and (when the route has a material) Poisson ratio of
/// the route.
fn route_curvature(
    spec: &Spec,
    profiles: &ProfileSet,
    route: Route,
) -> Result<(Kappa, f64, Option<f64>)> {
    let r = &spec.ribbon;
    Ok(match route {
        Route::Target => {
            let t = r.thickness_mm.ok_or_else(|| Error::Missing {
                key: "ribbon.thickness_mm".into(),
                hint:
                    "a prediction without a [print] or [cut] route needs the actuated thickness t"
                        .into(),
            })?;
            (Kappa::Constant(r.kappa_per_mm), t, None)
        }
        Route::Print => {
            let print = spec.print.as_ref().ok_or_else(|| Error::Missing {
                key: "print".into(),
                hint: "solver.route = \"print\" needs a [print] table".into(),
            })?;
            let (plan, _) = crate::print::plan(spec, profiles)?;
            let mat = profiles.material(&print.material)?;
            (
                Kappa::Constant(plan.kappa_per_mm()),
                plan.thickness_mm(),
                Some(mat.poisson),
            )
        }
        Route::Cut => {
            let c = spec.cut.as_ref().ok_or_else(|| Error::Missing {
                key: "cut".into(),
                hint: "solver.route = \"cut\" needs a [cut] table".into(),
            })?;
            let lc = crate::cut::latex_curvature(spec, profiles)?;
            let t = lc.bilayer.thickness_mm();
            let mat = profiles.material(&c.active)?;
            (Kappa::Latex(lc), t, Some(mat.poisson))
        }
    })
}

/// The spec's Poisson ratio, else the route material's.
fn poisson(spec: &Spec, material: Option<f64>) -> Result<f64> {
    spec.ribbon
        .poisson
        .or(material)
        .ok_or_else(|| Error::Missing {
            key: "ribbon.poisson".into(),
            hint: "give the Poisson ratio nu (or a [print]/[cut] route whose material has one)"
                .into(),
        })
}

/// Resolve a spec into solve inputs. Warnings say how far the fabricated curvature is from
/// the target and which defaults were taken.
pub fn inputs(spec: &Spec, profiles: &ProfileSet) -> Result<(Inputs, Vec<String>)> {
    let mut warnings = Vec::new();
    let r = &spec.ribbon;
    let route = spec.solver.route.unwrap_or_else(|| default_route(spec));
    if spec.print.is_some() && spec.cut.is_some() && spec.solver.route.is_none() {
        warnings.push(
            "the spec has both [print] and [cut]; the prediction uses the print route (set solver.route = \"cut\" for the other)".into(),
        );
    }
    let (kappa, thickness_mm, material_poisson) = route_curvature(spec, profiles, route)?;
    let poisson = poisson(spec, material_poisson)?;
    let kappa_mid = kappa.at(r.mid_radius_mm, 0.0);
    let rel = (kappa_mid - r.kappa_per_mm) / r.kappa_per_mm;
    if route != Route::Target && rel.abs() > 0.01 {
        warnings.push(format!(
            "the {} route gives kappa = {kappa_mid:.4} /mm at the midline, {:+.1}% from the target {:.4} /mm",
            super::record::route_name(route),
            100.0 * rel,
            r.kappa_per_mm
        ));
    }
    let problem = Problem {
        mid_radius_mm: r.mid_radius_mm,
        width_mm: r.width_mm,
        span: r.span,
        thickness_mm,
        poisson,
        kappa,
    };
    let mut options = SolveOptions::from(&spec.solver);
    // Accuracy on demand: the measured error model picks the coarsest mesh that meets it.
    let accuracy = match spec.solver.tolerance_overcurvature {
        Some(target) if !spec.solver.resolution_given => {
            let c = accuracy::choose(target, r.width_mm);
            c.apply(&mut options);
            warnings.push(c.describe(target));
            Some(c)
        }
        _ => None,
    };
    let an = analytic(&problem);
    if !spec.solver.resolution_given && accuracy.is_none() {
        options.min_across = rolled_rows(&problem, &options, &an);
    }
    super::coarse::check(&problem, &options, &an)?;
    let (candidates, fallback) = if spec.solver.auto_initial {
        nucleation_candidates(&an, r.span)
    } else {
        (vec![spec.solver.initial], None)
    };
    let inputs = Inputs {
        name: spec.name.clone(),
        problem,
        options,
        route,
        kappa_target_per_mm: r.kappa_per_mm,
        candidates,
        fallback,
        extra_seeds: if spec.solver.auto_initial {
            spec.solver.extra_seeds
        } else {
            0
        },
        rank_refinement: spec.solver.rank_refinement.clone(),
        rank_within: spec.solver.rank_within,
        analytic: an,
        accuracy,
    };
    Ok((inputs, warnings))
}

/// Rows of cells across the width per radian the rolled cross-section turns, on the default
/// mesh of a ribbon that can facet. Its tubular sections roll across the width to kappa
/// (eq. abbb) and their corners unroll them again. The near-square cells of the default
/// budget leave a long thin ring few rows for that, which lowers U by more for states with
/// more or sharper corners, and so can reorder the states; the same budget spent on more
/// rows and fewer columns comes far closer to a finer mesh's energies (docs/solver.md,
/// "Rows across a faceted ring").
pub const ROWS_PER_RADIAN: f64 = 3.5;

/// The rows across the default mesh of `problem` (0: near-square cells): [`ROWS_PER_RADIAN`]
/// kappa w where the ribbon can facet, fewer while the columns that leaves fail `coarse`'s
/// check (too long for the facets or for their width), none beyond the intermediate band.
fn rolled_rows(problem: &Problem, options: &SolveOptions, an: &Analytic) -> usize {
    if beyond_band(an) {
        return 0;
    }
    let kappa_w = crate::shell::check::kappa_w(problem);
    let mut rows = (ROWS_PER_RADIAN * kappa_w).ceil() as usize;
    let passes = |rows: usize| {
        let o = SolveOptions {
            min_across: rows,
            ..options.clone()
        };
        super::coarse::passes(problem, &o, an)
    };
    while rows > 0 && !passes(rows) {
        rows = rows.saturating_sub(2);
    }
    rows
}

/// The options of `problem`'s default mesh: `options` (which name no mesh) with the rows
/// across that a spec naming neither `target_triangles` nor `mesh_size_mm` gets.
pub fn default_mesh(problem: &Problem, options: &SolveOptions) -> SolveOptions {
    SolveOptions {
        min_across: rolled_rows(problem, options, &analytic(problem)),
        ..options.clone()
    }
}

/// Whether the start `initial` of `i` bends its steps along their geodesic acceleration: a
/// closed ring's flat start, and the flat and overcurved starts of an arc's nucleation
/// range. Rolling up from flat (or unrolling from the torus), a thin ribbon's straight
/// Gauss-Newton steps are cut to a small fraction (U grows along them like the fourth power
/// of the step, the rolling's second-order stretch, which the linearised model misses); the
/// acceleration follows the rolling and takes several times fewer iterations. Near the
/// minimum of an intermediate ring the true-Hessian steps run along long curved valleys,
/// where straight steps are cut short and creep for thousands of iterations; bent, they
/// follow the valley. It may end in another local minimum than the straight path, higher
/// or lower, which does not matter beside polygon seeds: they, whose corners form in
/// straight Gauss-Newton steps ([`follows_valley`]), are what find the low faceted states,
/// and every state found is reported. An arc's lone start (the torus above the band, or
/// the start a spec names) keeps straight steps: nothing beside it would find what a bent
/// path missed.
pub(crate) fn rolls_along_geodesic(i: &Inputs, initial: Initial) -> bool {
    let beside_seeds = i.polygon_candidates() > 0;
    match initial {
        Initial::Flat => i.problem.span == Span::Closed || beside_seeds,
        Initial::Overcurved => beside_seeds,
        _ => false,
    }
}

/// Whether every start of `i` bends its true-Hessian steps: a closed ring's. Near a
/// faceted ring's minimum, straight true-Hessian steps are taken in full yet creep along a
/// soft curved valley (the corners' pattern shifting along the ring); bent, they follow
/// it to the same state or to one just beside it (docs/solver.md, "A closed ring's
/// polygon seeds"). The Gauss-Newton steps that form a seed's corners stay straight: bent,
/// they carry the seed off to another state. An open arc keeps straight steps: on an
/// intermediate half-ring its bent polygon seeds converge faster but to higher states,
/// and the lowest state is lost.
pub(crate) fn follows_valley(i: &Inputs) -> bool {
    i.problem.span == Span::Closed
}

/// The starts to try, and the one to fall back to.
///
/// Facets are a nucleation problem (the paper seeded n0 = 3..7 lobes and kept the lowest
/// energy). In the toroidal regime one solve is enough: an open arc starts from the paper's
/// torus (eq. torus with lambda = 1), which reaches the flat start's lambda and U in fewer
/// Newton iterations, a ring flat; if the torus start does not converge, [`super::predict`]
/// solves from flat as well (the returned fallback).
///
/// In the intermediate band or the faceted regime, add faceted seeds (polygons of straight
/// rolled tubes): on thin rings they converge in far fewer iterations than lobed seeds, which
/// may not converge at all. An open arc tries the predicted number of sides (eq. theta), one
/// fewer and one more, and also starts pre-overcurved by eq. lambda, as the paper's runs did,
/// which can end below the energy the flat start reaches. A closed ring tries the predicted
/// number and one more: on the rings measured (docs/solver.md) its lowest state had as many
/// sides as eq. theta's count or more (the thin rings' energy falls with more sides past
/// it), and the seed with one side fewer only added the highest state at the cost of a
/// solve. When the predicted count is lowest, the
/// seed one side fewer is still tried where `solver.extra_seeds` allows (the edge rule of
/// [`super::predict`]), as a polygon design's spec does.
pub fn nucleation_candidates(an: &Analytic, span: Span) -> (Vec<Initial>, Option<Initial>) {
    // Above the intermediate band: no facets expected.
    if beyond_band(an) {
        return match span {
            Span::Arc { .. } => (vec![Initial::Toroidal], Some(Initial::Flat)),
            Span::Closed => (vec![Initial::Flat], None),
        };
    }
    let mut c = vec![Initial::Flat];
    if let Span::Arc { .. } = span {
        c.push(Initial::Overcurved);
    }
    let n = an.sides.round().max(1.0) as i64;
    let lo = match span {
        Span::Closed => n.max(3),
        Span::Arc { .. } => (n - 1).max(1),
    };
    for sides in lo..=(n + 1).max(lo) {
        c.push(Initial::Polygon {
            sides: sides as u32,
        });
    }
    (c, None)
}
