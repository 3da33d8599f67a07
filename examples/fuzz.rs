//! Grow the fuzz corpus: `cargo run --no-default-features --release --example fuzz -- --secs 600
//! [--seed N] [--no-save] [--keep-going] [--input FILE]`. Runs the stable fuzz loop of `tests/fuzz.rs` and saves
//! each input with an outcome signature the corpus has not reached into `fuzz/corpus/` (the
//! committed corpus stays under 190 files and 1.9 MB). `--input FILE` runs one file and prints
//! its outcome.

#[path = "../tests/support/fuzz_driver.rs"]
mod driver;

use std::time::Duration;

fn main() -> std::process::ExitCode {
    let mut secs = 60.0;
    let mut seed: u64 = 1;
    let mut save = true;
    let mut max_failures = 1;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |what: &str| args.next().unwrap_or_else(|| panic!("{a} needs {what}"));
        match a.as_str() {
            "--secs" => {
                secs = value("seconds")
                    .parse()
                    .unwrap_or_else(|e| panic!("--secs: {e}"))
            }
            "--seed" => {
                seed = value("a number")
                    .parse()
                    .unwrap_or_else(|e| panic!("--seed: {e}"))
            }
            "--no-save" => save = false,
            "--keep-going" => max_failures = 50,
            "--input" => {
                let path = value("a file");
                let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
                println!("{path}: {}", containment::fuzz::exercise(&bytes));
                return std::process::ExitCode::SUCCESS;
            }
            other => {
                eprintln!(
                    "unknown argument {other}; usage: fuzz [--secs N] [--seed N] [--no-save] [--keep-going] [--input FILE]"
                );
                return std::process::ExitCode::from(2);
            }
        }
    }
    let (corpus_dir, failures_dir) = driver::default_dirs();
    let cfg = driver::Config {
        secs,
        seed,
        corpus_dir,
        failures_dir,
        watchdog: Duration::from_secs(10),
        save_new: save,
        max_failures,
    };
    let summary = driver::run(&cfg);
    println!("{} (seed {seed})", summary.line());
    for (sig, n) in &summary.signatures {
        println!("  {n:>8}  {sig}");
    }
    let _ = std::fs::create_dir_all(&cfg.failures_dir);
    let slowest = cfg.failures_dir.join("slowest-input");
    if std::fs::write(&slowest, &summary.slowest_input).is_ok() {
        println!(
            "slowest input ({:.3} s): {}",
            summary.slowest_secs,
            slowest.display()
        );
    }
    for p in &summary.saved {
        println!("saved {}", p.display());
    }
    for f in &summary.failures {
        eprintln!(
            "failure: {}\ninput: {}\nreproduce: {}\n",
            f.what,
            f.path.display(),
            driver::reproducer(&f.path)
        );
    }
    if summary.failures.is_empty() {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    }
}
