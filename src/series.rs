//! The finite-ring sums of DESIGN.md section 2.4 and the form of a rule's exact flow
//! ([`FiniteFlow`]), described once ([`Series`], with term ratios [`Term`] of small
//! integers and one coin weight) and evaluated three ways: exactly by binary splitting
//! ([`Series::exact`], feature `mpfr`), as a proved enclosure in MPFR with directed
//! rounding ([`Series::enclose`], feature `mpfr`), and as a proved `f64` enclosure in pure
//! Rust ([`Series::enclosure`]), both enclosures streamed term by term.
//!
//! # Formula
//! A series is `S = sum_{i=0}^{n} c(i) t_i` with `t_0 = 1`, `t_i = t_{i-1} r(i)` and
//! `r(i) = w a1 a2 / (b1 b2)` ([`Term`]: `w` one of 1, `p`, `q = 1 - p`; `a1, a2, b1, b2`
//! non-negative 64-bit integers, `b1 b2 > 0`), and `c(i) = c0 + slope i`. Every sum of 2.4
//! has non-increasing ratios (its terms are log-concave): the enclosures use that to bound
//! the tail by a geometric series and stop early.
//!
//! Binary splitting on `[u, v)` with `r(i) = A(i) / B(i)` in integers (`w = pn / pd` the
//! fraction of the coin): `P = prod A`, `Q = prod B`,
//! `T = sum_{j in [u, v)} c(j) prod_{i in [u, j]} A(i) / B(i)` scaled by `Q`; merging
//! `[u, m)` and `[m, v)` gives `P = P1 P2`, `Q = Q1 Q2`, `T = T1 Q2 + P1 T2`: cost
//! `O(M(n log n) log n)` instead of the quadratic running sum.
//!
//! # The pure-Rust enclosure and its bound
//! [`Series::enclosure`] streams `t_i` and the partial sums as [`Enclosure`]s (each
//! operation rounded outward, `crate::scalar::Enclosure`'s docs prove the containment),
//! rescaling both by `2^-600` whenever the sum passes `2^600` (exact in the normal range;
//! the scale is returned) so that sums of `10^3000` are fine, and stops when the
//! geometric tail bound falls below `2^-60` of the sum (added to the upper end). Each term
//! costs at most six roundings (two integer conversions above `2^53`, the quotient, the
//! coin, the product with `t_{i-1}`, the weight `c(i)`), so `t_i`'s relative width is at
//! most about `(6 i + 2) 2^-52`, and the sum's at most that of its widest term plus one
//! rounding per addition: a priori at most `(7 n + 2) 2^-52` relative for `n` terms
//! (`1.6e-12` at `n = 1000`), in practice far less (the terms that matter are near the
//! peak); the width is part of every result and is checked by its users.

use crate::kernel::DefaultWeight;
use crate::scalar::{Coins, Enclosure};
#[cfg(feature = "mpfr")]
use rug::float::Round;
#[cfg(feature = "mpfr")]
use rug::ops::{AddAssignRound, DivAssignRound, MulAssignRound};
#[cfg(feature = "mpfr")]
use rug::{Float, Integer, Rational};

/// The coin weight of a term ratio.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoinWeight {
    /// 1.
    One,
    /// `p`.
    P,
    /// `q = 1 - p`.
    Q,
}

/// The ratio `t_i / t_{i-1} = w a1 a2 / (b1 b2)` of a series ([`Series`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Term {
    /// `w`.
    pub w: CoinWeight,
    /// `(a1, a2)`.
    pub a: (u64, u64),
    /// `(b1, b2)`, both positive.
    pub b: (u64, u64),
}

impl Term {
    /// `w a1 a2 / (b1 b2)`.
    pub fn new(w: CoinWeight, a: (u64, u64), b: (u64, u64)) -> Term {
        Term { w, a, b }
    }
    fn weight<'c, W>(&self, coins: &'c Coins<W>) -> Option<&'c W> {
        match self.w {
            CoinWeight::One => None,
            CoinWeight::P => Some(&coins.p),
            CoinWeight::Q => Some(&coins.q),
        }
    }
    fn enclosure(&self, coins: &Coins<Enclosure>) -> Enclosure {
        let a = u128::from(self.a.0) * u128::from(self.a.1);
        let b = u128::from(self.b.0) * u128::from(self.b.1);
        let r = Enclosure::ratio(a, b);
        match self.weight(coins) {
            Some(w) => r.mul(w),
            None => r,
        }
    }
}

/// The ratio function of a series: `i -> r(i)`, `i >= 1`.
pub type Ratio<'a> = Box<dyn Fn(u64) -> Term + 'a>;

/// `S = sum_{i=0}^{n} (c0 + slope i) t_i`, `t_0 = 1`, `t_i = t_{i-1} r(i)`.
pub struct Series<'a, W = DefaultWeight> {
    /// The last index `n`.
    pub n: u64,
    /// `r(i)`.
    pub ratio: Ratio<'a>,
    /// `c0`.
    pub c0: i64,
    /// `slope`.
    pub slope: i64,
    /// The coins the ratios' weights refer to.
    pub coins: Coins<W>,
}

impl<W> Series<'_, W> {
    fn weight(&self, i: u64) -> i64 {
        self.c0 + self.slope * i as i64
    }
}

/// The `f64` enclosure of a series, `value 2^scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaledEnclosure {
    /// The enclosure of `S 2^-scale`.
    pub value: Enclosure,
    /// The power of two taken out.
    pub scale: i64,
}

impl Series<'_, Enclosure> {
    /// A proved `f64` enclosure of the value, in pure Rust (module docs: rescaled, tail
    /// bounded, streamed in O(1) memory).
    pub fn enclosure(&self) -> ScaledEnclosure {
        const BIG: f64 = 4.149515568880993e180; // 2^600
        let mut t = Enclosure::point(1.0);
        let w0 = self.weight(0).max(0) as u64;
        let mut s = Enclosure::from_u64(w0);
        let mut scale = 0i64;
        let cmax = self.weight(0).max(self.weight(self.n)).max(1) as u64;
        let mut i = 1;
        while i <= self.n {
            let r = (self.ratio)(i).enclosure(&self.coins);
            t = t.mul(&r);
            let w = self.weight(i).max(0) as u64;
            if w == 1 {
                s = s.add(&t);
            } else if w > 0 {
                s = s.add(&t.mul(&Enclosure::from_u64(w)));
            }
            if t.is_zero() {
                break;
            }
            if s.hi() > BIG {
                s = s.scale2(-600);
                t = t.scale2(-600);
                scale += 600;
            }
            if i % 32 == 0 && i < self.n {
                let next = (self.ratio)(i + 1).enclosure(&self.coins).hi();
                let tail = t.geometric_tail(next, cmax);
                if tail < s.lo() * 8.673617379884035e-19 {
                    // 2^-60 of the sum: the tail is added to the upper end.
                    s = s.add(&Enclosure::from_range(0.0, tail));
                    return ScaledEnclosure { value: s, scale };
                }
            }
            i += 1;
        }
        ScaledEnclosure { value: s, scale }
    }
}

#[cfg(feature = "mpfr")]
struct Split {
    p: Integer,
    q: Integer,
    t: Integer,
}

#[cfg(feature = "mpfr")]
impl Series<'_, Rational> {
    /// `r(i)` as a fraction of integers `A / B`.
    fn integers(&self, i: u64) -> (Integer, Integer) {
        let term = (self.ratio)(i);
        let (a, b) = match term.weight(&self.coins) {
            None => (Integer::from(term.a.0), Integer::from(term.b.0)),
            Some(w) => (
                Integer::from(w.numer() * term.a.0),
                Integer::from(w.denom() * term.b.0),
            ),
        };
        (a * term.a.1, b * term.b.1)
    }

    fn split(&self, u: u64, v: u64) -> Split {
        if v - u == 1 {
            let (a, b) = self.integers(u);
            let t = Integer::from(&a * self.weight(u));
            return Split { p: a, q: b, t };
        }
        let m = u + (v - u) / 2;
        let left = self.split(u, m);
        let right = self.split(m, v);
        Split {
            t: left.t * &right.q + &left.p * right.t,
            p: left.p * right.p,
            q: left.q * right.q,
        }
    }

    /// The exact value.
    pub fn exact(&self) -> Rational {
        let head = Rational::from(self.weight(0));
        if self.n == 0 || self.integers(1).0 == 0 {
            // t_1 = 0 and so every later term (p = 1 makes every ratio 0).
            return head;
        }
        let s = self.split(1, self.n + 1);
        head + Rational::from((s.t, s.q))
    }

    /// A proved enclosure `[lo, hi]` of the value at `bits` bits (every term is
    /// non-negative and so is every weight `c(i)` on `0..=n`). Streams the terms: O(1)
    /// memory in `n`; stops once the geometric bound on the tail falls below
    /// `2^-(bits + 8)` of the sum, and adds that bound to `hi`.
    pub fn enclose(&self, bits: u32) -> (Float, Float) {
        let mut t_lo = Float::with_val(bits, 1);
        let mut t_hi = Float::with_val(bits, 1);
        let w0 = self.weight(0);
        let mut s_lo = Float::with_val(bits, w0);
        let mut s_hi = Float::with_val(bits, w0);
        let cmax = self.weight(0).max(self.weight(self.n)).max(1);
        let mut i = 1;
        while i <= self.n {
            let (a, b) = self.integers(i);
            t_lo.mul_assign_round(&a, Round::Down);
            t_lo.div_assign_round(&b, Round::Down);
            t_hi.mul_assign_round(&a, Round::Up);
            t_hi.div_assign_round(&b, Round::Up);
            let w = self.weight(i);
            if w == 1 {
                s_lo.add_assign_round(&t_lo, Round::Down);
                s_hi.add_assign_round(&t_hi, Round::Up);
            } else {
                s_lo.add_assign_round(
                    Float::with_val_round(bits, &t_lo * w, Round::Down).0,
                    Round::Down,
                );
                s_hi.add_assign_round(
                    Float::with_val_round(bits, &t_hi * w, Round::Up).0,
                    Round::Up,
                );
            }
            if t_hi.is_zero() {
                break;
            }
            // Tail check every 32 terms, once the ratios are below 1.
            if i % 32 == 0 && i < self.n {
                let (a, b) = self.integers(i + 1);
                if a < b {
                    // s = a/b rounded up; tail <= cmax t_hi s / (1 - s).
                    let s = Float::with_val_round(bits, Rational::from((a, b)), Round::Up).0;
                    let one_minus = Float::with_val_round(bits, 1 - &s, Round::Down).0;
                    let mut tail = Float::with_val_round(bits, &t_hi * &s, Round::Up).0;
                    tail.div_assign_round(&one_minus, Round::Up);
                    tail.mul_assign_round(cmax, Round::Up);
                    let mut small = s_lo.clone();
                    small >>= bits + 8;
                    if tail < small {
                        s_hi.add_assign_round(&tail, Round::Up);
                        return (s_lo, s_hi);
                    }
                }
            }
            i += 1;
        }
        (s_lo, s_hi)
    }
}

/// `p` times the ratio `num / den` of two non-negative enclosures, as an enclosure.
#[cfg(feature = "mpfr")]
pub fn ratio_enclosure(
    bits: u32,
    factor: &Rational,
    num: &(Float, Float),
    den: &(Float, Float),
) -> (Float, Float) {
    let mut lo = Float::with_val_round(bits, factor, Round::Down).0;
    lo.mul_assign_round(&num.0, Round::Down);
    lo.div_assign_round(&den.1, Round::Down);
    let mut hi = Float::with_val_round(bits, factor, Round::Up).0;
    hi.mul_assign_round(&num.1, Round::Up);
    hi.div_assign_round(&den.0, Round::Up);
    (lo, hi)
}

/// A rule's finite-ring flow at `0 < N < L`, as the rule's module states it, in the
/// weight arithmetic `W` (exact rationals or proved enclosures).
pub enum FiniteFlow<'a, W = DefaultWeight> {
    /// A closed form.
    Closed(W),
    /// `factor * S` for one series.
    Scaled {
        /// The prefactor.
        factor: W,
        /// The sum.
        sum: Series<'a, W>,
    },
    /// `factor * S_num / S_den`.
    Ratio {
        /// The prefactor.
        factor: W,
        /// The numerator sum.
        num: Series<'a, W>,
        /// The denominator sum.
        den: Series<'a, W>,
    },
}

impl FiniteFlow<'_, Enclosure> {
    /// A proved `f64` enclosure of the flow, in pure Rust ([`Series::enclosure`]; the
    /// prefactor, quotient and powers of two outward).
    pub fn enclosure(&self) -> Enclosure {
        match self {
            FiniteFlow::Closed(q) => *q,
            FiniteFlow::Scaled { factor, sum } => {
                let s = sum.enclosure();
                factor.mul(&s.value).scale2(s.scale)
            }
            FiniteFlow::Ratio { factor, num, den } => {
                let (a, b) = (num.enclosure(), den.enclosure());
                factor.mul(&a.value.div(&b.value)).scale2(a.scale - b.scale)
            }
        }
    }
}

#[cfg(feature = "mpfr")]
impl FiniteFlow<'_, Rational> {
    /// The exact value.
    pub fn exact(&self) -> Rational {
        match self {
            FiniteFlow::Closed(q) => q.clone(),
            FiniteFlow::Scaled { factor, sum } => factor * sum.exact(),
            FiniteFlow::Ratio { factor, num, den } => (factor * num.exact()) / den.exact(),
        }
    }

    /// A proved enclosure at `bits` bits, streamed.
    pub fn enclose(&self, bits: u32) -> (Float, Float) {
        match self {
            FiniteFlow::Closed(q) => (
                Float::with_val_round(bits, q, Round::Down).0,
                Float::with_val_round(bits, q, Round::Up).0,
            ),
            FiniteFlow::Scaled { factor, sum } => {
                let one = (Float::with_val(bits, 1), Float::with_val(bits, 1));
                ratio_enclosure(bits, factor, &sum.enclose(bits), &one)
            }
            FiniteFlow::Ratio { factor, num, den } => {
                ratio_enclosure(bits, factor, &num.enclose(bits), &den.enclose(bits))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::ExactProb;
    use crate::scalar::SmallRational;

    /// sum_{i=0}^{30} (2 + 3 i) t_i with t_i = t_{i-1} p 7 (31 - i) / (5 i), p = 3/4.
    fn series<W>(coins: Coins<W>) -> Series<'static, W> {
        Series {
            n: 30,
            ratio: Box::new(|i| Term::new(CoinWeight::P, (7, 31 - i), (5, i))),
            c0: 2,
            slope: 3,
            coins,
        }
    }

    #[test]
    fn the_pure_enclosure_contains_the_running_sum() {
        // Reference: the same running sum in f64, whose own error is far below 1e-12.
        let mut t = 1.0f64;
        let mut direct = 2.0f64;
        for i in 1..=30u64 {
            t *= 0.75 * (7 * (31 - i)) as f64 / (5 * i) as f64;
            direct += (2 + 3 * i) as f64 * t;
        }
        let coins = SmallRational::new(3, 4).unwrap().coins();
        let e = series(coins).enclosure();
        assert_eq!(e.scale, 0);
        assert!(
            (e.value.mid() - direct).abs() <= 1e-12 * direct,
            "{} {direct}",
            e.value
        );
        assert!(e.value.relative_width() < 1e-13, "{}", e.value);
    }

    /// `sum_{i=0}^{n} t_i` with one constant ratio `t_i / t_{i-1} = term` (c0 = 1, slope 0).
    fn geometric<W>(n: u64, term: Term, coins: Coins<W>) -> Series<'static, W> {
        Series {
            n,
            ratio: Box::new(move |_| term),
            c0: 1,
            slope: 0,
            coins,
        }
    }

    /// As [`geometric`], recording in `read` every index at which the ratio is read.
    fn recorded<'a, W>(
        n: u64,
        term: Term,
        read: &'a std::cell::RefCell<Vec<u64>>,
        coins: Coins<W>,
    ) -> Series<'a, W> {
        Series {
            n,
            ratio: Box::new(move |i| {
                read.borrow_mut().push(i);
                term
            }),
            c0: 1,
            slope: 0,
            coins,
        }
    }

    #[test]
    fn sums_beyond_2_to_the_600_are_rescaled_and_still_enclosed() {
        // sum_{i=0}^{1000} 2^i = 2^1001 - 1: the running sum passes 2^600 at i = 600 and
        // is divided by 2^600 once (it ends near 2^401), so the result is value 2^600
        // with value containing 2^401 - 2^-600, just below 2^401.
        let coins = SmallRational::new(1, 2).unwrap().coins();
        let e = geometric(1000, Term::new(CoinWeight::One, (2, 1), (1, 1)), coins).enclosure();
        assert_eq!(e.scale, 600);
        let top = 2f64.powi(401);
        assert!(
            e.value.lo() < top && e.value.hi() >= top * (1.0 - f64::EPSILON),
            "{}",
            e.value
        );
        assert!(e.value.relative_width() < 1e-12, "{}", e.value);
    }

    #[test]
    fn a_series_of_one_term_is_its_head() {
        // n = 0: S = c(0) t_0 = c0, whatever r(1) would be (here 7/5 p, never read).
        fn one_term<W>(coins: Coins<W>) -> Series<'static, W> {
            Series {
                n: 0,
                ratio: Box::new(|i| Term::new(CoinWeight::P, (7, 31 - i), (5, i))),
                c0: 5,
                slope: 3,
                coins,
            }
        }
        let e = one_term(SmallRational::new(3, 4).unwrap().coins()).enclosure();
        assert_eq!((e.value.lo(), e.value.hi(), e.scale), (5.0, 5.0, 0));
        #[cfg(feature = "mpfr")]
        {
            let coins = Coins::exact(&Rational::from((3, 4)));
            assert_eq!(one_term(coins).exact(), 5);
        }
    }

    #[test]
    fn the_enclosures_stop_when_the_tail_bound_is_negligible() {
        // sum_{i=0}^{n} 2^-i: the tail after term i is bounded by t_i r / (1 - r) = 2^-i,
        // tried every 32 terms with the next ratio r(i + 1); it falls below 2^-60 of the
        // sum (about 2) at i = 64. So the ratio is read at 1..=64 and at 33 and 65 for
        // the two tries, and the result (tail added above) contains 2 - 2^-n.
        let coins = SmallRational::new(1, 2).unwrap().coins();
        let read = std::cell::RefCell::new(Vec::new());
        let half = Term::new(CoinWeight::One, (1, 1), (2, 1));
        let halving = |n| recorded(n, half, &read, coins.clone());
        let e = halving(1000).enclosure();
        let mut want: Vec<u64> = (1..=64).chain([33, 65]).collect();
        want.sort_unstable();
        let mut got = read.take();
        got.sort_unstable();
        assert_eq!(got, want);
        assert_eq!(e.scale, 0);
        assert!(
            e.value.lo() < 2.0 && e.value.hi() >= 2.0 - f64::EPSILON,
            "{}",
            e.value
        );
        // A series that ends on a multiple of 32 is not tried there: the ratio is never
        // read beyond its last term.
        let e = halving(64).enclosure();
        assert_eq!(read.take().into_iter().max(), Some(64));
        assert!(
            e.value.lo() < 2.0 && e.value.hi() >= 2.0 - f64::EPSILON,
            "{}",
            e.value
        );
        // The MPFR enclosure at 64 bits stops below 2^-(64 + 8) of the sum: at i = 96,
        // after tries at 32 and 64 (reading 33, 65 and 97 for them).
        #[cfg(feature = "mpfr")]
        {
            let halving = |n| recorded(n, half, &read, Coins::exact(&Rational::from((1, 2))));
            let (lo, hi) = halving(1000).enclose(64);
            let mut want: Vec<u64> = (1..=96).chain([33, 65, 97]).collect();
            want.sort_unstable();
            let mut got = read.take();
            got.sort_unstable();
            assert_eq!(got, want);
            let exact = Rational::from(2) - Rational::from((1, Integer::from(1) << 1000u32));
            assert!(lo <= exact && hi >= exact, "{lo} {hi}");
            let _ = halving(64).enclose(64);
            assert_eq!(read.take().into_iter().max(), Some(64));
        }
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn a_slowly_decaying_sum_keeps_its_whole_tail() {
        // sum_{i=0}^{n} r^i with r = 1023/1024, n = 10^5: the tail bound t r / (1 - r) is
        // about 1023 t, so the early exit waits until 1023 t is below 2^-(bits + 8) of
        // the sum; a bound that forgot the 1 / (1 - r) would stop with about 2^-61 of the
        // sum missing, thousands of ulps at 64 bits. Exact: (1 - r^(n+1)) / (1 - r).
        use rug::ops::Pow;
        let slow = Term::new(CoinWeight::One, (1023, 1), (1024, 1));
        let n = 100_000u64;
        let r = Rational::from((1023, 1024));
        let exact = (Rational::from(1) - r.clone().pow(n as u32 + 1)) / (Rational::from(1) - r);
        let (lo, hi) = geometric(n, slow, Coins::exact(&Rational::from((1, 2)))).enclose(64);
        assert!(lo <= exact && hi >= exact, "{lo} {hi}");
        // Where it stops: the first try i (a multiple of 32) with 1023 r^i below 2^-72
        // of the partial sum (1 - r^(i+1)) / (1 - r), by f64 (no try is near the edge);
        // the try there reads r(i + 1) last. Without the 1 / (1 - r) it would stop
        // about 7800 terms earlier (at 43296).
        let rf = 1023.0f64 / 1024.0;
        let stop = (1..)
            .map(|k| 32 * k)
            .find(|&i| 1023.0 * rf.powi(i) < (1.0 - rf.powi(i + 1)) * 1024.0 * 2f64.powi(-72))
            .unwrap() as u64;
        let read = std::cell::RefCell::new(Vec::new());
        let _ = recorded(n, slow, &read, Coins::exact(&Rational::from((1, 2)))).enclose(64);
        assert_eq!(read.take().into_iter().max(), Some(stop + 1), "stop {stop}");
        let e = geometric(n, slow, SmallRational::new(1, 2).unwrap().coins()).enclosure();
        let v = exact.to_f64();
        assert!(
            e.scale == 0 && e.value.lo() <= v && v <= e.value.hi(),
            "{}",
            e.value
        );
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn binary_splitting_matches_the_running_sum() {
        // A direct loop over rationals is the reference.
        let p = Rational::from((3, 4));
        let s = series(Coins::exact(&p));
        let mut t = Rational::from(1);
        let mut direct = Rational::from(2);
        for i in 1..=30u64 {
            t *= Rational::from((7 * (31 - i), 5 * i)) * &p;
            direct += Rational::from(2 + 3 * i) * &t;
        }
        assert_eq!(s.exact(), direct);
        let (lo, hi) = s.enclose(100);
        assert!(lo <= direct && direct <= hi, "{lo} {hi}");
        let pure = series(p.coins()).enclosure();
        assert!(
            pure.value.lo() <= direct && direct <= pure.value.hi(),
            "{}",
            pure.value
        );
    }
}
