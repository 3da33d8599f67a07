//! The scenario file format: everything a run needs, as plain serde data (TOML for hand-written
//! files, JSON accepted too). A `Scenario` is the user's document; [`crate::sim::validate`] checks it
//! and [`crate::sim::Simulation::new`] turns a valid one into a running simulation.

pub use super::actuator::ActuatorSpec;
pub use super::current::CurrentSpec;
pub use super::laws::paper::{GainSpec, Nu0Policy, PaperSpec};
pub use super::laws::{GainOverride, LawSpec};
use super::leaders::SineTerm;
use super::models::{AuvParams, DisturbanceFrame, TwoLinkParams};
pub use super::network::NetworkSpec;
use serde::{Deserialize, Serialize};

/// A complete scenario: network, plants, leaders, gains, disturbance and integration settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used in file names and the UI.
    pub name: String,
    /// One-paragraph description shown in the UI and `containment presets`.
    #[serde(default)]
    pub description: String,
    /// Configuration dimension m shared by all agents (1..=6): 6 for the AUV, 2 for the arm.
    pub dim: usize,
    /// Seed of the disturbance's random generator (default: 0).
    #[serde(default)]
    pub seed: u64,
    /// Statements that are assumptions rather than facts of the paper (shown as "assumed" in the UI).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub assumed: Vec<String>,
    /// Step size, horizon and recording interval.
    #[serde(default)]
    pub integration: Integration,
    /// The control law every follower runs unless it names its own (default: the paper's law
    /// with the paper's gains), e.g. `[controller] kind = "pd"` with `[controller.gains] k_p = …`.
    #[serde(default)]
    pub controller: LawSpec,
    /// The exogenous disturbance d_i(t).
    #[serde(default)]
    pub disturbance: DisturbanceSpec,
    /// Ocean current in the earth frame acting on every AUV follower (default: none, still water),
    /// e.g. `[current] velocity = [0.0, 0.3, 0.0]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<CurrentSpec>,
    /// Metric settings.
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// Leaders 1..L (they only transmit).
    pub leaders: Vec<LeaderSpec>,
    /// Followers L+1..L+F.
    pub followers: Vec<FollowerSpec>,
    /// Variants of this scenario that `containment compare` (and the app's Compare mode) run side
    /// by side, each a name and `PATH=VALUE` edits (default: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub variants: Vec<VariantSpec>,
    /// Communication channels' defaults for every edge (default: instant and lossless), e.g.
    /// `[network] delay_secs = 0.05`; each edge may override them.
    #[serde(default, skip_serializing_if = "NetworkSpec::is_instant")]
    pub network: NetworkSpec,
    /// Communication edges, by node name: follower–follower edges are undirected unless
    /// `directed = true`; a leader–follower edge means the leader transmits to the follower.
    pub edges: Vec<EdgeSpec>,
}

/// Fixed-step RK4 settings (model-notes §7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Integration {
    /// RK4 step [s] (default: 0.001). The sign terms in ν̇ make the right-hand side discontinuous, so the step is fixed.
    pub dt_secs: f64,
    /// Simulated horizon [s] (default: 60, one turn of the paper's helix).
    pub t_end_secs: f64,
    /// Interval between recorded samples [s] (default: 0.01); rounded to a whole number of steps.
    pub record_interval_secs: f64,
}

impl Default for Integration {
    fn default() -> Self {
        Self {
            dt_secs: 0.001,
            t_end_secs: 60.0,
            record_interval_secs: 0.01,
        }
    }
}

/// A gain matrix given as one number (times I), a diagonal, or a full m×m matrix (rows).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum MatrixSpec {
    /// `c · I`.
    Scalar(f64),
    /// `diag(d)`.
    Diagonal(Vec<f64>),
    /// Full matrix, row by row.
    Full(Vec<Vec<f64>>),
}

impl MatrixSpec {
    /// Row-major m×m matrix, or `None` if the shape does not match m.
    pub fn to_dense(&self, m: usize) -> Option<Vec<f64>> {
        let mut out = vec![0.0; m * m];
        match self {
            Self::Scalar(c) => (0..m).for_each(|k| out[k * m + k] = *c),
            Self::Diagonal(d) if d.len() == m => (0..m).for_each(|k| out[k * m + k] = d[k]),
            Self::Full(rows) if rows.len() == m && rows.iter().all(|r| r.len() == m) => {
                for (r, row) in rows.iter().enumerate() {
                    out[r * m..(r + 1) * m].copy_from_slice(row);
                }
            }
            _ => return None,
        }
        Some(out)
    }

    /// A diagonal cut to its first `m` entries (other shapes unchanged): the paper's 6-D gains for m < 6.
    pub fn truncated(self, m: usize) -> Self {
        match self {
            Self::Diagonal(d) => Self::Diagonal(d.into_iter().take(m).collect()),
            other => other,
        }
    }

    /// The diagonal, or `None` if the shape does not match m or the matrix is not diagonal.
    pub fn to_diagonal(&self, m: usize) -> Option<Vec<f64>> {
        let dense = self.to_dense(m)?;
        let off_diag_zero = (0..m).all(|r| (0..m).all(|c| r == c || dense[r * m + c] == 0.0));
        off_diag_zero.then(|| (0..m).map(|k| dense[k * m + k]).collect())
    }
}

/// The disturbance d_i(t) of eq. (1) (model-notes §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// d = 0.
    None,
    /// The paper's d = [v1 sin(0.5t), 0.5 v2 sin(0.25t), 0.2 v3 r(t), 0, 0, 0], r uniform in [−1, 1],
    /// drawn once per step from the seeded generator. Not smooth: it breaks Assumption 3.
    Paper {
        /// Frame of d and of the velocities v (default: body, as the paper's §6 writes it with u, v, w).
        #[serde(default = "body_frame")]
        frame: DisturbanceFrame,
    },
    /// The paper's two sinusoidal terms without the random one (smooth: meets Assumption 3).
    PaperSmooth {
        /// Frame of d and of the velocities v (default: body).
        #[serde(default = "body_frame")]
        frame: DisturbanceFrame,
    },
    /// Additive sinusoids d_k = Σ A sin(ωt + φ), independent of the state.
    Sinusoids {
        /// Frame of d (default: configuration).
        #[serde(default)]
        frame: DisturbanceFrame,
        /// The terms [N or N·m].
        terms: Vec<SineTerm>,
    },
}

fn body_frame() -> DisturbanceFrame {
    DisturbanceFrame::Body
}

impl Default for DisturbanceSpec {
    fn default() -> Self {
        Self::Paper {
            frame: DisturbanceFrame::Body,
        }
    }
}

/// Metric settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetricsSpec {
    /// A follower counts as contained when its configuration-space hull distance is at most this
    /// [m, rad mixed: the Euclidean norm in R^m] (default: 0.05).
    pub containment_tolerance: f64,
}

impl Default for MetricsSpec {
    fn default() -> Self {
        Self {
            containment_tolerance: 0.05,
        }
    }
}

/// One leader and its closed-form motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeaderSpec {
    /// Unique node name (e.g. "L1").
    pub name: String,
    /// How it moves.
    pub motion: MotionSpec,
}

/// Closed-form leader motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionSpec {
    /// Fixed at `q`.
    Static {
        /// Configuration [m, rad].
        q: Vec<f64>,
    },
    /// `q0 + v t`.
    ConstantVelocity {
        /// Configuration at t = 0.
        q0: Vec<f64>,
        /// Velocity.
        v: Vec<f64>,
    },
    /// `q0 + v t + Σ A sin(ωt + φ)` per coordinate.
    Sinusoids {
        /// Offset.
        q0: Vec<f64>,
        /// Velocity (default: zero).
        #[serde(default)]
        v: Option<Vec<f64>>,
        /// The sinusoidal terms.
        terms: Vec<SineTerm>,
    },
    /// The paper's helix (§6) starting from `q0`.
    PaperHelix {
        /// Configuration at t = 0.
        q0: Vec<f64>,
    },
}

/// A follower's plant model and its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelSpec {
    /// Point mass, `M = mass·I`, in the scenario's dimension.
    DoubleIntegrator {
        /// Mass [kg] (default: 1).
        #[serde(default = "one")]
        mass: f64,
    },
    /// Planar two-link arm (dim must be 2).
    TwoLinkArm {
        /// Parameters; any left out take the defaults.
        #[serde(default, skip_serializing_if = "is_default")]
        params: TwoLinkParams,
    },
    /// REMUS 100 AUV (dim must be 6).
    Auv {
        /// Parameters; any left out take Fossen's REMUS 100 values.
        #[serde(default, skip_serializing_if = "is_default")]
        params: AuvParams,
    },
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    v == &T::default()
}

fn one() -> f64 {
    1.0
}

/// One follower.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowerSpec {
    /// Unique node name (e.g. "F1").
    pub name: String,
    /// The plant (unknown to the controller).
    pub model: ModelSpec,
    /// q(0) [m, rad].
    pub q0: Vec<f64>,
    /// q̇(0) [m/s, rad/s] (default: zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd0: Option<Vec<f64>>,
    /// This follower's own control law (default: the scenario's `controller`); followers may run
    /// different laws, except that a law reading its neighbours' messages (the paper's) needs
    /// follower neighbours of the same kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<LawSpec>,
    /// Single gains that differ from those of the law it runs (`{ alpha1 = 0.7 }`).
    #[serde(default, skip_serializing_if = "GainOverride::is_empty")]
    pub gains: GainOverride,
    /// This follower's own ocean current, replacing the scenario's (default: the scenario's `current`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<CurrentSpec>,
    /// Actuator limits and lag between this follower's law and its plant (default: none, τ = τ_cmd),
    /// e.g. `actuator = { tau_max = [150, 150, 150, 10, 10, 10], lag_secs = 0.1 }`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorSpec>,
}

impl FollowerSpec {
    /// The model's kind as the scenario spells it (`"auv"`, …).
    pub fn model_kind(&self) -> &'static str {
        match self.model {
            ModelSpec::DoubleIntegrator { .. } => "double_integrator",
            ModelSpec::TwoLinkArm { .. } => "two_link_arm",
            ModelSpec::Auv { .. } => "auv",
        }
    }
}

/// A named variant as a scenario lists it: `[[variants]] name = "pd"  set = ["controller.kind=pd", …]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantSpec {
    /// Short name, used in tables, legends and file names.
    pub name: String,
    /// `PATH=VALUE` edits of the scenario (see [`crate::sim::overrides`]); empty: the scenario itself.
    #[serde(default)]
    pub set: Vec<String>,
}

/// A weighted edge between two named nodes, with its communication channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeSpec {
    /// One end (for a leader edge, either end may be the leader unless `directed`).
    pub from: String,
    /// The other end.
    pub to: String,
    /// a_ij > 0 (default: 1).
    #[serde(default = "one")]
    pub weight: f64,
    /// Information flows from `from` to `to` only (default: false, both ways). A leader edge is
    /// always one-way, leader to follower.
    #[serde(default, skip_serializing_if = "is_false")]
    pub directed: bool,
    /// This edge's delay [s] (default: `network.delay_secs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_secs: Option<f64>,
    /// This edge's probability of dropping a message, in [0, 1] (default: `network.loss_probability`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss_probability: Option<f64>,
    /// This edge's sender transmits at this rate [Hz], held in between (default: `network.sample_rate_hz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
    /// Time intervals `[t0, t1)` [s] during which the edge is down (switched off), ascending and
    /// disjoint, e.g. `down = [[10, 20], [40, 45]]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub down: Vec<[f64; 2]>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl EdgeSpec {
    /// An undirected edge of weight 1 with the network's default channel.
    pub fn new(from: &str, to: &str) -> Self {
        Self {
            from: from.to_owned(),
            to: to.to_owned(),
            weight: 1.0,
            directed: false,
            delay_secs: None,
            loss_probability: None,
            sample_rate_hz: None,
            down: Vec::new(),
        }
    }

    /// A one-way edge of weight 1: `from` transmits to `to`.
    pub fn directed(from: &str, to: &str) -> Self {
        Self {
            directed: true,
            ..Self::new(from, to)
        }
    }
}

/// Why a scenario file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ParseError {
    /// TOML syntax or schema error (the message names the line and field).
    #[error("scenario TOML: {0}")]
    Toml(#[from] toml::de::Error),
    /// JSON syntax or schema error (the message names the line and column).
    #[error("scenario JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl Scenario {
    /// Parse TOML, or JSON when the text starts with `{`.
    pub fn parse(text: &str) -> Result<Self, ParseError> {
        if text.trim_start().starts_with('{') {
            Ok(serde_json::from_str(text)?)
        } else {
            Ok(toml::from_str(text)?)
        }
    }

    /// The scenario as a TOML document.
    pub fn to_toml(&self) -> String {
        // Serialising plain data with string keys cannot fail; fall back to JSON if it ever does.
        toml::to_string(self)
            .unwrap_or_else(|e| format!("# TOML export failed: {e}\n{}", self.to_json()))
    }

    /// The scenario as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The current follower `i` feels: its own, else the scenario's.
    pub fn follower_current(&self, i: usize) -> Option<&CurrentSpec> {
        let f = self.followers.get(i)?;
        f.current.as_ref().or(self.current.as_ref())
    }

    /// Index of a leader by name.
    pub fn leader_index(&self, name: &str) -> Option<usize> {
        self.leaders.iter().position(|l| l.name == name)
    }

    /// Index of a follower by name.
    pub fn follower_index(&self, name: &str) -> Option<usize> {
        self.followers.iter().position(|f| f.name == name)
    }

    /// The law follower `i` runs: its own or the scenario's, with its gain overrides applied
    /// (`Err`: an override does not fit that law, with serde's words naming the gain).
    pub fn follower_law(&self, i: usize) -> Option<Result<LawSpec, String>> {
        let f = self.followers.get(i)?;
        let base = f.controller.as_ref().unwrap_or(&self.controller);
        Some(if f.gains.is_empty() {
            Ok(base.clone())
        } else {
            base.with_gains(&f.gains.0)
        })
    }
}
