//! `Run::run_to_pipelined` (samples finished and recorded on a second thread, as `containment
//! run` does) leaves a run exactly as `Run::run_to_tapped` does: the same history, tapped samples,
//! clock, maxima, final state and error, also when a sample turns out not to be finite while the
//! stepping thread has already gone on.

use containment::sim::metrics::Sample;
use containment::sim::presets;
use containment::sim::scenario::Scenario;
use containment::sim::{Run, SimError};

struct Outcome {
    run: Run,
    tapped: Vec<Sample>,
    result: Result<(), SimError>,
}

fn outcome(
    s: &Scenario,
    drive: impl FnOnce(&mut Run, &mut Vec<Sample>) -> Result<(), SimError>,
) -> Outcome {
    let mut run = Run::new(s, 64 << 20).expect("valid scenario");
    let mut tapped = Vec::new();
    let result = drive(&mut run, &mut tapped);
    Outcome {
        run,
        tapped,
        result,
    }
}

fn both(s: &Scenario, t_end: f64) -> (Outcome, Outcome) {
    (
        outcome(s, |run, tapped| {
            run.run_to_tapped(t_end, |_| {}, |s| tapped.push(s.clone()))
        }),
        outcome(s, |run, tapped| {
            run.run_to_pipelined(t_end, |_| {}, |s| tapped.push(s.clone()))
        }),
    )
}

fn assert_same(name: &str, a: &Outcome, b: &Outcome) {
    assert_eq!(a.result, b.result, "{name}: result");
    assert_eq!(a.tapped.len(), b.tapped.len(), "{name}: samples tapped");
    assert!(a.tapped == b.tapped, "{name}: tapped samples differ");
    let (ra, rb) = (&a.run, &b.run);
    assert_eq!(
        ra.recorder().samples().len(),
        rb.recorder().samples().len(),
        "{name}: history length"
    );
    assert!(
        ra.recorder().samples() == rb.recorder().samples(),
        "{name}: history differs"
    );
    assert_eq!(ra.latest(), rb.latest(), "{name}: latest sample");
    assert_eq!(
        ra.containment_time(),
        rb.containment_time(),
        "{name}: clock"
    );
    assert_eq!(ra.max_effort(), rb.max_effort(), "{name}: effort maxima");
    assert_eq!(ra.actuation(), rb.actuation(), "{name}: actuation tally");
    assert_eq!(ra.sim().step_index(), rb.sim().step_index(), "{name}: step");
    let bits = |r: &Run| {
        r.sim()
            .state()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(ra), bits(rb), "{name}: final state");
}

/// Whole runs: the paper preset, delayed channels (whose state is kept in keyframes only) and
/// saturating actuators, each over more than one batch of samples.
#[test]
fn a_pipelined_run_equals_a_run_on_one_thread() {
    for name in ["paper", "paper-delay", "paper-saturated"] {
        let s = presets::get(name).expect("preset");
        let (a, b) = both(&s, 15.0);
        assert!(a.result.is_ok(), "{name}: {:?}", a.result);
        assert!(
            a.tapped.len() >= 1_000,
            "{name}: {} samples",
            a.tapped.len()
        );
        assert_same(name, &a, &b);
    }
}

/// Double integrators with dt = 0.5 s diverge under RK4: τ's norm overflows in a sample at
/// t = 14 s while the state is still finite, so the pipelined run finds it on its second thread
/// after the stepping thread has gone on (until the state itself overflows), and must end at that
/// sample's instant with its error, as on one thread.
#[test]
fn a_pipelined_run_stops_where_a_sample_stops_being_finite() {
    let mut s = presets::get("paper-double").expect("preset");
    s.integration.dt_secs = 0.5;
    let (a, b) = both(&s, 60.0);
    match &a.result {
        Err(SimError::Diverged { what, t_secs, .. }) => assert!(
            what.contains("norm is not finite") && *t_secs < 60.0,
            "{what} at {t_secs}"
        ),
        other => panic!("expected a sample that is not finite, got {other:?}"),
    }
    assert_same("paper-double, dt = 0.5", &a, &b);
}

/// A run told to stop (here by its own progress callback, at a known step) stops after the step
/// under way with every sample up to it recorded, and a run continued from there is the run of
/// one uninterrupted call, sample for sample and bit for bit.
#[test]
fn a_cancelled_run_stops_at_once_and_continues_as_one_call() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let s = presets::get("paper-delay").expect("preset");
    let t_end = 10.0;
    let whole = outcome(&s, |run, tapped| {
        run.run_to_pipelined(t_end, |_| {}, |s| tapped.push(s.clone()))
    });
    let resumed = outcome(&s, |run, tapped| {
        let cancel = AtomicBool::new(false);
        let mut t_asked = f64::NAN;
        let first = run.run_to_pipelined_unless(
            t_end,
            &cancel,
            |t| {
                if t >= 3.0 && t_asked.is_nan() {
                    t_asked = t;
                    cancel.store(true, Ordering::Relaxed);
                }
            },
            |s| tapped.push(s.clone()),
        );
        // Progress is reported after a step is taken; the loop checks the flag before the next.
        assert_eq!(run.sim().time_secs(), t_asked, "stopped at once");
        assert!(t_asked < t_end, "stopped early at {t_asked}");
        // 3 s is on the sampling grid (every 10 ms), so its sample is the last one tapped.
        let last = tapped.last().map(|s| s.t_secs);
        assert_eq!(last, Some(t_asked), "samples up to the stop are recorded");
        first?;
        run.run_to_pipelined(t_end, |_| {}, |s| tapped.push(s.clone()))
    });
    assert!(whole.result.is_ok(), "{:?}", whole.result);
    assert_same(
        "paper-delay, cancelled at 3 s and continued",
        &whole,
        &resumed,
    );
}
