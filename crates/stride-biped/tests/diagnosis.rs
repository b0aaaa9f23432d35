//! The diagnosis of an empty region ([`stride_biped::diagnosis`]) against the polygon
//! clipper of `stride-polygon`, which it does not use: each remedy it states, applied a
//! little beyond its value, makes the region non-empty, and a little short of it leaves it
//! empty.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use stride_biped::diagnosis::diagnose;
use stride_biped::step::serial_rows;
use stride_biped::Step;
use stride_dynamics::Robot;
use stride_gait::projection::ConstraintRows;
use stride_gait::Gait;
use stride_polygon::{Constraints, Method, RegionBounds, Side};

fn inputs() -> (Robot, Gait) {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    (
        Robot::from_path(&root.join("data/robots/table2.json")).unwrap(),
        Gait::from_path(&root.join("data/gaits/example1.json")).unwrap(),
    )
}

/// Whether the single-support region of `step` at `s` is empty, with the upper limit of row
/// `row` (and the lower one, mirrored) set to `limit` when given.
fn empty_with(step: &Step, s: f64, limit: Option<(usize, f64)>) -> bool {
    let (_, rows) = step.rows(s, Side::Before).unwrap();
    let ConstraintRows::Ssp(mut r) = rows else {
        panic!("not single support at s = {s}")
    };
    if let Some((row, value)) = limit {
        r.hi[row] = value;
        r.lo[row] = -value;
    }
    Constraints::Serial(serial_rows(&r))
        .region(Method::Exact, RegionBounds::default())
        .unwrap()
        .is_empty()
}

/// The number after `key` in `text`.
fn number_after(text: &str, key: &str) -> f64 {
    let rest = &text[text.find(key).unwrap() + key.len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn little_friction_names_friction_and_the_mu_that_admits_a_motion() {
    let (robot, mut gait) = inputs();
    gait.mu = 0.05;
    let step = Step::new(robot.clone(), gait).unwrap();
    assert!(empty_with(&step, 0.0, None));
    let d = diagnose(&step, 0.0, Side::Before, &RegionBounds::default()).unwrap();
    assert!(d.conflict.iter().any(|c| c.contains("friction")), "{d:?}");
    assert!(!d.conflict.iter().any(|c| c.contains("torque")), "{d:?}");
    let remedy = d.remedies.iter().find(|r| r.starts_with("mu ")).unwrap();
    let mu = number_after(remedy, "mu ");
    for (factor, empty) in [(1.01, false), (0.99, true)] {
        gait.mu = mu * factor;
        let step = Step::new(robot.clone(), gait).unwrap();
        assert_eq!(empty_with(&step, 0.0, None), empty, "mu = {}", gait.mu);
    }
}

#[test]
fn a_weak_knee_names_the_knee_and_the_limit_that_admits_a_motion() {
    let (mut robot, gait) = inputs();
    robot.torque_limits.knee = 20.0;
    let step = Step::new(robot, gait).unwrap();
    let d = diagnose(&step, 0.0, Side::Before, &RegionBounds::default()).unwrap();
    assert!(
        d.conflict
            .iter()
            .any(|c| c == "stance knee torque <= 20.0 N m"),
        "{d:?}"
    );
    let remedy = d
        .remedies
        .iter()
        .find(|r| r.starts_with("stance knee torque limit"))
        .unwrap();
    let limit = number_after(remedy, "stance knee torque limit ");
    assert!(limit > 20.0, "{remedy}");
    // Row 1 is the stance knee torque; only its limit moves, the rest stay as they are.
    assert!(!empty_with(&step, 0.0, Some((1, limit * 1.01))));
    assert!(empty_with(&step, 0.0, Some((1, limit * 0.99))));
}

#[test]
fn an_admissible_sample_has_no_diagnosis() {
    let (robot, gait) = inputs();
    let step = Step::new(robot, gait).unwrap();
    assert!(!empty_with(&step, 0.2, None));
    assert!(diagnose(&step, 0.2, Side::Before, &RegionBounds::default()).is_none());
}
