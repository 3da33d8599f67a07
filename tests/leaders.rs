//! The leaders' closed-form paths: all evaluated at once (`LeaderPaths::eval_all`, as the closed
//! loop does) give each path's own `eval` bits, whatever the paths share.

use containment::sim::leaders::{LeaderPaths, LeaderTrajectory, SineTerm};

/// SplitMix64 numbers in [−1, 1), so the paths are reproducible.
struct Numbers(u64);

impl Numbers {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// `leaders` paths in dimension `m` with `terms` terms each, drawn from `waves` sinusoids
/// (so that paths share some (ω, φ) and not others).
fn paths(
    r: &mut Numbers,
    leaders: usize,
    m: usize,
    terms: usize,
    waves: usize,
) -> Vec<LeaderTrajectory> {
    let table: Vec<(f64, f64)> = (0..waves).map(|_| (r.next(), 3.0 * r.next())).collect();
    (0..leaders)
        .map(|_| LeaderTrajectory {
            q0: (0..m).map(|_| 5.0 * r.next()).collect(),
            v: (0..m).map(|_| 0.1 * r.next()).collect(),
            terms: (0..terms)
                .map(|_| {
                    let (omega_rad_s, phase_rad) =
                        table[((r.next() + 1.0) * 0.5 * waves as f64) as usize % waves];
                    SineTerm {
                        coord: ((r.next() + 1.0) * 0.5 * m as f64) as usize % m,
                        amplitude: 2.0 * r.next(),
                        omega_rad_s,
                        phase_rad,
                    }
                })
                .collect(),
        })
        .collect()
}

/// `eval_all` against each path's `eval`, bit for bit, at times across a long run.
fn assert_same_bits(paths: Vec<LeaderTrajectory>, m: usize) {
    let table = LeaderPaths::new(paths.clone(), m);
    let n = paths.len() * m;
    for step in [0u64, 1, 2, 777, 30_000, 59_999, 60_000, 1 << 24] {
        for t in [step as f64 * 1e-3, step as f64 * 1e-3 + 5e-4] {
            let (mut q, mut qd) = (vec![f64::NAN; n], vec![f64::NAN; n]);
            table.eval_all(t, &mut q, &mut qd);
            for (l, p) in paths.iter().enumerate() {
                let (mut want_q, mut want_qd) = (vec![0.0; m], vec![0.0; m]);
                p.eval(t, &mut want_q, &mut want_qd);
                let r = l * m..(l + 1) * m;
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&q[r.clone()]),
                    bits(&want_q),
                    "q of leader {l} at t = {t}"
                );
                assert_eq!(bits(&qd[r]), bits(&want_qd), "q̇ of leader {l} at t = {t}");
            }
        }
    }
}

#[test]
fn all_at_once_gives_each_paths_bits() {
    let mut r = Numbers(7);
    // The paper's four helices (two sinusoids shared by all four).
    let helices = [
        [-0.5, 0.5, 0.0],
        [-0.5, -0.5, 0.0],
        [0.5, -0.5, 1.0],
        [0.5, 0.5, 1.0],
    ]
    .map(|xyz| LeaderTrajectory::paper_helix(&[xyz[0], xyz[1], xyz[2], 0.0, 0.0, 0.0]));
    assert_same_bits(helices.to_vec(), 6);
    // Shared and distinct sinusoids, from one to many leaders and dimensions.
    for (leaders, m, terms, waves) in [(1, 1, 1, 1), (3, 2, 4, 2), (6, 6, 5, 8), (2, 3, 0, 1)] {
        assert_same_bits(paths(&mut r, leaders, m, terms, waves), m);
    }
    // More distinct sinusoids than the table holds: the one-by-one evaluation.
    assert_same_bits(paths(&mut r, 4, 6, 6, 40), 6);
}

#[test]
fn paths_shorter_than_the_dimension_leave_the_rest_alone() {
    // A path with fewer coordinates than m fills only its own (as `eval` does).
    let short = LeaderTrajectory {
        q0: vec![1.0, 2.0],
        v: vec![0.5, 0.0],
        terms: vec![SineTerm {
            coord: 1,
            amplitude: 1.0,
            omega_rad_s: 2.0,
            phase_rad: 0.0,
        }],
    };
    let table = LeaderPaths::new(vec![short], 3);
    let (mut q, mut qd) = (vec![9.0; 3], vec![9.0; 3]);
    table.eval_all(0.25, &mut q, &mut qd);
    let want_q = [1.125, 2.0 + 0.5f64.sin(), 9.0];
    let want_qd = [0.5, 2.0 * 0.5f64.cos(), 9.0];
    for k in 0..3 {
        assert!((q[k] - want_q[k]).abs() < 1e-15, "q[{k}] = {}", q[k]);
        assert!((qd[k] - want_qd[k]).abs() < 1e-15, "q̇[{k}] = {}", qd[k]);
    }
}

#[test]
fn the_paper_helix_starts_as_the_paper_states() {
    // §6: initial velocity [0.2, 0, 0.05, 0, 0, −0.1], and the helix returns to its start
    // (x, y) after one period 2π/0.1 while z climbs 0.05 m/s.
    let q0 = [0.5, -0.5, 1.0, 0.0, 0.0, 0.3];
    let table = LeaderPaths::new(vec![LeaderTrajectory::paper_helix(&q0)], 6);
    let (mut q, mut qd) = (vec![0.0; 6], vec![0.0; 6]);
    table.eval_all(0.0, &mut q, &mut qd);
    for k in 0..6 {
        assert!((q[k] - q0[k]).abs() < 1e-12, "q[{k}] = {} at t = 0", q[k]);
    }
    let want = [0.2, 0.0, 0.05, 0.0, 0.0, -0.1];
    for k in 0..6 {
        assert!(
            (qd[k] - want[k]).abs() < 1e-12,
            "q̇[{k}] = {} at t = 0",
            qd[k]
        );
    }
    let period = 2.0 * std::f64::consts::PI / 0.1;
    table.eval_all(period, &mut q, &mut qd);
    assert!((q[0] - q0[0]).abs() < 1e-9 && (q[1] - q0[1]).abs() < 1e-9);
    assert!((q[2] - (q0[2] + 0.05 * period)).abs() < 1e-9);
}
