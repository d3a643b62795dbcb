//! The rule registry's shared contract (src/models/mod.rs): what every rule answers
//! through [`RingRule`] and [`Model`] beyond its own formulas, read where a user meets it
//! (a certificate's burn-in advice, the checks of a ring and of `p`, the names in
//! messages, the particle-hole symmetry).
//!
//! Statistics: `ALPHA = 1e-6` (the certification's family-wise level); the replica flows
//! are written by hand, so the verdicts are deterministic.
#![cfg(feature = "mpfr")]

use asep_oracle::certify::{certify_checkpoints, Method, RingPoint, Verdict};
use asep_oracle::{Model, RingRule};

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
