//! Example 1's printed trajectories, Eqs 33-38, against the pattern computed from the exact
//! Table I expressions.
//!
//! The paper prints three or four significant digits. Tolerance for a printed coefficient:
//! one unit of its last printed digit, since the paper both rounds (13.18359 -> 13.184) and
//! truncates (1687.5 -> 1687). Eq 38's coefficients were computed from rounded inputs
//! (`d = -0.167`) and are very sensitive to them (the leading coefficient of the first cubic
//! moves by 0.024 when `d` moves by 0.0005), so Eq 38 is compared in height over the swing,
//! to 2 mm (docs/model.md).
#![allow(clippy::unwrap_used)] // tests may unwrap (common rules)

mod common;

use common::{example1, grid};
use stride_gait::Polynomial;

/// One unit of the last digit of a number printed with `decimals` decimals.
fn unit(decimals: i32) -> f64 {
    10f64.powi(-decimals)
}

fn compare(name: &str, computed: &[f64], printed: &[(f64, i32)]) {
    for (k, (&c, &(p, decimals))) in computed.iter().zip(printed).enumerate() {
        println!("{name}: coefficient {k}: computed {c:>12.6}, printed {p:>10}");
        assert!(
            (c - p).abs() <= unit(decimals),
            "{name} coefficient {k}: computed {c}, printed {p}"
        );
    }
}

#[test]
fn eq33_hip_position() {
    let (_, _, pattern) = example1();
    let x = pattern.trajectories().x.coefficients;
    compare("Eq 33 x(s) [1, s]", &x[..2], &[(-0.196, 3), (0.45, 2)]);
}

#[test]
fn eq34_hip_height() {
    let (_, _, pattern) = example1();
    let t = pattern.trajectories();
    let (ssp, dsp) = (t.z_ssp, t.z_dsp);
    compare(
        "Eq 34 SSP [origin, H_max, alpha]",
        &[ssp.origin, ssp.coefficients[0], ssp.coefficients[2]],
        &[(0.4, 1), (0.596, 3), (-0.1, 1)],
    );
    compare(
        "Eq 34 DSP [origin, H_min, beta]",
        &[dsp.origin, dsp.coefficients[0], dsp.coefficients[2]],
        &[(0.9, 1), (0.576, 3), (0.4, 1)],
    );
    for p in [ssp, dsp] {
        assert_eq!(p.coefficients[1], 0.0);
        assert!(p.coefficients[3..].iter().all(|&c| c == 0.0));
    }
}

/// Coefficients of a DSP polynomial in powers of `(s - 0.8)`, the form of Eqs 35-36.
fn about_s_c(p: &Polynomial) -> [f64; 6] {
    assert!((p.origin - 0.8).abs() < 1e-15);
    p.coefficients
}

#[test]
fn eq35_rear_foot_angle() {
    let (_, _, pattern) = example1();
    let c = about_s_c(&pattern.trajectories().q1_dsp);
    compare(
        "Eq 35 q1 DSP [1 .. (s-0.8)^5]",
        &c,
        &[
            (0.0, 3),
            (0.0, 3),
            (0.0, 3),
            (225.0, 0),
            (-1687.0, 0),
            (3375.0, 0),
        ],
    );
}

#[test]
fn eq36_swing_foot_angle() {
    let (_, _, pattern) = example1();
    let t = pattern.trajectories();
    compare(
        "Eq 36 q7 SSP [1 .. s^5]",
        &t.q7_ssp.monomial_coefficients(),
        &[
            (0.18, 2),
            (0.0, 3),
            (0.0, 3),
            (-7.031, 3),
            (13.184, 3),
            (-6.592, 3),
        ],
    );
    compare(
        "Eq 36 q7 DSP [1 .. (s-0.8)^5]",
        &about_s_c(&t.q7_dsp),
        &[
            (-0.18, 2),
            (0.0, 3),
            (0.0, 3),
            (225.0, 0),
            (-1687.0, 0),
            (3375.0, 0),
        ],
    );
}

#[test]
fn eq37_swing_ankle_position() {
    let (_, _, pattern) = example1();
    compare(
        "Eq 37 x_a SSP [1 .. s^5]",
        &pattern.trajectories().x_a.monomial_coefficients(),
        &[
            (-0.430, 3),
            (0.0, 3),
            (0.0, 3),
            (16.806, 3),
            (-31.512, 3),
            (15.756, 3),
        ],
    );
}

#[test]
fn eq38_swing_ankle_height_within_two_millimetres() {
    let (_, _, pattern) = example1();
    let t = pattern.trajectories();
    // Printed Eq 38: [x^3, x^2, x, 1] for x_a <= -0.167 and for x_a > -0.167.
    let rise = [2.982, 1.145, 0.133, 0.204];
    let fall = [0.194, -0.253, -0.101, 0.190];
    for (name, p, printed) in [("rise", t.z_a_rise, rise), ("fall", t.z_a_fall, fall)] {
        let m = p.monomial_coefficients();
        println!(
            "Eq 38 {name} [x^3, x^2, x, 1]: computed [{:.4}, {:.4}, {:.4}, {:.4}], printed {printed:?}",
            m[3], m[2], m[1], m[0]
        );
    }
    let printed = |x: f64| {
        let c = if x <= -0.167 { rise } else { fall };
        ((c[0] * x + c[1]) * x + c[2]) * x + c[3]
    };
    let s_c = pattern.s_c();
    let mut worst = (0.0_f64, 0.0);
    for s in grid(0.0, s_c, 2000) {
        let x_a = t.x_a.jet(s).value;
        let error = pattern.swing_ankle_height(x_a).value - printed(x_a);
        if error.abs() > worst.0.abs() {
            worst = (error, x_a);
        }
    }
    println!(
        "Eq 38: largest height difference {:.3} mm at x_a = {:.4} m",
        worst.0 * 1e3,
        worst.1
    );
    assert!(
        worst.0.abs() < 2e-3,
        "Eq 38 differs by {} m at x_a = {}",
        worst.0,
        worst.1
    );
}
