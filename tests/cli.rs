//! The CLI contract of the README: files written, summary.json and check --json fields, exit codes.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_containment"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("containment-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `run` writes trajectory.csv (header naming every column), summary.json with the contract's
/// fields, and the four figures, and exits 0.
#[test]
fn run_writes_all_outputs() {
    let out = tmp("run");
    let st = bin()
        .args(["run", "paper", "--out"])
        .arg(&out)
        .args(["--t-end", "1.5", "--seed", "9"])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "t_secs",
        "L1_x",
        "L4_yaw",
        "F1_x",
        "F5_yaw_dot",
        "F3_e1_pitch",
        "F2_hull_distance_position",
        "F2_hull_distance_configuration",
        "F4_force_norm",
        "F4_moment_norm",
        "e1_norm",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 151, "1.5 s at 10 ms plus t = 0");
    assert!(rows.iter().all(|r| r.split(',').count() == header.len()));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "t_end_secs",
        "dt_secs",
        "steps",
        "seed",
        "final_e1_norm",
        "containment_time_secs",
        "warnings",
        "wall_secs",
        "followers",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["steps"], 1500);
    assert_eq!(summary["seed"], 9);
    // The file (written on a thread of its own while the run went on) is the CSV of the run's
    // history, and summary.json carries the FNV-1a 64 of exactly its bytes.
    let mut s = containment::sim::presets::paper();
    s.integration.t_end_secs = 1.5;
    s.seed = 9;
    let mut run = containment::sim::Run::new(&s, 64 << 20).unwrap();
    run.run_to(1.5, |_| {}).unwrap();
    let mut history = Vec::new();
    containment::export::write_csv(&run, &mut history).unwrap();
    assert!(
        csv.as_bytes() == history,
        "trajectory.csv differs from the history's CSV"
    );
    let fnv = csv.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    assert_eq!(summary["trajectory_csv_fnv1a"], format!("{fnv:016x}"));
    let f = &summary["followers"][0];
    for key in [
        "name",
        "final_q",
        "final_hull_distance_position",
        "final_hull_distance_configuration",
        "max_force_norm",
        "max_moment_norm",
    ] {
        assert!(f.get(key).is_some(), "follower summary lacks {key}");
    }
    for fig in [
        "fig2_top.svg",
        "fig3_front.svg",
        "fig4_errors.svg",
        "fig5_effort.svg",
    ] {
        assert!(out.join(fig).exists(), "{fig} missing");
    }
}

/// `check --json` on a directed graph says so: complex eigenvalues, their smallest real part and
/// Theorem 1's scope.
#[test]
fn check_json_carries_directedness() {
    let st = bin()
        .args(["check", "paper-directed", "--json"])
        .output()
        .unwrap();
    assert!(st.status.success());
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["directed"], true);
    let ev = v["lb_eigenvalues_complex"].as_array().unwrap();
    assert_eq!(ev.len(), 5);
    assert!(ev.iter().any(|e| e[1].as_f64().unwrap().abs() > 0.5));
    assert!(v["lb_min_real_part"].as_f64().unwrap() > 0.5);
    assert!(
        v["theorem_scope"]
            .as_str()
            .unwrap()
            .contains("undirected follower graphs only")
    );
    let st = bin().args(["check", "paper", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["directed"], false);
    assert!(
        v["lb_eigenvalues_complex"]
            .as_array()
            .unwrap()
            .iter()
            .all(|e| e[1] == 0.0)
    );
}

/// `check --json` reports validity, L_B's eigenvalues, W and the gain conditions; the paper's gains break (17).
#[test]
fn check_json_has_the_contract_fields() {
    let st = bin().args(["check", "paper", "--json"]).output().unwrap();
    assert!(st.status.success());
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v["valid"], true);
    assert_eq!(v["lb_eigenvalues"].as_array().unwrap().len(), 5);
    assert_eq!(v["equilibrium_weights"].as_array().unwrap().len(), 5);
    assert_eq!(v["equilibrium_weights"][0].as_array().unwrap().len(), 4);
    let g = &v["gain_conditions"][0];
    assert_eq!(g["law"], "paper");
    let alpha1 = g["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "(17) α1 > ½")
        .expect("the paper's law states (17)");
    assert_eq!(alpha1["holds"], false);
    assert_eq!(alpha1["value"], 0.2);
    assert!(v["errors"].as_array().unwrap().is_empty());
    assert!(!v["warnings"].as_array().unwrap().is_empty());
}

/// Invalid input exits 2 with the field named on stderr, writes nothing and does not panic.
#[test]
fn invalid_input_exits_2() {
    let dir = tmp("bad");
    let file = dir.join("bad.toml");
    let text = std::process::Command::new(env!("CARGO_BIN_EXE_containment"))
        .args(["export", "demo-2d"])
        .output()
        .unwrap()
        .stdout;
    let text = String::from_utf8(text)
        .unwrap()
        .replacen("alpha1 = 1.0", "alpha1 = -1.0", 1);
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let st = bin()
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("controller.gains.alpha1"), "{err}");
    assert!(!err.contains("panicked"));
    assert!(!out.join("summary.json").exists());
    std::fs::write(&file, "this is = not [toml").unwrap();
    let st = bin().arg("check").arg(&file).output().unwrap();
    assert_eq!(st.status.code(), Some(2));
    let st = bin()
        .args(["run", "no-such-preset", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("paper"));
    let st = bin()
        .args(["run", "paper", "--dt=-1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("integration.dt_secs"));
}

/// A run that diverges exits 3, and its summary says it did not complete.
#[test]
fn diverged_run_exits_3() {
    let out = tmp("diverge");
    let st = bin()
        .args(["run", "paper-double", "--dt", "0.5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        st.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert!(String::from_utf8_lossy(&st.stderr).contains("diverged"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["completed"], false);
}

/// `presets` lists every preset and `export` prints a file that `check` accepts.
#[test]
fn presets_and_export() {
    let st = bin().arg("presets").output().unwrap();
    let text = String::from_utf8_lossy(&st.stdout);
    for p in ["paper", "paper-double", "arms", "demo-2d"] {
        assert!(text.lines().any(|l| l.starts_with(p)), "{p} not listed");
    }
    let dir = tmp("export");
    let exported = bin().args(["export", "arms"]).output().unwrap().stdout;
    std::fs::write(dir.join("arms.toml"), exported).unwrap();
    assert!(
        bin()
            .arg("check")
            .arg(dir.join("arms.toml"))
            .status()
            .unwrap()
            .success()
    );
}

/// `run --set` changes a field (the digest moves) and `compare` writes the table, per-variant files
/// and overlays, with the paper's law first and its digest equal to `run`'s.
#[test]
fn set_and_compare_write_what_they_promise() {
    let dir = tmp("compare");
    let st = bin()
        .args(["compare", "paper-vs-baselines", "--t-end", "2", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("comparison.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(lines[0].starts_with(
        "name,law,completed,containment_time_secs,final_e1_norm,mean_e1_norm_last_10s"
    ));
    assert!(lines[1].starts_with("paper,paper,true"));
    for f in [
        "comparison.json",
        "compare_e1.svg",
        "compare_hull_distance.svg",
        "pd/trajectory.csv",
        "sliding_mode/summary.json",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let run_dir = tmp("compare-run");
    let st = bin()
        .args(["run", "paper", "--t-end", "2", "--out"])
        .arg(&run_dir)
        .output()
        .unwrap();
    assert!(st.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    let digest = summary["state_digest"].as_str().unwrap();
    assert!(
        lines[1].ends_with(digest),
        "the paper variant's digest equals `run paper`'s ({digest})"
    );
    let st = bin()
        .args([
            "run",
            "paper",
            "--t-end",
            "2",
            "--set",
            "controller.gains.alpha1=0.7",
            "--out",
        ])
        .arg(&run_dir)
        .output()
        .unwrap();
    assert!(st.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_ne!(summary["state_digest"].as_str().unwrap(), digest);
}

/// A bad `--set` or `--variant` exits 2 naming the field or the law kind, and writes nothing.
#[test]
fn bad_overrides_exit_2_naming_the_field() {
    for (args, needle) in [
        (
            vec!["run", "paper", "--set", "controller.gains.alpha9=1"],
            "alpha9",
        ),
        (
            vec!["run", "paper", "--set", "controller.gains.alpha1=[1,2]"],
            "alpha1",
        ),
        (
            vec!["check", "paper", "--set", "followers[7].q0=[0,0,0,0,0,0]"],
            "followers[7]",
        ),
        (
            vec!["compare", "paper", "--variant", "x: controller.kind=lqr"],
            "lqr",
        ),
        (
            vec![
                "compare",
                "paper",
                "--variant",
                "x: controller={kind=\"pd\", gains={k_p=1}}",
            ],
            "k_d",
        ),
        (
            vec!["compare", "paper", "--variant", "a:", "--variant", "a:"],
            "named",
        ),
        (vec!["compare", "paper"], "no variants"),
    ] {
        let dir = tmp("bad-set").join("out");
        let mut cmd = bin();
        cmd.args(&args);
        if args[0] != "check" {
            cmd.arg("--out").arg(&dir);
        }
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks {needle:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!dir.join("comparison.csv").exists());
    }
}

fn run_ok(args: &[&str]) -> String {
    let st = bin().args(args).output().unwrap();
    assert!(
        st.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&st.stderr)
    );
    String::from_utf8(st.stdout).unwrap()
}

fn summary_digest(dir: &std::path::Path) -> String {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    s["state_digest"].as_str().unwrap().to_owned()
}

/// `link` prints a link; `run`, `check` and `compare` take it wherever they take a scenario, and
/// `run LINK` gives the state digest of the scenario the link encodes.
#[test]
fn links_print_and_run_like_their_scenario() {
    let edits = [
        "--set",
        "controller.gains.alpha1=0.7",
        "--set",
        "integration.t_end_secs=1.5",
    ];
    let mut args = vec![
        "link",
        "paper",
        "--time-secs",
        "1.25",
        "--base-url",
        "https://example.org/c/",
    ];
    args.extend(edits);
    let link = run_ok(&args).trim().to_owned();
    assert!(link.starts_with("https://example.org/c/#e="), "{link}");
    assert!(link.len() < 2000, "{} characters", link.len());

    let (a, b) = (tmp("link-a"), tmp("link-b"));
    run_ok(&["run", &link, "--out", a.to_str().unwrap()]);
    let mut direct = vec!["run", "paper", "--out", b.to_str().unwrap()];
    direct.extend(edits);
    run_ok(&direct);
    assert_eq!(summary_digest(&a), summary_digest(&b));
    let unedited = tmp("link-c");
    run_ok(&[
        "run",
        "paper",
        "--t-end",
        "1.5",
        "--out",
        unedited.to_str().unwrap(),
    ]);
    assert_ne!(
        summary_digest(&a),
        summary_digest(&unedited),
        "the edits travel"
    );

    // check and compare take it too, and a link takes more edits.
    let report: serde_json::Value =
        serde_json::from_str(&run_ok(&["check", &link, "--json"])).unwrap();
    assert_eq!(report["valid"], true);
    let cmp = tmp("link-cmp");
    run_ok(&[
        "compare",
        &link,
        "--variant",
        "a1: controller.gains.alpha1=1.0",
        "--out",
        cmp.to_str().unwrap(),
    ]);
    assert!(cmp.join("comparison.csv").exists());
    let again = run_ok(&["link", &link, "--set", "seed=4"]);
    assert!(again.starts_with("#e="), "{again}");
    let d = tmp("link-d");
    run_ok(&["run", again.trim(), "--out", d.to_str().unwrap()]);
    assert_ne!(
        summary_digest(&d),
        summary_digest(&a),
        "the added seed edit applies"
    );
}

/// A damaged link, a bad time and an invalid scenario are refused with exit 2 and the reason.
#[test]
fn bad_links_exit_2_naming_the_fault() {
    let cases: [(&[&str], &str); 4] = [
        (
            &["run", "#e=AAAA", "--out", "/tmp/containment-never"],
            "damaged",
        ),
        (&["check", "https://example.org/#e=%%%"], "base64url"),
        (&["link", "paper", "--time-secs", "99"], "--time-secs 99"),
        (
            &["link", "paper", "--set", "integration.dt_secs=-1"],
            "dt_secs",
        ),
    ];
    for (args, needle) in cases {
        let st = bin().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert_eq!(st.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(err.contains("fix"), "{args:?}: {err}");
    }
}

/// `run` into a directory holding an earlier run's files replaces them (same bytes as a fresh
/// directory gets), leaves nothing behind of the old ones (they are moved aside and removed on
/// another thread), and does not touch files it does not write: a symlinked summary.json's
/// target, a PNG figure when only SVGs are asked for, or anything else there.
#[test]
fn run_into_an_earlier_runs_directory_replaces_just_its_own_files() {
    let run = |out: &std::path::Path, t_end: &str| {
        let out = out.to_str().expect("a UTF-8 temporary directory");
        run_ok(&["run", "paper", "--out", out, "--t-end", t_end]);
    };
    let (fresh, reused) = (tmp("replace-fresh"), tmp("replace-reused"));
    run(&fresh, "1.0");
    run(&reused, "2.0");
    std::fs::write(reused.join("notes.txt"), "mine").unwrap();
    std::fs::write(reused.join("fig2_top.png"), "an old picture").unwrap();
    run(&reused, "1.0");
    for name in ["trajectory.csv", "fig2_top.svg", "fig5_effort.svg"] {
        assert_eq!(
            std::fs::read(fresh.join(name)).unwrap(),
            std::fs::read(reused.join(name)).unwrap(),
            "{name}"
        );
    }
    let mut names: Vec<String> = std::fs::read_dir(&reused)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "fig2_top.png",
            "fig2_top.svg",
            "fig3_front.svg",
            "fig4_errors.svg",
            "fig5_effort.svg",
            "notes.txt",
            "summary.json",
            "trajectory.csv"
        ]
    );
    assert_eq!(
        std::fs::read_to_string(reused.join("notes.txt")).unwrap(),
        "mine"
    );
    let summary = std::fs::read_to_string(reused.join("summary.json")).unwrap();
    assert!(summary.contains("\"t_end_secs\": 1.0"), "{summary}");
    // A symlink stays a symlink, and the run writes through it as before.
    #[cfg(unix)]
    {
        let target = tmp("replace-target").join("kept.json");
        std::fs::write(&target, "{}").unwrap();
        std::fs::remove_file(reused.join("summary.json")).unwrap();
        std::os::unix::fs::symlink(&target, reused.join("summary.json")).unwrap();
        run(&reused, "0.5");
        let link = std::fs::symlink_metadata(reused.join("summary.json")).unwrap();
        assert!(link.file_type().is_symlink());
        let through = std::fs::read_to_string(&target).unwrap();
        assert!(through.contains("\"t_end_secs\": 0.5"), "{through}");
        let _ = std::fs::remove_dir_all(target.parent().unwrap());
    }
    let _ = (
        std::fs::remove_dir_all(&fresh),
        std::fs::remove_dir_all(&reused),
    );
}
