//! Line figures of a grid sweep: for each numeric axis with more than one value (other than
//! `seed`) and each metric, the metric against the axis value: every run as a dot and the mean over
//! the other axes (finite values only) as a line, on a logarithmic y axis when the values span
//! more than two decades. Runs with no finite value at a level (never contained, diverged) are
//! counted in the caption. E.g. ‖E1‖ at t_end against a delay.

use super::Meta;
use crate::sweep::METRICS;
use anyhow::Context as _;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every line figure of the sweep in `out`; returns the files written.
pub fn write_all(
    out: &Path,
    meta: &Meta,
    rows: &BTreeMap<usize, Vec<String>>,
) -> anyhow::Result<Vec<PathBuf>> {
    let axes = meta.axes.len();
    let sizes: Vec<usize> = meta.levels.iter().map(Vec::len).collect();
    let seed_column = usize::from(!meta.axes.iter().any(|p| p == "seed"));
    let mut written = Vec::new();
    for a in 0..axes {
        let Some(xs) = meta.levels[a]
            .iter()
            .map(|t| t.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f64>>>()
        else {
            continue;
        };
        if xs.len() < 2 || meta.axes[a] == "seed" {
            continue;
        }
        for (m, metric) in METRICS.iter().enumerate() {
            let col = 1 + axes + seed_column + m;
            let mut points = Vec::new();
            let mut missing = 0usize;
            let mut sum = vec![(0.0, 0usize); xs.len()];
            for (&k, rec) in rows {
                let level = crate::sweep::grid_index(k, &sizes)[a];
                match rec.get(col).and_then(|c| c.parse::<f64>().ok()) {
                    Some(v) if v.is_finite() => {
                        points.push((xs[level], v));
                        sum[level].0 += v;
                        sum[level].1 += 1;
                    }
                    _ => missing += 1,
                }
            }
            let mean: Vec<(f64, f64)> = xs
                .iter()
                .zip(&sum)
                .filter(|(_, s)| s.1 > 0)
                .map(|(&x, s)| (x, s.0 / s.1 as f64))
                .collect();
            if points.is_empty() {
                continue;
            }
            let path = out.join(format!(
                "line_{metric}__{}.svg",
                super::heatmap::slug(&meta.axes[a])
            ));
            let note = if missing > 0 {
                format!(" ({missing} run(s) without a value: never contained or stopped)")
            } else {
                String::new()
            };
            draw(&path, metric, &meta.axes[a], &points, &mean, &note)?;
            written.push(path);
        }
    }
    Ok(written)
}

fn draw(
    path: &Path,
    metric: &str,
    axis: &str,
    points: &[(f64, f64)],
    mean: &[(f64, f64)],
    note: &str,
) -> anyhow::Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("drawing {}: {e}", path.display());
    let (x0, x1) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (y0, y1) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let log = y0 > 0.0 && y1 / y0 > 100.0;
    let pad = |a: f64, b: f64| {
        let d = if b > a {
            0.05 * (b - a)
        } else {
            0.5 * a.abs().max(1.0)
        };
        (a - d, b + d)
    };
    let (x0, x1) = pad(x0, x1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let caption = format!("{metric} against {axis}{note}");
        let dot = RGBColor(0, 114, 178);
        let line = RGBColor(213, 94, 0);
        macro_rules! plot {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(axis)
                    .y_desc(if log {
                        format!("{metric} (log scale)")
                    } else {
                        metric.to_owned()
                    })
                    .x_label_formatter(&|v| short(*v))
                    .draw()
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(
                        points
                            .iter()
                            .map(|&p| Circle::new(p, 3, dot.mix(0.6).filled())),
                    )
                    .map_err(|e| err(&e))?
                    .label("each run")
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, dot.filled()));
                chart
                    .draw_series(LineSeries::new(mean.iter().copied(), line.stroke_width(2)))
                    .map_err(|e| err(&e))?
                    .label("mean over the other axes")
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], line.stroke_width(2))
                    });
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK.mix(0.3))
                    .position(SeriesLabelPosition::UpperLeft)
                    .draw()
                    .map_err(|e| err(&e))?;
            }};
        }
        macro_rules! builder {
            () => {
                ChartBuilder::on(&root)
                    .caption(&caption, ("sans-serif", 17))
                    .margin(14)
                    .x_label_area_size(46)
                    .y_label_area_size(80)
            };
        }
        if log {
            plot!(
                builder!()
                    .build_cartesian_2d(x0..x1, (y0 / 1.5..y1 * 1.5).log_scale())
                    .map_err(|e| err(&e))?
            );
        } else {
            let (y0, y1) = pad(y0, y1);
            plot!(
                builder!()
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(|e| err(&e))?
            );
        }
        root.present().map_err(|e| err(&e))?;
    }
    std::fs::write(path, svg).with_context(|| format!("writing {}", path.display()))
}

/// A tick label without binary noise: at most 6 decimals, trailing zeros dropped (0.15, not
/// 0.15000000000000002).
fn short(v: f64) -> String {
    let t = format!("{v:.6}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" { "0".into() } else { t.into() }
}
