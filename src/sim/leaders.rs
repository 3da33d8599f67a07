//! Leader motion in closed form (paper §6 and model-notes §4): leaders are never integrated.
//! Every motion kind reduces to `q(t) = q0 + v·t + Σ A·sin(ω t + φ)` per coordinate.

/// One sinusoidal term `amplitude · sin(omega · t + phase)` on coordinate `coord`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineTerm {
    /// Index of the configuration coordinate this term moves (0-based).
    pub coord: usize,
    /// Amplitude [m or rad].
    pub amplitude: f64,
    /// Angular frequency [rad/s].
    pub omega_rad_s: f64,
    /// Phase [rad] (default: 0).
    #[serde(default)]
    pub phase_rad: f64,
}

/// A leader trajectory `q(t) = q0 + v·t + Σ A sin(ωt + φ)`, evaluated exactly at any `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct LeaderTrajectory {
    /// Position at t = 0 without the sinusoids' contribution [m or rad].
    pub q0: Vec<f64>,
    /// Constant velocity [m/s or rad/s].
    pub v: Vec<f64>,
    /// Sinusoidal terms (coordinates already validated to be `< q0.len()`).
    pub terms: Vec<SineTerm>,
}

impl LeaderTrajectory {
    /// The paper's helix (§6): from `q0`, x += 2 sin(0.1t), y += 2(cos(0.1t) − 1), z += 0.05 t,
    /// ψ = ψ0 − 0.1 t — initial velocity [0.2, 0, 0.05, 0, 0, −0.1] and acceleration
    /// [−0.02 sin 0.1t, −0.02 cos 0.1t, 0, 0, 0, 0] as the paper states. Coordinates beyond `q0.len()` are dropped.
    pub fn paper_helix(q0: &[f64]) -> Self {
        let m = q0.len();
        let mut base = q0.to_vec();
        let mut v = vec![0.0; m];
        let mut terms = Vec::new();
        if m > 0 {
            terms.push(SineTerm {
                coord: 0,
                amplitude: 2.0,
                omega_rad_s: 0.1,
                phase_rad: 0.0,
            });
        }
        if m > 1 {
            base[1] -= 2.0;
            terms.push(SineTerm {
                coord: 1,
                amplitude: 2.0,
                omega_rad_s: 0.1,
                phase_rad: std::f64::consts::FRAC_PI_2,
            });
        }
        if m > 2 {
            v[2] = 0.05;
        }
        if m > 5 {
            v[5] = -0.1;
        }
        Self { q0: base, v, terms }
    }

    /// `q(t)` and `q̇(t)` into `q` and `qd` (length m each).
    #[inline]
    pub fn eval(&self, t: f64, q: &mut [f64], qd: &mut [f64]) {
        self.eval_cached(t, q, qd, &mut SinCosCache::default());
    }

    /// As [`Self::eval`], reusing sin/cos of arguments already computed for another leader at
    /// the same instant (the paper's four leaders share their sinusoids).
    #[inline]
    pub fn eval_cached(&self, t: f64, q: &mut [f64], qd: &mut [f64], cache: &mut SinCosCache) {
        for k in 0..self.q0.len().min(q.len()).min(qd.len()) {
            q[k] = self.q0[k] + self.v[k] * t;
            qd[k] = self.v[k];
        }
        for s in &self.terms {
            if s.coord < q.len() && s.coord < qd.len() {
                let (sn, cs) = cache.sincos(s.omega_rad_s * t + s.phase_rad);
                q[s.coord] += s.amplitude * sn;
                qd[s.coord] += s.amplitude * s.omega_rad_s * cs;
            }
        }
    }

    /// `q̈(t)` (for checks of Assumption 4; the controller never uses it).
    pub fn acceleration(&self, t: f64, qdd: &mut [f64]) {
        qdd.iter_mut().for_each(|a| *a = 0.0);
        for s in &self.terms {
            if let Some(a) = qdd.get_mut(s.coord) {
                *a -= s.amplitude
                    * s.omega_rad_s
                    * s.omega_rad_s
                    * libm::sin(s.omega_rad_s * t + s.phase_rad);
            }
        }
    }

    /// Whether `q(t)` stays bounded for all t (Assumption 4 asks for bounded `q_l`): no constant velocity.
    pub fn is_bounded(&self) -> bool {
        self.v.iter().all(|&v| v == 0.0)
    }
}

/// A small memo of sin/cos by argument, for leaders evaluated at one instant.
#[derive(Clone, Debug, Default)]
pub struct SinCosCache {
    entries: [(f64, f64, f64); 4],
    len: usize,
    next: usize,
}

impl SinCosCache {
    /// `(sin x, cos x)`, from the memo when `x` was seen before (bit-identical either way).
    #[inline]
    pub fn sincos(&mut self, x: f64) -> (f64, f64) {
        if let Some(&(_, s, c)) = self.entries[..self.len]
            .iter()
            .find(|e| e.0.to_bits() == x.to_bits())
        {
            return (s, c);
        }
        let (s, c) = libm::sincos(x);
        self.entries[self.next] = (x, s, c);
        self.next = (self.next + 1) % self.entries.len();
        self.len = (self.len + 1).min(self.entries.len());
        (s, c)
    }
}

/// The most distinct sinusoids (ω, φ) [`LeaderPaths::eval_all`] evaluates from its table; paths
/// with more take the one-by-one evaluation.
const WAVES_MAX: usize = 8;

/// Every leader's path, laid out to evaluate all of them at one instant, as the closed loop does
/// twice a step: the bases `q0 + v·t` over one flat array, and each distinct sinusoid (ω, φ)
/// once (the paper's four leaders share two). The bits are [`LeaderTrajectory::eval`]'s.
#[derive(Clone, Debug)]
pub struct LeaderPaths {
    paths: Vec<LeaderTrajectory>,
    dim: usize,
    /// The bases of all paths, leader after leader (L·m), when every path has `dim` coordinates,
    /// its terms at most [`WAVES_MAX`] distinct sinusoids; empty otherwise.
    q0: Vec<f64>,
    v: Vec<f64>,
    /// The distinct `(ω, φ)`.
    waves: Vec<(f64, f64)>,
    /// Every term, leader after leader and in each leader's order (the order of its sums).
    terms: Vec<FlatTerm>,
}

/// A sinusoidal term in [`LeaderPaths`]' table.
#[derive(Clone, Copy, Debug)]
struct FlatTerm {
    /// Index in the flat L·m state.
    at: usize,
    /// Index of its `(ω, φ)` in `waves`.
    wave: usize,
    amplitude: f64,
    /// `amplitude · ω`, the factor of its q̇ (as [`LeaderTrajectory::eval_cached`] forms it).
    amplitude_omega: f64,
}

impl LeaderPaths {
    /// `paths` for a configuration dimension `dim`.
    pub fn new(paths: Vec<LeaderTrajectory>, dim: usize) -> Self {
        let mut table = Self {
            paths,
            dim,
            q0: Vec::new(),
            v: Vec::new(),
            waves: Vec::new(),
            terms: Vec::new(),
        };
        let fits = |p: &LeaderTrajectory| {
            p.q0.len() == dim && p.v.len() == dim && p.terms.iter().all(|s| s.coord < dim)
        };
        if !table.paths.iter().all(fits) {
            return table;
        }
        let (mut waves, mut terms) = (Vec::new(), Vec::new());
        for (l, p) in table.paths.iter().enumerate() {
            for s in &p.terms {
                let key = (s.omega_rad_s.to_bits(), s.phase_rad.to_bits());
                let wave = match waves
                    .iter()
                    .position(|&(w, f): &(f64, f64)| (w.to_bits(), f.to_bits()) == key)
                {
                    Some(k) => k,
                    None => {
                        waves.push((s.omega_rad_s, s.phase_rad));
                        waves.len() - 1
                    }
                };
                terms.push(FlatTerm {
                    at: l * dim + s.coord,
                    wave,
                    amplitude: s.amplitude,
                    amplitude_omega: s.amplitude * s.omega_rad_s,
                });
            }
        }
        if waves.len() <= WAVES_MAX {
            table.q0 = table
                .paths
                .iter()
                .flat_map(|p| p.q0.iter().copied())
                .collect();
            table.v = table
                .paths
                .iter()
                .flat_map(|p| p.v.iter().copied())
                .collect();
            (table.waves, table.terms) = (waves, terms);
        }
        table
    }

    /// The paths, one per leader.
    pub fn paths(&self) -> &[LeaderTrajectory] {
        &self.paths
    }

    /// Number of leaders.
    pub fn len(&self) -> usize {
        self.paths.len()
    }

    /// Whether there are no leaders.
    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }

    /// Every leader's `q(t)` and `q̇(t)` into `q` and `qd` (L·m each, leader after leader).
    pub fn eval_all(&self, t: f64, q: &mut [f64], qd: &mut [f64]) {
        let n = self.paths.len() * self.dim;
        let (Some(q), Some(qd)) = (q.get_mut(..n), qd.get_mut(..n)) else {
            return;
        };
        // `q0` holds L·m numbers exactly when the paths fit the table (see `new`).
        if self.q0.len() != n {
            let mut cache = SinCosCache::default();
            let m = self.dim;
            for (l, p) in self.paths.iter().enumerate() {
                let r = l * m..(l + 1) * m;
                p.eval_cached(t, &mut q[r.clone()], &mut qd[r], &mut cache);
            }
            return;
        }
        for (((q, qd), &q0), &v) in q.iter_mut().zip(qd.iter_mut()).zip(&self.q0).zip(&self.v) {
            *q = q0 + v * t;
            *qd = v;
        }
        let mut sincos = [(0.0, 0.0); WAVES_MAX];
        for (sc, &(omega, phase)) in sincos.iter_mut().zip(&self.waves) {
            *sc = libm::sincos(omega * t + phase);
        }
        for s in &self.terms {
            // `wave` < WAVES_MAX always: the `%` only spares a bounds check.
            let (sn, cs) = sincos[s.wave % WAVES_MAX];
            if let (Some(q), Some(qd)) = (q.get_mut(s.at), qd.get_mut(s.at)) {
                *q += s.amplitude * sn;
                *qd += s.amplitude_omega * cs;
            }
        }
    }
}
