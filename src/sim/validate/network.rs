//! Validation of the network: the edge list (directed or not) into arcs, each edge's channel
//! (delay, loss, sampling), its switching schedule, and what they do to Assumption 5.

use super::super::graph::{Arc, Topology};
use super::super::network::NetworkSpec;
use super::super::network::schedule::Schedule;
use super::super::scenario::{EdgeSpec, Scenario};
use super::{MAX_MAGNITUDE, MIN_POSITIVE, Report, positive_in_range};
use std::collections::{BTreeMap, HashMap};

/// Largest delay history accepted [bytes]: the ring of what every follower sent over the longest
/// delay (`delay / dt` frames of F·(2m + message) numbers).
pub const MAX_HISTORY_BYTES: usize = 256 << 20;

/// Check an edge list against node names; returns follower arcs and leader arcs, each tagged with
/// its edge's index. An undirected follower edge gives two arcs.
pub fn compile_edge_list(
    r: &mut Report,
    edges: &[EdgeSpec],
    names: &HashMap<String, (bool, usize)>,
) -> (Vec<Arc>, Vec<Arc>) {
    // Key: (is_leader_arc, sender, receiver); value: (weight, first edge index).
    let mut seen: BTreeMap<(bool, usize, usize), (f64, usize)> = BTreeMap::new();
    let (mut fa, mut la) = (Vec::new(), Vec::new());
    for (k, e) in edges.iter().enumerate() {
        let field = format!("edges[{k}]");
        let from = names.get(&e.from);
        let to = names.get(&e.to);
        for (end, name, node) in [("from", &e.from, from), ("to", &e.to, to)] {
            if node.is_none() {
                let mut known: Vec<&String> = names.keys().collect();
                known.sort();
                let known: Vec<&str> = known.iter().map(|s| s.as_str()).collect();
                r.error(
                    format!("{field}.{end}"),
                    format!("\"{name}\" is not a leader or follower"),
                    format!("use one of: {}", known.join(", ")),
                );
            }
        }
        let (Some(&a), Some(&b)) = (from, to) else {
            continue;
        };
        if !(e.weight.is_finite() && e.weight > 0.0) {
            r.error(
                format!("{field}.weight"),
                format!("is {}; edge weights must be positive and finite", e.weight),
                "use a positive weight such as 1",
            );
            continue;
        }
        if !positive_in_range(e.weight) {
            r.error(
                format!("{field}.weight"),
                format!(
                    "is {:e}; edge weights must be between {MIN_POSITIVE:e} and {MAX_MAGNITUDE:e}",
                    e.weight
                ),
                "use a positive weight such as 1",
            );
            continue;
        }
        let keys: Vec<(bool, usize, usize)> = match (a, b) {
            _ if e.from == e.to => {
                r.error(
                    &field,
                    format!("is a self loop on \"{}\"", e.from),
                    "connect two different nodes",
                );
                continue;
            }
            ((true, _), (true, _)) => {
                r.error(
                    &field,
                    format!(
                        "connects two leaders (\"{}\", \"{}\"); leaders only transmit to followers",
                        e.from, e.to
                    ),
                    "connect a leader to a follower, or two followers",
                );
                continue;
            }
            ((false, _), (true, _)) if e.directed => {
                r.error(
                    format!("{field}.directed"),
                    format!(
                        "makes follower \"{}\" transmit to leader \"{}\", but leaders do not listen",
                        e.from, e.to
                    ),
                    format!(
                        "turn it round (from = \"{}\", to = \"{}\") or drop `directed`",
                        e.to, e.from
                    ),
                );
                continue;
            }
            ((true, l), (false, i)) | ((false, i), (true, l)) => vec![(true, l, i)],
            ((false, i), (false, j)) if e.directed => vec![(false, i, j)],
            ((false, i), (false, j)) => vec![(false, j, i), (false, i, j)],
        };
        let mut fresh = Vec::new();
        for key in keys {
            match seen.get(&key) {
                Some(&(w, first)) if w != e.weight => r.error(
                    &field,
                    format!(
                        "repeats edges[{first}] ({} – {}) with a different weight ({} vs {w})",
                        e.from, e.to, e.weight
                    ),
                    "give each edge once (for different weights each way, use two directed edges)",
                ),
                Some(&(_, first)) => r.warn(
                    &field,
                    format!("repeats edges[{first}] ({} – {})", e.from, e.to),
                    "remove the duplicate",
                ),
                None => fresh.push(key),
            }
        }
        for key in fresh {
            seen.insert(key, (e.weight, k));
            let arc = Arc {
                sender: key.1,
                receiver: key.2,
                weight: e.weight,
                edge: k,
            };
            if key.0 { la.push(arc) } else { fa.push(arc) }
        }
    }
    (fa, la)
}

/// Each edge's channel resolved against `[network]`, with every setting checked; `None` entries
/// never occur (a bad setting is reported and replaced by the instant channel).
pub fn check_channels(r: &mut Report, s: &Scenario) -> Vec<NetworkSpec> {
    check_channel(r, "network", &s.network, s.integration.dt_secs);
    s.edges
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let spec = s.network.for_edge(e);
            let own = NetworkSpec {
                delay_secs: e.delay_secs.unwrap_or(0.0),
                loss_probability: e.loss_probability.unwrap_or(0.0),
                sample_rate_hz: e.sample_rate_hz,
            };
            let before = r.errors.len();
            check_channel(r, &format!("edges[{k}]"), &own, s.integration.dt_secs);
            check_down(r, &format!("edges[{k}].down"), &e.down);
            if r.errors.len() == before {
                spec
            } else {
                NetworkSpec::default()
            }
        })
        .collect()
}

fn check_channel(r: &mut Report, field: &str, c: &NetworkSpec, dt: f64) {
    if !(c.delay_secs.is_finite() && c.delay_secs >= 0.0) {
        r.error(
            format!("{field}.delay_secs"),
            format!("is {}; a delay must be finite and ≥ 0", c.delay_secs),
            "use a delay in seconds such as 0.05 (0: instant)",
        );
    } else if c.delay_secs > 0.0 && c.delay_secs < MIN_POSITIVE {
        r.error(
            format!("{field}.delay_secs"),
            format!(
                "is {:e}; below {MIN_POSITIVE:e} s it is numerically zero",
                c.delay_secs
            ),
            "use 0 for an instant channel or a delay of at least a microsecond",
        );
    }
    if !(c.loss_probability.is_finite() && (0.0..=1.0).contains(&c.loss_probability)) {
        r.error(
            format!("{field}.loss_probability"),
            format!("is {}; a probability must be in [0, 1]", c.loss_probability),
            "use a probability such as 0.1 (0: lossless)",
        );
    }
    if let Some(rate) = c.sample_rate_hz {
        if !(rate.is_finite() && rate > 0.0 && positive_in_range(rate)) {
            r.error(
                format!("{field}.sample_rate_hz"),
                format!("is {rate}; a sampling rate must be positive and finite"),
                "use a rate in Hz such as 50, or leave it out for continuous transmission",
            );
        } else if dt > 0.0 && rate > 1.0 / dt {
            r.warn(
                format!("{field}.sample_rate_hz"),
                format!(
                    "is {rate} Hz, faster than the step rate ({:.0} Hz): every step transmits",
                    1.0 / dt
                ),
                "use a rate below 1/dt_secs, or leave it out",
            );
        }
    }
}

fn check_down(r: &mut Report, field: &str, down: &[[f64; 2]]) {
    let mut prev_end = f64::NEG_INFINITY;
    for (k, &[a, b]) in down.iter().enumerate() {
        let f = format!("{field}[{k}]");
        if !(a.is_finite() && b.is_finite()) || a < 0.0 {
            r.error(
                f,
                format!("is [{a}, {b}]; interval ends must be finite, with t0 ≥ 0"),
                "write [t0, t1] in seconds, e.g. [10, 20]",
            );
        } else if a >= b {
            r.error(
                f,
                format!("is [{a}, {b}]: it ends before it starts (or is empty)"),
                format!("write it as [{}, {}]", a.min(b), a.max(b)),
            );
        } else if a < prev_end {
            r.error(
                f,
                format!("[{a}, {b}] starts before the previous interval ends ({prev_end})"),
                "list intervals in time order without overlaps (merge overlapping ones)",
            );
        } else {
            prev_end = b;
        }
    }
}

/// Each edge's down intervals.
pub fn schedule_of(s: &Scenario) -> Schedule {
    Schedule::new(s.edges.iter().map(|e| e.down.clone()).collect())
}

/// Warnings for the network as it behaves over time: a follower cut off from every leader during
/// a switching interval, or behind links that drop every message; and Theorem 1's scope for a
/// directed follower graph.
pub fn check_network_effects(
    r: &mut Report,
    s: &Scenario,
    topology: &Topology,
    channels: &[NetworkSpec],
    schedule: &Schedule,
) {
    let name = |i: usize| s.followers.get(i).map_or("?", |f| f.name.as_str());
    let names = |v: &[usize]| v.iter().map(|&i| name(i)).collect::<Vec<_>>().join(", ");
    if !schedule.is_empty() {
        for [a, b] in schedule.pieces() {
            let down = schedule.down_at(a);
            if !down.iter().any(|&d| d) {
                continue;
            }
            let cut = topology.with_edges_down(|e| down.get(e).copied().unwrap_or(false));
            let lost = cut.unreachable_followers();
            if !lost.is_empty() {
                let until = if b.is_finite() {
                    format!("{b} s")
                } else {
                    "the end".into()
                };
                r.warn(
                    "edges",
                    format!(
                        "from t = {a} s to {until} the switched-off edges leave {} with no path from a leader (Assumption 5 fails in that interval)",
                        names(&lost)
                    ),
                    "keep another path up during that interval, or shorten the edge's down time",
                );
            }
        }
    }
    let dead = |e: usize| channels.get(e).is_some_and(|c| c.loss_probability >= 1.0);
    if (0..s.edges.len()).any(dead) {
        let lost = topology.with_edges_down(dead).unreachable_followers();
        if !lost.is_empty() {
            r.warn(
                "edges",
                format!(
                    "links with loss_probability = 1 never deliver, so {} hear no leader (Assumption 5 fails in effect)",
                    names(&lost)
                ),
                "lower the loss probability below 1 on one of the paths from a leader",
            );
        }
    }
    if topology.is_directed() {
        r.warn(
            "edges",
            "the follower graph has one-way edges: Theorem 1 is proved for undirected follower graphs only, so containment is not guaranteed here (Lemma 1's q_d still lies in the hull because every follower is reachable from a leader)",
            "make the follower edges undirected for the paper's guarantee, or keep them and watch the run",
        );
    }
}

/// The delay history's size for these channels, and an error if it is too large.
pub fn check_history_size(r: &mut Report, s: &Scenario, channels: &[NetworkSpec], stride: usize) {
    let dt = s.integration.dt_secs;
    if !(dt.is_finite() && dt > 0.0) {
        return;
    }
    let Some((k, d)) = channels
        .iter()
        .enumerate()
        .map(|(k, c)| (k, c.delay_secs))
        .max_by(|a, b| a.1.total_cmp(&b.1))
    else {
        return;
    };
    let frames = (d / dt).ceil() + 2.0;
    let bytes = frames * (s.followers.len() * (2 * s.dim + stride) * 8) as f64;
    if bytes > MAX_HISTORY_BYTES as f64 {
        let field = if s.edges.get(k).is_some_and(|e| e.delay_secs.is_some()) {
            format!("edges[{k}].delay_secs")
        } else {
            "network.delay_secs".into()
        };
        r.error(
            field,
            format!(
                "is {d} s: holding {frames:.0} steps of what {} followers send needs {:.0} MB (at most {} MB)",
                s.followers.len(),
                bytes / 1e6,
                MAX_HISTORY_BYTES >> 20
            ),
            "use a shorter delay or a larger dt_secs",
        );
    }
}
