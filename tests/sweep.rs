//! `containment sweep`: every row is the run `containment run BASE --set …` gives for its values;
//! a resumed sweep equals an uninterrupted one; shards merged equal the unsharded sweep row for
//! row; a diverging run is a row, not a failed sweep; bad sweep files exit 2 naming the problem.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_containment"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("containment-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 3 × 4 grid on the 2-D demo, 1 s per run.
const SMALL: &str = r#"
base = "demo-2d"
set = ["integration.t_end_secs=1.0"]
[axes]
"controller.gains.alpha1" = [0.5, 1.0, 2.0]
seed = { range = [1, 4] }
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    bin()
        .arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// results.csv without the wall-time column (the only one that differs between runs), by row.
fn rows(out: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(out.join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let wall = h.iter().position(|c| c == "wall_secs").unwrap();
    r.records()
        .map(|rec| {
            rec.unwrap()
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != wall)
                .map(|(_, c)| c.to_owned())
                .collect()
        })
        .collect()
}

#[test]
fn rows_are_the_runs_of_run_with_their_values() {
    let dir = tmp("rows");
    let file = write(&dir, "s.toml", SMALL);
    let out = dir.join("out");
    let o = sweep(&file, &out, &["--threads", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = rows(&out);
    assert_eq!(rows.len(), 12);
    // Sorted by run; first axis slowest: run 5 is α1 = 1.0, seed 2.
    assert_eq!(rows[5][..3], ["5", "1.0", "2"]);
    let digest_col = rows[0].len() - 1;
    for k in [0usize, 5, 11] {
        let run_out = dir.join(format!("run{k}"));
        let o = bin()
            .args(["run", "demo-2d", "--out"])
            .arg(&run_out)
            .args(["--set", "integration.t_end_secs=1.0"])
            .arg("--set")
            .arg(format!("controller.gains.alpha1={}", rows[k][1]))
            .arg("--set")
            .arg(format!("seed={}", rows[k][2]))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run_out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(
            summary["state_digest"].as_str(),
            Some(rows[k][digest_col].as_str()),
            "run {k}"
        );
        assert_eq!(summary["completed"], true);
    }
    // A heatmap per metric for the one pair of axes.
    let maps = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.file_name().to_string_lossy().starts_with("heatmap_"))
        })
        .count();
    assert_eq!(maps, containment::sweep::METRICS.len());
    // A line figure per metric for the numeric axis α1 (not for seed): each finite run is a dot.
    let line = std::fs::read_to_string(out.join("line_final_e1_norm__controller_gains_alpha1.svg"))
        .unwrap();
    assert_eq!(
        line.matches("<circle").count(),
        12 + 1,
        "12 runs and the legend's dot"
    );
    assert!(!out.join("line_final_e1_norm__seed.svg").exists());
}

#[test]
fn a_resumed_sweep_and_merged_shards_equal_one_uninterrupted_sweep() {
    let dir = tmp("resume");
    let file = write(&dir, "s.toml", SMALL);
    let whole = dir.join("whole");
    assert!(sweep(&file, &whole, &[]).status.success());
    let want = rows(&whole);

    // Interrupted: keep the header and 5 rows, and a torn sixth line; rerunning completes it.
    let part = dir.join("part");
    assert!(sweep(&file, &part, &[]).status.success());
    let text = std::fs::read_to_string(part.join("results.csv")).unwrap();
    let mut lines: Vec<&str> = text.lines().take(6).collect();
    let torn = &text.lines().nth(6).unwrap()[..10];
    lines.push(torn);
    std::fs::write(part.join("results.csv"), lines.join("\n")).unwrap();
    let o = sweep(&file, &part, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("5 already in"), "{err}");
    assert_eq!(rows(&part), want);

    // Three shards, merged.
    let mut dirs = Vec::new();
    for k in 1..=3 {
        let d = dir.join(format!("shard{k}"));
        let o = sweep(&file, &d, &["--shard", &format!("{k}/3")]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(rows(&d).len(), 4);
        dirs.push(d);
    }
    let merged = dir.join("merged");
    let o = bin()
        .args(["sweep", "merge"])
        .args(&dirs)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(rows(&merged), want);
    // A shard's directory refuses another shard of the sweep.
    let o = sweep(&file, &dirs[0], &["--shard", "2/3"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_diverging_run_is_a_row_and_the_sweep_goes_on() {
    let dir = tmp("diverge");
    let file = write(
        &dir,
        "s.toml",
        r#"
base = "paper"
set = ["integration.t_end_secs=2.0"]
[axes]
"integration.dt_secs" = [0.001, 0.5]
"#,
    );
    let out = dir.join("out");
    let o = sweep(&file, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(out.join("results.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let recs: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(recs.len(), 2);
    assert_eq!(&recs[0][col("completed")], "true");
    assert_eq!(&recs[1][col("completed")], "false");
    assert!(recs[1][col("error")].contains("diverged") || recs[1][col("error")].contains("pitch"));
}

#[test]
fn bad_sweeps_exit_2_naming_the_problem() {
    let dir = tmp("bad");
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "unknown field",
            "base = \"demo-2d\"\n[axes]\n\"controller.gains.alpha9\" = [1.0]\n",
            &["alpha9"],
        ),
        (
            "empty axis",
            "base = \"demo-2d\"\n[axes]\nseed = []\n",
            &["seed", "empty"],
        ),
        (
            "wrong type",
            "base = \"demo-2d\"\n[axes]\n\"controller.gains.alpha1\" = [[1, 2]]\n",
            &["alpha1"],
        ),
        (
            "invalid value",
            "base = \"demo-2d\"\n[axes]\n\"controller.gains.alpha1\" = [1.0, -1.0]\n",
            &["alpha1", "-1"],
        ),
        ("no axes", "base = \"demo-2d\"\n[axes]\n", &["axes"]),
        (
            "unknown base",
            "base = \"nope\"\n[axes]\nseed = [1]\n",
            &["nope"],
        ),
        (
            "over a million runs",
            "base = \"demo-2d\"\n[axes]\nseed = { range = [1, 1001] }\n\"controller.gains.alpha1\" = { linspace = [0.5, 2.0, 1001] }\n",
            &["--yes"],
        ),
    ];
    for (what, text, needles) in cases {
        let file = write(&dir, "bad.toml", text);
        let out = dir.join("out");
        let o = sweep(&file, &out, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        for n in needles {
            assert!(err.contains(n), "{what}: stderr lacks {n:?}: {err}");
        }
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert!(!out.join("results.csv").exists(), "{what}");
    }
    let file = write(&dir, "ok.toml", SMALL);
    for shard in ["3/2", "0/2", "x"] {
        let o = sweep(&file, &dir.join("o"), &["--shard", shard]);
        assert_eq!(o.status.code(), Some(2), "--shard {shard}");
    }
}
