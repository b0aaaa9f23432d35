//! A planar two-link arm moved from rest to rest along a straight line in joint space,
//! `q(s) = q0 + s dq`, under torque limits `|tau_i| <= tau_max_i`, against gravity.
//!
//! With `M(q) q'' + C(q, q') q' + G(q) = tau`, `q' = dq sdot` and `q'' = dq sddot`, each joint
//! is one row `tau_i = c_i sddot + d_i sdot^2 + e_i` with `c = M dq`, `d = C(q, dq) dq` and
//! `e = G(q)`: serial rows, solved by the NI solver.
//!
//! Reference: the independent reachability solver on fine grids. Its discretisation is first
//! order in the interval length, so the grids of 16000 and 32000 intervals are extrapolated
//! (Richardson: `2 T(32000) - T(16000)`).
//!
//! Run: `cargo run --release --example two_link_arm`; exits with an error if the answers
//! differ by more than `1e-5` (relative).

use std::convert::Infallible;

use stride_phase::fields::FnField;
use stride_phase::prelude::*;

/// Masses of the links (kg).
const MASS: [f64; 2] = [1.0, 1.0];
/// Lengths of the links (m).
const LENGTH: [f64; 2] = [1.0, 1.0];
/// Distances of the centres of mass from the joints (m).
const CENTRE: [f64; 2] = [0.5, 0.5];
/// Moments of inertia about the centres of mass (kg m^2): uniform rods.
const INERTIA: [f64; 2] = [1.0 / 12.0, 1.0 / 12.0];
/// Gravity (m/s^2).
const G: f64 = 9.81;
/// Torque limits (N m).
const TAU_MAX: [f64; 2] = [30.0, 15.0];
/// Start and end joint angles (rad; `q1` from the horizontal, `q2` relative to link 1).
const Q0: [f64; 2] = [-std::f64::consts::FRAC_PI_2, 0.0];
/// End joint angles (rad).
const Q1: [f64; 2] = [0.0, std::f64::consts::FRAC_PI_2];
/// Largest admissible relative difference between the two solvers.
const TOLERANCE: f64 = 1.0e-5;

/// The rows `c sddot + d sdot^2 + e` of the two joint torques at `s`.
fn rows(s: f64) -> SerialRows {
    let dq = [Q1[0] - Q0[0], Q1[1] - Q0[1]];
    let q = [Q0[0] + s * dq[0], Q0[1] + s * dq[1]];
    let (m, l, r, i) = (MASS, LENGTH, CENTRE, INERTIA);
    let m22 = m[1] * r[1] * r[1] + i[1];
    let m12 = m22 + m[1] * l[0] * r[1] * q[1].cos();
    let m11 =
        m[0] * r[0] * r[0] + i[0] + m[1] * (l[0] * l[0] + 2.0 * l[0] * r[1] * q[1].cos()) + m22;
    let h = m[1] * l[0] * r[1] * q[1].sin();
    let g2 = m[1] * r[1] * G * (q[0] + q[1]).cos();
    let g1 = (m[0] * r[0] + m[1] * l[0]) * G * q[0].cos() + g2;
    SerialRows {
        c: vec![m11 * dq[0] + m12 * dq[1], m12 * dq[0] + m22 * dq[1]],
        d: vec![
            -h * (2.0 * dq[0] * dq[1] + dq[1] * dq[1]),
            h * dq[0] * dq[0],
        ],
        e: vec![g1, g2],
        lo: vec![-TAU_MAX[0], -TAU_MAX[1]],
        hi: vec![TAU_MAX[0], TAU_MAX[1]],
    }
}

/// The reachability solver's time on `intervals` grid intervals.
fn reachability_time(
    field: &impl RegionField,
    intervals: usize,
) -> Result<f64, Box<dyn std::error::Error>> {
    let opts = ReachOptions::default()
        .with_intervals(intervals)
        .with_boundary(Boundary::RestToRest);
    match solve_reachability(field, &opts)? {
        Outcome::Feasible(profile) => Ok(profile.step_time),
        other => Err(format!("reachability: no motion found: {other:?}").into()),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let field = FnField::new(|s: f64, _side: Side| Ok::<_, Infallible>(rows(s)));
    let plane = solve(
        &field,
        &NiOptions::default().with_boundary(Boundary::RestToRest),
    )?;
    let Outcome::Feasible(profile) = plane.outcome else {
        return Err(format!("no motion found: {:?}", plane.outcome).into());
    };
    let (coarse, fine) = (
        reachability_time(&field, 16_000)?,
        reachability_time(&field, 32_000)?,
    );
    let reference = 2.0 * fine - coarse;
    let error = (profile.step_time - reference).abs() / reference;
    println!(
        "two-link arm, {Q0:.3?} -> {Q1:.3?} rad, |tau| <= {TAU_MAX:?} N m, rest to rest: \
         NI T = {:.9} s, reachability {coarse:.9} s (16000), {fine:.9} s (32000), \
         extrapolated {reference:.9} s, relative difference {error:.1e}",
        profile.step_time
    );
    if error > TOLERANCE {
        return Err(format!("relative difference {error:.1e} > {TOLERANCE:.0e}").into());
    }
    Ok(())
}
