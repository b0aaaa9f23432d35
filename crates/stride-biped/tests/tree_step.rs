//! Any robot through the generic path (docs/own_robot.md): the tree description of the
//! paper's robots with a knot gait, against the hand-written 7-link model and the paper's
//! step times.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use nalgebra::DVector;
use stride_biped::tree_step::region_of_rows;
use stride_biped::{
    solve_tree_step, tree_rows_of, tree_verify, Status, Step, TreeOutcome, TreeSolveOptions,
    TreeStep,
};
use stride_dynamics::{Data, Robot};
use stride_gait::projection::ConstraintRows;
use stride_gait::tree_rows::tree_rows;
use stride_gait::{Gait, KnotTable, Phase, TreePoint};
use stride_phase::{solve, NiOptions};
use stride_polygon::{sample_grid, RegionBounds};

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

/// The 7-link biped of Table II written as a tree on Example 1's knot gait.
fn example1_tree() -> TreeStep {
    tree_step(
        "data/robots/table2_tree.json",
        "data/gaits/example1_knots.json",
    )
}

fn tree_step(robot: &str, gait: &str) -> TreeStep {
    TreeStep::read(&root().join(robot), &root().join(gait)).unwrap()
}

fn table_i_step(robot: &str, gait: &str) -> Step {
    let robot = Robot::from_path(&root().join(robot)).unwrap();
    let gait = Gait::from_path(&root().join(gait)).unwrap();
    Step::new(robot, gait).unwrap()
}

/// The NI solver's step time on `field` with its default options.
fn ni_time<F: stride_phase::RegionField>(field: &F) -> f64 {
    solve(field, &NiOptions::default())
        .unwrap()
        .outcome
        .feasible()
        .unwrap()
        .step_time
}

/// At the postures of the Table I pattern, the generic rows of the tree description equal
/// the hand-written rows: the single-support rows entry by entry, the double-support
/// region vertex by vertex.
#[test]
fn generic_rows_equal_the_hand_written_rows() {
    let hand = table_i_step("data/robots/table2.json", "data/gaits/example1.json");
    let tree = example1_tree();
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
    let tree = example1_tree();
    let t = ni_time(&tree);
    let hand = table_i_step("data/robots/table2.json", "data/gaits/example1.json");
    let t_hand = ni_time(&stride_biped::BipedField::new(&hand));
    let rel = (t - t_hand).abs() / t_hand;
    println!("T tree {t:.7} s, Table I {t_hand:.7} s, relative {rel:.2e}");
    assert!(rel < 5e-4, "{rel:e}");
}

/// The whole tree pipeline on Example 1: the exact check at every sample of the trajectory
/// (the equations of motion with `M` and `h` of the composite rigid body and Newton-Euler
/// algorithms, every bound), the independent check of the exported time series and the
/// cross-check with the reachability solver pass: certified.
#[test]
fn example_1_tree_step_is_exactly_checked_and_cross_checked() {
    let tree = example1_tree();
    let sol = solve_tree_step(&tree, &TreeSolveOptions::default()).unwrap();
    let (eom, bounds) = sol.max_violation;
    println!(
        "status {}, speed {:?} km/h, eom {eom:.2e}, bounds {bounds:.2e}, samples {}, {:?}",
        sol.status,
        sol.speed_kmh,
        sol.trajectory.samples.len(),
        sol.cross_check
    );
    println!("{}", sol.verification.as_ref().unwrap().brief());
    assert_eq!(sol.status, Status::Ok);
    assert!(eom < 1e-9 && bounds < 1e-6, "{eom:e} {bounds:e}");
    assert!(sol.cross_check.unwrap().agrees());
}

const EXAMPLE2_COMMENTS: [&str; 2] = [
    "Example 2 (data/robots/table3.json, data/gaits/example2.json): the Table I pattern",
    "sampled at h = 0.01 with q' (crates/stride-biped/tests/tree_step.rs writes this file)",
];

/// Example 2 through the tree description `table3_tree.json` and a knot file sampled from its
/// Table I pattern at `h = 0.01` (written with `STRIDE_WRITE_KNOTS=1`, else compared with the
/// committed file): the Table I step time to 0.05 %, certified.
#[test]
fn example_2_through_the_tree_description() {
    let hand = table_i_step("data/robots/table3.json", "data/gaits/example2.json");
    let knots = KnotTable::sample(hand.pattern(), (80, 20), EXAMPLE2_COMMENTS.len()).unwrap();
    let text = KnotTable::to_csv(&knots, &EXAMPLE2_COMMENTS);
    let file = root().join("data/gaits/example2_knots.csv");
    if std::env::var_os("STRIDE_WRITE_KNOTS").is_some() {
        std::fs::write(&file, &text).unwrap();
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text);
    let tree = tree_step(
        "data/robots/table3_tree.json",
        "data/gaits/example2_knots.json",
    );
    let sol = solve_tree_step(&tree, &TreeSolveOptions::default()).unwrap();
    let t_hand = ni_time(&stride_biped::BipedField::new(&hand));
    let TreeOutcome::Step(t) = sol.outcome else {
        panic!("{:?}", sol.outcome)
    };
    let rel = (t - t_hand).abs() / t_hand;
    println!(
        "Example 2: T tree {t:.7} s ({:.3} km/h), Table I {t_hand:.7} s, relative {rel:.2e}, {}",
        sol.speed_kmh.unwrap(),
        sol.status
    );
    assert!(rel < 5e-4, "{rel:e}");
    assert_eq!(sol.status, Status::Ok);
}

/// The knot spline's error, measured: Example 2 through the tree description with knots
/// sampled from its Table I pattern at `h = 0.01, 0.005, 0.0025`. The step time's error
/// falls faster than `h^2` (measured: by 7.2, then 18 per halving): the cubic spline's `q''`
/// is off by `O(h^2)` pointwise, but that leading term oscillates with zero mean across each
/// knot interval, and the step time integrates it, so its error tends to `O(h^4)`.
#[test]
fn the_knot_spacing_sets_the_step_time_error_faster_than_second_order() {
    let hand = table_i_step("data/robots/table3.json", "data/gaits/example2.json");
    let t_hand = ni_time(&stride_biped::BipedField::new(&hand));
    let tree = tree_step(
        "data/robots/table3_tree.json",
        "data/gaits/example2_knots.json",
    );
    let text = std::fs::read_to_string(root().join("data/gaits/example2_knots.json")).unwrap();
    let gait: stride_gait::TreeGait = serde_json::from_str(&text).unwrap();
    let mut errors = Vec::new();
    for n in [(80, 20), (160, 40), (320, 80)] {
        let knots = KnotTable::sample(hand.pattern(), n, 0).unwrap();
        let table = KnotTable {
            origin: "sampled".to_string(),
            knots,
        };
        let path = stride_gait::TreePath::new(tree.model(), &gait, &table).unwrap();
        let step = TreeStep::new(tree.model().clone(), path);
        let t = ni_time(&step);
        errors.push((t - t_hand) / t_hand);
    }
    println!("relative step time error at h = 0.01, 0.005, 0.0025: {errors:?}");
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(ratio > 4.0, "{errors:?}");
    }
}

/// The independent check of a tree robot's export can fail: torques 2 % off, a trunk 5 %
/// heavier in the model that checks, a friction coefficient below what the forces need, and
/// the robot lifted 0.1 mm off its contacts are each caught by the check they break.
#[test]
fn the_tree_independent_check_catches_what_is_wrong() {
    use stride_biped::verify::Check;
    let tree = example1_tree();
    let sol = solve_tree_step(&tree, &TreeSolveOptions::default()).unwrap();
    let rows = tree_rows_of(&sol.export);
    assert!(tree_verify(&tree, &rows).passed);
    let failed = |step: &TreeStep, rows: &[stride_biped::TreeRow]| tree_verify(step, rows).failed;
    let mut torques = rows.clone();
    torques.iter_mut().for_each(|r| r.tau[1] *= 1.02);
    assert!(failed(&tree, &torques).contains(&Check::EquationsOfMotion));
    let mut description =
        stride_dynamics::Description::from_path(&root().join("data/robots/table2_tree.json"))
            .unwrap();
    description.links[3].mass *= 1.05;
    let heavier = TreeStep::new(
        stride_dynamics::Model::new(&description).unwrap(),
        tree.path().clone(),
    );
    assert!(failed(&heavier, &rows).contains(&Check::EquationsOfMotion));
    let slippery = TreeStep::new(tree.model().clone(), tree.path().with_mu(0.05));
    assert!(failed(&slippery, &rows).contains(&Check::Friction));
    let mut moved = rows.clone();
    let n = tree.model().link_count();
    moved.iter_mut().for_each(|r| r.q[n + 1] += 1e-4);
    assert!(failed(&tree, &moved).contains(&Check::Contacts));
}

/// The step lengths of the family of Example 1 knot gaits, m, and the files' stems.
const EXAMPLE1_FAMILY: [(f64, &str); 4] = [
    (0.35, "example1_step035_knots"),
    (0.40, "example1_step040_knots"),
    (0.45, "example1_step045_knots"),
    (0.50, "example1_step050_knots"),
];

/// Knot intervals of the family: `h = 0.02` in both phases (small files, a quick sweep).
const EXAMPLE1_FAMILY_INTERVALS: (usize, usize) = (40, 10);

/// The gait file of one member of the family: Example 1's `mu` and the schedule of
/// `example1_knots.json`, the knots in `STEM.csv`.
fn family_gait_file(step_length: f64, mu: f64, stem: &str) -> String {
    format!(
        "{{\n  \"step_length\": {step_length},\n  \"mu\": {mu},\n  \"path\": {{\n    \
         \"knots\": \"{stem}.csv\",\n    \"schedule\": [\n      \
         {{ \"end\": 0.8, \"contacts\": [\"stance_heel\", \"stance_toe\"] }},\n      \
         {{ \"end\": 1.0, \"contacts\": [\"stance_toe\", \"swing_heel\"] }}\n    ]\n  }}\n}}\n"
    )
}

/// The family of knot gaits a sweep of `table2_tree.json` runs over (docs/own_robot.md, "A
/// sweep of knot gaits"): the Table I pattern of Example 1 at step lengths 0.35 to 0.50 m,
/// sampled at `h = 0.02` with `q'` (written with `STRIDE_WRITE_KNOTS=1`, else compared with
/// the committed files); each reads as a tree gait of `table2_tree.json`.
#[test]
fn the_committed_example_1_family_is_the_generators() {
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let base = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    for (step_length, stem) in EXAMPLE1_FAMILY {
        let gait = Gait {
            step_length,
            ..base
        };
        let hand = Step::new(robot.clone(), gait).unwrap();
        let comments = [
            format!(
                "Example 1 (data/robots/table2.json, data/gaits/example1.json) at step length \
                 {step_length} m: the Table I pattern"
            ),
            "sampled at h = 0.02 with q' (crates/stride-biped/tests/tree_step.rs writes this file)"
                .to_string(),
        ];
        let comments: Vec<&str> = comments.iter().map(String::as_str).collect();
        let knots =
            KnotTable::sample(hand.pattern(), EXAMPLE1_FAMILY_INTERVALS, comments.len()).unwrap();
        let files = [
            (format!("{stem}.csv"), KnotTable::to_csv(&knots, &comments)),
            (
                format!("{stem}.json"),
                family_gait_file(step_length, base.mu, stem),
            ),
        ];
        for (name, text) in files {
            let file = root().join("data/gaits").join(name);
            if std::env::var_os("STRIDE_WRITE_KNOTS").is_some() {
                std::fs::write(&file, &text).unwrap();
            }
            assert_eq!(std::fs::read_to_string(&file).unwrap(), text, "{stem}");
        }
        let tree = tree_step(
            "data/robots/table2_tree.json",
            &format!("data/gaits/{stem}.json"),
        );
        assert_eq!(tree.path().step_length(), step_length);
    }
}
