//! The "Swarm…" form: a generated network of N followers (model, graph, leaders, seed).

use super::super::{ContainmentApp, EIGEN_UI_LIMIT, theme, topology};
use crate::sim::presets::{self, SwarmGraph, SwarmModel};
use egui::RichText;

impl ContainmentApp {
    pub(in crate::app) fn swarm_window(&mut self, ctx: &egui::Context) {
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
