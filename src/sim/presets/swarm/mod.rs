//! Generated swarms: N followers of one model behind L moving leaders, on a sparse graph that
//! satisfies Assumption 5 by construction. A [`SwarmSpec`] (serde, so the app can persist the
//! form) is turned into a plain [`Scenario`] by [`SwarmSpec::build`]; the scenario is then
//! validated and run like any other.
//!
//! Data flow: the seeded generator draws every follower's mass scale and start position (in
//! that order, follower by follower), then the graph is built — a ring lattice with seeded
//! chords, or a random geometric graph found with a uniform grid of buckets (O(N) for a fixed
//! `radius`), made connected by Borůvka rounds that add, for each component, the shortest link
//! to another component — and finally every 3rd follower is linked to a leader and,
//! where the graph is dense, the weights are scaled so the loops stay stable at the preset dt.

use serde::{Deserialize, Serialize};

mod graph;

use super::{arms, pad, paper, paper_double};
use crate::sim::leaders::SineTerm;
use crate::sim::models::{AuvParams, TwoLinkParams};
use crate::sim::scenario::{
    EdgeSpec, FollowerSpec, GainOverride, LeaderSpec, ModelSpec, MotionSpec, Scenario,
};
use graph::{connect_components, geometric_pairs, ring_lattice};

/// Largest number of followers a spec may ask for.
pub const MAX_FOLLOWERS: usize = 1_000_000;
/// Largest number of leaders a spec may ask for.
pub const MAX_LEADERS: usize = 64;
/// Largest ring-lattice half-degree k.
pub const MAX_RING_K: usize = 50;
/// Range of the geometric radius [mean follower spacings].
pub const RADIUS_RANGE: std::ops::RangeInclusive<f64> = 1.0..=5.0;
/// Every 3rd follower (by index) of a [`SwarmSpec`] swarm hears a leader: with the original
/// every-10th the smallest eigenvalue of L_B of a 50-follower geometric graph is ~0.007-0.07
/// and the paper's gains then leave the followers drifting out of the hull; with every 3rd it
/// is ~0.15-0.3 and they are contained within ~35 s.
const SPEC_LEADER_LINK_EVERY: usize = 3;
/// The original `presets::swarm`'s leader links: every 10th follower.
const LEGACY_LEADER_LINK_EVERY: usize = 10;
/// Largest weighted degree d_i + b_i of a 3-D swarm follower: above it every weight is scaled
/// down (a 50-AUV geometric swarm with degree 15 hits the pitch singularity within 15 ms at
/// dt = 1 ms; scaled to 10 it converges). A ring lattice with k = 2 stays below it.
const MAX_DEGREE_3D: f64 = 10.0;

/// Plant used by every follower of a generated swarm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwarmModel {
    /// 3-D point masses (dim 3), masses spread ±20 % around 31.9 kg.
    DoubleIntegrator,
    /// Planar two-link arms with gravity in joint space (dim 2), masses and inertias ±20 %, with
    /// the `arms` preset's gains and dt. Known limit: with those gains a 50-arm swarm's ‖E1‖
    /// falls for ~10-20 s and then grows again (the network's small λ_min(L_B) against the arm's
    /// large inertia leaves (k_s+1)·λ_min(M⁻¹L_B)·(α1+α2) > α1·α2 barely met); random geometric
    /// arm swarms are not contained.
    TwoLinkArm,
    /// REMUS 100 AUVs (dim 6), masses spread ±20 %.
    Auv,
}

impl SwarmModel {
    /// All models, in menu order.
    pub const ALL: [SwarmModel; 3] = [Self::DoubleIntegrator, Self::TwoLinkArm, Self::Auv];

    /// Configuration dimension m of the model.
    pub fn dim(self) -> usize {
        match self {
            Self::DoubleIntegrator => 3,
            Self::TwoLinkArm => 2,
            Self::Auv => 6,
        }
    }

    /// Short name for scenario names and command lines ("double", "arm", "auv").
    pub fn slug(self) -> &'static str {
        match self {
            Self::DoubleIntegrator => "double",
            Self::TwoLinkArm => "arm",
            Self::Auv => "auv",
        }
    }

    /// Parse a [`Self::slug`] (also accepts "double_integrator", "di", "two_link_arm", "arms").
    pub fn from_slug(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "double" | "di" | "double_integrator" | "double-integrator" => {
                Some(Self::DoubleIntegrator)
            }
            "arm" | "arms" | "two_link_arm" | "two-link-arm" => Some(Self::TwoLinkArm),
            "auv" | "auvs" => Some(Self::Auv),
            _ => None,
        }
    }

    /// Label for menus.
    pub fn label(self) -> &'static str {
        match self {
            Self::DoubleIntegrator => "3-D double integrators",
            Self::TwoLinkArm => "two-link arms (joint space)",
            Self::Auv => "REMUS 100 AUVs (6 DOF)",
        }
    }

    /// Number of position coordinates the graph geometry uses (3, or 2 for the arm's joints).
    fn geometry_dims(self) -> usize {
        self.dim().min(3)
    }

    /// The box followers start in: centre and half-widths per geometry coordinate.
    fn region(self) -> ([f64; 3], [f64; 3]) {
        match self {
            // [-1.5, 1.5]² × [0, 1] m around the leaders' rectangle (as the original `swarm`).
            Self::DoubleIntegrator | Self::Auv => ([0.0, 0.0, 0.5], [1.5, 1.5, 0.5]),
            // Joint space [rad] around the leaders' square (as the `arms` preset's starts).
            Self::TwoLinkArm => ([0.6, 0.7, 0.0], [0.9, 0.9, 0.0]),
        }
    }
}

/// The follower graph of a generated swarm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SwarmGraph {
    /// Followers on a ring, each linked to its `k` nearest ring neighbours on each side, plus
    /// N/10 seeded random chords (small-world). Ignores the followers' positions.
    RingLattice {
        /// Neighbours on each side (1..=50) (default: 2).
        k: usize,
    },
    /// Followers linked when closer than `radius` (in the geometry coordinates: x, y, z, or the
    /// arm's two joint angles), then made connected by the shortest links between components.
    RandomGeometric {
        /// Connection radius in mean follower spacings (V/N)^(1/d) of the start region, so the
        /// mean degree stays the same for any N (1.5: about 14 neighbours in 3-D, 7 in 2-D)
        /// (range 1..=5) (default: 1.5). Below ~1.2 the graph is near its percolation threshold,
        /// L_B is ill-conditioned and the paper's gains may let followers drift out of the hull.
        radius: f64,
    },
}

impl SwarmGraph {
    /// Label for menus.
    pub fn label(&self) -> &'static str {
        match self {
            Self::RingLattice { .. } => "ring lattice + chords",
            Self::RandomGeometric { .. } => "random geometric",
        }
    }
}

/// A generated swarm: what the app's "Swarm…" form edits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwarmSpec {
    /// Number of followers N (1..=1,000,000) (default: 1,000).
    pub followers: usize,
    /// Number of leaders L (1..=64) (default: 4). Four leaders are the paper's.
    pub leaders: usize,
    /// The follower graph (default: ring lattice, k = 2).
    pub graph: SwarmGraph,
    /// The followers' plant (default: double integrators).
    pub model: SwarmModel,
    /// Seed of the generator: masses, start positions, chords (default: 1). The disturbance keeps
    /// the base preset's seed, as the original `swarm` did.
    pub seed: u64,
}

impl Default for SwarmSpec {
    fn default() -> Self {
        Self {
            followers: 1000,
            leaders: 4,
            graph: SwarmGraph::RingLattice { k: 2 },
            model: SwarmModel::DoubleIntegrator,
            seed: 1,
        }
    }
}

/// Why a [`SwarmSpec`] cannot be built; the message names the field and the allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct SwarmError {
    /// The field at fault ("followers", "leaders", "graph.k", "graph.radius").
    pub field: &'static str,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl SwarmSpec {
    /// Check the spec's ranges.
    pub fn check(&self) -> Result<(), SwarmError> {
        let err = |field, message: String| Err(SwarmError { field, message });
        if !(1..=MAX_FOLLOWERS).contains(&self.followers) {
            return err(
                "followers",
                format!("is {}; use 1 to {MAX_FOLLOWERS}", self.followers),
            );
        }
        if !(1..=MAX_LEADERS).contains(&self.leaders) {
            return err(
                "leaders",
                format!("is {}; use 1 to {MAX_LEADERS}", self.leaders),
            );
        }
        match self.graph {
            SwarmGraph::RingLattice { k } if !(1..=MAX_RING_K).contains(&k) => err(
                "graph.k",
                format!("is {k}; use 1 to {MAX_RING_K} neighbours on each side"),
            ),
            SwarmGraph::RandomGeometric { radius }
                if !(radius.is_finite() && RADIUS_RANGE.contains(&radius)) =>
            {
                err(
                    "graph.radius",
                    format!(
                        "is {radius}; use {} to {} mean follower spacings",
                        RADIUS_RANGE.start(),
                        RADIUS_RANGE.end()
                    ),
                )
            }
            _ => Ok(()),
        }
    }

    /// A short scenario name, e.g. "swarm-1000-auv-geo".
    pub fn name(&self) -> String {
        let g = match self.graph {
            SwarmGraph::RingLattice { .. } => "ring",
            SwarmGraph::RandomGeometric { .. } => "geo",
        };
        format!(
            "swarm-{}-{}-{g}-L{}",
            self.followers,
            self.model.slug(),
            self.leaders
        )
    }

    /// Parse the short form `swarm:N[:model[:graph[:L[:seed]]]]`, e.g. `swarm:1000:auv`,
    /// `swarm:5000:double:geo1.2:6:3`: model `double|arm|auv` (default double), graph `ring`,
    /// `ringK`, `geo` or `geoR` (default ring, k = 2; geo radius 1.5), L leaders (default 4),
    /// seed (default 1). The result is range-checked like [`Self::build`].
    pub fn parse_short(text: &str) -> Result<Self, SwarmError> {
        let bad = |field, message: String| SwarmError { field, message };
        let rest = text.trim().strip_prefix("swarm:").ok_or_else(|| {
            bad(
                "name",
                format!("\"{text}\" does not start with \"swarm:\"; write swarm:N[:model[:graph[:L[:seed]]]]"),
            )
        })?;
        let mut parts = rest.split(':');
        let mut spec = Self::default();
        let n = parts.next().unwrap_or("");
        spec.followers = n.parse().map_err(|_| {
            bad(
                "followers",
                format!("\"{n}\" is not a whole number; write e.g. swarm:1000"),
            )
        })?;
        if let Some(m) = parts.next() {
            spec.model = SwarmModel::from_slug(m).ok_or_else(|| {
                bad(
                    "model",
                    format!("\"{m}\" is not a model; use double, arm or auv"),
                )
            })?;
        }
        if let Some(g) = parts.next() {
            let num = |s: &str| -> Option<String> { (!s.is_empty()).then(|| s.to_owned()) };
            spec.graph = if let Some(k) = g.strip_prefix("ring") {
                SwarmGraph::RingLattice {
                    k: match num(k) {
                        None => 2,
                        Some(k) => k.parse().map_err(|_| {
                            bad(
                                "graph.k",
                                format!("\"{k}\" is not a whole number (ring2, ring3, …)"),
                            )
                        })?,
                    },
                }
            } else if let Some(r) = g.strip_prefix("geo") {
                SwarmGraph::RandomGeometric {
                    radius: match num(r) {
                        None => 1.5,
                        Some(r) => r.parse().map_err(|_| {
                            bad(
                                "graph.radius",
                                format!("\"{r}\" is not a number (geo1.5, geo2, …)"),
                            )
                        })?,
                    },
                }
            } else {
                return Err(bad(
                    "graph",
                    format!("\"{g}\" is not a graph; use ring, ringK, geo or geoR"),
                ));
            };
        }
        if let Some(l) = parts.next() {
            spec.leaders = l
                .parse()
                .map_err(|_| bad("leaders", format!("\"{l}\" is not a whole number")))?;
        }
        if let Some(s) = parts.next() {
            spec.seed = s
                .parse()
                .map_err(|_| bad("seed", format!("\"{s}\" is not a whole number")))?;
        }
        if let Some(extra) = parts.next() {
            return Err(bad(
                "name",
                format!("unexpected \"{extra}\"; write swarm:N[:model[:graph[:L[:seed]]]]"),
            ));
        }
        spec.check()?;
        Ok(spec)
    }

    /// The geometric graph's connection radius in the geometry coordinates [m or rad], if any.
    pub fn geometric_radius(&self) -> Option<f64> {
        let SwarmGraph::RandomGeometric { radius } = self.graph else {
            return None;
        };
        let gd = self.model.geometry_dims();
        let (_, half) = self.model.region();
        let volume: f64 = half.iter().take(gd).map(|h| 2.0 * h).product();
        Some(radius * (volume / self.followers.max(1) as f64).powf(1.0 / gd as f64))
    }

    /// Build the scenario (not yet validated; [`crate::sim::validate`] does that as usual).
    pub fn build(&self) -> Result<Scenario, SwarmError> {
        self.check()?;
        Ok(generate(self, SPEC_LEADER_LINK_EVERY, true))
    }
}

/// The generator behind [`SwarmSpec::build`] (ranges already checked; k and radius must be in
/// range): every `leader_every`-th follower hears a leader; `limit_degree` scales the weights
/// down where the followers' loops would get too stiff for the preset's dt.
fn generate(spec: &SwarmSpec, leader_every: usize, limit_degree: bool) -> Scenario {
    use rand_core::{RngCore, SeedableRng};
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(spec.seed);
    let mut unit = move || crate::sim::disturbance::uniform_pm1(rng.next_u64());
    let n = spec.followers.max(1);
    let model = spec.model;
    let m = model.dim();
    let mut base = match model {
        SwarmModel::DoubleIntegrator => paper_double(),
        SwarmModel::TwoLinkArm => arms(),
        SwarmModel::Auv => paper(),
    };
    base.leaders = leaders(model, spec.leaders);
    let name = |i: usize| format!("F{}", i + 1);
    let (centre, half) = model.region();
    let gd = model.geometry_dims();
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(n);
    base.followers = (0..n)
        .map(|i| {
            let scale = 1.0 + 0.2 * unit();
            let model_spec = match model {
                SwarmModel::DoubleIntegrator => ModelSpec::DoubleIntegrator { mass: 31.9 * scale },
                SwarmModel::Auv => {
                    let d = AuvParams::default();
                    ModelSpec::Auv {
                        params: AuvParams {
                            mass: d.mass * scale,
                            ..d
                        },
                    }
                }
                SwarmModel::TwoLinkArm => {
                    let d = TwoLinkParams::default();
                    ModelSpec::TwoLinkArm {
                        params: TwoLinkParams {
                            m1: d.m1 * scale,
                            m2: d.m2 * scale,
                            i1: d.i1 * scale,
                            i2: d.i2 * scale,
                            ..d
                        },
                    }
                }
            };
            // Drawn in coordinate order (x, y, then z) as the original `swarm` did.
            let mut p = [0.0; 3];
            for (k, v) in p.iter_mut().enumerate().take(gd) {
                *v = centre[k] + half[k] * unit();
            }
            positions.push(p);
            FollowerSpec {
                name: name(i),
                model: model_spec,
                q0: pad(&p[..gd], m),
                qd0: None,
                controller: None,
                gains: GainOverride::default(),
                current: None,
                actuator: None,
            }
        })
        .collect();

    let pairs = match spec.graph {
        SwarmGraph::RingLattice { k } => ring_lattice(n, k, &mut unit),
        SwarmGraph::RandomGeometric { .. } => {
            let radius = spec.geometric_radius().unwrap_or(1.0);
            let mut pairs = geometric_pairs(&positions, gd, radius);
            connect_components(&positions, gd, radius, &mut pairs);
            pairs
        }
    };
    let mut edges: Vec<EdgeSpec> = pairs
        .iter()
        .map(|&(a, b)| EdgeSpec::new(&name(a), &name(b)))
        .collect();
    let nl = base.leaders.len().max(1);
    match spec.graph {
        SwarmGraph::RingLattice { .. } => {
            for (k, i) in (0..n).step_by(leader_every.max(1)).enumerate() {
                edges.push(EdgeSpec::new(&format!("L{}", k % nl + 1), &name(i)));
            }
        }
        SwarmGraph::RandomGeometric { .. } => {
            // Spatially meaningful: a follower hears the leader nearest to it at t = 0.
            let lp: Vec<[f64; 3]> = base.leaders.iter().map(|l| leader_start(l, gd)).collect();
            for i in (0..n).step_by(leader_every.max(1)) {
                let p = positions.get(i).copied().unwrap_or_default();
                let nearest = lp
                    .iter()
                    .enumerate()
                    .map(|(l, q)| (dist2(&p, q, gd), l))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .map_or(0, |(_, l)| l);
                edges.push(EdgeSpec::new(&format!("L{}", nearest + 1), &name(i)));
            }
        }
    }
    if limit_degree {
        let max_degree = match model {
            SwarmModel::TwoLinkArm => ARM_PRESET_DEGREE,
            SwarmModel::DoubleIntegrator | SwarmModel::Auv => MAX_DEGREE_3D,
        };
        limit_weighted_degree(&mut edges, n, max_degree);
    }
    base.edges = edges;
    base.name = spec.name();
    let graph = match spec.graph {
        SwarmGraph::RingLattice { k } => format!("a ring lattice (±{k}) with N/10 seeded chords"),
        SwarmGraph::RandomGeometric { radius } => {
            format!("a random geometric graph (radius {radius} mean spacings), made connected")
        }
    };
    base.description = format!(
        "{n} generated followers ({}) behind {} moving leaders on {graph}; every {leader_every}th follower hears a leader (seed {}).",
        model.label(),
        spec.leaders,
        spec.seed
    );
    base.assumed = vec!["Generated network, not from the paper".into()];
    base
}

/// Largest weighted degree d_i + b_i of an arm swarm follower: what the `arms` preset's
/// stiffest follower has (ring plus a leader).
const ARM_PRESET_DEGREE: f64 = 3.0;

/// The controller's linear gain on a follower grows with its weighted degree, so a dense graph
/// makes the loop stiff: the arm (smallest inertia eigenvalue ~0.07 kg·m²) is stable at the
/// `arms` preset's dt = 0.2 ms up to degree ~3, the AUV at dt = 1 ms up to ~10. Scale every
/// weight by `max_degree / (largest degree)` when that is exceeded. A uniform scale leaves
/// Lemma 1's W = −L_B⁻¹ L_L, and so the equilibria, unchanged.
fn limit_weighted_degree(edges: &mut [EdgeSpec], n: usize, max_degree: f64) {
    let mut degree = vec![0.0f64; n];
    for e in edges.iter() {
        for end in [&e.from, &e.to] {
            if let Some(d) = end
                .strip_prefix('F')
                .and_then(|k| k.parse::<usize>().ok())
                .and_then(|k| degree.get_mut(k.wrapping_sub(1)))
            {
                *d += e.weight;
            }
        }
    }
    let max = degree.iter().copied().fold(0.0, f64::max);
    if max > max_degree {
        let w = max_degree / max;
        edges.iter_mut().for_each(|e| e.weight *= w);
    }
}

/// L leaders. For the 3-D models: the paper's inclined rectangle for L = 4, otherwise L points
/// on the circle through its corners, on the same inclined plane z = x + 0.5 (from L = 5 on,
/// alternately 0.2 m above and below it, so the hull has volume), all moving on the paper's
/// helix. For the arm: the corners of a joint-space circle through the `arms` preset's square,
/// all sweeping that preset's sinusoids.
fn leaders(model: SwarmModel, count: usize) -> Vec<LeaderSpec> {
    use std::f64::consts::{FRAC_PI_4, PI};
    let m = model.dim();
    let corner = |l: usize| {
        let a = 3.0 * FRAC_PI_4 + 2.0 * PI * l as f64 / count.max(1) as f64;
        (libm::cos(a), libm::sin(a))
    };
    (0..count)
        .map(|l| {
            let motion = match model {
                SwarmModel::DoubleIntegrator | SwarmModel::Auv => {
                    let p = if count == 4 {
                        super::PAPER_LEADERS.get(l).copied().unwrap_or_default()
                    } else {
                        let (c, s) = corner(l);
                        let r = std::f64::consts::FRAC_1_SQRT_2;
                        let lift = match (count >= 5, l % 2) {
                            (false, _) => 0.0,
                            (true, 0) => 0.2,
                            (true, _) => -0.2,
                        };
                        [r * c, r * s, r * c + 0.5 + lift]
                    };
                    MotionSpec::PaperHelix { q0: pad(&p, m) }
                }
                SwarmModel::TwoLinkArm => {
                    let (c, s) = corner(l);
                    let r = 0.4 * std::f64::consts::SQRT_2;
                    MotionSpec::Sinusoids {
                        q0: vec![0.6 + r * c, 0.7 + r * s],
                        v: None,
                        terms: super::arm_leader_sweep(),
                    }
                }
            };
            LeaderSpec {
                name: format!("L{}", l + 1),
                motion,
            }
        })
        .collect()
}

/// A leader's geometry coordinates at t = 0.
fn leader_start(l: &LeaderSpec, gd: usize) -> [f64; 3] {
    let mut p = [0.0; 3];
    let (q0, terms): (&[f64], &[SineTerm]) = match &l.motion {
        MotionSpec::Static { q } => (q, &[]),
        MotionSpec::ConstantVelocity { q0, .. } | MotionSpec::PaperHelix { q0 } => (q0, &[]),
        MotionSpec::Sinusoids { q0, terms, .. } => (q0, terms),
    };
    for (k, v) in p.iter_mut().enumerate().take(gd) {
        *v = q0.get(k).copied().unwrap_or(0.0);
    }
    for t in terms {
        if let Some(v) = p.get_mut(t.coord).filter(|_| t.coord < gd) {
            *v += t.amplitude * libm::sin(t.phase_rad);
        }
    }
    p
}

pub(super) fn dist2(a: &[f64; 3], b: &[f64; 3], gd: usize) -> f64 {
    (0..gd).map(|k| (a[k] - b[k]) * (a[k] - b[k])).sum()
}

/// The original `presets::swarm`: every 10th follower hears a leader, all weights 1, any n.
pub(super) fn legacy(spec: &SwarmSpec) -> Scenario {
    generate(spec, LEGACY_LEADER_LINK_EVERY, false)
}
