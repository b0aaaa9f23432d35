//! The diagnosis of an empty region of a tree robot ([`stride_biped::diagnosis::diagnose_tree`])
//! against the polygon clipper of `stride-polygon`, which it does not use: the limits of the
//! conflict alone leave no admissible region and without any one of them there is one; each
//! remedy, applied to the robot or the gait a little beyond its value and the rows evaluated
//! again, makes the region non-empty, and a little short of it leaves it empty.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use stride_biped::diagnosis::{diagnose_tree, Diagnosis};
use stride_biped::tree_step::region_of_rows;
use stride_biped::{Step, TreeStep};
use stride_dynamics::{Description, Model, Robot};
use stride_gait::{Gait, TreePath, TreeRows};
use stride_polygon::{RegionBounds, Side};

const RABBIT: &str = "data/robots/rabbit.json";
const RABBIT_KNOTS: &str = "data/gaits/rabbit_knots.json";

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

fn description(robot: &str) -> Description {
    Description::from_path(&root().join(robot)).unwrap()
}

/// `robot` with every torque limit times `factor`.
fn weaker(robot: &str, factor: f64) -> Description {
    let mut d = description(robot);
    for a in &mut d.actuators {
        a.torque_limit *= factor;
    }
    d
}

/// The step of `robot` on the knot gait `gait`, with the friction coefficient `mu` instead
/// of the gait's when given.
fn step_of(robot: &Description, gait: &str, mu: Option<f64>) -> TreeStep {
    let model = Model::new(robot).unwrap();
    let path = TreePath::read(&model, &root().join(gait)).unwrap();
    let path = match mu {
        Some(mu) => path.with_mu(mu),
        None => path,
    };
    TreeStep::new(model, path)
}

fn empty_at(step: &TreeStep, s: f64) -> bool {
    step.region_within(s, Side::Before, RegionBounds::default())
        .unwrap()
        .is_empty()
}

/// Which bounds of a row a conflict entry states.
#[derive(Debug, Clone, Copy)]
enum Kept {
    Lower,
    Upper,
    Both,
}

/// The row and the bound of the conflict entry `entry` (`"NAME <= V UNIT"`, `">="`, `"="`),
/// by the row names `names`.
fn parse_entry(names: &[String], entry: &str) -> (usize, Kept) {
    let (row, name) = names
        .iter()
        .enumerate()
        .filter(|(_, n)| entry.starts_with(&format!("{n} ")))
        .max_by_key(|(_, n)| n.len())
        .unwrap_or_else(|| panic!("`{entry}` names no row of {names:?}"));
    let rest = &entry[name.len() + 1..];
    let kept = match rest.split_whitespace().next().unwrap() {
        ">=" => Kept::Lower,
        "<=" => Kept::Upper,
        "=" => Kept::Both,
        other => panic!("`{other}` in `{entry}`"),
    };
    (row, kept)
}

/// Whether the region of `rows` is empty when only the bounds `kept` hold (every other
/// bound of every row lifted).
fn empty_keeping(rows: &TreeRows, kept: &[(usize, Kept)]) -> bool {
    let mut r = rows.clone();
    r.lo.fill(f64::NEG_INFINITY);
    r.hi.fill(f64::INFINITY);
    for &(row, k) in kept {
        if matches!(k, Kept::Lower | Kept::Both) {
            r.lo[row] = rows.lo[row];
        }
        if matches!(k, Kept::Upper | Kept::Both) {
            r.hi[row] = rows.hi[row];
        }
    }
    region_of_rows(&r, RegionBounds::default())
        .unwrap()
        .is_empty()
}

/// The conflict of `d` at `s` conflicts, and irreducibly: its limits alone leave no region,
/// and without any one of them there is one. Returns the rows it names.
fn assert_irreducible(step: &TreeStep, s: f64, d: &Diagnosis) -> Vec<(usize, Kept)> {
    let (point, rows) = step.rows(s, Side::Before).unwrap();
    let names = step.row_names(point.phase, rows.underactuated);
    let kept: Vec<(usize, Kept)> = d.conflict.iter().map(|c| parse_entry(&names, c)).collect();
    assert!(!kept.is_empty(), "{d:?}");
    assert!(empty_keeping(&rows, &kept), "{d:?} admits a motion");
    for i in 0..kept.len() {
        let mut without = kept.clone();
        without.remove(i);
        assert!(
            !empty_keeping(&rows, &without),
            "{d:?} without `{}` still conflicts",
            d.conflict[i]
        );
    }
    kept
}

/// The number after `key` in `text` (a closing parenthesis after it dropped).
fn number_after(text: &str, key: &str) -> f64 {
    let rest = &text[text.find(key).unwrap() + key.len()..];
    let word = rest.split_whitespace().next().unwrap();
    word.trim_end_matches(')').parse().unwrap()
}

/// Every torque remedy of `d` for `robot` at `s`: the actuator's limit raised to the stated
/// value (`* 1.01`) in the robot file admits a motion there, `* 0.99` does not. Returns how
/// many there were.
fn assert_torque_remedies(robot: &Description, gait: &str, s: f64, d: &Diagnosis) -> usize {
    let mut checked = 0;
    for remedy in d.remedies.iter().filter(|r| r.contains(" torque limit ")) {
        let actuator = remedy.split(" torque limit ").next().unwrap();
        let k = robot
            .actuators
            .iter()
            .position(|a| a.name == actuator)
            .unwrap_or_else(|| panic!("`{remedy}` names no actuator"));
        let limit = number_after(remedy, " torque limit ");
        let now = number_after(remedy, "(now ");
        assert_eq!(now, robot.actuators[k].torque_limit, "{remedy}");
        for (factor, empty) in [(1.01, false), (0.99, true)] {
            let mut raised = robot.clone();
            raised.actuators[k].torque_limit = limit * factor;
            let step = step_of(&raised, gait, None);
            assert_eq!(empty_at(&step, s), empty, "{remedy}, limit x {factor}");
        }
        checked += 1;
    }
    checked
}

/// The mu remedy of `d` for `robot` on `gait` at `s`: the gait at the stated `mu`
/// (`* 1.01`) admits a motion there, `* 0.99` does not. Returns the stated `mu`.
fn assert_mu_remedy(robot: &Description, gait: &str, mu_now: f64, s: f64, d: &Diagnosis) -> f64 {
    let remedy = d.remedies.iter().find(|r| r.starts_with("mu ")).unwrap();
    let mu = number_after(remedy, "mu ");
    assert!(mu > mu_now, "{remedy}");
    for (factor, empty) in [(1.01, false), (0.99, true)] {
        let step = step_of(robot, gait, Some(mu * factor));
        assert_eq!(empty_at(&step, s), empty, "{remedy}, mu x {factor}");
    }
    mu
}

/// RABBIT at 30 % of its torque limits cannot even start its step: the conflict is between
/// torque limits, and raising the one the remedy names admits a motion.
#[test]
fn weak_rabbit_names_the_torques_that_conflict_and_the_limit_that_admits_a_motion() {
    let robot = weaker(RABBIT, 0.3);
    let step = step_of(&robot, RABBIT_KNOTS, None);
    assert!(empty_at(&step, 0.0));
    let d = diagnose_tree(&step, 0.0, Side::Before, &RegionBounds::default()).unwrap();
    assert!(d.conflict.iter().all(|c| c.contains(" torque ")), "{d:?}");
    assert_irreducible(&step, 0.0, &d);
    assert!(
        assert_torque_remedies(&robot, RABBIT_KNOTS, 0.0, &d) >= 1,
        "{d:?}"
    );
    assert!(d.sentence().contains("cannot hold together"), "{d:?}");
}

/// Past the place where RABBIT at half its torque limits can go no further, the zero
/// dynamics of its underactuated single support is one of the conflicting conditions, as
/// one equation: without it the torque limits alone admit a motion.
#[test]
fn the_zero_dynamics_is_one_condition_of_the_conflict() {
    let robot = weaker(RABBIT, 0.5);
    let step = step_of(&robot, RABBIT_KNOTS, None);
    let s = 0.2;
    assert!(empty_at(&step, s));
    let d = diagnose_tree(&step, s, Side::Before, &RegionBounds::default()).unwrap();
    let zero_dynamics = d
        .conflict
        .iter()
        .filter(|c| c.starts_with("zero dynamics") && c.ends_with(" = 0.0"))
        .count();
    assert_eq!(zero_dynamics, 1, "{d:?}");
    let kept = assert_irreducible(&step, s, &d);
    assert!(kept.iter().any(|(_, k)| matches!(k, Kept::Both)));
    assert!(
        assert_torque_remedies(&robot, RABBIT_KNOTS, s, &d) >= 1,
        "{d:?}"
    );
}

/// Example 1's robot as a tree with `mu = 0.02` slips at once: the conflict holds a friction
/// entry of the flat foot, and the least `mu` is the one the 7-link biped's own diagnosis
/// finds on the Table I pattern that the knot gait follows.
#[test]
fn too_little_friction_names_friction_and_the_least_mu() {
    let (tree, knots) = (
        "data/robots/table2_tree.json",
        "data/gaits/example1_knots.json",
    );
    let robot = description(tree);
    let step = step_of(&robot, knots, Some(0.02));
    assert!(empty_at(&step, 0.0));
    let d = diagnose_tree(&step, 0.0, Side::Before, &RegionBounds::default()).unwrap();
    assert!(d.conflict.iter().any(|c| c.contains(" friction ")), "{d:?}");
    assert!(!d.conflict.iter().any(|c| c.contains(" torque ")), "{d:?}");
    assert_irreducible(&step, 0.0, &d);
    let mu = assert_mu_remedy(&robot, knots, 0.02, 0.0, &d);
    let robot = Robot::from_path(&root().join("data/robots/table2.json")).unwrap();
    let mut gait = Gait::from_path(&root().join("data/gaits/example1.json")).unwrap();
    gait.mu = 0.02;
    let seven = Step::new(robot, gait).unwrap();
    let d7 = stride_biped::diagnosis::diagnose(&seven, 0.0, Side::Before, &RegionBounds::default())
        .unwrap();
    let mu7 = number_after(
        d7.remedies.iter().find(|r| r.starts_with("mu ")).unwrap(),
        "mu ",
    );
    assert!((mu - mu7).abs() <= 1e-3 * mu7, "tree {mu}, 7-link {mu7}");
}

/// On RABBIT's point feet too little friction is found the same way, from the point
/// contact's friction entries.
#[test]
fn too_little_friction_on_a_point_foot_names_its_friction() {
    let robot = description(RABBIT);
    let s = 0.2;
    let step = step_of(&robot, RABBIT_KNOTS, Some(0.01));
    assert!(empty_at(&step, s));
    let d = diagnose_tree(&step, s, Side::Before, &RegionBounds::default()).unwrap();
    assert!(
        d.conflict
            .iter()
            .any(|c| c.starts_with("stance_foot friction")),
        "{d:?}"
    );
    assert_irreducible(&step, s, &d);
    assert_mu_remedy(&robot, RABBIT_KNOTS, 0.01, s, &d);
}

#[test]
fn an_admissible_sample_has_no_diagnosis() {
    let step = step_of(&description(RABBIT), RABBIT_KNOTS, None);
    assert!(!empty_at(&step, 0.3));
    assert!(diagnose_tree(&step, 0.3, Side::Before, &RegionBounds::default()).is_none());
}
