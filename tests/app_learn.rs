//! The Learn tab's guided tour (issue 10), driven headless with egui_kittest: every step's
//! "Set up" runs without error and leaves the app in the state its text claims, and leaving the
//! tour keeps the run.

use containment::app::build::highlight::Highlight;
use containment::app::learn::{STEPS, steps};
use containment::app::plots::PlotTab;
use containment::app::scene::Scene3d;
use containment::app::topology::EditStatus;
use containment::app::{ContainmentApp, SideTab};
use containment::sim::laws::Law;
use containment::sim::presets;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use nalgebra::DMatrix;

/// A harness with the Learn tab open on step `k` (0-based), set up with its own button, then
/// paused so the test decides how far the run goes.
fn at_step(k: usize) -> Harness<'static, ContainmentApp> {
    let mut app = ContainmentApp::new_headless();
    app.settings_mut().side_tab = SideTab::Learn;
    app.learn_go_to(k);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1400.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h.get_by_label_contains(&format!("Step {} of {}", k + 1, STEPS.len()));
    h.get_by_label("▶ Set up").click();
    h.run_steps(2);
    h.state_mut().set_playing(false);
    h.run_steps(1);
    h
}

/// Step index of the step whose title contains `word`.
fn step_titled(word: &str) -> usize {
    STEPS
        .iter()
        .position(|s| s.title.contains(word))
        .unwrap_or_else(|| panic!("no step titled …{word}…"))
}

/// Run `app` (paused) on to t = `t_secs`.
fn run_to(app: &mut ContainmentApp, t_secs: f64) {
    app.run_mut().run_to(t_secs, |_| {}).expect("runs");
    app.run_mut().refresh_latest();
}

/// ‖E1‖ and the largest hull distance at the latest instant.
fn late_errors(app: &ContainmentApp) -> (f64, f64) {
    let s = app.run().latest().expect("a sample");
    (s.e1_norm, s.max_hull_distance())
}

fn alphas(app: &ContainmentApp) -> Vec<(f64, f64)> {
    app.run()
        .sim()
        .laws()
        .iter()
        .map(|l| match l {
            Law::Paper(p) => (p.alpha1, p.alpha2),
            other => panic!("not the paper's law: {}", other.kind()),
        })
        .collect()
}

/// Whether the scene holds a two-point polyline whose midpoint is `c` (a highlight cross stroke).
fn has_cross_at(scene: &Scene3d, c: [f64; 3]) -> bool {
    scene.polylines.iter().any(|p| {
        p.points.len() == 2
            && (0..3).all(|k| {
                let mid = 0.5 * (f64::from(p.points[0][k]) + f64::from(p.points[1][k]));
                (mid - c[k]).abs() < 1e-5
            })
    })
}

#[test]
fn every_step_sets_up_without_error_and_says_so() {
    // Each step's Set up returns Ok, its outcome line is shown, and the tour says "step k of N".
    assert!((8..=10).contains(&STEPS.len()), "{}", STEPS.len());
    for k in 0..STEPS.len() {
        let h = at_step(k);
        match h.state().learn().outcome() {
            Some((done, Ok(_))) => assert_eq!(*done, k),
            other => panic!("step {}: {other:?}", k + 1),
        }
        h.get_by_label_contains("● Done: ");
        assert!(h.state().error_text().is_none(), "step {}", k + 1);
    }
}

#[test]
fn the_equilibrium_step_highlights_lemma_1_points() {
    // After the Lemma 1 step the highlight is set and its crosses sit on −L_B⁻¹ L_L q_L, computed
    // here from the running graph's matrices (not from the app's own weights).
    let h = at_step(step_titled("Lemma 1"));
    let app = h.state();
    assert_eq!(app.learn().highlight(), Some(Highlight::Equilibria));
    let sim = app.run().sim();
    let (m, nf, nl) = (sim.dim(), sim.num_followers(), sim.num_leaders());
    let topo = sim.topology();
    let (leader_q, _) = sim.leader_states(sim.time_secs());
    let q_l = DMatrix::from_fn(nl, m, |l, k| leader_q[l * m + k]);
    let w = -topo
        .lb_dense()
        .lu()
        .solve(&topo.ll_dense())
        .expect("L_B invertible");
    let q_d = &w * q_l;
    let scene = app.scene();
    for i in 0..nf {
        let c = [q_d[(i, 0)], q_d[(i, 1)], q_d[(i, 2)]];
        assert!(has_cross_at(&scene, c), "no cross at F{}'s {c:?}", i + 1);
    }
    h.get_by_label_contains("Highlighted: Lemma 1's equilibrium points");
    // The graph and W table are shown under the step.
    h.get_by_label_contains("row i: follower i's weights on the leaders");
}

#[test]
fn the_one_hop_step_highlights_what_f1_hears() {
    // F1 hears L1, F2 and F5: one thick line from F1 to each of them, and the legend names them.
    let h = at_step(step_titled("one hop"));
    let app = h.state();
    assert_eq!(
        app.learn().highlight(),
        Some(Highlight::Neighbours(steps::FOCUS_FOLLOWER))
    );
    let scene = app.scene();
    let f1 = scene.followers[0].position;
    let ends = [
        scene.leaders[0],
        scene.followers[1].position,
        scene.followers[4].position,
    ];
    for e in ends {
        assert!(
            scene
                .polylines
                .iter()
                .any(|p| p.points == vec![f1, e] && p.width_px >= 4.0),
            "no link F1 → {e:?}"
        );
    }
    h.get_by_label_contains("what F1 hears, one hop (eqs. 8–9): L1, F2, F5");
    h.get_by_label("graph node F1");
}

#[test]
fn the_conditions_step_meets_17_and_the_alpha1_step_breaks_it_and_still_converges() {
    // α1 = α2 = 0.6: (17) holds. α1 = 0.3: the check says (17) fails for α1, and 60 s later
    // every follower is inside the hull all the same.
    let h = at_step(step_titled("(17)–(18)"));
    assert!(
        alphas(h.state())
            .iter()
            .all(|&(a1, a2)| a1 > 0.5 && a2 > 0.5)
    );
    h.get_by_label("● (17) α1 > ½ (α1 = 0.600): holds");
    h.get_by_label("● (17) α2 > ½ (α2 = 0.600): holds");

    let mut h = at_step(step_titled("α1 below ½"));
    let app = h.state();
    assert!(alphas(app).iter().all(|&(a1, a2)| a1 < 0.5 && a2 > 0.5));
    assert!(
        (app.run()
            .sim()
            .scenario()
            .controller
            .as_paper()
            .expect("paper")
            .gains
            .alpha1
            - 0.3)
            .abs()
            < 1e-12
    );
    for law in app.run().sim().laws() {
        let g = law.guarantee();
        let c17 = g
            .conditions
            .iter()
            .find(|c| c.name == "(17) α1 > ½")
            .expect("(17)");
        assert_eq!(c17.holds, Some(false));
    }
    h.get_by_label("● (17) α1 > ½ (α1 = 0.300): fails");
    h.get_by_label("(17) α1 > ½: fails (α1 = 0.300)");
    run_to(h.state_mut(), 60.0);
    let (e1, hull) = late_errors(h.state());
    assert!(
        e1 < 1e-4 && hull < 1e-4,
        "‖E1‖ {e1:e}, hull distance {hull:e}"
    );
}

#[test]
fn the_chi_step_leaves_a_visible_error() {
    // χ = 0.001·I: at 60 s ‖E1‖ and the hull distance are more than 100× the paper's.
    let mut h = at_step(step_titled("Shrink χ (chi)"));
    run_to(h.state_mut(), 60.0);
    let (e1, hull) = late_errors(h.state());
    let mut paper = ContainmentApp::from_scenario(presets::paper()).expect("valid");
    paper.set_playing(false);
    run_to(&mut paper, 60.0);
    let (e1_paper, hull_paper) = late_errors(&paper);
    assert!(
        e1 > 100.0 * e1_paper && e1 > 1e-2,
        "‖E1‖ {e1:e} vs {e1_paper:e}"
    );
    assert!(
        hull > 100.0 * hull_paper && hull > 1e-3,
        "hull {hull:e} vs {hull_paper:e}"
    );
}

#[test]
fn the_cut_off_step_is_refused_with_assumption_5_and_the_run_keeps_its_graph() {
    // The editor refuses to cut F5 off, names Assumption 5 and F5, and the running graph is the
    // paper's; the run goes on.
    let mut h = at_step(step_titled("Assumption 5"));
    let app = h.state();
    assert_eq!(app.run().sim().scenario().edges, presets::paper().edges);
    let paper_topology = containment::sim::Simulation::new(&presets::paper())
        .expect("valid")
        .topology()
        .clone();
    assert_eq!(app.run().sim().topology(), &paper_topology);
    match app.topology_editor().status() {
        EditStatus::Refused(r) => assert!(
            r.errors
                .iter()
                .any(|e| e.message.contains("Assumption 5") && e.message.contains("F5")),
            "{r}"
        ),
        other => panic!("expected a refusal, got {other:?}"),
    }
    match app.learn().outcome() {
        Some((_, Ok(text))) => assert!(text.contains("Assumption 5"), "{text}"),
        other => panic!("{other:?}"),
    }
    h.get_by_label("edges: Assumption 5 fails: no leader has a path to F5");
    h.get_by_label_contains("Not applied: the simulation keeps its last valid topology");
    let t = h.state().run().sim().time_secs();
    h.state_mut().run_mut().step().expect("the run goes on");
    assert!(h.state().run().sim().time_secs() > t);
}

#[test]
fn the_e1_e2_step_opens_the_e2_plots() {
    // The plots show ‖e1,i‖ and ‖e2,i‖ side by side.
    let h = at_step(step_titled("e1 and e2"));
    assert_eq!(h.state().settings().plots.tab, PlotTab::E2);
    h.get_by_label_contains("‖e2,i‖ = ‖ė1,i + α1 e1,i‖ per follower");
    h.get_by_label_contains("‖e1,i‖ per follower, eq. (3)");
}

#[test]
fn the_baseline_and_delay_steps_run_compare_mode() {
    // Four laws side by side, then five delays around the 50 ms scenario.
    let h = at_step(step_titled("PD and sliding mode"));
    let app = h.state();
    assert_eq!(app.run().sim().scenario().name, "paper-vs-baselines");
    assert_eq!(app.compare().entries().len(), 3);
    assert_eq!(app.settings().plots.tab, PlotTab::Compare);
    let h = at_step(step_titled("delay"));
    let app = h.state();
    assert!((app.run().sim().scenario().network.delay_secs - 0.05).abs() < 1e-12);
    assert_eq!(app.compare().entries().len(), 4);
    assert_eq!(app.settings().plots.tab, PlotTab::Compare);
}

#[test]
fn back_next_and_leaving_keep_the_run() {
    // Back and Next move through the steps without touching the run; leaving the tour closes
    // the tab and keeps the scenario, its live edits, its time and the highlight.
    let mut h = at_step(step_titled("α1 below ½"));
    run_to(h.state_mut(), 0.5);
    let before = h.state().run().sim().scenario().clone();
    let t = h.state().run().sim().time_secs();
    let k = h.state().learn().step();
    h.get_by_label("Next ▶").click();
    h.run_steps(2);
    assert_eq!(h.state().learn().step(), k + 1);
    for _ in 0..2 {
        h.get_by_label("◀ Back").click();
        h.run_steps(2);
    }
    assert_eq!(h.state().learn().step(), k - 1);
    h.get_by_label("Leave the tour").click();
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.settings().side_tab, SideTab::Gains);
    assert_eq!(app.run().sim().scenario(), &before);
    assert!((app.run().sim().time_secs() - t).abs() < 1e-12);
    h.get_by_label("● (17) α1 > ½ (α1 = 0.300): fails");

    // A highlight survives leaving; its legend's button clears it.
    let mut h = at_step(step_titled("Lemma 1"));
    h.get_by_label("Leave the tour").click();
    h.run_steps(2);
    assert_eq!(h.state().learn().highlight(), Some(Highlight::Equilibria));
    h.get_by_label("clear highlight").click();
    h.run_steps(2);
    assert_eq!(h.state().learn().highlight(), None);
    assert_eq!(h.state().run().sim().scenario().name, "paper");
}
