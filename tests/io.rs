//! Output paths built from input: a name from a spec, scene or sweep file must never put a
//! file outside the folder the user named, whether by `..`, an absolute path, a separator,
//! or a symbolic link inside the output folder that leads out of it.

use crate::common::{bin, tempdir};
use std::path::Path;
use std::process::Command;

fn ribbonfab(args: &[&str]) -> std::process::Output {
    Command::new(bin())
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap()
}

/// Every file below `dir`, as paths relative to it.
fn tree(dir: &Path) -> Vec<String> {
    crate::common::walk(dir)
        .iter()
        .map(|p| p.display().to_string())
        .collect()
}

const SPEC: &str = r#"[ribbon]
mid_radius_mm = 100.0
width_mm = 10.0
opening_deg = 180.0
thickness_mm = 0.5
kappa_w = 1.0
poisson = 0.5
[solver]
target_triangles = 300
"#;

const BAD_NAMES: [&str; 6] = [
    "../../escaped",
    "..",
    "/tmp/ribbonfab-escaped",
    "a/b",
    "a\\\\b",
    ".hidden",
];

#[test]
fn a_spec_name_cannot_write_outside_the_output_folder() {
    for (k, name) in BAD_NAMES.iter().enumerate() {
        let dir = tempdir(&format!("io-spec-{k}"));
        let spec = dir.join("s.toml");
        std::fs::write(&spec, format!("name = \"{name}\"\n{SPEC}")).unwrap();
        let out = dir.join("out/a/b");
        for args in [
            vec![
                "predict",
                spec.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ],
            vec![
                "print",
                spec.to_str().unwrap(),
                "-o",
                out.join("x.gcode").to_str().unwrap(),
            ],
        ] {
            let o = ribbonfab(&args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{name:?}: {args:?} must be refused");
            assert!(
                stderr.contains("`name`"),
                "{name:?}: the error names the key: {stderr}"
            );
        }
        assert_eq!(
            tree(&dir),
            vec!["s.toml".to_string()],
            "{name:?}: nothing written"
        );
        assert!(!Path::new("/tmp/ribbonfab-escaped.ply").exists());
    }
}

#[test]
fn a_sweep_name_cannot_write_outside_the_output_folder() {
    for (k, name) in BAD_NAMES.iter().enumerate() {
        let dir = tempdir(&format!("io-sweep-{k}"));
        let sweep = dir.join("s.toml");
        std::fs::write(
            &sweep,
            format!(
                "name = \"{name}\"\n[base]\nmid_radius_mm = 100.0\nwidth_mm = 10.0\n\
                 opening_deg = 180.0\npoisson = 0.5\n[solver]\ntarget_triangles = 300\n\
                 [grid]\nkappa_w = [0.5]\nrtk2 = [0.1]\n"
            ),
        )
        .unwrap();
        let out = dir.join("out/a");
        let o = ribbonfab(&[
            "sweep",
            sweep.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name:?}: the sweep must be refused");
        assert!(stderr.contains("`name`"), "{name:?}: {stderr}");
        assert_eq!(
            tree(&dir),
            vec!["s.toml".to_string()],
            "{name:?}: nothing written"
        );
    }
}

#[test]
fn a_symlink_inside_the_output_folder_cannot_lead_a_scene_outside() {
    let dir = tempdir("io-link");
    let outside = dir.join("outside");
    std::fs::create_dir_all(&outside).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink(&outside, out.join("a")).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "name = \"s\"\noutputs = [\"predict\"]\n[[ribbons]]\nname = \"a\"\n{}",
            SPEC.replace("[ribbon]", "[ribbons.ribbon]")
                .replace("[solver]", "[ribbons.solver]")
        ),
    )
    .unwrap();
    let o = ribbonfab(&["plan", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success(),
        "a link leading out of the folder is refused"
    );
    assert!(stderr.contains("inside the folder"), "{stderr}");
    assert!(
        tree(&outside).is_empty(),
        "nothing written through the link"
    );
}

#[test]
fn a_file_that_is_a_symlink_is_replaced_not_written_through() {
    let dir = tempdir("io-file-link");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "keep me").unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink(&victim, out.join("r.ply")).unwrap();
    let spec = dir.join("r.toml");
    std::fs::write(&spec, format!("name = \"r\"\n{SPEC}")).unwrap();
    let o = ribbonfab(&[
        "predict",
        spec.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
    assert!(
        !out.join("r.ply").is_symlink(),
        "the link itself was replaced by the mesh"
    );
}

#[test]
fn the_name_rule_accepts_the_bundled_names_and_refuses_paths() {
    for ok in ["half-ring", "ring_r50", "phase-kw8-10", "a"] {
        ribbonfab::io::check_name("name", ok).unwrap();
    }
    for bad in BAD_NAMES.iter().chain(["", "a b", "ä"].iter()) {
        let e = ribbonfab::io::check_name("name", bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`name`"), "{e}");
    }
    let root = tempdir("io-inside");
    assert!(ribbonfab::io::inside(&root, Path::new("x/y.json")).is_ok());
    assert!(ribbonfab::io::inside(&root, Path::new("../y.json")).is_err());
    assert!(ribbonfab::io::inside(&root, Path::new("/etc/y.json")).is_err());
}

/// A writer whose reader has gone (`ribbonfab ... | head` after head exits).
struct ClosedPipe;

impl std::io::Write for ClosedPipe {
    fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
        Err(std::io::ErrorKind::BrokenPipe.into())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Err(std::io::ErrorKind::BrokenPipe.into())
    }
}

#[test]
fn a_closed_stdout_ends_the_summary_quietly_and_other_write_errors_do_not() {
    let outcome = ribbonfab::commands::Outcome {
        warnings: vec!["a warning".into()],
        summary: vec!["line 1".into(), "line 2".into()],
    };
    let mut err = Vec::new();
    assert!(outcome.show(&mut ClosedPipe, &mut err).is_ok());
    assert_eq!(String::from_utf8(err).unwrap(), "warning: a warning\n");
    let mut out = Vec::new();
    outcome.show(&mut out, &mut Vec::new()).unwrap();
    assert_eq!(String::from_utf8(out).unwrap(), "line 1\nline 2\n");
    // A full disk is an error the user must see.
    struct Full;
    impl std::io::Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::other("no space left on device"))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    assert!(outcome.show(&mut Full, &mut Vec::new()).is_err());
}

#[test]
fn a_reader_that_closes_early_does_not_make_the_command_panic() {
    let dir = tempdir("closed-pipe");
    let out = dir.join("cut");
    let mut child = Command::new(bin())
        .args(["cut", "examples/latex-half-ring.toml", "-o"])
        .arg(&out)
        .arg("--quiet")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the command writes its summary.
    drop(child.stdout.take());
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(done.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
