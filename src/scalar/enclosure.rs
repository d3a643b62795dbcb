//! A proved enclosure of a non-negative real in pure Rust ([`Enclosure`]), the weight
//! arithmetic that the rules' exact kernels and finite-ring flows are written in
//! ([`Weight`], [`Coins`]), and exact hop probabilities without `rug`
//! ([`SmallRational`], [`ExactProb`]). DESIGN.md section 3, "The pure-Rust path".
//!
//! # Why an enclosure in `f64` is proved
//! IEEE 754 binary64 `+`, `*`, `/` are correctly rounded: in round-to-nearest the
//! computed `r = fl(x op y)` is the double nearest to the exact `z = x op y`. Hence `z`
//! lies strictly between the neighbours of `r`: `next_down(r) < z < next_up(r)` (the
//! rounding error is at most half the spacing on either side of `r`). This holds
//! in the subnormal range too (the spacing there is `2^-1074`, uniform), and at the
//! ends:
//! - `r = 0` for a positive `z` (underflow): `0 < z < next_up(0) = 2^-1074`; the lower
//!   bound is taken as 0, since every value enclosed here is non-negative.
//! - `r = +inf` (overflow): `z > f64::MAX`, and `next_down(inf) = f64::MAX` is a lower
//!   bound, `inf` the upper.
//! - an integer `n > 2^53` converted with `as f64` (round to nearest) lies between the
//!   neighbours of the result in the same way; an exactly representable one is kept exact.
//!
//! Every operation of [`Enclosure`] evaluates the bound it needs (`lo op lo` for the lower
//! end of a sum or product, `lo / hi` for a quotient, ...) in round-to-nearest and steps
//! one double outward (`f64::next_down` / `f64::next_up`), so `[lo, hi]` always contains
//! the exact value: by induction over the operations, since `+`, `*` are increasing and
//! `/` is increasing in the numerator and decreasing in the denominator on non-negative
//! operands. Only non-negative quantities are ever enclosed (probabilities, weights and
//! sums of them; `1 - p` comes exactly from the fraction of `p`, [`ExactProb::coins`]),
//! so no subtraction is needed and no cancellation can widen an enclosure.
//!
//! # How wide
//! Write `w(x) = hi/lo - 1` for the relative width. Outward rounding of one result costs
//! at most a factor `(1 + 2^-52)` on each side (one ulp, relative at most `2^-52` in the
//! normal range), so for normal results: `w(x + y) <= max(w(x), w(y)) + 2^-51` (to first
//! order), `w(x y) <= w(x) + w(y) + 2^-51`, `w(x / y) <= w(x) + w(y) + 2^-51`. A
//! subtraction-free evaluation of `k` operations whose product-and-quotient depth is `d`
//! thus has `w <= (d + 1) 2^-51` roughly, about `k 4.4e-16` at worst; the actual
//! width is returned with every value (it is the proof), and callers check it
//! ([`Enclosure::relative_width`]).

use core::fmt;

/// A proved enclosure `[lo, hi]` of a non-negative real, `0 <= lo <= hi` (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enclosure {
    lo: f64,
    hi: f64,
}

#[inline]
fn down(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else {
        x.next_down().max(0.0)
    }
}

#[inline]
fn up(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x.next_up()
    }
}

impl Enclosure {
    /// The exact value `x`, a non-negative finite `f64`.
    ///
    /// # Panics
    /// For a negative, NaN or infinite `x` (a caller's bug: only non-negative weights
    /// are enclosed).
    pub fn point(x: f64) -> Enclosure {
        assert!(x >= 0.0 && x.is_finite(), "Enclosure::point({x})");
        Enclosure { lo: x, hi: x }
    }

    /// `[lo, hi]` from bounds the caller has proved, `0 <= lo <= hi`.
    ///
    /// # Panics
    /// For bounds out of order, negative or NaN.
    pub fn from_range(lo: f64, hi: f64) -> Enclosure {
        assert!(lo >= 0.0 && lo <= hi, "Enclosure::from_range({lo}, {hi})");
        Enclosure { lo, hi }
    }

    /// The lower end.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// The upper end (possibly `+inf` after an overflow).
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// The integer `n`: exact when `n` is representable, else its two neighbouring
    /// doubles (round to nearest, then one step outward).
    pub fn from_u128(n: u128) -> Enclosure {
        let f = n as f64;
        // `u128::MAX as f64` is 2^128, which `as u128` saturates back to u128::MAX: every
        // double below 2^128 is an integer that converts back exactly.
        if f < u128::MAX as f64 && f as u128 == n {
            Enclosure { lo: f, hi: f }
        } else {
            Enclosure {
                lo: down(f),
                hi: up(f),
            }
        }
    }

    /// The integer `n` ([`Enclosure::from_u128`]).
    pub fn from_u64(n: u64) -> Enclosure {
        Enclosure::from_u128(u128::from(n))
    }

    /// `a / b` for integers, `b > 0` (`b = 0` gives `[0, inf]` for `a > 0`).
    pub fn ratio(a: u128, b: u128) -> Enclosure {
        Enclosure::from_u128(a).div(&Enclosure::from_u128(b))
    }

    /// `x + y`.
    pub fn add(&self, y: &Enclosure) -> Enclosure {
        Enclosure {
            lo: if self.lo == 0.0 || y.lo == 0.0 {
                self.lo + y.lo
            } else {
                down(self.lo + y.lo)
            },
            hi: if self.hi == 0.0 || y.hi == 0.0 {
                self.hi + y.hi
            } else {
                up(self.hi + y.hi)
            },
        }
    }

    /// `x y`.
    pub fn mul(&self, y: &Enclosure) -> Enclosure {
        let exact = |a: f64, b: f64| a == 0.0 || b == 0.0 || a == 1.0 || b == 1.0;
        let hi =
            if self.hi == f64::INFINITY && y.hi == 0.0 || y.hi == f64::INFINITY && self.hi == 0.0 {
                0.0
            } else if exact(self.hi, y.hi) {
                self.hi * y.hi
            } else {
                up(self.hi * y.hi)
            };
        Enclosure {
            lo: if exact(self.lo, y.lo) {
                self.lo * y.lo
            } else {
                down(self.lo * y.lo)
            },
            hi,
        }
    }

    /// `x / y` (`y`'s lower end 0 gives an upper end `+inf`, unless `x` is 0).
    pub fn div(&self, y: &Enclosure) -> Enclosure {
        // An x.lo of 0 or a y.hi of +inf gives the quotient 0, which down() keeps (and
        // maps the NaN of 0 / 0, a caller's bug, to 0 as well).
        let lo = if y.hi == 1.0 {
            self.lo
        } else {
            down(self.lo / y.hi)
        };
        let hi = if self.hi == 0.0 {
            0.0
        } else if y.lo == 0.0 {
            f64::INFINITY
        } else if y.lo == 1.0 {
            self.hi
        } else {
            up(self.hi / y.lo)
        };
        Enclosure { lo, hi }
    }

    /// `x 2^k`, exactly where no bound leaves the normal range, outward otherwise.
    pub fn scale2(&self, k: i64) -> Enclosure {
        let f = |x: f64, round: fn(f64) -> f64| {
            if x == 0.0 || x.is_infinite() {
                return x;
            }
            let mut v = x;
            let mut k = k;
            let mut exact = true;
            while k != 0 {
                let step = k.clamp(-1000, 1000);
                let before = v;
                v *= 2f64.powi(step as i32);
                // Exact unless the result left the normal range.
                if !(v.is_normal() && before.is_normal()) {
                    exact = false;
                }
                k -= step;
            }
            if exact {
                v
            } else {
                round(v)
            }
        };
        Enclosure {
            lo: f(self.lo, down),
            hi: f(self.hi, up),
        }
    }

    /// `true` when the value is proved to be 0.
    pub fn is_zero(&self) -> bool {
        self.hi == 0.0
    }

    /// The midpoint (a nearby value for display and for the f64 a statistic uses),
    /// inside `[lo, hi]` (halving a subnormal end rounds, so the sum is clamped).
    pub fn mid(&self) -> f64 {
        if self.hi.is_infinite() {
            return f64::INFINITY;
        }
        (self.lo / 2.0 + self.hi / 2.0).clamp(self.lo, self.hi)
    }

    /// `hi / lo - 1`, the relative width (0 for a point, `+inf` when `lo = 0 < hi`).
    pub fn relative_width(&self) -> f64 {
        if self.lo == self.hi {
            0.0
        } else if self.lo == 0.0 {
            f64::INFINITY
        } else {
            up(up(self.hi / self.lo) - 1.0)
        }
    }

    /// An upper bound on the geometric tail `c t sum_{j >= 1} r^j = c t r / (1 - r)` for
    /// every `0 <= r <= r_hi < 1` and every `t` in `self` (`+inf` for `r_hi >= 1`).
    pub fn geometric_tail(&self, r_hi: f64, c: u64) -> f64 {
        if r_hi >= 1.0 {
            return f64::INFINITY;
        }
        if r_hi <= 0.0 || self.hi == 0.0 || c == 0 {
            return 0.0;
        }
        let one_minus = down(1.0 - r_hi);
        let x = up(up(self.hi * r_hi) / one_minus);
        up(x * Enclosure::from_u64(c).hi)
    }

    /// `true` when `x` lies in `[lo, hi]`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

impl fmt::Display for Enclosure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{:e}, {:e}]", self.lo, self.hi)
    }
}

/// The arithmetic of the rules' exact weights: probabilities and non-negative sums and
/// products of them, with no subtraction (`1 - p` is given, [`Coins::q`]). Implemented by
/// `rug::Rational` (exact, feature `mpfr`) and by [`Enclosure`] (pure Rust, proved
/// outward rounding), so that each rule states its kernel and finite-ring flow once and
/// both paths evaluate that one description (DESIGN.md section 8, "one formula per rule").
pub trait Weight: Clone + fmt::Debug {
    /// 0.
    fn zero() -> Self;
    /// 1.
    fn one() -> Self;
    /// The integer `n`.
    fn int(n: u64) -> Self;
    /// `a / b`, `b > 0`.
    fn frac(a: u64, b: u64) -> Self;
    /// `self + y`.
    fn plus(&self, y: &Self) -> Self;
    /// `self y`.
    fn times(&self, y: &Self) -> Self;
    /// `self / y`, `y > 0`.
    fn over(&self, y: &Self) -> Self;
    /// `true` when `self` is (proved) zero.
    fn is_zero(&self) -> bool;
    /// `self += y` (in place where the type can).
    fn accumulate(&mut self, y: &Self) {
        *self = self.plus(y);
    }
    /// `self^k`.
    fn pow(&self, k: u32) -> Self {
        let mut r = Self::one();
        for _ in 0..k {
            r = r.times(self);
        }
        r
    }
}

impl Weight for Enclosure {
    fn zero() -> Self {
        Enclosure::point(0.0)
    }
    fn one() -> Self {
        Enclosure::point(1.0)
    }
    fn int(n: u64) -> Self {
        Enclosure::from_u64(n)
    }
    fn frac(a: u64, b: u64) -> Self {
        Enclosure::ratio(u128::from(a), u128::from(b))
    }
    fn plus(&self, y: &Self) -> Self {
        self.add(y)
    }
    fn times(&self, y: &Self) -> Self {
        self.mul(y)
    }
    fn over(&self, y: &Self) -> Self {
        self.div(y)
    }
    fn is_zero(&self) -> bool {
        Enclosure::is_zero(self)
    }
    /// By repeated squaring: `O(log k)` roundings instead of `k`.
    fn pow(&self, k: u32) -> Self {
        let mut r = Enclosure::one();
        let mut b = *self;
        let mut k = k;
        loop {
            if k & 1 == 1 {
                r = r.mul(&b);
            }
            k >>= 1;
            if k == 0 {
                return r; // before a squaring that no bit would use
            }
            b = b.mul(&b);
        }
    }
}

#[cfg(feature = "mpfr")]
impl Weight for rug::Rational {
    fn zero() -> Self {
        rug::Rational::new()
    }
    fn one() -> Self {
        rug::Rational::from(1)
    }
    fn int(n: u64) -> Self {
        rug::Rational::from(n)
    }
    fn frac(a: u64, b: u64) -> Self {
        rug::Rational::from((a, b))
    }
    fn plus(&self, y: &Self) -> Self {
        rug::Rational::from(self + y)
    }
    fn times(&self, y: &Self) -> Self {
        rug::Rational::from(self * y)
    }
    fn over(&self, y: &Self) -> Self {
        rug::Rational::from(self / y)
    }
    fn is_zero(&self) -> bool {
        *self == 0
    }
    fn accumulate(&mut self, y: &Self) {
        *self += y;
    }
}

/// The two coin probabilities of a rule, `p` and `q = 1 - p`, each as a [`Weight`]
/// (`q` computed exactly from `p`'s fraction, never by a subtraction of enclosures).
#[derive(Clone, Debug, PartialEq)]
pub struct Coins<W> {
    /// `p`.
    pub p: W,
    /// `1 - p`.
    pub q: W,
}

#[cfg(feature = "mpfr")]
impl Coins<rug::Rational> {
    /// The exact coins of an exact `p`.
    pub fn exact(p: &rug::Rational) -> Coins<rug::Rational> {
        Coins {
            p: p.clone(),
            q: rug::Rational::from(1 - p),
        }
    }
}

/// A non-negative rational `num / den` in lowest terms with 128-bit parts: the exact hop
/// probability of the pure-Rust path (no `rug`). Every `f64` of `[2^-74, 1]`, every
/// fraction of two 64-bit integers and every decimal of up to 38 digits fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SmallRational {
    num: u128,
    den: u128,
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl SmallRational {
    /// `num / den` in lowest terms; `None` for `den = 0`.
    pub fn new(num: u128, den: u128) -> Option<SmallRational> {
        if den == 0 {
            return None;
        }
        let g = gcd(num, den).max(1);
        Some(SmallRational {
            num: num / g,
            den: den / g,
        })
    }

    /// The exact value of a finite non-negative `f64`; `None` when its denominator
    /// exceeds `2^127` (an `f64` below about `2^-74` with a full significand), when it is
    /// `2^75` or more, or negative, or not finite.
    pub fn from_f64(x: f64) -> Option<SmallRational> {
        if !(x.is_finite() && x >= 0.0) {
            return None;
        }
        if x == 0.0 {
            return SmallRational::new(0, 1);
        }
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as i64;
        let frac = bits & ((1u64 << 52) - 1);
        if exp == 0 {
            // A subnormal (below 2^-1022) has a denominator of at least 2^1023.
            return None;
        }
        // The significand with its implicit leading bit, and the exponent of its last bit.
        let (mut m, mut e) = (frac + (1u64 << 52), exp - 1075);
        while m % 2 == 0 {
            m /= 2;
            e += 1;
        }
        if e >= 75 {
            // m < 2^53, so m 2^e < 2^128 needs e <= 74 (a value of 2^75 or more is refused).
            None
        } else if e >= 0 {
            SmallRational::new(u128::from(m) << e, 1)
        } else if -e <= 127 {
            SmallRational::new(u128::from(m), 1u128 << (-e))
        } else {
            None
        }
    }

    /// The numerator.
    pub fn numer(&self) -> u128 {
        self.num
    }

    /// The denominator.
    pub fn denom(&self) -> u128 {
        self.den
    }
}

impl fmt::Display for SmallRational {
    /// The exact decimal when it terminates within 40 digits, else `num/den`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            return write!(f, "{}", self.num);
        }
        let (mut twos, mut fives, mut d) = (0u32, 0u32, self.den);
        while d % 2 == 0 {
            d /= 2;
            twos += 1;
        }
        while d % 5 == 0 {
            d /= 5;
            fives += 1;
        }
        let k = twos.max(fives);
        if d == 1 && k <= 38 {
            // num / den = num * (10^k / den) / 10^k.
            let scale = 10u128.pow(k) / self.den;
            if let Some(v) = self.num.checked_mul(scale) {
                let s = format!("{v:0>width$}", width = k as usize + 1);
                let (int, frac) = s.split_at(s.len() - k as usize);
                let frac = frac.trim_end_matches('0');
                return if frac.is_empty() {
                    write!(f, "{int}")
                } else {
                    write!(f, "{int}.{frac}")
                };
            }
        }
        write!(f, "{}/{}", self.num, self.den)
    }
}

/// An exact hop probability as the rules' checks and both evaluation paths need it:
/// `rug::Rational` (feature `mpfr`) and [`SmallRational`] implement it.
pub trait ExactProb {
    /// The value exactly, as text (`0.75`, `1/3`).
    fn text(&self) -> String;
    /// `true` for exactly 1.
    fn is_one(&self) -> bool;
    /// `true` for `0 < p <= 1`.
    fn in_unit_interval(&self) -> bool;
    /// The `f64` nearest to the value (ties to even).
    fn nearest_f64(&self) -> f64;
    /// `p` and `1 - p` as proved enclosures (for `0 <= p <= 1`).
    fn coins(&self) -> Coins<Enclosure>;
}

impl ExactProb for SmallRational {
    fn text(&self) -> String {
        self.to_string()
    }
    fn is_one(&self) -> bool {
        self.num == self.den
    }
    fn in_unit_interval(&self) -> bool {
        self.num > 0 && self.num <= self.den
    }
    /// Correctly rounded: the quotient's first 64 significant bits and a sticky bit,
    /// rounded once to 53 bits.
    fn nearest_f64(&self) -> f64 {
        nearest_quotient(self.num, self.den)
    }
    fn coins(&self) -> Coins<Enclosure> {
        Coins {
            p: Enclosure::ratio(self.num, self.den),
            q: Enclosure::ratio(self.den.saturating_sub(self.num), self.den),
        }
    }
}

/// The `f64` nearest to `a / b` (`b > 0`), ties to even: the first 64 significant bits
/// of the quotient by long division, the remainder as a sticky bit in the last place
/// (which lies 11 bits below the rounding position, so the one rounding of `as f64` is
/// the correct one), times a power of two (exact: every `a / b` here is at least
/// `2^-128`, in the normal range).
fn nearest_quotient(a: u128, b: u128) -> f64 {
    if a == 0 {
        return 0.0;
    }
    let q = a / b;
    let mut r = a % b;
    let (m, e, sticky) = if q >= 1u128 << 64 {
        let s = 64 - q.leading_zeros();
        let m = (q >> s) as u64;
        (m, s as i32, q & ((1u128 << s) - 1) != 0 || r != 0)
    } else {
        let mut m = q as u64;
        let mut e = 0i32;
        while m < 1u64 << 63 {
            // Next quotient bit: 2r >= b, computed without overflow as r >= b - r.
            let bit = r >= b - r;
            r = if bit { r - (b - r) } else { 2 * r };
            m = 2 * m + u64::from(bit);
            e -= 1;
        }
        (m, e, r != 0)
    };
    ((m | u64::from(sticky)) as f64) * 2f64.powi(e)
}

#[cfg(feature = "mpfr")]
impl ExactProb for rug::Rational {
    fn text(&self) -> String {
        crate::format::exact_rational(self)
    }
    fn is_one(&self) -> bool {
        *self == 1
    }
    fn in_unit_interval(&self) -> bool {
        *self > 0 && *self <= 1
    }
    fn nearest_f64(&self) -> f64 {
        super::nearest_f64(self)
    }
    /// Outward from the exact fractions of `p` and `1 - p` (MPFR's directed rounding).
    fn coins(&self) -> Coins<Enclosure> {
        use rug::float::Round;
        let enc = |q: &rug::Rational| {
            let lo = rug::Float::with_val_round(53, q, Round::Down)
                .0
                .to_f64_round(Round::Down);
            let hi = rug::Float::with_val_round(53, q, Round::Up)
                .0
                .to_f64_round(Round::Up);
            Enclosure {
                lo: lo.max(0.0),
                hi,
            }
        };
        Coins {
            p: enc(self),
            q: enc(&rug::Rational::from(1 - self)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operations_enclose_the_exact_value() {
        // 1/3 + 1/3 + 1/3 = 1 and (1/10) * 10 = 1: each enclosure must contain 1, within
        // the module docs' bound: a quotient and two sums, 3 2^-51, plus the rounding of
        // relative_width itself (one more 2^-51).
        let third = Enclosure::ratio(1, 3);
        let one = third.add(&third).add(&third);
        assert!(
            one.contains(1.0) && one.relative_width() <= 4.0 * 2f64.powi(-51),
            "{one}"
        );
        let tenth = Enclosure::ratio(1, 10);
        let one = tenth.mul(&Enclosure::from_u64(10));
        assert!(one.contains(1.0), "{one}");
        // 2^60 + 1 is not a double: its enclosure contains both neighbours' midpoint.
        let big = Enclosure::from_u128((1u128 << 60) + 1);
        assert!(big.lo() < 2f64.powi(60) * (1.0 + 1e-18) && big.hi() > 2f64.powi(60));
        // Underflow: 2^-1074 / 3 lies in (0, 2^-1074].
        let tiny = Enclosure::point(f64::from_bits(1)).div(&Enclosure::from_u64(3));
        assert_eq!((tiny.lo(), tiny.hi()), (0.0, f64::from_bits(1)));
        // Overflow: MAX * 2 has lower end MAX.
        let huge = Enclosure::point(f64::MAX).mul(&Enclosure::from_u64(2));
        assert_eq!((huge.lo(), huge.hi()), (f64::MAX, f64::INFINITY));
        // Scaling by 2^k is exact in the normal range.
        assert_eq!(
            Enclosure::point(3.0).scale2(-1000).scale2(1000),
            Enclosure::point(3.0)
        );
    }

    #[test]
    fn integers_are_exact_when_representable_and_enclosed_up_to_u128_max() {
        // The largest double below 2^128 is an integer, so exact; u128::MAX = 2^128 - 1 is
        // not a double (it rounds to 2^128): its enclosure steps below 2^128.
        let below = 2f64.powi(128).next_down();
        assert_eq!(Enclosure::from_u128(below as u128), Enclosure::point(below));
        let max = Enclosure::from_u128(u128::MAX);
        assert!(
            max.lo() < 2f64.powi(128) && max.hi() >= 2f64.powi(128),
            "{max}"
        );
        assert_eq!(
            Enclosure::from_u64(u64::MAX).lo(),
            2f64.powi(64).next_down()
        );
        assert_eq!(Enclosure::from_u64(7), Enclosure::point(7.0));
    }

    #[test]
    fn the_midpoint_is_the_middle_without_overflow() {
        // lo / 2 + hi / 2: exact for these ends, finite at the top of the range (where
        // (lo + hi) / 2 would overflow), the point itself for a point, +inf for an
        // unbounded enclosure.
        let mid = |lo, hi| Enclosure::from_range(lo, hi).mid();
        assert_eq!(mid(1.0, 3.0), 2.0);
        assert_eq!(mid(0.0, 1.0), 0.5);
        assert_eq!(mid(0.25, 0.25), 0.25);
        assert_eq!(mid(f64::MAX / 2.0, f64::MAX), 0.75 * f64::MAX);
        assert_eq!(mid(1.0, f64::INFINITY), f64::INFINITY);
        let sub = f64::from_bits(3); // 3 2^-1074: halving rounds, the clamp keeps it
        assert_eq!(mid(sub, sub), sub);
    }

    #[test]
    fn sums_step_outward_unless_an_end_is_an_exact_zero() {
        // 2^53 + 3 rounds up to 2^53 + 4 and 2^53 + 1 down to 2^53 (ties to even): the
        // lower end must step below the first, the upper above the second.
        let p53 = Enclosure::from_u128(1 << 53);
        for (k, exact) in [(3u128, (1u128 << 53) + 3), (1, (1 << 53) + 1)] {
            let s = p53.add(&Enclosure::from_u128(k));
            assert!(
                s.lo() as u128 <= exact && exact <= s.hi() as u128,
                "2^53 + {k}: {s}"
            );
        }
        // Adding the exact zero (the start of every sum of weights) widens nothing.
        let third = Enclosure::ratio(1, 3);
        let zero = Enclosure::from_u64(0);
        assert_eq!(zero.add(&third), third);
        assert_eq!(third.add(&zero), third);
        assert_eq!(zero.add(&zero), zero);
    }

    /// Random enclosures over the whole range (seeded rand_pcg): ends from exact zeros
    /// and ones, small integers, powers of two, subnormals, `f64::MAX` and log-uniform
    /// doubles; the upper end equal, one double above, a little or far above, or `+inf`.
    #[cfg(feature = "mpfr")]
    fn random_enclosure(rng: &mut rand_pcg::Pcg64) -> Enclosure {
        use rand::Rng;
        let pick = |rng: &mut rand_pcg::Pcg64| -> f64 {
            let u = rng.next_u64();
            match u % 8 {
                0 => 0.0,
                1 => 1.0,
                2 => ((u >> 8) % 1000) as f64,
                3 => 2f64.powi(((u >> 8) % 2000) as i32 - 1000),
                4 => f64::from_bits((u >> 8) % (1 << 52)),
                5 => f64::MAX,
                _ => {
                    let x = f64::from_bits(u >> 2);
                    if x.is_finite() {
                        x
                    } else {
                        0.5
                    }
                }
            }
        };
        let lo = pick(rng);
        let hi = match rng.next_u64() % 5 {
            0 => lo,
            1 => lo.next_up(),
            2 => lo * (1.0 + 2f64.powi(-40)),
            3 => lo.max(pick(rng)),
            _ => f64::INFINITY,
        };
        Enclosure::from_range(lo, hi.max(lo))
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn each_operation_encloses_the_exact_result_within_one_double_outward() {
        // Against rug's exact rationals of the ends: every result holds the exact
        // lo op lo ... hi op hi (the ends of a quotient crossed), and each end is the
        // nearest double of its exact value or the one next outward (the module docs'
        // one step per operation); exact where the docs promise it (an exact zero or one
        // operand, an infinite divisor, an end of 0). 20000 draws per operation.
        use rand::SeedableRng;
        use rug::Rational;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(29);
        let q = |x: f64| Rational::from_f64(x).unwrap();
        let nearest = super::super::nearest_f64;
        // The lower end: at most the exact value, at least one double below its nearest.
        let lower_ok = |got: f64, exact: &Rational| {
            let near = nearest(exact);
            got.is_finite() && q(got) <= *exact && got >= down(near)
        };
        // The upper end: at least the exact value (or +inf for an infinite one), at most
        // one double above its nearest.
        let upper_ok = |got: f64, exact: Option<&Rational>| match exact {
            None => got == f64::INFINITY,
            Some(e) => {
                let near = nearest(e);
                (got == f64::INFINITY || q(got) >= *e) && got <= up(near)
            }
        };
        let fin = |x: f64| x.is_finite().then(|| q(x));
        for _ in 0..20_000 {
            let (x, y) = (random_enclosure(&mut rng), random_enclosure(&mut rng));
            let s = x.add(&y);
            let lo = q(x.lo()) + q(y.lo());
            assert!(lower_ok(s.lo(), &lo), "{x} + {y} = {s}");
            let hi = fin(x.hi()).zip(fin(y.hi())).map(|(a, b)| a + b);
            assert!(upper_ok(s.hi(), hi.as_ref()), "{x} + {y} = {s}");
            let p = x.mul(&y);
            let lo = q(x.lo()) * q(y.lo());
            assert!(lower_ok(p.lo(), &lo), "{x} * {y} = {p}");
            let hi = match (fin(x.hi()), fin(y.hi())) {
                (Some(a), Some(b)) => Some(a * b),
                (None, Some(b)) | (Some(b), None) if b == 0 => Some(Rational::new()),
                _ => None,
            };
            assert!(upper_ok(p.hi(), hi.as_ref()), "{x} * {y} = {p}");
            if y.hi() == 0.0 {
                continue; // a divisor of exactly 0 is a caller's bug (`over`: y > 0)
            }
            let d = x.div(&y);
            let lo = fin(y.hi()).map_or(Rational::new(), |b| {
                if b == 0 {
                    Rational::new()
                } else {
                    q(x.lo()) / b
                }
            });
            assert!(lower_ok(d.lo(), &lo), "{x} / {y} = {d}");
            let hi = match (fin(x.hi()), y.lo()) {
                (Some(a), _) if a == 0 => Some(Rational::new()),
                (_, 0.0) => None,
                (Some(a), b) => Some(a / q(b)),
                (None, _) => None,
            };
            assert!(upper_ok(d.hi(), hi.as_ref()), "{x} / {y} = {d}");
            // The exact shortcuts: an exact 0 or 1 operand changes nothing else.
            {
                let (z, one) = (Enclosure::point(0.0), Enclosure::point(1.0));
                assert_eq!(z.add(&x), x);
                assert_eq!(x.add(&z), x);
                assert_eq!(one.mul(&x), x);
                assert_eq!(x.mul(&one), x);
                assert_eq!(x.div(&one), x);
                if x.hi().is_finite() {
                    assert_eq!(z.mul(&x), z);
                    assert_eq!(x.mul(&z), z);
                }
                if y.lo() > 0.0 {
                    assert_eq!(z.div(&y), z);
                }
            }
        }
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn scaling_powers_widths_and_midpoints_enclose_their_exact_values() {
        // scale2 against the exact x 2^k (exact while both ends stay normal), pow against
        // the exact lo^k, hi^k (repeated squaring: within 2k + 2 roundings), the
        // relative width at or above the exact hi/lo - 1 by a few roundings, the midpoint
        // inside, and the geometric tail at or above c hi r / (1 - r).
        use rand::{Rng, SeedableRng};
        use rug::Rational;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(31);
        let q = |x: f64| Rational::from_f64(x).unwrap();
        let nearest = super::super::nearest_f64;
        for _ in 0..5_000 {
            let x = random_enclosure(&mut rng);
            let k = (rng.next_u64() % 4001) as i64 - 2000;
            let s = x.scale2(k);
            let pow2 = |k: i64| {
                if k >= 0 {
                    Rational::from(rug::Integer::from(1) << k as u32)
                } else {
                    Rational::from((1, rug::Integer::from(1) << (-k) as u32))
                }
            };
            let lo = q(x.lo()) * pow2(k);
            assert!(
                q(s.lo()) <= lo && s.lo() >= down(nearest(&lo)),
                "{x} 2^{k} = {s}"
            );
            if x.hi().is_finite() {
                let hi = q(x.hi()) * pow2(k);
                assert!(
                    s.hi() == f64::INFINITY || q(s.hi()) >= hi,
                    "{x} 2^{k} = {s}"
                );
                assert!(s.hi() <= up(nearest(&hi)), "{x} 2^{k} = {s}");
            } else {
                assert_eq!(s.hi(), f64::INFINITY);
            }
            // Exact where an end and its image are both normal (the path between them
            // is too), or the end is 0 or +inf.
            for (end, image) in [(x.lo(), s.lo()), (x.hi(), s.hi())] {
                if end == 0.0 || end.is_infinite() {
                    assert_eq!(image, end, "{x} 2^{k}");
                } else if end.is_normal() {
                    let exact = q(end) * pow2(k);
                    if exact >= q(f64::MIN_POSITIVE) && exact <= q(f64::MAX) {
                        assert_eq!(q(image), exact, "{x} 2^{k}");
                    }
                }
            }
            let m = x.mid();
            assert!(
                x.contains(m) || (x.hi().is_infinite() && m == f64::INFINITY),
                "{x}: {m}"
            );
            let w = x.relative_width();
            if x.lo() == x.hi() {
                assert_eq!(w, 0.0);
            } else if x.lo() == 0.0 || x.hi().is_infinite() {
                assert_eq!(w, f64::INFINITY, "{x}");
            } else {
                let exact = q(x.hi()) / q(x.lo()) - 1u32;
                assert!(w == f64::INFINITY || q(w) >= exact, "{x}: {w}");
                // hi / lo is rounded up once (relative 2^-52 of a value >= 1), then the
                // difference from 1 once more: at most 3 ulps of 1 + w above.
                if x.hi() / x.lo() < 1e300 {
                    let slack = 3.0 * 2f64.powi(-52) * (1.0 + nearest(&exact));
                    assert!(
                        w <= nearest(&exact) * (1.0 + 2f64.powi(-51)) + slack,
                        "{x}: {w}"
                    );
                }
            }
        }
        for _ in 0..2_000 {
            let x = random_enclosure(&mut rng);
            let k = (rng.next_u64() % 40) as u32;
            let p = Weight::pow(&x, k);
            let lo = q(x.lo()).pow(k);
            assert!(q(p.lo()) <= lo, "{x}^{k} = {p}");
            // Each squaring doubles the relative error it is given: about k outward
            // steps in all, each at most 2^-52 relative (normal results).
            let rounds = 2.0 * f64::from(k) + 2.0;
            let near = nearest(&lo);
            if near.is_normal() && near < 1e300 {
                assert!(
                    p.lo() >= near * (1.0 - rounds * 2f64.powi(-52)),
                    "{x}^{k} = {p}"
                );
            }
            if x.hi().is_finite() {
                let hi = q(x.hi()).pow(k);
                assert!(p.hi() == f64::INFINITY || q(p.hi()) >= hi, "{x}^{k} = {p}");
                let near = nearest(&hi);
                if near.is_normal() && near < 1e300 {
                    assert!(
                        p.hi() <= near * (1.0 + rounds * 2f64.powi(-52)),
                        "{x}^{k} = {p}"
                    );
                }
            }
        }
        assert_eq!(
            Weight::pow(&Enclosure::point(3.0), 0),
            Enclosure::point(1.0)
        );
        // The geometric tail c t r / (1 - r) at t = hi, r = r_hi, from above and within
        // four roundings; +inf at r_hi >= 1, 0 where a factor is 0.
        let t = Enclosure::ratio(1, 3);
        for (r, c) in [(0.5, 1u64), (0.25, 7), (0.9, 1000), (1e-300, 3)] {
            let got = t.geometric_tail(r, c);
            let exact = q(t.hi()) * q(r) * Rational::from(c) / (1u32 - q(r));
            assert!(q(got) >= exact, "tail({r}, {c}) = {got:e}");
            assert!(
                got <= nearest(&exact) * (1.0 + 5.0 * 2f64.powi(-52)),
                "{got:e}"
            );
        }
        assert_eq!(t.geometric_tail(1.0, 1), f64::INFINITY);
        assert_eq!(t.geometric_tail(0.0, 1), 0.0);
        assert_eq!(t.geometric_tail(0.5, 0), 0.0);
        assert_eq!(Enclosure::point(0.0).geometric_tail(0.5, 1), 0.0);
        assert!(t.contains(1.0 / 3.0) && !t.contains(0.34) && !t.contains(0.33));
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn the_nearest_quotient_is_mpfr_s_correct_rounding() {
        // Against rug's correctly rounded Rational -> f64 on hop counts over L T, the
        // quotients certify forms (seeded generator, rand_pcg).
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(13);
        for _ in 0..20_000 {
            let den = u128::from(rng.next_u64().max(1)) * u128::from((rng.next_u64() >> 24).max(1));
            let num = (u128::from(rng.next_u64()) << 64 | u128::from(rng.next_u64())) % (den + 1);
            let exact = rug::Rational::from((rug::Integer::from(num), rug::Integer::from(den)));
            assert_eq!(
                SmallRational::new(num, den).unwrap().nearest_f64(),
                super::super::nearest_f64(&exact),
                "{num}/{den}"
            );
        }
    }

    #[test]
    fn small_rationals_convert_and_print_exactly() {
        let r = |a, b| SmallRational::new(a, b).unwrap();
        // Exact f64 values: integers up to below 2^75, dyadic fractions down to 2^-127.
        assert_eq!(SmallRational::from_f64(0.0), Some(r(0, 1)));
        assert_eq!(SmallRational::from_f64(6.0), Some(r(6, 1)));
        assert_eq!(SmallRational::from_f64(2f64.powi(74)), Some(r(1 << 74, 1)));
        let top = (2f64.powi(53) - 1.0) * 2f64.powi(21); // 53 bits, lowest at 2^21
        assert_eq!(
            SmallRational::from_f64(top),
            Some(r(((1 << 53) - 1) << 21, 1))
        );
        assert_eq!(SmallRational::from_f64(2f64.powi(75)), None);
        assert_eq!(
            SmallRational::from_f64(2f64.powi(-127)),
            Some(r(1, 1 << 127))
        );
        assert_eq!(
            SmallRational::from_f64(3.0 * 2f64.powi(-127)),
            Some(r(3, 1 << 127))
        );
        assert_eq!(SmallRational::from_f64(2f64.powi(-128)), None);
        assert_eq!(SmallRational::from_f64(f64::from_bits(1)), None); // 2^-1074
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(SmallRational::from_f64(bad), None, "{bad}");
        }
        assert_eq!(SmallRational::new(1, 0), None);
        assert_eq!((r(6, 4).numer(), r(6, 4).denom()), (3, 2));
        assert_eq!(r(0, 5), r(0, 1));
        // Decimals when they terminate within 38 places (zero-padded, trailing zeros
        // dropped), the fraction otherwise or when the scaled numerator overflows.
        for (a, b, text) in [
            (5, 1, "5"),
            (10, 4, "2.5"),
            (1, 8, "0.125"),
            (3, 400, "0.0075"),
            (1, 5, "0.2"), // more fives than twos: 10^k / den needs k = fives
            (3, 3125, "0.00096"),
            (1, 1 << 38, "0.00000000000363797880709171295166015625"),
            (1, 1 << 39, "1/549755813888"),
            (7, 3, "7/3"),
            (
                (1 << 120) + 1,
                1 << 30,
                "1329227995784915872903807060280344577/1073741824",
            ),
        ] {
            assert_eq!(r(a, b).to_string(), text, "{a}/{b}");
        }
        // The probability's predicates.
        assert!(r(3, 3).is_one() && !r(2, 3).is_one());
        assert!(r(1, 3).in_unit_interval() && r(1, 1).in_unit_interval());
        assert!(!r(0, 1).in_unit_interval() && !r(4, 3).in_unit_interval());
        assert_eq!(r(1, 3).text(), "1/3");
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn both_exact_probabilities_agree_and_their_coins_enclose_p_and_1_minus_p() {
        // SmallRational (pure Rust) and rug::Rational (MPFR) give the same text (for
        // these values: the two notations part below 10^-3, where the crate's exact text
        // turns scientific),
        // predicates and nearest f64, and coins that hold p and 1 - p exactly.
        use rug::Rational;
        for (a, b) in [
            (1u128, 3u128),
            (9, 10),
            (1, 1),
            (5, 8),
            (12345, 65536),
            (2, 3),
        ] {
            let small = SmallRational::new(a, b).unwrap();
            let big = Rational::from((a, b));
            assert_eq!(ExactProb::text(&small), ExactProb::text(&big), "{a}/{b}");
            assert_eq!(small.is_one(), big.is_one());
            assert_eq!(small.in_unit_interval(), big.in_unit_interval());
            assert_eq!(small.nearest_f64(), big.nearest_f64());
            let p = Rational::from((a, b));
            let q = Rational::from(1u32 - &p);
            for coins in [small.coins(), big.coins()] {
                for (e, v) in [(&coins.p, &p), (&coins.q, &q)] {
                    assert!(Rational::from_f64(e.lo()).unwrap() <= *v, "{a}/{b}: {e}");
                    assert!(Rational::from_f64(e.hi()).unwrap() >= *v, "{a}/{b}: {e}");
                    assert!(e.hi() <= e.lo().next_up().next_up(), "{a}/{b}: {e}");
                }
            }
            assert_eq!(Coins::exact(&p), Coins { p: p.clone(), q });
        }
        assert!(
            !Rational::from(0).in_unit_interval() && !Rational::from((4, 3)).in_unit_interval()
        );
        assert!(!Rational::from((2, 3)).is_one());
        // The Weight arithmetic of the exact path.
        let w = <Rational as Weight>::frac(1, 3);
        let mut acc = <Rational as Weight>::zero();
        acc.accumulate(&w);
        acc.accumulate(&w.times(&<Rational as Weight>::int(2)));
        assert_eq!(acc, <Rational as Weight>::one());
        assert_eq!(w.plus(&w).over(&w), Rational::from(2));
        // (Weight's is_zero named: rug's own Rational::is_zero would answer otherwise.)
        assert!(Weight::is_zero(&<Rational as Weight>::zero()) && !Weight::is_zero(&w));
        assert_eq!(Weight::pow(&w, 3), Rational::from((1, 27)));
        // And the enclosure's.
        assert_eq!(<Enclosure as Weight>::int(7), Enclosure::point(7.0));
        // A quotient steps outward even where it is exact (only a divisor of 1 skips it).
        let f = <Enclosure as Weight>::frac(3, 4);
        assert_eq!((f.lo(), f.hi()), (0.75f64.next_down(), 0.75f64.next_up()));
        assert!(<Enclosure as Weight>::zero().is_zero() && !<Enclosure as Weight>::one().is_zero());
        let third = <Enclosure as Weight>::frac(1, 3);
        assert!(third
            .plus(&third)
            .times(&third)
            .over(&third)
            .contains(2.0 / 3.0));
        let mut acc = <Enclosure as Weight>::zero();
        acc.accumulate(&third);
        assert_eq!(acc, third);
        acc.accumulate(&third);
        assert_eq!(acc, third.add(&third));
        assert!(<Enclosure as Weight>::is_zero(&Enclosure::point(0.0)));
        assert!(!<Enclosure as Weight>::is_zero(&third));
        assert_eq!(
            Enclosure::from_range(0.5, 0.75).to_string(),
            "[5e-1, 7.5e-1]"
        );
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn quotients_of_any_size_round_correctly() {
        // nearest_quotient's two ways, against rug: a quotient of 2^64 or more (its top 64
        // bits and a sticky bit from the rest and the remainder) and a smaller one (long
        // division), at the edges 2^64 - 1, 2^64, u128::MAX and with exact quotients
        // (no sticky bit) too; seeded rand_pcg.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(43);
        let mut cases = vec![
            (u128::MAX, 1),
            (u128::MAX, 3),
            (1u128 << 64, 1),
            ((1u128 << 64) - 1, 1),
            (((1u128 << 64) + 1) << 11, 1),
            ((1u128 << 120) + (1 << 67), 1), // a tie: 2^120 plus half its ulp 2^68
            ((1u128 << 120) + (1 << 67) + 2, 1), // just above it: only the sticky bit tells
            (3 << 100, 3),
        ];
        for _ in 0..20_000 {
            let a = u128::from(rng.next_u64()) << 64 | u128::from(rng.next_u64());
            let b = u128::from(rng.next_u64() >> (rng.next_u64() % 64)).max(1);
            cases.push((a >> (rng.next_u64() % 128), b));
        }
        for (a, b) in cases {
            let exact = rug::Rational::from((rug::Integer::from(a), rug::Integer::from(b)));
            assert_eq!(
                nearest_quotient(a, b),
                super::super::nearest_f64(&exact),
                "{a}/{b}"
            );
        }
    }

    #[test]
    fn small_rationals_round_correctly() {
        // The nearest f64 of a/b against Rust's own correctly rounded parse of the same
        // decimal (by hand: 3/4, 1/10, 2/3 and a subnormal quotient).
        let cases: [(u128, u128, f64); 4] = [
            (3, 4, 0.75),
            (1, 10, 0.1),
            (2, 3, 2.0 / 3.0),
            (1, 1u128 << 127, 2f64.powi(-127)),
        ];
        for (a, b, want) in cases {
            assert_eq!(
                SmallRational::new(a, b).unwrap().nearest_f64(),
                want,
                "{a}/{b}"
            );
        }
        assert_eq!(
            SmallRational::from_f64(0.75).unwrap(),
            SmallRational::new(3, 4).unwrap()
        );
        assert_eq!(SmallRational::from_f64(0.1).unwrap().nearest_f64(), 0.1);
        assert_eq!(SmallRational::new(3, 4).unwrap().to_string(), "0.75");
        assert_eq!(SmallRational::new(1, 3).unwrap().to_string(), "1/3");
        let c = SmallRational::new(9, 10).unwrap().coins();
        assert!(c.p.contains(0.9) && c.q.lo() <= 0.1 && 0.1 <= c.q.hi() * (1.0 + 1e-16));
    }
}
