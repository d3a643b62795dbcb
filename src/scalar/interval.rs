//! [`Interval`]: a proved enclosure `[lo, hi]` of MPFR floats with outward rounding.
//!
//! Every operation rounds `lo` down and `hi` up, so the exact result of the formula at
//! the exact inputs lies inside (a NaN end or the whole line marks "not decided"). The
//! golden tables take their digits from this type: a digit is printed only when both
//! ends round to it (Ziv's strategy, DESIGN.md section 3).

use super::Real;
use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};
use rug::float::{Round, Special};
use rug::ops::{AddAssignRound, AssignRound, DivAssignRound, MulAssignRound, SubAssignRound};
use rug::{Float, Rational};

/// A closed interval `[lo, hi]` of MPFR floats at one precision.
#[derive(Clone, Debug, PartialEq)]
pub struct Interval {
    lo: Float,
    hi: Float,
}

impl Interval {
    /// The point `x` (an `f64` is exact at 53 bits and more).
    pub fn from_f64(prec: u32, x: f64) -> Interval {
        let prec = prec.max(53);
        Interval {
            lo: Float::with_val(prec, x),
            hi: Float::with_val(prec, x),
        }
    }
    /// The tightest enclosure of the rational `q` at `prec` bits (a point when `q` is
    /// representable).
    pub fn from_rational(prec: u32, q: &Rational) -> Interval {
        let (lo, exactness) = Float::with_val_round(prec, q, Round::Down);
        let mut hi = lo.clone();
        if exactness != Ordering::Equal {
            // q lies strictly between lo and its successor.
            hi.next_up();
        }
        Interval { lo, hi }
    }
    /// The enclosure `[lo, hi]`; `None` unless `lo <= hi`.
    pub fn new(lo: Float, hi: Float) -> Option<Interval> {
        (lo <= hi).then_some(Interval { lo, hi })
    }
    /// The lower end.
    pub fn lo(&self) -> &Float {
        &self.lo
    }
    /// The upper end.
    pub fn hi(&self) -> &Float {
        &self.hi
    }
    /// The precision in bits.
    pub fn prec(&self) -> u32 {
        self.lo.prec()
    }
    /// `true` when `x` lies in `[lo, hi]`.
    pub fn contains(&self, x: &Float) -> bool {
        self.lo <= *x && *x <= self.hi
    }
    /// `true` when the interval is one point.
    pub fn is_point(&self) -> bool {
        self.lo == self.hi
    }
    /// `true` unless an end is NaN.
    pub fn is_valid(&self) -> bool {
        !self.lo.is_nan() && !self.hi.is_nan()
    }
    fn entire(prec: u32) -> Interval {
        Interval {
            lo: Float::with_val(prec, Special::NegInfinity),
            hi: Float::with_val(prec, Special::Infinity),
        }
    }
    fn nan(prec: u32) -> Interval {
        Interval {
            lo: Float::with_val(prec, Special::Nan),
            hi: Float::with_val(prec, Special::Nan),
        }
    }
    fn contains_zero(&self) -> bool {
        self.lo.cmp0() != Some(Ordering::Greater) && self.hi.cmp0() != Some(Ordering::Less)
    }
}

fn down<T>(prec: u32, v: T) -> Float
where
    Float: AssignRound<T, Round = Round, Ordering = Ordering>,
{
    Float::with_val_round(prec, v, Round::Down).0
}

fn up<T>(prec: u32, v: T) -> Float
where
    Float: AssignRound<T, Round = Round, Ordering = Ordering>,
{
    Float::with_val_round(prec, v, Round::Up).0
}

fn add(mut a: Interval, b: &Interval) -> Interval {
    a.lo.add_assign_round(&b.lo, Round::Down);
    a.hi.add_assign_round(&b.hi, Round::Up);
    a
}

fn sub(mut a: Interval, b: &Interval) -> Interval {
    a.lo.sub_assign_round(&b.hi, Round::Down);
    a.hi.sub_assign_round(&b.lo, Round::Up);
    a
}

fn min_of(v: [Float; 4]) -> Float {
    let [a, b, c, d] = v;
    let m1 = if a < b { a } else { b };
    let m2 = if c < d { c } else { d };
    if m1 < m2 {
        m1
    } else {
        m2
    }
}

fn max_of(v: [Float; 4]) -> Float {
    let [a, b, c, d] = v;
    let m1 = if a > b { a } else { b };
    let m2 = if c > d { c } else { d };
    if m1 > m2 {
        m1
    } else {
        m2
    }
}

/// `true` when both ends are non-negative and finite.
fn is_non_negative(a: &Interval) -> bool {
    a.lo.cmp0().is_some_and(|o| o != Ordering::Less) && a.hi.is_finite()
}

fn mul(mut a: Interval, b: &Interval) -> Interval {
    if is_non_negative(&a) && is_non_negative(b) {
        // Both non-negative and finite (the flow formulas' usual case): the ends are
        // lo*lo and hi*hi, the same as the four-product general case gives; computed in
        // place (no NaN can arise from finite non-negative ends).
        a.lo.mul_assign_round(&b.lo, Round::Down);
        a.hi.mul_assign_round(&b.hi, Round::Up);
        return a;
    }
    mul_general(&a, b)
}

/// The product from all four end products (any signs).
fn mul_general(a: &Interval, b: &Interval) -> Interval {
    let p = a.prec();
    let lows = [
        down(p, &a.lo * &b.lo),
        down(p, &a.lo * &b.hi),
        down(p, &a.hi * &b.lo),
        down(p, &a.hi * &b.hi),
    ];
    let highs = [
        up(p, &a.lo * &b.lo),
        up(p, &a.lo * &b.hi),
        up(p, &a.hi * &b.lo),
        up(p, &a.hi * &b.hi),
    ];
    if lows.iter().chain(highs.iter()).any(Float::is_nan) {
        // 0 * inf: not decided at this precision.
        return Interval::entire(p);
    }
    Interval {
        lo: min_of(lows),
        hi: max_of(highs),
    }
}

fn div(mut a: Interval, b: &Interval) -> Interval {
    let p = a.prec();
    if b.contains_zero() {
        if b.is_exact_zero() && !a.contains_zero() {
            // A non-zero number over an exact zero: an infinity of known sign.
            let s = if a.lo.cmp0() == Some(Ordering::Greater) {
                Special::Infinity
            } else {
                Special::NegInfinity
            };
            return Interval {
                lo: Float::with_val(p, s),
                hi: Float::with_val(p, s),
            };
        }
        if b.is_exact_zero() {
            return Interval::nan(p);
        }
        // A denominator that touches 0 at one end only: a half-line of known sign.
        let positive_a = a.lo.cmp0() == Some(Ordering::Greater);
        let negative_a = a.hi.cmp0() == Some(Ordering::Less);
        let inf = |s| Float::with_val(p, s);
        if b.lo.is_zero() && (positive_a || negative_a) {
            // b = [0, bh], bh > 0.
            return if positive_a {
                Interval {
                    lo: down(p, &a.lo / &b.hi),
                    hi: inf(Special::Infinity),
                }
            } else {
                Interval {
                    lo: inf(Special::NegInfinity),
                    hi: up(p, &a.hi / &b.hi),
                }
            };
        }
        if b.hi.is_zero() && (positive_a || negative_a) {
            // b = [bl, 0], bl < 0.
            return if positive_a {
                Interval {
                    lo: inf(Special::NegInfinity),
                    hi: up(p, &a.lo / &b.lo),
                }
            } else {
                Interval {
                    lo: down(p, &a.hi / &b.lo),
                    hi: inf(Special::Infinity),
                }
            };
        }
        return Interval::entire(p);
    }
    if is_non_negative(&a) && is_non_negative(b) && b.lo.cmp0() == Some(Ordering::Greater) {
        // a >= 0, b > 0, both finite: the ends are lo/hi and hi/lo, computed in place.
        a.lo.div_assign_round(&b.hi, Round::Down);
        a.hi.div_assign_round(&b.lo, Round::Up);
        return a;
    }
    div_general(&a, b)
}

/// The quotient from all four end quotients (`b` not containing 0).
fn div_general(a: &Interval, b: &Interval) -> Interval {
    let p = a.prec();
    let lows = [
        down(p, &a.lo / &b.lo),
        down(p, &a.lo / &b.hi),
        down(p, &a.hi / &b.lo),
        down(p, &a.hi / &b.hi),
    ];
    let highs = [
        up(p, &a.lo / &b.lo),
        up(p, &a.lo / &b.hi),
        up(p, &a.hi / &b.lo),
        up(p, &a.hi / &b.hi),
    ];
    if lows.iter().chain(highs.iter()).any(Float::is_nan) {
        return Interval::entire(p);
    }
    Interval {
        lo: min_of(lows),
        hi: max_of(highs),
    }
}

macro_rules! interval_op {
    ($tr:ident, $m:ident, $f:ident) => {
        impl $tr for Interval {
            type Output = Interval;
            fn $m(self, rhs: Interval) -> Interval {
                $f(self, &rhs)
            }
        }
        impl<'a> $tr<&'a Interval> for Interval {
            type Output = Interval;
            fn $m(self, rhs: &'a Interval) -> Interval {
                $f(self, rhs)
            }
        }
    };
}
interval_op!(Add, add, add);
interval_op!(Sub, sub, sub);
interval_op!(Mul, mul, mul);
interval_op!(Div, div, div);

impl Neg for Interval {
    type Output = Interval;
    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

impl Real for Interval {
    fn int(&self, n: i32) -> Self {
        let p = self.prec();
        Interval {
            lo: Float::with_val(p, n),
            hi: Float::with_val(p, n),
        }
    }
    fn f64_like(&self, x: f64) -> Self {
        Interval::from_f64(self.prec(), x)
    }
    fn sqrt(self) -> Self {
        let p = self.prec();
        if self.hi.cmp0() == Some(Ordering::Less) || !self.is_valid() {
            return Interval::nan(p);
        }
        let lo = if self.lo.cmp0() == Some(Ordering::Greater) {
            down(p, self.lo.sqrt_ref())
        } else {
            Float::with_val(p, 0)
        };
        Interval {
            lo,
            hi: up(p, self.hi.sqrt_ref()),
        }
    }
    fn min(self, other: Self) -> Self {
        if !self.is_valid() || !other.is_valid() {
            return Interval::nan(self.prec());
        }
        Interval {
            lo: if self.lo < other.lo {
                self.lo
            } else {
                other.lo
            },
            hi: if self.hi < other.hi {
                self.hi
            } else {
                other.hi
            },
        }
    }
    fn max(self, other: Self) -> Self {
        if !self.is_valid() || !other.is_valid() {
            return Interval::nan(self.prec());
        }
        Interval {
            lo: if self.lo > other.lo {
                self.lo
            } else {
                other.lo
            },
            hi: if self.hi > other.hi {
                self.hi
            } else {
                other.hi
            },
        }
    }
    fn sign(&self) -> Option<Ordering> {
        if !self.is_valid() {
            return None;
        }
        if self.lo.cmp0() == Some(Ordering::Greater) {
            Some(Ordering::Greater)
        } else if self.hi.cmp0() == Some(Ordering::Less) {
            Some(Ordering::Less)
        } else if self.lo.is_zero() && self.hi.is_zero() {
            Some(Ordering::Equal)
        } else {
            None
        }
    }
    fn to_f64_approx(&self) -> f64 {
        let mid = Float::with_val(self.prec(), &self.lo + &self.hi) / 2u32;
        mid.to_f64()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(Float::with_val(64, lo), Float::with_val(64, hi)).expect("lo <= hi")
    }

    #[test]
    fn non_negative_fast_paths_agree_with_the_four_end_products() {
        let ends = [
            0.0,
            1e-300,
            0.1,
            1.0 / 3.0,
            0.5,
            1.0,
            7.0,
            1e300,
            f64::INFINITY,
        ];
        let mut checked = 0;
        for (i, &a0) in ends.iter().enumerate() {
            for &a1 in &ends[i..] {
                for (j, &b0) in ends.iter().enumerate() {
                    for &b1 in &ends[j..] {
                        let (a, b) = (iv(a0, a1), iv(b0, b1));
                        let (fast, general) = (mul(a.clone(), &b), mul_general(&a, &b));
                        assert!(
                            fast == general || (!fast.is_valid() && !general.is_valid()),
                            "{a:?} * {b:?}: {fast:?} != {general:?}"
                        );
                        if !b.contains_zero() {
                            assert_eq!(div(a.clone(), &b), div_general(&a, &b), "{a:?} / {b:?}");
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 45 * 45);
    }
}
