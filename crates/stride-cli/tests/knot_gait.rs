//! The commands on a knot gait file (docs/own_gait.md): `stride solve` certifies the leaning
//! gait and `stride verify` accepts what it wrote, with the gait file given again or from
//! `inputs.json`; `stride inspect` evaluates it; `stride sweep` and `--step-length` refuse
//! it saying why; a knot file with a bad line is refused naming the file and the line.

#![allow(clippy::unwrap_used)]

mod common;

use common::{scratch, stderr, stride};

const ROBOT: &str = "data/robots/table2.json";
const LEAN: &str = "data/gaits/lean_knots.json";

#[test]
fn solve_and_verify_take_a_knot_gait() {
    let dir = scratch("knots");
    let out = dir.to_str().unwrap();
    let solved = stride(&[
        "solve",
        "--robot",
        ROBOT,
        "--gait",
        LEAN,
        "--no-figures",
        "--out",
        out,
    ]);
    assert_eq!(solved.status.code(), Some(0), "{}", stderr(&solved));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "ok", "{summary}");
    assert_eq!(summary["s_c"], 0.7);
    let inputs: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("inputs.json")).unwrap()).unwrap();
    assert_eq!(inputs["gait"]["knot_path"]["s_c"], 0.7, "{inputs}");
    for extra in [&[][..], &["--robot", ROBOT, "--gait", LEAN][..]] {
        let mut args = vec!["verify", out];
        args.extend_from_slice(extra);
        let v = stride(&args);
        assert_eq!(v.status.code(), Some(0), "{}", stderr(&v));
    }
}

#[test]
fn inspect_evaluates_a_knot_gait() {
    let out = stride(&["inspect", "--robot", ROBOT, "--gait", LEAN, "--s", "0.5"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["phase"], "ssp");
}

#[test]
fn sweep_and_step_length_refuse_a_knot_gait() {
    let dir = scratch("knots-sweep");
    let sweep = stride(&[
        "sweep",
        "--robot",
        ROBOT,
        "--gait",
        LEAN,
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(sweep.status.code(), Some(1));
    assert!(
        stderr(&sweep).contains("cannot be swept"),
        "{}",
        stderr(&sweep)
    );
    let solve = stride(&[
        "solve",
        "--robot",
        ROBOT,
        "--gait",
        LEAN,
        "--step-length",
        "0.4",
    ]);
    assert_eq!(solve.status.code(), Some(1));
    assert!(stderr(&solve).contains("step_length"), "{}", stderr(&solve));
}

#[test]
fn a_bad_knot_file_is_refused_naming_its_line() {
    let dir = scratch("knots-bad");
    let text = std::fs::read_to_string(common::root().join("data/gaits/lean_knots.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[10] = lines[10].replacen(',', ",nan_here,", 1);
    std::fs::write(dir.join("lean_knots.csv"), lines.join("\n")).unwrap();
    let gait = dir.join("gait.json");
    std::fs::copy(common::root().join(LEAN), &gait).unwrap();
    let out = stride(&[
        "inspect",
        "--robot",
        ROBOT,
        "--gait",
        gait.to_str().unwrap(),
        "--s",
        "0.5",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.contains("lean_knots.csv") && err.contains("line 11"),
        "{err}"
    );
}

#[test]
fn optimize_refuses_a_knot_gait_it_has_no_parameters_to_optimize() {
    let dir = scratch("knots-optimize");
    let out = stride(&[
        "optimize",
        "--robot",
        ROBOT,
        "--gait",
        LEAN,
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("has no parameters to optimize"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.join("out").exists());
}
