//! Follower plant models in the paper's Euler–Lagrange form (eq. 1):
//! `M(q) q̈ + C(q, q̇) q̇ + H(q̇) + G(q) + d = τ`.
//!
//! The simulation integrates `(q, q̇)` in configuration coordinates. Each model turns the controller's
//! `τ` (configuration coordinates) and a disturbance law into `q̈`. The controller never calls into
//! this module: it is model-free, and only the plant side of the simulation reads these numbers.

pub mod auv;
pub mod double_integrator;
pub mod two_link;

pub use auv::{Auv, AuvLanes, AuvParams};
pub use double_integrator::DoubleIntegrator;
pub use two_link::{TwoLinkArm, TwoLinkParams};

use crate::sim::lanes::LANES;
use nalgebra::{DMatrix, DVector};

/// Largest configuration dimension any model has (the AUV's six degrees of freedom).
pub const MAX_DIM: usize = 6;

/// Frame a disturbance law is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DisturbanceFrame {
    /// The `d` of eq. (1), in configuration coordinates `q`.
    #[default]
    Configuration,
    /// The vehicle's body frame (surge, sway, heave, roll, pitch, yaw); for models without a body frame
    /// this is the same as `Configuration`.
    Body,
}

/// The disturbance acting on one follower during one RK4 stage, already evaluated at that stage's time:
/// `d_k = velocity_gain[k] · v_k + offset[k]`, where `v` is the follower's velocity in `frame`
/// (`q̇` in configuration coordinates, `[u, v, w, p, q, r]` in the body frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DisturbanceLaw {
    /// Per-coordinate factor on the velocity [N·s/m or N·m·s/rad].
    pub velocity_gain: [f64; MAX_DIM],
    /// Per-coordinate additive force [N or N·m].
    pub offset: [f64; MAX_DIM],
    /// Frame in which `d` and `v` are written.
    pub frame: DisturbanceFrame,
    /// The ocean current at this stage, for models that move through water (`None`: still water).
    pub current: Option<CurrentStage>,
}

/// The ocean current at one instant, in the earth frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CurrentStage {
    /// Water velocity `V_c` [m/s] (north, east, down).
    pub velocity_earth: [f64; 3],
    /// Its time derivative `V̇_c` [m/s²].
    pub rate_earth: [f64; 3],
}

impl DisturbanceLaw {
    /// No disturbance.
    pub const NONE: Self = Self {
        velocity_gain: [0.0; MAX_DIM],
        offset: [0.0; MAX_DIM],
        frame: DisturbanceFrame::Configuration,
        current: None,
    };

    /// `d` for a velocity `v` written in `self.frame`; `out.len()` coordinates are filled.
    #[inline]
    pub fn eval(&self, v: &[f64], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.velocity_gain[k] * v[k] + self.offset[k];
        }
    }
}

/// The terms of eq. (1) at one state, for inspection and tests (never used by the controller).
#[derive(Clone, Debug)]
pub struct ElTerms {
    /// Inertia matrix `M(q)` [kg, kg·m, kg·m²].
    pub m: DMatrix<f64>,
    /// Coriolis/centripetal matrix `C(q, q̇)`.
    pub c: DMatrix<f64>,
    /// Friction/damping `H(q̇)` [N, N·m].
    pub h: DVector<f64>,
    /// Gravity/restoring `G(q)` [N, N·m].
    pub g: DVector<f64>,
}

/// Why a model could not produce an acceleration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The Euler-angle kinematics `T_zyx(φ, θ)` are singular at pitch θ = ±90°.
    #[error(
        "pitch θ = {pitch_deg:.3}° reached the Euler-angle singularity at ±90° (T_zyx is singular)"
    )]
    PitchSingularity {
        /// The pitch angle that was reached [deg].
        pitch_deg: f64,
    },
    /// The inertia matrix could not be inverted at this state.
    #[error("the inertia matrix M(q) is singular at this state")]
    SingularInertia,
}

/// How strictly [`Model::guard`] judges a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Guard {
    /// Past this the run stops with the model's error.
    Stop,
    /// Past this a failed step is blamed on this follower.
    Blame,
}

impl ModelError {
    /// Whether this is a coordinate singularity (which names its follower as the cause).
    pub fn is_singularity(&self) -> bool {
        matches!(self, Self::PitchSingularity { .. })
    }
}

/// One follower's plant. Static dispatch over the three model kinds keeps the hot loop free of vtables.
#[derive(Clone, Debug, PartialEq)]
pub enum Model {
    /// Point mass in `m` dimensions: `M = mass·I`, `C = H = G = 0`.
    DoubleIntegrator(DoubleIntegrator),
    /// Planar two-link arm with gravity and viscous joint friction (m = 2).
    TwoLinkArm(TwoLinkArm),
    /// REMUS-100-class AUV, fully actuated (m = 6).
    Auv(Auv),
}

impl Model {
    /// Configuration dimension `m` of this model.
    pub fn dim(&self) -> usize {
        match self {
            Self::DoubleIntegrator(p) => p.dim,
            Self::TwoLinkArm(_) => 2,
            Self::Auv(_) => 6,
        }
    }

    /// `q̈` from eq. (1) with control `tau` (configuration coordinates) and disturbance `dist`.
    /// All slices have length `self.dim()`.
    #[inline]
    pub fn acceleration(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        dist: &DisturbanceLaw,
        qdd: &mut [f64],
    ) -> Result<(), ModelError> {
        match self {
            Self::DoubleIntegrator(p) => {
                p.acceleration(qd, tau, dist, qdd);
                Ok(())
            }
            Self::TwoLinkArm(p) => p.acceleration(q, qd, tau, dist, qdd),
            Self::Auv(p) => p.acceleration(q, qd, tau, dist, qdd),
        }
    }

    /// `M, C, H, G` of eq. (1) at `(q, q̇)` in configuration coordinates.
    pub fn el_terms(&self, q: &[f64], qd: &[f64]) -> Result<ElTerms, ModelError> {
        match self {
            Self::DoubleIntegrator(p) => Ok(p.el_terms()),
            Self::TwoLinkArm(p) => Ok(p.el_terms(q, qd)),
            Self::Auv(p) => p.el_terms(q, qd),
        }
    }

    /// `(margin, error)` when `q` is past this model's guard at `level`: the run stops (`Stop`) or a
    /// failed step is blamed on this follower (`Blame`). A smaller margin is closer to the
    /// singularity. Only the AUV has one (pitch ±90°, guarded at 85° and blamed from 80°).
    pub fn guard(&self, q: &[f64], level: Guard) -> Option<(f64, ModelError)> {
        match self {
            Self::Auv(_) => Auv::pitch_guard(
                q,
                match level {
                    Guard::Stop => auv::PITCH_LIMIT_DEG,
                    Guard::Blame => auv::PITCH_BLAME_DEG,
                },
            ),
            _ => None,
        }
    }

    /// What is wrong with a finite `q` that no sane step can produce (AUV: pitch past ±180°).
    pub fn garbage(&self, q: &[f64]) -> Option<&'static str> {
        match self {
            Self::Auv(_) => Auv::garbage(q),
            _ => None,
        }
    }

    /// A problem with `q0` as an initial state: `(coordinate, message, fix)`.
    pub fn initial_state_issue(&self, q0: &[f64]) -> Option<(usize, String, String)> {
        // Judged by |cos θ| alone (also beyond ±π): a start next to any ±90° + k·180° is refused.
        let pitch = q0
            .get(4)
            .copied()
            .filter(|_| matches!(self, Self::Auv(_)))?;
        (libm::cos(pitch).abs() < libm::cos(auv::PITCH_LIMIT_DEG.to_radians())).then(|| {
            (
                4,
                format!("initial pitch is beyond ±{}°, next to the Euler-angle singularity at ±90° where the AUV's kinematics break down", auv::PITCH_LIMIT_DEG),
                format!("start with |pitch| below {}° ({:.2} rad)", auv::PITCH_LIMIT_DEG, auv::PITCH_LIMIT_DEG.to_radians()),
            )
        })
    }

    /// Short human name of the model kind.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::DoubleIntegrator(_) => "double integrator",
            Self::TwoLinkArm(_) => "two-link arm",
            Self::Auv(_) => "REMUS 100 AUV",
        }
    }
}

/// [`LANES`] followers' plants evaluated together, one per lane, with each follower's scalar bits.
/// A model without a batched form simply has no arm here: its followers are evaluated one by one.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelLanes {
    /// Four of Fossen's REMUS vehicles in still water.
    Auv(Box<AuvLanes>),
}

impl ModelLanes {
    /// The batch of `models` (exactly [`LANES`] of them), if their kind has a batched form.
    pub fn of(models: &[Model]) -> Option<Self> {
        match models {
            [Model::Auv(a), Model::Auv(b), Model::Auv(c), Model::Auv(d)] => {
                Auv::lanes([a, b, c, d]).map(|l| Self::Auv(Box::new(l)))
            }
            _ => None,
        }
    }

    /// `q̈` of the batch's followers (slices of `LANES · m` numbers, follower by follower).
    /// `false`, with `qdd` untouched, when some follower must be evaluated alone (for instance to
    /// report its error).
    #[inline]
    pub fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        laws: &[DisturbanceLaw; LANES],
        qdd: &mut [f64],
    ) -> bool {
        match self {
            Self::Auv(l) => l.accelerations(q, qd, tau, laws, qdd),
        }
    }
}
