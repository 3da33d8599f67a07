//! The AUV's hot path, written once over [`Real`]: the scalar instance's pieces make
//! [`super::Auv::acceleration`] in still water, and the four-lane instance ([`AuvLanes`])
//! evaluates four vehicles at a time with the same operations in the same order per lane, so a
//! batch gives each vehicle its scalar bits.

use super::kinematics::{Attitude, cross};
use crate::sim::lanes::{F64x4, LANES, Real, mat6_mul};
use crate::sim::models::{DisturbanceFrame, DisturbanceLaw, MAX_DIM};

/// The constants one evaluation reads, per vehicle (`S = f64`) or per lane (`S = F64x4`).
#[derive(Clone, Debug, PartialEq)]
#[repr(C)]
pub(super) struct Hot<S> {
    /// `M⁻¹` by columns (nalgebra's storage order).
    pub(super) m_inv: [[S; 6]; 6],
    /// Lower-right block of `M_RB`: `I_g − m S(r_g)²`.
    pub(super) i_o: [[S; 3]; 3],
    pub(super) mass: S,
    /// Centre of gravity `r_g` [m].
    pub(super) rg: [S; 3],
    /// Diagonal of `M_A`.
    pub(super) added: [S; 6],
    pub(super) linear_damping: [S; 6],
    pub(super) quadratic_drag: [S; 6],
    /// `W = m g` [N].
    pub(super) weight: S,
    /// `(W − B, W r_g − B r_b)` when the vehicle is not neutrally buoyant about its origin; `None`: Fossen's
    /// REMUS (W = B, CB at the origin), whose `g(η)` keeps its own evaluation order (golden digests).
    pub(super) restoring: Option<(S, [S; 3])>,
}

impl<S: Real> Hot<S> {
    /// `(C_RB(ν) ν)` as its linear and angular halves, by cross products.
    #[inline(always)]
    pub(super) fn rigid_coriolis_times_nu(&self, nu: &[S; 6]) -> ([S; 3], [S; 3]) {
        let (m, rg) = (self.mass, self.rg);
        let v1 = [nu[0], nu[1], nu[2]];
        let w = [nu[3], nu[4], nu[5]];
        // a = M11 ν1 + M12 ν2, b = M21 ν1 + M22 ν2 of M_RB.
        let wxr = cross(w, rg);
        let a = [
            m * (v1[0] + wxr[0]),
            m * (v1[1] + wxr[1]),
            m * (v1[2] + wxr[2]),
        ];
        let rxv = cross(rg, v1);
        let io = &self.i_o;
        // Written out rather than `[0, 1, 2].map(..)`: array `map` is not always inlined, and this
        // runs four times per follower per step.
        let b_row = |i: usize| m * rxv[i] + io[i][0] * w[0] + io[i][1] * w[1] + io[i][2] * w[2];
        let b = [b_row(0), b_row(1), b_row(2)];
        let top = cross(w, a);
        let v1xa = cross(v1, a);
        let wxb = cross(w, b);
        (top, [v1xa[0] + wxb[0], v1xa[1] + wxb[1], v1xa[2] + wxb[2]])
    }

    /// `C(ν) ν` without forming `C` for Fossen's REMUS: rigid body by cross products, diagonal added mass
    /// with the Munk moments zeroed (the same sums in the same order as before `C_A` had other forms).
    #[inline(always)]
    pub(super) fn coriolis_times_nu(&self, nu: &[S; 6]) -> [S; 6] {
        let (top, bot) = self.rigid_coriolis_times_nu(nu);
        let ad = &self.added;
        let [_, v, ww, p, q, r] = *nu;
        // C_A ν of a diagonal M_A once the Munk entries are zeroed (row 0 vanishes entirely).
        [
            top[0],
            top[1] - ad[2] * ww * p,
            top[2] + ad[1] * v * p,
            bot[0] + (ad[2] - ad[1]) * v * ww + (ad[5] - ad[4]) * q * r,
            bot[1] + (ad[3] - ad[5]) * p * r,
            bot[2] + (ad[4] - ad[3]) * p * q,
        ]
    }

    /// `D ν + diag(c_k |ν_k|) ν`.
    #[inline(always)]
    pub(super) fn damping(&self, nu: &[S; 6]) -> [S; 6] {
        let (lin, quad) = (&self.linear_damping, &self.quadratic_drag);
        let d = |k: usize| (lin[k] + quad[k] * nu[k].abs()) * nu[k];
        [d(0), d(1), d(2), d(3), d(4), d(5)]
    }

    /// `g(η)`, Fossen's eq. (4.6); for W = B and the centre of buoyancy at the origin only the CG moment remains.
    #[inline(always)]
    pub(super) fn restoring(&self, att: &Attitude<S>) -> [S; 6] {
        let (cc, cs) = (att.cth * att.cphi, att.cth * att.sphi);
        if let Some((w_minus_b, [mx, my, mz])) = self.restoring {
            return [
                w_minus_b * att.sth,
                -w_minus_b * cs,
                -w_minus_b * cc,
                -my * cc + mz * cs,
                mz * att.sth + mx * cc,
                -mx * cs - my * att.sth,
            ];
        }
        let w = self.weight;
        let [xg, yg, zg] = self.rg;
        let zero = S::splat(0.0);
        [
            zero,
            zero,
            zero,
            w * (-yg * cc + zg * cs),
            w * (zg * att.sth + xg * cc),
            w * (-xg * cs - yg * att.sth),
        ]
    }

    /// `τ_b` from the law's `τ` (q-coordinates) and the disturbance `d_k = gain_k v_k + offset_k`:
    /// `Jᵀ (τ − d(q̇))` for a configuration-frame law, `Jᵀ τ − d(ν)` for a body-frame one.
    #[inline(always)]
    pub(super) fn body_force(
        att: &Attitude<S>,
        qd: &[S],
        nu: &[S; 6],
        tau: &[S],
        law: &Disturbance<S>,
    ) -> [S; 6] {
        match law.frame {
            DisturbanceFrame::Configuration => {
                let t: [S; 6] =
                    std::array::from_fn(|k| tau[k] - (law.gain[k] * qd[k] + law.offset[k]));
                att.jt_mul(&t)
            }
            DisturbanceFrame::Body => {
                let mut t = att.jt_mul(&[tau[0], tau[1], tau[2], tau[3], tau[4], tau[5]]);
                for (k, t) in t.iter_mut().enumerate() {
                    *t = *t - (law.gain[k] * nu[k] + law.offset[k]);
                }
                t
            }
        }
    }

    /// `q̈` of Fossen's REMUS (diagonal `M_A`, no Munk moments) in still water:
    /// `q̈ = J ν̇ + J̇ ν`, `ν̇ = M⁻¹ (τ_b − C(ν) ν − D(ν) ν − g(η))`.
    #[inline(always)]
    pub(super) fn still_water(
        &self,
        att: &Attitude<S>,
        qd: &[S],
        tau: &[S],
        law: &Disturbance<S>,
        qdd: &mut [S],
    ) {
        let nu = att.body_velocity(qd);
        let tau_b = Self::body_force(att, qd, &nu, tau, law);
        let g = self.restoring(att);
        let rhs = self.still_water_rhs(&nu, &tau_b, &g);
        self.finish(att, qd, &nu, &rhs, qdd);
    }

    /// `τ_b − C(ν) ν − D(ν) ν − g(η)` of Fossen's REMUS in still water.
    #[inline(always)]
    pub(super) fn still_water_rhs(&self, nu: &[S; 6], tau_b: &[S; 6], g: &[S; 6]) -> [S; 6] {
        let c = self.coriolis_times_nu(nu);
        let h = self.damping(nu);
        std::array::from_fn(|k| tau_b[k] - c[k] - h[k] - g[k])
    }

    /// `q̈ = J ν̇ + J̇ ν` with `ν̇ = M⁻¹ rhs`, whatever the water did to `rhs`.
    #[inline(always)]
    pub(super) fn finish(
        &self,
        att: &Attitude<S>,
        qd: &[S],
        nu: &[S; 6],
        rhs: &[S; 6],
        qdd: &mut [S],
    ) {
        let nud = mat6_mul(&self.m_inv, rhs);
        att.eta_ddot(qd, nu, &nud, qdd);
    }
}

/// A disturbance law's numbers for one vehicle or one per lane (see [`DisturbanceLaw`]).
pub(super) struct Disturbance<S> {
    pub(super) gain: [S; MAX_DIM],
    pub(super) offset: [S; MAX_DIM],
    pub(super) frame: DisturbanceFrame,
}

impl Disturbance<f64> {
    #[inline(always)]
    pub(super) fn of(law: &DisturbanceLaw) -> Self {
        Self {
            gain: law.velocity_gain,
            offset: law.offset,
            frame: law.frame,
        }
    }
}

/// Four of Fossen's REMUS vehicles (diagonal `M_A`, no Munk moments) in still water, one per lane.
#[derive(Clone, Debug, PartialEq)]
pub struct AuvLanes {
    hot: Hot<F64x4>,
}

/// Lane `l` of each number in `v`.
#[inline(always)]
fn gather<const N: usize>(v: [&[f64; N]; LANES]) -> [F64x4; N] {
    std::array::from_fn(|k| F64x4::from_fn(|l| v[l][k]))
}

impl AuvLanes {
    /// The four vehicles' constants side by side; `None` unless they all take the still-water hot
    /// path with the same form of `g(η)`.
    pub(super) fn new(hots: [&Hot<f64>; LANES]) -> Option<Self> {
        let restoring = match hots.map(|h| h.restoring) {
            [None, None, None, None] => None,
            [Some(a), Some(b), Some(c), Some(d)] => Some((
                F64x4([a.0, b.0, c.0, d.0]),
                gather([&a.1, &b.1, &c.1, &d.1]),
            )),
            _ => return None,
        };
        let lane = |f: fn(&Hot<f64>) -> f64| F64x4(hots.map(f));
        Some(Self {
            hot: Hot {
                m_inv: std::array::from_fn(|j| gather(hots.map(|h| &h.m_inv[j]))),
                i_o: std::array::from_fn(|i| gather(hots.map(|h| &h.i_o[i]))),
                mass: lane(|h| h.mass),
                rg: gather(hots.map(|h| &h.rg)),
                added: gather(hots.map(|h| &h.added)),
                linear_damping: gather(hots.map(|h| &h.linear_damping)),
                quadratic_drag: gather(hots.map(|h| &h.quadratic_drag)),
                weight: lane(|h| h.weight),
                restoring,
            },
        })
    }

    /// `q̈` of the four vehicles (`q`, `q̇`, `τ`, `q̈`: 4 · 6 numbers, vehicle by vehicle) under their
    /// laws. `false`, with `qdd` untouched, when some lane needs the scalar path: a current, a
    /// pitch at the singularity (whose error that path names), or laws in different frames.
    ///
    /// Compiled for AVX2 where the CPU has it: then each `F64x4` is one register (with SSE2 alone
    /// it is two, and the ~30 live values spill to the stack). The same IEEE operations either way
    /// (no FMA: Rust never contracts `a * b + c`), so the bits do not depend on the CPU.
    #[inline]
    pub fn accelerations(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        laws: &[DisturbanceLaw; LANES],
        qdd: &mut [f64],
    ) -> bool {
        let frame = laws[0].frame;
        if laws.iter().any(|l| l.current.is_some() || l.frame != frame) {
            return false;
        }
        // As arrays, so that the gathers and the write-back below index without checks.
        let (Ok(q), Ok(qd), Ok(tau), Ok(qdd)) = (
            <&[f64; 6 * LANES]>::try_from(q),
            <&[f64; 6 * LANES]>::try_from(qd),
            <&[f64; 6 * LANES]>::try_from(tau),
            <&mut [f64; 6 * LANES]>::try_from(qdd),
        ) else {
            return false;
        };
        let (q, qd, tau) = (by_coord(q), by_coord(qd), by_coord(tau));
        let law = Disturbance {
            gain: gather(laws.each_ref().map(|l| &l.velocity_gain)),
            offset: gather(laws.each_ref().map(|l| &l.offset)),
            frame,
        };
        // The gathers above stay outside the AVX2 code: inside it, the batch ran 1.25× slower
        // (`cargo bench --bench sim`, 1,000 AUVs: 440 vs 550 ns per follower-step).
        #[cfg(target_arch = "x86_64")]
        let out = if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            unsafe { self.still_water_avx2(&q, &qd, &tau, &law) }
        } else {
            self.still_water(&q, &qd, &tau, &law)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let out = self.still_water(&q, &qd, &tau, &law);
        let Some(out) = out else {
            return false;
        };
        for (k, o) in out.iter().enumerate() {
            for (l, &v) in o.0.iter().enumerate() {
                qdd[6 * l + k] = v;
            }
        }
        true
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn still_water_avx2(
        &self,
        q: &[F64x4; 6],
        qd: &[F64x4; 6],
        tau: &[F64x4; 6],
        law: &Disturbance<F64x4>,
    ) -> Option<[F64x4; 6]> {
        self.still_water(q, qd, tau, law)
    }

    #[inline(always)]
    fn still_water(
        &self,
        q: &[F64x4; 6],
        qd: &[F64x4; 6],
        tau: &[F64x4; 6],
        law: &Disturbance<F64x4>,
    ) -> Option<[F64x4; 6]> {
        let att = Attitude::of(q)?;
        let mut out = [F64x4::default(); 6];
        self.hot.still_water(&att, qd, tau, law, &mut out);
        Some(out)
    }
}

/// Four vehicles' 6-vectors, vehicle by vehicle, as six lanes of four, coordinate by coordinate.
#[inline(always)]
fn by_coord(v: &[f64; 6 * LANES]) -> [F64x4; 6] {
    std::array::from_fn(|k| F64x4::from_fn(|l| v[6 * l + k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::models::{Auv, AuvParams, CurrentStage};

    /// A deterministic stream of numbers in [−1, 1).
    struct Numbers(u64);
    impl Numbers {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            crate::sim::disturbance::uniform_pm1(self.0)
        }
    }

    /// Four different vehicles of one form of `g(η)`: Fossen's REMUS (W = B) or with buoyancy.
    fn fleet(buoyant: bool, r: &mut Numbers) -> [Auv; LANES] {
        std::array::from_fn(|_| {
            let mut p = AuvParams::remus100();
            p.mass *= 1.0 + 0.3 * r.next();
            p.xg = 0.01 * r.next();
            p.yg = 0.01 * r.next();
            p.zg = 0.02 + 0.01 * r.next();
            for k in 0..6 {
                p.added_mass[k] *= 1.0 + 0.2 * r.next();
                p.linear_damping[k] *= 1.0 + 0.5 * r.next();
                p.quadratic_drag[k] *= 1.0 + 0.5 * r.next();
            }
            if buoyant {
                p.buoyancy = Some(p.mass * p.gravity * (1.0 + 0.05 * r.next()));
                p.zb = 0.01 * r.next();
            }
            Auv::new(p).expect("a sane vehicle")
        })
    }

    fn law(frame: DisturbanceFrame, r: &mut Numbers) -> DisturbanceLaw {
        DisturbanceLaw {
            velocity_gain: std::array::from_fn(|_| 2.0 * r.next()),
            offset: std::array::from_fn(|_| 5.0 * r.next()),
            frame,
            current: None,
        }
    }

    /// Every lane of a batch gets the bits of its vehicle's own evaluation, on the vector path the
    /// CPU picks and on the portable one, over random states (yaw far past ±π, pitch to ±80°),
    /// commands, disturbance laws in both frames, and per-vehicle parameters.
    #[test]
    fn every_lane_gets_its_vehicles_scalar_bits() {
        let mut r = Numbers(12345);
        for round in 0..400 {
            let fleet = fleet(round % 2 == 1, &mut r);
            let lanes = Auv::lanes(fleet.each_ref()).expect("REMUS-form vehicles batch");
            let frame = [DisturbanceFrame::Configuration, DisturbanceFrame::Body][round % 4 / 2];
            let laws: [DisturbanceLaw; LANES] = std::array::from_fn(|_| law(frame, &mut r));
            let mut q: Vec<f64> = (0..6 * LANES).map(|_| 50.0 * r.next()).collect();
            for l in 0..LANES {
                q[6 * l + 3] = 3.0 * r.next();
                q[6 * l + 4] = 1.4 * r.next();
                q[6 * l + 5] = 30.0 * r.next();
            }
            let qd: Vec<f64> = (0..6 * LANES).map(|_| 2.0 * r.next()).collect();
            let tau: Vec<f64> = (0..6 * LANES).map(|_| 40.0 * r.next()).collect();
            let mut want = [0.0; 6 * LANES];
            for (l, auv) in fleet.iter().enumerate() {
                let v = 6 * l..6 * (l + 1);
                auv.acceleration(
                    &q[v.clone()],
                    &qd[v.clone()],
                    &tau[v.clone()],
                    &laws[l],
                    &mut want[v],
                )
                .expect("no singularity below 80°");
            }
            let mut got = [f64::NAN; 6 * LANES];
            assert!(lanes.accelerations(&q, &qd, &tau, &laws, &mut got));
            let portable = {
                let whole = |v: &[f64]| -> [f64; 6 * LANES] { v.try_into().expect("4 vehicles") };
                let (qc, qdc, tauc) = (
                    by_coord(&whole(&q)),
                    by_coord(&whole(&qd)),
                    by_coord(&whole(&tau)),
                );
                let law = Disturbance {
                    gain: gather(laws.each_ref().map(|l| &l.velocity_gain)),
                    offset: gather(laws.each_ref().map(|l| &l.offset)),
                    frame,
                };
                lanes
                    .still_water(&qc, &qdc, &tauc, &law)
                    .expect("no singularity")
            };
            for (i, (w, g)) in want.iter().zip(&got).enumerate() {
                assert_eq!(
                    w.to_bits(),
                    g.to_bits(),
                    "round {round}, lane {}, q̈[{}]",
                    i / 6,
                    i % 6
                );
                assert_eq!(
                    w.to_bits(),
                    portable[i % 6].0[i / 6].to_bits(),
                    "portable, round {round}"
                );
            }
        }
    }

    /// A lane at the pitch singularity, a current or laws in two frames send the batch to the
    /// scalar path (`false`, q̈ untouched), which names the error; other forms do not batch at all.
    #[test]
    fn batches_step_aside_for_what_only_the_scalar_path_handles() {
        let mut r = Numbers(7);
        let vehicles = fleet(false, &mut r);
        let lanes = Auv::lanes(vehicles.each_ref()).expect("REMUS-form vehicles batch");
        let laws: [DisturbanceLaw; LANES] =
            std::array::from_fn(|_| law(DisturbanceFrame::Configuration, &mut r));
        let (mut q, qd, tau) = (
            vec![0.1; 6 * LANES],
            vec![0.2; 6 * LANES],
            vec![1.0; 6 * LANES],
        );
        let mut qdd = vec![7.0; 6 * LANES];
        assert!(lanes.accelerations(&q, &qd, &tau, &laws, &mut qdd));
        let mut untouched = vec![7.0; 6 * LANES];
        q[6 * 2 + 4] = std::f64::consts::FRAC_PI_2;
        assert!(!lanes.accelerations(&q, &qd, &tau, &laws, &mut untouched));
        q[6 * 2 + 4] = 0.1;
        let mut current = laws;
        current[3].current = Some(CurrentStage::default());
        assert!(!lanes.accelerations(&q, &qd, &tau, &current, &mut untouched));
        let mut mixed = laws;
        mixed[1].frame = DisturbanceFrame::Body;
        assert!(!lanes.accelerations(&q, &qd, &tau, &mixed, &mut untouched));
        assert_eq!(untouched, vec![7.0; 6 * LANES]);
        let mut both = vehicles.clone();
        both[0] = fleet(true, &mut r)[0].clone();
        assert!(
            Auv::lanes(both.each_ref()).is_none(),
            "two forms of g(η) in one batch"
        );
        let prestero = Auv::new(AuvParams::remus_prestero()).expect("Prestero's REMUS");
        let [_, b, c, d] = vehicles.each_ref();
        assert!(Auv::lanes([&prestero, b, c, d]).is_none());
    }
}
