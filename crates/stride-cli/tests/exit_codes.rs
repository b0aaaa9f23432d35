//! `stride solve`'s status and exit code: 0 only for a certified step, 2 when a check was
//! skipped or failed, 3 infeasible; `status: ...` on standard output, as `summary.json`.

#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::stride;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-exit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn solve(out: &Path, robot: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "solve",
        "--robot",
        robot.to_str().unwrap(),
        "--gait",
        "data/gaits/example1.json",
        "--no-figures",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    stride(&args)
}

fn status(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()["status"].clone()
}

#[test]
fn a_certified_step_exits_0_and_says_ok() {
    let out = scratch("ok");
    let res = solve(&out, Path::new("data/robots/table2.json"), &[]);
    assert_eq!(res.status.code(), Some(0));
    // The report on standard output, the status its last line; the log on standard error.
    let report = String::from_utf8_lossy(&res.stdout);
    assert!(report.starts_with("step time 0.5924 s"), "{report}");
    assert!(report.contains("certified: every check passed"), "{report}");
    assert_eq!(report.lines().last(), Some("status: ok"));
    let log = String::from_utf8_lossy(&res.stderr);
    assert!(
        log.starts_with("solved in ") && !log.contains("step time"),
        "{log}"
    );
    assert_eq!(status(&out), "ok");
}

#[test]
fn a_step_without_the_cross_check_is_not_certified_and_exits_2() {
    let out = scratch("skipped");
    let res = solve(
        &out,
        Path::new("data/robots/table2.json"),
        &["--no-cross-check"],
    );
    assert_eq!(res.status.code(), Some(2));
    assert_eq!(
        status(&out),
        serde_json::json!({"not_certified": {"skipped": "cross_check"}})
    );
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(err.contains("not certified ok"), "{err}");
}

#[test]
fn an_infeasible_step_exits_3_with_its_diagnosis() {
    let dir = scratch("weak");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(common::root().join("data/robots/table2.json"))
        .unwrap()
        .replace("\"knee\": 100", "\"knee\": 20");
    let robot = dir.join("weak.json");
    std::fs::write(&robot, text).unwrap();
    let out = dir.join("out");
    let res = solve(&out, &robot, &[]);
    assert_eq!(res.status.code(), Some(3));
    assert_eq!(status(&out), "infeasible");
    let report = String::from_utf8_lossy(&res.stdout);
    assert!(report.starts_with("no step: at s = "), "{report}");
    assert_eq!(report.lines().last(), Some("status: infeasible"));
}

/// `stride verify` of a run that found no step: no time series to certify, so the folder
/// alone is checked, and the exit is the status's (3); a file that does not belong to the
/// run makes it fail (2).
#[test]
fn verify_of_an_infeasible_run_checks_its_files_and_exits_3() {
    let out = scratch("verify-infeasible");
    let res = solve(
        &out,
        Path::new("data/robots/table2.json"),
        &["--step-length", "0.55"],
    );
    assert_eq!(res.status.code(), Some(3));
    let dir = out.to_str().unwrap();
    let verified = stride(&["verify", dir]);
    let err = common::stderr(&verified);
    assert_eq!(verified.status.code(), Some(3), "{err}");
    assert!(err.contains("no time series to verify"), "{err}");
    std::fs::write(out.join("stray.csv"), "s\n0\n").unwrap();
    let tampered = stride(&["verify", dir]);
    let err = common::stderr(&tampered);
    assert_eq!(tampered.status.code(), Some(2), "{err}");
    assert!(err.contains("NOT CERTIFIED"), "{err}");
}
