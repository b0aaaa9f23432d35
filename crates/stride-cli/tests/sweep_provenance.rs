//! Sweep provenance: `points.jsonl` and `sweep.json` record the robot, pattern, solver
//! options, grid and shard; `--resume` and `merge` refuse other inputs and name the key;
//! a merged sweep equals the unsharded one (refinement included); a resume with another
//! `--count` keeps the points both grids share.

#![allow(clippy::unwrap_used)]

mod common;

use common::{root, stride};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;
use stride_dynamics::Robot;
use stride_gait::{Gait, Pattern};

const ROBOT: &str = "data/robots/table2.json";
const GAIT: &str = "data/gaits/example1.json";

/// A fresh scratch folder for one case.
fn scratch() -> PathBuf {
    common::scratch("provenance")
}

fn text(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `stride sweep` of Table II and Example 1 over 0.40-0.50 m with `count` points into
/// `out`, with `extra` options.
fn sweep(out: &Path, count: &str, extra: &[&str]) -> Output {
    sweep_of(ROBOT, GAIT, out, count, extra)
}

/// [`sweep`] of another robot or gait file.
fn sweep_of(robot: &str, gait: &str, out: &Path, count: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep", "--robot", robot, "--gait", gait, "--from", "0.40", "--to", "0.50", "--count",
        count, "--out",
    ];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    stride(&args)
}

fn succeeds(out: Output) -> String {
    assert!(out.status.success(), "{}", text(&out));
    text(&out)
}

fn refused(out: Output, needles: &[&str]) -> String {
    let err = text(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    err
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn log_lines(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("points.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn the_log_and_sweep_json_record_the_inputs() {
    let dir = scratch().join("s");
    succeeds(sweep(
        &dir,
        "3",
        &["--no-refine", "--boundary", "from-rest"],
    ));
    let lines = log_lines(&dir);
    assert_eq!(lines.len(), 4, "a provenance record and three points");
    let p = &lines[0]["provenance"];
    let robot: Robot = serde_json::from_value(p["inputs"]["robot"].clone()).unwrap();
    assert_eq!(robot, Robot::from_path(&root().join(ROBOT)).unwrap());
    let pattern: Pattern = serde_json::from_value(p["inputs"]["pattern"].clone()).unwrap();
    assert_eq!(
        pattern,
        Gait::from_path(&root().join(GAIT)).unwrap().pattern
    );
    assert_eq!(p["inputs"]["solver"]["ni"]["step"], 0.002);
    assert_eq!(p["inputs"]["solver"]["ni"]["boundary"], "from_rest");
    assert_eq!(p["inputs"]["solver"]["method"], "exact");
    assert_eq!(
        p["grid"]["step_lengths"],
        serde_json::json!([0.4, 0.45, 0.5])
    );
    assert_eq!(p["shard"], serde_json::json!({"index": 1, "count": 1}));
    assert_eq!(json(&dir.join("sweep.json"))["provenance"], *p);
    for point in &lines[1..] {
        assert!(point["status"].is_string(), "{point}");
    }
}

#[test]
fn a_merged_sweep_equals_the_unsharded_one_refinement_included() {
    let base = scratch();
    for k in ["1/2", "2/2"] {
        let dir = base.join(k.replace('/', "of"));
        succeeds(sweep(&dir, "5", &["--shard", k]));
        // A shard does not refine: only the merge has every grid point.
        assert_eq!(
            json(&dir.join("sweep.json"))["refined"],
            serde_json::json!([])
        );
    }
    let merged = base.join("merged");
    succeeds(stride(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        base.join("1of2").to_str().unwrap(),
        base.join("2of2").to_str().unwrap(),
    ]));
    let whole = base.join("whole");
    succeeds(sweep(&whole, "5", &[]));
    let (m, w) = (
        json(&merged.join("sweep.json")),
        json(&whole.join("sweep.json")),
    );
    assert_eq!(m, w);
    // The refinement ran: the best is the refined point (between grid points), and the
    // longest feasible step lies between the last feasible and the first infeasible point.
    let refined = w["refined"].as_array().unwrap();
    assert_eq!(refined.len(), 1);
    assert_eq!(w["best"], refined[0]["fastest"]);
    let best = w["best"]["step_length_m"].as_f64().unwrap();
    assert!(best > 0.425 && best < 0.475 && best != 0.45, "{best}");
    let longest = refined[0]["longest_feasible_m"].as_f64().unwrap();
    assert!(longest > 0.45 && longest < 0.475, "{longest}");
}

#[test]
fn a_resume_with_another_count_keeps_the_shared_points() {
    let dir = scratch().join("s");
    succeeds(sweep(&dir, "3", &["--no-refine"]));
    let before = json(&dir.join("sweep.json"))["points"].clone();
    let err = succeeds(sweep(&dir, "5", &["--no-refine", "--resume"]));
    assert!(err.contains("2 points solved"), "{err}");
    let after = json(&dir.join("sweep.json"))["points"].clone();
    let after = after.as_array().unwrap();
    assert_eq!(after.len(), 5);
    for (i, p) in before.as_array().unwrap().iter().enumerate() {
        assert_eq!(after[2 * i], *p, "point {i}");
    }
    // 0.425 and 0.475 are the numbers typed, not 0.42500000000000004.
    assert_eq!(after[1]["step_length_m"], 0.425);
    assert_eq!(after[3]["step_length_m"], 0.475);
}

#[test]
fn a_line_cut_short_is_solved_again() {
    let dir = scratch().join("s");
    succeeds(sweep(&dir, "3", &["--no-refine"]));
    let before = json(&dir.join("sweep.json"));
    let log = std::fs::read_to_string(dir.join("points.jsonl")).unwrap();
    std::fs::write(dir.join("points.jsonl"), &log[..log.len() - 40]).unwrap();
    let err = succeeds(sweep(&dir, "3", &["--no-refine", "--resume"]));
    assert!(err.contains("skipping an incomplete record"), "{err}");
    assert!(err.contains("1 points solved"), "{err}");
    assert_eq!(json(&dir.join("sweep.json")), before);
}

#[test]
fn a_resume_with_other_inputs_is_refused_naming_the_key() {
    let base = scratch();
    let dir = base.join("s");
    succeeds(sweep(&dir, "1", &["--no-refine"]));
    let log = std::fs::read(dir.join("points.jsonl")).unwrap();
    let robot = base.join("robot.json");
    let table2 = std::fs::read_to_string(root().join(ROBOT)).unwrap();
    std::fs::write(&robot, table2.replacen("\"mass\": 5.7", "\"mass\": 6", 1)).unwrap();
    let gait = base.join("gait.json");
    let example1 = std::fs::read_to_string(root().join(GAIT)).unwrap();
    std::fs::write(
        &gait,
        example1.replacen("\"apex_height\": 0.2", "\"apex_height\": 0.25", 1),
    )
    .unwrap();
    let (robot, gait) = (robot.to_str().unwrap(), gait.to_str().unwrap());
    let cases: [(&str, &str, &[&str], &[&str]); 5] = [
        (
            robot,
            GAIT,
            &[],
            &[
                "`robot.links.shin.mass` is 5.7 in the log and 6 in this run",
                "robot file",
            ],
        ),
        (
            ROBOT,
            gait,
            &[],
            &["`pattern.apex_height` is 0.2 in the log and 0.25 in this run"],
        ),
        (
            ROBOT,
            GAIT,
            &["--boundary", "to-rest"],
            &[
                "`solver.ni.boundary` is periodic in the log and to_rest",
                "--boundary",
            ],
        ),
        (
            ROBOT,
            GAIT,
            &["--ds", "0.001"],
            &["`solver.ni.step` is 0.002 in the log and 0.001", "--ds"],
        ),
        (
            ROBOT,
            GAIT,
            &["--subsets"],
            &[
                "`solver.method` is exact in the log and subsets",
                "--subsets",
            ],
        ),
    ];
    for (robot, gait, extra, needles) in cases {
        let mut args = vec!["--no-refine", "--resume"];
        args.extend_from_slice(extra);
        let err = refused(sweep_of(robot, gait, &dir, "1", &args), needles);
        assert!(err.contains("--resume: the points of"), "{err}");
        assert_eq!(std::fs::read(dir.join("points.jsonl")).unwrap(), log);
    }
    // A log without a provenance record (an older stride) is refused too.
    let points: String = String::from_utf8(log).unwrap().lines().skip(1).collect();
    std::fs::write(dir.join("points.jsonl"), points).unwrap();
    refused(
        sweep(&dir, "1", &["--no-refine", "--resume"]),
        &["has no provenance record"],
    );
}

fn merge(out: &Path, shards: &[&Path]) -> Output {
    let mut args = vec!["merge", "--out", out.to_str().unwrap()];
    args.extend(shards.iter().map(|d| d.to_str().unwrap()));
    stride(&args)
}

#[test]
fn merge_refuses_shards_that_do_not_make_one_sweep() {
    let base = scratch();
    let one = base.join("1");
    succeeds(sweep(&one, "3", &["--shard", "1/2"]));
    let out = base.join("merged");
    // Shard 2/2 computed with another boundary, on another grid, or missing.
    let other = base.join("boundary");
    succeeds(sweep(
        &other,
        "3",
        &["--shard", "2/2", "--boundary", "to-rest"],
    ));
    refused(
        merge(&out, &[&one, &other]),
        &[
            "computed from other inputs",
            "`solver.ni.boundary` is periodic in",
            "to_rest in",
        ],
    );
    let grid = base.join("grid");
    succeeds(sweep(&grid, "5", &["--shard", "2/2"]));
    refused(
        merge(&out, &[&one, &grid]),
        &[
            "different grids",
            "`step_lengths` is 3 values in",
            "5 values in",
        ],
    );
    refused(merge(&out, &[&one]), &["shard 2/2 missing"]);
    let thirds = base.join("thirds");
    succeeds(sweep(&thirds, "3", &["--shard", "2/3"]));
    refused(
        merge(&out, &[&one, &thirds]),
        &[
            "the shards belong to different splits",
            "is shard 1/2 and",
            "is shard 2/3",
        ],
    );
    // A shard that lacks points (an interrupted run).
    let two = base.join("2");
    succeeds(sweep(&two, "3", &["--shard", "2/2"]));
    let log = std::fs::read_to_string(two.join("points.jsonl")).unwrap();
    let header = log.lines().next().unwrap();
    std::fs::write(two.join("points.jsonl"), format!("{header}\n")).unwrap();
    refused(
        merge(&out, &[&one, &two]),
        &[
            "(shard 2/2) lacks 1 of its 1 points",
            "--resume --shard 2/2",
        ],
    );
    // A provenance record edited to a shard that is no slice.
    let edited = log.replacen(
        r#""shard":{"index":2,"count":2}"#,
        r#""shard":{"index":0,"count":0}"#,
        1,
    );
    assert_ne!(edited, log);
    std::fs::write(two.join("points.jsonl"), edited).unwrap();
    refused(
        merge(&out, &[&one, &two]),
        &["the provenance record names shard 0/0, which is not a slice K/N"],
    );
    assert!(!out.exists(), "a refused merge wrote its folder");
}
