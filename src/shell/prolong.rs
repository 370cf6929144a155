//! Prolongation of a state between two meshes of the same coordinate domain: a solve on a
//! coarse mesh warm-starts the solve on the target mesh (coarse-to-fine continuation).

use super::model::Model;

/// Where `x` falls in the sorted knots `k`: the cell index and the fraction across it
/// (clamped to the end cells). For a periodic axis `period` is the coordinate span and
/// the last cell joins the last knot to the first.
fn locate(k: &[f64], x: f64, period: Option<f64>) -> (usize, usize, f64) {
    let n = k.len();
    if let Some(p) = period {
        let x = k[0] + (x - k[0]).rem_euclid(p);
        let i = k.partition_point(|&v| v <= x).saturating_sub(1);
        let next = if i + 1 < n { k[i + 1] } else { k[0] + p };
        let f = (x - k[i]) / (next - k[i]);
        return (i, (i + 1) % n, f.clamp(0.0, 1.0));
    }
    let i = k.partition_point(|&v| v <= x).saturating_sub(1).min(n - 2);
    let f = (x - k[i]) / (k[i + 1] - k[i]);
    (i, i + 1, f.clamp(0.0, 1.0))
}

/// The state of `coarse` (`q`) carried onto `fine`: each fine vertex gets the bilinear
/// interpolation of the coarse grid positions at its (u, theta), and the edge director
/// angles start at zero (the director of the averaged normals), which Newton corrects in a
/// few iterations. Both models must grid the same coordinate domain.
pub fn prolong(coarse: &Model, q: &[f64], fine: &Model) -> Vec<f64> {
    let cm = &coarse.mesh;
    let us: Vec<f64> = (0..cm.nu).map(|i| cm.coords[i][0]).collect();
    let ss: Vec<f64> = (0..cm.nt).map(|j| cm.coords[j * cm.nu][1]).collect();
    let period = cm.closed.then(|| {
        let step = ss.get(1).map_or(0.0, |s1| s1 - ss[0]);
        step * cm.nt as f64
    });
    let mut out = fine.flat_state();
    for (v, c) in fine.mesh.coords.iter().enumerate() {
        let (i0, i1, fu) = locate(&us, c[0], None);
        let (j0, j1, fs) = locate(&ss, c[1], period);
        let at = |i: usize, j: usize, k: usize| q[3 * (j * cm.nu + i) + k];
        for k in 0..3 {
            let lo = (1.0 - fu) * at(i0, j0, k) + fu * at(i1, j0, k);
            let hi = (1.0 - fu) * at(i0, j1, k) + fu * at(i1, j1, k);
            out[3 * v + k] = (1.0 - fs) * lo + fs * hi;
        }
    }
    out
}
