//! `f64` to text as Rust's `Display` (`{}`) writes it, at a fraction of its cost: the
//! shortest decimal digits that read back to the same float come from `zmij` (Schubfach),
//! and are laid out here as `Display` lays out its own (Grisu/Dragon) shortest digits:
//! positional, never an exponent, no `.0` on integral values, `-` on every negative value
//! including `-0`. Both algorithms give the shortest digit string that rounds back to the
//! value, the closest one to it when several are that short; they differ only where two are
//! equally close (the value lies exactly halfway: `2116757374918878.25` is `…878.3` for
//! `Display`, `…878.2` for zmij). The value then has a short exact decimal expansion (at most
//! 18 digits); every value that may have one ([`may_tie`]) is written by `Display` itself. The
//! tests compare the text with `format!("{v}")` over random floats of every kind.

use std::fmt::Write as _;

/// The significant digits of a finite float other than zero and where its decimal point
/// goes: the value is `sign 0.digits × 10^point`.
struct Shortest<'a> {
    negative: bool,
    digits: &'a str,
    point: i32,
}

/// Append `v` to `text` exactly as `write!(text, "{v}")` would.
pub fn push_f64(text: &mut String, v: f64) {
    if !v.is_finite() || may_tie(v) {
        let _ = write!(text, "{v}");
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let shortest = buffer.format_finite(v);
    if !shortest.as_bytes().contains(&b'e') {
        // Positional already (`1234.5`, `0.001234`, `12340000000.0`, `-0.0`): `Display`
        // writes the same digits without the `.0` of integral values.
        text.push_str(shortest.strip_suffix(".0").unwrap_or(shortest));
        return;
    }
    let mut digits = [0u8; DIGITS_CAPACITY];
    match parse(shortest, &mut digits) {
        Some(value) => lay_out(text, &value),
        // Never for zmij's `[-]d[.ddd]e±x`: `Display` itself otherwise.
        None => {
            let _ = write!(text, "{v}");
        }
    }
}

/// Whether `v` may lie halfway between two shortest candidates, so that zmij and `Display`
/// may pick different ones. A non-integral double is `m 2^-k` with `m` odd, whose exact
/// expansion `m 5^k 10^-k` has at least as many significant digits as `5^k`; a tie needs it
/// to end one digit after the shortest digits (at most 17), so at most 18 digits: `k <= 25`
/// (`5^26 > 10^18`). Such values (`0.5`, `1.75`, `2116757374918878.25`, a fraction of few
/// bits) are written by `Display` itself.
fn may_tie(v: f64) -> bool {
    let bits = v.to_bits();
    let fraction = bits & ((1 << 52) - 1);
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let (mantissa, exponent) = match biased {
        0 => (fraction, -1074),
        _ => (fraction | (1 << 52), biased - 1075),
    };
    // v = odd 2^-k.
    let k = -(exponent + mantissa.trailing_zeros() as i32);
    mantissa != 0 && (1..=MAX_TIE_FRACTION_BITS).contains(&k)
}

/// The most fractional bits of a double that may lie halfway between two shortest
/// candidates ([`may_tie`]).
const MAX_TIE_FRACTION_BITS: i32 = 25;

/// Room for the digits of zmij's longest text (its buffer holds 24 bytes).
const DIGITS_CAPACITY: usize = 32;

/// Read zmij's text (`[-]int[.frac][e±exp]`, positional or exponential) into its significant
/// digits (copied into `digits`, leading and trailing zeros dropped) and decimal point;
/// `None` for a text of another form or a zero.
fn parse<'d>(text: &str, digits: &'d mut [u8; DIGITS_CAPACITY]) -> Option<Shortest<'d>> {
    let (negative, unsigned) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (mantissa, exponent) = match unsigned.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().ok()?),
        None => (unsigned, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let all = int.len() + frac.len();
    let joined = digits.get_mut(..all)?;
    joined[..int.len()].copy_from_slice(int.as_bytes());
    joined[int.len()..].copy_from_slice(frac.as_bytes());
    if !joined.iter().all(u8::is_ascii_digit) {
        return None;
    }
    let lead = joined.iter().take_while(|&&d| d == b'0').count();
    if lead == all {
        // A zero: zmij writes it positionally (`0.0`), never here.
        return None;
    }
    let trail = joined[lead..]
        .iter()
        .rev()
        .take_while(|&&d| d == b'0')
        .count();
    let point = i32::try_from(int.len()).ok()? + exponent - i32::try_from(lead).ok()?;
    Some(Shortest {
        negative,
        digits: std::str::from_utf8(&joined[lead..all - trail]).ok()?,
        point,
    })
}

/// Write `value` as `Display` does (`core::num::flt2dec::digits_to_dec_str` without
/// fractional digits asked for): `0.000ddd`, `dd.ddd` or `ddd000`.
fn lay_out(text: &mut String, value: &Shortest<'_>) {
    if value.negative {
        text.push('-');
    }
    let digits = value.digits;
    let zeros = |text: &mut String, n: usize| text.extend(std::iter::repeat_n('0', n));
    match usize::try_from(value.point) {
        Err(_) | Ok(0) => {
            text.push_str("0.");
            zeros(text, value.point.unsigned_abs() as usize);
            text.push_str(digits);
        }
        Ok(p) if p < digits.len() => {
            text.push_str(&digits[..p]);
            text.push('.');
            text.push_str(&digits[p..]);
        }
        Ok(p) => {
            text.push_str(digits);
            zeros(text, p - digits.len());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::push_f64;
    use proptest::prelude::*;

    /// `push_f64`'s text and `Display`'s for `v` (also appended after existing text).
    fn check(v: f64) -> Result<(), TestCaseError> {
        let mut text = String::from("a,");
        push_f64(&mut text, v);
        prop_assert_eq!(text, format!("a,{v}"), "bits {:#018x}", v.to_bits());
        Ok(())
    }

    /// The edges of the layouts (zmij's switch to exponent form at 1e-5 and 1e16, zeros,
    /// the smallest subnormal, the largest float) and each power of ten with its neighbours.
    #[test]
    fn edge_values_are_written_as_display_writes_them() {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.3,
            1e-5,
            1e-6,
            1e-7,
            1e15,
            1e16,
            1e17,
            123456789012345680.0,
            // Exactly halfway between two shortest candidates (found by the tests below).
            2116757374918878.0 + 0.25,
            -1285214157359116.0 - 0.25,
            -695734072300997.0 - 0.25,
            64.0 + 2f64.powi(-15),
            9007199254740993.0,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for e in -324..=308 {
            let p: f64 = format!("1e{e}").parse().expect("a power of ten");
            for bits in [p.to_bits().saturating_sub(1), p.to_bits(), p.to_bits() + 1] {
                values.push(f64::from_bits(bits));
                values.push(-f64::from_bits(bits));
            }
        }
        for v in values {
            check(v).expect("the same text as Display");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// Any bit pattern: every exponent, subnormals, NaNs and infinities.
        #[test]
        fn any_bit_pattern_is_written_as_display_writes_it(bits in any::<u64>()) {
            check(f64::from_bits(bits))?;
        }

        /// Proptest's float classes (normal, subnormal, zero, infinite, NaN, both signs).
        #[test]
        fn any_float_class_is_written_as_display_writes_it(v in proptest::num::f64::ANY) {
            check(v)?;
        }

        /// Integral values, where `Display` writes no `.0`.
        #[test]
        fn integers_are_written_as_display_writes_them(i in any::<i64>(), shift in 0u32..64) {
            check((i >> shift) as f64)?;
        }

        /// Dyadic rationals `a 2^-k` with `a` odd and of any bit length: the values whose
        /// exact expansion is short enough to lie halfway between two shortest candidates.
        #[test]
        fn short_dyadic_values_are_written_as_display_writes_them(
            a in any::<u64>(), bits in 1u32..54, k in -80i32..80,
        ) {
            let odd = (a >> (64 - bits)) | 1;
            check(odd as f64 * 2f64.powi(-k))?;
        }

        /// The magnitudes of a profile: angles, torques, forces, times.
        #[test]
        fn profile_magnitudes_are_written_as_display_writes_them(v in -1e4f64..1e4, e in -20i32..20) {
            check(v)?;
            check(v * 10f64.powi(e))?;
        }
    }
}
