//! The running simulation: the state `x = [Q, Q̇, Z]` (see [`StateLayout`]), one fixed RK4 step at a time.
//!
//! Each right-hand-side evaluation: leaders in closed form → the controller's two rounds, each
//! follower running its own law (one hop, model-free) → each plant's q̈ from τ − d. One
//! right-hand side over a range of followers serves both the sequential path and, natively with
//! the `parallel` feature, the rayon path for large networks. The app drives `step()` a few times
//! per frame; the CLI in a loop. Laws and edges can be replaced between steps without touching
//! the integrated state.

mod checks;
mod closed_loop;
mod edit;

use self::checks::closest_guard;
use self::closed_loop::{Plant, fill_leaders, rhs};
use super::actuator::Actuator;
use super::breakdown::{self, Breakdown};
use super::controller::{self, ControllerSignals, NetworkState};
use super::current::CurrentSpec;
use super::disturbance::{Disturbance, DisturbanceRng};
use super::graph::Topology;
use super::integrator::Rk4;
use super::laws::Law;
use super::layout::StateLayout;
use super::leaders::LeaderPaths;
use super::models::{DisturbanceLaw, Guard, MAX_DIM, Model, ModelError, ModelLanes};
use super::network::schedule::Schedule;
use super::network::{Channels, Live, NetState, NetworkSpec, Received, Stage};
use super::scenario::Scenario;
use super::validate::{self, Report};
use nalgebra::DMatrix;

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A state became NaN or infinite.
    #[error(
        "the run diverged at t = {t_secs:.4} s: follower {follower}'s {what} (try a smaller dt_secs or smaller gains)"
    )]
    Diverged {
        /// Simulated time [s].
        t_secs: f64,
        /// Follower name.
        follower: String,
        /// Follower index (0-based).
        index: usize,
        /// What happened to which part of its state, e.g. "velocity q̇ is not finite".
        what: &'static str,
    },
    /// A plant could not be evaluated (e.g. the AUV reached pitch ±90°).
    #[error("the run stopped at t = {t_secs:.4} s: follower {follower}: {source}")]
    Model {
        /// Simulated time [s].
        t_secs: f64,
        /// Follower name.
        follower: String,
        /// Follower index (0-based).
        index: usize,
        /// The plant's error.
        source: ModelError,
    },
}

/// A failed step as the stepper sees it: follower indices only; [`Simulation::step`] names them.
#[derive(Clone, Debug, PartialEq)]
struct Failure {
    t_secs: f64,
    follower: usize,
    kind: FailureKind,
}

#[derive(Clone, Debug, PartialEq)]
enum FailureKind {
    Diverged(&'static str),
    Model(ModelError),
}

/// Everything needed to resume a run exactly: step count, state and random generator.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Steps taken; t = step_index · dt.
    pub step_index: u64,
    /// `[Q, Q̇, Z]`.
    pub x: Vec<f64>,
    /// The disturbance generator's state after the last step.
    pub rng: DisturbanceRng,
    /// What the channels hold: the delay history and held messages (empty for instant channels;
    /// `None`: not kept, so a run with non-instant channels cannot resume exactly from here).
    pub network: Option<NetState>,
}

/// The parts of the system that stay fixed during a step.
#[derive(Clone, Debug)]
struct System {
    dim: usize,
    models: Vec<Model>,
    leaders: LeaderPaths,
    /// The graph in effect now: `base_topology` with the edges the schedule has switched off at weight 0.
    topology: Topology,
    /// Every edge up.
    base_topology: Topology,
    /// Each edge's down intervals.
    schedule: Schedule,
    /// Each scenario edge's channel.
    channel_specs: Vec<NetworkSpec>,
    /// The compiled channels (`None`: every arc instant, no channel code runs).
    channels: Option<Channels>,
    /// Seed of the loss streams (the scenario's).
    seed: u64,
    laws: Vec<Law>,
    layout: StateLayout,
    /// The ocean current each follower feels (`None`: still water).
    currents: Vec<Option<CurrentSpec>>,
    /// Each follower's actuator between law and plant (`None`: τ = τ_cmd).
    actuators: Vec<Option<Actuator>>,
    /// Followers `4k … 4k + 3` evaluated together (`Some`), when their models batch and none of
    /// them has an actuator or a current.
    lanes: Vec<Option<ModelLanes>>,
}

/// Per-evaluation buffers.
#[derive(Clone, Debug)]
struct Scratch {
    signals: ControllerSignals,
    leader_q: Vec<f64>,
    leader_qd: Vec<f64>,
    /// The time (its bits) whose leader states `leader_q`, `leader_qd` hold: RK4's two middle
    /// stages share theirs, and its last stage's is usually the next step's first.
    leaders_at: Option<u64>,
    /// The disturbance's follower-independent part at a time (its bits), shared alike.
    disturbance_at: Option<(u64, DisturbanceLaw)>,
    /// States and messages as the channels deliver them (empty for instant channels).
    received: Received,
    received_msg: Vec<f64>,
}

impl Scratch {
    fn new(sys: &System) -> Self {
        let (nf, nl, m) = (sys.models.len(), sys.leaders.len(), sys.dim);
        Self {
            signals: ControllerSignals::new(
                nf,
                m,
                controller::message_stride(&sys.laws, m),
                sys.layout.z_len(),
            ),
            leader_q: vec![0.0; nl * m],
            leader_qd: vec![0.0; nl * m],
            leaders_at: None,
            disturbance_at: None,
            received: Received::default(),
            received_msg: Vec::new(),
        }
        .with_channels(sys.channels.as_ref())
    }

    fn with_channels(mut self, channels: Option<&Channels>) -> Self {
        if let Some(c) = channels {
            (self.received, self.received_msg) = c.received();
        }
        self
    }
}

/// A running containment simulation.
#[derive(Clone, Debug)]
pub struct Simulation {
    scenario: Scenario,
    sys: System,
    disturbance: Disturbance,
    dt: f64,
    step_index: u64,
    x: Vec<f64>,
    rk4: Rk4,
    x_stage: Vec<f64>,
    scratch: Scratch,
    /// Lemma 1 weights W (F×L), recomputed when the topology changes.
    weights: DMatrix<f64>,
    warnings: Vec<validate::Issue>,
    /// What the channels hold (see [`NetState`]).
    net: NetState,
    /// Which edges the schedule has switched off now.
    down: Vec<bool>,
}

impl Simulation {
    /// Validate `scenario` and set up the run at t = 0.
    pub fn new(scenario: &Scenario) -> Result<Self, Report> {
        let c = validate::compile(scenario)?;
        let (nf, m) = (c.models.len(), c.dim);
        let actuator_dims: Vec<usize> = c
            .actuators
            .iter()
            .map(|a| a.as_ref().map_or(0, Actuator::state_dim))
            .collect();
        let layout = StateLayout::new(&c.laws, m).with_actuator_dims(&actuator_dims);
        let mut x = vec![0.0; layout.len()];
        x[layout.q()].copy_from_slice(&c.q0);
        x[layout.qd()].copy_from_slice(&c.qd0);
        let channels = Channels::compile(
            &c.topology,
            &c.channels,
            scenario.integration.dt_secs,
            scenario.seed,
            m,
            controller::message_stride(&c.laws, m),
        );
        let lanes = closed_loop::batches(&c.models, &c.actuators, &c.currents);
        let sys = System {
            dim: m,
            models: c.models,
            leaders: LeaderPaths::new(c.leaders, m),
            topology: c.topology.clone(),
            base_topology: c.topology,
            schedule: c.schedule,
            channel_specs: c.channels,
            channels,
            seed: scenario.seed,
            laws: c.laws,
            layout,
            lanes,
            currents: c.currents,
            actuators: c.actuators,
        };
        let mut sim = Self {
            scenario: scenario.clone(),
            disturbance: Disturbance::new(scenario.disturbance.clone(), nf, scenario.seed),
            dt: scenario.integration.dt_secs,
            step_index: 0,
            rk4: Rk4::new(sys.layout.len()),
            x_stage: vec![0.0; sys.layout.len()],
            x,
            scratch: Scratch::new(&sys),
            sys,
            // Validation already solved for Lemma 1's weights (and checked them finite).
            weights: c.equilibrium_weights,
            warnings: c.warnings,
            net: NetState::default(),
            down: vec![false; scenario.edges.len()],
        };
        sim.apply_schedule();
        // Each law picks its z_i(0) from τ_i evaluated with z = 0 (the paper: ν(0) = 0 or −τ(0)).
        // At t = 0 every channel delivers the senders' initial values, so this instant evaluation
        // is also what the channels start from.
        sim.evaluate_instant();
        sim.start_channels(None);
        let z_part = sim.sys.layout.z();
        let (z_all, tau) = (&mut sim.x[z_part], &sim.scratch.signals.tau);
        for (i, law) in sim.sys.laws.iter().enumerate() {
            let zr = sim.sys.layout.z_of(i);
            if let (Some(z), Some(t)) = (z_all.get_mut(zr), tau.get(i * m..(i + 1) * m)) {
                law.initial_internal(t, z);
            }
        }
        Ok(sim)
    }

    /// The scenario as currently configured (including live law and topology edits).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Warnings found when the scenario (or the last edit) was validated.
    pub fn warnings(&self) -> &[validate::Issue] {
        &self.warnings
    }

    /// Configuration dimension m.
    pub fn dim(&self) -> usize {
        self.sys.dim
    }

    /// Number of followers F.
    pub fn num_followers(&self) -> usize {
        self.sys.models.len()
    }

    /// Number of leaders L.
    pub fn num_leaders(&self) -> usize {
        self.sys.leaders.len()
    }

    /// Simulated time [s], exactly `step_index · dt`.
    pub fn time_secs(&self) -> f64 {
        self.step_index as f64 * self.dt
    }

    /// Steps taken since t = 0.
    pub fn step_index(&self) -> u64 {
        self.step_index
    }

    /// Step size [s].
    pub fn dt_secs(&self) -> f64 {
        self.dt
    }

    /// The graph in use.
    pub fn topology(&self) -> &Topology {
        &self.sys.topology
    }

    /// The follower plants (for drawing and inspection; the controller never sees them).
    pub fn models(&self) -> &[Model] {
        &self.sys.models
    }

    /// The compiled law of each follower.
    pub fn laws(&self) -> &[Law] {
        &self.sys.laws
    }

    /// Where each follower's numbers live in [`Self::state`].
    pub fn layout(&self) -> &StateLayout {
        &self.sys.layout
    }

    /// Lemma 1 weights W = −L_B⁻¹ L_L (F×L).
    pub fn equilibrium_weights(&self) -> &DMatrix<f64> {
        &self.weights
    }

    /// The full state `[Q, Q̇, Z]`.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Follower `i`'s q (empty if out of range).
    pub fn follower_q(&self, i: usize) -> &[f64] {
        let m = self.sys.dim;
        self.x.get(i * m..(i + 1) * m).unwrap_or(&[])
    }

    /// Follower `i`'s q̇.
    pub fn follower_qd(&self, i: usize) -> &[f64] {
        let (m, n) = (self.sys.dim, self.num_followers());
        self.x.get((n + i) * m..(n + i + 1) * m).unwrap_or(&[])
    }

    /// Each follower's actuator (`None`: the law's τ reaches the plant unchanged).
    pub fn actuators(&self) -> &[Option<Actuator>] {
        &self.sys.actuators
    }

    /// Follower `i`'s actuator lag state (the delivered τ; empty without a lag).
    pub fn follower_actuator_state(&self, i: usize) -> &[f64] {
        let (_, _, _, a) = self.sys.layout.split4(&self.x);
        a.get(self.sys.layout.a_of(i)).unwrap_or(&[])
    }

    /// The commanded τ (the laws' output, F·m) and the τ the actuators deliver to the plants at the
    /// current state (the same numbers for followers without an actuator).
    pub fn commanded_and_applied_effort(&mut self) -> (Vec<f64>, Vec<f64>) {
        self.evaluate_controller();
        let m = self.sys.dim;
        let cmd = self.scratch.signals.tau.clone();
        let mut applied = cmd.clone();
        let mut scratch = [0.0; MAX_DIM];
        for (i, act) in self.sys.actuators.iter().enumerate() {
            let (Some(act), Some(c), Some(out)) = (
                act,
                cmd.get(i * m..(i + 1) * m),
                applied.get_mut(i * m..(i + 1) * m),
            ) else {
                continue;
            };
            let state = {
                let (_, _, _, a) = self.sys.layout.split4(&self.x);
                a.get(self.sys.layout.a_of(i)).unwrap_or(&[])
            };
            act.apply(c, state, out, &mut scratch[..m]);
        }
        (cmd, applied)
    }

    /// Follower `i`'s law-internal state (the paper's ν_i; empty for a static law).
    pub fn follower_internal(&self, i: usize) -> &[f64] {
        let (_, _, z) = self.sys.layout.split(&self.x);
        z.get(self.sys.layout.z_of(i)).unwrap_or(&[])
    }

    /// Leaders' q and q̇ at time `t` (L·m each).
    pub fn leader_states(&self, t_secs: f64) -> (Vec<f64>, Vec<f64>) {
        let m = self.sys.dim;
        let mut q = vec![0.0; self.num_leaders() * m];
        let mut qd = q.clone();
        self.sys.leaders.eval_all(t_secs, &mut q, &mut qd);
        (q, qd)
    }

    /// Equilibrium points q_d,i = Σ_l W_il q_l (F·m) for leader positions `leader_q` (L·m).
    pub fn equilibrium(&self, leader_q: &[f64]) -> Vec<f64> {
        let (m, nf, nl) = (self.sys.dim, self.num_followers(), self.num_leaders());
        let mut qd = vec![0.0; nf * m];
        for i in 0..nf {
            for l in 0..nl {
                let w = self.weights[(i, l)];
                for k in 0..m {
                    qd[i * m + k] += w * leader_q[l * m + k];
                }
            }
        }
        qd
    }

    /// The controller's signals (e1, messages, τ, ż) at the current state.
    pub fn controller_signals(&mut self) -> &ControllerSignals {
        self.evaluate_controller();
        &self.scratch.signals
    }

    /// Follower `i`'s controller evaluation at the current state written out term by term (what
    /// it hears from each neighbour, e1, ė1, its law's terms, τ, ż), as [`Self::controller_signals`]
    /// would compute it, but for that follower and its neighbourhood only (`None`: no such follower).
    pub fn follower_breakdown(&self, i: usize) -> Option<Breakdown> {
        let t = self.time_secs();
        let (leader_q, leader_qd) = self.leader_states(t);
        let (q, qd, z) = self.sys.layout.split(&self.x);
        let inputs = breakdown::Inputs {
            topology: &self.sys.topology,
            laws: &self.sys.laws,
            state: NetworkState {
                dim: self.sys.dim,
                q,
                qd,
                z,
                z_offsets: self.sys.layout.z_offsets(),
                leader_q: &leader_q,
                leader_qd: &leader_qd,
                received: None,
            },
            channels: self.sys.channels.as_ref().map(|c| breakdown::ChannelView {
                channels: c,
                state: &self.net,
                stage: Stage {
                    step: self.step_index,
                    part: 0,
                    commit: false,
                },
                leaders: self.sys.leaders.paths(),
            }),
            channel_specs: &self.sys.channel_specs,
            stride: self.scratch.signals.message_stride,
            t_secs: t,
        };
        breakdown::evaluate(&inputs, i)
    }

    /// Both rounds at the current state, as the first stage of the next step would see them
    /// (through the channels, without recording anything).
    fn evaluate_controller(&mut self) {
        if self.sys.channels.is_none() {
            return self.evaluate_instant();
        }
        let stage = Stage {
            step: self.step_index,
            part: 0,
            commit: false,
        };
        let t = self.time_secs();
        // The right-hand side's own code path; its ż and q̈ go to `x_stage`, which the next step
        // overwrites before reading. A model error here only means the plant cannot be
        // evaluated; the signals are still the controller's.
        let _ = rhs(
            &self.sys,
            &self.disturbance,
            t,
            &self.x,
            &mut self.x_stage,
            &mut self.scratch,
            Some((&mut self.net, stage)),
        );
        // The right-hand side writes ż into the state derivative, not into the signals.
        let z = self.sys.layout.z();
        if let Some(z_dot) = self.x_stage.get(z) {
            self.scratch.signals.z_dot.copy_from_slice(z_dot);
        }
    }

    /// Both rounds at the current state with instant channels.
    fn evaluate_instant(&mut self) {
        let t = self.time_secs();
        fill_leaders(&self.sys, t, &mut self.scratch);
        let (q, qd, z) = self.sys.layout.split(&self.x);
        let state = NetworkState {
            dim: self.sys.dim,
            q,
            qd,
            z,
            z_offsets: self.sys.layout.z_offsets(),
            leader_q: &self.scratch.leader_q,
            leader_qd: &self.scratch.leader_qd,
            received: None,
        };
        controller::evaluate(
            &self.sys.topology,
            &self.sys.laws,
            &state,
            &mut self.scratch.signals,
        );
    }

    /// (Re)start the channels from an instant evaluation at the current state: frame `step`
    /// recorded and every receiver holding the live value; `previous` keeps its history (an edit).
    fn start_channels(&mut self, previous: Option<&NetState>) {
        let Some(ch) = &self.sys.channels else {
            self.net = NetState::default();
            return;
        };
        let (q, qd, _) = self.sys.layout.split(&self.x);
        let live = Live {
            q,
            qd,
            leader_q: &self.scratch.leader_q,
            leader_qd: &self.scratch.leader_qd,
        };
        self.net = ch.start(
            previous,
            self.step_index,
            live,
            &self.scratch.signals.messages,
        );
    }

    /// Switch the schedule's edges off or on for the current step instant; the graph and Lemma
    /// 1's weights follow (kept as they were if an interval breaks Assumption 5: validation warned).
    fn apply_schedule(&mut self) {
        if self.sys.schedule.is_empty() {
            return;
        }
        let t = self.time_secs();
        let schedule = &self.sys.schedule;
        if (0..self.down.len()).all(|e| schedule.is_down(e, t) == self.down[e]) {
            return;
        }
        let down = schedule.down_at(t);
        self.sys.topology = self
            .sys
            .base_topology
            .with_edges_down(|e| down.get(e).copied().unwrap_or(false));
        if let Some(w) = self.sys.topology.equilibrium_weights() {
            self.weights = w;
        }
        self.down = down;
    }

    /// Advance one RK4 step of `dt`. On error the state is left at the start of the failed step.
    pub fn step(&mut self) -> Result<(), SimError> {
        let t = self.time_secs();
        self.step_inner().map_err(|f| {
            let f = match &f.kind {
                FailureKind::Model(e) if e.is_singularity() => f,
                // A follower close to a coordinate singularity (an AUV near pitch ±90°: M* =
                // J⁻ᵀMJ⁻¹ is so stiff that the step overflows, or a neighbour's stage state goes
                // wild, before its pitch reaches the guard band) is named as the cause rather
                // than a generic divergence elsewhere.
                _ => match closest_guard(&self.sys, &self.x, Guard::Blame) {
                    Some((i, source)) => Failure {
                        t_secs: t,
                        follower: i,
                        kind: FailureKind::Model(source),
                    },
                    None => f,
                },
            };
            let (follower, index) = (self.follower_name(f.follower), f.follower);
            match f.kind {
                FailureKind::Diverged(what) => SimError::Diverged {
                    t_secs: f.t_secs,
                    follower,
                    index,
                    what,
                },
                FailureKind::Model(source) => SimError::Model {
                    t_secs: f.t_secs,
                    follower,
                    index,
                    source,
                },
            }
        })
    }

    fn step_inner(&mut self) -> Result<(), Failure> {
        self.apply_schedule();
        let t = self.time_secs();
        self.disturbance.begin_step();
        let mut plant = Plant {
            sys: &self.sys,
            dist: &self.disturbance,
            scratch: &mut self.scratch,
            net: self.sys.channels.as_ref().map(|_| &mut self.net),
            step: self.step_index,
            t0: t,
            dt: self.dt,
        };
        self.rk4
            .step(&mut plant, t, self.dt, &self.x, &mut self.x_stage)?;
        if let Some(failure) = checks::after_step(&self.sys, &self.x_stage, t + self.dt) {
            return Err(failure);
        }
        std::mem::swap(&mut self.x, &mut self.x_stage);
        self.step_index += 1;
        Ok(())
    }

    fn follower_name(&self, i: usize) -> String {
        self.scenario
            .followers
            .get(i)
            .map_or_else(|| format!("#{i}"), |f| f.name.clone())
    }

    /// The state needed to come back to this instant exactly.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            step_index: self.step_index,
            x: self.x.clone(),
            rng: self.disturbance.rng().clone(),
            network: Some(self.net.clone()),
        }
    }

    /// Return to a snapshot taken from this simulation (laws and topology stay as they are now).
    /// A snapshot of another state layout is refused.
    pub fn restore(&mut self, snap: &Snapshot) -> bool {
        if !self.can_restore(snap) {
            return false;
        }
        self.x.copy_from_slice(&snap.x);
        self.step_index = snap.step_index;
        self.disturbance.set_rng(snap.rng.clone());
        self.apply_schedule();
        // A snapshot taken under other channels (an edit since) restarts them from here.
        if let Some(net) = snap
            .network
            .as_ref()
            .filter(|_| self.sys.channels.is_some())
        {
            if net.same_layout(&self.net) {
                self.net = net.clone();
            } else {
                self.evaluate_instant();
                self.start_channels(None);
            }
        }
        true
    }

    /// Whether [`Self::restore`] would take `snap`: the same state layout, and the channels'
    /// contents kept in it unless every channel is instant.
    pub fn can_restore(&self, snap: &Snapshot) -> bool {
        snap.x.len() == self.x.len() && (snap.network.is_some() || self.sys.channels.is_none())
    }

    /// Bytes the channels' delay history holds now (0 for instant channels).
    pub fn channel_bytes(&self) -> usize {
        self.net.history_bytes()
    }

    /// Bytes a snapshot of the channels costs (history and held messages; 0 for instant channels).
    pub fn channel_state_bytes(&self) -> usize {
        self.net.bytes()
    }
}
