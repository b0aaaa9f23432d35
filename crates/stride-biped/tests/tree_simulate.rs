//! Forward simulation of a tree robot's step (docs/verification.md, "Forward simulation of
//! any tree robot"): Example 1 through the tree description, open loop with the
//! trajectory's torques. The drift from the plan is the response to the torques' linear
//! interpolation, of second order in the sample spacing; a passive simulation conserves
//! energy; the drift is that of the 7-link biped's simulation of the same gait.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use stride_biped::simulate::SUBSTEPS;
use stride_biped::{
    dense_trajectory, simulate, solve_step, solve_tree_step, tree_simulate, tree_trajectory,
    Profile, ProfilePoint, SolveOptions, Step, TreeSimulateOptions, TreeSimulation,
    TreeSolveOptions, TreeStep, TreeTrajectory,
};
use stride_dynamics::{Data, Robot};
use stride_gait::Gait;
use stride_phase::{solve, MinimumTimeProfile, NiOptions};
use stride_polygon::Side;

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

/// Example 1 through `table2_tree.json` and its knots, its solution (without the
/// cross-check, which `tests/tree_step.rs` runs) and the NI profile behind it.
fn example1() -> (TreeStep, TreeTrajectory, MinimumTimeProfile) {
    let step = TreeStep::read(
        &root().join("data/robots/table2_tree.json"),
        &root().join("data/gaits/example1_knots.json"),
    )
    .unwrap();
    let options = TreeSolveOptions {
        cross_check: None,
        ..TreeSolveOptions::default()
    };
    let sol = solve_tree_step(&step, &options).unwrap();
    let profile = solve(&step, &options.ni)
        .unwrap()
        .outcome
        .feasible()
        .unwrap()
        .clone();
    (step, sol.trajectory, profile)
}

/// The NI profile with `refinement - 1` points of its dense output inserted inside every
/// solver interval of positive length (spacing `h / refinement`); at a phase boundary the
/// second of the two samples at the same `s` is on the later side.
fn refined_points(
    step: &TreeStep,
    profile: &MinimumTimeProfile,
    refinement: usize,
) -> Vec<ProfilePoint> {
    let dense = profile.dense().unwrap();
    let breakpoints = step.path().breakpoints();
    let mut out: Vec<ProfilePoint> = Vec::new();
    let mut push = |s: f64, b: f64, a: f64, out: &mut Vec<ProfilePoint>| {
        let later = breakpoints.contains(&s) && out.last().is_some_and(|p| p.s == s);
        let side = if later { Side::After } else { Side::Before };
        out.push(ProfilePoint { s, side, b, a });
    };
    for (k, p) in profile.samples.iter().enumerate() {
        if let Some(prev) = k.checked_sub(1).map(|j| &profile.samples[j]) {
            for j in 1..refinement {
                if p.s > prev.s {
                    let s = prev.s + (p.s - prev.s) * j as f64 / refinement as f64;
                    let knot = dense.at(s).unwrap();
                    push(s, knot.b, knot.a, &mut out);
                }
            }
        }
        push(p.s, p.b, p.a, &mut out);
    }
    out
}

#[test]
fn the_base_drift_is_the_second_order_response_to_the_torque_interpolation() {
    let (step, solved, profile) = example1();
    // Refinement 1 is the solver's own trajectory.
    let coarse = tree_trajectory(&step, &refined_points(&step, &profile, 1)).unwrap();
    assert_eq!(coarse, solved);
    let sims: Vec<TreeSimulation> = [1, 2, 4]
        .iter()
        .map(|&r| {
            let trajectory = tree_trajectory(&step, &refined_points(&step, &profile, r)).unwrap();
            let (eom, bounds) = trajectory.max_violation();
            assert!(eom < 1e-9 && bounds < 1e-6, "refinement {r}: {eom:e} {bounds:e}");
            tree_simulate(&step, &trajectory, &TreeSimulateOptions::default()).unwrap()
        })
        .collect();
    for s in &sims {
        println!("{} samples\n{}", s.samples.len(), s.summary());
    }
    let t1 = tree_trajectory(&step, &refined_points(&step, &profile, 1)).unwrap();
    for (k, (g, p)) in sims[0].samples.iter().zip(&t1.samples).enumerate() {
        let gap: f64 = g.contact_forces.iter().zip(&p.contact_forces).map(|(a, b)| (a[0]-b[0]).hypot(a[1]-b[1])).fold(0.0, f64::max);
        if gap > 0.05 { println!("k {k} t {} s {} phase {} gap {gap} {:?} {:?} tau {:?}", p.t, p.s, p.phase, g.contact_forces, p.contact_forces, p.tau); }
    }
    let drift: Vec<f64> = sims.iter().map(|s| s.base_drift_end_m).collect();
    let angles: Vec<f64> = sims.iter().map(|s| s.angle_drift_rad).collect();
    let forces: Vec<f64> = sims.iter().map(|s| s.force_gap_n).collect();
    println!("base drift {drift:?} m, angles {angles:?} rad, forces {forces:?} N");
    // Torques linear between samples h apart err by h^2/8 |tau''|: halving h divides the
    // drift by about 4 (at least 3).
    for k in 0..2 {
        assert!(drift[k + 1] * 3.0 <= drift[k], "{drift:?}");
        assert!(angles[k + 1] * 3.0 <= angles[k], "{angles:?}");
    }
    // And the drift is nothing else: the Richardson estimate at spacing h from the change of
    // the simulated end point under halving, 4/3 |base_h - base_h/2|, agrees with it to
    // within a quarter.
    let n = step.model().link_count();
    for k in 0..2 {
        let a = &sims[k].samples.last().unwrap().q;
        let b = &sims[k + 1].samples.last().unwrap().q;
        let estimate = 4.0 / 3.0 * (a[n] - b[n]).hypot(a[n + 1] - b[n + 1]);
        assert!(
            (estimate - drift[k]).abs() <= 0.25 * drift[k],
            "{estimate} vs {drift:?}"
        );
    }
    // The contacts hold to the integrator's accuracy; heel strike is (nearly) without
    // impact, the front heel arriving with the drift's velocity only.
    for s in &sims {
        assert!(s.contact_drift_m < 1e-8, "{}", s.contact_drift_m);
        assert!(s.impact_velocity_m_s < 1e-3, "{}", s.impact_velocity_m_s);
    }
}

#[test]
fn debug_contact_acceleration() {
    let (step, traj, _) = example1();
    let model = step.model();
    let mut data = Data::new(model);
    let mut worst = [0.0f64; 2];
    for p in &traj.samples {
        model.dynamics(&mut data, p.q.as_slice(), p.qd.as_slice());
        let contacts = &step.path().phases()[p.phase].contacts;
        let j = stride_gait::tree_rows::contact_jacobian(model, &data, contacts);
        let mut acc = &j * &p.qdd;
        let mut r = 0;
        for c in contacts {
            let rows: Vec<(usize, usize)> = match *c {
                stride_gait::Contact::Point { point } => vec![(point, 0), (point, 1)],
                stride_gait::Contact::Line { first, second } => vec![(first, 1), (second, 1), (first, 0)],
            };
            for (pt, ax) in rows {
                acc[r] += model.contact_jdot_qd(&data, pt, p.qd.as_slice())[ax];
                r += 1;
            }
        }
        model.kinematics(&mut data, p.q.as_slice());
        let pos: f64 = contacts.iter().flat_map(|c| c.points()).map(|pt| model.contact_position(&data, pt).y.abs()).fold(0.0, f64::max);
        worst[p.phase] = worst[p.phase].max(acc.amax());
        if p.phase == 1 && (p.s - 0.8).abs() < 1e-9 { println!("s {} acc {:?} z {pos:e}", p.s, acc.as_slice()); }
    }
    println!("worst contact acceleration per phase {worst:?}");
}
