//! What `stride verify` reads of a tree robot's run folder: the inputs (`inputs.json`, a
//! [`TreeStepInputs`]) read back exactly and rebuild the step solved; `trajectory.csv`
//! written by the layout ([`trajectory_layout`]) reads back to the rows exported, bit for
//! bit, and to the same certificate; a header of another robot, a bad cell or too few rows
//! is an error naming the file, the line and the column.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use stride_biped::verify::VerifyError;
use stride_biped::{
    read_trajectory_csv, solve_tree_step, trajectory_layout, tree_rows_of, tree_verify,
    TreeSolution, TreeSolveOptions, TreeStep, TreeStepInputs,
};

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

const RABBIT: (&str, &str) = ("data/robots/rabbit.json", "data/gaits/rabbit_knots.json");

fn inputs((robot, gait): (&str, &str)) -> TreeStepInputs {
    TreeStepInputs::read(&root().join(robot), &root().join(gait)).unwrap()
}

/// RABBIT's step solved without the cross-check (the folder's trajectory does not depend on
/// it).
fn rabbit() -> (TreeStep, TreeSolution) {
    let step = inputs(RABBIT).step().unwrap();
    let options = TreeSolveOptions {
        cross_check: None,
        ..TreeSolveOptions::default()
    };
    let sol = solve_tree_step(&step, &options).unwrap();
    (step, sol)
}

/// `trajectory.csv` of `sol` as `stride solve` writes it: the layout's header, then each
/// sample's cells.
fn csv(step: &TreeStep, sol: &TreeSolution) -> String {
    let layout = trajectory_layout(step.model());
    let header: Vec<&str> = layout.iter().map(|(name, _)| name.as_str()).collect();
    let mut text = header.join(",") + "\n";
    for p in &sol.export.samples {
        let cells: Vec<String> = layout.iter().map(|(_, c)| c.cell(p)).collect();
        text.push_str(&(cells.join(",") + "\n"));
    }
    text
}

#[test]
fn the_inputs_read_back_exactly_and_rebuild_the_step() {
    for files in [
        RABBIT,
        (
            "data/robots/table2_tree.json",
            "data/gaits/example1_knots.json",
        ),
        // The 7-link robot file, read as a tree.
        ("data/robots/table2.json", "data/gaits/example1_knots.json"),
    ] {
        let read = inputs(files);
        let text = serde_json::to_string_pretty(&read).unwrap();
        let back: TreeStepInputs = serde_json::from_str(&text).unwrap();
        assert_eq!(back, read, "{files:?}");
        let direct = TreeStep::read(&root().join(files.0), &root().join(files.1)).unwrap();
        let rebuilt = back.step().unwrap();
        assert_eq!(
            format!("{:?}", rebuilt.path()),
            format!("{:?}", direct.path()),
            "{files:?}"
        );
        assert_eq!(rebuilt.model().dof(), direct.model().dof());
    }
}

#[test]
fn inputs_with_an_unknown_key_or_an_invalid_robot_are_refused() {
    let text = serde_json::to_string(&inputs(RABBIT)).unwrap();
    let extra = text.replacen('{', "{\"extra\": 1, ", 1);
    let e = serde_json::from_str::<TreeStepInputs>(&extra).unwrap_err();
    assert!(e.to_string().contains("extra"), "{e}");
    let negative: TreeStepInputs =
        serde_json::from_str(&text.replacen("\"mass\":3.2", "\"mass\":-3.2", 1)).unwrap();
    let e = negative.step().unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
}

#[test]
fn the_written_trajectory_reads_back_to_the_rows_and_their_certificate() {
    let (step, sol) = rabbit();
    let rows = read_trajectory_csv(&step, &csv(&step, &sol), "trajectory.csv").unwrap();
    assert_eq!(rows, tree_rows_of(&sol.export));
    assert_eq!(Some(tree_verify(&step, &rows)), sol.verification);
}

/// The message of the error reading `text`.
fn error(step: &TreeStep, text: &str) -> String {
    let e = read_trajectory_csv(step, text, "dir/trajectory.csv").unwrap_err();
    assert!(
        matches!(
            e,
            VerifyError::Trajectory { .. } | VerifyError::ShortTrajectory { .. }
        ),
        "{e:?}"
    );
    e.to_string()
}

#[test]
fn a_trajectory_that_does_not_fit_the_robot_names_the_file_line_and_column() {
    let (step, sol) = rabbit();
    let text = csv(&step, &sol);
    let (header, body) = text.split_once('\n').unwrap();
    let first = body.lines().next().unwrap();
    let cells: Vec<&str> = first.split(',').collect();
    let with_first = |line: &str| format!("{header}\n{line}\n{}", &body[first.len() + 1..]);
    let replaced = |k: usize, cell: &str| {
        let mut c = cells.clone();
        c[k] = cell;
        with_first(&c.join(","))
    };
    let dropped = header.rsplit_once(',').unwrap().0;
    let cases = [
        (
            text.replacen("q_torso", "q_trunk", 1),
            "dir/trajectory.csv line 1, column 8 (`q_torso`): the header has `q_trunk`",
        ),
        (
            text.replacen(header, dropped, 1),
            "line 1, column 27 (`swing_foot_tangential`): the header ends after 26 columns",
        ),
        (
            text.replacen(header, &format!("{header},zmp_x"), 1),
            "line 1, column 28 (`zmp_x`): a column this robot's trajectory does not have",
        ),
        (
            with_first(&cells[..20].join(",")),
            "line 2, column 21 (`tau_stance_hip`): 20 cells, the header has 27",
        ),
        (
            replaced(2, "2"),
            "line 2, column 3 (`phase`): `2` is not a phase of the schedule (0 to 1)",
        ),
        (
            replaced(9, "inf"),
            "line 2, column 10 (`q_swing_shin`): not a finite number: `inf`",
        ),
        (
            replaced(22, "1,5"),
            "line 2, column 27 (`swing_foot_tangential`): 28 cells, the header has 27",
        ),
        (
            format!("{header}\n{first}\n{first}\n"),
            "dir/trajectory.csv: 2 rows; at least 3 are needed",
        ),
        (String::new(), "line 1, column 1 (`t`)"),
    ];
    for (edited, expected) in cases {
        let message = error(&step, &edited);
        assert!(message.contains(expected), "{expected}: {message}");
    }
}
