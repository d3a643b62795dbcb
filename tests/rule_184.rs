//! Rule 184 (DESIGN.md 2.4): from any start, after at most `min(N, L-N) - 1` steps every
//! step moves exactly `min(N, L-N)` particles, and the hops per step never decrease
//! during the transient. Exhaustive over every configuration for L <= 16.

use asep_oracle::lattice::{replica_rng, Coin, Ring};
use asep_oracle::models::RingRule;

/// One rule-184 step on a bit mask of `l` cells (bit i = cell i): a particle hops iff
/// the cell ahead is empty. Returns (next, hops).
fn step_bits(c: u32, l: u32) -> (u32, u32) {
    let mask = if l == 32 { u32::MAX } else { (1 << l) - 1 };
    let ahead = ((c >> 1) | (c << (l - 1))) & mask; // bit i = cell i+1
    let movers = c & !ahead;
    let moved = ((movers << 1) | (movers >> (l - 1))) & mask;
    ((c & !movers) | moved, movers.count_ones())
}

#[test]
fn bit_step_is_the_lattice_step() {
    let coin = Coin::new(1.0).unwrap();
    let mut rng = replica_rng(0);
    for l in 2..=10u32 {
        for c in 0..(1u32 << l) {
            let mut ring = Ring::from_bits(l, c as u64).unwrap();
            let hops = RingRule::Rule184.step(&mut ring, &coin, &mut rng);
            assert_eq!(
                (ring.to_bits().unwrap() as u32, hops as u32),
                step_bits(c, l),
                "L={l} c={c:b}"
            );
        }
    }
}

#[test]
fn transient_lasts_at_most_min_minus_one_steps_exhaustively_to_l16() {
    for l in 2..=16u32 {
        let mut longest = 0;
        // The longest transient among the starts with n particles.
        let mut longest_by_n = vec![0u32; l as usize + 1];
        for c in 0..(1u32 << l) {
            let n = c.count_ones();
            let target = n.min(l - n);
            let mut cfg = c;
            let mut last = 0;
            let mut transient = 0;
            // Run the bound plus L more steps (the flow must then hold at every step).
            let bound = target.saturating_sub(1);
            for t in 0..bound + l {
                let (next, hops) = step_bits(cfg, l);
                assert!(
                    hops >= last,
                    "L={l} start={c:b}: hops fell from {last} to {hops} at step {t}"
                );
                if hops < target {
                    transient = t + 1;
                }
                if t >= bound {
                    assert_eq!(hops, target, "L={l} start={c:b} step {t}");
                }
                last = hops;
                cfg = next;
            }
            longest = longest.max(transient);
            longest_by_n[n as usize] = longest_by_n[n as usize].max(transient);
        }
        // The longest transient on the ring is floor(L/2) - 1 (DESIGN.md 2.4).
        assert_eq!(longest, (l / 2).saturating_sub(1), "L={l}");
        // The burn-ins the rule reports (the reference lattice's after its uniform start,
        // and a simulator's from a uniform start) are this brute-force longest transient
        // for every N: enough that every counted step moves min(N, L-N) particles, and
        // no step more (the bound min(N, L-N) - 1 is attained at every N, 0 < N < L).
        for n in 0..=l {
            let longest = u64::from(longest_by_n[n as usize]);
            let (l, n) = (u64::from(l), u64::from(n));
            assert_eq!(
                RingRule::Rule184.burn_in(l, n).unwrap(),
                longest,
                "L={l} N={n}"
            );
            assert_eq!(
                RingRule::Rule184.uniform_start_burn_in(l, n).unwrap(),
                longest,
                "L={l} N={n}"
            );
        }
    }
}
