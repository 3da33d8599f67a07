//! The Sweep panel's engine: a grid over one or two fields of the running scenario (its live
//! edits included), expanded by [`crate::sweep::Plan`] — the plan `containment sweep` runs, so
//! every cell is the CLI's row for the same values, bit for bit — and run without freezing the UI:
//!
//! - natively on worker threads (all cores but one, which draws), each pulling the next run of the
//!   coarse-to-fine order and stepping it in slices so that a cancel is felt within a slice;
//! - in the browser time-sliced inside frames (a quarter of each frame's time, 10 to 100 ms), since a Web Worker
//!   would need a second wasm instance, its own loader and message passing for what is, per run,
//!   a fraction of a second.
//!
//! Finished rows stay when a sweep is cancelled (a partial sweep still covers the grid coarsely:
//! the order is [`crate::sweep::interleaved`]), and are exported as the CLI's `results.csv`.
//! [`panel`] draws the form and the heatmap.

pub mod panel;

use crate::sim::Scenario;
use crate::sweep::{self, AxisValues, Job, Plan, Row, SweepSpec};
use std::sync::Arc;

/// Cells a sweep in the app may have (larger sweeps belong to `containment sweep`).
pub const MAX_CELLS: usize = 2500;
/// Real seconds of each frame a time-sliced sweep may use, at least: a quarter of the last frame's
/// time, between this and [`MAX_SLICE_SECS`] (a slow, software-rendered frame gives the sweep more
/// time than a 60 fps one, while the share of each frame stays the same).
pub const SLICE_SECS: f64 = 0.010;
/// Real seconds of each frame a time-sliced sweep may use, at most.
pub const MAX_SLICE_SECS: f64 = 0.1;
/// The share of the last frame's time a time-sliced sweep may add.
const SLICE_SHARE: f64 = 0.25;
/// Steps a time-sliced job takes between clock checks.
const SLICE_STEPS: u64 = 200;

/// One axis of the form, as typed (checked when the sweep starts).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisForm {
    /// The field path (`PATH` of `PATH=VALUE`); empty: no second axis.
    pub path: String,
    /// First value.
    pub from: String,
    /// Last value.
    pub to: String,
    /// Number of values.
    pub count: String,
    /// Values spaced evenly on a log scale (numbers > 0).
    pub log: bool,
}

impl AxisForm {
    fn new(path: &str, from: &str, to: &str, count: u32) -> Self {
        Self {
            path: path.to_owned(),
            from: from.to_owned(),
            to: to.to_owned(),
            count: count.to_string(),
            log: false,
        }
    }

    /// The axis's values; `name` ("x axis", "y axis") names the field at fault.
    pub fn values(&self, name: &str) -> Result<AxisValues, String> {
        let count: u32 = self.count.trim().parse().map_err(|_| {
            format!(
                "{name}: the count '{}' is not a whole number (fix: give how many values, e.g. 5)",
                self.count
            )
        })?;
        if count == 0 {
            return Err(format!("{name}: the count is 0 (fix: give at least 1)"));
        }
        let (from, to) = (self.from.trim(), self.to.trim());
        if let (Ok(a), Ok(b), false) = (from.parse::<i64>(), to.parse::<i64>(), self.log) {
            // Whole numbers (a seed, a count): a range with the step that gives `count` values.
            if b < a {
                return Err(format!(
                    "{name}: from {a} to {b} is reversed (fix: write the smaller value first)"
                ));
            }
            let step = if count > 1 {
                ((b - a) / i64::from(count - 1)).max(1)
            } else {
                (b - a).max(1)
            };
            return Ok(AxisValues::Range {
                range: [a, b],
                step: Some(step),
            });
        }
        let num = |s: &str, what: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!("{name}: {what} '{s}' is not a number (fix: type a number, e.g. 0.5)")
                })
        };
        let (a, b) = (num(from, "from")?, num(to, "to")?);
        if self.log {
            if a <= 0.0 || b <= 0.0 {
                return Err(format!(
                    "{name}: a log scale needs values > 0, not {a} and {b} (fix: use positive bounds or untick log)"
                ));
            }
            Ok(AxisValues::Logspace {
                logspace: (a, b, count),
            })
        } else {
            Ok(AxisValues::Linspace {
                linspace: (a, b, count),
            })
        }
    }
}

/// The form: one or two axes, the horizon of each run, the metric shown.
#[derive(Clone, Debug, PartialEq)]
pub struct Form {
    /// The heatmap's columns.
    pub x: AxisForm,
    /// Its rows (an empty path: a single row).
    pub y: AxisForm,
    /// Each run's horizon [s], as typed.
    pub horizon: String,
    /// Index into [`sweep::METRICS`] of the metric coloured.
    pub metric: usize,
}

impl Form {
    /// A form for `base`: its first law gain over ½…2× its value and seeds 1…4, 10 s per run.
    pub fn for_scenario(base: &Scenario) -> Self {
        let fields = panel::numeric_fields(base);
        let gain = fields
            .iter()
            .find(|(p, _)| p.starts_with("controller.gains.") && !p.contains('['))
            .or_else(|| fields.first());
        let x = gain.map_or_else(
            || AxisForm::new("seed", "1", "8", 8),
            |(p, v)| AxisForm::new(p, &short(v * 0.5), &short(v * 2.0), 6),
        );
        Self {
            x,
            y: AxisForm::new("seed", "1", "4", 4),
            horizon: short(base.integration.t_end_secs.min(10.0)),
            metric: sweep::METRICS
                .iter()
                .position(|m| *m == "final_e1_norm")
                .unwrap_or(0),
        }
    }

    /// The sweep the form describes, as a sweep file's contents (base: the running scenario).
    pub fn spec(&self) -> Result<SweepSpec, String> {
        let mut axes = Vec::new();
        for (name, a) in [("x axis", &self.x), ("y axis", &self.y)] {
            if a.path.trim().is_empty() {
                if name == "x axis" {
                    return Err("x axis: no field (fix: pick one, e.g. seed)".into());
                }
                continue;
            }
            axes.push(sweep::Axis {
                path: a.path.trim().to_owned(),
                values: a.values(name)?,
            });
        }
        let horizon: f64 = self
            .horizon
            .trim()
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite() && *t > 0.0)
            .ok_or_else(|| {
                format!(
                    "horizon: '{}' is not a positive number of seconds (fix: e.g. 10)",
                    self.horizon
                )
            })?;
        Ok(SweepSpec {
            base: "the running scenario".into(),
            set: vec![format!("integration.t_end_secs={horizon:?}")],
            mode: sweep::Mode::Grid,
            samples: None,
            lhs_seed: 0,
            axes,
        })
    }
}

/// A number to 4 significant digits, as short as it reads (`0.35`, `150`, `1e-5`).
pub fn short(v: f64) -> String {
    format!("{v:.3e}")
        .parse::<f64>()
        .map_or_else(|_| v.to_string(), |r| r.to_string())
}

/// How the runs are carried out.
enum Engine {
    /// Worker threads (native): they take run indices from `next` and send rows back.
    #[cfg(not(target_arch = "wasm32"))]
    Workers {
        rx: std::sync::mpsc::Receiver<(Row, f64)>,
        cancel: Arc<std::sync::atomic::AtomicBool>,
    },
    /// Inside frames: the job being stepped and when it started.
    Sliced {
        job: Option<Box<(Job, web_time::Instant)>>,
        next: usize,
    },
}

/// A sweep started from the panel: its plan, the rows so far (with each run's wall time), and
/// how it runs.
pub struct Sweep {
    /// The expanded sweep (shared with the worker threads).
    pub plan: Arc<Plan>,
    rows: Vec<Option<(Row, f64)>>,
    finished: usize,
    order: Arc<Vec<usize>>,
    engine: Option<Engine>,
    started: web_time::Instant,
    /// Wall time from start to the last row [s].
    pub wall_secs: f64,
    /// Worker threads (0: time-sliced inside frames).
    threads: usize,
}

impl Drop for Sweep {
    fn drop(&mut self) {
        self.cancel();
    }
}

impl Sweep {
    fn new(plan: Plan, threads: usize) -> Self {
        let plan = Arc::new(plan);
        let order: Arc<Vec<usize>> = Arc::new(plan.order().collect());
        let mut s = Self {
            rows: vec![None; plan.len()],
            finished: 0,
            order,
            engine: None,
            started: web_time::Instant::now(),
            wall_secs: 0.0,
            plan,
            threads: if cfg!(target_arch = "wasm32") {
                0
            } else {
                threads
            },
        };
        s.engine = Some(s.spawn(threads));
        s
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn spawn(&self, threads: usize) -> Engine {
        use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
        if threads == 0 {
            return Engine::Sliced { job: None, next: 0 };
        }
        let (tx, rx) = std::sync::mpsc::channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let next = Arc::new(AtomicUsize::new(0));
        for _ in 0..threads {
            let (plan, order, tx, cancel, next) = (
                Arc::clone(&self.plan),
                Arc::clone(&self.order),
                tx.clone(),
                Arc::clone(&cancel),
                Arc::clone(&next),
            );
            std::thread::spawn(move || {
                while let Some(&k) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let t0 = web_time::Instant::now();
                    let Some(row) = sweep::run_unless(&plan, k, &cancel) else {
                        return;
                    };
                    if tx.send((row, t0.elapsed().as_secs_f64())).is_err() {
                        return;
                    }
                }
            });
        }
        Engine::Workers { rx, cancel }
    }

    #[cfg(target_arch = "wasm32")]
    fn spawn(&self, _threads: usize) -> Engine {
        Engine::Sliced { job: None, next: 0 }
    }

    /// Take the rows finished since the last call (workers), or step the sweep for up to
    /// `budget_secs` (time-sliced). Returns whether it is still running.
    fn poll(&mut self, budget_secs: f64) -> bool {
        let mut done = Vec::new();
        match &mut self.engine {
            None => return false,
            #[cfg(not(target_arch = "wasm32"))]
            Some(Engine::Workers { rx, .. }) => done.extend(rx.try_iter()),
            Some(Engine::Sliced { job, next }) => {
                let t0 = web_time::Instant::now();
                while t0.elapsed().as_secs_f64() < budget_secs {
                    if job.is_none() {
                        let Some(&k) = self.order.get(*next) else {
                            break;
                        };
                        *next += 1;
                        match Job::start(&self.plan, k, |_| {}) {
                            Ok(j) => *job = Some(Box::new((j, web_time::Instant::now()))),
                            Err(row) => done.push((row, 0.0)),
                        }
                    }
                    if let Some(b) = job
                        && let Some(row) = b.0.advance(SLICE_STEPS)
                    {
                        done.push((row, b.1.elapsed().as_secs_f64()));
                        *job = None;
                    }
                }
            }
        }
        for (row, wall) in done {
            let k = row.run;
            if self.rows.get(k).is_some_and(Option::is_none) {
                self.finished += 1;
            }
            if let Some(slot) = self.rows.get_mut(k) {
                *slot = Some((row, wall));
            }
            self.wall_secs = self.started.elapsed().as_secs_f64();
        }
        if self.finished == self.rows.len() {
            self.engine = None;
        }
        self.engine.is_some()
    }

    /// Stop: no new run starts, the one in flight is dropped; the rows so far stay.
    pub fn cancel(&mut self) {
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(Engine::Workers { cancel, .. }) = &self.engine {
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        self.engine = None;
    }

    /// Whether runs are still going.
    pub fn running(&self) -> bool {
        self.engine.is_some()
    }

    /// Worker threads (0: time-sliced in frames).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs finished and runs in all.
    pub fn progress(&self) -> (usize, usize) {
        (self.finished, self.rows.len())
    }

    /// Run `k`'s row, once it has finished.
    pub fn row(&self, k: usize) -> Option<&Row> {
        self.rows.get(k)?.as_ref().map(|(r, _)| r)
    }

    /// The finished rows as the CLI's `results.csv` (sorted by run; the header of
    /// [`sweep::header`]).
    pub fn results_csv(&self) -> Result<Vec<u8>, String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let e = |e: csv::Error| format!("results.csv: {e}");
        w.write_record(sweep::header(&self.plan.paths)).map_err(e)?;
        for (row, wall) in self.rows.iter().flatten() {
            w.write_record(row.record(&self.plan.paths, *wall))
                .map_err(e)?;
        }
        w.into_inner().map_err(|e| format!("results.csv: {e}"))
    }
}

/// The panel's state: the form, the current (or last) sweep, the cell loaded into the view.
pub struct SweepPanel {
    /// The form (filled for the running scenario the first time the tab is shown).
    pub form: Option<Form>,
    /// The current or last sweep.
    pub sweep: Option<Sweep>,
    /// Why the last start was refused (also shown in the banner).
    pub error: Option<String>,
    /// The run whose scenario was loaded into the main view.
    pub loaded: Option<usize>,
    /// Worker threads natively (0: time-sliced inside frames, as in the browser).
    pub threads: usize,
}

impl Default for SweepPanel {
    fn default() -> Self {
        Self {
            form: None,
            sweep: None,
            error: None,
            loaded: None,
            threads: default_threads(),
        }
    }
}

/// All cores but one (the one drawing), at least one; none in the browser.
fn default_threads() -> usize {
    if cfg!(target_arch = "wasm32") {
        0
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get().saturating_sub(1).max(1))
    }
}

impl SweepPanel {
    /// Start the form's sweep over `base` (replacing the last one). Refused — with the field
    /// named and nothing changed — when the form does not describe a valid sweep or it has
    /// more than [`MAX_CELLS`] runs.
    pub fn start(&mut self, base: &Scenario) -> Result<(), String> {
        let form = self
            .form
            .get_or_insert_with(|| Form::for_scenario(base))
            .clone();
        let r = form
            .spec()
            .and_then(|spec| Plan::new(&spec, base).map_err(|e| e.to_string()))
            .and_then(|plan| {
                if plan.len() > MAX_CELLS {
                    Err(format!(
                        "the grid has {} runs, more than the app's {MAX_CELLS} (fix: fewer values, or write a sweep file for `containment sweep`)",
                        plan.len()
                    ))
                } else {
                    Ok(plan)
                }
            });
        match r {
            Ok(plan) => {
                self.sweep = Some(Sweep::new(plan, self.threads));
                self.error = None;
                self.loaded = None;
                Ok(())
            }
            Err(e) => {
                self.error = Some(e.clone());
                Err(e)
            }
        }
    }

    /// The per-frame work after a frame of `real_dt` seconds: collect (or step, time-sliced)
    /// finished runs. Returns whether a sweep is running (the app keeps repainting).
    pub fn poll(&mut self, real_dt: f64) -> bool {
        let budget = if real_dt.is_finite() {
            (SLICE_SHARE * real_dt).clamp(SLICE_SECS, MAX_SLICE_SECS)
        } else {
            SLICE_SECS
        };
        self.sweep.as_mut().is_some_and(|s| s.poll(budget))
    }

    /// Whether a sweep is running.
    pub fn running(&self) -> bool {
        self.sweep.as_ref().is_some_and(Sweep::running)
    }
}
