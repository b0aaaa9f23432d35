//! The path projection (docs/model.md) against the unprojected equations of motion (Eq 5)
//! built directly from the model crate.
#![allow(clippy::unwrap_used)] // tests may unwrap (common rules)

mod common;

use common::{example1, example2, grid};
use nalgebra::SMatrix;
use stride_dynamics::{actuation, bias, contact, inertia, Robot};
use stride_gait::{lambda_names, rows, ConstraintRows, PathPoint, Phase, WalkingPattern};

/// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn samples(pattern: &WalkingPattern) -> Vec<PathPoint> {
    let s_c = pattern.s_c();
    let mut v: Vec<PathPoint> = grid(0.0, s_c, 40)
        .into_iter()
        .map(|s| pattern.point(s, Phase::Ssp).unwrap())
        .collect();
    v.extend(
        grid(s_c, 1.0, 20)
            .into_iter()
            .map(|s| pattern.point(s, Phase::Dsp).unwrap()),
    );
    v
}

/// Residual of Eq 5, `M qdd + H(q, qd) - B tau - J^T F`, for the timing `sddot = a`,
/// `sdot = sqrt(b)` (qd = q' sdot, qdd = q' a + q'' b), relative to the size of its terms.
fn eom_residual(robot: &Robot, p: &PathPoint, a: f64, b: f64, tau: &[f64], force: &[f64]) -> f64 {
    let qd = p.dq * b.sqrt();
    let qdd = p.dq * a + p.ddq * b;
    let m = inertia::mass_matrix(robot, &p.q);
    let inertial = m * qdd + bias::bias(robot, &p.q, &qd);
    let tau = nalgebra::SVector::<f64, 6>::from_column_slice(tau);
    let generalised = actuation::actuation_matrix() * tau
        + match p.phase {
            Phase::Ssp => {
                contact::jacobian_ssp(robot, &p.q).transpose()
                    * nalgebra::SVector::<f64, 3>::from_column_slice(force)
            }
            Phase::Dsp => {
                contact::jacobian_dsp(robot, &p.q).transpose()
                    * nalgebra::SVector::<f64, 4>::from_column_slice(force)
            }
        };
    (inertial - generalised).amax() / (1.0 + inertial.amax())
}

#[test]
fn the_path_keeps_the_contacts_at_velocity_and_acceleration_level() {
    for (robot, _, pattern) in [example1(), example2()] {
        for p in samples(&pattern) {
            let (velocity, acceleration) = match p.phase {
                Phase::Ssp => {
                    let j = contact::jacobian_ssp(&robot, &p.q);
                    let v = j * p.dq;
                    let w = j * p.ddq + contact::jdot_qd_ssp(&robot, &p.q, &p.dq);
                    (v.amax(), w.amax())
                }
                Phase::Dsp => {
                    let j = contact::jacobian_dsp(&robot, &p.q);
                    let v = j * p.dq;
                    let w = j * p.ddq + contact::jdot_qd_dsp(&robot, &p.q, &p.dq);
                    (v.amax(), w.amax())
                }
            };
            assert!(velocity < 1e-12, "J q' = {velocity:e} at s = {}", p.s);
            assert!(
                acceleration < 1e-11,
                "J q'' + Jdot q' = {acceleration:e} at s = {}",
                p.s
            );
        }
    }
}

#[test]
fn at_rest_the_ssp_rows_carry_the_weight() {
    for (robot, gait, pattern) in [example1(), example2()] {
        let weight = robot.total_mass() * robot.gravity;
        let d = contact::stability_matrix_ssp(gait.mu);
        for p in samples(&pattern)
            .into_iter()
            .filter(|p| p.phase == Phase::Ssp)
        {
            let ConstraintRows::Ssp(r) = rows(&robot, &pattern, &p).unwrap() else {
                panic!("SSP point gave DSP rows");
            };
            let (tau, force) = r.actuation(0.0, 0.0);
            assert!(
                ((force[0] + force[1]) - weight).abs() < 1e-9,
                "sum F^z at s = {}",
                p.s
            );
            let e = d * force;
            for i in 0..6 {
                assert!((r.ebar[i] - tau[i]).abs() < 1e-12);
            }
            for i in 0..4 {
                assert!((r.ebar[6 + i] - e[i]).abs() < 1e-9, "E{i} at s = {}", p.s);
            }
            assert!(eom_residual(&robot, &p, 0.0, 0.0, tau.as_slice(), force.as_slice()) < 1e-12);
        }
    }
}

#[test]
fn ssp_actuation_satisfies_the_equations_of_motion() {
    let mut rng = Lcg(7);
    let mut worst = 0.0_f64;
    for (robot, _, pattern) in [example1(), example2()] {
        for p in samples(&pattern)
            .into_iter()
            .filter(|p| p.phase == Phase::Ssp)
        {
            let ConstraintRows::Ssp(r) = rows(&robot, &pattern, &p).unwrap() else {
                panic!("SSP point gave DSP rows");
            };
            let (a, b) = (20.0 * rng.next(), 5.0 * (rng.next() + 1.0));
            let (tau, force) = r.actuation(a, b);
            let residual = eom_residual(&robot, &p, a, b, tau.as_slice(), force.as_slice());
            assert!(residual < 1e-9, "residual {residual:e} at s = {}", p.s);
            let lambda = r.lambda(a, b);
            assert_eq!(&lambda[..6], tau.as_slice());
            worst = worst.max(residual);
        }
    }
    println!("SSP: worst relative residual of Eq 5 {worst:.2e}");
}

#[test]
fn every_member_of_the_dsp_family_satisfies_the_equations_of_motion() {
    let mut rng = Lcg(11);
    let mut worst = 0.0_f64;
    for (robot, _, pattern) in [example1(), example2()] {
        let weight = robot.total_mass() * robot.gravity;
        for p in samples(&pattern)
            .into_iter()
            .filter(|p| p.phase == Phase::Dsp)
        {
            let ConstraintRows::Dsp(r) = rows(&robot, &pattern, &p).unwrap() else {
                panic!("DSP point gave SSP rows");
            };
            let family = r.family().unwrap();
            let null = SMatrix::<f64, 10, 1>::from_column_slice(&family.null);
            assert!((null.norm() - 1.0).abs() < 1e-12);
            assert!((r.abar * null).amax() < 1e-12, "Abar null at s = {}", p.s);
            for _ in 0..5 {
                let (a, b, t) = (
                    20.0 * rng.next(),
                    5.0 * (rng.next() + 1.0),
                    500.0 * rng.next(),
                );
                let lambda = family.lambda(a, b, t);
                let l = SMatrix::<f64, 10, 1>::from_column_slice(&lambda);
                let rhs: [f64; 9] = std::array::from_fn(|i| r.c[i] * a + r.d[i] * b + r.e[i]);
                let lhs = r.abar * l;
                let error = (0..9).map(|i| (lhs[i] - rhs[i]).abs()).fold(0.0, f64::max);
                let scale = rhs.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                assert!(
                    error / scale < 1e-9,
                    "Abar Lambda error {error:e} at s = {}",
                    p.s
                );
                let (tau, force) = r.actuation(&lambda);
                let residual = eom_residual(&robot, &p, a, b, tau.as_slice(), force.as_slice());
                assert!(residual < 1e-9, "residual {residual:e} at s = {}", p.s);
                worst = worst.max(residual);
            }
            // At rest every member carries the weight.
            let (_, force) = r.actuation(&family.lambda(0.0, 0.0, 300.0 * rng.next()));
            assert!(
                (force[1] + force[3] - weight).abs() < 1e-9,
                "sum F^z at s = {}",
                p.s
            );
        }
    }
    println!("DSP: worst relative residual of Eq 5 {worst:.2e}");
}

#[test]
fn rows_follow_the_phase_and_carry_the_bounds() {
    let (robot, _, pattern) = example1();
    let (lo, hi) = contact::lambda_bounds(&robot);
    for phase in [Phase::Ssp, Phase::Dsp] {
        let p = pattern.point(pattern.s_c(), phase).unwrap();
        let r = rows(&robot, &pattern, &p).unwrap();
        assert_eq!(r.phase(), phase);
        assert_eq!(r.bounds(), (&lo, &hi));
    }
}

#[test]
fn lambda_names_are_distinct_and_name_the_contacts() {
    for phase in [Phase::Ssp, Phase::Dsp] {
        let names = lambda_names(phase);
        for (i, a) in names.iter().enumerate() {
            assert!(names[i + 1..].iter().all(|b| b != a), "{a} repeated");
        }
        assert_eq!(names[1], "stance knee torque");
    }
    assert_eq!(lambda_names(Phase::Ssp)[6], "heel normal force");
    assert!(lambda_names(Phase::Dsp)[9].starts_with("front heel"));
}
