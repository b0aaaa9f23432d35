//! `stride solve` and `stride inspect` for a tree robot (docs/own_robot.md): a robot tree
//! file (`links` is an array) with a knot gait naming its contact points, solved by
//! [`solve_tree_step`] and written into a run folder as the 7-link step is.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Result};
use serde::Serialize;
use stride_biped::solve::{InfeasibleSummary, MaxViolation, UnboundedSummary};
use stride_biped::tree_report::{infeasible_summary, unbounded_summary};
use stride_biped::tree_step::region_of_rows;
use stride_biped::verify::run::Stamped;
use stride_biped::verify::{
    with_whole_step, ExportSpacing, RunId, SummaryRecord, Verification, EXPORT_REFINEMENT, MANIFEST,
};
use stride_biped::{solve_tree_step, trajectory_layout, tree_rows_of, tree_simulate};
use stride_biped::{Check, CrossCheck, Status, TreeOutcome, TreeSimulateOptions, TreeSimulation};
use stride_biped::{TreeSolution, TreeSolveOptions, TreeStep, TreeStepInputs};
use stride_dynamics::Data;
use stride_gait::tree_path::coordinate_names;
use stride_phase::Boundary;
use stride_polygon::{RegionBounds, Side};

use super::solve::{close_report, finish_folder, PROGRAM};
use crate::output::{write_json, Csv, RunFolder};
use crate::tree_figures;
use crate::{Inputs, SolverArgs};

/// The time series of a tree robot's step in its run folder.
pub(crate) const TRAJECTORY_CSV: &str = "trajectory.csv";

/// The inputs of a run in its folder ([`TreeStepInputs`] for a tree robot).
pub(crate) const INPUTS_JSON: &str = "inputs.json";

/// Whether the robot file at `path` is a robot tree file (its `links` is an array). A file
/// that cannot be read or parsed is not: the 7-link reader then reports why.
pub fn is_tree_robot(path: &Path) -> bool {
    stride_dynamics::error::read_model_file(path)
        .ok()
        .and_then(|(_, text)| serde_json::from_str::<serde_json::Value>(&text).ok())
        .is_some_and(|v| v.get("links").is_some_and(serde_json::Value::is_array))
}

/// A tree robot's step as read: its inputs (the robot for the drawings; all of them for
/// `inputs.json`) and the step.
pub(crate) struct TreeInputs {
    /// The robot tree file, the knot gait and its knots as read.
    pub read: TreeStepInputs,
    /// The model on its checked path.
    pub step: TreeStep,
}

impl TreeInputs {
    /// Read the robot tree file and the knot gait of `inputs`; `--step-length` is refused
    /// (the knots fix the path).
    fn load(inputs: &Inputs) -> Result<TreeInputs> {
        let files = &inputs.files;
        if inputs.step_length.is_some() {
            bail!(
                "--step-length does not apply to a tree robot: its knot gait {} fixes the \
                 path; change `step_length` and the knots in the gait file instead",
                files.gait.display()
            );
        }
        let read = TreeStepInputs::read(&files.robot, &files.gait)
            .map_err(|e| with_table_i_hint(&files.robot, &files.gait, e.into()))?;
        let step = read.step()?;
        Ok(TreeInputs { read, step })
    }
}

/// `error`, of reading the gait file `gait` for the robot tree file `robot`, with the hint
/// that a tree robot walks a knot gait when `gait` is a Table I gait file (has `pattern`).
pub(super) fn with_table_i_hint(robot: &Path, gait: &Path, error: anyhow::Error) -> anyhow::Error {
    let table_i = std::fs::read_to_string(gait)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("pattern").is_some());
    if table_i {
        error.context(format!(
            "{} is a robot tree file: it walks a knot gait (`path`, docs/own_robot.md), not a \
             Table I pattern of the 7-link biped",
            robot.display()
        ))
    } else {
        error
    }
}

/// The solver options of a tree step from the command line: `--ds` and `--boundary` as for
/// the 7-link biped, the cross-check unless `--no-cross-check`; `--subsets` is refused.
pub(super) fn options(args: &SolverArgs, cross_check: bool) -> Result<TreeSolveOptions> {
    if args.subsets {
        bail!(
            "--subsets applies to the 7-link biped's double support only: the regions of a \
             tree robot are built exactly"
        );
    }
    let mut o = TreeSolveOptions {
        ni: args.options(cross_check)?.ni,
        ..TreeSolveOptions::default()
    };
    if !cross_check {
        o.cross_check = None;
    }
    Ok(o)
}

/// One phase of the schedule as `summary.json` lists it.
#[derive(Debug, Clone, Serialize)]
struct PhaseRecord {
    start: f64,
    end: f64,
    contacts: Vec<String>,
}

/// `summary.json` of a tree robot's step (docs/formats.md).
#[derive(Debug, Clone, Serialize)]
struct TreeSummary {
    status: Status,
    robot: String,
    step_length_m: f64,
    mu: f64,
    boundary: Boundary,
    step_time_s: Option<f64>,
    speed_kmh: Option<f64>,
    sdot_start: Option<f64>,
    sdot_end: Option<f64>,
    ni_step: f64,
    samples: usize,
    max_violation: Option<MaxViolation>,
    cross_check: Option<CrossCheck>,
    verification: Option<Verification>,
    forward_simulation: Option<TreeSimulation>,
    coordinates: Vec<String>,
    actuators: Vec<String>,
    contact_points: Vec<String>,
    phases: Vec<PhaseRecord>,
    infeasible: Option<InfeasibleSummary>,
    unbounded: Option<UnboundedSummary>,
}

/// The summary of `sol`, the step of `step` solved with `options`.
fn summary(step: &TreeStep, options: &TreeSolveOptions, sol: &TreeSolution) -> TreeSummary {
    let model = step.model();
    let path = step.path();
    let samples = &sol.trajectory.samples;
    let (infeasible, unbounded, step_time_s) = match &sol.outcome {
        TreeOutcome::Step(t) => (None, None, Some(*t)),
        TreeOutcome::Infeasible(i) => (
            Some(infeasible_summary(step, i, &options.ni.bounds)),
            None,
            None,
        ),
        TreeOutcome::Unbounded(u) => (
            None,
            Some(unbounded_summary(step, u, &options.ni.bounds)),
            None,
        ),
    };
    TreeSummary {
        status: sol.status,
        robot: model.name().to_string(),
        step_length_m: path.step_length(),
        mu: path.mu(),
        boundary: options.ni.boundary,
        step_time_s,
        speed_kmh: sol.speed_kmh,
        sdot_start: samples.first().map(|p| p.sdot),
        sdot_end: samples.last().map(|p| p.sdot),
        ni_step: options.ni.step,
        samples: sol.export.samples.len(),
        max_violation: step_time_s.map(|_| MaxViolation {
            equations_of_motion: sol.max_violation.0,
            inequalities: sol.max_violation.1,
        }),
        cross_check: sol.cross_check,
        verification: sol.verification.clone(),
        forward_simulation: None,
        coordinates: coordinate_names(model),
        actuators: model.actuators().iter().map(|a| a.name.clone()).collect(),
        contact_points: model.contacts().iter().map(|c| c.name.clone()).collect(),
        phases: path
            .phases()
            .iter()
            .map(|p| PhaseRecord {
                start: p.start,
                end: p.end,
                contacts: step.contact_names(&p.contacts),
            })
            .collect(),
        infeasible,
        unbounded,
    }
}

/// `trajectory.csv`: one row per sample of the trajectory, the columns of
/// [`trajectory_layout`] (docs/formats.md).
fn trajectory_csv(step: &TreeStep, sol: &TreeSolution) -> Csv {
    let layout = trajectory_layout(step.model());
    let header: Vec<&str> = layout.iter().map(|(name, _)| name.as_str()).collect();
    let mut csv = Csv::new(&header);
    for p in &sol.export.samples {
        csv.row_with(|row| {
            for (_, column) in &layout {
                row.text(&column.cell(p));
            }
        });
    }
    csv
}

/// What one `stride solve` of a tree robot was asked for, and its id.
struct TreeRun {
    id: RunId,
    spacing: ExportSpacing,
    draw: bool,
}

impl TreeRun {
    /// The run of `inputs` with `options`: its id is that of the program, the robot as read,
    /// the checked path and every option.
    fn new(inputs: &TreeInputs, options: &TreeSolveOptions, draw: bool) -> Result<TreeRun> {
        let robot = serde_json::to_string(&inputs.read.robot)?;
        let request = format!(
            "{PROGRAM}\n{robot}\n{:?}\n{options:?}\nfigures: {draw}",
            inputs.step.path()
        );
        Ok(TreeRun {
            id: RunId::of_request(&request),
            spacing: ExportSpacing {
                solver_step: options.ni.step,
                refinement: EXPORT_REFINEMENT,
            },
            draw,
        })
    }
}

/// What `stride verify` checks of the rows `trajectory.csv` will hold, checked before any
/// file is written: the independent check of the solve with the whole-step check added
/// (the rows start at `s = 0` and end at `s = 1` at the summary's step time, with no gap
/// wider than the export's spacing), and the forward simulation. A step whose files would
/// not pass `stride verify` is not ok.
fn check_as_written(
    step: &TreeStep,
    sol: &TreeSolution,
    spacing: &ExportSpacing,
    summary: &mut TreeSummary,
) -> Result<()> {
    let Some(v) = &sol.verification else {
        return Ok(());
    };
    let rows = tree_rows_of(&sol.export);
    let record: SummaryRecord = serde_json::from_value(serde_json::to_value(&*summary)?)?;
    let v = with_whole_step(v.clone(), &rows, &record, spacing);
    if !v.passed && summary.status.is_ok() {
        summary.status = Status::CheckFailed {
            which: Check::IndependentCheck,
        };
    }
    summary.verification = Some(v);
    summary.forward_simulation = Some(tree_simulate(step, &rows, &TreeSimulateOptions::default())?);
    Ok(())
}

/// Write the files of the run into `dir`, the manifest last.
fn write_run(
    dir: &Path,
    run: &TreeRun,
    inputs: &TreeInputs,
    sol: &TreeSolution,
    summary: &TreeSummary,
) -> Result<()> {
    write_json(
        &dir.join(INPUTS_JSON),
        &Stamped {
            run_id: &run.id,
            body: &inputs.read,
        },
    )?;
    write_json(
        &dir.join("summary.json"),
        &Stamped {
            run_id: &run.id,
            body: summary,
        },
    )?;
    trajectory_csv(&inputs.step, sol).write(&dir.join(TRAJECTORY_CSV))?;
    let figs = match run.draw {
        true => Some(tree_figures::tree_figures(
            dir,
            &inputs.read.robot,
            &inputs.step,
            sol,
        )?),
        false => None,
    };
    finish_folder(dir, figs, &run.id, run.spacing, &Default::default())
}

/// The cross-check for people.
fn describe_cross_check(c: &CrossCheck) -> String {
    match *c {
        CrossCheck::Agree {
            relative,
            extrapolated_s,
            grid,
        } => format!(
            "agrees: {extrapolated_s:.4} s extrapolated from {grid} intervals ({relative:.1e})"
        ),
        CrossCheck::Disagree { relative, grid } => {
            format!("disagrees: {relative:.1e} at best, up to {grid} intervals")
        }
        CrossCheck::NoReachabilityStep { grid } => {
            format!("finds no step up to {grid} intervals")
        }
        CrossCheck::BothInfeasible { grid } => format!("finds no step either ({grid} intervals)"),
        CrossCheck::BothUnbounded { grid } => format!("finds it unbounded too ({grid} intervals)"),
        CrossCheck::ReachabilityBounded { grid } => {
            format!("finds a bounded answer ({grid} intervals)")
        }
        CrossCheck::ReachabilityStep { step_time_s, grid } => {
            format!("finds a step of {step_time_s:.4} s ({grid} intervals)")
        }
    }
}

/// The report of a solved tree step, on standard output.
fn console(s: &TreeSummary) {
    if let Some(inf) = &s.infeasible {
        println!("{}", inf.message);
    }
    if let Some(u) = &s.unbounded {
        println!("{}", u.message);
    }
    if let (Some(t), Some(v)) = (s.step_time_s, s.speed_kmh) {
        println!(
            "step time {t:.4} s, speed {v:.3} km/h, sdot(0) = {:.4}, sdot(1) = {:.4} ({} samples)",
            s.sdot_start.unwrap_or(f64::NAN),
            s.sdot_end.unwrap_or(f64::NAN),
            s.samples
        );
    }
    if let Some(m) = &s.max_violation {
        println!(
            "exact check: equations of motion {:.1e}, inequalities {:.1e} (relative)",
            m.equations_of_motion, m.inequalities
        );
    }
    if let Some(v) = &s.verification {
        println!("{} (contacts in m)", v.brief());
    }
    if let Some(sim) = &s.forward_simulation {
        println!(
            "forward simulation (open loop): base drift {:.2e} m at the end, largest {:.2e} m",
            sim.base_drift_end_m, sim.base_drift_m
        );
    }
    match &s.cross_check {
        Some(c) => println!("reachability solver: {}", describe_cross_check(c)),
        None => println!("reachability solver: not run (--no-cross-check)"),
    }
}

/// `stride solve` of a tree robot: the step solved and checked in memory, then every file
/// written into a fresh folder that replaces `out` whole ([`RunFolder`]); on any error
/// nothing is written. A step that is not certified ok ends in a [`super::StatusExit`] after its
/// files are written ([`stride_biped::tree_solve`]).
pub fn solve(
    inputs: &Inputs,
    out: &Path,
    draw: bool,
    cross_check: bool,
    args: &SolverArgs,
) -> Result<()> {
    let tree = TreeInputs::load(inputs)?;
    let options = options(args, cross_check)?;
    let folder = RunFolder::claim(out, MANIFEST)?;
    let started = std::time::Instant::now();
    let sol = solve_tree_step(&tree.step, &options)?;
    let elapsed = started.elapsed();
    let run = TreeRun::new(&tree, &options, draw)?;
    let mut summary = summary(&tree.step, &options, &sol);
    check_as_written(&tree.step, &sol, &run.spacing, &mut summary)?;
    folder.build(|dir| write_run(dir, &run, &tree, &sol, &summary))?;
    console(&summary);
    close_report(elapsed, out, &run.id, summary.status)
}

/// `stride inspect` of a tree robot: the path and the admissible region at one `s`.
#[derive(Debug, Clone, Serialize)]
struct TreeInspection {
    s: f64,
    phase: usize,
    contacts: Vec<String>,
    coordinates: Vec<String>,
    q: Vec<f64>,
    dq_ds: Vec<f64>,
    d2q_ds2: Vec<f64>,
    points: BTreeMap<String, [f64; 2]>,
    underactuated: bool,
    rows: Vec<String>,
    vertices: Vec<[f64; 2]>,
    b_max: Option<f64>,
    b_min: Option<f64>,
}

/// Inspect the tree robot's step of `inputs` at `(s, side)` (docs/formats.md).
pub fn inspect(inputs: &Inputs, s: f64, side: Side) -> Result<()> {
    let tree = TreeInputs::load(inputs)?;
    let step = &tree.step;
    let model = step.model();
    let (point, rows) = step.rows(s, side)?;
    let region = region_of_rows(&rows, RegionBounds::default())?;
    let mut data = Data::new(model);
    model.kinematics(&mut data, point.q.as_slice());
    let points = (0..model.contacts().len())
        .map(|c| {
            let p = model.contact_position(&data, c);
            (model.contacts()[c].name.clone(), [p.x, p.y])
        })
        .collect();
    let report = TreeInspection {
        s,
        phase: point.phase,
        contacts: step.contact_names(&step.path().phases()[point.phase].contacts),
        coordinates: coordinate_names(model),
        q: point.q.iter().copied().collect(),
        dq_ds: point.dq.iter().copied().collect(),
        d2q_ds2: point.ddq.iter().copied().collect(),
        points,
        underactuated: rows.underactuated,
        rows: step.row_names(point.phase, rows.underactuated),
        vertices: region.vertices().iter().map(|v| [v.a, v.b]).collect(),
        b_max: region.b_max(),
        b_min: region.b_min().map(|b| b + 0.0),
    };
    crate::print_json(&report)
}
