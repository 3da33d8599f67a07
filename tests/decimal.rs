//! `decimal::push_f64` writes exactly `format!("{v}")` (what trajectory.csv was always written with).

use containment::decimal::push_f64;
use rand_core::{RngCore, SeedableRng};

fn check(v: f64, out: &mut Vec<u8>) {
    out.clear();
    push_f64(out, v);
    assert_eq!(
        std::str::from_utf8(out).ok(),
        Some(format!("{v}").as_str()),
        "bits {:#018x}",
        v.to_bits()
    );
}

#[test]
fn random_bit_patterns_match_display() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5eed_dec1);
    let mut out = Vec::new();
    for _ in 0..2_000_000 {
        check(f64::from_bits(rng.next_u64()), &mut out);
    }
}

#[test]
fn simulation_sized_values_match_display() {
    // The CSV's values: times on the 1 ms grid, states and errors of order 1e-12 … 1e3, norms,
    // and their sums and products (values whose shortest decimal has 1 … 17 digits).
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let mut out = Vec::new();
    let unit = |r: u64| (r >> 11) as f64 / (1u64 << 53) as f64;
    for k in 0..1_000_000u64 {
        check(k as f64 * 0.001, &mut out);
        let scale = 10f64.powi((rng.next_u64() % 30) as i32 - 15);
        let v = (unit(rng.next_u64()) - 0.5) * scale;
        check(v, &mut out);
        check(v * 3.0 + 0.1, &mut out);
        check((rng.next_u64() % 100_000) as f64 / 1000.0, &mut out);
    }
}

#[test]
fn edges_match_display() {
    let mut out = Vec::new();
    for v in [
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        1e15,
        1e16,
        1e17,
        9007199254740993.0,
        1e21,
        1e22,
        1e-5,
        1e-6,
        1e-7,
        0.1 + 0.2,
        2.0 / 3.0,
        f64::NAN,
        -f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        check(v, &mut out);
    }
    for e in -324..=308 {
        check(10f64.powi(e), &mut out);
        check(-1.5 * 10f64.powi(e), &mut out);
    }
}

#[test]
fn halfway_cases_round_as_display_does() {
    // Exactly halfway between two 17-digit decimals: std rounds up, ryu to even.
    let mut out = Vec::new();
    for bits in [0xc3190cf9c912aac1u64, 0x428d5f3774396c40] {
        check(f64::from_bits(bits), &mut out);
    }
    // Large values and short mantissas, where such ties live.
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    for _ in 0..500_000 {
        let m = rng.next_u64() >> (11 + rng.next_u64() % 40);
        let e = (rng.next_u64() % 120) as i32 - 60;
        check(m as f64 * 2f64.powi(e), &mut out);
    }
}
