//! Sublattice-parallel update on an open chain (`L` even): the first half step updates
//! the even bonds (entry 0, then 2, 4, ..., `L-2`, exit `L`) at once, the second half
//! step the odd bonds (1, 3, ..., `L-1`); the bonds of a half step are site-disjoint, so
//! "at once" and "one after another" agree. A time step is both halves; the current
//! counts exits per full step and profiles are taken before the even half step.
//!
//! # Limit law
//! The current is the ordered rules' ([`crate::models::backward_ordered::open`]): the
//! exact chain gives the *same* `J_L` as backward- and forward-ordered at every even `L`
//! tried (`tests/open_exact.rs`), in line with Rajewsky, Schadschneider, Schreckenberg
//! (J. Phys. A 29 (1996) L305), who show the sublattice-parallel and sequential matrix
//! algebras identical (Hinrichsen, J. Phys. A 29 (1996) 3659, solved this chain; its
//! equations were not available here, so the values below are stated as checked here).
//! With `s = sqrt(1 - p)`, `alpha_c = beta_c = 1 - s`:
//! - LD: `J = alpha (p - alpha) / (p (1 - alpha))`; HD the same in `beta`;
//!   MC `J = p / (1 + s)^2`, the maximum of the sublattice ring law.
//! - Densities: the bulk is two sublattices. Measured before the even half step, the odd
//!   sites carry the forward-ordered bulk density and the even sites the backward-ordered
//!   one (exact chain, `tests/open_limits.rs`); the shipped bulk density is their mean:
//!   LD `alpha (2 - p - alpha) / (2 p (1 - alpha))`, HD its particle-hole mirror in
//!   `beta` (the chain is self-mirror: bond `b` becomes `L - b`, even stays even), MC
//!   `1/2`. The mean is the density at which the sublattice ring law carries `J`.

use super::SublatticeParallel;
use crate::calibration::Density;
use crate::error::Error;
#[cfg(feature = "mpfr")]
use crate::kernel::Transition;
#[cfg(feature = "mpfr")]
use crate::lattice::open::{sequential_kernel, OpenRates};
use crate::lattice::open::{OpenChain, OpenCoins};
use crate::models::backward_ordered::open::{backward_mc, ordered_boundary_current};
use crate::models::open_law::OpenLaw;
use crate::models::parallel::Parallel;
use crate::scalar::Real;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// The bonds of one step in order: the even ones, then the odd ones.
fn order(l: usize) -> impl Iterator<Item = usize> {
    (0..=l).step_by(2).chain((1..l).step_by(2))
}

impl OpenLaw for SublatticeParallel {
    const HAS_LIMIT: bool = true;

    /// The backward-ordered recursion
    /// ([`crate::models::backward_ordered::open::ordered_current_exact`]) at even `L`:
    /// the sublattice-parallel current equals the backward-ordered one (the algebras are
    /// the same, Rajewsky, Schadschneider, Schreckenberg, J. Phys. A 29 (1996) L305);
    /// checked against this rule's exact chain at every even `L <= 10`.
    #[cfg(feature = "mpfr")]
    fn closed_form_current(l: u64, rates: &OpenRates) -> Option<Rational> {
        crate::models::backward_ordered::open::ordered_current_exact(l, rates).ok()
    }
    const CLOSED_FORM_MAX_L: u64 = crate::models::backward_ordered::open::ORDERED_EXACT_MAX_L;

    fn check_open(l: u64) -> Result<(), Error> {
        if l % 2 == 1 {
            return Err(Error::BadRing {
                reason: format!("sublattice-parallel needs an even number of sites; L = {l}"),
            });
        }
        Ok(())
    }
    #[cfg(feature = "mpfr")]
    fn kernel(l: u32, config: u32, rates: &OpenRates) -> Vec<Transition> {
        sequential_kernel(config, l, order(l as usize).map(|b| b as u32), rates).into_transitions()
    }
    fn step<R: Rng + ?Sized>(chain: &mut OpenChain, coins: &OpenCoins, rng: &mut R) -> u64 {
        let mut exits = 0;
        for b in order(chain.len()) {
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
    /// The bulk density is the mean of the two sublattices (module docs); HD is the
    /// default mirror.
    fn low_density<T: Real>(alpha: &T, p: &T) -> Option<(T, Density<T>)> {
        let one = p.one_like();
        let two = p.int(2);
        let den = two.clone() * p * &(one.clone() - alpha);
        // 2 - p - alpha as (1 - alpha) + (1 - p): both exact in floating point where it
        // matters (p -> 1 with alpha -> alpha_c -> 1), where (2 - p) - alpha cancels
        // (measured: 5.5e7 ulp in plain f64, docs/accuracy-open.md).
        let r = alpha.clone() * &((one.clone() - alpha) + &(one.clone() - p)) / &den;
        let h = (p.clone() - alpha) * &(two - alpha) / &den;
        Some((ordered_boundary_current(alpha, p), Density { r, h }))
    }
    fn maximal_current<T: Real>(p: &T) -> Option<(T, Density<T>)> {
        let (j, _) = backward_mc(p);
        let half = p.one_like() / &p.int(2);
        Some((
            j,
            Density {
                r: half.clone(),
                h: half,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(feature = "mpfr")]
    use crate::scalar::Exact;

    #[cfg(feature = "mpfr")]
    fn q(n: i64, d: i64) -> Rational {
        Rational::from((n, d))
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn the_closed_form_current_is_the_exact_sublattice_chain_on_tiny_chains() {
        // References: the stationary law of the sublattice order (bonds 0, 2, ..., L, then
        // 1, 3, ..., L - 1, each on the current configuration; this module's doc) on the
        // 2^L configurations, solved with Python's `fractions` in a transcription of the
        // rule written for this test (not the crate's kernel or recursion), alpha = 1/3,
        // beta = 1/2, p = 1/2: J_2 = 2/9, J_4 = 43/213 (the backward order's transcription
        // gives the same two values, as the module doc claims).
        let r = OpenRates {
            alpha: q(1, 3),
            beta: q(1, 2),
            p: q(1, 2),
        };
        for (l, want) in [(2, q(2, 9)), (4, q(43, 213))] {
            let got = SublatticeParallel::closed_form_current(l, &r);
            assert_eq!(got, Some(want), "L = {l}");
        }
    }

    #[test]
    fn odd_chains_are_refused_naming_the_length() {
        // The module doc: the rule needs L even (the half steps pair the sites).
        for l in [1, 3, 11] {
            let err = SublatticeParallel::check_open(l).unwrap_err().to_string();
            assert!(err.contains(&format!("L = {l}")), "{err}");
        }
        for l in [2, 4, 12] {
            assert!(SublatticeParallel::check_open(l).is_ok(), "L = {l}");
        }
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn the_phase_values_are_the_documented_formulas() {
        // This module's doc, by hand at p = 3/4 (s = sqrt(1/4) = 1/2, exact): LD at
        // alpha = 1/5: J = alpha (p - alpha) / (p (1 - alpha)) = 11/60, bulk
        // alpha (2 - p - alpha) / (2 p (1 - alpha)) = 7/40 (holes 33/40); MC: J = 1/3 at
        // bulk 1/2; alpha_c = 1/2.
        let e = |n, d| Exact::new(q(n, d));
        let (p, fifth) = (e(3, 4), e(1, 5));
        let (j, d) = SublatticeParallel::low_density(&fifth, &p).unwrap();
        assert_eq!((j, d.r, d.h), (e(11, 60), e(7, 40), e(33, 40)));
        let (j, d) = SublatticeParallel::maximal_current(&p).unwrap();
        assert_eq!((j, d.r, d.h), (e(1, 3), e(1, 2), e(1, 2)));
        assert_eq!(SublatticeParallel::critical_rate(&p), Some(e(1, 2)));
        assert_eq!(SublatticeParallel::entry_limited(&fifth, &p), Some(true));
        assert_eq!(SublatticeParallel::entry_limited(&e(1, 2), &p), Some(false));
    }
}
