//! The Learn tour's highlights as plain polylines, so the GPU view and the flat view draw them
//! alike: Lemma 1's equilibrium points q_d = −(L_B⁻¹ L_L ⊗ I) Q_L as crosses (one per follower,
//! in its colour, with a thin line from the follower to its point), or the links one follower
//! hears (its one-hop neighbours and leaders) as thick lines.

use super::super::scene::Polyline;
use super::super::theme;
use super::{Instant3d, pos3, slot, trail_stride};
use crate::sim::Run;
use serde::{Deserialize, Serialize};

/// What the view highlights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Highlight {
    /// Lemma 1's equilibrium points q_d,i, one cross per follower.
    Equilibria,
    /// The links follower `i` (0-based) hears: its follower neighbours and its leaders.
    Neighbours(usize),
}

/// Cross half-size as a fraction of the scene's largest extent.
const CROSS_FRACTION: f32 = 0.06;
/// Widths [px].
const CROSS_WIDTH: f32 = 3.0;
const LINK_WIDTH: f32 = 1.5;
const NEIGHBOUR_WIDTH: f32 = 5.0;

/// The polylines drawing `h` at `at` (empty when `h` names no follower of the run); `dark`
/// picks the highlight colour for the theme.
pub fn polylines(run: &Run, at: &Instant3d, h: Highlight, dark: bool) -> Vec<Polyline> {
    let sim = run.sim();
    let (m, nf, nl) = (sim.dim(), sim.num_followers(), sim.num_leaders());
    let follower = |i: usize| pos3(slot(&at.x, i, m));
    let leader = |l: usize| pos3(slot(&at.leader_q, l, m));
    let size = CROSS_FRACTION * extent((0..nl).map(leader).chain((0..nf).map(follower)));
    let planar = m < 3;
    let mut out = Vec::new();
    match h {
        Highlight::Equilibria => {
            for i in (0..nf).step_by(trail_stride(nf)) {
                let qd = pos3(slot(&at.equilibrium_q, i, m));
                let colour = theme::linear(theme::follower(i));
                cross(&mut out, qd, size, planar, colour, CROSS_WIDTH);
                let mut faint = colour;
                faint[3] = 0.6;
                out.push(Polyline {
                    points: vec![follower(i), qd],
                    color: faint,
                    width_px: LINK_WIDTH,
                });
            }
        }
        Highlight::Neighbours(i) if i < nf => {
            let colour = theme::linear(theme::highlight(dark));
            let me = follower(i);
            let topo = sim.topology();
            let heard = topo
                .follower_neighbors(i)
                .iter()
                .map(|&(j, _)| follower(j))
                .chain(topo.leader_neighbors(i).iter().map(|&(l, _)| leader(l)));
            for p in heard {
                out.push(Polyline {
                    points: vec![me, p],
                    color: colour,
                    width_px: NEIGHBOUR_WIDTH,
                });
            }
            cross(&mut out, me, 1.5 * size, planar, colour, CROSS_WIDTH);
        }
        Highlight::Neighbours(_) => {}
    }
    out
}

/// The largest side of the finite points' bounding box (1 if there is none).
fn extent(points: impl Iterator<Item = [f32; 3]>) -> f32 {
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in points.filter(|p| p.iter().all(|v| v.is_finite())) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f32, f32::max);
    if side.is_finite() && side > 1e-6 {
        side
    } else {
        1.0
    }
}

/// Three axis-aligned strokes through `c` (two when `planar`), `half` long each way.
fn cross(
    out: &mut Vec<Polyline>,
    c: [f32; 3],
    half: f32,
    planar: bool,
    colour: [f32; 4],
    width_px: f32,
) {
    for k in 0..if planar { 2 } else { 3 } {
        let (mut a, mut b) = (c, c);
        a[k] -= half;
        b[k] += half;
        out.push(Polyline {
            points: vec![a, b],
            color: colour,
            width_px,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn equilibrium_crosses_are_centred_on_lemma_1_points() {
        // Every follower's cross is centred on its q_d,i, and one link joins it to the follower.
        let run = Run::new(&presets::paper(), 1 << 20).expect("valid");
        let at = Instant3d::live(run.sim());
        let lines = polylines(&run, &at, Highlight::Equilibria, true);
        assert_eq!(lines.len(), 5 * 4);
        for (i, chunk) in lines.chunks(4).enumerate() {
            let qd = pos3(slot(&at.equilibrium_q, i, 6));
            let [a, b] = [chunk[0].points[0], chunk[0].points[1]];
            let mid = [0, 1, 2].map(|k| 0.5 * (a[k] + b[k]));
            assert!((0..3).all(|k| (mid[k] - qd[k]).abs() < 1e-6), "{i}");
            assert_eq!(chunk[3].points[1], qd);
        }
    }

    #[test]
    fn a_followers_links_are_what_it_hears() {
        // F1 on the paper graph hears L1, F2 and F5: three links, plus its cross; out of range: none.
        let run = Run::new(&presets::paper(), 1 << 20).expect("valid");
        let at = Instant3d::live(run.sim());
        assert_eq!(
            polylines(&run, &at, Highlight::Neighbours(0), false).len(),
            3 + 3
        );
        assert!(polylines(&run, &at, Highlight::Neighbours(99), false).is_empty());
    }
}
