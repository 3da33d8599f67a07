//! A run: a [`Simulation`] plus its sampling, bounded recording, containment clock and running
//! maxima. The CLI, the app and the tests all drive runs through this one type.

use super::hull::HullWorkspace;
use super::metrics::{self, ContainmentClock, Sample};
use super::recorder::Recorder;
use super::scenario::Scenario;
use super::simulation::{SimError, Simulation};
use super::validate::Report;

/// Default memory budget of a run's history [bytes] (256 MiB).
pub const DEFAULT_HISTORY_BYTES: usize = 256 << 20;

/// A simulation being run and measured.
#[derive(Clone, Debug)]
pub struct Run {
    sim: Simulation,
    recorder: Recorder,
    clock: ContainmentClock,
    ws: HullWorkspace,
    record_every_steps: u64,
    max_force: Vec<f64>,
    max_moment: Vec<f64>,
    actuation: ActuationTally,
    latest: Latest,
}

/// Where the most recent sample is: the recorder's last (no copy is made of what it keeps), or
/// here (one it did not keep, or one measured after an edit or a rewind).
#[derive(Clone, Debug)]
enum Latest {
    None,
    Recorded,
    Own(Box<Sample>),
}

/// Running actuator statistics per follower, at sampling instants (all zero without actuators).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ActuationTally {
    /// Samples measured.
    pub samples: u64,
    /// Samples in which each follower's command exceeded its saturation.
    pub saturated: Vec<u64>,
    /// Largest ‖applied force‖ per follower [N].
    pub max_applied_force: Vec<f64>,
    /// Largest ‖applied moment‖ per follower [N·m].
    pub max_applied_moment: Vec<f64>,
}

impl ActuationTally {
    fn observe(&mut self, s: &Sample) {
        if s.actuation.is_empty() {
            return;
        }
        let n = s.actuation.len();
        self.saturated.resize(n, 0);
        self.max_applied_force.resize(n, 0.0);
        self.max_applied_moment.resize(n, 0.0);
        self.samples += 1;
        for (i, a) in s.actuation.iter().enumerate() {
            self.saturated[i] += u64::from(a.saturated);
            self.max_applied_force[i] = self.max_applied_force[i].max(a.applied_force_norm);
            self.max_applied_moment[i] = self.max_applied_moment[i].max(a.applied_moment_norm);
        }
    }

    /// Fraction of sampled instants in which follower `i` was saturated (`None` without actuators).
    pub fn saturated_fraction(&self, i: usize) -> Option<f64> {
        (self.samples > 0)
            .then(|| self.saturated.get(i).copied().unwrap_or(0) as f64 / self.samples as f64)
    }
}

impl Run {
    /// Validate and start a run at t = 0 with a history of at most `history_bytes`.
    pub fn new(scenario: &Scenario, history_bytes: usize) -> Result<Self, Report> {
        let sim = Simulation::new(scenario)?;
        let (nf, nl, m) = (sim.num_followers(), sim.num_leaders(), sim.dim());
        let every = (scenario.integration.record_interval_secs / scenario.integration.dt_secs)
            .round()
            .max(1.0) as u64;
        let mut run = Self {
            recorder: Recorder::with_budget(history_bytes, nf, nl, m),
            clock: ContainmentClock::new(scenario.metrics.containment_tolerance),
            ws: HullWorkspace::default(),
            record_every_steps: every,
            max_force: vec![0.0; nf],
            max_moment: vec![0.0; nf],
            actuation: ActuationTally::default(),
            latest: Latest::None,
            sim,
        };
        if let Err(e) = run.measure() {
            return Err(Report {
                errors: vec![super::validate::Issue {
                    field: "followers".into(),
                    message: format!("the initial state cannot be measured: {e}"),
                    fix: "use initial conditions, leader positions and gains of moderate size"
                        .into(),
                }],
                warnings: Vec::new(),
            });
        }
        Ok(run)
    }

    /// The simulation (read-only).
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The simulation, to change gains or edges between steps.
    pub fn sim_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }

    /// The recorded history.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// The most recent sample (taken at the last recording instant).
    pub fn latest(&self) -> Option<&Sample> {
        match &self.latest {
            Latest::None => None,
            Latest::Recorded => self.recorder.last(),
            Latest::Own(s) => Some(s),
        }
    }

    /// Steps between samples.
    pub fn record_every_steps(&self) -> u64 {
        self.record_every_steps
    }

    /// Time to containment so far.
    pub fn containment_time(&self) -> Option<f64> {
        self.clock.containment_time()
    }

    /// Actuator statistics so far (saturation counts, applied peaks), at sampling instants.
    pub fn actuation(&self) -> &ActuationTally {
        &self.actuation
    }

    /// Largest ‖force‖ and ‖moment‖ commanded per follower, at sampling instants.
    pub fn max_effort(&self) -> (&[f64], &[f64]) {
        (&self.max_force, &self.max_moment)
    }

    /// Sample the current instant; a sample with a non-finite value is not recorded but reported
    /// as a divergence (the state can be finite while e1, τ or a hull distance overflows).
    fn measure(&mut self) -> Result<(), SimError> {
        let mut s = metrics::sample(&mut self.sim, &mut self.ws);
        // Delayed or gated channels: their state (tens of kB) is kept only in keyframes.
        let channel_bytes = self.sim.channel_state_bytes();
        if !self.recorder.next_is_keyframe(channel_bytes) {
            s.snapshot.network = None;
        }
        if let Some((i, what)) = first_non_finite(&s) {
            return Err(SimError::Diverged {
                t_secs: s.t_secs,
                index: i,
                follower: self
                    .sim
                    .scenario()
                    .followers
                    .get(i)
                    .map_or_else(|| format!("#{i}"), |f| f.name.clone()),
                what,
            });
        }
        self.clock.observe(&s);
        for (m, f) in self.max_force.iter_mut().zip(&s.force_norm) {
            *m = m.max(*f);
        }
        for (m, f) in self.max_moment.iter_mut().zip(&s.moment_norm) {
            *m = m.max(*f);
        }
        self.actuation.observe(&s);
        self.latest = match self.recorder.offer(s, channel_bytes) {
            None => Latest::Recorded,
            Some(s) => Latest::Own(Box::new(s)),
        };
        Ok(())
    }

    /// One RK4 step, measuring and recording on the sampling grid.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.sim.step()?;
        if self
            .sim
            .step_index()
            .is_multiple_of(self.record_every_steps)
        {
            self.measure()?;
        }
        Ok(())
    }

    /// Step until `t_end_secs` (the scenario's horizon if `None`), calling `progress(t)` now and then.
    pub fn run_to(&mut self, t_end_secs: f64, progress: impl FnMut(f64)) -> Result<(), SimError> {
        self.run_to_tapped(t_end_secs, progress, |_| {})
    }

    /// [`Run::run_to`], handing `tap` each sample as it is recorded (the CLI writes
    /// trajectory.csv from them while the run goes on).
    pub fn run_to_tapped(
        &mut self,
        t_end_secs: f64,
        mut progress: impl FnMut(f64),
        mut tap: impl FnMut(&Sample),
    ) -> Result<(), SimError> {
        let target = (t_end_secs / self.sim.dt_secs()).round() as u64;
        let report_every = (target / 200).max(1);
        while self.sim.step_index() < target {
            self.step()?;
            if self
                .sim
                .step_index()
                .is_multiple_of(self.record_every_steps)
                && let Some(s) = self.latest()
            {
                tap(s);
            }
            if self.sim.step_index().is_multiple_of(report_every) {
                progress(self.sim.time_secs());
            }
        }
        Ok(())
    }

    /// Go back to a recorded instant: the state is restored, later history is dropped, and the
    /// run continues from there with the gains and topology in use now. With delayed or gated
    /// channels only keyframes (see [`Recorder::keyframe_every`]) hold what is in flight, so the
    /// run goes back to the last keyframe at or before `t_secs`.
    pub fn rewind_to(&mut self, t_secs: f64) -> bool {
        let Some(s) = self
            .recorder
            .samples()
            .iter()
            .rev()
            .find(|s| s.t_secs <= t_secs && self.sim.can_restore(&s.snapshot))
            .cloned()
        else {
            return false;
        };
        if !self.sim.restore(&s.snapshot) {
            return false;
        }
        self.recorder.truncate_after(s.t_secs);
        // The clock and maxima restart from the recorded history up to this point.
        self.clock = ContainmentClock::new(self.clock.tolerance());
        self.max_force.iter_mut().for_each(|v| *v = 0.0);
        self.max_moment.iter_mut().for_each(|v| *v = 0.0);
        self.actuation = ActuationTally::default();
        for old in self.recorder.samples() {
            self.clock.observe(old);
            self.actuation.observe(old);
            for (m, f) in self.max_force.iter_mut().zip(&old.force_norm) {
                *m = m.max(*f);
            }
            for (m, f) in self.max_moment.iter_mut().zip(&old.moment_norm) {
                *m = m.max(*f);
            }
        }
        self.latest = Latest::Own(Box::new(s));
        true
    }

    /// Re-measure the current instant (after a gain or topology edit, so q_d and e1 show it at once).
    /// Not recorded, so a non-finite value here never reaches the history or the exports.
    pub fn refresh_latest(&mut self) {
        self.latest = Latest::Own(Box::new(metrics::sample(&mut self.sim, &mut self.ws)));
    }
}

/// The first follower and quantity of a sample that is not finite.
fn first_non_finite(s: &Sample) -> Option<(usize, &'static str)> {
    let m = s.e1.len() / s.hull_distance_configuration.len().max(1);
    let per_coord: [(&[f64], &'static str); 3] = [
        (&s.e1, "containment error e1 is not finite"),
        (&s.equilibrium_q, "equilibrium q_d is not finite"),
        (&s.tau, "control input τ is not finite"),
    ];
    for (v, what) in per_coord {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Some((k / m.max(1), what));
        }
    }
    let per_follower: [(&[f64], &'static str); 4] = [
        (
            &s.hull_distance_position,
            "hull distance (position) is not finite",
        ),
        (
            &s.hull_distance_configuration,
            "hull distance (configuration) is not finite",
        ),
        (&s.force_norm, "force norm is not finite"),
        (&s.moment_norm, "moment norm is not finite"),
    ];
    for (v, what) in per_follower {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Some((i, what));
        }
    }
    if s.leader_q.iter().any(|x| !x.is_finite()) {
        return Some((
            0,
            "leaders' q is not finite (a leader trajectory overflowed)",
        ));
    }
    (!s.e1_norm.is_finite()).then_some((0, "‖E1‖ is not finite"))
}
