//! One prediction, end to end: choose the curvature the fabrication route really produces,
//! build the shell problem, pick the initial states (facet nucleation only where it can
//! matter), solve them in parallel, keep the lowest energy, classify it, and set it beside
//! the analytic model.

use super::analytic::{analytic, boundary_distance, Analytic, CALIBRATION};
use super::classify::{classify, FaceSample};
use crate::error::{Error, Result};
use crate::profile::ProfileSet;
use crate::scene::cache::{Hasher, CACHE_VERSION};
use crate::shell::dual::{cross3 as cross, sub3 as sub};
use crate::shell::{self, Kappa, Problem, Solution, SolveOptions};
use crate::spec::{Initial, Route, Span, Spec};
use crate::theory::transitions::Regime;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Everything a solve depends on, resolved from a spec and its profiles.
#[derive(Debug, Clone)]
pub struct Inputs {
    pub name: String,
    pub problem: Problem,
    pub options: SolveOptions,
    pub route: Route,
    pub kappa_target_per_mm: f64,
    /// The initial states to try (one unless nucleation is needed).
    pub candidates: Vec<Initial>,
    /// The start to solve as well when none of `candidates` converges (the flat default
    /// behind a shortcut start; None when the spec names its start).
    pub fallback: Option<Initial>,
    pub analytic: Analytic,
    /// The mesh and tolerance chosen for `solver.tolerance_overcurvature` (None when the spec
    /// names the mesh, or asks for no accuracy).
    pub accuracy: Option<super::accuracy::Choice>,
}

/// The route a spec's prediction uses when `[solver] route` is not given: the fabrication
/// route the spec describes, else the target.
pub fn default_route(spec: &Spec) -> Route {
    match (&spec.print, &spec.cut) {
        (Some(_), None) => Route::Print,
        (None, Some(_)) => Route::Cut,
        (Some(_), Some(_)) => Route::Print,
        (None, None) => Route::Target,
    }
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
    let (kappa, thickness_mm, material_poisson) = match route {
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
            if spec.print.is_none() {
                return Err(Error::Missing {
                    key: "print".into(),
                    hint: "solver.route = \"print\" needs a [print] table".into(),
                });
            }
            let (plan, _) = crate::print::plan(spec, profiles)?;
            let p = spec
                .print
                .as_ref()
                .map(|p| p.material.clone())
                .unwrap_or_default();
            let mat = profiles.material(&p)?;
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
    };
    let poisson =
        match (r.poisson, material_poisson) {
            (Some(p), _) => p,
            (None, Some(p)) => p,
            (None, None) => return Err(Error::Missing {
                key: "ribbon.poisson".into(),
                hint: "give the Poisson ratio nu (or a [print]/[cut] route whose material has one)"
                    .into(),
            }),
        };
    let kappa_mid = kappa.at(r.mid_radius_mm, 0.0);
    if route != Route::Target {
        let rel = (kappa_mid - r.kappa_per_mm) / r.kappa_per_mm;
        if rel.abs() > 0.01 {
            warnings.push(format!(
                "the {} route gives kappa = {kappa_mid:.4} /mm at the midline, {:+.1}% from the target {:.4} /mm",
                if route == Route::Print { "print" } else { "cut" },
                100.0 * rel,
                r.kappa_per_mm
            ));
        }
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
    // Accuracy on demand (issue 6): the measured error model picks the coarsest mesh.
    let accuracy = match spec.solver.tolerance_overcurvature {
        Some(target) if !spec.solver.resolution_given => {
            let c = super::accuracy::choose(target, r.width_mm);
            c.apply(&mut options);
            warnings.push(c.describe(target));
            Some(c)
        }
        _ => None,
    };
    let an = analytic(&problem);
    let (candidates, fallback) = if spec.solver.auto_initial {
        nucleation_candidates(&an, r.span)
    } else {
        (vec![spec.solver.initial], None)
    };
    Ok((
        Inputs {
            name: spec.name.clone(),
            problem,
            options,
            route,
            kappa_target_per_mm: r.kappa_per_mm,
            candidates,
            fallback,
            analytic: an,
            accuracy,
        },
        warnings,
    ))
}

/// Facets are a nucleation problem (the paper seeded n0 = 3..7 lobes and kept the lowest
/// energy). In the toroidal regime one solve is enough: an open arc starts from the paper's
/// torus (eq. torus with lambda = 1), a ring flat. On 23 half-rings above the band (R = 30
/// to 300, kappa w = 0.5 to 5, t = 0.5 and 1, w = 10) the torus start reaches the flat start's
/// lambda and U in 3-10 Newton iterations against 4-19, 1.9x faster on the solver issue's
/// kappa w = pi/2 case; if it does not converge, [`predict`] solves from flat as well (the
/// returned fallback).
/// In the intermediate band or
/// the faceted regime, add faceted seeds (polygons of straight rolled tubes) with one side
/// fewer, the predicted number of sides (eq. theta) and one more. Measured on thin rings
/// (t/w = 0.005, kappa w = pi, `{ polygon = n }` against `{ lobes = n }`): at R/w = 3 the
/// polygon seeds converge in 32-53 Newton iterations against 130-224, at R/w = 5 in 39-255
/// against 295 and one that hit the 400 limit, and at R/w = 10 the 7- and 8-sided seeds
/// converge in 180 and 238 while no lobed seed did in 400.
///
/// An open arc also starts pre-overcurved by eq. lambda, as the paper's runs did: at
/// kappa w = 6, R t kappa^2 = 5.6 (half-ring, R/w = 10) that start ends at U = 1.567e-4, below
/// the 1.597e-4 that the flat start reaches.
pub fn nucleation_candidates(an: &Analytic, span: Span) -> (Vec<Initial>, Option<Initial>) {
    // Above the intermediate band: no facets expected.
    if boundary_distance(an) >= CALIBRATION.band.ln() {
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
        Span::Closed => (n - 1).max(3),
        Span::Arc { .. } => (n - 1).max(1),
    };
    for sides in lo..=(n + 1).max(lo) {
        c.push(Initial::Polygon {
            sides: sides as u32,
        });
    }
    (c, None)
}

/// Content hash of everything the solve depends on (and nothing else: print speeds,
/// temperatures or laser colours do not change it).
pub fn cache_key(i: &Inputs) -> String {
    let mut h = Hasher::default();
    h.field("version", &CACHE_VERSION.to_string());
    let p = &i.problem;
    h.f64("R", p.mid_radius_mm)
        .f64("w", p.width_mm)
        .f64("t", p.thickness_mm)
        .f64("nu", p.poisson);
    match p.span {
        Span::Arc { opening_rad } => h.f64("theta0", opening_rad),
        Span::Closed => h.field("span", "closed"),
    };
    match p.kappa {
        Kappa::Constant(k) => h.f64("kappa", k),
        Kappa::Latex(l) => h
            .f64("rmin", l.profile.r_min_mm)
            .f64("rmax", l.profile.r_max_mm)
            .f64("eps0", l.profile.eps0)
            .f64("gain", l.bilayer.gain_per_mm()),
    };
    let o = &i.options;
    h.field("tri", &o.target_triangles.to_string())
        .f64("h", o.mesh_size_mm.unwrap_or(-1.0))
        .f64("tol", o.tolerance)
        .field("maxit", &o.max_iterations.to_string())
        .field("convexify", &format!("{:?}", o.convexify))
        .f64("exact_below", o.exact_below)
        .field("saddle_escapes", &o.max_saddle_escapes.to_string());
    h.field("candidates", &format!("{:?}", i.candidates))
        .field("fallback", &format!("{:?}", i.fallback));
    h.hex()
}

/// The energy parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnergyRecord {
    pub stretching: f64,
    pub bending: f64,
    pub total: f64,
}

/// One tried initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    pub initial: String,
    pub converged: bool,
    pub stop: String,
    pub iterations: usize,
    pub energy_total: f64,
    pub facets: Option<usize>,
}

/// The curvature the solve used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KappaRecord {
    pub route: String,
    pub target_per_mm: f64,
    /// At the inner edge, the midline and the outer edge.
    pub used_per_mm: [f64; 3],
    /// (used at the midline - target) / target.
    pub relative_to_target: f64,
}

/// What `predict --json` prints (and the cache stores).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub name: String,
    pub converged: bool,
    pub stop: String,
    pub iterations: usize,
    pub gradient_norm: f64,
    /// The converged state is a strict local minimum (positive definite true Hessian);
    /// null when not converged.
    pub stable: Option<bool>,
    /// Steps taken out of saddle points (symmetric states that buckle) on the way.
    pub saddle_escapes: usize,
    pub triangles: usize,
    pub wall_s: f64,
    pub energy: EnergyRecord,
    pub overcurvature: Option<f64>,
    pub cross_section_curvature_per_mm: f64,
    pub facets: Option<usize>,
    pub regime: Regime,
    pub corners_deg: Vec<f64>,
    pub thickness_mm: f64,
    pub poisson: f64,
    pub kappa: KappaRecord,
    pub analytic: Analytic,
    pub attempts: Vec<Attempt>,
}

/// The actuated mesh, as cached for pictures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshRecord {
    pub positions_mm: Vec<[f64; 3]>,
    pub faces: Vec<[usize; 3]>,
    pub coords: Vec<[f64; 2]>,
    pub stretching_density: Vec<f64>,
    pub bending_density: Vec<f64>,
}

/// A finished prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub record: Record,
    pub mesh: MeshRecord,
}

fn initial_name(i: &Initial) -> String {
    match i {
        Initial::Flat => "flat".into(),
        Initial::Toroidal => "toroidal".into(),
        Initial::Overcurved => "overcurved".into(),
        Initial::Lobes { lobes, .. } => format!("lobes={lobes}"),
        Initial::Polygon { sides } => format!("polygon={sides}"),
    }
}

/// Classify a solution's shape; corners closer than half the facet angle theta_c
/// (eq. theta) are one corner.
pub fn classify_solution(
    sol: &Solution,
    span: Span,
    mid_radius_mm: f64,
    width_mm: f64,
) -> super::classify::Classification {
    let m = &sol.mesh;
    let faces: Vec<FaceSample> = m
        .faces
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let th = f.iter().map(|&v| m.coords[v][1]).sum::<f64>() / 3.0;
            // Reference areas are near uniform by construction; the classifier only needs
            // relative weights, so the actuated area serves.
            let p = |i: usize| m.positions[f[i]];
            let a = sub(p(1), p(0));
            let b = sub(p(2), p(0));
            let c = cross(a, b);
            FaceSample {
                theta_rad: th,
                area_mm2: 0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt(),
                bending_density: m.bending_density[k],
            }
        })
        .collect();
    let (theta_min, closed) = match span {
        Span::Arc { opening_rad } => (-0.5 * opening_rad, false),
        Span::Closed => (0.0, true),
    };
    let th_bins = {
        let mut ths: Vec<f64> = m.coords.iter().map(|c| c[1]).collect();
        ths.sort_by(|a, b| a.total_cmp(b));
        ths.dedup();
        ths.len().max(16)
    };
    classify(
        &faces,
        theta_min,
        span.angle_rad(),
        closed,
        th_bins,
        sol.energy.stretching,
        sol.energy.bending,
        0.5 * crate::theory::facet_angle_rad(mid_radius_mm, width_mm),
    )
}

/// Solve every candidate (in parallel), keep the lowest total energy.
pub fn predict(
    i: &Inputs,
    progress: Option<&(dyn Fn(shell::Progress) + Sync)>,
) -> Result<Prediction> {
    let start = std::time::Instant::now();
    let mut attempts = Vec::new();
    let mut best: Option<(Solution, super::classify::Classification)> = None;
    let mut first_err = None;
    solve_candidates(
        i,
        &i.candidates,
        progress,
        &mut attempts,
        &mut best,
        &mut first_err,
    );
    if let Some(f) = i
        .fallback
        .filter(|_| !best.as_ref().is_some_and(|b| b.0.converged))
    {
        solve_candidates(i, &[f], progress, &mut attempts, &mut best, &mut first_err);
    }
    let (sol, cls) = match best {
        Some(b) => b,
        None => return Err(first_err.unwrap_or_else(|| Error::Solver("no initial state".into()))),
    };
    finish(i, sol, cls, attempts, start)
}

type Best = Option<(Solution, super::classify::Classification)>;

/// Solve `candidates` in parallel and fold them into `best`: converged first, then the lower
/// energy (ties: first tried).
fn solve_candidates(
    i: &Inputs,
    candidates: &[Initial],
    progress: Option<&(dyn Fn(shell::Progress) + Sync)>,
    attempts: &mut Vec<Attempt>,
    best: &mut Best,
    first_err: &mut Option<Error>,
) {
    let results: Vec<(Initial, Result<Solution>)> = candidates
        .par_iter()
        .map(|c| {
            let mut o = i.options.clone();
            o.initial = *c;
            (*c, shell::solve_with_progress(&i.problem, &o, progress))
        })
        .collect();
    for (c, r) in results {
        match r {
            Ok(sol) => {
                // Facets as the classifier counts them, as for the chosen solution.
                let cls = classify_solution(
                    &sol,
                    i.problem.span,
                    i.problem.mid_radius_mm,
                    i.problem.width_mm,
                );
                let facets = cls.facets;
                attempts.push(Attempt {
                    initial: initial_name(&c),
                    converged: sol.converged,
                    stop: sol.stop.as_str().to_string(),
                    iterations: sol.iterations,
                    energy_total: sol.energy.total,
                    facets,
                });
                let better = match &*best {
                    None => true,
                    // Prefer converged solutions, then the lower energy (ties: first tried).
                    Some((b, _)) => {
                        (sol.converged && !b.converged)
                            || (sol.converged == b.converged && sol.energy.total < b.energy.total)
                    }
                };
                if better {
                    *best = Some((sol, cls));
                }
            }
            Err(e) => {
                if first_err.is_none() {
                    *first_err = Some(e);
                }
            }
        }
    }
}

/// The record and mesh of the chosen solution.
fn finish(
    i: &Inputs,
    sol: Solution,
    cls: super::classify::Classification,
    attempts: Vec<Attempt>,
    start: std::time::Instant,
) -> Result<Prediction> {
    let p = &i.problem;
    let w2 = 0.5 * p.width_mm;
    let used = [
        p.kappa.at(p.mid_radius_mm, -w2),
        p.kappa.at(p.mid_radius_mm, 0.0),
        p.kappa.at(p.mid_radius_mm, w2),
    ];
    let record = Record {
        name: i.name.clone(),
        converged: sol.converged,
        stop: sol.stop.as_str().to_string(),
        iterations: sol.iterations,
        gradient_norm: sol.gradient_norm,
        stable: sol.stable,
        saddle_escapes: sol.saddle_escapes,
        triangles: sol.triangles,
        wall_s: start.elapsed().as_secs_f64(),
        energy: EnergyRecord {
            stretching: sol.energy.stretching,
            bending: sol.energy.bending,
            total: sol.energy.total,
        },
        overcurvature: sol.overcurvature,
        cross_section_curvature_per_mm: sol.cross_section_curvature_per_mm,
        facets: cls.facets,
        regime: cls.regime,
        corners_deg: cls.corners_rad.iter().map(|c| c.to_degrees()).collect(),
        thickness_mm: p.thickness_mm,
        poisson: p.poisson,
        kappa: KappaRecord {
            route: match i.route {
                Route::Target => "target",
                Route::Print => "print",
                Route::Cut => "cut",
            }
            .into(),
            target_per_mm: i.kappa_target_per_mm,
            used_per_mm: used,
            relative_to_target: (used[1] - i.kappa_target_per_mm) / i.kappa_target_per_mm,
        },
        analytic: i.analytic.clone(),
        attempts,
    };
    let m = sol.mesh;
    Ok(Prediction {
        record,
        mesh: MeshRecord {
            positions_mm: m.positions,
            faces: m.faces,
            coords: m.coords,
            stretching_density: m.stretching_density,
            bending_density: m.bending_density,
        },
    })
}

impl MeshRecord {
    /// Back to the solver's mesh type (for the PLY/OBJ writers).
    pub fn to_actuated(&self) -> shell::ActuatedMesh {
        shell::ActuatedMesh {
            positions: self.positions_mm.clone(),
            faces: self.faces.clone(),
            coords: self.coords.clone(),
            stretching_density: self.stretching_density.clone(),
            bending_density: self.bending_density.clone(),
        }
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
pub fn ply(p: &Prediction) -> String {
    shell::export::ply(&p.mesh.to_actuated(), &mesh_comment(p))
}

/// The actuated mesh as OBJ.
pub fn obj(p: &Prediction) -> String {
    shell::export::obj(&p.mesh.to_actuated(), &mesh_comment(p))
}
