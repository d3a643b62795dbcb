//! The reference lattice: invariants (proptest), value stability (insta), each rule's
//! step against its own exact kernel and each stationary sampler against the exact
//! measure (chi-square).
//!
//! Statistical tests: `ALPHA = 1e-6` per test and fixed seeds from `Pcg64Mcg` (through
//! [`replica_rng`]), so the verdicts are deterministic; with correct code each test
//! would fail for a fraction `ALPHA` of all seeds (the chi-square approximation holds
//! because every pooled cell has an expected count of at least `MIN_EXPECTED`).
#![cfg(feature = "mpfr")]

use asep_oracle::certify::{chi_square_test, MIN_EXPECTED};
use asep_oracle::lattice::{replica_rng, Coin, Ring};
use asep_oracle::models::random_sequential::elementary_update;
use asep_oracle::models::RingRule;
use asep_oracle::ring::configurations;
use proptest::prelude::*;
use rug::Rational;
use std::collections::BTreeMap;

/// The false-alarm rate of each chi-square test.
const ALPHA: f64 = 1e-6;
/// One-step transitions drawn per start configuration.
const STEP_SAMPLES: usize = 40_000;
/// Configurations drawn per sampler test.
const SAMPLER_SAMPLES: usize = 60_000;

/// The chi-square p-value of `observed` counts against `expected` probabilities
/// (the library's test, cells pooled below `MIN_EXPECTED`); an observed outcome with zero
/// exact probability fails at once.
fn chi_square_p_value<K: Ord + Clone + std::fmt::Debug>(
    observed: &BTreeMap<K, u64>,
    expected: &BTreeMap<K, f64>,
    total: u64,
) -> f64 {
    let c = chi_square_test(observed, expected, total, MIN_EXPECTED);
    assert!(
        c.impossible.is_none(),
        "outcome {:?} is impossible under the exact law",
        c.impossible
    );
    c.p_value
}

fn rat(p: f64) -> Rational {
    Rational::from_f64(p).unwrap()
}

fn cases() -> Vec<(RingRule, u32, u32, f64)> {
    let mut v = Vec::new();
    for &rule in RingRule::ALL {
        let p = if rule == RingRule::Rule184 { 1.0 } else { 0.75 };
        v.push((rule, 6, 3, p));
        // The smallest ring that moves: one particle on two cells (each rule's own
        // guards for tiny rings are on this path).
        v.push((rule, 2, 1, p));
        if rule != RingRule::SublatticeParallel {
            v.push((
                rule,
                7,
                5,
                if rule == RingRule::Rule184 { 1.0 } else { 0.5 },
            ));
        } else {
            v.push((rule, 8, 5, 0.5));
        }
    }
    v
}

#[test]
fn each_step_matches_its_exact_kernel() {
    for (case, (rule, l, n, p)) in cases().into_iter().enumerate() {
        let coin = Coin::new(p).unwrap();
        let pr = rat(p);
        for (which, &start) in configurations(l, n)
            .unwrap()
            .iter()
            .step_by(7)
            .take(3)
            .enumerate()
        {
            let kernel = rule.kernel(l, start, &pr);
            let expected: BTreeMap<(u32, u32), f64> = kernel
                .iter()
                .map(|t| ((t.next, t.hops), t.prob.to_f64()))
                .collect();
            let mut rng = replica_rng(1000 + 10 * case as u64 + which as u64);
            let mut observed = BTreeMap::new();
            let mut ring = Ring::from_bits(l, start as u64).unwrap();
            for _ in 0..STEP_SAMPLES {
                ring.cells
                    .copy_from_slice(&Ring::from_bits(l, start as u64).unwrap().cells);
                ring.recount();
                // Random-sequential's kernel is one elementary update.
                let hops = if rule == RingRule::RandomSequential {
                    elementary_update(&mut ring, &coin, &mut rng)
                } else {
                    rule.step(&mut ring, &coin, &mut rng)
                };
                *observed
                    .entry((ring.to_bits().unwrap() as u32, hops as u32))
                    .or_insert(0u64) += 1;
            }
            let pv = chi_square_p_value(&observed, &expected, STEP_SAMPLES as u64);
            assert!(
                pv > ALPHA,
                "{rule} L={l} N={n} p={p} start={start:b}: p-value {pv:e}"
            );
        }
    }
}

/// At N = 0 and N = L the ring has one configuration, empty or full, whatever the rule
/// (DESIGN.md 2.4): every sampler must place exactly it, over whatever the ring held, and
/// say whether it is exact as it does for other N.
#[test]
fn every_sampler_fills_the_empty_and_the_full_ring_exactly() {
    for &rule in RingRule::ALL {
        let p = if rule == RingRule::Rule184 { 1.0 } else { 0.75 };
        for l in [4u32, 6] {
            let mut rng = replica_rng(3000 + l as u64);
            let mut ring = Ring::empty(l as u64).unwrap();
            let exact = rule.sample(&mut ring, 1, p, &mut rng);
            for n in [0, l] {
                // Start from a half-full ring, so that a sampler that did nothing shows.
                ring.fill_uniform(l as usize / 2, &mut rng);
                let said = rule.sample(&mut ring, n as usize, p, &mut rng);
                assert_eq!(said, exact, "{rule} L={l} N={n}");
                assert_eq!(ring.particles(), n as usize, "{rule} L={l} N={n}");
                let full = (1u64 << l) - 1;
                assert_eq!(
                    ring.to_bits().unwrap(),
                    if n == 0 { 0 } else { full },
                    "{rule} L={l} N={n}"
                );
            }
        }
    }
}

#[test]
fn each_exact_sampler_matches_the_exact_measure() {
    for (case, (rule, l, n, p)) in cases().into_iter().enumerate() {
        let pr = rat(p);
        let states = configurations(l, n).unwrap();
        let weights: Option<Vec<Rational>> = states
            .iter()
            .map(|&c| rule.stationary_weight(l, c, &pr))
            .collect();
        let mut rng = replica_rng(2000 + case as u64);
        let mut ring = Ring::empty(l as u64).unwrap();
        let exact = rule.sample(&mut ring, n as usize, p, &mut rng);
        let Some(weights) = weights else {
            // Shuffled and rule-184 have no exact sampler and say so.
            assert!(!exact, "{rule}");
            continue;
        };
        assert!(exact, "{rule} has an exact sampler");
        let z: Rational = weights.iter().sum();
        let expected: BTreeMap<u32, f64> = states
            .iter()
            .zip(&weights)
            .map(|(&c, w)| (c, Rational::from(w / &z).to_f64()))
            .collect();
        let mut observed = BTreeMap::new();
        for _ in 0..SAMPLER_SAMPLES {
            rule.sample(&mut ring, n as usize, p, &mut rng);
            assert_eq!(ring.particles(), n as usize);
            *observed
                .entry(ring.to_bits().unwrap() as u32)
                .or_insert(0u64) += 1;
        }
        let pv = chi_square_p_value(&observed, &expected, SAMPLER_SAMPLES as u64);
        assert!(pv > ALPHA, "{rule} L={l} N={n} p={p}: p-value {pv:e}");
    }
}

#[test]
fn samplers_are_exact_at_larger_sizes_in_the_mean() {
    // The parallel sampler's k law at a ring too large to enumerate: the mean number of
    // movable particles equals J L / p exactly (J from the closed form).
    let (l, n, p) = (200u64, 60usize, 0.75);
    let j = asep_oracle::ring::flow_exact(RingRule::Parallel, l, n as u64, &rat(p))
        .unwrap()
        .unwrap();
    let mean_k = j.to_f64() * l as f64 / p;
    let mut rng = replica_rng(77);
    let mut ring = Ring::empty(l).unwrap();
    const DRAWS: usize = 20_000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..DRAWS {
        RingRule::Parallel.sample(&mut ring, n, p, &mut rng);
        let k = (0..l as usize)
            .filter(|&i| ring.cells[i] == 1 && ring.cells[(i + 1) % l as usize] == 0)
            .count() as f64;
        s += k;
        s2 += k * k;
    }
    let m = s / DRAWS as f64;
    let se = ((s2 / DRAWS as f64 - m * m) / DRAWS as f64).sqrt();
    // |z| < 5 fails with probability about 6e-7 (normal approximation, ALPHA-sized).
    assert!(
        ((m - mean_k) / se).abs() < 5.0,
        "mean k {m} vs exact {mean_k} (se {se})"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn steps_conserve_particles_and_count_hops(
        rule_index in 0usize..9,
        half_l in 1usize..20,
        odd in any::<bool>(),
        density in 0.0f64..=1.0,
        p in 0.01f64..=1.0,
        seed in any::<u64>(),
    ) {
        let rule = RingRule::ALL[rule_index];
        let l = if rule == RingRule::SublatticeParallel || !odd { 2 * half_l } else { 2 * half_l + 1 };
        let n = ((l as f64) * density).round() as usize;
        let p = if rule == RingRule::Rule184 { 1.0 } else { p };
        let coin = Coin::new(p).unwrap();
        let mut rng = replica_rng(seed);
        let mut ring = Ring::empty(l as u64).unwrap();
        rule.sample(&mut ring, n, p, &mut rng);
        prop_assert_eq!(ring.particles(), n);
        for _ in 0..20 {
            let before: usize = ring.cells.iter().enumerate().map(|(i, &c)| i * c as usize).sum();
            let hops = rule.step(&mut ring, &coin, &mut rng) as usize;
            // Exclusion: every cell holds 0 or 1; conservation: N unchanged.
            prop_assert!(ring.cells.iter().all(|&c| c <= 1));
            prop_assert_eq!(ring.cells.iter().map(|&c| c as usize).sum::<usize>(), n);
            // Each hop moves one particle one cell forward: the sum of positions grows by
            // the hops, mod L.
            let after: usize = ring.cells.iter().enumerate().map(|(i, &c)| i * c as usize).sum();
            prop_assert_eq!((before + hops) % l, after % l);
            prop_assert!(hops as u64 <= rule.max_hops_per_step(l as u64, n as u64).unwrap(), "{} hops > bound", hops);
        }
    }
}

#[test]
fn trajectories_are_value_stable() {
    // Pinned trajectories: any change to a step, a sampler, the coin or the seed
    // derivation shows up here.
    let mut out = String::new();
    for &rule in RingRule::ALL {
        let (l, n) = (16u64, 6usize);
        let p = if rule == RingRule::Rule184 { 1.0 } else { 0.75 };
        let coin = Coin::new(p).unwrap();
        let mut rng = replica_rng(asep_oracle::lattice::replica_seed(2024, 0));
        let mut ring = Ring::empty(l).unwrap();
        rule.sample(&mut ring, n, p, &mut rng);
        out.push_str(&format!("{rule} p={p}\n"));
        for _ in 0..6 {
            let row: String = ring
                .cells
                .iter()
                .map(|&c| if c == 1 { '#' } else { '.' })
                .collect();
            let h = rule.step(&mut ring, &coin, &mut rng);
            out.push_str(&format!("  {row}  -> {h} hops\n"));
        }
    }
    insta::assert_snapshot!(out);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn block_parallel_step_equals_the_plain_step_draw_for_draw(
        l in 1usize..400,
        density in 0.0f64..=1.0,
        p in 0.05f64..=1.0,
        seed in any::<u64>(),
    ) {
        use asep_oracle::models::parallel::{parallel_step, parallel_step_plain};
        let coin = Coin::new(p).unwrap();
        let mut rng = replica_rng(seed);
        let mut a = Ring::empty(l as u64).unwrap();
        a.fill_uniform(((l as f64) * density).round() as usize, &mut rng);
        let mut b = a.clone();
        let (mut ra, mut rb) = (replica_rng(seed ^ 1), replica_rng(seed ^ 1));
        for _ in 0..10 {
            let ha = parallel_step(&mut a, &coin, &mut ra);
            let hb = parallel_step_plain(&mut b, &coin, &mut rb);
            prop_assert_eq!(ha, hb);
            prop_assert_eq!(&a.cells, &b.cells);
        }
    }
}
