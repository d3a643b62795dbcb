//! Exact finite rings (DESIGN.md section 2.4): exact flows `J(L, N, p)` of every rule with
//! a closed form, as fractions and as proved decimals at any `L`; exact one-step kernels
//! on small rings and the exact stationary solver ([`solver`]).
//!
//! The formulas are in the rules' own modules ([`crate::models`]); this module evaluates
//! them. Configurations of small rings are bit masks: bit `i` set = cell `i` occupied.
//!
//! # Examples
//! ```
//! use asep_oracle::models::RingRule;
//! use asep_oracle::ring::flow_exact;
//! use rug::Rational;
//! // DESIGN.md 2.4: parallel, L = 10, N = 5, p = 1/2: J = 535/3340.
//! let j = flow_exact(RingRule::Parallel, 10, 5, &Rational::from((1, 2))).unwrap().unwrap();
//! assert_eq!(j, Rational::from((535, 3340)));
//! ```

pub mod series;
pub mod solver;

use crate::error::Error;
use crate::models::RingRule;
use rug::float::Round;
use rug::{Float, Rational};
use series::{ratio_enclosure, Series};
use std::collections::BTreeMap;

/// The largest `L` for which [`flow_exact`] is offered as a fraction by the CLI (the
/// fraction has about 0.6 decimal digits per cell).
pub const EXACT_MAX_L: u64 = 10_000;

/// The largest `L` of the decimal path (beyond it MPFR's exponent range and the run
/// time are no longer comfortable).
pub const DECIMAL_MAX_L: u64 = 100_000_000;

/// A rule's finite-ring flow at `0 < N < L`, as the rule's module states it.
pub enum FiniteFlow<'a> {
    /// A closed rational form.
    Closed(Rational),
    /// `factor * S` for one series.
    Scaled {
        /// The prefactor.
        factor: Rational,
        /// The sum.
        sum: Series<'a>,
    },
    /// `factor * S_num / S_den`.
    Ratio {
        /// The prefactor.
        factor: Rational,
        /// The numerator sum.
        num: Series<'a>,
        /// The denominator sum.
        den: Series<'a>,
    },
}

impl FiniteFlow<'_> {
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

/// Checks a finite ring and `p` for a rule: `L >= 1`, `N <= L`, `0 < p <= 1`, the rule's
/// own conditions (`p = 1` for rule-184, even `L` for sublattice-parallel).
///
/// # Errors
/// [`Error::BadRing`] or [`Error::OutOfRange`] naming the value.
pub fn check(rule: RingRule, l: u64, n: u64, p: &Rational) -> Result<(), Error> {
    crate::lattice::check_ring_size(l, n)?;
    rule.check_exact_p(p)?;
    rule.check_ring(l, n)
}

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

fn check_decimal(rule: RingRule, l: u64, n: u64, p: &Rational) -> Result<(), Error> {
    check(rule, l, n, p)?;
    if l > DECIMAL_MAX_L {
        return Err(Error::BadRing {
            reason: format!("L = {l} exceeds the decimal path's limit {DECIMAL_MAX_L}"),
        });
    }
    Ok(())
}

/// The starting precision for `digits` proved digits of a sum of about `l` terms.
pub fn start_bits(digits: usize, l: u64) -> u32 {
    (digits as f64 * core::f64::consts::LOG2_10) as u32 + 2 * (64 - l.leading_zeros()) + 24
}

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

/// One outcome of a one-step kernel: the next configuration, the hops made, and the
/// exact probability.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Transition {
    /// The configuration after the step (bit `i` = cell `i`).
    pub next: u32,
    /// Hops (cells moved, summed over particles) during the step.
    pub hops: u32,
    /// The probability, exactly.
    pub prob: Rational,
}

/// Outcomes being accumulated: equal `(next, hops)` pairs are merged.
#[derive(Default, Clone, Debug)]
pub struct Outcomes {
    map: BTreeMap<(u32, u32), Rational>,
}

impl Outcomes {
    /// The point mass at `(config, 0)`.
    pub fn start(config: u32) -> Outcomes {
        let mut o = Outcomes::default();
        o.add(config, 0, Rational::from(1));
        o
    }
    /// Adds `prob` to the outcome `(next, hops)` (zero probabilities are dropped).
    pub fn add(&mut self, next: u32, hops: u32, prob: Rational) {
        if prob == 0 {
            return;
        }
        *self.map.entry((next, hops)).or_default() += prob;
    }
    /// The outcomes so far.
    pub fn iter(&self) -> impl Iterator<Item = (u32, u32, &Rational)> {
        self.map.iter().map(|(&(c, h), q)| (c, h, q))
    }
    /// The sorted list of transitions.
    pub fn into_transitions(self) -> Vec<Transition> {
        self.map
            .into_iter()
            .map(|((next, hops), prob)| Transition { next, hops, prob })
            .collect()
    }
}

/// `true` when cell `i` of `config` is occupied.
#[inline]
pub fn occupied(config: u32, i: u32) -> bool {
    (config >> i) & 1 == 1
}

/// The cell after `i` on a ring of `l` cells.
#[inline]
pub fn next_cell(i: u32, l: u32) -> u32 {
    if i + 1 == l {
        0
    } else {
        i + 1
    }
}

/// `config` with the particle at `i` moved to `j` (`i` occupied, `j` empty).
#[inline]
pub fn moved(config: u32, i: u32, j: u32) -> u32 {
    debug_assert!(occupied(config, i) && !occupied(config, j));
    (config & !(1 << i)) | (1 << j)
}

/// Every configuration of `n` particles on `l <= 30` cells, increasing (Gosper's hack).
pub fn configurations(l: u32, n: u32) -> Vec<u32> {
    assert!(l <= 30 && n <= l);
    if n == 0 {
        return vec![0];
    }
    let mut out = Vec::new();
    let mut c: u32 = (1u32 << n) - 1;
    while c < (1u32 << l) {
        out.push(c);
        let u = c & c.wrapping_neg();
        let v = c + u;
        c = v | (((v ^ c) / u) >> 2);
    }
    out
}

/// `p^k`.
pub fn rpow(p: &Rational, k: u32) -> Rational {
    let mut r = Rational::from(1);
    for _ in 0..k {
        r *= p;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configurations_are_all_subsets_of_size_n() {
        assert_eq!(
            configurations(4, 2),
            vec![0b0011, 0b0101, 0b0110, 0b1001, 0b1010, 0b1100]
        );
        assert_eq!(configurations(10, 5).len(), 252);
        assert_eq!(configurations(3, 0), vec![0]);
        assert_eq!(configurations(3, 3), vec![0b111]);
    }
}
