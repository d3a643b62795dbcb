//! Exact finite rings (DESIGN.md section 2.4): exact flows `J(L, N, p)` of every rule with
//! a closed form, as fractions and as proved decimals at any `L`; exact one-step kernels
//! on small rings and the exact stationary solver ([`solver`]).
//!
//! The formulas are in the rules' own modules ([`crate::models`]); this module evaluates
//! them. [`flow`] is the one entry point every caller uses: closed form, series or solver,
//! with decimals decided exact first ([`RingFlow`]); [`flow_exact`], [`flow_enclosure`]
//! and [`flow_decimal`] are the closed-form layer beneath it (all feature `mpfr`).
//! [`pure`] is the same in pure Rust (no GMP): the rules' same closed forms, series and
//! kernels evaluated as proved `f64` enclosures ([`pure::flow_enclosure`]), the solver by
//! state reduction. Configurations of small rings are bit masks: bit `i` set = cell `i`
//! occupied.
//!
//! # Examples
//! ```
//! # #[cfg(feature = "mpfr")] {
//! use asep_oracle::models::RingRule;
//! use asep_oracle::ring::flow_exact;
//! use rug::Rational;
//! // DESIGN.md 2.4: parallel, L = 10, N = 5, p = 1/2: J = 535/3340.
//! let j = flow_exact(RingRule::Parallel, 10, 5, &Rational::from((1, 2))).unwrap().unwrap();
//! assert_eq!(j, Rational::from((535, 3340)));
//! # }
//! ```

#[cfg(feature = "mpfr")]
mod exact;
pub mod pure;
#[cfg(feature = "mpfr")]
pub mod solver;

#[cfg(feature = "mpfr")]
pub use exact::{
    flow, RingFlow, EXACT_FALLBACK_MAX_L, EXACT_FALLBACK_MAX_SIZE_BITS, EXACT_MAX_SIZE_BITS,
};

use crate::error::Error;
use crate::models::RingRule;
use crate::scalar::{Enclosure, ExactProb, SmallRational};
#[cfg(feature = "mpfr")]
use rug::{Float, Rational};

/// The largest ring whose exact flow [`flow`] takes from the exact solver, for a rule
/// without a closed form: `C(10, 5) = 252` states, where shuffled solves in about 0.3 s
/// and the random-start sweeps in about 2 s (their kernels average `L` sweeps); at `L = 12` (924 states, the solver's own ceiling `solver::MAX_L`) it takes
/// minutes. Every caller (CLI, certification, golden tables, the pure path
/// [`pure::flow_enclosure`]) goes through this one limit.
pub const SOLVED_MAX_L: u64 = 10;

/// `true` when the rule states its exact flow in closed form (or as a series) for every
/// ring; `false` when only the solver knows it (shuffled, the random-start sweeps).
pub fn has_closed_form(rule: RingRule) -> bool {
    let half = SmallRational::new(1, 2).expect("1/2").coins();
    rule.finite_flow_in::<Enclosure>(2, 1, &half).is_some()
}

pub use crate::kernel::{configurations, moved, next_cell, occupied, rpow, Outcomes, Transition};
pub use crate::series;
pub use crate::series::FiniteFlow;

/// The largest `L` for which [`flow_exact`] is offered as a fraction by the CLI (the
/// fraction has about 0.6 decimal digits per cell).
pub const EXACT_MAX_L: u64 = 10_000;

/// The largest `L` of the decimal path (beyond it MPFR's exponent range and the run
/// time are no longer comfortable).
pub const DECIMAL_MAX_L: u64 = 100_000_000;

/// Checks a finite ring and `p` for a rule: `L >= 1`, `N <= L`, `0 < p <= 1`, the rule's
/// own conditions (`p = 1` for rule-184, even `L` for sublattice-parallel).
///
/// # Errors
/// [`Error::BadRing`] or [`Error::OutOfRange`] naming the value.
pub fn check<P: ExactProb + ?Sized>(rule: RingRule, l: u64, n: u64, p: &P) -> Result<(), Error> {
    crate::lattice::check_ring_size(l, n)?;
    rule.check_exact_p(p)?;
    rule.check_ring(l, n)
}

#[cfg(feature = "mpfr")]
/// The exact finite-ring flow `J(L, N, p)` (hops per step per cell in the stationary
/// state), `None` for a rule without a closed form (shuffled: use [`solver`]).
///
/// # Formula
/// The rule's (DESIGN.md 2.4); `J = 0` for `N = 0` and `N = L`.
///
/// # Errors
/// As [`check`].
pub fn flow_exact(rule: RingRule, l: u64, n: u64, p: &Rational) -> Result<Option<Rational>, Error> {
    check(rule, l, n, p)?;
    if n == 0 || n == l {
        return Ok(Some(Rational::new()));
    }
    Ok(rule.finite_flow(l, n, p).map(|f| f.exact()))
}

#[cfg(feature = "mpfr")]
/// A proved enclosure `[lo, hi]` of `J(L, N, p)` at `bits` bits, streamed (memory O(1)
/// in `L`); `None` without a closed form.
///
/// # Errors
/// As [`check`]; [`Error::BadRing`] for `L > DECIMAL_MAX_L`.
pub fn flow_enclosure(
    rule: RingRule,
    l: u64,
    n: u64,
    p: &Rational,
    bits: u32,
) -> Result<Option<(Float, Float)>, Error> {
    check_decimal(rule, l, n, p)?;
    if n == 0 || n == l {
        return Ok(Some((Float::new(bits), Float::new(bits))));
    }
    Ok(rule.finite_flow(l, n, p).map(|f| f.enclose(bits)))
}

#[cfg(feature = "mpfr")]
fn check_decimal(rule: RingRule, l: u64, n: u64, p: &Rational) -> Result<(), Error> {
    check(rule, l, n, p)?;
    if l > DECIMAL_MAX_L {
        return Err(Error::BadRing {
            reason: format!("L = {l} exceeds the decimal path's limit {DECIMAL_MAX_L}"),
        });
    }
    Ok(())
}

#[cfg(feature = "mpfr")]
/// The starting precision for `digits` proved digits of a sum of about `l` terms:
/// `floor(digits log2 10) + 2 bit_length(L) + 24` bits (the digits' own bits, twice the
/// bits of `L` for the rounding error of about `L` terms, which grows like `L 2^-bits`
/// relative, and 24 guard bits), so that a value not within about `2^-24` of a rounding
/// boundary is decided in one pass ([`RingFlow::proved`] reports the precision used).
pub fn start_bits(digits: usize, l: u64) -> u32 {
    (digits as f64 * core::f64::consts::LOG2_10) as u32 + 2 * (64 - l.leading_zeros()) + 24
}

#[cfg(feature = "mpfr")]
/// `J(L, N, p)` to `digits` proved significant digits, from the streamed enclosure
/// (exact values that terminate are the caller's to print from [`flow_exact`]); `0` for
/// `N = 0`, `N = L`.
///
/// # Errors
/// As [`flow_enclosure`] and [`crate::proved::ziv`].
pub fn flow_decimal(
    rule: RingRule,
    l: u64,
    n: u64,
    p: &Rational,
    digits: usize,
) -> Result<Option<String>, Error> {
    crate::proved::check_digits(digits)?;
    check_decimal(rule, l, n, p)?;
    if n == 0 || n == l {
        return Ok(Some("0".into()));
    }
    let Some(flow) = rule.finite_flow(l, n, p) else {
        return Ok(None);
    };
    crate::proved::ziv(digits, start_bits(digits, l), |bits| flow.enclose(bits))
        .map(|v| Some(v.decimal))
}
