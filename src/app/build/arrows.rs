//! Force arrows for the 3D view (the "Forces" toggle): each AUV's net buoyancy B − W, vertical in the
//! earth frame and drawn at its centre of buoyancy, and the ocean current it feels, drawn from its
//! position. Arrows are plain polylines (a shaft and a head) in the same coordinates as the bodies:
//! the AUV's η = [x, y, z, …] with z down (NED), so a positively buoyant vehicle's arrow points to −z.

use super::super::scene::Polyline;
use super::super::theme;
use super::{Instant3d, slot};
use crate::sim::Run;
use crate::sim::models::Model;

/// Drawing scale of the buoyancy arrow [m per N]: Prestero's 6.7 N net buoyancy is a 0.34 m arrow,
/// about the drawn hull's length.
pub const BUOYANCY_M_PER_N: f64 = 0.05;
/// Drawing scale of the current arrow [m per m/s]: a 0.3 m/s current is a 0.6 m arrow.
pub const CURRENT_M_PER_MPS: f64 = 2.0;
/// Shaft width [px].
const ARROW_WIDTH_PX: f32 = 2.5;
/// Net buoyancy below this is drawn as none [N] (B = W up to rounding).
const MIN_NET_BUOYANCY_N: f64 = 1e-9;
/// Current speeds below this are drawn as none [m/s].
const MIN_CURRENT_MPS: f64 = 1e-9;

/// The arrows of every AUV follower at the instant `at` (empty when no follower has W ≠ B or a current).
pub fn force_arrows(run: &Run, at: &Instant3d) -> Vec<Polyline> {
    let sim = run.sim();
    let m = sim.dim();
    let mut out = Vec::new();
    if m != 6 {
        return out;
    }
    for (i, model) in sim.models().iter().enumerate() {
        let Model::Auv(auv) = model else { continue };
        let q = slot(&at.x, i, m);
        let (Some(pos), Some(rpy)) = (q.get(0..3), q.get(3..6)) else {
            continue;
        };
        let p = auv.params();
        let net = p.buoyancy_n() - p.weight();
        if net.abs() > MIN_NET_BUOYANCY_N {
            let r_b = rotate_zyx(rpy, [p.xb, p.yb, p.zb]);
            let cb = [pos[0] + r_b[0], pos[1] + r_b[1], pos[2] + r_b[2]];
            // B − W acts upwards, along −z in NED.
            let tip = [cb[0], cb[1], cb[2] - BUOYANCY_M_PER_N * net];
            out.extend(arrow(cb, tip, theme::linear(theme::BUOYANCY_ARROW)));
        }
        if let Some(c) = sim.scenario().follower_current(i) {
            let v = c.at(at.t_secs).velocity_earth;
            if v.iter().map(|x| x * x).sum::<f64>().sqrt() > MIN_CURRENT_MPS {
                let from = [pos[0], pos[1], pos[2]];
                let tip = [0, 1, 2].map(|k| from[k] + CURRENT_M_PER_MPS * v[k]);
                out.extend(arrow(from, tip, theme::linear(theme::CURRENT_ARROW)));
            }
        }
    }
    out
}

/// One line describing the arrows in view (their values and scales), or `None` when there are none.
pub fn legend(run: &Run, t_secs: f64) -> Option<String> {
    let sim = run.sim();
    let mut nets: Vec<f64> = Vec::new();
    let mut speeds: Vec<f64> = Vec::new();
    for (i, model) in sim.models().iter().enumerate() {
        let Model::Auv(auv) = model else { continue };
        let p = auv.params();
        let net = p.buoyancy_n() - p.weight();
        if net.abs() > MIN_NET_BUOYANCY_N {
            nets.push(net);
        }
        if let Some(c) = sim.scenario().follower_current(i) {
            let v = c.at(t_secs).velocity_earth;
            let s = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if s > MIN_CURRENT_MPS {
                speeds.push(s);
            }
        }
    }
    let range = |v: &[f64], digits: usize| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if (hi - lo).abs() < 1e-12 {
            format!("{lo:+.digits$}")
        } else {
            format!("{lo:+.digits$} … {hi:+.digits$}")
        }
    };
    let mut parts = Vec::new();
    if !nets.is_empty() {
        parts.push(format!(
            "violet: net buoyancy B − W = {} N at the centre of buoyancy ({:.0} cm per N, along −z: towards the surface, z is depth)",
            range(&nets, 1),
            100.0 * BUOYANCY_M_PER_N
        ));
    }
    if !speeds.is_empty() {
        let s = range(&speeds, 2);
        parts.push(format!(
            "pink: current {} m/s ({CURRENT_M_PER_MPS} m per m/s)",
            s.trim_start_matches('+')
        ));
    }
    (!parts.is_empty()).then(|| parts.join(" · "))
}

/// `R_zyx(φ, θ, ψ) · v`: a body-frame vector in the earth frame (Fossen's eq. 2.18).
fn rotate_zyx(rpy: &[f64], v: [f64; 3]) -> [f64; 3] {
    // nalgebra's Euler angles are Fossen's zyx convention: R = Rz(ψ) Ry(θ) Rx(φ).
    let r = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    let w = r * nalgebra::Vector3::new(v[0], v[1], v[2]);
    [w.x, w.y, w.z]
}

/// A shaft from `from` to `tip` and a V-shaped head at the tip, as two polylines.
fn arrow(from: [f64; 3], tip: [f64; 3], color: [f32; 4]) -> [Polyline; 2] {
    let d = [0, 1, 2].map(|k| tip[k] - from[k]);
    let len = d.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
    let u = d.map(|x| x / len);
    // A side direction perpendicular to the shaft: horizontal for a vertical arrow, vertical otherwise.
    let side = if u[2].abs() > 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let n = cross(u, side);
    let nl = n.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
    let head = 0.25 * len;
    let corner =
        |s: f64| [0, 1, 2].map(|k| (tip[k] - head * u[k] + s * 0.5 * head * n[k] / nl) as f32);
    let tip32 = tip.map(|x| x as f32);
    [
        Polyline {
            points: vec![from.map(|x| x as f32), tip32],
            color,
            width_px: ARROW_WIDTH_PX,
        },
        Polyline {
            points: vec![corner(1.0), tip32, corner(-1.0)],
            color,
            width_px: ARROW_WIDTH_PX,
        },
    ]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotate_zyx_turns_body_x_into_the_heading() {
        // Yaw 90°: body x points east (earth y); pitch 90° nose up: body x points up (−z).
        let e = rotate_zyx(&[0.0, 0.0, core::f64::consts::FRAC_PI_2], [1.0, 0.0, 0.0]);
        assert!((e[0]).abs() < 1e-12 && (e[1] - 1.0).abs() < 1e-12 && e[2].abs() < 1e-12);
        let e = rotate_zyx(&[0.0, core::f64::consts::FRAC_PI_2, 0.0], [1.0, 0.0, 0.0]);
        assert!((e[2] + 1.0).abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn an_arrow_ends_at_its_tip_with_a_head_behind_it() {
        // The shaft runs from → tip; the head's corners lie a quarter of the length back.
        let [shaft, head] = arrow([0.0; 3], [0.0, 0.0, -2.0], [1.0; 4]);
        assert_eq!(shaft.points, vec![[0.0, 0.0, 0.0], [0.0, 0.0, -2.0]]);
        assert_eq!(head.points[1], [0.0, 0.0, -2.0]);
        for c in [head.points[0], head.points[2]] {
            assert!((c[2] + 1.5).abs() < 1e-6, "{c:?}");
        }
    }
}
