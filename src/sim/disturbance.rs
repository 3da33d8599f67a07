//! The exogenous disturbance d_i(t) (model-notes §6), evaluated per follower and RK4 stage as a
//! [`DisturbanceLaw`] that the plant applies to its own velocity. The random term of the paper's
//! law is drawn once per step from a seeded PCG generator and held for the step's four stages,
//! so a run is reproducible from its seed on every platform.

use super::models::{DisturbanceFrame, DisturbanceLaw, MAX_DIM};
use super::scenario::DisturbanceSpec;
use rand_core::{RngCore, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// A disturbance generator with its random state.
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    spec: DisturbanceSpec,
    rng: Pcg64Mcg,
    /// r_i(t) ∈ [−1, 1] for the current step, one per follower.
    draws: Vec<f64>,
}

/// The random part of a disturbance's state, for snapshots.
pub type DisturbanceRng = Pcg64Mcg;

impl Disturbance {
    /// A generator for `num_followers` followers, seeded with `seed`.
    pub fn new(spec: DisturbanceSpec, num_followers: usize, seed: u64) -> Self {
        Self {
            spec,
            rng: Pcg64Mcg::seed_from_u64(seed),
            draws: vec![0.0; num_followers],
        }
    }

    /// The law being simulated.
    pub fn spec(&self) -> &DisturbanceSpec {
        &self.spec
    }

    /// Draw the per-step random numbers (call once at the start of each step).
    pub fn begin_step(&mut self) {
        if matches!(self.spec, DisturbanceSpec::Paper { .. }) {
            for r in &mut self.draws {
                *r = uniform_pm1(self.rng.next_u64());
            }
        }
    }

    /// The generator's state (to restore a snapshot).
    pub fn rng(&self) -> &DisturbanceRng {
        &self.rng
    }

    /// Restore the generator's state from a snapshot.
    pub fn set_rng(&mut self, rng: DisturbanceRng) {
        self.rng = rng;
    }

    /// Follower-independent part of the law at time `t` (the sinusoids), computed once per stage.
    pub fn stage(&self, t: f64) -> DisturbanceLaw {
        let mut law = DisturbanceLaw::NONE;
        match &self.spec {
            DisturbanceSpec::None => {}
            DisturbanceSpec::Paper { frame } | DisturbanceSpec::PaperSmooth { frame } => {
                law.frame = *frame;
                law.velocity_gain[0] = libm::sin(0.5 * t);
                law.velocity_gain[1] = 0.5 * libm::sin(0.25 * t);
            }
            DisturbanceSpec::Sinusoids { frame, terms } => {
                law.frame = *frame;
                for s in terms {
                    if s.coord < MAX_DIM {
                        law.offset[s.coord] +=
                            s.amplitude * libm::sin(s.omega_rad_s * t + s.phase_rad);
                    }
                }
            }
        }
        law
    }

    /// The full law for follower `i`, from the stage's shared part.
    #[inline]
    pub fn for_follower(&self, stage: &DisturbanceLaw, i: usize) -> DisturbanceLaw {
        let mut law = *stage;
        self.set_follower_part(&mut law, i);
        law
    }

    /// Turn `law`, the stage's shared part or any follower's law of this stage, into follower
    /// `i`'s (as [`Self::for_follower`], without copying the law for each follower).
    #[inline]
    pub fn set_follower_part(&self, law: &mut DisturbanceLaw, i: usize) {
        if matches!(self.spec, DisturbanceSpec::Paper { .. }) {
            law.velocity_gain[2] = 0.2 * self.draws.get(i).copied().unwrap_or(0.0);
        }
    }

    /// Whether the law meets Assumption 3 (smooth, bounded derivatives).
    pub fn is_smooth(&self) -> bool {
        !matches!(self.spec, DisturbanceSpec::Paper { .. })
    }

    /// The frame the law is written in.
    pub fn frame(&self) -> DisturbanceFrame {
        match &self.spec {
            DisturbanceSpec::None => DisturbanceFrame::Configuration,
            DisturbanceSpec::Paper { frame }
            | DisturbanceSpec::PaperSmooth { frame }
            | DisturbanceSpec::Sinusoids { frame, .. } => *frame,
        }
    }
}

/// A uniform number in [−1, 1) from 64 random bits: the top 53 bits as a fraction, so the
/// mapping is exact in f64 and identical on every platform.
#[inline]
pub fn uniform_pm1(bits: u64) -> f64 {
    let unit = (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    2.0 * unit - 1.0
}
