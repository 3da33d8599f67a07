//! The 3D view with its toolbar and the Compare legend, or, without a GPU, a flat top view
//! painted by egui in its place; and the scene either draws.

use super::super::{ContainmentApp, FLAT_SHAPES_LIMIT, build, scene, theme};
use super::ordinal;
use build::Instant3d;
use egui::{Color32, RichText};

impl ContainmentApp {
    pub(in crate::app) fn view(&mut self, ui: &mut egui::Ui, gpu: bool) {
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
