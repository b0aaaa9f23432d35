//! Both solvers against closed-form minimum times on non-biped problems.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{before, bisect, integrate, linear_time, rel, upper, Field};
use stride_phase::{
    solve, solve_reachability, Boundary, Control, CriticalKind, MinimumTimeProfile, NiOptions,
    ReachOptions, ReachabilityProfile,
};

fn ni(field: &Field, boundary: Boundary) -> MinimumTimeProfile {
    let opts = NiOptions::default().with_boundary(boundary);
    let plane = solve(field, &opts).unwrap();
    match plane.outcome.feasible() {
        Some(step) => step.clone(),
        None => panic!("infeasible: {:?}", plane.outcome.infeasible()),
    }
}

fn reach(field: &Field, boundary: Boundary, intervals: usize) -> ReachabilityProfile {
    let opts = ReachOptions::default()
        .with_intervals(intervals)
        .with_boundary(boundary);
    match solve_reachability(field, &opts).unwrap() {
        stride_phase::Outcome::Feasible(step) => step,
        other => panic!("reachability: {other:?}"),
    }
}

/// Checks both solvers against `exact` and prints the errors.
fn check_time(
    name: &str,
    field: &Field,
    boundary: Boundary,
    exact: f64,
) -> (MinimumTimeProfile, ReachabilityProfile) {
    let step = ni(field, boundary);
    let r = reach(field, boundary, 4000);
    let (e_ni, e_r) = (rel(step.step_time, exact), rel(r.step_time, exact));
    println!(
        "{name}: exact T = {exact:.12}, NI {:.12} (rel err {e_ni:.2e}), reachability(4000) {:.12} \
         (rel err {e_r:.2e}), NI vs reachability {:.2e}",
        step.step_time,
        r.step_time,
        rel(r.step_time, step.step_time)
    );
    assert!(e_ni < 1e-8, "{name}: NI error {e_ni:e}");
    assert!(e_r < 1e-6, "{name}: reachability error {e_r:e}");
    (step, r)
}

/// A point mass on a line `x = s`: `|a| <= force`, `b <= cap`.
fn point_mass(force: f64, cap: f64) -> Field {
    Field::new(&[])
        .a_max(0, move |_| force)
        .a_min(0, move |_| -force)
        .cap(1, move |_| cap)
}

#[test]
fn point_mass_rest_to_rest_bang_coast_bang() {
    let (f, c): (f64, f64) = (1.5, 0.5);
    let exact = 2.0 * c.sqrt() / f + (1.0 - c / f) / c.sqrt();
    let (step, _) = check_time(
        "point mass, capped",
        &point_mass(f, c),
        Boundary::RestToRest,
        exact,
    );
    let s1 = c / (2.0 * f);
    assert_eq!(step.switch_points.len(), 2, "{:?}", step.switch_points);
    assert!((step.switch_points[0].s - s1).abs() < 1e-9);
    assert!((step.switch_points[1].s - (1.0 - s1)).abs() < 1e-9);
    assert!((step.switch_points[0].sdot - c.sqrt()).abs() < 1e-9);
    assert!(step.sdot_start.abs() < 1e-12 && step.sdot_end.abs() < 1e-12);
    let controls: Vec<Control> = step.samples.iter().map(|p| p.control).collect();
    assert_eq!(controls.first(), Some(&Control::MaxAcceleration));
    assert_eq!(controls.last(), Some(&Control::MinAcceleration));
    assert!(controls.contains(&Control::FollowBoundary));
    // The saturated constraint: the force bound, then the speed cap, then the force bound.
    assert_eq!(step.samples[1].saturated, upper(0));
    assert_eq!(step.samples[step.samples.len() / 2].saturated, upper(1));
}

#[test]
fn point_mass_rest_to_rest_bang_bang() {
    let f: f64 = 2.0;
    let exact = 2.0 / f.sqrt();
    let (step, r) = check_time(
        "point mass, uncapped",
        &point_mass(f, 10.0),
        Boundary::RestToRest,
        exact,
    );
    assert_eq!(step.switch_points.len(), 1);
    assert!((step.switch_points[0].s - 0.5).abs() < 1e-9);
    assert!((step.switch_points[0].sdot - f.sqrt()).abs() < 1e-9);
    assert!(r.b[0] < 1e-12 && r.b[r.b.len() - 1] < 1e-11);
}

#[test]
fn point_mass_first_and_last_steps() {
    let (f, c): (f64, f64) = (1.0, 0.8);
    let field = point_mass(f, c);
    let exact = c.sqrt() / f + (1.0 - c / (2.0 * f)) / c.sqrt();
    let (from, _) = check_time("point mass, from rest", &field, Boundary::FromRest, exact);
    let (to, _) = check_time("point mass, to rest", &field, Boundary::ToRest, exact);
    assert!((from.sdot_end - c.sqrt()).abs() < 1e-12 && from.sdot_start == 0.0);
    assert!((to.sdot_start - c.sqrt()).abs() < 1e-12 && to.sdot_end.abs() < 1e-12);
    assert!(
        (from.sdot_i_max - c.sqrt()).abs() < 1e-12 && (from.sdot_f_max - c.sqrt()).abs() < 1e-12
    );
}

/// `|a| <= a_bound`, `b <= c0 + k (s - m)^2` with `k > 2 a_bound`: the speed limit can be
/// followed only near its bottom, `|s - m| <= a_bound / k`.
fn cap_dip(a_bound: f64, c0: f64, k: f64, m: f64) -> Field {
    Field::new(&[])
        .a_max(0, move |_| a_bound)
        .a_min(0, move |_| -a_bound)
        .cap(1, move |s| c0 + k * (s - m) * (s - m))
}

#[test]
fn periodic_speed_limit_with_a_dip() {
    let (a, c0, k, m): (f64, f64, f64, f64) = (1.0, 1.0, 8.0, 0.4);
    let (sa, sb) = (m - a / k, m + a / k);
    let c_t = c0 + a * a / k;
    let u0 = c_t + 2.0 * a * sa;
    let u1 = c_t + 2.0 * a * (1.0 - sb);
    let w = u0.min(u1);
    // The end branch `b = w + 2 a (1 - s)` meets the forward branch `c_t + 2 a (s - sb)`.
    let sx = (w + 2.0 * a + 2.0 * a * sb - c_t) / (4.0 * a);
    let bx = w + 2.0 * a * (1.0 - sx);
    let arc = 2.0 / k.sqrt() * (a / (k * c0).sqrt()).asinh();
    let exact = linear_time(0.0, u0, sa, c_t)
        + arc
        + linear_time(sb, c_t, sx, bx)
        + linear_time(sx, bx, 1.0, w);
    let field = cap_dip(a, c0, k, m);
    let (step, r) = check_time(
        "speed limit with a dip, periodic",
        &field,
        Boundary::Periodic,
        exact,
    );
    assert!((step.sdot_i_max - u0.sqrt()).abs() < 1e-9);
    assert!((step.sdot_f_max - u1.sqrt()).abs() < 1e-9);
    assert!((step.sdot_start - w.sqrt()).abs() < 1e-9 && (step.sdot_end - w.sqrt()).abs() < 1e-9);
    let sw: Vec<f64> = step.switch_points.iter().map(|p| p.s).collect();
    assert_eq!(sw.len(), 3, "{sw:?}");
    for (x, y) in sw.iter().zip([sa, sb, sx]) {
        assert!((x - y).abs() < 1e-9, "switch at {x}, expected {y}");
    }
    let plane = solve(&field, &NiOptions::default()).unwrap();
    let tangents: Vec<f64> = plane
        .critical_points
        .iter()
        .filter(|c| c.kind == CriticalKind::Tangent)
        .map(|c| c.s)
        .collect();
    assert_eq!(tangents.len(), 2, "{:?}", plane.critical_points);
    assert!((tangents[0] - sa).abs() < 1e-8 && (tangents[1] - sb).abs() < 1e-8);
    assert!(rel(r.sdot_i_max, u0.sqrt()) < 1e-3 && rel(r.sdot_f_max, u1.sqrt()) < 1e-3);
}

/// A "tent" `b <= c(s) - alpha |a|` with `c = c0 + k (s - m)^2`: the top is the vertex
/// `(0, c)`, `a_max = (c - b) / alpha`, so the branches solve linear ODEs in closed form.
struct Tent {
    alpha: f64,
    c0: f64,
    k: f64,
    m: f64,
}

impl Tent {
    fn c(&self, s: f64) -> f64 {
        self.c0 + self.k * (s - self.m).powi(2)
    }
    fn field(&self) -> Field {
        let (alpha, c0, k, m) = (self.alpha, self.c0, self.k, self.m);
        let c = move |s: f64| c0 + k * (s - m) * (s - m);
        Field::new(&[])
            .row(upper(0), move |s, _| Some((alpha, 1.0, c(s))))
            .row(upper(1), move |s, _| Some((-alpha, 1.0, c(s))))
    }
    /// Forward (`a_max`) through `(s0, b0)`: `b = c - (alpha/2) c' + (alpha^2/4) c'' + K e^{-2 (s - s0)/alpha}`.
    fn forward(&self, s0: f64, b0: f64) -> impl Fn(f64) -> f64 + '_ {
        let p = move |s: f64| {
            self.c(s) - 0.5 * self.alpha * 2.0 * self.k * (s - self.m)
                + 0.25 * self.alpha.powi(2) * 2.0 * self.k
        };
        let kk = b0 - p(s0);
        move |s| p(s) + kk * (-2.0 * (s - s0) / self.alpha).exp()
    }
    /// Backward (`a_min`) through `(s0, b0)`.
    fn backward(&self, s0: f64, b0: f64) -> impl Fn(f64) -> f64 + '_ {
        let q = move |s: f64| {
            self.c(s)
                + 0.5 * self.alpha * 2.0 * self.k * (s - self.m)
                + 0.25 * self.alpha.powi(2) * 2.0 * self.k
        };
        let kk = b0 - q(s0);
        move |s| q(s) + kk * (2.0 * (s - s0) / self.alpha).exp()
    }
}

#[test]
fn periodic_tent_with_a_tangent_point() {
    let tent = Tent {
        alpha: 0.5,
        c0: 1.0,
        k: 3.0,
        m: 0.4,
    };
    let up = tent.forward(tent.m, tent.c0);
    let down = tent.backward(tent.m, tent.c0);
    let (u0, u1) = (down(0.0), up(1.0));
    assert!(u0 < u1);
    let w = u0;
    let end = tent.backward(1.0, w);
    let sx = bisect(&|s| end(s) - up(s), tent.m, 1.0);
    let inv =
        |f: &dyn Fn(f64) -> f64, a: f64, b: f64| integrate(&|s| 1.0 / f(s).sqrt(), a, b, 1e-14);
    let exact = inv(&down, 0.0, tent.m) + inv(&up, tent.m, sx) + inv(&end, sx, 1.0);
    let field = tent.field();
    let (step, _) = check_time("tent, periodic", &field, Boundary::Periodic, exact);
    assert!(rel(step.sdot_i_max, u0.sqrt()) < 1e-9 && rel(step.sdot_f_max, u1.sqrt()) < 1e-9);
    assert_eq!(step.switch_points.len(), 2);
    assert!((step.switch_points[0].s - tent.m).abs() < 1e-8);
    assert!((step.switch_points[1].s - sx).abs() < 1e-8);
    let plane = solve(&field, &NiOptions::default()).unwrap();
    assert_eq!(
        plane.critical_points.len(),
        1,
        "{:?}",
        plane.critical_points
    );
    let cp = plane.critical_points[0];
    assert_eq!(cp.kind, CriticalKind::Tangent);
    assert!((cp.s - tent.m).abs() < 1e-8 && (cp.sdot - tent.c0.sqrt()).abs() < 1e-8);
    // f = 2 a* - b_max' = -c'(s) on the NFB samples.
    for p in plane.nfb.iter().step_by(37) {
        assert!((p.f + 2.0 * tent.k * (p.s - tent.m)).abs() < 1e-6, "{p:?}");
    }
}

/// `|a| <= 1` and `b <= c + beta (s - m) a`: the top edge tilts from the left vertex to the
/// right one at `s = m`, a convex corner of the NFB `b_max = c + beta |s - m|`, critical for
/// `beta >= 2`. The switching curve is the V `c + 2 |s - m|`; after the corner the backward
/// branch from the end saturates the tilted row, `a_min = (b - c) / (beta (s - m))`, so it
/// is `b = c + K (s - m)^(2 / beta)`.
#[test]
fn periodic_corner() {
    let (c, beta, m): (f64, f64, f64) = (1.0, 4.0, 0.45);
    let field = Field::new(&[])
        .a_max(0, |_| 1.0)
        .a_min(0, |_| -1.0)
        .row(upper(1), move |s, _| Some((-beta * (s - m), 1.0, c)));
    let (u0, u1) = (c + 2.0 * m, c + 2.0 * (1.0 - m));
    assert!(u0 < u1);
    let w = u0;
    let kk = (w - c) / (1.0 - m).powf(2.0 / beta);
    let end = move |s: f64| c + kk * (s - m).powf(2.0 / beta);
    let sx = bisect(&|s| end(s) - (c + 2.0 * (s - m)), m + 1e-9, 1.0);
    let bx = c + 2.0 * (sx - m);
    let exact = linear_time(0.0, u0, m, c)
        + linear_time(m, c, sx, bx)
        + integrate(&|s| 1.0 / end(s).sqrt(), sx, 1.0, 1e-14);
    let (step, _) = check_time("corner, periodic", &field, Boundary::Periodic, exact);
    assert!((step.switch_points[0].s - m).abs() < 1e-9);
    assert!((step.switch_points[1].s - sx).abs() < 1e-8);
    assert!((step.sdot_f_max - u1.sqrt()).abs() < 1e-9);
    let plane = solve(&field, &NiOptions::default()).unwrap();
    let corners: Vec<_> = plane
        .critical_points
        .iter()
        .filter(|p| p.kind == CriticalKind::Corner)
        .collect();
    assert_eq!(corners.len(), 1, "{:?}", plane.critical_points);
    assert!((corners[0].s - m).abs() < 1e-9 && (corners[0].sdot - c.sqrt()).abs() < 1e-9);
}

/// `|a| <= 1`, `b <= c_before` before the breakpoint and `b <= c_after` after it.
fn jump(s_c: f64, c_before: f64, c_after: f64) -> Field {
    Field::new(&[s_c])
        .a_max(0, |_| 1.0)
        .a_min(0, |_| -1.0)
        .row(upper(2), move |s, side| {
            before(s, side, s_c).then_some((0.0, 1.0, c_before))
        })
        .row(upper(3), move |s, side| {
            (!before(s, side, s_c)).then_some((0.0, 1.0, c_after))
        })
}

#[test]
fn breakpoint_with_the_limit_dropping() {
    // s_c = 0.6, 2 before, 0.6 after: the backward branch b = 1.8 - 2 s from (0.6, 0.6).
    let field = jump(0.6, 2.0, 0.6);
    let exact = linear_time(0.0, 0.0, 0.45, 0.9)
        + linear_time(0.45, 0.9, 0.6, 0.6)
        + 0.1 / 0.6f64.sqrt()
        + linear_time(0.7, 0.6, 1.0, 0.0);
    let (step, _) = check_time(
        "limit dropping at s_c, rest to rest",
        &field,
        Boundary::RestToRest,
        exact,
    );
    assert!((step.switch_points[0].s - 0.45).abs() < 1e-9);
    let exact =
        linear_time(0.0, 0.6, 0.3, 1.2) + linear_time(0.3, 1.2, 0.6, 0.6) + 0.4 / 0.6f64.sqrt();
    let (step, _) = check_time(
        "limit dropping at s_c, periodic",
        &field,
        Boundary::Periodic,
        exact,
    );
    assert!((step.sdot_i_max - 1.8f64.sqrt()).abs() < 1e-9);
    assert!((step.sdot_f_max - 0.6f64.sqrt()).abs() < 1e-9);
    let plane = solve(&field, &NiOptions::default()).unwrap();
    // Both one-sided limits of the NFB at the breakpoint are sampled.
    let at_s_c: Vec<f64> = plane
        .nfb
        .iter()
        .filter(|p| p.s == 0.6)
        .map(|p| p.b_max)
        .collect();
    assert_eq!(at_s_c.len(), 2);
    assert!((at_s_c[0] - 2.0).abs() < 1e-12 && (at_s_c[1] - 0.6).abs() < 1e-12);
    assert!(plane
        .critical_points
        .iter()
        .any(|p| p.kind == CriticalKind::Discontinuity
            && (p.s - 0.6).abs() < 1e-15
            && (p.sdot - 0.6f64.sqrt()).abs() < 1e-12));
}

/// As [`breakpoint_with_the_limit_dropping`], with a second cap before the breakpoint that
/// takes the top `5e-6` before it (`b <= 2 - 1e3 (s - s_c + 5e-6)`), closer than the
/// difference step: the top vertex at `s_c-` has no one-sided slope. The limit at `s_c`
/// (0.6) lies inside the band before it, so that slope is not needed and the breakpoint is
/// still critical (K13 of docs/robustness.md: it was skipped, and the step solved wrong).
#[test]
fn breakpoint_with_a_change_of_the_top_vertex_just_before_it() {
    let s_c = 0.6;
    let field = jump(s_c, 2.0, 0.6).row(upper(4), move |s, side| {
        before(s, side, s_c).then_some((0.0, 1.0, 2.0 - 1e3 * (s - s_c + 5e-6)))
    });
    let exact = linear_time(0.0, 0.0, 0.45, 0.9)
        + linear_time(0.45, 0.9, 0.6, 0.6)
        + 0.1 / 0.6f64.sqrt()
        + linear_time(0.7, 0.6, 1.0, 0.0);
    check_time(
        "limit dropping at s_c after a change of the top vertex, rest to rest",
        &field,
        Boundary::RestToRest,
        exact,
    );
    let plane = solve(&field, &NiOptions::default()).unwrap();
    assert!(plane
        .critical_points
        .iter()
        .any(|p| p.kind == CriticalKind::Discontinuity && p.s == s_c));
}

#[test]
fn breakpoint_with_the_limit_rising() {
    // s_c = 0.4, 0.6 before, 2 after: the forward branch b = 0.6 + 2 (s - 0.4) from (0.4, 0.6).
    let field = jump(0.4, 0.6, 2.0);
    let exact = linear_time(0.0, 0.0, 0.3, 0.6)
        + 0.1 / 0.6f64.sqrt()
        + linear_time(0.4, 0.6, 0.55, 0.9)
        + linear_time(0.55, 0.9, 1.0, 0.0);
    check_time(
        "limit rising at s_c, rest to rest",
        &field,
        Boundary::RestToRest,
        exact,
    );
}

#[test]
fn band_below_the_profile_is_harmless() {
    // b >= 0.8 - 20 (s - 0.5)^2 stays below the bang-bang profile 2 min(s, 1 - s).
    let field = point_mass(1.0, 10.0).floor(2, |s| 0.8 - 20.0 * (s - 0.5) * (s - 0.5));
    check_time("band below the profile", &field, Boundary::RestToRest, 2.0);
}

/// `a + kappa b <= q(s)` (a drag-like limit), `a >= -2`, `b <= 5`: the NFB is a source
/// everywhere, so the switching curve is the forward branch from `(0, 5)`, which ends lower
/// at `s = 1`. The paper's `v^2 = min(sdot_i, sdot_f)^2` is not periodic here (the fastest
/// trajectory from it ends lower still); the periodic step is the forced steady state of
/// `b' = 2 (q - kappa b)`, which for `q = 1 + sin(2 pi s) / 2`, `kappa = 1/2` is
/// `b_p = 2 + (sin 2 pi s - 2 pi cos 2 pi s) / (1 + 4 pi^2)`.
#[test]
fn periodic_steady_state_below_the_switching_curve() {
    use std::f64::consts::PI;
    let field = Field::new(&[])
        .row(upper(0), |s, _| {
            Some((1.0, 0.5, 1.0 + 0.5 * (2.0 * PI * s).sin()))
        })
        .a_min(1, |_| -2.0)
        .cap(2, |_| 5.0);
    let w2 = 1.0 + 4.0 * PI * PI;
    let b_p = move |s: f64| 2.0 + ((2.0 * PI * s).sin() - 2.0 * PI * (2.0 * PI * s).cos()) / w2;
    let exact = integrate(&|s| 1.0 / b_p(s).sqrt(), 0.0, 1.0, 1e-14);
    let (step, r) = check_time("steady state, periodic", &field, Boundary::Periodic, exact);
    let w = b_p(0.0);
    assert!((step.sdot_start - w.sqrt()).abs() < 1e-9 && (step.sdot_end - w.sqrt()).abs() < 1e-9);
    assert!((step.sdot_i_max - 5f64.sqrt()).abs() < 1e-12);
    let u1 = 5.0 * (-1f64).exp() + 2.0 * (1.0 - (-1f64).exp()) * (1.0 - PI / w2);
    assert!(
        (step.sdot_f_max - u1.sqrt()).abs() < 1e-9,
        "{} vs {}",
        step.sdot_f_max,
        u1.sqrt()
    );
    assert!(step.switch_points.is_empty());
    assert!(rel(r.sdot_start, w.sqrt()) < 1e-3);
}
