//! Problems without a step: both solvers say so, the NI solver says where and which
//! constraints conflict.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{bisect, lower, upper, Field};
use stride_phase::{
    solve, solve_reachability, Boundary, Infeasible, InfeasibleReason, NiOptions, Outcome,
    ReachOptions,
};
use stride_polygon::{Side, Source};

fn ni(field: &Field, boundary: Boundary) -> Infeasible {
    let opts = NiOptions::default().with_boundary(boundary);
    let plane = solve(field, &opts).unwrap();
    // The NFB is exported for plotting even without a step: every number of it finite,
    // also next to an empty region.
    for p in &plane.nfb {
        let values = [p.s, p.b_max, p.b_min, p.a_star, p.f];
        assert!(values.iter().all(|v| v.is_finite()), "{p:?}");
    }
    match plane.outcome {
        Outcome::Infeasible(i) => i,
        other => panic!("not infeasible: {other:?}"),
    }
}

fn reach(field: &Field, boundary: Boundary) -> Infeasible {
    let opts = ReachOptions::default()
        .with_intervals(2000)
        .with_boundary(boundary);
    match solve_reachability(field, &opts).unwrap() {
        Outcome::Infeasible(i) => i,
        other => panic!("reachability not infeasible: {other:?}"),
    }
}

fn unit_force() -> Field {
    Field::new(&[]).a_max(0, |_| 1.0).a_min(0, |_| -1.0)
}

#[test]
fn speed_limit_closing_to_zero() {
    let field = unit_force().cap(1, |s| 0.5 - s);
    let inf = ni(&field, Boundary::Periodic);
    println!("{inf:?}");
    assert_eq!(inf.reason, InfeasibleReason::EmptyRegion);
    assert!((inf.s - 0.5).abs() < 1e-9, "{}", inf.s);
    assert_eq!(inf.upper, vec![upper(1)]);
    assert_eq!(inf.lower, vec![Source::NonNegativeSpeed]);
    let r = reach(&field, Boundary::Periodic);
    assert_eq!(r.reason, InfeasibleReason::EmptyRegion);
    assert!(r.s >= 0.5 && r.s < 0.5 + 1e-3);
}

#[test]
fn band_closing() {
    // s - 0.2 <= b <= 1.2 - s closes at s = 0.7.
    let field = unit_force().cap(1, |s| 1.2 - s).floor(2, |s| s - 0.2);
    let inf = ni(&field, Boundary::Periodic);
    assert_eq!(inf.reason, InfeasibleReason::EmptyRegion);
    assert!((inf.s - 0.7).abs() < 1e-9, "{}", inf.s);
    assert_eq!(inf.upper, vec![upper(1)]);
    assert_eq!(inf.lower, vec![lower(2)]);
    assert!((reach(&field, Boundary::Periodic).s - 0.7).abs() < 1e-3);
}

#[test]
fn disjoint_bands_at_a_breakpoint() {
    let s_c = 0.5;
    let field = Field::new(&[s_c])
        .a_max(0, |_| 1.0)
        .a_min(0, |_| -1.0)
        .row(upper(1), move |s, side| {
            common::before(s, side, s_c).then_some((0.0, 1.0, 1.0))
        })
        .row(lower(2), move |s, side| {
            (!common::before(s, side, s_c)).then_some((0.0, -1.0, -1.5))
        })
        .row(upper(3), |_, _| Some((0.0, 1.0, 3.0)));
    let bounds = stride_polygon::RegionBounds::DEFAULT;
    assert!(
        !stride_phase::RegionField::region(&field, s_c, Side::Before, bounds)
            .unwrap()
            .is_empty()
    );
    let inf = ni(&field, Boundary::Periodic);
    assert_eq!(inf.reason, InfeasibleReason::DisjointAtBreakpoint);
    assert_eq!(inf.s, s_c);
    assert_eq!(inf.upper, vec![upper(1)]);
    assert_eq!(inf.lower, vec![lower(2)]);
    assert!(matches!(
        reach(&field, Boundary::Periodic).reason,
        InfeasibleReason::EmptyRegion
    ));
}

#[test]
fn switching_curve_falls_to_rest() {
    // a_max = -0.5 + 10 (s - 0.5)^2 < 0 in the middle, b <= 0.25: the forward branch from the
    // end of the followable speed limit, s_b = 0.5 - sqrt(0.05), decelerates to rest.
    let field = Field::new(&[])
        .a_max(0, |s| -0.5 + 10.0 * (s - 0.5) * (s - 0.5))
        .a_min(1, |_| -2.0)
        .cap(2, |_| 0.25);
    let s_b = 0.5 - 0.05f64.sqrt();
    let cube = |s: f64| (s - 0.5).powi(3);
    let b = move |s: f64| 0.25 + 2.0 * (-0.5 * (s - s_b) + 10.0 / 3.0 * (cube(s) - cube(s_b)));
    let s_hit = bisect(&b, 0.5, 1.0 - s_b);
    let inf = ni(&field, Boundary::Periodic);
    println!("{inf:?}, expected s = {s_hit}");
    let InfeasibleReason::SwitchingCurveAtLowerBoundary { seed_s } = inf.reason else {
        panic!("{:?}", inf.reason)
    };
    assert!(
        (seed_s - s_b).abs() < 1e-8,
        "seed at {seed_s}, expected {s_b}"
    );
    assert!(
        (inf.s - s_hit).abs() < 1e-7,
        "hit at {}, expected {s_hit}",
        inf.s
    );
    assert_eq!(inf.upper, vec![upper(0)]);
    assert_eq!(inf.lower, vec![Source::NonNegativeSpeed]);
    for boundary in [Boundary::Periodic, Boundary::RestToRest] {
        reach(&field, boundary);
    }
}

#[test]
fn start_falls_into_the_band() {
    // From rest with |a| <= 1 the fastest start is b = 2 s; the band b >= 1.5 - 20 (s - 0.5)^2
    // rises above it at the root of 20 (s - 0.5)^2 + 2 s - 1.5.
    let field = unit_force()
        .cap(1, |_| 10.0)
        .floor(2, |s| 1.5 - 20.0 * (s - 0.5) * (s - 0.5));
    let s_hit = bisect(&|s| 20.0 * (s - 0.5) * (s - 0.5) + 2.0 * s - 1.5, 0.0, 0.5);
    let inf = ni(&field, Boundary::RestToRest);
    assert_eq!(inf.reason, InfeasibleReason::ProfileAtLowerBoundary);
    assert!((inf.s - s_hit).abs() < 1e-9, "{} vs {s_hit}", inf.s);
    assert_eq!(inf.upper, vec![upper(0)]);
    assert_eq!(inf.lower, vec![lower(2)]);
    reach(&field, Boundary::RestToRest);
    // A periodic step at the speed limit passes above the band.
    let plane = solve(&field, &NiOptions::default()).unwrap();
    let step = plane.outcome.feasible().unwrap();
    assert!((step.step_time - 1.0 / 10f64.sqrt()).abs() < 1e-12);
}

#[test]
fn rest_outside_the_band() {
    let field = unit_force().cap(1, |_| 2.0).floor(2, |_| 0.3);
    for boundary in [Boundary::FromRest, Boundary::ToRest, Boundary::RestToRest] {
        let inf = ni(&field, boundary);
        assert_eq!(inf.reason, InfeasibleReason::BoundaryNotAdmissible);
        assert_eq!(
            inf.s,
            if boundary == Boundary::ToRest {
                1.0
            } else {
                0.0
            }
        );
        assert_eq!(inf.lower, vec![lower(2)]);
        assert_eq!(
            reach(&field, boundary).reason,
            InfeasibleReason::BoundaryNotAdmissible
        );
    }
}

#[test]
fn cannot_start_from_rest() {
    // a_max(0, 0) = -0.1: at rest the only admissible motion is backwards.
    let field = Field::new(&[])
        .a_max(0, |s| -0.1 + s)
        .a_min(1, |_| -1.0)
        .cap(2, |_| 1.0);
    let inf = ni(&field, Boundary::FromRest);
    assert_eq!(inf.reason, InfeasibleReason::ProfileAtLowerBoundary);
    assert_eq!(inf.s, 0.0);
    assert_eq!(inf.upper, vec![upper(0)]);
    assert_eq!(inf.lower, vec![Source::NonNegativeSpeed]);
    reach(&field, Boundary::FromRest);
}

#[test]
fn no_periodic_speed_when_always_braking() {
    // a <= -0.1 everywhere: every trajectory ends slower than it starts.
    let field = Field::new(&[])
        .a_max(0, |_| -0.1)
        .a_min(0, |_| -1.0)
        .cap(1, |_| 2.0);
    let inf = ni(&field, Boundary::Periodic);
    assert_eq!(inf.reason, InfeasibleReason::NoPeriodicSpeed);
    assert_eq!(
        reach(&field, Boundary::Periodic).reason,
        InfeasibleReason::NoPeriodicSpeed
    );
    // A last step to rest exists: from the speed limit, braking all the way.
    let plane = solve(
        &field,
        &NiOptions::default().with_boundary(Boundary::ToRest),
    )
    .unwrap();
    let step = plane.outcome.feasible().unwrap();
    assert!((step.sdot_start - 2f64.sqrt()).abs() < 1e-12);
}
