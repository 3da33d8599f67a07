//! Whole-experiment links: every preset and random edits of them survive scenario → link →
//! scenario exactly (same scenario, same state digest), damaged links are refused with a
//! message, and the paper preset with a few edits stays well under 2,000 characters.

use containment::digest;
use containment::link::{Base, Experiment};
use containment::sim::overrides::{self, Override};
use containment::sim::presets::{self, SwarmSpec};
use proptest::prelude::*;

fn round_trip(base: Base, current: &containment::sim::Scenario, t: f64) -> Experiment {
    let exp = Experiment::describe(base, current, t);
    let link = exp.to_link("https://example.org/containment/");
    let back = Experiment::parse(&link).expect("a link just made parses");
    assert_eq!(back, exp, "the experiment survives the link");
    assert_eq!(
        &back.scenario().expect("builds"),
        current,
        "the same scenario"
    );
    back
}

#[test]
fn every_preset_round_trips_unedited_as_its_name() {
    for p in presets::PRESETS {
        let s = (p.build)();
        let exp = round_trip(Base::Preset(p.name.to_owned()), &s, 1.5);
        assert!(
            exp.set.is_empty(),
            "{}: no edits, got {:?}",
            p.name,
            exp.set
        );
        assert_eq!(exp.base, Base::Preset(p.name.to_owned()));
    }
}

#[test]
fn the_paper_preset_with_a_few_edits_is_short_and_gives_the_same_digest() {
    let base = presets::get("paper").unwrap();
    let edits = [
        "controller.gains.alpha1=0.4",
        "followers[2].gains.k_s=[90, 100, 100, 1, 5, 70]",
        "seed=3",
        "network.delay_secs=0.05",
        "edges[0].directed=true",
    ];
    let parsed: Vec<_> = edits.iter().map(|e| Override::parse(e).unwrap()).collect();
    let mut edited = overrides::apply(&base, &parsed).unwrap();
    edited.integration.t_end_secs = 2.0;
    let exp = round_trip(Base::Preset("paper".into()), &edited, 2.0);
    let link = exp.to_link("");
    println!(
        "paper preset with 6 edits: link of {} characters: {link}",
        link.len()
    );
    assert!(link.len() < 1000, "{} characters", link.len());
    let a = digest::run_digest(&edited, None).unwrap();
    let b = digest::run_digest(&exp.scenario().unwrap(), None).unwrap();
    assert_eq!(a, b);
    assert_ne!(
        a,
        digest::run_digest(
            &{
                let mut p = base.clone();
                p.integration.t_end_secs = 2.0;
                p
            },
            None
        )
        .unwrap(),
        "the edits matter"
    );
}

#[test]
fn a_swarm_travels_as_its_generator_spec() {
    let spec = SwarmSpec {
        followers: 10_000,
        ..SwarmSpec::default()
    };
    let s = spec.build().unwrap();
    let exp = round_trip(Base::Swarm(spec), &s, 0.0);
    let link = exp.to_link("");
    assert!(link.len() < 300, "{} characters", link.len());
}

#[test]
fn damaged_links_are_refused_with_the_step_named() {
    let exp = Experiment::describe(
        Base::Preset("paper".into()),
        &presets::get("paper").unwrap(),
        0.0,
    );
    let good = exp.to_link("");
    let cases = [
        ("https://example.org/", "no \"#e=…\""),
        ("#e=!!!", "base64url"),
        ("#e=AAAA", "damaged"),
        // Cut at a whole base64 quantum, so the bytes decode but the deflate stream ends early.
        (&good[..3 + (good.len() - 3) / 8 * 4], "damaged"),
    ];
    for (text, needle) in cases {
        let e = Experiment::parse(text).unwrap_err();
        assert!(e.to_string().contains(needle), "{text}: {e}");
        assert!(!e.fix.is_empty());
    }
    // Valid deflate and JSON, but not ours.
    let foreign = Experiment {
        v: 99,
        ..exp.clone()
    }
    .to_fragment();
    assert!(
        Experiment::parse(&foreign)
            .unwrap_err()
            .to_string()
            .contains("format 99")
    );
    let unknown = Experiment {
        base: Base::Preset("nope".into()),
        ..exp
    }
    .to_fragment();
    let e = Experiment::parse(&unknown).unwrap().scenario().unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
}

/// Real edits a user makes in the app (gains, law, topology, channels, plants), as `PATH=VALUE`.
const EDITS: &[&str] = &[
    "controller.gains.alpha1=0.4",
    "controller.gains.alpha2=[2, 2, 2, 2, 2, 2]",
    "controller.gains.k_s=250",
    "controller.gains.chi=0.5",
    "controller={kind=\"pd\", gains={k_p=150, k_d=150}}",
    "followers[0].gains.k_s=[90, 100, 100, 1, 5, 70]",
    "followers[1].controller={kind=\"pd\", gains={k_p=20, k_d=30}}",
    "network.delay_secs=0.02",
    "network.loss=0.1",
    "edges[0].directed=true",
    "edges[1].delay_secs=0.1",
    "integration.dt_secs=0.002",
    "integration.t_end_secs=12.5",
    "seed=42",
    "disturbance={kind=\"none\"}",
    "current={velocity=[0.0, 0.3, 0.0]}",
    "variants=[{name=\"pd\", set=[\"controller={kind=\\\"pd\\\"}\"]}]",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn random_edits_of_presets_round_trip(
        preset in 0..presets::PRESETS.len(),
        picks in proptest::collection::vec(0..EDITS.len(), 0..6),
        drop_edge in any::<bool>(),
        t in 0.0f64..60.0,
    ) {
        let p = &presets::PRESETS[preset];
        let mut s = (p.build)();
        let mut applied = 0;
        for &k in &picks {
            // An edit that does not fit this preset (a field it lacks) is skipped, as the app refuses it.
            if let Ok(next) = overrides::apply(&s, &[Override::parse(EDITS[k]).unwrap()]) {
                s = next;
                applied += 1;
            }
        }
        if drop_edge && s.edges.len() > 1 {
            s.edges.pop();
        }
        let exp = round_trip(Base::Preset(p.name.to_owned()), &s, t);
        // Edited presets travel as the preset's name plus edits, not as a whole scenario.
        prop_assert_eq!(&exp.base, &Base::Preset(p.name.to_owned()), "{} edits applied", applied);
    }
}
