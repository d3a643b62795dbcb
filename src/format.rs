//! Number formatting shared by the CLI and the golden tables: hex floats, decimals from
//! digit strings, exact rationals.

/// The `f64` as a C99/Python hex float: `0x1.2bec333018867p-2`, `0x0p+0`, `inf`,
/// `-inf`, `nan`; subnormals as `0x0.<digits>p-1022`. Trailing zero hex digits are
/// dropped (`0x1p-2` is 0.25).
pub fn hex_float(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let sign = if x.is_sign_negative() { "-" } else { "" };
    let bits = x.to_bits();
    let exp_bits = ((bits >> 52) & 0x7ff) as i64;
    let frac = bits & ((1u64 << 52) - 1);
    if exp_bits == 0 && frac == 0 {
        return format!("{sign}0x0p+0");
    }
    let (lead, exp) = if exp_bits == 0 {
        (0, -1022)
    } else {
        (1, exp_bits - 1023)
    };
    let mut digits = format!("{frac:013x}");
    while digits.ends_with('0') {
        digits.pop();
    }
    let dot = if digits.is_empty() { "" } else { "." };
    let esign = if exp >= 0 { "+" } else { "-" };
    format!("{sign}0x{lead}{dot}{digits}p{esign}{}", exp.abs())
}

/// Formats `0.DIGITS x 10^exp` (the form MPFR returns): positional notation for
/// `-4 <= exp <= 21`, else scientific `d.ddde-N`. `digits` is non-empty ASCII.
pub fn decimal_from_digits(negative: bool, digits: &str, exp: i64) -> String {
    let sign = if negative { "-" } else { "" };
    let n = digits.len() as i64;
    if (-4..=21).contains(&exp) {
        if exp <= 0 {
            format!("{sign}0.{}{digits}", "0".repeat((-exp) as usize))
        } else if exp >= n {
            format!("{sign}{digits}{}", "0".repeat((exp - n) as usize))
        } else {
            let (a, b) = digits.split_at(exp as usize);
            format!("{sign}{a}.{b}")
        }
    } else {
        let (a, b) = digits.split_at(1);
        let dot = if b.is_empty() { "" } else { "." };
        format!("{sign}{a}{dot}{b}e{}", exp - 1)
    }
}

#[cfg(feature = "mpfr")]
mod rational {
    use super::decimal_from_digits;
    use rug::{Integer, Rational};

    /// `q` as an exact decimal when its denominator is `2^a 5^b` (trailing zeros
    /// removed), otherwise as the fraction `n/d`.
    pub fn exact_rational(q: &Rational) -> String {
        match terminating_digits(q) {
            Some((neg, digits, exp)) => decimal_from_digits(neg, &digits, exp),
            None => format!("{}/{}", q.numer(), q.denom()),
        }
    }

    /// `q = 0.DIGITS x 10^exp` exactly, when it terminates; `("0", 1)` for zero.
    pub fn terminating_digits(q: &Rational) -> Option<(bool, String, i64)> {
        let mut d = q.denom().clone();
        let twos = d.remove_factor_mut(&Integer::from(2));
        let fives = d.remove_factor_mut(&Integer::from(5));
        if d != 1 {
            return None;
        }
        let k = twos.max(fives);
        // q * 10^k is an integer.
        let scaled = (q.numer() * Integer::from(Integer::u_pow_u(10, k))) / q.denom().clone();
        let neg = scaled < 0;
        let mut s = scaled.abs().to_string();
        if s == "0" {
            return Some((false, "0".into(), 1));
        }
        let exp = s.len() as i64 - k as i64;
        while s.len() > 1 && s.ends_with('0') {
            s.pop();
        }
        Some((neg, s, exp))
    }

    /// `q` rounded to `digits` significant decimal digits, ties to even:
    /// `(negative, DIGITS, exp)` with `q ~ 0.DIGITS x 10^exp`. `q` must be non-zero.
    pub fn round_significant(q: &Rational, digits: usize) -> (bool, String, i64) {
        let neg = *q < 0;
        let a = Rational::from(q.abs_ref());
        // exp with 10^(exp-1) <= a < 10^exp, found from the integer part lengths.
        let approx = {
            let n = a.numer().significant_digits::<u8>() as i64; // binary lengths
            let d = a.denom().significant_digits::<u8>() as i64;
            (((n - d) as f64) * core::f64::consts::LOG10_2).floor() as i64
        };
        let mut exp = approx;
        let pow10 = |e: i64| -> Rational {
            if e >= 0 {
                Rational::from(Integer::from(Integer::u_pow_u(10, e as u32)))
            } else {
                Rational::from((1, Integer::from(Integer::u_pow_u(10, (-e) as u32))))
            }
        };
        while a >= pow10(exp) {
            exp += 1;
        }
        while a < pow10(exp - 1) {
            exp -= 1;
        }
        let scaled = a * pow10(digits as i64 - exp);
        // Round to nearest integer, ties to even.
        let (fl, rem) = {
            let fl = Integer::from(scaled.numer() / scaled.denom());
            let rem = scaled - Rational::from(fl.clone());
            (fl, rem)
        };
        let half = Rational::from((1, 2));
        let mut m = fl;
        if rem > half || (rem == half && m.is_odd()) {
            m += 1;
        }
        let mut s = m.to_string();
        if s.len() > digits {
            // 999.. rounded up to 1000..
            s.truncate(digits);
            exp += 1;
        }
        (neg, s, exp)
    }
}

#[cfg(feature = "mpfr")]
pub use rational::{exact_rational, round_significant, terminating_digits};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_floats_match_c99() {
        // Reference strings: Python 3.11 float.hex(), e.g. (0.1).hex() == '0x1.999999999999ap-4'.
        assert_eq!(hex_float(0.1), "0x1.999999999999ap-4");
        assert_eq!(hex_float(0.25), "0x1p-2");
        assert_eq!(hex_float(1.0), "0x1p+0");
        assert_eq!(hex_float(0.0), "0x0p+0");
        assert_eq!(hex_float(f64::from_bits(1)), "0x0.0000000000001p-1022");
        assert_eq!(hex_float(-2.5), "-0x1.4p+1");
        assert_eq!(hex_float(f64::INFINITY), "inf");
    }

    #[test]
    fn decimals_are_positional_near_one() {
        assert_eq!(decimal_from_digits(false, "25", 0), "0.25");
        assert_eq!(decimal_from_digits(false, "125", -2), "0.00125");
        assert_eq!(decimal_from_digits(true, "15", 1), "-1.5");
        assert_eq!(decimal_from_digits(false, "1", 1), "1");
        assert_eq!(decimal_from_digits(false, "12", -30), "1.2e-31");
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn rationals_round_ties_to_even() {
        use rug::Rational;
        let q = |n: i64, d: i64| Rational::from((n, d));
        assert_eq!(round_significant(&q(1, 8), 2), (false, "12".into(), 0));
        assert_eq!(round_significant(&q(3, 8), 2), (false, "38".into(), 0));
        assert_eq!(round_significant(&q(2, 3), 3), (false, "667".into(), 0));
        assert_eq!(round_significant(&q(999, 1000), 2), (false, "10".into(), 1));
        assert_eq!(exact_rational(&q(107, 668)), "107/668");
        assert_eq!(exact_rational(&q(9, 10)), "0.9");
        assert_eq!(exact_rational(&q(0, 1)), "0");
    }
}
