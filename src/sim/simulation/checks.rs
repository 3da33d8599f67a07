//! What is checked of the state after each step: the follower closest to its model's guard, the
//! first number that is not finite, and the first follower whose q no sane step can produce. On
//! one thread or, for large networks, over follower chunks on several (the same answer either way).

use super::{Failure, FailureKind, System};
use crate::sim::models::{Guard, ModelError};
use crate::sim::parallel::{PARALLEL_CHUNK, map_ranges, parallel};
use std::ops::Range;

/// The follower past its model's guard at `level` that is closest to its singularity, with the error.
pub(super) fn closest_guard(sys: &System, x: &[f64], level: Guard) -> Option<(usize, ModelError)> {
    closest_guard_in(sys, x, 0..sys.models.len(), level).map(|(i, _, e)| (i, e))
}

/// [`closest_guard`] among followers `r`, with its margin (the first of equal margins).
fn closest_guard_in(
    sys: &System,
    x: &[f64],
    r: Range<usize>,
    level: Guard,
) -> Option<(usize, f64, ModelError)> {
    let m = sys.dim;
    sys.models
        .get(r.clone())?
        .iter()
        .zip(r)
        .filter_map(|(model, i)| {
            let (margin, e) = model.guard(x.get(i * m..(i + 1) * m)?, level)?;
            Some((i, margin, e))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// What stops the run after a step to `x` at `t_secs`, by priority: a follower past its guard (the
/// closest to its singularity), a number that is not finite (the first), a follower's q that no
/// sane step produces (the first; an AUV's |θ| ≫ π after a blown-up stage, which the guard ignores
/// so that it does not blame the wrong vehicle).
pub(super) fn after_step(sys: &System, x: &[f64], t_secs: f64) -> Option<Failure> {
    let nf = sys.models.len();
    let found = if parallel(nf * sys.dim) {
        let chunks = map_ranges(nf, PARALLEL_CHUNK, |r| Found::in_followers(sys, x, r));
        chunks.into_iter().reduce(Found::then).unwrap_or_default()
    } else {
        Found::in_followers(sys, x, 0..nf)
    };
    let fail = |follower, kind| Failure {
        t_secs,
        follower,
        kind,
    };
    if let Some((i, _, source)) = found.guard {
        return Some(fail(i, FailureKind::Model(source)));
    }
    if let Some(bad) = found.not_finite {
        let (follower, part) = sys.layout.locate(bad);
        let what = [
            "configuration q is not finite",
            "velocity q̇ is not finite",
            "controller state ν is not finite",
            "actuator state τ is not finite",
        ][part.min(3)];
        return Some(fail(follower, FailureKind::Diverged(what)));
    }
    found
        .garbage
        .map(|(i, what)| fail(i, FailureKind::Diverged(what)))
}

/// The checks' findings among some followers.
#[derive(Default)]
struct Found {
    guard: Option<(usize, f64, ModelError)>,
    /// Index into the state.
    not_finite: Option<usize>,
    garbage: Option<(usize, &'static str)>,
}

impl Found {
    fn in_followers(sys: &System, x: &[f64], r: Range<usize>) -> Self {
        let (m, layout) = (sys.dim, &sys.layout);
        let n = sys.models.len() * m;
        let (z0, a0) = (2 * n, 2 * n + layout.z_len());
        let offsets = |o: &[usize], base: usize| {
            let at = |i: usize| base + o.get(i).copied().unwrap_or(0);
            at(r.start)..at(r.end)
        };
        // The followers' numbers in each part of the state, in the state's order.
        let parts = [
            r.start * m..r.end * m,
            n + r.start * m..n + r.end * m,
            offsets(layout.z_offsets(), z0),
            offsets(layout.a_offsets(), a0),
        ];
        let not_finite = parts.into_iter().find_map(|p| {
            let s = x.get(p.clone())?;
            (!all_finite(s))
                .then(|| s.iter().position(|v| !v.is_finite()))
                .flatten()
                .map(|k| p.start + k)
        });
        let garbage = sys.models.get(r.clone()).and_then(|models| {
            models.iter().zip(r.clone()).find_map(|(model, i)| {
                model
                    .garbage(x.get(i * m..(i + 1) * m)?)
                    .map(|what| (i, what))
            })
        });
        Self {
            guard: closest_guard_in(sys, x, r, Guard::Stop),
            not_finite,
            garbage,
        }
    }

    /// These findings (of earlier followers) with `later`'s.
    fn then(self, later: Self) -> Self {
        let guard = match (self.guard, later.guard) {
            (Some(a), Some(b)) => Some(if b.1.total_cmp(&a.1).is_lt() { b } else { a }),
            (a, b) => a.or(b),
        };
        Self {
            guard,
            not_finite: match (self.not_finite, later.not_finite) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            },
            garbage: self.garbage.or(later.garbage),
        }
    }
}

/// Whether every number in `s` is finite, in a loop that vectorises (no early exit: `v · 0` is
/// NaN exactly for infinite and NaN `v`, and a NaN stays NaN in a sum).
fn all_finite(s: &[f64]) -> bool {
    let mut acc = [0.0_f64; 4];
    let chunks = s.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for (a, &v) in acc.iter_mut().zip(c) {
            *a += v * 0.0;
        }
    }
    let tail = tail.iter().fold(0.0, |a, &v| a + v * 0.0);
    !(acc.iter().sum::<f64>() + tail).is_nan()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets::{self, SwarmModel};
    use crate::sim::simulation::Simulation;
    use rand_core::{RngCore, SeedableRng};

    /// A number in `lo..hi` (integers) from the generator.
    fn below(rng: &mut rand_pcg::Pcg64, lo: usize, hi: usize) -> usize {
        lo + (rng.next_u64() % (hi - lo) as u64) as usize
    }

    /// A number in `lo..hi`.
    fn within(rng: &mut rand_pcg::Pcg64, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// States with faults planted at random (NaN and ±∞ anywhere, pitches past the guard with
    /// ties, pitches past ±180°): the findings of follower chunks, put together, are those of one
    /// pass, and one pass finds what the plain scans find.
    #[test]
    fn chunks_find_what_one_pass_finds() {
        let sim = Simulation::new(&presets::swarm(150, SwarmModel::Auv, 5)).unwrap();
        let (sys, nf, m) = (&sim.sys, sim.num_followers(), sim.sys.dim);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let limit = crate::sim::models::auv::PITCH_LIMIT_DEG.to_radians();
        let (mut guards, mut bad, mut garbage) = (0, 0, 0);
        for case in 0..400 {
            let mut x = sim.state().to_vec();
            for _ in 0..below(&mut rng, 0, 4) {
                let k = below(&mut rng, 0, x.len());
                x[k] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][below(&mut rng, 0, 3)];
            }
            let tie = limit + 0.01 * below(&mut rng, 1, 4) as f64;
            for _ in 0..below(&mut rng, 0, 5) {
                let i = below(&mut rng, 0, nf);
                x[i * m + 4] = match below(&mut rng, 0, 3) {
                    0 => tie,
                    1 => -limit - within(&mut rng, 0.0, 0.2),
                    _ => within(&mut rng, 3.2, 9.0),
                };
            }
            let one = Found::in_followers(sys, &x, 0..nf);
            let per = 1 + case % 37;
            let chunked = (0..nf.div_ceil(per))
                .map(|k| Found::in_followers(sys, &x, k * per..((k + 1) * per).min(nf)))
                .reduce(Found::then)
                .unwrap();
            let key = |f: &Found| {
                (
                    f.guard.as_ref().map(|g| (g.0, g.1.to_bits())),
                    f.not_finite,
                    f.garbage.map(|g| g.0),
                )
            };
            assert_eq!(key(&one), key(&chunked), "case {case}, chunks of {per}");
            let plain_guard = (0..nf)
                .filter_map(|i| {
                    let (margin, _) = sys.models[i].guard(&x[i * m..(i + 1) * m], Guard::Stop)?;
                    Some((i, margin))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let plain_garbage =
                (0..nf).find(|&i| sys.models[i].garbage(&x[i * m..(i + 1) * m]).is_some());
            assert_eq!(
                key(&one),
                (
                    plain_guard.map(|(i, g)| (i, g.to_bits())),
                    x.iter().position(|v| !v.is_finite()),
                    plain_garbage,
                ),
                "case {case}"
            );
            guards += usize::from(one.guard.is_some());
            bad += usize::from(one.not_finite.is_some());
            garbage += usize::from(one.garbage.is_some());
        }
        // Every kind of finding was planted often, and so was the absence of each.
        for found in [guards, bad, garbage] {
            assert!((50..350).contains(&found), "{guards} {bad} {garbage}");
        }
    }

    #[test]
    fn all_finite_is_the_plain_test() {
        let mut s = vec![1.0e308; 11];
        assert!(all_finite(&s));
        for k in 0..s.len() {
            for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let old = std::mem::replace(&mut s[k], v);
                assert!(!all_finite(&s), "{v} at {k}");
                s[k] = old;
            }
        }
        assert!(all_finite(&[]));
        assert!(all_finite(&[f64::MAX, -f64::MAX, f64::MIN_POSITIVE, -0.0]));
    }
}
