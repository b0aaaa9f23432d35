//! `stride verify DIR` on what `stride solve` writes: exit 0 on the solution, exit 2 on a
//! corrupted time series or corrupted inputs, a clear error when the inputs are missing;
//! `summary.json` carries the same certificate.

#![allow(clippy::unwrap_used)]

mod common;

use common::{solve_example1, stride};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-verify-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Solve Example 1 into a fresh folder.
fn solved(name: &str) -> PathBuf {
    let dir = scratch(name);
    solve_example1(&dir, &[]);
    dir
}

fn verify(dir: &Path, extra: &[&str]) -> (Option<i32>, serde_json::Value, String) {
    let mut args = vec!["verify", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = stride(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code(), json, err)
}

#[test]
fn a_solution_is_certified_by_solve_and_by_verify_alike() {
    let dir = solved("good");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let inputs: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("inputs.json")).unwrap()).unwrap();
    assert_eq!(inputs["gait"]["step_length"], 0.45);
    assert_eq!(inputs["robot"]["torque_limits"]["knee"], 100.0);
    let (code, json, err) = verify(&dir, &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("certified"), "{err}");
    assert_eq!(json["verification"], summary["verification"]);
    assert_eq!(json["verification"]["passed"], true);
    let eom = &json["verification"]["equations_of_motion"];
    assert!(eom["typical"].as_f64().unwrap() < 1e-6, "{eom}");
    assert!(
        json["forward_simulation"]["hip_drift_end_m"]
            .as_f64()
            .unwrap()
            < 1e-5,
        "{json}"
    );
    assert_eq!(json["forward_simulation"], summary["forward_simulation"]);
}

/// Multiply the column `name` of `dir/profile.csv` by `factor`.
fn scale_column(dir: &Path, name: &str, factor: f64) {
    let path = dir.join("profile.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let col = header.split(',').position(|c| c == name).unwrap();
    let mut out = format!("{header}\n");
    for line in lines {
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        let v: f64 = cells[col].parse().unwrap();
        cells[col] = (v * factor).to_string();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    std::fs::write(&path, out).unwrap();
}

#[test]
fn a_torque_scaled_by_5_percent_fails_verification() {
    let dir = solved("torque");
    scale_column(&dir, "tau_stance_knee", 1.05);
    let (code, json, err) = verify(&dir, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("NOT CERTIFIED"), "{err}");
    assert_eq!(json["verification"]["passed"], false);
    let eom = &json["verification"]["equations_of_motion"];
    let typical = eom["typical"].as_f64().unwrap();
    let resolution = eom["resolution"].as_f64().unwrap();
    assert!(typical > 1e4 * resolution, "{eom}");
}

#[test]
fn a_heavier_robot_in_the_inputs_fails_verification() {
    let dir = solved("mass");
    let mut robot: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("inputs.json")).unwrap()).unwrap();
    let robot = &mut robot["robot"];
    let trunk = &mut robot["links"]["trunk"]["mass"];
    *trunk = serde_json::json!(trunk.as_f64().unwrap() * 1.05);
    // Checked against a heavier robot given on the command line (the folder untouched):
    // the physics fails, the folder itself is whole.
    let heavier = scratch("mass-robot").join("heavier.json");
    std::fs::write(&heavier, serde_json::to_string_pretty(robot).unwrap()).unwrap();
    let (code, json, err) = verify(&dir, &["--robot", heavier.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(json["verification"]["passed"], false);
    assert_eq!(json["verification"]["failed"][0], "equations_of_motion");
    assert_eq!(json["files"]["passed"], true);
    // The same check passes against the robot file the solution was solved for.
    let (code, _, err) = verify(
        &dir,
        &[
            "--robot",
            "data/robots/table2.json",
            "--gait",
            "data/gaits/example1.json",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    // A heavier robot written into the folder's inputs.json: the physics fails, and the
    // file is no longer the one the run wrote.
    let path = dir.join("inputs.json");
    let mut inputs: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    inputs["robot"] = robot.clone();
    std::fs::write(&path, serde_json::to_string_pretty(&inputs).unwrap()).unwrap();
    let (code, json, err) = verify(&dir, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(json["verification"]["passed"], false);
    assert_eq!(json["files"]["problems"][0]["kind"], "changed", "{json}");
}

#[test]
fn missing_inputs_are_an_error_that_says_what_to_pass() {
    let dir = solved("missing");
    std::fs::remove_file(dir.join("inputs.json")).unwrap();
    let (code, _, err) = verify(&dir, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("inputs.json") && err.contains("--robot"),
        "{err}"
    );
    let empty = scratch("empty");
    let (code, _, err) = verify(
        &empty,
        &[
            "--robot",
            "data/robots/table2.json",
            "--gait",
            "data/gaits/example1.json",
        ],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("run.json") && err.contains("written by `stride solve`"),
        "{err}"
    );
}
