//! The simulation core: pure Rust, no GUI, files, clocks or threads; builds for native and wasm32.
//!
//! Data flow: a [`Scenario`] (serde) is checked by [`validate`] and compiled into plants
//! ([`models`]), closed-form leaders ([`leaders`]), a graph ([`graph`]) and gains; a
//! [`Simulation`] steps `[Q, Q̇, Z]` ([`layout`]) with fixed RK4, evaluating each follower's
//! model-free control law ([`laws`], in the [`controller`]'s two one-hop rounds) and the
//! [`disturbance`]; a [`Run`] samples [`metrics`] into a bounded [`recorder`].

pub mod actuator;
pub mod breakdown;
pub mod check;
pub mod controller;
pub mod current;
pub mod disturbance;
pub mod graph;
pub mod hull;
pub mod integrator;
pub mod lanes;
pub mod laws;
pub mod layout;
pub mod leaders;
pub mod metrics;
pub mod models;
pub mod network;
pub mod overrides;
mod parallel;
pub mod presets;
pub mod recorder;
pub mod run;
pub mod scenario;
pub mod simulation;
pub mod validate;

#[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
pub use parallel::PARALLEL_MIN_COORDS;
pub use run::Run;
pub use scenario::Scenario;
pub use simulation::{SimError, Simulation, Snapshot};
pub use validate::{Issue, Report};
