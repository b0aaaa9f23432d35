//! Reading and validating robot files: every rejection names the offending field.

// Test helpers panic on failure by design.
#![allow(clippy::unwrap_used)]

mod common;

use common::{data_path, robot, ROBOTS};
use stride_dynamics::{FootCom, ModelError, Robot};

fn table2_text() -> String {
    std::fs::read_to_string(data_path("table2.json")).unwrap()
}

/// Table II's text with one edit, which must apply.
fn edited(from: &str, to: &str) -> String {
    let text = table2_text();
    assert!(text.contains(from), "`{from}` not in table2.json");
    text.replacen(from, to, 1)
}

fn parse(text: &str) -> Result<Robot, ModelError> {
    Robot::from_json_str(text, "test.json")
}

/// The error message, which must mention every `needle`.
fn assert_error_mentions(result: Result<Robot, ModelError>, needles: &[&str]) {
    let err = result.expect_err("input must be rejected");
    let msg = err.to_string();
    for n in needles {
        assert!(msg.contains(n), "error `{msg}` does not mention `{n}`");
    }
}

#[test]
fn the_data_files_load_with_their_values() {
    for name in ROBOTS {
        robot(name).validate().unwrap();
    }
    let r = robot("table2.json");
    assert_eq!(r.total_mass(), 68.0);
    assert_eq!(r.links.foot.com.offsets(), (0.0, 0.0));
    assert_eq!(
        robot("table2_sole_com.json").links.foot.com.offsets(),
        (0.0, 0.1)
    );
    let r3 = robot("table3.json");
    assert_eq!(r3.links.foot.com, FootCom::Offset([0.0, 0.05]));
    assert_eq!(
        r3.torque_limits.as_array(),
        [130.0, 170.0, 150.0, 150.0, 170.0, 130.0]
    );
}

#[test]
fn malformed_json_is_a_parse_error_with_its_position() {
    let text = edited("\"mass\": 5.7,", "\"mass\": 5.7,,");
    let err = parse(&text).unwrap_err();
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
    assert!(err.to_string().contains("test.json") && err.to_string().contains("line"));
}

#[test]
fn a_missing_field_is_named() {
    let text = edited("\"inertia\": 0.02, ", "");
    assert_error_mentions(parse(&text), &["missing field", "inertia"]);
    let text = edited("\"gravity\": 9.81,", "");
    assert_error_mentions(parse(&text), &["missing field", "gravity"]);
}

#[test]
fn an_unknown_field_is_named() {
    let text = edited("\"heel\": 0.1,", "\"heel\": 0.1, \"ball\": 0.05,");
    assert_error_mentions(parse(&text), &["unknown field", "ball"]);
    let text = edited(
        "\"gravity\": 9.81,",
        "\"gravity\": 9.81, \"units\": \"SI\",",
    );
    assert_error_mentions(parse(&text), &["unknown field", "units"]);
}

#[test]
fn a_malformed_foot_com_says_what_it_must_be() {
    for bad in [
        "\"com\": \"ankle\"",
        "\"com\": [0.1]",
        "\"com\": [0, 0.1, 0.2]",
    ] {
        let text = edited("\"com\": 0 }", &format!("{bad} }}"));
        assert_error_mentions(parse(&text), &["foot's centre of mass `com`"]);
    }
}

#[test]
fn negative_mass_is_rejected_by_name() {
    let text = edited("\"mass\": 5.7", "\"mass\": -5.7");
    assert_error_mentions(parse(&text), &["links.shin.mass", "positive"]);
}

#[test]
fn zero_length_is_rejected_by_name() {
    let text = edited("\"length\": 0.5", "\"length\": 0");
    assert_error_mentions(parse(&text), &["links.trunk.length"]);
    let text = edited("\"height\": 0.1", "\"height\": 0.0");
    assert_error_mentions(parse(&text), &["foot_geometry.height"]);
}

/// A change to a valid robot.
type Mutation = Box<dyn Fn(&mut Robot)>;

#[test]
fn non_finite_values_are_rejected_by_name() {
    let base = robot("table2.json");
    let cases: Vec<(&str, Mutation)> = vec![
        (
            "links.thigh.inertia",
            Box::new(|r| r.links.thigh.inertia = f64::NAN),
        ),
        (
            "links.trunk.com",
            Box::new(|r| r.links.trunk.com = f64::NAN),
        ),
        (
            "links.foot.com",
            Box::new(|r| r.links.foot.com = FootCom::Offset([0.0, f64::NAN])),
        ),
        (
            "links.foot.mass",
            Box::new(|r| r.links.foot.mass = f64::INFINITY),
        ),
        ("gravity", Box::new(|r| r.gravity = f64::NAN)),
        (
            "foot_geometry.toe",
            Box::new(|r| r.foot_geometry.toe = f64::NAN),
        ),
        (
            "torque_limits.knee",
            Box::new(|r| r.torque_limits.knee = f64::NAN),
        ),
    ];
    for (field, set) in cases {
        let mut r = base.clone();
        set(&mut r);
        match r.validate() {
            Err(ModelError::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected an Invalid error, got {other:?}"),
        }
    }
}

#[test]
fn a_missing_file_is_an_io_error_naming_the_file() {
    let err = Robot::from_path(std::path::Path::new("/nonexistent/robot.json")).unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/robot.json"));
}
