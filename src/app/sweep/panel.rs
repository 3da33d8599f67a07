//! The Sweep side tab: the form (one or two fields of the running scenario with their ranges,
//! the horizon, the metric), the run controls with progress, and the heatmap that fills in as
//! runs finish. Hovering a cell shows its row; clicking it loads that run into the main view.

use super::{AxisForm, Form, MAX_CELLS, Sweep, short};
use crate::app::{ContainmentApp, theme};
use crate::palette::{ColourScale, viridis_rgb};
use crate::sim::Scenario;
use crate::sweep::METRICS;
use egui::{Color32, RichText};

/// How each metric of [`METRICS`] reads in the panel.
const METRIC_LABELS: [&str; 6] = [
    "containment time [s]",
    "final ‖E1‖",
    "max hull distance (configuration)",
    "max hull distance (position)",
    "peak ‖force‖ [N]",
    "peak ‖moment‖ [N·m]",
];
const _: () = assert!(METRIC_LABELS.len() == METRICS.len());
/// The heatmap's cell height at most [px].
const CELL_MAX_H: f32 = 30.0;

/// The scenario's numeric fields a sweep axis can take, with their values: every number outside
/// the leader and follower lists, and each entry of a numeric list (`controller.gains.k_s[5]`)
/// next to the whole list (a number there means `c·I` for a matrix gain).
pub fn numeric_fields(s: &Scenario) -> Vec<(String, f64)> {
    fn walk(v: &toml::Value, path: &str, out: &mut Vec<(String, f64)>) {
        match v {
            toml::Value::Integer(i) => out.push((path.to_owned(), *i as f64)),
            toml::Value::Float(f) => out.push((path.to_owned(), *f)),
            toml::Value::Table(t) => {
                for (k, v) in t {
                    if path.is_empty() && matches!(k.as_str(), "leaders" | "followers" | "variants")
                    {
                        continue;
                    }
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(v, &p, out);
                }
            }
            toml::Value::Array(a) if a.len() <= 12 && a.iter().all(|x| x.as_float().is_some()) => {
                if let Some(first) = a.first().and_then(toml::Value::as_float) {
                    out.push((path.to_owned(), first));
                }
                for (i, x) in a.iter().enumerate() {
                    walk(x, &format!("{path}[{i}]"), out);
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Ok(root) = toml::Value::try_from(s) {
        walk(&root, "", &mut out);
    }
    out
}

impl ContainmentApp {
    /// The Sweep side tab.
    pub(in crate::app) fn sweep_tab(&mut self, ui: &mut egui::Ui) {
        let dark = self.settings.dark;
        ui.label(
            RichText::new(
                "Run a grid of variants of this scenario (its live edits included) to a horizon \
                 and colour one metric per cell. Each cell is the row `containment sweep` writes \
                 for the same values: the same bits.",
            )
            .small(),
        );
        // Listed only while a picker is open: the scenario goes through TOML to find its numbers,
        // megabytes for a large swarm, not to be done every frame.
        let run = &self.run;
        let fields = || numeric_fields(run.sim().scenario());
        let running = self.sweep.running();
        let form = self
            .sweep
            .form
            .get_or_insert_with(|| Form::for_scenario(self.run.sim().scenario()));
        ui.add_enabled_ui(!running, |ui| {
            egui::Grid::new("sweep_form")
                .num_columns(2)
                .spacing([6.0, 4.0])
                .show(ui, |ui| {
                    axis_row(ui, "x axis", &mut form.x, &fields, false);
                    axis_row(ui, "y axis", &mut form.y, &fields, true);
                    ui.label("horizon");
                    ui.horizontal(|ui| {
                        ui.add(egui::TextEdit::singleline(&mut form.horizon).desired_width(50.0))
                            .accessible_name("sweep horizon");
                        ui.label("s per run");
                    });
                    ui.end_row();
                });
        });
        ui.horizontal(|ui| {
            ui.label("metric");
            let label = METRIC_LABELS.get(form.metric).copied().unwrap_or("?");
            egui::ComboBox::from_id_salt("sweep_metric")
                .selected_text(label)
                .show_ui(ui, |ui| {
                    for (k, l) in METRIC_LABELS.iter().enumerate() {
                        ui.selectable_value(&mut form.metric, k, *l);
                    }
                })
                .response
                .accessible_name("sweep metric");
        });
        let metric = form.metric;

        ui.horizontal(|ui| {
            if running {
                if ui
                    .button("■ Stop")
                    .on_hover_text("Stop; the finished runs stay")
                    .clicked()
                    && let Some(s) = self.sweep.sweep.as_mut()
                {
                    s.cancel();
                }
            } else if ui
                .button(RichText::new("▶ Run sweep").strong())
                .on_hover_text(format!("At most {MAX_CELLS} runs"))
                .clicked()
            {
                self.start_sweep();
            }
            let finished = self
                .sweep
                .sweep
                .as_ref()
                .is_some_and(|s| s.progress().0 > 0);
            if ui
                .add_enabled(finished, egui::Button::new("Export results.csv"))
                .on_hover_text("The finished rows, as `containment sweep` writes them")
                .clicked()
                && let Some(s) = &self.sweep.sweep
            {
                match s.results_csv() {
                    Ok(bytes) => self.files.save(ui.ctx(), "results.csv".into(), bytes),
                    Err(e) => self.error = Some(e),
                }
            }
        });
        if let Some(e) = &self.sweep.error {
            ui.colored_label(
                theme::error_text(dark),
                RichText::new(theme::plain(e)).small(),
            );
        }
        let Some(sweep) = self.sweep.sweep.as_ref() else {
            return;
        };
        let (done, total) = sweep.progress();
        let rate = if sweep.wall_secs > 0.0 {
            done as f64 / sweep.wall_secs
        } else {
            0.0
        };
        let how = match sweep.threads() {
            0 => "time-sliced in frames".to_owned(),
            1 => "on 1 worker thread".to_owned(),
            n => format!("on {n} worker threads"),
        };
        let eta = if sweep.running() && rate > 0.0 {
            format!(" · {:.0} s left", (total - done) as f64 / rate)
        } else {
            String::new()
        };
        ui.add(
            egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                .text(format!("{done}/{total} runs · {rate:.1} runs/s{eta}")),
        );
        ui.label(RichText::new(how).small().weak());
        ui.add_space(4.0);
        if let Some(y) = sweep.plan.paths.get(1) {
            ui.label(RichText::new(format!("rows: {y}")).small().weak());
        }
        let clicked = heatmap(ui, sweep, metric, self.sweep.loaded, dark);
        if let Some(k) = clicked {
            self.load_sweep_run(k);
        }
        if let Some(k) = self.sweep.loaded
            && let Some(s) = &self.sweep.sweep
        {
            ui.label(
                RichText::new(format!(
                    "loaded into the view: run {k} ({})",
                    s.plan.edits(k).join(", ")
                ))
                .small(),
            );
        }
    }

    /// Start the Sweep tab's sweep over the running scenario; a refusal is shown in the tab and
    /// the banner, and the form keeps what was typed.
    pub fn start_sweep(&mut self) {
        let base = self.run.sim().scenario().clone();
        if let Err(e) = self.sweep.start(&base) {
            self.error = Some(theme::plain(&format!("The sweep did not start: {e}")));
        }
    }

    /// Load run `k` of the sweep into the main view (its scenario, from t = 0).
    pub fn load_sweep_run(&mut self, k: usize) {
        let Some(s) = &self.sweep.sweep else {
            return;
        };
        let label = format!("sweep run {k} ({})", s.plan.edits(k).join(", "));
        match s.plan.scenario(k) {
            Ok(scenario) => {
                if self.load_scenario(scenario, &label).is_ok() {
                    self.sweep.loaded = Some(k);
                    self.set_playing(true);
                }
            }
            Err(e) => self.error = Some(theme::plain(&format!("{label}: {e}"))),
        }
    }
}

/// One axis row of the form: the field (typed, or picked from the scenario's numbers), its
/// range and count, and the log toggle.
fn axis_row(
    ui: &mut egui::Ui,
    name: &str,
    a: &mut AxisForm,
    fields: &dyn Fn() -> Vec<(String, f64)>,
    optional: bool,
) {
    ui.label(name);
    ui.vertical(|ui| {
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut a.path)
                    .desired_width(190.0)
                    .hint_text(if optional {
                        "none: one row"
                    } else {
                        "field path"
                    }),
            )
            .accessible_name(format!("sweep {name} field"));
            egui::ComboBox::from_id_salt(format!("sweep_pick_{name}"))
                .selected_text("pick")
                .width(50.0)
                .show_ui(ui, |ui| {
                    if optional && ui.selectable_label(a.path.is_empty(), "(none)").clicked() {
                        a.path.clear();
                    }
                    for (p, v) in fields() {
                        if ui
                            .selectable_label(p == a.path, format!("{p} = {}", short(v)))
                            .clicked()
                        {
                            pick(a, &p, v);
                        }
                    }
                });
        });
        if !a.path.trim().is_empty() {
            ui.horizontal(|ui| {
                ui.label("from");
                ui.add(egui::TextEdit::singleline(&mut a.from).desired_width(52.0))
                    .accessible_name(format!("sweep {name} from"));
                ui.label("to");
                ui.add(egui::TextEdit::singleline(&mut a.to).desired_width(52.0))
                    .accessible_name(format!("sweep {name} to"));
                ui.label("values");
                ui.add(egui::TextEdit::singleline(&mut a.count).desired_width(28.0))
                    .accessible_name(format!("sweep {name} count"));
                ui.checkbox(&mut a.log, "log");
            });
        }
    });
    ui.end_row();
}

/// Fill an axis for field `path` whose value is `v`: seeds and other whole numbers count up
/// from it, other numbers span ½…2× it (log-spaced when positive).
fn pick(a: &mut AxisForm, path: &str, v: f64) {
    a.path = path.to_owned();
    let whole = v.fract() == 0.0 && v.abs() < 1e9 && (path == "seed" || path.ends_with("count"));
    if whole {
        a.from = short(v);
        a.to = short(v + 7.0);
        a.count = "8".into();
        a.log = false;
    } else if v > 0.0 {
        a.from = short(v * 0.5);
        a.to = short(v * 2.0);
        a.count = "5".into();
        a.log = true;
    } else {
        a.from = short(v - 1.0);
        a.to = short(v + 1.0);
        a.count = "5".into();
        a.log = false;
    }
}

/// The heatmap of `metric` (an index into [`METRICS`]), columns along the first axis and rows
/// along the second, the colour bar on the right. Returns the run clicked, if any.
fn heatmap(
    ui: &mut egui::Ui,
    sweep: &Sweep,
    metric: usize,
    loaded: Option<usize>,
    dark: bool,
) -> Option<usize> {
    let plan = &sweep.plan;
    let nx = plan.levels.first().map_or(1, Vec::len);
    let ny = plan.levels.get(1).map_or(1, Vec::len);
    let value = |k: usize| {
        sweep
            .row(k)
            .map(|r| r.metrics.get(metric).copied().unwrap_or(f64::NAN))
    };
    let scale = ColourScale::fit((0..plan.len()).filter_map(value));
    let label_w = 56.0;
    let bar_w = 64.0;
    let width = (ui.available_width() - label_w - bar_w).max(80.0);
    let cell_w = width / nx as f32;
    let cell_h = cell_w.clamp(8.0, CELL_MAX_H);
    let height = cell_h * ny as f32;
    let text_h = 16.0;
    let (rect, response) = ui.allocate_exact_size(
        egui::vec2(label_w + width + bar_w, height + 2.0 * text_h + 4.0),
        egui::Sense::click(),
    );
    let painter = ui.painter_at(rect);
    let grid = egui::Rect::from_min_size(
        rect.min + egui::vec2(label_w, 0.0),
        egui::vec2(width, height),
    );
    let text_colour = ui.visuals().text_color();
    let weak = ui.visuals().weak_text_color();
    let font = egui::FontId::proportional(11.0);
    // Row 0 (the second axis's first value) at the bottom, as in the CLI's heatmaps.
    let cell_rect = |ix: usize, iy: usize| {
        egui::Rect::from_min_size(
            egui::pos2(
                grid.min.x + ix as f32 * cell_w,
                grid.max.y - (iy + 1) as f32 * cell_h,
            ),
            egui::vec2(cell_w, cell_h),
        )
    };
    let missing = if dark {
        Color32::from_gray(70)
    } else {
        Color32::from_gray(200)
    };
    for k in 0..plan.len() {
        let idx = plan.grid_index(k);
        let (ix, iy) = (
            idx.first().copied().unwrap_or(0),
            idx.get(1).copied().unwrap_or(0),
        );
        let r = cell_rect(ix, iy).shrink(0.5);
        match value(k) {
            None => {
                painter.rect_stroke(
                    r,
                    0.0,
                    egui::Stroke::new(1.0, weak.gamma_multiply(0.4)),
                    egui::StrokeKind::Inside,
                );
            }
            Some(v) if v.is_finite() => {
                let [cr, cg, cb] = viridis_rgb(scale.map_or(0.5, |s| s.norm(v)));
                painter.rect_filled(r, 0.0, Color32::from_rgb(cr, cg, cb));
            }
            Some(_) => {
                // No finite value (never contained, diverged): grey, struck through.
                painter.rect_filled(r, 0.0, missing);
                painter.line_segment(
                    [r.left_bottom(), r.right_top()],
                    egui::Stroke::new(1.0, weak),
                );
            }
        }
        if loaded == Some(k) {
            painter.rect_stroke(
                r,
                0.0,
                egui::Stroke::new(2.0, text_colour),
                egui::StrokeKind::Inside,
            );
        }
    }
    // Axis labels: a level every ≥ 44 px along x, every ≥ 14 px along y.
    let every = |n: usize, px: f32, min: f32| ((min / px).ceil() as usize).max(1).min(n.max(1));
    if let Some(levels) = plan.levels.first() {
        let step = every(nx, cell_w, 44.0);
        for (i, l) in levels.iter().enumerate().step_by(step) {
            painter.text(
                egui::pos2(grid.min.x + (i as f32 + 0.5) * cell_w, grid.max.y + 2.0),
                egui::Align2::CENTER_TOP,
                level_text(&l.text),
                font.clone(),
                text_colour,
            );
        }
        painter.text(
            egui::pos2(grid.center().x, grid.max.y + text_h + 2.0),
            egui::Align2::CENTER_TOP,
            &plan.paths[0],
            font.clone(),
            weak,
        );
    }
    if let Some(levels) = plan.levels.get(1) {
        let step = every(ny, cell_h, 14.0);
        for (j, l) in levels.iter().enumerate().step_by(step) {
            painter.text(
                egui::pos2(grid.min.x - 4.0, grid.max.y - (j as f32 + 0.5) * cell_h),
                egui::Align2::RIGHT_CENTER,
                level_text(&l.text),
                font.clone(),
                text_colour,
            );
        }
    }
    // The colour bar.
    let bar = egui::Rect::from_min_size(
        egui::pos2(grid.max.x + 8.0, grid.min.y),
        egui::vec2(10.0, height.max(30.0)),
    );
    if let Some(s) = scale {
        let steps = 32;
        for k in 0..steps {
            let t0 = k as f32 / steps as f32;
            let seg = egui::Rect::from_min_max(
                egui::pos2(
                    bar.min.x,
                    bar.max.y - (t0 + 1.0 / steps as f32) * bar.height(),
                ),
                egui::pos2(bar.max.x, bar.max.y - t0 * bar.height()),
            );
            let [cr, cg, cb] = viridis_rgb(f64::from(t0));
            painter.rect_filled(seg, 0.0, Color32::from_rgb(cr, cg, cb));
        }
        for (t, align) in [
            (0.0, egui::Align2::LEFT_BOTTOM),
            (1.0, egui::Align2::LEFT_TOP),
        ] {
            painter.text(
                egui::pos2(bar.max.x + 3.0, bar.max.y - t * bar.height()),
                align,
                format!("{:.3}", s.value_at(f64::from(t))),
                font.clone(),
                text_colour,
            );
        }
        if s.log {
            painter.text(
                egui::pos2(bar.min.x, bar.max.y + 2.0),
                egui::Align2::LEFT_TOP,
                "log",
                font.clone(),
                weak,
            );
        }
    }

    // Hover and click: the cell under the pointer.
    let at = response.hover_pos().filter(|p| grid.contains(*p)).map(|p| {
        let ix = (((p.x - grid.min.x) / cell_w) as usize).min(nx - 1);
        let iy = (((grid.max.y - p.y) / cell_h) as usize).min(ny - 1);
        ix * ny + iy
    });
    let hovered = at.filter(|&k| k < plan.len());
    if let Some(k) = hovered {
        let edits = plan.edits(k).join("\n");
        let what = match sweep.row(k) {
            None => "not run yet".to_owned(),
            Some(r) => {
                let mut t = format!(
                    "{} = {}",
                    METRIC_LABELS.get(metric).copied().unwrap_or("?"),
                    r.metrics
                        .get(metric)
                        .filter(|v| v.is_finite())
                        .map_or_else(|| "none".to_owned(), |v| format!("{v:.4e}"))
                );
                if let Some(e) = &r.error {
                    t.push_str(&format!("\n{}", theme::plain(e)));
                }
                t.push_str(&format!("\nstate digest {}", r.state_digest));
                t
            }
        };
        response
            .clone()
            .on_hover_text(format!("run {k}\n{edits}\n{what}\nclick: load this run"));
    }
    if hovered.is_none() {
        response
            .clone()
            .on_hover_text("click a cell to load that run");
    }
    (response.clicked() && hovered.is_some_and(|k| sweep.row(k).is_some()))
        .then_some(hovered)
        .flatten()
}

/// A level's text as a label (long floats shortened; the CSV keeps the exact text).
fn level_text(text: &str) -> String {
    text.parse::<f64>()
        .ok()
        .filter(|_| text.len() > 6)
        .map_or_else(|| text.to_owned(), short)
}
