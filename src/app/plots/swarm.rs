//! The swarm's summary lines: per recorded sample, the median, 90th percentile and maximum over
//! all followers of the hull distances and the effort, memoised so that a frame computes only the
//! samples it has not seen.

use super::MAX_POINTS;
use crate::sim::metrics::Sample;

/// Median, 90th percentile and maximum of one per-follower quantity at one instant.
pub(super) type Quantiles = [f64; 3];

/// The swarm-wide quantiles of one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct SampleSummary {
    pub(super) hull_position: Quantiles,
    pub(super) hull_configuration: Quantiles,
    pub(super) force: Quantiles,
    pub(super) moment: Quantiles,
}

/// Median, 90th percentile and maximum of the finite values (NaN if none).
fn quantiles(values: &[f64], scratch: &mut Vec<f64>) -> Quantiles {
    scratch.clear();
    scratch.extend(values.iter().copied().filter(|v| v.is_finite()));
    let n = scratch.len();
    if n == 0 {
        return [f64::NAN; 3];
    }
    let mut at = |q: f64| {
        let k = ((q * (n - 1) as f64).round() as usize).min(n - 1);
        let (_, v, _) = scratch.select_nth_unstable_by(k, f64::total_cmp);
        *v
    };
    let p50 = at(0.5);
    let p90 = at(0.9);
    let max = at(1.0);
    [p50, p90, max]
}

/// Swarm-wide quantiles per recorded sample, computed once per sample (recorded samples never
/// change; the app clears the cache when the run is replaced or rewound).
#[derive(Clone, Debug, Default)]
pub struct PlotCache {
    by_time: std::collections::HashMap<u64, SampleSummary>,
    scratch: Vec<f64>,
    /// Text filter of the follower picker.
    pub(super) filter: String,
}

impl PlotCache {
    /// Forget everything (a new run, or a rewind that re-records the same instants).
    pub fn clear(&mut self) {
        self.by_time.clear();
    }

    /// Number of memoised samples.
    pub fn len(&self) -> usize {
        self.by_time.len()
    }

    /// Whether nothing is memoised.
    pub fn is_empty(&self) -> bool {
        self.by_time.is_empty()
    }

    pub(super) fn summary(&mut self, s: &Sample) -> SampleSummary {
        let scratch = &mut self.scratch;
        *self
            .by_time
            .entry(s.t_secs.to_bits())
            .or_insert_with(|| SampleSummary {
                hull_position: quantiles(&s.hull_distance_position, scratch),
                hull_configuration: quantiles(&s.hull_distance_configuration, scratch),
                force: quantiles(&s.force_norm, scratch),
                moment: quantiles(&s.moment_norm, scratch),
            })
    }

    /// Keep only the instants in `keep` once the memo grows well past one window's worth.
    pub(super) fn prune(&mut self, keep: &[&Sample]) {
        if self.by_time.len() > 4 * MAX_POINTS {
            let keys: std::collections::HashSet<u64> =
                keep.iter().map(|s| s.t_secs.to_bits()).collect();
            self.by_time.retain(|k, _| keys.contains(k));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_median_p90_and_max_of_the_finite_values() {
        // 0..=100 shuffled with a NaN: median 50, 90th percentile 90, max 100; nothing finite: NaN.
        let mut v: Vec<f64> = (0..=100).map(|k| ((k * 37) % 101) as f64).collect();
        v.push(f64::NAN);
        let mut scratch = Vec::new();
        assert_eq!(quantiles(&v, &mut scratch), [50.0, 90.0, 100.0]);
        assert!(
            quantiles(&[f64::NAN], &mut scratch)
                .iter()
                .all(|q| q.is_nan())
        );
    }
}
