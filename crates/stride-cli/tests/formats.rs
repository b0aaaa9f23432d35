//! `docs/formats.md` against the files the binary really writes: Example 1 solved (with its
//! figures, without the cross-check, and a step too long to walk), a small sweep, `stride
//! verify` and `stride inspect`. Each table of a file's keys or columns must list exactly
//! the keys or columns of the real file, every JSON key at any depth must be named in the
//! document, and the statuses and exit codes the runs give must be the documented ones.

#![allow(clippy::unwrap_used)]

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

use common::{example1_knot_gait_with, root, scratch, solve_to, stderr, stride};
use serde_json::Value;

/// The text of `docs/formats.md`.
fn doc() -> &'static str {
    static DOC: OnceLock<String> = OnceLock::new();
    DOC.get_or_init(|| std::fs::read_to_string(root().join("docs/formats.md")).unwrap())
}

/// The cells of the rows of the first table under the heading whose text is `heading`
/// (any level), without its header and separator rows; panics if there is none.
fn table(heading: &str) -> Vec<Vec<String>> {
    let mut lines = doc()
        .lines()
        .skip_while(|l| !(l.starts_with('#') && l.trim_start_matches('#').trim() == heading));
    assert!(
        lines.next().is_some(),
        "docs/formats.md has no heading {heading:?}"
    );
    let rows: Vec<Vec<String>> = lines
        .take_while(|l| !l.starts_with('#'))
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            let inner = l.trim().strip_prefix('|').unwrap_or(l);
            let inner = inner.strip_suffix('|').unwrap_or(inner);
            inner.split('|').map(|c| c.trim().to_string()).collect()
        })
        .collect();
    assert!(
        !rows.is_empty(),
        "no table under {heading:?} in docs/formats.md"
    );
    rows
}

/// The names in backticks in `text`.
fn backticked(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The names in backticks in the first cell of each row of the table under `heading`.
fn documented(heading: &str) -> BTreeSet<String> {
    table(heading)
        .iter()
        .flat_map(|row| backticked(&row[0]))
        .collect()
}

/// Every name in backticks anywhere in the document, with each key of a dotted path
/// (`links.foot.mass` names `links`, `foot` and `mass`).
fn named_anywhere() -> BTreeSet<String> {
    let names = backticked(doc());
    let keys = names.iter().flat_map(|n| n.split('.').map(str::to_string));
    names.iter().cloned().chain(keys).collect()
}

/// Whether `name` is a key name (letters, digits and `_`), not a formula or a value.
fn is_key(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Assert that the table under `heading` lists exactly `actual`.
fn assert_lists(heading: &str, actual: &BTreeSet<String>) {
    let listed = documented(heading);
    let missing: Vec<_> = actual.difference(&listed).collect();
    let extra: Vec<_> = listed.difference(actual).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "docs/formats.md, table under {heading:?}: not documented {missing:?}; documented but \
         not in the output {extra:?}"
    );
}

/// The keys of the JSON object `value`.
fn keys(value: &Value) -> BTreeSet<String> {
    value.as_object().unwrap().keys().cloned().collect()
}

/// Every object key at any depth of `value`.
fn all_keys(value: &Value, into: &mut BTreeSet<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                into.insert(k.clone());
                all_keys(v, into);
            }
        }
        Value::Array(items) => items.iter().for_each(|v| all_keys(v, into)),
        _ => {}
    }
}

/// The dotted path of every value of `value` that is not an object, below `prefix`.
fn leaf_paths(value: &Value, prefix: &str, into: &mut BTreeSet<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaf_paths(v, &path, into);
            }
        }
        _ => {
            into.insert(prefix.to_string());
        }
    }
}

/// Assert that the files of `dir` are those the table under `heading` lists: each file
/// named there by its name or its stem (a figure's `.svg` and `.png`), each name there the
/// name or the stem of a file (names starting with `.` are the extensions of the row).
fn assert_folder(dir: &Path, heading: &str) {
    assert_folder_as(dir, heading, &|name| name.to_string());
}

/// [`assert_folder`] with each file's name first mapped by `as_documented` (a name made
/// of a key, such as `slice_s_c.svg`, to its documented pattern `slice_KEY.svg`).
fn assert_folder_as(dir: &Path, heading: &str, as_documented: &dyn Fn(&str) -> String) {
    let listed: BTreeSet<String> = documented(heading)
        .into_iter()
        .filter(|n| !n.starts_with('.'))
        .collect();
    let present: BTreeSet<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| as_documented(&e.unwrap().file_name().to_string_lossy()))
        .collect();
    let stem = |name: &str| name.rsplit_once('.').map_or(name, |(s, _)| s).to_string();
    let undocumented: Vec<_> = present
        .iter()
        .filter(|f| !listed.contains(*f) && !listed.contains(&stem(f)))
        .collect();
    let absent: Vec<_> = listed
        .iter()
        .filter(|d| !present.iter().any(|f| f == *d || &stem(f) == *d))
        .collect();
    assert!(
        undocumented.is_empty() && absent.is_empty(),
        "{}: files not under {heading:?} in docs/formats.md {undocumented:?}; documented \
         but not written {absent:?}",
        dir.display()
    );
}

/// Assert that every key at any depth of `value` (from `what`) is named in the document.
fn assert_all_keys_named(what: &str, value: &Value) {
    let mut found = BTreeSet::new();
    all_keys(value, &mut found);
    let named = named_anywhere();
    let missing: Vec<_> = found.difference(&named).collect();
    assert!(
        missing.is_empty(),
        "{what}: keys not in docs/formats.md: {missing:?}"
    );
}

/// The header of the CSV file at `path`, as a set of column names.
fn columns(path: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect()
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `stride solve` of Example 1 into a scratch folder with `extra` options: the folder, the
/// exit code and standard output.
fn solve(name: &str, extra: &[&str]) -> (PathBuf, i32, String) {
    let dir = scratch(name).join("run");
    let mut args = vec![
        "solve",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = stride(&args);
    let code = out.status.code().unwrap();
    (dir, code, String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Example 1 solved once for every test of this file, with its figures.
fn example1() -> &'static (PathBuf, i32, String) {
    static RUN: OnceLock<(PathBuf, i32, String)> = OnceLock::new();
    RUN.get_or_init(|| solve("formats-ok", &[]))
}

/// A three-point sweep around Example 1 (two certified, one infeasible) without refinement.
fn sweep() -> &'static PathBuf {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("formats-sweep").join("sweep");
        let out: Output = common::sweep_example1(
            &dir,
            &[
                "--from",
                "0.35",
                "--to",
                "0.55",
                "--count",
                "3",
                "--no-refine",
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        dir
    })
}

#[test]
fn the_solve_folder_holds_the_documented_files() {
    let (dir, code, _) = example1();
    assert_eq!(*code, 0);
    assert_folder(dir, "`stride solve --out DIR`");
    for figure in ["fig09_phase_plane", "fig18_stick_diagram"] {
        for ext in ["svg", "png"] {
            assert!(
                dir.join(format!("{figure}.{ext}")).is_file(),
                "{figure}.{ext}"
            );
        }
    }
}

#[test]
fn the_json_files_of_a_solve_have_the_documented_keys() {
    let (dir, _, _) = example1();
    let summary = json(&dir.join("summary.json"));
    assert_lists("`summary.json`", &keys(&summary));
    assert_all_keys_named("summary.json", &summary);
    assert_lists("`inputs.json`", &keys(&json(&dir.join("inputs.json"))));
    let manifest = json(&dir.join("run.json"));
    assert_lists("`run.json`", &keys(&manifest));
    assert_all_keys_named("run.json export", &manifest["export"]);
    // The documented robot and gait keys are those of inputs.json, as dotted paths.
    let inputs = json(&dir.join("inputs.json"));
    let mut robot = BTreeSet::new();
    leaf_paths(&inputs["robot"], "", &mut robot);
    assert_lists("Robot file (`data/robots/*.json`)", &robot);
    let mut gait = BTreeSet::new();
    leaf_paths(&inputs["gait"], "", &mut gait);
    assert_lists("Gait file (`data/gaits/*.json`)", &gait);
}

#[test]
fn the_csv_files_of_a_solve_have_the_documented_columns() {
    let (dir, _, _) = example1();
    assert_lists("`profile.csv`", &columns(&dir.join("profile.csv")));
    assert_lists("`nfb.csv`", &columns(&dir.join("nfb.csv")));
}

#[test]
fn verify_and_inspect_print_the_documented_keys() {
    let (dir, _, _) = example1();
    let out = stride(&["verify", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let printed: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_lists("`stride verify DIR`", &keys(&printed));
    assert_all_keys_named("stride verify", &printed);
    let out = stride(&[
        "inspect",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--s",
        "0.3",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let printed: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_lists("`stride inspect`", &keys(&printed));
    let points = keys(&printed["points"]);
    let row = table("`stride inspect`")
        .into_iter()
        .find(|r| r[0] == "`points`")
        .unwrap();
    let listed: BTreeSet<String> = backticked(&row[2])
        .into_iter()
        .filter(|n| is_key(n))
        .collect();
    assert_eq!(listed, points);
}

#[test]
fn the_files_of_a_sweep_have_the_documented_keys_and_columns() {
    let dir = sweep();
    assert_folder(
        dir,
        "`stride sweep --out DIR` and `stride merge SHARDS --out DIR`",
    );
    assert!(dir.join("speed_vs_step_length.png").is_file());
    let swept = json(&dir.join("sweep.json"));
    assert_lists("`sweep.json`", &keys(&swept));
    assert_all_keys_named("sweep.json", &swept);
    let log = std::fs::read_to_string(dir.join("points.jsonl")).unwrap();
    let mut lines = log.lines();
    let header: Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert_eq!(keys(&header), BTreeSet::from(["provenance".to_string()]));
    // Every value of the provenance lies under a documented key, and every documented key
    // holds values.
    let mut paths = BTreeSet::new();
    leaf_paths(&header["provenance"], "", &mut paths);
    let listed = documented("The provenance record");
    let under = |p: &String, d: &String| p == d || p.starts_with(&format!("{d}."));
    let loose: Vec<_> = paths
        .iter()
        .filter(|p| !listed.iter().any(|d| under(p, d)))
        .collect();
    let empty: Vec<_> = listed
        .iter()
        .filter(|d| !paths.iter().any(|p| under(p, d)))
        .collect();
    assert!(
        loose.is_empty() && empty.is_empty(),
        "provenance: not documented {loose:?}; documented but absent {empty:?}"
    );
    assert_all_keys_named("the provenance record", &header);
    let mut points = 0;
    for line in lines {
        let point: Value = serde_json::from_str(line).unwrap();
        assert_lists("A point record", &keys(&point));
        points += 1;
    }
    assert_eq!(points, 3);
    assert_lists("`sweep.csv`", &columns(&dir.join("sweep.csv")));
}

/// The row of the statuses table whose JSON cell is `status` (compared without spaces).
fn status_row(status: &Value) -> Vec<String> {
    let compact = status.to_string();
    table("Statuses")
        .into_iter()
        .find(|r| r[0].trim_matches('`').replace(' ', "") == compact)
        .unwrap_or_else(|| panic!("status {compact} is not in the statuses table"))
}

/// Assert that a `stride solve` that exited `code` with `stdout` and wrote `dir` gives the
/// status, its text and the exit code of the document.
fn assert_documented_exit(dir: &Path, code: i32, stdout: &str) {
    let status = &json(&dir.join("summary.json"))["status"];
    let row = status_row(status);
    assert_eq!(
        stdout.lines().last().unwrap_or_default(),
        format!("status: {}", row[1].trim_matches('`'))
    );
    let exits = table("Exit codes");
    let exit = exits
        .iter()
        .find(|r| r[0] == code.to_string())
        .unwrap_or_else(|| panic!("exit code {code} is not in the table"));
    let name = match status {
        Value::String(s) => format!("\"{s}\""),
        other => keys(other).into_iter().next().unwrap(),
    };
    assert!(
        exit[1].contains(&name),
        "exit {code} row {:?} does not name the status {name}",
        exit[1]
    );
}

#[test]
fn solve_exits_with_the_documented_code_and_status() {
    let (dir, code, stdout) = example1();
    assert_documented_exit(dir, *code, stdout);
    let (dir, code, stdout) = solve("formats-nc", &["--no-figures", "--no-cross-check"]);
    assert_eq!(code, 2);
    assert_documented_exit(&dir, code, &stdout);
    let (dir, code, stdout) = solve("formats-inf", &["--no-figures", "--step-length", "0.55"]);
    assert_eq!(code, 3);
    assert_documented_exit(&dir, code, &stdout);
    let summary = json(&dir.join("summary.json"));
    assert_all_keys_named("summary.json of an infeasible step", &summary);
    let reason = summary["infeasible"]["reason"].as_str().unwrap();
    assert!(named_anywhere().contains(reason), "reason {reason}");
    assert_eq!(
        std::fs::read_to_string(dir.join("profile.csv"))
            .unwrap()
            .lines()
            .count(),
        1
    );
}

#[test]
fn sweep_statuses_are_documented_in_json_and_text() {
    let dir = sweep();
    let swept = json(&dir.join("sweep.json"));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut seen = BTreeSet::new();
    for (point, line) in swept["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(csv.lines().skip(1))
    {
        let row = status_row(&point["status"]);
        let text = line.split(',').nth(6).unwrap();
        assert_eq!(text, row[1].trim_matches('`'), "{line}");
        seen.insert(text.to_string());
    }
    assert_eq!(
        seen,
        BTreeSet::from(["ok".to_string(), "infeasible".to_string()])
    );
}

/// A small `stride optimize` of Example 1 over step length x `s_c`, with its figures: the
/// folder, the exit code and standard output.
fn optimization() -> &'static (PathBuf, i32) {
    static RUN: OnceLock<(PathBuf, i32)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("formats-optimize").join("opt");
        let out = stride(&[
            "optimize",
            "--robot",
            "data/robots/table2.json",
            "--gait",
            "data/gaits/example1.json",
            "--vary",
            "step_length=0.40..0.50",
            "--vary",
            "s_c=0.7..0.9",
            "--budget",
            "6",
            "--starts",
            "1",
            "--out",
            dir.to_str().unwrap(),
        ]);
        (dir, out.status.code().unwrap())
    })
}

#[test]
fn the_files_of_an_optimization_have_the_documented_keys_and_columns() {
    let (dir, code) = optimization();
    assert_eq!(*code, 0);
    let slice = |name: &str| match name.strip_prefix("slice_") {
        Some(rest) => format!("slice_KEY.{}", rest.rsplit_once('.').unwrap().1),
        None => name.to_string(),
    };
    assert_folder_as(dir, "`stride optimize --out DIR`", &slice);
    let summary = json(&dir.join("optimize.json"));
    assert_lists("`optimize.json`", &keys(&summary));
    assert_all_keys_named("optimize.json", &summary);
    assert_lists("`evaluations.csv`", &columns(&dir.join("evaluations.csv")));
    assert_lists("`slices.csv`", &columns(&dir.join("slices.csv")));
    assert_folder(&dir.join("best_step"), "`stride solve --out DIR`");
}

#[test]
fn the_best_gait_of_an_optimization_is_a_gait_file_and_its_step_verifies() {
    let (dir, _) = optimization();
    let out = stride(&["verify", dir.join("best_step").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let solved = scratch("formats-best-gait").join("run");
    let gait = dir.join("best_gait.json");
    let out = stride(&[
        "solve",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        gait.to_str().unwrap(),
        "--no-figures",
        "--out",
        solved.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let summary = json(&dir.join("optimize.json"));
    let again = json(&solved.join("summary.json"));
    assert_eq!(again["speed_kmh"], summary["best"]["speed_kmh"]);
}

#[test]
fn an_optimization_without_a_certified_candidate_exits_3_without_a_best_gait() {
    let dir = scratch("formats-optimize-none").join("opt");
    let out = stride(&[
        "optimize",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--vary",
        "step_length=0.60..0.65",
        "--budget",
        "2",
        "--starts",
        "1",
        "--no-figures",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let exits = table("Exit codes");
    assert!(exits
        .iter()
        .any(|r| r[0] == "3" && r[4].contains("no candidate")));
    let summary = json(&dir.join("optimize.json"));
    assert!(summary["best"].is_null() && summary["baseline"].is_null());
    assert!(!dir.join("best_gait.json").exists() && !dir.join("best_step").exists());
}

/// The names listed under `key` in a tree robot's `summary.json`.
fn names_of(summary: &Value, key: &str) -> Vec<String> {
    summary[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn the_files_of_a_tree_solve_have_the_documented_keys_and_columns() {
    let dir = scratch("formats-tree").join("run");
    let (robot, gait) = (
        "data/robots/table2_tree.json",
        "data/gaits/example1_knots.json",
    );
    let out = stride(&[
        "solve",
        "--robot",
        robot,
        "--gait",
        gait,
        "--out",
        dir.to_str().unwrap(),
    ]);
    let code = out.status.code().unwrap();
    assert_documented_exit(&dir, code, &String::from_utf8_lossy(&out.stdout));
    let summary = json(&dir.join("summary.json"));
    assert_lists("`summary.json` of a tree robot", &keys(&summary));
    assert_all_keys_named("summary.json of a tree robot", &summary);
    let actuators = names_of(&summary, "actuators");
    let torque_file = |name: &str| match name.strip_prefix("torque_") {
        Some(rest) if actuators.iter().any(|a| rest.starts_with(a.as_str())) => {
            format!("torque_ACTUATOR.{}", rest.rsplit_once('.').unwrap().1)
        }
        _ => name.to_string(),
    };
    assert_folder_as(
        &dir,
        "`stride solve --out DIR` of a tree robot",
        &torque_file,
    );
    let coordinates = names_of(&summary, "coordinates");
    let points = names_of(&summary, "contact_points");
    let pattern = |column: &str| -> String {
        for (prefix, names, pattern) in [
            ("q_", &coordinates, "q_COORDINATE"),
            ("qd_", &coordinates, "qd_COORDINATE"),
            ("tau_", &actuators, "tau_ACTUATOR"),
        ] {
            if column
                .strip_prefix(prefix)
                .is_some_and(|n| names.iter().any(|c| c == n))
            {
                return pattern.to_string();
            }
        }
        for suffix in ["normal", "tangential"] {
            if points.iter().any(|p| column == format!("{p}_{suffix}")) {
                return format!("POINT_{suffix}");
            }
        }
        column.to_string()
    };
    let found: BTreeSet<String> = columns(&dir.join("trajectory.csv"))
        .iter()
        .map(|c| pattern(c))
        .collect();
    assert_lists("`trajectory.csv`", &found);
    let out = stride(&["inspect", "--robot", robot, "--gait", gait, "--s", "0.5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let printed: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_lists("`stride inspect` of a tree robot", &keys(&printed));
    // The same gait with too little friction for the flat stance foot: infeasible.
    assert_eq!(gait, "data/gaits/example1_knots.json");
    let low_mu = example1_knot_gait_with("formats-tree-infeasible", "\"mu\": 0.2", "\"mu\": 0.02");
    let dir = low_mu.with_file_name("run");
    let out = solve_to(robot, &low_mu, &dir, &["--no-figures"]);
    let code = out.status.code().unwrap();
    assert_eq!(code, 3, "{}", stderr(&out));
    assert_documented_exit(&dir, code, &String::from_utf8_lossy(&out.stdout));
    let summary = json(&dir.join("summary.json"));
    assert_lists("`summary.json` of a tree robot", &keys(&summary));
    assert_all_keys_named("summary.json of an infeasible tree step", &summary);
    let reason = summary["infeasible"]["reason"].as_str().unwrap();
    assert!(named_anywhere().contains(reason), "reason {reason}");
    let rows = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1);
}

/// A sweep of knot gaits on a robot tree file: its folder, `sweep.json`, its points and
/// `sweep.csv` as documented.
#[test]
fn the_files_of_a_tree_sweep_have_the_documented_keys_and_columns() {
    let dir = scratch("formats-tree-sweep").join("sweep");
    let out = common::tree_sweep_example1(&dir, &["035", "050"], "0.2");
    assert!(out.status.success(), "{}", stderr(&out));
    assert_folder(&dir, "`stride sweep --out DIR` of a tree robot");
    let swept = json(&dir.join("sweep.json"));
    assert_lists("`sweep.json` of a tree robot", &keys(&swept));
    assert_all_keys_named("sweep.json of a tree robot", &swept);
    for p in swept["points"].as_array().unwrap() {
        assert_lists("A point of a sweep of knot gaits", &keys(p));
    }
    assert_lists(
        "`sweep.csv` of a tree robot",
        &columns(&dir.join("sweep.csv")),
    );
}
