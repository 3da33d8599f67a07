//! Long calls stay interruptible. The work runs without the GIL on a thread of its own, so other
//! Python threads go on, while the calling thread checks Python's signals every 50 ms: Ctrl-C, or
//! a notebook's "interrupt kernel", stops a run or a sweep within a step and raises
//! `KeyboardInterrupt`, instead of running to the end (or the user restarting the kernel and
//! losing what it held).

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// `work` on a thread of its own without the GIL, this thread checking for signals meanwhile. On
/// one, the flag handed to `work` is set (the core's runs and sweeps check it once a step) and,
/// once `work` has stopped, the signal's exception (for Ctrl-C, `KeyboardInterrupt`) is returned
/// instead of its result.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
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
                    cancel.store(true, Ordering::Relaxed);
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
