//! Numbers for arithmetic written once and run on one follower (`f64`) or on four at a time
//! ([`F64x4`], one follower per lane).
//!
//! A model's hot path is written generically over [`Real`]; its scalar instance is the model, and
//! the four-lane instance evaluates four followers of that model with the same operations in the
//! same order in every lane. IEEE add, subtract, multiply, divide, negate and `abs` are exact per
//! lane (Rust never fuses a multiply and an add on its own), and sines and cosines are `libm`'s:
//! its own kernel polynomials on four lanes at once where every lane is within ±π/4, its argument
//! reduction and kernels on four lanes in AVX2 beyond (`sincos_avx2`), and `libm` itself lane by
//! lane for its rare paths or without AVX2. So a batch gives each follower the bits its scalar
//! evaluation gives, and the golden digests do not depend on the batching. The lanes are plain
//! arrays that the compiler vectorises (one AVX operation per `F64x4` operation where the caller
//! is compiled for AVX2, two SSE2 ones otherwise), with no crate or intrinsics between; only
//! `sincos_avx2` is written in intrinsics (as arrays, LLVM compiled it lane by lane).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Followers per batch.
pub const LANES: usize = 4;

/// Whether evaluating followers in batches runs faster than one at a time on this CPU. Measured
/// so on x86_64 with AVX2, where the batch's arithmetic is compiled for it (`cargo bench --bench
/// sim`: 596 → 520 ns per AUV follower-step at N = 1,000). With SSE2 alone the four-lane code
/// spills registers and ran slower (603 → 737 ns), and in wasm with SIMD128 it ran as fast as
/// one by one (860–894 vs 863–875 ns, 1,000 AUVs in headless Chromium, `web/bench-compare.mjs`),
/// so there the followers go one by one. The bits are the same either way.
pub fn batches_pay() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// What a model's generic hot path needs of a number.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// `|x|`.
    fn abs(self) -> Self;
    /// `(sin x, cos x)` by `libm`.
    fn sincos(self) -> (Self, Self);
    /// Whether `|x| < bound` in some lane (NaN is never below).
    fn any_abs_below(self, bound: f64) -> bool;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn any_abs_below(self, bound: f64) -> bool {
        self.abs() < bound
    }
}

/// Four `f64`s, one per follower of a batch.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; LANES]);

impl F64x4 {
    /// Lane `l` of each of `LANES` values.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F64x4 {
            type Output = Self;
            #[inline(always)]
            fn $f(self, rhs: Self) -> Self {
                let (a, b) = (self.0, rhs.0);
                Self([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F64x4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let a = self.0;
        Self([-a[0], -a[1], -a[2], -a[3]])
    }
}

impl Real for F64x4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self([v; LANES])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let a = self.0;
        Self([a[0].abs(), a[1].abs(), a[2].abs(), a[3].abs()])
    }
    /// When every lane is within ±π/4 (and not tiny), libm's own kernels for that range run on
    /// all four lanes at once, written as libm writes them (`k_sin(x, 0, 0)`, `k_cos(x, 0)` of
    /// libm 0.2, from FreeBSD's msun), so the bits are libm's. Otherwise, where the CPU has AVX2,
    /// [`sincos_avx2`], which also reduces the argument as libm does; elsewhere libm, lane by
    /// lane.
    #[inline(always)]
    fn sincos(self) -> (Self, Self) {
        if self.0.iter().all(|x| {
            let ix = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
            (0x3e46_a09e..=0x3fe9_21fb).contains(&ix)
        }) {
            return (k_sin(self), k_cos(self));
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { sincos_avx2::sincos(self) };
        }
        let [a, b, c, d] = self.0.map(libm::sincos);
        (Self([a.0, b.0, c.0, d.0]), Self([a.1, b.1, c.1, d.1]))
    }
    #[inline(always)]
    fn any_abs_below(self, bound: f64) -> bool {
        self.0.iter().any(|v| v.abs() < bound)
    }
}

// libm's kernel coefficients (libm 0.2 `k_sin.rs`, `k_cos.rs`), by their bits as libm's comments give them.
const S: [u64; 6] = [
    0xBFC5_5555_5555_5549,
    0x3F81_1111_1110_F8A6,
    0xBF2A_01A0_19C1_61D5,
    0x3EC7_1DE3_57B1_FE7D,
    0xBE5A_E5E6_8A2B_9CEB,
    0x3DE5_D93A_5ACF_D57C,
];
const C: [u64; 6] = [
    0x3FA5_5555_5555_554C,
    0xBF56_C16C_16C1_5177,
    0x3EFA_01A0_19CB_1590,
    0xBE92_7E4F_809C_52AD,
    0x3E21_EE9E_BDB4_B1C4,
    0xBDA8_FAE9_BE88_38D4,
];

/// libm's `k_sin(x, 0.0, 0)`: sin x for |x| ≤ π/4, its polynomial and its order of operations.
#[inline(always)]
fn k_sin(x: F64x4) -> F64x4 {
    let [s1, s2, s3, s4, s5, s6] = S.map(|b| F64x4::splat(f64::from_bits(b)));
    let z = x * x;
    let w = z * z;
    let r = s2 + z * (s3 + z * s4) + z * w * (s5 + z * s6);
    let v = z * x;
    x + v * (s1 + z * r)
}

/// libm's `k_cos(x, 0.0)`: cos x for |x| ≤ π/4, its polynomial and its order of operations.
#[inline(always)]
fn k_cos(x: F64x4) -> F64x4 {
    let [c1, c2, c3, c4, c5, c6] = C.map(|b| F64x4::splat(f64::from_bits(b)));
    let (y, half, one) = (F64x4::splat(0.0), F64x4::splat(0.5), F64x4::splat(1.0));
    let z = x * x;
    let w = z * z;
    let r = z * (c1 + z * (c2 + z * c3)) + w * w * (c4 + z * (c5 + z * c6));
    let hz = half * z;
    let w = one - hz;
    w + (((one - w) - hz) + (z * r - x * y))
}

#[cfg(target_arch = "x86_64")]
mod sincos_avx2;

/// `M x` for a 6×6 `M` stored by columns, summed as nalgebra's `Matrix6 * Vector6` sums
/// (`y = M₀ x₀`, then `y += Mⱼ xⱼ` column by column), so the bits match it.
#[inline(always)]
pub fn mat6_mul<S: Real>(m: &[[S; 6]; 6], x: &[S; 6]) -> [S; 6] {
    let mut y: [S; 6] = std::array::from_fn(|i| m[0][i] * x[0]);
    for j in 1..6 {
        for (yi, &mi) in y.iter_mut().zip(&m[j]) {
            *yi = mi * x[j] + *yi;
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, Vector6};

    /// Odd numbers across many magnitudes and signs, deterministic.
    fn numbers(seed: u64, n: usize) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let mant = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                mant * 10f64.powi(((s >> 3) % 9) as i32 - 4)
            })
            .collect()
    }

    #[test]
    fn mat6_mul_gives_nalgebras_bits() {
        for seed in 0..200 {
            let v = numbers(seed, 42);
            let m = Matrix6::from_column_slice(&v[..36]);
            let x = Vector6::from_column_slice(&v[36..]);
            let want = m * x;
            let cols: [[f64; 6]; 6] = std::array::from_fn(|j| std::array::from_fn(|i| m[(i, j)]));
            let got = mat6_mul(&cols, &[x[0], x[1], x[2], x[3], x[4], x[5]]);
            for i in 0..6 {
                assert_eq!(got[i].to_bits(), want[i].to_bits(), "seed {seed} row {i}");
            }
        }
    }

    #[test]
    fn every_lane_gets_the_scalar_bits() {
        let v = numbers(7, 4 * 400);
        for c in v.chunks_exact(16) {
            let a = F64x4::from_fn(|l| c[l]);
            let b = F64x4::from_fn(|l| c[4 + l]);
            let d = F64x4::from_fn(|l| c[8 + l]);
            let lanes = [a + b * d, a - b / d, -a * b, (a / b).abs() - d];
            for (l, _) in c[..4].iter().enumerate() {
                let (a, b, d) = (c[l], c[4 + l], c[8 + l]);
                let scalar = [a + b * d, a - b / d, -a * b, (a / b).abs() - d];
                for (x, s) in lanes.iter().zip(scalar) {
                    assert_eq!(x.0[l].to_bits(), s.to_bits());
                }
            }
            let (s, co) = a.sincos();
            for l in 0..4 {
                let (ss, cc) = libm::sincos(a.0[l]);
                assert_eq!(
                    (s.0[l].to_bits(), co.0[l].to_bits()),
                    (ss.to_bits(), cc.to_bits())
                );
            }
        }
        assert!(F64x4::from_fn(|l| [1.0, 0.5, f64::NAN, -0.001][l]).any_abs_below(0.01));
        assert!(!F64x4::from_fn(|l| [1.0, 0.5, f64::NAN, -0.1][l]).any_abs_below(0.01));
    }

    /// The four-lane sines and cosines give libm's bits for every argument: over ±π/4 densely, at
    /// its ends and next to the tiny-argument cut, past it on each of `rem_pio2`'s paths and their
    /// ends, and with lanes of different paths in one batch.
    #[test]
    fn sincos_lanes_give_libms_bits() {
        let quarter = std::f64::consts::FRAC_PI_4;
        let mut xs: Vec<f64> = numbers(11, 400_000)
            .iter()
            .map(|v| v * 1e-4 % quarter)
            .collect();
        xs.extend((0..200_000).map(|k| -quarter + 2.0 * quarter * k as f64 / 200_000.0));
        for edge in [quarter, 2f64.powi(-27) * std::f64::consts::SQRT_2] {
            let b = edge.to_bits();
            xs.extend((b - 2000..b + 2000).flat_map(|u| [f64::from_bits(u), -f64::from_bits(u)]));
        }
        xs.extend([
            0.0,
            -0.0,
            1e-300,
            0.8,
            1.0,
            3.0,
            -7.5,
            1e6,
            f64::NAN,
            f64::INFINITY,
        ]);
        xs.extend(numbers(12, 4000).iter().map(|v| v * 1e-2));
        // Past ±π/4, every path of `rem_pio2`: its fixed multiples, `medium` with one round and
        // with more (next to multiples of π/2), the ends of each branch, huge arguments.
        xs.extend(numbers(13, 200_000).iter().map(|v| v * 1e-4 * 20.0));
        xs.extend(numbers(14, 40_000).iter().map(|v| v * 1e-4 * 2e6));
        xs.extend((0..100_000).map(|k| -8.0 + 16.0 * k as f64 / 100_000.0));
        for k in 1..2000 {
            let b = (k as f64 * std::f64::consts::FRAC_PI_2).to_bits();
            xs.extend((b - 3..b + 3).flat_map(|u| [f64::from_bits(u), -f64::from_bits(u)]));
        }
        for hi in [
            0x3fe9_21fb_u64,
            0x4002_d97c,
            0x400f_6a7a,
            0x4012_d97c,
            0x4015_fdbc,
            0x4019_21fb,
            0x401c_463b,
            0x4139_21fb,
        ] {
            for b in [
                (hi << 32) - 7,
                hi << 32,
                (hi << 32) | 0x8000_0000,
                (hi << 32) | 0xffff_ffff,
            ] {
                for u in b - 3..b + 4 {
                    xs.extend([f64::from_bits(u), -f64::from_bits(u)]);
                }
            }
        }
        xs.extend([1e7, -3e9, 1e300, f64::NEG_INFINITY, 5e-324, -0.0, 0.3]);
        // The same numbers again in other company, so that lanes of different paths meet.
        let n = xs.len();
        let mixed: Vec<f64> = (0..n).map(|k| xs[(k * 7919) % n]).collect();
        xs.extend(mixed);
        for c in xs.chunks_exact(4) {
            let (s, co) = F64x4::from_fn(|l| c[l]).sincos();
            for (l, &x) in c.iter().enumerate() {
                let (ws, wc) = libm::sincos(x);
                assert_eq!(s.0[l].to_bits(), ws.to_bits(), "sin {x:e}");
                assert_eq!(co.0[l].to_bits(), wc.to_bits(), "cos {x:e}");
            }
        }
    }
}
