//! Proportional–derivative baseline: τ_i = −k_p,i e1_i − k_d,i ė1_i.
//!
//! One hop (e1, ė1 come from own and neighbours' states), no internal state, nothing transmitted.
//! No theorem covers it here: with moving leaders and a non-vanishing disturbance it leaves a
//! steady containment error that shrinks as k_p grows, where the paper's ν removes it.

use super::super::scenario::MatrixSpec;
use super::super::validate::Report;
use super::explain::{Explanation, Gain, Quantity, Role, Section, Term};
use super::{Condition, ControlLaw, Errors, Guarantee, Inbox, gains};
use serde::{Deserialize, Serialize};

/// The PD gains (each a number, a diagonal or a full matrix, like k_s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdGains {
    /// k_p: positive-definite gain on e1 [N/m, N·m/rad].
    pub k_p: MatrixSpec,
    /// k_d: positive-definite gain on ė1 [N·s/m, N·m·s/rad].
    pub k_d: MatrixSpec,
}

/// The PD law as written in a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdSpec {
    /// Gains (required).
    pub gains: PdGains,
}

impl PdSpec {
    /// The tuned baseline of the `paper-vs-baselines` preset for dimension `m` (see its tuning note).
    pub fn default_for_dim(m: usize) -> Self {
        Self {
            gains: PdGains {
                k_p: MatrixSpec::Diagonal(vec![150.0, 150.0, 150.0, 2.0, 10.0, 140.0]).truncated(m),
                k_d: MatrixSpec::Diagonal(vec![150.0, 150.0, 150.0, 2.0, 6.0, 70.0]).truncated(m),
            },
        }
    }

    /// Gains that are matrices (a single number means c·I).
    pub const MATRIX_GAINS: &'static [&'static str] = &["k_p", "k_d"];

    /// Slider range of a gain.
    pub fn gain_range(_name: &str) -> std::ops::RangeInclusive<f64> {
        0.01..=2000.0
    }

    /// Check the gains for dimension `m` (errors under `{field}.gains.*`).
    pub fn compile(&self, r: &mut Report, field: &str, m: usize) -> Option<PdLaw> {
        let k_p = gains::positive_definite(r, &format!("{field}.gains.k_p"), &self.gains.k_p, m);
        let k_d = gains::positive_definite(r, &format!("{field}.gains.k_d"), &self.gains.k_d, m);
        let (k_p, k_d) = (k_p?, k_d?);
        let diagonal = gains::is_diagonal(&k_p, m) && gains::is_diagonal(&k_d, m);
        Some(PdLaw {
            k_p: gains::Matrix::new(&k_p, m, diagonal),
            k_d: gains::Matrix::new(&k_d, m, diagonal),
        })
    }
}

/// The PD law compiled for one follower.
#[derive(Clone, Debug, PartialEq)]
pub struct PdLaw {
    /// k_p.
    k_p: gains::Matrix,
    /// k_d.
    k_d: gains::Matrix,
}

impl PdLaw {
    /// k_p e1 and k_d ė1, so that τ = −k_p e1 − k_d ė1 (for the law and for showing it).
    #[inline(always)]
    pub fn terms<const M: usize>(&self, e: &Errors<M>) -> ([f64; M], [f64; M]) {
        (self.k_p.apply(&e.e1), self.k_d.apply(&e.e1_dot))
    }
}

impl ControlLaw for PdLaw {
    #[inline(always)]
    fn input<const M: usize>(
        &self,
        e: &Errors<M>,
        _own: &[f64],
        _inbox: &Inbox<'_>,
        _z: &[f64],
        tau: &mut [f64; M],
        _z_dot: &mut [f64],
    ) {
        let (p, d) = self.terms(e);
        for k in 0..M {
            tau[k] = -p[k] - d[k];
        }
    }

    fn explain<const M: usize>(
        &self,
        e: &Errors<M>,
        own: &[f64],
        inbox: &Inbox<'_>,
        z: &[f64],
    ) -> Explanation {
        let mut tau = [0.0; M];
        self.input(e, own, inbox, z, &mut tau, &mut []);
        let (p, d) = self.terms(e);
        let m = self.k_p.dim();
        let mut s = Section::new("τ_i = −k_p e1_i − k_d ė1_i");
        s.gains = vec![
            Gain::diagonal_of("k_p", &self.k_p.row_major(), m),
            Gain::diagonal_of("k_d", &self.k_d.row_major(), m),
        ];
        // −p − d is (−p) + (−d) exactly, so the parts add up to `input`'s τ bit for bit.
        let neg = |v: [f64; M]| v.map(|x| -x);
        s.terms = vec![
            Term::new(
                Role::Part,
                "−k_p e1_i",
                "the proportional term",
                Quantity::Effort,
                neg(p),
            ),
            Term::new(
                Role::Part,
                "−k_d ė1_i",
                "the derivative term",
                Quantity::Effort,
                neg(d),
            ),
            Term::tau_total(&tau),
        ];
        Explanation {
            title: "PD baseline".into(),
            caveat: Some(
                "runs the PD baseline, not the paper's law: eqs. (8)–(9) do not apply; its own law is below."
                    .into(),
            ),
            sections: vec![s],
        }
    }

    fn guarantee(&self) -> Guarantee {
        let m = self.k_p.dim();
        let eig = |k: &gains::Matrix| gains::min_symmetric_eigenvalue(&k.row_major(), m);
        let (kp, kd) = (eig(&self.k_p), eig(&self.k_d));
        Guarantee {
            law: "pd",
            summary: "No theorem under this disturbance: PD on the neighbourhood error e1 contains disturbance-free point masses around static leaders, but with moving leaders and an unknown disturbance it leaves a steady containment error of order ‖d‖/λ_min(k_p). Nothing is claimed.".into(),
            conditions: vec![
                Condition {
                    name: "k_p positive definite".into(),
                    holds: Some(kp > 0.0),
                    value: Some(kp),
                    detail: format!("λ_min(k_p) = {kp:.4}"),
                },
                Condition {
                    name: "k_d positive definite".into(),
                    holds: Some(kd > 0.0),
                    value: Some(kd),
                    detail: format!("λ_min(k_d) = {kd:.4}"),
                },
                Condition {
                    name: "disturbance rejection".into(),
                    holds: Some(false),
                    value: None,
                    detail: "not guaranteed: PD has no term that cancels an unknown disturbance or the leaders' acceleration".into(),
                },
            ],
        }
    }
}
