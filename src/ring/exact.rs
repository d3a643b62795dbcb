//! The one entry point for the exact flow of any ring rule ([`flow`]): the rule's closed
//! form or series where it has one, the exact solver on small rings where it has none,
//! and every decimal, `f64` and limit difference decided **exact first**.
//!
//! # Exact first
//! A value printed to `D` digits is decided by an enclosure (Ziv's loop, [`ziv_until`])
//! only when it is not an exact rational that is cheap to have: closed forms, solver
//! values and series up to [`EXACT_MAX_L`] cells are evaluated exactly and printed by
//! [`from_exact_rational`] (so a terminating value such as `1.5e-5` prints exactly and a
//! value on a rounding tie is rounded correctly, never "not decided"). A series beyond that
//! goes to the enclosure; if a few doublings of precision do not decide it (the value lies
//! on or within about `2^-bits` of a rounding boundary) its exact fraction is computed
//! after all, up to [`EXACT_FALLBACK_MAX_L`] cells, and reported as undecided beyond.

use super::{check, start_bits, DECIMAL_MAX_L, EXACT_MAX_L, SOLVED_MAX_L};
use crate::density::Density;
use crate::error::Error;
use crate::models::{Model, RingRule};
use crate::proved::{
    from_exact_rational, nearest_f64, precision_loop, prove, ziv_until, Formula, Proved,
};
use crate::scalar::{Interval, Real};
use crate::series::FiniteFlow;
use rug::{Float, Rational};

/// The largest ring whose series is summed exactly when its enclosure cannot decide a
/// value (binary splitting: about a second and 0.6 MB of fraction at this size).
pub const EXACT_FALLBACK_MAX_L: u64 = 1_000_000;

/// How many precision doublings the enclosure gets before the exact fallback.
const DOUBLINGS: u32 = 3;

/// The last precision tried from `start`: `start 2^DOUBLINGS`.
fn ceiling(start: u32) -> u32 {
    start << DOUBLINGS
}

/// How the exact flow of one ring is known.
enum Known {
    /// `N = 0` or `N = L`: nothing moves.
    Zero,
    /// The rule's closed form or series.
    Formula(Box<FiniteFlow<'static>>),
    /// The exact small-ring solver's value (rules without a closed form).
    Solved(Rational),
}

/// The exact stationary flow `J(L, N, p)` of a ring (hops per step per cell), as the
/// crate knows it; see the module docs for how its values are decided.
pub struct RingFlow {
    rule: RingRule,
    l: u64,
    p_is_one: bool,
    /// Bits of p's numerator plus denominator: the exact fraction of a series has about
    /// `L` times as many.
    p_bits: u64,
    known: Known,
}

/// The largest exact series fraction offered, in cells times the bits of `p` (numerator
/// plus denominator): `L p_bits <= 2^21` (a fraction of about 630,000 digits; measured
/// cost about 1.5 s per 10^6 cell-digits of `p`, so `ring --L 1000 --p 1e-4000`, 8 s
/// before, now leaves the fraction out). Beyond it the fraction column is empty, as
/// beyond [`EXACT_MAX_L`](super::EXACT_MAX_L).
pub const EXACT_MAX_SIZE_BITS: u64 = 1 << 21;

/// The largest exact fraction the tie-breaking fallback computes, in the same measure
/// (`L p_bits <= 2^24`).
pub const EXACT_FALLBACK_MAX_SIZE_BITS: u64 = 1 << 24;

/// The exact flow of a ring of `l` cells and `n` particles under `rule` at the exact `p`.
///
/// # Formula
/// The rule's (DESIGN.md 2.4, in the rule's module); the solver's
/// ([`super::solver`]) for a rule without a closed form; `J = 0` for `N = 0`, `N = L`.
///
/// # Errors
/// As [`check`]; [`Error::Unsupported`] for a rule without a closed form beyond the
/// solver's [`SOLVED_MAX_L`] and for a closed form beyond [`DECIMAL_MAX_L`].
pub fn flow(rule: RingRule, l: u64, n: u64, p: &Rational) -> Result<RingFlow, Error> {
    check(rule, l, n, p)?;
    let known = if n == 0 || n == l {
        Known::Zero
    } else if let Some(f) = rule.finite_flow(l, n, p) {
        if l > DECIMAL_MAX_L {
            return Err(Error::BadRing {
                reason: format!("L = {l} exceeds the exact-flow limit {DECIMAL_MAX_L}"),
            });
        }
        Known::Formula(Box::new(f))
    } else if l <= SOLVED_MAX_L {
        Known::Solved(super::solver::solve(rule, l as u32, n as u32, p)?.flow()?)
    } else {
        return Err(Error::Unsupported {
            reason: format!(
                "{rule} has no closed form; its exact flow comes from the exact solver for L <= {SOLVED_MAX_L}, and L = {l} was given"
            ),
        });
    };
    Ok(RingFlow {
        rule,
        l,
        p_is_one: *p == 1,
        p_bits: u64::from(p.numer().significant_bits()) + u64::from(p.denom().significant_bits()),
        known,
    })
}

impl RingFlow {
    /// `L` times the bits of `p`: the size of the exact series fraction.
    fn size_bits(&self) -> u64 {
        self.l.saturating_mul(self.p_bits)
    }

    /// The exact fraction while it is cheap: closed forms and solver values always, a
    /// series up to [`EXACT_MAX_L`] cells and [`EXACT_MAX_SIZE_BITS`], or at `p = 1` (the
    /// fraction grows by about 0.6 decimal digits per cell at `p = 0.9`, and in
    /// proportion to the digits of `p`); `None` beyond.
    pub fn rational(&self) -> Option<Rational> {
        match &self.known {
            Known::Zero => Some(Rational::new()),
            Known::Solved(q) => Some(q.clone()),
            Known::Formula(f) if matches!(**f, FiniteFlow::Closed(_)) => Some(f.exact()),
            Known::Formula(f) => (self.p_is_one
                || (self.l <= EXACT_MAX_L && self.size_bits() <= EXACT_MAX_SIZE_BITS))
                .then(|| f.exact()),
        }
    }

    /// The exact fraction at any cost up to [`EXACT_FALLBACK_MAX_L`] cells.
    fn rational_fallback(&self) -> Option<Rational> {
        match &self.known {
            Known::Formula(f)
                if self.l <= EXACT_FALLBACK_MAX_L
                    && self.size_bits() <= EXACT_FALLBACK_MAX_SIZE_BITS =>
            {
                Some(f.exact())
            }
            _ => self.rational(),
        }
    }

    /// A proved enclosure `[lo, hi]` at `bits` bits (streamed for a series: memory O(1)
    /// in `L`).
    pub fn enclose(&self, bits: u32) -> (Float, Float) {
        match &self.known {
            Known::Zero => (Float::new(bits), Float::new(bits)),
            Known::Formula(f) => f.enclose(bits),
            Known::Solved(q) => {
                let iv = Interval::from_rational(bits, q);
                (iv.lo().clone(), iv.hi().clone())
            }
        }
    }

    /// `J` to `digits` proved significant digits and its correctly rounded `f64`, exact
    /// first (module docs).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for `digits`; [`Error::Unsupported`] when the value lies on
    /// a rounding boundary beyond the exact fallback's size.
    pub fn proved(&self, digits: usize) -> Result<Proved, Error> {
        crate::proved::check_digits(digits)?;
        if let Some(q) = self.rational() {
            return Ok(from_exact_rational(q, digits));
        }
        let start = start_bits(digits, self.l);
        if let Some(v) = ziv_until(digits, start, ceiling(start), |b| self.enclose(b))? {
            return Ok(v);
        }
        self.rational_fallback()
            .map(|q| from_exact_rational(q, digits))
            .ok_or_else(|| self.undecided(start))
    }

    /// The `f64` nearest to `J` (ties to even), exact first.
    ///
    /// # Errors
    /// [`Error::Unsupported`] when `J` lies on an `f64` rounding boundary beyond the exact
    /// fallback's size.
    pub fn nearest_f64(&self) -> Result<f64, Error> {
        if let Some(q) = self.rational() {
            return Ok(nearest_f64(&q));
        }
        let start = start_bits(17, self.l);
        let decided = precision_loop(start, ceiling(start), |bits| {
            let (lo, hi) = self.enclose(bits);
            let (a, b) = (lo.to_f64(), hi.to_f64());
            (a == b).then_some(a)
        });
        if let Some(v) = decided {
            return Ok(v);
        }
        self.rational_fallback()
            .map(|q| nearest_f64(&q))
            .ok_or_else(|| self.undecided(start))
    }

    /// `J - J_inf(N/L)`, the finite-ring flow minus the limit law of `model` at the same
    /// density, to `digits` proved digits, exact first; without the exact fraction its
    /// enclosure starts at [`start_bits`]` + 32` bits (32 guard bits for the cancellation
    /// of two close values).
    ///
    /// # Errors
    /// As [`RingFlow::proved`].
    pub fn minus_limit(
        &self,
        model: Model,
        rho: &Rational,
        p: &Rational,
        digits: usize,
    ) -> Result<Proved, Error> {
        crate::proved::check_digits(digits)?;
        let exact = |q: Rational| {
            prove(
                &Difference {
                    flow: q,
                    model,
                    rho: rho.clone(),
                    p: p.clone(),
                },
                digits,
            )
        };
        if let Some(q) = self.rational() {
            return exact(q);
        }
        let start = start_bits(digits, self.l) + 32;
        let enclose = |bits: u32| {
            let (lo, hi) = self.enclose(bits);
            let j = Interval::new(lo, hi).expect("an enclosure is ordered");
            let limit = model.flow(
                &Density::of(&Interval::from_rational(bits, rho)),
                &Interval::from_rational(bits, p),
            );
            let d = j - &limit;
            (d.lo().clone(), d.hi().clone())
        };
        if let Some(v) = ziv_until(digits, start, ceiling(start), enclose)? {
            return Ok(v);
        }
        match self.rational_fallback() {
            Some(q) => exact(q),
            None => Err(self.undecided(start)),
        }
    }

    /// The error of a value that the enclosures from `start` bits up to
    /// [`ceiling`]`(start)` did not decide and no exact fraction settles.
    fn undecided(&self, start: u32) -> Error {
        let bits = ceiling(start);
        Error::Unsupported {
            reason: format!(
                "the {} flow at L = {} lies within 2^-{bits} of a rounding boundary, and its exact fraction is computed only up to L = {EXACT_FALLBACK_MAX_L}",
                self.rule, self.l
            ),
        }
    }
}

/// `J - J_inf` with `J` exact and the limit evaluated generically (exact where rational).
struct Difference {
    flow: Rational,
    model: Model,
    rho: Rational,
    p: Rational,
}

impl Formula for Difference {
    fn eval<T: Real>(&self, lift: &dyn Fn(&Rational) -> T) -> T {
        let limit = self
            .model
            .flow(&Density::of(&lift(&self.rho)), &lift(&self.p));
        lift(&self.flow) - &limit
    }
}
