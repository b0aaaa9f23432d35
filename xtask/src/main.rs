//! Project tasks, run as `cargo xtask <task>` (the alias in `.cargo/config.toml` builds this
//! crate in release).
//!
//! - `sweep [ARGS]`: the main job. Builds the optimised `stride` binary and runs
//!   `stride sweep` with its defaults (Table II robot, Example 1 pattern, 11 step
//!   lengths from 0.30 to 0.55 m, output `results/sweep`); every argument is passed on, so
//!   `cargo xtask sweep --count 21 --threads 1` works (see `stride sweep --help`).
//! - `figures`: solves both examples of the paper into `results/example1` and
//!   `results/example2` with every figure, runs the default sweep, and writes
//!   `results/index.html` showing them all; the Example 1 stick diagram becomes
//!   `docs/model.svg`.
//! - `bench`: runs the criterion benchmarks without criterion's plots.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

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

/// Build the optimised `stride` binary and return its path.
fn stride_binary() -> Result<PathBuf> {
    let mut build = cargo();
    build.args(["build", "--release", "--quiet", "--package", "stride-cli"]);
    run(build)?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    Ok(target.join("release").join("stride"))
}

fn has_flag(args: &[String], flag: &str) -> bool {
    args.iter()
        .any(|a| a == flag || a.starts_with(&format!("{flag}=")))
}

fn sweep(args: &[String]) -> Result<()> {
    let bin = stride_binary()?;
    let mut cmd = Command::new(bin);
    cmd.current_dir(root()).arg("sweep");
    if !has_flag(args, "--robot") {
        cmd.args(["--robot", "data/robots/table2.json"]);
    }
    if !has_flag(args, "--gait") {
        cmd.args(["--gait", "data/gaits/example1.json"]);
    }
    if !has_flag(args, "--out") {
        cmd.args(["--out", "results/sweep"]);
    }
    cmd.args(args);
    run(cmd)
}

fn figures(args: &[String]) -> Result<()> {
    let bin = stride_binary()?;
    let examples = [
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
    for (name, robot, gait) in examples {
        let mut cmd = Command::new(&bin);
        cmd.current_dir(root()).args([
            "solve",
            "--robot",
            robot,
            "--gait",
            gait,
            "--out",
            &format!("results/{name}"),
        ]);
        cmd.args(args);
        run(cmd)?;
    }
    sweep(&[])?;
    // The model drawing of docs/model.md is the stick diagram of Example 1.
    std::fs::copy(
        root().join("results/example1/fig18_stick_diagram.svg"),
        root().join("docs/model.svg"),
    )
    .context("cannot copy the stick diagram to docs/model.svg")?;
    let mut index = Command::new(&bin);
    index.current_dir(root()).args([
        "index",
        "--out",
        "results/index.html",
        "results/example1",
        "results/example2",
        "results/sweep",
    ]);
    run(index)
}

fn bench(args: &[String]) -> Result<()> {
    let mut cmd = cargo();
    cmd.args(["bench", "--workspace", "--"]);
    cmd.args(["--noplot", "--warm-up-time", "1", "--measurement-time", "3"]);
    cmd.args(args);
    run(cmd)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("sweep") => sweep(&args[1..]),
        Some("figures") => figures(&args[1..]),
        Some("bench") => bench(&args[1..]),
        _ => {
            eprintln!("usage: cargo xtask <sweep [ARGS] | figures [ARGS] | bench [ARGS]>");
            eprintln!("  sweep    the step-length sweep (stride sweep --help for ARGS)");
            eprintln!("  figures  both examples with every figure, the sweep, results/index.html");
            eprintln!("  bench    the criterion benchmarks (no plots)");
            bail!("no task given")
        }
    }
}
