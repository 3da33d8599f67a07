//! What every follower transmitted at each step instant, for delayed channels: a ring of frames,
//! each `[q (F·m) | q̇ (F·m) | message (F·stride)]`. Its length is fixed by the longest delay, so
//! memory stays bounded however long the run: `window × F × (2m + stride) × 8` bytes.

/// Which part of a follower's frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// q.
    Q,
    /// q̇.
    Qd,
    /// Its law's message.
    Message,
}

/// `a ← a + frac·(b − a)`, entry by entry.
#[inline]
pub fn blend(a: &mut [f64], b: &[f64], frac: f64) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += frac * (*y - *x);
    }
}

/// A ring of the last `window` frames.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    window: usize,
    followers: usize,
    dim: usize,
    stride: usize,
    data: Vec<f64>,
    /// Step index of the newest frame (`None`: empty).
    latest: Option<u64>,
}

impl History {
    /// An empty ring of `window` frames for `followers` followers of dimension `dim` sending
    /// `stride` numbers each.
    pub fn new(window: usize, followers: usize, dim: usize, stride: usize) -> Self {
        let mut h = Self {
            window: window.max(1),
            followers,
            dim,
            stride,
            data: Vec::new(),
            latest: None,
        };
        h.data = vec![0.0; h.window * h.frame_len()];
        h
    }

    fn frame_len(&self) -> usize {
        self.followers * (2 * self.dim + self.stride)
    }

    /// Whether `other` has the same window and frame layout.
    pub fn same_layout(&self, other: &History) -> bool {
        (self.window, self.followers, self.dim, self.stride)
            == (other.window, other.followers, other.dim, other.stride)
    }

    /// Bytes held by the ring.
    pub fn bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<f64>()
    }

    /// Step index of the newest frame.
    pub fn latest(&self) -> Option<u64> {
        self.latest
    }

    /// Store frame `step` (ignored if it is not newer than the newest).
    pub fn push(&mut self, step: u64, q: &[f64], qd: &[f64], messages: &[f64]) {
        if self.latest.is_some_and(|l| l >= step) {
            return;
        }
        let (n, fl) = (self.followers * self.dim, self.frame_len());
        let slot = (step % self.window as u64) as usize;
        let Some(frame) = self.data.get_mut(slot * fl..(slot + 1) * fl) else {
            return;
        };
        let (fq, rest) = frame.split_at_mut(n);
        let (fqd, fm) = rest.split_at_mut(n);
        copy_prefix(fq, q);
        copy_prefix(fqd, qd);
        copy_prefix(fm, messages);
        self.latest = Some(step);
    }

    /// Frame `step`, or the oldest kept if it is older, or the newest if it is newer; `None` when
    /// empty.
    fn frame(&self, step: u64) -> Option<&[f64]> {
        let latest = self.latest?;
        let oldest = latest.saturating_sub(self.window as u64 - 1);
        let k = step.clamp(oldest, latest);
        let fl = self.frame_len();
        let slot = (k % self.window as u64) as usize;
        self.data.get(slot * fl..(slot + 1) * fl)
    }

    /// Follower `j`'s `part` in frame `step`.
    fn slice(&self, step: u64, j: usize, part: Part) -> Option<&[f64]> {
        let f = self.frame(step)?;
        let (m, n, s) = (self.dim, self.followers * self.dim, self.stride);
        match part {
            Part::Q => f.get(j * m..(j + 1) * m),
            Part::Qd => f.get(n + j * m..n + (j + 1) * m),
            Part::Message => f.get(2 * n + j * s..2 * n + (j + 1) * s),
        }
    }

    /// Write into `out` follower `j`'s `part` at step instant `base + frac` (0 ≤ frac < 1): frame
    /// `base`, blended linearly towards frame `base + 1`; indices before 0 read frame 0 (the
    /// initial value). `false` (and `out` untouched) when the history is empty.
    pub fn read(&self, base: i64, frac: f64, j: usize, part: Part, out: &mut [f64]) -> bool {
        let at = |k: i64| self.slice(k.max(0) as u64, j, part);
        let Some(a) = at(base) else {
            return false;
        };
        let k = out.len().min(a.len());
        out[..k].copy_from_slice(&a[..k]);
        if frac > 0.0
            && let Some(b) = at(base + 1)
        {
            blend(&mut out[..k], b, frac);
        }
        true
    }

    /// Follower `j`'s q and q̇ in frame `step` (see [`Self::frame`]).
    pub fn state(&self, step: u64, j: usize) -> Option<(&[f64], &[f64])> {
        Some((
            self.slice(step, j, Part::Q)?,
            self.slice(step, j, Part::Qd)?,
        ))
    }

    /// Follower `j`'s message in frame `step`.
    pub fn message(&self, step: u64, j: usize) -> Option<&[f64]> {
        self.slice(step, j, Part::Message)
    }

    /// This history re-laid for a new window or message stride, keeping the newest frames (and
    /// their q, q̇; messages of a different stride are zeroed: a law switch clears what is in flight).
    pub fn resized(&self, window: usize, stride: usize) -> Self {
        let mut h = Self::new(window, self.followers, self.dim, stride);
        let Some(latest) = self.latest else {
            return h;
        };
        let keep = (self.window.min(h.window)) as u64;
        let first = latest.saturating_sub(keep - 1);
        let n = self.followers * self.dim;
        for k in first..=latest {
            let Some(f) = self.frame(k) else { continue };
            let msgs = if stride == self.stride {
                &f[2 * n..]
            } else {
                &[][..]
            };
            h.push(k, &f[..n], &f[n..2 * n], msgs);
        }
        h
    }
}

fn copy_prefix(dst: &mut [f64], src: &[f64]) {
    let k = dst.len().min(src.len());
    dst[..k].copy_from_slice(&src[..k]);
    dst[k..].fill(0.0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_last_window_and_clamps() {
        let mut h = History::new(3, 1, 1, 1);
        assert!(h.state(0, 0).is_none());
        for k in 0..5u64 {
            let v = k as f64;
            h.push(k, &[v], &[10.0 * v], &[100.0 * v]);
        }
        assert_eq!(h.state(4, 0), Some((&[4.0][..], &[40.0][..])));
        assert_eq!(h.state(2, 0).unwrap().0, &[2.0]);
        // Older than the window: the oldest kept; newer than the newest: the newest.
        assert_eq!(h.state(0, 0).unwrap().0, &[2.0]);
        assert_eq!(h.message(9, 0), Some(&[400.0][..]));
        let r = h.resized(5, 1);
        assert_eq!(r.state(2, 0).unwrap().0, &[2.0]);
        assert_eq!(r.message(3, 0), Some(&[300.0][..]));
        assert_eq!(h.resized(5, 2).message(3, 0), Some(&[0.0, 0.0][..]));
    }
}
