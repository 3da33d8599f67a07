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

    /// out = (k_s + I) e2 (m = `M`); a diagonal k_s skips the off-diagonal products.
    #[inline(always)]
    fn apply_ks_fixed<const M: usize>(&self, e2: &[f64; M]) -> [f64; M] {
        let Some(ks) = self.ks_plus_identity.get(..M * M) else {
            return [0.0; M];
        };
        let mut out = [0.0; M];
        if self.diagonal {
            for k in 0..M {
                out[k] = ks[k * M + k] * e2[k];
            }
        } else {
            for r in 0..M {
                out[r] = (0..M).map(|c| ks[r * M + c] * e2[c]).sum();
            }
        }
        out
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

/// Follower `range`'s part of round 1 (e1, ė1, e2 and the messages s, p), each slice holding
/// exactly those followers (`range.len()·m` values).
#[derive(Debug)]
pub struct MessagesMut<'a> {
    /// e1_i.
    pub e1: &'a mut [f64],
    /// ė1_i.
    pub e1_dot: &'a mut [f64],
    /// e2_i.
    pub e2: &'a mut [f64],
    /// s_i.
    pub s: &'a mut [f64],
    /// p_i.
    pub p: &'a mut [f64],
}

/// Evaluate eqs. (3)–(9) for every follower. `gains.len()` must equal the number of followers.
pub fn evaluate(
    topology: &Topology,
    gains: &[FollowerGains],
    x: &NetworkState<'_>,
    out: &mut ControllerSignals,
) {
    let n = topology.num_followers().min(gains.len());
    messages(
        topology,
        gains,
        x,
        0..n,
        MessagesMut {
            e1: &mut out.e1,
            e1_dot: &mut out.e1_dot,
            e2: &mut out.e2,
            s: &mut out.s,
            p: &mut out.p,
        },
    );
    inputs(
        topology,
        x,
        &out.s,
        &out.p,
        0..n,
        &mut out.tau,
        &mut out.nu_dot,
    );
}

// The coordinate loops are compiled once per model dimension (1…6), so the m-vectors live in
// registers; the arithmetic and its order are the same for every m and every split of the
// followers into ranges, so a run's bits do not depend on how (or whether) it is parallelised.
macro_rules! by_dim {
    ($dim:expr, $f:ident::<M>($($arg:expr),*)) => {
        match $dim {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            _ => {}
        }
    };
}

/// Round 1 for the followers in `range`: from own and neighbours' states, e1 (eq. 3), ė1,
/// e2 = ė1 + α1 e1 and the transmitted s = (k_s + I) e2, p = α2 s + χ Sgn(e2).
pub fn messages(
    topology: &Topology,
    gains: &[FollowerGains],
    x: &NetworkState<'_>,
    range: std::ops::Range<usize>,
    out: MessagesMut<'_>,
) {
    by_dim!(x.dim, messages_fixed::<M>(topology, gains, x, range, out));
}

/// Round 2 for the followers in `range`: from own and follower neighbours' messages `s`, `p`
/// (all followers, F·m), τ_i (eq. 8) into `tau` and ν̇_i (eq. 9) into `nu_dot` (`range.len()·m` each).
pub fn inputs(
    topology: &Topology,
    x: &NetworkState<'_>,
    s: &[f64],
    p: &[f64],
    range: std::ops::Range<usize>,
    tau: &mut [f64],
    nu_dot: &mut [f64],
) {
    by_dim!(
        x.dim,
        inputs_fixed::<M>(topology, x, s, p, range, tau, nu_dot)
    );
}

/// Agent `i`'s m-vector from an agent-major buffer (zeros if out of range).
#[inline(always)]
fn agent<const M: usize>(v: &[f64], i: usize) -> [f64; M] {
    v.get(i * M..(i + 1) * M)
        .and_then(|s| <[f64; M]>::try_from(s).ok())
        .unwrap_or([0.0; M])
}

#[inline(always)]
fn put<const M: usize>(v: &mut [f64], i: usize, a: &[f64; M]) {
    if let Some(s) = v.get_mut(i * M..(i + 1) * M) {
        s.copy_from_slice(a);
    }
}

fn messages_fixed<const M: usize>(
    topology: &Topology,
    gains: &[FollowerGains],
    x: &NetworkState<'_>,
    range: std::ops::Range<usize>,
    out: MessagesMut<'_>,
) {
    let i0 = range.start;
    for i in range {
        let Some(g) = gains.get(i) else { break };
        let (qi, qdi) = (agent::<M>(x.q, i), agent::<M>(x.qd, i));
        let mut e1 = [0.0; M];
        let mut e1d = [0.0; M];
        for &(j, w) in topology.follower_neighbors(i) {
            let (qj, qdj) = (agent::<M>(x.q, j), agent::<M>(x.qd, j));
            for k in 0..M {
                e1[k] += w * (qi[k] - qj[k]);
                e1d[k] += w * (qdi[k] - qdj[k]);
            }
        }
        for &(l, w) in topology.leader_neighbors(i) {
            let (ql, qdl) = (agent::<M>(x.leader_q, l), agent::<M>(x.leader_qd, l));
            for k in 0..M {
                e1[k] += w * (qi[k] - ql[k]);
                e1d[k] += w * (qdi[k] - qdl[k]);
            }
        }
        let mut e2 = [0.0; M];
        for k in 0..M {
            e2[k] = e1d[k] + g.alpha1 * e1[k];
        }
        let s = g.apply_ks_fixed(&e2);
        let chi = agent::<M>(&g.chi, 0);
        let mut p = [0.0; M];
        for k in 0..M {
            p[k] = g.alpha2 * s[k] + chi[k] * sgn(e2[k]);
        }
        let local = i - i0;
        put(out.e1, local, &e1);
        put(out.e1_dot, local, &e1d);
        put(out.e2, local, &e2);
        put(out.s, local, &s);
        put(out.p, local, &p);
    }
}

fn inputs_fixed<const M: usize>(
    topology: &Topology,
    x: &NetworkState<'_>,
    s: &[f64],
    p: &[f64],
    range: std::ops::Range<usize>,
    tau_out: &mut [f64],
    nu_dot_out: &mut [f64],
) {
    let b = topology.b();
    let i0 = range.start;
    for i in range {
        let (si, pi) = (agent::<M>(s, i), agent::<M>(p, i));
        let nui = agent::<M>(x.nu, i);
        let bi = b.get(i).copied().unwrap_or(0.0);
        let mut tau = [0.0; M];
        let mut nud = [0.0; M];
        for k in 0..M {
            tau[k] = -bi * si[k] + nui[k];
            nud[k] = -bi * pi[k];
        }
        for &(j, w) in topology.follower_neighbors(i) {
            let (sj, pj) = (agent::<M>(s, j), agent::<M>(p, j));
            for k in 0..M {
                tau[k] += w * (sj[k] - si[k]);
                nud[k] += w * (pj[k] - pi[k]);
            }
        }
        put(tau_out, i - i0, &tau);
        put(nu_dot_out, i - i0, &nud);
    }
}
