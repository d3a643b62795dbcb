//! Exact inputs: `0.9` means 9/10, `9/10` is accepted too, and so is `1e-30`
//! (DESIGN.md section 3, "Exact inputs").
//!
//! With feature `mpfr` an exact value is a `rug::Rational` of any size; without it, a
//! [`crate::scalar::SmallRational`] (128-bit numerator and denominator): every `f64` of
//! `[2^-74, 1]`, every `(num, den)` of 64-bit integers and every decimal of up to 38
//! digits fits, and a larger input is refused with an error that says so
//! ([`ExactNumber`] names the type of the build).

#[cfg(feature = "mpfr")]
mod big;
#[cfg(feature = "mpfr")]
pub use big::*;
#[cfg(not(feature = "mpfr"))]
mod small;
#[cfg(not(feature = "mpfr"))]
pub use small::*;

/// A decimal as typed, split into its parts: sign, the digits before and after the point,
/// and the decimal exponent. The one lexer of both feature sets' `parse_decimal`.
struct DecimalParts<'a> {
    negative: bool,
    int_part: &'a str,
    frac_part: &'a str,
    exp: i64,
}

/// Splits `t` (already trimmed) into [`DecimalParts`]: an optional sign, digits with at
/// most one point (at least one digit), an optional exponent of at most 12 digits.
fn lex_decimal(t: &str) -> Result<DecimalParts<'_>, String> {
    let (negative, body) = match t.as_bytes().first() {
        None => return Err("empty".into()),
        Some(b'-') => (true, &t[1..]),
        Some(b'+') => (false, &t[1..]),
        Some(_) => (false, t),
    };
    let (mantissa, exponent) = match body.find(['e', 'E']) {
        Some(i) => (&body[..i], Some(&body[i + 1..])),
        None => (body, None),
    };
    let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    if int_part.is_empty() && frac_part.is_empty() {
        return Err("no digits (expected a decimal such as 0.9 or a fraction such as 9/10)".into());
    }
    if !int_part
        .bytes()
        .chain(frac_part.bytes())
        .all(|b| b.is_ascii_digit())
    {
        return Err("not a decimal number (expected e.g. 0.9, 1e-30 or 9/10)".into());
    }
    let exp: i64 = match exponent {
        None => 0,
        // At most 12 digits after an optional sign (far inside i64); `parse` refuses
        // an empty exponent, a second sign and any other character.
        Some(e) if e.strip_prefix(['+', '-']).unwrap_or(e).len() > 12 => {
            return Err("bad exponent".into())
        }
        Some(e) => e.parse::<i64>().map_err(|_| "bad exponent".to_string())?,
    };
    Ok(DecimalParts {
        negative,
        int_part,
        frac_part,
        exp,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exponent(t: &str) -> Result<i64, String> {
        lex_decimal(t).map(|p| p.exp)
    }

    #[test]
    fn an_exponent_has_at_most_twelve_digits_after_its_sign() {
        assert_eq!(exponent("1e000000000012"), Ok(12));
        assert_eq!(exponent("1e-999999999999"), Ok(-999_999_999_999));
        assert_eq!(exponent("1E+7"), Ok(7));
        for t in [
            "1e0000000000001",
            "1e+0000000000001",
            "1e",
            "1e+",
            "1e+-5",
            "1e5x",
            "1e 5",
        ] {
            assert_eq!(exponent(t), Err("bad exponent".to_string()), "{t}");
        }
        let p = lex_decimal("-12.50e3").unwrap();
        assert_eq!(
            (p.negative, p.int_part, p.frac_part, p.exp),
            (true, "12", "50", 3)
        );
    }
}
