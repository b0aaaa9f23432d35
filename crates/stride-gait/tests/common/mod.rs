//! Shared helpers of the integration tests: the paper's data files and an independent
//! forward kinematics written from docs/model.md.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{SVector, Vector2};
use stride_dynamics::Robot;
use stride_gait::{Gait, WalkingPattern};

/// A file of the workspace's `data/` directory.
pub fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(path)
}

/// Table II robot with the Example 1 gait.
pub fn example1() -> (Robot, Gait, WalkingPattern) {
    let robot = Robot::from_path(&data("robots/table2.json")).unwrap();
    let gait = Gait::from_path(&data("gaits/example1.json")).unwrap();
    let pattern = WalkingPattern::new(&robot, &gait).unwrap();
    (robot, gait, pattern)
}

/// Table III robot with the Example 2 gait.
pub fn example2() -> (Robot, Gait, WalkingPattern) {
    let robot = Robot::from_path(&data("robots/table3.json")).unwrap();
    let gait = Gait::from_path(&data("gaits/example2.json")).unwrap();
    let pattern = WalkingPattern::new(&robot, &gait).unwrap();
    (robot, gait, pattern)
}

/// The rotation (docs/model.md) of a body vector by pitch `q`.
pub fn rotate(q: f64, u: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(
        u.x * q.cos() + u.y * q.sin(),
        -u.x * q.sin() + u.y * q.cos(),
    )
}

/// Ground-frame points of one leg.
pub struct LegPoints {
    pub knee: Vector2<f64>,
    pub ankle: Vector2<f64>,
    pub heel: Vector2<f64>,
    pub toe: Vector2<f64>,
}

/// Forward kinematics of a leg from the hip (the chain of docs/model.md).
pub fn leg(robot: &Robot, hip: Vector2<f64>, thigh: f64, shin: f64, foot: f64) -> LegPoints {
    let down = |q: f64| Vector2::new(-q.sin(), -q.cos());
    let g = &robot.foot_geometry;
    let knee = hip + robot.links.thigh.length * down(thigh);
    let ankle = knee + robot.links.shin.length * down(shin);
    LegPoints {
        knee,
        ankle,
        heel: ankle + rotate(foot, Vector2::new(-g.heel, -g.height)),
        toe: ankle + rotate(foot, Vector2::new(g.toe, -g.height)),
    }
}

/// Hip, stance leg and swing leg points of posture `q`.
pub fn forward(robot: &Robot, q: &SVector<f64, 9>) -> (Vector2<f64>, LegPoints, LegPoints) {
    let hip = Vector2::new(q[7], q[8]);
    (
        hip,
        leg(robot, hip, q[2], q[1], q[0]),
        leg(robot, hip, q[4], q[5], q[6]),
    )
}

/// `n + 1` evenly spaced values from `a` to `b`, both included.
pub fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| {
            if i == n {
                b
            } else {
                a + (b - a) * i as f64 / n as f64
            }
        })
        .collect()
}
