//! Bad figure options and bad run directories, end to end through the built binary: unknown
//! formats, DPI out of range, unusable sizes, PNGs too large, and `containment figures DIR` on a
//! directory without (or with a damaged) trajectory.csv or summary.json all exit 2, name the
//! option or file and a fix on stderr, never panic, and `run` writes nothing when an option is bad.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_containment"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("containment-figbad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temporary directory");
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit code 2, no panic, a fix, and every needle on stderr.
fn assert_refused(case: &str, o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{case}: exit code; stderr:\n{err}"
    );
    assert!(!err.contains("panicked"), "{case}: panicked:\n{err}");
    assert!(err.contains("fix"), "{case}: no fix in:\n{err}");
    for n in needles {
        assert!(err.contains(n), "{case}: stderr lacks {n:?}:\n{err}");
    }
}

/// A short run's directory to re-render from.
fn run_dir(name: &str) -> PathBuf {
    let d = tmp(name);
    let o = bin()
        .args(["run", "demo-2d", "--t-end", "0.5", "--out"])
        .arg(&d)
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", stderr(&o));
    d
}

/// (case, options, needles on stderr)
const BAD_OPTIONS: [(&str, &[&str], &[&str]); 11] = [
    (
        "gif",
        &["--figures", "svg,gif"],
        &["--figures", "gif", "svg, pdf and png"],
    ),
    (
        "no-format",
        &["--figures", ","],
        &["--figures", "no figure format"],
    ),
    (
        "dpi-zero",
        &["--dpi", "0"],
        &["--dpi", "positive", "--dpi 300"],
    ),
    ("dpi-negative", &["--dpi", "-5"], &["--dpi", "positive"]),
    ("dpi-absurd", &["--dpi", "2401"], &["--dpi", "2400"]),
    ("dpi-text", &["--dpi", "high"], &["--dpi", "not a number"]),
    (
        "size-no-unit",
        &["--figure-size", "3.5"],
        &["--figure-size", "no unit", "3.5in"],
    ),
    (
        "size-unit",
        &["--figure-size", "3.5ft"],
        &["--figure-size", "unknown unit \"ft\""],
    ),
    (
        "size-tiny",
        &["--figure-size", "10mm"],
        &["--figure-size", "width", "mm"],
    ),
    (
        "size-huge",
        &["--figure-size", "3.5inx2m"],
        &["--figure-size", "unknown unit"],
    ),
    (
        "png-too-large",
        &["--figures", "png", "--dpi", "2400", "--figure-size", "20in"],
        &["--dpi", "Mpx", "lower --dpi"],
    ),
];

#[test]
fn bad_figure_options_exit_2_and_name_the_option_and_the_fix() {
    // Property: for `run` and `figures`, each bad --figures/--dpi/--figure-size exits 2 with the
    // option and a fix on stderr, and `run` creates no output directory.
    let dir = run_dir("options");
    for (case, opts, needles) in BAD_OPTIONS {
        let out = tmp(case).join("out");
        let run = bin()
            .args(["run", "demo-2d", "--t-end", "0.5", "--out"])
            .arg(&out)
            .args(opts)
            .output()
            .expect("run");
        assert_refused(&format!("run {case}"), &run, needles);
        assert!(!out.exists(), "{case}: run wrote {}", out.display());
        let fig = bin()
            .arg("figures")
            .arg(&dir)
            .args(opts)
            .output()
            .expect("figures");
        assert_refused(&format!("figures {case}"), &fig, needles);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_directory_without_its_files_exits_2_and_says_what_to_run() {
    // Property: `figures DIR` on a missing directory, on one without trajectory.csv and on one
    // without summary.json exits 2 naming the missing path and how to produce it.
    let missing = tmp("missing").join("nowhere");
    let o = bin()
        .arg("figures")
        .arg(&missing)
        .output()
        .expect("figures");
    assert_refused("missing dir", &o, &["nowhere", "not a directory"]);

    let empty = tmp("empty");
    let o = bin().arg("figures").arg(&empty).output().expect("figures");
    assert_refused(
        "no csv",
        &o,
        &["trajectory.csv", "is missing", "containment run"],
    );

    let d = run_dir("no-summary");
    std::fs::remove_file(d.join("summary.json")).expect("remove");
    let o = bin().arg("figures").arg(&d).output().expect("figures");
    assert_refused("no summary", &o, &["summary.json", "is missing"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_damaged_trajectory_or_summary_exits_2_and_names_row_column_or_field() {
    // Property: a cell that is not a number, a truncated row, a header that does not fit the
    // summary's followers, and a summary that is not JSON each exit 2 naming the file and where.
    let d = run_dir("damaged");
    let csv = std::fs::read_to_string(d.join("trajectory.csv")).expect("csv");
    let summary = std::fs::read_to_string(d.join("summary.json")).expect("summary");
    let mut lines: Vec<String> = csv.lines().map(str::to_owned).collect();
    let write = |text: &str| std::fs::write(d.join("trajectory.csv"), text).expect("write");
    let figures = || bin().arg("figures").arg(&d).output().expect("figures");

    let mut cells: Vec<String> = lines[2].split(',').map(str::to_owned).collect();
    cells[3] = "abc".to_owned();
    let bad_cell = [&lines[..2], &[cells.join(",")], &lines[3..]].concat();
    write(&(bad_cell.join("\n") + "\n"));
    assert_refused(
        "bad cell",
        &figures(),
        &[
            "trajectory.csv",
            "row 3",
            "column 4",
            "\"abc\" is not a number",
        ],
    );

    let short = lines[2].rsplit_once(',').expect("cells").0.to_owned();
    let truncated = [&lines[..2], &[short], &lines[3..]].concat();
    write(&(truncated.join("\n") + "\n"));
    assert_refused("short row", &figures(), &["trajectory.csv", "row 3"]);

    lines[0] = lines[0].replace("F1_", "G1_");
    write(&(lines.join("\n") + "\n"));
    assert_refused(
        "header",
        &figures(),
        &["trajectory.csv", "header", "summary.json"],
    );
    write(&csv);

    std::fs::write(d.join("summary.json"), "{ not json").expect("write");
    assert_refused("summary", &figures(), &["summary.json", "not valid JSON"]);
    std::fs::write(d.join("summary.json"), &summary).expect("write");

    let o = figures();
    assert!(o.status.success(), "the restored directory: {}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}
