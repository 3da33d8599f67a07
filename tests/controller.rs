//! The controller of eqs. (8)–(9): one-hop, model-free, and equal to the paper's stacked form.

use containment::sim::controller::{self, ControllerSignals, NetworkState};
use containment::sim::graph::Topology;
use containment::sim::laws::paper::{Nu0Policy, PaperLaw};
use containment::sim::laws::{Law, sgn};
use nalgebra::{DMatrix, DVector};

/// A path F0–F1–…–F7 with leader L0 → F0 and L1 → F7, m = 2.
fn path() -> Topology {
    let fe: Vec<_> = (0..7).map(|i| (i, i + 1, 1.0 + 0.1 * i as f64)).collect();
    Topology::new(2, 8, &fe, &[(0, 0, 1.0), (1, 7, 2.0)])
}

fn gains(n: usize) -> Vec<PaperLaw> {
    (0..n)
        .map(|i| {
            PaperLaw::new(
                &[3.0 + i as f64, 0.5, 0.5, 2.0],
                &[0.7, 0.3 + 0.1 * i as f64],
                0.4,
                0.9,
                Nu0Policy::Zero,
            )
        })
        .collect()
}

struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    nu: Vec<f64>,
    lq: Vec<f64>,
    lqd: Vec<f64>,
}

fn state() -> State {
    let f = |k: usize, a: f64| {
        (0..k)
            .map(|j| a * ((j * 7 + 3) % 11) as f64 - 2.0)
            .collect::<Vec<f64>>()
    };
    State {
        q: f(16, 0.31),
        qd: f(16, 0.17),
        nu: f(16, 0.05),
        lq: f(4, 0.9),
        lqd: f(4, 0.2),
    }
}

fn eval(t: &Topology, g: &[PaperLaw], s: &State) -> ControllerSignals {
    let laws: Vec<Law> = g.iter().cloned().map(Law::Paper).collect();
    let mut out = ControllerSignals::new(8, 2, controller::message_stride(&laws, 2), 16);
    let offsets: Vec<usize> = (0..=8).map(|i| 2 * i).collect();
    let x = NetworkState {
        dim: 2,
        q: &s.q,
        qd: &s.qd,
        z: &s.nu,
        z_offsets: &offsets,
        leader_q: &s.lq,
        leader_qd: &s.lqd,
        received: None,
    };
    controller::evaluate(t, &laws, &x, &mut out);
    out
}

/// One hop: follower 0's τ depends on its neighbour F1's state (and, through F1's transmitted e2,
/// on F2), but not on followers three or more hops away.
#[test]
fn controller_is_one_hop() {
    let (t, g) = (path(), gains(8));
    let base = eval(&t, &g, &state());
    let tau0 = base.tau[0..2].to_vec();
    for far in 3..8 {
        let mut s = state();
        s.q[far * 2] += 10.0;
        s.qd[far * 2 + 1] -= 5.0;
        s.nu[far * 2] += 3.0;
        let out = eval(&t, &g, &s);
        assert_eq!(
            out.tau[0..2],
            tau0[..],
            "τ_F0 changed when F{far} (≥ 3 hops away) moved"
        );
        assert_eq!(
            out.z_dot[0..2],
            base.z_dot[0..2],
            "ν̇_F0 changed when F{far} moved"
        );
    }
    // A neighbour's state does matter.
    let mut s = state();
    s.q[2] += 1.0;
    assert_ne!(eval(&t, &g, &s).tau[0..2], tau0[..]);
    // The leader that is not linked to F0 (L1 → F7) does not matter.
    let mut s = state();
    s.lq[2] += 4.0;
    assert_eq!(eval(&t, &g, &s).tau[0..2], tau0[..]);
}

/// The per-follower law equals the paper's stacked form τ = −(L_B⊗I)(K_s+I)E2 + ν and
/// ν̇ = −(L_B⊗I)((K_s+I)Λ2E2 + β Sgn(E2)), with E1 = (L_B⊗I)Q_F + (L_L⊗I)Q_L.
#[test]
fn controller_matches_stacked_form() {
    let (t, g, s) = (path(), gains(8), state());
    let out = eval(&t, &g, &s);
    let (m, n) = (2, 8);
    let kron = |a: &DMatrix<f64>| a.kronecker(&DMatrix::<f64>::identity(m, m));
    let lb = kron(&t.lb_dense());
    let ll = kron(&t.ll_dense());
    let e1 = &lb * DVector::from_vec(s.q.clone()) + &ll * DVector::from_vec(s.lq.clone());
    let e1d = &lb * DVector::from_vec(s.qd.clone()) + &ll * DVector::from_vec(s.lqd.clone());
    let mut k = DMatrix::zeros(n * m, n * m);
    let mut a1 = DMatrix::zeros(n * m, n * m);
    let mut a2 = DMatrix::zeros(n * m, n * m);
    let mut beta = DMatrix::zeros(n * m, n * m);
    for i in 0..n {
        for r in 0..m {
            for c in 0..m {
                k[(i * m + r, i * m + c)] = g[i].ks_plus_identity()[r * m + c];
            }
            a1[(i * m + r, i * m + r)] = g[i].alpha1;
            a2[(i * m + r, i * m + r)] = g[i].alpha2;
            beta[(i * m + r, i * m + r)] = g[i].chi()[r];
        }
    }
    let e2 = &e1d + &a1 * &e1;
    let tau = -(&lb * &k * &e2) + DVector::from_vec(s.nu.clone());
    let sg = e2.map(sgn);
    let nud = -(&lb * (&k * &a2 * &e2 + &beta * sg));
    let close = |a: &[f64], b: &DVector<f64>| {
        a.iter()
            .zip(b.iter())
            .all(|(x, y)| (x - y).abs() <= 1e-10 * (1.0 + y.abs()))
    };
    assert!(close(&out.e1, &e1));
    // The transmitted s_i = (k_s,i + I) e2_i (the first m numbers of each paper message).
    let s_sent: Vec<f64> = (0..n).flat_map(|i| out.message(i)[..m].to_vec()).collect();
    assert!(close(&s_sent, &(&k * &e2)), "s differs from (K_s + I) E2");
    assert!(close(&out.tau, &tau), "τ differs from the stacked form");
    assert!(close(&out.z_dot, &nud), "ν̇ differs from the stacked form");
}

/// Sgn(0) = 0 (model-notes §2), so a follower at rest on its equilibrium gets no sign kick.
#[test]
fn sign_of_zero_is_zero() {
    assert_eq!(sgn(0.0), 0.0);
    assert_eq!(sgn(-0.0), 0.0);
    assert_eq!(sgn(1e-300), 1.0);
    assert_eq!(sgn(-2.0), -1.0);
}

/// Model-free: neither the controller's rounds nor any law's source names a model or the disturbance.
#[test]
fn controller_source_reads_no_model() {
    for src in [
        include_str!("../src/sim/controller.rs"),
        include_str!("../src/sim/laws/mod.rs"),
        include_str!("../src/sim/laws/paper.rs"),
        include_str!("../src/sim/laws/pd.rs"),
        include_str!("../src/sim/laws/sliding_mode.rs"),
    ] {
        check_source(src);
    }
}

fn check_source(src: &str) {
    let code: String = src
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
        // Drop string literals (the laws' guarantee texts talk about the disturbance).
        .split('"')
        .step_by(2)
        .collect();
    for forbidden in [
        "models",
        "Model",
        "disturbance",
        "Disturbance",
        "el_terms",
        "acceleration",
    ] {
        assert!(
            !code.contains(forbidden),
            "a controller source mentions {forbidden}"
        );
    }
}

/// A network large enough for the rounds to prefetch its far senders (the swarm's chords) gives
/// the same bits evaluated over all followers at once as one follower at a time, and its e1 is
/// eq. (3)'s sum as `controller::errors` forms it.
#[test]
fn large_network_rounds_match_follower_by_follower() {
    let n = containment::sim::graph::FAR_MIN_FOLLOWERS + 500;
    let mut fe: Vec<_> = (0..n).map(|i| (i, (i + 1) % n, 1.0)).collect();
    fe.extend((0..n / 10).map(|k| (10 * k, (10 * k * 37 + n / 3) % n, 0.7)));
    fe.retain(|&(a, b, _)| a != b);
    let t = Topology::new(2, n, &fe, &[(0, 0, 1.0), (1, n / 2, 2.0)]);
    assert_eq!(
        t.far_arcs().is_empty(),
        !containment::sim::graph::FAR_PREFETCH
    );
    let laws: Vec<Law> = gains(n).into_iter().map(Law::Paper).collect();
    let wave = |k: usize, a: f64| -> Vec<f64> {
        (0..k)
            .map(|j| a * ((j * 7 + 3) % 11) as f64 - 2.0)
            .collect()
    };
    let (q, qd, nu, lq, lqd) = (
        wave(2 * n, 0.31),
        wave(2 * n, 0.17),
        wave(2 * n, 0.05),
        wave(4, 0.9),
        wave(4, 0.2),
    );
    let offsets: Vec<usize> = (0..=n).map(|i| 2 * i).collect();
    let x = NetworkState {
        dim: 2,
        q: &q,
        qd: &qd,
        z: &nu,
        z_offsets: &offsets,
        leader_q: &lq,
        leader_qd: &lqd,
        received: None,
    };
    let stride = controller::message_stride(&laws, 2);
    let mut all = ControllerSignals::new(n, 2, stride, 2 * n);
    controller::evaluate(&t, &laws, &x, &mut all);
    let mut one = ControllerSignals::new(n, 2, stride, 2 * n);
    for i in 0..n {
        let e = controller::errors::<2>(&t, &x, i);
        assert_eq!(all.e1[2 * i..2 * i + 2], e.e1, "e1 of follower {i}");
        controller::messages(
            &t,
            &laws,
            &x,
            i..i + 1,
            stride,
            controller::MessagesMut {
                e1: &mut one.e1[2 * i..2 * i + 2],
                e1_dot: &mut one.e1_dot[2 * i..2 * i + 2],
                messages: &mut one.messages[stride * i..stride * (i + 1)],
            },
        );
    }
    let r1 = controller::Round1 {
        e1: &one.e1,
        e1_dot: &one.e1_dot,
        messages: &one.messages,
        stride,
        received: None,
    };
    for i in 0..n {
        controller::inputs(
            &t,
            &laws,
            &x,
            &r1,
            i..i + 1,
            controller::InputsMut {
                tau: &mut one.tau[2 * i..2 * i + 2],
                z_dot: &mut one.z_dot[2 * i..2 * i + 2],
            },
        );
    }
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&all.messages), bits(&one.messages));
    assert_eq!(bits(&all.tau), bits(&one.tau));
    assert_eq!(bits(&all.z_dot), bits(&one.z_dot));
}
