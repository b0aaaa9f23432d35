//! Any robot through the generic path (docs/own_robot.md): the tree description of the
//! paper's robots with a knot gait, against the hand-written 7-link model and the paper's
//! step times.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use nalgebra::DVector;
use stride_biped::tree_step::region_of_rows;
use stride_biped::{solve_tree_step, Check, Status, Step, TreeSolveOptions, TreeStep};
use stride_dynamics::{Data, Robot};
use stride_gait::projection::ConstraintRows;
use stride_gait::tree_rows::tree_rows;
use stride_gait::{Gait, Phase, TreePoint};
use stride_phase::{solve, NiOptions};
use stride_polygon::{sample_grid, RegionBounds};

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

fn tree_step(robot: &str, gait: &str) -> TreeStep {
    TreeStep::read(&root().join(robot), &root().join(gait)).unwrap()
}

fn table_i_step(robot: &str, gait: &str) -> Step {
    let robot = Robot::from_path(&root().join(robot)).unwrap();
    let gait = Gait::from_path(&root().join(gait)).unwrap();
    Step::new(robot, gait).unwrap()
}

/// At the postures of the Table I pattern, the generic rows of the tree description equal
/// the hand-written rows: the single-support rows entry by entry, the double-support
/// region vertex by vertex.
#[test]
fn generic_rows_equal_the_hand_written_rows() {
    let hand = table_i_step("data/robots/table2.json", "data/gaits/example1.json");
    let tree = tree_step(
        "data/robots/table2_tree.json",
        "data/gaits/example1_knots.json",
    );
    let mut data = Data::new(tree.model());
    let (mut worst_row, mut worst_vertex) = (0.0_f64, 0.0_f64);
    for (s, side) in sample_grid(100, &[hand.pattern().s_c()]) {
        let (p, rows) = hand.rows(s, side).unwrap();
        let phase = usize::from(p.phase == Phase::Dsp);
        let point = TreePoint {
            s,
            phase,
            q: DVector::from_column_slice(p.q.as_slice()),
            dq: DVector::from_column_slice(p.dq.as_slice()),
            ddq: DVector::from_column_slice(p.ddq.as_slice()),
        };
        let generic = tree_rows(tree.model(), &mut data, tree.path(), &point).unwrap();
        assert!(!generic.underactuated);
        match rows {
            ConstraintRows::Ssp(r) => {
                assert!(generic.null.is_none());
                for (want, got) in [
                    (&r.cbar, &generic.c),
                    (&r.dbar, &generic.d),
                    (&r.ebar, &generic.e),
                ] {
                    for (w, g) in want.iter().zip(got) {
                        worst_row = worst_row.max((w - g).abs() / (1.0 + w.abs()));
                    }
                }
            }
            ConstraintRows::Dsp(_) => {
                assert!(generic.null.is_some());
                let want = hand.region(s, side).unwrap();
                let got = region_of_rows(&generic, RegionBounds::default()).unwrap();
                // The same convex set: every vertex of each inside the other, to round-off
                // (a vertex count may differ by a vertex that round-off splits in two).
                let scale = 1.0 + want.b_max().unwrap().abs();
                println!(
                    "s {s}: b_max {:?} {:?} b_min {:?} {:?} nv {} {}",
                    want.b_max(),
                    got.b_max(),
                    want.b_min(),
                    got.b_min(),
                    want.vertices().len(),
                    got.vertices().len()
                );
                for (x, y) in [(&want, &got), (&got, &want)] {
                    for v in x.vertices() {
                        let mut tol = 1e-12 * scale;
                        while !y.contains(v.a, v.b, tol) {
                            tol *= 2.0;
                        }
                        worst_vertex = worst_vertex.max(tol / scale);
                    }
                }
            }
        }
    }
    println!("largest relative difference: rows {worst_row:.2e}, DSP regions {worst_vertex:.2e}");
    assert!(worst_row < 1e-11, "rows {worst_row:e}");
    assert!(worst_vertex < 1e-9, "vertices {worst_vertex:e}");
}

/// Example 1 through the tree description and the knot file sampled from its Table I
/// pattern: the step time of the Table I pattern to 0.05 %.
#[test]
fn example_1_through_the_tree_description() {
    let tree = tree_step(
        "data/robots/table2_tree.json",
        "data/gaits/example1_knots.json",
    );
    let plane = solve(&tree, &NiOptions::default()).unwrap();
    let t = plane.outcome.feasible().unwrap().step_time;
    let hand = table_i_step("data/robots/table2.json", "data/gaits/example1.json");
    let t_hand = solve(&stride_biped::BipedField::new(&hand), &NiOptions::default())
        .unwrap()
        .outcome
        .feasible()
        .unwrap()
        .step_time;
    let rel = (t - t_hand).abs() / t_hand;
    println!("T tree {t:.7} s, Table I {t_hand:.7} s, relative {rel:.2e}");
    assert!(rel < 5e-4, "{rel:e}");
}

/// The whole tree pipeline on Example 1: the exact check at every sample of the trajectory
/// (the equations of motion with `M` and `h` of the composite rigid body and Newton-Euler
/// algorithms, every bound) and the cross-check with the reachability solver pass; without
/// the independent check of an export the step is not certified.
#[test]
fn example_1_tree_step_is_exactly_checked_and_cross_checked() {
    let tree = tree_step(
        "data/robots/table2_tree.json",
        "data/gaits/example1_knots.json",
    );
    let sol = solve_tree_step(&tree, &TreeSolveOptions::default()).unwrap();
    let (eom, bounds) = sol.max_violation;
    println!(
        "status {}, speed {:?} km/h, eom {eom:.2e}, bounds {bounds:.2e}, samples {}, {:?}",
        sol.status,
        sol.speed_kmh,
        sol.trajectory.samples.len(),
        sol.cross_check
    );
    assert_eq!(
        sol.status,
        Status::NotCertified {
            skipped: Check::IndependentCheck
        }
    );
    assert!(eom < 1e-9 && bounds < 1e-6, "{eom:e} {bounds:e}");
    assert!(sol.cross_check.unwrap().agrees());
}
