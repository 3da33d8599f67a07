//! The network as a part: what each follower hears, and when.
//!
//! The graph ([`super::graph::Topology`]) says who hears whom; this module says through what. Every
//! arc (an undirected edge is two) has a channel, set network-wide in `[network]` and per edge:
//! - `delay_secs` d: the receiver uses what the sender had at t − d, interpolated linearly at each
//!   RK4 stage time between the two step instants around t − d (from a bounded [`history`] of
//!   what was sent at step instants), or held at the newest one when t − d falls inside the step
//!   being taken (d < dt). Second order in dt for d ≥ dt (measured in `tests/network.rs`). Before
//!   t = d the receiver uses the sender's initial value.
//! - gates, one file each: [`loss`] (each message dropped with probability p) and [`sampling`]
//!   (transmit at a rate, hold between samples). A gated arc updates what the receiver holds at
//!   step instants when every gate passes, and holds it otherwise.
//! - a switching [`schedule`]: an edge down over `[t0, t1)` is absent from the graph (weight 0).
//!
//! What travels is the sender's q, q̇ and its law's message (the paper's s_j, p_j). Leaders'
//! trajectories are closed-form, so a delayed leader is evaluated at the delayed step instant.
//! A channel with delay 0, no loss and no sampling is the instant channel: when every arc is
//! instant no channel code runs at all, so those runs keep their bits.

pub mod history;
pub mod loss;
pub mod sampling;
pub mod schedule;

use super::graph::Topology;
use super::leaders::LeaderTrajectory;
use history::{History, Part, blend};
use serde::{Deserialize, Serialize};

/// A channel's settings: network-wide defaults in `[network]`, and what each edge resolves to.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetworkSpec {
    /// Delay [s] (default: 0).
    pub delay_secs: f64,
    /// Probability that a message is dropped, in [0, 1] (default: 0).
    pub loss_probability: f64,
    /// The sender transmits at this rate [Hz], zero-order hold in between (default: continuous).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
}

impl NetworkSpec {
    /// Whether this is the instant channel (no delay, loss or sampling).
    pub fn is_instant(&self) -> bool {
        self.delay_secs == 0.0 && self.loss_probability == 0.0 && self.sample_rate_hz.is_none()
    }

    /// Edge `e`'s channel: its own settings where given, these defaults elsewhere.
    pub fn for_edge(&self, e: &super::scenario::EdgeSpec) -> Self {
        Self {
            delay_secs: e.delay_secs.unwrap_or(self.delay_secs),
            loss_probability: e.loss_probability.unwrap_or(self.loss_probability),
            sample_rate_hz: e.sample_rate_hz.or(self.sample_rate_hz),
        }
    }
}

/// A gate on an arc: decides at each step instant whether the receiver's held message is renewed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gate {
    /// Random drops ([`loss`]).
    Loss(loss::Loss),
    /// Periodic transmission ([`sampling`]).
    Sampling(sampling::Sampling),
}

impl Gate {
    /// Whether the message sent on arc `key` at step `step` gets through this gate.
    #[inline]
    pub fn passes(&self, key: u64, step: u64) -> bool {
        match self {
            Self::Loss(g) => g.passes(key, step),
            Self::Sampling(g) => g.passes(step),
        }
    }
}

/// Which RK4 stage of step `step` is being evaluated, and whether it may record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stage {
    /// Index k of the step (its start is t_k = k·dt).
    pub step: u64,
    /// 0: t_k, 1: t_k + dt/2, 2: t_k + dt.
    pub part: usize,
    /// Record frame k and renew held messages (the first stage of a step that is being taken;
    /// `false` for an evaluation outside a step).
    pub commit: bool,
}

/// Where an arc's value comes from at a stage.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Source {
    /// The sender's value at this stage (instant).
    Live,
    /// The sender's frames at step instants `base` and `base + 1`, blended by `frac`
    /// (indices before 0 mean frame 0: the initial value).
    Frame(i64, f64),
    /// What the receiver holds.
    Held,
}

/// Where the value an arc delivers at a stage comes from (for showing it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Delivery {
    /// The sender's value now (an instant channel).
    Live,
    /// What the sender had at `at_secs` (a delay: interpolated between the two step instants
    /// around it; 0 before t = d, the initial value).
    Sent {
        /// When it was sent [s].
        at_secs: f64,
    },
    /// What the receiver holds: the last message that got through a loss or sampling gate.
    Held,
}

/// Where t − d falls for a stage at t_k + c·dt: step instant `k + offset` plus `frac` of a step.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Delay {
    offset: i64,
    frac: f64,
}

/// One arc's compiled channel.
#[derive(Clone, Debug, PartialEq)]
struct ArcChannel {
    sender: usize,
    /// At stage parts 0, 1, 2 (c = 0, ½, 1): t − d = t_k + (c − D)·dt with D = d/dt (`None`: d = 0).
    delay: Option<[Delay; 3]>,
    gates: Vec<Gate>,
    /// Identifies the arc in the loss stream.
    key: u64,
    /// Slot of its held packet (gated arcs).
    slot: usize,
}

impl ArcChannel {
    fn new(
        sender: usize,
        receiver: usize,
        leader: bool,
        spec: &NetworkSpec,
        dt: f64,
        seed: u64,
    ) -> Self {
        let d = spec.delay_secs / dt;
        let delay = (spec.delay_secs > 0.0).then(|| {
            [0.0, 0.5, 1.0].map(|c: f64| {
                // c − D, snapped to a whole or half step when it is one up to rounding
                // (0.05 / 0.001 = 50.00000000000001).
                let x = c - d;
                let snapped = (2.0 * x).round() / 2.0;
                let x = if (x - snapped).abs() <= 1e-9 * d.max(1.0) {
                    snapped
                } else {
                    x
                };
                let offset = x.floor();
                Delay {
                    offset: offset as i64,
                    frac: x - offset,
                }
            })
        });
        let mut gates = Vec::new();
        if spec.loss_probability > 0.0 {
            gates.push(Gate::Loss(loss::Loss {
                probability: spec.loss_probability,
                seed,
            }));
        }
        if let Some(rate) = spec.sample_rate_hz {
            gates.push(Gate::Sampling(sampling::Sampling::new(rate, dt)));
        }
        Self {
            sender,
            delay,
            gates,
            key: (u64::from(leader) << 63) | ((sender as u64) << 32) | receiver as u64,
            slot: usize::MAX,
        }
    }

    fn is_instant(&self) -> bool {
        self.gates.is_empty() && self.delay.is_none()
    }

    /// Step instants back the history must reach.
    fn frames_back(&self) -> usize {
        self.delay.map_or(0, |d| (-d[0].offset).max(0) as usize)
    }

    fn passes(&self, step: u64) -> bool {
        self.gates.iter().all(|g| g.passes(self.key, step))
    }

    /// Where the value comes from at `stage`; `latest` is the newest recorded step instant.
    #[inline]
    fn source(&self, stage: Stage, latest: Option<u64>) -> Source {
        let part = if self.gates.is_empty() {
            stage.part.min(2)
        } else if stage.part == 0 && self.passes(stage.step) {
            0
        } else {
            return Source::Held;
        };
        let Some(delay) = self.delay else {
            return Source::Live;
        };
        let Delay { offset, frac } = delay[part];
        let base = stage.step as i64 + offset;
        // The frame after `base` exists only once recorded: t − d inside the current step (d <
        // dt) holds the newest frame instead.
        let recorded = latest.map_or(-1, |l| l as i64);
        if frac > 0.0 && base < recorded {
            Source::Frame(base, frac)
        } else {
            Source::Frame(base.min(recorded.max(0)), 0.0)
        }
    }
}

/// Every arc's channel, compiled for one topology and law layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Channels {
    follower: Vec<ArcChannel>,
    leader: Vec<ArcChannel>,
    dim: usize,
    followers: usize,
    stride: usize,
    dt: f64,
    held_follower: usize,
    held_leader: usize,
}

/// What the receivers hold and what was sent: the part of a run's state that lives in the
/// channels (kept in snapshots, so rewinds and resumes are exact).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NetState {
    history: History,
    /// Held packets of gated follower arcs, `2m + stride` each: q, q̇, message.
    held_follower: Vec<f64>,
    /// Held packets of gated leader arcs, `2m` each.
    held_leader: Vec<f64>,
}

impl NetState {
    /// Bytes held by the delay history.
    pub fn history_bytes(&self) -> usize {
        self.history.bytes()
    }

    /// Bytes held in all (history and held messages): what a snapshot of it costs.
    pub fn bytes(&self) -> usize {
        self.history.bytes()
            + (self.held_follower.len() + self.held_leader.len()) * std::mem::size_of::<f64>()
    }

    /// Whether `other` has the same shape (so it can replace this one in a restore).
    pub fn same_layout(&self, other: &NetState) -> bool {
        self.history.same_layout(&other.history)
            && self.held_follower.len() == other.held_follower.len()
            && self.held_leader.len() == other.held_leader.len()
    }
}

/// States as the receivers get them at one stage, one entry per arc (see [`Topology`]'s arc
/// order); the messages are a separate buffer of `stride` numbers per follower arc, since round 2
/// fills it while round 1's inputs are still borrowed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Received {
    /// Follower arcs' q (arcs·m).
    pub fq: Vec<f64>,
    /// Follower arcs' q̇.
    pub fqd: Vec<f64>,
    /// Leader arcs' q (leader arcs·m).
    pub lq: Vec<f64>,
    /// Leader arcs' q̇.
    pub lqd: Vec<f64>,
}

/// The live values a stage starts from.
#[derive(Clone, Copy, Debug)]
pub struct Live<'a> {
    /// Followers' q (F·m).
    pub q: &'a [f64],
    /// Followers' q̇.
    pub qd: &'a [f64],
    /// Leaders' q at the stage time (L·m).
    pub leader_q: &'a [f64],
    /// Leaders' q̇.
    pub leader_qd: &'a [f64],
}

impl Channels {
    /// Channels for `topology`'s arcs, `specs[e]` being scenario edge e's resolved channel; `None`
    /// when every arc is instant.
    pub fn compile(
        topology: &Topology,
        specs: &[NetworkSpec],
        dt: f64,
        seed: u64,
        dim: usize,
        stride: usize,
    ) -> Option<Self> {
        let instant = NetworkSpec::default();
        let spec = |e: usize| specs.get(e).unwrap_or(&instant);
        let mut follower: Vec<ArcChannel> = topology
            .follower_arcs()
            .iter()
            .map(|a| ArcChannel::new(a.sender, a.receiver, false, spec(a.edge), dt, seed))
            .collect();
        let mut leader: Vec<ArcChannel> = topology
            .leader_arcs()
            .iter()
            .map(|a| ArcChannel::new(a.sender, a.receiver, true, spec(a.edge), dt, seed))
            .collect();
        if follower.iter().chain(&leader).all(ArcChannel::is_instant) {
            return None;
        }
        let slots = |arcs: &mut [ArcChannel]| {
            let mut n = 0;
            for a in arcs.iter_mut().filter(|a| !a.gates.is_empty()) {
                a.slot = n;
                n += 1;
            }
            n
        };
        let held_follower = slots(&mut follower);
        let held_leader = slots(&mut leader);
        Some(Self {
            follower,
            leader,
            dim,
            followers: topology.num_followers(),
            stride,
            dt,
            held_follower,
            held_leader,
        })
    }

    /// Frames the history must keep: the longest lag plus the current frame.
    pub fn window(&self) -> usize {
        self.follower
            .iter()
            .chain(&self.leader)
            .map(ArcChannel::frames_back)
            .max()
            .unwrap_or(0)
            + 2
    }

    fn packet(&self) -> usize {
        2 * self.dim + self.stride
    }

    /// Buffers for the received states and messages.
    pub fn received(&self) -> (Received, Vec<f64>) {
        let m = self.dim;
        let states = Received {
            fq: vec![0.0; self.follower.len() * m],
            fqd: vec![0.0; self.follower.len() * m],
            lq: vec![0.0; self.leader.len() * m],
            lqd: vec![0.0; self.leader.len() * m],
        };
        (states, vec![0.0; self.follower.len() * self.stride])
    }

    /// The channel state at t = 0 (or after an edit at step `step`), from the live values and
    /// messages of an instant evaluation: frame `step` recorded, every receiver holding the live
    /// value. `previous` (an edit) keeps its history's frames.
    pub fn start(
        &self,
        previous: Option<&NetState>,
        step: u64,
        live: Live<'_>,
        messages: &[f64],
    ) -> NetState {
        let history = match previous {
            Some(p) if p.history.latest().is_some() => {
                let mut h = p.history.resized(self.window(), self.stride);
                h.push(step, live.q, live.qd, messages);
                h
            }
            _ => {
                let mut h = History::new(self.window(), self.followers, self.dim, self.stride);
                h.push(step, live.q, live.qd, messages);
                h
            }
        };
        let (m, p) = (self.dim, self.packet());
        let mut st = NetState {
            history,
            held_follower: vec![0.0; self.held_follower * p],
            held_leader: vec![0.0; self.held_leader * 2 * m],
        };
        for a in self.follower.iter().filter(|a| !a.gates.is_empty()) {
            let j = a.sender;
            let h = &mut st.held_follower[a.slot * p..(a.slot + 1) * p];
            copy(&mut h[..m], live.q.get(j * m..(j + 1) * m));
            copy(&mut h[m..2 * m], live.qd.get(j * m..(j + 1) * m));
            let s = self.stride;
            copy(&mut h[2 * m..], messages.get(j * s..(j + 1) * s));
        }
        for a in self.leader.iter().filter(|a| !a.gates.is_empty()) {
            let l = a.sender;
            let h = &mut st.held_leader[a.slot * 2 * m..(a.slot + 1) * 2 * m];
            copy(&mut h[..m], live.leader_q.get(l * m..(l + 1) * m));
            copy(&mut h[m..], live.leader_qd.get(l * m..(l + 1) * m));
        }
        st
    }

    /// Fill the q, q̇ each receiver gets at `stage` (round 1's inputs).
    pub fn receive_states(
        &self,
        st: &NetState,
        stage: Stage,
        live: Live<'_>,
        leaders: &[LeaderTrajectory],
        out: &mut Received,
    ) {
        let m = self.dim;
        let latest = st.history.latest();
        for k in 0..self.follower.len() {
            let (oq, oqd) = (
                &mut out.fq[k * m..(k + 1) * m],
                &mut out.fqd[k * m..(k + 1) * m],
            );
            self.follower_state(st, stage, latest, k, live, oq, oqd);
        }
        for k in 0..self.leader.len() {
            let (oq, oqd) = (
                &mut out.lq[k * m..(k + 1) * m],
                &mut out.lqd[k * m..(k + 1) * m],
            );
            self.leader_state(st, stage, latest, k, live, leaders, oq, oqd);
        }
    }

    /// The q, q̇ follower arc `k` delivers at `stage` (`latest`: the history's newest frame).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn follower_state(
        &self,
        st: &NetState,
        stage: Stage,
        latest: Option<u64>,
        k: usize,
        live: Live<'_>,
        oq: &mut [f64],
        oqd: &mut [f64],
    ) {
        let (m, p) = (self.dim, self.packet());
        let Some(a) = self.follower.get(k) else {
            return;
        };
        let j = a.sender;
        let live_q = live.q.get(j * m..(j + 1) * m);
        let live_qd = live.qd.get(j * m..(j + 1) * m);
        match a.source(stage, latest) {
            Source::Frame(base, frac)
                if st.history.read(base, frac, j, Part::Q, oq)
                    && st.history.read(base, frac, j, Part::Qd, oqd) => {}
            Source::Live | Source::Frame(..) => {
                copy(oq, live_q);
                copy(oqd, live_qd);
            }
            Source::Held => {
                let h = st.held_follower.get(a.slot * p..(a.slot + 1) * p);
                copy(oq, h.map(|h| &h[..m]));
                copy(oqd, h.map(|h| &h[m..2 * m]));
            }
        }
    }

    /// The q, q̇ leader arc `k` delivers at `stage`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn leader_state(
        &self,
        st: &NetState,
        stage: Stage,
        latest: Option<u64>,
        k: usize,
        live: Live<'_>,
        leaders: &[LeaderTrajectory],
        oq: &mut [f64],
        oqd: &mut [f64],
    ) {
        let m = self.dim;
        let Some(a) = self.leader.get(k) else {
            return;
        };
        let l = a.sender;
        match a.source(stage, latest) {
            Source::Live => {
                copy(oq, live.leader_q.get(l * m..(l + 1) * m));
                copy(oqd, live.leader_qd.get(l * m..(l + 1) * m));
            }
            // A leader's path is closed-form: evaluated at the two step instants and blended
            // as a follower's frames are.
            Source::Frame(base, frac) => match leaders.get(l) {
                Some(traj) => {
                    let at = |k: i64| k.max(0) as f64 * self.dt;
                    traj.eval(at(base), oq, oqd);
                    if frac > 0.0 {
                        let (mut q1, mut qd1) =
                            ([0.0; super::models::MAX_DIM], [0.0; super::models::MAX_DIM]);
                        traj.eval(at(base + 1), &mut q1[..m], &mut qd1[..m]);
                        blend(oq, &q1[..m], frac);
                        blend(oqd, &qd1[..m], frac);
                    }
                }
                None => {
                    oq.fill(0.0);
                    oqd.fill(0.0);
                }
            },
            Source::Held => {
                let h = st.held_leader.get(a.slot * 2 * m..(a.slot + 1) * 2 * m);
                copy(oq, h.map(|h| &h[..m]));
                copy(oqd, h.map(|h| &h[m..]));
            }
        }
    }

    /// Fill the messages each receiver gets at `stage` (round 2's inputs), `messages` being what
    /// every follower transmits at this stage.
    pub fn receive_messages(&self, st: &NetState, stage: Stage, messages: &[f64], out: &mut [f64]) {
        let s = self.stride;
        let latest = st.history.latest();
        for (k, a) in self.follower.iter().enumerate() {
            let j = a.sender;
            let o = &mut out[k * s..(k + 1) * s];
            self.follower_message(st, stage, latest, k, messages.get(j * s..(j + 1) * s), o);
        }
    }

    /// The message follower arc `k` delivers at `stage`, `live` being what its sender transmits now.
    #[inline(always)]
    fn follower_message(
        &self,
        st: &NetState,
        stage: Stage,
        latest: Option<u64>,
        k: usize,
        live: Option<&[f64]>,
        o: &mut [f64],
    ) {
        let (m, p) = (self.dim, self.packet());
        let Some(a) = self.follower.get(k) else {
            return;
        };
        match a.source(stage, latest) {
            Source::Frame(base, frac)
                if st.history.read(base, frac, a.sender, Part::Message, o) => {}
            Source::Live | Source::Frame(..) => copy(o, live),
            Source::Held => copy(
                o,
                st.held_follower
                    .get(a.slot * p..(a.slot + 1) * p)
                    .map(|h| &h[2 * m..]),
            ),
        }
    }

    /// What follower arc `k` delivers at `stage`: q and q̇ into `oq`, `oqd` and, given its
    /// sender's message now (`live_message`), the message into `om`; and where they come from.
    /// For showing one follower's equations without evaluating the whole network.
    #[allow(clippy::too_many_arguments)]
    pub fn follower_arc(
        &self,
        st: &NetState,
        stage: Stage,
        k: usize,
        live: Live<'_>,
        oq: &mut [f64],
        oqd: &mut [f64],
        live_message: Option<&[f64]>,
        om: &mut [f64],
    ) -> Delivery {
        let latest = st.history.latest();
        self.follower_state(st, stage, latest, k, live, oq, oqd);
        self.follower_message(st, stage, latest, k, live_message, om);
        self.follower
            .get(k)
            .map_or(Delivery::Live, |a| self.delivery(a, stage, latest))
    }

    /// What leader arc `k` delivers at `stage` (q, q̇ into `oq`, `oqd`) and where it comes from.
    #[allow(clippy::too_many_arguments)]
    pub fn leader_arc(
        &self,
        st: &NetState,
        stage: Stage,
        k: usize,
        live: Live<'_>,
        leaders: &[LeaderTrajectory],
        oq: &mut [f64],
        oqd: &mut [f64],
    ) -> Delivery {
        let latest = st.history.latest();
        self.leader_state(st, stage, latest, k, live, leaders, oq, oqd);
        self.leader
            .get(k)
            .map_or(Delivery::Live, |a| self.delivery(a, stage, latest))
    }

    fn delivery(&self, a: &ArcChannel, stage: Stage, latest: Option<u64>) -> Delivery {
        match a.source(stage, latest) {
            Source::Live => Delivery::Live,
            Source::Frame(base, frac) => Delivery::Sent {
                at_secs: ((base as f64 + frac) * self.dt).max(0.0),
            },
            Source::Held => Delivery::Held,
        }
    }

    /// After a committing stage: record frame `stage.step` and renew what the receivers of arcs
    /// whose gates passed hold (from what they just received).
    pub fn commit(
        &self,
        st: &mut NetState,
        stage: Stage,
        live: Live<'_>,
        messages: &[f64],
        rec: &Received,
        rec_msg: &[f64],
    ) {
        if !stage.commit || stage.part != 0 {
            return;
        }
        st.history.push(stage.step, live.q, live.qd, messages);
        let (m, s, p) = (self.dim, self.stride, self.packet());
        for (k, a) in self.follower.iter().enumerate() {
            if a.gates.is_empty() || !a.passes(stage.step) {
                continue;
            }
            let h = &mut st.held_follower[a.slot * p..(a.slot + 1) * p];
            h[..m].copy_from_slice(&rec.fq[k * m..(k + 1) * m]);
            h[m..2 * m].copy_from_slice(&rec.fqd[k * m..(k + 1) * m]);
            h[2 * m..].copy_from_slice(&rec_msg[k * s..(k + 1) * s]);
        }
        for (k, a) in self.leader.iter().enumerate() {
            if a.gates.is_empty() || !a.passes(stage.step) {
                continue;
            }
            let h = &mut st.held_leader[a.slot * 2 * m..(a.slot + 1) * 2 * m];
            h[..m].copy_from_slice(&rec.lq[k * m..(k + 1) * m]);
            h[m..].copy_from_slice(&rec.lqd[k * m..(k + 1) * m]);
        }
    }
}

/// Copy `src` into `dst` (zeros where `src` is missing or short).
fn copy(dst: &mut [f64], src: Option<&[f64]>) {
    let src = src.unwrap_or(&[]);
    let k = dst.len().min(src.len());
    dst[..k].copy_from_slice(&src[..k]);
    dst[k..].fill(0.0);
}
