//! Sweeps that start a point from its solved neighbour: the same rows as a cold start
//! (regime, facets, lambda, U).

use ribbonfab::predict::states::SAME_STATE_RELATIVE;
use ribbonfab::sweep::row::Row;
use ribbonfab::sweep::{runner, solve_point, solve_point_from, Sweep};
use ribbonfab::theory::transitions::Regime;

/// Thick half-rings beyond the intermediate band (toroidal), where the warm start applies.
const SWEEP: &str = r#"
name = "warm"
warm_start = true
[base]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 180.0
poisson = 0.5
[solver]
target_triangles = 400
[grid]
kappa_w = [0.8]
rtk2 = { from = 0.1, to = 0.6, count = 3, log = true }
"#;

fn rows(csv: &std::path::Path) -> Vec<Row> {
    ribbonfab::sweep::row::read_rows(&std::fs::read_to_string(csv).unwrap())
}

#[test]
fn a_warm_sweep_gives_the_cold_rows() {
    let s = Sweep::parse(SWEEP, "warm").unwrap();
    assert!(s.warm_start);
    let dir = crate::common::tempdir("warm-sweep");
    let cold = runner::run(&s, &dir.join("cold"), None, &|p| solve_point(p, &s.solver)).unwrap();
    let warm = runner::run_warm(&s, &dir.join("warm"), None, &|p, w| {
        solve_point_from(p, &s.solver, w)
    })
    .unwrap();
    assert_eq!((cold.ran, warm.ran), (s.points.len(), s.points.len()));
    let (c, w) = (rows(&cold.csv), rows(&warm.csv));
    let mut warmed = 0;
    for (a, b) in c.iter().zip(&w) {
        assert_eq!(a.index, b.index);
        assert!(a.converged && b.converged, "{a:?} / {b:?}");
        assert_eq!(
            (a.regime, a.facets),
            (b.regime, b.facets),
            "point {}",
            a.index
        );
        if let (Some(la), Some(lb)) = (a.lambda, b.lambda) {
            assert!(
                (la - lb).abs() < 1e-3,
                "point {}: lambda {la} vs {lb}",
                a.index
            );
        }
        let rel = (a.energy_total - b.energy_total).abs() / a.energy_total;
        assert!(
            rel < SAME_STATE_RELATIVE,
            "point {}: U {} vs {} ({rel:e})",
            a.index,
            a.energy_total,
            b.energy_total
        );
        assert_eq!(a.regime, Regime::Toroidal, "point {}", a.index);
    }
    // The warm start did run: the points after the first start from their neighbour.
    let mut from = None;
    for p in &s.points {
        let (_, w) = solve_point_from(p, &s.solver, from.as_ref()).unwrap();
        warmed += usize::from(w.started_warm);
        from = Some(w);
    }
    assert!(warmed >= 1, "no point started warm");
    let _ = std::fs::remove_dir_all(&dir);
}
