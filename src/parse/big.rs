//! Exact inputs as `rug::Rational` (feature `mpfr`).

use crate::error::Error;
use rug::{Integer, Rational};

/// The exact number type of this feature set: `rug::Rational` (feature `mpfr`).
pub type ExactNumber = Rational;

/// The default ceiling on an exact input's size: at most this many significant digits,
/// a decimal exponent within `+-` this, and a numerator and denominator no larger than
/// `10^` this
/// ([`InputLimits::DEFAULT`]; docs/limits.md). It covers the exact decimal expansion of
/// every `f64` (at most 767 significant digits, exponents down to -1074 in binary, -324
/// in decimal). The cost of a proved row grows like the square of the input's size
/// (measured: `table --rho 1e-20000` 0.8 s, `1e-100000` about two minutes).
pub const MAX_EXPONENT: i64 = 4_000;

/// Ceilings on the size of an exact input, so that no input can make one row cost
/// minutes (issue 12): the digits typed, the decimal exponent, and the size of the
/// reduced fraction (which `1e-4000/1e4000` or `0.<5000 zeros>1` would otherwise pass).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputLimits {
    /// At most this many significant digits, a decimal exponent within `+-` this, and a
    /// numerator and denominator (in lowest terms) of at most as many bits as
    /// `10^max_digits`.
    pub max_digits: u32,
}

impl InputLimits {
    /// [`MAX_EXPONENT`].
    pub const DEFAULT: InputLimits = InputLimits {
        max_digits: MAX_EXPONENT as u32,
    };
}

impl Default for InputLimits {
    fn default() -> Self {
        InputLimits::DEFAULT
    }
}

/// Parses an exact decimal (`0.9`, `-1.5e-3`, `.25`) or a fraction of two such
/// (`9/10`) into a rational, within [`InputLimits::DEFAULT`].
///
/// # Errors
/// [`Error::Parse`] naming `what` and the text: empty input, `nan`, `inf`, stray
/// characters, a zero denominator, an input beyond the limits ([`parse_exact_within`]).
///
/// # Examples
/// ```
/// use asep_oracle::parse::parse_exact;
/// use rug::Rational;
/// assert_eq!(parse_exact("p", "0.9").unwrap(), Rational::from((9, 10)));
/// assert_eq!(parse_exact("p", "9/10").unwrap(), Rational::from((9, 10)));
/// assert!(parse_exact("p", "nan").is_err());
/// assert!(parse_exact("p", "1e-4000/1e4000").is_err());
/// ```
pub fn parse_exact(what: &str, text: &str) -> Result<Rational, Error> {
    parse_exact_within(what, text, &InputLimits::DEFAULT)
}

/// [`parse_exact`] with the given ceilings: each decimal has at most
/// `limits.max_digits` digits and an exponent (as typed, and after moving the point:
/// `0.001` has exponent -3) within `+-limits.max_digits`, at most `4 max_digits + 64`
/// digits typed (leading zeros included), and the result, in lowest terms, has a
/// numerator and denominator of at most as many bits as `10^max_digits`. The limits on
/// each decimal are checked on the text before any large number is built.
///
/// # Errors
/// As [`parse_exact`], the message naming the limit.
pub fn parse_exact_within(what: &str, text: &str, limits: &InputLimits) -> Result<Rational, Error> {
    let fail = |reason: &str| Error::Parse {
        what: what.into(),
        input: text.into(),
        reason: reason.into(),
    };
    let max = limits.max_digits as i64;
    let t = text.trim();
    let q = if let Some((num, den)) = t.split_once('/') {
        let n = parse_decimal(num.trim(), max).map_err(|r| fail(&r))?;
        let d = parse_decimal(den.trim(), max).map_err(|r| fail(&r))?;
        if d == 0 {
            return Err(fail("zero denominator"));
        }
        n / d
    } else {
        parse_decimal(t, max).map_err(|r| fail(&r))?
    };
    // 10^max has floor(max log2(10)) + 1 bits; a part with more bits is at least 10^max.
    let bits = (max as f64 * std::f64::consts::LOG2_10).floor() as u64 + 1;
    for (which, part) in [("numerator", q.numer()), ("denominator", q.denom())] {
        if u64::from(part.significant_bits()) > bits {
            return Err(fail(&format!(
                "its {which} in lowest terms has more than {max} digits (the ceiling on an exact input's size; raise it with --max-input-digits)"
            )));
        }
    }
    Ok(q)
}

fn parse_decimal(t: &str, max: i64) -> Result<Rational, String> {
    let super::DecimalParts {
        negative,
        int_part,
        frac_part,
        exp,
    } = super::lex_decimal(t)?;
    let ceiling = "the ceiling on an exact input's size; raise it with --max-input-digits";
    if exp.abs() > max {
        return Err(format!("exponent beyond +-{max} ({ceiling})"));
    }
    // Leading zeros carry no value but cost nothing to skip; the significant digits and
    // the exponent after moving the point are what the number's size depends on.
    let all_digits = int_part.len() + frac_part.len();
    let significant = format!("{int_part}{frac_part}");
    let significant = significant.trim_start_matches('0');
    if significant.len() as u64 > max as u64 {
        return Err(format!(
            "{} significant digits, more than {max} ({ceiling})",
            significant.len()
        ));
    }
    if all_digits as u64 > 4 * max as u64 + 64 {
        return Err(format!(
            "{all_digits} digits typed, more than {} ({ceiling})",
            4 * max + 64
        ));
    }
    // |exp - frac_len| <= max + all_digits, both bounded above: no overflow.
    let scaled = exp - frac_part.len() as i64;
    if scaled.abs() > max {
        return Err(format!(
            "exponent {scaled} after moving the decimal point, beyond +-{max} ({ceiling})"
        ));
    }
    let mut n: Integer = if significant.is_empty() {
        Integer::new()
    } else {
        Integer::from_str_radix(significant, 10).map_err(|e| e.to_string())?
    };
    if negative {
        n = -n;
    }
    let scale = Integer::from(Integer::u_pow_u(10, scaled.unsigned_abs() as u32));
    Ok(if scaled >= 0 {
        Rational::from(n * scale)
    } else {
        Rational::from((n, scale))
    })
}

/// An exact value in any of the forms a user has (issue 11 section 6), so that a user
/// never has to name `rug`: `RingPoint::new` takes `p` and `OpenRates::new` takes
/// `alpha`, `beta`, `p` as `impl ExactInput`; `NaschExact::new` takes `p_brake` and `p0`
/// so (and `NaschExact::parse` the text a user typed).
///
/// - `(num, den)` of integers (`(3, 4)` is 3/4; `den = 0` is an error);
/// - a `&str` / `String` exact decimal or fraction ([`parse_exact`]: `"0.75"`, `"3/4"`,
///   `"1e-3"`);
/// - an `f64`: its **exact binary value** (`0.1` is 3602879701896397/2^55, not 1/10;
///   NaN and infinities are errors). Write `"0.1"` for one tenth;
/// - an integer (`1`);
/// - a `rug::Rational` (or a reference to one), as it is.
///
/// # Examples
/// ```
/// use asep_oracle::parse::ExactInput;
/// use rug::Rational;
/// assert_eq!((3, 4).to_exact("p").unwrap(), Rational::from((3, 4)));
/// assert_eq!("0.75".to_exact("p").unwrap(), Rational::from((3, 4)));
/// assert_eq!(0.75f64.to_exact("p").unwrap(), Rational::from((3, 4)));
/// assert_ne!(0.1f64.to_exact("p").unwrap(), Rational::from((1, 10)));
/// assert!(f64::NAN.to_exact("p").is_err());
/// ```
pub trait ExactInput {
    /// The exact value; `what` names it in the error.
    ///
    /// # Errors
    /// [`Error::Parse`] naming `what` and the value as given: text that is not an exact
    /// decimal or fraction, a zero denominator, a non-finite `f64`.
    fn to_exact(&self, what: &str) -> Result<Rational, Error>;
}

impl ExactInput for Rational {
    fn to_exact(&self, _what: &str) -> Result<Rational, Error> {
        Ok(self.clone())
    }
}

impl<T: ExactInput + ?Sized> ExactInput for &T {
    fn to_exact(&self, what: &str) -> Result<Rational, Error> {
        (**self).to_exact(what)
    }
}

impl ExactInput for str {
    fn to_exact(&self, what: &str) -> Result<Rational, Error> {
        parse_exact(what, self)
    }
}

impl ExactInput for String {
    fn to_exact(&self, what: &str) -> Result<Rational, Error> {
        parse_exact(what, self)
    }
}

impl ExactInput for f64 {
    fn to_exact(&self, what: &str) -> Result<Rational, Error> {
        Rational::from_f64(*self).ok_or_else(|| Error::Parse {
            what: what.into(),
            input: format!("{self}"),
            reason: "not a finite number".into(),
        })
    }
}

macro_rules! exact_input_integers {
    ($($t:ty),*) => {$(
        impl ExactInput for $t {
            fn to_exact(&self, _what: &str) -> Result<Rational, Error> {
                Ok(Rational::from(*self))
            }
        }
        impl ExactInput for ($t, $t) {
            fn to_exact(&self, what: &str) -> Result<Rational, Error> {
                if self.1 == 0 {
                    return Err(Error::Parse {
                        what: what.into(),
                        input: format!("({}, {})", self.0, self.1),
                        reason: "zero denominator".into(),
                    });
                }
                Ok(Rational::from((self.0, self.1)))
            }
        }
    )*};
}

exact_input_integers!(i32, i64, u32, u64);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_and_fractions_are_exact() {
        let cases: &[(&str, (i64, i64))] = &[
            ("0.9", (9, 10)),
            ("9/10", (9, 10)),
            (".25", (1, 4)),
            ("1", (1, 1)),
            ("1e-3", (1, 1000)),
            ("2.5E2", (250, 1)),
            ("-0.5", (-1, 2)),
            ("0.1/0.3", (1, 3)),
        ];
        for (text, (n, d)) in cases {
            assert_eq!(
                parse_exact("x", text).unwrap(),
                Rational::from((*n, *d)),
                "{text}"
            );
        }
    }

    #[test]
    fn junk_is_rejected_with_its_text() {
        for text in [
            "", "nan", "NaN", "inf", "0.9x", "1/0", "--1", "1e", "e5", ".", "1e999999", "0x10",
        ] {
            let err = parse_exact("p", text).unwrap_err();
            assert!(err.to_string().contains(&format!("{text:?}")), "{err}");
        }
    }

    #[test]
    fn the_size_ceiling_cannot_be_bypassed() {
        // issue 12: a fraction of two legal exponents, or leading zeros instead of an
        // exponent, must hit the same ceiling as the exponent itself.
        let zeros = format!("0.{}1", "0".repeat(100_000));
        let long = format!("0.{}", "3".repeat(4_001));
        for text in [
            "1e-100000",
            "1e-4001",
            "1e-4000/1e4000",
            "1e4000*1",
            zeros.as_str(),
            long.as_str(),
        ] {
            let err = parse_exact("rho", text).unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains(&format!("{text:?}")), "{msg}");
        }
        for text in ["1e-4000", "1e4000", "1e-2000/1e2000"] {
            assert!(parse_exact("rho", text).is_ok(), "{text}");
        }
        let wide = InputLimits {
            max_digits: 200_000,
        };
        assert!(parse_exact_within("rho", "1e-4000/1e4000", &wide).is_ok());
        assert!(parse_exact_within("rho", &zeros, &wide).is_ok());
        // A zero with many zeros is small: only the digits typed count against it.
        assert_eq!(parse_exact("rho", "0.000").unwrap(), 0);
    }

    #[test]
    fn each_ceiling_holds_exactly_at_its_limit() {
        // max_digits = 10: 10 significant digits, exponents within +-10 (as typed and
        // after moving the point), 4 10 + 64 = 104 digits typed, and 10^10 (34 bits) as
        // the largest size of a numerator or denominator (floor(10 log2 10) + 1 = 34).
        let ten = InputLimits { max_digits: 10 };
        let ok = |t: &str| parse_exact_within("rho", t, &ten);
        let refused = |t: &str, needle: &str| {
            let e = ok(t).unwrap_err().to_string();
            assert!(e.contains(needle), "{t}: {e}");
        };
        assert_eq!(ok("1234567890").unwrap(), 1_234_567_890);
        refused("12345678901", "11 significant digits, more than 10");
        assert_eq!(ok("1e10").unwrap(), 10_000_000_000u64);
        refused("1e11", "exponent beyond +-10");
        let ten_to_minus_10 = Rational::from((1, 10_000_000_000u64));
        assert_eq!(ok("1e-10").unwrap(), ten_to_minus_10);
        assert_eq!(ok("0.1e-9").unwrap(), ten_to_minus_10);
        refused(
            "0.1e-10",
            "exponent -11 after moving the decimal point, beyond +-10",
        );
        // Leading zeros count only against the digits typed.
        assert_eq!(ok(&"0".repeat(104)).unwrap(), 0);
        refused(&"0".repeat(105), "105 digits typed, more than 104");
        refused(
            &format!("0.{}", "0".repeat(104)),
            "105 digits typed, more than 104",
        );
        // 10^10 has 34 bits and passes; 2 10^10 has 35.
        assert_eq!(ok("1/1e10").unwrap(), ten_to_minus_10);
        refused(
            "2e10",
            "its numerator in lowest terms has more than 10 digits",
        );
        refused(
            "1/2e10",
            "its denominator in lowest terms has more than 10 digits",
        );
    }

    #[test]
    fn exact_inputs_agree_and_name_bad_values() {
        let three_quarters = Rational::from((3, 4));
        for got in [
            (3, 4).to_exact("p").unwrap(),
            (3u64, 4u64).to_exact("p").unwrap(),
            "0.75".to_exact("p").unwrap(),
            String::from("3/4").to_exact("p").unwrap(),
            0.75f64.to_exact("p").unwrap(),
            three_quarters.to_exact("p").unwrap(),
            ExactInput::to_exact(&&three_quarters, "p").unwrap(),
        ] {
            assert_eq!(got, three_quarters);
        }
        // 0.1 as an f64 is 3602879701896397 / 2^55 exactly.
        assert_eq!(
            0.1f64.to_exact("p").unwrap(),
            Rational::from((3_602_879_701_896_397u64, 1u64 << 55))
        );
        assert_eq!(1.to_exact("p").unwrap(), Rational::from(1));
        for (err, needle) in [
            ((1, 0).to_exact("p").unwrap_err(), "(1, 0)"),
            (f64::NAN.to_exact("p").unwrap_err(), "NaN"),
            ("abc".to_exact("p").unwrap_err(), "abc"),
        ] {
            assert!(err.to_string().contains(needle), "{err}");
        }
    }
}
