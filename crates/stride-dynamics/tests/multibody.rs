//! The generic multibody dynamics (`stride_dynamics::multibody`) against the hand-written
//! 7-link model on random states, and on every tree file against the independent model of
//! tests/common/tree.rs: `M` as the Hessian of the kinetic energy, `h` as the Euler-Lagrange
//! terms, Jacobians and `Jdot qd` by dual numbers and finite differences, and energy
//! conservation of a passive simulation.

// Test helpers panic on failure by design.
#![allow(clippy::unwrap_used)]

mod common;

use common::tree::Tree;
use common::{data_path, robot, Rng, ROBOTS};
use nalgebra::{DMatrix, DVector, Matrix2xX, SMatrix, Vector2};
use stride_dynamics::actuation::actuation_matrix;
use stride_dynamics::bias::bias;
use stride_dynamics::contact::{jacobian_dsp, jacobian_ssp, jdot_qd_dsp, jdot_qd_ssp};
use stride_dynamics::inertia::mass_matrix;
use stride_dynamics::{Coords, Data, Description, Model};

/// The tree files of data/robots.
const TREES: [&str; 3] = ["table2_tree.json", "table3_tree.json", "rabbit.json"];

fn tree_model(name: &str) -> Model {
    let d = Description::from_path(std::path::Path::new(&data_path(name))).unwrap();
    Model::new(&d).unwrap()
}

/// `max |a - b| / max(1, max |b|)` over the entries of two arrays of the same size.
fn scaled<'a>(a: impl IntoIterator<Item = &'a f64>, b: impl IntoIterator<Item = &'a f64>) -> f64 {
    let (a, b): (Vec<f64>, Vec<f64>) = (
        a.into_iter().copied().collect(),
        b.into_iter().copied().collect(),
    );
    assert_eq!(a.len(), b.len());
    let diff = a
        .iter()
        .zip(&b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    diff / b.iter().fold(1.0_f64, |m, y| m.max(y.abs()))
}

/// Rows `(contact, axis)` of the generic contact Jacobians and `Jdot qd`, axis 0 = x, 1 = z.
fn contact_rows(
    model: &Model,
    data: &Data,
    qd: &[f64],
    rows: &[(&str, usize)],
) -> (DMatrix<f64>, DVector<f64>) {
    let mut j = Matrix2xX::zeros(model.dof());
    let mut out = DMatrix::zeros(rows.len(), model.dof());
    let mut acc = DVector::zeros(rows.len());
    for (r, &(name, axis)) in rows.iter().enumerate() {
        let c = model.contact_index(name).unwrap();
        model.contact_jacobian(data, c, &mut j);
        out.row_mut(r).copy_from(&j.row(axis));
        acc[r] = model.contact_jdot_qd(data, c, qd)[axis];
    }
    (out, acc)
}

const SSP: [(&str, usize); 3] = [("stance_heel", 1), ("stance_toe", 1), ("stance_toe", 0)];
const DSP: [(&str, usize); 4] = [
    ("stance_toe", 0),
    ("stance_toe", 1),
    ("swing_heel", 0),
    ("swing_heel", 1),
];

fn dyn_of<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

/// The worst scaled differences of M, h, B, the SSP and DSP Jacobians and `Jdot qd`.
fn worst_against_hand_written(
    model: &Model,
    r: &stride_dynamics::Robot,
    seed: u64,
    n: usize,
) -> [f64; 5] {
    let mut data = Data::new(model);
    let mut rng = Rng::new(seed);
    let mut worst = [0.0_f64; 5];
    assert_eq!(
        scaled(model.actuation_matrix(), &dyn_of(&actuation_matrix())),
        0.0
    );
    for _ in 0..n {
        let (q, qd): (Coords, Coords) = (rng.coords(1.5), rng.velocity(3.0));
        let m = model.mass_matrix(&mut data, q.as_slice()).clone();
        worst[0] = worst[0].max(scaled(&m, &dyn_of(&mass_matrix(r, &q))));
        let h = model.bias(&mut data, q.as_slice(), qd.as_slice()).clone();
        worst[1] = worst[1].max(scaled(&h, &dyn_of(&bias(r, &q, &qd))));
        let (js, as_) = contact_rows(model, &data, qd.as_slice(), &SSP);
        let (jd, ad) = contact_rows(model, &data, qd.as_slice(), &DSP);
        worst[2] = worst[2].max(scaled(&js, &dyn_of(&jacobian_ssp(r, &q))));
        worst[2] = worst[2].max(scaled(&jd, &dyn_of(&jacobian_dsp(r, &q))));
        worst[3] = worst[3].max(scaled(&as_, &dyn_of(&jdot_qd_ssp(r, &q, &qd))));
        worst[3] = worst[3].max(scaled(&ad, &dyn_of(&jdot_qd_dsp(r, &q, &qd))));
        let com = stride_dynamics::kinematics::com(r, &q);
        worst[4] = worst[4].max(scaled(&model.com(&data), &com));
    }
    worst
}

#[test]
fn the_generic_model_equals_the_hand_written_one() {
    let cases = [
        ("table2.json", "table2.json"),
        ("table3.json", "table3.json"),
        ("table2_sole_com.json", "table2_sole_com.json"),
        ("table2_tree.json", "table2.json"),
        ("table3_tree.json", "table3.json"),
    ];
    for (k, (file, hand)) in cases.iter().enumerate() {
        let model = tree_model(file);
        let worst = worst_against_hand_written(&model, &robot(hand), 10 + k as u64, 500);
        println!(
            "{file} vs hand-written {hand}: max scaled |dM| {:.1e}, |dh| {:.1e}, |dJ| {:.1e}, \
             |dJdot qd| {:.1e}, |dcom| {:.1e}",
            worst[0], worst[1], worst[2], worst[3], worst[4]
        );
        for (what, w) in ["M", "h", "J", "Jdot qd", "com"].iter().zip(worst) {
            assert!(w < 1e-12, "{file}: {what} differs by {w:e} (scaled)");
        }
    }
}

#[test]
fn a_seven_link_file_and_its_tree_file_read_into_the_same_model() {
    assert_eq!(ROBOTS.len(), 3);
    for (old, tree) in [
        ("table2.json", "table2_tree.json"),
        ("table3.json", "table3_tree.json"),
    ] {
        let read = |f: &str| Description::from_path(std::path::Path::new(&data_path(f))).unwrap();
        let (mut a, b) = (read(old), read(tree));
        assert_ne!(a.name, b.name);
        a.name.clone_from(&b.name);
        assert_eq!(a, b, "{old} and {tree}");
        assert_eq!(Model::new(&a).unwrap(), Model::new(&b).unwrap());
        assert_eq!(Model::from_robot(&robot(old)).unwrap().dof(), 9);
    }
}

/// Random states of a tree: angles in [-1.2, 1.2], base near (0, 0.8), rates in [-3, 3].
fn tree_samples(tree: &Tree, n: usize, seed: u64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = Rng::new(seed);
    let dof = tree.dof();
    (0..n)
        .map(|_| {
            let mut q: Vec<f64> = (0..dof).map(|_| rng.range(-1.2, 1.2)).collect();
            q[dof - 2] = rng.range(-0.5, 0.5);
            q[dof - 1] = rng.range(0.5, 1.0);
            let qd = (0..dof).map(|_| rng.range(-3.0, 3.0)).collect();
            (q, qd)
        })
        .collect()
}

#[test]
fn mass_matrix_is_the_hessian_of_the_independent_kinetic_energy() {
    for name in TREES {
        let (model, tree) = (tree_model(name), Tree::load(name));
        let mut data = Data::new(&model);
        let mut worst: f64 = 0.0;
        for (q, qd) in tree_samples(&tree, 50, 21) {
            let m = model.mass_matrix(&mut data, &q).clone();
            assert_eq!(m, m.transpose(), "{name}: M not symmetric");
            assert!(
                m.clone().cholesky().is_some(),
                "{name}: M not positive definite"
            );
            worst = worst.max(scaled(&m, &tree.mass_matrix(&q)));
            let t =
                0.5 * DVector::from_column_slice(&qd).dot(&(&m * DVector::from_column_slice(&qd)));
            let t_lib = model.kinetic_energy(&mut data, &q, &qd);
            assert!(
                (t - t_lib).abs() < 1e-12 * (1.0 + t),
                "{name}: kinetic energy"
            );
            model.kinematics(&mut data, &q);
            let v = tree.potential(&q);
            assert!((model.potential_energy(&data) - v).abs() < 1e-12 * (1.0 + v.abs()));
        }
        println!("{name}: max scaled |M - Hessian(T)| = {worst:.1e}");
        assert!(worst < 1e-12, "{name}: |M - Hessian(T)| = {worst:e}");
    }
}

#[test]
fn bias_equals_the_euler_lagrange_terms_of_the_independent_energies() {
    for name in TREES {
        let (model, tree) = (tree_model(name), Tree::load(name));
        let mut data = Data::new(&model);
        let mut worst: f64 = 0.0;
        for (q, qd) in tree_samples(&tree, 30, 22) {
            let h = model.bias(&mut data, &q, &qd).clone();
            let el = tree.euler_lagrange(&q, &qd, 1e-5);
            worst = worst.max(scaled(&h, &el));
            // Inverse dynamics is M qdd + h, and without gravity M qdd + C qd.
            let qdd: Vec<f64> = qd.iter().map(|v| 0.7 * v - 0.3).collect();
            let m = model.mass_matrix(&mut data, &q).clone();
            let want = &m * DVector::from_column_slice(&qdd) + &h;
            let got = model
                .inverse_dynamics(&mut data, &q, &qd, Some(&qdd), true)
                .clone();
            assert!(scaled(&got, &want) < 1e-12, "{name}: inverse dynamics");
            let zero = vec![0.0; q.len()];
            let g = model.bias(&mut data, &q, &zero).clone();
            let no_g = model
                .inverse_dynamics(&mut data, &q, &qd, Some(&qdd), false)
                .clone();
            assert!(
                scaled(&no_g, &(want - g)) < 1e-12,
                "{name}: inverse dynamics without gravity"
            );
        }
        println!("{name}: max scaled |h - Euler-Lagrange(FD)| = {worst:.1e}");
        assert!(worst < 1e-6, "{name}: |h - EL| = {worst:e}");
    }
}

#[test]
fn the_actuation_matrix_maps_torques_to_the_work_on_the_joint_angles() {
    for name in TREES {
        let (model, tree) = (tree_model(name), Tree::load(name));
        let b = model.actuation_matrix();
        assert_eq!(b.ncols(), tree.actuators.len());
        for (col, &(link, sign)) in tree.actuators.iter().enumerate() {
            let parent = tree.links[link].parent.unwrap();
            for row in 0..model.dof() {
                let want = if row == link {
                    sign
                } else if row == parent {
                    -sign
                } else {
                    0.0
                };
                assert_eq!(b[(row, col)], want, "{name}: B[{row}, {col}]");
            }
        }
    }
}

#[test]
fn contact_jacobians_and_jdot_qd_agree_with_dual_numbers_and_finite_differences() {
    let h = 1e-6;
    for name in TREES {
        let (model, tree) = (tree_model(name), Tree::load(name));
        let mut data = Data::new(&model);
        let mut j = Matrix2xX::zeros(model.dof());
        let (mut worst_j, mut worst_fd, mut worst_a): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for (q, qd) in tree_samples(&tree, 50, 23) {
            model.kinematics(&mut data, &q);
            for c in 0..model.contacts().len() {
                let p = model.contact_position(&data, c);
                assert!((p - tree.contact(&q, c)).amax() < 1e-14, "{name}: position");
                model.contact_jacobian(&data, c, &mut j);
                for i in 0..model.dof() {
                    let mut e = vec![0.0; model.dof()];
                    e[i] = 1.0;
                    let exact = tree.contact_velocity(&q, &e, c);
                    worst_j = worst_j.max((j.column(i) - exact).amax());
                    let shifted = |s: f64| {
                        let mut x = q.clone();
                        x[i] += s;
                        tree.contact(&x, c)
                    };
                    let fd: Vector2<f64> = (shifted(h) - shifted(-h)) / (2.0 * h);
                    worst_fd = worst_fd.max((j.column(i) - fd).amax());
                }
                // Jdot qd = d/dt (J qd) at qdd = 0: the velocity along qd, differentiated.
                let eps = 1e-5;
                let moved =
                    |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + s * b).collect() };
                let fd = (tree.contact_velocity(&moved(eps), &qd, c)
                    - tree.contact_velocity(&moved(-eps), &qd, c))
                    / (2.0 * eps);
                let a = model.contact_jdot_qd(&data, c, &qd);
                worst_a = worst_a.max((a - fd).amax() / (1.0 + fd.amax()));
            }
        }
        println!(
            "{name}: max |J - J(dual)| = {worst_j:.1e}, |J - J(FD)| = {worst_fd:.1e}, scaled |Jdot qd - FD| = {worst_a:.1e}"
        );
        assert!(worst_j < 1e-14, "{name}: J vs dual numbers {worst_j:e}");
        assert!(worst_fd < 1e-8, "{name}: J vs FD {worst_fd:e}");
        assert!(worst_a < 1e-7, "{name}: Jdot qd vs FD {worst_a:e}");
    }
}

/// Passive flight `qdd = -M^-1 h` by RK4 for `duration` with step `dt`: the largest
/// `|E - E0|` over the run, relative to the largest kinetic energy.
fn energy_drift(
    model: &Model,
    tree: &Tree,
    q0: &[f64],
    qd0: &[f64],
    dt: f64,
    duration: f64,
) -> f64 {
    let mut data = Data::new(model);
    let n = model.dof();
    let mut accel = |q: &DVector<f64>, qd: &DVector<f64>| {
        let h = model.bias(&mut data, q.as_slice(), qd.as_slice()).clone();
        let m = model.mass_matrix(&mut data, q.as_slice()).clone();
        m.cholesky().unwrap().solve(&(-h))
    };
    let (mut q, mut qd) = (
        DVector::from_column_slice(q0),
        DVector::from_column_slice(qd0),
    );
    let energy = |q: &DVector<f64>, qd: &DVector<f64>| {
        tree.kinetic(q.as_slice(), qd.as_slice()) + tree.potential(q.as_slice())
    };
    let e0 = energy(&q, &qd);
    let (mut drift, mut scale): (f64, f64) = (0.0, tree.kinetic(q0, qd0));
    let steps = (duration / dt).round() as usize;
    assert_eq!(q.len(), n);
    for _ in 0..steps {
        let k1v = accel(&q, &qd);
        let k1q = qd.clone();
        let k2q = &qd + &k1v * (dt / 2.0);
        let k2v = accel(&(&q + &k1q * (dt / 2.0)), &k2q);
        let k3q = &qd + &k2v * (dt / 2.0);
        let k3v = accel(&(&q + &k2q * (dt / 2.0)), &k3q);
        let k4q = &qd + &k3v * dt;
        let k4v = accel(&(&q + &k3q * dt), &k4q);
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
        qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
        scale = scale.max(tree.kinetic(q.as_slice(), qd.as_slice()));
        drift = drift.max((energy(&q, &qd) - e0).abs());
    }
    drift / scale
}

#[test]
fn a_passive_simulation_conserves_energy_with_the_fourth_order_drift_of_rk4() {
    for name in TREES {
        let (model, tree) = (tree_model(name), Tree::load(name));
        let (q, qd) = tree_samples(&tree, 1, 24).remove(0);
        // Steps large enough that the truncation error, not round-off (about 1e-14 of the
        // energy), sets the drift at the smallest one; were it round-off, the ratios would
        // not be 16.
        let drifts: Vec<f64> = [8e-3, 4e-3, 2e-3]
            .iter()
            .map(|&dt| energy_drift(&model, &tree, &q, &qd, dt, 1.0))
            .collect();
        let ratios = [drifts[0] / drifts[1], drifts[1] / drifts[2]];
        println!(
            "{name}: energy drift over 1 s at dt 8, 4, 2 ms: {:.2e}, {:.2e}, {:.2e} (ratios {:.1}, {:.1}; dt^4 gives 16)",
            drifts[0], drifts[1], drifts[2], ratios[0], ratios[1]
        );
        assert!(
            drifts[2] < 1e-8,
            "{name}: drift {:e} at dt = 2 ms",
            drifts[2]
        );
        for r in ratios {
            assert!(
                (12.0..21.0).contains(&r),
                "{name}: halving dt divides the drift by {r}, not about 16"
            );
        }
    }
}

#[test]
fn path_dynamics_and_the_combined_evaluation_equal_the_hand_written_ones() {
    let mut worst: f64 = 0.0;
    for (k, name) in ROBOTS.iter().enumerate() {
        let r = robot(name);
        let model = Model::from_robot(&r).unwrap();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(30 + k as u64);
        for _ in 0..200 {
            let (q, dq, ddq): (Coords, Coords, Coords) =
                (rng.coords(1.5), rng.velocity(3.0), rng.velocity(3.0));
            model.path_dynamics(&mut data, q.as_slice(), dq.as_slice(), ddq.as_slice());
            let p = stride_dynamics::PathDynamics::new(&r, &q, &dq, &ddq);
            let (c, d, e) = data.path_terms();
            for (got, want) in [(c, p.c), (d, p.d), (e, p.e)] {
                worst = worst.max(scaled(got, &dyn_of(&want)));
            }
            model.dynamics(&mut data, q.as_slice(), dq.as_slice());
            let eom = stride_dynamics::EquationsOfMotion::new(&r, &q, &dq);
            worst = worst.max(scaled(data.mass_matrix(), &dyn_of(&eom.mass_matrix)));
            worst = worst.max(scaled(data.generalized_forces(), &dyn_of(&eom.bias())));
        }
    }
    println!("max scaled difference of c, d, e, M, h from the hand-written: {worst:.1e}");
    assert!(worst < 1e-12, "{worst:e}");
}
