//! The controller's two rounds over a range of followers, for whatever law each one runs.
//!
//! Round 1: from its own state and its neighbours' (leaders' and followers') states, follower i
//! forms e1_i (eq. 3) and ė1_i, and its law says what it transmits. Round 2: from its own message,
//! its follower neighbours' messages and its internal state z_i, its law forms τ_i and ż_i. The
//! laws live in [`crate::sim::laws`]; nothing here reads a plant model or the disturbance.

// Index loops over the m coordinates mirror the equations; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

use super::graph::Topology;
use super::laws::{Errors, Inbox, Law, agent};
use super::network::Received;
use std::ops::Range;

/// Every per-follower signal of one controller evaluation (follower-major).
#[derive(Clone, Debug, Default)]
pub struct ControllerSignals {
    /// e1_i (eq. 3), F·m.
    pub e1: Vec<f64>,
    /// ė1_i, F·m.
    pub e1_dot: Vec<f64>,
    /// What each follower transmitted, F·`message_stride` (the paper's law: s_i then p_i).
    pub messages: Vec<f64>,
    /// Numbers per follower in `messages`.
    pub message_stride: usize,
    /// τ_i, F·m.
    pub tau: Vec<f64>,
    /// ż_i of each law's internal state (the paper's ν̇_i), laid out as Z.
    pub z_dot: Vec<f64>,
}

impl ControllerSignals {
    /// Buffers for `num_followers` followers of dimension `dim`, `message_stride` numbers
    /// transmitted per follower and `z_len` internal states in all.
    pub fn new(num_followers: usize, dim: usize, message_stride: usize, z_len: usize) -> Self {
        let z = vec![0.0; num_followers * dim];
        Self {
            e1: z.clone(),
            e1_dot: z.clone(),
            messages: vec![0.0; num_followers * message_stride],
            message_stride,
            tau: z,
            z_dot: vec![0.0; z_len],
        }
    }

    /// Follower i's message (empty if out of range).
    pub fn message(&self, i: usize) -> &[f64] {
        let s = self.message_stride;
        self.messages.get(i * s..(i + 1) * s).unwrap_or(&[])
    }
}

/// Numbers each follower must have room for in the message buffer (the largest law's message).
pub fn message_stride(laws: &[Law], dim: usize) -> usize {
    laws.iter().map(|l| l.message_dim(dim)).max().unwrap_or(0)
}

/// The states the controller reads: followers' q, q̇, z and leaders' q, q̇.
#[derive(Clone, Copy, Debug)]
pub struct NetworkState<'a> {
    /// Configuration dimension m.
    pub dim: usize,
    /// Followers' q (F·m).
    pub q: &'a [f64],
    /// Followers' q̇ (F·m).
    pub qd: &'a [f64],
    /// Followers' internal states, back to back (see [`crate::sim::layout::StateLayout`]).
    pub z: &'a [f64],
    /// Start of each follower's internal state in `z` (F + 1 entries).
    pub z_offsets: &'a [usize],
    /// Leaders' q (L·m).
    pub leader_q: &'a [f64],
    /// Leaders' q̇ (L·m).
    pub leader_qd: &'a [f64],
    /// What each arc delivered when channels delay, drop or sample (`None`: instant, read the
    /// senders' q, q̇ above).
    pub received: Option<&'a Received>,
}

/// Follower `range`'s part of round 1, each slice holding exactly those followers.
#[derive(Debug)]
pub struct MessagesMut<'a> {
    /// e1_i (`range.len()·m`).
    pub e1: &'a mut [f64],
    /// ė1_i (`range.len()·m`).
    pub e1_dot: &'a mut [f64],
    /// Messages (`range.len()·stride`).
    pub messages: &'a mut [f64],
}

/// Round 1's results for every follower, which round 2 reads.
#[derive(Clone, Copy, Debug)]
pub struct Round1<'a> {
    /// e1 (F·m).
    pub e1: &'a [f64],
    /// ė1 (F·m).
    pub e1_dot: &'a [f64],
    /// Messages (F·stride).
    pub messages: &'a [f64],
    /// Numbers per follower in `messages`.
    pub stride: usize,
    /// Messages as each follower arc delivered them (`None`: instant).
    pub received: Option<&'a [f64]>,
}

/// Follower `range`'s part of round 2, each slice holding exactly those followers.
#[derive(Debug)]
pub struct InputsMut<'a> {
    /// τ_i (`range.len()·m`).
    pub tau: &'a mut [f64],
    /// ż_i of those followers, back to back.
    pub z_dot: &'a mut [f64],
}

/// Evaluate both rounds for every follower. `laws.len()` must equal the number of followers.
pub fn evaluate(
    topology: &Topology,
    laws: &[Law],
    x: &NetworkState<'_>,
    out: &mut ControllerSignals,
) {
    let n = topology.num_followers().min(laws.len());
    let stride = out.message_stride;
    messages(
        topology,
        laws,
        x,
        0..n,
        stride,
        MessagesMut {
            e1: &mut out.e1,
            e1_dot: &mut out.e1_dot,
            messages: &mut out.messages,
        },
    );
    let r1 = Round1 {
        e1: &out.e1,
        e1_dot: &out.e1_dot,
        messages: &out.messages,
        stride,
        received: None,
    };
    inputs(
        topology,
        laws,
        x,
        &r1,
        0..n,
        InputsMut {
            tau: &mut out.tau,
            z_dot: &mut out.z_dot,
        },
    );
}

// The coordinate loops are compiled once per model dimension (1…6), so the m-vectors live in
// registers; the arithmetic and its order are the same for every m and every split of the
// followers into ranges, so a run's bits do not depend on how (or whether) it is parallelised.
macro_rules! by_dim {
    ($dim:expr, $f:ident::<M, $($ch:literal),*>($($arg:expr),*)) => {
        match $dim {
            1 => $f::<1, $($ch),*>($($arg),*),
            2 => $f::<2, $($ch),*>($($arg),*),
            3 => $f::<3, $($ch),*>($($arg),*),
            4 => $f::<4, $($ch),*>($($arg),*),
            5 => $f::<5, $($ch),*>($($arg),*),
            6 => $f::<6, $($ch),*>($($arg),*),
            _ => {}
        }
    };
}

// A round as a public function that runs its body compiled for AVX2 where the CPU has it, and as
// compiled for the baseline otherwise. With AVX2 an AUV's 6-vectors take one 4-wide and one 2-wide
// operation instead of three 2-wide ones; the IEEE operations and their order are the same (AVX2
// brings no FMA), so the bits do not depend on the CPU.
macro_rules! avx2_where_present {
    ($(#[$doc:meta])* pub fn $name:ident, $avx2:ident ($($arg:ident: $ty:ty),*) $body:block) => {
        $(#[$doc])*
        pub fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above).
                return unsafe { $avx2($($arg),*) };
            }
            $body
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2($($arg: $ty),*) $body
    };
}

avx2_where_present! {
    /// Round 1 for the followers in `range`: e1 (eq. 3), ė1 and each law's message (`stride`
    /// numbers per follower).
    pub fn messages, messages_avx2(
        topology: &Topology,
        laws: &[Law],
        x: &NetworkState<'_>,
        range: Range<usize>,
        stride: usize,
        out: MessagesMut<'_>
    ) {
        // Instant channels (every preset's default) get a loop of their own, the channel branch
        // compiled out of it.
        // Large networks get a third, which prefetches far senders' states.
        if x.received.is_some() {
            by_dim!(
                x.dim,
                messages_fixed::<M, true, false>(topology, laws, x, range, stride, out)
            );
        } else if topology.far_arcs().is_empty() {
            by_dim!(
                x.dim,
                messages_fixed::<M, false, false>(topology, laws, x, range, stride, out)
            );
        } else {
            by_dim!(
                x.dim,
                messages_fixed::<M, false, true>(topology, laws, x, range, stride, out)
            );
        }
    }
}

avx2_where_present! {
    /// Round 2 for the followers in `range`: τ_i and ż_i from own and follower neighbours'
    /// messages.
    pub fn inputs, inputs_avx2(
        topology: &Topology,
        laws: &[Law],
        x: &NetworkState<'_>,
        r1: &Round1<'_>,
        range: Range<usize>,
        out: InputsMut<'_>
    ) {
        if r1.received.is_some() {
            by_dim!(
                x.dim,
                inputs_fixed::<M, true, false>(topology, laws, x, r1, range, out)
            );
        } else if topology.far_arcs().is_empty() {
            by_dim!(
                x.dim,
                inputs_fixed::<M, false, false>(topology, laws, x, r1, range, out)
            );
        } else {
            by_dim!(
                x.dim,
                inputs_fixed::<M, false, true>(topology, laws, x, r1, range, out)
            );
        }
    }
}

/// How many followers ahead the rounds prefetch far senders' data: a miss to DRAM takes about
/// as long as a few followers' arithmetic.
const PREFETCH_AHEAD: usize = 16;

/// A walk over the far arcs ([`Topology::far_arcs`]) a few followers ahead of a round. perf of
/// 100,000 point masses put about half of round 1's samples on loads of the q_j, q̇_j of
/// neighbours across the graph (the swarm's random chords), each a miss the loop waited for.
struct FarAhead<'a> {
    far: &'a [(u32, u32)],
    next: usize,
}

impl<'a> FarAhead<'a> {
    /// From the round's first follower `start` (`on`: false leaves the walk empty; channels read
    /// their arcs in arc order, small networks are in cache).
    #[inline(always)]
    fn new(topology: &'a Topology, start: usize, on: bool) -> Self {
        let far = if on { topology.far_arcs() } else { &[] };
        let next = far.partition_point(|&(r, _)| (r as usize) < start + PREFETCH_AHEAD);
        Self { far, next }
    }

    /// Call `f(j)` for every far sender of follower `i + PREFETCH_AHEAD`.
    #[inline(always)]
    fn senders_of(&mut self, i: usize, mut f: impl FnMut(usize)) {
        while let Some(&(r, j)) = self.far.get(self.next)
            && r as usize <= i + PREFETCH_AHEAD
        {
            f(j as usize);
            self.next += 1;
        }
    }
}

/// Ask the CPU to start loading `data[at..at + len]` into cache: a hint with no effect on any
/// value (and none at all off x86-64).
#[inline(always)]
fn prefetch(data: &[f64], at: usize, len: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(v) = data.get(at..at + len) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let (first, last) = (v.as_ptr(), v.as_ptr().wrapping_add(len.saturating_sub(1)));
        // SAFETY: SSE is part of every x86-64 CPU, and a prefetch of an address inside `data`
        // reads no value and cannot fault.
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(first.cast());
            _mm_prefetch::<_MM_HINT_T0>(last.cast());
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (data, at, len);
}

/// e1_i and ė1_i (eqs. 3–4) from follower i's and its neighbours' states (as its channels
/// deliver them).
#[inline(always)]
pub fn errors<const M: usize>(topology: &Topology, x: &NetworkState<'_>, i: usize) -> Errors<M> {
    match x.received {
        None => errors_from::<M>(
            topology,
            x,
            i,
            |_, j| (agent::<M>(x.q, j), agent::<M>(x.qd, j)),
            |_, l| (agent::<M>(x.leader_q, l), agent::<M>(x.leader_qd, l)),
        ),
        Some(r) => {
            let (f0, l0) = (topology.follower_arc_start(i), topology.leader_arc_start(i));
            errors_from::<M>(
                topology,
                x,
                i,
                |k, _| (agent::<M>(&r.fq, f0 + k), agent::<M>(&r.fqd, f0 + k)),
                |k, _| (agent::<M>(&r.lq, l0 + k), agent::<M>(&r.lqd, l0 + k)),
            )
        }
    }
}

/// The sums of eqs. (3)–(4), the neighbours' values given by arc number and sender.
#[inline(always)]
pub(crate) fn errors_from<const M: usize>(
    topology: &Topology,
    x: &NetworkState<'_>,
    i: usize,
    follower: impl Fn(usize, usize) -> ([f64; M], [f64; M]),
    leader: impl Fn(usize, usize) -> ([f64; M], [f64; M]),
) -> Errors<M> {
    let (qi, qdi) = (agent::<M>(x.q, i), agent::<M>(x.qd, i));
    let mut e1 = [0.0; M];
    let mut e1d = [0.0; M];
    for (k, &(j, w)) in topology.follower_neighbors(i).iter().enumerate() {
        let (qj, qdj) = follower(k, j);
        for k in 0..M {
            e1[k] += w * (qi[k] - qj[k]);
            e1d[k] += w * (qdi[k] - qdj[k]);
        }
    }
    for (k, &(l, w)) in topology.leader_neighbors(i).iter().enumerate() {
        let (ql, qdl) = leader(k, l);
        for k in 0..M {
            e1[k] += w * (qi[k] - ql[k]);
            e1d[k] += w * (qdi[k] - qdl[k]);
        }
    }
    Errors { e1, e1_dot: e1d }
}

#[inline(always)]
fn messages_fixed<const M: usize, const CHANNELS: bool, const FAR: bool>(
    topology: &Topology,
    laws: &[Law],
    x: &NetworkState<'_>,
    range: Range<usize>,
    stride: usize,
    out: MessagesMut<'_>,
) {
    let Some(laws) = laws.get(range.clone()) else {
        return;
    };
    // The range's own slices, walked in step with the followers (one bounds check each per
    // follower).
    let e1s = out.e1.as_chunks_mut::<M>().0.iter_mut();
    let e1_dots = out.e1_dot.as_chunks_mut::<M>().0.iter_mut();
    let mut messages_rest = out.messages;
    let mut ahead = FarAhead::new(topology, range.start, FAR);
    for (((i, law), e1), e1_dot) in range.zip(laws).zip(e1s).zip(e1_dots) {
        ahead.senders_of(i, |j| {
            prefetch(x.q, j * M, M);
            prefetch(x.qd, j * M, M);
        });
        let e = if CHANNELS {
            errors::<M>(topology, x, i)
        } else {
            errors_from::<M>(
                topology,
                x,
                i,
                |_, j| (agent::<M>(x.q, j), agent::<M>(x.qd, j)),
                |_, l| (agent::<M>(x.leader_q, l), agent::<M>(x.leader_qd, l)),
            )
        };
        *e1 = e.e1;
        *e1_dot = e.e1_dot;
        let rest = std::mem::take(&mut messages_rest);
        let (msg, rest) = rest.split_at_mut(stride.min(rest.len()));
        messages_rest = rest;
        law.transmit::<M>(&e, msg);
    }
}

#[inline(always)]
fn inputs_fixed<const M: usize, const CHANNELS: bool, const FAR: bool>(
    topology: &Topology,
    laws: &[Law],
    x: &NetworkState<'_>,
    r1: &Round1<'_>,
    range: Range<usize>,
    out: InputsMut<'_>,
) {
    let stride = r1.stride;
    let (e1, e1_dot) = (r1.e1.as_chunks::<M>().0, r1.e1_dot.as_chunks::<M>().0);
    // The range's own slices, walked in step with the followers: one bounds check per follower
    // for each, where indexing the whole buffers checks every access.
    let (Some(laws), Some(b), Some(z_offsets)) = (
        laws.get(range.clone()),
        topology.b().get(range.clone()),
        x.z_offsets.get(range.start..=range.end),
    ) else {
        return;
    };
    let taus = out.tau.as_chunks_mut::<M>().0.iter_mut();
    let mut z_dot_rest = out.z_dot;
    let mut ahead = FarAhead::new(topology, range.start, FAR);
    for ((((i, law), &b), z_range), tau_out) in
        range.zip(laws).zip(b).zip(z_offsets.windows(2)).zip(taus)
    {
        ahead.senders_of(i, |j| prefetch(r1.messages, j * stride, stride.min(2 * M)));
        let e = Errors {
            e1: e1.get(i).copied().unwrap_or([0.0; M]),
            e1_dot: e1_dot.get(i).copied().unwrap_or([0.0; M]),
        };
        let neighbours = topology.follower_neighbors(i);
        let inbox = Inbox {
            neighbours,
            messages: r1.messages,
            stride,
            b,
            received: r1.received.filter(|_| CHANNELS).map(|r| {
                let a = topology.follower_arc_start(i);
                r.get(a * stride..(a + neighbours.len()) * stride)
                    .unwrap_or(&[])
            }),
        };
        let own = inbox.message(i);
        let (za, zb) = (z_range[0], z_range[1]);
        let z = x.z.get(za..zb).unwrap_or(&[]);
        let rest = std::mem::take(&mut z_dot_rest);
        let (z_dot, rest) = rest.split_at_mut(zb.saturating_sub(za).min(rest.len()));
        z_dot_rest = rest;
        let mut tau = [0.0; M];
        law.input::<M>(&e, own, &inbox, z, &mut tau, z_dot);
        *tau_out = tau;
    }
}
