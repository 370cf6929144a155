//! Helpers shared by the test modules.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The repository root (where Cargo.toml is).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh empty temporary folder for one test.
pub fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "ribbonfab-test-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Path of the built `ribbonfab` binary.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_ribbonfab"))
}

/// Every file under `dir` (symlinks not followed into), as paths relative to it, sorted.
pub fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() && !p.is_symlink() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// In a parsed G-code file: the index of the last extrusion and of the first move after it
/// that lifts the nozzle (the end sequence's lift).
pub fn last_bead_and_lift(g: &ribbonfab::print::parse::Gcode) -> (usize, usize) {
    let last = g.moves.iter().rposition(|m| m.is_extrusion()).unwrap();
    let lift = last
        + g.moves[last..]
            .iter()
            .position(|m| m.to[2] > m.from[2] + 1e-9)
            .unwrap();
    (last, lift)
}
