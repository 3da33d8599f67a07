//! Tests of the hull geometry: distances against brute force, degenerate hulls, meshes.

use super::mesh::*;
use super::*;
use proptest::prelude::*;
use std::collections::HashMap;

// ---- helpers -----------------------------------------------------------------------------

/// Largest |v_l − q| (≥ 1e-300), the scale the tolerances refer to.
fn scale_of(points: &[f64], dim: usize, q: &[f64]) -> f64 {
    points
        .chunks_exact(dim)
        .map(|v| {
            v.iter()
                .zip(q)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        })
        .fold(1e-300, f64::max)
}

fn max_norm(points: &[f64], dim: usize) -> f64 {
    points
        .chunks_exact(dim)
        .map(|v| v.iter().map(|a| a * a).sum::<f64>().sqrt())
        .fold(1e-300, f64::max)
}

/// Independent reference: for every subset of ≤ dim+1 points, project onto its affine hull
/// via the normal equations and keep the projections with non-negative barycentric weights.
fn brute_distance(points: &[f64], dim: usize, q: &[f64]) -> f64 {
    let n = points.len() / dim;
    let pt = |l: usize| &points[l * dim..(l + 1) * dim];
    let mut best = f64::INFINITY;
    for mask in 1u32..(1u32 << n) {
        let idx: Vec<usize> = (0..n).filter(|i| (mask >> i) & 1 == 1).collect();
        let k = idx.len();
        if k > dim + 1 {
            continue;
        }
        let v0 = pt(idx[0]);
        let m = k - 1;
        let cols: Vec<Vec<f64>> = idx[1..]
            .iter()
            .map(|&l| pt(l).iter().zip(v0).map(|(a, b)| a - b).collect())
            .collect();
        let rhs0: Vec<f64> = q.iter().zip(v0).map(|(a, b)| a - b).collect();
        // Augmented normal equations [G | Dᵀ(q − v0)].
        let mut a = vec![vec![0.0; m + 1]; m];
        let mut trace = 0.0;
        for r in 0..m {
            for c in 0..m {
                a[r][c] = dot(&cols[r], &cols[c]);
            }
            a[r][m] = dot(&cols[r], &rhs0);
            trace += a[r][r];
        }
        let mut singular = false;
        for c in 0..m {
            let p = (c..m)
                .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
                .unwrap();
            if a[p][c].abs() <= 1e-12 * trace {
                singular = true;
                break;
            }
            a.swap(c, p);
            let pivot_row = a[c].clone();
            for (r, row) in a.iter_mut().enumerate() {
                if r != c {
                    let f = row[c] / pivot_row[c];
                    for (x, &pv) in row[c..].iter_mut().zip(&pivot_row[c..]) {
                        *x -= f * pv;
                    }
                }
            }
        }
        if singular {
            continue;
        }
        let beta: Vec<f64> = (0..m).map(|r| a[r][m] / a[r][r]).collect();
        let a0 = 1.0 - beta.iter().sum::<f64>();
        if a0 < -1e-12 || beta.iter().any(|&b| b < -1e-12) {
            continue;
        }
        let mut p = v0.to_vec();
        for (col, &b) in cols.iter().zip(&beta) {
            axpy(b, col, &mut p);
        }
        let d = p
            .iter()
            .zip(q)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        best = best.min(d);
    }
    best
}

/// Random point sets, generic or deliberately degenerate, with random convex weights.
#[derive(Debug, Clone)]
struct Case {
    dim: usize,
    points: Vec<f64>,
    weights: Vec<f64>,
    query: Vec<f64>,
}

/// kind 0: generic; 1: affine rank ≤ 2 (coincident/collinear/coplanar); 2: duplicates;
/// 3: four points in R^6; 4: thin (a segment thickened by 1e-7 in every direction).
/// Coordinates are scaled by 10^e to exercise relative tolerances.
fn case(max_n: usize) -> impl Strategy<Value = Case> {
    (
        1usize..=6,
        1usize..=max_n,
        0u8..5,
        prop::collection::vec(-10.0f64..10.0, max_n * 6),
        prop::collection::vec(-1.0f64..1.0, 3 * 6 + max_n * 3),
        prop::collection::vec(0usize..max_n, max_n),
        prop::collection::vec(0.0f64..1.0, max_n),
        prop::collection::vec(-20.0f64..20.0, 6),
        -6i32..=6,
    )
        .prop_map(|(dim, n, kind, raw, lr, dup, wraw, qraw, e)| {
            let (dim, n) = if kind == 3 { (6, 4) } else { (dim, n) };
            let factor = 10f64.powi(e);
            let mut points = Vec::with_capacity(n * dim);
            match kind {
                1 => {
                    let rank = (n % 3).min(dim - 1);
                    for l in 0..n {
                        for i in 0..dim {
                            let mut v = raw[i];
                            for r in 0..rank {
                                v += 10.0 * lr[18 + l * 3 + r] * lr[r * 6 + i];
                            }
                            points.push(v);
                        }
                    }
                }
                4 => {
                    for l in 0..n {
                        for i in 0..dim {
                            let along = 10.0 * lr[18 + l * 3] * lr[i];
                            points.push(raw[i] + along + 1e-7 * raw[l * 6 + i]);
                        }
                    }
                }
                2 => {
                    for &d in &dup[..n] {
                        let src = d % (n / 2 + 1);
                        points.extend_from_slice(&raw[src * 6..src * 6 + dim]);
                    }
                }
                _ => {
                    for l in 0..n {
                        points.extend_from_slice(&raw[l * 6..l * 6 + dim]);
                    }
                }
            }
            points.iter_mut().for_each(|v| *v *= factor);
            // Some weights zero so queries also land on faces of the hull.
            let mut weights: Vec<f64> = wraw[..n]
                .iter()
                .map(|&w| if w < 0.3 { 0.0 } else { w })
                .collect();
            if weights.iter().all(|&w| w == 0.0) {
                weights[0] = 1.0;
            }
            let total: f64 = weights.iter().sum();
            weights.iter_mut().for_each(|w| *w /= total);
            let query = qraw[..dim].iter().map(|v| v * factor).collect();
            Case {
                dim,
                points,
                weights,
                query,
            }
        })
}

fn combination(c: &Case) -> Vec<f64> {
    let mut x = vec![0.0; c.dim];
    for (v, &w) in c.points.chunks_exact(c.dim).zip(&c.weights) {
        axpy(w, v, &mut x);
    }
    x
}

/// Checks the KKT conditions and the consistency of a projection.
fn check_projection(points: &[f64], dim: usize, q: &[f64], p: &HullProjection) {
    let s = scale_of(points, dim, q);
    let n = points.len() / dim;
    assert_eq!(p.weights.len(), n);
    assert_eq!(p.closest.len(), dim);
    assert!(p.weights.iter().all(|&w| w >= 0.0), "{:?}", p.weights);
    let total: f64 = p.weights.iter().sum();
    assert!((total - 1.0).abs() <= 1e-12, "sum {total}");
    assert!(p.weights.iter().filter(|&&w| w > 0.0).count() <= dim + 1);
    let mut comb = vec![0.0; dim];
    for (v, &w) in points.chunks_exact(dim).zip(&p.weights) {
        axpy(w, v, &mut comb);
    }
    for (a, b) in comb.iter().zip(&p.closest) {
        assert!((a - b).abs() <= 1e-12 * s, "{comb:?} vs {:?}", p.closest);
    }
    let d: Vec<f64> = q.iter().zip(&p.closest).map(|(a, b)| a - b).collect();
    assert!((norm(&d) - p.distance).abs() <= 1e-12 * s);
    for v in points.chunks_exact(dim) {
        let vp: Vec<f64> = v.iter().zip(&p.closest).map(|(a, b)| a - b).collect();
        let kkt = dot(&vp, &d);
        assert!(kkt <= 1e-9 * s * s, "KKT violated: {kkt} (scale {s})");
    }
}

// ---- distance / projection ---------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn convex_combinations_have_zero_distance(c in case(10)) {
        // A convex combination of the points (generic, low-rank, duplicated, 4 in R^6, thin,
        // any scale) is on the hull: distance 0 to 1e-12 of the point scale.
        let x = combination(&c);
        let mut ws = HullWorkspace::new();
        let d = distance_to_hull(&c.points, c.dim, &x, &mut ws).unwrap();
        let s = max_norm(&c.points, c.dim);
        prop_assert!(d <= 1e-12 * s, "d = {d}, scale {s}, {c:?}");
        let p = project_onto_hull(&c.points, c.dim, &x, &mut ws).unwrap();
        prop_assert_eq!(p.distance, d);
    }

    #[test]
    fn matches_brute_force(c in case(7)) {
        // The distance equals the subset-enumeration reference to 1e-9 of the point scale,
        // for ≤ 7 points in dims 1..=6, generic or degenerate.
        let mut ws = HullWorkspace::new();
        let d = distance_to_hull(&c.points, c.dim, &c.query, &mut ws).unwrap();
        let reference = brute_distance(&c.points, c.dim, &c.query);
        let s = scale_of(&c.points, c.dim, &c.query);
        prop_assert!((d - reference).abs() <= 1e-9 * s, "{d} vs {reference}, {c:?}");
    }

    #[test]
    fn kkt_conditions_hold(c in case(20)) {
        // For the returned point p: (v_l − p)·(x − p) ≤ tol for every l, the weights are
        // ≥ 0, sum to 1, realise p, and |x − p| is the reported distance.
        let mut ws = HullWorkspace::new();
        let p = project_onto_hull(&c.points, c.dim, &c.query, &mut ws).unwrap();
        check_projection(&c.points, c.dim, &c.query, &p);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]

    #[test]
    fn kkt_for_large_sets(
        dim in 1usize..=8,
        n in 50usize..=300,
        raw in prop::collection::vec(-1.0f64..1.0, 300 * 8),
        q in prop::collection::vec(-3.0f64..3.0, 8),
    ) {
        // A few hundred points in up to 8 dimensions: the projection still satisfies KKT.
        let points = &raw[..n * dim];
        let mut ws = HullWorkspace::new();
        let p = project_onto_hull(points, dim, &q[..dim], &mut ws).unwrap();
        check_projection(points, dim, &q[..dim], &p);
    }
}

#[test]
fn known_distances() {
    // Hand-computed distances: square, segment in R^3, triangle from above, single point.
    let mut ws = HullWorkspace::new();
    let square = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    let d = |pts: &[f64], dim, q: &[f64], ws: &mut HullWorkspace| {
        distance_to_hull(pts, dim, q, ws).unwrap()
    };
    assert!((d(&square, 2, &[2.0, 0.5], &mut ws) - 1.0).abs() < 1e-15);
    assert!((d(&square, 2, &[2.0, 2.0], &mut ws) - 2f64.sqrt()).abs() < 1e-15);
    assert!(d(&square, 2, &[0.25, 0.5], &mut ws) < 1e-15);
    let seg = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0];
    assert!((d(&seg, 3, &[1.0, 3.0, 4.0], &mut ws) - 5.0).abs() < 1e-15);
    assert!((d(&seg, 3, &[-3.0, 4.0, 0.0], &mut ws) - 5.0).abs() < 1e-15);
    let tri = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let p = project_onto_hull(&tri, 3, &[0.2, 0.3, -7.0], &mut ws).unwrap();
    assert!((p.distance - 7.0).abs() < 1e-14);
    assert!((p.weights[0] - 0.5).abs() < 1e-14 && (p.weights[2] - 0.3).abs() < 1e-14);
    assert!((d(&[1.0, 2.0], 2, &[4.0, 6.0], &mut ws) - 5.0).abs() < 1e-15);
}

#[test]
fn extreme_magnitudes_scale_exactly() {
    // Coordinates near f64::MAX or deep in the subnormal range give the scaled answer
    // (power-of-two rescaling), not overflow, underflow or NaN.
    let mut ws = HullWorkspace::new();
    // 2^-1070 (subnormal) from its bits: powi may underflow on the way there.
    for f in [1e300, 1e-300, f64::from_bits(1 << 4)] {
        let square: Vec<f64> = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0]
            .iter()
            .map(|v| v * f)
            .collect();
        let d = distance_to_hull(&square, 2, &[3.0 * f, 0.5 * f], &mut ws).unwrap();
        assert!((d / f - 2.0).abs() < 1e-6, "{f}: {d}");
    }
    let far = [-1.5e308, 0.0, -1.0e308, 0.0];
    // A true distance beyond f64::MAX is reported as +inf.
    let d = distance_to_hull(&far, 2, &[1.5e308, 0.0], &mut ws).unwrap();
    assert_eq!(d, f64::INFINITY);
    let d = distance_to_hull(&far, 2, &[5e307, 0.0], &mut ws).unwrap();
    assert!((d / 1.5e308 - 1.0).abs() < 1e-15);
    let p = project_onto_hull(&far, 2, &[-1.2e308, 3e307], &mut ws).unwrap();
    assert!((p.distance - 3e307).abs() < 1e293);
    assert!(p.closest.iter().all(|v| v.is_finite()));
}

#[test]
fn invalid_input_gives_none() {
    // No points, dim 0, ragged lengths, wrong query length or non-finite values → None.
    let mut ws = HullWorkspace::new();
    assert!(distance_to_hull(&[], 2, &[0.0, 0.0], &mut ws).is_none());
    assert!(distance_to_hull(&[1.0], 0, &[], &mut ws).is_none());
    assert!(distance_to_hull(&[1.0, 2.0, 3.0], 2, &[0.0, 0.0], &mut ws).is_none());
    assert!(distance_to_hull(&[1.0, 2.0], 2, &[0.0], &mut ws).is_none());
    assert!(distance_to_hull(&[1.0, f64::NAN], 2, &[0.0, 0.0], &mut ws).is_none());
    assert!(distance_to_hull(&[1.0, 2.0], 2, &[f64::INFINITY, 0.0], &mut ws).is_none());
    assert!(project_onto_hull(&[1.0, 2.0], 2, &[0.0, f64::NAN], &mut ws).is_none());
    // The workspace is still usable afterwards.
    assert_eq!(
        distance_to_hull(&[1.0, 2.0], 2, &[1.0, 2.0], &mut ws),
        Some(0.0)
    );
}

#[test]
fn warm_workspace_does_not_allocate_and_is_reusable() {
    // After a query on the largest set, further queries (any smaller size or dimension) reuse
    // the same buffers, and results do not depend on what the workspace did before.
    let big: Vec<f64> = (0..200 * 6)
        .map(|i| ((i * 7919) % 1000) as f64 / 500.0 - 1.0)
        .collect();
    let mut ws = HullWorkspace::new();
    distance_to_hull(&big, 6, &[3.0, 0.0, 0.0, 0.0, 0.0, 0.0], &mut ws).unwrap();
    distance_to_hull(&big, 6, &[0.1, 0.0, 0.2, 0.0, 0.0, 0.0], &mut ws).unwrap();
    let fingerprint = |ws: &HullWorkspace| {
        [
            (ws.pts.as_ptr() as usize, ws.pts.capacity()),
            (ws.set.as_ptr() as usize, ws.set.capacity()),
            (ws.w.as_ptr() as usize, ws.w.capacity()),
            (ws.alpha.as_ptr() as usize, ws.alpha.capacity()),
            (ws.x.as_ptr() as usize, ws.x.capacity()),
            (ws.resid.as_ptr() as usize, ws.resid.capacity()),
            (ws.q.as_ptr() as usize, ws.q.capacity()),
            (ws.r.as_ptr() as usize, ws.r.capacity()),
            (ws.g.as_ptr() as usize, ws.g.capacity()),
            (ws.beta.as_ptr() as usize, ws.beta.capacity()),
            (ws.cols.as_ptr() as usize, ws.cols.capacity()),
        ]
    };
    let before = fingerprint(&ws);
    let leaders = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let d_warm = distance_to_hull(&leaders, 3, &[1.0, 1.0, 1.0], &mut ws).unwrap();
    for i in 0..50 {
        let q = [i as f64 * 0.1 - 2.0, 0.5, -0.25, 1.0, 0.0, 2.0];
        distance_to_hull(&big, 6, &q, &mut ws).unwrap();
        distance_to_hull(&big[..40 * 3], 3, &q[..3], &mut ws).unwrap();
    }
    assert_eq!(before, fingerprint(&ws));
    let d_fresh = distance_to_hull(&leaders, 3, &[1.0, 1.0, 1.0], &mut HullWorkspace::new());
    assert_eq!(Some(d_warm), d_fresh);
    assert!((d_warm - 2.0 / 3f64.sqrt()).abs() < 1e-15);
}

// ---- hull_2d -----------------------------------------------------------------------------

#[test]
fn hull_2d_square_with_interior_and_collinear_points() {
    // A square with interior points, edge midpoints and a duplicated corner gives exactly
    // its 4 corners, counter-clockwise from the lowest-left one.
    let pts = [
        [0.5, 0.5],
        [1.0, 1.0],
        [0.0, 0.5],
        [0.0, 0.0],
        [0.5, 0.0],
        [1.0, 0.0],
        [0.2, 0.7],
        [1.0, 0.5],
        [0.0, 1.0],
        [0.5, 1.0],
        [1.0, 1.0],
        [0.3, 1.0],
    ];
    assert_eq!(hull_2d(&pts), vec![3, 5, 1, 8]);
}

#[test]
fn hull_2d_degenerate_inputs() {
    // Empty → none; one point or all equal → one index; collinear → the two extremes;
    // non-finite points are ignored.
    assert!(hull_2d(&[]).is_empty());
    assert_eq!(hull_2d(&[[3.0, 4.0]]), vec![0]);
    assert_eq!(hull_2d(&[[3.0, 4.0], [3.0, 4.0], [3.0, 4.0]]), vec![0]);
    assert_eq!(hull_2d(&[[-0.0, 1.0], [0.0, 1.0]]), vec![0]);
    assert_eq!(hull_2d(&[[1.0, 1.0], [0.0, 0.0]]), vec![1, 0]);
    assert_eq!(
        hull_2d(&[
            [1.0, 1.0],
            [0.0, 0.0],
            [3.0, 3.0],
            [2.0, 2.0],
            [0.1, 0.1 + 1e-17]
        ]),
        vec![1, 2]
    );
    assert_eq!(hull_2d(&[[0.0, 2.0], [0.0, -1.0], [0.0, 0.5]]), vec![1, 0]);
    assert_eq!(
        hull_2d(&[
            [f64::NAN, 0.0],
            [0.0, 0.0],
            [f64::INFINITY, 1.0],
            [1.0, 0.0],
            [0.0, 1.0]
        ]),
        vec![1, 3, 4]
    );
    assert!(hull_2d(&[[f64::NAN, 0.0]]).is_empty());
    // Huge coordinates neither overflow nor lose the shape.
    assert_eq!(
        hull_2d(&[
            [-1e308, -1e308],
            [1e308, -1e308],
            [0.0, 0.0],
            [1e308, 1e308],
            [-1e308, 1e308]
        ]),
        vec![0, 1, 3, 4]
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn hull_2d_is_convex_ccw_and_contains_all(
        grid in any::<bool>(),
        raw in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 1..40),
    ) {
        // The outline is strictly convex and counter-clockwise, has no repeated index, and
        // every input point is inside or on it (also on a coarse grid full of collinearities).
        let pts: Vec<[f64; 2]> = raw
            .iter()
            .map(|&(x, y)| if grid { [(x / 4.0).round(), (y / 4.0).round()] } else { [x, y] })
            .collect();
        let h = hull_2d(&pts);
        let mut sorted = h.clone();
        sorted.sort_unstable();
        sorted.dedup();
        prop_assert_eq!(sorted.len(), h.len());
        prop_assert!(!h.is_empty());
        if h.len() >= 3 {
            for t in 0..h.len() {
                let (o, a, b) = (pts[h[t]], pts[h[(t + 1) % h.len()]], pts[h[(t + 2) % h.len()]]);
                prop_assert!(cross2(o, a, b) > 0.0);
            }
            for &p in &pts {
                for t in 0..h.len() {
                    let (o, a) = (pts[h[t]], pts[h[(t + 1) % h.len()]]);
                    prop_assert!(cross2(o, a, p) >= -1e-9);
                }
            }
        } else {
            // Degenerate: every point is on the segment (or equals the single point).
            let o = pts[h[0]];
            let a = pts[*h.last().unwrap()];
            for &p in &pts {
                prop_assert!(cross2(o, a, p).abs() <= 1e-9);
            }
        }
    }
}

// ---- hull_mesh_3d ------------------------------------------------------------------------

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
