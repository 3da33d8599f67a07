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
