//! One hour of simulated time through the app's own per-frame path (`ContainmentApp::step_frame`:
//! the fixed-timestep stepper, history recording, checks) with the paper's preset at its dt, under
//! a counting global allocator: once the history has filled its budget (the recorder's first
//! decimation), live heap memory never grows again. Prints a table every 300 s of sim time.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use containment::app::ContainmentApp;
use containment::app::stepper::Speed;

/// System allocator that counts live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let now = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to `System` with the same arguments; the counters are
// bookkeeping only.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            grew(new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

const HOUR_SECS: f64 = 3600.0;
const TABLE_EVERY_SECS: f64 = 300.0;

#[test]
fn an_hour_of_the_paper_keeps_memory_bounded_once_the_history_is_full() {
    // The paper preset (5 AUVs, dt = 1 ms) with t_end = 3,600 s, stepped by the app's frame path
    // at maximum speed until t = 3,600 s. Peak live heap bytes after the recorder first filled
    // its budget stay within 1.1× + 64 KiB of the peak up to that moment: the history recycles
    // its memory, and nothing else (plot buffers, checks, the stepper) accumulates. Then the same
    // for `paper-delay`: its 50 ms ring delay keeps a ring of 52 frames (every follower's q, q̇
    // and message: 52 × 5 × 24 × 8 B = 49.9 kB) in the simulation and in every recorded
    // snapshot, and the recorder keeps fewer samples so that they still fit its budget.
    // Sequential, in one test: the allocator's counters are global.
    for preset in ["paper", "paper-delay"] {
        hour_of(preset);
    }
}

fn hour_of(preset: &str) {
    PEAK.store(LIVE.load(Ordering::Relaxed), Ordering::Relaxed);
    println!("{preset}:");
    let mut s = containment::sim::presets::get(preset).expect("preset");
    s.integration.t_end_secs = HOUR_SECS;
    let dt = s.integration.dt_secs;
    let mut app = ContainmentApp::from_scenario(s).expect("valid");
    app.settings_mut().speed = Speed::Max;
    app.set_playing(true);

    let start = std::time::Instant::now();
    let mut next_row = TABLE_EVERY_SECS;
    let mut peak_when_full: Option<(f64, usize)> = None;
    let mut rows = Vec::new();
    while app.run().sim().time_secs() < HOUR_SECS - 0.5 * dt {
        app.step_frame(1.0 / 60.0);
        assert!(app.error_text().is_none(), "{:?}", app.error_text());
        assert!(
            app.playing(),
            "the app stopped at t = {}",
            app.run().sim().time_secs()
        );
        let t = app.run().sim().time_secs();
        let rec = app.run().recorder();
        if peak_when_full.is_none() && rec.stride() > 1 {
            peak_when_full = Some((t, PEAK.load(Ordering::Relaxed)));
        }
        if t >= next_row {
            rows.push((
                t,
                LIVE.load(Ordering::Relaxed),
                PEAK.load(Ordering::Relaxed),
                rec.samples().len(),
                rec.stride(),
            ));
            next_row += TABLE_EVERY_SECS;
        }
    }
    let wall = start.elapsed().as_secs_f64();

    println!("| sim time [s] | live heap [MiB] | peak so far [MiB] | samples kept | stride |");
    println!("|---|---|---|---|---|");
    for (t, live, peak, n, stride) in &rows {
        let mib = |b: usize| b as f64 / (1 << 20) as f64;
        println!(
            "| {t:.0} | {:.2} | {:.2} | {n} | {stride} |",
            mib(*live),
            mib(*peak)
        );
    }
    let (t_full, peak_full) = peak_when_full.expect("the history filled within the hour");
    let peak_end = PEAK.load(Ordering::Relaxed);
    println!(
        "history first full at t = {t_full:.0} s, peak then {:.2} MiB, peak at 3,600 s {:.2} MiB; {wall:.1} s wall",
        peak_full as f64 / (1 << 20) as f64,
        peak_end as f64 / (1 << 20) as f64
    );
    assert!(
        peak_end as f64 <= 1.1 * peak_full as f64 + 65536.0,
        "memory grew after the history filled: {peak_full} → {peak_end} bytes"
    );
    let live_end = LIVE.load(Ordering::Relaxed);
    assert!(live_end <= peak_full + 65536, "{live_end} > {peak_full}");
    assert!(app.run().sim().time_secs() >= HOUR_SECS - dt);
}
