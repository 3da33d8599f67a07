//! What the figures draw, as one plain type fed two ways: from a live [`Run`] (`containment run`,
//! the app) or parsed back from a run's `trajectory.csv` text ([`parse_csv`]; the CLI's
//! `containment figures DIR` reads the files and the follower names in `summary.json`). The CSV stores every float in shortest round-trip form, so both ways give the
//! same bits and therefore byte-identical SVGs.

use crate::sim::Run;
use crate::sim::metrics::Sample;
use crate::sim::metrics::coordinate_names;
use anyhow::{Context as _, anyhow, bail};

/// Coordinate names of a task-space scenario, in CSV order (the first `dim` are used).
const TASK_COORDS: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
/// Coordinate names of a joint-space (two-link arm) scenario.
const JOINT_COORDS: [&str; 2] = ["q1", "q2"];

/// One recorded instant, with only what the figures draw.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureSample {
    /// Time [s].
    pub t_secs: f64,
    /// Leaders' q, leader-major (L·m).
    pub leader_q: Vec<f64>,
    /// Followers' q, follower-major (F·m).
    pub follower_q: Vec<f64>,
    /// Lemma 1 equilibria q_d, follower-major (F·m).
    pub equilibrium_q: Vec<f64>,
    /// Containment errors e₁, follower-major (F·m).
    pub e1: Vec<f64>,
    /// ‖τ‖ over the translational coordinates, per follower [N] (joint torques [N·m] for arms).
    pub force_norm: Vec<f64>,
    /// ‖τ‖ over the rotational coordinates, per follower [N·m] (0 when m ≤ 3).
    pub moment_norm: Vec<f64>,
    /// ‖E₁‖ over all followers.
    pub e1_norm: f64,
}

/// Everything the four figures need from a run, independent of where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureData {
    /// Coordinate names in order ("x", "y", … or "q1", "q2"); their count is the dimension m.
    pub coordinates: Vec<String>,
    /// Leader names in order.
    pub leaders: Vec<String>,
    /// Follower names in order.
    pub followers: Vec<String>,
    /// Recorded samples in time order.
    pub samples: Vec<FigureSample>,
}

impl FigureSample {
    /// What the figures draw of `s`, one recorded instant of a run of `nf` followers in
    /// dimension `m`.
    pub fn from_sample(s: &Sample, m: usize, nf: usize) -> Self {
        Self {
            t_secs: s.t_secs,
            leader_q: s.leader_q.clone(),
            follower_q: (0..nf)
                .flat_map(|i| padded(s.follower_q(i, m), m))
                .collect(),
            equilibrium_q: s.equilibrium_q.clone(),
            e1: s.e1.clone(),
            force_norm: s.force_norm.clone(),
            moment_norm: s.moment_norm.clone(),
            e1_norm: s.e1_norm,
        }
    }

    /// Bytes this sample holds.
    pub fn bytes(&self) -> usize {
        let f64s = self.leader_q.len()
            + self.follower_q.len()
            + self.equilibrium_q.len()
            + self.e1.len()
            + self.force_norm.len()
            + self.moment_norm.len();
        f64s * size_of::<f64>() + size_of::<Self>()
    }
}

impl FigureData {
    /// Copy what the figures draw out of a run's recorded history.
    pub fn from_run(run: &Run) -> Self {
        let (m, nf) = (run.sim().dim(), run.sim().num_followers());
        let samples = run.recorder().samples().iter();
        Self::of_run(
            run,
            samples
                .map(|s| FigureSample::from_sample(s, m, nf))
                .collect(),
        )
    }

    /// The figures of `run` drawing `samples` (its history, as [`FigureSample::from_sample`]
    /// made them).
    pub fn of_run(run: &Run, samples: Vec<FigureSample>) -> Self {
        let sim = run.sim();
        let (m, nf) = (sim.dim(), sim.num_followers());
        let scenario = sim.scenario();
        let coordinates: Vec<String> = (0..m)
            .map(|c| {
                coordinate_names(sim)
                    .get(c)
                    .map_or_else(|| "q".to_owned(), |n| (*n).to_owned())
            })
            .collect();
        Self {
            coordinates,
            leaders: scenario.leaders.iter().map(|l| l.name.clone()).collect(),
            followers: (0..nf)
                .map(|i| {
                    scenario
                        .followers
                        .get(i)
                        .map_or_else(|| format!("F{}", i + 1), |f| f.name.clone())
                })
                .collect(),
            samples,
        }
    }
}

/// `v` with exactly `m` entries (NaN where the recorder had none), so indexing stays aligned.
fn padded(v: &[f64], m: usize) -> impl Iterator<Item = f64> + '_ {
    (0..m).map(move |c| v.get(c).copied().unwrap_or(f64::NAN))
}

/// The coordinate names and leader names that make `header` exactly what `containment run`
/// writes for `followers`: the dimension is the one whose column count and names fit.
fn infer_layout(
    header: &[String],
    followers: &[String],
) -> anyhow::Result<(Vec<String>, Vec<String>)> {
    let nf = followers.len();
    for set in [&TASK_COORDS[..], &JOINT_COORDS[..]] {
        for m in 1..=set.len() {
            let per_follower = 4 * m + 4;
            let Some(rest) = header.len().checked_sub(2 + nf * per_follower) else {
                continue;
            };
            if rest % m != 0 {
                continue;
            }
            let coords = &set[..m];
            let suffix = format!("_{}", coords[0]);
            let leaders: Option<Vec<String>> = (0..rest / m)
                .map(|l| {
                    header
                        .get(1 + l * m)
                        .and_then(|h| h.strip_suffix(&suffix))
                        .map(str::to_owned)
                })
                .collect();
            let Some(leaders) = leaders else { continue };
            if crate::export::csv_header_for(coords, &leaders, followers, false) == header {
                return Ok((coords.iter().map(|c| (*c).to_owned()).collect(), leaders));
            }
        }
    }
    let first = header.iter().take(4).cloned().collect::<Vec<_>>().join(",");
    bail!(
        "the header ({} columns, starting {first}…) is not the one `containment run` writes for the {nf} follower(s) named in summary.json ({}) (fix: keep trajectory.csv and summary.json of the same run together and unedited, or re-run the scenario)",
        header.len(),
        followers.join(", ")
    )
}

/// Parse a trajectory CSV whose followers are `followers`.
pub fn parse_csv<R: std::io::Read>(reader: R, followers: &[String]) -> anyhow::Result<FigureData> {
    // Flexible: a row of the wrong length gets our message (row, counts, fix), not csv's.
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(reader);
    let header: Vec<String> = r
        .headers()
        .context("reading the header row (fix: re-run the scenario to write it again)")?
        .iter()
        .map(str::to_owned)
        .collect();
    let (coordinates, leaders) = infer_layout(&header, followers)?;
    let (m, nl, nf) = (coordinates.len(), leaders.len(), followers.len());
    let mut samples = Vec::new();
    let mut record = csv::StringRecord::new();
    let mut row = 1usize;
    while r.read_record(&mut record).with_context(|| {
        format!(
            "row {} (fix: the file is damaged; re-run the scenario to write it again)",
            row + 1
        )
    })? {
        row += 1;
        if record.len() != header.len() {
            bail!(
                "row {row} has {} cells, the header {} (fix: the file is truncated or edited; re-run the scenario)",
                record.len(),
                header.len()
            );
        }
        let cell = |k: usize| -> anyhow::Result<f64> {
            let text = record.get(k).unwrap_or("");
            text.trim().parse::<f64>().map_err(|_| {
                anyhow!(
                    "row {row}, column {} ({}): {text:?} is not a number (fix: re-run the scenario; `containment run` writes only numbers, NaN and inf)",
                    k + 1,
                    header.get(k).map_or("?", String::as_str)
                )
            })
        };
        let mut s = FigureSample {
            t_secs: cell(0)?,
            leader_q: Vec::with_capacity(nl * m),
            follower_q: Vec::with_capacity(nf * m),
            equilibrium_q: Vec::with_capacity(nf * m),
            e1: Vec::with_capacity(nf * m),
            force_norm: Vec::with_capacity(nf),
            moment_norm: Vec::with_capacity(nf),
            e1_norm: cell(header.len() - 1)?,
        };
        for k in 0..nl * m {
            s.leader_q.push(cell(1 + k)?);
        }
        for i in 0..nf {
            let base = 1 + nl * m + i * (4 * m + 4);
            for c in 0..m {
                s.follower_q.push(cell(base + c)?);
                s.e1.push(cell(base + 2 * m + c)?);
                s.equilibrium_q.push(cell(base + 3 * m + c)?);
            }
            s.force_norm.push(cell(base + 4 * m + 2)?);
            s.moment_norm.push(cell(base + 4 * m + 3)?);
        }
        samples.push(s);
    }
    Ok(FigureData {
        coordinates,
        leaders,
        followers: followers.to_vec(),
        samples,
    })
}
