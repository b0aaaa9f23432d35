//! `stride sweep` of a tree robot (docs/own_robot.md, "A sweep of knot gaits"): knot gait
//! files x `--mu`, every point solved and certified by [`stride_sweep::tree_sweep()`] in
//! parallel, written as `sweep.json`, `sweep.csv`, the speed against step length and
//! `index.html` into a fresh folder that replaces `--out` whole (nothing is written on bad
//! input).

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use serde::Serialize;
use stride_dynamics::Num;
use stride_phase::NiOptions;
use stride_sweep::{tree_sweep, TreeSweep, TreeSweepError, TreeSweepPoint, TreeSweepResult};

use super::index::{escape, figure_html, head, status_text};
use super::sweep::{pool, SweepArgs};
use super::tree::{options, with_table_i_hint};
use crate::figures::{speed_lines_chart, write_captioned, Figure, SpeedLine};
use crate::output::{progress_bar, quoted_cell, write_atomic, write_json, Csv, RunFolder};

/// The file that marks a sweep folder (a `--out` holding it may be replaced).
const MARKER: &str = "sweep.json";

/// The caption of the figure of a sweep of knot gaits.
const CAPTION: &str = "Walking speed of the fastest step of each knot gait file against its \
    step length, one line per mu through its certified points. Gait files without a certified \
    step are crosses under the axis, a row per line; the fastest of the sweep is ringed.";

/// `sweep.json` of a sweep of knot gaits (docs/formats.md).
#[derive(Debug, Serialize)]
struct SweepRecord<'a> {
    /// The robot tree file, as given.
    robot: &'a Path,
    /// The robot's name in its file.
    robot_name: &'a str,
    /// The gait files, as given, in order.
    gaits: &'a [PathBuf],
    /// The `mu` values of `--mu` (empty: each gait file's own).
    mu: &'a [f64],
    /// The NI solver's options of every point.
    solver: NiOptions,
    /// Every point and the fastest.
    #[serde(flatten)]
    result: &'a TreeSweepResult,
}

/// Refuse the options of a step-length sweep, which a knot gait has nothing to apply to.
fn refuse_table_i_options(args: &SweepArgs) -> Result<()> {
    let grid = [
        ("--from", args.from.is_some()),
        ("--to", args.to.is_some()),
        ("--count", args.count.is_some()),
        ("--s-c", !args.s_c.is_empty()),
    ];
    if let Some((name, _)) = grid.iter().find(|(_, given)| *given) {
        bail!(
            "{name} does not apply to a sweep of knot gaits: a knot gait fixes its step length \
             and its schedule (s_c); sweep a family of gait files instead (--gait A.json,B.json) \
             over --mu"
        );
    }
    let log = [("--shard", args.shard.is_some()), ("--resume", args.resume)];
    if let Some((name, _)) = log.iter().find(|(_, given)| *given) {
        bail!(
            "{name} does not apply to a sweep of knot gaits: it is solved whole, without shards \
             or a log to resume"
        );
    }
    Ok(())
}

/// The sweep of the arguments, every input read and checked (nothing solved yet).
fn read_sweep(args: &SweepArgs) -> Result<TreeSweep> {
    refuse_table_i_options(args)?;
    let options = options(&args.solver, true)?;
    TreeSweep::read(&args.robot, &args.gait, &args.mu, options).map_err(|e| match &e {
        TreeSweepError::Gait { file, .. } => {
            let file = file.clone();
            with_table_i_hint(&args.robot, &file, e.into())
        }
        TreeSweepError::Mu { .. } => anyhow::Error::from(e).context("--mu"),
        _ => e.into(),
    })
}

/// `stride sweep` of a robot tree file over knot gait files x `--mu`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let sweep = read_sweep(args)?;
    let pool = pool(args.threads)?;
    let folder = RunFolder::claim(&args.out, MARKER)?;
    let count = sweep.points().len();
    let bar = progress_bar(count, "points");
    let started = std::time::Instant::now();
    let record = |p: &TreeSweepPoint| {
        bar.set_message(format!(
            "{}, mu = {}: {}",
            p.gait.display(),
            Num(p.mu),
            p.status
        ));
        bar.inc(1);
    };
    let result = pool.install(|| tree_sweep(&sweep, &record));
    bar.finish_and_clear();
    let compute = started.elapsed();
    let robot_name = sweep.gaits.first().map_or("", |g| g.step.model().name());
    let file = SweepRecord {
        robot: &args.robot,
        robot_name,
        gaits: &args.gait,
        mu: &args.mu,
        solver: sweep.options.ni,
        result: &result,
    };
    folder.build(|dir| write_files(dir, &file))?;
    print!("{}", table(&result));
    eprintln!(
        "{count} points solved in {:.1} ms of compute on {} threads; wrote {}",
        compute.as_secs_f64() * 1e3,
        pool.current_num_threads(),
        args.out.display()
    );
    Ok(())
}

/// Write `sweep.json`, `sweep.csv`, the figure and the page into `dir`.
fn write_files(dir: &Path, file: &SweepRecord) -> Result<()> {
    let points = &file.result.points;
    let figure = write_captioned(dir, "speed_vs_step_length", CAPTION, &chart(file.result))?;
    csv(points).write(&dir.join("sweep.csv"))?;
    write_index(&dir.join("index.html"), file.result, &figure)?;
    write_json(&dir.join(MARKER), file)
}

/// The speed against step length: one line per `mu` (in order of first appearance), the
/// fastest point ringed.
fn chart(result: &TreeSweepResult) -> crate::plot::Chart {
    let mut mus: Vec<f64> = Vec::new();
    for p in &result.points {
        if !mus.contains(&p.mu) {
            mus.push(p.mu);
        }
    }
    let at = |p: &TreeSweepPoint| (p.step_length_m, p.certified_speed());
    let lines: Vec<SpeedLine> = mus
        .iter()
        .map(|mu| {
            let label = format!("mu = {}", Num(*mu));
            SpeedLine::of(label, &result.points, mu, |p| p.mu, at)
        })
        .collect();
    let best = result
        .best
        .as_ref()
        .and_then(|b| b.certified_speed().map(|v| (b.step_length_m, v)));
    speed_lines_chart("Walking speed vs step length (knot gaits)", &lines, best)
}

/// `sweep.csv`: one row per point.
fn csv(points: &[TreeSweepPoint]) -> Csv {
    let mut csv = Csv::new(&[
        "gait",
        "step_length_m",
        "mu",
        "step_time_s",
        "speed_kmh",
        "sdot_start",
        "status",
        "reason",
    ]);
    for p in points {
        csv.row_with(|row| {
            row.text(&quoted_cell(Some(&p.gait.display().to_string())))
                .num(p.step_length_m)
                .num(p.mu)
                .opt(p.step_time_s)
                .opt(p.speed_kmh)
                .opt(p.sdot_start)
                .text(&p.status.to_string())
                .text(&quoted_cell(p.reason.as_deref()));
        });
    }
    csv
}

/// The fastest point for people, or that there is none.
fn fastest_text(best: Option<&TreeSweepPoint>) -> String {
    match best {
        Some(b) => format!(
            "fastest: {} (D_s = {} m, mu = {}): {:.3} km/h, T = {:.4} s",
            b.gait.display(),
            Num(b.step_length_m),
            Num(b.mu),
            b.speed_kmh.unwrap_or(f64::NAN),
            b.step_time_s.unwrap_or(f64::NAN)
        ),
        None => "no certified point: no fastest step".to_string(),
    }
}

/// The console table of the sweep.
fn table(result: &TreeSweepResult) -> String {
    let mut table = String::from("  D_s (m)     mu   T (s)   V (km/h)  status  gait\n");
    for p in &result.points {
        table.push_str(&format!(
            "  {:7.4} {:6.3} {:>7} {:>10}  {}  {}\n",
            p.step_length_m,
            p.mu,
            p.step_time_s.map_or("-".to_string(), |t| format!("{t:.4}")),
            p.speed_kmh.map_or("-".to_string(), |v| format!("{v:.3}")),
            status_text(p.status, p.reason.as_deref()),
            p.gait.display()
        ));
    }
    table.push_str(&fastest_text(result.best.as_ref()));
    table.push('\n');
    table
}

/// One row of the table of the page.
fn point_row(p: &TreeSweepPoint) -> String {
    let opt =
        |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    format!(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        escape(&p.gait.display().to_string()),
        Num(p.step_length_m),
        Num(p.mu),
        opt(p.step_time_s, 4),
        opt(p.speed_kmh, 3),
        escape(&status_text(p.status, p.reason.as_deref()))
    )
}

/// `index.html`: what the sweep found, the figure and a table of every point.
fn write_index(path: &Path, result: &TreeSweepResult, fig: &Figure) -> Result<()> {
    let base = path.parent().unwrap_or(Path::new("."));
    let certified = result
        .points
        .iter()
        .filter(|p| p.certified_speed().is_some())
        .count();
    let mut html = head("stride sweep of knot gaits");
    html.push_str(&format!(
        "<p>{} points, {certified} with a certified step; {}. Files: <a href=\"sweep.csv\">\
         sweep.csv</a>, <a href=\"sweep.json\">sweep.json</a>.</p>\n",
        result.points.len(),
        escape(&fastest_text(result.best.as_ref()))
    ));
    html.push_str(&figure_html(base, fig));
    html.push_str(
        "<table><caption>The points of the sweep, mu slowest, the gait files in order\
         </caption>\n<tr><th>gait</th><th>D_s (m)</th><th>mu</th><th>T (s)</th>\
         <th>V (km/h)</th><th>status</th></tr>\n",
    );
    for p in &result.points {
        html.push_str(&point_row(p));
    }
    html.push_str("</table>\n</body></html>\n");
    write_atomic(path, html.as_bytes())
}
