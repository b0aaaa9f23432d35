//! `stride verify`: the independent certificate of a solution folder.

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::Serialize;
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_sweep::simulate::SUBSTEPS;
use stride_sweep::verify::{self, Profile, SolvedInputs};
use stride_sweep::{simulate, Simulation, Verification};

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
pub(crate) fn check(
    robot: &Robot,
    gait: &Gait,
    profile: &Path,
) -> Result<(Verification, Simulation)> {
    let text = std::fs::read_to_string(profile)
        .with_context(|| format!("cannot read {}", profile.display()))?;
    let series = Profile::from_csv_str(&text).with_context(|| profile.display().to_string())?;
    let v = verify::verify(robot, gait, &series)?;
    let sim = simulate(robot, gait, &series, SUBSTEPS)?;
    Ok((v, sim))
}

/// The certificate for people: one line per kind with its threshold, then the simulation.
pub(crate) fn report(v: &Verification, sim: &Simulation) -> String {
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
