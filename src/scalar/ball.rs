//! [`Ball`]: a value with a proved relative error bound, the fast paths of the correctly
//! rounded `f32`/`f64` formulas ([`super::rounding`]).
//!
//! A ball is a midpoint `M` (an `f64`, or a double-double [`Dd`]) and a radius `rad`
//! such that the real value it stands for is within `rad` of `M`. Every operation
//! evaluates the midpoint with a known relative rounding error `eta` (a property of the
//! midpoint type, derived at [`Mid::ETA`]) and propagates the radius by the rules
//! (DESIGN.md section 3, "Correct rounding"), with `X`, `Y` the midpoints, `rx`, `ry`
//! the radii and `Z` the computed result:
//!
//! | operation | new radius (before the final slack) |
//! |---|---|
//! | `x + y` | `rx + ry + eta abs(Z)` |
//! | `x y` | `abs(X) ry + abs(Y) rx + rx ry + eta abs(Z)` (+ `2^-1022` for an underflowing `rx ry`) |
//! | `x / y` (`abs(Y) > ry`) | `(rx + abs(Z) ry) / (abs(Y) - ry) + eta abs(Z)` |
//! | `sqrt(x)`, true `x >= 0` | `rx / sqrt(X) + eta abs(Z)` (`sqrt(rx)` at `X = 0`) |
//! | `min`, `max` | the picked value's radius when the order is proved, else the larger radius (both are 1-Lipschitz) |
//!
//! Each radius is evaluated in `f64` with rounding to nearest (a few roundings of
//! non-negative terms, each at most a factor `1 + 2^-53` low, and `|X| <= |lead| (1 +
//! 2^-52)`) and multiplied by [`SLACK`] `= 1 + 2^-46` (divisors by `1 - 2^-50` twice),
//! so the stored radius is an upper bound. Exact inputs have radius 0, so exact zeros
//! stay exact. A ball whose radius cannot be kept (a divisor that may be 0, a product or
//! quotient that underflowed to 0, a midpoint outside the range where its arithmetic
//! meets its bound, NaN or infinite) gets `rad = +inf`: *undecided*, and the caller moves
//! to the next level. Only additions, multiplications and (for `/` and `sqrt`) one
//! division per operation are spent on the radius.

use super::Real;
use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// `u = 2^-53`, the unit roundoff of `f64`.
pub const U: f64 = 1.0 / 9_007_199_254_740_992.0;

/// The factor that makes an `f64`-evaluated radius an upper bound: `1 + 2^-46`.
pub const SLACK: f64 = 1.0 + 1.0 / 70_368_744_177_664.0;

/// A midpoint type: an approximation of a real with a known relative rounding error per
/// operation, valid while [`Mid::in_range`] holds.
pub trait Mid: Copy + core::fmt::Debug {
    /// The relative error of one operation (`+ - * / sqrt`), as a multiple of nothing:
    /// `|computed - exact| <= ETA |exact|` for results in range.
    const ETA: f64;
    /// The exact midpoint of an `f64`.
    fn of(x: f64) -> Self;
    /// The rounded sum.
    fn add(self, o: Self) -> Self;
    /// The rounded product.
    fn mul(self, o: Self) -> Self;
    /// The rounded quotient.
    fn div(self, o: Self) -> Self;
    /// The rounded square root of a positive midpoint.
    fn sqrt(self) -> Self;
    /// The exact negation.
    fn neg(self) -> Self;
    /// The leading `f64` (`hi`): within a factor `1 +- 2^-52` of the value.
    fn lead(self) -> f64;
    /// `true` when the operations producing and using this value are within their error
    /// bound: zero, or a normal magnitude inside the type's safe range.
    fn in_range(self) -> bool;
    /// The exact comparison of two midpoints.
    fn cmp_mid(self, o: Self) -> Option<Ordering>;
}

impl Mid for f64 {
    /// IEEE 754 rounds each operation correctly: `|fl(z) - z| <= u |z|` for normal `z`.
    const ETA: f64 = U;
    #[inline]
    fn of(x: f64) -> f64 {
        x
    }
    #[inline]
    fn add(self, o: f64) -> f64 {
        self + o
    }
    #[inline]
    fn mul(self, o: f64) -> f64 {
        self * o
    }
    #[inline]
    fn div(self, o: f64) -> f64 {
        self / o
    }
    #[inline]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline]
    fn neg(self) -> f64 {
        -self
    }
    #[inline]
    fn lead(self) -> f64 {
        self
    }
    /// Zero or `2^-960 <= |x| <= 2^960`: a result in this range was rounded as a normal
    /// number (bound `u`), and `eta |Z| >= 2^-1013` stays normal in the radius.
    #[inline]
    fn in_range(self) -> bool {
        const LO: f64 = f64::from_bits((1023 - 960) << 52); // 2^-960
        const HI: f64 = f64::from_bits((1023 + 960) << 52); // 2^960
        self == 0.0 || (LO..=HI).contains(&self.abs())
    }
    #[inline]
    fn cmp_mid(self, o: f64) -> Option<Ordering> {
        self.partial_cmp(&o)
    }
}

/// A double-double `hi + lo` with `hi = fl(hi + lo)`, unscaled: exact error-free
/// transformations need every magnitude inside `[2^-900, 2^900]` (zero allowed), which
/// [`Mid::in_range`] checks; outside it the ball is undecided (the scaled
/// [`super::Wide`] and MPFR take over).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dd {
    /// The leading part.
    pub hi: f64,
    /// The trailing part, `|lo| <= ulp(hi)/2`.
    pub lo: f64,
}

// The error-free transformations (TwoSum, Fast2Sum, TwoProd: exact when the product does
// not underflow, `|a b| >= 2^-969`) are `Wide`'s own.
use super::wide::{quick_two_sum as fast_two_sum, two_prod, two_sum};

impl Mid for Dd {
    /// `16 u^2` for every operation, above each derived bound (`u = 2^-53`, every
    /// magnitude in range, so each `f64` step rounds with relative error at most `u`
    /// and the error-free transformations are exact):
    /// - `+`: AccurateDWPlusDW (Joldes, Muller and Popescu, "Tight and rigorous error
    ///   bounds for basic building blocks of double-word arithmetic", ACM TOMS 44(2),
    ///   2017, Algorithm 6): at most `3u^2 + 13u^3`;
    /// - `*`: `hi = TwoProd(xh, yh)`, `lo += fl(fl(xh yl) + fl(xl yh))`, Fast2Sum;
    ///   derived here: the dropped `xl yl` (`u^2`), the two products (`u^2` each), their
    ///   sum (`2u^2`) and the final addition (`3u^2`), in units of `|xh yh|`:
    ///   at most `8u^2 (1 + 4u)`;
    /// - `/`: `qh = fl(xh/yh)`, the residual `r = ((xh - p) - e + xl) - fl(qh yl)` with
    ///   `p + e = qh yh` exactly (`xh - p` exact by Sterbenz), `ql = fl(r/yh)`;
    ///   derived here: `|r - R| <= 7u^2 |xh|` for the exact residual `R = X - qh Y`,
    ///   `|1/Y - 1/yh| <= u/|Y|` costs `3u^2`, the last division `3u^2`: at most
    ///   `13u^2 (1 + u)^5 / (1 - u)`;
    /// - `sqrt`: `sh = fl(sqrt(xh))`, `r = ((xh - p) - e) + xl` with `p + e = sh^2`,
    ///   `sl = fl(r / (2 sh))`; derived here: the residual's rounding (`5u^2 |xh|`),
    ///   the last division (`3u^2 |xh|`), halved by `2 sh`, plus the dropped Taylor term
    ///   `R^2 / (8 sh^3) <= 1.14 u^2 sh`: at most `5.2u^2 sqrt(X)`.
    const ETA: f64 = 16.0 * U * U;
    #[inline]
    fn of(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    #[inline]
    fn add(self, o: Dd) -> Dd {
        let (sh, sl) = two_sum(self.hi, o.hi);
        let (th, tl) = two_sum(self.lo, o.lo);
        let (vh, vl) = fast_two_sum(sh, sl + th);
        let (hi, lo) = fast_two_sum(vh, tl + vl);
        Dd { hi, lo }
    }
    #[inline]
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        let (hi, lo) = fast_two_sum(p, e + (self.hi * o.lo + self.lo * o.hi));
        Dd { hi, lo }
    }
    #[inline]
    fn div(self, o: Dd) -> Dd {
        let qh = self.hi / o.hi;
        let (p, e) = two_prod(qh, o.hi);
        let r = (((self.hi - p) - e) + self.lo) - qh * o.lo;
        let (hi, lo) = fast_two_sum(qh, r / o.hi);
        Dd { hi, lo }
    }
    #[inline]
    fn sqrt(self) -> Dd {
        if self.hi <= 0.0 {
            return Dd {
                hi: f64::sqrt(self.hi),
                lo: 0.0,
            };
        }
        let sh = f64::sqrt(self.hi);
        let (p, e) = two_prod(sh, sh);
        let r = ((self.hi - p) - e) + self.lo;
        let (hi, lo) = fast_two_sum(sh, r / (2.0 * sh));
        Dd { hi, lo }
    }
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    #[inline]
    fn lead(self) -> f64 {
        self.hi
    }
    /// Zero or `2^-900 <= |hi| <= 2^900`: then every product, quotient and error term
    /// of two such values is normal (at least `2^-900 2^-106`), so TwoProd is exact.
    #[inline]
    fn in_range(self) -> bool {
        const LO: f64 = f64::from_bits((1023 - 900) << 52); // 2^-900
        const HI: f64 = f64::from_bits((1023 + 900) << 52); // 2^900
        self.hi == 0.0 || (LO..=HI).contains(&self.hi.abs())
    }
    #[inline]
    fn cmp_mid(self, o: Dd) -> Option<Ordering> {
        match self.hi.partial_cmp(&o.hi)? {
            Ordering::Equal => self.lo.partial_cmp(&o.lo),
            other => Some(other),
        }
    }
}

/// A real `x` with `|x - mid| <= rad`, the radius propagated by the rules of the module
/// documentation. `rad = +inf` (or NaN) means undecided.
#[derive(Clone, Copy, Debug)]
pub struct Ball<M: Mid> {
    mid: M,
    rad: f64,
}

/// `2^-1022`: covers a radius term that underflows (`rx ry`), far below the rounding
/// term `eta |Z| >= 2^-1013` of any in-range result.
const TINY: f64 = f64::MIN_POSITIVE;

/// `1 - 2^-50`: makes an `f64`-evaluated divisor a lower bound (two roundings of at most
/// a factor `1 + 2^-53` each, and `|Y| >= |lead| (1 - 2^-52)`).
const LOWER: f64 = 1.0 - 1.0 / 1_125_899_906_842_624.0;

impl<M: Mid> Ball<M> {
    /// The exact `f64` `x` (`rad = 0`); undecided outside the midpoint's range.
    #[inline]
    pub fn exact(x: f64) -> Ball<M> {
        let mid = M::of(x);
        let rad = if x.is_finite() && mid.in_range() {
            0.0
        } else {
            f64::INFINITY
        };
        Ball { mid, rad }
    }

    /// A ball of the given midpoint and radius (a proved bound on the distance of the
    /// value it stands for); undecided outside the midpoint's range.
    #[inline]
    pub fn with_radius(mid: M, rad: f64) -> Ball<M> {
        Ball::checked(mid, rad)
    }

    /// The midpoint.
    #[inline]
    pub fn mid(&self) -> M {
        self.mid
    }

    /// The radius: a proved bound on `|x - mid|` (`+inf` or NaN: undecided).
    #[inline]
    pub fn rad(&self) -> f64 {
        self.rad
    }

    /// `true` for the exact zero.
    #[inline]
    fn is_zero(&self) -> bool {
        self.rad == 0.0 && self.mid.lead() == 0.0
    }

    /// A result: its radius, or undecided when the midpoint left the range.
    #[inline]
    fn checked(mid: M, rad: f64) -> Ball<M> {
        let rad = if mid.in_range() { rad } else { f64::INFINITY };
        Ball { mid, rad }
    }

    #[inline]
    fn add_ball(self, o: Ball<M>) -> Ball<M> {
        let mid = self.mid.add(o.mid);
        let rad = (self.rad + o.rad + M::ETA * mid.lead().abs()) * SLACK;
        Ball::checked(mid, rad)
    }
}

impl<M: Mid> Add<&Ball<M>> for Ball<M> {
    type Output = Ball<M>;
    #[inline]
    fn add(self, o: &Ball<M>) -> Ball<M> {
        self.add_ball(*o)
    }
}

impl<M: Mid> Sub<&Ball<M>> for Ball<M> {
    type Output = Ball<M>;
    #[inline]
    fn sub(self, o: &Ball<M>) -> Ball<M> {
        self.add_ball(-*o)
    }
}

impl<M: Mid> Mul<&Ball<M>> for Ball<M> {
    type Output = Ball<M>;
    #[inline]
    fn mul(self, o: &Ball<M>) -> Ball<M> {
        let mid = self.mid.mul(o.mid);
        let (ax, ay) = (self.mid.lead().abs(), o.mid.lead().abs());
        let rad = if self.is_zero() || o.is_zero() {
            0.0
        } else if mid.lead() == 0.0 && ax != 0.0 && ay != 0.0 {
            // A product of non-zero midpoints that underflowed to 0. (A zero midpoint
            // with a radius, such as an inexact difference of equal values, gives the
            // exact product 0 and the radius below.)
            f64::INFINITY
        } else {
            (ax * o.rad + ay * self.rad + self.rad * o.rad + M::ETA * mid.lead().abs()) * SLACK
                + TINY
        };
        Ball::checked(mid, rad)
    }
}

impl<M: Mid> Div<&Ball<M>> for Ball<M> {
    type Output = Ball<M>;
    #[inline]
    fn div(self, o: &Ball<M>) -> Ball<M> {
        let mid = self.mid.div(o.mid);
        // |x/y - X/Y| <= (rx + |X/Y| ry) / (|Y| - ry), for |Y| > ry.
        let den = (o.mid.lead().abs() * LOWER - o.rad) * LOWER;
        let z = mid.lead().abs();
        let rad = if self.is_zero() && den > 0.0 {
            0.0
        } else if den > 0.0 && z != 0.0 {
            ((self.rad + z * o.rad) * SLACK / den + M::ETA * z) * SLACK
        } else {
            // A divisor that may be 0, or a quotient that underflowed to 0.
            f64::INFINITY
        };
        Ball::checked(mid, rad)
    }
}

impl<M: Mid> Neg for Ball<M> {
    type Output = Ball<M>;
    #[inline]
    fn neg(self) -> Ball<M> {
        Ball {
            mid: self.mid.neg(),
            rad: self.rad,
        }
    }
}

macro_rules! by_value {
    ($tr:ident, $f:ident) => {
        impl<M: Mid> $tr for Ball<M> {
            type Output = Ball<M>;
            #[inline]
            fn $f(self, o: Ball<M>) -> Ball<M> {
                <Ball<M> as $tr<&Ball<M>>>::$f(self, &o)
            }
        }
    };
}
by_value!(Add, add);
by_value!(Sub, sub);
by_value!(Mul, mul);
by_value!(Div, div);

impl<M: Mid> Real for Ball<M> {
    #[inline]
    fn int(&self, n: i32) -> Self {
        Ball::exact(n as f64)
    }
    #[inline]
    fn f64_like(&self, x: f64) -> Self {
        Ball::exact(x)
    }
    /// For a true radicand `x >= 0` (every radicand of the crate's formulas is one by
    /// construction): `|sqrt(x) - sqrt(X)| = |x - X| / (sqrt(x) + sqrt(X)) <= rx /
    /// sqrt(X)`, and `<= sqrt(rx)` at `X = 0`.
    #[inline]
    fn sqrt(self) -> Self {
        let lead = self.mid.lead();
        if lead == 0.0 {
            let rad = if self.rad == 0.0 {
                0.0
            } else {
                f64::sqrt(self.rad) * SLACK
            };
            return Ball { mid: self.mid, rad };
        }
        let mid = self.mid.sqrt();
        if lead.partial_cmp(&0.0) != Some(Ordering::Greater) {
            return Ball {
                mid,
                rad: f64::INFINITY,
            };
        }
        let z = mid.lead();
        let rad = (self.rad / (z * LOWER * LOWER) + M::ETA * z) * SLACK;
        Ball::checked(mid, rad)
    }
    /// The proved smaller value with its radius, or (order unknown) the pick of the
    /// midpoints with the larger radius (`min` is 1-Lipschitz in each argument).
    #[inline]
    fn min(self, other: Self) -> Self {
        pick(self, other, Ordering::Less)
    }
    /// As [`Real::min`].
    #[inline]
    fn max(self, other: Self) -> Self {
        pick(self, other, Ordering::Greater)
    }
    #[inline]
    fn sign(&self) -> Option<Ordering> {
        let lead = self.mid.lead();
        if self.is_zero() {
            Some(Ordering::Equal)
        } else if lead.abs() * LOWER > self.rad {
            lead.partial_cmp(&0.0)
        } else {
            None
        }
    }
    #[inline]
    fn to_f64_approx(&self) -> f64 {
        self.mid.lead()
    }
}

/// `min` (`want = Less`) or `max` (`want = Greater`) of two balls. When the order of
/// the two values is proved (the ball of their difference excludes 0), the result is
/// that value with its own radius; otherwise the pick of the midpoints with the larger
/// radius (`min` and `max` are 1-Lipschitz in each argument).
#[inline]
fn pick<M: Mid>(a: Ball<M>, b: Ball<M>, want: Ordering) -> Ball<M> {
    if let Some(order) = (a - b).sign() {
        return if order == want || order == Ordering::Equal {
            a
        } else {
            b
        };
    }
    let rad = a.rad.max(b.rad);
    match a.mid.cmp_mid(b.mid) {
        Some(order) => Ball {
            mid: if order == want || order == Ordering::Equal {
                a.mid
            } else {
                b.mid
            },
            rad,
        },
        None => Ball {
            mid: a.mid,
            rad: f64::NAN,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dd(b: &Ball<Dd>) -> (f64, f64) {
        (b.mid().hi, b.mid().lo)
    }

    #[test]
    fn exact_inputs_and_exact_cancellation_are_exact() {
        // 0.75 - 0.75 = 0 exactly; 0.5 + 0.25 exact in a double-double; the radius
        // stays 0 only for the exact zero (a sum's radius gains eta |Z| otherwise).
        let a = Ball::<Dd>::exact(0.75);
        let z = a - a;
        assert_eq!(z.rad(), 0.0);
        assert_eq!(z.sign(), Some(Ordering::Equal));
        let s = Ball::<Dd>::exact(0.5) + Ball::exact(0.25);
        assert_eq!(dd(&s), (0.75, 0.0));
        assert!(s.rad() > 0.0 && s.rad() < 1e-30, "{}", s.rad());
    }

    #[test]
    fn a_product_with_a_zero_midpoint_is_a_small_ball_around_zero() {
        // 0.5 + 0 carries a rounding radius (the rule adds eta |Z|) though its midpoint is
        // exactly 0.5; minus the exact 0.5 its midpoint is exactly 0 with that radius.
        // The product of two such is 0 within the product of the radii (plus the 2^-1022
        // floor), not undecided as a product that underflowed would be.
        let half = Ball::<Dd>::exact(0.5);
        let zero = (half + Ball::exact(0.0)) - half;
        assert_eq!(dd(&zero), (0.0, 0.0));
        assert!(zero.rad() > 0.0 && zero.rad() < 1e-30, "{}", zero.rad());
        let sq = zero * zero;
        assert_eq!(dd(&sq), (0.0, 0.0));
        assert!(
            sq.rad() <= 2.0 * zero.rad() * zero.rad() + f64::MIN_POSITIVE,
            "{}",
            sq.rad()
        );
        let scaled = zero * Ball::exact(3.0);
        assert!(scaled.rad() >= 3.0 * zero.rad() && scaled.rad() < 4.0 * zero.rad());
        // A true underflow of non-zero midpoints stays undecided.
        let tiny = Ball::<f64>::exact(1e-200) + Ball::exact(0.0);
        assert!(!(tiny * tiny).rad().is_finite());
    }

    #[test]
    fn an_inexact_cancellation_is_undecided() {
        // (1/3) * 3 - 1: the midpoints cancel to 0 or about 1e-33; the radius (about
        // 16 u^2) covers the unknown true residual, so the sign is unknown, not 0.
        let third = Ball::<Dd>::exact(1.0) / Ball::exact(3.0);
        let back = third * Ball::exact(3.0) - Ball::exact(1.0);
        assert!(back.rad() > 0.0 && back.rad() < 1e-29, "{}", back.rad());
        assert!(back.mid().hi.abs() <= back.rad(), "{:?}", back);
        assert_eq!(back.sign(), None);
    }

    #[test]
    fn one_third_is_enclosed_to_about_100_bits() {
        // 1/3 = 0x1.5555...p-2: hi + lo against the exact value, by hand: 3 (hi + lo) - 1
        // is the residual; its size shows the accuracy, the bound covers it.
        let third = Ball::<Dd>::exact(1.0) / Ball::exact(3.0);
        let (hi, lo) = dd(&third);
        assert_eq!(hi, 1.0 / 3.0);
        let (p, e) = two_prod(3.0, hi);
        let residual = ((p - 1.0) + e) + 3.0 * lo;
        assert!(
            residual.abs() / 3.0 <= third.rad(),
            "{residual:e} {}",
            third.rad()
        );
        assert!(third.rad() < 2f64.powi(-100), "{}", third.rad());
    }

    #[test]
    fn square_roots_and_range_guards() {
        let two = Ball::<Dd>::exact(2.0);
        let s = two.sqrt();
        // sqrt(2) = 1.4142135623730950488016887242096980785696... (by hand, mpmath
        // digits): the double-double hi is the correctly rounded double.
        assert_eq!(dd(&s).0, std::f64::consts::SQRT_2);
        assert!(s.rad() < 2f64.powi(-100));
        // Outside the range of exact error-free transformations: undecided.
        let tiny = Ball::<Dd>::exact(1e-300);
        assert!(tiny.rad().is_infinite());
        let neg = Ball::<Dd>::exact(-4.0).sqrt();
        assert!(neg.mid().hi.is_nan());
        let f = Ball::<f64>::exact(1e-200) * Ball::exact(1e-200);
        assert!(f.rad().is_infinite(), "an f64 product below 2^-960");
        let g = Ball::<f64>::exact(1e-300) * Ball::exact(1e-300);
        assert!(
            g.rad().is_infinite(),
            "an f64 product that underflowed to 0"
        );
    }

    #[test]
    #[cfg(feature = "mpfr")]
    fn f64_quotients_contain_the_exact_value_down_to_subnormal_results() {
        // The relative bound eta |Z| of a rounded quotient holds only for a normal result
        // (a subnormal one is rounded to a multiple of 2^-1074, an absolute error up to
        // 2^-1075): below the f64 midpoint's range [2^-960, 2^960] the ball must be
        // undecided, or it would exclude its own exact value. Checked against the exact
        // rational quotient, for in-range inputs whose quotient is normal, below the
        // range but normal, and subnormal (3/7 has no finite binary expansion, so every
        // quotient here is inexact).
        use rug::Rational;
        let p2 = |k: i32| 2f64.powi(k);
        for (a, b, in_range) in [
            (3.0, 7.0, true),
            (3.0 * p2(-900), 7.0, true),
            (3.0 * p2(-900), 7.0 * p2(90), false),
            (3.0 * p2(-900), 7.0 * p2(150), false),
            (3.0 * p2(-940), 7.0 * p2(120), false),
        ] {
            let q = Ball::<f64>::exact(a) / Ball::exact(b);
            assert_eq!(q.rad().is_finite(), in_range, "{a:e} / {b:e}: {q:?}");
            if q.rad().is_finite() {
                let exact = Rational::from_f64(a).unwrap() / Rational::from_f64(b).unwrap();
                let err = (exact - Rational::from_f64(q.mid()).unwrap()).abs();
                assert!(
                    err <= Rational::from_f64(q.rad()).unwrap(),
                    "{a:e} / {b:e}: error {} > radius {:e}",
                    err.to_f64(),
                    q.rad()
                );
            }
        }
    }

    #[test]
    #[cfg(feature = "mpfr")]
    fn square_roots_contain_the_exact_root_at_any_size() {
        // The radius rx / sqrt(X) + eta |Z| must cover the double-double root's own error,
        // which grows with the root: the 256-bit MPFR root lies inside the ball, for small
        // and large radicands (a radius that shrank with |Z| would miss at 2e6).
        for x in [2.0, 3.0, 0.7, 2e6, 3e-6, 12345.678] {
            // The f64 midpoint's root errs by up to half an ulp: sqrt(2) by 0.44 ulp, or
            // 0.62 u |Z| (by hand, 50 digits), so a rounding term that shrank with |Z|
            // (u / |Z|) would miss it.
            let s = Ball::<f64>::exact(x).sqrt();
            let exact = rug::Float::with_val(256, x).sqrt();
            let err = rug::Float::with_val(256, &exact - s.mid()).abs().to_f64();
            assert!(
                err <= s.rad(),
                "f64 sqrt({x}): error {err:e} > radius {:e}",
                s.rad()
            );
            let s = Ball::<Dd>::exact(x).sqrt();
            let exact = rug::Float::with_val(256, x).sqrt();
            let mid = rug::Float::with_val(256, s.mid().hi) + s.mid().lo;
            let err = rug::Float::with_val(256, &exact - &mid).abs().to_f64();
            assert!(
                err <= s.rad(),
                "sqrt({x}): error {err:e} > radius {:e}",
                s.rad()
            );
            assert!(
                s.rad() <= 2f64.powi(-100) * x.sqrt(),
                "sqrt({x}): {:e}",
                s.rad()
            );
        }
    }

    #[test]
    #[cfg(feature = "mpfr")]
    fn the_root_of_a_cancelled_radicand_contains_the_exact_root() {
        // x = (1 + 2^-30/3) - 1 = 2^-30/3: the sum with 1 rounds away the low bits of
        // 2^-30/3 (about 2^-52/3 in f64, 2^-106/3 in double-double), so the difference's
        // midpoint is off by far more than the root's own rounding, and the radius must
        // carry rx / sqrt(X) (about 1e-11 in f64) below sqrt(X) = 1.8e-5 < 1. The 256-bit
        // MPFR root of the exact rational lies inside the ball, for both midpoint types.
        use rug::{Float, Rational};
        fn check<M: Mid>(lead: impl Fn(&Ball<M>) -> Float) {
            let third = Ball::<M>::exact(2f64.powi(-30)) / Ball::exact(3.0);
            let x = (Ball::exact(1.0) + third) - Ball::exact(1.0);
            assert!(x.rad() > 0.0 && x.rad().is_finite(), "{x:?}");
            let s = x.sqrt();
            let exact = Float::with_val(256, Rational::from((1, 3u64 << 30))).sqrt();
            let err = Float::with_val(256, &exact - lead(&s)).abs().to_f64();
            assert!(
                err > 0.0 && err <= s.rad(),
                "error {err:e}, radius {:e}",
                s.rad()
            );
            // The propagated part is what covers it: the root's rounding alone
            // (eta |Z|) is far smaller than the error.
            assert!(err > 1e6 * M::ETA * s.mid().lead(), "{err:e}");
        }
        check::<f64>(|b| Float::with_val(256, b.mid()));
        check::<Dd>(|b| Float::with_val(256, b.mid().hi) + b.mid().lo);
    }

    #[test]
    fn double_double_midpoints_negate_and_compare_by_both_parts() {
        let tiny = 2f64.powi(-60);
        let x = Dd { hi: 1.0, lo: tiny };
        let n = Mid::neg(x);
        assert_eq!((n.hi, n.lo), (-1.0, -tiny));
        let below = Dd { hi: 1.0, lo: -tiny };
        assert_eq!(x.cmp_mid(below), Some(Ordering::Greater));
        assert_eq!(below.cmp_mid(x), Some(Ordering::Less));
        assert_eq!(x.cmp_mid(x), Some(Ordering::Equal));
        assert_eq!(x.cmp_mid(Dd { hi: 2.0, lo: -tiny }), Some(Ordering::Less));
        assert_eq!(
            x.cmp_mid(Dd {
                hi: f64::NAN,
                lo: 0.0
            }),
            None
        );
    }

    #[test]
    fn the_root_of_an_exact_square_is_its_root_within_the_roots_rounding() {
        // sqrt(4) = 2 and sqrt(2.25) = 1.5 are exact: the ball's midpoint is the root and
        // its radius at most the rounding bound eta |Z| (with the radius's slack).
        fn check<M: Mid>(lead: impl Fn(&Ball<M>) -> f64) {
            for (x, root) in [(4.0, 2.0), (2.25, 1.5)] {
                let s = Ball::<M>::exact(x).sqrt();
                assert_eq!(lead(&s), root);
                assert!(
                    s.rad() <= M::ETA * root * (1.0 + 2f64.powi(-45)),
                    "{:e}",
                    s.rad()
                );
            }
        }
        check::<f64>(|b| b.mid());
        check::<Dd>(|b| b.mid().hi + b.mid().lo);
    }

    #[test]
    fn the_root_of_an_inexact_zero_is_zero_within_the_root_of_its_radius() {
        // (0.5 + 0) - 0.5 has midpoint 0 and a radius r (about 1e-32): the true radicand
        // is in [0, r], so the root is in [0, sqrt(r)], and the ball says so with the
        // slack of the radius's own rounding (1 + 2^-46), not wider.
        let half = Ball::<Dd>::exact(0.5);
        let zero = (half + Ball::exact(0.0)) - half;
        let s = zero.sqrt();
        assert_eq!(dd(&s), (0.0, 0.0));
        let root = zero.rad().sqrt();
        assert!(
            s.rad() >= root && s.rad() <= root * (1.0 + 2f64.powi(-45)),
            "{s:?}"
        );
        // The exact zero's root is the exact zero.
        assert_eq!(Ball::<Dd>::exact(0.0).sqrt().rad(), 0.0);
    }

    #[test]
    fn a_ball_reaching_zero_has_no_sign() {
        // |x - X| <= rad with rad >= |X| holds x = 0: the sign is unknown; a radius a
        // little below |X| proves it, in both midpoint types and both signs.
        fn check<M: Mid>() {
            for s in [1.0, -1.0] {
                let touching = Ball::<M>::with_radius(M::of(s), 1.0);
                assert_eq!(touching.sign(), None, "{touching:?}");
                let inside = Ball::<M>::with_radius(M::of(s), 0.75);
                assert_eq!(inside.sign(), s.partial_cmp(&0.0), "{inside:?}");
            }
        }
        check::<f64>();
        check::<Dd>();
    }

    #[test]
    fn quotients_are_as_tight_as_their_bound() {
        // Exact inputs: the radius is the quotient's own rounding eta |Z| (times the
        // slack), in both midpoint types. Wide inputs: (1 +- 1/2) / (2 +- 1/2) reaches
        // 1.5 / 1.5 = 1 from the midpoint 1/2, and the bound (rx + |Z| ry) / (|Y| - ry)
        // = (1/2 + 1/4) / (3/2) is exactly that 1/2: the radius is 1/2 within the slack.
        // The exact zero over a ball away from 0 is the exact zero.
        fn check<M: Mid>() {
            let third = Ball::<M>::exact(1.0) / Ball::exact(3.0);
            let z = third.mid().lead().abs();
            assert!(
                third.rad() >= M::ETA * z && third.rad() <= M::ETA * z * 1.0001,
                "{third:?}"
            );
            let x = Ball::<M>::with_radius(M::of(1.0), 0.5);
            let y = Ball::<M>::with_radius(M::of(2.0), 0.5);
            let q = x / y;
            assert_eq!(q.mid().lead(), 0.5);
            assert!(
                q.rad() >= 0.5 && q.rad() <= 0.5 * (1.0 + 2f64.powi(-40)),
                "{q:?}"
            );
            let zero = Ball::<M>::exact(0.0) / y;
            assert_eq!((zero.mid().lead(), zero.rad()), (0.0, 0.0), "{zero:?}");
            assert_eq!(zero.sign(), Some(Ordering::Equal));
        }
        check::<f64>();
        check::<Dd>();
    }

    #[test]
    fn a_quotient_by_a_divisor_near_zero_contains_the_quotient_at_its_edge() {
        // 1 / Y for Y = 1 +- r (both midpoint types): the divisor ball holds 1 - r, so the
        // quotient must hold 1 / (1 - r), up to 2^48 at r = 1 - 2^-48 (the bound
        // (rx + |Z| ry) / (|Y| - ry) is tight there: its denominator is 2^-48). A divisor
        // within the f64 evaluation's margin of 0 (r = 1 - 2^-52) or touching it (r = 1)
        // may be 0, and the quotient is undecided. Every value here is exact in f64.
        fn check<M: Mid>() {
            let p2 = |k: i32| 2f64.powi(k);
            for r in [0.5, 1.0 - p2(-40), 1.0 - p2(-48)] {
                for sign in [1.0, -1.0] {
                    let y = Ball::<M>::with_radius(M::of(sign), r);
                    let q = Ball::<M>::exact(1.0) / y;
                    assert_eq!(q.mid().lead(), sign, "r = {r:e}");
                    for edge in [1.0 / (1.0 - r), 1.0 / (1.0 + r)] {
                        assert!(
                            (sign * edge - q.mid().lead()).abs() <= q.rad(),
                            "1 / ({sign} +- {r:e}) = {q:?} excludes {edge:e}"
                        );
                    }
                }
            }
            for r in [1.0 - p2(-52), 1.0, 2.0] {
                let q = Ball::<M>::exact(1.0) / Ball::<M>::with_radius(M::of(1.0), r);
                assert!(!q.rad().is_finite(), "1 / (1 +- {r:e}) = {q:?}");
            }
        }
        check::<f64>();
        check::<Dd>();
    }

    #[test]
    fn a_sum_holds_the_sums_of_the_extreme_members() {
        // x + y over |x - X| <= rx, |y - Y| <= ry reaches X + Y +- (rx + ry): the sum's
        // radius is at least rx + ry (plus its own rounding), whichever operand carries
        // which radius, for sums and differences, in both midpoint types.
        fn check<M: Mid>() {
            let third = Ball::<M>::exact(1.0) / Ball::exact(3.0);
            let wide = Ball::<M>::with_radius(M::of(1.0), 0.25);
            for (a, b) in [(third, wide), (wide, third)] {
                for s in [a + b, a - b] {
                    assert!(s.rad() >= a.rad() + b.rad(), "{a:?} +- {b:?} = {s:?}");
                    assert!(s.rad() < 1.01 * (a.rad() + b.rad()), "{s:?}");
                }
            }
        }
        check::<f64>();
        check::<Dd>();
    }

    #[test]
    fn a_product_holds_the_products_of_the_extreme_members() {
        // (1 +- 1/2)(1 +- 1/4) reaches 1.5 * 1.25 = 1.875: the radius is at least
        // |X| ry + |Y| rx + rx ry = 7/8 (the last term is what the outer members add), in
        // both midpoint types and either order.
        fn check<M: Mid>() {
            let a = Ball::<M>::with_radius(M::of(1.0), 0.5);
            let b = Ball::<M>::with_radius(M::of(1.0), 0.25);
            for p in [a * b, b * a] {
                assert_eq!(p.mid().lead(), 1.0);
                assert!(p.rad() >= 0.875 && p.rad() < 0.876, "{p:?}");
            }
        }
        check::<f64>();
        check::<Dd>();
    }

    #[test]
    #[cfg(feature = "mpfr")]
    fn a_rounding_tie_at_the_bottom_of_the_f64_range_stays_inside_the_product() {
        // 5 (2^-482) times 1801439850948199 (2^-531) is (2^53 + 3) 2^-1013 exactly, half-way
        // between two doubles near 2^-960 (the f64 midpoint's lowest binade): the
        // rounding error is the whole half ulp, 2^-1013, which the relative term u |Z|
        // SLACK exceeds by only about 2^-1059; the absolute floor 2^-1022 keeps the margin
        // proved. The exact product (rug) lies in the ball.
        use rug::Rational;
        let (x, y) = (
            5.0 * 2f64.powi(-482),
            1_801_439_850_948_199.0 * 2f64.powi(-531),
        );
        assert_eq!(5 * 1_801_439_850_948_199u64, (1 << 53) + 3);
        let p = Ball::<f64>::exact(x) * Ball::exact(y);
        let exact = Rational::from_f64(x).unwrap() * Rational::from_f64(y).unwrap();
        let err = (exact - Rational::from_f64(p.mid()).unwrap()).abs();
        assert_eq!(err, Rational::from_f64(2f64.powi(-1013)).unwrap());
        assert!(err <= Rational::from_f64(p.rad()).unwrap(), "{p:?}");
    }

    #[test]
    fn a_product_with_an_exact_zero_is_the_exact_zero() {
        // 0 y = 0 for every y in the other ball: the exact zero whatever that ball's
        // radius (so the sign is decided, Ordering::Equal, as a flow at rho = 0 needs),
        // in either operand.
        fn check<M: Mid>() {
            let zero = Ball::<M>::exact(0.0);
            let wide = Ball::<M>::with_radius(M::of(0.75), 0.25);
            for p in [zero * wide, wide * zero] {
                assert_eq!((p.mid().lead(), p.rad()), (0.0, 0.0), "{p:?}");
                assert_eq!(p.sign(), Some(Ordering::Equal));
            }
        }
        check::<f64>();
        check::<Dd>();
    }

    #[test]
    fn the_approximation_of_a_ball_is_its_leading_f64() {
        // Real::to_f64_approx: the midpoint's leading double (display and grids).
        let third = Ball::<Dd>::exact(1.0) / Ball::exact(3.0);
        assert_eq!(Real::to_f64_approx(&third), 1.0 / 3.0);
        let b = Ball::<f64>::exact(0.1) + Ball::exact(0.7);
        assert_eq!(Real::to_f64_approx(&b), 0.1 + 0.7);
        assert_eq!(Real::to_f64_approx(&Ball::<f64>::exact(-2.5)), -2.5);
    }

    #[test]
    fn min_and_max_pick_exactly_and_keep_the_right_radius() {
        let a = Ball::<f64>::exact(1.0) / Ball::exact(3.0) + Ball::exact(0.5); // 5/6 +- 2u
        let b = Ball::<f64>::exact(0.5);
        // The order is proved: the smaller value with its own radius (0: exact).
        let m = a.min(b);
        assert_eq!((m.mid(), m.rad()), (0.5, 0.0));
        let m = a.max(b);
        assert_eq!((m.mid(), m.rad()), (a.mid(), a.rad()));
        // Overlapping balls: the pick of the midpoints and the larger radius.
        let c = Ball::<f64>::exact(a.mid());
        let m = a.min(c);
        assert_eq!((m.mid(), m.rad()), (a.mid(), a.rad()));
        // Overlapping with different midpoints (one ulp apart, within a's radius): min
        // takes the smaller midpoint, max the larger.
        let d = Ball::<f64>::exact(a.mid().next_up());
        assert!(a.rad() > a.mid().next_up() - a.mid());
        assert_eq!(a.min(d).mid(), a.mid());
        assert_eq!(a.max(d).mid(), d.mid());
        assert_eq!(d.min(a).mid(), a.mid());
        // Different signs decide the pick.
        let n = Ball::<f64>::exact(-1.0);
        assert_eq!(n.max(Ball::exact(0.0)).mid(), 0.0);
        assert_eq!(n.min(Ball::exact(0.0)).mid(), -1.0);
    }
}
