//! SVG figures of a run, after the paper's Figs. 2–5: top and front views with the projection of
//! the leaders' convex hull at labelled instants (Figs. 2, 3), the containment errors e₁ per
//! coordinate (Fig. 4) and the control effort (Fig. 5).
//!
//! Each figure is drawn with plotters' SVG backend into a string and written in one go. Text is
//! plain SVG `<text>` (no font files are read). Series are thinned so files stay small for long
//! runs: time series keep the minimum and maximum of each bucket (about two points per pixel
//! column), paths are strided to at most [`MAX_POINTS`] points. Non-finite values are skipped.
//! Follower `i` has the same colour in all four figures.

use crate::sim::Run;
use crate::sim::hull::hull_2d;
use crate::sim::metrics::{Sample, coordinate_names};
use anyhow::Context as _;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Most points per drawn series.
pub const MAX_POINTS: usize = 2000;
/// Followers named in a legend; the rest are summarised as "+N more".
const LEGEND_MAX: usize = 10;
/// Figure width [px].
const W: u32 = 800;
/// Default figure height [px].
const H: u32 = 600;
/// Width of the legend column of Figs. 2 and 3 [px].
const LEGEND_W: u32 = 150;
/// Height of the title band [px].
const TITLE_H: i32 = 34;
/// Height of one row of a horizontal legend [px].
const LEGEND_ROW_H: i32 = 22;

const FONT: &str = "sans-serif";
// plotters sizes; the SVG font-size is size / 1.24.
const TITLE_SIZE: f64 = 20.0;
const DESC_SIZE: f64 = 18.0;
const TICK_SIZE: f64 = 15.0;
const LEGEND_SIZE: f64 = 15.0;
const NOTE_SIZE: f64 = 14.0;

const LEADER_GREY: RGBColor = RGBColor(150, 150, 150);
const GRID_GREY: RGBColor = RGBColor(228, 228, 228);
const BAND_GREY: RGBColor = RGBColor(232, 232, 232);
const AXIS_GREY: RGBColor = RGBColor(90, 90, 90);

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Res<T = ()> = Result<T, DrawingAreaErrorKind<std::io::Error>>;
type LinChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Write fig2_top.svg, fig3_front.svg, fig4_errors.svg and fig5_effort.svg into `dir`.
///
/// Every figure is attempted; an error names the ones that could not be written.
pub fn write_all(run: &Run, dir: &Path) -> anyhow::Result<()> {
    let f = Fig::new(run);
    type Render = fn(&Fig, &mut String) -> Res;
    let figures: [(&str, Render); 4] = [
        ("fig2_top.svg", fig2),
        ("fig3_front.svg", fig3),
        ("fig4_errors.svg", fig4),
        ("fig5_effort.svg", fig5),
    ];
    let mut failed = Vec::new();
    for (name, render) in figures {
        let path = dir.join(name);
        let mut svg = String::new();
        let result = render(&f, &mut svg)
            .map_err(|e| anyhow::anyhow!("drawing {name}: {e}"))
            .and_then(|()| {
                std::fs::write(&path, &svg).with_context(|| format!("writing {}", path.display()))
            });
        if let Err(e) = result {
            failed.push(format!("{e:#}"));
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(anyhow::anyhow!("figures: {}", failed.join("; ")))
    }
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

/// What the figures need from a run.
struct Fig<'a> {
    s: &'a [Sample],
    m: usize,
    nf: usize,
    nl: usize,
    coords: Vec<Coord>,
    followers: Vec<String>,
    /// Joint-space scenario (τ is a joint torque [N·m]).
    joint: bool,
    /// Recorded time span [s] (never empty).
    t_range: (f64, f64),
    /// Sample indices of the labelled instants of Figs. 2 and 3.
    instants: Vec<usize>,
}

impl<'a> Fig<'a> {
    fn new(run: &'a Run) -> Self {
        let sim = run.sim();
        let s = run.recorder().samples();
        let (m, nf, nl) = (sim.dim(), sim.num_followers(), sim.num_leaders());
        let names = coordinate_names(sim);
        let coords: Vec<Coord> = (0..m)
            .map(|c| Coord::new(names.get(c).copied().unwrap_or("q"), m))
            .collect();
        let joint = names.first().is_some_and(|n| n.starts_with('q'));
        let followers = (0..nf)
            .map(|i| {
                sim.scenario()
                    .followers
                    .get(i)
                    .map_or_else(|| format!("F{}", i + 1), |f| f.name.clone())
            })
            .collect();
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
            followers,
            joint,
            t_range,
            instants,
        }
    }

    fn follower(&self, s: &Sample, i: usize, c: usize) -> f64 {
        s.follower_q(i, self.m).get(c).copied().unwrap_or(f64::NAN)
    }

    fn leader(&self, s: &Sample, l: usize, c: usize) -> f64 {
        s.leader_q.get(l * self.m + c).copied().unwrap_or(f64::NAN)
    }

    fn equilibrium(&self, s: &Sample, i: usize, c: usize) -> f64 {
        s.equilibrium_q
            .get(i * self.m + c)
            .copied()
            .unwrap_or(f64::NAN)
    }

    fn e1(&self, s: &Sample, i: usize, c: usize) -> f64 {
        s.e1.get(i * self.m + c).copied().unwrap_or(f64::NAN)
    }

    fn e1_follower_norm(&self, s: &Sample, i: usize) -> f64 {
        match s.e1.get(i * self.m..(i + 1) * self.m) {
            Some(v) => v.iter().map(|x| x * x).sum::<f64>().sqrt(),
            None => f64::NAN,
        }
    }

    /// `(t, value(sample))` over the whole run, non-finite points dropped.
    fn series(&self, value: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
        finite(self.s.iter().map(|s| (s.t_secs, value(s))))
    }

    /// Path `(value_a, value_b)` over the run, non-finite points dropped.
    fn path(&self, value: impl Fn(&Sample) -> (f64, f64)) -> Vec<(f64, f64)> {
        finite(self.s.iter().map(value))
    }
}

/// 4–6 instants evenly over `[t0, t1]`: a round step when one fits, else an even split.
fn pick_instants(s: &[Sample], t0: f64, t1: f64) -> Vec<usize> {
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

fn nearest_sample(s: &[Sample], t: f64) -> usize {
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

/// Colour of follower `i` in every figure as `[r, g, b]` (for other views that want to match).
pub fn follower_rgb(i: usize) -> [u8; 3] {
    let RGBColor(r, g, b) = follower_color(i);
    [r, g, b]
}

/// Colour of follower `i`, the same in every figure: a ten-colour qualitative palette (no grey,
/// which marks leaders), then hues spread by the golden ratio.
fn follower_color(i: usize) -> RGBColor {
    const PALETTE: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
        RGBColor(57, 59, 121),
    ];
    if let Some(c) = PALETTE.get(i) {
        return *c;
    }
    let h = (i as f64 * 0.618_033_988_75).fract();
    let rgb = HSLColor(h, 0.65, 0.42).to_backend_color().rgb;
    RGBColor(rgb.0, rgb.1, rgb.2)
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

/// At most `max` points of a time-ordered pixel polyline: the lowest and highest point of each of
/// `max / 2` buckets, in order.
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

/// A time series in pixels, reduced to what can be seen: per pixel column its first, lowest,
/// highest and last point (in order).
fn per_column(v: &[(i32, i32)]) -> Vec<(i32, i32)> {
    let mut out = Vec::with_capacity(v.len().min(4096));
    let mut k = 0;
    while k < v.len() {
        let x = v[k].0;
        let mut end = k;
        while end + 1 < v.len() && v[end + 1].0 == x {
            end += 1;
        }
        let col = &v[k..=end];
        let lo = (0..col.len()).min_by_key(|&j| col[j].1).unwrap_or(0);
        let hi = (0..col.len()).max_by_key(|&j| col[j].1).unwrap_or(0);
        let mut keep = [0, lo, hi, col.len() - 1];
        keep.sort_unstable();
        let mut last = None;
        for j in keep {
            if last != Some(j) {
                out.push(col[j]);
                last = Some(j);
            }
        }
        k = end + 1;
    }
    out
}

/// Douglas–Peucker: drop points within `tol` pixels of the simplified line (consecutive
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

/// Draw `pts` (data coordinates) as one polyline in a chart, simplified in pixel space to at most
/// [`MAX_POINTS`] points; `time_series` keeps per-column extremes of a time-ordered series.
/// Returns the drawn pixel polyline (absolute).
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
    let px = if time_series { per_column(&px) } else { px };
    let mut px = simplify(&px, 0.5);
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
            style.stroke_width + 1,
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

/// Log-axis tick labels: powers of ten as 10ⁿ, other ticks blank.
fn log_tick_label(v: f64) -> String {
    if v.is_nan() || v <= 0.0 {
        return String::new();
    }
    let e = v.log10().round();
    if (v / 10f64.powf(e) - 1.0).abs() > 1e-6 {
        return String::new();
    }
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let e = e as i64;
    let digits: String = e
        .unsigned_abs()
        .to_string()
        .chars()
        .map(|d| SUP[d as usize - '0' as usize])
        .collect();
    format!("10{}{digits}", if e < 0 { "⁻" } else { "" })
}

/// "30", "7.5", "0.75": a time without trailing zeros.
fn fmt_time(t: f64) -> String {
    tick_label((t * 1e6).round() / 1e6, 1.0)
}

fn font(size: f64) -> TextStyle<'static> {
    (FONT, size).into_font().color(&BLACK)
}

/// Rough rendered width of `text` in a sans-serif font of plotters size `size` [px].
fn text_width(text: &str, size: f64) -> i32 {
    (text.chars().count() as f64 * size / 1.24 * 0.56).ceil() as i32
}

// ---------------------------------------------------------------------------------------------
// Shared drawing pieces

fn draw_title(root: &Area, title: &str) -> Res {
    let (w, _) = root.dim_in_pixel();
    root.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 9),
        font(TITLE_SIZE).pos(Pos::new(HPos::Center, VPos::Top)),
    ))
}

fn draw_note(area: &Area, text: &str) -> Res {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        text.to_string(),
        (w as i32 / 2, h as i32 / 2),
        font(DESC_SIZE)
            .color(&AXIS_GREY)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))
}

/// A figure with nothing to plot: title and a note.
fn empty_figure(buf: &mut String, title: &str, note: &str) -> Res {
    let root = SVGBackend::with_string(buf, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    draw_title(&root, title)?;
    draw_note(&root, note)?;
    root.present()
}

/// Grid, axes, ticks and axis descriptions of a linear chart.
fn mesh(chart: &mut LinChart, x_desc: &str, y_desc: &str) -> Res {
    let xr = chart.x_range();
    let yr = chart.y_range();
    let (xs, ys) = (xr.end - xr.start, yr.end - yr.start);
    let fx = move |v: &f64| tick_label(*v, xs);
    let fy = move |v: &f64| tick_label(*v, ys);
    chart
        .configure_mesh()
        .bold_line_style(GRID_GREY)
        .light_line_style(TRANSPARENT)
        .axis_style(AXIS_GREY)
        .x_labels(7)
        .y_labels(6)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(DESC_SIZE))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
}

/// One entry of a legend.
enum Key {
    Line(RGBColor, u32, String),
    /// A line at reduced opacity.
    FaintLine(RGBColor, String),
    Square(String),
    Circle(String),
    Outline(String),
    Band(String),
    Text(String),
}

impl Key {
    fn label(&self) -> &str {
        match self {
            Key::Line(_, _, s)
            | Key::FaintLine(_, s)
            | Key::Square(s)
            | Key::Circle(s)
            | Key::Outline(s)
            | Key::Band(s)
            | Key::Text(s) => s,
        }
    }
}

const KEY_SYMBOL_W: i32 = 24;

/// Draw a legend key's symbol in the `KEY_SYMBOL_W`-wide box starting at `(x, y)` (vertical centre).
fn draw_key_symbol(area: &Area, key: &Key, x: i32, y: i32) -> Res {
    let (x0, x1) = (x, x + KEY_SYMBOL_W - 4);
    let xm = (x0 + x1) / 2;
    match key {
        Key::Line(c, w, _) => area.draw(&PathElement::new(
            vec![(x0, y), (x1, y)],
            c.stroke_width(*w + 1),
        )),
        Key::FaintLine(c, _) => area.draw(&PathElement::new(
            vec![(x0, y), (x1, y)],
            c.mix(0.55).stroke_width(2),
        )),
        Key::Square(_) => area.draw(&Rectangle::new(
            [(xm - 4, y - 4), (xm + 4, y + 4)],
            BLACK.filled(),
        )),
        Key::Circle(_) => area.draw(&Circle::new((xm, y), 5, AXIS_GREY.stroke_width(2))),
        Key::Outline(_) => area.draw(&Rectangle::new(
            [(x0 + 2, y - 6), (x1 - 2, y + 6)],
            BLACK.stroke_width(1),
        )),
        Key::Band(_) => area.draw(&Rectangle::new(
            [(x0, y - 6), (x1, y + 6)],
            BAND_GREY.filled(),
        )),
        Key::Text(_) => Ok(()),
    }
}

/// Follower keys: the first [`LEGEND_MAX`] by name, then "+N more".
fn follower_keys(f: &Fig) -> Vec<Key> {
    let mut keys: Vec<Key> = f
        .followers
        .iter()
        .take(LEGEND_MAX)
        .enumerate()
        .map(|(i, n)| Key::Line(follower_color(i), 2, n.clone()))
        .collect();
    if f.nf > LEGEND_MAX {
        keys.push(Key::Text(format!("+{} more", f.nf - LEGEND_MAX)));
    }
    keys
}

/// A vertical legend in `area` (the right-hand column of Figs. 2 and 3).
fn legend_column(area: &Area, groups: &[Vec<Key>], top: i32) -> Res {
    let mut y = top;
    let x = 8;
    for (g, keys) in groups.iter().enumerate() {
        if g > 0 {
            y += 10;
        }
        for key in keys {
            draw_key_symbol(area, key, x, y)?;
            let tx = if matches!(key, Key::Text(_)) {
                x + 4
            } else {
                x + KEY_SYMBOL_W + 2
            };
            area.draw(&Text::new(
                key.label().to_string(),
                (tx, y),
                font(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center)),
            ))?;
            y += LEGEND_ROW_H;
        }
    }
    Ok(())
}

/// Lay out keys in centred rows no wider than `width`; returns rows of (key index, x offset).
fn legend_rows(keys: &[Key], width: i32) -> Vec<(Vec<(usize, i32)>, i32)> {
    let gap = 16;
    let item_w = |k: &Key| {
        let t = text_width(k.label(), LEGEND_SIZE);
        if matches!(k, Key::Text(_)) {
            t
        } else {
            KEY_SYMBOL_W + 2 + t
        }
    };
    let mut rows: Vec<(Vec<(usize, i32)>, i32)> = vec![(vec![], 0)];
    for (k, key) in keys.iter().enumerate() {
        let w = item_w(key);
        let row = rows.last_mut().expect("one row");
        let x = if row.0.is_empty() { 0 } else { row.1 + gap };
        if x + w > width && !row.0.is_empty() {
            rows.push((vec![(k, 0)], w));
        } else {
            row.0.push((k, x));
            row.1 = x + w;
        }
    }
    rows
}

/// Height a horizontal legend of `keys` takes in a figure of width `width`.
fn legend_row_height(keys: &[Key], width: i32) -> i32 {
    legend_rows(keys, width - 40).len() as i32 * LEGEND_ROW_H
}

/// A horizontal legend centred at the top of `area`, starting at `top`.
fn legend_row(area: &Area, keys: &[Key], top: i32) -> Res {
    let (w, _) = area.dim_in_pixel();
    let w = w as i32;
    for (r, (items, row_w)) in legend_rows(keys, w - 40).iter().enumerate() {
        let x0 = (w - row_w) / 2;
        let y = top + r as i32 * LEGEND_ROW_H + LEGEND_ROW_H / 2;
        for &(k, dx) in items {
            let key = &keys[k];
            let x = x0 + dx;
            draw_key_symbol(area, key, x, y)?;
            let tx = if matches!(key, Key::Text(_)) {
                x
            } else {
                x + KEY_SYMBOL_W + 2
            };
            area.draw(&Text::new(
                key.label().to_string(),
                (tx, y),
                font(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center)),
            ))?;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Figs. 2 and 3: plane views with the leaders' hull at labelled instants

/// Everything drawn at one labelled instant of a plane view.
struct Instant {
    t: f64,
    /// Closed outline of the hull's projection (1 point, a segment, or a polygon).
    hull: Vec<(f64, f64)>,
    followers: Vec<(f64, f64)>,
    equilibria: Vec<(usize, (f64, f64))>,
}

fn fig2(f: &Fig, buf: &mut String) -> Res {
    if f.s.is_empty() {
        return empty_figure(buf, "Top view", "no samples recorded");
    }
    match f.m {
        0 => empty_figure(buf, "Top view", "the scenario has no coordinates"),
        1 => coordinate_time_figure(
            f,
            buf,
            &[0],
            &format!("{} of followers and leaders", f.coords[0].label),
        ),
        _ if f.joint => plane_figure(
            f,
            buf,
            0,
            1,
            &format!(
                "Joint space ({}–{}): follower paths and the leaders' hull",
                f.coords[0].label, f.coords[1].label
            ),
        ),
        2 => plane_figure(
            f,
            buf,
            0,
            1,
            "Top view (x–y): follower paths and the leaders' hull",
        ),
        _ => plane_figure(
            f,
            buf,
            0,
            1,
            "Top view (surge–sway): follower paths and the leaders' hull",
        ),
    }
}

fn fig3(f: &Fig, buf: &mut String) -> Res {
    if f.s.is_empty() {
        return empty_figure(buf, "Front view", "no samples recorded");
    }
    match f.m {
        0 => empty_figure(buf, "Front view", "the scenario has no coordinates"),
        1 | 2 => {
            let all: Vec<usize> = (0..f.m).collect();
            let title = if f.m == 1 {
                format!("{} against time", f.coords[0].label)
            } else {
                if f.joint {
                    "Joint angles against time (planar scenario: no front view)"
                } else {
                    "Coordinates against time (planar scenario: no front view)"
                }
                .to_string()
            };
            coordinate_time_figure(f, buf, &all, &title)
        }
        _ => plane_figure(
            f,
            buf,
            0,
            2,
            "Front view (surge–heave): follower paths and the leaders' hull",
        ),
    }
}

fn plane_figure(f: &Fig, buf: &mut String, a: usize, b: usize, title: &str) -> Res {
    let root = SVGBackend::with_string(buf, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    draw_title(&root, title)?;
    let (plot_area, legend_area) = root.split_horizontally(W - LEGEND_W);

    let followers: Vec<Vec<(f64, f64)>> = (0..f.nf)
        .map(|i| f.path(|s| (f.follower(s, i, a), f.follower(s, i, b))))
        .collect();
    let leaders: Vec<Vec<(f64, f64)>> = (0..f.nl)
        .map(|l| f.path(|s| (f.leader(s, l, a), f.leader(s, l, b))))
        .collect();
    let instants: Vec<Instant> = f
        .instants
        .iter()
        .map(|&k| {
            let s = &f.s[k];
            let pts: Vec<[f64; 2]> = (0..f.nl)
                .map(|l| [f.leader(s, l, a), f.leader(s, l, b)])
                .collect();
            let mut hull: Vec<(f64, f64)> = hull_2d(&pts)
                .iter()
                .map(|&j| (pts[j][0], pts[j][1]))
                .collect();
            if hull.len() > 2 {
                hull.push(hull[0]);
            }
            Instant {
                t: s.t_secs,
                hull,
                followers: finite((0..f.nf).map(|i| (f.follower(s, i, a), f.follower(s, i, b)))),
                equilibria: (0..f.nf)
                    .map(|i| (i, (f.equilibrium(s, i, a), f.equilibrium(s, i, b))))
                    .filter(|(_, (x, y))| x.is_finite() && y.is_finite())
                    .collect(),
            }
        })
        .collect();

    let mut bounds = Bounds::empty();
    followers
        .iter()
        .chain(&leaders)
        .for_each(|p| bounds.add_all(p));
    for inst in &instants {
        bounds.add_all(&inst.hull);
        bounds.add_all(inst.equilibria.iter().map(|(_, p)| p));
    }

    // Equal aspect ratio: both axes get the same metres (or radians) per pixel.
    let (ml, mr, mt, mb, x_area, y_area) = (8u32, 18u32, TITLE_H as u32 + 8, 8u32, 52u32, 78u32);
    let pw = f64::from((W - LEGEND_W).saturating_sub(ml + mr + y_area).max(50));
    let ph = f64::from(H.saturating_sub(mt + mb + x_area).max(50));
    let (mut x0, mut x1) = padded(bounds.x, 0.04);
    let (mut y0, mut y1) = padded(bounds.y, 0.04);
    let per_px = ((x1 - x0) / pw).max((y1 - y0) / ph);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (x0, x1) = (cx - per_px * pw / 2.0, cx + per_px * pw / 2.0);
    (y0, y1) = (cy - per_px * ph / 2.0, cy + per_px * ph / 2.0);

    let mut chart = ChartBuilder::on(&plot_area)
        .margin_left(ml)
        .margin_right(mr)
        .margin_top(mt)
        .margin_bottom(mb)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    mesh(&mut chart, &f.coords[a].axis(), &f.coords[b].axis())?;

    let mut drawn: Vec<Vec<(i32, i32)>> = Vec::new();
    for p in &leaders {
        drawn.push(draw_line(&chart, p, LEADER_GREY.stroke_width(1), false)?);
    }
    let width = if f.nf > 20 { 1 } else { 2 };
    for (i, p) in followers.iter().enumerate() {
        drawn.push(draw_line(
            &chart,
            p,
            follower_color(i).stroke_width(width),
            false,
        )?);
    }
    for inst in &instants {
        match inst.hull.len() {
            0 => {}
            1 => {
                chart.draw_series(std::iter::once(Cross::new(
                    inst.hull[0],
                    5,
                    BLACK.stroke_width(2),
                )))?;
            }
            _ => {
                chart.draw_series(std::iter::once(PathElement::new(
                    inst.hull.clone(),
                    BLACK.stroke_width(2),
                )))?;
            }
        }
    }
    for inst in &instants {
        chart.draw_series(
            inst.followers
                .iter()
                .map(|&p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], BLACK.filled())),
        )?;
    }
    for inst in &instants {
        chart.draw_series(
            inst.equilibria
                .iter()
                .map(|&(i, p)| Circle::new(p, 6, follower_color(i).stroke_width(2))),
        )?;
    }

    // "t = … s" next to each hull, placed where it is least in the way and least ambiguous.
    let plot_px = {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        Rect(xr.start, yr.start, xr.end, yr.end)
    };
    let px = |p: &(f64, f64)| {
        let (x, y) = chart.backend_coord(p);
        (f64::from(x), f64::from(y))
    };
    let mut scene = LabelScene {
        plot: plot_px,
        ..LabelScene::default()
    };
    for inst in &instants {
        scene.hulls.push(inst.hull.iter().map(px).collect());
        for p in inst
            .followers
            .iter()
            .chain(inst.equilibria.iter().map(|(_, p)| p))
        {
            let (x, y) = px(p);
            scene
                .markers
                .push(Rect(x as i32 - 7, y as i32 - 7, x as i32 + 7, y as i32 + 7));
        }
    }
    for p in &drawn {
        let pts: Vec<(f64, f64)> = p
            .iter()
            .map(|&(x, y)| (f64::from(x), f64::from(y)))
            .collect();
        scene.paths.extend(along(&pts, 4.0));
    }
    let mut placed: Vec<Rect> = Vec::new();
    for (k, inst) in instants.iter().enumerate() {
        if inst.hull.is_empty() {
            continue;
        }
        let text = format!("t = {} s", fmt_time(inst.t));
        let size = (
            text_width(&text, NOTE_SIZE) + 6,
            (NOTE_SIZE / 1.24).ceil() as i32 + 4,
        );
        let r = scene.best(k, size, &placed);
        placed.push(r);
        root.draw(&Rectangle::new(
            [(r.0, r.1), (r.2, r.3)],
            WHITE.mix(0.85).filled(),
        ))?;
        root.draw(&Text::new(
            text,
            ((r.0 + r.2) / 2, (r.1 + r.3) / 2),
            font(NOTE_SIZE).pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
    }

    let marks = vec![
        Key::Line(LEADER_GREY, 1, "leaders".into()),
        Key::Outline("leaders' hull".into()),
        Key::Square("follower q".into()),
        Key::Circle("equilibrium q_d".into()),
    ];
    legend_column(&legend_area, &[follower_keys(f), marks], TITLE_H + 20)?;
    root.present()
}

/// A pixel rectangle (left, top, right, bottom).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Rect(i32, i32, i32, i32);

impl Rect {
    fn overlap(self, b: Rect) -> i64 {
        let w = i64::from((self.2.min(b.2) - self.0.max(b.0)).max(0));
        let h = i64::from((self.3.min(b.3) - self.1.max(b.1)).max(0));
        w * h
    }

    fn area(self) -> i64 {
        i64::from((self.2 - self.0).max(0)) * i64::from((self.3 - self.1).max(0))
    }

    fn contains(self, (x, y): (f64, f64)) -> bool {
        x >= f64::from(self.0)
            && x <= f64::from(self.2)
            && y >= f64::from(self.1)
            && y <= f64::from(self.3)
    }

    /// Distance from a point to the rectangle (0 inside).
    fn distance(self, (x, y): (f64, f64)) -> f64 {
        let dx = (f64::from(self.0) - x).max(x - f64::from(self.2)).max(0.0);
        let dy = (f64::from(self.1) - y).max(y - f64::from(self.3)).max(0.0);
        dx.hypot(dy)
    }
}

/// Points every `step` pixels along a polyline (its vertices included).
fn along(pts: &[(f64, f64)], step: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = pts.first().copied().into_iter().collect();
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b.0 - a.0).hypot(b.1 - a.1) / step)
            .ceil()
            .clamp(1.0, 10_000.0) as usize;
        out.extend((1..=n).map(|k| {
            let u = k as f64 / n as f64;
            (a.0 + u * (b.0 - a.0), a.1 + u * (b.1 - a.1))
        }));
    }
    out
}

/// What the "t = … s" labels of a plane view must avoid, in pixels.
#[derive(Default)]
struct LabelScene {
    plot: Rect,
    /// Hull outlines per instant.
    hulls: Vec<Vec<(f64, f64)>>,
    /// Follower squares and equilibrium circles.
    markers: Vec<Rect>,
    /// Points along the follower and leader paths.
    paths: Vec<(f64, f64)>,
}

impl LabelScene {
    /// The best box of `(w, h)` for hull `k`'s label: next to one of its vertices (pointing away
    /// from its centre) or beside its bounding box, scored by what the box covers and by how much
    /// closer it is to another hull than to its own.
    fn best(&self, k: usize, (w, h): (i32, i32), placed: &[Rect]) -> Rect {
        let hull = &self.hulls[k];
        let n = hull.len().max(1) as f64;
        let c = hull
            .iter()
            .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
        let (hw, hh) = (f64::from(w) / 2.0, f64::from(h) / 2.0);
        let gap = 5.0;
        let mut centres: Vec<(f64, f64)> = Vec::new();
        for v in hull {
            let (dx, dy) = (v.0 - c.0, v.1 - c.1);
            let len = dx.hypot(dy);
            let (ux, uy) = if len > 1.0 {
                (dx / len, dy / len)
            } else {
                (0.0, -1.0)
            };
            // Distance from the box's centre to its border along u.
            let edge = (hw / ux.abs().max(1e-9)).min(hh / uy.abs().max(1e-9));
            centres.push((v.0 + ux * (edge + gap), v.1 + uy * (edge + gap)));
        }
        let (x0, y0, x1, y1) = hull
            .iter()
            .fold((f64::MAX, f64::MAX, f64::MIN, f64::MIN), |b, p| {
                (b.0.min(p.0), b.1.min(p.1), b.2.max(p.0), b.3.max(p.1))
            });
        let (mx, my) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        centres.extend([
            (mx, y0 - gap - hh),
            (mx, y1 + gap + hh),
            (x1 + gap + hw, my),
            (x0 - gap - hw, my),
            (x1 + gap + hw, y0 - gap - hh),
            (x0 - gap - hw, y0 - gap - hh),
            (x1 + gap + hw, y1 + gap + hh),
            (x0 - gap - hw, y1 + gap + hh),
        ]);
        let outlines: Vec<Vec<(f64, f64)>> = self.hulls.iter().map(|p| along(p, 3.0)).collect();
        let score = |r: Rect| -> f64 {
            let outside = (r.area() - r.overlap(self.plot)) as f64;
            let labels: i64 = placed.iter().map(|&p| r.overlap(p)).sum();
            let marks: i64 = self.markers.iter().map(|&m| r.overlap(m)).sum();
            let lines = outlines
                .iter()
                .flatten()
                .filter(|&&p| r.contains(p))
                .count() as f64;
            let paths = self.paths.iter().filter(|&&p| r.contains(p)).count() as f64;
            let dist = |o: &Vec<(f64, f64)>| {
                o.iter()
                    .map(|&p| r.distance(p))
                    .fold(f64::INFINITY, f64::min)
            };
            let own = dist(&outlines[k]);
            let other = outlines
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, o)| dist(o))
                .fold(f64::INFINITY, f64::min);
            let ambiguous = (own + 6.0 - other).max(0.0);
            outside * 100.0
                + labels as f64 * 100.0
                + marks as f64 * 3.0
                + lines * 40.0
                + paths * 2.0
                + ambiguous * 30.0
                + own
        };
        centres
            .into_iter()
            .map(|(x, y)| {
                let (l, t) = ((x - hw).round() as i32, (y - hh).round() as i32);
                Rect(l, t, l + w, t + h)
            })
            .min_by(|a, b| score(*a).total_cmp(&score(*b)))
            .unwrap_or(Rect(
                self.plot.0,
                self.plot.1,
                self.plot.0 + w,
                self.plot.1 + h,
            ))
    }
}

// ---------------------------------------------------------------------------------------------
// Time-series panels

/// A series to draw.
struct Line {
    color: RGBAColor,
    width: u32,
    pts: Vec<(f64, f64)>,
}

impl Line {
    fn new(color: RGBColor, width: u32, pts: Vec<(f64, f64)>) -> Self {
        Self {
            color: color.to_rgba(),
            width,
            pts,
        }
    }
}

/// Layout of one time-series panel.
#[derive(Clone, Copy)]
struct Panel<'p> {
    caption: &'p str,
    y_desc: &'p str,
    x_desc: &'p str,
}

const PANEL_MARGIN: u32 = 6;
const PANEL_X_AREA: u32 = 44;
const PANEL_Y_AREA: u32 = 72;
const PANEL_CAPTION_H: u32 = 20;

fn panel_caption(area: &Area, caption: &str) -> Res {
    if caption.is_empty() {
        return Ok(());
    }
    area.draw(&Text::new(
        caption.to_string(),
        (
            (PANEL_MARGIN + PANEL_Y_AREA) as i32 + 4,
            PANEL_MARGIN as i32 + 2,
        ),
        font(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Top)),
    ))
}

/// A linear panel with value against time; `band` is a filled polygon drawn underneath.
fn time_panel(
    area: &Area,
    p: &Panel,
    t: (f64, f64),
    lines: &[Line],
    band: Option<&[(f64, f64)]>,
) -> Res {
    let mut bounds = Bounds::empty();
    lines.iter().for_each(|l| bounds.add_all(&l.pts));
    if let Some(b) = band {
        bounds.add_all(b);
    }
    let (y0, y1) = padded(bounds.y, 0.06);
    panel_caption(area, p.caption)?;
    let mut chart = ChartBuilder::on(area)
        .margin(PANEL_MARGIN)
        .margin_top(
            PANEL_MARGIN
                + if p.caption.is_empty() {
                    4
                } else {
                    PANEL_CAPTION_H
                },
        )
        .x_label_area_size(PANEL_X_AREA)
        .y_label_area_size(PANEL_Y_AREA)
        .build_cartesian_2d(t.0..t.1, y0..y1)?;
    mesh(&mut chart, p.x_desc, p.y_desc)?;
    if let Some(b) = band {
        draw_band(&chart, b)?;
    }
    for l in lines {
        draw_line(&chart, &l.pts, l.color.stroke_width(l.width), true)?;
    }
    Ok(())
}

/// Fill a band given as its upper edge (time ascending) followed by its lower edge (descending),
/// each edge simplified in pixels.
fn draw_band(chart: &LinChart, band: &[(f64, f64)]) -> Res {
    if band.len() < 4 {
        return Ok(());
    }
    let px: Vec<(i32, i32)> = band.iter().map(|p| chart.backend_coord(p)).collect();
    let (upper, lower) = px.split_at(px.len() / 2);
    let mut outline = simplify(upper, 0.5);
    outline.extend(simplify(lower, 0.5));
    let area = chart.plotting_area().strip_coord_spec();
    let (bx, by) = area.get_base_pixel();
    area.draw(&Polygon::new(
        outline
            .into_iter()
            .map(|(x, y)| (x - bx, y - by))
            .collect::<Vec<_>>(),
        BAND_GREY.filled(),
    ))
}

/// A log-scale panel of positive values against time (zeros and non-finite values skipped).
fn log_panel(area: &Area, p: &Panel, t: (f64, f64), lines: &[Line]) -> Res {
    let lines: Vec<Line> = lines
        .iter()
        .map(|l| Line {
            pts: l
                .pts
                .iter()
                .copied()
                .filter(|&(_, v)| v > 0.0 && v.is_finite())
                .collect(),
            ..*l
        })
        .collect();
    let mut values: Vec<f64> = lines
        .iter()
        .flat_map(|l| l.pts.iter().map(|&(_, v)| v))
        .collect();
    values.sort_by(f64::total_cmp);
    let empty = values.is_empty();
    // Whole decades from the 1st percentile (isolated dips towards zero are clipped to the bottom)
    // to the peak, at most ten of them.
    let (lo, hi) = match (values.get(values.len() / 100), values.last()) {
        (Some(&p01), Some(&peak)) => {
            let hi_e = peak.log10().ceil();
            let lo_e = p01.log10().floor().max(hi_e - 10.0).min(hi_e - 1.0);
            (10f64.powf(lo_e), 10f64.powf(hi_e))
        }
        _ => (1e-3, 1.0),
    };
    panel_caption(area, p.caption)?;
    let mut chart = ChartBuilder::on(area)
        .margin(PANEL_MARGIN)
        .margin_top(PANEL_MARGIN + PANEL_CAPTION_H)
        .x_label_area_size(PANEL_X_AREA)
        .y_label_area_size(PANEL_Y_AREA)
        // Slightly wider than the decades so rounding cannot drop the end ticks.
        .build_cartesian_2d(t.0..t.1, (lo * 0.999..hi * 1.001).log_scale())?;
    let ts = t.1 - t.0;
    let fx = move |v: &f64| tick_label(*v, ts);
    let fy = |v: &f64| log_tick_label(*v);
    chart
        .configure_mesh()
        .bold_line_style(GRID_GREY)
        .light_line_style(TRANSPARENT)
        .axis_style(AXIS_GREY)
        .x_labels(7)
        .y_labels(8)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(DESC_SIZE))
        .x_desc(p.x_desc)
        .y_desc(p.y_desc)
        .draw()?;
    if empty {
        draw_note(
            &chart.plotting_area().strip_coord_spec(),
            "no positive values",
        )?;
    }
    for l in lines {
        let pts: Vec<(f64, f64)> = l.pts.into_iter().map(|(t, v)| (t, v.max(lo))).collect();
        draw_line(&chart, &pts, l.color.stroke_width(l.width), true)?;
    }
    Ok(())
}

/// Stack `rows` panels vertically in `area`.
fn stack<'a>(area: &Area<'a>, rows: usize) -> Vec<Area<'a>> {
    area.split_evenly((rows.max(1), 1))
}

/// Chosen coordinates against time, one panel each: followers, their equilibria q_d (faint), the
/// leaders (grey) and the leaders' range (the hull's projection onto the coordinate, shaded).
fn coordinate_time_figure(f: &Fig, buf: &mut String, coords: &[usize], title: &str) -> Res {
    let keys: Vec<Key> = follower_keys(f)
        .into_iter()
        .chain([
            Key::FaintLine(AXIS_GREY, "equilibrium q_d".into()),
            Key::Line(LEADER_GREY, 1, "leaders".into()),
            Key::Band("leaders' hull (range)".into()),
        ])
        .collect();
    let legend_h = legend_row_height(&keys, W as i32);
    let root = SVGBackend::with_string(buf, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    draw_title(&root, title)?;
    legend_row(&root, &keys, TITLE_H)?;
    let body = root.clone().shrink(
        (0, TITLE_H + legend_h + 4),
        (W, (H as i32 - TITLE_H - legend_h - 4).max(100) as u32),
    );
    let panels = stack(&body, coords.len());
    for (k, (&c, area)) in coords.iter().zip(&panels).enumerate() {
        let mut lines = Vec::new();
        for l in 0..f.nl {
            lines.push(Line::new(LEADER_GREY, 1, f.series(|s| f.leader(s, l, c))));
        }
        for i in 0..f.nf {
            let mut qd = Line::new(follower_color(i), 1, f.series(|s| f.equilibrium(s, i, c)));
            qd.color = qd.color.mix(0.55);
            lines.push(qd);
        }
        for i in 0..f.nf {
            lines.push(Line::new(
                follower_color(i),
                2,
                f.series(|s| f.follower(s, i, c)),
            ));
        }
        let range = |s: &Sample| {
            (0..f.nl)
                .map(|l| f.leader(s, l, c))
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                })
        };
        let mut band: Vec<(f64, f64)> = Vec::new();
        let ranges: Vec<(f64, (f64, f64))> =
            f.s.iter()
                .map(|s| (s.t_secs, range(s)))
                .filter(|(t, (a, b))| t.is_finite() && a.is_finite() && b.is_finite())
                .collect();
        band.extend(ranges.iter().map(|&(t, (_, hi))| (t, hi)));
        band.extend(ranges.iter().rev().map(|&(t, (lo, _))| (t, lo)));
        let axis = f.coords[c].axis();
        let last = k + 1 == coords.len();
        let p = Panel {
            caption: "",
            y_desc: &axis,
            x_desc: if last { "t [s]" } else { "" },
        };
        time_panel(area, &p, f.t_range, &lines, Some(&band))?;
    }
    root.present()
}

// ---------------------------------------------------------------------------------------------
// Fig. 4: containment errors

fn fig4(f: &Fig, buf: &mut String) -> Res {
    let title = "Containment errors e₁ of the followers";
    if f.s.is_empty() {
        return empty_figure(buf, title, "no samples recorded");
    }
    if f.m == 0 {
        return empty_figure(buf, title, "the scenario has no coordinates");
    }
    let m = f.m;
    let cols = if m >= 2 { 2 } else { 1 };
    let coord_rows = m.div_ceil(cols);
    // ‖E1‖ takes the free cell of an odd grid, else a full-width row of its own.
    let norm_in_grid = cols == 2 && m % 2 == 1;
    let rows = coord_rows + usize::from(!norm_in_grid);
    let mut keys = follower_keys(f);
    keys.push(Key::Line(BLACK, 2, "‖E₁‖ (all followers)".into()));
    let legend_h = legend_row_height(&keys, W as i32);
    let top = TITLE_H + legend_h + 4;
    let h = (H as i32).max(top + rows as i32 * 200) as u32;
    let root = SVGBackend::with_string(buf, (W, h)).into_drawing_area();
    root.fill(&WHITE)?;
    draw_title(&root, title)?;
    legend_row(&root, &keys, TITLE_H)?;
    let body = root.clone().shrink((0, top), (W, h - top as u32));
    let row_areas = stack(&body, rows);
    let mut cells: Vec<Area> = Vec::new();
    for (r, row) in row_areas.iter().enumerate() {
        if r < coord_rows {
            cells.extend(row.split_evenly((1, cols)));
        } else {
            cells.push(row.clone());
        }
    }
    for (c, cell) in cells.iter().enumerate().take(m) {
        let lines: Vec<Line> = (0..f.nf)
            .map(|i| {
                Line::new(
                    follower_color(i),
                    if f.nf > 20 { 1 } else { 2 },
                    f.series(|s| f.e1(s, i, c)),
                )
            })
            .collect();
        let y_desc = with_unit("e₁", f.coords[c].unit);
        // Time axis described on the lowest panel of each column.
        let below = c + cols;
        let lowest = norm_in_grid && below > m;
        let p = Panel {
            caption: &f.coords[c].label,
            y_desc: &y_desc,
            x_desc: if lowest { "t [s]" } else { "" },
        };
        time_panel(cell, &p, f.t_range, &lines, None)?;
    }
    let mut lines: Vec<Line> = (0..f.nf)
        .map(|i| Line::new(follower_color(i), 1, f.series(|s| f.e1_follower_norm(s, i))))
        .collect();
    // ‖E₁‖ underneath, so a follower that dominates it stays visible on top.
    lines.insert(0, Line::new(BLACK, 2, f.series(|s| s.e1_norm)));
    let unit = if f.coords.iter().all(|c| c.unit == f.coords[0].unit) {
        f.coords[0].unit
    } else {
        ""
    };
    let y_desc = with_unit("‖e₁,ᵢ‖, ‖E₁‖", unit);
    let p = Panel {
        caption: "norms (log scale)",
        y_desc: &y_desc,
        x_desc: "t [s]",
    };
    if let Some(cell) = cells.get(m) {
        log_panel(cell, &p, f.t_range, &lines)?;
    }
    root.present()
}

// ---------------------------------------------------------------------------------------------
// Fig. 5: control effort

fn fig5(f: &Fig, buf: &mut String) -> Res {
    let title = "Control effort of the followers";
    if f.s.is_empty() {
        return empty_figure(buf, title, "no samples recorded");
    }
    if f.m == 0 {
        return empty_figure(buf, title, "the scenario has no coordinates");
    }
    let with_moment = f.m > 3;
    let keys = follower_keys(f);
    let legend_h = legend_row_height(&keys, W as i32);
    let top = TITLE_H + legend_h + 4;
    let root = SVGBackend::with_string(buf, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    draw_title(&root, title)?;
    legend_row(&root, &keys, TITLE_H)?;
    let body = root.clone().shrink((0, top), (W, H - top as u32));
    let panels = stack(&body, if with_moment { 2 } else { 1 });
    let width = if f.nf > 20 { 1 } else { 2 };
    let force: Vec<Line> = (0..f.nf)
        .map(|i| {
            Line::new(
                follower_color(i),
                width,
                f.series(|s| s.force_norm.get(i).copied().unwrap_or(f64::NAN)),
            )
        })
        .collect();
    let (caption, y_desc) = if f.joint {
        ("joint torques", "‖τ‖ [N·m]")
    } else if with_moment {
        ("forces (surge, sway, heave)", "‖τ_force‖ [N]")
    } else {
        ("forces", "‖τ‖ [N]")
    };
    let p = Panel {
        caption,
        y_desc,
        x_desc: if with_moment { "" } else { "t [s]" },
    };
    effort_panel(&panels[0], &p, f.t_range, &force)?;
    if with_moment {
        let moment: Vec<Line> = (0..f.nf)
            .map(|i| {
                Line::new(
                    follower_color(i),
                    width,
                    f.series(|s| s.moment_norm.get(i).copied().unwrap_or(f64::NAN)),
                )
            })
            .collect();
        let p = Panel {
            caption: "moments (roll, pitch, yaw)",
            y_desc: "‖τ_moment‖ [N·m]",
            x_desc: "t [s]",
        };
        effort_panel(&panels[1], &p, f.t_range, &moment)?;
    }
    root.present()
}

/// Effort on a linear scale, or on a log scale when a short peak (typically the initial control
/// jump) would flatten everything else: the peak exceeds 20× the median.
fn effort_panel(area: &Area, p: &Panel, t: (f64, f64), lines: &[Line]) -> Res {
    let mut values: Vec<f64> = lines
        .iter()
        .flat_map(|l| l.pts.iter().map(|&(_, v)| v))
        .filter(|v| v.is_finite())
        .collect();
    values.sort_by(f64::total_cmp);
    let median = values.get(values.len() / 2).copied().unwrap_or(0.0);
    let peak = values.last().copied().unwrap_or(0.0);
    if median > 0.0 && peak > 20.0 * median {
        let caption = format!("{} (log scale)", p.caption);
        log_panel(
            area,
            &Panel {
                caption: &caption,
                ..*p
            },
            t,
            lines,
        )
    } else {
        time_panel(area, p, t, lines, None)
    }
}
