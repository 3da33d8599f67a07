//! The communication graph of §2.1: follower Laplacian `L_F`, leader connectivity `B`,
//! `L_B = L_F + B`, the leader block `L_L`, Assumption 5, and Lemma 1's weights `W = −L_B⁻¹ L_L`.
//!
//! Edges are stored in compressed rows (one row per follower) so the controller walks only a
//! follower's own neighbours; dense matrices are built on request for checks and reports.

use nalgebra::{DMatrix, DVector};

/// Below this many followers Lemma 1's weights come from a dense Cholesky factorisation; above it
/// from conjugate gradients on the sparse `L_B` (a dense F×F matrix of 10,000 followers is 800 MB).
const DENSE_LIMIT: usize = 400;
/// Below this many followers a directed graph's weights come from a dense LU factorisation
/// (32 MB at the limit); above it from Gauss–Seidel sweeps on the sparse `L_B`.
const DENSE_LU_LIMIT: usize = 2000;

/// Weighted leader–follower graph in compressed-row form. Indices are 0-based within each group.
///
/// Row `i` lists what follower `i` hears: its in-neighbours. An undirected follower edge is the
/// two arcs i → j and j → i of equal weight; a directed one (`directed = true` in a scenario) just
/// one. Every arc remembers the scenario edge it came from, so a channel per edge can find it.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    num_leaders: usize,
    num_followers: usize,
    /// `follower_offsets[i]..follower_offsets[i+1]` indexes `follower_adj` for follower `i`.
    follower_offsets: Vec<usize>,
    /// `(j, a_ij)`: follower `j` transmits to follower `i` with weight `a_ij`, sorted by `j`.
    follower_adj: Vec<(usize, f64)>,
    /// The scenario edge of each entry of `follower_adj`.
    follower_arc_edge: Vec<usize>,
    leader_offsets: Vec<usize>,
    /// `(l, a_il)`: leader `l` transmits to the follower with weight `a_il`, sorted by `l`.
    leader_adj: Vec<(usize, f64)>,
    /// The scenario edge of each entry of `leader_adj`.
    leader_arc_edge: Vec<usize>,
    /// `b_ii = Σ_l a_il`.
    b: Vec<f64>,
    /// `p_ii = Σ_j a_ij` (follower in-degree).
    degree: Vec<f64>,
    /// Whether some follower arc has no reverse arc of the same weight (L_B is not symmetric).
    directed: bool,
    /// Follower arcs `(receiver, sender)` whose sender is more than [`NEAR`] followers from its
    /// receiver, in receiver order: the controller's rounds prefetch these senders' states and
    /// messages a few followers ahead. Empty below [`FAR_MIN_FOLLOWERS`] followers and without
    /// [`FAR_PREFETCH`].
    far: Vec<(u32, u32)>,
}

/// Followers closer than this to a receiver are in cache when it needs them (they were just
/// written, or will be read by the next few followers).
pub const NEAR: usize = 64;

/// Networks from this size prefetch their far arcs: below it a stage's data fits in L2 and the
/// walk would only cost instructions. Measured on 2 cores (`cargo bench --bench sim`, alternated):
/// 100,000 point masses 362 → 263 ns per follower-step on one thread (median of four), 100,000
/// AUVs 872 → 678; 5,000 and 10,000 AUVs (in L3) moved within the noise.
pub const FAR_MIN_FOLLOWERS: usize = 4_096;

/// Whether the rounds prefetch far senders at all: on x86-64 (`_mm_prefetch`). Elsewhere (the
/// browser's wasm) a prefetch is no instruction, so no far arcs are listed and large networks
/// take the rounds without the walk.
pub const FAR_PREFETCH: bool = cfg!(target_arch = "x86_64");

/// An undirected follower–follower edge `(i, j, a_ij)`, 0-based follower indices.
pub type FollowerEdge = (usize, usize, f64);
/// A leader → follower edge `(l, i, a_il)`, 0-based leader and follower indices.
pub type LeaderEdge = (usize, usize, f64);

/// One arc of the graph: `receiver` hears `sender` with `weight`; `edge` is the scenario edge's index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    /// Sender (a follower for follower arcs, a leader for leader arcs), 0-based in its group.
    pub sender: usize,
    /// Receiving follower, 0-based.
    pub receiver: usize,
    /// a_ij (or a_il) > 0; 0 while the edge is switched off.
    pub weight: f64,
    /// Index of the scenario edge this arc belongs to.
    pub edge: usize,
}

impl Topology {
    /// Build from undirected follower edges and leader edges that are already validated (indices
    /// in range, weights positive, no self loops or duplicates); out-of-range edges are skipped.
    /// Edge `k` of `follower_edges` is scenario edge `k`, then the leader edges follow.
    pub fn new(
        num_leaders: usize,
        num_followers: usize,
        follower_edges: &[FollowerEdge],
        leader_edges: &[LeaderEdge],
    ) -> Self {
        let nfe = follower_edges.len();
        let arcs: Vec<Arc> = follower_edges
            .iter()
            .enumerate()
            .flat_map(|(edge, &(i, j, weight))| {
                [
                    Arc {
                        sender: j,
                        receiver: i,
                        weight,
                        edge,
                    },
                    Arc {
                        sender: i,
                        receiver: j,
                        weight,
                        edge,
                    },
                ]
            })
            .collect();
        let leaders: Vec<Arc> = leader_edges
            .iter()
            .enumerate()
            .map(|(k, &(l, i, weight))| Arc {
                sender: l,
                receiver: i,
                weight,
                edge: nfe + k,
            })
            .collect();
        Self::from_arcs(num_leaders, num_followers, &arcs, &leaders)
    }

    /// Build from follower arcs and leader arcs (validated as for [`Self::new`]).
    pub fn from_arcs(
        num_leaders: usize,
        num_followers: usize,
        follower_arcs: &[Arc],
        leader_arcs: &[Arc],
    ) -> Self {
        let mut rows: Vec<Vec<(usize, f64, usize)>> = vec![Vec::new(); num_followers];
        for a in follower_arcs {
            if a.sender < num_followers && a.receiver < num_followers && a.sender != a.receiver {
                rows[a.receiver].push((a.sender, a.weight, a.edge));
            }
        }
        let mut lrows: Vec<Vec<(usize, f64, usize)>> = vec![Vec::new(); num_followers];
        for a in leader_arcs {
            if a.sender < num_leaders && a.receiver < num_followers {
                lrows[a.receiver].push((a.sender, a.weight, a.edge));
            }
        }
        let (follower_offsets, follower_adj, follower_arc_edge) = compress(rows);
        let (leader_offsets, leader_adj, leader_arc_edge) = compress(lrows);
        let mut t = Self {
            num_leaders,
            num_followers,
            follower_offsets,
            follower_adj,
            follower_arc_edge,
            leader_offsets,
            leader_adj,
            leader_arc_edge,
            b: Vec::new(),
            degree: Vec::new(),
            directed: false,
            far: Vec::new(),
        };
        // The far arcs depend on who hears whom, not on the weights: made once here, kept by
        // `with_edges_down`'s copies.
        t.far = t.distant_arcs();
        t.refresh();
        t
    }

    /// The arcs for [`Self::far_arcs`] (none below [`FAR_MIN_FOLLOWERS`] followers, or without
    /// [`FAR_PREFETCH`]).
    fn distant_arcs(&self) -> Vec<(u32, u32)> {
        let n = self.num_followers;
        if !FAR_PREFETCH || n < FAR_MIN_FOLLOWERS || u32::try_from(n).is_err() {
            return Vec::new();
        }
        (0..n)
            .flat_map(|i| {
                self.follower_neighbors(i)
                    .iter()
                    .filter(move |&&(j, _)| i.abs_diff(j) > NEAR)
                    .map(move |&(j, _)| (i as u32, j as u32))
            })
            .collect()
    }

    /// Recompute b, the degrees and directedness from the arcs.
    fn refresh(&mut self) {
        let row_sum = |off: &[usize], adj: &[(usize, f64)], i: usize| -> f64 {
            adj[off[i]..off[i + 1]].iter().map(|&(_, w)| w).sum()
        };
        let n = self.num_followers;
        self.b = (0..n)
            .map(|i| row_sum(&self.leader_offsets, &self.leader_adj, i))
            .collect();
        self.degree = (0..n)
            .map(|i| row_sum(&self.follower_offsets, &self.follower_adj, i))
            .collect();
        self.directed = (0..n).any(|i| {
            self.follower_neighbors(i).iter().any(|&(j, w)| {
                !self
                    .follower_neighbors(j)
                    .iter()
                    .any(|&(k, v)| k == i && v == w)
            })
        });
    }

    /// This graph with the arcs of the edges for which `down(edge)` holds switched off (weight 0,
    /// kept in place so that arc indices stay put).
    pub fn with_edges_down(&self, down: impl Fn(usize) -> bool) -> Self {
        let mut t = self.clone();
        for (a, e) in t.follower_adj.iter_mut().zip(&t.follower_arc_edge) {
            if down(*e) {
                a.1 = 0.0;
            }
        }
        for (a, e) in t.leader_adj.iter_mut().zip(&t.leader_arc_edge) {
            if down(*e) {
                a.1 = 0.0;
            }
        }
        t.refresh();
        t
    }

    /// Follower arcs `(receiver, sender)` whose sender is far from its receiver in memory, in
    /// receiver order (empty for networks small enough to stay in cache, and off x86-64: see
    /// [`FAR_PREFETCH`]).
    pub fn far_arcs(&self) -> &[(u32, u32)] {
        &self.far
    }

    /// Whether L_B is not symmetric: some follower hears another that does not hear it back
    /// with the same weight. Theorem 1 is proved for undirected follower graphs only.
    pub fn is_directed(&self) -> bool {
        self.directed
    }

    /// Follower arcs in row order (receiver, then sender): arc `k` is entry `k` of the rows.
    pub fn follower_arcs(&self) -> Vec<Arc> {
        Self::arcs(
            &self.follower_offsets,
            &self.follower_adj,
            &self.follower_arc_edge,
        )
    }

    /// Leader arcs in row order (receiver, then leader).
    pub fn leader_arcs(&self) -> Vec<Arc> {
        Self::arcs(
            &self.leader_offsets,
            &self.leader_adj,
            &self.leader_arc_edge,
        )
    }

    /// The arcs of compressed rows, row by row.
    fn arcs(offsets: &[usize], adj: &[(usize, f64)], edges: &[usize]) -> Vec<Arc> {
        offsets
            .windows(2)
            .enumerate()
            .flat_map(|(i, w)| {
                (w[0]..w[1]).map(move |k| Arc {
                    sender: adj[k].0,
                    receiver: i,
                    weight: adj[k].1,
                    edge: edges[k],
                })
            })
            .collect()
    }

    /// Index of follower `i`'s first follower arc (its row's arcs are consecutive).
    #[inline]
    pub fn follower_arc_start(&self, i: usize) -> usize {
        self.follower_offsets.get(i).copied().unwrap_or(0)
    }

    /// The scenario edge of follower arc `k` (`None` if out of range).
    pub fn follower_arc_edge(&self, k: usize) -> Option<usize> {
        self.follower_arc_edge.get(k).copied()
    }

    /// The scenario edge of leader arc `k` (`None` if out of range).
    pub fn leader_arc_edge(&self, k: usize) -> Option<usize> {
        self.leader_arc_edge.get(k).copied()
    }

    /// Index of follower `i`'s first leader arc.
    #[inline]
    pub fn leader_arc_start(&self, i: usize) -> usize {
        self.leader_offsets.get(i).copied().unwrap_or(0)
    }

    /// Number of leaders L.
    pub fn num_leaders(&self) -> usize {
        self.num_leaders
    }

    /// Number of followers F.
    pub fn num_followers(&self) -> usize {
        self.num_followers
    }

    /// Follower neighbours `(j, a_ij)` of follower `i`, sorted by `j` (empty if `i` is out of range).
    #[inline]
    pub fn follower_neighbors(&self, i: usize) -> &[(usize, f64)] {
        match (
            self.follower_offsets.get(i),
            self.follower_offsets.get(i + 1),
        ) {
            (Some(&a), Some(&b)) => &self.follower_adj[a..b],
            _ => &[],
        }
    }

    /// Leaders `(l, a_il)` that transmit to follower `i`, sorted by `l`.
    #[inline]
    pub fn leader_neighbors(&self, i: usize) -> &[(usize, f64)] {
        match (self.leader_offsets.get(i), self.leader_offsets.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.leader_adj[a..b],
            _ => &[],
        }
    }

    /// `b_ii = Σ_l a_il` for each follower.
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// Number of scenario edges in use: an undirected follower edge (two arcs) counts once.
    pub fn num_edges(&self) -> usize {
        let mut edges: Vec<usize> = self
            .follower_arc_edge
            .iter()
            .chain(&self.leader_arc_edge)
            .copied()
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges.len()
    }

    /// Follower Laplacian `L_F` (F×F).
    pub fn lf_dense(&self) -> DMatrix<f64> {
        let n = self.num_followers;
        let mut lf = DMatrix::zeros(n, n);
        for i in 0..n {
            lf[(i, i)] = self.degree[i];
            for &(j, w) in self.follower_neighbors(i) {
                lf[(i, j)] -= w;
            }
        }
        lf
    }

    /// `L_B = L_F + B` (F×F).
    pub fn lb_dense(&self) -> DMatrix<f64> {
        let mut lb = self.lf_dense();
        for i in 0..self.num_followers {
            lb[(i, i)] += self.b[i];
        }
        lb
    }

    /// `L_L` (F×L), entries `−a_il`.
    pub fn ll_dense(&self) -> DMatrix<f64> {
        let mut ll = DMatrix::zeros(self.num_followers, self.num_leaders);
        for i in 0..self.num_followers {
            for &(l, w) in self.leader_neighbors(i) {
                ll[(i, l)] -= w;
            }
        }
        ll
    }

    /// Full Laplacian of the directed graph 𝒢, `[[0, 0], [L_L, L_B]]` ((L+F)×(L+F)), leaders first.
    pub fn full_laplacian(&self) -> DMatrix<f64> {
        let (l, f) = (self.num_leaders, self.num_followers);
        let mut lap = DMatrix::zeros(l + f, l + f);
        lap.view_mut((l, 0), (f, l)).copy_from(&self.ll_dense());
        lap.view_mut((l, l), (f, f)).copy_from(&self.lb_dense());
        lap
    }

    /// Who hears each follower: `out[j]` lists the followers with an arc from `j` (weight > 0).
    fn out_neighbours(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); self.num_followers];
        for i in 0..self.num_followers {
            for &(j, w) in self.follower_neighbors(i) {
                if w > 0.0 {
                    out[j].push(i);
                }
            }
        }
        out
    }

    /// Followers with no directed path from any leader (Assumption 5 fails for them), sorted.
    /// Switched-off arcs (weight 0) carry nothing.
    pub fn unreachable_followers(&self) -> Vec<usize> {
        let n = self.num_followers;
        let out = self.out_neighbours();
        let mut reached = vec![false; n];
        let mut stack: Vec<usize> = (0..n).filter(|&i| self.b[i] > 0.0).collect();
        for &i in &stack {
            reached[i] = true;
        }
        while let Some(j) = stack.pop() {
            for &i in &out[j] {
                if !reached[i] {
                    reached[i] = true;
                    stack.push(i);
                }
            }
        }
        (0..n).filter(|&i| !reached[i]).collect()
    }

    /// Connected components of the follower graph 𝒢_F (arcs taken both ways: weakly connected
    /// for a directed graph), each sorted, ordered by smallest member.
    pub fn follower_components(&self) -> Vec<Vec<usize>> {
        let n = self.num_followers;
        let out = self.out_neighbours();
        let mut comp = vec![usize::MAX; n];
        let mut result = Vec::new();
        for start in 0..n {
            if comp[start] != usize::MAX {
                continue;
            }
            let id = result.len();
            let mut members = vec![start];
            comp[start] = id;
            let mut k = 0;
            while k < members.len() {
                let i = members[k];
                k += 1;
                let ins = self
                    .follower_neighbors(i)
                    .iter()
                    .filter(|&&(_, w)| w > 0.0)
                    .map(|&(j, _)| j);
                for j in ins.chain(out[i].iter().copied()) {
                    if comp[j] == usize::MAX {
                        comp[j] = id;
                        members.push(j);
                    }
                }
            }
            members.sort_unstable();
            result.push(members);
        }
        result
    }

    /// `y = L_B x` for one column, without forming `L_B`.
    fn lb_mul(&self, x: &[f64], y: &mut [f64]) {
        for i in 0..self.num_followers {
            let mut acc = (self.degree[i] + self.b[i]) * x[i];
            for &(j, w) in self.follower_neighbors(i) {
                acc -= w * x[j];
            }
            y[i] = acc;
        }
    }

    /// Lemma 1's weights `W = −L_B⁻¹ L_L` (F×L): row `i` gives follower `i`'s equilibrium
    /// `q_d,i = Σ_l W_il q_l`. `None` if `L_B` is singular (Assumption 5 broken).
    ///
    /// Undirected: L_B is symmetric positive definite, so Cholesky (dense) or conjugate gradients
    /// (sparse, above [`DENSE_LIMIT`] followers). Directed: L_B is a nonsingular M-matrix but not
    /// symmetric, so LU with partial pivoting (dense, up to [`DENSE_LU_LIMIT`]) or Gauss–Seidel
    /// sweeps, which converge for a nonsingular M-matrix (a regular splitting).
    pub fn equilibrium_weights(&self) -> Option<DMatrix<f64>> {
        if self.num_followers == 0 || !self.unreachable_followers().is_empty() {
            return None;
        }
        let rhs = -self.ll_dense();
        if self.directed {
            if self.num_followers <= DENSE_LU_LIMIT {
                return self.lb_dense().lu().solve(&rhs);
            }
            return self.solve_columns(&rhs, |col| self.solve_gauss_seidel(col));
        }
        if self.num_followers <= DENSE_LIMIT {
            let chol = self.lb_dense().cholesky()?;
            return Some(chol.solve(&rhs));
        }
        self.solve_columns(&rhs, |col| self.solve_cg(col))
    }

    /// Each column of `rhs` solved by `solve`.
    fn solve_columns(
        &self,
        rhs: &DMatrix<f64>,
        solve: impl Fn(&[f64]) -> Option<Vec<f64>>,
    ) -> Option<DMatrix<f64>> {
        let mut w = DMatrix::zeros(self.num_followers, self.num_leaders);
        for l in 0..self.num_leaders {
            let col: Vec<f64> = rhs.column(l).iter().copied().collect();
            let x = solve(&col)?;
            w.column_mut(l).copy_from(&DVector::from_vec(x));
        }
        Some(w)
    }

    /// Gauss–Seidel sweeps for `L_B x = r`, to 1e-13 relative residual (`None` if they stall).
    fn solve_gauss_seidel(&self, r: &[f64]) -> Option<Vec<f64>> {
        let n = self.num_followers;
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let norm0 = norm(r);
        let mut x = vec![0.0; n];
        if norm0 == 0.0 {
            return Some(x);
        }
        let mut res = vec![0.0; n];
        for _ in 0..(20 * n + 1000) {
            for i in 0..n {
                let diag = self.degree[i] + self.b[i];
                let mut acc = r[i];
                for &(j, w) in self.follower_neighbors(i) {
                    acc += w * x[j];
                }
                x[i] = acc / diag;
            }
            self.lb_mul(&x, &mut res);
            res.iter_mut().zip(r).for_each(|(y, b)| *y -= b);
            let rn = norm(&res);
            if !rn.is_finite() {
                return None;
            }
            if rn <= 1e-13 * norm0 {
                return Some(x);
            }
        }
        None
    }

    /// Conjugate gradients for `L_B x = r` (L_B is SPD under Assumption 5), to 1e-13 relative residual.
    fn solve_cg(&self, r0: &[f64]) -> Option<Vec<f64>> {
        let n = self.num_followers;
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut x = vec![0.0; n];
        let mut r = r0.to_vec();
        let mut p = r.clone();
        let mut ap = vec![0.0; n];
        let norm0 = dot(r0, r0).sqrt();
        if norm0 == 0.0 {
            return Some(x);
        }
        let mut rr = dot(&r, &r);
        for _ in 0..(10 * n + 100) {
            self.lb_mul(&p, &mut ap);
            let pap = dot(&p, &ap);
            if pap.is_nan() || pap <= 0.0 {
                return None;
            }
            let alpha = rr / pap;
            for k in 0..n {
                x[k] += alpha * p[k];
                r[k] -= alpha * ap[k];
            }
            let rr_new = dot(&r, &r);
            if rr_new.sqrt() <= 1e-13 * norm0 {
                return Some(x);
            }
            let beta = rr_new / rr;
            for k in 0..n {
                p[k] = r[k] + beta * p[k];
            }
            rr = rr_new;
        }
        None
    }

    /// Eigenvalues of `L_B`, ascending; `None` above `limit` followers (a dense eigensolve is
    /// O(F³)) or for a directed graph, whose eigenvalues may be complex (see [`Self::lb_eigenvalues_complex`]).
    pub fn lb_eigenvalues(&self, limit: usize) -> Option<Vec<f64>> {
        if self.num_followers == 0 || self.num_followers > limit || self.directed {
            return None;
        }
        let mut ev: Vec<f64> = self
            .lb_dense()
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        ev.sort_by(f64::total_cmp);
        Some(ev)
    }

    /// Eigenvalues of `L_B` as `(re, im)` pairs, sorted by real then imaginary part, for any graph;
    /// `None` above `limit` followers.
    pub fn lb_eigenvalues_complex(&self, limit: usize) -> Option<Vec<(f64, f64)>> {
        if self.num_followers == 0 || self.num_followers > limit {
            return None;
        }
        if let Some(real) = self.lb_eigenvalues(limit) {
            return Some(real.into_iter().map(|v| (v, 0.0)).collect());
        }
        let mut ev: Vec<(f64, f64)> = self
            .lb_dense()
            .complex_eigenvalues()
            .iter()
            .map(|c| (c.re, c.im))
            .collect();
        ev.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        Some(ev)
    }
}

/// Rows of `(neighbour, weight, edge)` → offsets, `(neighbour, weight)` and each arc's edge.
#[allow(clippy::type_complexity)]
fn compress(rows: Vec<Vec<(usize, f64, usize)>>) -> (Vec<usize>, Vec<(usize, f64)>, Vec<usize>) {
    let mut offsets = Vec::with_capacity(rows.len() + 1);
    let (mut adj, mut edges) = (Vec::new(), Vec::new());
    offsets.push(0);
    for mut row in rows {
        row.sort_by_key(|&(j, _, _)| j);
        adj.extend(row.iter().map(|&(j, w, _)| (j, w)));
        edges.extend(row.iter().map(|&(_, _, e)| e));
        offsets.push(adj.len());
    }
    (offsets, adj, edges)
}
