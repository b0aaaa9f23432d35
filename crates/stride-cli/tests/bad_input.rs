//! Every kind of bad input of `docs/bad_input.md`, given to the `stride` binary: a non-zero
//! exit, a message that names the field or the reason, no panic, and nothing written to the
//! output folder. Complements `tests/cli.rs` (truncated JSON, unknown and missing top-level
//! fields, negative shin mass, zero trunk length, `s_c` of 0, 1 and 1.2, steps of 0.9 and
//! 1.3 m), whose cases are not repeated here.

#![allow(clippy::unwrap_used)]

mod common;

use common::{root, stderr, stride};
use std::path::PathBuf;
use std::process::Output;

const ROBOT: &str = "data/robots/table2.json";
const GAIT: &str = "data/gaits/example1.json";

/// A fresh scratch folder for one case.
fn scratch() -> PathBuf {
    common::scratch("bad-input")
}

/// Table II's text with `from` replaced by `to` (which must apply once).
fn robot_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(root().join(ROBOT)).unwrap();
    assert!(text.contains(from), "`{from}` not in {ROBOT}");
    text.replacen(from, to, 1)
}

/// A failed run: non-zero exit, no panic, every needle in the message.
fn assert_rejected(out: &Output, needles: &[&str]) -> String {
    let err = stderr(out);
    assert!(!out.status.success(), "expected a failure, got: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    err
}

/// `stride solve` with these robot and gait texts (`None`: the paper's files) and extra
/// arguments; asserts the rejection and that the output folder was not written.
fn solve_rejects(robot: Option<&str>, gait: Option<&str>, extra: &[&str], needles: &[&str]) {
    let dir = scratch();
    let file = |name: &str, text: Option<&str>, default: &str| match text {
        Some(t) => {
            let p = dir.join(name);
            std::fs::write(&p, t).unwrap();
            p.to_str().unwrap().to_string()
        }
        None => default.to_string(),
    };
    let robot = file("robot.json", robot, ROBOT);
    let gait = file("gait.json", gait, GAIT);
    let out_dir = dir.join("out");
    let mut args = vec![
        "solve",
        "--robot",
        &robot,
        "--gait",
        &gait,
        "--no-figures",
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = stride(&args);
    assert_rejected(&out, needles);
    assert!(
        !out_dir.exists(),
        "a rejected run left {}",
        out_dir.display()
    );
}

/// `stride inspect` at `s = 0.3` with extra arguments; asserts the rejection and an empty
/// standard output (no partial JSON).
fn inspect_rejects(extra: &[&str], needles: &[&str]) -> String {
    let mut args = vec!["inspect", "--robot", ROBOT, "--gait", GAIT];
    args.extend_from_slice(extra);
    let out = stride(&args);
    assert!(out.stdout.is_empty(), "partial output on stdout");
    assert_rejected(&out, needles)
}

// --- Malformed JSON and the shape of the file --------------------------------------------

#[test]
fn a_value_of_the_wrong_type_names_its_field() {
    let robot = robot_with("\"mass\": 5.7", "\"mass\": \"heavy\"");
    solve_rejects(
        Some(&robot),
        None,
        &[],
        &["links.shin.mass", "invalid type", "line 6"],
    );
    for (gait, field) in [
        (
            r#"{"step_length": 0.45, "s_c": "0.8", "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "`s_c`",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": null, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "`mu`",
        ),
    ] {
        solve_rejects(None, Some(gait), &[], &[field, "invalid type"]);
    }
    let robot = robot_with("\"name\": \"Table II (Example 1)\"", "\"name\": 2");
    solve_rejects(Some(&robot), None, &[], &["`name`", "expected a string"]);
    let robot = robot_with("\"com\": 0 }", "\"com\": \"ankle\" }");
    solve_rejects(
        Some(&robot),
        None,
        &[],
        &[
            "links.foot.com",
            "a number (forward offset from the ankle) or a pair",
        ],
    );
}

#[test]
fn nan_and_infinity_tokens_are_explained() {
    for token in ["NaN", "Infinity", "-Infinity", "nan"] {
        let robot = robot_with("\"inertia\": 0.02", &format!("\"inertia\": {token}"));
        solve_rejects(
            Some(&robot),
            None,
            &[],
            &["links.shin.inertia", "JSON has no NaN or Infinity"],
        );
    }
    solve_rejects(
        None,
        Some(
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": Infinity, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
        ),
        &[],
        &["`mu`", "JSON has no NaN or Infinity"],
    );
    // A literal too large for f64 is not silently infinite.
    let robot = robot_with("\"inertia\": 0.02", "\"inertia\": 1e400");
    solve_rejects(
        Some(&robot),
        None,
        &[],
        &["links.shin.inertia", "number out of range"],
    );
}

/// A gait without its pattern, or a pattern without one of its keys, is an error naming it
/// (it used to be solved with Table I's values silently); `sweep` does not take
/// `--step-length`, which it ignored.
#[test]
fn a_missing_pattern_key_is_named_and_sweep_refuses_step_length() {
    solve_rejects(
        None,
        Some(r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2}"#),
        &[],
        &["missing field `pattern`"],
    );
    let no_bob = r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06}}"#;
    solve_rejects(
        None,
        Some(no_bob),
        &[],
        &["at `pattern`", "missing field `hip_bob`"],
    );
    sweep_rejects(
        &["--step-length", "0.3"],
        &["unexpected argument '--step-length'"],
    );
}

#[test]
fn nested_missing_unknown_and_duplicate_fields_name_their_object() {
    let robot = robot_with("\"knee\": 100, ", "");
    solve_rejects(
        Some(&robot),
        None,
        &[],
        &["at `torque_limits`", "missing field `knee`"],
    );
    let robot = robot_with("\"com\": 0.15 }", "\"com\": 0.15, \"colour\": \"red\" }");
    solve_rejects(
        Some(&robot),
        None,
        &[],
        &["at `links.shin`", "unknown field `colour`"],
    );
    let robot = robot_with("\"mass\": 5.7,", "\"mass\": 5.7, \"mass\": 6,");
    solve_rejects(
        Some(&robot),
        None,
        &[],
        &["at `links.shin`", "duplicate field `mass`"],
    );
    solve_rejects(
        None,
        Some(r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"apex": 0.2}}"#),
        &[],
        &["at `pattern`", "unknown field `apex`"],
    );
    // A robot file given as the gait, and the other way round.
    let robot = std::fs::read_to_string(root().join(ROBOT)).unwrap();
    let gait = std::fs::read_to_string(root().join(GAIT)).unwrap();
    solve_rejects(None, Some(&robot), &[], &["unknown field `name`"]);
    solve_rejects(Some(&gait), None, &[], &["unknown field `step_length`"]);
}

#[test]
fn positional_arrays_are_not_read_as_objects() {
    solve_rejects(
        None,
        Some("[0.45, 0.8, 0.2]"),
        &[],
        &["JSON array", "named keys"],
    );
    let robot = robot_with(
        "\"torque_limits\": { \"ankle\": 70, \"knee\": 100, \"hip\": 70 }",
        "\"torque_limits\": [70, 100, 70]",
    );
    solve_rejects(
        Some(&robot),
        None,
        &[],
        &["at `torque_limits`", "named keys"],
    );
}

#[test]
fn empty_trailing_and_unreadable_files_say_so() {
    solve_rejects(None, Some(""), &[], &["gait.json", "the file is empty"]);
    solve_rejects(None, Some("  \n"), &[], &["the file is empty"]);
    solve_rejects(
        None,
        Some(
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}} x"#,
        ),
        &[],
        &["trailing characters"],
    );
    let dir = scratch();
    let binary = dir.join("binary.json");
    std::fs::write(&binary, [0xff, 0xfe, b'{']).unwrap();
    let out = stride(&[
        "inspect",
        "--robot",
        binary.to_str().unwrap(),
        "--gait",
        GAIT,
        "--s",
        "0.3",
    ]);
    assert_rejected(
        &out,
        &[
            "binary.json",
            "UTF-16",
            "byte-order mark FF FE",
            "save it as UTF-8",
        ],
    );
    let missing = dir.join("nope.json");
    let out = stride(&[
        "inspect",
        "--robot",
        ROBOT,
        "--gait",
        missing.to_str().unwrap(),
        "--s",
        "0.3",
    ]);
    assert_rejected(&out, &["cannot read", "nope.json", "No such file"]);
    let out = stride(&[
        "inspect",
        "--robot",
        dir.to_str().unwrap(),
        "--gait",
        GAIT,
        "--s",
        "0.3",
    ]);
    assert_rejected(&out, &["cannot read", "directory"]);
}

// --- Non-physical robot values --------------------------------------------------------------

#[test]
fn zero_or_negative_lengths_and_masses_are_named() {
    for (from, to, field) in [
        ("\"mass\": 3.3", "\"mass\": 0", "links.foot.mass"),
        ("\"mass\": 30", "\"mass\": -30", "links.trunk.mass"),
        ("\"length\": 0.23", "\"length\": 0", "links.foot.length"),
        (
            "\"length\": 0.3, \"mass\": 10",
            "\"length\": -0.3, \"mass\": 10",
            "links.thigh.length",
        ),
        ("\"height\": 0.1", "\"height\": 0", "foot_geometry.height"),
        ("\"heel\": 0.1", "\"heel\": -0.1", "foot_geometry.heel"),
    ] {
        solve_rejects(
            Some(&robot_with(from, to)),
            None,
            &[],
            &[&format!("invalid value of `{field}`")],
        );
    }
    solve_rejects(
        Some(&robot_with(
            "\"heel\": 0.1, \"toe\": 0.13",
            "\"heel\": 0, \"toe\": 0",
        )),
        None,
        &[],
        &["foot_geometry", "heel + toe must be positive"],
    );
}

#[test]
fn negative_inertia_and_a_centre_of_mass_off_its_link_are_named() {
    solve_rejects(
        Some(&robot_with("\"inertia\": 1.7", "\"inertia\": -1.7")),
        None,
        &[],
        &["links.trunk.inertia", "must not be negative"],
    );
    // A centre of mass 25 m along a 0.5 m trunk: most likely centimetres.
    for com in ["25", "-0.25"] {
        solve_rejects(
            Some(&robot_with("\"com\": 0.25", &format!("\"com\": {com}"))),
            None,
            &[],
            &["links.trunk.com", "must lie between 0 and 0.5"],
        );
    }
    for (com, needle) in [("[0.2, 0]", "forward offset"), ("[0, 0.2]", "depth below")] {
        solve_rejects(
            Some(&robot_with("\"com\": 0 }", &format!("\"com\": {com} }}"))),
            None,
            &[],
            &["links.foot.com", needle],
        );
    }
}

#[test]
fn non_positive_torque_limits_and_gravity_are_named() {
    for (from, to, field) in [
        ("\"knee\": 100", "\"knee\": 0", "torque_limits.knee"),
        ("\"hip\": 70 }", "\"hip\": -70 }", "torque_limits.hip"),
        ("\"ankle\": 70", "\"ankle\": 0", "torque_limits.ankle"),
        ("\"gravity\": 9.81", "\"gravity\": 0", "gravity"),
        ("\"gravity\": 9.81", "\"gravity\": -9.81", "gravity"),
    ] {
        solve_rejects(
            Some(&robot_with(from, to)),
            None,
            &[],
            &[&format!("invalid value of `{field}`"), "must be positive"],
        );
    }
}

// --- Non-physical gait values ---------------------------------------------------------------

#[test]
fn gait_values_out_of_range_are_named() {
    for (gait, field) in [
        (
            r#"{"step_length": 0.45, "s_c": -0.1, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "s_c",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "mu",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": -0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "mu",
        ),
        (
            r#"{"step_length": 0, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "step_length",
        ),
        (
            r#"{"step_length": -0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "step_length",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.5, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "pattern.x_e",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "pattern.apex_height",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": -0.01, "hip_bob": 0.02}}"#,
            "pattern.hip_margin",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": -0.01}}"#,
            "pattern.hip_bob",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": 1.5, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "pattern.apex_x",
        ),
    ] {
        solve_rejects(
            None,
            Some(gait),
            &[],
            &[&format!("invalid value of `{field}`")],
        );
    }
}

#[test]
fn a_leg_folded_too_far_says_so() {
    // Thigh 0.45 m, shin 0.15 m: the hip-ankle distance cannot fall below 0.3 m, and a hip
    // lowered by 0.3 m asks for less.
    let robot = robot_with(
        "\"shin\": { \"length\": 0.3, \"mass\": 5.7, \"inertia\": 0.02, \"com\": 0.15 }",
        "\"shin\": { \"length\": 0.15, \"mass\": 5.7, \"inertia\": 0.02, \"com\": 0.07 }",
    )
    .replacen(
        "\"length\": 0.3, \"mass\": 10",
        "\"length\": 0.45, \"mass\": 10",
        1,
    );
    solve_rejects(
        Some(&robot),
        Some(
            r#"{"step_length": 0.3, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.3, "hip_bob": 0.02}}"#,
        ),
        &[],
        &["out of reach", "below its shortest reach"],
    );
}

#[test]
fn limits_too_low_to_stand_give_an_infeasible_step_with_the_reason() {
    let dir = scratch();
    let robot = dir.join("weak.json");
    std::fs::write(&robot, robot_with("\"knee\": 100", "\"knee\": 20")).unwrap();
    let out_dir = dir.join("out");
    let out = stride(&[
        "solve",
        "--robot",
        robot.to_str().unwrap(),
        "--gait",
        GAIT,
        "--no-figures",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let err = stderr(&out);
    // Exit 3: infeasible, with the diagnosis on standard output and in summary.json.
    assert_eq!(out.status.code(), Some(3), "{err}");
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(
        report.contains("no step") && report.contains("stance knee torque"),
        "{report}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "infeasible");
    assert!(summary["step_time_s"].is_null());
    let message = summary["infeasible"]["message"].as_str().unwrap();
    assert!(
        message.contains("stance knee torque <= 20.0 N m"),
        "{message}"
    );
    let remedies = summary["infeasible"]["remedies"].to_string();
    assert!(remedies.contains("stance knee torque limit"), "{remedies}");
    assert!(remedies.contains("(now 20.0)"), "{remedies}");
    // Complete files only: no temporary file of the atomic writes is left behind.
    for entry in std::fs::read_dir(&out_dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "left {name}");
    }
}

// --- Bad command-line values ----------------------------------------------------------------

#[test]
fn a_path_parameter_outside_the_step_is_rejected() {
    for s in ["1.5", "NaN"] {
        inspect_rejects(&["--s", s], &["outside the step [0, 1]"]);
    }
    // Both spellings reach the validation (negative numbers are values, not options).
    inspect_rejects(&["--s=-0.1"], &["s = -0.1 is outside the step [0, 1]"]);
    inspect_rejects(&["--s", "-0.1"], &["s = -0.1 is outside the step [0, 1]"]);
    inspect_rejects(&["--s", "abc"], &["invalid value 'abc' for '--s <S>'"]);
    inspect_rejects(&[], &["--s <S>"]);
}

#[test]
fn bad_step_length_overrides_are_rejected() {
    // Both spellings reach the validation (negative numbers are values, not options).
    inspect_rejects(
        &["--s", "0.3", "--step-length", "-1"],
        &["invalid value of `step_length`", "must be positive, got -1"],
    );
    inspect_rejects(
        &["--s", "0.3", "--step-length=-1"],
        &["invalid value of `step_length`", "must be positive, got -1"],
    );
    for (d, needle) in [
        ("0", "must be positive"),
        ("inf", "must be a finite number"),
        ("NaN", "must be a finite number"),
    ] {
        solve_rejects(
            None,
            None,
            &["--step-length", d],
            &["`step_length`", needle],
        );
    }
    solve_rejects(
        None,
        None,
        &["--step-length", "abc"],
        &["invalid value 'abc' for '--step-length <M>'"],
    );
}

/// `stride sweep` with extra arguments; asserts the rejection and no output folder.
fn sweep_rejects(extra: &[&str], needles: &[&str]) {
    let dir = scratch();
    let out_dir = dir.join("out");
    let mut args = vec![
        "sweep",
        "--robot",
        ROBOT,
        "--gait",
        GAIT,
        "--no-refine",
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    assert_rejected(&stride(&args), needles);
    assert!(!out_dir.exists(), "a rejected sweep left its folder");
}

#[test]
fn bad_sweep_grids_and_shards_are_rejected() {
    sweep_rejects(
        &["--count", "0"],
        &["--count must be between 1 and 10000, got 0"],
    );
    sweep_rejects(
        &["--from", "0.5", "--to", "0.4"],
        &["--to must be at least --from, got --from 0.5 and --to 0.4"],
    );
    sweep_rejects(
        &["--from=-1"],
        &[
            "--from is not a valid gait value",
            "`step_length`: must be positive, got -1",
        ],
    );
    for shard in ["3/2", "0/2", "1/0"] {
        sweep_rejects(
            &["--shard", shard],
            &[&format!("--shard: K/N needs 1 <= K <= N, got {shard}")],
        );
    }
    sweep_rejects(
        &["--shard", "x"],
        &["--shard: must be K/N with whole numbers K and N, got \"x\""],
    );
    sweep_rejects(
        &["--shard", "a/2"],
        &["--shard: must be K/N with whole numbers K and N, got \"a/2\""],
    );
    sweep_rejects(&["--count", "-3"], &["'-3'"]);
}

/// `stride optimize` with extra arguments; asserts the rejection and no output folder.
fn optimize_rejects(extra: &[&str], needles: &[&str]) {
    let dir = scratch();
    let out_dir = dir.join("out");
    let mut args = vec![
        "optimize",
        "--robot",
        ROBOT,
        "--gait",
        GAIT,
        "--no-figures",
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    assert_rejected(&stride(&args), needles);
    assert!(!out_dir.exists(), "a rejected optimization left its folder");
}

#[test]
fn bad_optimization_requests_are_rejected() {
    optimize_rejects(
        &["--vary", "step_length=0.3"],
        &["--vary must be KEY=LO..HI (e.g. step_length=0.3..0.6), got \"step_length=0.3\""],
    );
    optimize_rejects(
        &["--vary", "mu=0.1..0.3"],
        &["`mu` cannot be varied: the keys are step_length, s_c, x_s, x_e, theta"],
    );
    optimize_rejects(
        &["--vary", "s_c=0.5..1.5"],
        &[
            "the bound 1.5 of `s_c` is not a valid gait value",
            "must lie strictly between 0 and 1",
        ],
    );
    optimize_rejects(
        &["--vary", "theta=0.4..0.2"],
        &["the range of `theta` must have LO < HI, both finite, got 0.4..0.2"],
    );
    optimize_rejects(
        &["--vary", "x_s=-0.6..-0.4", "--vary", "x_e=0.4..0.6"],
        &["`x_e` is varied twice (x_s and x_e are one key: x_e = 1 + x_s)"],
    );
    optimize_rejects(
        &["--budget", "0"],
        &["--budget must be at least --starts and at most 1000000, got 0"],
    );
    optimize_rejects(&["--starts", "0"], &["--starts must be 1 to 1024, got 0"]);
}

#[test]
fn bad_solver_steps_are_rejected() {
    for ds in ["0", "0.2", "NaN"] {
        solve_rejects(
            None,
            None,
            &["--ds", ds],
            &["--ds must be between 0.0001 and 0.1"],
        );
    }
}

#[test]
fn missing_arguments_and_unknown_flags_are_usage_errors() {
    let out = stride(&["solve", "--gait", GAIT]);
    assert_rejected(&out, &["--robot <ROBOT>"]);
    // Bad input is exit 1 (2 means a check failed).
    assert_eq!(out.status.code(), Some(1));
    let out = stride(&["solve", "--robot", ROBOT, "--gait", GAIT, "--fast"]);
    assert_rejected(&out, &["unexpected argument '--fast'"]);
}

#[test]
fn an_output_folder_that_cannot_be_created_is_an_error() {
    let dir = scratch();
    let file = dir.join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let target = file.join("out");
    let out = stride(&[
        "solve",
        "--robot",
        ROBOT,
        "--gait",
        GAIT,
        "--no-figures",
        "--out",
        target.to_str().unwrap(),
    ]);
    assert_rejected(&out, &["cannot create", "a-file/out"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
    let out = stride(&[
        "sweep",
        "--robot",
        ROBOT,
        "--gait",
        GAIT,
        "--count",
        "1",
        "--no-refine",
        "--out",
        target.to_str().unwrap(),
    ]);
    assert_rejected(&out, &["cannot create"]);
}

#[test]
fn merging_or_indexing_folders_that_are_not_results_is_an_error() {
    let dir = scratch();
    let out = stride(&[
        "merge",
        "--out",
        dir.join("merged").to_str().unwrap(),
        dir.to_str().unwrap(),
    ]);
    assert_rejected(&out, &["has no points.jsonl: not a sweep shard"]);
    assert!(!dir.join("merged").exists());
    let out = stride(&[
        "index",
        "--out",
        dir.join("index.html").to_str().unwrap(),
        dir.join("nope").to_str().unwrap(),
    ]);
    assert_rejected(&out, &["cannot list", "nope"]);
    assert!(!dir.join("index.html").exists());
}

#[test]
fn sweep_values_out_of_range_are_rejected_up_front() {
    // `--s-c` and `--mu` values are checked before any point is solved.
    for (arg, needle) in [
        (
            "--s-c=1.5",
            "--s-c is not a valid gait value: invalid value of `s_c`: must lie strictly between 0 \
             and 1 (both phases must exist), got 1.5",
        ),
        (
            "--s-c=0",
            "--s-c is not a valid gait value: invalid value of `s_c`: must lie strictly between 0 \
             and 1 (both phases must exist), got 0",
        ),
        (
            "--mu=-1",
            "--mu is not a valid gait value: invalid value of `mu`: must be positive, got -1",
        ),
        (
            "--mu",
            "--mu is not a valid gait value: invalid value of `mu`: must be positive, got -1",
        ),
    ] {
        let mut extra = vec!["--count", "2", arg];
        if arg == "--mu" {
            extra.push("-1");
        }
        sweep_rejects(&extra, &[needle]);
    }
}
