//! Turns one [`Scene3d`] into the flat, GPU-ready arrays of one frame: mesh instances per unit
//! mesh, line segments (grid, opaque lines, fading trails) and hull face vertices.
//!
//! Pure CPU code with no wgpu, so it is unit-tested; `renderer` only uploads and draws these.

use std::ops::Range;

use glam::{Mat3, Vec3};

use super::mesh::{MESH_KINDS, MeshKind};
use crate::app::scene::{BodyShape, Rgba, Scene3d};

/// Per-instance data of a unit mesh: world = rotation · (scale ⊙ p) + translation.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MeshInstance {
    /// Rotation matrix columns (body → world).
    pub rotation: [[f32; 3]; 3],
    /// Per-axis scale [m].
    pub scale: [f32; 3],
    /// Position [m].
    pub translation: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// One screen-space-expanded line segment.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineSegment {
    /// Start [m].
    pub a: [f32; 3],
    /// Width [px].
    pub width_px: f32,
    /// End [m].
    pub b: [f32; 3],
    /// Keeps the struct 16-byte aligned.
    pub _pad: f32,
    /// Linear RGBA at the start.
    pub color_a: [f32; 4],
    /// Linear RGBA at the end.
    pub color_b: [f32; 4],
}

/// One equilibrium ring: a horizontal circle generated in the vertex shader.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RingInstance {
    /// Centre [m].
    pub centre: [f32; 3],
    /// Radius [m].
    pub radius: f32,
    /// Linear RGBA.
    pub color: [f32; 4],
    /// Width [px].
    pub width_px: f32,
    /// Keeps the struct 16-byte aligned.
    pub _pad: [f32; 3],
}

/// One vertex of a flat-shaded translucent face.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FaceVertex {
    /// Position [m].
    pub position: [f32; 3],
    /// Face normal (either side).
    pub normal: [f32; 3],
    /// Linear RGBA (straight alpha).
    pub color: [f32; 4],
}

/// Theme-dependent colours the scene does not carry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Theme {
    /// Grid lines at the centre of the grid (alpha fades outward).
    pub grid: Rgba,
    /// x, y, z axis colours.
    pub axes: [Rgba; 3],
}

/// GPU-ready geometry of one frame; ranges index into `instances` and `lines`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameGeometry {
    /// Instances of all unit meshes, grouped by mesh.
    pub instances: Vec<MeshInstance>,
    /// Instance range of each [`MeshKind`].
    pub instance_ranges: [Range<u32>; MESH_KINDS],
    /// All line segments: grid, then opaque lines, then fading lines.
    pub lines: Vec<LineSegment>,
    /// Grid lines (translucent, drawn first, no depth write).
    pub grid_lines: Range<u32>,
    /// Opaque lines (hull edges, rings, arms, axes), depth-writing.
    pub opaque_lines: Range<u32>,
    /// Fading trails (translucent, no depth write).
    pub fading_lines: Range<u32>,
    /// Equilibrium rings (opaque, depth-writing).
    pub rings: Vec<RingInstance>,
    /// Hull face vertices, three per triangle.
    pub faces: Vec<FaceVertex>,
    /// Axis tips [m] for the labels (only axes whose label is not empty).
    pub axis_tips: Vec<(usize, Vec3)>,
    /// Grid spacing [m].
    pub grid_step: f32,
}

/// Axis-aligned bounds of a set of points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Bounds {
    /// Bounds of `points`, skipping non-finite ones; `None` when there are none.
    pub fn of<'a>(points: impl IntoIterator<Item = &'a [f32; 3]>) -> Option<Self> {
        let mut out: Option<Self> = None;
        for p in points {
            let p = Vec3::from(*p);
            if !p.is_finite() {
                continue;
            }
            out = Some(match out {
                None => Self { min: p, max: p },
                Some(b) => Self {
                    min: b.min.min(p),
                    max: b.max.max(p),
                },
            });
        }
        out
    }

    /// Diagonal length.
    pub fn diagonal(&self) -> f32 {
        (self.max - self.min).length()
    }

    /// Centre.
    pub fn centre(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }
}

/// Every point the scene draws (bodies, trails, rings, hull, arms); unsorted.
pub fn scene_points(scene: &Scene3d) -> impl Iterator<Item = &[f32; 3]> + Clone {
    scene
        .leaders
        .iter()
        .chain(scene.leader_trails.iter().flatten())
        .chain(&scene.hull_vertices)
        .chain(scene.followers.iter().flat_map(|f| {
            std::iter::once(&f.position)
                .chain(&f.trail)
                .chain(std::iter::once(&f.equilibrium))
        }))
        .chain(scene.polylines.iter().flat_map(|p| &p.points))
}

/// Bounds of everything the scene draws.
pub fn scene_bounds(scene: &Scene3d) -> Option<Bounds> {
    Bounds::of(scene_points(scene))
}

/// Bounds of the bodies now (no trails): sets the marker size.
pub fn body_bounds(scene: &Scene3d) -> Option<Bounds> {
    Bounds::of(
        scene
            .leaders
            .iter()
            .chain(&scene.hull_vertices)
            .chain(scene.followers.iter().map(|f| &f.position)),
    )
}

/// Where the camera should look when following: the hull's (or leaders') centroid.
pub fn follow_point(scene: &Scene3d) -> Option<Vec3> {
    let points = if scene.hull_vertices.is_empty() {
        &scene.leaders
    } else {
        &scene.hull_vertices
    };
    let finite: Vec<Vec3> = points
        .iter()
        .map(|p| Vec3::from(*p))
        .filter(|p| p.is_finite())
        .collect();
    (!finite.is_empty()).then(|| finite.iter().copied().sum::<Vec3>() / finite.len() as f32)
}

/// Marker radius [m] for a scene whose bodies span `bounds`: small against the formation,
/// never zero.
pub fn marker_radius_for(bounds: Option<Bounds>) -> f32 {
    match bounds {
        Some(b) if b.diagonal() > 1e-6 => 0.02 * b.diagonal(),
        _ => 0.05,
    }
}

/// The largest "nice" step (1, 2 or 5 × 10^k) not above `x`.
pub fn nice_step(x: f32) -> f32 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let exp = x.log10().floor();
    let base = 10f32.powf(exp);
    let m = x / base;
    let f = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    f * base
}

/// Leader-derived hull colour: the mean leader colour, so the hull matches its leaders.
fn hull_color(scene: &Scene3d) -> Rgba {
    if scene.leader_colors.is_empty() {
        return [0.55, 0.6, 0.7, 1.0];
    }
    let mut sum = [0.0f32; 4];
    for c in &scene.leader_colors {
        for (s, v) in sum.iter_mut().zip(c) {
            *s += v;
        }
    }
    sum.map(|s| s / scene.leader_colors.len() as f32)
}

fn with_alpha(c: Rgba, a: f32) -> Rgba {
    [c[0], c[1], c[2], c[3] * a]
}

/// Inputs of [`build`] besides the scene.
#[derive(Clone, Copy, Debug)]
pub struct BuildParams {
    /// Marker radius [m] (spheres; leaders' diamonds are a bit larger).
    pub marker_radius: f32,
    /// Bounds of the whole scene ([`scene_bounds`]), sizing the grid.
    pub scene_bounds: Option<Bounds>,
    /// Where the grid is centred (x, y used) [m].
    pub grid_centre: Vec3,
    /// Half the visible height at the target [m], so the grid covers the view.
    pub view_half_height: f32,
    /// Theme colours.
    pub theme: Theme,
}

/// Above this many followers bodies are drawn with the coarse meshes (software rasterisers spend
/// most of a 10,000-follower frame on the fine meshes' triangles).
pub const COARSE_MESHES_ABOVE: usize = 1500;
/// Hull face alpha: enough to read the volume, little enough to see followers inside.
const HULL_FACE_ALPHA: f32 = 0.2;
/// Widths [px].
const TRAIL_WIDTH: f32 = 1.5;
const RING_WIDTH: f32 = 1.5;
const HULL_EDGE_WIDTH: f32 = 2.0;
const AXIS_WIDTH: f32 = 2.0;
const GRID_WIDTH: f32 = 1.0;
/// Segments of an equilibrium ring; must match `RING_SEGMENTS` in view3d.wgsl.
pub const RING_SEGMENTS: u32 = 32;

/// Build the frame's geometry from the scene.
pub fn build(scene: &Scene3d, params: &BuildParams, out: &mut FrameGeometry) {
    out.instances.clear();
    out.lines.clear();
    out.faces.clear();
    out.rings.clear();
    out.axis_tips.clear();
    let r = params.marker_radius.max(1e-6);
    let fallback = [0.8, 0.8, 0.8, 1.0];

    // --- Mesh instances, grouped by mesh; large swarms use the coarse meshes.
    out.instance_ranges = Default::default();
    let (sphere_kind, vehicle_kind) = if scene.followers.len() > COARSE_MESHES_ABOVE {
        (MeshKind::SphereLow, MeshKind::VehicleLow)
    } else {
        (MeshKind::Sphere, MeshKind::Vehicle)
    };
    let identity = Mat3::IDENTITY.to_cols_array_2d();
    let start = out.instances.len() as u32;
    for (i, p) in scene.leaders.iter().enumerate() {
        out.instances.push(MeshInstance {
            rotation: identity,
            scale: [1.3 * r, 1.3 * r, 1.8 * r],
            translation: *p,
            color: scene.leader_colors.get(i).copied().unwrap_or(fallback),
        });
    }
    out.instance_ranges[MeshKind::Diamond as usize] = start..out.instances.len() as u32;
    let start = out.instances.len() as u32;
    for f in scene
        .followers
        .iter()
        .filter(|f| f.shape == BodyShape::Sphere)
    {
        out.instances.push(MeshInstance {
            rotation: identity,
            scale: [r; 3],
            translation: f.position,
            color: f.color,
        });
    }
    out.instance_ranges[sphere_kind as usize] = start..out.instances.len() as u32;
    let start = out.instances.len() as u32;
    for f in &scene.followers {
        if let BodyShape::Vehicle { length } = f.shape {
            let [roll, pitch, yaw] = f.rpy;
            let rotation = Mat3::from_rotation_z(yaw)
                * Mat3::from_rotation_y(pitch)
                * Mat3::from_rotation_x(roll);
            let length = if length.is_finite() && length > 0.0 {
                length
            } else {
                10.0 * r
            };
            out.instances.push(MeshInstance {
                rotation: rotation.to_cols_array_2d(),
                scale: [length; 3],
                translation: f.position,
                color: f.color,
            });
        }
    }
    out.instance_ranges[vehicle_kind as usize] = start..out.instances.len() as u32;

    // --- Grid on z = 0, fading with distance from its centre.
    let start = out.lines.len() as u32;
    out.grid_step = push_grid(params, &mut out.lines);
    out.grid_lines = start..out.lines.len() as u32;

    // --- Opaque lines.
    let start = out.lines.len() as u32;
    let hull = hull_color(scene);
    for e in &scene.hull_edges {
        let (Some(a), Some(b)) = (
            scene.hull_vertices.get(e[0] as usize),
            scene.hull_vertices.get(e[1] as usize),
        ) else {
            continue;
        };
        push_segment(&mut out.lines, *a, *b, hull, hull, HULL_EDGE_WIDTH);
    }
    for f in &scene.followers {
        let radius = match f.shape {
            BodyShape::Sphere => 1.8 * r,
            BodyShape::Vehicle { length } if length.is_finite() && length > 0.0 => 0.6 * length,
            BodyShape::Vehicle { .. } => 1.8 * r,
        };
        if f.ring && Vec3::from(f.equilibrium).is_finite() {
            out.rings.push(RingInstance {
                centre: f.equilibrium,
                radius,
                color: f.color,
                width_px: RING_WIDTH,
                _pad: [0.0; 3],
            });
        }
    }
    for p in &scene.polylines {
        for w in p.points.windows(2) {
            push_segment(&mut out.lines, w[0], w[1], p.color, p.color, p.width_px);
        }
    }
    let axis_len = 2.0 * out.grid_step;
    for (k, label) in scene.axis_labels.iter().enumerate() {
        if label.is_empty() {
            continue;
        }
        let tip = Vec3::AXES[k] * axis_len;
        let c = params.theme.axes[k];
        push_segment(&mut out.lines, [0.0; 3], tip.into(), c, c, AXIS_WIDTH);
        out.axis_tips.push((k, tip));
    }
    out.opaque_lines = start..out.lines.len() as u32;

    // --- Fading trails: transparent at the oldest point, full colour at the newest.
    let start = out.lines.len() as u32;
    let leader_trails = scene
        .leader_trails
        .iter()
        .enumerate()
        .map(|(i, t)| (t, scene.leader_colors.get(i).copied().unwrap_or(fallback)));
    let follower_trails = scene.followers.iter().map(|f| (&f.trail, f.color));
    for (trail, color) in leader_trails.chain(follower_trails) {
        let n = trail.len();
        if n < 2 {
            continue;
        }
        let fade = |i: usize| with_alpha(color, i as f32 / (n - 1) as f32);
        for (i, w) in trail.windows(2).enumerate() {
            push_segment(
                &mut out.lines,
                w[0],
                w[1],
                fade(i),
                fade(i + 1),
                TRAIL_WIDTH,
            );
        }
    }
    out.fading_lines = start..out.lines.len() as u32;

    // --- Hull faces, flat shaded.
    let face_color = [hull[0], hull[1], hull[2], HULL_FACE_ALPHA];
    for t in &scene.hull_triangles {
        let v = t.map(|i| scene.hull_vertices.get(i as usize).map(|p| Vec3::from(*p)));
        let [Some(a), Some(b), Some(c)] = v else {
            continue;
        };
        let normal = (b - a).cross(c - a).normalize_or_zero();
        for p in [a, b, c] {
            out.faces.push(FaceVertex {
                position: p.into(),
                normal: normal.into(),
                color: face_color,
            });
        }
    }
}

fn push_segment(
    lines: &mut Vec<LineSegment>,
    a: [f32; 3],
    b: [f32; 3],
    ca: Rgba,
    cb: Rgba,
    width_px: f32,
) {
    if !(Vec3::from(a).is_finite() && Vec3::from(b).is_finite()) {
        return;
    }
    lines.push(LineSegment {
        a,
        width_px,
        b,
        _pad: 0.0,
        color_a: ca,
        color_b: cb,
    });
}

/// Grid on z = 0 around `params.grid_centre`, covering the scene and the view; returns the step.
fn push_grid(params: &BuildParams, lines: &mut Vec<LineSegment>) -> f32 {
    const PIECES: usize = 12;
    let extent = params.scene_bounds.map_or(1.0, |b| {
        let d = b.max - b.min;
        d.x.max(d.y)
    });
    let span = extent.max(2.0 * params.view_half_height).max(1e-3);
    let step = nice_step(span / 8.0);
    let half_lines = (span / step).ceil().clamp(2.0, 60.0);
    let half = half_lines * step;
    let cx = (params.grid_centre.x / step).round() * step;
    let cy = (params.grid_centre.y / step).round() * step;
    let base = params.theme.grid;
    let alpha_at = |x: f32, y: f32| {
        let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt() / half;
        with_alpha(base, (1.0 - d * d).max(0.0))
    };
    let n = half_lines as i32;
    for k in -n..=n {
        let offset = k as f32 * step;
        for along_x in [true, false] {
            for piece in 0..PIECES {
                let t0 = -half + 2.0 * half * piece as f32 / PIECES as f32;
                let t1 = -half + 2.0 * half * (piece + 1) as f32 / PIECES as f32;
                let (a, b) = if along_x {
                    ([cx + t0, cy + offset, 0.0], [cx + t1, cy + offset, 0.0])
                } else {
                    ([cx + offset, cy + t0, 0.0], [cx + offset, cy + t1, 0.0])
                };
                let (ca, cb) = (alpha_at(a[0], a[1]), alpha_at(b[0], b[1]));
                if ca[3] <= 0.0 && cb[3] <= 0.0 {
                    continue;
                }
                push_segment(lines, a, b, ca, cb, GRID_WIDTH);
            }
        }
    }
    step
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::scene::FollowerDraw;

    fn params() -> BuildParams {
        BuildParams {
            marker_radius: 0.1,
            scene_bounds: None,
            grid_centre: Vec3::ZERO,
            view_half_height: 2.0,
            theme: Theme {
                grid: [0.5; 4],
                axes: [[1.0, 0.0, 0.0, 1.0]; 3],
            },
        }
    }

    fn follower(shape: BodyShape, trail: usize) -> FollowerDraw {
        FollowerDraw {
            position: [1.0, 2.0, 3.0],
            rpy: [0.1, 0.2, 0.3],
            shape,
            color: [0.2, 0.4, 0.6, 1.0],
            trail: (0..trail).map(|i| [i as f32, 0.0, 0.0]).collect(),
            equilibrium: [0.0; 3],
            ring: true,
        }
    }

    #[test]
    fn instances_are_grouped_by_mesh_and_counted_once() {
        let scene = Scene3d {
            leaders: vec![[0.0; 3]; 4],
            followers: vec![
                follower(BodyShape::Sphere, 0),
                follower(BodyShape::Vehicle { length: 0.5 }, 0),
                follower(BodyShape::Sphere, 0),
            ],
            ..Default::default()
        };
        let mut g = FrameGeometry::default();
        build(&scene, &params(), &mut g);
        assert_eq!(g.instance_ranges, [0..4, 4..6, 6..7, 0..0, 0..0]);
        assert_eq!(g.instances.len(), 7);
    }

    #[test]
    fn large_swarms_use_the_coarse_meshes_and_a_rebuild_clears_them() {
        // Above COARSE_MESHES_ABOVE followers every body is an instance of a coarse mesh and the
        // fine meshes draw nothing; a later small scene goes back to the fine meshes only.
        let n = COARSE_MESHES_ABOVE + 1;
        let mut followers = vec![follower(BodyShape::Sphere, 0); n];
        followers[0] = follower(BodyShape::Vehicle { length: 0.5 }, 0);
        let scene = Scene3d {
            leaders: vec![[0.0; 3]; 4],
            followers,
            ..Default::default()
        };
        let mut g = FrameGeometry::default();
        build(&scene, &params(), &mut g);
        let len = |k: MeshKind| g.instance_ranges[k as usize].len();
        assert_eq!((len(MeshKind::Sphere), len(MeshKind::Vehicle)), (0, 0));
        assert_eq!(
            (len(MeshKind::SphereLow), len(MeshKind::VehicleLow)),
            (n - 1, 1)
        );
        let small = Scene3d {
            followers: vec![follower(BodyShape::Sphere, 0)],
            ..Default::default()
        };
        build(&small, &params(), &mut g);
        assert_eq!(g.instance_ranges[MeshKind::SphereLow as usize].len(), 0);
        assert_eq!(g.instance_ranges[MeshKind::Sphere as usize].len(), 1);
    }

    #[test]
    fn vehicle_rotation_is_rz_ry_rx() {
        let scene = Scene3d {
            followers: vec![follower(BodyShape::Vehicle { length: 1.0 }, 0)],
            ..Default::default()
        };
        let mut g = FrameGeometry::default();
        build(&scene, &params(), &mut g);
        let m = Mat3::from_cols_array_2d(&g.instances[0].rotation);
        let expected = Mat3::from_euler(glam::EulerRot::ZYX, 0.3, 0.2, 0.1);
        assert!(m.abs_diff_eq(expected, 1e-6));
    }

    #[test]
    fn trail_alpha_fades_to_zero_at_the_oldest_point() {
        let scene = Scene3d {
            followers: vec![follower(BodyShape::Sphere, 5)],
            ..Default::default()
        };
        let mut g = FrameGeometry::default();
        build(&scene, &params(), &mut g);
        let trail = &g.lines[g.fading_lines.start as usize..g.fading_lines.end as usize];
        assert_eq!(trail.len(), 4);
        assert_eq!(trail[0].color_a[3], 0.0);
        assert_eq!(trail[3].color_b[3], 1.0);
    }

    #[test]
    fn degenerate_hulls_draw_edges_without_faces_and_ignore_bad_indices() {
        let scene = Scene3d {
            hull_vertices: vec![[0.0; 3], [1.0, 0.0, 0.0]],
            hull_edges: vec![[0, 1], [1, 7]],
            hull_triangles: vec![[0, 1, 9]],
            ..Default::default()
        };
        let mut g = FrameGeometry::default();
        build(&scene, &params(), &mut g);
        assert!(g.faces.is_empty());
        // One hull edge, no rings, no axes (labels are empty).
        assert_eq!(g.opaque_lines.len(), 1);
    }

    #[test]
    fn nice_step_is_one_two_or_five_times_a_power_of_ten() {
        for (x, step) in [
            (0.7, 0.5),
            (1.0, 1.0),
            (3.9, 2.0),
            (60.0, 50.0),
            (0.0, 1.0),
            (f32::NAN, 1.0),
        ] {
            assert!(
                (nice_step(x) - step).abs() < 1e-5 * step,
                "{x} -> {}",
                nice_step(x)
            );
        }
    }
}
