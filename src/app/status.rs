//! What the app shows the outside world: [`AppStatus`], a snapshot of the run, Compare mode's
//! variants and the Sweep tab's sweep, read by the headless tests, the web page's end-to-end test
//! (`window.__containment`) and the native status file.

use super::{ContainmentApp, state_digest, topology};
use serde::Serialize;

/// What the app shows the outside world (the web page's end-to-end test, headless tests).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AppStatus {
    /// Simulated time of the running simulation [s].
    pub sim_time_secs: f64,
    /// Whether the simulation is advancing.
    pub playing: bool,
    /// Achieved simulated seconds per real second (smoothed over about 1 s).
    pub real_time_factor: f64,
    /// Frames per second (smoothed).
    pub fps: f64,
    /// The longest of the last 60 frame intervals [ms].
    pub frame_ms_worst: f64,
    /// The mean of the last 60 frame intervals [ms].
    pub frame_ms_mean: f64,
    /// At speed "max": the stepping budget of a frame now [ms] (learnt to keep frames short).
    pub max_speed_budget_ms: f64,
    /// Number of followers F.
    pub followers: usize,
    /// Number of leaders L.
    pub leaders: usize,
    /// Name of the running scenario.
    pub scenario: String,
    /// Steps taken since t = 0.
    pub step_index: u64,
    /// Speed setting, e.g. "1×" or "max".
    pub speed: String,
    /// The simulation cannot keep up with the asked speed.
    pub behind: bool,
    /// The time being looked at when scrubbing the history.
    pub scrubbed_time_secs: Option<f64>,
    /// The last error shown (bad file, diverged run, refused edit), if any.
    pub last_error: Option<String>,
    /// Still stepping at full speed to an opened link's time (then paused there).
    pub seeking: bool,
    /// FNV-1a (64-bit) over the bit patterns of the state `[Q_F, Q̇_F, ν]`, as 16 hex digits.
    pub digest: String,
    /// Compare mode's variants (empty when it is off).
    pub variants: Vec<VariantStatus>,
    /// The Sweep tab's sweep, once one was started.
    pub sweep: Option<SweepStatus>,
    /// The 3D view's size when last drawn [physical px] (a 2× picture is twice this); `None`
    /// before the first frame or without a GPU.
    pub view3d_px: Option<[u32; 2]>,
    /// A video of the 3D view is being recorded (Export menu).
    pub recording: bool,
}

/// The Sweep tab's sweep in [`AppStatus`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepStatus {
    /// Runs finished.
    pub done: usize,
    /// Runs in all.
    pub total: usize,
    /// Still running.
    pub running: bool,
    /// Worker threads (0: time-sliced inside frames).
    pub threads: usize,
    /// Wall time so far [s].
    pub wall_secs: f64,
}

/// One Compare-mode variant in [`AppStatus`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantStatus {
    /// Its name.
    pub name: String,
    /// Its simulated time [s].
    pub sim_time_secs: f64,
    /// Its steps since t = 0.
    pub step_index: u64,
    /// Why it stopped, if it did.
    pub error: Option<String>,
    /// Its state digest (as [`AppStatus::digest`]).
    pub digest: String,
}

impl ContainmentApp {
    /// A snapshot of the app's state for tests and the web page.
    pub fn status(&self) -> AppStatus {
        let sim = self.run.sim();
        AppStatus {
            sim_time_secs: sim.time_secs(),
            playing: self.playing,
            real_time_factor: self.stepper.real_time_factor(),
            fps: self.frames.fps(),
            frame_ms_worst: 1e3 * self.frames.worst_secs(),
            frame_ms_mean: 1e3 * self.frames.mean_secs(),
            max_speed_budget_ms: 1e3 * self.stepper.max_speed_budget_secs(),
            followers: sim.num_followers(),
            leaders: sim.num_leaders(),
            scenario: sim.scenario().name.clone(),
            step_index: sim.step_index(),
            speed: self.settings.speed.label(),
            behind: self.stepper.behind(),
            scrubbed_time_secs: self.scrub,
            seeking: self.seeking(),
            last_error: self
                .error
                .clone()
                .or_else(|| self.gain_error.clone())
                .or_else(|| match self.topo.status() {
                    topology::EditStatus::Refused(r) => Some(r.to_string()),
                    topology::EditStatus::Rejected(t) => Some(t.clone()),
                    _ => None,
                }),
            digest: format!("{:016x}", state_digest(sim.state())),
            variants: self
                .compare
                .entries()
                .iter()
                .map(|e| {
                    let vs = e.variant.run.sim();
                    VariantStatus {
                        name: e.variant.name.clone(),
                        sim_time_secs: vs.time_secs(),
                        step_index: vs.step_index(),
                        error: e.variant.error.as_ref().map(ToString::to_string),
                        digest: format!("{:016x}", state_digest(vs.state())),
                    }
                })
                .collect(),
            sweep: self.sweep.sweep.as_ref().map(|s| SweepStatus {
                done: s.progress().0,
                total: s.progress().1,
                running: s.running(),
                threads: s.threads(),
                wall_secs: s.wall_secs,
            }),
            view3d_px: self.gpu.then(|| self.settings.view3d.size_px()).flatten(),
            recording: self.exports.recording(),
        }
    }
}
