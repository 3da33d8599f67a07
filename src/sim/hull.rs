//! Convex-hull geometry: exact point-to-hull distances for the containment metrics, and hull
//! outlines and meshes for figures and the 3-D view.
//!
//! * [`project_onto_hull`] and [`distance_to_hull`] find the point of conv{v_l} nearest to a
//!   query x with Wolfe's minimum-norm-point algorithm (P. Wolfe, "Finding the nearest point in
//!   a polytope", Math. Programming 11, 1976) applied to the shifted points v_l − x. It is a
//!   finite active-set method: it keeps an affinely independent "corral" S with positive convex
//!   weights whose point is the minimum-norm point of aff(S); a major cycle adds the point that
//!   most violates optimality, and minor cycles walk towards the minimum-norm point of the
//!   enlarged affine hull, dropping points whose weight would turn negative. The affine
//!   subproblem is solved with a QR factorisation of the difference vectors (Gram–Schmidt with
//!   re-orthogonalisation) that is extended, not recomputed, when a point is added, so no normal
//!   equations with squared condition numbers are formed. Degenerate hulls (fewer than d+1
//!   points, coplanar, collinear, duplicated) need no special case: S never grows past the
//!   affine dimension of the hull, and a point on the hull ends with a zero-norm corral point.
//!   All tolerances are relative to M = max_l |v_l − x|; inputs are rescaled by a power of two
//!   (exact) so huge or tiny coordinates neither overflow nor underflow.
//! * [`hull_2d`] is Andrew's monotone chain.
//! * [`hull_mesh_3d`] classifies the cloud as point, segment, polygon or polyhedron with
//!   tolerances relative to its extent. For a polyhedron, points within tolerance of the hull of
//!   the others are first discarded with the distance routine above. The rest are snapped to a
//!   fine integer grid (moving them by ~1e-12 of the extent) where the orientation predicate is
//!   exact in i128, so an incremental hull always yields a closed, consistently oriented
//!   triangulation. Adjacent triangles within tolerance of a common plane are then merged by
//!   region growing into facets, each re-triangulated as a fan of its corners, which gives the
//!   true edges; because every triangle belongs to exactly one facet, near-coplanar facets can
//!   never overlap.

/// Stop when the supporting hyperplane through the current point leaves every point within
/// `GAP_TOL · M` beyond it; the reported distance then exceeds the true one by at most that.
const GAP_TOL: f64 = 1e-13;
/// A difference vector whose component orthogonal to the corral's span is below `RANK_TOL · M`
/// is treated as affinely dependent. Must stay below `GAP_TOL`: a point that passes the gap test
/// is at least `GAP_TOL · M` away from aff(S), so it is never mistaken for a dependent one.
const RANK_TOL: f64 = 1e-14;
/// A corral point shorter than `ZERO_TOL · M` is rounding noise: the query is on the hull.
const ZERO_TOL: f64 = 1e-15;
/// Collinearity tolerance of [`hull_2d`], relative to the extent of its input.
const HULL2D_REL_TOL: f64 = 1e-12;
/// [`hull_mesh_3d`]: points this close (relative to the bounding-box diagonal) coincide, lie on
/// a facet plane or on a polygon edge.
const MESH_REL_TOL: f64 = 1e-8;
/// [`hull_mesh_3d`]: a cloud thinner than this (relative to the diagonal) is a polygon, one
/// narrower is a segment. Set above `MESH_REL_TOL` because a solid that thin has side facets of
/// height h ≈ thickness whose float planes carry rounding ≈ u·L/h, which the facet merging
/// must not confuse with geometry; drawn, such a solid is flat anyway.
const MESH_FLAT_TOL: f64 = 1e-6;
/// [`hull_mesh_3d`]: the combinatorial hull is computed on the points snapped to a grid of
/// 2^-GRID_BITS of their largest coordinate, where orientation tests are exact in i128.
const GRID_BITS: u32 = 38;

/// Reusable scratch space so repeated queries do not allocate.
///
/// Buffers only ever grow, so once a workspace has served the largest point set (and
/// dimension) it will see, [`distance_to_hull`] performs no allocation.
#[derive(Debug, Clone, Default)]
pub struct HullWorkspace {
    /// Shifted, rescaled points v_l − x, `n · dim`.
    pts: Vec<f64>,
    /// Corral: indices into the point set.
    set: Vec<usize>,
    /// Convex weights of the corral points.
    w: Vec<f64>,
    /// Affine coefficients of the minimum-norm point of aff(corral).
    alpha: Vec<f64>,
    /// Final corral point Σ w_i p_i (formed once, after the iteration).
    x: Vec<f64>,
    /// |x|² of the final corral point.
    xx: f64,
    /// Base point minus its projection onto span(Q): the affine minimum-norm point.
    resid: Vec<f64>,
    /// Orthonormal columns of the QR factorisation of p_{set[i]} − p_{set[0]}, `cmax · dim`.
    q: Vec<f64>,
    /// Upper-triangular R, row-major with stride `cmax`.
    r: Vec<f64>,
    /// Qᵀ · base point, column by column.
    g: Vec<f64>,
    /// Back-substitution result.
    beta: Vec<f64>,
    /// Corral position of each Q column (dependent points get none).
    cols: Vec<usize>,
    /// Number of leading corral entries already in the factorisation; 0 = start afresh.
    factored: usize,
    /// Column capacity of `q` and stride of `r`.
    cmax: usize,
}

impl HullWorkspace {
    /// An empty workspace; buffers are sized by the first query.
    pub fn new() -> Self {
        Self::default()
    }
}

/// Nearest point of a convex hull to a query, with the convex weights that realise it.
#[derive(Debug, Clone, PartialEq)]
pub struct HullProjection {
    /// Euclidean distance from the query to the hull (0 when the query is inside or on it).
    pub distance: f64,
    /// The closest point of the hull, Σ_l weights[l] · v_l.
    pub closest: Vec<f64>,
    /// Convex weights, one per input point: all ≥ 0, summing to 1, nonzero on at most
    /// (affine dimension of the hull + 1) points.
    pub weights: Vec<f64>,
}

/// Projects `query` onto the convex hull of `points` (flat, point l at `points[l*dim..(l+1)*dim]`).
///
/// Returns `None` when `dim == 0`, there are no points, `points.len()` is not a multiple of
/// `dim`, `query.len() != dim`, or any coordinate is not finite. The distance may be `+inf` only
/// if the true distance exceeds `f64::MAX`.
pub fn project_onto_hull(
    points: &[f64],
    dim: usize,
    query: &[f64],
    ws: &mut HullWorkspace,
) -> Option<HullProjection> {
    let scale = ws.solve(points, dim, query)?;
    let n = points.len() / dim;
    let total: f64 = ws.w.iter().sum();
    let mut weights = vec![0.0; n];
    let mut closest = vec![0.0; dim];
    for (&l, &wl) in ws.set.iter().zip(&ws.w) {
        let wl = wl / total;
        if let (Some(slot), Some(v)) = (weights.get_mut(l), points.get(l * dim..(l + 1) * dim)) {
            *slot = wl;
            axpy(wl, v, &mut closest);
        }
    }
    Some(HullProjection {
        distance: ws.xx.sqrt() / scale,
        closest,
        weights,
    })
}

/// Distance from `query` to the convex hull of `points`; same contract as [`project_onto_hull`],
/// without allocating once `ws` is warm.
pub fn distance_to_hull(
    points: &[f64],
    dim: usize,
    query: &[f64],
    ws: &mut HullWorkspace,
) -> Option<f64> {
    let scale = ws.solve(points, dim, query)?;
    Some(ws.xx.sqrt() / scale)
}

impl HullWorkspace {
    /// Validates and rescales the input, then runs Wolfe's algorithm. On success the corral
    /// (`set`, `w`) and its point `x` (in rescaled, shifted coordinates) hold the answer and the
    /// rescaling factor is returned.
    fn solve(&mut self, points: &[f64], dim: usize, query: &[f64]) -> Option<f64> {
        if dim == 0 || query.len() != dim || points.is_empty() || !points.len().is_multiple_of(dim)
        {
            return None;
        }
        let n = points.len() / dim;
        // v·0 is NaN exactly for non-finite v, so one branch-free pass checks and measures.
        let mut poison = 0.0f64;
        let mut big = 0.0f64;
        for &v in points.iter() {
            poison += v * 0.0;
            let a = v.abs();
            if a > big {
                big = a;
            }
        }
        for &v in query {
            poison += v * 0.0;
            let a = v.abs();
            if a > big {
                big = a;
            }
        }
        if poison.is_nan() {
            return None;
        }
        let s = pow2_scale(big);

        // Scaling before subtracting keeps v − x from overflowing near f64::MAX.
        self.pts.clear();
        self.pts.resize(points.len(), 0.0);
        let mut m2 = 0.0f64;
        let mut start = 0;
        let mut shortest = f64::INFINITY;
        for (l, (dst, src)) in self
            .pts
            .chunks_exact_mut(dim)
            .zip(points.chunks_exact(dim))
            .enumerate()
        {
            let mut nn = 0.0;
            for ((d, &a), &b) in dst.iter_mut().zip(src).zip(query) {
                let v = a * s - b * s;
                *d = v;
                nn += v * v;
            }
            if nn > m2 {
                m2 = nn;
            }
            if nn < shortest {
                shortest = nn;
                start = l;
            }
        }
        let big_m = m2.sqrt();

        // A corral has at most min(n, dim + 1) affinely independent points plus one being added.
        let kmax = n.min(dim + 1) + 1;
        self.cmax = (n - 1).min(dim);
        self.q.resize(self.cmax * dim, 0.0);
        self.r.resize(self.cmax * self.cmax, 0.0);
        self.set.clear();
        self.set.reserve(kmax);
        self.w.clear();
        self.w.reserve(kmax);
        self.alpha.reserve(kmax);
        self.beta.reserve(kmax);
        self.cols.reserve(kmax);
        self.g.reserve(kmax);
        self.set.push(start);
        self.w.push(1.0);
        self.factored = 0;
        self.x.clear();
        self.x.extend_from_slice(point(&self.pts, dim, start));
        self.resid.clear();
        self.resid.extend_from_slice(&self.x);
        if big_m > 0.0 {
            self.wolfe(n, dim, big_m);
            // Only the answer needs x; the iteration itself runs on w, α and y.
            self.recompute_x(dim);
        }
        self.xx = dot(&self.x, &self.x);
        Some(s)
    }

    /// Wolfe's major cycles, bounded so rounding cannot make them run forever.
    ///
    /// The gaps y·(y − p_j) that choose the entering point use y, the QR residual (the
    /// minimum-norm point of aff(S), re-orthogonalised against Q), not the summed x = Σ w_i p_i:
    /// both carry absolute rounding ≈ u·M, but y's is nearly orthogonal to aff(S), so corral
    /// members keep gaps ≈ u·|y|·M instead of ≈ u·M². That matters for thin hulls (thickness
    /// t ≪ M), whose true gaps near the optimum are only ≈ |y|·t: with x the method would stall
    /// at |x| ≈ u·M²/t.
    fn wolfe(&mut self, n: usize, dim: usize, big_m: f64) {
        let rank_tol = RANK_TOL * big_m;
        let zero2 = (ZERO_TOL * big_m) * (ZERO_TOL * big_m);
        let mut yy = dot(&self.resid, &self.resid);
        // Wolfe's method is finite and in practice needs O(dim) major cycles; the cap is only a
        // guard against rounding-induced cycling.
        let max_major = 100 + 20 * (n + dim);
        for _ in 0..max_major {
            if yy <= zero2 {
                break;
            }
            let mut j = 0;
            let mut yp = f64::INFINITY;
            for (l, p) in self.pts.chunks_exact(dim).enumerate() {
                let v = dot(&self.resid, p);
                if v < yp {
                    yp = v;
                    j = l;
                }
            }
            // Every point lies within GAP_TOL·M beyond the hyperplane through y normal to y, so
            // the true distance is at least |y| − GAP_TOL·M. A best point already in the corral
            // means the remaining gaps are rounding.
            if yy - yp <= GAP_TOL * yy.sqrt() * big_m || self.set.contains(&j) {
                break;
            }
            self.set.push(j);
            self.w.push(0.0);
            if !self.minor_cycles(dim, rank_tol) {
                break;
            }
            let new_yy = dot(&self.resid, &self.resid);
            // In exact arithmetic every major cycle strictly shortens y; no progress means the
            // rounding floor has been reached.
            let progressed = new_yy < yy;
            yy = new_yy;
            if !progressed {
                break;
            }
        }
    }

    /// Minor cycles after a point was appended with weight 0. Returns false on a numerical
    /// breakdown (the current corral is kept, still a valid hull point).
    fn minor_cycles(&mut self, dim: usize, rank_tol: f64) -> bool {
        // Each pass that does not accept drops at least one point, and a single point is always
        // accepted, so this bound is never reached.
        let bound = self.set.len() + 1;
        for _ in 0..bound {
            self.affine_min(dim, rank_tol);
            if self.alpha.iter().all(|&a| a > 0.0) {
                self.w.copy_from_slice(&self.alpha);
                return true;
            }
            // Largest step from w towards alpha that keeps all weights non-negative; NaN
            // coefficients count as blocking so they are dropped rather than propagated.
            let mut theta = f64::INFINITY;
            let mut blocking = None;
            for (i, (&wi, &ai)) in self.w.iter().zip(&self.alpha).enumerate() {
                if ai > 0.0 {
                    continue;
                }
                let den = wi - ai;
                let t = if den > 0.0 { wi / den } else { 0.0 };
                if t < theta {
                    theta = t;
                    blocking = Some(i);
                }
            }
            let Some(blocking) = blocking else {
                return false;
            };
            let theta = theta.clamp(0.0, 1.0);
            let mut heaviest = 0;
            let mut heaviest_w = f64::NEG_INFINITY;
            for (i, (wi, &ai)) in self.w.iter_mut().zip(&self.alpha).enumerate() {
                *wi = (1.0 - theta) * *wi + theta * ai;
                if *wi > heaviest_w {
                    heaviest_w = *wi;
                    heaviest = i;
                }
            }
            if let Some(wb) = self.w.get_mut(blocking) {
                *wb = 0.0;
            }
            let fallback = self.set.get(heaviest).copied().unwrap_or(0);
            let mut keep = 0;
            for i in 0..self.set.len() {
                if self.w[i] > 0.0 {
                    self.set[keep] = self.set[i];
                    self.w[keep] = self.w[i];
                    keep += 1;
                }
            }
            self.set.truncate(keep);
            self.w.truncate(keep);
            let total: f64 = self.w.iter().sum();
            if keep == 0 || !(total > 0.0 && total.is_finite()) {
                self.set.clear();
                self.set.push(fallback);
                self.w.clear();
                self.w.push(1.0);
            } else {
                self.w.iter_mut().for_each(|wi| *wi /= total);
            }
            // Removing points from the middle invalidates the factorisation.
            self.factored = 0;
        }
        false
    }

    /// x = Σ w_i p_{set[i]}, so the reported point is always exactly realised by the weights.
    fn recompute_x(&mut self, dim: usize) {
        self.x.iter_mut().for_each(|v| *v = 0.0);
        for (&l, &wl) in self.set.iter().zip(&self.w) {
            axpy(wl, point(&self.pts, dim, l), &mut self.x);
        }
    }

    /// Affine coefficients (summing to 1) of the minimum-norm point of aff(corral) into `alpha`;
    /// affinely dependent points get coefficient 0, which makes the minor cycle drop them.
    fn affine_min(&mut self, dim: usize, rank_tol: f64) {
        let k = self.set.len();
        if self.factored == 0 {
            self.cols.clear();
            self.g.clear();
            let base = self.set.first().copied().unwrap_or(0);
            self.resid.copy_from_slice(point(&self.pts, dim, base));
            self.factored = 1;
        }
        for pos in self.factored..k {
            self.append_column(pos, dim, rank_tol);
        }
        self.factored = k.max(1);
        // Second projection pass ("twice is enough"): leaves y orthogonal to Q relative to |y|
        // rather than to |base|, which the gap test relies on. The corrections are folded into
        // g so that β stays consistent with y.
        for (qc, gc) in self.q.chunks_exact(dim).zip(self.g.iter_mut()) {
            let h = dot(qc, &self.resid);
            *gc += h;
            axpy(-h, qc, &mut self.resid);
        }

        let m = self.cols.len();
        let cmax = self.cmax;
        self.beta.clear();
        self.beta.resize(m, 0.0);
        // R β = −Qᵀ base minimises |base + Σ β_c (p_c − base)|.
        for c in (0..m).rev() {
            let mut acc = -self.g[c];
            for c2 in c + 1..m {
                acc -= self.r[c * cmax + c2] * self.beta[c2];
            }
            self.beta[c] = acc / self.r[c * cmax + c];
        }
        self.alpha.clear();
        self.alpha.resize(k, 0.0);
        let mut sum = 0.0;
        for (&pos, &b) in self.cols.iter().zip(&self.beta) {
            self.alpha[pos] = b;
            sum += b;
        }
        if let Some(a0) = self.alpha.first_mut() {
            *a0 = 1.0 - sum;
        }
    }

    /// Extends the QR factorisation by the difference vector of corral position `pos`.
    fn append_column(&mut self, pos: usize, dim: usize, rank_tol: f64) {
        let m = self.cols.len();
        let cmax = self.cmax;
        // More than dim (or n − 1) independent columns is impossible; a further one is rounding.
        if m >= cmax {
            return;
        }
        let (Some(&base), Some(&idx)) = (self.set.first(), self.set.get(pos)) else {
            return;
        };
        let (done, rest) = self.q.split_at_mut(m * dim);
        let d = &mut rest[..dim];
        for ((di, &a), &b) in d
            .iter_mut()
            .zip(point(&self.pts, dim, idx))
            .zip(point(&self.pts, dim, base))
        {
            *di = a - b;
        }
        for c in 0..m {
            self.r[c * cmax + m] = 0.0;
        }
        // A second Gram–Schmidt pass when the first one cancelled heavily (Kahan–Parlett: "twice
        // is enough") keeps Q orthonormal to working precision even for nearly dependent columns.
        let before = norm(d);
        for pass in 0..2 {
            for (c, qc) in done.chunks_exact(dim).enumerate() {
                let h = dot(qc, d);
                self.r[c * cmax + m] += h;
                axpy(-h, qc, d);
            }
            if pass == 0 && norm(d) > 0.5 * before {
                break;
            }
        }
        let nr = norm(d);
        if nr.is_nan() || nr <= rank_tol {
            return;
        }
        d.iter_mut().for_each(|v| *v /= nr);
        self.r[m * cmax + m] = nr;
        self.cols.push(pos);
        let h = dot(d, &self.resid);
        self.g.push(h);
        axpy(-h, d, &mut self.resid);
    }
}

/// Point `l` of a flat point array (callers guarantee `l < len / dim`).
fn point(pts: &[f64], dim: usize, l: usize) -> &[f64] {
    &pts[l * dim..(l + 1) * dim]
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// y += a · x
fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// A power of two that brings `big` (a finite maximum magnitude) near 1 when it is far from it,
/// else 1. Multiplying by it is exact, so results are unchanged apart from avoided
/// overflow/underflow.
fn pow2_scale(big: f64) -> f64 {
    if big == 0.0 || !big.is_finite() {
        return 1.0;
    }
    let biased = ((big.to_bits() >> 52) & 0x7ff) as i32;
    let e = if biased == 0 { -1023 } else { biased - 1023 };
    if (-200..=200).contains(&e) {
        1.0
    } else {
        let k = (-e).clamp(-1022, 1023);
        f64::from_bits(((k + 1023) as u64) << 52)
    }
}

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

fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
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

type V3 = [f64; 3];

fn sub3(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross3(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm3(a: V3) -> f64 {
    dot3(a, a).sqrt()
}
fn scale3(a: V3, s: f64) -> V3 {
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
fn polyhedron(orig: &[V3], c: &[V3], eps: f64) -> Option<HullMesh> {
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

#[cfg(test)]
mod tests {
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
}
