//! Parameter sweeps: a base scenario, axes over its fields (the `PATH=VALUE` grammar of `--set`),
//! combined as a full grid or a seeded Latin hypercube, and one row of metrics per run (runs.rs).
//! No clock or files, so the CLI (`containment sweep`, in parallel and resumable), the app and
//! the Python package all expand and run sweeps through this module.
//!
//! A sweep file:
//! ```toml
//! base = "paper-double"            # a preset, or a scenario file (relative to the sweep file)
//! set = ["integration.t_end_secs=5"]   # edits applied to every run (optional)
//! mode = "grid"                    # or "latin_hypercube" with samples = N and lhs_seed = S
//!
//! [axes]                           # in the order written; each a field path and its values
//! "controller.gains.alpha1" = [0.1, 0.3, 0.5, 0.7]
//! seed = { range = [1, 8] }        # integers 1..=8 (step = 1 unless given)
//! # also { linspace = [a, b, n] } and { logspace = [a, b, n] } (n values from a to b)
//! ```

use crate::sim::overrides::{self, Override, OverrideError};
use crate::sim::scenario::Scenario;
use crate::sim::validate;
use rand_core::{RngCore as _, SeedableRng as _};
use serde::{Deserialize, Serialize};

mod runs;
pub use runs::{
    Job, METRICS, RUN_HISTORY_BYTES, Row, header, map_runs, run_adjusted, run_one, run_unless,
};

/// Runs a sweep may have without the caller confirming (`--yes`).
pub const CONFIRM_ABOVE: u64 = 1_000_000;
/// Values per axis validated before a sweep runs, at most.
pub const CHECKED_PER_AXIS: usize = 1000;
/// Runs a grid may have at all.
pub const MAX_RUNS: u64 = 1_000_000_000;

/// How the axes combine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Every combination (the Cartesian product).
    #[default]
    Grid,
    /// `samples` points, each axis stratified into `samples` equal parts, seeded.
    LatinHypercube,
}

/// One axis's values as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AxisValues {
    /// Explicit values (any TOML value the field takes: numbers, arrays, a law table, …).
    List(Vec<toml::Value>),
    /// Integers `range[0]..=range[1]` by `step` (default 1).
    Range {
        /// First and last value.
        range: [i64; 2],
        /// Increment (> 0).
        #[serde(default)]
        step: Option<i64>,
    },
    /// `n` evenly spaced numbers from `a` to `b`.
    Linspace {
        /// `[a, b, n]`.
        linspace: (f64, f64, u32),
    },
    /// `n` numbers from `a` to `b` spaced evenly on a log scale (a, b > 0).
    Logspace {
        /// `[a, b, n]`.
        logspace: (f64, f64, u32),
    },
}

/// One axis: a field path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The field, e.g. `controller.gains.alpha1`.
    pub path: String,
    /// As written.
    pub values: AxisValues,
}

/// A sweep file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// A preset name or a scenario file path.
    pub base: String,
    /// Edits applied to every run before its axis values.
    #[serde(default)]
    pub set: Vec<String>,
    /// Grid or Latin hypercube.
    #[serde(default)]
    pub mode: Mode,
    /// Points of a Latin hypercube.
    #[serde(default)]
    pub samples: Option<u64>,
    /// Seed of the Latin hypercube's permutations and jitter.
    #[serde(default)]
    pub lhs_seed: u64,
    /// The axes, in the order written.
    #[serde(deserialize_with = "ordered_axes")]
    pub axes: Vec<Axis>,
}

/// Where the key `path` is written under `[axes]` in `text` (quoted, or bare at a line start).
fn written_at(text: &str, path: &str) -> Option<usize> {
    let start = text.match_indices("[axes]").map(|(i, _)| i).find(|&i| {
        text[..i]
            .rsplit('\n')
            .next()
            .is_some_and(|l| l.trim().is_empty())
    })?;
    let section = &text[start..];
    let quoted = [format!("\"{path}\""), format!("'{path}'")];
    let mut offset = 0;
    for line in section.split_inclusive('\n') {
        let t = line.trim_start();
        if offset > 0 && t.starts_with('[') {
            break;
        }
        let hit = quoted.iter().any(|q| t.starts_with(q.as_str()))
            || t.strip_prefix(path)
                .is_some_and(|r| r.trim_start().starts_with('='));
        if hit {
            return Some(start + offset);
        }
        offset += line.len();
    }
    None
}

/// `[axes]` as a map of field paths to values.
fn ordered_axes<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Axis>, D::Error> {
    struct V;
    impl<'de> serde::de::Visitor<'de> for V {
        type Value = Vec<Axis>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table of field paths and their values")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Vec<Axis>, A::Error> {
            let mut out = Vec::new();
            while let Some((path, values)) = map.next_entry::<String, AxisValues>()? {
                out.push(Axis { path, values });
            }
            Ok(out)
        }
    }
    d.deserialize_map(V)
}

/// A sweep that cannot run, with the field at fault and the fix.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message} (fix: {fix})")]
pub struct SweepError {
    /// Where (`axes."controller.gains.alpha1"`, `samples`, …).
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub fix: String,
}

fn err(field: impl Into<String>, message: impl Into<String>, fix: impl Into<String>) -> SweepError {
    SweepError {
        field: field.into(),
        message: message.into(),
        fix: fix.into(),
    }
}

impl SweepSpec {
    /// Parse a sweep file's text.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let mut spec: Self = toml::from_str(text).map_err(|e| {
            err(
                "sweep file",
                e.to_string().trim().to_owned(),
                "see assets/sweeps/alpha1-seeds.toml for the format; quote dotted field paths under [axes]",
            )
        })?;
        // The TOML reader hands a table's keys over sorted; the axes keep the order written.
        spec.axes
            .sort_by_key(|a| written_at(text, &a.path).unwrap_or(usize::MAX));
        Ok(spec)
    }
}

/// One value of an axis: the TOML value and how it reads in a CSV cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// The value.
    pub value: toml::Value,
    /// `PATH=VALUE` text of it.
    pub text: String,
}

/// An axis's discrete values (a grid's levels; a Latin hypercube's strata come from the same list
/// or interval).
fn levels(axis: &Axis) -> Result<Vec<toml::Value>, SweepError> {
    let field = format!("axes.\"{}\"", axis.path);
    let count_fix = "give at least one value";
    let v: Vec<toml::Value> = match &axis.values {
        AxisValues::List(v) => v.clone(),
        AxisValues::Range {
            range: [a, b],
            step,
        } => {
            let step = step.unwrap_or(1);
            if step <= 0 {
                return Err(err(field, format!("step is {step}"), "use a positive step"));
            }
            if b < a {
                return Err(err(
                    field,
                    format!("range [{a}, {b}] is reversed"),
                    "write [low, high]",
                ));
            }
            // i128: the ends may be any two i64s.
            let n = (i128::from(*b) - i128::from(*a)) / i128::from(step) + 1;
            if n > i128::from(CONFIRM_ABOVE) {
                return Err(err(field, format!("has {n} values"), "use a coarser step"));
            }
            (0..n as i64)
                .map(|k| toml::Value::Integer(a + k * step))
                .collect()
        }
        AxisValues::Linspace {
            linspace: (a, b, n),
        }
        | AxisValues::Logspace {
            logspace: (a, b, n),
        } => {
            let log = matches!(axis.values, AxisValues::Logspace { .. });
            if u64::from(*n) > CONFIRM_ABOVE {
                return Err(err(
                    field,
                    format!("asks for {n} values"),
                    "use fewer points",
                ));
            }
            if !(a.is_finite() && b.is_finite()) || (log && (*a <= 0.0 || *b <= 0.0)) {
                return Err(err(
                    field,
                    format!("bounds {a}, {b}"),
                    if log {
                        "use finite positive bounds"
                    } else {
                        "use finite bounds"
                    },
                ));
            }
            let (lo, hi) = if log { (a.ln(), b.ln()) } else { (*a, *b) };
            (0..*n)
                .map(|k| {
                    let t = if *n > 1 {
                        f64::from(k) / f64::from(*n - 1)
                    } else {
                        0.0
                    };
                    let x = lo + t * (hi - lo);
                    toml::Value::Float(if log { x.exp() } else { x })
                })
                .collect()
        }
    };
    if v.is_empty() {
        return Err(err(field, "is empty", count_fix));
    }
    Ok(v)
}

/// A sweep expanded and checked against its base: every axis value applies and gives a valid
/// scenario on its own, before anything runs.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The base scenario with the fixed edits applied.
    pub base: Scenario,
    /// Axis paths, in order.
    pub paths: Vec<String>,
    /// The grid's levels per axis (a Latin hypercube's picks are listed per point instead).
    pub levels: Vec<Vec<Level>>,
    /// A hypercube's points (a grid's are decoded from the run index instead).
    points: Vec<Vec<Level>>,
    /// Number of runs.
    total: usize,
    /// Grid (heatmaps possible) or hypercube.
    pub mode: Mode,
}

fn level(v: toml::Value) -> Level {
    Level {
        text: v.to_string(),
        value: v,
    }
}

impl Plan {
    /// Expand `spec` over `base` (already loaded by the caller: a preset or a file).
    pub fn new(spec: &SweepSpec, base: &Scenario) -> Result<Self, SweepError> {
        let fixed = spec
            .set
            .iter()
            .map(|s| Override::parse(s))
            .collect::<Result<Vec<_>, _>>()
            .and_then(|e| overrides::apply(base, &e))
            .map_err(|e| override_err("set", &e))?;
        let report = validate::validate(&fixed);
        if let Some(e) = report.errors.first() {
            return Err(err(
                "base",
                format!("the base scenario (with `set`) is invalid: {e}"),
                "fix the base scenario or the `set` edits",
            ));
        }
        if spec.axes.is_empty() {
            return Err(err(
                "axes",
                "no axes",
                "add e.g. seed = { range = [1, 8] } under [axes]",
            ));
        }
        let mut paths = Vec::new();
        let mut all_levels = Vec::new();
        for axis in &spec.axes {
            if paths.contains(&axis.path) {
                return Err(err(
                    format!("axes.\"{}\"", axis.path),
                    "is given twice",
                    "give each field once",
                ));
            }
            let ls: Vec<Level> = levels(axis)?.into_iter().map(level).collect();
            // Long axes: the ends and evenly spaced values are checked up front, the rest as
            // they run (an invalid one is a row marked invalid).
            let stride = ls.len().div_ceil(CHECKED_PER_AXIS).max(1);
            for (i, l) in ls.iter().enumerate() {
                if i % stride == 0 || i + 1 == ls.len() {
                    check_value(&fixed, &axis.path, l)?;
                }
            }
            paths.push(axis.path.clone());
            all_levels.push(ls);
        }
        let (points, total) = match spec.mode {
            Mode::Grid => {
                let total = all_levels
                    .iter()
                    .try_fold(1u64, |acc, l| acc.checked_mul(l.len() as u64))
                    .unwrap_or(u64::MAX);
                if total > MAX_RUNS {
                    return Err(err(
                        "axes",
                        format!("the grid has {total} runs (at most {MAX_RUNS})"),
                        "use fewer values per axis, or shard the sweep into several files",
                    ));
                }
                (Vec::new(), total as usize)
            }
            Mode::LatinHypercube => {
                let n = spec.samples.ok_or_else(|| {
                    err(
                        "samples",
                        "is missing",
                        "give the number of points, e.g. samples = 50",
                    )
                })?;
                if n == 0 || n > CONFIRM_ABOVE {
                    return Err(err(
                        "samples",
                        format!("is {n}"),
                        format!("use between 1 and {CONFIRM_ABOVE} points"),
                    ));
                }
                (latin_hypercube(spec, &all_levels, n as usize), n as usize)
            }
        };
        Ok(Self {
            base: fixed,
            paths,
            levels: all_levels,
            points,
            total,
            mode: spec.mode,
        })
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.total
    }

    /// Whether there is no run.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// Run `k`'s value per axis (a grid's first axis varies slowest).
    pub fn point(&self, k: usize) -> Vec<&Level> {
        if self.mode == Mode::LatinHypercube {
            return self
                .points
                .get(k)
                .map_or_else(Vec::new, |p| p.iter().collect());
        }
        self.levels
            .iter()
            .zip(self.grid_index(k))
            .map(|(ls, i)| &ls[i])
            .collect()
    }

    /// Run `k`'s level index per axis (grid only: the heatmap cell).
    pub fn grid_index(&self, k: usize) -> Vec<usize> {
        let sizes: Vec<usize> = self.levels.iter().map(Vec::len).collect();
        grid_index(k, &sizes)
    }

    /// Run `k`'s edits as `PATH=VALUE` texts (what `containment run BASE --set …` takes).
    pub fn edits(&self, k: usize) -> Vec<String> {
        self.paths
            .iter()
            .zip(self.point(k))
            .map(|(p, l)| format!("{p}={}", l.text))
            .collect()
    }

    /// Run `k`'s scenario.
    pub fn scenario(&self, k: usize) -> Result<Scenario, OverrideError> {
        let edits = self
            .edits(k)
            .iter()
            .map(|e| Override::parse(e))
            .collect::<Result<Vec<_>, _>>()?;
        overrides::apply(&self.base, &edits)
    }

    /// The run order: coarse to fine (the van der Corput sequence over run indices), so a sweep
    /// stopped part way has covered the whole grid at a lower resolution.
    pub fn order(&self) -> impl Iterator<Item = usize> + use<> {
        interleaved(self.len())
    }
}

fn override_err(field: &str, e: &OverrideError) -> SweepError {
    err(field, format!("{}: {}", e.text, e.message), e.fix.clone())
}

/// One axis value applied alone to the base must give a valid scenario.
fn check_value(base: &Scenario, path: &str, l: &Level) -> Result<(), SweepError> {
    let field = format!("axes.\"{path}\"");
    let s = Override::parse(&format!("{path}={}", l.text))
        .and_then(|o| overrides::apply(base, &[o]))
        .map_err(|e| override_err(&field, &e))?;
    let report = validate::validate(&s);
    match report.errors.first() {
        Some(e) => Err(err(
            field,
            format!("the value {} makes the scenario invalid: {e}", l.text),
            "use values the field accepts",
        )),
        None => Ok(()),
    }
}

/// `n` points; each axis's `n` strata in a seeded random order, one pick per stratum: a list
/// axis picks the value the stratum falls on, a numeric interval (range, linspace, logspace) a
/// uniform (log-uniform) number inside it.
fn latin_hypercube(spec: &SweepSpec, levels: &[Vec<Level>], n: usize) -> Vec<Vec<Level>> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(spec.lhs_seed);
    let mut unit = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut columns: Vec<Vec<Level>> = Vec::with_capacity(levels.len());
    for (axis, ls) in spec.axes.iter().zip(levels) {
        let mut strata: Vec<usize> = (0..n).collect();
        // Fisher–Yates with the seeded generator.
        for k in (1..n).rev() {
            let j = ((unit() * (k + 1) as f64) as usize).min(k);
            strata.swap(k, j);
        }
        let col = strata
            .into_iter()
            .map(|s| {
                let u = (s as f64 + unit()) / n as f64;
                let v = match &axis.values {
                    AxisValues::List(_) => ls[((u * ls.len() as f64) as usize).min(ls.len() - 1)]
                        .value
                        .clone(),
                    AxisValues::Range { range: [a, b], .. } => {
                        // The ends were checked (b ≥ a, at most 10⁶ steps apart) by `levels`.
                        let width = i128::from(*b) - i128::from(*a);
                        let k = ((u * (width + 1) as f64) as i128).min(width);
                        toml::Value::Integer((i128::from(*a) + k) as i64)
                    }
                    AxisValues::Linspace {
                        linspace: (a, b, _),
                    } => toml::Value::Float(a + u * (b - a)),
                    AxisValues::Logspace {
                        logspace: (a, b, _),
                    } => toml::Value::Float((a.ln() + u * (b.ln() - a.ln())).exp()),
                };
                level(v)
            })
            .collect();
        columns.push(col);
    }
    (0..n)
        .map(|k| columns.iter().map(|c| c[k].clone()).collect())
        .collect()
}

/// Level index per axis of run `k` of a grid with `sizes` levels per axis (first axis slowest).
pub fn grid_index(k: usize, sizes: &[usize]) -> Vec<usize> {
    let mut rest = k;
    let mut out: Vec<usize> = sizes
        .iter()
        .rev()
        .map(|&n| {
            let i = rest % n.max(1);
            rest /= n.max(1);
            i
        })
        .collect();
    out.reverse();
    out
}

/// 0..n in van der Corput order (bit-reversed indices of the next power of two, those < n
/// kept), lazily: a billion-run grid needs no list of its order.
pub fn interleaved(n: usize) -> impl Iterator<Item = usize> {
    let bits = if n <= 1 {
        0
    } else {
        usize::BITS - (n - 1).leading_zeros()
    };
    (0..1usize << bits)
        .map(move |k| {
            if bits == 0 {
                k
            } else {
                k.reverse_bits() >> (usize::BITS - bits)
            }
        })
        .filter(move |&k| k < n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_keep_the_order_written_and_expand_as_documented() {
        let spec = SweepSpec::parse(
            r#"
            base = "demo-2d"
            [axes]
            seed = { range = [1, 7, ], step = 3 }
            "controller.gains.alpha1" = { logspace = [0.1, 10.0, 3] }
            "integration.t_end_secs" = [2.0]
            "#,
        )
        .expect("parses");
        let paths: Vec<&str> = spec.axes.iter().map(|a| a.path.as_str()).collect();
        assert_eq!(
            paths,
            ["seed", "controller.gains.alpha1", "integration.t_end_secs"]
        );
        let seeds = levels(&spec.axes[0]).expect("levels");
        assert_eq!(seeds, [1, 4, 7].map(toml::Value::Integer));
        let a = levels(&spec.axes[1]).expect("levels");
        let a: Vec<f64> = a.iter().filter_map(toml::Value::as_float).collect();
        assert!(
            (a[0] - 0.1).abs() < 1e-15 && (a[1] - 1.0).abs() < 1e-12 && (a[2] - 10.0).abs() < 1e-12,
            "{a:?}"
        );
    }

    #[test]
    fn interleaving_visits_every_run_once_coarse_first() {
        for n in [1, 2, 3, 7, 8, 32, 33, 1000] {
            let mut o: Vec<usize> = interleaved(n).collect();
            assert_eq!(o.len(), n);
            o.sort_unstable();
            assert_eq!(o, (0..n).collect::<Vec<_>>());
        }
        // 4 × 8 grid (first axis slowest): the first 8 runs cover all 4 rows and 2 columns.
        let first: Vec<usize> = interleaved(32).take(8).collect();
        let rows: std::collections::BTreeSet<usize> = first.iter().map(|k| k / 8).collect();
        assert_eq!(rows.len(), 4);
    }
}
