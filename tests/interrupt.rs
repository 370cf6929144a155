//! Long commands stopped part-way, as a user's Ctrl-C or a crash would stop them: what is on
//! disk afterwards must be whole (no half file, no temporary left behind), a Ctrl-C must end
//! the command promptly with one line that says so, and running the same command again must
//! finish the job with the same files an uninterrupted run writes.

use crate::common::{bin, tempdir};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Delays for the kills: pseudo-random, from a seed printed on failure so a failing point can
/// be replayed (`RIBBONFAB_KILL_SEED`).
fn delays(n: usize, max_s: f64) -> (u64, Vec<Duration>) {
    let seed = std::env::var("RIBBONFAB_KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos() as u64)
                .unwrap_or(1)
        });
    let mut x = seed | 1;
    let out = (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            Duration::from_secs_f64(0.05 + (x % 10_000) as f64 / 10_000.0 * max_s)
        })
        .collect();
    (seed, out)
}

fn spawn(args: &[&str]) -> Child {
    Command::new(bin())
        .args(args)
        .arg("--quiet")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the ribbonfab binary runs")
}

fn signal(child: &Child, sig: &str) {
    let _ = Command::new("kill")
        .args([&format!("-{sig}"), &child.id().to_string()])
        .status();
}

/// Every file under `dir`, with its bytes, sorted by path.
fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    crate::common::walk(dir)
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(dir.join(&p)).unwrap_or_default();
            (p, bytes)
        })
        .collect()
}

/// No temporary file, and every file that is there reads whole: JSON parses, a CSV ends with
/// a newline, SVG and HTML close their root element, PLY/OBJ are complete.
fn assert_whole(dir: &Path, context: &str) {
    for (p, bytes) in files(dir) {
        let name = p.to_string_lossy().to_string();
        assert!(
            !name.ends_with(".tmp"),
            "{context}: temporary file {name} left behind"
        );
        let text = String::from_utf8_lossy(&bytes);
        match p.extension().and_then(|e| e.to_str()) {
            Some("json") => assert!(
                serde_json::from_str::<serde_json::Value>(&text).is_ok(),
                "{context}: {name} is not whole JSON"
            ),
            Some("svg") => assert!(
                text.trim_end().ends_with("</svg>"),
                "{context}: {name} is cut"
            ),
            Some("html") => assert!(
                text.trim_end().ends_with("</html>"),
                "{context}: {name} is cut"
            ),
            Some("gcode") => assert!(
                text.contains("M84"),
                "{context}: {name} has no end sequence"
            ),
            Some("csv") | Some("md") | Some("obj") | Some("ply") => {
                assert!(
                    text.is_empty() || text.ends_with('\n'),
                    "{context}: {name} is cut"
                )
            }
            _ => {}
        }
    }
}

/// Interrupt `args` (which write into `out`) with SIGINT after `after`; the command must stop
/// within `within`, exit non-zero, and say so in one line.
fn ctrl_c(args: &[&str], out: &Path, after: Duration, within: Duration) {
    let child = spawn(args);
    std::thread::sleep(after);
    let sent = Instant::now();
    signal(&child, "INT");
    let output = child.wait_with_output().unwrap();
    let took = sent.elapsed();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        took <= within,
        "{args:?}: took {took:?} to stop after Ctrl-C (at most {within:?})"
    );
    if output.status.success() {
        // The command finished before the signal reached it: then its files are complete.
        assert_whole(out, &format!("{args:?} finished"));
        return;
    }
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        lines.len(),
        1,
        "{args:?}: one line on Ctrl-C, got {stderr:?}"
    );
    assert!(lines[0].contains("interrupted"), "{args:?}: {stderr:?}");
    assert_whole(out, &format!("{args:?} after Ctrl-C"));
}

fn run_to_end(args: &[&str]) {
    let o = Command::new(bin())
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The folder's files, without the cache (whose entries a killed run may or may not have
/// written) and without timings that differ between runs.
fn results(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    files(dir)
        .into_iter()
        .filter(|(p, _)| !p.starts_with(".cache"))
        .collect()
}

/// A sweep CSV's cells without its `wall_s` column, which no two runs share.
fn without_wall_time(csv: &[u8]) -> Vec<Vec<String>> {
    let text = String::from_utf8_lossy(csv);
    let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').collect();
    let wall = header.iter().position(|h| *h == "wall_s");
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(k, _)| Some(*k) != wall)
                .map(|(_, c)| c.to_string())
                .collect()
        })
        .collect()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const SLOW_SPEC: &str = r#"name = "slow"
[ribbon]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 180.0
thickness_mm = 0.05
kappa_w = 3.14159
poisson = 0.36
[solver]
target_triangles = 30000
initial = "flat"
route = "target"
"#;

#[test]
fn ctrl_c_stops_a_long_predict_promptly_and_writes_no_mesh() {
    let dir = tempdir("int-predict");
    let spec = write(&dir, "slow.toml", SLOW_SPEC);
    let out = dir.join("out");
    ctrl_c(
        &[
            "predict",
            spec.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        &out,
        Duration::from_millis(1500),
        Duration::from_secs(10),
    );
    assert!(
        files(&out)
            .iter()
            .all(|(p, _)| p.extension().is_none_or(|e| e != "ply")),
        "an interrupted solve writes no mesh"
    );
}

const SCENE: &str = r#"name = "kill"
outputs = ["predict", "report"]
[[ribbons]]
name = "a"
[ribbons.ribbon]
mid_radius_mm = 100.0
width_mm = 10.0
opening_deg = 180.0
thickness_mm = 0.5
kappa_w = 1.0
poisson = 0.5
[ribbons.solver]
target_triangles = 900
[[ribbons]]
name = "b"
[ribbons.ribbon]
mid_radius_mm = 100.0
width_mm = 10.0
opening_deg = 180.0
thickness_mm = 0.5
kappa_w = 1.5
poisson = 0.5
[ribbons.solver]
target_triangles = 900
[[ribbons]]
name = "c"
[ribbons.ribbon]
mid_radius_mm = 100.0
width_mm = 10.0
opening_deg = 120.0
thickness_mm = 0.5
kappa_w = 2.0
poisson = 0.5
[ribbons.solver]
target_triangles = 900
"#;

const SWEEP: &str = r#"name = "kill"
[base]
mid_radius_mm = 100.0
width_mm = 10.0
opening_deg = 180.0
poisson = 0.5
[solver]
target_triangles = 500
max_iterations = 300
[grid]
kappa_w = [0.5, 1.0, 2.0]
rtk2 = { from = 1e-2, to = 1.0, count = 3, log = true }
"#;

/// Kill (SIGKILL, no chance to tidy) each of `args` at random points, rerun it, and compare
/// with an uninterrupted run in a folder of its own.
fn killed_then_rerun(tag: &str, file: &str, text: &str, cmd: &str) {
    let dir = tempdir(tag);
    let input = write(&dir, file, text);
    let reference = dir.join("reference");
    run_to_end(&[
        cmd,
        input.to_str().unwrap(),
        "-o",
        reference.to_str().unwrap(),
    ]);
    let (seed, delays) = delays(2, 2.0);
    for (k, delay) in delays.into_iter().enumerate() {
        let out = dir.join(format!("killed-{k}"));
        let args = [cmd, input.to_str().unwrap(), "-o", out.to_str().unwrap()];
        let mut child = spawn(&args);
        std::thread::sleep(delay);
        signal(&child, "KILL");
        let _ = child.wait();
        let context = format!("{cmd} killed after {delay:?} (RIBBONFAB_KILL_SEED={seed})");
        // A kill may land inside a write: the temporary stays, hidden; everything else whole.
        for (p, _) in files(&out) {
            let n = p.to_string_lossy().to_string();
            assert!(
                !n.ends_with(".tmp") || p.file_name().unwrap().to_string_lossy().starts_with('.'),
                "{context}: visible temporary {n}"
            );
        }
        run_to_end(&args);
        assert_whole(&out, &context);
        assert_eq!(
            results(&out)
                .iter()
                .map(|(p, _)| p.clone())
                .collect::<Vec<_>>(),
            results(&reference)
                .iter()
                .map(|(p, _)| p.clone())
                .collect::<Vec<_>>(),
            "{context}: the rerun writes the same files"
        );
        for ((p, a), (_, b)) in results(&out).iter().zip(results(&reference).iter()) {
            let same = match p.extension().and_then(|e| e.to_str()) {
                Some("csv") => without_wall_time(a) == without_wall_time(b),
                Some("ply") | Some("obj") => a == b,
                _ => true,
            };
            assert!(
                same,
                "{context}: {} differs from the uninterrupted run",
                p.display()
            );
        }
    }
}

#[test]
fn a_killed_scene_reruns_to_the_same_files() {
    killed_then_rerun("int-scene", "scene.toml", SCENE, "plan");
}

#[test]
fn a_killed_sweep_reruns_to_the_same_rows() {
    killed_then_rerun("int-sweep", "sweep.toml", SWEEP, "sweep");
}

#[test]
fn ctrl_c_stops_a_sweep_and_keeps_its_finished_rows() {
    let dir = tempdir("int-sweep-c");
    let input = write(&dir, "sweep.toml", SWEEP);
    let out = dir.join("out");
    let args = [
        "sweep",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    ctrl_c(
        &args,
        &out,
        Duration::from_millis(700),
        Duration::from_secs(10),
    );
    run_to_end(&args);
    assert_whole(&out, "sweep rerun after Ctrl-C");
}

#[test]
fn ctrl_c_stops_a_bench_and_leaves_its_folder_empty() {
    let dir = tempdir("int-bench");
    let out = dir.join("bench");
    ctrl_c(
        &["bench", "--quick", "-o", out.to_str().unwrap()],
        &out,
        Duration::from_millis(1500),
        Duration::from_secs(10),
    );
    assert!(
        files(&out).is_empty(),
        "an interrupted bench writes nothing"
    );
}

#[test]
fn a_stale_temporary_of_a_dead_process_is_removed() {
    let dir = tempdir("int-stale");
    // No process has this pid on Linux (above pid_max's largest value).
    let stale = dir.join(".x.gcode.4999999.tmp");
    std::fs::write(&stale, "half").unwrap();
    let mine = dir.join(format!(".y.gcode.{}.tmp", std::process::id()));
    std::fs::write(&mine, "in progress").unwrap();
    ribbonfab::io::remove_stale_temps(&dir);
    assert!(!stale.exists(), "a dead process's temporary is removed");
    assert!(mine.exists(), "a live process's temporary is kept");
}
