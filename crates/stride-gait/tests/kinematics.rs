//! The posture q(s) satisfies every contact and task equation of Section 3, its derivatives
//! match finite differences, it is continuous at s_c and the knees bend like a human's.
#![allow(clippy::unwrap_used)] // tests may unwrap (common rules)

mod common;

use common::{data, example1, example2, forward, grid};
use nalgebra::Vector2;
use stride_dynamics::Robot;
use stride_gait::{Gait, Phase, WalkingPattern};

const EXACT: f64 = 1e-12;

fn close(a: Vector2<f64>, b: Vector2<f64>, what: &str, s: f64) {
    assert!(
        (a - b).norm() < EXACT,
        "{what} at s = {s}: {a:?} vs {b:?}, error {:e}",
        (a - b).norm()
    );
}

fn check_equations(robot: &Robot, pattern: &WalkingPattern) {
    let t = pattern.trajectories();
    let g = &robot.foot_geometry;
    let s_c = pattern.s_c();
    let ds = pattern.step_length();
    for s in grid(0.0, s_c, 400) {
        let p = pattern.point(s, Phase::Ssp).unwrap();
        let (hip, stance, swing) = forward(robot, &p.q);
        close(
            hip,
            Vector2::new(t.x.jet(s).value, t.z_ssp.jet(s).value),
            "hip",
            s,
        );
        assert!(stance.heel.y.abs() < EXACT, "stance heel z at s = {s}");
        assert!(stance.toe.y.abs() < EXACT, "stance toe z at s = {s}");
        close(stance.ankle, Vector2::new(0.0, g.height), "stance ankle", s);
        assert_eq!(p.q[0], 0.0, "stance foot flat");
        assert_eq!(p.q[3], 0.0, "trunk upright (Eq 19)");
        let x_a = t.x_a.jet(s).value;
        let z_a = pattern.swing_ankle_height(x_a).value;
        close(swing.ankle, Vector2::new(x_a, z_a), "swing ankle", s);
        assert!(
            (p.q[6] - t.q7_ssp.jet(s).value).abs() < EXACT,
            "q7 at s = {s}"
        );
    }
    for s in grid(s_c, 1.0, 200) {
        let p = pattern.point(s, Phase::Dsp).unwrap();
        let (hip, stance, swing) = forward(robot, &p.q);
        close(
            hip,
            Vector2::new(t.x.jet(s).value, t.z_dsp.jet(s).value),
            "hip",
            s,
        );
        close(stance.toe, Vector2::new(g.toe, 0.0), "rear toe B", s);
        close(
            swing.heel,
            Vector2::new(ds - g.heel, 0.0),
            "front heel C",
            s,
        );
        assert_eq!(p.q[3], 0.0, "trunk upright (Eq 19)");
        assert!(
            (p.q[0] - t.q1_dsp.jet(s).value).abs() < EXACT,
            "q1 at s = {s}"
        );
        assert!(
            (p.q[6] - t.q7_dsp.jet(s).value).abs() < EXACT,
            "q7 at s = {s}"
        );
    }
}

#[test]
fn posture_satisfies_contact_and_task_equations() {
    let (robot, _, pattern) = example1();
    check_equations(&robot, &pattern);
    let (robot, _, pattern) = example2();
    check_equations(&robot, &pattern);
}

/// Other step lengths and single-support ratios than the paper's examples.
fn variants() -> Vec<(Robot, WalkingPattern)> {
    let robot = Robot::from_path(&data("robots/table2.json")).unwrap();
    let base = Gait::from_path(&data("gaits/example1.json")).unwrap();
    let mut out = Vec::new();
    for (step, s_c) in [(0.30, 0.6), (0.55, 0.7), (0.5, 0.9), (0.4, 0.85)] {
        let gait = Gait {
            s_c,
            ..base.with_step_length(step).unwrap()
        };
        out.push((robot.clone(), WalkingPattern::new(&robot, &gait).unwrap()));
    }
    out
}

#[test]
fn other_patterns_satisfy_the_equations_and_are_continuous() {
    for (robot, pattern) in variants() {
        check_equations(&robot, &pattern);
        let s_c = pattern.s_c();
        let ssp = pattern.point(s_c, Phase::Ssp).unwrap();
        let dsp = pattern.point(s_c, Phase::Dsp).unwrap();
        assert!((ssp.q - dsp.q).amax() < EXACT);
        assert!((ssp.dq - dsp.dq).amax() < 1e-10);
    }
}

#[test]
fn swing_foot_leaves_and_lands_where_the_step_says() {
    // Eqs 22-23: at s = 0 the swing toe is where the previous step's stance toe was
    // (-D_s + l_f, 0) and the foot is at theta_s; at s_c the swing heel touches down at
    // (D_s - l_h, 0) with the foot at theta_e; at s = 1 the front foot is flat with its
    // ankle at (D_s, l_a) and the rear foot is at theta_s.
    for (robot, _, pattern) in [example1(), example2()] {
        let g = &robot.foot_geometry;
        let ds = pattern.step_length();
        let table = *pattern.table_i();
        let start = pattern.point(0.0, Phase::Ssp).unwrap();
        let (_, _, swing) = forward(&robot, &start.q);
        close(
            swing.toe,
            Vector2::new(-ds + g.toe, 0.0),
            "lift-off toe",
            0.0,
        );
        assert!((start.q[6] - table.theta_s).abs() < EXACT);
        let strike = pattern.point(pattern.s_c(), Phase::Ssp).unwrap();
        let (_, _, swing) = forward(&robot, &strike.q);
        close(
            swing.heel,
            Vector2::new(ds - g.heel, 0.0),
            "strike heel",
            pattern.s_c(),
        );
        assert!((strike.q[6] - table.theta_e).abs() < EXACT);
        let end = pattern.point(1.0, Phase::Dsp).unwrap();
        let (_, stance, swing) = forward(&robot, &end.q);
        close(
            swing.ankle,
            Vector2::new(ds, g.height),
            "front ankle at s = 1",
            1.0,
        );
        assert!(swing.toe.y.abs() < EXACT && end.q[6].abs() < EXACT);
        assert!((end.q[0] - table.theta_s).abs() < EXACT);
        assert!(stance.heel.y > 0.0, "rear heel lifted at s = 1");
    }
}

#[test]
fn trajectories_meet_the_conditions_of_eqs_17_to_23() {
    for (_, _, pattern) in [example1(), example2()] {
        let t = pattern.trajectories();
        let table = pattern.table_i();
        let s_c = pattern.s_c();
        // Eq 17 and the continuity of Eq 18.
        assert!((t.z_ssp.jet(0.5 * s_c).value - table.h_max).abs() < EXACT);
        assert!((t.z_dsp.jet(s_c + 0.5 * (1.0 - s_c)).value - table.h_min).abs() < EXACT);
        let (a, b) = (t.z_ssp.jet(s_c), t.z_dsp.jet(s_c));
        assert!((a.value - b.value).abs() < EXACT && (a.d1 - b.d1).abs() < EXACT);
        // Eq 23 at the apex: z_a = h, z_a' = 0 from both sides, z_a'' continuous; the
        // eighth condition z_a'' = 0 at heel strike.
        let (rise, fall) = (t.z_a_rise.jet(table.d), t.z_a_fall.jet(table.d));
        assert!((rise.value - table.h).abs() < EXACT && (fall.value - table.h).abs() < EXACT);
        assert!(rise.d1.abs() < EXACT && fall.d1.abs() < EXACT);
        assert!((rise.d2 - fall.d2).abs() < 1e-10);
        let strike = t.x_a.jet(s_c).value;
        assert!(pattern.swing_ankle_height(strike).d2.abs() < 1e-10);
    }
}

/// The `s` at which the swing ankle passes its apex `x_a = d`, by bisection: Eq 23 joins two
/// cubics there, so `q'''` jumps and a difference stencil across it is not second-order.
fn apex_crossing(pattern: &WalkingPattern) -> f64 {
    let (mut lo, mut hi) = (0.0, pattern.s_c());
    let d = pattern.table_i().d;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if pattern.trajectories().x_a.jet(mid).value < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[test]
fn derivatives_match_central_differences() {
    // Fourth-order central differences, f'(s) = (f(s-2h) - 8 f(s-h) + 8 f(s+h) - f(s+2h)) /
    // (12 h): truncation ~ h^4 f^(5) / 30 stays far below the tolerance even in a short DSP
    // (s_c = 0.9, where the quintics' high derivatives scale with (1 - s_c)^-k).
    let h = 1e-4;
    let patterns = [example1().2, example2().2]
        .into_iter()
        .chain(variants().into_iter().map(|(_, p)| p));
    for pattern in patterns {
        let s_c = pattern.s_c();
        let apex = apex_crossing(&pattern);
        let mut worst = (0.0_f64, 0.0_f64);
        for (phase, a, b) in [(Phase::Ssp, 0.0, s_c), (Phase::Dsp, s_c, 1.0)] {
            for s in grid(a + 2.0 * h, b - 2.0 * h, 150) {
                if (s - apex).abs() <= 2.0 * h {
                    continue;
                }
                let p = pattern.point(s, phase).unwrap();
                let at = |k: f64| pattern.point(s + k * h, phase).unwrap();
                let (m2, m1, p1, p2) = (at(-2.0), at(-1.0), at(1.0), at(2.0));
                let dq = (m2.q - 8.0 * m1.q + 8.0 * p1.q - p2.q) / (12.0 * h);
                let ddq = (m2.dq - 8.0 * m1.dq + 8.0 * p1.dq - p2.dq) / (12.0 * h);
                let e1 = (dq - p.dq).amax() / (1.0 + p.dq.amax());
                let e2 = (ddq - p.ddq).amax() / (1.0 + p.ddq.amax());
                assert!(e1 < 1e-8, "q' at s = {s} ({phase}): relative error {e1:e}");
                assert!(e2 < 1e-8, "q'' at s = {s} ({phase}): relative error {e2:e}");
                worst = (worst.0.max(e1), worst.1.max(e2));
            }
        }
        println!(
            "D_s = {}, s_c = {s_c}: worst relative difference from finite differences: q' {:.2e}, q'' {:.2e}",
            pattern.step_length(),
            worst.0,
            worst.1
        );
    }
}

#[test]
fn posture_and_velocity_are_continuous_at_heel_strike() {
    for (_, _, pattern) in [example1(), example2()] {
        let s_c = pattern.s_c();
        let ssp = pattern.point(s_c, Phase::Ssp).unwrap();
        let dsp = pattern.point(s_c, Phase::Dsp).unwrap();
        assert!((ssp.q - dsp.q).amax() < EXACT, "q jumps at s_c");
        assert!((ssp.dq - dsp.dq).amax() < 1e-10, "q' jumps at s_c");
        assert!(ssp.dq[6].abs() < EXACT, "q7' = 0 at heel strike");
        assert!(
            pattern.trajectories().x_a.jet(s_c).d1.abs() < EXACT,
            "x_a' = 0"
        );
        // The swing ankle arrives at rest (no impact, docs/model.md).
        assert!(dsp.dq[0].abs() < EXACT && dsp.dq[6].abs() < EXACT);
        assert_eq!(pattern.phase_at(s_c), Phase::Ssp);
        assert_eq!(pattern.phase_at(s_c + 1e-12), Phase::Dsp);
    }
}

#[test]
fn knees_lie_in_front_of_the_hip_ankle_line() {
    for (robot, _, pattern) in [example1(), example2()] {
        let s_c = pattern.s_c();
        let samples = grid(0.0, s_c, 400)
            .into_iter()
            .map(|s| (s, Phase::Ssp))
            .chain(grid(s_c, 1.0, 100).into_iter().map(|s| (s, Phase::Dsp)));
        for (s, phase) in samples {
            let p = pattern.point(s, phase).unwrap();
            let (hip, stance, swing) = forward(&robot, &p.q);
            for (name, leg) in [("stance", &stance), ("swing", &swing)] {
                let line = leg.ankle - hip;
                let front = Vector2::new(-line.y, line.x).normalize();
                let offset = (leg.knee - hip).dot(&front);
                assert!(
                    offset > 0.0,
                    "{name} knee behind the line at s = {s}: {offset}"
                );
            }
        }
    }
}

#[test]
fn evaluation_outside_the_step_or_the_phase_is_an_error() {
    let (_, _, pattern) = example1();
    for s in [-0.01, 1.01, f64::NAN] {
        let e = pattern.point_at(s).unwrap_err();
        assert!(e.to_string().contains("outside the step"), "{e}");
    }
    let e = pattern.point(0.9, Phase::Ssp).unwrap_err();
    assert!(e.to_string().contains("not in the ssp phase"), "{e}");
    let e = pattern.point(0.5, Phase::Dsp).unwrap_err();
    assert!(e.to_string().contains("not in the dsp phase"), "{e}");
}
