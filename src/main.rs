//! The `ribbonfab` command line: argument parsing only; the work is in the library.

use clap::{Parser, Subcommand};
use ribbonfab::commands::{self, Context, Outcome};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "ribbonfab",
    version,
    about = "Fabricate and predict MCP-frustrated ribbons",
    long_about = "Fabricate and predict MCP-frustrated ribbons: MK3S G-code for PLA bilayers, laser \
files for stretched latex, and a thin-shell solver for the actuated shape.\n\n\
Every input is a TOML file: a SPEC describes one ribbon (examples/*.toml), a SCENE several \
ribbons and the outputs wanted (examples/scenes/), a SWEEP a grid of ribbons (examples/sweeps/).",
    after_help = "Start with:\n  \
ribbonfab print examples/pla-half-ring.toml -o pla-half-ring.gcode\n  \
ribbonfab predict examples/pla-half-ring.toml\n\n\
README.md, \"A five-minute tour\", shows every command; docs/making.md goes from the files to a \
real ribbon."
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
    #[command(
        long_about = "Write Prusa MK3S G-code for the PLA bilayer of SPEC: a 0.15 mm passive \
first layer along one Hilbert curve, then thin radial active layers that shrink in 80 C water. \
The number of active layers is chosen from kappa unless [print] active_layers is given; the \
summary says which kappa the layers give.",
        after_help = "Example:\n  \
ribbonfab print examples/pla-half-ring.toml -o pla-half-ring.gcode\n\n\
README.md: \"A five-minute tour\" (print) and \"The spec\" ([ribbon], [print]); \
docs/making.md: printing and actuating the part."
    )]
    Print {
        /// The spec: a TOML file describing one ribbon, with a [print] table.
        spec: PathBuf,
        /// Output G-code file.
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
        /// Also write FILE's stem + `.coverage.svg`: the deposit across the width, read back.
        #[arg(long)]
        report: bool,
    },
    /// Write laser files (strips.svg/dxf, ribbon.svg/dxf) for the latex route of SPEC.
    #[command(
        long_about = "Write the laser files for the stretched-latex route of SPEC into a folder: \
strips.svg/.dxf (radial slits, cut in the active sheet before stretching) and ribbon.svg/.dxf \
(the kerf-compensated ribbon, cut from the cured bilayer), both with the same registration \
marks. The summary gives the pre-stretch delta and the frame and sheet size.",
        after_help = "Example:\n  \
ribbonfab cut examples/latex-half-ring.toml -o cut\n\n\
README.md: \"A five-minute tour\" (cut) and \"The spec\" ([ribbon], [cut]); \
docs/making.md: stretching, gluing and cutting the latex."
    )]
    Cut {
        /// The spec: a TOML file describing one ribbon, with a [cut] table.
        spec: PathBuf,
        /// Output folder.
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
    },
    /// Predict the actuated shape of SPEC with the thin-shell solver.
    #[command(
        long_about = "Predict the actuated shape of SPEC with the thin-shell solver: the \
overcurvature lambda, the cross-section curvature, the number of facets and the regime, beside \
the paper's analytic values. The solve uses the curvature the fabrication route gives \
([solver] route).",
        after_help = "Examples:\n  \
ribbonfab predict examples/pla-half-ring.toml\n  \
ribbonfab predict examples/pla-half-ring.toml --json -o shape\n  \
ribbonfab predict examples/pla-half-ring.toml --as-built\n  \
ribbonfab predict examples/pla-half-ring.toml --no-range\n\n\
README.md: \"A five-minute tour\" (predict) and \"The spec\" ([solver]); docs/solver.md: the \
JSON fields and the solver; docs/making.md: comparing a real ribbon with the prediction."
    )]
    Predict {
        /// The spec: a TOML file describing one ribbon ([solver] is optional).
        spec: PathBuf,
        /// Print the result as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Also write the actuated mesh (PLY, OBJ) into this folder.
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Also solve on the reference fields the written files really give (the G-code read
        /// back, or the latex route's slits with their kerf; band by band: kappa(u) and the
        /// in-plane shrink), beside the nominal prediction.
        #[arg(long)]
        as_built: bool,
        /// Solve the nominal strain only: no low and high ends of the material's strain
        /// range (the single prediction's cost, and its time).
        #[arg(long)]
        no_range: bool,
    },
    /// Design a ribbon from the shape wanted: a torus segment or a faceted polygon.
    #[command(
        long_about = "Design a ribbon from the shape wanted (TARGET: a torus segment or a closed \
ring folded into a polygon, the route and the limits): the paper's closed forms give a first \
ribbon, forward predictions correct it until the solver's shape meets the target. Writes \
DIR/spec.toml (a normal spec), the fabrication files, prediction.json, a PLY, design.json and \
report.md; an infeasible target names the binding limit and the nearest feasible one, and \
writes nothing.",
        after_help = "Examples:\n  \
ribbonfab design examples/designs/torus.toml -o out/torus\n  \
ribbonfab design examples/designs/hexagon.toml -o out/hexagon --json\n\n\
docs/design.md: the method and its benchmark."
    )]
    Design {
        /// The target: a TOML file with [target], [make] and optional [limits].
        target: PathBuf,
        /// Output folder.
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
        /// Print the design as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Run a scene: several ribbons and the outputs wanted (gcode, cut, predict, report).
    #[command(
        long_about = "Run a scene: several ribbons and the outputs wanted (gcode, cut, predict, \
report). Only what is asked for is computed; PLA ribbons with the same print settings share one \
bed; predictions are cached in the output folder; report.html holds the pictures and needs no \
network.",
        after_help = "Example:\n  \
ribbonfab plan examples/scenes/toroidal.toml -o out/toroidal\n\n\
README.md: \"A five-minute tour\" (plan)."
    )]
    Plan {
        /// The scene: a TOML file with `outputs` and one [[ribbons]] table per ribbon.
        scene: PathBuf,
        /// Output folder (also holds the prediction cache).
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
    },
    /// Solve a grid of ribbons in parallel; one CSV row per point (resumable).
    #[command(
        long_about = "Solve a grid of ribbons in parallel, one CSV row per point written as it \
finishes (a re-run skips finished rows), then draw the phase diagram and fit the transition \
slopes. --shard splits the grid across machines; `ribbonfab merge` joins the shards.",
        after_help = "Examples:\n  \
ribbonfab sweep examples/sweeps/phase-small.toml -o out/small\n  \
ribbonfab sweep examples/sweeps/phase.toml -o out/phase --shard 0/2\n\n\
README.md: \"A five-minute tour\" (sweep and merge); docs/calibration.md: the calibration sweeps."
    )]
    Sweep {
        /// The sweep: a TOML file with a [base] ribbon and the [grid] of points to solve.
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
    #[command(
        long_about = "Benchmark the solver's run time against error on four built-in reference \
ribbons over a mesh ladder, with Richardson-extrapolated lambda and U, and write benchmarks.md \
and benchmarks.svg. It takes no input file. It keeps both cores busy for a minute or more.",
        after_help = "Examples:\n  \
ribbonfab bench --quick\n  \
ribbonfab bench -o docs --overwrite\n\n\
README.md: \"A five-minute tour\" (bench); docs/benchmarks.md and docs/solver.md: the figures."
    )]
    Bench {
        /// Output folder (default: a new `ribbonfab-bench-N` folder in the current one).
        #[arg(short, long, value_name = "DIR")]
        output: Option<PathBuf>,
        /// Replace the benchmarks.md and benchmarks.svg the output folder already holds.
        #[arg(long)]
        overwrite: bool,
        /// A short ladder (a minute or so).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The full ladder, up to about 65 000 triangles (slow).
        #[arg(long)]
        full: bool,
    },
    /// Calibration coupons and the fit of their measured curvature (print, fit).
    #[command(subcommand)]
    Calibrate(Calibrate),
    /// Join sweep shard CSVs into one and redraw the phase diagram.
    #[command(
        long_about = "Join the CSV files of sweep shards (or of sweeps over interleaved grids) \
into one and redraw the phase diagram beside it. A converged row replaces an unconverged one of \
the same ribbon.",
        after_help = "Example:\n  \
ribbonfab merge out/phase/phase.shard-*.csv -o out/phase/phase.csv\n\n\
README.md: \"A five-minute tour\" (sweep and merge)."
    )]
    Merge {
        /// Shard CSV files, as `ribbonfab sweep --shard` writes them.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output CSV.
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
    },
}

#[derive(Subcommand)]
enum Calibrate {
    /// Write coupons.gcode (straight bilayer strips, 1..N active layers), sheet.svg (1:1 arcs
    /// to read their radii) and measuring.csv (the table to fill in) into DIR.
    #[command(after_help = "Example:\n  ribbonfab calibrate print -o calib\n\n\
docs/making.md: \"Calibrating the strains\".")]
    Print {
        /// Filament profile.
        #[arg(long, default_value = "pla")]
        material: String,
        /// Printer profile.
        #[arg(long, default_value = "prusa-mk3s")]
        printer: String,
        /// Passive (first) layer height, as the ribbon's.
        #[arg(long, default_value_t = 0.15)]
        passive_layer_mm: f64,
        /// Active layer height, as the ribbon's.
        #[arg(long, default_value_t = 0.05)]
        active_layer_mm: f64,
        /// Coupons with 1..=N active layers.
        #[arg(long, default_value_t = 6)]
        layers: u32,
        /// Coupons per layer count.
        #[arg(long, default_value_t = 2)]
        copies: u32,
        /// Output folder.
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
    },
    /// Fit the strains to MEASURED (the filled-in measuring.csv) and write a material profile.
    #[command(after_help = "Example:\n  \
ribbonfab calibrate fit calib/measuring.csv --material pla -o profiles/materials/my-pla.toml\n  \
ribbonfab calibrate fit latex-coupons.csv --material latex -o profiles/materials/my-latex.toml")]
    Fit {
        /// The measuring table, filled in.
        measured: PathBuf,
        /// The profile the coupons were printed with (the new one starts from it); a sheet
        /// (latex) for stretched-and-glued coupons, whose curvature gain is fitted.
        #[arg(long, default_value = "pla")]
        material: String,
        /// Latex coupons: the glued (passive) sheet, if not the same as --material.
        #[arg(long)]
        passive: Option<String>,
        /// The new profile (its file name, less .toml, is its name).
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
    },
}

fn calibrate(c: &Calibrate, ctx: &Context) -> ribbonfab::Result<Outcome> {
    match c {
        Calibrate::Print {
            material,
            printer,
            passive_layer_mm,
            active_layer_mm,
            layers,
            copies,
            output,
        } => {
            let o = ribbonfab::calibrate::Options {
                printer: printer.clone(),
                material: material.clone(),
                passive_layer_mm: *passive_layer_mm,
                active_layer_mm: *active_layer_mm,
                max_layers: *layers,
                copies: *copies,
                ..Default::default()
            };
            commands::calibrate::print(&o, output, ctx)
        }
        Calibrate::Fit {
            measured,
            material,
            passive,
            output,
        } => commands::calibrate::fit_with(measured, material, passive.as_deref(), output, ctx),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    ribbonfab::interrupt::install();
    let ctx = Context {
        profiles_dir: cli.profiles,
        quiet: cli.quiet,
    };
    let result = match &cli.command {
        Command::Print {
            spec,
            output,
            report,
        } => commands::print::run_with(spec, Some(output), *report, &ctx),
        Command::Cut { spec, output } => commands::cut::run(spec, Some(output), &ctx),
        Command::Predict {
            spec,
            json,
            output,
            as_built,
            no_range,
        } => commands::predict::run_with_flags(
            spec,
            output.as_deref(),
            *json,
            (*as_built, !*no_range),
            &ctx,
        ),
        Command::Design {
            target,
            output,
            json,
        } => commands::design::run(target, output, *json, &ctx),
        Command::Plan { scene, output } => commands::plan::run(scene, output, &ctx),
        Command::Sweep {
            sweep,
            output,
            shard,
        } => commands::sweep::run(sweep, output, shard.as_deref(), &ctx),
        Command::Calibrate(c) => calibrate(c, &ctx),
        Command::Merge { inputs, output } => commands::sweep::merge(inputs, output),
        Command::Bench {
            output,
            overwrite,
            quick,
            full,
        } => {
            let size = match (quick, full) {
                (true, _) => commands::bench::Size::Quick,
                (_, true) => commands::bench::Size::Full,
                _ => commands::bench::Size::Standard,
            };
            commands::bench::run(output.as_deref(), *overwrite, size, &ctx)
        }
    };
    match result {
        Ok(outcome) => match outcome.show(&mut std::io::stdout().lock(), &mut std::io::stderr()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: writing the summary: {e}");
                ExitCode::FAILURE
            }
        },
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
