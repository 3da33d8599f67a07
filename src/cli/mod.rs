//! The headless command line: `run`, `figures`, `check`, `presets`, `export`. Writes
//! trajectory.csv, summary.json and the paper's figures (SVG, PDF, PNG); `figures` re-draws them
//! from a run directory. Exit codes: 0 ok, 2 invalid input, 3 diverged.

mod aside;
pub mod compare;
pub mod figures;
pub mod sweep;

use crate::export;
use crate::sim::metrics::Sample;
use crate::sim::{Run, Scenario, check, presets};
use anyhow::Context as _;
use clap::{Parser, Subcommand};
use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};

/// Exit code for invalid input.
pub const EXIT_INVALID: i32 = 2;
/// Exit code for a run that diverged or hit a model singularity.
pub const EXIT_DIVERGED: i32 = 3;

/// Command-line arguments.
#[derive(Parser, Debug)]
#[command(
    name = "containment",
    version,
    about = "Robust containment control of uncertain Euler–Lagrange networks (Klotz, Cheng & Dixon 2016). Without a subcommand, opens the interactive app."
)]
pub struct Cli {
    /// What to do (default: open the app).
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Open the app on a whole-experiment link (as made by the app's "Copy link" or
    /// `containment link`): the page address, or just its `#e=…` part.
    #[arg(long, value_name = "LINK")]
    pub open: Option<String>,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a scenario and write trajectory.csv, summary.json and figs. 2–5 into --out.
    Run {
        /// A preset name (see `containment presets`) or a scenario file (.toml or .json).
        scenario: String,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Override integration.t_end_secs [s].
        #[arg(long)]
        t_end: Option<f64>,
        /// Override integration.dt_secs [s].
        #[arg(long)]
        dt: Option<f64>,
        /// Override the disturbance seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Change a field: PATH=VALUE over the scenario's field names, e.g.
        /// `controller.gains.alpha1=0.7`, `followers[2].gains.k_s=[100,100,100,1,5,70]`,
        /// `controller={kind="pd", gains={k_p=150, k_d=150}}` (repeatable, applied in order).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// How the figures are written.
        #[command(flatten)]
        figures: FigureArgs,
    },
    /// Run variants of a scenario side by side (same seed, initial states, leaders and disturbance)
    /// and write comparison.csv/.json, each variant's trajectory.csv and overlay SVGs into --out.
    Compare {
        /// A preset name or a scenario file; its [[variants]] are used when no --variant is given.
        scenario: String,
        /// A variant: 'NAME: PATH=VALUE, PATH=VALUE' (repeatable; 'NAME:' alone is the scenario itself).
        #[arg(long = "variant", value_name = "NAME: PATH=VALUE, ...")]
        variant: Vec<String>,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Override integration.t_end_secs [s] for every variant.
        #[arg(long)]
        t_end: Option<f64>,
        /// Change a field of the base scenario before the variants apply theirs (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Re-draw figs. 2–5 from the trajectory.csv and summary.json of an earlier `run --out DIR`
    /// (no simulation), into DIR.
    Figures {
        /// The --out directory of an earlier `containment run`.
        dir: PathBuf,
        /// How the figures are written.
        #[command(flatten)]
        figures: FigureArgs,
    },
    /// Validate a scenario and print L_B's eigenvalues, Lemma 1's weights and the gain conditions.
    Check {
        /// A preset name or a scenario file.
        scenario: String,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Change a field first: PATH=VALUE (repeatable, as for `run`).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Run a parameter sweep (a sweep file: base scenario, axes over its fields; see
    /// assets/sweeps/) in parallel, streaming results.csv into --out (resumable) and drawing a
    /// heatmap per metric for each pair of grid axes. `containment sweep merge DIR... --out DIR`
    /// joins the outputs of `--shard K/N` runs.
    Sweep {
        /// The sweep file, or `merge` followed by shard output directories.
        #[arg(required = true, value_name = "SWEEP.toml | merge DIR...")]
        args: Vec<String>,
        /// Output directory (created if missing; rerunning into it resumes).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: one per core); each run is single-threaded.
        #[arg(long)]
        threads: Option<usize>,
        /// Run only shard K of N (runs whose index is K−1 modulo N), e.g. 2/4.
        #[arg(long, value_parser = sweep::parse_shard)]
        shard: Option<sweep::Shard>,
        /// Run a sweep of more than a million runs.
        #[arg(long)]
        yes: bool,
    },
    /// Print a whole-experiment link for a scenario: the web app (or `containment --open`,
    /// `run`, `check`, `compare`) opens it on the same scenario and runs it to --time-secs.
    Link {
        /// A preset name, a swarm (`swarm:N[:model[:graph[:L[:seed]]]]`), a scenario file or a link.
        scenario: String,
        /// Change a field: PATH=VALUE (repeatable, as for `run`); carried in the link as written.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// The simulated time the link opens at [s] (default 0).
        #[arg(long, default_value = "0")]
        time_secs: f64,
        /// The page the link points at, e.g. https://example.org/containment/ (default: none,
        /// the page-relative form `#e=…`).
        #[arg(long, default_value = "")]
        base_url: String,
    },
    /// List the built-in presets.
    Presets,
    /// Print a preset's scenario file (TOML) to stdout.
    Export {
        /// Preset name.
        preset: String,
        /// Print JSON instead of TOML.
        #[arg(long)]
        json: bool,
    },
}

/// Options shared by `run` and `figures` that shape the figure files.
#[derive(clap::Args, Debug, Clone)]
pub struct FigureArgs {
    /// Figure formats, comma-separated: svg, pdf (fonts embedded), png.
    #[arg(long = "figures", value_name = "FORMATS", default_value = "svg", value_parser = figures::parse_formats)]
    pub formats: figures::Formats,
    /// Resolution of PNG figures [pixels per inch], 10 to 2400.
    #[arg(long, default_value = "300", value_parser = figures::parse_dpi, allow_hyphen_values = true)]
    pub dpi: f64,
    /// Figure size: WIDTH or WIDTHxHEIGHT with units in, mm, cm, pt or px, e.g. 3.5in (one
    /// column) or 180mmx120mm (default: 800px wide, height ¾ of the width; Fig. 4 grows with its panels).
    #[arg(long, value_parser = figures::parse_figure_size, allow_hyphen_values = true)]
    pub figure_size: Option<figures::FigureSize>,
}

impl FigureArgs {
    /// The options for [`figures::write_all`].
    pub fn options(&self) -> figures::FigureOptions {
        figures::FigureOptions {
            formats: self.formats,
            dpi: self.dpi,
            size: self.figure_size.unwrap_or_default(),
        }
    }
}

/// An error that maps to an exit code.
#[derive(Debug)]
pub struct CliError {
    /// Process exit code.
    pub code: i32,
    /// Message for stderr.
    pub error: anyhow::Error,
}

fn invalid(e: impl Into<anyhow::Error>) -> CliError {
    CliError {
        code: EXIT_INVALID,
        error: e.into(),
    }
}

/// Load a preset by name, a scenario file by path, or the scenario of a whole-experiment link.
pub fn load_scenario(arg: &str) -> anyhow::Result<Scenario> {
    if let Some(s) = presets::get(arg) {
        return Ok(s);
    }
    let path = Path::new(arg);
    if !path.exists() && crate::link::looks_like_link(arg) {
        return Ok(crate::link::Experiment::parse(arg)?.scenario()?);
    }
    if !path.exists() {
        anyhow::bail!(
            "\"{arg}\" is neither a preset ({}), an existing file nor a link (…#e=…)",
            presets::names().join(", ")
        );
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    Scenario::parse(&text).map_err(|e| {
        anyhow::anyhow!(
            "parsing {}: {e}\n(fix: correct the field or the line and column named above; `containment export demo-2d` prints a valid scenario to start from)",
            path.display()
        )
    })
}

/// What to do about a run that stopped early.
fn run_error_fix(e: &crate::sim::SimError) -> &'static str {
    match e {
        crate::sim::SimError::Diverged { .. } => {
            "fix: lower integration.dt_secs (e.g. 0.001 or less) or the gains k_s and chi"
        }
        crate::sim::SimError::Model { .. } => {
            "fix: keep the AUVs' pitch below 85°: start further from it, lower integration.dt_secs, or give the leaders a pitch well below 85°"
        }
    }
}

/// Write `text` to stdout. A closed pipe (`containment check big.toml | head`) is not an error:
/// the reader has what it wanted (`println!` would panic there).
fn emit(text: &str) -> Result<(), CliError> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError {
            code: 1,
            error: anyhow::Error::new(e).context("writing to stdout"),
        }),
        _ => Ok(()),
    }
}

/// Run the CLI; `Ok(())` is exit 0.
pub fn main_with(cmd: Command) -> Result<(), CliError> {
    match cmd {
        Command::Sweep {
            args,
            out,
            threads,
            shard,
            yes,
        } => match args.split_first() {
            Some((first, dirs)) if first == "merge" => {
                let dirs: Vec<PathBuf> = dirs.iter().map(PathBuf::from).collect();
                sweep::merge(&dirs, &out)
            }
            Some((file, [])) => sweep::run_sweep(Path::new(file), &out, threads, shard, yes),
            _ => Err(invalid(anyhow::anyhow!(
                "give one sweep file (containment sweep SWEEP.toml --out DIR), or merge and shard directories"
            ))),
        },
        Command::Link {
            scenario,
            set,
            time_secs,
            base_url,
        } => {
            let exp = link_for(&scenario, set, time_secs)?;
            emit(&format!("{}\n", exp.to_link(&base_url)))
        }
        Command::Presets => {
            let list: String = presets::PRESETS
                .iter()
                .map(|p| format!("{:<14} {}\n", p.name, p.summary))
                .collect();
            emit(&list)
        }
        Command::Export { preset, json } => {
            let s = presets::get(&preset).ok_or_else(|| {
                invalid(anyhow::anyhow!(
                    "no preset \"{preset}\"; presets: {}",
                    presets::names().join(", ")
                ))
            })?;
            emit(&if json { s.to_json() } else { s.to_toml() })
        }
        Command::Check {
            scenario,
            json,
            set,
        } => {
            let s = with_overrides(load_scenario(&scenario).map_err(invalid)?, &set)?;
            let report = check::check(&s);
            if json {
                emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(&report).map_err(invalid)?
                ))?;
            } else {
                emit(&check_text(&report))?;
            }
            if report.valid {
                Ok(())
            } else {
                let list: Vec<String> = report.errors.iter().map(|e| format!("  {e}")).collect();
                Err(invalid(anyhow::anyhow!(
                    "the scenario is invalid ({} error(s)):\n{}",
                    report.errors.len(),
                    list.join("\n")
                )))
            }
        }
        Command::Run {
            scenario,
            out,
            t_end,
            dt,
            seed,
            set,
            figures,
        } => {
            let mut s = with_overrides(load_scenario(&scenario).map_err(invalid)?, &set)?;
            if let Some(t) = t_end {
                s.integration.t_end_secs = t;
            }
            if let Some(d) = dt {
                s.integration.dt_secs = d;
            }
            if let Some(seed) = seed {
                s.seed = seed;
            }
            let opts = figures.options();
            // Refused before simulating: a PNG that would not fit in memory.
            opts.check_png_budget(None).map_err(invalid)?;
            run(&s, &out, &opts)
        }
        Command::Figures { dir, figures } => {
            let opts = figures.options();
            opts.check_png_budget(None).map_err(invalid)?;
            let data = figures::FigureData::read_run_dir(&dir).map_err(invalid)?;
            figures::write_all(&data, &dir, &opts).map_err(|e| CliError { code: 1, error: e })?;
            eprintln!("wrote the figures of {}", dir.display());
            Ok(())
        }
        Command::Compare {
            scenario,
            variant,
            out,
            t_end,
            set,
        } => {
            let mut s = with_overrides(load_scenario(&scenario).map_err(invalid)?, &set)?;
            if let Some(t) = t_end {
                s.integration.t_end_secs = t;
            }
            let specs = if variant.is_empty() {
                s.variants.clone()
            } else {
                variant
                    .iter()
                    .map(|v| crate::sim::scenario::VariantSpec::parse(v))
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(invalid)?
            };
            compare::run(&s, &specs, &out)
        }
    }
}

/// `s` with the `--set PATH=VALUE` edits applied (exit 2 naming the path on a bad one).
/// The experiment of `containment link`: the scenario's base (a preset or swarm by name, a file
/// or link as its scenario) with the edits as written; refused unless it builds a valid scenario
/// and the time is within its horizon.
fn link_for(
    scenario: &str,
    set: Vec<String>,
    time_secs: f64,
) -> Result<crate::link::Experiment, CliError> {
    use crate::link::{Base, Experiment, VERSION};
    let mut set = set;
    let base = if presets::get(scenario).is_some() {
        Base::Preset(scenario.to_owned())
    } else if scenario.starts_with("swarm:") {
        let spec = presets::SwarmSpec::parse_short(scenario)
            .map_err(|e| invalid(anyhow::anyhow!("{scenario}: {e}")))?;
        Base::Swarm(spec)
    } else if !Path::new(scenario).exists() && crate::link::looks_like_link(scenario) {
        // A link with more edits: its base, its edits, then these.
        let from = Experiment::parse(scenario).map_err(invalid)?;
        set.splice(0..0, from.set);
        from.base
    } else {
        Base::Scenario(Box::new(load_scenario(scenario).map_err(invalid)?))
    };
    let built = with_overrides(base.build().map_err(invalid)?, &set)?;
    let report = crate::sim::validate::validate(&built);
    if !report.is_valid() {
        return Err(invalid(anyhow::anyhow!(
            "the scenario is invalid, so no link was made:\n{report}"
        )));
    }
    let horizon = built.integration.t_end_secs;
    if !(time_secs.is_finite() && (0.0..=horizon).contains(&time_secs)) {
        return Err(invalid(anyhow::anyhow!(
            "--time-secs {time_secs}: the link's time must be between 0 and the horizon {horizon} s (fix: give a time in that range, or raise integration.t_end_secs with --set)"
        )));
    }
    Ok(Experiment {
        v: VERSION,
        base,
        set,
        t: time_secs,
        view: None,
    })
}

fn with_overrides(s: Scenario, set: &[String]) -> Result<Scenario, CliError> {
    let edits = set
        .iter()
        .map(|e| crate::sim::overrides::Override::parse(e))
        .collect::<Result<Vec<_>, _>>()
        .map_err(invalid)?;
    crate::sim::overrides::apply(&s, &edits).map_err(invalid)
}

/// The text report of `check`.
fn check_text(r: &check::CheckReport) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(out, "valid: {}", r.valid);
    for e in &r.errors {
        let _ = writeln!(out, "error: {e}");
    }
    for w in &r.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
    if !r.valid {
        return out;
    }
    if r.directed {
        let ev: Vec<String> = r
            .lb_eigenvalues_complex
            .iter()
            .map(|[re, im]| match *im {
                0.0 => format!("{re:.4}"),
                im if im < 0.0 => format!("{re:.4}-{:.4}i", -im),
                im => format!("{re:.4}+{im:.4}i"),
            })
            .collect();
        let _ = writeln!(
            out,
            "eigenvalues of L_B (directed graph): [{}]",
            ev.join(", ")
        );
        if let Some(min) = r.lb_min_real_part {
            let _ = writeln!(out, "smallest real part: {min:.4}");
        }
    } else {
        let ev: Vec<String> = r.lb_eigenvalues.iter().map(|v| format!("{v:.4}")).collect();
        let _ = writeln!(out, "eigenvalues of L_B: [{}]", ev.join(", "));
    }
    let _ = writeln!(out, "Theorem 1: {}", r.theorem_scope);
    let _ = writeln!(
        out,
        "Lemma 1 weights W = -L_B^-1 L_L (rows: followers, columns: leaders):"
    );
    for (i, row) in r.equilibrium_weights.iter().enumerate().take(50) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
        let name = r.gain_conditions.get(i).map_or("", |g| g.follower.as_str());
        let _ = writeln!(out, "  {name:<6} [{}]", cells.join(", "));
    }
    let _ = writeln!(
        out,
        "Control laws and their conditions (shown, never enforced):"
    );
    let mut explained = Vec::new();
    for g in r.gain_conditions.iter().take(50) {
        let law = g.guarantee.law;
        if !explained.contains(&law) {
            explained.push(law);
            let _ = writeln!(out, "  {law}: {}", g.guarantee.summary);
        }
        let cells: Vec<String> = g
            .guarantee
            .conditions
            .iter()
            .map(|c| {
                let h = match c.holds {
                    Some(true) => "holds",
                    Some(false) => "FAILS",
                    None => "not decidable",
                };
                format!("{} {h} ({})", c.name, c.detail)
            })
            .collect();
        let _ = writeln!(out, "  {:<6} [{law}] {}", g.follower, cells.join("; "));
    }
    for a in &r.assumptions {
        let h = match a.holds {
            Some(true) => "holds",
            Some(false) => "FAILS",
            None => "unknown",
        };
        let _ = writeln!(out, "{}: {h} — {}", a.name, a.detail);
    }
    for a in &r.assumed {
        let _ = writeln!(out, "assumed: {a}");
    }
    out
}

/// One line per follower with an actuator: time saturated and peak applied effort (empty without actuators).
fn actuation_text(run: &Run) -> String {
    let tally = run.actuation();
    let mut out = String::new();
    for (i, act) in run.sim().actuators().iter().enumerate() {
        let (Some(_), Some(frac)) = (act, tally.saturated_fraction(i)) else {
            continue;
        };
        let name = run
            .sim()
            .scenario()
            .followers
            .get(i)
            .map_or("?", |f| f.name.as_str());
        let _ = writeln!(
            out,
            "{name}: saturated {:.1} % of the time; peak applied ‖force‖ {:.1} N, ‖moment‖ {:.2} N·m (commanded {:.1} N, {:.2} N·m)",
            100.0 * frac,
            tally.max_applied_force.get(i).copied().unwrap_or(0.0),
            tally.max_applied_moment.get(i).copied().unwrap_or(0.0),
            run.max_effort().0.get(i).copied().unwrap_or(0.0),
            run.max_effort().1.get(i).copied().unwrap_or(0.0),
        );
    }
    if !out.is_empty() {
        let _ = match run.containment_time() {
            Some(t) => writeln!(out, "containment time: {t:.2} s"),
            None => writeln!(out, "containment time: never (within this run)"),
        };
    }
    out
}

/// The files `containment run` writes in its output directory with these figure options.
fn output_names(opts: &figures::FigureOptions) -> Vec<String> {
    let f = &opts.formats;
    let exts = [("svg", f.svg), ("pdf", f.pdf), ("png", f.png)];
    let figures = crate::figures::FIGURE_STEMS.iter().flat_map(|stem| {
        exts.iter()
            .filter(|(_, on)| *on)
            .map(move |(ext, _)| format!("{stem}.{ext}"))
    });
    ["trajectory.csv".to_string(), "summary.json".to_string()]
        .into_iter()
        .chain(figures)
        .collect()
}

fn run(s: &Scenario, out: &Path, opts: &figures::FigureOptions) -> Result<(), CliError> {
    let mut run = Run::new(s, crate::sim::run::DEFAULT_HISTORY_BYTES)
        .map_err(|r| invalid(anyhow::anyhow!("invalid scenario:\n{r}")))?;
    for w in run.sim().warnings() {
        eprintln!("warning: {w}");
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(invalid)?;
    let _old = aside::MovedAside::start(out, output_names(opts));
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {msg} [{elapsed}<{eta}]")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let t_end = s.integration.t_end_secs;
    let csv_path = out.join("trajectory.csv");
    let failed = |e: anyhow::Error| CliError { code: 1, error: e };
    let rows = std::fs::File::create(&csv_path)
        .map_err(anyhow::Error::from)
        .and_then(|f| {
            let out = crate::digest::Hashing::new(std::io::BufWriter::new(f));
            Ok(export::CsvRows::new(&run, out)?)
        })
        .with_context(|| format!("creating {}", csv_path.display()))
        .map_err(failed)?;
    let start = std::time::Instant::now();
    // The samples are finished, checked and recorded on a second thread
    // (`Run::run_to_pipelined`), which also writes their rows of trajectory.csv and keeps what
    // the figures draw of them; the figures are drawn after the run, on both threads. The file's
    // bytes are those of `write_csv` after the run (which rewrites it if the history had to be
    // thinned to fit its budget).
    let mut rows = Ok(rows);
    let mut collected = figures::Collector::new(&run, crate::sim::run::DEFAULT_HISTORY_BYTES);
    let mut write_row = |s: &Sample| {
        if let Ok(r) = &mut rows {
            match r.row(s) {
                Ok(()) => collected.push(s),
                Err(e) => rows = Err(e),
            }
        }
    };
    run.recorder().samples().iter().for_each(&mut write_row);
    let result = run.run_to_pipelined(
        t_end,
        |t| {
            if let Some(b) = &bar {
                b.set_position((1000.0 * t / t_end) as u64);
                b.set_message(format!("t = {t:.1} s"));
            }
        },
        write_row,
    );
    let wall = start.elapsed().as_secs_f64();
    let collected = rows.is_ok().then(|| collected.into_samples()).flatten();
    let figures = figures::write_run_from(&run, collected, out, opts);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let error = result.as_ref().err().map(ToString::to_string);
    let write = || -> anyhow::Result<()> {
        let written = |e| anyhow::Error::from(e).context(format!("writing {}", csv_path.display()));
        let rows = rows.map_err(written)?;
        let csv_hash = if rows.is_history_of(&run) {
            rows.finish().map_err(written)?.hash.hash()
        } else {
            drop(rows);
            let f = std::fs::File::create(&csv_path)
                .with_context(|| format!("creating {}", csv_path.display()))?;
            export::write_csv_hashed(&run, std::io::BufWriter::new(f)).map_err(written)?
        };
        let summary = export::summary_with_csv(&run, wall, error.clone(), Some(csv_hash));
        let json_path = out.join("summary.json");
        std::fs::write(&json_path, serde_json::to_string_pretty(&summary)?)
            .with_context(|| format!("writing {}", json_path.display()))?;
        figures
    };
    write().map_err(|e| CliError { code: 1, error: e })?;
    eprint!("{}", actuation_text(&run));
    match result {
        Ok(()) => {
            eprintln!(
                "wrote {} ({:.3} s wall, {:.0}× real time)",
                out.display(),
                wall,
                run.sim().time_secs() / wall.max(1e-9)
            );
            Ok(())
        }
        Err(e) => Err(CliError {
            code: EXIT_DIVERGED,
            error: anyhow::anyhow!(
                "{e}\n{}\n(the files in {} cover the run up to the failure; summary.json has \"completed\": false)",
                run_error_fix(&e),
                out.display()
            ),
        }),
    }
}
