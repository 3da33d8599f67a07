//! The core's stepping in WebAssembly without the app, for quick measurements in node (V8, the
//! engine of Chromium): a build takes about a minute where the web bundle takes five, and a
//! profile (`perf record node --perf-basic-prof …`) names the core's functions.
//!
//!   cargo build --release --manifest-path web/wasm-bench/Cargo.toml --target wasm32-unknown-unknown
//!   node --no-liftoff web/wasm-bench.mjs NAME=web/wasm-bench/target/wasm32-unknown-unknown/release/containment_wasm_bench.wasm …
//!
//! (`CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="-C target-feature=+simd128"` for the bundle's
//! SIMD flavour, and `wasm-opt -Oz` as `scripts/build-web.sh` runs it for the bundle's code.)
//! Exports `setup(followers, model)` (model 0: AUVs, 1: point masses; a swarm as `containment_bench`
//! builds it, dt = 1 ms), `run(steps)` and `plant(evaluations)`; `setup` and `run` return 0 on
//! success. Measurements, not tests: nothing here asserts a time.

use containment::sim::Simulation;
use containment::sim::models::{Auv, AuvParams, DisturbanceFrame, DisturbanceLaw, Model};
use containment::{digest, sim};
use std::cell::RefCell;

thread_local! {
    static SIM: RefCell<Option<Simulation>> = const { RefCell::new(None) };
}

/// Builds the swarm that [`run`] steps: 0 on success, 1 for an unknown model, 2 for a swarm that
/// does not validate.
#[unsafe(no_mangle)]
pub extern "C" fn setup(followers: u32, model: u32) -> u32 {
    let Some(model) = digest::swarm_model(["auv", "di"].get(model as usize).copied().unwrap_or(""))
    else {
        return 1;
    };
    let mut scenario = sim::presets::swarm(followers as usize, model, digest::SWARM_SEED);
    scenario.integration.dt_secs = 0.001;
    match Simulation::new(&scenario) {
        Ok(s) => {
            SIM.with_borrow_mut(|slot| *slot = Some(s));
            0
        }
        Err(_) => 2,
    }
}

/// `steps` steps of the swarm: 0 on success, 1 without a [`setup`], 2 when a step fails.
#[unsafe(no_mangle)]
pub extern "C" fn run(steps: u32) -> u32 {
    SIM.with_borrow_mut(|slot| {
        let Some(sim) = slot else { return 1 };
        for _ in 0..steps {
            if sim.step().is_err() {
                return 2;
            }
        }
        0
    })
}

/// `evaluations` of one REMUS 100's `q̈` along a slowly drifting state (the plant alone); returns a
/// sum of the results so that none can be optimised away, NaN on an error.
#[unsafe(no_mangle)]
pub extern "C" fn plant(evaluations: u32) -> f64 {
    let Ok(auv) = Auv::new(AuvParams::remus100()) else {
        return f64::NAN;
    };
    let model = Model::Auv(auv);
    let law = DisturbanceLaw {
        velocity_gain: [0.5, 0.4, 0.3, 0.2, 0.1, 0.05],
        offset: [1.0, -1.0, 0.5, 0.1, -0.1, 0.2],
        frame: DisturbanceFrame::Configuration,
        current: None,
    };
    let (mut q, mut qd) = (
        [0.1, 0.2, 0.3, 0.05, 0.1, 0.7],
        [0.3, -0.1, 0.05, 0.01, 0.02, -0.03],
    );
    let tau = [10.0, 5.0, -3.0, 1.0, 2.0, -1.0];
    let mut qdd = [0.0; 6];
    let mut sum = 0.0;
    for _ in 0..evaluations {
        if model.acceleration(&q, &qd, &tau, &law, &mut qdd).is_err() {
            return f64::NAN;
        }
        for k in 0..6 {
            qd[k] += 1e-4 * qdd[k];
            q[k] += 1e-4 * qd[k];
        }
        sum += qdd[0];
    }
    sum
}
