//! The figures written after a run (`containment::cli::figures`): files, labels, one path per
//! follower, legends, size limits and degenerate runs. Their geometry, rasters and re-rendering
//! are in `figures_render.rs`.

use containment::cli::figures::MAX_POINTS;
use containment::sim::scenario::EdgeSpec;
use containment::sim::{Scenario, presets};

#[path = "support/figures.rs"]
mod support;
use support::*;

#[test]
fn paper_figures_have_axes_hulls_and_one_path_per_follower() {
    // Property: a short run of the paper preset writes four SVGs with labelled axes (units
    // included), 4–6 labelled hull instants in each view, and a data polyline per follower in its
    // own colour in every figure (per coordinate panel in Fig. 4, per effort panel in Fig. 5).
    let s = presets::get("paper").expect("paper preset");
    let run = run(&s, 3.0);
    let svgs = write(&run, "paper");
    for (name, svg) in FIGURES.iter().zip(&svgs) {
        assert_svg(name, svg);
        for (_, n) in polylines(svg) {
            assert!(n <= MAX_POINTS, "{name} has a polyline of {n} points");
        }
    }
    let [top, front, errors, effort] = [&svgs[0], &svgs[1], &svgs[2], &svgs[3]];
    assert_contains(
        "fig2",
        top,
        &[
            "x (surge) [m]",
            "y (sway) [m]",
            "leaders&apos; hull",
            "equilibrium q_d",
            "F1",
            "F5",
        ],
    );
    assert_contains("fig3", front, &["x (surge) [m]", "z (heave) [m]"]);
    assert_contains(
        "fig4",
        errors,
        &[
            "t [s]",
            "e₁ [m]",
            "e₁ [rad]",
            "x (surge)",
            "roll φ",
            "pitch θ",
            "yaw ψ",
            "‖E₁‖",
        ],
    );
    assert_contains(
        "fig5",
        effort,
        &["t [s]", "‖τ_force‖ [N]", "‖τ_moment‖ [N·m]"],
    );
    for (name, svg) in [("fig2", top), ("fig3", front)] {
        let instants = svg.matches(">\nt = ").count() + svg.matches(">t = ").count();
        assert!(
            (4..=6).contains(&instants),
            "{name} labels {instants} instants"
        );
        let hulls = polylines(svg)
            .iter()
            .filter(|(stroke, n)| stroke == "#000000" && *n >= 2)
            .count();
        assert!(hulls >= 4, "{name} draws {hulls} hull outlines");
    }
    for i in 0..run.sim().num_followers() {
        assert!(data_lines(top, i) >= 1, "fig2: no path for follower {i}");
        assert!(data_lines(front, i) >= 1, "fig3: no path for follower {i}");
        assert!(
            data_lines(errors, i) >= 6,
            "fig4: follower {i} is missing from a coordinate panel"
        );
        assert!(
            data_lines(effort, i) >= 2,
            "fig5: follower {i} is missing from an effort panel"
        );
    }
}

#[test]
fn joint_space_scenario_labels_radians_and_plots_joints_against_time() {
    // Property: for the two-link arms (dim 2, joint space) Fig. 2 is the q1–q2 plane in rad, Fig. 3
    // plots q1 and q2 against time (no z), and Fig. 5 labels joint torques in N·m.
    let s = presets::get("arms").expect("arms preset");
    let run = run(&s, 0.5);
    let svgs = write(&run, "arms");
    for (name, svg) in FIGURES.iter().zip(&svgs) {
        assert_svg(name, svg);
    }
    assert_contains("fig2", &svgs[0], &["q1 [rad]", "q2 [rad]"]);
    assert_contains("fig3", &svgs[1], &["q1 [rad]", "q2 [rad]", "t [s]"]);
    assert!(
        !svgs[1].contains("heave"),
        "fig3 of a planar scenario has no z"
    );
    assert_contains("fig5", &svgs[3], &["‖τ‖ [N·m]"]);
    for i in 0..run.sim().num_followers() {
        assert!(
            data_lines(&svgs[1], i) >= 2,
            "fig3: follower {i} is missing from a joint panel"
        );
    }
}

#[test]
fn a_single_sample_still_gives_four_figures() {
    // Property: a run that recorded only its t = 0 sample writes all four figures without failing.
    let s = presets::get("paper").expect("paper preset");
    let run = run(&s, 0.0);
    assert_eq!(run.recorder().samples().len(), 1);
    for (name, svg) in FIGURES.iter().zip(&write(&run, "single")) {
        assert_svg(name, svg);
    }
}

/// demo-2d with `n` followers on a path graph, follower k also listening to leader k mod 3.
fn demo_with_followers(n: usize) -> Scenario {
    let mut s = presets::get("demo-2d").expect("demo-2d preset");
    let template = s.followers[0].clone();
    s.followers = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let mut f = template.clone();
            f.name = format!("F{}", k + 1);
            f.q0 = vec![3.0 * a.cos(), 3.0 * a.sin()];
            f
        })
        .collect();
    s.edges = (1..n)
        .map(|k| EdgeSpec::new(&format!("F{k}"), &format!("F{}", k + 1)))
        .collect();
    s.edges
        .extend((0..n).map(|k| EdgeSpec::new(&format!("L{}", k % 3 + 1), &format!("F{}", k + 1))));
    s
}

#[test]
fn legends_name_at_most_ten_followers_but_every_follower_is_drawn() {
    // Property: with one follower the legend names it alone; with 25 the legends name F1–F10 and
    // "+15 more", yet every follower still has its own path in Figs. 2 and 4.
    let one = write(&run(&demo_with_followers(1), 1.0), "one");
    for (name, svg) in FIGURES.iter().zip(&one) {
        assert_svg(name, svg);
        assert!(
            !svg.contains("more"),
            "{name}: no \"+N more\" with one follower"
        );
    }
    assert!(data_lines(&one[0], 0) >= 1);

    let many_run = run(&demo_with_followers(25), 1.0);
    let many = write(&many_run, "many");
    for (name, svg) in FIGURES.iter().zip(&many) {
        assert_svg(name, svg);
        assert_contains(name, svg, &["+15 more", ">\nF10\n"]);
        assert!(!svg.contains(">\nF11\n"), "{name} names an 11th follower");
    }
    for i in 0..25 {
        assert!(
            data_lines(&many[0], i) >= 1,
            "fig2: no path for follower {i}"
        );
        assert!(
            data_lines(&many[2], i) >= 2,
            "fig4: follower {i} is missing from a panel"
        );
    }
}

#[test]
fn ten_thousand_samples_give_small_files() {
    // Property: a run with over 10,000 recorded samples writes each figure in under 400 kB and no
    // polyline has more than MAX_POINTS points.
    let mut s = presets::get("demo-2d").expect("demo-2d preset");
    s.integration.record_interval_secs = s.integration.dt_secs;
    let run = run(&s, 10.5);
    assert!(
        run.recorder().samples().len() > 10_000,
        "{} samples",
        run.recorder().samples().len()
    );
    for (name, svg) in FIGURES.iter().zip(&write(&run, "long")) {
        assert_svg(name, svg);
        assert!(svg.len() < 400_000, "{name} is {} bytes", svg.len());
        for (_, n) in polylines(svg) {
            assert!(n <= MAX_POINTS, "{name} has a polyline of {n} points");
        }
    }
}

#[test]
fn one_dimensional_scenario_gets_time_plots() {
    // Property: a 1-D scenario (no second or third coordinate) still gets all four figures, with
    // the coordinate plotted against time instead of a plane view.
    let s = one_dimensional_demo();
    let run = run(&s, 1.0);
    let svgs = write(&run, "dim1");
    for (name, svg) in FIGURES.iter().zip(&svgs) {
        assert_svg(name, svg);
    }
    assert_contains("fig2", &svgs[0], &["x [m]", "t [s]"]);
    assert_contains("fig4", &svgs[2], &["e₁ [m]", "‖E₁‖"]);
    for i in 0..run.sim().num_followers() {
        assert!(
            data_lines(&svgs[0], i) >= 1,
            "fig2: no line for follower {i}"
        );
    }
}
