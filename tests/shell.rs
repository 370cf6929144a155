//! The thin-shell solver: element derivatives against finite differences, exact zero-energy
//! states, relaxation to the compatible cylinder, the half-ring overcurvature cases, monotone
//! energy, determinism and the `predict` CLI output.

// Index loops over local DOFs and grid rows mirror the maths.
#![allow(clippy::needless_range_loop)]

use crate::common;
use ribbonfab::shell::element::{self, FaceRef, HessianKind, Local, NDOF};
use ribbonfab::shell::hinge;
use ribbonfab::shell::mesh::Mesh;
use ribbonfab::shell::model::{Geometry, Model};
use ribbonfab::shell::{self, Kappa, Problem, SolveOptions};
use ribbonfab::spec::Span;
use ribbonfab::theory::revolution;
use std::f64::consts::PI;

/// Deterministic pseudo-random numbers in [-1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A curved, sheared face with three neighbours (or some boundary edges), random angles.
fn random_face(seed: u64, interior: [bool; 3], first: [bool; 3]) -> (Local, FaceRef) {
    let mut r = Lcg(seed);
    let base = [
        [0.0, 0.0, 0.0],
        [1.0, 0.1, 0.0],
        [0.2, 0.9, 0.0],
        [0.9, 1.0, 0.3],    // across edge 0 (x1 x2)
        [-0.6, 0.5, 0.2],   // across edge 1 (x2 x0)
        [0.5, -0.7, -0.25], // across edge 2 (x0 x1)
    ];
    let mut x = base;
    for p in x.iter_mut() {
        for c in p.iter_mut() {
            *c += 0.1 * r.next();
        }
    }
    let theta = [0.2 * r.next(), 0.2 * r.next(), 0.2 * r.next()];
    let reference = FaceRef::new([1.05, 0.93, 1.3], [1.0, 0.3], 0.7, 0.35, 0.4);
    (
        Local {
            x,
            theta,
            first,
            interior,
        },
        reference,
    )
}

fn get(l: &Local, k: usize) -> f64 {
    if k < 18 {
        l.x[k / 3][k % 3]
    } else {
        l.theta[k - 18]
    }
}

fn set(l: &mut Local, k: usize, v: f64) {
    if k < 18 {
        l.x[k / 3][k % 3] = v
    } else {
        l.theta[k - 18] = v
    }
}

fn face_energy(l: &Local, r: &FaceRef) -> f64 {
    let alpha = std::array::from_fn(|i| {
        let [a, b, of, og] = l.hinge_points(i);
        hinge::angle(a, b, of, og)
    });
    let (s, b) = element::energy(l, alpha, r);
    s + b
}

fn face_eval(l: &Local, r: &FaceRef, kind: HessianKind) -> element::FaceOut {
    let hinges: [hinge::Hinge; 3] = std::array::from_fn(|i| {
        let [a, b, of, og] = l.hinge_points(i);
        hinge::hinge(a, b, of, og)
    });
    let h = std::array::from_fn(|i| l.interior[i].then_some(&hinges[i]));
    element::evaluate(l, h, r, kind)
}

/// Max error of the analytic gradient and Hessian against centred differences at step eps.
fn fd_errors(l: &Local, r: &FaceRef, eps: f64) -> (f64, f64) {
    let out = face_eval(l, r, HessianKind::Exact);
    let (mut eg, mut eh) = (0.0f64, 0.0f64);
    for k in 0..NDOF {
        let mut p = *l;
        let mut m = *l;
        set(&mut p, k, get(l, k) + eps);
        set(&mut m, k, get(l, k) - eps);
        let fd = (face_energy(&p, r) - face_energy(&m, r)) / (2.0 * eps);
        eg = eg.max((fd - out.grad[k]).abs());
        let gp = face_eval(&p, r, HessianKind::None).grad;
        let gm = face_eval(&m, r, HessianKind::None).grad;
        for j in 0..NDOF {
            let fd = (gp[j] - gm[j]) / (2.0 * eps);
            eh = eh.max((fd - out.hess[j][k]).abs());
        }
    }
    (eg, eh)
}

#[test]
fn face_gradient_and_hessian_match_finite_differences() {
    let cases = [
        ([true; 3], [true, false, true]),
        ([true, false, true], [false, true, true]),
        ([false, false, true], [true, true, false]),
    ];
    for (seed, (interior, first)) in cases.iter().enumerate() {
        let (l, r) = random_face(7 + seed as u64, *interior, *first);
        let out = face_eval(&l, &r, HessianKind::Exact);
        let scale_g = out.grad.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale_h = out
            .hess
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale_g > 1e-3 && scale_h > 1e-3, "a non-trivial state");
        let (g1, h1) = fd_errors(&l, &r, 1e-3);
        let (g2, h2) = fd_errors(&l, &r, 5e-4);
        eprintln!(
            "case {seed}: |g| {scale_g:e} |H| {scale_h:e} errors {g1:e} {g2:e} {h1:e} {h2:e}"
        );
        assert!(
            g1 < 1e-4 * scale_g && h1 < 1e-4 * scale_h,
            "case {seed}: {g1:e} {h1:e}"
        );
        // Second-order convergence: halving eps divides the error by ~4.
        assert!(
            (g1 / g2) > 3.5 && (g1 / g2) < 4.5,
            "gradient ratio {}",
            g1 / g2
        );
        assert!(
            (h1 / h2) > 3.5 && (h1 / h2) < 4.5,
            "Hessian ratio {}",
            h1 / h2
        );
    }
}

/// The Gauss-Newton Hessian Newton uses away from the minimum must be PSD (its Cholesky
/// then needs no shift), and the true one symmetric (only its upper triangle is assembled).
#[test]
fn gauss_newton_hessian_is_psd_and_exact_is_symmetric() {
    let (l, r) = random_face(3, [true; 3], [true, true, false]);
    let h = face_eval(&l, &r, HessianKind::GaussNewton).hess;
    let m = nalgebra::SMatrix::<f64, NDOF, NDOF>::from_fn(|i, j| h[i][j]);
    let min = m.symmetric_eigen().eigenvalues.min();
    let max = m.symmetric_eigen().eigenvalues.max();
    assert!(min > -1e-10 * max, "min eigenvalue {min}");
    let h = face_eval(&l, &r, HessianKind::Exact).hess;
    for i in 0..NDOF {
        for j in 0..NDOF {
            assert_eq!(h[i][j], h[j][i]);
        }
    }
}

/// Steepest descent (the paper's method, kept for comparison) never raises the energy and
/// lowers the gradient, but crawls: on a small half-ring it is far from Newton's minimum
/// after as many steps as Newton needs iterations times ten.
#[test]
fn descent_lowers_the_energy_but_crawls() {
    let problem = Problem {
        mid_radius_mm: 100.0,
        width_mm: 10.0,
        span: Span::Arc { opening_rad: PI },
        thickness_mm: 0.5,
        poisson: 0.5,
        kappa: Kappa::Constant(0.5 * PI / 10.0),
    };
    let opts = SolveOptions {
        target_triangles: 300,
        ..SolveOptions::default()
    };
    let model = shell::build_model(&problem, &opts).unwrap();
    let q0 = model.flat_state();
    let fixed = shell::rigid_fixed(&model, &q0);
    let total = |q: &[f64]| {
        let (s, b) = model.energy(q);
        s + b
    };
    let mut energies = vec![total(&q0)];
    let mut last_rel = 1.0;
    shell::descent::descend(&model, q0.clone(), &fixed, 200, &mut |_, q, rel| {
        energies.push(total(q));
        last_rel = rel;
        true
    });
    assert_eq!(energies.len(), 201, "every step was accepted");
    assert!(energies.windows(2).all(|w| w[1] <= w[0]), "energy rose");
    assert!(last_rel < 1.0, "gradient not lowered: {last_rel}");
    let newton = shell::solve(&problem, &opts).unwrap();
    assert!(newton.converged && newton.iterations < 20);
    let gap = energies[200] / newton.energy.total;
    assert!(
        gap > 1.1,
        "200 descent steps reached U within {gap} of Newton's"
    );
}

#[test]
fn hinge_angle_sign_and_value() {
    // Face f in z = 0 on the +y side of the edge; g folded up by 30 degrees towards +z
    // (the surface bends towards f's normal): alpha = +30 degrees.
    let a = [0.0, 0.0, 0.0];
    let b = [1.0, 0.0, 0.0];
    let of = [0.5, 1.0, 0.0];
    let t = 30f64.to_radians();
    let og = [0.5, -t.cos(), t.sin()];
    assert!((hinge::angle(a, b, of, og) - t).abs() < 1e-14);
    let down = [0.5, -t.cos(), -t.sin()];
    assert!((hinge::angle(a, b, of, down) + t).abs() < 1e-14);
}

/// A straight strip model: `cells` across, `along` cells of the same size along.
fn strip(across: usize, along: usize, width: f64, kappa: f64) -> Model {
    let h = width / across as f64;
    let len = h * along as f64;
    let mesh = Mesh::grid(
        across + 1,
        along + 1,
        [-0.5 * width, 0.5 * width],
        [-0.5 * len, 0.5 * len],
        false,
    );
    Model::new(mesh, Geometry::Straight, &|_| kappa, 0.4, 0.3)
}

#[test]
fn flat_plate_with_zero_bbar_has_zero_energy_and_gradient() {
    let model = strip(6, 10, 6.0, 0.0);
    let q = model.flat_state();
    let (s, b) = model.energy(&q);
    assert!(s.abs() < 1e-28 && b.abs() < 1e-28, "{s} {b}");
    let g = model.gradient(&q);
    assert!(g.iter().all(|v| v.abs() < 1e-15));
    // Same for the flat arc.
    let p = Problem {
        mid_radius_mm: 30.0,
        width_mm: 5.0,
        span: Span::Arc { opening_rad: 1.0 },
        thickness_mm: 0.2,
        poisson: 0.3,
        kappa: Kappa::Constant(0.0),
    };
    let arc = shell::build_model(
        &p,
        &SolveOptions {
            target_triangles: 400,
            ..Default::default()
        },
    )
    .unwrap();
    let q = arc.flat_state();
    let (s, b) = arc.energy(&q);
    assert!(s < 1e-26 && b < 1e-26, "{s} {b}");
    assert!(arc.gradient(&q).iter().all(|v| v.abs() < 1e-12));
}

/// The discrete compatible state of a strip with bbar = diag(kappa, 0): every grid strip
/// planar (a = abar exactly), consecutive strips turned by 2 atan(kappa h / 2) (so the
/// mid-edge b = 2 tan(alpha/2) / h = kappa exactly), boundary directors tilted by the same
/// half angle. Its polygonal cross-section approximates the circle of radius 1/kappa.
fn prism_state(model: &Model, kappa: f64, h: f64) -> Vec<f64> {
    let m = &model.mesh;
    let beta = 2.0 * (0.5 * kappa * h).atan();
    let mut q = vec![0.0; model.dof_count()];
    let mut xz = vec![[0.0, 0.0]; m.nu];
    for i in 1..m.nu {
        let psi = (i - 1) as f64 * beta;
        xz[i] = [xz[i - 1][0] + h * psi.cos(), xz[i - 1][1] + h * psi.sin()];
    }
    for j in 0..m.nt {
        for i in 0..m.nu {
            let v = m.vertex(i, j);
            q[3 * v..3 * v + 3].copy_from_slice(&[xz[i][0], m.coords[v][1], xz[i][1]]);
        }
    }
    let nv = m.vertex_count();
    for (e, &[a, b]) in m.edges.iter().enumerate() {
        let longitudinal = m.coords[a][0] == m.coords[b][0];
        if m.edge_faces[e][1] == usize::MAX && longitudinal {
            q[3 * nv + e] = 0.5 * beta;
        }
    }
    q
}

#[test]
fn rolled_strip_is_an_exact_zero_energy_state() {
    let (across, width, kappa) = (8, 8.0, PI / 8.0);
    let model = strip(across, 12, width, kappa);
    let q = prism_state(&model, kappa, width / across as f64);
    let (s, b) = model.energy(&q);
    assert!(s < 1e-28 && b < 1e-28, "stretching {s:e}, bending {b:e}");
    let g = model.gradient(&q);
    let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(gmax < 1e-14, "gradient {gmax:e}");
    // The flat strip is far from it.
    let (s0, b0) = model.energy(&model.flat_state());
    assert!(s0 + b0 > 1e-3);
}

/// The energy's prefactors are the paper's (eq. energy): bending a flat-reference strip
/// (bbar = 0) into the discrete cylinder of curvature c gives U = t^2/3 c^2 and no stretching
/// (E_B = nu c^2 + (1 - nu) c^2); a uniform dilation by 1 + s gives abar^-1 (a - abar) = m I
/// with m = (1 + s)^2 - 1, so U = E_S = nu (2m)^2 + (1 - nu) 2 m^2 = 2 (1 + nu) m^2.
#[test]
fn energy_prefactors_match_the_paper() {
    let (across, width, c) = (8, 8.0, PI / 8.0);
    let model = strip(across, 12, width, 0.0);
    let (nu, t) = (0.4, 0.3);
    let (s, b) = model.energy(&prism_state(&model, c, width / across as f64));
    let expect = t * t / 3.0 * c * c;
    assert!(s < 1e-28, "stretching {s:e}");
    assert!(
        (b / expect - 1.0).abs() < 1e-12,
        "U_B = {b:e}, expected {expect:e}"
    );
    let dil = 0.01;
    let mut q = model.flat_state();
    q[..3 * model.vertex_count()]
        .iter_mut()
        .for_each(|x| *x *= 1.0 + dil);
    let (s, b) = model.energy(&q);
    let m = (1.0 + dil) * (1.0 + dil) - 1.0;
    let expect = 2.0 * (1.0 + nu) * m * m;
    assert!(b < 1e-28, "bending {b:e}");
    assert!(
        (s / expect - 1.0).abs() < 1e-12,
        "U_S = {s:e}, expected {expect:e}"
    );
}

/// Consistency of the mid-edge bending for curvature in any direction of the mesh: a flat
/// reference strip (bbar = 0) wrapped isometrically onto a cylinder of curvature c whose axis
/// makes an angle phi with the mesh lines, the directors relaxed (positions held), has
/// U_B -> t^2/3 c^2 and U_S -> 0 under refinement. Measured: U_B is low by 13.9 / 7.1 / 3.6%
/// at 8 / 16 / 32 cells across (first order; the same at phi = 0, 0.3, pi/4, pi/2): the
/// free directors of the boundary edges relax the faces along the free edges (they carry
/// 0.45-0.75 of the exact density) and, less, the rows next to them.
#[test]
fn bending_is_consistent_for_curvature_oblique_to_the_mesh() {
    let (width, c, t) = (4.0, 0.2, 0.3);
    let errors: Vec<f64> = [8usize, 16, 32]
        .iter()
        .map(|&across| {
            let model = strip(across, 2 * across, width, 0.0);
            let phi = 0.6f64;
            let (cp, sp) = (phi.cos(), phi.sin());
            let mut q = vec![0.0; model.dof_count()];
            for (v, co) in model.mesh.coords.iter().enumerate() {
                let (u, s) = (co[0], co[1]);
                let p = u * cp + s * sp;
                let a = -u * sp + s * cp;
                let (x, z) = ((c * p).sin() / c, (1.0 - (c * p).cos()) / c);
                q[3 * v..3 * v + 3].copy_from_slice(&[x * cp - a * sp, x * sp + a * cp, z]);
            }
            let fixed: Vec<usize> = (0..3 * model.vertex_count()).collect();
            let res = shell::newton::minimize(
                &model,
                q,
                &fixed,
                &shell::newton::NewtonSettings {
                    tolerance: 1e-7,
                    ..Default::default()
                },
                None,
            )
            .unwrap();
            let (us, ub) = model.energy(&res.state);
            let expect = t * t / 3.0 * c * c;
            // Edges are chords of the cylinder: strains O((c h)^2), energy O((c h)^4).
            assert!(us < 1e-2 * expect, "stretching {us:e} against {expect:e}");
            (ub / expect - 1.0).abs()
        })
        .collect();
    assert!(errors[2] < 0.05, "U_B off by {:?}", errors);
    for e in errors.windows(2) {
        assert!(
            e[1] < 0.6 * e[0],
            "U_B does not converge at first order: {errors:?}"
        );
    }
}

#[test]
fn straight_strip_relaxes_from_flat_to_the_cylinder() {
    let (across, width, kappa) = (8, 8.0, PI / 8.0);
    let model = strip(across, 24, width, kappa);
    let q0 = model.flat_state();
    let e0 = model.energy(&q0);
    let sol = shell::solve_model(&model, q0, &SolveOptions::default(), None).unwrap();
    assert!(sol.converged, "{:?}", sol.stop);
    assert!(
        sol.energy.total < 1e-12 * (e0.0 + e0.1),
        "U = {:e}",
        sol.energy.total
    );
    assert!((sol.cross_section_curvature_per_mm / kappa - 1.0).abs() < 1e-6);
    // The middle cross-section lies on a circle of radius ~1/kappa (the polygon's
    // circumradius h / (2 sin(beta/2)) differs from 1/kappa by O((kappa h)^2)).
    let m = &model.mesh;
    let j = m.nt / 2;
    let pts: Vec<[f64; 3]> = (0..m.nu)
        .map(|i| sol.mesh.positions[m.vertex(i, j)])
        .collect();
    let h = width / across as f64;
    let beta = 2.0 * (0.5 * kappa * h).atan();
    let circ = h / (2.0 * (0.5 * beta).sin());
    for w in pts.windows(3) {
        let r = circumradius(w[0], w[1], w[2]);
        assert!((r / circ - 1.0).abs() < 1e-5, "{r} vs {circ}");
    }
    // circumradius * kappa = sqrt(1 + (kappa h / 2)^2) -> 1 as h -> 0.
    assert!((circ * kappa - (1.0 + (0.5 * kappa * h).powi(2)).sqrt()).abs() < 1e-12);
}

fn circumradius(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let d = |p: [f64; 3], q: [f64; 3]| {
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let (x, y, z) = (d(a, b), d(b, c), d(c, a));
    let s = 0.5 * (x + y + z);
    let area = (s * (s - x) * (s - y) * (s - z)).sqrt();
    x * y * z / (4.0 * area)
}

/// The benchmark half-ring (R = 100, w = 10, t = 0.5, nu = 0.5, theta0 = pi) at `kappa_w`.
fn half_ring(kappa_w: f64) -> Problem {
    Problem {
        mid_radius_mm: 100.0,
        width_mm: 10.0,
        span: Span::Arc { opening_rad: PI },
        thickness_mm: 0.5,
        poisson: 0.5,
        kappa: Kappa::Constant(kappa_w / 10.0),
    }
}

fn check_history(sol: &shell::Solution) {
    assert!(sol.energy_history.iter().all(|e| e.is_finite()));
    for w in sol.energy_history.windows(2) {
        assert!(
            w[1] <= w[0] * (1.0 + 1e-13),
            "energy rose: {} -> {}",
            w[0],
            w[1]
        );
    }
    assert!(sol.mesh.positions.iter().flatten().all(|v| v.is_finite()));
    assert!(sol
        .mesh
        .bending_density
        .iter()
        .chain(&sol.mesh.stretching_density)
        .all(|v| v.is_finite()));
}

#[test]
fn overcurvature_kappa_w_half_pi() {
    let sol = shell::solve(&half_ring(PI / 2.0), &SolveOptions::default()).unwrap();
    assert_eq!(sol.triangles, 3504);
    assert!(sol.converged);
    let l = sol.overcurvature.unwrap();
    assert!((l / 1.0629 - 1.0).abs() < 0.005, "lambda = {l}");
    // Toroidal: the cross-section keeps ~kappa, no facets.
    assert!((sol.cross_section_curvature_per_mm / (PI / 20.0) - 1.0).abs() < 0.05);
    assert_eq!(sol.facets, None);
    check_history(&sol);
}

/// The shell's lambda against an independent reference that shares none of its
/// discretisation: the minimum of the same energy over surfaces of revolution
/// (`theory::revolution`, 1D, Richardson-extrapolated), exact for an arc long enough that
/// its ends do not matter. Returns the reference and the shell's lambda at ~3500 and ~14000
/// triangles.
fn against_the_surface_of_revolution(kappa_w: f64) -> (f64, f64, f64) {
    let p = half_ring(kappa_w);
    let torus = p.toroidal_state().unwrap();
    assert!(torus.converged);
    let l = |n: usize| {
        let opts = SolveOptions {
            target_triangles: n,
            ..Default::default()
        };
        let sol = shell::solve(&p, &opts).unwrap();
        assert!(sol.converged);
        check_history(&sol);
        sol.overcurvature.unwrap()
    };
    (torus.overcurvature, l(3500), l(14000))
}

/// kappa w = pi/2: the surface of revolution gives 1.06246; the shell is 0.21% above it at
/// 3504 triangles and 0.06% at 14016, converging from above as the mesh refines.
#[test]
fn overcurvature_kappa_w_half_pi_converges_to_the_surface_of_revolution() {
    let (torus, mid, fine) = against_the_surface_of_revolution(PI / 2.0);
    assert!((torus / 1.06246 - 1.0).abs() < 1e-5, "torus {torus}");
    assert!(mid > fine && fine > torus, "{mid} {fine} {torus}");
    assert!((mid / torus - 1.0).abs() < 3e-3, "{mid} vs {torus}");
    assert!((fine / torus - 1.0).abs() < 1e-3, "{fine} vs {torus}");
}

/// The second half-ring case, kappa w = pi: the shell converges from below to the minimum of
/// eq. (energy) over surfaces of revolution as its mesh refines, and that minimum lies below
/// eq. (lambda)'s 4/pi, which keeps only the R >> w hoop stretching. A peer's lower lambda
/// (1.2476) is no minimiser of this energy: the best torus held there has more energy than
/// the free one (it matches a third of the bending weight, t / sqrt 3, instead).
#[test]
fn overcurvature_kappa_w_pi_converges_to_the_surface_of_revolution() {
    let (torus, mid, fine) = against_the_surface_of_revolution(PI);
    assert!((torus / 1.26309 - 1.0).abs() < 1e-5, "torus {torus}");
    assert!(mid < fine && fine < torus, "{mid} {fine} {torus}");
    assert!((mid / torus - 1.0).abs() < 3e-3, "{mid} vs {torus}");
    assert!((fine / torus - 1.0).abs() < 1e-3, "{fine} vs {torus}");
    // The formula's value lies above, the peer's below, each by more than the shell's error.
    assert!(torus < 4.0 / PI * (1.0 - 5e-3));
    assert!(1.2476 < mid * (1.0 - 1e-2));
    let ribbon = revolution::Ribbon {
        mid_radius_mm: 100.0,
        width_mm: 10.0,
        thickness_mm: 0.5,
        poisson: 0.5,
    };
    let k = PI / 10.0;
    let u = |r: revolution::Revolution| r.stretching + r.bending;
    let free = u(revolution::toroidal_state_on(
        &ribbon,
        &|_| k,
        revolution::INTERVALS,
        None,
    ));
    let peer = u(revolution::toroidal_state_on(
        &ribbon,
        &|_| k,
        revolution::INTERVALS,
        Some(1.2476),
    ));
    assert!(peer > free * 1.008, "{peer} vs {free}");
}

/// A closed ring cut from an annulus with 10% excess angle (an "anticone"): the flat state,
/// expanded in the plane, is stationary by the z -> -z symmetry but compressed along theta,
/// so a thin ring would rather buckle. Newton reaches that flat saddle, finds the negative
/// curvature of the true Hessian and leaves it for a lower, non-planar strict minimum; with
/// the test off it stops at the saddle.
#[test]
fn newton_leaves_a_saddle_along_negative_curvature() {
    let (r, w, t) = (30.0, 6.0, 0.03);
    let (nu_v, nt) = (7, 100);
    let mesh = Mesh::grid(
        nu_v,
        nt,
        [-0.5 * w, 0.5 * w],
        [0.0, std::f64::consts::TAU],
        true,
    );
    let geometry = Geometry::Arc { mid_radius_mm: r };
    let mut model = Model::new(mesh, geometry, &|_| 0.0, 0.3, t);
    // Reference lengths of the same faces on the wider annular sector.
    let excess = 1.1;
    let m = &model.mesh;
    let refs: Vec<FaceRef> = m
        .faces
        .iter()
        .map(|&[a, b, c]| {
            let p = |v: usize| [m.coords[v][0], excess * m.coords[v][1]];
            let (pa, pb, pc) = (p(a), p(b), p(c));
            // A face that wraps past 2 pi keeps its own neighbourhood.
            let fix = |q: [f64; 2]| {
                let mut q = q;
                let period = excess * std::f64::consts::TAU;
                while q[1] - pa[1] > 0.5 * period {
                    q[1] -= period;
                }
                while pa[1] - q[1] > 0.5 * period {
                    q[1] += period;
                }
                q
            };
            let (pb, pc) = (fix(pb), fix(pc));
            let lengths = [
                geometry.distance(pa, pb),
                geometry.distance(pa, pc),
                geometry.distance(pb, pc),
            ];
            FaceRef::new(lengths, [pb[0] - pa[0], pc[0] - pa[0]], 0.0, 0.3, t)
        })
        .collect();
    let total: f64 = refs.iter().map(|f| f.area()).sum();
    model.refs = refs
        .into_iter()
        .map(|mut f| {
            f.weight = f.area() / total;
            f
        })
        .collect();
    model.total_area_mm2 = total;
    let q0 = model.flat_state();
    let max_z = |sol: &shell::Solution| {
        sol.mesh
            .positions
            .iter()
            .fold(0.0f64, |a, p| a.max(p[2].abs()))
    };
    let off = SolveOptions {
        max_saddle_escapes: 0,
        ..Default::default()
    };
    let flat = shell::solve_model(&model, q0.clone(), &off, None).unwrap();
    assert!(flat.converged, "{:?}", flat.stop);
    assert_eq!(flat.stable, None, "not tested");
    assert!(max_z(&flat) < 1e-9, "the symmetric solve stays planar");
    let sol = shell::solve_model(&model, q0, &SolveOptions::default(), None).unwrap();
    assert!(sol.converged, "{:?}", sol.stop);
    assert!(sol.saddle_escapes >= 1, "the planar state is a saddle");
    assert_eq!(sol.stable, Some(true));
    assert!(
        max_z(&sol) > 0.1 * w,
        "buckled out of plane: {}",
        max_z(&sol)
    );
    assert!(
        sol.energy.total < 0.9 * flat.energy.total,
        "{} vs {}",
        sol.energy.total,
        flat.energy.total
    );
    check_history(&sol);
    eprintln!(
        "saddle test: planar U = {:e} ({} its); buckled U = {:e}, max |z| = {:.3} mm, {} escapes, {} its",
        flat.energy.total,
        flat.iterations,
        sol.energy.total,
        max_z(&sol),
        sol.saddle_escapes,
        sol.iterations
    );
}

#[test]
fn solves_are_deterministic() {
    let opts = SolveOptions {
        target_triangles: 600,
        ..Default::default()
    };
    let p = half_ring(1.0);
    let a = shell::solve(&p, &opts).unwrap();
    let b = shell::solve(&p, &opts).unwrap();
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.energy_history, b.energy_history);
    assert_eq!(a.overcurvature, b.overcurvature);
}

#[test]
fn facet_counter_finds_corner_peaks() {
    let p = Problem {
        span: Span::Closed,
        ..half_ring(1.0)
    };
    let model = shell::build_model(
        &p,
        &SolveOptions {
            target_triangles: 2000,
            ..Default::default()
        },
    )
    .unwrap();
    let m = &model.mesh;
    let per_col = 2 * (m.nu - 1);
    let ncols = m.faces.len() / per_col;
    // Smooth density: no facets.
    let smooth: Vec<f64> = (0..m.faces.len())
        .map(|f| 1.0 + 0.1 * ((f / per_col) as f64 * 0.05).sin())
        .collect();
    assert_eq!(shell::measure::facets(&model, &smooth), None);
    // Five sharp peaks around the ring: five tubular sections.
    let peaks: Vec<f64> = (0..m.faces.len())
        .map(|f| {
            let c = f / per_col;
            if c % (ncols / 5) == 3 {
                20.0
            } else {
                1.0
            }
        })
        .collect();
    assert_eq!(shell::measure::facets(&model, &peaks), Some(5));
}

/// The shell's own default options are the spec's defaults: a spec that names nothing under
/// `[solver]` solves as `SolveOptions::default()` does.
#[test]
fn default_solve_options_are_the_spec_defaults() {
    let from_spec = SolveOptions::from(&ribbonfab::spec::SolverSettings::default());
    assert_eq!(from_spec, SolveOptions::default());
}

#[test]
fn problem_from_spec_names_missing_keys() {
    let text = "[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\nkappa_per_mm = 0.1\npoisson = 0.4\n";
    let spec = ribbonfab::Spec::parse(text).unwrap();
    let err = spec.problem().unwrap_err().to_string();
    assert!(err.contains("ribbon.thickness_mm"), "{err}");
    let text = text.replace("poisson = 0.4\n", "thickness_mm = 0.3\n");
    let err = ribbonfab::Spec::parse(&text)
        .unwrap()
        .problem()
        .unwrap_err()
        .to_string();
    assert!(err.contains("ribbon.poisson"), "{err}");
}

#[test]
fn predict_cli_writes_json_ply_and_obj() {
    let dir = common::tempdir("predict");
    let spec = dir.join("arc.toml");
    std::fs::write(
        &spec,
        "name = \"arc\"\n[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 8.0\nopening_deg = 120.0\nthickness_mm = 0.3\nkappa_w = 1.2\npoisson = 0.4\n[solver]\ntarget_triangles = 800\n",
    )
    .unwrap();
    let out = std::process::Command::new(common::bin())
        .args([
            "predict",
            spec.to_str().unwrap(),
            "--json",
            "-o",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "converged",
        "iterations",
        "gradient_norm",
        "triangles",
        "wall_s",
        "energy",
        "overcurvature",
        "cross_section_curvature_per_mm",
        "facets",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    assert_eq!(json["converged"], true);
    let e = &json["energy"];
    let (s, b, t) = (
        e["stretching"].as_f64().unwrap(),
        e["bending"].as_f64().unwrap(),
        e["total"].as_f64().unwrap(),
    );
    assert!((s + b - t).abs() <= 1e-15 * t);
    let lambda = json["overcurvature"].as_f64().unwrap();
    assert!(lambda > 1.0 && lambda < ribbonfab::theory::overcurvature(1.2) * 1.02);

    // PLY round trip: the actuated surface is nearly isometric to the flat arc, so its
    // area matches the reference area S = theta0 R w to the strain level; and the
    // per-face densities average (area-weighted) to U.
    let ply = std::fs::read_to_string(dir.join("arc.ply")).unwrap();
    let (header, body) = ply.split_once("end_header\n").unwrap();
    let count = |el: &str| -> usize {
        header
            .lines()
            .find(|l| l.starts_with(&format!("element {el} ")))
            .unwrap()
            .split_whitespace()
            .nth(2)
            .unwrap()
            .parse()
            .unwrap()
    };
    let (nv, nf) = (count("vertex"), count("face"));
    assert_eq!(nf as u64, json["triangles"].as_u64().unwrap());
    assert!(
        header.contains("property double stretching_density")
            && header.contains("property double bending_density")
    );
    let lines: Vec<&str> = body.lines().collect();
    assert_eq!(lines.len(), nv + nf);
    let verts: Vec<[f64; 3]> = lines[..nv]
        .iter()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let (mut area, mut u_sum) = (0.0, 0.0);
    for l in &lines[nv..] {
        let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[0], 3.0);
        let [a, b, c] = [v[1] as usize, v[2] as usize, v[3] as usize].map(|i| verts[i]);
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let da = 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        area += da;
        u_sum += da * (v[4] + v[5]);
    }
    let s_ref = 120f64.to_radians() * 60.0 * 8.0;
    assert!((area / s_ref - 1.0).abs() < 1e-2, "area {area} vs {s_ref}");
    assert!(
        (u_sum / area / t - 1.0).abs() < 0.05,
        "{} vs {t}",
        u_sum / area
    );
    let obj = std::fs::read_to_string(dir.join("arc.obj")).unwrap();
    assert_eq!(obj.lines().filter(|l| l.starts_with("v ")).count(), nv);
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), nf);
    // Same spec, same bytes.
    let first = std::fs::read(dir.join("arc.ply")).unwrap();
    let again = std::process::Command::new(common::bin())
        .args([
            "predict",
            spec.to_str().unwrap(),
            "-q",
            "-o",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(again.status.success());
    assert_eq!(first, std::fs::read(dir.join("arc.ply")).unwrap());
}

/// The faceted seed (`initial = { polygon = n }`): n straight rolled tubes meeting on their
/// mitres. Along a side the midline keeps its reference length (only the corner chords cut
/// it), the sides are straight, the cross-sections lie on circles of radius 1/kappa, and no
/// edge is torn open or collapsed at the corners: the mitre shears a cross-section along the
/// side by at most gamma = tan(pi / n) (at the corners), so no edge may change its length by
/// more than that fraction.
#[test]
fn polygon_seed_is_a_continuous_polygon_of_rolled_tubes() {
    use ribbonfab::shell::initial;
    use ribbonfab::spec::Initial;
    let (r, w, kappa, sides) = (50.0, 10.0, PI / 10.0, 6u32);
    let p = Problem {
        mid_radius_mm: r,
        width_mm: w,
        span: Span::Closed,
        thickness_mm: 0.05,
        poisson: 0.5,
        kappa: Kappa::Constant(kappa),
    };
    let model = shell::build_model(
        &p,
        &SolveOptions {
            target_triangles: 3000,
            ..Default::default()
        },
    )
    .unwrap();
    let q = initial::state(
        &model,
        Initial::Polygon { sides },
        kappa,
        std::f64::consts::TAU,
        w,
    );
    let m = &model.mesh;
    let pos = |v: usize| [q[3 * v], q[3 * v + 1], q[3 * v + 2]];
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    // Midline length: the polygon's perimeter is 2 pi R, short only by the n corner chords,
    // each at most ds (1 - cos(pi / n)) for a mesh spacing ds along the midline.
    let mid = (m.nu - 1) / 2;
    let length: f64 = (0..m.nt)
        .map(|j| dist(pos(m.vertex(mid, j)), pos(m.vertex(mid, (j + 1) % m.nt))))
        .sum();
    let perimeter = std::f64::consts::TAU * r;
    let ds = perimeter / m.nt as f64;
    let cut = sides as f64 * ds * (1.0 - (PI / sides as f64).cos());
    assert!(
        length <= perimeter + 1e-9 && length >= perimeter - cut,
        "midline {length} mm, perimeter {perimeter} mm, corner cut at most {cut} mm"
    );
    // Corners: the midline turns by 2 pi / n at n places and nowhere else.
    let mut turns = 0;
    for j in 0..m.nt {
        let (a, b, c) = (
            pos(m.vertex(mid, j)),
            pos(m.vertex(mid, (j + 1) % m.nt)),
            pos(m.vertex(mid, (j + 2) % m.nt)),
        );
        let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        let turn = (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1]);
        if turn.abs() > 1e-9 {
            turns += 1;
        }
    }
    assert!(
        turns >= sides as usize && turns <= 2 * sides as usize,
        "{turns} turning points"
    );
    // Cross-sections of a side lie on a circle of radius 1/kappa: exactly at the side's
    // centre; the row nearest it (half a cell off) is sheared along the side by the mitre's
    // R (theta - phi) / a, here < 0.02, which moves the radius by < 1e-3.
    let j = (m.nt as f64 / (2.0 * sides as f64)).round() as usize;
    let pts: Vec<[f64; 3]> = (0..m.nu).map(|i| pos(m.vertex(i, j))).collect();
    for t in pts.windows(3) {
        let rc = circumradius(t[0], t[1], t[2]);
        assert!((rc * kappa - 1.0).abs() < 1e-3, "cross-section radius {rc}");
    }
    // No tears: every edge within the mitre's shear of its reference length (1% for chords).
    let gamma = (PI / sides as f64).tan() + 0.01;
    let mut worst = 0.0f64;
    for &[a, b] in &m.edges {
        let reference = model.geometry.distance(m.coords[a], m.coords[b]);
        let ratio = dist(pos(a), pos(b)) / reference;
        assert!((ratio - 1.0).abs() < gamma, "edge {a}-{b}: {ratio}");
        worst = worst.max((ratio - 1.0).abs());
    }
    // The corners really are mitred: the shear reaches about tan(pi / n) there.
    assert!(worst > 0.1, "the corners are mitred ({worst})");
    let (s, bnd) = model.energy(&q);
    assert!(s.is_finite() && bnd.is_finite());
}

#[test]
fn initial_states_reach_the_same_toroidal_minimum() {
    // The paper's convergence check: flat, toroidal and pre-overcurved starts agree.
    use ribbonfab::spec::Initial;
    let p = half_ring(PI / 2.0);
    let lambda = |initial| {
        let opts = SolveOptions {
            target_triangles: 900,
            initial,
            ..Default::default()
        };
        let sol = shell::solve(&p, &opts).unwrap();
        assert!(sol.converged, "{initial:?}: {:?}", sol.stop);
        check_history(&sol);
        (sol.overcurvature.unwrap(), sol.energy.total)
    };
    let (l0, e0) = lambda(Initial::Flat);
    for init in [Initial::Toroidal, Initial::Overcurved] {
        let (l, e) = lambda(init);
        assert!(
            (l - l0).abs() < 1e-6 && (e / e0 - 1.0).abs() < 1e-9,
            "{init:?}: {l} vs {l0}"
        );
    }
}

#[test]
fn latex_kappa_profile_sets_the_cross_section_curvature() {
    use ribbonfab::theory::latex::LatexCurvature;
    use ribbonfab::theory::{Bilayer, Ply};
    let bilayer = Bilayer {
        first: Ply {
            thickness_mm: 0.25,
            young_mpa: 1.0,
        },
        second: Ply {
            thickness_mm: 0.25,
            young_mpa: 1.0,
        },
    };
    // Strips from r = 40 to 80 mm: kappa varies by ~25% across a 10 mm ribbon at R = 60.
    let latex = LatexCurvature::for_target(bilayer, 40.0, 80.0, 60.0, 0.1);
    let p = Problem {
        mid_radius_mm: 60.0,
        width_mm: 10.0,
        span: Span::Arc {
            opening_rad: PI / 2.0,
        },
        thickness_mm: 0.5,
        poisson: 0.45,
        kappa: Kappa::Latex(latex),
    };
    assert!((p.kappa.at(60.0, -5.0) / p.kappa.at(60.0, 5.0) - 65.0 / 55.0).abs() < 1e-12);
    let opts = SolveOptions {
        target_triangles: 1200,
        ..Default::default()
    };
    let sol = shell::solve(&p, &opts).unwrap();
    assert!(sol.converged);
    // Bending dominated: the cross-section follows kappa(u); its mean matches the
    // width-average of kappa(r) = k0 / r to the same ~1% as for constant kappa.
    let n = 1000;
    let mean: f64 = (0..n)
        .map(|i| p.kappa.at(60.0, -5.0 + 10.0 * (i as f64 + 0.5) / n as f64))
        .sum::<f64>()
        / n as f64;
    let k = sol.cross_section_curvature_per_mm;
    assert!((k / mean - 1.0).abs() < 0.02, "{k} vs {mean}");
    let l = sol.overcurvature.unwrap();
    assert!(l > 1.0 && l < 1.1, "lambda = {l}");
}

/// The solve's time split (where the time goes) covers its phases without double
/// counting: every part is non-negative, assembly and factorisation ran, and the parts add
/// up to no more than the wall time.
#[test]
fn timings_split_the_wall_time() {
    let opts = SolveOptions {
        target_triangles: 400,
        ..Default::default()
    };
    let sol = shell::solve(&half_ring(PI / 2.0), &opts).unwrap();
    let t = sol.timings;
    let parts = t.parts();
    assert!(
        parts.iter().all(|&(_, v)| v >= 0.0 && v.is_finite()),
        "{t:?}"
    );
    assert!(
        t.assembly_s > 0.0 && t.factorisation_s > 0.0 && t.line_search_s > 0.0,
        "{t:?}"
    );
    assert!(
        parts.iter().map(|p| p.1).sum::<f64>() <= sol.wall_s,
        "{t:?} vs {}",
        sol.wall_s
    );
}

/// The largest distance between the vertices of two position states of one mesh.
fn max_vertex_gap(a: &[f64], b: &[f64], nv: usize) -> f64 {
    (0..nv)
        .map(|v| {
            let d: f64 = (0..3).map(|k| (a[3 * v + k] - b[3 * v + k]).powi(2)).sum();
            d.sqrt()
        })
        .fold(0.0, f64::max)
}

/// Prolongation carries a coarse state onto a finer mesh of the same domain: a rolled
/// (toroidal) state interpolated from 900 to 3500 triangles sits well within the bilinear
/// interpolation error (h^2 kappa / 8 across the width: 0.12 mm for the coarse h = 2.5 mm;
/// the cubic's is third order in h) of the same state built on the fine mesh, for an arc and
/// across a ring's seam, onto equal and onto graded columns; onto its own mesh it is exact.
#[test]
fn prolongation_reproduces_a_rolled_state() {
    use ribbonfab::shell::{build_model, initial, prolong::prolong, Initial};
    for span in [shell::Span::Arc { opening_rad: PI }, shell::Span::Closed] {
        let problem = Problem {
            mid_radius_mm: 100.0,
            width_mm: 10.0,
            span,
            thickness_mm: 0.5,
            poisson: 0.5,
            kappa: Kappa::Constant(PI / 20.0),
        };
        let at = |n: usize| {
            let opts = SolveOptions {
                target_triangles: n,
                ..SolveOptions::default()
            };
            let m = build_model(&problem, &opts).expect("model");
            let q = initial::state(&m, Initial::Toroidal, PI / 20.0, span.angle_rad(), 10.0);
            (m, q)
        };
        let (coarse, qc) = at(900);
        let (fine, qf) = at(3500);
        let nv = fine.vertex_count();
        let onto_fine = prolong(&coarse, &qc, &fine);
        let gap = max_vertex_gap(&onto_fine, &qf, nv);
        assert!(
            gap < 0.03 && gap > 0.0,
            "{span:?}: prolonged state {gap} mm from the fine one"
        );
        assert!(onto_fine[3 * nv..].iter().all(|&a| a == 0.0));
        // Columns graded at three corners (unequal theta knots, across the seam on a ring).
        let graded_opts = SolveOptions {
            target_triangles: 3500,
            grading: shell::Grading::SeedCorners(shell::Refinement::DEFAULT),
            ..SolveOptions::default()
        };
        let corners = [-0.5, 0.1, 1.2].map(|c: f64| match span {
            shell::Span::Closed => c.rem_euclid(std::f64::consts::TAU),
            _ => c,
        });
        let mut corners = corners.to_vec();
        corners.sort_by(f64::total_cmp);
        let graded = shell::build_model_at(&problem, &graded_opts, &corners).expect("model");
        let qg = initial::state(
            &graded,
            Initial::Toroidal,
            PI / 20.0,
            span.angle_rad(),
            10.0,
        );
        let onto_graded = prolong(&coarse, &qc, &graded);
        let gap = max_vertex_gap(&onto_graded, &qg, graded.vertex_count());
        assert!(gap < 0.03, "{span:?}: onto graded columns {gap} mm");
        let onto_self = prolong(&coarse, &qc, &coarse);
        let self_gap = max_vertex_gap(&onto_self, &qc, coarse.vertex_count());
        assert!(self_gap < 1e-9, "{span:?}: onto its own mesh {self_gap} mm");
    }
}

/// A polygon seed is solved on columns graded at its own corners: the same triangle budget
/// as the uniform grid, enough cells across for the rolled cross-section, columns at each mitre finer than the corner width sqrt(t w),
/// neighbours within the growth factor (across the seam too), a closed surface with no seam
/// boundary, and the reference area of the annulus.
#[test]
fn polygon_seeds_get_columns_graded_at_their_corners() {
    let (r, w, t) = (50.0, 10.0, 0.05);
    let problem = Problem {
        mid_radius_mm: r,
        width_mm: w,
        span: Span::Closed,
        thickness_mm: t,
        poisson: 0.5,
        kappa: Kappa::Constant(PI / w),
    };
    let seed = shell::Initial::Polygon { sides: 6 };
    let graded = SolveOptions {
        initial: seed,
        grading: shell::Grading::SeedCorners(shell::Refinement::DEFAULT),
        ..SolveOptions::default()
    };
    let uniform = SolveOptions {
        grading: shell::Grading::Uniform,
        ..graded.clone()
    };
    let g = shell::build_model(&problem, &graded).unwrap();
    let u = shell::build_model(&problem, &uniform).unwrap();
    let (ng, nu) = (g.mesh.faces.len() as f64, u.mesh.faces.len() as f64);
    assert!((ng / nu - 1.0).abs() < 0.02, "{ng} triangles against {nu}");
    // The cross-section turns by kappa w = pi: three cells per radian across.
    assert_eq!(g.mesh.nu - 1, 10);
    assert!(
        g.mesh.nt.is_multiple_of(2),
        "a closed ring keeps an even column count"
    );
    let nt = g.mesh.nt;
    let theta: Vec<f64> = (0..nt)
        .map(|j| g.mesh.coords[g.mesh.vertex(0, j)][1])
        .collect();
    let width = |j: usize| {
        let next = if j + 1 < nt { theta[j + 1] } else { 2.0 * PI };
        r * (next - theta[j])
    };
    for j in 0..nt {
        let ratio = width(j) / width((j + 1) % nt);
        assert!((1.0 / 1.3..1.3).contains(&ratio), "column {j}: {ratio}");
    }
    let uniform_mm = 2.0 * PI * r / nt as f64;
    for k in 0..6 {
        let corner = k as f64 * PI / 3.0;
        let j = theta.partition_point(|&x| x <= corner + 1e-12) - 1;
        assert!(
            width(j) < (t * w).sqrt() && width(j) < 0.5 * uniform_mm,
            "corner {k}: column {:.3} mm, uniform {uniform_mm:.3} mm",
            width(j)
        );
    }
    let mid_section = theta.partition_point(|&x| x <= PI / 6.0) - 1;
    assert!(width(mid_section) > 2.0 * uniform_mm);
    // Every edge has two faces except the two rims, which have one column of edges each.
    let boundary = g
        .mesh
        .edge_faces
        .iter()
        .filter(|f| f[1] == usize::MAX)
        .count();
    assert_eq!(boundary, 2 * nt);
    // The faces tile the annulus: their reference areas sum to it up to the chords' sag.
    let area: f64 = g
        .mesh
        .faces
        .iter()
        .map(|f| {
            let p = f.map(|v| g.geometry.point(g.mesh.coords[v]));
            let (a, b) = (common_sub(p[1], p[0]), common_sub(p[2], p[0]));
            0.5 * (a[0] * b[1] - a[1] * b[0])
        })
        .sum();
    let annulus = PI * ((r + 0.5 * w).powi(2) - (r - 0.5 * w).powi(2));
    assert!(
        (area / annulus - 1.0).abs() < 2e-3,
        "{area} against {annulus}"
    );
}

fn common_sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The state `q` of a closed ring with its material moved along the ring by `s` columns of
/// `model`'s uniform mesh: positions `q(j + s)`, edge angles of the edge `s` columns on
/// (`s` even: the alternating diagonals repeat every two columns, so only an even shift
/// maps edges onto edges).
fn shifted_columns(model: &Model, q: &[f64], s: usize) -> Vec<f64> {
    let m = &model.mesh;
    let nv = m.vertex_count();
    let along = |v: usize| m.vertex(v % m.nu, v / m.nu + s);
    let index: std::collections::HashMap<[usize; 2], usize> =
        m.edges.iter().enumerate().map(|(e, &ab)| (ab, e)).collect();
    let mut out = q.to_vec();
    for v in 0..nv {
        out[3 * v..3 * v + 3].copy_from_slice(&q[3 * along(v)..3 * along(v) + 3]);
    }
    for (e, &[a, b]) in m.edges.iter().enumerate() {
        // An edge runs in its first face's order, and the seam can make the image's first
        // face the other one: the angle, signed by that face, changes sign.
        let (image, sign) = match index.get(&[along(a), along(b)]) {
            Some(&i) => (i, 1.0),
            None => (index[&[along(b), along(a)]], -1.0),
        };
        out[3 * nv + e] = sign * q[3 * nv + image];
    }
    out
}

/// v^T H v / |v|^2 of U at `q`, from the central second difference of U along `v` (the
/// gradient term cancels), with the largest DOF moved by `reach_mm`.
fn curvature_along(model: &Model, q: &[f64], v: &[f64], reach_mm: f64) -> f64 {
    let total = |p: &[f64]| {
        let (s, b) = model.energy(p);
        s + b
    };
    let eps = reach_mm / v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let at = |sign: f64| -> Vec<f64> { q.iter().zip(v).map(|(a, b)| a + sign * eps * b).collect() };
    let norm2: f64 = v.iter().map(|x| x * x).sum();
    (total(&at(1.0)) + total(&at(-1.0)) - 2.0 * total(q)) / (eps * eps * norm2)
}

#[test]
fn the_material_translation_of_a_faceted_ring_is_a_near_null_mode() {
    // Moving the corner pattern along a uniform closed ring, x(theta) -> x(theta + s), is a
    // symmetry of the continuum energy that the mesh keeps exactly for s = two columns and
    // breaks only weakly in between: a converged faceted ring has a near-zero stiffness
    // along the material tangent dq/dtheta (the soft valley in which Newton creeps; a
    // faceted state is not rotationally symmetric, so this is no rigid motion).
    let problem = Problem {
        mid_radius_mm: 50.0,
        width_mm: 10.0,
        span: Span::Closed,
        thickness_mm: 0.05,
        poisson: 0.5,
        kappa: Kappa::Constant(PI / 10.0),
    };
    let options = SolveOptions {
        target_triangles: 900,
        initial: shell::Initial::Polygon { sides: 6 },
        ..SolveOptions::default()
    };
    let model = shell::build_model(&problem, &options).unwrap();
    let sol = shell::solve(&problem, &options).unwrap();
    assert!(
        sol.converged && sol.facets == Some(6),
        "{:?} {:?}",
        sol.stop,
        sol.facets
    );
    let q = &sol.state;
    let u = sol.energy.total;
    // The discrete symmetry: two columns on, U is unchanged to round-off.
    let (s2, b2) = model.energy(&shifted_columns(&model, q, 2));
    assert!((s2 + b2 - u).abs() < 1e-10 * u, "{} against {u}", s2 + b2);
    // The material tangent, by central differences over two columns (per column).
    let nt = model.mesh.nt;
    let (on, back) = (
        shifted_columns(&model, q, 2),
        shifted_columns(&model, q, nt - 2),
    );
    let tangent: Vec<f64> = on.iter().zip(&back).map(|(a, b)| 0.25 * (a - b)).collect();
    // A generic direction: every DOF, deterministic pseudo-random signs and sizes.
    let generic: Vec<f64> = (0..q.len())
        .map(|i| (i as f64 * 0.754_877_666_2).fract() - 0.5)
        .collect();
    let reach_mm = 1e-3;
    let soft = curvature_along(&model, q, &tangent, reach_mm);
    let stiff = curvature_along(&model, q, &generic, reach_mm);
    assert!(
        soft.abs() < 3e-3 * stiff,
        "curvature of U along the material tangent {soft:.3e}, along a generic direction {stiff:.3e}"
    );
}

/// Bending the Gauss-Newton steps only once straight ones stall leaves a solve whose steps
/// never stall as it was (the thick half-ring: the same iterates to the bit), and on a thin
/// half-ring from flat, whose rolling cuts the straight steps to a few percent, it reaches a
/// strict minimum in under half the iterations, at most 0.5% above the straight path's (thin
/// ribbons have many minima of nearly the same energy; on this mesh it lies below).
#[test]
fn geodesic_on_stall_bends_only_a_stalled_solve() {
    let solve = |p: &Problem, on_stall: bool| {
        let opts = SolveOptions {
            target_triangles: 400,
            geodesic_on_stall: on_stall,
            ..Default::default()
        };
        let sol = shell::solve(p, &opts).unwrap();
        assert!(sol.converged, "{:?}", sol.stop);
        assert_eq!(sol.stable, Some(true));
        check_history(&sol);
        sol
    };
    let thick = half_ring(PI / 2.0);
    assert_eq!(
        solve(&thick, false).energy_history,
        solve(&thick, true).energy_history
    );
    let thin = Problem {
        thickness_mm: 0.05,
        ..half_ring(PI)
    };
    let (straight, bent) = (solve(&thin, false), solve(&thin, true));
    assert!(
        2 * bent.iterations < straight.iterations,
        "{} against {} iterations",
        bent.iterations,
        straight.iterations
    );
    assert!(
        bent.energy.total < straight.energy.total * (1.0 + 5e-3),
        "U {:e} against {:e}",
        bent.energy.total,
        straight.energy.total
    );
}

/// Bending only the true-Hessian steps leaves the Gauss-Newton steps that form a polygon
/// seed's corners as they were (the same iterates to the bit until the true Hessian takes
/// over at |g| / |g0| = `exact_below`), and on a thin closed ring's 12-sided seed, whose
/// straight true-Hessian steps creep along the corners' soft valley, it reaches the same
/// strict minimum (U to 1e-6) in at most two thirds of the iterations.
#[test]
fn geodesic_exact_bends_only_the_true_hessian_steps() {
    use std::sync::Mutex;
    let ring = Problem {
        mid_radius_mm: 100.0,
        width_mm: 10.0,
        span: Span::Closed,
        thickness_mm: 0.05,
        poisson: 0.5,
        kappa: Kappa::Constant(PI / 10.0),
    };
    let solve = |bent: bool| {
        let opts = SolveOptions {
            target_triangles: 900,
            min_across: 6,
            initial: shell::Initial::Polygon { sides: 12 },
            geodesic_exact: bent,
            ..Default::default()
        };
        let seen = Mutex::new(Vec::new());
        let record = |p: shell::Progress| seen.lock().unwrap().push(p);
        let sol = shell::solve_with_progress(&ring, &opts, Some(&record)).unwrap();
        assert!(sol.converged, "{:?}", sol.stop);
        assert_eq!(sol.stable, Some(true));
        check_history(&sol);
        (sol, seen.into_inner().unwrap(), opts.exact_below)
    };
    let ((straight, s_seen, exact_below), (bent, b_seen, _)) = (solve(false), solve(true));
    let first_exact = s_seen
        .iter()
        .position(|p| p.gradient_norm < exact_below)
        .expect("the straight solve reaches the true-Hessian phase");
    assert!(
        first_exact > 3,
        "the Gauss-Newton phase is {first_exact} steps"
    );
    assert_eq!(s_seen[..=first_exact], b_seen[..=first_exact]);
    assert!(
        3 * bent.iterations <= 2 * straight.iterations,
        "{} against {} iterations",
        bent.iterations,
        straight.iterations
    );
    let (u, ub) = (straight.energy.total, bent.energy.total);
    assert!((ub - u).abs() < 1e-6 * u, "U {ub:e} against {u:e}");
}
