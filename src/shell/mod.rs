//! The thin-shell solver: predict the actuated shape of a ribbon by minimising the paper's
//! energy (eq. energy) `U = sum_faces area * (E_S + t^2/3 E_B) / S` over an embedding of a
//! triangulated (u, theta) domain, with abar = diag(1, (R+u)^2) and bbar = diag(kappa(u), 0)
//! (eq. abbb).
//!
//! Pipeline: [`mesh`] (structured triangulation; a grid too coarse for the ribbon is refused
//! first, `check`) -> [`model`] (reference tensors from edge lengths, DOF layout) ->
//! [`element`] (constant-strain membrane + mid-edge bending with one director angle per edge,
//! [`hinge`] angles, [`crate::numeric`] derivatives) -> [`newton`] (Newton with a sparse
//! Cholesky) -> [`measure`] (lambda, cross-section curvature, facets) -> [`export`] (PLY,
//! OBJ). [`budget`] estimates a solve's peak memory and time before it
//! runs.
//!
//! The shell has its own types for what it is given ([`Problem`], [`SolveOptions`],
//! [`Initial`], [`Span`]); the spec converts into them, so the solver never reads a spec.

#![warn(missing_docs)]

pub mod budget;
pub(crate) mod check;
pub mod descent;
pub mod element;
pub mod export;
pub mod field;
pub mod grade;
pub mod hinge;
pub mod initial;
pub mod measure;
pub mod mesh;
pub mod model;
pub mod newton;
mod options;
mod problem;
pub mod prolong;
mod solution;

pub use field::{Cell, ReferenceField, FIELD_BINS, TABLE_BANDS};
pub use grade::{Grading, Refinement};
pub use initial::Initial;
pub use newton::{Convexify, Progress, StopReason, Timings};
pub use options::SolveOptions;
pub use problem::{Kappa, Problem, Span};
pub use solution::{ActuatedMesh, Energy, Solution};

use crate::error::{Error, Result};
use mesh::Mesh;
use model::{Geometry, Model};

/// The mesh and model of a problem (the solve's first step; exposed for tests and tools).
pub fn build_model(problem: &Problem, options: &SolveOptions) -> Result<Model> {
    let span = problem.span.angle_rad();
    let corners = initial::corners_rad(options.initial, span, problem.span.is_closed());
    build_model_at(problem, options, &corners)
}

/// The mesh and model of a problem with its columns graded at `corners` (theta, rad) when
/// `options.grading` grades, whatever the initial state.
pub fn build_model_at(problem: &Problem, options: &SolveOptions, corners: &[f64]) -> Result<Model> {
    problem.check()?;
    check::check(problem, options)?;
    let closed = problem.span.is_closed();
    let span = problem.span.angle_rad();
    let length = problem.mid_radius_mm * span;
    let (mut across, mut along) = mesh::resolution(
        problem.width_mm,
        length,
        options.target_triangles,
        options.mesh_size_mm,
        options.min_across,
        closed,
    );
    let graded = matches!(options.grading, Grading::SeedCorners(_)) && !corners.is_empty();
    if graded && options.mesh_size_mm.is_none() {
        // The same budget, spent where a faceted shape needs it: the graded columns free
        // triangles from the sections, and the rolled cross-section takes them.
        let kappa_w = problem.kappa.at(problem.mid_radius_mm, 0.0).abs() * problem.width_mm;
        (across, along) = grade::budget(across, kappa_w, options.target_triangles, closed);
    }
    if 2 * across * along > 5_000_000 {
        return Err(Error::invalid(
            "solver.mesh_size_mm",
            options.mesh_size_mm.unwrap_or(f64::NAN),
            "the mesh would exceed 5 million triangles",
        ));
    }
    let half_w = 0.5 * problem.width_mm;
    let (s_range, nt) = if closed {
        ([0.0, span], along)
    } else {
        ([-0.5 * span, 0.5 * span], along + 1)
    };
    let mesh = match options.grading {
        Grading::Uniform => Mesh::grid(across + 1, nt, [-half_w, half_w], s_range, closed),
        Grading::SeedCorners(refinement) => {
            let us = grade::knots([-half_w, half_w], false, across, &[], 0.0, &refinement);
            let core =
                refinement.core_half_widths * corner_width_mm(problem) / problem.mid_radius_mm;
            let ss = grade::knots(s_range, closed, along, corners, core, &refinement);
            Mesh::tensor(&us, &ss, closed)
        }
    };
    let r = problem.mid_radius_mm;
    let kappa = &problem.kappa;
    let geometry = Geometry::Arc { mid_radius_mm: r };
    let (nu, t) = (problem.poisson, problem.thickness_mm);
    Ok(match kappa.field() {
        // A measured field is sampled face by face in (u, theta).
        Some(field) => {
            let fields = |c: [f64; 2]| {
                let cell = field.at(c[0], c[1]);
                model::Fields {
                    kappa_per_mm: cell.kappa_per_mm,
                    line_rad: cell.line_rad,
                }
            };
            let strain = |c: [f64; 2]| field.at(c[0], c[1]).strain();
            let strain: Option<&dyn Fn([f64; 2]) -> [f64; 3]> = if field.has_strain() {
                Some(&strain)
            } else {
                None
            };
            Model::with_fields(mesh, geometry, &fields, strain, nu, t)
        }
        None => Model::new(mesh, geometry, &move |u| kappa.at(r, u), nu, t),
    })
}

/// The width of a faceted ribbon's corners, `sqrt(t w)`: the boundary layer over which a
/// cross-section rolled to kappa unrolls to turn the tube's axis (bending `t^2 kappa^2`
/// against stretching over the width, "Shape transitions").
pub fn corner_width_mm(problem: &Problem) -> f64 {
    (problem.thickness_mm * problem.width_mm).sqrt()
}

/// Solve a problem.
pub fn solve(problem: &Problem, options: &SolveOptions) -> Result<Solution> {
    solve_with_progress(problem, options, None)
}

/// Solve a problem, reporting each Newton iteration.
pub fn solve_with_progress(
    problem: &Problem,
    options: &SolveOptions,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
) -> Result<Solution> {
    let start = std::time::Instant::now();
    let model = build_model(problem, options)?;
    let kappa_mid = problem.kappa.at(problem.mid_radius_mm, 0.0);
    let q0 = initial::state(
        &model,
        options.initial,
        kappa_mid,
        problem.span.angle_rad(),
        problem.width_mm,
    );
    let theta0 = match problem.span {
        Span::Arc { opening_rad } => Some(opening_rad),
        Span::Closed => None,
    };
    let mut sol = solve_model(&model, q0, options, progress)?;
    let mid = measure::midline(&model, &sol.state);
    sol.overcurvature = theta0.and_then(|t0| measure::overcurvature(&mid, t0));
    sol.wall_s = start.elapsed().as_secs_f64();
    Ok(sol)
}

/// Solve `problem` again from `previous`, solved with `options` on a mesh graded at
/// `previous_corners`, on a mesh graded at `corners` (theta, rad): a faceted state found on
/// equal columns, or with its corners away from where its seed graded the mesh, is re-solved
/// where its own corners are resolved, starting from the previous state carried over
/// ([`prolong`]). The iterations and wall time reported are both solves'.
pub fn solve_regraded(
    problem: &Problem,
    options: &SolveOptions,
    previous: (&Solution, &[f64]),
    corners: &[f64],
    progress: Option<&(dyn Fn(Progress) + Sync)>,
) -> Result<Solution> {
    let (previous, previous_corners) = previous;
    solve_prolonged(
        problem,
        (previous, options, previous_corners),
        &regrading(options),
        corners,
        progress,
    )
}

/// Solve on the mesh of `options` graded at `corners`, starting from `previous`'s state
/// prolonged from the mesh it was solved on (`previous_options` graded at
/// `previous_corners`): a re-grading at the same budget, or a finer mesh of a state already
/// found. Iterations and wall time add to the previous solve's.
pub fn solve_prolonged(
    problem: &Problem,
    previous: (&Solution, &SolveOptions, &[f64]),
    options: &SolveOptions,
    corners: &[f64],
    progress: Option<&(dyn Fn(Progress) + Sync)>,
) -> Result<Solution> {
    let start = std::time::Instant::now();
    let (previous, previous_options, previous_corners) = previous;
    let from = build_model_at(problem, previous_options, previous_corners)?;
    let model = build_model_at(problem, options, corners)?;
    let q0 = prolong::prolong(&from, &previous.state, &model);
    // Converged as far as the previous solve was: relative to its first gradient.
    let warm = SolveOptions {
        reference_gradient: Some(previous.gradient_norm_absolute / previous.gradient_norm),
        ..options.clone()
    };
    let mut sol = solve_model(&model, q0, &warm, progress)?;
    if let Span::Arc { opening_rad } = problem.span {
        let mid = measure::midline(&model, &sol.state);
        sol.overcurvature = measure::overcurvature(&mid, opening_rad);
    }
    sol.iterations += previous.iterations;
    sol.wall_s = previous.wall_s + start.elapsed().as_secs_f64();
    Ok(sol)
}

/// `options` with the columns graded (the default refinement where they were equal).
pub fn regrading(options: &SolveOptions) -> SolveOptions {
    SolveOptions {
        grading: match options.grading {
            Grading::Uniform => Grading::SeedCorners(Refinement::DEFAULT),
            g => g,
        },
        ..options.clone()
    }
}

/// The theta (rad) of the corners `options` grades the mesh at: the initial state's, when
/// the grading is on.
pub fn graded_corners(problem: &Problem, options: &SolveOptions) -> Vec<f64> {
    match options.grading {
        Grading::Uniform => Vec::new(),
        Grading::SeedCorners(_) => initial::corners_rad(
            options.initial,
            problem.span.angle_rad(),
            problem.span.is_closed(),
        ),
    }
}

/// `q` translated so that its vertices' centroid is the origin. U is translation-invariant,
/// and positions carry a round-off of eps times their size: a 5-degree arc of R = 10 m
/// built about its centre of curvature sits 10^4 mm from the origin though it is 870 mm
/// long, which puts the gradient's round-off floor above the tolerance.
fn centred(model: &Model, mut q: Vec<f64>) -> Vec<f64> {
    let nv = model.vertex_count();
    if nv == 0 {
        return q;
    }
    let mut c = [0.0; 3];
    for p in q[..3 * nv].chunks_exact(3) {
        for k in 0..3 {
            c[k] += p[k];
        }
    }
    let c = c.map(|v| v / nv as f64);
    for p in q[..3 * nv].chunks_exact_mut(3) {
        for k in 0..3 {
            p[k] -= c[k];
        }
    }
    q
}

/// The six DOFs held to remove rigid motion, at the vertex nearest the middle of the midline.
pub fn rigid_fixed(model: &Model, q0: &[f64]) -> Vec<usize> {
    let m = &model.mesh;
    let (i, j) = ((m.nu - 1) / 2, if m.closed { 0 } else { (m.nt - 1) / 2 });
    initial::rigid_fix(q0, m.vertex(i, j), m.vertex(i, j + 1), m.vertex(i + 1, j))
}

/// Minimise the energy of any model from state `q0` (positions then edge angles). The rigid
/// motion is pinned at the vertex nearest the middle of the midline. `overcurvature` is left
/// `None` (it needs the opening angle; [`solve`] fills it).
pub fn solve_model(
    model: &Model,
    q0: Vec<f64>,
    options: &SolveOptions,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
) -> Result<Solution> {
    let start = std::time::Instant::now();
    let m = &model.mesh;
    let q0 = centred(model, q0);
    let fixed = rigid_fixed(model, &q0);
    let res = newton::minimize(model, q0, &fixed, &options.newton(), progress)?;
    let q = &res.state;
    if q.iter().any(|v| !v.is_finite()) {
        return Err(Error::Solver(
            "the solve produced non-finite positions".into(),
        ));
    }
    let dens = model.face_densities(q);
    let (stretching, bending) = model.energy(q);
    let ab: Vec<([f64; 3], [f64; 3])> = dens.iter().map(|d| (d.2, d.3)).collect();
    let bending_density: Vec<f64> = dens.iter().map(|d| d.1).collect();
    let nv = model.vertex_count();
    Ok(Solution {
        converged: res.stop == StopReason::Converged,
        stop: res.stop,
        iterations: res.iterations,
        gradient_norm: res.relative_gradient,
        gradient_norm_absolute: res.gradient_norm,
        triangles: m.faces.len(),
        wall_s: start.elapsed().as_secs_f64(),
        energy: Energy {
            stretching,
            bending,
            total: stretching + bending,
        },
        overcurvature: None,
        cross_section_curvature_per_mm: measure::cross_section_curvature(model, &ab),
        facets: measure::facets(model, &bending_density),
        energy_history: res.energy_history,
        saddle_escapes: res.saddle_escapes,
        stable: res.stable,
        mesh: ActuatedMesh {
            positions: (0..nv)
                .map(|v| [q[3 * v], q[3 * v + 1], q[3 * v + 2]])
                .collect(),
            faces: m.faces.clone(),
            coords: m.coords.clone(),
            stretching_density: dens.iter().map(|d| d.0).collect(),
            bending_density,
        },
        timings: res.timings,
        state: res.state,
    })
}
