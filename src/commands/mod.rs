//! The CLI's subcommands as library functions: each takes paths and options, does the work,
//! and returns the lines to show the user. `main.rs` only parses arguments and prints.
#![warn(missing_docs)]

pub mod bench;
pub mod calibrate;
pub mod cut;
pub mod design;
pub mod plan;
pub mod predict;
pub mod print;
pub(crate) mod progress;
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
    pub(crate) fn profiles(&self, spec_path: &std::path::Path) -> ProfileSet {
        ProfileSet::new(self.profiles_dir.as_deref(), Some(spec_path))
    }

    /// What a scene needs from the command line: the profiles folder, and solves that show
    /// a progress bar unless `--quiet`.
    pub fn scene_options(&self) -> crate::scene::Options<'_> {
        crate::scene::Options {
            profiles_dir: self.profiles_dir.as_deref(),
            solver: self,
        }
    }
}

impl crate::scene::Solver for Context {
    fn solve(&self, inputs: &crate::predict::Inputs) -> crate::Result<crate::predict::Prediction> {
        progress::solve_with_bar(inputs, self)
    }
}

/// What a command tells the user: warnings (to stderr) and a summary (to stdout).
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    /// Remarks that did not stop the command, one line each (spec, plan and solve warnings
    /// alike are plain lines by the time they get here).
    pub warnings: Vec<String>,
    /// What was done and measured, one line each.
    pub summary: Vec<String>,
}

impl Outcome {
    /// Warnings to `err`, the summary to `out`. A reader that closed its end early (`| head`)
    /// is not an error of the command: a broken pipe ends the summary quietly.
    pub fn show(
        &self,
        out: &mut impl std::io::Write,
        err: &mut impl std::io::Write,
    ) -> std::io::Result<()> {
        for w in &self.warnings {
            writeln!(err, "warning: {w}")?;
        }
        for line in &self.summary {
            match writeln!(out, "{line}") {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
                r => r?,
            }
        }
        match out.flush() {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            r => r,
        }
    }
}

/// Spec warnings as the plain lines every other warning is.
pub(crate) fn lines(warnings: Vec<crate::spec::Warning>) -> Vec<String> {
    warnings.into_iter().map(|w| w.0).collect()
}
