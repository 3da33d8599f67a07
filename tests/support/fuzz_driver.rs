//! The stable fuzz loop shared by `tests/fuzz.rs` (CI) and `examples/fuzz.rs` (corpus growth):
//! run every corpus file, then seeded mutations of them for a time budget, each input on a worker
//! thread under `catch_unwind` with a wall-clock watchdog. A panic, a broken invariant or a hang
//! stops the loop and writes the input to the failures directory.

#![allow(dead_code)] // each includer uses a different part

use containment::fuzz::{self, Outcome, mutate::Mutator};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Largest committed corpus [files, bytes]; saving stops before either is reached.
pub const CORPUS_MAX_FILES: usize = 190;
pub const CORPUS_MAX_BYTES: u64 = 1_900_000;
/// Inputs larger than this are not saved to the corpus [bytes].
const SAVE_MAX_BYTES: usize = 16 << 10;
/// Mutation bases kept in memory.
const POOL_MAX: usize = 4_000;

/// Settings of one fuzzing session.
pub struct Config {
    /// Time budget for the mutation phase [s].
    pub secs: f64,
    /// Seed of the mutator.
    pub seed: u64,
    /// Directory of seed inputs.
    pub corpus_dir: PathBuf,
    /// Where failing inputs are written.
    pub failures_dir: PathBuf,
    /// An input taking longer than this is a hang.
    pub watchdog: Duration,
    /// Save inputs with a signature the corpus does not have into `corpus_dir`.
    pub save_new: bool,
    /// Stop after this many distinct failures (1 in CI; more when triaging).
    pub max_failures: usize,
}

/// A failing input.
pub struct Failure {
    /// Where the input was written.
    pub path: PathBuf,
    /// Panic message, broken invariant or "hang".
    pub what: String,
}

/// What a session did.
pub struct Summary {
    /// Inputs run (corpus and mutated).
    pub inputs: u64,
    /// Wall-clock seconds.
    pub secs: f64,
    /// Inputs per outcome signature.
    pub signatures: BTreeMap<String, u64>,
    /// Corpus files written (save mode).
    pub saved: Vec<PathBuf>,
    /// Slowest input [s].
    pub slowest_secs: f64,
    /// The slowest input itself.
    pub slowest_input: Vec<u8>,
    /// Slowest mutation (making an input, not running it) [s].
    pub slowest_mutation_secs: f64,
    /// Distinct failures (by message with digits removed), in the order found.
    pub failures: Vec<Failure>,
}

impl Summary {
    /// The one-line report.
    pub fn line(&self) -> String {
        format!(
            "fuzz: {} inputs in {:.1} s, {} distinct outcome signatures, slowest input {:.3} s, slowest mutation {:.3} s, {} saved, {}",
            self.inputs,
            self.secs,
            self.signatures.len(),
            self.slowest_secs,
            self.slowest_mutation_secs,
            self.saved.len(),
            match self.failures.first() {
                None => "no failures".to_owned(),
                Some(f) => format!(
                    "{} FAILURE(S), first: {} (input: {})",
                    self.failures.len(),
                    f.what,
                    f.path.display()
                ),
            }
        )
    }
}

/// The default places: `fuzz/corpus` in the package, failures under the target directory.
pub fn default_dirs() -> (PathBuf, PathBuf) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_absolute() { p } else { root.join(p) })
        .unwrap_or_else(|| root.join("target"));
    (
        root.join("fuzz").join("corpus"),
        target.join("fuzz-failures"),
    )
}

/// Every regular file of `dir`, sorted by name.
pub fn load_corpus(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(Result::ok)
                .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    std::fs::read(e.path()).ok().map(|b| (name, b))
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn extension(bytes: &[u8]) -> &'static str {
    match std::str::from_utf8(bytes) {
        Ok(t) if t.trim_start().starts_with('{') => "json",
        Ok(_) => "toml",
        Err(_) => "bin",
    }
}

fn slug(sig: &str) -> String {
    let s: String = sig
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    s.chars().take(60).collect()
}

type Verdict = Result<Result<Outcome, fuzz::Violation>, String>;

/// One worker thread that runs inputs under `catch_unwind`.
struct Worker {
    tx: mpsc::Sender<Vec<u8>>,
    rx: mpsc::Receiver<Verdict>,
}

impl Worker {
    fn spawn() -> Self {
        let (tx, inputs) = mpsc::channel::<Vec<u8>>();
        let (results, rx) = mpsc::channel::<Verdict>();
        std::thread::Builder::new()
            .name("fuzz-worker".into())
            .spawn(move || {
                for bytes in inputs {
                    let verdict =
                        std::panic::catch_unwind(|| fuzz::try_exercise(&bytes)).map_err(|p| {
                            p.downcast_ref::<&str>()
                                .map(|s| (*s).to_owned())
                                .or_else(|| p.downcast_ref::<String>().cloned())
                                .unwrap_or_else(|| "a panic with a non-string payload".into())
                        });
                    if results.send(verdict).is_err() {
                        break;
                    }
                }
            })
            .unwrap_or_else(|e| panic!("cannot start the fuzz worker: {e}"));
        Self { tx, rx }
    }
}

/// Run a session.
pub fn run(cfg: &Config) -> Summary {
    let start = Instant::now();
    let corpus = load_corpus(&cfg.corpus_dir);
    assert!(
        !corpus.is_empty(),
        "no corpus files in {}",
        cfg.corpus_dir.display()
    );
    let mut summary = Summary {
        inputs: 0,
        secs: 0.0,
        signatures: BTreeMap::new(),
        saved: Vec::new(),
        slowest_secs: 0.0,
        slowest_input: Vec::new(),
        slowest_mutation_secs: 0.0,
        failures: Vec::new(),
    };
    let mut failure_kinds = std::collections::BTreeSet::new();
    let mut worker = Worker::spawn();
    let mut pool: Vec<Vec<u8>> = Vec::new();
    let mut corpus_files = corpus.len();
    let mut corpus_bytes: u64 = corpus.iter().map(|(_, b)| b.len() as u64).sum();
    let mut mutator = Mutator::new(cfg.seed);
    let mut phase_corpus = corpus.into_iter().map(|(_, b)| b);
    loop {
        let (bytes, from_corpus) = match phase_corpus.next() {
            Some(b) => (b, true),
            None => {
                if start.elapsed().as_secs_f64() >= cfg.secs {
                    break;
                }
                let base = &pool[mutator.below(pool.len())];
                let other = &pool[mutator.below(pool.len())];
                let t0 = Instant::now();
                let input = mutator.mutate(base, other);
                summary.slowest_mutation_secs = summary
                    .slowest_mutation_secs
                    .max(t0.elapsed().as_secs_f64());
                (input, false)
            }
        };
        let t0 = Instant::now();
        if worker.tx.send(bytes.clone()).is_err() {
            worker = Worker::spawn();
            let _ = worker.tx.send(bytes.clone());
        }
        let verdict = match worker.rx.recv_timeout(cfg.watchdog) {
            Ok(v) => v,
            Err(_) => Err(format!(
                "hang: no result after {:.0} s (watchdog)",
                cfg.watchdog.as_secs_f64()
            )),
        };
        let took = t0.elapsed().as_secs_f64();
        if took > summary.slowest_secs {
            summary.slowest_secs = took;
            summary.slowest_input.clone_from(&bytes);
        }
        summary.inputs += 1;
        let what = match verdict {
            Ok(Ok(outcome)) => {
                let sig = outcome.to_string();
                let count = summary.signatures.entry(sig.clone()).or_insert(0);
                *count += 1;
                let new = *count == 1;
                // Bases: the corpus, every new signature, and now and then an input that ran (the
                // deepest path, so worth mutating further).
                let ran = matches!(outcome, Outcome::RanOk { .. } | Outcome::Stopped { .. });
                if pool.len() < POOL_MAX && (new || from_corpus || (ran && mutator.below(20) == 0))
                {
                    pool.push(bytes.clone());
                }
                if new
                    && !from_corpus
                    && cfg.save_new
                    && bytes.len() <= SAVE_MAX_BYTES
                    && corpus_files < CORPUS_MAX_FILES
                    && corpus_bytes + bytes.len() as u64 <= CORPUS_MAX_BYTES
                {
                    let path = cfg.corpus_dir.join(format!(
                        "found-{}-{:08x}.{}",
                        slug(&sig),
                        fnv(&bytes) as u32,
                        extension(&bytes)
                    ));
                    if std::fs::write(&path, &bytes).is_ok() {
                        corpus_files += 1;
                        corpus_bytes += bytes.len() as u64;
                        summary.saved.push(path);
                    }
                }
                continue;
            }
            Ok(Err(violation)) => format!("invariant broken: {violation}"),
            Err(panic) => panic,
        };
        let kind: String = what.chars().filter(|c| !c.is_ascii_digit()).collect();
        if !failure_kinds.insert(kind) {
            continue;
        }
        let _ = std::fs::create_dir_all(&cfg.failures_dir);
        let path = cfg.failures_dir.join(format!(
            "failure-{:016x}.{}",
            fnv(&bytes),
            extension(&bytes)
        ));
        let _ = std::fs::write(&path, &bytes);
        summary.failures.push(Failure { path, what });
        if summary.failures.len() >= cfg.max_failures {
            break;
        }
    }
    summary.secs = start.elapsed().as_secs_f64();
    summary
}

/// The command that re-runs one saved input.
pub fn reproducer(path: &Path) -> String {
    format!(
        "CONTAINMENT_FUZZ_INPUT={} cargo test --no-default-features --test fuzz -- --nocapture",
        path.display()
    )
}
