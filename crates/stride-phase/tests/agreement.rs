//! The NI solver against the reachability solver on random smooth synthetic fields, and the
//! convergence of both.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::synthetic::{fixed, Params};
use common::{rel, Field};
use proptest::prelude::*;
use stride_phase::{solve, solve_reachability, Boundary, NiOptions, Outcome, ReachOptions};

fn params() -> impl Strategy<Value = Params> {
    (
        2.5..4.0f64,
        prop::array::uniform3(-0.5..0.5f64),
        prop::array::uniform3(0.0..std::f64::consts::TAU),
        (0.3..2.0f64, 0.3..2.0f64),
        -0.3..0.3f64,
        1.0..4.0f64,
        (2.5..5.0f64, -0.8..0.8f64),
        -1.0..1.0f64,
        prop::option::of((0.3..0.8f64, 0.7..1.3f64)),
    )
        .prop_map(
            |(c0, amps, phases, alpha, a0, box_a, d, beta, jump)| Params {
                c0,
                amps,
                phases,
                alpha,
                a0,
                box_a,
                d,
                beta,
                jump,
            },
        )
}

fn ni_time(field: &Field, boundary: Boundary, step: f64) -> f64 {
    let opts = NiOptions::default().with_boundary(boundary).with_step(step);
    let plane = solve(field, &opts).unwrap();
    match plane.outcome {
        Outcome::Feasible(s) => s.step_time,
        other => panic!("NI: {other:?}"),
    }
}

fn reach_time(field: &Field, boundary: Boundary, intervals: usize) -> f64 {
    let opts = ReachOptions::default()
        .with_intervals(intervals)
        .with_boundary(boundary);
    match solve_reachability(field, &opts).unwrap() {
        Outcome::Feasible(s) => s.step_time,
        other => panic!("reachability: {other:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, .. ProptestConfig::default() })]

    #[test]
    fn solvers_agree_on_random_fields(p in params(), rest in any::<bool>()) {
        let field = p.field();
        let boundary = if rest { Boundary::RestToRest } else { Boundary::Periodic };
        let t = ni_time(&field, boundary, 2.0e-3);
        let t_half = ni_time(&field, boundary, 1.0e-3);
        let t_r = reach_time(&field, boundary, 2000);
        prop_assert!(rel(t_half, t) < 5e-4, "NI halving: {} vs {}", t, t_half);
        prop_assert!(rel(t_r, t) < 2e-3, "NI {} vs reachability {}", t, t_r);
    }
}

#[test]
fn convergence() {
    let field = fixed().field();
    for boundary in [Boundary::Periodic, Boundary::RestToRest] {
        let ni: Vec<(f64, f64)> = [4e-3, 2e-3, 1e-3, 5e-4]
            .iter()
            .map(|&h| (h, ni_time(&field, boundary, h)))
            .collect();
        let reference = ni[ni.len() - 1].1;
        for &(h, t) in &ni {
            println!(
                "{boundary:?}: NI step {h:e}: T = {t:.12} (vs finest {:.2e})",
                rel(t, reference)
            );
        }
        for w in ni.windows(2) {
            assert!(
                rel(w[1].1, w[0].1) < 5e-4,
                "NI halving {:e}: {} -> {}",
                w[0].0,
                w[0].1,
                w[1].1
            );
        }
        let reach: Vec<(usize, f64)> = [1000, 2000, 4000, 8000]
            .iter()
            .map(|&n| (n, reach_time(&field, boundary, n)))
            .collect();
        for &(n, t) in &reach {
            println!(
                "{boundary:?}: reachability N = {n}: T = {t:.12} (vs NI {:.2e})",
                rel(t, reference)
            );
        }
        // Second order and more: at most 3.5e-8 on these grids (periodic; 2.3e-9 rest to
        // rest), where the error no longer falls monotonically (switches inside intervals,
        // whose position relative to the nodes changes with N, leave terms of both signs of
        // 1e-9 to 1e-8).
        let errors: Vec<f64> = reach
            .iter()
            .map(|&(_, t)| (t - reference).abs() / reference)
            .collect();
        assert!(
            errors.iter().all(|&e| e < 1e-7),
            "reachability errors {errors:?}"
        );
        assert!(
            errors[errors.len() - 1] < errors[0],
            "reachability does not converge: {errors:?}"
        );
    }
}

#[test]
fn region_evaluations_per_solve() {
    let field = fixed().field();
    let plane = solve(&field, &NiOptions::default()).unwrap();
    let n = field.evaluations();
    println!(
        "NI solve: {n} region evaluations, {} NFB samples, {} critical points, {} branches",
        plane.nfb.len(),
        plane.critical_points.len(),
        plane.branches.len()
    );
    println!("critical points: {:?}", plane.critical_points);
    assert!(plane.outcome.feasible().is_some());
    assert!(n < 2500, "{n} region evaluations");
}

/// The spread of the agreement over many random problems (printed for the record).
#[test]
fn agreement_statistics() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let mut worst: [f64; 4] = [0.0; 4];
    let cases = 48;
    for k in 0..cases {
        let p = params().new_tree(&mut runner).unwrap().current();
        let field = p.field();
        let boundary = if k % 2 == 0 {
            Boundary::Periodic
        } else {
            Boundary::RestToRest
        };
        let t = ni_time(&field, boundary, 2.0e-3);
        let t_half = ni_time(&field, boundary, 1.0e-3);
        let t_r2 = reach_time(&field, boundary, 2000);
        let t_r4 = reach_time(&field, boundary, 4000);
        let extrapolated = 2.0 * t_r4 - t_r2;
        if rel(extrapolated, t) > 1e-5 {
            println!("case {k}: {boundary:?} NI {t} half {t_half} reach {t_r2} {t_r4} extrapolated {extrapolated}: {p:?}");
        }
        for (w, e) in worst.iter_mut().zip([
            rel(t_half, t),
            rel(t_r2, t),
            rel(t_r4, t),
            rel(extrapolated, t),
        ]) {
            *w = w.max(e);
        }
    }
    println!(
        "{cases} random fields: worst NI halving {:.2e}, NI vs reachability N=2000 {:.2e}, N=4000 {:.2e}, \
         Richardson(2000, 4000) {:.2e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst[0] < 5e-4 && worst[1] < 2e-3 && worst[2] < 2e-3);
}
