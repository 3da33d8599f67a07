//! Tests of the 3-D hull meshes: polyhedra, flat and degenerate hulls, against the points.

use super::*;

fn tri_normal(m: &HullMesh, t: [u32; 3]) -> V3 {
    let [a, b, c] = t.map(|i| m.vertices[i as usize]);
    let n = cross3(sub3(b, a), sub3(c, a));
    scale3(n, 1.0 / norm3(n))
}

fn volume(m: &HullMesh) -> f64 {
    // Divergence theorem: V = Σ a·(b×c)/6 over outward-wound triangles.
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            dot3(a, cross3(b, c)) / 6.0
        })
        .sum()
}

/// Structural checks of a polyhedron mesh against the points it was built from.
fn check_polyhedron(m: &HullMesh, pts: &[V3]) {
    assert_eq!(m.shape, HullShape::Polyhedron);
    let diag = {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        norm3(sub3(hi, lo))
    };
    // Vertices are input points.
    for v in &m.vertices {
        assert!(pts.contains(v));
    }
    // Closed and consistently oriented: each directed edge once, with its reverse once.
    let mut directed: HashMap<(u32, u32), [u32; 3]> = HashMap::new();
    for t in &m.triangles {
        for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            assert!(directed.insert(e, *t).is_none(), "edge {e:?} twice");
        }
    }
    for &(a, b) in directed.keys() {
        assert!(directed.contains_key(&(b, a)), "open edge {a}-{b}");
    }
    // Sphere topology.
    let v = m.vertices.len() as i64;
    let f = m.triangles.len() as i64;
    assert_eq!(v - (3 * f) / 2 + f, 2);
    // Listed edges are exactly the creases: a triangle edge is unlisted only between
    // coplanar triangles, listed only between non-coplanar ones. Coplanarity of the quad
    // formed by the two triangles is the distance of its fourth vertex from the plane of the
    // fattest three (a skinny triangle's plane would amplify tolerance-level deviations).
    let mut triangle_edges: Vec<[u32; 2]> = Vec::new();
    for (&(a, b), &t1) in &directed {
        if a > b {
            continue;
        }
        triangle_edges.push([a, b]);
        let t2 = directed[&(b, a)];
        let far = |t: [u32; 3]| t.into_iter().find(|&i| i != a && i != b).unwrap();
        let quad = [a, b, far(t1), far(t2)].map(|i| m.vertices[i as usize]);
        let off = (0..4)
            .map(|skip| {
                let [p, q, r]: [V3; 3] = (0..4)
                    .filter(|&i| i != skip)
                    .map(|i| quad[i])
                    .collect::<Vec<_>>()
                    .try_into()
                    .unwrap();
                let n = cross3(sub3(q, p), sub3(r, p));
                (norm3(n), dot3(n, sub3(quad[skip], p)).abs() / norm3(n))
            })
            .max_by(|x, y| x.0.total_cmp(&y.0))
            .unwrap()
            .1;
        if m.edges.binary_search(&[a, b]).is_ok() {
            assert!(off > 1e-12 * diag, "flat edge {a}-{b} listed ({off})");
        } else {
            assert!(
                off <= 4.0 * MESH_REL_TOL * diag,
                "crease {a}-{b} not listed ({off})"
            );
        }
    }
    // Edges are sorted, unique and all of them triangle edges.
    assert!(m.edges.windows(2).all(|w| w[0] < w[1]));
    assert!(m.edges.iter().all(|e| triangle_edges.contains(e)));
    // Facets = triangles joined across unlisted edges. Every input point is inside or on
    // every facet's plane (area-weighted normal through the facet's centroid), and every
    // triangle of a facet faces the same way.
    let nt = m.triangles.len();
    let mut facet: Vec<usize> = (0..nt).collect();
    fn root(f: &mut [usize], mut i: usize) -> usize {
        while f[i] != i {
            f[i] = f[f[i]];
            i = f[i];
        }
        i
    }
    let tri_index: HashMap<[u32; 3], usize> = m
        .triangles
        .iter()
        .enumerate()
        .map(|(i, &t)| (t, i))
        .collect();
    for (&(a, b), t1) in &directed {
        if a < b && m.edges.binary_search(&[a, b]).is_err() {
            let (i, j) = (tri_index[t1], tri_index[&directed[&(b, a)]]);
            let (ri, rj) = (root(&mut facet, i), root(&mut facet, j));
            facet[ri] = rj;
        }
    }
    let mut facets: HashMap<usize, Vec<usize>> = HashMap::new();
    for i in 0..nt {
        let r = root(&mut facet, i);
        facets.entry(r).or_default().push(i);
    }
    for tris in facets.values() {
        let mut sum = [0.0; 3];
        let mut centroid = [0.0; 3];
        for &t in tris {
            let [a, b, c] = m.triangles[t].map(|i| m.vertices[i as usize]);
            let x = cross3(sub3(b, a), sub3(c, a));
            for k in 0..3 {
                sum[k] += x[k];
                centroid[k] += (a[k] + b[k] + c[k]) / (3.0 * tris.len() as f64);
            }
        }
        let n = scale3(sum, 1.0 / norm3(sum));
        for &p in pts {
            let d = dot3(n, sub3(p, centroid));
            assert!(d <= 3.0 * MESH_REL_TOL * diag, "point {p:?} outside by {d}");
        }
        for &t in tris {
            assert!(
                dot3(tri_normal(m, m.triangles[t]), n) > 0.0,
                "flipped triangle"
            );
        }
    }
    // Every face of the mesh (facet) is bounded by listed edges only.
    assert_eq!(v - m.edges.len() as i64 + facets.len() as i64, 2);
    // Every corner is a true corner: at least three edges meet there.
    for i in 0..m.vertices.len() as u32 {
        assert!(m.edges.iter().filter(|e| e.contains(&i)).count() >= 3);
    }
    assert!(volume(m) > 0.0);
}

#[test]
fn cube_mesh() {
    // A cube's 8 corners plus interior, face-centre and edge-midpoint points give a
    // polyhedron with 8 vertices, 12 outward triangles, 12 edges and volume 8.
    let mut pts: Vec<V3> = Vec::new();
    for i in 0..8 {
        pts.push([
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        ]);
    }
    pts.extend([
        [0.0, 0.0, 0.0],
        [0.3, -0.2, 0.5],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
    ]);
    pts.extend([[-1.0, 0.5, 0.0], [0.9, 0.9, -0.9], [1.0, 1.0, 1.0]]);
    pts.rotate_left(5);
    let m = hull_mesh_3d(&pts);
    check_polyhedron(&m, &pts);
    assert_eq!(m.vertices.len(), 8);
    assert_eq!(m.triangles.len(), 12);
    assert_eq!(m.edges.len(), 12);
    assert!((volume(&m) - 8.0).abs() < 1e-12);
    for t in &m.triangles {
        let c = t
            .map(|i| m.vertices[i as usize])
            .iter()
            .fold([0.0; 3], |s, v| [s[0] + v[0], s[1] + v[1], s[2] + v[2]]);
        assert!(dot3(tri_normal(&m, *t), c) > 0.0, "inward triangle");
    }
    for e in &m.edges {
        let d = norm3(sub3(m.vertices[e[0] as usize], m.vertices[e[1] as usize]));
        assert!((d - 2.0).abs() < 1e-12, "diagonal listed as an edge");
    }
    // Rotated (facets coplanar only up to rounding), the answer is the same.
    let (ca, sa, cb, sb) = (0.6f64.cos(), 0.6f64.sin(), 1.1f64.cos(), 1.1f64.sin());
    let rotated: Vec<V3> = pts
        .iter()
        .map(|p| {
            let (x, y) = (ca * p[0] - sa * p[1], sa * p[0] + ca * p[1]);
            [x, cb * y - sb * p[2], sb * y + cb * p[2]]
        })
        .collect();
    let m3 = hull_mesh_3d(&rotated);
    check_polyhedron(&m3, &rotated);
    assert_eq!(
        (m3.vertices.len(), m3.triangles.len(), m3.edges.len()),
        (8, 12, 12)
    );
    assert!((volume(&m3) - 8.0).abs() < 1e-12);
    // Translated and scaled far from the origin, the answer is the same.
    let moved: Vec<V3> = pts
        .iter()
        .map(|p| [p[0] * 1e-3 + 1e4, p[1] * 1e-3, p[2] * 1e-3 - 7.0])
        .collect();
    let m2 = hull_mesh_3d(&moved);
    check_polyhedron(&m2, &moved);
    assert_eq!(
        (m2.vertices.len(), m2.triangles.len(), m2.edges.len()),
        (8, 12, 12)
    );
}

#[test]
fn sphere_cloud_mesh() {
    // 200 points on a sphere are all corners: a closed triangulated sphere with 2V − 4
    // triangles and 3V − 6 edges (no coplanar facets), enclosing nearly the ball's volume.
    let pts: Vec<V3> = (0..200)
        .map(|i| {
            // Fibonacci sphere: deterministic, well spread.
            let z = 1.0 - (2.0 * i as f64 + 1.0) / 200.0;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399_963_229_728_653;
            [r * phi.cos(), r * phi.sin(), z]
        })
        .collect();
    let m = hull_mesh_3d(&pts);
    check_polyhedron(&m, &pts);
    assert_eq!(m.vertices.len(), 200);
    assert_eq!((m.triangles.len(), m.edges.len()), (396, 594));
    let ball = 4.0 / 3.0 * std::f64::consts::PI;
    assert!(volume(&m) < ball && volume(&m) > 0.97 * ball);
}

#[test]
fn tetrahedron_mesh() {
    // Four points in general position: 4 triangles, 6 edges, volume 1/6.
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let m = hull_mesh_3d(&pts);
    check_polyhedron(&m, &pts);
    assert_eq!(
        (m.vertices.len(), m.triangles.len(), m.edges.len()),
        (4, 4, 6)
    );
    assert!((volume(&m) - 1.0 / 6.0).abs() < 1e-15);
}

#[test]
fn degenerate_meshes() {
    // Coplanar → Polygon (corners, fan, boundary); collinear → Segment (extremes, one edge);
    // all equal → Point; nothing finite → Empty.
    let plane = |s: f64, t: f64| [1.0 + s + t, 2.0 - s + 2.0 * t, 3.0 + 0.5 * s - t];
    let pts = [
        plane(0.0, 0.0),
        plane(1.0, 0.0),
        plane(0.3, 0.3),
        plane(1.0, 1.0),
        plane(0.0, 1.0),
        plane(0.5, 0.0),
    ];
    let m = hull_mesh_3d(&pts);
    assert_eq!(m.shape, HullShape::Polygon);
    assert_eq!(
        (m.vertices.len(), m.triangles.len(), m.edges.len()),
        (4, 2, 4)
    );
    let area: f64 = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            0.5 * norm3(cross3(sub3(b, a), sub3(c, a)))
        })
        .sum();
    let unit = norm3(cross3(
        sub3(plane(1.0, 0.0), plane(0.0, 0.0)),
        sub3(plane(0.0, 1.0), plane(0.0, 0.0)),
    ));
    assert!((area - unit).abs() < 1e-12);
    // All fan triangles face the same way.
    let n0 = tri_normal(&m, m.triangles[0]);
    assert!(
        m.triangles
            .iter()
            .all(|&t| dot3(tri_normal(&m, t), n0) > 0.999)
    );

    let line = |t: f64| [1.0 + t, -2.0 * t, 0.5 + 3.0 * t];
    let m = hull_mesh_3d(&[line(0.2), line(-1.0), line(0.7), line(3.0), line(0.0)]);
    assert_eq!(m.shape, HullShape::Segment);
    assert_eq!(m.vertices, vec![line(-1.0), line(3.0)]);
    assert_eq!(m.edges, vec![[0, 1]]);
    assert!(m.triangles.is_empty());

    let m = hull_mesh_3d(&[[1.5, 2.0, -3.0]; 5]);
    assert_eq!(m.shape, HullShape::Point);
    assert_eq!(m.vertices, vec![[1.5, 2.0, -3.0]]);
    assert!(m.edges.is_empty() && m.triangles.is_empty());

    assert_eq!(hull_mesh_3d(&[]).shape, HullShape::Empty);
    assert_eq!(
        hull_mesh_3d(&[[f64::NAN, 0.0, 0.0]]).shape,
        HullShape::Empty
    );
    let m = hull_mesh_3d(&[
        [f64::NAN, 0.0, 0.0],
        [1.0, 1.0, 1.0],
        [1.0, 1.0, f64::INFINITY],
    ]);
    assert_eq!(m.shape, HullShape::Point);
    // Two points, and a triangle.
    assert_eq!(
        hull_mesh_3d(&[[0.0; 3], [1.0, 0.0, 0.0]]).shape,
        HullShape::Segment
    );
    let m = hull_mesh_3d(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    assert_eq!(
        (m.shape, m.triangles.len(), m.edges.len()),
        (HullShape::Polygon, 1, 3)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_clouds_are_inside_their_mesh(
        grid in any::<bool>(),
        flat in 0i32..4,
        raw in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 1..40),
    ) {
        // For random clouds (continuous, squashed to thickness 1e-3…1e-9 — around the
        // polygon threshold —, or on a 3×3×3 grid full of coplanar and collinear points)
        // every point is inside or on the hull, and a polyhedron mesh is a closed,
        // outward-oriented sphere whose edges are exactly the creases; degenerate shapes
        // contain every point in their line or plane.
        let squash = [1.0, 1e-3, 2e-6, 1e-9][flat as usize];
        let pts: Vec<V3> = raw
            .iter()
            .map(|&(x, y, z)| {
                if grid {
                    [x.round(), y.round(), z.round()]
                } else {
                    [x, y + 0.3 * z * squash, z * squash]
                }
            })
            .collect();
        let m = hull_mesh_3d(&pts);
        let diag = {
            let lo = [0, 1, 2].map(|k| pts.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min));
            let hi = [0, 1, 2].map(|k| pts.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max));
            norm3(sub3(hi, lo))
        };
        let flat_tol = 4.0 * MESH_FLAT_TOL * diag;
        match m.shape {
            HullShape::Polyhedron => check_polyhedron(&m, &pts),
            HullShape::Polygon => {
                // Within the flatness tolerance of its plane (area-weighted normal: single
                // fan triangles may be skinny), and inside every boundary edge.
                let sum = m.triangles.iter().fold([0.0; 3], |acc, t| {
                    let [a, b, c] = t.map(|i| m.vertices[i as usize]);
                    let x = cross3(sub3(b, a), sub3(c, a));
                    [acc[0] + x[0], acc[1] + x[1], acc[2] + x[2]]
                });
                let n = scale3(sum, 1.0 / norm3(sum));
                let k = m.vertices.len();
                for &p in &pts {
                    prop_assert!(dot3(n, sub3(p, m.vertices[0])).abs() <= flat_tol);
                    for i in 0..k {
                        let (a, b) = (m.vertices[i], m.vertices[(i + 1) % k]);
                        let e = sub3(b, a);
                        prop_assert!(dot3(cross3(e, sub3(p, a)), n) >= -flat_tol * norm3(e));
                    }
                }
                prop_assert!(m.triangles.iter().all(|&t| dot3(tri_normal(&m, t), n) > 0.0));
                prop_assert_eq!(m.edges.len(), k);
                prop_assert_eq!(m.triangles.len(), k - 2);
            }
            HullShape::Segment => {
                let (a, b) = (m.vertices[0], m.vertices[1]);
                let u = sub3(b, a);
                let ul = norm3(u);
                for &p in &pts {
                    let t = dot3(u, sub3(p, a)) / (ul * ul);
                    prop_assert!(norm3(cross3(u, sub3(p, a))) <= flat_tol * ul);
                    prop_assert!((-1e-6..=1.0 + 1e-6).contains(&t));
                }
            }
            HullShape::Point => prop_assert!(pts.iter().all(|&p| p == m.vertices[0])),
            HullShape::Empty => prop_assert!(false, "non-empty input"),
        }
    }
}
