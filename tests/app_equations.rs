//! The Equations tab (issue 10, part 3): one follower's eqs. (3), (8), (9) written out with the
//! current numbers, driven headless with egui_kittest.

use containment::app::ContainmentApp;
use containment::app::equations::cell_text;
use containment::sim::laws::LawSpec;
use egui_kittest::Harness;
use egui_kittest::kittest::{By, Queryable as _};

/// A paused harness on `preset`, `steps` steps in, with the Equations tab open.
fn equations_tab(preset: &str, steps: usize) -> Harness<'static, ContainmentApp> {
    let mut app = ContainmentApp::new_headless();
    app.load_preset(preset).expect("preset");
    app.set_playing(false);
    for _ in 0..steps {
        app.run_mut().step().expect("steps");
    }
    let mut h = Harness::builder()
        .with_size(egui::vec2(1600.0, 4400.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h.get_by_label("Equations").click();
    h.run_steps(2);
    h
}

/// The τ the simulation computes for follower `i` at the current state.
fn sim_tau(h: &mut Harness<'static, ContainmentApp>, i: usize) -> Vec<f64> {
    let sim = h.state_mut().run_mut().sim_mut();
    let m = sim.dim();
    sim.controller_signals().tau[i * m..(i + 1) * m].to_vec()
}

/// Nodes named `name` for accessibility (a label's accessible name, not its visible text).
fn named(name: String) -> By<'static> {
    By::new().predicate(move |n| n.label().as_deref() == Some(name.as_str()))
}

fn all(m: usize) -> Vec<usize> {
    (0..m).collect()
}

/// The first coordinate, the tab's default.
const FIRST: &[usize] = &[0];

/// Pick `label` in the coordinate menu.
fn pick_coordinate(h: &mut Harness<'static, ContainmentApp>, label: &str) {
    h.get_by_label("equations coordinate").click();
    h.run_steps(2);
    h.get_by_label(label).click();
    h.run_steps(2);
}

#[test]
fn the_tab_shows_the_simulations_tau_and_the_followers_neighbours() {
    // Paper preset, F1 and x (the defaults): τ_i's total row is the simulation's τ_x for F1, and
    // the rows of eq. (3) are F1's neighbours in the graph (F2, F5 on the ring, L1).
    let mut h = equations_tab("paper", 200);
    let tau = sim_tau(&mut h, 0);
    h.get(named(format!("tau_i = {}", cell_text(&tau, FIRST))));
    let sim = h.state().run().sim();
    let s = sim.scenario();
    let t = sim.topology();
    let mut expected: Vec<String> = t
        .follower_neighbors(0)
        .iter()
        .map(|&(j, _)| s.followers[j].name.clone())
        .chain(
            t.leader_neighbors(0)
                .iter()
                .map(|&(l, _)| s.leaders[l].name.clone()),
        )
        .collect();
    expected.sort();
    assert_eq!(expected, ["F2", "F5", "L1"]);
    for n in &expected {
        h.get(named(format!("(3) neighbour {n}")));
    }
    // τ's sum has only follower neighbours; the leaders enter through −b_i s_i.
    h.get(named("(8) neighbour F2".into()));
    h.get(named("(8) neighbour F5".into()));
    assert!(h.query(named("(8) neighbour L1".into())).is_none());
    assert!(h.query(named("(3) neighbour F3".into())).is_none());
    h.get_by_label_contains("(8)  τ_i = Σ_j a_ij (s_j − s_i)");
}

#[test]
fn another_follower_and_one_coordinate() {
    // Picking F3 and the y coordinate shows F3's τ_y and its neighbours F2, F4, L3.
    let mut h = equations_tab("paper", 100);
    h.get_by_label("equations of follower").click();
    h.run_steps(2);
    h.get_by_label("F3").click();
    h.run_steps(2);
    pick_coordinate(&mut h, "y");
    let tau = sim_tau(&mut h, 2);
    h.get(named(format!("tau_i = {}", cell_text(&tau, &[1]))));
    for n in ["F2", "F4", "L3"] {
        h.get(named(format!("(3) neighbour {n}")));
    }
    assert!(h.query(named("(3) neighbour F1".into())).is_none());
}

#[test]
fn all_coordinates_stay_selectable() {
    // The default is one coordinate; "all (vectors)" shows every component of τ and of ν̇.
    let mut h = equations_tab("paper", 100);
    assert_eq!(h.state().equations_panel().component, Some(0));
    pick_coordinate(&mut h, "all (vectors)");
    assert_eq!(h.state().equations_panel().component, None);
    let tau = sim_tau(&mut h, 0);
    h.get(named(format!("tau_i = {}", cell_text(&tau, &all(6)))));
    let nu_dot = h.state_mut().run_mut().sim_mut().controller_signals().z_dot[..6].to_vec();
    h.get(named(format!("nu_dot_i = {}", cell_text(&nu_dot, &all(6)))));
}

#[test]
fn the_numbers_follow_the_run() {
    // After 50 more steps the shown τ is the new one, not the old.
    let mut h = equations_tab("paper", 100);
    let before = format!("tau_i = {}", cell_text(&sim_tau(&mut h, 0), FIRST));
    h.get(named(before.clone()));
    for _ in 0..50 {
        h.state_mut().run_mut().step().expect("steps");
    }
    h.run_steps(2);
    let after = format!("tau_i = {}", cell_text(&sim_tau(&mut h, 0), FIRST));
    assert_ne!(before, after);
    h.get(named(after.clone()));
    assert!(h.query(named(before)).is_none());
}

#[test]
fn a_pd_law_shows_the_pd_form() {
    // Every follower switched to PD: the tab says (8)–(9) do not apply and shows τ = −k_p e1 − k_d ė1.
    let mut h = equations_tab("paper", 100);
    let m = h.state().run().sim().dim();
    h.state_mut()
        .run_mut()
        .sim_mut()
        .set_law(None, LawSpec::default_of("pd", m).expect("pd"))
        .expect("pd law");
    h.run_steps(2);
    h.get_by_label_contains("runs the PD baseline, not the paper's law");
    h.get_by_label_contains("τ_i = −k_p e1_i − k_d ė1_i");
    assert!(h.query_by_label_contains("(8)  τ_i").is_none());
    let tau = sim_tau(&mut h, 0);
    h.get(named(format!("tau_i = {}", cell_text(&tau, FIRST))));
    // Its two terms are rows of the table.
    h.get_by_label("−k_p e1_i");
    h.get_by_label("−k_d ė1_i");
}

#[test]
fn a_delayed_ring_shows_the_received_values() {
    // paper-delay: the ring's values are received 50 ms late and the tab says so.
    let mut h = equations_tab("paper-delay", 300);
    h.get_by_label_contains("the values received");
    assert!(
        !h.query_all_by_label_contains("(delayed 50 ms)")
            .collect::<Vec<_>>()
            .is_empty()
    );
    let tau = sim_tau(&mut h, 0);
    h.get(named(format!("tau_i = {}", cell_text(&tau, FIRST))));
}
