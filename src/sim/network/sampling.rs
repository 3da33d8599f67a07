//! Sampled transmission: the sender transmits at `rate` Hz, the receiver holds each sample
//! (zero-order hold) until the next. Samples fall on step instants: the first step of each
//! sampling period transmits.

/// A sampling gate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Rate [Hz].
    pub rate_hz: f64,
    /// Steps per sample when 1/(rate·dt) is a whole number (then exact integer arithmetic).
    period_steps: Option<u64>,
    /// rate · dt: samples per step.
    per_step: f64,
}

impl Sampling {
    /// A gate for `rate_hz` at step `dt` (both positive, validated).
    pub fn new(rate_hz: f64, dt: f64) -> Self {
        let steps = 1.0 / (rate_hz * dt);
        let whole = steps.round();
        let period_steps =
            ((steps - whole).abs() <= 1e-9 * whole && whole >= 1.0).then_some(whole as u64);
        Self {
            rate_hz,
            period_steps,
            per_step: rate_hz * dt,
        }
    }

    /// Whether the sender transmits at step `step` (the first step of a sampling period).
    #[inline]
    pub fn passes(&self, step: u64) -> bool {
        match self.period_steps {
            Some(p) => step.is_multiple_of(p),
            None => {
                step == 0
                    || (step as f64 * self.per_step).floor()
                        != ((step - 1) as f64 * self.per_step).floor()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_periods_transmit_every_period() {
        let g = Sampling::new(100.0, 0.001);
        let sent: Vec<u64> = (0..35).filter(|&k| g.passes(k)).collect();
        assert_eq!(sent, vec![0, 10, 20, 30]);
    }

    #[test]
    fn fractional_periods_keep_the_rate() {
        let g = Sampling::new(30.0, 0.001);
        let n = (0..30_000).filter(|&k| g.passes(k)).count();
        assert_eq!(n, 900);
        // Faster than the step: every step transmits.
        let g = Sampling::new(5000.0, 0.001);
        assert!((0..100).all(|k| g.passes(k)));
    }
}
