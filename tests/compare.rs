//! Variants are independent runs, and changing a scenario from outside goes through one grammar.

use containment::compare::Comparison;
use containment::digest;
use containment::sim::overrides::{self, Override};
use containment::sim::scenario::VariantSpec;
use containment::sim::{Simulation, presets};

/// A variant stepped inside a comparison reaches bit-for-bit the state of the same scenario run
/// alone (here 3 s of the paper scenario under each of the preset's laws).
#[test]
fn a_variant_in_a_comparison_equals_the_scenario_alone() {
    let mut base = presets::paper_vs_baselines();
    base.integration.t_end_secs = 3.0;
    let mut c = Comparison::new(&base, &base.variants, 4 << 20).unwrap();
    c.run_to(3.0, |_| {});
    for (spec, v) in base.variants.iter().zip(&c.variants) {
        let alone = spec.scenario(&base).unwrap();
        let mut sim = Simulation::new(&alone).unwrap();
        while sim.step_index() < v.run.sim().step_index() {
            sim.step().unwrap();
        }
        assert_eq!(sim.step_index(), 3000);
        assert_eq!(
            digest::state_digest(sim.state()),
            digest::state_digest(v.run.sim().state()),
            "variant {} differs from its scenario run alone",
            spec.name
        );
    }
}

/// `--set` edits name the scenario's own fields; a variant spec parses its comma list with commas
/// inside brackets kept.
#[test]
fn overrides_set_fields_and_variants_parse() {
    let s = presets::paper();
    let edits = Override::parse_list(
        "controller.gains.alpha1=0.7, followers[2].gains.k_s=[100,100,100,1,5,70], seed=3",
    )
    .unwrap();
    let t = overrides::apply(&s, &edits).unwrap();
    assert_eq!(t.controller.as_paper().unwrap().gains.alpha1, 0.7);
    assert_eq!(t.seed, 3);
    assert!(t.followers[2].gains.get("k_s").is_some());
    let law = t.follower_law(2).unwrap().unwrap();
    assert_eq!(law.gains_table()["k_s"].as_array().unwrap().len(), 6);
    // A whole law and a bare word.
    let t = overrides::apply(
        &s,
        &Override::parse_list(r#"controller={kind="pd", gains={k_p=1, k_d=2}}"#).unwrap(),
    )
    .unwrap();
    assert_eq!(t.controller.kind(), "pd");
    let v =
        VariantSpec::parse("fast: controller.gains.k_s=[1,2,3,4,5,6], integration.dt_secs=0.0005")
            .unwrap();
    assert_eq!(v.name, "fast");
    assert_eq!(v.set.len(), 2);
}

/// Unknown paths, wrong types, out-of-range indices and half-written edits are refused with the
/// path named; nothing is applied.
#[test]
fn bad_overrides_name_the_path() {
    let s = presets::paper();
    let err = |text: &str| -> String {
        match Override::parse_list(text).and_then(|e| overrides::apply(&s, &e)) {
            Ok(_) => panic!("{text} was accepted"),
            Err(e) => e.to_string(),
        }
    };
    assert!(err("controller.gains.alpha9=1").contains("alpha9"));
    assert!(err("controller.gains.alpha1=[1,2]").contains("controller.gains.alpha1"));
    assert!(err("followers[9].q0=[0,0,0,0,0,0]").contains("followers[9]"));
    assert!(err("seed").contains("no '='"));
    assert!(err("controller.kind=lqr").contains("lqr"));
    assert!(err("integration.dt_secs=").contains("no value"));
    // A law kind with the other law's gains names the unknown gain.
    assert!(err("controller.kind=pd").contains("k_s") || err("controller.kind=pd").contains("k_p"));
}
