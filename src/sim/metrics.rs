//! Metrics of model-notes §8, computed from a simulation at one instant: e1 per coordinate and
//! ‖E1‖, distances to the leaders' convex hull (position and full configuration), the Lemma 1
//! equilibria q_d, and control effort. [`ContainmentClock`] tracks the time to containment.

use super::hull::{HullWorkspace, distance_to_hull};
use super::simulation::{Simulation, Snapshot};

/// Everything recorded about one instant of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t_secs: f64,
    /// Exact state (q, q̇, ν and the random generator) to resume from here.
    pub snapshot: Snapshot,
    /// Leaders' q (L·m).
    pub leader_q: Vec<f64>,
    /// e1 of every follower (F·m).
    pub e1: Vec<f64>,
    /// Lemma 1 equilibria q_d (F·m).
    pub equilibrium_q: Vec<f64>,
    /// τ of every follower as its law commands it (F·m).
    pub tau: Vec<f64>,
    /// Distance to the leaders' hull in position (first min(m, 3) coordinates), per follower [m].
    pub hull_distance_position: Vec<f64>,
    /// Distance to the leaders' hull in the full configuration space R^m, per follower.
    pub hull_distance_configuration: Vec<f64>,
    /// ‖τ‖ over the translational coordinates (first min(m, 3)), per follower [N].
    pub force_norm: Vec<f64>,
    /// ‖τ‖ over the rotational coordinates (4..6), per follower [N·m]; 0 when m ≤ 3.
    pub moment_norm: Vec<f64>,
    /// ‖E1‖ over all followers.
    pub e1_norm: f64,
    /// With actuators: per follower, ‖applied τ‖ over the translational and the rotational coordinates
    /// [N, N·m] and whether any coordinate's command exceeded its saturation. Empty without actuators.
    pub actuation: Vec<ActuationSample>,
}

/// One follower's actuator at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuationSample {
    /// ‖applied τ‖ over the translational coordinates [N].
    pub applied_force_norm: f64,
    /// ‖applied τ‖ over the rotational coordinates [N·m].
    pub applied_moment_norm: f64,
    /// The command exceeded `τ_max` in some coordinate.
    pub saturated: bool,
}

impl Sample {
    /// Follower `i`'s q at this instant.
    pub fn follower_q(&self, i: usize, dim: usize) -> &[f64] {
        self.snapshot.x.get(i * dim..(i + 1) * dim).unwrap_or(&[])
    }

    /// Follower `i`'s q̇ at this instant.
    pub fn follower_qd(&self, i: usize, dim: usize, num_followers: usize) -> &[f64] {
        let n = num_followers;
        self.snapshot
            .x
            .get((n + i) * dim..(n + i + 1) * dim)
            .unwrap_or(&[])
    }

    /// Largest configuration hull distance over followers.
    pub fn max_hull_distance(&self) -> f64 {
        self.hull_distance_configuration
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }
}

/// Number of translational coordinates: the "position" part of q.
pub fn position_dims(m: usize) -> usize {
    m.min(3)
}

/// Measure the simulation at its current time.
pub fn sample(sim: &mut Simulation, ws: &mut HullWorkspace) -> Sample {
    observe(sim).finish(ws)
}

/// What a [`Sample`] takes from the simulation itself: its state, the leaders, the equilibria,
/// the controller's e1 and τ and the actuators. [`Observation::finish`] adds what follows from
/// these alone (hull distances and norms), on whichever thread holds it.
#[derive(Clone, Debug)]
pub struct Observation {
    t_secs: f64,
    dim: usize,
    snapshot: Snapshot,
    leader_q: Vec<f64>,
    equilibrium_q: Vec<f64>,
    e1: Vec<f64>,
    tau: Vec<f64>,
    actuation: Vec<ActuationSample>,
}

/// The simulation's part of a sample at its current time.
pub fn observe(sim: &mut Simulation) -> Observation {
    let (m, nf) = (sim.dim(), sim.num_followers());
    let t = sim.time_secs();
    let (leader_q, _) = sim.leader_states(t);
    let equilibrium_q = sim.equilibrium(&leader_q);
    let pd = position_dims(m);
    let actuation = if sim.actuators().iter().any(Option::is_some) {
        let (cmd, applied) = sim.commanded_and_applied_effort();
        (0..nf)
            .map(|i| {
                let r = i * m..(i + 1) * m;
                let (c, a) = (&cmd[r.clone()], &applied[r]);
                ActuationSample {
                    applied_force_norm: norm(&a[..pd]),
                    applied_moment_norm: norm(&a[pd..]),
                    saturated: sim.actuators()[i]
                        .as_ref()
                        .is_some_and(|act| act.saturated(c)),
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    let signals = sim.controller_signals();
    let (e1, tau) = (signals.e1.clone(), signals.tau.clone());
    Observation {
        t_secs: t,
        dim: m,
        snapshot: sim.snapshot(),
        leader_q,
        equilibrium_q,
        e1,
        tau,
        actuation,
    }
}

impl Observation {
    /// The whole sample: the hull distances (position and configuration) and effort norms of
    /// every follower added to the observation.
    pub fn finish(self, ws: &mut HullWorkspace) -> Sample {
        let Self {
            t_secs,
            dim: m,
            snapshot,
            leader_q,
            equilibrium_q,
            e1,
            tau,
            actuation,
        } = self;
        let (nf, nl) = (e1.len() / m.max(1), leader_q.len() / m.max(1));
        let pd = position_dims(m);
        let leader_pos: Vec<f64> = (0..nl)
            .flat_map(|l| leader_q[l * m..l * m + pd].iter().copied())
            .collect();
        let mut hp = Vec::with_capacity(nf);
        let mut hc = Vec::with_capacity(nf);
        let mut force = Vec::with_capacity(nf);
        let mut moment = Vec::with_capacity(nf);
        for i in 0..nf {
            let q = snapshot.x.get(i * m..(i + 1) * m).unwrap_or(&[]);
            hp.push(
                distance_to_hull(&leader_pos, pd, &q[..pd.min(q.len())], ws).unwrap_or(f64::NAN),
            );
            hc.push(distance_to_hull(&leader_q, m, q, ws).unwrap_or(f64::NAN));
            let ti = &tau[i * m..(i + 1) * m];
            force.push(norm(&ti[..pd]));
            moment.push(norm(&ti[pd..]));
        }
        Sample {
            t_secs,
            snapshot,
            e1_norm: norm(&e1),
            leader_q,
            e1,
            equilibrium_q,
            tau,
            hull_distance_position: hp,
            hull_distance_configuration: hc,
            force_norm: force,
            moment_norm: moment,
            actuation,
        }
    }
}

/// Euclidean norm.
pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Time to containment: the first sample time after which every follower stayed within the
/// tolerance of the hull at every later sample. Fed every sample, so the answer does not depend
/// on how a recorder thins its history.
#[derive(Clone, Debug, PartialEq)]
pub struct ContainmentClock {
    tolerance: f64,
    /// Time of the first sample of the current unbroken contained stretch.
    since: Option<f64>,
}

impl ContainmentClock {
    /// A clock with tolerance [configuration-space distance].
    pub fn new(tolerance: f64) -> Self {
        Self {
            tolerance,
            since: None,
        }
    }

    /// Feed one sample.
    pub fn observe(&mut self, s: &Sample) {
        let contained = s
            .hull_distance_configuration
            .iter()
            .all(|&d| d <= self.tolerance);
        match (contained, self.since) {
            (true, None) => self.since = Some(s.t_secs),
            (false, _) => self.since = None,
            (true, Some(_)) => {}
        }
    }

    /// Time to containment so far (`None` if the last sample was not contained).
    pub fn containment_time(&self) -> Option<f64> {
        self.since
    }

    /// The tolerance in use.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

/// Names of the configuration coordinates for labels and CSV headers: x, y, z, φ, θ, ψ for the
/// AUV and 3-D points, q1, q2 for joint space.
pub fn coordinate_names(sim: &Simulation) -> Vec<&'static str> {
    use super::models::Model;
    let m = sim.dim();
    if sim
        .models()
        .iter()
        .any(|md| matches!(md, Model::TwoLinkArm(_)))
    {
        return ["q1", "q2"].into_iter().take(m).collect();
    }
    ["x", "y", "z", "roll", "pitch", "yaw"]
        .into_iter()
        .take(m)
        .collect()
}
