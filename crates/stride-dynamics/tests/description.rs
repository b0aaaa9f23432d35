//! Reading and validating robot tree files (`stride_dynamics::Description`): every rejection
//! names the offending field, and the 7-link files read into the same model.

// Test helpers panic on failure by design.
#![allow(clippy::unwrap_used)]

mod common;

use common::data_path;
use stride_dynamics::{Description, ModelError};

fn tree_text() -> String {
    std::fs::read_to_string(data_path("table2_tree.json")).unwrap()
}

/// The Table II tree's text with one edit, which must apply.
fn edited(from: &str, to: &str) -> String {
    let text = tree_text();
    assert!(text.contains(from), "`{from}` not in table2_tree.json");
    text.replacen(from, to, 1)
}

fn parse(text: &str) -> Result<Description, ModelError> {
    Description::from_json_str(text, "test.json")
}

/// The error message, which must mention every `needle`.
fn assert_rejected(text: &str, needles: &[&str]) {
    let err = parse(text).expect_err("input must be rejected");
    let msg = err.to_string();
    for n in needles {
        assert!(msg.contains(n), "`{msg}` does not mention `{n}`");
    }
}

#[test]
fn every_tree_file_reads_and_validates() {
    for name in ["table2_tree.json", "table3_tree.json", "rabbit.json"] {
        let d = Description::from_path(std::path::Path::new(&data_path(name))).unwrap();
        d.validate().unwrap();
        assert_eq!(d.links.iter().filter(|l| l.parent.is_none()).count(), 1);
    }
    // The untouched text parses.
    parse(&tree_text()).unwrap();
}

#[test]
fn the_seven_link_files_read_through_the_same_loader() {
    for name in ["table2.json", "table3.json", "table2_sole_com.json"] {
        let d = Description::from_path(std::path::Path::new(&data_path(name))).unwrap();
        assert_eq!(d.links.len(), 7);
        assert_eq!(d.actuators.len(), 6);
        assert_eq!(d.contacts.len(), 4);
    }
    // Their errors are those of the 7-link format, naming its fields.
    let text = std::fs::read_to_string(data_path("table2.json")).unwrap();
    let bad = text.replacen("\"mass\": 5.7", "\"mass\": -5.7", 1);
    let err = Description::from_json_any(&bad, "old.json").unwrap_err();
    assert!(err.to_string().contains("links.shin.mass"), "{err}");
}

#[test]
fn malformed_json_names_the_field() {
    assert_rejected(
        &edited("\"inertia\": 0.01}", "\"inertia\": 0.01, \"colour\": 1}"),
        &["links[0]", "colour"],
    );
    assert_rejected(
        &edited("\"mass\": 3.3", "\"mass\": \"heavy\""),
        &["links[0].mass"],
    );
    assert_rejected(&edited("\"mass\": 3.3", "\"mass\": NaN"), &["NaN"]);
    assert_rejected(
        &edited("\"sense\": \"parent\"", "\"sense\": \"sideways\""),
        &["actuators[0].sense", "sideways"],
    );
    assert_rejected(&edited("\"gravity\": 9.81,", ""), &["gravity"]);
    assert_rejected(
        &edited(
            "{\"name\": \"stance_heel\", \"link\": \"stance_foot\", \"position\": [-0.1, -0.1]}",
            "[\"stance_heel\", \"stance_foot\", [-0.1, -0.1]]",
        ),
        &["contacts[0]", "named keys"],
    );
}

#[test]
fn the_tree_must_have_one_base_and_no_cycle() {
    assert_rejected(
        &edited("\"parent\": \"stance_shin\", \"joint\": [0, -0.3], ", ""),
        &[
            "links[3].parent",
            "only one link may be the base",
            "stance_foot",
        ],
    );
    assert_rejected(
        &edited(
            "{\"name\": \"trunk\", ",
            "{\"name\": \"trunk\", \"parent\": \"swing_thigh\", \"joint\": [0, 0], ",
        ),
        &["no base"],
    );
    assert_rejected(
        &edited("\"parent\": \"trunk\"", "\"parent\": \"stance_foot\""),
        &["links[0].parent", "cycle"],
    );
    assert_rejected(
        &edited(
            "\"parent\": \"stance_shin\"",
            "\"parent\": \"stance_shinn\"",
        ),
        &["links[0].parent", "no link is named `stance_shinn`"],
    );
    assert_rejected(
        &edited("\"parent\": \"stance_shin\"", "\"parent\": \"stance_foot\""),
        &["links[0].parent", "its own parent"],
    );
    assert_rejected(
        &edited(
            "\"parent\": \"stance_shin\", \"joint\": [0, -0.3], ",
            "\"parent\": \"stance_shin\", ",
        ),
        &["links[0].joint", "missing"],
    );
    assert_rejected(
        &edited(
            "{\"name\": \"trunk\", ",
            "{\"name\": \"trunk\", \"joint\": [0, 0], ",
        ),
        &["links[3].joint", "the base `trunk`"],
    );
    assert_rejected(
        &edited("\"name\": \"stance_shin\", ", "\"name\": \"stance_foot\", "),
        &["links[1].name", "already the name of links[0]"],
    );
    assert_rejected(
        &edited("{\"name\": \"stance_foot\", ", "{\"name\": \" \", "),
        &["links[0].name", "empty"],
    );
}

#[test]
fn physical_values_are_checked() {
    assert_rejected(
        &edited("\"mass\": 3.3", "\"mass\": -3.3"),
        &["links[0].mass", "positive"],
    );
    assert_rejected(
        &edited("\"inertia\": 0.01}", "\"inertia\": 0}"),
        &["links[0].inertia", "positive"],
    );
    assert_rejected(
        &edited("\"length\": 0.23", "\"length\": 0"),
        &["links[0].length"],
    );
    assert_rejected(
        &edited("\"com\": [0, 0]", "\"com\": [0, 1e5]"),
        &["links[0].com[1]", "between -100 and 100 m"],
    );
    assert_rejected(
        &edited("\"joint\": [0, -0.3]", "\"joint\": [-1e300, -0.3]"),
        &["links[0].joint[0]"],
    );
    assert_rejected(
        &edited("\"gravity\": 9.81", "\"gravity\": 0"),
        &["gravity", "positive"],
    );
    assert_rejected(
        &edited("\"torque_limit\": 70", "\"torque_limit\": 0"),
        &["actuators[0].torque_limit", "positive"],
    );
    assert_rejected(
        &edited("\"position\": [-0.1, -0.1]", "\"position\": [-0.1, 1e9]"),
        &["contacts[0].position[1]"],
    );
}

#[test]
fn actuators_and_contacts_must_refer_to_links() {
    assert_rejected(
        &edited(
            "\"link\": \"stance_foot\", \"torque_limit\"",
            "\"link\": \"trunk\", \"torque_limit\"",
        ),
        &["actuators[0].link", "`trunk` is the base"],
    );
    assert_rejected(
        &edited(
            "\"link\": \"stance_shin\", \"torque_limit\"",
            "\"link\": \"stance_foot\", \"torque_limit\"",
        ),
        &["actuators[1].link", "already driven by actuators[0]"],
    );
    assert_rejected(
        &edited(
            "\"link\": \"stance_foot\", \"torque_limit\"",
            "\"link\": \"foot\", \"torque_limit\"",
        ),
        &["actuators[0].link", "no link is named `foot`"],
    );
    assert_rejected(
        &edited("\"name\": \"stance_knee\"", "\"name\": \"stance_ankle\""),
        &["actuators[1].name", "already"],
    );
    assert_rejected(
        &edited(
            "\"link\": \"stance_foot\", \"position\"",
            "\"link\": \"heel\", \"position\"",
        ),
        &["contacts[0].link", "no link is named `heel`"],
    );
    assert_rejected(
        &edited("\"name\": \"stance_toe\"", "\"name\": \"stance_heel\""),
        &["contacts[1].name", "already"],
    );
}

#[test]
fn a_description_needs_a_link() {
    let text = r#"{"name": "none", "gravity": 9.81, "links": [], "actuators": [], "contacts": []}"#;
    assert_rejected(text, &["links", "at least one link"]);
}
