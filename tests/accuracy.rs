//! Accuracy on demand: `[solver] tolerance_overcurvature` picks the
//! coarsest mesh the measured error model says meets the target; checked against a
//! Richardson estimate computed here, and against the work of the default mesh.

use ribbonfab::bench::richardson;
use ribbonfab::predict::accuracy::{self, LAMBDA_MODEL, SAFETY};
use ribbonfab::predict::inputs;
use ribbonfab::profile::ProfileSet;
use ribbonfab::shell::{self, SolveOptions};
use ribbonfab::spec::Spec;

/// The reference kappa w = pi/2 half-ring, with an optional `[solver]` table.
fn half_ring(solver: &str) -> Spec {
    let text = format!(
        "name = \"acc\"\n[ribbon]\nmid_radius_mm = 100.0\nwidth_mm = 10.0\nopening_deg = 180.0\n\
         thickness_mm = 0.5\npoisson = 0.5\nkappa_w = {:?}\n{solver}",
        std::f64::consts::FRAC_PI_2
    );
    Spec::parse(&text).unwrap()
}

#[test]
fn asked_for_half_a_percent_the_chosen_mesh_delivers_it_for_less_work() {
    let target = 0.005;
    let spec = half_ring("[solver]\ntolerance_overcurvature = 0.005\ninitial = \"flat\"\n");
    let (chosen, warnings) = inputs(&spec, &ProfileSet::bundled()).unwrap();
    let choice = chosen.accuracy.expect("the chooser ran");
    assert!(warnings.iter().any(|w| w.contains("estimated error")));
    assert!(SAFETY * choice.estimated_error <= target && choice.meets_target);
    let (default, _) = inputs(
        &half_ring("[solver]\ninitial = \"flat\"\n"),
        &ProfileSet::bundled(),
    )
    .unwrap();
    assert!(default.accuracy.is_none());

    let a = shell::solve(&chosen.problem, &chosen.options).unwrap();
    let d = shell::solve(&default.problem, &default.options).unwrap();
    assert!(a.converged && d.converged);

    // The converged lambda, from three meshes finer than both runs.
    let fine: Vec<shell::Solution> = [8usize, 12, 16]
        .iter()
        .map(|&n| {
            let o = SolveOptions {
                mesh_size_mm: Some(10.0 / n as f64),
                tolerance: 1e-9,
                ..SolveOptions::default()
            };
            shell::solve(&chosen.problem, &o).unwrap()
        })
        .collect();
    let h = [0, 1, 2].map(|i| richardson::mesh_size(fine[i].triangles));
    let f = [0, 1, 2].map(|i| fine[i].overcurvature.unwrap());
    let est = richardson::extrapolate(h, f).expect("monotone convergence");
    // The element is second order in h (the ladder observes p = 1.8 .. 1.9).
    assert!((1.5..2.5).contains(&est.order), "order {}", est.order);
    let lambda = a.overcurvature.unwrap();
    let err = ((lambda - est.value) / est.value).abs();
    assert!(err < target, "lambda {lambda} vs {} : {err}", est.value);
    eprintln!(
        "chosen: {} across, {} triangles x {} it, {:.3} s, lambda {lambda:.7}, error {err:.2e} (model {:.2e}); default: {} triangles x {} it, {:.3} s; extrapolated {:.7} (p = {:.2})",
        choice.across, a.triangles, a.iterations, a.wall_s, choice.estimated_error,
        d.triangles, d.iterations, d.wall_s, est.value, est.order
    );
    // The model's estimate holds within its safety factor.
    assert!(
        err <= SAFETY * choice.estimated_error,
        "{err} vs {choice:?}"
    );
    // Less work than the default mesh: triangles x Newton iterations.
    assert!(
        a.triangles * a.iterations < d.triangles * d.iterations,
        "chosen {} x {} vs default {} x {}",
        a.triangles,
        a.iterations,
        d.triangles,
        d.iterations
    );
}

#[test]
fn a_given_mesh_wins_over_the_accuracy_target() {
    let spec = half_ring("[solver]\ntolerance_overcurvature = 0.005\nmesh_size_mm = 0.5\n");
    let (i, _) = inputs(&spec, &ProfileSet::bundled()).unwrap();
    assert!(i.accuracy.is_none());
    assert_eq!(i.options.mesh_size_mm, Some(0.5));
}

#[test]
fn tighter_targets_choose_finer_meshes_that_meet_them() {
    let mut last = 0;
    for target in [0.05, 0.01, 0.005, 0.002, 0.001, 0.0005, 0.0001] {
        let c = accuracy::choose(target, 10.0);
        assert!(c.across >= last && c.across.is_multiple_of(2), "{c:?}");
        assert!(c.meets_target && SAFETY * c.estimated_error <= target);
        // The coarsest such mesh: two fewer cells would miss the target.
        if c.across > 2 {
            assert!(SAFETY * LAMBDA_MODEL.error(c.across - 2) > target, "{c:?}");
        }
        assert!((c.mesh_size_mm - 10.0 / c.across as f64).abs() < 1e-15);
        // The Newton tolerance's own error stays a tenth of the target.
        let tol_err = if c.tolerance == accuracy::NEWTON_TOLERANCE {
            accuracy::NEWTON_TOLERANCE_ERROR
        } else {
            0.0
        };
        assert!(tol_err <= 0.1 * target, "{c:?}");
        last = c.across;
    }
    // Beyond the finest allowed mesh the chooser says so.
    let c = accuracy::choose(1e-9, 10.0);
    assert!(!c.meets_target && c.across == accuracy::MAX_ACROSS);
}

#[test]
fn richardson_recovers_a_known_order_on_unequal_ratios() {
    let h = [1.0, 0.7, 0.45];
    let f = h.map(|x: f64| 1.25 + 0.04 * x.powf(2.0));
    let e = richardson::extrapolate(h, f).unwrap();
    assert!(
        (e.order - 2.0).abs() < 1e-9 && (e.value - 1.25).abs() < 1e-13,
        "{e:?}"
    );
    // Oscillating values have no order.
    assert!(richardson::extrapolate(h, [1.0, 1.2, 1.1]).is_none());
}

mod report {
    use ribbonfab::bench::cases;
    use ribbonfab::bench::ladder::{CaseResult, Estimate, Run};
    use ribbonfab::bench::report;
    use ribbonfab::bench::richardson::Extrapolation;
    use ribbonfab::shell::StopReason;

    fn run(across: usize, tolerance: f64, wall_s: f64, value: f64) -> Run {
        Run {
            across,
            triangles: 60 * across * across,
            tolerance,
            iterations: 8,
            wall_s,
            stop: StopReason::Converged,
            overcurvature: Some(value),
            energy: 1e-6,
            facets: None,
            value,
        }
    }

    /// lambda = 1 + 0.1 n^-2 exactly, on five meshes, plus a slower loose-tolerance run.
    fn synthetic() -> CaseResult {
        let f = |n: usize| 1.0 + 0.1 * (n as f64).powi(-2);
        let mut runs: Vec<Run> = [4usize, 6, 8, 12, 16, 24]
            .iter()
            .map(|&n| run(n, 1e-9, 0.01 * (n * n) as f64, f(n)))
            .collect();
        // Dominated: slower than the n = 6 run and less accurate.
        runs.push(run(4, 1e-2, 0.5, f(4) + 1e-3));
        let mut r = CaseResult {
            case: cases::half_ring_half_pi(),
            runs,
            estimate: None,
            energy_estimate: None,
            default_run: run(8, 1e-8, 0.7, f(8)),
        };
        r.estimate = Some(Estimate {
            symbol: "lambda",
            finest: Extrapolation {
                value: 1.0,
                order: 2.0,
            },
            coarser: None,
        });
        r
    }

    #[test]
    fn pareto_front_and_error_model_of_a_known_power_law() {
        let r = synthetic();
        // Every reference run improves on the last and costs more: all on the front; the
        // loose run is dominated.
        let front = r.pareto();
        assert_eq!(front, vec![0, 1, 2, 3, 4, 5]);
        // The fit sees n = 4, 6, 8 (the three finest made the estimate): C = 0.1, p = 2.
        let (c, p) = r.error_model().unwrap();
        assert!((c - 0.1).abs() < 1e-9 && (p - 2.0).abs() < 1e-9, "{c} {p}");
        let e = r.error(&r.runs[0]).unwrap();
        assert!((e - 0.1 / 16.0 / 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_ladder_without_an_extrapolation_is_measured_against_its_finest_mesh() {
        // U falls, rises, falls: no monotone Richardson estimate.
        let mut r = synthetic();
        r.estimate = None;
        for (run, v) in r
            .runs
            .iter_mut()
            .zip([1.00, 1.05, 1.03, 1.049, 1.0425, 1.0440])
        {
            run.value = v;
        }
        let finest = r.finest_reference().unwrap();
        assert_eq!((finest.run.across, finest.next_across), (24, 16));
        assert!((finest.gap - (1.0425f64 - 1.044).abs() / 1.044).abs() < 1e-12);
        // Errors against the finest mesh, none for the finest itself, and no power law.
        let e = r.error(&r.runs[0]).unwrap();
        assert!((e - 0.044 / 1.044).abs() < 1e-12, "{e}");
        assert_eq!(r.error(&r.runs[5]), None);
        assert_eq!(r.error_model(), None);
        let machine = report::Machine {
            cpu: "cpu".into(),
            cores: 2,
            rustc: "rustc".into(),
            command: "ribbonfab bench".into(),
        };
        let md = report::markdown(std::slice::from_ref(&r), &machine, "b.svg");
        assert!(
            md.contains("errors are relative to the finest mesh"),
            "{md}"
        );
        assert!(
            md.contains("not monotone") && md.contains("gap 1.44e-3"),
            "{md}"
        );
        assert!(!md.contains("error model ("), "{md}");
    }

    #[test]
    fn document_and_plot_show_every_run() {
        let r = synthetic();
        let machine = report::Machine {
            cpu: "test cpu".into(),
            cores: 2,
            rustc: "rustc test".into(),
            command: "ribbonfab bench -o docs".into(),
        };
        let md = report::markdown(std::slice::from_ref(&r), &machine, "benchmarks.svg");
        assert!(md.contains("ribbonfab bench -o docs") && md.contains("test cpu"));
        let rows = md
            .lines()
            .filter(|l| l.starts_with("| ") && l.contains("converged"))
            .count();
        assert_eq!(rows, r.runs.len() + 1, "one row per run plus the default");
        assert!(md.contains("relative error = 0.1000 n^(-2.000)"), "{md}");
        let svg = report::plot(std::slice::from_ref(&r));
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let markers = doc
            .descendants()
            .filter(|n| n.has_tag_name("circle"))
            .count();
        assert_eq!(markers, r.runs.len());
        // Same input, same bytes.
        assert_eq!(svg, report::plot(std::slice::from_ref(&r)));
    }
}

/// `bench` never replaces earlier results silently: a named folder that holds them is
/// refused before any solve, and the default is a new folder.
#[test]
fn bench_refuses_a_folder_with_results_and_defaults_to_a_new_one() {
    let dir = crate::common::tempdir("bench-folder");
    let md = dir.join("benchmarks.md");
    std::fs::write(&md, "earlier results\n").unwrap();
    let out = std::process::Command::new(crate::common::bin())
        .args(["bench", "--quick", "-o", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--overwrite") && err.contains("benchmarks.md"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&md).unwrap(), "earlier results\n");
    std::fs::create_dir(dir.join("ribbonfab-bench-1")).unwrap();
    assert_eq!(
        ribbonfab::commands::bench::fresh_folder(&dir),
        dir.join("ribbonfab-bench-2")
    );
}

/// The faceted ring's ladder is meshed as `predict` meshes it by default, 12 rows across
/// (3.5 per radian of kappa w = pi) and the columns of the budget, every rung with that
/// cell aspect; each rung starts from the default solve's state carried over, so the rung
/// of the default's own mesh only polishes that state.
#[test]
fn the_faceted_ladder_keeps_predicts_cells_and_starts_from_its_state() {
    use ribbonfab::bench::{cases, ladder};
    let case = cases::all()
        .unwrap()
        .into_iter()
        .find(|c| c.id == "faceted-ring")
        .unwrap();
    let plan = ladder::Plan {
        across: vec![6, 12],
        tolerances: vec![1e-9],
        tolerance_sweep_max_across: 0,
        slow_max_across: 12,
        max_iterations: 200,
    };
    let r = ladder::run_case(&case, &plan, &mut |_| {}).unwrap();
    let d = &r.default_run;
    // 12 rows by 146 columns: predict's default budget of 3500.
    assert_eq!(d.triangles, 2 * 12 * 146);
    assert_eq!(d.facets, Some(6));
    let [six, twelve] = &r.runs[..] else {
        panic!("{:?}", r.runs)
    };
    // Half the rows and half the columns (73, made even around the ring).
    assert_eq!((six.across, six.triangles), (6, 2 * 6 * 74));
    assert_eq!(twelve.triangles, d.triangles);
    // Carried over onto its own mesh the default state is already the minimum: polishing
    // it to a tighter tolerance moves U by far less than any mesh step does.
    assert!(twelve.iterations >= d.iterations);
    assert!(
        ((twelve.value - d.value) / d.value).abs() < 1e-8,
        "{} {}",
        twelve.value,
        d.value
    );
    assert!(((six.value - d.value) / d.value).abs() > 1e-3);
    assert!(twelve.stop == shell::StopReason::Converged && six.stop == twelve.stop);
}
