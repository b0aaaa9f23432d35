//! The sweep driver on the paper's robot: points marked with their reasons, and results
//! independent of the thread count.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use stride_biped::{solve_step, SolveOptions, Status, Step};
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_polygon::{Direction, Method, RegionBounds};
use stride_sweep::{solve_point, sweep, GridPoint, PointStatus, SweepInputs, SweepSolver};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn a_step_too_long_for_the_knee_is_infeasible_with_a_reason() {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let inputs = SweepInputs::new(robot, &gait, SweepSolver::default());
    let at = |step_length: f64| GridPoint {
        step_length,
        s_c: 0.8,
        mu: 0.2,
    };
    let p = solve_point(&inputs, at(0.5));
    assert_eq!(p.status, PointStatus::Infeasible);
    let reason = p.reason.unwrap();
    assert!(reason.contains("stance knee torque"), "{reason}");
    let far = solve_point(&inputs, at(1.3));
    assert_eq!(far.status, PointStatus::OutOfReach, "{:?}", far.reason);
}

#[test]
fn sweep_results_do_not_depend_on_the_thread_count() {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let points = [
        (0.30, 0.8, 0.2),
        (0.40, 0.8, 0.2),
        (0.5, 0.8, 0.2),
        (0.45, 0.7, 0.3),
    ]
    .map(|(step_length, s_c, mu)| GridPoint {
        step_length,
        s_c,
        mu,
    });
    let inputs = SweepInputs::new(robot, &gait, SweepSolver::default());
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| sweep(&inputs, &points, &|_| {}))
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    assert_eq!(one.len(), points.len());
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&two).unwrap()
    );
}

/// Example 1 inside bounds below its own speeds (`sdot^2 <= 4`, where its periodic speed is
/// `sdot^2 = 4.27`): the profile rides the top of the box, so the step is unbounded, with no
/// step time, for a solve and for a point of a sweep.
#[test]
fn bounds_below_the_step_make_it_unbounded() {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let step = Step::new(robot.clone(), gait).unwrap();
    let mut options = SolveOptions::default();
    options.ni.bounds = RegionBounds::new(1.0e3, 4.0).unwrap();
    let sol = solve_step(&step, &options).unwrap();
    assert_eq!(sol.summary.status, Status::Unbounded);
    let u = sol.summary.unbounded.unwrap();
    assert_eq!(u.direction, Direction::SpeedAbove);
    assert!(u.message.contains("sdot^2 <= 4e0"), "{}", u.message);
    assert!(sol.summary.step_time_s.is_none() && sol.trajectory.samples.is_empty());
    let point = GridPoint {
        step_length: gait.step_length,
        s_c: gait.s_c,
        mu: gait.mu,
    };
    let solver = SweepSolver {
        ni: options.ni,
        method: Method::Exact,
    };
    let p = solve_point(&SweepInputs::new(robot, &gait, solver), point);
    assert_eq!(p.status, PointStatus::Unbounded);
    assert!(p.reason.unwrap().contains("no constraint limits the step"));
    assert!(p.step_time_s.is_none());
}
