//! Whole-experiment links in the app (issue 10): "Copy link" after live edits, opened in a fresh
//! app, reproduces the experiment (same scenario, run to the same step, paused, same state digest
//! as a fresh run; same camera and tab); a damaged link leaves the run and says why; a swarm
//! travels as its generator; Compare mode's variants travel; the page address follows changes
//! only after they settle; `?ui=minimal` shows the 3D view, play and plots only. egui_kittest.

use containment::app::{ContainmentApp, SideTab, share::LinkSync};
use containment::digest::state_digest;
use containment::link::{Base, Experiment};
use containment::sim::Run;
use containment::sim::presets::SwarmSpec;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;

fn harness(app: ContainmentApp) -> Harness<'static, ContainmentApp> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1200.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h
}

/// Step an app that opened a link until it has reached the link's time.
fn settle(app: &mut ContainmentApp) {
    for _ in 0..10_000 {
        if !app.seeking() {
            return;
        }
        app.step_frame(1.0 / 60.0);
    }
    panic!("the link's time was not reached");
}

/// The state digest of a fresh run of `exp`'s scenario to `steps` steps.
fn fresh_digest(exp: &Experiment, steps: u64) -> String {
    let mut run = Run::new(&exp.scenario().unwrap(), 64 << 20).unwrap();
    while run.sim().step_index() < steps {
        run.step().unwrap();
    }
    format!("{:016x}", state_digest(run.sim().state()))
}

#[test]
fn a_copied_link_reopens_the_experiment_in_a_fresh_app() {
    let mut app = ContainmentApp::new_headless();
    app.set_playing(false);
    for _ in 0..300 {
        app.run_mut().step().unwrap();
    }
    let mut h = harness(app);
    // A live edit: a 40 ms delay on every edge, from the Topology tab's slider.
    h.get_by_label("Topology (live)").click();
    h.run_steps(2);
    h.get_by_role_and_label(egui::Role::Slider, "delay [ms]")
        .set_value_accesskit(40.0);
    h.run_steps(2);
    for _ in 0..200 {
        h.state_mut().run_mut().step().unwrap();
    }
    h.state_mut().settings_mut().view3d.camera.yaw = 1.25;
    h.get_by_label("Copy link").click();
    h.run_steps(2);
    let link = h.state().last_link().expect("a link was made").to_owned();
    h.get_by_label_contains("link copied");
    let exp = Experiment::parse(&link).unwrap();
    assert_eq!(exp.base, Base::Preset("paper".into()));
    assert!(
        exp.set
            .iter()
            .any(|s| s.starts_with("network=") && s.contains("delay_secs = 0.04")),
        "{:?}",
        exp.set
    );
    assert_eq!(exp.t, h.state().run().sim().time_secs());
    println!("paper + a live delay edit: {} characters", link.len());
    assert!(link.len() < 2000, "{} characters", link.len());

    let mut fresh = ContainmentApp::new_headless();
    fresh.open_link(&link).unwrap();
    assert!(fresh.seeking());
    settle(&mut fresh);
    assert!(!fresh.playing(), "paused at the link's time");
    assert_eq!(fresh.run().sim().step_index(), 500);
    assert_eq!(
        fresh.run().sim().scenario(),
        h.state().run().sim().scenario()
    );
    // The experiment is the scenario as edited, run from t = 0: a fresh run's digest.
    assert_eq!(fresh.status().digest, fresh_digest(&exp, 500));
    assert_eq!(fresh.settings().view3d.camera.yaw, 1.25);
    assert_eq!(fresh.settings().side_tab, SideTab::Topology);
}

#[test]
fn a_damaged_link_keeps_the_run_and_says_why() {
    let mut h = harness(ContainmentApp::new_headless());
    h.state_mut().set_playing(false);
    let before = h.state().status().digest;
    for bad in ["#e=AAAA", "https://x.org/#e=not*base64", "#e="] {
        let e = h.state_mut().open_link(bad).unwrap_err();
        assert!(e.contains("could not be opened"), "{e}");
        h.run_steps(2);
        h.get_by_label_contains("This link could not be opened");
        assert_eq!(
            h.state().status().digest,
            before,
            "{bad}: the run is unchanged"
        );
        assert!(!h.state().seeking());
    }
}

#[test]
fn the_open_link_window_opens_a_pasted_link() {
    let link = Experiment::describe(
        Base::Preset("paper-delay".into()),
        &containment::sim::presets::get("paper-delay").unwrap(),
        0.25,
    )
    .to_link("https://example.org/containment/");
    let mut h = harness(ContainmentApp::new_headless());
    h.get_by_label("Scenario").click();
    h.run_steps(2);
    h.get_by_label("Open link…").click();
    h.run_steps(2);
    let field = h.get_by_role(egui::Role::MultilineTextInput);
    field.focus();
    field.type_text(&link);
    h.run_steps(2);
    h.get_by_label("Open").click();
    h.run_steps(2);
    settle(h.state_mut());
    assert_eq!(h.state().run().sim().scenario().name, "paper-delay");
    assert_eq!(h.state().run().sim().step_index(), 250);
    // A bad paste stays in the window, with the reason.
    h.get_by_label("Scenario").click();
    h.run_steps(2);
    h.get_by_label("Open link…").click();
    h.run_steps(2);
    let field = h.get_by_role(egui::Role::MultilineTextInput);
    field.focus();
    field.type_text("#e=broken");
    h.run_steps(2);
    h.get_by_label("Open").click();
    h.run_steps(2);
    h.get_by_label("Open link");
    assert!(h.state().run().sim().scenario().name == "paper-delay");
}

#[test]
fn a_swarm_travels_as_its_generator_and_variants_travel() {
    let mut app = ContainmentApp::new_headless();
    let spec = SwarmSpec {
        followers: 2000,
        ..SwarmSpec::default()
    };
    app.generate_swarm(spec).unwrap();
    let exp = app.experiment();
    assert_eq!(exp.base, Base::Swarm(spec));
    let link = app.experiment_link("");
    assert!(link.len() < 1500, "{} characters", link.len());

    app.load_preset("paper-vs-baselines").unwrap();
    let names: Vec<String> = app
        .compare()
        .entries()
        .iter()
        .map(|e| e.spec.name.clone())
        .collect();
    assert!(!names.is_empty());
    let link = app.experiment_link("");
    let mut fresh = ContainmentApp::new_headless();
    fresh.open_link(&link).unwrap();
    let again: Vec<String> = fresh
        .compare()
        .entries()
        .iter()
        .map(|e| e.spec.name.clone())
        .collect();
    assert_eq!(again, names);
}

#[test]
fn the_address_follows_a_change_once_it_settles() {
    let mut app = ContainmentApp::new_headless();
    let mut sync = LinkSync::default();
    assert_eq!(
        app.link_change(&mut sync, 0.0),
        None,
        "the first call only remembers"
    );
    assert_eq!(app.link_change(&mut sync, 0.5), None, "nothing changed");
    app.settings_mut().view3d.camera.yaw = 0.5;
    assert_eq!(app.link_change(&mut sync, 1.0), None, "just changed");
    app.settings_mut().view3d.camera.yaw = 0.75;
    assert_eq!(app.link_change(&mut sync, 1.6), None, "still moving");
    assert_eq!(
        app.link_change(&mut sync, 2.1),
        None,
        "unchanged for only 0.5 s"
    );
    let frag = app
        .link_change(&mut sync, 2.7)
        .expect("settled for a second");
    assert_eq!(app.link_change(&mut sync, 3.2), None, "written once");
    // The camera following the hull by itself is not a change.
    assert!(app.settings().view3d.follow);
    app.settings_mut().view3d.camera.target[0] += 3.0;
    assert_eq!(app.link_change(&mut sync, 3.7), None);
    assert_eq!(app.link_change(&mut sync, 5.0), None);
    let exp = Experiment::parse(&frag).unwrap();
    let mut fresh = ContainmentApp::new_headless();
    fresh.open_link(&frag).unwrap();
    assert_eq!(fresh.settings().view3d.camera.yaw, 0.75);
    assert_eq!(exp.base, Base::Preset("paper".into()));
}

#[test]
fn the_minimal_ui_shows_the_view_play_and_plots_only() {
    let mut app = ContainmentApp::new_headless();
    app.set_minimal(true);
    let h = harness(app);
    h.get_by_label("‖ Pause");
    assert!(
        h.query_by_label("Topology (live)").is_none(),
        "no side panel"
    );
    assert!(h.query_by_label("Scenario").is_none(), "no menus");
    assert!(
        h.query_all_by_label_contains("Overview").next().is_some(),
        "the plots are there"
    );
}
