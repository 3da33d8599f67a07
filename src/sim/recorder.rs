//! A bounded history of samples. When full it drops every other sample and doubles its
//! interval, so memory stays under the budget for runs of any length while the whole run stays covered.

use super::metrics::Sample;

/// What the channels' state kept at keyframes may cost, as a multiple of the samples' own size.
const KEYFRAME_COST: usize = 4;

/// Bounded-memory recording of a run.
#[derive(Clone, Debug)]
pub struct Recorder {
    samples: Vec<Sample>,
    capacity: usize,
    /// The byte budget and the estimated size of a sample without channel state (`None`: a
    /// count-only recorder).
    budget: Option<(usize, usize)>,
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
            budget: None,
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
        let each = Self::sample_bytes(num_followers, num_leaders, dim).max(1);
        Self {
            budget: Some((budget_bytes, each)),
            ..Self::new(budget_bytes / each)
        }
    }

    /// Every how many offered samples one keeps the channels' state (`channel_bytes` of it) in
    /// its snapshot: the power of two at or above `channel_bytes` / (4 × the size of a sample), so
    /// that the channel state costs at most about 4× the samples, whatever the delay (the
    /// recorder then keeps fewer samples: see [`Self::capacity_for`]). 1 for instant channels
    /// (nothing to keep). Powers of two nest, so runs recording on one grid share keyframes.
    pub fn keyframe_every(&self, channel_bytes: usize) -> u64 {
        let each = self.budget.map_or(1, |(_, each)| each.max(1));
        (channel_bytes.div_ceil(KEYFRAME_COST * each).max(1) as u64).next_power_of_two()
    }

    /// Whether the next offered sample is a keyframe for channels of `channel_bytes`: one kept
    /// sample in `keyframe_every` (decimation thins the keyframes with the samples, so their share
    /// and their memory stay the same).
    pub fn next_is_keyframe(&self, channel_bytes: usize) -> bool {
        self.offered
            .is_multiple_of(self.stride * self.keyframe_every(channel_bytes))
    }

    /// The most samples that fit the budget with channels of `channel_bytes` kept at keyframes:
    /// `capacity` for instant channels, down to about a fifth of it otherwise.
    fn capacity_for(&self, channel_bytes: usize) -> usize {
        match self.budget {
            Some((budget, each)) if channel_bytes > 0 => {
                let per_sample = each + channel_bytes / self.keyframe_every(channel_bytes) as usize;
                (budget / per_sample).clamp(4, self.capacity)
            }
            _ => self.capacity,
        }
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

    /// Offer a sample; it is kept (as the last of [`Self::samples`]) if it falls on the current
    /// stride, and handed back otherwise. `channel_bytes`: what a keyframe's channel state costs
    /// now (see [`Self::keyframe_every`]).
    pub fn offer(&mut self, s: Sample, channel_bytes: usize) -> Option<Sample> {
        let mut back = Some(s);
        if self.wants_next() {
            let capacity = self.capacity_for(channel_bytes);
            while self.samples.len() >= capacity {
                self.decimate(self.keyframe_every(channel_bytes));
            }
            // After decimation the stride doubled; keep this one only if it is on the new grid.
            if self.offered.is_multiple_of(self.stride) {
                self.samples.extend(back.take());
            }
        }
        self.offered += 1;
        back
    }

    /// Skip one offered sample without measuring it (only valid when `wants_next()` is false).
    pub fn skip(&mut self) {
        self.offered += 1;
    }

    /// Drop every other sample and double the stride; of the samples left, every
    /// `keyframe_every`-th keeps its channel state (sample j was offered at j × stride).
    fn decimate(&mut self, keyframe_every: u64) {
        let mut k = 0;
        self.samples.retain(|_| {
            k += 1;
            (k - 1) % 2 == 0
        });
        self.stride *= 2;
        if keyframe_every > 1 {
            for (j, s) in self.samples.iter_mut().enumerate() {
                if !(j as u64).is_multiple_of(keyframe_every) {
                    s.snapshot.network = None;
                }
            }
        }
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
