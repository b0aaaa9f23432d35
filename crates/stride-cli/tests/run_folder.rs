//! One folder is one run: `stride solve` builds its files in a staging folder beside `--out`
//! and swaps it into place. A run killed while writing leaves the previous complete set; a
//! run interrupted between its two renames leaves both sets beside the folder, and `stride
//! verify` names them; two concurrent runs leave one complete set; a run without figures
//! leaves no figure of an earlier one; a failed run leaves nothing; a folder of other files
//! is refused, untouched.

#![allow(clippy::unwrap_used)]

mod common;

use common::{root, stride};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A fresh, empty scratch folder (the parent of the `--out` folders of a test).
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-run-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The arguments of `stride solve` of Example 1 into `out` at `step_length`, without the
/// cross-check, with `extra` options.
fn solve_args(out: &Path, step_length: &str, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "solve",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--step-length",
        step_length,
        "--out",
        out.to_str().unwrap(),
    ]
    .map(str::to_string)
    .to_vec();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn run(args: &[String]) -> Output {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    stride(&args)
}

/// Solve into `out`; panics with the tool's message if it fails.
fn solve(out: &Path, step_length: &str, extra: &[&str]) {
    let out = run(&solve_args(out, step_length, extra));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `stride verify DIR`: exit code, JSON on standard output (`Null` if none), stderr.
fn verify(dir: &Path) -> (Option<i32>, serde_json::Value, String) {
    let out = stride(&["verify", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code(), json, err)
}

/// The run id of the folder's manifest.
fn run_id(dir: &Path) -> String {
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap();
    manifest["run_id"].as_str().unwrap().to_string()
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    out.sort();
    out
}

/// Every file of `dir` with its bytes.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names(dir)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap();
            (n, bytes)
        })
        .collect()
}

/// The folder is one complete, certified set of the run `id`.
fn certified_set(dir: &Path, id: &str) {
    let (code, json, err) = verify(dir);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(json["files"]["run_id"], id, "{err}");
}

#[test]
fn a_run_without_figures_leaves_no_figures_of_an_earlier_run() {
    let base = scratch("figures");
    let out = base.join("out");
    solve(&out, "0.45", &[]);
    assert!(names(&out).iter().any(|n| n.ends_with(".svg")));
    assert!(out.join("index.html").exists());
    solve(&out, "0.45", &["--no-figures"]);
    assert_eq!(
        names(&out),
        [
            "inputs.json",
            "nfb.csv",
            "profile.csv",
            "run.json",
            "summary.json"
        ]
    );
    certified_set(&out, &run_id(&out));
    // Nothing but the folder is left in its parent: no staging or set-aside folder.
    assert_eq!(names(&base), ["out"]);
}

#[test]
fn a_failed_run_leaves_nothing_and_keeps_the_previous_set() {
    let base = scratch("failed");
    let robot = base.join("feather.json");
    let table2 = std::fs::read_to_string(root().join("data/robots/table2.json")).unwrap();
    std::fs::write(
        &robot,
        table2.replace("\"gravity\": 9.81", "\"gravity\": 1e-20"),
    )
    .unwrap();
    // A solver failure (a derivative step out of range) and an export failure (the speed
    // vanishes at gravity 1e-20) into folders that do not exist, in a parent that does not
    // exist either.
    let fresh = base.join("new").join("out");
    let mut gravity = solve_args(&fresh, "0.45", &["--no-figures"]);
    gravity[2] = robot.to_str().unwrap().to_string();
    for args in [solve_args(&fresh, "0.45", &["--ds", "1e-5"]), gravity] {
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{err}");
        assert!(!base.join("new").exists(), "{args:?} left a folder: {err}");
    }
    // The same failures into a folder that holds a run: that run is untouched.
    let out = base.join("out");
    solve(&out, "0.45", &["--no-figures"]);
    let before = contents(&out);
    let failing = run(&solve_args(&out, "0.45", &["--ds", "1e-5"]));
    assert!(!failing.status.success());
    assert_eq!(contents(&out), before);
    assert_eq!(names(&base), ["feather.json", "out"]);
}

#[test]
fn a_folder_of_other_files_is_refused_and_left_alone() {
    let base = scratch("foreign");
    let out = base.join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "my notes").unwrap();
    let res = run(&solve_args(&out, "0.45", &["--no-figures"]));
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "{err}");
    assert!(err.contains("is not a stride result folder"), "{err}");
    assert_eq!(names(&out), ["notes.txt"]);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "my notes"
    );
    assert_eq!(names(&base), ["mine"]);
    // A file where the folder should be is refused too.
    let file = base.join("file");
    std::fs::write(&file, "x").unwrap();
    let res = run(&solve_args(&file, "0.45", &["--no-figures"]));
    assert_eq!(res.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    // An empty folder is taken.
    let empty = base.join("empty");
    std::fs::create_dir(&empty).unwrap();
    solve(&empty, "0.45", &["--no-figures"]);
    certified_set(&empty, &run_id(&empty));
}

/// The staging folders of other processes beside `out` that hold a file.
fn busy_staging(out: &Path) -> bool {
    let prefix = format!(".{}.new-", out.file_name().unwrap().to_string_lossy());
    std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .any(|e| std::fs::read_dir(e.path()).is_ok_and(|mut d| d.next().is_some()))
}

#[test]
fn a_run_killed_while_writing_leaves_the_previous_complete_set() {
    let base = scratch("killed");
    let out = base.join("out");
    solve(&out, "0.45", &["--no-figures"]);
    let previous = run_id(&out);
    let before = contents(&out);
    // A run of another step with figures (many files, a long write), killed as soon as its
    // staging folder holds a file.
    let mut child = Command::new(env!("CARGO_BIN_EXE_stride"))
        .current_dir(root())
        .args(solve_args(&out, "0.40", &[]))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !busy_staging(&out) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed while writing"
        );
        assert!(started.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_micros(200));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(contents(&out), before, "the previous set changed");
    certified_set(&out, &previous);
    // The next run replaces the set whole.
    solve(&out, "0.40", &["--no-figures"]);
    assert_ne!(run_id(&out), previous);
    certified_set(&out, &run_id(&out));
}

#[test]
fn a_run_interrupted_between_its_renames_leaves_both_sets_and_verify_names_them() {
    let base = scratch("between");
    let out = base.join("out");
    solve(&out, "0.45", &["--no-figures"]);
    let new = base.join("new");
    solve(&new, "0.40", &["--no-figures"]);
    // The state after the first rename of process 999: the previous set aside, the new one
    // complete in staging, no folder.
    let (old_set, new_set) = (base.join(".out.old-999-0"), base.join(".out.new-999"));
    std::fs::rename(&out, &old_set).unwrap();
    std::fs::rename(&new, &new_set).unwrap();
    let (code, _, err) = verify(&out);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(".out.old-999-0") && err.contains(".out.new-999"),
        "{err}"
    );
    certified_set(&old_set, &run_id(&old_set));
    certified_set(&new_set, &run_id(&new_set));
    // The next run puts a set in place and removes the obsolete previous one.
    solve(&out, "0.45", &["--no-figures"]);
    certified_set(&out, &run_id(&out));
    assert!(!old_set.exists());
}

#[test]
fn two_concurrent_runs_leave_one_complete_set() {
    let base = scratch("concurrent");
    let out = base.join("out");
    solve(&out, "0.45", &["--no-figures"]);
    for round in 0..3 {
        // Different steps, one with figures and one without: different file sets.
        let children: Vec<_> = [("0.40", vec![]), ("0.42", vec!["--no-figures"])]
            .iter()
            .map(|(d, extra)| {
                Command::new(env!("CARGO_BIN_EXE_stride"))
                    .current_dir(root())
                    .args(solve_args(&out, d, extra))
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for child in children {
            let result = child.wait_with_output().unwrap();
            assert!(
                result.status.success(),
                "round {round}: {}",
                String::from_utf8_lossy(&result.stderr)
            );
        }
        let id = run_id(&out);
        certified_set(&out, &id);
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        let figures = names(&out).iter().any(|n| n.ends_with(".png"));
        // The run with figures was the 0.40 m step.
        let d = summary["step_length_m"].as_f64().unwrap();
        assert!(d == 0.40 || d == 0.42, "round {round}: step length {d}");
        assert_eq!(figures, d == 0.40, "round {round}");
        assert_eq!(names(&base), ["out"], "round {round}");
    }
}

#[test]
fn the_console_shows_the_real_end_speeds() {
    let base = scratch("console");
    for (boundary, line) in [
        ("periodic", "sdot(0) = sdot(1) = 2.0659"),
        ("to-rest", "sdot(0) = 2.0659, sdot(1) = 0.0000"),
    ] {
        let out = base.join(boundary);
        let res = run(&solve_args(
            &out,
            "0.45",
            &["--no-figures", "--boundary", boundary],
        ));
        let err = String::from_utf8_lossy(&res.stderr);
        assert!(res.status.success(), "{err}");
        // The report is on standard output.
        let report = String::from_utf8_lossy(&res.stdout);
        assert!(report.contains(line), "{boundary}: {report}");
    }
}
