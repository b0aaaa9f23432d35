//! Landmarks and Jacobians: positions against the independent chain of tests/common,
//! Jacobians and `Jdot qd` against finite differences of `kinematics::points`.

// Test helpers panic on failure by design.
#![allow(clippy::unwrap_used)]

mod common;

use common::{gait_like, robot, Model, Rng, ROBOTS};
use nalgebra::Vector2;
use stride_dynamics::contact::{jacobian_dsp, jacobian_ssp, jdot_qd_dsp, jdot_qd_ssp};
use stride_dynamics::kinematics::{
    com_jacobian, com_jdot_qd, link_com_jacobians, link_com_jdot_qd, link_coms, point,
    point_jacobian, point_jdot_qd, points, BodyPoint, Points,
};
use stride_dynamics::{Coords, Robot, Segment};

fn unit(i: usize) -> Coords {
    let mut e = Coords::zeros();
    e[i] = 1.0;
    e
}

#[test]
fn upright_pose_matches_the_link_lengths() {
    let r = robot("table2.json");
    let mut q = Coords::zeros();
    q[7] = 0.3;
    q[8] = 0.7;
    let p = points(&r, &q);
    let near = |a: Vector2<f64>, x: f64, z: f64| (a - Vector2::new(x, z)).norm() < 1e-14;
    assert!(near(p.hip, 0.3, 0.7));
    assert!(near(p.stance_knee, 0.3, 0.4));
    assert!(near(p.stance_ankle, 0.3, 0.1));
    assert!(near(p.stance_heel, 0.2, 0.0));
    assert!(near(p.stance_toe, 0.43, 0.0));
    assert!(near(p.swing_heel, 0.2, 0.0));
    assert!(near(p.swing_toe, 0.43, 0.0));
    // Table II, feet at the ankle: COM height (2 (3.3 0.1 + 5.7 0.25 + 10 0.55) + 30 0.95) / 68.
    let zc = (2.0 * (3.3 * 0.1 + 5.7 * 0.25 + 10.0 * 0.55) + 30.0 * 0.95) / 68.0;
    assert!(near(p.com, 0.3, zc), "{:?} vs {zc}", p.com);
}

#[test]
fn positive_angles_mean_heel_up_trunk_forward_lower_end_behind() {
    let r = robot("table2.json");
    let mut q = Coords::zeros();
    q[8] = 0.7;
    q[0] = 0.3;
    q[1] = 0.2;
    q[3] = 0.2;
    let p = points(&r, &q);
    let c = link_coms(&r, &q);
    assert!(
        p.stance_heel.y > p.stance_toe.y,
        "positive foot angle lifts the heel"
    );
    assert!(
        p.stance_ankle.x < p.stance_knee.x,
        "positive shin angle puts the ankle behind"
    );
    assert!(
        c[Segment::Trunk.index()].x > 0.0,
        "positive trunk angle leans forward"
    );
}

fn assert_close(a: Vector2<f64>, b: (f64, f64), tol: f64, what: &str) {
    let err = (a.x - b.0).abs().max((a.y - b.1).abs());
    assert!(err < tol, "{what}: {a:?} vs {b:?} ({err:e})");
}

#[test]
fn points_match_the_independent_chain() {
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        let mut rng = Rng::new(11);
        for _ in 0..100 {
            let q = rng.coords(1.5);
            let qa: [f64; 9] = std::array::from_fn(|i| q[i]);
            let (coms, feet) = model.positions(&qa);
            let lib = link_coms(&r, &q);
            for k in 0..7 {
                assert_close(lib[k], coms[k], 1e-14, "link com");
                assert_close(
                    point(&r, &q, BodyPoint::SegmentCom(Segment::ALL[k])),
                    coms[k],
                    1e-14,
                    "segment com point",
                );
            }
            let p = points(&r, &q);
            assert_close(p.stance_heel, feet[0], 1e-14, "stance heel");
            assert_close(p.stance_toe, feet[1], 1e-14, "stance toe");
            assert_close(p.swing_heel, feet[2], 1e-14, "swing heel");
            assert_close(p.swing_toe, feet[3], 1e-14, "swing toe");
            assert_close(p.com, model.com(&q), 1e-14, "whole-body com");
        }
    }
}

/// Reads one field of [`Points`].
type Field = fn(&Points) -> Vector2<f64>;

/// All landmarks with their `Points` field.
fn landmarks() -> Vec<(BodyPoint, Field)> {
    vec![
        (BodyPoint::StanceKnee, |p| p.stance_knee),
        (BodyPoint::StanceAnkle, |p| p.stance_ankle),
        (BodyPoint::StanceHeel, |p| p.stance_heel),
        (BodyPoint::StanceToe, |p| p.stance_toe),
        (BodyPoint::SwingKnee, |p| p.swing_knee),
        (BodyPoint::SwingAnkle, |p| p.swing_ankle),
        (BodyPoint::SwingHeel, |p| p.swing_heel),
        (BodyPoint::SwingToe, |p| p.swing_toe),
    ]
}

/// Central first differences of a position map.
fn fd_jacobian(f: &dyn Fn(&Coords) -> Vector2<f64>, q: &Coords) -> nalgebra::SMatrix<f64, 2, 9> {
    let h = 1e-6;
    let mut j = nalgebra::SMatrix::<f64, 2, 9>::zeros();
    for i in 0..9 {
        let e = unit(i) * h;
        j.set_column(i, &((f(&(q + e)) - f(&(q - e))) / (2.0 * h)));
    }
    j
}

/// `d^2/dt^2 p(q + t qd)` at `t = 0` (= `Jdot qd` at `qdd = 0`): second central difference
/// with one Richardson step.
fn fd_jdot_qd(f: &dyn Fn(&Coords) -> Vector2<f64>, q: &Coords, qd: &Coords) -> Vector2<f64> {
    let d2 = |h: f64| (f(&(q + qd * h)) - f(q) * 2.0 + f(&(q - qd * h))) / (h * h);
    let h = 2e-3;
    (d2(h / 2.0) * 4.0 - d2(h)) / 3.0
}

#[test]
fn point_jacobians_and_jdot_qd_match_finite_differences() {
    let mut worst_j: f64 = 0.0;
    let mut worst_a: f64 = 0.0;
    for name in ROBOTS {
        let r = robot(name);
        let mut rng = Rng::new(12);
        for _ in 0..50 {
            let q = rng.coords(1.5);
            let qd = rng.velocity(3.0);
            let mut check = |f: &dyn Fn(&Coords) -> Vector2<f64>,
                             j: nalgebra::SMatrix<f64, 2, 9>,
                             a: Vector2<f64>,
                             what: String| {
                let ej = (j - fd_jacobian(f, &q)).abs().max();
                let ea = (a - fd_jdot_qd(f, &q, &qd)).abs().max();
                worst_j = worst_j.max(ej);
                worst_a = worst_a.max(ea);
                assert!(ej < 1e-8, "{name} {what}: J error {ej:e}");
                assert!(ea < 1e-6, "{name} {what}: Jdot qd error {ea:e}");
            };
            for (bp, field) in landmarks() {
                let f = |q: &Coords| field(&points(&r, q));
                check(
                    &f,
                    point_jacobian(&r, &q, bp),
                    point_jdot_qd(&r, &q, &qd, bp),
                    format!("{bp:?}"),
                );
            }
            let js = link_com_jacobians(&r, &q);
            let accs = link_com_jdot_qd(&r, &q, &qd);
            for k in 0..7 {
                let f = |q: &Coords| link_coms(&r, q)[k];
                check(&f, js[k], accs[k], format!("{:?} com", Segment::ALL[k]));
            }
            let f = |q: &Coords| points(&r, q).com;
            check(
                &f,
                com_jacobian(&r, &q),
                com_jdot_qd(&r, &q, &qd),
                "com".into(),
            );
        }
    }
    println!("max |J - FD| = {worst_j:e}, max |Jdot qd - FD| = {worst_a:e}");
}

fn ssp_phi(r: &Robot, q: &Coords) -> nalgebra::Vector3<f64> {
    let p = points(r, q);
    nalgebra::Vector3::new(p.stance_heel.y, p.stance_toe.y, p.stance_toe.x)
}

fn dsp_phi(r: &Robot, q: &Coords) -> nalgebra::Vector4<f64> {
    let p = points(r, q);
    nalgebra::Vector4::new(
        p.stance_toe.x,
        p.stance_toe.y,
        p.swing_heel.x,
        p.swing_heel.y,
    )
}

#[test]
fn contact_jacobians_match_finite_differences_of_the_constraints() {
    let h = 1e-6;
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        let mut rng = Rng::new(13);
        let mut qs = vec![gait_like(&model)];
        qs.extend((0..40).map(|_| rng.coords(1.2)));
        for q in qs {
            let qd = rng.velocity(3.0);
            let js = jacobian_ssp(&r, &q);
            let jd = jacobian_dsp(&r, &q);
            for i in 0..9 {
                let e = unit(i) * h;
                let cs = (ssp_phi(&r, &(q + e)) - ssp_phi(&r, &(q - e))) / (2.0 * h);
                let cd = (dsp_phi(&r, &(q + e)) - dsp_phi(&r, &(q - e))) / (2.0 * h);
                assert!(
                    (js.column(i) - cs).abs().max() < 1e-8,
                    "{name}: SSP J column {i}"
                );
                assert!(
                    (jd.column(i) - cd).abs().max() < 1e-8,
                    "{name}: DSP J column {i}"
                );
            }
            let d2s = |t: f64| {
                (ssp_phi(&r, &(q + qd * t)) - ssp_phi(&r, &q) * 2.0 + ssp_phi(&r, &(q - qd * t)))
                    / (t * t)
            };
            let d2d = |t: f64| {
                (dsp_phi(&r, &(q + qd * t)) - dsp_phi(&r, &q) * 2.0 + dsp_phi(&r, &(q - qd * t)))
                    / (t * t)
            };
            let t = 2e-3;
            let fs = (d2s(t / 2.0) * 4.0 - d2s(t)) / 3.0;
            let fd = (d2d(t / 2.0) * 4.0 - d2d(t)) / 3.0;
            let es = (jdot_qd_ssp(&r, &q, &qd) - fs).abs().max();
            let ed = (jdot_qd_dsp(&r, &q, &qd) - fd).abs().max();
            assert!(es < 1e-6, "{name}: SSP Jdot qd error {es:e}");
            assert!(ed < 1e-6, "{name}: DSP Jdot qd error {ed:e}");
        }
    }
}
