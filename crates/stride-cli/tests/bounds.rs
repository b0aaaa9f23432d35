//! Bounds and messages: the caps of `--count` and `--threads`, every range `--help` states
//! is the one enforced, the model's ranges of the robot and gait values (rejected by name
//! with the range), byte-order marks and comments in JSON files, and short numbers in
//! messages. Each case is a row of `docs/bad_input.md`.

#![allow(clippy::unwrap_used)]

mod common;

use common::{root, stderr, stride};
use std::path::PathBuf;
use std::process::Output;
use stride_dynamics::{Range, RobotRanges};
use stride_gait::GaitRanges;

const ROBOT: &str = "data/robots/table2.json";
const GAIT: &str = "data/gaits/example1.json";

/// A fresh scratch folder for one case.
fn scratch() -> PathBuf {
    common::scratch("bounds")
}

/// Exit 1, no panic, every needle in the message, and no number longer than 20 characters.
fn rejected(out: &Output, needles: &[&str]) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    let longest = err
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest <= 20, "a long number in: {err}");
    err
}

/// `stride sweep` of the paper's files into a fresh folder with `extra`; the folder must
/// not exist afterwards when the run is refused.
fn sweep_refused(extra: &[&str], needles: &[&str]) {
    let out_dir = scratch().join("out");
    let mut args = vec![
        "sweep",
        "--robot",
        ROBOT,
        "--gait",
        GAIT,
        "--no-refine",
        "--out",
    ];
    args.push(out_dir.to_str().unwrap());
    args.extend_from_slice(extra);
    let started = std::time::Instant::now();
    rejected(&stride(&args), needles);
    assert!(started.elapsed().as_secs() < 10, "the refusal took long");
    assert!(!out_dir.exists(), "a refused sweep left its folder");
}

/// A one-point sweep of the paper's files with `extra`; must succeed.
fn sweep_accepted(extra: &[&str]) {
    let out_dir = scratch().join("out");
    let mut args = vec![
        "sweep",
        "--robot",
        ROBOT,
        "--gait",
        GAIT,
        "--no-refine",
        "--count",
        "1",
        "--from",
        "0.45",
        "--to",
        "0.45",
        "--out",
    ];
    args.push(out_dir.to_str().unwrap());
    args.extend_from_slice(extra);
    let out = stride(&args);
    assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
}

/// `--help` of `command`, with its line breaks and indentation collapsed to single spaces.
fn help(command: &str) -> String {
    let out = stride(&[command, "--help"]);
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn count_threads_and_grid_size_are_capped() {
    let h = help("sweep");
    for stated in [
        "Number of step lengths, 1 to 10000",
        "at most 100000 points",
        "Worker threads, 1 to 256 (default, or 0: all cores)",
    ] {
        assert!(h.contains(stated), "`{stated}` not in: {h}");
    }
    sweep_refused(
        &["--count", "1000000000"],
        &["--count must be between 1 and 10000, got 1000000000"],
    );
    sweep_refused(
        &["--count", "10001"],
        &["--count must be between 1 and 10000"],
    );
    sweep_refused(
        &[
            "--count",
            "10000",
            "--mu",
            "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1,1.1",
        ],
        &["the grid has 110000 points", "at most 100000"],
    );
    sweep_refused(
        &["--threads", "5000"],
        &["--threads must be between 0 (all cores) and 256, got 5000"],
    );
    sweep_refused(&["--threads", "257"], &["--threads must be between"]);
    sweep_refused(
        &["--count", "3", "--shard", "4/4"],
        &["--shard 4/4: the grid has only 3 points"],
    );
    sweep_accepted(&["--threads", "256"]);
}

#[test]
fn the_ds_range_of_the_help_is_the_one_enforced() {
    let h = help("solve");
    assert!(h.contains("from 0.0001 to 0.1"), "{h}");
    // Both ends solve; just outside them, and the 1e-5 that reached the solver before, is
    // refused up front with the range and a short number, never as a solver failure.
    sweep_accepted(&["--ds", "0.0001"]);
    sweep_accepted(&["--ds", "0.1"]);
    for (ds, got) in [
        ("0.0000999", "got 9.99e-5"),
        ("1e-5", "got 1e-5"),
        ("0.1001", "got 0.1001"),
    ] {
        let err = stderr(&stride(&[
            "solve",
            "--robot",
            ROBOT,
            "--gait",
            GAIT,
            "--no-figures",
            "--out",
            scratch().join("out").to_str().unwrap(),
            "--ds",
            ds,
        ]));
        assert!(err.contains("--ds must be between 0.0001 and 0.1"), "{err}");
        assert!(err.contains(got), "{err}");
        assert!(!err.contains("solver failure"), "{err}");
    }
}

#[test]
fn sweep_values_take_the_gait_files_ranges() {
    let h = help("sweep");
    let g = GaitRanges::MODEL;
    for stated in [
        format!("{} to {} m", g.step_length.min, g.step_length.max),
        format!("each {} to {}", g.mu.min, g.mu.max),
        "each strictly between 0 and 1".to_string(),
    ] {
        assert!(h.contains(&stated), "`{stated}` not in: {h}");
    }
    sweep_refused(
        &["--from", "1e-300"],
        &[
            "--from is not a valid gait value",
            "between 0.001 and 400 m",
            "got 1e-300",
        ],
    );
    sweep_refused(
        &["--to", "1e308"],
        &["--to is not a valid gait value", "got 1e308"],
    );
    sweep_refused(
        &["--mu", "1e9"],
        &["--mu is not a valid gait value", "got 1e9"],
    );
    sweep_accepted(&["--mu", "0.001,10000"]);
}

/// A robot of Table II with the value at `field` (dotted path) set to `v`.
fn robot_with(field: &str, v: f64) -> String {
    let mut robot: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root().join(ROBOT)).unwrap()).unwrap();
    *field
        .split('.')
        .fold(&mut robot, |node, key| &mut node[key]) = serde_json::json!(v);
    robot.to_string()
}

/// Example 1 with the value at `field` (dotted path) set to `v`.
fn gait_with(field: &str, v: f64) -> String {
    let mut gait: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root().join(GAIT)).unwrap()).unwrap();
    *field.split('.').fold(&mut gait, |node, key| &mut node[key]) = serde_json::json!(v);
    gait.to_string()
}

/// `stride inspect` of these robot and gait texts.
fn inspect(robot: &str, gait: &str) -> Output {
    let dir = scratch();
    std::fs::write(dir.join("robot.json"), robot).unwrap();
    std::fs::write(dir.join("gait.json"), gait).unwrap();
    stride(&[
        "inspect",
        "--robot",
        dir.join("robot.json").to_str().unwrap(),
        "--gait",
        dir.join("gait.json").to_str().unwrap(),
        "--s",
        "0.3",
    ])
}

fn table2() -> String {
    std::fs::read_to_string(root().join(ROBOT)).unwrap()
}

fn example1() -> String {
    std::fs::read_to_string(root().join(GAIT)).unwrap()
}

/// Both ends of `range` load; beyond them (and the overflowing `far` values) the field is
/// named with the range and the value printed short.
fn check_range(
    field: &str,
    range: Range,
    far: &[f64],
    text_with: fn(&str, f64) -> String,
    robot: bool,
) {
    let run = |v: f64| {
        let t = text_with(field, v);
        if robot {
            inspect(&t, &example1())
        } else {
            inspect(&table2(), &t)
        }
    };
    for v in [range.min, range.max] {
        let out = run(v);
        let err = stderr(&out);
        // An end may be out of reach for the legs, but never rejected as out of range.
        assert!(
            !err.contains("the range of the model"),
            "{field} = {v}: {err}"
        );
    }
    let outside = [range.min * 0.5, range.max * 2.0];
    for v in outside.iter().chain(far).copied().filter(|v| *v > 0.0) {
        let err = rejected(
            &run(v),
            &[
                &format!("invalid value of `{field}`"),
                &format!("must be {range}"),
            ],
        );
        assert!(
            err.contains(&format!("got {}", stride_dynamics::Num(v))),
            "{err}"
        );
    }
}

#[test]
fn values_that_overflow_the_model_are_rejected_by_name_with_the_range() {
    let r = RobotRanges::MODEL;
    let huge = [1e300, 1e308];
    check_range("gravity", r.gravity, &[1e-20, 1e300], robot_with, true);
    check_range("links.thigh.length", r.length, &huge, robot_with, true);
    check_range(
        "links.shin.mass",
        r.mass,
        &[1e-308, 1e308],
        robot_with,
        true,
    );
    check_range("links.trunk.inertia", r.inertia, &huge, robot_with, true);
    check_range("foot_geometry.height", r.length, &huge, robot_with, true);
    check_range(
        "torque_limits.knee",
        r.torque_limit,
        &[1e-300, 1e308],
        robot_with,
        true,
    );
    let g = GaitRanges::MODEL;
    check_range(
        "step_length",
        g.step_length,
        &[1e-300, 1e308],
        gait_with,
        false,
    );
    check_range("mu", g.mu, &[1e9], gait_with, false);
    check_range(
        "pattern.apex_height",
        g.apex_height,
        &huge,
        gait_with,
        false,
    );
    check_range("pattern.hip_margin", g.hip_offset, &huge, gait_with, false);
    check_range("pattern.theta", g.coefficient, &huge, gait_with, false);
}

#[test]
fn the_gravity_that_stalled_the_profile_leaves_no_folder() {
    let dir = scratch();
    std::fs::write(dir.join("robot.json"), robot_with("gravity", 1e-20)).unwrap();
    let out_dir = dir.join("out");
    let out = stride(&[
        "solve",
        "--robot",
        dir.join("robot.json").to_str().unwrap(),
        "--gait",
        GAIT,
        "--no-figures",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let err = rejected(
        &out,
        &[
            "invalid value of `gravity`: must be between 0.01 and 1000 m/s^2",
            "got 1e-20",
        ],
    );
    assert!(!err.contains("profile"), "{err}");
    assert!(!out_dir.exists());
}

#[test]
fn byte_order_marks_and_comments_get_their_own_message() {
    let dir = scratch();
    let gait_file = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        stride(&[
            "inspect",
            "--robot",
            ROBOT,
            "--gait",
            p.to_str().unwrap(),
            "--s",
            "0.3",
        ])
    };
    let mut bom = vec![0xEF, 0xBB, 0xBF];
    bom.extend_from_slice(example1().as_bytes());
    rejected(
        &gait_file("bom.json", &bom),
        &["bom.json: the file starts with a byte-order mark (bytes EF BB BF)"],
    );
    let mut utf16 = vec![0xFE, 0xFF];
    utf16.extend(example1().encode_utf16().flat_map(u16::to_be_bytes));
    rejected(
        &gait_file("utf16.json", &utf16),
        &["the file is UTF-16 (big-endian) text (it starts with the byte-order mark FE FF)"],
    );
    rejected(
        &gait_file(
            "latin1.json",
            b"{\"step_length\": 0.45, \"s_c\": 0.8, \"mu\": 0.2 \xe9}",
        ),
        &["the file is not UTF-8 text (byte 44 is not valid UTF-8)"],
    );
    for (mark, edited) in [
        (
            "//",
            example1().replacen("\"s_c\": 0.8,", "\"s_c\": 0.8, // single support", 1),
        ),
        (
            "/*",
            example1().replacen("\"mu\": 0.2,", "\"mu\": 0.2, /* rubber */", 1),
        ),
        ("#", example1().replacen("{", "{\n# Example 1", 1)),
    ] {
        let err = rejected(
            &gait_file("comment.json", edited.as_bytes()),
            &[
                &format!("a comment (`{mark}`) at line"),
                "JSON has no comments",
            ],
        );
        assert!(!err.contains("key must be a string"), "{err}");
    }
    // A `#` or `//` inside a string is text, not a comment.
    let named = table2().replacen("Table II (Example 1)", "Table II # //", 1);
    let out = inspect(&named, &example1());
    assert!(out.status.success(), "{}", stderr(&out));
    let comment = rejected(
        &inspect(
            &table2().replacen("\"gravity\": 9.81,", "\"gravity\": 9.81, // m/s^2", 1),
            &example1(),
        ),
        &["a comment (`//`) at line 3 column 20"],
    );
    assert!(comment.contains("robot.json"), "{comment}");
}

#[test]
fn numbers_in_messages_are_short() {
    let pattern = example1().replacen("\"x_e\": 0.455", "\"x_e\": 0.5", 1);
    rejected(
        &inspect(&table2(), &pattern),
        &["must equal 1 + x_s = 0.455 (", "got 0.5"],
    );
    rejected(
        &stride(&["inspect", "--robot", ROBOT, "--gait", GAIT, "--s", "1e308"]),
        &["s = 1e308 is outside the step [0, 1]"],
    );
    rejected(
        &inspect(&table2(), &gait_with("step_length", 399.0)),
        &["step length 399 m is out of reach", "= 1.2 m"],
    );
}
