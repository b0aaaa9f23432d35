//! The whole-step check of the certificate: Example 1's exported series covers its step and
//! matches its summary at every boundary condition; each way of cutting, thinning,
//! duplicating or mismatching it is named as its own defect.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use stride_biped::verify::{
    check_whole_step, verify_step, Check, Defect, ExportSpacing, SummaryRecord, EXPORT_REFINEMENT,
};
use stride_biped::{dense_trajectory, solve_step, Profile, SolveOptions, Step};
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_phase::Boundary;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// Example 1 solved for `boundary`: the robot, gait, exported series, summary record and
/// the export's spacing.
fn solved(boundary: Boundary) -> (Robot, Gait, Profile, SummaryRecord, ExportSpacing) {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let step = Step::new(robot.clone(), gait).unwrap();
    let options = SolveOptions::default().with_boundary(boundary);
    let sol = solve_step(&step, &options).unwrap();
    let export = dense_trajectory(&step, &sol, EXPORT_REFINEMENT).unwrap();
    let record: SummaryRecord =
        serde_json::from_value(serde_json::to_value(&sol.summary).unwrap()).unwrap();
    let spacing = ExportSpacing {
        solver_step: sol.summary.ni_step,
        refinement: EXPORT_REFINEMENT,
    };
    (
        robot,
        gait,
        Profile::from_trajectory(&export),
        record,
        spacing,
    )
}

/// The defects the whole-step check finds.
fn defects(profile: &Profile, record: &SummaryRecord, spacing: &ExportSpacing) -> Vec<Defect> {
    check_whole_step(&profile.rows, record, spacing).defects
}

#[test]
fn the_exported_step_is_whole_at_both_boundary_conditions() {
    for boundary in [Boundary::Periodic, Boundary::ToRest] {
        let (robot, gait, profile, record, spacing) = solved(boundary);
        let v = verify_step(&robot, &gait, &profile, &record, &spacing).unwrap();
        let w = v.whole_step.as_ref().unwrap();
        assert!(v.passed, "{boundary:?}: {:?} {:?}", v.failed, w.defects);
        assert_eq!((w.first.s, w.first.t, w.last.s), (0.0, 0.0, 1.0));
        // The export's time and the solver's agree far inside the tolerance.
        let t = record.step_time_s.unwrap();
        assert!((w.last.t - t).abs() < 1e-7 * t, "{} {t}", w.last.t);
        // Repeats at the kinks and switches start pieces; the interval is the export's.
        assert!(w.pieces > 5, "{}", w.pieces);
        assert!(w.largest_ds <= spacing.solver_step / EXPORT_REFINEMENT as f64 * (1.0 + 1e-9));
    }
}

#[test]
fn a_series_cut_to_its_first_half_ends_early() {
    let (_, _, mut profile, record, spacing) = solved(Boundary::Periodic);
    profile.rows.truncate(profile.rows.len() / 2);
    let found = defects(&profile, &record, &spacing);
    assert!(
        found
            .iter()
            .any(|d| matches!(d, Defect::EndsOff { s, .. } if *s < 0.9)),
        "{found:?}"
    );
    // Its end speed is not the summary's either.
    assert!(found
        .iter()
        .any(|d| matches!(d, Defect::SpeedMismatch { .. })));
}

#[test]
fn a_series_without_its_first_rows_starts_late() {
    let (_, _, mut profile, record, spacing) = solved(Boundary::Periodic);
    profile.rows.drain(..10);
    let found = defects(&profile, &record, &spacing);
    assert!(
        found.iter().any(|d| matches!(d, Defect::StartsOff { .. })),
        "{found:?}"
    );
}

#[test]
fn rows_removed_from_the_middle_leave_a_gap() {
    let (_, _, mut profile, record, spacing) = solved(Boundary::Periodic);
    let mid = profile.rows.len() / 2;
    profile.rows.drain(mid..mid + 100);
    let found = defects(&profile, &record, &spacing);
    assert!(
        matches!(found.as_slice(), [Defect::Gap { ds, limit, .. }] if *ds > 50.0 * limit),
        "{found:?}"
    );
    // One row missing is a gap too: the export's interval is regular.
    let (_, _, mut profile, _, _) = solved(Boundary::Periodic);
    profile.rows.remove(mid);
    let found = defects(&profile, &record, &spacing);
    assert!(
        matches!(found.as_slice(), [Defect::Gap { .. }]),
        "{found:?}"
    );
}

#[test]
fn a_duplicated_row_is_told_from_a_repeated_instant() {
    let (robot, gait, profile, record, spacing) = solved(Boundary::Periodic);
    // Anywhere: in the middle of a piece, and the first row of a piece (a kink's repeat).
    let start_of_piece = (1..profile.rows.len())
        .find(|&k| profile.rows[k].piece == 1)
        .unwrap();
    for k in [profile.rows.len() / 3, start_of_piece] {
        let mut tampered = profile.clone();
        tampered.rows.insert(k, tampered.rows[k]);
        let found = defects(&tampered, &record, &spacing);
        assert!(
            matches!(found.as_slice(), [Defect::UnmarkedRepeat { row, .. }] if *row == k + 1),
            "row {k}: {found:?}"
        );
        // (At the start of a piece the duplicate also leaves a piece of one row, which has
        // no derivatives: the equations of motion fail too.)
        let v = verify_step(&robot, &gait, &tampered, &record, &spacing).unwrap();
        assert!(v.failed.contains(&Check::WholeStep), "{:?}", v.failed);
        assert!(!v.passed);
    }
    // A piece index changed where no instant repeats.
    let mut tampered = profile.clone();
    tampered.rows[10].piece += 1;
    let found = defects(&tampered, &record, &spacing);
    assert!(
        found
            .iter()
            .any(|d| matches!(d, Defect::PieceOutOfStep { row: 10, .. })),
        "{found:?}"
    );
}

#[test]
fn a_summary_step_time_of_another_value_does_not_match() {
    let (robot, gait, profile, mut record, spacing) = solved(Boundary::Periodic);
    record.step_time_s = Some(0.1);
    let v = verify_step(&robot, &gait, &profile, &record, &spacing).unwrap();
    assert_eq!(v.failed, vec![Check::WholeStep]);
    let found = &v.whole_step.unwrap().defects;
    assert!(
        matches!(found.as_slice(), [Defect::EndsOff { step_time_s, .. }] if *step_time_s == 0.1),
        "{found:?}"
    );
    record.step_time_s = None;
    let found = defects(&profile, &record, &spacing);
    assert_eq!(found, vec![Defect::NoStepTime]);
}

#[test]
fn end_speeds_and_end_conditions_are_those_of_the_series() {
    let (_, _, profile, record, spacing) = solved(Boundary::ToRest);
    assert_eq!(profile.rows.last().unwrap().sdot, 0.0);
    // The summary's start speed off by 1e-3.
    let mut wrong = record;
    wrong.sdot_start = record.sdot_start.map(|v| v * 1.001);
    let found = defects(&profile, &wrong, &spacing);
    assert!(
        matches!(
            found.as_slice(),
            [Defect::SpeedMismatch {
                end: stride_biped::verify::whole::End::Start,
                ..
            }]
        ),
        "{found:?}"
    );
    // A to-rest series is not periodic, nor from rest.
    for boundary in [Boundary::Periodic, Boundary::FromRest, Boundary::RestToRest] {
        let mut wrong = record;
        wrong.boundary = boundary;
        let found = defects(&profile, &wrong, &spacing);
        assert!(
            matches!(found.as_slice(), [Defect::BoundaryBroken { .. }]),
            "{boundary:?}: {found:?}"
        );
    }
    // A periodic series whose last speed was changed breaks its end condition.
    let (_, _, mut profile, record, spacing) = solved(Boundary::Periodic);
    profile.rows.last_mut().unwrap().sdot *= 1.01;
    let found = defects(&profile, &record, &spacing);
    assert!(
        found
            .iter()
            .any(|d| matches!(d, Defect::BoundaryBroken { .. })),
        "{found:?}"
    );
}
