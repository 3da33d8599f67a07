//! Running a sweep's runs: one [`Row`] of metrics per run, on one thread or all cores, each
//! cancellable between steps (the app's workers, Python's Ctrl-C) or sliced ([`Job`], the
//! browser's time-sliced sweep).

use super::Plan;
use crate::sim::run::Run;
use crate::sim::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

/// History budget of one sweep run [bytes]: metrics come from the run's clock and maxima, so
/// the history only needs the last samples.
pub const RUN_HISTORY_BYTES: usize = 1 << 20;
/// The metrics a row can record, in column order.
pub const METRICS: &[&str] = &[
    "containment_time_secs",
    "final_e1_norm",
    "max_hull_distance",
    "max_hull_distance_position",
    "peak_force_norm",
    "peak_moment_norm",
];

/// One run's row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Index of the run in the sweep (grid order, first axis slowest).
    pub run: usize,
    /// Its value per axis, as `PATH=VALUE` reads it.
    pub values: Vec<String>,
    /// The disturbance seed the run used.
    pub seed: u64,
    /// The recorded metrics, in [`METRICS`] order (NaN where undefined, e.g. never contained).
    pub metrics: Vec<f64>,
    /// It reached its horizon.
    pub completed: bool,
    /// Why not, if it stopped or was invalid.
    pub error: Option<String>,
    /// FNV-1a of the final state's bits (hex), as in summary.json.
    pub state_digest: String,
}

/// Run `k` of `plan` to its horizon and measure it. An invalid combination or a run that stops
/// is a row that says so, not an error of the sweep.
pub fn run_one(plan: &Plan, k: usize) -> Row {
    run_adjusted(plan, k, |_| {})
}

/// [`run_one`] with `adjust` applied to the run's scenario first (the fuzzer bounds its horizon).
pub fn run_adjusted(plan: &Plan, k: usize, adjust: impl FnOnce(&mut Scenario)) -> Row {
    match Job::start(plan, k, adjust) {
        Ok(mut job) => loop {
            if let Some(row) = job.advance(u64::MAX) {
                return row;
            }
        },
        Err(row) => row,
    }
}

/// [`run_one`], unless `cancel` is set first: it is checked before the run is built and between
/// its steps, so setting it stops every run of a sweep within a step. `None` once cancelled (a run
/// that had not started is not built).
pub fn run_unless(plan: &Plan, k: usize, cancel: &AtomicBool) -> Option<Row> {
    if cancel.load(Ordering::Relaxed) {
        return None;
    }
    match Job::start(plan, k, |_| {}) {
        Ok(mut job) => job.advance_unless(u64::MAX, cancel),
        Err(row) => Some(row),
    }
}

/// `f(k)` for each run index in `todo`, on `threads` threads (all cores by default; `Some(1)`
/// for one) and roughly in the given order, results in the order of `todo`. Each run's row is
/// the same on any number of threads. Without the `parallel` feature (and in the browser) it is
/// sequential.
pub fn map_runs<T: Send>(
    todo: &[usize],
    threads: Option<usize>,
    f: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    // rayon is a native dependency only (see Cargo.toml).
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    if threads != Some(1) {
        use rayon::prelude::*;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build();
        if let Ok(pool) = pool {
            // One run per task: runs differ in length by orders of magnitude.
            return pool.install(|| todo.par_iter().with_max_len(1).map(|&k| f(k)).collect());
        }
    }
    let _ = threads;
    todo.iter().map(|&k| f(k)).collect()
}

/// One run of a sweep, stepped to its horizon in slices of steps: the sweep panel without
/// worker threads (the browser's) steps jobs a few milliseconds per frame, and [`run_one`] and
/// [`run_unless`] step one at once; the steps, and so the row, are the same.
pub struct Job {
    run: Run,
    k: usize,
    values: Vec<String>,
    seed: u64,
    /// The horizon as a step index (as [`Run::run_to`] rounds it).
    target: u64,
}

impl Job {
    /// Build run `k` of `plan` (with `adjust` applied to its scenario); an invalid combination
    /// is its row at once.
    pub fn start(plan: &Plan, k: usize, adjust: impl FnOnce(&mut Scenario)) -> Result<Self, Row> {
        let values: Vec<String> = plan.point(k).iter().map(|l| l.text.clone()).collect();
        let failed = |seed: u64, why: String| Row {
            run: k,
            values: values.clone(),
            seed,
            metrics: vec![f64::NAN; METRICS.len()],
            completed: false,
            error: Some(why),
            state_digest: String::new(),
        };
        let mut s = match plan.scenario(k) {
            Ok(s) => s,
            Err(e) => return Err(failed(plan.base.seed, format!("invalid: {e}"))),
        };
        adjust(&mut s);
        let run = match Run::new(&s, RUN_HISTORY_BYTES) {
            Ok(r) => r,
            Err(report) => {
                return Err(failed(
                    s.seed,
                    format!("invalid: {}", report.to_string().replace('\n', "; ")),
                ));
            }
        };
        let target = (s.integration.t_end_secs / run.sim().dt_secs()).round() as u64;
        Ok(Self {
            run,
            k,
            values,
            seed: s.seed,
            target,
        })
    }

    /// Take up to `steps` more steps; the row once the run has reached its horizon or stopped.
    pub fn advance(&mut self, steps: u64) -> Option<Row> {
        self.advance_unless(steps, &AtomicBool::new(false))
    }

    /// [`Job::advance`], stopping (with `None`) at the first step at which `cancel` is set.
    pub fn advance_unless(&mut self, steps: u64, cancel: &AtomicBool) -> Option<Row> {
        let stop = self
            .run
            .sim()
            .step_index()
            .saturating_add(steps)
            .min(self.target);
        while self.run.sim().step_index() < stop {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            if let Err(e) = self.run.step() {
                return Some(self.row(Some(e.to_string())));
            }
        }
        (self.run.sim().step_index() >= self.target).then(|| self.row(None))
    }

    fn row(&self, error: Option<String>) -> Row {
        let run = &self.run;
        let latest = run.latest();
        let (maxf, maxm) = run.max_effort();
        let fold = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
        let metrics = vec![
            run.containment_time().unwrap_or(f64::NAN),
            latest.map_or(f64::NAN, |x| x.e1_norm),
            latest.map_or(f64::NAN, |x| fold(&x.hull_distance_configuration)),
            latest.map_or(f64::NAN, |x| fold(&x.hull_distance_position)),
            fold(maxf),
            fold(maxm),
        ];
        Row {
            run: self.k,
            values: self.values.clone(),
            seed: self.seed,
            metrics,
            completed: error.is_none(),
            error,
            state_digest: crate::digest::hex(crate::digest::state_digest(run.sim().state())),
        }
    }
}

/// The columns of `results.csv` for a sweep over `paths` (the CLI's file and the app's export).
pub fn header(paths: &[String]) -> Vec<String> {
    let mut h = vec!["run".to_owned()];
    h.extend(paths.iter().cloned());
    // The seed each run used, unless it is an axis already.
    if !paths.iter().any(|p| p == "seed") {
        h.push("seed".into());
    }
    h.extend(METRICS.iter().map(|m| (*m).to_owned()));
    h.extend(["completed", "error", "wall_secs", "state_digest"].map(str::to_owned));
    h
}

impl Row {
    /// The row's cells under [`header`]`(paths)`, with the run's wall time.
    pub fn record(&self, paths: &[String], wall_secs: f64) -> Vec<String> {
        let cell = |v: f64| {
            if v.is_nan() {
                String::new()
            } else {
                v.to_string()
            }
        };
        let mut rec = vec![self.run.to_string()];
        rec.extend(self.values.iter().cloned());
        if !paths.iter().any(|p| p == "seed") {
            rec.push(self.seed.to_string());
        }
        rec.extend(self.metrics.iter().map(|&v| cell(v)));
        rec.push(self.completed.to_string());
        rec.push(self.error.clone().unwrap_or_default());
        rec.push(format!("{wall_secs:.4}"));
        rec.push(self.state_digest.clone());
        rec
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::SweepSpec;

    #[test]
    fn a_run_unless_cancelled_is_the_run_and_a_cancelled_one_is_not_built() {
        let spec = SweepSpec::parse(
            r#"
            base = "demo-2d"
            [axes]
            seed = [1, 2]
            "integration.t_end_secs" = [0.5]
            "#,
        )
        .expect("parses");
        let base = crate::sim::presets::get("demo-2d").expect("preset");
        let plan = Plan::new(&spec, &base).expect("plan");
        let go = AtomicBool::new(false);
        for k in 0..plan.len() {
            let row = run_unless(&plan, k, &go).expect("not cancelled");
            assert!(row.completed, "{row:?}");
            // Debug shows every field, NaN metrics (never contained) included.
            assert_eq!(format!("{row:?}"), format!("{:?}", run_one(&plan, k)));
        }
        assert_eq!(run_unless(&plan, 0, &AtomicBool::new(true)), None);
    }
}
