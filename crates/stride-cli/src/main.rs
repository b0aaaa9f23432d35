//! The `stride` command: thin argument parsing and file input/output over the library
//! crates. No physics lives here.

mod commands;
mod figures;
mod optimize_figures;
mod output;
mod plot;
mod tree_figures;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use stride_biped::{SolveOptions, Step};
use stride_dynamics::{Num, Robot};
use stride_gait::{Gait, GaitSpec};
use stride_phase::Boundary;
use stride_polygon::{Method, Side};

/// Minimum-time walking of a planar 7-link biped by the phase-plane method.
#[derive(Parser, Debug)]
#[command(name = "stride", version, about, after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The robot and gait files, shared by the commands.
#[derive(clap::Args, Debug, Clone)]
struct InputFiles {
    /// Robot parameter file (JSON, UTF-8, no comments; every key in docs/formats.md), e.g.
    /// data/robots/table2.json; every value within the model's range. A robot tree file
    /// (its `links` is an array, e.g. data/robots/rabbit.json; docs/own_robot.md) is solved
    /// as any planar tree robot on a knot gait naming its contact points.
    #[arg(long)]
    robot: PathBuf,
    /// Gait file (JSON, UTF-8, no comments; every key in docs/formats.md), e.g.
    /// data/gaits/example1.json (a Table I pattern) or data/gaits/example1_knots.json (a
    /// knot path); every value within the model's range.
    #[arg(long)]
    gait: PathBuf,
}

impl InputFiles {
    fn load(&self) -> Result<(Robot, GaitSpec)> {
        Ok((
            Robot::from_path(&self.robot)?,
            GaitSpec::from_path(&self.gait)?,
        ))
    }

    /// The robot and a Table I gait for the optimizer; a robot tree file and a knot gait
    /// are refused (the optimizer varies the step length, `s_c`, `mu` and the keys of a
    /// Table I pattern: a knot gait has none of them to vary).
    fn load_table_i(&self) -> Result<(Robot, Gait)> {
        if commands::is_tree_robot(&self.robot) {
            bail!(
                "{}: a robot tree file cannot be optimized: the optimizer varies the keys of a \
                 Table I pattern of the 7-link biped, and a tree robot walks knot gaits, which \
                 have no parameters to optimize; sweep its knot gaits x mu with `stride sweep` \
                 or solve one with `stride solve`",
                self.robot.display()
            );
        }
        let (robot, spec) = self.load()?;
        match spec.table_i() {
            Some(g) => Ok((robot, *g)),
            None => bail!(
                "{}: a knot gait (\"path\") has no parameters to optimize: the optimizer varies \
                 the step length, s_c, mu and the keys of a Table I pattern (\"pattern\"), and \
                 the knots fix all of them but mu; sweep knot gaits x mu with `stride sweep` (a \
                 robot tree file) or solve the knot gait with `stride solve`",
                self.gait.display()
            ),
        }
    }
}

/// The inputs of one step: the files, and the step length if it replaces the gait file's.
#[derive(clap::Args, Debug, Clone)]
struct Inputs {
    #[command(flatten)]
    files: InputFiles,
    /// Override the gait file's step length, in m (0.001 to 400 m, and shorter than the
    /// straight legs allow).
    #[arg(long = "step-length", value_name = "M", allow_negative_numbers = true)]
    step_length: Option<f64>,
}

impl Inputs {
    fn load(&self) -> Result<(Robot, GaitSpec)> {
        let (robot, mut gait) = self.files.load()?;
        if let Some(d) = self.step_length {
            gait = gait.with_step_length(d)?;
        }
        Ok((robot, gait))
    }

    fn step(&self) -> Result<Step> {
        let (robot, gait) = self.load()?;
        Ok(Step::from_spec(robot, gait)?)
    }

    fn step_with(&self, method: Method) -> Result<Step> {
        Ok(self.step()?.with_method(method))
    }
}

/// End conditions of the step.
#[derive(clap::ValueEnum, Debug, Clone, Copy)]
enum BoundaryArg {
    /// A step of a periodic gait, sdot(0) = sdot(1).
    Periodic,
    /// The first step of a walk, sdot(0) = 0.
    FromRest,
    /// The last step of a walk, sdot(1) = 0.
    ToRest,
}

impl From<BoundaryArg> for Boundary {
    fn from(b: BoundaryArg) -> Boundary {
        match b {
            BoundaryArg::Periodic => Boundary::Periodic,
            BoundaryArg::FromRest => Boundary::FromRest,
            BoundaryArg::ToRest => Boundary::ToRest,
        }
    }
}

/// Accepted range of `--ds`: from ten times the solver's finite-difference step
/// (`NiOptions::derivative_step`, which the solver requires to be at most a tenth of its
/// integration step) to 0.1.
const DS_RANGE: std::ops::RangeInclusive<f64> = 1.0e-4..=0.1;

/// Solver options shared by `solve` and `sweep`.
#[derive(clap::Args, Debug, Clone)]
struct SolverArgs {
    /// Integration step in s of the phase-plane solver (the NFB is sampled at half of it),
    /// from 0.0001 to 0.1.
    #[arg(long, default_value_t = 2.0e-3, allow_negative_numbers = true)]
    ds: f64,
    /// End conditions.
    #[arg(long, value_enum, default_value = "periodic")]
    boundary: BoundaryArg,
    /// Build the DSP region with the paper's subset polygons instead of exact elimination.
    #[arg(long)]
    subsets: bool,
}

impl SolverArgs {
    fn options(&self, cross_check: bool) -> Result<SolveOptions> {
        if !DS_RANGE.contains(&self.ds) {
            bail!(
                "--ds must be between {} and {}, got {}",
                Num(*DS_RANGE.start()),
                Num(*DS_RANGE.end()),
                Num(self.ds)
            );
        }
        let mut o = SolveOptions::default();
        o.ni.step = self.ds;
        if !cross_check {
            o.certify.cross_check = None;
        }
        Ok(o.with_boundary(self.boundary.into()))
    }

    fn method(&self) -> Method {
        if self.subsets {
            Method::Subsets
        } else {
            Method::Exact
        }
    }
}

/// The exit codes of `stride solve` and `stride verify`, as `--help` prints them.
const EXIT_CODES: &str = "Exit codes: 0 certified ok; 1 bad input or an error; 2 a check \
failed (not certified, or the two solvers disagree); 3 infeasible (diagnosis in \
summary.json); 4 unbounded (no constraint limits the speed or the time somewhere). Every \
input key, output file, JSON key and CSV column, the statuses and the exit codes: \
docs/formats.md.";

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve one minimum-time step; write summary.json (with the independent check),
    /// inputs.json, nfb.csv, profile.csv, figures and the manifest run.json into a fresh
    /// folder that replaces OUT whole (OUT must be absent, empty or a stride result).
    #[command(after_help = EXIT_CODES)]
    Solve {
        #[command(flatten)]
        inputs: Inputs,
        /// Output folder.
        #[arg(long, default_value = "results/solve")]
        out: PathBuf,
        /// Do not draw the figures.
        #[arg(long = "no-figures")]
        no_figures: bool,
        /// Do not run the reachability solver as a cross-check.
        #[arg(long = "no-cross-check")]
        no_cross_check: bool,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Sweep step length (x s_c x mu), in parallel; write sweep.json, sweep.csv and the plot.
    Sweep(commands::SweepArgs),
    /// The fastest certified gait within bounds on step length, s_c and the walking
    /// pattern's keys (multi-start Nelder-Mead); write optimize.json, best_gait.json, the
    /// best step certified in best_step/, evaluations, slices and figures.
    Optimize(commands::OptimizeArgs),
    /// Merge shard folders (their points.jsonl) into one sweep, refined as the unsharded
    /// sweep is; refused unless the shards share robot, gait, solver options and grid and
    /// every shard is complete.
    Merge {
        /// Shard folders written by `stride sweep --shard`.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Do not refine the best step length.
        #[arg(long = "no-refine")]
        no_refine: bool,
    },
    /// Write an HTML page showing every figure in the given result folders.
    Index {
        /// Result folders (of `solve` or `sweep`).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The HTML file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Check a solution folder written by `solve` independently: the equations of
    /// motion from the exported time series, every inequality, the whole step against
    /// summary.json, every file against run.json, and a forward simulation.
    /// Exit code 0 if certified, 2 if a check fails, 1 if an input cannot be read, 3 or 4 for an infeasible or unbounded run whose files are its own.
    Verify {
        /// The folder written by `stride solve`: inputs.json with profile.csv, or with
        /// trajectory.csv for a tree robot.
        dir: PathBuf,
        /// Check against this robot file instead of the one in DIR/inputs.json.
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Check against this gait file instead of the one in DIR/inputs.json.
        #[arg(long)]
        gait: Option<PathBuf>,
    },
    /// Print the model along the path at one s as JSON (keys in docs/formats.md).
    Inspect {
        #[command(flatten)]
        inputs: Inputs,
        /// Path parameter s in [0, 1].
        #[arg(long, allow_negative_numbers = true)]
        s: f64,
        /// At s = s_c, take the double-support side (default: single support).
        #[arg(long)]
        after: bool,
    },
}

fn inspect(inputs: &Inputs, s: f64, after: bool) -> Result<()> {
    let side = if after { Side::After } else { Side::Before };
    if commands::is_tree_robot(&inputs.files.robot) {
        return commands::inspect_tree(inputs, s, side);
    }
    let step = inputs.step()?;
    let report = stride_biped::inspect(&step, s, side)?;
    print_json(&report)
}

/// Print `value` as pretty JSON on standard output; a reader that closes the pipe early (`| head`)
/// is not an error.
fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    use std::io::Write as _;
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("cannot write to standard output"),
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Inspect { inputs, s, after } => inspect(&inputs, s, after),
        Command::Solve {
            inputs,
            out,
            no_figures,
            no_cross_check,
            solver,
        } => commands::solve(&inputs, &out, !no_figures, !no_cross_check, &solver),
        Command::Sweep(args) => commands::sweep(&args),
        Command::Optimize(args) => commands::optimize(&args),
        Command::Verify { dir, robot, gait } => {
            commands::verify_dir(&dir, robot.as_deref(), gait.as_deref())
        }
        Command::Merge {
            shards,
            out,
            no_refine,
        } => commands::merge(&shards, &out, no_refine),
        Command::Index { dirs, out } => commands::index(&dirs, &out),
    }
}

fn main() -> ExitCode {
    // Usage errors exit 1 (bad input), not clap's 2, which means "a check failed" here.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 1 } else { 0 };
            // Help and version go to standard output; a closed pipe is not an error.
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<commands::StatusExit>().is_some() => {
            let code = e
                .downcast_ref::<commands::StatusExit>()
                .map_or(1, |s| s.code());
            eprintln!("{e}");
            ExitCode::from(code)
        }
        Err(e) if e.downcast_ref::<commands::VerificationFailed>().is_some() => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_ds_is_one_the_solver_accepts() {
        let d = stride_phase::NiOptions::default().derivative_step;
        // The solver's own condition at the smallest step, and no smaller step would pass.
        assert!(d <= 0.1 * DS_RANGE.start(), "derivative_step {d}");
        assert!(
            (10.0 * d / DS_RANGE.start() - 1.0).abs() < 1e-12,
            "derivative_step {d}"
        );
    }
}
