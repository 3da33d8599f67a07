//! Bit-level fingerprints of a run, for checking that two runs (native and wasm, two builds, two
//! machines) computed exactly the same numbers.
//!
//! Two digests, both FNV-1a 64: [`state_digest`] over the little-endian bit patterns of the state
//! `[Q_F, Q̇_F, ν]` (so `0.0` and `-0.0` differ, and any last-bit change shows), and [`csv_fnv1a`]
//! over the bytes of `trajectory.csv` exactly as [`export::write_csv`] writes them (the CLI's file,
//! the app's download). [`run_digest`] runs a scenario the way `containment run` does (same
//! [`Run`], same record interval, same history budget) and returns both, with the step count.
//! The CLI's `summary.json`, the web build's `containment_run_digest` and `tests/golden.rs` all
//! use these functions. No clocks, files or GUI: this module builds for wasm32 as the core does.

use crate::export;
use crate::sim::Run;
use crate::sim::Scenario;
use crate::sim::presets::{self, SwarmModel};
use crate::sim::run::DEFAULT_HISTORY_BYTES;
use serde::Serialize;

/// FNV-1a 64 offset basis (the digest of no bytes).
pub const FNV1A_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a 64 prime.
const FNV1A_PRIME: u64 = 0x0000_0100_0000_01b3;

/// An incremental FNV-1a 64 hash that is also an [`std::io::Write`] sink, so a CSV writer can
/// stream into it without building the text in memory.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a {
    hash: u64,
    bytes: u64,
}

impl Default for Fnv1a {
    fn default() -> Self {
        Self {
            hash: FNV1A_OFFSET,
            bytes: 0,
        }
    }
}

impl Fnv1a {
    /// Feed `bytes`.
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.hash ^= u64::from(b);
            self.hash = self.hash.wrapping_mul(FNV1A_PRIME);
        }
        self.bytes += bytes.len() as u64;
    }

    /// The hash of everything fed so far.
    pub fn hash(&self) -> u64 {
        self.hash
    }

    /// How many bytes were fed.
    pub fn len(&self) -> u64 {
        self.bytes
    }

    /// Whether nothing was fed yet.
    pub fn is_empty(&self) -> bool {
        self.bytes == 0
    }
}

impl std::io::Write for Fnv1a {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.update(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A writer that forwards to `inner` and hashes what it accepted, so a file and its digest come
/// from one formatting pass (`containment run` writes `trajectory.csv` and its summary's
/// `trajectory_csv_fnv1a` this way).
#[derive(Debug)]
pub struct Hashing<W> {
    /// Where the bytes go.
    pub inner: W,
    /// The hash of the bytes written so far.
    pub hash: Fnv1a,
}

impl<W> Hashing<W> {
    /// Hash what goes to `inner`.
    pub fn new(inner: W) -> Self {
        Self {
            inner,
            hash: Fnv1a::default(),
        }
    }
}

impl<W: std::io::Write> std::io::Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hash.update(buf.get(..n).unwrap_or(buf));
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// FNV-1a 64 of `bytes`.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a::default();
    h.update(bytes);
    h.hash()
}

/// FNV-1a 64 over the little-endian bit patterns of `values` (8 bytes each, in order).
pub fn state_digest(values: &[f64]) -> u64 {
    let mut h = Fnv1a::default();
    for v in values {
        h.update(&v.to_bits().to_le_bytes());
    }
    h.hash()
}

/// A digest as the 16 lower-case hex digits used in JSON (a u64 does not survive JavaScript's numbers).
pub fn hex(digest: u64) -> String {
    format!("{digest:016x}")
}

/// FNV-1a 64 and length [bytes] of the run's `trajectory.csv`, byte for byte what
/// [`export::write_csv`] writes.
///
/// # Errors
/// The CSV writer's error (it cannot fail on this in-memory sink, but the type says it may).
pub fn csv_fnv1a(run: &Run) -> Result<(u64, u64), csv::Error> {
    let mut h = Fnv1a::default();
    export::write_csv(run, &mut h)?;
    Ok((h.hash(), h.len()))
}

/// The fingerprint of a finished run (see the module docs). Digests are 16 hex digits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunDigest {
    /// Scenario name.
    pub scenario: String,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached [s].
    pub sim_time_secs: f64,
    /// [`state_digest`] of the final state `[Q_F, Q̇_F, ν]`, as hex.
    pub state_digest: String,
    /// FNV-1a 64 of `trajectory.csv`'s bytes, as hex.
    pub csv_fnv1a: String,
    /// Length of `trajectory.csv` [bytes].
    pub csv_bytes: u64,
    /// Why the run stopped before its horizon (diverged, singular), if it did; the digests cover
    /// the run up to there, as the CLI's files do.
    pub error: Option<String>,
}

/// The digest of `run` as it stands, `error` being why it stopped early (if it did).
///
/// # Errors
/// The CSV could not be formatted (see [`csv_fnv1a`]).
pub fn digest_of(run: &Run, error: Option<String>) -> Result<RunDigest, String> {
    let sim = run.sim();
    let (csv_hash, csv_bytes) =
        csv_fnv1a(run).map_err(|e| format!("could not format trajectory.csv: {e}"))?;
    Ok(RunDigest {
        scenario: sim.scenario().name.clone(),
        steps: sim.step_index(),
        sim_time_secs: sim.time_secs(),
        state_digest: hex(state_digest(sim.state())),
        csv_fnv1a: hex(csv_hash),
        csv_bytes,
        error,
    })
}

/// Run `scenario` as `containment run` does (its `t_end_secs` replaced by `secs` when given, as
/// `--t-end` does) and fingerprint the result. A run that diverges is not an error here: its
/// digest says so in `error`, and covers the run up to the failure.
///
/// # Errors
/// The scenario is invalid (the message lists every field at fault), or the CSV could not be formatted.
pub fn run_digest(scenario: &Scenario, secs: Option<f64>) -> Result<RunDigest, String> {
    let (run, error) = run_like_cli(scenario, secs)?;
    digest_of(&run, error)
}

/// Run `scenario` as `containment run` does (history budget, horizon `secs` when given, as
/// `--t-end`); returns the run and, if it diverged, why (the run then ends at the failure).
///
/// # Errors
/// The scenario is invalid (the message lists every field at fault).
pub fn run_like_cli(
    scenario: &Scenario,
    secs: Option<f64>,
) -> Result<(Run, Option<String>), String> {
    let mut s = scenario.clone();
    if let Some(t) = secs {
        s.integration.t_end_secs = t;
    }
    let mut run =
        Run::new(&s, DEFAULT_HISTORY_BYTES).map_err(|r| format!("invalid scenario:\n{r}"))?;
    let result = run.run_to(s.integration.t_end_secs, |_| {});
    Ok((run, result.err().map(|e| e.to_string())))
}

/// [`run_digest`] to exactly `steps` RK4 steps (the horizon is `steps · dt`), for comparing with a
/// run paused at a known step count (the app's `step_index`).
///
/// # Errors
/// As [`run_digest`]; also if the run did not end on `steps` without having diverged.
pub fn run_digest_steps(scenario: &Scenario, steps: u64) -> Result<RunDigest, String> {
    let secs = steps as f64 * scenario.integration.dt_secs;
    let d = run_digest(scenario, Some(secs))?;
    if d.error.is_none() && d.steps != steps {
        return Err(format!(
            "asked for {steps} steps of dt = {} s but the run took {}",
            scenario.integration.dt_secs, d.steps
        ));
    }
    Ok(d)
}

/// A scenario by the name the digest tools use: a preset (`paper`, …) or a generated swarm
/// `swarm-auv-N` / `swarm-di-N` ([`presets::swarm`] with N followers and seed [`SWARM_SEED`]).
pub fn named_scenario(name: &str) -> Option<Scenario> {
    if let Some(s) = presets::get(name) {
        return Some(s);
    }
    if crate::link::looks_like_link(name) {
        return crate::link::Experiment::parse(name).ok()?.scenario().ok();
    }
    let rest = name.strip_prefix("swarm-")?;
    let (model, n) = rest.rsplit_once('-')?;
    let model = swarm_model(model)?;
    let n: usize = n.parse().ok().filter(|&n| n >= 1)?;
    Some(presets::swarm(n, model, SWARM_SEED))
}

/// Seed of the generated swarms named `swarm-MODEL-N` (the benchmark's seed).
pub const SWARM_SEED: u64 = 7;

/// The swarm plant named `auv` or `di` (also `double_integrator`).
pub fn swarm_model(name: &str) -> Option<SwarmModel> {
    match name {
        "auv" => Some(SwarmModel::Auv),
        "di" | "double_integrator" => Some(SwarmModel::DoubleIntegrator),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // Test vectors of the FNV reference (Fowler/Noll/Vo): "", "a", "foobar".
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn state_digest_hashes_bits_not_values() {
        // The state digest is FNV-1a of the LE bytes; 0.0 and -0.0 are equal values with different bits.
        assert_eq!(state_digest(&[]), FNV1A_OFFSET);
        assert_eq!(state_digest(&[1.5]), fnv1a(&1.5f64.to_bits().to_le_bytes()));
        assert_ne!(state_digest(&[0.0]), state_digest(&[-0.0]));
        assert_ne!(state_digest(&[1.0, 2.0]), state_digest(&[2.0, 1.0]));
    }

    #[test]
    fn streaming_equals_one_shot() {
        // Feeding in pieces gives the hash of the concatenation, and counts the bytes.
        let mut h = Fnv1a::default();
        h.update(b"foo");
        h.update(b"bar");
        assert_eq!((h.hash(), h.len()), (fnv1a(b"foobar"), 6));
    }

    #[test]
    fn names_resolve_to_presets_and_swarms() {
        // Every preset resolves; swarm names give N followers; malformed names give None, not a panic.
        for p in presets::PRESETS {
            assert_eq!(
                named_scenario(p.name).map(|s| s.name),
                Some(p.name.to_owned())
            );
        }
        assert_eq!(
            named_scenario("swarm-auv-12").map(|s| s.followers.len()),
            Some(12)
        );
        assert_eq!(named_scenario("swarm-di-3").map(|s| s.dim), Some(3));
        for bad in [
            "",
            "swarm-",
            "swarm-auv-",
            "swarm-auv-0",
            "swarm-x-5",
            "swarm-auv--1",
            "nope",
        ] {
            assert!(named_scenario(bad).is_none(), "{bad:?}");
        }
    }
}
