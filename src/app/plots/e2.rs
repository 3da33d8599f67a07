//! The filtered error e2_i = ė1_i + α1_i e1_i (the paper's definition after eq. (3); stacked, eq.
//! (5)) for the "e1 and e2" plot tab, from a recorded sample: e1_i as recorded, ė1_i =
//! Σ_j a_ij (q̇_i − q̇_j) over the follower's neighbours and leaders, with the followers' q̇ from the
//! sample, the leaders' q̇ from their closed-form motion, and the running graph and α1.

use crate::sim::Simulation;
use crate::sim::laws::Law;
use crate::sim::metrics::{Sample, norm};

/// α1 of a law that filters e1 into e2 (the paper's law and sliding mode); PD has none.
pub fn alpha1(law: &Law) -> Option<f64> {
    match law {
        Law::Paper(p) => Some(p.alpha1),
        Law::SlidingMode(s) => Some(s.alpha1),
        Law::Pd(_) => None,
    }
}

/// ‖e2_i‖ at sample `s` (NaN when follower `i` does not exist or its law has no α1).
pub fn e2_norm(sim: &Simulation, s: &Sample, i: usize) -> f64 {
    let (m, nf) = (sim.dim(), sim.num_followers());
    let Some(a1) = sim.laws().get(i).and_then(alpha1) else {
        return f64::NAN;
    };
    let (Some(e1), qd_i) = (s.e1.get(i * m..(i + 1) * m), s.follower_qd(i, m, nf)) else {
        return f64::NAN;
    };
    if qd_i.len() != m {
        return f64::NAN;
    }
    let topo = sim.topology();
    let mut e2: Vec<f64> = e1.iter().map(|e| a1 * e).collect();
    let mut add = |w: f64, qd_j: &[f64]| {
        for ((e, a), b) in e2.iter_mut().zip(qd_i).zip(qd_j) {
            *e += w * (a - b);
        }
    };
    for &(j, w) in topo.follower_neighbors(i) {
        add(w, s.follower_qd(j, m, nf));
    }
    let leaders = topo.leader_neighbors(i);
    if !leaders.is_empty() {
        let (_, leader_qd) = sim.leader_states(s.t_secs);
        for &(l, w) in leaders {
            add(w, leader_qd.get(l * m..(l + 1) * m).unwrap_or(&[]));
        }
    }
    norm(&e2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Run, presets};

    #[test]
    fn e2_matches_the_controllers_own_e1_dot() {
        // On the paper run (instant links) e2 from a sample equals ė1 + α1 e1 as the controller
        // computed them at that instant.
        let mut run = Run::new(&presets::paper(), 8 << 20).expect("valid");
        for _ in 0..300 {
            run.step().expect("steps");
        }
        run.refresh_latest();
        let s = run.latest().expect("a sample").clone();
        assert!((s.t_secs - run.sim().time_secs()).abs() < 1e-12);
        let m = run.sim().dim();
        let sim = run.sim_mut();
        let sig = sim.controller_signals().clone();
        for i in 0..5 {
            let want: Vec<f64> = (0..m)
                .map(|k| sig.e1_dot[i * m + k] + 0.2 * sig.e1[i * m + k])
                .collect();
            let got = e2_norm(run.sim(), &s, i);
            assert!(
                (got - norm(&want)).abs() <= 1e-9 * norm(&want).max(1.0),
                "{i}"
            );
        }
    }
}
