//! `stride verify DIR` checks the whole solution: each way of tampering with a solved folder
//! (a profile cut to its first half, 100 rows removed from its middle, a row duplicated, the
//! summary's step time changed, the summary deleted, the summary of another run put beside
//! the profile) fails verification, and the report says which check failed.

#![allow(clippy::unwrap_used)]

mod common;

use common::{solve_example1, stride};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-tampered-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Example 1 solved into a fresh folder, with `extra` options.
fn solved(name: &str, extra: &[&str]) -> PathBuf {
    let dir = scratch(name);
    solve_example1(&dir, extra);
    dir
}

/// `stride verify DIR`: exit code, JSON on standard output (`Null` if none), stderr.
fn verify(dir: &Path) -> (Option<i32>, serde_json::Value, String) {
    let out = stride(&["verify", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code(), json, err)
}

/// Rewrite the data rows of `dir/profile.csv` (the header kept).
fn edit_rows(dir: &Path, edit: impl FnOnce(&mut Vec<String>)) {
    let path = dir.join("profile.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut rows = lines.split_off(1);
    edit(&mut rows);
    lines.extend(rows);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
}

/// Verification fails (exit 2) with the whole-step check among the failed ones and a
/// defect of `kind`; returns the report.
fn fails_whole_step(dir: &Path, kind: &str) -> String {
    let (code, json, err) = verify(dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("NOT CERTIFIED"), "{err}");
    let v = &json["verification"];
    assert_eq!(v["passed"], false);
    assert!(
        v["failed"]
            .as_array()
            .unwrap()
            .contains(&serde_json::json!("whole_step")),
        "{v}"
    );
    let defects = v["whole_step"]["defects"].as_array().unwrap();
    assert!(defects.iter().any(|d| d["kind"] == kind), "{defects:?}");
    assert_eq!(json["certified"], false);
    err
}

#[test]
fn the_untouched_folder_is_certified() {
    let dir = solved("untouched", &[]);
    let (code, json, err) = verify(&dir);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(json["certified"], true);
    assert_eq!(json["files"]["passed"], true);
    assert!(json["verification"]["failed"]
        .as_array()
        .unwrap()
        .is_empty());
    assert!(
        err.contains("whole step: from s = 0, t = 0 s to s = 1"),
        "{err}"
    );
}

#[test]
fn a_profile_cut_to_its_first_half_fails() {
    let dir = solved("half", &[]);
    edit_rows(&dir, |rows| rows.truncate(rows.len() / 2));
    let err = fails_whole_step(&dir, "ends_off");
    assert!(err.contains("not at s = 1"), "{err}");
}

#[test]
fn a_profile_with_100_rows_removed_from_the_middle_fails() {
    let dir = solved("gap", &[]);
    edit_rows(&dir, |rows| {
        let mid = rows.len() / 2;
        rows.drain(mid..mid + 100);
    });
    let err = fails_whole_step(&dir, "gap");
    assert!(err.contains("rows missing"), "{err}");
}

#[test]
fn a_profile_with_a_row_duplicated_fails() {
    let dir = solved("duplicate", &[]);
    edit_rows(&dir, |rows| {
        let k = rows.len() / 3;
        let row = rows[k].clone();
        rows.insert(k, row);
    });
    let err = fails_whole_step(&dir, "unmarked_repeat");
    assert!(err.contains("a duplicated row"), "{err}");
}

#[test]
fn a_summary_with_the_step_time_changed_to_a_tenth_of_a_second_fails() {
    let dir = solved("step-time", &[]);
    let path = dir.join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    summary["step_time_s"] = serde_json::json!(0.1);
    std::fs::write(&path, serde_json::to_string_pretty(&summary).unwrap()).unwrap();
    fails_whole_step(&dir, "ends_off");
    let (_, json, _) = verify(&dir);
    assert_eq!(
        json["files"]["problems"][0],
        serde_json::json!({"kind": "changed", "file": "summary.json"})
    );
}

#[test]
fn a_deleted_summary_is_not_a_pass() {
    let dir = solved("no-summary", &[]);
    std::fs::remove_file(dir.join("summary.json")).unwrap();
    let (code, json, err) = verify(&dir);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("summary.json"), "{err}");
    assert_eq!(json, serde_json::Value::Null);
}

#[test]
fn the_summary_of_another_run_beside_the_profile_fails() {
    let dir = solved("mixed", &[]);
    let other = solved("other", &["--step-length", "0.4"]);
    std::fs::copy(other.join("summary.json"), dir.join("summary.json")).unwrap();
    let err = fails_whole_step(&dir, "ends_off");
    let (_, json, _) = verify(&dir);
    let problems = json["files"]["problems"].as_array().unwrap();
    let other_id = &serde_json::from_slice::<serde_json::Value>(
        &std::fs::read(other.join("summary.json")).unwrap(),
    )
    .unwrap()["run_id"];
    assert!(
        problems.contains(&serde_json::json!({
            "kind": "other_run", "file": "summary.json", "run_id": other_id
        })),
        "{problems:?}"
    );
    assert!(err.contains("summary.json belongs to run"), "{err}");
    // The manifest of the other run copied too: now the profile is not its file.
    std::fs::copy(other.join("run.json"), dir.join("run.json")).unwrap();
    let (code, json, err) = verify(&dir);
    assert_eq!(code, Some(2), "{err}");
    let problems = json["files"]["problems"].as_array().unwrap();
    for file in ["inputs.json", "nfb.csv", "profile.csv"] {
        assert!(
            problems.contains(&serde_json::json!({"kind": "changed", "file": file})),
            "{file}: {problems:?}"
        );
    }
}

#[test]
fn a_file_the_run_did_not_write_fails() {
    let dir = solved("extra", &[]);
    std::fs::write(dir.join("fig11_ankle_torques.svg"), "<svg/>").unwrap();
    let (code, json, err) = verify(&dir);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(
        json["files"]["problems"][0],
        serde_json::json!({"kind": "unlisted", "file": "fig11_ankle_torques.svg"})
    );
    // The physics and the whole step are fine: only the folder check failed.
    assert_eq!(json["verification"]["passed"], true);
    assert!(err.contains("NOT CERTIFIED: failed \"files\""), "{err}");
}
