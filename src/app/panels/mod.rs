//! The app's panels: the top bar (menus, run controls, the error banner), the history
//! scrubber, the side panel and its tabs, the plot panel, the 3D view or its flat stand-in
//! without a GPU (view.rs) and the swarm form (swarm_form.rs). [`ContainmentApp::ui_root`] lays
//! them out; the state they act on, and every action they take, lives in the parent module.

use super::stepper::Speed;
use super::{
    ContainmentApp, DT_CHOICES, EIGEN_UI_LIMIT, SideTab, compare, gains, plots, theme, topology,
};
use crate::export;
use crate::sim::presets;
use egui::{Color32, RichText};

mod swarm_form;
mod view;

impl ContainmentApp {
    pub(super) fn top_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("Scenario", |ui| {
                ui.label(RichText::new("Presets").strong());
                for p in presets::PRESETS {
                    if ui.button(p.name).on_hover_text(p.summary).clicked() {
                        let _ = self.load_preset(p.name);
                        ui.close();
                    }
                }
                if ui
                    .button("Swarm…")
                    .on_hover_text("Generate N followers behind L leaders on a sparse graph")
                    .clicked()
                {
                    self.swarm_form = true;
                    ui.close();
                }
                ui.separator();
                if ui
                    .button("Open scenario file…")
                    .on_hover_text("TOML or JSON; or drop the file on the window")
                    .clicked()
                {
                    self.files.open_scenario(ui.ctx());
                    ui.close();
                }
                if ui.button("Save scenario (with live edits)…").clicked() {
                    let s = self.run.sim().scenario();
                    self.files.save(
                        ui.ctx(),
                        format!("{}.toml", s.name),
                        s.to_toml().into_bytes(),
                    );
                    ui.close();
                }
                if ui.button("Download recorded run (CSV)…").clicked() {
                    let name = format!("{}-trajectory.csv", self.run.sim().scenario().name);
                    self.files
                        .save(ui.ctx(), name, export::csv_string(&self.run).into_bytes());
                    ui.close();
                }
                ui.separator();
                if ui
                    .button("Copy link to this experiment")
                    .on_hover_text("The scenario with every live edit, the variants, the time, camera and plots, as one link")
                    .clicked()
                {
                    self.copy_link(ui.ctx());
                    ui.close();
                }
                if ui.button("Open link…").clicked() {
                    self.link_form.open = true;
                    ui.close();
                }
                ui.separator();
                if ui.button("Reload scenario (discard live edits)").clicked() {
                    let (s, src, origin) =
                        (self.original.clone(), self.source.clone(), self.origin.clone());
                    if self.load_scenario(s, &src).is_ok() {
                        self.origin = origin;
                    }
                    ui.close();
                }
            });
            ui.menu_button("Export", |ui| self.export_menu(ui));
            ui.menu_button("View", |ui| {
                ui.checkbox(
                    &mut self.settings.side_panel,
                    "Side panel (gains, topology, checks)",
                );
                ui.checkbox(&mut self.settings.dark, "Dark theme");
            });
            ui.separator();
            let s = self.run.sim().scenario();
            ui.label(RichText::new(&s.name).strong())
                .on_hover_text(theme::plain(&format!(
                    "{}\n\nfrom {}",
                    s.description, self.source
                )));
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                let icon = if self.settings.dark {
                    "◐ Light theme"
                } else {
                    "◑ Dark theme"
                };
                if ui
                    .button(icon)
                    .on_hover_text("Switch between the light and the dark theme")
                    .clicked()
                {
                    self.settings.dark = !self.settings.dark;
                }
                if ui
                    .button("Copy link")
                    .on_hover_text("Copy a link to this experiment: opening it anywhere runs the same scenario to the same time")
                    .clicked()
                {
                    self.copy_link(ui.ctx());
                }
            });
        });
        ui.horizontal(|ui| self.run_controls(ui));
        if let Some(e) = self.error.clone() {
            let dark = self.settings.dark;
            egui::Frame::new()
                .fill(if dark {
                    Color32::from_rgb(0x4a, 0x1c, 0x1c)
                } else {
                    Color32::from_rgb(0xfd, 0xe2, 0xe2)
                })
                .inner_margin(6.0)
                .corner_radius(4.0)
                .show(ui, |ui| {
                    ui.horizontal(|ui| {
                        ui.colored_label(theme::error_text(dark), RichText::new(e).strong());
                        if ui.small_button("Dismiss").clicked() {
                            self.error = None;
                        }
                    });
                });
        }
    }

    /// The embedded page's bar (`?ui=minimal`): play, the time, and a way to the full app.
    pub(super) fn minimal_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let play_text = if self.playing && self.scrub.is_none() {
                "‖ Pause"
            } else {
                "▶ Play"
            };
            if ui.button(play_text).on_hover_text("Space").clicked() {
                self.toggle_play();
            }
            let sim = self.run.sim();
            ui.label(RichText::new(format!("t = {:.2} s", sim.time_secs())).monospace());
            ui.label(RichText::new(&sim.scenario().name).strong());
            #[cfg(target_arch = "wasm32")]
            if let Some(full) = super::web::page_address() {
                let full = full.replace("ui=minimal", "ui=full");
                let frag = self.experiment().to_fragment();
                ui.hyperlink_to("Open in the full app ↗", format!("{full}#{frag}"));
            }
        });
        if let Some(e) = self.error.clone() {
            ui.colored_label(theme::error_text(self.settings.dark), e);
        }
    }

    /// Put the experiment's link on the clipboard (and, on the web, in the address bar).
    pub(super) fn copy_link(&mut self, ctx: &egui::Context) {
        let exp = self.experiment();
        #[cfg(target_arch = "wasm32")]
        let base = super::web::page_address().unwrap_or_default();
        #[cfg(not(target_arch = "wasm32"))]
        let base = String::new();
        let link = exp.to_link(&base);
        #[cfg(target_arch = "wasm32")]
        super::web::push_fragment(&exp.to_fragment());
        ctx.copy_text(link.clone());
        log::info!("containment: experiment link: {link}");
        self.notice = Some(format!(
            "link copied ({} characters): it opens this scenario at t = {:.3} s",
            link.len(),
            exp.t
        ));
        self.last_link = Some(link);
    }

    /// The Gains tab's sliders (also shown inside the Learn tab); an applied edit re-checks Theorem 1.
    pub(super) fn gains_panel(&mut self, ui: &mut egui::Ui) {
        let out = gains::gains_ui(
            ui,
            &mut self.run,
            &mut self.gain_target,
            &mut self.gain_error,
            self.settings.dark,
        );
        if out.applied {
            self.check_dirty = true;
        }
    }

    fn run_controls(&mut self, ui: &mut egui::Ui) {
        let play_text = if self.playing && self.scrub.is_none() {
            "‖ Pause"
        } else {
            "▶ Play"
        };
        if ui.button(play_text).on_hover_text("Space").clicked() {
            self.toggle_play();
        }
        if ui
            .button("⇥ Step")
            .on_hover_text("One RK4 step of dt")
            .clicked()
        {
            self.scrub = None;
            self.set_playing(false);
            self.step_once();
        }
        if ui
            .button("↺ Reset")
            .on_hover_text("Restart at t = 0, keeping the live gain and topology edits")
            .clicked()
        {
            self.reset();
        }
        ui.separator();
        ui.label("Speed").on_hover_text(
            "max: the simulation takes most of each frame (frames kept under about 45 ms); the top bar shows the real-time factor it reaches",
        );
        egui::ComboBox::from_id_salt("speed")
            .width(64.0)
            .selected_text(self.settings.speed.label())
            .show_ui(ui, |ui| {
                for s in Speed::CHOICES {
                    if ui
                        .selectable_label(self.settings.speed == s, s.label())
                        .clicked()
                    {
                        self.settings.speed = s;
                        self.stepper.clear_debt();
                    }
                }
            })
            .response
            .accessible_name("simulation speed");
        ui.label("dt");
        let dt = self.run.sim().dt_secs();
        let mut pick = None;
        egui::ComboBox::from_id_salt("dt")
            .width(80.0)
            .selected_text(format!("{dt} s"))
            .show_ui(ui, |ui| {
                for c in DT_CHOICES {
                    if ui
                        .selectable_label((c - dt).abs() < 1e-15, format!("{c} s"))
                        .clicked()
                    {
                        pick = Some(c);
                    }
                }
            })
            .response
            .accessible_name("step size dt")
            .on_hover_text(
                "Fixed RK4 step. Changing it restarts the run at t = 0 (with the live edits).",
            );
        if let Some(c) = pick
            && (c - dt).abs() > 1e-15
        {
            self.set_dt(c);
        }
        ui.separator();
        let t = self.run.sim().time_secs();
        ui.label(RichText::new(format!("t = {t:8.3} s")).monospace().strong());
        let rtf = self.stepper.real_time_factor();
        if self.playing && self.scrub.is_none() {
            if self.stepper.behind() {
                ui.colored_label(theme::verdict(Some(false), self.settings.dark), format!("can't keep up: achieved {rtf:.2}× real time"))
                    .on_hover_text("The simulation gets a bounded time budget per frame so the UI stays responsive.");
            } else {
                ui.label(format!("{rtf:.2}× real time"));
            }
        } else if self.scrub.is_some() {
            ui.label("looking back (paused)");
        } else {
            ui.label("paused");
        }
        ui.label(RichText::new(format!("{:.0} fps", self.frames.fps())).weak());
        if let Some(tc) = self.run.containment_time() {
            ui.colored_label(
                theme::verdict(Some(true), self.settings.dark),
                format!("contained since t = {tc:.2} s"),
            );
        }
        if let Some(n) = self.notice.clone() {
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if ui.small_button("×").clicked() {
                    self.notice = None;
                }
                ui.label(RichText::new(n).weak());
            });
        }
    }

    pub(super) fn scrubber(&mut self, ui: &mut egui::Ui) {
        let samples = self.run.recorder().samples();
        let (Some(first), Some(last)) = (
            samples.first().map(|s| s.t_secs),
            samples.last().map(|s| s.t_secs),
        ) else {
            ui.label("no history yet");
            return;
        };
        let n = samples.len();
        let stride = self.run.recorder().stride();
        let interval =
            self.run.sim().dt_secs() * self.run.record_every_steps() as f64 * stride as f64;
        ui.horizontal(|ui| {
            ui.label(RichText::new("History").strong());
            let mut t = self.scrub.unwrap_or(last);
            let w = (ui.available_width() - 520.0).max(160.0);
            ui.spacing_mut().slider_width = w;
            let resp = ui.add(egui::Slider::new(&mut t, first..=last.max(first + 1e-9)).text("time [s]").smart_aim(false));
            if resp.changed() {
                self.scrub = Some(t);
                self.playing = false;
                self.stepper.clear_debt();
            }
            if let Some(ts) = self.scrub {
                if ui.button("▶ Resume from now").on_hover_text("Go back to the present and continue").clicked() {
                    self.scrub = None;
                    self.set_playing(true);
                }
                if ui.button("↺ Re-simulate from here").on_hover_text("Drop the later history and continue from this instant with the current gains and topology").clicked() {
                    if self.resimulate_from(ts) {
                        self.set_playing(true);
                    } else {
                        self.error = Some(format!("could not go back to t = {ts:.3} s"));
                    }
                }
            } else {
                ui.label(RichText::new("live").weak());
            }
            ui.label(RichText::new(format!("{n} samples, every {interval:.3} s (bounded memory)")).small().weak());
        });
    }

    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        let dark = self.settings.dark;
        // Borrowed, not cloned: a 10,000-follower scenario is megabytes.
        let s = self.run.sim().scenario();
        ui.horizontal(|ui| {
            ui.heading(&s.name);
            ui.label(
                RichText::new(format!(
                    "{} leaders, {} followers, m = {}",
                    s.leaders.len(),
                    s.followers.len(),
                    s.dim
                ))
                .small(),
            );
        });
        if !s.assumed.is_empty() {
            let list: Vec<String> = s
                .assumed
                .iter()
                .map(|a| theme::plain(&format!("• {a}")))
                .collect();
            ui.colored_label(
                theme::verdict(None, dark),
                format!(
                    "● {} assumption(s) not from the paper (Scenario tab)",
                    s.assumed.len()
                ),
            )
            .on_hover_text(list.join("\n"));
        }
        ui.horizontal_wrapped(|ui| {
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Learn,
                RichText::new("Learn").strong(),
            )
            .on_hover_text("A guided tour of the paper, one step at a time");
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Gains,
                RichText::new("Gains (live)").strong(),
            );
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Topology,
                RichText::new("Topology (live)").strong(),
            );
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Scenario,
                RichText::new("Scenario & checks").strong(),
            );
            let label = if self.compare.is_active() {
                format!("Compare ({})", self.compare.entries().len() + 1)
            } else {
                "Compare".to_owned()
            };
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Compare,
                RichText::new(label).strong(),
            );
            let label = if self.sweep.running() {
                let (done, total) = self.sweep.sweep.as_ref().map_or((0, 0), |s| s.progress());
                format!("Sweep ({done}/{total})")
            } else {
                "Sweep".to_owned()
            };
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Sweep,
                RichText::new(label).strong(),
            );
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Vehicle,
                RichText::new("Vehicle").strong(),
            );
            ui.selectable_value(
                &mut self.settings.side_tab,
                SideTab::Equations,
                RichText::new("Equations").strong(),
            );
        });
        ui.separator();
        egui::ScrollArea::vertical()
            .id_salt("side_scroll")
            .auto_shrink([false, false])
            .show(ui, |ui| match self.settings.side_tab {
                SideTab::Gains => self.gains_panel(ui),
                SideTab::Topology => {
                    self.topo.set_focus(self.learn.focus());
                    let check = self.check.as_ref();
                    if topology::topology_ui(ui, &mut self.run, &mut self.topo, check, dark) {
                        self.check_dirty = true;
                    }
                }
                SideTab::Scenario => self.scenario_tab(ui),
                SideTab::Sweep => self.sweep_tab(ui),
                SideTab::Vehicle => self.vehicle_tab(ui),
                SideTab::Equations => self.equations_tab(ui),
                SideTab::Learn => self.learn_tab(ui),
                SideTab::Compare => {
                    let was = self.compare.is_active();
                    let refused = self.compare.error.clone();
                    compare::panel::compare_ui(
                        ui,
                        &mut self.compare,
                        &mut self.run,
                        self.stopped.as_ref(),
                        dark,
                    );
                    if !was && self.compare.is_active() {
                        self.settings.plots.tab = plots::PlotTab::Compare;
                    }
                    if let Some(e) = &self.compare.error
                        && refused.as_ref() != Some(e)
                    {
                        // The form keeps what was typed; the banner says what to fix.
                        self.error = Some(format!("The variant was not added: {e}"));
                    }
                }
            });
    }

    fn scenario_tab(&self, ui: &mut egui::Ui) {
        let dark = self.settings.dark;
        let s = self.run.sim().scenario();
        ui.label(RichText::new(theme::plain(&s.description)).small());
        let mut kinds: Vec<&str> = self
            .run
            .sim()
            .models()
            .iter()
            .map(|m| m.kind_name())
            .collect();
        kinds.dedup();
        ui.label(
            RichText::new(format!(
                "followers: {}; dt = {} s; from {}",
                kinds.join(", "),
                s.integration.dt_secs,
                self.source
            ))
            .small(),
        );
        if !s.assumed.is_empty() {
            ui.add_space(4.0);
            ui.colored_label(
                theme::verdict(None, dark),
                RichText::new("Assumed (not from the paper)").strong(),
            );
            for a in &s.assumed {
                ui.label(
                    RichText::new(theme::plain(&format!("• {a}")))
                        .small()
                        .color(theme::verdict(None, dark)),
                );
            }
        }
        ui.add_space(4.0);
        ui.label(RichText::new("The paper's assumptions").strong());
        match &self.check {
            Some(c) => {
                for a in &c.assumptions {
                    let word = match a.holds {
                        Some(true) => "● holds",
                        Some(false) => "● fails",
                        None => "○ cannot be decided",
                    };
                    ui.colored_label(theme::verdict(a.holds, dark), format!("{}: {word}", a.name));
                    ui.label(RichText::new(theme::plain(&a.detail)).small());
                }
                for w in &c.warnings {
                    ui.colored_label(
                        theme::verdict(None, dark),
                        theme::plain(&format!("Warning: {}: {}", w.field, w.message)),
                    );
                }
            }
            None => {
                ui.label(format!("not computed for more than {EIGEN_UI_LIMIT} followers (use `containment check`)"));
            }
        }
    }

    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        let t = self.scrub.unwrap_or_else(|| self.run.sim().time_secs());
        if let Some(tc) = plots::plots_ui(
            ui,
            &self.run,
            &mut self.plot_cache,
            &mut self.settings.plots,
            &mut self.plot_followers,
            t,
            self.scrub.is_some(),
            &self.compare.series(&self.run),
        ) {
            self.scrub = Some(tc);
            self.playing = false;
            self.stepper.clear_debt();
        }
    }
}

/// "2nd", "3rd", "4th", "11th", "21st".
pub(super) fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}
