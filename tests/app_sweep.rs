//! The app's Sweep tab, driven headless through egui_kittest: a sweep started from the tab fills
//! its heatmap without blocking frames, every cell is bit for bit the run `containment run BASE
//! --set …` gives for its values (worker threads and time-sliced alike), clicking a cell loads
//! that run, the export is the CLI's results.csv, and a bad form is refused with the field named
//! while the run and what was typed stay.

use containment::app::ContainmentApp;
use containment::app::sweep::{AxisForm, Form};
use containment::digest::{hex, state_digest};
use containment::sim::overrides::{self, Override};
use containment::sim::{Run, presets};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;

fn harness(app: ContainmentApp) -> Harness<'static, ContainmentApp> {
    let mut app = app;
    app.set_playing(false);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h
}

fn axis(path: &str, from: &str, to: &str, count: u32) -> AxisForm {
    AxisForm {
        path: path.into(),
        from: from.into(),
        to: to.into(),
        count: count.to_string(),
        log: false,
    }
}

/// α1 × χ on demo-2d, 1.5 s per run: 3 × 2 runs.
fn small_form() -> Form {
    Form {
        x: axis("controller.gains.alpha1", "0.3", "0.9", 3),
        y: axis("controller.gains.chi", "0.25", "0.5", 2),
        horizon: "1.5".into(),
        metric: 1,
    }
}

/// Frames until the sweep is done (at most `limit`).
fn finish(h: &mut Harness<'static, ContainmentApp>, limit: usize) {
    for _ in 0..limit {
        if !h.state().sweep_panel().running() {
            return;
        }
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    panic!("the sweep did not finish in {limit} frames");
}

/// The digest `containment run demo-2d --set EDITS` reaches.
fn cli_digest(edits: &[String]) -> String {
    let base = presets::get("demo-2d").expect("preset");
    let o: Vec<Override> = edits
        .iter()
        .map(|e| Override::parse(e).expect("parses"))
        .collect();
    let s = overrides::apply(&base, &o).expect("applies");
    let mut run = Run::new(&s, 1 << 22).expect("valid");
    run.run_to(s.integration.t_end_secs, |_| {}).expect("runs");
    hex(state_digest(run.sim().state()))
}

fn sweep_digests(app: &ContainmentApp) -> Vec<(Vec<String>, String)> {
    let s = app.sweep_panel().sweep.as_ref().expect("a sweep");
    (0..s.plan.len())
        .map(|k| {
            let row = s.row(k).expect("finished");
            assert!(row.completed, "run {k}: {:?}", row.error);
            let mut edits = vec!["integration.t_end_secs=1.5".to_owned()];
            edits.extend(s.plan.edits(k));
            (edits, row.state_digest.clone())
        })
        .collect()
}

#[test]
fn a_sweep_from_the_tab_fills_the_heatmap_and_each_cell_is_the_cli_run() {
    let mut app = ContainmentApp::new_headless();
    app.load_preset("demo-2d").expect("preset");
    let mut h = harness(app);
    h.get_by_label("Sweep").click();
    h.run_steps(2);
    h.state_mut().sweep_panel_mut().form = Some(small_form());
    h.get_by_label("▶ Run sweep").click();
    h.step();
    assert!(
        h.state().sweep_panel().running(),
        "{:?}",
        h.state().sweep_panel().error
    );
    finish(&mut h, 20_000);
    let app = h.state();
    assert!(app.error_text().is_none(), "{:?}", app.error_text());
    let rows = sweep_digests(app);
    assert_eq!(rows.len(), 6);
    for (edits, digest) in &rows {
        assert_eq!(*digest, cli_digest(edits), "{edits:?}");
    }
    // Distinct values give distinct runs (the axis values reached the scenarios).
    let distinct: std::collections::BTreeSet<&String> = rows.iter().map(|(_, d)| d).collect();
    assert_eq!(distinct.len(), 6);

    // The export is results.csv: the CLI's header, one row per run with its digest.
    let csv = String::from_utf8(
        app.sweep_panel()
            .sweep
            .as_ref()
            .expect("sweep")
            .results_csv()
            .expect("csv"),
    )
    .expect("utf-8");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "run,controller.gains.alpha1,controller.gains.chi,seed,containment_time_secs,final_e1_norm,max_hull_distance,max_hull_distance_position,peak_force_norm,peak_moment_norm,completed,error,wall_secs,state_digest"
        )
    );
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), 6);
    for (k, (line, (_, digest))) in body.iter().zip(&rows).enumerate() {
        assert!(line.starts_with(&format!("{k},")), "{line}");
        assert!(line.ends_with(digest.as_str()), "{line} vs {digest}");
    }
}

#[test]
fn time_sliced_sweeps_give_the_worker_threads_bits() {
    let mut digests = Vec::new();
    for threads in [0, 1] {
        let mut app = ContainmentApp::new_headless();
        app.load_preset("demo-2d").expect("preset");
        let mut h = harness(app);
        let panel = h.state_mut().sweep_panel_mut();
        panel.threads = threads;
        panel.form = Some(small_form());
        h.state_mut().start_sweep();
        finish(&mut h, 20_000);
        digests.push(sweep_digests(h.state()));
    }
    assert_eq!(digests[0], digests[1]);
}

#[test]
fn clicking_a_cell_loads_that_run_and_the_sweep_stays() {
    let mut app = ContainmentApp::new_headless();
    app.load_preset("demo-2d").expect("preset");
    let mut h = harness(app);
    h.state_mut().sweep_panel_mut().form = Some(small_form());
    h.state_mut().start_sweep();
    finish(&mut h, 20_000);
    // Run 5: the last α1 and the last χ (linspace's ends, as the CLI computes them).
    h.state_mut().load_sweep_run(5);
    h.run_steps(2);
    let app = h.state();
    let s = app.run().sim().scenario();
    assert_eq!(s.integration.t_end_secs, 1.5);
    let law = toml::Value::try_from(&s.controller).expect("law as TOML");
    let gain = |name: &str| {
        law.get("gains")
            .and_then(|g| g.get(name))
            .and_then(toml::Value::as_float)
            .unwrap_or(f64::NAN)
    };
    assert!((gain("alpha1") - 0.9).abs() < 1e-12, "{}", gain("alpha1"));
    assert!((gain("chi") - 0.5).abs() < 1e-12, "{}", gain("chi"));
    assert_eq!(app.sweep_panel().loaded, Some(5));
    assert_eq!(
        app.sweep_panel().sweep.as_ref().map(|s| s.progress()),
        Some((6, 6))
    );
}

#[test]
fn a_bad_form_is_refused_naming_the_field_and_nothing_is_lost() {
    let mut app = ContainmentApp::new_headless();
    app.load_preset("demo-2d").expect("preset");
    let mut h = harness(app);
    h.state_mut().run_mut().step().expect("steps");
    let before = h.state().status().digest;
    let cases: [(Form, &str); 5] = [
        (
            Form {
                x: axis("controller.gains.nope", "1", "2", 2),
                ..small_form()
            },
            "nope",
        ),
        (
            Form {
                x: axis("controller.gains.alpha1", "0.1", "x", 2),
                ..small_form()
            },
            "x axis: to 'x' is not a number",
        ),
        (
            Form {
                y: axis("controller.gains.chi", "1", "2", 0),
                ..small_form()
            },
            "y axis: the count is 0",
        ),
        (
            Form {
                horizon: "-1".into(),
                ..small_form()
            },
            "horizon",
        ),
        (
            Form {
                x: axis("controller.gains.alpha1", "0.1", "0.9", 100),
                y: axis("seed", "1", "100", 100),
                ..small_form()
            },
            "more than the app's 2500",
        ),
    ];
    for (form, want) in cases {
        h.state_mut().sweep_panel_mut().form = Some(form.clone());
        h.state_mut().start_sweep();
        h.run_steps(2);
        let app = h.state();
        let banner = app.error_text().unwrap_or_default().to_owned();
        assert!(banner.contains(want), "{want}: {banner}");
        assert!(!app.sweep_panel().running());
        assert_eq!(
            app.sweep_panel().form.as_ref(),
            Some(&form),
            "the form is kept"
        );
        assert_eq!(app.status().digest, before, "the run is unchanged");
    }
}

#[test]
fn random_forms_start_or_are_refused_and_never_panic() {
    // The form's fields as a user may leave them: tokens from a list of awkward ones, drawn by a
    // fixed xorshift so the test is reproducible. Each start either runs or names a field.
    let tokens = [
        "",
        " ",
        "0",
        "-0",
        "1",
        "-1",
        "0.5",
        "1e308",
        "-1e308",
        "NaN",
        "inf",
        "1e-320",
        "3",
        "10000",
        "99999999999999999999",
        "x",
        "1,5",
        "seed",
        "controller.gains.alpha1",
        "controller.gains.k_s",
        "controller.gains.k_s[9]",
        "integration.dt_secs",
        "followers[0].q0",
        "a..b",
        "[1]",
        "{}",
        "\"s\"",
        "π",
    ];
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut pick = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        tokens[(state % tokens.len() as u64) as usize].to_owned()
    };
    let mut app = ContainmentApp::new_headless();
    app.load_preset("demo-2d").expect("preset");
    let mut h = harness(app);
    let before = h.state().status().digest;
    let (mut started, mut refused) = (0, 0);
    for _ in 0..300 {
        let mut a = || AxisForm {
            path: pick(),
            from: pick(),
            to: pick(),
            count: pick(),
            log: false,
        };
        let form = Form {
            x: a(),
            y: a(),
            horizon: pick(),
            metric: 1,
        };
        let panel = h.state_mut().sweep_panel_mut();
        panel.form = Some(form);
        h.state_mut().start_sweep();
        let panel = h.state_mut().sweep_panel_mut();
        match (&panel.error, &mut panel.sweep) {
            (Some(e), _) => {
                assert!(!e.is_empty());
                refused += 1;
            }
            (None, Some(s)) => {
                s.cancel();
                started += 1;
            }
            (None, None) => panic!("neither started nor refused"),
        }
    }
    h.run_steps(2);
    assert_eq!(h.state().status().digest, before, "the run is unchanged");
    assert!(refused > 0, "{started} started, {refused} refused");
}
