//! The sweep of a tree robot over knot gait files x `mu` (docs/own_robot.md, "A sweep of
//! knot gaits"): every point as its own `solve_tree_step`, an infeasible point marked while
//! the others are solved, the fastest point the best of the points, and bad input refused
//! naming the file or the value before anything is solved.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use stride_biped::{solve_tree_step, TreeOutcome, TreeSolveOptions, TreeStep};
use stride_sweep::{tree_sweep, PointStatus, TreeSweep, TreeSweepError};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

const ROBOT: &str = "data/robots/table2_tree.json";

/// Three gait files of the Example 1 family (0.35, 0.45, 0.50 m).
fn gaits() -> Vec<PathBuf> {
    ["035", "045", "050"]
        .iter()
        .map(|d| root().join(format!("data/gaits/example1_step{d}_knots.json")))
        .collect()
}

/// The sweep equals its points solved one by one: each gait file read again on its own,
/// its `mu` replaced, solved by `solve_tree_step`: the same status and the same step time
/// (bit for bit: each point is solved on its own). A tiny `mu` is infeasible everywhere
/// (marked, with where and why), the gait's own `mu` infeasible at 0.50 m only, and the
/// fastest point is the highest certified speed of all.
#[test]
fn the_tree_sweep_is_its_points_solved_one_by_one() {
    let mu = [0.01, 0.2];
    let options = TreeSolveOptions::default();
    let sweep = TreeSweep::read(&root().join(ROBOT), &gaits(), &mu, options).unwrap();
    let result = tree_sweep(&sweep, &|_| {});
    assert_eq!(result.points.len(), 6);
    let mut k = 0;
    for &m in &mu {
        for gait in gaits() {
            let p = &result.points[k];
            k += 1;
            assert_eq!((p.gait.as_path(), p.mu), (gait.as_path(), m));
            let own = TreeStep::read(&root().join(ROBOT), &gait).unwrap();
            let step = TreeStep::new(own.model().clone(), own.path().with_mu(m));
            let sol = solve_tree_step(&step, &options).unwrap();
            assert_eq!(p.status, PointStatus::from(sol.status), "{p:?}");
            assert_eq!(p.step_length_m, own.path().step_length());
            match sol.outcome {
                TreeOutcome::Step(t) => {
                    assert_eq!(p.step_time_s, Some(t), "{p:?}");
                    assert_eq!(p.speed_kmh, sol.speed_kmh);
                }
                _ => {
                    assert_eq!(p.step_time_s, None);
                    assert!(
                        p.reason.as_deref().unwrap().contains("no step: at s ="),
                        "{p:?}"
                    );
                }
            }
        }
    }
    let statuses: Vec<PointStatus> = result.points.iter().map(|p| p.status).collect();
    use PointStatus::{Infeasible, Ok};
    assert_eq!(
        statuses,
        [Infeasible, Infeasible, Infeasible, Ok, Ok, Infeasible]
    );
    let fastest = result
        .points
        .iter()
        .filter_map(|p| p.certified_speed())
        .fold(f64::NEG_INFINITY, f64::max);
    let best = result.best.as_ref().unwrap();
    assert_eq!(best.certified_speed(), Some(fastest));
    assert_eq!(best, &result.points[4]);
}

/// Without `mu` values, each gait file is solved at its own `mu` (0.2 for the family).
#[test]
fn without_mu_each_gait_file_keeps_its_own() {
    let gaits = &gaits()[..1];
    let sweep =
        TreeSweep::read(&root().join(ROBOT), gaits, &[], TreeSolveOptions::default()).unwrap();
    let points = sweep.points();
    assert_eq!(points.len(), 1);
    assert_eq!(points[0].mu, 0.2);
}

/// A scratch folder of this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stride-tree-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Bad input is refused before anything is solved, naming the file or the value: a gait
/// file that is missing, one naming a contact point the robot lacks (after a good one), a
/// `mu` out of range, no gait at all, a missing robot file.
#[test]
fn bad_input_is_refused_naming_the_file_or_the_value() {
    let robot = root().join(ROBOT);
    let options = TreeSolveOptions::default();
    let missing = root().join("data/gaits/no_such_gait.json");
    let e =
        TreeSweep::read(&robot, &[gaits()[0].clone(), missing.clone()], &[], options).unwrap_err();
    assert!(
        matches!(&e, TreeSweepError::Gait { file, .. } if *file == missing),
        "{e}"
    );
    assert!(e.to_string().contains("no_such_gait.json"), "{e}");

    let dir = scratch("contact");
    let text = std::fs::read_to_string(&gaits()[0]).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, text.replace("\"swing_heel\"", "\"swing_hell\"")).unwrap();
    std::fs::copy(
        root().join("data/gaits/example1_step035_knots.csv"),
        dir.join("example1_step035_knots.csv"),
    )
    .unwrap();
    let e = TreeSweep::read(&robot, &[gaits()[0].clone(), bad.clone()], &[], options).unwrap_err();
    let TreeSweepError::Gait { file, source } = &e else {
        panic!("{e}")
    };
    assert_eq!(file, &bad);
    let why = source.to_string();
    assert!(
        why.contains("path.schedule[1].contacts") && why.contains("swing_hell"),
        "{why}"
    );

    for mu in [0.0, -1.0, 1e5, f64::NAN] {
        let e = TreeSweep::read(&robot, &gaits(), &[0.2, mu], options).unwrap_err();
        assert!(matches!(e, TreeSweepError::Mu { .. }), "{mu}: {e}");
    }
    let e = TreeSweep::read(&robot, &[], &[], options).unwrap_err();
    assert!(matches!(e, TreeSweepError::NoGait), "{e}");
    let no_robot = root().join("data/robots/no_such_robot.json");
    let e = TreeSweep::read(&no_robot, &gaits(), &[], options).unwrap_err();
    assert!(
        matches!(&e, TreeSweepError::Robot { file, .. } if *file == no_robot),
        "{e}"
    );
}
