//! Forward-ordered update on an open chain: in one step the entry first, then the bonds
//! `1, ..., L-1`, then the exit, each on the current configuration (so a particle can
//! enter, cross many bonds and leave in one step). The literal forward site sweep from
//! site 1 up to site `L` is the same rule (`forward-sweep` is accepted as an alias).
//!
//! # Limit law
//! The particle-hole mirror of the backward-ordered chain
//! ([`crate::models::backward_ordered::open`]): with `sigma_i = 1 - tau_{L+1-i}`, bond `b`
//! becomes bond `L - b`, the forward order becomes the backward order, and the entry
//! `alpha` becomes the exit. So `J_F(alpha, beta) = J_B(beta, alpha)` and
//! `rho_F(alpha, beta) = 1 - rho_B(beta, alpha)` (checked exactly on the exact chain,
//! profiles included, in `tests/open_exact.rs`). With `s = sqrt(1 - p)`,
//! `alpha_c = beta_c = 1 - s`:
//! - LD: `J = alpha (p - alpha) / (p (1 - alpha))`, bulk density
//!   `alpha (1 - p) / (p (1 - alpha))` (at `p = 1` an entering particle crosses the
//!   whole chain in its step: bulk density 0);
//! - HD: `J = beta (p - beta) / (p (1 - beta))`, bulk density `(p - beta) / p`;
//! - MC: `J = p / (1 + s)^2`, bulk density `s / (1 + s)`, the forward ring's maximising
//!   density ([`crate::models::forward_ordered`]).
//!
//! Checked against the exact open chain in `tests/open_limits.rs`.

use super::ForwardOrdered;
use crate::calibration::Density;
#[cfg(feature = "mpfr")]
use crate::kernel::Transition;
#[cfg(feature = "mpfr")]
use crate::lattice::open::{sequential_kernel, OpenRates};
use crate::lattice::open::{OpenChain, OpenCoins};
use crate::models::backward_ordered::open::{
    backward_hd_density, backward_ld_density, backward_mc, ordered_boundary_current,
};
use crate::models::open_law::OpenLaw;
use crate::models::parallel::Parallel;
use crate::scalar::Real;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// Particles and holes exchanged.
fn mirror<T>(d: Density<T>) -> Density<T> {
    Density { r: d.h, h: d.r }
}

impl OpenLaw for ForwardOrdered {
    /// The backward-ordered recursion
    /// ([`crate::models::backward_ordered::open::ordered_current_exact`]): the mirror
    /// gives `J_F(alpha, beta) = J_B(beta, alpha)`, and `J_B` is symmetric in
    /// `alpha <-> beta`; checked against this rule's exact chain.
    #[cfg(feature = "mpfr")]
    fn closed_form_current(l: u64, rates: &OpenRates) -> Option<Rational> {
        crate::models::backward_ordered::open::ordered_current_exact(l, rates).ok()
    }
    const CLOSED_FORM_MAX_L: u64 = crate::models::backward_ordered::open::ORDERED_EXACT_MAX_L;
    const PROFILE_MAX_L: u64 = crate::models::backward_ordered::open::ORDERED_PROFILE_MAX_L;
    /// The mirror of the backward-ordered profile
    /// ([`crate::models::backward_ordered::open::ordered_profile_exact`]):
    /// `rho_F,i(alpha, beta) = 1 - rho_B,L+1-i(beta, alpha)`; checked against this rule's
    /// exact chain.
    #[cfg(feature = "mpfr")]
    fn closed_form_profile(l: u64, rates: &OpenRates) -> Option<Vec<Rational>> {
        let swapped = OpenRates {
            alpha: rates.beta.clone(),
            beta: rates.alpha.clone(),
            p: rates.p.clone(),
        };
        let back =
            crate::models::backward_ordered::open::ordered_profile_exact(l, &swapped).ok()?;
        Some(
            back.into_iter()
                .rev()
                .map(|x| Rational::from(1) - x)
                .collect(),
        )
    }
    const HAS_LIMIT: bool = true;

    #[cfg(feature = "mpfr")]
    fn kernel(l: u32, config: u32, rates: &OpenRates) -> Vec<Transition> {
        sequential_kernel(config, l, 0..=l, rates).into_transitions()
    }
    fn step<R: Rng + ?Sized>(chain: &mut OpenChain, coins: &OpenCoins, rng: &mut R) -> u64 {
        let mut exits = 0;
        for b in 0..=chain.len() {
            exits += chain.bond(b, coins, rng);
        }
        exits
    }
    /// `alpha_c = 1 - sqrt(1 - p)`.
    fn critical_rate<T: Real>(p: &T) -> Option<T> {
        Parallel::critical_rate(p)
    }
    /// `(1 - alpha)^2 > 1 - p`.
    fn entry_limited<T: Real>(alpha: &T, p: &T) -> Option<bool> {
        Parallel::entry_limited(alpha, p)
    }
    /// The mirror of the backward-ordered HD phase at exit rate `alpha`.
    fn low_density<T: Real>(alpha: &T, p: &T) -> Option<(T, Density<T>)> {
        Some((
            ordered_boundary_current(alpha, p),
            mirror(backward_hd_density(alpha, p)),
        ))
    }
    /// The mirror of the backward-ordered LD phase at entry rate `beta`.
    fn high_density<T: Real>(beta: &T, p: &T) -> Option<(T, Density<T>)> {
        Some((
            ordered_boundary_current(beta, p),
            mirror(backward_ld_density(beta, p)),
        ))
    }
    fn maximal_current<T: Real>(p: &T) -> Option<(T, Density<T>)> {
        let (j, d) = backward_mc(p);
        Some((j, mirror(d)))
    }
}

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::*;
    use crate::scalar::Exact;

    fn q(n: i64, d: i64) -> Rational {
        Rational::from((n, d))
    }

    fn rates(alpha: Rational, beta: Rational, p: Rational) -> OpenRates {
        OpenRates { alpha, beta, p }
    }

    #[test]
    fn closed_forms_are_the_exact_forward_chain_on_tiny_chains() {
        // References: the stationary law of the forward order (entry, bonds 1..L-1, exit,
        // each on the current configuration; this module's doc, DESIGN.md 2.8) on the 2^L
        // configurations, solved with Python's `fractions` in a transcription of the rule
        // written for this test (not the crate's kernel or recursion). L = 1 also by hand:
        // rho_1 = alpha (1 - beta) / (beta + alpha (1 - beta)) and
        // J = beta ((1 - rho_1) alpha + rho_1): 1/4 and 1/4 at (alpha, beta) = (1/3, 1/2),
        // 1/2 and 1/4 at (1/2, 1/3). p = 1/2. The profiles are not mirror images of each
        // other (the rule is not particle-hole symmetric), so the mirror's reversal and
        // complement are both pinned.
        let cases: [(u64, Rational, Rational, Rational, Vec<Rational>); 6] = [
            (1, q(1, 3), q(1, 2), q(1, 4), vec![q(1, 4)]),
            (1, q(1, 2), q(1, 3), q(1, 4), vec![q(1, 2)]),
            (2, q(1, 3), q(1, 2), q(2, 9), vec![q(1, 3), q(2, 9)]),
            (2, q(1, 2), q(1, 3), q(2, 9), vec![q(5, 9), q(4, 9)]),
            (
                3,
                q(1, 3),
                q(1, 2),
                q(9, 43),
                vec![q(16, 43), q(13, 43), q(9, 43)],
            ),
            (
                3,
                q(1, 2),
                q(1, 3),
                q(9, 43),
                vec![q(25, 43), q(21, 43), q(18, 43)],
            ),
        ];
        for (l, alpha, beta, current, profile) in cases {
            let r = rates(alpha, beta, q(1, 2));
            let at = format!("L = {l}, {r:?}");
            assert_eq!(
                ForwardOrdered::closed_form_current(l, &r),
                Some(current),
                "{at}"
            );
            assert_eq!(
                ForwardOrdered::closed_form_profile(l, &r),
                Some(profile),
                "{at}"
            );
        }
    }

    #[test]
    fn the_phase_values_are_the_documented_formulas() {
        // This module's doc (DESIGN.md 2.8), by hand at p = 3/4 (s = sqrt(1/4) = 1/2,
        // exact): LD at alpha = 1/5: J = alpha (p - alpha) / (p (1 - alpha)) = 11/60, bulk
        // alpha (1 - p) / (p (1 - alpha)) = 1/12; HD at beta = 1/5: J = 11/60, bulk
        // (p - beta) / p = 11/15; MC: J = p / (1 + s)^2 = 1/3, bulk s / (1 + s) = 1/3;
        // alpha_c = 1 - s = 1/2, and LD iff (1 - alpha)^2 > 1 - p (alpha = 1/2 is not).
        let e = |n, d| Exact::new(q(n, d));
        let (p, fifth) = (e(3, 4), e(1, 5));
        let (j, d) = ForwardOrdered::low_density(&fifth, &p).unwrap();
        assert_eq!((j, d.r, d.h), (e(11, 60), e(1, 12), e(11, 12)));
        let (j, d) = ForwardOrdered::high_density(&fifth, &p).unwrap();
        assert_eq!((j, d.r, d.h), (e(11, 60), e(11, 15), e(4, 15)));
        let (j, d) = ForwardOrdered::maximal_current(&p).unwrap();
        assert_eq!((j, d.r, d.h), (e(1, 3), e(1, 3), e(2, 3)));
        assert_eq!(ForwardOrdered::critical_rate(&p), Some(e(1, 2)));
        assert_eq!(ForwardOrdered::entry_limited(&fifth, &p), Some(true));
        assert_eq!(ForwardOrdered::entry_limited(&e(1, 2), &p), Some(false));
    }
}
