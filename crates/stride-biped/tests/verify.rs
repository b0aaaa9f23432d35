//! The independent certificate (docs/verification.md): exact numerical derivatives on polynomials,
//! the paper's Example 1 certified at the resolution of its own derivatives, the resolution
//! shrinking with the sampling interval, and corrupted solutions flagged orders of magnitude
//! above it.

#![allow(clippy::unwrap_used)]

use std::path::Path;

use stride_biped::trajectory::ContactForces;
use stride_biped::verify::{
    balanced_derivatives, derivatives, ProfileRow, CONTACT_THRESHOLD, EOM_THRESHOLD,
    EOM_TYPICAL_THRESHOLD, EXPORT_REFINEMENT, INEQUALITY_THRESHOLD,
};
use stride_biped::{
    dense_trajectory, solve_step, verify, Profile, SolveOptions, Status, Step, Verification,
    VerifyError,
};
use stride_dynamics::{Coords, Robot};
use stride_gait::{Gait, Phase};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn example1() -> (Robot, Gait, Step) {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    let step = Step::new(robot.clone(), gait).unwrap();
    (robot, gait, step)
}

/// Example 1's time series exported with `refinement` samples per solver interval.
fn exported(step: &Step, refinement: usize) -> Profile {
    let sol = solve_step(step, &SolveOptions::default()).unwrap();
    assert_eq!(sol.summary.status, Status::Ok);
    Profile::from_trajectory(&dense_trajectory(step, &sol, refinement).unwrap())
}

fn row(t: f64, q: Coords) -> ProfileRow {
    ProfileRow {
        t,
        s: t,
        sdot: 1.0,
        piece: 0,
        phase: Phase::Ssp,
        q,
        tau: [0.0; 6],
        forces: ContactForces::default(),
    }
}

/// An uneven grid of `n` times with spacing between 0.7 h and 1.3 h.
fn uneven_times(n: usize, h: f64) -> Vec<f64> {
    let mut t = vec![0.0];
    for k in 1..n {
        t.push(t[k - 1] + h * (1.0 + 0.3 * (1.7 * k as f64).sin()));
    }
    t
}

#[test]
fn derivatives_are_exact_for_quartics_on_an_uneven_grid() {
    // q_i(t) = sum_p c_ip t^p, p <= 4: the 5-point local polynomial reproduces it exactly,
    // at the centre and at the one-sided ends alike.
    let coef = |i: usize, p: usize| ((i * 5 + p) as f64 * 0.37).sin();
    let q = |t: f64| Coords::from_fn(|i, _| (0..5).map(|p| coef(i, p) * t.powi(p as i32)).sum());
    let qd = |t: f64| {
        Coords::from_fn(|i, _| {
            (1..5)
                .map(|p| p as f64 * coef(i, p) * t.powi(p as i32 - 1))
                .sum()
        })
    };
    let qdd = |t: f64| {
        Coords::from_fn(|i, _| {
            (2..5)
                .map(|p| (p * (p - 1)) as f64 * coef(i, p) * t.powi(p as i32 - 2))
                .sum()
        })
    };
    let times = uneven_times(40, 1.0e-3);
    let rows: Vec<ProfileRow> = times.iter().map(|&t| row(t, q(t))).collect();
    for (r, d) in rows.iter().zip(derivatives(&rows)) {
        let (v, a) = d.unwrap();
        assert!((v - qd(r.t)).norm() < 1e-8, "qd at t = {}", r.t);
        assert!((a - qdd(r.t)).norm() < 1e-5, "qdd at t = {}", r.t);
    }
}

#[test]
fn derivatives_take_the_smooth_side_of_a_kink() {
    // q = t^3 before t* and t^3 + 1000 (t - t*)^3 after: q, qd, qdd continuous, q''' jumps
    // by 6000 (a kink of the acceleration, as where the saturated constraint changes). A
    // centred stencil straddling it errs by a fraction of h * 6000 = 6 in qdd; each side is a
    // cubic, which the smoothest window, on one side of the kink, reproduces exactly.
    let times = uneven_times(30, 1.0e-3);
    let kink = times[14];
    let f = |t: f64| {
        t.powi(3)
            + if t > kink {
                1.0e3 * (t - kink).powi(3)
            } else {
                0.0
            }
    };
    let fdd = |t: f64| 6.0 * t + if t > kink { 6.0e3 * (t - kink) } else { 0.0 };
    let rows: Vec<ProfileRow> = times
        .iter()
        .map(|&t| row(t, Coords::from_element(f(t))))
        .collect();
    for (r, d) in rows.iter().zip(derivatives(&rows)) {
        let (_, a) = d.unwrap();
        let err = (a[0] - fdd(r.t)).abs();
        assert!(err < 1e-6, "qdd at t = {} off by {err}", r.t);
    }
}

#[test]
fn example1_is_certified_at_the_resolution_of_its_derivatives() {
    let (robot, gait, step) = example1();
    let v = verify(&robot, &gait, &exported(&step, EXPORT_REFINEMENT)).unwrap();
    let e = &v.equations_of_motion;
    assert!(v.passed, "{v:#?}");
    assert_eq!(e.unresolved, 0);
    // The residual is derivative error: it is at the level of the change under halving,
    // and it grows when the interval is doubled and doubled again.
    assert!(e.typical <= EOM_TYPICAL_THRESHOLD, "{e:?}");
    assert!(e.typical <= 2.0 * e.resolution, "{e:?}");
    assert!(
        e.halving[0] < e.halving[1] && e.halving[1] < e.halving[2],
        "{e:?}"
    );
    assert!(e.unexplained <= EOM_THRESHOLD, "{e:?}");
    // The inequalities are read off the exported efforts: the solver's own tolerance.
    assert!(v.torque_limits.max <= INEQUALITY_THRESHOLD, "{v:?}");
    assert!(v.normal_forces.max <= INEQUALITY_THRESHOLD, "{v:?}");
    assert!(v.friction.max <= INEQUALITY_THRESHOLD, "{v:?}");
    assert!(v.contacts.max <= CONTACT_THRESHOLD, "{v:?}");
}

#[test]
fn the_resolution_shrinks_when_the_sampling_is_refined() {
    let (robot, gait, step) = example1();
    let checks: Vec<Verification> = [1, 2, 4]
        .iter()
        .map(|&r| verify(&robot, &gait, &exported(&step, r)).unwrap())
        .collect();
    let e: Vec<_> = checks.iter().map(|c| &c.equations_of_motion).collect();
    for k in 0..2 {
        // Halving the interval divides the typical resolution by at least 4 (the stencil is
        // of fourth order where q(t) is smooth: the series is split into smooth pieces at
        // the kinks of the acceleration).
        assert!(e[k + 1].resolution * 4.0 <= e[k].resolution, "{e:?}");
    }
    // The worst residual falls by far more than a factor of 10 from refinement 1 to 4 (to
    // a floor of about 2e-5 at the last row).
    assert!(e[2].max * 10.0 <= e[0].max, "{e:?}");
    assert!(e[2].typical * 10.0 <= e[0].typical, "{e:?}");
}

/// The certificate of `profile` checked against `robot`, asserting that it fails because of
/// a residual at every row that does not change with the sampling interval.
fn flagged(robot: &Robot, gait: &Gait, profile: &Profile) -> f64 {
    let v = verify(robot, gait, profile).unwrap();
    let e = &v.equations_of_motion;
    assert!(!v.passed, "{e:?}");
    assert!(e.typical > EOM_THRESHOLD, "{e:?}");
    assert!(e.typical > 1.0e4 * e.resolution, "{e:?}");
    assert!(
        (e.halving[2] - e.halving[0]).abs() < 1e-3 * e.halving[0],
        "{e:?}"
    );
    e.typical
}

#[test]
fn a_torque_off_by_5_percent_is_flagged_far_above_the_resolution() {
    let (robot, gait, step) = example1();
    let mut profile = exported(&step, EXPORT_REFINEMENT);
    for r in &mut profile.rows {
        r.tau[1] *= 1.05;
    }
    // About 5 N m at the stance knee against |G| of about 700.
    let typical = flagged(&robot, &gait, &profile);
    assert!(typical > 5e-3, "{typical}");
}

#[test]
fn a_robot_5_percent_heavier_is_flagged_far_above_the_resolution() {
    let (robot, gait, step) = example1();
    let profile = exported(&step, EXPORT_REFINEMENT);
    let mut heavy = robot.clone();
    for l in [
        &mut heavy.links.shin,
        &mut heavy.links.thigh,
        &mut heavy.links.trunk,
    ] {
        l.mass *= 1.05;
    }
    heavy.links.foot.mass *= 1.05;
    // M and G grow by 5 %, the exported efforts do not: 5 % of the generalised forces.
    let typical = flagged(&heavy, &gait, &profile);
    assert!(typical > 2e-2, "{typical}");
}

#[test]
fn each_inequality_is_checked_against_the_inputs_given() {
    let (robot, gait, step) = example1();
    let profile = exported(&step, EXPORT_REFINEMENT);
    // Example 1 rides on the 100 N m knee limit: 95 N m is exceeded by 5/95.
    let mut weak = robot.clone();
    weak.torque_limits.knee = 95.0;
    let v = verify(&weak, &gait, &profile).unwrap();
    assert!(!v.passed);
    assert!(
        (v.torque_limits.max - 5.0 / 95.0).abs() < 1e-6,
        "{:?}",
        v.torque_limits
    );
    assert!(
        v.torque_limits.at.contains("knee torque"),
        "{:?}",
        v.torque_limits
    );
    // It rides on the friction cone too (mu = 0.2): with mu = 0.19 the cone is exceeded by
    // 0.01 of the normal force.
    let slippery = Gait { mu: 0.19, ..gait };
    let v = verify(&robot, &slippery, &profile).unwrap();
    assert!(!v.passed);
    assert!(v.friction.max > 1e-3, "{:?}", v.friction);
    // A step 1 cm longer puts the front heel 1 cm off its ground point in DSP.
    let longer = Gait {
        step_length: gait.step_length + 0.01,
        ..gait
    };
    let v = verify(&robot, &longer, &profile).unwrap();
    assert!(!v.passed);
    let leg = robot.foot_geometry.height + robot.links.shin.length + robot.links.thigh.length;
    assert!(
        (v.contacts.max - 0.01 / leg).abs() < 1e-9,
        "{:?}",
        v.contacts
    );
    assert!(v.contacts.at.contains("front heel"), "{:?}", v.contacts);
}

/// `profile` as CSV text with the columns in the order `columns`, each value written with
/// Rust's shortest round-trip representation (as `stride solve` writes it).
fn csv(profile: &Profile, columns: &[&str]) -> String {
    let mut text = columns.join(",");
    text.push('\n');
    for r in &profile.rows {
        let f = &r.forces;
        let cells: Vec<String> = columns
            .iter()
            .map(|c| match *c {
                "t" => r.t.to_string(),
                "s" => r.s.to_string(),
                "sdot" => r.sdot.to_string(),
                "piece" => r.piece.to_string(),
                "phase" => r.phase.to_string(),
                "f_stance_heel_z" => f.stance_heel_z.to_string(),
                "f_stance_toe_z" => f.stance_toe_z.to_string(),
                "f_stance_x" => f.stance_x.to_string(),
                "f_swing_heel_z" => f.swing_heel_z.to_string(),
                "f_swing_x" => f.swing_x.to_string(),
                "note" => "anything; ignored".replace(',', ";"),
                other => {
                    if let Some(k) = stride_biped::verify::COORD_COLUMNS
                        .iter()
                        .position(|x| x == &other)
                    {
                        r.q[k].to_string()
                    } else {
                        let k = stride_biped::verify::TORQUE_COLUMNS
                            .iter()
                            .position(|x| x == &other)
                            .unwrap();
                        r.tau[k].to_string()
                    }
                }
            })
            .collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

#[test]
fn profile_csv_is_read_by_column_name_exactly() {
    let (_, _, step) = example1();
    let profile = exported(&step, 1);
    let mut columns: Vec<&str> = vec!["note", "phase"];
    columns.extend(stride_biped::verify::FORCE_COLUMNS.iter().rev());
    columns.extend(stride_biped::verify::COORD_COLUMNS);
    columns.push("t");
    columns.extend(["piece", "sdot", "s"]);
    columns.extend(stride_biped::verify::TORQUE_COLUMNS);
    let text = csv(&profile, &columns);
    assert_eq!(Profile::from_csv_str(&text).unwrap(), profile);
    // A missing column and a malformed cell are errors that name them.
    let without_t: Vec<&str> = columns.iter().copied().filter(|c| *c != "t").collect();
    match Profile::from_csv_str(&csv(&profile, &without_t)) {
        Err(VerifyError::MissingColumn(c)) => assert_eq!(c, "t"),
        other => panic!("{other:?}"),
    }
    let bad = text.replacen("ssp", "flying", 1);
    match Profile::from_csv_str(&bad) {
        Err(VerifyError::Csv { line, message }) => {
            assert_eq!(line, 2);
            assert!(message.contains("flying"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

/// The lines of a `profile.csv` are read in parallel runs: a long file with blank lines
/// among its rows reads back to its rows, and of two malformed lines far apart (in different
/// runs) the error names the first, with the line number it has in the file.
#[test]
fn a_long_profile_csv_reads_back_and_names_its_first_bad_line() {
    let (_, _, step) = example1();
    let profile = exported(&step, 4);
    assert!(profile.rows.len() > 1000, "{} rows", profile.rows.len());
    let mut columns: Vec<&str> = vec!["phase", "t", "s", "sdot", "piece"];
    columns.extend(stride_biped::verify::FORCE_COLUMNS);
    columns.extend(stride_biped::verify::COORD_COLUMNS);
    columns.extend(stride_biped::verify::TORQUE_COLUMNS);
    let text = csv(&profile, &columns);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // Blank lines after the rows of lines 300 and 700 (file lines 301 and 702 are blank).
    lines.insert(700, String::new());
    lines.insert(300, "  ".to_string());
    assert_eq!(
        Profile::from_csv_str(&lines.join("\n")).unwrap().rows,
        profile.rows
    );
    let broken = |at: &[usize]| {
        let mut all = lines.clone();
        for &k in at {
            all[k - 1] = all[k - 1]
                .replacen("ssp", "flying", 1)
                .replacen("dsp", "flying", 1);
        }
        all.join("\n")
    };
    for (at, first) in [
        (vec![900, 120], 120),
        (vec![1900, 950], 950),
        (vec![1500], 1500),
    ] {
        match Profile::from_csv_str(&broken(&at)) {
            Err(VerifyError::Csv { line, message }) => {
                assert_eq!(line, first);
                assert!(message.contains("flying"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }
}

/// Each malformed `profile.csv` gives its line and its message, word for word (as the reader
/// that split each line into a new `Vec` gave them); spaces around a cell are ignored.
#[test]
fn profile_csv_errors_name_the_line_and_the_cell() {
    let (_, _, step) = example1();
    let profile = exported(&step, 1);
    let mut columns: Vec<&str> = vec!["note", "phase"];
    columns.extend(stride_biped::verify::FORCE_COLUMNS);
    columns.extend(stride_biped::verify::COORD_COLUMNS);
    columns.extend(["t", "piece", "sdot", "s"]);
    columns.extend(stride_biped::verify::TORQUE_COLUMNS);
    let text = csv(&profile, &columns);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let cells = |line: &str| -> Vec<String> { line.split(',').map(str::to_string).collect() };
    let spaced: Vec<String> = cells(&lines[1]).iter().map(|c| format!(" {c}\t")).collect();
    lines[1] = spaced.join(",");
    let spaced_text = lines.join("\n");
    assert_eq!(
        Profile::from_csv_str(&spaced_text).unwrap().rows,
        profile.rows
    );
    // Line 3 edited: cell `column` (0-based) set to `value`, or the line cut to `keep` cells.
    let edited = |column: usize, value: &str| {
        let mut all = lines.clone();
        let mut row = cells(&all[2]);
        row[column] = value.to_string();
        all[2] = row.join(",");
        all.join("\n")
    };
    let cut = |keep: usize| {
        let mut all = lines.clone();
        all[2] = cells(&all[2])[..keep].join(",");
        all.join("\n")
    };
    let message = |text: &str| match Profile::from_csv_str(text) {
        Err(e @ VerifyError::Csv { line: 3, .. }) => e.to_string(),
        other => panic!("{other:?}"),
    };
    // Columns: note 0, phase 1, forces 2-6, q 7-15, t 16, piece 17, sdot 18, s 19, tau 20-25.
    let cases = [
        (cut(5), "5 cells, expected at least 18"),
        (cut(19), "19 cells, expected at least 21"),
        (
            edited(1, "flying"),
            "phase must be \"ssp\" or \"dsp\", got \"flying\"",
        ),
        (
            edited(17, "1.5"),
            "piece must be a whole number, got \"1.5\"",
        ),
        (edited(9, " abc "), "not a number: \"abc\""),
        (edited(4, "inf"), "not a finite number: \"inf\""),
        (edited(19, ""), "not a number: \"\""),
    ];
    for (text, expected) in cases {
        assert_eq!(message(&text), format!("profile.csv line 3: {expected}"));
    }
    match Profile::from_csv_str("") {
        Err(e @ VerifyError::Csv { line: 1, .. }) => {
            assert_eq!(e.to_string(), "profile.csv line 1: empty file")
        }
        other => panic!("{other:?}"),
    }
}

/// The 90 % quantile over the rows of `|qdd - qdd_exact|`, for the derivatives `d`.
fn qdd_error_quantile(
    rows: &[ProfileRow],
    d: &[Option<(Coords, Coords)>],
    qdd: impl Fn(f64) -> Coords,
) -> f64 {
    let mut errors: Vec<f64> = rows
        .iter()
        .zip(d)
        .map(|(r, d)| (d.unwrap().1 - qdd(r.t)).norm())
        .collect();
    errors.sort_by(f64::total_cmp);
    errors[errors.len() * 9 / 10]
}

#[test]
fn the_balanced_stride_removes_round_off_on_dense_rows_and_keeps_coarse_ones() {
    // q_i(t) = (1 + i/4) sin(w_i t + p_i) + i/2: smooth, |q| about 1 to 6, so its rounding
    // to a double is about 1e-16 .. 1e-15, and the 5-point weights, about 5 / h^2, turn it
    // into an error of qdd of about 1e-3 on rows 2 us apart; truncation there is 1e-16, and
    // 1e-10 even on rows 64 times as far apart.
    let w = |i: usize| 3.0 + 1.3 * i as f64;
    let p = |i: usize| 0.7 * i as f64;
    let amp = |i: usize| 1.0 + 0.25 * i as f64;
    let q = |t: f64| Coords::from_fn(|i, _| amp(i) * (w(i) * t + p(i)).sin() + 0.5 * i as f64);
    let qdd = |t: f64| Coords::from_fn(|i, _| -amp(i) * w(i).powi(2) * (w(i) * t + p(i)).sin());
    let dense: Vec<ProfileRow> = uneven_times(20_000, 2.0e-6)
        .iter()
        .map(|&t| row(0.1 + t, q(0.1 + t)))
        .collect();
    let fixed = qdd_error_quantile(&dense, &derivatives(&dense), qdd);
    let balanced = qdd_error_quantile(&dense, &balanced_derivatives(&dense), qdd);
    assert!(fixed > 1.0e-5, "round-off of the fixed stencil {fixed}");
    assert!(balanced * 1000.0 < fixed, "{balanced} against {fixed}");
    assert!(balanced < 1.0e-5, "{balanced}");
    // Rows 1 ms apart: truncation dominates, and the stride stays at one row.
    let coarse: Vec<ProfileRow> = uneven_times(300, 1.0e-3)
        .iter()
        .map(|&t| row(t, q(t)))
        .collect();
    assert_eq!(balanced_derivatives(&coarse), derivatives(&coarse));
}
