//! Time-series plots linked to simulation time: e1 per coordinate (the paper's Fig. 4), ‖E1‖ on
//! a log scale, hull distance per follower, and ‖force‖ / ‖moment‖ (Fig. 5). Each line is thinned
//! to a fixed number of points and at most [`MAX_PLOTTED`] followers are drawn. Above
//! [`SUMMARY_ABOVE`] followers the hull-distance and effort plots show the swarm's median, 90th
//! percentile and maximum instead of per-follower lines (memoised per sample in [`PlotCache`]),
//! so the number of lines never grows with the swarm.

pub mod e2;
pub mod effort;

use super::theme;
use crate::sim::Run;
use crate::sim::metrics::{self, Sample};
use egui_plot::{GridInput, GridMark, Line, Plot, PlotPoints, VLine};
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

pub(super) fn log10_clamped(v: f64) -> f64 {
    v.max(1e-12).log10()
}

/// Grid marks of a log10 axis: every decade (every k-th over more than 14 of them), and when
/// the view spans less than three decades also 2…9 × 10ⁿ (thin lines, labelled 2× and 5× only
/// when there is room). egui_plot's default spacer would put marks at 10^0.1 steps.
pub(super) fn log_grid(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || hi - lo > 1e3 {
        return Vec::new();
    }
    let span = hi - lo;
    let step = if span > 14.0 {
        (span / 7.0).ceil()
    } else {
        1.0
    };
    let mut marks: Vec<GridMark> = ((lo / step).ceil() as i64..=(hi / step).floor() as i64)
        .map(|k| GridMark {
            value: k as f64 * step,
            step_size: step,
        })
        .collect();
    if span < 3.0 {
        for e in lo.floor() as i64..=hi.ceil() as i64 {
            for m in 2..=9 {
                let v = e as f64 + f64::from(m).log10();
                if (lo..=hi).contains(&v) {
                    marks.push(GridMark {
                        value: v,
                        step_size: 0.1,
                    });
                }
            }
        }
    }
    marks
}

/// Pixels between labelled time ticks at least (egui_plot fades x labels in from 60 to 80 px).
const TIME_LABEL_PX: f64 = 85.0;
/// Pixels between labelled ticks of a linear y axis at least (egui_plot: y labels from 20 to 30 px).
const VALUE_LABEL_PX: f64 = 32.0;

/// Grid marks on a 1–2–5 ladder: labelled steps at least `label_px` apart, thin lines in between.
/// egui_plot's default spacer steps by powers of ten only, so a narrow plot labelled nothing but 0
/// (a few seconds over 400 px on the time axis; 0…630 N over 90 px on the force axis).
fn ladder_grid(input: GridInput, label_px: f64) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    // `base_step_size` is the value spanned by 8 px (the plot's minimum grid spacing).
    let per_px = input.base_step_size / 8.0;
    if !(lo.is_finite() && hi.is_finite() && per_px > 0.0) || hi <= lo {
        return Vec::new();
    }
    let want = label_px * per_px;
    let mut decade = 10f64.powf(want.log10().floor());
    let (major, parts) = loop {
        if let Some(&(m, parts)) = [(1.0, 5.0), (2.0, 4.0), (5.0, 5.0)]
            .iter()
            .find(|(m, _)| m * decade >= want)
        {
            break (m * decade, parts);
        }
        decade *= 10.0;
    };
    let minor = major / parts;
    if (hi - lo) / minor > 10_000.0 {
        return Vec::new();
    }
    // Only marks inside the bounds: egui_plot draws the label of a mark outside them beyond the
    // plot's edge, over whatever widget is there.
    ((lo / minor).ceil() as i64..=(hi / minor).floor() as i64)
        .map(|k| {
            let major_mark = k.rem_euclid(parts as i64) == 0;
            GridMark {
                value: k as f64 * minor,
                step_size: if major_mark { major } else { minor },
            }
        })
        .collect()
}

/// The time axis's marks (see [`ladder_grid`]).
pub(super) fn time_grid(input: GridInput) -> Vec<GridMark> {
    ladder_grid(input, TIME_LABEL_PX)
}

/// A linear y axis's marks (see [`ladder_grid`]).
pub(super) fn value_grid(input: GridInput) -> Vec<GridMark> {
    ladder_grid(input, VALUE_LABEL_PX)
}

/// Tick label of the time axis and of linear y axes: as many decimals as the mark's step needs (0.5 s steps read
/// 0.5, 1.0, …; egui_plot's default rounds them by the step's nearest power of ten, so 0.5
/// printed as "0" and 1.5 as "2").
pub(super) fn time_label(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let step = mark.step_size.abs();
    if step > 0.0 && step < 1e-3 {
        // Tiny ranges (hull distances of 1e-10 once contained): "0.000000000" for every mark
        // says nothing, a mantissa and exponent do.
        return if mark.value.abs() < 0.5 * step {
            "0".to_owned()
        } else {
            format!("{:.1e}", mark.value)
        };
    }
    let decimals = if step >= 1.0 || step == 0.0 {
        0
    } else {
        (-step.log10().floor()).clamp(0.0, 9.0) as usize
    };
    format!("{:.*}", decimals, mark.value)
}

/// Tick label of a log10 axis at `mark` (see [`log_grid`]): 10ⁿ at decades, 2×10ⁿ and 5×10ⁿ
/// between them, nothing elsewhere.
pub(super) fn log_axis(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let v = mark.value;
    let e = v.round();
    if (v - e).abs() < 1e-9 {
        return crate::ticks::decade_label(e as i32);
    }
    let e0 = v.floor();
    let mantissa = 10f64.powf(v - e0);
    let k = mantissa.round();
    if (mantissa - k).abs() < 1e-6 && (k == 2.0 || k == 5.0) {
        format!("{k}×{}", crate::ticks::decade_label(e0 as i32))
    } else {
        String::new()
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
    ui.horizontal(|ui| {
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

    #[test]
    fn time_axes_label_a_1_2_5_ladder_at_least_85_px_apart() {
        // 7.75 s over 400 px (the browser's layout that labelled only "0"): 1 s is 52 px, so the
        // labelled step is 2 s (103 px), with thin lines every 0.5 s.
        let per_px = 7.75 / 400.0;
        let marks = time_grid(GridInput {
            bounds: (0.0, 7.75),
            base_step_size: 8.0 * per_px,
        });
        let labelled: Vec<f64> = marks
            .iter()
            .filter(|m| m.step_size / per_px >= TIME_LABEL_PX)
            .map(|m| m.value)
            .collect();
        assert_eq!(labelled, [0.0, 2.0, 4.0, 6.0]);
        // Nothing outside the bounds (egui_plot would draw its label beyond the plot's edge).
        assert!(marks.iter().all(|m| (0.0..=7.75).contains(&m.value)));
        // 2 s over 400 px: 0.5 s steps, labelled with their decimal.
        let marks = time_grid(GridInput {
            bounds: (0.0, 2.0),
            base_step_size: 8.0 * 2.0 / 400.0,
        });
        let r = 0.0..=2.0;
        let texts: Vec<String> = marks
            .iter()
            .filter(|m| m.step_size >= 0.5)
            .map(|m| time_label(*m, &r))
            .collect();
        assert_eq!(texts, ["0.0", "0.5", "1.0", "1.5", "2.0"]);
        assert!(marks.iter().any(|m| (m.value - 0.5).abs() < 1e-12));
        // Unlabelled marks are closer than egui_plot's 60 px label threshold.
        assert!(
            marks
                .iter()
                .filter(|m| m.step_size / per_px < TIME_LABEL_PX)
                .all(|m| m.step_size / per_px < 60.0)
        );
        // An hour over 1,000 px: 500 s steps (139 px).
        let per_px = 3600.0 / 1000.0;
        let marks = time_grid(GridInput {
            bounds: (0.0, 3600.0),
            base_step_size: 8.0 * per_px,
        });
        let first_labelled = marks
            .iter()
            .filter(|m| m.step_size / per_px >= TIME_LABEL_PX)
            .map(|m| m.value)
            .nth(1);
        assert_eq!(first_labelled, Some(500.0));
    }

    #[test]
    fn linear_y_axes_label_more_than_zero() {
        // 0…630 N over 90 px (a force plot): labels at 0 and 500, 1–2–5 steps ≥ 32 px apart.
        let per_px = 630.0 / 90.0;
        let marks = value_grid(GridInput {
            bounds: (0.0, 630.0),
            base_step_size: 8.0 * per_px,
        });
        let labelled: Vec<f64> = marks
            .iter()
            .filter(|m| m.step_size / per_px >= VALUE_LABEL_PX)
            .map(|m| m.value)
            .collect();
        assert_eq!(labelled, [0.0, 500.0]);
        let r = 0.0..=630.0;
        assert_eq!(time_label(marks[5], &r), "500");
        // 0…1.2e-10 (hull distances once contained): distinct labels, not "0.000000000" twice.
        let per_px = 1.2e-10 / 90.0;
        let marks = value_grid(GridInput {
            bounds: (0.0, 1.2e-10),
            base_step_size: 8.0 * per_px,
        });
        let r = 0.0..=1.2e-10;
        let texts: Vec<String> = marks
            .iter()
            .filter(|m| m.step_size / per_px >= VALUE_LABEL_PX)
            .map(|m| time_label(*m, &r))
            .collect();
        assert_eq!(texts, ["0", "5.0e-11", "1.0e-10"]);
    }

    #[test]
    fn log_axes_are_labelled_at_decades_not_at_tenth_decades() {
        // Seven decades: a mark (and a 10ⁿ label) at every decade and nothing in between.
        let marks = log_grid(GridInput {
            bounds: (-6.3, 1.2),
            base_step_size: 0.01,
        });
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, (-6..=1).map(f64::from).collect::<Vec<_>>());
        let r = -6.3..=1.2;
        let labels: Vec<String> = marks.iter().map(|m| log_axis(*m, &r)).collect();
        assert_eq!(labels[0], "10⁻⁶");
        assert_eq!(labels[6], "10⁰");
        assert_eq!(labels[7], "10¹");
        // Less than a decade and a half: 2× and 5× ticks are labelled, 3×, 4×, … are not.
        let marks = log_grid(GridInput {
            bounds: (-1.1, 0.2),
            base_step_size: 0.001,
        });
        let r = -1.1..=0.2;
        let labelled: Vec<String> = marks
            .iter()
            .map(|m| log_axis(*m, &r))
            .filter(|l| !l.is_empty())
            .collect();
        for want in ["10⁻¹", "10⁰", "2×10⁻¹", "5×10⁻¹"] {
            assert!(labelled.iter().any(|l| l == want), "{want} in {labelled:?}");
        }
        assert!(!labelled.iter().any(|l| l.starts_with('3')), "{labelled:?}");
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
