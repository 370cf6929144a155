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
