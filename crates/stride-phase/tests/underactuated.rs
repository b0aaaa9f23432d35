//! Both solvers on regions of zero width: the single support of a robot with point feet and
//! no ankle torque, where one equality row `c a + d b + e = 0` makes the admissible set a
//! segment, `a_min(b) = a_max(b)`, and the motion follows the zero dynamics
//! `db/ds = 2 a(s, b)` from its entry speed. The references integrate the zero dynamics
//! independently (RK4 on `b` and the time) or are closed forms of its linear ODE.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{bisect, rel};
use stride_phase::fields::SerialRowsField;
use stride_phase::prelude::*;
use stride_phase::InfeasibleReason;

/// A coefficient as a function of `s`.
type Coefficient = dyn Fn(f64) -> f64 + Sync;

/// A segment `a + k(s) b - g(s) = 0` (row 0, lower and upper bound 0) under the speed limit
/// `b <= cap` (row 1).
fn segment(k: f64, g: f64, cap: f64) -> SerialRows {
    SerialRows {
        c: vec![1.0, 0.0],
        d: vec![k, 1.0],
        e: vec![-g, 0.0],
        lo: vec![0.0, f64::NEG_INFINITY],
        hi: vec![0.0, cap],
    }
}

/// `|a| <= a_max` under the speed limit `b <= cap`: a double support with room to move.
fn polygon(a_max: f64, cap: f64) -> SerialRows {
    SerialRows {
        c: vec![1.0, 0.0],
        d: vec![0.0, 1.0],
        e: vec![0.0, 0.0],
        lo: vec![-a_max, f64::NEG_INFINITY],
        hi: vec![a_max, cap],
    }
}

/// `b(s1)` and `integral ds / sqrt(b)` of the zero dynamics `b' = 2 (g - k(s) b)` from
/// `b(s0) = b0`, by classical RK4 on `(b, t)` in 20 000 steps (`b` must stay positive).
fn zero_dynamics(k: &dyn Fn(f64) -> f64, g: f64, b0: f64, (s0, s1): (f64, f64)) -> (f64, f64) {
    let n = 20_000;
    let f = |s: f64, b: f64| [2.0 * (g - k(s) * b), 1.0 / b.sqrt()];
    let h = (s1 - s0) / n as f64;
    let (mut b, mut t) = (b0, 0.0);
    for i in 0..n {
        let s = s0 + i as f64 * h;
        let k1 = f(s, b);
        let k2 = f(s + 0.5 * h, b + 0.5 * h * k1[0]);
        let k3 = f(s + 0.5 * h, b + 0.5 * h * k2[0]);
        let k4 = f(s + h, b + h * k3[0]);
        let step = |j: usize| h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        (b, t) = (b + step(0), t + step(1));
        assert!(b > 0.0, "the reference fell to b = {b} at s = {s}");
    }
    (b, t)
}

fn ni_step(field: &impl RegionField, opts: &NiOptions) -> MinimumTimeProfile {
    let plane = solve(field, opts).unwrap();
    match plane.outcome.feasible() {
        Some(step) => step.clone(),
        None => panic!("NI: {:?}", plane.outcome),
    }
}

fn reach_step(field: &impl RegionField, boundary: Boundary) -> ReachabilityProfile {
    let opts = ReachOptions::default()
        .with_intervals(4000)
        .with_boundary(boundary);
    match solve_reachability(field, &opts).unwrap() {
        Outcome::Feasible(step) => step,
        other => panic!("reachability: {other:?}"),
    }
}

/// The reason of an infeasible outcome of both solvers (a feasible one fails the test).
fn reasons(field: &impl RegionField, boundary: Boundary) -> (InfeasibleReason, InfeasibleReason) {
    let plane = solve(field, &NiOptions::default().with_boundary(boundary)).unwrap();
    let ni = match plane.outcome {
        Outcome::Infeasible(inf) => inf.reason,
        other => panic!("NI, {boundary:?}: {other:?}"),
    };
    let opts = ReachOptions::default()
        .with_intervals(2000)
        .with_boundary(boundary);
    let reach = match solve_reachability(field, &opts).unwrap() {
        Outcome::Infeasible(inf) => inf.reason,
        other => panic!("reachability, {boundary:?}: {other:?}"),
    };
    (ni, reach)
}

/// Single support `a + (0.5 + 0.1 s) b - 1 = 0` for `s < 0.7`, then double support
/// `|a| <= 1`, `b <= 4` throughout, periodic. The zero dynamics is forced from the entry
/// speed `b0` to `b_ss(0.7; b0)`, which the double support must bring back to `b0`: at most
/// `+0.6` with `a = 1` over its length `0.3`. `b_ss(0.7; b0) + 0.6 - b0` decreases in `b0`
/// (the zero dynamics contracts), so the fastest step has the largest `b0` where it is zero
/// (bisection), the double support at `a = 1` all along, `T = t_ss + sqrt(b0) - sqrt(b1)`.
#[test]
fn single_support_segment_then_double_support_periodic() {
    let field = SerialRowsField::new(|s: f64, side: Side| {
        if s < 0.7 || (s == 0.7 && side == Side::Before) {
            segment(0.5 + 0.1 * s, 1.0, 4.0)
        } else {
            polygon(1.0, 4.0)
        }
    })
    .with_breakpoints(vec![0.7]);
    let k = |s: f64| 0.5 + 0.1 * s;
    let ss = |b0: f64| zero_dynamics(&k, 1.0, b0, (0.0, 0.7));
    let b0 = bisect(&|b0| ss(b0).0 + 0.6 - b0, 1.0, 4.0);
    let (b1, t_ss) = ss(b0);
    assert!(b1 < b0 && b0 < 4.0, "{b1} {b0}");
    let exact = t_ss + (b0.sqrt() - b1.sqrt());

    let ni = ni_step(&field, &NiOptions::default());
    let reach = reach_step(&field, Boundary::Periodic);
    let (e_ni, e_reach) = (rel(ni.step_time, exact), rel(reach.step_time, exact));
    println!("T = {exact:.13} (b0 = {b0:.13}): NI {e_ni:.1e}, reachability {e_reach:.1e}");
    assert!(e_ni < 1e-8, "NI {} against {exact}", ni.step_time);
    assert!(
        e_reach < 1e-6,
        "reachability {} against {exact}",
        reach.step_time
    );
    assert!(rel(ni.sdot_start, b0.sqrt()) < 1e-8, "{}", ni.sdot_start);
    assert!(rel(ni.sdot_end, b0.sqrt()) < 1e-8, "{}", ni.sdot_end);
}

/// The whole path one segment `a + k b - g = 0` (`b <= 4`) from rest: the linear zero
/// dynamics `b' = 2 (g - k b)` gives `b(s) = (g / k)(1 - exp(-2 k s))` and
/// `T = integral ds / sqrt(b) = arccosh(exp(k)) / sqrt(g k)`
/// (`d/ds arccosh(exp(k s)) = k / sqrt(1 - exp(-2 k s))`). NI at half the default step: its
/// step-time quadrature next to rest is of order 1.5 in the step where the acceleration
/// varies there ($8.9 \times 10^{-9}$ at the default step).
#[test]
fn segment_from_rest_closed_form() {
    let (k, g) = (0.5f64, 1.0f64);
    let field = SerialRowsField::new(move |_s: f64, _side: Side| segment(k, g, 4.0));
    let exact = k.exp().acosh() / (g * k).sqrt();
    let end = (g / k * (1.0 - (-2.0 * k).exp())).sqrt();
    let opts = NiOptions::default()
        .with_boundary(Boundary::FromRest)
        .with_step(0.001);
    let ni = ni_step(&field, &opts);
    let reach = reach_step(&field, Boundary::FromRest);
    let (e_ni, e_reach) = (rel(ni.step_time, exact), rel(reach.step_time, exact));
    println!("T = {exact:.13}: NI {e_ni:.1e}, reachability {e_reach:.1e}");
    assert!(e_ni < 1e-8, "NI {} against {exact}", ni.step_time);
    assert!(
        e_reach < 1e-6,
        "reachability {} against {exact}",
        reach.step_time
    );
    assert!(
        rel(ni.sdot_end, end) < 1e-10,
        "{} against {end}",
        ni.sdot_end
    );
    assert!(
        rel(reach.sdot_end, end) < 1e-6,
        "{} against {end}",
        reach.sdot_end
    );
}

/// The periodic speed of one segment over the whole path: the end speed is a function
/// `F(b0)` of the start speed (affine, the zero dynamics being linear), so the feasible pairs
/// of end speeds are a line and the periodic speed the one fixed point `b0 = F(b0)`, with no
/// interior. `F(b0) = F(0.5) + (F(1.5) - F(0.5)) (b0 - 0.5)` from two RK4 runs.
fn periodic_reference(k: &dyn Fn(f64) -> f64, g: f64) -> f64 {
    let end = |b0: f64| zero_dynamics(k, g, b0, (0.0, 1.0));
    let (f0, f1) = (end(0.5).0, end(1.5).0);
    let slope = f1 - f0;
    let b0 = (f0 - 0.5 * slope) / (1.0 - slope);
    let (b1, t) = end(b0);
    assert!(rel(b1, b0) < 1e-12, "{b1} {b0}");
    t
}

/// One segment `a + k(s) b - g = 0` over the whole path, periodic: for a constant `k` the
/// fixed point is the equilibrium `b = g / k`, `T = 1 / sqrt(g / k)`; otherwise
/// [`periodic_reference`]. With `k = 8` the zero dynamics contracts by `exp(-16)` over the
/// path, so that the start `F^{-1}(w)` of the one trajectory into `w` moves `8.9e6` times
/// faster than `w`: `w` within the search's tolerance of the fixed point need not be
/// periodic within it (NI locates the fixed point again on the steep side).
#[test]
fn segment_periodic_is_the_fixed_point_of_the_zero_dynamics() {
    let slow = |s: f64| 0.5 + 0.3 * s;
    let cases: [(&str, &Coefficient, f64, f64); 3] = [
        ("k = 0.5", &|_| 0.5, 1.0, 1.0 / 2f64.sqrt()),
        (
            "k = 0.5 + 0.3 s",
            &slow,
            1.0,
            periodic_reference(&slow, 1.0),
        ),
        ("k = 8", &|_| 8.0, 8.0, 1.0),
    ];
    for (name, k, g, exact) in cases {
        let field = SerialRowsField::new(move |s: f64, _side: Side| segment(k(s), g, 4.0));
        let ni = ni_step(&field, &NiOptions::default());
        let reach = reach_step(&field, Boundary::Periodic);
        let (e_ni, e_reach) = (rel(ni.step_time, exact), rel(reach.step_time, exact));
        println!("{name}: T = {exact:.13}: NI {e_ni:.1e}, reachability {e_reach:.1e}");
        assert!(e_ni < 1e-8, "{name}: NI {} against {exact}", ni.step_time);
        assert!(
            e_reach < 1e-6,
            "{name}: reachability {} against {exact}",
            reach.step_time
        );
        assert!(rel(ni.sdot_start, ni.sdot_end) < 1e-10, "{name}: {ni:?}");
    }
}

/// A segment cannot stop: at rest its acceleration is `g > 0` (`b` would fall below zero
/// before a rest at `s = 1`), and its periodic motion does not exist where the fixed point
/// `g / k = 2` is above the speed limit `b <= 1.5`. Both solvers say so, neither answers
/// with a step.
#[test]
fn segment_without_a_motion_is_infeasible() {
    let field = SerialRowsField::new(|_s: f64, _side: Side| segment(0.5, 1.0, 4.0));
    for boundary in [Boundary::ToRest, Boundary::RestToRest] {
        let (ni, reach) = reasons(&field, boundary);
        assert_eq!(ni, InfeasibleReason::ProfileAtLowerBoundary, "{boundary:?}");
        assert_eq!(reach, InfeasibleReason::NotControllable, "{boundary:?}");
    }
    let low = SerialRowsField::new(|_s: f64, _side: Side| segment(0.5, 1.0, 1.5));
    let (ni, reach) = reasons(&low, Boundary::Periodic);
    assert_eq!(ni, InfeasibleReason::NoPeriodicSpeed);
    assert_eq!(reach, InfeasibleReason::NoPeriodicSpeed);
}
