//! The paper's distributed, model-free controller, eqs. (3)–(9).
//!
//! Evaluation runs in two rounds, mirroring what each follower can know:
//! 1. from its own state and its neighbours' (leaders' and followers') states, follower i forms
//!    e1_i (eq. 3), ė1_i and e2_i = ė1_i + α1_i e1_i, then the two vectors it transmits:
//!    s_i = (k_s,i + I) e2_i and p_i = α2_i s_i + χ_i Sgn(e2_i);
//! 2. from its own (s_i, p_i, ν_i) and its follower neighbours' (s_j, p_j) it forms
//!    τ_i = Σ a_ij (s_j − s_i) − b_ii s_i + ν_i (eq. 8) and ν̇_i = Σ a_ij (p_j − p_i) − b_ii p_i (eq. 9).
//!
//! Nothing here reads a plant model or the disturbance; `crate::sim::models` is not imported.

// Index loops over the m coordinates mirror the equations; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

use super::graph::Topology;

/// Gains of one follower in the form the controller uses.
#[derive(Clone, Debug, PartialEq)]
pub struct FollowerGains {
    /// k_s + I, m×m row-major.
    pub ks_plus_identity: Vec<f64>,
    /// Diagonal of χ.
    pub chi: Vec<f64>,
    /// α1 [1/s].
    pub alpha1: f64,
    /// α2 [1/s].
    pub alpha2: f64,
    /// Whether k_s is diagonal (a cheaper product).
    diagonal: bool,
}

impl FollowerGains {
    /// From a row-major k_s (m×m), the diagonal of χ and α1, α2 (already validated).
    pub fn new(k_s: &[f64], chi: &[f64], alpha1: f64, alpha2: f64) -> Self {
        let m = chi.len();
        let mut ks_plus_identity = k_s.to_vec();
        ks_plus_identity.resize(m * m, 0.0);
        for k in 0..m {
            ks_plus_identity[k * m + k] += 1.0;
        }
        let diagonal = (0..m).all(|r| (0..m).all(|c| r == c || ks_plus_identity[r * m + c] == 0.0));
        Self {
            ks_plus_identity,
            chi: chi.to_vec(),
            alpha1,
            alpha2,
            diagonal,
        }
    }

    /// The k_s matrix itself (row-major), i.e. `ks_plus_identity − I`.
    pub fn k_s(&self) -> Vec<f64> {
        let m = self.chi.len();
        let mut k = self.ks_plus_identity.clone();
        for i in 0..m {
            k[i * m + i] -= 1.0;
        }
        k
    }

    /// out = (k_s + I) e2.
    #[inline]
    fn apply_ks(&self, e2: &[f64], out: &mut [f64]) {
        let m = e2.len();
        if self.diagonal {
            for k in 0..m {
                out[k] = self.ks_plus_identity[k * m + k] * e2[k];
            }
        } else {
            for r in 0..m {
                out[r] = (0..m)
                    .map(|c| self.ks_plus_identity[r * m + c] * e2[c])
                    .sum();
            }
        }
    }
}

/// Sgn(x) with Sgn(0) = 0 (model-notes §2).
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Every per-follower signal of one controller evaluation, each F·m long (follower-major).
#[derive(Clone, Debug, Default)]
pub struct ControllerSignals {
    /// e1_i (eq. 3).
    pub e1: Vec<f64>,
    /// ė1_i.
    pub e1_dot: Vec<f64>,
    /// e2_i = ė1_i + α1_i e1_i.
    pub e2: Vec<f64>,
    /// s_i = (k_s,i + I) e2_i, transmitted to neighbours.
    pub s: Vec<f64>,
    /// p_i = α2_i s_i + χ_i Sgn(e2_i), transmitted to neighbours.
    pub p: Vec<f64>,
    /// τ_i (eq. 8).
    pub tau: Vec<f64>,
    /// ν̇_i (eq. 9).
    pub nu_dot: Vec<f64>,
}

impl ControllerSignals {
    /// Buffers for `num_followers` followers of dimension `dim`.
    pub fn new(num_followers: usize, dim: usize) -> Self {
        let z = vec![0.0; num_followers * dim];
        Self {
            e1: z.clone(),
            e1_dot: z.clone(),
            e2: z.clone(),
            s: z.clone(),
            p: z.clone(),
            tau: z.clone(),
            nu_dot: z,
        }
    }
}

/// The states the controller reads: followers' q, q̇, ν and leaders' q, q̇, each agent-major with stride m.
#[derive(Clone, Copy, Debug)]
pub struct NetworkState<'a> {
    /// Configuration dimension m.
    pub dim: usize,
    /// Followers' q (F·m).
    pub q: &'a [f64],
    /// Followers' q̇ (F·m).
    pub qd: &'a [f64],
    /// Followers' ν (F·m).
    pub nu: &'a [f64],
    /// Leaders' q (L·m).
    pub leader_q: &'a [f64],
    /// Leaders' q̇ (L·m).
    pub leader_qd: &'a [f64],
}

/// Evaluate eqs. (3)–(9) for every follower. `gains.len()` must equal the number of followers.
pub fn evaluate(
    topology: &Topology,
    gains: &[FollowerGains],
    x: &NetworkState<'_>,
    out: &mut ControllerSignals,
) {
    let m = x.dim;
    let n = topology.num_followers().min(gains.len());
    // Round 1: local errors and the messages s_i, p_i.
    for i in 0..n {
        let r = i * m..(i + 1) * m;
        let (qi, qdi) = (&x.q[r.clone()], &x.qd[r.clone()]);
        let e1 = &mut out.e1[r.clone()];
        let e1d = &mut out.e1_dot[r.clone()];
        e1.fill(0.0);
        e1d.fill(0.0);
        for &(j, w) in topology.follower_neighbors(i) {
            let rj = j * m..(j + 1) * m;
            accumulate_difference(w, qi, qdi, &x.q[rj.clone()], &x.qd[rj], e1, e1d);
        }
        for &(l, w) in topology.leader_neighbors(i) {
            let rl = l * m..(l + 1) * m;
            accumulate_difference(
                w,
                qi,
                qdi,
                &x.leader_q[rl.clone()],
                &x.leader_qd[rl],
                e1,
                e1d,
            );
        }
        let g = &gains[i];
        let e2 = &mut out.e2[r.clone()];
        for k in 0..m {
            e2[k] = e1d[k] + g.alpha1 * e1[k];
        }
        let s = &mut out.s[r.clone()];
        g.apply_ks(e2, s);
        let p = &mut out.p[r];
        for k in 0..m {
            p[k] = g.alpha2 * s[k] + g.chi[k] * sgn(e2[k]);
        }
    }
    // Round 2: τ_i and ν̇_i from own and neighbours' messages.
    let b = topology.b();
    for i in 0..n {
        let r = i * m..(i + 1) * m;
        let tau = &mut out.tau[r.clone()];
        let nud = &mut out.nu_dot[r.clone()];
        let (si, pi) = (&out.s[r.clone()], &out.p[r.clone()]);
        for k in 0..m {
            tau[k] = -b[i] * si[k] + x.nu[i * m + k];
            nud[k] = -b[i] * pi[k];
        }
        for &(j, w) in topology.follower_neighbors(i) {
            let rj = j * m;
            for k in 0..m {
                tau[k] += w * (out.s[rj + k] - si[k]);
                nud[k] += w * (out.p[rj + k] - pi[k]);
            }
        }
    }
}

#[inline]
fn accumulate_difference(
    w: f64,
    qi: &[f64],
    qdi: &[f64],
    qj: &[f64],
    qdj: &[f64],
    e1: &mut [f64],
    e1d: &mut [f64],
) {
    for k in 0..qi.len() {
        e1[k] += w * (qi[k] - qj[k]);
        e1d[k] += w * (qdi[k] - qdj[k]);
    }
}
