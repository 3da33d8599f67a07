//! Every validation error of the scenario format is produced by some input, names the field, and says how to fix it.

use containment::sim::presets;
use containment::sim::scenario::{EdgeSpec, MatrixSpec, ModelSpec, Scenario};
use containment::sim::validate::{Report, validate};

fn expect_error(s: &Scenario, field_part: &str, message_part: &str) -> Report {
    let r = validate(s);
    assert!(
        r.errors.iter().any(|e| e.field.contains(field_part)
            && e.message.contains(message_part)
            && !e.fix.is_empty()),
        "expected an error at {field_part:?} mentioning {message_part:?}, got:\n{r}"
    );
    r
}

fn demo() -> Scenario {
    presets::demo_2d()
}

/// Edges naming an unknown node are rejected, listing the known names.
#[test]
fn unknown_node_is_an_error() {
    let mut s = demo();
    s.edges.push(EdgeSpec::new("F1", "F9"));
    let r = expect_error(&s, "edges[6].to", "\"F9\" is not a leader or follower");
    assert!(r.errors[0].fix.contains("F4"));
}

/// A self loop is rejected.
#[test]
fn self_loop_is_an_error() {
    let mut s = demo();
    s.edges.push(EdgeSpec::new("F2", "F2"));
    expect_error(&s, "edges[6]", "self loop");
}

/// Non-positive and non-finite weights are rejected.
#[test]
fn bad_weights_are_errors() {
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut s = demo();
        s.edges[0].weight = w;
        expect_error(&s, "edges[0].weight", "positive and finite");
    }
}

/// The same edge twice with different weights is an error; with the same weight a warning.
#[test]
fn duplicate_edges() {
    let mut s = demo();
    s.edges.push(EdgeSpec {
        from: "F2".into(),
        to: "F1".into(),
        weight: 3.0,
    });
    expect_error(&s, "edges[6]", "different weight");
    let mut s = demo();
    s.edges.push(EdgeSpec::new("F2", "F1"));
    let r = validate(&s);
    assert!(r.is_valid() && r.warnings.iter().any(|w| w.message.contains("repeats")));
}

/// A leader–leader edge is rejected (leaders only transmit).
#[test]
fn leader_to_leader_edge_is_an_error() {
    let mut s = demo();
    s.edges.push(EdgeSpec::new("L1", "L2"));
    expect_error(&s, "edges[6]", "two leaders");
}

/// Dimension mismatches in q0, qd0, leader motion, gains and model kind are rejected.
#[test]
fn dimension_mismatches_are_errors() {
    let mut s = demo();
    s.followers[1].q0 = vec![1.0, 2.0, 3.0];
    expect_error(&s, "followers[1].q0", "has 3 entries");
    let mut s = demo();
    s.followers[0].qd0 = Some(vec![1.0]);
    expect_error(&s, "followers[0].qd0", "has 1 entries");
    let mut s = demo();
    s.controller.gains.k_s = MatrixSpec::Diagonal(vec![1.0, 2.0, 3.0]);
    expect_error(&s, "controller.gains.k_s", "shape");
    let mut s = demo();
    s.followers[2].model = ModelSpec::Auv {
        params: Default::default(),
    };
    expect_error(&s, "followers[2].model.kind", "6 degrees of freedom");
    let mut s = presets::paper();
    s.followers[0].model = ModelSpec::TwoLinkArm {
        params: Default::default(),
    };
    expect_error(&s, "followers[0].model.kind", "2 joints");
    let mut s = demo();
    s.dim = 7;
    expect_error(&s, "dim", "1 to 6");
}

/// Non-finite or non-positive-definite gains and α ≤ 0 are rejected.
#[test]
fn bad_gains_are_errors() {
    let mut s = demo();
    s.controller.gains.k_s = MatrixSpec::Full(vec![vec![1.0, 5.0], vec![5.0, 1.0]]);
    expect_error(&s, "controller.gains.k_s", "not positive definite");
    let mut s = demo();
    s.controller.gains.k_s = MatrixSpec::Scalar(f64::NAN);
    expect_error(&s, "controller.gains.k_s", "non-finite");
    let mut s = demo();
    s.controller.gains.chi = MatrixSpec::Diagonal(vec![1.0, -1.0]);
    expect_error(&s, "controller.gains.chi", "not positive");
    let mut s = demo();
    s.controller.gains.chi = MatrixSpec::Full(vec![vec![1.0, 0.5], vec![0.5, 1.0]]);
    expect_error(&s, "controller.gains.chi", "diagonal");
    for a in [0.0, -0.5, f64::NAN] {
        let mut s = demo();
        s.controller.gains.alpha1 = a;
        expect_error(&s, "controller.gains.alpha1", "must be positive");
        let mut s = demo();
        s.followers[3].gains.alpha2 = Some(a);
        expect_error(&s, "followers[3].gains.alpha2", "must be positive");
    }
}

/// dt ≤ 0, non-finite dt and dt > t_end are rejected.
#[test]
fn bad_integration_settings_are_errors() {
    for dt in [0.0, -0.001, f64::NAN] {
        let mut s = demo();
        s.integration.dt_secs = dt;
        expect_error(&s, "integration.dt_secs", "positive");
    }
    let mut s = demo();
    s.integration.dt_secs = 100.0;
    expect_error(&s, "integration.dt_secs", "longer than t_end_secs");
    let mut s = demo();
    s.integration.t_end_secs = -1.0;
    expect_error(&s, "integration.t_end_secs", "positive");
}

/// A follower no leader reaches breaks Assumption 5: the error lists the unreachable followers.
#[test]
fn unreachable_followers_are_listed() {
    let mut s = demo();
    // demo-2d: path F1–F2–F3–F4 with L1→F1, L2→F3, L3→F4. Cut F2 loose.
    s.edges.retain(|e| e.from != "F2" && e.to != "F2");
    s.edges.retain(|e| !(e.to == "F3" && e.from == "L2"));
    let r = validate(&s);
    let e = r
        .errors
        .iter()
        .find(|e| e.message.contains("Assumption 5"))
        .expect("Assumption 5 error");
    assert!(e.message.contains("F2"), "{e}");
    assert!(!e.message.contains("F1"), "{e}");
}

/// A disconnected follower graph whose parts each reach a leader is accepted with a warning.
#[test]
fn disconnected_but_reachable_is_a_warning() {
    let mut s = demo();
    s.edges.retain(|e| !(e.from == "F2" && e.to == "F3"));
    let r = validate(&s);
    assert!(r.is_valid(), "{r}");
    assert!(
        r.warnings
            .iter()
            .any(|w| w.message.contains("disconnected")),
        "{r}"
    );
}

/// Non-finite initial conditions and bad model parameters are rejected, naming the parameter.
#[test]
fn bad_initial_conditions_and_parameters_are_errors() {
    let mut s = demo();
    s.followers[0].q0[1] = f64::INFINITY;
    expect_error(&s, "followers[0].q0", "non-finite");
    let mut s = demo();
    s.followers[1].model = ModelSpec::DoubleIntegrator { mass: 0.0 };
    expect_error(&s, "followers[1].model.mass", "positive");
    let mut s = presets::paper();
    if let ModelSpec::Auv { params } = &mut s.followers[0].model {
        params.mass = -3.0;
    }
    expect_error(&s, "followers[0].model.params.mass", "positive");
    let mut s = presets::paper();
    s.followers[0].q0[4] = 86f64.to_radians();
    expect_error(&s, "followers[0].q0[4]", "pitch");
}

/// Malformed TOML and JSON give parse errors that name the place; unknown fields are rejected.
#[test]
fn malformed_files_are_parse_errors() {
    let e = Scenario::parse("name = \"x\"\ndim = ")
        .unwrap_err()
        .to_string();
    assert!(e.contains("TOML"), "{e}");
    let e = Scenario::parse("{\"name\": 3}").unwrap_err().to_string();
    assert!(e.contains("JSON"), "{e}");
    let mut text = presets::demo_2d().to_toml();
    text = text.replacen("dim = 2", "dim = 2\ncolour = \"red\"", 1);
    let e = Scenario::parse(&text).unwrap_err().to_string();
    assert!(e.contains("colour"), "{e}");
}

/// Empty leader or follower lists and duplicate names are rejected.
#[test]
fn missing_or_duplicate_nodes_are_errors() {
    let mut s = demo();
    s.leaders.clear();
    s.edges.retain(|e| !e.from.starts_with('L'));
    expect_error(&s, "leaders", "no leaders");
    let mut s = demo();
    s.followers[1].name = "F1".into();
    expect_error(&s, "followers[1].name", "used by another node");
}

/// Every preset is valid, and its TOML and JSON exports parse back to the same scenario.
#[test]
fn presets_are_valid_and_round_trip() {
    for p in presets::PRESETS {
        let s = (p.build)();
        let r = validate(&s);
        assert!(r.is_valid(), "{}: {r}", p.name);
        assert_eq!(
            Scenario::parse(&s.to_toml()).unwrap(),
            s,
            "{} TOML round trip",
            p.name
        );
        assert_eq!(
            Scenario::parse(&s.to_json()).unwrap(),
            s,
            "{} JSON round trip",
            p.name
        );
    }
}

/// The files in assets/scenarios are exactly the presets (re-mint with `containment export NAME > assets/scenarios/NAME.toml`).
#[test]
fn preset_files_match_the_registry() {
    for p in presets::PRESETS {
        let path = format!(
            "{}/assets/scenarios/{}.toml",
            env!("CARGO_MANIFEST_DIR"),
            p.name
        );
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert_eq!(
            Scenario::parse(&text).unwrap(),
            (p.build)(),
            "{path} differs from the preset"
        );
    }
}
