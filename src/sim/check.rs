//! The report behind `containment check` and the app's gain panel: L_B's spectrum, Lemma 1's
//! weights, the paper's assumptions, and Theorem 1's sufficient gain conditions (17)–(18).
//! The conditions are shown, never enforced: the paper's own gains break (17) and still converge.

use super::laws::Guarantee;
use super::models::Model;
use super::scenario::{DisturbanceSpec, Scenario};
use super::validate::{self, Issue};
use serde::Serialize;

/// Above this many followers the dense eigen-decomposition of L_B is skipped.
const EIGEN_LIMIT: usize = 2000;

/// What one follower's law guarantees and the conditions it states (Theorem 1's (17)–(18) for
/// the paper's law; the baselines say what they do not guarantee).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GainConditions {
    /// Follower name.
    pub follower: String,
    /// The law and its conditions.
    #[serde(flatten)]
    pub guarantee: Guarantee,
}

/// One of the paper's assumptions, as it applies to this scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AssumptionCheck {
    /// "Assumption 1" … "Assumption 5".
    pub name: String,
    /// Whether it holds (`None`: cannot be decided from the scenario).
    pub holds: Option<bool>,
    /// Why.
    pub detail: String,
}

/// Everything `containment check` prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    /// No errors.
    pub valid: bool,
    /// Validation errors.
    pub errors: Vec<Issue>,
    /// Validation warnings.
    pub warnings: Vec<Issue>,
    /// Eigenvalues of L_B, ascending (all positive ⇔ L_B positive definite); for a directed graph
    /// their real parts (see `lb_eigenvalues_complex`); empty when invalid or too large.
    pub lb_eigenvalues: Vec<f64>,
    /// Whether the follower graph has one-way edges (L_B not symmetric). Theorem 1 is proved for
    /// undirected follower graphs only, so for a directed one its guarantee is not claimed.
    pub directed: bool,
    /// Eigenvalues of L_B as `[re, im]`, sorted by real part (complex in general for a directed graph).
    pub lb_eigenvalues_complex: Vec<[f64; 2]>,
    /// The smallest real part of L_B's eigenvalues (> 0 under Assumption 5).
    pub lb_min_real_part: Option<f64>,
    /// What Theorem 1 says about this graph, in one sentence.
    pub theorem_scope: String,
    /// Lemma 1 weights W (F rows of L).
    pub equilibrium_weights: Vec<Vec<f64>>,
    /// Per follower: its law, what it guarantees, and the conditions (17)/(18) for the paper's law.
    pub gain_conditions: Vec<GainConditions>,
    /// The paper's Assumptions 1–5.
    pub assumptions: Vec<AssumptionCheck>,
    /// Statements in the scenario that are assumed rather than taken from the paper.
    pub assumed: Vec<String>,
}

/// Build the report for a scenario.
pub fn check(s: &Scenario) -> CheckReport {
    let compiled = validate::compile(s);
    let mut report = CheckReport {
        valid: compiled.is_ok(),
        errors: Vec::new(),
        warnings: Vec::new(),
        lb_eigenvalues: Vec::new(),
        directed: false,
        lb_eigenvalues_complex: Vec::new(),
        lb_min_real_part: None,
        theorem_scope: String::new(),
        equilibrium_weights: Vec::new(),
        gain_conditions: Vec::new(),
        assumptions: Vec::new(),
        assumed: s.assumed.clone(),
    };
    let c = match compiled {
        Ok(c) => c,
        Err(r) => {
            report.errors = r.errors;
            report.warnings = r.warnings;
            return report;
        }
    };
    report.warnings = c.warnings.clone();
    let complex = c
        .topology
        .lb_eigenvalues_complex(EIGEN_LIMIT)
        .unwrap_or_default();
    report.lb_eigenvalues = complex.iter().map(|&(re, _)| re).collect();
    report.lb_min_real_part = report.lb_eigenvalues.iter().copied().reduce(f64::min);
    report.lb_eigenvalues_complex = complex.iter().map(|&(re, im)| [re, im]).collect();
    report.directed = c.topology.is_directed();
    report.theorem_scope = if report.directed {
        "the follower graph is directed: Theorem 1 is proved for undirected follower graphs only, so its guarantee is not claimed here; Lemma 1's equilibria still lie in the leaders' hull because every follower is reachable from a leader".into()
    } else {
        "the follower graph is undirected: Theorem 1 applies under its assumptions and gain conditions".into()
    };
    let w = &c.equilibrium_weights;
    report.equilibrium_weights = (0..w.nrows())
        .map(|i| w.row(i).iter().copied().collect())
        .collect();
    for (i, law) in c.laws.iter().enumerate() {
        report.gain_conditions.push(GainConditions {
            follower: s
                .followers
                .get(i)
                .map(|f| f.name.clone())
                .unwrap_or_default(),
            guarantee: law.guarantee(),
        });
    }
    report.assumptions = assumptions(s, &c);
    report
}

fn assumptions(s: &Scenario, c: &validate::Compiled) -> Vec<AssumptionCheck> {
    let m = c.dim;
    let mut spd_everywhere = true;
    for (i, model) in c.models.iter().enumerate() {
        let q = &c.q0[i * m..(i + 1) * m];
        let qd = &c.qd0[i * m..(i + 1) * m];
        let ok = model.el_terms(q, qd).ok().is_some_and(|t| {
            let sym = (&t.m + t.m.transpose()) * 0.5;
            (&t.m - t.m.transpose()).amax() < 1e-9 * t.m.amax().max(1.0) && sym.cholesky().is_some()
        });
        spd_everywhere &= ok;
    }
    let auv = c.models.iter().any(|m| matches!(m, Model::Auv(_)));
    let unbounded: Vec<&str> = c
        .leaders
        .iter()
        .zip(&s.leaders)
        .filter(|(t, _)| !t.is_bounded())
        .map(|(_, l)| l.name.as_str())
        .collect();
    let smooth = !matches!(s.disturbance, DisturbanceSpec::Paper { .. });
    vec![
        AssumptionCheck {
            name: "Assumption 1".into(),
            holds: Some(spd_everywhere),
            detail: if auv {
                "M(q) symmetric positive definite: checked at q(0); for the AUV M* = J⁻ᵀMJ⁻¹ is bounded only away from pitch ±90°".into()
            } else {
                "M(q) symmetric positive definite with bounds: checked at q(0) (holds everywhere for these models)".into()
            },
        },
        AssumptionCheck {
            name: "Assumption 2".into(),
            holds: Some(true),
            detail: "M, C, H, G are smooth for these models (the AUV's quadratic drag |ν|ν is C¹, not C²: a mild violation)".into(),
        },
        AssumptionCheck {
            name: "Assumption 3".into(),
            holds: Some(smooth),
            detail: if smooth {
                "the disturbance is smooth with bounded derivatives".into()
            } else {
                "the paper's random heave term is redrawn every step: not smooth, so Assumption 3 fails (the paper uses it anyway)".into()
            },
        },
        AssumptionCheck {
            name: "Assumption 4".into(),
            holds: Some(unbounded.is_empty()),
            detail: if unbounded.is_empty() {
                "leader trajectories are smooth and bounded with bounded derivatives".into()
            } else {
                format!("leaders {} drift at constant velocity, so q_l is unbounded as t → ∞ (q̇_l, q̈_l stay bounded); fine on a finite horizon", unbounded.join(", "))
            },
        },
        AssumptionCheck {
            name: "Assumption 5".into(),
            holds: Some(true),
            detail: format!("every follower has a directed path from a leader ({} follower component(s))", c.topology.follower_components().len()),
        },
        AssumptionCheck {
            name: "Undirected follower graph (Theorem 1)".into(),
            holds: Some(!c.topology.is_directed()),
            detail: if c.topology.is_directed() {
                "the follower graph has one-way edges: Theorem 1 is proved for undirected follower graphs only (its analysis needs L_B positive definite), so its guarantee is not claimed here".into()
            } else {
                "the follower graph is undirected, as Theorem 1 requires".into()
            },
        },
    ]
}
