//! `stride sweep` and `stride merge`: the step-length grid, shards, resume and refinement.
//!
//! `OUT/points.jsonl` starts with a provenance record (`{"provenance": ...}`: the robot, the
//! walking pattern, the solver options, the grid and the shard), then holds one point per
//! line, appended as each finishes; a line cut short by an interrupted run is skipped and its
//! point solved again. `--resume` and `merge` refuse points computed from other inputs.

use std::collections::{BTreeSet, HashSet};
use std::io::{BufRead as _, IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use stride_dynamics::Num;
use stride_gait::Gait;
use stride_sweep::{
    refine_grid, sweep as run_sweep, Best, Difference, GridPoint, PointStatus, Provenance, Shard,
    SweepGrid, SweepInputs, SweepPoint, SweepSolver,
};

use crate::figures;
use crate::output::{write_atomic, write_json, Csv};
use crate::{Inputs, SolverArgs};

/// Most step lengths of one sweep (`--count`).
pub const MAX_COUNT: usize = 10_000;
/// Most points of one sweep: `--count` x the number of `--s-c` values x the number of
/// `--mu` values.
pub const MAX_POINTS: usize = 100_000;
/// Most worker threads (`--threads`).
pub const MAX_THREADS: usize = 256;

/// Arguments of `stride sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    #[command(flatten)]
    pub inputs: Inputs,
    /// Shortest step length, m (a valid `step_length` of the gait file: 0.001 to 400 m).
    #[arg(long, default_value_t = 0.30, allow_negative_numbers = true)]
    pub from: f64,
    /// Longest step length, m (a valid `step_length`: 0.001 to 400 m, at least --from).
    #[arg(long, default_value_t = 0.55, allow_negative_numbers = true)]
    pub to: f64,
    /// Number of step lengths, 1 to 10000; the whole grid (count x s_c values x mu values)
    /// has at most 100000 points.
    #[arg(long, default_value_t = 11)]
    pub count: usize,
    /// Values of s_c to sweep (comma-separated, each strictly between 0 and 1; default: the
    /// gait file's).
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

/// `sweep.json`.
#[derive(Debug, Serialize)]
struct SweepFile {
    provenance: Provenance,
    points: Vec<SweepPoint>,
    best: Option<SweepPoint>,
    refined: Vec<Best>,
}

/// The first record of `points.jsonl`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    provenance: Provenance,
}

/// What `points.jsonl` holds.
struct Log {
    /// The provenance record (`None` in a log without one).
    provenance: Option<Provenance>,
    /// The complete point records, in the file's order.
    points: Vec<SweepPoint>,
}

/// The name of the log in a sweep folder.
const LOG: &str = "points.jsonl";

/// The files a finished sweep writes beside its log.
const RESULTS: [&str; 4] = [
    "sweep.json",
    "sweep.csv",
    "speed_vs_step_length.svg",
    "speed_vs_step_length.png",
];

fn parse_shard(text: &str) -> Result<Shard> {
    let (k, n) = text
        .split_once('/')
        .with_context(|| format!("--shard must be K/N, got {text:?}"))?;
    let index: usize = k
        .trim()
        .parse()
        .with_context(|| format!("--shard K: {k:?}"))?;
    let count: usize = n
        .trim()
        .parse()
        .with_context(|| format!("--shard N: {n:?}"))?;
    let shard = Shard { index, count };
    if !shard.is_valid() {
        bail!("--shard K/N needs 1 <= K <= N, got {shard}");
    }
    Ok(shard)
}

fn read_log(path: &Path) -> Result<Log> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut log = Log {
        provenance: None,
        points: Vec::new(),
    };
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        if i == 0 {
            if let Ok(h) = serde_json::from_str::<Header>(&line) {
                log.provenance = Some(h.provenance);
                continue;
            }
        }
        // A line cut short by an interrupted run is skipped; its point is solved again.
        match serde_json::from_str::<SweepPoint>(&line) {
            Ok(p) => log.points.push(p),
            Err(e) => eprintln!(
                "{}:{}: skipping an incomplete record ({e})",
                path.display(),
                i + 1
            ),
        }
    }
    Ok(log)
}

/// The log text: the provenance record, then one line per point.
fn log_text(provenance: &Provenance, points: &[SweepPoint]) -> Result<String> {
    let mut text = serde_json::to_string(&Header {
        provenance: provenance.clone(),
    })?;
    text.push('\n');
    for p in points {
        text.push_str(&serde_json::to_string(p)?);
        text.push('\n');
    }
    Ok(text)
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

/// "`key` is A in FIRST and B in SECOND (from ORIGIN)".
fn describe(d: &Difference, first: &str, second: &str) -> String {
    format!(
        "`{}` is {} in {first} and {} in {second} (from {})",
        d.key,
        d.recorded,
        d.given,
        origin_of(&d.key)
    )
}

/// Sweep grid of the arguments, each value checked as the gait file's field it replaces
/// before anything is solved.
fn grid(args: &SweepArgs, gait: &Gait) -> Result<SweepGrid> {
    if !(1..=MAX_COUNT).contains(&args.count) {
        bail!(
            "--count must be between 1 and {MAX_COUNT}, got {}",
            args.count
        );
    }
    let check = |option: &str, gait: Gait| {
        gait.validate()
            .with_context(|| format!("{option} is not a valid gait value"))
    };
    check(
        "--from",
        Gait {
            step_length: args.from,
            ..*gait
        },
    )?;
    check(
        "--to",
        Gait {
            step_length: args.to,
            ..*gait
        },
    )?;
    if args.to < args.from {
        bail!(
            "--to must be at least --from, got --from {} and --to {}",
            Num(args.from),
            Num(args.to)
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
        step_lengths: SweepGrid::linspace(args.from, args.to, args.count),
        s_c: or_gait(&args.s_c, gait.s_c),
        mu: or_gait(&args.mu, gait.mu),
    };
    if grid.len() > MAX_POINTS {
        bail!(
            "the grid has {} points (--count {} x {} s_c x {} mu values); at most {MAX_POINTS} \
             are allowed: split it into several sweeps",
            grid.len(),
            args.count,
            grid.s_c.len(),
            grid.mu.len()
        );
    }
    Ok(grid)
}

/// The worker pool of `--threads`.
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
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
    let (robot, gait) = args.inputs.load()?;
    let grid = grid(args, &gait)?;
    let shard = match &args.shard {
        Some(s) => parse_shard(s)?,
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
    let Some(recorded) = log.provenance else {
        bail!(
            "--resume: {} has no provenance record (it was written by an older stride, or is \
             not a sweep log), so its points cannot be checked against these inputs; sweep \
             without --resume or into another folder",
            log_path.display()
        );
    };
    if let Some(d) = recorded.inputs.difference(&now.inputs) {
        bail!(
            "--resume: the points of {} were computed from other inputs: {}; sweep without \
             --resume or into another folder",
            log_path.display(),
            describe(&d, "the log", "this run")
        );
    }
    Ok(keep_in(log.points, &now.shard.points(&now.grid)))
}

/// The first record of each point of `wanted` found in `points`, in the order of `points`.
fn keep_in(points: Vec<SweepPoint>, wanted: &[GridPoint]) -> Vec<SweepPoint> {
    let mut open: HashSet<[u64; 3]> = wanted.iter().map(|p| p.key()).collect();
    points
        .into_iter()
        .filter(|p| open.remove(&p.grid_point().key()))
        .collect()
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

/// The progress bar on a terminal (hidden otherwise).
fn progress(len: usize) -> ProgressBar {
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(len as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} step lengths  {elapsed_precise}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// `points` in the order of the grid: `mu`, then `s_c`, then step length.
fn sort_points(points: &mut [SweepPoint]) {
    points.sort_by(|a, b| {
        a.mu.total_cmp(&b.mu)
            .then(a.s_c.total_cmp(&b.s_c))
            .then(a.step_length_m.total_cmp(&b.step_length_m))
    });
}

/// `stride sweep`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let provenance = provenance(args)?;
    let pool = pool(args.threads)?;
    let log_path = args.out.join(LOG);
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
    let bar = progress(todo.len());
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
    let mut points: Vec<SweepPoint> = fresh.into_iter().chain(done).collect();
    sort_points(&mut points);
    let refined = if !args.no_refine && provenance.shard == Shard::WHOLE {
        pool.install(|| refine_grid(&provenance.inputs, &provenance.grid, &points))
    } else {
        Vec::new()
    };
    finish(&args.out, provenance, points, refined)?;
    eprintln!(
        "{} points solved in {:.1} ms of compute on {} threads",
        todo.len(),
        compute.as_secs_f64() * 1e3,
        pool.current_num_threads()
    );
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
            match p.status {
                PointStatus::Ok => "ok".to_string(),
                other => format!("{other}: {}", p.reason.clone().unwrap_or_default()),
            },
        ));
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
        let reason = p
            .reason
            .clone()
            .unwrap_or_default()
            .replace(['"', ','], " ");
        csv.row_text(&[
            p.step_length_m.to_string(),
            p.s_c.to_string(),
            p.mu.to_string(),
            opt(p.step_time_s),
            opt(p.speed_kmh),
            opt(p.sdot_start),
            p.status.to_string(),
            format!("\"{reason}\""),
        ]);
    }
    csv
}

/// Write `sweep.json`, `sweep.csv`, the plot, and print the table.
fn finish(
    out: &Path,
    provenance: Provenance,
    points: Vec<SweepPoint>,
    refined: Vec<Best>,
) -> Result<()> {
    let best = refined
        .iter()
        .map(|b| b.fastest.clone())
        .chain(points.iter().cloned())
        .filter(|p| p.speed_kmh.is_some())
        .max_by(|a, b| {
            a.speed_kmh
                .unwrap_or(0.0)
                .total_cmp(&b.speed_kmh.unwrap_or(0.0))
        });
    print!("{}", table(&points, &refined));
    let speeds: Vec<(f64, Option<f64>)> = points
        .iter()
        .map(|p| (p.step_length_m, p.speed_kmh))
        .collect();
    let best_xy = best
        .as_ref()
        .and_then(|b| b.speed_kmh.map(|v| (b.step_length_m, v)));
    figures::speed_figure(out, &speeds, best_xy)?;
    csv(&points).write(&out.join("sweep.csv"))?;
    write_json(
        &out.join("sweep.json"),
        &SweepFile {
            provenance,
            points,
            best,
            refined,
        },
    )?;
    Ok(())
}

/// One shard folder read by `merge`.
struct ShardLog {
    dir: PathBuf,
    provenance: Provenance,
    points: Vec<SweepPoint>,
}

fn read_shard(dir: &Path) -> Result<ShardLog> {
    let path = dir.join(LOG);
    if !path.exists() {
        bail!("{} has no {LOG}: not a sweep shard", dir.display());
    }
    let log = read_log(&path)?;
    let Some(provenance) = log.provenance else {
        bail!(
            "{} has no provenance record (written by an older stride): its inputs are \
             unknown, so it cannot be merged; run its shard again",
            path.display()
        );
    };
    if !provenance.shard.is_valid() {
        bail!(
            "{}: the provenance record names shard {}, which is not a slice K/N with 1 <= K \
             <= N",
            path.display(),
            provenance.shard
        );
    }
    Ok(ShardLog {
        dir: dir.to_path_buf(),
        provenance,
        points: log.points,
    })
}

/// Check that every shard has the inputs, grid and shard count of the first, that no shard
/// is missing, and that each holds all its points.
fn check_shards(shards: &[ShardLog]) -> Result<()> {
    let Some(first) = shards.first() else {
        bail!("merge needs at least one shard folder");
    };
    let name = |s: &ShardLog| s.dir.display().to_string();
    let p0 = &first.provenance;
    for s in &shards[1..] {
        let p = &s.provenance;
        if let Some(d) = p0.inputs.difference(&p.inputs) {
            bail!(
                "the shards were computed from other inputs: {}",
                describe(&d, &name(first), &name(s))
            );
        }
        if let Some(d) = stride_sweep::difference(&p0.grid, &p.grid) {
            bail!(
                "the shards belong to different grids (--from, --to, --count, --s-c, --mu): \
                 `{}` is {} in {} and {} in {}",
                d.key,
                d.recorded,
                name(first),
                d.given,
                name(s)
            );
        }
        if p.shard.count != p0.shard.count {
            bail!(
                "the shards belong to different splits: {} is shard {} and {} is shard {}",
                name(first),
                p0.shard,
                name(s),
                p.shard
            );
        }
    }
    let present: BTreeSet<usize> = shards.iter().map(|s| s.provenance.shard.index).collect();
    let missing: Vec<String> = (1..=p0.shard.count)
        .filter(|k| !present.contains(k))
        .map(|k| format!("{k}/{}", p0.shard.count))
        .collect();
    if !missing.is_empty() {
        bail!(
            "shard {} missing: merge needs every shard",
            missing.join(", ")
        );
    }
    for s in shards {
        let want = s.provenance.shard.points(&s.provenance.grid);
        let held: HashSet<[u64; 3]> = s.points.iter().map(|p| p.grid_point().key()).collect();
        let lacking = want.iter().filter(|q| !held.contains(&q.key())).count();
        if lacking > 0 {
            bail!(
                "{} (shard {}) lacks {lacking} of its {} points: complete it with `stride sweep \
                 --resume --shard {}` and the same options",
                name(s),
                s.provenance.shard,
                want.len(),
                s.provenance.shard
            );
        }
    }
    Ok(())
}

/// `stride merge`: combine shard folders into one sweep, refined (unless `no_refine`) as
/// the unsharded sweep is, from the inputs recorded in the shards.
pub fn merge(shards: &[PathBuf], out: &Path, no_refine: bool) -> Result<()> {
    let logs = shards
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>>>()?;
    check_shards(&logs)?;
    let mut provenance = logs[0].provenance.clone();
    provenance.shard = Shard::WHOLE;
    let all: Vec<SweepPoint> = logs.into_iter().flat_map(|s| s.points).collect();
    let mut points = keep_in(all, &provenance.grid.points());
    sort_points(&mut points);
    let refined = if no_refine {
        Vec::new()
    } else {
        refine_grid(&provenance.inputs, &provenance.grid, &points)
    };
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    clear_results(out)?;
    write_atomic(&out.join(LOG), log_text(&provenance, &points)?.as_bytes())?;
    finish(out, provenance, points, refined)
}
