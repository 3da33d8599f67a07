//! The preset registry, shared by the CLI, the app and the tests. Each preset is a named
//! constructor; `assets/scenarios/<name>.toml` holds the same scenario as a file
//! (a test checks they agree; `containment export <name>` regenerates one).

use super::leaders::SineTerm;
use super::models::{AuvParams, DisturbanceFrame, TwoLinkParams};
use super::scenario::*;

pub mod swarm;
pub mod water;
pub use swarm::{SwarmError, SwarmGraph, SwarmModel, SwarmSpec};
pub use water::{paper_cross_current, paper_prestero, paper_saturated};

/// A named preset.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Registry name, e.g. "paper".
    pub name: &'static str,
    /// One line for menus and `containment presets`.
    pub summary: &'static str,
    /// Builds the scenario.
    pub build: fn() -> Scenario,
}

/// All presets, in menu order.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "paper",
        summary: "The paper's §6: 4 helix leaders, 5 REMUS 100 AUVs (6 DOF), paper gains and disturbance",
        build: paper,
    },
    Preset {
        name: "paper-vs-baselines",
        summary: "The paper scenario under the paper's law, PD, sliding mode and the paper's law with χ ≈ 0 (containment compare)",
        build: paper_vs_baselines,
    },
    Preset {
        name: "paper-prestero",
        summary: "The paper's scenario with Prestero's full REMUS 100: 6.7 N positively buoyant, coupled added mass, Munk moments",
        build: paper_prestero,
    },
    Preset {
        name: "paper-cross-current",
        summary: "The paper's scenario in a steady 0.3 m/s cross-current (earth y) that the controller never sees",
        build: paper_cross_current,
    },
    Preset {
        name: "paper-saturated",
        summary: "The paper's scenario with thrusters limited to 40 N / 2 N·m per axis and a 0.1 s lag: saturation costs containment time",
        build: paper_saturated,
    },
    Preset {
        name: "paper-delay",
        summary: "The paper's scenario with a 50 ms delay on every ring link; compare 0 / 20 / 50 / 100 / 300 ms (300 ms loses containment)",
        build: paper_delay,
    },
    Preset {
        name: "paper-directed",
        summary: "The paper's scenario on a one-way ring F1→F2→F3→F4→F5→F1: L_B not symmetric, complex eigenvalues, still contained",
        build: paper_directed,
    },
    Preset {
        name: "paper-double",
        summary: "Same network and leaders, nonidentical 3-D double integrators",
        build: paper_double,
    },
    Preset {
        name: "arms",
        summary: "4 leader arms, 5 nonidentical planar two-link arms with gravity, in joint space",
        build: arms,
    },
    Preset {
        name: "demo-2d",
        summary: "Small planar teaching example: 3 leaders on a rotating triangle, 4 point masses",
        build: demo_2d,
    },
];

/// The scenario of a preset by name.
pub fn get(name: &str) -> Option<Scenario> {
    PRESETS.iter().find(|p| p.name == name).map(|p| (p.build)())
}

/// Names of all presets, in menu order.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}

const PAPER_LEADERS: [[f64; 3]; 4] = [
    [-0.5, 0.5, 0.0],
    [-0.5, -0.5, 0.0],
    [0.5, -0.5, 1.0],
    [0.5, 0.5, 1.0],
];
const PAPER_FOLLOWERS: [[f64; 3]; 5] = [
    [0.0, 0.6, 0.1],
    [0.1, 0.2, 0.05],
    [0.8, -0.2, 0.0],
    [-0.8, 0.1, 0.1],
    [0.2, 0.7, 0.05],
];

pub(crate) fn pad(p: &[f64], m: usize) -> Vec<f64> {
    let mut v: Vec<f64> = p.iter().copied().take(m).collect();
    v.resize(m, 0.0);
    v
}

/// Model-notes §1 default topology: ring F1–…–F5–F1, L1→F1, L2→F2, L3→F3, L4→F4, weights 1.
fn paper_edges() -> Vec<EdgeSpec> {
    let mut e: Vec<EdgeSpec> = (1..=5)
        .map(|i| EdgeSpec::new(&format!("F{i}"), &format!("F{}", i % 5 + 1)))
        .collect();
    e.extend((1..=4).map(|l| EdgeSpec::new(&format!("L{l}"), &format!("F{l}"))));
    e
}

pub(crate) fn paper_like(
    name: &str,
    description: &str,
    m: usize,
    model: impl Fn(usize) -> ModelSpec,
    frame: DisturbanceFrame,
) -> Scenario {
    Scenario {
        name: name.into(),
        description: description.into(),
        dim: m,
        seed: 1,
        assumed: vec![
            "Network topology: the paper's Fig. 1 is not available; assumed ring F1–F2–F3–F4–F5–F1 with L1→F1, L2→F2, L3→F3, L4→F4, all weights 1".into(),
            "Followers' initial velocity q̇(0) = [2, 0, 0, 0, 0, 0] (the paper lists five entries)".into(),
        ],
        integration: Integration::default(),
        controller: LawSpec::Paper(PaperSpec { nu0: Nu0Policy::Zero, gains: GainSpec::paper_for_dim(m) }),
        disturbance: DisturbanceSpec::Paper { frame },
        current: None,
        metrics: MetricsSpec::default(),
        leaders: PAPER_LEADERS
            .iter()
            .enumerate()
            .map(|(l, p)| LeaderSpec { name: format!("L{}", l + 1), motion: MotionSpec::PaperHelix { q0: pad(p, m) } })
            .collect(),
        followers: PAPER_FOLLOWERS
            .iter()
            .enumerate()
            .map(|(i, p)| FollowerSpec {
                name: format!("F{}", i + 1),
                model: model(i),
                q0: pad(p, m),
                qd0: Some(pad(&[2.0], m)),
                controller: None,
                gains: GainOverride::default(),
                current: None,
                actuator: None,
            })
            .collect(),
        variants: Vec::new(),
        network: Default::default(),
        edges: paper_edges(),
    }
}

/// The paper's AUV scenario (§6, model-notes §§1–7).
pub fn paper() -> Scenario {
    paper_like(
        "paper",
        "Klotz, Cheng & Dixon (2016) §6: four leaders on an inclined rectangle moving along a helix (radius 2 m, period 62.8 s); five fully actuated REMUS 100 AUVs with the paper's gains and disturbance (body frame, random heave term).",
        6,
        |_| ModelSpec::Auv {
            params: AuvParams::default(),
        },
        DisturbanceFrame::Body,
    )
}

/// The paper scenario with four `[[variants]]` for `containment compare` and the app's Compare
/// mode: the paper's law first, then the baselines, each a fair, tuned attempt on the same seed.
///
/// Tuning (60 s runs of this scenario, peak ‖force‖ kept near the paper law's 633 N t = 0 spike):
/// PD uses k_d = the paper's k_s and k_p = k_s with the rotational entries doubled; 3× those gains cut
/// its steady ‖E1‖ only ~3× (2.1e-2 → 7.3e-3) at 3× the peak force (2,060 N). Sliding mode keeps
/// the paper's k_s and α1 and takes the smallest β of those tried (5, 20, 50 N) that keeps every
/// follower inside the hull tolerance: β = 20 N / 1 N·m. "paper χ≈0" switches the robust sign term
/// off (χ = 1e-6) — the paper's own controller without what Theorem 1 needs to reject d.
pub fn paper_vs_baselines() -> Scenario {
    let mut s = paper();
    s.name = "paper-vs-baselines".into();
    s.description = "The paper's scenario (§6) run four ways on identical seeds, initial states, leader paths and disturbance: the paper's robust law (eqs. 8–9), a PD law, a sliding-mode law, and the paper's law with its robust sign term switched off (χ ≈ 0). `containment compare paper-vs-baselines --out DIR` writes the table and overlay figures.".into();
    s.assumed.push(
        "Not from the paper: the baseline laws and their tuning (see the preset's doc comment)"
            .into(),
    );
    let variant = |name: &str, set: &[&str]| VariantSpec {
        name: name.into(),
        set: set.iter().map(|e| (*e).to_owned()).collect(),
    };
    s.variants = vec![
        variant("paper", &[]),
        variant(
            "pd",
            &[
                r#"controller={kind="pd", gains={k_p=[150.0, 150.0, 150.0, 2.0, 10.0, 140.0], k_d=[150.0, 150.0, 150.0, 2.0, 6.0, 70.0]}}"#,
            ],
        ),
        variant(
            "sliding_mode",
            &[
                r#"controller={kind="sliding_mode", gains={k_s=[150.0, 150.0, 150.0, 1.0, 5.0, 70.0], beta=[20.0, 20.0, 20.0, 1.0, 1.0, 1.0], alpha1=0.2}}"#,
            ],
        ),
        variant("paper chi~0", &["controller.gains.chi=1e-6"]),
    ];
    s
}

/// The paper's scenario with delayed ring links (the paper's conclusion names communication delay
/// as future work). The delay is `[network] delay_secs`, and the leader links set their own
/// `delay_secs = 0`, so `network.delay_secs=…` in a variant moves the ring's delay alone.
pub fn paper_delay() -> Scenario {
    let mut s = paper();
    s.name = "paper-delay".into();
    s.description = "The paper's scenario (§6) with every follower–follower link of the ring delayed by 50 ms (the leaders' links stay instant): each follower uses its neighbours' q, q̇, s and p as they were 50 ms ago. `containment compare paper-delay --out DIR` runs 0, 20, 50, 100 and 300 ms side by side: containment slows, the residual ‖E1‖ grows with the delay, and at 300 ms the followers never settle inside the hull.".into();
    s.assumed.push("Not from the paper: delays on the ring (the paper assumes instant communication; its conclusion names delay as future work)".into());
    s.network.delay_secs = 0.05;
    for e in s.edges.iter_mut().filter(|e| e.from.starts_with('L')) {
        e.delay_secs = Some(0.0);
    }
    // "50 ms" is the scenario itself (no edits): the app's Compare mode names its base row after
    // it and runs the other four beside it.
    let variant = |name: &str, d: Option<f64>| VariantSpec {
        name: name.into(),
        set: d
            .map(|d| format!("network.delay_secs={d}"))
            .into_iter()
            .collect(),
    };
    s.variants = vec![
        variant("instant", Some(0.0)),
        variant("20 ms", Some(0.02)),
        variant("50 ms", None),
        variant("100 ms", Some(0.1)),
        variant("300 ms", Some(0.3)),
    ];
    s
}

/// The paper's scenario on a directed ring: Theorem 1 is proved for undirected follower graphs
/// only, yet every follower is reachable from a leader and L_B's eigenvalues have positive real
/// parts, so Lemma 1's equilibria lie in the hull and the run still contains.
pub fn paper_directed() -> Scenario {
    let mut s = paper();
    s.name = "paper-directed".into();
    s.description = "The paper's scenario (§6) with the ring made one-way, F1→F2→F3→F4→F5→F1, and the same leader links: each follower hears only the follower before it. L_B is not symmetric and has complex eigenvalues; Theorem 1 is not proved for this graph, and yet every follower still ends inside the leaders' hull.".into();
    s.assumed.push("Not from the paper: a directed follower graph (Theorem 1 covers undirected follower graphs only)".into());
    for e in s.edges.iter_mut().filter(|e| e.from.starts_with('F')) {
        e.directed = true;
    }
    s
}

/// The paper's network with nonidentical point masses in 3-D.
pub fn paper_double() -> Scenario {
    // Nonidentical masses around the AUV's surge mass (31.87 kg), ±20 %.
    const MASSES: [f64; 5] = [25.5, 28.7, 31.9, 35.1, 38.2];
    paper_like(
        "paper-double",
        "The paper's leaders, network, gains (first three entries) and disturbance, with five nonidentical 3-D double integrators (25.5–38.2 kg).",
        3,
        |i| ModelSpec::DoubleIntegrator {
            mass: MASSES[i % MASSES.len()],
        },
        DisturbanceFrame::Configuration,
    )
}

/// The joint-space sweep every leader of the `arms` preset (and of arm swarms) makes about its
/// own centre.
fn arm_leader_sweep() -> Vec<SineTerm> {
    vec![
        SineTerm {
            coord: 0,
            amplitude: 0.4,
            omega_rad_s: 0.3,
            phase_rad: 0.0,
        },
        SineTerm {
            coord: 1,
            amplitude: 0.3,
            omega_rad_s: 0.2,
            phase_rad: 1.0,
        },
    ]
}

/// Four leader arms and five nonidentical follower arms in joint space.
pub fn arms() -> Scenario {
    let corners = [[0.2, 0.3], [1.0, 0.3], [1.0, 1.1], [0.2, 1.1]];
    let leaders = corners
        .iter()
        .enumerate()
        .map(|(l, c)| LeaderSpec {
            name: format!("L{}", l + 1),
            motion: MotionSpec::Sinusoids {
                q0: c.to_vec(),
                v: None,
                terms: arm_leader_sweep(),
            },
        })
        .collect();
    let starts = [[0.0, 0.0], [1.4, -0.2], [0.6, 1.6], [-0.4, 0.8], [1.5, 1.3]];
    let scale = [0.8, 0.9, 1.0, 1.1, 1.25];
    let followers = starts
        .iter()
        .zip(scale)
        .enumerate()
        .map(|(i, (q, s))| {
            let d = TwoLinkParams::default();
            FollowerSpec {
                name: format!("F{}", i + 1),
                model: ModelSpec::TwoLinkArm {
                    params: TwoLinkParams {
                        m1: d.m1 * s,
                        m2: d.m2 * s,
                        i1: d.i1 * s,
                        i2: d.i2 * s,
                        ..d
                    },
                },
                q0: q.to_vec(),
                qd0: None,
                controller: None,
                gains: GainOverride::default(),
                current: None,
                actuator: None,
            }
        })
        .collect();
    let mut edges = paper_edges();
    edges.push(EdgeSpec::new("L4", "F5"));
    Scenario {
        name: "arms".into(),
        description: "Four leader arms sweep joint-space sinusoids around a square; five planar two-link arms with gravity, viscous friction and masses from 0.8× to 1.25× nominal follow in joint space.".into(),
        dim: 2,
        seed: 1,
        assumed: vec!["Not from the paper: a joint-space teaching scenario with the paper's ring topology plus L4→F5".into()],
        // The arm's smallest inertia eigenvalue (~0.07 kg·m²) makes the loop stiff: k_s = 20 needs dt ≤ 0.2 ms with RK4.
        integration: Integration { t_end_secs: 30.0, dt_secs: 0.0002, ..Integration::default() },
        controller: LawSpec::Paper(PaperSpec { nu0: Nu0Policy::Zero, gains: GainSpec { k_s: MatrixSpec::Scalar(20.0), chi: MatrixSpec::Scalar(2.0), alpha1: 2.0, alpha2: 2.0 } }),
        disturbance: DisturbanceSpec::PaperSmooth { frame: DisturbanceFrame::Configuration },
        current: None,
        metrics: MetricsSpec::default(),
        leaders,
        followers,
        variants: Vec::new(),
        network: Default::default(),
        edges,
    }
}

/// A small planar teaching example.
pub fn demo_2d() -> Scenario {
    use std::f64::consts::PI;
    let leaders = (0..3)
        .map(|l| {
            let phase = 2.0 * PI * l as f64 / 3.0;
            LeaderSpec {
                name: format!("L{}", l + 1),
                motion: MotionSpec::Sinusoids {
                    q0: vec![0.0, 0.0],
                    v: None,
                    terms: vec![
                        SineTerm {
                            coord: 0,
                            amplitude: 2.0,
                            omega_rad_s: 0.2,
                            phase_rad: phase + PI / 2.0,
                        },
                        SineTerm {
                            coord: 1,
                            amplitude: 2.0,
                            omega_rad_s: 0.2,
                            phase_rad: phase,
                        },
                    ],
                },
            }
        })
        .collect();
    let starts = [[3.0, 3.0], [-3.0, 2.5], [-2.5, -3.0], [3.5, -2.0]];
    let masses = [0.8, 1.0, 1.2, 1.5];
    let followers = starts
        .iter()
        .zip(masses)
        .enumerate()
        .map(|(i, (q, mass))| FollowerSpec {
            name: format!("F{}", i + 1),
            model: ModelSpec::DoubleIntegrator { mass },
            q0: q.to_vec(),
            qd0: None,
            controller: None,
            gains: GainOverride::default(),
            current: None,
            actuator: None,
        })
        .collect();
    let edges = vec![
        EdgeSpec::new("F1", "F2"),
        EdgeSpec::new("F2", "F3"),
        EdgeSpec::new("F3", "F4"),
        EdgeSpec::new("L1", "F1"),
        EdgeSpec::new("L2", "F3"),
        EdgeSpec::new("L3", "F4"),
    ];
    Scenario {
        name: "demo-2d".into(),
        description: "Three leaders on a triangle rotating once every 31 s; four point masses (0.8–1.5 kg) on a path graph, with a smooth sinusoidal disturbance.".into(),
        dim: 2,
        seed: 1,
        assumed: vec!["Not from the paper: a planar teaching scenario".into()],
        integration: Integration { t_end_secs: 30.0, ..Integration::default() },
        controller: LawSpec::Paper(PaperSpec { nu0: Nu0Policy::Zero, gains: GainSpec { k_s: MatrixSpec::Scalar(5.0), chi: MatrixSpec::Scalar(0.5), alpha1: 1.0, alpha2: 1.0 } }),
        current: None,
        disturbance: DisturbanceSpec::Sinusoids {
            frame: DisturbanceFrame::Configuration,
            terms: vec![
                SineTerm { coord: 0, amplitude: 0.3, omega_rad_s: 1.0, phase_rad: 0.0 },
                SineTerm { coord: 1, amplitude: 0.2, omega_rad_s: 0.7, phase_rad: 0.5 },
            ],
        },
        metrics: MetricsSpec::default(),
        leaders,
        followers,
        variants: Vec::new(),
        network: Default::default(),
        edges,
    }
}

/// A generated network: `n` followers behind the paper's four helix leaders, on a sparse random
/// connected graph (a ring lattice with two neighbours each side plus `n / 10` random chords,
/// seeded), every 10th follower linked to a leader. Assumption 5 holds by construction.
/// The [`SwarmSpec`] generator for `{ followers: n, leaders: 4, graph: RingLattice { k: 2 } }`
/// with the original every-10th leader links and unit weights, under this function's original
/// name and description: bit-identical to it (the benchmark, tests and digests rely on that).
pub fn swarm(n: usize, model: SwarmModel, seed: u64) -> Scenario {
    let n = n.max(1);
    let spec = SwarmSpec {
        followers: n,
        leaders: 4,
        graph: SwarmGraph::RingLattice { k: 2 },
        model,
        seed,
    };
    let mut s = swarm::legacy(&spec);
    s.name = format!("swarm-{n}");
    s.description = format!(
        "{n} followers ({model:?}) behind the paper's four helix leaders on a sparse random connected graph (seed {seed})."
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `swarm` generator as it was before `SwarmSpec` (commit e8dbff4), kept verbatim as the
    /// reference for the bit-identity test below.
    fn swarm_before_spec(n: usize, model: SwarmModel, seed: u64) -> Scenario {
        use rand_core::{RngCore, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut unit = move || super::super::disturbance::uniform_pm1(rng.next_u64());
        let n = n.max(1);
        let m = match model {
            SwarmModel::DoubleIntegrator => 3,
            _ => 6,
        };
        let mut base = match model {
            SwarmModel::DoubleIntegrator => paper_double(),
            _ => paper(),
        };
        let name = |i: usize| format!("F{}", i + 1);
        base.followers = (0..n)
            .map(|i| {
                let scale = 1.0 + 0.2 * unit();
                let model = match model {
                    SwarmModel::DoubleIntegrator => {
                        ModelSpec::DoubleIntegrator { mass: 31.9 * scale }
                    }
                    _ => {
                        let d = AuvParams::default();
                        ModelSpec::Auv {
                            params: AuvParams {
                                mass: d.mass * scale,
                                ..d
                            },
                        }
                    }
                };
                FollowerSpec {
                    name: name(i),
                    model,
                    q0: pad(&[1.5 * unit(), 1.5 * unit(), 0.5 + 0.5 * unit()], m),
                    qd0: None,
                    controller: None,
                    gains: GainOverride::default(),
                    current: None,
                    actuator: None,
                }
            })
            .collect();
        let mut edges = Vec::new();
        if n > 1 {
            for i in 0..n {
                for hop in 1..=2usize.min((n - 1) / 2).max(1) {
                    let j = (i + hop) % n;
                    if j != i && (n > 2 * hop || i < j) {
                        edges.push(EdgeSpec::new(&name(i), &name(j)));
                    }
                }
            }
        }
        let mut seen: std::collections::HashSet<(usize, usize)> = edges
            .iter()
            .filter_map(|e| {
                Some((
                    e.from[1..].parse::<usize>().ok()? - 1,
                    e.to[1..].parse::<usize>().ok()? - 1,
                ))
            })
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        for _ in 0..n / 10 {
            let a = ((unit() + 1.0) * 0.5 * n as f64) as usize % n;
            let b = ((unit() + 1.0) * 0.5 * n as f64) as usize % n;
            if a != b && seen.insert((a.min(b), a.max(b))) {
                edges.push(EdgeSpec::new(&name(a), &name(b)));
            }
        }
        for (k, i) in (0..n).step_by(10).enumerate() {
            edges.push(EdgeSpec::new(&format!("L{}", k % 4 + 1), &name(i)));
        }
        base.edges = edges;
        base.name = format!("swarm-{n}");
        base.description = format!(
            "{n} followers ({model:?}) behind the paper's four helix leaders on a sparse random connected graph (seed {seed})."
        );
        base.assumed = vec!["Generated network, not from the paper".into()];
        base
    }

    #[test]
    fn swarm_via_the_spec_is_identical_to_the_original_generator() {
        // The bench, the CG test and any golden digest call `swarm`: moving it onto SwarmSpec must
        // not change a single bit of the scenario, for tiny rings (n = 1, 2, 3, 5) and large ones.
        for model in [SwarmModel::DoubleIntegrator, SwarmModel::Auv] {
            for n in [0, 1, 2, 3, 4, 5, 9, 10, 11, 57, 1000, 4321] {
                for seed in [0, 7, 12345] {
                    let new = swarm(n, model, seed);
                    let old = swarm_before_spec(n, model, seed);
                    assert!(new == old, "n = {n}, {model:?}, seed {seed}");
                    assert_eq!(new.to_json(), old.to_json());
                }
            }
        }
    }
}
