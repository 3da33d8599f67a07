//! Bit reproducibility: every preset's run reproduces its golden digests, the CSV bytes are a pure
//! function of the scenario (two runs in one process, and the CLI binary's file, agree byte for byte),
//! and summary.json carries the same digests as `containment::digest::run_digest`.

use containment::digest::{self, RunDigest};
use containment::export;
use containment::sim::{Run, presets};
use std::path::PathBuf;
use std::process::Command;

/// One golden run: `name` (a preset or `swarm-auv-N`) run to `secs` (its own horizon if `None`).
struct Golden {
    name: &'static str,
    secs: Option<f64>,
    steps: u64,
    state_digest: &'static str,
    csv_fnv1a: &'static str,
    csv_bytes: u64,
}

// GOLDEN DIGESTS. These are the program's own output, on purpose: they pin every bit of every preset's run
// (state and trajectory.csv). A change here means the numbers changed: any change to floating-point
// evaluation order (a refactored hot loop, a different libm call, FMA) changes them, as does a change to the
// CSV's columns or formatting. If the change is intended, re-mint them:
//
//     CONTAINMENT_REMINT=1 cargo test --no-default-features --test golden -- --nocapture
//
// prints the whole `const GOLDEN` below with the new values (the test passes without asserting while
// CONTAINMENT_REMINT is set); paste it over this one and say in the commit message why the numbers moved.
// The web E2E (scripts/e2e-web.sh) does not read this table: it compares wasm against native at test time.
const GOLDEN: &[Golden] = &[
    // New with the network issue: delayed ring links and the one-way ring.
    Golden {
        name: "paper-delay",
        secs: None,
        steps: 60000,
        state_digest: "d3c292329248fa41",
        csv_fnv1a: "38464ea4597c0595",
        csv_bytes: 18049835,
    },
    Golden {
        name: "paper-directed",
        secs: None,
        steps: 60000,
        state_digest: "15041c83f213cdd6",
        csv_fnv1a: "52a18b9a4969d137",
        csv_bytes: 17535522,
    },
    // Run alone, the comparison preset is the paper scenario itself (its variants are for `compare`).
    Golden {
        name: "paper-vs-baselines",
        secs: None,
        steps: 60000,
        state_digest: "5d41dadf42de2ea2",
        csv_fnv1a: "dc370c55358ad241",
        csv_bytes: 18435823,
    },
    Golden {
        name: "paper",
        secs: None,
        steps: 60000,
        state_digest: "5d41dadf42de2ea2",
        csv_fnv1a: "dc370c55358ad241",
        csv_bytes: 18435823,
    },
    Golden {
        name: "paper-prestero",
        secs: None,
        steps: 60000,
        state_digest: "fa8109fe0516b404",
        csv_fnv1a: "974e9d789f432fad",
        csv_bytes: 18316373,
    },
    Golden {
        name: "paper-cross-current",
        secs: None,
        steps: 60000,
        state_digest: "c00d4e5b6e8c7d1e",
        csv_fnv1a: "3ce6063d27ce7e87",
        csv_bytes: 18399892,
    },
    Golden {
        name: "paper-saturated",
        secs: None,
        steps: 60000,
        state_digest: "2d0a075ea0796fa7",
        csv_fnv1a: "5f9b66d56dd4f549",
        csv_bytes: 19097894,
    },
    Golden {
        name: "paper-double",
        secs: None,
        steps: 60000,
        state_digest: "0ef1c0bebb1c45eb",
        csv_fnv1a: "efaaf376c541aee9",
        csv_bytes: 10655731,
    },
    Golden {
        name: "arms",
        secs: None,
        steps: 150000,
        state_digest: "12ed9c796e461e35",
        csv_fnv1a: "d19dd553c7300067",
        csv_bytes: 4452633,
    },
    Golden {
        name: "demo-2d",
        secs: None,
        steps: 30000,
        state_digest: "bb028b5f21ab06f1",
        csv_fnv1a: "287f238e8cdcd00f",
        csv_bytes: 3513380,
    },
    Golden {
        name: "swarm-auv-20",
        secs: Some(5.0),
        steps: 5000,
        state_digest: "609a639e41012c41",
        csv_fnv1a: "77db2b50efa91197",
        csv_bytes: 5525005,
    },
];

fn remint() -> bool {
    std::env::var_os("CONTAINMENT_REMINT").is_some_and(|v| !v.is_empty() && v != "0")
}

fn run(name: &str, secs: Option<f64>) -> RunDigest {
    let s = digest::named_scenario(name).unwrap_or_else(|| panic!("no scenario {name}"));
    digest::run_digest(&s, secs).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Every preset's run (and a small AUV swarm's) reproduces its golden step count and digests bit for bit.
#[test]
fn every_preset_reproduces_its_golden_digests() {
    // Each preset in the registry has a golden entry, so a new preset cannot go unguarded.
    for p in presets::PRESETS {
        assert!(
            GOLDEN.iter().any(|g| g.name == p.name),
            "preset {} has no golden digest: add it to GOLDEN (re-mint, see the comment there)",
            p.name
        );
    }
    let mut table = String::from("const GOLDEN: &[Golden] = &[\n");
    let mut mismatches = Vec::new();
    for g in GOLDEN {
        let d = run(g.name, g.secs);
        assert_eq!(d.error, None, "{}: the run stopped early", g.name);
        table += &format!(
            "    Golden {{\n        name: {:?},\n        secs: {:?},\n        steps: {},\n        state_digest: {:?},\n        \
             csv_fnv1a: {:?},\n        csv_bytes: {},\n    }},\n",
            g.name, g.secs, d.steps, d.state_digest, d.csv_fnv1a, d.csv_bytes
        );
        let got = (
            d.steps,
            d.state_digest.as_str(),
            d.csv_fnv1a.as_str(),
            d.csv_bytes,
        );
        let want = (g.steps, g.state_digest, g.csv_fnv1a, g.csv_bytes);
        if got != want {
            mismatches.push(format!(
                "{}: (steps, state, csv, csv bytes) = {got:?}, golden {want:?}",
                g.name
            ));
        }
    }
    table += "];\n";
    if remint() {
        println!(
            "CONTAINMENT_REMINT: paste this over `const GOLDEN` in tests/golden.rs:\n\n{table}"
        );
        return;
    }
    assert!(
        mismatches.is_empty(),
        "the runs no longer reproduce their golden digests:\n  {}\nIf the numerical change is intended, re-mint \
         (see the comment on GOLDEN): CONTAINMENT_REMINT=1 cargo test --no-default-features --test golden -- --nocapture",
        mismatches.join("\n  ")
    );
}

fn csv_bytes(name: &str, secs: f64) -> Vec<u8> {
    let mut s = presets::get(name).unwrap_or_else(|| panic!("no preset {name}"));
    s.integration.t_end_secs = secs;
    let mut run = Run::new(&s, containment::sim::run::DEFAULT_HISTORY_BYTES).expect("valid preset");
    run.run_to(secs, |_| {})
        .expect("the preset does not diverge");
    let mut bytes = Vec::new();
    export::write_csv(&run, &mut bytes).expect("CSV into memory");
    bytes
}

/// Two runs of one scenario in one process write identical CSV bytes, and the CSV digest is FNV-1a of exactly them.
#[test]
fn two_runs_in_one_process_write_identical_csv() {
    let (a, b) = (csv_bytes("paper", 3.0), csv_bytes("paper", 3.0));
    assert!(a.len() > 1000, "the CSV has rows ({} bytes)", a.len());
    assert!(
        a == b,
        "two runs of paper wrote different trajectory.csv bytes"
    );
    let d = run("paper", Some(3.0));
    assert_eq!(d.csv_bytes, a.len() as u64);
    assert_eq!(d.csv_fnv1a, digest::hex(digest::fnv1a(&a)));
    // The app's download goes through csv_string: the same bytes.
    let mut s = presets::paper();
    s.integration.t_end_secs = 3.0;
    let mut r = Run::new(&s, containment::sim::run::DEFAULT_HISTORY_BYTES).expect("valid preset");
    r.run_to(3.0, |_| {}).expect("runs");
    assert!(export::csv_string(&r).as_bytes() == a.as_slice());
}

/// A different seed (the random heave term) changes both digests: they see the numbers, not just the shape.
#[test]
fn digests_change_when_the_numbers_do() {
    let mut s = presets::paper();
    let a = digest::run_digest(&s, Some(1.0)).expect("runs");
    s.seed += 1;
    let b = digest::run_digest(&s, Some(1.0)).expect("runs");
    assert_eq!(a.steps, b.steps);
    assert_ne!(a.state_digest, b.state_digest);
    assert_ne!(a.csv_fnv1a, b.csv_fnv1a);
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("containment-golden-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The CLI binary's trajectory.csv is byte-identical to the in-process CSV, and its summary.json carries the
/// same state and CSV digests as `run_digest` (the CSV one being FNV-1a of the file it wrote).
#[test]
fn cli_writes_the_same_bytes_and_digests() {
    for (name, secs) in [("paper", 2.0), ("arms", 1.0)] {
        let out = tmp(name);
        let st = Command::new(env!("CARGO_BIN_EXE_containment"))
            .args(["run", name, "--out"])
            .arg(&out)
            .args(["--t-end", &secs.to_string()])
            .output()
            .expect("the CLI starts");
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        let file = std::fs::read(out.join("trajectory.csv")).expect("trajectory.csv written");
        assert!(
            file == csv_bytes(name, secs),
            "{name}: the CLI's trajectory.csv differs from the in-process CSV"
        );
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json"))
                .expect("summary.json is JSON");
        let d = run(name, Some(secs));
        assert_eq!(summary["steps"], d.steps);
        assert_eq!(summary["state_digest"], d.state_digest.as_str(), "{name}");
        assert_eq!(
            summary["trajectory_csv_fnv1a"],
            d.csv_fnv1a.as_str(),
            "{name}"
        );
        assert_eq!(d.csv_fnv1a, digest::hex(digest::fnv1a(&file)), "{name}");
        let _ = std::fs::remove_dir_all(&out);
    }
}
