//! Turning a run (live, or a scrubbed sample) into the plain [`Scene3d`] the 3D view draws.
//! Work is bounded for large networks: trails are downsampled to a fixed number of points, and
//! above [`MAX_TRAILS`] followers only every k-th follower gets a trail and an equilibrium ring.
//! The optional force arrows (buoyancy, current) are built in [`arrows`], the Learn tour's
//! highlights in [`highlight`].

pub mod arrows;
pub mod highlight;

use super::scene::{BodyShape, FollowerDraw, Polyline, Scene3d};
use super::theme;
use crate::sim::hull::hull_mesh_3d;
use crate::sim::metrics::Sample;
use crate::sim::models::Model;
use crate::sim::{Run, Simulation};

/// Seconds of trail behind each agent.
pub const TRAIL_SECS: f64 = 8.0;
/// Drawing length of an AUV hull [m] (schematic: the real REMUS 100 is 1.6 m, longer than the
/// followers' spacing).
pub const AUV_DRAW_LENGTH: f32 = 0.35;
/// Above this many followers an arm drawing is skipped.
const MAX_ARMS: usize = 50;

/// The instant the view shows: the live state, or a recorded sample.
#[derive(Clone, Debug)]
pub struct Instant3d {
    /// Time [s].
    pub t_secs: f64,
    /// `[Q_F, Q̇_F, ν]`.
    pub x: Vec<f64>,
    /// Leaders' q (L·m).
    pub leader_q: Vec<f64>,
    /// Lemma 1 equilibria (F·m).
    pub equilibrium_q: Vec<f64>,
}

impl Instant3d {
    /// The run's current state (equilibria from the current topology).
    pub fn live(sim: &Simulation) -> Self {
        let t = sim.time_secs();
        let (leader_q, _) = sim.leader_states(t);
        let equilibrium_q = sim.equilibrium(&leader_q);
        Self {
            t_secs: t,
            x: sim.state().to_vec(),
            leader_q,
            equilibrium_q,
        }
    }

    /// What `run` shows at the scrubbed instant `scrub` (its recorded sample at or before it),
    /// or live.
    pub fn at(run: &Run, scrub: Option<f64>) -> Self {
        if let Some(t) = scrub {
            let samples = run.recorder().samples();
            let k = samples.partition_point(|s| s.t_secs <= t);
            if let Some(s) = samples.get(k.saturating_sub(1)) {
                return Self::from_sample(s);
            }
        }
        Self::live(run.sim())
    }

    /// A recorded sample.
    pub fn from_sample(s: &Sample) -> Self {
        Self {
            t_secs: s.t_secs,
            x: s.snapshot.x.clone(),
            leader_q: s.leader_q.clone(),
            equilibrium_q: s.equilibrium_q.clone(),
        }
    }
}

/// The first three coordinates of q as a point (padded with zeros for m < 3).
pub fn pos3(q: &[f64]) -> [f32; 3] {
    let g = |k: usize| q.get(k).copied().unwrap_or(0.0) as f32;
    [g(0), g(1), g(2)]
}

fn slot(v: &[f64], i: usize, m: usize) -> &[f64] {
    v.get(i * m..(i + 1) * m).unwrap_or(&[])
}

/// Trail points per agent for a network of `n` followers.
fn trail_points(n: usize) -> usize {
    match n {
        0..=50 => 120,
        51..=300 => 40,
        _ => 12,
    }
}

/// Followers with a trail and an equilibrium ring at most: above this, every k-th follower.
pub const MAX_TRAILS: usize = 500;

/// Every how many followers one gets a trail and a ring (1: all of them).
pub fn trail_stride(num_followers: usize) -> usize {
    num_followers.div_ceil(MAX_TRAILS).max(1)
}

/// Samples in `(t − TRAIL_SECS, t]`, thinned to at most `max` (always keeping the last).
fn trail_samples(samples: &[Sample], t: f64, max: usize) -> Vec<&Sample> {
    let start = samples.partition_point(|s| s.t_secs < t - TRAIL_SECS);
    let end = samples.partition_point(|s| s.t_secs <= t + 1e-12);
    let window = samples.get(start..end).unwrap_or(&[]);
    if window.is_empty() || max == 0 {
        return Vec::new();
    }
    let stride = window.len().div_ceil(max).max(1);
    let mut out: Vec<&Sample> = window.iter().step_by(stride).collect();
    if let (Some(last), Some(&kept)) = (window.last(), out.last())
        && !std::ptr::eq(last, kept)
    {
        out.push(last);
    }
    out
}

/// Build the scene for `at`, with trails from the run's recorded history.
pub fn build_scene(run: &Run, at: &Instant3d) -> Scene3d {
    let sim = run.sim();
    let (m, nf, nl) = (sim.dim(), sim.num_followers(), sim.num_leaders());
    let trail = trail_samples(run.recorder().samples(), at.t_secs, trail_points(nf));
    let stride = trail_stride(nf);
    let arms = sim
        .models()
        .iter()
        .any(|md| matches!(md, Model::TwoLinkArm(_)));

    let mut scene = Scene3d {
        planar: m < 3,
        ..Scene3d::default()
    };
    scene.axis_labels = if arms {
        ["q1 [rad]".into(), "q2 [rad]".into(), String::new()]
    } else {
        match m {
            1 => ["x [m]".into(), String::new(), String::new()],
            2 => ["x [m]".into(), "y [m]".into(), String::new()],
            _ => ["x [m]".into(), "y [m]".into(), "z [m]".into()],
        }
    };

    for l in 0..nl {
        let q = slot(&at.leader_q, l, m);
        scene.leaders.push(pos3(q));
        scene.leader_colors.push(theme::linear(theme::LEADER));
        let mut tr: Vec<[f32; 3]> = trail
            .iter()
            .map(|s| pos3(slot(&s.leader_q, l, m)))
            .collect();
        tr.push(pos3(q));
        scene.leader_trails.push(tr);
    }

    let hull_pts: Vec<[f64; 3]> = (0..nl)
        .map(|l| {
            let q = slot(&at.leader_q, l, m);
            [
                q.first().copied().unwrap_or(0.0),
                q.get(1).copied().unwrap_or(0.0),
                q.get(2).copied().unwrap_or(0.0),
            ]
        })
        .collect();
    let hull = hull_mesh_3d(&hull_pts);
    scene.hull_vertices = hull
        .vertices
        .iter()
        .map(|v| [v[0] as f32, v[1] as f32, v[2] as f32])
        .collect();
    scene.hull_triangles = hull.triangles;
    scene.hull_edges = hull.edges;

    for (i, model) in sim.models().iter().enumerate().take(nf) {
        let q = slot(&at.x, i, m);
        let (shape, rpy) = match model {
            Model::Auv(_) if m == 6 => (
                BodyShape::Vehicle {
                    length: AUV_DRAW_LENGTH,
                },
                [
                    q.get(3).copied().unwrap_or(0.0) as f32,
                    q.get(4).copied().unwrap_or(0.0) as f32,
                    q.get(5).copied().unwrap_or(0.0) as f32,
                ],
            ),
            _ => (BodyShape::Sphere, [0.0; 3]),
        };
        let marked = i % stride == 0;
        let tr: Vec<[f32; 3]> = if marked {
            trail
                .iter()
                .map(|s| pos3(s.follower_q(i, m)))
                .chain(std::iter::once(pos3(q)))
                .collect()
        } else {
            Vec::new()
        };
        scene.followers.push(FollowerDraw {
            position: pos3(q),
            rpy,
            shape,
            color: theme::linear(theme::follower(i)),
            trail: tr,
            equilibrium: pos3(slot(&at.equilibrium_q, i, m)),
            ring: marked,
        });
    }

    if arms && nf <= MAX_ARMS {
        scene.polylines = arm_polylines(sim, at);
    }
    scene
}

/// Schematic Cartesian drawings of the arms (solid: the arm now; thin: its pose at q_d), in a row
/// below the joint-space plot, scaled to fit beside it.
fn arm_polylines(sim: &Simulation, at: &Instant3d) -> Vec<Polyline> {
    let m = sim.dim();
    let mut out = Vec::new();
    let mut lo = f64::INFINITY;
    for v in at
        .leader_q
        .chunks(m.max(1))
        .chain(at.x.chunks(m.max(1)).take(sim.num_followers()))
    {
        if let Some(&y) = v.get(1) {
            lo = lo.min(y);
        }
    }
    if !lo.is_finite() {
        lo = 0.0;
    }
    let scale = 0.25;
    let base_y = lo - 1.2;
    for (i, model) in sim.models().iter().enumerate() {
        let Model::TwoLinkArm(arm) = model else {
            continue;
        };
        let base = [i as f64 * 0.9, base_y];
        let to3 = |p: [f64; 2]| {
            [
                (base[0] + scale * p[0]) as f32,
                (base[1] + scale * p[1]) as f32,
                0.0,
            ]
        };
        let colour = theme::follower(i);
        for (q, width, alpha) in [
            (slot(&at.equilibrium_q, i, m), 1.5, 0.45),
            (slot(&at.x, i, m), 3.0, 1.0),
        ] {
            if q.len() < 2 {
                continue;
            }
            let (elbow, tip) = arm.joint_positions(q);
            let mut c = theme::linear(colour);
            c[3] = alpha;
            out.push(Polyline {
                points: vec![to3([0.0, 0.0]), to3(elbow), to3(tip)],
                color: c,
                width_px: width,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn scene_has_every_agent_and_bounded_trails() {
        // Every leader and follower appears once; trails never exceed the point budget (+ the present).
        for name in ["paper", "demo-2d", "arms", "paper-double"] {
            let s = presets::get(name).expect("preset");
            let mut run = Run::new(&s, 8 << 20).expect("valid");
            for _ in 0..200 {
                run.step().expect("steps");
            }
            let scene = build_scene(&run, &Instant3d::live(run.sim()));
            assert_eq!(scene.leaders.len(), s.leaders.len(), "{name}");
            assert_eq!(scene.followers.len(), s.followers.len(), "{name}");
            assert!(
                scene
                    .followers
                    .iter()
                    .all(|f| f.trail.len() <= trail_points(s.followers.len()) + 2)
            );
            assert_eq!(scene.planar, s.dim < 3);
            assert!(
                scene
                    .followers
                    .iter()
                    .all(|f| f.ring && !f.trail.is_empty())
            );
            if name == "arms" {
                assert_eq!(scene.polylines.len(), 2 * s.followers.len());
            }
        }
    }

    #[test]
    fn large_swarms_draw_trails_and_rings_for_at_most_max_trails_followers() {
        // 5,000 followers: every follower is drawn, at most MAX_TRAILS have a trail or a ring,
        // and the trails are spread over the swarm (the last marked index is near the end).
        let spec = presets::SwarmSpec {
            followers: 5000,
            ..presets::SwarmSpec::default()
        };
        let s = spec.build().expect("in range");
        let mut run = Run::new(&s, 64 << 20).expect("valid");
        for _ in 0..50 {
            run.step().expect("steps");
        }
        let scene = build_scene(&run, &Instant3d::live(run.sim()));
        assert_eq!(scene.followers.len(), 5000);
        let marked: Vec<usize> = (0..5000)
            .filter(|&i| scene.followers[i].ring || !scene.followers[i].trail.is_empty())
            .collect();
        assert!(
            marked.len() <= MAX_TRAILS && marked.len() >= MAX_TRAILS / 2,
            "{}",
            marked.len()
        );
        assert!(
            marked
                .last()
                .is_some_and(|&i| i >= 5000 - 2 * trail_stride(5000))
        );
        let points: usize = scene.followers.iter().map(|f| f.trail.len()).sum();
        assert!(points <= MAX_TRAILS * (trail_points(5000) + 2));
    }
}
