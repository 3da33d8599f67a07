//! The depth-tested 3D view (wgpu through egui paint callbacks).
//!
//! Data flow: the app hands a [`Scene3d`] to [`View3d::ui`] each frame. The view turns pointer
//! input into [`Camera`] moves, `frame` flattens the scene into instances, line segments and
//! faces, and a `renderer::SceneCallback` uploads and draws them inside egui's render pass
//! (pipelines installed once by [`install`]). Axis labels are egui text placed by projecting the
//! axis tips with the same camera matrix, so they sit exactly on the GPU-drawn axes. A picture of
//! the view ([`View3d::request_picture`], the PNG export and the native frame sequence) is the
//! same draw into an offscreen texture ([`capture`]).

mod camera;
pub mod capture;
mod frame;
mod mesh;
mod renderer;

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Vec2};
use glam::Vec3;

pub use camera::{Camera, ViewKind};
pub use capture::Image;
pub use renderer::{DEPTH_FORMAT, install, install_into};

use super::scene::{Rgba, Scene3d};
use frame::{BuildParams, Theme};

/// Camera and renderer state of the 3D view.
///
/// Serde-serialisable (camera and toggles; per-frame caches are skipped) so the app can persist it.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct View3d {
    /// The orbit camera.
    pub camera: Camera,
    /// Keep the leaders' hull centred (plus whatever offset the user panned by).
    pub follow: bool,
    /// Offset of the camera target from the followed point [m], changed by panning and zooming.
    follow_offset: [f32; 3],
    /// Draw force arrows: each AUV's net buoyancy B − W and the ocean current (the "Forces" toggle).
    pub forces: bool,
    /// Re-frame the scene as soon as it has content (start-up, view buttons).
    #[serde(skip, default = "yes")]
    needs_fit: bool,
    /// Smoothed marker radius [m], so markers do not flicker as the formation changes.
    #[serde(skip)]
    marker_radius: Option<f32>,
    /// Geometry arrays handed back by dropped callbacks, reused to avoid per-frame allocation.
    #[serde(skip)]
    geometry_pool: renderer::GeometryPool,
    /// An offscreen picture asked for or under way.
    #[serde(skip)]
    capture: capture::Capture,
    /// The view's rectangle when last drawn: x, y, width, height [physical px].
    #[serde(skip)]
    rect_px: Option<[f32; 4]>,
}

fn yes() -> bool {
    true
}

impl Default for View3d {
    fn default() -> Self {
        Self {
            camera: Camera::default(),
            follow: true,
            follow_offset: [0.0; 3],
            forces: false,
            needs_fit: true,
            marker_radius: None,
            geometry_pool: Default::default(),
            capture: Default::default(),
            rect_px: None,
        }
    }
}

impl View3d {
    /// Point the camera along a preset direction and re-frame the scene.
    pub fn set_view(&mut self, kind: ViewKind) {
        self.camera.set_view(kind);
        self.needs_fit = true;
    }

    /// Re-frame the scene on the next frame (keeps the direction).
    pub fn request_fit(&mut self) {
        self.needs_fit = true;
    }

    /// Keep the camera as it is (a link's camera): cancel a pending re-frame.
    pub fn keep_camera(&mut self) {
        self.needs_fit = false;
    }

    /// Ask for a picture of the view at `scale` × its pixel size, rendered offscreen on the next
    /// frame the view is drawn; collect it with [`Self::take_picture`]. False while another is
    /// under way.
    pub fn request_picture(&self, scale: u32) -> bool {
        self.capture.request(scale)
    }

    /// The picture asked for, once it is ready (or why it failed).
    pub fn take_picture(&self) -> Option<Result<Image, String>> {
        self.capture.take()
    }

    /// A picture is asked for or being read back.
    pub fn picture_pending(&self) -> bool {
        self.capture.busy()
    }

    /// The view's size when it was last drawn [physical px] (`None` before the first frame):
    /// a picture at scale 1 has this size.
    pub fn size_px(&self) -> Option<[u32; 2]> {
        self.rect_px
            .map(|[_, _, w, h]| [w, h].map(|v| v.round().max(1.0) as u32))
    }

    /// Where the view was last drawn: x, y, width, height [physical px from the window's corner].
    pub fn rect_px(&self) -> Option<[f32; 4]> {
        self.rect_px
    }

    /// Draw `scene` filling the available space, handling orbit/pan/zoom input.
    pub fn ui(&mut self, ui: &mut egui::Ui, scene: &Scene3d) {
        let mut size = ui.available_size();
        if !size.x.is_finite() {
            size.x = 640.0;
        }
        if !size.y.is_finite() {
            size.y = 480.0;
        }
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        // egui clamps the viewport to the screen; keep the projection consistent with it.
        let rect = rect.intersect(ui.ctx().viewport_rect());
        if rect.width() < 2.0 || rect.height() < 2.0 {
            return;
        }
        let aspect = rect.width() / rect.height();
        if scene.planar && !self.camera_is(ViewKind::Top) {
            self.set_view(ViewKind::Top);
        }

        // Following: the target rides on the hull centre; panning, zooming and fitting this
        // frame change only the offset from it.
        let follow_point = if self.follow {
            frame::follow_point(scene)
        } else {
            None
        };
        if let Some(p) = follow_point {
            self.camera.target = (p + Vec3::from(self.follow_offset)).into();
        }
        self.handle_input(ui, &response, rect, scene.planar);
        let bounds = frame::scene_bounds(scene);
        if self.needs_fit
            && let Some(b) = bounds
        {
            self.fit_to(scene, b, aspect);
        }
        if let Some(p) = follow_point {
            self.follow_offset = (self.camera.target() - p).into();
        }

        let target_radius = frame::marker_radius_for(frame::body_bounds(scene));
        let radius = match self.marker_radius {
            Some(r) if (0.5..2.0).contains(&(target_radius / r)) => r + 0.05 * (target_radius - r),
            _ => target_radius,
        };
        self.marker_radius = Some(radius);

        let theme = theme(ui.visuals());
        let params = BuildParams {
            marker_radius: radius,
            scene_bounds: bounds,
            grid_centre: self.camera.target(),
            view_half_height: self.camera.half_height(),
            theme,
        };
        // Reuse the arrays of a frame whose callback egui has already dropped.
        let mut geometry = self
            .geometry_pool
            .lock()
            .ok()
            .and_then(|mut pool| pool.pop())
            .unwrap_or_default();
        frame::build(scene, &params, &mut geometry);

        let scene_radius = bounds.map_or(1.0, |b| {
            b.diagonal() + (b.centre() - self.camera.target()).length()
        });
        let clip_from_world = self.camera.clip_from_world(aspect, scene_radius);
        let basis = self.camera.basis();
        let light = (basis.back + 0.8 * basis.up - 0.4 * basis.right).normalize();
        let ppp = ui.ctx().pixels_per_point();
        self.rect_px = Some([
            rect.min.x * ppp,
            rect.min.y * ppp,
            rect.width() * ppp,
            rect.height() * ppp,
        ]);
        let uniforms = renderer::Uniforms {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            light_dir: light.extend(0.0).into(),
            viewport: [rect.width() * ppp, rect.height() * ppp, 0.0, 0.0],
        };

        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
        let axis_tips = geometry.axis_tips.clone();
        // Round away f32 noise (0.2 is stored as 0.20000000298) before printing.
        let grid_step = (f64::from(geometry.grid_step) * 1e6).round() / 1e6;
        painter.add(egui_wgpu::Callback::new_paint_callback(
            rect,
            renderer::SceneCallback {
                view_id: response.id,
                uniforms,
                geometry,
                pool: std::sync::Arc::clone(&self.geometry_pool),
                capture: self.capture.busy().then(|| {
                    // Until the read-back is collected, frames keep coming.
                    ui.ctx().request_repaint();
                    (self.capture.clone(), ui.visuals().extreme_bg_color)
                }),
            },
        ));

        // Axis labels on top, placed with the same projection as the GPU axes.
        let to_screen = |ndc: glam::Vec2| {
            Pos2::new(
                rect.center().x + 0.5 * ndc.x * rect.width(),
                rect.center().y - 0.5 * ndc.y * rect.height(),
            )
        };
        let origin = Camera::project_ndc(&clip_from_world, Vec3::ZERO).map(to_screen);
        for (axis, tip) in axis_tips {
            let Some(pos) = Camera::project_ndc(&clip_from_world, tip).map(to_screen) else {
                continue;
            };
            let Some(label) = scene.axis_labels.get(axis) else {
                continue;
            };
            // An axis pointing at the viewer has no visible tip to label.
            if origin.is_some_and(|o| (pos - o).length() < 12.0) {
                continue;
            }
            let away = origin.map_or(Vec2::ZERO, |o| (pos - o).normalized() * 10.0);
            painter.text(
                pos + away,
                Align2::CENTER_CENTER,
                label,
                FontId::proportional(14.0),
                to_color32(theme.axes[axis]),
            );
        }

        let unit = axis_unit(&scene.axis_labels[0]);
        painter.text(
            rect.left_bottom() + Vec2::new(8.0, -6.0),
            Align2::LEFT_BOTTOM,
            format!(
                "grid {grid_step}{unit} · {} · scroll: zoom · double-click: fit",
                if scene.planar {
                    "drag: pan"
                } else {
                    "drag: orbit · right/shift-drag: pan"
                }
            ),
            FontId::proportional(11.0),
            ui.visuals().weak_text_color(),
        );

        self.overlay(ui, rect, scene.planar);
    }

    /// True when the camera points along the preset `kind`.
    fn camera_is(&self, kind: ViewKind) -> bool {
        let mut preset = self.camera.clone();
        preset.set_view(kind);
        let close = |a: f32, b: f32| (a - b).abs() < 1e-4;
        let yaw_close = close(
            (self.camera.yaw - preset.yaw).rem_euclid(std::f32::consts::TAU),
            0.0,
        ) || close(
            (self.camera.yaw - preset.yaw).rem_euclid(std::f32::consts::TAU),
            std::f32::consts::TAU,
        );
        yaw_close
            && close(self.camera.pitch, preset.pitch)
            && self.camera.orthographic == preset.orthographic
    }

    fn fit_to(&mut self, scene: &Scene3d, b: frame::Bounds, aspect: f32) {
        let points = frame::scene_points(scene).map(|p| Vec3::from(*p));
        self.camera.fit_points(points, aspect);
        // A point-like scene still gets a sensible frame.
        if b.diagonal() < 1e-3 {
            self.camera.distance = self.camera.distance.max(3.0);
        }
        self.needs_fit = false;
    }

    fn handle_input(&mut self, ui: &egui::Ui, response: &egui::Response, rect: Rect, planar: bool) {
        let (shift, touch) = ui.input(|i| (i.modifiers.shift, i.multi_touch()));
        let delta = response.drag_delta();
        let delta = glam::Vec2::new(delta.x, delta.y);
        if let Some(touch) = touch.filter(|_| response.hovered()) {
            // Two fingers: drag pans and pinch zooms (below); the emulated pointer must not
            // also orbit.
            let d = touch.translation_delta;
            self.camera.pan(glam::Vec2::new(d.x, d.y), rect.height());
        } else if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
            || (response.dragged_by(egui::PointerButton::Primary) && (shift || planar))
        {
            self.camera.pan(delta, rect.height());
        } else if response.dragged_by(egui::PointerButton::Primary) {
            self.camera.orbit(delta);
        }

        if response.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let factor = (-scroll * 0.002).exp() / zoom.max(1e-3);
            if (factor - 1.0).abs() > 1e-6 {
                let about = response.hover_pos().map(|p| {
                    glam::Vec2::new(
                        (p.x - rect.center().x) / (0.5 * rect.width()),
                        -(p.y - rect.center().y) / (0.5 * rect.height()),
                    )
                });
                self.camera
                    .zoom_about(factor, about, rect.width() / rect.height());
                // The view consumed the scroll: do not also scroll a parent area.
                ui.ctx().input_mut(|i| i.smooth_scroll_delta.y = 0.0);
            }
        }
        if response.double_clicked() {
            self.needs_fit = true;
        }
    }

    fn overlay(&mut self, ui: &mut egui::Ui, rect: Rect, planar: bool) {
        let area = rect.shrink(6.0);
        let builder = egui::UiBuilder::new()
            .max_rect(area)
            .layout(egui::Layout::left_to_right(egui::Align::Min));
        ui.scope_builder(builder, |ui| {
            egui::Frame::new()
                .fill(ui.visuals().window_fill.gamma_multiply(0.9))
                .stroke(ui.visuals().window_stroke)
                .corner_radius(4.0)
                .inner_margin(4.0)
                .show(ui, |ui| {
                    ui.horizontal(|ui| {
                        if planar {
                            ui.label("Top view (planar)");
                        } else {
                            for (kind, label) in [
                                (ViewKind::Top, "Top (x–y, Fig. 2)"),
                                (ViewKind::Front, "Front (x–z, Fig. 3)"),
                                (ViewKind::Perspective, "3D"),
                            ] {
                                if ui.selectable_label(self.camera_is(kind), label).clicked() {
                                    self.set_view(kind);
                                }
                            }
                        }
                        if ui
                            .button("Fit")
                            .on_hover_text("Frame the whole scene (double-click)")
                            .clicked()
                        {
                            self.needs_fit = true;
                        }
                        let follow = ui
                            .toggle_value(&mut self.follow, "Follow")
                            .on_hover_text("Keep the leaders' hull centred");
                        if follow.changed() {
                            self.follow_offset = [0.0; 3];
                        }
                        ui.toggle_value(&mut self.forces, "Forces").on_hover_text(
                            "Arrows: each AUV's net buoyancy B − W at its centre of buoyancy, and the ocean current",
                        );
                    });
                });
        });
    }
}

/// The unit in an axis label such as "x [m]" (" m"), or nothing.
fn axis_unit(label: &str) -> String {
    match (label.find('['), label.rfind(']')) {
        (Some(a), Some(b)) if a < b => format!(" {}", &label[a + 1..b]),
        _ => String::new(),
    }
}

fn linear(c: Color32) -> Rgba {
    egui::Rgba::from(c).to_rgba_unmultiplied()
}

fn to_color32(c: Rgba) -> Color32 {
    Color32::from(egui::Rgba::from_rgba_unmultiplied(c[0], c[1], c[2], c[3]))
}

/// Grid and axis colours from the egui theme (the scene carries only body colours).
fn theme(visuals: &egui::Visuals) -> Theme {
    let grid = visuals
        .text_color()
        .gamma_multiply(if visuals.dark_mode { 0.35 } else { 0.3 });
    let axes = if visuals.dark_mode {
        [
            Color32::from_rgb(235, 90, 90),
            Color32::from_rgb(110, 205, 110),
            Color32::from_rgb(100, 150, 255),
        ]
    } else {
        [
            Color32::from_rgb(200, 40, 40),
            Color32::from_rgb(30, 150, 30),
            Color32::from_rgb(40, 80, 220),
        ]
    };
    Theme {
        grid: linear(grid),
        axes: axes.map(linear),
    }
}
