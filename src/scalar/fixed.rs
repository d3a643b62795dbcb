//! [`FixedInterval`]: a pure-Rust proved enclosure `[lo, hi]` at a fixed precision of
//! `64 N` bits, with no allocation (issue 17 item 5: the fast path of proved tables).
//!
//! # What it is
//! Each end is a dyadic number `(-1)^s M 2^e` with an `N`-limb mantissa `M` (normalised:
//! `2^(64N-1) <= M < 2^(64N)`, or `M = 0`) and an `i64` exponent. Every operation rounds
//! the lower end toward `-inf` and the upper end toward `+inf`, so the exact value of a
//! formula at the exact inputs lies in the result, as for the MPFR
//! [`Interval`](super::Interval) (DESIGN.md section 3, "Proved digits").
//!
//! # Error bound per operation (each end)
//! - `+`, `-`, `*`: the exact result is formed in a wide integer buffer and rounded once
//!   in the outward direction: at most 1 ulp (`2^-(64N-1)` relative) outward, never inward.
//!   An addend below a quarter ulp of the other is not formed: the result is the larger
//!   operand (rounding toward it) or its neighbour 1 ulp outward, also exact in direction.
//! - `/` and `sqrt`: a Newton approximation (multiplications only, not trusted), moved
//!   4 ulps outward, then an exact integer check of the candidate end, `Q B <= A` for a
//!   quotient rounded down and `Q B >= A` up, `S^2 <= A` and `S^2 >= A` for a root (`A`
//!   the scaled dividend or radicand), stepping 1 ulp outward (at most 8 steps) until it
//!   holds. The end is rigorous by the check alone, whatever the approximation; it lies
//!   within about 7 ulps outward (the approximation is good to about 3 ulps), and where
//!   one approximate reciprocal or root serves both ends of an interval, the far end is
//!   moved out by the interval's own spread as well.
//!
//! # When it gives up
//! Whatever it cannot enclose at this precision becomes *undecided* (the analogue of
//! a NaN end): a divisor interval containing 0, the square root of a negative interval,
//! an `f64` that is not finite, a rational whose numerator or denominator does not fit
//! in 128 bits, an exponent beyond `+-2^40`, a check that did not settle in 8 steps.
//! Undecided propagates through every operation; [`FixedInterval::is_valid`] is then
//! `false` and the caller falls back to MPFR ([`crate::proved::prove_decimal`] does).

// Limb arithmetic indexes several arrays with one counter (carries run across them).
#![allow(clippy::needless_range_loop)]

use super::ball::{Ball, Dd, Mid};
use super::Real;
use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// The capacity, in 64-bit limbs, of the wide integer buffers: `2N + 2` at `N = 3`,
/// and an `N`-limb mantissa times `10^k` up to `k = 96` (small buffers are fast to move;
/// a value beyond them is undecided).
const CAP: usize = 8;
/// The powers of ten kept in a table (the decimal scalings of [`FixedInterval::decimal_digits`]).
const POW10_CACHED: u64 = 120;
/// The exponent range beyond which an end is undecided.
const EXP_LIMIT: i64 = 1 << 40;
/// The most 1-ulp steps the exact check of a quotient or root may take.
const MAX_STEPS: usize = 8;
/// The longest digit string of a [`Buf`] (`64 CAP` bits: at most `64 CAP / 3 + 1`
/// digits), rounded up to whole passes of nine.
const DIGITS_CAP: usize = 64 * CAP / 3 + 18;
/// The precision, in bits, of the double-double start of the Newton iterations of a
/// reciprocal or inverse root (about 104 bits: one iteration reaches 192).
const DD_START_BITS: u64 = 100;
/// How many ulps above a midpoint quotient or root rounded down the exact value may lie
/// ([`FixedMid`]: checked exactly, so the midpoint's error is at most `NEAR_ULPS + 1`
/// ulps; the Newton candidate moved [`MARGIN`] down is about 7 ulps below).
const NEAR_ULPS: u64 = 16;
/// How many ulps outward a Newton candidate for a quotient or root is moved before its
/// exact check (the approximation is good to about 3 ulps, so the check nearly always
/// holds at once).
const MARGIN: u64 = 4;

/// A little-endian unsigned integer of at most [`CAP`] limbs.
#[derive(Clone, Copy)]
struct Buf {
    l: [u64; CAP],
    n: usize,
}

impl Buf {
    #[inline]
    fn zero() -> Buf {
        Buf { l: [0; CAP], n: 0 }
    }
    #[inline]
    fn from_limbs(m: &[u64]) -> Buf {
        let mut b = Buf::zero();
        b.l[..m.len()].copy_from_slice(m);
        b.n = m.len();
        b.trim();
        b
    }
    #[inline]
    fn trim(&mut self) {
        while self.n > 0 && self.l[self.n - 1] == 0 {
            self.n -= 1;
        }
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.n == 0
    }
    #[inline]
    fn bits(&self) -> u64 {
        if self.n == 0 {
            0
        } else {
            64 * self.n as u64 - u64::from(self.l[self.n - 1].leading_zeros())
        }
    }
    /// `self << s`; `None` when it does not fit.
    #[inline]
    fn shl(&self, s: u64) -> Option<Buf> {
        if self.is_zero() {
            return Some(*self);
        }
        if self.bits() + s > 64 * CAP as u64 {
            return None;
        }
        let (w, b) = ((s / 64) as usize, (s % 64) as u32);
        let mut r = Buf::zero();
        for i in 0..self.n {
            r.l[i + w] |= self.l[i] << b;
            if b > 0 && i + w + 1 < CAP {
                r.l[i + w + 1] |= self.l[i] >> (64 - b);
            }
        }
        r.n = (self.n + w + 1).min(CAP);
        r.trim();
        Some(r)
    }
    /// `self >> s` and whether a non-zero bit was shifted out.
    #[inline]
    fn shr_sticky(&self, s: u64) -> (Buf, bool) {
        if s >= self.bits() {
            return (Buf::zero(), !self.is_zero());
        }
        let (w, b) = ((s / 64) as usize, (s % 64) as u32);
        // The whole limbs shifted out, then the low b bits of the next (none for b = 0).
        let sticky = self.l[..w].iter().any(|&x| x != 0) || self.l[w] & ((1u64 << b) - 1) != 0;
        let mut r = Buf::zero();
        for i in w..self.n {
            let mut v = self.l[i] >> b;
            if b > 0 && i + 1 < self.n {
                v |= self.l[i + 1] << (64 - b);
            }
            r.l[i - w] = v;
        }
        r.n = self.n - w;
        r.trim();
        (r, sticky)
    }
    /// Bit `i`.
    #[inline]
    fn bit(&self, i: u64) -> bool {
        // The position in its limb as `i & 63`, a shift below 64 by construction.
        let w = (i / 64) as usize;
        w < self.n && (self.l[w] >> (i & 63)) & 1 == 1
    }
    /// `true` when a bit below bit `i` is set.
    #[inline]
    fn any_below(&self, i: u64) -> bool {
        let w = ((i / 64) as usize).min(self.n);
        if self.l[..w].iter().any(|&x| x != 0) {
            return true;
        }
        w < self.n && !i.is_multiple_of(64) && self.l[w] & ((1u64 << (i & 63)) - 1) != 0
    }
    #[inline]
    fn add(&self, o: &Buf) -> Option<Buf> {
        let n = self.n.max(o.n);
        let mut r = Buf::zero();
        let mut carry = 0u64;
        for i in 0..n {
            let (s1, c1) = self.l[i].overflowing_add(o.l[i]);
            let (s2, c2) = s1.overflowing_add(carry);
            r.l[i] = s2;
            carry = u64::from(c1) + u64::from(c2);
        }
        r.n = n;
        if carry > 0 {
            if n == CAP {
                return None;
            }
            r.l[n] = carry;
            r.n = n + 1;
        }
        r.trim();
        Some(r)
    }
    /// `self - o`, for `self >= o`.
    #[inline]
    fn sub(&self, o: &Buf) -> Buf {
        debug_assert!(self.cmp(o) != Ordering::Less);
        let mut r = Buf::zero();
        let mut borrow = 0u64;
        for i in 0..self.n {
            let (d1, b1) = self.l[i].overflowing_sub(o.l[i]);
            let (d2, b2) = d1.overflowing_sub(borrow);
            r.l[i] = d2;
            borrow = u64::from(b1) + u64::from(b2);
        }
        r.n = self.n;
        r.trim();
        r
    }
    #[inline]
    fn small(x: u64) -> Buf {
        Buf::from_limbs(&[x])
    }
    #[inline]
    fn mul(&self, o: &Buf) -> Option<Buf> {
        // (A zero factor, n = 0, gives the zero buffer through the loops.)
        if self.n + o.n > CAP {
            return None;
        }
        let mut r = Buf::zero();
        for i in 0..self.n {
            let mut carry = 0u128;
            let a = u128::from(self.l[i]);
            for j in 0..o.n {
                let t = a * u128::from(o.l[j]) + u128::from(r.l[i + j]) + carry;
                r.l[i + j] = t as u64;
                carry = t >> 64;
            }
            r.l[i + o.n] = carry as u64;
        }
        r.n = self.n + o.n;
        r.trim();
        Some(r)
    }
    fn mul_small(&self, x: u64) -> Option<Buf> {
        self.mul(&Buf::small(x))
    }
    #[inline]
    fn cmp(&self, o: &Buf) -> Ordering {
        if self.n != o.n {
            return self.n.cmp(&o.n);
        }
        for i in (0..self.n).rev() {
            match self.l[i].cmp(&o.l[i]) {
                Ordering::Equal => {}
                other => return other,
            }
        }
        Ordering::Equal
    }
    /// The decimal digits.
    fn decimal_string(self) -> String {
        let mut buf = [0u8; DIGITS_CAP];
        self.decimal_into(&mut buf).to_owned()
    }
    /// The decimal digits, written into `out` (no allocation): 32-bit halves divided by
    /// 10^9 in u64 arithmetic (division by a constant is a multiplication there), 9
    /// digits per pass, least significant first, filled from the end of `out`.
    fn decimal_into(self, out: &mut [u8; DIGITS_CAP]) -> &str {
        const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
            2021222324252627282930313233343536373839\
            4041424344454647484950515253545556575859\
            6061626364656667686970717273747576777879\
            8081828384858687888990919293949596979899";
        let mut halves = [0u32; 2 * CAP];
        let mut n = 2 * self.n;
        for i in 0..self.n {
            halves[2 * i] = self.l[i] as u32;
            halves[2 * i + 1] = (self.l[i] >> 32) as u32;
        }
        let mut start = DIGITS_CAP;
        loop {
            while n > 0 && halves[n - 1] == 0 {
                n -= 1;
            }
            if n == 0 {
                break;
            }
            let mut rem = 0u64;
            for h in halves[..n].iter_mut().rev() {
                let cur = (rem << 32) + u64::from(*h); // rem < 10^9: the low half is free
                *h = (cur / 1_000_000_000) as u32;
                rem = cur % 1_000_000_000;
            }
            // Nine digits: four pairs from the table, then one.
            for _ in 0..4 {
                let pair = (rem % 100) as usize;
                rem /= 100;
                start -= 2;
                out[start..start + 2].copy_from_slice(&PAIRS[2 * pair..2 * pair + 2]);
            }
            start -= 1;
            out[start] = b'0' + rem as u8;
        }
        if start == DIGITS_CAP {
            return "0";
        }
        // The leading zeros of the last pass of nine (a non-zero value has a non-zero
        // digit, so this stops inside `out`).
        while out[start] == b'0' {
            start += 1;
        }
        core::str::from_utf8(&out[start..]).expect("ASCII digits")
    }
    /// `10^k`, from a table built once for `k <= POW10_CACHED`.
    fn pow10(k: u64) -> Option<Buf> {
        static TABLE: std::sync::OnceLock<Vec<Buf>> = std::sync::OnceLock::new();
        let table =
            TABLE.get_or_init(|| (0..=POW10_CACHED).map_while(Buf::pow10_uncached).collect());
        match table.get(k as usize) {
            Some(b) => Some(*b),
            None => Buf::pow10_uncached(k),
        }
    }
    /// `10^k`, computed.
    fn pow10_uncached(k: u64) -> Option<Buf> {
        let mut r = Buf::small(1);
        let mut k = k;
        while k >= 19 {
            r = r.mul_small(10_000_000_000_000_000_000)?;
            k -= 19;
        }
        r.mul_small(10u64.pow(k as u32))
    }
}

/// One end: `(-1)^neg m 2^exp`, `m` normalised (top bit of `m[N-1]` set) or zero.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dyadic<const N: usize> {
    neg: bool,
    exp: i64,
    m: [u64; N],
}

impl<const N: usize> Dyadic<N> {
    const BITS: u64 = 64 * N as u64;
    const ZERO: Dyadic<N> = Dyadic {
        neg: false,
        exp: 0,
        m: [0; N],
    };

    #[inline]
    fn is_zero(&self) -> bool {
        self.m[N - 1] == 0
    }
    #[inline]
    fn buf(&self) -> Buf {
        Buf::from_limbs(&self.m)
    }
    /// `(-1)^neg b 2^exp`, rounded to `N` limbs: magnitude up when `up`, else down.
    #[inline]
    fn round(neg: bool, b: &Buf, exp: i64, up: bool) -> Option<Dyadic<N>> {
        let bits = b.bits();
        if bits == 0 {
            return Some(Dyadic::ZERO);
        }
        let (mut m, mut e) = if bits > Self::BITS {
            let s = bits - Self::BITS;
            let (mut t, sticky) = b.shr_sticky(s);
            if sticky && up {
                t = t.add(&Buf::small(1))?;
            }
            (t, exp + s as i64)
        } else {
            let s = Self::BITS - bits;
            (b.shl(s)?, exp - s as i64)
        };
        if m.bits() > Self::BITS {
            // 2^(64N) after an increment: exactly representable one bit lower.
            m = m.shr_sticky(1).0;
            e += 1;
        }
        if !(-EXP_LIMIT..=EXP_LIMIT).contains(&e) {
            return None;
        }
        let mut out = [0u64; N];
        out.copy_from_slice(&m.l[..N]);
        Some(Dyadic {
            neg,
            exp: e,
            m: out,
        })
    }
    fn from_u128(neg: bool, x: u128) -> Option<Dyadic<N>> {
        Dyadic::round(
            neg,
            &Buf::from_limbs(&[x as u64, (x >> 64) as u64]),
            0,
            false,
        )
        .filter(|_| N >= 2)
    }
    /// The finite `f64` `x` exactly (53 bits fit in any `N >= 1`).
    fn from_f64(x: f64) -> Option<Dyadic<N>> {
        if !x.is_finite() {
            return None;
        }
        if x == 0.0 {
            return Some(Dyadic::ZERO);
        }
        let bits = x.abs().to_bits();
        let (biased, frac) = ((bits >> 52) as i64, bits & ((1u64 << 52) - 1));
        let (mant, exp) = if biased == 0 {
            (frac, -1074)
        } else {
            (frac + (1u64 << 52), biased - 1075) // the implicit leading bit
        };
        Some(Dyadic::from_u64(x.is_sign_negative(), mant, exp))
    }
    /// `(-1)^neg v 2^e` exactly, `v != 0`.
    #[inline]
    fn from_u64(neg: bool, v: u64, e: i64) -> Dyadic<N> {
        let lz = v.leading_zeros();
        let mut m = [0u64; N];
        m[N - 1] = v << lz;
        Dyadic {
            neg,
            exp: e - i64::from(lz) - 64 * (N as i64 - 1),
            m,
        }
    }
    /// The mantissa `m 2^e`, plus 1 ulp when `inc`; `None` beyond the exponent range.
    #[inline]
    fn finish(neg: bool, mut m: [u64; N], mut e: i64, inc: bool) -> Option<Dyadic<N>> {
        if inc {
            let mut carry = true;
            for limb in m.iter_mut() {
                let (v, c) = limb.overflowing_add(u64::from(carry));
                *limb = v;
                carry = c;
                if !carry {
                    break;
                }
            }
            if carry {
                // 2^(64N): exactly 2^(64N-1) one exponent up.
                m[N - 1] = 1 << 63;
                e += 1;
            }
        }
        if !(-EXP_LIMIT..=EXP_LIMIT).contains(&e) {
            return None;
        }
        Some(Dyadic { neg, exp: e, m })
    }
    /// The value rounded toward zero to an `f64` scaled by `2^-scale`, i.e.
    /// `(t, scale)` with `|self| ~ t 2^scale`, `t` in [1, 2).
    fn top(&self) -> (f64, i64) {
        let t = self.m[N - 1] as f64 / 9_223_372_036_854_775_808.0; // 2^63
        (t, self.exp + Self::BITS as i64 - 1)
    }
    /// [`Dyadic::top`] to about 105 bits: `(t, scale)` with `|self| ~ t 2^scale`, `t` a
    /// double-double in [1, 2) from the top two limbs (the start of the Newton
    /// iterations; not trusted).
    fn top_dd(&self) -> (Dd, i64) {
        let top = self.m[N - 1];
        // The limb below the top (0 for N = 1).
        let next = self.m.iter().rev().nth(1).map_or(0, |&l| l);
        // 2^-52, 2^-63, 2^-127: the top 53 bits exactly, the next 11 exactly, then 53.
        let hi = (top >> 11) as f64 / 4_503_599_627_370_496.0;
        let lo = (top & 0x7ff) as f64 / 9_223_372_036_854_775_808.0
            + next as f64 / 170_141_183_460_469_231_731_687_303_715_884_105_728.0;
        let (hi, lo) = super::wide::quick_two_sum(hi, lo);
        (Dd { hi, lo }, self.exp + Self::BITS as i64 - 1)
    }
    /// `t 2^s` for `t` a finite positive double-double: both parts in one 128-bit
    /// integer (the bits of the trailing part below `2^-117` of the leading one are
    /// dropped), normalised into the top two limbs. An approximation, not trusted.
    fn scaled_dd(t: Dd, s: i64) -> Option<Dyadic<N>> {
        let split = |x: f64| {
            let bits = x.abs().to_bits();
            let (biased, frac) = ((bits >> 52) as i64, bits & ((1u64 << 52) - 1));
            (frac + (1u64 << 52), biased - 1075) // the implicit leading bit
        };
        if !(t.hi.is_normal() && t.hi.is_sign_positive()) {
            return None;
        }
        // hi = mh 2^eh, so t = (mh 2^64 + lo 2^(64 - eh)) 2^(eh - 64).
        let (mh, eh) = split(t.hi);
        let mut v = u128::from(mh) << 64;
        if t.lo.is_normal() {
            let (ml, el) = split(t.lo);
            let shift = el - eh + 64;
            let part = match shift {
                0..=63 => u128::from(ml) << shift,
                -63..=-1 => u128::from(ml >> -shift),
                _ => 0,
            };
            v = if t.lo.is_sign_positive() {
                v + part
            } else {
                v - part
            };
        }
        let lz = v.leading_zeros();
        let v = v << lz;
        let mut m = [0u64; N];
        m[N - 1] = (v >> 64) as u64;
        m[N - 2] = v as u64;
        Some(Dyadic {
            neg: false,
            exp: eh - 64 - i64::from(lz) - 64 * (N as i64 - 2) + s,
            m,
        })
    }
    fn cmp_mag(&self, o: &Dyadic<N>) -> Ordering {
        match (self.is_zero(), o.is_zero()) {
            (true, true) => return Ordering::Equal,
            (true, false) => return Ordering::Less,
            (false, true) => return Ordering::Greater,
            _ => {}
        }
        self.exp
            .cmp(&o.exp)
            .then_with(|| self.m.iter().rev().cmp(o.m.iter().rev()))
    }
    fn cmp_val(&self, o: &Dyadic<N>) -> Ordering {
        let sign = |d: &Dyadic<N>| {
            if d.is_zero() {
                0
            } else if d.neg {
                -1
            } else {
                1
            }
        };
        match sign(self).cmp(&sign(o)) {
            Ordering::Equal => {}
            other => return other,
        }
        match sign(self) {
            0 => Ordering::Equal,
            1 => self.cmp_mag(o),
            _ => o.cmp_mag(self),
        }
    }
    fn negate(mut self) -> Dyadic<N> {
        if !self.is_zero() {
            self.neg = !self.neg;
        }
        self
    }
    /// `|a| + |b|` (`sub = false`) or `|a| - |b|` (`sub = true`, `|a| > |b|`), with the
    /// sign `neg`, magnitude rounded up when `up`.
    fn mag_add(neg: bool, a: &Dyadic<N>, b: &Dyadic<N>, sub: bool, up: bool) -> Option<Dyadic<N>> {
        if b.is_zero() {
            return Some(Dyadic { neg, ..*a });
        }
        debug_assert!(a.exp >= b.exp);
        let sh = (a.exp - b.exp) as u64;
        if sh > Self::BITS + 1 {
            // |b| < 2^(b.exp + 64N) <= 2^(a.exp - 2): under a quarter ulp of a.
            return match (sub, up) {
                (false, false) | (true, true) => Some(Dyadic { neg, ..*a }),
                (false, true) => Dyadic::finish(neg, a.m, a.exp, true),
                // a - b > a - ulp/4 > a - ulp: a - ulp (exact below a) is a lower bound.
                (true, false) => Dyadic::round(neg, &a.buf().sub(&Buf::small(1)), a.exp, false),
            };
        }
        // x = A 2^64, y = B 2^64 >> sh (N + 1 limbs); bits below y's last limb are only
        // lost when sh > 64, and then |b| < 2^-63 |a|.
        // B 2^64 as N + 1 limbs, zero above (w <= N, so every index below is in range).
        let mut bx = [0u64; 2 * CAP];
        bx[1..=N].copy_from_slice(&b.m);
        let mut x = [0u64; CAP];
        x[1..=N].copy_from_slice(&a.m);
        let mut y = [0u64; CAP];
        let (w, r) = ((sh / 64) as usize, (sh % 64) as u32);
        if r == 0 {
            y[..=N].copy_from_slice(&bx[w..=N + w]);
        } else {
            for i in 0..=N {
                y[i] = (bx[i + w] >> r) | (bx[i + w + 1] << (64 - r));
            }
        }
        let mut sticky = bx[..w].iter().any(|&v| v != 0);
        if r > 0 {
            sticky |= bx[w] & ((1u64 << r) - 1) != 0;
        }
        let mut s = [0u64; CAP];
        // s 2^(a.exp - 64) is the sum; its top N limbs s[1..=N] are in units of 2^a.exp.
        let mut e = a.exp;
        if !sub {
            let mut carry = false;
            for i in 0..=N {
                let (v1, c1) = x[i].overflowing_add(y[i]);
                let (v2, c2) = v1.overflowing_add(u64::from(carry));
                s[i] = v2;
                carry = c1 || c2;
            }
            if carry {
                sticky |= s[0] & 1 != 0;
                for i in 0..N {
                    s[i] = (s[i] >> 1) | (s[i + 1] << 63);
                }
                s[N] = (s[N] >> 1) | (1 << 63);
                e += 1;
            }
        } else {
            let mut borrow = false;
            for i in 0..=N {
                let (v1, b1) = x[i].overflowing_sub(y[i]);
                let (v2, b2) = v1.overflowing_sub(u64::from(borrow));
                s[i] = v2;
                borrow = b1 || b2;
            }
            if sticky {
                // The exact difference lies in (s - 1, s): step down one unit.
                for limb in s.iter_mut().take(N + 1) {
                    let (v, b) = limb.overflowing_sub(1);
                    *limb = v;
                    if !b {
                        break;
                    }
                }
            }
            // Normalise: with sticky the shift is at most 1 bit (see above); without,
            // the difference is exact and any shift is.
            let top = s[..=N].iter().rposition(|&v| v != 0)?;
            let lz = u64::from(s[top].leading_zeros()) + 64 * (N - top) as u64;
            if lz > 0 {
                let (lw, lr) = ((lz / 64) as usize, (lz % 64) as u32);
                for i in (0..=N).rev() {
                    let hi = if i >= lw { s[i - lw] } else { 0 };
                    let lo = if i > lw { s[i - lw - 1] } else { 0 };
                    s[i] = if lr == 0 {
                        hi
                    } else {
                        (hi << lr) | (lo >> (64 - lr))
                    };
                }
                e -= lz as i64;
            }
        }
        sticky |= s[0] != 0;
        let mut m = [0u64; N];
        m.copy_from_slice(&s[1..=N]);
        Dyadic::finish(neg, m, e, sticky && up)
    }
    /// `a + b`, rounded toward `+inf` when `up`, else toward `-inf`.
    #[inline]
    fn add(a: &Dyadic<N>, b: &Dyadic<N>, up: bool) -> Option<Dyadic<N>> {
        if a.is_zero() {
            return Some(*b);
        }
        if b.is_zero() {
            return Some(*a);
        }
        if a.neg == b.neg {
            // The operand of the larger exponent first (the far case needs it there).
            let (x, y) = if a.exp >= b.exp { (a, b) } else { (b, a) };
            return Dyadic::mag_add(a.neg, x, y, false, up != a.neg);
        }
        match a.cmp_mag(b) {
            Ordering::Equal => Some(Dyadic::ZERO),
            Ordering::Greater => Dyadic::mag_add(a.neg, a, b, true, up != a.neg),
            Ordering::Less => Dyadic::mag_add(b.neg, b, a, true, up != b.neg),
        }
    }
    #[inline]
    fn mul(a: &Dyadic<N>, b: &Dyadic<N>, up: bool) -> Option<Dyadic<N>> {
        if a.is_zero() || b.is_zero() {
            return Some(Dyadic::ZERO);
        }
        let neg = a.neg != b.neg;
        // The exact 2N-limb product; normalised inputs put its top bit at 128N-1 or 128N-2.
        let mut p = [0u64; CAP];
        for i in 0..N {
            let mut carry = 0u128;
            let x = u128::from(a.m[i]);
            for j in 0..N {
                let t = x * u128::from(b.m[j]) + u128::from(p[i + j]) + carry;
                p[i + j] = t as u64;
                carry = t >> 64;
            }
            p[i + N] = carry as u64;
        }
        let mut m = [0u64; N];
        let (sticky, e) = if p[2 * N - 1] >> 63 == 1 {
            m.copy_from_slice(&p[N..2 * N]);
            (
                p[..N].iter().any(|&x| x != 0),
                a.exp + b.exp + Self::BITS as i64,
            )
        } else {
            for i in 0..N {
                m[i] = (p[N + i] << 1) | (p[N + i - 1] >> 63);
            }
            (
                p[..N - 1].iter().any(|&x| x != 0) || p[N - 1] << 1 != 0,
                a.exp + b.exp + Self::BITS as i64 - 1,
            )
        };
        Dyadic::finish(neg, m, e, sticky && (up != neg))
    }
    /// The enclosure `[lo, hi]` of `(-1)^neg n / d` (`n, d > 0`) from one exact long
    /// division: `Q = floor(n 2^s / d)` with more than `64N` bits and its remainder;
    /// each end is `Q` rounded in its direction (a non-zero remainder counts as sticky).
    fn ratio_u64(neg: bool, n: u128, d: u64) -> Option<(Dyadic<N>, Dyadic<N>)> {
        let (q, e, inexact) = Dyadic::<N>::ratio_floor(n, d)?;
        // Magnitude down and up; for a negative value the lower end is the larger one.
        let small = Dyadic::round_sticky(neg, &q, e, false, inexact)?;
        let large = Dyadic::round_sticky(neg, &q, e, true, inexact)?;
        Some(if neg { (large, small) } else { (small, large) })
    }
    /// `(Q, -s, inexact)` with `Q = floor(n 2^s / d)` of more than `64N` bits (`n, d > 0`)
    /// and `inexact` when the remainder is not 0.
    fn ratio_floor(n: u128, d: u64) -> Option<(Buf, i64, bool)> {
        let bn = 128 - u64::from(n.leading_zeros());
        let bd = 64 - u64::from(d.leading_zeros());
        // n 2^s has 64N + bd + 1 bits (at least n's), so Q has at least 64N + 1.
        let s = (Self::BITS + bd + 1).saturating_sub(bn);
        let x = Buf::from_limbs(&[n as u64, (n >> 64) as u64]).shl(s)?;
        let mut q = Buf::zero();
        let inexact = if let Ok(d) = u32::try_from(d) {
            // In 32-bit halves with 64-bit division (a machine instruction, where a
            // 128-bit one is a library call).
            let d = u64::from(d);
            let mut rem = 0u64;
            for i in (0..x.n).rev() {
                let (hi, lo) = (x.l[i] >> 32, x.l[i] & 0xffff_ffff);
                // `+` where `|` would do the same (the low 32 bits are free).
                let cur = (rem << 32) + hi;
                let (qh, r) = (cur / d, cur % d);
                let cur = (r << 32) + lo;
                let (ql, r) = (cur / d, cur % d);
                q.l[i] = (qh << 32) | ql;
                rem = r;
            }
            rem != 0
        } else {
            let mut rem = 0u128;
            for i in (0..x.n).rev() {
                let cur = (rem << 64) | u128::from(x.l[i]);
                let quot = cur / u128::from(d);
                q.l[i] = quot as u64;
                rem = cur - quot * u128::from(d);
            }
            rem != 0
        };
        q.n = x.n;
        q.trim();
        Some((q, -(s as i64), inexact))
    }
    /// [`Dyadic::round`] of `b + f` for an unknown `0 <= f < 1` that is non-zero when
    /// `sticky`; `None` unless `b` has more than `64N` bits (a bit must be dropped).
    fn round_sticky(neg: bool, b: &Buf, exp: i64, up: bool, sticky: bool) -> Option<Dyadic<N>> {
        let bits = b.bits();
        if bits <= Self::BITS {
            return None;
        }
        let sh = bits - Self::BITS;
        let (t, dropped) = b.shr_sticky(sh);
        let mut m = [0u64; N];
        m.copy_from_slice(&t.l[..N]);
        Dyadic::finish(neg, m, exp + sh as i64, up && (dropped || sticky))
    }
    /// The exact product of two `N`-limb mantissas (the checks of [`Dyadic::div_with`]
    /// and [`Dyadic::sqrt_with`]).
    #[inline]
    fn mul_nn(a: &[u64; N], b: &[u64; N]) -> Buf {
        let mut p = Buf::zero();
        for i in 0..N {
            let mut carry = 0u128;
            let x = u128::from(a[i]);
            for j in 0..N {
                let t = x * u128::from(b[j]) + u128::from(p.l[i + j]) + carry;
                p.l[i + j] = t as u64;
                carry = t >> 64;
            }
            p.l[i + N] = carry as u64;
        }
        p.n = 2 * N;
        p.trim();
        p
    }
    /// [`Dyadic::mul_nn`] when `a` has at most `N` limbs, else the general product.
    #[inline]
    fn mul_buf(a: &Buf, b: &[u64; N]) -> Option<Buf> {
        if a.n <= N {
            let mut x = [0u64; N];
            x.copy_from_slice(&a.l[..N]);
            Some(Dyadic::mul_nn(&x, b))
        } else {
            a.mul(&Buf::from_limbs(b))
        }
    }
    /// An approximation of `1/b` (`b != 0`) to about `64N - 4` bits: Newton's
    /// `y <- y + y (1 - b y)` from the `f64` reciprocal. Not trusted: [`Dyadic::div`]
    /// checks its result exactly.
    fn recip_approx(b: &Dyadic<N>) -> Option<Dyadic<N>> {
        let (t, s) = b.top_dd();
        let mut y = Dyadic::scaled_dd(Dd::of(1.0).div(t), -s)?;
        let mag = Dyadic { neg: false, ..*b };
        let one = Dyadic::from_f64(1.0)?;
        let mut prec = DD_START_BITS;
        while prec < Self::BITS {
            let e = Dyadic::add(&one, &Dyadic::mul(&mag, &y, false)?.negate(), false)?;
            y = Dyadic::add(&y, &Dyadic::mul(&y, &e, false)?, false)?;
            prec *= 2;
        }
        Some(y)
    }
    /// `a / b` (`b != 0`), rounded toward `+inf` when `up`, else toward `-inf`.
    fn div(a: &Dyadic<N>, b: &Dyadic<N>, up: bool) -> Option<Dyadic<N>> {
        Dyadic::div_with(a, b, &Dyadic::recip_approx(b)?, up, MARGIN)
    }
    /// [`Dyadic::div`] from an approximate reciprocal `y` of `|b|`: the candidate
    /// `|a| y` moved `margin` ulps outward, then checked exactly and stepped outward 1 ulp
    /// at a time (at most [`MAX_STEPS`]) until the check holds.
    fn div_with(
        a: &Dyadic<N>,
        b: &Dyadic<N>,
        y: &Dyadic<N>,
        up: bool,
        margin: u64,
    ) -> Option<Dyadic<N>> {
        if a.is_zero() {
            return Some(Dyadic::ZERO);
        }
        // The candidate |a| y (div_checked reads its magnitude only).
        let q = Dyadic::mul(a, y, false)?;
        Dyadic::div_checked(a, b, &q, up, margin, false)
    }
    /// The quotient `a / b` (`a != 0`) from a candidate `q` of its magnitude (the sign
    /// of `q` is not read): `q` moved
    /// `margin` ulps outward, then checked exactly and stepped outward 1 ulp at a time (at
    /// most [`MAX_STEPS`]) until the check holds. With `near` (and the magnitude rounded
    /// down) also the exact check that `|Q| + NEAR_ULPS` ulps is at least `|a / b|`, so
    /// the result is within `NEAR_ULPS + 1` ulps of the quotient (`None` when that check
    /// fails).
    fn div_checked(
        a: &Dyadic<N>,
        b: &Dyadic<N>,
        q: &Dyadic<N>,
        up: bool,
        margin: u64,
        near: bool,
    ) -> Option<Dyadic<N>> {
        let neg = a.neg != b.neg;
        let mag_up = up != neg;
        let q = *q;
        if q.is_zero() {
            return None;
        }
        // Exact check of the candidate |q| = Q 2^eq against |a| / |b|:
        // Q B 2^(eq + eb) against A 2^ea, i.e. P = Q B against T = A 2^d.
        let d = a.exp - q.exp - b.exp;
        if !(0..=2 * Self::BITS as i64 + 64).contains(&d) {
            return None;
        }
        let target = a.buf().shl(d as u64)?;
        let bb = b.buf();
        let shift = Buf::small(margin);
        let mut qq = if mag_up {
            q.buf().add(&shift)?
        } else {
            q.buf().sub(&shift)
        };
        let mut p = Dyadic::mul_buf(&qq, &b.m)?;
        let one = Buf::small(1);
        for _ in 0..=MAX_STEPS {
            match (p.cmp(&target), mag_up) {
                (Ordering::Greater, false) => {
                    qq = qq.sub(&one);
                    p = p.sub(&bb);
                }
                (Ordering::Less, true) => {
                    qq = qq.add(&one)?;
                    p = p.add(&bb)?;
                }
                // Q B <= T rounding down, Q B >= T up: Q is a bound of its side.
                _ => {
                    if near
                        && (mag_up
                            || p.add(&bb.mul_small(NEAR_ULPS)?)?.cmp(&target) == Ordering::Less)
                    {
                        return None;
                    }
                    return Dyadic::round(neg, &qq, q.exp, mag_up);
                }
            }
        }
        None
    }
    /// An approximation of `1/sqrt(a)` (`a > 0`): Newton's
    /// `y <- y + y (1 - a y^2) / 2` from the `f64` value. Not trusted.
    fn rsqrt_approx(a: &Dyadic<N>) -> Option<Dyadic<N>> {
        let (mut t, mut s) = a.top_dd();
        if s % 2 != 0 {
            t = t.mul(Dd::of(2.0));
            s -= 1;
        }
        let mut y = Dyadic::scaled_dd(Dd::of(1.0).div(t.sqrt()), -s / 2)?;
        let one = Dyadic::from_f64(1.0)?;
        let mut prec = DD_START_BITS;
        while prec < Self::BITS {
            let ay2 = Dyadic::mul(a, &Dyadic::mul(&y, &y, false)?, false)?;
            let e = Dyadic::add(&one, &ay2.negate(), false)?;
            let mut half = Dyadic::mul(&y, &e, false)?;
            if !half.is_zero() {
                half.exp -= 1;
            }
            y = Dyadic::add(&y, &half, false)?;
            prec *= 2;
        }
        Some(y)
    }
    /// An approximation of `|a| / |b|` (`a, b != 0`) to about `64N` bits, not trusted
    /// (the caller checks it exactly): the double-double quotient `q0` of the leading
    /// 105 bits, corrected once by the residual, `q0 + (|a| - q0 |b|) / |b|` (the
    /// correction in double-double).
    fn quotient_approx(a: &Dyadic<N>, b: &Dyadic<N>) -> Option<Dyadic<N>> {
        let (ta, sa) = a.top_dd();
        let (tb, sb) = b.top_dd();
        let q0 = Dyadic::scaled_dd(ta.div(tb), sa - sb)?;
        let mag_b = Dyadic { neg: false, ..*b };
        let mag_a = Dyadic { neg: false, ..*a };
        let res = Dyadic::add(&mag_a, &Dyadic::mul(&q0, &mag_b, false)?.negate(), false)?;
        Dyadic::corrected(q0, &res, tb, -sb)
    }
    /// An approximation of `sqrt(a)` (`a > 0`) to about `64N` bits, not trusted: the
    /// double-double root `s0` of the leading 105 bits, corrected once,
    /// `s0 + (a - s0^2) / (2 s0)` (the correction in double-double).
    fn root_approx(a: &Dyadic<N>) -> Option<Dyadic<N>> {
        let (mut t, mut s) = a.top_dd();
        if s % 2 != 0 {
            t = t.mul(Dd::of(2.0));
            s -= 1;
        }
        let r0 = t.sqrt();
        let s0 = Dyadic::scaled_dd(r0, s / 2)?;
        let res = Dyadic::add(a, &Dyadic::mul(&s0, &s0, false)?.negate(), false)?;
        Dyadic::corrected(s0, &res, r0.mul(Dd::of(2.0)), -(s / 2))
    }
    /// `x0 + res / (d 2^-sd)`, the correction in double-double (`x0 > 0`).
    fn corrected(x0: Dyadic<N>, res: &Dyadic<N>, d: Dd, sd: i64) -> Option<Dyadic<N>> {
        if res.is_zero() {
            return Some(x0);
        }
        let (rt, rs) = res.top_dd();
        let c = Dyadic::scaled_dd(rt.div(d), rs + sd)?;
        Dyadic::add(&x0, &if res.neg { c.negate() } else { c }, false)
    }
    /// `sqrt(a)` (`a >= 0`), rounded up when `up`, else down.
    fn sqrt(a: &Dyadic<N>, up: bool) -> Option<Dyadic<N>> {
        if a.is_zero() {
            return Some(Dyadic::ZERO);
        }
        if a.neg {
            return None;
        }
        Dyadic::sqrt_with(a, &Dyadic::rsqrt_approx(a)?, up, MARGIN)
    }
    /// [`Dyadic::sqrt`] from an approximate `1/sqrt(a)`: the candidate `a y` moved
    /// `margin` ulps outward, then checked exactly and stepped as in [`Dyadic::div_with`].
    fn sqrt_with(a: &Dyadic<N>, y: &Dyadic<N>, up: bool, margin: u64) -> Option<Dyadic<N>> {
        let s = Dyadic::mul(a, y, false)?;
        Dyadic::sqrt_checked(a, &s, up, margin, false)
    }
    /// The root `sqrt(a)` from a candidate `s`, checked and stepped as in
    /// [`Dyadic::div_checked`]; with `near` (rounding down) also the exact check
    /// `(S + NEAR_ULPS)^2 >= T`, so the root is within `NEAR_ULPS + 1` ulps.
    fn sqrt_checked(
        a: &Dyadic<N>,
        s: &Dyadic<N>,
        up: bool,
        margin: u64,
        near: bool,
    ) -> Option<Dyadic<N>> {
        let s = *s;
        if s.is_zero() {
            return None;
        }
        // Exact check of S 2^es: S^2 2^(2 es) against A 2^ea.
        let d = a.exp - 2 * s.exp;
        if !(0..=2 * Self::BITS as i64 + 64).contains(&d) {
            return None;
        }
        let target = a.buf().shl(d as u64)?;
        let shift = Buf::small(margin);
        let mut ss = if up {
            s.buf().add(&shift)?
        } else {
            s.buf().sub(&shift)
        };
        let one = Buf::small(1);
        let mut p = ss.mul(&ss)?;
        for _ in 0..=MAX_STEPS {
            match (p.cmp(&target), up) {
                (Ordering::Greater, false) => {
                    // (S - 1)^2 = S^2 - 2S + 1 (S >= 1 here: S^2 > T >= 0).
                    p = p.add(&one)?.sub(&ss.shl(1)?);
                    ss = ss.sub(&one);
                }
                (Ordering::Less, true) => {
                    p = p.add(&ss.shl(1)?)?.add(&one)?;
                    ss = ss.add(&one)?;
                }
                // S^2 <= T rounding down, S^2 >= T up.
                _ => {
                    if near {
                        // (S + k)^2 = S^2 + 2 k S + k^2.
                        let reach = p
                            .add(&ss.mul_small(2 * NEAR_ULPS)?)?
                            .add(&Buf::small(NEAR_ULPS * NEAR_ULPS))?;
                        if up || reach.cmp(&target) == Ordering::Less {
                            return None;
                        }
                    }
                    return Dyadic::round(false, &ss, s.exp, up);
                }
            }
        }
        None
    }
    fn to_f64(self) -> f64 {
        if self.is_zero() {
            return 0.0;
        }
        let (t, s) = self.top();
        let v = if (-1022..=1023).contains(&s) {
            // 2^s built from its bits (a normal f64): t 2^s rounds only in t.
            t * f64::from_bits(((s + 1023) as u64) << 52)
        } else {
            t * 2f64.powi(s.clamp(-2000, 2000) as i32)
        };
        if self.neg {
            -v
        } else {
            v
        }
    }
}

/// A proved enclosure `[lo, hi]` with `64 N` bit ends (`N` = 2 or 3), or *undecided*.
/// Implements [`Real`], so the crate's one generic formula runs in it unchanged; see the
/// module documentation for the error bound of each operation and when it gives up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedInterval<const N: usize> {
    ends: Option<(Dyadic<N>, Dyadic<N>)>,
}

/// The decimal digits an enclosure settles (see [`FixedInterval::decimal_digits`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DecimalDigits {
    /// `true` for a negative value.
    pub negative: bool,
    /// Exactly the requested number of significant digits.
    pub digits: String,
    /// The value is `0.DIGITS x 10^exp` (rounded).
    pub exp: i64,
}

impl<const N: usize> FixedInterval<N> {
    const VALID_N: () = assert!(N == 2 || N == 3, "FixedInterval has 2 or 3 limbs");

    fn of(ends: Option<(Dyadic<N>, Dyadic<N>)>) -> FixedInterval<N> {
        #[allow(clippy::let_unit_value)]
        let () = Self::VALID_N;
        FixedInterval { ends }
    }
    /// The undecided enclosure.
    pub fn undecided() -> FixedInterval<N> {
        FixedInterval::of(None)
    }
    /// The point `x` (exact); undecided for a NaN or an infinity.
    pub fn from_f64(x: f64) -> FixedInterval<N> {
        FixedInterval::of(Dyadic::from_f64(x).map(|d| (d, d)))
    }
    /// An enclosure of `(-1)^negative n / d`: each end within 1 ulp when `d < 2^64` (one
    /// exact long division), within about 7 ulps otherwise (Newton and the exact check);
    /// a point when the value is representable and `d < 2^64`; undecided for `d = 0`.
    pub fn from_ratio(negative: bool, n: u128, d: u128) -> FixedInterval<N> {
        if d == 0 {
            return FixedInterval::undecided();
        }
        if n == 0 {
            return FixedInterval::of(Some((Dyadic::ZERO, Dyadic::ZERO)));
        }
        let ends = match u64::try_from(d) {
            Ok(d) => Dyadic::ratio_u64(negative, n, d),
            Err(_) => (|| {
                let a = Dyadic::from_u128(negative, n)?;
                let b = Dyadic::from_u128(false, d)?;
                let y = Dyadic::recip_approx(&b)?;
                Some((
                    Dyadic::div_with(&a, &b, &y, false, MARGIN)?,
                    Dyadic::div_with(&a, &b, &y, true, MARGIN)?,
                ))
            })(),
        };
        FixedInterval::of(ends)
    }
    /// `false` when undecided.
    pub fn is_valid(&self) -> bool {
        self.ends.is_some()
    }
    /// The ends rounded to `f64` (toward zero, so not themselves an enclosure): for
    /// display and tests only.
    pub fn ends_f64(&self) -> Option<(f64, f64)> {
        self.ends.map(|(lo, hi)| (lo.to_f64(), hi.to_f64()))
    }
    /// The ends exactly, as `(negative, mantissa limbs little-endian, exp)` with the value
    /// `(-1)^negative mantissa 2^exp` (for comparisons against other arithmetic).
    #[allow(clippy::type_complexity)]
    pub fn ends_exact(&self) -> Option<((bool, [u64; N], i64), (bool, [u64; N], i64))> {
        self.ends
            .map(|(lo, hi)| ((lo.neg, lo.m, lo.exp), (hi.neg, hi.m, hi.exp)))
    }

    /// The `digits` significant decimal digits of every value in the enclosure, when the
    /// enclosure proves that they are the same and that no value in it is a decimal
    /// with `digits` or fewer significant digits, nor halfway between two such decimals.
    ///
    /// # Contract
    /// `Some(d)` only when both ends are non-zero, of one sign, in one decade
    /// `[10^(exp-1), 10^exp)`, and strictly inside one half of one cell
    /// `(m, m + 1/2)` or `(m + 1/2, m + 1)` of the grid `|x| 10^(digits - exp)`; then every
    /// value in the enclosure rounds to nearest to the same `digits` digits (`m` or
    /// `m + 1`, `m + 1 < 10^digits`), and none terminates within `digits` digits, so
    /// [`crate::proved`] prints them as they are. `None` otherwise (an exact or nearly
    /// exact decimal, a near tie, a point, a wide enclosure, an end beyond the buffers):
    /// the caller decides by other means.
    pub fn decimal_digits(&self, digits: usize) -> Option<DecimalDigits> {
        let (lo, hi) = self.ends?;
        // Ends of one sign (an end at 0 has no grid cell: `GridCell::of` refuses it).
        if lo.neg != hi.neg {
            return None;
        }
        let negative = lo.neg;
        // Magnitudes with a <= b.
        let (a, b) = if negative { (hi, lo) } else { (lo, hi) };
        let cell = GridCell::of(&a, digits)?;
        let (mb, frac_b, _) = scaled_floor(&b, cell.k)?;
        if mb.cmp(&cell.m) != Ordering::Equal {
            return None;
        }
        let upper_half = match (cell.frac, frac_b) {
            (Frac::BelowHalf, Frac::BelowHalf) => false,
            (Frac::AboveHalf, Frac::AboveHalf) => true,
            _ => return None,
        };
        cell.digits(negative, upper_half)
    }
}

/// The cell `(m, m + 1)` of the grid `|x| 10^k` that holds `|x|`, `k = digits - exp`,
/// with `10^(digits-1) <= m < 10^digits` (so `|x|` is in `[10^(exp-1), 10^exp)`).
struct GridCell {
    m: Buf,
    exp: i64,
    k: u64,
    digits: u64,
    /// Where `|x| 10^k - m` lies.
    frac: Frac,
    /// `|x| 10^k - m` truncated to 53 bits: at most the fraction, by less than `2^-53`.
    frac_low: f64,
}

impl GridCell {
    fn of<const N: usize>(x: &Dyadic<N>, digits: usize) -> Option<GridCell> {
        if x.is_zero() || digits == 0 {
            return None;
        }
        let d = digits as u64;
        let lower = Buf::pow10(d - 1)?;
        let upper = Buf::pow10(d)?;
        let (t, s) = x.top();
        let mut exp = (t.log10() + s as f64 * core::f64::consts::LOG10_2).floor() as i64 + 1;
        for _ in 0..3 {
            let k = d as i64 - exp;
            if k < 0 {
                return None;
            }
            let (m, frac, frac_low) = scaled_floor(x, k as u64)?;
            if m.cmp(&lower) == Ordering::Less {
                exp -= 1;
                continue;
            }
            if m.cmp(&upper) != Ordering::Less {
                exp += 1;
                continue;
            }
            return Some(GridCell {
                m,
                exp,
                k: k as u64,
                digits: d,
                frac,
                frac_low,
            });
        }
        None
    }

    /// The digits `m` (lower half) or `m + 1` (upper half), unless `m + 1` has one digit
    /// more.
    fn digits(&self, negative: bool, upper_half: bool) -> Option<DecimalDigits> {
        Some(DecimalDigits {
            negative,
            digits: self.rounded(upper_half)?.decimal_string(),
            exp: self.exp,
        })
    }

    /// The decimal [`crate::format::decimal_from_digits`] prints for
    /// [`GridCell::digits`], without the intermediate digit string.
    fn decimal(&self, negative: bool, upper_half: bool) -> Option<String> {
        let mut buf = [0u8; DIGITS_CAP];
        let digits = self.rounded(upper_half)?.decimal_into(&mut buf);
        Some(crate::format::decimal_from_digits(
            negative, digits, self.exp,
        ))
    }

    fn rounded(&self, upper_half: bool) -> Option<Buf> {
        if !upper_half {
            return Some(self.m);
        }
        let up = self.m.add(&Buf::small(1))?;
        (up.cmp(&Buf::pow10(self.digits)?) == Ordering::Less).then_some(up)
    }
}

impl<const N: usize> FixedBall<N> {
    /// [`FixedInterval::decimal_digits`] of the ball's enclosure `[mid - rad, mid + rad]`
    /// (the same contract), decided from the midpoint's grid cell and the radius in
    /// `f64`: with `F` the midpoint's fraction in its cell (`frac_low <= F < frac_low +
    /// 2^-53`) and `R >= rad 10^k` (`rad` times `10^k` rounded, times `1 + 2^-40`), every
    /// value is in the lower half when `F - R > 0` and `F + R < 1/2`, in the upper half when
    /// `F - R > 1/2` and `F + R < 1`. Each is tested with a margin of `2^-40`, far above
    /// the `f64` roundings of these sums of numbers below 2 (at most `2^-52` each).
    pub fn decimal_digits(&self, digits: usize) -> Option<DecimalDigits> {
        let (cell, negative, upper_half) = self.settled_cell(digits)?;
        cell.digits(negative, upper_half)
    }

    /// The decimal string of [`FixedBall::decimal_digits`] as
    /// [`crate::format::decimal_from_digits`] prints it (what [`crate::proved`] returns),
    /// built without the intermediate digit string.
    pub fn decimal(&self, digits: usize) -> Option<String> {
        let (cell, negative, upper_half) = self.settled_cell(digits)?;
        cell.decimal(negative, upper_half)
    }

    /// The grid cell, sign and half that settle the digits (see
    /// [`FixedBall::decimal_digits`]).
    fn settled_cell(&self, digits: usize) -> Option<(GridCell, bool, bool)> {
        const MARGIN: f64 = 1.0 / 1_099_511_627_776.0; // 2^-40
        let (mid, rad) = (self.mid().value?, self.rad());
        if !(rad >= 0.0 && rad.is_finite()) {
            return None;
        }
        let cell = GridCell::of(&mid, digits)?;
        let scale = 10f64.powi(i32::try_from(cell.k).ok()?) * (1.0 + MARGIN);
        let r = rad * scale * (1.0 + MARGIN);
        let f = cell.frac_low;
        let upper_half = if f > r + MARGIN && f + r < 0.5 - MARGIN {
            false
        } else if f - 0.5 > r + MARGIN && f + r < 1.0 - MARGIN {
            true
        } else {
            return None;
        };
        Some((cell, mid.neg, upper_half))
    }
}

/// Where the fractional part of a scaled end lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Frac {
    Zero,
    BelowHalf,
    Half,
    AboveHalf,
}

/// `floor(|x| 10^k)`, its fractional part's place, and the fractional part truncated
/// to 53 bits; `None` beyond the buffers.
fn scaled_floor<const N: usize>(x: &Dyadic<N>, k: u64) -> Option<(Buf, Frac, f64)> {
    let scaled = x.buf().mul(&Buf::pow10(k)?)?;
    if x.exp >= 0 {
        return Some((scaled.shl(x.exp as u64)?, Frac::Zero, 0.0));
    }
    let s = x.exp.unsigned_abs();
    let (m, _) = scaled.shr_sticky(s);
    let half = scaled.bit(s - 1);
    let rest = scaled.any_below(s - 1);
    let frac = match (half, rest) {
        (false, false) => Frac::Zero,
        (false, true) => Frac::BelowHalf,
        (true, false) => Frac::Half,
        (true, true) => Frac::AboveHalf,
    };
    // The 53 bits below the point, bits s-1 .. s-53, as bits 52 .. 0.
    let top = if s >= 53 {
        scaled.shr_sticky(s - 53).0
    } else {
        scaled.shl(53 - s)?
    };
    let low = (top.l[0] & ((1u64 << 53) - 1)) as f64 / 9_007_199_254_740_992.0; // 2^53
    Some((m, frac, low))
}

/// The midpoint of a [`FixedBall`]: a `64 N`-bit dyadic (`None` once an exponent left
/// the range or a quotient or root failed its check). Each operation rounds toward
/// `-inf` (`+`, `-`, `*`: within 1 ulp), or is a quotient or root rounded down whose
/// distance to the exact value is checked exactly (`NEAR_ULPS`): within
/// `NEAR_ULPS + 1 = 17` ulps. An ulp of a normalised mantissa is at most
/// `2^-(64N-1)` of the value, so every operation's relative error is below
/// `17 2^-(64N-1) < 2^-(64N-6)` = [`Mid::ETA`] (`2^-186` at `N = 3`).
#[derive(Clone, Copy, Debug)]
pub struct FixedMid<const N: usize> {
    value: Option<Dyadic<N>>,
    /// The value to nearest `f64` (NaN when undecided), kept: the radius rules read it
    /// several times per operation.
    lead: f64,
}

/// A midpoint-radius enclosure with a `64 N`-bit midpoint ([`FixedMid`]) and an `f64`
/// radius, propagated by [`Ball`]'s rules: one midpoint operation per operation where
/// [`FixedInterval`] takes one per end (the proved tables' first evaluation, issue 17
/// item 5).
pub type FixedBall<const N: usize> = Ball<FixedMid<N>>;

impl<const N: usize> FixedMid<N> {
    #[inline]
    fn new(value: Option<Dyadic<N>>) -> FixedMid<N> {
        FixedMid {
            value,
            lead: value.map_or(f64::NAN, Dyadic::to_f64),
        }
    }
    #[inline]
    fn lift2(
        self,
        o: FixedMid<N>,
        f: impl FnOnce(&Dyadic<N>, &Dyadic<N>) -> Option<Dyadic<N>>,
    ) -> FixedMid<N> {
        FixedMid::new(match (self.value, o.value) {
            (Some(a), Some(b)) => f(&a, &b),
            _ => None,
        })
    }
}

impl<const N: usize> Mid for FixedMid<N> {
    const ETA: f64 = f64::from_bits((1023 - (64 * N as u64 - 6)) << 52);
    #[inline]
    fn of(x: f64) -> FixedMid<N> {
        FixedMid {
            value: Dyadic::from_f64(x),
            lead: if x.is_finite() { x } else { f64::NAN },
        }
    }
    #[inline]
    fn add(self, o: FixedMid<N>) -> FixedMid<N> {
        self.lift2(o, |a, b| Dyadic::add(a, b, false))
    }
    #[inline]
    fn mul(self, o: FixedMid<N>) -> FixedMid<N> {
        self.lift2(o, |a, b| Dyadic::mul(a, b, false))
    }
    fn div(self, o: FixedMid<N>) -> FixedMid<N> {
        self.lift2(o, |a, b| {
            if b.is_zero() {
                return None;
            }
            if a.is_zero() {
                return Some(Dyadic::ZERO);
            }
            let q = Dyadic::quotient_approx(a, b)?;
            // The magnitude rounded down: toward -inf for a positive quotient.
            Dyadic::div_checked(a, b, &q, a.neg != b.neg, MARGIN, true)
        })
    }
    fn sqrt(self) -> FixedMid<N> {
        FixedMid::new(self.value.and_then(|a| {
            if a.is_zero() {
                return Some(a);
            }
            if a.neg {
                return None;
            }
            Dyadic::sqrt_checked(&a, &Dyadic::root_approx(&a)?, false, MARGIN, true)
        }))
    }
    #[inline]
    fn neg(self) -> FixedMid<N> {
        FixedMid {
            value: self.value.map(Dyadic::negate),
            lead: -self.lead,
        }
    }
    /// The leading 64 bits rounded to nearest: within `1 +- 2^-53` (in range).
    #[inline]
    fn lead(self) -> f64 {
        self.lead
    }
    /// Zero or a magnitude in `[2^-800, 2^800]`: the radius terms `ETA |Z|` stay normal
    /// `f64` values and the leading `f64` is exact to 53 bits.
    #[inline]
    fn in_range(self) -> bool {
        self.value
            .is_some_and(|d| d.is_zero() || (d.exp + Dyadic::<N>::BITS as i64 - 1).abs() <= 800)
    }
    #[inline]
    fn cmp_mid(self, o: FixedMid<N>) -> Option<Ordering> {
        Some(self.value?.cmp_val(&o.value?))
    }
}

impl<const N: usize> FixedBall<N> {
    /// The ball of `(-1)^negative n / d`: for `d < 2^64`, the quotient truncated to
    /// `64N` bits with radius 0 when exact, else 1 ulp (`2^e` of the truncated
    /// mantissa `M 2^e`, an exact power of two); otherwise the lower end of
    /// [`FixedInterval::from_ratio`] with the enclosure's width rounded up.
    pub fn from_ratio(negative: bool, n: u128, d: u128) -> FixedBall<N> {
        let small = u64::try_from(d).ok().filter(|_| n != 0 && d != 0);
        let Some(d) = small else {
            return FixedBall::from_interval(FixedInterval::<N>::from_ratio(negative, n, d));
        };
        let ball = (|| {
            let (q, e, inexact) = Dyadic::<N>::ratio_floor(n, d)?;
            let mid = Dyadic::round_sticky(negative, &q, e, false, false)?;
            let rad = if !inexact && Dyadic::<N>::round_sticky(negative, &q, e, true, false)? == mid
            {
                // Nothing dropped below the 64N bits: exact.
                0.0
            } else {
                if !(-1022..=1023).contains(&mid.exp) {
                    return None;
                }
                f64::from_bits(((mid.exp + 1023) as u64) << 52)
            };
            Some(Ball::with_radius(FixedMid::new(Some(mid)), rad))
        })();
        ball.unwrap_or_else(FixedBall::undecided)
    }

    /// The ball `[lo, hi]` as midpoint `lo` and its width rounded up.
    fn from_interval(iv: FixedInterval<N>) -> FixedBall<N> {
        let ball = iv.ends.and_then(|(lo, hi)| {
            let rad = if lo == hi {
                0.0
            } else {
                // The width to nearest, then the next f64 up: above it.
                Dyadic::add(&hi, &lo.negate(), true)?.to_f64().next_up()
            };
            Some(Ball::with_radius(FixedMid::new(Some(lo)), rad))
        });
        ball.unwrap_or_else(FixedBall::undecided)
    }

    /// The undecided ball (infinite radius).
    pub fn undecided() -> FixedBall<N> {
        Ball::with_radius(FixedMid::new(None), f64::INFINITY)
    }

    /// The enclosure `[mid - rad, mid + rad]`, rounded outward; undecided for an
    /// undecided ball.
    pub fn to_interval(&self) -> FixedInterval<N> {
        let (mid, rad) = (self.mid().value, self.rad());
        let ends = (|| {
            let mid = mid?;
            if rad == 0.0 {
                return Some((mid, mid));
            }
            let r = Dyadic::from_f64(rad)?;
            Some((
                Dyadic::add(&mid, &r.negate(), false)?,
                Dyadic::add(&mid, &r, true)?,
            ))
        })();
        FixedInterval::of(ends.filter(|_| rad.is_finite() && rad >= 0.0))
    }
}

fn min_max<const N: usize>(v: [Dyadic<N>; 4], want_min: bool) -> Dyadic<N> {
    let mut r = v[0];
    for x in &v[1..] {
        let o = x.cmp_val(&r);
        if (want_min && o == Ordering::Less) || (!want_min && o == Ordering::Greater) {
            r = *x;
        }
    }
    r
}

/// `min` (`want = Less`) or `max` (`want = Greater`) end by end: both are monotone in
/// each argument, so the ends of the result are those of the picked ends.
fn pick_ends<const N: usize>(
    a: FixedInterval<N>,
    b: FixedInterval<N>,
    want: Ordering,
) -> FixedInterval<N> {
    let pick = |x: Dyadic<N>, y: Dyadic<N>| if x.cmp_val(&y) == want { x } else { y };
    FixedInterval::of(
        a.ends
            .zip(b.ends)
            .map(|((al, ah), (bl, bh))| (pick(al, bl), pick(ah, bh))),
    )
}

fn iv_add<const N: usize>(a: FixedInterval<N>, b: &FixedInterval<N>) -> FixedInterval<N> {
    let ends = (|| {
        let ((al, ah), (bl, bh)) = (a.ends?, b.ends?);
        Some((Dyadic::add(&al, &bl, false)?, Dyadic::add(&ah, &bh, true)?))
    })();
    FixedInterval::of(ends)
}

fn iv_sub<const N: usize>(a: FixedInterval<N>, b: &FixedInterval<N>) -> FixedInterval<N> {
    iv_add(a, &-*b)
}

fn iv_mul<const N: usize>(a: FixedInterval<N>, b: &FixedInterval<N>) -> FixedInterval<N> {
    let ends = (|| {
        let ((al, ah), (bl, bh)) = (a.ends?, b.ends?);
        if !al.neg && !bl.neg {
            // Both non-negative: the ends are lo*lo and hi*hi.
            return Some((Dyadic::mul(&al, &bl, false)?, Dyadic::mul(&ah, &bh, true)?));
        }
        let pairs = [(al, bl), (al, bh), (ah, bl), (ah, bh)];
        let mut lows = [Dyadic::ZERO; 4];
        let mut highs = [Dyadic::ZERO; 4];
        for (i, (x, y)) in pairs.iter().enumerate() {
            lows[i] = Dyadic::mul(x, y, false)?;
            highs[i] = Dyadic::mul(x, y, true)?;
        }
        Some((min_max(lows, true), min_max(highs, false)))
    })();
    FixedInterval::of(ends)
}

fn iv_div<const N: usize>(a: FixedInterval<N>, b: &FixedInterval<N>) -> FixedInterval<N> {
    let ends = (|| {
        let ((al, ah), (bl, bh)) = (a.ends?, b.ends?);
        if bl.is_zero() || bh.is_zero() || bl.neg != bh.neg {
            // The divisor contains 0: not decided here.
            return None;
        }
        if !al.neg && !bl.neg {
            // a >= 0, b > 0: the ends are lo/hi and hi/lo; one approximate reciprocal
            // serves both when the divisor is narrow (the exact check decides).
            let y = Dyadic::recip_approx(&bh)?;
            let low = Dyadic::div_with(&al, &bh, &y, false, MARGIN)?;
            // ah y ~ ah / bh falls short of ah / bl by the factor bh / bl = 1 + k 2^-(64N-1)
            // at most, k the ulps between bl and bh: at most 2k ulps of the quotient.
            let spread = (bh.exp == bl.exp)
                .then(|| bh.buf().sub(&bl.buf()))
                .filter(|k| k.n <= 1 && k.l[0] < 1 << 20);
            let high = match spread {
                Some(k) => Dyadic::div_with(&ah, &bl, &y, true, MARGIN + 2 * k.l[0]),
                None => None,
            };
            let high = match high {
                Some(high) => high,
                None => Dyadic::div(&ah, &bl, true)?,
            };
            return Some((low, high));
        }
        let pairs = [(al, bl), (al, bh), (ah, bl), (ah, bh)];
        let mut lows = [Dyadic::ZERO; 4];
        let mut highs = [Dyadic::ZERO; 4];
        for (i, (x, y)) in pairs.iter().enumerate() {
            lows[i] = Dyadic::div(x, y, false)?;
            highs[i] = Dyadic::div(x, y, true)?;
        }
        Some((min_max(lows, true), min_max(highs, false)))
    })();
    FixedInterval::of(ends)
}

macro_rules! fixed_op {
    ($tr:ident, $m:ident, $f:ident) => {
        impl<const N: usize> $tr for FixedInterval<N> {
            type Output = FixedInterval<N>;
            fn $m(self, rhs: FixedInterval<N>) -> FixedInterval<N> {
                $f(self, &rhs)
            }
        }
        impl<'a, const N: usize> $tr<&'a FixedInterval<N>> for FixedInterval<N> {
            type Output = FixedInterval<N>;
            fn $m(self, rhs: &'a FixedInterval<N>) -> FixedInterval<N> {
                $f(self, rhs)
            }
        }
    };
}
fixed_op!(Add, add, iv_add);
fixed_op!(Sub, sub, iv_sub);
fixed_op!(Mul, mul, iv_mul);
fixed_op!(Div, div, iv_div);

impl<const N: usize> Neg for FixedInterval<N> {
    type Output = FixedInterval<N>;
    fn neg(self) -> FixedInterval<N> {
        FixedInterval::of(self.ends.map(|(lo, hi)| (hi.negate(), lo.negate())))
    }
}

impl<const N: usize> Real for FixedInterval<N> {
    fn int(&self, n: i32) -> Self {
        FixedInterval::from_f64(f64::from(n))
    }
    fn f64_like(&self, x: f64) -> Self {
        FixedInterval::from_f64(x)
    }
    fn sqrt(self) -> Self {
        let ends = (|| {
            let (lo, hi) = self.ends?;
            if hi.neg && !hi.is_zero() {
                return None;
            }
            if hi.is_zero() {
                return Some((Dyadic::ZERO, Dyadic::ZERO));
            }
            // One approximate root serves both ends when they are close (the exact
            // check decides; the lower end's own when it does not settle).
            let y = Dyadic::rsqrt_approx(&hi)?;
            let high = Dyadic::sqrt_with(&hi, &y, true, MARGIN)?;
            let low = if lo.neg || lo.is_zero() {
                Dyadic::ZERO
            } else {
                // lo y <= sqrt(lo) sqrt(lo / hi) <= sqrt(lo): already on the low side.
                match Dyadic::sqrt_with(&lo, &y, false, MARGIN) {
                    Some(low) => low,
                    None => Dyadic::sqrt(&lo, false)?,
                }
            };
            Some((low, high))
        })();
        FixedInterval::of(ends)
    }
    fn min(self, other: Self) -> Self {
        pick_ends(self, other, Ordering::Less)
    }
    fn max(self, other: Self) -> Self {
        pick_ends(self, other, Ordering::Greater)
    }
    fn sign(&self) -> Option<Ordering> {
        let (lo, hi) = self.ends?;
        if !lo.is_zero() && !lo.neg {
            Some(Ordering::Greater)
        } else if !hi.is_zero() && hi.neg {
            Some(Ordering::Less)
        } else if lo.is_zero() && hi.is_zero() {
            Some(Ordering::Equal)
        } else {
            None
        }
    }
    fn square(self) -> Self {
        // One product per end instead of four: [lo^2, hi^2], [hi^2, lo^2], or
        // [0, max(lo^2, hi^2)] when the interval contains 0.
        let ends = (|| {
            let (lo, hi) = self.ends?;
            if !lo.neg {
                Some((Dyadic::mul(&lo, &lo, false)?, Dyadic::mul(&hi, &hi, true)?))
            } else if hi.neg {
                Some((Dyadic::mul(&hi, &hi, false)?, Dyadic::mul(&lo, &lo, true)?))
            } else {
                let (a, b) = (Dyadic::mul(&lo, &lo, true)?, Dyadic::mul(&hi, &hi, true)?);
                Some((
                    Dyadic::ZERO,
                    if a.cmp_val(&b) == Ordering::Greater {
                        a
                    } else {
                        b
                    },
                ))
            }
        })();
        FixedInterval::of(ends)
    }
    fn to_f64_approx(&self) -> f64 {
        match self.ends_f64() {
            Some((lo, hi)) => lo / 2.0 + hi / 2.0,
            None => f64::NAN,
        }
    }
}

#[cfg(all(test, feature = "mpfr"))]
// `x + &y` as the formulas write it (the by-reference operators are what they use).
#[allow(clippy::op_ref)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;
    use rug::{Integer, Rational};

    type F3 = FixedInterval<3>;

    fn exact<const M: usize>(d: &Dyadic<M>) -> Rational {
        let mut m = Integer::new();
        for &limb in d.m.iter().rev() {
            m <<= 64;
            m += limb;
        }
        let mut q = Rational::from(m);
        if d.exp >= 0 {
            q <<= d.exp as u32;
        } else {
            q >>= (-d.exp) as u32;
        }
        if d.neg {
            -q
        } else {
            q
        }
    }

    fn ends(x: &F3) -> (Rational, Rational) {
        let (lo, hi) = x.ends.expect("decided");
        (exact(&lo), exact(&hi))
    }

    /// `true` when `[lo, hi]` contains `v` and is at most `ulps` ulps (of 192 bits) wide
    /// relative to `|v|` (or absolutely, for `v = 0`).
    fn encloses(x: &F3, v: &Rational, ulps: u32) -> bool {
        let (lo, hi) = ends(x);
        let width = Rational::from(&hi - &lo);
        let scale = if *v == 0 {
            Rational::from(1)
        } else {
            Rational::from(v.abs_ref())
        };
        let bound = scale * Rational::from((ulps, Integer::from(1) << 191u32));
        lo <= *v && *v <= hi && width <= bound
    }

    fn random_dyadic(rng: &mut Pcg64) -> Dyadic<3> {
        let mut m = [
            rng.random::<u64>(),
            rng.random::<u64>(),
            rng.random::<u64>(),
        ];
        // Sparse mantissas too (short values, exact sums and products).
        if rng.random_bool(0.3) {
            m[0] = 0;
            m[1] &= 0xffff_0000_0000_0000;
        }
        m[2] |= 1 << 63;
        Dyadic {
            neg: rng.random_bool(0.3),
            exp: rng.random_range(-260i64..40) - 192,
            m,
        }
    }

    /// Two random operands, their exponents close together most of the time
    /// (cancellation, carries).
    fn random_pair(rng: &mut Pcg64) -> (Dyadic<3>, Dyadic<3>) {
        let (a, b) = (random_dyadic(rng), random_dyadic(rng));
        let b = if rng.random_bool(0.7) {
            Dyadic {
                exp: a.exp + rng.random_range(-70i64..70),
                ..b
            }
        } else {
            b
        };
        (a, b)
    }

    fn point(d: Dyadic<3>) -> F3 {
        F3::of(Some((d, d)))
    }

    #[test]
    fn each_operation_encloses_the_exact_result_closely() {
        let mut rng = Pcg64::seed_from_u64(17);
        let mut checked = [0u32; 5];
        for _ in 0..20_000 {
            let (a, b) = random_pair(&mut rng);
            let (x, y) = (point(a), point(b));
            let (qa, qb) = (exact(&a), exact(&b));
            let sum = x + &y;
            assert!(
                encloses(&sum, &Rational::from(&qa + &qb), 2),
                "{a:?} + {b:?}"
            );
            let diff = x - &y;
            assert!(
                encloses(&diff, &Rational::from(&qa - &qb), 2),
                "{a:?} - {b:?}"
            );
            let prod = x * &y;
            assert!(
                encloses(&prod, &Rational::from(&qa * &qb), 2),
                "{a:?} * {b:?}"
            );
            let quot = x / &y;
            assert!(
                encloses(&quot, &Rational::from(&qa / &qb), 16),
                "{a:?} / {b:?}"
            );
            checked[..4].iter_mut().for_each(|c| *c += 1);
            let pos = Dyadic { neg: false, ..a };
            let root = point(pos).sqrt();
            let (lo, hi) = ends(&root);
            // sqrt(qa) in [lo, hi] <=> lo^2 <= qa <= hi^2 (lo, hi >= 0).
            let qa = exact(&pos);
            assert!(Rational::from(lo.square_ref()) <= qa, "sqrt {pos:?}");
            assert!(Rational::from(hi.square_ref()) >= qa, "sqrt {pos:?}");
            let width = Rational::from(&hi - &lo);
            assert!(
                width * (Integer::from(1) << 187u32) <= hi,
                "sqrt {pos:?} too wide"
            );
            checked[4] += 1;
        }
        assert_eq!(checked, [20_000; 5]);
    }

    #[test]
    fn products_by_a_power_of_two_are_exact_on_both_sides() {
        let mut rng = Pcg64::seed_from_u64(29);
        for _ in 0..2_000 {
            // A proper interval (a sum of two points), times +-2^k as an f64 point.
            let (a, b) = (random_dyadic(&mut rng), random_dyadic(&mut rng));
            let x = point(a)
                + &point(Dyadic {
                    exp: a.exp + rng.random_range(-200i64..0),
                    ..b
                });
            let k = rng.random_range(-60i32..60);
            let neg = rng.random_bool(0.5);
            let factor = if neg { -2f64.powi(k) } else { 2f64.powi(k) };
            let (lo, hi) = ends(&x);
            let scale = Rational::from_f64(factor).expect("finite");
            let (want_lo, want_hi) = if neg {
                (Rational::from(&hi * &scale), Rational::from(&lo * &scale))
            } else {
                (Rational::from(&lo * &scale), Rational::from(&hi * &scale))
            };
            for got in [x * &F3::from_f64(factor), F3::from_f64(factor) * &x] {
                assert_eq!(
                    ends(&got),
                    (want_lo.clone(), want_hi.clone()),
                    "{x:?} * {factor}"
                );
            }
        }
        // Not a power of two (3): the general product, still enclosing.
        let x = point(random_dyadic(&mut Pcg64::seed_from_u64(30)));
        let (lo, _) = ends(&x);
        assert!(encloses(
            &(x * &F3::from_f64(3.0)),
            &Rational::from(&lo * 3u32),
            2
        ));
    }

    /// `|v - mid| <= rad <= tight |v|` (`tight` in units of 2^-183; 0: an exact ball).
    fn ball_encloses(b: &FixedBall<3>, v: &Rational, tight: u32) -> bool {
        let Some(mid) = b.mid().value else {
            return false;
        };
        let Some(rad) = Rational::from_f64(b.rad()) else {
            return false;
        };
        let off = (v - exact(&mid)).abs();
        let bound =
            Rational::from(v.abs_ref()) * Rational::from((tight, Integer::from(1) << 183u32));
        off <= rad && rad <= bound
    }

    fn ball(d: Dyadic<3>) -> FixedBall<3> {
        Ball::with_radius(FixedMid::new(Some(d)), 0.0)
    }

    #[test]
    fn every_ball_operation_encloses_the_exact_result_within_its_bound() {
        // Exact inputs, one operation: the radius covers the true error and is at most
        // a few ETA = 2^-186 of the value (the slack and the rounding of the radius).
        let mut rng = Pcg64::seed_from_u64(31);
        let mut checked = [0u32; 5];
        for _ in 0..20_000 {
            let (a, b) = random_pair(&mut rng);
            let (x, y) = (ball(a), ball(b));
            let (qa, qb) = (exact(&a), exact(&b));
            let sum = Rational::from(&qa + &qb);
            // A cancellation to exactly 0 is the exact zero.
            let tight = if sum == 0 { 0 } else { 1 };
            assert!(ball_encloses(&(x + &y), &sum, tight), "{a:?} + {b:?}");
            let diff = Rational::from(&qa - &qb);
            assert!(
                ball_encloses(&(x - &y), &diff, u32::from(diff != 0)),
                "{a:?} - {b:?}"
            );
            assert!(
                ball_encloses(&(x * &y), &Rational::from(&qa * &qb), 1),
                "{a:?} * {b:?}"
            );
            assert!(
                ball_encloses(&(x / &y), &Rational::from(&qa / &qb), 1),
                "{a:?} / {b:?}"
            );
            checked[..4].iter_mut().for_each(|c| *c += 1);
            // The root: the ball of sqrt(qa) holds it (checked by squaring its ends).
            let pos = Dyadic { neg: false, ..a };
            let root = ball(pos).sqrt();
            let (mid, rad) = (exact(&root.mid().value.expect("decided")), root.rad());
            let rad = Rational::from_f64(rad).expect("finite");
            let (lo, hi) = (Rational::from(&mid - &rad), Rational::from(&mid + &rad));
            let qa = exact(&pos);
            assert!(Rational::from(lo.square_ref()) <= qa && qa <= Rational::from(hi.square_ref()));
            assert!(
                rad * (Integer::from(1) << 183u32) <= mid,
                "sqrt {pos:?} too wide"
            );
            checked[4] += 1;
        }
        assert_eq!(checked, [20_000; 5]);
    }

    #[test]
    fn a_ball_of_a_ratio_is_exact_or_one_ulp_wide() {
        // 3/4 and 5/1024 are dyadic (radius 0); 1/3, 9/10 and a u128 denominator are not.
        for (n, d) in [(3u128, 4u128), (5, 1024)] {
            let b = FixedBall::<3>::from_ratio(false, n, d);
            assert_eq!(b.rad(), 0.0);
            assert!(ball_encloses(&b, &Rational::from((n, d)), 0));
        }
        // Denominators below 2^32 (32-bit halves), below 2^64 and beyond (the interval's
        // division): below 2^64 the radius is exactly one ulp of the midpoint.
        let (mid64, big) = ((1u128 << 40) + 1, (1u128 << 100) + 7);
        for (neg, n, d) in [
            (false, 1u128, 3u128),
            (true, 9, 10),
            (false, 7, mid64),
            (false, 5, big),
        ] {
            let b = FixedBall::<3>::from_ratio(neg, n, d);
            let v = Rational::from((n, d)) * if neg { -1 } else { 1 };
            assert!(b.rad() > 0.0, "{n}/{d}");
            assert!(ball_encloses(&b, &v, 32), "{n}/{d}");
            if d < 1 << 64 {
                let ulp = 2f64.powi(b.mid().value.expect("decided").exp as i32);
                assert_eq!(b.rad(), ulp, "{n}/{d}");
            }
        }
        assert!(!FixedBall::<3>::from_ratio(false, 1, 0).rad().is_finite());
    }

    #[test]
    fn ball_digits_are_those_of_the_enclosure_and_refuse_near_boundaries() {
        // 1/3 to 40 digits: every value of the ball rounds to 3333...3.
        let third = FixedBall::<3>::from_ratio(false, 1, 3);
        let d = third.decimal_digits(40).expect("settled");
        assert_eq!((d.negative, d.exp), (false, 0));
        assert_eq!(d.digits, "3".repeat(40));
        assert_eq!(third.to_interval().decimal_digits(40), Some(d));
        // 2/3 rounds up in the last digit; -2/3 likewise, negative.
        let d = FixedBall::<3>::from_ratio(true, 2, 3)
            .decimal_digits(12)
            .expect("settled");
        assert_eq!(
            (d.negative, d.digits.as_str(), d.exp),
            (true, "666666666667", 0)
        );
        // An exact decimal (1/8 = 0.125) terminates within 3 digits: not settled here.
        assert_eq!(
            FixedBall::<3>::from_ratio(false, 1, 8).decimal_digits(3),
            None
        );
        // A ball straddling a digit boundary: 0.15 +- 2^-60 at 1 digit (a tie) and a
        // wide ball 1/3 +- 1e-5 at 10 digits.
        let tie = Ball::with_radius(FixedBall::<3>::from_ratio(false, 15, 100).mid(), 1e-18);
        assert_eq!(tie.decimal_digits(1), None);
        let wide = Ball::with_radius(third.mid(), 1e-5);
        assert_eq!(wide.decimal_digits(10), None);
        assert_eq!(
            wide.decimal_digits(4).map(|d| d.digits),
            Some("3333".into())
        );
        // Undecided: no digits.
        assert_eq!(FixedBall::<3>::undecided().decimal_digits(5), None);
        // `decimal` prints what `decimal_digits` settles, as `format` does.
        for (neg, n, d, digits) in [
            (false, 1u128, 3u128, 40),
            (true, 2, 3, 12),
            (false, 22, 7, 17),
        ] {
            let ball = FixedBall::<3>::from_ratio(neg, n, d);
            let want = ball
                .decimal_digits(digits)
                .map(|d| crate::format::decimal_from_digits(d.negative, &d.digits, d.exp));
            assert!(want.is_some());
            assert_eq!(ball.decimal(digits), want);
        }
        assert_eq!(FixedBall::<3>::from_ratio(false, 1, 8).decimal(3), None);
        // A value near 10^42 at 48 digits: its grid has fewer than 53 fraction bits below
        // the point (the short branch of the fraction): 10^42 + 1/3 is 1000...000.33333.
        let e21 = FixedBall::<3>::exact(1e21); // 2^21 5^21, exact in f64
        let big = e21 * &e21 + &FixedBall::<3>::from_ratio(false, 1, 3);
        let d = big.decimal_digits(48).expect("settled");
        assert_eq!(d.exp, 43);
        assert_eq!(d.digits, format!("1{}33333", "0".repeat(42)));
        assert_eq!(big.to_interval().decimal_digits(48), Some(d));
        // 2^166 + 1/3 at 55 digits: 25 fraction bits (2^166 from Python's exact integers).
        let huge = FixedBall::<3>::exact(2f64.powi(166)) + &FixedBall::<3>::from_ratio(false, 1, 3);
        let d = huge.decimal_digits(55).expect("settled");
        assert_eq!(d.exp, 50);
        assert_eq!(
            d.digits,
            "93536104789177786765035829293842113257979682750464".to_owned() + "33333"
        );
    }

    #[test]
    fn two_limb_quotients_and_roots_enclose_the_exact_values() {
        // The 128-bit variant has its own limb positions in the Newton starts
        // (`top_dd`, `scaled_dd`): quotients and roots enclose the exact value within
        // 16 of its ulps (2^-127 relative), and are decided.
        let mut rng = Pcg64::seed_from_u64(41);
        let two = |d: Dyadic<3>| Dyadic::<2> {
            neg: d.neg,
            exp: d.exp + 64,
            m: [d.m[1], d.m[2]],
        };
        let point2 = |d: Dyadic<2>| FixedInterval::<2> { ends: Some((d, d)) };
        let within = |x: &FixedInterval<2>, v: &Rational| {
            let (lo, hi) = x.ends.expect("decided");
            let (lo, hi) = (exact(&lo), exact(&hi));
            let width = Rational::from(&hi - &lo);
            let bound =
                Rational::from(v.abs_ref()) * Rational::from((16, Integer::from(1) << 127u32));
            lo <= *v && *v <= hi && width <= bound
        };
        for _ in 0..5_000 {
            let (a, b) = (two(random_dyadic(&mut rng)), two(random_dyadic(&mut rng)));
            let q = Rational::from(&exact(&a) / &exact(&b));
            assert!(within(&(point2(a) / &point2(b)), &q), "{a:?} / {b:?}");
            let pos = Dyadic { neg: false, ..a };
            let root = point2(pos).sqrt();
            let (lo, hi) = root.ends.expect("decided");
            let (lo, hi, qa) = (exact(&lo), exact(&hi), exact(&pos));
            assert!(Rational::from(lo.square_ref()) <= qa && qa <= Rational::from(hi.square_ref()));
            assert!(
                Rational::from(&hi - &lo) * (Integer::from(1) << 123u32) <= hi,
                "sqrt {pos:?}"
            );
        }
    }

    #[test]
    fn a_midpoint_quotient_or_root_far_from_its_candidate_is_refused() {
        // The ball's midpoint trusts a quotient or root only within NEAR_ULPS + 1 ulps:
        // a candidate 2^-50 (relative) below the value (2^-40 for the root) passes the
        // one-sided check (it is a lower bound) but not the near one, and is refused; a
        // good one is accepted.
        let (a, b) = (
            point(random_dyadic(&mut Pcg64::seed_from_u64(43))),
            F3::from_f64(3.0),
        );
        let (a, b) = (a.ends.expect("point").0, b.ends.expect("point").0);
        let good = Dyadic::quotient_approx(&a, &b).expect("approx");
        let low = Dyadic::mul(
            &good,
            &Dyadic::from_f64(1.0 - 2f64.powi(-50)).expect("f64"),
            false,
        )
        .expect("product");
        assert!(Dyadic::div_checked(&a, &b, &good, a.neg, MARGIN, true).is_some());
        assert!(Dyadic::div_checked(&a, &b, &low, a.neg, MARGIN, false).is_some());
        assert_eq!(Dyadic::div_checked(&a, &b, &low, a.neg, MARGIN, true), None);
        // A midpoint rounded up is not what the near check is for: refused.
        assert_eq!(
            Dyadic::div_checked(&a, &b, &good, !a.neg, MARGIN, true),
            None
        );
        let pos = Dyadic { neg: false, ..a };
        let root = Dyadic::root_approx(&pos).expect("approx");
        let shrink = Dyadic::from_f64(1.0 - 2f64.powi(-40)).expect("f64");
        let low_root = Dyadic::mul(&root, &shrink, false).expect("product");
        assert!(Dyadic::sqrt_checked(&pos, &root, false, MARGIN, true).is_some());
        assert!(Dyadic::sqrt_checked(&pos, &low_root, false, MARGIN, false).is_some());
        assert_eq!(
            Dyadic::sqrt_checked(&pos, &low_root, false, MARGIN, true),
            None
        );
        assert_eq!(Dyadic::sqrt_checked(&pos, &root, true, MARGIN, true), None);
    }

    #[test]
    fn leading_f64s_underflow_to_zero_and_overflow_to_infinity() {
        // 10^-300 squared (10^-600) and 10^300 squared (10^600) are far outside f64:
        // their leading f64 is 0 and infinity, of the right sign; 2^-1074 is exact.
        let tiny = F3::from_f64(1e-300) * &F3::from_f64(-1e-300);
        let (lo, hi) = tiny.ends_f64().expect("decided");
        assert!(lo == 0.0 && hi == 0.0 && lo.is_sign_negative(), "{lo} {hi}");
        let huge = F3::from_f64(1e300) * &F3::from_f64(1e300);
        assert_eq!(huge.ends_f64(), Some((f64::INFINITY, f64::INFINITY)));
        let least = F3::from_f64(f64::from_bits(1));
        assert_eq!(
            least.ends_f64(),
            Some((f64::from_bits(1), f64::from_bits(1)))
        );
    }

    #[test]
    fn decimal_strings_of_any_buffer_match_gmp() {
        // Every size up to the full buffer (2^512 - 1: 155 digits, 18 passes of nine),
        // and the powers of ten (one digit then zeros).
        let mut rng = Pcg64::seed_from_u64(37);
        for n in 0..=CAP {
            let mut limbs = [u64::MAX; CAP];
            if n < CAP {
                limbs.iter_mut().for_each(|l| *l = rng.random());
            }
            let b = Buf::from_limbs(&limbs[..n.max(1)]);
            let want = Integer::from_digits(&b.l[..b.n.max(1)], rug::integer::Order::Lsf);
            assert_eq!(b.decimal_string(), want.to_string(), "{n} limbs");
        }
        for k in [0u64, 1, 9, 18, 19, 40, 120] {
            let want = Integer::from(Integer::u_pow_u(10, k as u32)).to_string();
            assert_eq!(Buf::pow10(k).expect("fits").decimal_string(), want);
        }
        assert_eq!(Buf::zero().decimal_string(), "0");
    }

    /// A random buffer of `0..=CAP` limbs (seeded): random limbs, with whole zero limbs,
    /// single bits and all-ones limbs mixed in, so that carries, borrows and shifts
    /// cross limb edges.
    fn random_buf(rng: &mut Pcg64) -> Buf {
        let n = (rng.random::<u64>() % (CAP as u64 + 1)) as usize;
        let mut limbs = [0u64; CAP];
        for l in limbs[..n].iter_mut() {
            *l = match rng.random::<u64>() % 5 {
                0 => 0,
                1 => u64::MAX,
                2 => 1 << (rng.random::<u64>() % 64),
                _ => rng.random(),
            };
        }
        Buf::from_limbs(&limbs[..n])
    }

    fn integer(b: &Buf) -> Integer {
        Integer::from_digits(&b.l[..b.n], rug::integer::Order::Lsf)
    }

    #[test]
    fn buffer_arithmetic_matches_gmp() {
        // The wide integers under every operation of the module, against GMP: shifts in
        // both directions with the sticky bit (a non-zero bit shifted out), single bits
        // and the bits below them, sums, differences, products, comparisons and bit
        // lengths, each refused (None) exactly when the result would not fit in CAP
        // limbs. 20000 seeded pairs.
        let mut rng = Pcg64::seed_from_u64(41);
        let cap_bits = 64 * CAP as u32;
        for _ in 0..20_000 {
            let (a, b) = (random_buf(&mut rng), random_buf(&mut rng));
            let (x, y) = (integer(&a), integer(&b));
            assert_eq!(a.is_zero(), x == 0);
            assert_eq!(a.bits(), u64::from(x.significant_bits()));
            let s = rng.random::<u64>() % (u64::from(cap_bits) + 70);
            let shifted = Integer::from(&x << s as u32);
            match a.shl(s) {
                Some(r) => assert_eq!(integer(&r), shifted, "{x} << {s}"),
                None => assert!(shifted.significant_bits() > cap_bits, "{x} << {s}"),
            }
            let (r, sticky) = a.shr_sticky(s);
            assert_eq!(integer(&r), Integer::from(&x >> s as u32), "{x} >> {s}");
            let low = Integer::from(x.keep_bits_ref(s as u32)); // x mod 2^s
            assert_eq!(sticky, low != 0, "{x} >> {s}: sticky");
            assert_eq!(a.bit(s), x.get_bit(s as u32), "bit {s} of {x}");
            assert_eq!(a.any_below(s), low != 0, "bits of {x} below {s}");
            let sum = Integer::from(&x + &y);
            match a.add(&b) {
                Some(r) => assert_eq!(integer(&r), sum, "{x} + {y}"),
                None => assert!(sum.significant_bits() > cap_bits, "{x} + {y}"),
            }
            let prod = Integer::from(&x * &y);
            match a.mul(&b) {
                Some(r) => assert_eq!(integer(&r), prod, "{x} * {y}"),
                // Refused when the limb counts alone exceed CAP (the product may fit).
                None => assert!(a.n + b.n > CAP, "{x} * {y}"),
            }
            assert_eq!(a.cmp(&b), x.cmp(&y), "{x} vs {y}");
            let (big, small) = if x >= y { (&a, &b) } else { (&b, &a) };
            let diff = integer(&big.sub(small));
            assert_eq!(diff, Integer::from(&x - &y).abs(), "{x} - {y}");
        }
    }

    #[test]
    fn rounding_to_n_limbs_matches_mpfr() {
        // Dyadic::round of b 2^exp to 64 N bits, magnitude down or up, against MPFR's
        // directed rounding of the exact value, for N = 3 and 2 over random buffers (wider
        // and narrower than N limbs), with the edges an increment or renormalisation meets:
        // 2^(64 N) - 1 rounded up (the carry to 2^(64 N)), a power of two, one bit more
        // than N limbs. Then finish's carry, from_f64 (subnormals included) and the
        // exponent limit. 20000 seeded draws per N.
        use rug::float::Round;
        fn check<const M: usize>(b: &Buf, exp: i64, up: bool) {
            let mut want = Rational::from(integer(b));
            if exp >= 0 {
                want <<= exp as u32;
            } else {
                want >>= (-exp) as u32;
            }
            let round = if up { Round::Up } else { Round::Down };
            let want = rug::Float::with_val_round(64 * M as u32, &want, round).0;
            let got = Dyadic::<M>::round(false, b, exp, up).expect("in range");
            assert_eq!(
                exact(&got),
                want.to_rational().unwrap(),
                "{} 2^{exp}, up {up}",
                integer(b)
            );
            assert!(got.m[M - 1] >> 63 == 1, "normalised");
        }
        let mut rng = Pcg64::seed_from_u64(47);
        let ones = |n: usize| Buf::from_limbs(&[u64::MAX; CAP][..n]);
        for up in [false, true] {
            for b in [
                ones(3),
                ones(2),
                ones(4),
                Buf::small(1),
                ones(3).shl(1).unwrap(),
            ] {
                check::<3>(&b, -7, up);
                check::<2>(&b, 5, up);
            }
        }
        for _ in 0..20_000 {
            let b = random_buf(&mut rng);
            if b.is_zero() {
                assert_eq!(
                    Dyadic::<3>::round(false, &b, 3, true).map(|d| d.is_zero()),
                    Some(true)
                );
                continue;
            }
            let exp = rng.random_range(-500i64..500);
            let up = rng.random_bool(0.5);
            check::<3>(&b, exp, up);
            check::<2>(&b, exp, up);
        }
        // The exponent of the last mantissa bit beyond the limit: undecided.
        assert!(Dyadic::<3>::round(false, &Buf::small(1), EXP_LIMIT + 192, false).is_none());
        assert!(Dyadic::<3>::round(false, &Buf::small(1), EXP_LIMIT + 191, false).is_some());
        // finish: all ones plus one ulp is 2^(64 N) exactly, one exponent up.
        let f = Dyadic::<3>::finish(false, [u64::MAX; 3], -10, true).unwrap();
        assert_eq!(exact(&f), Rational::from(Integer::from(1) << 182u32));
        let f = Dyadic::<3>::finish(true, [1, 0, 1 << 63], 0, true).unwrap();
        assert_eq!(
            exact(&f), // -(2^191 + 1) one ulp further out
            -Rational::from(Integer::from(1) << 191u32) - 2u32
        );
        // from_f64 is exact, subnormals and signs included.
        for x in [
            1.0,
            -0.75,
            3e-310,
            f64::from_bits(1),
            -f64::MAX,
            2f64.powi(-1022),
            0.1,
        ] {
            let d = Dyadic::<3>::from_f64(x).unwrap();
            assert_eq!(exact(&d), Rational::from_f64(x).unwrap(), "{x:e}");
        }
        assert!(Dyadic::<3>::from_f64(f64::NAN).is_none());
    }

    #[test]
    fn far_apart_operands_round_outward() {
        let one = F3::from_f64(1.0);
        let tiny = F3::from_f64(2f64.powi(-300));
        for (r, v) in [
            (
                one + &tiny,
                Rational::from(1) + Rational::from((1, Integer::from(1) << 300u32)),
            ),
            (
                one - &tiny,
                Rational::from(1) - Rational::from((1, Integer::from(1) << 300u32)),
            ),
            (
                tiny - &one,
                Rational::from((1, Integer::from(1) << 300u32)) - Rational::from(1),
            ),
        ] {
            assert!(encloses(&r, &v, 2), "{r:?}");
            let (lo, hi) = ends(&r);
            assert!(lo < v && v < hi, "strict: {r:?}");
        }
    }

    #[test]
    fn from_ratio_encloses_closely_and_is_a_point_when_exact() {
        let mut rng = Pcg64::seed_from_u64(5);
        for _ in 0..5000 {
            let n: u128 = rng.random::<u128>() >> rng.random_range(0..127);
            let d: u128 = (rng.random::<u128>() >> rng.random_range(0..127)).max(1);
            let neg = rng.random_bool(0.3);
            let x = F3::from_ratio(neg, n, d);
            let q = Rational::from((Integer::from(n), Integer::from(d)));
            let q = if neg { -q } else { q };
            // One exact long division for d < 2^64 (1 ulp); Newton and the check above.
            let ulps = if d < 1 << 64 { 1 } else { 16 };
            assert!(encloses(&x, &q, ulps), "{n}/{d}");
        }
        let exact_quarter = F3::from_ratio(false, 3, 4);
        assert_eq!(
            ends(&exact_quarter),
            (Rational::from((3, 4)), Rational::from((3, 4)))
        );
        assert!(!F3::from_ratio(false, 1, 0).is_valid(), "1/0 is undecided");
        assert_eq!(F3::from_ratio(true, 0, 7).sign(), Some(Ordering::Equal));
    }

    #[test]
    fn undecided_cases_propagate() {
        let one = F3::from_f64(1.0);
        let zero = F3::from_f64(0.0);
        assert!(!(one / &zero).is_valid(), "divisor 0");
        let straddle = F3::from_f64(-1.0).max(F3::from_f64(-1.0)) + &F3::from_ratio(false, 3, 2);
        assert!(straddle.is_valid());
        let around_zero = F3::from_ratio(true, 1, 3).min(one);
        let wide = F3::of(Some((around_zero.ends.unwrap().0, one.ends.unwrap().1)));
        assert_eq!(wide.sign(), None);
        assert!(!(one / &wide).is_valid(), "divisor straddles 0");
        assert!(!F3::from_f64(-2.0).sqrt().is_valid(), "sqrt of a negative");
        assert!(!F3::from_f64(f64::NAN).is_valid());
        assert!(!F3::from_f64(f64::INFINITY).is_valid());
        let bad = F3::undecided();
        for r in [
            bad + &one,
            one - &bad,
            bad * &one,
            one / &bad,
            bad.sqrt(),
            bad.min(one),
            one.max(bad),
        ] {
            assert!(!r.is_valid());
            assert_eq!(r.sign(), None);
        }
        // A radicand touching 0 from below: [0, sqrt(hi)].
        let r = wide.sqrt();
        let (lo, hi) = ends(&r);
        assert_eq!(lo, 0);
        assert!(hi >= 1);
    }

    #[test]
    fn interval_products_and_quotients_of_any_signs_enclose() {
        // The four-end products against the exact extreme values, 2000 random intervals.
        let mut rng = Pcg64::seed_from_u64(99);
        for _ in 0..2000 {
            let mut pick = || {
                let (a, b) = (random_dyadic(&mut rng), random_dyadic(&mut rng));
                if a.cmp_val(&b) == Ordering::Greater {
                    (b, a)
                } else {
                    (a, b)
                }
            };
            let ((al, ah), (bl, bh)) = (pick(), pick());
            let (x, y) = (F3::of(Some((al, ah))), F3::of(Some((bl, bh))));
            let corners = |f: &dyn Fn(&Rational, &Rational) -> Rational| {
                let v = [
                    f(&exact(&al), &exact(&bl)),
                    f(&exact(&al), &exact(&bh)),
                    f(&exact(&ah), &exact(&bl)),
                    f(&exact(&ah), &exact(&bh)),
                ];
                let min = v.iter().min().unwrap().clone();
                let max = v.iter().max().unwrap().clone();
                (min, max)
            };
            let (pmin, pmax) = corners(&|a, b| Rational::from(a * b));
            let (lo, hi) = ends(&(x * &y));
            assert!(lo <= pmin && pmax <= hi);
            if y.sign().is_some_and(|s| s != Ordering::Equal) {
                let (qmin, qmax) = corners(&|a, b| Rational::from(a / b));
                let (lo, hi) = ends(&(x / &y));
                assert!(lo <= qmin && qmax <= hi);
            }
            let (lo, hi) = ends(&x.min(y));
            assert!(lo <= exact(&al).min(exact(&bl)) && hi >= exact(&ah).min(exact(&bh)));
        }
    }
}
