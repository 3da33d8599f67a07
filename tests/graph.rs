//! Graph properties of §2.1 and Lemma 1 on random valid networks.

use containment::sim::graph::Topology;
use containment::sim::hull::{HullWorkspace, distance_to_hull};
use proptest::prelude::*;

/// (leaders, followers, follower edges, leader edges).
type Network = (
    usize,
    usize,
    Vec<(usize, usize, f64)>,
    Vec<(usize, usize, f64)>,
);

/// A random network that satisfies Assumption 5: a random tree over the followers rooted at
/// follower 0 (so the follower graph is connected), extra random edges, and leader edges
/// including at least one into follower 0.
fn valid_network() -> impl Strategy<Value = Network> {
    (1usize..6, 1usize..12).prop_flat_map(|(nl, nf)| {
        let parents = proptest::collection::vec((0.0f64..1.0, 0.1f64..5.0), nf.saturating_sub(1));
        let extra = proptest::collection::vec((0..nf, 0..nf, 0.1f64..5.0), 0..nf);
        let leaders = proptest::collection::vec((0..nl, 0..nf, 0.1f64..5.0), 0..4);
        (Just(nl), Just(nf), parents, extra, leaders, 0.1f64..5.0).prop_map(
            |(nl, nf, parents, extra, leaders, w0)| {
                let mut fe = Vec::new();
                for (k, (p, w)) in parents.into_iter().enumerate() {
                    let child = k + 1;
                    let parent = ((p * child as f64) as usize).min(child - 1);
                    fe.push((parent, child, w));
                }
                for (a, b, w) in extra {
                    if a != b
                        && !fe.iter().any(|&(x, y, _)| {
                            (x, y) == (a.min(b), a.max(b)) || (y, x) == (a.min(b), a.max(b))
                        })
                    {
                        fe.push((a.min(b), a.max(b), w));
                    }
                }
                let mut le = vec![(0, 0, w0)];
                for (l, i, w) in leaders {
                    if !le.iter().any(|&(x, y, _)| x == l && y == i) {
                        le.push((l, i, w));
                    }
                }
                (nl, nf, fe, le)
            },
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The full Laplacian's rows sum to zero, and L_B is symmetric positive definite under Assumption 5.
    #[test]
    fn laplacian_rows_sum_to_zero_and_lb_is_spd((nl, nf, fe, le) in valid_network()) {
        let t = Topology::new(nl, nf, &fe, &le);
        prop_assert!(t.unreachable_followers().is_empty());
        let lap = t.full_laplacian();
        for r in 0..nl + nf {
            let sum: f64 = lap.row(r).iter().sum();
            prop_assert!(sum.abs() < 1e-12, "row {} sums to {}", r, sum);
        }
        let lb = t.lb_dense();
        prop_assert!((&lb - lb.transpose()).amax() == 0.0);
        prop_assert!(lb.clone().cholesky().is_some(), "L_B not SPD: {}", lb);
        let ev = t.lb_eigenvalues(1000).unwrap();
        prop_assert!(ev[0] > 0.0);
    }

    /// Lemma 1: W = −L_B⁻¹L_L is non-negative with unit row sums, and q_d = W q_L lies in the leaders' hull.
    #[test]
    fn lemma1_weights_are_convex_and_equilibria_inside_hull(
        (nl, nf, fe, le) in valid_network(),
        leader_pos in proptest::collection::vec(-10.0f64..10.0, 18),
    ) {
        let t = Topology::new(nl, nf, &fe, &le);
        let w = t.equilibrium_weights().unwrap();
        let m = 3;
        let ql: Vec<f64> = leader_pos[..nl * m].to_vec();
        let mut ws = HullWorkspace::default();
        for i in 0..nf {
            let row_sum: f64 = w.row(i).iter().sum();
            prop_assert!((row_sum - 1.0).abs() < 1e-10, "row {} sums to {}", i, row_sum);
            prop_assert!(w.row(i).iter().all(|&x| x >= -1e-12), "negative weight in row {}", i);
            let qd: Vec<f64> = (0..m).map(|k| (0..nl).map(|l| w[(i, l)] * ql[l * m + k]).sum()).collect();
            let d = distance_to_hull(&ql, m, &qd, &mut ws).unwrap();
            prop_assert!(d < 1e-9, "q_d of follower {} is {} outside the hull", i, d);
        }
    }

    /// The sparse CG path for Lemma 1 agrees with the dense Cholesky path.
    #[test]
    fn lemma1_sparse_solver_matches_dense((nl, nf, fe, le) in valid_network()) {
        let t = Topology::new(nl, nf, &fe, &le);
        let dense = t.lb_dense().cholesky().unwrap().solve(&(-t.ll_dense()));
        let w = t.equilibrium_weights().unwrap();
        prop_assert!((&dense - &w).amax() < 1e-10);
    }
}

/// A follower with no path from a leader is reported unreachable (Assumption 5 fails), and W does not exist.
#[test]
fn unreachable_follower_is_reported() {
    // F0–F1 reached from L0; F2–F3 form an island.
    let t = Topology::new(1, 4, &[(0, 1, 1.0), (2, 3, 1.0)], &[(0, 0, 1.0)]);
    assert_eq!(t.unreachable_followers(), vec![2, 3]);
    assert!(t.equilibrium_weights().is_none());
    assert_eq!(t.follower_components(), vec![vec![0, 1], vec![2, 3]]);
}

/// The paper's assumed topology gives five distinct equilibria (model-notes §1).
#[test]
fn paper_topology_has_five_distinct_equilibria() {
    let s = containment::sim::presets::paper();
    let sim = containment::sim::Simulation::new(&s).unwrap();
    let (ql, _) = sim.leader_states(0.0);
    let qd = sim.equilibrium(&ql);
    let m = sim.dim();
    for i in 0..5 {
        for j in i + 1..5 {
            let d: f64 = (0..m)
                .map(|k| (qd[i * m + k] - qd[j * m + k]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(d > 1e-3, "followers {i} and {j} share an equilibrium");
        }
    }
}

/// The CG path used above 400 followers solves a 2,000-follower swarm to Lemma 1's row-sum property.
#[test]
fn large_network_weights_have_unit_row_sums() {
    let s = containment::sim::presets::swarm(
        2000,
        containment::sim::presets::SwarmModel::DoubleIntegrator,
        3,
    );
    let sim = containment::sim::Simulation::new(&s).unwrap();
    let w = sim.equilibrium_weights();
    for i in 0..w.nrows() {
        let sum: f64 = w.row(i).iter().sum();
        assert!((sum - 1.0).abs() < 1e-8, "row {i} sums to {sum}");
        assert!(w.row(i).iter().all(|&x| x > -1e-10));
    }
}

/// The far arcs the controller's rounds prefetch: exactly the follower arcs whose sender is more
/// than `NEAR` followers from its receiver, in receiver order, and none for small networks.
#[test]
fn far_arcs_are_the_distant_arcs_in_receiver_order() {
    use containment::sim::graph::{FAR_MIN_FOLLOWERS, FAR_PREFETCH, NEAR};
    let ring = |n: usize| -> Vec<(usize, usize, f64)> {
        let mut e: Vec<_> = (0..n).map(|i| (i, (i + 1) % n, 1.0)).collect();
        // Chords across the ring, some within NEAR of each other.
        e.extend((0..n / 7).map(|k| (7 * k, (7 * k * 31 + n / 2) % n, 0.5)));
        e.retain(|&(a, b, _)| a != b);
        e
    };
    let n = FAR_MIN_FOLLOWERS + 100;
    let t = Topology::new(1, n, &ring(n), &[(0, 0, 1.0)]);
    let expected: Vec<(u32, u32)> = (0..n)
        .flat_map(|i| {
            let t = &t;
            t.follower_neighbors(i)
                .iter()
                .filter(move |&&(j, _)| i.abs_diff(j) > NEAR)
                .map(move |&(j, _)| (i as u32, j as u32))
        })
        .collect();
    assert!(expected.len() > n / 10, "the test graph has far arcs");
    // Where the rounds cannot prefetch (not x86-64), nothing is listed.
    let expected = if FAR_PREFETCH { expected } else { Vec::new() };
    assert_eq!(t.far_arcs(), &expected[..]);
    assert!(t.far_arcs().windows(2).all(|w| w[0].0 <= w[1].0));
    // Edges switched off keep their place (weight 0), so their arcs stay listed.
    assert_eq!(t.with_edges_down(|e| e % 2 == 0).far_arcs(), &expected[..]);
    let small = FAR_MIN_FOLLOWERS - 1;
    let t = Topology::new(1, small, &ring(small), &[(0, 0, 1.0)]);
    assert!(t.far_arcs().is_empty());
}
