//! Bad input, end to end through the built binary: every bad scenario of the README's "Bad input"
//! table makes `containment check FILE` and `containment run FILE` exit with the documented code,
//! name the field and a fix on stderr, never panic, leave an existing output directory untouched
//! when the input is invalid (exit 2), and keep the partial, finite trajectory of a run that stops
//! mid-way (exit 3).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_containment"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("containment-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn preset_text(name: &str) -> String {
    let path = format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// `text` with `old` replaced once (which must be there, so a preset change cannot make a case vacuous).
fn edit(text: &str, old: &str, new: &str) -> String {
    assert!(text.contains(old), "{old:?} not in the preset");
    text.replacen(old, new, 1)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SENTINEL: &str = "{\"previous\": \"run\"}";

/// Run `check` and `run` on `text`; both must exit 2, mention every `needles` entry and a fix on
/// stderr, not panic, and `run` must leave the output directory (holding an earlier summary) as it was.
fn assert_invalid(case: &str, ext: &str, text: &str, needles: &[&str]) {
    let dir = tmp(case);
    let file = dir.join(format!("{case}.{ext}"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("summary.json"), SENTINEL).unwrap();
    let check = bin().arg("check").arg(&file).output().unwrap();
    let run = bin()
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    for (what, o) in [("check", &check), ("run", &run)] {
        let err = stderr(o);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{case}: {what} exit code; stderr:\n{err}"
        );
        assert!(!err.contains("panicked"), "{case}: {what} panicked:\n{err}");
        assert!(err.contains("fix"), "{case}: {what} gives no fix:\n{err}");
        for n in needles {
            assert!(err.contains(n), "{case}: {what} stderr lacks {n:?}:\n{err}");
        }
    }
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        SENTINEL,
        "{case}: an invalid run touched the previous summary"
    );
    let entries = std::fs::read_dir(&out).unwrap().count();
    assert_eq!(entries, 1, "{case}: an invalid run wrote files");
}

/// Every data cell of a trajectory.csv, as (t, cells); panics on a cell that is not a finite number.
fn finite_rows(csv: &str) -> Vec<(f64, usize)> {
    csv.lines()
        .skip(1)
        .map(|line| {
            let cells: Vec<f64> = line
                .split(',')
                .map(|c| c.parse::<f64>().unwrap_or_else(|_| panic!("cell {c:?}")))
                .collect();
            assert!(
                cells.iter().all(|v| v.is_finite()),
                "non-finite cell in {line}"
            );
            (cells[0], cells.len())
        })
        .collect()
}

/// A run that stops mid-way exits 3, names the stop and a fix, and keeps trajectory.csv (finite,
/// up to the stop), summary.json (`completed: false`, the error) and the figures, replacing the
/// earlier run's files. Returns stderr.
fn assert_stops_midway(case: &str, text: &str, extra: &[&str], needles: &[&str]) -> String {
    let dir = tmp(case);
    let file = dir.join(format!("{case}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("summary.json"), SENTINEL).unwrap();
    let check = bin().arg("check").arg(&file).output().unwrap();
    assert_eq!(
        check.status.code(),
        Some(0),
        "{case}: check: {}",
        stderr(&check)
    );
    let run = bin()
        .arg("run")
        .arg(&file)
        .args(extra)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = stderr(&run);
    assert_eq!(run.status.code(), Some(3), "{case}: {err}");
    assert!(!err.contains("panicked"), "{case}: {err}");
    assert!(err.contains("fix"), "{case}: no fix in {err}");
    for n in needles {
        assert!(err.contains(n), "{case}: stderr lacks {n:?}:\n{err}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["completed"], false, "{case}");
    assert!(
        summary["error"].as_str().is_some_and(|e| !e.is_empty()),
        "{case}"
    );
    let stopped_at = summary["t_end_secs"].as_f64().expect("t_end_secs");
    let rows = finite_rows(&std::fs::read_to_string(out.join("trajectory.csv")).unwrap());
    assert!(!rows.is_empty(), "{case}: the partial trajectory was lost");
    assert!(rows.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 == w[1].1));
    assert_eq!(rows[0].0, 0.0);
    let last = rows.last().map_or(f64::NAN, |r| r.0);
    assert!(
        last <= stopped_at + 1e-12,
        "{case}: a row at t = {last} after the stop at {stopped_at}"
    );
    for fig in ["fig2_top.svg", "fig4_errors.svg"] {
        assert!(out.join(fig).exists(), "{case}: {fig} missing");
    }
    err
}

/// Malformed TOML and JSON, an empty file and a non-UTF-8 file exit 2 naming the place and a fix.
#[test]
fn unreadable_files_exit_2() {
    assert_invalid(
        "malformed-toml",
        "toml",
        "name = \"broken\"\ndim = [\n",
        &["TOML", "line 2"],
    );
    assert_invalid(
        "malformed-json",
        "json",
        "{\"name\": \"x\", \"dim\": 2, \"leaders\": [}",
        &["JSON", "line 1"],
    );
    assert_invalid("empty", "toml", "", &["missing field `name`"]);
    let dir = tmp("latin1");
    let file = dir.join("latin1.toml");
    std::fs::write(&file, b"name = \"caf\xe9\"\n").unwrap();
    let o = bin().arg("check").arg(&file).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("UTF-8"), "{}", stderr(&o));
}

/// An unknown field is refused, naming it and listing the valid ones.
#[test]
fn unknown_field_exits_2() {
    let text = edit(
        &preset_text("demo-2d"),
        "dim = 2",
        "dim = 2\ncolour = \"red\"",
    );
    assert_invalid(
        "unknown-field",
        "toml",
        &text,
        &["colour", "expected one of"],
    );
}

/// q0 of the wrong length and k_s of the wrong size name the field and the size wanted.
#[test]
fn wrong_dimensions_exit_2() {
    let demo = preset_text("demo-2d");
    let text = edit(&demo, "q0 = [3.0, 3.0]", "q0 = [3.0, 3.0, 3.0]");
    assert_invalid(
        "q0-length",
        "toml",
        &text,
        &["followers[0].q0", "give exactly 2 numbers"],
    );
    let text = edit(&demo, "k_s = 5.0", "k_s = [1.0, 2.0, 3.0]");
    assert_invalid("k_s-size", "toml", &text, &["controller.gains.k_s", "2×2"]);
}

/// A follower no leader reaches (Assumption 5) is named.
#[test]
fn unreachable_follower_exits_2() {
    // demo-2d: path F1–F2–F3–F4, L1→F1, L2→F3, L3→F4. Re-point F1–F2 so F2 hears nobody.
    let text = edit(
        &preset_text("demo-2d"),
        "from = \"F1\"\nto = \"F2\"",
        "from = \"F1\"\nto = \"F3\"",
    );
    let text = edit(
        &text,
        "from = \"F2\"\nto = \"F3\"",
        "from = \"F1\"\nto = \"F4\"",
    );
    assert_invalid(
        "unreachable",
        "toml",
        &text,
        &["Assumption 5", "F2", "edges"],
    );
}

/// Negative and NaN edge weights are refused at the edge.
#[test]
fn bad_edge_weights_exit_2() {
    let demo = preset_text("demo-2d");
    for (case, w) in [("weight-negative", "-1.0"), ("weight-nan", "nan")] {
        let text = edit(&demo, "weight = 1.0", &format!("weight = {w}"));
        assert_invalid(case, "toml", &text, &["edges[0].weight", "positive"]);
    }
}

/// Negative and NaN gains are refused at the gain.
#[test]
fn bad_gains_exit_2() {
    let demo = preset_text("demo-2d");
    for (case, a) in [("gain-negative", "-1.0"), ("gain-nan", "nan")] {
        let text = edit(&demo, "alpha1 = 1.0", &format!("alpha1 = {a}"));
        assert_invalid(
            case,
            "toml",
            &text,
            &["controller.gains.alpha1", "positive"],
        );
    }
}

/// dt = 0, dt < 0, dt = NaN and t_end < dt are refused at integration.dt_secs, in the file and
/// through `--dt`.
#[test]
fn bad_steps_exit_2() {
    let demo = preset_text("demo-2d");
    for (case, dt) in [
        ("dt-zero", "0.0"),
        ("dt-negative", "-0.001"),
        ("dt-nan", "nan"),
    ] {
        let text = edit(&demo, "dt_secs = 0.001", &format!("dt_secs = {dt}"));
        assert_invalid(case, "toml", &text, &["integration.dt_secs", "positive"]);
    }
    let text = edit(&demo, "t_end_secs = 30.0", "t_end_secs = 0.0005");
    assert_invalid(
        "t_end-below-dt",
        "toml",
        &text,
        &["integration.dt_secs", "longer than t_end_secs"],
    );
    let out = tmp("dt-flag").join("out");
    for dt in ["nan", "0", "-1"] {
        let o = bin()
            .args(["run", "demo-2d", &format!("--dt={dt}"), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "--dt {dt}: {}", stderr(&o));
        assert!(stderr(&o).contains("integration.dt_secs"), "{}", stderr(&o));
        assert!(
            !Path::new(&out).exists(),
            "--dt {dt} created the output directory"
        );
    }
}

/// An AUV starting beyond pitch 85° is refused at followers[i].q0[4].
#[test]
fn initial_pitch_beyond_85_degrees_exits_2() {
    let text = edit(
        &preset_text("paper"),
        "q0 = [0.0, 0.6, 0.1, 0.0, 0.0, 0.0]",
        "q0 = [0.0, 0.6, 0.1, 0.0, 1.5, 0.0]",
    );
    assert_invalid("pitch-86", "toml", &text, &["followers[0].q0[4]", "85°"]);
}

/// dt = 0.5 on the paper preset is valid (check exits 0) but RK4 diverges: run exits 3 naming
/// dt_secs in the fix, and keeps the finite trajectory up to the divergence.
#[test]
fn rk4_divergence_exits_3_and_keeps_the_partial_run() {
    let text = edit(&preset_text("paper"), "dt_secs = 0.001", "dt_secs = 0.5");
    assert_stops_midway("dt-0.5", &text, &[], &["diverged", "integration.dt_secs"]);
}

/// An AUV pitching up fast reaches the 85° guard mid-run: run exits 3 naming the pitch and the
/// follower, and keeps the trajectory up to the stop.
#[test]
fn pitch_reaching_85_degrees_exits_3_and_keeps_the_partial_run() {
    let text = edit(
        &preset_text("paper"),
        "q0 = [0.0, 0.6, 0.1, 0.0, 0.0, 0.0]\nqd0 = [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
        "q0 = [0.0, 0.6, 0.1, 0.0, 1.4, 0.0]\nqd0 = [2.0, 0.0, 0.0, 0.0, 3.0, 0.0]",
    );
    // A small step, so the guard (not RK4 divergence) is what stops it; record every step.
    let text = edit(
        &text,
        "record_interval_secs = 0.01",
        "record_interval_secs = 0.0001",
    );
    let err = assert_stops_midway(
        "pitch-run",
        &text,
        &["--dt", "0.0001", "--t-end", "1"],
        &["pitch", "F1", "85"],
    );
    assert!(err.contains("singularity"), "{err}");
}

/// A closed stdout (`containment check FILE | head -1`) ends the command quietly with its normal
/// exit code; before, `println!` panicked with "failed printing to stdout: Broken pipe".
#[test]
fn a_closed_stdout_is_not_a_panic() {
    for args in [&["check", "paper"][..], &["export", "paper"], &["presets"]] {
        let mut child = bin()
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    }
}

/// The water-side inputs (issue 13) name their field and a fix and exit 2: B ≤ 0, a non-symmetric or
/// indefinite M_A, τ_max ≤ 0, a negative lag and a current of the wrong dimension.
#[test]
fn bad_water_and_actuator_inputs_exit_2() {
    let prestero = preset_text("paper-prestero");
    assert_invalid(
        "buoyancy-negative",
        "toml",
        &edit(&prestero, "buoyancy = 306.0", "buoyancy = -5.0"),
        &["followers[0].model.params.buoyancy", "positive"],
    );
    assert_invalid(
        "added-mass-asymmetric",
        "toml",
        &edit(
            &prestero,
            "[0.0, 35.5, 0.0, 0.0, 0.0, -1.93]",
            "[0.0, 35.5, 0.0, 0.0, 0.0, 1.0]",
        ),
        &[
            "followers[0].model.params.added_mass_matrix",
            "not symmetric",
        ],
    );
    let indefinite = edit(
        &edit(
            &prestero,
            "[0.0, 35.5, 0.0, 0.0, 0.0, -1.93]",
            "[0.0, 35.5, 0.0, 0.0, 0.0, -20.0]",
        ),
        "[0.0, -1.93, 0.0, 0.0, 0.0, 4.88]",
        "[0.0, -20.0, 0.0, 0.0, 0.0, 4.88]",
    );
    assert_invalid(
        "added-mass-indefinite",
        "toml",
        &indefinite,
        &["followers[0].model.params.added_mass_matrix", "indefinite"],
    );
    let saturated = preset_text("paper-saturated");
    assert_invalid(
        "tau-max-zero",
        "toml",
        &edit(
            &saturated,
            "tau_max = [40.0, 40.0, 40.0, 2.0, 2.0, 2.0]",
            "tau_max = [40.0, 0.0, 40.0, 2.0, 2.0, 2.0]",
        ),
        &["followers[0].actuator.tau_max[1]", "positive"],
    );
    assert_invalid(
        "lag-negative",
        "toml",
        &edit(&saturated, "lag_secs = 0.1", "lag_secs = -0.1"),
        &["followers[0].actuator.lag_secs", "negative"],
    );
    assert_invalid(
        "current-2d",
        "toml",
        &edit(
            &preset_text("paper-cross-current"),
            "velocity = [0.0, 0.3, 0.0]",
            "velocity = [0.3, 0.0]",
        ),
        &["current.velocity", "three numbers"],
    );
}

/// Bad network input (issue 9): negative or NaN delay, a probability outside [0, 1], a rate ≤ 0,
/// reversed or overlapping down-intervals, a follower transmitting to a leader, and a reversed
/// one-way edge that cuts a follower off: exit 2 with the field (or the follower) named.
#[test]
fn bad_network_inputs_exit_2() {
    let delay = preset_text("paper-delay");
    assert_invalid(
        "delay-negative",
        "toml",
        &edit(&delay, "delay_secs = 0.05", "delay_secs = -0.05"),
        &["network.delay_secs", "≥ 0"],
    );
    assert_invalid(
        "delay-nan",
        "toml",
        &edit(&delay, "delay_secs = 0.05", "delay_secs = nan"),
        &["network.delay_secs", "NaN"],
    );
    assert_invalid(
        "loss-above-one",
        "toml",
        &edit(&delay, "loss_probability = 0.0", "loss_probability = 1.5"),
        &["network.loss_probability", "[0, 1]"],
    );
    let directed = preset_text("paper-directed");
    let first_edge = "from = \"F1\"\nto = \"F2\"\nweight = 1.0\ndirected = true";
    assert_invalid(
        "rate-zero",
        "toml",
        &edit(
            &directed,
            first_edge,
            &format!("{first_edge}\nsample_rate_hz = 0.0"),
        ),
        &["edges[0].sample_rate_hz", "positive"],
    );
    assert_invalid(
        "down-reversed",
        "toml",
        &edit(
            &directed,
            first_edge,
            &format!("{first_edge}\ndown = [[20.0, 10.0]]"),
        ),
        &["edges[0].down[0]", "ends before it starts"],
    );
    assert_invalid(
        "down-overlapping",
        "toml",
        &edit(
            &directed,
            first_edge,
            &format!("{first_edge}\ndown = [[1.0, 5.0], [4.0, 6.0]]"),
        ),
        &[
            "edges[0].down[1]",
            "starts before the previous interval ends",
        ],
    );
    assert_invalid(
        "follower-to-leader",
        "toml",
        &edit(
            &directed,
            "from = \"L1\"\nto = \"F1\"",
            "from = \"F1\"\nto = \"L1\"\ndirected = true",
        ),
        &["edges[5].directed", "leaders do not listen"],
    );
    assert_invalid(
        "reversed-cuts-off",
        "toml",
        &edit(
            &directed,
            "from = \"F4\"\nto = \"F5\"",
            "from = \"F5\"\nto = \"F4\"",
        ),
        &["Assumption 5", "F5"],
    );
}
