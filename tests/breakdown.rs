//! One follower's controller evaluation written out term by term (`Simulation::follower_breakdown`,
//! the app's Equations tab): its numbers are the whole-network evaluation's, and its rows add up.

use containment::sim::breakdown::Breakdown;
use containment::sim::laws::explain::{Explanation, Role, Section, Sender};
use containment::sim::laws::{ControlLaw, Errors, Guarantee, Inbox, LawSpec};
use containment::sim::network::Delivery;
use containment::sim::presets::{self, SwarmSpec};
use containment::sim::{Scenario, Simulation};

fn stepped(s: &Scenario, steps: usize) -> Simulation {
    let mut sim = Simulation::new(s).expect("valid scenario");
    for _ in 0..steps {
        sim.step().expect("steps");
    }
    sim
}

/// |a − b| ≤ 1e-12 · max(1, |b|), entry by entry.
fn close(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * y.abs().max(1.0),
            "{what}[{k}]: written-out {x} vs {y}"
        );
    }
}

/// Σ of the rows, in the order shown, added to `start`.
fn sum<'a>(start: &[f64], rows: impl Iterator<Item = &'a Vec<f64>>) -> Vec<f64> {
    let mut acc = start.to_vec();
    for r in rows {
        for (a, x) in acc.iter_mut().zip(r) {
            *a += x;
        }
    }
    acc
}

/// A table's neighbour terms and parts added up, in the order shown.
fn table_sum(s: &Section, m: usize) -> Vec<f64> {
    let neighbours = s
        .neighbours
        .iter()
        .flat_map(|n| n.rows.iter().map(|r| &r.term));
    let parts = s
        .terms
        .iter()
        .filter(|t| t.role == Role::Part)
        .map(|t| &t.values);
    sum(&vec![0.0; m], neighbours.chain(parts))
}

/// The section of `law` whose equation contains `eq`.
fn section<'a>(law: &'a Explanation, eq: &str) -> Option<&'a Section> {
    law.sections.iter().find(|s| s.equation.contains(eq))
}

/// Checks every follower's breakdown against the whole-network evaluation of the same state, and
/// that each written-out sum gives its total.
fn check_all(sim: &mut Simulation) -> Vec<Breakdown> {
    let (m, nf) = (sim.dim(), sim.num_followers());
    let sig = sim.controller_signals().clone();
    let mut out = Vec::new();
    for i in 0..nf {
        let b = sim.follower_breakdown(i).expect("follower exists");
        let r = i * m..(i + 1) * m;
        // The same functions on the same inputs: the very same bits.
        assert_eq!(b.tau, sig.tau[r.clone()], "τ of follower {i}");
        assert_eq!(b.e1, sig.e1[r.clone()], "e1 of follower {i}");
        assert_eq!(b.e1_dot, sig.e1_dot[r.clone()], "ė1 of follower {i}");
        let z = sim.layout().z_of(i);
        assert_eq!(b.z_dot, sig.z_dot[z], "ż of follower {i}");
        // Eq. (3): e1_i = Σ_j a_ij (q_i − q_j) + Σ_l a_il (q_i − q_l), one row per neighbour.
        let zero = vec![0.0; m];
        let e1 = sum(
            &zero,
            b.followers.iter().chain(&b.leaders).map(|n| &n.e1_term),
        );
        close(&e1, &b.e1, "Σ a_ij (q_i − q_j)");
        let e1d = sum(
            &zero,
            b.followers.iter().chain(&b.leaders).map(|n| &n.e1_dot_term),
        );
        close(&e1d, &b.e1_dot, "Σ a_ij (q̇_i − q̇_j)");
        // The law's own written-out τ_i (and ν̇_i) are the controller's, bit for bit.
        let tau = b.law.total("tau_i").expect("every law writes out τ_i");
        assert_eq!(
            tau.values,
            sig.tau[r.clone()],
            "written-out τ of follower {i}"
        );
        if let Some(nu_dot) = b.law.total("nu_dot_i") {
            assert_eq!(nu_dot.values, b.z_dot, "written-out ν̇ of follower {i}");
        }
        let t = sim.topology();
        for s in b.errors.iter().chain(&b.law.sections) {
            // Each table's neighbour rows and parts add up to its total.
            if let Some(total) = s.total() {
                close(&table_sum(s, m), &total.values, &s.equation);
            }
            // Its neighbour rows are the follower's arcs in the graph, with their weights: every
            // follower neighbour once, in order, and every leader neighbour or none.
            if let Some(n) = &s.neighbours {
                let weights = |leader: bool| -> Vec<(usize, f64)> {
                    n.rows
                        .iter()
                        .filter_map(|row| match row.from {
                            Sender::Follower(k) if !leader => Some((k, row.weight)),
                            Sender::Leader(k) if leader => Some((k, row.weight)),
                            _ => None,
                        })
                        .collect()
                };
                let arcs = |ns: &[(usize, f64)]| -> Vec<(usize, f64)> {
                    ns.iter().enumerate().map(|(k, &(_, w))| (k, w)).collect()
                };
                assert_eq!(
                    weights(false),
                    arcs(t.follower_neighbors(i)),
                    "{}",
                    s.equation
                );
                let l = weights(true);
                assert!(
                    l.is_empty() || l == arcs(t.leader_neighbors(i)),
                    "{}: leader rows {l:?}",
                    s.equation
                );
            }
        }
        // Eq. (3)'s tables have a row for every neighbour, followers and leaders.
        for s in &b.errors {
            let n = s.neighbours.as_ref().expect("eq. (3) sums over neighbours");
            assert_eq!(n.rows.len(), b.followers.len() + b.leaders.len());
        }
        // The breakdown's neighbours are the follower's neighbours in the graph, with their weights.
        let fj: Vec<(usize, f64)> = b.followers.iter().map(|n| (n.index, n.weight)).collect();
        assert_eq!(fj, t.follower_neighbors(i));
        let lj: Vec<(usize, f64)> = b.leaders.iter().map(|n| (n.index, n.weight)).collect();
        assert_eq!(lj, t.leader_neighbors(i));
        out.push(b);
    }
    out
}

#[test]
fn paper_breakdown_is_the_controllers_evaluation_and_its_rows_sum_to_tau() {
    // Eqs. (3), (8), (9) written out for each follower of the paper's scenario, 1.5 s in.
    let mut sim = stepped(&presets::paper(), 1500);
    let all = check_all(&mut sim);
    assert!(all.iter().all(|b| b.followers.len() == 2), "a ring");
    for (i, b) in all.iter().enumerate() {
        // Eq. (8) has one row per follower neighbour (the leaders enter through −b_i s_i), and its
        // ν_i is the follower's internal state.
        let eq8 = section(&b.law, "(8)  τ_i = Σ_j a_ij (s_j − s_i)").expect("eq. (8)");
        let rows = &eq8.neighbours.as_ref().expect("a sum over neighbours").rows;
        assert_eq!(rows.len(), b.followers.len());
        let nu = eq8.terms.iter().find(|t| t.symbol == "ν_i").expect("ν_i");
        assert_eq!(nu.values.as_slice(), sim.follower_internal(i));
        assert!(section(&b.law, "(9)  ν̇_i").is_some(), "eq. (9)");
        assert!(b.law.caveat.is_none(), "the paper's law needs no caveat");
    }
    let live = all
        .iter()
        .flat_map(|b| b.followers.iter().chain(&b.leaders))
        .all(|n| n.delivery == Delivery::Live);
    assert!(live, "instant channels deliver live values");
}

#[test]
fn delayed_lossy_and_switched_channels_show_what_was_received() {
    // Through a 50 ms delay, a lossy edge, a sampled edge and an edge switched off, the written-out
    // terms use the received values and still equal the controller's evaluation.
    let mut s = presets::paper_delay();
    s.edges[0].loss_probability = Some(0.5);
    s.edges[1].sample_rate_hz = Some(20.0);
    s.edges[2].down = vec![[0.1, 10.0]];
    let mut sim = stepped(&s, 300);
    let t = sim.time_secs();
    let all = check_all(&mut sim);
    let delayed = all
        .iter()
        .flat_map(|b| &b.followers)
        .filter(|n| n.channel.loss_probability == 0.0 && n.channel.sample_rate_hz.is_none())
        .collect::<Vec<_>>();
    assert!(!delayed.is_empty());
    for n in delayed {
        match n.delivery {
            Delivery::Sent { at_secs } => {
                assert!(
                    (at_secs - (t - 0.05)).abs() < 1e-9,
                    "sent at {at_secs}, t = {t}"
                )
            }
            d => panic!("a delayed arc delivered {d:?}"),
        }
    }
    // The received q_j is not the sender's q_j now.
    let b = &all[1];
    let n = &b.followers[0];
    assert_ne!(n.q.as_slice(), sim.follower_q(n.index));
    // An edge switched off is a row of weight 0.
    assert!(
        all.iter()
            .flat_map(|b| &b.followers)
            .any(|n| n.weight == 0.0)
    );
    assert!(
        all.iter()
            .flat_map(|b| &b.leaders)
            .all(|n| n.delivery == Delivery::Live)
    );
}

#[test]
fn baseline_laws_show_their_own_terms() {
    // Every follower on PD, then on sliding mode (a paper-law follower may not hear a baseline
    // neighbour: validation refuses the mix), and on the delayed ring too.
    for preset in [presets::paper(), presets::paper_delay()] {
        let mut sim = Simulation::new(&preset).expect("valid");
        let m = sim.dim();
        sim.set_law(None, LawSpec::default_of("pd", m).expect("pd"))
            .expect("pd law");
        for _ in 0..400 {
            sim.step().expect("steps");
        }
        let all = check_all(&mut sim);
        for b in &all {
            let pd = section(&b.law, "τ_i = −k_p e1_i − k_d ė1_i").expect("the PD form");
            let parts: Vec<&str> = pd.terms.iter().map(|t| t.symbol.as_str()).collect();
            assert_eq!(parts, ["−k_p e1_i", "−k_d ė1_i", "τ_i"]);
            assert!(section(&b.law, "(8)").is_none(), "no eq. (8) for PD");
            assert!(
                b.law
                    .caveat
                    .as_deref()
                    .is_some_and(|c| c.contains("PD baseline"))
            );
        }
        assert!(all.iter().all(|b| b.z_dot.is_empty()));
        sim.set_law(None, LawSpec::default_of("sliding_mode", m).expect("sm"))
            .expect("sm law");
        for _ in 0..400 {
            sim.step().expect("steps");
        }
        let all = check_all(&mut sim);
        for b in &all {
            assert!(section(&b.law, "τ_i = −k_s e2_i − β Sgn(e2_i)").is_some());
            assert!(section(&b.law, "e2_i = ė1_i + α1 e1_i").is_some());
            assert!(
                section(&b.law, "(8)").is_none(),
                "no eq. (8) for sliding mode"
            );
        }
    }
}

#[test]
fn a_directed_ring_and_a_large_swarm() {
    // One-way arcs (L_B not symmetric), and one follower of 3,000 without evaluating the others.
    let mut sim = stepped(&presets::paper_directed(), 200);
    let all = check_all(&mut sim);
    assert!(all.iter().all(|b| b.followers.len() == 1));
    let spec = SwarmSpec {
        followers: 3000,
        ..SwarmSpec::default()
    };
    let mut sim = stepped(&spec.build().expect("swarm"), 3);
    let m = sim.dim();
    let b = sim.follower_breakdown(1234).expect("follower");
    let tau = sim.controller_signals().tau[1234 * m..1235 * m].to_vec();
    assert_eq!(b.tau, tau);
    assert!(sim.follower_breakdown(3000).is_none());
}

/// A law that implements only `input`: τ_i = −e1_i.
struct Minimal;

impl ControlLaw for Minimal {
    fn input<const M: usize>(
        &self,
        e: &Errors<M>,
        _own: &[f64],
        _inbox: &Inbox<'_>,
        _z: &[f64],
        tau: &mut [f64; M],
        _z_dot: &mut [f64],
    ) {
        *tau = e.e1.map(|x| -x);
    }

    fn guarantee(&self) -> Guarantee {
        Guarantee {
            law: "minimal",
            summary: String::new(),
            conditions: Vec::new(),
        }
    }
}

#[test]
fn a_law_that_does_not_write_out_its_terms_shows_its_tau() {
    // The trait's default explanation: τ_i from the law's own `input`, and a caveat saying so.
    let e = Errors {
        e1: [0.5, -2.0],
        e1_dot: [0.0, 1.0],
    };
    let inbox = Inbox {
        neighbours: &[],
        messages: &[],
        stride: 0,
        b: 1.0,
        received: None,
    };
    let x = Minimal.explain::<2>(&e, &[], &inbox, &[]);
    assert_eq!(x.total("tau_i").expect("τ_i").values, [-0.5, 2.0]);
    assert_eq!(x.sections.len(), 1);
    assert!(
        x.caveat
            .is_some_and(|c| c.contains("does not write out its terms"))
    );
}
