//! Rule 184 on an open chain: the parallel rule at `p = 1` (bulk deterministic; entry and
//! exit still random with `alpha`, `beta`). Everything delegates to
//! [`crate::models::parallel::open`].
//!
//! # Formula
//! The parallel limits at `p = 1`: `alpha_c = 1`; LD `J = alpha / (1 + alpha)`,
//! bulk `alpha / (1 + alpha)`; HD the mirror; MC (`alpha = beta = 1`) `J = 1/2`.

use super::Rule184;
use crate::calibration::Density;
#[cfg(feature = "mpfr")]
use crate::kernel::Transition;
#[cfg(feature = "mpfr")]
use crate::lattice::open::OpenRates;
use crate::lattice::open::{OpenChain, OpenCoins};
use crate::models::open_law::OpenLaw;
use crate::models::parallel::Parallel;
use crate::scalar::Real;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

impl OpenLaw for Rule184 {
    const HAS_LIMIT: bool = true;

    /// The parallel rule's ([`crate::models::parallel::open::parallel_current_exact`])
    /// at `p = 1`.
    #[cfg(feature = "mpfr")]
    fn closed_form_current(l: u64, rates: &OpenRates) -> Option<Rational> {
        Parallel::closed_form_current(l, rates)
    }
    const CLOSED_FORM_MAX_L: u64 = <Parallel as OpenLaw>::CLOSED_FORM_MAX_L;

    #[cfg(feature = "mpfr")]
    fn kernel(l: u32, config: u32, rates: &OpenRates) -> Vec<Transition> {
        Parallel::kernel(l, config, rates)
    }
    fn step<R: Rng + ?Sized>(chain: &mut OpenChain, coins: &OpenCoins, rng: &mut R) -> u64 {
        Parallel::step(chain, coins, rng)
    }
    fn critical_rate<T: Real>(p: &T) -> Option<T> {
        Parallel::critical_rate(p)
    }
    fn entry_limited<T: Real>(alpha: &T, p: &T) -> Option<bool> {
        Parallel::entry_limited(alpha, p)
    }
    fn low_density<T: Real>(alpha: &T, p: &T) -> Option<(T, Density<T>)> {
        Parallel::low_density(alpha, p)
    }
    fn maximal_current<T: Real>(p: &T) -> Option<(T, Density<T>)> {
        Parallel::maximal_current(p)
    }
}

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::*;
    use crate::scalar::Exact;

    fn q(n: i64, d: i64) -> Rational {
        Rational::from((n, d))
    }

    #[test]
    fn the_closed_form_current_is_the_exact_parallel_chain_at_p_one() {
        // References: the stationary law of the parallel update at p = 1 (every bond
        // decided on the configuration before the step; DESIGN.md 2.8) on the 2^L
        // configurations, solved with Python's `fractions` in a transcription of the rule
        // written for this test (not the crate's kernel or matrix product). L = 1 also by
        // hand: the empty site fills w.p. alpha, the full one empties w.p. beta, so
        // rho = alpha / (alpha + beta) and J = alpha beta / (alpha + beta) = 1/5 at
        // alpha = 1/3, beta = 1/2.
        let r = OpenRates {
            alpha: q(1, 3),
            beta: q(1, 2),
            p: q(1, 1),
        };
        for (l, want) in [(1, q(1, 5)), (2, q(2, 9)), (3, q(7, 30))] {
            assert_eq!(Rule184::closed_form_current(l, &r), Some(want), "L = {l}");
        }
    }

    #[test]
    fn the_limit_law_is_the_documented_p_one_phase_diagram() {
        // This module's doc (the parallel limits at p = 1), by hand: alpha_c = 1; at
        // alpha = 1/3 low density with J = alpha / (1 + alpha) = 1/4 and bulk density
        // 1/4; alpha = 1 is not low density; MC J = 1/2 at bulk density 1/2.
        let e = |n, d| Exact::new(q(n, d));
        let (one, third) = (e(1, 1), e(1, 3));
        assert_eq!(Rule184::critical_rate(&one), Some(e(1, 1)));
        assert_eq!(Rule184::entry_limited(&third, &one), Some(true));
        assert_eq!(Rule184::entry_limited(&one, &one), Some(false));
        let (j, d) = Rule184::low_density(&third, &one).unwrap();
        assert_eq!((j, d.r, d.h), (e(1, 4), e(1, 4), e(3, 4)));
        let (j, d) = Rule184::maximal_current(&one).unwrap();
        assert_eq!((j, d.r, d.h), (e(1, 2), e(1, 2), e(1, 2)));
    }

    #[test]
    fn the_kernel_is_the_parallel_step_with_a_deterministic_bulk() {
        // By hand, L = 2, alpha = 1/3, beta = 1/2, p = 1 (every bond decided on the
        // configuration before the step, DESIGN.md 2.8; bit i - 1 = site i; `hops` counts
        // exits): empty -> site 1 filled 1/3, stays 2/3; site 1 only -> hops to site 2
        // surely; site 2 only -> entry (1/3) and exit (1/2) independently (
        // exit only 1/3, entry only 1/6, both 1/6, neither 1/3); both sites full -> exit
        // 1/2, else stays.
        let r = OpenRates {
            alpha: q(1, 3),
            beta: q(1, 2),
            p: q(1, 1),
        };
        // (next configuration, exits, probability)
        type Outcome = (u32, u32, Rational);
        let expected: [(u32, Vec<Outcome>); 4] = [
            (0b00, vec![(0b00, 0, q(2, 3)), (0b01, 0, q(1, 3))]),
            (0b01, vec![(0b10, 0, q(1, 1))]),
            (
                0b10,
                vec![
                    (0b00, 1, q(1, 3)),
                    (0b01, 1, q(1, 6)),
                    (0b10, 0, q(1, 3)),
                    (0b11, 0, q(1, 6)),
                ],
            ),
            (0b11, vec![(0b01, 1, q(1, 2)), (0b11, 0, q(1, 2))]),
        ];
        for (config, want) in expected {
            let mut got: Vec<Outcome> = Rule184::kernel(2, config, &r)
                .into_iter()
                .filter(|t| t.prob != 0)
                .map(|t| (t.next, t.hops, t.prob))
                .collect();
            got.sort();
            assert_eq!(got, want, "from {config:02b}");
        }
    }
}
