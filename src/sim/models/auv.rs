//! REMUS-100-class AUV (m = 6), fully actuated, after Fossen (*Handbook of Marine Craft Hydrodynamics and
//! Motion Control*, 2nd ed., 2021, and his `remus100.m`) with the parameter set of the model notes §3.
//!
//! The plant is written in the body frame, `M ν̇ + C(ν) ν + D(ν) ν + g(η) = τ_b` with `ν = [u, v, w, p, q, r]`,
//! and moves by `η̇ = J(η) ν`, `J = blockdiag(R_zyx(φ, θ, ψ), T_zyx(φ, θ))`, `η = q = [x, y, z, φ, θ, ψ]`
//! (z down, Fossen's NED convention). The body origin is the centre of buoyancy; the vehicle is neutrally
//! buoyant (B = W = m g). The simulation integrates `(q, q̇)`: [`Auv::acceleration`] maps the controller's `τ`
//! (q-coordinates) and the disturbance into the body frame, solves `ν̇` with the constant, precomputed `M⁻¹`
//! and returns `q̈ = J ν̇ + J̇ ν`. [`Auv::el_terms`] gives the same model in the paper's form (eq. 1):
//! `M* = J⁻ᵀ M J⁻¹`, `C* = J⁻ᵀ (C − M J⁻¹ J̇) J⁻¹`, `H* = J⁻ᵀ D(ν) ν`, `G* = J⁻ᵀ g(η)`.
//! All trigonometry goes through `libm`, so runs are bit-identical on native and wasm.

use super::{DisturbanceFrame, DisturbanceLaw, ElTerms, ModelError};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

/// Smallest `|cos θ|` accepted; below it (|θ| > 89.43°) `T_zyx` counts as singular. A tighter bound
/// (10⁻⁶) let `tan θ ≈ 10⁶` through and RK4 overflowed to a non-finite state before the pitch check
/// fired, so the run reported a vague divergence instead of the singularity.
pub const PITCH_COS_MIN: f64 = 1e-2;

/// A run stops when an AUV's pitch passes ±85° [deg]. The Euler-angle kinematics are singular at
/// ±90° and M* = J⁻ᵀMJ⁻¹ grows like 1/cos²θ, so beyond this a fixed 1 ms RK4 step overflows before
/// the pitch ever lands near 90°: stopping here names the cause instead of a vague divergence.
pub const PITCH_LIMIT_DEG: f64 = 85.0;

/// A step that fails while an AUV's pitch is beyond this [deg] at the step's start is blamed on that
/// AUV: near ±90° its M* is so stiff that a step overflows (or a neighbour's stage state goes wild)
/// before its own pitch reaches [`PITCH_LIMIT_DEG`].
pub const PITCH_BLAME_DEG: f64 = 80.0;

/// REMUS 100 hull: semi-major axis of the prolate spheroid (half the length 1.6 m) [m].
const REMUS_SEMI_AXIS_A: f64 = 0.8;
/// REMUS 100 hull: semi-minor axis (half the diameter 0.19 m) [m].
const REMUS_SEMI_AXIS_B: f64 = 0.095;
/// Sea-water density [kg/m³].
const REMUS_RHO: f64 = 1026.0;
/// Added moment of inertia in roll as a fraction of `I_x` (Fossen's `r44`).
const REMUS_ROLL_ADDED_RATIO: f64 = 0.3;
/// Time constants of the linear damping in surge, sway/heave and yaw [s] (`D = M_kk / T_k`).
const REMUS_T_SURGE: f64 = 20.0;
const REMUS_T_SWAY: f64 = 20.0;
const REMUS_T_YAW: f64 = 1.0;
/// Relative damping of the roll and pitch restoring modes.
const REMUS_ZETA_ROLL: f64 = 0.3;
const REMUS_ZETA_PITCH: f64 = 0.8;

/// Entries (row, column) of `C_A` that Fossen's REMUS model zeroes (the Munk moments), 0-based.
const MUNK_ENTRIES: [(usize, usize); 8] = [
    (4, 0),
    (0, 4),
    (4, 2),
    (2, 4),
    (5, 0),
    (0, 5),
    (5, 1),
    (1, 5),
];

/// Physical parameters of one AUV; the defaults are Fossen's REMUS 100 (model notes §3). Every field may be
/// overridden per follower; overriding `mass` does not recompute the added mass or the damping.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AuvParams {
    /// Rigid-body mass, equal to the displaced water (neutral buoyancy) [kg] (default: 31.03).
    pub mass: f64,
    /// Roll moment of inertia about the centre of gravity [kg·m²] (default: 0.1120).
    pub ix: f64,
    /// Pitch moment of inertia about the centre of gravity [kg·m²] (default: 4.028).
    pub iy: f64,
    /// Yaw moment of inertia about the centre of gravity [kg·m²] (default: 4.028).
    pub iz: f64,
    /// Centre of gravity, x in the body frame (forward) from the centre of buoyancy [m] (default: 0).
    pub xg: f64,
    /// Centre of gravity, y in the body frame (starboard) from the centre of buoyancy [m] (default: 0).
    pub yg: f64,
    /// Centre of gravity, z in the body frame (down) from the centre of buoyancy [m] (default: 0.02).
    pub zg: f64,
    /// Diagonal of the added-mass matrix `M_A` in surge, sway, heave [kg] and roll, pitch, yaw [kg·m²]
    /// (default: 0.839, 29.44, 29.44, 0.0336, 3.426, 3.426, from Lamb's k-factors of the spheroid).
    pub added_mass: [f64; 6],
    /// Diagonal of the linear damping `D` [N·s/m, N·m·s/rad]
    /// (default: 1.593, 3.023, 3.023, 0.589, 10.79, 7.454).
    pub linear_damping: [f64; 6],
    /// Quadratic drag magnitudes `c_k`, the term `c_k |ν_k| ν_k` on the left-hand side [N·s²/m², N·m·s²/rad²]
    /// (default: 6.11, 186.8, 186.8, 0, 23.9, 23.9 = |X_u|u||, |Y_v|v||, |Z_w|w||, 0, |M_q|q||, |N_r|r||).
    pub quadratic_drag: [f64; 6],
    /// Gravitational acceleration; weight and buoyancy are both `mass · gravity` [m/s²] (default: 9.81).
    pub gravity: f64,
}

impl Default for AuvParams {
    fn default() -> Self {
        Self::remus100()
    }
}

/// Lamb's k-factors `(k1, k2, k')` of a prolate spheroid with semi-axes `a > b`, as in Fossen's `remus100.m`.
fn lamb_k_factors(a: f64, b: f64) -> (f64, f64, f64) {
    let e = libm::sqrt(1.0 - (b / a) * (b / a));
    let e2 = e * e;
    let e3 = e2 * e;
    let log_ratio = libm::log((1.0 + e) / (1.0 - e));
    let alpha0 = 2.0 * (1.0 - e2) / e3 * (0.5 * log_ratio - e);
    let beta0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e3) * log_ratio;
    let k1 = alpha0 / (2.0 - alpha0);
    let k2 = beta0 / (2.0 - beta0);
    let k_prime =
        e2 * e2 * (beta0 - alpha0) / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (beta0 - alpha0)));
    (k1, k2, k_prime)
}

/// `S(a)` with `S(a) b = a × b`.
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl AuvParams {
    /// Fossen's REMUS 100, computed from the spheroid hull (a = 0.8 m, b = 0.095 m, ρ = 1026 kg/m³) exactly as
    /// the model notes §3 say; the quadratic drag is the notes' numbers.
    pub fn remus100() -> Self {
        let (a, b, rho) = (REMUS_SEMI_AXIS_A, REMUS_SEMI_AXIS_B, REMUS_RHO);
        let gravity = 9.81;
        let zg = 0.02;
        let mass = 4.0 / 3.0 * core::f64::consts::PI * rho * a * b * b;
        let ix = 0.4 * mass * b * b;
        let iy = 0.2 * mass * (a * a + b * b);
        let (k1, k2, k_prime) = lamb_k_factors(a, b);
        let mut p = Self {
            mass,
            ix,
            iy,
            iz: iy,
            xg: 0.0,
            yg: 0.0,
            zg,
            added_mass: [
                mass * k1,
                mass * k2,
                mass * k2,
                REMUS_ROLL_ADDED_RATIO * ix,
                k_prime * iy,
                k_prime * iy,
            ],
            linear_damping: [0.0; 6],
            quadratic_drag: [6.11, 186.8, 186.8, 0.0, 23.9, 23.9],
            gravity,
        };
        // D is set from the diagonal of the total M (Fossen's time constants and restoring-mode damping).
        let m = p.rigid_body_mass_matrix() + Matrix6::from_diagonal(&Vector6::from(p.added_mass));
        let weight = mass * gravity;
        let omega_roll = libm::sqrt(weight * zg / m[(3, 3)]);
        let omega_pitch = libm::sqrt(weight * zg / m[(4, 4)]);
        p.linear_damping = [
            m[(0, 0)] / REMUS_T_SURGE,
            m[(1, 1)] / REMUS_T_SWAY,
            m[(2, 2)] / REMUS_T_SWAY,
            2.0 * REMUS_ZETA_ROLL * omega_roll * m[(3, 3)],
            2.0 * REMUS_ZETA_PITCH * omega_pitch * m[(4, 4)],
            m[(5, 5)] / REMUS_T_YAW,
        ];
        p
    }

    /// Names of parameters that are non-finite, or must be positive (mass, inertias) or non-negative
    /// (added mass, damping, drag, gravity) and are not.
    pub fn invalid_fields(&self) -> Vec<&'static str> {
        let positive = [
            ("mass", self.mass),
            ("ix", self.ix),
            ("iy", self.iy),
            ("iz", self.iz),
        ];
        let finite = [("xg", self.xg), ("yg", self.yg), ("zg", self.zg)];
        let non_negative_arrays = [
            ("added_mass", &self.added_mass),
            ("linear_damping", &self.linear_damping),
            ("quadratic_drag", &self.quadratic_drag),
        ];
        let mut bad: Vec<&'static str> = positive
            .iter()
            .filter(|(_, v)| !(v.is_finite() && *v > 0.0))
            .chain(finite.iter().filter(|(_, v)| !v.is_finite()))
            .map(|(n, _)| *n)
            .collect();
        bad.extend(
            non_negative_arrays
                .iter()
                .filter(|(_, a)| !a.iter().all(|v| v.is_finite() && *v >= 0.0))
                .map(|(n, _)| *n),
        );
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            bad.push("gravity");
        }
        bad
    }

    /// `M_RB = [[m I, −m S(r_g)], [m S(r_g), I_g − m S(r_g)²]]` about the centre of buoyancy.
    fn rigid_body_mass_matrix(&self) -> Matrix6<f64> {
        let m = self.mass;
        let s = skew(&Vector3::new(self.xg, self.yg, self.zg));
        let i_g = Matrix3::from_diagonal(&Vector3::new(self.ix, self.iy, self.iz));
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * s));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * s));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(i_g - m * s * s));
        out
    }
}

/// The sines and cosines of one attitude, computed once, and the pieces of `J(η)` built from them.
#[derive(Clone, Copy)]
struct Attitude {
    sphi: f64,
    cphi: f64,
    sth: f64,
    cth: f64,
    tth: f64,
    /// `R_zyx(φ, θ, ψ)`, body to world, row-major.
    r: [[f64; 3]; 3],
}

impl Attitude {
    #[inline(always)]
    fn new(q: &[f64]) -> Result<Self, ModelError> {
        let (sphi, cphi) = libm::sincos(q[3]);
        let (sth, cth) = libm::sincos(q[4]);
        // NaN passes this test on purpose: a non-finite state is the integrator's to report, not a singularity.
        if cth.abs() < PITCH_COS_MIN {
            return Err(ModelError::PitchSingularity {
                pitch_deg: q[4].to_degrees(),
            });
        }
        let (spsi, cpsi) = libm::sincos(q[5]);
        let r = [
            [
                cpsi * cth,
                -spsi * cphi + cpsi * sth * sphi,
                spsi * sphi + cpsi * cphi * sth,
            ],
            [
                spsi * cth,
                cpsi * cphi + sphi * sth * spsi,
                -cpsi * sphi + sth * spsi * cphi,
            ],
            [-sth, cth * sphi, cth * cphi],
        ];
        Ok(Self {
            sphi,
            cphi,
            sth,
            cth,
            tth: sth / cth,
            r,
        })
    }

    #[inline(always)]
    fn r_mul(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.r;
        [
            r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
        ]
    }

    #[inline(always)]
    fn rt_mul(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.r;
        [
            r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
            r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
            r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
        ]
    }

    /// `ν = J⁻¹ η̇`, with `T⁻¹ = [[1, 0, −sθ], [0, cφ, cθ sφ], [0, −sφ, cθ cφ]]`.
    #[inline(always)]
    fn body_velocity(&self, qd: &[f64]) -> [f64; 6] {
        let lin = self.rt_mul([qd[0], qd[1], qd[2]]);
        let (phid, thd, psid) = (qd[3], qd[4], qd[5]);
        [
            lin[0],
            lin[1],
            lin[2],
            phid - self.sth * psid,
            self.cphi * thd + self.cth * self.sphi * psid,
            -self.sphi * thd + self.cth * self.cphi * psid,
        ]
    }

    /// `Jᵀ f`, with `Tᵀ = [[1, 0, 0], [sφ tθ, cφ, sφ/cθ], [cφ tθ, −sφ, cφ/cθ]]`.
    #[inline(always)]
    fn jt_mul(&self, f: &[f64; 6]) -> [f64; 6] {
        let lin = self.rt_mul([f[0], f[1], f[2]]);
        let (a, b, c) = (f[3], f[4], f[5]);
        let inv_cth = 1.0 / self.cth;
        [
            lin[0],
            lin[1],
            lin[2],
            a,
            self.sphi * self.tth * a + self.cphi * b + self.sphi * inv_cth * c,
            self.cphi * self.tth * a - self.sphi * b + self.cphi * inv_cth * c,
        ]
    }

    /// `η̈ = J ν̇ + J̇ ν` with `Ṙ = R S(ω)` and `Ṫ` from the Euler rates `φ̇, θ̇` in `qd`.
    #[inline(always)]
    fn eta_ddot(&self, qd: &[f64], nu: &[f64; 6], nud: &Vector6<f64>, qdd: &mut [f64]) {
        let v1 = [nu[0], nu[1], nu[2]];
        let w = [nu[3], nu[4], nu[5]];
        let wxv = cross(w, v1);
        let lin = self.r_mul([nud[0] + wxv[0], nud[1] + wxv[1], nud[2] + wxv[2]]);
        let (phid, thd) = (qd[3], qd[4]);
        let inv_cth = 1.0 / self.cth;
        // With a = cφ q − sφ r and b = sφ q + cφ r, the rows of Ṫ ω collapse to the three lines below.
        let a = self.cphi * w[1] - self.sphi * w[2];
        let b = self.sphi * w[1] + self.cphi * w[2];
        let b_thd = b * thd * inv_cth * inv_cth;
        let t_nud1 = self.sphi * nud[4] + self.cphi * nud[5];
        qdd[0] = lin[0];
        qdd[1] = lin[1];
        qdd[2] = lin[2];
        qdd[3] = nud[3] + self.tth * t_nud1 + phid * self.tth * a + b_thd;
        qdd[4] = self.cphi * nud[4] - self.sphi * nud[5] - phid * b;
        qdd[5] = inv_cth * t_nud1 + phid * a * inv_cth + self.sth * b_thd;
    }

    fn r_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.r[i][j])
    }

    fn t_inv_matrix(&self) -> Matrix3<f64> {
        let (sp, cp, st, ct) = (self.sphi, self.cphi, self.sth, self.cth);
        Matrix3::new(1.0, 0.0, -st, 0.0, cp, ct * sp, 0.0, -sp, ct * cp)
    }

    /// `Ṫ_zyx` for Euler rates `φ̇, θ̇`.
    fn t_dot_matrix(&self, phid: f64, thd: f64) -> Matrix3<f64> {
        let (sp, cp, st, tt) = (self.sphi, self.cphi, self.sth, self.tth);
        let ic = 1.0 / self.cth;
        let ic2 = ic * ic;
        Matrix3::new(
            0.0,
            cp * tt * phid + sp * thd * ic2,
            -sp * tt * phid + cp * thd * ic2,
            0.0,
            -sp * phid,
            -cp * phid,
            0.0,
            cp * phid * ic + sp * st * thd * ic2,
            -sp * phid * ic + cp * st * thd * ic2,
        )
    }
}

/// A REMUS-100-class AUV with its constant body mass matrix and inverse precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct Auv {
    params: AuvParams,
    /// Boxed so that `Model` stays small (clippy's `large_enum_variant`); read through one pointer.
    body: Box<BodyMatrices>,
}

/// The constant body-frame matrices of one vehicle.
#[derive(Clone, Debug, PartialEq)]
struct BodyMatrices {
    /// `M_RB` about the centre of buoyancy.
    m_rb: Matrix6<f64>,
    /// `M = M_RB + M_A`.
    m: Matrix6<f64>,
    /// `M⁻¹`, from the Cholesky factor of `M`.
    m_inv: Matrix6<f64>,
    /// Lower-right block of `M_RB`: `I_g − m S(r_g)²`.
    i_o: [[f64; 3]; 3],
}

impl Auv {
    /// `(|cos θ|, the error)` when the pitch θ = q[4] is beyond `limit_deg`; `None` otherwise, and
    /// for |θ| > π, which no sane step reaches from below 85° (that is a divergence, see [`Self::garbage`]).
    pub fn pitch_guard(q: &[f64], limit_deg: f64) -> Option<(f64, ModelError)> {
        let th = *q.get(4)?;
        if th.abs() > std::f64::consts::PI {
            return None;
        }
        let c = libm::cos(th).abs();
        (c < libm::cos(limit_deg.to_radians())).then(|| {
            (
                c,
                ModelError::PitchSingularity {
                    pitch_deg: th.to_degrees(),
                },
            )
        })
    }

    /// Why `q` cannot come from one sane step: the pitch left [−π, π].
    pub fn garbage(q: &[f64]) -> Option<&'static str> {
        q.get(4)
            .is_some_and(|th| th.abs() > std::f64::consts::PI)
            .then_some("pitch θ jumped past ±180° within one step")
    }

    /// Precompute `M = M_RB + M_A` and `M⁻¹`; `Err(SingularInertia)` if `M` is not finite and SPD.
    /// The other parameters are not checked here: validate them with [`AuvParams::invalid_fields`].
    pub fn new(params: AuvParams) -> Result<Self, ModelError> {
        let m_rb = params.rigid_body_mass_matrix();
        let m = m_rb + Matrix6::from_diagonal(&Vector6::from(params.added_mass));
        if !m.iter().all(|v| v.is_finite()) {
            return Err(ModelError::SingularInertia);
        }
        let m_inv = m.cholesky().ok_or(ModelError::SingularInertia)?.inverse();
        if !m_inv.iter().all(|v| v.is_finite()) {
            return Err(ModelError::SingularInertia);
        }
        let i_o = [0, 1, 2].map(|i| [0, 1, 2].map(|j| m_rb[(3 + i, 3 + j)]));
        Ok(Self {
            params,
            body: Box::new(BodyMatrices {
                m_rb,
                m,
                m_inv,
                i_o,
            }),
        })
    }

    /// The physical parameters this vehicle was built from.
    pub fn params(&self) -> &AuvParams {
        &self.params
    }

    /// The body-frame mass matrix `M = M_RB + M_A` (constant, about the centre of buoyancy).
    pub fn body_mass_matrix(&self) -> Matrix6<f64> {
        self.body.m
    }

    /// Body velocity `ν = J(η)⁻¹ η̇ = [u, v, w, p, q, r]` [m/s, rad/s].
    pub fn body_velocity(&self, q: &[f64], qd: &[f64]) -> Result<[f64; 6], ModelError> {
        Ok(Attitude::new(q)?.body_velocity(qd))
    }

    /// `C(ν) ν` without forming `C`: rigid body by cross products, added mass with the Munk moments zeroed.
    #[inline(always)]
    fn coriolis_times_nu(&self, nu: &[f64; 6]) -> [f64; 6] {
        let m = self.params.mass;
        let rg = [self.params.xg, self.params.yg, self.params.zg];
        let v1 = [nu[0], nu[1], nu[2]];
        let w = [nu[3], nu[4], nu[5]];
        // a = M11 ν1 + M12 ν2, b = M21 ν1 + M22 ν2 of M_RB.
        let wxr = cross(w, rg);
        let a = [
            m * (v1[0] + wxr[0]),
            m * (v1[1] + wxr[1]),
            m * (v1[2] + wxr[2]),
        ];
        let rxv = cross(rg, v1);
        let io = &self.body.i_o;
        // Written out rather than `[0, 1, 2].map(..)`: array `map` is not always inlined, and this
        // runs four times per follower per step.
        let b_row = |i: usize| m * rxv[i] + io[i][0] * w[0] + io[i][1] * w[1] + io[i][2] * w[2];
        let b = [b_row(0), b_row(1), b_row(2)];
        let top = cross(w, a);
        let v1xa = cross(v1, a);
        let wxb = cross(w, b);
        let ad = &self.params.added_mass;
        let [_, v, ww, p, q, r] = *nu;
        // C_A ν of a diagonal M_A once the Munk entries are zeroed (row 0 vanishes entirely).
        [
            top[0],
            top[1] - ad[2] * ww * p,
            top[2] + ad[1] * v * p,
            v1xa[0] + wxb[0] + (ad[2] - ad[1]) * v * ww + (ad[5] - ad[4]) * q * r,
            v1xa[1] + wxb[1] + (ad[3] - ad[5]) * p * r,
            v1xa[2] + wxb[2] + (ad[4] - ad[3]) * p * q,
        ]
    }

    /// `D ν + diag(c_k |ν_k|) ν`.
    #[inline(always)]
    fn damping(&self, nu: &[f64; 6]) -> [f64; 6] {
        let lin = &self.params.linear_damping;
        let quad = &self.params.quadratic_drag;
        let d = |k: usize| (lin[k] + quad[k] * nu[k].abs()) * nu[k];
        [d(0), d(1), d(2), d(3), d(4), d(5)]
    }

    /// `g(η)` for W = B and the centre of buoyancy at the origin: only the CG moment remains.
    #[inline(always)]
    fn restoring(&self, att: &Attitude) -> [f64; 6] {
        let w = self.params.mass * self.params.gravity;
        let (xg, yg, zg) = (self.params.xg, self.params.yg, self.params.zg);
        let (cc, cs) = (att.cth * att.cphi, att.cth * att.sphi);
        [
            0.0,
            0.0,
            0.0,
            w * (-yg * cc + zg * cs),
            w * (zg * att.sth + xg * cc),
            w * (-xg * cs - yg * att.sth),
        ]
    }

    /// `C(ν) = C_RB(ν) + C_A(ν)` by Fossen's skew-symmetric formula, Munk entries of `C_A` zeroed.
    fn coriolis_matrix(&self, nu: &[f64; 6]) -> Matrix6<f64> {
        let m_a = self.body.m - self.body.m_rb;
        let mut c_a = skew_coriolis(&m_a, nu);
        for &(i, j) in &MUNK_ENTRIES {
            c_a[(i, j)] = 0.0;
        }
        skew_coriolis(&self.body.m_rb, nu) + c_a
    }

    /// `q̈ = J ν̇ + J̇ ν` with `ν̇ = M⁻¹ (τ_b − C(ν) ν − D(ν) ν − g(η))`. With a configuration-frame law,
    /// `d = law(q̇)` and `τ_b = Jᵀ (τ − d)`; with a body-frame law, `d_b = law(ν)` and `τ_b = Jᵀ τ − d_b`.
    /// All slices have length 6. Allocation-free: this is the simulator's hot loop.
    #[inline]
    pub fn acceleration(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        dist: &DisturbanceLaw,
        qdd: &mut [f64],
    ) -> Result<(), ModelError> {
        let att = Attitude::new(q)?;
        let nu = att.body_velocity(qd);
        let tau_b = match dist.frame {
            DisturbanceFrame::Configuration => {
                let mut t = [0.0; 6];
                for (k, t) in t.iter_mut().enumerate() {
                    *t = tau[k] - (dist.velocity_gain[k] * qd[k] + dist.offset[k]);
                }
                att.jt_mul(&t)
            }
            DisturbanceFrame::Body => {
                let mut t = att.jt_mul(&[tau[0], tau[1], tau[2], tau[3], tau[4], tau[5]]);
                for (k, t) in t.iter_mut().enumerate() {
                    *t -= dist.velocity_gain[k] * nu[k] + dist.offset[k];
                }
                t
            }
        };
        let c = self.coriolis_times_nu(&nu);
        let h = self.damping(&nu);
        let g = self.restoring(&att);
        let rhs = Vector6::from_fn(|k, _| tau_b[k] - c[k] - h[k] - g[k]);
        let nud = self.body.m_inv * rhs;
        att.eta_ddot(qd, &nu, &nud, qdd);
        Ok(())
    }

    /// `M*, C*, H*, G*` of eq. (1) in `q = η`: `M* = J⁻ᵀ M J⁻¹`, `C* = J⁻ᵀ (C(ν) − M J⁻¹ J̇) J⁻¹`,
    /// `H* = J⁻ᵀ D(ν) ν`, `G* = J⁻ᵀ g(η)`.
    pub fn el_terms(&self, q: &[f64], qd: &[f64]) -> Result<ElTerms, ModelError> {
        let att = Attitude::new(q)?;
        let nu = att.body_velocity(qd);
        let r = att.r_matrix();
        let omega = Vector3::new(nu[3], nu[4], nu[5]);
        let mut j_inv = Matrix6::zeros();
        j_inv.fixed_view_mut::<3, 3>(0, 0).copy_from(&r.transpose());
        j_inv
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&att.t_inv_matrix());
        let mut j_dot = Matrix6::zeros();
        j_dot
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(r * skew(&omega)));
        j_dot
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&att.t_dot_matrix(qd[3], qd[4]));
        let j_inv_t = j_inv.transpose();
        let m_star = j_inv_t * self.body.m * j_inv;
        let c_star = j_inv_t * (self.coriolis_matrix(&nu) - self.body.m * j_inv * j_dot) * j_inv;
        let h_star = j_inv_t * Vector6::from(self.damping(&nu));
        let g_star = j_inv_t * Vector6::from(self.restoring(&att));
        Ok(ElTerms {
            m: DMatrix::from_column_slice(6, 6, m_star.as_slice()),
            c: DMatrix::from_column_slice(6, 6, c_star.as_slice()),
            h: DVector::from_column_slice(h_star.as_slice()),
            g: DVector::from_column_slice(g_star.as_slice()),
        })
    }
}

/// `C = [[0, −S(M11 ν1 + M12 ν2)], [−S(M11 ν1 + M12 ν2), −S(M21 ν1 + M22 ν2)]]` for a symmetric `M`.
fn skew_coriolis(m: &Matrix6<f64>, nu: &[f64; 6]) -> Matrix6<f64> {
    let nu = Vector6::from(*nu);
    let mnu = m * nu;
    let a = skew(&Vector3::new(mnu[0], mnu[1], mnu[2]));
    let b = skew(&Vector3::new(mnu[3], mnu[4], mnu[5]));
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-a));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-a));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-b));
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn remus() -> Auv {
        Auv::new(AuvParams::default()).expect("default REMUS 100 has an SPD mass matrix")
    }

    /// `|value − note| ≤` half a unit in the last digit the notes print (`decimals` places).
    fn assert_rounds_to(what: &str, value: f64, note: f64, decimals: i32) {
        let half_ulp = 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-9);
        assert!(
            (value - note).abs() <= half_ulp,
            "{what}: computed {value}, notes say {note} (±{half_ulp})"
        );
    }

    fn el_residual(
        auv: &Auv,
        q: &[f64; 6],
        qd: &[f64; 6],
        qdd: &[f64; 6],
        d: &[f64; 6],
        tau: &[f64; 6],
    ) -> (f64, f64) {
        let el = auv.el_terms(q, qd).unwrap();
        let qd_v = DVector::from_column_slice(qd);
        let qdd_v = DVector::from_column_slice(qdd);
        let d_v = DVector::from_column_slice(d);
        let tau_v = DVector::from_column_slice(tau);
        let mq = &el.m * &qdd_v;
        let cq = &el.c * &qd_v;
        let res = (&mq + &cq + &el.h + &el.g + &d_v - &tau_v).norm();
        let scale = mq.norm() + cq.norm() + el.h.norm() + el.g.norm() + d_v.norm() + tau_v.norm();
        (res, scale)
    }

    fn j_inv_transpose(q: &[f64; 6]) -> Matrix6<f64> {
        let att = Attitude::new(q).unwrap();
        let mut j_inv = Matrix6::zeros();
        j_inv
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&att.r_matrix().transpose());
        j_inv
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&att.t_inv_matrix());
        j_inv.transpose()
    }

    /// One RK4 step of `(q, q̇)` with the control `tau(t)`.
    fn rk4_step(
        auv: &Auv,
        t: f64,
        dt: f64,
        q: &mut [f64; 6],
        qd: &mut [f64; 6],
        tau: &dyn Fn(f64) -> [f64; 6],
        dist: &DisturbanceLaw,
    ) {
        let f = |t: f64, q: &[f64; 6], qd: &[f64; 6]| -> ([f64; 6], [f64; 6]) {
            let mut qdd = [0.0; 6];
            auv.acceleration(q, qd, &tau(t), dist, &mut qdd).unwrap();
            (*qd, qdd)
        };
        let add = |x: &[f64; 6], k: &[f64; 6], h: f64| -> [f64; 6] {
            [0, 1, 2, 3, 4, 5].map(|i| x[i] + h * k[i])
        };
        let (k1q, k1v) = f(t, q, qd);
        let (k2q, k2v) = f(
            t + 0.5 * dt,
            &add(q, &k1q, 0.5 * dt),
            &add(qd, &k1v, 0.5 * dt),
        );
        let (k3q, k3v) = f(
            t + 0.5 * dt,
            &add(q, &k2q, 0.5 * dt),
            &add(qd, &k2v, 0.5 * dt),
        );
        let (k4q, k4v) = f(t + dt, &add(q, &k3q, dt), &add(qd, &k3v, dt));
        for i in 0..6 {
            q[i] += dt / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
            qd[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        }
    }

    fn probe_tau(t: f64) -> [f64; 6] {
        [
            20.0 * libm::sin(t),
            8.0 * libm::cos(2.0 * t),
            -6.0 * libm::sin(3.0 * t),
            0.3 * libm::sin(1.5 * t),
            4.0 * libm::cos(t),
            3.0 * libm::sin(2.0 * t),
        ]
    }

    fn state_strategy() -> impl Strategy<Value = ([f64; 6], [f64; 6])> {
        let max_pitch = 80f64.to_radians();
        (
            prop::array::uniform3(-10.0f64..10.0),
            -3.1f64..3.1,
            -max_pitch..max_pitch,
            -3.1f64..3.1,
            prop::array::uniform6(-2.0f64..2.0),
        )
            .prop_map(|(p, phi, th, psi, qd)| ([p[0], p[1], p[2], phi, th, psi], qd))
    }

    #[test]
    fn default_parameters_reproduce_model_notes_numbers() {
        // Property: the spheroid formulas give every number model-notes §3 prints, to its rounding.
        let p = AuvParams::default();
        assert_rounds_to("m", p.mass, 31.03, 2);
        assert_rounds_to("I_x", p.ix, 0.1120, 4);
        assert_rounds_to("I_y", p.iy, 4.028, 3);
        assert_rounds_to("I_z", p.iz, 4.028, 3);
        let (k1, k2, kp) = lamb_k_factors(REMUS_SEMI_AXIS_A, REMUS_SEMI_AXIS_B);
        assert_rounds_to("k1", k1, 0.02704, 5);
        assert_rounds_to("k2", k2, 0.9487, 4);
        assert_rounds_to("k'", kp, 0.8506, 4);
        for (k, (note, dec)) in [
            (0.839, 3),
            (29.44, 2),
            (29.44, 2),
            (0.0336, 4),
            (3.426, 3),
            (3.426, 3),
        ]
        .into_iter()
        .enumerate()
        {
            assert_rounds_to(&format!("M_A[{k}]"), p.added_mass[k], note, dec);
        }
        let auv = Auv::new(p.clone()).unwrap();
        let m = auv.body_mass_matrix();
        for (k, (note, dec)) in [
            (31.87, 2),
            (60.47, 2),
            (60.47, 2),
            (0.158, 3),
            (7.466, 3),
            (7.454, 3),
        ]
        .into_iter()
        .enumerate()
        {
            assert_rounds_to(&format!("M[{k},{k}]"), m[(k, k)], note, dec);
        }
        assert_rounds_to("M_RB[0,4]", auv.body.m_rb[(0, 4)], 0.6206, 4);
        assert_rounds_to("M_RB[4,0]", auv.body.m_rb[(4, 0)], 0.6206, 4);
        assert_rounds_to("M_RB[1,3]", auv.body.m_rb[(1, 3)], -0.6206, 4);
        assert_rounds_to("M_RB[3,1]", auv.body.m_rb[(3, 1)], -0.6206, 4);
        let w = p.mass * p.gravity;
        assert_rounds_to("ω_r", libm::sqrt(w * p.zg / m[(3, 3)]), 6.21, 2);
        assert_rounds_to("ω_p", libm::sqrt(w * p.zg / m[(4, 4)]), 0.903, 3);
        for (k, (note, dec)) in [
            (1.593, 3),
            (3.023, 3),
            (3.023, 3),
            (0.589, 3),
            (10.79, 2),
            (7.454, 3),
        ]
        .into_iter()
        .enumerate()
        {
            assert_rounds_to(&format!("D[{k}]"), p.linear_damping[k], note, dec);
        }
        assert_eq!(p.quadratic_drag, [6.11, 186.8, 186.8, 0.0, 23.9, 23.9]);
        // The drag numbers follow from the notes' formulas: C_d = 1.198 over length × diameter, and strip
        // theory ∫ ½ρ C_d (2b) |x|³ dx over the length for the rotational terms.
        let (a, b, rho) = (REMUS_SEMI_AXIS_A, REMUS_SEMI_AXIS_B, REMUS_RHO);
        assert_rounds_to(
            "Y_v|v|",
            0.5 * rho * (2.0 * a) * (2.0 * b) * 1.198,
            186.8,
            1,
        );
        assert_rounds_to(
            "N_r|r|",
            0.5 * rho * 1.198 * (2.0 * b) * 2.0 * a.powi(4) / 4.0,
            23.9,
            1,
        );
        // The rest of M is zero apart from the CG coupling.
        for i in 0..6 {
            for j in 0..6 {
                if i != j && !matches!((i, j), (0, 4) | (4, 0) | (1, 3) | (3, 1)) {
                    assert_eq!(m[(i, j)], 0.0, "M[{i},{j}]");
                }
            }
        }
        assert!(p.invalid_fields().is_empty());
    }

    proptest! {
        #[test]
        fn el_mass_matrix_is_symmetric_positive_definite(state in state_strategy()) {
            // Property: M*(q) = J⁻ᵀ M J⁻¹ is symmetric (to rounding) and positive definite for |θ| < 80°.
            let (q, qd) = state;
            let m = remus().el_terms(&q, &qd).unwrap().m;
            let asym = (&m - m.transpose()).norm();
            prop_assert!(asym <= 1e-12 * m.norm(), "asymmetry {asym}");
            let sym = (&m + m.transpose()) * 0.5;
            let eig = sym.clone().symmetric_eigenvalues();
            prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");
            prop_assert!(sym.cholesky().is_some());
        }

        #[test]
        fn acceleration_satisfies_el_form(
            state in state_strategy(),
            tau in prop::array::uniform6(-50.0f64..50.0),
            gain in prop::array::uniform6(-3.0f64..3.0),
            offset in prop::array::uniform6(-5.0f64..5.0),
            body in any::<bool>(),
        ) {
            // Property: q̈ from `acceleration` satisfies M* q̈ + C* q̇ + H* + G* + d = τ, with d = law(q̇) for a
            // configuration-frame law and d = J⁻ᵀ law(ν) for a body-frame law.
            let (q, qd) = state;
            let auv = remus();
            let frame = if body { DisturbanceFrame::Body } else { DisturbanceFrame::Configuration };
            let dist = DisturbanceLaw { velocity_gain: gain, offset, frame };
            let mut qdd = [0.0; 6];
            auv.acceleration(&q, &qd, &tau, &dist, &mut qdd).unwrap();
            let d = if body {
                let nu = auv.body_velocity(&q, &qd).unwrap();
                let mut d_b = [0.0; 6];
                dist.eval(&nu, &mut d_b);
                let d_q = j_inv_transpose(&q) * Vector6::from(d_b);
                [0, 1, 2, 3, 4, 5].map(|k| d_q[k])
            } else {
                let mut d = [0.0; 6];
                dist.eval(&qd, &mut d);
                d
            };
            let (res, scale) = el_residual(&auv, &q, &qd, &qdd, &d, &tau);
            prop_assert!(res <= 1e-11 * scale, "residual {res} at scale {scale}");
        }

        #[test]
        fn body_frame_law_equals_its_configuration_image(
            state in state_strategy(),
            tau in prop::array::uniform6(-50.0f64..50.0),
            gain in prop::array::uniform6(-3.0f64..3.0),
            offset in prop::array::uniform6(-5.0f64..5.0),
        ) {
            // Property: a body-frame law d_b = law(ν) gives the same q̈ as the configuration-frame force
            // d_q = J⁻ᵀ d_b applied as an offset.
            let (q, qd) = state;
            let auv = remus();
            let body = DisturbanceLaw { velocity_gain: gain, offset, frame: DisturbanceFrame::Body };
            let nu = auv.body_velocity(&q, &qd).unwrap();
            let mut d_b = [0.0; 6];
            body.eval(&nu, &mut d_b);
            let d_q = j_inv_transpose(&q) * Vector6::from(d_b);
            let conf = DisturbanceLaw {
                velocity_gain: [0.0; 6],
                offset: [0, 1, 2, 3, 4, 5].map(|k| d_q[k]),
                frame: DisturbanceFrame::Configuration,
            };
            let (mut a_body, mut a_conf) = ([0.0; 6], [0.0; 6]);
            auv.acceleration(&q, &qd, &tau, &body, &mut a_body).unwrap();
            auv.acceleration(&q, &qd, &tau, &conf, &mut a_conf).unwrap();
            let diff = (Vector6::from(a_body) - Vector6::from(a_conf)).norm();
            let scale = Vector6::from(a_body).norm() + 1.0;
            prop_assert!(diff <= 1e-11 * scale, "q̈ differ by {diff}: {a_body:?} vs {a_conf:?}");
        }

        #[test]
        fn coriolis_matrix_is_skew_and_matches_fast_product(nu in prop::array::uniform6(-3.0f64..3.0)) {
            // Property: C(ν) is skew-symmetric, its Munk entries are zero in C_A, and the allocation-free
            // C(ν)ν of the hot loop equals the matrix product.
            let auv = remus();
            let c = auv.coriolis_matrix(&nu);
            prop_assert!((c + c.transpose()).norm() <= 1e-12 * (1.0 + c.norm()));
            let c_a = c - skew_coriolis(&auv.body.m_rb, &nu);
            for &(i, j) in &MUNK_ENTRIES {
                prop_assert_eq!(c_a[(i, j)], 0.0);
            }
            let slow = c * Vector6::from(nu);
            let fast = Vector6::from(auv.coriolis_times_nu(&nu));
            prop_assert!((slow - fast).norm() <= 1e-12 * (1.0 + slow.norm()), "{slow} vs {fast}");
        }
    }

    #[test]
    fn el_mdot_minus_2c_is_skew_symmetric_along_a_trajectory() {
        // Property: Ṁ* − 2C* is skew-symmetric along a trajectory (Ṁ* by central differences in time).
        // Since Ṁ* is symmetric, (Ṁ*−2C*) + (Ṁ*−2C*)ᵀ = 2(Ṁ* − C* − C*ᵀ). Ṁ* comes from the five-point
        // central difference on the RK4 samples (h = 1 ms): its truncation error h⁴/30 · ‖d⁵M*/dt⁵‖ and its
        // rounding ε‖M*‖/h are both ≈ 10⁻¹¹ · ‖Ṁ*‖ here (measured ≤ 6·10⁻¹¹; the three-point difference is
        // at 5·10⁻⁶, truncation-bound), and RK4's O(h⁵) local error is smaller still. The tolerance
        // 10⁻⁸ · ‖Ṁ*‖ is 100× above that and 10⁸× below what a wrong J̇ or a non-skew C gives (≈ ‖Ṁ*‖).
        let auv = remus();
        let dt = 1e-3;
        let mut q = [0.5, -0.2, 1.0, 0.3, 0.2, 0.1];
        let mut qd = [1.0, 0.3, -0.2, 0.6, -0.4, 0.5];
        let mut traj = vec![(q, qd)];
        for k in 0..1000 {
            rk4_step(
                &auv,
                k as f64 * dt,
                dt,
                &mut q,
                &mut qd,
                &probe_tau,
                &DisturbanceLaw::NONE,
            );
            traj.push((q, qd));
        }
        let mut checked = 0;
        for k in (50..1000).step_by(50) {
            let m_at = |j: usize| auv.el_terms(&traj[j].0, &[0.0; 6]).unwrap().m;
            let m_dot =
                (m_at(k - 2) - m_at(k - 1) * 8.0 + m_at(k + 1) * 8.0 - m_at(k + 2)) / (12.0 * dt);
            let c = auv.el_terms(&traj[k].0, &traj[k].1).unwrap().c;
            let n = &m_dot - &c * 2.0;
            let sym = (&n + n.transpose()).norm();
            assert!(
                m_dot.norm() > 1.0,
                "trajectory too slow to test anything: ‖Ṁ*‖ = {}",
                m_dot.norm()
            );
            assert!(
                sym <= 1e-8 * m_dot.norm(),
                "step {k}: ‖(Ṁ*−2C*) + (Ṁ*−2C*)ᵀ‖ = {sym}, ‖Ṁ*‖ = {}",
                m_dot.norm()
            );
            checked += 1;
        }
        assert_eq!(checked, 19);
    }

    #[test]
    fn pitch_at_90_degrees_is_an_error_never_nan() {
        // Property: θ = ±90° (and within PITCH_COS_MIN of it) returns PitchSingularity, and θ = 89° is finite.
        let auv = remus();
        let qd = [1.0, 0.2, -0.1, 0.3, 0.2, -0.4];
        let tau = [10.0, -3.0, 2.0, 0.1, 0.5, -0.7];
        for th in [
            90f64.to_radians(),
            -90f64.to_radians(),
            core::f64::consts::FRAC_PI_2 + 1e-8,
            270f64.to_radians(),
        ] {
            let q = [0.0, 0.0, 0.0, 0.2, th, 0.3];
            let mut qdd = [0.0; 6];
            let err = auv
                .acceleration(&q, &qd, &tau, &DisturbanceLaw::NONE, &mut qdd)
                .unwrap_err();
            match err {
                ModelError::PitchSingularity { pitch_deg } => {
                    assert!((pitch_deg - th.to_degrees()).abs() < 1e-9, "{pitch_deg}")
                }
                other => panic!("expected PitchSingularity, got {other:?}"),
            }
            assert_eq!(qdd, [0.0; 6], "qdd must be left untouched on error");
            assert!(matches!(
                auv.el_terms(&q, &qd),
                Err(ModelError::PitchSingularity { .. })
            ));
            assert!(matches!(
                auv.body_velocity(&q, &qd),
                Err(ModelError::PitchSingularity { .. })
            ));
        }
        for th in [89f64.to_radians(), -89f64.to_radians()] {
            let q = [0.0, 0.0, 0.0, 0.2, th, 0.3];
            let mut qdd = [0.0; 6];
            let body = DisturbanceLaw {
                frame: DisturbanceFrame::Body,
                ..DisturbanceLaw::NONE
            };
            for dist in [DisturbanceLaw::NONE, body] {
                auv.acceleration(&q, &qd, &tau, &dist, &mut qdd).unwrap();
                assert!(qdd.iter().all(|v| v.is_finite()), "{qdd:?}");
            }
            let el = auv.el_terms(&q, &qd).unwrap();
            assert!(
                el.m.iter()
                    .chain(el.c.iter())
                    .chain(el.h.iter())
                    .chain(el.g.iter())
                    .all(|v| v.is_finite())
            );
            assert!(
                auv.body_velocity(&q, &qd)
                    .unwrap()
                    .iter()
                    .all(|v| v.is_finite())
            );
        }
    }

    /// `½ νᵀ M ν + U(η)`, `U = W (x_g sθ − y_g cθ sφ − z_g cθ cφ)`, the potential whose J-gradient is `g(η)`.
    fn energy(auv: &Auv, q: &[f64; 6], qd: &[f64; 6]) -> f64 {
        let p = auv.params();
        let nu = Vector6::from(auv.body_velocity(q, qd).unwrap());
        let (sphi, cphi) = libm::sincos(q[3]);
        let (sth, cth) = libm::sincos(q[4]);
        let u = p.mass * p.gravity * (p.xg * sth - p.yg * cth * sphi - p.zg * cth * cphi);
        0.5 * nu.dot(&(auv.body_mass_matrix() * nu)) + u
    }

    #[test]
    fn free_motion_energy_does_not_grow() {
        // Property: with τ = 0 and no disturbance, ½νᵀMν + U never grows (dE/dt = −νᵀD(ν)ν ≤ 0) and falls
        // overall; C(ν) skew and g = ∇U do no work. Checked for the REMUS CG and for an off-axis CG.
        let off_axis = AuvParams {
            xg: 0.01,
            yg: -0.005,
            ..AuvParams::default()
        };
        for params in [AuvParams::default(), off_axis] {
            let auv = Auv::new(params).unwrap();
            let dt = 1e-3;
            let mut q = [0.0, 0.0, 0.0, 0.4, -0.3, 0.2];
            let mut qd = [1.5, -0.5, 0.3, 1.0, 0.5, -0.8];
            let e0 = energy(&auv, &q, &qd);
            let kinetic0 = e0 - energy(&auv, &q, &[0.0; 6]);
            let mut e_prev = e0;
            for k in 0..3000 {
                rk4_step(
                    &auv,
                    k as f64 * dt,
                    dt,
                    &mut q,
                    &mut qd,
                    &|_| [0.0; 6],
                    &DisturbanceLaw::NONE,
                );
                let e = energy(&auv, &q, &qd);
                assert!(
                    e <= e_prev + 1e-10 * e0.abs(),
                    "step {k}: energy rose from {e_prev} to {e}"
                );
                e_prev = e;
            }
            // In 3 s the damping (time constants 1 to 20 s) removes well over half the kinetic energy.
            assert!(e_prev < e0 - 0.5 * kinetic0, "{e0} → {e_prev}");
        }
    }

    #[test]
    fn undamped_free_motion_conserves_energy() {
        // Property: with D = 0, no drag, τ = 0 and no disturbance, ½νᵀMν + U is conserved (C(ν) is skew and
        // g = ∇U in the J-metric, so neither does work), for an off-axis CG too. RK4 with dt = 1 ms drifts by
        // O(dt⁴) per unit time, ≈ 10⁻¹² relative here; the tolerance is 10⁻⁹ of the initial energy.
        let undamped = AuvParams {
            linear_damping: [0.0; 6],
            quadratic_drag: [0.0; 6],
            ..AuvParams::default()
        };
        let off_axis = AuvParams {
            xg: 0.01,
            yg: -0.005,
            ..undamped.clone()
        };
        for params in [undamped, off_axis] {
            let auv = Auv::new(params).unwrap();
            let dt = 1e-3;
            let mut q = [0.0, 0.0, 0.0, 0.4, -0.3, 0.2];
            let mut qd = [1.5, -0.5, 0.3, 1.0, 0.5, -0.8];
            let e0 = energy(&auv, &q, &qd);
            for k in 0..3000 {
                rk4_step(
                    &auv,
                    k as f64 * dt,
                    dt,
                    &mut q,
                    &mut qd,
                    &|_| [0.0; 6],
                    &DisturbanceLaw::NONE,
                );
                let e = energy(&auv, &q, &qd);
                assert!(
                    (e - e0).abs() <= 1e-9 * e0.abs(),
                    "step {k}: energy {e0} → {e}"
                );
            }
        }
    }

    #[test]
    fn restoring_term_is_the_gradient_of_the_potential() {
        // Property: G*(q) = ∂U/∂q with U = W (x_g sθ − y_g cθ sφ − z_g cθ cφ), checked by central differences
        // (h = 10⁻⁶: error ≈ h² |U‴| + ε |U| / h ≈ 10⁻¹⁰; tolerance 10⁻⁷) at several attitudes and CG positions.
        let cgs = [(0.0, 0.0, 0.02), (0.01, -0.005, 0.02), (-0.03, 0.02, -0.01)];
        let attitudes = [[0.3, -0.2, 0.1], [-1.2, 0.9, 2.5], [2.8, -1.3, -0.7]];
        for (xg, yg, zg) in cgs {
            let auv = Auv::new(AuvParams {
                xg,
                yg,
                zg,
                ..AuvParams::default()
            })
            .unwrap();
            for att in attitudes {
                let q = [1.0, 2.0, 3.0, att[0], att[1], att[2]];
                let g = auv.el_terms(&q, &[0.0; 6]).unwrap().g;
                let h = 1e-6;
                for k in 0..6 {
                    let (mut qp, mut qm) = (q, q);
                    qp[k] += h;
                    qm[k] -= h;
                    let grad =
                        (energy(&auv, &qp, &[0.0; 6]) - energy(&auv, &qm, &[0.0; 6])) / (2.0 * h);
                    assert!(
                        (g[k] - grad).abs() < 1e-7,
                        "cg {:?}, q {q:?}: G*[{k}] = {} vs ∂U = {grad}",
                        (xg, yg, zg),
                        g[k]
                    );
                }
            }
        }
    }

    #[test]
    fn upright_vehicle_at_rest_stays_at_rest_and_roll_is_restored() {
        // Property: neutral buoyancy and CG below CB: η = 0, η̇ = 0, τ = 0 is an equilibrium, and a roll or pitch
        // angle produces an acceleration back towards upright.
        let auv = remus();
        let mut qdd = [1.0; 6];
        auv.acceleration(
            &[1.0, 2.0, 3.0, 0.0, 0.0, 0.7],
            &[0.0; 6],
            &[0.0; 6],
            &DisturbanceLaw::NONE,
            &mut qdd,
        )
        .unwrap();
        assert_eq!(qdd, [0.0; 6]);
        auv.acceleration(
            &[0.0, 0.0, 0.0, 0.2, 0.0, 0.0],
            &[0.0; 6],
            &[0.0; 6],
            &DisturbanceLaw::NONE,
            &mut qdd,
        )
        .unwrap();
        assert!(qdd[3] < 0.0, "{qdd:?}");
        auv.acceleration(
            &[0.0, 0.0, 0.0, 0.0, 0.2, 0.0],
            &[0.0; 6],
            &[0.0; 6],
            &DisturbanceLaw::NONE,
            &mut qdd,
        )
        .unwrap();
        assert!(qdd[4] < 0.0, "{qdd:?}");
    }

    #[test]
    fn kinematics_match_nalgebra_rotation_and_finite_differences() {
        // Property: R_zyx is nalgebra's roll-pitch-yaw rotation, and T⁻¹ maps Euler rates to the body rate ω
        // defined by Ṙ = R S(ω) (checked by central differences, h = 10⁻⁶, tolerance 10⁻⁷ ≈ h² + ε/h).
        let q = [0.0, 0.0, 0.0, 0.7, -0.4, 2.1];
        let rates = [0.3, -0.5, 0.8];
        let att = Attitude::new(&q).unwrap();
        let reference = nalgebra::Rotation3::from_euler_angles(q[3], q[4], q[5]);
        assert!((att.r_matrix() - reference.matrix()).norm() < 1e-14);
        let h = 1e-6;
        let at = |s: f64| {
            let qs = [
                0.0,
                0.0,
                0.0,
                q[3] + s * rates[0],
                q[4] + s * rates[1],
                q[5] + s * rates[2],
            ];
            Attitude::new(&qs).unwrap().r_matrix()
        };
        let r_dot = (at(h) - at(-h)) / (2.0 * h);
        let s_omega = att.r_matrix().transpose() * r_dot;
        let omega = Vector3::new(s_omega[(2, 1)], s_omega[(0, 2)], s_omega[(1, 0)]);
        let nu = att.body_velocity(&[0.0, 0.0, 0.0, rates[0], rates[1], rates[2]]);
        assert!(
            (omega - Vector3::new(nu[3], nu[4], nu[5])).norm() < 1e-7,
            "{omega} vs {nu:?}"
        );
    }

    #[test]
    fn invalid_parameters_are_named_and_non_spd_mass_is_rejected() {
        // Property: invalid_fields names each bad field, and new() returns SingularInertia instead of panicking
        // when M is not finite and SPD.
        let bad = AuvParams {
            mass: -1.0,
            iz: f64::NAN,
            zg: f64::INFINITY,
            added_mass: [0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
            quadratic_drag: [0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0],
            gravity: -9.81,
            ..AuvParams::default()
        };
        assert_eq!(
            bad.invalid_fields(),
            vec![
                "mass",
                "iz",
                "zg",
                "added_mass",
                "quadratic_drag",
                "gravity"
            ]
        );
        assert_eq!(Auv::new(bad), Err(ModelError::SingularInertia));
        let negative_added = AuvParams {
            added_mass: [-40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..AuvParams::default()
        };
        assert_eq!(Auv::new(negative_added), Err(ModelError::SingularInertia));
        let nan_inertia = AuvParams {
            ix: f64::NAN,
            ..AuvParams::default()
        };
        assert_eq!(Auv::new(nan_inertia), Err(ModelError::SingularInertia));
    }

    #[test]
    fn params_deserialize_with_defaults_and_reject_unknown_fields() {
        // Property: a partial parameter set keeps REMUS 100 defaults for the rest; an unknown field is an error.
        let p: AuvParams = serde_json::from_str(r#"{"mass": 40.0, "zg": 0.03}"#).unwrap();
        assert_eq!(
            p,
            AuvParams {
                mass: 40.0,
                zg: 0.03,
                ..AuvParams::default()
            }
        );
        assert!(serde_json::from_str::<AuvParams>(r#"{"mas": 40.0}"#).is_err());
        // serde_json without its `float_roundtrip` feature may parse a float 1 ulp off, so compare to 2 ulp.
        let round: AuvParams =
            serde_json::from_str(&serde_json::to_string(&AuvParams::default()).unwrap()).unwrap();
        let numbers = |p: &AuvParams| {
            let mut v = vec![p.mass, p.ix, p.iy, p.iz, p.xg, p.yg, p.zg, p.gravity];
            v.extend(
                p.added_mass
                    .iter()
                    .chain(&p.linear_damping)
                    .chain(&p.quadratic_drag),
            );
            v
        };
        for (a, b) in numbers(&round)
            .into_iter()
            .zip(numbers(&AuvParams::default()))
        {
            assert!((a - b).abs() <= 2.0 * f64::EPSILON * b.abs(), "{a} vs {b}");
        }
    }

    #[test]
    #[ignore = "timing report, not a check: cargo test --release -- --ignored --nocapture"]
    fn time_acceleration_calls() {
        // Not a property: prints the mean time of one `acceleration` call (meaningful in release builds only).
        use std::hint::black_box;
        let auv = remus();
        let dist = DisturbanceLaw {
            velocity_gain: [1.0, 0.5, 0.2, 0.0, 0.0, 0.0],
            ..DisturbanceLaw::NONE
        };
        let mut q = [0.1, 0.2, 0.3, 0.1, 0.2, 0.3];
        let qd = [1.0, 0.2, -0.1, 0.3, 0.2, -0.4];
        let tau = [10.0, -3.0, 2.0, 0.1, 0.5, -0.7];
        let mut qdd = [0.0; 6];
        let mut sink = 0.0;
        let n = 5_000_000;
        let start = std::time::Instant::now();
        for i in 0..n {
            q[5] = i as f64 * 1e-7;
            auv.acceleration(
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
                black_box(&dist),
                &mut qdd,
            )
            .unwrap();
            sink += qdd[0];
        }
        let ns = start.elapsed().as_secs_f64() * 1e9 / n as f64;
        black_box(sink);
        println!("Auv::acceleration: {ns:.1} ns/call over {n} calls");
    }
}
