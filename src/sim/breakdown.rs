//! One follower's controller evaluation written out term by term, for showing the equations.
//!
//! [`Simulation::follower_breakdown`](super::Simulation::follower_breakdown) gathers what
//! follower i hears at the current state, as the first stage of the next step would (through the
//! channels, without recording): its neighbours' q, q̇ and, for follower neighbours, their
//! messages. From those, [`evaluate`] forms e1_i, ė1_i (eq. 3), its law's own signals and τ_i
//! with the controller's functions ([`controller::errors_from`], [`Law::transmit`],
//! [`Law::input`]), for follower i alone and its follower neighbours' round 1 (their messages
//! enter τ_i): the cost grows with the neighbourhood, not with F. Each law's terms are listed in
//! [`LawTerms`]; the rows of a sum add up to the controller's total in the controller's order.

// Index loops over the m coordinates mirror the equations; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

use super::controller::{self, NetworkState};
use super::graph::Topology;
use super::laws::{Errors, Inbox, Law, head};
use super::leaders::LeaderTrajectory;
use super::network::{Channels, Delivery, Live, NetState, NetworkSpec, Stage};

/// One neighbour of follower i as i heard it.
#[derive(Clone, Debug, PartialEq)]
pub struct Neighbour {
    /// The sender: follower j or leader l, 0-based in its group.
    pub index: usize,
    /// a_ij (a_il for a leader); 0 while a schedule switches the edge off.
    pub weight: f64,
    /// q_j as received (m).
    pub q: Vec<f64>,
    /// q̇_j as received (m).
    pub qd: Vec<f64>,
    /// a_ij (q_i − q_j), the term of e1_i (m).
    pub e1_term: Vec<f64>,
    /// a_ij (q̇_i − q̇_j), the term of ė1_i (m).
    pub e1_dot_term: Vec<f64>,
    /// Its message as received (follower neighbours; `message_stride` numbers, empty for leaders).
    pub message: Vec<f64>,
    /// Where the received values come from (live, sent at an earlier time, held).
    pub delivery: Delivery,
    /// The channel of the arc's scenario edge.
    pub channel: NetworkSpec,
}

/// A paper-law term of a neighbour j: its part of the sums in eqs. (8) and (9).
#[derive(Clone, Debug, PartialEq)]
pub struct PaperRow {
    /// a_ij (s_j − s_i) with s = (k_s + I) e2, its term of τ_i (m).
    pub tau_term: Vec<f64>,
    /// a_ij (p_j − p_i) with p = α2 s + χ Sgn(e2), its term of ν̇_i (m).
    pub nu_dot_term: Vec<f64>,
}

/// The law's own signals and terms for follower i.
#[derive(Clone, Debug, PartialEq)]
pub enum LawTerms {
    /// The paper's law, eqs. (8)–(9).
    Paper {
        /// e2_i = ė1_i + α1 e1_i.
        e2: Vec<f64>,
        /// s_i = (k_s,i + I) e2_i (transmitted).
        s: Vec<f64>,
        /// p_i = α2 s_i + χ_i Sgn(e2_i) (transmitted).
        p: Vec<f64>,
        /// ν_i (the integrated state).
        nu: Vec<f64>,
        /// −b_i s_i, the leaders' term of τ_i.
        leader_tau: Vec<f64>,
        /// −b_i p_i, the leaders' term of ν̇_i.
        leader_nu_dot: Vec<f64>,
        /// One row per follower neighbour, in the order of [`Breakdown::followers`].
        rows: Vec<PaperRow>,
    },
    /// The PD baseline: τ = −k_p e1 − k_d ė1.
    Pd {
        /// k_p e1_i.
        kp_e1: Vec<f64>,
        /// k_d ė1_i.
        kd_e1_dot: Vec<f64>,
    },
    /// The sliding-mode baseline: τ = −k_s e2 − β Sgn(e2).
    SlidingMode {
        /// e2_i = ė1_i + α1 e1_i.
        e2: Vec<f64>,
        /// k_s e2_i.
        ks_e2: Vec<f64>,
        /// β Sgn(e2_i).
        switching: Vec<f64>,
    },
}

/// Follower i's controller evaluation, term by term.
#[derive(Clone, Debug, PartialEq)]
pub struct Breakdown {
    /// The follower, 0-based.
    pub follower: usize,
    /// Simulated time [s].
    pub t_secs: f64,
    /// Configuration dimension m.
    pub dim: usize,
    /// q_i (m).
    pub q: Vec<f64>,
    /// q̇_i (m).
    pub qd: Vec<f64>,
    /// Follower neighbours, in the graph's row order (sorted by j).
    pub followers: Vec<Neighbour>,
    /// Leader neighbours, sorted by l.
    pub leaders: Vec<Neighbour>,
    /// b_i = Σ_l a_il.
    pub b: f64,
    /// e1_i (eq. 3).
    pub e1: Vec<f64>,
    /// ė1_i.
    pub e1_dot: Vec<f64>,
    /// The law's own terms.
    pub terms: LawTerms,
    /// τ_i as the law computes it.
    pub tau: Vec<f64>,
    /// ż_i (the paper's ν̇_i; empty for a static law).
    pub z_dot: Vec<f64>,
}

/// The channels of a run with some non-instant arc, and where they stand.
#[derive(Clone, Copy, Debug)]
pub struct ChannelView<'a> {
    /// The compiled channels.
    pub channels: &'a Channels,
    /// What they hold.
    pub state: &'a NetState,
    /// The stage evaluated (the next step's first, not committing).
    pub stage: Stage,
    /// The leaders' closed-form paths (delayed leaders are evaluated at the send time).
    pub leaders: &'a [LeaderTrajectory],
}

/// Everything [`evaluate`] reads.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<'a> {
    /// The graph in effect.
    pub topology: &'a Topology,
    /// Each follower's law.
    pub laws: &'a [Law],
    /// Live states (its `received` is ignored: channels come in `channels`).
    pub state: NetworkState<'a>,
    /// The channels (`None`: every arc instant).
    pub channels: Option<ChannelView<'a>>,
    /// Each scenario edge's channel.
    pub channel_specs: &'a [NetworkSpec],
    /// Numbers per follower message (the widest law's).
    pub stride: usize,
    /// Simulated time [s].
    pub t_secs: f64,
}

/// Follower `i`'s breakdown (`None` if out of range or m is not 1…6).
pub fn evaluate(x: &Inputs<'_>, i: usize) -> Option<Breakdown> {
    if i >= x.topology.num_followers() || i >= x.laws.len() {
        return None;
    }
    match x.state.dim {
        1 => Some(fixed::<1>(x, i)),
        2 => Some(fixed::<2>(x, i)),
        3 => Some(fixed::<3>(x, i)),
        4 => Some(fixed::<4>(x, i)),
        5 => Some(fixed::<5>(x, i)),
        6 => Some(fixed::<6>(x, i)),
        _ => None,
    }
}

/// What follower `i` hears of its neighbours' states: per follower arc, per leader arc.
type Heard<const M: usize> = (
    Vec<([f64; M], [f64; M], Delivery)>,
    Vec<([f64; M], [f64; M], Delivery)>,
);

fn live<'a>(x: &Inputs<'a>) -> Live<'a> {
    Live {
        q: x.state.q,
        qd: x.state.qd,
        leader_q: x.state.leader_q,
        leader_qd: x.state.leader_qd,
    }
}

/// The q, q̇ follower `i` receives on each of its arcs (as [`controller::errors`] reads them).
fn heard<const M: usize>(x: &Inputs<'_>, i: usize) -> Heard<M> {
    use super::laws::agent;
    let t = x.topology;
    let s = &x.state;
    let (f0, l0) = (t.follower_arc_start(i), t.leader_arc_start(i));
    let mut followers = Vec::new();
    for (k, &(j, _)) in t.follower_neighbors(i).iter().enumerate() {
        let (mut q, mut qd) = (agent::<M>(s.q, j), agent::<M>(s.qd, j));
        let mut d = Delivery::Live;
        if let Some(c) = &x.channels {
            let mut none = [0.0; 0];
            d = c.channels.follower_arc(
                c.state,
                c.stage,
                f0 + k,
                live(x),
                &mut q,
                &mut qd,
                None,
                &mut none,
            );
        }
        followers.push((q, qd, d));
    }
    let mut leaders = Vec::new();
    for (k, &(l, _)) in t.leader_neighbors(i).iter().enumerate() {
        let (mut q, mut qd) = (agent::<M>(s.leader_q, l), agent::<M>(s.leader_qd, l));
        let mut d = Delivery::Live;
        if let Some(c) = &x.channels {
            d = c.channels.leader_arc(
                c.state,
                c.stage,
                l0 + k,
                live(x),
                c.leaders,
                &mut q,
                &mut qd,
            );
        }
        leaders.push((q, qd, d));
    }
    (followers, leaders)
}

/// Follower `j`'s round 1: its errors and the message it transmits now (`stride` numbers).
fn round1<const M: usize>(x: &Inputs<'_>, j: usize, h: &Heard<M>) -> (Errors<M>, Vec<f64>) {
    let e = controller::errors_from::<M>(
        x.topology,
        &x.state,
        j,
        |k, _| h.0.get(k).map_or(([0.0; M], [0.0; M]), |a| (a.0, a.1)),
        |k, _| h.1.get(k).map_or(([0.0; M], [0.0; M]), |a| (a.0, a.1)),
    );
    let mut msg = vec![0.0; x.stride];
    if let Some(law) = x.laws.get(j) {
        law.transmit::<M>(&e, &mut msg);
    }
    (e, msg)
}

fn fixed<const M: usize>(x: &Inputs<'_>, i: usize) -> Breakdown {
    use super::laws::agent;
    let t = x.topology;
    let (qi, qdi) = (agent::<M>(x.state.q, i), agent::<M>(x.state.qd, i));
    let h = heard::<M>(x, i);
    let (e, own) = round1::<M>(x, i, &h);
    let spec = |edge: Option<usize>| {
        edge.and_then(|e| x.channel_specs.get(e))
            .cloned()
            .unwrap_or_default()
    };
    let f0 = t.follower_arc_start(i);
    let mut followers = Vec::new();
    let mut received = Vec::new();
    for (k, (&(j, w), (qj, qdj, delivery))) in t.follower_neighbors(i).iter().zip(&h.0).enumerate()
    {
        let hj = heard::<M>(x, j);
        let (_, live_msg) = round1::<M>(x, j, &hj);
        let mut msg = live_msg.clone();
        if let Some(c) = &x.channels {
            let (mut q, mut qd) = ([0.0; M], [0.0; M]);
            c.channels.follower_arc(
                c.state,
                c.stage,
                f0 + k,
                live(x),
                &mut q,
                &mut qd,
                Some(&live_msg),
                &mut msg,
            );
        }
        received.extend_from_slice(&msg);
        followers.push(neighbour::<M>(
            j,
            w,
            (&qi, &qdi),
            (qj, qdj),
            msg,
            *delivery,
            spec(t.follower_arc_edge(f0 + k)),
        ));
    }
    let l0 = t.leader_arc_start(i);
    let leaders = t
        .leader_neighbors(i)
        .iter()
        .zip(&h.1)
        .enumerate()
        .map(|(k, (&(l, w), (ql, qdl, delivery)))| {
            neighbour::<M>(
                l,
                w,
                (&qi, &qdi),
                (ql, qdl),
                Vec::new(),
                *delivery,
                spec(t.leader_arc_edge(l0 + k)),
            )
        })
        .collect();
    let b = t.b().get(i).copied().unwrap_or(0.0);
    let inbox = Inbox {
        neighbours: t.follower_neighbors(i),
        messages: &[],
        stride: x.stride,
        b,
        received: Some(&received),
    };
    let (za, zb) = (
        x.state.z_offsets.get(i).copied().unwrap_or(0),
        x.state.z_offsets.get(i + 1).copied().unwrap_or(0),
    );
    let z = x.state.z.get(za..zb).unwrap_or(&[]);
    let mut z_dot = vec![0.0; z.len()];
    let mut tau = [0.0; M];
    let law = &x.laws[i];
    law.input::<M>(&e, &own, &inbox, z, &mut tau, &mut z_dot);
    let terms = law_terms::<M>(law, &e, &own, z, b, &received, t.follower_neighbors(i));
    Breakdown {
        follower: i,
        t_secs: x.t_secs,
        dim: M,
        q: qi.to_vec(),
        qd: qdi.to_vec(),
        followers,
        leaders,
        b,
        e1: e.e1.to_vec(),
        e1_dot: e.e1_dot.to_vec(),
        terms,
        tau: tau.to_vec(),
        z_dot,
    }
}

/// A neighbour's row: its received values and its terms of e1_i and ė1_i (the arithmetic of
/// [`controller::errors_from`]).
fn neighbour<const M: usize>(
    index: usize,
    w: f64,
    (qi, qdi): (&[f64; M], &[f64; M]),
    (qj, qdj): (&[f64; M], &[f64; M]),
    message: Vec<f64>,
    delivery: Delivery,
    channel: NetworkSpec,
) -> Neighbour {
    let e1_term = (0..M).map(|k| w * (qi[k] - qj[k])).collect();
    let e1_dot_term = (0..M).map(|k| w * (qdi[k] - qdj[k])).collect();
    Neighbour {
        index,
        weight: w,
        q: qj.to_vec(),
        qd: qdj.to_vec(),
        e1_term,
        e1_dot_term,
        message,
        delivery,
        channel,
    }
}

/// Each law's own terms, with the law's arithmetic (its `round1`/`terms` and the sums of its
/// `input`).
fn law_terms<const M: usize>(
    law: &Law,
    e: &Errors<M>,
    own: &[f64],
    z: &[f64],
    b: f64,
    received: &[f64],
    neighbours: &[(usize, f64)],
) -> LawTerms {
    match law {
        Law::Paper(p) => {
            let (e2, s, pp) = p.round1::<M>(e);
            let (si, pi) = (head::<M>(own), head::<M>(own.get(M..).unwrap_or(&[])));
            let stride = own.len();
            let rows = neighbours
                .iter()
                .enumerate()
                .map(|(k, &(_, w))| {
                    let msg = received.get(k * stride..(k + 1) * stride).unwrap_or(&[]);
                    let (sj, pj) = (head::<M>(msg), head::<M>(msg.get(M..).unwrap_or(&[])));
                    PaperRow {
                        tau_term: (0..M).map(|k| w * (sj[k] - si[k])).collect(),
                        nu_dot_term: (0..M).map(|k| w * (pj[k] - pi[k])).collect(),
                    }
                })
                .collect();
            LawTerms::Paper {
                e2: e2.to_vec(),
                s: s.to_vec(),
                p: pp.to_vec(),
                nu: head::<M>(z).to_vec(),
                leader_tau: (0..M).map(|k| -b * si[k]).collect(),
                leader_nu_dot: (0..M).map(|k| -b * pi[k]).collect(),
                rows,
            }
        }
        Law::Pd(l) => {
            let (kp, kd) = l.terms::<M>(e);
            LawTerms::Pd {
                kp_e1: kp.to_vec(),
                kd_e1_dot: kd.to_vec(),
            }
        }
        Law::SlidingMode(l) => {
            let (e2, ks, sw) = l.terms::<M>(e);
            LawTerms::SlidingMode {
                e2: e2.to_vec(),
                ks_e2: ks.to_vec(),
                switching: sw.to_vec(),
            }
        }
    }
}
