//! The follower graphs of generated swarms: a ring lattice with seeded chords, or a random
//! geometric graph (pairs closer than a radius, found through a uniform grid of buckets in O(N))
//! made connected by Borůvka rounds.

use super::dist2;

/// Ring lattice ±k plus n/10 seeded chords, as follower index pairs (the original `swarm`'s
/// graph and random-draw order for k = 2).
pub(super) fn ring_lattice(
    n: usize,
    k: usize,
    unit: &mut impl FnMut() -> f64,
) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    if n > 1 {
        for i in 0..n {
            for hop in 1..=k.min((n - 1) / 2).max(1) {
                let j = (i + hop) % n;
                // Avoid listing a ring edge twice in tiny rings.
                if j != i && (n > 2 * hop || i < j) {
                    pairs.push((i, j));
                }
            }
        }
    }
    let mut seen: std::collections::HashSet<(usize, usize)> =
        pairs.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
    for _ in 0..n / 10 {
        let a = ((unit() + 1.0) * 0.5 * n as f64) as usize % n;
        let b = ((unit() + 1.0) * 0.5 * n as f64) as usize % n;
        if a != b && seen.insert((a.min(b), a.max(b))) {
            pairs.push((a, b));
        }
    }
    pairs
}

/// Uniform buckets over the points' bounding box, cells at least `cell` wide, stored as CSR
/// (cell → point indices), so neighbour queries look at 3^d cells.
struct Grid {
    gd: usize,
    lo: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    starts: Vec<usize>,
    items: Vec<usize>,
}

impl Grid {
    fn new(points: &[[f64; 3]], gd: usize, min_cell: f64) -> Self {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in points {
            for k in 0..gd {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        for k in 0..3 {
            if k >= gd || !lo[k].is_finite() {
                lo[k] = 0.0;
                hi[k] = 0.0;
            }
        }
        // At most ~2 cells per point, whatever the radius, so memory stays O(N).
        let volume: f64 = (0..gd).map(|k| (hi[k] - lo[k]).max(1e-9)).product();
        let cap_cell = (volume / (2.0 * points.len().max(1) as f64)).powf(1.0 / gd as f64);
        let cell = min_cell.max(cap_cell).max(1e-9);
        let mut dims = [1usize; 3];
        for k in 0..gd {
            dims[k] = (((hi[k] - lo[k]) / cell).floor() as usize + 1).max(1);
        }
        let total = dims[0] * dims[1] * dims[2];
        let mut grid = Self {
            gd,
            lo,
            cell,
            dims,
            starts: vec![0; total + 1],
            items: vec![0; points.len()],
        };
        let ids: Vec<usize> = points
            .iter()
            .map(|p| grid.cell_id(grid.coords(p)))
            .collect();
        for &c in &ids {
            grid.starts[c + 1] += 1;
        }
        for c in 0..total {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut fill = grid.starts.clone();
        for (i, &c) in ids.iter().enumerate() {
            grid.items[fill[c]] = i;
            fill[c] += 1;
        }
        grid
    }

    fn coords(&self, p: &[f64; 3]) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..self.gd {
            let v = ((p[k] - self.lo[k]) / self.cell).floor();
            c[k] = if v.is_finite() && v > 0.0 {
                (v as usize).min(self.dims[k] - 1)
            } else {
                0
            };
        }
        c
    }

    fn cell_id(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    fn cell(&self, c: [usize; 3]) -> &[usize] {
        let id = self.cell_id(c);
        match (self.starts.get(id), self.starts.get(id + 1)) {
            (Some(&a), Some(&b)) => self.items.get(a..b).unwrap_or(&[]),
            _ => &[],
        }
    }

    /// Cells at Chebyshev distance exactly `ring` from `c` (inside the grid), in a fixed order.
    fn ring_cells(&self, c: [usize; 3], ring: usize, mut f: impl FnMut([usize; 3])) {
        let r = ring as i64;
        let span = |k: usize| if k < self.gd { -r..=r } else { 0..=0 };
        for dz in span(2) {
            for dy in span(1) {
                for dx in span(0) {
                    if dx.abs().max(dy.abs()).max(dz.abs()) != r {
                        continue;
                    }
                    let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                    if (0..3).all(|k| q[k] >= 0 && (q[k] as usize) < self.dims[k]) {
                        f([q[0] as usize, q[1] as usize, q[2] as usize]);
                    }
                }
            }
        }
    }

    fn max_ring(&self) -> usize {
        self.dims.iter().copied().max().unwrap_or(1)
    }
}

/// Pairs (i < j) of points closer than `radius`, each once, in a deterministic order.
pub(super) fn geometric_pairs(points: &[[f64; 3]], gd: usize, radius: f64) -> Vec<(usize, usize)> {
    let grid = Grid::new(points, gd, radius);
    let r2 = radius * radius;
    let mut pairs = Vec::new();
    let mut near = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let c = grid.coords(p);
        near.clear();
        for ring in 0..=1 {
            grid.ring_cells(c, ring, |q| {
                near.extend(grid.cell(q).iter().copied().filter(|&j| j > i));
            });
        }
        near.sort_unstable();
        for &j in &near {
            if let Some(q) = points.get(j)
                && dist2(p, q, gd) < r2
            {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// Union-find with path halving.
struct Components {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl Components {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }

    fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    fn union(&mut self, a: usize, b: usize) -> bool {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
        true
    }
}

/// Make the graph connected with the fewest links (one per merge): Borůvka rounds in which
/// every component but the largest adds its shortest link to a follower of another component.
/// With the leader links added afterwards, every follower is then reachable (Assumption 5).
pub(super) fn connect_components(
    points: &[[f64; 3]],
    gd: usize,
    radius: f64,
    pairs: &mut Vec<(usize, usize)>,
) {
    let n = points.len();
    let mut uf = Components::new(n);
    for &(a, b) in pairs.iter() {
        uf.union(a, b);
    }
    let grid = Grid::new(points, gd, radius);
    loop {
        let root: Vec<usize> = (0..n).map(|i| uf.find(i)).collect();
        let Some(giant) = (0..n)
            .filter(|&i| root[i] == i)
            .max_by_key(|&i| (uf.size[i], std::cmp::Reverse(i)))
        else {
            return;
        };
        if uf.size[giant] == n {
            return;
        }
        // best[r]: the shortest link (d², i, j) found from component r to another one.
        let mut best: Vec<Option<(f64, usize, usize)>> = vec![None; n];
        for i in 0..n {
            let r = root[i];
            if r == giant {
                continue;
            }
            let p = &points[i];
            let c = grid.coords(p);
            let mut bound = best[r].map_or(f64::INFINITY, |b| b.0);
            for ring in 0..=grid.max_ring() {
                // Points in ring k are at least (k − 1) cells away along some axis.
                let gap = (ring as f64 - 1.0).max(0.0) * grid.cell;
                if gap * gap >= bound {
                    break;
                }
                grid.ring_cells(c, ring, |q| {
                    for &j in grid.cell(q) {
                        if root[j] == r {
                            continue;
                        }
                        let d = dist2(p, &points[j], gd);
                        let better = match best[r] {
                            None => true,
                            Some((bd, bi, bj)) => d < bd || (d == bd && (i, j) < (bi, bj)),
                        };
                        if better {
                            best[r] = Some((d, i, j));
                            bound = d;
                        }
                    }
                });
            }
        }
        let mut added = false;
        for link in best.iter().flatten() {
            let (_, i, j) = *link;
            if uf.union(i, j) {
                pairs.push((i.min(j), i.max(j)));
                added = true;
            }
        }
        if !added {
            // Cannot happen with n ≥ 2 points in a finite grid; never loop forever.
            return;
        }
    }
}
