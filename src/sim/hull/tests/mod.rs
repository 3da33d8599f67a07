//! Tests of the hull geometry: distances against brute force, degenerate hulls, meshes.

use super::mesh::*;
use super::*;
use proptest::prelude::*;
use std::collections::HashMap;

mod mesh;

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
