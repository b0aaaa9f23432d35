//! `stride sweep` and `stride merge`: the step-length grid, shards, resume and refinement.

use std::io::{BufRead as _, IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use stride_sweep::{refine, sweep as run_sweep, Best, PointStatus, SweepGrid, SweepPoint};

use crate::figures;
use crate::output::{write_atomic, write_json, Csv};
use crate::{Inputs, SolverArgs};

/// Arguments of `stride sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    #[command(flatten)]
    pub inputs: Inputs,
    /// Shortest step length, m.
    #[arg(long, default_value_t = 0.30, allow_negative_numbers = true)]
    pub from: f64,
    /// Longest step length, m.
    #[arg(long, default_value_t = 0.55, allow_negative_numbers = true)]
    pub to: f64,
    /// Number of step lengths.
    #[arg(long, default_value_t = 11)]
    pub count: usize,
    /// Values of s_c to sweep (comma-separated; default: the gait file's).
    #[arg(long = "s-c", value_delimiter = ',', allow_negative_numbers = true)]
    pub s_c: Vec<f64>,
    /// Values of mu to sweep (comma-separated; default: the gait file's).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub mu: Vec<f64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "results/sweep")]
    pub out: PathBuf,
    /// Run only slice K of N (1-based, `K/N`): points i with i mod N = K - 1.
    #[arg(long)]
    pub shard: Option<String>,
    /// Skip points already recorded in OUT/points.jsonl.
    #[arg(long)]
    pub resume: bool,
    /// Do not refine the best step length.
    #[arg(long = "no-refine")]
    pub no_refine: bool,
    #[command(flatten)]
    pub solver: SolverArgs,
}

/// `sweep.json` (SPEC 9).
#[derive(Debug, Serialize)]
struct SweepFile {
    grid: SweepGrid,
    points: Vec<SweepPoint>,
    best: Option<SweepPoint>,
    refined: Vec<Best>,
}

fn parse_shard(text: &str) -> Result<(usize, usize)> {
    let (k, n) = text
        .split_once('/')
        .with_context(|| format!("--shard must be K/N, got {text:?}"))?;
    let k: usize = k
        .trim()
        .parse()
        .with_context(|| format!("--shard K: {k:?}"))?;
    let n: usize = n
        .trim()
        .parse()
        .with_context(|| format!("--shard N: {n:?}"))?;
    if n == 0 || k == 0 || k > n {
        bail!("--shard K/N needs 1 <= K <= N, got {k}/{n}");
    }
    Ok((k, n))
}

fn same_point(p: &SweepPoint, q: (f64, f64, f64)) -> bool {
    p.step_length_m == q.0 && p.s_c == q.1 && p.mu == q.2
}

fn read_points(path: &Path) -> Result<Vec<SweepPoint>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        // A line cut short by an interrupted run is skipped; its point is solved again.
        match serde_json::from_str::<SweepPoint>(&line) {
            Ok(p) => out.push(p),
            Err(e) => eprintln!(
                "{}:{}: skipping an incomplete record ({e})",
                path.display(),
                i + 1
            ),
        }
    }
    Ok(out)
}

/// `stride sweep`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let (robot, gait) = args.inputs.load()?;
    if !(args.from.is_finite() && args.to.is_finite() && args.from > 0.0 && args.to >= args.from) {
        bail!(
            "--from and --to must be positive with from <= to, got {} and {}",
            args.from,
            args.to
        );
    }
    if args.count == 0 {
        bail!("--count must be at least 1");
    }
    if let Some(v) = args
        .s_c
        .iter()
        .find(|v| !(v.is_finite() && **v > 0.0 && **v < 1.0))
    {
        bail!("--s-c values must lie in the open interval (0, 1), got {v}");
    }
    if let Some(v) = args.mu.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        bail!("--mu values must be positive, got {v}");
    }
    let grid = SweepGrid {
        step_lengths: SweepGrid::linspace(args.from, args.to, args.count),
        s_c: if args.s_c.is_empty() {
            vec![gait.s_c]
        } else {
            args.s_c.clone()
        },
        mu: if args.mu.is_empty() {
            vec![gait.mu]
        } else {
            args.mu.clone()
        },
    };
    let options = args.solver.options(true)?;
    let all = grid.points();
    let (k, n) = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => (1, 1),
    };
    let mine: Vec<(f64, f64, f64)> = all
        .iter()
        .enumerate()
        .filter(|(i, _)| i % n == k - 1)
        .map(|(_, p)| *p)
        .collect();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let log_path = args.out.join("points.jsonl");
    let mut done = if args.resume {
        read_points(&log_path)?
    } else {
        Vec::new()
    };
    done.retain(|p| mine.iter().any(|q| same_point(p, *q)));
    let todo: Vec<(f64, f64, f64)> = mine
        .iter()
        .copied()
        .filter(|q| !done.iter().any(|p| same_point(p, *q)))
        .collect();
    // The log is rewritten from the points kept, then appended to point by point.
    let mut kept = String::new();
    for p in &done {
        kept.push_str(&serde_json::to_string(p)?);
        kept.push('\n');
    }
    write_atomic(&log_path, kept.as_bytes())?;
    let log = Mutex::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&log_path)
            .with_context(|| format!("cannot append to {}", log_path.display()))?,
    );
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(todo.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} step lengths  {elapsed_precise}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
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
    let fresh = pool.install(|| run_sweep(&robot, &gait, &todo, &options, &record));
    bar.finish_and_clear();
    let compute = started.elapsed();
    let mut points: Vec<SweepPoint> = mine
        .iter()
        .filter_map(|q| {
            fresh
                .iter()
                .chain(done.iter())
                .find(|p| same_point(p, *q))
                .cloned()
        })
        .collect();
    points.sort_by(|a, b| {
        (a.mu, a.s_c, a.step_length_m)
            .partial_cmp(&(b.mu, b.s_c, b.step_length_m))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let refined = if !args.no_refine && n == 1 {
        refine_all(&robot, &gait, &grid, &points, &options, &pool)
    } else {
        Vec::new()
    };
    finish(&args.out, grid, points, refined)?;
    eprintln!(
        "{} points solved in {:.1} ms of compute on {} threads",
        todo.len(),
        compute.as_secs_f64() * 1e3,
        pool.current_num_threads()
    );
    Ok(())
}

fn refine_all(
    robot: &stride_dynamics::Robot,
    gait: &stride_gait::Gait,
    grid: &SweepGrid,
    points: &[SweepPoint],
    options: &stride_sweep::SolveOptions,
    pool: &rayon::ThreadPool,
) -> Vec<Best> {
    let mut out = Vec::new();
    for &mu in &grid.mu {
        for &s_c in &grid.s_c {
            let line: Vec<SweepPoint> = points
                .iter()
                .filter(|p| p.mu == mu && p.s_c == s_c)
                .cloned()
                .collect();
            if let Some(b) = pool.install(|| refine(robot, gait, &line, options)) {
                out.push(b);
            }
        }
    }
    out
}

/// Write `sweep.json`, `sweep.csv`, the plot, and print the table.
fn finish(out: &Path, grid: SweepGrid, points: Vec<SweepPoint>, refined: Vec<Best>) -> Result<()> {
    let best = refined
        .iter()
        .map(|b| b.fastest.clone())
        .chain(points.iter().cloned())
        .filter(|p| p.certified_speed().is_some())
        .max_by(|a, b| {
            a.speed_kmh
                .unwrap_or(0.0)
                .total_cmp(&b.speed_kmh.unwrap_or(0.0))
        });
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
    let mut table = String::new();
    table.push_str("  D_s (m)    s_c     mu   T (s)   V (km/h)  status\n");
    for p in &points {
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
        table.push_str(&format!(
            "  {:7.4} {:6.3} {:6.3} {:>7} {:>10}  {}\n",
            p.step_length_m,
            p.s_c,
            p.mu,
            p.step_time_s.map_or("-".to_string(), |t| format!("{t:.4}")),
            p.speed_kmh.map_or("-".to_string(), |v| format!("{v:.3}")),
            if p.status == PointStatus::Ok {
                "ok".to_string()
            } else {
                format!("{}: {}", p.status, p.reason.clone().unwrap_or_default())
            },
        ));
    }
    for b in &refined {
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
    print!("{table}");
    let speeds: Vec<(f64, Option<f64>)> = points
        .iter()
        .map(|p| (p.step_length_m, p.speed_kmh))
        .collect();
    let best_xy = best
        .as_ref()
        .and_then(|b| b.speed_kmh.map(|v| (b.step_length_m, v)));
    figures::speed_figure(out, &speeds, best_xy)?;
    csv.write(&out.join("sweep.csv"))?;
    write_json(
        &out.join("sweep.json"),
        &SweepFile {
            grid,
            points,
            best,
            refined,
        },
    )?;
    Ok(())
}

/// `stride merge`: combine shard folders into one sweep.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<()> {
    let mut points: Vec<SweepPoint> = Vec::new();
    for dir in shards {
        let path = dir.join("points.jsonl");
        if !path.exists() {
            bail!("{} has no points.jsonl: not a sweep shard", dir.display());
        }
        for p in read_points(&path)? {
            if !points
                .iter()
                .any(|q| same_point(q, (p.step_length_m, p.s_c, p.mu)))
            {
                points.push(p);
            }
        }
    }
    points.sort_by(|a, b| {
        (a.mu, a.s_c, a.step_length_m)
            .partial_cmp(&(b.mu, b.s_c, b.step_length_m))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let uniq = |f: fn(&SweepPoint) -> f64| {
        let mut v: Vec<f64> = points.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let grid = SweepGrid {
        step_lengths: uniq(|p| p.step_length_m),
        s_c: uniq(|p| p.s_c),
        mu: uniq(|p| p.mu),
    };
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut log = String::new();
    for p in &points {
        log.push_str(&serde_json::to_string(p)?);
        log.push('\n');
    }
    write_atomic(&out.join("points.jsonl"), log.as_bytes())?;
    finish(out, grid, points, Vec::new())
}
