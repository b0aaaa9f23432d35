//! `stride solve` and `stride inspect` for a tree robot (docs/own_robot.md): a robot tree
//! file (`links` is an array) with a knot gait naming its contact points, solved by
//! [`solve_tree_step`] and written into a run folder as the 7-link step is.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Result};
use serde::Serialize;
use stride_biped::diagnosis::diagnose_tree;
use stride_biped::solve::{
    named_sources, unbounded_in, InfeasibleSummary, MaxViolation, UnboundedSummary,
};
use stride_biped::tree_step::region_of_rows;
use stride_biped::verify::run::Stamped;
use stride_biped::verify::{ExportSpacing, RunId, Verification, MANIFEST};
use stride_biped::{solve_tree_step, CrossCheck, Status, TreeOutcome, TreeSolution};
use stride_biped::{TreeSolveOptions, TreeStep};
use stride_dynamics::{Data, Description};
use stride_gait::tree_path::coordinate_names;
use stride_phase::{Boundary, Infeasible, InfeasibleReason, Unbounded};
use stride_polygon::{RegionBounds, Side};

use super::solve::{close_report, finish_folder, PROGRAM};
use crate::output::{write_json, Csv, RunFolder};
use crate::tree_figures;
use crate::{Inputs, SolverArgs};

/// The time series of a tree robot's step in its run folder.
pub(crate) const TRAJECTORY_CSV: &str = "trajectory.csv";

/// Whether the robot file at `path` is a robot tree file (its `links` is an array). A file
/// that cannot be read or parsed is not: the 7-link reader then reports why.
pub fn is_tree_robot(path: &Path) -> bool {
    stride_dynamics::error::read_model_file(path)
        .ok()
        .and_then(|(_, text)| serde_json::from_str::<serde_json::Value>(&text).ok())
        .is_some_and(|v| v.get("links").is_some_and(serde_json::Value::is_array))
}

/// A tree robot's step as read: its description (for the drawings) and the step.
pub(crate) struct TreeInputs {
    /// The robot tree file as read.
    pub description: Description,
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
        let description = Description::from_path(&files.robot)?;
        let step = TreeStep::read(&files.robot, &files.gait).map_err(|e| {
            let table_i = std::fs::read_to_string(&files.gait)
                .ok()
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                .is_some_and(|v| v.get("pattern").is_some());
            let error = anyhow::Error::from(e);
            if table_i {
                error.context(format!(
                    "{} is a robot tree file: it walks a knot gait (`path`, docs/own_robot.md), \
                     not a Table I pattern of the 7-link biped",
                    files.robot.display()
                ))
            } else {
                error
            }
        })?;
        Ok(TreeInputs { description, step })
    }
}

/// The solver options of a tree step from the command line: `--ds` and `--boundary` as for
/// the 7-link biped, the cross-check unless `--no-cross-check`; `--subsets` is refused.
fn options(args: &SolverArgs, cross_check: bool) -> Result<TreeSolveOptions> {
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
    coordinates: Vec<String>,
    actuators: Vec<String>,
    contact_points: Vec<String>,
    phases: Vec<PhaseRecord>,
    infeasible: Option<InfeasibleSummary>,
    unbounded: Option<UnboundedSummary>,
}

/// The names of the contact points of `contacts`, in schedule order.
fn contact_names(step: &TreeStep, contacts: &[stride_gait::Contact]) -> Vec<String> {
    let points = step.model().contacts();
    contacts
        .iter()
        .flat_map(|c| c.points())
        .map(|p| points[p].name.clone())
        .collect()
}

/// The names of the rows of the region at `(s, side)` (none where the rows fail).
fn rows_at(step: &TreeStep, s: f64, side: Side) -> Vec<String> {
    let phase = step.phase(s, side);
    step.rows(s, side)
        .map(|(_, r)| step.row_names(phase, r.underactuated))
        .unwrap_or_default()
}

/// Why no step exists, with the rows named: where the band closes and what bounds it; where
/// no motion is admissible at all (`empty_region`), the limits that conflict there and what
/// would have to change ([`diagnose_tree`]).
fn infeasible_summary(
    step: &TreeStep,
    inf: &Infeasible,
    bounds: &RegionBounds,
) -> InfeasibleSummary {
    let s = inf.s.clamp(0.0, 1.0);
    let names = rows_at(step, s, Side::Before);
    let (upper, lower) = (
        named_sources(&names, &inf.upper),
        named_sources(&names, &inf.lower),
    );
    // An empty region found at the start of a segment lies on the later side of its
    // breakpoint; the rows bounding the band are those of the last region before it.
    let diagnosis = matches!(inf.reason, InfeasibleReason::EmptyRegion)
        .then(|| diagnose_tree(step, s, Side::After, bounds))
        .flatten();
    let side = match diagnosis {
        Some(_) => Side::After,
        None => Side::Before,
    };
    let phase = step.phase(s, side);
    let on_ground = contact_names(step, &step.path().phases()[phase].contacts).join(", ");
    let head = format!(
        "no step: at s = {:.4} (phase {phase}, on {on_ground})",
        inf.s
    );
    let reason = inf.reason.code().replace('_', " ");
    let message = if let Some(d) = &diagnosis {
        format!("{head} {}", d.sentence())
    } else if upper.is_empty() && lower.is_empty() {
        format!(
            "{head} no motion is admissible ({reason}: no speed and acceleration satisfy the \
             limits together)"
        )
    } else {
        let list = |v: &[String]| {
            if v.is_empty() {
                "nothing".to_string()
            } else {
                v.join(", ")
            }
        };
        format!(
            "{head} the admissible speeds close ({reason}); bounded above by {} and below by {}",
            list(&upper),
            list(&lower)
        )
    };
    let (conflict, remedies) =
        diagnosis.map_or_else(Default::default, |d| (d.conflict, d.remedies));
    InfeasibleSummary {
        s: inf.s,
        reason: inf.reason.code().to_string(),
        upper,
        lower,
        conflict,
        remedies,
        message,
    }
}

/// Where no constraint limits the step, for people.
fn unbounded_summary(step: &TreeStep, u: &Unbounded, bounds: &RegionBounds) -> UnboundedSummary {
    let phase = format!("phase {}", step.phase(u.s.clamp(0.0, 1.0), Side::Before));
    unbounded_in(&phase, u, bounds)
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
        coordinates: coordinate_names(model),
        actuators: model.actuators().iter().map(|a| a.name.clone()).collect(),
        contact_points: model.contacts().iter().map(|c| c.name.clone()).collect(),
        phases: path
            .phases()
            .iter()
            .map(|p| PhaseRecord {
                start: p.start,
                end: p.end,
                contacts: contact_names(step, &p.contacts),
            })
            .collect(),
        infeasible,
        unbounded,
    }
}

/// `trajectory.csv`: one row per sample of the trajectory (docs/formats.md).
fn trajectory_csv(step: &TreeStep, sol: &TreeSolution) -> Csv {
    let model = step.model();
    let coords = coordinate_names(model);
    let mut header: Vec<String> = ["t", "s", "phase", "sdot", "sddot"]
        .into_iter()
        .map(str::to_string)
        .collect();
    for prefix in ["q", "qd"] {
        header.extend(coords.iter().map(|c| format!("{prefix}_{c}")));
    }
    header.extend(model.actuators().iter().map(|a| format!("tau_{}", a.name)));
    for c in model.contacts() {
        header.extend([
            format!("{}_normal", c.name),
            format!("{}_tangential", c.name),
        ]);
    }
    let mut csv = Csv::new(&header);
    for p in &sol.export.samples {
        csv.row_with(|row| {
            row.num(p.t).num(p.s).text(&p.phase.to_string());
            for v in [p.sdot, p.sddot]
                .iter()
                .chain(p.q.iter())
                .chain(p.qd.iter())
                .chain(p.tau.iter())
                .chain(p.contact_forces.iter().flatten())
            {
                row.num(*v);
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
        let robot = serde_json::to_string(&inputs.description)?;
        let request = format!(
            "{PROGRAM}\n{robot}\n{:?}\n{options:?}\nfigures: {draw}",
            inputs.step.path()
        );
        Ok(TreeRun {
            id: RunId::of_request(&request),
            spacing: ExportSpacing {
                solver_step: options.ni.step,
                refinement: 1,
            },
            draw,
        })
    }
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
            &inputs.description,
            &inputs.step,
            sol,
        )?),
        false => None,
    };
    finish_folder(dir, figs, &run.id, run.spacing)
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
    let summary = summary(&tree.step, &options, &sol);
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
        contacts: contact_names(step, &step.path().phases()[point.phase].contacts),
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
