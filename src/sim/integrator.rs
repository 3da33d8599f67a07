//! Classic fixed-step fourth-order Runge–Kutta, separate from the problem it integrates
//! (diffsol's split): the problem writes its derivative in place, the method owns its stages.

use super::parallel::over_pieces;

/// A first-order system ẋ = f(t, x) whose derivative may fail.
pub trait OdeSystem {
    /// Why a derivative could not be evaluated.
    type Error;
    /// Write f(t, x) into `dx`.
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error>;

    /// Whether the method's state-long updates are large enough to spread over threads (the bits
    /// are the same either way).
    fn threads(&self) -> bool {
        false
    }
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
        // Zipped loops: no bounds checks, so the combinations vectorise; each element's
        // arithmetic is the same expression in the same order as written out per index.
        let threads = sys.threads();
        let stage = |xs: &mut [f64], h: f64, k: &[f64]| {
            over_pieces(threads, xs, |at, xs| {
                for ((xs, &x), &k) in xs.iter_mut().zip(&x[at..]).zip(&k[at..]) {
                    *xs = x + h * k;
                }
            });
        };
        sys.rhs(t, x, k1)?;
        stage(xs, 0.5 * dt, k1);
        sys.rhs(t + 0.5 * dt, xs, k2)?;
        stage(xs, 0.5 * dt, k2);
        sys.rhs(t + 0.5 * dt, xs, k3)?;
        stage(xs, dt, k3);
        sys.rhs(t + dt, xs, k4)?;
        let h = dt / 6.0;
        let (k1, k2, k3, k4) = (&*k1, &*k2, &*k3, &*k4);
        over_pieces(threads, x_next, |at, x_next| {
            for ((((xn, &x), &a), &b), (&c, &d)) in x_next
                .iter_mut()
                .zip(&x[at..])
                .zip(&k1[at..])
                .zip(&k2[at..])
                .zip(k3[at..].iter().zip(&k4[at..]))
            {
                *xn = x + h * (a + 2.0 * b + 2.0 * c + d);
            }
        });
        Ok(())
    }
}
