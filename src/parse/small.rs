//! Exact inputs as [`SmallRational`] (without feature `mpfr`): the same forms as with it,
//! within 128-bit numerators and denominators.

use crate::error::Error;
use crate::scalar::SmallRational;

/// The exact number type of this feature set: [`SmallRational`] (no feature `mpfr`).
pub type ExactNumber = SmallRational;

const TOO_BIG: &str = "needs a numerator or denominator beyond 2^128, which the pure-Rust build (without feature `mpfr`) cannot hold; enable feature `mpfr` for exact rationals of any size";

/// Parses an exact non-negative decimal (`0.9`, `1.5e-3`, `.25`) or a fraction of two
/// such (`9/10`) into a [`SmallRational`].
///
/// # Errors
/// [`Error::Parse`] naming `what` and the text: empty input, `nan`, `inf`, stray
/// characters, a zero denominator, a negative value, or a value whose fraction needs
/// more than 128 bits (the message names feature `mpfr`).
///
/// # Examples
/// ```
/// use asep_oracle::parse::parse_exact;
/// use asep_oracle::scalar::SmallRational;
/// assert_eq!(parse_exact("p", "0.9").unwrap(), SmallRational::new(9, 10).unwrap());
/// assert_eq!(parse_exact("p", "9/10").unwrap(), SmallRational::new(9, 10).unwrap());
/// assert!(parse_exact("p", "nan").is_err());
/// assert!(parse_exact("p", "1e-400").is_err()); // needs feature mpfr
/// ```
pub fn parse_exact(what: &str, text: &str) -> Result<SmallRational, Error> {
    let fail = |reason: &str| Error::Parse {
        what: what.into(),
        input: text.into(),
        reason: reason.into(),
    };
    let t = text.trim();
    if let Some((num, den)) = t.split_once('/') {
        let a = parse_decimal(num.trim()).map_err(|r| fail(&r))?;
        let b = parse_decimal(den.trim()).map_err(|r| fail(&r))?;
        if b.numer() == 0 {
            return Err(fail("zero denominator"));
        }
        let n = a
            .numer()
            .checked_mul(b.denom())
            .ok_or_else(|| fail(TOO_BIG))?;
        let d = a
            .denom()
            .checked_mul(b.numer())
            .ok_or_else(|| fail(TOO_BIG))?;
        SmallRational::new(n, d).ok_or_else(|| fail("zero denominator"))
    } else {
        parse_decimal(t).map_err(|r| fail(&r))
    }
}

fn parse_decimal(t: &str) -> Result<SmallRational, String> {
    let super::DecimalParts {
        negative,
        int_part,
        frac_part,
        exp,
    } = super::lex_decimal(t)?;
    if negative {
        return Err(
            "negative (the pure-Rust build takes non-negative exact values; a probability lies in (0, 1])"
                .into(),
        );
    }
    let significant = format!("{int_part}{frac_part}");
    let significant = significant.trim_start_matches('0');
    if significant.is_empty() {
        return Ok(SmallRational::new(0, 1).expect("0/1"));
    }
    let digits: u128 = significant.parse().map_err(|_| TOO_BIG.to_string())?;
    let scaled = exp - frac_part.len() as i64;
    let pow10 = |k: u64| -> Result<u128, String> {
        u32::try_from(k)
            .ok()
            .and_then(|k| 10u128.checked_pow(k))
            .ok_or_else(|| TOO_BIG.to_string())
    };
    if scaled >= 0 {
        let n = digits
            .checked_mul(pow10(scaled as u64)?)
            .ok_or_else(|| TOO_BIG.to_string())?;
        Ok(SmallRational::new(n, 1).expect("den 1"))
    } else {
        Ok(SmallRational::new(digits, pow10(scaled.unsigned_abs())?).expect("den > 0"))
    }
}

/// An exact value in any of the forms a user has, so that a user never has to name a
/// number type: `RingPoint::new` takes `p` as `impl ExactInput`.
///
/// - `(num, den)` of integers (`(3, 4)` is 3/4; `den = 0` and negative values are errors);
/// - a `&str` / `String` exact decimal or fraction ([`parse_exact`]: `"0.75"`, `"3/4"`,
///   `"1e-3"`);
/// - an `f64`: its **exact binary value** (`0.1` is 3602879701896397/2^55, not 1/10;
///   NaN, infinities, negative values and values below about `2^-74` whose fraction
///   needs more than 128 bits are errors). Write `"0.1"` for one tenth;
/// - an integer (`1`);
/// - a [`SmallRational`] (or a reference to one), as it is.
///
/// # Examples
/// ```
/// use asep_oracle::parse::ExactInput;
/// use asep_oracle::scalar::SmallRational;
/// let three_quarters = SmallRational::new(3, 4).unwrap();
/// assert_eq!((3, 4).to_exact("p").unwrap(), three_quarters);
/// assert_eq!("0.75".to_exact("p").unwrap(), three_quarters);
/// assert_eq!(0.75f64.to_exact("p").unwrap(), three_quarters);
/// assert!(f64::NAN.to_exact("p").is_err());
/// ```
pub trait ExactInput {
    /// The exact value; `what` names it in the error.
    ///
    /// # Errors
    /// [`Error::Parse`] naming `what` and the value as given: text that is not an exact
    /// decimal or fraction, a zero denominator, a non-finite or negative value, one
    /// beyond 128-bit fractions (the message names feature `mpfr`).
    fn to_exact(&self, what: &str) -> Result<SmallRational, Error>;
}

impl ExactInput for SmallRational {
    fn to_exact(&self, _what: &str) -> Result<SmallRational, Error> {
        Ok(*self)
    }
}

impl<T: ExactInput + ?Sized> ExactInput for &T {
    fn to_exact(&self, what: &str) -> Result<SmallRational, Error> {
        (**self).to_exact(what)
    }
}

impl ExactInput for str {
    fn to_exact(&self, what: &str) -> Result<SmallRational, Error> {
        parse_exact(what, self)
    }
}

impl ExactInput for String {
    fn to_exact(&self, what: &str) -> Result<SmallRational, Error> {
        parse_exact(what, self)
    }
}

impl ExactInput for f64 {
    fn to_exact(&self, what: &str) -> Result<SmallRational, Error> {
        let fail = |reason: &str| Error::Parse {
            what: what.into(),
            input: format!("{self}"),
            reason: reason.into(),
        };
        if !self.is_finite() {
            return Err(fail("not a finite number"));
        }
        if *self < 0.0 {
            return Err(fail("negative (a probability lies in (0, 1])"));
        }
        SmallRational::from_f64(*self).ok_or_else(|| fail(TOO_BIG))
    }
}

macro_rules! exact_input_integers {
    ($($t:ty),*) => {$(
        impl ExactInput for $t {
            fn to_exact(&self, what: &str) -> Result<SmallRational, Error> {
                (*self, 1 as $t).to_exact(what)
            }
        }
        impl ExactInput for ($t, $t) {
            fn to_exact(&self, what: &str) -> Result<SmallRational, Error> {
                let fail = |reason: &str| Error::Parse {
                    what: what.into(),
                    input: format!("({}, {})", self.0, self.1),
                    reason: reason.into(),
                };
                if self.1 == 0 {
                    return Err(fail("zero denominator"));
                }
                let (a, b) = (i128::from(self.0), i128::from(self.1));
                if (a < 0) != (b < 0) && a != 0 {
                    return Err(fail("negative (a probability lies in (0, 1])"));
                }
                SmallRational::new(a.unsigned_abs(), b.unsigned_abs())
                    .ok_or_else(|| fail("zero denominator"))
            }
        }
    )*};
}

exact_input_integers!(i32, i64, u32, u64);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_inputs_are_exact_and_big_ones_name_the_feature() {
        let q = |a: u128, b: u128| SmallRational::new(a, b).unwrap();
        // By hand: each form's exact value.
        assert_eq!(parse_exact("p", "0.9").unwrap(), q(9, 10));
        assert_eq!(parse_exact("p", " 9/10 ").unwrap(), q(9, 10));
        assert_eq!(parse_exact("p", "1.5e-3").unwrap(), q(3, 2000));
        assert_eq!(parse_exact("p", ".25").unwrap(), q(1, 4));
        assert_eq!(parse_exact("p", "1e-38").unwrap(), q(1, 10u128.pow(38)));
        assert_eq!((3u64, 4u64).to_exact("p").unwrap(), q(3, 4));
        assert_eq!((-3i64, -4i64).to_exact("p").unwrap(), q(3, 4));
        assert_eq!(1i32.to_exact("p").unwrap(), q(1, 1));
        assert_eq!(
            0.1f64.to_exact("p").unwrap(),
            q(3602879701896397, 1u128 << 55)
        );
        for bad in ["", "nan", "inf", "0.5x", "1/0", "-0.5", "1e-400", "1e-39"] {
            let e = parse_exact("p", bad).unwrap_err().to_string();
            assert!(
                e.contains(&format!("'{bad}'")) || e.contains(bad),
                "{bad}: {e}"
            );
        }
        assert!(parse_exact("p", "1e-400")
            .unwrap_err()
            .to_string()
            .contains("mpfr"));
        assert!((1i64, 0i64).to_exact("p").is_err() && (-1i64, 2i64).to_exact("p").is_err());
        assert!(f64::NAN.to_exact("p").is_err());
        // A negative double is refused as negative (not as too big); zero is exact.
        let e = (-0.5f64).to_exact("p").unwrap_err().to_string();
        assert!(e.contains("negative") && e.contains("-0.5"), "{e}");
        assert_eq!(0.0f64.to_exact("p").unwrap(), q(0, 1));
        assert!(1e-300f64
            .to_exact("p")
            .unwrap_err()
            .to_string()
            .contains("mpfr"));
    }
}
