//! Print the bit-level digests of runs as JSON, one object per scenario, for comparing builds
//! (scripts/e2e-web.sh compares them with the web build's `containment_run_digest`).
//!
//!   cargo run --release --no-default-features --example digest -- [--steps N] NAME[@SECS]...
//!
//! NAME is a preset or `swarm-auv-N` / `swarm-di-N`; `@SECS` replaces its horizon (as `--t-end`);
//! `--steps N` runs every NAME to exactly N steps instead; NAME may also be a whole-experiment link
//! (`#e=…`). `--link PRESET SECS [PATH=VALUE...]` prints a link to PRESET with the edits, opening
//! at SECS (what the web E2E test opens in the browser). `--figures NAME SECS DIR` writes Figs. 2–5 of
//! NAME run to SECS as `containment run NAME --t-end SECS` draws them (DIR/fig2_top.svg …), for the web
//! E2E test to compare with the browser's. Exit 2 on a bad argument.

use containment::digest;

fn main() -> std::process::ExitCode {
    match run(std::env::args().skip(1).collect()) {
        Ok(json) => {
            println!("{json}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("digest: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

fn run(args: Vec<String>) -> Result<String, String> {
    match args.split_first().map(|(a, r)| (a.as_str(), r)) {
        Some(("--link", rest)) => return make_link(rest),
        Some(("--figures", rest)) => return write_figures(rest),
        _ => {}
    }
    let mut steps: Option<u64> = None;
    let mut specs = Vec::new();
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        if a == "--steps" {
            let n = it.next().ok_or("--steps needs a number")?;
            steps = Some(n.parse().map_err(|e| format!("--steps {n}: {e}"))?);
        } else {
            specs.push(a);
        }
    }
    if specs.is_empty() {
        return Err("usage: digest [--steps N] NAME[@SECS]...".into());
    }
    let mut out = Vec::new();
    for spec in specs {
        let (name, secs) = match spec.split_once('@') {
            Some((name, secs)) => {
                let secs: f64 = secs.parse().map_err(|e| format!("{spec}: {e}"))?;
                (name, Some(secs))
            }
            None => (spec.as_str(), None),
        };
        let scenario =
            digest::named_scenario(name).ok_or_else(|| format!("no scenario {name:?}"))?;
        let d = match steps {
            Some(n) => digest::run_digest_steps(&scenario, n),
            None => digest::run_digest(&scenario, secs),
        }
        .map_err(|e| format!("{spec}: {e}"))?;
        out.push(serde_json::json!({ "spec": spec, "digest": d }));
    }
    serde_json::to_string_pretty(&out).map_err(|e| e.to_string())
}

/// `--link PRESET SECS [PATH=VALUE...]`: the link, checked to open on a valid scenario.
fn make_link(args: &[String]) -> Result<String, String> {
    use containment::link::{Base, Experiment, VERSION};
    let [preset, secs, set @ ..] = args else {
        return Err("usage: digest --link PRESET SECS [PATH=VALUE...]".into());
    };
    let t: f64 = secs
        .parse()
        .map_err(|e| format!("--link {preset} {secs}: {e}"))?;
    let exp = Experiment {
        v: VERSION,
        base: Base::Preset(preset.clone()),
        set: set.to_vec(),
        t,
        view: None,
    };
    let s = exp.scenario().map_err(|e| e.to_string())?;
    let report = containment::sim::validate::validate(&s);
    if !report.is_valid() {
        return Err(format!("the link's scenario is invalid:\n{report}"));
    }
    Ok(exp.to_link(""))
}

/// `--figures NAME SECS DIR`: the four SVGs of NAME run to SECS, written into DIR; prints their paths.
fn write_figures(args: &[String]) -> Result<String, String> {
    let [name, secs, dir] = args else {
        return Err("usage: digest --figures NAME SECS DIR".into());
    };
    let t: f64 = secs
        .parse()
        .map_err(|e| format!("--figures {name} {secs}: {e}"))?;
    let scenario = digest::named_scenario(name).ok_or_else(|| format!("no scenario {name:?}"))?;
    let (run, _diverged) = digest::run_like_cli(&scenario, Some(t))?;
    let dir = std::path::Path::new(dir);
    std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let mut written = Vec::new();
    for (stem, svg) in containment::figures::render_run(&run) {
        let svg = svg.map_err(|e| format!("{stem}: {e:#}"))?;
        let path = dir.join(format!("{stem}.svg"));
        std::fs::write(&path, svg).map_err(|e| format!("writing {}: {e}", path.display()))?;
        written.push(path.display().to_string());
    }
    serde_json::to_string_pretty(&written).map_err(|e| e.to_string())
}
