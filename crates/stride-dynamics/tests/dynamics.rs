//! M, H and G against an independent model (tests/common): Hessian and Euler-Lagrange terms
//! by finite differences of independently written energies, and passive flight.

// Test helpers panic on failure by design.
#![allow(clippy::unwrap_used)]

mod common;

use common::{gait_like, robot, Model, Rng, ROBOTS};
use stride_dynamics::bias::{bias, gravity, velocity_terms};
use stride_dynamics::energy::{kinetic_energy, potential_energy};
use stride_dynamics::inertia::mass_matrix;
use stride_dynamics::kinematics::{com_jacobian, com_jdot_qd};
use stride_dynamics::{Coords, EquationsOfMotion, MassMatrix};

fn unit(i: usize) -> Coords {
    let mut e = Coords::zeros();
    e[i] = 1.0;
    e
}

/// Sample configurations: random ones and the walking-like posture.
fn samples(model: &Model, n: usize, seed: u64) -> Vec<(Coords, Coords)> {
    let mut rng = Rng::new(seed);
    let mut out = vec![(gait_like(model), rng.velocity(2.0))];
    for _ in 0..n {
        out.push((rng.coords(1.5), rng.velocity(3.0)));
    }
    out
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        for (q, _) in samples(&model, 200, 1) {
            let m = mass_matrix(&r, &q);
            let asym = (m - m.transpose()).abs().max();
            assert!(asym == 0.0, "{name}: M not symmetric ({asym:e})");
            let eig = m.symmetric_eigenvalues();
            let min = eig.min();
            assert!(
                min > 1e-4,
                "{name}: smallest eigenvalue {min:e} at q = {q:?}"
            );
            assert!(m.cholesky().is_some());
        }
    }
}

#[test]
fn mass_matrix_is_the_hessian_of_the_independent_kinetic_energy() {
    let mut worst: f64 = 0.0;
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        for (q, _) in samples(&model, 30, 2) {
            let m = mass_matrix(&r, &q);
            // T is quadratic in qd: the polarisation identity with unit steps is exact.
            let t = |v: Coords| model.kinetic(&q, &v);
            let h = MassMatrix::from_fn(|i, j| {
                let (ei, ej) = (unit(i), unit(j));
                (t(ei + ej) - t(ei - ej) - t(ej - ei) + t(-ei - ej)) / 4.0
            });
            let err = (m - h).abs().max();
            worst = worst.max(err);
            assert!(
                err < 1e-12 * (1.0 + m.abs().max()),
                "{name}: |M - Hess T| = {err:e}"
            );
        }
    }
    println!("max |M - Hessian(T)| = {worst:e}");
}

#[test]
fn gravity_is_the_gradient_of_the_independent_potential() {
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        for (q, _) in samples(&model, 30, 3) {
            let g = gravity(&r, &q);
            let fd = Coords::from_fn(|i, _| {
                let e = unit(i) * h;
                (model.potential(&(q + e)) - model.potential(&(q - e))) / (2.0 * h)
            });
            let err = (g - fd).abs().max();
            worst = worst.max(err);
            assert!(err < 1e-6, "{name}: |G - grad V| = {err:e}");
        }
    }
    println!("max |G - grad V| = {worst:e}");
}

/// `d/dt(∂T/∂qd) - ∂T/∂q + ∂V/∂q` at `qdd = 0` by central differences of the independent
/// energies. `∂T/∂qd` is exact with unit steps (T is quadratic in qd).
fn euler_lagrange(model: &Model, q: &Coords, qd: &Coords, h: f64) -> Coords {
    let p = |q: &Coords, i: usize| {
        let e = unit(i);
        (model.kinetic(q, &(qd + e)) - model.kinetic(q, &(qd - e))) / 2.0
    };
    Coords::from_fn(|i, _| {
        let dp_dt = (p(&(q + qd * h), i) - p(&(q - qd * h), i)) / (2.0 * h);
        let e = unit(i) * h;
        let dt_dq = (model.kinetic(&(q + e), qd) - model.kinetic(&(q - e), qd)) / (2.0 * h);
        let dv_dq = (model.potential(&(q + e)) - model.potential(&(q - e))) / (2.0 * h);
        dp_dt - dt_dq + dv_dq
    })
}

#[test]
fn bias_equals_the_euler_lagrange_terms_of_the_independent_energies() {
    let mut worst: f64 = 0.0;
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        for (q, qd) in samples(&model, 30, 4) {
            let h_lib = bias(&r, &q, &qd);
            let h_fd = euler_lagrange(&model, &q, &qd, 1e-5);
            let err = (h_lib - h_fd).abs().max();
            worst = worst.max(err);
            assert!(
                err < 1e-6 * (1.0 + h_lib.abs().max()),
                "{name}: |H - EL| = {err:e} (|H| = {:e})",
                h_lib.abs().max()
            );
            // H = C qd + G, and C qd is quadratic in qd.
            let c = velocity_terms(&r, &q, &qd);
            assert!((h_lib - c - gravity(&r, &q)).abs().max() < 1e-12);
            let c2 = velocity_terms(&r, &q, &(qd * 2.0));
            assert!((c2 - c * 4.0).abs().max() < 1e-9 * (1.0 + c.abs().max()));
        }
    }
    println!("max |H - Euler-Lagrange(FD)| = {worst:e}");
}

#[test]
fn library_energies_agree_with_the_independent_ones() {
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        for (q, qd) in samples(&model, 20, 5) {
            let t = model.kinetic(&q, &qd);
            let v = model.potential(&q);
            assert!((kinetic_energy(&r, &q, &qd) - t).abs() < 1e-11 * (1.0 + t));
            assert!((potential_energy(&r, &q) - v).abs() < 1e-11 * (1.0 + v.abs()));
        }
    }
}

/// Passive flight: `qdd = -M^-1 H`.
fn flight_acceleration(r: &stride_dynamics::Robot, q: &Coords, qd: &Coords) -> Coords {
    let m = mass_matrix(r, q);
    m.cholesky().unwrap().solve(&(-bias(r, q, qd)))
}

#[test]
fn passive_flight_conserves_energy_and_momenta() {
    let dt = 1e-4;
    let steps = 10_000; // 1 s
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        let mut rng = Rng::new(6);
        let mut q = gait_like(&model);
        let mut qd = rng.velocity(3.0);
        let e0 = model.kinetic(&q, &qd) + model.potential(&q);
        let (p0, l0) = model.momenta(&q, &qd);
        let mt = model.total_mass();
        let mut scale: f64 = model.kinetic(&q, &qd);
        let (mut de, mut dp, mut dl): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for k in 1..=steps {
            let k1v = flight_acceleration(&r, &q, &qd);
            let k1q = qd;
            let k2v = flight_acceleration(&r, &(q + k1q * (dt / 2.0)), &(qd + k1v * (dt / 2.0)));
            let k2q = qd + k1v * (dt / 2.0);
            let k3v = flight_acceleration(&r, &(q + k2q * (dt / 2.0)), &(qd + k2v * (dt / 2.0)));
            let k3q = qd + k2v * (dt / 2.0);
            let k4v = flight_acceleration(&r, &(q + k3q * dt), &(qd + k3v * dt));
            let k4q = qd + k3v * dt;
            q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
            qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);

            let t = model.kinetic(&q, &qd);
            scale = scale.max(t);
            de = de.max((t + model.potential(&q) - e0).abs());
            let (p, l) = model.momenta(&q, &qd);
            let time = k as f64 * dt;
            dp = dp
                .max((p.0 - p0.0).abs())
                .max((p.1 - (p0.1 - mt * model.g * time)).abs());
            dl = dl.max((l - l0).abs());
        }
        let rel = de / scale;
        println!(
            "{name}: flight 1 s, dt {dt}: max |dE|/max T = {rel:e}, max |dP| = {dp:e}, max |dL| = {dl:e}"
        );
        assert!(rel < 1e-8, "{name}: energy drift {rel:e}");
        assert!(dp < 1e-8 * mt * model.g, "{name}: momentum drift {dp:e}");
        assert!(
            dl < 1e-8 * (1.0 + l0.abs()),
            "{name}: angular momentum drift {dl:e}"
        );
    }
}

#[test]
fn without_torques_or_contacts_the_centre_of_mass_falls_freely() {
    for name in ROBOTS {
        let r = robot(name);
        let model = Model::load(name);
        for (q, qd) in samples(&model, 30, 7) {
            let qdd = flight_acceleration(&r, &q, &qd);
            let a = com_jacobian(&r, &q) * qdd + com_jdot_qd(&r, &q, &qd);
            assert!(a.x.abs() < 1e-9, "{name}: COM x acceleration {:e}", a.x);
            assert!(
                (a.y + model.g).abs() < 1e-9,
                "{name}: COM z acceleration {}",
                a.y
            );
        }
    }
}

#[test]
fn equations_of_motion_bundle_the_separate_terms() {
    let r = robot("table3.json");
    let model = Model::load("table3.json");
    for (q, qd) in samples(&model, 10, 8) {
        let eom = EquationsOfMotion::new(&r, &q, &qd);
        assert_eq!(eom.mass_matrix, mass_matrix(&r, &q));
        assert_eq!(eom.velocity_terms, velocity_terms(&r, &q, &qd));
        assert_eq!(eom.gravity, gravity(&r, &q));
        assert_eq!(eom.bias(), bias(&r, &q, &qd));
    }
}
