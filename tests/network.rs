//! The network as a part: directed graphs (Lemma 1 by LU, complex spectra, reachability) and
//! per-edge channels (delay, loss, sampling, switching), checked against independent computations.

use containment::digest::state_digest;
use containment::sim::graph::{Arc, Topology};
use containment::sim::hull::{HullWorkspace, distance_to_hull};
use containment::sim::overrides::{self, Override};
use containment::sim::scenario::{EdgeSpec, Scenario};
use containment::sim::{Run, Simulation, check, metrics, presets, validate};
use nalgebra::DMatrix;

fn arc(sender: usize, receiver: usize, weight: f64) -> Arc {
    Arc {
        sender,
        receiver,
        weight,
        edge: 0,
    }
}

/// Hand-made digraphs (leaders, followers, follower arcs, leader arcs), every follower reachable.
fn digraphs() -> Vec<(usize, usize, Vec<Arc>, Vec<Arc>)> {
    vec![
        // One-way ring with leaders on four of five followers (the paper-directed graph).
        (
            4,
            5,
            (0..5).map(|i| arc(i, (i + 1) % 5, 1.0)).collect(),
            (0..4).map(|l| arc(l, l, 1.0)).collect(),
        ),
        // A chain fed by one leader at its head, and a second leader at its tail.
        (
            2,
            4,
            vec![arc(0, 1, 2.0), arc(1, 2, 0.5), arc(2, 3, 1.0)],
            vec![arc(0, 0, 1.0), arc(1, 3, 3.0)],
        ),
        // Asymmetric weights both ways, a one-way shortcut and a follower hearing two leaders.
        (
            3,
            4,
            vec![
                arc(0, 1, 1.0),
                arc(1, 0, 4.0),
                arc(1, 2, 1.0),
                arc(2, 3, 2.0),
                arc(3, 1, 0.3),
                arc(0, 3, 1.0),
            ],
            vec![arc(0, 0, 1.0), arc(1, 0, 0.5), arc(2, 2, 1.0)],
        ),
        // A star: one follower hears the leaders, the others hear only it.
        (
            3,
            5,
            (1..5).map(|i| arc(0, i, 1.0)).collect(),
            (0..3).map(|l| arc(l, 0, 1.0 + l as f64)).collect(),
        ),
    ]
}

/// Lemma 1 on digraphs: W ≥ 0, rows sum to 1, W equals a dense solve done here with an explicit
/// inverse, and every q_d lies in the leaders' hull.
#[test]
fn lemma1_holds_on_digraphs() {
    for (k, (nl, nf, fa, la)) in digraphs().into_iter().enumerate() {
        let t = Topology::from_arcs(nl, nf, &fa, &la);
        assert!(t.is_directed(), "graph {k}");
        assert!(t.unreachable_followers().is_empty(), "graph {k}");
        // L_B and L_L built here from the arcs, not by the code under test.
        let mut lb = DMatrix::<f64>::zeros(nf, nf);
        let mut ll = DMatrix::<f64>::zeros(nf, nl);
        for a in &fa {
            lb[(a.receiver, a.receiver)] += a.weight;
            lb[(a.receiver, a.sender)] -= a.weight;
        }
        for a in &la {
            lb[(a.receiver, a.receiver)] += a.weight;
            ll[(a.receiver, a.sender)] -= a.weight;
        }
        assert_eq!(t.lb_dense(), lb, "graph {k}");
        let dense = -lb.clone().try_inverse().expect("L_B invertible") * &ll;
        let w = t.equilibrium_weights().expect("weights");
        assert!(
            (&w - &dense).amax() < 1e-12,
            "graph {k}: W differs from the dense solve"
        );
        for i in 0..nf {
            assert!(
                w.row(i).iter().all(|&x| x >= -1e-14),
                "graph {k} row {i}: {w}"
            );
            assert!((w.row(i).sum() - 1.0).abs() < 1e-12, "graph {k} row {i}");
        }
        // q_d in the hull of random leader positions.
        let leaders: Vec<f64> = (0..nl * 3).map(|j| ((j * 37 % 11) as f64) - 5.0).collect();
        let mut ws = HullWorkspace::new();
        for i in 0..nf {
            let qd: Vec<f64> = (0..3)
                .map(|c| (0..nl).map(|l| w[(i, l)] * leaders[l * 3 + c]).sum())
                .collect();
            let d = distance_to_hull(&leaders, 3, &qd, &mut ws).unwrap();
            assert!(d < 1e-9, "graph {k}: q_d,{i} is {d} from the hull");
        }
        // The spectrum: real parts positive (L_B a nonsingular M-matrix); the ring's is complex.
        let ev = t.lb_eigenvalues_complex(100).unwrap();
        assert!(ev.iter().all(|&(re, _)| re > 0.0), "graph {k}: {ev:?}");
        if k == 0 {
            assert!(
                ev.iter().any(|&(_, im)| im.abs() > 0.1),
                "the one-way ring has complex eigenvalues"
            );
            let trace: f64 = ev.iter().map(|e| e.0).sum();
            assert!((trace - lb.trace()).abs() < 1e-12);
        }
    }
}

/// Above the dense-LU limit the weights come from Gauss–Seidel: a one-way ring of 2,100 followers,
/// every tenth hearing a leader, checked by the residual L_B W + L_L and the row sums.
#[test]
fn large_digraph_weights_by_gauss_seidel() {
    let nf = 2100;
    let fa: Vec<Arc> = (0..nf).map(|i| arc(i, (i + 1) % nf, 1.0)).collect();
    let la: Vec<Arc> = (0..nf).step_by(10).map(|i| arc(i % 3, i, 1.0)).collect();
    let t = Topology::from_arcs(3, nf, &fa, &la);
    let w = t
        .equilibrium_weights()
        .expect("Gauss–Seidel converges on an M-matrix");
    let residual = t.lb_dense() * &w + t.ll_dense();
    assert!(residual.amax() < 1e-10, "residual {}", residual.amax());
    for i in 0..nf {
        assert!((w.row(i).sum() - 1.0).abs() < 1e-10 && w.row(i).min() >= -1e-12);
    }
}

/// Reachability follows arcs: reversing the one arc into a follower cuts it (and those it feeds)
/// off, and validation names them.
#[test]
fn a_reversed_edge_that_cuts_followers_off_is_refused_by_name() {
    let mut s = presets::paper_directed();
    // F5 hears only F4 (F4→F5); its one leader-less path. Reverse F4→F5 into F5→F4.
    let k = s
        .edges
        .iter()
        .position(|e| e.from == "F4" && e.to == "F5")
        .unwrap();
    s.edges[k] = EdgeSpec::directed("F5", "F4");
    let r = validate::validate(&s);
    let text = r
        .errors
        .iter()
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        text.contains("Assumption 5") && text.contains("F5"),
        "{text}"
    );
    assert!(!text.contains("F4,"), "F4 still hears L4: {text}");
}

/// A run of `s` for `steps` steps; its state digest.
fn digest_after(s: &Scenario, steps: u64) -> u64 {
    let mut sim = Simulation::new(s).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    state_digest(sim.state())
}

fn with(s: &Scenario, edits: &[&str]) -> Scenario {
    let edits: Vec<Override> = edits.iter().map(|e| Override::parse(e).unwrap()).collect();
    overrides::apply(s, &edits).unwrap()
}

/// Channels written out as instant (delay 0, loss 0, no sampling, network-wide and per edge)
/// give the instant channel's bits; any real channel changes them.
#[test]
fn instant_channels_spelled_out_keep_the_bits() {
    let s = presets::paper();
    let base = digest_after(&s, 400);
    let spelled = with(
        &s,
        &[
            "network.delay_secs=0",
            "network.loss_probability=0",
            "edges[0].delay_secs=0",
            "edges[6].loss_probability=0",
        ],
    );
    assert_eq!(digest_after(&spelled, 400), base);
    for edit in [
        "edges[0].delay_secs=0.005",
        "edges[6].loss_probability=0.2",
        "edges[2].sample_rate_hz=100",
        "edges[1].down=[[0.1, 0.2]]",
    ] {
        assert_ne!(
            digest_after(&with(&s, &[edit]), 400),
            base,
            "{edit} changed nothing"
        );
    }
}

/// ‖E1‖ at t_end on the paper scenario grows with the ring's delay: 0 < 20 ms < 50 ms < 100 ms,
/// each by a factor of at least 1.5.
#[test]
fn containment_error_grows_with_delay() {
    let s = presets::paper_delay();
    let mut e1 = Vec::new();
    for d in [0.0, 0.02, 0.05, 0.1] {
        let v = with(&s, &[&format!("network.delay_secs={d}")]);
        let mut run = Run::new(&v, 1 << 20).unwrap();
        run.run_to(60.0, |_| {}).unwrap();
        e1.push(run.latest().unwrap().e1_norm);
    }
    for w in e1.windows(2) {
        assert!(w[1] > 1.5 * w[0], "‖E1‖(t_end) for 0/20/50/100 ms: {e1:?}");
    }
}

/// The delay's interpolation is second order in dt: with a smooth closed loop (PD law, smooth
/// disturbance, planar point masses) and d = 50 ms (and a d that is no multiple of dt), the state
/// error at t = 2 s against a run at dt/16 shrinks about 4× per halving of dt.
#[test]
fn delay_interpolation_is_second_order() {
    for d in [0.05, 0.0137] {
        let s = with(
            &presets::demo_2d(),
            &[
                r#"controller={kind="pd", gains={k_p=4.0, k_d=3.0}}"#,
                &format!("network.delay_secs={d}"),
            ],
        );
        let state_at = |dt: f64| {
            let v = with(&s, &[&format!("integration.dt_secs={dt}")]);
            let mut sim = Simulation::new(&v).unwrap();
            let steps = (2.0 / dt).round() as u64;
            for _ in 0..steps {
                sim.step().unwrap();
            }
            let n = 2 * sim.num_followers() * sim.dim();
            sim.state()[..n].to_vec()
        };
        let reference = state_at(0.004 / 16.0);
        let err = |dt: f64| {
            let x = state_at(dt);
            x.iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let errs: Vec<f64> = [0.004, 0.002, 0.001].into_iter().map(err).collect();
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!("d = {d}: errors {errs:?}, observed orders {orders:?}");
        assert!(
            orders.iter().all(|&p| p > 1.7),
            "d = {d}: orders {orders:?} (errors {errs:?})"
        );
    }
}

/// Rewind and resume are exact through delay, loss, sampling and switching together: a run
/// restored from a snapshot at step 700 reaches step 1500 with the same digest as one run straight.
#[test]
fn snapshots_carry_the_channels() {
    let s = with(
        &presets::paper(),
        &[
            "network.delay_secs=0.03",
            "edges[0].loss_probability=0.4",
            "edges[6].sample_rate_hz=40",
            "edges[2].down=[[0.5, 0.9]]",
            "edges[7].delay_secs=0.0125",
        ],
    );
    let mut sim = Simulation::new(&s).unwrap();
    let mut snap = None;
    for k in 0..1500 {
        if k == 700 {
            snap = Some(sim.snapshot());
        }
        sim.step().unwrap();
    }
    let straight = state_digest(sim.state());
    assert!(sim.restore(&snap.unwrap()));
    assert_eq!(sim.step_index(), 700);
    for _ in 700..1500 {
        sim.step().unwrap();
    }
    assert_eq!(state_digest(sim.state()), straight);
    // And a fresh run gives the same bits (the loss stream is a function of the seed).
    assert_eq!(digest_after(&s, 1500), straight);
}

/// The delay history's memory is fixed by the longest delay, not by the run's length.
#[test]
fn delay_history_stays_bounded() {
    let s = with(&presets::demo_2d(), &["network.delay_secs=0.05"]);
    let mut sim = Simulation::new(&s).unwrap();
    let (nf, m) = (sim.num_followers(), sim.dim());
    // 52 frames (50 steps of delay, the frame being interpolated towards, the current one) of
    // q, q̇ and the paper law's message (s, p) per follower.
    let bound = 52 * nf * (2 * m + 2 * m) * 8;
    assert_eq!(sim.channel_bytes(), bound);
    for _ in 0..120_000 {
        sim.step().unwrap();
    }
    assert_eq!(sim.channel_bytes(), bound);
}

/// Loss: p = 0 is the instant channel; p = 1 on every link into a follower is warned about as
/// breaking Assumption 5, naming the follower.
#[test]
fn loss_extremes() {
    let s = presets::paper();
    assert_eq!(
        digest_after(&with(&s, &["network.loss_probability=0"]), 300),
        digest_after(&s, 300)
    );
    // F1 hears F5, F2 and L1: edges 0 (F1–F2), 4 (F5–F1) and 5 (L1→F1).
    let dead = with(
        &s,
        &[
            "edges[0].loss_probability=1",
            "edges[4].loss_probability=1",
            "edges[5].loss_probability=1",
        ],
    );
    let r = validate::validate(&dead);
    assert!(r.is_valid());
    assert!(
        r.warnings.iter().any(|w| {
            let t = w.to_string();
            t.contains("loss_probability = 1") && t.contains("F1") && t.contains("Assumption 5")
        }),
        "{:?}",
        r.warnings
    );
}

/// A switching schedule: the edge is absent while down, and an interval that leaves a follower
/// without a path from a leader is warned about with its times.
#[test]
fn switching_links() {
    // demo-2d: leaders L1→F1, L2→F3, L3→F4 and the path F1–F2–F3–F4. F2 hears F1 and F3 only.
    let s = with(
        &presets::demo_2d(),
        &["edges[0].down=[[1.0, 2.0]]", "edges[1].down=[[1.5, 3.0]]"],
    );
    let r = validate::validate(&s);
    assert!(r.is_valid(), "{:?}", r.errors);
    let warned: Vec<String> = r.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        warned
            .iter()
            .any(|w| w.contains("from t = 1.5 s to 2 s") && w.contains("F2")),
        "{warned:?}"
    );
    let mut sim = Simulation::new(&s).unwrap();
    let weight_f2_f1 = |sim: &Simulation| {
        sim.topology()
            .follower_neighbors(1)
            .iter()
            .find(|a| a.0 == 0)
            .map(|a| a.1)
    };
    assert_eq!(weight_f2_f1(&sim), Some(1.0));
    while sim.time_secs() < 1.2 {
        sim.step().unwrap();
    }
    assert_eq!(
        weight_f2_f1(&sim),
        Some(0.0),
        "edge F1–F2 is down on [1, 2)"
    );
    while sim.time_secs() < 2.2 {
        sim.step().unwrap();
    }
    assert_eq!(weight_f2_f1(&sim), Some(1.0));
}

/// The directed preset still contains: every follower ends within the hull tolerance, although
/// Theorem 1 does not cover it, and `check` says so.
#[test]
fn the_directed_ring_still_contains() {
    let s = presets::paper_directed();
    let report = check::check(&s);
    assert!(report.valid && report.directed);
    assert!(report.lb_min_real_part.unwrap() > 0.5);
    assert!(
        report
            .lb_eigenvalues_complex
            .iter()
            .any(|e| e[1].abs() > 0.5)
    );
    assert!(
        report
            .theorem_scope
            .contains("undirected follower graphs only")
    );
    let mut run = Run::new(&s, 1 << 20).unwrap();
    run.run_to(60.0, |_| {}).unwrap();
    let last = run.latest().unwrap();
    assert!(
        last.max_hull_distance() < 0.05,
        "hull distance {}",
        last.max_hull_distance()
    );
    assert!(run.containment_time().is_some_and(|t| t < 30.0));
    let _ = metrics::norm(&last.e1);
}

/// Bad channel and edge settings are refused with the field named.
#[test]
fn bad_network_input_names_the_field() {
    let s = presets::paper();
    for (edit, field) in [
        ("network.delay_secs=-0.1", "network.delay_secs"),
        ("edges[2].delay_secs=nan", "edges[2].delay_secs"),
        ("edges[3].loss_probability=1.5", "edges[3].loss_probability"),
        ("network.loss_probability=-0.2", "network.loss_probability"),
        ("edges[1].sample_rate_hz=0", "edges[1].sample_rate_hz"),
        ("network.sample_rate_hz=-5", "network.sample_rate_hz"),
        ("edges[0].down=[[2.0, 1.0]]", "edges[0].down[0]"),
        ("edges[0].down=[[1.0, 3.0], [2.0, 4.0]]", "edges[0].down[1]"),
        ("edges[0].down=[[-1.0, 3.0]]", "edges[0].down[0]"),
        ("network.delay_secs=1e6", "network.delay_secs"),
    ] {
        let r = validate::validate(&with(&s, &[edit]));
        assert!(
            r.errors.iter().any(|e| e.field == field),
            "{edit}: expected an error at {field}, got {:?}",
            r.errors
        );
    }
    let mut f_to_l = s.clone();
    f_to_l.edges.push(EdgeSpec::directed("F5", "L1"));
    let r = validate::validate(&f_to_l);
    assert!(
        r.errors
            .iter()
            .any(|e| e.field.ends_with(".directed") && e.message.contains("leaders do not listen")),
        "{:?}",
        r.errors
    );
    let mut l_to_l = s;
    l_to_l.edges.push(EdgeSpec::directed("L1", "L2"));
    assert!(!validate::validate(&l_to_l).is_valid());
}

/// Live edits through `set_network`: a delay added mid-run takes effect, keeps q and q̇, and a bad
/// one is refused with nothing changed.
#[test]
fn live_channel_edits() {
    let s = presets::paper();
    let mut sim = Simulation::new(&s).unwrap();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    let before = sim.state().to_vec();
    let mut net = s.network.clone();
    net.delay_secs = -1.0;
    assert!(sim.set_network(net.clone(), s.edges.clone()).is_err());
    assert_eq!(sim.state(), &before[..]);
    assert_eq!(sim.scenario().network, s.network);
    net.delay_secs = 0.05;
    sim.set_network(net, s.edges.clone()).unwrap();
    assert_eq!(sim.state(), &before[..]);
    assert!(sim.channel_bytes() > 0);
    for _ in 0..500 {
        sim.step().unwrap();
    }
    assert_eq!(sim.scenario().network.delay_secs, 0.05);
}

/// A recorded run with delayed channels keeps its full sampling grid (the CSV's resolution does
/// not depend on the channels), holds the channels' state only in keyframes, and a rewind lands on
/// a keyframe at or before the asked instant and resumes exactly.
#[test]
fn recorded_runs_keep_channels_at_keyframes_and_rewind_exactly() {
    let mut s = presets::paper_delay();
    s.integration.t_end_secs = 3.0;
    let mut straight = Run::new(&s, 1 << 30).unwrap();
    straight.run_to(3.0, |_| {}).unwrap();
    let samples = straight.recorder().samples();
    assert_eq!(samples.len(), 301, "one sample per 10 ms");
    let keyframes: Vec<f64> = samples
        .iter()
        .filter(|x| x.snapshot.network.is_some())
        .map(|x| x.t_secs)
        .collect();
    assert!(
        keyframes.len() >= 4 && keyframes.len() < samples.len() / 4,
        "{} keyframes",
        keyframes.len()
    );
    let kept: usize = samples
        .iter()
        .filter_map(|x| x.snapshot.network.as_ref())
        .map(|n| n.bytes())
        .sum();
    let per_sample = containment::sim::recorder::Recorder::sample_bytes(5, 4, 6);
    let ring = straight.sim().channel_state_bytes();
    // At most 4× the samples' own size, plus the keyframe at t = 0.
    assert!(
        kept <= 4 * samples.len() * per_sample + ring,
        "channel state {kept} B for {} samples",
        samples.len()
    );
    let end = state_digest(straight.sim().state());

    let mut run = Run::new(&s, 1 << 30).unwrap();
    run.run_to(3.0, |_| {}).unwrap();
    assert!(run.rewind_to(1.234));
    let t = run.sim().time_secs();
    assert!(
        t <= 1.234 && keyframes.iter().any(|&k| (k - t).abs() < 1e-9),
        "landed at {t}"
    );
    run.run_to(3.0, |_| {}).unwrap();
    assert_eq!(state_digest(run.sim().state()), end);
    assert_eq!(run.recorder().samples().len(), 301);
}

/// Before t = d every receiver uses its senders' initial values: at t = 0.25 s with a 0.5 s delay
/// on every link, e1 of each follower is Σ a_ij (q_i(t) − q_j(0)) + Σ a_il (q_i(t) − q_l(0)),
/// computed here from the scenario's initial values.
#[test]
fn before_the_delay_the_receivers_use_initial_values() {
    let s = with(&presets::demo_2d(), &["network.delay_secs=0.5"]);
    let mut sim = Simulation::new(&s).unwrap();
    let (m, nf) = (sim.dim(), sim.num_followers());
    let q0: Vec<f64> = s.followers.iter().flat_map(|f| f.q0.clone()).collect();
    let (leaders0, _) = sim.leader_states(0.0);
    for _ in 0..250 {
        sim.step().unwrap();
    }
    let t = sim.topology().clone();
    let q: Vec<f64> = (0..nf).flat_map(|i| sim.follower_q(i).to_vec()).collect();
    let e1 = sim.controller_signals().e1.clone();
    for i in 0..nf {
        for k in 0..m {
            let mut want = 0.0;
            for &(j, w) in t.follower_neighbors(i) {
                want += w * (q[i * m + k] - q0[j * m + k]);
            }
            for &(l, w) in t.leader_neighbors(i) {
                want += w * (q[i * m + k] - leaders0[l * m + k]);
            }
            assert!(
                (e1[i * m + k] - want).abs() < 1e-12,
                "follower {i}, coordinate {k}: {} vs {want}",
                e1[i * m + k]
            );
        }
    }
}

/// A gain edit with the same message layout leaves what is in flight alone: the channels' state
/// (history and held messages) is the same before and after `set_law`.
#[test]
fn a_gain_edit_keeps_the_channels_state() {
    let s = with(
        &presets::paper(),
        &["network.delay_secs=0.02", "edges[0].loss_probability=0.4"],
    );
    let mut sim = Simulation::new(&s).unwrap();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    let before = sim.snapshot().network;
    let mut law = s.controller.clone();
    law.paper_gains_mut().unwrap().alpha1 = 0.7;
    sim.set_law(None, law).unwrap();
    assert_eq!(sim.snapshot().network, before);
}
