//! A pendulum swung from rest at `theta0` to rest at `theta1` under a torque limit
//! `|tau| <= tau_max`, with `m l^2 theta'' + m g l sin(theta) = tau`.
//!
//! Along the path `theta = theta0 + (theta1 - theta0) s` the torque is the row
//! `tau = m l^2 dtheta sddot + m g l sin(theta(s))` (`c = m l^2 dtheta`, `d = 0`,
//! `e = m g l sin(theta)`), solved by the NI solver.
//!
//! Reference, computed here independently of the solver: with `tau_max > m g l` the
//! fastest motion is full torque then full braking. The energy integrals give the speed of
//! each: `theta'^2 / 2 = k (theta - theta0) + (g / l) (cos theta - cos theta0)` accelerating
//! and `k (theta1 - theta) + (g / l) (cos theta - cos theta1)` braking, `k = tau_max / (m l^2)`;
//! they meet at the switch (bisection), and `T = integral dtheta / theta'` by the composite
//! midpoint rule after `theta = a + (b - a) (1 - cos phi) / 2`, which removes the
//! inverse square root at the ends at rest.
//!
//! Run: `cargo run --release --example pendulum`; exits with an error if the answer is off by
//! more than `1e-6` (relative).

use std::convert::Infallible;
use std::f64::consts::PI;

use stride_phase::fields::FnField;
use stride_phase::prelude::*;

/// Mass (kg).
const MASS: f64 = 1.0;
/// Length (m).
const LENGTH: f64 = 1.0;
/// Gravity (m/s^2).
const G: f64 = 9.81;
/// Start angle from hanging down (rad).
const THETA0: f64 = 0.0;
/// End angle (rad).
const THETA1: f64 = 2.0;
/// Torque limit (N m): 1.5 times the largest gravity torque, so full braking always brakes.
const TAU_MAX: f64 = 1.5 * MASS * G * LENGTH;
/// Largest admissible relative difference from the reference.
const TOLERANCE: f64 = 1.0e-6;

/// `theta'^2 / 2` accelerating from rest at `THETA0` with full torque.
fn accelerating(theta: f64) -> f64 {
    let k = TAU_MAX / (MASS * LENGTH * LENGTH);
    k * (theta - THETA0) + G / LENGTH * (theta.cos() - THETA0.cos())
}

/// `theta'^2 / 2` braking with full torque to rest at `THETA1`.
fn braking(theta: f64) -> f64 {
    let k = TAU_MAX / (MASS * LENGTH * LENGTH);
    k * (THETA1 - theta) + G / LENGTH * (theta.cos() - THETA1.cos())
}

/// `integral_a^b dtheta / sqrt(2 e(theta))` with `e` zero at most at `a` or `b`: after
/// `theta = a + (b - a) (1 - cos phi) / 2` the integrand is smooth on `[0, pi]`, summed by
/// the composite midpoint rule (which never evaluates the ends).
fn time(e: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let n = 200_000;
    let h = PI / n as f64;
    (0..n)
        .map(|i| {
            let phi = (i as f64 + 0.5) * h;
            let theta = a + (b - a) * (1.0 - phi.cos()) / 2.0;
            (b - a) * phi.sin() / 2.0 / (2.0 * e(theta)).sqrt()
        })
        .sum::<f64>()
        * h
}

/// The reference time: the switch by bisection, then the two quadratures.
fn reference() -> f64 {
    let (mut lo, mut hi) = (THETA0, THETA1);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if accelerating(mid) < braking(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let switch = 0.5 * (lo + hi);
    time(accelerating, THETA0, switch) + time(braking, switch, THETA1)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dtheta = THETA1 - THETA0;
    let field = FnField::new(move |s: f64, _side: Side| {
        let theta = THETA0 + dtheta * s;
        Ok::<_, Infallible>(SerialRows {
            c: vec![MASS * LENGTH * LENGTH * dtheta],
            d: vec![0.0],
            e: vec![MASS * G * LENGTH * theta.sin()],
            lo: vec![-TAU_MAX],
            hi: vec![TAU_MAX],
        })
    });
    let plane = solve(
        &field,
        &NiOptions::default().with_boundary(Boundary::RestToRest),
    )?;
    let Outcome::Feasible(profile) = plane.outcome else {
        return Err(format!("no motion found: {:?}", plane.outcome).into());
    };
    let exact = reference();
    let error = (profile.step_time - exact).abs() / exact;
    println!(
        "pendulum, {THETA0} -> {THETA1} rad, |tau| <= {TAU_MAX:.3} N m, rest to rest: \
         T = {:.9} s, energy-integral reference {exact:.9} s, relative difference {error:.1e}",
        profile.step_time
    );
    if error > TOLERANCE {
        return Err(format!("relative difference {error:.1e} > {TOLERANCE:.0e}").into());
    }
    Ok(())
}
