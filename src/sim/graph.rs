//! The communication graph of §2.1: follower Laplacian `L_F`, leader connectivity `B`,
//! `L_B = L_F + B`, the leader block `L_L`, Assumption 5, and Lemma 1's weights `W = −L_B⁻¹ L_L`.
//!
//! Edges are stored in compressed rows (one row per follower) so the controller walks only a
//! follower's own neighbours; dense matrices are built on request for checks and reports.

use nalgebra::{DMatrix, DVector};

/// Below this many followers Lemma 1's weights come from a dense Cholesky factorisation; above it
/// from conjugate gradients on the sparse `L_B` (a dense F×F matrix of 10,000 followers is 800 MB).
const DENSE_LIMIT: usize = 400;

/// Weighted leader–follower graph in compressed-row form. Indices are 0-based within each group.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    num_leaders: usize,
    num_followers: usize,
    /// `follower_offsets[i]..follower_offsets[i+1]` indexes `follower_adj` for follower `i`.
    follower_offsets: Vec<usize>,
    /// `(j, a_ij)`: follower neighbour `j` with weight `a_ij = a_ji`, sorted by `j`.
    follower_adj: Vec<(usize, f64)>,
    leader_offsets: Vec<usize>,
    /// `(l, a_il)`: leader `l` transmits to the follower with weight `a_il`, sorted by `l`.
    leader_adj: Vec<(usize, f64)>,
    /// `b_ii = Σ_l a_il`.
    b: Vec<f64>,
    /// `p_ii = Σ_j a_ij` (follower degree).
    degree: Vec<f64>,
}

/// An undirected follower–follower edge `(i, j, a_ij)`, 0-based follower indices.
pub type FollowerEdge = (usize, usize, f64);
/// A leader → follower edge `(l, i, a_il)`, 0-based leader and follower indices.
pub type LeaderEdge = (usize, usize, f64);

impl Topology {
    /// Build from edge lists that are already validated (indices in range, weights positive, no
    /// self loops or duplicates); out-of-range edges are skipped rather than trusted.
    pub fn new(
        num_leaders: usize,
        num_followers: usize,
        follower_edges: &[FollowerEdge],
        leader_edges: &[LeaderEdge],
    ) -> Self {
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); num_followers];
        for &(i, j, w) in follower_edges {
            if i < num_followers && j < num_followers && i != j {
                rows[i].push((j, w));
                rows[j].push((i, w));
            }
        }
        let mut lrows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); num_followers];
        for &(l, i, w) in leader_edges {
            if l < num_leaders && i < num_followers {
                lrows[i].push((l, w));
            }
        }
        let (follower_offsets, follower_adj) = compress(rows);
        let (leader_offsets, leader_adj) = compress(lrows);
        let row_sum = |off: &[usize], adj: &[(usize, f64)], i: usize| -> f64 {
            adj[off[i]..off[i + 1]].iter().map(|&(_, w)| w).sum()
        };
        let b = (0..num_followers)
            .map(|i| row_sum(&leader_offsets, &leader_adj, i))
            .collect();
        let degree = (0..num_followers)
            .map(|i| row_sum(&follower_offsets, &follower_adj, i))
            .collect();
        Self {
            num_leaders,
            num_followers,
            follower_offsets,
            follower_adj,
            leader_offsets,
            leader_adj,
            b,
            degree,
        }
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

    /// Number of undirected follower edges plus leader edges.
    pub fn num_edges(&self) -> usize {
        self.follower_adj.len() / 2 + self.leader_adj.len()
    }

    /// Follower–follower edges `(i, j, a_ij)` with `i < j`, sorted.
    pub fn follower_edges(&self) -> Vec<FollowerEdge> {
        (0..self.num_followers)
            .flat_map(|i| {
                self.follower_neighbors(i)
                    .iter()
                    .filter(move |&&(j, _)| j > i)
                    .map(move |&(j, w)| (i, j, w))
            })
            .collect()
    }

    /// Leader edges `(l, i, a_il)`, sorted by follower then leader.
    pub fn leader_edges(&self) -> Vec<LeaderEdge> {
        (0..self.num_followers)
            .flat_map(|i| {
                self.leader_neighbors(i)
                    .iter()
                    .map(move |&(l, w)| (l, i, w))
            })
            .collect()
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

    /// Followers with no directed path from any leader (Assumption 5 fails for them), sorted.
    pub fn unreachable_followers(&self) -> Vec<usize> {
        let n = self.num_followers;
        let mut reached = vec![false; n];
        let mut stack: Vec<usize> = (0..n).filter(|&i| self.b[i] > 0.0).collect();
        for &i in &stack {
            reached[i] = true;
        }
        while let Some(i) = stack.pop() {
            for &(j, _) in self.follower_neighbors(i) {
                if !reached[j] {
                    reached[j] = true;
                    stack.push(j);
                }
            }
        }
        (0..n).filter(|&i| !reached[i]).collect()
    }

    /// Connected components of the follower graph 𝒢_F, each sorted, ordered by smallest member.
    pub fn follower_components(&self) -> Vec<Vec<usize>> {
        let n = self.num_followers;
        let mut comp = vec![usize::MAX; n];
        let mut out = Vec::new();
        for start in 0..n {
            if comp[start] != usize::MAX {
                continue;
            }
            let id = out.len();
            let mut members = vec![start];
            comp[start] = id;
            let mut k = 0;
            while k < members.len() {
                let i = members[k];
                k += 1;
                for &(j, _) in self.follower_neighbors(i) {
                    if comp[j] == usize::MAX {
                        comp[j] = id;
                        members.push(j);
                    }
                }
            }
            members.sort_unstable();
            out.push(members);
        }
        out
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
    /// `q_d,i = Σ_l W_il q_l`. `None` if `L_B` is not positive definite (Assumption 5 broken).
    pub fn equilibrium_weights(&self) -> Option<DMatrix<f64>> {
        if self.num_followers == 0 || !self.unreachable_followers().is_empty() {
            return None;
        }
        let rhs = -self.ll_dense();
        if self.num_followers <= DENSE_LIMIT {
            let chol = self.lb_dense().cholesky()?;
            return Some(chol.solve(&rhs));
        }
        let mut w = DMatrix::zeros(self.num_followers, self.num_leaders);
        for l in 0..self.num_leaders {
            let col: Vec<f64> = rhs.column(l).iter().copied().collect();
            let x = self.solve_cg(&col)?;
            w.column_mut(l).copy_from(&DVector::from_vec(x));
        }
        Some(w)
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

    /// Eigenvalues of `L_B`, ascending; `None` above `limit` followers (a dense eigensolve is O(F³)).
    pub fn lb_eigenvalues(&self, limit: usize) -> Option<Vec<f64>> {
        if self.num_followers == 0 || self.num_followers > limit {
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
}

fn compress(rows: Vec<Vec<(usize, f64)>>) -> (Vec<usize>, Vec<(usize, f64)>) {
    let mut offsets = Vec::with_capacity(rows.len() + 1);
    let mut adj = Vec::new();
    offsets.push(0);
    for mut row in rows {
        row.sort_by_key(|&(j, _)| j);
        adj.extend(row);
        offsets.push(adj.len());
    }
    (offsets, adj)
}
