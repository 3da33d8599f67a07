//! Heatmaps of a grid sweep: for each pair of axes with more than one value and each metric, the
//! metric's mean over the other axes (finite values only) in a cell per level pair, on a
//! perceptually uniform scale (viridis; logarithmic when the values span more than two decades),
//! with a colour bar. A cell without a finite value (never contained, diverged) is hatched grey.

use super::Meta;
use crate::palette::ColourScale;
use crate::sweep::METRICS;
use anyhow::Context as _;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn viridis(t: f64) -> RGBColor {
    let [r, g, b] = crate::palette::viridis_rgb(t);
    RGBColor(r, g, b)
}

/// A file-name-safe form of a field path.
pub(super) fn slug(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect::<String>()
        .trim_matches('_')
        .to_owned()
}

/// Every heatmap of the sweep in `out`; returns the files written.
pub fn write_all(
    out: &Path,
    meta: &Meta,
    rows: &BTreeMap<usize, Vec<String>>,
) -> anyhow::Result<Vec<PathBuf>> {
    let axes = meta.axes.len();
    let sizes: Vec<usize> = meta.levels.iter().map(Vec::len).collect();
    let mut written = Vec::new();
    for a in 0..axes {
        for b in a + 1..axes {
            if sizes[a] < 2 || sizes[b] < 2 {
                continue;
            }
            let seed_column = usize::from(!meta.axes.iter().any(|p| p == "seed"));
            for (m, metric) in METRICS.iter().enumerate() {
                let col = 1 + axes + seed_column + m;
                let mut sum = vec![vec![0.0; sizes[a]]; sizes[b]];
                let mut n = vec![vec![0usize; sizes[a]]; sizes[b]];
                for (&k, rec) in rows {
                    let idx = crate::sweep::grid_index(k, &sizes);
                    let Some(v) = rec.get(col).and_then(|c| c.parse::<f64>().ok()) else {
                        continue;
                    };
                    if v.is_finite() {
                        sum[idx[b]][idx[a]] += v;
                        n[idx[b]][idx[a]] += 1;
                    }
                }
                let grid: Vec<Vec<f64>> = sum
                    .iter()
                    .zip(&n)
                    .map(|(s, c)| {
                        s.iter()
                            .zip(c)
                            .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
                            .collect()
                    })
                    .collect();
                let path = out.join(format!(
                    "heatmap_{metric}__{}__{}.svg",
                    slug(&meta.axes[a]),
                    slug(&meta.axes[b])
                ));
                let others = if axes > 2 {
                    ", mean over the other axes"
                } else {
                    ""
                };
                draw(
                    &path,
                    &format!("{metric}{others}"),
                    (&meta.axes[a], &meta.levels[a]),
                    (&meta.axes[b], &meta.levels[b]),
                    &grid,
                )?;
                written.push(path);
            }
        }
    }
    Ok(written)
}

fn draw(
    path: &Path,
    title: &str,
    (x_name, x_levels): (&str, &[String]),
    (y_name, y_levels): (&str, &[String]),
    grid: &[Vec<f64>],
) -> anyhow::Result<()> {
    let scale = ColourScale::fit(grid.iter().flatten().copied());
    let log = scale.is_some_and(|s| s.log);
    let norm = |v: f64| scale.map_or(0.5, |s| s.norm(v));
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("drawing {}: {e}", path.display());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (820, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (main, bar) = root.split_horizontally(700);
        let (nx, ny) = (x_levels.len(), y_levels.len());
        let suffix = if log { " (log colour scale)" } else { "" };
        let mut chart = ChartBuilder::on(&main)
            .caption(format!("{title}{suffix}"), ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .map_err(|e| err(&e))?;
        let label = |levels: &[String], v: f64| -> String {
            let i = v.floor() as usize;
            if (v - i as f64 - 0.5).abs() < 1e-6 {
                levels.get(i).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(2 * nx + 1)
            .y_labels(2 * ny + 1)
            .x_label_formatter(&|v| label(x_levels, *v))
            .y_label_formatter(&|v| label(y_levels, *v))
            .x_desc(x_name)
            .y_desc(y_name)
            .draw()
            .map_err(|e| err(&e))?;
        for (j, row) in grid.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                let (x0, y0) = (i as f64, j as f64);
                let fill = if v.is_finite() {
                    viridis(norm(v)).filled()
                } else {
                    RGBColor(200, 200, 200).filled()
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, y0), (x0 + 1.0, y0 + 1.0)],
                        fill,
                    )))
                    .map_err(|e| err(&e))?;
                if !v.is_finite() {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            [(x0, y0), (x0 + 1.0, y0 + 1.0)],
                            RGBColor(120, 120, 120),
                        )))
                        .map_err(|e| err(&e))?;
                }
            }
        }
        // The colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(46)
            .margin_bottom(62)
            .margin_right(8)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(|e| err(&e))?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(6)
            .y_label_style(("sans-serif", 12))
            .y_label_formatter(&|t| {
                scale.map_or_else(String::new, |s| format!("{:.3e}", s.value_at(*t)))
            })
            .draw()
            .map_err(|e| err(&e))?;
        let steps = 64;
        cb.draw_series((0..steps).map(|k| {
            let (t0, t1) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new([(0.0, t0), (1.0, t1)], viridis(t0).filled())
        }))
        .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    std::fs::write(path, svg).with_context(|| format!("writing {}", path.display()))
}
