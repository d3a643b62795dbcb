//! Exact finite rings: closed forms against the exact solver, stationary measures, the
//! shuffled rule's known values, edge cases and the decimal path (DESIGN.md 2.4).
#![cfg(feature = "mpfr")]

use asep_oracle::format::{decimal_from_digits, round_significant};
use asep_oracle::models::{Model, RingRule};
use asep_oracle::proved::nearest_f64;
use asep_oracle::ring::{
    self, configurations, flow_decimal, flow_enclosure, flow_exact, pure, solver, start_bits,
    DECIMAL_MAX_L, EXACT_FALLBACK_MAX_L, EXACT_MAX_L, SOLVED_MAX_L,
};
use asep_oracle::scalar::SmallRational;
use rug::{Float, Integer, Rational};

fn q(n: i64, d: i64) -> Rational {
    Rational::from((n, d))
}

/// The rules with a closed-form finite-ring flow (rule-184 is p = 1 only).
const CLOSED_FORM: [RingRule; 8] = [
    RingRule::RandomSequential,
    RingRule::Parallel,
    RingRule::Rule184,
    RingRule::BackwardOrdered,
    RingRule::ForwardOrdered,
    RingRule::SublatticeParallel,
    RingRule::BackwardSweep,
    RingRule::ForwardSweep,
];

fn ps_for(rule: RingRule) -> Vec<Rational> {
    if rule == RingRule::Rule184 {
        vec![q(1, 1)]
    } else {
        vec![q(1, 2), q(2, 5), q(9, 10), q(1, 1)]
    }
}

fn lengths_for(rule: RingRule) -> Vec<u32> {
    (4..=10)
        .filter(|l| rule != RingRule::SublatticeParallel || l % 2 == 0)
        .collect()
}

#[test]
fn design_spot_value_parallel_l10_n5() {
    // DESIGN.md 2.4: mean hops per step 535/334, so J = 535/3340 (= 107/668).
    let j = flow_exact(RingRule::Parallel, 10, 5, &q(1, 2))
        .unwrap()
        .unwrap();
    assert_eq!(j, q(535, 3340));
    let s = solver::solve(RingRule::Parallel, 10, 5, &q(1, 2)).unwrap();
    assert_eq!(s.flow().unwrap(), q(535, 3340));
}

#[test]
fn closed_forms_equal_the_exact_solver_for_every_n_l4_to_10() {
    for rule in CLOSED_FORM {
        for l in lengths_for(rule) {
            for n in 1..l {
                for p in ps_for(rule) {
                    let closed = flow_exact(rule, l as u64, n as u64, &p).unwrap().unwrap();
                    let sol = solver::solve(rule, l, n, &p).unwrap();
                    for class in &sol.classes {
                        assert_eq!(
                            class.flow,
                            closed,
                            "{rule} L={l} N={n} p={p}: class of {} states",
                            class.states.len()
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn stationary_measures_of_design_2_4_hold_exactly() {
    // Uniform, parallel's (1-p)^{n0}, sublattice's (1-p)^{-n_even}, the sweeps'
    // two-point law: the solver's measure is proportional to the stated weight.
    for rule in CLOSED_FORM.into_iter().filter(|&r| r != RingRule::Rule184) {
        for l in lengths_for(rule).into_iter().filter(|&l| l <= 8) {
            for n in 1..l {
                for p in [q(1, 2), q(2, 5), q(9, 10)] {
                    let sol = solver::solve(rule, l, n, &p).unwrap();
                    assert_eq!(
                        sol.classes.len(),
                        1,
                        "{rule} L={l} N={n} p={p} is irreducible"
                    );
                    let class = &sol.classes[0];
                    assert_eq!(
                        class.states.len() as u64,
                        binomial(l, n),
                        "{rule}: every state recurrent"
                    );
                    let weights: Vec<Rational> = class
                        .states
                        .iter()
                        .map(|&c| rule.stationary_weight(l, c, &p).unwrap())
                        .collect();
                    let z: Rational = weights.iter().sum();
                    for (w, pi) in weights.iter().zip(&class.measure) {
                        assert_eq!(Rational::from(w / &z), *pi, "{rule} L={l} N={n} p={p}");
                    }
                }
            }
        }
    }
}

fn binomial(n: u32, k: u32) -> u64 {
    (0..k).fold(1u64, |acc, i| acc * (n - i) as u64 / (i + 1) as u64)
}

#[test]
fn rule_184_closed_classes_all_carry_min_n_l_minus_n() {
    for l in 4..=12u32 {
        for n in 1..l {
            let sol = solver::solve(RingRule::Rule184, l, n, &q(1, 1)).unwrap();
            for c in &sol.classes {
                assert_eq!(c.flow, q(n.min(l - n) as i64, l as i64), "L={l} N={n}");
            }
        }
    }
}

#[test]
fn shuffled_p1_formulas() {
    // DESIGN.md 2.4: at p = 1, J = N/L for N <= L/2; one hole: (1/L) sum_{k=1}^{L-1} 1/k!.
    for l in 4..=9u32 {
        for n in 1..=l / 2 {
            let sol = solver::solve(RingRule::Shuffled, l, n, &q(1, 1)).unwrap();
            assert_eq!(sol.flow().unwrap(), q(n as i64, l as i64), "L={l} N={n}");
        }
        let mut sum = Rational::new();
        let mut fact = rug::Integer::from(1);
        for k in 1..l {
            fact *= k;
            sum += Rational::from((1, fact.clone()));
        }
        let one_hole = solver::solve(RingRule::Shuffled, l, l - 1, &q(1, 1)).unwrap();
        assert_eq!(one_hole.flow().unwrap(), sum / l, "L={l} one hole");
    }
}

#[test]
fn shuffled_lies_strictly_between_parallel_and_backward_ordered() {
    for l in 4..=8u32 {
        for p in [q(1, 2), q(2, 5), q(9, 10)] {
            for n in 1..l {
                let sh = solver::solve(RingRule::Shuffled, l, n, &p)
                    .unwrap()
                    .flow()
                    .unwrap();
                let par = flow_exact(RingRule::Parallel, l as u64, n as u64, &p)
                    .unwrap()
                    .unwrap();
                let bo = flow_exact(RingRule::BackwardOrdered, l as u64, n as u64, &p)
                    .unwrap()
                    .unwrap();
                if n == 1 {
                    // One particle: all three are p/L.
                    let pl = Rational::from(&p / l);
                    assert!(sh == pl && par == pl && bo == pl, "L={l} N=1 p={p}");
                } else {
                    assert!(par < sh && sh < bo, "L={l} N={n} p={p}: {par} {sh} {bo}");
                }
            }
        }
    }
}

#[test]
fn edge_cases_follow_design_2_4() {
    let p = q(9, 10);
    for rule in CLOSED_FORM {
        let p = if rule == RingRule::Rule184 {
            q(1, 1)
        } else {
            p.clone()
        };
        for l in [2u64, 4, 10] {
            assert_eq!(
                flow_exact(rule, l, 0, &p).unwrap().unwrap(),
                0,
                "{rule} N=0"
            );
            // N = L: 0 (not p^L from C(-1, 0) = 1).
            assert_eq!(
                flow_exact(rule, l, l, &p).unwrap().unwrap(),
                0,
                "{rule} N=L"
            );
        }
        if rule != RingRule::SublatticeParallel {
            assert_eq!(
                flow_exact(rule, 1, 1, &p).unwrap().unwrap(),
                0,
                "{rule} L=1 full"
            );
            assert_eq!(
                flow_exact(rule, 1, 0, &p).unwrap().unwrap(),
                0,
                "{rule} L=1 empty"
            );
        }
    }
    // p = 1 stays finite (rescaled weights): parallel min(N, M)/L, sublattice 2 min/L.
    assert_eq!(
        flow_exact(RingRule::Parallel, 10, 3, &q(1, 1))
            .unwrap()
            .unwrap(),
        q(3, 10)
    );
    assert_eq!(
        flow_exact(RingRule::SublatticeParallel, 10, 7, &q(1, 1))
            .unwrap()
            .unwrap(),
        q(6, 10)
    );
    // Bad rings.
    assert!(flow_exact(RingRule::Parallel, 0, 0, &p).is_err());
    assert!(flow_exact(RingRule::Parallel, 5, 6, &p).is_err());
    assert!(flow_exact(RingRule::SublatticeParallel, 5, 2, &p).is_err());
    assert!(flow_exact(RingRule::Rule184, 5, 2, &p).is_err());
    assert!(flow_exact(RingRule::Parallel, 5, 2, &q(0, 1)).is_err());
    assert!(flow_exact(RingRule::Parallel, 5, 2, &q(3, 2)).is_err());
}

#[test]
fn decimals_agree_with_the_exact_fraction() {
    for rule in CLOSED_FORM {
        for (l, n, p) in [
            (1000u64, 300u64, q(9, 10)),
            (998, 499, q(1, 3)),
            (2000, 1999, q(1, 2)),
        ] {
            let p = if rule == RingRule::Rule184 {
                q(1, 1)
            } else {
                p
            };
            let exact = flow_exact(rule, l, n, &p).unwrap().unwrap();
            let (neg, s, e) = round_significant(&exact, 40);
            let want = decimal_from_digits(neg, &s, e);
            let got = flow_decimal(rule, l, n, &p, 40).unwrap().unwrap();
            assert_eq!(got, want, "{rule} L={l} N={n} p={p}");
        }
    }
}

#[test]
fn parallel_finite_size_correction_tends_to_p_over_4() {
    // DESIGN.md 2.4: at r = 1/2 and p < 1, L (J_L - J_inf) -> p/4, with an O(1/L) error.
    let p = q(1, 2);
    let bits = 256;
    let j_inf = {
        // (1 - sqrt(1 - p)) / 2
        let s = Float::with_val(bits, 1 - Float::with_val(bits, &p)).sqrt();
        (1 - s) / 2u32
    };
    let mut errors = Vec::new();
    for l in [1000u64, 4000, 16000] {
        let (lo, hi) = flow_enclosure(RingRule::Parallel, l, l / 2, &p, bits)
            .unwrap()
            .unwrap();
        let j = Float::with_val(bits, &lo + &hi) / 2u32;
        let scaled = Float::with_val(bits, &j - &j_inf) * l;
        errors.push((scaled - 0.125f64).to_f64().abs());
    }
    // Each quadrupling of L cuts the error by about 4 (O(1/L)).
    assert!(
        errors[1] < errors[0] / 3.0 && errors[2] < errors[1] / 3.0,
        "{errors:?}"
    );
    assert!(errors[2] < 1e-3, "{errors:?}");
}

// ------------------------------------------------------------------------------------
// The entry points' edges, limits and the exact-first decisions (issue 16: mutation
// testing found these paths untested; docs/mutants.md).

#[test]
fn empty_and_full_rings_have_zero_flow_on_every_path() {
    // DESIGN.md 2.4: J = 0 for N = 0 and N = L (nothing can move), on every entry point,
    // for every rule (the rules without a closed form too); the solvers themselves take
    // 0 < N < L only, and say so.
    for &rule in RingRule::ALL {
        let (p, sp) = if rule == RingRule::Rule184 {
            (q(1, 1), SmallRational::new(1, 1).unwrap())
        } else {
            (q(9, 10), SmallRational::new(9, 10).unwrap())
        };
        for l in [4u64, 10] {
            for n in [0, l] {
                let what = format!("{rule} L={l} N={n}");
                assert_eq!(flow_exact(rule, l, n, &p).unwrap(), Some(q(0, 1)), "{what}");
                let (lo, hi) = flow_enclosure(rule, l, n, &p, 128).unwrap().expect(&what);
                assert!(lo == 0 && hi == 0, "{what}: [{lo}, {hi}]");
                assert_eq!(
                    flow_decimal(rule, l, n, &p, 20).unwrap().as_deref(),
                    Some("0"),
                    "{what}"
                );
                let f = ring::flow(rule, l, n, &p).unwrap();
                assert_eq!(f.rational(), Some(q(0, 1)), "{what}");
                assert_eq!(f.proved(20).unwrap().decimal, "0", "{what}");
                assert_eq!(f.nearest_f64().unwrap(), 0.0, "{what}");
                let e = pure::flow_enclosure(rule, l, n, &sp).unwrap();
                assert!(e.lo() == 0.0 && e.hi() == 0.0, "{what}: pure {e}");
                let err = pure::solve(rule, l as u32, n as u32, &sp)
                    .err()
                    .unwrap_or_else(|| panic!("{what}: the pure solver takes 0 < N < L"))
                    .to_string();
                assert!(err.contains(&format!("N = {n}")), "{what}: {err}");
                let err = solver::solve(rule, l as u32, n as u32, &p)
                    .err()
                    .unwrap_or_else(|| panic!("{what}: the exact solver takes 0 < N < L"))
                    .to_string();
                assert!(err.contains(&format!("N = {n}")), "{what}: {err}");
            }
        }
    }
}

#[test]
fn the_decimal_paths_take_rings_up_to_their_limit_and_name_the_one_beyond() {
    // random-sequential's closed form J = p N (L - N) / (L (L - 1)) (DESIGN.md 2.4) is
    // cheap at any L: at L = DECIMAL_MAX_L every decimal path gives its digits, one cell
    // more is refused naming L.
    let rule = RingRule::RandomSequential;
    let (p, sp) = (q(1, 2), SmallRational::new(1, 2).unwrap());
    let l = DECIMAL_MAX_L;
    let n = l / 4;
    // By hand: p N (L - N) / (L (L - 1)) with p = 1/2.
    let exact = Rational::from((n * (l - n), 2 * l * (l - 1)));
    assert_eq!(flow_exact(rule, l, n, &p).unwrap().unwrap(), exact);
    let (neg, s, e) = round_significant(&exact, 30);
    let want = decimal_from_digits(neg, &s, e);
    assert_eq!(flow_decimal(rule, l, n, &p, 30).unwrap().unwrap(), want);
    let (lo, hi) = flow_enclosure(rule, l, n, &p, 128).unwrap().unwrap();
    assert!(lo <= exact && exact <= hi, "[{lo}, {hi}]");
    assert_eq!(
        ring::flow(rule, l, n, &p)
            .unwrap()
            .proved(30)
            .unwrap()
            .decimal,
        want
    );
    let e = pure::flow_enclosure(rule, l, n, &sp).unwrap();
    assert!(exact >= e.lo() && exact <= e.hi(), "pure {e}");
    let beyond = l + 1;
    for (what, err) in [
        ("flow_decimal", flow_decimal(rule, beyond, n, &p, 30).err()),
        (
            "flow_enclosure",
            flow_enclosure(rule, beyond, n, &p, 128).err(),
        ),
        ("flow", ring::flow(rule, beyond, n, &p).err()),
        ("pure", pure::flow_enclosure(rule, beyond, n, &sp).err()),
    ] {
        let text = err
            .unwrap_or_else(|| panic!("{what}: L = {beyond} accepted"))
            .to_string();
        assert!(text.contains("L = 100000001"), "{what}: {text}");
    }
}

#[test]
fn start_bits_follows_its_formula() {
    // floor(digits log2 10) + 2 bit_length(L) + 24 (its doc), by hand:
    // 40 digits, L = 20000 (15 bits): floor(132.88) + 30 + 24 = 186.
    assert_eq!(start_bits(40, 20_000), 186);
    // 17 digits (an f64), L = 10 (4 bits): floor(56.47) + 8 + 24 = 88.
    assert_eq!(start_bits(17, 10), 88);
    // 1000 digits, L = 10^8 (27 bits): floor(3321.93) + 54 + 24 = 3399.
    assert_eq!(start_bits(1000, 100_000_000), 3399);
}

#[test]
fn beyond_the_fraction_a_value_is_decided_by_its_enclosure_in_one_pass() {
    // parallel, L = 20000 > EXACT_MAX_L: no fraction is offered, so the enclosure decides
    // (a value not near a rounding boundary: at the start precision, one pass), and its
    // digits are those of the exact fraction (flow_exact, binary splitting).
    let (rule, l, n, p) = (RingRule::Parallel, 20_000u64, 7_000u64, q(9, 10));
    assert!(l > EXACT_MAX_L);
    let f = ring::flow(rule, l, n, &p).unwrap();
    assert_eq!(f.rational(), None);
    let exact = flow_exact(rule, l, n, &p).unwrap().unwrap();
    let v = f.proved(40).unwrap();
    let (neg, s, e) = round_significant(&exact, 40);
    assert_eq!(v.decimal, decimal_from_digits(neg, &s, e));
    assert!(!v.exact);
    assert_eq!(v.bits, start_bits(40, l));
    assert_eq!(f.nearest_f64().unwrap(), nearest_f64(&exact));
    // J - J_inf(N/L), J_inf(r) = (1 - sqrt(1 - 4 p r (1 - r))) / 2 (DESIGN.md 2.3,
    // parallel), here at 1024 bits from the exact J: decided at the documented start
    // (start_bits + 32 guard bits for the cancellation).
    let rho = q(7, 20);
    let d = f.minus_limit(Model::Parallel, &rho, &p, 30).unwrap();
    let bits = 1024;
    let r = Float::with_val(bits, &rho);
    let h = Float::with_val(bits, 1 - Float::with_val(bits, &rho));
    let pf = Float::with_val(bits, &p);
    let disc = Float::with_val(bits, 1 - Float::with_val(bits, 4 * pf * r * h)).sqrt();
    let j_inf = Float::with_val(bits, 1 - disc) / 2u32;
    let want = Float::with_val(bits, Float::with_val(bits, &exact) - j_inf).to_f64();
    let got: f64 = d.decimal.parse().unwrap();
    assert!(
        want != 0.0 && ((got - want) / want).abs() < 1e-15,
        "{got} vs {want}"
    );
    assert!(!d.exact);
    assert_eq!(d.bits, start_bits(30, l) + 32);
}

#[test]
fn beyond_the_exact_fallback_ties_are_reported_and_other_values_decided() {
    // parallel with one particle: J = p / L (DESIGN.md 2.4 with kmax = 1), here
    // 0.9 / (2 10^6) = 4.5e-7 exactly. L > EXACT_FALLBACK_MAX_L: only the enclosure can
    // decide a digit, and no fraction is computed after it.
    let (rule, l, p) = (RingRule::Parallel, 2_000_000u64, q(9, 10));
    assert!(l > EXACT_FALLBACK_MAX_L);
    let exact = q(9, 20_000_000);
    let f = ring::flow(rule, l, 1, &p).unwrap();
    assert_eq!(f.rational(), None);
    // 20 digits: 4.5e-7 is no rounding boundary there; the enclosure decides it.
    let v = f.proved(20).unwrap();
    let (neg, s, e) = round_significant(&exact, 20);
    assert_eq!(v.decimal, decimal_from_digits(neg, &s, e));
    assert!(!v.exact);
    // The f64 nearest to 9/20000000 (Rust's literal is correctly rounded).
    assert_eq!(f.nearest_f64().unwrap(), 4.5e-7);
    // 1 digit: 4.5e-7 is the tie between 4e-7 and 5e-7, which no enclosure decides: a
    // named error, never a guess.
    // The message names the precision tried: start_bits(1, 2 10^6) = 3 + 2 21 + 24 = 69
    // bits (by hand), three doublings: 552.
    let err = f
        .proved(1)
        .expect_err("a tie beyond the fallback")
        .to_string();
    assert!(
        err.contains("within 2^-552 of a rounding boundary") && err.contains("L = 2000000"),
        "{err}"
    );
}

#[test]
fn the_exact_fraction_is_offered_up_to_its_documented_size() {
    // EXACT_MAX_SIZE_BITS = 2^21 = 2,097,152 bits, in cells times the bits of p's
    // numerator plus denominator (ring::flow's docs).
    let rule = RingRule::Parallel;
    // p = (2^30 - 1) / 2^30: 30 + 31 = 61 bits; L = 10000: 610,000, offered.
    let p = Rational::from(((1u64 << 30) - 1, 1u64 << 30));
    let f = ring::flow(rule, 10_000, 5_000, &p).unwrap();
    assert_eq!(f.rational(), flow_exact(rule, 10_000, 5_000, &p).unwrap());
    // p = 10^-700: 1 + 2326 bits; L = 1000: 2,327,000 > 2^21, left out.
    let p = Rational::from((1, Integer::from(Integer::u_pow_u(10, 700))));
    let f = ring::flow(rule, 1000, 500, &p).unwrap();
    assert_eq!(f.rational(), None);
}

#[test]
fn the_solvers_take_rings_up_to_their_limits_and_name_the_one_beyond() {
    let one = SmallRational::new(1, 1).unwrap();
    // rule-184, L = 12 (the solvers' MAX_L): every closed class carries
    // min(N, L - N) / L = 5/12 (DESIGN.md 2.4).
    for c in pure::solve(RingRule::Rule184, 12, 5, &one).unwrap() {
        assert!(
            q(5, 12) >= c.flow.lo() && q(5, 12) <= c.flow.hi(),
            "{}",
            c.flow
        );
    }
    let err = pure::solve(RingRule::Rule184, 13, 5, &one).expect_err("L = 13");
    let err = err.to_string();
    assert!(err.contains("L <= 12") && err.contains("L = 13"), "{err}");
    let err = solver::solve(RingRule::Rule184, 13, 5, &q(1, 1)).expect_err("L = 13");
    let err = err.to_string();
    assert!(err.contains("L <= 12") && err.contains("L = 13"), "{err}");
    // A rule without a closed form: the pure path solves it up to SOLVED_MAX_L = 10, as
    // the exact path does (its exact solver's value inside the enclosure).
    assert_eq!(SOLVED_MAX_L, 10);
    let half = SmallRational::new(1, 2).unwrap();
    let exact = solver::solve(RingRule::Shuffled, 10, 5, &q(1, 2))
        .unwrap()
        .flow()
        .unwrap();
    let e = pure::flow_enclosure(RingRule::Shuffled, 10, 5, &half).unwrap();
    assert!(
        exact >= e.lo() && exact <= e.hi(),
        "{e} vs {}",
        exact.to_f64()
    );
    let err = pure::flow_enclosure(RingRule::Shuffled, 11, 5, &half).expect_err("L = 11");
    let err = err.to_string();
    assert!(err.contains("L <= 10") && err.contains("L = 11"), "{err}");
}

#[test]
fn probability_reads_the_stationary_law_and_is_zero_on_transient_states() {
    // rule-184, L = 6, N = 2, p = 1: no configuration maps to two adjacent particles
    // (by hand: the front one cannot have been blocked, there is no third particle, so
    // it hopped out of the back cell, which was then occupied and could not be hopped
    // into), so 0b000011 is transient; each closed class is a cycle of the
    // deterministic map, uniform on its states.
    let s = solver::solve(RingRule::Rule184, 6, 2, &q(1, 1)).unwrap();
    assert_eq!(s.probability(0b000011), 0);
    for c in &s.classes {
        for (&x, pi) in c.states.iter().zip(&c.measure) {
            assert_eq!(*pi, q(1, c.states.len() as i64));
            assert_eq!(s.probability(x), *pi);
        }
    }
    // shuffled, L = 6, N = 3, p = 1/2 (irreducible): the law sums to 1 over all
    // C(6, 3) = 20 configurations.
    let s = solver::solve(RingRule::Shuffled, 6, 3, &q(1, 2)).unwrap();
    let states = configurations(6, 3).unwrap();
    assert_eq!(states.len(), 20);
    let total: Rational = states.iter().map(|&c| s.probability(c)).sum();
    assert_eq!(total, 1);
}
