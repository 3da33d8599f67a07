//! Control laws as parts: the paper's law (eqs. 8–9) and the baselines it is compared with.
//!
//! Every law sees one hop only and runs in the controller's two rounds ([`crate::sim::controller`]):
//! 1. from its own and its neighbours' states the network forms e1_i (eq. 3) and ė1_i; the law
//!    turns them into what follower i transmits ([`ControlLaw::transmit`]);
//! 2. from its own message, its follower neighbours' messages and its internal state z_i the law
//!    forms τ_i and ż_i ([`ControlLaw::input`]).
//!
//! A law is one file here (a serde spec, its compiled form implementing [`ControlLaw`], and the
//! sufficient conditions it can state) plus one line in the [`laws!`] list below; nothing else in
//! the tree names it. In a scenario a law is `controller = { kind = "paper", … }` (the kind defaults
//! to "paper", so older files still read), optionally per follower (`followers[i].controller`), and
//! `followers[i].gains` overrides single gains of whichever law that follower runs.

// Index loops over the m coordinates mirror the equations; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

pub mod explain;
pub mod paper;
pub mod pd;
pub mod sliding_mode;

pub use explain::Explanation;

use super::validate::Report;
use serde::{Deserialize, Serialize};

/// Follower i's errors after round 1 (eqs. 3–4), each an m-vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Errors<const M: usize> {
    /// e1_i = Σ_j a_ij (q_i − q_j) + Σ_l a_il (q_i − q_l).
    pub e1: [f64; M],
    /// ė1_i, the same sums over velocities.
    pub e1_dot: [f64; M],
}

/// What follower i receives in round 2: its follower neighbours' messages and its leader weight.
#[derive(Clone, Copy, Debug)]
pub struct Inbox<'a> {
    /// `(j, a_ij)` for each follower neighbour j.
    pub neighbours: &'a [(usize, f64)],
    /// Every follower's message, `stride` numbers each (a law reads only its neighbours').
    pub messages: &'a [f64],
    /// Numbers per follower in `messages`.
    pub stride: usize,
    /// b_i = Σ_l a_il, the total weight of the leaders it hears.
    pub b: f64,
    /// Through channels that delay, drop or sample: the message each neighbour's arc delivered,
    /// `stride` numbers per entry of `neighbours` (`None`: instant, read `messages`).
    pub received: Option<&'a [f64]>,
}

impl<'a> Inbox<'a> {
    /// Follower j's message as it transmits it now (empty if out of range).
    #[inline(always)]
    pub fn message(&self, j: usize) -> &'a [f64] {
        self.messages
            .get(j * self.stride..(j + 1) * self.stride)
            .unwrap_or(&[])
    }

    /// Call `f(a_ij, u_j, v_j)` for each follower neighbour j in order, where `u_j` and `v_j`
    /// are the first two m-vectors of the message as follower i receives it (zeros where the
    /// message is shorter than 2m). The same values as [`Self::for_each_heard`] and
    /// [`head`], read with one bounds check per neighbour.
    #[inline(always)]
    pub fn for_each_heard_pair<const M: usize>(
        &self,
        mut f: impl FnMut(f64, &[f64; M], &[f64; M]),
    ) {
        let s = self.stride;
        // Messages of at least two m-vectors (every paper-law network) are read as exactly those
        // two, with one bounds check; shorter ones are padded with zeros as `head` pads them.
        let len = if s >= 2 * M { 2 * M } else { s };
        for (k, &(j, w)) in self.neighbours.iter().enumerate() {
            let msg = match self.received {
                None => self.messages.get(j * s..j * s + len),
                Some(r) => r.get(k * s..k * s + len),
            };
            let (u, v) = if s >= 2 * M {
                first_two::<M>(msg)
            } else {
                let msg = msg.unwrap_or(&[]);
                (head::<M>(msg), head::<M>(msg.get(M..).unwrap_or(&[])))
            };
            f(w, &u, &v);
        }
    }

    /// Call `f(a_ij, message)` for each follower neighbour j in order, with the message as
    /// follower i receives it (the instant/channel choice made once, outside the loop).
    #[inline(always)]
    pub fn for_each_heard(&self, mut f: impl FnMut(f64, &'a [f64])) {
        let s = self.stride;
        match self.received {
            None => {
                for &(j, w) in self.neighbours {
                    f(w, self.message(j));
                }
            }
            Some(r) => {
                for (k, &(_, w)) in self.neighbours.iter().enumerate() {
                    f(w, r.get(k * s..(k + 1) * s).unwrap_or(&[]));
                }
            }
        }
    }
}

/// One condition a law states about its gains (shown in `check` and the app, never enforced).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Condition {
    /// Short statement, e.g. "(17) α1 > ½".
    pub name: String,
    /// Whether it holds (`None`: it cannot be decided from the scenario).
    pub holds: Option<bool>,
    /// The number it was judged by, if any (e.g. α1, or λ_min(k_s)).
    pub value: Option<f64>,
    /// What it means or needs.
    pub detail: String,
}

/// What a law guarantees, for one follower's gains.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Guarantee {
    /// The law's kind ("paper", "pd", …).
    pub law: &'static str,
    /// One or two sentences: what is proved, and what is not.
    pub summary: String,
    /// The conditions, in the order they are shown.
    pub conditions: Vec<Condition>,
}

/// A control law compiled for one follower.
pub trait ControlLaw {
    /// Internal states per follower (the paper's ν: m; default 0, a static law).
    fn internal_dim(&self, m: usize) -> usize {
        let _ = m;
        0
    }
    /// Numbers follower i transmits to its follower neighbours per evaluation (default 0: a law
    /// that reads only its own errors).
    fn message_dim(&self, m: usize) -> usize {
        let _ = m;
        0
    }
    /// Round 1: what follower i transmits (`message`: `message_dim(M)` numbers; default nothing).
    fn transmit<const M: usize>(&self, e: &Errors<M>, message: &mut [f64]) {
        let _ = (e, message);
    }
    /// Round 2: τ_i and ż_i from its errors, its own message, its inbox and its internal state `z`.
    fn input<const M: usize>(
        &self,
        e: &Errors<M>,
        own: &[f64],
        inbox: &Inbox<'_>,
        z: &[f64],
        tau: &mut [f64; M],
        z_dot: &mut [f64],
    );
    /// z_i(0), given τ_i evaluated with z_i = 0 (default: z_i(0) = 0).
    fn initial_internal(&self, tau_at_zero: &[f64], z: &mut [f64]) {
        let _ = tau_at_zero;
        z.fill(0.0);
    }
    /// What the law guarantees with these gains.
    fn guarantee(&self) -> Guarantee;
    /// Round 2 written out for showing: the equations and their terms, with the numbers of
    /// [`Self::input`] on the same arguments (its totals are `input`'s bits). Default: τ_i alone,
    /// saying the law does not write out its terms.
    fn explain<const M: usize>(
        &self,
        e: &Errors<M>,
        own: &[f64],
        inbox: &Inbox<'_>,
        z: &[f64],
    ) -> Explanation {
        let mut tau = [0.0; M];
        let mut z_dot = vec![0.0; self.internal_dim(M)];
        self.input(e, own, inbox, z, &mut tau, &mut z_dot);
        Explanation::tau_only(&tau)
    }
}

/// The law a follower's message buffer must come from for a law that reads messages: a law only
/// understands messages of its own kind.
fn message_kind(kind: &'static str, message_dim: usize) -> Option<&'static str> {
    (message_dim > 0).then_some(kind)
}

/// Declares the law list once: the scenario enum [`LawSpec`], the compiled enum [`Law`] and their
/// dispatch. One line per law.
macro_rules! laws {
    ($( $(#[$doc:meta])* $variant:ident = $kind:literal: $module:ident::$spec:ident => $law:ident; )*) => {
        /// A control law as written in a scenario (`kind = "paper"` by default).
        #[derive(Clone, Debug, PartialEq, Serialize)]
        #[serde(tag = "kind")]
        pub enum LawSpec {
            $( $(#[$doc])* #[serde(rename = $kind)] $variant($module::$spec), )*
        }

        #[derive(Deserialize)]
        #[serde(tag = "kind")]
        enum Tagged {
            $( #[serde(rename = $kind)] $variant($module::$spec), )*
        }

        /// Every law's `kind`, in the order of the list.
        pub const KINDS: &[&str] = &[$( $kind ),*];

        impl LawSpec {
            /// The law's `kind` as written in a scenario.
            pub fn kind(&self) -> &'static str {
                match self { $( Self::$variant(_) => $kind, )* }
            }

            /// A tuned starting point of `kind` for dimension `m` (what the app switches to).
            pub fn default_of(kind: &str, m: usize) -> Option<Self> {
                match kind {
                    $( $kind => Some(Self::$variant($module::$spec::default_for_dim(m))), )*
                    _ => None,
                }
            }

            /// Check the law for dimension `m`, reporting under `field`; the compiled law on success.
            pub fn compile(&self, r: &mut Report, field: &str, m: usize) -> Option<Law> {
                match self { $( Self::$variant(s) => s.compile(r, field, m).map(Law::$variant), )* }
            }

            /// Whether gain `name` of this law is a matrix (a number there means c·I).
            pub fn gain_is_matrix(&self, name: &str) -> bool {
                match self { $( Self::$variant(_) => $module::$spec::MATRIX_GAINS.contains(&name), )* }
            }

            /// Slider range for gain `name` of this law.
            pub fn gain_range(&self, name: &str) -> std::ops::RangeInclusive<f64> {
                match self { $( Self::$variant(_) => $module::$spec::gain_range(name), )* }
            }
        }

        impl<'de> Deserialize<'de> for LawSpec {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                use serde::de::Error as _;
                // Through a TOML value (not JSON's, which has no NaN: a NaN gain must reach
                // validation and be named there).
                let mut v = toml::Value::deserialize(d)?;
                if let toml::Value::Table(map) = &mut v {
                    map.entry("kind").or_insert_with(|| "paper".into());
                }
                match v.try_into::<Tagged>() {
                    $( Ok(Tagged::$variant(s)) => Ok(Self::$variant(s)), )*
                    Err(e) => Err(D::Error::custom(format!(
                        "controller: {e} (kinds: {})", KINDS.join(", ")
                    ))),
                }
            }
        }

        /// A control law compiled for one follower.
        #[derive(Clone, Debug, PartialEq)]
        pub enum Law {
            $( $(#[$doc])* $variant($module::$law), )*
        }

        impl Law {
            /// The law's `kind`.
            pub fn kind(&self) -> &'static str {
                match self { $( Self::$variant(_) => $kind, )* }
            }

            /// Internal states per follower.
            #[inline(always)]
            pub fn internal_dim(&self, m: usize) -> usize {
                match self { $( Self::$variant(l) => l.internal_dim(m), )* }
            }

            /// Numbers transmitted per follower.
            #[inline(always)]
            pub fn message_dim(&self, m: usize) -> usize {
                match self { $( Self::$variant(l) => l.message_dim(m), )* }
            }

            /// Which law's messages this law reads from its neighbours (`None`: it reads none).
            pub fn reads_messages_of(&self, m: usize) -> Option<&'static str> {
                message_kind(self.kind(), self.message_dim(m))
            }

            /// Round 1 (see [`ControlLaw::transmit`]).
            #[inline(always)]
            pub fn transmit<const M: usize>(&self, e: &Errors<M>, message: &mut [f64]) {
                match self { $( Self::$variant(l) => l.transmit::<M>(e, message), )* }
            }

            /// Round 2 (see [`ControlLaw::input`]).
            #[inline(always)]
            pub fn input<const M: usize>(
                &self,
                e: &Errors<M>,
                own: &[f64],
                inbox: &Inbox<'_>,
                z: &[f64],
                tau: &mut [f64; M],
                z_dot: &mut [f64],
            ) {
                match self { $( Self::$variant(l) => l.input::<M>(e, own, inbox, z, tau, z_dot), )* }
            }

            /// z_i(0) (see [`ControlLaw::initial_internal`]).
            pub fn initial_internal(&self, tau_at_zero: &[f64], z: &mut [f64]) {
                match self { $( Self::$variant(l) => l.initial_internal(tau_at_zero, z), )* }
            }

            /// What the law guarantees (see [`ControlLaw::guarantee`]).
            pub fn guarantee(&self) -> Guarantee {
                match self { $( Self::$variant(l) => l.guarantee(), )* }
            }

            /// Round 2 written out (see [`ControlLaw::explain`]).
            pub fn explain<const M: usize>(
                &self,
                e: &Errors<M>,
                own: &[f64],
                inbox: &Inbox<'_>,
                z: &[f64],
            ) -> Explanation {
                match self { $( Self::$variant(l) => l.explain::<M>(e, own, inbox, z), )* }
            }
        }
    };
}

laws! {
    /// The paper's continuous robust law, eqs. (8)–(9): ν integrates the neighbours' p = α2 s + χ Sgn(e2).
    Paper = "paper": paper::PaperSpec => PaperLaw;
    /// Proportional–derivative baseline: τ = −k_p e1 − k_d ė1 (no internal state).
    Pd = "pd": pd::PdSpec => PdLaw;
    /// Sliding-mode baseline: τ = −k_s e2 − β Sgn(e2) (discontinuous, no internal state).
    SlidingMode = "sliding_mode": sliding_mode::SlidingModeSpec => SlidingModeLaw;
}

impl Default for LawSpec {
    fn default() -> Self {
        Self::Paper(paper::PaperSpec::default())
    }
}

impl LawSpec {
    /// The paper law's settings, if this is the paper's law.
    pub fn as_paper(&self) -> Option<&paper::PaperSpec> {
        match self {
            Self::Paper(p) => Some(p),
            _ => None,
        }
    }

    /// Mutable access to the paper law's settings, if this is the paper's law.
    pub fn as_paper_mut(&mut self) -> Option<&mut paper::PaperSpec> {
        match self {
            Self::Paper(p) => Some(p),
            _ => None,
        }
    }

    /// The paper law's gains, if this is the paper's law.
    pub fn paper_gains_mut(&mut self) -> Option<&mut paper::GainSpec> {
        self.as_paper_mut().map(|p| &mut p.gains)
    }

    /// The law's gains as a table (name → number, list or rows): what sliders and overrides edit.
    pub fn gains_table(&self) -> toml::Table {
        match toml::Value::try_from(self) {
            Ok(toml::Value::Table(mut m)) => match m.remove("gains") {
                Some(toml::Value::Table(g)) => g,
                _ => toml::Table::new(),
            },
            _ => toml::Table::new(),
        }
    }

    /// This law with `overrides` (gain name → value) replacing its gains; `Err` names the bad gain.
    pub fn with_gains(&self, overrides: &toml::Table) -> Result<Self, String> {
        let mut v = toml::Value::try_from(self).map_err(|e| e.to_string())?;
        let Some(gains) = v
            .as_table_mut()
            .map(|o| {
                o.entry("gains")
                    .or_insert_with(|| toml::Value::Table(Default::default()))
            })
            .and_then(|g| g.as_table_mut())
        else {
            return Err("the law has no gains table".into());
        };
        for (k, val) in overrides {
            gains.insert(k.clone(), val.clone());
        }
        v.try_into::<Self>().map_err(|e| {
            e.to_string()
                .trim()
                .trim_start_matches("controller: ")
                .to_owned()
        })
    }
}

/// Per-follower gain overrides: gain name → value, on top of whichever law the follower runs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct GainOverride(pub toml::Table);

impl GainOverride {
    /// Whether nothing is overridden.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Override gain `name` with `value` (a number, a list or rows).
    pub fn set(&mut self, name: &str, value: impl Serialize) {
        if let Ok(v) = toml::Value::try_from(value) {
            self.0.insert(name.to_owned(), v);
        }
    }

    /// The overridden value of `name`, if any.
    pub fn get(&self, name: &str) -> Option<&toml::Value> {
        self.0.get(name)
    }
}

/// Shared gain checks, so every law reports bad gains with the same words.
pub mod gains {
    // Index loops over the m coordinates mirror the equations.
    #![allow(clippy::needless_range_loop)]

    /// The largest m a gain holds: the controller is compiled for m = 1…6 (its `by_dim!` arms).
    const MAX_DIM: usize = 6;
    use super::super::scenario::MatrixSpec;
    use super::super::validate::{MAX_MAGNITUDE, MIN_POSITIVE, Report};

    /// A positive-definite m×m matrix (row-major) from `spec`, or an error at `field`.
    pub fn positive_definite(
        r: &mut Report,
        field: &str,
        spec: &MatrixSpec,
        m: usize,
    ) -> Option<Vec<f64>> {
        let Some(k) = spec.to_dense(m) else {
            r.error(
                field,
                format!("does not have the shape of an {m}×{m} matrix"),
                format!("give one number, {m} diagonal entries, or {m} rows of {m}"),
            );
            return None;
        };
        if !k.iter().all(|x| x.is_finite()) {
            r.error(field, "contains a non-finite number", "use finite gains");
            return None;
        }
        if k.iter().any(|x| x.abs() > MAX_MAGNITUDE) {
            r.error(
                field,
                format!("has an entry beyond ±{MAX_MAGNITUDE:e} (the arithmetic would overflow)"),
                format!("use gains of magnitude at most {MAX_MAGNITUDE:e}"),
            );
            return None;
        }
        // xᵀ k x > 0 for all x ⇔ the symmetric part is positive definite; its smallest eigenvalue
        // is what the check report shows, so test that, not just a Cholesky.
        let min_eig = min_symmetric_eigenvalue(&k, m);
        if min_eig.is_nan() || min_eig <= 0.0 {
            r.error(
                field,
                format!(
                    "is not positive definite (the smallest eigenvalue of its symmetric part is {min_eig:.3e})"
                ),
                "use positive diagonal entries (and small enough off-diagonal ones)",
            );
            return None;
        }
        if min_eig < MIN_POSITIVE {
            r.error(
                field,
                format!(
                    "is nearly singular (the smallest eigenvalue of its symmetric part is {min_eig:.3e} < {MIN_POSITIVE:e})"
                ),
                format!("make every eigenvalue at least {MIN_POSITIVE:e}"),
            );
            return None;
        }
        Some(k)
    }

    /// λ_min of the symmetric part of a row-major m×m matrix (NaN for m = 0 or a short slice).
    pub fn min_symmetric_eigenvalue(k: &[f64], m: usize) -> f64 {
        if m == 0 || k.len() < m * m {
            return f64::NAN;
        }
        let sym = nalgebra::DMatrix::from_fn(m, m, |a, b| 0.5 * (k[a * m + b] + k[b * m + a]));
        sym.symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// A positive diagonal (m entries) from `spec`, or an error at `field`.
    pub fn positive_diagonal(
        r: &mut Report,
        field: &str,
        spec: &MatrixSpec,
        m: usize,
    ) -> Option<Vec<f64>> {
        match spec.to_diagonal(m) {
            None => {
                r.error(
                    field,
                    format!("must be a diagonal {m}×{m} matrix"),
                    format!("give one number or {m} diagonal entries"),
                );
                None
            }
            Some(c) if !c.iter().all(|x| x.is_finite() && *x > 0.0) => {
                r.error(
                    field,
                    "has an entry that is not positive and finite (it must be positive definite)",
                    "use positive entries",
                );
                None
            }
            Some(c)
                if !c
                    .iter()
                    .all(|&x| (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&x)) =>
            {
                r.error(
                    field,
                    format!("has an entry outside {MIN_POSITIVE:e}..={MAX_MAGNITUDE:e}"),
                    format!("use entries between {MIN_POSITIVE:e} and {MAX_MAGNITUDE:e}"),
                );
                None
            }
            Some(c) => Some(c),
        }
    }

    /// A positive scalar gain, or an error at `field` (`hint`: what a good value is).
    pub fn positive(r: &mut Report, field: &str, v: f64, hint: &str) -> Option<f64> {
        if !(v.is_finite() && v > 0.0) {
            r.error(field, format!("is {v}; it must be positive"), hint);
            None
        } else if !(MIN_POSITIVE..=MAX_MAGNITUDE).contains(&v) {
            r.error(
                field,
                format!("is {v:e}; it must be between {MIN_POSITIVE:e} and {MAX_MAGNITUDE:e}"),
                hint,
            );
            None
        } else {
            Some(v)
        }
    }

    /// A constant m×m gain as the hot loop reads it: the diagonal inline, so that a follower's
    /// law is one contiguous record (a heap block per matrix cost a cache miss per follower per
    /// stage in large networks), and the row-major matrix boxed only for the full product.
    #[derive(Clone, Debug, PartialEq)]
    pub struct Matrix {
        dim: usize,
        diagonal: [f64; MAX_DIM],
        /// The row-major matrix when the product must be the full one (`None`: diagonal).
        full: Option<Box<[f64]>>,
    }

    impl Matrix {
        /// From a row-major m×m `k` (m ≤ 6); `diagonal`: the product skips the off-diagonal
        /// entries (callers pass [`is_diagonal`], or a joint decision for several gains).
        pub fn new(k: &[f64], m: usize, diagonal: bool) -> Self {
            let m = m.min(MAX_DIM);
            let mut d = [0.0; MAX_DIM];
            for (c, d) in d.iter_mut().enumerate().take(m) {
                *d = k.get(c * m + c).copied().unwrap_or(0.0);
            }
            let mut full = k.to_vec();
            full.resize(m * m, 0.0);
            Self {
                dim: m,
                diagonal: d,
                full: (!diagonal).then(|| full.into_boxed_slice()),
            }
        }

        /// m.
        pub fn dim(&self) -> usize {
            self.dim
        }

        /// The matrix, row-major m×m.
        pub fn row_major(&self) -> Vec<f64> {
            let m = self.dim;
            match &self.full {
                Some(k) => k.to_vec(),
                None => (0..m * m)
                    .map(|i| {
                        if i % (m + 1) == 0 {
                            self.diagonal[i / (m + 1)]
                        } else {
                            0.0
                        }
                    })
                    .collect(),
            }
        }

        /// out = K e (zeros if M is not this gain's dimension).
        #[inline(always)]
        pub fn apply<const M: usize>(&self, e: &[f64; M]) -> [f64; M] {
            let mut out = [0.0; M];
            if M != self.dim {
                return out;
            }
            match &self.full {
                None => {
                    let d = super::head::<M>(&self.diagonal);
                    for j in 0..M {
                        out[j] = d[j] * e[j];
                    }
                }
                Some(k) => {
                    let Some(k) = k.get(..M * M) else {
                        return out;
                    };
                    for (r, o) in out.iter_mut().enumerate() {
                        *o = (0..M).map(|c| k[r * M + c] * e[c]).sum();
                    }
                }
            }
            out
        }
    }

    /// A constant positive diagonal gain (χ, β), inline for the same reason as [`Matrix`].
    #[derive(Clone, Debug, PartialEq)]
    pub struct Diagonal {
        dim: usize,
        d: [f64; MAX_DIM],
    }

    impl Diagonal {
        /// From the m diagonal entries (m ≤ 6).
        pub fn new(d: &[f64]) -> Self {
            let mut out = [0.0; MAX_DIM];
            let m = d.len().min(MAX_DIM);
            out[..m].copy_from_slice(&d[..m]);
            Self { dim: m, d: out }
        }

        /// The m entries.
        pub fn as_slice(&self) -> &[f64] {
            &self.d[..self.dim]
        }

        /// The smallest entry (its λ_min; +∞ for m = 0).
        pub fn min(&self) -> f64 {
            self.as_slice()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        }
    }

    /// Whether a row-major m×m matrix has only zeros off the diagonal.
    pub fn is_diagonal(k: &[f64], m: usize) -> bool {
        (0..m).all(|r| (0..m).all(|c| r == c || k.get(r * m + c).is_none_or(|x| *x == 0.0)))
    }
}

/// Sgn(x) with Sgn(0) = 0 (model-notes §2).
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Agent `i`'s m-vector from an agent-major buffer (zeros if out of range).
#[inline(always)]
pub fn agent<const M: usize>(v: &[f64], i: usize) -> [f64; M] {
    // One comparison of `i` with the number of whole vectors (hoisted out of a loop over
    // agents), where a range of `v` needs an overflow check and a length check per call.
    v.as_chunks::<M>().0.get(i).copied().unwrap_or([0.0; M])
}

/// The first two m-vectors of a message (zeros if it is missing or shorter).
#[inline(always)]
fn first_two<const M: usize>(msg: Option<&[f64]>) -> ([f64; M], [f64; M]) {
    let pair = msg.and_then(|msg| {
        let (u, rest) = msg.split_first_chunk::<M>()?;
        Some((*u, *rest.first_chunk::<M>()?))
    });
    pair.unwrap_or(([0.0; M], [0.0; M]))
}

/// The first M numbers of `v` as an array (zeros if shorter).
#[inline(always)]
pub fn head<const M: usize>(v: &[f64]) -> [f64; M] {
    v.first_chunk::<M>().copied().unwrap_or([0.0; M])
}
