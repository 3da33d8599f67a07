//! The running simulation: the state `x = [Q_F, Q̇_F, ν]`, one fixed RK4 step at a time.
//!
//! Each right-hand-side evaluation: leaders in closed form → controller (one-hop, model-free) →
//! each plant's q̈ from τ − d. The app drives `step()` a few times per frame; the CLI in a loop.
//! Gains and edges can be replaced between steps without touching the integrated state.

use super::controller::{self, ControllerSignals, FollowerGains, NetworkState};
use super::disturbance::{Disturbance, DisturbanceRng};
use super::graph::Topology;
use super::integrator::{OdeSystem, Rk4};
use super::leaders::{LeaderTrajectory, SinCosCache};
use super::models::{DisturbanceLaw, Model, ModelError};
use super::scenario::{EdgeSpec, GainOverride, GainSpec, Nu0Policy, Scenario};
use super::validate::{self, Report};
use nalgebra::DMatrix;

/// A run stops when an AUV's pitch passes ±85° [deg]. The Euler-angle kinematics are singular at
/// ±90° and M* = J⁻ᵀMJ⁻¹ grows like 1/cos²θ, so beyond this a fixed 1 ms RK4 step overflows before
/// the pitch ever lands near 90°: stopping here names the cause instead of a vague divergence.
pub const PITCH_LIMIT_DEG: f64 = 85.0;

/// A step that fails while an AUV's pitch is beyond this [deg] at the step's start is blamed on that
/// AUV: near ±90° its M* is so stiff that a step overflows (or a neighbour's stage state goes wild)
/// before its own pitch reaches [`PITCH_LIMIT_DEG`].
const PITCH_BLAME_DEG: f64 = 80.0;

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
        /// The plant's error.
        source: ModelError,
    },
}

/// Everything needed to resume a run exactly: step count, state and random generator.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Steps taken; t = step_index · dt.
    pub step_index: u64,
    /// `[Q_F, Q̇_F, ν]`, each F·m.
    pub x: Vec<f64>,
    /// The disturbance generator's state after the last step.
    pub rng: DisturbanceRng,
}

/// The parts of the system that stay fixed during a step.
#[derive(Clone, Debug)]
struct System {
    dim: usize,
    models: Vec<Model>,
    leaders: Vec<LeaderTrajectory>,
    topology: Topology,
    gains: Vec<FollowerGains>,
}

/// Per-evaluation buffers.
#[derive(Clone, Debug)]
struct Scratch {
    signals: ControllerSignals,
    leader_q: Vec<f64>,
    leader_qd: Vec<f64>,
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
}

impl Simulation {
    /// Validate `scenario` and set up the run at t = 0.
    pub fn new(scenario: &Scenario) -> Result<Self, Report> {
        let c = validate::compile(scenario)?;
        let (nf, nl, m) = (c.models.len(), c.leaders.len(), c.dim);
        // Validation already solved for Lemma 1's weights (and checked them finite).
        let weights = c.equilibrium_weights;
        let mut x = vec![0.0; 3 * nf * m];
        x[..nf * m].copy_from_slice(&c.q0);
        x[nf * m..2 * nf * m].copy_from_slice(&c.qd0);
        let mut sim = Self {
            scenario: scenario.clone(),
            sys: System {
                dim: m,
                models: c.models,
                leaders: c.leaders,
                topology: c.topology,
                gains: c.gains,
            },
            disturbance: Disturbance::new(scenario.disturbance.clone(), nf, scenario.seed),
            dt: scenario.integration.dt_secs,
            step_index: 0,
            rk4: Rk4::new(3 * nf * m),
            x_stage: vec![0.0; 3 * nf * m],
            x,
            scratch: Scratch {
                signals: ControllerSignals::new(nf, m),
                leader_q: vec![0.0; nl * m],
                leader_qd: vec![0.0; nl * m],
            },
            weights,
            warnings: c.warnings,
        };
        if scenario.controller.nu0 == Nu0Policy::ZeroTorque {
            sim.evaluate_controller();
            let nu0: Vec<f64> = sim.scratch.signals.tau.iter().map(|t| -t).collect();
            sim.x[2 * nf * m..].copy_from_slice(&nu0);
        }
        Ok(sim)
    }

    /// The scenario as currently configured (including live gain and topology edits).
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

    /// Gains in use, one per follower.
    pub fn gains(&self) -> &[FollowerGains] {
        &self.sys.gains
    }

    /// Lemma 1 weights W = −L_B⁻¹ L_L (F×L).
    pub fn equilibrium_weights(&self) -> &DMatrix<f64> {
        &self.weights
    }

    /// The full state `[Q_F, Q̇_F, ν]`.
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

    /// Leaders' q and q̇ at time `t` (L·m each).
    pub fn leader_states(&self, t_secs: f64) -> (Vec<f64>, Vec<f64>) {
        let m = self.sys.dim;
        let mut q = vec![0.0; self.num_leaders() * m];
        let mut qd = q.clone();
        for (l, traj) in self.sys.leaders.iter().enumerate() {
            traj.eval(
                t_secs,
                &mut q[l * m..(l + 1) * m],
                &mut qd[l * m..(l + 1) * m],
            );
        }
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

    /// The controller's signals (e1, e2, τ, …) at the current state.
    pub fn controller_signals(&mut self) -> &ControllerSignals {
        self.evaluate_controller();
        &self.scratch.signals
    }

    fn evaluate_controller(&mut self) {
        let t = self.time_secs();
        let n = self.num_followers() * self.sys.dim;
        fill_leaders(&self.sys, t, &mut self.scratch);
        let state = NetworkState {
            dim: self.sys.dim,
            q: &self.x[..n],
            qd: &self.x[n..2 * n],
            nu: &self.x[2 * n..],
            leader_q: &self.scratch.leader_q,
            leader_qd: &self.scratch.leader_qd,
        };
        controller::evaluate(
            &self.sys.topology,
            &self.sys.gains,
            &state,
            &mut self.scratch.signals,
        );
    }

    /// Advance one RK4 step of `dt`. On error the state is left at the start of the failed step.
    pub fn step(&mut self) -> Result<(), SimError> {
        let t = self.time_secs();
        self.step_inner().map_err(|e| match e {
            // rhs and the pitch guard only know indices; name the follower here.
            SimError::Model {
                t_secs,
                follower,
                source: source @ ModelError::PitchSingularity { .. },
            } => SimError::Model {
                t_secs,
                follower: self.follower_name(index_of(&follower)),
                source,
            },
            // An AUV close to pitch ±90° makes M* = J⁻ᵀMJ⁻¹ so stiff that the step overflows (or a
            // neighbour's stage state goes wild) before its pitch reaches the guard band: name the
            // vehicle that caused it rather than a generic divergence elsewhere.
            other => match (other, self.near_pitch_singularity(PITCH_BLAME_DEG)) {
                (_, Some((i, pitch_deg))) => SimError::Model {
                    t_secs: t,
                    follower: self.follower_name(i),
                    source: ModelError::PitchSingularity { pitch_deg },
                },
                (
                    SimError::Model {
                        t_secs,
                        follower,
                        source,
                    },
                    None,
                ) => SimError::Model {
                    t_secs,
                    follower: self.follower_name(index_of(&follower)),
                    source,
                },
                (other, None) => other,
            },
        })
    }

    fn step_inner(&mut self) -> Result<(), SimError> {
        let t = self.time_secs();
        self.disturbance.begin_step();
        let mut plant = Plant {
            sys: &self.sys,
            dist: &self.disturbance,
            scratch: &mut self.scratch,
        };
        self.rk4
            .step(&mut plant, t, self.dt, &self.x, &mut self.x_stage)?;
        if let Some((i, pitch_deg)) = pitch_beyond(&self.sys, &self.x_stage, PITCH_LIMIT_DEG) {
            return Err(SimError::Model {
                t_secs: t + self.dt,
                follower: format!("#{i}"),
                source: ModelError::PitchSingularity { pitch_deg },
            });
        }
        // A blown-up stage can leave non-finite values or finite garbage angles (|θ| ≫ π, which the
        // pitch guard above ignores so that it does not blame the wrong vehicle).
        let n = self.num_followers() * self.sys.dim;
        let bad = self
            .x_stage
            .iter()
            .position(|v| !v.is_finite())
            .or_else(|| auv_pitch_jump(&self.sys, &self.x_stage).map(|i| i * self.sys.dim + 4));
        if let Some(bad) = bad {
            let what = if self.x_stage.get(bad).is_some_and(|v| v.is_finite()) {
                "pitch θ jumped past ±180° within one step"
            } else {
                [
                    "configuration q is not finite",
                    "velocity q̇ is not finite",
                    "controller state ν is not finite",
                ][(bad / n.max(1)).min(2)]
            };
            return Err(SimError::Diverged {
                t_secs: t + self.dt,
                follower: self.follower_name((bad % n.max(1)) / self.sys.dim),
                what,
            });
        }
        std::mem::swap(&mut self.x, &mut self.x_stage);
        self.step_index += 1;
        Ok(())
    }

    /// The AUV closest to pitch ±90° in the current state, if its pitch is beyond `limit_deg`.
    fn near_pitch_singularity(&self, limit_deg: f64) -> Option<(usize, f64)> {
        pitch_beyond(&self.sys, &self.x, limit_deg)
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
        }
    }

    /// Return to a snapshot taken from this simulation (gains and topology stay as they are now).
    /// A snapshot of another network size is refused.
    pub fn restore(&mut self, snap: &Snapshot) -> bool {
        if snap.x.len() != self.x.len() {
            return false;
        }
        self.x.copy_from_slice(&snap.x);
        self.step_index = snap.step_index;
        self.disturbance.set_rng(snap.rng.clone());
        true
    }

    /// Replace the gains of one follower (`Some(i)`) or of all followers (`None`: sets the default
    /// and clears per-follower overrides). Takes effect at the next step; the state is kept.
    pub fn set_gains(&mut self, follower: Option<usize>, gains: GainSpec) -> Result<(), Report> {
        let m = self.sys.dim;
        let mut r = Report::default();
        let field = follower.map_or_else(
            || "controller.gains".to_owned(),
            |i| format!("followers[{i}].gains"),
        );
        let compiled = validate::check_gains(&mut r, &field, &gains, m).ok_or(r)?;
        match follower {
            Some(i) => {
                let (Some(slot), Some(spec)) = (
                    self.sys.gains.get_mut(i),
                    self.scenario.followers.get_mut(i),
                ) else {
                    return Err(Report {
                        errors: vec![validate::Issue {
                            field,
                            message: "no such follower".into(),
                            fix: "pick an existing follower".into(),
                        }],
                        warnings: Vec::new(),
                    });
                };
                *slot = compiled;
                spec.gains = GainOverride {
                    k_s: Some(gains.k_s),
                    chi: Some(gains.chi),
                    alpha1: Some(gains.alpha1),
                    alpha2: Some(gains.alpha2),
                };
            }
            None => {
                self.sys
                    .gains
                    .iter_mut()
                    .for_each(|g| *g = compiled.clone());
                self.scenario.controller.gains = gains;
                self.scenario
                    .followers
                    .iter_mut()
                    .for_each(|f| f.gains = GainOverride::default());
            }
        }
        Ok(())
    }

    /// Replace the edge list. Validated first (unknown nodes, weights, Assumption 5); on error
    /// nothing changes and the report says why. The state and ν are kept.
    pub fn set_edges(&mut self, edges: Vec<EdgeSpec>) -> Result<Report, Report> {
        let names = validate::node_names(&self.scenario);
        let mut r = Report::default();
        let (fe, le) = validate::compile_edge_list(&mut r, &edges, &names);
        if !r.is_valid() {
            return Err(r);
        }
        let topology = Topology::new(self.num_leaders(), self.num_followers(), &fe, &le);
        validate::check_assumption5(&mut r, &self.scenario, &topology);
        if !r.is_valid() {
            return Err(r);
        }
        let Some(weights) = validate::check_equilibrium_weights(&mut r, &topology) else {
            return Err(r);
        };
        self.sys.topology = topology;
        self.weights = weights;
        self.scenario.edges = edges;
        self.warnings = r.warnings.clone();
        Ok(r)
    }
}

/// The AUV closest to pitch ±90° in state `x`, with its pitch [deg], if beyond `limit_deg`.
fn pitch_beyond(sys: &System, x: &[f64], limit_deg: f64) -> Option<(usize, f64)> {
    let m = sys.dim;
    let closest = sys
        .models
        .iter()
        .enumerate()
        .filter(|(_, model)| matches!(model, Model::Auv(_)))
        .filter_map(|(i, _)| Some((i, *x.get(i * m + 4)?)))
        // Beyond ±π the step blew up: that is a divergence, not this AUV's pitch.
        .filter(|(_, th)| th.abs() <= std::f64::consts::PI)
        .min_by(|a, b| libm::cos(a.1).abs().total_cmp(&libm::cos(b.1).abs()))?;
    (libm::cos(closest.1).abs() < libm::cos(limit_deg.to_radians()))
        .then_some((closest.0, closest.1.to_degrees()))
}

/// The follower index in a `#i` placeholder name (usize::MAX if it is not one).
fn index_of(placeholder: &str) -> usize {
    placeholder
        .trim_start_matches('#')
        .parse()
        .unwrap_or(usize::MAX)
}

/// The first AUV whose pitch left [−π, π]: from |θ| < 85° no step of a sane run gets there, so the
/// step blew up.
fn auv_pitch_jump(sys: &System, x: &[f64]) -> Option<usize> {
    let m = sys.dim;
    sys.models.iter().enumerate().position(|(i, model)| {
        matches!(model, Model::Auv(_))
            && x.get(i * m + 4)
                .is_some_and(|th| th.abs() > std::f64::consts::PI)
    })
}

fn fill_leaders(sys: &System, t: f64, scratch: &mut Scratch) {
    let m = sys.dim;
    let mut cache = SinCosCache::default();
    for (l, traj) in sys.leaders.iter().enumerate() {
        traj.eval_cached(
            t,
            &mut scratch.leader_q[l * m..(l + 1) * m],
            &mut scratch.leader_qd[l * m..(l + 1) * m],
            &mut cache,
        );
    }
}

/// The closed loop as an ODE for the integrator, borrowing the fixed parts for one step.
struct Plant<'a> {
    sys: &'a System,
    dist: &'a Disturbance,
    scratch: &'a mut Scratch,
}

impl OdeSystem for Plant<'_> {
    type Error = SimError;
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), SimError> {
        rhs(self.sys, self.dist, t, x, dx, self.scratch)
    }
}

/// Networks with at least this many follower coordinates (F·m) spread each RK4 stage over threads
/// (native builds only). Smaller ones run faster on one thread than the hand-offs cost: measured on
/// 2 cores (`cargo bench --bench sim`), 1,000 3-D point masses ran 0.79× as fast on 2 threads and
/// 5,000 AUVs 1.5× as fast.
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_MIN_COORDS: usize = 9_000;

/// Followers per parallel work item: large enough to amortise a hand-off, small enough to balance.
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_CHUNK: usize = 64;

/// dx/dt at (t, x): q̇ → dq, plant → dq̇, controller → dν.
///
/// Two passes over the followers, as the controller's two rounds: (1) every follower's messages
/// s_i, p_i; (2) every follower's τ_i, ν̇_i and then its plant's q̈_i. Each pass writes only its
/// followers' slots, so on native builds large networks split each pass over threads; every value
/// is computed by the same arithmetic in either case and a run's bits do not depend on the thread
/// count.
fn rhs(
    sys: &System,
    dist: &Disturbance,
    t: f64,
    x: &[f64],
    dx: &mut [f64],
    scratch: &mut Scratch,
) -> Result<(), SimError> {
    let m = sys.dim;
    let nf = sys.models.len();
    let n = nf * m;
    let (q, rest) = x.split_at(n);
    let (qd, nu) = rest.split_at(n);
    fill_leaders(sys, t, scratch);
    let state = NetworkState {
        dim: m,
        q,
        qd,
        nu,
        leader_q: &scratch.leader_q,
        leader_qd: &scratch.leader_qd,
    };
    let (dq, rest) = dx.split_at_mut(n);
    let (dqd, dnu) = rest.split_at_mut(n);
    dq.copy_from_slice(qd);
    let stage = dist.stage(t);
    let sig = &mut scratch.signals;
    #[cfg(not(target_arch = "wasm32"))]
    if n >= PARALLEL_MIN_COORDS && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let c = PARALLEL_CHUNK * m;
        (
            sig.e1.par_chunks_mut(c),
            sig.e1_dot.par_chunks_mut(c),
            sig.e2.par_chunks_mut(c),
            sig.s.par_chunks_mut(c),
            sig.p.par_chunks_mut(c),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(k, (e1, e1_dot, e2, s, p))| {
                let range = k * PARALLEL_CHUNK..(k * PARALLEL_CHUNK + e1.len() / m);
                let out = controller::MessagesMut {
                    e1,
                    e1_dot,
                    e2,
                    s,
                    p,
                };
                controller::messages(&sys.topology, &sys.gains, &state, range, out);
            });
        let (s, p) = (&sig.s, &sig.p);
        let failure = (
            sig.tau.par_chunks_mut(c),
            dnu.par_chunks_mut(c),
            dqd.par_chunks_mut(c),
        )
            .into_par_iter()
            .enumerate()
            .find_map_first(|(k, (tau, nu_dot, qdd))| {
                let range = k * PARALLEL_CHUNK..(k * PARALLEL_CHUNK + tau.len() / m);
                controller::inputs(&sys.topology, &state, s, p, range.clone(), tau, nu_dot);
                plants(sys, dist, &stage, t, &state, range, tau, qdd).err()
            });
        return failure.map_or(Ok(()), Err);
    }
    let out = controller::MessagesMut {
        e1: &mut sig.e1,
        e1_dot: &mut sig.e1_dot,
        e2: &mut sig.e2,
        s: &mut sig.s,
        p: &mut sig.p,
    };
    controller::messages(&sys.topology, &sys.gains, &state, 0..nf, out);
    controller::inputs(
        &sys.topology,
        &state,
        &sig.s,
        &sig.p,
        0..nf,
        &mut sig.tau,
        dnu,
    );
    plants(sys, dist, &stage, t, &state, 0..nf, &sig.tau, dqd)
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
    range: std::ops::Range<usize>,
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), SimError> {
    let m = sys.dim;
    let i0 = range.start;
    for i in range {
        let (Some(model), Some(q), Some(qd)) = (
            sys.models.get(i),
            state.q.get(i * m..(i + 1) * m),
            state.qd.get(i * m..(i + 1) * m),
        ) else {
            break;
        };
        let local = (i - i0) * m..(i - i0 + 1) * m;
        let (Some(tau), Some(qdd)) = (tau.get(local.clone()), qdd.get_mut(local)) else {
            break;
        };
        let law = dist.for_follower(stage, i);
        model
            .acceleration(q, qd, tau, &law, qdd)
            .map_err(|source| SimError::Model {
                t_secs: t,
                follower: format!("#{i}"),
                source,
            })?;
    }
    Ok(())
}
