//! containment: simulator and visualiser for robust containment control of leader–follower
//! networks of uncertain Euler–Lagrange systems (Klotz, Cheng & Dixon, IJRNC 2016).
//!
//! [`sim`] is the pure simulation core; [`digest`] fingerprints runs bit for bit; [`fuzz`] drives
//! arbitrary scenario bytes through the core; [`link`] packs a whole experiment into a URL fragment; [`palette`] holds the colours and [`ticks`] the axis labels
//! the figures and the app share; [`figures`] draws the paper's Figs. 2–5 as SVG text (CLI, app and
//! browser alike); `cli` writes CSV/SVG/PDF/PNG/JSON files (native only); `app` is
//! the eframe/egui + wgpu visualiser (feature `app`).

#[cfg(feature = "app")]
pub mod app;
pub mod compare;
pub mod decimal;
pub mod digest;
pub mod export;
pub mod figures;
pub mod fuzz;
pub mod link;
pub mod palette;
pub mod sim;
pub mod sweep;
pub mod ticks;

#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
