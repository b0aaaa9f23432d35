//! Forward simulation of Example 1: the constrained dynamics integrated open loop with the
//! exported torques. The drift from the planned hip path is the response to the torques'
//! interpolation error, which is of second order in the sample spacing.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use stride_biped::simulate::SUBSTEPS;
use stride_biped::verify::EXPORT_REFINEMENT;
use stride_biped::{dense_trajectory, simulate, solve_step, Profile, SolveOptions, Step};
use stride_dynamics::Robot;
use stride_gait::Gait;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// Example 1 exported with 1, 2 and 4 samples per solver interval (spacing h, h/2, h/4).
fn example1_exports() -> (Robot, Gait, Vec<Profile>) {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let step = Step::new(robot.clone(), gait).unwrap();
    let sol = solve_step(&step, &SolveOptions::default()).unwrap();
    let exports = [1, 2, EXPORT_REFINEMENT]
        .iter()
        .map(|&r| Profile::from_trajectory(&dense_trajectory(&step, &sol, r).unwrap()))
        .collect();
    (robot, gait, exports)
}

fn hip_gap(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn the_hip_drift_is_the_second_order_response_to_the_torque_interpolation() {
    assert_eq!(EXPORT_REFINEMENT, 4, "the spacings below are h, h/2, h/4");
    let (robot, gait, exports) = example1_exports();
    let sims: Vec<_> = exports
        .iter()
        .map(|p| simulate(&robot, &gait, p, SUBSTEPS).unwrap())
        .collect();
    let drift: Vec<f64> = sims.iter().map(|s| s.hip_drift_end_m).collect();
    // Torques linear between samples h apart err by h^2/8 |tau''|: halving h divides the
    // drift by about 4 (at least 3).
    for k in 0..2 {
        assert!(drift[k + 1] * 3.0 <= drift[k], "{drift:?}");
    }
    // And the drift is nothing else: the Richardson estimate of the drift at spacing h from
    // the change of the simulated end point when h is halved, 4/3 |hip_h - hip_h/2|, agrees
    // with it to within a quarter (a modelling inconsistency or an integrator error would
    // not halve away).
    for k in 0..2 {
        let a = sims[k].samples.last().unwrap().hip;
        let b = sims[k + 1].samples.last().unwrap().hip;
        let estimate = 4.0 / 3.0 * hip_gap(a, b);
        assert!(
            (estimate - drift[k]).abs() <= 0.25 * drift[k],
            "{estimate} vs {drift:?}"
        );
    }
    // So the drift at any spacing follows from one: drift(h') = drift(h) (h'/h)^2. The
    // requirement on the plan: executed open loop with the solver's samples (h about
    // 1.6 ms) the step ends within 1 mm of it, with the export's (h/4) within 1 mm / 16,
    // rounded down to 10 µm.
    assert!(drift[0] < 1e-3, "{drift:?}");
    assert!(drift[2] < 1e-5, "{drift:?}");
}

#[test]
fn the_drift_grows_along_the_step_and_the_integrator_does_not_matter() {
    let (robot, gait, exports) = example1_exports();
    let coarse = &exports[0];
    let sim = simulate(&robot, &gait, coarse, 1).unwrap();
    let finer = simulate(&robot, &gait, coarse, 2).unwrap();
    // RK4 with 1 or 2 steps per sample interval: the same drift to 1e-3 of it.
    assert!(
        (sim.hip_drift_end_m - finer.hip_drift_end_m).abs() < 1e-3 * sim.hip_drift_end_m,
        "{} vs {}",
        sim.hip_drift_end_m,
        finer.hip_drift_end_m
    );
    // The open-loop error accumulates: the drift at each quarter of the step exceeds the
    // drift at the previous quarter.
    let end = sim.samples.last().unwrap().t;
    let at = |t: f64| {
        let s = sim.samples.iter().find(|s| s.t >= t).unwrap();
        hip_gap(s.hip, s.planned_hip)
    };
    let quarters: Vec<f64> = (1..=4).map(|k| at(end * k as f64 / 4.0)).collect();
    for w in quarters.windows(2) {
        assert!(w[1] > w[0], "{quarters:?}");
    }
    // The contacts hold to the integrator's accuracy, and heel strike is (nearly) without
    // impact: the front heel arrives with the drift's velocity only.
    assert!(sim.contact_drift_m < 1e-8, "{}", sim.contact_drift_m);
    assert!(
        sim.heel_strike_velocity_m_s < 1e-3,
        "{}",
        sim.heel_strike_velocity_m_s
    );
}

#[test]
fn the_simulated_contact_forces_keep_their_sign() {
    let (robot, gait, exports) = example1_exports();
    let sim = simulate(&robot, &gait, &exports[2], SUBSTEPS).unwrap();
    // The plan saturates a normal force (0) and the friction cone; the simulated forces
    // follow it within 1e-5 m g (0.007 N) at the export's spacing, never pulling on the
    // ground or slipping by more.
    let weight = robot.total_mass() * robot.gravity;
    assert!(sim.planned_min_normal_force_n > -1e-9 * weight);
    assert!(
        sim.min_normal_force_n > -1e-5 * weight,
        "{}",
        sim.min_normal_force_n
    );
    assert!(
        sim.friction_excess_n < 1e-5 * weight,
        "{}",
        sim.friction_excess_n
    );
}
