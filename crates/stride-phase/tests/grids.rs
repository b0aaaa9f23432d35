//! Both solvers against closed forms on every grid: 200, 1000, 2000, 4000 and 20 000
//! intervals (the NI solver with the step `1 / N`), each to `1e-6` relative.
//!
//! - A point mass on a path of length 1 under `|sddot| <= a`, rest to rest:
//!   `T = 2 sqrt(1 / a)`, for `a = 0.1, 1` and `3e6` (beyond the default bounds of the
//!   regions, so with the bounds raised to `1e7`).
//! - The same with a speed cap `sdot^2 <= c` (the trapezoid): `T = 2 sqrt(c) / a +
//!   (1 - c / a) / sqrt(c)`, with the switches at nodes of every grid (`c / (2 a) = 1/4`)
//!   and off the nodes (`c / (2 a) = 1/6`): the reachability solver's step time over an
//!   interval that holds a switch is exact for constant accelerations.
//! - A pendulum `I theta'' + m g l sin(theta) = tau`, `|tau| <= tau_max`, swung along
//!   `theta = theta_0 + Theta s` from rest to rest, against the energy integral: with
//!   `a(s)` constant in `b`, `b(s) = 2 / (I Theta) (tau_max s - (m g l / Theta)
//!   (cos theta_0 - cos theta(s)))` forward and the mirror image backward, and
//!   `T = integral ds / sqrt(b)` by adaptive quadrature after `s = s* u^2` (which removes
//!   the `1 / sqrt(s)` singularities at rest). The reachability solver imposes the torque
//!   limit at the middle of each interval with the deferred correction (docs/algorithm.md):
//!   its error is of order 2.5 (the parabola of the step time next to rest), 3.7e-7 at
//!   N = 200 and 6.7e-9 at N = 1000; without the correction (second order) it is 1.5e-6 at
//!   N = 200, which [`pendulum_without_the_deferred_correction_is_second_order`] measures.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{bisect, integrate, rel, Field};
use stride_phase::{solve, solve_reachability, Boundary, NiOptions, ReachOptions};
use stride_polygon::RegionBounds;

/// The grids of every test, in intervals.
const GRIDS: [usize; 5] = [200, 1000, 2000, 4000, 20_000];

/// The required relative accuracy.
const TOL: f64 = 1.0e-6;

/// The NI solver's step time with the step `1 / n`, rest to rest.
fn ni(field: &Field, n: usize, bounds: RegionBounds) -> f64 {
    let step = 1.0 / n as f64;
    let opts = NiOptions::default()
        .with_step(step)
        .with_derivative_step((1.0e-5f64).min(step / 10.0))
        .with_boundary(Boundary::RestToRest)
        .with_bounds(bounds);
    let plane = solve(field, &opts).unwrap();
    match plane.outcome.feasible() {
        Some(step) => step.step_time,
        None => panic!("NI at N = {n}: {:?}", plane.outcome),
    }
}

/// The reachability solver's step time on `n` intervals, rest to rest.
fn reach(field: &Field, n: usize, bounds: RegionBounds) -> f64 {
    let opts = ReachOptions::default()
        .with_intervals(n)
        .with_boundary(Boundary::RestToRest)
        .with_bounds(bounds);
    match solve_reachability(field, &opts).unwrap() {
        stride_phase::Outcome::Feasible(step) => step.step_time,
        other => panic!("reachability at N = {n}: {other:?}"),
    }
}

/// `|a| <= force`, optionally `b <= cap`.
fn point_mass(force: f64, cap: Option<f64>) -> Field {
    let field = Field::new(&[])
        .a_max(0, move |_| force)
        .a_min(0, move |_| -force);
    match cap {
        Some(c) => field.cap(1, move |_| c),
        None => field,
    }
}

/// Both solvers on every grid to [`TOL`].
fn every_grid_exact(name: &str, field: &Field, bounds: RegionBounds, exact: f64) {
    for n in GRIDS {
        let (t_ni, t_r) = (ni(field, n, bounds), reach(field, n, bounds));
        let (e_ni, e_r) = (rel(t_ni, exact), rel(t_r, exact));
        println!("{name}, N = {n}: exact {exact:.10}, NI {t_ni:.10} ({e_ni:.1e}), reachability {t_r:.10} ({e_r:.1e})");
        assert!(e_ni < TOL, "{name}: NI at N = {n}: {e_ni:e}");
        assert!(e_r < TOL, "{name}: reachability at N = {n}: {e_r:e}");
    }
}

#[test]
fn point_mass_rest_to_rest() {
    for a in [0.1, 1.0] {
        let exact = 2.0 / f64::sqrt(a);
        every_grid_exact(
            &format!("|sddot| <= {a}"),
            &point_mass(a, None),
            RegionBounds::default(),
            exact,
        );
    }
    // Beyond the default bounds (|a| <= 1e6): the bounds raised in the options.
    let a = 3.0e6;
    let bounds = RegionBounds::new(1.0e7, 1.0e7).unwrap();
    every_grid_exact(
        "|sddot| <= 3e6",
        &point_mass(a, None),
        bounds,
        2.0 / f64::sqrt(a),
    );
}

/// The trapezoid's closed form: accelerate to the cap, cruise, brake.
fn trapezoid(a: f64, c: f64) -> f64 {
    2.0 * c.sqrt() / a + (1.0 - c / a) / c.sqrt()
}

#[test]
fn point_mass_with_a_speed_cap_switching_at_nodes() {
    let (a, c) = (1.0, 0.5);
    every_grid_exact(
        "trapezoid, switches at s = 1/4, 3/4",
        &point_mass(a, Some(c)),
        RegionBounds::default(),
        trapezoid(a, c),
    );
}

#[test]
fn point_mass_with_a_speed_cap_switching_between_nodes() {
    // Switches at s = 1/6 and 5/6, between the nodes of every grid (a step time linear in
    // `b` over the interval that holds a switch was 0.5 Delta^2 off: 1.3e-5 at N = 200).
    let (a, c) = (1.5, 0.5);
    every_grid_exact(
        "trapezoid, switches at s = 1/6, 5/6",
        &point_mass(a, Some(c)),
        RegionBounds::default(),
        trapezoid(a, c),
    );
}

/// A pendulum swung from `theta_0` to `theta_1` under `|tau| <= tau_max`.
struct Pendulum {
    inertia: f64,
    mgl: f64,
    theta0: f64,
    theta1: f64,
    tau: f64,
}

impl Pendulum {
    fn span(&self) -> f64 {
        self.theta1 - self.theta0
    }

    fn theta(&self, s: f64) -> f64 {
        self.theta0 + self.span() * s
    }

    /// `tau = I Theta a + m g l sin(theta(s))` within `[-tau_max, tau_max]`.
    fn field(&self) -> Field {
        let (i, mgl, th0, big, tau) = (self.inertia, self.mgl, self.theta0, self.span(), self.tau);
        let gravity = move |s: f64| mgl * (th0 + big * s).sin();
        Field::new(&[])
            .a_max(0, move |s| (tau - gravity(s)) / (i * big))
            .a_min(0, move |s| (-tau - gravity(s)) / (i * big))
    }

    /// `b` from rest at `s = 0` under `tau = tau_max` (the energy integral).
    fn forward(&self, s: f64) -> f64 {
        let big = self.span();
        2.0 / (self.inertia * big)
            * (self.tau * s - self.mgl / big * (self.theta0.cos() - self.theta(s).cos()))
    }

    /// `b` to rest at `s = 1` under `tau = -tau_max`.
    fn backward(&self, s: f64) -> f64 {
        let big = self.span();
        2.0 / (self.inertia * big)
            * (self.tau * (1.0 - s) + self.mgl / big * (self.theta(s).cos() - self.theta1.cos()))
    }

    /// `T = integral_0^s* ds / sqrt(b_forward) + integral_s*^1 ds / sqrt(b_backward)` with
    /// `s = s* u^2` and `s = 1 - (1 - s*) u^2`: smooth integrands whose value at `u = 0` is
    /// the limit `sqrt(2 L / a_0)` of `2 L u / sqrt(2 a_0 L u^2)`.
    fn time(&self, tol: f64) -> f64 {
        let sx = bisect(&|s| self.forward(s) - self.backward(s), 1e-9, 1.0 - 1e-9);
        let big = self.span();
        let a0 = (self.tau - self.mgl * self.theta0.sin()) / (self.inertia * big);
        let a1 = (self.tau + self.mgl * self.theta1.sin()) / (self.inertia * big);
        let piece = |len: f64, a_rest: f64, b: &dyn Fn(f64) -> f64| {
            let f = |u: f64| {
                if u < 1e-9 {
                    (2.0 * len / a_rest).sqrt()
                } else {
                    2.0 * len * u / b(u).sqrt()
                }
            };
            integrate(&f, 0.0, 1.0, tol)
        };
        piece(sx, a0, &|u| self.forward(sx * u * u))
            + piece(1.0 - sx, a1, &|u| self.backward(1.0 - (1.0 - sx) * u * u))
    }
}

/// The pendulum of the tests: `I = 1`, `m g l = 9.81`, `theta` from -1 to 1.2,
/// `|tau| <= 12`.
fn swing() -> Pendulum {
    Pendulum {
        inertia: 1.0,
        mgl: 9.81,
        theta0: -1.0,
        theta1: 1.2,
        tau: 12.0,
    }
}

#[test]
fn pendulum_under_a_torque_limit() {
    let p = swing();
    let exact = p.time(1e-13);
    // The quadrature against a coarser tolerance of its own.
    let coarse = p.time(1e-11);
    println!("pendulum: T = {exact:.14} (quadrature to 1e-13; to 1e-11: {coarse:.14})");
    assert!(rel(coarse, exact) < 1e-10);
    every_grid_exact("pendulum", &p.field(), RegionBounds::default(), exact);
}

/// The pendulum of [`pendulum_under_a_torque_limit`] without the deferred correction: the
/// implicit midpoint rule, second order, its measured order within 0.3 of 2 from N = 200
/// to 4000 (against `2 N`), and within [`TOL`] from N = 1000 on.
#[test]
fn pendulum_without_the_deferred_correction_is_second_order() {
    let p = swing();
    let exact = p.time(1e-13);
    let time = |n: usize| {
        let opts = ReachOptions::default()
            .with_intervals(n)
            .with_boundary(Boundary::RestToRest)
            .with_deferred_correction(false);
        match solve_reachability(&p.field(), &opts).unwrap() {
            stride_phase::Outcome::Feasible(step) => step.step_time,
            other => panic!("reachability at N = {n}: {other:?}"),
        }
    };
    for n in [200, 1000, 2000, 4000] {
        let (e1, e2) = (rel(time(n), exact), rel(time(2 * n), exact));
        let order = (e1 / e2).log2();
        println!("pendulum without the correction, N = {n}: error {e1:.2e}, order {order:.3}");
        assert!((order - 2.0).abs() < 0.3, "order {order} at N = {n}");
        if n >= 1000 {
            assert!(e1 < TOL, "N = {n}: {e1:e}");
        }
    }
}
