//! Headless UI tests of the app with egui_kittest (no GPU, no window): the panels exist and act
//! on the running simulation. The app is driven through `ContainmentApp::ui_root` with no wgpu
//! render state, exactly as a window without a GPU would be, and widgets are found through
//! AccessKit by their labels.

use containment::app::ContainmentApp;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};

/// Open a side-panel tab.
fn tab(h: &mut Harness<'static, ContainmentApp>, name: &str) {
    h.get_by_label(name).click();
    h.run_steps(2);
}

/// The slider (not its value box) labelled `label`.
fn slider<'a>(h: &'a Harness<'static, ContainmentApp>, label: &'a str) -> egui_kittest::Node<'a> {
    h.get_by_role_and_label(egui::Role::Slider, label)
}

/// A harness showing the `paper` preset, paused so frames do not move the simulation.
fn paused_app() -> Harness<'static, ContainmentApp> {
    let mut app = ContainmentApp::new_headless();
    app.set_playing(false);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h
}

fn follower_neighbours(app: &ContainmentApp, i: usize) -> Vec<usize> {
    app.run()
        .sim()
        .topology()
        .follower_neighbors(i)
        .iter()
        .map(|&(j, _)| j)
        .collect()
}

/// Follower's paper-law gains (these tests run the paper's law).
fn paper(l: &containment::sim::laws::Law) -> containment::sim::laws::paper::PaperLaw {
    match l {
        containment::sim::laws::Law::Paper(p) => p.clone(),
        other => panic!("expected the paper's law, found {}", other.kind()),
    }
}

#[test]
fn panels_exist_and_the_3d_view_has_a_placeholder_without_a_gpu() {
    // Every panel the issue lists is on screen, and without a wgpu render state the 3D view shows
    // a placeholder instead of panicking.
    let mut h = paused_app();
    for label in [
        "▶ Play",
        "⇥ Step",
        "↺ Reset",
        "Speed",
        "dt",
        "History",
        "Gains (live)",
        "Topology (live)",
        "Scenario & checks",
        "Overview",
        "e1 per coordinate (Fig. 4)",
        "Effort (Fig. 5)",
    ] {
        h.get_by_label(label);
    }
    for s in ["α1", "α2", "k_s x", "k_s yaw", "chi x", "chi yaw"] {
        slider(&h, s);
    }
    h.get_by_label_contains("Theorem 1");
    h.get_by_label_contains("(17) α1 > ½");
    h.get_by_label_contains("(18) needs");
    h.get_by_label_contains("assumption(s) not from the paper");
    h.get_by_label_contains("3D view unavailable");
    tab(&mut h, "Topology (live)");
    h.get_by_label_contains("Topology assumed (paper Fig. 1 unavailable)");
    for f in ["F1", "F2", "F3", "F4", "F5", "L1", "L4"] {
        h.get_by_label(&format!("graph node {f}"));
    }
    tab(&mut h, "Scenario & checks");
    h.get_by_label_contains("Assumption 5: ● holds");
    h.get_by_label_contains("Assumption 3: ● fails");
}

#[test]
fn moving_a_gain_slider_changes_the_running_gains_without_a_reset() {
    // Setting the α1 slider changes every follower's α1 in the running simulation, the run keeps
    // its time, and condition (17) for α1 turns from failing to holding.
    let mut h = paused_app();
    for _ in 0..25 {
        h.state_mut().run_mut().step().expect("steps");
    }
    let steps = h.state().run().sim().step_index();
    assert!(
        h.state()
            .run()
            .sim()
            .laws()
            .iter()
            .map(paper)
            .collect::<Vec<_>>()
            .iter()
            .all(|g| (g.alpha1 - 0.2).abs() < 1e-12)
    );
    h.get_by_label_contains("(17) α1 > ½ (α1 = 0.200): fails");
    slider(&h, "α1").set_value_accesskit(0.8);
    h.run_steps(2);
    let sim = h.state().run().sim();
    assert!(
        sim.laws()
            .iter()
            .map(paper)
            .collect::<Vec<_>>()
            .iter()
            .all(|g| (g.alpha1 - 0.8).abs() < 1e-9),
        "{:?}",
        sim.laws()
            .iter()
            .map(paper)
            .collect::<Vec<_>>()
            .iter()
            .map(|g| g.alpha1)
            .collect::<Vec<_>>()
    );
    assert_eq!(sim.step_index(), steps, "the run was not reset");
    h.get_by_label_contains("(17) α1 > ½ (α1 = 0.800): holds");
    // And a k_s diagonal entry, for one follower only (F2), leaving the others alone.
    h.get_by_label("apply gains to").click();
    h.run_steps(2);
    h.get_by_role_and_label(egui::Role::Button, "F2").click();
    h.run_steps(2);
    let before = h
        .state()
        .run()
        .sim()
        .laws()
        .iter()
        .map(paper)
        .collect::<Vec<_>>();
    slider(&h, "k_s x").set_value_accesskit(20.0);
    h.run_steps(2);
    let after = h
        .state()
        .run()
        .sim()
        .laws()
        .iter()
        .map(paper)
        .collect::<Vec<_>>();
    assert!(
        (after[1].ks_plus_identity()[0] - 21.0).abs() < 1e-9,
        "F2's k_s x + 1 = {}",
        after[1].ks_plus_identity()[0]
    );
    assert_eq!(
        after[1].ks_plus_identity()[1..],
        before[1].ks_plus_identity()[1..]
    );
    assert_eq!(after[0], before[0]);
    assert_eq!(after[2..], before[2..]);
}

#[test]
fn clicking_two_nodes_toggles_an_edge_in_the_running_topology() {
    // Clicking F1 then F3 adds the edge F1–F3 to the simulation's graph; doing it again removes it.
    let mut h = paused_app();
    tab(&mut h, "Topology (live)");
    assert!(!follower_neighbours(h.state(), 0).contains(&2));
    h.get_by_label("graph node F1").click();
    h.run_steps(2);
    h.get_by_label("graph node F3").click();
    h.run_steps(2);
    assert!(
        follower_neighbours(h.state(), 0).contains(&2),
        "F1–F3 added"
    );
    assert!(follower_neighbours(h.state(), 2).contains(&0));
    h.get_by_label_contains("Edit applied");
    h.get_by_label("graph node F3").click();
    h.run_steps(2);
    h.get_by_label("graph node F1").click();
    h.run_steps(2);
    assert!(
        !follower_neighbours(h.state(), 0).contains(&2),
        "F1–F3 removed"
    );
}

#[test]
fn an_edit_breaking_assumption_5_is_reported_and_not_applied() {
    // In the paper's ring, F5 hears the leaders only through F4 and F1. Cutting F4–F5 is fine;
    // then cutting F5–F1 leaves F5 unreachable: the UI names F5, the simulation keeps F5–F1.
    let mut h = paused_app();
    tab(&mut h, "Topology (live)");
    h.get_by_label("graph node F4").click();
    h.run_steps(2);
    h.get_by_label("graph node F5").click();
    h.run_steps(2);
    assert!(
        !follower_neighbours(h.state(), 4).contains(&3),
        "F4–F5 removed"
    );
    let applied = h.state().run().sim().topology().clone();
    h.get_by_label("graph node F5").click();
    h.run_steps(2);
    h.get_by_label("graph node F1").click();
    h.run_steps(2);
    h.get_by_label_contains("Not applied");
    h.get_by_label_contains("Assumption 5 fails: no leader has a path to F5");
    assert_eq!(
        h.state().run().sim().topology(),
        &applied,
        "the running topology is unchanged"
    );
    assert!(
        follower_neighbours(h.state(), 4).contains(&0),
        "F5–F1 still there"
    );
    assert_eq!(h.state().topology_editor().unreachable(), &[4]);
    assert!(
        h.state()
            .status()
            .last_error
            .is_some_and(|e| e.contains("F5"))
    );
    // Reverting shows the running topology again.
    h.get_by_label("Revert to the running topology").click();
    h.run_steps(2);
    assert!(h.state().topology_editor().is_applied(h.state().run()));
}

#[test]
fn a_malformed_scenario_shows_an_error_and_keeps_the_run() {
    // Loading broken TOML (the open-file path) shows the parser's message in the UI and leaves
    // the running scenario, its time and its state as they were.
    let mut h = paused_app();
    for _ in 0..10 {
        h.state_mut().run_mut().step().expect("steps");
    }
    let before = h.state().status();
    let res = h
        .state_mut()
        .load_scenario_text("broken.toml", "name = \"broken\"\ndim = [\n");
    assert!(res.is_err());
    h.run_steps(2);
    h.get_by_label_contains("broken.toml could not be read; the current run is unchanged.");
    let after = h.state().status();
    assert_eq!(after.scenario, "paper");
    assert_eq!(after.sim_time_secs, before.sim_time_secs);
    assert_eq!(after.digest, before.digest);
    // A well-formed file that fails validation names the field and the fix.
    let bad = "name = \"x\"\ndim = 2\nleaders = []\nfollowers = []\nedges = []\n";
    let err = h
        .state_mut()
        .load_scenario_text("empty.toml", bad)
        .expect_err("invalid");
    assert!(err.contains("fix"), "{err}");
    h.run_steps(2);
    h.get_by_label_contains("empty.toml is not a valid scenario");
    assert_eq!(h.state().status().digest, before.digest);
    h.get_by_label("Dismiss").click();
    h.run_steps(2);
    assert!(h.state().error_text().is_none());
}

#[test]
fn play_pause_and_step_drive_the_simulation() {
    // Step advances exactly one RK4 step; Play makes frames advance time; Pause stops it.
    let mut h = paused_app();
    let t0 = h.state().run().sim().step_index();
    h.get_by_label("⇥ Step").click();
    h.run_steps(1);
    assert_eq!(h.state().run().sim().step_index(), t0 + 1);
    h.get_by_label("▶ Play").click();
    h.run_steps(3);
    assert!(h.state().status().playing);
    let t1 = h.state().run().sim().time_secs();
    assert!(t1 > 0.01, "time advanced to {t1}");
    h.get_by_label("‖ Pause").click();
    h.run_steps(1);
    let t2 = h.state().run().sim().time_secs();
    h.run_steps(3);
    assert_eq!(h.state().run().sim().time_secs(), t2);
    assert!(!h.state().status().playing);
}

#[test]
fn scrubbing_looks_back_and_resimulating_drops_later_history() {
    // Moving the history slider shows a recorded instant without touching the run; re-simulating
    // from there rewinds the run to that instant.
    let mut h = paused_app();
    for _ in 0..2000 {
        h.state_mut().run_mut().step().expect("steps");
    }
    let t_end = h.state().run().sim().time_secs();
    slider(&h, "time [s]").set_value_accesskit(0.5);
    h.run_steps(2);
    assert_eq!(h.state().status().scrubbed_time_secs, Some(0.5));
    assert_eq!(
        h.state().run().sim().time_secs(),
        t_end,
        "looking back does not change the run"
    );
    h.get_by_label_contains("showing the recorded state at t = 0.500 s");
    h.get_by_label("↺ Re-simulate from here").click();
    h.run_steps(1);
    let t = h.state().run().sim().time_secs();
    assert!(t < t_end && t >= 0.5 - 1e-9, "rewound to {t}");
    assert!(
        h.state()
            .run()
            .recorder()
            .samples()
            .last()
            .is_some_and(|s| s.t_secs <= t + 1e-9)
    );
}

#[test]
fn space_while_looking_back_resumes_from_the_present() {
    // Space does what the Play button does: after scrubbing back it drops the scrub position and
    // the run advances again (it used to say "playing" while the clock stood still).
    let mut h = paused_app();
    for _ in 0..2000 {
        h.state_mut().run_mut().step().expect("steps");
    }
    let t_end = h.state().run().sim().time_secs();
    slider(&h, "time [s]").set_value_accesskit(0.5);
    h.run_steps(2);
    assert_eq!(h.state().status().scrubbed_time_secs, Some(0.5));
    h.key_press(egui::Key::Space);
    h.run_steps(3);
    let status = h.state().status();
    assert!(status.playing);
    assert_eq!(status.scrubbed_time_secs, None);
    assert!(
        h.state().run().sim().time_secs() > t_end,
        "the run advances from the present"
    );
}

#[test]
fn presets_load_from_the_menu_and_the_theme_toggles() {
    // The Scenario menu loads another preset; the theme button flips the persisted setting.
    let mut h = paused_app();
    h.get_by_label("Scenario").click();
    h.run_steps(2);
    h.get_by_label("demo-2d").click();
    h.run_steps(2);
    assert_eq!(h.state().status().scenario, "demo-2d");
    assert_eq!(h.state().status().followers, 4);
    let dark = h.state().settings().dark;
    h.get_by_label(if dark {
        "◐ Light theme"
    } else {
        "◑ Dark theme"
    })
    .click();
    h.run_steps(2);
    assert_eq!(h.state().settings().dark, !dark);
}

#[test]
fn frames_and_tab_clicks_never_start_scrubbing_or_touch_the_gains() {
    // While playing, frames and clicks elsewhere leave the history slider alone (no rounding of
    // the present into a "scrub"), and showing the sliders never rewrites gains with many decimals.
    let mut s = containment::sim::presets::get("paper").expect("preset");
    s.controller.paper_gains_mut().unwrap().alpha1 = 0.123_456_789;
    let app = ContainmentApp::from_scenario(s).expect("valid");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    for tab_name in ["e1 per coordinate (Fig. 4)", "Effort (Fig. 5)", "Overview"] {
        h.run_steps(3);
        h.get_by_label(tab_name).click();
        h.run_steps(3);
        assert_eq!(
            h.state().status().scrubbed_time_secs,
            None,
            "after {tab_name}"
        );
        assert!(h.state().status().playing);
    }
    assert!(
        h.state()
            .run()
            .sim()
            .laws()
            .iter()
            .map(paper)
            .collect::<Vec<_>>()
            .iter()
            .all(|g| g.alpha1 == 0.123_456_789)
    );
}

#[test]
fn a_thousand_followers_keep_frames_bounded() {
    // A 1,000-follower network (ring plus leader links) loads, draws every panel and steps with
    // per-frame work bounded: graph nodes are hit-tested without a widget each, plots draw at
    // most 20 followers, and a frame stays well under a second even in a debug build.
    use containment::sim::scenario::{EdgeSpec, FollowerSpec, GainOverride, ModelSpec};
    let mut s = containment::sim::presets::get("paper-double").expect("preset");
    let n = 1000;
    s.name = "big".into();
    s.followers = (0..n)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / n as f64;
            FollowerSpec {
                name: format!("F{}", i + 1),
                model: ModelSpec::DoubleIntegrator { mass: 30.0 },
                q0: vec![2.0 * a.cos(), 2.0 * a.sin(), 0.0],
                qd0: None,
                controller: None,
                gains: GainOverride::default(),
                current: None,
                actuator: None,
            }
        })
        .collect();
    s.edges = (0..n)
        .map(|i| EdgeSpec::new(&format!("F{}", i + 1), &format!("F{}", (i + 1) % n + 1)))
        .collect();
    s.edges.extend(
        (0..n)
            .step_by(50)
            .map(|i| EdgeSpec::new(&format!("L{}", i / 50 % 4 + 1), &format!("F{}", i + 1))),
    );
    let app = ContainmentApp::from_scenario(s).expect("valid");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    let start = std::time::Instant::now();
    for tab_name in ["Topology (live)", "Scenario & checks", "Gains (live)"] {
        h.get_by_label(tab_name).click();
        h.run_steps(5);
    }
    let per_frame = start.elapsed().as_secs_f64() / 15.0;
    assert!(per_frame < 1.0, "{per_frame:.3} s per frame");
    let st = h.state().status();
    assert_eq!(st.followers, n);
    assert!(st.sim_time_secs > 0.0);
    assert!(
        h.query_by_label("graph node F1").is_none(),
        "no widget per node above 200 nodes"
    );
    h.get_by_label("Followers (10 of 1000)");
}

/// A file dropped on the window in a test.
#[derive(Debug)]
struct TestFile {
    path: std::path::PathBuf,
    bytes: Vec<u8>,
}

impl egui::DroppedFile for TestFile {
    fn path(&self) -> &std::path::Path {
        &self.path
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        Ok(self.bytes.clone())
    }
}

fn drop_file(h: &mut Harness<'static, ContainmentApp>, name: &str, text: &str) {
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(TestFile {
            path: name.into(),
            bytes: text.as_bytes().to_vec(),
        }));
    h.run_steps(2);
}

#[test]
fn dropping_scenario_files_opens_them_or_explains_why_not() {
    // A dropped malformed file shows the parser's message and keeps the run; a dropped valid
    // scenario (a preset exported as TOML) replaces the run.
    let mut h = paused_app();
    let before = h.state().status();
    drop_file(&mut h, "junk.toml", "this is = = not toml");
    h.get_by_label_contains("junk.toml could not be read");
    assert_eq!(h.state().status().digest, before.digest);
    assert_eq!(h.state().status().scenario, "paper");
    let demo = containment::sim::presets::get("demo-2d")
        .expect("preset")
        .to_toml();
    drop_file(&mut h, "demo.toml", &demo);
    assert_eq!(h.state().status().scenario, "demo-2d");
    assert!(h.state().error_text().is_none());
    h.get_by_label_contains("loaded demo.toml");
}

/// Shapes painted in the last frame, nested `Shape::Vec`s flattened.
fn shape_count(h: &Harness<'static, ContainmentApp>) -> usize {
    fn count(s: &egui::Shape) -> usize {
        match s {
            egui::Shape::Vec(v) => v.iter().map(count).sum(),
            _ => 1,
        }
    }
    h.output().shapes.iter().map(|c| count(&c.shape)).sum()
}

/// AccessKit nodes (widgets and labels) of the last frame.
fn node_count(h: &Harness<'static, ContainmentApp>) -> usize {
    h.query_all(egui_kittest::kittest::by().predicate(|_| true))
        .count()
}

/// Shapes and nodes of the frame on each side tab × plot tab (the largest of each).
fn drawn_per_tab(h: &mut Harness<'static, ContainmentApp>) -> (usize, usize) {
    let (mut shapes, mut nodes) = (0, 0);
    for side in ["Gains (live)", "Topology (live)", "Scenario & checks"] {
        tab(h, side);
        for plot in ["e1 per coordinate (Fig. 4)", "Effort (Fig. 5)", "Overview"] {
            h.get_by_label(plot).click();
            h.run_steps(2);
            shapes = shapes.max(shape_count(h));
            nodes = nodes.max(node_count(h));
        }
    }
    (shapes, nodes)
}

#[test]
fn the_swarm_form_runs_2000_followers_and_what_is_drawn_does_not_grow_with_n() {
    // Scenario → Swarm…: 2,000 followers on a random geometric graph, Generate. The app runs the
    // swarm and frames step it. On every side tab and plot tab, the shapes painted and the
    // widgets built for 2,000 followers are no more than for 1,100 (both above every per-follower
    // drawing limit) plus a small constant: nothing on screen scales with N. The plots summarise
    // the swarm, the graph is summarised, trails are for a subset, each with a note saying so.
    let mut h = paused_app();
    h.get_by_label("Scenario").click();
    h.run_steps(2);
    h.get_by_label("Swarm…").click();
    h.run_steps(2);
    assert!(h.state().swarm_form_open());
    slider(&h, "followers N").set_value_accesskit(2000.0);
    h.run_steps(2);
    h.get_by_label("random geometric").click();
    h.run_steps(2);
    h.get_by_label("Generate").click();
    h.run_steps(3);
    let st = h.state().status();
    assert_eq!(st.followers, 2000, "{:?}", h.state().error_text());
    assert!(st.playing && !h.state().swarm_form_open());
    assert!(st.sim_time_secs > 0.0, "the swarm steps");
    assert_eq!(h.state().settings().swarm.followers, 2000);
    h.get_by_label("Followers (10 of 2000)");
    h.get_by_label_contains("over all 2000 followers: median, 90th percentile");
    h.get_by_label_contains(
        "trails and equilibrium rings for every 4th follower only (500 of 2000)",
    );
    tab(&mut h, "Topology (live)");
    h.get_by_label_contains("The graph is drawn up to 1000 followers");
    let big = drawn_per_tab(&mut h);

    let spec = containment::sim::presets::SwarmSpec {
        followers: 1100,
        ..h.state().settings().swarm
    };
    h.state_mut().generate_swarm(spec).expect("valid");
    h.run_steps(2);
    assert_eq!(h.state().status().followers, 1100);
    let small = drawn_per_tab(&mut h);
    println!("shapes, nodes: 1,100 followers {small:?}; 2,000 followers {big:?}");
    assert!(big.0 <= small.0 + 100, "shapes: {small:?} → {big:?}");
    assert!(big.1 <= small.1 + 20, "widgets: {small:?} → {big:?}");
}

#[test]
fn a_bad_swarm_is_refused_with_a_message_and_keeps_the_run() {
    // A spec out of range (from a stale settings file or the API) is refused in the form with the
    // field named; the running scenario is untouched. A bad short name says what is wrong.
    let mut h = paused_app();
    let before = h.state().status();
    let bad = containment::sim::presets::SwarmSpec {
        leaders: 0,
        ..Default::default()
    };
    let err = h.state_mut().generate_swarm(bad).expect_err("refused");
    assert!(err.contains("leaders"), "{err}");
    h.get_by_label("Scenario").click();
    h.run_steps(2);
    h.get_by_label("Swarm…").click();
    h.run_steps(2);
    h.get_by_label_contains("the swarm was not generated");
    assert_eq!(h.state().status().digest, before.digest);
    let err = h
        .state_mut()
        .load_named("swarm:100:boat")
        .expect_err("refused");
    assert!(err.contains("model"), "{err}");
    assert_eq!(h.state().status().scenario, "paper");
    assert!(h.state_mut().load_named("swarm:30:auv:geo").is_ok());
    assert_eq!(h.state().status().followers, 30);
}

#[test]
fn the_gain_panel_warns_when_the_law_commands_more_than_the_actuator_limit() {
    // paper-saturated limits τ to 40 N / 2 N·m per axis; the paper's law asks for ~630 N at
    // t = 0, so after a few steps the panel names the followers and coordinates over the limit
    // and the share of samples saturated. The plain paper preset has no limits and no such section.
    let mut app = ContainmentApp::new_headless();
    app.load_preset("paper-saturated").expect("preset");
    app.set_playing(false);
    for _ in 0..200 {
        app.run_mut().step().expect("steps");
    }
    let peaks = containment::app::gains::commanded_peaks(app.run(), 0);
    assert!(peaks[0] > 40.0, "{peaks:?}");
    assert!(
        app.run()
            .actuation()
            .saturated_fraction(0)
            .is_some_and(|f| f > 0.0)
    );
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    tab(&mut h, "Gains (live)");
    assert!(h.query_by_label("Actuator limits").is_some());
    let warning = h
        .query_all_by_label_contains("the law commands more than τ_max")
        .count();
    assert_eq!(warning, 5, "one warning per follower");
    assert!(
        h.query_by_label_contains("F1: the law commands more than τ_max (x ")
            .is_some()
    );
    h.state_mut().load_preset("paper").expect("preset");
    h.run_steps(2);
    assert!(h.query_by_label("Actuator limits").is_none());
}

/// Labelled widgets of the last frame that reach past `width` [px], with their right edges.
fn past_right_edge(h: &Harness<'static, ContainmentApp>, width: f32) -> Vec<(String, f32)> {
    h.query_all(egui_kittest::kittest::by().predicate(|_| true))
        .filter_map(|n| {
            let node = n.accesskit_node();
            let (label, r) = (node.label()?, node.bounding_box()?);
            // The harness draws at 1 pixel per point, so AccessKit's pixels are points.
            (r.width() > 0.0 && r.x1 as f32 > width + 0.5).then_some((label, r.x1 as f32))
        })
        .collect()
}

#[test]
fn at_laptop_sizes_nothing_is_laid_out_past_the_window_s_right_edge() {
    // Property: at 1280×800 and 1024×768, on every side tab and plot tab, every labelled widget
    // lies inside the window: a row wider than its panel wraps instead of widening the panel and
    // pushing the plots' right column (and the last toolbar buttons) off screen.
    for (w, hgt) in [(1280.0, 800.0), (1024.0, 768.0)] {
        let mut app = ContainmentApp::new_headless();
        app.set_playing(false);
        let mut h = Harness::builder()
            .with_size(egui::vec2(w, hgt))
            .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
        h.run_steps(2);
        for side in [
            "Learn",
            "Gains (live)",
            "Topology (live)",
            "Scenario & checks",
            "Compare",
            "Sweep",
            "Vehicle",
            "Equations",
        ] {
            tab(&mut h, side);
            for plot in [
                "Overview",
                "e1 per coordinate (Fig. 4)",
                "e1 and e2",
                "Effort (Fig. 5)",
            ] {
                h.get_by_label(plot).click();
                h.run_steps(3);
                let past = past_right_edge(&h, w);
                assert!(
                    past.is_empty(),
                    "{w}×{hgt}, side tab {side:?}, plot tab {plot:?}: {past:?}"
                );
            }
        }
    }
}
