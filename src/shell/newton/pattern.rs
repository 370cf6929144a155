//! The sparsity pattern of the free-DOF Hessian and the scatter of per-face gradients and
//! Hessians into it.

use super::super::element::NDOF;
use super::super::mesh::NONE;
use super::super::model::{Model, Workspace};
use faer::sparse::SymbolicSparseColMat;

/// The sparsity pattern of the free-DOF Hessian (upper triangle, CSC) and, per face, the
/// value slot of each local (k, l >= k) pair.
pub(crate) struct Pattern {
    pub(crate) n: usize,
    pub(crate) col_ptr: Vec<usize>,
    pub(crate) row_idx: Vec<usize>,
    face_pos: Vec<[u32; NDOF * NDOF]>,
    pub(crate) diag_pos: Vec<usize>,
}

impl Pattern {
    /// The pattern of `model`'s faces over the free DOFs (`free_of[g]`: the free index of
    /// global DOF g, or NONE when held), `n` of them.
    pub(crate) fn new(model: &Model, free_of: &[usize], n: usize) -> Pattern {
        let (col_ptr, row_idx) = columns(&model.face_dofs, free_of, n);
        let find = |r: usize, c: usize| -> usize {
            let rows = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            col_ptr[c]
                + rows
                    .binary_search(&r)
                    .expect("pattern holds every face pair")
        };
        let face_pos = model
            .face_dofs
            .iter()
            .map(|dofs| {
                let mut pos = [u32::MAX; NDOF * NDOF];
                for k in 0..NDOF {
                    for l in k..NDOF {
                        let (gk, gl) = (dofs[k], dofs[l]);
                        if gk == NONE || gl == NONE {
                            continue;
                        }
                        let (fk, fl) = (free_of[gk], free_of[gl]);
                        if fk != NONE && fl != NONE {
                            pos[k * NDOF + l] = find(fk.min(fl), fk.max(fl)) as u32;
                        }
                    }
                }
                pos
            })
            .collect();
        let diag_pos = (0..n).map(|i| find(i, i)).collect();
        Pattern {
            n,
            col_ptr,
            row_idx,
            face_pos,
            diag_pos,
        }
    }

    /// The pattern as faer's symbolic matrix.
    pub(crate) fn symbolic(&self) -> SymbolicSparseColMat<usize> {
        SymbolicSparseColMat::new_checked(
            self.n,
            self.n,
            self.col_ptr.clone(),
            None,
            self.row_idx.clone(),
        )
    }

    /// Mean |diagonal| of `values`: the scale of the shifts tried on the diagonal.
    pub(crate) fn mean_diagonal(&self, values: &[f64]) -> f64 {
        self.diag_pos.iter().map(|&p| values[p].abs()).sum::<f64>() / self.n as f64
    }

    /// Scatter the per-face gradients (and, given `values`, Hessians) of `ws` into the
    /// free-DOF system, serially in face order so the sums are reproducible; returns |g|.
    pub(crate) fn scatter(
        &self,
        model: &Model,
        free_of: &[usize],
        ws: &Workspace,
        g: &mut [f64],
        mut values: Option<&mut [f64]>,
    ) -> f64 {
        g.iter_mut().for_each(|v| *v = 0.0);
        for (f, o) in ws.faces.iter().enumerate() {
            let dofs = &model.face_dofs[f];
            let pos = &self.face_pos[f];
            for k in 0..NDOF {
                let gk = dofs[k];
                if gk == NONE || free_of[gk] == NONE {
                    continue;
                }
                g[free_of[gk]] += o.grad[k];
                if let Some(vals) = values.as_deref_mut() {
                    for l in k..NDOF {
                        let p = pos[k * NDOF + l];
                        if p != u32::MAX {
                            vals[p as usize] += o.hess[k][l];
                        }
                    }
                }
            }
        }
        g.iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    /// y = H x for the symmetric matrix whose upper triangle `values` holds.
    pub(crate) fn sym_matvec(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.n {
            let range = self.col_ptr[c]..self.col_ptr[c + 1];
            for (&r, &v) in self.row_idx[range.clone()].iter().zip(&values[range]) {
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
    }
}

#[cfg(test)]
impl Pattern {
    /// A diagonal pattern of `n` DOFs and no faces, for tests of the matrix kernels.
    pub(crate) fn diagonal(n: usize) -> Pattern {
        Pattern {
            n,
            col_ptr: (0..=n).collect(),
            row_idx: (0..n).collect(),
            face_pos: Vec::new(),
            diag_pos: (0..n).collect(),
        }
    }
}

/// The upper-triangle rows of each column (CSC `col_ptr`, `row_idx`), sorted and
/// deduplicated per column: many small sorts are much cheaper than one sort of every face
/// pair.
pub(crate) fn columns(
    face_dofs: &[[usize; NDOF]],
    free_of: &[usize],
    n: usize,
) -> (Vec<usize>, Vec<usize>) {
    let mut cols: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    for dofs in face_dofs {
        let fr: Vec<usize> = dofs
            .iter()
            .filter(|&&g| g != NONE && free_of[g] != NONE)
            .map(|&g| free_of[g])
            .collect();
        for &c in &fr {
            cols[c].extend(fr.iter().copied().filter(|&r| r < c));
        }
    }
    let mut col_ptr = vec![0usize; n + 1];
    let mut row_idx = Vec::new();
    for (c, rows) in cols.iter_mut().enumerate() {
        rows.sort_unstable();
        rows.dedup();
        row_idx.extend_from_slice(rows);
        col_ptr[c + 1] = row_idx.len();
    }
    (col_ptr, row_idx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_hold_each_coupled_pair_once_with_the_diagonal() {
        // Two faces sharing DOFs 1 and 2; DOF 3 is held; the rest of the slots unused.
        let mut a = [NONE; NDOF];
        a[..3].copy_from_slice(&[0, 1, 2]);
        let mut b = [NONE; NDOF];
        b[..3].copy_from_slice(&[1, 2, 3]);
        let free_of = [0, 1, 2, NONE];
        let (col_ptr, row_idx) = columns(&[a, b], &free_of, 3);
        assert_eq!(col_ptr, vec![0, 1, 3, 6]);
        assert_eq!(row_idx, vec![0, 0, 1, 0, 1, 2]);
    }
}
