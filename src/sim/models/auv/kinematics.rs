//! Euler-angle kinematics `J(η) = blockdiag(R_zyx(φ, θ, ψ), T_zyx(φ, θ))`: the attitude's sines and cosines
//! computed once per evaluation, and the products with `J`, `Jᵀ`, `J⁻¹` and `J̇` that the dynamics need.

use super::PITCH_COS_MIN;
use crate::sim::lanes::Real;
use crate::sim::models::ModelError;
use nalgebra::{Matrix3, Vector3};

/// `S(a)` with `S(a) b = a × b`.
pub(super) fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[inline(always)]
pub(super) fn cross<S: Real>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The sines and cosines of one attitude (or of one per lane), computed once, and the pieces of
/// `J(η)` built from them.
#[derive(Clone, Copy)]
pub(super) struct Attitude<S = f64> {
    pub(super) sphi: S,
    pub(super) cphi: S,
    pub(super) sth: S,
    pub(super) cth: S,
    pub(super) tth: S,
    /// `1 / cos θ`.
    pub(super) inv_cth: S,
    /// `R_zyx(φ, θ, ψ)`, body to world, row-major.
    pub(super) r: [[S; 3]; 3],
}

impl<S: Real> Attitude<S> {
    /// `None` when `|cos θ|` is below [`PITCH_COS_MIN`] (in some lane).
    #[inline(always)]
    pub(super) fn of(q: &[S]) -> Option<Self> {
        let (sphi, cphi) = q[3].sincos();
        let (sth, cth) = q[4].sincos();
        // NaN passes this test on purpose: a non-finite state is the integrator's to report, not a singularity.
        if cth.any_abs_below(PITCH_COS_MIN) {
            return None;
        }
        let (spsi, cpsi) = q[5].sincos();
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
        Some(Self {
            sphi,
            cphi,
            sth,
            cth,
            tth: sth / cth,
            inv_cth: S::splat(1.0) / cth,
            r,
        })
    }

    #[inline(always)]
    pub(super) fn r_mul(&self, v: [S; 3]) -> [S; 3] {
        let r = &self.r;
        [
            r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
        ]
    }

    #[inline(always)]
    pub(super) fn rt_mul(&self, v: [S; 3]) -> [S; 3] {
        let r = &self.r;
        [
            r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
            r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
            r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
        ]
    }

    /// `ν = J⁻¹ η̇`, with `T⁻¹ = [[1, 0, −sθ], [0, cφ, cθ sφ], [0, −sφ, cθ cφ]]`.
    #[inline(always)]
    pub(super) fn body_velocity(&self, qd: &[S]) -> [S; 6] {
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
    pub(super) fn jt_mul(&self, f: &[S; 6]) -> [S; 6] {
        let lin = self.rt_mul([f[0], f[1], f[2]]);
        let (a, b, c) = (f[3], f[4], f[5]);
        let inv_cth = self.inv_cth;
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
    pub(super) fn eta_ddot(&self, qd: &[S], nu: &[S; 6], nud: &[S; 6], qdd: &mut [S]) {
        let v1 = [nu[0], nu[1], nu[2]];
        let w = [nu[3], nu[4], nu[5]];
        let wxv = cross(w, v1);
        let lin = self.r_mul([nud[0] + wxv[0], nud[1] + wxv[1], nud[2] + wxv[2]]);
        let (phid, thd) = (qd[3], qd[4]);
        let inv_cth = self.inv_cth;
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
}

impl Attitude<f64> {
    /// The attitude of `q`, or the pitch singularity.
    #[inline(always)]
    pub(super) fn new(q: &[f64]) -> Result<Self, ModelError> {
        Self::of(q).ok_or_else(|| ModelError::PitchSingularity {
            pitch_deg: q[4].to_degrees(),
        })
    }

    pub(super) fn r_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.r[i][j])
    }

    pub(super) fn t_inv_matrix(&self) -> Matrix3<f64> {
        let (sp, cp, st, ct) = (self.sphi, self.cphi, self.sth, self.cth);
        Matrix3::new(1.0, 0.0, -st, 0.0, cp, ct * sp, 0.0, -sp, ct * cp)
    }

    /// `Ṫ_zyx` for Euler rates `φ̇, θ̇`.
    pub(super) fn t_dot_matrix(&self, phid: f64, thd: f64) -> Matrix3<f64> {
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
