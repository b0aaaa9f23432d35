//! `stride optimize`: the fastest certified gait within bounds on the step length, `s_c`
//! and the walking pattern's keys, written with what limits it, the convergence, the
//! slices, and its step solved and certified in `best_step/`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result};
use stride_biped::Status;
use stride_sweep::optimize::{
    default_bounds, optimize as run_optimize, Bound, OptimizeOptions, OptimizeReport, Optimized,
    SearchOptions, Stage,
};
use stride_sweep::{SweepInputs, SweepPoint, SweepSolver};

use super::index::write_index;
use super::solve::write_solved;
use super::sweep::pool;
use super::StatusExit;
use crate::output::{progress_bar, write_json, Csv, RunFolder};
use crate::{optimize_figures, InputFiles, SolverArgs};

/// The file that marks an optimization folder.
const SUMMARY: &str = "optimize.json";

/// Arguments of `stride optimize`.
#[derive(clap::Args, Debug, Clone)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub inputs: InputFiles,
    /// A key to vary and its range, KEY=LO..HI (repeat for several): step_length, s_c, x_s
    /// (or x_e, tied by x_e = 1 + x_s), theta, apex_x, apex_height, hip_margin, hip_bob;
    /// each bound a valid value of the gait file's key. Default: all but x_e over the
    /// ranges of docs/optimization.md.
    #[arg(long = "vary", value_name = "KEY=LO..HI")]
    pub vary: Vec<String>,
    /// Evaluations of the search, all starts together (at least --starts, at most 1000000).
    #[arg(long, default_value_t = SearchOptions::default().budget)]
    pub budget: usize,
    /// Starts of the multi-start search (1 to 1024): the gait file's values, then random
    /// points.
    #[arg(long, default_value_t = SearchOptions::default().starts)]
    pub starts: usize,
    /// Seed of the random start points.
    #[arg(long, default_value_t = SearchOptions::default().seed)]
    pub seed: u64,
    /// Worker threads, 1 to 256 (default, or 0: all cores); the result does not depend on
    /// them.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder (absent, empty, or an earlier optimization's, which it replaces).
    #[arg(long, default_value = "results/optimize")]
    pub out: PathBuf,
    /// Do not draw the figures (of the folder and of best_step/).
    #[arg(long = "no-figures")]
    pub no_figures: bool,
    #[command(flatten)]
    pub solver: SolverArgs,
}

/// `stride optimize`.
pub fn optimize(args: &OptimizeArgs) -> Result<()> {
    let (robot, gait) = args.inputs.load_table_i()?;
    let bounds = if args.vary.is_empty() {
        default_bounds(&gait)
    } else {
        args.vary
            .iter()
            .map(|v| v.parse::<Bound>())
            .collect::<Result<Vec<_>, _>>()?
    };
    let mut options = OptimizeOptions::default();
    options.search.budget = args.budget;
    options.search.starts = args.starts;
    options.search.seed = args.seed;
    let solver = SweepSolver {
        ni: args.solver.options(true)?.ni,
        method: args.solver.method(),
    };
    let inputs = SweepInputs::new(robot, &gait, solver);
    let folder = RunFolder::claim(&args.out, SUMMARY)?;
    let pool = pool(args.threads)?;
    let slices = bounds.len() * (options.slice_points + 2);
    let bar = progress_bar(
        options.baseline_count + options.search.budget + slices,
        "solves",
    );
    let started = std::time::Instant::now();
    let solves = AtomicUsize::new(0);
    let tick = |stage: Stage, p: &SweepPoint| {
        solves.fetch_add(1, Ordering::Relaxed);
        bar.set_message(format!("{stage:?}: {}", p.status));
        bar.inc(1);
    };
    let result = pool.install(|| run_optimize(&inputs, &gait, &bounds, &options, &tick))?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let written = folder.build(|dir| write_folder(dir, &inputs, &result, !args.no_figures))?;
    print!("{}", table(&result.report));
    let n = solves.load(Ordering::Relaxed);
    eprintln!(
        "{n} steps solved and certified ({} by the search, the rest for the paper-pattern \
         grid and the slices; its refinement's not counted) in {elapsed:.1} s on {} threads: \
         {:.1} per second; wrote {}",
        result.report.evaluations,
        pool.current_num_threads(),
        n as f64 / elapsed.max(1e-9),
        args.out.display()
    );
    match written {
        None => {
            eprintln!("no candidate was certified: no best gait");
            Err(StatusExit {
                status: Status::Infeasible,
            }
            .into())
        }
        Some(status) => StatusExit::of(status).map_or(Ok(()), |e| Err(e.into())),
    }
}

/// Write every file of the optimization into `dir`; returns the status of `best_step/` as
/// written (`None` without a best gait).
fn write_folder(
    dir: &Path,
    inputs: &SweepInputs,
    result: &Optimized,
    draw: bool,
) -> Result<Option<Status>> {
    evaluations_csv(result).write(&dir.join("evaluations.csv"))?;
    slices_csv(result).write(&dir.join("slices.csv"))?;
    let mut status = None;
    if let (Some(best), Some((step, sol))) = (&result.report.best, &result.best) {
        write_json(&dir.join("best_gait.json"), &best.gait)?;
        let summary = write_solved(
            &dir.join("best_step"),
            step,
            &inputs.solve_options(),
            sol,
            draw,
        )
        .context("cannot write best_step")?;
        status = Some(summary.status);
    }
    if draw {
        let mut figs = vec![optimize_figures::convergence_figure(dir, result)?];
        figs.extend(optimize_figures::slice_figures(dir, result)?);
        write_index(
            &dir.join("index.html"),
            "stride optimize",
            &[(std::path::PathBuf::new(), figs)],
        )?;
    }
    write_json(&dir.join(SUMMARY), &result.report)?;
    Ok(status)
}

/// `evaluations.csv`: every evaluation of the search, start by start.
fn evaluations_csv(result: &Optimized) -> Csv {
    let bounds = &result.report.provenance.bounds;
    let mut header = vec!["start".to_string(), "evaluation".to_string()];
    header.extend(bounds.iter().map(|b| b.key.to_string()));
    header.extend(["speed_kmh", "step_time_s", "status"].map(str::to_string));
    let mut csv = Csv::new(&header);
    let opt = |v: Option<f64>| v.map_or_else(String::new, |x| x.to_string());
    for run in &result.runs {
        for (i, t) in run.trials.iter().enumerate() {
            let mut cells = vec![run.start.to_string(), i.to_string()];
            cells.extend(bounds.iter().zip(&t.u).map(|(b, &u)| b.at(u).to_string()));
            cells.push(opt(t.value));
            cells.push(opt(t.record.step_time_s));
            cells.push(t.record.status.to_string());
            csv.row_text(&cells);
        }
    }
    csv
}

/// `slices.csv`: the 1-D slices through the best gait.
fn slices_csv(result: &Optimized) -> Csv {
    let mut csv = Csv::new(&["key", "value", "speed_kmh", "step_time_s", "status"]);
    let opt = |v: Option<f64>| v.map_or_else(String::new, |x| x.to_string());
    for p in &result.slices {
        csv.row_text(&[
            p.key.to_string(),
            p.value.to_string(),
            opt(p.point.certified_speed()),
            opt(p.point.step_time_s),
            p.point.status.to_string(),
        ]);
    }
    csv
}

/// The console report: the paper-pattern optimum, the best gait, its keys and limits.
fn table(report: &OptimizeReport) -> String {
    let mut out = String::new();
    if let Some(b) = &report.baseline {
        out.push_str(&format!(
            "paper pattern, best step length: D_s = {:.4} m, {:.3} km/h, T = {:.4} s\n",
            b.step_length_m,
            b.speed_kmh.unwrap_or(f64::NAN),
            b.step_time_s.unwrap_or(f64::NAN)
        ));
    }
    let Some(best) = &report.best else {
        out.push_str("no certified gait within the bounds\n");
        return out;
    };
    out.push_str(&format!(
        "best gait: {:.3} km/h, T = {:.4} s (start {}, evaluation {})\n",
        best.speed_kmh, best.step_time_s, best.start, best.evaluation
    ));
    if let Some(i) = &report.improvement {
        out.push_str(&format!(
            "improvement: {:+.3} km/h ({:+.1} %)\n",
            i.speed_kmh, i.percent
        ));
    }
    out.push_str("  key            value        range              bound  below / above\n");
    for k in &best.keys {
        let side = |p: &Option<stride_sweep::optimize::Probe>| {
            p.as_ref().map_or("-".to_string(), |p| match p.speed_kmh {
                Some(v) => format!("{v:.3}"),
                None => p.status.to_string(),
            })
        };
        out.push_str(&format!(
            "  {:<12} {:>10.5}  {:>8.4}..{:<8.4} {:>6}  {} / {}\n",
            k.key.to_string(),
            k.value,
            k.lo,
            k.hi,
            k.active_bound
                .map_or("-".to_string(), |b| format!("{b:?}").to_lowercase()),
            side(&k.below),
            side(&k.above)
        ));
    }
    for s in best.saturated.iter().take(6) {
        out.push_str(&format!(
            "  saturated: {} ({}) {:.1} % of the step time\n",
            s.constraint,
            s.phase,
            100.0 * s.time_share
        ));
    }
    out
}
