//! Switching links: an edge is down (absent from the graph) over given intervals `[t0, t1)`.
//! The graph changes at step instants: the edges down at the start of a step stay down for its
//! four stages.

/// Each edge's down intervals (ascending, disjoint; validated).
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    down: Vec<Vec<[f64; 2]>>,
    /// No edge ever goes down (checked every step, so kept).
    empty: bool,
}

impl Default for Schedule {
    fn default() -> Self {
        Self::new(Vec::new())
    }
}

impl Schedule {
    /// From each edge's intervals (index = scenario edge).
    pub fn new(down: Vec<Vec<[f64; 2]>>) -> Self {
        let empty = down.iter().all(Vec::is_empty);
        Self { down, empty }
    }

    /// Whether no edge ever goes down.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.empty
    }

    /// Whether edge `edge` is down at time `t`.
    #[inline]
    pub fn is_down(&self, edge: usize, t: f64) -> bool {
        self.down
            .get(edge)
            .is_some_and(|iv| iv.iter().any(|&[a, b]| a <= t && t < b))
    }

    /// The edges down at `t`, one flag per edge.
    pub fn down_at(&self, t: f64) -> Vec<bool> {
        (0..self.down.len()).map(|e| self.is_down(e, t)).collect()
    }

    /// The intervals `[a, b)` between consecutive switching instants (starting at 0, the last one
    /// open-ended: `b = ∞`), over which the graph is constant.
    pub fn pieces(&self) -> Vec<[f64; 2]> {
        let mut ts: Vec<f64> = self.down.iter().flatten().flatten().copied().collect();
        ts.push(0.0);
        ts.retain(|t| t.is_finite() && *t >= 0.0);
        ts.sort_by(f64::total_cmp);
        ts.dedup();
        let mut out: Vec<[f64; 2]> = ts.windows(2).map(|w| [w[0], w[1]]).collect();
        out.push([*ts.last().unwrap_or(&0.0), f64::INFINITY]);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_are_half_open_and_pieces_cover_time() {
        let s = Schedule::new(vec![vec![[1.0, 2.0]], vec![], vec![[1.5, 3.0]]]);
        assert!(!s.is_down(0, 0.999) && s.is_down(0, 1.0) && !s.is_down(0, 2.0));
        assert_eq!(s.down_at(1.75), vec![true, false, true]);
        assert_eq!(
            s.pieces(),
            vec![
                [0.0, 1.0],
                [1.0, 1.5],
                [1.5, 2.0],
                [2.0, 3.0],
                [3.0, f64::INFINITY]
            ]
        );
        assert!(Schedule::default().is_empty());
    }
}
