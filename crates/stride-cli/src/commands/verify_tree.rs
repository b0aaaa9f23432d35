//! `stride verify` of a tree robot's run folder (docs/own_robot.md): the step rebuilt from
//! `inputs.json` (or `--robot` / `--gait`), `trajectory.csv` read and checked by the
//! independent check ([`tree_verify()`]) and the whole-step check, every file against
//! `run.json`, and the rows simulated forward ([`tree_simulate()`]).

use std::path::Path;

use anyhow::Result;
use stride_biped::tree_verify::read_trajectory_csv;
use stride_biped::verify::run::read_stamped;
use stride_biped::verify::{with_whole_step, RunId};
use stride_biped::{tree_simulate, tree_verify, TreeSimulateOptions, TreeSimulation};
use stride_biped::{TreeStepInputs, Verification};
use stride_dynamics::{Description, Model};
use stride_gait::tree_path::read_tree_gait;

use super::tree::{is_tree_robot, INPUTS_JSON, TRAJECTORY_CSV};
use super::verify::{checks_report, no_time_series, read, whole_step_report, RunFiles};

/// Whether `dir` holds a tree robot's run: the robot given is a robot tree file, or, without
/// one, the robot of `DIR/inputs.json` is (its `links` is an array). A folder whose
/// `inputs.json` cannot be read is not: the 7-link reader then reports why.
pub(super) fn is_tree_run(dir: &Path, robot: Option<&Path>) -> bool {
    if let Some(robot) = robot {
        return is_tree_robot(robot);
    }
    std::fs::read_to_string(dir.join(INPUTS_JSON))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            v.get("robot")?
                .get("links")
                .map(serde_json::Value::is_array)
        })
        .unwrap_or(false)
}

/// The inputs to check against: the robot file and the gait file given, else those of
/// `DIR/inputs.json` (a `--gait` is read for the robot used, given or saved).
fn inputs(dir: &Path, robot: Option<&Path>, gait: Option<&Path>) -> Result<TreeStepInputs> {
    if let (Some(robot), Some(gait)) = (robot, gait) {
        return Ok(TreeStepInputs::read(robot, gait)?);
    }
    let path = dir.join(INPUTS_JSON);
    let text = read(
        &path,
        "written by `stride solve`; or pass --robot and --gait",
    )?;
    let (_, saved): (RunId, TreeStepInputs) = read_stamped(&text, &path.display().to_string())?;
    let robot = match robot {
        Some(p) => Description::from_path(p)?,
        None => saved.robot,
    };
    let (gait, knots) = match gait {
        Some(p) => read_tree_gait(&Model::new(&robot)?, p)?,
        None => (saved.gait, saved.knots),
    };
    Ok(TreeStepInputs { robot, gait, knots })
}

/// The certificate and the forward simulation for people.
fn report(v: &Verification, sim: &TreeSimulation, tolerance: f64) -> String {
    let mut out = checks_report(v, (tolerance, "m (positions) or m g (forces)"));
    out.push_str("  forward simulation (open loop, torques linear in time):\n");
    for line in sim.summary().lines() {
        out.push_str(&format!("    {line}\n"));
    }
    out.push_str(&whole_step_report(v));
    out
}

/// `stride verify DIR` of a tree robot's run (module documentation): the same exits as the
/// 7-link biped's ([`super::verify_dir`]).
pub(super) fn verify_tree_dir(dir: &Path, robot: Option<&Path>, gait: Option<&Path>) -> Result<()> {
    let step = inputs(dir, robot, gait)?.step()?;
    let run = RunFiles::read(dir)?;
    if let Some(status) = run.without_step() {
        return no_time_series(status, &run.folder);
    }
    let path = dir.join(TRAJECTORY_CSV);
    let text = read(&path, "the time series written by `stride solve`")?;
    let rows = read_trajectory_csv(&step, &text, &path.display().to_string())?;
    let v = with_whole_step(
        tree_verify(&step, &rows),
        &rows,
        &run.summary,
        &run.manifest.export,
    );
    let sim = tree_simulate(&step, &rows, &TreeSimulateOptions::default())?;
    run.finish(&v, &report(&v, &sim, step.path().tolerance()), &sim)
}
