//! A bounded history of samples. When full it drops every other sample and doubles its
//! interval, so memory stays under the budget for runs of any length while the whole run stays covered.

use super::metrics::Sample;

/// Bounded-memory recording of a run.
#[derive(Clone, Debug)]
pub struct Recorder {
    samples: Vec<Sample>,
    capacity: usize,
    /// Record every `stride`-th offered sample.
    stride: u64,
    offered: u64,
}

impl Recorder {
    /// Keep at most `capacity` samples (at least 4).
    pub fn new(capacity: usize) -> Self {
        Self {
            samples: Vec::new(),
            capacity: capacity.max(4),
            stride: 1,
            offered: 0,
        }
    }

    /// A recorder whose samples fit `budget_bytes` for a network of `num_followers` and `num_leaders` in dimension `dim`.
    pub fn with_budget(
        budget_bytes: usize,
        num_followers: usize,
        num_leaders: usize,
        dim: usize,
    ) -> Self {
        Self::new(budget_bytes / Self::sample_bytes(num_followers, num_leaders, dim).max(1))
    }

    /// Approximate heap size of one sample [bytes].
    pub fn sample_bytes(num_followers: usize, num_leaders: usize, dim: usize) -> usize {
        let f64s = num_followers * dim * 6 + num_leaders * dim + num_followers * 4 + 8;
        f64s * 8 + std::mem::size_of::<Sample>()
    }

    /// Whether the next offered sample will be kept (so callers can skip measuring it otherwise).
    pub fn wants_next(&self) -> bool {
        self.offered.is_multiple_of(self.stride)
    }

    /// Offer a sample; it is kept if it falls on the current stride.
    pub fn offer(&mut self, s: Sample) {
        if self.wants_next() {
            if self.samples.len() >= self.capacity {
                self.decimate();
            }
            // After decimation the stride doubled; keep this one only if it is on the new grid.
            if self.offered.is_multiple_of(self.stride) {
                self.samples.push(s);
            }
        }
        self.offered += 1;
    }

    /// Skip one offered sample without measuring it (only valid when `wants_next()` is false).
    pub fn skip(&mut self) {
        self.offered += 1;
    }

    fn decimate(&mut self) {
        let mut k = 0;
        self.samples.retain(|_| {
            k += 1;
            (k - 1) % 2 == 0
        });
        self.stride *= 2;
    }

    /// The samples kept, in time order.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// The last sample, if any.
    pub fn last(&self) -> Option<&Sample> {
        self.samples.last()
    }

    /// Drop samples after time `t_secs` (to re-simulate from a scrubbed point).
    pub fn truncate_after(&mut self, t_secs: f64) {
        let keep = self.samples.partition_point(|s| s.t_secs <= t_secs);
        self.samples.truncate(keep);
        self.offered = (keep as u64).saturating_sub(1) * self.stride + 1;
    }

    /// Maximum number of samples kept.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Current stride between kept samples (in offered samples).
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// Forget everything.
    pub fn clear(&mut self) {
        self.samples.clear();
        self.stride = 1;
        self.offered = 0;
    }
}
