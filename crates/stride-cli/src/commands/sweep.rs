//! `stride sweep` and `stride merge`: the step-length grid, shards, resume and refinement.
//!
//! `OUT/points.jsonl` starts with a provenance record (`{"provenance": ...}`: the robot, the
//! walking pattern, the solver options, the grid and the shard), then holds one point per
//! line, appended as each finishes; a line cut short by an interrupted run is skipped and its
//! point solved again. `--resume` and `merge` refuse points computed from other inputs.

use std::collections::HashSet;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use stride_dynamics::{Num, Robot};
use stride_gait::Gait;
use stride_sweep::{
    log_text, merge_shards, refine_grid, resumable, sweep as run_sweep, Best, GridPoint,
    PointStatus, Provenance, Shard, ShardLog, SweepError, SweepGrid, SweepInputs, SweepLog,
    SweepPoint, SweepResult, SweepSolver, LOG_FILE, MAX_COUNT, MAX_POINTS, MAX_THREADS,
};

use crate::commands::index::{status_text, write_sweep_index};
use crate::figures;
use crate::output::{progress_bar, quoted_cell, write_atomic, write_json, Csv};
use crate::{InputFiles, SolverArgs};

/// Arguments of `stride sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// Robot parameter file (JSON, UTF-8, no comments; every key in docs/formats.md), e.g.
    /// data/robots/table2.json; every value within the model's range. With a robot tree
    /// file (its `links` is an array, e.g. data/robots/table2_tree.json; docs/own_robot.md)
    /// the sweep runs over knot gait files x --mu.
    #[arg(long)]
    pub robot: PathBuf,
    /// Gait file: one Table I gait (e.g. data/gaits/example1.json), swept over --from,
    /// --to, --count, --s-c and --mu; or, with a robot tree file, one or more knot gaits
    /// naming its contact points (comma-separated or several after --gait, e.g.
    /// data/gaits/example1_step035_knots.json,data/gaits/example1_step040_knots.json),
    /// each solved at every --mu.
    #[arg(long, required = true, num_args = 1.., value_delimiter = ',')]
    pub gait: Vec<PathBuf>,
    /// Shortest step length, m (default 0.30; a valid `step_length` of the gait file: 0.001
    /// to 400 m). Table I gaits only.
    #[arg(long, allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// Longest step length, m (default 0.55; a valid `step_length`: 0.001 to 400 m, at
    /// least --from). Table I gaits only.
    #[arg(long, allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// Number of step lengths, 1 to 10000 (default 11); the whole grid (count x s_c values
    /// x mu values) has at most 100000 points. Table I gaits only.
    #[arg(long)]
    pub count: Option<usize>,
    /// Values of s_c to sweep (comma-separated, each strictly between 0 and 1; default: the
    /// gait file's). Table I gaits only.
    #[arg(long = "s-c", value_delimiter = ',', allow_negative_numbers = true)]
    pub s_c: Vec<f64>,
    /// Values of mu to sweep (comma-separated, each 0.001 to 10000; default: the gait
    /// file's).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub mu: Vec<f64>,
    /// Worker threads, 1 to 256 (default, or 0: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "results/sweep")]
    pub out: PathBuf,
    /// Run only slice K of N (1-based, `K/N`, N at most the number of points): points i
    /// with i mod N = K - 1.
    #[arg(long)]
    pub shard: Option<String>,
    /// Keep the points already recorded in OUT/points.jsonl that belong to this grid and
    /// shard; refused if they were computed from another robot, gait or solver option.
    #[arg(long)]
    pub resume: bool,
    /// Do not refine the best step length.
    #[arg(long = "no-refine")]
    pub no_refine: bool,
    #[command(flatten)]
    pub solver: SolverArgs,
}

/// The step-length grid of a Table I sweep without --from, --to, --count: 11 step lengths
/// from 0.30 to 0.55 m.
const DEFAULT_STEP_LENGTHS: (f64, f64, usize) = (0.30, 0.55, 11);

impl SweepArgs {
    /// The step-length grid `(from, to, count)`: the options, or [`DEFAULT_STEP_LENGTHS`].
    fn step_lengths(&self) -> (f64, f64, usize) {
        let (from, to, count) = DEFAULT_STEP_LENGTHS;
        (
            self.from.unwrap_or(from),
            self.to.unwrap_or(to),
            self.count.unwrap_or(count),
        )
    }

    /// The robot and the one Table I gait of a step-length sweep; a knot gait of the 7-link
    /// robot file is refused (a sweep of knot gaits takes a robot tree file).
    fn table_i_inputs(&self) -> Result<(Robot, Gait)> {
        let [gait] = self.gait.as_slice() else {
            bail!(
                "--gait: a sweep of a Table I gait takes one gait file (the sweep varies its step \
                 length, s_c and mu), got {}; several gait files are swept with a robot tree \
                 file and knot gaits (docs/own_robot.md)",
                self.gait.len()
            );
        };
        let files = InputFiles {
            robot: self.robot.clone(),
            gait: gait.clone(),
        };
        let (robot, spec) = files.load()?;
        match spec.table_i() {
            Some(g) => Ok((robot, *g)),
            None => bail!(
                "{}: a knot gait of the 7-link robot file cannot be swept over step length, s_c \
                 and mu (its knots fix the path); sweep knot gait files x --mu with the robot's \
                 tree file (data/robots/table2_tree.json is data/robots/table2.json as a tree, \
                 docs/own_robot.md)",
                gait.display()
            ),
        }
    }
}

/// The files a finished sweep writes beside its log.
const RESULTS: [&str; 5] = [
    "sweep.json",
    "sweep.csv",
    "speed_vs_step_length.svg",
    "speed_vs_step_length.png",
    "index.html",
];

/// The log at `path`, with a note for each line that is not a complete record (cut short
/// by an interrupted run: its point is solved again).
fn read_log(path: &Path) -> Result<SweepLog> {
    let log = SweepLog::read(path)?;
    for skipped in &log.skipped {
        eprintln!(
            "{}:{}: skipping an incomplete record ({})",
            path.display(),
            skipped.line,
            skipped.reason
        );
    }
    Ok(log)
}

/// The command-line option or file a key of [`SweepInputs`] comes from.
fn origin_of(key: &str) -> &'static str {
    match key {
        k if k.starts_with("robot") => "the robot file",
        k if k.starts_with("pattern") => "the gait file's pattern",
        "solver.ni.step" => "--ds",
        "solver.ni.boundary" => "--boundary",
        "solver.method" => "--subsets",
        _ => "a solver option",
    }
}

/// For points computed from other inputs, the key that differs with the command-line option
/// or file it comes from: "`key` is A in FIRST and B in SECOND (from ORIGIN)".
fn other_inputs(e: &SweepError) -> Option<String> {
    match e {
        SweepError::OtherInputs { difference, .. } => {
            Some(format!("{e} (from {})", origin_of(&difference.key)))
        }
        _ => None,
    }
}

/// Sweep grid of the arguments, each value checked as the gait file's field it replaces
/// before anything is solved.
fn grid(args: &SweepArgs, gait: &Gait) -> Result<SweepGrid> {
    let (from, to, count) = args.step_lengths();
    if !(1..=MAX_COUNT).contains(&count) {
        bail!("--count must be between 1 and {MAX_COUNT}, got {count}");
    }
    let check = |option: &str, gait: Gait| {
        gait.validate()
            .with_context(|| format!("{option} is not a valid gait value"))
    };
    check(
        "--from",
        Gait {
            step_length: from,
            ..*gait
        },
    )?;
    check(
        "--to",
        Gait {
            step_length: to,
            ..*gait
        },
    )?;
    if to < from {
        bail!(
            "--to must be at least --from, got --from {} and --to {}",
            Num(from),
            Num(to)
        );
    }
    for &s_c in &args.s_c {
        check("--s-c", Gait { s_c, ..*gait })?;
    }
    for &mu in &args.mu {
        check("--mu", Gait { mu, ..*gait })?;
    }
    let or_gait = |values: &[f64], default: f64| {
        if values.is_empty() {
            vec![default]
        } else {
            values.to_vec()
        }
    };
    let grid = SweepGrid {
        step_lengths: SweepGrid::linspace(from, to, count),
        s_c: or_gait(&args.s_c, gait.s_c),
        mu: or_gait(&args.mu, gait.mu),
    };
    if grid.len() > MAX_POINTS {
        bail!(
            "the grid has {} points (--count {} x {} s_c x {} mu values); at most {MAX_POINTS} \
             are allowed: split it into several sweeps",
            grid.len(),
            count,
            grid.s_c.len(),
            grid.mu.len()
        );
    }
    Ok(grid)
}

/// The worker pool of `--threads`.
pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let threads = threads.unwrap_or(0);
    if threads > MAX_THREADS {
        bail!("--threads must be between 0 (all cores) and {MAX_THREADS}, got {threads}");
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")
}

/// The provenance of the sweep the arguments describe.
fn provenance(args: &SweepArgs) -> Result<Provenance> {
    let (robot, gait) = args.table_i_inputs()?;
    let grid = grid(args, &gait)?;
    let shard = match &args.shard {
        Some(s) => s.parse::<Shard>().context("--shard")?,
        None => Shard::WHOLE,
    };
    if shard.count > grid.len() {
        bail!(
            "--shard {shard}: the grid has only {} points, so at most {} shards",
            grid.len(),
            grid.len()
        );
    }
    let solver = SweepSolver {
        ni: args.solver.options(false)?.ni,
        method: args.solver.method(),
    };
    Ok(Provenance {
        inputs: SweepInputs::new(robot, &gait, solver),
        grid,
        shard,
    })
}

/// The points of `OUT/points.jsonl` that `--resume` keeps: those of this grid and shard,
/// provided the log was computed from the same inputs.
fn resumed(log_path: &Path, now: &Provenance) -> Result<Vec<SweepPoint>> {
    if !log_path.exists() {
        return Ok(Vec::new());
    }
    let log = read_log(log_path)?;
    resumable(log, log_path, now).map_err(|e| {
        let why = match other_inputs(&e) {
            Some(d) => format!(
                "the points of {} were computed from other inputs: {d}",
                log_path.display()
            ),
            None => e.to_string(),
        };
        anyhow::anyhow!("--resume: {why}; sweep without --resume or into another folder")
    })
}

/// Remove the results of an earlier run from `out` (a killed run must not leave them beside
/// a newer log).
fn clear_results(out: &Path) -> Result<()> {
    for name in RESULTS {
        let path = out.join(name);
        if path.exists() {
            std::fs::remove_file(&path)
                .with_context(|| format!("cannot remove {}", path.display()))?;
        }
    }
    Ok(())
}

/// `stride sweep`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    if super::tree::is_tree_robot(&args.robot) {
        return super::tree_sweep::sweep(args);
    }
    let provenance = provenance(args)?;
    let pool = pool(args.threads)?;
    let log_path = args.out.join(LOG_FILE);
    let done = if args.resume {
        resumed(&log_path, &provenance)?
    } else {
        Vec::new()
    };
    let solved: HashSet<[u64; 3]> = done.iter().map(|p| p.grid_point().key()).collect();
    let todo: Vec<GridPoint> = provenance
        .shard
        .points(&provenance.grid)
        .into_iter()
        .filter(|q| !solved.contains(&q.key()))
        .collect();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    clear_results(&args.out)?;
    // The log is rewritten from the points kept, then appended to point by point.
    write_atomic(&log_path, log_text(&provenance, &done)?.as_bytes())?;
    let log = Mutex::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&log_path)
            .with_context(|| format!("cannot append to {}", log_path.display()))?,
    );
    let bar = progress_bar(todo.len(), "step lengths");
    let started = std::time::Instant::now();
    let record = |p: &SweepPoint| {
        if let Ok(line) = serde_json::to_string(p) {
            if let Ok(mut f) = log.lock() {
                let _ = writeln!(f, "{line}");
                let _ = f.flush();
            }
        }
        bar.set_message(format!("D_s = {:.3} m: {}", p.step_length_m, p.status));
        bar.inc(1);
    };
    let fresh = pool.install(|| run_sweep(&provenance.inputs, &todo, &record));
    bar.finish_and_clear();
    let compute = started.elapsed();
    let points: Vec<SweepPoint> = fresh.into_iter().chain(done).collect();
    let refining = !args.no_refine && provenance.shard == Shard::WHOLE;
    let started = std::time::Instant::now();
    let refined = if refining {
        pool.install(|| refine_grid(&provenance.inputs, &provenance.grid, &points))
    } else {
        Vec::new()
    };
    let refinement = started.elapsed();
    finish(&args.out, SweepResult::new(provenance, points, refined))?;
    eprintln!(
        "{} points solved in {:.1} ms of compute on {} threads",
        todo.len(),
        compute.as_secs_f64() * 1e3,
        pool.current_num_threads()
    );
    if refining {
        eprintln!(
            "refined to 1 mm in {:.1} ms more ({:.2} times the points' compute in all)",
            refinement.as_secs_f64() * 1e3,
            (compute + refinement).as_secs_f64() / compute.as_secs_f64()
        );
    }
    Ok(())
}

/// The console table of a sweep.
fn table(points: &[SweepPoint], refined: &[Best]) -> String {
    let mut table = String::new();
    table.push_str("  D_s (m)    s_c     mu   T (s)   V (km/h)  status\n");
    for p in points {
        table.push_str(&format!(
            "  {:7.4} {:6.3} {:6.3} {:>7} {:>10}  {}\n",
            p.step_length_m,
            p.s_c,
            p.mu,
            p.step_time_s.map_or("-".to_string(), |t| format!("{t:.4}")),
            p.speed_kmh.map_or("-".to_string(), |v| format!("{v:.3}")),
            status_text(p.status, p.reason.as_deref()),
        ));
    }
    if refined.is_empty() && !points.iter().any(|p| p.status == PointStatus::Ok) {
        table.push_str("no certified point: no fastest or longest step\n");
    }
    for b in refined {
        table.push_str(&format!(
            "fastest (refined to 1 mm): D_s = {:.4} m, {:.3} km/h, T = {:.4} s (s_c {}, mu {})\n",
            b.fastest.step_length_m,
            b.fastest.speed_kmh.unwrap_or(f64::NAN),
            b.fastest.step_time_s.unwrap_or(f64::NAN),
            b.fastest.s_c,
            b.fastest.mu
        ));
        if let Some(l) = b.longest_feasible_m {
            table.push_str(&format!("longest feasible step (to 1 mm): {l:.4} m\n"));
        }
    }
    table
}

/// `sweep.csv`: one row per point.
fn csv(points: &[SweepPoint]) -> Csv {
    let mut csv = Csv::new(&[
        "step_length_m",
        "s_c",
        "mu",
        "step_time_s",
        "speed_kmh",
        "sdot_start",
        "status",
        "reason",
    ]);
    let opt = |v: Option<f64>| v.map_or_else(String::new, |x| x.to_string());
    for p in points {
        csv.row_text(&[
            p.step_length_m.to_string(),
            p.s_c.to_string(),
            p.mu.to_string(),
            opt(p.step_time_s),
            opt(p.speed_kmh),
            opt(p.sdot_start),
            p.status.to_string(),
            quoted_cell(p.reason.as_deref()),
        ]);
    }
    csv
}

/// Write `sweep.json`, `sweep.csv`, the plot and the page, and print the table.
fn finish(out: &Path, result: SweepResult) -> Result<()> {
    print!("{}", table(&result.points, &result.refined));
    let figure = figures::speed_figure(out, &result.points, &result.refined, result.best.as_ref())?;
    csv(&result.points).write(&out.join("sweep.csv"))?;
    write_json(&out.join("sweep.json"), &result)?;
    write_sweep_index(&out.join("index.html"), &result, &figure)?;
    Ok(())
}

/// The shard in folder `dir`.
fn read_shard(dir: &Path) -> Result<ShardLog> {
    let path = dir.join(LOG_FILE);
    if !path.exists() {
        bail!("{} has no {LOG_FILE}: not a sweep shard", dir.display());
    }
    ShardLog::from_log(dir, read_log(&path)?).map_err(|e| match e {
        SweepError::NoProvenance { .. } => {
            anyhow::anyhow!("{e}, so it cannot be merged; run its shard again")
        }
        e => e.into(),
    })
}

/// `stride merge`: combine shard folders into one sweep, refined (unless `no_refine`) as
/// the unsharded sweep is, from the inputs recorded in the shards.
pub fn merge(shards: &[PathBuf], out: &Path, no_refine: bool) -> Result<()> {
    let logs = shards
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>>>()?;
    let merged = merge_shards(logs).map_err(|e| match other_inputs(&e) {
        Some(d) => anyhow::anyhow!("the shards were computed from other inputs: {d}"),
        None => e.into(),
    })?;
    let refined = if no_refine {
        Vec::new()
    } else {
        refine_grid(
            &merged.provenance.inputs,
            &merged.provenance.grid,
            &merged.points,
        )
    };
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    clear_results(out)?;
    write_atomic(
        &out.join(LOG_FILE),
        log_text(&merged.provenance, &merged.points)?.as_bytes(),
    )?;
    finish(
        out,
        SweepResult::new(merged.provenance, merged.points, refined),
    )
}
