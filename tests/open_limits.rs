//! Open chains: the limit laws (phase diagram) against finite-L exact currents, the
//! exact phase classification, and the generic scalar path (DESIGN.md 2.8).

// The open-chain modules are built with the `mpfr` feature only.
#![cfg(feature = "mpfr")]

use asep_oracle::lattice::open::OpenRates;
use asep_oracle::models::open_law::{OpenRule, Phase};
use asep_oracle::open::phase::{phase_exact, prove_limit, LimitValue};
use asep_oracle::open::{current_exact, solver};
use asep_oracle::scalar::{Exact, Interval, Real};
use asep_oracle::Calibration;
use rug::Rational;

fn q(n: i64, d: i64) -> Rational {
    Rational::from((n, d))
}

fn rates(a: Rational, b: Rational, p: Rational) -> OpenRates {
    OpenRates {
        alpha: a,
        beta: b,
        p,
    }
}

fn exact_limit(rule: OpenRule, r: &OpenRates) -> Rational {
    let e = |x: &Rational| Exact::new(x.clone());
    match rule
        .limit(&e(&r.alpha), &e(&r.beta), &e(&r.p))
        .unwrap()
        .current
    {
        Exact::Rational(j) => j,
        other => panic!("not rational: {other:?}"),
    }
}

#[test]
fn phases_are_decided_exactly_on_their_boundaries() {
    use Phase::*;
    let rs = OpenRule::RandomSequential;
    let par = OpenRule::Parallel;
    // Random-sequential, p = 3/4: alpha_c = 3/8.
    for (a, b, expect) in [
        (q(1, 4), q(1, 2), LowDensity),
        (q(1, 2), q(1, 4), HighDensity),
        (q(1, 4), q(1, 4), Coexistence),
        (q(3, 8), q(3, 8), MaximalCurrent), // alpha = alpha_c exactly: not below it
        (q(3, 8), q(1, 1), MaximalCurrent),
        (q(1, 1), q(1, 1), MaximalCurrent),
    ] {
        assert_eq!(
            phase_exact(rs, &rates(a.clone(), b.clone(), q(3, 4))),
            Some(expect),
            "{a} {b}"
        );
    }
    // Parallel, p = 3/4: alpha_c = 1 - sqrt(1/4) = 1/2, decided as (1 - alpha)^2 > 1 - p.
    assert_eq!(
        phase_exact(par, &rates(q(1, 2), q(1, 2), q(3, 4))),
        Some(MaximalCurrent)
    );
    assert_eq!(
        phase_exact(par, &rates(q(49, 100), q(49, 100), q(3, 4))),
        Some(Coexistence)
    );
    assert_eq!(
        phase_exact(par, &rates(q(49, 100), q(1, 2), q(3, 4))),
        Some(LowDensity)
    );
    // The ordered and sublattice rules share the parallel rule's alpha_c = 1 - sqrt(1-p)
    // (1/2 at p = 3/4), decided by the same polynomial condition.
    for rule in ORDERED {
        for (a, b, expect) in [
            (q(1, 2), q(1, 2), MaximalCurrent),
            (q(49, 100), q(49, 100), Coexistence),
            (q(49, 100), q(1, 2), LowDensity),
            (q(1, 1), q(49, 100), HighDensity),
        ] {
            assert_eq!(
                phase_exact(rule, &rates(a.clone(), b.clone(), q(3, 4))),
                Some(expect),
                "{rule} {a} {b}"
            );
        }
    }
}

/// The rules whose limit law was derived here and checked against the exact chain.
const ORDERED: [OpenRule; 3] = [
    OpenRule::BackwardOrdered,
    OpenRule::ForwardOrdered,
    OpenRule::SublatticeParallel,
];

fn exact_chain(rule: OpenRule, l: u32, r: &OpenRates) -> (Rational, Vec<Rational>) {
    let s = solver::solve(rule, l, r).unwrap();
    (s.current().unwrap(), s.profile().unwrap())
}

fn exact_bulk(rule: OpenRule, r: &OpenRates) -> Rational {
    let e = |x: &Rational| Exact::new(x.clone());
    match rule
        .limit(&e(&r.alpha), &e(&r.beta), &e(&r.p))
        .unwrap()
        .bulk
        .r
    {
        Exact::Rational(x) => x,
        other => panic!("not rational: {other:?}"),
    }
}

#[test]
fn ordered_and_sublattice_ld_hd_limits_match_the_exact_chain_to_many_digits() {
    // Deep in LD (alpha = 1/10, beta = 1, p = 3/4) and, mirrored, deep in HD: the exact
    // chain converges to the limit law exponentially in L, so at L = 10 it must agree to
    // many digits. J_LD = (1/10)(3/4 - 1/10) / ((3/4)(9/10)) = 13/135 (by hand).
    let p = q(3, 4);
    let ld = rates(q(1, 10), q(1, 1), p.clone());
    let hd = rates(q(1, 1), q(1, 10), p.clone());
    for rule in ORDERED {
        for r in [&ld, &hd] {
            let lim = exact_limit(rule, r);
            assert_eq!(lim, q(13, 135), "{rule}");
            let d: Vec<f64> = [4u32, 6, 8]
                .iter()
                .map(|&l| (exact_chain(rule, l, r).0 - &lim).to_f64())
                .collect();
            println!("{rule} {}/{}: J_L - J, L = 4, 6, 8: {d:?}", r.alpha, r.beta);
            // Exponential: the difference falls by more than 10x per two sites
            // (measured: 1.9e-5 -> 6.4e-7 -> 3.4e-8).
            for w in d.windows(2) {
                assert!(
                    w[0] > 0.0 && w[1] > 0.0 && w[1] < w[0] / 10.0,
                    "{rule}: {d:?}"
                );
            }
        }
    }
    // One L = 10 chain per boundary (the three rules share the current exactly,
    // tests/open_exact.rs): 8 digits, |J_10 - J| / J < 1e-7 (measured 2.1e-8).
    for (rule, r) in [
        (OpenRule::BackwardOrdered, &ld),
        (OpenRule::SublatticeParallel, &hd),
    ] {
        let (j, prof) = exact_chain(rule, 10, r);
        let lim = exact_limit(rule, r);
        let rel = ((j - &lim) / &lim).to_f64();
        println!("{rule} L = 10: (J_L - J)/J = {rel:.3e}");
        assert!(rel > 0.0 && rel < 1e-7, "{rule}: {rel}");
        // The bulk density is reached at the boundary the phase is limited by: site 1
        // in LD, site L in HD (backward LD: alpha/p = 2/15 by hand).
        let bulk = exact_bulk(rule, r);
        let (site, expect) = if r == &ld {
            (&prof[0], q(2, 15))
        } else {
            // Sublattice HD: the even site L carries the backward HD density
            // (p - beta)/(p (1 - beta)) = (13/20)/(27/40) = 26/27 (by hand); the
            // shipped bulk is the mean with the odd sites' 1 - beta/p = 13/15.
            assert_eq!(bulk, (q(26, 27) + q(13, 15)) / 2u32);
            (&prof[9], q(26, 27))
        };
        if rule == OpenRule::BackwardOrdered {
            assert_eq!(bulk, expect);
        }
        let dev = (site.clone() - &expect).to_f64().abs();
        println!("{rule} L = 10: boundary-site density - bulk = {dev:.3e}");
        assert!(dev < 1e-6, "{rule}: {dev}");
    }
}

#[test]
fn ordered_and_sublattice_bulk_densities_match_the_exact_profiles() {
    // LD at alpha = 1/5, beta = 3/5, p = 3/4, L = 8: the exact profile at the entry
    // side against the limit's bulk densities (by hand: backward alpha/p = 4/15,
    // forward alpha (1-p)/(p (1-alpha)) = 1/12, sublattice odd 1/12, even 4/15, mean
    // 7/40). The deviation grows towards the exit (the LD boundary layer at the exit
    // decays like 2^-(L-i) here); at sites 1 and 2 of L = 8 it is at most 2.4e-4
    // (measured), so the bound is 5e-4: the two sublattice values differ by 0.18.
    let r = rates(q(1, 5), q(3, 5), q(3, 4));
    let cases = [
        (OpenRule::BackwardOrdered, q(4, 15), q(4, 15), q(4, 15)),
        (OpenRule::ForwardOrdered, q(1, 12), q(1, 12), q(1, 12)),
        (OpenRule::SublatticeParallel, q(7, 40), q(1, 12), q(4, 15)),
    ];
    for (rule, bulk, odd, even) in cases {
        assert_eq!(exact_bulk(rule, &r), bulk, "{rule}");
        let (_, prof) = exact_chain(rule, 8, &r);
        for (i, rho) in prof.iter().take(2).enumerate() {
            let want = if i % 2 == 0 { &odd } else { &even };
            let dev = (rho.clone() - want).to_f64().abs();
            assert!(dev < 5e-4, "{rule} site {}: {rho} vs {want}", i + 1);
        }
    }
    // The forward bulk is the particle-hole mirror of the backward one (HD at beta = 1/5
    // of backward is 1 minus forward LD at alpha = 1/5): 1 - 1/12 against
    // (p - beta)/(p (1 - beta)) = (11/20)/(3/5) = 11/12.
    let hd = rates(q(3, 5), q(1, 5), q(3, 4));
    assert_eq!(exact_bulk(OpenRule::BackwardOrdered, &hd), q(11, 12));
    assert_eq!(exact_bulk(OpenRule::ForwardOrdered, &hd), q(11, 15));
}

#[test]
fn ordered_and_sublattice_mc_and_coexistence_converge_like_one_over_l() {
    // MC at alpha = beta = 1, p = 3/4: J = p/(1+s)^2 = (3/4)/(9/4) = 1/3 (s = 1/2), bulk
    // 1/(1+s) = 2/3 for backward-ordered. J_L approaches from above like c/L: L (J_L - J)
    // falls slowly and settles (exact: 0.83, 0.74, 0.65, 0.61 at L = 2, 4, 6, 8).
    let mc = rates(q(1, 1), q(1, 1), q(3, 4));
    for rule in ORDERED {
        assert_eq!(exact_limit(rule, &mc), q(1, 3), "{rule}");
        let s: Vec<f64> = [2u32, 4, 6, 8]
            .iter()
            .map(|&l| ((exact_chain(rule, l, &mc).0 - q(1, 3)) * l).to_f64())
            .collect();
        println!("{rule} MC: L (J_L - J), L = 2, 4, 6, 8: {s:?}");
        for w in s.windows(2) {
            assert!(w[1] > 0.0 && w[1] < w[0], "{rule}: {s:?}");
        }
        // 1/L, not faster: from L = 2 to 8 the difference falls 4x less one third, so
        // L (J_L - J) keeps more than half its L = 2 value (an exponential or 1/L^2
        // approach would not).
        assert!(s[3] > s[0] / 2.0, "{rule}: {s:?}");
    }
    assert_eq!(exact_bulk(OpenRule::BackwardOrdered, &mc), q(2, 3));
    assert_eq!(exact_bulk(OpenRule::ForwardOrdered, &mc), q(1, 3));
    assert_eq!(exact_bulk(OpenRule::SublatticeParallel, &mc), q(1, 2));
    // Coexistence alpha = beta = 1/5 < alpha_c = 1/2: J_L -> J_LD = 11/60 from below.
    let co = rates(q(1, 5), q(1, 5), q(3, 4));
    assert_eq!(exact_limit(OpenRule::BackwardOrdered, &co), q(11, 60));
    let d: Vec<f64> = [4u32, 6, 8]
        .iter()
        .map(|&l| (exact_chain(OpenRule::BackwardOrdered, l, &co).0 - q(11, 60)).to_f64())
        .collect();
    println!("backward-ordered coexistence J_L - J, L = 4, 6, 8: {d:?}");
    for w in d.windows(2) {
        assert!(w[0] < 0.0 && w[1] < 0.0 && w[1].abs() < w[0].abs(), "{d:?}");
    }
}

#[test]
fn random_sequential_limits_are_approached_at_the_dehp_rates() {
    let p = q(3, 4);
    // MC: L (J_L / (p/4) - 1) -> 3/2 (DEHP 1993), the correction being O(1/L).
    let mc = rates(q(1, 1), q(9, 10), p.clone());
    assert_eq!(exact_limit(OpenRule::RandomSequential, &mc), q(3, 16));
    let mut previous = f64::INFINITY;
    for l in [250u64, 1000, 4000] {
        let j = current_exact(OpenRule::RandomSequential, l, &mc)
            .unwrap()
            .unwrap();
        let scaled = ((j / q(3, 16) - 1u32) * l).to_f64();
        let err = (scaled - 1.5).abs();
        println!("MC L = {l}: L (J/J_inf - 1) = {scaled:.6}");
        // The next correction is O(1/L): measured L err = 0.94 at L = 250, 1000, 4000.
        assert!(
            err < previous && err * (l as f64) < 1.0,
            "L = {l}: {scaled}"
        );
        previous = err;
    }
    // LD: J_L - J_LD > 0, falling geometrically (the ratio per doubling of L shrinks).
    // (beta = 3/5: off the product line alpha + beta = p, where J_L = J_LD exactly.)
    let ld = rates(q(1, 4), q(3, 5), p.clone());
    let lim = exact_limit(OpenRule::RandomSequential, &ld);
    assert_eq!(lim, q(1, 4) * (q(3, 4) - q(1, 4)) / q(3, 4));
    let d: Vec<f64> = [20u64, 40, 80]
        .iter()
        .map(|&l| {
            (current_exact(OpenRule::RandomSequential, l, &ld)
                .unwrap()
                .unwrap()
                - &lim)
                .to_f64()
        })
        .collect();
    println!("LD differences at L = 20, 40, 80: {d:?}");
    assert!(d.iter().all(|&x| x > 0.0));
    // Exponential decay: a power law would keep the ratio per doubling constant.
    assert!(d[1] / d[0] < 0.1 && d[2] / d[1] < d[1] / d[0] / 4.0);
    // Coexistence: J_L -> J_LD from below like c / L (L (J_L - J_LD) settles).
    let co = rates(q(1, 4), q(1, 4), p);
    let lim = exact_limit(OpenRule::RandomSequential, &co);
    let s: Vec<f64> = [500u64, 1000, 2000]
        .iter()
        .map(|&l| {
            ((current_exact(OpenRule::RandomSequential, l, &co)
                .unwrap()
                .unwrap()
                - &lim)
                * l)
                .to_f64()
        })
        .collect();
    println!("coexistence L (J_L - J_LD) at L = 500, 1000, 2000: {s:?}");
    assert!(s.iter().all(|&x| x < 0.0));
    assert!((s[2] - s[1]).abs() < (s[1] - s[0]).abs());
}

#[test]
fn parallel_limits_are_approached_by_the_exact_chain() {
    let p = q(3, 4);
    // LD: from below, geometrically (exact chains L = 2..10; the differences at even L
    // fall by a factor of more than 4 per two sites).
    let ld = rates(q(1, 5), q(3, 5), p.clone());
    let lim = exact_limit(OpenRule::Parallel, &ld);
    assert_eq!(lim, q(1, 5) * (q(3, 4) - q(1, 5)) / (q(3, 4) - q(1, 25)));
    let d: Vec<f64> = (2..=10u32)
        .step_by(2)
        .map(|l| {
            (solver::solve(OpenRule::Parallel, l, &ld)
                .unwrap()
                .current()
                .unwrap()
                - &lim)
                .to_f64()
        })
        .collect();
    println!("parallel LD J_L - J_LD, L = 2, 4, ..., 10: {d:?}");
    for w in d.windows(2) {
        assert!(
            w[0] < 0.0 && w[1] < 0.0 && w[1].abs() < w[0].abs() / 4.0,
            "{d:?}"
        );
    }
    // MC: from above, slowly (DESIGN.md 2.8); J_MC = (1 - sqrt(1/4))/2 = 1/4 at p = 3/4.
    let mc = rates(q(1, 1), q(1, 1), p);
    assert_eq!(exact_limit(OpenRule::Parallel, &mc), q(1, 4));
    let d: Vec<f64> = (2..=10u32)
        .step_by(2)
        .map(|l| {
            (solver::solve(OpenRule::Parallel, l, &mc)
                .unwrap()
                .current()
                .unwrap()
                - q(1, 4))
            .to_f64()
        })
        .collect();
    println!("parallel MC J_L - J_MC, L = 2, 4, ..., 10: {d:?}");
    for w in d.windows(2) {
        assert!(w[1] > 0.0 && w[1] < w[0], "{d:?}");
    }
}

#[test]
fn limit_law_is_one_generic_path() {
    // The interval enclosure at 128 bits contains the exact (rational) LD current and
    // bulk density, and the f64 evaluation lies within 4 ulp of it (five correctly
    // rounded operations; this is a sanity bound, not the accuracy contract).
    let (a, b, p) = (q(1, 5), q(3, 5), q(3, 4));
    for rule in [OpenRule::RandomSequential, OpenRule::Parallel]
        .into_iter()
        .chain(ORDERED)
    {
        let e = |x: &Rational| Exact::new(x.clone());
        let ex = rule.limit(&e(&a), &e(&b), &e(&p)).unwrap();
        let (Exact::Rational(j), Exact::Rational(rho)) = (ex.current, ex.bulk.r) else {
            panic!("rational limit expected")
        };
        let iv = |x: &Rational| Interval::from_rational(128, x);
        let il = rule.limit(&iv(&a), &iv(&b), &iv(&p)).unwrap();
        assert!(*il.current.lo() <= j && j <= *il.current.hi());
        assert!(*il.bulk.r.lo() <= rho && rho <= *il.bulk.r.hi());
        let f = rule.limit(&a.to_f64(), &b.to_f64(), &p.to_f64()).unwrap();
        let ulp = |x: f64| f64::EPSILON * x.abs();
        assert!(
            (f.current - j.to_f64()).abs() <= 4.0 * ulp(j.to_f64()),
            "{rule}"
        );
        assert_eq!(f.phase, Phase::LowDensity);
        // f32 through the same code: within 8 f32 ulps of the exact value (a sanity bound).
        let g = rule
            .limit(
                &(a.to_f64() as f32),
                &(b.to_f64() as f32),
                &(p.to_f64() as f32),
            )
            .unwrap();
        let jf = j.to_f64() as f32;
        assert!(
            (g.current - jf).abs() <= 8.0 * f32::EPSILON * jf,
            "{rule}: {} vs {jf}",
            g.current
        );
    }
    // MC of parallel at p = 3/4 through MPFR proved digits: (1 - 1/2)/2 = 1/4 exactly
    // would be a rounding boundary; at p = 1/2 it is (1 - sqrt(1/2))/2.
    let mc = rates(q(1, 1), q(1, 1), q(1, 2));
    let v = prove_limit(OpenRule::Parallel, &mc, LimitValue::Current, None, 30)
        .unwrap()
        .unwrap();
    // (1 - sqrt(1/2)) / 2 = 0.146446609406726237799577818947... (mpmath, 30 digits).
    assert_eq!(v.decimal, "0.146446609406726237799577818948");
    // The calibrated bulk density of MC (bulk 1/2) is rho* = 1 - 1/sqrt(2) under the
    // paper's f (DESIGN.md 2.5).
    let c = prove_limit(
        OpenRule::Parallel,
        &mc,
        LimitValue::CalibratedBulkDensity(Calibration::Linear),
        None,
        20,
    )
    .unwrap()
    .unwrap();
    assert_eq!(c.decimal, "0.29289321881345247560");
    let _ = Real::to_f64_approx(&1.0f64);
}

#[test]
fn ordered_and_parallel_mc_approach_the_limit_at_the_half_line_rate() {
    // The rooms' finite-L recursion reaches L = 2000. In MC (alpha = beta = 1, p = 3/4,
    // J = 1/3 ordered and 1/4 parallel: rational limits, so the ratio is exact) the
    // ordered current behaves like DEHP's, J_L = J (1 + 3/(2L) + O(1/L^2)): the
    // recursion is a walk on the half line with step weights (2-p, 1, 1-p), whose
    // L^(-3/2) return law gives 3/(2L) as in DEHP 1993 (derived here). The parallel map
    // x / (1 + x) turns it into J (1 + 3 (1+s) / (4L)), 3(1+s)/4 = 9/8 at p = 3/4
    // (s = 1/2). Measured (printed): ordered 1.50867 / 1.50216 / 1.50108, parallel
    // 1.12980 / 1.12620 / 1.12560 at L = 250 / 1000 / 2000.
    let r = rates(q(1, 1), q(1, 1), q(3, 4));
    for (rule, target) in [
        (OpenRule::BackwardOrdered, 1.5),
        (OpenRule::Parallel, 1.125),
    ] {
        let j_inf = exact_limit(rule, &r);
        let mut last = f64::INFINITY;
        let mut s = Vec::new();
        for l in [250u64, 1000, 2000] {
            let j = current_exact(rule, l, &r).unwrap().unwrap();
            let scaled = (Rational::from(&j / &j_inf) - 1u32) * l;
            let x = scaled.to_f64();
            s.push(x);
            // O(1/L^2) corrections: within 6/L of the target, from above, shrinking.
            assert!(
                x > target && x - target < 6.0 / l as f64,
                "{rule} L = {l}: {x}"
            );
            assert!(x < last);
            last = x;
        }
        println!("{rule} MC: L (J_L/J - 1), L = 250, 1000, 2000: {s:?}");
    }
}

#[test]
fn calibrated_bulk_density_inverts_the_ring_calibration_in_every_phase() {
    // The calibrated view (issue 14 item 4): the bulk density of each phase mapped
    // through the ring calibration's inverse, rho_rw with rho_rw f(rho_rw) = rho_bulk
    // (the paper's linear f(rho) = 2 - rho, DESIGN.md 2.5), and the identity
    // calibration returns the bulk itself. Checked in 256-bit intervals: the enclosure of
    // rho_rw (2 - rho_rw) meets the enclosure of the bulk density, for every rule with a
    // limit law in each of its phases, and rho_rw lies in [0, 1].
    let bits = 256;
    let iv = |x: &Rational| Interval::from_rational(bits, x);
    let points = [
        (q(1, 10), q(1, 1), q(3, 4)), // LD
        (q(1, 1), q(1, 10), q(3, 4)), // HD
        (q(1, 1), q(1, 1), q(3, 4)),  // MC
        (q(1, 5), q(1, 5), q(3, 4)),  // coexistence
        (q(1, 10), q(1, 1), q(1, 1)), // LD at p = 1
    ];
    let mut phases = std::collections::HashSet::new();
    for &rule in OpenRule::ALL {
        if !rule.has_limit() {
            continue;
        }
        for (a, b, p) in &points {
            if rule == OpenRule::Rule184 && *p != 1 {
                continue;
            }
            let r = rates(a.clone(), b.clone(), p.clone());
            let phase = phase_exact(rule, &r).unwrap();
            phases.insert(phase);
            let lim = rule.limit_in(phase, &iv(a), &iv(b), &iv(p)).unwrap();
            let rw = lim.calibrated_density(Calibration::Linear).unwrap();
            let back = rw.clone() * &(rw.int(2) - &rw);
            let bulk = &lim.bulk.r;
            assert!(
                back.lo() <= bulk.hi() && bulk.lo() <= back.hi(),
                "{rule} {phase:?}: rho_rw (2 - rho_rw) = [{}, {}] vs bulk [{}, {}]",
                back.lo(),
                back.hi(),
                bulk.lo(),
                bulk.hi()
            );
            assert!(*rw.lo() >= 0 && *rw.hi() <= 1, "{rule} {phase:?}");
            let id = lim.calibrated_density(Calibration::Identity).unwrap();
            assert!(
                id.lo() <= bulk.hi() && bulk.lo() <= id.hi(),
                "{rule} {phase:?}"
            );
        }
    }
    assert_eq!(phases.len(), 4, "every phase visited: {phases:?}");
}
