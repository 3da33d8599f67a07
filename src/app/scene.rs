//! Plain data the 3D view draws, built from a run each frame. The renderer knows nothing about
//! the simulation; the simulation knows nothing about the renderer (rapier's split).

/// RGBA colour in linear 0..1.
pub type Rgba = [f32; 4];

/// How a follower is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BodyShape {
    /// A sphere (point masses).
    Sphere,
    /// An elongated hull oriented by roll, pitch, yaw (the AUV), length [m].
    Vehicle {
        /// Hull length [m].
        length: f32,
    },
}

/// One follower at this frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FollowerDraw {
    /// Position in the world frame [m] (x, y, z; z up in the view).
    pub position: [f32; 3],
    /// Roll, pitch, yaw [rad] (zeros for point masses).
    pub rpy: [f32; 3],
    /// Shape.
    pub shape: BodyShape,
    /// Colour (consistent across the 3D view, plots and graph panel).
    pub color: Rgba,
    /// Trail of recent positions, oldest first (already downsampled).
    pub trail: Vec<[f32; 3]>,
    /// Lemma 1 equilibrium point q_d (position part), drawn as a ring when `ring` is set.
    pub equilibrium: [f32; 3],
    /// Draw the equilibrium ring (large swarms draw rings, like trails, for a subset only).
    pub ring: bool,
}

/// A polyline in the world (used for the two-link arms and anything else line-like).
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    /// Points [m].
    pub points: Vec<[f32; 3]>,
    /// Colour.
    pub color: Rgba,
    /// Width in pixels.
    pub width_px: f32,
}

/// Everything the 3D view draws in one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene3d {
    /// Leader positions [m].
    pub leaders: Vec<[f32; 3]>,
    /// Leader colours.
    pub leader_colors: Vec<Rgba>,
    /// Leaders' trails, oldest first.
    pub leader_trails: Vec<Vec<[f32; 3]>>,
    /// Convex hull of the leaders' positions: vertices, triangles and edges (from `sim::hull::hull_mesh_3d`).
    pub hull_vertices: Vec<[f32; 3]>,
    /// Hull triangles (indices into `hull_vertices`).
    pub hull_triangles: Vec<[u32; 3]>,
    /// Hull edges (indices into `hull_vertices`).
    pub hull_edges: Vec<[u32; 2]>,
    /// Followers.
    pub followers: Vec<FollowerDraw>,
    /// Extra polylines (arm links).
    pub polylines: Vec<Polyline>,
    /// True when the scenario is planar (m < 3): the view locks to the top view.
    pub planar: bool,
    /// Labels for the three axes, e.g. ["x [m]", "y [m]", "z [m]"] or ["q1 [rad]", "q2 [rad]", ""].
    pub axis_labels: [String; 3],
}
