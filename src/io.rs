//! File output that never leaves a half-written file behind: write to a temporary file in
//! the destination folder, flush it, then rename it over the target (atomic on POSIX).

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| {
            Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
            )
        })?
        .to_string_lossy()
        .to_string();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

/// Write several files so that either all of them appear or none does: every file is first
/// written to a temporary name, and only when all succeeded are they renamed into place.
pub fn write_all_atomic(files: &[(std::path::PathBuf, Vec<u8>)]) -> Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        let res = std::fs::File::create(&tmp).and_then(|mut f| {
            f.write_all(bytes)?;
            f.sync_all()
        });
        if let Err(e) = res {
            let _ = std::fs::remove_file(&tmp);
            for (t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(Error::io(path, e));
        }
        staged.push((tmp, path.clone()));
    }
    for (tmp, path) in &staged {
        std::fs::rename(tmp, path).map_err(|e| Error::io(path, e))?;
    }
    Ok(())
}

/// The one rule for a name that comes from input and becomes part of an output path (a spec's
/// or scene ribbon's `name`, a sweep's `name`): letters, digits, `-` and `_`, at most 100 of
/// them. No separator, no `..`, no leading dot, so the name can never leave the folder it is
/// joined to; `key` is the input key the error names.
pub fn check_name(key: &str, name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= 100
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            key,
            format!("{name:?}"),
            "1 to 100 letters, digits, '-' and '_' (it names an output file or folder)",
        ))
    }
}

/// A name for outputs from a file's stem, when the file names none: the characters
/// [`check_name`] allows are kept, any other becomes `_`, and an empty stem is `fallback`.
pub fn name_from_stem(path: &Path, fallback: &str) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let name: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(100)
        .collect();
    if name.is_empty() {
        fallback.to_string()
    } else {
        name
    }
}

/// `root.join(rel)`, refused unless the result stays inside `root` once symbolic links are
/// followed: `rel` must be relative with no `..`, and no folder of it that already exists may
/// be a link that leads out of `root` (a file that is itself a link is replaced by the rename
/// in [`write_atomic`], never written through). Nothing is created.
pub fn inside(root: &Path, rel: &Path) -> Result<std::path::PathBuf> {
    use std::path::Component;
    let refuse = |why: String| {
        Error::invalid(
            "output",
            root.join(rel).display(),
            format!("every output stays inside the folder named on the command line: {why}"),
        )
    };
    if rel.components().any(|c| !matches!(c, Component::Normal(_))) {
        return Err(refuse("the path is absolute or has `..`".into()));
    }
    let path = root.join(rel);
    let top = resolved(root)?;
    let real = resolved(path.parent().unwrap_or(root))?;
    if !real.starts_with(&top) {
        return Err(refuse(format!("it leads to `{}`", real.display())));
    }
    Ok(path)
}

/// `p` with its deepest existing ancestor resolved (links followed) and the rest appended.
fn resolved(p: &Path) -> Result<std::path::PathBuf> {
    let mut existing = p.to_path_buf();
    let mut rest = Vec::new();
    while !existing.exists() {
        match (existing.file_name(), existing.parent()) {
            (Some(name), Some(parent)) => {
                rest.push(name.to_owned());
                existing = if parent.as_os_str().is_empty() {
                    Path::new(".").to_path_buf()
                } else {
                    parent.to_path_buf()
                };
            }
            _ => break,
        }
    }
    let mut real = existing
        .canonicalize()
        .map_err(|e| Error::io(&existing, e))?;
    real.extend(rest.iter().rev());
    Ok(real)
}

/// Remove the temporary files that a killed run of ribbonfab left in `dir` (names
/// `.<file>.<pid>.tmp` whose process is gone). Only where `/proc` tells which processes
/// live; elsewhere the files stay, hidden and harmless.
pub fn remove_stale_temps(dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let Some(stem) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) else {
            continue;
        };
        let Some(pid) = stem.rsplit('.').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}
