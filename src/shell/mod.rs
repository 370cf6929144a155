//! The thin-shell solver: predict the actuated shape of a ribbon by minimising the paper's
//! energy (eq. energy) `U = sum_faces area * (E_S + t^2/3 E_B) / S` over an embedding of a
//! triangulated (u, theta) domain, with abar = diag(1, (R+u)^2) and bbar = diag(kappa(u), 0)
//! (eq. abbb).
//!
//! Pipeline: [`mesh`] (structured triangulation) -> [`model`] (reference tensors from edge
//! lengths, DOF layout) -> [`element`] (constant-strain membrane + mid-edge bending with one
//! director angle per edge, [`hinge`] angles, [`dual`] derivatives) -> [`newton`] (projected
//! Newton, sparse Cholesky) -> [`measure`] (lambda, cross-section curvature, facets) ->
//! [`export`] (PLY, OBJ).

pub mod descent;
pub mod dual;
pub mod element;
pub mod export;
pub mod hinge;
pub mod initial;
pub mod measure;
pub mod mesh;
pub mod model;
pub mod newton;

pub use newton::{Convexify, Progress, StopReason, Timings};

use crate::error::{Error, Result};
use crate::spec::{Initial, SolverSettings, Span, Spec};
use crate::theory::latex::LatexCurvature;
use mesh::Mesh;
use model::{Geometry, Model};

/// The reference curvature across the width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kappa {
    /// Constant kappa (PLA, or the target of a spec).
    Constant(f64),
    /// kappa(r = R + u) of a stretched-latex bilayer.
    Latex(LatexCurvature),
}

impl Kappa {
    /// kappa at coordinate u for a ribbon of mid-radius R.
    pub fn at(&self, mid_radius_mm: f64, u_mm: f64) -> f64 {
        match self {
            Kappa::Constant(k) => *k,
            Kappa::Latex(l) => l.kappa_per_mm(mid_radius_mm + u_mm),
        }
    }
}

/// The physical problem: the paper's curved ribbon (eq. abbb).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub mid_radius_mm: f64,
    pub width_mm: f64,
    pub span: Span,
    pub thickness_mm: f64,
    pub poisson: f64,
    pub kappa: Kappa,
}

impl Problem {
    /// From a validated spec: thickness from `ribbon.thickness_mm`, Poisson ratio from
    /// `ribbon.poisson`, kappa the spec's target.
    pub fn from_spec(spec: &Spec) -> Result<Problem> {
        let r = &spec.ribbon;
        let thickness_mm = r.thickness_mm.ok_or_else(|| Error::Missing {
            key: "ribbon.thickness_mm".into(),
            hint: "the shell solver needs the actuated thickness t (mm)".into(),
        })?;
        let poisson = r.poisson.ok_or_else(|| Error::Missing {
            key: "ribbon.poisson".into(),
            hint: "the shell solver needs the Poisson ratio nu in [0, 0.5]".into(),
        })?;
        Ok(Problem {
            mid_radius_mm: r.mid_radius_mm,
            width_mm: r.width_mm,
            span: r.span,
            thickness_mm,
            poisson,
            kappa: Kappa::Constant(r.kappa_per_mm),
        })
    }

    /// The best surface of revolution of this ribbon ([`crate::theory::revolution`]): the
    /// same energy with no mesh, exact for an arc whose ends do not matter. None for a closed
    /// ring, which cannot overcurve.
    pub fn toroidal_state(&self) -> Option<crate::theory::revolution::Revolution> {
        if self.span.is_closed() {
            return None;
        }
        let ribbon = crate::theory::revolution::Ribbon {
            mid_radius_mm: self.mid_radius_mm,
            width_mm: self.width_mm,
            thickness_mm: self.thickness_mm,
            poisson: self.poisson,
        };
        let r = self.mid_radius_mm;
        Some(crate::theory::revolution::toroidal_state(&ribbon, &|u| {
            self.kappa.at(r, u)
        }))
    }

    fn check(&self) -> Result<()> {
        let bad = |k: &str, v: f64, a: &str| Err(Error::invalid(k, v, a));
        if !(self.width_mm.is_finite() && self.width_mm > 0.0) {
            return bad("ribbon.width_mm", self.width_mm, "expected w > 0");
        }
        if !(self.mid_radius_mm.is_finite() && self.mid_radius_mm > 0.5 * self.width_mm) {
            return bad(
                "ribbon.mid_radius_mm",
                self.mid_radius_mm,
                &format!("expected R > w/2 = {}", 0.5 * self.width_mm),
            );
        }
        if !(self.thickness_mm.is_finite() && self.thickness_mm > 0.0) {
            return bad("ribbon.thickness_mm", self.thickness_mm, "expected t > 0");
        }
        if !(0.0..=0.5).contains(&self.poisson) {
            return bad("ribbon.poisson", self.poisson, "expected nu in [0, 0.5]");
        }
        if let Span::Arc { opening_rad } = self.span {
            if !(opening_rad > 0.0 && opening_rad < std::f64::consts::TAU) {
                return bad(
                    "ribbon.opening_deg",
                    opening_rad.to_degrees(),
                    "expected (0, 360)",
                );
            }
        }
        for u in [-0.5 * self.width_mm, 0.0, 0.5 * self.width_mm] {
            let k = self.kappa.at(self.mid_radius_mm, u);
            if !k.is_finite() {
                return bad("ribbon.kappa_per_mm", k, "expected a finite curvature");
            }
        }
        Ok(())
    }
}

/// Solver options (the spec's `[solver]`).
#[derive(Debug, Clone, PartialEq)]
pub struct SolveOptions {
    pub target_triangles: usize,
    pub mesh_size_mm: Option<f64>,
    pub tolerance: f64,
    pub max_iterations: usize,
    pub initial: Initial,
    /// How Newton makes the Hessian PSD away from the minimum.
    pub convexify: Convexify,
    /// Switch to the true Hessian below this relative gradient.
    pub exact_below: f64,
    /// Saddle points left along negative curvature before giving up (0: no Hessian test).
    pub max_saddle_escapes: usize,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions::from(&SolverSettings::default())
    }
}

impl From<&SolverSettings> for SolveOptions {
    fn from(s: &SolverSettings) -> Self {
        let d = newton::NewtonSettings::default();
        SolveOptions {
            target_triangles: s.target_triangles,
            mesh_size_mm: s.mesh_size_mm,
            tolerance: s.tolerance,
            max_iterations: s.max_iterations,
            initial: s.initial,
            convexify: d.convexify,
            exact_below: d.exact_below,
            max_saddle_escapes: d.max_saddle_escapes,
        }
    }
}

/// The dimensionless energy density U = 8 (1 - nu^2) / (Y t S) E, split in two.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Energy {
    pub stretching: f64,
    pub bending: f64,
    pub total: f64,
}

/// The actuated mesh.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatedMesh {
    #[serde(rename = "positions_mm")]
    pub positions: Vec<[f64; 3]>,
    pub faces: Vec<[usize; 3]>,
    /// (u, theta) of each vertex.
    pub coords: Vec<[f64; 2]>,
    /// E_S per face (per unit reference area).
    pub stretching_density: Vec<f64>,
    /// t^2/3 E_B per face.
    pub bending_density: Vec<f64>,
}

/// The result of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub converged: bool,
    pub stop: StopReason,
    pub iterations: usize,
    /// |g| / |g0| (what the tolerance is compared with).
    pub gradient_norm: f64,
    /// |g| of U over the free DOFs.
    pub gradient_norm_absolute: f64,
    pub triangles: usize,
    pub wall_s: f64,
    pub energy: Energy,
    /// lambda (None for rings).
    pub overcurvature: Option<f64>,
    pub cross_section_curvature_per_mm: f64,
    pub facets: Option<usize>,
    /// U after each accepted Newton step, from the initial state on.
    pub energy_history: Vec<f64>,
    /// Steps taken out of saddle points along negative curvature.
    pub saddle_escapes: usize,
    /// Whether the converged state is a strict local minimum (the true Hessian is positive
    /// definite there); None when not converged or not tested.
    pub stable: Option<bool>,
    pub mesh: ActuatedMesh,
    /// The full final state (positions, then one director angle per edge): a warm start.
    pub state: Vec<f64>,
    /// Where the Newton solve's time went.
    pub timings: Timings,
}

/// The mesh and model of a problem (the solve's first step; exposed for tests and tools).
pub fn build_model(problem: &Problem, options: &SolveOptions) -> Result<Model> {
    problem.check()?;
    let closed = problem.span.is_closed();
    let span = problem.span.angle_rad();
    let length = problem.mid_radius_mm * span;
    let (across, along) = mesh::resolution(
        problem.width_mm,
        length,
        options.target_triangles,
        options.mesh_size_mm,
        closed,
    );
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
    let mesh = Mesh::grid(across + 1, nt, [-half_w, half_w], s_range, closed);
    let r = problem.mid_radius_mm;
    let kappa = problem.kappa;
    Ok(Model::new(
        mesh,
        Geometry::Arc { mid_radius_mm: r },
        &move |u| kappa.at(r, u),
        problem.poisson,
        problem.thickness_mm,
    ))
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
    let settings = newton::NewtonSettings {
        tolerance: options.tolerance,
        max_iterations: options.max_iterations,
        convexify: options.convexify,
        exact_below: options.exact_below,
        max_saddle_escapes: options.max_saddle_escapes,
    };
    let res = newton::minimize(model, q0, &fixed, &settings, progress)?;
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
