//! `containment sweep SWEEP.toml --out DIR`: a parameter sweep ([`crate::sweep`]) run in parallel
//! (one run per rayon task, each run single-threaded), coarse-to-fine, streamed to
//! `DIR/results.csv` as runs finish (so memory stays flat and an interrupted sweep resumes where it
//! stopped), then a heatmap SVG per metric for each pair of grid axes. `--shard K/N` runs every
//! N-th run; `containment sweep merge DIR... --out DIR` joins shards.

mod heatmap;
mod lines;

use super::{CliError, invalid, load_scenario};
use crate::sweep::{self, Mode, Plan, Row, SweepSpec, header};
use anyhow::Context as _;
use std::collections::BTreeMap;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// File names in the output directory.
const RESULTS: &str = "results.csv";
const META: &str = "sweep.json";

/// `K/N`: this process runs the runs whose index is K−1 modulo N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub k: u64,
    /// Number of shards.
    pub n: u64,
}

/// Parse `--shard K/N` (1 ≤ K ≤ N).
pub fn parse_shard(text: &str) -> Result<Shard, String> {
    let bad = || format!("--shard {text}: write K/N with 1 ≤ K ≤ N, e.g. --shard 2/4");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (u64, u64) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok(Shard { k, n })
}

/// What identifies a sweep's output: a directory holds one sweep (and one shard of it).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Meta {
    /// FNV-1a of the sweep file's text and the base scenario's TOML.
    fingerprint: String,
    /// Runs in the whole sweep.
    runs: usize,
    /// Axis paths, in column order.
    axes: Vec<String>,
    /// Level texts per axis (grid), for the heatmaps of a merged directory.
    levels: Vec<Vec<String>>,
    /// Grid or hypercube.
    mode: Mode,
    /// `K/N`, or "1/1".
    shard: String,
}

fn fnv(parts: &[&str]) -> String {
    let mut h = crate::digest::Fnv1a::default();
    for p in parts {
        h.update(p.as_bytes());
        h.update(&[0]);
    }
    crate::digest::hex(h.hash())
}

/// Run a sweep file.
pub fn run_sweep(
    file: &Path,
    out: &Path,
    threads: Option<usize>,
    shard: Option<Shard>,
    yes: bool,
) -> Result<(), CliError> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("reading the sweep file {}", file.display()))
        .map_err(invalid)?;
    let spec =
        SweepSpec::parse(&text).map_err(|e| invalid(anyhow::anyhow!("{}: {e}", file.display())))?;
    let base_arg = if crate::sim::presets::get(&spec.base).is_some() {
        spec.base.clone()
    } else {
        file.parent()
            .unwrap_or(Path::new("."))
            .join(&spec.base)
            .to_string_lossy()
            .into_owned()
    };
    let base = load_scenario(&base_arg)
        .map_err(|e| invalid(e.context(format!("{}: base = \"{}\"", file.display(), spec.base))))?;
    let plan =
        Plan::new(&spec, &base).map_err(|e| invalid(anyhow::anyhow!("{}: {e}", file.display())))?;
    let shard = shard.unwrap_or(Shard { k: 1, n: 1 });
    let total = plan.len() as u64;
    if total > sweep::CONFIRM_ABOVE && !yes {
        return Err(invalid(anyhow::anyhow!(
            "the sweep has {total} runs (more than {}); pass --yes to run it anyway, or use --shard K/N to split it",
            sweep::CONFIRM_ABOVE
        )));
    }
    let meta = Meta {
        fingerprint: fnv(&[&text, &plan.base.to_toml()]),
        runs: plan.len(),
        axes: plan.paths.clone(),
        levels: plan
            .levels
            .iter()
            .map(|ls| ls.iter().map(|l| l.text.clone()).collect())
            .collect(),
        mode: plan.mode,
        shard: format!("{}/{}", shard.k, shard.n),
    };
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(invalid)?;
    let meta_path = out.join(META);
    if let Ok(old) = std::fs::read_to_string(&meta_path) {
        let old: Meta = serde_json::from_str(&old)
            .with_context(|| format!("{} is not a sweep's {META}", out.display()))
            .map_err(invalid)?;
        if old != meta {
            return Err(invalid(anyhow::anyhow!(
                "{} holds another sweep (or another shard of it: {} vs {}); use a new --out directory to start this one",
                out.display(),
                old.shard,
                meta.shard
            )));
        }
    }
    write_json(&meta_path, &meta).map_err(invalid)?;

    let results = out.join(RESULTS);
    let done = read_done(&results, &plan.paths).map_err(invalid)?;
    let todo: Vec<usize> = plan
        .order()
        .filter(|&k| k as u64 % shard.n == shard.k - 1 && !done.contains_key(&k))
        .collect();
    let mine = (0..plan.len())
        .filter(|&k| k as u64 % shard.n == shard.k - 1)
        .count();
    eprintln!(
        "sweep: {} runs ({} in shard {}/{}), {} already in {}, {} to run",
        plan.len(),
        mine,
        shard.k,
        shard.n,
        mine - todo.len(),
        results.display(),
        todo.len()
    );
    let fresh = !results.exists() || done.is_empty();
    let writer = open_results(&results, &plan.paths, fresh, &done).map_err(invalid)?;
    let writer = Mutex::new(writer);
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(todo.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs [{elapsed}<{eta}] {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let start = std::time::Instant::now();
    let failures = std::sync::atomic::AtomicUsize::new(0);
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let write_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let one = |k: usize| {
        let t0 = std::time::Instant::now();
        let row = sweep::run_one(&plan, k);
        let wall = t0.elapsed().as_secs_f64();
        if !row.completed {
            failures.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        if let Ok(mut w) = writer.lock()
            && let Err(e) = append(&mut w, &row, &plan.paths, wall)
            && let Ok(mut slot) = write_error.lock()
        {
            slot.get_or_insert(e);
        }
        let n = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        match &bar {
            Some(b) => b.inc(1),
            None if todo.len() >= 50 && n.is_multiple_of(todo.len() / 10) => {
                eprintln!(
                    "sweep: {n}/{} runs, {:.1} s",
                    todo.len(),
                    start.elapsed().as_secs_f64()
                );
            }
            None => {}
        }
    };
    sweep::map_runs(&todo, threads, one);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(e) = write_error.into_inner().ok().flatten() {
        return Err(CliError {
            code: 1,
            error: e.context(format!("writing {}", results.display())),
        });
    }
    let wall = start.elapsed().as_secs_f64();
    let n = todo.len();
    eprintln!(
        "sweep: ran {n} runs in {wall:.2} s ({:.2} runs/s), {} did not complete",
        if wall > 0.0 { n as f64 / wall } else { 0.0 },
        failures.load(std::sync::atomic::Ordering::Relaxed)
    );
    finish(out, &meta).map_err(invalid)
}

/// The rows already in `results.csv`, by run index; a row cut short by an interruption is
/// dropped (its run runs again).
fn read_done(path: &Path, paths: &[String]) -> anyhow::Result<BTreeMap<usize, Vec<String>>> {
    let mut done = BTreeMap::new();
    if !path.exists() {
        return Ok(done);
    }
    let want = header(paths);
    let mut r = csv::ReaderBuilder::new().flexible(true).from_path(path)?;
    let h: Vec<String> = r.headers()?.iter().map(str::to_owned).collect();
    anyhow::ensure!(
        h == want,
        "{} has other columns than this sweep's; use a new --out directory",
        path.display()
    );
    for rec in r.records() {
        let Ok(rec) = rec else { continue };
        if rec.len() != want.len() {
            continue;
        }
        if let Some(Ok(k)) = rec.get(0).map(str::parse::<usize>) {
            done.insert(k, rec.iter().map(str::to_owned).collect());
        }
    }
    Ok(done)
}

/// `results.csv` ready for appending: a fresh file with its header, or the kept rows rewritten
/// (dropping a torn last line) when resuming.
fn open_results(
    path: &Path,
    paths: &[String],
    fresh: bool,
    done: &BTreeMap<usize, Vec<String>>,
) -> anyhow::Result<csv::Writer<std::fs::File>> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut w = csv::Writer::from_path(&tmp)?;
        w.write_record(header(paths))?;
        if !fresh {
            for rec in done.values() {
                w.write_record(rec)?;
            }
        }
        w.flush()?;
    }
    std::fs::rename(&tmp, path)?;
    let file = std::fs::OpenOptions::new().append(true).open(path)?;
    Ok(csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(file))
}

fn append(
    w: &mut csv::Writer<std::fs::File>,
    row: &Row,
    paths: &[String],
    wall: f64,
) -> anyhow::Result<()> {
    w.write_record(row.record(paths, wall))?;
    // Each row reaches the disk as it finishes: an interrupted sweep loses at most the runs in flight.
    w.flush()?;
    Ok(())
}

fn write_json(path: &Path, v: &impl serde::Serialize) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(v)?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}

/// Sort `results.csv` by run and draw the heatmaps.
fn finish(out: &Path, meta: &Meta) -> anyhow::Result<()> {
    let results = out.join(RESULTS);
    let rows = read_done(&results, &meta.axes)?;
    {
        let mut w = csv::Writer::from_path(results.with_extension("csv.tmp"))?;
        w.write_record(header(&meta.axes))?;
        for rec in rows.values() {
            w.write_record(rec)?;
        }
        w.flush()?;
    }
    std::fs::rename(results.with_extension("csv.tmp"), &results)?;
    if meta.mode == Mode::Grid {
        let written = heatmap::write_all(out, meta, &rows)?;
        if !written.is_empty() {
            eprintln!("sweep: {} heatmap(s) in {}", written.len(), out.display());
        }
        let written = lines::write_all(out, meta, &rows)?;
        if !written.is_empty() {
            eprintln!(
                "sweep: {} line figure(s) in {}",
                written.len(),
                out.display()
            );
        }
    }
    Ok(())
}

/// `containment sweep merge DIR... --out DIR`: the union of shard directories of one sweep.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), CliError> {
    if dirs.is_empty() {
        return Err(invalid(anyhow::anyhow!(
            "merge needs the shard directories: containment sweep merge DIR1 DIR2 ... --out DIR"
        )));
    }
    let mut metas = Vec::new();
    for d in dirs {
        let text = std::fs::read_to_string(d.join(META))
            .with_context(|| format!("{} is not a sweep output (no {META})", d.display()))
            .map_err(invalid)?;
        let m: Meta = serde_json::from_str(&text)
            .with_context(|| format!("reading {}", d.join(META).display()))
            .map_err(invalid)?;
        metas.push(m);
    }
    let first = metas[0].clone();
    for (d, m) in dirs.iter().zip(&metas) {
        if m.fingerprint != first.fingerprint {
            return Err(invalid(anyhow::anyhow!(
                "{} holds another sweep than {}; merge shards of one sweep file",
                d.display(),
                dirs[0].display()
            )));
        }
    }
    let mut rows = BTreeMap::new();
    for d in dirs {
        rows.extend(read_done(&d.join(RESULTS), &first.axes).map_err(invalid)?);
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(invalid)?;
    let meta = Meta {
        shard: "1/1".into(),
        ..first
    };
    {
        let mut w = csv::Writer::from_path(out.join(RESULTS))
            .map_err(|e| invalid(anyhow::Error::new(e)))?;
        let mut write = || -> anyhow::Result<()> {
            w.write_record(header(&meta.axes))?;
            for rec in rows.values() {
                w.write_record(rec)?;
            }
            w.flush()?;
            Ok(())
        };
        write().map_err(invalid)?;
    }
    write_json(&out.join(META), &meta).map_err(invalid)?;
    let missing = meta.runs - rows.len();
    eprintln!(
        "sweep merge: {} of {} runs from {} directories{}",
        rows.len(),
        meta.runs,
        dirs.len(),
        if missing > 0 {
            format!(" ({missing} missing: run the remaining shards)")
        } else {
            String::new()
        }
    );
    finish(out, &meta).map_err(invalid)
}
