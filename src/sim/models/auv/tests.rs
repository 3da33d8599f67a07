//! Property tests of the AUV model: the model notes' numbers, the EL structure, energy and kinematics.

use super::kinematics::Attitude;
use super::params::{REMUS_RHO, REMUS_SEMI_AXIS_A, REMUS_SEMI_AXIS_B, lamb_k_factors};
use super::*;
use crate::sim::models::DisturbanceFrame;
use proptest::prelude::*;

fn remus() -> Auv {
    Auv::new(AuvParams::default()).expect("default REMUS 100 has an SPD mass matrix")
}

/// `|value − note| ≤` half a unit in the last digit the notes print (`decimals` places).
fn assert_rounds_to(what: &str, value: f64, note: f64, decimals: i32) {
    let half_ulp = 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-9);
    assert!(
        (value - note).abs() <= half_ulp,
        "{what}: computed {value}, notes say {note} (±{half_ulp})"
    );
}

fn el_residual(
    auv: &Auv,
    q: &[f64; 6],
    qd: &[f64; 6],
    qdd: &[f64; 6],
    d: &[f64; 6],
    tau: &[f64; 6],
) -> (f64, f64) {
    let el = auv.el_terms(q, qd).unwrap();
    let qd_v = DVector::from_column_slice(qd);
    let qdd_v = DVector::from_column_slice(qdd);
    let d_v = DVector::from_column_slice(d);
    let tau_v = DVector::from_column_slice(tau);
    let mq = &el.m * &qdd_v;
    let cq = &el.c * &qd_v;
    let res = (&mq + &cq + &el.h + &el.g + &d_v - &tau_v).norm();
    let scale = mq.norm() + cq.norm() + el.h.norm() + el.g.norm() + d_v.norm() + tau_v.norm();
    (res, scale)
}

fn j_inv_transpose(q: &[f64; 6]) -> Matrix6<f64> {
    let att = Attitude::new(q).unwrap();
    let mut j_inv = Matrix6::zeros();
    j_inv
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&att.r_matrix().transpose());
    j_inv
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&att.t_inv_matrix());
    j_inv.transpose()
}

/// One RK4 step of `(q, q̇)` with the control `tau(t)`.
pub(super) fn rk4_step(
    auv: &Auv,
    t: f64,
    dt: f64,
    q: &mut [f64; 6],
    qd: &mut [f64; 6],
    tau: &dyn Fn(f64) -> [f64; 6],
    dist: &DisturbanceLaw,
) {
    let f = |t: f64, q: &[f64; 6], qd: &[f64; 6]| -> ([f64; 6], [f64; 6]) {
        let mut qdd = [0.0; 6];
        auv.acceleration(q, qd, &tau(t), dist, &mut qdd).unwrap();
        (*qd, qdd)
    };
    let add = |x: &[f64; 6], k: &[f64; 6], h: f64| -> [f64; 6] {
        [0, 1, 2, 3, 4, 5].map(|i| x[i] + h * k[i])
    };
    let (k1q, k1v) = f(t, q, qd);
    let (k2q, k2v) = f(
        t + 0.5 * dt,
        &add(q, &k1q, 0.5 * dt),
        &add(qd, &k1v, 0.5 * dt),
    );
    let (k3q, k3v) = f(
        t + 0.5 * dt,
        &add(q, &k2q, 0.5 * dt),
        &add(qd, &k2v, 0.5 * dt),
    );
    let (k4q, k4v) = f(t + dt, &add(q, &k3q, dt), &add(qd, &k3v, dt));
    for i in 0..6 {
        q[i] += dt / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
        qd[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
    }
}

pub(super) fn probe_tau(t: f64) -> [f64; 6] {
    [
        20.0 * libm::sin(t),
        8.0 * libm::cos(2.0 * t),
        -6.0 * libm::sin(3.0 * t),
        0.3 * libm::sin(1.5 * t),
        4.0 * libm::cos(t),
        3.0 * libm::sin(2.0 * t),
    ]
}

fn state_strategy() -> impl Strategy<Value = ([f64; 6], [f64; 6])> {
    let max_pitch = 80f64.to_radians();
    (
        prop::array::uniform3(-10.0f64..10.0),
        -3.1f64..3.1,
        -max_pitch..max_pitch,
        -3.1f64..3.1,
        prop::array::uniform6(-2.0f64..2.0),
    )
        .prop_map(|(p, phi, th, psi, qd)| ([p[0], p[1], p[2], phi, th, psi], qd))
}

#[test]
fn default_parameters_reproduce_model_notes_numbers() {
    // Property: the spheroid formulas give every number model-notes §3 prints, to its rounding.
    let p = AuvParams::default();
    assert_rounds_to("m", p.mass, 31.03, 2);
    assert_rounds_to("I_x", p.ix, 0.1120, 4);
    assert_rounds_to("I_y", p.iy, 4.028, 3);
    assert_rounds_to("I_z", p.iz, 4.028, 3);
    let (k1, k2, kp) = lamb_k_factors(REMUS_SEMI_AXIS_A, REMUS_SEMI_AXIS_B);
    assert_rounds_to("k1", k1, 0.02704, 5);
    assert_rounds_to("k2", k2, 0.9487, 4);
    assert_rounds_to("k'", kp, 0.8506, 4);
    for (k, (note, dec)) in [
        (0.839, 3),
        (29.44, 2),
        (29.44, 2),
        (0.0336, 4),
        (3.426, 3),
        (3.426, 3),
    ]
    .into_iter()
    .enumerate()
    {
        assert_rounds_to(&format!("M_A[{k}]"), p.added_mass[k], note, dec);
    }
    let auv = Auv::new(p.clone()).unwrap();
    let m = auv.body_mass_matrix();
    for (k, (note, dec)) in [
        (31.87, 2),
        (60.47, 2),
        (60.47, 2),
        (0.158, 3),
        (7.466, 3),
        (7.454, 3),
    ]
    .into_iter()
    .enumerate()
    {
        assert_rounds_to(&format!("M[{k},{k}]"), m[(k, k)], note, dec);
    }
    assert_rounds_to("M_RB[0,4]", auv.body.m_rb[(0, 4)], 0.6206, 4);
    assert_rounds_to("M_RB[4,0]", auv.body.m_rb[(4, 0)], 0.6206, 4);
    assert_rounds_to("M_RB[1,3]", auv.body.m_rb[(1, 3)], -0.6206, 4);
    assert_rounds_to("M_RB[3,1]", auv.body.m_rb[(3, 1)], -0.6206, 4);
    let w = p.mass * p.gravity;
    assert_rounds_to("ω_r", libm::sqrt(w * p.zg / m[(3, 3)]), 6.21, 2);
    assert_rounds_to("ω_p", libm::sqrt(w * p.zg / m[(4, 4)]), 0.903, 3);
    for (k, (note, dec)) in [
        (1.593, 3),
        (3.023, 3),
        (3.023, 3),
        (0.589, 3),
        (10.79, 2),
        (7.454, 3),
    ]
    .into_iter()
    .enumerate()
    {
        assert_rounds_to(&format!("D[{k}]"), p.linear_damping[k], note, dec);
    }
    assert_eq!(p.quadratic_drag, [6.11, 186.8, 186.8, 0.0, 23.9, 23.9]);
    // The drag numbers follow from the notes' formulas: C_d = 1.198 over length × diameter, and strip
    // theory ∫ ½ρ C_d (2b) |x|³ dx over the length for the rotational terms.
    let (a, b, rho) = (REMUS_SEMI_AXIS_A, REMUS_SEMI_AXIS_B, REMUS_RHO);
    assert_rounds_to(
        "Y_v|v|",
        0.5 * rho * (2.0 * a) * (2.0 * b) * 1.198,
        186.8,
        1,
    );
    assert_rounds_to(
        "N_r|r|",
        0.5 * rho * 1.198 * (2.0 * b) * 2.0 * a.powi(4) / 4.0,
        23.9,
        1,
    );
    // The rest of M is zero apart from the CG coupling.
    for i in 0..6 {
        for j in 0..6 {
            if i != j && !matches!((i, j), (0, 4) | (4, 0) | (1, 3) | (3, 1)) {
                assert_eq!(m[(i, j)], 0.0, "M[{i},{j}]");
            }
        }
    }
    assert!(p.invalid_fields().is_empty());
}

proptest! {
    #[test]
    fn el_mass_matrix_is_symmetric_positive_definite(state in state_strategy()) {
        // Property: M*(q) = J⁻ᵀ M J⁻¹ is symmetric (to rounding) and positive definite for |θ| < 80°.
        let (q, qd) = state;
        let m = remus().el_terms(&q, &qd).unwrap().m;
        let asym = (&m - m.transpose()).norm();
        prop_assert!(asym <= 1e-12 * m.norm(), "asymmetry {asym}");
        let sym = (&m + m.transpose()) * 0.5;
        let eig = sym.clone().symmetric_eigenvalues();
        prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");
        prop_assert!(sym.cholesky().is_some());
    }

    #[test]
    fn acceleration_satisfies_el_form(
        state in state_strategy(),
        tau in prop::array::uniform6(-50.0f64..50.0),
        gain in prop::array::uniform6(-3.0f64..3.0),
        offset in prop::array::uniform6(-5.0f64..5.0),
        body in any::<bool>(),
    ) {
        // Property: q̈ from `acceleration` satisfies M* q̈ + C* q̇ + H* + G* + d = τ, with d = law(q̇) for a
        // configuration-frame law and d = J⁻ᵀ law(ν) for a body-frame law.
        let (q, qd) = state;
        let auv = remus();
        let frame = if body { DisturbanceFrame::Body } else { DisturbanceFrame::Configuration };
        let dist = DisturbanceLaw { velocity_gain: gain, offset, frame, current: None };
        let mut qdd = [0.0; 6];
        auv.acceleration(&q, &qd, &tau, &dist, &mut qdd).unwrap();
        let d = if body {
            let nu = auv.body_velocity(&q, &qd).unwrap();
            let mut d_b = [0.0; 6];
            dist.eval(&nu, &mut d_b);
            let d_q = j_inv_transpose(&q) * Vector6::from(d_b);
            [0, 1, 2, 3, 4, 5].map(|k| d_q[k])
        } else {
            let mut d = [0.0; 6];
            dist.eval(&qd, &mut d);
            d
        };
        let (res, scale) = el_residual(&auv, &q, &qd, &qdd, &d, &tau);
        prop_assert!(res <= 1e-11 * scale, "residual {res} at scale {scale}");
    }

    #[test]
    fn body_frame_law_equals_its_configuration_image(
        state in state_strategy(),
        tau in prop::array::uniform6(-50.0f64..50.0),
        gain in prop::array::uniform6(-3.0f64..3.0),
        offset in prop::array::uniform6(-5.0f64..5.0),
    ) {
        // Property: a body-frame law d_b = law(ν) gives the same q̈ as the configuration-frame force
        // d_q = J⁻ᵀ d_b applied as an offset.
        let (q, qd) = state;
        let auv = remus();
        let body = DisturbanceLaw { velocity_gain: gain, offset, frame: DisturbanceFrame::Body, current: None };
        let nu = auv.body_velocity(&q, &qd).unwrap();
        let mut d_b = [0.0; 6];
        body.eval(&nu, &mut d_b);
        let d_q = j_inv_transpose(&q) * Vector6::from(d_b);
        let conf = DisturbanceLaw {
            velocity_gain: [0.0; 6],
            offset: [0, 1, 2, 3, 4, 5].map(|k| d_q[k]),
            frame: DisturbanceFrame::Configuration,
            current: None,
        };
        let (mut a_body, mut a_conf) = ([0.0; 6], [0.0; 6]);
        auv.acceleration(&q, &qd, &tau, &body, &mut a_body).unwrap();
        auv.acceleration(&q, &qd, &tau, &conf, &mut a_conf).unwrap();
        let diff = (Vector6::from(a_body) - Vector6::from(a_conf)).norm();
        let scale = Vector6::from(a_body).norm() + 1.0;
        prop_assert!(diff <= 1e-11 * scale, "q̈ differ by {diff}: {a_body:?} vs {a_conf:?}");
    }

    #[test]
    fn coriolis_matrix_is_skew_and_matches_fast_product(nu in prop::array::uniform6(-3.0f64..3.0)) {
        // Property: C(ν) is skew-symmetric, its Munk entries are zero in C_A, and the allocation-free
        // C(ν)ν of the hot loop equals the matrix product.
        let auv = remus();
        let c = auv.coriolis_matrix(&nu);
        prop_assert!((c + c.transpose()).norm() <= 1e-12 * (1.0 + c.norm()));
        let c_a = c - skew_coriolis(&auv.body.m_rb, &nu);
        for &(i, j) in &MUNK_ENTRIES {
            prop_assert_eq!(c_a[(i, j)], 0.0);
        }
        let slow = c * Vector6::from(nu);
        let fast = Vector6::from(auv.body.hot.coriolis_times_nu(&nu));
        prop_assert!((slow - fast).norm() <= 1e-12 * (1.0 + slow.norm()), "{slow} vs {fast}");
    }
}

#[test]
fn el_mdot_minus_2c_is_skew_symmetric_along_a_trajectory() {
    // Property: Ṁ* − 2C* is skew-symmetric along a trajectory (Ṁ* by central differences in time).
    // Since Ṁ* is symmetric, (Ṁ*−2C*) + (Ṁ*−2C*)ᵀ = 2(Ṁ* − C* − C*ᵀ). Ṁ* comes from the five-point
    // central difference on the RK4 samples (h = 1 ms): its truncation error h⁴/30 · ‖d⁵M*/dt⁵‖ and its
    // rounding ε‖M*‖/h are both ≈ 10⁻¹¹ · ‖Ṁ*‖ here (measured ≤ 6·10⁻¹¹; the three-point difference is
    // at 5·10⁻⁶, truncation-bound), and RK4's O(h⁵) local error is smaller still. The tolerance
    // 10⁻⁸ · ‖Ṁ*‖ is 100× above that and 10⁸× below what a wrong J̇ or a non-skew C gives (≈ ‖Ṁ*‖).
    let auv = remus();
    let dt = 1e-3;
    let mut q = [0.5, -0.2, 1.0, 0.3, 0.2, 0.1];
    let mut qd = [1.0, 0.3, -0.2, 0.6, -0.4, 0.5];
    let mut traj = vec![(q, qd)];
    for k in 0..1000 {
        rk4_step(
            &auv,
            k as f64 * dt,
            dt,
            &mut q,
            &mut qd,
            &probe_tau,
            &DisturbanceLaw::NONE,
        );
        traj.push((q, qd));
    }
    let mut checked = 0;
    for k in (50..1000).step_by(50) {
        let m_at = |j: usize| auv.el_terms(&traj[j].0, &[0.0; 6]).unwrap().m;
        let m_dot =
            (m_at(k - 2) - m_at(k - 1) * 8.0 + m_at(k + 1) * 8.0 - m_at(k + 2)) / (12.0 * dt);
        let c = auv.el_terms(&traj[k].0, &traj[k].1).unwrap().c;
        let n = &m_dot - &c * 2.0;
        let sym = (&n + n.transpose()).norm();
        assert!(
            m_dot.norm() > 1.0,
            "trajectory too slow to test anything: ‖Ṁ*‖ = {}",
            m_dot.norm()
        );
        assert!(
            sym <= 1e-8 * m_dot.norm(),
            "step {k}: ‖(Ṁ*−2C*) + (Ṁ*−2C*)ᵀ‖ = {sym}, ‖Ṁ*‖ = {}",
            m_dot.norm()
        );
        checked += 1;
    }
    assert_eq!(checked, 19);
}

/// The guard fires exactly where |cos θ| < cos(limit), with that |cos θ| as its margin: also next
/// to the limits and their mirror images past 90°, where its shortcut around the cosines ends.
#[test]
fn pitch_guard_is_the_cosine_test() {
    let mut thetas: Vec<f64> = (0..=200_000)
        .map(|k| -3.2 + 6.4 * k as f64 / 200_000.0)
        .collect();
    for deg in [
        PITCH_LIMIT_DEG,
        PITCH_BLAME_DEG,
        180.0 - PITCH_LIMIT_DEG,
        180.0 - PITCH_BLAME_DEG,
    ] {
        let r = deg.to_radians();
        for edge in [r, r - 1e-6] {
            let b = edge.to_bits();
            thetas
                .extend((b - 3000..b + 3000).flat_map(|u| [f64::from_bits(u), -f64::from_bits(u)]));
        }
    }
    for limit in [PITCH_LIMIT_DEG, PITCH_BLAME_DEG] {
        for &th in &thetas {
            let want = (th.abs() <= std::f64::consts::PI)
                .then(|| libm::cos(th).abs())
                .filter(|&c| c < libm::cos(limit.to_radians()));
            let got = Auv::pitch_guard(&[0.0, 0.0, 0.0, 0.0, th, 0.0], limit).map(|(c, _)| c);
            assert_eq!(
                got.map(f64::to_bits),
                want.map(f64::to_bits),
                "θ = {th:e}, limit {limit}°"
            );
        }
    }
}

#[test]
fn pitch_at_90_degrees_is_an_error_never_nan() {
    // Property: θ = ±90° (and within PITCH_COS_MIN of it) returns PitchSingularity, and θ = 89° is finite.
    let auv = remus();
    let qd = [1.0, 0.2, -0.1, 0.3, 0.2, -0.4];
    let tau = [10.0, -3.0, 2.0, 0.1, 0.5, -0.7];
    for th in [
        90f64.to_radians(),
        -90f64.to_radians(),
        core::f64::consts::FRAC_PI_2 + 1e-8,
        270f64.to_radians(),
    ] {
        let q = [0.0, 0.0, 0.0, 0.2, th, 0.3];
        let mut qdd = [0.0; 6];
        let err = auv
            .acceleration(&q, &qd, &tau, &DisturbanceLaw::NONE, &mut qdd)
            .unwrap_err();
        match err {
            ModelError::PitchSingularity { pitch_deg } => {
                assert!((pitch_deg - th.to_degrees()).abs() < 1e-9, "{pitch_deg}")
            }
            other => panic!("expected PitchSingularity, got {other:?}"),
        }
        assert_eq!(qdd, [0.0; 6], "qdd must be left untouched on error");
        assert!(matches!(
            auv.el_terms(&q, &qd),
            Err(ModelError::PitchSingularity { .. })
        ));
        assert!(matches!(
            auv.body_velocity(&q, &qd),
            Err(ModelError::PitchSingularity { .. })
        ));
    }
    for th in [89f64.to_radians(), -89f64.to_radians()] {
        let q = [0.0, 0.0, 0.0, 0.2, th, 0.3];
        let mut qdd = [0.0; 6];
        let body = DisturbanceLaw {
            frame: DisturbanceFrame::Body,
            ..DisturbanceLaw::NONE
        };
        for dist in [DisturbanceLaw::NONE, body] {
            auv.acceleration(&q, &qd, &tau, &dist, &mut qdd).unwrap();
            assert!(qdd.iter().all(|v| v.is_finite()), "{qdd:?}");
        }
        let el = auv.el_terms(&q, &qd).unwrap();
        assert!(
            el.m.iter()
                .chain(el.c.iter())
                .chain(el.h.iter())
                .chain(el.g.iter())
                .all(|v| v.is_finite())
        );
        assert!(
            auv.body_velocity(&q, &qd)
                .unwrap()
                .iter()
                .all(|v| v.is_finite())
        );
    }
}

/// `½ νᵀ M ν + U(η)`, `U = W (x_g sθ − y_g cθ sφ − z_g cθ cφ)`, the potential whose J-gradient is `g(η)`.
fn energy(auv: &Auv, q: &[f64; 6], qd: &[f64; 6]) -> f64 {
    let p = auv.params();
    let nu = Vector6::from(auv.body_velocity(q, qd).unwrap());
    let (sphi, cphi) = libm::sincos(q[3]);
    let (sth, cth) = libm::sincos(q[4]);
    let u = p.mass * p.gravity * (p.xg * sth - p.yg * cth * sphi - p.zg * cth * cphi);
    0.5 * nu.dot(&(auv.body_mass_matrix() * nu)) + u
}

#[test]
fn free_motion_energy_does_not_grow() {
    // Property: with τ = 0 and no disturbance, ½νᵀMν + U never grows (dE/dt = −νᵀD(ν)ν ≤ 0) and falls
    // overall; C(ν) skew and g = ∇U do no work. Checked for the REMUS CG and for an off-axis CG.
    let off_axis = AuvParams {
        xg: 0.01,
        yg: -0.005,
        ..AuvParams::default()
    };
    for params in [AuvParams::default(), off_axis] {
        let auv = Auv::new(params).unwrap();
        let dt = 1e-3;
        let mut q = [0.0, 0.0, 0.0, 0.4, -0.3, 0.2];
        let mut qd = [1.5, -0.5, 0.3, 1.0, 0.5, -0.8];
        let e0 = energy(&auv, &q, &qd);
        let kinetic0 = e0 - energy(&auv, &q, &[0.0; 6]);
        let mut e_prev = e0;
        for k in 0..3000 {
            rk4_step(
                &auv,
                k as f64 * dt,
                dt,
                &mut q,
                &mut qd,
                &|_| [0.0; 6],
                &DisturbanceLaw::NONE,
            );
            let e = energy(&auv, &q, &qd);
            assert!(
                e <= e_prev + 1e-10 * e0.abs(),
                "step {k}: energy rose from {e_prev} to {e}"
            );
            e_prev = e;
        }
        // In 3 s the damping (time constants 1 to 20 s) removes well over half the kinetic energy.
        assert!(e_prev < e0 - 0.5 * kinetic0, "{e0} → {e_prev}");
    }
}

#[test]
fn undamped_free_motion_conserves_energy() {
    // Property: with D = 0, no drag, τ = 0 and no disturbance, ½νᵀMν + U is conserved (C(ν) is skew and
    // g = ∇U in the J-metric, so neither does work), for an off-axis CG too. RK4 with dt = 1 ms drifts by
    // O(dt⁴) per unit time, ≈ 10⁻¹² relative here; the tolerance is 10⁻⁹ of the initial energy.
    let undamped = AuvParams {
        linear_damping: [0.0; 6],
        quadratic_drag: [0.0; 6],
        ..AuvParams::default()
    };
    let off_axis = AuvParams {
        xg: 0.01,
        yg: -0.005,
        ..undamped.clone()
    };
    for params in [undamped, off_axis] {
        let auv = Auv::new(params).unwrap();
        let dt = 1e-3;
        let mut q = [0.0, 0.0, 0.0, 0.4, -0.3, 0.2];
        let mut qd = [1.5, -0.5, 0.3, 1.0, 0.5, -0.8];
        let e0 = energy(&auv, &q, &qd);
        for k in 0..3000 {
            rk4_step(
                &auv,
                k as f64 * dt,
                dt,
                &mut q,
                &mut qd,
                &|_| [0.0; 6],
                &DisturbanceLaw::NONE,
            );
            let e = energy(&auv, &q, &qd);
            assert!(
                (e - e0).abs() <= 1e-9 * e0.abs(),
                "step {k}: energy {e0} → {e}"
            );
        }
    }
}

#[test]
fn restoring_term_is_the_gradient_of_the_potential() {
    // Property: G*(q) = ∂U/∂q with U = W (x_g sθ − y_g cθ sφ − z_g cθ cφ), checked by central differences
    // (h = 10⁻⁶: error ≈ h² |U‴| + ε |U| / h ≈ 10⁻¹⁰; tolerance 10⁻⁷) at several attitudes and CG positions.
    let cgs = [(0.0, 0.0, 0.02), (0.01, -0.005, 0.02), (-0.03, 0.02, -0.01)];
    let attitudes = [[0.3, -0.2, 0.1], [-1.2, 0.9, 2.5], [2.8, -1.3, -0.7]];
    for (xg, yg, zg) in cgs {
        let auv = Auv::new(AuvParams {
            xg,
            yg,
            zg,
            ..AuvParams::default()
        })
        .unwrap();
        for att in attitudes {
            let q = [1.0, 2.0, 3.0, att[0], att[1], att[2]];
            let g = auv.el_terms(&q, &[0.0; 6]).unwrap().g;
            let h = 1e-6;
            for k in 0..6 {
                let (mut qp, mut qm) = (q, q);
                qp[k] += h;
                qm[k] -= h;
                let grad =
                    (energy(&auv, &qp, &[0.0; 6]) - energy(&auv, &qm, &[0.0; 6])) / (2.0 * h);
                assert!(
                    (g[k] - grad).abs() < 1e-7,
                    "cg {:?}, q {q:?}: G*[{k}] = {} vs ∂U = {grad}",
                    (xg, yg, zg),
                    g[k]
                );
            }
        }
    }
}

#[test]
fn upright_vehicle_at_rest_stays_at_rest_and_roll_is_restored() {
    // Property: neutral buoyancy and CG below CB: η = 0, η̇ = 0, τ = 0 is an equilibrium, and a roll or pitch
    // angle produces an acceleration back towards upright.
    let auv = remus();
    let mut qdd = [1.0; 6];
    auv.acceleration(
        &[1.0, 2.0, 3.0, 0.0, 0.0, 0.7],
        &[0.0; 6],
        &[0.0; 6],
        &DisturbanceLaw::NONE,
        &mut qdd,
    )
    .unwrap();
    assert_eq!(qdd, [0.0; 6]);
    auv.acceleration(
        &[0.0, 0.0, 0.0, 0.2, 0.0, 0.0],
        &[0.0; 6],
        &[0.0; 6],
        &DisturbanceLaw::NONE,
        &mut qdd,
    )
    .unwrap();
    assert!(qdd[3] < 0.0, "{qdd:?}");
    auv.acceleration(
        &[0.0, 0.0, 0.0, 0.0, 0.2, 0.0],
        &[0.0; 6],
        &[0.0; 6],
        &DisturbanceLaw::NONE,
        &mut qdd,
    )
    .unwrap();
    assert!(qdd[4] < 0.0, "{qdd:?}");
}

#[test]
fn kinematics_match_nalgebra_rotation_and_finite_differences() {
    // Property: R_zyx is nalgebra's roll-pitch-yaw rotation, and T⁻¹ maps Euler rates to the body rate ω
    // defined by Ṙ = R S(ω) (checked by central differences, h = 10⁻⁶, tolerance 10⁻⁷ ≈ h² + ε/h).
    let q = [0.0, 0.0, 0.0, 0.7, -0.4, 2.1];
    let rates = [0.3, -0.5, 0.8];
    let att = Attitude::new(&q).unwrap();
    let reference = nalgebra::Rotation3::from_euler_angles(q[3], q[4], q[5]);
    assert!((att.r_matrix() - reference.matrix()).norm() < 1e-14);
    let h = 1e-6;
    let at = |s: f64| {
        let qs = [
            0.0,
            0.0,
            0.0,
            q[3] + s * rates[0],
            q[4] + s * rates[1],
            q[5] + s * rates[2],
        ];
        Attitude::new(&qs).unwrap().r_matrix()
    };
    let r_dot = (at(h) - at(-h)) / (2.0 * h);
    let s_omega = att.r_matrix().transpose() * r_dot;
    let omega = Vector3::new(s_omega[(2, 1)], s_omega[(0, 2)], s_omega[(1, 0)]);
    let nu = att.body_velocity(&[0.0, 0.0, 0.0, rates[0], rates[1], rates[2]]);
    assert!(
        (omega - Vector3::new(nu[3], nu[4], nu[5])).norm() < 1e-7,
        "{omega} vs {nu:?}"
    );
}

#[test]
fn invalid_parameters_are_named_and_non_spd_mass_is_rejected() {
    // Property: invalid_fields names each bad field, and new() returns SingularInertia instead of panicking
    // when M is not finite and SPD.
    let bad = AuvParams {
        mass: -1.0,
        iz: f64::NAN,
        zg: f64::INFINITY,
        added_mass: [0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
        quadratic_drag: [0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0],
        gravity: -9.81,
        ..AuvParams::default()
    };
    assert_eq!(
        bad.invalid_fields(),
        vec![
            "mass",
            "iz",
            "zg",
            "added_mass",
            "quadratic_drag",
            "gravity"
        ]
    );
    assert_eq!(Auv::new(bad), Err(ModelError::SingularInertia));
    let negative_added = AuvParams {
        added_mass: [-40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ..AuvParams::default()
    };
    assert_eq!(Auv::new(negative_added), Err(ModelError::SingularInertia));
    let nan_inertia = AuvParams {
        ix: f64::NAN,
        ..AuvParams::default()
    };
    assert_eq!(Auv::new(nan_inertia), Err(ModelError::SingularInertia));
}

#[test]
fn params_deserialize_with_defaults_and_reject_unknown_fields() {
    // Property: a partial parameter set keeps REMUS 100 defaults for the rest; an unknown field is an error.
    let p: AuvParams = serde_json::from_str(r#"{"mass": 40.0, "zg": 0.03}"#).unwrap();
    assert_eq!(
        p,
        AuvParams {
            mass: 40.0,
            zg: 0.03,
            ..AuvParams::default()
        }
    );
    assert!(serde_json::from_str::<AuvParams>(r#"{"mas": 40.0}"#).is_err());
    // serde_json without its `float_roundtrip` feature may parse a float 1 ulp off, so compare to 2 ulp.
    let round: AuvParams =
        serde_json::from_str(&serde_json::to_string(&AuvParams::default()).unwrap()).unwrap();
    let numbers = |p: &AuvParams| {
        let mut v = vec![p.mass, p.ix, p.iy, p.iz, p.xg, p.yg, p.zg, p.gravity];
        v.extend(
            p.added_mass
                .iter()
                .chain(&p.linear_damping)
                .chain(&p.quadratic_drag),
        );
        v
    };
    for (a, b) in numbers(&round)
        .into_iter()
        .zip(numbers(&AuvParams::default()))
    {
        assert!((a - b).abs() <= 2.0 * f64::EPSILON * b.abs(), "{a} vs {b}");
    }
}

#[test]
#[ignore = "timing report, not a check: cargo test --release -- --ignored --nocapture"]
fn time_acceleration_calls() {
    // Not a property: prints the mean time of one `acceleration` call (meaningful in release builds only).
    use std::hint::black_box;
    let auv = remus();
    let dist = DisturbanceLaw {
        velocity_gain: [1.0, 0.5, 0.2, 0.0, 0.0, 0.0],
        ..DisturbanceLaw::NONE
    };
    let mut q = [0.1, 0.2, 0.3, 0.1, 0.2, 0.3];
    let qd = [1.0, 0.2, -0.1, 0.3, 0.2, -0.4];
    let tau = [10.0, -3.0, 2.0, 0.1, 0.5, -0.7];
    let mut qdd = [0.0; 6];
    let mut sink = 0.0;
    let n = 5_000_000;
    let start = std::time::Instant::now();
    for i in 0..n {
        q[5] = i as f64 * 1e-7;
        auv.acceleration(
            black_box(&q),
            black_box(&qd),
            black_box(&tau),
            black_box(&dist),
            &mut qdd,
        )
        .unwrap();
        sink += qdd[0];
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / n as f64;
    black_box(sink);
    println!("Auv::acceleration: {ns:.1} ns/call over {n} calls");
}
