//! The `ribbonfab` command line: argument parsing only; the work is in the library.

use clap::{Parser, Subcommand};
use ribbonfab::commands::{self, Context, Outcome};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "ribbonfab",
    version,
    about = "Fabricate and predict MCP-frustrated ribbons"
)]
struct Cli {
    /// Folder holding printers/, materials/ and lasers/ profiles (searched first).
    #[arg(long, global = true, value_name = "DIR")]
    profiles: Option<PathBuf>,
    /// No progress bars; only warnings and errors.
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write MK3S G-code for the PLA bilayer of SPEC.
    Print {
        spec: PathBuf,
        /// Output G-code file.
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
    },
    /// Write laser files (strips.svg/dxf, ribbon.svg/dxf) for the latex route of SPEC.
    Cut {
        spec: PathBuf,
        /// Output folder.
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
    },
    /// Predict the actuated shape of SPEC with the thin-shell solver.
    Predict {
        spec: PathBuf,
        /// Print the result as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Also write the actuated mesh (PLY, OBJ) into this folder.
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
    },
    /// Run a scene: several ribbons and the outputs wanted (gcode, cut, predict, report).
    Plan {
        scene: PathBuf,
        /// Output folder (also holds the prediction cache).
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
    },
    /// Solve a grid of ribbons in parallel; one CSV row per point (resumable).
    Sweep {
        sweep: PathBuf,
        /// Output folder for the CSV and the phase diagram.
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
        /// Run every N-th point starting at K (0-based), e.g. `--shard 0/4`.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// Benchmark run time against error on the reference ribbons (writes benchmarks.md and
    /// benchmarks.svg).
    Bench {
        /// Output folder.
        #[arg(short, long, value_name = "DIR", default_value = "docs")]
        output: PathBuf,
        /// A short ladder (a minute or so).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The full ladder, up to about 65 000 triangles (slow).
        #[arg(long)]
        full: bool,
    },
    /// Join sweep shard CSVs into one and redraw the phase diagram.
    Merge {
        /// Shard CSV files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output CSV.
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
    },
}

fn show(outcome: Outcome) {
    for w in outcome.warnings {
        eprintln!("warning: {w}");
    }
    for line in outcome.summary {
        println!("{line}");
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ctx = Context {
        profiles_dir: cli.profiles,
        quiet: cli.quiet,
    };
    let result = match &cli.command {
        Command::Print { spec, output } => commands::print::run(spec, Some(output), &ctx),
        Command::Cut { spec, output } => commands::cut::run(spec, Some(output), &ctx),
        Command::Predict { spec, json, output } => {
            commands::predict::run_with(spec, output.as_deref(), *json, &ctx)
        }
        Command::Plan { scene, output } => commands::plan::run(scene, output, &ctx),
        Command::Sweep {
            sweep,
            output,
            shard,
        } => commands::sweep::run(sweep, output, shard.as_deref(), &ctx),
        Command::Merge { inputs, output } => commands::sweep::merge(inputs, output),
        Command::Bench {
            output,
            quick,
            full,
        } => {
            let size = match (quick, full) {
                (true, _) => commands::bench::Size::Quick,
                (_, true) => commands::bench::Size::Full,
                _ => commands::bench::Size::Standard,
            };
            commands::bench::run(output, size, &ctx)
        }
    };
    match result {
        Ok(outcome) => {
            show(outcome);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
