//! The app's Vehicle tab, force arrows and commanded-vs-applied effort (issue 13), driven headless
//! with egui_kittest through `ContainmentApp::ui_root` (no GPU: the flat view and its "Forces" box).

use containment::app::ContainmentApp;
use containment::app::plots::effort::{EffortKind, effort_series};
use containment::sim::Run;
use containment::sim::models::AuvParams;
use containment::sim::presets;
use containment::sim::scenario::ModelSpec;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;

/// A paused harness on `preset`, `steps` steps in, with the Vehicle tab open.
fn vehicle_tab(preset: &str, steps: usize) -> Harness<'static, ContainmentApp> {
    let mut app = ContainmentApp::new_headless();
    app.load_preset(preset).expect("preset");
    app.set_playing(false);
    for _ in 0..steps {
        app.run_mut().step().expect("steps");
    }
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h.get_by_label("Vehicle").click();
    h.run_steps(2);
    h
}

/// The text field named `name` (not the row label beside it, which may read the same).
fn text_field<'a>(
    h: &'a Harness<'static, ContainmentApp>,
    name: &'a str,
) -> egui_kittest::Node<'a> {
    h.get_by_role_and_label(egui::Role::TextInput, name)
}

/// Type `text` into the field named `name` (what assistive technology and typing do).
fn type_into(h: &mut Harness<'static, ContainmentApp>, name: &str, text: &str) {
    text_field(h, name).set_text_value_accesskit(text);
    h.run_steps(2);
}

fn apply(h: &mut Harness<'static, ContainmentApp>) {
    h.get_by_label("Apply (re-simulates from t = 0)").click();
    h.run_steps(2);
}

fn auv_params(app: &ContainmentApp, i: usize) -> AuvParams {
    match &app.run().sim().scenario().followers[i].model {
        ModelSpec::Auv { params } => params.clone(),
        other => panic!("expected an AUV, found {other:?}"),
    }
}

/// (scenario, time, steps, digest): what a refused edit must leave alone.
fn run_identity(app: &ContainmentApp) -> (String, f64, u64, String) {
    let s = app.status();
    (s.scenario, s.sim_time_secs, s.step_index, s.digest)
}

#[test]
fn editing_buoyancy_changes_every_auv_follower_and_the_run_restarts_with_it() {
    // paper is neutrally buoyant (B = W = 304.4 N). Typing B = 320 N for all AUV followers and
    // applying gives each follower B = 320 N, restarts at t = 0, and the vehicles then move
    // differently from the neutral ones (the extra 15.6 N lifts them: z, which is depth, differs).
    let mut h = vehicle_tab("paper", 100);
    h.get_by_label_contains("REMUS-100-class AUV");
    assert!(auv_params(h.state(), 0).buoyancy.is_none());
    type_into(&mut h, "buoyancy B [N]", "320");
    apply(&mut h);
    assert!(
        h.state().error_text().is_none(),
        "{:?}",
        h.state().error_text()
    );
    for i in 0..5 {
        assert_eq!(
            auv_params(h.state(), i).buoyancy,
            Some(320.0),
            "follower {i}"
        );
    }
    assert_eq!(h.state().status().step_index, 0, "re-simulated from t = 0");
    let mut baseline = Run::new(&presets::get("paper").expect("preset"), 8 << 20).expect("valid");
    for _ in 0..500 {
        h.state_mut().run_mut().step().expect("steps");
        baseline.step().expect("steps");
    }
    let (z_edit, z_base) = (
        h.state().run().sim().follower_q(0)[2],
        baseline.sim().follower_q(0)[2],
    );
    assert!(
        (z_edit - z_base).abs() > 1e-6,
        "z {z_edit} vs neutral {z_base}"
    );
    // The rest of the vehicle is untouched (an untouched field applies the value it showed).
    let mut expected = AuvParams::remus100();
    expected.buoyancy = Some(320.0);
    assert_eq!(auv_params(h.state(), 0), expected);
}

#[test]
fn a_negative_buoyancy_is_refused_with_the_field_named_and_what_was_typed_kept() {
    // B = −5 N: the CLI's validation refuses it; the banner names followers[0].model.params.buoyancy,
    // the run (time, steps, state) is unchanged, and the field still shows −5.
    let mut h = vehicle_tab("paper", 50);
    let before = run_identity(h.state());
    type_into(&mut h, "buoyancy B [N]", "-5");
    apply(&mut h);
    let banner = h.state().error_text().expect("banner").to_owned();
    assert!(
        banner.contains("followers[0].model.params.buoyancy"),
        "{banner}"
    );
    assert_eq!(run_identity(h.state()), before);
    assert!(auv_params(h.state(), 0).buoyancy.is_none());
    assert_eq!(
        text_field(&h, "buoyancy B [N]").value().as_deref(),
        Some("-5")
    );
    // Shown in the banner and in the panel.
    assert_eq!(
        h.query_all_by_label_contains("was not applied; the run is unchanged")
            .count(),
        2
    );
    assert!(
        !banner.contains("warning"),
        "only the edit's errors: {banner}"
    );
    // Text that is not a number is refused the same way, naming the field.
    type_into(&mut h, "buoyancy B [N]", "abc");
    apply(&mut h);
    let banner = h.state().error_text().expect("banner").to_owned();
    assert!(
        banner.contains("followers[0].model.params.buoyancy: \"abc\" is not a number"),
        "{banner}"
    );
    assert_eq!(run_identity(h.state()), before);
}

#[test]
fn a_negative_lag_is_refused_with_the_field_named() {
    // paper-saturated's F1 has lag_secs = 0.1; typing −0.1 for F1 is refused at
    // followers[0].actuator.lag_secs and the running actuator keeps its 0.1 s.
    let mut h = vehicle_tab("paper-saturated", 50);
    let before = run_identity(h.state());
    h.get_by_label("vehicle of").click();
    h.run_steps(2);
    h.get_by_label("F1").click();
    h.run_steps(2);
    assert_eq!(h.state().vehicle_panel().target(), Some(0));
    type_into(&mut h, "lag_secs [s]", "-0.1");
    apply(&mut h);
    let banner = h.state().error_text().expect("banner").to_owned();
    assert!(
        banner.contains("followers[0].actuator.lag_secs"),
        "{banner}"
    );
    assert_eq!(run_identity(h.state()), before);
    let lag = h.state().run().sim().scenario().followers[0]
        .actuator
        .as_ref()
        .map(|a| a.lag_secs);
    assert_eq!(lag, Some(0.1));
    assert_eq!(
        text_field(&h, "lag_secs [s]").value().as_deref(),
        Some("-0.1")
    );
}

#[test]
fn a_non_symmetric_added_mass_matrix_is_refused_with_the_field_named() {
    // paper-prestero has the full M_A; M_A[0][1] = 1 without M_A[1][0] = 1 is not symmetric.
    let mut h = vehicle_tab("paper-prestero", 50);
    let before = run_identity(h.state());
    type_into(&mut h, "M_A row 0 column 1", "1.0");
    apply(&mut h);
    let banner = h.state().error_text().expect("banner").to_owned();
    assert!(
        banner.contains("followers[0].model.params.added_mass_matrix")
            && banner.contains("not symmetric"),
        "{banner}"
    );
    assert_eq!(run_identity(h.state()), before);
    assert_eq!(auv_params(h.state(), 0), AuvParams::remus_prestero());
}

#[test]
fn the_forces_toggle_adds_a_buoyancy_arrow_per_prestero_auv() {
    // paper-prestero: W = 299.3 N, B = 306 N. Off: no polylines. On: a shaft and a head per AUV;
    // each shaft starts at the vehicle's centre of buoyancy (its origin) and points to −z (up, NED)
    // with 0.05 m per N of B − W.
    let mut h = vehicle_tab("paper-prestero", 20);
    assert!(h.state().scene().polylines.is_empty());
    h.get_by_label("Forces").click();
    h.run_steps(2);
    assert!(h.state().settings().view3d.forces);
    let scene = h.state().scene();
    assert_eq!(scene.polylines.len(), 2 * 5);
    let p = AuvParams::remus_prestero();
    let net = p.buoyancy_n() - p.weight();
    assert!(net > 6.0 && net < 7.0, "{net}");
    let shaft = &scene.polylines[0].points;
    let q = h.state().run().sim().follower_q(0);
    assert!((f64::from(shaft[0][2]) - q[2]).abs() < 1e-5);
    let dz = f64::from(shaft[1][2] - shaft[0][2]);
    assert!((dz + 0.05 * net).abs() < 1e-5, "dz = {dz}");
    h.get_by_label_contains("net buoyancy B − W = +6.7 N");
    // Fossen's neutral vehicle in still water has nothing to draw.
    h.state_mut().load_preset("paper").expect("preset");
    h.run_steps(2);
    assert!(h.state().scene().polylines.is_empty());
}

#[test]
fn the_forces_toggle_adds_a_current_arrow_per_auv_in_paper_cross_current() {
    // paper-cross-current: 0.3 m/s to the east (earth y). Each AUV gets an arrow from its position
    // along +y, 2 m per m/s long.
    let mut h = vehicle_tab("paper-cross-current", 20);
    assert!(h.state().scene().polylines.is_empty());
    h.get_by_label("Forces").click();
    h.run_steps(2);
    let scene = h.state().scene();
    assert_eq!(scene.polylines.len(), 2 * 5);
    let shaft = &scene.polylines[0].points;
    let d = [0, 1, 2].map(|k| f64::from(shaft[1][k] - shaft[0][k]));
    assert!(
        d[0].abs() < 1e-6 && (d[1] - 0.6).abs() < 1e-5 && d[2].abs() < 1e-6,
        "{d:?}"
    );
    h.get_by_label_contains("current 0.30 m/s");
}

#[test]
fn the_effort_plot_has_commanded_and_applied_series_on_paper_saturated() {
    // τ_max = 40 N per axis: the applied ‖force‖ never exceeds √3 · 40 N while the commanded one
    // (the law's t = 0 spike) does; each plotted follower has both series, and the Effort tab
    // says which is which and how long each follower saturated.
    let mut h = vehicle_tab("paper-saturated", 300);
    let run = h.state().run();
    let t = run.sim().time_secs();
    let series = effort_series(run, &[0, 1, 2, 3, 4], 0.0, t, 800);
    assert_eq!(series.len(), 10);
    for i in 0..5 {
        let of = |kind| {
            series
                .iter()
                .find(|s| s.follower == i && s.kind == kind)
                .expect("series")
        };
        let (cmd, applied) = (of(EffortKind::Commanded), of(EffortKind::Applied));
        assert!(!applied.force.is_empty() && applied.force.len() == cmd.force.len());
        let peak = |v: &[[f64; 2]]| v.iter().map(|p| p[1]).fold(0.0, f64::max);
        assert!(
            peak(&applied.force) <= 3f64.sqrt() * 40.0 + 1e-9,
            "{}",
            peak(&applied.force)
        );
        assert!(
            peak(&cmd.force) > 3f64.sqrt() * 40.0,
            "{}",
            peak(&cmd.force)
        );
        assert!(peak(&applied.moment) <= 3f64.sqrt() * 2.0 + 1e-9);
    }
    // The plain paper preset has commanded series only.
    let plain = Run::new(&presets::get("paper").expect("preset"), 8 << 20).expect("valid");
    assert!(
        effort_series(&plain, &[0, 1], 0.0, 1.0, 800)
            .iter()
            .all(|s| s.kind == EffortKind::Commanded)
    );
    h.get_by_label("Effort (Fig. 5)").click();
    h.run_steps(2);
    h.get_by_label_contains("solid: effort applied by the actuator");
    h.get_by_label_contains("time saturated (share of samples): F1");
    // The Vehicle tab lists each follower's share of time saturated.
    h.get_by_label("Vehicle").click();
    h.run_steps(2);
    assert_eq!(h.query_all_by_label_contains(": saturated ").count(), 5);
}

#[test]
fn non_auv_followers_say_what_model_they_are() {
    // The arms preset's followers are two-link arms (parameters listed, not edited); a double
    // integrator shows its mass as an editable field.
    let mut h = vehicle_tab("arms", 0);
    h.get_by_label_contains("planar two-link arm");
    h.get_by_label_contains("m1 = ");
    h.state_mut().load_preset("demo-2d").expect("preset");
    h.run_steps(2);
    h.get_by_label_contains("double integrator");
    text_field(&h, "mass m [kg]");
}
