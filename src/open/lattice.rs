//! The open reference lattice: independent replicas of an open chain run by each rule's
//! own step ([`crate::models::open_law::OpenLaw::step`]), with the ring's seed rules.
//!
//! # Conventions
//! - Replica `i` of master seed `S` uses [`replica_rng`]`(`[`replica_seed`]`(S, i))`; every
//!   Bernoulli decision is a [`crate::lattice::Coin`] toss.
//! - Start: the empty chain, then `burn_in` uncounted steps ([`default_burn_in`]: `10 L^2`,
//!   ten diffusive crossing times of the coexistence line's domain wall, the slowest
//!   relaxation of the open chain; off that line relaxation is faster).
//! - The current of a replica is exits / T over its `T` counted steps; the profile is
//!   sampled after each counted step (integer times; sublattice-parallel: before the
//!   even half step).

use crate::lattice::open::{OpenChain, OpenCoins};
use crate::lattice::{replica_rng, replica_seed};
use crate::models::open_law::OpenRule;

/// The default burn-in of an open replica: `10 L^2` steps.
pub fn default_burn_in(l: u64) -> u64 {
    10u64.saturating_mul(l.saturating_mul(l))
}

/// What one replica measured.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OpenRun {
    /// Exits during the counted steps.
    pub exits: u64,
    /// Counted steps `T`.
    pub steps: u64,
    /// `occupation[i - 1]`: the number of counted steps after which site `i` was
    /// occupied (empty when the profile was not asked for).
    pub occupation: Vec<u64>,
}

impl OpenRun {
    /// `exits / T`.
    pub fn current(&self) -> f64 {
        self.exits as f64 / self.steps as f64
    }
    /// `occupation / T` per site.
    pub fn profile(&self) -> Vec<f64> {
        self.occupation
            .iter()
            .map(|&k| k as f64 / self.steps as f64)
            .collect()
    }
}

/// One replica of the open reference lattice (module docs); `chain` is reused storage of
/// `L` sites and is emptied first.
pub fn run_replica(
    rule: OpenRule,
    chain: &mut OpenChain,
    coins: &OpenCoins,
    steps: u64,
    burn_in: u64,
    seed: u64,
    profile: bool,
) -> OpenRun {
    let mut rng = replica_rng(seed);
    chain.cells.iter_mut().for_each(|c| *c = 0);
    for _ in 0..burn_in {
        rule.step(chain, coins, &mut rng);
    }
    let mut occupation = if profile {
        vec![0u64; chain.len()]
    } else {
        Vec::new()
    };
    let mut exits = 0;
    for _ in 0..steps {
        exits += rule.step(chain, coins, &mut rng);
        if profile {
            for (o, &c) in occupation.iter_mut().zip(&chain.cells) {
                *o += c as u64;
            }
        }
    }
    OpenRun {
        exits,
        steps,
        occupation,
    }
}

/// Replica `index` of master seed `master` ([`run_replica`] with
/// `replica_seed(master, index)`).
#[allow(clippy::too_many_arguments)]
pub fn run_indexed(
    rule: OpenRule,
    chain: &mut OpenChain,
    coins: &OpenCoins,
    steps: u64,
    burn_in: u64,
    master: u64,
    index: u64,
    profile: bool,
) -> OpenRun {
    run_replica(
        rule,
        chain,
        coins,
        steps,
        burn_in,
        replica_seed(master, index),
        profile,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_deterministic_chain_carries_one_particle_every_second_step() {
        // Rule-184 at alpha = beta = p = 1 is deterministic: from the empty chain of 4
        // sites it settles (within 2 L steps) into the alternating pattern, which moves
        // one particle out every second step, so over 100 counted steps the current is
        // 50 / 100 and each site is full after half of them, whatever the seed.
        let coins = OpenCoins::new(1.0, 1.0, 1.0).unwrap();
        let mut chain = OpenChain::empty(4).unwrap();
        for seed in [1, 7] {
            let run = run_replica(OpenRule::Rule184, &mut chain, &coins, 100, 8, seed, true);
            assert_eq!((run.exits, run.steps), (50, 100));
            assert_eq!(run.current(), 0.5);
            assert_eq!(run.profile(), vec![0.5; 4]);
        }
    }
}
