//! A solve's memory and time, estimated before it runs: the estimate follows the mesh,
//! brackets the peak a real solve measures, and a solve that would not fit is refused with
//! a mesh that does fit.

use crate::common::{bin, tempdir};
use ribbonfab::predict::{inputs, memory, Inputs};
use ribbonfab::profile::ProfileSet;
use ribbonfab::shell::budget;
use ribbonfab::spec::Spec;
use std::process::Command;

/// How far apart the estimated and the measured peak may be (either way), as docs/memory.md
/// states it from the mesh ladder.
const STATED_FACTOR: f64 = 1.5;

fn half_ring(triangles: usize) -> String {
    format!(
        "name = \"m\"\n[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\n\
         thickness_mm = 0.25\nkappa_per_mm = 0.157\npoisson = 0.36\n\
         [solver]\ntarget_triangles = {triangles}\n"
    )
}

fn inputs_of(triangles: usize) -> Inputs {
    let spec = Spec::parse(&half_ring(triangles)).unwrap();
    inputs(&spec, &ProfileSet::bundled()).unwrap().0
}

/// Peak bytes, factor fill and time per iteration all grow with the mesh, and the closed
/// form (no mesh built) stays within a factor of two of the estimate from the real pattern.
#[test]
fn the_estimate_grows_with_the_mesh_and_the_closed_form_follows_it() {
    let mut last: Option<budget::Estimate> = None;
    for t in [1000, 4000, 16000, 64000] {
        let i = inputs_of(t);
        let e = budget::estimate(&i.problem, &i.options).unwrap();
        let c = budget::closed_form(&i.problem, &i.options);
        assert_eq!(
            c.triangles, e.triangles,
            "both count the mesh the solve builds"
        );
        let ratio = c.peak_bytes as f64 / e.peak_bytes as f64;
        assert!(
            (0.5..2.0).contains(&ratio),
            "{t}: closed form / estimate = {ratio}"
        );
        if let Some(p) = last {
            assert!(e.triangles > p.triangles);
            assert!(e.peak_bytes > p.peak_bytes, "{t}: {e:?} after {p:?}");
            assert!(e.factor_entries > p.factor_entries && e.iteration_s > p.iteration_s);
            // Bytes per triangle do not fall: the factor fills faster than the mesh grows.
            let per = |x: &budget::Estimate| x.peak_bytes as f64 / x.triangles as f64;
            assert!(
                per(&e) >= 0.95 * per(&p),
                "{t}: {} then {}",
                per(&p),
                per(&e)
            );
        }
        last = Some(e);
    }
}

/// The `memory` a real `predict --json` reports: the child's own VmHWM lies within the
/// stated factor of the estimate made before the solve.
#[test]
fn the_estimate_brackets_the_measured_peak_of_a_mid_size_solve() {
    let dir = tempdir("memory-peak");
    let spec = dir.join("m.toml");
    std::fs::write(&spec, half_ring(28000)).unwrap();
    let o = Command::new(bin())
        .args(["predict", spec.to_str().unwrap(), "--json", "--quiet"])
        .env_remove(memory::LIMIT_ENV)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &json["memory"];
    let est = m["estimated_peak_bytes"].as_f64().unwrap();
    let measured = m["measured_peak_bytes"]
        .as_f64()
        .expect("Linux reports VmHWM");
    let ratio = measured / est;
    assert!(
        (1.0 / STATED_FACTOR..=STATED_FACTOR).contains(&ratio),
        "measured {measured} / estimated {est} = {ratio}"
    );
    assert!(m["estimated_s"].as_f64().unwrap() > 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The number after `{key} = ` in an error message.
fn suggested(stderr: &str, key: &str) -> usize {
    let at = stderr
        .find(&format!("{key} = "))
        .expect("the error suggests a value")
        + key.len();
    stderr[at + 3..]
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect::<String>()
        .parse()
        .unwrap()
}

/// A request far over the limit is refused before any solve: the error names the key, the
/// memory available and a mesh that fits, and nothing is written to the output folder.
#[test]
fn a_solve_that_does_not_fit_is_refused_with_a_mesh_that_does_and_writes_nothing() {
    let dir = tempdir("memory-refuse");
    let spec = dir.join("m.toml");
    std::fs::write(&spec, half_ring(400_000)).unwrap();
    let out = dir.join("out");
    let o = Command::new(bin())
        .args([
            "predict",
            spec.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .env(memory::LIMIT_ENV, "120")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "refused: {stderr}");
    assert!(stderr.contains("solver.target_triangles"), "{stderr}");
    assert!(
        stderr.contains("120 MiB"),
        "names the memory available: {stderr}"
    );
    assert!(!out.exists(), "nothing written");
    let fits = suggested(&stderr, "solver.target_triangles");
    let limit = 120 * 1024 * 1024;
    let at = |t: usize| memory::estimate(&inputs_of(t)).unwrap().peak_bytes;
    assert!(at(fits) <= limit, "the suggested {fits} fits: {}", at(fits));
    assert!(
        at(2 * fits) > limit,
        "and is near the largest that fits ({fits})"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Just over the exact estimate of a modest mesh (where the closed form alone would not
/// decide), the check refuses with that estimate; just over it, it passes.
#[test]
fn the_check_refuses_by_the_exact_estimate_and_passes_what_fits() {
    let i = inputs_of(20000);
    let cost = memory::estimate(&i).unwrap();
    let e = memory::check(&i, Some(cost.peak_bytes - 1)).unwrap_err();
    match e {
        ribbonfab::error::Error::Memory {
            ref key,
            estimated_bytes,
            fits,
            ..
        } => {
            assert_eq!(key, "solver.target_triangles");
            assert_eq!(estimated_bytes, cost.peak_bytes);
            assert!(fits < 20000 && fits > 10000, "fits {fits}");
            let f = memory::estimate(&inputs_of(fits)).unwrap();
            assert!(f.peak_bytes < cost.peak_bytes);
        }
        other => panic!("expected a memory error, got {other}"),
    }
    let ok = memory::check(&i, Some(cost.peak_bytes)).unwrap();
    assert_eq!(ok.peak_bytes, cost.peak_bytes);
}
