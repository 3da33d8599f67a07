//! The closed loop as an ODE: leaders in closed form, the controller's two rounds, the plants.

use super::{Failure, FailureKind, Scratch, System};
use crate::sim::actuator::Actuator;
use crate::sim::controller::{self, InputsMut, MessagesMut, NetworkState, Round1};
use crate::sim::current::CurrentSpec;
use crate::sim::disturbance::Disturbance;
use crate::sim::integrator::OdeSystem;
use crate::sim::lanes::{LANES, batches_pay};
use crate::sim::models::{DisturbanceLaw, MAX_DIM, Model, ModelLanes};
use crate::sim::network::{Live, NetState, Stage};
use crate::sim::parallel::{Slots, over_followers, parallel};
use std::ops::Range;

/// The leaders' states at `t` into the scratch (kept from the last call at the same `t`: they
/// are a function of `t` alone).
pub(super) fn fill_leaders(sys: &System, t: f64, scratch: &mut Scratch) {
    if scratch.leaders_at == Some(t.to_bits()) {
        return;
    }
    scratch.leaders_at = Some(t.to_bits());
    sys.leaders
        .eval_all(t, &mut scratch.leader_q, &mut scratch.leader_qd);
}

/// The closed loop as an ODE for the integrator, borrowing the fixed parts for one step.
pub(super) struct Plant<'a> {
    pub(super) sys: &'a System,
    pub(super) dist: &'a Disturbance,
    pub(super) scratch: &'a mut Scratch,
    /// The channels' state, when some arc is not instant.
    pub(super) net: Option<&'a mut NetState>,
    /// The step being taken: its index and start time, and dt.
    pub(super) step: u64,
    pub(super) t0: f64,
    pub(super) dt: f64,
}

impl OdeSystem for Plant<'_> {
    type Error = Failure;
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Failure> {
        // The integrator's stage times are t0, t0 + dt/2 (twice) and t0 + dt, computed as here.
        let part = if t == self.t0 {
            0
        } else if t == self.t0 + 0.5 * self.dt {
            1
        } else {
            2
        };
        let stage = Stage {
            step: self.step,
            part,
            commit: true,
        };
        let net = self.net.as_deref_mut().map(|n| (n, stage));
        rhs(self.sys, self.dist, t, x, dx, self.scratch, net)
    }

    fn threads(&self) -> bool {
        parallel(self.sys.models.len() * self.sys.dim)
    }
}

/// dx/dt at (t, x): q̇ → dq, the controller's rounds → dz, plants → dq̇.
///
/// Two passes over the followers, as the controller's two rounds: (1) every follower's e1, ė1 and
/// message; (2) every follower's τ_i, ż_i and then its plant's q̈_i. Each pass writes only its
/// followers' slots, so both run through [`over_followers`], on one thread or several.
pub(super) fn rhs(
    sys: &System,
    dist: &Disturbance,
    t: f64,
    x: &[f64],
    dx: &mut [f64],
    scratch: &mut Scratch,
    mut net: Option<(&mut NetState, Stage)>,
) -> Result<(), Failure> {
    let m = sys.dim;
    let nf = sys.models.len();
    let (q, qd, z) = sys.layout.split(x);
    fill_leaders(sys, t, scratch);
    let Scratch {
        signals: sig,
        leader_q,
        leader_qd,
        received,
        received_msg,
        disturbance_at: scratch_disturbance,
        ..
    } = scratch;
    let live = Live {
        q,
        qd,
        leader_q,
        leader_qd,
    };
    let channels = sys.channels.as_ref().zip(net.as_mut());
    if let Some((ch, (st, stage))) = &channels {
        ch.receive_states(st, *stage, live, sys.leaders.paths(), received);
    }
    let state = NetworkState {
        dim: m,
        q,
        qd,
        z,
        z_offsets: sys.layout.z_offsets(),
        leader_q,
        leader_qd,
        received: channels.is_some().then_some(&*received),
    };
    let (dq, dqd, dz, da) = sys.layout.split4_mut(dx);
    let actuator_state = sys.layout.split4(x).3;
    let stage = match scratch_disturbance {
        Some((at, law)) if *at == t.to_bits() => *law,
        _ => {
            let law = dist.stage(t);
            *scratch_disturbance = Some((t.to_bits(), law));
            law
        }
    };
    let stride = sig.message_stride;
    let threads = parallel(nf * m);
    let _ = over_followers::<std::convert::Infallible, 4>(
        nf,
        threads,
        [
            (dq, Slots::Stride(m)),
            (&mut sig.e1, Slots::Stride(m)),
            (&mut sig.e1_dot, Slots::Stride(m)),
            (&mut sig.messages, Slots::Stride(stride)),
        ],
        |range, [dq, e1, e1_dot, messages]| {
            // q̇ → dq here, so that this copy too is spread over the threads.
            if let Some(own) = qd.get(range.start * m..range.end * m)
                && own.len() == dq.len()
            {
                dq.copy_from_slice(own);
            }
            let out = MessagesMut {
                e1,
                e1_dot,
                messages,
            };
            controller::messages(&sys.topology, &sys.laws, &state, range, stride, out);
            Ok(())
        },
    );
    if let Some((ch, (st, stage))) = &channels {
        ch.receive_messages(st, *stage, &sig.messages, received_msg);
    }
    let r1 = Round1 {
        e1: &sig.e1,
        e1_dot: &sig.e1_dot,
        messages: &sig.messages,
        stride,
        received: channels.is_some().then_some(&received_msg[..]),
    };
    let result = over_followers(
        nf,
        threads,
        [
            (&mut sig.tau, Slots::Stride(m)),
            (dz, Slots::Offsets(sys.layout.z_offsets())),
            (dqd, Slots::Stride(m)),
            (da, Slots::Offsets(sys.layout.a_offsets())),
        ],
        |range, [tau, z_dot, qdd, a_dot]| {
            controller::inputs(
                &sys.topology,
                &sys.laws,
                &state,
                &r1,
                range.clone(),
                InputsMut { tau, z_dot },
            );
            let acts = Actuation {
                state: actuator_state,
                state_dot: a_dot,
            };
            plants(sys, dist, &stage, t, &state, range, tau, qdd, acts)
        },
    );
    if let Some((ch, (st, stage))) = channels {
        ch.commit(st, *stage, live, &sig.messages, received, received_msg);
    }
    result
}

/// The actuators' lag states (all of A) and their derivatives (just the followers of one range).
struct Actuation<'a> {
    state: &'a [f64],
    state_dot: &'a mut [f64],
}

/// The batches of [`LANES`] followers whose plants are evaluated together: followers `4k … 4k + 3`
/// when their models have a batched form and none has an actuator or a current (none at all
/// where batches do not pay, see [`batches_pay`], or where no batch has one).
pub(super) fn batches(
    models: &[Model],
    actuators: &[Option<Actuator>],
    currents: &[Option<CurrentSpec>],
) -> Vec<Option<ModelLanes>> {
    if !batches_pay() {
        return Vec::new();
    }
    let lanes: Vec<_> = models
        .chunks_exact(LANES)
        .enumerate()
        .map(|(k, batch)| {
            let plain = (LANES * k..LANES * (k + 1)).all(|i| {
                matches!(actuators.get(i), None | Some(None))
                    && matches!(currents.get(i), None | Some(None))
            });
            plain.then(|| ModelLanes::of(batch)).flatten()
        })
        .collect();
    // None at all: an empty list, so that `plants` takes its one-by-one loop.
    if lanes.iter().all(Option::is_none) {
        return Vec::new();
    }
    lanes
}

/// q̈ of the followers in `range` from their τ (`tau`, `qdd`: just those followers, range.len()·m).
#[allow(clippy::too_many_arguments)]
#[inline]
fn plants(
    sys: &System,
    dist: &Disturbance,
    stage: &DisturbanceLaw,
    t: f64,
    state: &NetworkState<'_>,
    range: Range<usize>,
    tau: &[f64],
    qdd: &mut [f64],
    mut acts: Actuation<'_>,
) -> Result<(), Failure> {
    let m = sys.dim;
    let i0 = range.start;
    let a0 = sys.layout.a_offsets().get(i0).copied().unwrap_or(0);
    let mut applied = [0.0; MAX_DIM];
    // One law for the range, made each follower's in turn (a copy per follower cost ~30
    // instructions of a point mass's ~150).
    let mut law = *stage;
    let mut i = range.start;
    while i < range.end {
        if i.is_multiple_of(LANES)
            && i + LANES <= range.end
            && let Some(Some(batch)) = sys.lanes.get(i / LANES)
        {
            let (all, local) = (i * m..(i + LANES) * m, (i - i0) * m..(i - i0 + LANES) * m);
            let laws = std::array::from_fn(|l| dist.for_follower(stage, i + l));
            if let (Some(q), Some(qd), Some(tau), Some(qdd)) = (
                state.q.get(all.clone()),
                state.qd.get(all),
                tau.get(local.clone()),
                qdd.get_mut(local),
            ) && batch.accelerations(q, qd, tau, &laws, qdd)
            {
                i += LANES;
                continue;
            }
        }
        for i in i..(i + LANES - i % LANES).min(range.end) {
            plant(
                sys,
                dist,
                stage,
                t,
                state,
                i,
                i0,
                a0,
                tau,
                qdd,
                &mut acts,
                &mut applied,
                &mut law,
            )?;
        }
        i += LANES - i % LANES;
    }
    Ok(())
}

/// q̈ of follower `i` alone (`tau`, `qdd`: the range's, which starts at follower `i0`, whose
/// actuator states start at `a0`; `law`: the stage's disturbance law, made follower `i`'s here).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn plant(
    sys: &System,
    dist: &Disturbance,
    stage: &DisturbanceLaw,
    t: f64,
    state: &NetworkState<'_>,
    i: usize,
    i0: usize,
    a0: usize,
    tau: &[f64],
    qdd: &mut [f64],
    acts: &mut Actuation<'_>,
    applied: &mut [f64; MAX_DIM],
    law: &mut DisturbanceLaw,
) -> Result<(), Failure> {
    let m = sys.dim;
    let (Some(model), Some(q), Some(qd)) = (
        sys.models.get(i),
        state.q.get(i * m..(i + 1) * m),
        state.qd.get(i * m..(i + 1) * m),
    ) else {
        return Ok(());
    };
    let local = (i - i0) * m..(i - i0 + 1) * m;
    let (Some(tau), Some(qdd)) = (tau.get(local.clone()), qdd.get_mut(local)) else {
        return Ok(());
    };
    // The actuator (if any) turns the law's command into the delivered τ and its lag's ż.
    let tau = match sys.actuators.get(i) {
        Some(Some(act)) => {
            let (r, applied) = (sys.layout.a_of(i), &mut applied[..m]);
            let local = r.start - a0..r.end - a0;
            let state = acts.state.get(r).unwrap_or(&[]);
            let mut none = [0.0; 0];
            let state_dot = match acts.state_dot.get_mut(local) {
                Some(s) => s,
                None => &mut none[..],
            };
            act.apply(tau, state, applied, state_dot);
            &*applied
        }
        _ => tau,
    };
    dist.set_follower_part(law, i);
    law.current = match sys.currents.get(i) {
        Some(Some(current)) => Some(current.at(t)),
        _ => stage.current,
    };
    model
        .acceleration(q, qd, tau, law, qdd)
        .map_err(|source| Failure {
            t_secs: t,
            follower: i,
            kind: FailureKind::Model(source),
        })
}
