//! The control laws as parts: each baseline's τ equals its formula, every law is one-hop, and on
//! the paper scenario the laws order as the theory says (PD leaves a steady error that the paper's
//! law removes; sliding mode contains but chatters).

use containment::compare::Comparison;
use containment::sim::controller::{self, ControllerSignals, NetworkState};
use containment::sim::graph::Topology;
use containment::sim::laws::{Inbox, Law, LawSpec, head, sgn};
use containment::sim::presets;
use containment::sim::validate::Report;
use proptest::prelude::*;

/// A path F0–F1–…–F5 with leader L0 → F0 and L1 → F5, m = 3.
fn path() -> Topology {
    let fe: Vec<_> = (0..5).map(|i| (i, i + 1, 1.0 + 0.1 * i as f64)).collect();
    Topology::new(2, 6, &fe, &[(0, 0, 1.0), (1, 5, 2.0)])
}

fn compile(toml_law: &str) -> Law {
    let spec: LawSpec = toml::from_str(toml_law).expect("law parses");
    let mut r = Report::default();
    spec.compile(&mut r, "controller", 3)
        .unwrap_or_else(|| panic!("law compiles: {r}"))
}

fn pd() -> Law {
    compile(
        "kind = \"pd\"\ngains = { k_p = [3.0, 4.0, 5.0], k_d = [[2.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 1.0]] }",
    )
}

fn sliding() -> Law {
    compile(
        "kind = \"sliding_mode\"\ngains = { k_s = [3.0, 4.0, 5.0], beta = [0.7, 0.2, 0.4], alpha1 = 0.3 }",
    )
}

#[derive(Clone, Debug)]
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    lq: Vec<f64>,
    lqd: Vec<f64>,
}

fn eval(t: &Topology, laws: &[Law], s: &State) -> ControllerSignals {
    let m = 3;
    let offsets: Vec<usize> = std::iter::once(0)
        .chain(laws.iter().scan(0, |at, l| {
            *at += l.internal_dim(m);
            Some(*at)
        }))
        .collect();
    let z = vec![0.0; *offsets.last().unwrap()];
    let mut out = ControllerSignals::new(6, m, controller::message_stride(laws, m), z.len());
    let x = NetworkState {
        dim: m,
        q: &s.q,
        qd: &s.qd,
        z: &z,
        z_offsets: &offsets,
        leader_q: &s.lq,
        leader_qd: &s.lqd,
        received: None,
    };
    controller::evaluate(t, laws, &x, &mut out);
    out
}

fn state_strategy() -> impl Strategy<Value = State> {
    let v = |n| proptest::collection::vec(-5.0..5.0f64, n);
    (v(18), v(18), v(6), v(6)).prop_map(|(q, qd, lq, lqd)| State { q, qd, lq, lqd })
}

/// e1_i by its definition (eq. 3), straight from the edge list.
fn e1_of(t: &Topology, q: &[f64], lq: &[f64], i: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    for &(j, w) in t.follower_neighbors(i) {
        (0..3).for_each(|k| e[k] += w * (q[i * 3 + k] - q[j * 3 + k]));
    }
    for &(l, w) in t.leader_neighbors(i) {
        (0..3).for_each(|k| e[k] += w * (q[i * 3 + k] - lq[l * 3 + k]));
    }
    e
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// pd: τ_i = −k_p e1_i − k_d ė1_i at random states (k_d a full matrix).
    #[test]
    fn pd_tau_is_the_formula(s in state_strategy()) {
        let t = path();
        let out = eval(&t, &vec![pd(); 6], &s);
        let kd = [[2.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 1.0]];
        for i in 0..6 {
            let (e1, e1d) = (e1_of(&t, &s.q, &s.lq, i), e1_of(&t, &s.qd, &s.lqd, i));
            for k in 0..3 {
                let want = -[3.0, 4.0, 5.0][k] * e1[k] - (0..3).map(|c| kd[k][c] * e1d[c]).sum::<f64>();
                prop_assert!((out.tau[i * 3 + k] - want).abs() <= 1e-9 * (1.0 + want.abs()), "F{i}[{k}]: {} vs {want}", out.tau[i * 3 + k]);
            }
        }
    }

    /// sliding_mode: τ_i = −k_s e2_i − β Sgn(e2_i), e2_i = ė1_i + α1 e1_i, at random states.
    #[test]
    fn sliding_mode_tau_is_the_formula(s in state_strategy()) {
        let t = path();
        let out = eval(&t, &vec![sliding(); 6], &s);
        for i in 0..6 {
            let (e1, e1d) = (e1_of(&t, &s.q, &s.lq, i), e1_of(&t, &s.qd, &s.lqd, i));
            for k in 0..3 {
                let e2 = e1d[k] + 0.3 * e1[k];
                let want = -[3.0, 4.0, 5.0][k] * e2 - [0.7, 0.2, 0.4][k] * sgn(e2);
                prop_assert!((out.tau[i * 3 + k] - want).abs() <= 1e-9 * (1.0 + want.abs()));
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The paper law's reader of two m-vectors per neighbour gives exactly what the general
    /// reader and `head` give (the law's own arithmetic before the fast reader), for every
    /// stride (shorter than 2m: zero-padded), instant or through channels.
    #[test]
    fn pair_reader_gives_the_general_reader_s_numbers(
        stride in 0usize..9,
        numbers in proptest::collection::vec(-5.0..5.0f64, 40),
        neighbours in proptest::collection::vec((0usize..4, 0.1..2.0f64), 0..4),
        through_channels: bool,
    ) {
        const M: usize = 3;
        let messages = &numbers[..4 * stride];
        let inbox = Inbox {
            neighbours: &neighbours,
            messages,
            stride,
            b: 0.5,
            received: through_channels.then(|| &numbers[..neighbours.len() * stride]),
        };
        let mut general = Vec::new();
        inbox.for_each_heard(|w, msg| {
            general.push((w, head::<M>(msg), head::<M>(msg.get(M..).unwrap_or(&[]))));
        });
        let mut pair = Vec::new();
        inbox.for_each_heard_pair::<M>(|w, u, v| pair.push((w, *u, *v)));
        prop_assert_eq!(pair.len(), neighbours.len());
        prop_assert_eq!(
            pair.iter().map(|(w, u, v)| (w.to_bits(), u.map(f64::to_bits), v.map(f64::to_bits))).collect::<Vec<_>>(),
            general.iter().map(|(w, u, v)| (w.to_bits(), u.map(f64::to_bits), v.map(f64::to_bits))).collect::<Vec<_>>()
        );
    }
}

/// One hop: a baseline follower's τ depends on its neighbours' states only (PD and sliding mode
/// read no messages, so not even two hops away matters).
#[test]
fn baselines_are_one_hop() {
    let t = path();
    let base = State {
        q: (0..18).map(|k| (k as f64 * 0.37).sin()).collect(),
        qd: (0..18).map(|k| (k as f64 * 0.21).cos()).collect(),
        lq: vec![0.3, -0.2, 0.1, 1.0, 0.5, -0.4],
        lqd: vec![0.0; 6],
    };
    for law in [pd(), sliding()] {
        let laws = vec![law; 6];
        let tau0 = eval(&t, &laws, &base).tau[0..3].to_vec();
        for far in 2..6 {
            let mut s = State {
                q: base.q.clone(),
                qd: base.qd.clone(),
                lq: base.lq.clone(),
                lqd: base.lqd.clone(),
            };
            s.q[far * 3] += 10.0;
            s.qd[far * 3 + 1] -= 5.0;
            assert_eq!(
                eval(&t, &laws, &s).tau[0..3],
                tau0[..],
                "{}: τ_F0 changed when F{far} moved",
                laws[0].kind()
            );
        }
        let mut s = State {
            q: base.q.clone(),
            qd: base.qd.clone(),
            lq: base.lq.clone(),
            lqd: base.lqd.clone(),
        };
        s.q[3] += 1.0;
        assert_ne!(
            eval(&t, &laws, &s).tau[0..3],
            tau0[..],
            "a neighbour's state matters"
        );
    }
}

/// Theorem 1 lives in the paper's law: its own gains break (17) yet k_s and χ are positive definite;
/// the baselines claim no disturbance rejection / continuity.
#[test]
fn each_law_states_its_guarantee() {
    let sim = containment::sim::Simulation::new(&presets::paper()).unwrap();
    let g = sim.laws()[0].guarantee();
    let holds = |name: &str| {
        g.conditions
            .iter()
            .find(|c| c.name == name)
            .and_then(|c| c.holds)
    };
    assert_eq!(g.law, "paper");
    assert_eq!(holds("(17) α1 > ½"), Some(false));
    assert_eq!(holds("(17) α2 > ½"), Some(false));
    assert_eq!(holds("k_s positive definite"), Some(true));
    assert_eq!(
        holds("(18)"),
        None,
        "(18) is not decidable from the scenario"
    );
    let pd = pd().guarantee();
    assert!(
        pd.conditions
            .iter()
            .any(|c| c.name == "disturbance rejection" && c.holds == Some(false))
    );
    assert!(pd.summary.starts_with("No theorem"));
    let sm = sliding().guarantee();
    assert!(
        sm.conditions
            .iter()
            .any(|c| c.name == "continuous control" && c.holds == Some(false))
    );
}

/// On the paper scenario (60 s, same seed): PD leaves a steady containment error ≥ 100× the paper
/// law's, and sliding mode contains but its τ varies ≥ 10× more per second than the paper's.
#[test]
fn laws_order_on_the_paper_scenario() {
    let base = presets::paper_vs_baselines();
    let mut c = Comparison::new(&base, &base.variants, 16 << 20).unwrap();
    c.run_to(base.integration.t_end_secs, |_| {});
    let rows = c.rows();
    let row = |n: &str| rows.iter().find(|r| r.name == n).unwrap();
    let (paper, pd, sm, nochi) = (
        row("paper"),
        row("pd"),
        row("sliding_mode"),
        row("paper chi~0"),
    );
    for r in &rows {
        assert!(r.completed, "{} stopped: {:?}", r.name, r.error);
        eprintln!(
            "{}: mean ‖E1‖ last 10 s {:.3e}, TV(τ)/s {:.3e}, contained at {:?}",
            r.name, r.mean_e1_norm_last_10s, r.tau_total_variation_per_sec, r.containment_time_secs
        );
    }
    assert!(
        pd.mean_e1_norm_last_10s > 100.0 * paper.mean_e1_norm_last_10s,
        "PD's steady error is not far above the paper's"
    );
    assert!(
        nochi.mean_e1_norm_last_10s > 100.0 * paper.mean_e1_norm_last_10s,
        "without χ the disturbance is not rejected"
    );
    assert!(
        sm.containment_time_secs.is_some()
            && sm.final_max_hull_distance < base.metrics.containment_tolerance,
        "sliding mode contains"
    );
    assert!(
        sm.tau_total_variation_per_sec > 10.0 * paper.tau_total_variation_per_sec,
        "sliding mode chatters far more than the paper's law"
    );
}
