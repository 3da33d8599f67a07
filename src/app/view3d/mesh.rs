//! Unit meshes drawn instanced: the leaders' diamond, the point-mass sphere and the vehicle
//! (an ellipsoidal hull of length 1 along body +x with a light nose, a dark top fin and
//! stabilisers, so roll, pitch and yaw all read from any side).
//!
//! Built once on the CPU and uploaded into one static vertex/index buffer; each mesh is a
//! range in it.

use std::f32::consts::{PI, TAU};

use glam::Vec3;

/// One vertex of a unit mesh.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MeshVertex {
    /// Position in the body frame.
    pub position: [f32; 3],
    /// Outward unit normal in the body frame.
    pub normal: [f32; 3],
    /// Colour modifier: > 0 mixes the instance colour towards white, < 0 darkens it.
    pub tint: f32,
}

/// Where one mesh sits in the shared index buffer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshRange {
    /// Index range.
    pub indices: std::ops::Range<u32>,
    /// First vertex of the mesh; its indices are relative to it. Drawn by offsetting the
    /// vertex buffer rather than with a base vertex, which WebGL2 lacks.
    pub first_vertex: u32,
}

/// The meshes the view draws, in one vertex and one index array.
#[derive(Default)]
pub struct MeshSet {
    /// All vertices.
    pub vertices: Vec<MeshVertex>,
    /// All indices (each relative to its mesh's `first_vertex`).
    pub indices: Vec<u32>,
}

/// Index of each mesh in the set returned by [`unit_meshes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshKind {
    /// Leader marker: octahedron with vertices at ±1 on each axis.
    Diamond = 0,
    /// Unit sphere.
    Sphere = 1,
    /// Vehicle of length 1, nose at +x, fin at +z.
    Vehicle = 2,
    /// Unit sphere with 48 triangles instead of 252, for large swarms.
    SphereLow = 3,
    /// The vehicle with a coarse hull and the fin only (60 triangles instead of 324).
    VehicleLow = 4,
}

/// Number of [`MeshKind`]s.
pub const MESH_KINDS: usize = 5;

/// Builder for one mesh.
#[derive(Default)]
struct Builder {
    vertices: Vec<MeshVertex>,
    indices: Vec<u32>,
}

impl Builder {
    fn vertex(&mut self, p: Vec3, n: Vec3, tint: f32) -> u32 {
        let index = self.vertices.len() as u32;
        self.vertices.push(MeshVertex {
            position: p.into(),
            normal: n.normalize_or_zero().into(),
            tint,
        });
        index
    }

    /// A flat triangle, wound counter-clockwise seen from outside.
    fn flat_triangle(&mut self, a: Vec3, b: Vec3, c: Vec3, tint: f32) {
        let n = (b - a).cross(c - a);
        let i = self.vertex(a, n, tint);
        self.vertex(b, n, tint);
        self.vertex(c, n, tint);
        self.indices.extend([i, i + 1, i + 2]);
    }

    /// A flat quad a-b-c-d, counter-clockwise seen from outside.
    fn flat_quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3, tint: f32) {
        self.flat_triangle(a, b, c, tint);
        self.flat_triangle(a, c, d, tint);
    }

    /// Axis-aligned box.
    fn cuboid(&mut self, min: Vec3, max: Vec3, tint: f32) {
        let p = |x: bool, y: bool, z: bool| {
            Vec3::new(
                if x { max.x } else { min.x },
                if y { max.y } else { min.y },
                if z { max.z } else { min.z },
            )
        };
        let (f, t) = (false, true);
        self.flat_quad(p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t), tint); // +x
        self.flat_quad(p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f), tint); // −x
        self.flat_quad(p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f), tint); // +y
        self.flat_quad(p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t), tint); // −y
        self.flat_quad(p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t), tint); // +z
        self.flat_quad(p(f, f, f), p(f, t, f), p(t, t, f), p(t, f, f), tint); // −z
    }

    /// Ellipsoid with semi-axes `radii` around the x axis, smooth normals; `tint_of_x` picks the
    /// tint of each ring from its x coordinate.
    fn ellipsoid(
        &mut self,
        radii: Vec3,
        rings: u32,
        segments: u32,
        tint_of_x: impl Fn(f32) -> f32,
    ) {
        let start = self.vertices.len() as u32;
        for ring in 0..=rings {
            // Polar angle from +x (nose) to −x (tail).
            let theta = PI * ring as f32 / rings as f32;
            let (st, ct) = theta.sin_cos();
            for seg in 0..=segments {
                let phi = TAU * seg as f32 / segments as f32;
                let (sp, cp) = phi.sin_cos();
                let unit = Vec3::new(ct, st * cp, st * sp);
                let p = unit * radii;
                let n = unit / radii;
                let tint = tint_of_x(p.x);
                self.vertex(p, n, tint);
            }
        }
        let row = segments + 1;
        for ring in 0..rings {
            for seg in 0..segments {
                let a = start + ring * row + seg;
                let b = a + row;
                self.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
            }
        }
    }
}

/// Build the diamond, sphere and vehicle meshes (and coarse sphere and vehicle) and their ranges
/// (indexed by [`MeshKind`]).
pub fn unit_meshes() -> (MeshSet, [MeshRange; MESH_KINDS]) {
    let diamond = {
        let mut b = Builder::default();
        let (x, y, z) = (Vec3::X, Vec3::Y, Vec3::Z);
        for (sx, sy, sz) in [
            (1.0, 1.0, 1.0),
            (-1.0, 1.0, 1.0),
            (-1.0, -1.0, 1.0),
            (1.0, -1.0, 1.0),
            (1.0, 1.0, -1.0),
            (-1.0, 1.0, -1.0),
            (-1.0, -1.0, -1.0),
            (1.0, -1.0, -1.0),
        ] {
            let (a, b_, c) = (x * sx, y * sy, z * sz);
            // Keep the winding outward whatever the octant's handedness.
            if sx * sy * sz > 0.0 {
                b.flat_triangle(a, b_, c, 0.0);
            } else {
                b.flat_triangle(a, c, b_, 0.0);
            }
        }
        b
    };
    let sphere = {
        let mut b = Builder::default();
        b.ellipsoid(Vec3::ONE, 9, 14, |_| 0.0);
        b
    };
    let vehicle = {
        let mut b = Builder::default();
        // Slender hull (length 1, diameter 0.2) with a light nose cap.
        b.ellipsoid(Vec3::new(0.5, 0.1, 0.1), 12, 12, |x| {
            if x > 0.3 { 0.6 } else { 0.0 }
        });
        // Dark vertical fin on top at the tail: shows roll (it tilts) and up from down.
        b.cuboid(
            Vec3::new(-0.46, -0.012, 0.05),
            Vec3::new(-0.26, 0.012, 0.22),
            -0.55,
        );
        // Stabilisers, one each side, slightly lighter so the two sides of the fin differ.
        b.cuboid(
            Vec3::new(-0.44, 0.05, -0.01),
            Vec3::new(-0.32, 0.17, 0.01),
            -0.3,
        );
        b.cuboid(
            Vec3::new(-0.44, -0.17, -0.01),
            Vec3::new(-0.32, -0.05, 0.01),
            -0.3,
        );
        b
    };

    let sphere_low = {
        let mut b = Builder::default();
        b.ellipsoid(Vec3::ONE, 4, 6, |_| 0.0);
        b
    };
    let vehicle_low = {
        let mut b = Builder::default();
        b.ellipsoid(Vec3::new(0.5, 0.1, 0.1), 4, 6, |x| {
            if x > 0.3 { 0.6 } else { 0.0 }
        });
        b.cuboid(
            Vec3::new(-0.46, -0.012, 0.05),
            Vec3::new(-0.26, 0.012, 0.22),
            -0.55,
        );
        b
    };

    let mut set = MeshSet::default();
    let ranges = [diamond, sphere, vehicle, sphere_low, vehicle_low].map(|b| {
        let first_vertex = set.vertices.len() as u32;
        let first = set.indices.len() as u32;
        set.vertices.extend(b.vertices);
        set.indices.extend(b.indices);
        MeshRange {
            indices: first..set.indices.len() as u32,
            first_vertex,
        }
    });
    (set, ranges)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_index_points_inside_its_own_mesh() {
        let (set, ranges) = unit_meshes();
        for (k, r) in ranges.iter().enumerate() {
            let end = ranges
                .get(k + 1)
                .map_or(set.vertices.len() as u32, |n| n.first_vertex);
            for &i in &set.indices[r.indices.start as usize..r.indices.end as usize] {
                let v = r.first_vertex + i;
                assert!(v < end, "mesh {k}: index {i}");
            }
        }
    }

    #[test]
    fn coarse_meshes_have_at_most_a_quarter_of_the_triangles() {
        // The large-swarm meshes cut the rasteriser's work per follower at least 4×.
        let (_, r) = unit_meshes();
        let tris = |k: MeshKind| r[k as usize].indices.len() / 3;
        assert!(4 * tris(MeshKind::SphereLow) <= tris(MeshKind::Sphere));
        assert!(4 * tris(MeshKind::VehicleLow) <= tris(MeshKind::Vehicle));
        assert!(tris(MeshKind::SphereLow) > 0 && tris(MeshKind::VehicleLow) > 0);
    }

    #[test]
    fn triangles_face_outward_from_the_mesh_centre() {
        // Closed convex parts: the face normal points away from the part's centroid. Checked
        // on the diamond and the sphere (the vehicle's fins are boxes built the same way).
        let (set, ranges) = unit_meshes();
        for r in &ranges[..2] {
            let idx = &set.indices[r.indices.start as usize..r.indices.end as usize];
            for t in idx.chunks_exact(3) {
                let p = |i: u32| Vec3::from(set.vertices[(r.first_vertex + i) as usize].position);
                let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
                let n = (b - a).cross(c - a);
                if n.length() > 1e-6 {
                    assert!(n.dot((a + b + c) / 3.0) > 0.0);
                }
            }
        }
    }
}
