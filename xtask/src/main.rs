//! Project tasks, run as `cargo xtask <task>` (the alias in `.cargo/config.toml` builds this
//! crate in release); `cargo xtask <task> --help` describes each.
//!
//! - `sweep`: the main job. Builds the optimised `stride` binary and runs `stride sweep`
//!   (Table II robot, Example 1 pattern, 11 step lengths from 0.30 to 0.55 m, output
//!   `results/sweep`); options of `stride sweep` pass on, so `cargo xtask sweep --count 21
//!   --threads 1` works (see `stride sweep --help`).
//! - `figures`: solves both examples of the paper into `results/figures/example1` and
//!   `results/figures/example2` with every figure, sweeps into `results/figures/sweep`, and
//!   writes `results/figures/index.html` showing them all; with `--update-docs` the
//!   Example 1 stick diagram also becomes `docs/model.svg`.
//! - `optimize`: builds the optimised binary and runs `stride optimize` (Table II robot,
//!   Example 1 gait, the default keys and ranges, output `results/optimize`); options of
//!   `stride optimize` pass on (`cargo xtask optimize --robot data/robots/table3.json --gait
//!   data/gaits/example2.json --out results/optimize3`).
//! - `bench`: runs the criterion benchmarks (bench targets only) without criterion's plots,
//!   then the uncertified Example 1 solve and the whole certified `stride solve --no-figures`
//!   interleaved with toppra 0.6.10 (`benches/toppra_example1.py`) when the Python given by
//!   `--python` imports toppra, and says that it skipped the comparison otherwise.
//! - `doc-commands`: runs every shell command of the README and the crate READMEs as
//!   written (long ones with a small budget), failing when one fails.

mod doc_commands;

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};

/// Project tasks of stride.
#[derive(Parser, Debug)]
#[command(
    name = "cargo xtask",
    bin_name = "cargo xtask",
    about,
    arg_required_else_help = true
)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand, Debug)]
enum Task {
    /// The main job: the step-length sweep (Fig. 19) with the optimised `stride` binary.
    Sweep(SweepTask),
    /// The fastest gait within bounds (`stride optimize`) with the optimised binary.
    Optimize(OptimizeTask),
    /// Both examples with every figure, the default sweep, and an index page of them all.
    Figures(FiguresTask),
    /// The criterion benchmarks of every crate, without plots.
    Bench(BenchTask),
    /// Every shell command of the README and the crate READMEs, run as written (long ones
    /// with a small budget); fails when one fails.
    DocCommands(doc_commands::DocCommandsTask),
}

/// `cargo xtask sweep`.
#[derive(Args, Debug)]
#[command(
    after_help = "Every option of `stride sweep` is accepted, in any order (see \
                        `stride sweep --help`: --from, --to, --count, --s-c, --mu, --threads, \
                        --shard, --resume, --no-refine, --ds, --boundary, --subsets); these \
                        have defaults here: --robot data/robots/table2.json, --gait \
                        data/gaits/example1.json, --out results/sweep for the default job and \
                        results/sweep-OPTIONS for another (e.g. results/sweep-s-c-0.7,0.8-mu-0.2,0.3)."
)]
struct SweepTask {
    /// Options for `stride sweep`.
    #[arg(
        trailing_var_arg = true,
        allow_hyphen_values = true,
        num_args = 0..,
        value_name = "STRIDE SWEEP OPTIONS"
    )]
    rest: Vec<String>,
}

/// `cargo xtask optimize`.
#[derive(Args, Debug)]
#[command(
    after_help = "Every option of `stride optimize` is accepted, in any order (see \
                        `stride optimize --help`: --vary, --budget, --starts, --seed, \
                        --threads, --no-figures, --ds, --boundary, --subsets); these have \
                        defaults here: --robot data/robots/table2.json, --gait \
                        data/gaits/example1.json, --out results/optimize."
)]
struct OptimizeTask {
    /// Options for `stride optimize`.
    #[arg(
        trailing_var_arg = true,
        allow_hyphen_values = true,
        num_args = 0..,
        value_name = "STRIDE OPTIMIZE OPTIONS"
    )]
    rest: Vec<String>,
}

/// The defaults `cargo xtask optimize` supplies when its options do not name them.
const OPTIMIZE_DEFAULTS: [(&str, &str); 3] = [
    ("--robot", "data/robots/table2.json"),
    ("--gait", "data/gaits/example1.json"),
    ("--out", "results/optimize"),
];

/// The defaults `cargo xtask sweep` supplies when its options do not name them.
const SWEEP_DEFAULTS: [(&str, &str); 3] = [
    ("--robot", "data/robots/table2.json"),
    ("--gait", "data/gaits/example1.json"),
    ("--out", "results/sweep"),
];

fn has_flag(args: &[String], flag: &str) -> bool {
    args.iter()
        .any(|a| a == flag || a.starts_with(&format!("{flag}=")))
}

/// `cargo xtask figures`.
#[derive(Args, Debug)]
struct FiguresTask {
    /// Output folder of the examples, the sweep and the index page.
    #[arg(long, default_value = "results/figures")]
    out: PathBuf,
    /// Also copy the Example 1 stick diagram to `docs/model.svg` (a tracked file).
    #[arg(long)]
    update_docs: bool,
}

/// `cargo xtask bench`.
#[derive(Args, Debug)]
#[command(
    after_help = "Other arguments are passed to criterion, e.g. a benchmark name \
                        filter: `cargo xtask bench -- solve_step`."
)]
struct BenchTask {
    /// Criterion's warm-up time per benchmark, s.
    #[arg(long, default_value_t = 1.0)]
    warm_up_time: f64,
    /// Criterion's measurement time per benchmark, s.
    #[arg(long, default_value_t = 3.0)]
    measurement_time: f64,
    /// The Python interpreter for the comparison with toppra (`benches/toppra_example1.py`);
    /// the comparison is skipped, with a message, when it cannot import toppra.
    #[arg(long, default_value = "python3")]
    python: PathBuf,
    /// Interleaved rounds of the comparison with toppra.
    #[arg(long, default_value_t = 15)]
    toppra_rounds: usize,
    /// Only the comparison with toppra, not the criterion benchmarks.
    #[arg(long, conflicts_with = "no_toppra")]
    toppra_only: bool,
    /// Only the criterion benchmarks, not the comparison with toppra.
    #[arg(long)]
    no_toppra: bool,
    /// Arguments for criterion.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
    rest: Vec<String>,
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()));
    c.current_dir(root());
    c
}

fn run(mut cmd: Command) -> Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("cannot start {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

/// Build the optimised `stride` binary (with cargo's own progress, since a first build takes
/// minutes) and return its path. The build command is the one of the README and `.ci/run`
/// (`--release --workspace --all-targets`), so the test command reuses its artefacts.
fn stride_binary() -> Result<PathBuf> {
    eprintln!("building the optimised `stride` binary (a first build takes a few minutes)");
    let mut build = cargo();
    build.args(["build", "--release", "--workspace", "--all-targets"]);
    run(build)?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    Ok(target.join("release").join("stride"))
}

/// `stride sweep` with `args`, and the [`SWEEP_DEFAULTS`] they do not name; without
/// `--out`, a job other than the default one writes into its own folder ([`job_folder`]).
fn sweep_with(bin: &Path, args: &[String]) -> Result<()> {
    stride_with(bin, "sweep", &SWEEP_DEFAULTS, args)
}

/// `stride COMMAND` with `args`, and the `defaults` they do not name.
fn stride_with(
    bin: &Path,
    command: &str,
    defaults: &[(&str, &str)],
    args: &[String],
) -> Result<()> {
    let mut cmd = Command::new(bin);
    cmd.current_dir(root()).arg(command);
    for &(flag, value) in defaults {
        if !has_flag(args, flag) {
            let value = if flag == "--out" {
                job_folder(value, args)
            } else {
                value.to_string()
            };
            cmd.args([flag, &value]);
        }
    }
    cmd.args(args);
    run(cmd)
}

/// Options that do not change a sweep's results, left out of its folder's name.
const NOT_IN_FOLDER_NAME: [&str; 2] = ["--threads", "--resume"];

/// The folder of the sweep job `args`: `base` for the default job, else `base` followed by
/// the options that change the results, e.g. `results/sweep-s-c-0.7,0.8-mu-0.2,0.3`.
fn job_folder(base: &str, args: &[String]) -> String {
    let mut parts = Vec::new();
    let mut skip_value = false;
    for a in args {
        if std::mem::take(&mut skip_value) {
            continue;
        }
        let flag = a.split('=').next().unwrap_or(a);
        if NOT_IN_FOLDER_NAME.contains(&flag) {
            skip_value = !a.contains('=') && flag == "--threads";
            continue;
        }
        let cleaned: String = a
            .trim_start_matches('-')
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || ".,-".contains(c) {
                    c
                } else {
                    '-'
                }
            })
            .collect();
        parts.push(cleaned);
    }
    if parts.is_empty() {
        base.to_string()
    } else {
        format!("{base}-{}", parts.join("-"))
    }
}

fn sweep(task: &SweepTask) -> Result<()> {
    let bin = stride_binary()?;
    sweep_with(&bin, &task.rest)
}

fn optimize(task: &OptimizeTask) -> Result<()> {
    let bin = stride_binary()?;
    stride_with(&bin, "optimize", &OPTIMIZE_DEFAULTS, &task.rest)
}

/// The paper's two examples: folder name, robot and gait.
const EXAMPLES: [(&str, &str, &str); 2] = [
    (
        "example1",
        "data/robots/table2.json",
        "data/gaits/example1.json",
    ),
    (
        "example2",
        "data/robots/table3.json",
        "data/gaits/example2.json",
    ),
];

fn figures(task: &FiguresTask) -> Result<()> {
    let bin = stride_binary()?;
    for (name, robot, gait) in EXAMPLES {
        let mut cmd = Command::new(&bin);
        cmd.current_dir(root())
            .args(["solve", "--robot", robot, "--gait", gait]);
        cmd.arg("--out").arg(task.out.join(name));
        run(cmd)?;
    }
    let sweep_out = task.out.join("sweep");
    sweep_with(
        &bin,
        &["--out".to_string(), sweep_out.display().to_string()],
    )?;
    if task.update_docs {
        // The model drawing of docs/model.md is the stick diagram of Example 1.
        std::fs::copy(
            root()
                .join(&task.out)
                .join("example1/fig18_stick_diagram.svg"),
            root().join("docs/model.svg"),
        )
        .context("cannot copy the stick diagram to docs/model.svg")?;
    }
    let mut index = Command::new(&bin);
    index.current_dir(root()).arg("index");
    index.arg("--out").arg(task.out.join("index.html"));
    for (name, _, _) in EXAMPLES {
        index.arg(task.out.join(name));
    }
    index.arg(&sweep_out);
    run(index)
}

fn bench(task: &BenchTask) -> Result<()> {
    if !task.toppra_only {
        criterion(task)?;
    }
    if !task.no_toppra {
        toppra(task)?;
    }
    Ok(())
}

/// The comparison script's exit status when it cannot import toppra.
const TOPPRA_ABSENT: i32 = 2;

/// The uncertified Example 1 solve next to toppra's (`benches/toppra_example1.py`, with
/// the `uncertified` example of stride-biped built by [`stride_binary`]); skipped with a
/// message when `task.python` cannot be started or cannot import toppra.
fn toppra(task: &BenchTask) -> Result<()> {
    let bin = stride_binary()?;
    let example = bin.with_file_name("examples").join("uncertified");
    let mut cmd = Command::new(&task.python);
    cmd.current_dir(root())
        .arg("benches/toppra_example1.py")
        .arg(&example)
        .arg("--stride")
        .arg(&bin)
        .arg("--rounds")
        .arg(task.toppra_rounds.to_string());
    let status = match cmd.status() {
        Ok(status) => status,
        Err(e) => {
            eprintln!(
                "toppra comparison skipped: cannot start {} ({e})",
                task.python.display()
            );
            return Ok(());
        }
    };
    match status.code() {
        Some(0) => Ok(()),
        Some(TOPPRA_ABSENT) => {
            eprintln!(
                "toppra comparison skipped: {} has no toppra (install it with `pip install \
                 toppra==0.6.10`, or name another interpreter with --python)",
                task.python.display()
            );
            Ok(())
        }
        _ => bail!("{cmd:?} failed with {status}"),
    }
}

/// The criterion benchmarks of every crate, without plots.
fn criterion(task: &BenchTask) -> Result<()> {
    let mut cmd = cargo();
    // `--bench '*'`: the bench targets only, so criterion's flags never reach the libtest
    // harnesses of the libraries and binaries.
    cmd.args(["bench", "--workspace", "--bench", "*", "--"]);
    cmd.arg("--noplot");
    cmd.arg("--warm-up-time").arg(task.warm_up_time.to_string());
    cmd.arg("--measurement-time")
        .arg(task.measurement_time.to_string());
    cmd.args(&task.rest);
    run(cmd)
}

fn main() -> Result<()> {
    // `cargo xtask` passes the task as the first argument; the binary's name is ours.
    let cli = Cli::parse();
    match &cli.task {
        Task::Sweep(t) => sweep(t),
        Task::Optimize(t) => optimize(t),
        Task::Figures(t) => figures(t),
        Task::Bench(t) => bench(t),
        Task::DocCommands(t) => doc_commands::run(t, &root()),
    }
}

#[cfg(test)]
mod tests {
    use super::job_folder;

    fn args(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn each_sweep_job_has_its_own_folder() {
        assert_eq!(job_folder("results/sweep", &[]), "results/sweep");
        assert_eq!(
            job_folder("results/sweep", &args(&["--threads", "2"])),
            "results/sweep"
        );
        assert_eq!(
            job_folder(
                "results/sweep",
                &args(&["--s-c", "0.7,0.8", "--mu", "0.2,0.3"])
            ),
            "results/sweep-s-c-0.7,0.8-mu-0.2,0.3"
        );
        assert_eq!(
            job_folder("results/sweep", &args(&["--count=21", "--resume"])),
            "results/sweep-count-21"
        );
    }
}
