//! The discrete energy of a whole mesh: reference tensors per face, the global DOF layout
//! (3 coordinates per vertex, then one angle per edge) and parallel evaluation.
//!
//! Reference tensors come from **lengths**: each face's abar is built from the exact
//! distances between its vertices in the flat reference embedding (chords of the flat arc
//! `(R+u)(cos theta, sin theta)`), which is an isometric embedding of the paper's metric
//! `diag(1, (R+u)^2)` (eq. abbb). Evaluating the metric at the centroid instead would leave
//! spurious shear in the reference. bbar = diag(kappa(u), 0) (eq. abbb) is pulled back
//! through the coordinate Jacobian of the face's edge vectors; a measured field
//! ([`super::field`]) bends each face along its lines instead, bbar = kappa d d^T, and
//! stretches each edge by its in-plane strain at the edge's midpoint.
//!
//! Parallel evaluation is deterministic: per-edge and per-face results are computed in
//! parallel into vectors in index order, and every sum runs serially in that order.

use super::element::{self, FaceOut, FaceRef, HessianKind, Local, NDOF};
use super::hinge::{self, Hinge};
use super::mesh::{Mesh, NONE};
use rayon::prelude::*;

/// The flat reference embedding of the coordinate domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// The paper's curved ribbon: second coordinate theta (rad), point `(R+u)(cos, sin)`.
    Arc {
        /// R, the midline's radius.
        mid_radius_mm: f64,
    },
    /// A straight strip (R -> infinity): second coordinate is arclength s (mm), point (u, s).
    Straight,
}

impl Geometry {
    /// The flat reference position of coordinates (u, s).
    pub fn point(&self, c: [f64; 2]) -> [f64; 3] {
        match *self {
            Geometry::Arc { mid_radius_mm } => {
                let r = mid_radius_mm + c[0];
                [r * c[1].cos(), r * c[1].sin(), 0.0]
            }
            Geometry::Straight => [c[0], c[1], 0.0],
        }
    }

    /// The reference distance between two coordinate points (exact, and free of the
    /// cancellation that subtracting two far-from-origin points would suffer).
    pub fn distance(&self, p: [f64; 2], q: [f64; 2]) -> f64 {
        match *self {
            Geometry::Arc { mid_radius_mm } => {
                let (r1, r2) = (mid_radius_mm + p[0], mid_radius_mm + q[0]);
                let s = (0.5 * (p[1] - q[1])).sin();
                ((r1 - r2) * (r1 - r2) + 4.0 * r1 * r2 * s * s).sqrt()
            }
            Geometry::Straight => ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt(),
        }
    }

    /// The coordinate difference q - p, its second component taken the short way round
    /// (a ring's seam joins theta near 2 pi to theta near 0, as in `distance`).
    fn delta(&self, p: [f64; 2], q: [f64; 2]) -> [f64; 2] {
        let dt = q[1] - p[1];
        match *self {
            Geometry::Arc { .. } => [
                q[0] - p[0],
                dt - std::f64::consts::TAU * (dt / std::f64::consts::TAU).round(),
            ],
            Geometry::Straight => [q[0] - p[0], dt],
        }
    }

    /// The (radial, hoop) components in mm of the coordinate step `d` at coordinate u.
    fn physical(&self, u_mm: f64, d: [f64; 2]) -> [f64; 2] {
        match *self {
            Geometry::Arc { mid_radius_mm } => [d[0], (mid_radius_mm + u_mm) * d[1]],
            Geometry::Straight => d,
        }
    }

    /// The factor by which the strain `[e_r, e_h, e_rh]` (along u, along the second
    /// coordinate, and their shear) stretches the segment p-q: `|(I + E) v| / |v|` for the
    /// segment's physical vector v at its midpoint.
    pub(crate) fn stretch(&self, p: [f64; 2], q: [f64; 2], strain: [f64; 3]) -> f64 {
        let [du, ds] = self.physical(0.5 * (p[0] + q[0]), self.delta(p, q));
        let [er, eh, erh] = strain;
        let (a, b) = ((1.0 + er) * du + erh * ds, erh * du + (1.0 + eh) * ds);
        let l2 = du * du + ds * ds;
        if l2 > 0.0 {
            ((a * a + b * b) / l2).sqrt()
        } else {
            1.0
        }
    }
}

/// The reference fields at one point of the coordinate domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fields {
    /// Curvature along the line direction.
    pub kappa_per_mm: f64,
    /// The line direction's angle from u (the radial), towards the second coordinate.
    pub line_rad: f64,
}

/// Buffers reused across evaluations.
#[derive(Debug, Clone, Default)]
pub(crate) struct Workspace {
    /// Per-face results of the last evaluation.
    pub faces: Vec<FaceOut>,
    hinges: Vec<Option<Hinge>>,
}

/// A mesh with its reference tensors: everything needed to evaluate the energy.
#[derive(Debug, Clone)]
pub struct Model {
    /// The triangulated (u, second coordinate) domain.
    pub mesh: Mesh,
    /// How coordinates map to the flat reference plane.
    pub geometry: Geometry,
    /// Each face's reference tensors and weights.
    pub refs: Vec<FaceRef>,
    /// Total reference area S (mm^2).
    pub total_area_mm2: f64,
    /// Global DOF of each face's 21 local DOFs (`NONE` for unused boundary slots).
    pub face_dofs: Vec<[usize; NDOF]>,
    /// Per edge: (a, b, o_f, o_g) vertices, or None on the boundary.
    pub hinge_vertices: Vec<Option<[usize; 4]>>,
}

impl Model {
    /// Build the reference data. `kappa(u)` is the reference curvature at coordinate u.
    pub fn new(
        mesh: Mesh,
        geometry: Geometry,
        kappa: &dyn Fn(f64) -> f64,
        poisson: f64,
        thickness_mm: f64,
    ) -> Model {
        let fields = |c: [f64; 2]| Fields {
            kappa_per_mm: kappa(c[0]),
            line_rad: 0.0,
        };
        Self::with_fields(mesh, geometry, &fields, None, poisson, thickness_mm)
    }

    /// [`Model::new`] on a mid-surface that shrinks in its plane: `strain(u)` = (e_r, e_h),
    /// the strain along u and along the ribbon, so that the reference metric is
    /// `diag((1+e_r)^2, (1+e_h)^2 (R+u)^2)` (for a ring, e_h != e_r is an angular excess or
    /// deficit). Each edge length of the flat embedding is stretched by the metric's ratio
    /// along that edge at its midpoint, so abar still comes from lengths.
    pub fn with_strain(
        mesh: Mesh,
        geometry: Geometry,
        kappa: &dyn Fn(f64) -> f64,
        strain: &dyn Fn(f64) -> [f64; 2],
        poisson: f64,
        thickness_mm: f64,
    ) -> Model {
        let fields = |c: [f64; 2]| Fields {
            kappa_per_mm: kappa(c[0]),
            line_rad: 0.0,
        };
        let strain = |c: [f64; 2]| {
            let [er, eh] = strain(c[0]);
            [er, eh, 0.0]
        };
        Self::with_fields(
            mesh,
            geometry,
            &fields,
            Some(&strain),
            poisson,
            thickness_mm,
        )
    }

    /// The reference data of fields that vary over the coordinate domain: `fields(u, s)`
    /// at each face's centroid (bbar = kappa d d^T along the line direction d) and, when
    /// given, the in-plane strain `[e_r, e_h, e_rh]` at each edge's midpoint (abar from
    /// the stretched lengths, as in [`Model::with_strain`]).
    pub fn with_fields(
        mesh: Mesh,
        geometry: Geometry,
        fields: &dyn Fn([f64; 2]) -> Fields,
        strain: Option<&dyn Fn([f64; 2]) -> [f64; 3]>,
        poisson: f64,
        thickness_mm: f64,
    ) -> Model {
        let length = |p: [f64; 2], q: [f64; 2]| {
            let l = geometry.distance(p, q);
            match strain {
                Some(e) => {
                    let d = geometry.delta(p, q);
                    let mid = [0.5 * (p[0] + q[0]), p[1] + 0.5 * d[1]];
                    l * geometry.stretch(p, q, e(mid))
                }
                None => l,
            }
        };
        let mut refs: Vec<FaceRef> = mesh
            .faces
            .iter()
            .map(|&[v0, v1, v2]| {
                let (c0, c1, c2) = (mesh.coords[v0], mesh.coords[v1], mesh.coords[v2]);
                let lengths = [length(c0, c1), length(c0, c2), length(c1, c2)];
                // Edge vectors taken the short way, so a face across a ring's seam has
                // its centroid (and its line direction) where the face is.
                let (d1, d2) = (geometry.delta(c0, c1), geometry.delta(c0, c2));
                let centroid = [(c0[0] + c1[0] + c2[0]) / 3.0, c0[1] + (d1[1] + d2[1]) / 3.0];
                let f = fields(centroid);
                // bbar = kappa (e_i . d)(e_j . d): with radial lines (line_rad = 0) the
                // components along d are exactly the du of eq. abbb's diag(kappa, 0).
                let (cos, sin) = (f.line_rad.cos(), f.line_rad.sin());
                let along = |d: [f64; 2]| {
                    if f.line_rad == 0.0 {
                        return d[0];
                    }
                    let [r, h] = geometry.physical(centroid[0], d);
                    cos * r + sin * h
                };
                let du = [along(d1), along(d2)];
                FaceRef::new(lengths, du, f.kappa_per_mm, poisson, thickness_mm)
            })
            .collect();
        let total: f64 = refs.iter().map(|r| r.area()).sum();
        for r in &mut refs {
            r.weight = r.area() / total;
        }
        let nv = mesh.vertex_count();
        let face_dofs = (0..mesh.faces.len())
            .map(|f| {
                let mut d = [NONE; NDOF];
                for slot in 0..6 {
                    let v = if slot < 3 {
                        mesh.faces[f][slot]
                    } else {
                        mesh.face_opposite[f][slot - 3]
                    };
                    if v != NONE {
                        for c in 0..3 {
                            d[3 * slot + c] = 3 * v + c;
                        }
                    }
                }
                for i in 0..3 {
                    d[18 + i] = 3 * nv + mesh.face_edges[f][i];
                }
                d
            })
            .collect();
        let hinge_vertices = (0..mesh.edges.len())
            .map(|e| {
                let [f, g] = mesh.edge_faces[e];
                if g == NONE {
                    return None;
                }
                let [a, b] = mesh.edges[e];
                let opp = |face: usize| {
                    mesh.faces[face]
                        .iter()
                        .copied()
                        .find(|&v| v != a && v != b)
                        .expect("a face has a vertex off each of its edges")
                };
                Some([a, b, opp(f), opp(g)])
            })
            .collect();
        Model {
            mesh,
            geometry,
            refs,
            total_area_mm2: total,
            face_dofs,
            hinge_vertices,
        }
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }

    /// DOF count: 3 per vertex + 1 per edge.
    pub fn dof_count(&self) -> usize {
        3 * self.vertex_count() + self.mesh.edges.len()
    }

    /// The flat reference state (positions of the flat embedding, zero edge angles).
    pub fn flat_state(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.dof_count()];
        for (v, c) in self.mesh.coords.iter().enumerate() {
            q[3 * v..3 * v + 3].copy_from_slice(&self.geometry.point(*c));
        }
        q
    }

    fn position(q: &[f64], v: usize) -> [f64; 3] {
        [q[3 * v], q[3 * v + 1], q[3 * v + 2]]
    }

    /// Face f's local state.
    pub fn local(&self, q: &[f64], f: usize) -> Local {
        let m = &self.mesh;
        let mut x = [[0.0; 3]; 6];
        let mut interior = [false; 3];
        for slot in 0..3 {
            x[slot] = Self::position(q, m.faces[f][slot]);
            let o = m.face_opposite[f][slot];
            if o != NONE {
                x[3 + slot] = Self::position(q, o);
                interior[slot] = true;
            }
        }
        let nv = self.vertex_count();
        Local {
            x,
            theta: std::array::from_fn(|i| q[3 * nv + m.face_edges[f][i]]),
            first: m.face_first[f],
            interior,
        }
    }

    fn hinge_points(q: &[f64], hv: [usize; 4]) -> [[f64; 3]; 4] {
        hv.map(|v| Self::position(q, v))
    }

    /// Bend angle of every edge (0 on the boundary).
    pub(crate) fn edge_angles(&self, q: &[f64]) -> Vec<f64> {
        self.hinge_vertices
            .par_iter()
            .map(|hv| match hv {
                Some(hv) => {
                    let [a, b, of, og] = Self::hinge_points(q, *hv);
                    hinge::angle(a, b, of, og)
                }
                None => 0.0,
            })
            .collect()
    }

    fn face_alphas(&self, angles: &[f64], f: usize) -> [f64; 3] {
        std::array::from_fn(|i| angles[self.mesh.face_edges[f][i]])
    }

    /// Per-face (stretching, bending) shares of U.
    pub(crate) fn face_energies(&self, q: &[f64]) -> Vec<(f64, f64)> {
        let angles = self.edge_angles(q);
        (0..self.mesh.faces.len())
            .into_par_iter()
            .map(|f| {
                element::energy(
                    &self.local(q, f),
                    self.face_alphas(&angles, f),
                    &self.refs[f],
                )
            })
            .collect()
    }

    /// (stretching, bending) parts of the dimensionless energy U.
    pub fn energy(&self, q: &[f64]) -> (f64, f64) {
        self.face_energies(q)
            .iter()
            .fold((0.0, 0.0), |(s, b), &(fs, fb)| (s + fs, b + fb))
    }

    /// Per-face densities (E_S, t^2/3 E_B), and a, b in the face's (e1, e2) basis.
    pub(crate) fn face_densities(&self, q: &[f64]) -> Vec<(f64, f64, [f64; 3], [f64; 3])> {
        let angles = self.edge_angles(q);
        (0..self.mesh.faces.len())
            .into_par_iter()
            .map(|f| {
                element::densities(
                    &self.local(q, f),
                    self.face_alphas(&angles, f),
                    &self.refs[f],
                )
            })
            .collect()
    }

    /// Every face's energy, local gradient and local Hessian of the requested kind.
    pub fn evaluate(&self, q: &[f64], kind: HessianKind) -> Vec<FaceOut> {
        let mut ws = Workspace::default();
        self.evaluate_into(q, kind, &mut ws);
        ws.faces
    }

    /// [`Model::evaluate`] into reused buffers (no per-iteration allocation of the per-edge
    /// hinge derivatives and per-face Hessians).
    pub(crate) fn evaluate_into(&self, q: &[f64], kind: HessianKind, ws: &mut Workspace) {
        self.hinges_into(q, kind == HessianKind::Exact, ws);
        let hinges = &ws.hinges;
        ws.faces.par_iter_mut().enumerate().for_each(|(f, o)| {
            let h = self.face_hinges(hinges, f);
            element::evaluate_into(&self.local(q, f), h, &self.refs[f], kind, o);
        });
    }

    /// Every interior edge's hinge derivatives at `q` (second order when `second`) into
    /// `ws`, and `ws.faces` sized to the mesh.
    fn hinges_into(&self, q: &[f64], second: bool, ws: &mut Workspace) {
        ws.hinges.resize(self.hinge_vertices.len(), None);
        ws.hinges
            .par_iter_mut()
            .zip(self.hinge_vertices.par_iter())
            .for_each(|(h, hv)| {
                *h = hv.map(|hv| {
                    let [a, b, of, og] = Self::hinge_points(q, hv);
                    if second {
                        hinge::hinge(a, b, of, og)
                    } else {
                        hinge::hinge_gradient(a, b, of, og)
                    }
                })
            });
        let nf = self.mesh.faces.len();
        if ws.faces.len() != nf {
            ws.faces.clear();
            ws.faces.resize(nf, FaceOut::zero());
        }
    }

    fn face_hinges<'h>(&self, hinges: &'h [Option<Hinge>], f: usize) -> [Option<&'h Hinge>; 3] {
        std::array::from_fn(|i| hinges[self.mesh.face_edges[f][i]].as_ref())
    }

    /// Every face's strains (a, b) at `q`, in its (e1, e2) basis.
    pub(crate) fn face_strains(&self, q: &[f64]) -> Vec<([f64; 3], [f64; 3])> {
        let angles = self.edge_angles(q);
        (0..self.mesh.faces.len())
            .into_par_iter()
            .map(|f| element::strains(&self.local(q, f), self.face_alphas(&angles, f)))
            .collect()
    }

    /// Each face's [`element::pull_back`] of the strain changes `dr[f]` at `q` into
    /// `ws.faces[f].grad` (the energies and Hessians there are left as they were).
    pub(crate) fn pull_back_into(
        &self,
        q: &[f64],
        dr: &[([f64; 3], [f64; 3])],
        ws: &mut Workspace,
    ) {
        self.hinges_into(q, false, ws);
        let hinges = &ws.hinges;
        ws.faces.par_iter_mut().enumerate().for_each(|(f, o)| {
            let h = self.face_hinges(hinges, f);
            let (da, db) = dr[f];
            o.grad = element::pull_back(&self.local(q, f), h, &self.refs[f], da, db);
        });
    }

    /// The global gradient of U (serial scatter, deterministic).
    pub fn gradient(&self, q: &[f64]) -> Vec<f64> {
        let outs = self.evaluate(q, HessianKind::None);
        let mut g = vec![0.0; self.dof_count()];
        for (f, o) in outs.iter().enumerate() {
            for (k, &d) in self.face_dofs[f].iter().enumerate() {
                if d != NONE {
                    g[d] += o.grad[k];
                }
            }
        }
        g
    }
}
