//! One face's energy, gradient and Hessian: constant-strain membrane plus mid-edge bending
//! with one director angle per edge (the "MidedgeAngleTan" family of libshell).
//!
//! **Local DOFs** (21): positions of six vertex slots — the face's own vertices 0, 1, 2 and,
//! in slot 3 + i, the vertex across local edge i (the edge opposite vertex i) — then the
//! three edge angles theta_i. Slots of boundary edges are unused.
//!
//! **Metric** in the basis e1 = x1 - x0, e2 = x2 - x0: `a = [e1.e1, e1.e2, e2.e2]`.
//!
//! **Second fundamental form.** Edge i's director makes angle
//! `phi_i = alpha_i / 2 + sigma_i theta_i` with the face normal, tilted towards the interior
//! normal t_i of the edge, where alpha_i is the bend angle across the edge ([`super::hinge`],
//! 0 on a boundary edge) and sigma_i = +1 / -1 for the edge's first / second face. With the
//! directors normalised to unit normal component (`n + tan(phi) t`) and interpolated
//! linearly between the mid-edges, `d/de1 n = 2 (n0 - n1)`, `d/de2 n = 2 (n0 - n2)` and
//! `b_jk = -dn_j . e_k` give
//!
//! `b = 2 [s0 + s1, s0, s0 + s2]`, `s_i = tan(phi_i) h_i`, `h_i = 2A / |edge i|`.
//!
//! **Energy** (eq. energy, E_S / E_B of the paper): with `M = abar^-1 (a - abar)`,
//! `E_S = nu tr(M)^2 + (1 - nu) tr(M^2)` is a quadratic form `da^T Q da` in the strain
//! components, PSD for nu in [0, 1/2]; the face's share of the dimensionless energy U is
//! `weight * (da^T Q da + t^2/3 db^T Q db)`, weight = reference area / total reference area.

// Dense index arithmetic over the 21 local DOFs reads best as explicit loops.
#![allow(clippy::needless_range_loop)]

use super::hinge::Hinge;
use crate::numeric::{cross3, dot3, norm3, sub3, Dual1, Dual2, Scalar, V3};

/// Local DOF count.
pub const NDOF: usize = 21;

/// What a face evaluation returns besides the energy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HessianKind {
    /// Gradient only.
    None,
    /// Gauss-Newton `J^T Q J`: PSD by construction.
    GaussNewton,
    /// The true Hessian (J^T Q J plus the strains' curvature weighted by the stresses).
    Exact,
}

/// A face's reference data (constant through the solve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaceRef {
    /// Reference area / total reference area.
    pub weight: f64,
    /// The strain quadratic form of eq. energy for this face's abar.
    pub quad: [[f64; 3]; 3],
    /// abar in the (e1, e2) basis: [11, 12, 22].
    pub abar: [f64; 3],
    /// bbar in the (e1, e2) basis.
    pub bbar: [f64; 3],
    /// t^2 / 3, the bending weight (mm^2).
    pub bend_factor: f64,
}

impl FaceRef {
    /// From the reference edge lengths |x0 x1|, |x0 x2|, |x1 x2| (exact lengths under the
    /// reference metric, so a flat reference gives zero strain), the components `du` of e1
    /// and e2 along the direction the reference bends (their u differences for eq. abbb's
    /// radial bending), and kappa at the centroid:
    /// `abar = [l01^2, (l01^2 + l02^2 - l12^2)/2, l02^2]`, `bbar = J^T diag(kappa, 0) J`.
    pub fn new(
        lengths: [f64; 3],
        du: [f64; 2],
        kappa_per_mm: f64,
        poisson: f64,
        thickness_mm: f64,
    ) -> FaceRef {
        let [l01, l02, l12] = lengths;
        let abar = [
            l01 * l01,
            0.5 * (l01 * l01 + l02 * l02 - l12 * l12),
            l02 * l02,
        ];
        let bbar = [
            kappa_per_mm * du[0] * du[0],
            kappa_per_mm * du[0] * du[1],
            kappa_per_mm * du[1] * du[1],
        ];
        FaceRef {
            weight: 0.5 * (abar[0] * abar[2] - abar[1] * abar[1]).max(0.0).sqrt(),
            quad: quad_form(abar, poisson),
            abar,
            bbar,
            bend_factor: thickness_mm * thickness_mm / 3.0,
        }
    }

    /// The reference area (before normalisation of `weight`).
    pub fn area(&self) -> f64 {
        0.5 * (self.abar[0] * self.abar[2] - self.abar[1] * self.abar[1])
            .max(0.0)
            .sqrt()
    }
}

/// Q with `d^T Q d = nu tr(P D)^2 + (1 - nu) tr(P D P D)`, `P = abar^-1`, D the symmetric
/// matrix [[d0, d1], [d1, d2]]; built by polarisation of the exact quadratic.
pub(crate) fn quad_form(abar: [f64; 3], poisson: f64) -> [[f64; 3]; 3] {
    let det = abar[0] * abar[2] - abar[1] * abar[1];
    let p = [
        [abar[2] / det, -abar[1] / det],
        [-abar[1] / det, abar[0] / det],
    ];
    let f = |d: [f64; 3]| {
        let dm = [[d[0], d[1]], [d[1], d[2]]];
        let mut m = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                m[i][j] = p[i][0] * dm[0][j] + p[i][1] * dm[1][j];
            }
        }
        let tr = m[0][0] + m[1][1];
        let tr2 = m[0][0] * m[0][0] + 2.0 * m[0][1] * m[1][0] + m[1][1] * m[1][1];
        poisson * tr * tr + (1.0 - poisson) * tr2
    };
    let unit = |k: usize| {
        let mut d = [0.0; 3];
        d[k] = 1.0;
        d
    };
    let mut q = [[0.0; 3]; 3];
    for k in 0..3 {
        q[k][k] = f(unit(k));
    }
    for k in 0..3 {
        for l in 0..3 {
            if k != l {
                let mut d = unit(k);
                d[l] = 1.0;
                q[k][l] = 0.5 * (f(d) - q[k][k] - q[l][l]);
            }
        }
    }
    q
}

fn qform(q: &[[f64; 3]; 3], d: [f64; 3]) -> f64 {
    let mut s = 0.0;
    for k in 0..3 {
        for l in 0..3 {
            s += d[k] * q[k][l] * d[l];
        }
    }
    s
}

fn qmul(q: &[[f64; 3]; 3], d: [f64; 3]) -> [f64; 3] {
    [
        q[0][0] * d[0] + q[0][1] * d[1] + q[0][2] * d[2],
        q[1][0] * d[0] + q[1][1] * d[1] + q[1][2] * d[2],
        q[2][0] * d[0] + q[2][1] * d[1] + q[2][2] * d[2],
    ]
}

/// A face's current local state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Local {
    /// Slot positions (slots 3..6 ignored on boundary edges).
    pub x: [[f64; 3]; 6],
    /// Edge angles theta_i.
    pub theta: [f64; 3],
    /// sigma_i = +1 (first face of the edge) or -1.
    pub first: [bool; 3],
    /// Edge i has a neighbour face.
    pub interior: [bool; 3],
}

impl Local {
    fn sigma(&self, i: usize) -> f64 {
        if self.first[i] {
            1.0
        } else {
            -1.0
        }
    }

    /// Slot of each hinge coordinate block (a, b, o_f, o_g) of edge i, as its first face
    /// orders them.
    pub(crate) fn hinge_slots(&self, i: usize) -> [usize; 4] {
        let (p, n) = ((i + 1) % 3, (i + 2) % 3);
        if self.first[i] {
            [p, n, i, 3 + i]
        } else {
            [n, p, 3 + i, i]
        }
    }

    /// The hinge points of edge i in its first face's order.
    pub fn hinge_points(&self, i: usize) -> [[f64; 3]; 4] {
        self.hinge_slots(i).map(|s| self.x[s])
    }
}

/// The metric and altitudes of the face in plain arithmetic: (a, [h0, h1, h2]).
fn metric_f64(x: &[[f64; 3]; 6]) -> ([f64; 3], [f64; 3]) {
    let e1 = sub3(x[1], x[0]);
    let e2 = sub3(x[2], x[0]);
    let a = [dot3(e1, e1), dot3(e1, e2), dot3(e2, e2)];
    let n = norm3(cross3(e1, e2));
    let h = [n / norm3(sub3(e2, e1)), n / norm3(e2), n / norm3(e1)];
    (a, h)
}

/// The face's (stretching, bending) shares of U given the bend angles of its edges.
pub fn energy(local: &Local, alpha: [f64; 3], r: &FaceRef) -> (f64, f64) {
    let (a, h) = metric_f64(&local.x);
    let b = curvature(local, alpha, h);
    strains_energy(a, b, r)
}

/// b in the (e1, e2) basis from the bend angles and altitudes.
fn curvature(local: &Local, alpha: [f64; 3], h: [f64; 3]) -> [f64; 3] {
    let s: [f64; 3] = std::array::from_fn(|i| {
        let al = if local.interior[i] { alpha[i] } else { 0.0 };
        (0.5 * al + local.sigma(i) * local.theta[i]).tan() * h[i]
    });
    [2.0 * (s[0] + s[1]), 2.0 * s[0], 2.0 * (s[0] + s[2])]
}

fn strains_energy(a: [f64; 3], b: [f64; 3], r: &FaceRef) -> (f64, f64) {
    let da = [a[0] - r.abar[0], a[1] - r.abar[1], a[2] - r.abar[2]];
    let db = [b[0] - r.bbar[0], b[1] - r.bbar[1], b[2] - r.bbar[2]];
    (
        r.weight * qform(&r.quad, da),
        r.weight * r.bend_factor * qform(&r.quad, db),
    )
}

/// The face's energy densities (E_S and t^2/3 E_B, per unit reference area) and its b and a
/// in the (e1, e2) basis; used for measurements and output.
pub fn densities(local: &Local, alpha: [f64; 3], r: &FaceRef) -> (f64, f64, [f64; 3], [f64; 3]) {
    let (a, h) = metric_f64(&local.x);
    let b = curvature(local, alpha, h);
    let unit = FaceRef { weight: 1.0, ..*r };
    let (s, bd) = strains_energy(a, b, &unit);
    (s, bd, a, b)
}

/// A face's energy parts, gradient and (optionally) Hessian over its 21 local DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceOut {
    /// The face's share of the stretching energy.
    pub stretching: f64,
    /// The face's share of the bending energy.
    pub bending: f64,
    /// d(stretching + bending) / d(local DOF).
    pub grad: [f64; NDOF],
    /// The Hessian of the kind asked for (full, symmetric).
    pub hess: [[f64; NDOF]; NDOF],
}

impl FaceOut {
    /// All zero: a buffer to evaluate into.
    pub fn zero() -> FaceOut {
        FaceOut {
            stretching: 0.0,
            bending: 0.0,
            grad: [0.0; NDOF],
            hess: [[0.0; NDOF]; NDOF],
        }
    }
}

/// Metric [a11, a12, a22] and altitudes [h0, h1, h2] of the face from e1, e2.
fn metric_kernel<T: Scalar>(d1: V3<T>, d2: V3<T>) -> ([T; 3], [T; 3]) {
    let nn = norm3(cross3(d1, d2));
    (
        [dot3(d1, d1), dot3(d1, d2), dot3(d2, d2)],
        [nn / norm3(sub3(d2, d1)), nn / norm3(d2), nn / norm3(d1)],
    )
}

/// Gradient and Hessian over the face's own 9 vertex coordinates.
type Lifted = ([f64; 9], [[f64; 9]; 9]);

/// Derivatives over (e1, e2) lifted to (x0, x1, x2): d/dx0 = -(d/de1 + d/de2).
fn lift(g6: &[f64; 6], h6: Option<&[[f64; 6]; 6]>) -> Lifted {
    let mut g = [0.0; 9];
    let mut hh = [[0.0; 9]; 9];
    g[3..9].copy_from_slice(g6);
    for r6 in 0..6 {
        g[r6 % 3] -= g6[r6];
    }
    if let Some(h6) = h6 {
        for r6 in 0..6 {
            for s6 in 0..6 {
                let v = h6[r6][s6];
                hh[3 + r6][3 + s6] += v;
                hh[r6 % 3][3 + s6] -= v;
                hh[3 + r6][s6 % 3] -= v;
                hh[r6 % 3][s6 % 3] += v;
            }
        }
    }
    (g, hh)
}

/// Energy, gradient and Hessian of one face. `hinges[i]` must be the hinge of edge i
/// (derivatives in its first face's (a, b, o_f, o_g) order) for interior edges.
pub fn evaluate(
    local: &Local,
    hinges: [Option<&Hinge>; 3],
    r: &FaceRef,
    kind: HessianKind,
) -> FaceOut {
    let mut out = FaceOut::zero();
    evaluate_into(local, hinges, r, kind, &mut out);
    out
}

/// [`evaluate`] writing into `out` (with `HessianKind::None`, `out.hess` is left as it was).
pub(crate) fn evaluate_into(
    local: &Local,
    hinges: [Option<&Hinge>; 3],
    r: &FaceRef,
    kind: HessianKind,
    out: &mut FaceOut,
) {
    let second = kind == HessianKind::Exact;
    let (a, h_v, a_d, h_d) = metric_lifted(local, second);
    let dirs = directors(local, hinges, &h_v, &h_d, second);
    let s = dirs.s;
    let b = [2.0 * (s[0] + s[1]), 2.0 * s[0], 2.0 * (s[0] + s[2])];
    let (stretching, bending) = strains_energy(a, b, r);
    let da = [a[0] - r.abar[0], a[1] - r.abar[1], a[2] - r.abar[2]];
    let db = [b[0] - r.bbar[0], b[1] - r.bbar[1], b[2] - r.bbar[2]];
    let strains = Strains::new(r, da, db, &a_d, &dirs);
    let grad = strains.pull_back();
    if kind != HessianKind::None {
        gauss_newton_into(&mut out.hess, r, &strains);
        if second {
            curvature_terms_into(&mut out.hess, &strains, &dirs.dds, &a_d);
        }
        let hess = &mut out.hess;
        for k in 0..NDOF {
            for l in 0..k {
                hess[k][l] = hess[l][k];
            }
        }
    }
    out.stretching = stretching;
    out.bending = bending;
    out.grad = grad;
}

/// The strain side of a face evaluation: weights, stresses `Q (a - abar)` and
/// `Q (b - bbar)` scaled by them, and the strains' Jacobians.
struct Strains {
    wa: f64,
    wb: f64,
    ga: [f64; 3],
    gb: [f64; 3],
    ja: [[f64; 9]; 3],
    jb: [[f64; NDOF]; 3],
}

impl Strains {
    /// The weighted stresses of residuals `da`, `db` and the strain Jacobians: ja (3 x 9,
    /// positions of own vertices) from the lifted metric `a_d`, jb (3 x 21) from the directors.
    fn new(
        r: &FaceRef,
        da: [f64; 3],
        db: [f64; 3],
        a_d: &[Lifted; 3],
        dirs: &Directors,
    ) -> Strains {
        let wa = 2.0 * r.weight;
        let wb = 2.0 * r.weight * r.bend_factor;
        Strains {
            wa,
            wb,
            ga: qmul(&r.quad, da).map(|v| wa * v),
            gb: qmul(&r.quad, db).map(|v| wb * v),
            ja: std::array::from_fn(|k| a_d[k].0),
            jb: bending_jacobian(&dirs.ds),
        }
    }

    /// `J^T` applied to the weighted stresses: the face gradient `ja^T ga + jb^T gb`.
    fn pull_back(&self) -> [f64; NDOF] {
        let (ga, gb, ja, jb) = (&self.ga, &self.gb, &self.ja, &self.jb);
        std::array::from_fn(|k| {
            let mut v = gb[0] * jb[0][k] + gb[1] * jb[1][k] + gb[2] * jb[2][k];
            if k < 9 {
                v += ga[0] * ja[0][k] + ga[1] * ja[1][k] + ga[2] * ja[2][k];
            }
            v
        })
    }
}

/// The face's strains (a, b) in its (e1, e2) basis given the bend angles of its edges.
pub(crate) fn strains(local: &Local, alpha: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let (a, h) = metric_f64(&local.x);
    (a, curvature(local, alpha, h))
}

/// `J^T W Q (da, db)`: the face gradient with the strain residuals `a - abar`, `b - bbar`
/// replaced by `da`, `db` (the same weights, the Jacobians at `local`). With the second
/// directional derivative of the strains along a Gauss-Newton step it is the right-hand
/// side of that step's geodesic acceleration.
pub(crate) fn pull_back(
    local: &Local,
    hinges: [Option<&Hinge>; 3],
    r: &FaceRef,
    da: [f64; 3],
    db: [f64; 3],
) -> [f64; NDOF] {
    let (_, h_v, a_d, h_d) = metric_lifted(local, false);
    let dirs = directors(local, hinges, &h_v, &h_d, false);
    Strains::new(r, da, db, &a_d, &dirs).pull_back()
}

/// The metric a and altitudes h with their derivatives over (e1, e2), lifted to (x0, x1,
/// x2); second derivatives only when the true Hessian is wanted (`second`).
fn metric_lifted(local: &Local, second: bool) -> ([f64; 3], [f64; 3], [Lifted; 3], [Lifted; 3]) {
    let e1 = sub3(local.x[1], local.x[0]);
    let e2 = sub3(local.x[2], local.x[0]);
    if second {
        let d1: V3<Dual2<6>> = std::array::from_fn(|c| Dual2::var(e1[c], c));
        let d2: V3<Dual2<6>> = std::array::from_fn(|c| Dual2::var(e2[c], 3 + c));
        let (a6, h6) = metric_kernel(d1, d2);
        (
            a6.map(|d| d.v),
            h6.map(|d| d.v),
            std::array::from_fn(|k| lift(&a6[k].g, Some(&a6[k].h))),
            std::array::from_fn(|k| lift(&h6[k].g, Some(&h6[k].h))),
        )
    } else {
        let d1: V3<Dual1<6>> = std::array::from_fn(|c| Dual1::var(e1[c], c));
        let d2: V3<Dual1<6>> = std::array::from_fn(|c| Dual1::var(e2[c], 3 + c));
        let (a6, h6) = metric_kernel(d1, d2);
        (
            a6.map(|d| d.v),
            h6.map(|d| d.v),
            std::array::from_fn(|k| lift(&a6[k].g, None)),
            std::array::from_fn(|k| lift(&h6[k].g, None)),
        )
    }
}

/// `s_i = tan(phi_i) h_i` of the three edges with derivatives over the 21 local DOFs.
struct Directors {
    s: [f64; 3],
    ds: [[f64; NDOF]; 3],
    /// Second derivatives, only for the true Hessian (else empty).
    dds: Vec<[[f64; NDOF]; NDOF]>,
}

fn directors(
    local: &Local,
    hinges: [Option<&Hinge>; 3],
    h_v: &[f64; 3],
    h_d: &[Lifted; 3],
    second: bool,
) -> Directors {
    let mut out = Directors {
        s: [0.0; 3],
        ds: [[0.0; NDOF]; 3],
        dds: if second {
            vec![[[0.0; NDOF]; NDOF]; 3]
        } else {
            Vec::new()
        },
    };
    for i in 0..3 {
        let (phi, gphi, hphi) = director_angle(local, hinges[i], i, second);
        let t = phi.tan();
        let t1 = 1.0 + t * t;
        let t2 = 2.0 * t * t1;
        let hv = h_v[i];
        let (gh, hh) = &h_d[i];
        out.s[i] = t * hv;
        for k in 0..NDOF {
            out.ds[i][k] = t1 * hv * gphi[k] + if k < 9 { t * gh[k] } else { 0.0 };
        }
        if second {
            let m = &mut out.dds[i];
            for k in 0..NDOF {
                let ghk = if k < 9 { gh[k] } else { 0.0 };
                for l in 0..NDOF {
                    let ghl = if l < 9 { gh[l] } else { 0.0 };
                    let mut v = t2 * hv * gphi[k] * gphi[l]
                        + t1 * (gphi[k] * ghl + ghk * gphi[l])
                        + t1 * hv * hphi[k][l];
                    if k < 9 && l < 9 {
                        v += t * hh[k][l];
                    }
                    m[k][l] = v;
                }
            }
        }
    }
    out
}

/// Edge i's director angle `phi_i = alpha_i / 2 + sigma_i theta_i` with its gradient and
/// (when `second`, else empty) Hessian over the 21 local DOFs.
fn director_angle(
    local: &Local,
    hinge: Option<&Hinge>,
    i: usize,
    second: bool,
) -> (f64, [f64; NDOF], Vec<[f64; NDOF]>) {
    let sigma = local.sigma(i);
    let mut gphi = [0.0; NDOF];
    let mut hphi = if second {
        vec![[0.0; NDOF]; NDOF]
    } else {
        Vec::new()
    };
    let mut alpha = 0.0;
    if let (true, Some(hg)) = (local.interior[i], hinge) {
        alpha = hg.angle;
        let slots = local.hinge_slots(i);
        let idx: [usize; 12] = std::array::from_fn(|k| 3 * slots[k / 3] + k % 3);
        for k in 0..12 {
            gphi[idx[k]] += 0.5 * hg.grad[k];
            if second {
                for l in 0..12 {
                    hphi[idx[k]][idx[l]] += 0.5 * hg.hess[k][l];
                }
            }
        }
    }
    gphi[18 + i] += sigma;
    (0.5 * alpha + sigma * local.theta[i], gphi, hphi)
}

/// The Jacobian of `b = 2 [s0 + s1, s0, s0 + s2]` over the local DOFs.
fn bending_jacobian(ds: &[[f64; NDOF]; 3]) -> [[f64; NDOF]; 3] {
    let mut jb = [[0.0; NDOF]; 3];
    for k in 0..NDOF {
        jb[0][k] = 2.0 * (ds[0][k] + ds[1][k]);
        jb[1][k] = 2.0 * ds[0][k];
        jb[2][k] = 2.0 * (ds[0][k] + ds[2][k]);
    }
    jb
}

/// The upper triangle of `hess` set to Gauss-Newton `J^T Q J` for both parts.
fn gauss_newton_into(hess: &mut [[f64; NDOF]; NDOF], r: &FaceRef, st: &Strains) {
    let (ja, jb, wa, wb) = (&st.ja, &st.jb, st.wa, st.wb);
    let qja: [[f64; 9]; 3] = std::array::from_fn(|m| {
        std::array::from_fn(|k| {
            r.quad[m][0] * ja[0][k] + r.quad[m][1] * ja[1][k] + r.quad[m][2] * ja[2][k]
        })
    });
    let qjb: [[f64; NDOF]; 3] = std::array::from_fn(|m| {
        std::array::from_fn(|k| {
            r.quad[m][0] * jb[0][k] + r.quad[m][1] * jb[1][k] + r.quad[m][2] * jb[2][k]
        })
    });
    for k in 0..NDOF {
        for l in k..NDOF {
            let mut v = wb * (jb[0][k] * qjb[0][l] + jb[1][k] * qjb[1][l] + jb[2][k] * qjb[2][l]);
            if k < 9 && l < 9 {
                v += wa * (ja[0][k] * qja[0][l] + ja[1][k] * qja[1][l] + ja[2][k] * qja[2][l]);
            }
            hess[k][l] = v;
        }
    }
}

/// Adds to the upper triangle of `hess` the strains' curvature weighted by the stresses,
/// which turns Gauss-Newton into the true Hessian.
fn curvature_terms_into(
    hess: &mut [[f64; NDOF]; NDOF],
    st: &Strains,
    dds: &[[[f64; NDOF]; NDOF]],
    a_d: &[Lifted; 3],
) {
    let (ga, gb) = (&st.ga, &st.gb);
    let c0 = 2.0 * (gb[0] + gb[1] + gb[2]);
    let (c1, c2) = (2.0 * gb[0], 2.0 * gb[2]);
    for k in 0..NDOF {
        for l in k..NDOF {
            let mut v = c0 * dds[0][k][l] + c1 * dds[1][k][l] + c2 * dds[2][k][l];
            if k < 9 && l < 9 {
                v += ga[0] * a_d[0].1[k][l] + ga[1] * a_d[1].1[k][l] + ga[2] * a_d[2].1[k][l];
            }
            hess[k][l] += v;
        }
    }
}
