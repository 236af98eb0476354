//! Fixed-point decimal text of an `f64`, byte for byte as `format!("{x:.N$}")`
//! writes it, for the CSV of every sample.
//!
//! std formats a fixed number of decimals through an arbitrary-precision
//! path (Grisu with a Dragon fallback); over the ≈ 2.1 million numbers (17 MB of CSV) of a
//! `smartjoint thesis` run that was ≈ 4 % of its CPU (BENCHMARKS-HISTORY.md). Here |x|·10^N is
//! rounded to the nearest integer exactly, in 128-bit integer arithmetic
//! on x's mantissa and exponent, and its digits are written directly. The
//! cases that would need more care — an exact tie (std rounds it to even),
//! |x| ≥ 10^12, NaN and ±∞ — are left to std, so the text is always std's.

use std::io::Write;

/// Most decimals [`push_fixed`] writes itself: below 10^12, |x|·10^6 < 10^18
/// still fits a `u64`.
const MAX_DECIMALS: usize = 6;

/// Appends `x` with `decimals` digits after the point (none and no point for
/// 0), exactly as `write!(out, "{x:.decimals$}")` would.
pub(crate) fn push_fixed(out: &mut Vec<u8>, x: f64, decimals: usize) {
    let scale = (decimals <= MAX_DECIMALS).then(|| 10u64.pow(decimals as u32));
    match scale.and_then(|s| scaled_round(x, s).map(|n| (n, s))) {
        Some((n, scale)) => {
            // std writes the sign of every negative x, −0 and values that round to 0 included.
            if x.is_sign_negative() {
                out.push(b'-');
            }
            push_digits(out, n / scale, 1);
            if decimals > 0 {
                out.push(b'.');
                push_digits(out, n % scale, decimals);
            }
        }
        None => {
            // Writing to a Vec cannot fail.
            let _ = write!(out, "{x:.decimals$}");
        }
    }
}

/// |x|·`scale` rounded to the nearest integer, exactly; `None` on an exact
/// tie, for |x| ≥ 10^12 and for NaN and ±∞.
fn scaled_round(x: f64, scale: u64) -> Option<u64> {
    let a = x.abs();
    // NaN and ±∞ are not finite; 10^12 keeps |x|·10^6 within a u64.
    if !a.is_finite() || a >= 1e12 {
        return None;
    }
    let bits = a.to_bits();
    let biased = (bits >> 52) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    // a = m · 2^e exactly (subnormals have no implicit bit).
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    let product = u128::from(m) * u128::from(scale);
    // Below 10^12 < 2^52 the exponent is negative; anything else is std's.
    let shift = u32::try_from(-e).ok().filter(|&s| s > 0)?;
    if shift >= 128 {
        // a·scale < 2^73 · 2^−128: far below ½, and not a tie.
        return Some(0);
    }
    let quotient = product >> shift;
    let remainder = product & ((1u128 << shift) - 1);
    let half = 1u128 << (shift - 1);
    let rounded = match remainder.cmp(&half) {
        std::cmp::Ordering::Less => quotient,
        std::cmp::Ordering::Greater => quotient + 1,
        std::cmp::Ordering::Equal => return None,
    };
    u64::try_from(rounded).ok()
}

/// Appends `v` in decimal with at least `min_digits` digits (zero-padded).
fn push_digits(out: &mut Vec<u8>, mut v: u64, min_digits: usize) {
    let mut buf = [b'0'; 20];
    let mut start = buf.len();
    while v > 0 || buf.len() - start < min_digits {
        start -= 1;
        buf[start] = b'0' + (v % 10) as u8;
        v /= 10;
    }
    out.extend_from_slice(&buf[start..]);
}

#[cfg(test)]
mod tests {
    use super::push_fixed;
    use proptest::prelude::*;

    fn ours(x: f64, decimals: usize) -> String {
        let mut out = Vec::new();
        push_fixed(&mut out, x, decimals);
        String::from_utf8(out).expect("ASCII")
    }

    #[test]
    fn matches_std_on_the_edge_cases() {
        let cases = [
            0.0,
            -0.0,
            -1e-4,
            0.0625,
            -0.0625,
            0.125,
            2.5,
            5e-4,
            1.5e-3,
            0.9995,
            999.9995,
            1e-300,
            -5e-324,
            f64::MIN_POSITIVE,
            1e12,
            -1e12,
            999_999_999_999.9,
            123_456.789_012_5,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
        ];
        for x in cases {
            for d in 0..=8 {
                assert_eq!(ours(x, d), format!("{x:.d$}"), "{x:e} with {d} decimals");
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// Any bit pattern: NaNs, infinities, subnormals, huge and tiny values.
        #[test]
        fn matches_std_for_any_f64(bits in any::<u64>(), d in 0usize..=7) {
            let x = f64::from_bits(bits);
            prop_assert_eq!(ours(x, d), format!("{x:.d$}"));
        }

        /// The magnitudes a run writes, densely (angles, currents, temperatures).
        #[test]
        fn matches_std_for_run_values(x in -1000.0f64..1000.0, d in 0usize..=6) {
            prop_assert_eq!(ours(x, d), format!("{x:.d$}"));
        }

        /// Values a hair from a rounding boundary of the last decimal.
        #[test]
        fn matches_std_next_to_half_a_unit(k in -10_000_000i64..10_000_000, d in 1usize..=6, ulps in -3i64..=3) {
            let boundary = (k as f64 + 0.5) / 10f64.powi(d as i32);
            let x = f64::from_bits((boundary.to_bits() as i64 + ulps) as u64);
            prop_assert_eq!(ours(x, d), format!("{x:.d$}"));
        }
    }
}
