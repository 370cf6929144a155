//! One prediction, end to end: solve every initial state of the [`Inputs`] in parallel, keep
//! the lowest energy, classify it, list every distinct converged state, and set them beside
//! the analytic model.

use super::classify::{classify, Classification, FaceSample};
use super::memory;
use super::record::{Attempt, KappaRecord, Prediction, Record};
use super::resolve::{follows_valley, rolls_along_geodesic, Inputs};
use super::states::{distinct, Found};
use crate::error::{Error, Result};
use crate::numeric::{cross3 as cross, sub3 as sub};
use crate::shell::{self, Solution};
use crate::spec::{Initial, Span};
use crate::theory::transitions::Regime;
use rayon::prelude::*;

/// Told about every accepted Newton step of every start (from several threads at once).
pub type ProgressFn<'a> = &'a (dyn Fn(shell::Progress) + Sync);

/// Classify a solution's shape; corners closer than half the facet angle theta_c
/// (eq. theta) are one corner.
pub(crate) fn classify_solution(
    sol: &Solution,
    span: Span,
    mid_radius_mm: f64,
    width_mm: f64,
) -> Classification {
    let m = &sol.mesh;
    let faces: Vec<FaceSample> = m
        .faces
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let th = face_theta(f.map(|v| m.coords[v][1]), span.is_closed());
            // Reference areas are near uniform by construction; the classifier only needs
            // relative weights, so the actuated area serves.
            let p = |i: usize| m.positions[f[i]];
            let c = cross(sub(p(1), p(0)), sub(p(2), p(0)));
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
    let min_separation = 0.5 * crate::theory::facet_angle_rad(mid_radius_mm, width_mm);
    let (s, b) = (sol.energy.stretching, sol.energy.bending);
    match column_edges(&m.coords, span.angle_rad(), closed) {
        Some(edges) => {
            super::classify::classify_columns(&faces, &edges, closed, s, b, min_separation)
        }
        None => classify(
            &faces,
            theta_min,
            span.angle_rad(),
            closed,
            theta_bins(&m.coords),
            s,
            b,
            min_separation,
        ),
    }
}

/// A face's centroid theta. A ring's last column joins theta near 2 pi to theta = 0: its
/// vertices are unwrapped first, or the mean would put the face half way round the ring.
fn face_theta(th: [f64; 3], closed: bool) -> f64 {
    let lo = th.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = th.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let wrap = closed && hi - lo > std::f64::consts::PI;
    let unwrapped = th.map(|t| {
        if wrap && t < lo + std::f64::consts::PI {
            t + std::f64::consts::TAU
        } else {
            t
        }
    });
    (unwrapped[0] + unwrapped[1] + unwrapped[2]) / 3.0
}

/// The distinct theta of the mesh's vertex columns, sorted.
fn columns(coords: &[[f64; 2]]) -> Vec<f64> {
    let mut ths: Vec<f64> = coords.iter().map(|c| c[1]).collect();
    ths.sort_by(|a, b| a.total_cmp(b));
    ths.dedup();
    ths
}

/// Bins along theta for the classifier on equal columns: one per vertex column.
fn theta_bins(coords: &[[f64; 2]]) -> usize {
    columns(coords).len().max(16)
}

/// The column boundaries of a graded mesh (a ring's closed by its first plus 2 pi), or None
/// when the columns are equal (whatever the round-off in their widths), which the classifier
/// bins equally.
fn column_edges(coords: &[[f64; 2]], span_rad: f64, closed: bool) -> Option<Vec<f64>> {
    let mut ths = columns(coords);
    if closed {
        let first = *ths.first()?;
        ths.push(first + span_rad);
    }
    let widths: Vec<f64> = ths.windows(2).map(|w| w[1] - w[0]).collect();
    let widest = widths.iter().copied().fold(0.0, f64::max);
    let narrowest = widths.iter().copied().fold(f64::INFINITY, f64::min);
    (widths.len() >= 2 && narrowest < widest * (1.0 - 1e-6)).then_some(ths)
}

/// Solve every candidate (in parallel), keep the lowest total energy; while the lowest sits
/// at the edge of the polygon seeds tried, seed one side further out (at most
/// `solver.extra_seeds` more); when none converged and the inputs name a fallback start, solve
/// that too. Refused before any solve when its estimated peak memory does not fit ([`memory::check`]).
pub fn predict(i: &Inputs, progress: Option<ProgressFn>) -> Result<Prediction> {
    let start = std::time::Instant::now();
    let cost = memory::check(i, memory::limit_bytes()?)?;
    let mut tried = Tried::default();
    tried.solve(i, &i.candidates, progress);
    // A stop the user asked for ends the prediction; it is not one start's failure.
    crate::interrupt::check()?;
    for _ in 0..i.extra_seeds {
        let Some(next) = tried.further_seed(i) else {
            break;
        };
        tried.solve(i, &[next], progress);
        crate::interrupt::check()?;
    }
    if let Some(f) = i
        .fallback
        .filter(|_| !tried.best.as_ref().is_some_and(|b| b.0.converged))
    {
        tried.solve(i, &[f], progress);
        crate::interrupt::check()?;
    }
    let mut states = distinct(&tried.found, &i.analytic);
    let ranked = super::rank::rank(i, &mut states, &tried.solved, progress);
    let p = &i.problem;
    let area_mm2 = p.mid_radius_mm * p.width_mm * p.span.angle_rad();
    super::states::mark_close_counts(&mut states, area_mm2, shell::corner_width_mm(p));
    if let Some(win) = ranked {
        // The top-level keys describe the lowest state: its target-mesh solution.
        if let Some((_, on)) = tried.solved.iter().find(|(c, _)| *c == win) {
            let cls = classify_solution(&on.sol, p.span, p.mid_radius_mm, p.width_mm);
            tried.best = Some((on.sol.clone(), cls));
        }
    }
    crate::interrupt::check()?;
    let (sol, cls) = match tried.best {
        Some(b) => b,
        None => return Err(tried.first_err.unwrap_or(Error::NoInitialState)),
    };
    let mut p = finish(i, sol, cls, tried.attempts, start);
    p.record.states = states;
    p.record.memory = memory::record(&cost);
    Ok(p)
}

/// The starts solved so far.
#[derive(Default)]
struct Tried {
    attempts: Vec<Attempt>,
    /// The converged ones, for the state list.
    found: Vec<Found>,
    /// The converged faceted ones and their meshes, when close states are ranked on finer
    /// meshes (`solver.rank_refinement`).
    solved: Vec<(Initial, super::regrade::OnMesh)>,
    best: Option<(Solution, Classification)>,
    first_err: Option<Error>,
}

impl Tried {
    /// Solve `candidates` in parallel and fold them in: converged first, then the lower
    /// energy (ties: first tried).
    fn solve(&mut self, i: &Inputs, candidates: &[Initial], progress: Option<ProgressFn>) {
        let results: Vec<(Initial, Result<super::regrade::OnMesh>)> = candidates
            .par_iter()
            .map(|c| {
                let mut o = i.options.clone();
                o.initial = *c;
                o.geodesic |= rolls_along_geodesic(i, *c);
                o.geodesic_exact |= follows_valley(i);
                let sol = shell::solve_with_progress(&i.problem, &o, progress)
                    .and_then(|s| super::regrade::regraded(i, &o, s, progress));
                (*c, sol)
            })
            .collect();
        for (c, r) in results {
            match r {
                Ok(on) => self.add(i, c, on),
                Err(e) => {
                    self.first_err.get_or_insert(e);
                }
            }
        }
    }

    /// The polygon seed to try next when the lowest converged state sits at the edge of the
    /// polygon seeds tried: with at least as many facets as the most-sided seed, one side
    /// more than it has; with at most as many as the fewest-sided, one fewer (down to 3 on
    /// a ring, 1 on an arc). Only for nucleation ranges (two or more polygon seeds): a spec
    /// that names its start gets that start. The energy of a thin ring can keep falling with
    /// more sides past eq. theta's count, so the lowest of a fixed range is not the lowest
    /// the solver can find.
    fn further_seed(&self, i: &Inputs) -> Option<Initial> {
        let seeds = super::states::polygon_seeds(&self.attempts);
        if i.polygon_candidates() < 2 {
            return None;
        }
        let (b, cls) = self.best.as_ref()?;
        let m = cls.facets.filter(|_| b.converged)? as u32;
        let lo = *seeds.iter().min()?;
        let fewest = if i.problem.span.is_closed() { 3 } else { 1 };
        let next = if super::states::at_most_sides_tried(&seeds, m as usize) {
            m + 1
        } else if m <= lo && m > fewest {
            m - 1
        } else {
            return None;
        };
        (!seeds.contains(&next)).then_some(Initial::Polygon { sides: next })
    }

    fn add(&mut self, i: &Inputs, initial: Initial, on: super::regrade::OnMesh) {
        // Facets as the classifier counts them, as for the chosen solution.
        let p = &i.problem;
        let cls = classify_solution(&on.sol, p.span, p.mid_radius_mm, p.width_mm);
        if on.sol.converged && cls.regime == Regime::Faceted && !i.rank_refinement.is_empty() {
            self.solved.push((initial, on.clone()));
        }
        let sol = on.sol;
        self.attempts.push(Attempt {
            initial,
            converged: sol.converged,
            stop: sol.stop,
            iterations: sol.iterations,
            energy_total: sol.energy.total,
            facets: cls.facets,
        });
        if sol.converged {
            self.found.push(Found {
                initial,
                facets: cls.facets,
                regime: cls.regime,
                energy: sol.energy,
                overcurvature: sol.overcurvature,
                stable: sol.stable,
                triangles: sol.triangles,
            });
        }
        let better = match &self.best {
            None => true,
            Some((b, _)) => {
                (sol.converged && !b.converged)
                    || (sol.converged == b.converged && sol.energy.total < b.energy.total)
            }
        };
        if better {
            self.best = Some((sol, cls));
        }
    }
}

/// The record and mesh of the chosen solution.
fn finish(
    i: &Inputs,
    sol: Solution,
    cls: Classification,
    attempts: Vec<Attempt>,
    start: std::time::Instant,
) -> Prediction {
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
        stop: sol.stop,
        iterations: sol.iterations,
        gradient_norm: sol.gradient_norm,
        stable: sol.stable,
        saddle_escapes: sol.saddle_escapes,
        triangles: sol.triangles,
        wall_s: start.elapsed().as_secs_f64(),
        energy: sol.energy,
        overcurvature: sol.overcurvature,
        cross_section_curvature_per_mm: sol.cross_section_curvature_per_mm,
        facets: cls.facets,
        regime: cls.regime,
        corners_deg: cls.corners_rad.iter().map(|c| c.to_degrees()).collect(),
        thickness_mm: p.thickness_mm,
        poisson: p.poisson,
        kappa: KappaRecord {
            route: i.route,
            target_per_mm: i.kappa_target_per_mm,
            used_per_mm: used,
            relative_to_target: (used[1] - i.kappa_target_per_mm) / i.kappa_target_per_mm,
        },
        analytic: i.analytic.clone(),
        attempts,
        states: Vec::new(),
        memory: Default::default(),
        shape: super::record::ShapeMeasures::measure(
            &sol.mesh,
            p.span,
            sol.cross_section_curvature_per_mm,
            &cls.corners_rad,
        ),
        uncertainty: None,
    };
    Prediction {
        record,
        mesh: sol.mesh,
    }
}
