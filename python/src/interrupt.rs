//! Long calls stay interruptible. The work runs without the GIL on a thread of its own, so other
//! Python threads go on, while the calling thread checks Python's signals every 50 ms: Ctrl-C, or
//! a notebook's "interrupt kernel", stops a run or a sweep within a slice of steps and raises
//! `KeyboardInterrupt`, instead of running to the end (or the user restarting the kernel and
//! losing what it held).

use containment::sim::{Run, SimError};
use containment::sweep::{Job, Plan, Row};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// Set once the user has interrupted; the work checks it between slices of steps.
pub struct Cancel(AtomicBool);

impl Cancel {
    fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Follower-steps between two checks of [`Cancel`]: well under a second of stepping.
const SLICE_FOLLOWER_STEPS: u64 = 200_000;

/// `work` on a thread of its own without the GIL, this thread checking for signals meanwhile. On
/// one, `work`'s [`Cancel`] is set and, once `work` has stopped, the signal's exception (for
/// Ctrl-C, `KeyboardInterrupt`) is returned instead of its result.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&Cancel) -> T + Send,
) -> PyResult<T> {
    let cancel = Cancel(AtomicBool::new(false));
    let cancel = &cancel;
    let (done, finished) = mpsc::channel::<()>();
    py.detach(move || {
        std::thread::scope(|scope| {
            // `done` is dropped with the closure, so a panic ends the wait below as well.
            let worker = scope.spawn(move || {
                let out = work(cancel);
                let _ = done.send(());
                out
            });
            let mut raised = None;
            while let Err(RecvTimeoutError::Timeout) =
                finished.recv_timeout(Duration::from_millis(50))
            {
                if raised.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    cancel.0.store(true, Ordering::Relaxed);
                    raised = Some(e);
                }
            }
            match worker.join() {
                Ok(out) => raised.map_or(Ok(out), Err),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })
    })
}

/// `r` run to `t_end_secs` as [`Run::run_to_pipelined`] does in one call (the same steps and
/// samples), in slices of about [`SLICE_FOLLOWER_STEPS`], stopping early once cancelled.
pub fn run_to(r: &mut Run, t_end_secs: f64, cancel: &Cancel) -> Result<(), SimError> {
    let dt = r.sim().dt_secs();
    let target = (t_end_secs / dt).round() as u64;
    let per_slice = (SLICE_FOLLOWER_STEPS / r.sim().num_followers().max(1) as u64).max(1);
    while !cancel.is_set() {
        let next = r.sim().step_index().saturating_add(per_slice);
        if next >= target {
            return r.run_to_pipelined(t_end_secs, |_| {}, |_| {});
        }
        // n·dt/dt rounds back to n, so the slice ends exactly at step `next`.
        r.run_to_pipelined(next as f64 * dt, |_| {}, |_| {})?;
    }
    Ok(())
}

/// Run `k` of `plan` as [`containment::sweep::run_one`] does, in slices; `None` once cancelled.
pub fn sweep_run(plan: &Plan, k: usize, cancel: &Cancel) -> Option<Row> {
    // The runs not yet started are skipped without building them.
    if cancel.is_set() {
        return None;
    }
    let mut job = match Job::start(plan, k, |_| {}) {
        Ok(job) => job,
        Err(row) => return Some(row),
    };
    let per_slice = (SLICE_FOLLOWER_STEPS / job.num_followers().max(1) as u64).max(1);
    while !cancel.is_set() {
        if let Some(row) = job.advance(per_slice) {
            return Some(row);
        }
    }
    None
}
