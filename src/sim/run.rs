//! A run: a [`Simulation`] plus its sampling, bounded recording, containment clock and running
//! maxima. The CLI, the app and the tests all drive runs through this one type.

use super::hull::HullWorkspace;
use super::metrics::{self, ContainmentClock, Sample};
use super::recorder::Recorder;
use super::scenario::Scenario;
use super::simulation::{SimError, Simulation};
use super::validate::Report;
#[cfg(not(target_arch = "wasm32"))]
use std::sync::atomic::{AtomicBool, Ordering};

/// Default memory budget of a run's history [bytes] (256 MiB).
pub const DEFAULT_HISTORY_BYTES: usize = 256 << 20;

/// A simulation being run and measured.
#[derive(Clone, Debug)]
pub struct Run {
    sim: Simulation,
    book: Book,
    record_every_steps: u64,
}

/// What a run keeps of its samples: the history, the containment clock, the running maxima and
/// the latest sample, with the hull solver's workspace. Apart from the simulation so that it can
/// take samples on another thread ([`Run::run_to_pipelined`]).
#[derive(Clone, Debug)]
struct Book {
    recorder: Recorder,
    clock: ContainmentClock,
    ws: HullWorkspace,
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
            book: Book {
                recorder: Recorder::with_budget(history_bytes, nf, nl, m),
                clock: ContainmentClock::new(scenario.metrics.containment_tolerance),
                ws: HullWorkspace::default(),
                max_force: vec![0.0; nf],
                max_moment: vec![0.0; nf],
                actuation: ActuationTally::default(),
                latest: Latest::None,
            },
            record_every_steps: every,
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
        &self.book.recorder
    }

    /// The most recent sample (taken at the last recording instant).
    pub fn latest(&self) -> Option<&Sample> {
        self.book.latest()
    }

    /// Steps between samples.
    pub fn record_every_steps(&self) -> u64 {
        self.record_every_steps
    }

    /// Time to containment so far.
    pub fn containment_time(&self) -> Option<f64> {
        self.book.clock.containment_time()
    }

    /// Actuator statistics so far (saturation counts, applied peaks), at sampling instants.
    pub fn actuation(&self) -> &ActuationTally {
        &self.book.actuation
    }

    /// Largest ‖force‖ and ‖moment‖ commanded per follower, at sampling instants.
    pub fn max_effort(&self) -> (&[f64], &[f64]) {
        (&self.book.max_force, &self.book.max_moment)
    }

    /// Sample the current instant; a sample with a non-finite value is not recorded but reported
    /// as a divergence (the state can be finite while e1, τ or a hull distance overflows).
    fn measure(&mut self) -> Result<(), SimError> {
        let s = metrics::sample(&mut self.sim, &mut self.book.ws);
        let channel_bytes = self.sim.channel_state_bytes();
        self.book
            .take(s, channel_bytes)
            .map_err(|bad| diverged(&self.sim, &bad))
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
        let plan = Schedule::new(&self.sim, t_end_secs, self.record_every_steps);
        while !plan.done(&self.sim) {
            self.sim.step()?;
            if plan.samples(&self.sim) {
                self.measure()?;
                if let Some(s) = self.latest() {
                    tap(s);
                }
            }
            plan.report(&self.sim, &mut progress);
        }
        Ok(())
    }

    /// [`Run::run_to_tapped`] on two threads: this one steps the simulation and takes what each
    /// sample needs of it ([`metrics::observe`]); another finishes the samples (hull distances),
    /// checks, tallies and records them and hands each to `tap`. The history, clock, maxima, final
    /// state and any error are those of [`Run::run_to_tapped`]: samples are finished in order, and
    /// when one is not finite the simulation, which has stepped on meanwhile, is restored to that
    /// sample's instant and the run ends with its error.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn run_to_pipelined(
        &mut self,
        t_end_secs: f64,
        progress: impl FnMut(f64),
        tap: impl FnMut(&Sample) + Send,
    ) -> Result<(), SimError> {
        self.run_to_pipelined_unless(t_end_secs, &AtomicBool::new(false), progress, tap)
    }

    /// [`Run::run_to_pipelined`], stopping early (after the step under way, its samples all
    /// recorded) once `cancel` is set. `cancel` is read once a step, so another thread (Python's
    /// signal check) stops a run of any size at once.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn run_to_pipelined_unless(
        &mut self,
        t_end_secs: f64,
        cancel: &AtomicBool,
        mut progress: impl FnMut(f64),
        mut tap: impl FnMut(&Sample) + Send,
    ) -> Result<(), SimError> {
        let Self {
            sim,
            book,
            record_every_steps,
        } = self;
        let plan = Schedule::new(sim, t_end_secs, *record_every_steps);
        // Samples go over in batches of about 1 MiB, at most 8 in flight: a wake-up per sample
        // cost more than finishing it, and a large network's samples are megabytes each.
        let bytes = Recorder::sample_bytes(sim.num_followers(), sim.num_leaders(), sim.dim());
        let batch_len = ((1 << 20) / bytes.max(1)).clamp(1, 128);
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<(metrics::Observation, usize)>>(8);
        let (stepped, finished) = std::thread::scope(|scope| {
            let finisher = scope.spawn(move || {
                for (observation, channel_bytes) in rx.iter().flatten() {
                    let s = observation.finish(&mut book.ws);
                    if let Err(bad) = book.take(s, channel_bytes) {
                        // Dropping `rx` stops the stepping thread at its next batch.
                        return Some(bad);
                    }
                    if let Some(s) = book.latest() {
                        tap(s);
                    }
                }
                None
            });
            let mut batch = Vec::with_capacity(batch_len);
            let stepped = loop {
                if plan.done(sim) || cancel.load(Ordering::Relaxed) {
                    break Ok(());
                }
                if let Err(e) = sim.step() {
                    break Err(e);
                }
                if plan.samples(sim) {
                    let channel_bytes = sim.channel_state_bytes();
                    batch.push((metrics::observe(sim), channel_bytes));
                    if batch.len() >= batch_len {
                        let full = std::mem::replace(&mut batch, Vec::with_capacity(batch_len));
                        if tx.send(full).is_err() {
                            break Ok(());
                        }
                    }
                }
                plan.report(sim, &mut progress);
            };
            let _ = tx.send(batch);
            drop(tx);
            (stepped, finisher.join())
        });
        match finished {
            Ok(None) => stepped,
            // Every sample before this one was finite, and the stepping thread had not failed
            // before it: the run stops here, as it would have on one thread.
            Ok(Some(bad)) => {
                sim.restore(&bad.sample.snapshot);
                Err(diverged(sim, &bad))
            }
            Err(panic) => std::panic::resume_unwind(panic),
        }
    }

    /// Go back to a recorded instant: the state is restored, later history is dropped, and the
    /// run continues from there with the gains and topology in use now. With delayed or gated
    /// channels only keyframes (see [`Recorder::keyframe_every`]) hold what is in flight, so the
    /// run goes back to the last keyframe at or before `t_secs`.
    pub fn rewind_to(&mut self, t_secs: f64) -> bool {
        let Some(s) = self
            .book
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
        self.book.recorder.truncate_after(s.t_secs);
        // The clock and maxima restart from the recorded history up to this point.
        self.book.clock = ContainmentClock::new(self.book.clock.tolerance());
        self.book.max_force.iter_mut().for_each(|v| *v = 0.0);
        self.book.max_moment.iter_mut().for_each(|v| *v = 0.0);
        self.book.actuation = ActuationTally::default();
        for old in self.book.recorder.samples() {
            self.book.clock.observe(old);
            self.book.actuation.observe(old);
            for (m, f) in self.book.max_force.iter_mut().zip(&old.force_norm) {
                *m = m.max(*f);
            }
            for (m, f) in self.book.max_moment.iter_mut().zip(&old.moment_norm) {
                *m = m.max(*f);
            }
        }
        self.book.latest = Latest::Own(Box::new(s));
        true
    }

    /// Re-measure the current instant (after a gain or topology edit, so q_d and e1 show it at once).
    /// Not recorded, so a non-finite value here never reaches the history or the exports.
    pub fn refresh_latest(&mut self) {
        self.book.latest = Latest::Own(Box::new(metrics::sample(&mut self.sim, &mut self.book.ws)));
    }
}

/// When a run to a given time stops, samples and reports progress, shared by its loops.
struct Schedule {
    /// The step index to stop at.
    target: u64,
    /// Steps between samples.
    every: u64,
    /// Steps between calls of `progress` (about 200 in a run).
    report_every: u64,
}

impl Schedule {
    fn new(sim: &Simulation, t_end_secs: f64, every: u64) -> Self {
        let target = (t_end_secs / sim.dt_secs()).round() as u64;
        Self {
            target,
            every,
            report_every: (target / 200).max(1),
        }
    }

    fn done(&self, sim: &Simulation) -> bool {
        sim.step_index() >= self.target
    }

    /// Whether the step just taken lands on the sampling grid.
    fn samples(&self, sim: &Simulation) -> bool {
        sim.step_index().is_multiple_of(self.every)
    }

    fn report(&self, sim: &Simulation, progress: &mut impl FnMut(f64)) {
        if sim.step_index().is_multiple_of(self.report_every) {
            progress(sim.time_secs());
        }
    }
}

impl Book {
    fn latest(&self) -> Option<&Sample> {
        match &self.latest {
            Latest::None => None,
            Latest::Recorded => self.recorder.last(),
            Latest::Own(s) => Some(s),
        }
    }

    /// Check, tally and record a sample. One with a non-finite value is handed back, with the
    /// follower and what is not finite, and changes nothing.
    fn take(&mut self, mut s: Sample, channel_bytes: usize) -> Result<(), Box<NotFinite>> {
        if let Some((index, what)) = first_non_finite(&s) {
            return Err(Box::new(NotFinite {
                sample: s,
                index,
                what,
            }));
        }
        // Delayed or gated channels: their state (tens of kB) is kept only in keyframes.
        if !self.recorder.next_is_keyframe(channel_bytes) {
            s.snapshot.network = None;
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
}

/// A sample with a value that is not finite: follower `index`'s `what`.
struct NotFinite {
    sample: Sample,
    index: usize,
    what: &'static str,
}

/// The divergence a sample that is not finite shows.
fn diverged(sim: &Simulation, bad: &NotFinite) -> SimError {
    let index = bad.index;
    SimError::Diverged {
        t_secs: bad.sample.t_secs,
        index,
        follower: sim
            .scenario()
            .followers
            .get(index)
            .map_or_else(|| format!("#{index}"), |f| f.name.clone()),
        what: bad.what,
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
