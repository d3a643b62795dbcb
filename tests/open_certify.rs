//! Certification of open-chain simulators (DESIGN.md 2.8, section 4): an independent
//! open simulator written here is certified for every rule, current and profile; the
//! library's own open reference lattice too; every catalogued broken simulator is
//! rejected.
//!
//! Statistics: one Holm family per certificate (current + every site) at family-wise
//! `ALPHA = 1e-6`; with the fixed seeds below each verdict is deterministic, and at that
//! alpha a correct simulator is falsely rejected with probability at most 1e-6 per
//! certificate over the choice of seed.

// The open-chain modules are built with the `mpfr` feature only.
#![cfg(feature = "mpfr")]

use asep_oracle::certify::open::{certify_open, OpenPoint, OpenReferenceLattice, OpenReplica};
use asep_oracle::certify::{Budget, Certificate};
use asep_oracle::lattice::open::OpenRates;
use asep_oracle::models::open_law::OpenRule;
use asep_oracle::open::lattice::OpenRun;
use rand::Rng;
use rand_pcg::Pcg64;
use rug::Rational;

const ALPHA: f64 = 1e-6;
const SEED: u64 = 20_261_216;
/// 96 replicas of 200,000 steps: the power gate (90% power at `max_bias = 1e-2`, Bonferroni
/// over the 42 checkpoints) needs, at L = 6, about 1.1e7 replica steps for site 3 of the
/// ordered and sublattice rules (density 0.17; measured: the inconclusive messages of a
/// 64 x 160,000 run ask for up to 72 x 160,000), and at most 6.9e6 elsewhere. This budget is
/// 1.9e7, so that the gate is met with margin for any seed.
const BUDGET: Budget = Budget {
    replicas: 96,
    steps: 200_000,
    burn_in: None,
    max_bias: asep_oracle::certify::DEFAULT_MAX_BIAS,
};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Bug {
    None,
    /// Parallel: the entry looks at site 1 after the step's hops (a particle enters the
    /// site its predecessor just left), instead of at the start of the step.
    EntryIgnoresOccupancy,
    /// Forward-ordered: the exit is processed before the bulk (the rule's order is
    /// entry, bulk, exit).
    ExitFirst,
    /// alpha and beta swapped (random-sequential: the current is symmetric, the profile
    /// is not).
    SwappedRates,
    /// One site too many: L + 1 sites simulated, the first L reported.
    OffByOneLength,
    /// Backward-ordered: the entry before the bulk, so that the entered particle hops in
    /// the same step (the rule enters last).
    EnterAndHop,
    /// Wrong spread, right mean: the exits of the last `T/4` steps only, times 4 (an
    /// unbiased estimate with 4x the variance of the `T`-step current).
    QuarterRun,
    /// Wrong spread: every replica runs from the same seed (identical replicas).
    SharedSeed,
    /// Wrong profile spread, right mean: the occupation of the last `T/4` steps only,
    /// times 4 (the current is correct).
    QuarterProfile,
}

/// An open simulator independent of the library: `Vec<bool>` sites, its own `Pcg64`,
/// `f64` uniforms, parallel steps computed into a fresh vector.
struct Independent {
    bug: Bug,
    rng: Pcg64,
}

impl Independent {
    fn new(bug: Bug) -> Self {
        Independent {
            bug,
            rng: Pcg64::new(1, 1),
        }
    }
    fn u(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn chance(&mut self, x: f64) -> bool {
        self.u() < x
    }
    /// Bond b on the current configuration (0 entry, n exit, else hop b -> b+1, with
    /// sites 1..=n stored at 0..n); returns exits.
    fn bond(&mut self, s: &mut [bool], b: usize, a: f64, be: f64, p: f64) -> u64 {
        let n = s.len();
        if b == 0 {
            if !s[0] && self.chance(a) {
                s[0] = true;
            }
        } else if b == n {
            if s[n - 1] && self.chance(be) {
                s[n - 1] = false;
                return 1;
            }
        } else if s[b - 1] && !s[b] && self.chance(p) {
            s[b - 1] = false;
            s[b] = true;
        }
        0
    }
    fn step(&mut self, rule: OpenRule, s: &mut Vec<bool>, a: f64, be: f64, p: f64) -> u64 {
        let n = s.len();
        match rule {
            OpenRule::RandomSequential => {
                let mut e = 0;
                for _ in 0..=n {
                    let b = ((self.rng.next_u64() as u128 * (n as u128 + 1)) >> 64) as usize;
                    e += self.bond(s, b, a, be, p);
                }
                e
            }
            OpenRule::Parallel | OpenRule::Rule184 => {
                let old = s.clone();
                let mut new = old.clone();
                let mut e = 0;
                if old[n - 1] && self.chance(be) {
                    new[n - 1] = false;
                    e = 1;
                }
                for i in 0..n - 1 {
                    if old[i] && !old[i + 1] && self.chance(p) {
                        new[i] = false;
                        new[i + 1] = true;
                    }
                }
                let site1 = if self.bug == Bug::EntryIgnoresOccupancy {
                    new[0]
                } else {
                    old[0]
                };
                if !site1 && self.chance(a) {
                    new[0] = true;
                }
                *s = new;
                e
            }
            OpenRule::BackwardOrdered => {
                let mut e = self.bond(s, n, a, be, p);
                if self.bug == Bug::EnterAndHop {
                    e += self.bond(s, 0, a, be, p);
                }
                for b in (1..n).rev() {
                    e += self.bond(s, b, a, be, p);
                }
                if self.bug != Bug::EnterAndHop {
                    e += self.bond(s, 0, a, be, p);
                }
                e
            }
            OpenRule::ForwardOrdered => {
                let mut e = 0;
                if self.bug == Bug::ExitFirst {
                    e += self.bond(s, n, a, be, p);
                }
                for b in 0..n {
                    e += self.bond(s, b, a, be, p);
                }
                if self.bug != Bug::ExitFirst {
                    e += self.bond(s, n, a, be, p);
                }
                e
            }
            OpenRule::SublatticeParallel => {
                let mut e = 0;
                for b in (0..=n).filter(|b| b % 2 == 0) {
                    e += self.bond(s, b, a, be, p);
                }
                for b in (1..n).filter(|b| b % 2 == 1) {
                    e += self.bond(s, b, a, be, p);
                }
                e
            }
            _ => unreachable!("every open rule is listed"),
        }
    }
    fn run(&mut self, r: &OpenReplica<'_>) -> OpenRun {
        let seed = if self.bug == Bug::SharedSeed {
            SEED
        } else {
            r.seed
        };
        self.rng = Pcg64::new(
            (seed as u128) << 64 | (seed ^ 0x5851_F42D_4C95_7F2D) as u128,
            0xA02B_DBF7_BB3C_0A7A_C28F_A16A_64AB_F96F,
        );
        let (mut a, mut be, p) = r.rates;
        if self.bug == Bug::SwappedRates {
            std::mem::swap(&mut a, &mut be);
        }
        let l = r.point.l as usize + usize::from(self.bug == Bug::OffByOneLength);
        let mut s = vec![false; l];
        for _ in 0..r.burn_in {
            self.step(r.point.rule, &mut s, a, be, p);
        }
        let mut exits = 0;
        let mut occupation = vec![0u64; r.point.l as usize];
        for t in 0..r.steps {
            let e = self.step(r.point.rule, &mut s, a, be, p);
            if self.bug != Bug::QuarterRun || t >= r.steps - r.steps / 4 {
                exits += e;
            }
            if self.bug != Bug::QuarterProfile || t >= r.steps - r.steps / 4 {
                for (o, &x) in occupation.iter_mut().zip(&s) {
                    *o += x as u64;
                }
            }
        }
        if self.bug == Bug::QuarterRun {
            exits *= 4;
        }
        if self.bug == Bug::QuarterProfile {
            occupation.iter_mut().for_each(|o| *o *= 4);
        }
        OpenRun {
            exits,
            steps: r.steps,
            occupation,
        }
    }
}

fn point(rule: OpenRule, l: u64, a: (i64, i64), b: (i64, i64), p: (i64, i64)) -> OpenPoint {
    OpenPoint::new(
        rule,
        l,
        OpenRates {
            alpha: Rational::from(a),
            beta: Rational::from(b),
            p: Rational::from(p),
        },
    )
    .unwrap()
}

/// One point per rule: L = 6, alpha = 1/3, beta = 3/5, p = 3/4 (rule-184: p = 1).
fn points() -> Vec<OpenPoint> {
    OpenRule::ALL
        .iter()
        .map(|&rule| {
            let p = if rule == OpenRule::Rule184 {
                (1, 1)
            } else {
                (3, 4)
            };
            point(rule, 6, (1, 3), (3, 5), p)
        })
        .collect()
}

fn run(bug: Bug, pts: &[OpenPoint]) -> Certificate {
    let mut sim = Independent::new(bug);
    certify_open(
        &mut |r: &OpenReplica<'_>| sim.run(r),
        pts,
        &BUDGET,
        SEED,
        ALPHA,
        true,
    )
    .unwrap()
}

fn rejected(cert: &Certificate) -> Vec<String> {
    cert.results
        .iter()
        .filter(|r| r.verdict == asep_oracle::certify::Verdict::Rejected)
        .map(|r| r.label.clone())
        .collect()
}

#[test]
fn the_independent_open_simulator_is_certified_for_every_rule() {
    let cert = run(Bug::None, &points());
    println!("{}", cert.summary());
    assert_eq!(cert.results.len(), 6 * 7);
    cert.assert_certified();
    // The smallest relative bias of the current this budget detects (90% power), and the
    // variance test of every current against the exact kernel (L = 6), passed.
    for r in cert.results.iter().filter(|r| r.label.ends_with("current")) {
        let v = r
            .variance_test
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no variance test: {:?}", r.label, r.notes));
        println!(
            "{}: variance ratio {:.3}, p = {:.3e}, excess kurtosis {:.2e}",
            r.label, v.ratio, v.p_value, v.excess_kurtosis
        );
        assert!(!v.rejected, "{}", r.label);
        println!(
            "{}: detectable relative bias {:.4}",
            r.label, r.detectable_relative_bias
        );
        assert!(r.detectable_relative_bias < 0.02, "{}", r.label);
    }
}

#[test]
fn the_open_reference_lattice_is_certified_for_every_rule() {
    let cert = certify_open(
        &mut OpenReferenceLattice,
        &points(),
        &BUDGET,
        SEED + 1,
        ALPHA,
        true,
    )
    .unwrap();
    cert.assert_certified();
}

fn assert_rejected(bug: Bug, rule: OpenRule, pt: OpenPoint, what: &str) {
    assert_eq!(pt.rule, rule);
    let cert = run(bug, &[pt]);
    let bad = rejected(&cert);
    println!("{bug:?}: rejected {bad:?}");
    assert!(
        bad.iter().any(|l| l.contains(what)),
        "{bug:?} not rejected on {what}: {}",
        cert.summary()
    );
}

#[test]
fn entry_ignoring_occupancy_is_rejected() {
    let pt = point(OpenRule::Parallel, 6, (1, 3), (3, 5), (3, 4));
    assert_rejected(
        Bug::EntryIgnoresOccupancy,
        OpenRule::Parallel,
        pt,
        "current",
    );
}

#[test]
fn exit_before_the_bulk_is_rejected() {
    // Measured: the current of this broken chain is within 0.13% of the exact one (the
    // ordered currents are remarkably insensitive to where the boundary updates sit in
    // the order: tests/open_exact.rs), but site L's density is 2.5 times too high.
    let pt = point(OpenRule::ForwardOrdered, 6, (1, 3), (3, 5), (3, 4));
    assert_rejected(
        Bug::ExitFirst,
        OpenRule::ForwardOrdered,
        pt,
        "site 6 density",
    );
}

#[test]
fn swapped_rates_are_rejected_by_the_profile() {
    // The random-sequential current is symmetric in (alpha, beta): only the profile
    // sees the swap.
    let pt = point(OpenRule::RandomSequential, 6, (1, 3), (3, 5), (3, 4));
    let cert = run(Bug::SwappedRates, &[pt]);
    let bad = rejected(&cert);
    assert!(!bad.iter().any(|l| l.ends_with("current")), "{bad:?}");
    assert!(
        bad.iter().any(|l| l.contains("density")),
        "{}",
        cert.summary()
    );
}

#[test]
fn an_off_by_one_chain_length_is_rejected() {
    // In the maximal-current phase J_L depends on L like 1/L (in LD only exponentially
    // weakly: at L = 6, alpha = 1/3, beta = 3/5 the run above could not tell 6 from 7).
    let pt = point(OpenRule::BackwardOrdered, 4, (1, 1), (1, 1), (3, 4));
    assert_rejected(
        Bug::OffByOneLength,
        OpenRule::BackwardOrdered,
        pt,
        "current",
    );
}

#[test]
fn entering_and_hopping_in_one_step_is_rejected() {
    // As for the exit: the current barely moves (0.2% here), site 1's density is 62% low.
    let pt = point(OpenRule::BackwardOrdered, 6, (1, 3), (3, 5), (3, 4));
    assert_rejected(
        Bug::EnterAndHop,
        OpenRule::BackwardOrdered,
        pt,
        "site 1 density",
    );
}

/// The variance tests: the current only (no profile), one point per bug; 48 replicas of
/// 50,000 steps meet the power gate for the current (detectable relative bias below
/// 1e-2 at L = 6, parallel, measured in `wrong_spread_is_rejected_by_the_variance_test`).
const SPREAD_BUDGET: Budget = Budget {
    replicas: 48,
    steps: 50_000,
    burn_in: None,
    max_bias: asep_oracle::certify::DEFAULT_MAX_BIAS,
};

fn current_only(bug: Bug, pt: &OpenPoint) -> asep_oracle::certify::CheckpointResult {
    let mut sim = Independent::new(bug);
    let cert = certify_open(
        &mut |r: &OpenReplica<'_>| sim.run(r),
        std::slice::from_ref(pt),
        &SPREAD_BUDGET,
        SEED + 7,
        ALPHA,
        false,
    )
    .unwrap();
    println!("{bug:?}: {}", cert.summary());
    assert_eq!(cert.results.len(), 1);
    cert.results[0].clone()
}

#[test]
fn wrong_spread_is_rejected_by_the_variance_test() {
    use asep_oracle::certify::Verdict;
    let pt = point(OpenRule::Parallel, 6, (1, 3), (3, 5), (3, 4));
    // The correct simulator: certified, its spread consistent with the exact variance.
    let good = current_only(Bug::None, &pt);
    assert_eq!(good.verdict, Verdict::Certified, "{:?}", good.notes);
    let v = good.variance_test.as_ref().expect("L = 6: exact variance");
    assert!(
        !v.rejected && v.source.contains("exact open kernel"),
        "{v:?}"
    );
    println!(
        "correct: variance ratio {:.3}, detectable bias {:.4}",
        v.ratio, good.detectable_relative_bias
    );
    // Four times the variance and the right mean: the mean test cannot see it (its
    // p-value stays above the threshold: measured 2.7e-2), the variance test rejects
    // (measured s^2 / sigma^2 = 3.14, p = 5.3e-12; the expected ratio is 4).
    let quarter = current_only(Bug::QuarterRun, &pt);
    let v = quarter.variance_test.as_ref().unwrap();
    println!(
        "quarter run: mean p = {:.3e}, variance ratio {:.3}, p = {:.3e}",
        quarter.p_value, v.ratio, v.p_value
    );
    assert!(quarter.p_value > quarter.threshold, "the mean test alone");
    assert!(v.rejected && v.ratio > 2.0, "{v:?}");
    assert_eq!(quarter.verdict, Verdict::Rejected);
    // Identical replicas: sample variance 0 (measured 4.8e-26 relative, rounding), rejected
    // by the variance test (the mean test rejects too: its standard error is 0).
    let shared = current_only(Bug::SharedSeed, &pt);
    let v = shared.variance_test.as_ref().unwrap();
    println!("shared seed: variance ratio {:.3e}", v.ratio);
    assert!(v.rejected && v.ratio < 1e-12, "{v:?}"); // 0 up to rounding
    assert_eq!(shared.verdict, Verdict::Rejected);
}

#[test]
fn the_variance_reference_is_skipped_beyond_the_exact_kernel() {
    use asep_oracle::certify::open::VARIANCE_MAX_L;
    use asep_oracle::certify::VarianceReference;
    let pt = point(
        OpenRule::RandomSequential,
        VARIANCE_MAX_L + 2,
        (1, 3),
        (3, 5),
        (3, 4),
    );
    match pt.exit_variance(1000).unwrap() {
        VarianceReference::Skipped(why) => assert!(why.contains("L <= 10"), "{why}"),
        other => panic!("expected a skip: {other:?}"),
    }
}

#[test]
fn bad_open_input_is_named() {
    let r = OpenRates {
        alpha: Rational::from((3, 2)),
        beta: Rational::from(1),
        p: Rational::from(1),
    };
    let e = OpenPoint::new(OpenRule::Parallel, 6, r.clone()).unwrap_err();
    assert!(
        e.to_string().contains("alpha") && e.to_string().contains("1.5"),
        "{e}"
    );
    let ok = OpenRates {
        alpha: Rational::from((1, 2)),
        ..r
    };
    let e = OpenPoint::new(OpenRule::SublatticeParallel, 5, ok.clone()).unwrap_err();
    assert!(e.to_string().contains("L = 5"), "{e}");
    let e = OpenPoint::new(
        OpenRule::Rule184,
        4,
        OpenRates {
            p: Rational::from((1, 2)),
            ..ok
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("0.5"), "{e}");
}

#[test]
fn wrong_profile_spread_is_rejected_by_the_site_variance_test() {
    use asep_oracle::certify::Verdict;
    // Parallel, L = 6, 48 x 50,000 steps with the profile. The correct simulator: every
    // site's spread is consistent with its exact variance (the occupation count of the
    // site as an additive functional of the exact kernel). A simulator whose profile
    // has the right mean but 4x the variance (the last T/4 steps, times 4) is rejected,
    // by the variance tests, on the sites; its current stays certified.
    let pt = point(OpenRule::Parallel, 6, (1, 3), (3, 5), (3, 4));
    let certify = |bug: Bug| {
        let mut sim = Independent::new(bug);
        let cert = certify_open(
            &mut |r: &OpenReplica<'_>| sim.run(r),
            std::slice::from_ref(&pt),
            &SPREAD_BUDGET,
            SEED + 11,
            ALPHA,
            true,
        )
        .unwrap();
        println!("{bug:?}: {}", cert.summary());
        cert
    };
    let good = certify(Bug::None);
    assert_eq!(good.results.len(), 7);
    for r in &good.results[1..] {
        let v = r
            .variance_test
            .as_ref()
            .expect("L = 6: exact site variance");
        assert!(v.source.contains("occupation of site"), "{v:?}");
        assert!(!v.rejected, "{}: {v:?}", r.label);
        assert_ne!(r.verdict, Verdict::Rejected, "{}", r.label);
    }
    let bad = certify(Bug::QuarterProfile);
    assert_eq!(
        bad.results[0].verdict,
        Verdict::Certified,
        "the current is right"
    );
    let mut rejected_by_spread = 0;
    for r in &bad.results[1..] {
        let v = r.variance_test.as_ref().unwrap();
        println!(
            "{}: mean p = {:.3e}, variance ratio {:.3}, p = {:.3e}",
            r.label, r.p_value, v.ratio, v.p_value
        );
        if v.rejected {
            rejected_by_spread += 1;
            assert_eq!(r.verdict, Verdict::Rejected, "{}", r.label);
        }
    }
    // The expected ratio is 4 at every site (measured 2.9 to 4.2, p = 4e-10 to 8e-20, the
    // mean tests' p-values 0.18 to 0.85); every site is rejected by its spread.
    assert_eq!(rejected_by_spread, 6);
}
