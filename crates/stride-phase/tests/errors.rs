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

/// The error of a field that cannot evaluate its region past `s = 0.5`.
#[derive(Debug, PartialEq, thiserror::Error)]
#[error("no model past s = 0.5 (asked at {0})")]
struct NoModel(f64);

/// A field's own error ends both solves and comes back as the source of
/// `SolveError::Field`, with the `s` where it happened (not an empty, infeasible region).
#[test]
fn a_field_error_is_passed_through() {
    use stride_phase::fields::{FnField, FnFieldError};
    use stride_phase::polygon::{SerialRows, Side};
    let field = FnField::new(|s: f64, _side: Side| {
        if s > 0.5 {
            return Err(NoModel(s));
        }
        Ok(SerialRows {
            c: vec![1.0, 0.0],
            d: vec![0.0, 1.0],
            e: vec![0.0, 0.0],
            lo: vec![-1.0, f64::NEG_INFINITY],
            hi: vec![1.0, 1.0],
        })
    });
    let check = |e: SolveError| match e {
        SolveError::Field { s, source } => {
            assert!(s > 0.5, "error at s = {s}");
            match source.downcast_ref::<FnFieldError<NoModel>>() {
                Some(FnFieldError::Sample(NoModel(at))) => assert_eq!(*at, s),
                other => panic!("source {other:?}"),
            }
        }
        other => panic!("not a field error: {other:?}"),
    };
    check(solve(&field, &NiOptions::default()).unwrap_err());
    check(solve_reachability(&field, &ReachOptions::default()).unwrap_err());
}
