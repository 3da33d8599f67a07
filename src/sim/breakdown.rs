//! One follower's controller evaluation written out term by term, for showing the equations.
//!
//! [`Simulation::follower_breakdown`](super::Simulation::follower_breakdown) gathers what
//! follower i hears at the current state, as the first stage of the next step would (through the
//! channels, without recording): its neighbours' q, q̇ and, for follower neighbours, their
//! messages. From those, [`evaluate`] forms e1_i, ė1_i (eq. 3) and τ_i with the controller's
//! functions ([`controller::errors_from`], [`Law::transmit`], [`Law::input`]), for follower i
//! alone and its follower neighbours' round 1 (their messages enter τ_i): the cost grows with the
//! neighbourhood, not with F. Eq. (3) is written out here as [`Section`]s; the law writes out its
//! own terms ([`Law::explain`], an [`Explanation`]), so nothing here knows which law it is.

// Index loops over the m coordinates mirror the equations; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

use super::controller::{self, NetworkState};
use super::graph::Topology;
use super::laws::explain::{NeighbourSum, NeighbourTerm, Quantity, Role, Section, Sender, Term};
use super::laws::{Errors, Explanation, Inbox, Law};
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
    /// Eq. (3) written out: e1_i and ė1_i, one row per neighbour (followers, then leaders).
    pub errors: Vec<Section>,
    /// The law's own equations and terms, as it writes them ([`Law::explain`]).
    pub law: Explanation,
    /// τ_i as the law computes it.
    pub tau: Vec<f64>,
    /// ż_i, the rate of the law's internal state (empty for a static law).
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
    let leaders: Vec<Neighbour> = t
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
    let explained = law.explain::<M>(&e, &own, &inbox, z);
    let errors = error_sections(&qi, &qdi, &followers, &leaders, &e);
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
        errors,
        law: explained,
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

/// Eq. (3) as two tables: q_i, one row a_ij (q_i − q_j) per neighbour (followers, then leaders),
/// e1_i; the same over velocities.
fn error_sections<const M: usize>(
    qi: &[f64; M],
    qdi: &[f64; M],
    followers: &[Neighbour],
    leaders: &[Neighbour],
    e: &Errors<M>,
) -> Vec<Section> {
    let rows = |term: fn(&Neighbour) -> (&[f64], &[f64])| {
        let from_followers = followers
            .iter()
            .enumerate()
            .map(|(k, n)| (Sender::Follower(k), n));
        let from_leaders = leaders
            .iter()
            .enumerate()
            .map(|(k, n)| (Sender::Leader(k), n));
        from_followers
            .chain(from_leaders)
            .map(|(from, n)| {
                let (received, t) = term(n);
                NeighbourTerm {
                    from,
                    weight: n.weight,
                    received: received.to_vec(),
                    term: t.to_vec(),
                }
            })
            .collect()
    };
    let mut e1 = Section::new("(3)  e1_i = Σ_j a_ij (q_i − q_j)   (followers and leaders j)");
    e1.number = Some("(3)");
    e1.neighbours = Some(NeighbourSum {
        received_header: "q_j (received)".into(),
        term_header: "a_ij (q_i − q_j)".into(),
        quantity: Quantity::Configuration,
        rows: rows(|n| (&n.q, &n.e1_term)),
    });
    e1.terms = vec![
        Term::new(
            Role::Given,
            "q_i",
            "follower i's own configuration",
            Quantity::Configuration,
            *qi,
        ),
        Term::new(
            Role::Total,
            "e1_i",
            "the neighbourhood error",
            Quantity::Configuration,
            e.e1,
        )
        .named("e1_i"),
    ];
    let mut e1_dot = Section::new("ė1_i = Σ_j a_ij (q̇_i − q̇_j)");
    e1_dot.neighbours = Some(NeighbourSum {
        received_header: "q̇_j (received)".into(),
        term_header: "a_ij (q̇_i − q̇_j)".into(),
        quantity: Quantity::Rate,
        rows: rows(|n| (&n.qd, &n.e1_dot_term)),
    });
    e1_dot.terms = vec![
        Term::new(
            Role::Given,
            "q̇_i",
            "follower i's own velocity",
            Quantity::Rate,
            *qdi,
        ),
        Term::new(Role::Total, "ė1_i", "its rate", Quantity::Rate, e.e1_dot).named("e1_dot_i"),
    ];
    vec![e1, e1_dot]
}
