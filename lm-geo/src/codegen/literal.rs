//! Real literals with 17 significant digits, `{:.16E}` written faster:
//! code generation writes six per situation, and core's exact-mode float
//! formatting (~900 instructions a number) was a tenth of a 1,000-situation
//! translation.
//!
//! For 1e-6 ≤ |x| < 1e17 the digits are computed exactly in 128-bit
//! integers: x = m·2^e, and m·10^k·2^e (k = 16 − ⌊log10 |x|⌋ ≤ 22, so
//! m·10^k < 2^53·10^22 < 2^127) rounded half to even, as core rounds.
//! Zero is written directly, other values go to core's formatter. The output is the same
//! text byte for byte (the tests compare with `format!("{:.16E}")`).

use lm::math::Real;
use std::fmt::Write;

const TEN16: u128 = 10_000_000_000_000_000;
const TEN17: u128 = 100_000_000_000_000_000;

/// 10^0 ..= 10^22.
const POW10: [u128; 23] = {
    let mut p = [1u128; 23];
    let mut i = 1;
    while i < 23 {
        p[i] = p[i - 1] * 10;
        i += 1;
    }
    p
};

/// `format!("{:.16E}", x)`, appended to `out`.
pub fn push_e17(out: &mut String, x: Real) {
    let a = x.abs();
    if a == 0.0 {
        // Solved transforms are full of zeros.
        out.push_str(if x.is_sign_negative() {
            "-0.0000000000000000E0"
        } else {
            "0.0000000000000000E0"
        });
        return;
    }
    if !(1e-6..1e17).contains(&a) {
        // Writing into a String cannot fail.
        let _ = write!(out, "{:.16E}", x);
        return;
    }
    let bits = a.to_bits();
    let exp_bits = ((bits >> 52) & 0x7ff) as i32;
    // |x| ≥ 1e-6 is a normal number: the implicit bit is there.
    let m = u128::from((bits & ((1u64 << 52) - 1)) | (1u64 << 52));
    let e = exp_bits - 1075;
    // ⌊log10 |x|⌋, off by at most one near a power of ten: corrected below.
    let mut dec = a.log10().floor() as i32;
    let (digits, dec) = loop {
        let k = 16 - dec;
        let Some((q, rest)) = scaled(m, e, k) else {
            let _ = write!(out, "{:.16E}", x);
            return;
        };
        if q >= TEN17 {
            dec += 1;
            continue;
        }
        if q < TEN16 {
            dec -= 1;
            continue;
        }
        let rounded = match rest {
            Rest::Below => q,
            Rest::Above => q + 1,
            Rest::Half => q + (q & 1),
        };
        break if rounded == TEN17 {
            (TEN16, dec + 1)
        } else {
            (rounded, dec)
        };
    };
    if x < 0.0 {
        out.push('-');
    }
    let mut buf = [0u8; 17];
    // Below 10^17 < 2^57: u64 arithmetic (u128 division is a library call).
    let mut d = digits as u64;
    for slot in buf.iter_mut().rev() {
        *slot = b'0' + (d % 10) as u8;
        d /= 10;
    }
    out.push(buf[0] as char);
    out.push('.');
    // The digits are ASCII.
    out.push_str(std::str::from_utf8(&buf[1..]).unwrap_or_default());
    // The exponent is in -6..=17: at most two digits.
    out.push('E');
    if dec < 0 {
        out.push('-');
    }
    let u = dec.unsigned_abs();
    if u >= 10 {
        out.push(char::from(b'0' + (u / 10) as u8));
    }
    out.push(char::from(b'0' + (u % 10) as u8));
}

/// What was cut off below the integer part.
enum Rest {
    Below,
    Half,
    Above,
}

/// ⌊m·2^e·10^k⌋ and how the rest compares with one half, or `None` when it
/// does not fit the 128-bit computation (k outside 0..=22).
fn scaled(m: u128, e: i32, k: i32) -> Option<(u128, Rest)> {
    if !(0..=22).contains(&k) {
        return None;
    }
    let n = m * POW10[k as usize];
    if e >= 0 {
        // An integer: |x| < 1e17 < 2^57 with m ≥ 2^52 gives e ≤ 4, and
        // |x| ≥ 2^52 gives ⌊log10 |x|⌋ ≥ 15, so k ≤ 1 and n < 2^57: the
        // shift cannot overflow.
        return Some((n << e as u32, Rest::Below));
    }
    let s = (-e) as u32;
    if s >= 128 {
        return None;
    }
    let q = n >> s;
    let r = n & ((1u128 << s) - 1);
    let half = 1u128 << (s - 1);
    let rest = match r.cmp(&half) {
        std::cmp::Ordering::Less => Rest::Below,
        std::cmp::Ordering::Equal => Rest::Half,
        std::cmp::Ordering::Greater => Rest::Above,
    };
    Some((q, rest))
}

#[cfg(test)]
mod tests {
    use super::push_e17;
    use proptest::prelude::*;

    fn e17(x: f64) -> String {
        let mut s = String::new();
        push_e17(&mut s, x);
        s
    }

    #[test]
    fn same_text_as_core_on_chosen_values() {
        for x in [
            1.0,
            -1.0,
            0.1,
            0.5,
            2.5,
            450.0,
            1e-6,
            f64::from_bits(1e-6f64.to_bits() - 1), // just below the fast range
            1e16,
            9.999_999_999_999_998e16,
            1_234_567_890_123_456.2, // …456.25: a tie at the 17th digit, half to even
            1_234_567_890_123_456.8, // …456.75
            std::f64::consts::PI,
            -8.485_281_374_238_571,
            121.514_718_625_761_43,
            0.0,
            -0.0,
            1e-300,
            1e300,
        ] {
            assert_eq!(e17(x), format!("{:.16E}", x), "{x:e}");
        }
    }

    proptest! {
        #[test]
        fn same_text_as_core(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            prop_assume!(x.is_finite());
            prop_assert_eq!(e17(x), format!("{:.16E}", x));
        }

        #[test]
        fn same_text_as_core_in_the_fast_range(mant in 1.0f64..10.0, exp in -6i32..17, neg: bool) {
            let x = mant * 10f64.powi(exp) * if neg { -1.0 } else { 1.0 };
            prop_assert_eq!(e17(x), format!("{:.16E}", x));
        }

        #[test]
        fn same_text_as_core_near_powers_of_ten(exp in -6i32..17, ulps in -3i64..4) {
            let p = 10f64.powi(exp);
            let x = f64::from_bits((p.to_bits() as i64 + ulps) as u64);
            prop_assert_eq!(e17(x), format!("{:.16E}", x));
        }
    }
}
