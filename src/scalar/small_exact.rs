//! [`SmallExact`]: exact rational arithmetic in 128-bit integers, without allocation, that
//! gives up instead of overflowing (issue 17 item 5: the exact cells of proved tables).
//!
//! Each value is a fraction `(-1)^s n / d` in lowest terms (`d > 0`, `n, d < 2^128`), or
//! *undecided*: after an overflow of 128 bits, a division by zero, the square root of a
//! negative number or of a fraction whose numerator or denominator is not a perfect
//! square, a comparison that cannot be formed, or any operation on an undecided value.
//! A decided result is the exact value of the formula, the same rational that the GMP
//! [`Exact`](super::Exact) evaluation gives (every operation is exact, and a square root
//! is taken only when it is rational, as there); undecided sends the caller to `Exact`.

use super::Real;
use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// An exact rational in 128-bit integers, or undecided (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallExact(Option<(bool, u128, u128)>);

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `floor(sqrt(n))` when `n` is a perfect square.
fn exact_isqrt(n: u128) -> Option<u128> {
    let mut s = (n as f64).sqrt() as u128;
    while s.checked_mul(s).is_none_or(|sq| sq > n) {
        s -= 1;
    }
    while (s + 1).checked_mul(s + 1).is_some_and(|sq| sq <= n) {
        s += 1;
    }
    (s * s == n).then_some(s)
}

impl SmallExact {
    /// `(-1)^negative n / d` in lowest terms; undecided for `d = 0`.
    pub fn new(negative: bool, n: u128, d: u128) -> SmallExact {
        if d == 0 {
            return SmallExact(None);
        }
        let g = gcd(n, d);
        SmallExact(Some((negative && n != 0, n / g, d / g)))
    }
    /// The undecided value.
    pub fn undecided() -> SmallExact {
        SmallExact(None)
    }
    /// `(negative, numerator, denominator)` in lowest terms, when decided.
    pub fn value(&self) -> Option<(bool, u128, u128)> {
        self.0
    }
    /// The value as an exact decimal `0.DIGITS x 10^exp` (trailing zeros removed,
    /// `("0", 1)` for zero), when it terminates and `DIGITS` fits the 128-bit
    /// arithmetic ([`crate::format::terminating_digits_u128`]: the form of
    /// [`crate::format`]'s `terminating_digits`).
    pub fn terminating_digits(&self) -> Option<(bool, String, i64)> {
        let (neg, n, d) = self.0?;
        crate::format::terminating_digits_u128(neg, n, d)
    }
    fn from_f64(x: f64) -> SmallExact {
        if !x.is_finite() {
            return SmallExact(None);
        }
        if x == 0.0 {
            return SmallExact::new(false, 0, 1);
        }
        let bits = x.abs().to_bits();
        let (biased, frac) = ((bits >> 52) as i64, bits & ((1u64 << 52) - 1));
        if biased == 0 {
            // A subnormal is below 2^-1022: its denominator needs more than 128 bits.
            return SmallExact(None);
        }
        // The implicit bit added to the 52 stored ones (no carry).
        let (mut m, mut e) = (frac + (1u64 << 52), biased - 1075);
        let tz = m.trailing_zeros();
        m >>= tz;
        e += i64::from(tz);
        let neg = x.is_sign_negative();
        if e >= 0 {
            match (e < 128)
                .then(|| u128::from(m).checked_mul(1u128 << e))
                .flatten()
            {
                Some(n) => SmallExact::new(neg, n, 1),
                None => SmallExact(None),
            }
        } else if -e < 128 {
            SmallExact::new(neg, u128::from(m), 1u128 << (-e))
        } else {
            SmallExact(None)
        }
    }
}

fn add(a: SmallExact, b: &SmallExact) -> SmallExact {
    let sum = (|| {
        let ((sa, na, da), (sb, nb, db)) = (a.0?, b.0?);
        let g = gcd(da, db);
        let x = na.checked_mul(db / g)?;
        let y = nb.checked_mul(da / g)?;
        let d = da.checked_mul(db / g)?;
        Some(if sa == sb {
            SmallExact::new(sa, x.checked_add(y)?, d)
        } else if x >= y {
            SmallExact::new(sa, x - y, d)
        } else {
            SmallExact::new(sb, y - x, d)
        })
    })();
    sum.unwrap_or(SmallExact(None))
}

fn sub(a: SmallExact, b: &SmallExact) -> SmallExact {
    add(a, &-*b)
}

fn mul(a: SmallExact, b: &SmallExact) -> SmallExact {
    let prod = (|| {
        let ((sa, na, da), (sb, nb, db)) = (a.0?, b.0?);
        let (g1, g2) = (gcd(na, db).max(1), gcd(nb, da).max(1));
        let n = (na / g1).checked_mul(nb / g2)?;
        let d = (da / g2).checked_mul(db / g1)?;
        Some(SmallExact::new(sa != sb, n, d))
    })();
    prod.unwrap_or(SmallExact(None))
}

fn div(a: SmallExact, b: &SmallExact) -> SmallExact {
    match b.0 {
        Some((sb, nb, db)) if nb != 0 => mul(a, &SmallExact(Some((sb, db, nb)))),
        _ => SmallExact(None),
    }
}

macro_rules! small_op {
    ($tr:ident, $m:ident, $f:ident) => {
        impl $tr for SmallExact {
            type Output = SmallExact;
            fn $m(self, rhs: SmallExact) -> SmallExact {
                $f(self, &rhs)
            }
        }
        impl<'a> $tr<&'a SmallExact> for SmallExact {
            type Output = SmallExact;
            fn $m(self, rhs: &'a SmallExact) -> SmallExact {
                $f(self, rhs)
            }
        }
    };
}
small_op!(Add, add, add);
small_op!(Sub, sub, sub);
small_op!(Mul, mul, mul);
small_op!(Div, div, div);

impl Neg for SmallExact {
    type Output = SmallExact;
    fn neg(self) -> SmallExact {
        SmallExact(self.0.map(|(s, n, d)| (!s && n != 0, n, d)))
    }
}

impl Real for SmallExact {
    fn int(&self, n: i32) -> Self {
        SmallExact::new(n.is_negative(), u128::from(n.unsigned_abs()), 1)
    }
    fn f64_like(&self, x: f64) -> Self {
        SmallExact::from_f64(x)
    }
    fn sqrt(self) -> Self {
        match self.0 {
            Some((false, n, d)) => match (exact_isqrt(n), exact_isqrt(d)) {
                (Some(rn), Some(rd)) => SmallExact::new(false, rn, rd),
                _ => SmallExact(None),
            },
            _ => SmallExact(None),
        }
    }
    fn min(self, other: Self) -> Self {
        match self.cmp_real(&other) {
            Some(Ordering::Greater) => other,
            Some(_) => self,
            None => SmallExact(None),
        }
    }
    fn max(self, other: Self) -> Self {
        match self.cmp_real(&other) {
            Some(Ordering::Less) => other,
            Some(_) => self,
            None => SmallExact(None),
        }
    }
    fn sign(&self) -> Option<Ordering> {
        let (s, n, _) = self.0?;
        Some(if n == 0 {
            Ordering::Equal
        } else if s {
            Ordering::Less
        } else {
            Ordering::Greater
        })
    }
    fn to_f64_approx(&self) -> f64 {
        match self.0 {
            Some((s, n, d)) => {
                let v = n as f64 / d as f64;
                if s {
                    -v
                } else {
                    v
                }
            }
            None => f64::NAN,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminating_digits_are_the_exact_decimal() {
        // 199/10000 = 0.0199 (rho_ca at rho = 1/100, by hand): 0.199 x 10^-1; -7/40 =
        // -0.175; 0 is ("0", 1); 1/3 does not terminate; undecided has no digits.
        let d = |n: u128, d: u128, neg: bool| SmallExact::new(neg, n, d).terminating_digits();
        assert_eq!(d(199, 10_000, false), Some((false, "199".into(), -1)));
        assert_eq!(d(7, 40, true), Some((true, "175".into(), 0)));
        assert_eq!(d(0, 5, true), Some((false, "0".into(), 1)));
        assert_eq!(d(1, 3, false), None);
        assert_eq!(SmallExact::undecided().terminating_digits(), None);
    }
}

#[cfg(test)]
mod edge_tests {
    use super::*;

    fn q(neg: bool, n: u128, d: u128) -> Option<(bool, u128, u128)> {
        SmallExact::new(neg, n, d).value()
    }

    #[test]
    fn fractions_are_kept_in_lowest_terms_with_an_unsigned_zero() {
        assert_eq!(q(true, 6, 4), Some((true, 3, 2)));
        assert_eq!(q(true, 0, 5), Some((false, 0, 1)));
        assert_eq!(q(false, 7, 0), None);
        assert_eq!((-SmallExact::new(false, 0, 3)).value(), Some((false, 0, 1)));
        assert_eq!((-SmallExact::new(false, 2, 3)).value(), Some((true, 2, 3)));
        assert_eq!((-SmallExact::undecided()).value(), None);
        let x = SmallExact::new(false, 0, 1);
        assert_eq!(x.int(-3).value(), Some((true, 3, 1)));
        assert_eq!(x.int(i32::MIN).value(), Some((true, 1 << 31, 1)));
        assert_eq!(x.int(0).value(), Some((false, 0, 1)));
    }

    #[test]
    fn square_roots_are_taken_only_of_rational_squares_up_to_2_to_the_128() {
        let r = |n: u128, d: u128| SmallExact::new(false, n, d).sqrt().value();
        let big = u128::from(u64::MAX);
        assert_eq!(r(big * big, 1), Some((false, big, 1)));
        assert_eq!(r(big * big - 1, 1), None);
        assert_eq!(r(big * big + 1, 1), None);
        assert_eq!(r(u128::MAX, 1), None);
        assert_eq!(r(9, 4), Some((false, 3, 2)));
        assert_eq!(r(9, 2), None);
        assert_eq!(r(2, 9), None);
        assert_eq!(r(0, 1), Some((false, 0, 1)));
        assert_eq!(r(1, 1), Some((false, 1, 1)));
        assert_eq!(SmallExact::new(true, 4, 1).sqrt().value(), None);
        assert_eq!(exact_isqrt(15), None);
        assert_eq!(exact_isqrt(16), Some(4));
        assert_eq!(exact_isqrt(17), None);
    }

    #[test]
    fn a_double_is_its_exact_binary_value_within_128_bits() {
        let f = |x: f64| SmallExact::from_f64(x).value();
        assert_eq!(f(-1.5), Some((true, 3, 2)));
        assert_eq!(f(-0.0), Some((false, 0, 1)));
        assert_eq!(f(0.1), Some((false, 3_602_879_701_896_397, 1 << 55)));
        assert_eq!(f(2f64.powi(127)), Some((false, 1 << 127, 1)));
        assert_eq!(f(3.0 * 2f64.powi(126)), Some((false, 3 << 126, 1)));
        assert_eq!(f(3.0 * 2f64.powi(127)), None);
        assert_eq!(f(2f64.powi(128)), None);
        assert_eq!(f(2f64.powi(-127)), Some((false, 1, 1 << 127)));
        assert_eq!(f(2f64.powi(-128)), None);
        assert_eq!(f(f64::from_bits(1)), None);
        assert_eq!(f(f64::INFINITY), None);
        assert_eq!(f(f64::NAN), None);
        // Through Real: f64_like is the same conversion.
        let z = SmallExact::new(false, 0, 1);
        assert_eq!(z.f64_like(0.75).value(), Some((false, 3, 4)));
    }

    #[test]
    fn order_and_sign_are_exact_or_undecided() {
        let a = SmallExact::new(false, 1, 3);
        let b = SmallExact::new(true, 1, 2);
        let u = SmallExact::undecided();
        assert_eq!(a.min(b), b);
        assert_eq!(b.min(a), b);
        assert_eq!(a.max(b), a);
        assert_eq!(b.max(a), a);
        assert_eq!(a.min(a), a);
        assert_eq!(a.min(u), u);
        assert_eq!(u.max(a), u);
        assert_eq!(a.sign(), Some(Ordering::Greater));
        assert_eq!(b.sign(), Some(Ordering::Less));
        assert_eq!(SmallExact::new(true, 0, 2).sign(), Some(Ordering::Equal));
        assert_eq!(u.sign(), None);
        assert_eq!((a.to_f64_approx(), b.to_f64_approx()), (1.0 / 3.0, -0.5));
        assert!(u.to_f64_approx().is_nan());
    }

    #[test]
    fn arithmetic_gives_up_at_128_bits_instead_of_wrapping() {
        let max = SmallExact::new(false, u128::MAX, 1);
        let one = SmallExact::new(false, 1, 1);
        assert_eq!((max + one).value(), None);
        assert_eq!((max - one).value(), Some((false, u128::MAX - 1, 1)));
        assert_eq!((-max - one).value(), None);
        assert_eq!((max * SmallExact::new(false, 2, 1)).value(), None);
        // 2^127 * (1/2): the cross-reduction keeps it in range.
        let half = SmallExact::new(false, 1, 2);
        assert_eq!(
            (SmallExact::new(false, 1 << 127, 1) * half).value(),
            Some((false, 1 << 126, 1))
        );
        // Denominators whose least common multiple overflows.
        let p = SmallExact::new(false, 1, (1 << 127) - 1);
        let r = SmallExact::new(false, 1, 3);
        assert_eq!((p + r).value(), None);
        assert_eq!((one / SmallExact::new(false, 0, 1)).value(), None);
        assert_eq!((one / SmallExact::undecided()).value(), None);
        assert_eq!((SmallExact::undecided() * one).value(), None);
    }
}

#[cfg(all(test, feature = "mpfr"))]
mod gmp_tests {
    use super::*;
    use proptest::prelude::*;
    use rug::{Integer, Rational};

    fn exact(x: &SmallExact) -> Option<Rational> {
        let (neg, n, d) = x.value()?;
        let q = Rational::from((Integer::from(n), Integer::from(d)));
        Some(if neg { -q } else { q })
    }

    /// A fraction of random size: numerator and denominator of up to `bits` bits.
    fn fraction() -> impl Strategy<Value = SmallExact> {
        (
            any::<bool>(),
            1u32..=128,
            any::<u128>(),
            1u32..=128,
            any::<u128>(),
        )
            .prop_map(|(neg, nb, n, db, d)| {
                let mask = |b: u32, v: u128| if b == 128 { v } else { v & ((1u128 << b) - 1) };
                SmallExact::new(neg, mask(nb, n), mask(db, d).max(1))
            })
    }

    /// Every decided result is GMP's exact rational, and inputs of under 30 bits each
    /// are always decided (their results need at most 124 bits). 4000 pairs from a
    /// fixed ChaCha seed (the same pairs on every run).
    #[test]
    fn decided_results_are_gmps_and_small_ones_are_always_decided() {
        use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
        let config = Config {
            cases: 4000,
            failure_persistence: None,
            ..Config::default()
        };
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[17u8; 32]);
        let mut runner = TestRunner::new_with_rng(config, rng);
        runner
            .run(&(fraction(), fraction()), |(a, b)| {
                let (ea, eb) = (exact(&a).unwrap(), exact(&b).unwrap());
                let fits = |x: &SmallExact| {
                    let (_, n, d) = x.value().unwrap();
                    n < 1 << 30 && d < 1 << 30
                };
                let small = fits(&a) && fits(&b);
                let ops: [(&str, SmallExact, Option<Rational>); 4] = [
                    ("+", a + b, Some(ea.clone() + &eb)),
                    ("-", a - b, Some(ea.clone() - &eb)),
                    ("*", a * b, Some(ea.clone() * &eb)),
                    ("/", a / b, (eb != 0).then(|| ea.clone() / &eb)),
                ];
                for (op, got, want) in ops {
                    match (exact(&got), want) {
                        (Some(g), Some(w)) => prop_assert_eq!(g, w, "{:?} {} {:?}", a, op, b),
                        (Some(g), None) => {
                            prop_assert!(false, "{:?} {} {:?} = {} undefined", a, op, b, g)
                        }
                        (None, Some(_)) => prop_assert!(!small, "{:?} {} {:?} undecided", a, op, b),
                        (None, None) => {}
                    }
                }
                // The comparison is the sign of the difference: exact, or undecided with it.
                match a.cmp_real(&b) {
                    Some(o) => prop_assert_eq!(o, ea.cmp(&eb)),
                    None => prop_assert!((a - b).value().is_none() && !small),
                }
                let sq = a * a;
                if let Some(s) = exact(&sq.sqrt()) {
                    prop_assert_eq!(s, ea.clone().abs());
                } else {
                    prop_assert!(exact(&sq).is_none(), "sqrt of {:?}", sq);
                }
                Ok(())
            })
            .unwrap();
    }
}
