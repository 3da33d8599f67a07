//! Exports of a run that need no file system: the trajectory as CSV text and the run summary as
//! JSON data. The CLI writes them to files; the app offers them as downloads.

use crate::digest;
use crate::sim::Run;
use crate::sim::metrics::{Sample, coordinate_names};
use serde::Serialize;

/// CSV header: t, leaders' q, then per follower q, q̇, e1, hull distances and effort norms, then ‖E1‖.
pub fn csv_header(run: &Run) -> Vec<String> {
    let sim = run.sim();
    let leaders: Vec<String> = sim
        .scenario()
        .leaders
        .iter()
        .map(|l| l.name.clone())
        .collect();
    let followers: Vec<String> = sim
        .scenario()
        .followers
        .iter()
        .map(|f| f.name.clone())
        .collect();
    csv_header_for(
        &coordinate_names(sim),
        &leaders,
        &followers,
        has_actuators(run),
    )
}

/// [`csv_header`] from the coordinate, leader and follower names (what `containment figures`
/// matches a trajectory.csv's header against), with or without the actuator columns.
pub fn csv_header_for(
    coords: &[&str],
    leaders: &[String],
    followers: &[String],
    actuators: bool,
) -> Vec<String> {
    let mut h = vec!["t_secs".to_owned()];
    for l in leaders {
        h.extend(coords.iter().map(|c| format!("{l}_{c}")));
    }
    for n in followers {
        h.extend(coords.iter().map(|c| format!("{n}_{c}")));
        h.extend(coords.iter().map(|c| format!("{n}_{c}_dot")));
        h.extend(coords.iter().map(|c| format!("{n}_e1_{c}")));
        h.extend(coords.iter().map(|c| format!("{n}_equilibrium_{c}")));
        h.push(format!("{n}_hull_distance_position"));
        h.push(format!("{n}_hull_distance_configuration"));
        h.push(format!("{n}_force_norm"));
        h.push(format!("{n}_moment_norm"));
    }
    h.push("e1_norm".to_owned());
    // Followers with actuators add the effort the plant received after the e1_norm column (so a run
    // without actuators keeps its columns); `*_force_norm` above is what the law commanded.
    if actuators {
        for n in followers {
            h.push(format!("{n}_applied_force_norm"));
            h.push(format!("{n}_applied_moment_norm"));
            h.push(format!("{n}_saturated"));
        }
    }
    h
}

fn has_actuators(run: &Run) -> bool {
    run.sim().actuators().iter().any(Option::is_some)
}

/// [`write_csv`], returning the FNV-1a 64 of the bytes written (what [`digest::csv_fnv1a`]
/// computes by formatting the CSV again).
pub fn write_csv_hashed<W: std::io::Write>(run: &Run, out: W) -> Result<u64, csv::Error> {
    let mut h = digest::Hashing::new(out);
    write_csv(run, &mut h)?;
    Ok(h.hash.hash())
}

/// Write the recorded history as CSV (one row per sample). Floats are written with Rust's
/// shortest round-trip formatting, so the bytes are a deterministic function of the run.
pub fn write_csv<W: std::io::Write>(run: &Run, out: W) -> Result<(), csv::Error> {
    write_csv_where(run, out, |_| true)
}

/// [`write_csv`] with only the rows whose time is in `t_lo..=t_hi` [s] (the header is the same).
pub fn write_csv_window<W: std::io::Write>(
    run: &Run,
    out: W,
    t_lo: f64,
    t_hi: f64,
) -> Result<(), csv::Error> {
    write_csv_where(run, out, |t| t >= t_lo && t <= t_hi)
}

/// [`write_csv`] of the samples whose time `keep` accepts.
fn write_csv_where<W: std::io::Write>(
    run: &Run,
    out: W,
    keep: impl Fn(f64) -> bool,
) -> Result<(), csv::Error> {
    let mut w = CsvRows::new(run, out)?;
    for s in run.recorder().samples().iter().filter(|s| keep(s.t_secs)) {
        w.row(s)?;
    }
    w.finish().map(|_| ())
}

/// `trajectory.csv` written a row at a time: the header from the run, then one row per
/// [`CsvRows::row`]. The CLI feeds it each sample as the run records it, on a thread of its own,
/// so the file is written while the run goes on (see `cli::run`).
pub struct CsvRows<W: std::io::Write> {
    w: csv::Writer<W>,
    row: Cells,
    num_followers: usize,
    dim: usize,
    actuators: bool,
    rows: usize,
}

impl<W: std::io::Write> CsvRows<W> {
    /// Write the header of `run`'s CSV to `out`.
    pub fn new(run: &Run, out: W) -> Result<Self, csv::Error> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record(csv_header(run))?;
        Ok(Self {
            w,
            row: Cells::default(),
            num_followers: run.sim().num_followers(),
            dim: run.sim().dim(),
            actuators: has_actuators(run),
            rows: 0,
        })
    }

    /// Write sample `s` as the next row.
    pub fn row(&mut self, s: &Sample) -> Result<(), csv::Error> {
        let (m, nf, row) = (self.dim, self.num_followers, &mut self.row);
        row.clear();
        row.push(s.t_secs);
        s.leader_q.iter().for_each(|&v| row.push(v));
        for i in 0..nf {
            let r = i * m..(i + 1) * m;
            s.follower_q(i, m).iter().for_each(|&v| row.push(v));
            s.follower_qd(i, m, nf).iter().for_each(|&v| row.push(v));
            let e1 = s.e1.get(r.clone()).unwrap_or(&[]);
            e1.iter().for_each(|&v| row.push(v));
            let eq = s.equilibrium_q.get(r).unwrap_or(&[]);
            eq.iter().for_each(|&v| row.push(v));
            for v in [
                &s.hull_distance_position,
                &s.hull_distance_configuration,
                &s.force_norm,
                &s.moment_norm,
            ] {
                row.push(v.get(i).copied().unwrap_or(f64::NAN));
            }
        }
        row.push(s.e1_norm);
        if self.actuators {
            for i in 0..nf {
                let a = s.actuation.get(i).copied().unwrap_or_default();
                row.push(a.applied_force_norm);
                row.push(a.applied_moment_norm);
                row.push_text(if a.saturated { "1" } else { "0" });
            }
        }
        self.rows += 1;
        self.w.write_record(row.filled())
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Whether the rows written are exactly `run`'s history (each recorded sample fed once, in
    /// order, and none thinned out since: a run whose history outgrew its budget keeps every
    /// second sample, and its CSV must then be written again from the history).
    pub fn is_history_of(&self, run: &Run) -> bool {
        self.rows == run.recorder().samples().len() && run.recorder().stride() == 1
    }

    /// Flush and give back the writer.
    pub fn finish(self) -> Result<W, csv::Error> {
        self.w.into_inner().map_err(|e| e.into_error().into())
    }
}

/// A CSV row's cells as one reused byte buffer and the end of each cell in it: each value is
/// `Display`'s shortest round-trip text ([`crate::decimal::push_f64`]: `f64::to_string`'s bytes,
/// without `core::fmt` or an allocation).
#[derive(Default)]
struct Cells {
    bytes: Vec<u8>,
    ends: Vec<usize>,
}

impl Cells {
    fn clear(&mut self) {
        self.bytes.clear();
        self.ends.clear();
    }

    fn push(&mut self, v: f64) {
        crate::decimal::push_f64(&mut self.bytes, v);
        self.ends.push(self.bytes.len());
    }

    fn push_text(&mut self, t: &str) {
        self.bytes.extend_from_slice(t.as_bytes());
        self.ends.push(self.bytes.len());
    }

    fn filled(&self) -> impl Iterator<Item = &[u8]> {
        let starts = std::iter::once(0).chain(self.ends.iter().copied());
        starts
            .zip(self.ends.iter().copied())
            .map(|(a, b)| &self.bytes[a..b])
    }
}

/// The CSV as a string (for the app's download).
pub fn csv_string(run: &Run) -> String {
    let mut buf = Vec::new();
    match write_csv(run, &mut buf) {
        Ok(()) => String::from_utf8(buf).unwrap_or_default(),
        Err(e) => format!("# CSV export failed: {e}\n"),
    }
}

/// The CSV of the samples in `t_lo..=t_hi` [s] as a string (the app's "visible window" download).
pub fn csv_string_window(run: &Run, t_lo: f64, t_hi: f64) -> String {
    let mut buf = Vec::new();
    match write_csv_window(run, &mut buf, t_lo, t_hi) {
        Ok(()) => String::from_utf8(buf).unwrap_or_default(),
        Err(e) => format!("# CSV export failed: {e}\n"),
    }
}

/// Per-follower part of the summary.
#[derive(Clone, Debug, Serialize)]
pub struct FollowerSummary {
    /// Node name.
    pub name: String,
    /// q at the end of the run.
    pub final_q: Vec<f64>,
    /// Distance to the leaders' hull in position at the end [m].
    pub final_hull_distance_position: f64,
    /// Distance to the leaders' hull in R^m at the end.
    pub final_hull_distance_configuration: f64,
    /// Largest ‖τ_force‖ at sampling instants [N].
    pub max_force_norm: f64,
    /// Largest ‖τ_moment‖ at sampling instants [N·m].
    pub max_moment_norm: f64,
    /// With an actuator: fraction of sampling instants at which the command exceeded τ_max.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub saturated_fraction: Option<f64>,
    /// With an actuator: largest ‖applied force‖ at sampling instants [N].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_applied_force_norm: Option<f64>,
    /// With an actuator: largest ‖applied moment‖ at sampling instants [N·m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_applied_moment_norm: Option<f64>,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Simulated horizon reached [s].
    pub t_end_secs: f64,
    /// Step [s].
    pub dt_secs: f64,
    /// Steps taken.
    pub steps: u64,
    /// Disturbance seed.
    pub seed: u64,
    /// ‖E1‖ at the end.
    pub final_e1_norm: f64,
    /// First time after which every follower stayed within `containment_tolerance` of the hull (null if never).
    pub containment_time_secs: Option<f64>,
    /// Tolerance used for `containment_time_secs`.
    pub containment_tolerance: f64,
    /// Validation warnings.
    pub warnings: Vec<String>,
    /// Wall-clock time of the simulation [s].
    pub wall_secs: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Whether the run reached its horizon (false: it stopped with `error`).
    pub completed: bool,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// One entry per follower.
    pub followers: Vec<FollowerSummary>,
    /// FNV-1a 64 over the bit patterns of the final state `[Q_F, Q̇_F, ν]`, 16 hex digits
    /// ([`crate::digest::state_digest`]): equal in two runs only if every bit of the state is.
    pub state_digest: String,
    /// FNV-1a 64 of `trajectory.csv`'s bytes, 16 hex digits ([`crate::digest::csv_fnv1a`]).
    pub trajectory_csv_fnv1a: String,
}

/// Build the summary of a run. `wall_secs` is measured by the caller (the core has no clock).
pub fn summary(run: &Run, wall_secs: f64, error: Option<String>) -> RunSummary {
    // Unreachable with the in-memory sink; an empty digest cannot match any real one.
    let csv = digest::csv_fnv1a(run).ok().map(|(h, _)| h);
    summary_with_csv(run, wall_secs, error, csv)
}

/// [`summary`] given the FNV-1a 64 of the run's `trajectory.csv` (from [`write_csv_hashed`]).
pub fn summary_with_csv(
    run: &Run,
    wall_secs: f64,
    error: Option<String>,
    csv_fnv1a: Option<u64>,
) -> RunSummary {
    let sim = run.sim();
    let nf = sim.num_followers();
    let latest = run.latest();
    let (maxf, maxm) = run.max_effort();
    let followers = (0..nf)
        .map(|i| FollowerSummary {
            name: sim
                .scenario()
                .followers
                .get(i)
                .map(|f| f.name.clone())
                .unwrap_or_default(),
            final_q: sim.follower_q(i).to_vec(),
            final_hull_distance_position: latest
                .and_then(|s| s.hull_distance_position.get(i).copied())
                .unwrap_or(f64::NAN),
            final_hull_distance_configuration: latest
                .and_then(|s| s.hull_distance_configuration.get(i).copied())
                .unwrap_or(f64::NAN),
            max_force_norm: maxf.get(i).copied().unwrap_or(0.0),
            max_moment_norm: maxm.get(i).copied().unwrap_or(0.0),
            saturated_fraction: sim
                .actuators()
                .get(i)
                .and_then(Option::as_ref)
                .and_then(|_| run.actuation().saturated_fraction(i)),
            max_applied_force_norm: sim
                .actuators()
                .get(i)
                .and_then(Option::as_ref)
                .and_then(|_| run.actuation().max_applied_force.get(i).copied()),
            max_applied_moment_norm: sim
                .actuators()
                .get(i)
                .and_then(Option::as_ref)
                .and_then(|_| run.actuation().max_applied_moment.get(i).copied()),
        })
        .collect();
    let t = sim.time_secs();
    RunSummary {
        scenario: sim.scenario().name.clone(),
        t_end_secs: t,
        dt_secs: sim.dt_secs(),
        steps: sim.step_index(),
        seed: sim.scenario().seed,
        final_e1_norm: latest.map_or(f64::NAN, |s| s.e1_norm),
        containment_time_secs: run.containment_time(),
        containment_tolerance: sim.scenario().metrics.containment_tolerance,
        warnings: sim.warnings().iter().map(ToString::to_string).collect(),
        wall_secs,
        real_time_factor: if wall_secs > 0.0 {
            t / wall_secs
        } else {
            f64::INFINITY
        },
        completed: error.is_none(),
        error,
        followers,
        state_digest: digest::hex(digest::state_digest(sim.state())),
        trajectory_csv_fnv1a: csv_fnv1a.map(digest::hex).unwrap_or_default(),
    }
}
