//! Reading gait files: every key required, overrides and every kind of bad input, each error naming
//! the field or the reason.
#![allow(clippy::unwrap_used)] // tests may unwrap (common rules)

mod common;

use common::data;
use stride_dynamics::Robot;
use stride_gait::{Gait, GaitError, Leg, Pattern, WalkingPattern};

fn parse(text: &str) -> Result<Gait, GaitError> {
    Gait::from_json_str(text, "test.json")
}

fn table2() -> Robot {
    Robot::from_path(&data("robots/table2.json")).unwrap()
}

fn invalid_field(result: Result<Gait, GaitError>) -> String {
    match result {
        Err(GaitError::Invalid { field, .. }) => field,
        other => panic!("expected an invalid field, got {other:?}"),
    }
}

#[test]
fn data_files_hold_the_papers_examples() {
    let g1 = Gait::from_path(&data("gaits/example1.json")).unwrap();
    assert_eq!((g1.step_length, g1.s_c, g1.mu), (0.45, 0.8, 0.2));
    assert_eq!(g1.pattern, Pattern::default());
    let g2 = Gait::from_path(&data("gaits/example2.json")).unwrap();
    assert_eq!((g2.step_length, g2.s_c), (0.6, 0.8));
    assert!((g2.mu - 2.0 / 3.0).abs() < 1e-15);
    assert_eq!(g2.pattern, Pattern::default());
}

/// Every key of the walking pattern is required: a missing one is an error that names it
/// (no silent default), and `Pattern::default` holds Table I.
#[test]
fn a_missing_pattern_or_pattern_key_is_named() {
    let err = parse(r#"{"step_length": 0.4, "s_c": 0.7, "mu": 0.5}"#).unwrap_err();
    assert!(err.to_string().contains("missing field `pattern`"), "{err}");
    let partial = r#"{"step_length": 0.4, "s_c": 0.7, "mu": 0.5, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06}}"#;
    let err = parse(partial).unwrap_err();
    assert!(err.to_string().contains("missing field `hip_bob`"), "{err}");
    assert_eq!(
        Pattern::default(),
        Pattern {
            x_s: -0.545,
            x_e: 0.455,
            theta: 0.28,
            apex_x: -0.37,
            apex_height: 0.2,
            hip_margin: 0.06,
            hip_bob: 0.02,
        }
    );
}

#[test]
fn step_length_override_is_validated() {
    let g = parse(r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#).unwrap();
    assert_eq!(g.with_step_length(0.5).unwrap().step_length, 0.5);
    assert_eq!(invalid_field(g.with_step_length(-0.1)), "step_length");
    assert_eq!(
        invalid_field(g.with_step_length(f64::INFINITY)),
        "step_length"
    );
}

#[test]
fn malformed_json_is_a_parse_error() {
    let e = parse(r#"{"step_length": 0.45, "s_c": 0.8,"#).unwrap_err();
    assert!(matches!(e, GaitError::Parse { .. }), "{e:?}");
    assert!(e.to_string().starts_with("test.json:"), "{e}");
}

#[test]
fn unknown_keys_are_errors() {
    let e = parse(r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "speed": 1, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `speed`"), "{e}");
    let e = parse(r#"{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {"thetas": 1}}"#)
        .unwrap_err();
    assert!(e.to_string().contains("unknown field `thetas`"), "{e}");
}

#[test]
fn missing_required_keys_are_named() {
    for (text, key) in [
        (r#"{"s_c": 0.8, "mu": 0.2}"#, "step_length"),
        (
            r#"{"step_length": 0.45, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "s_c",
        ),
        (
            r#"{"step_length": 0.45, "s_c": 0.8, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#,
            "mu",
        ),
    ] {
        let e = parse(text).unwrap_err();
        assert!(
            e.to_string().contains(&format!("missing field `{key}`")),
            "{e}"
        );
    }
}

#[test]
fn out_of_range_values_name_their_field() {
    let gait = |s_c: f64, mu: f64| {
        format!(
            r#"{{"step_length": 0.45, "s_c": {s_c}, "mu": {mu}, "pattern": {{"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}}}"#
        )
    };
    for s_c in [0.0, 1.0, 1.2, -0.3] {
        assert_eq!(invalid_field(parse(&gait(s_c, 0.2))), "s_c");
    }
    for mu in [0.0, -0.2] {
        assert_eq!(invalid_field(parse(&gait(0.8, mu))), "mu");
    }
    assert_eq!(
        invalid_field(parse(
            r#"{"step_length": 0, "s_c": 0.8, "mu": 0.2, "pattern": {"x_s": -0.545, "x_e": 0.455, "theta": 0.28, "apex_x": -0.37, "apex_height": 0.2, "hip_margin": 0.06, "hip_bob": 0.02}}"#
        )),
        "step_length"
    );
    let with_pattern = |entry: &str| {
        let key = entry.split(':').next().unwrap_or_default().trim();
        let mut fields: Vec<String> = [
            ("x_s", -0.545),
            ("x_e", 0.455),
            ("theta", 0.28),
            ("apex_x", -0.37),
            ("apex_height", 0.2),
            ("hip_margin", 0.06),
            ("hip_bob", 0.02),
        ]
        .iter()
        .filter(|(k, _)| format!("\"{k}\"") != key)
        .map(|(k, v)| format!("\"{k}\": {v}"))
        .collect();
        fields.push(entry.to_string());
        format!(
            r#"{{"step_length": 0.45, "s_c": 0.8, "mu": 0.2, "pattern": {{{}}}}}"#,
            fields.join(", ")
        )
    };
    for (entry, field) in [
        (r#""hip_bob": -0.01"#, "pattern.hip_bob"),
        (r#""hip_margin": -0.01"#, "pattern.hip_margin"),
        (r#""apex_height": 0"#, "pattern.apex_height"),
        (r#""x_e": 0.5"#, "pattern.x_e"),
    ] {
        assert_eq!(invalid_field(parse(&with_pattern(entry))), field, "{entry}");
    }
    let e = parse(&with_pattern(r#""x_e": 0.5"#)).unwrap_err();
    assert!(e.to_string().contains("1 + x_s"), "{e}");
}

#[test]
fn apex_outside_the_swing_is_rejected() {
    let gait = Gait {
        pattern: Pattern {
            apex_x: -1.2,
            ..Pattern::default()
        },
        ..Gait::from_path(&data("gaits/example1.json")).unwrap()
    };
    match WalkingPattern::new(&table2(), &gait) {
        Err(GaitError::Invalid { field, .. }) => assert_eq!(field, "pattern.apex_x"),
        other => panic!("expected an invalid apex, got {other:?}"),
    }
}

#[test]
fn too_long_steps_are_out_of_reach() {
    let robot = table2();
    let base = Gait::from_path(&data("gaits/example1.json")).unwrap();
    // 1.3 m > 2 (l_sh + l_th) = 1.2 m: H_max's square root is undefined.
    let e = WalkingPattern::new(&robot, &base.with_step_length(1.3).unwrap()).unwrap_err();
    assert!(e.is_out_of_reach(), "{e:?}");
    assert!(matches!(e, GaitError::StepTooLong { .. }), "{e:?}");
    assert!(e.to_string().contains("out of reach"), "{e}");
    // 0.9 m: H_max exists, but the swing leg cannot reach the ankle path late in SSP.
    let e = WalkingPattern::new(&robot, &base.with_step_length(0.9).unwrap()).unwrap_err();
    println!("{e}");
    match e {
        GaitError::OutOfReach {
            s,
            leg,
            distance,
            reach,
        } => {
            assert!(distance > reach && reach < 0.6, "{distance} {reach}");
            assert!((0.0..=1.0).contains(&s));
            assert!(matches!(leg, Leg::Stance | Leg::Swing));
        }
        other => panic!("expected OutOfReach, got {other:?}"),
    }
    // A straight-leg hip height (no margin) cannot be realised either.
    let stretched = Gait {
        pattern: Pattern {
            hip_margin: 0.0,
            hip_bob: 0.0,
            ..Pattern::default()
        },
        ..base
    };
    let e = WalkingPattern::new(&robot, &stretched).unwrap_err();
    assert!(matches!(e, GaitError::OutOfReach { .. }), "{e:?}");
}

#[test]
fn the_papers_step_lengths_are_reachable() {
    let robot = table2();
    let base = Gait::from_path(&data("gaits/example1.json")).unwrap();
    for i in 0..=10 {
        let step = 0.30 + 0.025 * i as f64;
        let pattern = WalkingPattern::new(&robot, &base.with_step_length(step).unwrap());
        assert!(pattern.is_ok(), "D_s = {step}: {pattern:?}");
    }
}
