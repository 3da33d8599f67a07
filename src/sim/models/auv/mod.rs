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

mod hot;
mod kinematics;
mod params;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_water;

pub use hot::AuvLanes;
pub use params::AuvParams;

use super::{CurrentStage, DisturbanceLaw, ElTerms, ModelError};
use crate::sim::lanes::LANES;
use hot::{Disturbance, Hot};
use kinematics::{Attitude, cross, skew};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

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

/// A REMUS-100-class AUV with its constant body mass matrix and inverse precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct Auv {
    params: AuvParams,
    /// Boxed so that `Model` stays small (clippy's `large_enum_variant`); read through one pointer.
    body: Box<BodyMatrices>,
}

/// The constant body-frame matrices of one vehicle. `repr(C)` with the hot loop's constants first
/// (`M⁻¹`, `I_o`, the parameters of `C`, `D` and `g(η)`): one contiguous block per vehicle, not lines
/// scattered over 1.5 kB, which counted at thousands of vehicles (`cargo bench --bench sim`).
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
struct BodyMatrices {
    /// What one evaluation reads.
    hot: Hot<f64>,
    /// How `C_A` is formed.
    added: AddedMass,
    /// `M_RB` about the centre of buoyancy.
    m_rb: Matrix6<f64>,
    /// `M = M_RB + M_A`.
    m: Matrix6<f64>,
    /// `M_A` [kg, kg·m, kg·m²] (`diag(added_mass)` unless a full matrix is given).
    m_a: Matrix6<f64>,
}

/// The added-mass matrix in the form the Coriolis term needs.
// Lives inside the boxed `BodyMatrices`, so the size difference costs nothing in `Model`.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
enum AddedMass {
    /// `diag(added_mass)` with the Munk entries of `C_A` zeroed: Fossen's REMUS, written out by hand.
    DiagonalNoMunk,
    /// A full (or diagonal with Munk moments kept) `M_A`.
    Full {
        /// `M_A` [kg, kg·m, kg·m²].
        m_a: Matrix6<f64>,
        /// Keep the Munk entries of `C_A`.
        munk: bool,
    },
}

impl Auv {
    /// `(|cos θ|, the error)` when the pitch θ = q[4] is beyond `limit_deg`; `None` otherwise, and
    /// for |θ| > π, which no sane step reaches from below 85° (that is a divergence, see [`Self::garbage`]).
    pub fn pitch_guard(q: &[f64], limit_deg: f64) -> Option<(f64, ModelError)> {
        let th = *q.get(4)?;
        if th.abs() > std::f64::consts::PI {
            return None;
        }
        // Called for every follower at every step: far inside the band the answer is None
        // without the two cosines. Below limit − 10⁻⁶ rad (< 90°), cos θ exceeds cos(limit) by at
        // least 10⁻⁶·sin(limit − 10⁻⁶), far more than libm's rounding of either, so the test
        // below would say None too.
        if limit_deg < 90.0 && th.abs() < limit_deg.to_radians() - 1e-6 {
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
        let (m, added) = if params.added_mass_matrix.is_none() && !params.munk_moments {
            let m = m_rb + Matrix6::from_diagonal(&Vector6::from(params.added_mass));
            (m, AddedMass::DiagonalNoMunk)
        } else {
            let m_a = params.added_mass_matrix();
            let munk = params.munk_moments;
            (m_rb + m_a, AddedMass::Full { m_a, munk })
        };
        // Cholesky reads one triangle only: a non-symmetric M must be refused here, not silently symmetrised.
        if !m.iter().all(|v| v.is_finite()) || (m - m.transpose()).amax() > 1e-9 * m.amax() {
            return Err(ModelError::SingularInertia);
        }
        let restoring = (params.buoyancy.is_some()
            || [params.xb, params.yb, params.zb] != [0.0; 3])
            .then(|| {
                let (w, b) = (params.weight(), params.buoyancy_n());
                let moment = [
                    params.xg * w - params.xb * b,
                    params.yg * w - params.yb * b,
                    params.zg * w - params.zb * b,
                ];
                (w - b, moment)
            });
        let m_inv = m.cholesky().ok_or(ModelError::SingularInertia)?.inverse();
        if !m_inv.iter().all(|v| v.is_finite()) {
            return Err(ModelError::SingularInertia);
        }
        let hot = Hot {
            m_inv: std::array::from_fn(|j| std::array::from_fn(|i| m_inv[(i, j)])),
            i_o: [0, 1, 2].map(|i| [0, 1, 2].map(|j| m_rb[(3 + i, 3 + j)])),
            mass: params.mass,
            rg: [params.xg, params.yg, params.zg],
            added: params.added_mass,
            linear_damping: params.linear_damping,
            quadratic_drag: params.quadratic_drag,
            weight: params.mass * params.gravity,
            restoring,
        };
        let m_a = params.added_mass_matrix();
        Ok(Self {
            params,
            body: Box::new(BodyMatrices {
                hot,
                added,
                m_rb,
                m,
                m_a,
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

    /// `C_A(ν_r) ν_r` for any `M_A`, with or without the Munk entries.
    fn added_coriolis_times(&self, nu_r: &[f64; 6]) -> [f64; 6] {
        let munk = matches!(self.body.added, AddedMass::Full { munk: true, .. });
        let c_a = added_coriolis_matrix(&self.body.m_a, nu_r, munk);
        let out = c_a * Vector6::from(*nu_r);
        [out[0], out[1], out[2], out[3], out[4], out[5]]
    }

    /// `C(ν) = C_RB(ν) + C_A(ν)` by Fossen's skew-symmetric formula, Munk entries of `C_A` zeroed unless
    /// `munk_moments` keeps them.
    fn coriolis_matrix(&self, nu: &[f64; 6]) -> Matrix6<f64> {
        let m_a = self.body.m - self.body.m_rb;
        let munk = matches!(self.body.added, AddedMass::Full { munk: true, .. });
        skew_coriolis(&self.body.m_rb, nu) + added_coriolis_matrix(&m_a, nu, munk)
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
        let hot = &self.body.hot;
        let law = Disturbance::of(dist);
        let nu = att.body_velocity(qd);
        let tau_b = Hot::body_force(&att, qd, &nu, tau, &law);
        let g = hot.restoring(&att);
        // One tail (`M⁻¹`, then `J`) for both waters: with a tail per branch, the wasm build ran
        // 12 % slower per evaluation (node, `Auv::acceleration` in a loop: 122 vs 111 ns).
        let rhs = match (&dist.current, &self.body.added) {
            (None, AddedMass::DiagonalNoMunk) => hot.still_water_rhs(&nu, &tau_b, &g),
            (current, _) => self.moving_water_rhs(&att, &nu, &tau_b, &g, current),
        };
        hot.finish(&att, qd, &nu, &rhs, qdd);
        Ok(())
    }

    /// `τ_b − C_RB(ν) ν − C_A(ν_r) ν_r − D(ν_r) ν_r − g(η) + M_A ν̇_c` for any `M_A`, with or without a current.
    #[inline(always)]
    fn moving_water_rhs(
        &self,
        att: &Attitude,
        nu: &[f64; 6],
        tau_b: &[f64; 6],
        g: &[f64; 6],
        current: &Option<CurrentStage>,
    ) -> [f64; 6] {
        let hot = &self.body.hot;
        // M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g = τ with ν_r = ν − ν_c,
        // ν_c = [Rᵀ V_c, 0] and ν̇_c = [Rᵀ V̇_c − ω × Rᵀ V_c, 0] (Fossen 2021, §10.3; no
        // irrotational-current shortcut, since this C_RB depends on the linear velocity).
        let (nu_r, nud_c) = match current {
            Some(cur) => {
                let vc_b = att.rt_mul(cur.velocity_earth);
                let rate_b = att.rt_mul(cur.rate_earth);
                let wxv = cross([nu[3], nu[4], nu[5]], vc_b);
                (
                    [
                        nu[0] - vc_b[0],
                        nu[1] - vc_b[1],
                        nu[2] - vc_b[2],
                        nu[3],
                        nu[4],
                        nu[5],
                    ],
                    Vector6::new(
                        rate_b[0] - wxv[0],
                        rate_b[1] - wxv[1],
                        rate_b[2] - wxv[2],
                        0.0,
                        0.0,
                        0.0,
                    ),
                )
            }
            None => (*nu, Vector6::zeros()),
        };
        let (top, bot) = hot.rigid_coriolis_times_nu(nu);
        let c_a = self.added_coriolis_times(&nu_r);
        let h = hot.damping(&nu_r);
        let inertial = self.body.m_a * nud_c;
        std::array::from_fn(|k| {
            let c_rb = if k < 3 { top[k] } else { bot[k - 3] };
            tau_b[k] - c_rb - c_a[k] - h[k] - g[k] + inertial[k]
        })
    }

    /// Four vehicles evaluated together, one per lane, when they are all Fossen's REMUS form
    /// (diagonal `M_A`, no Munk moments) with the same form of `g(η)`.
    pub fn lanes(vehicles: [&Self; LANES]) -> Option<AuvLanes> {
        if vehicles
            .iter()
            .any(|v| !matches!(v.body.added, AddedMass::DiagonalNoMunk))
        {
            return None;
        }
        AuvLanes::new(vehicles.map(|v| &v.body.hot))
    }

    /// `M*, C*, H*, G*` of eq. (1) in `q = η`, in still water (a current is no part of the EL form): `M* = J⁻ᵀ M J⁻¹`, `C* = J⁻ᵀ (C(ν) − M J⁻¹ J̇) J⁻¹`,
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
        let h_star = j_inv_t * Vector6::from(self.body.hot.damping(&nu));
        let g_star = j_inv_t * Vector6::from(self.body.hot.restoring(&att));
        Ok(ElTerms {
            m: DMatrix::from_column_slice(6, 6, m_star.as_slice()),
            c: DMatrix::from_column_slice(6, 6, c_star.as_slice()),
            h: DVector::from_column_slice(h_star.as_slice()),
            g: DVector::from_column_slice(g_star.as_slice()),
        })
    }
}

/// `C_A(ν)` of `m_a` by the skew-symmetric formula, with the Munk entries zeroed unless `munk`.
fn added_coriolis_matrix(m_a: &Matrix6<f64>, nu: &[f64; 6], munk: bool) -> Matrix6<f64> {
    let mut c_a = skew_coriolis(m_a, nu);
    if !munk {
        for &(i, j) in &MUNK_ENTRIES {
            c_a[(i, j)] = 0.0;
        }
    }
    c_a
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
