//! Validation of a [`Scenario`]: every error names the field and the fix, and all errors are
//! reported at once. Validation also compiles the scenario into the pieces a simulation runs on
//! ([`Compiled`]), so there is one place that interprets the file. A follower's model and current
//! are checked in [`vehicle`].

use super::graph::{Arc, Topology};
use super::laws::Law;
use super::leaders::LeaderTrajectory;
use super::models::{MAX_DIM, Model};
use super::scenario::{ModelSpec, MotionSpec, Scenario};
pub use network::compile_edge_list;
use std::collections::HashMap;
use std::fmt;
use vehicle::{check_current, compile_model};

pub mod network;
mod vehicle;

/// One finding about a scenario.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Issue {
    /// Path of the offending field, e.g. `followers[2].gains.alpha1` or `edges[4].weight`.
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub fix: String,
}

impl Issue {
    fn new(field: impl Into<String>, message: impl Into<String>, fix: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
            fix: fix.into(),
        }
    }
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {} (fix: {})", self.field, self.message, self.fix)
    }
}

/// All errors and warnings of a scenario.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Report {
    /// Problems that prevent a run.
    pub errors: Vec<Issue>,
    /// Problems that allow a run but deserve attention.
    pub warnings: Vec<Issue>,
}

impl Report {
    /// Whether there are no errors.
    pub fn is_valid(&self) -> bool {
        self.errors.is_empty()
    }

    /// Add an error at `field`.
    pub fn error(
        &mut self,
        field: impl Into<String>,
        message: impl Into<String>,
        fix: impl Into<String>,
    ) {
        self.errors.push(Issue::new(field, message, fix));
    }

    /// Add a warning at `field`.
    pub fn warn(
        &mut self,
        field: impl Into<String>,
        message: impl Into<String>,
        fix: impl Into<String>,
    ) {
        self.warnings.push(Issue::new(field, message, fix));
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for e in &self.errors {
            writeln!(f, "error: {e}")?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Report {}

/// A valid scenario compiled into the data the simulation steps.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// Configuration dimension m.
    pub dim: usize,
    /// One plant per follower.
    pub models: Vec<Model>,
    /// One closed-form trajectory per leader.
    pub leaders: Vec<LeaderTrajectory>,
    /// The graph.
    pub topology: Topology,
    /// One compiled control law per follower.
    pub laws: Vec<Law>,
    /// The ocean current each follower feels (`None`: still water).
    pub currents: Vec<Option<super::current::CurrentSpec>>,
    /// Each follower's actuator (`None`: τ = τ_cmd).
    pub actuators: Vec<Option<super::actuator::Actuator>>,
    /// Followers' q(0), F·m.
    pub q0: Vec<f64>,
    /// Followers' q̇(0), F·m.
    pub qd0: Vec<f64>,
    /// Lemma 1's weights W = −L_B⁻¹ L_L (F×L), finite.
    pub equilibrium_weights: nalgebra::DMatrix<f64>,
    /// Each scenario edge's channel (`[network]` with the edge's own settings).
    pub channels: Vec<super::network::NetworkSpec>,
    /// Each edge's down intervals.
    pub schedule: super::network::schedule::Schedule,
    /// Warnings found while compiling.
    pub warnings: Vec<Issue>,
}

/// Largest magnitude accepted for a number of the scenario (positions, velocities, gains, weights,
/// masses, amplitudes, frequencies). Nothing physical in this simulator comes near it, and with
/// every input below it the controller's products (gains × errors × degrees) and L_B stay far from
/// f64 overflow, so an overflow can only come from a run that genuinely diverges.
pub const MAX_MAGNITUDE: f64 = 1e12;
/// Smallest positive value accepted for a gain, edge weight or mass: below it λ_min(k_s), L_B's
/// eigenvalues or 1/mass underflow or blow up.
pub const MIN_POSITIVE: f64 = 1e-12;
/// Above this many steps a run gets a warning with its length (the CLI would run for hours).
pub const MANY_STEPS: f64 = 1e8;

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The first entry with |x| > [`MAX_MAGNITUDE`].
fn first_huge(v: &[f64]) -> Option<(usize, f64)> {
    v.iter()
        .copied()
        .enumerate()
        .find(|(_, x)| x.abs() > MAX_MAGNITUDE)
}

/// Whether `x` is a usable positive gain, weight or mass.
fn positive_in_range(x: f64) -> bool {
    x.is_finite() && (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&x)
}

fn check_vec(report: &mut Report, field: &str, v: &[f64], m: usize) -> bool {
    if v.len() != m {
        report.error(
            field,
            format!("has {} entries but the scenario's dim is {m}", v.len()),
            format!("give exactly {m} numbers"),
        );
        false
    } else if !all_finite(v) {
        report.error(
            field,
            "contains a non-finite number (NaN or infinity)",
            "use finite numbers",
        );
        false
    } else if let Some((k, x)) = first_huge(v) {
        report.error(
            format!("{field}[{k}]"),
            format!("is {x:e}, beyond ±{MAX_MAGNITUDE:e} (the arithmetic would overflow)"),
            format!("use a value of magnitude at most {MAX_MAGNITUDE:e}"),
        );
        false
    } else {
        true
    }
}

/// Check and compile a scenario. On success also returns the warnings (in `Compiled::warnings`).
pub fn compile(s: &Scenario) -> Result<Compiled, Report> {
    let mut r = Report::default();
    let m = s.dim;
    if !(1..=MAX_DIM).contains(&m) {
        r.error(
            "dim",
            format!("is {m}; the configuration dimension must be 1 to 6"),
            "set dim to 1..=6 (6 for the AUV, 2 for the two-link arm)",
        );
        return Err(r);
    }
    check_integration(s, &mut r);
    if !(s.metrics.containment_tolerance.is_finite() && s.metrics.containment_tolerance > 0.0) {
        r.error(
            "metrics.containment_tolerance",
            format!(
                "is {}; it must be positive",
                s.metrics.containment_tolerance
            ),
            "use a small positive distance such as 0.05",
        );
    }
    check_disturbance(s, &mut r);

    let names = check_names(s, &mut r);
    let leaders: Vec<LeaderTrajectory> = s
        .leaders
        .iter()
        .enumerate()
        .filter_map(|(l, spec)| {
            compile_motion(&mut r, &format!("leaders[{l}].motion"), &spec.motion, m)
        })
        .collect();

    let mut models = Vec::with_capacity(s.followers.len());
    let mut laws = Vec::with_capacity(s.followers.len());
    let mut q0 = Vec::with_capacity(s.followers.len() * m);
    let mut qd0 = Vec::with_capacity(s.followers.len() * m);
    let default_law = s.controller.compile(&mut r, "controller", m);
    if let Some(c) = &s.current {
        check_current(&mut r, "current", c);
    }
    let mut currents = Vec::with_capacity(s.followers.len());
    let mut actuators = Vec::with_capacity(s.followers.len());
    for (i, f) in s.followers.iter().enumerate() {
        let base = format!("followers[{i}]");
        let model = compile_model(&mut r, &format!("{base}.model"), &f.model, m);
        if let Some(c) = &f.current {
            check_current(&mut r, &format!("{base}.current"), c);
        }
        let current = s.follower_current(i).cloned();
        if current.is_some() && !matches!(f.model, ModelSpec::Auv { .. }) {
            let field = if f.current.is_some() {
                format!("{base}.current")
            } else {
                "current".into()
            };
            r.error(
                field,
                format!(
                    "acts on {} ({}), but only the AUV moves through water",
                    f.name,
                    f.model_kind()
                ),
                "remove the current, or give it only to AUV followers (followers[i].current)",
            );
        }
        currents.push(current);
        let actuator = f.actuator.as_ref().and_then(|a| {
            let issues = a.issues(m, s.integration.dt_secs);
            for (suffix, message, fix) in &issues {
                r.error(format!("{base}.actuator.{suffix}"), message, fix);
            }
            issues
                .is_empty()
                .then(|| super::actuator::Actuator::new(a, m))
        });
        actuators.push(actuator);
        if check_vec(&mut r, &format!("{base}.q0"), &f.q0, m) {
            q0.extend_from_slice(&f.q0);
            if let Some((k, message, fix)) =
                model.as_ref().and_then(|p| p.initial_state_issue(&f.q0))
            {
                r.error(format!("{base}.q0[{k}]"), message, fix);
            }
        }
        models.extend(model);
        let qd = f.qd0.clone().unwrap_or_else(|| vec![0.0; m]);
        if check_vec(&mut r, &format!("{base}.qd0"), &qd, m) {
            qd0.extend_from_slice(&qd);
        }
        // A follower on the default law reuses its compiled form; a bad default is reported once,
        // at controller.*, not again for every follower using it.
        if f.controller.is_none() && f.gains.is_empty() {
            laws.extend(default_law.clone());
            continue;
        }
        let field = if f.gains.is_empty() {
            format!("{base}.controller")
        } else {
            base.clone()
        };
        match s.follower_law(i) {
            Some(Ok(spec)) => laws.extend(spec.compile(&mut r, &field, m)),
            Some(Err(message)) => r.error(
                format!("{base}.gains"),
                message,
                format!(
                    "override only gains of the law this follower runs ({})",
                    f.controller.as_ref().unwrap_or(&s.controller).kind()
                ),
            ),
            None => {}
        }
    }
    let (fa, la) = compile_edges(&mut r, s, &names);
    let channels = network::check_channels(&mut r, s);
    network::check_history_size(
        &mut r,
        s,
        &channels,
        super::controller::message_stride(&laws, m),
    );
    if !r.is_valid() {
        return Err(r);
    }
    let topology = Topology::from_arcs(s.leaders.len(), s.followers.len(), &fa, &la);
    let schedule = network::schedule_of(s);
    check_assumption5(&mut r, s, &topology);
    check_law_neighbours(&mut r, s, &topology, &laws, m);
    if !r.is_valid() {
        return Err(r);
    }
    network::check_network_effects(&mut r, s, &topology, &channels, &schedule);
    let Some(equilibrium_weights) = check_equilibrium_weights(&mut r, &topology) else {
        return Err(r);
    };
    Ok(Compiled {
        dim: m,
        models,
        leaders,
        topology,
        laws,
        currents,
        actuators,
        q0,
        qd0,
        equilibrium_weights,
        channels,
        schedule,
        warnings: r.warnings,
    })
}

/// Validate without keeping the compiled pieces.
pub fn validate(s: &Scenario) -> Report {
    match compile(s) {
        Ok(c) => Report {
            errors: Vec::new(),
            warnings: c.warnings,
        },
        Err(r) => r,
    }
}

fn check_integration(s: &Scenario, r: &mut Report) {
    let i = &s.integration;
    if !(i.dt_secs.is_finite() && i.dt_secs > 0.0) {
        r.error(
            "integration.dt_secs",
            format!("is {}; the step must be positive", i.dt_secs),
            "use a small positive step such as 0.001",
        );
    }
    if !(i.t_end_secs.is_finite() && i.t_end_secs > 0.0) {
        r.error(
            "integration.t_end_secs",
            format!("is {}; the horizon must be positive", i.t_end_secs),
            "use a positive duration such as 60",
        );
    } else if i.dt_secs.is_finite() && i.dt_secs > i.t_end_secs {
        r.error(
            "integration.dt_secs",
            format!(
                "{} s is longer than t_end_secs = {} s",
                i.dt_secs, i.t_end_secs
            ),
            "make dt_secs smaller than t_end_secs",
        );
    }
    if !(i.record_interval_secs.is_finite() && i.record_interval_secs > 0.0) {
        r.error(
            "integration.record_interval_secs",
            format!("is {}; it must be positive", i.record_interval_secs),
            "use e.g. 0.01",
        );
    }
    let steps = i.t_end_secs / i.dt_secs;
    if i.t_end_secs.is_finite() && i.dt_secs > 0.0 && steps > 1e10 {
        r.error(
            "integration.dt_secs",
            format!("the run would take {steps:.1e} steps, more than 10^10"),
            "use a larger dt_secs or a shorter t_end_secs",
        );
    } else if i.t_end_secs.is_finite() && i.dt_secs > 0.0 && steps > MANY_STEPS {
        let follower_steps = steps * s.followers.len().max(1) as f64;
        r.warn(
            "integration.dt_secs",
            format!(
                "the run takes {steps:.1e} steps ({follower_steps:.1e} follower-steps: hours at ~1 µs each)"
            ),
            "use a larger dt_secs or a shorter t_end_secs unless the long run is intended",
        );
    }
}

fn check_disturbance(s: &Scenario, r: &mut Report) {
    use super::scenario::DisturbanceSpec;
    if let DisturbanceSpec::Sinusoids { terms, .. } = &s.disturbance {
        for (k, t) in terms.iter().enumerate() {
            let f = format!("disturbance.terms[{k}]");
            if t.coord >= s.dim {
                r.error(
                    format!("{f}.coord"),
                    format!("is {} but coordinates are 0..{}", t.coord, s.dim),
                    format!("use a coordinate below {}", s.dim),
                );
            }
            check_sine_term(r, &f, t);
        }
    }
    if let DisturbanceSpec::Paper { .. } = &s.disturbance {
        r.warn("disturbance", "the paper's random term r(t) is redrawn every step: it is not smooth and breaks Assumption 3", "use kind = \"paper_smooth\" for a disturbance that meets Assumption 3");
    }
}

/// A sinusoid's amplitude, frequency and phase are finite and of magnitude at most [`MAX_MAGNITUDE`].
fn check_sine_term(r: &mut Report, field: &str, t: &super::leaders::SineTerm) {
    for (name, v) in [
        ("amplitude", t.amplitude),
        ("omega_rad_s", t.omega_rad_s),
        ("phase_rad", t.phase_rad),
    ] {
        if !v.is_finite() {
            r.error(
                format!("{field}.{name}"),
                format!("is {v}; a sinusoid needs finite numbers"),
                "use a finite number",
            );
        } else if v.abs() > MAX_MAGNITUDE {
            r.error(
                format!("{field}.{name}"),
                format!("is {v:e}, beyond ±{MAX_MAGNITUDE:e} (the arithmetic would overflow)"),
                format!("use a value of magnitude at most {MAX_MAGNITUDE:e}"),
            );
        }
    }
}

/// Node names → (is_leader, index); reports empty and duplicate names.
fn check_names(s: &Scenario, r: &mut Report) -> HashMap<String, (bool, usize)> {
    if s.leaders.is_empty() {
        r.error(
            "leaders",
            "there are no leaders",
            "add at least one [[leaders]] entry",
        );
    }
    if s.followers.is_empty() {
        r.error(
            "followers",
            "there are no followers",
            "add at least one [[followers]] entry",
        );
    }
    let mut names = HashMap::new();
    let all = s
        .leaders
        .iter()
        .map(|l| (true, &l.name))
        .chain(s.followers.iter().map(|f| (false, &f.name)));
    let mut counters = [0usize, 0usize];
    for (is_leader, name) in all {
        let group = if is_leader { "leaders" } else { "followers" };
        let idx = counters[usize::from(!is_leader)];
        counters[usize::from(!is_leader)] += 1;
        let field = format!("{group}[{idx}].name");
        if name.trim().is_empty() {
            r.error(
                field,
                "is empty",
                "give every node a unique name such as \"L1\" or \"F3\"",
            );
        } else if names.insert(name.clone(), (is_leader, idx)).is_some() {
            r.error(
                field,
                format!("\"{name}\" is used by another node"),
                "give every node a unique name",
            );
        }
    }
    names
}

fn compile_motion(
    r: &mut Report,
    field: &str,
    motion: &MotionSpec,
    m: usize,
) -> Option<LeaderTrajectory> {
    let ok_before = r.errors.len();
    let traj = match motion {
        MotionSpec::Static { q } => {
            check_vec(r, &format!("{field}.q"), q, m);
            LeaderTrajectory {
                q0: q.clone(),
                v: vec![0.0; m],
                terms: Vec::new(),
            }
        }
        MotionSpec::ConstantVelocity { q0, v } => {
            check_vec(r, &format!("{field}.q0"), q0, m);
            check_vec(r, &format!("{field}.v"), v, m);
            LeaderTrajectory {
                q0: q0.clone(),
                v: v.clone(),
                terms: Vec::new(),
            }
        }
        MotionSpec::Sinusoids { q0, v, terms } => {
            check_vec(r, &format!("{field}.q0"), q0, m);
            let v = v.clone().unwrap_or_else(|| vec![0.0; m]);
            check_vec(r, &format!("{field}.v"), &v, m);
            for (k, t) in terms.iter().enumerate() {
                if t.coord >= m {
                    r.error(
                        format!("{field}.terms[{k}].coord"),
                        format!("is {} but coordinates are 0..{m}", t.coord),
                        format!("use a coordinate below {m}"),
                    );
                }
                check_sine_term(r, &format!("{field}.terms[{k}]"), t);
            }
            LeaderTrajectory {
                q0: q0.clone(),
                v,
                terms: terms.clone(),
            }
        }
        MotionSpec::PaperHelix { q0 } => {
            check_vec(r, &format!("{field}.q0"), q0, m);
            LeaderTrajectory::paper_helix(q0)
        }
    };
    (r.errors.len() == ok_before).then_some(traj)
}

fn compile_edges(
    r: &mut Report,
    s: &Scenario,
    names: &HashMap<String, (bool, usize)>,
) -> (Vec<Arc>, Vec<Arc>) {
    compile_edge_list(r, &s.edges, names)
}

/// Lemma 1's weights W = −L_B⁻¹ L_L exist and are finite (L_B numerically positive definite).
/// Assumption 5 makes L_B positive definite in exact arithmetic; weights spanning many orders of
/// magnitude can still make it singular in floating point.
pub fn check_equilibrium_weights(
    r: &mut Report,
    topology: &Topology,
) -> Option<nalgebra::DMatrix<f64>> {
    let w = topology
        .equilibrium_weights()
        .filter(|w| w.iter().all(|x| x.is_finite()));
    if w.is_none() {
        r.error(
            "edges",
            "L_B is numerically singular: Lemma 1's weights W = −L_B⁻¹ L_L cannot be computed (the edge weights span too many orders of magnitude)",
            "use edge weights of similar size (e.g. all between 0.01 and 100)",
        );
    }
    w
}

/// Node names of a scenario → (is_leader, index).
pub fn node_names(s: &Scenario) -> HashMap<String, (bool, usize)> {
    check_names(s, &mut Report::default())
}

/// Assumption 5 (error) and the connected-follower-graph assumption of the conclusion (warning).
pub fn check_assumption5(r: &mut Report, s: &Scenario, topology: &Topology) {
    let name = |i: usize| {
        s.followers
            .get(i)
            .map_or_else(|| format!("#{i}"), |f| f.name.clone())
    };
    let unreachable = topology.unreachable_followers();
    if !unreachable.is_empty() {
        let list: Vec<String> = unreachable.iter().map(|&i| name(i)).collect();
        r.error(
            "edges",
            format!(
                "Assumption 5 fails: no leader has a path to {}",
                list.join(", ")
            ),
            "add an edge from a leader, or from a follower that a leader reaches, to each of them",
        );
    }
    let comps = topology.follower_components();
    if comps.len() > 1 && unreachable.is_empty() {
        let parts: Vec<String> = comps
            .iter()
            .map(|c| {
                format!(
                    "{{{}}}",
                    c.iter().map(|&i| name(i)).collect::<Vec<_>>().join(", ")
                )
            })
            .collect();
        r.warn("edges", format!("the follower graph is disconnected ({}); each part reaches a leader, so Assumption 5 holds, but the paper's conclusion assumes a connected follower graph", parts.join(" ")), "add follower–follower edges between the parts");
    }
}

/// A law that reads its neighbours' messages (the paper's s_j, p_j) needs every follower neighbour
/// to transmit them, i.e. to run a law of the same kind.
pub fn check_law_neighbours(
    r: &mut Report,
    s: &Scenario,
    topology: &Topology,
    laws: &[Law],
    m: usize,
) {
    let name = |i: usize| s.followers.get(i).map_or("?", |f| f.name.as_str());
    for (i, law) in laws.iter().enumerate() {
        let Some(kind) = law.reads_messages_of(m) else {
            continue;
        };
        let Some(&(j, _)) = topology
            .follower_neighbors(i)
            .iter()
            .find(|&&(j, _)| laws.get(j).is_some_and(|l| l.kind() != kind))
        else {
            continue;
        };
        let other = laws.get(j).map_or("?", |l| l.kind());
        r.error(
            format!("followers[{i}].controller"),
            format!(
                "{} runs the {kind} law, which needs what its neighbour {} transmits under the {kind} law; {} runs {other}",
                name(i),
                name(j),
                name(j)
            ),
            format!("give {} the {kind} law too, or remove the edge between them", name(j)),
        );
    }
}
