//! Open chains: every rule's exact chain against its closed form where one exists, the
//! solver's sizes and times, and the DEHP current's exact and decimal paths
//! (DESIGN.md 2.8).

// The open-chain modules are built with the `mpfr` feature only.
#![cfg(feature = "mpfr")]

use asep_oracle::lattice::open::OpenRates;
use asep_oracle::models::open_law::OpenRule;
use asep_oracle::open::{self, solver, Source};
use rug::Rational;
use std::time::Instant;

fn q(n: i64, d: i64) -> Rational {
    Rational::from((n, d))
}

fn rates(a: &Rational, b: &Rational, p: &Rational) -> OpenRates {
    OpenRates {
        alpha: a.clone(),
        beta: b.clone(),
        p: p.clone(),
    }
}

/// The rational grid of the checks: alpha = beta included, p = 1 included.
fn grid() -> Vec<OpenRates> {
    let values = [q(1, 5), q(1, 2), q(3, 4), q(1, 1)];
    let ps = [q(1, 3), q(3, 4), q(1, 1)];
    let mut out = Vec::new();
    for p in &ps {
        for a in &values {
            for b in &values {
                out.push(rates(a, b, p));
            }
        }
    }
    out
}

#[test]
fn one_site_current_is_alpha_beta_over_alpha_plus_beta() {
    // L = 1, continuous-time rates alpha (empty -> full) and beta (full -> empty):
    // P(full) = alpha / (alpha + beta), J = beta P(full); by hand.
    for r in grid() {
        let expect = Rational::from(&r.alpha * &r.beta) / Rational::from(&r.alpha + &r.beta);
        let dehp = open::current_exact(OpenRule::RandomSequential, 1, &r)
            .unwrap()
            .unwrap();
        assert_eq!(dehp, expect);
        let chain = solver::solve(OpenRule::RandomSequential, 1, &r)
            .unwrap()
            .current()
            .unwrap();
        assert_eq!(chain, expect);
    }
}

#[test]
fn dehp_equals_the_exact_chain_for_every_l_up_to_10() {
    // The whole grid at L <= 7, a sub-grid (alpha = beta among it) at L = 8..10 to keep
    // the run short; every comparison is exact equality of rationals.
    let grid = grid();
    for l in 1..=10u32 {
        let pick: Vec<&OpenRates> = if l <= 7 {
            grid.iter().collect()
        } else {
            grid.iter().step_by(5).collect()
        };
        assert!(pick.iter().any(|r| r.alpha == r.beta));
        for r in pick {
            let (dehp, src) =
                open::current_exact_with_source(OpenRule::RandomSequential, l as u64, r)
                    .unwrap()
                    .unwrap();
            assert_eq!(src, Source::ClosedForm);
            let chain = solver::solve(OpenRule::RandomSequential, l, r)
                .unwrap()
                .current()
                .unwrap();
            assert_eq!(dehp, chain, "L = {l}, rates {r:?}");
        }
    }
}

#[test]
fn solver_reaches_l_12_for_every_rule() {
    // Sizes and times of the exact solver (printed; `cargo test --release -- --nocapture`).
    // Only random-sequential (checked against DEHP) and rule-184 run here; the other
    // rules' L = 12 times are in docs/physics.md (examples/open_probe).
    let r = rates(&q(1, 3), &q(3, 5), &q(3, 4));
    for &rule in &[OpenRule::RandomSequential, OpenRule::Rule184] {
        let r = if rule == OpenRule::Rule184 {
            rates(&r.alpha, &r.beta, &q(1, 1))
        } else {
            r.clone()
        };
        let t = Instant::now();
        let sol = solver::solve(rule, 12, &r).unwrap();
        let j = sol.current().unwrap();
        let profile = sol.profile().unwrap();
        let secs = t.elapsed().as_secs_f64();
        println!(
            "{rule}: L = 12, {} states in {} closed class(es), {:.2} s, J = {:.12}, digits of J's denominator {}",
            sol.classes.iter().map(|c| c.states.len()).sum::<usize>(),
            sol.classes.len(),
            secs,
            j.to_f64(),
            j.denom().to_string().len()
        );
        assert_eq!(profile.len(), 12);
        // The current through the exit bond is beta <tau_L> for the rules whose exit is
        // decided on the configuration at the start of the step (parallel, rule-184,
        // backward-ordered exits first; sublattice-parallel's exit is in the first half
        // step); random-sequential's per-step current is beta <tau_L> too (L+1 updates,
        // each the exit with probability 1/(L+1)).
        if !matches!(rule, OpenRule::ForwardOrdered) {
            assert_eq!(j, Rational::from(&r.beta * &profile[11]), "{rule}");
        }
        if rule == OpenRule::RandomSequential {
            assert_eq!(j, open::current_exact(rule, 12, &r).unwrap().unwrap());
        }
    }
}

fn solve(rule: OpenRule, l: u32, r: &OpenRates) -> (Rational, Vec<Rational>) {
    let s = solver::solve(rule, l, r).unwrap();
    (s.current().unwrap(), s.profile().unwrap())
}

#[test]
fn product_line_gives_alpha_beta_over_p_at_every_l() {
    // DEHP: on alpha + beta = p the measure is Bernoulli(alpha/p); J = alpha beta / p.
    let p = q(3, 4);
    for (a, b) in [(q(1, 4), q(1, 2)), (q(3, 8), q(3, 8)), (q(1, 2), q(1, 4))] {
        let r = rates(&a, &b, &p);
        let expect = Rational::from(&a * &b) / &p;
        for l in 1..=9u32 {
            let (j, profile) = solve(OpenRule::RandomSequential, l, &r);
            assert_eq!(j, expect, "L = {l}");
            assert!(profile.iter().all(|d| *d == Rational::from(&a / &p)));
        }
        // And the shipped entry point uses it at any L (no enclosure at a boundary).
        let big = open::current_exact(OpenRule::RandomSequential, 5_000_000, &r).unwrap();
        assert_eq!(big, Some(expect));
    }
}

#[test]
fn particle_hole_symmetry_of_every_rule() {
    // Holes move right to left; reflecting the chain maps them onto particles with
    // alpha <-> beta. Random-sequential, parallel and sublattice-parallel (whose half
    // steps are site-disjoint, so the order inside a half step is irrelevant) map onto
    // themselves; backward-ordered (exit first) maps onto forward-ordered (whose
    // reflected order is entry first). A kernel error breaks this: an exact check of
    // all four kernels against each other.
    let p = q(3, 4);
    for (a, b) in [(q(1, 3), q(3, 5)), (q(1, 2), q(1, 2)), (q(1, 1), q(1, 5))] {
        let r = rates(&a, &b, &p);
        let m = rates(&b, &a, &p);
        for l in [2u32, 4, 6] {
            for (rule, mirror) in [
                (OpenRule::RandomSequential, OpenRule::RandomSequential),
                (OpenRule::Parallel, OpenRule::Parallel),
                (OpenRule::BackwardOrdered, OpenRule::ForwardOrdered),
            ] {
                let (j, prof) = solve(rule, l, &r);
                let (jm, profm) = solve(mirror, l, &m);
                assert_eq!(j, jm, "{rule} L = {l}");
                for i in 0..l as usize {
                    assert_eq!(
                        prof[i],
                        1 - profm[l as usize - 1 - i].clone(),
                        "{rule} L = {l} site {}",
                        i + 1
                    );
                }
            }
            // Sublattice: reflection swaps the two half steps, so the mirror's profile
            // is the one after the first half step; only the current is compared.
            let (j, _) = solve(OpenRule::SublatticeParallel, l, &r);
            let (jm, _) = solve(OpenRule::SublatticeParallel, l, &m);
            assert_eq!(j, jm, "sublattice L = {l}");
        }
    }
}

#[test]
fn ordered_and_sublattice_currents_coincide() {
    // Found with the exact chain (examples/open_probe at L = 12 gave the same current,
    // 0.277689180516323, for all three) and checked here exactly at every even L <= 8 on
    // a grid: the backward-ordered, forward-ordered and sublattice-parallel open chains
    // carry the same current. (Rajewsky et al., J. Stat. Phys. 92 (1998) 151, relate the
    // ordered and sublattice updates; only the equality of currents is claimed here.)
    for p in [q(1, 3), q(3, 4), q(1, 1)] {
        for (a, b) in [
            (q(1, 3), q(3, 5)),
            (q(1, 2), q(1, 2)),
            (q(1, 1), q(1, 5)),
            (q(1, 1), q(1, 1)),
        ] {
            let r = rates(&a, &b, &p);
            for l in [2u32, 4, 6, 8] {
                let (jb, _) = solve(OpenRule::BackwardOrdered, l, &r);
                let (jf, _) = solve(OpenRule::ForwardOrdered, l, &r);
                let (js, _) = solve(OpenRule::SublatticeParallel, l, &r);
                assert_eq!(jb, jf, "L = {l} {r:?}");
                assert_eq!(jb, js, "L = {l} {r:?}");
            }
        }
    }
}

#[test]
fn rule_184_is_parallel_at_p_1_and_sweeps_are_aliases() {
    let r = rates(&q(1, 3), &q(3, 5), &q(1, 1));
    for l in 1..=8u32 {
        assert_eq!(
            solve(OpenRule::Rule184, l, &r),
            solve(OpenRule::Parallel, l, &r)
        );
    }
    assert_eq!(
        OpenRule::from_name("backward-sweep").unwrap(),
        OpenRule::BackwardOrdered
    );
    assert_eq!(
        OpenRule::from_name("forward-sweep").unwrap(),
        OpenRule::ForwardOrdered
    );
}

#[test]
fn hand_checked_two_site_chains() {
    // L = 2, alpha = beta = p = 1, parallel (rule-184 bulk), written as (site 1, site 2),
    // by hand: 00 -> 10 (entry); 10 -> 01 (hop); 01 -> 10 (exit and entry at once); so
    // the closed class is {10, 01} alternating, one exit every two steps: J = 1/2,
    // profile (1/2, 1/2).
    let r = rates(&q(1, 1), &q(1, 1), &q(1, 1));
    let (j, prof) = solve(OpenRule::Parallel, 2, &r);
    assert_eq!(j, q(1, 2));
    assert_eq!(prof, vec![q(1, 2), q(1, 2)]);
    // Backward-ordered, same rates: exit, hop, entry in one step: 00 -> 10 (entry);
    // 10 -> 11 (hop 1 -> 2, then entry); 11 -> 11 (exit, hop, entry): J = 1, profile (1, 1).
    let (j, prof) = solve(OpenRule::BackwardOrdered, 2, &r);
    assert_eq!(j, q(1, 1));
    assert_eq!(prof, vec![q(1, 1), q(1, 1)]);
    // Forward-ordered: entry, hop, exit: 00 -> 00 (enter, hop to 2, exit): J = 1, empty.
    let (j, prof) = solve(OpenRule::ForwardOrdered, 2, &r);
    assert_eq!(j, q(1, 1));
    assert_eq!(prof, vec![q(0, 1), q(0, 1)]);
}

#[test]
fn dehp_exact_at_l_10000_and_decimals_at_l_10_6() {
    let r = rates(&q(1, 3), &q(3, 5), &q(3, 4));
    let t = Instant::now();
    let j = open::current_exact(OpenRule::RandomSequential, 10_000, &r)
        .unwrap()
        .unwrap();
    let exact_secs = t.elapsed().as_secs_f64();
    // LD: J_L -> alpha (p - alpha) / p = 5/27 from above, exponentially fast.
    let lim = q(5, 27);
    assert!(j > lim && Rational::from(&j - &lim) < Rational::from((1, 10i64.pow(15))));
    // The decimal path at L = 10^4 (enclosure, not the fraction) agrees with the fraction.
    let start = asep_oracle::ring::start_bits(30, 10_000);
    let (lo, hi) =
        asep_oracle::models::random_sequential::open::current_enclosure(10_000, &r, start);
    assert!(lo <= j && j <= hi);
    // Coexistence at L = 10^6: J_L = J_LD + O(1/L) from below.
    let c = rates(&q(1, 3), &q(1, 3), &q(3, 4));
    let t = Instant::now();
    let d = open::current_decimal(OpenRule::RandomSequential, 1_000_000, &c, 20)
        .unwrap()
        .unwrap();
    let dec_secs = t.elapsed().as_secs_f64();
    println!("DEHP exact L = 10^4: {exact_secs:.2} s; 20 proved digits at L = 10^6: {dec_secs:.2} s ({})", d.decimal);
    // Pinned from `asep-oracle open --model random-sequential --L 1000000 --alpha 1/3
    // --beta 1/3 --p 3/4 --digits 20` (this same code path, run once).
    assert_eq!(d.decimal, "0.18518500000759228131");
}

#[test]
fn open_rates_take_the_forms_users_have() {
    use asep_oracle::lattice::open::OpenRates;
    let r = OpenRates::new((1, 3), "0.6", 0.75).unwrap();
    assert_eq!(
        r,
        OpenRates {
            alpha: rug::Rational::from((1, 3)),
            beta: rug::Rational::from((3, 5)),
            p: rug::Rational::from((3, 4)),
        }
    );
    let e = OpenRates::new((1, 3), "0.6x", 1).unwrap_err().to_string();
    assert!(e.contains("beta") && e.contains("0.6x"), "{e}");
    let e = OpenRates::new(f64::NAN, 1, 1).unwrap_err().to_string();
    assert!(e.contains("alpha") && e.contains("NaN"), "{e}");
}

/// The rules whose closed form is the ordered matrix-product recursion (backward-ordered's
/// room) or its parallel map, with the `p` values each takes.
fn recursion_rules() -> [OpenRule; 5] {
    [
        OpenRule::BackwardOrdered,
        OpenRule::ForwardOrdered,
        OpenRule::SublatticeParallel,
        OpenRule::Parallel,
        OpenRule::Rule184,
    ]
}

#[test]
fn ordered_and_parallel_closed_forms_equal_the_exact_chain_for_every_l_up_to_10() {
    // The done-when for the discrete-time rules: the room's closed form
    // (backward-ordered matrix product, derived in its room; parallel J_B / (1 + J_B),
    // found here) against the exact chain, exact equality of rationals, at every L <= 10
    // the rule accepts (sublattice-parallel: even L; rule-184: p = 1). The whole grid at
    // L <= 6, a sub-grid with alpha = beta and p = 1 among it at L = 7..10 (each L = 10
    // solve is 1024 states).
    let grid = grid();
    let mut checked = 0;
    for rule in recursion_rules() {
        for l in 1..=10u32 {
            if rule.check_open(l as u64).is_err() {
                continue;
            }
            let pick: Vec<&OpenRates> = grid
                .iter()
                .enumerate()
                .filter(|(i, _)| l <= 6 || i % 11 == 0 || *i == 42)
                .map(|(_, r)| r)
                .filter(|r| rule != OpenRule::Rule184 || r.p == 1)
                .collect();
            assert!(pick.iter().any(|r| r.alpha == r.beta));
            assert!(pick.iter().any(|r| r.p == 1));
            for r in pick {
                let (closed, src) = open::current_exact_with_source(rule, l as u64, r)
                    .unwrap()
                    .unwrap();
                assert_eq!(src, Source::ClosedForm, "{rule} L = {l}");
                let chain = solver::solve(rule, l, r).unwrap().current().unwrap();
                assert_eq!(closed, chain, "{rule} L = {l}, rates {r:?}");
                checked += 1;
            }
        }
    }
    // 5 rules; the count is what the loops above reach (printed for the docs).
    println!("ordered/parallel closed forms: {checked} exact comparisons");
    assert!(checked > 500);
}

#[test]
fn ordered_and_parallel_one_site_currents_by_hand() {
    // L = 1 by hand. Backward-ordered: from 1 the exit (beta) then the entry (alpha)
    // refills; from 0 the entry: P(1) = alpha / (alpha + beta (1 - alpha)), J = beta P(1),
    // so 1/J = 1/alpha + 1/beta - 1 (forward-ordered and sublattice give the same).
    // Parallel: an occupied site blocks the entry, so 1/J = 1/alpha + 1/beta.
    for r in grid() {
        let one = Rational::from(1);
        let ordered =
            (Rational::from(&one / &r.alpha) + Rational::from(&one / &r.beta) - 1u32).recip();
        let parallel = (Rational::from(&one / &r.alpha) + Rational::from(&one / &r.beta)).recip();
        for rule in [OpenRule::BackwardOrdered, OpenRule::ForwardOrdered] {
            assert_eq!(rule.closed_form_current(1, &r).unwrap(), ordered, "{rule}");
        }
        assert_eq!(
            OpenRule::Parallel.closed_form_current(1, &r).unwrap(),
            parallel
        );
    }
}

#[test]
fn ordered_and_parallel_closed_forms_reach_their_range() {
    // Beyond the exact chain: in the LD phase J_L - J_LD is positive and shrinks
    // geometrically (measured with `asep-oracle open`: backward-ordered 2.0e-7 at L = 50,
    // 4.4e-17 at L = 200; parallel 1.5e-7 and 3.4e-17), the swapped point gives the same
    // current (J is symmetric in alpha <-> beta), and the range ends where the room says.
    let r = rates(&q(1, 5), &q(3, 4), &q(1, 2));
    let swapped = rates(&q(3, 4), &q(1, 5), &q(1, 2));
    for rule in [OpenRule::BackwardOrdered, OpenRule::Parallel] {
        let j = rule.closed_form_current(200, &r).unwrap();
        assert_eq!(j, rule.closed_form_current(200, &swapped).unwrap());
        // LD limits from the rooms: ordered alpha (p - alpha) / (p (1 - alpha)) = 3/20
        // ... at alpha = 1/5, p = 1/2: (1/5)(3/10) / ((1/2)(4/5)) = 3/20; parallel
        // alpha (p - alpha) / (p - alpha^2) = (3/50) / (23/50) = 3/23.
        let limit = if rule == OpenRule::Parallel {
            q(3, 23)
        } else {
            q(3, 20)
        };
        let gap = Rational::from(&j - &limit);
        let gap_50 = Rational::from(&rule.closed_form_current(50, &r).unwrap() - &limit);
        assert!(
            gap > 0 && gap < Rational::from((1, 10u64.pow(16))),
            "{rule}: {gap}"
        );
        assert!(
            gap_50 > Rational::from(&gap * 10u64.pow(9)),
            "{rule}: {gap_50}"
        );
        let max = rule.closed_form_max_l();
        assert_eq!(
            max,
            asep_oracle::models::backward_ordered::open::ORDERED_EXACT_MAX_L
        );
        assert!(rule.closed_form_current(max + 1, &r).is_none());
    }
}

#[test]
fn ordered_profiles_from_the_matrix_product_equal_the_exact_chain() {
    // The backward-ordered profile <W| C^{i-1} D C^{L-i} |V> / Z_L (derived in its room)
    // and the forward-ordered mirror, against the exact chain's profile, exact equality,
    // every L <= 10: the whole grid at L <= 5, the six-point sub-grid (alpha = beta and
    // p = 1 among it) at L = 6..10.
    let grid = grid();
    let mut checked = 0;
    for rule in [OpenRule::BackwardOrdered, OpenRule::ForwardOrdered] {
        for l in 1..=10u32 {
            for (i, r) in grid.iter().enumerate() {
                if l > 5 && !(i % 11 == 0 || i == 42) {
                    continue;
                }
                let closed = rule.closed_form_profile(l as u64, r).expect("in range");
                let chain = solver::solve(rule, l, r).unwrap().profile().unwrap();
                assert_eq!(closed, chain, "{rule} L = {l}, rates {r:?}");
                checked += 1;
            }
        }
    }
    println!("ordered profiles: {checked} exact comparisons");
    // Beyond the chain: L = 100 through open::profile_exact; the density lies in [0, 1]
    // and its sites sum to the mean particle number, below L.
    let r = rates(&q(1, 5), &q(3, 4), &q(1, 2));
    let prof = open::profile_exact(OpenRule::BackwardOrdered, 100, &r).unwrap();
    assert_eq!(prof.len(), 100);
    assert!(prof.iter().all(|x| *x >= 0 && *x <= 1));
    let max = asep_oracle::models::backward_ordered::open::ORDERED_PROFILE_MAX_L;
    assert_eq!(OpenRule::BackwardOrdered.profile_max_l(), max);
    assert!(OpenRule::BackwardOrdered
        .closed_form_profile(max + 1, &r)
        .is_none());
    // The documented largest L is served, and exactly: the exit acts first on an occupied
    // site L, so J_L = beta <tau_L> (the module docs of backward_ordered::open).
    let at_max = OpenRule::BackwardOrdered
        .closed_form_profile(max, &r)
        .expect("the profile at ORDERED_PROFILE_MAX_L");
    assert_eq!(at_max.len() as u64, max);
    let current = OpenRule::BackwardOrdered
        .closed_form_current(max, &r)
        .unwrap();
    assert_eq!(Rational::from(&at_max[max as usize - 1] * &r.beta), current);
}
