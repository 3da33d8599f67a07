//! The app's panels: the top bar (menus, run controls, the error banner), the history
//! scrubber, the side panel and its tabs, the plot panel, the 3D view (or its flat stand-in
//! without a GPU) and the swarm form. [`ContainmentApp::ui_root`] lays them out; the state they
//! act on, and every action they take, lives in the parent module.

use super::stepper::Speed;
use super::{
    ContainmentApp, DT_CHOICES, EIGEN_UI_LIMIT, FLAT_SHAPES_LIMIT, SideTab, build, compare, gains,
    plots, scene, theme, topology,
};
use crate::export;
use crate::sim::presets::{self, SwarmGraph, SwarmModel};
use build::Instant3d;
use egui::{Color32, RichText};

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

    pub(super) fn view(&mut self, ui: &mut egui::Ui, gpu: bool) {
        let at = Instant3d::at(&self.run, self.scrub);
        let scene = self.scene_at(&at);
        if self.compare.is_active() {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new("Compare:").small().strong());
                for s in self.compare.series(&self.run) {
                    ui.label(
                        RichText::new(format!("● {}", s.name))
                            .small()
                            .color(s.color),
                    );
                }
                ui.label(
                    RichText::new(
                        "· a colour family per variant, lighter shades for later followers",
                    )
                    .small()
                    .weak(),
                );
            });
        }
        let nf = self.run.sim().num_followers();
        let stride = build::trail_stride(nf);
        if stride > 1 {
            ui.label(
                RichText::new(format!(
                    "{nf} followers: trails and equilibrium rings for every {} follower only ({} of {nf})",
                    ordinal(stride),
                    nf.div_ceil(stride)
                ))
                .small()
                .weak(),
            );
        }
        if self.scrub.is_some() {
            ui.label(
                RichText::new(format!(
                    "showing the recorded state at t = {:.3} s",
                    at.t_secs
                ))
                .strong(),
            );
        }
        self.highlight_legend(ui);
        if !gpu {
            ui.checkbox(&mut self.settings.view3d.forces, "Forces");
        }
        if self.settings.view3d.forces
            && let Some(text) = build::arrows::legend(&self.run, at.t_secs)
        {
            ui.label(RichText::new(text).small());
        }
        if gpu {
            self.settings.view3d.ui(ui, &scene);
        } else {
            flat_view(ui, &scene);
        }
    }

    /// The scene the view draws at `at`: the run, Compare mode's variants and, with the "Forces"
    /// toggle, the buoyancy and current arrows.
    pub fn scene_at(&self, at: &Instant3d) -> scene::Scene3d {
        let mut scene = build::build_scene(&self.run, at);
        if self.settings.view3d.forces {
            scene
                .polylines
                .extend(build::arrows::force_arrows(&self.run, at));
        }
        self.compare.add_to_scene(&mut scene, self.scrub);
        if let Some(h) = self.learn.highlight() {
            let lines = build::highlight::polylines(&self.run, at, h, self.settings.dark);
            scene.polylines.extend(lines);
        }
        scene
    }

    /// The scene the view draws now (live, or at the scrubbed instant).
    pub fn scene(&self) -> scene::Scene3d {
        self.scene_at(&Instant3d::at(&self.run, self.scrub))
    }

    pub(super) fn swarm_window(&mut self, ctx: &egui::Context) {
        if !self.swarm_form {
            return;
        }
        let mut open = true;
        egui::Window::new("Generate a swarm")
            .open(&mut open)
            .resizable(false)
            .collapsible(false)
            .show(ctx, |ui| self.swarm_form_ui(ui));
        if !open {
            self.swarm_form = false;
        }
    }

    /// The "Swarm…" form: N, L, graph and its parameter, model, seed, Generate.
    fn swarm_form_ui(&mut self, ui: &mut egui::Ui) {
        let mut spec = self.settings.swarm;
        // The form offers 10 … 10,000 followers (the generator takes up to 1,000,000).
        spec.followers = spec.followers.clamp(10, 10_000);
        spec.leaders = spec.leaders.clamp(1, 16);
        ui.add(
            egui::Slider::new(&mut spec.followers, 10..=10_000)
                .logarithmic(true)
                .text("followers N"),
        );
        ui.add(egui::Slider::new(&mut spec.leaders, 1..=16).text("leaders L"))
            .on_hover_text(
                "4: the paper's inclined rectangle; otherwise a circle through its corners",
            );
        ui.horizontal(|ui| {
            ui.label("graph");
            let ring = matches!(spec.graph, SwarmGraph::RingLattice { .. });
            if ui.selectable_label(ring, "ring lattice + chords").clicked() && !ring {
                spec.graph = SwarmGraph::RingLattice { k: 2 };
            }
            if ui.selectable_label(!ring, "random geometric").clicked() && ring {
                spec.graph = SwarmGraph::RandomGeometric { radius: 1.5 };
            }
        });
        match &mut spec.graph {
            SwarmGraph::RingLattice { k } => {
                ui.add(egui::Slider::new(k, 1..=10).text("k (neighbours each side)"));
            }
            SwarmGraph::RandomGeometric { radius } => {
                ui.add(
                    egui::Slider::new(
                        radius,
                        *presets::swarm::RADIUS_RANGE.start()..=*presets::swarm::RADIUS_RANGE.end(),
                    )
                    .text("radius [mean spacings]"),
                );
            }
        }
        if let Some(r) = spec.geometric_radius() {
            let unit = if spec.model == SwarmModel::TwoLinkArm {
                "rad"
            } else {
                "m"
            };
            ui.label(
                RichText::new(format!("= {r:.3} {unit} for {} followers", spec.followers))
                    .small()
                    .weak(),
            );
        }
        ui.horizontal(|ui| {
            ui.label("model");
            egui::ComboBox::from_id_salt("swarm_model")
                .selected_text(spec.model.label())
                .show_ui(ui, |ui| {
                    for mdl in SwarmModel::ALL {
                        ui.selectable_value(&mut spec.model, mdl, mdl.label());
                    }
                })
                .response
                .accessible_name("swarm model");
        });
        ui.horizontal(|ui| {
            ui.label("seed");
            ui.add(egui::DragValue::new(&mut spec.seed))
                .accessible_name("swarm seed");
        });
        self.settings.swarm = spec;
        if spec.followers > EIGEN_UI_LIMIT {
            ui.label(
                RichText::new(format!(
                    "Above {EIGEN_UI_LIMIT} followers the checks skip L_B's eigenvalues, the graph is summarised above {} and plots show swarm percentiles.",
                    topology::MAX_DRAWN_GRAPH
                ))
                .small()
                .weak(),
            );
        }
        if ui.button("Generate").clicked() {
            let _ = self.generate_swarm(spec);
        }
        if let Some(e) = &self.swarm_error {
            ui.colored_label(theme::error_text(self.settings.dark), theme::plain(e));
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

/// A top view (x–y) painted by egui, standing in for the 3D view when there is no GPU.
fn flat_view(ui: &mut egui::Ui, scene: &scene::Scene3d) {
    ui.label(
        RichText::new("3D view unavailable (no wgpu render state): flat top view (x–y)").weak(),
    );
    let size = ui.available_size().max(egui::vec2(50.0, 50.0));
    let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let pts = scene
        .leaders
        .iter()
        .chain(scene.followers.iter().map(|f| &f.position));
    let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    for p in pts {
        for k in 0..2 {
            if p[k].is_finite() {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if !(lo[0].is_finite() && lo[1].is_finite()) {
        return;
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3) * 1.2;
    let c = [(lo[0] + hi[0]) * 0.5, (lo[1] + hi[1]) * 0.5];
    let scale = rect.width().min(rect.height()) / span;
    let to = |p: &[f32; 3]| {
        egui::pos2(
            rect.center().x + (p[0] - c[0]) * scale,
            rect.center().y - (p[1] - c[1]) * scale,
        )
    };
    let grey = Color32::from_gray(130);
    for p in &scene.polylines {
        let colour =
            egui::Rgba::from_rgba_unmultiplied(p.color[0], p.color[1], p.color[2], p.color[3]);
        let pts: Vec<egui::Pos2> = p.points.iter().map(to).collect();
        painter.add(egui::Shape::line(
            pts,
            egui::Stroke::new(p.width_px, colour),
        ));
    }
    for e in &scene.hull_edges {
        if let (Some(a), Some(b)) = (
            scene.hull_vertices.get(e[0] as usize),
            scene.hull_vertices.get(e[1] as usize),
        ) {
            painter.line_segment([to(a), to(b)], egui::Stroke::new(1.0, grey));
        }
    }
    for l in &scene.leaders {
        painter.rect_filled(
            egui::Rect::from_center_size(to(l), egui::vec2(8.0, 8.0)),
            1.0,
            theme::LEADER,
        );
    }
    if scene.followers.len() <= FLAT_SHAPES_LIMIT {
        for (i, f) in scene.followers.iter().enumerate() {
            let col = theme::follower(i);
            if f.ring {
                painter.circle_stroke(to(&f.equilibrium), 6.0, egui::Stroke::new(1.0, col));
            }
            painter.circle_filled(to(&f.position), 4.0, col);
        }
    } else {
        // One mesh of small squares: one shape however large the swarm.
        let mut mesh = egui::Mesh::default();
        for (i, f) in scene.followers.iter().enumerate() {
            let p = to(&f.position);
            if p.x.is_finite() && p.y.is_finite() {
                mesh.add_colored_rect(
                    egui::Rect::from_center_size(p, egui::vec2(3.0, 3.0)),
                    theme::follower(i),
                );
            }
        }
        painter.add(egui::Shape::mesh(mesh));
    }
}
