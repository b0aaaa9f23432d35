//! `stride sweep` of a robot tree file over knot gait files x `--mu` (docs/own_robot.md, "A
//! sweep of knot gaits"): the files written, an infeasible point marked while the others are
//! solved, the fastest point the best of the points, the figure one line per `mu`; bad input
//! exits 1 naming the file or the option, with no folder written.

#![allow(clippy::unwrap_used)]

mod common;

use common::{scratch, stderr, stride, svg_texts, tree_sweep_example1};
use serde_json::Value;

#[test]
fn a_tree_sweep_writes_every_point_and_the_fastest() {
    let dir = scratch("tree-sweep").join("out");
    let out = tree_sweep_example1(&dir, &["035", "050"], "0.01,0.2");
    assert!(out.status.success(), "{}", stderr(&out));
    for f in [
        "sweep.json",
        "sweep.csv",
        "speed_vs_step_length.svg",
        "speed_vs_step_length.png",
        "index.html",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let swept: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    let points = swept["points"].as_array().unwrap();
    let status: Vec<&str> = points
        .iter()
        .map(|p| p["status"].as_str().unwrap())
        .collect();
    // mu slowest: the tiny mu closes the band everywhere, mu = 0.2 carries 0.35 m only.
    assert_eq!(status, ["infeasible", "infeasible", "ok", "infeasible"]);
    for p in points.iter().filter(|p| p["status"] == "infeasible") {
        assert!(p["reason"].as_str().unwrap().contains("no step"), "{p}");
        assert!(p["speed_kmh"].is_null());
    }
    let fastest = points
        .iter()
        .filter(|p| p["status"] == "ok")
        .map(|p| p["speed_kmh"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(swept["best"]["speed_kmh"].as_f64(), Some(fastest));
    assert_eq!(swept["best"], points[2]);
    assert_eq!(
        swept["best"]["gait"],
        "data/gaits/example1_step035_knots.json"
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    assert!(csv.starts_with("gait,step_length_m,mu,"), "{csv}");
    let svg = std::fs::read_to_string(dir.join("speed_vs_step_length.svg")).unwrap();
    let texts = svg_texts(&svg);
    assert!(texts.iter().any(|t| t == "mu = 0.2"), "{texts:?}");
    assert!(
        texts.iter().any(|t| t == "fastest of the sweep"),
        "{texts:?}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("fastest: data/gaits/example1_step035_knots.json"),
        "{stdout}"
    );
}

#[test]
fn bad_input_to_a_tree_sweep_exits_1_and_writes_nothing() {
    let base = scratch("tree-sweep-bad");
    let tree = "data/robots/table2_tree.json";
    let good = "data/gaits/example1_step035_knots.json";
    let cases: [(Vec<&str>, &str); 6] = [
        (
            vec![
                "--gait",
                "data/gaits/example1_step035_knots.json,data/gaits/nope.json",
            ],
            "nope.json",
        ),
        (vec!["--gait", good, "--mu", "0.2,0"], "--mu"),
        (vec!["--gait", "data/gaits/example1.json"], "knot gait"),
        (
            vec!["--gait", good, "--from", "0.3"],
            "--from does not apply",
        ),
        (vec!["--gait", good, "--s-c", "0.7"], "--s-c does not apply"),
        (
            vec!["--gait", good, "--shard", "1/2"],
            "--shard does not apply",
        ),
    ];
    for (k, (extra, says)) in cases.iter().enumerate() {
        let dir = base.join(format!("out{k}"));
        let mut args = vec!["sweep", "--robot", tree, "--out", dir.to_str().unwrap()];
        args.extend(extra);
        let out = stride(&args);
        assert_eq!(out.status.code(), Some(1), "{extra:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{extra:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
        assert!(!dir.exists(), "{extra:?} wrote {}", dir.display());
    }
}
