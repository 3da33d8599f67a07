//! The Effort tab's data for followers with an actuator: what the law commanded (‖τ_cmd‖) and what
//! the actuator delivered to the plant (‖τ‖ after saturation, rate limit and lag), per follower, over
//! the plotted window; and each follower's share of samples saturated. Followers without an actuator
//! have one series, the commanded effort, which is also what their plant gets.

use super::{Curve, window};
use crate::app::theme;
use crate::sim::Run;
use crate::sim::metrics::Sample;
use egui_plot::PlotPoints;

/// Which effort a series shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EffortKind {
    /// The law's output τ_cmd.
    Commanded,
    /// What the actuator delivers (only for followers with an actuator).
    Applied,
}

/// One follower's effort over time: `[t, ‖force‖]` [s, N] and `[t, ‖moment‖]` [s, N·m] points.
#[derive(Clone, Debug, PartialEq)]
pub struct EffortSeries {
    /// Follower index.
    pub follower: usize,
    /// Commanded or applied.
    pub kind: EffortKind,
    /// ‖τ_1..3‖ over time.
    pub force: Vec<[f64; 2]>,
    /// ‖τ_4..6‖ over time (0 when m ≤ 3).
    pub moment: Vec<[f64; 2]>,
}

/// Whether follower `i` has an actuator between its law and its plant.
fn has_actuator(run: &Run, i: usize) -> bool {
    run.sim().actuators().get(i).is_some_and(Option::is_some)
}

/// Commanded series for every follower in `followers`, and applied series for those with an actuator,
/// over the samples in `[t_lo, t_hi]` thinned to at most `max` points (commanded before applied, so
/// the applied line is drawn on top).
pub fn effort_series(
    run: &Run,
    followers: &[usize],
    t_lo: f64,
    t_hi: f64,
    max: usize,
) -> Vec<EffortSeries> {
    let win = window(run.recorder().samples(), t_lo, t_hi, max);
    let points = |f: &dyn Fn(&Sample) -> Option<f64>| -> Vec<[f64; 2]> {
        win.iter()
            .filter_map(|s| f(s).map(|v| [s.t_secs, v]))
            .filter(|p| p[1].is_finite())
            .collect()
    };
    let mut out = Vec::new();
    for &i in followers {
        out.push(EffortSeries {
            follower: i,
            kind: EffortKind::Commanded,
            force: points(&|s| s.force_norm.get(i).copied()),
            moment: points(&|s| s.moment_norm.get(i).copied()),
        });
    }
    for &i in followers.iter().filter(|&&i| has_actuator(run, i)) {
        out.push(EffortSeries {
            follower: i,
            kind: EffortKind::Applied,
            force: points(&|s| s.actuation.get(i).map(|a| a.applied_force_norm)),
            moment: points(&|s| s.actuation.get(i).map(|a| a.applied_moment_norm)),
        });
    }
    out
}

/// Whether any of `followers` has an actuator (the tab then shows commanded and applied effort).
pub fn any_actuator(run: &Run, followers: &[usize]) -> bool {
    followers.iter().any(|&i| has_actuator(run, i))
}

/// Force and moment curves for the plot boxes: applied effort in the follower's colour, commanded
/// effort of a follower with an actuator faded (it is not what the plant gets).
pub fn curves(series: Vec<EffortSeries>, run: &Run) -> (Vec<Curve>, Vec<Curve>) {
    let (mut force, mut moment) = (Vec::new(), Vec::new());
    for s in series {
        let base = theme::follower(s.follower);
        let colour = if s.kind == EffortKind::Commanded && has_actuator(run, s.follower) {
            base.gamma_multiply(0.35)
        } else {
            base
        };
        force.push((colour, PlotPoints::from(s.force)));
        moment.push((colour, PlotPoints::from(s.moment)));
    }
    (force, moment)
}

/// "time saturated: F1 3.2 %, F2 1.5 %" for the plotted followers with a saturation limit, or `None`.
pub fn saturation_line(run: &Run, followers: &[usize]) -> Option<String> {
    let names = &run.sim().scenario().followers;
    let parts: Vec<String> = followers
        .iter()
        .filter(|&&i| has_actuator(run, i))
        .filter_map(|&i| {
            let f = run.actuation().saturated_fraction(i)?;
            Some(format!(
                "{} {:.1} %",
                names.get(i).map_or("?", |f| f.name.as_str()),
                100.0 * f
            ))
        })
        .collect();
    (!parts.is_empty()).then(|| format!("time saturated (share of samples): {}", parts.join(", ")))
}
