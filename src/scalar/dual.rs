//! [`Dual`]: forward-mode automatic differentiation over any [`Real`].
//!
//! `Dual { v, d }` stands for `v + d eps` with `eps^2 = 0`. Evaluating a generic formula
//! at `Dual { v: x, d: 1 }` gives the formula's value and its exact derivative (up to
//! the rounding of the underlying type) from the same code path. The extrema are
//! located by bracketing the sign change of this derivative (DESIGN.md section 2.5).

use super::Real;
use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A value and its derivative with respect to one input.
#[derive(Clone, Debug)]
pub struct Dual<T> {
    /// The value.
    pub v: T,
    /// The derivative.
    pub d: T,
}

impl<T: Real> Dual<T> {
    /// The independent variable `x` (derivative 1).
    pub fn variable(x: T) -> Self {
        let d = x.one_like();
        Dual { v: x, d }
    }
    /// A constant `x` (derivative 0).
    pub fn constant(x: T) -> Self {
        let d = x.zero_like();
        Dual { v: x, d }
    }
}

impl<T: Real> Add for Dual<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        self + &o
    }
}
impl<'a, T: Real> Add<&'a Dual<T>> for Dual<T> {
    type Output = Self;
    fn add(self, o: &'a Self) -> Self {
        Dual {
            v: self.v + &o.v,
            d: self.d + &o.d,
        }
    }
}
impl<T: Real> Sub for Dual<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self - &o
    }
}
impl<'a, T: Real> Sub<&'a Dual<T>> for Dual<T> {
    type Output = Self;
    fn sub(self, o: &'a Self) -> Self {
        Dual {
            v: self.v - &o.v,
            d: self.d - &o.d,
        }
    }
}
impl<T: Real> Mul for Dual<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self * &o
    }
}
impl<'a, T: Real> Mul<&'a Dual<T>> for Dual<T> {
    type Output = Self;
    fn mul(self, o: &'a Self) -> Self {
        // (u v)' = u' v + u v'
        let d = self.d * &o.v + self.v.clone() * &o.d;
        Dual {
            v: self.v * &o.v,
            d,
        }
    }
}
impl<T: Real> Div for Dual<T> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        self / &o
    }
}
impl<'a, T: Real> Div<&'a Dual<T>> for Dual<T> {
    type Output = Self;
    fn div(self, o: &'a Self) -> Self {
        // (u / v)' = (u' - (u / v) v') / v
        let q = self.v / &o.v;
        let d = (self.d - q.clone() * &o.d) / &o.v;
        Dual { v: q, d }
    }
}
impl<T: Real> Neg for Dual<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Dual {
            v: -self.v,
            d: -self.d,
        }
    }
}

impl<T: Real> Real for Dual<T> {
    fn int(&self, n: i32) -> Self {
        Dual::constant(self.v.int(n))
    }
    fn f64_like(&self, x: f64) -> Self {
        Dual::constant(self.v.f64_like(x))
    }
    fn sqrt(self) -> Self {
        // (sqrt u)' = u' / (2 sqrt u)
        let s = self.v.sqrt();
        let d = self.d / (s.clone() * &s.int(2));
        Dual { v: s, d }
    }
    fn min(self, other: Self) -> Self {
        match self.v.cmp_real(&other.v) {
            Some(Ordering::Greater) => other,
            _ => self,
        }
    }
    fn max(self, other: Self) -> Self {
        match self.v.cmp_real(&other.v) {
            Some(Ordering::Less) => other,
            _ => self,
        }
    }
    fn sign(&self) -> Option<Ordering> {
        self.v.sign()
    }
    fn to_f64_approx(&self) -> f64 {
        self.v.to_f64_approx()
    }
}
