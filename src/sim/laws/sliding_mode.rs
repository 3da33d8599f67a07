//! Sliding-mode baseline: τ_i = −k_s,i e2_i − β_i Sgn(e2_i), e2_i = ė1_i + α1_i e1_i.
//!
//! One hop, no internal state, nothing transmitted. Discontinuous: it rejects a bounded
//! disturbance when β exceeds its bound, and under a fixed step it chatters (τ switches sign at
//! the step rate), which the comparison's total-variation column measures.

use super::super::scenario::MatrixSpec;
use super::super::validate::Report;
use super::explain::{Explanation, Gain, Quantity, Role, Section, Term, e2_section};
use super::{Condition, ControlLaw, Errors, Guarantee, Inbox, gains, head, sgn};
use serde::{Deserialize, Serialize};

/// The sliding-mode gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlidingModeGains {
    /// k_s: positive-definite gain on e2 (a number, a diagonal or a full matrix).
    pub k_s: MatrixSpec,
    /// β: positive diagonal switching gain [N, N·m].
    pub beta: MatrixSpec,
    /// α1 > 0: weight of e1 in e2 = ė1 + α1 e1 [1/s].
    pub alpha1: f64,
}

/// The sliding-mode law as written in a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlidingModeSpec {
    /// Gains (required).
    pub gains: SlidingModeGains,
}

impl SlidingModeSpec {
    /// The tuned baseline of the `paper-vs-baselines` preset for dimension `m`.
    pub fn default_for_dim(m: usize) -> Self {
        Self {
            gains: SlidingModeGains {
                k_s: MatrixSpec::Diagonal(vec![150.0, 150.0, 150.0, 1.0, 5.0, 70.0]).truncated(m),
                beta: MatrixSpec::Diagonal(vec![20.0, 20.0, 20.0, 1.0, 1.0, 1.0]).truncated(m),
                alpha1: 0.2,
            },
        }
    }

    /// Gains that are matrices (a single number means c·I).
    pub const MATRIX_GAINS: &'static [&'static str] = &["k_s", "beta"];

    /// Slider range of a gain.
    pub fn gain_range(name: &str) -> std::ops::RangeInclusive<f64> {
        match name {
            "alpha1" => 0.01..=10.0,
            _ => 0.001..=1000.0,
        }
    }

    /// Check the gains for dimension `m` (errors under `{field}.gains.*`).
    pub fn compile(&self, r: &mut Report, field: &str, m: usize) -> Option<SlidingModeLaw> {
        let g = &self.gains;
        let f = |n: &str| format!("{field}.gains.{n}");
        let k_s = gains::positive_definite(r, &f("k_s"), &g.k_s, m);
        let beta = gains::positive_diagonal(r, &f("beta"), &g.beta, m);
        let a1 = gains::positive(r, &f("alpha1"), g.alpha1, "use a positive gain such as 0.2");
        let k_s = k_s?;
        Some(SlidingModeLaw {
            k_s: gains::Matrix::new(&k_s, m, gains::is_diagonal(&k_s, m)),
            beta: gains::Diagonal::new(&beta?),
            alpha1: a1?,
        })
    }
}

/// The sliding-mode law compiled for one follower.
#[derive(Clone, Debug, PartialEq)]
pub struct SlidingModeLaw {
    /// k_s.
    k_s: gains::Matrix,
    /// Diagonal of β.
    beta: gains::Diagonal,
    /// α1 [1/s].
    pub alpha1: f64,
}

impl SlidingModeLaw {
    /// e2, k_s e2 and β Sgn(e2), so that τ = −k_s e2 − β Sgn(e2) (for the law and for showing it).
    #[inline(always)]
    pub fn terms<const M: usize>(&self, e: &Errors<M>) -> ([f64; M], [f64; M], [f64; M]) {
        let mut e2 = [0.0; M];
        for k in 0..M {
            e2[k] = e.e1_dot[k] + self.alpha1 * e.e1[k];
        }
        let ks = self.k_s.apply(&e2);
        let beta = head::<M>(self.beta.as_slice());
        let mut switching = [0.0; M];
        for k in 0..M {
            switching[k] = beta[k] * sgn(e2[k]);
        }
        (e2, ks, switching)
    }
}

impl ControlLaw for SlidingModeLaw {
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
        let (_, ks, switching) = self.terms(e);
        for k in 0..M {
            tau[k] = -ks[k] - switching[k];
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
        let (e2, ks, switching) = self.terms(e);
        let m = self.k_s.dim();
        let mut s = Section::new("τ_i = −k_s e2_i − β Sgn(e2_i)");
        s.gains = vec![
            Gain::diagonal_of("k_s", &self.k_s.row_major(), m),
            Gain::diagonal("β", self.beta.as_slice()),
        ];
        // −a − b is (−a) + (−b) exactly, so the parts add up to `input`'s τ bit for bit.
        let neg = |v: [f64; M]| v.map(|x| -x);
        s.terms = vec![
            Term::new(
                Role::Part,
                "−k_s e2_i",
                "the linear term",
                Quantity::Effort,
                neg(ks),
            ),
            Term::new(
                Role::Part,
                "−β Sgn(e2_i)",
                "the switching term",
                Quantity::Effort,
                neg(switching),
            ),
            Term::tau_total(&tau),
        ];
        Explanation {
            title: "Sliding-mode baseline".into(),
            caveat: Some(
                "runs the sliding-mode baseline, not the paper's law: eqs. (8)–(9) do not apply; its own law is below."
                    .into(),
            ),
            sections: vec![e2_section(self.alpha1, e, &e2), s],
        }
    }

    fn guarantee(&self) -> Guarantee {
        let m = self.k_s.dim();
        let k_min = gains::min_symmetric_eigenvalue(&self.k_s.row_major(), m);
        let beta_min = self.beta.min();
        Guarantee {
            law: "sliding_mode",
            summary: "Classical sliding mode on e2: reaches e2 = 0 (and so the hull) if β exceeds the bound of the disturbance and model terms seen through the network, which the scenario does not give. Discontinuous: under a fixed step it chatters at the step rate.".into(),
            conditions: vec![
                Condition {
                    name: "k_s positive definite".into(),
                    holds: Some(k_min > 0.0),
                    value: Some(k_min),
                    detail: format!("λ_min(k_s) = {k_min:.4}"),
                },
                Condition {
                    name: "β above the disturbance bound".into(),
                    holds: None,
                    value: Some(beta_min),
                    detail: format!("needs λ_min(β) = {beta_min:.4} above the bound of d and of the unmodelled terms (not computable from the scenario)"),
                },
                Condition {
                    name: "continuous control".into(),
                    holds: Some(false),
                    value: None,
                    detail: "τ switches with Sgn(e2): expect chattering under a fixed step".into(),
                },
            ],
        }
    }
}
