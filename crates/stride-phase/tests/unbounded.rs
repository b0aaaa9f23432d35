//! Steps that no constraint limits: both solvers report where and in which direction the
//! solution reaches the bounds of the regions, instead of a step time of the box; a region
//! unbounded above whose bound the profile never reaches keeps its true answer.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{rel, Field};
use stride_phase::{
    solve, solve_reachability, Boundary, NiOptions, Outcome, ReachOptions, Unbounded,
};
use stride_polygon::{Direction, RegionBounds};

fn ni(
    field: &Field,
    boundary: Boundary,
    bounds: RegionBounds,
) -> Outcome<stride_phase::MinimumTimeProfile> {
    let opts = NiOptions::default()
        .with_boundary(boundary)
        .with_bounds(bounds);
    solve(field, &opts).unwrap().outcome
}

fn reach(
    field: &Field,
    boundary: Boundary,
    bounds: RegionBounds,
) -> Outcome<stride_phase::ReachabilityProfile> {
    let opts = ReachOptions::default()
        .with_boundary(boundary)
        .with_bounds(bounds);
    solve_reachability(field, &opts).unwrap()
}

fn point_mass(force: f64) -> Field {
    Field::new(&[])
        .a_max(0, move |_| force)
        .a_min(0, move |_| -force)
}

/// Both solvers say `expected` (`s` to `1e-9`).
fn both_unbounded(field: &Field, boundary: Boundary, bounds: RegionBounds, expected: Unbounded) {
    let got = [
        ni(field, boundary, bounds).unbounded().copied(),
        reach(field, boundary, bounds).unbounded().copied(),
    ];
    for u in got {
        let u = u.unwrap_or_else(|| panic!("not unbounded, expected {expected:?}"));
        assert_eq!(u.direction, expected.direction);
        assert!((u.s - expected.s).abs() < 1e-9, "{u:?}");
    }
}

#[test]
fn a_periodic_step_with_no_speed_limit_is_unbounded_above() {
    // Without the check the box gave T = 1e-3 at sdot = 1e3.
    let unbounded = Unbounded {
        s: 0.0,
        direction: Direction::SpeedAbove,
    };
    both_unbounded(
        &Field::new(&[]),
        Boundary::Periodic,
        RegionBounds::default(),
        unbounded,
    );
    both_unbounded(
        &point_mass(1.0),
        Boundary::Periodic,
        RegionBounds::default(),
        unbounded,
    );
}

#[test]
fn an_acceleration_beyond_the_bounds_is_unbounded_unless_they_are_raised() {
    // |sddot| <= 3e6 from rest to rest: the default box (1e6) gave T = 2.0e-3.
    let field = point_mass(3.0e6);
    let expected = Unbounded {
        s: 0.0,
        direction: Direction::AccelerationAbove,
    };
    both_unbounded(
        &field,
        Boundary::RestToRest,
        RegionBounds::default(),
        expected,
    );
    let wide = RegionBounds::new(1.0e7, 1.0e7).unwrap();
    let exact = 2.0 / 3.0e6f64.sqrt();
    let t_ni = ni(&field, Boundary::RestToRest, wide)
        .feasible()
        .unwrap()
        .step_time;
    let t_r = reach(&field, Boundary::RestToRest, wide)
        .feasible()
        .unwrap()
        .step_time;
    assert!(
        rel(t_ni, exact) < 1e-9 && rel(t_r, exact) < 1e-9,
        "{t_ni} {t_r}"
    );
}

#[test]
fn an_unbounded_region_whose_bound_is_never_reached_keeps_its_answer() {
    // Rest to rest under |sddot| <= 1: T = 2 whatever the box; the largest end speeds are
    // the box's, hence infinite.
    let field = point_mass(1.0);
    for bounds in [
        RegionBounds::default(),
        RegionBounds::new(10.0, 3.0).unwrap(),
    ] {
        let step = ni(&field, Boundary::RestToRest, bounds);
        let step = step.feasible().unwrap();
        assert!(rel(step.step_time, 2.0) < 1e-12);
        assert_eq!(
            (step.sdot_i_max, step.sdot_f_max),
            (f64::INFINITY, f64::INFINITY)
        );
        let r = reach(&field, Boundary::RestToRest, bounds);
        let r = r.feasible().unwrap();
        assert!(rel(r.step_time, 2.0) < 1e-9);
        assert_eq!((r.sdot_i_max, r.sdot_f_max), (f64::INFINITY, f64::INFINITY));
    }
    // A peak speed b = 1 above the bound b <= 0.9: the profile reaches it.
    let low = RegionBounds::new(10.0, 0.9).unwrap();
    let expected = Unbounded {
        s: 0.45,
        direction: Direction::SpeedAbove,
    };
    let got = ni(&field, Boundary::RestToRest, low);
    let got = got.unbounded().unwrap();
    assert_eq!(got.direction, expected.direction);
    assert!((got.s - expected.s).abs() < 1e-9, "{got:?}");
    let got = reach(&field, Boundary::RestToRest, low);
    let got = got.unbounded().unwrap();
    assert_eq!(got.direction, expected.direction);
    assert!((got.s - expected.s).abs() <= 1.0 / 2000.0, "{got:?}");
}

#[test]
fn a_speed_limit_with_no_acceleration_limit() {
    // Periodic: cruising at the cap is a true answer (T = 1 / sqrt(c)).
    let c: f64 = 0.5;
    let field = Field::new(&[]).cap(0, move |_| c);
    let bounds = RegionBounds::default();
    let t = ni(&field, Boundary::Periodic, bounds)
        .feasible()
        .unwrap()
        .step_time;
    assert!(rel(t, 1.0 / c.sqrt()) < 1e-12);
    let t = reach(&field, Boundary::Periodic, bounds)
        .feasible()
        .unwrap()
        .step_time;
    assert!(rel(t, 1.0 / c.sqrt()) < 1e-9);
    // From rest the start needs an unbounded acceleration: the NI profile rides a = 1e6, the
    // reachability profile jumps to the cap over the first interval (without the check its
    // step time, 1.4284 at N = 200 and 1.4144 at 20000, only tends to the infimum 1.4142).
    let expected = Unbounded {
        s: 0.0,
        direction: Direction::AccelerationAbove,
    };
    both_unbounded(&field, Boundary::RestToRest, bounds, expected);
    // With a <= 1 but no limit on braking: the stop at s = 1 is a jump.
    let field = Field::new(&[]).cap(0, move |_| c).a_max(1, |_| 1.0);
    let got = ni(&field, Boundary::RestToRest, bounds);
    let got = got.unbounded().unwrap();
    assert_eq!(got.direction, Direction::AccelerationBelow);
    assert!(got.s > 1.0 - 1e-6, "{got:?}");
    let got = reach(&field, Boundary::RestToRest, bounds);
    let got = got.unbounded().unwrap();
    assert_eq!(got.direction, Direction::AccelerationBelow);
    assert_eq!(got.s, 1.0 - 1.0 / 2000.0);
}

/// A region that a constraint puts wholly beyond the bounds (a speed floor `sdot^2 >= 2`
/// above `b_bound = 1`, or an acceleration floor `sddot >= 2` beyond `a_bound = 1`) is empty
/// within them only because of the box: both solvers say unbounded there, in the direction
/// of the edge it lies beyond, instead of infeasible. With bounds that hold the region, the
/// band `2 <= sdot^2 <= 5` gives its true answer (the periodic step at the cap:
/// `T = 1 / sqrt(5)`).
#[test]
fn a_region_wholly_beyond_the_bounds_is_unbounded_not_infeasible() {
    let floor = point_mass(1.0).floor(1, |_| 2.0).cap(2, |_| 5.0);
    let low = RegionBounds::new(10.0, 1.0).unwrap();
    both_unbounded(
        &floor,
        Boundary::Periodic,
        low,
        Unbounded {
            s: 0.0,
            direction: Direction::SpeedAbove,
        },
    );
    let t = ni(
        &floor,
        Boundary::Periodic,
        RegionBounds::new(10.0, 10.0).unwrap(),
    );
    let t = t.feasible().map(|p| p.step_time).unwrap();
    assert!(rel(t, 0.2_f64.sqrt()) < 1e-9, "{t}");
    let pushed = Field::new(&[]).a_max(0, |_| 3.0).a_min(0, |_| 2.0);
    both_unbounded(
        &pushed,
        Boundary::Periodic,
        RegionBounds::new(1.0, 100.0).unwrap(),
        Unbounded {
            s: 0.0,
            direction: Direction::AccelerationAbove,
        },
    );
}
