//! Helpers shared by `tests/figures.rs` and `tests/figures_render.rs`: runs, output directories,
//! the written SVGs and checks of their structure.

#![allow(dead_code)] // each includer uses a different part

use containment::cli::figures::{self, FigureOptions};
use containment::sim::scenario::{DisturbanceSpec, MotionSpec};
use containment::sim::{Run, Scenario, presets};
use std::path::PathBuf;

pub const FIGURES: [&str; 4] = [
    "fig2_top.svg",
    "fig3_front.svg",
    "fig4_errors.svg",
    "fig5_effort.svg",
];

/// A fresh output directory for one test.
pub fn out_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("containment-figures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the output directory");
    dir
}

pub fn run(s: &Scenario, t_end_secs: f64) -> Run {
    let mut run = Run::new(s, 64 << 20).expect("a valid scenario");
    run.run_to(t_end_secs, |_| {}).expect("the run completes");
    run
}

/// Write the figures of `run` and read them back, in [`FIGURES`] order.
pub fn write(run: &Run, name: &str) -> Vec<String> {
    let dir = out_dir(name);
    figures::write_run(run, &dir, &FigureOptions::default()).expect("figures are written");
    let svgs = FIGURES
        .iter()
        .map(|f| std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}")))
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    svgs
}

/// `(stroke, number of points)` of every `<polyline>`.
pub fn polylines(svg: &str) -> Vec<(String, usize)> {
    svg.split("<polyline")
        .skip(1)
        .map(|tag| {
            let tag = &tag[..tag.find("/>").unwrap_or(tag.len())];
            let attr = |name: &str| {
                let key = format!("{name}=\"");
                tag.find(&key)
                    .map(|k| {
                        tag[k + key.len()..]
                            .split('"')
                            .next()
                            .unwrap_or("")
                            .to_string()
                    })
                    .unwrap_or_default()
            };
            (attr("stroke"), attr("points").split_whitespace().count())
        })
        .collect()
}

pub fn hex(i: usize) -> String {
    let [r, g, b] = figures::follower_rgb(i);
    format!("#{r:02X}{g:02X}{b:02X}")
}

/// Data polylines (more than the two points of a legend key) in follower `i`'s colour.
pub fn data_lines(svg: &str, i: usize) -> usize {
    polylines(svg)
        .iter()
        .filter(|(stroke, n)| *stroke == hex(i) && *n > 2)
        .count()
}

/// A well-formed-looking SVG document: one root, balanced text elements.
pub fn assert_svg(name: &str, svg: &str) {
    assert!(
        svg.trim_start().starts_with("<svg"),
        "{name} does not start with <svg"
    );
    assert!(
        svg.trim_end().ends_with("</svg>"),
        "{name} does not end with </svg>"
    );
    assert_eq!(svg.matches("<svg").count(), 1, "{name} has one root");
    assert_eq!(
        svg.matches("<text").count(),
        svg.matches("</text>").count(),
        "{name}: unbalanced <text>"
    );
    assert!(
        !svg.contains("NaN") && !svg.contains("inf"),
        "{name} contains a non-finite number"
    );
}

pub fn assert_contains(name: &str, svg: &str, needles: &[&str]) {
    for n in needles {
        assert!(svg.contains(n), "{name} lacks {n:?}");
    }
}

/// demo-2d cut down to one coordinate: static leaders at −1, 0, 1, …, no disturbance.
pub fn one_dimensional_demo() -> Scenario {
    let mut s = presets::get("demo-2d").expect("demo-2d preset");
    s.dim = 1;
    for (k, l) in s.leaders.iter_mut().enumerate() {
        l.motion = MotionSpec::Static {
            q: vec![k as f64 - 1.0],
        };
    }
    for f in &mut s.followers {
        f.q0.truncate(1);
    }
    s.disturbance = DisturbanceSpec::None;
    s
}
