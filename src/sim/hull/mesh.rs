//! Hull outlines and meshes for figures and the 3-D view: [`hull_2d`] and [`hull_mesh_3d`]
//! (the method is described in the parent module).

use super::{HullWorkspace, distance_to_hull, pow2_scale};

/// Collinearity tolerance of [`hull_2d`], relative to the extent of its input.
const HULL2D_REL_TOL: f64 = 1e-12;
/// [`hull_mesh_3d`]: points this close (relative to the bounding-box diagonal) coincide, lie on
/// a facet plane or on a polygon edge.
pub(super) const MESH_REL_TOL: f64 = 1e-8;
/// [`hull_mesh_3d`]: a cloud thinner than this (relative to the diagonal) is a polygon, one
/// narrower is a segment. Set above `MESH_REL_TOL` because a solid that thin has side facets of
/// height h ≈ thickness whose float planes carry rounding ≈ u·L/h, which the facet merging
/// must not confuse with geometry; drawn, such a solid is flat anyway.
pub(super) const MESH_FLAT_TOL: f64 = 1e-6;
/// [`hull_mesh_3d`]: the combinatorial hull is computed on the points snapped to a grid of
/// 2^-GRID_BITS of their largest coordinate, where orientation tests are exact in i128.
const GRID_BITS: u32 = 38;

/// Indices of the 2-D convex hull's vertices in counter-clockwise order (Andrew's monotone
/// chain), starting from the lowest-x (then lowest-y) point.
///
/// Points on the boundary between two vertices (collinear within 1e-12 of the extent) are
/// dropped; duplicates are reported once (lowest index). Degenerate inputs give one index (all
/// points equal) or two (all collinear: the two extremes); an empty input, or one with only
/// non-finite points, gives none. Points with a non-finite coordinate are ignored.
pub fn hull_2d(points: &[[f64; 2]]) -> Vec<usize> {
    let idx: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].iter().all(|v| v.is_finite()))
        .collect();
    let big = idx
        .iter()
        .flat_map(|&i| points[i])
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let s = pow2_scale(big);
    let scaled: Vec<[f64; 2]> = points.iter().map(|p| [p[0] * s, p[1] * s]).collect();
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for &i in &idx {
        for k in 0..2 {
            lo[k] = lo[k].min(scaled[i][k]);
            hi[k] = hi[k].max(scaled[i][k]);
        }
    }
    let extent = if idx.is_empty() {
        0.0
    } else {
        (hi[0] - lo[0]).hypot(hi[1] - lo[1])
    };
    monotone_chain(&scaled, idx, HULL2D_REL_TOL * extent)
}

pub(super) fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Monotone chain over `idx` (valid indices into `pts`, finite coordinates); a middle point is
/// kept only if it lies more than `tol` to the left of the chord joining its neighbours.
fn monotone_chain(pts: &[[f64; 2]], mut idx: Vec<usize>, tol: f64) -> Vec<usize> {
    // `+ 0.0` maps −0.0 to +0.0 so that equal points sort next to each other.
    idx.sort_by(|&a, &b| {
        (pts[a][0] + 0.0)
            .total_cmp(&(pts[b][0] + 0.0))
            .then((pts[a][1] + 0.0).total_cmp(&(pts[b][1] + 0.0)))
    });
    idx.dedup_by(|a, b| pts[*a] == pts[*b]);
    if idx.len() <= 2 {
        return idx;
    }
    let left = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (pts[o], pts[a], pts[b]);
        cross2(o, a, b) > tol * (b[0] - o[0]).hypot(b[1] - o[1])
    };
    let mut hull: Vec<usize> = Vec::with_capacity(2 * idx.len());
    for &i in &idx {
        while hull.len() >= 2 && !left(hull[hull.len() - 2], hull[hull.len() - 1], i) {
            hull.pop();
        }
        hull.push(i);
    }
    let lower_len = hull.len() + 1;
    for &i in idx.iter().rev().skip(1) {
        while hull.len() >= lower_len && !left(hull[hull.len() - 2], hull[hull.len() - 1], i) {
            hull.pop();
        }
        hull.push(i);
    }
    // The upper chain ends where the lower one started.
    hull.pop();
    hull
}

/// What a 3-D hull degenerates to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HullShape {
    /// No (finite) points.
    Empty,
    /// All points coincide.
    Point,
    /// All points on a line.
    Segment,
    /// All points in a plane.
    Polygon,
    /// A solid.
    Polyhedron,
}

/// A convex hull in 3-D, ready to draw.
///
/// * `Point`: one vertex. `Segment`: the two end points and one edge.
/// * `Polygon`: the polygon's corners in counter-clockwise order (seen from one side), fan
///   triangles, and its boundary as edges.
/// * `Polyhedron`: the hull's corners; triangles wound counter-clockwise seen from outside (each
///   facet polygon fanned); edges are the true edges between facets (no diagonals).
#[derive(Debug, Clone, PartialEq)]
pub struct HullMesh {
    /// What the hull degenerates to.
    pub shape: HullShape,
    /// Hull corners (copies of input points).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
    /// Edges as index pairs into `vertices`, each listed once.
    pub edges: Vec<[u32; 2]>,
}

impl HullMesh {
    fn empty(shape: HullShape) -> Self {
        Self {
            shape,
            vertices: Vec::new(),
            triangles: Vec::new(),
            edges: Vec::new(),
        }
    }
}

pub(super) type V3 = [f64; 3];

pub(super) fn sub3(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(super) fn dot3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(super) fn cross3(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(super) fn norm3(a: V3) -> f64 {
    dot3(a, a).sqrt()
}
pub(super) fn scale3(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Index conversion for mesh output; hulls never approach 2³² vertices.
fn idx32(i: usize) -> u32 {
    u32::try_from(i).unwrap_or(u32::MAX)
}

/// Index of the element maximising `f` (first on ties), or 0 for an empty range.
fn argmax_by(n: usize, mut f: impl FnMut(usize) -> f64) -> (usize, f64) {
    let mut best = (0, f64::NEG_INFINITY);
    for i in 0..n {
        let v = f(i);
        if v > best.1 {
            best = (i, v);
        }
    }
    best
}

/// Convex hull of a 3-D point set as a drawable mesh (see [`HullMesh`]).
///
/// Points with a non-finite coordinate are ignored. Tolerances are relative to the diagonal L of
/// the bounding box: a cloud within 1e-6·L of a line is a `Segment`, within 1e-6·L of a plane a
/// `Polygon` (its vertices are the input points, so they may sit that far off one plane); within
/// a solid, points closer than 1e-8·L coincide or lie on a facet or edge. Cost: one small
/// distance solve per point, then O(h²) for the h hull corners; meant for clouds of up to a few
/// hundred points.
pub fn hull_mesh_3d(points: &[[f64; 3]]) -> HullMesh {
    let orig: Vec<V3> = points
        .iter()
        .copied()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .collect();
    if orig.is_empty() {
        return HullMesh::empty(HullShape::Empty);
    }
    let big = orig.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let s = pow2_scale(big);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &orig {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] * s);
            hi[k] = hi[k].max(p[k] * s);
        }
    }
    // Centring before any differences keeps cancellation relative to the extent.
    let center = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let c: Vec<V3> = orig.iter().map(|&p| sub3(scale3(p, s), center)).collect();
    let size = sub3(hi, lo);
    let diag = norm3(size);
    let cmag = big * s;
    let point_mesh = |p: V3| HullMesh {
        shape: HullShape::Point,
        vertices: vec![p],
        triangles: Vec::new(),
        edges: Vec::new(),
    };
    if diag <= 1e-12 * cmag {
        return point_mesh(orig[0]);
    }
    let eps = MESH_REL_TOL * diag;
    let n = c.len();

    // Far-apart seed points make the line and plane tests well conditioned.
    let axis = argmax_by(3, |k| size[k]).0;
    let a = argmax_by(n, |i| -c[i][axis]).0;
    let (b, dab) = argmax_by(n, |i| norm3(sub3(c[i], c[a])));
    if dab <= eps {
        return point_mesh(orig[a]);
    }
    let u = scale3(sub3(c[b], c[a]), 1.0 / dab);
    let (ci, h) = argmax_by(n, |i| norm3(cross3(u, sub3(c[i], c[a]))));
    let segment = || {
        let t = |i: usize| dot3(u, sub3(c[i], c[a]));
        let imin = argmax_by(n, |i| -t(i)).0;
        let imax = argmax_by(n, t).0;
        HullMesh {
            shape: HullShape::Segment,
            vertices: vec![orig[imin], orig[imax]],
            triangles: Vec::new(),
            edges: vec![[0, 1]],
        }
    };
    if h <= MESH_FLAT_TOL * diag {
        return segment();
    }
    let nrm = scale3(cross3(u, sub3(c[ci], c[a])), 1.0 / h);
    let (_, hd) = argmax_by(n, |i| dot3(nrm, sub3(c[i], c[a])).abs());
    let planar = || {
        let v = cross3(nrm, u);
        let flat: Vec<[f64; 2]> = c
            .iter()
            .map(|&p| {
                let d = sub3(p, c[a]);
                [dot3(u, d), dot3(v, d)]
            })
            .collect();
        let ring = monotone_chain(&flat, (0..n).collect(), eps);
        if ring.len() < 3 {
            return segment();
        }
        let k = ring.len();
        HullMesh {
            shape: HullShape::Polygon,
            vertices: ring.iter().map(|&i| orig[i]).collect(),
            triangles: (1..k - 1).map(|i| [0, idx32(i), idx32(i + 1)]).collect(),
            edges: (0..k).map(|i| [idx32(i), idx32((i + 1) % k)]).collect(),
        }
    };
    if hd <= MESH_FLAT_TOL * diag {
        return planar();
    }
    // The grid snap cannot flatten a cloud this thick; the fallback is only a guard.
    polyhedron(&orig, &c, eps).unwrap_or_else(planar)
}

/// Exact orientation on the integer grid: positive when `d` lies on the side of
/// (b − a) × (c − a). Coordinates are below 2^39 in magnitude, so every intermediate fits in i128.
fn orient(a: [i64; 3], b: [i64; 3], c: [i64; 3], d: [i64; 3]) -> i128 {
    let rel = |p: [i64; 3]| {
        [
            i128::from(p[0]) - i128::from(a[0]),
            i128::from(p[1]) - i128::from(a[1]),
            i128::from(p[2]) - i128::from(a[2]),
        ]
    };
    let (u, v, w) = (rel(b), rel(c), rel(d));
    (u[1] * v[2] - u[2] * v[1]) * w[0]
        + (u[2] * v[0] - u[0] * v[2]) * w[1]
        + (u[0] * v[1] - u[1] * v[0]) * w[2]
}

/// Records an undirected edge as (smaller, larger) index.
fn push_edge(edges: &mut Vec<[u32; 2]>, a: u32, b: u32) {
    edges.push([a.min(b), a.max(b)]);
}

/// Directed edges of a triangle, in its winding order.
fn tri_edges(t: [usize; 3]) -> [(usize, usize); 3] {
    [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]
}

/// Mesh of a full-dimensional hull (see the module doc); `None` only if the snapped cloud turned
/// out flat.
pub(super) fn polyhedron(orig: &[V3], c: &[V3], eps: f64) -> Option<HullMesh> {
    // Drop every point within eps of the hull of the points still kept (interior points,
    // points on facets or edges, near-duplicates). Testing against the *remaining* points keeps
    // one of each duplicate pair, and conv(kept) contains the dropped points up to a small
    // multiple of eps.
    let mut kept = vec![true; c.len()];
    let mut ws = HullWorkspace::new();
    let mut others: Vec<f64> = Vec::with_capacity(3 * c.len());
    for (i, &p) in c.iter().enumerate() {
        others.clear();
        for (k, q) in c.iter().enumerate() {
            if k != i && kept[k] {
                others.extend_from_slice(q);
            }
        }
        if distance_to_hull(&others, 3, &p, &mut ws).is_some_and(|d| d <= eps) {
            kept[i] = false;
        }
    }
    let uniq: Vec<usize> = (0..c.len()).filter(|&i| kept[i]).collect();
    let qp: Vec<V3> = uniq.iter().map(|&i| c[i]).collect();
    let m = qp.len();
    let cm = qp.iter().flatten().fold(0.0f64, |acc, v| acc.max(v.abs()));
    let grid = if cm > 0.0 {
        (1u64 << GRID_BITS) as f64 / cm
    } else {
        1.0
    };
    // `as` saturates, and |v·grid| ≤ 2^38 anyway.
    let ip: Vec<[i64; 3]> = qp
        .iter()
        .map(|p| p.map(|v| (v * grid).round() as i64))
        .collect();
    let sign = |a: usize, b: usize, c: usize, d: usize| orient(ip[a], ip[b], ip[c], ip[d]).signum();

    // Seed tetrahedron from far-apart points, the last one chosen by the exact predicate.
    let s0 = argmax_by(m, |i| qp[i][0]).0;
    let s1 = argmax_by(m, |i| norm3(sub3(qp[i], qp[s0]))).0;
    let dir = sub3(qp[s1], qp[s0]);
    let s2 = argmax_by(m, |i| norm3(cross3(dir, sub3(qp[i], qp[s0])))).0;
    let mut s3 = None;
    let mut best = 0i128;
    for d in 0..m {
        let o = orient(ip[s0], ip[s1], ip[s2], ip[d]).abs();
        if o > best {
            best = o;
            s3 = Some(d);
        }
    }
    let s3 = s3?;

    // Directed edge (x, y) → the live face having it, as a dense m × m table (m is the number
    // of corner candidates, small), NONE when absent.
    const NONE: usize = usize::MAX;
    let mut faces: Vec<[usize; 3]> = Vec::new();
    let mut alive: Vec<bool> = Vec::new();
    let mut edge_face = vec![NONE; m * m];
    let key = |(x, y): (usize, usize)| x * m + y;
    let add_face = |faces: &mut Vec<[usize; 3]>,
                    alive: &mut Vec<bool>,
                    edge_face: &mut [usize],
                    f: [usize; 3]| {
        for e in tri_edges(f) {
            edge_face[key(e)] = faces.len();
        }
        faces.push(f);
        alive.push(true);
    };
    for (x, y, z, w) in [
        (s0, s1, s2, s3),
        (s0, s1, s3, s2),
        (s0, s2, s3, s1),
        (s1, s2, s3, s0),
    ] {
        let f = if sign(x, y, z, w) > 0 {
            [x, z, y]
        } else {
            [x, y, z]
        };
        add_face(&mut faces, &mut alive, &mut edge_face, f);
    }

    // Farthest points first: later ones are then mostly inside and cost one sweep each.
    let centroid = scale3(
        [0, 1, 2].map(|k| qp[s0][k] + qp[s1][k] + qp[s2][k] + qp[s3][k]),
        0.25,
    );
    let mut order: Vec<usize> = (0..m).filter(|&i| ![s0, s1, s2, s3].contains(&i)).collect();
    order.sort_by(|&x, &y| norm3(sub3(qp[y], centroid)).total_cmp(&norm3(sub3(qp[x], centroid))));
    let mut stamp: Vec<usize> = Vec::new();
    let mut visible: Vec<usize> = Vec::new();
    let mut horizon: Vec<(usize, usize)> = Vec::new();
    for (round, &p) in order.iter().enumerate() {
        let mark = round + 1;
        visible.clear();
        for (f, face) in faces.iter().enumerate() {
            if alive[f] && sign(face[0], face[1], face[2], p) > 0 {
                visible.push(f);
            }
        }
        if visible.is_empty() {
            continue;
        }
        stamp.resize(faces.len(), 0);
        for &f in &visible {
            stamp[f] = mark;
        }
        // With exact predicates the visible faces form a disk; its boundary is the horizon.
        horizon.clear();
        for &f in &visible {
            for (x, y) in tri_edges(faces[f]) {
                let twin_visible = stamp.get(edge_face[key((y, x))]) == Some(&mark);
                if !twin_visible {
                    horizon.push((x, y));
                }
            }
        }
        for &f in &visible {
            alive[f] = false;
            for e in tri_edges(faces[f]) {
                edge_face[key(e)] = NONE;
            }
        }
        for &(x, y) in &horizon {
            add_face(&mut faces, &mut alive, &mut edge_face, [x, y, p]);
        }
    }

    // Triangles of the exact hull with their float geometry.
    let mut face_tri = vec![NONE; faces.len()];
    let mut tris: Vec<[usize; 3]> = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        if alive[f] {
            face_tri[f] = tris.len();
            tris.push(*face);
        }
    }
    let neighbour = |(x, y): (usize, usize)| {
        let t = *face_tri.get(edge_face[key((y, x))])?;
        (t != NONE).then_some(t)
    };
    let raw_normal = |t: [usize; 3]| cross3(sub3(qp[t[1]], qp[t[0]]), sub3(qp[t[2]], qp[t[0]]));
    let unit_normal = |t: [usize; 3]| {
        let n = raw_normal(t);
        let l = norm3(n);
        if l > 0.0 {
            scale3(n, 1.0 / l)
        } else {
            [0.0; 3]
        }
    };

    // Region growing from the largest triangles, whose planes are the most accurate: a
    // neighbour joins when its vertices are within eps of the seed plane and it does not face
    // the other way (slivers with a rounding-dominated normal may join).
    let mut by_area: Vec<usize> = (0..tris.len()).collect();
    by_area.sort_by(|&x, &y| norm3(raw_normal(tris[y])).total_cmp(&norm3(raw_normal(tris[x]))));
    let mut group = vec![usize::MAX; tris.len()];
    let mut planes: Vec<(V3, V3)> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    for &seed in &by_area {
        if group[seed] != usize::MAX {
            continue;
        }
        let g = planes.len();
        let nrm = unit_normal(tris[seed]);
        let origin = qp[tris[seed][0]];
        planes.push((nrm, origin));
        group[seed] = g;
        stack.push(seed);
        while let Some(t) = stack.pop() {
            for e in tri_edges(tris[t]) {
                let Some(nb) = neighbour(e) else {
                    continue;
                };
                let joins = group[nb] == usize::MAX
                    && dot3(unit_normal(tris[nb]), nrm) > -0.5
                    && tris[nb]
                        .iter()
                        .all(|&v| dot3(nrm, sub3(qp[v], origin)).abs() <= eps);
                if joins {
                    group[nb] = g;
                    stack.push(nb);
                }
            }
        }
    }
    let ng = planes.len();

    // Facets meeting at each hull vertex.
    let mut vgroups: Vec<Vec<usize>> = vec![Vec::new(); m];
    for (t, tri) in tris.iter().enumerate() {
        for &v in tri {
            if !vgroups[v].contains(&group[t]) {
                vgroups[v].push(group[t]);
            }
        }
    }

    // Boundary loop of each facet; a facet whose boundary is not one simple loop (possible only
    // through tolerance effects) keeps its triangles, and its vertices are pinned.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ng];
    for (t, &g) in group.iter().enumerate() {
        members[g].push(t);
    }
    let mut loops: Vec<Option<Vec<usize>>> = Vec::with_capacity(ng);
    let mut pinned = vec![false; m];
    for (g, ts) in members.iter().enumerate() {
        let boundary: Vec<(usize, usize)> = ts
            .iter()
            .flat_map(|&t| tri_edges(tris[t]))
            .filter(|&e| neighbour(e).is_none_or(|nb| group[nb] != g))
            .collect();
        let mut ring = Vec::with_capacity(boundary.len());
        let simple = boundary.first().is_some_and(|&(start, _)| {
            let mut cur = start;
            for _ in 0..boundary.len() {
                let mut outgoing = boundary.iter().filter(|e| e.0 == cur);
                match (outgoing.next(), outgoing.next()) {
                    (Some(&(_, next)), None) => {
                        ring.push(cur);
                        cur = next;
                    }
                    _ => return false,
                }
                if cur == start {
                    break;
                }
            }
            cur == start && ring.len() == boundary.len()
        });
        if simple {
            loops.push(Some(ring));
        } else {
            for &t in ts {
                for &v in &tris[t] {
                    pinned[v] = true;
                }
            }
            loops.push(None);
        }
    }

    // A loop vertex shared by exactly two facets and on the line through its loop neighbours
    // is not a corner. Both facets see the same neighbours there, so they drop it together and
    // the mesh stays watertight. A facet left with fewer than 3 corners pins its vertices and
    // the decision is repeated.
    let corners = |pinned: &[bool], ring: &[usize]| -> Vec<usize> {
        let k = ring.len();
        (0..k)
            .filter(|&i| {
                let v = ring[i];
                let (a, b) = (ring[(i + k - 1) % k], ring[(i + 1) % k]);
                let line = sub3(qp[b], qp[a]);
                let ll = norm3(line);
                let off = if ll > 0.0 {
                    norm3(cross3(line, sub3(qp[v], qp[a]))) / ll
                } else {
                    norm3(sub3(qp[v], qp[a]))
                };
                pinned[v] || vgroups[v].len() != 2 || off > eps
            })
            .map(|i| ring[i])
            .collect()
    };
    let mut polygons: Vec<Option<Vec<usize>>>;
    let mut rounds = 0;
    loop {
        polygons = loops
            .iter()
            .map(|l| l.as_ref().map(|ring| corners(&pinned, ring)))
            .collect();
        let mut changed = false;
        for (l, poly) in loops.iter().zip(&polygons) {
            if let (Some(ring), Some(poly)) = (l, poly)
                && poly.len() < 3
            {
                for &v in ring {
                    changed |= !pinned[v];
                    pinned[v] = true;
                }
            }
        }
        rounds += 1;
        if !changed || rounds > ng + 1 {
            break;
        }
    }

    let mut vmap: Vec<Option<u32>> = vec![None; m];
    let mut vertices: Vec<V3> = Vec::new();
    let mut id = |v: usize, vertices: &mut Vec<V3>| -> u32 {
        *vmap[v].get_or_insert_with(|| {
            vertices.push(orig[uniq[v]]);
            idx32(vertices.len() - 1)
        })
    };
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut edges: Vec<[u32; 2]> = Vec::new();
    for (g, poly) in polygons.iter().enumerate() {
        match poly {
            Some(poly) if poly.len() >= 3 => {
                let nrm = planes[g].0;
                let k = poly.len();
                // Fan from the corner whose thinnest fan triangle is the fattest.
                let fan_min = |apex: usize| {
                    (1..k - 1)
                        .map(|i| {
                            let (b, c2) = (poly[(apex + i) % k], poly[(apex + i + 1) % k]);
                            let pa = qp[poly[apex]];
                            dot3(cross3(sub3(qp[b], pa), sub3(qp[c2], pa)), nrm)
                        })
                        .fold(f64::INFINITY, f64::min)
                };
                let apex = argmax_by(k, fan_min).0;
                let ids: Vec<u32> = (0..k)
                    .map(|i| id(poly[(apex + i) % k], &mut vertices))
                    .collect();
                for i in 1..k - 1 {
                    triangles.push([ids[0], ids[i], ids[i + 1]]);
                }
                for i in 0..k {
                    push_edge(&mut edges, ids[i], ids[(i + 1) % k]);
                }
            }
            _ => {
                for &t in &members[g] {
                    let [a, b, c2] = tris[t].map(|v| id(v, &mut vertices));
                    triangles.push([a, b, c2]);
                    for (x, y) in tri_edges(tris[t]) {
                        if neighbour((x, y)).is_none_or(|nb| group[nb] != g) {
                            let (x, y) = (id(x, &mut vertices), id(y, &mut vertices));
                            push_edge(&mut edges, x, y);
                        }
                    }
                }
            }
        }
    }
    edges.sort_unstable();
    edges.dedup();
    Some(HullMesh {
        shape: HullShape::Polyhedron,
        vertices,
        triangles,
        edges,
    })
}
