//! Fixed-timestep stepping (bevy's pattern): real frame time × speed accumulates as simulated
//! time owed; the run takes whole steps of its own fixed dt until the debt is paid or the
//! per-frame time budget is spent. Frame time never reaches the solver. When the budget bites the
//! debt is dropped (no "spiral of death") and the achieved real-time factor is reported.

use crate::sim::{Run, SimError};
use serde::{Deserialize, Serialize};

/// `f` on the app's stepping threads. Natively with the `parallel` feature that is a pool of every
/// core but one: the renderer keeps working on the last frame while the next one steps (a
/// software renderer on all cores), and a stage spread over threads waits for its slowest part,
/// so a stage that needs a core the renderer holds stalls. Under Xvfb on 2 cores (lavapipe), 1,000
/// AUVs at speed `max` advanced 5.3 s in 25 s with the global pool's two threads and 7.9 s on one.
/// Elsewhere, the calling thread.
pub fn on_stepping_threads<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        static POOL: std::sync::OnceLock<Option<rayon::ThreadPool>> = std::sync::OnceLock::new();
        let pool = POOL.get_or_init(|| {
            let n = std::thread::available_parallelism()
                .map_or(1, |n| n.get().saturating_sub(1).max(1));
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .thread_name(|i| format!("stepping-{i}"))
                .build()
                .ok()
        });
        if let Some(pool) = pool {
            return pool.install(f);
        }
    }
    f()
}

/// Something stepped at a fixed dt: one run, or a comparison's runs in lockstep.
pub trait Steps {
    /// The fixed step [s].
    fn dt_secs(&self) -> f64;
    /// One step of dt.
    fn step(&mut self) -> Result<(), SimError>;
}

impl Steps for Run {
    fn dt_secs(&self) -> f64 {
        self.sim().dt_secs()
    }

    fn step(&mut self) -> Result<(), SimError> {
        Run::step(self)
    }
}

/// Simulation speed relative to real time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Speed {
    /// Simulated seconds per real second.
    Factor(f64),
    /// As fast as the frame budget allows.
    Max,
}

impl Speed {
    /// The choices offered in the UI.
    pub const CHOICES: [Speed; 8] = [
        Speed::Factor(0.1),
        Speed::Factor(0.25),
        Speed::Factor(0.5),
        Speed::Factor(1.0),
        Speed::Factor(2.0),
        Speed::Factor(5.0),
        Speed::Factor(10.0),
        Speed::Max,
    ];

    /// Label for menus, e.g. "0.25×" or "max".
    pub fn label(self) -> String {
        match self {
            Speed::Factor(f) => format!("{f}×"),
            Speed::Max => "max".to_owned(),
        }
    }

    /// From `max` or a positive factor (`2`, `0.5`, `2x`), as `CONTAINMENT_SPEED` and `?speed=` give it.
    pub fn parse(text: &str) -> Result<Speed, String> {
        let t = text.trim();
        if t.eq_ignore_ascii_case("max") {
            return Ok(Speed::Max);
        }
        let number = t.trim_end_matches(['x', 'X', '×']);
        match number.parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 && f <= 1000.0 => Ok(Speed::Factor(f)),
            _ => Err(format!(
                "speed '{text}' is not 'max' or a factor between 0 and 1000 (e.g. 1, 0.5, 10)"
            )),
        }
    }
}

/// Real time longer than this between two frames (a stall, a hidden tab) is not owed to the simulation [s].
const MAX_FRAME_SECS: f64 = 0.25;
/// Largest stepping budget of one frame when frames are slow [s].
pub const MAX_BUDGET_SECS: f64 = 0.03;
/// At maximum speed the frames stay shorter than this [s]: the stepping budget grows while frames
/// are shorter than [`MAX_SPEED_GROW_SECS`] and shrinks when one is longer than this.
pub const MAX_SPEED_FRAME_SECS: f64 = 0.045;
/// At maximum speed the stepping budget grows while frames take less than this [s].
const MAX_SPEED_GROW_SECS: f64 = 0.035;
/// How much the maximum-speed budget grows per short frame [s].
const MAX_SPEED_GROW_STEP_SECS: f64 = 0.000_5;
/// Longer gaps than this (a suspended laptop) are left out of the real-time meter [s].
const MAX_METERED_SECS: f64 = 5.0;
/// Hard cap on steps in one frame, whatever the clock says.
const MAX_STEPS_PER_FRAME: u64 = 200_000;
/// Time constant of the smoothed real-time factor [s of real time].
const SMOOTHING_SECS: f64 = 1.0;

/// Frames counted by [`FrameMeter`] for its worst and mean interval.
const FRAME_WINDOW: usize = 60;

/// The frame intervals: a smoothed fps and the worst and mean of the last [`FRAME_WINDOW`] frames.
#[derive(Clone, Debug, Default)]
pub struct FrameMeter {
    fps: f64,
    recent: std::collections::VecDeque<f64>,
}

impl FrameMeter {
    /// A frame `real_dt` seconds after the previous one (ignored unless positive and finite).
    pub fn record(&mut self, real_dt: f64) {
        if !(real_dt > 0.0 && real_dt.is_finite()) {
            return;
        }
        let inst = 1.0 / real_dt;
        self.fps = if self.fps > 0.0 {
            0.95 * self.fps + 0.05 * inst
        } else {
            inst
        };
        if self.recent.len() == FRAME_WINDOW {
            self.recent.pop_front();
        }
        self.recent.push_back(real_dt);
    }

    /// Frames per second (smoothed).
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The longest of the last frames [s] (0 before the first).
    pub fn worst_secs(&self) -> f64 {
        self.recent.iter().copied().fold(0.0, f64::max)
    }

    /// The mean of the last frames [s] (0 before the first).
    pub fn mean_secs(&self) -> f64 {
        if self.recent.is_empty() {
            0.0
        } else {
            self.recent.iter().sum::<f64>() / self.recent.len() as f64
        }
    }
}

/// What one frame of stepping did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameOutcome {
    /// Steps taken this frame.
    pub steps: u64,
    /// The budget ended the frame before the owed time was simulated.
    pub budget_hit: bool,
    /// The run stopped with an error (the state is the one before the failed step).
    pub error: Option<SimError>,
}

/// The accumulator and the achieved-speed meter.
#[derive(Clone, Debug)]
pub struct Stepper {
    /// Simulated time owed to the run [s].
    owed_secs: f64,
    /// Stepping budget per frame [s of real time] at high frame rates.
    pub budget_secs: f64,
    /// When frames are slow anyway (a software renderer), the simulation may use this share of
    /// the frame interval instead, up to [`MAX_BUDGET_SECS`]; 0 turns the adaptation off.
    pub frame_share: f64,
    sim_sum: f64,
    real_sum: f64,
    /// The last frames could not simulate what was asked (smoothed over a few frames).
    behind_frames: u32,
    /// At maximum speed: the stepping budget that keeps frames under [`MAX_SPEED_FRAME_SECS`],
    /// learnt from the frame intervals (the drawing's cost is not known in advance) [s].
    learnt_max_budget_secs: f64,
    /// The budget the last frame at maximum speed had [s].
    max_speed_budget_secs: f64,
}

impl Default for Stepper {
    fn default() -> Self {
        Self {
            owed_secs: 0.0,
            budget_secs: 0.008,
            frame_share: 0.3,
            sim_sum: 0.0,
            real_sum: 0.0,
            behind_frames: 0,
            learnt_max_budget_secs: MAX_BUDGET_SECS,
            max_speed_budget_secs: MAX_BUDGET_SECS,
        }
    }
}

impl Stepper {
    /// Forget owed time (after pause, reset, scrubbing).
    pub fn clear_debt(&mut self) {
        self.owed_secs = 0.0;
    }

    /// Reset the meter as well.
    pub fn reset(&mut self) {
        *self = Self {
            budget_secs: self.budget_secs,
            frame_share: self.frame_share,
            ..Self::default()
        };
    }

    /// Achieved simulated seconds per real second, smoothed over about a second.
    pub fn real_time_factor(&self) -> f64 {
        if self.real_sum > 1e-9 {
            self.sim_sum / self.real_sum
        } else {
            0.0
        }
    }

    /// The stepping budget the last frame at maximum speed had [s].
    pub fn max_speed_budget_secs(&self) -> f64 {
        self.max_speed_budget_secs
    }

    /// Whether the simulation is currently slower than asked.
    pub fn behind(&self) -> bool {
        self.behind_frames > 0
    }

    /// Feed the meter with a frame in which the run was not stepping (paused).
    pub fn idle(&mut self, real_dt: f64) {
        self.owed_secs = 0.0;
        self.behind_frames = 0;
        self.meter(0.0, real_dt);
    }

    fn meter(&mut self, sim_advanced: f64, real_dt: f64) {
        // The meter sees the real frame time (slow frames count), only absurd gaps are cut.
        let real_dt = if real_dt.is_finite() {
            real_dt.clamp(0.0, MAX_METERED_SECS)
        } else {
            0.0
        };
        let decay = (-real_dt / SMOOTHING_SECS).exp();
        self.sim_sum = self.sim_sum * decay + sim_advanced;
        self.real_sum = self.real_sum * decay + real_dt;
    }

    /// Advance `run` for a frame that took `real_dt` seconds at `speed`. `elapsed()` returns the
    /// real seconds spent since the frame's stepping began (a monotonic clock).
    pub fn advance(
        &mut self,
        run: &mut impl Steps,
        real_dt: f64,
        speed: Speed,
        mut elapsed: impl FnMut() -> f64,
    ) -> FrameOutcome {
        let raw_dt = if real_dt.is_finite() {
            real_dt.max(0.0)
        } else {
            0.0
        };
        // Frames slower than MAX_FRAME_SECS owe only that much: the rest is lost (and reported).
        let frame_too_slow = raw_dt > MAX_FRAME_SECS;
        let real_dt = raw_dt.min(MAX_FRAME_SECS);
        let dt = run.dt_secs();
        let wanted = match speed {
            Speed::Factor(f) => {
                self.owed_secs += real_dt * f.max(0.0);
                // A tiny epsilon so 0.016 s owed at dt = 0.001 gives 16 steps, not 15.
                ((self.owed_secs / dt) + 1e-9).floor().max(0.0) as u64
            }
            Speed::Max => MAX_STEPS_PER_FRAME,
        }
        .min(MAX_STEPS_PER_FRAME);
        // Max learns a budget that keeps frames short; when the drawing alone takes longer than
        // that (a software renderer), it still gets what a factor speed would, never less.
        let budget = match speed {
            Speed::Factor(_) => self.frame_budget(real_dt),
            Speed::Max => {
                let b = self
                    .learn_max_speed_budget(raw_dt)
                    .max(self.frame_budget(real_dt));
                self.max_speed_budget_secs = b;
                b
            }
        };
        let mut out = FrameOutcome::default();
        while out.steps < wanted {
            if elapsed() >= budget {
                out.budget_hit = true;
                break;
            }
            if let Err(e) = run.step() {
                out.error = Some(e);
                break;
            }
            out.steps += 1;
        }
        match speed {
            Speed::Factor(_) => {
                self.owed_secs -= out.steps as f64 * dt;
                if out.budget_hit || out.error.is_some() {
                    // Drop what cannot be caught up with: the UI stays responsive.
                    self.owed_secs = self.owed_secs.min(dt);
                }
                self.owed_secs = self.owed_secs.max(0.0);
                self.behind_frames = if out.budget_hit || frame_too_slow {
                    30
                } else {
                    self.behind_frames.saturating_sub(1)
                };
            }
            Speed::Max => {
                self.owed_secs = 0.0;
                self.behind_frames = 0;
            }
        }
        self.meter(out.steps as f64 * dt, raw_dt);
        out
    }

    /// The stepping budget of a frame `real_dt` after the last at a factor speed: the normal
    /// budget, or a share of a slow frame's interval up to [`MAX_BUDGET_SECS`].
    fn frame_budget(&self, real_dt: f64) -> f64 {
        self.budget_secs
            .max((self.frame_share * real_dt).min(MAX_BUDGET_SECS))
    }

    /// At maximum speed the simulation may use most of a frame: the budget grows by a little
    /// while frames are short and shrinks by a fifth after a frame longer than
    /// [`MAX_SPEED_FRAME_SECS`] (drawing many vehicles in software costs tens of ms), never below
    /// the normal budget.
    fn learn_max_speed_budget(&mut self, frame_secs: f64) -> f64 {
        let b = self.learnt_max_budget_secs;
        let b = if frame_secs > MAX_SPEED_FRAME_SECS {
            0.8 * b
        } else if frame_secs < MAX_SPEED_GROW_SECS {
            b + MAX_SPEED_GROW_STEP_SECS
        } else {
            b
        };
        self.learnt_max_budget_secs = b.clamp(self.budget_secs, MAX_SPEED_FRAME_SECS);
        self.learnt_max_budget_secs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    fn demo() -> Run {
        let s = presets::get("demo-2d").expect("preset");
        Run::new(&s, 1 << 20).expect("valid")
    }

    #[test]
    fn steps_follow_real_time_times_speed() {
        // At 1× with an unlimited budget, 0.1 s of frames at dt = 1 ms is exactly 100 steps.
        let mut run = demo();
        let mut st = Stepper {
            budget_secs: f64::INFINITY,
            ..Stepper::default()
        };
        let mut steps = 0;
        for _ in 0..10 {
            steps += st.advance(&mut run, 0.01, Speed::Factor(1.0), || 0.0).steps;
        }
        assert_eq!(steps, 100);
        assert_eq!(run.sim().step_index(), 100);
        // At 0.25× the same frames give a quarter of the steps.
        let mut st = Stepper {
            budget_secs: f64::INFINITY,
            ..Stepper::default()
        };
        let before = run.sim().step_index();
        for _ in 0..10 {
            st.advance(&mut run, 0.01, Speed::Factor(0.25), || 0.0);
        }
        assert_eq!(run.sim().step_index() - before, 25);
    }

    #[test]
    fn budget_caps_a_frame_and_drops_the_debt() {
        // A clock that says each step costs 1 ms with a 5 ms budget: at most 5 steps per frame,
        // reported as behind, and the debt does not accumulate across frames.
        let mut run = demo();
        let mut st = Stepper {
            budget_secs: 0.005,
            frame_share: 0.0,
            ..Stepper::default()
        };
        for _ in 0..20 {
            let mut calls = 0.0;
            let out = st.advance(&mut run, 0.1, Speed::Factor(10.0), || {
                let t = calls * 0.001;
                calls += 1.0;
                t
            });
            assert!(out.steps <= 5);
            assert!(out.budget_hit);
        }
        assert!(st.behind());
        assert!(st.owed_secs <= run.sim().dt_secs());
        let rtf = st.real_time_factor();
        assert!(rtf > 0.0 && rtf < 1.0, "achieved factor {rtf}");
    }

    #[test]
    fn slow_frames_get_a_larger_share_of_their_interval() {
        // At 10 fps (0.1 s frames) the budget grows from 8 ms to 30 % of the frame, capped at 30 ms.
        let mut run = demo();
        let mut st = Stepper::default();
        let fast = Speed::Factor(1000.0);
        let mut calls = 0.0;
        let out = st.advance(&mut run, 0.1, fast, || {
            let t = calls * 0.001;
            calls += 1.0;
            t
        });
        assert_eq!(out.steps, 30);
        let mut calls = 0.0;
        let out = st.advance(&mut run, 1.0 / 60.0, fast, || {
            let t = calls * 0.001;
            calls += 1.0;
            t
        });
        assert_eq!(out.steps, 8);
    }

    /// Steps one frame of `frame_secs` at maximum speed with a clock that says each step costs 1 ms.
    fn max_speed_frame(st: &mut Stepper, run: &mut Run, frame_secs: f64) -> u64 {
        let mut calls = 0.0;
        st.advance(run, frame_secs, Speed::Max, || {
            let t = calls * 0.001;
            calls += 1.0;
            t
        })
        .steps
    }

    #[test]
    fn max_speed_uses_most_of_short_frames_and_backs_off_from_long_ones() {
        let mut run = demo();
        let mut st = Stepper::default();
        // Short frames (20 ms): the budget grows from 30 ms to the 45 ms cap, 0.5 ms a frame.
        let first = max_speed_frame(&mut st, &mut run, 0.02);
        assert_eq!(first, 31);
        let mut last = first;
        for _ in 0..60 {
            last = max_speed_frame(&mut st, &mut run, 0.02);
        }
        assert_eq!(last, 45);
        assert!((st.max_speed_budget_secs() - MAX_SPEED_FRAME_SECS).abs() < 1e-12);
        // Frames of 40 ms (between 35 and 45) hold it.
        assert_eq!(max_speed_frame(&mut st, &mut run, 0.04), 45);
        // A 60 ms frame (the drawing got expensive) takes a fifth off each time, down to what a
        // factor speed gets from such a frame (30 % of it, 18 ms) and never below it.
        assert_eq!(max_speed_frame(&mut st, &mut run, 0.06), 36);
        for _ in 0..20 {
            max_speed_frame(&mut st, &mut run, 0.06);
        }
        assert_eq!(max_speed_frame(&mut st, &mut run, 0.06), 18);
        assert!((st.learnt_max_budget_secs - 0.008).abs() < 1e-12);
        assert!((st.max_speed_budget_secs() - 0.018).abs() < 1e-12);
        assert!(!st.behind(), "maximum speed is never 'behind'");
    }

    #[test]
    fn max_speed_is_never_slower_than_a_factor_when_drawing_alone_is_slow() {
        // 140 ms frames (1,000 AUVs drawn by a software renderer): frames cannot be kept short,
        // so max steps as much as the fastest factor speed would (30 ms), not the 8 ms floor.
        let mut run = demo();
        let (mut max, mut factor) = (Stepper::default(), Stepper::default());
        for _ in 0..40 {
            let m = max_speed_frame(&mut max, &mut run, 0.14);
            let mut calls = 0.0;
            let f = factor
                .advance(&mut run, 0.14, Speed::Factor(1000.0), || {
                    let t = calls * 0.001;
                    calls += 1.0;
                    t
                })
                .steps;
            assert!(m >= f, "max took {m} steps, a factor speed {f}");
            assert_eq!(f, 30);
        }
    }

    #[test]
    fn frame_meter_keeps_the_worst_of_the_last_frames() {
        let mut m = FrameMeter::default();
        assert_eq!((m.worst_secs(), m.mean_secs(), m.fps()), (0.0, 0.0, 0.0));
        m.record(0.2);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            m.record(bad);
        }
        assert_eq!(m.worst_secs(), 0.2);
        assert!((m.fps() - 5.0).abs() < 1e-12);
        for _ in 0..FRAME_WINDOW {
            m.record(0.02);
        }
        // The slow frame has left the window.
        assert_eq!(m.worst_secs(), 0.02);
        assert!((m.mean_secs() - 0.02).abs() < 1e-12);
    }

    #[test]
    fn speeds_parse_from_text() {
        assert_eq!(Speed::parse("max"), Ok(Speed::Max));
        assert_eq!(Speed::parse(" MAX "), Ok(Speed::Max));
        assert_eq!(Speed::parse("2"), Ok(Speed::Factor(2.0)));
        assert_eq!(Speed::parse("0.5x"), Ok(Speed::Factor(0.5)));
        assert_eq!(Speed::parse("10×"), Ok(Speed::Factor(10.0)));
        for bad in ["", "0", "-1", "fast", "NaN", "inf", "1e9"] {
            let e = Speed::parse(bad).expect_err(bad);
            assert!(e.contains("'max' or a factor"), "{bad}: {e}");
        }
    }

    #[test]
    fn huge_or_broken_frame_times_are_bounded() {
        // A stalled frame (2 s) or a NaN dt never asks for more than MAX_FRAME_SECS of simulation.
        let mut run = demo();
        let mut st = Stepper {
            budget_secs: f64::INFINITY,
            ..Stepper::default()
        };
        let out = st.advance(&mut run, 2.0, Speed::Factor(1.0), || 0.0);
        assert_eq!(out.steps, 250);
        // …and such slow frames are reported: 0.25 s simulated in 2 s of real time.
        assert!(st.behind());
        assert!(
            (st.real_time_factor() - 0.125).abs() < 1e-9,
            "{}",
            st.real_time_factor()
        );
        let out = st.advance(&mut run, f64::NAN, Speed::Factor(1.0), || 0.0);
        assert_eq!(out.steps, 0);
    }
}
