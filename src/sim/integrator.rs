//! Classic fixed-step fourth-order Runge–Kutta, separate from the problem it integrates
//! (diffsol's split): the problem writes its derivative in place, the method owns its stages.

/// A first-order system ẋ = f(t, x) whose derivative may fail.
pub trait OdeSystem {
    /// Why a derivative could not be evaluated.
    type Error;
    /// Write f(t, x) into `dx`.
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error>;
}

/// RK4 stage buffers, reused across steps so stepping never allocates.
#[derive(Clone, Debug, Default)]
pub struct Rk4 {
    k: [Vec<f64>; 4],
    x_stage: Vec<f64>,
}

impl Rk4 {
    /// Buffers for a state of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; n]),
            x_stage: vec![0.0; n],
        }
    }

    /// One step from `(t, x)` to `t + dt`, written into `x_next` (same length as `x`).
    pub fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        dt: f64,
        x: &[f64],
        x_next: &mut [f64],
    ) -> Result<(), S::Error> {
        let n = x.len();
        for k in &mut self.k {
            k.resize(n, 0.0);
        }
        self.x_stage.resize(n, 0.0);
        let [k1, k2, k3, k4] = &mut self.k;
        let xs = &mut self.x_stage;
        sys.rhs(t, x, k1)?;
        for j in 0..n {
            xs[j] = x[j] + 0.5 * dt * k1[j];
        }
        sys.rhs(t + 0.5 * dt, xs, k2)?;
        for j in 0..n {
            xs[j] = x[j] + 0.5 * dt * k2[j];
        }
        sys.rhs(t + 0.5 * dt, xs, k3)?;
        for j in 0..n {
            xs[j] = x[j] + dt * k3[j];
        }
        sys.rhs(t + dt, xs, k4)?;
        for j in 0..n {
            x_next[j] = x[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        Ok(())
    }
}
