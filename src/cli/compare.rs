//! `containment compare`: run variants side by side and write comparison.csv / comparison.json,
//! one directory per variant (trajectory.csv, summary.json) and overlay figures of ‖E1‖ (log axis)
//! and the largest hull distance, one colour per variant in the order given.

use super::{CliError, EXIT_DIVERGED, invalid};
use crate::compare::{Comparison, ComparisonRow};
use crate::export;
use crate::sim::Scenario;
use crate::sim::scenario::VariantSpec;
use anyhow::Context as _;
use plotters::prelude::*;
use std::path::Path;

/// Most variants a comparison runs (the table and the figures stay readable).
pub const MAX_VARIANTS: usize = 12;

/// Run the comparison and write its files into `out`.
pub fn run(base: &Scenario, specs: &[VariantSpec], out: &Path) -> Result<(), CliError> {
    if specs.len() > MAX_VARIANTS {
        return Err(invalid(anyhow::anyhow!(
            "{} variants given; at most {MAX_VARIANTS} (fix: split the comparison)",
            specs.len()
        )));
    }
    let mut c = Comparison::new(base, specs, crate::sim::run::DEFAULT_HISTORY_BYTES / 4)
        .map_err(invalid)?;
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(invalid)?;
    let start = std::time::Instant::now();
    c.run_to(base.integration.t_end_secs, |_| {});
    let wall = start.elapsed().as_secs_f64();
    let rows = c.rows();
    write_files(&c, &rows, out, wall).map_err(|e| CliError { code: 1, error: e })?;
    eprint!("{}", table(&rows));
    eprintln!("wrote {} ({wall:.2} s wall)", out.display());
    match rows.iter().find(|r| !r.completed) {
        Some(r) => Err(CliError {
            code: EXIT_DIVERGED,
            error: anyhow::anyhow!(
                "variant '{}' stopped early: {} (its row has completed = false; the others ran to the end)",
                r.name,
                r.error.as_deref().unwrap_or("")
            ),
        }),
        None => Ok(()),
    }
}

/// A directory name for a variant (letters, digits, '-', '_').
fn dir_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn write_files(
    c: &Comparison,
    rows: &[ComparisonRow],
    out: &Path,
    wall: f64,
) -> anyhow::Result<()> {
    let json = out.join("comparison.json");
    std::fs::write(&json, serde_json::to_string_pretty(rows)?)
        .with_context(|| format!("writing {}", json.display()))?;
    let csv_path = out.join("comparison.csv");
    let mut w = csv::Writer::from_path(&csv_path)
        .with_context(|| format!("creating {}", csv_path.display()))?;
    w.write_record([
        "name",
        "law",
        "completed",
        "containment_time_secs",
        "final_e1_norm",
        "mean_e1_norm_last_10s",
        "final_max_hull_distance",
        "peak_force_norm",
        "rms_force_norm",
        "peak_moment_norm",
        "rms_moment_norm",
        "tau_total_variation_per_sec",
        "state_digest",
    ])?;
    for r in rows {
        let f = |x: f64| x.to_string();
        w.write_record([
            r.name.clone(),
            r.law.clone(),
            r.completed.to_string(),
            r.containment_time_secs.map(f).unwrap_or_default(),
            f(r.final_e1_norm),
            f(r.mean_e1_norm_last_10s),
            f(r.final_max_hull_distance),
            f(r.peak_force_norm),
            f(r.rms_force_norm),
            f(r.peak_moment_norm),
            f(r.rms_moment_norm),
            f(r.tau_total_variation_per_sec),
            r.state_digest.clone(),
        ])?;
    }
    w.flush()?;
    for v in &c.variants {
        let dir = out.join(dir_name(&v.name));
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let f = std::fs::File::create(dir.join("trajectory.csv"))?;
        let csv_hash = export::write_csv_hashed(&v.run, std::io::BufWriter::new(f))?;
        let summary = export::summary_with_csv(
            &v.run,
            wall,
            v.error.as_ref().map(ToString::to_string),
            Some(csv_hash),
        );
        std::fs::write(
            dir.join("summary.json"),
            serde_json::to_string_pretty(&summary)?,
        )?;
    }
    let series =
        |value: fn(&crate::sim::metrics::Sample) -> f64| -> Vec<(String, Vec<(f64, f64)>)> {
            c.variants
                .iter()
                .map(|v| {
                    let pts = v
                        .run
                        .recorder()
                        .samples()
                        .iter()
                        .map(|s| (s.t_secs, value(s)))
                        .filter(|(_, y)| y.is_finite())
                        .collect();
                    (v.name.clone(), pts)
                })
                .collect()
        };
    overlay(
        &out.join("compare_e1.svg"),
        "Containment error ‖E1‖ per variant",
        "‖E1‖",
        &series(|s| s.e1_norm),
    )?;
    overlay(
        &out.join("compare_hull_distance.svg"),
        "Largest distance to the leaders' hull per variant",
        "max_i dist(q_i, hull) in R^m",
        &series(|s| s.max_hull_distance()),
    )?;
    Ok(())
}

/// The comparison table as aligned text (stderr).
pub fn table(rows: &[ComparisonRow]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<16} {:<13} {:>9} {:>11} {:>11} {:>11} {:>9} {:>9} {:>12}",
        "variant",
        "law",
        "t_cont[s]",
        "‖E1‖ end",
        "‖E1‖ 10s",
        "hull dist",
        "peak F",
        "rms F",
        "TV(τ)/s"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<16} {:<13} {:>9} {:>11.3e} {:>11.3e} {:>11.3e} {:>9.1} {:>9.2} {:>12.4e}",
            r.name,
            r.law,
            r.containment_time_secs
                .map_or_else(|| "never".to_owned(), |t| format!("{t:.2}")),
            r.final_e1_norm,
            r.mean_e1_norm_last_10s,
            r.final_max_hull_distance,
            r.peak_force_norm,
            r.rms_force_norm,
            r.tau_total_variation_per_sec
        );
    }
    s
}

/// One figure: a line per variant over time on a logarithmic y axis (both overlays span decades).
fn overlay(
    path: &Path,
    title: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let all = series.iter().flat_map(|(_, p)| p.iter());
        let t_max = all.clone().map(|p| p.0).fold(0.0, f64::max).max(1e-9);
        let ys: Vec<f64> = all.map(|p| p.1).filter(|y| *y > 0.0).collect();
        let (mut lo, mut hi) = ys
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                (a.min(*y), b.max(*y))
            });
        if !lo.is_finite() || !hi.is_finite() {
            (lo, hi) = (1e-6, 1.0);
        }
        let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("drawing {}: {e}", path.display());
        let mut chart = ChartBuilder::on(&root);
        chart
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70);
        let style = |k: usize| {
            let [r, g, b] = crate::palette::variant_rgb(k);
            RGBColor(r, g, b).stroke_width(2)
        };
        let (lo, hi) = (
            10f64.powf(lo.max(1e-300).log10().floor()),
            10f64.powf(hi.log10().ceil()),
        );
        let mut ch = chart
            .build_cartesian_2d(0.0..t_max, (lo..hi.max(lo * 10.0)).log_scale())
            .map_err(|e| err(&e))?;
        ch.configure_mesh()
            .x_desc("t [s]")
            .y_desc(y_label)
            .y_label_formatter(&|v| crate::ticks::log_tick_label(*v))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(&e))?;
        for (k, (name, pts)) in series.iter().enumerate() {
            let pts: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.1 > 0.0).collect();
            ch.draw_series(LineSeries::new(pts, style(k)))
                .map_err(|e| err(&e))?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style(k)));
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    std::fs::write(path, svg).with_context(|| format!("writing {}", path.display()))
}
