//! The paper's continuous robust law, eqs. (8)–(9), and Theorem 1's conditions (17)–(18).
//!
//! Round 1: e2_i = ė1_i + α1_i e1_i; follower i transmits s_i = (k_s,i + I) e2_i and
//! p_i = α2_i s_i + χ_i Sgn(e2_i). Round 2: τ_i = Σ a_ij (s_j − s_i) − b_i s_i + ν_i (eq. 8) and
//! ν̇_i = Σ a_ij (p_j − p_i) − b_i p_i (eq. 9); ν_i is the law's internal state.

use super::super::scenario::MatrixSpec;
use super::super::validate::Report;
use super::explain::{
    Explanation, Gain, NeighbourSum, NeighbourTerm, Quantity, Role, Section, Sender, Term,
    e2_section,
};
use super::{Condition, ControlLaw, Errors, Guarantee, Inbox, gains, head, sgn};
use serde::{Deserialize, Serialize};

/// Initial value of the controller's internal state ν_i(0) (paper eq. 9: "user-specified").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Nu0Policy {
    /// ν_i(0) = 0 (the paper's literal reading; default).
    #[default]
    Zero,
    /// ν_i(0) chosen so that τ_i(0) = 0 (no initial control jump).
    ZeroTorque,
}

/// The gains of eqs. (8)–(9) for one follower.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSpec {
    /// k_s: constant positive-definite m×m feedback gain (paper: diag(150,150,150,1,5,70)).
    pub k_s: MatrixSpec,
    /// χ: constant diagonal positive-definite sign-term gain (paper: diag(50,50,50,0.1,0.2,0.2)).
    pub chi: MatrixSpec,
    /// α1 > 0: weight of e1 in e2 = ė1 + α1 e1 [1/s] (paper: 0.2).
    pub alpha1: f64,
    /// α2 > 0: weight of e2 in ν̇ [1/s] (paper: 0.1).
    pub alpha2: f64,
}

impl GainSpec {
    /// The paper's gains (§6), identical for every follower (for m < 6 the first m entries are used).
    pub fn paper() -> Self {
        Self {
            k_s: MatrixSpec::Diagonal(vec![150.0, 150.0, 150.0, 1.0, 5.0, 70.0]),
            chi: MatrixSpec::Diagonal(vec![50.0, 50.0, 50.0, 0.1, 0.2, 0.2]),
            alpha1: 0.2,
            alpha2: 0.1,
        }
    }

    /// The paper's gains truncated to the first `m` coordinates.
    pub fn paper_for_dim(m: usize) -> Self {
        let p = Self::paper();
        Self {
            k_s: p.k_s.truncated(m),
            chi: p.chi.truncated(m),
            ..p
        }
    }
}

impl Default for GainSpec {
    fn default() -> Self {
        Self::paper()
    }
}

/// The paper's law as written in a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaperSpec {
    /// ν(0) policy (default: zero).
    pub nu0: Nu0Policy,
    /// Gains (default: the paper's).
    pub gains: GainSpec,
}

impl Default for PaperSpec {
    fn default() -> Self {
        Self {
            nu0: Nu0Policy::Zero,
            gains: GainSpec::paper(),
        }
    }
}

impl PaperSpec {
    /// The paper's gains for dimension `m`, ν(0) = 0.
    pub fn default_for_dim(m: usize) -> Self {
        Self {
            nu0: Nu0Policy::Zero,
            gains: GainSpec::paper_for_dim(m),
        }
    }

    /// Gains that are matrices (a single number means c·I).
    pub const MATRIX_GAINS: &'static [&'static str] = &["k_s", "chi"];

    /// Slider range of a gain [its unit].
    pub fn gain_range(name: &str) -> std::ops::RangeInclusive<f64> {
        match name {
            "k_s" => 0.01..=1000.0,
            "chi" => 0.001..=500.0,
            _ => 0.01..=10.0,
        }
    }

    /// Check the gains for dimension `m` (errors under `{field}.gains.*`).
    pub fn compile(&self, r: &mut Report, field: &str, m: usize) -> Option<PaperLaw> {
        let g = &self.gains;
        let f = |n: &str| format!("{field}.gains.{n}");
        let k_s = gains::positive_definite(r, &f("k_s"), &g.k_s, m);
        let chi = gains::positive_diagonal(r, &f("chi"), &g.chi, m);
        let hint = "use a positive gain (the paper's Theorem 1 asks for > 0.5)";
        let a1 = gains::positive(r, &f("alpha1"), g.alpha1, hint);
        let a2 = gains::positive(r, &f("alpha2"), g.alpha2, hint);
        Some(PaperLaw::new(&k_s?, &chi?, a1?, a2?, self.nu0))
    }
}

/// The paper's law compiled for one follower.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperLaw {
    /// k_s + I.
    ks_plus_identity: gains::Matrix,
    /// Diagonal of χ.
    chi: gains::Diagonal,
    /// α1 [1/s].
    pub alpha1: f64,
    /// α2 [1/s].
    pub alpha2: f64,
    /// ν(0) policy.
    pub nu0: Nu0Policy,
}

impl PaperLaw {
    /// From a row-major k_s (m×m), the diagonal of χ and α1, α2 (already validated).
    pub fn new(k_s: &[f64], chi: &[f64], alpha1: f64, alpha2: f64, nu0: Nu0Policy) -> Self {
        let m = chi.len();
        let mut ks_plus_identity = k_s.to_vec();
        ks_plus_identity.resize(m * m, 0.0);
        for k in 0..m {
            ks_plus_identity[k * m + k] += 1.0;
        }
        let diagonal = gains::is_diagonal(&ks_plus_identity, m);
        Self {
            ks_plus_identity: gains::Matrix::new(&ks_plus_identity, m, diagonal),
            chi: gains::Diagonal::new(chi),
            alpha1,
            alpha2,
            nu0,
        }
    }

    /// k_s + I, row-major m×m.
    pub fn ks_plus_identity(&self) -> Vec<f64> {
        self.ks_plus_identity.row_major()
    }

    /// The diagonal of χ.
    pub fn chi(&self) -> &[f64] {
        self.chi.as_slice()
    }

    /// The k_s matrix itself (row-major), i.e. `ks_plus_identity − I`.
    pub fn k_s(&self) -> Vec<f64> {
        let m = self.ks_plus_identity.dim();
        let mut k = self.ks_plus_identity.row_major();
        for i in 0..m {
            k[i * m + i] -= 1.0;
        }
        k
    }

    /// e2, s and p of round 1 (for the law itself and for showing the equations).
    #[inline(always)]
    pub fn round1<const M: usize>(&self, e: &Errors<M>) -> ([f64; M], [f64; M], [f64; M]) {
        let mut e2 = [0.0; M];
        for k in 0..M {
            e2[k] = e.e1_dot[k] + self.alpha1 * e.e1[k];
        }
        let s = self.ks_plus_identity.apply(&e2);
        let chi = head::<M>(self.chi.as_slice());
        let mut p = [0.0; M];
        for k in 0..M {
            p[k] = self.alpha2 * s[k] + chi[k] * sgn(e2[k]);
        }
        (e2, s, p)
    }
}

impl ControlLaw for PaperLaw {
    fn internal_dim(&self, m: usize) -> usize {
        m
    }

    fn message_dim(&self, m: usize) -> usize {
        2 * m
    }

    #[inline(always)]
    fn transmit<const M: usize>(&self, e: &Errors<M>, message: &mut [f64]) {
        let (_, s, p) = self.round1(e);
        if let Some(out) = message.get_mut(..2 * M) {
            out[..M].copy_from_slice(&s);
            out[M..].copy_from_slice(&p);
        }
    }

    #[inline(always)]
    fn input<const M: usize>(
        &self,
        _e: &Errors<M>,
        own: &[f64],
        inbox: &Inbox<'_>,
        z: &[f64],
        tau: &mut [f64; M],
        z_dot: &mut [f64],
    ) {
        let (si, pi) = (head::<M>(own), head::<M>(own.get(M..).unwrap_or(&[])));
        let nui = head::<M>(z);
        let bi = inbox.b;
        let mut nud = [0.0; M];
        for k in 0..M {
            tau[k] = -bi * si[k] + nui[k];
            nud[k] = -bi * pi[k];
        }
        inbox.for_each_heard_pair::<M>(|w, sj, pj| {
            for k in 0..M {
                tau[k] += w * (sj[k] - si[k]);
                nud[k] += w * (pj[k] - pi[k]);
            }
        });
        if let Some(out) = z_dot.get_mut(..M) {
            out.copy_from_slice(&nud);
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
        let mut nu_dot = vec![0.0; self.internal_dim(M)];
        self.input(e, own, inbox, z, &mut tau, &mut nu_dot);
        let (e2, _, _) = self.round1(e);
        // The terms of `input`'s sums, with its arithmetic, in its order.
        let (si, pi) = (head::<M>(own), head::<M>(own.get(M..).unwrap_or(&[])));
        let b = inbox.b;
        let (mut s_rows, mut p_rows) = (Vec::new(), Vec::new());
        inbox.for_each_heard(|w, msg| {
            let from = Sender::Follower(s_rows.len());
            let (sj, pj) = (head::<M>(msg), head::<M>(msg.get(M..).unwrap_or(&[])));
            s_rows.push(NeighbourTerm {
                from,
                weight: w,
                received: sj.to_vec(),
                term: (0..M).map(|k| w * (sj[k] - si[k])).collect(),
            });
            p_rows.push(NeighbourTerm {
                from,
                weight: w,
                received: pj.to_vec(),
                term: (0..M).map(|k| w * (pj[k] - pi[k])).collect(),
            });
        });
        let m = self.chi.as_slice().len();
        let mut sent = Section::new(
            "Transmitted: s_i = (k_s,i + I) e2_i   and   p_i = α2 s_i + χ_i Sgn(e2_i)",
        );
        sent.gains = vec![
            Gain::scalar("α2", self.alpha2),
            Gain::diagonal_of("k_s", &self.k_s(), m),
            Gain::diagonal("χ", self.chi.as_slice()),
        ];
        sent.terms = vec![
            Term::new(
                Role::Given,
                "s_i",
                "sent to the neighbours' (8)",
                Quantity::Effort,
                si,
            ),
            Term::new(
                Role::Given,
                "p_i",
                "sent to the neighbours' (9)",
                Quantity::EffortRate,
                pi,
            ),
        ];
        let mut eq8 = Section::new(
            "(8)  τ_i = Σ_j a_ij (s_j − s_i) − b_i s_i + ν_i   (follower neighbours j)",
        );
        eq8.number = Some("(8)");
        eq8.neighbours = Some(NeighbourSum {
            received_header: "s_j (received)".into(),
            term_header: "a_ij (s_j − s_i)".into(),
            quantity: Quantity::Effort,
            rows: s_rows,
        });
        let leaders = |v: &[f64; M]| (0..M).map(|k| -b * v[k]).collect::<Vec<f64>>();
        eq8.terms = vec![
            Term::new(
                Role::Part,
                "−b_i s_i",
                "the leaders' term, b_i = Σ_l a_il",
                Quantity::Effort,
                leaders(&si),
            )
            .weighted(b),
            Term::new(
                Role::Part,
                "ν_i",
                "the law's integrated state (eq. 9)",
                Quantity::Effort,
                head::<M>(z),
            ),
            Term::tau_total(&tau),
        ];
        let mut eq9 = Section::new("(9)  ν̇_i = Σ_j a_ij (p_j − p_i) − b_i p_i");
        eq9.number = Some("(9)");
        eq9.notes.push(
            "a_ij (p_j − p_i) = a_ij((k_s,j+I)α2_j e2_j − (k_s,i+I)α2_i e2_i) + a_ij(χ_j Sgn(e2_j) − χ_i Sgn(e2_i)), the paper's two sums; ν_i is the integral of ν̇_i."
                .into(),
        );
        eq9.neighbours = Some(NeighbourSum {
            received_header: "p_j (received)".into(),
            term_header: "a_ij (p_j − p_i)".into(),
            quantity: Quantity::EffortRate,
            rows: p_rows,
        });
        eq9.terms = vec![
            Term::new(
                Role::Part,
                "−b_i p_i",
                "the leaders' term, b_i = Σ_l a_il",
                Quantity::EffortRate,
                leaders(&pi),
            )
            .weighted(b),
            Term::new(
                Role::Total,
                "ν̇_i",
                "the rate of the law's state",
                Quantity::EffortRate,
                nu_dot,
            )
            .named("nu_dot_i"),
        ];
        Explanation {
            title: "The paper's law, eqs. (8)–(9)".into(),
            caveat: None,
            sections: vec![e2_section(self.alpha1, e, &e2), sent, eq8, eq9],
        }
    }

    fn initial_internal(&self, tau_at_zero: &[f64], z: &mut [f64]) {
        match self.nu0 {
            Nu0Policy::Zero => z.fill(0.0),
            Nu0Policy::ZeroTorque => z.iter_mut().zip(tau_at_zero).for_each(|(z, t)| *z = -t),
        }
    }

    fn guarantee(&self) -> Guarantee {
        let m = self.ks_plus_identity.dim();
        let k_min = gains::min_symmetric_eigenvalue(&self.k_s(), m);
        let chi_min = self.chi.min();
        let half = |name: &str, v: f64| Condition {
            name: format!("(17) {name} > ½"),
            holds: Some(v > 0.5),
            value: Some(v),
            detail: format!("{name} = {v:.3}"),
        };
        Guarantee {
            law: "paper",
            summary: "Proved in the paper: every follower converges to the leaders' convex hull (e1 → 0, semi-global asymptotic) under Assumptions 1–5, (17), (18) and a k_s large enough for the initial conditions (semi-global); proved for undirected follower graphs. The conditions are sufficient, not necessary: the paper's own gains break (17) and still converge.".into(),
            conditions: vec![
                half("α1", self.alpha1),
                half("α2", self.alpha2),
                Condition {
                    name: "k_s positive definite".into(),
                    holds: Some(k_min > 0.0),
                    value: Some(k_min),
                    detail: format!("λ_min = {k_min:.4}"),
                },
                Condition {
                    name: "χ positive definite".into(),
                    holds: Some(chi_min > 0.0),
                    value: Some(chi_min),
                    detail: format!("λ_min = {chi_min:.4}"),
                },
                Condition {
                    name: "(18)".into(),
                    holds: None,
                    value: Some(chi_min),
                    detail: format!("needs ‖Δa‖∞ + ‖Δb‖∞ / α2 < λ_min(χ), i.e. ‖Δa‖∞ + ‖Δb‖∞/{:.3} < {chi_min:.4} (Δa, Δb bound N_d and its time derivative, which depend on the unknown model and disturbance: not computable from the scenario)", self.alpha2),
                },
            ],
        }
    }
}
