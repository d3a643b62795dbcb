//! Open chains (DESIGN.md section 2.8): the evaluators over every rule's open room
//! ([`crate::models::open_law`]).
//!
//! - [`current_exact`]: the one exact-current entry point: the rule's finite-`L` closed
//!   form where it has one (random-sequential: DEHP, to `L = `[`EXACT_MAX_L`]; the
//!   ordered, sublattice-parallel, parallel and rule-184 rooms: the ordered matrix-product
//!   recursion, to `L = `[`crate::models::backward_ordered::open::ORDERED_EXACT_MAX_L`]), else the
//!   exact chain ([`solver`], `L <= `[`solver::MAX_L`]).
//! - [`current_decimal`]: proved decimals (exact values printed exactly; DEHP's streamed
//!   enclosure to `L = `[`DECIMAL_MAX_L`] in a Ziv loop).
//! - [`profile_exact`]: `<tau_i>` from the exact chain.
//! - [`phase`]: the limit phase diagram as proved decimals.
//! - [`lattice`]: the open reference lattice (replicas, seeds, profiles).
//! - [`crate::certify::open`]: certification of open-chain simulators.
//!
//! # Examples
//! ```
//! use asep_oracle::lattice::open::OpenRates;
//! use asep_oracle::models::open_law::OpenRule;
//! use asep_oracle::open::current_exact;
//! use rug::Rational;
//! // One site: entry alpha into the empty site, exit beta: J = alpha beta / (alpha + beta).
//! let r = OpenRates { alpha: Rational::from((1, 3)), beta: Rational::from((1, 2)), p: Rational::from(1) };
//! let j = current_exact(OpenRule::RandomSequential, 1, &r).unwrap().unwrap();
//! assert_eq!(j, Rational::from((1, 5)));
//! ```

pub mod lattice;
pub mod phase;
pub mod solver;

use crate::error::Error;
use crate::lattice::open::{check_chain_length, OpenRates};
use crate::models::open_law::OpenRule;
use crate::proved::{from_exact_rational, Proved};
use rug::Rational;

/// The largest `L` of the DEHP decimal path (random-sequential's room).
pub use crate::models::random_sequential::open::DECIMAL_MAX_L;
/// The largest `L` of the exact DEHP fraction (random-sequential's room).
pub use crate::models::random_sequential::open::EXACT_MAX_L;

/// Checks an open chain: `L >= 1`, the rule's own condition (even `L` for
/// sublattice-parallel), `alpha, beta, p` in (0, 1] and `p = 1` for rule-184.
///
/// # Errors
/// [`Error::BadRing`], [`Error::OutOfRange`] or [`Error::RuleCondition`] naming the
/// value.
pub fn check(rule: OpenRule, l: u64, rates: &OpenRates) -> Result<(), Error> {
    check_chain_length(l)?;
    rule.check_open(l)?;
    rule.check_exact_rates(rates)
}

/// Where an exact current comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The rule's finite-`L` closed form ([`crate::models::open_law::OpenLaw::closed_form_current`]).
    ClosedForm,
    /// The exact open chain.
    ExactChain,
}

/// The exact current `J_L(alpha, beta, p)` (exits per step), with its source; `None`
/// beyond both the closed form's and the solver's range.
///
/// # Errors
/// As [`check`] and [`solver::solve`].
pub fn current_exact_with_source(
    rule: OpenRule,
    l: u64,
    rates: &OpenRates,
) -> Result<Option<(Rational, Source)>, Error> {
    check(rule, l, rates)?;
    if let Some(j) = rule.closed_form_current(l, rates) {
        return Ok(Some((j, Source::ClosedForm)));
    }
    if l <= solver::MAX_L as u64 {
        let j = solver::solve(rule, l as u32, rates)?.current()?;
        return Ok(Some((j, Source::ExactChain)));
    }
    Ok(None)
}

/// [`current_exact_with_source`] without the source.
///
/// # Errors
/// As [`current_exact_with_source`].
pub fn current_exact(rule: OpenRule, l: u64, rates: &OpenRates) -> Result<Option<Rational>, Error> {
    Ok(current_exact_with_source(rule, l, rates)?.map(|(j, _)| j))
}

/// `J_L` to `digits` proved significant digits (and the correctly rounded `f64`):
/// from the exact value where there is one, else (random-sequential,
/// `EXACT_MAX_L < L <= DECIMAL_MAX_L`) from DEHP's enclosure; `None` otherwise.
///
/// # Errors
/// As [`check`], [`crate::proved::check_digits`] and [`crate::proved::ziv`].
pub fn current_decimal(
    rule: OpenRule,
    l: u64,
    rates: &OpenRates,
    digits: usize,
) -> Result<Option<Proved>, Error> {
    crate::proved::check_digits(digits)?;
    if let Some(j) = current_exact(rule, l, rates)? {
        return Ok(Some(from_exact_rational(j, digits)));
    }
    if l <= rule.enclosure_max_l() {
        let start = crate::ring::start_bits(digits, l);
        return crate::proved::ziv(digits, start, |bits| {
            rule.current_enclosure(l, rates, bits)
                .expect("the room's decimal range was checked above")
        })
        .map(Some);
    }
    Ok(None)
}

/// The exact density profile `<tau_i>`, `i = 1..=L`: the room's closed form where it has
/// one ([`OpenRule::closed_form_profile`]: backward- and forward-ordered to
/// `L = `[`crate::models::backward_ordered::open::ORDERED_PROFILE_MAX_L`]), else the exact chain.
///
/// # Errors
/// As [`solver::solve`].
pub fn profile_exact(rule: OpenRule, l: u64, rates: &OpenRates) -> Result<Vec<Rational>, Error> {
    check(rule, l, rates)?;
    if let Some(profile) = rule.closed_form_profile(l, rates) {
        return Ok(profile);
    }
    if l > solver::MAX_L as u64 {
        return Err(Error::BadRing {
            reason: format!(
                "the exact profile comes from the exact chain, L <= {}; L = {l}",
                solver::MAX_L
            ),
        });
    }
    solver::solve(rule, l as u32, rates)?.profile()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rates(alpha: &str, beta: &str, p: &str) -> OpenRates {
        OpenRates::new(alpha, beta, p).unwrap()
    }

    #[test]
    fn the_solver_takes_l_up_to_its_limit_and_names_the_first_beyond() {
        // Rule-184 at alpha = beta = p = 1 is deterministic, so even 2^14 configurations
        // solve quickly: every start is driven into the alternating pattern, which
        // carries one particle out every second step, J = 1/2 (the exact chain's
        // current and profile at the solver's limit L = 14; from L = 15 it refuses by
        // name).
        let r = rates("1", "1", "1");
        let s = solver::solve(OpenRule::Rule184, solver::MAX_L, &r).unwrap();
        assert_eq!(s.current().unwrap(), Rational::from((1, 2)));
        // The 2-cycle 1010... <-> 0101... with weight 1/2 each: every site full half the
        // time.
        let profile = profile_exact(OpenRule::Rule184, u64::from(solver::MAX_L), &r).unwrap();
        assert_eq!(profile, vec![Rational::from((1, 2)); 14]);
        let e = solver::solve(OpenRule::Rule184, solver::MAX_L + 1, &r)
            .unwrap_err()
            .to_string();
        assert!(e.contains("takes L <= 14; L = 15"), "{e}");
        let e = profile_exact(OpenRule::Rule184, 15, &r)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("the exact profile comes from the exact chain, L <= 14; L = 15"),
            "{e}"
        );
    }

    #[test]
    fn the_one_site_law_is_read_state_by_state() {
        // One site, random-sequential: entry alpha into the empty site, exit beta, so
        // pi(empty) = beta / (alpha + beta) = 3/5 and pi(full) = 2/5 at alpha = 1/3,
        // beta = 1/2; no configuration beyond one site has weight.
        let s = solver::solve(OpenRule::RandomSequential, 1, &rates("1/3", "1/2", "1")).unwrap();
        assert_eq!(s.probability(0), Rational::from((3, 5)));
        assert_eq!(s.probability(1), Rational::from((2, 5)));
        assert_eq!(s.probability(2), Rational::new());
        assert_eq!(s.current().unwrap(), Rational::from((1, 5)));
    }

    #[test]
    fn the_exact_chain_merges_paths_to_one_configuration_and_equals_the_closed_forms() {
        // A sweep reaches one configuration by several paths (and random-sequential by
        // several idle bonds), which the solver's rows merge. Its current and profile
        // on 3 sites equal the rooms' closed forms: DEHP (random-sequential) and the
        // ordered matrix product with its profile (backward-ordered).
        let r = rates("1/3", "2/5", "3/4");
        for rule in [OpenRule::RandomSequential, OpenRule::BackwardOrdered] {
            let s = solver::solve(rule, 3, &r).unwrap();
            assert_eq!(
                Some(s.current().unwrap()),
                rule.closed_form_current(3, &r),
                "{rule:?}"
            );
        }
        let s = solver::solve(OpenRule::BackwardOrdered, 3, &r).unwrap();
        assert_eq!(
            Some(s.profile().unwrap()),
            OpenRule::BackwardOrdered.closed_form_profile(3, &r)
        );
    }

    #[test]
    fn exact_and_decimal_currents_end_where_their_ranges_end() {
        // Parallel's closed form reaches L = 2000 (ORDERED_EXACT_MAX_L) and nothing exact
        // lies beyond (the exact chain stops at 14): Ok(None), not an error.
        let r = rates("1/2", "1/2", "1/2");
        let (j, source) = current_exact_with_source(OpenRule::Parallel, 2000, &r)
            .unwrap()
            .unwrap();
        assert_eq!(source, Source::ClosedForm);
        assert!(j > 0);
        assert_eq!(current_exact(OpenRule::Parallel, 2001, &r).unwrap(), None);
        assert_eq!(
            current_decimal(OpenRule::Parallel, 2001, &r, 10).unwrap(),
            None
        );
        // The decimals: from the exact value where there is one (one site: J = 1/5
        // exactly, printed as such), else from DEHP's enclosure (L = 20000, past the
        // exact fraction's 10^4). At alpha = beta = 1, J_L = (L + 2) / (2 (2L + 1))
        // (Derrida, Evans, Hakim and Pasquier, J. Phys. A 26 (1993) 1493; L = 1 gives
        // the one-site 1/2), so J_20000 = 10001/40001, and the enclosure's 15 digits
        // must be that fraction's.
        let one = current_decimal(OpenRule::RandomSequential, 1, &rates("1/3", "1/2", "1"), 10)
            .unwrap()
            .unwrap();
        assert_eq!(one.decimal, "0.2");
        let far = current_decimal(
            OpenRule::RandomSequential,
            20_000,
            &rates("1", "1", "1"),
            15,
        )
        .unwrap()
        .unwrap();
        let want = from_exact_rational(Rational::from((10001, 40001)), 15);
        assert_eq!(far.decimal, want.decimal);
    }
}
