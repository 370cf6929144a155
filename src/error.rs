//! Typed errors. Every variant that comes from user input names the offending key (as the
//! user wrote it, e.g. `ribbon.width_mm`), the value, and what would be accepted, so the CLI
//! can print one line that tells the user what to change.

use std::path::PathBuf;

/// The library's error type.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file is not valid TOML, has an unknown key, or a value of the wrong type.
    #[error("{path}: {message}")]
    Parse { path: String, message: String },

    /// A value is outside its allowed range.
    #[error("`{key}` = {value} is not allowed: {allowed}")]
    Invalid {
        key: String,
        value: String,
        allowed: String,
    },

    /// A required key is absent.
    #[error("missing `{key}`: {hint}")]
    Missing { key: String, hint: String },

    /// Two keys contradict each other.
    #[error("`{first}` and `{second}` conflict: {why}")]
    Conflict {
        first: String,
        second: String,
        why: String,
    },

    /// A printer, material or laser profile could not be found or read.
    #[error("{kind} profile `{name}`: {message}")]
    Profile {
        kind: String,
        name: String,
        message: String,
    },

    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The solver could not produce a result (bad mesh, non-finite state, ...).
    #[error("solver: {0}")]
    Solver(String),
    /// A result could not be written as JSON (a non-finite number where JSON has none).
    #[error("{what} could not be written as JSON: {source}")]
    Json {
        what: String,
        #[source]
        source: serde_json::Error,
    },
    /// Generated G-code failed to parse back; nothing was written.
    #[error("the G-code does not read back ({message}); nothing written: please report it with the spec")]
    ReadBack { message: String },
    /// A prediction was asked for with no initial state to solve from.
    #[error("`solver.initial`: no initial state to solve from; name one, e.g. initial = \"flat\"")]
    NoInitialState,

    /// A solve would not fit in the memory available; refused before any heavy allocation.
    #[error(
        "`{key}`: a mesh of {triangles} triangles needs about {} MiB at its peak (estimated) \
         but {} MiB is available (a share of MemAvailable, or RIBBONFAB_MEMORY_LIMIT_MB); set \
         {key} = {fits} (the largest mesh that fits) or fewer, or free memory",
        .estimated_bytes / 1_048_576,
        .available_bytes / 1_048_576
    )]
    Memory {
        key: String,
        triangles: usize,
        estimated_bytes: u64,
        available_bytes: u64,
        fits: usize,
    },

    /// A design target cannot be made: the limit that binds, why, and the nearest target
    /// that can.
    #[error("`{limit}` binds: {why}; nearest feasible: {nearest}")]
    Infeasible {
        limit: String,
        why: String,
        nearest: String,
    },

    /// The user asked the command to stop (Ctrl-C or SIGTERM).
    #[error("interrupted: no file was left half-written; run the same command again to finish (finished work is kept)")]
    Interrupted,
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(key: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        Error::Invalid {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
