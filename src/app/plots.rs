//! Time-series plots linked to simulation time: e1 per coordinate (the paper's Fig. 4), ‖E1‖ on
//! a log scale, hull distance per follower, and ‖force‖ / ‖moment‖ (Fig. 5). Each line is thinned
//! to a fixed number of points and at most [`MAX_PLOTTED`] followers are drawn. Above
//! [`SUMMARY_ABOVE`] followers the hull-distance and effort plots show the swarm's median, 90th
//! percentile and maximum instead of per-follower lines (memoised per sample in [`PlotCache`]),
//! so the number of lines never grows with the swarm.

mod axes;
pub mod e2;
pub mod effort;
mod swarm;

use super::theme;
use crate::sim::Run;
use crate::sim::metrics::{self, Sample};
pub(super) use axes::log10_clamped;
use axes::{log_axis, log_grid, time_grid, time_label, value_grid};
use egui_plot::{Line, Plot, PlotPoints, VLine};
use serde::{Deserialize, Serialize};

/// Most followers drawn at once.
pub const MAX_PLOTTED: usize = 20;
/// Points per line.
pub(super) const MAX_POINTS: usize = 800;
/// Points per line in the e1 grid (m plots at once).
const MAX_POINTS_GRID: usize = 400;
/// Above this many followers the hull and effort plots show percentiles over all followers.
pub const SUMMARY_ABOVE: usize = 50;
/// Rows of the follower picker shown at once (a virtual list: only visible rows are built).
const PICKER_ROWS: f32 = 14.0;

pub use swarm::PlotCache;
use swarm::{Quantiles, SampleSummary};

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
    /// ‖e1_i‖ and the filtered error ‖e2_i‖ = ‖ė1_i + α1 e1_i‖ per follower (eqs. 3–5).
    E2,
    /// ‖force‖ and ‖moment‖ (Fig. 5).
    Effort,
    /// Compare mode: ‖E1‖, hull distance and effort, one colour per variant.
    Compare,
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
pub(super) type Curve = (egui::Color32, PlotPoints<'static>);

/// What a plot box shows.
pub(super) struct PlotSpec<'a> {
    pub id: &'a str,
    pub title: &'a str,
    pub y_label: &'a str,
    /// The values are log10 of the quantity.
    pub log: bool,
}

/// The time axis every plot of a tab shares: the window, the marker, the link id.
pub(super) struct TimeAxis {
    pub t_lo: f64,
    pub t_hi: f64,
    pub t_marker: f64,
    pub link: egui::Id,
}

/// One plot box: a small title above a plot of `curves` on the shared time axis. Returns the
/// time clicked, if any.
pub(super) fn plot_box(
    ui: &mut egui::Ui,
    axis: &TimeAxis,
    spec: PlotSpec<'_>,
    size: egui::Vec2,
    curves: Vec<Curve>,
) -> Option<f64> {
    ui.vertical(|ui| {
        ui.horizontal(|ui| {
            // Clear of the plot's vertical y-axis label.
            ui.add_space(26.0);
            ui.label(egui::RichText::new(spec.title).small().strong());
        });
        let mut plot = Plot::new(spec.id)
            .width(size.x)
            .height(size.y)
            // Cursors are linked; axes are not: egui_plot 0.38's `link_axis(.., [true, false])`
            // also disturbed the y bounds of linked plots (a force plot showed values ~37× too
            // small under another plot's log labels). Every plot includes the same window, so
            // their time axes agree anyway.
            .link_cursor(axis.link, [true, false])
            .x_axis_label("t [s]")
            .x_grid_spacer(time_grid)
            .x_axis_formatter(time_label)
            // Room for 4-digit tick labels from the first frame (egui_plot widens the axis only a
            // frame after labels overflowed, and a slowly drawn browser tab showed clipped values).
            .y_axis_min_width(44.0)
            .y_axis_label(spec.y_label)
            .include_x(axis.t_lo)
            .include_x(axis.t_hi)
            .allow_scroll(false);
        if spec.log {
            plot = plot.y_grid_spacer(log_grid).y_axis_formatter(log_axis);
        } else {
            plot = plot
                .include_y(0.0)
                .y_grid_spacer(value_grid)
                .y_axis_formatter(time_label);
        }
        let resp = plot.show(ui, |pui| {
            for (colour, pts) in curves {
                pui.line(Line::new("", pts).color(colour).width(1.5));
            }
            pui.vline(
                VLine::new("", axis.t_marker)
                    .color(egui::Color32::from_gray(140))
                    .width(1.0),
            );
        });
        if resp.response.clicked()
            && let Some(p) = resp.response.interact_pointer_pos()
        {
            return Some(resp.transform.value_from_position(p).x);
        }
        None
    })
    .inner
}

/// The shown time range `(t_lo, t_hi)` for history from `first` to `last` [s]: the window ends at
/// the present, or keeps a scrubbed instant in view.
pub(super) fn time_range(
    window: TimeWindow,
    first: f64,
    last: f64,
    t_marker: f64,
    scrubbed: bool,
) -> (f64, f64) {
    match window.secs() {
        None => (first, last),
        Some(w) => {
            let hi = if scrubbed {
                (t_marker + 0.5 * w).min(last).max(t_marker)
            } else {
                last
            };
            ((hi - w).max(first), hi)
        }
    }
}

/// Samples of the window, thinned to at most `max`.
pub(super) fn window(samples: &[Sample], t_lo: f64, t_hi: f64, max: usize) -> Vec<&Sample> {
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
    compare: &[super::compare::Series<'_>],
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

    if compare.is_empty() && settings.tab == PlotTab::Compare {
        settings.tab = PlotTab::Overview;
    }
    // Wrapped: one row wider than the panel would widen it past the window's edge.
    ui.horizontal_wrapped(|ui| {
        if !compare.is_empty() {
            ui.selectable_value(&mut settings.tab, PlotTab::Compare, "Compare");
        }
        ui.selectable_value(&mut settings.tab, PlotTab::Overview, "Overview");
        ui.selectable_value(&mut settings.tab, PlotTab::E1, "e1 per coordinate (Fig. 4)");
        ui.selectable_value(&mut settings.tab, PlotTab::E2, "e1 and e2");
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
        if matches!(settings.tab, PlotTab::Overview | PlotTab::Compare) {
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
    let (t_lo, t_hi) = time_range(
        settings.window,
        first.t_secs,
        last.t_secs,
        t_marker,
        scrubbed,
    );
    let coords = metrics::coordinate_names(sim);
    let link = egui::Id::unique("plots_time_axis");
    let mut clicked_t = None;

    let axis = TimeAxis {
        t_lo,
        t_hi,
        t_marker,
        link,
    };
    if settings.tab == PlotTab::Compare {
        return super::compare::plots::overlay(ui, compare, &axis, settings.hull);
    }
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
        if summary && !matches!(settings.tab, PlotTab::E1 | PlotTab::E2) {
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
            if let Some(t) = self::plot_box(ui, &axis, spec, size, curves) {
                clicked_t = Some(t);
            }
        };

    if settings.tab == PlotTab::Effort && !summary && effort::any_actuator(run, followers) {
        // Above the plots and before their size is taken, so the panel does not grow every frame.
        let sat = effort::saturation_line(run, followers).unwrap_or_default();
        ui.label(
            egui::RichText::new(format!(
                "solid: effort applied by the actuator · faded: commanded by the law   {sat}"
            ))
            .small(),
        );
    }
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
                y_label: "‖E1‖",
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
        PlotTab::E2 => {
            let size = cell(2, 1);
            let e1_spec = PlotSpec {
                id: "e1_follower",
                title: "‖e1,i‖ per follower, eq. (3) (log scale)",
                y_label: "‖e1,i‖",
                log: true,
            };
            let e2_spec = PlotSpec {
                id: "e2_follower",
                title: "‖e2,i‖ = ‖ė1,i + α1 e1,i‖ per follower (log scale)",
                y_label: "‖e2,i‖",
                log: true,
            };
            // NaN (no such follower, or a law without α1) is left out, not drawn at the floor.
            let log = |v: f64| {
                if v.is_finite() {
                    log10_clamped(v)
                } else {
                    f64::NAN
                }
            };
            let e1 = per_follower(MAX_POINTS, &|s: &Sample, i| {
                s.e1.get(i * m..(i + 1) * m)
                    .map_or(f64::NAN, |e| log(metrics::norm(e)))
            });
            let e2 = per_follower(MAX_POINTS, &|s: &Sample, i| log(e2::e2_norm(sim, s, i)));
            ui.horizontal(|ui| {
                plot_box(ui, e1_spec, size, e1);
                plot_box(ui, e2_spec, size, e2);
            });
        }
        PlotTab::Compare => {}
        PlotTab::Effort => {
            let actuated = !summary && effort::any_actuator(run, followers);
            let size = if m > 3 { cell(2, 1) } else { cell(1, 1) };
            ui.horizontal(|ui| {
                let (f, mo) = if summary {
                    (
                        quantile_curves(&|q: &SampleSummary| q.force),
                        quantile_curves(&|q: &SampleSummary| q.moment),
                    )
                } else if actuated {
                    let series = effort::effort_series(run, followers, t_lo, t_hi, MAX_POINTS);
                    effort::curves(series, run)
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
}
