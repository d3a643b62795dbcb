//! Exact finite rings: closed forms against the exact solver, stationary measures, the
//! shuffled rule's known values, edge cases and the decimal path (DESIGN.md 2.4).
#![cfg(feature = "mpfr")]

use asep_oracle::format::{decimal_from_digits, round_significant};
use asep_oracle::models::RingRule;
use asep_oracle::ring::{flow_decimal, flow_enclosure, flow_exact, solver};
use rug::{Float, Rational};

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
