//! End-to-end properties of runs: containment with the paper's gains, every preset, determinism,
//! live edits, bounded history, and clean failures.

use containment::sim::models::ModelError;
use containment::sim::presets;
use containment::sim::scenario::{EdgeSpec, GainSpec, MatrixSpec, ModelSpec, Nu0Policy};
use containment::sim::{Run, SimError, Simulation};

fn run_preset(name: &str, t_end: f64) -> Run {
    let s = presets::get(name).unwrap();
    let mut run = Run::new(&s, 64 << 20).unwrap();
    run.run_to(t_end, |_| {}).unwrap();
    run
}

/// The paper preset contains every follower with the paper's gains: ‖E1‖ → small, every
/// follower's configuration hull distance small and falling by t_end, and each follower near its q_d.
#[test]
fn paper_preset_contains_every_follower() {
    let run = run_preset("paper", 60.0);
    let samples = run.recorder().samples();
    let first = &samples[0];
    let last = samples.last().unwrap();
    assert!(
        last.e1_norm < 1e-3 * first.e1_norm,
        "‖E1‖ went from {} to {}",
        first.e1_norm,
        last.e1_norm
    );
    let mid = samples.iter().find(|s| s.t_secs >= 10.0).unwrap();
    let m = run.sim().dim();
    for i in 0..run.sim().num_followers() {
        let d_end = last.hull_distance_configuration[i];
        assert!(d_end < 1e-3, "follower {i} ends {d_end} from the hull");
        let tail_max = samples
            .iter()
            .filter(|s| s.t_secs >= 50.0)
            .map(|s| s.hull_distance_configuration[i])
            .fold(0.0, f64::max);
        assert!(
            tail_max <= mid.hull_distance_configuration[i].max(1e-3),
            "follower {i}'s hull distance did not fall"
        );
        let gap: f64 = (0..m)
            .map(|k| (last.follower_q(i, m)[k] - last.equilibrium_q[i * m + k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            gap < 1e-3,
            "follower {i} is {gap} from its Lemma 1 equilibrium"
        );
    }
    assert!(
        run.containment_time().is_some_and(|t| t < 40.0),
        "containment time {:?}",
        run.containment_time()
    );
}

/// Every preset runs to its horizon without error and ends contained (hull distance within tolerance).
#[test]
fn every_preset_runs_and_contains() {
    for p in presets::PRESETS {
        let s = (p.build)();
        let mut run = Run::new(&s, 64 << 20).unwrap_or_else(|r| panic!("{} invalid: {r}", p.name));
        run.run_to(s.integration.t_end_secs, |_| {})
            .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        let last = run.latest().unwrap();
        assert!(
            last.max_hull_distance() <= s.metrics.containment_tolerance,
            "{}: max hull distance {}",
            p.name,
            last.max_hull_distance()
        );
        assert!(last.e1_norm.is_finite());
    }
}

/// Same scenario and seed → bit-identical states; another seed → a different run.
#[test]
fn same_seed_gives_identical_results() {
    let s = presets::paper();
    let go = |seed: u64| {
        let mut s = s.clone();
        s.seed = seed;
        let mut sim = Simulation::new(&s).unwrap();
        for _ in 0..3000 {
            sim.step().unwrap();
        }
        sim.state()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<u64>>()
    };
    assert_eq!(go(5), go(5));
    assert_ne!(go(5), go(6));
}

/// A network big enough to be split over threads gives the same bits on 1, 2 and 3 threads, and
/// the same bits as the single-threaded evaluation of the controller it is built from.
#[test]
#[cfg(feature = "parallel")]
fn thread_count_does_not_change_the_bits() {
    for (model, n) in [
        (presets::SwarmModel::Auv, 1_600),
        (presets::SwarmModel::DoubleIntegrator, 4_400),
    ] {
        let s = presets::swarm(n, model, 3);
        // Big enough that each stage, the integrator's sums and the checks after a step are
        // spread over the threads (and, for the point masses, that the rounds prefetch their
        // far senders).
        assert!(n * s.dim >= containment::sim::PARALLEL_MIN_COORDS);
        if matches!(model, presets::SwarmModel::DoubleIntegrator) {
            assert!(n >= containment::sim::graph::FAR_MIN_FOLLOWERS);
        }
        let go = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut sim = Simulation::new(&s).unwrap();
                for _ in 0..20 {
                    sim.step().unwrap();
                }
                sim.state()
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<u64>>()
            })
        };
        let one = go(1);
        assert_eq!(one, go(2), "{model:?}: 2 threads differ from 1");
        assert_eq!(one, go(3), "{model:?}: 3 threads differ from 1");
        // And the run moved: a test of identical zeros would prove nothing.
        let start: Vec<u64> = Simulation::new(&s)
            .unwrap()
            .state()
            .iter()
            .map(|v| v.to_bits())
            .collect();
        assert_ne!(one, start);
    }
}

fn paper_law(gains: GainSpec) -> containment::sim::laws::LawSpec {
    containment::sim::laws::LawSpec::Paper(containment::sim::scenario::PaperSpec {
        nu0: Nu0Policy::Zero,
        gains,
    })
}

fn paper_gains(sim: &Simulation, i: usize) -> &containment::sim::laws::paper::PaperLaw {
    match &sim.laws()[i] {
        containment::sim::laws::Law::Paper(p) => p,
        other => panic!("follower {i} runs {}", other.kind()),
    }
}

/// Changing gains between steps keeps the state and ν, and the new gains act from the next step.
#[test]
fn live_gain_change_keeps_state() {
    let mut sim = Simulation::new(&presets::paper()).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let before = sim.state().to_vec();
    let t = sim.time_secs();
    let mut g = GainSpec::paper();
    g.alpha1 = 0.7;
    g.k_s = MatrixSpec::Scalar(42.0);
    sim.set_law(Some(2), paper_law(g)).unwrap();
    assert_eq!(sim.state(), &before[..]);
    assert_eq!(sim.time_secs(), t);
    assert_eq!(paper_gains(&sim, 2).alpha1, 0.7);
    assert_eq!(paper_gains(&sim, 1).alpha1, 0.2);
    let own = sim.scenario().followers[2].controller.as_ref();
    assert_eq!(
        own.and_then(|c| c.as_paper()).map(|p| p.gains.alpha1),
        Some(0.7)
    );
    // Invalid gains are refused and change nothing.
    let mut bad = GainSpec::paper();
    bad.alpha2 = -1.0;
    let err = sim.set_law(None, paper_law(bad)).unwrap_err();
    assert!(err.errors[0].field.contains("alpha2"));
    assert_eq!(paper_gains(&sim, 0).alpha2, 0.1);
}

/// An edge edit that breaks Assumption 5 is refused naming the follower; a valid one applies,
/// moves the equilibria and keeps the state.
#[test]
fn live_topology_edit_is_checked() {
    let mut sim = Simulation::new(&presets::paper()).unwrap();
    sim.step().unwrap();
    let state = sim.state().to_vec();
    let w_before = sim.equilibrium_weights().clone();
    // Cut F3 off: remove F2–F3, F3–F4 and L3→F3.
    let cut: Vec<EdgeSpec> = sim
        .scenario()
        .edges
        .iter()
        .filter(|e| !(e.from == "F3" || e.to == "F3"))
        .cloned()
        .collect();
    let err = sim.set_edges(cut).unwrap_err();
    assert!(err.errors.iter().any(|e| e.message.contains("F3")), "{err}");
    assert_eq!(sim.equilibrium_weights(), &w_before);
    let mut more = sim.scenario().edges.clone();
    more.push(EdgeSpec::new("L1", "F3"));
    sim.set_edges(more).unwrap();
    assert_ne!(sim.equilibrium_weights(), &w_before);
    assert_eq!(sim.state(), &state[..]);
    assert_eq!(sim.topology().leader_neighbors(2).len(), 2);
}

/// ν(0) = "zero_torque" makes τ(0) = 0; the default ν(0) = 0 does not.
#[test]
fn nu0_zero_torque_gives_zero_initial_torque() {
    let mut s = presets::paper();
    s.controller.as_paper_mut().unwrap().nu0 = Nu0Policy::ZeroTorque;
    let mut sim = Simulation::new(&s).unwrap();
    assert!(sim.controller_signals().tau.iter().all(|t| t.abs() < 1e-9));
    let mut sim = Simulation::new(&presets::paper()).unwrap();
    assert!(sim.controller_signals().tau.iter().any(|t| t.abs() > 1.0));
}

/// The history stays within its budget over a long run (it decimates), and still covers the whole run.
#[test]
fn recorder_memory_is_bounded() {
    let mut s = presets::paper_double();
    s.integration.record_interval_secs = 0.001;
    let mut run = Run::new(&s, 1 << 20).unwrap();
    let cap = run.recorder().capacity();
    run.run_to(20.0, |_| {}).unwrap();
    let n = run.recorder().samples().len();
    assert!(n <= cap, "{n} samples > capacity {cap}");
    assert!(run.recorder().stride() > 1);
    let samples = run.recorder().samples();
    assert_eq!(samples[0].t_secs, 0.0);
    assert!(samples.last().unwrap().t_secs > 19.0);
    assert!(samples.windows(2).all(|w| w[0].t_secs < w[1].t_secs));
}

/// Rewinding to a recorded instant and re-simulating with the same gains reproduces the original run exactly.
#[test]
fn rewind_and_resimulate_is_exact() {
    let s = presets::demo_2d();
    let mut run = Run::new(&s, 64 << 20).unwrap();
    run.run_to(4.0, |_| {}).unwrap();
    let end = run.sim().state().to_vec();
    assert!(run.rewind_to(2.0));
    assert!((run.sim().time_secs() - 2.0).abs() < 1e-9);
    run.run_to(4.0, |_| {}).unwrap();
    assert_eq!(run.sim().state(), &end[..]);
}

/// A huge dt makes RK4 diverge: the run stops with an error naming time and follower, never NaN silently.
#[test]
fn huge_dt_diverges_with_a_clear_error() {
    let mut s = presets::paper_double();
    s.integration.dt_secs = 0.5;
    let mut sim = Simulation::new(&s).unwrap();
    let err = (0..200)
        .find_map(|_| sim.step().err())
        .expect("dt = 0.5 s should diverge");
    match &err {
        SimError::Diverged {
            follower, t_secs, ..
        } => assert!(follower.starts_with('F') && *t_secs > 0.0),
        other => panic!("unexpected {other:?}"),
    }
    assert!(
        sim.state().iter().all(|v| v.is_finite()),
        "the state kept the last finite values"
    );
}

/// An AUV pitching through 90° stops with PitchSingularity naming the follower, not with NaN.
#[test]
fn auv_pitch_singularity_stops_the_run() {
    let mut s = presets::paper();
    // F2 starts at 84.9° pitch, pitching up at 2 rad/s: it crosses the 85° limit within a step or two.
    s.followers[1].q0[4] = 84.9f64.to_radians();
    s.followers[1].qd0 = Some(vec![0.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
    let mut sim = Simulation::new(&s).unwrap();
    let err = (0..1000)
        .find_map(|_| sim.step().err())
        .expect("pitch should reach the singularity");
    match err {
        SimError::Model {
            source: ModelError::PitchSingularity { pitch_deg },
            follower,
            index,
            t_secs,
        } => {
            assert_eq!(follower, "F2");
            assert_eq!(index, 1);
            assert!(pitch_deg > 85.0 && pitch_deg < 86.0, "{pitch_deg}");
            assert!(t_secs < 0.1);
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err_free(&sim));
}

/// An AUV resting at 84.2° pitch makes a step blow up before its pitch reaches the 85° guard; the
/// stop names that AUV, not a neighbour whose stage state went wild (found by the fuzzer).
#[test]
fn a_blow_up_near_the_singularity_names_the_pitched_auv() {
    let mut s = presets::paper();
    s.followers[0].q0[4] = 1.47;
    s.followers[0].qd0 = None;
    let mut sim = Simulation::new(&s).unwrap();
    let err = (0..5000)
        .find_map(|_| sim.step().err())
        .expect("the run stops");
    match err {
        SimError::Model {
            source: ModelError::PitchSingularity { pitch_deg },
            follower,
            ..
        } => {
            assert_eq!(follower, "F1");
            assert!(
                pitch_deg.abs() < 90.0,
                "a real pitch, not garbage: {pitch_deg}"
            );
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err_free(&sim));
}

fn err_free(sim: &Simulation) -> bool {
    sim.state().iter().all(|v| v.is_finite())
}

/// Nonidentical followers are really simulated as different plants (the per-follower model parameters are used).
#[test]
fn nonidentical_followers_behave_differently() {
    let mut s = presets::paper_double();
    for f in &mut s.followers {
        f.q0 = vec![0.0, 0.0, 0.0];
        f.qd0 = None;
    }
    // Make the graph symmetric for F2 and F5 (same neighbours structure is not needed: compare one step with masses swapped).
    let mut sim = Simulation::new(&s).unwrap();
    sim.step().unwrap();
    let a = sim.follower_qd(0).to_vec();
    if let ModelSpec::DoubleIntegrator { mass } = &mut s.followers[0].model {
        *mass *= 2.0;
    }
    let mut sim2 = Simulation::new(&s).unwrap();
    sim2.step().unwrap();
    let b = sim2.follower_qd(0).to_vec();
    for k in 0..3 {
        if a[k] != 0.0 {
            assert!(
                (a[k] / b[k] - 2.0).abs() < 0.1,
                "doubling the mass should halve the first-step velocity: {a:?} vs {b:?}"
            );
        }
    }
}
