//! A point mass moved a distance `L` along a line from rest to rest with `|x''| <= a`: the
//! fastest motion accelerates fully for half the way and brakes for the other half, in
//! `T = 2 sqrt(L / a)` (the closed form this example checks the NI solver against).
//!
//! With the path `x = L s`, `x'' = L sddot`, so the only constraint is the row
//! `-a <= L sddot <= a`: `c = L`, `d = 0`, `e = 0`.
//!
//! Run: `cargo run --release --example point_mass`; exits with an error if the answer is
//! off by more than `1e-9` (relative).

use std::convert::Infallible;

use stride_phase::fields::FnField;
use stride_phase::prelude::*;

/// Distance (m).
const LENGTH: f64 = 2.0;
/// Acceleration limit (m/s^2).
const ACCEL: f64 = 0.5;
/// Largest admissible relative difference from the closed form.
const TOLERANCE: f64 = 1.0e-9;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let field = FnField::new(|_s: f64, _side: Side| {
        Ok::<_, Infallible>(SerialRows {
            c: vec![LENGTH],
            d: vec![0.0],
            e: vec![0.0],
            lo: vec![-ACCEL],
            hi: vec![ACCEL],
        })
    });
    let plane = solve(
        &field,
        &NiOptions::default().with_boundary(Boundary::RestToRest),
    )?;
    let Outcome::Feasible(profile) = plane.outcome else {
        return Err(format!("no motion found: {:?}", plane.outcome).into());
    };
    let exact = 2.0 * (LENGTH / ACCEL).sqrt();
    let error = (profile.step_time - exact).abs() / exact;
    println!(
        "point mass, L = {LENGTH} m, |a| <= {ACCEL} m/s^2, rest to rest: T = {:.12} s, \
         closed form 2 sqrt(L / a) = {exact:.12} s, relative difference {error:.1e}",
        profile.step_time
    );
    if error > TOLERANCE {
        return Err(format!("relative difference {error:.1e} > {TOLERANCE:.0e}").into());
    }
    Ok(())
}
