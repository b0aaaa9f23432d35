//! Forward simulation of a tree robot's step (docs/verification.md, "Forward simulation of
//! any tree robot"): Example 1 through the tree description, open loop with the
//! trajectory's torques. The drift from the plan is the response to the torques' linear
//! interpolation, of second order in the sample spacing; a passive simulation conserves
//! energy; the drift is that of the 7-link biped's simulation of the same gait.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use nalgebra::DVector;
use stride_biped::simulate::SUBSTEPS;
use stride_biped::tree_trajectory::dense_points;
use stride_biped::{
    dense_trajectory, simulate, solve_step, solve_tree_step, tree_rows_of, tree_simulate,
    tree_trajectory, Profile, SolveOptions, Step, TreeSimulateOptions, TreeSimulation,
    TreeSolveOptions, TreeStep, TreeTrajectory,
};
use stride_biped::{StepError, TreeSample};
use stride_dynamics::{Data, Robot};
use stride_gait::tree_rows::contact_jacobian;
use stride_gait::{Contact, Gait};
use stride_phase::{solve, MinimumTimeProfile};

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

/// Example 1 through `table2_tree.json` and its knots, its solution (without the
/// cross-check, which `tests/tree_step.rs` runs) and the NI profile behind it.
fn example1() -> (TreeStep, TreeTrajectory, MinimumTimeProfile) {
    solved(
        "data/robots/table2_tree.json",
        "data/gaits/example1_knots.json",
    )
}

/// The step of `robot` on `gait`, solved as [`example1`].
fn solved(robot: &str, gait: &str) -> (TreeStep, TreeTrajectory, MinimumTimeProfile) {
    let step = TreeStep::read(&root().join(robot), &root().join(gait)).unwrap();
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

/// The trajectory of `profile` refined `r` times per solver interval (the export's points).
fn refined(step: &TreeStep, profile: &MinimumTimeProfile, r: usize) -> TreeTrajectory {
    tree_trajectory(step, &dense_points(step, profile, r).unwrap()).unwrap()
}

/// The forward simulation of `trajectory` with the default options.
fn simulated(step: &TreeStep, trajectory: &TreeTrajectory) -> TreeSimulation {
    tree_simulate(
        step,
        &tree_rows_of(trajectory),
        &TreeSimulateOptions::default(),
    )
    .unwrap()
}

#[test]
fn the_base_drift_is_the_second_order_response_to_the_torque_interpolation() {
    let (step, solved, profile) = example1();
    // Refinement 1 is the solver's own trajectory.
    let coarse = refined(&step, &profile, 1);
    assert_eq!(coarse, solved);
    let sims: Vec<TreeSimulation> = [1, 2, 4]
        .iter()
        .map(|&r| {
            let trajectory = refined(&step, &profile, r);
            let (eom, bounds) = trajectory.max_violation();
            assert!(
                eom < 1e-9 && bounds < 1e-6,
                "refinement {r}: {eom:e} {bounds:e}"
            );
            simulated(&step, &trajectory)
        })
        .collect();
    for s in &sims {
        println!("{} samples\n{}", s.samples.len(), s.summary());
    }
    let drift: Vec<f64> = sims.iter().map(|s| s.base_drift_end_m).collect();
    let angles: Vec<f64> = sims.iter().map(|s| s.angle_drift_rad).collect();
    let forces: Vec<Vec<f64>> = sims.iter().map(|s| s.force_gap_n.clone()).collect();
    println!("base drift {drift:?} m, angles {angles:?} rad, forces {forces:?} N");
    // Torques linear between samples h apart err by h^2/8 |tau''|: halving h divides the
    // drift by about 4 (at least 3).
    for k in 0..2 {
        assert!(drift[k + 1] * 3.0 <= drift[k], "{drift:?}");
        assert!(angles[k + 1] * 3.0 <= angles[k], "{angles:?}");
        // The single support's forces follow the plan ever closer; the double support's
        // keep a gap that is the knot path's (the next test).
        assert!(forces[k + 1][0] * 3.0 <= forces[k][0], "{forces:?}");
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

/// `J qdd + Jdot qd` of the contacts of `sample`'s phase at its planned state: zero for a
/// path that keeps its contacts exactly; a knot path keeps them to its spline's accuracy.
fn contact_acceleration(step: &TreeStep, data: &mut Data, sample: &TreeSample) -> DVector<f64> {
    let model = step.model();
    let contacts = &step.path().phases()[sample.phase].contacts;
    model.dynamics(data, sample.q.as_slice(), sample.qd.as_slice());
    let j = contact_jacobian(model, data, contacts);
    let mut out = &j * &sample.qdd;
    let mut row = 0;
    for c in contacts {
        let rows = match *c {
            Contact::Point { point } => vec![(point, 0), (point, 1)],
            Contact::Line { first, second } => vec![(first, 1), (second, 1), (first, 0)],
        };
        for (point, axis) in rows {
            out[row] += model.contact_jdot_qd(data, point, sample.qd.as_slice())[axis];
            row += 1;
        }
    }
    out
}

/// The simulated contact forces differ from the planned ones by what the knot path's
/// inexact contacts imply, and by nothing that shrinks with the sampling: with `tau` and
/// the state fixed, forcing `J qdd + Jdot qd = 0` instead of the plan's `eps` changes the
/// forces by `dF = -(J M^-1 J^T)^-1 eps` (from `M dqdd = J^T dF`, `J dqdd = -eps`).
#[test]
fn the_force_gap_is_the_knot_paths_contact_acceleration() {
    let (step, _, profile) = example1();
    let trajectory = refined(&step, &profile, 4);
    let sim = simulated(&step, &trajectory);
    let model = step.model();
    let mut data = Data::new(model);
    let mut eps_max = vec![0.0_f64; step.path().phases().len()];
    let mut worst_mismatch = 0.0_f64;
    for (plan, got) in trajectory.samples.iter().zip(&sim.samples) {
        let eps = contact_acceleration(&step, &mut data, plan);
        eps_max[plan.phase] = eps_max[plan.phase].max(eps.amax());
        let contacts = &step.path().phases()[plan.phase].contacts;
        let m = data.mass_matrix().clone();
        let j = contact_jacobian(model, &data, contacts);
        let minv_jt = m.lu().solve(&j.transpose()).unwrap();
        let df = -(&j * minv_jt).lu().solve(&eps).unwrap();
        // The predicted gap of each point contact (forces [F_x, F_z] per point).
        let mut row = 0;
        for c in contacts {
            if let Contact::Point { point } = *c {
                let predicted = df[row].hypot(df[row + 1]);
                let (f, p) = (got.contact_forces[point], plan.contact_forces[point]);
                let gap = (f[0] - p[0]).hypot(f[1] - p[1]);
                worst_mismatch = worst_mismatch.max((gap - predicted).abs());
            }
            row += c.force_count();
        }
    }
    println!(
        "contact acceleration of the plan per phase {eps_max:?} m/s^2, simulated force gap \
         {:?} N, unexplained {worst_mismatch:.3e} N",
        sim.force_gap_n
    );
    // The double support's gap (about 0.4 N, 5e-4 m g) is the path's: the prediction from
    // the plan's states explains it to within a twentieth.
    let dsp_gap = sim.force_gap_n[1];
    assert!(dsp_gap > 0.0);
    assert!(
        worst_mismatch < 0.05 * dsp_gap,
        "{worst_mismatch} vs {dsp_gap}"
    );
}

/// Kinetic energy `qd^T M qd / 2` and total energy (plus `g sum_k m_k z_k` over the centres
/// of mass of the links) at `(q, qd)`; the kinetic part checked against the links' spatial
/// velocities.
fn energy(step: &TreeStep, data: &mut Data, q: &DVector<f64>, qd: &DVector<f64>) -> (f64, f64) {
    let model = step.model();
    let m = model.mass_matrix(data, q.as_slice()).clone();
    let potential: f64 = (0..model.link_count())
        .map(|k| model.gravity() * model.link_mass(k) * model.link_com(data, k).y)
        .sum();
    let kinetic = 0.5 * qd.dot(&(&m * qd));
    let spatial = model.kinetic_energy(data, q.as_slice(), qd.as_slice());
    assert!(
        (kinetic - spatial).abs() <= 1e-12 * (1.0 + kinetic),
        "{kinetic} vs {spatial}"
    );
    (kinetic, kinetic + potential)
}

/// Without torques the robot, its stance foot held flat on the ground (the contacts do no
/// work), falls from the plan's first state (the trunk turns by 2 rad in 0.5 s, the
/// kinetic energy grows from 18 J to 309 J) conserving its energy to the accuracy of RK4:
/// an error that shrinks like `dt^4`, as does the drift of the pinned foot.
#[test]
fn a_passive_simulation_conserves_energy() {
    let (step, solved, _) = example1();
    let first = &solved.samples[0];
    assert_eq!(first.phase, 0);
    let duration = 0.5;
    let (errors, drifts): (Vec<f64>, Vec<f64>) = [250, 500]
        .iter()
        .map(|&n| {
            let samples = (0..=n)
                .map(|k| TreeSample {
                    t: duration * k as f64 / n as f64,
                    tau: vec![0.0; first.tau.len()],
                    ..first.clone()
                })
                .collect();
            let passive = TreeTrajectory { samples };
            let options = TreeSimulateOptions { substeps: 1 };
            let sim = tree_simulate(&step, &tree_rows_of(&passive), &options).unwrap();
            let mut data = Data::new(step.model());
            let (kinetic, e): (Vec<f64>, Vec<f64>) = sim
                .samples
                .iter()
                .map(|p| energy(&step, &mut data, &p.q, &p.qd))
                .unzip();
            let moved = sim.samples.last().unwrap().q[3] - first.q[3];
            println!(
                "{n} steps: trunk turned {moved:.3} rad, kinetic energy {:.3} -> {:.3} J",
                kinetic[0], kinetic[n]
            );
            let error = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
            (error, sim.contact_drift_m)
        })
        .unzip();
    // Relative to the weight times the leg length (m g l, about 700 J m / m).
    let scale = step.model().total_mass() * step.model().gravity() * 0.6;
    println!(
        "largest energy error {errors:?} J (m g l = {scale:.1} J), contact drift {drifts:?} m \
         at dt = 2 ms, 1 ms"
    );
    assert!(errors[1] < 1e-6 * scale, "{errors:?}");
    assert!(drifts[1] < 1e-7, "{drifts:?}");
    // Halving dt divides both by about 16 (at least 12).
    assert!(errors[1] * 12.0 < errors[0], "{errors:?}");
    assert!(drifts[1] * 12.0 < drifts[0], "{drifts:?}");
}

/// The tree pipeline's drift and the 7-link biped's on the same gait (Example 1: the
/// Table I pattern, and its knot file through the tree description) at the solver's
/// sampling and twice and four times finer. Both are open loop on slightly different
/// paths and timings (the knot spline against the pattern; times by the trapezoid rule
/// against along the solver's interpolant; the exact initial velocity against a numerical
/// derivative), so only the order of magnitude and the convergence are shared: measured,
/// the 7-link drift is 2.1 to 2.6 times the tree's.
#[test]
fn the_drift_is_that_of_the_seven_link_simulation() {
    let (step, _, profile) = example1();
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let hand = Step::new(robot.clone(), gait).unwrap();
    let sol = solve_step(&hand, &SolveOptions::default()).unwrap();
    for r in [1, 2, 4] {
        let tree = simulated(&step, &refined(&step, &profile, r));
        let export = Profile::from_trajectory(&dense_trajectory(&hand, &sol, r).unwrap());
        let seven = simulate(&robot, &gait, &export, SUBSTEPS).unwrap();
        let ratio = seven.hip_drift_max_m / tree.base_drift_m;
        println!(
            "refinement {r}: tree {:.3e} m, 7-link {:.3e} m, ratio {ratio:.2}",
            tree.base_drift_m, seven.hip_drift_max_m
        );
        assert!((1.0 / 4.0..4.0).contains(&ratio), "{ratio}");
    }
}

/// What the simulation cannot run is an error that names it, not a panic.
#[test]
fn a_trajectory_that_does_not_fit_is_rejected() {
    let (step, solved, _) = example1();
    let options = TreeSimulateOptions::default();
    let zero = TreeSimulateOptions { substeps: 0 };
    let short = TreeTrajectory {
        samples: solved.samples[..1].to_vec(),
    };
    let mut wrong = solved.clone();
    wrong.samples[3].tau.pop();
    let mut reversed = solved.clone();
    reversed.samples[3].t = -1.0;
    let mut nan = solved.clone();
    nan.samples[3].qd[0] = f64::NAN;
    for (trajectory, options, what) in [
        (&solved, &zero, "substeps"),
        (&short, &options, "2 are needed"),
        (&wrong, &options, "does not belong"),
        (&reversed, &options, "decrease"),
        (&nan, &options, "not finite"),
    ] {
        let e = tree_simulate(&step, &tree_rows_of(trajectory), options).unwrap_err();
        assert!(matches!(e, StepError::Option { .. }), "{e}");
        assert!(e.to_string().contains(what), "{e}");
    }
}

/// RABBIT (point feet, underactuated single support, touchdown of the swing foot at the
/// start of double support): the drift of the open-loop simulation shrinks at second order
/// with the sampling too, and the swing foot lands with the drift's velocity only.
#[test]
fn rabbit_drift_is_second_order_too() {
    let (step, _, profile) = solved("data/robots/rabbit.json", "data/gaits/rabbit_knots.json");
    let drift: Vec<f64> = [1, 2, 4]
        .iter()
        .map(|&r| {
            let sim = simulated(&step, &refined(&step, &profile, r));
            println!("RABBIT refinement {r}: {}", sim.summary());
            assert!(sim.contact_drift_m < 1e-8, "{}", sim.contact_drift_m);
            sim.base_drift_end_m
        })
        .collect();
    println!("RABBIT base drift {drift:?} m");
    for k in 0..2 {
        assert!(drift[k + 1] * 3.0 <= drift[k], "{drift:?}");
    }
}
