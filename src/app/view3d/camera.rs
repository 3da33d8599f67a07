//! Orbit camera of the 3D view: a target point, an azimuth/elevation/distance around it and a
//! perspective or orthographic lens. World frame is z up; everything is f32 and in metres.
//!
//! The camera only does maths: `View3d` turns pointer input into `orbit`/`pan`/`zoom_about` calls
//! and hands `clip_from_world` to the renderer and to the egui painter (axis labels), so GPU
//! geometry and 2D labels always agree.

use glam::{Mat4, Vec2, Vec3};

/// Vertical field of view of the perspective lens [rad] (40°).
pub const FOV_Y: f32 = 40.0 * std::f32::consts::PI / 180.0;

/// Smallest/largest eye–target distance [m]; keeps the maths finite.
const DISTANCE_RANGE: (f32, f32) = (1e-3, 1e6);

/// A preset camera direction (the paper's figure views and a 3D overview).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ViewKind {
    /// Looking straight down −z, x to the right, y up (the paper's Fig. 2), orthographic.
    Top,
    /// Looking along +y, x to the right, z up (the paper's Fig. 3), orthographic.
    Front,
    /// An oblique perspective overview.
    Perspective,
}

/// Orbit camera state; serde-serialisable so the app can persist it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Camera {
    /// Point the camera orbits around and looks at [m, world].
    pub target: [f32; 3],
    /// Azimuth of the eye around +z, measured from +x towards +y [rad].
    pub yaw: f32,
    /// Elevation of the eye above the x–y plane [rad], in [−π/2, π/2] (π/2 = top view).
    pub pitch: f32,
    /// Eye–target distance [m]; for the orthographic lens it sets the zoom (same framing).
    pub distance: f32,
    /// Orthographic lens (figure views) instead of perspective.
    pub orthographic: bool,
}

impl Default for Camera {
    fn default() -> Self {
        let mut camera = Self {
            target: [0.0; 3],
            yaw: 0.0,
            pitch: 0.0,
            distance: 10.0,
            orthographic: false,
        };
        camera.set_view(ViewKind::Perspective);
        camera
    }
}

/// Camera axes in world coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Basis {
    /// Screen right.
    pub right: Vec3,
    /// Screen up.
    pub up: Vec3,
    /// From the target towards the eye (the camera looks along −back).
    pub back: Vec3,
}

impl Camera {
    /// Point the camera along a preset direction, keeping target and distance.
    pub fn set_view(&mut self, kind: ViewKind) {
        let quarter = std::f32::consts::FRAC_PI_2;
        match kind {
            ViewKind::Top => {
                self.yaw = -quarter;
                self.pitch = quarter;
                self.orthographic = true;
            }
            ViewKind::Front => {
                self.yaw = -quarter;
                self.pitch = 0.0;
                self.orthographic = true;
            }
            ViewKind::Perspective => {
                self.yaw = -60f32.to_radians();
                self.pitch = 25f32.to_radians();
                self.orthographic = false;
            }
        }
    }

    /// Target as a vector.
    pub fn target(&self) -> Vec3 {
        Vec3::from(self.target)
    }

    /// Camera axes; well defined at the poles because `right` depends on yaw only.
    pub fn basis(&self) -> Basis {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let back = Vec3::new(cp * cy, cp * sy, sp);
        let right = Vec3::new(-sy, cy, 0.0);
        let up = back.cross(right);
        Basis { right, up, back }
    }

    /// Eye position [m, world].
    pub fn eye(&self) -> Vec3 {
        self.target() + self.basis().back * self.distance
    }

    /// Half the visible height at the target's depth [m].
    pub fn half_height(&self) -> f32 {
        self.distance * (0.5 * FOV_Y).tan()
    }

    /// World → view transform (right-handed, camera looks along −z).
    pub fn view_from_world(&self) -> Mat4 {
        let Basis { right, up, back } = self.basis();
        let eye = self.eye();
        Mat4::from_cols(
            glam::Vec4::new(right.x, up.x, back.x, 0.0),
            glam::Vec4::new(right.y, up.y, back.y, 0.0),
            glam::Vec4::new(right.z, up.z, back.z, 0.0),
            glam::Vec4::new(-right.dot(eye), -up.dot(eye), -back.dot(eye), 1.0),
        )
    }

    /// View → clip (wgpu depth 0..1) for a viewport of `aspect` = width / height, with near and
    /// far planes chosen so a scene of `scene_radius` [m] around the target is not clipped.
    pub fn clip_from_view(&self, aspect: f32, scene_radius: f32) -> Mat4 {
        let aspect = aspect.max(1e-3);
        let depth_reach = 4.0 * scene_radius.max(1e-3) + 2.0 * self.distance;
        if self.orthographic {
            let h = self.half_height();
            let w = h * aspect;
            // The eye sits `distance` in front of the target; planes on both sides of it keep
            // geometry behind the eye visible (an ortho lens has no real eye position).
            Mat4::orthographic_rh(-w, w, -h, h, -depth_reach, self.distance + depth_reach)
        } else {
            let far = self.distance + depth_reach;
            let near = (self.distance * 0.01).max(far * 1e-5);
            Mat4::perspective_rh(FOV_Y, aspect, near, far)
        }
    }

    /// World → clip for a viewport of `aspect` = width / height.
    pub fn clip_from_world(&self, aspect: f32, scene_radius: f32) -> Mat4 {
        self.clip_from_view(aspect, scene_radius) * self.view_from_world()
    }

    /// Rotate around the target by a pointer drag [points]; leaves the orthographic lens
    /// because an oblique orthographic view is hard to read.
    pub fn orbit(&mut self, drag_points: Vec2) {
        const RAD_PER_POINT: f32 = 0.008;
        let limit = std::f32::consts::FRAC_PI_2;
        self.yaw -= drag_points.x * RAD_PER_POINT;
        self.yaw = self.yaw.rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + drag_points.y * RAD_PER_POINT).clamp(-limit, limit);
        self.orthographic = false;
    }

    /// Move the target so the scene follows a drag of `drag_points` in a viewport
    /// `viewport_height_points` high.
    pub fn pan(&mut self, drag_points: Vec2, viewport_height_points: f32) {
        let world_per_point = 2.0 * self.half_height() / viewport_height_points.max(1.0);
        let Basis { right, up, .. } = self.basis();
        let target = self.target() - right * drag_points.x * world_per_point
            + up * drag_points.y * world_per_point;
        self.target = target.into();
    }

    /// Scale the distance by `factor` (< 1 zooms in), keeping the point under `about_ndc`
    /// (normalised device coordinates of the cursor, y up) fixed at the target's depth.
    pub fn zoom_about(&mut self, factor: f32, about_ndc: Option<Vec2>, aspect: f32) {
        if !factor.is_finite() || factor <= 0.0 {
            return;
        }
        let old = self.distance;
        self.distance = (old * factor).clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
        let Some(ndc) = about_ndc else { return };
        let applied = self.distance / old;
        let h = old * (0.5 * FOV_Y).tan();
        let Basis { right, up, .. } = self.basis();
        let anchor = self.target() + right * (ndc.x * h * aspect) + up * (ndc.y * h);
        self.target = (anchor + (self.target() - anchor) * applied).into();
    }

    /// Frame the axis-aligned box `min..max` in a viewport of `aspect`, keeping the direction.
    pub fn fit(&mut self, min: Vec3, max: Vec3, aspect: f32) {
        self.fit_points(box_corners(min, max), aspect);
    }

    /// Frame `points` (non-finite ones skipped) in a viewport of `aspect`, keeping the
    /// direction; tighter than fitting their bounding box. No-op without finite points.
    pub fn fit_points(&mut self, points: impl Iterator<Item = Vec3> + Clone, aspect: f32) {
        let finite = points.filter(|p| p.is_finite());
        let Some((min, max)) = finite.clone().fold(None, |acc: Option<(Vec3, Vec3)>, p| {
            Some(acc.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))))
        }) else {
            return;
        };
        let aspect = aspect.max(1e-3);
        let centre = 0.5 * (min + max);
        let Basis { right, up, back } = self.basis();
        let tan_half = (0.5 * FOV_Y).tan();
        let margin = 1.1;
        // A point c (relative to the centre) at depth d − c·back from the eye fits when
        // |c·up| ≤ (d − c·back)·tan(fov/2) (and likewise for c·right / aspect), which bounds d
        // from below; the orthographic lens has no depth term.
        let mut distance = 1e-3f32;
        let mut radius = 1e-3f32;
        for c in finite {
            let c = c - centre;
            radius = radius.max(c.length());
            let extent = c.dot(up).abs().max(c.dot(right).abs() / aspect);
            let needed = extent * margin / tan_half;
            distance = distance.max(if self.orthographic {
                needed
            } else {
                needed + c.dot(back)
            });
        }
        if !self.orthographic {
            distance = distance.max(radius * 1.05);
        }
        self.target = centre.into();
        self.distance = distance.clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
    }

    /// Project a world point to normalised device coordinates (x right, y up, −1..1), or `None`
    /// when it is behind the eye.
    pub fn project_ndc(clip_from_world: &Mat4, point: Vec3) -> Option<Vec2> {
        let clip = *clip_from_world * point.extend(1.0);
        (clip.w > 1e-6 && clip.z >= 0.0).then(|| Vec2::new(clip.x / clip.w, clip.y / clip.w))
    }
}

/// The eight corners of the box `min..max`.
pub fn box_corners(min: Vec3, max: Vec3) -> impl Iterator<Item = Vec3> + Clone {
    (0..8).map(move |i| {
        Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn approx(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn top_view_maps_x_right_and_y_up() {
        let mut camera = Camera::default();
        camera.set_view(ViewKind::Top);
        let b = camera.basis();
        assert!(approx(b.right, Vec3::X));
        assert!(approx(b.up, Vec3::Y));
        assert!(approx(b.back, Vec3::Z));
    }

    #[test]
    fn front_view_maps_x_right_and_z_up() {
        let mut camera = Camera::default();
        camera.set_view(ViewKind::Front);
        let b = camera.basis();
        assert!(approx(b.right, Vec3::X));
        assert!(approx(b.up, Vec3::Z));
        assert!(approx(b.back, -Vec3::Y));
    }

    #[test]
    fn target_projects_to_the_viewport_centre_in_both_lenses() {
        for ortho in [false, true] {
            let mut camera = Camera {
                target: [1.0, 2.0, 3.0],
                orthographic: ortho,
                ..Default::default()
            };
            camera.orbit(Vec2::new(30.0, -20.0));
            camera.orthographic = ortho;
            let m = camera.clip_from_world(1.5, 5.0);
            let ndc = Camera::project_ndc(&m, camera.target()).unwrap();
            assert!(ndc.length() < 1e-4, "{ndc:?}");
        }
    }

    #[test]
    fn fit_puts_every_box_corner_inside_the_viewport() {
        for kind in [ViewKind::Top, ViewKind::Front, ViewKind::Perspective] {
            let mut camera = Camera::default();
            camera.set_view(kind);
            let (min, max) = (Vec3::new(-3.0, 0.0, 1.0), Vec3::new(2.0, 5.0, 4.0));
            camera.fit(min, max, 1.6);
            let m = camera.clip_from_world(1.6, (max - min).length());
            for c in box_corners(min, max) {
                let ndc = Camera::project_ndc(&m, c).unwrap();
                assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0, "{kind:?} {ndc:?}");
            }
        }
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor_fixed() {
        let mut camera = Camera::default();
        let aspect = 1.25;
        let about = Vec2::new(0.5, -0.3);
        let before = camera.clone();
        camera.zoom_about(0.5, Some(about), aspect);
        // The anchor at the target's depth, computed from the old camera, projects to `about`.
        let h = before.half_height();
        let b = before.basis();
        let anchor = before.target() + b.right * (about.x * h * aspect) + b.up * (about.y * h);
        let ndc = Camera::project_ndc(&camera.clip_from_world(aspect, 5.0), anchor).unwrap();
        assert!((ndc - about).length() < 1e-3, "{ndc:?}");
    }
}
