//! The `stride` binary on good and bad input: clear errors that name the field or the
//! reason, a non-zero exit, no panic and no half-written output.

#![allow(clippy::unwrap_used)]

mod common;

use common::{root, solve_example1, stride};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run `inspect` with a gait or robot file of the given text and return stderr; asserts a
/// non-zero exit and no panic.
fn fails_with(robot: Option<&str>, gait: Option<&str>, extra: &[&str]) -> String {
    let dir = scratch("bad");
    let robot_path = match robot {
        Some(text) => {
            let p = dir.join("robot.json");
            std::fs::write(&p, text).unwrap();
            p
        }
        None => root().join("data/robots/table2.json"),
    };
    let gait_path = match gait {
        Some(text) => {
            let p = dir.join("gait.json");
            std::fs::write(&p, text).unwrap();
            p
        }
        None => root().join("data/gaits/example1.json"),
    };
    let mut args = vec![
        "inspect",
        "--robot",
        robot_path.to_str().unwrap(),
        "--gait",
        gait_path.to_str().unwrap(),
        "--s",
        "0.3",
    ];
    args.extend_from_slice(extra);
    let out = stride(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "expected failure: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn example_robot() -> String {
    std::fs::read_to_string(root().join("data/robots/table2.json")).unwrap()
}

#[test]
fn inspect_prints_the_spec_object() {
    let out = stride(&[
        "inspect",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--s",
        "0.3",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["phase"], "ssp");
    for key in ["q", "dq_ds", "d2q_ds2", "bias_at_unit_speed", "gravity"] {
        assert_eq!(v[key].as_array().unwrap().len(), 9, "{key}");
    }
    assert_eq!(v["mass_matrix"].as_array().unwrap().len(), 9);
    for p in [
        "hip",
        "stance_knee",
        "stance_ankle",
        "stance_heel",
        "stance_toe",
        "swing_knee",
        "swing_ankle",
        "swing_heel",
        "swing_toe",
        "com",
    ] {
        assert_eq!(v["points"][p].as_array().unwrap().len(), 2, "{p}");
    }
    // x(s) = 0.45 s - 0.196 (Eq 33).
    assert!((v["q"][7].as_f64().unwrap() - (0.45 * 0.3 - 0.1962)).abs() < 1e-12);
    assert!(v["b_max"].as_f64().unwrap() > 0.0);
}

#[test]
fn malformed_json_is_an_error_with_its_place() {
    let err = fails_with(None, Some("{\"step_length\": 0.45,"), &[]);
    assert!(err.contains("gait.json"), "{err}");
}

#[test]
fn unknown_and_missing_fields_are_named() {
    let err = fails_with(
        None,
        Some(
            r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "speed": 3, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
        ),
        &[],
    );
    assert!(err.contains("speed"), "{err}");
    let err = fails_with(
        None,
        Some(
            r#"{"step_length": 0.45, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
        ),
        &[],
    );
    assert!(err.contains("s_c"), "{err}");
    let robot = example_robot().replace("\"gravity\": 9.81,", "");
    let err = fails_with(Some(&robot), None, &[]);
    assert!(err.contains("gravity"), "{err}");
}

#[test]
fn non_physical_values_are_named() {
    let robot = example_robot().replace("\"mass\": 5.7", "\"mass\": -5.7");
    let err = fails_with(Some(&robot), None, &[]);
    assert!(err.contains("links.shin.mass"), "{err}");
    let robot = example_robot().replace("\"length\": 0.5", "\"length\": 0");
    let err = fails_with(Some(&robot), None, &[]);
    assert!(err.contains("links.trunk.length"), "{err}");
    // JSON has no NaN: the parser rejects it, naming the place.
    let robot = example_robot().replace("\"inertia\": 0.02", "\"inertia\": NaN");
    let err = fails_with(Some(&robot), None, &[]);
    assert!(err.contains("robot.json"), "{err}");
    for s_c in ["0", "1", "1.2"] {
        let gait = format!(
            r#"{{"step_length": 0.45, "s_c": {s_c}, "mu": 0.2, "pattern": {{"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}}}"#
        );
        let err = fails_with(None, Some(&gait), &[]);
        assert!(err.contains("s_c"), "s_c = {s_c}: {err}");
    }
}

#[test]
fn a_step_out_of_reach_says_so() {
    let err = fails_with(None, None, &["--step-length", "1.3"]);
    assert!(err.contains("out of reach"), "{err}");
    let err = fails_with(None, None, &["--step-length", "0.9"]);
    assert!(err.contains("out of reach"), "{err}");
}

#[test]
fn solve_writes_the_three_files_and_the_same_bytes_twice() {
    let a = scratch("solve-a");
    let b = scratch("solve-b");
    for dir in [&a, &b] {
        solve_example1(dir, &[]);
    }
    for f in ["summary.json", "nfb.csv", "profile.csv"] {
        let x = std::fs::read(a.join(f)).unwrap();
        let y = std::fs::read(b.join(f)).unwrap();
        assert!(!x.is_empty(), "{f}");
        assert_eq!(x, y, "{f} differs between runs");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    for key in [
        "step_length_m",
        "s_c",
        "mu",
        "step_time_s",
        "speed_kmh",
        "sdot_start",
        "sdot_end",
        "sdot_i_max",
        "sdot_f_max",
        "critical_points",
        "switch_points",
        "samples",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    let profile = std::fs::read_to_string(a.join("profile.csv")).unwrap();
    assert!(profile.starts_with(
        "t,s,sdot,sddot,tau_stance_ankle,tau_stance_knee,tau_stance_hip,tau_swing_hip,tau_swing_knee,tau_swing_ankle"
    ));
    let nfb = std::fs::read_to_string(a.join("nfb.csv")).unwrap();
    assert!(nfb.starts_with("s,sdot_max"));
}

#[test]
fn a_sweep_can_be_sharded_resumed_and_merged() {
    let base = scratch("sweep");
    let common = [
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--from",
        "0.40",
        "--to",
        "0.50",
        "--count",
        "3",
        "--no-refine",
    ];
    let mut dirs = Vec::new();
    for k in ["1/2", "2/2"] {
        let dir = base.join(k.replace('/', "of"));
        let mut args = vec!["sweep", "--shard", k, "--out", dir.to_str().unwrap()];
        args.extend_from_slice(&common);
        let out = stride(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dirs.push(dir);
    }
    let merged = base.join("merged");
    let mut args = vec!["merge", "--out", merged.to_str().unwrap()];
    args.extend(dirs.iter().map(|d| d.to_str().unwrap()));
    assert!(stride(&args).status.success());
    let whole = base.join("whole");
    let mut args = vec!["sweep", "--out", whole.to_str().unwrap()];
    args.extend_from_slice(&common);
    assert!(stride(&args).status.success());
    let points = |dir: &Path| -> serde_json::Value {
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("sweep.json")).unwrap()).unwrap();
        v["points"].clone()
    };
    assert_eq!(points(&merged), points(&whole));
    assert_eq!(points(&whole).as_array().unwrap().len(), 3);
    assert_eq!(points(&whole)[2]["status"], "infeasible");
    // Resume: a complete log means nothing is solved again and the result is the same.
    let mut args = vec!["sweep", "--resume", "--out", whole.to_str().unwrap()];
    args.extend_from_slice(&common);
    let out = stride(&args);
    assert!(String::from_utf8_lossy(&out.stderr).contains("0 points solved"));
    assert_eq!(points(&whole), points(&base.join("whole")));
}

/// A sweep whose every point is infeasible says that there is no fastest step, and names
/// none.
#[test]
fn an_all_infeasible_sweep_says_there_is_no_fastest_step() {
    let out = scratch("all-infeasible");
    let res = common::sweep_example1(&out, &["--from", "0.5", "--to", "0.55", "--count", "2"]);
    assert!(res.status.success(), "{}", common::stderr(&res));
    let table = String::from_utf8_lossy(&res.stdout);
    assert!(table.contains("no certified point"), "{table}");
    assert!(!table.contains("fastest (refined"), "{table}");
}
