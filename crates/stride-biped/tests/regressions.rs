//! Steps the robustness suite (`tests/robustness.rs`, docs/robustness.md) once found the NI
//! solver or the export failing on, each solved end to end and certified (`Status::Ok`: the
//! exact check, the independent check of the export, and the reachability solver
//! extrapolated to a zero grid interval, `(4 T(2N) - T(N)) / 3`, within 0.2 %), or, if
//! infeasible,
//! with the reachability solver finding no step either.
//! The robots and gaits are in `tests/cases/` (`caseN` is case `N` of the default seed).

#![allow(clippy::unwrap_used)]

use std::path::Path;

use stride_biped::{
    solve_step, BipedField, CrossCheck, Solution, SolveOptions, Status, Step, Verification,
};
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_phase::{solve_reachability, CriticalKind, ReachOptions};

fn case(name: &str) -> Step {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/cases"));
    let robot = Robot::from_path(&dir.join(format!("{name}.robot.json"))).unwrap();
    let gait = Gait::from_path(&dir.join(format!("{name}.gait.json"))).unwrap();
    Step::new(robot, gait).unwrap()
}

/// `name` solved with the default options (every check of the certification).
fn solved(name: &str) -> Solution {
    solve_step(&case(name), &SolveOptions::default()).unwrap()
}

/// Solves `name` and requires it certified: the exact check within `1e-6`, the independent
/// check, and the reachability solver extrapolated to a zero grid interval within 0.2 %.
fn certified(name: &str) -> Solution {
    let sol = solved(name);
    let s = &sol.summary;
    assert_eq!(
        s.status,
        Status::Ok,
        "{:?} {:?} {:?} {:?}",
        s.max_violation,
        s.verification.as_ref().map(|v| &v.equations_of_motion),
        s.cross_check,
        s.infeasible
    );
    sol
}

/// [`certified`], with the cross-check's agreement returned.
fn solves_and_agrees(name: &str) -> f64 {
    match certified(name).summary.cross_check {
        Some(CrossCheck::Agree { relative, .. }) => relative,
        other => panic!("{other:?}"),
    }
}

/// K2 of docs/robustness.md: Table II with shorter legs. The top vertex of the region
/// changes at a corner of the NFB (s = 0.535) where the edge below it is nearly horizontal,
/// so the backward branch from the corner hugs the NFB through a stiff stretch; integrated
/// on the grid alone it left the band at once and the switching curve had a gap.
#[test]
fn corner_with_a_nearly_horizontal_edge_below_it() {
    solves_and_agrees("k2");
}

/// A new constraint cuts the top just before a corner, both within one sample interval:
/// the corner was looked for between the wrong two vertices.
#[test]
fn constraint_cutting_the_top_next_to_a_corner() {
    solves_and_agrees("case3701");
}

/// A corner where the vertex taking the top is born (two vertices merge) inside the same
/// sample interval: the two vertices never coexist at the samples. The NI solver finds the
/// corner (the exact check passes and the cross-check agrees), but at the default step next
/// to the corner `a_min` rises 13 % within `5e-5` of `s`, and the exported rows, from the
/// solver's nodes, left an unexplained residual of about 0.06 in the independent check (the
/// near-corner class of docs/robustness.md). Solved again with a halved NI step, as
/// `solve_step` does when a check fails, the step is certified.
#[test]
fn corner_where_the_new_top_vertex_is_born() {
    let mut coarse = SolveOptions::default();
    coarse.certify.refinements = 0;
    let first = solve_step(&case("case7952"), &coarse).unwrap().summary;
    assert_eq!(
        first.status,
        Status::CheckFailed {
            which: stride_biped::Check::IndependentCheck
        }
    );
    let sol = certified("case7952");
    assert!(
        sol.summary.ni_step < first.ni_step,
        "{}",
        sol.summary.ni_step
    );
    let (t0, t1) = (first.step_time_s.unwrap(), sol.summary.step_time_s.unwrap());
    assert!((t1 - t0).abs() <= 1e-3 * t0, "{t0} {t1}");
}

/// The export's re-integration of the backward branch into that corner (16 equal RK4 steps)
/// overshot the NFB just before it, where no effort is admissible: a row with the stance knee
/// torque 3.8e-4 over its limit. Steps that end above the band are halved, so every exported
/// row keeps its limits (the equations of motion there are still not certified: the
/// extremal acceleration changes by 13 % within 5e-5 of `s`, which the rows do not resolve).
#[test]
fn reintegration_into_a_corner_stays_below_the_nfb() {
    let v = independent("case7952");
    assert!(v.torque_limits.max <= 1.0e-9, "{:?}", v.torque_limits);
    assert!(v.friction.max <= 1.0e-9, "{:?}", v.friction);
    assert!(v.normal_forces.max <= 1.0e-9, "{:?}", v.normal_forces);
}

/// A tangent point within the error of the samples' slope difference of a sample: located
/// on the wrong side, the forward branch from it crossed the NFB within 3e-7 in `s`.
#[test]
fn tangent_point_next_to_a_sample() {
    solves_and_agrees("case5910");
}

/// The band closes between two samples, right after a change of the top vertex: the step
/// is infeasible (an empty region), as the reachability solver finds too.
#[test]
fn band_closing_between_samples() {
    let sol = solved("case4289");
    assert_eq!(sol.summary.status, Status::Infeasible);
    assert_eq!(
        sol.summary.cross_check,
        Some(CrossCheck::BothInfeasible { grid: 2000 })
    );
    let inf = sol.summary.infeasible.unwrap();
    assert_eq!(inf.reason, "empty_region");
    assert!((inf.s - 0.58757).abs() < 1e-4, "{}", inf.s);
}

/// K3 of docs/robustness.md: the forward branch from a corner started with the slope of the
/// edge's far end, and its interpolant over the first step rose above the NFB (the exact
/// check found the stance hip torque 5.9e-4 over its limit there); the backward branch into
/// the corner oscillated between the accelerations of a narrow slice.
#[test]
fn interpolant_from_a_corner_stays_admissible() {
    solves_and_agrees("case6827");
}

/// The independent check (`stride verify`'s) of the exported time series of `name`.
fn independent(name: &str) -> Verification {
    solved(name).summary.verification.unwrap()
}

/// A change of the saturated constraint between edges that do not meet at both ends of the
/// step (case 127, `s = 0.0245`): stepped over, it left the worst row of the independent
/// check at 1.2e-3, over its threshold. Located by bisection, with the row repeated in the
/// export, the step is certified.
#[test]
fn kink_between_edges_that_meet_inside_the_step_is_certified() {
    let v = independent("case127");
    assert!(v.passed, "{:?}", v.equations_of_motion);
    assert!(
        v.equations_of_motion.max <= 1e-4,
        "{:?}",
        v.equations_of_motion
    );
}

/// A kink of the acceleration next to a split of the profile (case 609): repeated there
/// too, it left a piece of one row that the certificate cannot differentiate.
#[test]
fn kink_next_to_a_switch_leaves_no_row_unresolved() {
    let v = independent("case609");
    assert_eq!(v.equations_of_motion.unresolved, 0);
    assert!(v.passed, "{:?}", v.equations_of_motion);
}

/// Example 1 with `mu` = 1e4, the largest the gait file accepts (the fault showed from
/// `mu` = 1e4 on; it was found at 1e9): in double support the torques were recovered on the echelon
/// elimination of the canonical form, whose particular solution carries the friction
/// entries of `E` (`mu F_z`, 1e11 N) into the torques; at a point on the region's boundary
/// round-off emptied the admissible interval of the null-space coordinate and the
/// particular solution was exported (at 1e9 a swing hip torque of 4.4e11 N m, the exact
/// check 6.2e9). On the region's own well-conditioned family the step is certified, with the
/// step time of the frictionless limit (friction never binds).
#[test]
fn huge_friction_coefficient_keeps_the_torques_within_their_limits() {
    let sol = certified("mu1e4");
    let m = sol.summary.max_violation.unwrap();
    assert!(m.inequalities <= 1e-6, "{m:?}");
    let limits = case("mu1e4").robot().torque_limits.as_array();
    for p in &sol.export.samples {
        for (tau, limit) in p.tau.iter().zip(limits) {
            assert!(tau.abs() <= limit * (1.0 + 1e-6), "{tau} at s = {}", p.s);
        }
    }
}

/// Example 1 with every torque limit 1e9: the same recovery broke a friction cone by
/// 0.56 m g in double support. Certified now, and the friction cones hold in the export.
#[test]
fn huge_torque_limits_keep_the_friction_cones() {
    let sol = certified("limits1e9");
    let step = case("limits1e9");
    let (mu, weight) = (
        step.terms().mu,
        step.robot().total_mass() * step.robot().gravity,
    );
    for p in &sol.export.samples {
        let f = &p.forces;
        for (x, z) in [(f.stance_x, f.stance_toe_z), (f.swing_x, f.swing_heel_z)] {
            if p.phase == stride_gait::Phase::Dsp {
                assert!(x.abs() <= mu * z + 1e-6 * weight, "{x} {z} at s = {}", p.s);
            }
        }
    }
}

/// Case 95 of the widened suite: the backward branch into a corner hugs the NFB. The export
/// re-integrated the solver's interval under minimum acceleration forward from its left
/// node, the unstable direction there: the acceleration fell from 10.0 to 5.4 and the
/// independent check's worst row was 6.4e-3 over its threshold. Re-integrated backward from
/// the corner, as the solver integrates it, the step is certified.
#[test]
fn a_branch_into_a_corner_is_reintegrated_in_its_own_direction() {
    solves_and_agrees("wide95");
}

/// Case 178 of the widened suite: the backward branch from `s = 1` starts with the slope the
/// solver's first Hermite step needs (25.602), not the minimum acceleration there (25.589).
/// The export re-integrated that interval under minimum acceleration but kept the solver's
/// value and efforts at the last row, and the independent check's unexplained residual was
/// 1.5e-3 there. With the last row moved onto the minimum acceleration it is 4.4e-4.
#[test]
fn a_branch_start_takes_the_acceleration_of_its_reintegration() {
    let sol = certified("wide178");
    let v = sol.summary.verification.unwrap();
    assert!(
        v.equations_of_motion.unexplained < 5.0e-4,
        "{:?}",
        v.equations_of_motion
    );
    let last = sol.export.samples.last().unwrap();
    let region = case("wide178")
        .region(1.0, stride_polygon::Side::After)
        .unwrap();
    let a_min = region.slice(last.sdot * last.sdot).unwrap().a_min;
    assert!(
        (last.sddot - a_min).abs() < 1e-9 * (1.0 + a_min.abs()),
        "{} {a_min}",
        last.sddot
    );
}

/// Case 450 of the widened suite: the profile switches 1.5e-10 before `s = 1`, leaving a
/// last piece of two rows that the certificate cannot differentiate. The negligible piece
/// is dropped and the one before extended to the end.
#[test]
fn a_switch_just_before_the_end_leaves_no_row_unresolved() {
    let sol = certified("wide450");
    let v = sol.summary.verification.unwrap();
    assert_eq!(v.equations_of_motion.unresolved, 0);
    let last = sol.export.samples.last().unwrap();
    assert_eq!(last.s, 1.0);
}

/// Case 89 of the widened suite: the profile switches at `s = 0` itself (a first piece of
/// zero length).
#[test]
fn a_switch_at_the_start_leaves_no_row_unresolved() {
    let sol = certified("wide89");
    assert_eq!(sol.export.samples[0].s, 0.0);
    assert_eq!(sol.export.samples[0].t, 0.0);
}

/// Case 284 of the widened suite: a switch 1.6e-5 before `s_c` leaves a piece shorter than
/// the crowding gap, with two rows; it is refined like any other interval.
#[test]
fn a_short_piece_before_the_breakpoint_is_refined() {
    let sol = certified("wide284");
    assert_eq!(
        sol.summary
            .verification
            .unwrap()
            .equations_of_motion
            .unresolved,
        0
    );
}

/// Case 156 of the widened suite (`apex_height` 0.55 m on a 0.69 m leg): the swing shin
/// turns past vertical, so the swing knee bends backward (its flexion leaves `(0, pi)` by
/// 3.6 rad) and the pattern's angle jumped by `2 pi` between two exported samples, which the
/// independent check's derivatives read as a residual of 7.9e3. No robot of the model can
/// walk it: the pattern check rejects it when the step is built, naming `apex_height`.
#[test]
fn a_swing_knee_bent_backward_is_an_impossible_pattern() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/cases"));
    let robot = Robot::from_path(&dir.join("wide156.robot.json")).unwrap();
    let gait = Gait::from_path(&dir.join("wide156.gait.json")).unwrap();
    let err = Step::new(robot, gait).unwrap_err();
    assert!(err.is_impossible_pattern(), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("knee") && text.contains("pattern.apex_height"),
        "{text}"
    );
}

/// Case 4056 of the widened suite: two kinks of the acceleration 5e-6 apart in `s`, each
/// repeated in the export, left a piece of two rows between them; a piece of fewer than 3
/// rows between kinks is refined too.
#[test]
fn two_kinks_within_one_crowded_interval_leave_no_row_unresolved() {
    let sol = certified("wide4056");
    assert_eq!(
        sol.summary
            .verification
            .unwrap()
            .equations_of_motion
            .unresolved,
        0
    );
}

/// K12 of docs/robustness.md: cases 5692 and 3131 of the widened suite (`mu` = 1854 and
/// 1957), in double support. An edge of the region meets its neighbour at an angle of
/// `2e-7` (`5e-7` in 3131); the vertex computed by Cramer's rule alone lay `6e-10` off the
/// edge the profile rides (`a_min`), and at this `mu` the friction cone changes by `1e8` N
/// per unit of `sddot`: the exact check found the front heel friction cone broken by
/// `2.3e-4` of the weight (the rear toe's by `1.6e-6` in 3131), at every NI step. With the
/// intersection refined, both are certified at the default step, within `1e-9`.
#[test]
fn a_vertex_between_nearly_parallel_edges_keeps_the_friction_cones() {
    for name in ["wide5692", "wide3131"] {
        let s = certified(name).summary;
        assert_eq!(s.ni_step, SolveOptions::default().ni.step, "{name}");
        let v = s.max_violation.unwrap();
        assert!(v.inequalities <= 1e-9, "{name}: {v:?}");
    }
}

/// K13 of docs/robustness.md: case 1877 of the widened suite (`mu` = 0.039). At `s_c` the
/// NFB drops from `b` = 72.6 to 0.264, and the top vertex of single support changes less
/// than `1e-5` before `s_c`, so the one-sided slope of that vertex failed; the breakpoint
/// was then skipped altogether, although its effective limit lies inside the band before
/// it, where no slope is needed. Without its seed the switching curve did not cover
/// `s_c .. 0.8693` at any NI step. With it, the forward branch from the discontinuity falls
/// to `sdot = 0` at `s` = 0.9457: the step is infeasible, and the reachability solver finds
/// no step on 2000 or 16000 intervals either.
#[test]
fn a_discontinuity_next_to_a_change_of_the_top_vertex_is_seeded() {
    let step = case("wide1877");
    let sol = solve_step(&step, &SolveOptions::default()).unwrap();
    assert_eq!(sol.summary.status, Status::Infeasible);
    let s_c = step.pattern().s_c();
    assert!(sol
        .summary
        .critical_points
        .iter()
        .any(|c| c.s == s_c && c.kind == CriticalKind::Discontinuity));
    let inf = sol.summary.infeasible.unwrap();
    assert_eq!(inf.reason, "switching_curve_at_lower_boundary");
    assert!((inf.s - 0.9457).abs() < 1e-3, "{}", inf.s);
    let options = ReachOptions::default().with_intervals(16000);
    let reach = solve_reachability(&BipedField::new(&step), &options).unwrap();
    assert!(reach.infeasible().is_some(), "{reach:?}");
}

/// K14 of docs/robustness.md, case 4151 of the widened suite: at a corner of the NFB
/// (`s` = 0.486582) the top edge is the heel's normal force at zero, whose dependence on the
/// acceleration vanishes there; one trajectory passes the corner, with `sddot` = 7.26 on
/// both sides. The backward branch's first step from the corner, one RK4 step of the grid's
/// length, stayed inside the slice but not on `a_min` and landed `2.3e-4` below it in `b`;
/// the profile's acceleration swung from -7 to 36 within `2e-5` of `s` and the independent
/// check's worst row was unexplained at every NI step down to `ds / 32`. Compared here with
/// the reachability solver on a fine grid, next to the corner.
#[test]
fn a_branch_from_a_corner_follows_its_control_in_the_first_step() {
    let sol = certified("wide4151");
    let corner = sol
        .summary
        .critical_points
        .iter()
        .find(|c| c.kind == CriticalKind::Corner && (c.s - 0.4866).abs() < 1e-3)
        .unwrap()
        .s;
    let step = case("wide4151");
    let options = ReachOptions::default().with_intervals(256_000);
    let reach = solve_reachability(&BipedField::new(&step), &options).unwrap();
    let reach = reach.feasible().unwrap();
    // The exported rows within 1e-4 of the corner, but not within two of the grid's
    // intervals (where the grid's constant accelerations cannot turn the corner).
    let mut worst: f64 = 0.0;
    for x in &sol.export.samples {
        if !(8.0e-6..1.0e-4).contains(&(x.s - corner).abs()) {
            continue;
        }
        let i = reach.s.partition_point(|&s| s <= x.s) - 1;
        let u = (x.s - reach.s[i]) / (reach.s[i + 1] - reach.s[i]);
        let b = reach.b[i] + u * (reach.b[i + 1] - reach.b[i]);
        worst = worst.max((x.sdot * x.sdot - b).abs() / b);
    }
    assert!(worst < 2.0e-6, "{worst}");
}
