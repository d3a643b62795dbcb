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

/// Parses a hex float in the canonical form [`hex_float`] writes (the golden tables' `_f64`
/// cells, DESIGN.md section 5): `0x1.<1 to 13 lowercase hex digits, no trailing 0>p<sign><exp>`
/// or `0x1p<sign><exp>` for a normal double (`-1022 <= exp <= 1023`),
/// `0x0.<digits>p-1022` for a subnormal, `0x0p+0` for zero, `inf`, each with an optional
/// leading `-`. The value is built from its bits, exactly, in pure Rust (no libm, no
/// `mpfr`). `what` names the value in the error (a column, say).
///
/// Returns exactly the `f64` with `hex_float(x) == text`, so any other spelling (an upper-case
/// digit, a trailing zero, a missing exponent sign, `0x2p+0`, `nan`, surrounding spaces) is
/// rejected rather than read differently from another reader.
///
/// # Errors
/// [`Error::Parse`](crate::error::Error::Parse) naming `text` as given.
///
/// # Examples
/// ```
/// use asep_oracle::format::parse_hex_float;
/// assert_eq!(parse_hex_float("p", "0x1.999999999999ap-4").unwrap(), 0.1);
/// assert_eq!(parse_hex_float("p", "0x1p+0").unwrap(), 1.0);
/// assert!(parse_hex_float("p", "0x1.8").is_err()); // no exponent
/// ```
pub fn parse_hex_float(what: &str, text: &str) -> Result<f64, crate::error::Error> {
    let bad = |reason: &str| {
        crate::error::Error::Parse {
        what: what.into(),
        input: text.into(),
        reason: format!("not a canonical C99 hex float ({reason}; e.g. 0x1.999999999999ap-4, 0x1p+0, 0x0p+0, inf)"),
    }
    };
    let (negative, body) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let sign = |x: f64| if negative { -x } else { x };
    if body == "inf" {
        return Ok(sign(f64::INFINITY));
    }
    let body = body.strip_prefix("0x").ok_or_else(|| bad("no 0x prefix"))?;
    let (mantissa, exp) = body.split_once('p').ok_or_else(|| bad("no p exponent"))?;
    let (lead, frac) = match mantissa.split_once('.') {
        Some((lead, frac)) => (lead, frac),
        None => (mantissa, ""),
    };
    let lead = match lead {
        "0" => 0u64,
        "1" => 1u64,
        _ => return Err(bad("the leading digit is not 0 or 1")),
    };
    if mantissa.contains('.') && frac.is_empty() {
        return Err(bad("a point with no digits after it"));
    }
    if frac.len() > 13
        || !frac
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
    {
        return Err(bad("the fraction is not 1 to 13 lowercase hex digits"));
    }
    let digits = if frac.is_empty() {
        0
    } else {
        u64::from_str_radix(frac, 16).map_err(|_| bad("the fraction is not hex"))?
    };
    let fraction = digits << (4 * (13 - frac.len() as u32));
    let (esign, edigits) = match exp.split_at_checked(1) {
        Some(("+", d)) => (1i64, d),
        Some(("-", d)) => (-1i64, d),
        _ => return Err(bad("the exponent has no sign")),
    };
    if edigits.is_empty()
        || edigits.len() > 4
        || !edigits.bytes().all(|b| b.is_ascii_digit())
        || (edigits.len() > 1 && edigits.starts_with('0'))
    {
        return Err(bad("the exponent is not a decimal integer"));
    }
    let e = esign * edigits.parse::<i64>().map_err(|_| bad("the exponent"))?;
    let bits = match lead {
        1 if (-1022..=1023).contains(&e) => (((e + 1023) as u64) << 52) | fraction,
        1 => return Err(bad("the exponent is out of the double range")),
        _ if fraction == 0 && e == 0 => 0,
        _ if e == -1022 && fraction != 0 => fraction,
        _ => return Err(bad("a 0x0 mantissa needs p-1022 (subnormal) or is 0x0p+0")),
    };
    let x = sign(f64::from_bits(bits));
    if hex_float(x) != text {
        return Err(bad("not in canonical form"));
    }
    Ok(x)
}

/// Formats `0.DIGITS x 10^exp` (the form MPFR returns): positional notation for
/// `-4 <= exp <= 21`, else scientific `d.ddde-N`. `digits` is non-empty ASCII.
pub fn decimal_from_digits(negative: bool, digits: &str, exp: i64) -> String {
    // Built by pushes, not `format!` (the proved tables print hundreds of these: the
    // formatting machinery cost about a tenth of a table's instructions).
    let n = digits.len() as i64;
    let mut out = String::with_capacity(digits.len() + 28);
    if negative {
        out.push('-');
    }
    let zeros = |out: &mut String, k: i64| (0..k).for_each(|_| out.push('0'));
    if (-4..=21).contains(&exp) {
        if exp <= 0 {
            out.push_str("0.");
            zeros(&mut out, -exp);
            out.push_str(digits);
        } else if exp >= n {
            out.push_str(digits);
            zeros(&mut out, exp - n);
        } else {
            let (a, b) = digits.split_at(exp as usize);
            out.push_str(a);
            out.push('.');
            out.push_str(b);
        }
    } else {
        let (a, b) = digits.split_at(1);
        out.push_str(a);
        if !b.is_empty() {
            out.push('.');
            out.push_str(b);
        }
        out.push('e');
        out.push_str(&(exp - 1).to_string());
    }
    out
}

/// `(-1)^negative n / d`, with `n / d` given in lowest terms, as an exact decimal
/// `0.DIGITS x 10^exp` (trailing zeros removed, `(false, "0", 1)` for zero), when it
/// terminates (`d = 2^a 5^b`) and both `10^k`, `k = max(a, b)`, and its digits
/// `n 10^k / d` fit in 128 bits; `None` otherwise (also for a fraction not in lowest
/// terms whose common factor is not a power of 2 or 5, such as 3/6), and for `d = 0`.
pub fn terminating_digits_u128(negative: bool, n: u128, d: u128) -> Option<(bool, String, i64)> {
    if d == 0 {
        return None;
    }
    if n == 0 {
        return Some((false, "0".into(), 1));
    }
    let twos = d.trailing_zeros();
    let mut rest = d >> twos;
    let mut fives = 0u32;
    while rest.is_multiple_of(5) {
        rest /= 5;
        fives += 1;
    }
    if rest != 1 {
        return None;
    }
    let k = twos.max(fives);
    // d divides 10^k, so n 10^k / d = n (10^k / d) is an integer.
    let scaled = n.checked_mul(10u128.checked_pow(k)? / d)?;
    let mut s = scaled.to_string();
    let exp = s.len() as i64 - i64::from(k);
    // n != 0, so the leading digit is not 0 and the stripping stops before it.
    while s.ends_with('0') {
        s.pop();
    }
    Some((negative, s, exp))
}

#[cfg(feature = "mpfr")]
mod rational {
    use super::{decimal_from_digits, terminating_digits_u128};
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
    /// In 128-bit integers ([`terminating_digits_u128`]; a `Rational` is in lowest
    /// terms) when `q` and its scaled digits fit there, else with GMP.
    pub fn terminating_digits(q: &Rational) -> Option<(bool, String, i64)> {
        if let (Some(n), Some(d)) = (q.numer().to_i128(), q.denom().to_u128()) {
            let small = terminating_digits_u128(n.is_negative(), n.unsigned_abs(), d);
            if small.is_some() {
                return small;
            }
        }
        terminating_digits_gmp(q)
    }

    /// [`terminating_digits`] with GMP integers.
    pub(super) fn terminating_digits_gmp(q: &Rational) -> Option<(bool, String, i64)> {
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
    fn hex_floats_parse_back_exactly_and_only_in_canonical_form() {
        // Every spelling hex_float writes parses to the same bits (the normal range ends,
        // subnormals, zero, negatives, infinities and bit patterns spread over the range).
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            0.1,
            -2.5,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::from_bits(1),
            f64::from_bits((1 << 52) - 1),
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut bits = 0x0123_4567_89ab_cdefu64;
        for _ in 0..2000 {
            // a fixed xorshift sequence of bit patterns (NaNs skipped)
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
            let x = f64::from_bits(bits);
            if !x.is_nan() {
                values.push(x);
            }
        }
        for x in values {
            let text = hex_float(x);
            let back = parse_hex_float("x", &text).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{text}");
        }
        // Python's float.hex() spellings of the same values are accepted where they agree
        // with C99's shortest form ((0.1).hex() == '0x1.999999999999ap-4'), and every other
        // spelling is rejected with the text as given.
        for bad in [
            "",
            "0x",
            "1.5",
            "0x1.8",
            "0x1.8p3",
            "0x1.80p+3",
            "0x1.Ap+0",
            "0x2p+0",
            "0x1.p+0",
            "0x1p+1024",
            "0x1p-1023",
            "0x0.8p-1021",
            "0x0p-1022",
            "nan",
            " 0x1p+0",
            "0x1p+0 ",
            "0x1p+01",
            "0x1.00000000000001p+0",
            "+0x1p+0",
            "--0x1p+0",
            "0x1p++1",
        ] {
            let err = parse_hex_float("flow_f64", bad).unwrap_err();
            assert!(err.to_string().contains(&format!("{bad:?}")), "{err}");
        }
    }

    #[test]
    fn decimals_are_positional_near_one() {
        assert_eq!(decimal_from_digits(false, "25", 0), "0.25");
        assert_eq!(decimal_from_digits(false, "125", -2), "0.00125");
        assert_eq!(decimal_from_digits(true, "15", 1), "-1.5");
        assert_eq!(decimal_from_digits(false, "1", 1), "1");
        assert_eq!(decimal_from_digits(false, "12", -30), "1.2e-31");
        // The rule of the doc comment at its edges: zeros filled up to the point,
        // scientific beyond 21 (and below -4), one digit without a point.
        assert_eq!(decimal_from_digits(false, "12", 5), "12000");
        assert_eq!(decimal_from_digits(false, "7", -4), "0.00007");
        assert_eq!(decimal_from_digits(false, "7", -5), "7e-6");
        assert_eq!(
            decimal_from_digits(false, "123", 21),
            "123000000000000000000"
        );
        assert_eq!(decimal_from_digits(false, "123", 22), "1.23e21");
        assert_eq!(decimal_from_digits(true, "5", 30), "-5e29");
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

    #[cfg(feature = "mpfr")]
    #[test]
    fn terminating_digits_in_128_bits_are_gmps() {
        // The 128-bit path must give GMP's digits, sign and exponent (or None) for every
        // rational: random fractions with denominators 2^a 5^b (terminating) and with
        // other factors, signs, zero, and values whose scaled digits pass 2^128.
        use rand::{RngExt, SeedableRng};
        use rug::{Integer, Rational};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        let mut cases: Vec<Rational> = vec![
            Rational::from(0),
            Rational::from((1, 3)),
            Rational::from((-7, 40)),
            Rational::from((u128::MAX, 1u128 << 127)),
            Rational::from((1, Integer::from(Integer::u_pow_u(5, 55)))),
            Rational::from((i128::MIN, 1)),
            // Integers with trailing zeros: 10 = 0.1 x 10^2, -1200 = -0.12 x 10^4.
            Rational::from(10),
            Rational::from(-1200),
            Rational::from((3000, 7)),
        ];
        for _ in 0..2000 {
            let n: i64 = rng.random_range(-1_000_000_000..1_000_000_000);
            let (a, b): (u32, u32) = (rng.random_range(0..60), rng.random_range(0..30));
            let other: u32 = *[1u32, 1, 3, 7, 11].get(rng.random_range(0..5)).unwrap();
            let d = Integer::from(Integer::u_pow_u(2, a))
                * Integer::from(Integer::u_pow_u(5, b))
                * other;
            cases.push(Rational::from((n, d)));
        }
        let mut terminating = 0;
        for q in &cases {
            let gmp = rational::terminating_digits_gmp(q);
            assert_eq!(terminating_digits(q), gmp, "{q}");
            // The 128-bit path itself (the GMP fallback would hide a wrong `None`): GMP's
            // answer wherever 10^k (k <= 38) and the digits n 10^k / d fit in 128 bits,
            // else `None`.
            if let (Some(n), Some(d)) = (q.numer().to_i128(), q.denom().to_u128()) {
                let (mut rest, mut k2, mut k5) = (Integer::from(d), 0u32, 0u32);
                k2 += rest.remove_factor_mut(&Integer::from(2));
                k5 += rest.remove_factor_mut(&Integer::from(5));
                let scaled = Integer::from(n.unsigned_abs())
                    * Integer::from(Integer::u_pow_u(10, k2.max(k5)))
                    / Integer::from(d);
                let fits = rest == 1 && k2.max(k5) <= 38 && scaled.to_u128().is_some();
                let u = terminating_digits_u128(n.is_negative(), n.unsigned_abs(), d);
                assert_eq!(u, if fits { gmp.clone() } else { None }, "{q}");
            }
            terminating += usize::from(gmp.is_some());
        }
        assert!(terminating > 1000, "{terminating}");
        // A zero denominator has no decimal (and must not loop on its factors of 5).
        assert_eq!(terminating_digits_u128(false, 1, 0), None);
        assert_eq!(
            terminating_digits_u128(true, 0, 7),
            Some((false, "0".into(), 1))
        );
    }
}
