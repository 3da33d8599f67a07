//! Time-series plots linked to simulation time: e1 per coordinate (the paper's Fig. 4), ‖E1‖ on
//! a log scale, hull distance per follower, and ‖force‖ / ‖moment‖ (Fig. 5). Each line is thinned
//! to a fixed number of points and at most [`MAX_PLOTTED`] followers are drawn. Above
//! [`SUMMARY_ABOVE`] followers the hull-distance and effort plots show the swarm's median, 90th
//! percentile and maximum instead of per-follower lines (memoised per sample in [`PlotCache`]),
//! so the number of lines never grows with the swarm.

use super::theme;
use crate::sim::Run;
use crate::sim::metrics::{self, Sample};
use egui_plot::{GridMark, Line, Plot, PlotPoints, VLine};
use serde::{Deserialize, Serialize};

/// Most followers drawn at once.
pub const MAX_PLOTTED: usize = 20;
/// Points per line.
const MAX_POINTS: usize = 800;
/// Points per line in the e1 grid (m plots at once).
const MAX_POINTS_GRID: usize = 400;
/// Above this many followers the hull and effort plots show percentiles over all followers.
pub const SUMMARY_ABOVE: usize = 50;
/// Rows of the follower picker shown at once (a virtual list: only visible rows are built).
const PICKER_ROWS: f32 = 14.0;

/// Median, 90th percentile and maximum of one per-follower quantity at one instant.
type Quantiles = [f64; 3];

/// The swarm-wide quantiles of one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SampleSummary {
    hull_position: Quantiles,
    hull_configuration: Quantiles,
    force: Quantiles,
    moment: Quantiles,
}

/// Median, 90th percentile and maximum of the finite values (NaN if none).
fn quantiles(values: &[f64], scratch: &mut Vec<f64>) -> Quantiles {
    scratch.clear();
    scratch.extend(values.iter().copied().filter(|v| v.is_finite()));
    let n = scratch.len();
    if n == 0 {
        return [f64::NAN; 3];
    }
    let mut at = |q: f64| {
        let k = ((q * (n - 1) as f64).round() as usize).min(n - 1);
        let (_, v, _) = scratch.select_nth_unstable_by(k, f64::total_cmp);
        *v
    };
    let p50 = at(0.5);
    let p90 = at(0.9);
    let max = at(1.0);
    [p50, p90, max]
}

/// Swarm-wide quantiles per recorded sample, computed once per sample (recorded samples never
/// change; the app clears the cache when the run is replaced or rewound).
#[derive(Clone, Debug, Default)]
pub struct PlotCache {
    by_time: std::collections::HashMap<u64, SampleSummary>,
    scratch: Vec<f64>,
    /// Text filter of the follower picker.
    filter: String,
}

impl PlotCache {
    /// Forget everything (a new run, or a rewind that re-records the same instants).
    pub fn clear(&mut self) {
        self.by_time.clear();
    }

    /// Number of memoised samples.
    pub fn len(&self) -> usize {
        self.by_time.len()
    }

    /// Whether nothing is memoised.
    pub fn is_empty(&self) -> bool {
        self.by_time.is_empty()
    }

    fn summary(&mut self, s: &Sample) -> SampleSummary {
        let scratch = &mut self.scratch;
        *self
            .by_time
            .entry(s.t_secs.to_bits())
            .or_insert_with(|| SampleSummary {
                hull_position: quantiles(&s.hull_distance_position, scratch),
                hull_configuration: quantiles(&s.hull_distance_configuration, scratch),
                force: quantiles(&s.force_norm, scratch),
                moment: quantiles(&s.moment_norm, scratch),
            })
    }

    /// Keep only the instants in `keep` once the memo grows well past one window's worth.
    fn prune(&mut self, keep: &[&Sample]) {
        if self.by_time.len() > 4 * MAX_POINTS {
            let keys: std::collections::HashSet<u64> =
                keep.iter().map(|s| s.t_secs.to_bits()).collect();
            self.by_time.retain(|k, _| keys.contains(k));
        }
    }
}

/// Which part of history the plots show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimeWindow {
    /// The last 10 s.
    Last10,
    /// The last 30 s.
    Last30,
    /// Everything recorded.
    All,
}

impl TimeWindow {
    fn secs(self) -> Option<f64> {
        match self {
            Self::Last10 => Some(10.0),
            Self::Last30 => Some(30.0),
            Self::All => None,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::Last10 => "last 10 s",
            Self::Last30 => "last 30 s",
            Self::All => "all",
        }
    }
}

/// The plot tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlotTab {
    /// ‖E1‖, hull distance, ‖force‖, ‖moment‖.
    Overview,
    /// e1 per coordinate (Fig. 4).
    E1,
    /// ‖force‖ and ‖moment‖ (Fig. 5).
    Effort,
}

/// Hull distance in position or in the full configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum HullKind {
    /// First min(m, 3) coordinates [m].
    Position,
    /// All m coordinates.
    Configuration,
}

/// Persisted plot settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlotSettings {
    /// Active tab.
    pub tab: PlotTab,
    /// Time window.
    pub window: TimeWindow,
    /// Hull distance flavour.
    pub hull: HullKind,
}

impl Default for PlotSettings {
    fn default() -> Self {
        Self {
            tab: PlotTab::Overview,
            window: TimeWindow::Last30,
            hull: HullKind::Configuration,
        }
    }
}

/// One curve: colour and points.
type Curve = (egui::Color32, PlotPoints<'static>);

/// What a plot box shows.
struct PlotSpec<'a> {
    id: &'a str,
    title: &'a str,
    y_label: &'a str,
    /// The values are log10 of the quantity.
    log: bool,
}

/// Samples of the window, thinned to at most `max`.
fn window(samples: &[Sample], t_lo: f64, t_hi: f64, max: usize) -> Vec<&Sample> {
    let a = samples.partition_point(|s| s.t_secs < t_lo);
    let b = samples.partition_point(|s| s.t_secs <= t_hi);
    let w = samples.get(a..b).unwrap_or(&[]);
    let stride = w.len().div_ceil(max.max(1)).max(1);
    let mut out: Vec<&Sample> = w.iter().step_by(stride).collect();
    if let (Some(last), Some(&kept)) = (w.last(), out.last())
        && !std::ptr::eq(last, kept)
    {
        out.push(last);
    }
    out
}

fn log10_clamped(v: f64) -> f64 {
    v.max(1e-12).log10()
}

/// Tick labels of a log10 axis: powers of ten when the view spans decades, values otherwise.
fn log_axis(mark: GridMark, range: &std::ops::RangeInclusive<f64>) -> String {
    let v = mark.value;
    if range.end() - range.start() >= 2.0 {
        if (v - v.round()).abs() < 1e-9 {
            format!("1e{}", v.round() as i64)
        } else {
            String::new()
        }
    } else {
        let x = 10f64.powf(v);
        if (0.01..1e4).contains(&x) {
            format!("{x:.3}")
        } else {
            format!("{x:.2e}")
        }
    }
}

/// Check boxes for the followers to plot, behind a name filter, as a virtual list: a frame
/// builds only the rows in view, whatever the swarm's size.
fn follower_picker(
    ui: &mut egui::Ui,
    names: &[&str],
    followers: &mut Vec<usize>,
    filter: &mut String,
) {
    let nf = names.len();
    ui.horizontal(|ui| {
        if ui
            .button(format!("first {}", nf.min(MAX_PLOTTED)))
            .clicked()
        {
            *followers = (0..nf.min(MAX_PLOTTED)).collect();
        }
        if ui.button("none").clicked() {
            followers.clear();
        }
    });
    ui.add(
        egui::TextEdit::singleline(filter)
            .hint_text("filter, e.g. F12")
            .desired_width(160.0),
    )
    .accessible_name("filter followers");
    ui.label(
        egui::RichText::new(format!("at most {MAX_PLOTTED} at once"))
            .small()
            .weak(),
    );
    super::widgets::filtered_follower_rows(ui, names, filter, PICKER_ROWS, |ui, i| {
        let mut on = followers.contains(&i);
        let enabled = on || followers.len() < MAX_PLOTTED;
        let name = names.get(i).copied().unwrap_or("?");
        let text = egui::RichText::new(name).color(theme::follower(i));
        if ui
            .add_enabled(enabled, egui::Checkbox::new(&mut on, text))
            .changed()
        {
            if on {
                followers.push(i);
                followers.sort_unstable();
            } else {
                followers.retain(|&j| j != i);
            }
        }
    });
}

/// The plot panel. `followers` are the indices drawn; `t_marker` is the scrubbed (or current) time.
/// Returns a time the user clicked in a plot (to scrub there).
#[allow(clippy::too_many_arguments)]
pub fn plots_ui(
    ui: &mut egui::Ui,
    run: &Run,
    cache: &mut PlotCache,
    settings: &mut PlotSettings,
    followers: &mut Vec<usize>,
    t_marker: f64,
    scrubbed: bool,
) -> Option<f64> {
    let sim = run.sim();
    let (m, nf) = (sim.dim(), sim.num_followers());
    let names: Vec<&str> = sim
        .scenario()
        .followers
        .iter()
        .map(|f| f.name.as_str())
        .collect();
    let summary = nf > SUMMARY_ABOVE;
    followers.retain(|&i| i < nf);

    ui.horizontal(|ui| {
        ui.selectable_value(&mut settings.tab, PlotTab::Overview, "Overview");
        ui.selectable_value(&mut settings.tab, PlotTab::E1, "e1 per coordinate (Fig. 4)");
        ui.selectable_value(&mut settings.tab, PlotTab::Effort, "Effort (Fig. 5)");
        ui.separator();
        ui.label("Window");
        for w in [TimeWindow::Last10, TimeWindow::Last30, TimeWindow::All] {
            ui.selectable_value(&mut settings.window, w, w.label());
        }
        ui.separator();
        ui.menu_button(format!("Followers ({} of {nf})", followers.len()), |ui| {
            follower_picker(ui, &names, followers, &mut cache.filter);
        });
        if matches!(settings.tab, PlotTab::Overview) {
            ui.separator();
            ui.selectable_value(
                &mut settings.hull,
                HullKind::Configuration,
                "hull distance in R^m",
            );
            ui.selectable_value(&mut settings.hull, HullKind::Position, "in position");
        }
    });

    let samples = run.recorder().samples();
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        ui.label("no samples yet");
        return None;
    };
    let t_hi_all = last.t_secs;
    let (t_lo, t_hi) = match settings.window.secs() {
        None => (first.t_secs, t_hi_all),
        Some(w) => {
            // Keep the scrubbed instant in view.
            let hi = if scrubbed {
                (t_marker + 0.5 * w).min(t_hi_all).max(t_marker)
            } else {
                t_hi_all
            };
            ((hi - w).max(first.t_secs), hi)
        }
    };
    let coords = metrics::coordinate_names(sim);
    let link = egui::Id::unique("plots_time_axis");
    let mut clicked_t = None;

    // The colour key, shared by every plot (per-plot legends would hide the curves).
    ui.horizontal_wrapped(|ui| {
        ui.label(egui::RichText::new("followers:").small().weak());
        for &i in followers.iter() {
            let name = names.get(i).copied().unwrap_or("?");
            ui.label(
                egui::RichText::new(format!("● {name}"))
                    .small()
                    .color(theme::follower(i)),
            );
        }
        if followers.is_empty() {
            ui.label(egui::RichText::new("none selected").small().weak());
        }
        if summary && !matches!(settings.tab, PlotTab::E1) {
            ui.label(
                egui::RichText::new(format!(
                    "· hull distance and effort over all {nf} followers: median, 90th percentile (orange), max (red)"
                ))
                .small()
                .weak(),
            );
        }
        ui.label(
            egui::RichText::new(
                "· grey line: the time shown in the 3D view · click a plot to look back there",
            )
            .small()
            .weak(),
        );
    });

    let series = |max: usize, f: &dyn Fn(&Sample, usize) -> f64, i: usize| -> PlotPoints<'static> {
        window(samples, t_lo, t_hi, max)
            .into_iter()
            .map(|s| [s.t_secs, f(s, i)])
            .filter(|p| p[1].is_finite())
            .collect()
    };
    let per_follower = |max: usize, f: &dyn Fn(&Sample, usize) -> f64| -> Vec<Curve> {
        followers
            .iter()
            .map(|&i| (theme::follower(i), series(max, f, i)))
            .collect()
    };
    // Swarm-wide median, 90th percentile and maximum (large swarms): three lines, whatever N.
    let quantile_colours = [
        ui.visuals().text_color(),
        egui::Color32::from_rgb(230, 160, 40),
        theme::BAD,
    ];
    let mut quantile_curves = |pick: &dyn Fn(&SampleSummary) -> Quantiles| -> Vec<Curve> {
        let win = window(samples, t_lo, t_hi, MAX_POINTS);
        let mut lines: [Vec<[f64; 2]>; 3] = Default::default();
        for s in &win {
            let q = pick(&cache.summary(s));
            for (line, v) in lines.iter_mut().zip(q) {
                if v.is_finite() {
                    line.push([s.t_secs, v]);
                }
            }
        }
        cache.prune(&win);
        quantile_colours
            .iter()
            .zip(lines)
            .map(|(&c, pts)| (c, PlotPoints::from(pts)))
            .collect()
    };
    let mut plot_box =
        |ui: &mut egui::Ui, spec: PlotSpec<'_>, size: egui::Vec2, curves: Vec<Curve>| {
            ui.vertical(|ui| {
                ui.horizontal(|ui| {
                    // Clear of the plot's vertical y-axis label.
                    ui.add_space(26.0);
                    ui.label(egui::RichText::new(spec.title).small().strong());
                });
                let mut plot = Plot::new(spec.id)
                    .width(size.x)
                    .height(size.y)
                    .link_axis(link, [true, false])
                    .link_cursor(link, [true, false])
                    .x_axis_label("t [s]")
                    .y_axis_label(spec.y_label)
                    .include_x(t_lo)
                    .include_x(t_hi)
                    .allow_scroll(false);
                if spec.log {
                    plot = plot.y_axis_formatter(log_axis);
                } else {
                    plot = plot.include_y(0.0);
                }
                let resp = plot.show(ui, |pui| {
                    for (colour, pts) in curves {
                        pui.line(Line::new("", pts).color(colour).width(1.5));
                    }
                    pui.vline(
                        VLine::new("", t_marker)
                            .color(egui::Color32::from_gray(140))
                            .width(1.0),
                    );
                });
                if resp.response.clicked()
                    && let Some(p) = resp.response.interact_pointer_pos()
                {
                    clicked_t = Some(resp.transform.value_from_position(p).x);
                }
            });
        };

    // Each plot box: title (~16 px) + plot; leave room for spacing.
    let avail = ui.available_size();
    let cell = |cols: usize, rows: usize| {
        egui::vec2(
            (avail.x / cols as f32 - 10.0).max(120.0),
            (avail.y / rows as f32 - 30.0).max(60.0),
        )
    };
    let force_spec = PlotSpec {
        id: "force",
        title: "‖force‖ per follower [N] (Fig. 5)",
        y_label: "‖τ_1..3‖ [N]",
        log: false,
    };
    let moment_spec = PlotSpec {
        id: "moment",
        title: "‖moment‖ per follower [N·m] (Fig. 5)",
        y_label: "‖τ_4..6‖ [N·m]",
        log: false,
    };
    let force = |s: &Sample, i: usize| s.force_norm.get(i).copied().unwrap_or(f64::NAN);
    let moment = |s: &Sample, i: usize| s.moment_norm.get(i).copied().unwrap_or(f64::NAN);
    match settings.tab {
        PlotTab::Overview => {
            let size = cell(2, 2);
            let e1n: PlotPoints<'static> = window(samples, t_lo, t_hi, MAX_POINTS)
                .into_iter()
                .map(|s| [s.t_secs, log10_clamped(s.e1_norm)])
                .collect();
            let hull_kind = settings.hull;
            let hull = if summary {
                quantile_curves(&|q: &SampleSummary| match hull_kind {
                    HullKind::Position => q.hull_position,
                    HullKind::Configuration => q.hull_configuration,
                })
            } else {
                per_follower(MAX_POINTS, &|s: &Sample, i| match hull_kind {
                    HullKind::Position => {
                        s.hull_distance_position.get(i).copied().unwrap_or(f64::NAN)
                    }
                    HullKind::Configuration => s
                        .hull_distance_configuration
                        .get(i)
                        .copied()
                        .unwrap_or(f64::NAN),
                })
            };
            let hull_spec = PlotSpec {
                id: "hull",
                title: match hull_kind {
                    HullKind::Position => "distance to the leaders' hull, position [m]",
                    HullKind::Configuration => {
                        "distance to the leaders' hull in R^m (configuration)"
                    }
                },
                y_label: "distance",
                log: false,
            };
            let e1_spec = PlotSpec {
                id: "e1_norm",
                title: "‖E1‖ over all followers (log scale)",
                y_label: "log10 ‖E1‖",
                log: true,
            };
            let text = ui.visuals().text_color();
            ui.horizontal(|ui| {
                plot_box(ui, e1_spec, size, vec![(text, e1n)]);
                plot_box(ui, hull_spec, size, hull);
            });
            ui.horizontal(|ui| {
                let (f, mo) = if summary {
                    (
                        quantile_curves(&|q: &SampleSummary| q.force),
                        quantile_curves(&|q: &SampleSummary| q.moment),
                    )
                } else {
                    (
                        per_follower(MAX_POINTS, &force),
                        per_follower(MAX_POINTS, &moment),
                    )
                };
                plot_box(ui, force_spec, size, f);
                if m > 3 {
                    plot_box(ui, moment_spec, size, mo);
                } else {
                    ui.label(egui::RichText::new("no moments: m ≤ 3").weak());
                }
            });
        }
        PlotTab::E1 => {
            let cols = m.clamp(1, 3);
            let rows = m.div_ceil(cols).max(1);
            let size = cell(cols, rows);
            for r in 0..rows {
                ui.horizontal(|ui| {
                    for k in (r * cols..(r + 1) * cols).filter(|&k| k < m) {
                        let c = coords.get(k).copied().unwrap_or("?");
                        let (id, title, y) = (
                            format!("e1_{k}"),
                            format!("e1, {c} (Fig. 4)"),
                            format!("e1 {c}"),
                        );
                        let spec = PlotSpec {
                            id: &id,
                            title: &title,
                            y_label: &y,
                            log: false,
                        };
                        let curves = per_follower(MAX_POINTS_GRID, &|s: &Sample, i| {
                            s.e1.get(i * m + k).copied().unwrap_or(f64::NAN)
                        });
                        plot_box(ui, spec, size, curves);
                    }
                });
            }
        }
        PlotTab::Effort => {
            let size = if m > 3 { cell(2, 1) } else { cell(1, 1) };
            ui.horizontal(|ui| {
                let (f, mo) = if summary {
                    (
                        quantile_curves(&|q: &SampleSummary| q.force),
                        quantile_curves(&|q: &SampleSummary| q.moment),
                    )
                } else {
                    (
                        per_follower(MAX_POINTS, &force),
                        per_follower(MAX_POINTS, &moment),
                    )
                };
                plot_box(ui, force_spec, size, f);
                if m > 3 {
                    plot_box(ui, moment_spec, size, mo);
                }
            });
        }
    }
    clicked_t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn windows_are_thinned_and_keep_the_last_sample() {
        // A window is never longer than asked and ends on the newest sample inside it.
        let s = presets::get("demo-2d").expect("preset");
        let mut run = Run::new(&s, 4 << 20).expect("valid");
        for _ in 0..3000 {
            run.step().expect("steps");
        }
        let samples = run.recorder().samples();
        let w = window(samples, 0.0, 100.0, 50);
        assert!(w.len() <= 51);
        assert_eq!(w.last().map(|s| s.t_secs), samples.last().map(|s| s.t_secs));
        assert!(window(samples, 50.0, 60.0, 50).is_empty());
    }

    #[test]
    fn quantiles_are_median_p90_and_max_of_the_finite_values() {
        // 0..=100 shuffled with a NaN: median 50, 90th percentile 90, max 100; nothing finite: NaN.
        let mut v: Vec<f64> = (0..=100).map(|k| ((k * 37) % 101) as f64).collect();
        v.push(f64::NAN);
        let mut scratch = Vec::new();
        assert_eq!(quantiles(&v, &mut scratch), [50.0, 90.0, 100.0]);
        assert!(
            quantiles(&[f64::NAN], &mut scratch)
                .iter()
                .all(|q| q.is_nan())
        );
    }
}
