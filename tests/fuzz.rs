//! A bounded mutational fuzzer on stable: no input, however malformed, makes the parser, the
//! validator, a run, the check report or the exports panic or hang, or lets a NaN/infinity
//! through unflagged. Runs the whole `fuzz/corpus/` first, then seeded mutations for
//! `CONTAINMENT_FUZZ_SECS` seconds (default 30) from `CONTAINMENT_FUZZ_SEED` (default fixed).
//! `CONTAINMENT_FUZZ_INPUT=FILE` runs just that file (the reproducer printed on failure).

#[path = "support/fuzz_driver.rs"]
mod driver;

use std::io::Write as _;
use std::time::Duration;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v:?} is not a valid value")),
        Err(_) => default,
    }
}

/// No corpus file or mutation of one panics, hangs or passes a non-finite number silently.
#[test]
fn fuzz_corpus_and_mutations() {
    if let Ok(path) = std::env::var("CONTAINMENT_FUZZ_INPUT") {
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        println!("{path}: {}", containment::fuzz::exercise(&bytes));
        return;
    }
    let (corpus_dir, failures_dir) = driver::default_dirs();
    let cfg = driver::Config {
        secs: env_or("CONTAINMENT_FUZZ_SECS", 30.0),
        seed: env_or("CONTAINMENT_FUZZ_SEED", 0x00c0_ffee),
        corpus_dir,
        failures_dir,
        watchdog: Duration::from_secs(10),
        save_new: false,
        max_failures: 1,
    };
    let summary = driver::run(&cfg);
    // Straight to stderr, past libtest's capture, so CI logs show the line for a passing run too.
    let _ = writeln!(
        std::io::stderr(),
        "{} (seed {:#x})",
        summary.line(),
        cfg.seed
    );
    if let Some(f) = summary.failures.first() {
        panic!(
            "fuzzing found a failure: {}\ninput written to {}\nreproduce: {}",
            f.what,
            f.path.display(),
            driver::reproducer(&f.path)
        );
    }
    // The corpus alone must reach parse errors, validation errors and completed runs.
    for prefix in ["parse:", "invalid:", "ok"] {
        assert!(
            summary.signatures.keys().any(|s| s.starts_with(prefix)),
            "no input reached {prefix}: {:?}",
            summary.signatures
        );
    }
}
