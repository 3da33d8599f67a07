//! Time-series figures: Fig. 4 (e₁ per coordinate), Fig. 5 (effort), the coordinate-against-time
//! stand-ins for low-dimensional scenarios, and the generic [`time_series_figure`].

use super::*;

/// A series to draw.
struct Line {
    color: RGBAColor,
    /// Stroke width [canvas units].
    width: u32,
    pts: Vec<(f64, f64)>,
}

impl Line {
    /// A line `width_px` CSS pixels wide.
    fn new(color: RGBColor, width_px: f64, pts: Vec<(f64, f64)>) -> Self {
        Self {
            color: color.to_rgba(),
            width: uw(width_px),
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

const PANEL_MARGIN: f64 = 6.0;
const PANEL_X_AREA: f64 = 44.0;
const PANEL_Y_AREA: f64 = 72.0;
const PANEL_CAPTION_H: f64 = 20.0;

fn panel_caption(area: &Area, caption: &str) -> Res {
    if caption.is_empty() {
        return Ok(());
    }
    area.draw(&Text::new(
        caption.to_string(),
        (u(PANEL_MARGIN + PANEL_Y_AREA + 4.0), u(PANEL_MARGIN + 2.0)),
        font(LEGEND_PT).pos(Pos::new(HPos::Left, VPos::Top)),
    ))
}

/// A panel's chart builder: margins, label areas and the caption band.
fn panel_builder<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.margin(u(PANEL_MARGIN))
        .margin_top(u(PANEL_MARGIN
            + if caption.is_empty() {
                4.0
            } else {
                PANEL_CAPTION_H
            }))
        // Room for the last time tick's label, centred on the axis end.
        .margin_right(u(PANEL_MARGIN + 10.0))
        .x_label_area_size(u(PANEL_X_AREA))
        .y_label_area_size(u(PANEL_Y_AREA));
    b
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
    let mut chart = panel_builder(area, p.caption).build_cartesian_2d(t.0..t.1, y0..y1)?;
    linear_mesh(&mut chart, p.x_desc, p.y_desc)?;
    if let Some(b) = band {
        draw_band(&chart, b)?;
    }
    for l in lines {
        draw_line(&chart, &l.pts, l.color.stroke_width(l.width), true)?;
    }
    Ok(())
}

/// Fill a band given as its upper edge (time ascending) followed by its lower edge (descending),
/// each edge simplified on the canvas.
fn draw_band(chart: &LinChart, band: &[(f64, f64)]) -> Res {
    if band.len() < 4 {
        return Ok(());
    }
    let px: Vec<(i32, i32)> = band.iter().map(|p| chart.backend_coord(p)).collect();
    let (upper, lower) = px.split_at(px.len() / 2);
    let tol = SIMPLIFY_PX * f64::from(SUB);
    let mut outline = simplify(upper, tol);
    outline.extend(simplify(lower, tol));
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

/// A log-scale panel of positive values against time (zeros and non-finite values skipped),
/// labelled at whole decades.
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
    let empty = values.is_empty();
    // Whole decades from the 1st percentile (isolated dips towards zero are clipped to the bottom)
    // to the peak, at most ten of them.
    let k = values.len() / 100;
    let (lo_e, hi_e) = match (ranked(&mut values, k), highest(&values)) {
        (Some(p01), Some(peak)) => {
            let hi_e = peak.log10().ceil().clamp(-300.0, 300.0);
            let lo_e = p01.log10().floor().max(hi_e - 10.0).min(hi_e - 1.0);
            (lo_e as i32, hi_e as i32)
        }
        _ => (-3, 0),
    };
    let (lo, hi) = (10f64.powi(lo_e), 10f64.powi(hi_e));
    panel_caption(area, p.caption)?;
    let mut chart = panel_builder(area, p.caption).build_cartesian_2d(
        t.0..t.1,
        // Slightly wider than the decades so rounding cannot drop the end ticks.
        (lo * 0.999..hi * 1.001)
            .log_scale()
            .with_key_points(decades(lo_e, hi_e)),
    )?;
    let ts = t.1 - t.0;
    let fx = move |v: &f64| tick_label(*v, ts);
    let fy = |v: &f64| log_tick_label(*v);
    chart
        .configure_mesh()
        .bold_line_style(GRID_GREY.stroke_width(uw(1.0)))
        .light_line_style(TRANSPARENT)
        .axis_style(AXIS_GREY.stroke_width(uw(1.0)))
        .set_all_tick_mark_size(u(5.0))
        .x_labels(7)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(font(TICK_PT))
        .axis_desc_style(font(DESC_PT))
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

/// Title, a legend row under it, and the area left for panels.
fn titled_with_legend<'a>(root: &Area<'a>, page: Page, title: &str, keys: &[Key]) -> Res<Area<'a>> {
    root.fill(&WHITE)?;
    draw_title(root, title)?;
    legend_row(root, keys, u(TITLE_H))?;
    let top = u(TITLE_H + 4.0) + legend_row_height(keys, page.w);
    Ok(root.clone().shrink(
        (0, top),
        (page.w as u32, (page.h - top).max(u(100.0)) as u32),
    ))
}

/// Chosen coordinates against time, one panel each: followers, their equilibria q_d (faint), the
/// leaders (grey) and the leaders' range (the hull's projection onto the coordinate, shaded).
pub(super) fn coordinate_time_figure(
    f: &Fig,
    buf: &mut String,
    coords: &[usize],
    title: &str,
) -> Res<Page> {
    let keys: Vec<Key> = follower_keys(f)
        .into_iter()
        .chain([
            Key::FaintLine(AXIS_GREY, "equilibrium q_d".into()),
            Key::Line(LEADER_GREY, 1.0, "leaders".into()),
            Key::Band("leaders' hull (range)".into()),
        ])
        .collect();
    let page = f.default_page();
    let root = SVGBackend::with_string(buf, page.dim()).into_drawing_area();
    let body = titled_with_legend(&root, page, title, &keys)?;
    let panels = stack(&body, coords.len());
    for (k, (&c, area)) in coords.iter().zip(&panels).enumerate() {
        let mut lines = Vec::new();
        for l in 0..f.nl {
            lines.push(Line::new(LEADER_GREY, 1.0, f.series(|s| f.leader(s, l, c))));
        }
        for i in 0..f.nf {
            let mut qd = Line::new(follower_color(i), 1.0, f.series(|s| f.equilibrium(s, i, c)));
            qd.color = qd.color.mix(0.55);
            lines.push(qd);
        }
        for i in 0..f.nf {
            lines.push(Line::new(
                follower_color(i),
                2.0,
                f.series(|s| f.follower(s, i, c)),
            ));
        }
        let range = |s: &FigureSample| {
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
    root.present()?;
    Ok(page)
}

// ---------------------------------------------------------------------------------------------
// Fig. 4: containment errors

pub(super) fn fig4(f: &Fig, buf: &mut String) -> Res<Page> {
    let title = "Containment errors e₁ of the followers";
    if f.s.is_empty() {
        return empty_figure(f, buf, title, "no samples recorded");
    }
    if f.m == 0 {
        return empty_figure(f, buf, title, "the scenario has no coordinates");
    }
    let m = f.m;
    let cols = if m >= 2 { 2 } else { 1 };
    let coord_rows = m.div_ceil(cols);
    // ‖E1‖ takes the free cell of an odd grid, else a full-width row of its own.
    let norm_in_grid = cols == 2 && m % 2 == 1;
    let rows = coord_rows + usize::from(!norm_in_grid);
    let mut keys = follower_keys(f);
    keys.push(Key::Line(BLACK, 2.0, "‖E₁‖ (all followers)".into()));
    let top_px =
        TITLE_H + 4.0 + f64::from(legend_row_height(&keys, u(f.size.width_px))) / f64::from(SUB);
    let page = f.page((f.size.width_px * 0.75).max(top_px + rows as f64 * FIG4_ROW_H));
    let root = SVGBackend::with_string(buf, page.dim()).into_drawing_area();
    let body = titled_with_legend(&root, page, title, &keys)?;
    let row_areas = stack(&body, rows);
    let mut cells: Vec<Area> = Vec::new();
    for (r, row) in row_areas.iter().enumerate() {
        if r < coord_rows {
            cells.extend(row.split_evenly((1, cols)));
        } else {
            cells.push(row.clone());
        }
    }
    let width = if f.nf > 20 { 1.0 } else { 2.0 };
    for (c, cell) in cells.iter().enumerate().take(m) {
        let lines: Vec<Line> = (0..f.nf)
            .map(|i| Line::new(follower_color(i), width, f.series(|s| f.e1(s, i, c))))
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
        .map(|i| {
            Line::new(
                follower_color(i),
                1.0,
                f.series(|s| f.e1_follower_norm(s, i)),
            )
        })
        .collect();
    // ‖E₁‖ underneath, so a follower that dominates it stays visible on top.
    lines.insert(0, Line::new(BLACK, 2.0, f.series(|s| s.e1_norm)));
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
    root.present()?;
    Ok(page)
}

// ---------------------------------------------------------------------------------------------
// Fig. 5: control effort

pub(super) fn fig5(f: &Fig, buf: &mut String) -> Res<Page> {
    let title = "Control effort of the followers";
    if f.s.is_empty() {
        return empty_figure(f, buf, title, "no samples recorded");
    }
    if f.m == 0 {
        return empty_figure(f, buf, title, "the scenario has no coordinates");
    }
    let with_moment = f.m > 3;
    let keys = follower_keys(f);
    let page = f.default_page();
    let root = SVGBackend::with_string(buf, page.dim()).into_drawing_area();
    let body = titled_with_legend(&root, page, title, &keys)?;
    let panels = stack(&body, if with_moment { 2 } else { 1 });
    let width = if f.nf > 20 { 1.0 } else { 2.0 };
    let norm_lines = |norm: fn(&FigureSample) -> &[f64]| -> Vec<Line> {
        (0..f.nf)
            .map(|i| {
                Line::new(
                    follower_color(i),
                    width,
                    f.series(|s| norm(s).get(i).copied().unwrap_or(f64::NAN)),
                )
            })
            .collect()
    };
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
    if let Some(area) = panels.first() {
        effort_panel(area, &p, f.t_range, &norm_lines(|s| &s.force_norm))?;
    }
    if let (true, Some(area)) = (with_moment, panels.get(1)) {
        let p = Panel {
            caption: "moments (roll, pitch, yaw)",
            y_desc: "‖τ_moment‖ [N·m]",
            x_desc: "t [s]",
        };
        effort_panel(area, &p, f.t_range, &norm_lines(|s| &s.moment_norm))?;
    }
    root.present()?;
    Ok(page)
}

/// Effort on a linear scale, or on a log scale when a short peak (typically the initial control
/// jump) would flatten everything else: the peak exceeds 20× the median.
fn effort_panel(area: &Area, p: &Panel, t: (f64, f64), lines: &[Line]) -> Res {
    if wants_log(lines) {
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

/// Whether a short peak would flatten the rest on a linear axis: the peak exceeds 20× the median.
fn wants_log(lines: &[Line]) -> bool {
    let mut values: Vec<f64> = lines
        .iter()
        .flat_map(|l| l.pts.iter().map(|&(_, v)| v))
        .filter(|v| v.is_finite())
        .collect();
    let k = values.len() / 2;
    let median = ranked(&mut values, k).unwrap_or(0.0);
    let peak = highest(&values).unwrap_or(0.0);
    median > 0.0 && peak > 20.0 * median
}

/// The value of rank `k` (from 0) of `values` in `f64::total_cmp`'s order: what sorting would put
/// at `values[k]`, found in linear time (a full sort of the ~30,000 values of a panel cost more
/// than drawing it). Reorders `values`.
fn ranked(values: &mut [f64], k: usize) -> Option<f64> {
    (k < values.len()).then(|| *values.select_nth_unstable_by(k, f64::total_cmp).1)
}

/// The last of `values` in `f64::total_cmp`'s order (what a sort would put last).
fn highest(values: &[f64]) -> Option<f64> {
    values.iter().copied().max_by(f64::total_cmp)
}

// ---------------------------------------------------------------------------------------------
// Generic time-series figure (reused by other commands, e.g. controller comparisons)

/// One line of a [`time_series_figure`].
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text (the first [`LEGEND_MAX`] series are named, the rest summarised).
    pub label: String,
    /// Colour as `[r, g, b]` (e.g. from [`crate::palette::follower_rgb`]).
    pub rgb: [u8; 3],
    /// Line width [CSS px, 1/96 in] (default in the figures: 2).
    pub width_px: f64,
    /// `(t, value)` points, time ascending; non-finite points are skipped, and on a log axis
    /// values ≤ 0 too.
    pub points: Vec<(f64, f64)>,
}

/// Vertical axis of a [`time_series_figure`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YAxis {
    /// Linear, padded around the data.
    Linear,
    /// Logarithmic, labelled at whole decades (10⁻⁶ … 10¹).
    Log,
    /// Log when a short peak would flatten the rest on a linear axis (peak > 20× median), else linear.
    Auto,
}

/// A figure of several coloured lines against time: title, legend row, one panel.
#[derive(Clone, Copy, Debug)]
pub struct TimeSeriesFigure<'a> {
    /// Title across the top.
    pub title: &'a str,
    /// Small caption at the panel's top left ("" for none).
    pub caption: &'a str,
    /// Horizontal axis description, e.g. "t [s]".
    pub x_label: &'a str,
    /// Vertical axis description with its unit, e.g. "‖E₁‖ [m]".
    pub y_label: &'a str,
    /// Linear, log or automatic vertical axis.
    pub y_axis: YAxis,
    /// The lines, drawn in order (later on top).
    pub series: &'a [Series],
}

/// Draw a [`TimeSeriesFigure`] as SVG at `size` (height ¾ of the width unless given), in the same
/// fonts, sizes and layout as Figs. 2–5; the CLI writes it with `cli::figures::write_figure`.
pub fn time_series_figure(fig: &TimeSeriesFigure, size: &FigureSize) -> anyhow::Result<String> {
    let page = Page::new(
        size.width_px,
        size.height_px.unwrap_or(size.width_px * 0.75),
    );
    let mut keys: Vec<Key> = fig
        .series
        .iter()
        .take(LEGEND_MAX)
        .map(|s| Key::Line(rgb(s.rgb), s.width_px, s.label.clone()))
        .collect();
    if fig.series.len() > LEGEND_MAX {
        keys.push(Key::Text(format!(
            "+{} more",
            fig.series.len() - LEGEND_MAX
        )));
    }
    let lines: Vec<Line> = fig
        .series
        .iter()
        .map(|s| Line::new(rgb(s.rgb), s.width_px, finite(s.points.iter().copied())))
        .collect();
    let mut bounds = Bounds::empty();
    lines.iter().for_each(|l| bounds.add_all(&l.pts));
    let t = match bounds.x {
        (a, b) if a.is_finite() && b > a => (a, b),
        (a, _) if a.is_finite() => (a, a + 1.0),
        _ => (0.0, 1.0),
    };
    let mut buf = String::new();
    let draw = |buf: &mut String| -> Res {
        let root = SVGBackend::with_string(buf, page.dim()).into_drawing_area();
        let body = titled_with_legend(&root, page, fig.title, &keys)?;
        let p = Panel {
            caption: fig.caption,
            y_desc: fig.y_label,
            x_desc: fig.x_label,
        };
        let log = match fig.y_axis {
            YAxis::Linear => false,
            YAxis::Log => true,
            YAxis::Auto => wants_log(&lines),
        };
        if log {
            log_panel(&body, &p, t, &lines)?;
        } else {
            time_panel(&body, &p, t, &lines, None)?;
        }
        root.present()
    };
    draw(&mut buf).map_err(|e| anyhow::anyhow!("drawing \"{}\": {e}", fig.title))?;
    Ok(finish_svg(buf, page))
}
