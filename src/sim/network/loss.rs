//! Packet loss: each message on an arc is dropped independently with probability p, the receiver
//! holding the last one that arrived.
//!
//! The draw for (arc, step) is a hash of the scenario's seed, the arc's key and the step index (a
//! counter-based stream, splitmix64), not a sequential generator: the same message is lost on
//! every rerun, after a rewind, and whatever else the run draws, so snapshots need no generator state.

/// A loss gate with drop probability `p` ∈ [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loss {
    /// Drop probability.
    pub probability: f64,
    /// The scenario's seed, mixed into every draw.
    pub seed: u64,
}

impl Loss {
    /// Whether the message sent on arc `key` at step `step` arrives.
    #[inline]
    pub fn passes(&self, key: u64, step: u64) -> bool {
        uniform(self.seed, key, step) >= self.probability
    }
}

/// A uniform number in [0, 1) for (seed, key, step), 53 random bits.
#[inline]
pub fn uniform(seed: u64, key: u64, step: u64) -> f64 {
    let x = splitmix64(
        splitmix64(seed ^ 0x6c6f_7373_5f6e_6574) ^ splitmix64(key.wrapping_add(0x9e37)) ^ step,
    );
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Sebastiano Vigna's splitmix64 finaliser (public domain): a bijective 64-bit mix.
#[inline]
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drop_rate_matches_the_probability() {
        for p in [0.1, 0.5, 0.9] {
            let g = Loss {
                probability: p,
                seed: 7,
            };
            let n = 200_000;
            let lost = (0..n).filter(|&k| !g.passes(3, k)).count() as f64 / n as f64;
            assert!((lost - p).abs() < 0.005, "p = {p}: dropped {lost}");
        }
        let never = Loss {
            probability: 1.0,
            seed: 1,
        };
        assert!((0..10_000).all(|k| !never.passes(0, k)));
    }

    #[test]
    fn arcs_and_seeds_give_different_streams() {
        let a: Vec<bool> = (0..64).map(|k| uniform(1, 2, k) < 0.5).collect();
        let b: Vec<bool> = (0..64).map(|k| uniform(1, 3, k) < 0.5).collect();
        let c: Vec<bool> = (0..64).map(|k| uniform(2, 2, k) < 0.5).collect();
        assert_ne!(a, b);
        assert_ne!(a, c);
    }
}
