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

mod mesh;

pub use mesh::{HullMesh, HullShape, hull_2d, hull_mesh_3d};

#[cfg(test)]
mod tests;
