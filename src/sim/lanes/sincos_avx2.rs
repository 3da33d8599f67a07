//! libm's `sincos` on four lanes in AVX2, for lanes some of which lie outside ±π/4: each lane
//! takes the path libm takes for it, with libm's operations in libm's order (libm 0.2
//! `sincos.rs`, `rem_pio2.rs`, `k_sin.rs`, `k_cos.rs`, from FreeBSD's msun), so the bits are
//! libm's:
//! - `|x| < 2⁻²⁷·√2`: `(x, 1)`;
//! - `|x| ≤ π/4`: the kernels `k_sin(x, 0, 0)`, `k_cos(x, 0)`;
//! - otherwise `rem_pio2`'s reduction by `n·π/2`: `r = x − n·pio2_1`, `w = n·pio2_1t`,
//!   `y₀ = r − w`, `y₁ = (r − y₀) − w`, with `n = ±1 … ±4` on its fixed-multiple branches
//!   (`|x| ≤ 9π/4` away from the multiples of π/2 that it sends to `medium`; their `x + a` is this
//!   `x − (−a)`) and `n = rint(2x/π)` in `medium` (`|x| < 2²⁰·π/2`) when its first round
//!   suffices; then `k_sin(y₀, y₁, 1)`, `k_cos(y₀, y₁)` and the quadrant's swap and signs.
//!
//! Lanes that libm sends further (a second round of `medium`, huge, infinite, NaN) take libm
//! itself. Written with intrinsics: as plain lane-wise arrays (like the rest of [`super`]) LLVM
//! compiled it lane by lane, at more instructions than four calls of libm. No FMA: every
//! multiply and add is its own instruction, as in libm.

use super::{C, F64x4, LANES, S};
use std::arch::x86_64::*;

/// `rem_pio2`'s constants.
const TO_INT: f64 = 1.5 / f64::EPSILON;
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);

#[target_feature(enable = "avx2")]
#[inline]
fn splat(v: f64) -> __m256d {
    _mm256_set1_pd(v)
}

/// A kernel's six coefficients, each in every lane.
#[target_feature(enable = "avx2")]
#[inline]
fn coefficients(bits: &[u64; 6]) -> [__m256d; 6] {
    let mut c = [splat(0.0); 6];
    for (c, &b) in c.iter_mut().zip(bits) {
        *c = splat(f64::from_bits(b));
    }
    c
}

/// 1.0 where the mask `m` is set, else 0.0.
#[target_feature(enable = "avx2")]
#[inline]
fn unit(m: __m256i) -> __m256d {
    _mm256_and_pd(_mm256_castsi256_pd(m), splat(1.0))
}

/// The mask of `ix > c`, lane by lane (`ix` < 2³¹, so the signed compare is exact).
#[target_feature(enable = "avx2")]
#[inline]
fn gt(ix: __m256i, c: i64) -> __m256i {
    _mm256_cmpgt_epi64(ix, _mm256_set1_epi64x(c))
}

#[target_feature(enable = "avx2")]
#[inline]
fn eq(ix: __m256i, c: i64) -> __m256i {
    _mm256_cmpeq_epi64(ix, _mm256_set1_epi64x(c))
}

/// libm's `k_sin(x, 0, 0)`.
#[target_feature(enable = "avx2")]
#[inline]
fn k_sin(x: __m256d) -> __m256d {
    let [s1, s2, s3, s4, s5, s6] = coefficients(&S);
    let (z, r, v) = poly_sin(x, s2, s3, s4, s5, s6);
    // x + v * (S1 + z * r)
    _mm256_add_pd(x, _mm256_mul_pd(v, _mm256_add_pd(s1, _mm256_mul_pd(z, r))))
}

/// libm's `k_sin(x, y, 1)`.
#[target_feature(enable = "avx2")]
#[inline]
fn k_sin_tail(x: __m256d, y: __m256d) -> __m256d {
    let [s1, s2, s3, s4, s5, s6] = coefficients(&S);
    let (z, r, v) = poly_sin(x, s2, s3, s4, s5, s6);
    // x - ((z * (0.5 * y - v * r) - y) - v * S1)
    let half_y = _mm256_mul_pd(splat(0.5), y);
    let inner = _mm256_sub_pd(half_y, _mm256_mul_pd(v, r));
    let t = _mm256_sub_pd(_mm256_mul_pd(z, inner), y);
    _mm256_sub_pd(x, _mm256_sub_pd(t, _mm256_mul_pd(v, s1)))
}

/// `z = x²`, `r = S2 + z (S3 + z S4) + z w (S5 + z S6)` with `w = z²`, and `v = z x`.
#[target_feature(enable = "avx2")]
#[inline]
fn poly_sin(
    x: __m256d,
    s2: __m256d,
    s3: __m256d,
    s4: __m256d,
    s5: __m256d,
    s6: __m256d,
) -> (__m256d, __m256d, __m256d) {
    let z = _mm256_mul_pd(x, x);
    let w = _mm256_mul_pd(z, z);
    let a = _mm256_add_pd(
        s2,
        _mm256_mul_pd(z, _mm256_add_pd(s3, _mm256_mul_pd(z, s4))),
    );
    let b = _mm256_mul_pd(_mm256_mul_pd(z, w), _mm256_add_pd(s5, _mm256_mul_pd(z, s6)));
    (z, _mm256_add_pd(a, b), _mm256_mul_pd(z, x))
}

/// libm's `k_cos(x, y)`.
#[target_feature(enable = "avx2")]
#[inline]
fn k_cos(x: __m256d, y: __m256d) -> __m256d {
    let [c1, c2, c3, c4, c5, c6] = coefficients(&C);
    let one = splat(1.0);
    let z = _mm256_mul_pd(x, x);
    let w = _mm256_mul_pd(z, z);
    // z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
    let a = _mm256_mul_pd(
        z,
        _mm256_add_pd(
            c1,
            _mm256_mul_pd(z, _mm256_add_pd(c2, _mm256_mul_pd(z, c3))),
        ),
    );
    let b = _mm256_mul_pd(
        _mm256_mul_pd(w, w),
        _mm256_add_pd(
            c4,
            _mm256_mul_pd(z, _mm256_add_pd(c5, _mm256_mul_pd(z, c6))),
        ),
    );
    let r = _mm256_add_pd(a, b);
    let hz = _mm256_mul_pd(splat(0.5), z);
    let w = _mm256_sub_pd(one, hz);
    // w + (((1 - w) - hz) + (z * r - x * y))
    let tail = _mm256_sub_pd(_mm256_mul_pd(z, r), _mm256_mul_pd(x, y));
    _mm256_add_pd(
        w,
        _mm256_add_pd(_mm256_sub_pd(_mm256_sub_pd(one, w), hz), tail),
    )
}

/// `(sin x, cos x)` of four lanes, libm's bits (see the module's text).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn sincos(x: F64x4) -> (F64x4, F64x4) {
    // SAFETY: `F64x4` is four `f64`s aligned to 32 bytes.
    let xv = unsafe { _mm256_load_pd(x.0.as_ptr()) };
    let ix = _mm256_and_si256(
        _mm256_srli_epi64::<32>(_mm256_castpd_si256(xv)),
        _mm256_set1_epi64x(0x7fff_ffff),
    );
    let not_kernel = gt(ix, 0x3fe9_21fb);
    // What `rem_pio2` sends to `medium` although it is within 9π/4: |x| ≈ π/2 or π (the high
    // word's low 20 bits those of π/2), 3π/2, 2π.
    let near_pi = eq(_mm256_and_si256(ix, _mm256_set1_epi64x(0xfffff)), 0x921fb);
    let cancels = _mm256_or_si256(
        _mm256_andnot_si256(gt(ix, 0x400f_6a7a), near_pi),
        _mm256_or_si256(eq(ix, 0x4012_d97c), eq(ix, 0x4019_21fb)),
    );
    let beyond = _mm256_or_si256(cancels, gt(ix, 0x401c_463b));
    // n on the fixed-multiple branches: 1 + [|x| > ~3π/4] + [> ~5π/4] + [> ~7π/4], x's sign.
    let k = _mm256_add_pd(
        _mm256_add_pd(
            _mm256_add_pd(splat(1.0), unit(gt(ix, 0x4002_d97c))),
            unit(gt(ix, 0x400f_6a7a)),
        ),
        unit(gt(ix, 0x4015_fdbc)),
    );
    let by_k = _mm256_or_pd(k, _mm256_and_pd(xv, splat(-0.0)));
    // n in `medium`: rint(x · 2/π) by adding and taking away 1.5 · 2⁵².
    let rint = _mm256_sub_pd(
        _mm256_add_pd(_mm256_mul_pd(xv, splat(INV_PIO2)), splat(TO_INT)),
        splat(TO_INT),
    );
    let f_n = _mm256_blendv_pd(by_k, rint, _mm256_castsi256_pd(beyond));
    let f_n = _mm256_and_pd(f_n, _mm256_castsi256_pd(not_kernel));
    let r = _mm256_sub_pd(xv, _mm256_mul_pd(f_n, splat(PIO2_1)));
    let w = _mm256_mul_pd(f_n, splat(PIO2_1T));
    let y0 = _mm256_sub_pd(r, w);
    let y1 = _mm256_sub_pd(_mm256_sub_pd(r, y0), w);
    // On kernel lanes n = 0, so y₀ = x and y₁ = +0: `k_cos(x, 0)` as it is, but `k_sin` has a
    // formula of its own there (`iy = 0`).
    let s = _mm256_blendv_pd(
        k_sin(xv),
        k_sin_tail(y0, y1),
        _mm256_castsi256_pd(not_kernel),
    );
    let c = k_cos(y0, y1);
    // The quadrant n & 3, from the low bits of n + 1.5 · 2⁵² (exact; its unit is 1):
    // 0 → (s, c), 1 → (c, −s), 2 → (−s, −c), 3 → (−c, s).
    let q = _mm256_castpd_si256(_mm256_add_pd(f_n, splat(TO_INT)));
    let (one, two) = (_mm256_set1_epi64x(1), _mm256_set1_epi64x(2));
    let swap = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(q, one), one));
    let sign_s = _mm256_slli_epi64::<62>(_mm256_and_si256(q, two));
    let sign_c = _mm256_slli_epi64::<62>(_mm256_and_si256(_mm256_add_epi64(q, one), two));
    let sin = _mm256_xor_pd(_mm256_blendv_pd(s, c, swap), _mm256_castsi256_pd(sign_s));
    let cos = _mm256_xor_pd(_mm256_blendv_pd(c, s, swap), _mm256_castsi256_pd(sign_c));
    let tiny = _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(0x3e46_a09e), ix));
    let sin = _mm256_blendv_pd(sin, xv, tiny);
    let cos = _mm256_blendv_pd(cos, splat(1.0), tiny);
    // Lanes libm sends further: huge, infinite or NaN, or `medium` cancelled so far that it
    // takes a second round (y₀'s exponent more than 16 below x's).
    let medium = _mm256_and_si256(beyond, not_kernel);
    let ex = _mm256_srli_epi64::<20>(ix);
    let ey = _mm256_and_si256(
        _mm256_srli_epi64::<52>(_mm256_castpd_si256(y0)),
        _mm256_set1_epi64x(0x7ff),
    );
    let again = _mm256_cmpgt_epi64(ex, _mm256_add_epi64(ey, _mm256_set1_epi64x(16)));
    let elsewhere = _mm256_or_si256(gt(ix, 0x4139_21fa), _mm256_and_si256(medium, again));
    let (mut s_out, mut c_out) = (F64x4::default(), F64x4::default());
    // SAFETY: as above.
    unsafe {
        _mm256_store_pd(s_out.0.as_mut_ptr(), sin);
        _mm256_store_pd(c_out.0.as_mut_ptr(), cos);
    }
    let libm_lanes = _mm256_movemask_pd(_mm256_castsi256_pd(elsewhere));
    if libm_lanes != 0 {
        for l in 0..LANES {
            if libm_lanes & (1 << l) != 0 {
                (s_out.0[l], c_out.0[l]) = libm::sincos(x.0[l]);
            }
        }
    }
    (s_out, c_out)
}
