//! The commands on a robot tree file (docs/own_robot.md): `stride solve` of Example 1's
//! robot as a tree (`data/robots/table2_tree.json`) on its knot gait writes the summary,
//! the trajectory and the figures (each with its legend) and certifies the step (exit 0),
//! and `stride verify` certifies the folder; a
//! schedule naming a point the robot does not have is refused naming the key, with nothing
//! written; `stride inspect` prints the region and its rows; RABBIT solved and certified.

#![allow(clippy::unwrap_used)]

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use common::{example1_knot_gait_with, root, scratch, solve_to, stderr, stride, svg_texts};
use serde_json::Value;

const TREE: &str = "data/robots/table2_tree.json";
const KNOTS: &str = "data/gaits/example1_knots.json";

/// Example 1's step time through the 7-link model (docs/validation.md), as a speed: 3.6
/// `D_s / T` km/h.
const EXAMPLE_1_KMH: f64 = 2.735;

/// A `stride solve` run: folder, exit code, standard output.
struct Run {
    dir: PathBuf,
    code: i32,
    stdout: String,
}

fn solve(name: &str, robot: &str, gait: &str, extra: &[&str]) -> Run {
    let dir = scratch(name).join("run");
    let out = solve_to(robot, Path::new(gait), &dir, extra);
    assert!(
        !stderr(&out).contains("panicked"),
        "{name}: {}",
        stderr(&out)
    );
    Run {
        dir,
        code: out.status.code().unwrap(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
    }
}

/// The tree step of Example 1 solved once, with its figures.
fn example1() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| solve("tree-solve", TREE, KNOTS, &[]))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&read(path)).unwrap()
}

/// The strings of the JSON array `value`.
fn strings(value: &Value) -> Vec<String> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect()
}

/// The robot tree file as JSON: the names the outputs must use, read from the file itself.
fn robot() -> Value {
    json(&root().join(TREE))
}

fn names(robot: &Value, list: &str) -> Vec<String> {
    robot[list]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["name"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn solve_of_a_tree_robot_writes_its_files_and_certifies_the_step() {
    let run = example1();
    assert_eq!(run.code, 0, "{}", run.stdout);
    assert_eq!(run.stdout.lines().last().unwrap(), "status: ok");
    for file in [
        "inputs.json",
        "summary.json",
        "trajectory.csv",
        "run.json",
        "index.html",
    ] {
        assert!(run.dir.join(file).is_file(), "{file}");
    }
    let summary = json(&run.dir.join("summary.json"));
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["verification"]["passed"], true);
    // The rows as written pass the whole-step check, and were simulated forward.
    let whole = &summary["verification"]["whole_step"];
    assert_eq!(whole["first"]["s"], 0.0);
    assert_eq!(whole["last"]["s"], 1.0);
    let (last, t) = (
        whole["last"]["t"].as_f64().unwrap(),
        summary["step_time_s"].as_f64().unwrap(),
    );
    assert!((last - t).abs() <= 1e-9 * t, "{last} against {t}");
    assert!(whole["defects"].as_array().unwrap().is_empty());
    let drift = summary["forward_simulation"]["base_drift_end_m"]
        .as_f64()
        .unwrap();
    assert!(drift > 0.0 && drift < 1e-3, "{drift}");
    let speed = summary["speed_kmh"].as_f64().unwrap();
    assert!(
        (speed / EXAMPLE_1_KMH - 1.0).abs() < 5e-4,
        "speed {speed} km/h"
    );
    // The speed is that of the step time and the step length written.
    let t = summary["step_time_s"].as_f64().unwrap();
    assert!((3.6 * 0.45 / t / speed - 1.0).abs() < 1e-12);
    assert_eq!(summary["cross_check"]["kind"], "agree");
    let robot = robot();
    let listed = |key: &str| strings(&summary[key]);
    assert_eq!(listed("actuators"), names(&robot, "actuators"));
    assert_eq!(listed("contact_points"), names(&robot, "contacts"));
    assert!(summary["infeasible"].is_null());
    // `stride verify` certifies the folder as written, figures and page included.
    let verify = stride(&["verify", run.dir.to_str().unwrap()]);
    assert_eq!(verify.status.code(), Some(0), "{}", stderr(&verify));
    let out: Value = serde_json::from_slice(&verify.stdout).unwrap();
    assert_eq!(out["certified"], true);
    assert_eq!(out["files"]["passed"], true);
}

#[test]
fn the_trajectory_has_a_column_per_coordinate_actuator_and_contact_force() {
    let run = example1();
    let text = read(&run.dir.join("trajectory.csv"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let robot = robot();
    let mut coords = names(&robot, "links");
    coords.extend(["x".to_string(), "z".to_string()]);
    let mut want: Vec<String> = ["t", "s", "phase", "sdot", "sddot"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for prefix in ["q", "qd"] {
        want.extend(coords.iter().map(|c| format!("{prefix}_{c}")));
    }
    want.extend(
        names(&robot, "actuators")
            .iter()
            .map(|a| format!("tau_{a}")),
    );
    for c in names(&robot, "contacts") {
        want.extend([format!("{c}_normal"), format!("{c}_tangential")]);
    }
    assert_eq!(header, want);
    let summary = json(&run.dir.join("summary.json"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len() as u64, summary["samples"].as_u64().unwrap());
    let last = rows.last().unwrap();
    // The samples' times are a second-order quadrature of ds / sdot over intervals of 0.002
    // in s, the step time the NI solver's own integration: they agree to that order.
    let t = summary["step_time_s"].as_f64().unwrap();
    assert!((last[0] / t - 1.0).abs() < 1e-5, "{} vs {t}", last[0]);
    assert_eq!(last[1], 1.0);
    // qd = q' sdot: the time derivative of the hip's x by the three-point difference of the
    // rows on their non-uniform times (second order), against its column, inside the first
    // phase.
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (x, dx) = (col("q_x"), col("qd_x"));
    let mut worst = 0.0_f64;
    for w in rows[1..rows.len() / 2].windows(3) {
        let (h1, h2) = (w[1][0] - w[0][0], w[2][0] - w[1][0]);
        if h1 <= 0.0 || h2 <= 0.0 {
            continue;
        }
        let numeric = -h2 / (h1 * (h1 + h2)) * w[0][x]
            + (h2 - h1) / (h1 * h2) * w[1][x]
            + h1 / (h2 * (h1 + h2)) * w[2][x];
        worst = worst.max((numeric - w[1][dx]).abs());
    }
    assert!(worst < 2e-3, "qd_x off its difference quotient by {worst}");
}

#[test]
fn each_figure_of_a_tree_solve_carries_its_legend() {
    let run = example1();
    let robot = robot();
    let contacts = names(&robot, "contacts");
    let mut legends: Vec<(String, Vec<String>)> = vec![
        (
            "phase_plane_profile".to_string(),
            vec![
                "minimum-time profile sdot^2(s)".into(),
                "phase boundary".into(),
            ],
        ),
        ("normal_forces".to_string(), {
            let mut v = contacts.clone();
            v.push("weight m g".into());
            v
        }),
        (
            "friction_margins".to_string(),
            vec![
                "0: slipping below".into(),
                "stance_heel + stance_toe".into(),
                "stance_toe".into(),
                "swing_heel".into(),
            ],
        ),
        (
            "stick_diagram".to_string(),
            vec![
                "phase 0: stance_heel + stance_toe".into(),
                "phase 1: stance_toe, swing_heel".into(),
                "ground".into(),
            ],
        ),
    ];
    for a in robot["actuators"].as_array().unwrap() {
        let name = a["name"].as_str().unwrap();
        let limit = a["torque_limit"].as_f64().unwrap();
        legends.push((
            format!("torque_{name}"),
            vec![
                name.to_string(),
                format!("limit ±{limit} N m"),
                "phase boundary".into(),
            ],
        ));
    }
    for (name, labels) in &legends {
        let texts = svg_texts(&read(&run.dir.join(format!("{name}.svg"))));
        for label in labels {
            // A label may carry a note in parentheses ("NFB b_max(s) (beyond the top in
            // places)").
            assert!(
                texts
                    .iter()
                    .any(|t| t == label || t.starts_with(&format!("{label} ("))),
                "{name}.svg has no text {label:?}: {texts:?}"
            );
        }
        assert!(run.dir.join(format!("{name}.png")).is_file());
    }
    let svgs: BTreeSet<String> = std::fs::read_dir(&run.dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter_map(|n| n.strip_suffix(".svg").map(str::to_string))
        .collect();
    let checked: BTreeSet<String> = legends.iter().map(|(n, _)| n.clone()).collect();
    assert_eq!(svgs, checked, "a figure without a legend check");
    let html = read(&run.dir.join("index.html"));
    let captions: Vec<&str> = html
        .split("<figcaption>")
        .skip(1)
        .filter_map(|t| t.split_once("</figcaption>").map(|c| c.0))
        .collect();
    assert_eq!(captions.len(), svgs.len());
    for (k, c) in captions.iter().enumerate() {
        assert!(c.starts_with(&format!("Fig. {} — ", k + 1)), "{c}");
    }
}

#[test]
fn without_figures_and_cross_check_the_tree_step_says_what_was_skipped() {
    let run = solve(
        "tree-bare",
        TREE,
        KNOTS,
        &["--no-figures", "--no-cross-check"],
    );
    assert_eq!(run.code, 2, "{}", run.stdout);
    let summary = json(&run.dir.join("summary.json"));
    assert_eq!(
        summary["status"],
        serde_json::json!({"not_certified": {"skipped": "cross_check"}})
    );
    assert!(summary["cross_check"].is_null());
    let files: Vec<String> = std::fs::read_dir(&run.dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        !files
            .iter()
            .any(|f| f.ends_with(".svg") || f.ends_with(".html")),
        "{files:?}"
    );
    // The same speed as with the cross-check: it does not change the solution.
    let full = json(&example1().dir.join("summary.json"));
    assert_eq!(summary["speed_kmh"], full["speed_kmh"]);
}

#[test]
fn a_contact_the_robot_does_not_have_is_refused_naming_the_key() {
    let gait = example1_knot_gait_with("tree-bad-contact", "\"swing_heel\"", "\"swing_hell\"");
    let out_dir = gait.with_file_name("out");
    let out = solve_to(TREE, &gait, &out_dir, &[]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.contains("path.schedule[1].contacts") && err.contains("swing_hell"),
        "{err}"
    );
    assert!(!out_dir.exists(), "a folder was written");
}

#[test]
fn step_length_and_subsets_are_refused_for_a_tree_robot() {
    for (extra, option) in [
        (["--step-length", "0.4"], "--step-length"),
        (["--subsets", "--no-figures"], "--subsets"),
    ] {
        let dir = scratch("tree-refused").join("run");
        let mut args = vec!["solve", "--robot", TREE, "--gait", KNOTS, "--out"];
        args.push(dir.to_str().unwrap());
        args.extend_from_slice(&extra);
        let out = stride(&args);
        assert_eq!(out.status.code(), Some(1), "{extra:?}");
        assert!(stderr(&out).contains(option), "{}", stderr(&out));
        assert!(!dir.exists());
    }
}

#[test]
fn inspect_prints_the_region_and_its_rows_for_a_tree_robot() {
    let out = stride(&["inspect", "--robot", TREE, "--gait", KNOTS, "--s", "0.9"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["phase"], 1);
    let rows: Vec<&str> = report["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let mut want: Vec<String> = names(&robot(), "actuators")
        .iter()
        .map(|a| format!("{a} torque"))
        .collect();
    for point in ["stance_toe", "swing_heel"] {
        want.push(format!("{point} friction (backward)"));
        want.push(format!("{point} friction (forward)"));
    }
    assert_eq!(rows, want);
    // b_max is the top of the region's polygon; the two points of the phase on the ground.
    let top = report["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v[1].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(report["b_max"].as_f64().unwrap(), top);
    assert!(top > 0.0);
    for point in ["stance_toe", "swing_heel"] {
        let z = report["points"][point][1].as_f64().unwrap();
        assert!(z.abs() < 1e-9, "{point} at z = {z}");
    }
}

/// RABBIT through `stride solve`: the NI solver's step (on the segments of its
/// underactuated single support) exactly checked, independently checked and confirmed by
/// the reachability solver: certified, exit 0.
#[test]
fn rabbit_is_solved_and_certified() {
    let run = solve(
        "tree-rabbit",
        "data/robots/rabbit.json",
        "data/gaits/rabbit_knots.json",
        &["--no-figures"],
    );
    assert_eq!(run.code, 0, "exit {}", run.code);
    let summary = json(&run.dir.join("summary.json"));
    let last = run.stdout.lines().last().unwrap();
    assert_eq!(last, "status: ok");
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["cross_check"]["kind"], "agree");
    let eom = summary["max_violation"]["equations_of_motion"]
        .as_f64()
        .unwrap();
    assert!(eom < 1e-9, "{eom}");
}

/// RABBIT at 30 % of its torque limits cannot start its step: `stride solve` exits 3, and
/// `summary.json` names the limits that conflict where no motion is admissible (each a
/// torque limit of the robot file as written) and the limit that would admit one, as the
/// message does.
#[test]
fn an_infeasible_tree_step_names_its_conflict_and_remedies() {
    let dir = scratch("tree-infeasible");
    let text = read(&root().join("data/robots/rabbit.json"));
    assert_eq!(text.matches("\"torque_limit\": 75").count(), 4);
    let robot = dir.join("weak_rabbit.json");
    std::fs::write(
        &robot,
        text.replace("\"torque_limit\": 75", "\"torque_limit\": 22.5"),
    )
    .unwrap();
    let run = solve(
        "tree-infeasible-run",
        robot.to_str().unwrap(),
        "data/gaits/rabbit_knots.json",
        &["--no-figures"],
    );
    assert_eq!(run.code, 3, "{}", run.stdout);
    let summary = json(&run.dir.join("summary.json"));
    assert_eq!(summary["status"], "infeasible");
    let infeasible = &summary["infeasible"];
    assert_eq!(infeasible["reason"], "empty_region");
    let (conflict, remedies) = (
        strings(&infeasible["conflict"]),
        strings(&infeasible["remedies"]),
    );
    assert!(!conflict.is_empty() && !remedies.is_empty(), "{infeasible}");
    let actuators = strings(&summary["actuators"]);
    let names_an_actuator = |t: &str| {
        actuators
            .iter()
            .any(|a| t.starts_with(&format!("{a} torque ")))
    };
    for limit in &conflict {
        assert!(names_an_actuator(limit), "{limit}");
        assert!(
            limit.ends_with("= 22.5 N m") || limit.ends_with("= -22.5 N m"),
            "{limit}"
        );
    }
    for remedy in &remedies {
        assert!(names_an_actuator(remedy), "{remedy}");
        assert!(remedy.ends_with("(now 22.5)"), "{remedy}");
    }
    let message = infeasible["message"].as_str().unwrap();
    for part in conflict.iter().chain(&remedies) {
        assert!(message.contains(part.as_str()), "{message} lacks {part}");
    }
    assert!(run.stdout.contains(message), "{}", run.stdout);
}

#[test]
fn a_tree_robot_is_refused_by_optimize_and_with_a_table_i_gait_saying_why() {
    let dir = scratch("tree-sweep").join("out");
    let out_dir = dir.to_str().unwrap();
    let optimize = stride(&[
        "optimize", "--robot", TREE, "--gait", KNOTS, "--out", out_dir,
    ]);
    assert_eq!(optimize.status.code(), Some(1));
    assert!(
        stderr(&optimize).contains("robot tree file cannot be optimized"),
        "{}",
        stderr(&optimize)
    );
    let table_i = stride(&[
        "solve",
        "--robot",
        TREE,
        "--gait",
        "data/gaits/example1.json",
        "--out",
        out_dir,
    ]);
    assert_eq!(table_i.status.code(), Some(1));
    assert!(
        stderr(&table_i).contains("knot gait"),
        "{}",
        stderr(&table_i)
    );
    assert!(!dir.exists());
}
