//! Helpers shared by the `stride` binary's tests.

// Each test binary compiles this module on its own and uses only some of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (where `data/` is).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Run the `stride` binary from the workspace root.
pub fn stride(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stride"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("the stride binary runs")
}

/// `stride sweep` of Example 1's robot and pattern into `out` with `extra` options (the grid,
/// `--no-refine`, ...).
pub fn sweep_example1(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--out",
        out.to_str().expect("a UTF-8 path"),
    ];
    args.extend_from_slice(extra);
    stride(&args)
}

/// `stride solve` of Example 1 (Table II, Table I) into `dir` without figures, with `extra`
/// options; panics with the tool's message if it fails.
pub fn solve_example1(dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "solve",
        "--robot",
        "data/robots/table2.json",
        "--gait",
        "data/gaits/example1.json",
        "--no-figures",
        "--out",
        dir.to_str().expect("a UTF-8 path"),
    ];
    args.extend_from_slice(extra);
    let out = stride(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A fresh, empty scratch folder `stride-PREFIX-PID-K` in the temporary folder, a new `K`
/// at every call.
pub fn scratch(prefix: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("stride-{prefix}-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

/// The standard error of a run, as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Example 1's knot gait written into a fresh scratch folder `stride-PREFIX-...` with `from`
/// replaced by `to` in its text, beside a copy of its knot file: the gait file's path.
pub fn example1_knot_gait_with(prefix: &str, from: &str, to: &str) -> PathBuf {
    knot_gait_with(prefix, "data/gaits/example1_knots.json", from, to)
}

/// The knot gait `gait` (relative to the workspace root) written into a fresh scratch folder
/// `stride-PREFIX-...` with `from` replaced by `to` in its text, beside a copy of its knot
/// file: the gait file's path.
pub fn knot_gait_with(prefix: &str, gait: &str, from: &str, to: &str) -> PathBuf {
    let dir = scratch(prefix);
    let path = root().join(gait);
    let text = std::fs::read_to_string(&path).expect("the knot gait");
    assert!(text.contains(from), "`{from}` is not in the gait");
    std::fs::write(dir.join("gait.json"), text.replace(from, to)).expect("a gait file");
    let value: serde_json::Value = serde_json::from_str(&text).expect("a JSON gait");
    let knots = value["path"]["knots"].as_str().expect("a knot gait");
    let folder = path.parent().expect("the gait's folder");
    std::fs::copy(folder.join(knots), dir.join(knots)).expect("the knot file");
    dir.join("gait.json")
}

/// Write the manifest of the run in `dir` again for the files now in it (its run id, program
/// and export spacing kept): a folder edited and re-stamped, whose folder check passes.
pub fn restamp(dir: &Path) {
    use stride_biped::verify::{Manifest, MANIFEST};
    let path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&path).expect("a manifest");
    let old = Manifest::from_json_str(&text, MANIFEST).expect("a valid manifest");
    let new = Manifest::of_folder(dir, old.run_id, old.program, old.export).expect("hashed");
    let json = serde_json::to_string_pretty(&new).expect("JSON");
    std::fs::write(&path, json + "\n").expect("the manifest written");
}

/// The text of every `<text>` element of an SVG, trimmed.
pub fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            Some(body.split_once("</text>")?.0.trim().to_string())
        })
        .collect()
}

/// `stride solve --robot ROBOT --gait GAIT --out OUT` with the `extra` arguments.
pub fn solve_to(robot: &str, gait: &Path, out: &Path, extra: &[&str]) -> Output {
    let (gait, out) = (gait.to_string_lossy(), out.to_string_lossy());
    let mut args = vec!["solve", "--robot", robot, "--gait", &gait, "--out", &out];
    args.extend_from_slice(extra);
    stride(&args)
}

/// `stride sweep` of Example 1's robot as a tree over the knot gaits of the family at the
/// step lengths `steps` (`"035"`, `"050"`, ...) x `mu` (comma-separated), into `out`.
pub fn tree_sweep_example1(out: &Path, steps: &[&str], mu: &str) -> Output {
    let gaits: Vec<String> = steps
        .iter()
        .map(|d| format!("data/gaits/example1_step{d}_knots.json"))
        .collect();
    let gaits = gaits.join(",");
    let out = out.to_str().expect("a UTF-8 path");
    stride(&[
        "sweep",
        "--robot",
        "data/robots/table2_tree.json",
        "--gait",
        &gaits,
        "--mu",
        mu,
        "--out",
        out,
    ])
}
