//! Point mass in `m` dimensions: `mass · q̈ + d = τ`.

use super::{DisturbanceLaw, ElTerms};
use nalgebra::{DMatrix, DVector};

/// A point mass (double integrator) in 1 to 6 dimensions.
#[derive(Clone, Debug, PartialEq)]
pub struct DoubleIntegrator {
    /// Configuration dimension m (1..=6).
    pub dim: usize,
    /// Mass [kg] (default: 1).
    pub mass: f64,
}

impl DoubleIntegrator {
    /// `q̈ = (τ − d) / mass`.
    #[inline]
    pub fn acceleration(&self, qd: &[f64], tau: &[f64], dist: &DisturbanceLaw, qdd: &mut [f64]) {
        let inv_mass = 1.0 / self.mass;
        let coordinates = qdd
            .iter_mut()
            .zip(qd)
            .zip(tau)
            .zip(dist.velocity_gain.iter().zip(&dist.offset))
            .take(self.dim);
        for (((qdd, &qd), &tau), (&gain, &offset)) in coordinates {
            let d = gain * qd + offset;
            *qdd = (tau - d) * inv_mass;
        }
    }

    /// `M = mass·I`, `C = H = G = 0`.
    pub fn el_terms(&self) -> ElTerms {
        let m = self.dim;
        ElTerms {
            m: DMatrix::identity(m, m) * self.mass,
            c: DMatrix::zeros(m, m),
            h: DVector::zeros(m),
            g: DVector::zeros(m),
        }
    }
}
