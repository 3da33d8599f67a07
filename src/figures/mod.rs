//! Figures of a run, after the paper's Figs. 2–5: top and front views with the projection of
//! the leaders' convex hull at labelled instants (Figs. 2, 3, [`plane`]), the containment errors
//! e₁ per coordinate (Fig. 4) and the control effort (Fig. 5) ([`time`]); plus
//! [`time_series_figure`], the generic "several coloured lines against time" figure other
//! commands reuse. Pure code that builds for wasm32 too: the app draws the same SVGs in the
//! browser as the CLI writes (`containment::cli::figures` adds PDF, PNG and the files).
//!
//! Data flow: a [`FigureData`] (from a live run or read back from trajectory.csv, [`data`]) is
//! drawn with plotters' SVG backend into a string. Layout is in CSS pixels (1/96 in) with fonts
//! and line widths fixed in physical units, so a narrower `--figure-size` shrinks the plots, not
//! the text. plotters only knows whole pixels, so everything is drawn on a canvas [`SUB`] times
//! finer and the root `viewBox` scales it back: geometry lands on 1/20 px and zoomed-in paths are
//! smooth. Series are thinned so files stay small for long runs: time series keep per-column
//! extremes, paths are simplified to well under a pixel and strided to at most [`MAX_POINTS`]
//! points. Non-finite values are skipped. Follower `i` has the same colour (from
//! [`crate::palette`]) in all figures and in the app.

pub mod data;
mod legend;
mod plane;
mod time;

pub use crate::palette::follower_rgb;
pub use data::{FigureData, FigureSample};
use legend::{
    Key, follower_keys, legend_column, legend_column_width, legend_row, legend_row_height,
};
use plane::{fig2, fig3};
pub use time::{Series, TimeSeriesFigure, YAxis, time_series_figure};
use time::{coordinate_time_figure, fig4, fig5};

use crate::palette;
use crate::sim::hull::hull_2d;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A figure's physical size; the height defaults per figure (¾ of the width, taller for a Fig. 4
/// with many panels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureSize {
    /// Width [CSS px, 1/96 in] (default: 800, i.e. 8.33 in).
    pub width_px: f64,
    /// Height [CSS px] (default: none, chosen per figure).
    pub height_px: Option<f64>,
}

impl Default for FigureSize {
    fn default() -> Self {
        Self {
            width_px: 800.0,
            height_px: None,
        }
    }
}

/// Most points per drawn series.
pub const MAX_POINTS: usize = 2000;
/// File stems of Figs. 2–5, in order.
pub const FIGURE_STEMS: [&str; 4] = ["fig2_top", "fig3_front", "fig4_errors", "fig5_effort"];
/// Canvas units per CSS pixel: plotters rounds every coordinate to a whole unit, i.e. 1/20 px.
pub const SUB: i32 = 20;
/// Followers named in a legend; the rest are summarised as "+N more".
const LEGEND_MAX: usize = 10;
/// Below this width [px] the legend of Figs. 2 and 3 moves from a right-hand column to rows on top.
const NARROW_PX: f64 = 600.0;
/// Height of the title band [px].
const TITLE_H: f64 = 34.0;
/// Height of one row of a legend [px].
const LEGEND_ROW_H: f64 = 22.0;
/// Smallest height of one panel row of Fig. 4 when the height is not given [px].
const FIG4_ROW_H: f64 = 200.0;

/// Font families in order: the shipped font first (the PDF and PNG use only it).
const FONT: &str = "Noto Sans, DejaVu Sans, sans-serif";
/// Font sizes [pt], the same in every figure.
const TITLE_PT: f64 = 12.0;
const DESC_PT: f64 = 10.0;
const TICK_PT: f64 = 9.0;
const LEGEND_PT: f64 = 9.0;
const NOTE_PT: f64 = 8.5;

const LEADER_GREY: RGBColor = rgb(palette::LEADER_RGB);
const HULL_BLACK: RGBColor = rgb(palette::HULL_RGB);
const GRID_GREY: RGBColor = RGBColor(228, 228, 228);
const BAND_GREY: RGBColor = RGBColor(232, 232, 232);
const AXIS_GREY: RGBColor = RGBColor(90, 90, 90);

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Res<T = ()> = Result<T, DrawingAreaErrorKind<std::io::Error>>;
type LinChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

const fn rgb([r, g, b]: [u8; 3]) -> RGBColor {
    RGBColor(r, g, b)
}

/// CSS pixels to canvas units.
fn u(px: f64) -> i32 {
    (px * f64::from(SUB)).round() as i32
}

/// A line width [px] in canvas units (never 0, which plotters would not draw).
fn uw(px: f64) -> u32 {
    u(px).max(1) as u32
}

/// plotters' font size for `pt` points on the canvas (its SVG backend writes size / 1.24).
fn font_size(pt: f64) -> f64 {
    pt * PX_PER_PT * f64::from(SUB) * 1.24
}

/// CSS pixels per point.
const PX_PER_PT: f64 = 96.0 / 72.0;

/// The canvas of one figure [canvas units].
#[derive(Clone, Copy, Debug)]
struct Page {
    w: i32,
    h: i32,
}

impl Page {
    fn new(width_px: f64, height_px: f64) -> Self {
        Self {
            w: u(width_px).max(1),
            h: u(height_px).max(1),
        }
    }

    fn dim(self) -> (u32, u32) {
        (self.w as u32, self.h as u32)
    }
}

/// The SVG's root with its physical size in points (the viewBox keeps the canvas units).
fn finish_svg(svg: String, page: Page) -> String {
    let (cw, ch) = page.dim();
    let plotters_root = format!("<svg width=\"{cw}\" height=\"{ch}\" ");
    let pt = |units: u32| {
        let s = format!("{:.3}", f64::from(units) / f64::from(SUB) / PX_PER_PT);
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    };
    let root = format!("<svg width=\"{}pt\" height=\"{}pt\" ", pt(cw), pt(ch));
    match svg.strip_prefix(&plotters_root) {
        Some(rest) => root + rest,
        // plotters always starts so; were it not to, the figure is still valid, only unscaled.
        None => svg,
    }
}

/// The SVG text of Figs. 2–5 of a live run at the default size, paired with their file stems:
/// exactly what `containment run` writes for it (the app's and the browser's figure export).
pub fn render_run(run: &crate::sim::Run) -> Vec<(&'static str, anyhow::Result<String>)> {
    render_all(&FigureData::from_run(run), &FigureSize::default())
}

/// The SVG text of Figs. 2–5, paired with their file stems ([`FIGURE_STEMS`] order).
pub fn render_all(
    data: &FigureData,
    size: &FigureSize,
) -> Vec<(&'static str, anyhow::Result<String>)> {
    (0..FIGURE_STEMS.len())
        .map(|k| render_figure(data, size, k))
        .collect()
}

/// The SVG text of figure `k` of [`FIGURE_STEMS`] (0 is Fig. 2), paired with its file stem; the
/// figures are independent, so a caller with threads may draw them side by side.
pub fn render_figure(
    data: &FigureData,
    size: &FigureSize,
    k: usize,
) -> (&'static str, anyhow::Result<String>) {
    type Render = fn(&Fig, &mut String) -> Res<Page>;
    let figures: [Render; 4] = [fig2, fig3, fig4, fig5];
    let (Some(&stem), Some(render)) = (FIGURE_STEMS.get(k), figures.get(k)) else {
        return ("", Err(anyhow::anyhow!("there is no figure #{k}")));
    };
    let mut svg = String::new();
    let result = render(&Fig::new(data, *size), &mut svg)
        .map(|page| finish_svg(svg, page))
        .map_err(|e| anyhow::anyhow!("drawing {stem}: {e}"));
    (stem, result)
}

// ---------------------------------------------------------------------------------------------
// Data

/// A configuration coordinate as labelled on an axis.
struct Coord {
    /// e.g. "x (surge)", "roll φ", "q1".
    label: String,
    /// "m", "rad" or "".
    unit: &'static str,
}

impl Coord {
    fn new(name: &str, m: usize) -> Self {
        let (label, unit) = match name {
            "x" if m >= 3 => ("x (surge)", "m"),
            "y" if m >= 3 => ("y (sway)", "m"),
            "z" => ("z (heave)", "m"),
            "x" | "y" => (name, "m"),
            "roll" => ("roll φ", "rad"),
            "pitch" => ("pitch θ", "rad"),
            "yaw" => ("yaw ψ", "rad"),
            n if n.starts_with('q') => (n, "rad"),
            n => (n, ""),
        };
        Self {
            label: label.to_string(),
            unit,
        }
    }

    /// Axis description with the unit, e.g. "x (surge) [m]".
    fn axis(&self) -> String {
        with_unit(&self.label, self.unit)
    }
}

fn with_unit(label: &str, unit: &str) -> String {
    if unit.is_empty() {
        label.to_string()
    } else {
        format!("{label} [{unit}]")
    }
}

/// What the figures need, with the layout choices that follow from it.
struct Fig<'a> {
    s: &'a [FigureSample],
    m: usize,
    nf: usize,
    nl: usize,
    coords: Vec<Coord>,
    followers: &'a [String],
    /// Joint-space scenario (τ is a joint torque [N·m]).
    joint: bool,
    /// Recorded time span [s] (never empty).
    t_range: (f64, f64),
    /// Sample indices of the labelled instants of Figs. 2 and 3.
    instants: Vec<usize>,
    size: FigureSize,
}

impl<'a> Fig<'a> {
    fn new(d: &'a FigureData, size: FigureSize) -> Self {
        let s = &d.samples[..];
        let (m, nf, nl) = (d.coordinates.len(), d.followers.len(), d.leaders.len());
        let coords: Vec<Coord> = d.coordinates.iter().map(|n| Coord::new(n, m)).collect();
        let joint = d.coordinates.first().is_some_and(|n| n.starts_with('q'));
        let times: Vec<f64> = s
            .iter()
            .map(|x| x.t_secs)
            .filter(|t| t.is_finite())
            .collect();
        let (t0, t1) = match (times.first(), times.last()) {
            (Some(&a), Some(&b)) => (a, b),
            _ => (0.0, 0.0),
        };
        let t_range = if t1 > t0 { (t0, t1) } else { (t0, t0 + 1.0) };
        let instants = pick_instants(s, t0, t1);
        Self {
            s,
            m,
            nf,
            nl,
            coords,
            followers: &d.followers,
            joint,
            t_range,
            instants,
            size,
        }
    }

    /// The page of a figure whose natural height is `natural_px` when no height was asked for.
    fn page(&self, natural_px: f64) -> Page {
        Page::new(
            self.size.width_px,
            self.size.height_px.unwrap_or(natural_px),
        )
    }

    /// The page of a figure with the default ¾ aspect ratio.
    fn default_page(&self) -> Page {
        self.page(self.size.width_px * 0.75)
    }

    fn follower(&self, s: &FigureSample, i: usize, c: usize) -> f64 {
        s.follower_q
            .get(i * self.m + c)
            .copied()
            .unwrap_or(f64::NAN)
    }

    fn leader(&self, s: &FigureSample, l: usize, c: usize) -> f64 {
        s.leader_q.get(l * self.m + c).copied().unwrap_or(f64::NAN)
    }

    fn equilibrium(&self, s: &FigureSample, i: usize, c: usize) -> f64 {
        s.equilibrium_q
            .get(i * self.m + c)
            .copied()
            .unwrap_or(f64::NAN)
    }

    fn e1(&self, s: &FigureSample, i: usize, c: usize) -> f64 {
        s.e1.get(i * self.m + c).copied().unwrap_or(f64::NAN)
    }

    fn e1_follower_norm(&self, s: &FigureSample, i: usize) -> f64 {
        match s.e1.get(i * self.m..(i + 1) * self.m) {
            Some(v) => v.iter().map(|x| x * x).sum::<f64>().sqrt(),
            None => f64::NAN,
        }
    }

    /// `(t, value(sample))` over the whole run, non-finite points dropped.
    fn series(&self, value: impl Fn(&FigureSample) -> f64) -> Vec<(f64, f64)> {
        finite(self.s.iter().map(|s| (s.t_secs, value(s))))
    }

    /// Path `(value_a, value_b)` over the run, non-finite points dropped.
    fn path(&self, value: impl Fn(&FigureSample) -> (f64, f64)) -> Vec<(f64, f64)> {
        finite(self.s.iter().map(value))
    }
}

/// 4–6 instants evenly over `[t0, t1]`: a round step when one fits, else an even split.
fn pick_instants(s: &[FigureSample], t0: f64, t1: f64) -> Vec<usize> {
    if s.is_empty() {
        return vec![];
    }
    let span = t1 - t0;
    if span.is_nan() || span <= 0.0 {
        return vec![0];
    }
    let mut times = Vec::new();
    let decade = 10f64.powf((span / 4.0).log10().floor() - 1.0);
    'search: for scale in [1.0, 10.0, 100.0] {
        for mantissa in [7.5, 5.0, 3.0, 2.5, 2.0, 1.5, 1.0] {
            let step = mantissa * scale * decade;
            let n = (span / step + 1e-9).floor() as usize;
            if (4..=5).contains(&n) && n as f64 * step >= 0.9 * span {
                times = (0..=n).map(|k| t0 + k as f64 * step).collect();
                break 'search;
            }
        }
    }
    if times.is_empty() {
        times = (0..5).map(|k| t0 + span * k as f64 / 4.0).collect();
    }
    let mut idx: Vec<usize> = times.iter().map(|&t| nearest_sample(s, t)).collect();
    idx.dedup();
    idx
}

fn nearest_sample(s: &[FigureSample], t: f64) -> usize {
    let k = s.partition_point(|x| x.t_secs < t);
    if k == 0 {
        0
    } else if k >= s.len() {
        s.len() - 1
    } else if (s[k].t_secs - t).abs() < (t - s[k - 1].t_secs).abs() {
        k
    } else {
        k - 1
    }
}

/// Colour of follower `i`, the same in every figure and in the app ([`palette::follower_rgb`]).
fn follower_color(i: usize) -> RGBColor {
    rgb(palette::follower_rgb(i))
}

fn finite(it: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    it.filter(|(a, b)| a.is_finite() && b.is_finite()).collect()
}

/// At most `max` points, evenly strided, first and last kept.
fn stride<T: Copy>(v: Vec<T>, max: usize) -> Vec<T> {
    let max = max.max(2);
    if v.len() <= max {
        return v;
    }
    let n = v.len();
    (0..max).map(|k| v[k * (n - 1) / (max - 1)]).collect()
}

/// At most `max` points of a time-ordered canvas polyline: the lowest and highest point of each
/// of `max / 2` buckets, in order.
fn min_max(v: &[(i32, i32)], max: usize) -> Vec<(i32, i32)> {
    let max = max.max(4);
    if v.len() <= max {
        return v.to_vec();
    }
    let buckets = max / 2;
    let mut out = Vec::with_capacity(max);
    for b in 0..buckets {
        let chunk = &v[b * v.len() / buckets..(b + 1) * v.len() / buckets];
        if chunk.is_empty() {
            continue;
        }
        let (mut lo, mut hi) = (0, 0);
        for (k, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = k;
            }
            if p.1 > chunk[hi].1 {
                hi = k;
            }
        }
        out.push(chunk[lo.min(hi)]);
        if lo != hi {
            out.push(chunk[lo.max(hi)]);
        }
    }
    out
}

/// A time series on the canvas, reduced to what can be seen: per column of `col` units its
/// first, lowest, highest and last point (in order).
fn per_column(v: &[(i32, i32)], col: i32) -> Vec<(i32, i32)> {
    let col = col.max(1);
    let mut out = Vec::with_capacity(v.len().min(4096));
    let mut k = 0;
    while k < v.len() {
        let x = v[k].0.div_euclid(col);
        let mut end = k;
        while end + 1 < v.len() && v[end + 1].0.div_euclid(col) == x {
            end += 1;
        }
        let column = &v[k..=end];
        let lo = (0..column.len()).min_by_key(|&j| column[j].1).unwrap_or(0);
        let hi = (0..column.len()).max_by_key(|&j| column[j].1).unwrap_or(0);
        let mut keep = [0, lo, hi, column.len() - 1];
        keep.sort_unstable();
        let mut last = None;
        for j in keep {
            if last != Some(j) {
                out.push(column[j]);
                last = Some(j);
            }
        }
        k = end + 1;
    }
    out
}

/// Douglas–Peucker: drop points within `tol` canvas units of the simplified line (consecutive
/// duplicates always go).
fn simplify(v: &[(i32, i32)], tol: f64) -> Vec<(i32, i32)> {
    let mut pts: Vec<(i32, i32)> = Vec::with_capacity(v.len());
    for &p in v {
        if pts.last() != Some(&p) {
            pts.push(p);
        }
    }
    if pts.len() <= 2 {
        return pts;
    }
    let mut keep = vec![false; pts.len()];
    keep[0] = true;
    keep[pts.len() - 1] = true;
    let mut stack = vec![(0, pts.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (ax, ay) = (f64::from(pts[a].0), f64::from(pts[a].1));
        let (dx, dy) = (f64::from(pts[b].0) - ax, f64::from(pts[b].1) - ay);
        let len = dx.hypot(dy);
        let (mut worst, mut far) = (a, -1.0);
        for (j, p) in pts.iter().enumerate().take(b).skip(a + 1) {
            let (px, py) = (f64::from(p.0) - ax, f64::from(p.1) - ay);
            let d = if len > 0.0 {
                (px * dy - py * dx).abs() / len
            } else {
                px.hypot(py)
            };
            if d > far {
                (worst, far) = (j, d);
            }
        }
        if far > tol {
            keep[worst] = true;
            stack.push((a, worst));
            stack.push((worst, b));
        }
    }
    pts.into_iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(p))
        .collect()
}

/// Simplification tolerance of drawn paths [px]: well under what a 4× zoom shows.
const SIMPLIFY_PX: f64 = 0.1;
/// Column width of the per-column thinning of time series [px].
const COLUMN_PX: f64 = 0.25;

/// Draw `pts` (data coordinates) as one polyline in a chart, simplified on the canvas to at most
/// [`MAX_POINTS`] points; `time_series` keeps per-column extremes of a time-ordered series.
/// Returns the drawn canvas polyline (absolute).
fn draw_line<X, Y>(
    chart: &ChartContext<SVGBackend, Cartesian2d<X, Y>>,
    pts: &[(f64, f64)],
    style: ShapeStyle,
    time_series: bool,
) -> Res<Vec<(i32, i32)>>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let px: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
    let px = if time_series {
        per_column(&px, u(COLUMN_PX))
    } else {
        px
    };
    let mut px = simplify(&px, SIMPLIFY_PX * f64::from(SUB));
    if px.len() > MAX_POINTS {
        px = if time_series {
            min_max(&px, MAX_POINTS)
        } else {
            stride(px, MAX_POINTS)
        };
    }
    if px.is_empty() {
        return Ok(px);
    }
    let area = chart.plotting_area().strip_coord_spec();
    let (bx, by) = area.get_base_pixel();
    if let [(x, y)] = px[..] {
        // A lone sample: a dot, since a one-point line is invisible.
        area.draw(&Circle::new(
            (x - bx, y - by),
            style.stroke_width + uw(1.0),
            style.color.filled(),
        ))?;
    } else {
        area.draw(&PathElement::new(
            px.iter()
                .map(|&(x, y)| (x - bx, y - by))
                .collect::<Vec<_>>(),
            style,
        ))?;
    }
    Ok(px)
}

/// Axis-aligned bounds of data.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    x: (f64, f64),
    y: (f64, f64),
}

impl Bounds {
    fn empty() -> Self {
        Self {
            x: (f64::INFINITY, f64::NEG_INFINITY),
            y: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    fn add(&mut self, (x, y): (f64, f64)) {
        if x.is_finite() && y.is_finite() {
            self.x = (self.x.0.min(x), self.x.1.max(x));
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    fn add_all<'p>(&mut self, pts: impl IntoIterator<Item = &'p (f64, f64)>) {
        for p in pts {
            self.add(*p);
        }
    }
}

/// A finite, non-empty range padded by `pad` of its width on each side.
fn padded((lo, hi): (f64, f64), pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || lo > hi {
        return (-1.0, 1.0);
    }
    let w = hi - lo;
    if w <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) || w < 1e-12 {
        let half = (lo.abs() * 0.05).max(0.5);
        return (lo - half, hi + half);
    }
    (lo - pad * w, hi + pad * w)
}

/// Tick labels: at most six decimals, trailing zeros dropped, no "-0".
fn tick_label(v: f64, span: f64) -> String {
    if span < 1e-4 || v.abs() >= 1e6 {
        return format!("{v:.2e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

pub use crate::ticks::log_tick_label;

/// The labelled decades of a log axis from 10^lo_e to 10^hi_e: every decade up to seven of
/// them, else every second (or more), always including the top one.
fn decades(lo_e: i32, hi_e: i32) -> Vec<f64> {
    let n = (hi_e - lo_e).max(0);
    let step = (n + 6) / 7;
    (lo_e..=hi_e)
        .filter(|e| step <= 1 || (hi_e - e) % step == 0)
        .map(|e| 10f64.powi(e))
        .collect()
}

/// "30", "7.5", "0.75": a time without trailing zeros.
fn fmt_time(t: f64) -> String {
    tick_label((t * 1e6).round() / 1e6, 1.0)
}

/// The figures' font at `pt` points.
fn font(pt: f64) -> TextStyle<'static> {
    (FONT, font_size(pt)).into_font().color(&BLACK)
}

/// Rough rendered width of `text` at `pt` points [canvas units] (Noto Sans averages ~0.56 em).
fn text_width(text: &str, pt: f64) -> i32 {
    (text.chars().count() as f64 * pt * PX_PER_PT * f64::from(SUB) * 0.56).ceil() as i32
}

/// Line height of text at `pt` points [canvas units].
fn text_height(pt: f64) -> i32 {
    u(pt * PX_PER_PT).max(1)
}

// ---------------------------------------------------------------------------------------------
// Shared drawing pieces

/// The title as drawn in a page `width` canvas units wide: whole when it fits, else only the part
/// before its colon ("Top view (surge–sway)"), so the font keeps its size in narrow figures.
fn fitted_title(title: &str, width: i32) -> &str {
    let room = width - u(16.0);
    if text_width(title, TITLE_PT) <= room {
        return title;
    }
    title.split_once(": ").map_or(title, |(head, _)| head)
}

fn draw_title(root: &Area, title: &str) -> Res {
    let (w, _) = root.dim_in_pixel();
    root.draw(&Text::new(
        fitted_title(title, w as i32).to_string(),
        (w as i32 / 2, u(9.0)),
        font(TITLE_PT).pos(Pos::new(HPos::Center, VPos::Top)),
    ))
}

fn draw_note(area: &Area, text: &str) -> Res {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        text.to_string(),
        (w as i32 / 2, h as i32 / 2),
        font(DESC_PT)
            .color(&AXIS_GREY)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))
}

/// A figure with nothing to plot: title and a note.
fn empty_figure(f: &Fig, buf: &mut String, title: &str, note: &str) -> Res<Page> {
    let page = f.default_page();
    let root = SVGBackend::with_string(buf, page.dim()).into_drawing_area();
    root.fill(&WHITE)?;
    draw_title(&root, title)?;
    draw_note(&root, note)?;
    root.present()?;
    Ok(page)
}

/// Grid, axes, ticks and axis descriptions of a linear chart.
fn linear_mesh(chart: &mut LinChart, x_desc: &str, y_desc: &str) -> Res {
    let xr = chart.x_range();
    let yr = chart.y_range();
    let (xs, ys) = (xr.end - xr.start, yr.end - yr.start);
    let fx = move |v: &f64| tick_label(*v, xs);
    let fy = move |v: &f64| tick_label(*v, ys);
    chart
        .configure_mesh()
        .bold_line_style(GRID_GREY.stroke_width(uw(1.0)))
        .light_line_style(TRANSPARENT)
        .axis_style(AXIS_GREY.stroke_width(uw(1.0)))
        .set_all_tick_mark_size(u(5.0))
        .x_labels(7)
        .y_labels(6)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(font(TICK_PT))
        .axis_desc_style(font(DESC_PT))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
}
