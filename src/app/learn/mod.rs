//! The Learn tab: a guided tour of the paper in [`steps::STEPS`]. Each step is data (a title, a
//! short text, what to look at, and a "Set up" action that drives the app through its own public
//! actions: presets, live gain edits, graph edits, plot tabs, the view's highlight). The tour only
//! reads and sets app state; leaving it closes the tab and keeps the run as it is.

pub mod steps;

use super::build::highlight::Highlight;
use super::{ContainmentApp, SideTab, gains, plots, theme, topology};
use egui::RichText;
pub use steps::{STEPS, Step};

/// The tour's state: where it is, what the view highlights, and what the last "Set up" did.
#[derive(Clone, Debug, Default)]
pub struct Tour {
    step: usize,
    highlight: Option<Highlight>,
    /// The step the last "Set up" ran, and what came of it (what was done, or why not).
    outcome: Option<(usize, Result<String, String>)>,
}

impl Tour {
    /// The step shown (0-based).
    pub fn step(&self) -> usize {
        self.step
    }

    /// What the 3D view (and the flat view) highlights.
    pub fn highlight(&self) -> Option<Highlight> {
        self.highlight
    }

    /// The follower whose links are highlighted, if any.
    pub fn focus(&self) -> Option<usize> {
        match self.highlight {
            Some(Highlight::Neighbours(i)) => Some(i),
            _ => None,
        }
    }

    /// The step the last "Set up" ran and its outcome.
    pub fn outcome(&self) -> Option<&(usize, Result<String, String>)> {
        self.outcome.as_ref()
    }
}

impl ContainmentApp {
    /// The Learn tour's state.
    pub fn learn(&self) -> &Tour {
        &self.learn
    }

    /// Show step `k` of the tour (Back / Next); the app's state is not touched.
    pub fn learn_go_to(&mut self, k: usize) {
        self.learn.step = k.min(STEPS.len().saturating_sub(1));
    }

    /// Run the shown step's "Set up"; the outcome (done, or refused with the reason) is kept and
    /// shown under the step.
    pub fn learn_set_up(&mut self) -> Result<String, String> {
        let k = self.learn.step;
        let result = match STEPS.get(k) {
            Some(step) => (step.setup)(self),
            None => Err(format!("the tour has no step {}", k + 1)),
        };
        self.learn.outcome = Some((k, result.clone()));
        result
    }

    /// Leave the tour: close the Learn tab (the Gains tab opens). The run, its edits and the
    /// highlight stay as they are.
    pub fn leave_tour(&mut self) {
        if self.settings.side_tab == SideTab::Learn {
            self.settings.side_tab = SideTab::Gains;
        }
    }

    /// Highlight something in the 3D view (`None`: nothing).
    pub fn set_highlight(&mut self, h: Option<Highlight>) {
        self.learn.highlight = h;
        self.topo.set_focus(self.learn.focus());
    }

    /// A step's start: Compare mode off, preset `name` loaded and playing, no highlight, the
    /// Overview plots.
    fn tour_load(&mut self, name: &str) -> Result<(), String> {
        self.compare.clear();
        self.load_preset(name)?;
        self.set_highlight(None);
        self.settings.plots.tab = plots::PlotTab::Overview;
        self.set_playing(true);
        Ok(())
    }

    /// Live edits of the scalar and matrix gains of every follower's law (`chi = 0.001` means
    /// 0.001·I), applied between steps as the gain sliders apply them.
    fn tour_gains(&mut self, edits: &[(&str, f64)]) -> Result<(), String> {
        let spec = gains::target_spec(&self.run, None)
            .ok_or_else(|| "the scenario has no default law".to_owned())?;
        let table: toml::Table = edits
            .iter()
            .map(|&(k, v)| (k.to_owned(), toml::Value::Float(v)))
            .collect();
        let new = spec
            .with_gains(&table)
            .map_err(|e| format!("gains not applied: {e}"))?;
        self.run
            .sim_mut()
            .set_law(None, new)
            .map_err(|r| theme::plain(&format!("law not applied:\n{r}")))?;
        self.run.refresh_latest();
        self.gain_target = None;
        self.gain_error = None;
        self.check_dirty = true;
        Ok(())
    }

    /// The Learn tab.
    pub(super) fn learn_tab(&mut self, ui: &mut egui::Ui) {
        let dark = self.settings.dark;
        let n = STEPS.len();
        let k = self.learn.step.min(n.saturating_sub(1));
        let Some(step) = STEPS.get(k) else {
            return;
        };
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("Step {} of {n}", k + 1)).strong());
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if ui
                    .button("Leave the tour")
                    .on_hover_text("Close the tour; the run and its edits stay as they are")
                    .clicked()
                {
                    self.leave_tour();
                }
            });
        });
        ui.heading(step.title);
        ui.add_space(2.0);
        for para in step.text.split("\n\n") {
            ui.label(theme::plain(para));
            ui.add_space(2.0);
        }
        ui.label(
            RichText::new(theme::plain(&format!("Look at: {}", step.look_at)))
                .color(theme::verdict(None, dark)),
        );
        ui.add_space(4.0);
        ui.horizontal(|ui| {
            if ui
                .button(RichText::new("▶ Set up").strong())
                .on_hover_text(step.set_up_hint)
                .clicked()
            {
                let _ = self.learn_set_up();
            }
            if ui.add_enabled(k > 0, egui::Button::new("◀ Back")).clicked() {
                self.learn_go_to(k.saturating_sub(1));
            }
            if ui
                .add_enabled(k + 1 < n, egui::Button::new("Next ▶"))
                .clicked()
            {
                self.learn_go_to(k + 1);
            }
        });
        match &self.learn.outcome {
            Some((done, Ok(text))) if *done == k => {
                ui.colored_label(theme::verdict(Some(true), dark), format!("● Done: {text}"));
            }
            Some((done, Err(text))) if *done == k => {
                ui.colored_label(theme::error_text(dark), format!("● Not set up: {text}"));
            }
            _ => {
                ui.label(RichText::new(step.set_up_hint).small().weak());
            }
        }
        egui::CollapsingHeader::new("All steps")
            .id_salt("learn_all_steps")
            .default_open(false)
            .show(ui, |ui| {
                for (j, s) in STEPS.iter().enumerate() {
                    if ui
                        .selectable_label(j == k, format!("{}. {}", j + 1, s.title))
                        .clicked()
                    {
                        self.learn_go_to(j);
                    }
                }
            });
        if let Some(tab) = step.panel {
            ui.separator();
            self.embedded_panel(ui, tab);
        }
    }

    /// The Gains or Topology tab's content inside the Learn tab, so the step's text stays in view.
    fn embedded_panel(&mut self, ui: &mut egui::Ui, tab: SideTab) {
        let dark = self.settings.dark;
        match tab {
            SideTab::Gains => {
                self.condition_summary(ui);
                ui.add_space(4.0);
                ui.label(RichText::new("The Gains tab (live):").strong());
                self.gains_panel(ui);
            }
            SideTab::Topology => {
                ui.label(RichText::new("The Topology tab (live):").strong());
                self.topo.set_focus(self.learn.focus());
                let check = self.check.as_ref();
                if topology::topology_ui(ui, &mut self.run, &mut self.topo, check, dark) {
                    self.check_dirty = true;
                }
            }
            _ => {}
        }
    }

    /// Theorem 1's check for the first follower's law, short, above the gain sliders (the Gains
    /// panel's own box comes after them, out of view).
    fn condition_summary(&self, ui: &mut egui::Ui) {
        let dark = self.settings.dark;
        let s = self.run.sim().scenario();
        let (Some(law), Some(f)) = (self.run.sim().laws().first(), s.followers.first()) else {
            return;
        };
        let g = law.guarantee();
        ui.label(
            RichText::new(format!(
                "Theorem 1's check for {} (the full box ends the Gains panel below):",
                f.name
            ))
            .strong(),
        );
        for c in &g.conditions {
            let text = match c.holds {
                Some(ok) => format!(
                    "{}: {} ({})",
                    c.name,
                    if ok { "holds" } else { "fails" },
                    c.detail
                ),
                None => format!("{}: cannot be decided from the scenario", c.name),
            };
            ui.colored_label(theme::verdict(c.holds, dark), theme::plain(&text));
        }
    }

    /// One line above the 3D view saying what is highlighted, with a button to clear it.
    pub(super) fn highlight_legend(&mut self, ui: &mut egui::Ui) {
        let Some(h) = self.learn.highlight else {
            return;
        };
        let s = self.run.sim().scenario();
        let text = match h {
            Highlight::Equilibria => "Highlighted: Lemma 1's equilibrium points q_d = −(L_B⁻¹ L_L ⊗ I) Q_L, a cross per follower in its colour; thin lines join each follower to its point".to_owned(),
            Highlight::Neighbours(i) => {
                let topo = self.run.sim().topology();
                let mut heard: Vec<&str> = topo
                    .leader_neighbors(i)
                    .iter()
                    .filter_map(|&(l, _)| s.leaders.get(l).map(|x| x.name.as_str()))
                    .collect();
                heard.extend(
                    topo.follower_neighbors(i)
                        .iter()
                        .filter_map(|&(j, _)| s.followers.get(j).map(|x| x.name.as_str())),
                );
                let name = s.followers.get(i).map_or("?", |f| f.name.as_str());
                format!(
                    "Highlighted: what {name} hears, one hop (eqs. 8–9): {}",
                    heard.join(", ")
                )
            }
        };
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new(text).strong().color(match h {
                Highlight::Equilibria => ui.visuals().text_color(),
                Highlight::Neighbours(_) => theme::highlight(self.settings.dark),
            }));
            if ui
                .small_button("clear highlight")
                .on_hover_text("Stop highlighting (the run is not touched)")
                .clicked()
            {
                self.set_highlight(None);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_character_of_the_tour_has_a_glyph() {
        // The bundled fonts draw every character of every step (the UI would panic in tests
        // and show boxes in the app otherwise).
        let ctx = egui::Context::default();
        theme::install_fonts(&ctx);
        let mut out = ctx.run_ui(egui::RawInput::default(), |_| {});
        out.textures_delta.clear();
        let font = egui::FontId::proportional(14.0);
        let mut missing: Vec<char> = Vec::new();
        for s in STEPS {
            let chrome =
                "● Done: Not set up: ▶ Set up ◀ Back Next ▶ Step 1 of 10 All steps Leave the tour";
            for text in [s.title, s.text, s.look_at, s.set_up_hint, chrome] {
                for c in theme::plain(text).chars() {
                    if !c.is_whitespace()
                        && !ctx.fonts_mut(|f| f.has_glyph(&font, c))
                        && !missing.contains(&c)
                    {
                        missing.push(c);
                    }
                }
            }
        }
        assert!(missing.is_empty(), "no glyph for {missing:?}");
    }
}
