//! [`Exact`]: exact rational evaluation of a generic formula.
//!
//! Rational inputs give rational flows for the rules without a square root, and for the
//! others exactly when the discriminant is a perfect square. Evaluating the one generic
//! formula in this type detects those cases, so that a value on a rounding boundary
//! (0, 1/4, a decimal tie) is printed exactly instead of being chased by ever narrower
//! intervals (DESIGN.md section 3, "Proved digits").

use super::Real;
use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};
use rug::{Integer, Rational};

/// An exact real: a rational, a signed infinity, or a marker that the value is not
/// rational (a square root of a non-square) or undefined.
#[derive(Clone, Debug, PartialEq)]
pub enum Exact {
    /// An exact rational.
    Rational(Rational),
    /// `+inf` (`true`) or `-inf` (`false`).
    Infinite(bool),
    /// The value involves the square root of a non-square rational: not rational.
    Irrational,
    /// Undefined (0/0, inf - inf, sqrt of a negative number).
    Undefined,
}

/// The exact rational `n / d`: the tests' one shorthand for an exact input or reference.
#[cfg(test)]
pub(crate) fn ratio(n: i64, d: i64) -> Exact {
    Exact::new(Rational::from((n, d)))
}

impl Exact {
    /// The rational `q`.
    pub fn new(q: Rational) -> Exact {
        Exact::Rational(q)
    }
    /// The rational value, if the value is one.
    pub fn as_rational(&self) -> Option<&Rational> {
        match self {
            Exact::Rational(q) => Some(q),
            _ => None,
        }
    }
}

fn sign_of(x: &Exact) -> Option<Ordering> {
    match x {
        Exact::Rational(q) => Some(q.cmp0()),
        Exact::Infinite(true) => Some(Ordering::Greater),
        Exact::Infinite(false) => Some(Ordering::Less),
        _ => None,
    }
}

impl Add<&Exact> for Exact {
    type Output = Exact;
    fn add(self, o: &Exact) -> Exact {
        match (self, o) {
            (Exact::Rational(a), Exact::Rational(b)) => Exact::Rational(a + b),
            (Exact::Undefined, _) | (_, Exact::Undefined) => Exact::Undefined,
            (Exact::Infinite(a), Exact::Infinite(b)) if a != *b => Exact::Undefined,
            (Exact::Infinite(a), _) => Exact::Infinite(a),
            (_, Exact::Infinite(b)) => Exact::Infinite(*b),
            _ => Exact::Irrational,
        }
    }
}
impl Neg for Exact {
    type Output = Exact;
    fn neg(self) -> Exact {
        match self {
            Exact::Rational(a) => Exact::Rational(-a),
            Exact::Infinite(s) => Exact::Infinite(!s),
            other => other,
        }
    }
}
impl Sub<&Exact> for Exact {
    type Output = Exact;
    fn sub(self, o: &Exact) -> Exact {
        self + &(-o.clone())
    }
}
impl Mul<&Exact> for Exact {
    type Output = Exact;
    fn mul(self, o: &Exact) -> Exact {
        use Ordering::Equal;
        match (&self, o) {
            (Exact::Rational(a), Exact::Rational(b)) => Exact::Rational(Rational::from(a * b)),
            (Exact::Undefined, _) | (_, Exact::Undefined) => Exact::Undefined,
            (Exact::Infinite(_), _) | (_, Exact::Infinite(_)) => {
                match (sign_of(&self), sign_of(o)) {
                    (Some(Equal), _) | (_, Some(Equal)) => Exact::Undefined,
                    (Some(x), Some(y)) => Exact::Infinite(x == y),
                    _ => Exact::Irrational,
                }
            }
            // At least one factor is irrational: the product is 0 only by a zero factor.
            _ => match (sign_of(&self), sign_of(o)) {
                (Some(Equal), _) | (_, Some(Equal)) => Exact::Rational(Rational::new()),
                _ => Exact::Irrational,
            },
        }
    }
}
impl Div<&Exact> for Exact {
    type Output = Exact;
    fn div(self, o: &Exact) -> Exact {
        match (self, o) {
            (Exact::Rational(a), Exact::Rational(b)) => {
                if b.cmp0() == Ordering::Equal {
                    match a.cmp0() {
                        Ordering::Equal => Exact::Undefined,
                        s => Exact::Infinite(s == Ordering::Greater),
                    }
                } else {
                    Exact::Rational(a / b)
                }
            }
            (Exact::Undefined, _) | (_, Exact::Undefined) => Exact::Undefined,
            (Exact::Rational(_), Exact::Infinite(_)) => Exact::Rational(Rational::new()),
            (Exact::Infinite(_), Exact::Infinite(_)) => Exact::Undefined,
            (Exact::Infinite(a), b) => match sign_of(b) {
                Some(Ordering::Greater) => Exact::Infinite(a),
                Some(Ordering::Less) => Exact::Infinite(!a),
                Some(Ordering::Equal) => Exact::Infinite(a),
                None => Exact::Irrational,
            },
            _ => Exact::Irrational,
        }
    }
}

macro_rules! by_value {
    ($tr:ident, $m:ident) => {
        impl $tr for Exact {
            type Output = Exact;
            fn $m(self, o: Exact) -> Exact {
                $tr::$m(self, &o)
            }
        }
    };
}
by_value!(Add, add);
by_value!(Sub, sub);
by_value!(Mul, mul);
by_value!(Div, div);

fn exact_sqrt(n: &Integer) -> Option<Integer> {
    n.is_perfect_square().then(|| n.clone().sqrt())
}

impl Real for Exact {
    fn int(&self, n: i32) -> Self {
        Exact::Rational(Rational::from(n))
    }
    fn f64_like(&self, x: f64) -> Self {
        match Rational::from_f64(x) {
            Some(q) => Exact::Rational(q),
            None if x.is_nan() => Exact::Undefined,
            None => Exact::Infinite(x > 0.0),
        }
    }
    fn sqrt(self) -> Self {
        match self {
            Exact::Rational(q) => {
                if q.cmp0() == Ordering::Less {
                    return Exact::Undefined;
                }
                match (exact_sqrt(q.numer()), exact_sqrt(q.denom())) {
                    (Some(n), Some(d)) => Exact::Rational(Rational::from((n, d))),
                    _ => Exact::Irrational,
                }
            }
            Exact::Infinite(true) => Exact::Infinite(true),
            Exact::Infinite(false) => Exact::Undefined,
            other => other,
        }
    }
    fn min(self, other: Self) -> Self {
        match self.cmp_real(&other) {
            Some(Ordering::Greater) => other,
            Some(_) => self,
            None => match (&self, &other) {
                (Exact::Undefined, _) | (_, Exact::Undefined) => Exact::Undefined,
                _ => Exact::Irrational,
            },
        }
    }
    fn max(self, other: Self) -> Self {
        match self.cmp_real(&other) {
            Some(Ordering::Less) => other,
            Some(_) => self,
            None => match (&self, &other) {
                (Exact::Undefined, _) | (_, Exact::Undefined) => Exact::Undefined,
                _ => Exact::Irrational,
            },
        }
    }
    fn sign(&self) -> Option<Ordering> {
        sign_of(self)
    }
    fn cmp_real(&self, other: &Self) -> Option<Ordering> {
        match (self, other) {
            (Exact::Rational(a), Exact::Rational(b)) => Some(a.cmp(b)),
            (Exact::Infinite(a), Exact::Infinite(b)) if a == b => Some(Ordering::Equal),
            (Exact::Infinite(a), Exact::Rational(_) | Exact::Infinite(_)) => Some(if *a {
                Ordering::Greater
            } else {
                Ordering::Less
            }),
            (Exact::Rational(_), Exact::Infinite(b)) => Some(if *b {
                Ordering::Less
            } else {
                Ordering::Greater
            }),
            _ => None,
        }
    }
    fn to_f64_approx(&self) -> f64 {
        match self {
            Exact::Rational(q) => q.to_f64(),
            Exact::Infinite(true) => f64::INFINITY,
            Exact::Infinite(false) => f64::NEG_INFINITY,
            _ => f64::NAN,
        }
    }
}
