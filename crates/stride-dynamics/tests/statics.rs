//! Contact statics, the actuation matrix, the stability matrices and the ZMP.
//!
//! At rest (`qd = qdd = 0`) Eq. (5) reads `G = B tau + J^T F`. The joint torques are
//! internal, so the ground forces alone must carry the weight and balance the moment of
//! gravity: `sum F^z = m g`, `sum F^x = 0`, and with the contacts on the ground the ZMP lies
//! under the centre of mass (for any static posture, since the ankle is actuated).

// Test helpers panic on failure by design.
#![allow(clippy::unwrap_used)]

mod common;

use common::{gait_like, robot, Model, Rng, ROBOTS};
use nalgebra::{SMatrix, SVector};
use stride_dynamics::actuation::actuation_matrix;
use stride_dynamics::bias::gravity;
use stride_dynamics::contact::{
    jacobian_dsp, jacobian_ssp, lambda_bounds, stability_matrix_dsp, stability_matrix_ssp,
    ContactSet,
};
use stride_dynamics::kinematics::points;
use stride_dynamics::zmp::{zmp_dsp, zmp_ssp, zmp_x};
use stride_dynamics::{Coords, Robot};

/// Solve `[B J^T] u = G` in SSP (9x9, LU).
fn ssp_statics(r: &Robot, q: &Coords) -> (SVector<f64, 6>, SVector<f64, 3>) {
    let mut a = SMatrix::<f64, 9, 9>::zeros();
    a.fixed_view_mut::<9, 6>(0, 0)
        .copy_from(&actuation_matrix());
    a.fixed_view_mut::<9, 3>(0, 6)
        .copy_from(&jacobian_ssp(r, q).transpose());
    let u = a.lu().solve(&gravity(r, q)).unwrap();
    (
        u.fixed_rows::<6>(0).into_owned(),
        u.fixed_rows::<3>(6).into_owned(),
    )
}

/// A solution of the underdetermined DSP statics `[B J^T] u = G` (9x10, by SVD), and the
/// smallest singular value of `[B J^T]`.
fn dsp_statics(r: &Robot, q: &Coords) -> (SVector<f64, 4>, f64, f64) {
    let mut a = SMatrix::<f64, 9, 10>::zeros();
    a.fixed_view_mut::<9, 6>(0, 0)
        .copy_from(&actuation_matrix());
    a.fixed_view_mut::<9, 4>(0, 6)
        .copy_from(&jacobian_dsp(r, q).transpose());
    let g = gravity(r, q);
    let svd = a.svd(true, true);
    let smin = svd.singular_values.min();
    let u = svd.solve(&g, 1e-12).unwrap();
    let residual = (a * u - g).abs().max();
    (u.fixed_rows::<4>(6).into_owned(), smin, residual)
}

#[test]
fn standing_in_ssp_carries_the_weight_with_the_zmp_under_the_com() {
    let (mut worst_w, mut worst_x, mut worst_zmp): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        let weight = model.total_mass() * model.g;
        let mut rng = Rng::new(21);
        let mut postures = vec![gait_like(&model)];
        for _ in 0..20 {
            // Random static postures with the stance foot flat on the ground.
            let mut q = rng.coords(0.6);
            q[0] = 0.0;
            q[7] = model.l_thigh * q[2].sin() + model.l_shin * q[1].sin() + rng.range(-0.2, 0.2);
            q[8] = model.l_thigh * q[2].cos() + model.l_shin * q[1].cos() + model.sole;
            postures.push(q);
        }
        for q in postures {
            let p = points(&r, &q);
            assert!(p.stance_heel.y.abs() < 1e-14 && p.stance_toe.y.abs() < 1e-14);
            let (_, f) = ssp_statics(&r, &q);
            let vertical = f[0] + f[1];
            worst_w = worst_w.max((vertical - weight).abs() / weight);
            worst_x = worst_x.max(f[2].abs() / weight);
            assert!(
                (vertical - weight).abs() < 1e-9 * weight,
                "{name}: F_A^z + F_B^z = {vertical}, weight {weight}"
            );
            assert!(
                f[2].abs() < 1e-9 * weight,
                "{name}: horizontal force {}",
                f[2]
            );
            let zmp = zmp_ssp(&r, &q, &f).unwrap();
            let com = model.com(&q).0;
            worst_zmp = worst_zmp.max((zmp - com).abs());
            assert!((zmp - com).abs() < 1e-9, "{name}: ZMP {zmp} vs COM x {com}");
        }
    }
    println!(
        "SSP statics: |sum F^z - mg|/mg <= {worst_w:e}, |F^x|/mg <= {worst_x:e}, \
         |ZMP - x_com| <= {worst_zmp:e} m"
    );
}

#[test]
fn static_ground_forces_balance_gravity_in_any_posture() {
    // Off the ground as well: force and moment balance about the origin,
    // sum (x_i F_i^z - z_i F_i^x) = m g x_com.
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        let weight = model.total_mass() * model.g;
        let mut rng = Rng::new(22);
        for _ in 0..30 {
            let q = rng.coords(0.8);
            let p = points(&r, &q);
            let xc = model.com(&q).0;

            let (_, f) = ssp_statics(&r, &q);
            let (a, b) = (p.stance_heel, p.stance_toe);
            let moment = a.x * f[0] + b.x * f[1] - b.y * f[2];
            assert!((f[0] + f[1] - weight).abs() < 1e-9 * weight);
            assert!(f[2].abs() < 1e-9 * weight);
            assert!(
                (moment - weight * xc).abs() < 1e-9 * weight,
                "{name}: SSP moment"
            );

            let (f, smin, residual) = dsp_statics(&r, &q);
            assert!(
                smin > 1e-3,
                "{name}: [B J^T] rank deficient in DSP ({smin:e})"
            );
            assert!(residual < 1e-9 * weight);
            let (b, c) = (p.stance_toe, p.swing_heel);
            let moment = b.x * f[1] - b.y * f[0] + c.x * f[3] - c.y * f[2];
            assert!(
                (f[1] + f[3] - weight).abs() < 1e-9 * weight,
                "{name}: DSP vertical"
            );
            assert!(
                (f[0] + f[2]).abs() < 1e-9 * weight,
                "{name}: DSP horizontal"
            );
            assert!(
                (moment - weight * xc).abs() < 1e-9 * weight,
                "{name}: DSP moment"
            );
        }
    }
}

/// A DSP posture with the rear toe B at the origin and the front heel C on the ground.
fn dsp_posture(model: &Model) -> Coords {
    let mut q = Coords::zeros();
    q[0] = 0.15; // rear heel up
    q[1] = 0.45;
    q[2] = 0.3;
    q[3] = 0.0;
    q[4] = -0.5;
    q[6] = -0.2; // front toe up
                 // Hip from the rear toe at the origin.
    let (s1, c1) = q[0].sin_cos();
    let toe = (
        model.toe * c1 - model.sole * s1,
        -model.toe * s1 - model.sole * c1,
    );
    q[7] = model.l_thigh * q[2].sin() + model.l_shin * q[1].sin() - toe.0;
    q[8] = model.l_thigh * q[2].cos() + model.l_shin * q[1].cos() - toe.1;
    // Front shin angle that puts the front heel on the ground.
    let (s7, c7) = q[6].sin_cos();
    let heel_below_ankle = -model.heel * s7 + model.sole * c7;
    let cos6 = (q[8] - model.l_thigh * q[4].cos() - heel_below_ankle) / model.l_shin;
    assert!(cos6.abs() <= 1.0, "front heel cannot reach the ground");
    q[5] = -cos6.acos();
    q
}

#[test]
fn standing_in_dsp_carries_the_weight_with_the_zmp_under_the_com() {
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        let q = dsp_posture(&model);
        let p = points(&r, &q);
        assert!(
            p.stance_toe.norm() < 1e-14,
            "rear toe at the origin: {:?}",
            p.stance_toe
        );
        assert!(p.swing_heel.y.abs() < 1e-14, "front heel on the ground");
        assert!(p.swing_heel.x > p.stance_toe.x + 0.2, "front heel ahead");
        assert!(p.swing_knee.x > p.hip.x && p.swing_ankle.x > p.swing_knee.x - 0.1);
        let weight = model.total_mass() * model.g;
        let (f, _, _) = dsp_statics(&r, &q);
        assert!((f[1] + f[3] - weight).abs() < 1e-9 * weight);
        let zmp = zmp_dsp(&r, &q, &f).unwrap();
        let com = model.com(&q).0;
        println!(
            "{name} DSP statics: ZMP {zmp:.6} m, |ZMP - x_com| = {:e} m, F = {:?}",
            (zmp - com).abs(),
            f.as_slice()
        );
        assert!((zmp - com).abs() < 1e-9, "{name}: ZMP {zmp} vs COM x {com}");
    }
}

#[test]
fn actuation_matrix_is_the_virtual_work_of_relative_torques() {
    let b = actuation_matrix();
    let mut rng = Rng::new(23);
    // Joint k sits between link k (proximal) and link k + 1 (distal).
    for _ in 0..20 {
        let tau = SVector::<f64, 6>::from_fn(|_, _| rng.range(-50.0, 50.0));
        let qd = rng.velocity(2.0);
        let power: f64 = (0..6).map(|k| tau[k] * (qd[k + 1] - qd[k])).sum();
        assert!(((b * tau).dot(&qd) - power).abs() < 1e-12 * (1.0 + power.abs()));
        // Internal torques exert no net force on the hip coordinates.
        assert_eq!((b * tau)[7], 0.0);
        assert_eq!((b * tau)[8], 0.0);
    }
    // A pure stance-knee torque pushes the shin one way and the thigh the other.
    let t = b.column(1);
    assert_eq!((t[1], t[2]), (-1.0, 1.0));
}

#[test]
fn stability_matrices_encode_the_inequalities_of_eqs_7_and_9() {
    let mut rng = Rng::new(24);
    for _ in 0..2000 {
        let mu = rng.range(0.05, 1.0);
        let f = SVector::<f64, 3>::from_fn(|_, _| rng.range(-1.0, 1.0));
        let e = stability_matrix_ssp(mu) * f;
        let eq7 = f[0] >= 0.0 && f[1] >= 0.0 && mu * (f[0] + f[1]) >= f[2].abs();
        assert_eq!(e.iter().all(|v| *v >= 0.0), eq7, "SSP mu {mu} F {f:?}");

        let f = SVector::<f64, 4>::from_fn(|_, _| rng.range(-1.0, 1.0));
        let e = stability_matrix_dsp(mu) * f;
        let eq9 = mu * f[1] >= f[0].abs() && mu * f[3] >= f[2].abs();
        assert_eq!(e.iter().all(|v| *v >= 0.0), eq9, "DSP mu {mu} F {f:?}");
    }
}

#[test]
fn lambda_bounds_are_symmetric_torque_limits_and_nonnegative_e() {
    let r = robot("table2.json");
    let (lo, hi) = lambda_bounds(&r);
    assert_eq!(
        hi[..6],
        [70.0, 100.0, 70.0, 70.0, 100.0, 70.0],
        "ankle, knee, hip, hip, knee, ankle"
    );
    for k in 0..6 {
        assert_eq!(lo[k], -hi[k]);
    }
    for k in 6..10 {
        assert_eq!(lo[k], 0.0);
        assert_eq!(hi[k], f64::INFINITY);
    }
    assert_eq!(ContactSet::Ssp.force_count(), 3);
    assert_eq!(ContactSet::Dsp.force_count(), 4);
    assert_eq!(ContactSet::Dsp.as_str(), "dsp");
}

#[test]
fn zmp_is_the_centre_of_the_normal_forces() {
    assert_eq!(zmp_x([0.0, 1.0], [1.0, 3.0]), Some(0.75));
    assert_eq!(zmp_x([-0.1, 0.13], [2.0, 0.0]), Some(-0.1));
    assert_eq!(zmp_x([-0.1, 0.13], [0.0, 0.0]), None);
    assert_eq!(zmp_x([-0.1, 0.13], [1.0, -2.0]), None);
    assert_eq!(zmp_x([-0.1, 0.13], [f64::NAN, 1.0]), None);
}
