//! Steps the robustness suite (`tests/robustness.rs`, docs/robustness.md) once found the NI
//! solver failing on, each solved end to end and held to the exact check and to the
//! reachability solver extrapolated to a zero grid interval (`2 T(2N) - T(N)`, first order
//! in the interval).

#![allow(clippy::unwrap_used)]

use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_phase::{solve_reachability, Outcome, ReachOptions};
use stride_sweep::{solve_step, BipedField, SolveOptions, Step};

/// The reachability solver's step time, extrapolated from `n` and `2 n` intervals.
fn reachability_extrapolated(step: &Step, n: usize) -> f64 {
    let field = BipedField::new(step);
    let t = |intervals| {
        let opts = ReachOptions {
            intervals,
            ..ReachOptions::default()
        };
        match solve_reachability(&field, &opts).unwrap() {
            Outcome::Feasible(r) => r.step_time,
            Outcome::Infeasible(i) => panic!("reachability: no step at {intervals}: {i:?}"),
        }
    };
    2.0 * t(2 * n) - t(n)
}

/// Solves `step` and checks it against the exact check and the reachability solver.
fn solves_and_agrees(step: &Step, n: usize) {
    let sol = solve_step(step, &SolveOptions::default()).unwrap();
    assert_eq!(sol.summary.status, "ok", "{:?}", sol.summary.infeasible);
    let v = sol.summary.max_violation.unwrap();
    assert!(
        v.equations_of_motion <= 1e-6 && v.inequalities <= 1e-6,
        "{v:?}"
    );
    let t = sol.summary.step_time_s.unwrap();
    let reach = reachability_extrapolated(step, n);
    assert!(
        (t - reach).abs() <= 1e-3 * reach,
        "NI {t}, reachability {reach}"
    );
}

/// K2 of docs/robustness.md: Table II with shorter legs. The top vertex of the region
/// changes at a corner of the NFB (s = 0.535) where the edge below it is nearly horizontal,
/// so the backward branch from the corner hugs the NFB through a stiff stretch; integrated
/// on the grid alone it left the band at once and the switching curve had a gap.
#[test]
fn corner_with_a_nearly_horizontal_edge_below_it() {
    let robot = Robot::from_json_str(
        r#"{"name": "Table II, shin 0.25, thigh 0.33", "gravity": 9.81,
            "links": {"foot": {"length": 0.23, "mass": 3.3, "inertia": 0.01, "com": 0},
                      "shin": {"length": 0.25, "mass": 5.7, "inertia": 0.02, "com": 0.15},
                      "thigh": {"length": 0.33, "mass": 10, "inertia": 0.03, "com": 0.15},
                      "trunk": {"length": 0.5, "mass": 30, "inertia": 1.7, "com": 0.25}},
            "foot_geometry": {"heel": 0.1, "toe": 0.13, "height": 0.1},
            "torque_limits": {"ankle": 70, "knee": 100, "hip": 70}}"#,
        "K2 robot",
    )
    .unwrap();
    let gait =
        Gait::from_json_str(r#"{"step_length": 0.4, "s_c": 0.72, "mu": 0.5}"#, "K2 gait").unwrap();
    solves_and_agrees(&Step::new(robot, gait).unwrap(), 4000);
}
