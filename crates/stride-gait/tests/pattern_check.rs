//! The geometric check of the walking pattern: the paper's patterns pass; each check fails
//! on a pattern (or a posture) built to break it, naming the key to change; and the refined
//! extremes agree with a brute-force sampling 25 times denser than the check's grid, with an
//! independent forward kinematics.
#![allow(clippy::unwrap_used)] // tests may unwrap (common rules)

mod common;

use common::{data, forward, grid, LegPoints};
use nalgebra::{SVector, Vector2};
use proptest::prelude::*;
use stride_dynamics::Robot;
use stride_gait::check::{self, PostureFn};
use stride_gait::{
    Change, CheckOptions, Gait, GaitError, Landmark, Leg, Margin, Pattern, PatternCheck,
    PatternFailure, PatternKey, Phase, Quantity, WalkingPattern,
};

fn robot(name: &str) -> Robot {
    Robot::from_path(&data(&format!("robots/{name}.json"))).unwrap()
}

fn gait(name: &str) -> Gait {
    Gait::from_path(&data(&format!("gaits/{name}.json"))).unwrap()
}

fn with_pattern(gait: Gait, pattern: Pattern) -> Gait {
    Gait { pattern, ..gait }
}

fn impossible(robot: &Robot, gait: &Gait) -> (PatternFailure, String) {
    match WalkingPattern::new(robot, gait) {
        Err(e @ GaitError::ImpossiblePattern(f)) => {
            assert!(e.is_impossible_pattern() && !e.is_out_of_reach());
            (f, e.to_string())
        }
        other => panic!("expected an impossible pattern, got {other:?}"),
    }
}

/// The place on the ground of a contact point of `phase` (the model's convention: SSP
/// heel A at `-l_h` and toe B at `l_f`; DSP rear toe B at `l_f`, front heel C at
/// `D_s - l_h`).
fn place(robot: &Robot, step_length: f64, quantity: Quantity) -> Option<Vector2<f64>> {
    let g = &robot.foot_geometry;
    match quantity {
        Quantity::ContactOffset(Landmark::Heel(Leg::Stance)) => Some(Vector2::new(-g.heel, 0.0)),
        Quantity::ContactOffset(Landmark::Toe(Leg::Stance)) => Some(Vector2::new(g.toe, 0.0)),
        Quantity::ContactOffset(Landmark::Heel(Leg::Swing)) => {
            Some(Vector2::new(step_length - g.heel, 0.0))
        }
        _ => None,
    }
}

/// A landmark from the independent forward kinematics of `common`.
fn landmark(l: Landmark, hip: Vector2<f64>, stance: &LegPoints, swing: &LegPoints) -> Vector2<f64> {
    let leg = |leg: Leg| if leg == Leg::Stance { stance } else { swing };
    match l {
        Landmark::Hip => hip,
        Landmark::Knee(g) => leg(g).knee,
        Landmark::Ankle(g) => leg(g).ankle,
        Landmark::Heel(g) => leg(g).heel,
        Landmark::Toe(g) => leg(g).toe,
    }
}

/// The value of a margin at posture `q`, from the independent kinematics.
fn brute_value(robot: &Robot, step_length: f64, quantity: Quantity, q: &SVector<f64, 9>) -> f64 {
    let (hip, stance, swing) = forward(robot, q);
    let flexion = |leg: Leg| {
        if leg == Leg::Stance {
            q[1] - q[2]
        } else {
            q[5] - q[4]
        }
    };
    match quantity {
        Quantity::ContactOffset(l) => {
            let place = place(robot, step_length, quantity).unwrap();
            -(landmark(l, hip, &stance, &swing) - place).norm()
        }
        Quantity::KneeFlexion(leg) => flexion(leg),
        Quantity::KneeFold(leg) => std::f64::consts::PI - flexion(leg),
        Quantity::Height(l) => landmark(l, hip, &stance, &swing).y,
    }
}

/// A margin sampled densely: its smallest sample and the larger rise from it to a
/// neighbouring sample (the sampling's resolution there: a function quadratic over the two
/// intervals dips at most a quarter of it below the sample; at a 2 pi jump of a knee angle it
/// is about the jump).
struct Sampled {
    smallest: f64,
    rise: f64,
}

/// Every margin of `margins` sampled on `intervals` equal intervals of its phase; `None` if
/// the posture does not exist somewhere on the grid.
fn brute_force(
    robot: &Robot,
    pattern: &WalkingPattern,
    margins: &[Margin],
    intervals: usize,
) -> Option<Vec<Sampled>> {
    let mut values = vec![Vec::with_capacity(intervals + 1); margins.len()];
    for (phase, a, b) in [
        (Phase::Ssp, 0.0, pattern.s_c()),
        (Phase::Dsp, pattern.s_c(), 1.0),
    ] {
        for s in grid(a, b, intervals) {
            let q = pattern.point(s, phase).ok()?.q;
            for (k, m) in margins.iter().enumerate().filter(|(_, m)| m.phase == phase) {
                values[k].push(brute_value(robot, pattern.step_length(), m.quantity, &q));
            }
        }
    }
    let sampled = values.iter().map(|v| {
        let (i, &smallest) = v
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        let neighbours = [i.checked_sub(1), Some(i + 1)].into_iter().flatten();
        let rise = neighbours
            .filter_map(|j| v.get(j))
            .fold(0.0_f64, |r, &n| r.max(n - smallest));
        Sampled { smallest, rise }
    });
    Some(sampled.collect())
}

#[test]
fn the_papers_patterns_pass() {
    for (r, g) in [
        ("table2", "example1"),
        ("table3", "example2"),
        ("table3", "example1"),
        ("table2_sole_com", "example1"),
    ] {
        let (robot, gait) = (robot(r), gait(g));
        let pattern = WalkingPattern::new(&robot, &gait).unwrap();
        let margins = pattern.margins(&robot, &CheckOptions::default()).unwrap();
        assert_eq!(margins.len(), 26);
        for m in &margins {
            assert!(!m.fails(), "{r}/{g}: {m:?}");
            if let Quantity::ContactOffset(_) = m.quantity {
                // Contacts are exact to round-off (1e-16 m here).
                assert!(m.value > -1e-14, "{r}/{g}: {m:?}");
            }
        }
        // The knees stay well inside (0, pi) and the swing foot well above the ground
        // between lift-off and touch-down.
        let knee = margins
            .iter()
            .filter(|m| m.quantity.check() == PatternCheck::Knee)
            .map(|m| m.value)
            .fold(f64::INFINITY, f64::min);
        assert!(knee > 0.1, "{r}/{g}: {knee}");
    }
}

/// The case: `apex_height` 0.05 puts the swing toe 8.6 % of the leg length below
/// the ground; the check says where, how deep, and which key to raise. The depth agrees
/// with a sampling of the posture 100 times denser than the check's grid.
#[test]
fn a_low_apex_puts_the_swing_toe_below_the_ground() {
    let robot = robot("table2");
    for (apex, percent) in [(0.05, "8.6 %"), (0.03, "11.4 %")] {
        let gait = with_pattern(
            gait("example1"),
            Pattern {
                apex_height: apex,
                ..Pattern::default()
            },
        );
        let (f, message) = impossible(&robot, &gait);
        assert_eq!(f.check, PatternCheck::Ground);
        assert_eq!(f.quantity, Quantity::Height(Landmark::Toe(Leg::Swing)));
        assert_eq!(f.phase, Phase::Ssp);
        let key = f.key.unwrap();
        assert_eq!(
            (key.key, key.change, key.value),
            (PatternKey::ApexHeight, Change::Raise, apex)
        );
        for part in [
            "swing toe",
            "below the ground",
            "single support",
            percent,
            "raise `pattern.apex_height`",
        ] {
            assert!(message.contains(part), "{part:?} not in {message}");
        }
        // Brute force: the lowest toe on 200 000 intervals of the single support.
        let pattern = WalkingPattern::unchecked(&robot, &gait).unwrap();
        let (depth, at) = grid(0.0, gait.s_c, 200_000)
            .into_iter()
            .map(|s| {
                let q = pattern.point(s, Phase::Ssp).unwrap().q;
                (-forward(&robot, &q).2.toe.y, s)
            })
            .fold(
                (f64::NEG_INFINITY, 0.0),
                |a, b| if b.0 > a.0 { b } else { a },
            );
        assert!(
            f.by >= depth - 1e-15 && f.by - depth < 1e-9,
            "{} vs {depth}",
            f.by
        );
        assert!((f.s - at).abs() < 1e-4, "{} vs {at}", f.s);
        assert!((f.by / 0.7 - depth / 0.7).abs() < 1e-9);
    }
}

/// `theta < 0` tilts the feet into the ground: in double support the rear foot pivots on
/// its toe by `q1 in [theta_s, 0]`, so its heel is `(l_h + l_f) sin theta_s` deep at `s = 1`
/// (closed form).
#[test]
fn a_negative_toe_off_angle_puts_the_rear_heel_below_the_ground() {
    let robot = robot("table2");
    let gait = with_pattern(
        gait("example1"),
        Pattern {
            theta: -0.2,
            ..Pattern::default()
        },
    );
    let (f, message) = impossible(&robot, &gait);
    assert_eq!(f.check, PatternCheck::Ground);
    assert_eq!(f.quantity, Quantity::Height(Landmark::Heel(Leg::Stance)));
    assert_eq!(f.phase, Phase::Dsp);
    let theta_s: f64 = -0.2 * 0.45 / (0.1 + 0.3 + 0.3);
    let depth = -(0.1 + 0.13) * theta_s.sin();
    assert!((f.by - depth).abs() < 1e-12, "{} vs {depth}", f.by);
    // The heel's height is flat at s = 1 (q1' = q1'' = 0 there), so the worst point is
    // located only to the cube root of round-off.
    assert!((f.s - 1.0).abs() < 1e-3, "{}", f.s);
    let key = f.key.unwrap();
    assert_eq!((key.key, key.change), (PatternKey::Theta, Change::Raise));
    assert!(
        message.contains("rear heel") && message.contains("raise `pattern.theta`"),
        "{message}"
    );
}

/// A large `hip_margin` lowers the hip until the rear knee goes below the ground in double
/// support; the key is `hip_margin`, to lower.
#[test]
fn a_low_hip_puts_the_rear_knee_below_the_ground() {
    let robot = robot("table2");
    let gait = with_pattern(
        gait("example1"),
        Pattern {
            hip_margin: 0.4,
            ..Pattern::default()
        },
    );
    let (f, message) = impossible(&robot, &gait);
    assert_eq!(f.quantity, Quantity::Height(Landmark::Knee(Leg::Stance)));
    assert_eq!(f.phase, Phase::Dsp);
    let key = f.key.unwrap();
    assert_eq!(
        (key.key, key.change),
        (PatternKey::HipMargin, Change::Lower)
    );
    assert!(
        message.contains("rear knee") && message.contains("lower `pattern.hip_margin`"),
        "{message}"
    );
}

/// An apex far above the hip swings the shin past vertical: its angle jumps by 2 pi and the
/// knee flexion `q_shin - q_thigh` leaves `(0, pi)`.
#[test]
fn an_apex_above_the_hip_takes_the_swing_knee_off_its_branch() {
    let robot = robot("table2");
    let gait = with_pattern(
        gait("example1"),
        Pattern {
            apex_height: 0.8,
            ..Pattern::default()
        },
    );
    let (f, message) = impossible(&robot, &gait);
    assert_eq!(f.check, PatternCheck::Knee);
    assert_eq!(f.quantity, Quantity::KneeFlexion(Leg::Swing));
    let key = f.key.unwrap();
    assert_eq!(
        (key.key, key.change),
        (PatternKey::ApexHeight, Change::Lower)
    );
    assert!(
        message.contains("swing knee") && message.contains("lower `pattern.apex_height`"),
        "{message}"
    );
    // Independently: the posture's own angles give a flexion outside (0, pi) there.
    let q = WalkingPattern::unchecked(&robot, &gait)
        .unwrap()
        .point(f.s, Phase::Ssp)
        .unwrap()
        .q;
    assert!(q[5] - q[4] < 0.0, "{}", q[5] - q[4]);
}

/// The same leg with the knee behind the hip-ankle line (the other branch of the two-link
/// inverse kinematics: both links reflected about the line).
fn knee_backwards(q: &mut SVector<f64, 9>, thigh: usize, shin: usize, robot: &Robot) {
    let hip = Vector2::new(q[7], q[8]);
    let ankle = forward(robot, q);
    let ankle = if thigh == 2 {
        ankle.1.ankle
    } else {
        ankle.2.ankle
    };
    let r = ankle - hip;
    let phi = (-r.x).atan2(-r.y);
    q[thigh] = 2.0 * phi - q[thigh];
    q[shin] = 2.0 * phi - q[shin];
}

/// The knee and contact checks on postures the walking pattern never produces: the stance
/// knee bent backwards, and the stance foot tilted in single support.
#[test]
fn a_backward_knee_and_a_lifted_contact_fail_their_checks() {
    let robot = robot("table2");
    let gait = gait("example1");
    let pattern = WalkingPattern::new(&robot, &gait).unwrap();
    let layout = (pattern.s_c(), pattern.step_length());
    let options = CheckOptions::default();
    let leg = check::leg_length(&robot);

    let backwards = |s: f64, phase: Phase| -> Result<SVector<f64, 9>, GaitError> {
        let mut q = pattern.point(s, phase)?.q;
        knee_backwards(&mut q, 2, 1, &robot);
        Ok(q)
    };
    let margins = check::margins(&robot, &backwards as &PostureFn, layout, &options).unwrap();
    // The reflected leg still reaches the same ankle: contacts and feet are unchanged.
    let f = check::failure(&margins, &gait.pattern, leg).unwrap();
    assert_eq!(f.check, PatternCheck::Knee, "{f}");
    assert_eq!(f.quantity, Quantity::KneeFlexion(Leg::Stance), "{f}");
    assert!(f.to_string().contains("below 0"), "{f}");

    // The stance foot tilted by 0.01 rad about its ankle in single support: its heel and toe
    // leave their places by about 0.13 * 0.01 m.
    let tilted = |s: f64, phase: Phase| -> Result<SVector<f64, 9>, GaitError> {
        let mut q = pattern.point(s, phase)?.q;
        if phase == Phase::Ssp {
            q[0] = 0.01;
        }
        Ok(q)
    };
    let margins = check::margins(&robot, &tilted as &PostureFn, layout, &options).unwrap();
    let f = check::failure(&margins, &gait.pattern, leg).unwrap();
    assert_eq!(f.check, PatternCheck::Contact, "{f}");
    assert_eq!(f.phase, Phase::Ssp);
    // Toe B: |R(0.01)(0.13, -0.1) - (0.13, -0.1)| = 2 sin(0.005) |(0.13, -0.1)|.
    let offset = 2.0 * 0.005_f64.sin() * (0.13_f64.powi(2) + 0.01).sqrt();
    assert!((f.by - offset).abs() < 1e-12, "{} vs {offset}", f.by);
    assert_eq!(
        f.quantity,
        Quantity::ContactOffset(Landmark::Toe(Leg::Stance))
    );
    assert!(f.key.is_none());
    assert!(
        f.to_string().contains("no pattern key moves this contact"),
        "{f}"
    );
}

/// The reach check's refined worst distance against a dense sampling of the task-space
/// targets (hip and swing ankle from the published trajectories).
#[test]
fn the_reach_extreme_is_refined() {
    let robot = robot("table2");
    let gait = gait("example1").with_step_length(0.9).unwrap();
    let e = WalkingPattern::new(&robot, &gait).unwrap_err();
    let GaitError::OutOfReach {
        s, leg, distance, ..
    } = e
    else {
        panic!("expected out of reach, got {e:?}");
    };
    assert_eq!(leg, Leg::Swing);
    let pattern = WalkingPattern::unchecked(&robot, &gait).unwrap();
    let t = pattern.trajectories();
    let (longest, at) = grid(0.0, gait.s_c, 400_000)
        .into_iter()
        .map(|s| {
            let x_a = t.x_a.jet(s).value;
            let ankle = Vector2::new(x_a, pattern.swing_ankle_height(x_a).value);
            let hip = Vector2::new(t.x.jet(s).value, t.z_ssp.jet(s).value);
            ((ankle - hip).norm(), s)
        })
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        distance >= longest - 1e-15 && distance - longest < 1e-10,
        "{distance} vs {longest}"
    );
    assert!((s - at).abs() < 1e-4, "{s} vs {at}");
}

/// A swing leg that turns over inside one interval of the check's grid: near `s = 0.3047`
/// the swing knee folds through `pi` (the two-link inverse kinematics passes its singularity)
/// and its absolute angles turn by about 2 rad within `1e-4` in `s`, while its flexion
/// `q_shin - q_thigh` reads `-pi` there. The grid's samples on either side show a folded knee
/// (flexion just below `pi`) and nothing else; the scan between samples
/// ([`stride_gait::JumpScan`]) finds the window, as a sampling 25 times denser does.
#[test]
fn a_leg_turning_over_inside_one_grid_interval_is_seen() {
    let robot = robot("table2");
    let pattern = Pattern {
        apex_height: 0.627090703513577,
        theta: 2.1295978189998683,
        apex_x: 0.1191077298322283,
        hip_margin: 0.13003070515530502,
        hip_bob: 0.0,
        ..Pattern::default()
    };
    let gait = Gait {
        step_length: 0.15,
        s_c: 0.6386062492158566,
        mu: 0.5,
        pattern,
    };
    let unchecked = WalkingPattern::unchecked(&robot, &gait).unwrap();
    let knee = |options: &CheckOptions| {
        let margins = unchecked.margins(&robot, options).unwrap();
        *margins
            .iter()
            .find(|m| m.quantity == Quantity::KneeFlexion(Leg::Swing) && m.phase == Phase::Ssp)
            .unwrap()
    };
    let without = CheckOptions {
        jump: stride_gait::JumpScan {
            angle: f64::INFINITY,
            samples: 1,
        },
        ..CheckOptions::default()
    };
    let missed = knee(&without);
    assert!(missed.value > 1.0, "{missed:?}");
    let seen = knee(&CheckOptions::default());
    assert!(seen.fails() && seen.value < -3.0, "{seen:?}");
    assert!((seen.s - 0.3047).abs() < 1e-3, "{seen:?}");
}

/// The brute-force factor: the sampling is this many times denser than the check's grid.
const DENSER: usize = 25;

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// On random patterns, valid and invalid, every refined smallest margin is no larger
    /// than the smallest of a 25-times-denser sampling with the independent kinematics, and
    /// below it by no more than the sampling's resolution there; `WalkingPattern::new`
    /// accepts no pattern whose sampling fails, and rejects none that the sampling passes
    /// beyond its resolution.
    #[test]
    fn the_check_agrees_with_a_dense_sampling(
        step_length in 0.15..0.65_f64,
        s_c in 0.5..0.95_f64,
        apex_height in 0.02..0.9_f64,
        theta in -0.3..2.5_f64,
        apex_x in -0.6..0.3_f64,
        hip_margin in 0.0..0.5_f64,
        hip_bob in 0.0..0.08_f64,
    ) {
        let robot = robot("table2");
        let pattern = Pattern { apex_height, theta, apex_x, hip_margin, hip_bob, ..Pattern::default() };
        let gait = Gait { step_length, s_c, mu: 0.5, pattern };
        let Ok(unchecked) = WalkingPattern::unchecked(&robot, &gait) else {
            return Ok(());
        };
        let options = CheckOptions::default();
        let checked = WalkingPattern::new(&robot, &gait);
        let margins = match unchecked.margins(&robot, &options) {
            Ok(m) => m,
            Err(_) => {
                // No posture somewhere: a leg is out of reach.
                prop_assert!(checked.as_ref().is_err_and(|e| e.is_out_of_reach()), "{checked:?}");
                return Ok(());
            }
        };
        let intervals = options.refinement.intervals * DENSER;
        let Some(brute) = brute_force(&robot, &unchecked, &margins, intervals) else {
            prop_assert!(checked.as_ref().is_err_and(|e| e.is_out_of_reach()), "{checked:?}");
            return Ok(());
        };
        // The sampling fails somewhere (so the check must), or may fail within its
        // resolution (so the check may).
        let mut sampled_failure = false;
        let mut possible_failure = false;
        for (m, b) in margins.iter().zip(&brute) {
            sampled_failure |= b.smallest < -m.tolerance;
            possible_failure |= b.smallest - b.rise < -m.tolerance;
            if b.rise > 1.0 {
                // A 2 pi jump of a knee angle: the margin is discontinuous, and neither the
                // refinement nor the sampling locates its smallest value beyond the jump's
                // edges; the check must fail where the sampling does.
                prop_assert!(m.fails() || b.smallest >= -m.tolerance, "{m:?} at a jump");
                continue;
            }
            prop_assert!(m.value <= b.smallest + 1e-12, "{m:?} above the sampling's {}", b.smallest);
            prop_assert!(
                b.smallest - m.value <= b.rise + 1e-12,
                "{m:?} below the sampling's {} by more than its resolution {}",
                b.smallest,
                b.rise
            );
        }
        match &checked {
            Ok(_) => prop_assert!(!sampled_failure, "accepted, but the sampling fails: {margins:?}"),
            Err(e) if e.is_out_of_reach() => {}
            Err(e) => {
                prop_assert!(e.is_impossible_pattern(), "{e}");
                prop_assert!(possible_failure, "rejected, the sampling passes: {e}");
            }
        }
    }
}
