//! The free-DOF system Newton works on: which DOFs move, the Hessian's pattern and values,
//! its Cholesky, and the Newton direction solved from them.

use super::super::element::HessianKind;
use super::super::mesh::NONE;
use super::super::model::{Model, Workspace};
use super::cholesky::Cholesky;
use super::pattern::Pattern;
use super::timings::{clock, Clocks};
use crate::error::Result;
use faer::sparse::SymbolicSparseColMat;

/// The assembled free-DOF system of a model.
pub(crate) struct System<'m> {
    pub(crate) model: &'m Model,
    /// `free_of[g]`: the free index of global DOF g, NONE when it is held.
    free_of: Vec<usize>,
    /// `free[i]`: the global DOF of free DOF i.
    pub(crate) free: Vec<usize>,
    pub(crate) pattern: Pattern,
    pub(crate) symbolic: SymbolicSparseColMat<usize>,
    pub(crate) chol: Cholesky,
    /// The Hessian's values, upper triangle in `pattern`.
    pub(crate) values: Vec<f64>,
    /// Which Hessian `values` holds for the state last evaluated (None: it is stale).
    pub(crate) hessian: Option<HessianKind>,
    ws: Workspace,
    /// The model's largest coordinate extent (scales the saddle escape and the probe).
    pub(crate) length_mm: f64,
}

impl<'m> System<'m> {
    /// The system of `model` with the DOFs `fixed` held, its pattern analysed once.
    pub(crate) fn new(model: &'m Model, fixed: &[usize]) -> Result<System<'m>> {
        let ndof = model.dof_count();
        let mut free_of = vec![0usize; ndof];
        for &d in fixed {
            free_of[d] = NONE;
        }
        let mut free = Vec::with_capacity(ndof);
        for (d, slot) in free_of.iter_mut().enumerate() {
            if *slot != NONE {
                *slot = free.len();
                free.push(d);
            }
        }
        let pattern = Pattern::new(model, &free_of, free.len());
        let symbolic = pattern.symbolic();
        let chol = Cholesky::new(symbolic.as_ref())?;
        Ok(System {
            model,
            free_of,
            free,
            values: vec![0.0; pattern.row_idx.len()],
            pattern,
            symbolic,
            chol,
            hessian: None,
            ws: Workspace::default(),
            length_mm: model_length_mm(model),
        })
    }

    /// The number of free DOFs.
    pub(crate) fn n(&self) -> usize {
        self.pattern.n
    }

    /// The free-DOF gradient at `q` into `g`; returns |g|.
    pub(crate) fn gradient(&mut self, q: &[f64], g: &mut [f64]) -> f64 {
        self.model.evaluate_into(q, HessianKind::None, &mut self.ws);
        self.hessian = None;
        self.pattern
            .scatter(self.model, &self.free_of, &self.ws, g, None)
    }

    /// The free-DOF gradient into `g` and the Hessian of `kind` into `values`, at `q`;
    /// returns |g|.
    pub(crate) fn assemble(&mut self, q: &[f64], kind: HessianKind, g: &mut [f64]) -> f64 {
        self.model.evaluate_into(q, kind, &mut self.ws);
        self.values.iter_mut().for_each(|v| *v = 0.0);
        self.hessian = Some(kind);
        self.pattern.scatter(
            self.model,
            &self.free_of,
            &self.ws,
            g,
            Some(&mut self.values),
        )
    }

    /// The Newton direction d = -H^-1 g from the assembled Hessian (shifted when it is not
    /// positive definite), its slope g.d, and the shift used. A direction that is not one
    /// of descent (round-off in a nearly singular H) is replaced by -g.
    pub(crate) fn newton_direction(
        &mut self,
        g: &[f64],
        gnorm: f64,
        clocks: &Clocks,
    ) -> Result<(Vec<f64>, f64, f64)> {
        let shift = {
            let _c = clock(&clocks.factorisation);
            let scale = self.pattern.mean_diagonal(&self.values);
            self.chol.factor_shifted(
                self.symbolic.as_ref(),
                &self.pattern.diag_pos,
                &self.values,
                scale,
            )?
        };
        let minus_g: Vec<f64> = g.iter().map(|v| -v).collect();
        let mut d = {
            let _c = clock(&clocks.solve);
            self.chol.solve_vec(&minus_g)
        };
        let mut slope: f64 = d.iter().zip(g).map(|(a, b)| a * b).sum();
        if slope.is_nan() || slope >= 0.0 || d.iter().any(|v| !v.is_finite()) {
            d = minus_g;
            slope = -gnorm * gnorm;
        }
        Ok((d, slope, shift))
    }
}

impl System<'_> {
    /// The geodesic acceleration `a` of the Gauss-Newton step `d` at `q`, from the factor
    /// [`System::newton_direction`] left: `H a = -J^T W r''`, with r'' the second
    /// directional derivative of every face's strains along d (central differences). A
    /// near-isometric step (the rolling of a thin ribbon) stretches its faces only at second
    /// order, which the linearised strains of Gauss-Newton do not see; the path
    /// `q + t d + t^2/2 a` removes that second-order stretch, so much longer steps pass the
    /// line search.
    pub(crate) fn acceleration(&mut self, q: &[f64], d: &[f64]) -> Vec<f64> {
        let largest = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if largest == 0.0 {
            return vec![0.0; d.len()];
        }
        // A probe moving no DOF by more than a small fraction of the model's size: the
        // difference quotient is then the local second derivative, far above round-off.
        let h = ACCELERATION_PROBE * self.length_mm / largest;
        let moved = |sign: f64| {
            let mut out = q.to_vec();
            for (i, &gi) in self.free.iter().enumerate() {
                out[gi] += sign * h * d[i];
            }
            out
        };
        let r0 = self.model.face_strains(q);
        let rp = self.model.face_strains(&moved(1.0));
        let rm = self.model.face_strains(&moved(-1.0));
        let second = |p: [f64; 3], z: [f64; 3], m: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|k| (p[k] - 2.0 * z[k] + m[k]) / (h * h))
        };
        let dr: Vec<([f64; 3], [f64; 3])> = (0..r0.len())
            .map(|f| {
                (
                    second(rp[f].0, r0[f].0, rm[f].0),
                    second(rp[f].1, r0[f].1, rm[f].1),
                )
            })
            .collect();
        self.model.pull_back_into(q, &dr, &mut self.ws);
        let mut rhs = vec![0.0; self.n()];
        self.pattern
            .scatter(self.model, &self.free_of, &self.ws, &mut rhs, None);
        rhs.iter_mut().for_each(|v| *v = -*v);
        self.chol.solve_vec(&rhs)
    }
}

/// The acceleration's difference step: the largest DOF change as a fraction of the model's
/// length.
const ACCELERATION_PROBE: f64 = 1e-5;

/// The model's largest coordinate extent in mm, in its flat state.
fn model_length_mm(model: &Model) -> f64 {
    let q = model.flat_state();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in q[..3 * model.vertex_count()].chunks_exact(3) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max).max(1e-12)
}

#[cfg(test)]
mod tests {
    use super::super::timings::Clocks;
    use super::*;
    use crate::shell::{build_model, Kappa, Problem, SolveOptions, Span};

    /// The largest change of any face's metric between states `q` and `p`, relative to its
    /// size.
    fn stretch(model: &Model, q: &[f64], p: &[f64]) -> f64 {
        let (s0, s1) = (model.face_strains(q), model.face_strains(p));
        s0.iter()
            .zip(&s1)
            .map(|(x, y)| {
                let size = x.0[0].abs() + x.0[2].abs();
                (0..3)
                    .map(|k| (x.0[k] - y.0[k]).abs() / size)
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_acceleration_bends_a_rotation_onto_its_circle() {
        // A straight step along an infinitesimal rotation stretches every face at second
        // order in the step; along q + t d + t^2/2 a the stretch is third order.
        let problem = Problem {
            mid_radius_mm: 30.0,
            width_mm: 10.0,
            span: Span::Arc { opening_rad: 1.0 },
            thickness_mm: 0.5,
            poisson: 0.3,
            kappa: Kappa::Constant(0.1),
        };
        let options = SolveOptions {
            target_triangles: 200,
            ..SolveOptions::default()
        };
        let model = build_model(&problem, &options).unwrap();
        let q = model.flat_state();
        let mut sys = System::new(&model, &[]).unwrap();
        let mut g = vec![0.0; sys.n()];
        let gnorm = sys.assemble(&q, HessianKind::GaussNewton, &mut g);
        sys.newton_direction(&g, gnorm, &Clocks::default()).unwrap();
        // d = omega x x with omega along x: a tilt about an axis in the ribbon's plane.
        let mut d = vec![0.0; sys.n()];
        for v in 0..model.vertex_count() {
            d[3 * v + 1] = -q[3 * v + 2];
            d[3 * v + 2] = q[3 * v + 1];
        }
        let a = sys.acceleration(&q, &d);
        let at = |t: f64, curved: bool| -> Vec<f64> {
            let mut p = q.clone();
            for i in 0..d.len() {
                p[i] += t * d[i] + if curved { 0.5 * t * t * a[i] } else { 0.0 };
            }
            p
        };
        let (t1, t2) = (0.02, 0.01);
        let line = [
            stretch(&model, &q, &at(t1, false)),
            stretch(&model, &q, &at(t2, false)),
        ];
        let curve = [
            stretch(&model, &q, &at(t1, true)),
            stretch(&model, &q, &at(t2, true)),
        ];
        assert!((line[0] / line[1] - 4.0).abs() < 0.2, "line: {line:?}");
        assert!(curve[0] / curve[1] > 6.0, "curve: {curve:?}");
        assert!(
            curve[0] < 0.05 * line[0],
            "curve {curve:?} against line {line:?}"
        );
    }
}
