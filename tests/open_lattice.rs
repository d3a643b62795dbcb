//! The open reference lattice: value stability (pinned outputs of the portable seeded
//! generator) and the documented seed rule.

// The open-chain modules are built with the `mpfr` feature only.
#![cfg(feature = "mpfr")]

use asep_oracle::lattice::open::{OpenChain, OpenCoins};
use asep_oracle::lattice::{replica_rng, replica_seed};
use asep_oracle::models::open_law::OpenRule;
use asep_oracle::open::lattice::{default_burn_in, run_indexed, run_replica};

/// Exits and final configuration of replica 0 and 1 of master seed 42 for every rule,
/// L = 12, alpha = 0.3, beta = 0.7, p = 0.9 (rule-184: 1), 1000 steps after the default
/// burn-in: evaluated once by this code and pinned (a change to a step, a coin or the
/// seed rule changes them).
#[test]
fn replicas_are_value_stable() {
    let mut got = Vec::new();
    for &rule in OpenRule::ALL {
        let p = if rule == OpenRule::Rule184 { 1.0 } else { 0.9 };
        let coins = OpenCoins::new(0.3, 0.7, p).unwrap();
        let mut chain = OpenChain::empty(12).unwrap();
        for i in 0..2 {
            let run = run_indexed(
                rule,
                &mut chain,
                &coins,
                1000,
                default_burn_in(12),
                42,
                i,
                true,
            );
            got.push(format!(
                "{rule} {i} {} {:03x} {}",
                run.exits,
                chain.to_bits().unwrap(),
                run.occupation.iter().sum::<u64>()
            ));
        }
    }
    let got = got.join("\n");
    println!("{got}");
    assert_eq!(got, PINNED);
}

const PINNED: &str = "\
random-sequential 0 180 a03 3434
random-sequential 1 208 1a8 3975
parallel 0 222 811 3208
parallel 1 235 e04 3426
rule-184 0 257 904 3302
rule-184 1 238 204 3019
backward-ordered 0 300 701 4433
backward-ordered 1 297 008 4286
forward-ordered 0 289 000 689
forward-ordered 1 272 000 721
sublattice-parallel 0 275 843 2323
sublattice-parallel 1 282 808 2362";

#[test]
fn the_seed_rule_is_the_rings() {
    let coins = OpenCoins::new(0.5, 0.5, 1.0).unwrap();
    let mut a = OpenChain::empty(8).unwrap();
    let mut b = OpenChain::empty(8).unwrap();
    let x = run_indexed(OpenRule::Parallel, &mut a, &coins, 500, 10, 7, 3, true);
    let y = run_replica(
        OpenRule::Parallel,
        &mut b,
        &coins,
        500,
        10,
        replica_seed(7, 3),
        true,
    );
    assert_eq!(x, y);
    assert_eq!(a, b);
    // The first coin of the parallel step on the empty chain is the entry's: the first
    // draw of replica_rng(seed) decides it (next_u64 < 2^63 for alpha = 1/2).
    let mut c = OpenChain::empty(8).unwrap();
    let seed = replica_seed(7, 3);
    let first = rand::Rng::next_u64(&mut replica_rng(seed));
    OpenRule::Parallel.step(&mut c, &coins, &mut replica_rng(seed));
    assert_eq!(c.cells[0] == 1, first < 1 << 63);
}
