//! The swarm generator (`presets::SwarmSpec`): every generated network satisfies the paper's
//! Assumption 5 and is sparse, followers have the model asked for, the geometric graph is the
//! true radius graph (plus the fewest links that connect it), bad specs are refused with the
//! field named, and small swarms of the 3-D models are contained.

use std::collections::HashSet;

use containment::sim::presets::{self, SwarmGraph, SwarmModel, SwarmSpec};
use containment::sim::scenario::{ModelSpec, Scenario};
use containment::sim::validate;
use containment::sim::{Run, Simulation};

fn spec(followers: usize, leaders: usize, graph: SwarmGraph, model: SwarmModel) -> SwarmSpec {
    SwarmSpec {
        followers,
        leaders,
        graph,
        model,
        seed: 11,
    }
}

/// Follower–follower edges as index pairs (a < b) and the number of leader edges.
fn follower_pairs(s: &Scenario) -> (Vec<(usize, usize)>, usize) {
    let mut pairs = Vec::new();
    let mut leader_edges = 0;
    for e in &s.edges {
        match (s.follower_index(&e.from), s.follower_index(&e.to)) {
            (Some(a), Some(b)) => pairs.push((a.min(b), a.max(b))),
            _ => leader_edges += 1,
        }
    }
    (pairs, leader_edges)
}

fn model_matches(spec: &ModelSpec, model: SwarmModel) -> bool {
    matches!(
        (spec, model),
        (
            ModelSpec::DoubleIntegrator { .. },
            SwarmModel::DoubleIntegrator
        ) | (ModelSpec::TwoLinkArm { .. }, SwarmModel::TwoLinkArm)
            | (ModelSpec::Auv { .. }, SwarmModel::Auv)
    )
}

const GRAPHS: [SwarmGraph; 4] = [
    SwarmGraph::RingLattice { k: 1 },
    SwarmGraph::RingLattice { k: 3 },
    SwarmGraph::RandomGeometric { radius: 1.0 },
    SwarmGraph::RandomGeometric { radius: 2.0 },
];

#[test]
fn every_generated_swarm_meets_assumption_5_and_is_sparse() {
    // For N from 1 to 3,000, L from 1 to 7, both graph kinds and every model: the scenario
    // validates with no errors and no "disconnected" warning, no follower is unreachable, the
    // follower graph is connected, L_B is positive definite (Cholesky up to 400 followers; above,
    // connected + one leader link implies it), edges are distinct, and the edge count is at most
    // c·N with c the graph's nominal degree/2 plus slack.
    for model in SwarmModel::ALL {
        for &n in &[1usize, 2, 7, 60, 400, 3000] {
            for &l in &[1usize, 3, 4, 7] {
                for graph in GRAPHS {
                    let sp = spec(n, l, graph, model);
                    let what = format!("{sp:?}");
                    let s = sp.build().expect("in range");
                    assert_eq!(s.followers.len(), n, "{what}");
                    assert_eq!(s.leaders.len(), l, "{what}");
                    assert_eq!(s.dim, model.dim(), "{what}");
                    assert!(
                        s.followers
                            .iter()
                            .all(|f| model_matches(&f.model, model) && f.q0.len() == model.dim()),
                        "{what}: a follower has another model"
                    );
                    let c =
                        validate::compile(&s).unwrap_or_else(|r| panic!("{what} is invalid:\n{r}"));
                    assert!(
                        c.warnings
                            .iter()
                            .all(|w| !w.message.contains("disconnected")),
                        "{what}: {:?}",
                        c.warnings
                    );
                    assert!(c.topology.unreachable_followers().is_empty(), "{what}");
                    assert_eq!(c.topology.follower_components().len(), 1, "{what}");
                    if n <= 400 {
                        assert!(
                            c.topology.lb_dense().cholesky().is_some(),
                            "{what}: L_B not SPD"
                        );
                    }
                    let (pairs, leader_edges) = follower_pairs(&s);
                    let distinct: HashSet<_> = pairs.iter().copied().collect();
                    assert_eq!(distinct.len(), pairs.len(), "{what}: repeated edge");
                    assert!(pairs.iter().all(|(a, b)| a != b), "{what}: self loop");
                    assert!(leader_edges >= 1 && leader_edges <= n.div_ceil(3), "{what}");
                    // Nominal follower degree: 2k (+ N/10 chords) for the ring; the radius ball's
                    // volume in mean spacings for the geometric graph (+1 for connecting links).
                    let nominal = match graph {
                        SwarmGraph::RingLattice { k } => 2.0 * k as f64 + 0.2,
                        SwarmGraph::RandomGeometric { radius } if model.dim() == 2 => {
                            std::f64::consts::PI * radius * radius
                        }
                        SwarmGraph::RandomGeometric { radius } => {
                            4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
                        }
                    };
                    let bound = (0.5 * nominal * 1.3 + 1.0) * n as f64;
                    assert!(
                        n < 60 || (pairs.len() as f64) <= bound,
                        "{what}: {} follower edges > {bound:.0}",
                        pairs.len()
                    );
                }
            }
        }
    }
}

#[test]
fn the_geometric_graph_has_every_pair_closer_than_the_radius() {
    // Against a brute-force O(N²) search: every pair of followers closer than the radius (in
    // the geometry coordinates) is an edge; edges longer than the radius are only the links that
    // connect components, fewer than the number of followers.
    for model in SwarmModel::ALL {
        for radius in [1.0, 1.7] {
            let sp = spec(700, 4, SwarmGraph::RandomGeometric { radius }, model);
            let s = sp.build().expect("in range");
            let r = sp.geometric_radius().expect("geometric");
            let gd = model.dim().min(3);
            let p: Vec<&[f64]> = s.followers.iter().map(|f| &f.q0[..gd]).collect();
            let d = |a: usize, b: usize| {
                p[a].iter()
                    .zip(p[b])
                    .map(|(x, y)| (x - y) * (x - y))
                    .sum::<f64>()
                    .sqrt()
            };
            let (pairs, _) = follower_pairs(&s);
            let set: HashSet<_> = pairs.iter().copied().collect();
            let mut close = 0;
            for a in 0..p.len() {
                for b in a + 1..p.len() {
                    if d(a, b) < r {
                        close += 1;
                        assert!(
                            set.contains(&(a, b)),
                            "{model:?}: F{} – F{} missing",
                            a + 1,
                            b + 1
                        );
                    }
                }
            }
            let long = pairs.iter().filter(|&&(a, b)| d(a, b) >= r).count();
            assert_eq!(pairs.len(), close + long);
            assert!(long < p.len(), "{long} connecting links");
            assert!(close > p.len(), "radius {radius}: only {close} close pairs");
        }
    }
}

#[test]
fn bad_specs_are_refused_with_the_field_named() {
    // Out-of-range values give an error naming the field and the range, never a panic.
    let ok = SwarmSpec::default();
    let cases = [
        (SwarmSpec { followers: 0, ..ok }, "followers"),
        (
            SwarmSpec {
                followers: usize::MAX,
                ..ok
            },
            "followers",
        ),
        (SwarmSpec { leaders: 0, ..ok }, "leaders"),
        (
            SwarmSpec {
                leaders: 1000,
                ..ok
            },
            "leaders",
        ),
        (
            SwarmSpec {
                graph: SwarmGraph::RingLattice { k: 0 },
                ..ok
            },
            "graph.k",
        ),
        (
            SwarmSpec {
                graph: SwarmGraph::RandomGeometric { radius: f64::NAN },
                ..ok
            },
            "graph.radius",
        ),
        (
            SwarmSpec {
                graph: SwarmGraph::RandomGeometric { radius: -1.0 },
                ..ok
            },
            "graph.radius",
        ),
        (
            SwarmSpec {
                graph: SwarmGraph::RandomGeometric { radius: 1e9 },
                ..ok
            },
            "graph.radius",
        ),
    ];
    for (sp, field) in cases {
        let e = sp.build().expect_err("out of range");
        assert_eq!(e.field, field, "{sp:?}");
        assert!(
            e.to_string().starts_with(field) && e.to_string().contains("use"),
            "{e}"
        );
    }
    // The form persists the spec: it round-trips through JSON.
    let sp = spec(
        123,
        5,
        SwarmGraph::RandomGeometric { radius: 1.25 },
        SwarmModel::Auv,
    );
    let back: SwarmSpec =
        serde_json::from_str(&serde_json::to_string(&sp).expect("json")).expect("parse");
    assert_eq!(back, sp);
}

#[test]
fn short_swarm_names_parse_or_say_what_is_wrong() {
    // `swarm:N[:model[:graph[:L[:seed]]]]` (the app's CONTAINMENT_PRESET): good names give the
    // spec they spell; bad ones an error naming the field, never a panic.
    let sp = SwarmSpec::parse_short("swarm:1000:auv").expect("valid");
    assert_eq!(
        (sp.followers, sp.model, sp.leaders),
        (1000, SwarmModel::Auv, 4)
    );
    let sp = SwarmSpec::parse_short("swarm:5000:double:geo1.25:6:3").expect("valid");
    assert_eq!(sp.graph, SwarmGraph::RandomGeometric { radius: 1.25 });
    assert_eq!((sp.leaders, sp.seed), (6, 3));
    assert_eq!(
        SwarmSpec::parse_short("swarm:10:arm:ring3").map(|s| s.graph),
        Ok(SwarmGraph::RingLattice { k: 3 })
    );
    for (bad, field) in [
        ("swarm:", "followers"),
        ("swarm:-5", "followers"),
        ("swarm:0", "followers"),
        ("swarm:10:boat", "model"),
        ("swarm:10:auv:tree", "graph"),
        ("swarm:10:auv:ringx", "graph.k"),
        ("swarm:10:auv:geo0.1", "graph.radius"),
        ("swarm:10:auv:ring:0", "leaders"),
        ("swarm:10:auv:ring:4:x", "seed"),
        ("swarm:10:auv:ring:4:1:more", "name"),
        ("paper", "name"),
    ] {
        let e = SwarmSpec::parse_short(bad).expect_err(bad);
        assert_eq!(e.field, field, "{bad}: {e}");
    }
}

#[test]
fn the_same_spec_gives_the_same_swarm_and_the_seed_matters() {
    // Generation is deterministic (the app and a file export agree); another seed moves followers.
    let sp = spec(
        500,
        4,
        SwarmGraph::RandomGeometric { radius: 1.5 },
        SwarmModel::DoubleIntegrator,
    );
    let a = sp.build().expect("in range");
    assert!(a == sp.build().expect("in range"));
    let b = SwarmSpec { seed: 12, ..sp }.build().expect("in range");
    assert_ne!(a.followers[0].q0, b.followers[0].q0);
}

#[test]
fn a_hundred_thousand_followers_generate_in_reasonable_time() {
    // 100,000 followers, both graph kinds: generated, connected, every follower reachable, O(N)
    // edges. The time is printed, not asserted (timings belong in benchmarks).
    for (graph, model) in [
        (
            SwarmGraph::RandomGeometric { radius: 1.5 },
            SwarmModel::DoubleIntegrator,
        ),
        (SwarmGraph::RingLattice { k: 2 }, SwarmModel::Auv),
    ] {
        let sp = spec(100_000, 4, graph, model);
        let t = std::time::Instant::now();
        let s = sp.build().expect("in range");
        let gen_secs = t.elapsed().as_secs_f64();
        let t = std::time::Instant::now();
        let c = validate::compile(&s).unwrap_or_else(|r| panic!("invalid: {r}"));
        let check_secs = t.elapsed().as_secs_f64();
        assert!(c.topology.unreachable_followers().is_empty());
        assert_eq!(c.topology.follower_components().len(), 1);
        let edges = s.edges.len();
        assert!(edges < 12 * 100_000, "{edges} edges");
        println!(
            "{:?} {:?}: 100,000 followers, {edges} edges: generated in {gen_secs:.2} s, validated in {check_secs:.2} s",
            graph, model
        );
    }
}

/// Run `s` to `t_end` and return (‖E1‖ at 0, ‖E1‖ at the end, max hull distance at the end,
/// containment time).
fn run_for(s: &Scenario, t_end: f64) -> (f64, f64, f64, Option<f64>) {
    let mut run = Run::new(s, 64 << 20).expect("valid");
    let e0 = run.latest().map_or(f64::NAN, |l| l.e1_norm);
    run.run_to(t_end, |_| {}).expect("does not diverge");
    let l = run.latest().expect("sampled");
    (e0, l.e1_norm, l.max_hull_distance(), run.containment_time())
}

#[test]
fn fifty_point_masses_and_auvs_end_inside_the_hull() {
    // 50 double integrators or AUVs behind the paper's four helix leaders, on either graph kind:
    // by t = 35 s every follower is within the containment tolerance of the leaders' hull (in
    // R^m) and ‖E1‖ has fallen by more than 100×.
    for model in [SwarmModel::DoubleIntegrator, SwarmModel::Auv] {
        for graph in [
            SwarmGraph::RingLattice { k: 2 },
            SwarmGraph::RandomGeometric { radius: 1.5 },
        ] {
            let s = spec(50, 4, graph, model).build().expect("in range");
            let tol = s.metrics.containment_tolerance;
            let (e0, e1, hull, tc) = run_for(&s, 35.0);
            println!(
                "{model:?} {graph:?}: ‖E1‖ {e0:.3} → {e1:.4}, max hull distance {hull:.4}, contained since {tc:?}"
            );
            assert!(hull <= tol, "{model:?} {graph:?}: {hull} > {tol}");
            assert!(tc.is_some());
            assert!(e1 < e0 / 100.0, "{model:?} {graph:?}: ‖E1‖ {e0} → {e1}");
        }
    }
}

#[test]
fn fifty_arms_on_a_ring_lattice_cut_e1_fivefold() {
    // 50 two-link arms on the ring lattice with the `arms` preset's gains: ‖E1‖ falls below a
    // fifth of its initial value within 10 s (it is not held there for long: see SwarmModel docs).
    let s = spec(
        50,
        4,
        SwarmGraph::RingLattice { k: 2 },
        SwarmModel::TwoLinkArm,
    )
    .build()
    .expect("in range");
    let (e0, e1, hull, _) = run_for(&s, 10.0);
    println!("TwoLinkArm ring: ‖E1‖ {e0:.3} → {e1:.4}, max hull distance {hull:.4}");
    assert!(e1 < e0 / 5.0, "‖E1‖ {e0} → {e1}");
}

#[test]
fn the_original_swarm_still_validates() {
    // `presets::swarm` (bench, golden digests) keeps producing valid networks.
    for model in [SwarmModel::DoubleIntegrator, SwarmModel::Auv] {
        let s = presets::swarm(1000, model, 7);
        assert!(Simulation::new(&s).is_ok());
    }
}
