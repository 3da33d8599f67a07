//! A law's evaluation for one follower written out as plain data: equations as text, named
//! m-vectors and the rows of its sums over neighbours.
//!
//! Each law fills an [`Explanation`] in next to its `input` ([`super::ControlLaw::explain`]),
//! with the same functions, so its totals are the controller's bits. Whoever draws it (the app's
//! Equations tab) needs no knowledge of the law: a [`Section`] is one equation and its table, and
//! the table's rows are drawn in a fixed order — the [`Role::Given`] terms, the neighbour rows,
//! the [`Role::Part`] terms, then the [`Role::Total`] — and the neighbour rows and parts add up
//! to the total.

use super::Errors;

/// What a vector measures; with its coordinate (linear or angular) this gives the unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// q, e1: m or rad.
    Configuration,
    /// q̇, ė1, e2: m/s or rad/s.
    Rate,
    /// τ and its terms (s, ν): N or N·m.
    Effort,
    /// ν̇ and its terms (p): N/s or N·m/s.
    EffortRate,
}

/// How a row enters its table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Shown for reference, not added (an input such as q_i, or a transmitted signal).
    Given,
    /// One addend of the table's total.
    Part,
    /// The table's sum: its parts and neighbour terms add up to it.
    Total,
}

/// A named m-vector of follower i's own: one row of a table.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// As written in the equation, e.g. "−b_i s_i".
    pub symbol: String,
    /// What it is, in words (a tooltip), e.g. "the leaders' term of τ_i".
    pub meaning: String,
    /// What its numbers measure.
    pub quantity: Quantity,
    /// How it enters the table.
    pub role: Role,
    /// A weight shown with it in the a_ij column (b_i for the leaders' term), if any.
    pub weight: Option<f64>,
    /// Its m values.
    pub values: Vec<f64>,
    /// An ASCII name for accessibility and tests, e.g. "tau_i" (`None`: none).
    pub id: Option<&'static str>,
}

impl Term {
    /// τ_i, the commanded input, as the total of a law's last table.
    pub fn tau_total(tau: &[f64]) -> Self {
        Self::new(
            Role::Total,
            "τ_i",
            "the commanded input",
            Quantity::Effort,
            tau,
        )
        .named("tau_i")
    }

    /// A row of `role` with no weight and no id.
    pub fn new(
        role: Role,
        symbol: &str,
        meaning: &str,
        quantity: Quantity,
        values: impl Into<Vec<f64>>,
    ) -> Self {
        Self {
            symbol: symbol.to_owned(),
            meaning: meaning.to_owned(),
            quantity,
            role,
            weight: None,
            values: values.into(),
            id: None,
        }
    }

    /// The same row with weight `w` shown in the a_ij column.
    pub fn weighted(mut self, w: f64) -> Self {
        self.weight = Some(w);
        self
    }

    /// The same row named `id` for accessibility and tests.
    pub fn named(mut self, id: &'static str) -> Self {
        self.id = Some(id);
        self
    }
}

/// Which of follower i's arcs a neighbour row comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sender {
    /// The k-th follower neighbour, in the graph's row order (the order of the inbox).
    Follower(usize),
    /// The k-th leader neighbour, sorted by leader.
    Leader(usize),
}

/// One neighbour's term of a sum over neighbours, e.g. a_ij (s_j − s_i).
#[derive(Clone, Debug, PartialEq)]
pub struct NeighbourTerm {
    /// The arc it arrived on.
    pub from: Sender,
    /// a_ij (0 while a schedule switches the edge off).
    pub weight: f64,
    /// The neighbour's value as received, e.g. s_j (m numbers).
    pub received: Vec<f64>,
    /// Its term of the sum (m numbers).
    pub term: Vec<f64>,
}

/// A sum over neighbours: one row per arc, with its columns' titles.
#[derive(Clone, Debug, PartialEq)]
pub struct NeighbourSum {
    /// Title of the received values' column, e.g. "s_j (received)".
    pub received_header: String,
    /// Title of the terms' column, e.g. "a_ij (s_j − s_i)".
    pub term_header: String,
    /// What both columns measure.
    pub quantity: Quantity,
    /// One row per arc, in arc order.
    pub rows: Vec<NeighbourTerm>,
}

/// A gain named in an equation, with its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Gain {
    /// E.g. "α1", "diag k_s".
    pub symbol: String,
    /// One number, or one per coordinate (`Vec` of m).
    pub values: GainValues,
    /// A remark shown after the values, e.g. that a matrix is not diagonal.
    pub note: Option<String>,
}

/// A gain's numbers.
#[derive(Clone, Debug, PartialEq)]
pub enum GainValues {
    /// A scalar gain.
    Scalar(f64),
    /// One number per coordinate (a diagonal).
    PerCoordinate(Vec<f64>),
}

impl Gain {
    /// A scalar gain.
    pub fn scalar(symbol: &str, v: f64) -> Self {
        Self {
            symbol: symbol.to_owned(),
            values: GainValues::Scalar(v),
            note: None,
        }
    }

    /// A diagonal gain given by its entries.
    pub fn diagonal(symbol: &str, d: &[f64]) -> Self {
        Self {
            symbol: symbol.to_owned(),
            values: GainValues::PerCoordinate(d.to_vec()),
            note: None,
        }
    }

    /// "diag k" of a row-major m×m matrix `k`, noting when it is not diagonal.
    pub fn diagonal_of(symbol: &str, k: &[f64], m: usize) -> Self {
        let d: Vec<f64> = (0..m)
            .map(|c| k.get(c * m + c).copied().unwrap_or(f64::NAN))
            .collect();
        let full =
            (0..m).any(|r| (0..m).any(|c| r != c && k.get(r * m + c).is_some_and(|x| *x != 0.0)));
        Self {
            symbol: format!("diag {symbol}"),
            values: GainValues::PerCoordinate(d),
            note: full.then(|| "not diagonal: the product mixes coordinates".to_owned()),
        }
    }
}

/// One equation and its table.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// The equation, e.g. "(8)  τ_i = Σ_j a_ij (s_j − s_i) − b_i s_i + ν_i".
    pub equation: String,
    /// Its number in the paper, e.g. "(8)": neighbour rows are then named "(8) neighbour F2".
    pub number: Option<&'static str>,
    /// The gains it names, shown after it.
    pub gains: Vec<Gain>,
    /// Remarks shown under it.
    pub notes: Vec<String>,
    /// Its sum over neighbours, if any.
    pub neighbours: Option<NeighbourSum>,
    /// Follower i's own rows (drawn by role: given, then after the neighbour rows parts and total).
    pub terms: Vec<Term>,
}

impl Section {
    /// An equation with no gains, notes, neighbour rows or terms yet.
    pub fn new(equation: &str) -> Self {
        Self {
            equation: equation.to_owned(),
            number: None,
            gains: Vec::new(),
            notes: Vec::new(),
            neighbours: None,
            terms: Vec::new(),
        }
    }

    /// Its total, if it has one.
    pub fn total(&self) -> Option<&Term> {
        self.terms.iter().find(|t| t.role == Role::Total)
    }
}

/// A law's evaluation for one follower, as the Equations tab draws it.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    /// Which law and equations, e.g. "The paper's law, eqs. (8)–(9)".
    pub title: String,
    /// A caution about the law, shown after the follower's name in the assumption colour, e.g.
    /// "runs the PD baseline, not the paper's law: …" (`None`: none).
    pub caveat: Option<String>,
    /// Its equations, in order.
    pub sections: Vec<Section>,
}

impl Explanation {
    /// A law that does not write out its terms: τ_i alone.
    pub fn tau_only(tau: &[f64]) -> Self {
        let mut s = Section::new("τ_i");
        s.terms.push(Term::tau_total(tau));
        Self {
            title: "The follower's law".into(),
            caveat: Some("runs a law that does not write out its terms: only τ_i is shown.".into()),
            sections: vec![s],
        }
    }

    /// The total named `id` in any section (e.g. "tau_i").
    pub fn total(&self, id: &str) -> Option<&Term> {
        self.sections
            .iter()
            .filter_map(Section::total)
            .find(|t| t.id == Some(id))
    }
}

/// The table of e2_i = ė1_i + α1 e1_i (eq. 5 per follower) for a law built on e2: ė1_i and α1 e1_i add up to
/// the law's own `e2` (computed as `e1_dot + alpha1 * e1`, coordinate by coordinate).
pub fn e2_section<const M: usize>(alpha1: f64, e: &Errors<M>, e2: &[f64; M]) -> Section {
    let mut s = Section::new("e2_i = ė1_i + α1 e1_i");
    s.gains.push(Gain::scalar("α1", alpha1));
    let alpha1_e1: Vec<f64> = e.e1.iter().map(|x| alpha1 * x).collect();
    s.terms = vec![
        Term::new(
            Role::Part,
            "ė1_i",
            "eq. (3) over velocities",
            Quantity::Rate,
            e.e1_dot,
        ),
        Term::new(
            Role::Part,
            "α1 e1_i",
            "the weighted error",
            Quantity::Rate,
            alpha1_e1,
        ),
        Term::new(
            Role::Total,
            "e2_i",
            "the auxiliary error",
            Quantity::Rate,
            *e2,
        )
        .named("e2_i"),
    ];
    s
}
