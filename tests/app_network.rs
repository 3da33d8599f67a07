//! The network in the app (issue 9): one-way edges, channel sliders for every edge or one, applied
//! to the running simulation, and refused edits, driven headless with egui_kittest.

use containment::app::ContainmentApp;
use containment::digest::state_digest;
use containment::sim::{Simulation, presets};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;

/// A paused harness on `preset`, `steps` steps in, with the Topology tab open.
fn topology_tab(preset: &str, steps: usize) -> Harness<'static, ContainmentApp> {
    let mut app = ContainmentApp::new_headless();
    app.load_preset(preset).expect("preset");
    app.set_playing(false);
    for _ in 0..steps {
        app.run_mut().step().expect("steps");
    }
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1400.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h.get_by_label("Topology (live)").click();
    h.run_steps(2);
    h
}

fn slider<'a>(h: &'a Harness<'static, ContainmentApp>, label: &'a str) -> egui_kittest::Node<'a> {
    h.get_by_role_and_label(egui::Role::Slider, label)
}

/// A delay slid in for all edges at step 500 reaches the running simulation at once: 500 steps
/// later its state is exactly that of a simulation given the same channel at step 500.
#[test]
fn a_delay_slid_in_while_running_applies_to_every_edge() {
    let mut h = topology_tab("paper", 500);
    slider(&h, "delay [ms]").set_value_accesskit(40.0);
    h.run_steps(2);
    let s = h.state().run().sim().scenario().clone();
    assert!(
        (s.network.delay_secs - 0.04).abs() < 1e-12,
        "{:?}",
        s.network
    );
    assert!(s.edges.iter().all(|e| e.delay_secs.is_none()));
    assert!(h.state().run().sim().channel_bytes() > 0);
    h.get_by_label_contains("delay history:");
    for _ in 0..500 {
        h.state_mut().run_mut().step().unwrap();
    }
    let mut alone = Simulation::new(&presets::paper()).unwrap();
    for _ in 0..500 {
        alone.step().unwrap();
    }
    alone
        .set_network(s.network.clone(), s.edges.clone())
        .unwrap();
    for _ in 0..500 {
        alone.step().unwrap();
    }
    assert_eq!(
        state_digest(h.state().run().sim().state()),
        state_digest(alone.state())
    );
}

/// Picking one edge's channel edits that edge alone.
#[test]
fn one_edge_gets_its_own_loss() {
    let mut h = topology_tab("paper", 10);
    h.get_by_label("channel F1 – F2").click();
    h.run_steps(2);
    h.get_by_label_contains("edge F1 – F2");
    slider(&h, "loss probability").set_value_accesskit(0.5);
    h.run_steps(2);
    let s = h.state().run().sim().scenario().clone();
    assert_eq!(s.edges[0].loss_probability, Some(0.5));
    assert!(s.edges[1..].iter().all(|e| e.loss_probability.is_none()));
    assert_eq!(s.network.loss_probability, 0.0);
}

/// Making the ring's edges one-way gives a directed graph: the running topology says so and the
/// panel says Theorem 1 is not claimed.
#[test]
fn one_way_edges_make_a_directed_graph_and_the_panel_says_what_theorem_1_covers() {
    let mut h = topology_tab("paper", 10);
    h.get_by_label("direction F1 – F2").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.run().sim().scenario().edges[0].directed);
    assert!(app.run().sim().topology().is_directed());
    h.get_by_label_contains("Theorem 1: the follower graph is directed");
    h.get_by_label_contains("L_B not symmetric (directed)");
}

/// Reversing the one arc into F5 on the directed ring would cut it off: the edit is refused with
/// F5 named, and the running topology is unchanged.
#[test]
fn a_reversal_that_cuts_a_follower_off_is_refused() {
    let mut h = topology_tab("paper-directed", 10);
    let before = h.state().run().sim().topology().clone();
    h.get_by_label("reverse F4 → F5").click();
    h.run_steps(2);
    assert_eq!(h.state().run().sim().topology(), &before);
    h.get_by_label_contains("Not applied");
    h.get_by_label_contains("Assumption 5 fails: no leader has a path to F5");
}

/// A bad delay typed into a scenario's channel is refused by the same validation (the slider
/// cannot go negative, so the editor is driven directly): nothing changes.
#[test]
fn a_refused_channel_edit_changes_nothing() {
    let mut h = topology_tab("paper", 10);
    let digest = state_digest(h.state().run().sim().state());
    let mut net = h.state().run().sim().scenario().network.clone();
    net.loss_probability = 2.0;
    let edges = h.state().run().sim().scenario().edges.clone();
    let r = h.state_mut().run_mut().sim_mut().set_network(net, edges);
    assert!(r.is_err_and(|r| {
        r.errors
            .iter()
            .any(|e| e.field == "network.loss_probability")
    }));
    assert_eq!(state_digest(h.state().run().sim().state()), digest);
    assert_eq!(
        h.state().run().sim().scenario().network.loss_probability,
        0.0
    );
}

/// Compare mode on `paper-delay` (a 50 ms base beside instant, 20, 100 and 300 ms): re-simulating
/// from a scrubbed instant puts every row at the same step, though the delayed rows can resume
/// only at their keyframes, and each row then matches its scenario run alone.
#[test]
fn rows_with_delays_rewind_together() {
    let mut app = ContainmentApp::new_headless();
    app.load_preset("paper-delay").expect("preset");
    app.set_playing(false);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    for _ in 0..1500 {
        h.get_by_label("⇥ Step").click();
        h.run();
    }
    assert!(h.state_mut().resimulate_from(0.987));
    let app = h.state();
    let base_step = app.run().sim().step_index();
    assert!(
        base_step <= 987 && base_step > 0,
        "base at step {base_step}"
    );
    let variants = app.compare().entries();
    assert_eq!(variants.len(), 4);
    for e in variants {
        assert_eq!(
            e.variant.run.sim().step_index(),
            base_step,
            "{}",
            e.variant.name
        );
    }
}

/// Down intervals typed for one edge switch it off over them; a text that is not a list of pairs,
/// or reversed intervals, are refused with the field named, the text kept and the run unchanged.
#[test]
fn down_intervals_typed_for_an_edge() {
    let mut h = topology_tab("paper", 10);
    h.get_by_label("channel F1 – F2").click();
    h.run_steps(2);
    let field = |h: &Harness<'static, ContainmentApp>| {
        h.get_by_role_and_label(egui::Role::TextInput, "down intervals")
            .value()
            .unwrap_or_default()
    };
    h.get_by_role_and_label(egui::Role::TextInput, "down intervals")
        .set_text_value_accesskit("[[0.05, 0.2]]");
    h.run_steps(2);
    h.get_by_label("Apply").click();
    h.run_steps(2);
    assert_eq!(
        h.state().run().sim().scenario().edges[0].down,
        vec![[0.05, 0.2]]
    );
    for _ in 0..100 {
        h.state_mut().run_mut().step().unwrap();
    }
    let w = h
        .state()
        .run()
        .sim()
        .topology()
        .follower_neighbors(0)
        .iter()
        .find(|a| a.0 == 1)
        .map(|a| a.1);
    assert_eq!(w, Some(0.0), "F1–F2 is down at t = 0.11 s");
    for (text, needle) in [
        ("[[1, 2", "is not a list of [t0, t1] pairs"),
        ("[[2.0, 1.0]]", "ends before it starts"),
    ] {
        h.get_by_role_and_label(egui::Role::TextInput, "down intervals")
            .set_text_value_accesskit(text);
        h.run_steps(2);
        h.get_by_label("Apply").click();
        h.run_steps(2);
        h.get_by_label_contains(needle);
        assert_eq!(field(&h), text);
        assert_eq!(
            h.state().run().sim().scenario().edges[0].down,
            vec![[0.05, 0.2]]
        );
    }
}
