//! Open-chain primitives shared by every rule (DESIGN.md section 2.8): the chain of sites
//! `1..L` with an entry reservoir before site 1 (rate `alpha`) and an exit after site `L`
//! (rate `beta`), its coins, one bond update, and the exact one-bond kernel on bit masks.
//!
//! # Bonds
//! Bond `0` is the entry (a particle enters site 1 if it is empty, with probability
//! `alpha`), bond `i` (`1 <= i < L`) is the hop `i -> i+1` (site `i` occupied, `i+1`
//! empty, probability `p`), bond `L` is the exit (site `L` occupied, probability `beta`).
//! Each rule's room (`src/models/<rule>/open.rs`) says in which order, or all at once, the
//! bonds act in one time step.
//!
//! # Storage
//! [`OpenChain::cells`]`[i - 1]` is the occupation (0 or 1) of site `i`; bit masks of small
//! chains use bit `i - 1` for site `i`.
//!
//! # Random numbers
//! As on the ring ([`crate::lattice`]): [`Coin`] for every Bernoulli decision,
//! [`uniform_below`] for the bond of a random-sequential elementary update, and
//! [`crate::lattice::replica_rng`]`(`[`crate::lattice::replica_seed`]`(S, i))` for
//! replica `i` of master seed `S`.

use crate::error::Error;
use crate::lattice::{uniform_below, Coin};
use rand::Rng;

/// The largest open chain the lattice accepts.
pub const MAX_SITES: u64 = u32::MAX as u64;

/// The three coins of an open chain: entry `alpha`, exit `beta`, bulk hop `p`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpenCoins {
    /// Entry probability.
    pub alpha: Coin,
    /// Exit probability.
    pub beta: Coin,
    /// Bulk hop probability.
    pub p: Coin,
}

impl OpenCoins {
    /// The coins of exact rates, each the nearest `f64` ([`Coin::from_exact_named`]: a
    /// rate that rounds to 0 is refused, naming it exactly).
    ///
    /// # Errors
    /// As [`Coin::from_exact_named`].
    #[cfg(feature = "mpfr")]
    pub fn from_exact(
        alpha: &rug::Rational,
        beta: &rug::Rational,
        p: &rug::Rational,
    ) -> Result<OpenCoins, Error> {
        Ok(OpenCoins {
            alpha: Coin::from_exact_named("alpha", alpha)?,
            beta: Coin::from_exact_named("beta", beta)?,
            p: Coin::from_exact_named("p", p)?,
        })
    }

    /// The coins of `(alpha, beta, p)`, each in (0, 1].
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the value outside (0, 1].
    pub fn new(alpha: f64, beta: f64, p: f64) -> Result<OpenCoins, Error> {
        let named =
            |what: &str, x: f64| Coin::new(x).map_err(|_| Error::out_of_range(what, x, "(0, 1]"));
        Ok(OpenCoins {
            alpha: named("alpha", alpha)?,
            beta: named("beta", beta)?,
            p: named("p", p)?,
        })
    }
}

/// An open chain of `L` sites.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OpenChain {
    /// `cells[i - 1]`: occupation of site `i` (0 or 1).
    pub cells: Vec<u8>,
}

/// Checks an open chain length: `1 <= L <= MAX_SITES`.
///
/// # Errors
/// [`Error::BadRing`] naming `L`.
pub fn check_chain_length(l: u64) -> Result<(), Error> {
    if l == 0 {
        return Err(Error::BadRing {
            reason: "L = 0: an open chain needs at least one site".into(),
        });
    }
    if l > MAX_SITES {
        return Err(Error::BadRing {
            reason: format!("L = {l} exceeds the open lattice's limit {MAX_SITES}"),
        });
    }
    Ok(())
}

impl OpenChain {
    /// The empty chain of `l` sites.
    ///
    /// # Errors
    /// As [`check_chain_length`].
    pub fn empty(l: u64) -> Result<OpenChain, Error> {
        check_chain_length(l)?;
        Ok(OpenChain {
            cells: vec![0; l as usize],
        })
    }

    /// The chain with site `i` occupied when bit `i - 1` of `config` is set, `1 <= l <= 64`.
    ///
    /// # Errors
    /// [`Error::BadRing`] for `l` outside `1..=64` or a set bit at or above `l`.
    pub fn from_bits(l: u32, config: u64) -> Result<OpenChain, Error> {
        if !(1..=64).contains(&l) {
            return Err(Error::BadRing {
                reason: format!("from_bits: L = {l} is outside 1..=64"),
            });
        }
        if l < 64 && config >> l != 0 {
            return Err(Error::BadRing {
                reason: format!(
                    "from_bits: config = {config:#b} has a particle beyond L = {l} sites"
                ),
            });
        }
        Ok(OpenChain {
            cells: (0..l).map(|i| ((config >> i) & 1) as u8).collect(),
        })
    }

    /// The configuration as bits (bit `i - 1` = site `i`).
    ///
    /// # Errors
    /// [`Error::BadRing`] for a chain of more than 64 sites.
    pub fn to_bits(&self) -> Result<u64, Error> {
        if self.cells.len() > 64 {
            return Err(Error::BadRing {
                reason: format!(
                    "to_bits: L = {} sites do not fit in 64 bits",
                    self.cells.len()
                ),
            });
        }
        Ok(self
            .cells
            .iter()
            .enumerate()
            .map(|(i, &c)| u64::from(c) << i)
            .sum())
    }

    /// `L`.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Never `true` ([`OpenChain::empty`] refuses `L = 0`).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Particles on the chain.
    pub fn particles(&self) -> usize {
        self.cells.iter().map(|&c| c as usize).sum()
    }

    /// One update of bond `b` (`0 ..= L`, see the module docs) on the current
    /// configuration; returns 1 when a particle left the chain (bond `L`), else 0.
    #[inline]
    pub fn bond<R: Rng + ?Sized>(&mut self, b: usize, coins: &OpenCoins, rng: &mut R) -> u64 {
        let l = self.cells.len();
        if b == 0 {
            if self.cells[0] == 0 && coins.alpha.toss(rng) {
                self.cells[0] = 1;
            }
            0
        } else if b == l {
            if self.cells[l - 1] == 1 && coins.beta.toss(rng) {
                self.cells[l - 1] = 0;
                return 1;
            }
            0
        } else {
            if self.cells[b - 1] == 1 && self.cells[b] == 0 && coins.p.toss(rng) {
                self.cells[b - 1] = 0;
                self.cells[b] = 1;
            }
            0
        }
    }

    /// One random-sequential elementary update: a bond drawn uniformly from `0 ..= L`,
    /// then [`OpenChain::bond`]. Returns the exits (0 or 1).
    #[inline]
    pub fn elementary_update<R: Rng + ?Sized>(&mut self, coins: &OpenCoins, rng: &mut R) -> u64 {
        let b = uniform_below(rng, self.cells.len() as u64 + 1) as usize;
        self.bond(b, coins, rng)
    }

    /// Every bond of the chain at once, each decided on the configuration at the start
    /// of the step (the parallel rule); the coins are tossed from the exit down to the
    /// entry. Returns the exits (0 or 1).
    #[inline]
    pub fn parallel_bonds<R: Rng + ?Sized>(&mut self, coins: &OpenCoins, rng: &mut R) -> u64 {
        let l = self.cells.len();
        let mut exits = 0;
        // `ahead`: was the site after the current bond occupied at the start of the step?
        let mut ahead = self.cells[l - 1] == 1;
        if ahead && coins.beta.toss(rng) {
            self.cells[l - 1] = 0;
            exits = 1;
        }
        for i in (1..l).rev() {
            // Bond i: site i -> i+1. Site i has not been touched yet this step.
            let here = self.cells[i - 1] == 1;
            if here && !ahead && coins.p.toss(rng) {
                self.cells[i - 1] = 0;
                self.cells[i] = 1;
            }
            ahead = here;
        }
        if !ahead && coins.alpha.toss(rng) {
            self.cells[0] = 1;
        }
        exits
    }
}

#[cfg(feature = "mpfr")]
pub use exact::*;

#[cfg(feature = "mpfr")]
mod exact {
    use crate::kernel::{occupied, Outcomes};
    use rug::Rational;

    /// The exact rates of an open chain.
    #[derive(Clone, Debug, PartialEq, Eq)]
    pub struct OpenRates {
        /// Entry probability, in (0, 1].
        pub alpha: Rational,
        /// Exit probability, in (0, 1].
        pub beta: Rational,
        /// Bulk hop probability, in (0, 1].
        pub p: Rational,
    }

    impl OpenRates {
        /// The rates from any exact form a user has ([`crate::parse::ExactInput`]:
        /// `(num, den)`, an exact decimal `&str`, an `f64` at its exact binary value, a
        /// `Rational`), so that no `rug` of their own is needed. The ranges are checked
        /// with the chain ([`crate::open::check`], `OpenPoint::new`).
        ///
        /// # Errors
        /// [`crate::Error::Parse`] naming the rate and the value as given.
        pub fn new(
            alpha: impl crate::parse::ExactInput,
            beta: impl crate::parse::ExactInput,
            p: impl crate::parse::ExactInput,
        ) -> Result<OpenRates, crate::Error> {
            Ok(OpenRates {
                alpha: alpha.to_exact("alpha")?,
                beta: beta.to_exact("beta")?,
                p: p.to_exact("p")?,
            })
        }
    }

    /// One update of bond `b` of a chain of `l` sites applied to every outcome of `from`
    /// (the `hops` of an outcome count exits). Bit `i - 1` is site `i`.
    pub fn bond_kernel(from: &Outcomes, l: u32, b: u32, r: &OpenRates) -> Outcomes {
        let mut out = Outcomes::default();
        for (c, exits, q) in from.iter() {
            bond_into(&mut out, c, exits, q, l, b, r);
        }
        out
    }

    fn bond_into(
        out: &mut Outcomes,
        c: u32,
        exits: u32,
        q: &Rational,
        l: u32,
        b: u32,
        r: &OpenRates,
    ) {
        let (fires, next, add) = if b == 0 {
            (!occupied(c, 0), c | 1, 0)
        } else if b == l {
            (occupied(c, l - 1), c & !(1 << (l - 1)), 1)
        } else {
            (
                occupied(c, b - 1) && !occupied(c, b),
                (c & !(1 << (b - 1))) | (1 << b),
                0,
            )
        };
        if !fires {
            out.add(c, exits, q.clone());
            return;
        }
        let rate = if b == 0 {
            &r.alpha
        } else if b == l {
            &r.beta
        } else {
            &r.p
        };
        out.add(next, exits + add, Rational::from(q * rate));
        out.add(c, exits, q * (Rational::from(1) - rate));
    }

    /// The bonds in `order` applied one after another to `config`, each on the current
    /// configuration.
    pub fn sequential_kernel(
        config: u32,
        l: u32,
        order: impl IntoIterator<Item = u32>,
        r: &OpenRates,
    ) -> Outcomes {
        let mut o = Outcomes::start(config);
        for b in order {
            o = bond_kernel(&o, l, b, r);
        }
        o
    }

    /// Every bond that can fire in `config` fired independently at once (the parallel
    /// rule). The bonds that can fire are site-disjoint, so applying just those one
    /// after another is the simultaneous update.
    pub fn parallel_kernel(config: u32, l: u32, r: &OpenRates) -> Outcomes {
        let can_fire = |b: u32| {
            if b == 0 {
                !occupied(config, 0)
            } else if b == l {
                occupied(config, l - 1)
            } else {
                occupied(config, b - 1) && !occupied(config, b)
            }
        };
        let active: Vec<u32> = (0..=l).filter(|&b| can_fire(b)).collect();
        sequential_kernel(config, l, active, r)
    }

    /// A random-sequential elementary update: bond `b` drawn uniformly from `0 ..= l`.
    pub fn elementary_kernel(config: u32, l: u32, r: &OpenRates) -> Outcomes {
        let pick = Rational::from((1, l + 1));
        let mut out = Outcomes::default();
        for b in 0..=l {
            for (c, e, q) in bond_kernel(&Outcomes::start(config), l, b, r).iter() {
                out.add(c, e, Rational::from(q * &pick));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::replica_rng;

    #[test]
    fn parallel_bonds_use_the_start_of_the_step() {
        // p = alpha = beta = 1: 1 1 0 1 -> the particle at 2 hops, 4 exits, nothing
        // enters site 1 (occupied at the start), site 1 does not follow into 2.
        let coins = OpenCoins::new(1.0, 1.0, 1.0).unwrap();
        let mut c = OpenChain::from_bits(4, 0b1011).unwrap();
        let exits = c.parallel_bonds(&coins, &mut replica_rng(1));
        assert_eq!(exits, 1);
        assert_eq!(c.to_bits().unwrap(), 0b0101);
    }

    #[test]
    fn bad_rates_are_named() {
        let e = OpenCoins::new(0.5, 0.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("beta"), "{e}");
        assert!(OpenChain::empty(0).is_err());
    }

    #[test]
    fn chain_lengths_and_bit_forms_hold_at_their_edges() {
        // 1 <= L <= MAX_SITES (= 2^32 - 1), each refusal naming L.
        assert!(check_chain_length(1).is_ok());
        assert!(check_chain_length(MAX_SITES).is_ok());
        let e = check_chain_length(MAX_SITES + 1).unwrap_err().to_string();
        assert!(e.contains("L = 4294967296 exceeds"), "{e}");
        // The bit form covers 1..=64 sites: all 64 sites full and back.
        let full = OpenChain::from_bits(64, u64::MAX).unwrap();
        assert_eq!((full.len(), full.particles()), (64, 64));
        assert!(!full.is_empty());
        assert_eq!(full.to_bits().unwrap(), u64::MAX);
        let one = OpenChain::from_bits(1, 1).unwrap();
        assert_eq!(
            (one.len(), one.particles(), one.to_bits().unwrap()),
            (1, 1, 1)
        );
        // A particle beyond the last site, and lengths outside 1..=64, are refused.
        let e = OpenChain::from_bits(3, 0b1000).unwrap_err().to_string();
        assert!(
            e.contains("config = 0b1000 has a particle beyond L = 3"),
            "{e}"
        );
        assert!(OpenChain::from_bits(3, 0b111).is_ok());
        for l in [0, 65] {
            let e = OpenChain::from_bits(l, 0).unwrap_err().to_string();
            assert!(e.contains(&format!("L = {l} is outside 1..=64")), "{e}");
        }
        // 64 sites fit in the bit form, 65 do not.
        assert_eq!(OpenChain::empty(64).unwrap().to_bits().unwrap(), 0);
        let e = OpenChain::empty(65)
            .unwrap()
            .to_bits()
            .unwrap_err()
            .to_string();
        assert!(e.contains("L = 65 sites do not fit"), "{e}");
    }
}
