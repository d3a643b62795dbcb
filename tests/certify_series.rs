//! Issue 11 section 3: certification of single long runs from per-step hop counts
//! (`certify_series`: MSER-5 cut, batch means of at least 10 L^{3/2} steps, the power
//! gate, the variance test of the batch means).
//!
//! Statistical conventions: the runs come from the library's reference lattice stepped
//! one step at a time (`RingRule::step`, generator `Pcg64Mcg` from `replica_rng` with
//! fixed seeds), targets are the exact finite-ring flows, and verdicts are taken at the
//! named family-wise `ALPHA` (Holm over the mean and variance tests).
#![cfg(feature = "mpfr")]

use asep_oracle::certify::{
    certify_checkpoints, certify_series, min_batch_steps, HopSeries, RingPoint, SeriesOptions,
    Verdict, DEFAULT_ALPHA,
};
use asep_oracle::lattice::{replica_rng, Coin, Ring};
use asep_oracle::models::RingRule;
use rug::Rational;

/// The family-wise level of every verdict here.
const ALPHA: f64 = DEFAULT_ALPHA;

/// How a run starts.
#[derive(Clone, Copy)]
enum Start {
    /// The rule's exact stationary sample.
    Stationary,
    /// All particles in one jam (cells 0 .. N-1): a long transient.
    Jam,
}

/// Per-step hop counts of the reference lattice at `point` from `start` (seed `seed`),
/// through `phases` of `(hop probability, steps)` run one after the other on the same
/// ring (one phase at the point's p for a correct run).
fn hops(point: &RingPoint, start: Start, phases: &[(f64, u64)], seed: u64) -> Vec<u64> {
    let mut rng = replica_rng(seed);
    let mut ring = match start {
        Start::Stationary => {
            let mut ring = Ring::empty(point.l).unwrap();
            point
                .rule
                .sample(&mut ring, point.n as usize, phases[0].0, &mut rng);
            ring
        }
        Start::Jam => Ring::from_bits(point.l as u32, (1u64 << point.n) - 1).unwrap(),
    };
    let mut out = Vec::new();
    for &(p, steps) in phases {
        let coin = Coin::new(p).unwrap();
        for _ in 0..steps {
            out.push(point.rule.step(&mut ring, &coin, &mut rng));
        }
    }
    out
}

/// [`hops`] as a [`HopSeries`] of one phase.
fn run(point: &RingPoint, p: f64, start: Start, steps: u64, seed: u64) -> HopSeries {
    HopSeries::from_hops(seed.to_string(), &hops(point, start, &[(p, steps)], seed))
}

fn pt(rule: RingRule, l: u64, n: u64, p: (i64, i64)) -> RingPoint {
    RingPoint::new(rule, l, n, Rational::from(p)).unwrap()
}

#[test]
fn a_correct_long_run_is_certified_with_the_variance_test() {
    // Parallel L = 12, N = 4, p = 3/4: C(12, 4) = 495 states, so the batch means'
    // variance is tested against the exact kernel's variance of a 420-step hop count.
    let point = pt(RingRule::Parallel, 12, 4, (3, 4));
    let series = run(&point, 0.75, Start::Stationary, 1_000_000, 1);
    let cert = certify_series(&point, &[series], &SeriesOptions::default(), ALPHA).unwrap();
    eprintln!("{}", cert.summary());
    assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
    assert_eq!(cert.batch_steps, min_batch_steps(12));
    let r = &cert.certificate.results[0];
    assert!(r.variance_test.is_some(), "{}", cert.summary());
    assert!(cert.summary().contains("MSER-5"));
    assert!(cert.effective_sample_size > 0.0);
}

#[test]
fn several_random_sequential_runs_are_certified_against_dem() {
    // Random-sequential L = 50, N = 15, p = 3/4 (C(50, 15) states: the variance test of
    // the batch means uses Derrida-Evans-Mukamel's rate); four runs of 400,000 steps.
    let point = pt(RingRule::RandomSequential, 50, 15, (3, 4));
    let runs: Vec<HopSeries> = (0..4)
        .map(|s| run(&point, 0.75, Start::Stationary, 400_000, 10 + s))
        .collect();
    let cert = certify_series(&point, &runs, &SeriesOptions::default(), ALPHA).unwrap();
    eprintln!("{}", cert.summary());
    assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
    let v = cert.certificate.results[0].variance_test.as_ref().unwrap();
    assert!(v.source.contains("Derrida-Evans-Mukamel"), "{}", v.source);
    assert_eq!(cert.runs.len(), 4);
}

#[test]
fn an_uncut_transient_is_found_and_cut() {
    // A run whose first 50,000 steps are a warm-up at p = 1/4 (flow far below the exact
    // one at 3/4), then 1,000,000 steps at p = 3/4 on the same ring: MSER-5 must cut the
    // warm-up (and the relaxation after it, about L^1.5 = 42 steps), after which the run
    // is certified; the same batches taken from step 0 are rejected.
    let point = pt(RingRule::Parallel, 12, 4, (3, 4));
    let warm = 50_000;
    let all = hops(
        &point,
        Start::Stationary,
        &[(0.25, warm), (0.75, 1_000_000)],
        2,
    );
    let series = HopSeries::from_hops("warm-up", &all);
    let cert = certify_series(&point, &[series], &SeriesOptions::default(), ALPHA).unwrap();
    assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
    let cut = cert.runs[0].cut;
    assert!((warm..warm + 1_000).contains(&cut), "cut {cut}");
    assert!(cert
        .summary()
        .contains(&format!("cut {cut} of 1050000 steps")));
    // Uncut: batches of the same length from step 0.
    let b = cert.batch_steps as usize;
    let flows: Vec<f64> = all
        .chunks_exact(b)
        .map(|c| c.iter().sum::<u64>() as f64 / (12.0 * b as f64))
        .collect();
    let uncut =
        certify_checkpoints(&[point.checkpoint_of_run(flows, b as u64).unwrap()], ALPHA).unwrap();
    assert_eq!(uncut.verdict(), Verdict::Rejected, "{}", uncut.summary());

    // A natural transient: parallel L = 60, N = 20, p = 1/2 from one jam (cells 0..19).
    // Reference figures of this seed: cut 35 steps, certified.
    let point = pt(RingRule::Parallel, 60, 20, (1, 2));
    let series = run(&point, 0.5, Start::Jam, 2_000_000, 2);
    let cert = certify_series(&point, &[series], &SeriesOptions::default(), ALPHA).unwrap();
    assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
    assert!(cert.runs[0].cut > 0, "{:?}", cert.runs);
}

#[test]
fn a_biased_run_is_rejected() {
    // The coin 1% too likely to hop (relative).
    let point = pt(RingRule::Parallel, 12, 4, (3, 4));
    let series = run(&point, 0.75 * 1.01, Start::Stationary, 1_000_000, 3);
    let cert = certify_series(&point, &[series], &SeriesOptions::default(), ALPHA).unwrap();
    eprintln!("{}", cert.summary());
    assert_eq!(cert.verdict(), Verdict::Rejected, "{}", cert.summary());
}

#[test]
fn a_too_short_run_is_inconclusive() {
    // 3,000 steps at L = 12 are 7 batches of 420 steps: fewer than 10.
    let point = pt(RingRule::Parallel, 12, 4, (3, 4));
    let series = run(&point, 0.75, Start::Stationary, 3_000, 4);
    let cert = certify_series(&point, &[series], &SeriesOptions::default(), ALPHA).unwrap();
    assert_eq!(cert.verdict(), Verdict::Inconclusive, "{}", cert.summary());
    assert_eq!(cert.batches, 7);
    let r = &cert.certificate.results[0];
    assert_eq!(r.steps_needed, Some(4200));
    assert!(
        cert.summary()
            .contains("7 batches of 420 steps after the cuts, fewer than the 10"),
        "{}",
        cert.summary()
    );
    assert!(cert.check().is_err());
    // Enough batches but not the power: 30 batches (12,600 steps) detect about 3% only.
    let series = run(&point, 0.75, Start::Stationary, 12_600, 5);
    let cert = certify_series(&point, &[series], &SeriesOptions::default(), ALPHA).unwrap();
    assert_eq!(cert.verdict(), Verdict::Inconclusive, "{}", cert.summary());
    let needed = cert.certificate.results[0].steps_needed.unwrap();
    assert!(needed > 12_600 && needed.is_multiple_of(420), "{needed}");
    assert!(
        cert.summary().contains("batches of 420 steps"),
        "{}",
        cert.summary()
    );
    // The advice is in batches of this run: the replica checkpoint's advice ("replicas
    // of the same length") is replaced, the other notes (the variance test's) kept.
    let notes = &cert.certificate.results[0].notes;
    let advice: Vec<&String> = notes
        .iter()
        .filter(|n| n.starts_with("inconclusive:"))
        .collect();
    assert_eq!(advice.len(), 1, "{notes:?}");
    assert!(
        advice[0].contains("at the measured batch variance about"),
        "{notes:?}"
    );
    assert!(!cert.summary().contains("replicas of the same length"));
    assert!(
        notes.iter().any(|n| n.starts_with("variance test")),
        "{notes:?}"
    );
}

#[test]
fn a_run_still_drifting_past_its_half_is_left_out() {
    // Rule-184 L = 10, N = 3 (every relaxed step moves 3 particles): a run at 1 hop per
    // step for its first 60% is not relaxed by its half (MSER-5's cut lands at 60%), so
    // it is left out, and the certificate of the other, relaxed run is inconclusive.
    let point = RingPoint::new(RingRule::Rule184, 10, 3, Rational::from(1)).unwrap();
    let mut drifting = vec![1u64; 6_000];
    drifting.extend([3u64; 4_000]);
    let good = HopSeries::from_hops("good", &[3u64; 10_000]);
    let bad = HopSeries::from_hops("drifting", &drifting);
    let cert = certify_series(
        &point,
        &[good.clone(), bad],
        &SeriesOptions::default(),
        ALPHA,
    )
    .unwrap();
    assert!(cert.runs[1].cut_failed && !cert.runs[0].cut_failed);
    assert_eq!(cert.runs[1].batches, 0);
    assert_eq!(cert.verdict(), Verdict::Inconclusive, "{}", cert.summary());
    assert!(
        cert.summary().contains("lies in the second half"),
        "{}",
        cert.summary()
    );
    // The relaxed run alone: exact equality of every batch with J = 3/10, certified.
    let cert = certify_series(&point, &[good], &SeriesOptions::default(), ALPHA).unwrap();
    assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
    // Bad input: more hops than the rule allows, no runs, a short batch length.
    let err = certify_series(
        &point,
        &[HopSeries::from_hops("x", &[3, 4])],
        &SeriesOptions::default(),
        ALPHA,
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("run x: a step with 4 hops"),
        "{err}"
    );
    assert!(certify_series(&point, &[], &SeriesOptions::default(), ALPHA).is_err());
    let short = SeriesOptions {
        batch_steps: Some(100),
        ..SeriesOptions::default()
    };
    let err = certify_series(
        &point,
        &[HopSeries::from_hops("y", &[3; 100])],
        &short,
        ALPHA,
    )
    .unwrap_err();
    assert!(err.to_string().contains("batch steps"), "{err}");
}

#[test]
fn ring_points_take_p_in_any_exact_form_and_sweep_densities() {
    let a = RingPoint::new(RingRule::Parallel, 20, 6, (3, 4)).unwrap();
    assert_eq!(a.p, Rational::from((3, 4)));
    assert_eq!(
        a,
        RingPoint::new(RingRule::Parallel, 20, 6, "0.75").unwrap()
    );
    assert_eq!(a, RingPoint::new(RingRule::Parallel, 20, 6, "3/4").unwrap());
    assert_eq!(a, RingPoint::new(RingRule::Parallel, 20, 6, 0.75).unwrap());
    // An f64 is its exact binary value: 0.9 is not 9/10.
    let b = RingPoint::new(RingRule::Parallel, 20, 6, 0.9).unwrap();
    assert_ne!(b.p, Rational::from((9, 10)));
    let err = RingPoint::new(RingRule::Parallel, 20, 6, "0.9x").unwrap_err();
    assert!(err.to_string().contains("0.9x"), "{err}");
    assert!(RingPoint::new(RingRule::Parallel, 20, 6, (3, 0)).is_err());
    // All N of L = 10: N = 1 .. 9.
    let all = RingPoint::sweep(RingRule::Parallel, 10, "0.5").unwrap();
    assert_eq!(
        all.iter().map(|q| q.n).collect::<Vec<_>>(),
        (1..10).collect::<Vec<_>>()
    );
    // Densities: N = round(rho L), repeated N once; 0.3 and 0.31 both give N = 6 at L = 20.
    let some = RingPoint::at_densities(RingRule::Parallel, 20, (9, 10), &[0.3, 0.31, 0.5]).unwrap();
    assert_eq!(some.iter().map(|q| q.n).collect::<Vec<_>>(), [6, 10]);
    for bad in [0.0, 1.0, f64::NAN, 0.01] {
        assert!(
            RingPoint::at_densities(RingRule::Parallel, 20, 1, &[bad]).is_err(),
            "{bad}"
        );
    }
}

/// The batch means' correlation the method neglects, exactly: for parallel L = 12, N = 4,
/// p = 3/4 and the batch length b = 420 used above, the lag-1 correlation of adjacent
/// batch hop counts is `(Var S_2b - 2 Var S_b) / (2 Var S_b)` from the exact kernel's
/// finite-T variances ([`RingPoint::hop_variance`]).
#[test]
fn adjacent_batches_are_nearly_uncorrelated() {
    use asep_oracle::certify::VarianceReference;
    let point = pt(RingRule::Parallel, 12, 4, (3, 4));
    let target = point.exact_flow().unwrap();
    let b = min_batch_steps(12);
    let hop_var = |t: u64| match point.hop_variance(t, target).unwrap() {
        VarianceReference::Exact { variance, .. } => variance * (12.0 * t as f64).powi(2),
        other => panic!("{other:?}"),
    };
    let (v1, v2) = (hop_var(b), hop_var(2 * b));
    let rho = (v2 - 2.0 * v1) / (2.0 * v1);
    // Exact figures (this computation): Var S_b = 708.187, Var S_2b = 1419.021,
    // rho = +1.87e-3, so the batch-means variance of the mean is off by a factor
    // 1 + 2 rho = 1.004 (the module docs' bound is L^1.5 / b ~ 1/10).
    assert!(
        (v1 - 708.187).abs() < 1e-3 && (v2 - 1419.021).abs() < 1e-3,
        "{v1} {v2}"
    );
    assert!(rho.abs() < 0.01, "{rho}");
}

/// Calibration of the series test (ignored: about 3.5 minutes on this machine, mostly the
/// exact kernel's variance per call; run with `--ignored`): `SEEDS` correct runs of
/// parallel L = 12, N = 4, p = 3/4 (exact stationary starts, 42,000 steps = 100 batches
/// of 420 each). Each of the two tests (mean, variance of the batch means) is counted at
/// the Bonferroni level `alpha / 2` and must fall within the two-sided 99.9% binomial
/// bounds of `Binomial(SEEDS, alpha / 2)`. Measured (seeds 1000..1999): at alpha = 0.05,
/// 25 mean and 23 variance false alarms of 1000 (bounds [10, 43]; 48 family
/// rejections); at alpha = 0.01, 7 and 1 (bounds [0, 14]; 8 family rejections).
#[test]
#[ignore]
fn the_series_test_has_its_stated_false_alarm_rate() {
    use statrs::distribution::{Binomial, DiscreteCDF};
    const SEEDS: u64 = 1000;
    for alpha_cal in [0.05, 0.01] {
        let point = pt(RingRule::Parallel, 12, 4, (3, 4));
        let (mut mean_rejections, mut var_rejections, mut any) = (0u64, 0u64, 0u64);
        for seed in 0..SEEDS {
            let series = run(&point, 0.75, Start::Stationary, 42_000, 1000 + seed);
            let opts = SeriesOptions {
                max_bias: 1.0,
                ..SeriesOptions::default()
            };
            let cert = certify_series(&point, &[series], &opts, alpha_cal).unwrap();
            let r = &cert.certificate.results[0];
            let v = r.variance_test.as_ref().unwrap();
            mean_rejections += u64::from(r.p_value <= alpha_cal / 2.0);
            var_rejections += u64::from(v.p_value <= alpha_cal / 2.0);
            any += u64::from(r.verdict == Verdict::Rejected);
        }
        // Each test at level alpha/2 (Bonferroni): Binomial(SEEDS, alpha/2) 99.9% bounds.
        let bin = Binomial::new(alpha_cal / 2.0, SEEDS).unwrap();
        let (lo, hi) = (bin.inverse_cdf(0.0005), bin.inverse_cdf(0.9995));
        eprintln!(
            "alpha {alpha_cal}: mean test {mean_rejections}, variance test {var_rejections} of {SEEDS} at alpha/2 (99.9% bounds [{lo}, {hi}]); family rejections {any}"
        );
        assert!(
            (lo..=hi).contains(&mean_rejections),
            "mean {mean_rejections}"
        );
        assert!(
            (lo..=hi).contains(&var_rejections),
            "variance {var_rejections}"
        );
    }
}
