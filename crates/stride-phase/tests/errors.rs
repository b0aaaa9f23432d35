//! Bad input is an error, not an infeasible step.
#![allow(clippy::unwrap_used)]

mod common;

use common::Field;
use stride_phase::{solve, solve_reachability, NiOptions, ReachOptions, SolveError};

fn box_field(breakpoints: &[f64]) -> Field {
    Field::new(breakpoints)
        .a_max(0, |_| 1.0)
        .a_min(0, |_| -1.0)
        .cap(1, |_| 1.0)
}

#[test]
fn invalid_options() {
    let field = box_field(&[]);
    for (opts, name) in [
        (NiOptions::default().with_step(0.0), "step"),
        (NiOptions::default().with_step(f64::NAN), "step"),
        (
            NiOptions::default().with_derivative_step(1e-3),
            "derivative_step",
        ),
        (NiOptions::default().with_s_tolerance(0.0), "s_tolerance"),
        (NiOptions::default().with_b_tolerance(-1.0), "b_tolerance"),
    ] {
        match solve(&field, &opts) {
            Err(SolveError::InvalidOption { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let r = solve_reachability(&field, &ReachOptions::default().with_intervals(1));
    assert!(matches!(
        r,
        Err(SolveError::InvalidOption {
            name: "intervals",
            ..
        })
    ));
}

#[test]
fn invalid_breakpoints() {
    for bp in [
        vec![0.0],
        vec![1.0],
        vec![0.6, 0.4],
        vec![0.5, 0.5],
        vec![f64::NAN],
    ] {
        let field = box_field(&bp);
        assert!(matches!(
            solve(&field, &NiOptions::default()),
            Err(SolveError::InvalidBreakpoints(_))
        ));
        assert!(matches!(
            solve_reachability(&field, &ReachOptions::default()),
            Err(SolveError::InvalidBreakpoints(_))
        ));
    }
    // Valid breakpoints that change nothing leave the answer unchanged: 1 / sqrt(cap).
    let field = box_field(&[0.25, 0.5]);
    let plane = solve(&field, &NiOptions::default()).unwrap();
    assert!((plane.outcome.feasible().unwrap().step_time - 1.0).abs() < 1e-12);
}
