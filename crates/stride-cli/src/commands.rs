//! The `solve`, `verify`, `sweep`, `merge` and `index` commands: file input and output
//! around the library calls.

use std::io::{BufRead as _, IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use stride_dynamics::Robot;
use stride_gait::projection::lambda_names;
use stride_gait::Gait;
use stride_sweep::simulate::SUBSTEPS;
use stride_sweep::verify::{self, Profile, SolvedInputs};
use stride_sweep::{
    dense_trajectory, refine, simulate, sweep as run_sweep, Best, Simulation, Solution, SweepGrid,
    SweepPoint, Trajectory, Verification,
};

use crate::figures::{self, Figure};
use crate::output::{write_atomic, write_json, Csv};
use crate::{Inputs, SolverArgs};

/// `stride solve`.
pub fn solve(
    inputs: &Inputs,
    out: &Path,
    draw: bool,
    cross_check: bool,
    args: &SolverArgs,
) -> Result<()> {
    let step = inputs.step_with(args.method())?;
    let options = args.options(cross_check)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let started = std::time::Instant::now();
    let sol = stride_sweep::solve_step(&step, &options)?;
    let elapsed = started.elapsed();
    write_json(&out.join("inputs.json"), &verify::inputs_of(&step))?;
    nfb_csv(&sol).write(&out.join("nfb.csv"))?;
    let export = dense_trajectory(&step, &sol, verify::EXPORT_REFINEMENT)?;
    let profile_path = out.join("profile.csv");
    profile_csv(&export).write(&profile_path)?;
    let mut summary = sol.summary.clone();
    let checked = if export.samples.is_empty() {
        None
    } else {
        Some(check(step.robot(), step.gait(), &profile_path)?)
    };
    if let Some((v, sim)) = &checked {
        summary.verification = Some(v.clone());
        summary.forward_simulation = Some(sim.clone());
    }
    write_json(&out.join("summary.json"), &summary)?;
    if draw {
        let figs = figures::step_figures(out, &step, &sol)?;
        write_index(&out.join("index.html"), "stride solve", &figs)?;
    }
    let s = &summary;
    match (&s.infeasible, s.step_time_s, s.speed_kmh) {
        (Some(inf), _, _) => eprintln!("{}", inf.message),
        (None, Some(t), Some(v)) => {
            eprintln!(
                "step time {t:.4} s, speed {v:.3} km/h, sdot(0) = sdot(1) = {:.4} (sdot_i_max {:.4}, sdot_f_max {:.4})",
                s.sdot_start.unwrap_or(f64::NAN),
                s.sdot_i_max.unwrap_or(f64::NAN),
                s.sdot_f_max.unwrap_or(f64::NAN),
            );
            if let Some(r) = s.reachability_step_time_s {
                eprintln!(
                    "reachability solver: {r:.4} s ({:+.3} %)",
                    100.0 * (r - t) / t
                );
            }
            if let Some(m) = &s.max_violation {
                eprintln!(
                    "exact check: equations of motion {:.1e}, inequalities {:.1e} (relative)",
                    m.equations_of_motion, m.inequalities
                );
            }
            if let Some((v, sim)) = &checked {
                eprint!("{}", report(v, sim));
            }
        }
        _ => {}
    }
    eprintln!(
        "solved in {:.1} ms; wrote {}",
        elapsed.as_secs_f64() * 1e3,
        out.display()
    );
    Ok(())
}

/// A solution that `stride verify` does not certify: a violation above its threshold.
#[derive(Debug)]
pub struct VerificationFailed;

impl std::fmt::Display for VerificationFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("verification failed: a violation exceeds its threshold (see above)")
    }
}

impl std::error::Error for VerificationFailed {}

/// The certificate and the forward simulation of the time series in `profile` (a
/// `profile.csv`), as `stride verify` computes them.
fn check(robot: &Robot, gait: &Gait, profile: &Path) -> Result<(Verification, Simulation)> {
    let text = std::fs::read_to_string(profile)
        .with_context(|| format!("cannot read {}", profile.display()))?;
    let series = Profile::from_csv_str(&text).with_context(|| profile.display().to_string())?;
    let v = verify::verify(robot, gait, &series)?;
    let sim = simulate(robot, gait, &series, SUBSTEPS)?;
    Ok((v, sim))
}

/// The certificate for people: one line per kind with its threshold, then the simulation.
fn report(v: &Verification, sim: &Simulation) -> String {
    let e = &v.equations_of_motion;
    let kind = |name: &str, x: &stride_sweep::verify::Violation, limit: f64, scale: &str| {
        let at = if x.max > 0.0 {
            format!(" ({} at t = {:.4} s)", x.at, x.t)
        } else {
            String::new()
        };
        format!(
            "  {name}: {:.1e} of {scale}{at}; threshold {limit:.0e}\n",
            x.max
        )
    };
    let mut out = format!(
        "independent check of {} samples (largest interval {:.3} ms):\n",
        v.samples,
        v.max_interval_s * 1e3
    );
    out.push_str(&format!(
        "  equations of motion (relative to |G(q)|): typical {:.1e}, worst {:.1e} at t = {:.4} s\n",
        e.typical, e.max, e.t
    ));
    out.push_str(&format!(
        "    resolution (interval doubled): typical {:.1e}, worst row {:.1e}; typical residual at h, 2h, 4h: {:.1e}, {:.1e}, {:.1e}\n",
        e.resolution, e.resolution_max, e.halving[0], e.halving[1], e.halving[2]
    ));
    out.push_str(&format!(
        "    not explained by the resolution: {:.1e} at t = {:.4} s; thresholds {:.0e} (worst), {:.0e} (typical)\n",
        e.unexplained,
        e.unexplained_t,
        verify::EOM_THRESHOLD,
        verify::EOM_TYPICAL_THRESHOLD
    ));
    out.push_str(&kind(
        "torque limits",
        &v.torque_limits,
        verify::INEQUALITY_THRESHOLD,
        "the limit",
    ));
    out.push_str(&kind(
        "normal forces",
        &v.normal_forces,
        verify::INEQUALITY_THRESHOLD,
        "m g",
    ));
    out.push_str(&kind(
        "friction cones",
        &v.friction,
        verify::INEQUALITY_THRESHOLD,
        "m g",
    ));
    out.push_str(&kind(
        "contacts",
        &v.contacts,
        verify::CONTACT_THRESHOLD,
        "the leg length or m g",
    ));
    out.push_str(&format!(
        "  forward simulation (open loop, torques linear in time): hip drift {:.2e} m at the end, \
         largest {:.2e} m at t = {:.4} s; least normal force {:.3} N (planned {:.3} N), \
         friction excess {:.3} N (planned {:.3} N)\n",
        sim.hip_drift_end_m,
        sim.hip_drift_max_m,
        sim.hip_drift_max_t,
        sim.min_normal_force_n,
        sim.planned_min_normal_force_n,
        sim.friction_excess_n,
        sim.planned_friction_excess_n
    ));
    out.push_str(if v.passed {
        "  certified: every violation within its threshold\n"
    } else {
        "  NOT CERTIFIED: a violation exceeds its threshold\n"
    });
    out
}

/// `verify.json`-like output of `stride verify` on standard output.
#[derive(Debug, Serialize)]
struct VerifyOutput<'a> {
    verification: &'a Verification,
    forward_simulation: &'a Simulation,
}

/// `stride verify DIR`: the certificate of `DIR/profile.csv` for the robot and gait of
/// `DIR/inputs.json` (or the files given instead). Prints the report on standard error and
/// the figures as JSON on standard output; fails with [`VerificationFailed`] when a
/// violation exceeds its threshold.
pub fn verify_dir(dir: &Path, robot: Option<&Path>, gait: Option<&Path>) -> Result<()> {
    let inputs_path = dir.join("inputs.json");
    let saved = if robot.is_some() && gait.is_some() {
        None
    } else {
        let text = std::fs::read_to_string(&inputs_path).with_context(|| {
            format!(
                "cannot read {} (written by `stride solve`; or pass --robot and --gait)",
                inputs_path.display()
            )
        })?;
        Some(SolvedInputs::from_json_str(
            &text,
            &inputs_path.display().to_string(),
        )?)
    };
    let robot = match (robot, &saved) {
        (Some(p), _) => Robot::from_path(p)?,
        (None, Some(s)) => s.robot.clone(),
        (None, None) => bail!("no robot: pass --robot"),
    };
    let gait = match (gait, &saved) {
        (Some(p), _) => Gait::from_path(p)?,
        (None, Some(s)) => s.gait,
        (None, None) => bail!("no gait: pass --gait"),
    };
    let (v, sim) = check(&robot, &gait, &dir.join("profile.csv"))?;
    eprint!("{}", report(&v, &sim));
    crate::print_json(&VerifyOutput {
        verification: &v,
        forward_simulation: &sim,
    })?;
    if v.passed {
        Ok(())
    } else {
        Err(VerificationFailed.into())
    }
}

fn nfb_csv(sol: &Solution) -> Csv {
    let mut csv = Csv::new(&["s", "sdot_max", "sdot_min", "b_max", "b_min", "a_star", "f"]);
    for n in &sol.phase_plane.nfb {
        csv.row(&[
            n.s,
            n.b_max.max(0.0).sqrt(),
            n.b_min.max(0.0).sqrt(),
            n.b_max,
            n.b_min,
            n.a_star,
            n.f,
        ]);
    }
    csv
}

/// `profile.csv` columns (SPEC 9): `t,s,sdot,sddot`, the six torques, contact forces,
/// `zmp_x`, then the phase, `q`, `qd`, `qdd` and the saturated constraints, one row per
/// sample of the exported trajectory (`stride_sweep::dense_trajectory`).
fn profile_csv(export: &Trajectory) -> Csv {
    // The columns `stride verify` reads by name come from its own constants.
    let mut header: Vec<String> = ["t", "s", "sdot", "sddot"]
        .into_iter()
        .chain(verify::TORQUE_COLUMNS)
        .chain(verify::FORCE_COLUMNS)
        .chain(["zmp_x", "phase"])
        .map(str::to_string)
        .collect();
    for prefix in ["", "d_", "dd_"] {
        header.extend(verify::COORD_COLUMNS.iter().map(|c| format!("{prefix}{c}")));
    }
    header.push("saturated".to_string());
    let mut csv = Csv::new(&header);
    for p in &export.samples {
        let f = &p.forces;
        let mut cells: Vec<String> = [p.t, p.s, p.sdot, p.sddot]
            .iter()
            .chain(p.tau.iter())
            .chain(
                [
                    f.stance_heel_z,
                    f.stance_toe_z,
                    f.stance_x,
                    f.swing_heel_z,
                    f.swing_x,
                ]
                .iter(),
            )
            .map(|v| v.to_string())
            .collect();
        cells.push(p.zmp_x.map_or_else(String::new, |z| z.to_string()));
        cells.push(p.phase.to_string());
        for v in [&p.q, &p.qd, &p.qdd] {
            cells.extend(v.iter().map(|x| x.to_string()));
        }
        let names = lambda_names(p.phase);
        cells.push(
            p.saturated
                .iter()
                .map(|&j| names[j])
                .collect::<Vec<_>>()
                .join(";"),
        );
        csv.row_text(&cells);
    }
    csv
}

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
    let options = args.solver.options(false)?;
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
        .filter(|p| p.speed_kmh.is_some())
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
            p.status.clone(),
            format!("\"{reason}\""),
        ]);
        table.push_str(&format!(
            "  {:7.4} {:6.3} {:6.3} {:>7} {:>10}  {}\n",
            p.step_length_m,
            p.s_c,
            p.mu,
            p.step_time_s.map_or("-".to_string(), |t| format!("{t:.4}")),
            p.speed_kmh.map_or("-".to_string(), |v| format!("{v:.3}")),
            if p.status == "ok" {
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

fn write_index(path: &Path, title: &str, figs: &[Figure]) -> Result<()> {
    let base = path.parent().unwrap_or(Path::new("."));
    let mut html = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title>\
         <style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}img{{max-width:100%}}</style>\
         </head><body><h1>{title}</h1>\n"
    );
    for f in figs {
        let svg = f.stem.with_extension("svg");
        let rel = svg.strip_prefix(base).unwrap_or(&svg);
        html.push_str(&format!(
            "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
            rel.display(),
            f.caption,
            f.caption
        ));
    }
    html.push_str("</body></html>\n");
    write_atomic(path, html.as_bytes())
}

/// `stride index`: one page showing the figures of result folders.
pub fn index(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let mut figs = Vec::new();
    for dir in dirs {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("cannot list {}", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "svg"))
            .collect();
        entries.sort();
        for svg in entries {
            let name = svg
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let base = out.parent().unwrap_or(Path::new("."));
            let stem = svg.with_extension("");
            let abs = if stem.is_absolute() {
                stem
            } else {
                std::env::current_dir()?.join(stem)
            };
            let base_abs = if base.is_absolute() {
                base.to_path_buf()
            } else {
                std::env::current_dir()?.join(base)
            };
            let rel = abs
                .strip_prefix(&base_abs)
                .map(Path::to_path_buf)
                .unwrap_or(abs.clone());
            figs.push(Figure {
                stem: base.join(rel),
                caption: format!("{}: {name}", dir.display()),
            });
        }
    }
    write_index(out, "stride: figures", &figs)
}
