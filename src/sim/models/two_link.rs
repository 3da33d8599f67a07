//! Planar two-link manipulator (m = 2) in joint space, the textbook model with gravity and viscous
//! joint friction (e.g. Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*, §7.4).
//! Joint angles `q = [q1, q2]` [rad]; `q1` is measured from the horizontal, `q2` relative to link 1.

use super::{DisturbanceLaw, ElTerms, ModelError};
use nalgebra::{DMatrix, DVector};

/// Physical parameters of a two-link arm. Every field may be overridden per follower.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TwoLinkParams {
    /// Mass of link 1 [kg] (default: 1.0).
    pub m1: f64,
    /// Mass of link 2 [kg] (default: 1.0).
    pub m2: f64,
    /// Length of link 1 [m] (default: 1.0).
    pub l1: f64,
    /// Length of link 2 [m] (default: 1.0).
    pub l2: f64,
    /// Distance from joint 1 to the centre of mass of link 1 [m] (default: 0.5).
    pub lc1: f64,
    /// Distance from joint 2 to the centre of mass of link 2 [m] (default: 0.5).
    pub lc2: f64,
    /// Inertia of link 1 about its centre of mass [kg·m²] (default: 1/12).
    pub i1: f64,
    /// Inertia of link 2 about its centre of mass [kg·m²] (default: 1/12).
    pub i2: f64,
    /// Gravitational acceleration [m/s²] (default: 9.81).
    pub gravity: f64,
    /// Viscous friction of joint 1 [N·m·s/rad] (default: 0.5).
    pub friction1: f64,
    /// Viscous friction of joint 2 [N·m·s/rad] (default: 0.5).
    pub friction2: f64,
}

impl Default for TwoLinkParams {
    fn default() -> Self {
        Self {
            m1: 1.0,
            m2: 1.0,
            l1: 1.0,
            l2: 1.0,
            lc1: 0.5,
            lc2: 0.5,
            i1: 1.0 / 12.0,
            i2: 1.0 / 12.0,
            gravity: 9.81,
            friction1: 0.5,
            friction2: 0.5,
        }
    }
}

impl TwoLinkParams {
    /// Names of parameters that must be positive and are not.
    pub fn invalid_fields(&self) -> Vec<&'static str> {
        let positive = [
            ("m1", self.m1),
            ("m2", self.m2),
            ("l1", self.l1),
            ("l2", self.l2),
            ("lc1", self.lc1),
            ("lc2", self.lc2),
            ("i1", self.i1),
            ("i2", self.i2),
        ];
        let non_negative = [
            ("gravity", self.gravity),
            ("friction1", self.friction1),
            ("friction2", self.friction2),
        ];
        positive
            .iter()
            .filter(|(_, v)| !(v.is_finite() && *v > 0.0))
            .chain(
                non_negative
                    .iter()
                    .filter(|(_, v)| !(v.is_finite() && *v >= 0.0)),
            )
            .map(|(n, _)| *n)
            .collect()
    }
}

/// `(M, C, H, G)` of the arm at one state.
type ArmTerms = ([[f64; 2]; 2], [[f64; 2]; 2], [f64; 2], [f64; 2]);

/// A two-link arm with its constant inertia coefficients precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoLinkArm {
    /// The physical parameters.
    pub params: TwoLinkParams,
    // M11 = a + 2b cos q2, M12 = c + b cos q2, M22 = c.
    a: f64,
    b: f64,
    c: f64,
}

impl TwoLinkArm {
    /// Precompute the inertia coefficients.
    pub fn new(params: TwoLinkParams) -> Self {
        let p = &params;
        let a = p.i1 + p.i2 + p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2);
        let b = p.m2 * p.l1 * p.lc2;
        let c = p.i2 + p.m2 * p.lc2 * p.lc2;
        Self { params, a, b, c }
    }

    /// `(M, C, H, G)` as fixed arrays, shared by `acceleration` and `el_terms`.
    #[inline]
    fn terms(&self, q: &[f64], qd: &[f64]) -> ArmTerms {
        let p = &self.params;
        let (s2, c2) = libm::sincos(q[1]);
        let c1 = libm::cos(q[0]);
        let c12 = libm::cos(q[0] + q[1]);
        let m = [
            [self.a + 2.0 * self.b * c2, self.c + self.b * c2],
            [self.c + self.b * c2, self.c],
        ];
        let h = self.b * s2;
        let c = [[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]];
        let fric = [p.friction1 * qd[0], p.friction2 * qd[1]];
        let g = [
            (p.m1 * p.lc1 + p.m2 * p.l1) * p.gravity * c1 + p.m2 * p.lc2 * p.gravity * c12,
            p.m2 * p.lc2 * p.gravity * c12,
        ];
        (m, c, fric, g)
    }

    /// `q̈ = M⁻¹ (τ − d − C q̇ − H − G)`.
    #[inline]
    pub fn acceleration(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        dist: &DisturbanceLaw,
        qdd: &mut [f64],
    ) -> Result<(), ModelError> {
        let (m, c, h, g) = self.terms(q, qd);
        let mut rhs = [0.0; 2];
        for k in 0..2 {
            let d = dist.velocity_gain[k] * qd[k] + dist.offset[k];
            rhs[k] = tau[k] - d - (c[k][0] * qd[0] + c[k][1] * qd[1]) - h[k] - g[k];
        }
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        if !(det.is_finite() && det > 0.0) {
            return Err(ModelError::SingularInertia);
        }
        qdd[0] = (m[1][1] * rhs[0] - m[0][1] * rhs[1]) / det;
        qdd[1] = (m[0][0] * rhs[1] - m[1][0] * rhs[0]) / det;
        Ok(())
    }

    /// `M, C, H, G` at `(q, q̇)`.
    pub fn el_terms(&self, q: &[f64], qd: &[f64]) -> ElTerms {
        let (m, c, h, g) = self.terms(q, qd);
        ElTerms {
            m: DMatrix::from_fn(2, 2, |r, k| m[r][k]),
            c: DMatrix::from_fn(2, 2, |r, k| c[r][k]),
            h: DVector::from_column_slice(&h),
            g: DVector::from_column_slice(&g),
        }
    }

    /// Cartesian positions of the elbow and the tip for drawing, with the base at the origin [m].
    pub fn joint_positions(&self, q: &[f64]) -> ([f64; 2], [f64; 2]) {
        let p = &self.params;
        let (s1, c1) = libm::sincos(q[0]);
        let (s12, c12) = libm::sincos(q[0] + q[1]);
        let elbow = [p.l1 * c1, p.l1 * s1];
        (elbow, [elbow[0] + p.l2 * c12, elbow[1] + p.l2 * s12])
    }
}
