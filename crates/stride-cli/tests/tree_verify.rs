//! `stride verify` of a tree robot's run folder (docs/own_robot.md, docs/formats.md): RABBIT
//! solved by `stride solve` is certified from its files alone, with the same certificate
//! as the solver's in-memory check of the rows; a torque off by 2 % in one row of
//! `trajectory.csv` fails the equations of motion (and the folder check, and the
//! equations of motion alone once the manifest is stamped again), a heavier torso given
//! with `--robot` fails them too, a cut or thinned series fails the whole step; a missing or malformed `trajectory.csv` is unreadable
//! input naming the file, line and column; an infeasible run exits with its status.

#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

use common::{knot_gait_with, restamp, root, scratch, solve_to, stderr, stride};
use serde_json::Value;

const RABBIT: &str = "data/robots/rabbit.json";
const RABBIT_KNOTS: &str = "data/gaits/rabbit_knots.json";

/// RABBIT solved once without figures: its folder.
fn rabbit() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("tree-verify").join("rabbit");
        let out = solve_to(RABBIT, Path::new(RABBIT_KNOTS), &dir, &["--no-figures"]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        dir
    })
}

/// A copy of RABBIT's folder (its files; it has no subfolder) to edit.
fn rabbit_copy(name: &str) -> PathBuf {
    let dir = scratch(name).join("run");
    std::fs::create_dir_all(&dir).unwrap();
    for entry in std::fs::read_dir(rabbit()).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), dir.join(entry.file_name())).unwrap();
    }
    dir
}

fn verify(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["verify", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = stride(&args);
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    out
}

fn stdout_json(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", stderr(out)))
}

fn failed(out: &Value) -> Vec<String> {
    out["verification"]["failed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_solved_tree_folder_is_certified_from_its_files() {
    let dir = rabbit();
    let out = verify(dir, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stderr(&out).contains("certified: every check passed"));
    let json = stdout_json(&out);
    assert_eq!(json["certified"], true);
    assert_eq!(json["files"]["passed"], true);
    assert!(json["forward_simulation"]["base_drift_m"].as_f64().unwrap() < 1e-3);
    // The rows read back from trajectory.csv are those the solver checked in memory: the
    // same certificate (the solver's has no whole-step check).
    let summary = read_json(&dir.join("summary.json"));
    let mut from_file = json["verification"].clone();
    let whole = from_file
        .as_object_mut()
        .unwrap()
        .remove("whole_step")
        .unwrap();
    let mut in_memory = summary["verification"].clone();
    in_memory.as_object_mut().unwrap().remove("whole_step");
    assert_eq!(from_file, in_memory);
    assert_eq!(whole["defects"], serde_json::json!([]));
    assert_eq!(whole["step_time_s"], summary["step_time_s"]);
    // inputs.json holds the robot, the gait and its knots (that they read back exactly is
    // tested in stride-biped's tests/tree_verify.rs).
    let inputs = read_json(&dir.join("inputs.json"));
    assert_eq!(
        inputs["robot"]["name"],
        read_json(&root().join(RABBIT))["name"]
    );
    assert_eq!(inputs["gait"]["path"]["knots"], "rabbit_knots.csv");
    assert!(inputs["knots"]["knots"].as_array().unwrap().len() > 4);
}

/// RABBIT's torque limit, N m (every actuator's).
const RABBIT_TORQUE_LIMIT: f64 = 75.0;

/// The `(line index, column index)` of the largest torque of `text` (a trajectory.csv)
/// below 2/3 of the limit: 2 % more keeps it within the limit.
fn largest_torque(text: &str) -> (usize, usize) {
    let lines: Vec<&str> = text.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let mut best = (0, 0, 0.0_f64);
    for (i, line) in lines.iter().enumerate().skip(1) {
        for (j, cell) in line.split(',').enumerate() {
            let value: f64 = cell.parse().unwrap_or(0.0);
            let within = value.abs() < RABBIT_TORQUE_LIMIT * 2.0 / 3.0;
            if header[j].starts_with("tau_") && within && value.abs() > best.2 {
                best = (i, j, value.abs());
            }
        }
    }
    (best.0, best.1)
}

#[test]
fn a_torque_off_by_two_percent_fails_the_equations_of_motion() {
    let dir = rabbit_copy("tree-verify-torque");
    let path = dir.join("trajectory.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let (line, column) = largest_torque(&text);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[line].split(',').map(str::to_string).collect();
    let tau: f64 = cells[column].parse().unwrap();
    cells[column] = (tau * 1.02).to_string();
    lines[line] = cells.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();

    let out = verify(&dir, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let json = stdout_json(&out);
    assert_eq!(json["certified"], false);
    assert_eq!(failed(&json), vec!["equations_of_motion".to_string()]);
    assert_eq!(json["files"]["passed"], false);
    assert!(stderr(&out).contains("trajectory.csv is not the file the run wrote"));

    // Stamped again, the folder check passes: the independent check alone catches it.
    restamp(&dir);
    let out = verify(&dir, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let json = stdout_json(&out);
    assert_eq!(json["files"]["passed"], true);
    assert_eq!(failed(&json), vec!["equations_of_motion".to_string()]);
    let unexplained = json["verification"]["equations_of_motion"]["unexplained"]
        .as_f64()
        .unwrap();
    assert!(unexplained > 1e-3, "{unexplained}");
}

/// The kinds of the whole-step check's defects in `out`.
fn defects(out: &Value) -> Vec<String> {
    out["verification"]["whole_step"]["defects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["kind"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn a_cut_or_thinned_trajectory_is_not_the_whole_step() {
    let text = std::fs::read_to_string(rabbit().join("trajectory.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len();
    let cut = lines[..n - 40].join("\n") + "\n";
    let mut thinned: Vec<&str> = lines[..n / 2].to_vec();
    thinned.extend(lines[n / 2 + 1..].iter().copied());
    let thinned = thinned.join("\n") + "\n";
    for (edited, expected) in [(cut, "ends_off"), (thinned, "gap")] {
        let dir = rabbit_copy("tree-verify-whole");
        std::fs::write(dir.join("trajectory.csv"), edited).unwrap();
        restamp(&dir);
        let out = verify(&dir, &[]);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        let json = stdout_json(&out);
        assert_eq!(json["files"]["passed"], true);
        assert!(
            failed(&json).contains(&"whole_step".to_string()),
            "{expected}"
        );
        assert!(
            defects(&json).contains(&expected.to_string()),
            "{:?}",
            defects(&json)
        );
    }
}

#[test]
fn a_heavier_torso_given_as_the_robot_fails_the_equations_of_motion() {
    let text = std::fs::read_to_string(root().join(RABBIT)).unwrap();
    let from = "\"length\": 0.625, \"mass\": 12,";
    assert!(text.contains(from));
    let robot = scratch("tree-verify-robot").join("heavy.json");
    std::fs::write(
        &robot,
        text.replace(from, "\"length\": 0.625, \"mass\": 12.6,"),
    )
    .unwrap();
    let out = verify(rabbit(), &["--robot", robot.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let json = stdout_json(&out);
    assert!(failed(&json).contains(&"equations_of_motion".to_string()));
    assert_eq!(json["files"]["passed"], true);
}

#[test]
fn a_missing_trajectory_is_unreadable_input_naming_it() {
    let dir = rabbit_copy("tree-verify-missing");
    std::fs::remove_file(dir.join("trajectory.csv")).unwrap();
    let out = verify(&dir, &[]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = stderr(&out);
    assert!(err.contains("trajectory.csv"), "{err}");
}

#[test]
fn a_malformed_trajectory_names_the_file_line_and_column() {
    let dir = rabbit_copy("tree-verify-malformed");
    let path = dir.join("trajectory.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let header = text.lines().next().unwrap().to_string();
    for (edited, expected) in [
        (
            text.replacen("tau_swing_hip", "tau_swing_hips", 1),
            "line 1, column 22 (`tau_swing_hip`)",
        ),
        (
            text.replacen(
                &format!("{header}\n0,0,0,"),
                &format!("{header}\n0,0,7,"),
                1,
            ),
            "line 2, column 3 (`phase`)",
        ),
        (
            text.replacen(
                &format!("{header}\n0,0,0,"),
                &format!("{header}\n0,x,0,"),
                1,
            ),
            "line 2, column 2 (`s`): not a number",
        ),
    ] {
        assert_ne!(edited, text, "{expected}");
        std::fs::write(&path, &edited).unwrap();
        let out = verify(&dir, &[]);
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        let err = stderr(&out);
        assert!(
            err.contains("trajectory.csv") && err.contains(expected),
            "{expected}: {err}"
        );
    }
}

#[test]
fn an_infeasible_tree_run_exits_with_its_status() {
    let gait = knot_gait_with(
        "tree-verify-infeasible",
        RABBIT_KNOTS,
        "\"mu\": 0.7",
        "\"mu\": 0.001",
    );
    let dir = gait.with_file_name("run");
    let out = solve_to(RABBIT, &gait, &dir, &["--no-figures"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let out = verify(&dir, &[]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(stderr(&out).contains("no time series to verify"));
}
