//! The `stride` command: thin argument parsing and file input/output over the library
//! crates. No physics lives here.

mod figures;
mod output;
mod plot;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_polygon::Side;
use stride_sweep::Step;

/// Minimum-time walking of a planar 7-link biped by the phase-plane method.
#[derive(Parser, Debug)]
#[command(name = "stride", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Robot and gait inputs shared by the commands.
#[derive(clap::Args, Debug, Clone)]
struct Inputs {
    /// Robot parameter file (JSON, SPEC 9), e.g. data/robots/table2.json.
    #[arg(long)]
    robot: PathBuf,
    /// Gait file (JSON, SPEC 9), e.g. data/gaits/example1.json.
    #[arg(long)]
    gait: PathBuf,
    /// Override the gait file's step length, in m.
    #[arg(long = "step-length", value_name = "M")]
    step_length: Option<f64>,
}

impl Inputs {
    fn load(&self) -> Result<(Robot, Gait)> {
        let robot = Robot::from_path(&self.robot)?;
        let mut gait = Gait::from_path(&self.gait)?;
        if let Some(d) = self.step_length {
            gait = gait.with_step_length(d)?;
        }
        Ok((robot, gait))
    }

    fn step(&self) -> Result<Step> {
        let (robot, gait) = self.load()?;
        Ok(Step::new(robot, gait)?)
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print the model along the path at one s as JSON (SPEC 9).
    Inspect {
        #[command(flatten)]
        inputs: Inputs,
        /// Path parameter s in [0, 1].
        #[arg(long)]
        s: f64,
        /// At s = s_c, take the double-support side (default: single support).
        #[arg(long)]
        after: bool,
    },
}

fn inspect(inputs: &Inputs, s: f64, after: bool) -> Result<()> {
    let step = inputs.step()?;
    let side = if after { Side::After } else { Side::Before };
    let report = stride_sweep::inspect(&step, s, side)?;
    print_json(&report)
}

/// Print `value` as pretty JSON on standard output; a closed pipe is an error, not a panic.
fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, value)?;
    writeln!(out).context("cannot write to standard output")
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Inspect { inputs, s, after } => inspect(&inputs, s, after),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
