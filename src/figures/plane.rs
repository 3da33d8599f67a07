//! Figs. 2 and 3: plane views (top, front) of the follower paths with the leaders' hull at
//! labelled instants, and the labels placed so they do not overlap.

use super::*;

/// Everything drawn at one labelled instant of a plane view.
struct Instant {
    t: f64,
    /// Closed outline of the hull's projection (1 point, a segment, or a polygon).
    hull: Vec<(f64, f64)>,
    followers: Vec<(f64, f64)>,
    equilibria: Vec<(usize, (f64, f64))>,
}

pub(super) fn fig2(f: &Fig, buf: &mut String) -> Res<Page> {
    if f.s.is_empty() {
        return empty_figure(f, buf, "Top view", "no samples recorded");
    }
    match f.m {
        0 => empty_figure(f, buf, "Top view", "the scenario has no coordinates"),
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

pub(super) fn fig3(f: &Fig, buf: &mut String) -> Res<Page> {
    if f.s.is_empty() {
        return empty_figure(f, buf, "Front view", "no samples recorded");
    }
    match f.m {
        0 => empty_figure(f, buf, "Front view", "the scenario has no coordinates"),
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

fn plane_figure(f: &Fig, buf: &mut String, a: usize, b: usize, title: &str) -> Res<Page> {
    let marks = vec![
        Key::Line(LEADER_GREY, 1.0, "leaders".into()),
        Key::Outline("leaders' hull".into()),
        Key::Square("follower q".into()),
        Key::Circle("equilibrium q_d".into()),
    ];
    let groups = [follower_keys(f), marks];
    // A narrow figure (one journal column) cannot spare a legend column: rows on top instead,
    // and (unless the height is given) the figure grows by them so the plot keeps its ¾ shape.
    let narrow = f.size.width_px < NARROW_PX;
    let row_keys: Vec<Key> = groups.iter().flatten().map(clone_key).collect();
    let rows_h = legend_row_height(&row_keys, u(f.size.width_px));
    let page = if narrow {
        f.page(f.size.width_px * 0.75 + f64::from(rows_h) / f64::from(SUB))
    } else {
        f.default_page()
    };
    let (legend_w, legend_h) = if narrow {
        (0, rows_h)
    } else {
        (legend_column_width(&groups), 0)
    };
    let root = SVGBackend::with_string(buf, page.dim()).into_drawing_area();
    root.fill(&WHITE)?;
    draw_title(&root, title)?;
    let (plot_area, legend_area) = root.split_horizontally(page.w - legend_w);

    let followers: Vec<Vec<(f64, f64)>> = (0..f.nf)
        .map(|i| f.path(|s| (f.follower(s, i, a), f.follower(s, i, b))))
        .collect();
    let leaders: Vec<Vec<(f64, f64)>> = (0..f.nl)
        .map(|l| f.path(|s| (f.leader(s, l, a), f.leader(s, l, b))))
        .collect();
    let instants: Vec<Instant> = f
        .instants
        .iter()
        .filter_map(|&k| f.s.get(k))
        .map(|s| {
            let pts: Vec<[f64; 2]> = (0..f.nl)
                .map(|l| [f.leader(s, l, a), f.leader(s, l, b)])
                .collect();
            let mut hull: Vec<(f64, f64)> = hull_2d(&pts)
                .iter()
                .filter_map(|&j| pts.get(j).map(|p| (p[0], p[1])))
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
    let (ml, mr, mb, x_area, y_area) = (u(8.0), u(18.0), u(8.0), u(52.0), u(78.0));
    let mt = u(TITLE_H + 8.0) + legend_h;
    let pw = f64::from((page.w - legend_w - ml - mr - y_area).max(u(50.0)));
    let ph = f64::from((page.h - mt - mb - x_area).max(u(50.0)));
    let (mut x0, mut x1) = padded(bounds.x, 0.04);
    let (mut y0, mut y1) = padded(bounds.y, 0.04);
    let per_unit = ((x1 - x0) / pw).max((y1 - y0) / ph);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (x0, x1) = (cx - per_unit * pw / 2.0, cx + per_unit * pw / 2.0);
    (y0, y1) = (cy - per_unit * ph / 2.0, cy + per_unit * ph / 2.0);

    let mut chart = ChartBuilder::on(&plot_area)
        .margin_left(ml)
        .margin_right(mr)
        .margin_top(mt)
        .margin_bottom(mb)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    linear_mesh(&mut chart, &f.coords[a].axis(), &f.coords[b].axis())?;

    let mut drawn: Vec<Vec<(i32, i32)>> = Vec::new();
    for p in &leaders {
        drawn.push(draw_line(
            &chart,
            p,
            LEADER_GREY.stroke_width(uw(1.0)),
            false,
        )?);
    }
    let width = if f.nf > 20 { 1.0 } else { 2.0 };
    for (i, p) in followers.iter().enumerate() {
        drawn.push(draw_line(
            &chart,
            p,
            follower_color(i).stroke_width(uw(width)),
            false,
        )?);
    }
    for inst in &instants {
        match inst.hull.len() {
            0 => {}
            1 => {
                chart.draw_series(std::iter::once(Cross::new(
                    inst.hull[0],
                    u(5.0),
                    HULL_BLACK.stroke_width(uw(2.0)),
                )))?;
            }
            _ => {
                chart.draw_series(std::iter::once(PathElement::new(
                    inst.hull.clone(),
                    HULL_BLACK.stroke_width(uw(2.0)),
                )))?;
            }
        }
    }
    let sq = u(4.0);
    for inst in &instants {
        chart.draw_series(inst.followers.iter().map(|&p| {
            EmptyElement::at(p) + Rectangle::new([(-sq, -sq), (sq, sq)], HULL_BLACK.filled())
        }))?;
    }
    for inst in &instants {
        chart.draw_series(
            inst.equilibria
                .iter()
                .map(|&(i, p)| Circle::new(p, uw(6.0), follower_color(i).stroke_width(uw(2.0)))),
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
    let mark = u(7.0);
    for inst in &instants {
        scene.hulls.push(inst.hull.iter().map(px).collect());
        for p in inst
            .followers
            .iter()
            .chain(inst.equilibria.iter().map(|(_, p)| p))
        {
            let (x, y) = px(p);
            let (x, y) = (x as i32, y as i32);
            scene
                .markers
                .push(Rect(x - mark, y - mark, x + mark, y + mark));
        }
    }
    for p in &drawn {
        let pts: Vec<(f64, f64)> = p
            .iter()
            .map(|&(x, y)| (f64::from(x), f64::from(y)))
            .collect();
        scene.paths.extend(along(&pts, f64::from(u(4.0))));
    }
    let mut placed: Vec<Rect> = Vec::new();
    for (k, inst) in instants.iter().enumerate() {
        if inst.hull.is_empty() {
            continue;
        }
        let text = format!("t = {} s", fmt_time(inst.t));
        let size = (
            text_width(&text, NOTE_PT) + u(6.0),
            text_height(NOTE_PT) + u(4.0),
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
            font(NOTE_PT).pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
    }

    if narrow {
        legend_row(&root, &row_keys, u(TITLE_H))?;
    } else {
        legend_column(&legend_area, &groups, u(TITLE_H + 20.0))?;
    }
    root.present()?;
    Ok(page)
}

fn clone_key(k: &Key) -> Key {
    match k {
        Key::Line(c, w, s) => Key::Line(*c, *w, s.clone()),
        Key::FaintLine(c, s) => Key::FaintLine(*c, s.clone()),
        Key::Square(s) => Key::Square(s.clone()),
        Key::Circle(s) => Key::Circle(s.clone()),
        Key::Outline(s) => Key::Outline(s.clone()),
        Key::Band(s) => Key::Band(s.clone()),
        Key::Text(s) => Key::Text(s.clone()),
    }
}

/// A canvas rectangle (left, top, right, bottom).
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

/// Points every `step` canvas units along a polyline (its vertices included).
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

/// What the "t = … s" labels of a plane view must avoid, in canvas units.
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
        let Some(hull) = self.hulls.get(k) else {
            return Rect(self.plot.0, self.plot.1, self.plot.0 + w, self.plot.1 + h);
        };
        let n = hull.len().max(1) as f64;
        let c = hull
            .iter()
            .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
        let (hw, hh) = (f64::from(w) / 2.0, f64::from(h) / 2.0);
        let gap = f64::from(u(5.0));
        let mut centres: Vec<(f64, f64)> = Vec::new();
        for v in hull {
            let (dx, dy) = (v.0 - c.0, v.1 - c.1);
            let len = dx.hypot(dy);
            let (ux, uy) = if len > f64::from(SUB) {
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
        let outlines: Vec<Vec<(f64, f64)>> = self
            .hulls
            .iter()
            .map(|p| along(p, f64::from(u(3.0))))
            .collect();
        // Scored in pixels (areas in px², distances in px), whatever the canvas resolution.
        let (px, px2) = (f64::from(SUB), f64::from(SUB * SUB));
        let score = |r: Rect| -> f64 {
            let outside = (r.area() - r.overlap(self.plot)) as f64 / px2;
            let labels = placed.iter().map(|&p| r.overlap(p)).sum::<i64>() as f64 / px2;
            let marks = self.markers.iter().map(|&m| r.overlap(m)).sum::<i64>() as f64 / px2;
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
            let own = outlines.get(k).map_or(f64::INFINITY, dist) / px;
            let other = outlines
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, o)| dist(o) / px)
                .fold(f64::INFINITY, f64::min);
            let ambiguous = (own + 6.0 - other).max(0.0);
            outside * 100.0
                + labels * 100.0
                + marks * 3.0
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
