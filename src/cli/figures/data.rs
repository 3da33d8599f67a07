//! Reading a run directory back into [`FigureData`] (`containment figures DIR`): the follower
//! names from `summary.json`, the samples from `trajectory.csv` ([`crate::figures::data::parse_csv`]).

use crate::figures::FigureData;
use crate::figures::data::parse_csv;
use anyhow::{Context as _, anyhow, bail};
use std::path::Path;

impl FigureData {
    /// Read a run directory written by `containment run`: `summary.json` for the follower names,
    /// `trajectory.csv` for the samples. Errors name the file (and row or column) and the fix.
    pub fn read_run_dir(dir: &Path) -> anyhow::Result<Self> {
        if !dir.is_dir() {
            bail!(
                "{} is not a directory (fix: pass the --out directory of an earlier `containment run`)",
                dir.display()
            );
        }
        let summary_path = dir.join("summary.json");
        let csv_path = dir.join("trajectory.csv");
        for p in [&csv_path, &summary_path] {
            if !p.is_file() {
                bail!(
                    "{} is missing (fix: point at the --out directory of a `containment run`, which writes trajectory.csv and summary.json, or run `containment run SCENARIO --out {}` first)",
                    p.display(),
                    dir.display()
                );
            }
        }
        let followers = read_follower_names(&summary_path)?;
        let file = std::fs::File::open(&csv_path)
            .with_context(|| format!("opening {}", csv_path.display()))?;
        parse_csv(std::io::BufReader::new(file), &followers)
            .with_context(|| format!("reading {}", csv_path.display()))
    }
}
/// Follower names from `summary.json` (`followers[].name`).
fn read_follower_names(path: &Path) -> anyhow::Result<Vec<String>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let fix = "fix: use the summary.json that `containment run` wrote next to trajectory.csv";
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| anyhow!("{} is not valid JSON: {e} ({fix})", path.display()))?;
    let list = v
        .get("followers")
        .and_then(|f| f.as_array())
        .ok_or_else(|| anyhow!("{} has no \"followers\" list ({fix})", path.display()))?;
    list.iter()
        .enumerate()
        .map(|(k, f)| {
            f.get("name")
                .and_then(|n| n.as_str())
                .map(str::to_owned)
                .ok_or_else(|| {
                    anyhow!(
                        "{}: followers[{k}] has no \"name\" string ({fix})",
                        path.display()
                    )
                })
        })
        .collect()
}
