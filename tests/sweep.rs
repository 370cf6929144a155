//! Sweep mechanics: grid, resumable CSV, shard + merge equal to the unsharded run, slopes.

use ribbonfab::sweep::row::{read_rows, Row};
use ribbonfab::sweep::{fit, runner, Shard, Sweep, SweepPoint};
use ribbonfab::theory::transitions::Regime;
use std::sync::atomic::{AtomicUsize, Ordering};

const SWEEP: &str = r#"
name = "mini"
[base]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 180.0
poisson = 0.5
[grid]
kappa_w = [0.2, 0.4, 0.8, 2.0, 4.0]
rtk2 = { from = 1e-4, to = 10.0, count = 11, log = true }
"#;

/// A stand-in solver that classifies by a known boundary X_b = kw^3 (kw < 1) or kw (kw >= 1),
/// so the slope fit has a known answer. The rows are deterministic (wall_s = 0).
fn fake(p: &SweepPoint) -> ribbonfab::Result<Row> {
    let xb = if p.kappa_w < 1.0 {
        p.kappa_w.powi(3)
    } else {
        p.kappa_w
    };
    let regime = if p.rtk2 < xb {
        Regime::Faceted
    } else {
        Regime::Toroidal
    };
    Ok(Row {
        index: p.index,
        kappa_w: p.kappa_w,
        rtk2: p.rtk2,
        mid_radius_mm: p.mid_radius_mm,
        width_mm: p.width_mm,
        thickness_mm: p.thickness_mm,
        kappa_per_mm: p.kappa_per_mm,
        poisson: p.poisson,
        closed: false,
        converged: true,
        stop: "gradient".into(),
        iterations: 1,
        triangles: 100,
        wall_s: 0.0,
        lambda: Some(1.0),
        energy_stretching: p.rtk2,
        energy_bending: 1.0 / 3.0,
        energy_total: p.rtk2 + 1.0 / 3.0,
        regime,
        facets: None,
        analytic_regime: Regime::Toroidal,
        analytic_lambda: 1.0,
        analytic_sides: 3.5,
    })
}

fn tmp(tag: &str) -> std::path::PathBuf {
    crate::common::tempdir(tag)
}

#[test]
fn grid_sets_thickness_from_rtk2() {
    let s = Sweep::parse(SWEEP, "mini").unwrap();
    // 5 x 11 grid; points with t/w outside [1e-4, 0.2] are not thin shells and are skipped.
    let mut expected = 0;
    for kw in [0.2f64, 0.4, 0.8, 2.0, 4.0] {
        for i in 0..11 {
            let x = 1e-4 * 1e5f64.powf(i as f64 / 10.0);
            let kappa = kw / 10.0;
            let t = x / (60.0 * kappa * kappa);
            if (1e-4..=0.2).contains(&(t / 10.0)) {
                expected += 1;
            }
        }
    }
    assert_eq!(s.points.len(), expected);
    assert!(expected > 20 && expected < 55);
    for p in &s.points {
        assert!(p.thickness_mm <= 0.2 * p.width_mm && p.thickness_mm >= 1e-4 * p.width_mm);
        let x = p.mid_radius_mm * p.thickness_mm * p.kappa_per_mm.powi(2);
        assert!((x / p.rtk2 - 1.0).abs() < 1e-12);
        assert!((p.kappa_per_mm * p.width_mm / p.kappa_w - 1.0).abs() < 1e-12);
    }
}

#[test]
fn rows_round_trip_through_csv() {
    let s = Sweep::parse(SWEEP, "mini").unwrap();
    let r = fake(&s.points[7]).unwrap();
    assert_eq!(Row::from_csv(&r.to_csv()).unwrap(), r);
}

#[test]
fn shards_merged_equal_the_unsharded_run_and_reruns_skip() {
    let s = Sweep::parse(SWEEP, "mini").unwrap();
    let whole = tmp("sweep-whole");
    let calls = AtomicUsize::new(0);
    let counting = |p: &SweepPoint| {
        calls.fetch_add(1, Ordering::SeqCst);
        fake(p)
    };
    let n = s.points.len();
    let sum = runner::run(&s, &whole, None, &counting).unwrap();
    assert_eq!((sum.ran, sum.skipped), (n, 0));
    // A re-run does nothing.
    let sum = runner::run(&s, &whole, None, &counting).unwrap();
    assert_eq!((sum.ran, sum.skipped), (0, n));
    assert_eq!(calls.load(Ordering::SeqCst), n);
    // Resume after a crash: drop half the rows and cut the last one in half.
    let text = std::fs::read_to_string(&sum.csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut partial = lines[..30].join("\n");
    partial.push('\n');
    partial.push_str(&lines[30][..lines[30].len() / 2]);
    std::fs::write(&sum.csv, partial).unwrap();
    let sum = runner::run(&s, &whole, None, &counting).unwrap();
    assert_eq!((sum.ran, sum.skipped), (n - 29, 29));
    let whole_text = std::fs::read_to_string(&sum.csv).unwrap();
    assert_eq!(whole_text, text, "resumed run gives the same file");

    let sharded = tmp("sweep-shards");
    let mut parts = Vec::new();
    for k in 0..3 {
        let sh: Shard = format!("{k}/3").parse().unwrap();
        let r = runner::run(&s, &sharded, Some(sh), &fake).unwrap();
        assert_eq!(r.ran, s.points.iter().filter(|p| p.index % 3 == k).count());
        parts.push(r.csv);
    }
    let merged = sharded.join("merged.csv");
    assert_eq!(runner::merge(&parts, &merged).unwrap(), n);
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), text);
}

/// Two sweeps over interleaved grids share indices but not points: merged, every row stays,
/// and the boundary is resolved twice as finely; a rerun of the same sweep adds nothing.
#[test]
fn interleaved_sweeps_merge_into_a_finer_grid() {
    let coarse = Sweep::parse(SWEEP, "mini").unwrap();
    let offset = Sweep::parse(
        &SWEEP.replace(
            "from = 1e-4, to = 10.0",
            "from = 1.778279e-4, to = 17.78279",
        ),
        "mini-offset",
    )
    .unwrap();
    let dir = tmp("sweep-interleaved");
    let a = runner::run(&coarse, &dir.join("a"), None, &fake)
        .unwrap()
        .csv;
    let b = runner::run(&offset, &dir.join("b"), None, &fake)
        .unwrap()
        .csv;
    let merged = dir.join("merged.csv");
    let n = coarse.points.len() + offset.points.len();
    assert_eq!(runner::merge(&[a.clone(), b, a], &merged).unwrap(), n);
    let rows = read_rows(&std::fs::read_to_string(&merged).unwrap());
    // kappa w = 0.4: X_b = 0.064 lies between 10^-1.25 and 10^-1 on the merged grid.
    let p = fit::boundary(&rows)
        .into_iter()
        .find(|p| p.kappa_w == 0.4)
        .unwrap();
    assert!(
        (p.rtk2 / (0.05623413f64 * 0.1).sqrt() - 1.0).abs() < 1e-6,
        "{p:?}"
    );
}

/// A point that did not converge, re-run in another sweep with a larger budget: the merge
/// keeps the converged row in its place, whether the re-run is another sweep or the same
/// one again, and an unconverged re-run does not displace a converged one.
#[test]
fn a_converged_rerun_supersedes_an_unconverged_row() {
    let sweep = Sweep::parse(SWEEP, "mini").unwrap();
    let dir = tmp("sweep-supersede");
    let stalled = |p: &SweepPoint| {
        fake(p).map(|mut r| {
            if p.kappa_w == 4.0 {
                r.converged = false;
                r.stop = "max_iterations".into();
                r.regime = Regime::Intermediate;
            }
            r
        })
    };
    let a = runner::run(&sweep, &dir.join("a"), None, &stalled)
        .unwrap()
        .csv;
    // The re-run: only kappa w = 4, under other indices and with X rounded differently.
    let rerun = Sweep::parse(
        &SWEEP
            .replace("kappa_w = [0.2, 0.4, 0.8, 2.0, 4.0]", "kappa_w = [4.0]")
            .replace(
                "from = 1e-4, to = 10.0",
                "from = 1.000001e-4, to = 10.00001",
            ),
        "mini-rerun",
    )
    .unwrap();
    let b = runner::run(&rerun, &dir.join("b"), None, &fake)
        .unwrap()
        .csv;
    let merged = dir.join("merged.csv");
    for order in [[a.clone(), b.clone()], [b, a.clone()]] {
        assert_eq!(runner::merge(&order, &merged).unwrap(), sweep.points.len());
        let rows = read_rows(&std::fs::read_to_string(&merged).unwrap());
        assert!(
            rows.iter().all(|r| r.converged),
            "an unconverged row is left"
        );
        // With kappa w = 4 converged its boundary point is back: X_b = 4 on this grid.
        assert!(fit::boundary(&rows).iter().any(|p| p.kappa_w == 4.0));
    }
    // The same sweep re-run whole (same indices, same X) with a larger budget.
    let again = runner::run(&sweep, &dir.join("c"), None, &fake)
        .unwrap()
        .csv;
    for order in [[a.clone(), again.clone()], [again, a]] {
        assert_eq!(runner::merge(&order, &merged).unwrap(), sweep.points.len());
        let rows = read_rows(&std::fs::read_to_string(&merged).unwrap());
        assert!(
            rows.iter().all(|r| r.converged),
            "an unconverged row is left"
        );
    }
}

#[test]
fn bad_shards_are_refused() {
    for s in ["3/3", "1", "a/b", "0/0", "-1/2"] {
        assert!(s.parse::<Shard>().is_err(), "{s}");
    }
}

#[test]
fn slope_fit_recovers_the_two_laws() {
    let s = Sweep::parse(
        &SWEEP
            .replace(
                "kappa_w = [0.2, 0.4, 0.8, 2.0, 4.0]",
                "kappa_w = { from = 0.05, to = 8.0, count = 12, log = true }",
            )
            .replace("count = 11", "count = 61")
            .replace("from = 1e-4", "from = 1e-5"),
        "fit",
    )
    .unwrap();
    let rows: Vec<Row> = s.points.iter().map(|p| fake(p).unwrap()).collect();
    let (lo, hi) = fit::slopes(&rows, 1.0);
    let (lo, hi) = (lo.unwrap(), hi.unwrap());
    assert!((lo.slope - 3.0).abs() < 0.15, "{lo:?}");
    assert!((hi.slope - 1.0).abs() < 0.15, "{hi:?}");
    let _ = read_rows("");
}

#[test]
fn prefactor_fit_recovers_the_transition_model() {
    use ribbonfab::theory::transitions::{boundary_x, Calibration};
    // Rows classified by the transition model itself with k = 0.2: the fit must give k back
    // to within the grid's resolution (X steps by 10^0.05, so k within 12%), and the
    // measured slopes must match the model's through the same kappa w.
    let cal = Calibration { k: 0.2, band: 1.0 };
    let s = Sweep::parse(
        &SWEEP
            .replace(
                "kappa_w = [0.2, 0.4, 0.8, 2.0, 4.0]",
                "kappa_w = [0.25, 0.5, 1.0, 2.0, 4.0, 6.0, 8.0, 12.0]",
            )
            .replace("count = 11", "count = 141")
            .replace("to = 10.0", "to = 100.0")
            .replace("from = 1e-4", "from = 1e-5"),
        "model",
    )
    .unwrap();
    let rows: Vec<Row> = s
        .points
        .iter()
        .map(|p| {
            let mut r = fake(p).unwrap();
            let xb = boundary_x(&cal, p.kappa_w);
            r.regime = if p.rtk2 < xb {
                Regime::Faceted
            } else {
                Regime::Toroidal
            };
            r
        })
        .collect();
    let b = fit::boundary(&rows);
    assert_eq!(b.len(), 8);
    let k = fit::prefactor(&b).unwrap();
    assert!(
        (k / 0.2).ln().abs() < 0.05 * std::f64::consts::LN_10,
        "k = {k}"
    );
    let small: Vec<_> = b.iter().copied().filter(|p| p.kappa_w < 1.0).collect();
    let measured = fit::slope(&small).unwrap().slope;
    assert!((measured - 3.0).abs() < 0.1, "{measured}");
    let large: Vec<_> = b.iter().copied().filter(|p| p.kappa_w >= 6.0).collect();
    let (m, model) = (
        fit::slope(&large).unwrap().slope,
        fit::model_slope(&large).unwrap().slope,
    );
    assert!(
        model < 2.0,
        "the model's slope past the closed torus: {model}"
    );
    assert!((m - model).abs() < 0.3, "measured {m} vs model {model}");
}

#[test]
fn real_points_solve_like_a_prediction() {
    // The sweep's point solve is the prediction's (same nucleation and classification): a
    // thick toroidal half-ring gives a converged toroidal row with lambda near eq. lambda.
    let s = Sweep::parse(
        &SWEEP
            .replace("kappa_w = [0.2, 0.4, 0.8, 2.0, 4.0]", "kappa_w = [1.0]")
            .replace(
                "rtk2 = { from = 1e-4, to = 10.0, count = 11, log = true }",
                "rtk2 = [1.0]",
            )
            .replace("[grid]", "[solver]\ntarget_triangles = 400\n[grid]"),
        "real",
    )
    .unwrap();
    let r = ribbonfab::sweep::solve_point(&s.points[0], &s.solver).unwrap();
    assert!(r.converged);
    assert_eq!(
        (r.regime, r.analytic_regime),
        (Regime::Toroidal, Regime::Toroidal)
    );
    let lam = r.lambda.unwrap();
    assert!(
        (lam / r.analytic_lambda - 1.0).abs() < 0.02,
        "{lam} vs {}",
        r.analytic_lambda
    );
    assert_eq!(r.facets, None);
}

#[test]
fn a_run_counts_converged_and_stopped_points_and_names_the_skipped_ones() {
    let s = Sweep::parse(SWEEP, "mini").unwrap();
    // Every grid point is either solved or skipped with a reason, and none is both.
    assert_eq!(s.points.len() + s.skipped.len(), 55);
    assert!(!s.skipped.is_empty());
    for k in &s.skipped {
        let ratio = k.thickness_mm / 10.0;
        assert!(!(1e-4..=0.2).contains(&ratio), "{k:?}");
        let why = if ratio > 0.2 { "too thick" } else { "thinner" };
        assert!(k.reason.contains(why), "{k:?}");
        assert!(s.points.iter().all(|p| p.index != k.index));
    }
    // A stand-in solver whose every third point stops at its iteration budget.
    let stopping = |p: &SweepPoint| {
        let mut r = fake(p)?;
        if p.index.is_multiple_of(3) {
            r.converged = false;
            r.stop = "max_iterations".into();
        }
        Ok(r)
    };
    let dir = tmp("sweep-stopped");
    let sum = runner::run(&s, &dir, None, &stopping).unwrap();
    let stopped = s
        .points
        .iter()
        .filter(|p| p.index.is_multiple_of(3))
        .count();
    assert_eq!(sum.ran, s.points.len());
    assert_eq!(sum.stopped.len(), stopped);
    assert_eq!(sum.converged, s.points.len() - stopped);
    assert!(sum
        .stopped
        .iter()
        .all(|(i, stop)| i.is_multiple_of(3) && stop == "max_iterations"));
}

#[test]
fn the_model_is_fitted_only_from_enough_boundary_points() {
    let s = Sweep::parse(SWEEP, "mini").unwrap();
    let rows: Vec<Row> = s.points.iter().map(|p| fake(p).unwrap()).collect();
    let full = ribbonfab::commands::sweep::slope_lines(&rows, "");
    assert!(
        full.iter().any(|l| l.starts_with("fitted model: k = ")),
        "{full:?}"
    );
    // One kappa w line holds one boundary point: no slope, no constant, and the reason.
    let one: Vec<Row> = rows.iter().filter(|r| r.kappa_w == 2.0).cloned().collect();
    assert_eq!(fit::boundary(&one).len(), 1);
    let lines = ribbonfab::commands::sweep::slope_lines(&one, "; merge the shards");
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].contains("not fitted, 1 boundary point(s)") && lines[0].contains("merge"),
        "{lines:?}"
    );
}
