//! Fixed four-decimal formatting of the legacy files, without going through `format!` for
//! every value: a million-point `.ref` has six million numbers.

use std::io::Write as _;

/// Magnitudes below this take the fast path: `|x|·10⁴ < 10¹²` is computed with an absolute
/// error below 1.2·10⁻⁴, far inside the ±10⁻³ band around ties that goes to `format!`.
const FAST_PATH_LIMIT: f64 = 1e8;
/// Scaled values whose fraction is this close to ½ might round either way: `format!` decides.
const TIE_BAND: f64 = 1e-3;

/// Appends `value` with exactly four decimals, byte for byte what `format!("{value:.4}")`
/// gives: exact decimal rounding with ties to even, and a `-` on every negative value, so
/// `-0.0` and `-0.00001` both print `-0.0000` (C's `printf("%.4f")` does the same) and read back
/// as negative zero, which prints the same again.
pub(crate) fn push_fixed4(out: &mut Vec<u8>, value: f64) {
    let magnitude = value.abs();
    if magnitude < FAST_PATH_LIMIT {
        let scaled = magnitude * 1e4;
        let fraction = scaled - scaled.floor();
        if (fraction - 0.5).abs() > TIE_BAND {
            if value.is_sign_negative() {
                out.push(b'-');
            }
            // In range: scaled < 10¹² fits a u64 exactly.
            let units = scaled.round() as u64;
            push_integer(out, units / 10_000);
            let fraction = units % 10_000;
            out.extend_from_slice(&[
                b'.',
                b'0' + (fraction / 1000) as u8,
                b'0' + (fraction / 100 % 10) as u8,
                b'0' + (fraction / 10 % 10) as u8,
                b'0' + (fraction % 10) as u8,
            ]);
            return;
        }
    }
    // Writing to a Vec cannot fail.
    let _ = write!(out, "{value:.4}");
}

fn push_integer(out: &mut Vec<u8>, mut n: u64) {
    let mut digits = [0u8; 20];
    let mut start = digits.len();
    loop {
        start -= 1;
        digits[start] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[start..]);
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn fast(value: f64) -> String {
        let mut out = Vec::new();
        push_fixed4(&mut out, value);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn matches_format_on_edge_cases() {
        let cases = [
            0.0,
            -0.0,
            0.00005,
            -0.00005,
            0.00004999,
            0.03125,
            -0.03125,
            0.5,
            2.5,
            1.00005,
            0.0573,
            -0.0573,
            1495.0,
            99999999.99995,
            1e8,
            -1e8,
            1e12,
            1e300,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            0.99995,
            9.99995,
            65.28,
            -65.5,
            123.45675,
        ];
        for v in cases {
            assert_eq!(fast(v), format!("{v:.4}"), "{v:e}");
        }
    }

    #[test]
    fn negative_zero_prints_signed_and_round_trips() {
        assert_eq!(fast(-0.0), "-0.0000");
        assert_eq!(fast(-0.00001), "-0.0000");
        let back: f64 = "-0.0000".parse().unwrap();
        assert!(back.is_sign_negative());
        assert_eq!(fast(back), "-0.0000");
    }

    #[test]
    fn matches_format_on_random_values() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        for _ in 0..300_000 {
            let scale = 10f64.powi(rng.random_range(-6..10));
            let v = rng.random_range(-1.0..1.0) * scale;
            assert_eq!(fast(v), format!("{v:.4}"), "{v:e}");
        }
    }

    #[test]
    fn matches_format_on_values_read_from_four_decimal_text() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..300_000 {
            let units: i64 = rng.random_range(-4_000_000..4_000_000);
            let text = format!("{:.4}", units as f64 / 1e4);
            let v: f64 = text.parse().unwrap();
            assert_eq!(fast(v), text);
        }
    }
}
