//! The CLI's subcommands as library functions: each takes paths and options, does the work,
//! and returns the lines to show the user. `main.rs` only parses arguments and prints.

pub mod bench;
pub mod cut;
pub mod plan;
pub mod predict;
pub mod print;
pub mod progress;
pub mod sweep;

use crate::profile::ProfileSet;
use std::path::PathBuf;

/// Options shared by every subcommand.
#[derive(Debug, Clone, Default)]
pub struct Context {
    /// `--profiles DIR`.
    pub profiles_dir: Option<PathBuf>,
    /// `--quiet`: no progress bars, only warnings and errors.
    pub quiet: bool,
}

impl Context {
    /// Profiles for a spec at `spec_path`.
    pub fn profiles(&self, spec_path: &std::path::Path) -> ProfileSet {
        ProfileSet::new(self.profiles_dir.as_deref(), Some(spec_path))
    }
}

/// What a command tells the user: warnings (to stderr) and a summary (to stdout).
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    pub warnings: Vec<String>,
    pub summary: Vec<String>,
}
