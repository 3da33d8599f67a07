//! Running a computation over follower ranges: one call over every follower, or chunks of
//! [`PARALLEL_CHUNK`] followers over rayon's threads (native builds with the `parallel` feature,
//! large networks only). The work per follower is the same either way, so the bits do not depend
//! on the split; the simulation's right-hand side uses this for both of its passes.

use std::ops::Range;

/// Networks with at least this many follower coordinates (F·m) spread each RK4 stage over threads
/// (native builds with the `parallel` feature). Smaller ones run faster on one thread than the
/// hand-offs cost. Measured on 2 cores (`cargo bench --bench sim`): while only the rounds were
/// spread, 1,000 3-D point masses ran 0.79× as fast on 2 threads and 5,000 AUVs 1.5× as fast
/// (the threshold was 9,000). With the integrator's sums and the checks spread too, a build with
/// the threshold at 1,500 ran 1,000 AUVs (6,000 coordinates) 1.3–1.6× as fast on two threads
/// (153–194 vs 244–302 ns per follower-step, three runs) and 1,000 point masses (3,000) 1.1–1.8×.
#[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
pub const PARALLEL_MIN_COORDS: usize = 6_000;

/// Followers per parallel work item: large enough to amortise a hand-off, small enough to balance.
pub const PARALLEL_CHUNK: usize = 64;

/// Whether a stage of `coords` follower coordinates runs over threads.
pub fn parallel(coords: usize) -> bool {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    return coords >= PARALLEL_MIN_COORDS && rayon::current_num_threads() > 1;
    #[cfg(not(all(feature = "parallel", not(target_arch = "wasm32"))))]
    {
        let _ = coords;
        false
    }
}

/// Numbers per piece when a state-long vector update is spread over threads ([`over_pieces`]).
#[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
const PIECE: usize = 8_192;

/// Run `f(start, piece)` over `out` cut into pieces of [`PIECE`] numbers (`start`: where the
/// piece begins in `out`) over threads when `threads`, or once over all of `out`. For elementwise
/// updates (the integrator's stage sums), so the bits do not depend on the split.
pub fn over_pieces(threads: bool, out: &mut [f64], f: impl Fn(usize, &mut [f64]) + Sync) {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    if threads {
        use rayon::prelude::*;
        out.par_chunks_mut(PIECE)
            .enumerate()
            .for_each(|(k, piece)| f(k * PIECE, piece));
        return;
    }
    let _ = threads;
    f(0, out);
}

/// `f` over `0..n` cut into ranges of `per`, over threads (native builds with the `parallel`
/// feature; in turn otherwise), its results in the ranges' order.
pub fn map_ranges<T: Send>(
    n: usize,
    per: usize,
    f: impl Fn(Range<usize>) -> T + Sync + Send,
) -> Vec<T> {
    let per = per.max(1);
    let range = move |k: usize| k * per..((k + 1) * per).min(n);
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        use rayon::prelude::*;
        (0..n.div_ceil(per))
            .into_par_iter()
            .map(|k| f(range(k)))
            .collect()
    }
    #[cfg(not(all(feature = "parallel", not(target_arch = "wasm32"))))]
    (0..n.div_ceil(per)).map(|k| f(range(k))).collect()
}

/// How a per-follower buffer is laid out: a fixed stride, or offsets (F + 1 entries).
#[derive(Clone, Copy)]
pub enum Slots<'a> {
    /// Follower `i` starts at `i · stride`.
    Stride(usize),
    /// Follower `i` starts at `offsets[i]`.
    Offsets(&'a [usize]),
}

impl Slots<'_> {
    fn start(&self, i: usize) -> usize {
        match self {
            Self::Stride(s) => i * s,
            Self::Offsets(o) => o.get(i).or(o.last()).copied().unwrap_or(0),
        }
    }
}

/// Run `f` on follower ranges covering `0..nf` with each buffer cut to those followers: one call
/// over everything, or chunks of [`PARALLEL_CHUNK`] followers over threads. `f` does the same
/// arithmetic for every follower either way, so the bits do not depend on the split. Returns the
/// first failure in follower order.
pub fn over_followers<E: Send, const N: usize>(
    nf: usize,
    threads: bool,
    bufs: [(&mut [f64], Slots<'_>); N],
    f: impl Fn(Range<usize>, [&mut [f64]; N]) -> Result<(), E> + Sync,
) -> Result<(), E> {
    if !threads {
        return f(0..nf, bufs.map(|(b, _)| b));
    }
    let mut chunks = Vec::with_capacity(nf.div_ceil(PARALLEL_CHUNK));
    let mut parts = bufs;
    let mut start = 0;
    while start < nf {
        let end = (start + PARALLEL_CHUNK).min(nf);
        let chunk: [&mut [f64]; N] = std::array::from_fn(|k| {
            let (buf, slots) = &mut parts[k];
            let len = slots.start(end) - slots.start(start);
            cut(buf, len)
        });
        chunks.push((start..end, chunk));
        start = end;
    }
    run_chunks(chunks, &f)
}

/// The first `len` numbers of `buf`, leaving the rest in `buf`.
fn cut<'a>(buf: &mut &'a mut [f64], len: usize) -> &'a mut [f64] {
    let len = len.min(buf.len());
    let (head, tail) = std::mem::take(buf).split_at_mut(len);
    *buf = tail;
    head
}

#[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
fn run_chunks<E: Send, const N: usize>(
    chunks: Vec<(Range<usize>, [&mut [f64]; N])>,
    f: &(impl Fn(Range<usize>, [&mut [f64]; N]) -> Result<(), E> + Sync),
) -> Result<(), E> {
    use rayon::prelude::*;
    chunks
        .into_par_iter()
        .find_map_first(|(r, bufs)| f(r, bufs).err())
        .map_or(Ok(()), Err)
}

#[cfg(not(all(feature = "parallel", not(target_arch = "wasm32"))))]
fn run_chunks<E: Send, const N: usize>(
    chunks: Vec<(Range<usize>, [&mut [f64]; N])>,
    f: &(impl Fn(Range<usize>, [&mut [f64]; N]) -> Result<(), E> + Sync),
) -> Result<(), E> {
    chunks.into_iter().try_for_each(|(r, bufs)| f(r, bufs))
}
