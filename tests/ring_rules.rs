//! The rule registry's shared contract (src/models/mod.rs): what every rule answers
//! through [`RingRule`] and [`Model`] beyond its own formulas, read where a user meets it
//! (a certificate's burn-in advice, the checks of a ring and of `p`, the names in
//! messages, the particle-hole symmetry).
//!
//! Statistics: `ALPHA = 1e-6` (the certification's family-wise level); the replica flows
//! are written by hand or drawn by the reference lattice from fixed master seeds (PCG
//! replica seeds), so the verdicts are deterministic.
#![cfg(feature = "mpfr")]

use asep_oracle::certify::{
    certify, certify_checkpoints, Budget, Method, ReferenceLattice, RingPoint, Verdict,
    DEFAULT_MAX_BIAS,
};
use asep_oracle::lattice::{replica_rng, Ring};
use asep_oracle::ring::solver;
use asep_oracle::{Model, RingRule};
use rug::Rational;

/// The certification's family-wise level.
const ALPHA: f64 = 1e-6;

/// A simulator that skipped the burn-in of a rule whose uniform start is not stationary
/// is told so with its rejection, whichever the sign of its error, when the rule knows
/// no closed-form flow of a uniform start's first step: the advice then bounds a
/// transient's excess by the physical range of the hops, either sign
/// ([`RingPoint::checkpoint_of_run`]; only parallel knows that first step, DESIGN.md 2.4).
#[test]
fn without_a_first_step_flow_the_burn_in_advice_takes_either_sign() {
    // Sublattice-parallel, L = 10, N = 4, p = 1/2: its uniform start is not stationary;
    // burn-in 10 ceil(L^1.5) = 10 * 32 = 320 steps (by hand: 10^1.5 = 31.6).
    let point = RingPoint::new(RingRule::SublatticeParallel, 10, 4, (1, 2)).unwrap();
    assert_eq!(
        RingRule::SublatticeParallel
            .uniform_start_burn_in(10, 4)
            .unwrap(),
        320
    );
    let steps = 100u64;
    let exact = point.exact_flow().unwrap();
    // One hop of one replica, as a flow per cell per step: 1 / (L T).
    let hop = 1.0 / (10.0 * steps as f64);
    // 20 hops per replica off the exact flow, far inside what 320 unrelaxed steps can
    // cause (up to 320 L J = 3200 J hops either way), with a spread of one hop.
    for excess in [-20.0, 20.0] {
        let replicas: Vec<f64> = (0..40)
            .map(|i| exact + (excess + if i % 2 == 0 { -1.0 } else { 1.0 }) * hop)
            .collect();
        let c = point.checkpoint_of_run(replicas, steps).unwrap();
        let cert = certify_checkpoints(&[c], ALPHA).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.verdict, Verdict::Rejected, "{}", cert.summary());
        let side = if excess > 0.0 { "above" } else { "below" };
        assert!(
            r.notes
                .iter()
                .any(|n| n.contains(side) && n.contains("burn in at least 320 steps")),
            "excess {excess}: {}",
            cert.summary()
        );
    }
}

/// Every rule prints as the `--model` value that selects it: the name a message or a
/// note shows (extrema's "for forward-ordered at p = 1 the supremum ...", a ring's
/// "sublattice-parallel needs an even L") is one the user can type back.
#[test]
fn every_rule_prints_as_the_cli_name_that_selects_it() {
    for &m in Model::ALL {
        assert_eq!(m.to_string(), m.cli_name());
        assert_eq!(Model::from_name(&m.to_string()).unwrap(), m);
    }
    for &r in RingRule::ALL {
        assert_eq!(r.to_string(), r.cli_name());
        assert_eq!(RingRule::from_name(&r.to_string()).unwrap(), r);
    }
    let e = RingRule::SublatticeParallel.check_ring(5, 2).unwrap_err();
    assert!(
        e.to_string()
            .contains("sublattice-parallel needs an even L; L = 5 was given"),
        "{e}"
    );
}

/// A deterministic rule (rule-184: after its transient every step moves exactly
/// min(N, L-N) particles, DESIGN.md 2.4) is certified by exact equality: one replica
/// suffices, and a single replica one hop short among exact ones is rejected (no step
/// can move more than min(N, L-N) particles, so none can be over), which a t
/// test of the mean would not see (the mean moves by 1/20 of a hop, the t statistic by
/// about 1).
#[test]
fn a_deterministic_rule_is_certified_by_exact_equality() {
    // L = 10, N = 3, p = 1: J = min(N, L-N) / L = 3/10 (by hand).
    let point = RingPoint::new(RingRule::Rule184, 10, 3, (1, 1)).unwrap();
    let steps = 100u64;
    let exact = 0.3;
    assert_eq!(point.exact_flow().unwrap(), exact);
    let hop = 1.0 / (10.0 * steps as f64);
    let c = point.checkpoint_of_run(vec![exact], steps).unwrap();
    assert_eq!(c.method, Method::ExactEquality);
    let cert = certify_checkpoints(&[c], ALPHA).unwrap();
    assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
    let mut replicas = vec![exact; 19];
    replicas.push(exact - hop);
    let c = point.checkpoint_of_run(replicas, steps).unwrap();
    let cert = certify_checkpoints(&[c], ALPHA).unwrap();
    assert_eq!(cert.verdict(), Verdict::Rejected, "{}", cert.summary());
}

/// Ten KPZ relaxation times at L = 8: 10 ceil(8^1.5) = 10 * 23 = 230 steps (by hand:
/// 8^1.5 = 22.6; DESIGN.md 2.4 "Relaxation").
const KPZ_BURN_IN_L8: u64 = 230;

/// A simulator is told to burn in exactly when a uniform start is not stationary: for
/// every rule at L = 8, N = 3, p = 1/2, the exact solver's stationary law is uniform
/// (1/56 on each of the C(8, 3) = 56 configurations) for the rules whose uniform-start
/// burn-in is 0, and not uniform for the others, whose burn-in is ten KPZ relaxation
/// times. (Rule-184 exists at p = 1 only, with a transient of its own:
/// tests/rule_184.rs.)
#[test]
fn a_simulator_is_told_to_burn_in_exactly_when_a_uniform_start_is_not_stationary() {
    let p = Rational::from((1, 2));
    for &rule in RingRule::ALL.iter().filter(|&&r| r != RingRule::Rule184) {
        let sol = solver::solve(rule, 8, 3, &p).unwrap();
        assert_eq!(sol.classes.len(), 1, "{rule}: irreducible at p = 1/2");
        let class = &sol.classes[0];
        let uniform =
            class.states.len() == 56 && class.measure.iter().all(|m| *m == Rational::from((1, 56)));
        let burn = rule.uniform_start_burn_in(8, 3).unwrap();
        let expected = if uniform { 0 } else { KPZ_BURN_IN_L8 };
        assert_eq!(burn, expected, "{rule}: uniform stationary law {uniform}");
    }
}

/// The reference lattice burns in exactly when it has no exact stationary sampler, and
/// then as long as a simulator from a uniform start (its start is uniform too,
/// [`RingRule::sample`]); after an exact sample it needs none.
#[test]
fn the_reference_lattice_burns_in_exactly_when_it_has_no_exact_sampler() {
    for &rule in RingRule::ALL {
        let p = if rule == RingRule::Rule184 { 1.0 } else { 0.5 };
        let mut ring = Ring::empty(8).unwrap();
        let exact = rule.sample(&mut ring, 3, p, &mut replica_rng(1));
        assert_eq!(ring.particles(), 3, "{rule}");
        let burn = rule.burn_in(8, 3).unwrap();
        if exact {
            assert_eq!(burn, 0, "{rule}");
        } else {
            assert_eq!(burn, rule.uniform_start_burn_in(8, 3).unwrap(), "{rule}");
            assert!(burn > 0, "{rule}");
        }
    }
}

/// Only a rule whose every step after its transient makes exactly J L hops is certified
/// by exact equality (DESIGN.md 4); the site sweeps and shuffled are t-tested at every
/// p. With coins (p = 1/2) their replicas' flows vary, and exact equality of every
/// replica would reject a correct simulator; at p = 1 their hops per step still depend
/// on the configuration (a sweep) or on the random order (shuffled): J L is not an
/// integer.
#[test]
fn the_sweeps_and_shuffled_are_certified_by_a_t_test_at_any_p() {
    // By hand (DESIGN.md 2.4), L = 5: backward sweep N = 2,
    // J = p N (L-N) / ((L-1)(L - p N)) = 3/16 at p = 1/2 and 1/2 at p = 1 (J L = 5/2);
    // forward sweep N = 2, J = p N (L-N) / ((L-1)(L - p (L-N))) = 3/14 and 3/4 (J L =
    // 15/4); shuffled with one hole (N = 4) at p = 1, J = (1/L) sum_{k=1}^{L-1} 1/k! =
    // 41/120 (J L = 41/24); shuffled at p = 1/2 from the exact solver.
    let points = [
        (RingRule::BackwardSweep, 2, (1, 2), Some(3.0 / 16.0)),
        (RingRule::BackwardSweep, 2, (1, 1), Some(0.5)),
        (RingRule::ForwardSweep, 2, (1, 2), Some(3.0 / 14.0)),
        (RingRule::ForwardSweep, 2, (1, 1), Some(0.75)),
        (RingRule::Shuffled, 4, (1, 2), None),
        (RingRule::Shuffled, 4, (1, 1), Some(41.0 / 120.0)),
    ]
    .map(|(rule, n, p, j)| {
        let point = RingPoint::new(rule, 5, n, p).unwrap();
        if let Some(j) = j {
            assert_eq!(point.exact_flow().unwrap(), j, "{rule} p = {p:?}");
        }
        point
    });
    let budget = Budget {
        replicas: 64,
        steps: 20_000,
        burn_in: None,
        max_bias: DEFAULT_MAX_BIAS,
    };
    let cert = certify(&mut ReferenceLattice, &points, &budget, 12, ALPHA).unwrap();
    for r in &cert.results {
        assert_eq!(r.verdict, Verdict::Certified, "{}", cert.summary());
    }
}

/// A rule is declared deterministic at `p` ([`RingRule::is_deterministic`], which makes a
/// certificate use exact equality instead of a t test, DESIGN.md 4) exactly when, on
/// every ring, its exact kernel moves every recurrent configuration to one successor with
/// the same number of hops, `J L`: then every replica of a correct simulator reports `J`
/// exactly after its transient. Checked for every rule and p = 1/2, 1 (rule-184 at p = 1
/// only) over the rings L = 5, 6 (sublattice-parallel: 6 only, it needs an even ring),
/// N = 2 to 4, against the exact solver's closed classes and kernels. (One ring is not
/// enough: shuffled at p = 1 is deterministic on its recurrent states when no two
/// particles need be adjacent, N <= L/2, and not at L = 6, N = 4.) By hand (DESIGN.md
/// 2.4): at p = 1 the backward-ordered rule moves every cluster as a whole (N hops), the
/// forward-ordered rule crosses every gap (L - N hops); with coins neither is
/// deterministic.
#[test]
fn a_rule_is_deterministic_exactly_when_its_recurrent_steps_make_j_l_hops_each() {
    for &rule in RingRule::ALL {
        for p in [Rational::from((1, 2)), Rational::from(1)] {
            if rule == RingRule::Rule184 && p != 1 {
                continue;
            }
            let mut every_ring = true;
            for l in [5u32, 6] {
                if rule == RingRule::SublatticeParallel && l % 2 == 1 {
                    continue;
                }
                for n in 2..=4 {
                    let sol = solver::solve(rule, l, n, &p).unwrap();
                    every_ring &= sol.classes.iter().all(|class| {
                        let j_l = Rational::from(&class.flow * l);
                        class.states.iter().all(|&s| {
                            let k = rule.kernel(l, s, &p);
                            k.len() == 1 && j_l == k[0].hops
                        })
                    });
                }
            }
            assert_eq!(rule.is_deterministic(p == 1), every_ring, "{rule} p = {p}");
        }
    }
    // The hop counts of the ordered rules at p = 1, by hand (above): L = 6, N = 2.
    let one = Rational::from(1);
    for (rule, hops) in [
        (RingRule::BackwardOrdered, 2),
        (RingRule::ForwardOrdered, 4),
    ] {
        for s in asep_oracle::ring::configurations(6, 2).unwrap() {
            let k = rule.kernel(6, s, &one);
            assert_eq!(k.len(), 1, "{rule} from {s:b}");
            assert_eq!(k[0].hops, hops, "{rule} from {s:b}");
        }
    }
}
