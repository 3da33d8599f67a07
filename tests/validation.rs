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
        weight: 3.0,
        ..EdgeSpec::new("F2", "F1")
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
    s.controller.paper_gains_mut().unwrap().k_s = MatrixSpec::Diagonal(vec![1.0, 2.0, 3.0]);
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
    s.controller.paper_gains_mut().unwrap().k_s =
        MatrixSpec::Full(vec![vec![1.0, 5.0], vec![5.0, 1.0]]);
    expect_error(&s, "controller.gains.k_s", "not positive definite");
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().k_s = MatrixSpec::Scalar(f64::NAN);
    expect_error(&s, "controller.gains.k_s", "non-finite");
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().chi = MatrixSpec::Diagonal(vec![1.0, -1.0]);
    expect_error(&s, "controller.gains.chi", "not positive");
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().chi =
        MatrixSpec::Full(vec![vec![1.0, 0.5], vec![0.5, 1.0]]);
    expect_error(&s, "controller.gains.chi", "diagonal");
    for a in [0.0, -0.5, f64::NAN] {
        let mut s = demo();
        s.controller.paper_gains_mut().unwrap().alpha1 = a;
        expect_error(&s, "controller.gains.alpha1", "must be positive");
        let mut s = demo();
        s.followers[3].gains.set("alpha2", a);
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

// Regressions found by the fuzzer (tests/fuzz.rs; the inputs are in fuzz/corpus/edge-*.toml).
// Before the magnitude limits, each of these passed validation and the run or the check report
// produced ±inf or NaN in τ, e1, the force norm, L_B's eigenvalues or λ_min(k_s).

/// Finite but huge numbers (|x| > 1e12) are rejected, naming the field, before they overflow.
#[test]
fn huge_finite_numbers_are_errors_not_overflows() {
    use containment::sim::scenario::MotionSpec;
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().alpha1 = 1e308; // τ(0) was −inf
    expect_error(&s, "controller.gains.alpha1", "between");
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().k_s = MatrixSpec::Scalar(1e308); // λ_min(k_s) was inf in check
    expect_error(&s, "controller.gains.k_s", "beyond");
    let mut s = demo();
    // Positive definite in exact arithmetic (skew part ±1e300) but τ overflowed at t = 0.
    s.controller.paper_gains_mut().unwrap().k_s =
        MatrixSpec::Full(vec![vec![1.0, 1e300], vec![-1e300, 1.0]]);
    expect_error(&s, "controller.gains.k_s", "beyond");
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().chi = MatrixSpec::Scalar(1e308);
    expect_error(&s, "controller.gains.chi", "outside");
    let mut s = demo();
    s.followers[0].q0 = vec![1e308, -1e308]; // e1 was inf
    expect_error(&s, "followers[0].q0[0]", "beyond");
    let mut s = demo();
    s.followers[0].qd0 = Some(vec![0.0, 1e13]);
    expect_error(&s, "followers[0].qd0[1]", "beyond");
    let mut s = demo();
    if let MotionSpec::Sinusoids { terms, .. } = &mut s.leaders[0].motion {
        terms[0].amplitude = 1e308; // the force norm was inf
    }
    expect_error(&s, "leaders[0].motion.terms[0].amplitude", "beyond");
    let mut s = demo();
    s.followers[1].model = ModelSpec::DoubleIntegrator { mass: 1e308 };
    expect_error(&s, "followers[1].model.mass", "between");
    let mut s = presets::paper();
    if let ModelSpec::Auv { params } = &mut s.followers[0].model {
        params.mass = 1e300;
    }
    expect_error(&s, "followers[0].model.params.mass", "magnitude");
}

/// Edge weights of 1e308 are rejected: L_B's row sums overflowed and its eigenvalues were inf/NaN.
#[test]
fn huge_edge_weights_are_errors() {
    let mut s = demo();
    s.edges[0].weight = 1e308;
    expect_error(&s, "edges[0].weight", "between");
    let mut s = demo();
    s.edges.iter_mut().for_each(|e| e.weight = 1e308);
    expect_error(&s, "edges[3].weight", "between");
}

/// Tiny positive gains and weights (1e-308) are rejected: λ_min(k_s) underflowed to 0 although
/// validation had called k_s positive definite.
#[test]
fn tiny_gains_and_weights_are_errors() {
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().k_s = MatrixSpec::Scalar(1e-308);
    expect_error(&s, "controller.gains.k_s", "nearly singular");
    let mut s = demo();
    s.controller.paper_gains_mut().unwrap().alpha2 = 1e-308;
    expect_error(&s, "controller.gains.alpha2", "between");
    let mut s = demo();
    s.edges[0].weight = 1e-308;
    expect_error(&s, "edges[0].weight", "between");
}

/// Every accepted scenario has finite check-report numbers: λ(L_B) > 0, finite W, λ_min(k_s) > 0,
/// including at the edges of the accepted ranges.
#[test]
fn accepted_extremes_give_a_finite_check_report() {
    use containment::sim::check::check;
    use containment::sim::validate::{MAX_MAGNITUDE, MIN_POSITIVE};
    for (w, ks) in [
        (MAX_MAGNITUDE, MAX_MAGNITUDE),
        (MIN_POSITIVE, MIN_POSITIVE),
        (1.0, MAX_MAGNITUDE),
    ] {
        let mut s = demo();
        s.edges.iter_mut().for_each(|e| e.weight = w);
        s.controller.paper_gains_mut().unwrap().k_s = MatrixSpec::Scalar(ks);
        let r = check(&s);
        assert!(r.valid, "{:?}", r.errors);
        assert!(r.lb_eigenvalues.iter().all(|v| v.is_finite() && *v > 0.0));
        assert!(
            r.equilibrium_weights
                .iter()
                .flatten()
                .all(|v| v.is_finite())
        );
        assert!(
            r.gain_conditions
                .iter()
                .flat_map(|g| &g.guarantee.conditions)
                .filter(|c| c.name == "k_s positive definite")
                .all(|c| c.value.is_some_and(|v| v.is_finite() && v > 0.0) && c.holds == Some(true))
        );
    }
}

/// A run with a billion steps is accepted with a warning that says how long it is; 1e15 steps is an error.
#[test]
fn very_long_runs_warn_and_absurd_ones_are_errors() {
    let mut s = demo();
    s.integration.t_end_secs = 1000.0;
    s.integration.dt_secs = 1e-6;
    let r = validate(&s);
    assert!(r.is_valid(), "{r}");
    assert!(
        r.warnings
            .iter()
            .any(|w| w.field == "integration.dt_secs" && w.message.contains("1.0e9 steps")),
        "{r}"
    );
    s.integration.dt_secs = 1e-12;
    expect_error(&s, "integration.dt_secs", "more than 10^10");
}

/// A run that diverges (dt = 0.5 on paper-double) stops with an error and every sample it
/// recorded before stopping is finite, so the partial trajectory.csv holds no NaN or inf.
#[test]
fn a_diverging_run_records_only_finite_samples() {
    use containment::sim::Run;
    let mut s = presets::get("paper-double").expect("preset");
    s.integration.dt_secs = 0.5;
    let mut run = Run::new(&s, 1 << 20).expect("valid");
    let err = run
        .run_to(s.integration.t_end_secs, |_| {})
        .expect_err("dt = 0.5 diverges");
    assert!(err.to_string().contains("diverged"), "{err}");
    assert!(!run.recorder().samples().is_empty());
    for smp in run.recorder().samples() {
        assert!(
            smp.snapshot.x.iter().all(|v| v.is_finite()),
            "t = {}",
            smp.t_secs
        );
        assert!(smp.e1.iter().chain(&smp.tau).all(|v| v.is_finite()));
        assert!(smp.e1_norm.is_finite() && smp.force_norm.iter().all(|v| v.is_finite()));
    }
    assert!(run.sim().state().iter().all(|v| v.is_finite()));
}

/// Malformed inputs found by the fuzzer give parse errors, never panics: deep nesting, JSON
/// numbers that overflow f64, integers beyond u64, an empty file.
#[test]
fn pathological_files_are_parse_errors() {
    let deep = format!(
        "{{\"name\": \"x\", \"dim\": 2, \"leaders\": {}{}}}",
        "[".repeat(300),
        "]".repeat(300)
    );
    assert!(Scenario::parse(&deep).is_err());
    let demo_json = presets::demo_2d().to_json();
    let overflow = demo_json.replacen("0.001", "1e400", 1);
    let e = Scenario::parse(&overflow).unwrap_err().to_string();
    assert!(e.contains("out of range") && e.contains("JSON"), "{e}");
    let big = presets::demo_2d()
        .to_toml()
        .replacen("dim = 2", "dim = 18446744073709551616", 1);
    assert!(Scenario::parse(&big).is_err());
    let e = Scenario::parse("").unwrap_err().to_string();
    assert!(e.contains("missing field"), "{e}");
}
