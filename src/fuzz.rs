//! Fuzzing support that runs on stable: [`exercise`] pushes arbitrary bytes through everything a
//! scenario file reaches (parse → validate/compile → a bounded [`Run`] → check report → CSV →
//! summary, plus export round trips and rewinding) and panics if a non-finite number gets
//! through unflagged or a round trip or rewind is not exact; [`mutate`] makes new inputs
//! from a corpus. `tests/fuzz.rs` (CI, time-bounded), `examples/fuzz.rs` (grows the corpus) and
//! the optional cargo-fuzz target in `fuzz/` all call these. Pure: no clock, files or threads.

pub mod mutate;

use crate::export;
use crate::sim::check;
use crate::sim::scenario::ParseError;
use crate::sim::{Run, Scenario, SimError};
use std::fmt;

/// Most RK4 steps one input runs.
pub const MAX_STEPS: u64 = 2_000;
/// Most follower-steps (followers × steps) one input runs, so large networks stay quick too.
pub const MAX_FOLLOWER_STEPS: u64 = 4_000;
/// History budget of a fuzzed run [bytes]: small, so the recorder's decimation is exercised.
pub const HISTORY_BYTES: usize = 1 << 20;

/// What happened to one input: a cheap signature for coverage-style feedback.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// The bytes are not UTF-8 (the CLI and the app refuse them before parsing).
    NotUtf8,
    /// TOML or JSON did not parse into a scenario; `kind` buckets the parser's message.
    ParseError {
        /// "toml" or "json".
        format: &'static str,
        /// A coarse class of the message ("syntax", "unknown field", "missing field", …).
        kind: &'static str,
    },
    /// The scenario parsed but validation refused it; `field` is the first error's field with
    /// indices removed (`followers[].q0`).
    Invalid {
        /// Normalised field path of the first error.
        field: String,
    },
    /// The bounded run finished without error.
    RanOk {
        /// Normalised field of the first warning, if any.
        warning: Option<String>,
    },
    /// The run stopped with a [`SimError`].
    Stopped {
        /// "diverged: <what>" or "model: <first words of the model error>".
        kind: String,
    },
    /// A sweep file (`containment sweep`): refused at `field`, or expanded and its first runs
    /// measured.
    Sweep {
        /// The refused field, or "ran".
        field: String,
    },
    /// A whole-experiment link ([`crate::link`]) that was refused; `why` buckets the message.
    /// (A link that opens goes on through the scenario's path.)
    Link {
        /// The first words of the refusal.
        why: String,
    },
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotUtf8 => write!(f, "not-utf8"),
            Self::ParseError { format, kind } => write!(f, "parse:{format}:{kind}"),
            Self::Invalid { field } => write!(f, "invalid:{field}"),
            Self::RanOk { warning: None } => write!(f, "ok"),
            Self::RanOk { warning: Some(w) } => write!(f, "ok+warn:{w}"),
            Self::Stopped { kind } => write!(f, "stopped:{kind}"),
            Self::Sweep { field } => write!(f, "sweep:{field}"),
            Self::Link { why } => write!(f, "link:{why}"),
        }
    }
}

/// A field path without its indices: `followers[3].gains.k_s` → `followers[].gains.k_s`.
pub fn normalise_field(field: &str) -> String {
    let mut out = String::with_capacity(field.len());
    let mut in_index = false;
    for c in field.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

fn parse_kind(e: &ParseError) -> (&'static str, &'static str) {
    let (format, msg) = match e {
        ParseError::Toml(e) => ("toml", e.to_string()),
        ParseError::Json(e) => ("json", e.to_string()),
    };
    let kinds = [
        ("unknown field", "unknown field"),
        ("unknown variant", "unknown variant"),
        ("missing field", "missing field"),
        ("duplicate", "duplicate"),
        ("invalid type", "invalid type"),
        ("invalid length", "invalid length"),
        ("out of range", "out of range"),
        ("did not match any variant", "untagged"),
        ("recursion limit", "recursion"),
        ("EOF", "eof"),
        ("invalid value", "invalid value"),
    ];
    let kind = kinds
        .iter()
        .find(|(needle, _)| msg.contains(needle))
        .map_or("syntax", |(_, k)| k);
    (format, kind)
}

/// A broken invariant: a non-finite number that reached an output without being flagged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Violation(pub String);

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

fn finite_all(what: &str, v: &[f64]) -> Result<(), Violation> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Violation(format!("{what}[{k}] = {} is not finite", v[k]))),
    }
}

fn finite(what: &str, v: f64) -> Result<(), Violation> {
    finite_all(what, &[v])
}

/// The scenario with its horizon cut so the run takes at most [`MAX_STEPS`] steps and
/// [`MAX_FOLLOWER_STEPS`] follower-steps (at least one step).
pub fn bounded(s: &Scenario) -> Scenario {
    let mut b = s.clone();
    let dt = s.integration.dt_secs;
    let followers = u64::try_from(s.followers.len()).unwrap_or(u64::MAX).max(1);
    let steps = (MAX_FOLLOWER_STEPS / followers).clamp(1, MAX_STEPS);
    // steps ≥ 1 keeps t_end ≥ dt, so a valid scenario stays valid.
    let cap = dt * steps as f64;
    if dt.is_finite() && dt > 0.0 && cap.is_finite() && s.integration.t_end_secs > cap {
        b.integration.t_end_secs = cap;
    }
    b
}

/// Run one input through parse, validation, a bounded run, the check report, the CSV export and
/// the summary, checking that no non-finite number passes unflagged, that a valid scenario's TOML
/// and JSON exports read back as the same scenario, and that a completed run rewound to a recorded
/// instant and run again ends in the same state bit for bit.
///
/// Returns the outcome, or the broken invariant. Panics only where the library itself panics.
pub fn try_exercise(bytes: &[u8]) -> Result<Outcome, Violation> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return Ok(Outcome::NotUtf8);
    };
    // A sweep file never reads as a scenario (it needs `base` and `axes`, nothing else).
    if let Ok(spec) = crate::sweep::SweepSpec::parse(text) {
        return exercise_sweep(&spec);
    }
    let scenario = if crate::link::looks_like_link(text) {
        // A link opens like the app and the CLI open it, or is refused with a fix.
        let opened = crate::link::Experiment::parse(text).and_then(|e| e.scenario());
        match opened {
            Ok(s) => s,
            Err(e) if e.fix.is_empty() || e.message.is_empty() => {
                return Err(Violation(format!(
                    "a link refused without message or fix: {e}"
                )));
            }
            Err(e) => {
                let why: String = e
                    .message
                    .split_whitespace()
                    .take(4)
                    .collect::<Vec<_>>()
                    .join(" ");
                return Ok(Outcome::Link { why });
            }
        }
    } else {
        match Scenario::parse(text) {
            Ok(s) => s,
            Err(e) => {
                let (format, kind) = parse_kind(&e);
                return Ok(Outcome::ParseError { format, kind });
            }
        }
    };
    let report = check::check(&scenario);
    check_report_is_finite(&report)?;
    if !report.valid {
        let Some(first) = report.errors.first() else {
            return Err(Violation("check says invalid but lists no error".into()));
        };
        if first.field.is_empty() || first.fix.is_empty() {
            return Err(Violation(format!("an error without field or fix: {first}")));
        }
        return Ok(Outcome::Invalid {
            field: normalise_field(&first.field),
        });
    }
    check_round_trip(&scenario)?;
    check_link_round_trip(&scenario)?;
    check_variants(&scenario)?;
    let small = bounded(&scenario);
    let mut run = Run::new(&small, HISTORY_BYTES).map_err(|r| {
        Violation(format!(
            "check accepted the scenario but Run::new refused it (horizon cut to {} s):\n{r}",
            small.integration.t_end_secs
        ))
    })?;
    let result = run.run_to(small.integration.t_end_secs, |_| {});
    check_run_is_finite(&run)?;
    let error = result.as_ref().err().map(ToString::to_string);
    let csv = export::csv_string(&run);
    check_csv_is_finite(&csv)?;
    let summary = export::summary(&run, 1.0, error);
    check_summary_is_finite(&summary)?;
    if serde_json::to_string(&summary).is_err() {
        return Err(Violation("the summary does not serialise".into()));
    }
    if result.is_ok() {
        check_rewind_is_exact(&mut run, small.integration.t_end_secs)?;
    }
    Ok(match result {
        Ok(()) => Outcome::RanOk {
            warning: report.warnings.first().map(|w| normalise_field(&w.field)),
        },
        Err(SimError::Diverged { what, .. }) => Outcome::Stopped {
            kind: format!("diverged: {what}"),
        },
        Err(SimError::Model { source, .. }) => Outcome::Stopped {
            kind: format!(
                "model: {}",
                source
                    .to_string()
                    .split_whitespace()
                    .take(3)
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
        },
    })
}

/// [`try_exercise`], panicking on a broken invariant (for cargo-fuzz and `catch_unwind` drivers).
pub fn exercise(bytes: &[u8]) -> Outcome {
    match try_exercise(bytes) {
        Ok(o) => o,
        Err(v) => panic!("fuzz invariant broken: {v}"),
    }
}

/// A valid scenario travels through a link exactly: as edits of the `paper` preset (the diff
/// path, which any field can reach) and the link text parses back to the same experiment.
fn check_link_round_trip(scenario: &Scenario) -> Result<(), Violation> {
    use crate::link::{Base, Experiment};
    let exp = Experiment::describe(Base::Preset("paper".into()), scenario, 0.5);
    let back = Experiment::parse(&exp.to_link("https://example.org/"))
        .map_err(|e| Violation(format!("a link just made does not parse: {e}")))?;
    if back != exp {
        return Err(Violation(
            "a link does not read back as the same experiment".into(),
        ));
    }
    match back.scenario() {
        Ok(s) if &s == scenario => Ok(()),
        Ok(_) => Err(Violation(format!(
            "a link's scenario differs from the one it was made of (edits {:?})",
            exp.set
        ))),
        Err(e) => Err(Violation(format!("a link just made does not open: {e}"))),
    }
}

/// Runs of a fuzzed sweep measured at most.
const SWEEP_RUNS: usize = 2;

/// A sweep file over a preset (files are out of reach here): it expands or is refused naming a
/// field and a fix; its first runs, bounded like any fuzzed run, give finite metrics or say why not.
fn exercise_sweep(spec: &crate::sweep::SweepSpec) -> Result<Outcome, Violation> {
    let Some(base) = crate::sim::presets::get(&spec.base) else {
        return Ok(Outcome::Sweep {
            field: "base".into(),
        });
    };
    // A Latin hypercube's points are materialised: keep fuzzed ones small.
    let mut spec = spec.clone();
    spec.samples = spec.samples.map(|n| n.min(1000));
    let plan = match crate::sweep::Plan::new(&spec, &bounded(&base)) {
        Ok(p) => p,
        Err(e) if e.field.is_empty() || e.fix.is_empty() => {
            return Err(Violation(format!(
                "a sweep refused without field or fix: {e}"
            )));
        }
        Err(e) => {
            return Ok(Outcome::Sweep {
                field: normalise_field(e.field.split('"').next().unwrap_or(&e.field)),
            });
        }
    };
    for k in plan.order().take(SWEEP_RUNS) {
        let row = crate::sweep::run_adjusted(&plan, k, |s| *s = bounded(s));
        if row.completed && row.metrics.iter().any(|v| v.is_infinite()) {
            return Err(Violation(format!(
                "sweep run {k} has an infinite metric: {row:?}"
            )));
        }
        if !row.completed && row.error.as_deref().is_none_or(str::is_empty) {
            return Err(Violation(format!(
                "sweep run {k} failed without saying why"
            )));
        }
    }
    Ok(Outcome::Sweep {
        field: "ran".into(),
    })
}

/// Variants (`[[variants]]`, the grammar of `--set` and `--variant`) checked per input at most.
const MAX_VARIANTS: usize = 8;

/// Every variant's edits either apply, giving a scenario whose check report is finite and names
/// the field of each error, or are refused with a message and a fix; none panics.
fn check_variants(s: &Scenario) -> Result<(), Violation> {
    for v in s.variants.iter().take(MAX_VARIANTS) {
        match v.scenario(s) {
            Ok(vs) => {
                let r = check::check(&vs);
                check_report_is_finite(&r)?;
                if let Some(e) = r
                    .errors
                    .iter()
                    .find(|e| e.field.is_empty() || e.fix.is_empty())
                {
                    return Err(Violation(format!(
                        "variant '{}': an error without field or fix: {e}",
                        v.name
                    )));
                }
            }
            Err(e) if e.message.is_empty() || e.fix.is_empty() => {
                return Err(Violation(format!(
                    "variant '{}': the edit {:?} is refused without a message or fix",
                    v.name, e.text
                )));
            }
            Err(_) => {}
        }
    }
    Ok(())
}

fn check_round_trip(s: &Scenario) -> Result<(), Violation> {
    for (format, text) in [("TOML", s.to_toml()), ("JSON", s.to_json())] {
        match Scenario::parse(&text) {
            Ok(back) if &back == s => {}
            Ok(_) => {
                return Err(Violation(format!(
                    "a valid scenario saved as {format} reads back different:\n{text}"
                )));
            }
            Err(e) => {
                return Err(Violation(format!(
                    "a valid scenario saved as {format} does not read back: {e}"
                )));
            }
        }
    }
    Ok(())
}

/// Rewinding to a recorded instant and running again reaches the same state bit for bit (the
/// snapshot holds everything, including the disturbance's random generator).
fn check_rewind_is_exact(run: &mut Run, t_end_secs: f64) -> Result<(), Violation> {
    let end: Vec<u64> = run.sim().state().iter().map(|v| v.to_bits()).collect();
    let samples = run.recorder().samples();
    let Some(mid) = samples.get(samples.len() / 2).map(|s| s.t_secs) else {
        return Ok(());
    };
    if !run.rewind_to(mid) {
        return Err(Violation(format!(
            "could not rewind to the recorded t = {mid}"
        )));
    }
    if let Err(e) = run.run_to(t_end_secs, |_| {}) {
        return Err(Violation(format!(
            "the run completed, but after rewinding to t = {mid} it stops: {e}"
        )));
    }
    let again: Vec<u64> = run.sim().state().iter().map(|v| v.to_bits()).collect();
    if again != end {
        return Err(Violation(format!(
            "rewinding to t = {mid} and running again ends in a different state"
        )));
    }
    Ok(())
}

fn check_report_is_finite(r: &check::CheckReport) -> Result<(), Violation> {
    if !r.valid {
        return Ok(());
    }
    finite_all("check.lb_eigenvalues", &r.lb_eigenvalues)?;
    for (i, row) in r.equilibrium_weights.iter().enumerate() {
        finite_all(&format!("check.equilibrium_weights[{i}]"), row)?;
    }
    for (i, g) in r.gain_conditions.iter().enumerate() {
        let f = |n: &str| format!("check.gain_conditions[{i}].{n}");
        for (k, c) in g.guarantee.conditions.iter().enumerate() {
            if let Some(v) = c.value {
                finite(&f(&format!("conditions[{k}].value")), v)?;
            }
        }
        // Validation accepted the law, so every positive-definiteness it states must hold.
        if let Some(c) = g
            .guarantee
            .conditions
            .iter()
            .find(|c| c.name.ends_with("positive definite") && c.holds != Some(true))
        {
            return Err(Violation(format!(
                "{}: '{}' is {:?} but validation accepted the law",
                f("conditions"),
                c.name,
                c.value
            )));
        }
    }
    Ok(())
}

fn check_run_is_finite(run: &Run) -> Result<(), Violation> {
    finite_all("final state", run.sim().state())?;
    for (k, s) in run.recorder().samples().iter().enumerate() {
        let f = |n: &str| format!("sample {k} (t = {}).{n}", s.t_secs);
        finite(&f("t_secs"), s.t_secs)?;
        finite_all(&f("state"), &s.snapshot.x)?;
        finite_all(&f("leader_q"), &s.leader_q)?;
        finite_all(&f("e1"), &s.e1)?;
        finite_all(&f("equilibrium_q"), &s.equilibrium_q)?;
        finite_all(&f("tau"), &s.tau)?;
        finite_all(&f("hull_distance_position"), &s.hull_distance_position)?;
        finite_all(
            &f("hull_distance_configuration"),
            &s.hull_distance_configuration,
        )?;
        finite_all(&f("force_norm"), &s.force_norm)?;
        finite_all(&f("moment_norm"), &s.moment_norm)?;
        finite(&f("e1_norm"), s.e1_norm)?;
    }
    Ok(())
}

fn check_csv_is_finite(csv: &str) -> Result<(), Violation> {
    if csv.starts_with('#') {
        return Err(Violation(format!(
            "CSV export failed: {}",
            csv.lines().next().unwrap_or_default()
        )));
    }
    for (line_no, line) in csv.lines().enumerate().skip(1) {
        if let Some(cell) = line
            .split(',')
            .find(|c| c.parse::<f64>().is_ok_and(|v| !v.is_finite()))
        {
            return Err(Violation(format!(
                "trajectory.csv line {} has the cell {cell}",
                line_no + 1
            )));
        }
    }
    Ok(())
}

fn check_summary_is_finite(s: &export::RunSummary) -> Result<(), Violation> {
    finite("summary.t_end_secs", s.t_end_secs)?;
    finite("summary.dt_secs", s.dt_secs)?;
    finite("summary.final_e1_norm", s.final_e1_norm)?;
    finite("summary.real_time_factor", s.real_time_factor)?;
    finite("summary.containment_tolerance", s.containment_tolerance)?;
    if let Some(t) = s.containment_time_secs {
        finite("summary.containment_time_secs", t)?;
    }
    for (i, f) in s.followers.iter().enumerate() {
        let n = |x: &str| format!("summary.followers[{i}].{x}");
        finite_all(&n("final_q"), &f.final_q)?;
        finite(
            &n("final_hull_distance_position"),
            f.final_hull_distance_position,
        )?;
        finite(
            &n("final_hull_distance_configuration"),
            f.final_hull_distance_configuration,
        )?;
        finite(&n("max_force_norm"), f.max_force_norm)?;
        finite(&n("max_moment_norm"), f.max_moment_norm)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Indices are stripped from field paths so outcomes group by field.
    #[test]
    fn normalise_field_strips_indices() {
        assert_eq!(
            normalise_field("followers[12].gains.k_s"),
            "followers[].gains.k_s"
        );
        assert_eq!(normalise_field("dim"), "dim");
    }

    /// The horizon cut never goes below one step and never lengthens a run.
    #[test]
    fn bounded_keeps_at_least_one_step() {
        let mut s = crate::sim::presets::paper();
        s.integration.t_end_secs = 1e9;
        let b = bounded(&s);
        assert!(b.integration.t_end_secs >= b.integration.dt_secs);
        assert!(b.integration.t_end_secs / b.integration.dt_secs <= MAX_STEPS as f64 + 0.5);
        s.integration.t_end_secs = 0.002;
        assert_eq!(bounded(&s).integration.t_end_secs, 0.002);
    }
}
