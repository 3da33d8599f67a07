//! `f64` → the bytes of its `Display` text (`format!("{v}")`), fast.
//!
//! `trajectory.csv` has always been written with `Display`: the shortest decimal that reads back
//! to the same `f64`, laid out without an exponent (`1`, `0.0000001`, `1000000000000000000000`).
//! std finds those digits with Grisu (Dragon4 as fallback) and goes through `core::fmt`; `ryu`
//! finds the same digits several times faster (both pick the shortest decimal that reads back, and
//! of those the closest to `v`) but prints them in its own layout (`1.0`, `1e-7`, `1e21`). The two
//! differ only when `v` lies exactly halfway between the two closest shortest decimals: std then
//! rounds the last digit up (`4036848682797.5313`), ryu to even (`…5312`). Such a tie needs `v`'s
//! exact decimal expansion to be short ([`may_tie`]); those few values go through std, every other
//! one through ryu, its digits laid out as `Display` does. So the CSV keeps its bytes
//! (`tests/decimal.rs` compares with `format!` on millions of values, ties included, and the
//! golden CSV digests pin whole files).

/// Append `Display`'s text of `v` to `out`.
pub fn push_f64(out: &mut Vec<u8>, v: f64) {
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    if may_tie(v) {
        use std::io::Write as _;
        // Writing into a Vec cannot fail.
        let _ = write!(out, "{v}");
        return;
    }
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(v).as_bytes();
    // ryu writes 1e-5 ≤ |v| < 1e16 without an exponent and as Display does, except that a whole
    // number ends in ".0" (`1.0`, `-0.0`, `12340000000.0`): the common case, taken as it is.
    if !text.contains(&b'e') {
        out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
        return;
    }
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    // ryu's text is `MANTISSA[eEXP]`, the mantissa `INT[.FRAC]`.
    let (mantissa, exp) = match text.iter().position(|&c| c == b'e') {
        Some(at) => (&text[..at], parse_exp(&text[at + 1..])),
        None => (text, 0),
    };
    let (int, frac) = match mantissa.iter().position(|&c| c == b'.') {
        Some(at) => (&mantissa[..at], &mantissa[at + 1..]),
        None => (mantissa, &[][..]),
    };
    // The significant digits D and the point's place p: |v| = 0.D × 10^p.
    let mut digits = [0u8; 40];
    let mut n = 0;
    let mut point = int.len() as i32 + exp;
    for &c in int.iter().chain(frac) {
        if n == 0 && c == b'0' {
            point -= 1;
            continue;
        }
        if n < digits.len() {
            digits[n] = c;
            n += 1;
        }
    }
    while n > 0 && digits[n - 1] == b'0' {
        n -= 1;
    }
    if negative {
        out.push(b'-');
    }
    let digits = &digits[..n];
    if digits.is_empty() {
        out.push(b'0');
    } else if point <= 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', point.unsigned_abs() as usize));
        out.extend_from_slice(digits);
    } else if point as usize >= n {
        out.extend_from_slice(digits);
        out.extend(std::iter::repeat_n(b'0', point as usize - n));
    } else {
        let (a, b) = digits.split_at(point as usize);
        out.extend_from_slice(a);
        out.push(b'.');
        out.extend_from_slice(b);
    }
}

/// Whether `v` (finite) could lie exactly halfway between two shortest decimals. A tie at n
/// digits makes `v`'s exact decimal n + 1 digits long, and ties only decide the last of 16–17
/// digits (a shorter decimal's halfway points are farther apart than `v`'s rounding interval),
/// so `v` would have at most 18 significant digits. With `v = m·2^e`, m odd: for e < 0 that
/// decimal is m·5^(−e) (odd, so no trailing zeros), at least 19 digits once −e ≥ 26
/// (5^26 > 10^18). So only e > −26 can tie: |v| ≥ 2^−25 with a mantissa ending in many zero
/// bits, or |v| ≳ 10^8. Simulation values are rarely either.
fn may_tie(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), biased - 1075)
    };
    m != 0 && e + m.trailing_zeros() as i32 > -26
}

/// ryu's exponent text (`-7`, `21`) as a number.
fn parse_exp(text: &[u8]) -> i32 {
    let (sign, digits) = match text.split_first() {
        Some((b'-', rest)) => (-1, rest),
        Some((b'+', rest)) => (1, rest),
        _ => (1, text),
    };
    sign * digits
        .iter()
        .fold(0i32, |acc, &d| acc * 10 + i32::from(d - b'0'))
}

#[cfg(test)]
mod tests {
    use super::push_f64;

    fn text(v: f64) -> String {
        let mut out = Vec::new();
        push_f64(&mut out, v);
        String::from_utf8(out).unwrap_or_default()
    }

    #[test]
    fn layouts_match_display() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1e-7,
            1.5e-7,
            1e21,
            1.2345e22,
            123456.0,
            0.001234,
            1e16,
            1e15,
            12.34,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.1 + 0.2,
        ] {
            assert_eq!(text(v), format!("{v}"), "{v:e}");
        }
    }
}
