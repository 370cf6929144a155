//! The paper's closed forms against values computed by hand.

use ribbonfab::theory::timoshenko::{Bilayer, Ply};
use ribbonfab::theory::{facet_angle_rad, overcurvature};
use std::f64::consts::PI;

#[test]
fn overcurvature_matches_the_paper() {
    // eq. (lambda): kappa w = pi gives 4/pi; kappa w -> 0 gives 1.
    assert!((overcurvature(PI) - 4.0 / PI).abs() < 1e-12);
    assert!((overcurvature(1e-6) - 1.0).abs() < 1e-9);
    // The series and the closed form agree where they meet.
    let x: f64 = 1.0001e-2;
    let closed = (4.0 * (0.5 * x).sin() - 2.0 * x * (0.5 * x).cos()) / (x - x.sin());
    assert!((overcurvature(x) - closed).abs() < 1e-7);
    // kappa w = pi/2: eq. (lambda) evaluated by hand gives 1.0634.
    assert!((overcurvature(PI / 2.0) - 1.0634).abs() < 5e-4);
}

#[test]
fn facet_angle_limits() {
    // theta_c -> 0 as w/R -> 0, like 4 sqrt(w / (2R)) ... and equals pi at R = 1.5 w... check
    // against the closed form directly at R/w = 3: arccos(5/7).
    let tc = facet_angle_rad(3.0, 1.0);
    assert!((tc - 2.0 * (5.0f64 / 7.0).acos()).abs() < 1e-12);
    // Small w/R: theta_c ~ 2 sqrt(2 w / R).
    let tc = facet_angle_rad(1000.0, 1.0);
    assert!((tc / (2.0 * (2.0f64 / 1000.0).sqrt()) - 1.0).abs() < 1e-3);
}

#[test]
fn timoshenko_equal_layers() {
    // m = n = 1: kappa = 6 de 4 / (h (12 + 2 * 2)) = 1.5 de / h.
    let b = Bilayer {
        first: Ply {
            thickness_mm: 0.1,
            young_mpa: 3.0,
        },
        second: Ply {
            thickness_mm: 0.1,
            young_mpa: 3.0,
        },
    };
    assert!((b.curvature_per_mm(0.1) - 1.5 * 0.1 / 0.2).abs() < 1e-12);
    assert!((b.mismatch_for(b.curvature_per_mm(0.037)) - 0.037).abs() < 1e-15);
    // Swapping the layers changes nothing.
    let a = Bilayer {
        first: Ply {
            thickness_mm: 0.15,
            young_mpa: 1.5,
        },
        second: Ply {
            thickness_mm: 0.05,
            young_mpa: 1500.0,
        },
    };
    let s = Bilayer {
        first: a.second,
        second: a.first,
    };
    assert!((a.gain_per_mm() - s.gain_per_mm()).abs() < 1e-12 * a.gain_per_mm());
}

#[test]
fn toroidal_stretching_is_the_hoop_strain_of_eq_lambda() {
    use ribbonfab::theory::overcurvature::hoop_strain;
    use ribbonfab::theory::transitions::toroidal_stretching;
    // Independently: the mean of eps(u)^2 (text after eq. curvatures) at lambda from
    // eq. lambda, by the midpoint rule, times (R / w)^2.
    let (r, w) = (100.0, 10.0);
    for kw in [0.5, 2.0, 4.0, 6.0, 2.0 * PI, 8.0] {
        let kappa = kw / w;
        let lambda = overcurvature(kw);
        let n = 20_000;
        let mean: f64 = (0..n)
            .map(|i| {
                let u = -0.5 * w + (i as f64 + 0.5) * w / n as f64;
                hoop_strain(u, kappa, lambda, r).powi(2)
            })
            .sum::<f64>()
            / n as f64;
        let f = mean * (r / w).powi(2);
        let got = toroidal_stretching(kw);
        assert!((got - f).abs() < 1e-6 * f, "kw {kw}: {got} vs {f}");
    }
    // The closed form (cancels for small kw, so checked where it does not).
    for kw in [1.0f64, 3.0, 5.0, 7.0, 10.0, 12.0] {
        let a = 0.5 * kw;
        let n = 2.0 * a.sin() - kw * a.cos();
        let closed = 1.0 / 12.0 - 2.0 * n * n / (kw.powi(3) * (kw - kw.sin()));
        let got = toroidal_stretching(kw);
        assert!(
            (got - closed).abs() < 1e-10 * closed,
            "kw {kw}: {got} vs {closed}"
        );
    }
    // The small-kappa w limit Y^4 / 100800 (eq. toroid: U_S ~ w^6 kappa^4 / R^2), with the
    // next order relative Y^2; no cancellation down to kw = 1e-4.
    for kw in [1e-4, 1e-3, 1e-2] {
        let got = toroidal_stretching(kw) / kw.powi(4);
        assert!((got * 100_800.0 - 1.0).abs() < kw * kw, "kw {kw}: {got}");
    }
    // Saturates at the straight tube's 1/12 (eq. toroid2) once the torus has closed.
    assert!(toroidal_stretching(2.0 * PI) < 0.4 / 12.0);
    let mean: f64 = (0..200)
        .map(|i| toroidal_stretching(20.0 + 0.1 * i as f64))
        .sum::<f64>()
        / 200.0;
    assert!((mean * 12.0 - 1.0).abs() < 0.05, "{}", mean * 12.0);
}

#[test]
fn one_boundary_holds_both_transition_laws() {
    use ribbonfab::theory::transitions::{
        boundary_slope, boundary_x, regime, transition_width_large_mm, transition_width_small_mm,
        Calibration, Regime,
    };
    let cal = Calibration { k: 0.1, band: 3.0 };
    // kappa w -> 0: eq. trans1, X_b = (Y / c1)^3, slope 3.
    for y in [1e-3, 1e-2] {
        let law = (y / cal.c1()).powi(3);
        assert!((boundary_x(&cal, y) / law - 1.0).abs() < y, "Y {y}");
    }
    assert!((boundary_slope(0.01) - 3.0).abs() < 1e-4);
    // Still about 3 up to the closed torus (3.0 to 3.5), then about 1 (eq. trans2).
    for y in [1.0, 2.0, 4.0, 6.0] {
        let s = boundary_slope(y);
        assert!((3.0..3.5).contains(&s), "slope {s} at Y {y}");
    }
    let far =
        |y1: f64, y2: f64| (boundary_x(&cal, y2) / boundary_x(&cal, y1)).ln() / (y2 / y1).ln();
    assert!((far(10.0, 40.0) - 1.0).abs() < 0.1, "{}", far(10.0, 40.0));
    // ... with X_b -> Y / c2 on average.
    let ratio: f64 = (0..200)
        .map(|i| {
            let y = 20.0 + 0.1 * i as f64;
            boundary_x(&cal, y) / (y / cal.c2())
        })
        .sum::<f64>()
        / 200.0;
    assert!((ratio - 1.0).abs() < 0.03, "{ratio}");
    // The widths are the two laws solved for w: at X = X_b the ribbon's w is w1 (small
    // kappa w) and, in the limit, w.
    let (t, r) = (0.01, 100.0);
    let kappa = 0.001;
    let w1 = transition_width_small_mm(&cal, t, r, kappa);
    assert!(
        ((kappa * w1).powi(3) / cal.c1().powi(3) / (r * t * kappa * kappa) - 1.0).abs() < 1e-12
    );
    let w2 = transition_width_large_mm(&cal, t, r, kappa);
    assert!((kappa * w2 / cal.c2() / (r * t * kappa * kappa) - 1.0).abs() < 1e-12);
    // Regime bands: faceted below X_b, intermediate up to band * X_b.
    let xb = boundary_x(&cal, 0.3);
    assert_eq!(regime(&cal, 0.99 * xb, 0.3), Regime::Faceted);
    assert_eq!(regime(&cal, 2.0 * xb, 0.3), Regime::Intermediate);
    assert_eq!(regime(&cal, 3.01 * xb, 0.3), Regime::Toroidal);
}

/// The local-slope table of docs/calibration.md ("The model"), as printed there to two
/// decimals.
#[test]
fn boundary_slope_table_of_the_calibration_doc() {
    use ribbonfab::theory::transitions::boundary_slope;
    let table = [
        (0.25, 3.00),
        (1.0, 3.02),
        (2.0, 3.09),
        (4.0, 3.35),
        (6.0, 3.41),
        (2.0 * PI, 3.33),
        (7.0, 2.88),
        (8.0, 1.88),
        (9.0, 0.99),
        (10.0, 0.58),
        (12.0, 0.99),
    ];
    for (kw, slope) in table {
        let s = boundary_slope(kw);
        assert!(
            (s - slope).abs() < 0.01,
            "kappa w = {kw}: {s:.4} vs {slope}"
        );
    }
}

mod revolution {
    use ribbonfab::theory::overcurvature::{overcurvature, overcurvature_at_thickness};
    use ribbonfab::theory::revolution::{
        derivative_check, toroidal_state, toroidal_state_on, Ribbon,
    };
    use std::f64::consts::PI;

    /// The reference half-ring at mid radius R: w = 10, t = 0.5, nu = 0.5.
    fn half_ring(mid_radius_mm: f64) -> Ribbon {
        Ribbon {
            mid_radius_mm,
            width_mm: 10.0,
            thickness_mm: 0.5,
            poisson: 0.5,
        }
    }

    #[test]
    fn gradient_and_hessian_match_finite_differences() {
        // Off the start state (psi, s, p_0 and c all moved), a varying kappa(u) and nu = 0.3,
        // so no term vanishes by symmetry.
        let ribbon = Ribbon {
            poisson: 0.3,
            ..half_ring(20.0)
        };
        let kappa = |u: f64| 0.3 + 0.02 * u;
        let (g, g_fd, h, h_fd) =
            derivative_check(&ribbon, &kappa, 12, &|k| 0.01 * ((k * 7 % 11) as f64 - 5.0));
        let scale = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (a, f)) in g.iter().zip(&g_fd).enumerate() {
            assert!(
                (a - f).abs() < 1e-7 * scale,
                "g {k}: {a:e} vs {f:e} of {scale:e}"
            );
        }
        let scale = h.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (a, f)) in h.iter().zip(&h_fd).enumerate() {
            for (l, (x, y)) in a.iter().zip(f).enumerate() {
                assert!(
                    (x - y).abs() < 1e-7 * scale,
                    "h {k},{l}: {x:e} vs {y:e} of {scale:e}"
                );
            }
        }
    }

    #[test]
    fn thick_limit_is_eq_lambda_over_one_plus_t_kappa_squared_over_12() {
        // R/w = 1000: the finite-R terms are 1e-3 smaller than the bending correction.
        for kw in [PI / 2.0, PI, 5.0] {
            let k = kw / 10.0;
            let r = toroidal_state(&half_ring(1e4), &|_| k);
            assert!(r.converged);
            let limit = overcurvature_at_thickness(kw, 0.5 * k);
            assert!(
                (r.overcurvature / limit - 1.0).abs() < 1e-4,
                "kappa w = {kw}: {} vs {limit}",
                r.overcurvature
            );
            // ... which is below eq. lambda by the bending correction, 0.05% to 0.5% here.
            assert!(r.overcurvature < overcurvature(kw) * (1.0 - 4e-4));
            // The cross-section keeps kappa.
            assert!((r.cross_section_curvature_per_mm / k - 1.0).abs() < 1e-3);
        }
    }

    #[test]
    fn converges_at_second_order_in_the_interval_size() {
        let k = PI / 10.0;
        let l = |n| toroidal_state_on(&half_ring(100.0), &|_| k, n, None).overcurvature;
        let (a, b, c) = (l(32), l(64), l(128));
        let order = ((a - b) / (b - c)).log2();
        assert!((order - 2.0).abs() < 0.1, "order {order}");
        // One solve on 128 intervals is 4e-5 off; toroidal_state extrapolates from 64 and 128.
        let extrapolated = c + (c - b) / 3.0;
        assert!((c / extrapolated - 1.0).abs() < 4e-5);
        let x = toroidal_state(&half_ring(100.0), &|_| k).overcurvature;
        assert!((x / extrapolated - 1.0).abs() < 1e-12);
        // At kappa w = 5 one solve is 1e-4 off, the extrapolation under 1e-5 (against 512).
        let k = 0.5;
        let l = |n| toroidal_state_on(&half_ring(100.0), &|_| k, n, None).overcurvature;
        let fine = l(512);
        let x = toroidal_state(&half_ring(100.0), &|_| k).overcurvature;
        assert!((l(128) / fine - 1.0).abs() > 5e-5);
        assert!((x / fine - 1.0).abs() < 1e-5, "{x} vs {fine}");
    }

    #[test]
    fn a_flat_arc_is_the_zero_energy_state() {
        let r = toroidal_state(&half_ring(100.0), &|_| 0.0);
        assert!(r.converged, "{r:?}");
        assert!(r.stretching + r.bending < 1e-24);
        assert!((r.overcurvature - 1.0).abs() < 1e-12);
    }

    #[test]
    fn holding_lambda_away_from_the_minimum_costs_energy() {
        let k = PI / 10.0;
        let best = toroidal_state(&half_ring(100.0), &|_| k);
        let total = |r: &ribbonfab::theory::revolution::Revolution| r.stretching + r.bending;
        for dl in [-0.02, 0.02] {
            let held = toroidal_state_on(
                &half_ring(100.0),
                &|_| k,
                ribbonfab::theory::revolution::INTERVALS,
                Some(best.overcurvature + dl),
            );
            assert!(held.converged);
            assert!(total(&held) > total(&best));
        }
    }
}
