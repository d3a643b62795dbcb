//! Certification of Nagel-Schreckenberg simulators (DESIGN.md 2.9 and 4): on small
//! rings against the exact chain ([`crate::models::nasch::exact`]) through the
//! crate's [`Checkpoint`] machinery; on large rings, where no exact flow exists, a
//! two-sample Welch test against replicas of the reference lattice
//! ([`crate::models::nasch::NaschRing`]).
//!
//! # Method
//! - Small rings: replica `i` runs with seed `replica_seed(master, i)`; its flow
//!   `hops / (L T)` is t-tested against the exact stationary flow (Holm across the
//!   checkpoints, as [`certify_checkpoints`]). The deterministic rule (`p_brake = p0 =
//!   0`) is certified by exact equality with `min(vmax N, L - N) / L` at any `L` (after
//!   the burn-in).
//! - Large rings: Welch's t on the two samples of replica flows (candidate and
//!   reference, the reference's replica `i` seeded `replica_seed(master ^
//!   REFERENCE_SALT, i)` so that the two samples are independent), two-sided p-value
//!   `2 sf(|t|)` with the Welch-Satterthwaite degrees of freedom, Holm across the points.
//!   Rejection only means the candidate's mean flow differs from the reference's; the
//!   reference's own pedigree is stated in [`REFERENCE_PEDIGREE`]. The variance test of
//!   the certification issue would join the same Holm family here (not written here:
//!   it is built in `certify/` by another change).
//!
//! # Examples
//! ```
//! use asep_oracle::certify::nasch::{certify, NaschPoint, NaschReference};
//! use asep_oracle::certify::{Budget, DEFAULT_ALPHA};
//! use asep_oracle::models::nasch::exact::NaschExact;
//! let rule = NaschExact::parse(3, "0.25", None).unwrap();
//! let point = NaschPoint::new(rule, 8, 3).unwrap();
//! // 64 replicas: at 10 the run detects only a 4% bias, and the power gate says inconclusive.
//! let budget = Budget { replicas: 64, steps: 4000, burn_in: None, max_bias: 1e-2 };
//! certify(&mut NaschReference, &[point], &budget, 7, DEFAULT_ALPHA).unwrap().assert_certified();
//! ```

use super::{
    certify_checkpoints, holm, Budget, Certificate, Checkpoint, Method, RangePolicy,
    VarianceReference, Verdict, MIN_REPLICAS, POWER,
};
use crate::error::Error;
use crate::lattice::replica_seed;
use crate::models::nasch::exact::{self, NaschExact, EXACT_MAX_L};
use crate::models::nasch::{default_burn_in, deterministic_hops, run_replica, Nasch};
use crate::proved::nearest_f64;
use rug::{Integer, Rational};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// XORed into the master seed for the reference lattice's replicas in a two-sample test.
pub const REFERENCE_SALT: u64 = 0x4E61_5363_6852_6566; // "NaSchRef"

/// What the reference lattice is known to pass (the tests that certify it).
pub const REFERENCE_PEDIGREE: &str = "reference lattice NaschRing::step (models/nasch.rs): \
certified against the exact chain at vmax = 1..5 on small rings and by exact equality with \
min(vmax N, L - N) / L at p_brake = 0 up to L = 1000 (tests/nasch_certify.rs); certified against \
the parallel closed form at vmax = 1, and its one-step law equal to the exact kernel by \
chi-square (tests/nasch_lattice.rs)";

/// A ring to certify a NaSch simulator at: the exact rule, `L` and `N`.
#[derive(Clone, Debug, PartialEq)]
pub struct NaschPoint {
    /// The rule (exact probabilities; simulators get the nearest `f64`).
    pub rule: NaschExact,
    /// Cells.
    pub l: u64,
    /// Cars.
    pub n: u64,
}

impl NaschPoint {
    /// A checked point, `0 < N < L`.
    ///
    /// # Errors
    /// [`Error::BadRing`] naming the values (`N = 0` or `N = L`: nothing moves).
    pub fn new(rule: NaschExact, l: u64, n: u64) -> Result<NaschPoint, Error> {
        crate::models::nasch::NaschRing::check(l, n)?;
        if n == 0 || n == l {
            return Err(Error::BadRing {
                reason: format!("N = {n} on L = {l}: nothing moves, there is nothing to certify"),
            });
        }
        Ok(NaschPoint { rule, l, n })
    }

    /// `nasch vmax=5 p_brake=0.25 L=10 N=3`.
    pub fn label(&self) -> String {
        format!("{} L={} N={}", self.rule.label(), self.l, self.n)
    }

    /// The exact stationary flow: `min(vmax N, L - N) / L` for the deterministic rule
    /// (any `L`), otherwise the exact chain ([`exact::solve`], `L <= 32` and at most
    /// [`exact::MAX_STATES`] rotation classes).
    ///
    /// # Errors
    /// [`Error::BadRing`] or [`Error::Unsupported`] beyond the exact chain's reach.
    pub fn exact_flow(&self) -> Result<Rational, Error> {
        if self.rule.is_deterministic() {
            return Ok(Rational::from((
                deterministic_hops(self.rule.vmax(), self.l, self.n),
                self.l,
            )));
        }
        if self.l > EXACT_MAX_L as u64 {
            return Err(Error::Unsupported {
                reason: format!("{}: no exact flow for L > {EXACT_MAX_L}", self.label()),
            });
        }
        exact::solve(&self.rule, self.l as u32, self.n as u32)?.flow()
    }

    /// The physical range of a replica flow: `[0, min(vmax N, L - N) / L]`.
    pub fn range(&self) -> (f64, f64) {
        (
            0.0,
            deterministic_hops(self.rule.vmax(), self.l, self.n) as f64 / self.l as f64,
        )
    }

    /// A checkpoint of this point with measured replica flows (t test, or exact
    /// equality for the deterministic rule).
    ///
    /// # Errors
    /// As [`NaschPoint::exact_flow`].
    pub fn checkpoint(&self, replicas: Vec<f64>) -> Result<Checkpoint, Error> {
        let mut c = Checkpoint::student_t(
            self.label(),
            nearest_f64(&self.exact_flow()?),
            self.range(),
            replicas,
            self.l as f64 / self.n as f64,
            "the counted steps T are not known (give them to compute the exact variance)",
        );
        if self.rule.is_deterministic() {
            c.method = Method::ExactEquality;
        }
        Ok(c)
    }

    /// The reference variance of one replica flow `S_T / (L T)` over `steps` counted
    /// steps from stationarity, `S_T` the cells advanced: exact, from the rotation-reduced
    /// chain ([`exact::solve`]) and its kernel with the hops of every transition as the
    /// reward, by [`crate::markov::additive_functional`] (finite `T`), with the excess
    /// kurtosis `T c_4 / Var(S_T)^2` from the exact fourth-cumulant rate (the hop count is
    /// the same on every rotation of a state, so the reduced chain carries its law).
    /// Skipped, with the reason: the deterministic rule, rings beyond the exact chain,
    /// several closed classes, and hop counts of variance below
    /// [`super::MIN_HOP_VARIANCE`].
    ///
    /// # Errors
    /// As [`exact::solve`] and [`crate::markov::additive_functional`].
    pub fn hop_variance(&self, steps: u64) -> Result<VarianceReference, Error> {
        use crate::markov::{additive_functional, RewardRow};
        use std::collections::HashMap;
        if self.rule.is_deterministic() {
            return Ok(VarianceReference::Skipped("deterministic rule".into()));
        }
        if self.l > EXACT_MAX_L as u64 {
            return Ok(VarianceReference::Skipped(format!(
                "no exact variance for L > {EXACT_MAX_L}"
            )));
        }
        let (l, n) = (self.l as u32, self.n as u32);
        let solution = exact::solve(&self.rule, l, n)?;
        let [class] = &solution.classes[..] else {
            return Ok(VarianceReference::Skipped(
                "the chain has several closed classes (the variance depends on the start)".into(),
            ));
        };
        let local: HashMap<exact::Cells, usize> = class
            .states
            .iter()
            .enumerate()
            .map(|(k, &s)| (s, k))
            .collect();
        let mut rows: Vec<RewardRow<f64>> = Vec::with_capacity(class.states.len());
        for &state in &class.states {
            let mut row = Vec::new();
            for t in exact::kernel(&self.rule, l, state)? {
                let Some(&j) = local.get(&exact::canonical(t.next, l)?) else {
                    return Err(Error::Unsupported {
                        reason: format!("{}: the closed class is not closed", self.label()),
                    });
                };
                row.push((j, t.hops as f64, t.prob.to_f64()));
            }
            rows.push(row);
        }
        let pi: Vec<f64> = class.measure.iter().map(|q| q.to_f64()).collect();
        let af = additive_functional(&rows, &pi, steps)?;
        Ok(super::ring_point::hop_variance_reference(
            af.variance,
            steps as f64 * af.fourth_cumulant_rate / (af.variance * af.variance),
            self.l as f64 * steps as f64,
            format!("exact NaSch chain, T = {steps}"),
        ))
    }
}

/// What a NaSch simulator is asked to run for one replica.
#[derive(Clone, Debug, PartialEq)]
pub struct NaschReplica<'a> {
    /// The point.
    pub point: &'a NaschPoint,
    /// The rule with `f64` probabilities (the nearest to the exact ones).
    pub rule: Nasch,
    /// Uncounted steps to run first (the simulator's own start: there is no exact
    /// stationary sampler).
    pub burn_in: u64,
    /// Counted steps.
    pub steps: u64,
    /// The replica's seed.
    pub seed: u64,
    /// The replica's index.
    pub index: usize,
}

/// A NaSch simulator to certify: runs one replica and returns the cells advanced
/// (`sum v` over the counted steps), or the reason it cannot, which [`certify`] passes
/// on. Closures `FnMut(&NaschReplica) -> u64` implement it (they cannot fail).
pub trait NaschSimulator {
    /// Runs one replica; returns its hop count.
    ///
    /// # Errors
    /// The simulator's reason for refusing the replica, naming the values.
    fn hops(&mut self, replica: &NaschReplica<'_>) -> Result<u64, Error>;
}

impl<F: FnMut(&NaschReplica<'_>) -> u64> NaschSimulator for F {
    fn hops(&mut self, replica: &NaschReplica<'_>) -> Result<u64, Error> {
        Ok(self(replica))
    }
}

/// The crate's reference lattice ([`run_replica`]: from the megajam).
#[derive(Clone, Copy, Debug, Default)]
pub struct NaschReference;

impl NaschSimulator for NaschReference {
    /// [`run_replica`], every input checked: a replica built by hand with a bad point
    /// gets its error, not a panic.
    fn hops(&mut self, r: &NaschReplica<'_>) -> Result<u64, Error> {
        let hops = run_replica(&r.rule, r.point.l, r.point.n, r.steps, r.burn_in, r.seed)?;
        u64::try_from(hops).map_err(|_| Error::Unsupported {
            reason: format!("{hops} cells advanced do not fit in the u64 of NaschSimulator::hops"),
        })
    }
}

/// The replica flows of `simulator` at `point`: replica `i` with seed
/// `replica_seed(master_seed, i)`, the budget's steps and burn-in ([`default_burn_in`]
/// when `None`), flow `hops / (L T)` rounded once to the nearest `f64`.
///
/// # Errors
/// [`Error::OutOfRange`] for zero steps.
pub fn replica_flows<S: NaschSimulator + ?Sized>(
    simulator: &mut S,
    point: &NaschPoint,
    budget: &Budget,
    master_seed: u64,
) -> Result<Vec<f64>, Error> {
    if budget.steps == 0 {
        return Err(Error::out_of_range("steps", 0, "[1, inf)"));
    }
    let rule = point.rule.to_f64();
    let burn_in = budget.burn_in.unwrap_or_else(|| default_burn_in(point.l));
    let cells = Integer::from(point.l) * budget.steps;
    (0..budget.replicas)
        .map(|index| {
            let replica = NaschReplica {
                point,
                rule,
                burn_in,
                steps: budget.steps,
                seed: replica_seed(master_seed, index as u64),
                index,
            };
            let hops = simulator.hops(&replica)?;
            Ok(nearest_f64(&Rational::from((
                Integer::from(hops),
                cells.clone(),
            ))))
        })
        .collect()
}

/// Certifies `simulator` at small-ring `points` against their exact flows at
/// family-wise `alpha` (Holm).
///
/// # Errors
/// As [`replica_flows`], [`NaschPoint::exact_flow`] and [`certify_checkpoints`].
pub fn certify<S: NaschSimulator>(
    simulator: &mut S,
    points: &[NaschPoint],
    budget: &Budget,
    master_seed: u64,
    alpha: f64,
) -> Result<Certificate, Error> {
    let mut checkpoints = Vec::with_capacity(points.len());
    for point in points {
        let mut c = point.checkpoint(replica_flows(simulator, point, budget, master_seed)?)?;
        c.out_of_range = RangePolicy::Reject;
        c.resolution = Some(1.0 / (point.l as f64 * budget.steps as f64));
        c.steps = Some(budget.steps);
        c.max_bias = budget.max_bias;
        c.variance = point.hop_variance(budget.steps)?;
        checkpoints.push(c);
    }
    certify_checkpoints(&checkpoints, alpha)
}

/// One two-sample comparison: candidate replicas against reference replicas.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoSampleResult {
    /// The point's label.
    pub label: String,
    /// Replicas (candidate, reference).
    pub replicas: (usize, usize),
    /// Mean flows (candidate, reference).
    pub means: (f64, f64),
    /// Standard error of the difference of the means.
    pub std_error: f64,
    /// Welch's t.
    pub t: f64,
    /// Welch-Satterthwaite degrees of freedom.
    pub df: f64,
    /// Two-sided p-value `2 sf(|t|)`.
    pub p_value: f64,
    /// The Holm threshold it was compared with.
    pub threshold: f64,
    /// The smallest relative difference of the means detected with 90% power at the
    /// Bonferroni level `alpha / m`: `delta SE / |mean_reference|`, `delta` the
    /// noncentrality at which the two-sided t test with the Welch-Satterthwaite degrees of
    /// freedom has power 0.9 (noncentral t, as for the one-sample test).
    pub detectable_relative_bias: f64,
    /// The largest relative bias the run had to be able to detect ([`Budget::max_bias`]).
    pub max_bias: f64,
    /// The ratio of the sample variances, candidate over reference.
    pub variance_ratio: f64,
    /// The Brown-Forsythe scale test's two-sided p-value (see [`welch`]).
    pub scale_p_value: f64,
    /// Its Holm threshold.
    pub scale_threshold: f64,
    /// The verdict: rejected when the means or the spreads differ (Holm), inconclusive
    /// when neither rejects but `detectable_relative_bias > max_bias`.
    pub verdict: Verdict,
}

/// A two-sample certificate.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoSampleCertificate {
    /// Family-wise alpha.
    pub alpha: f64,
    /// What the reference is known to pass.
    pub pedigree: &'static str,
    /// One result per point.
    pub results: Vec<TwoSampleResult>,
}

impl TwoSampleCertificate {
    /// `true` when every point is certified.
    pub fn certified(&self) -> bool {
        self.verdict() == Verdict::Certified
    }
    /// Rejected if any point is, else inconclusive if any point is, else certified.
    pub fn verdict(&self) -> Verdict {
        self.results
            .iter()
            .map(|r| r.verdict)
            .max()
            .unwrap_or(Verdict::Certified)
    }
    /// One line per point.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "two-sample (Welch) at alpha = {:e}; {}\n",
            self.alpha, self.pedigree
        );
        for r in &self.results {
            s += &format!(
                "{}: {} (candidate {:.6e}, reference {:.6e}, t = {:.3}, df = {:.1}, p = {:.3e}, detectable bias {:.2e} (max_bias {:e}); variance ratio {:.3}, Brown-Forsythe p = {:.3e})\n",
                r.label, r.verdict, r.means.0, r.means.1, r.t, r.df, r.p_value, r.detectable_relative_bias, r.max_bias, r.variance_ratio, r.scale_p_value
            );
        }
        s
    }
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    // `d * d` rather than `(v - m) * (v - m)`: replacing one factor by `v + m` gives
    // sum(v^2 - m^2) = sum((v - m)^2) for the mean m, an equivalent mutant.
    (
        m,
        x.iter()
            .map(|v| {
                let d = v - m;
                d * d
            })
            .sum::<f64>()
            / (n - 1.0),
    )
}

/// Welch's two-sample t test of `candidate` against `reference` at each point, and the
/// Brown-Forsythe scale test of their spreads, all `2 m` tests in one Holm family at
/// family-wise `alpha`. A point is rejected when either test rejects; otherwise it is
/// certified only when the mean test could have detected a relative bias of `max_bias`
/// with 90% power at the Bonferroni level `alpha / (2 m)` (noncentral t with the
/// Welch-Satterthwaite degrees of freedom), else inconclusive. Two samples that are both
/// constant are certified only when equal (the deterministic rule).
///
/// The scale test: Brown and Forsythe, J. Am. Stat. Assoc. 69 (1974) 364, Levene's test
/// with the medians: the absolute deviations `|x - median|` of the two samples compared by
/// Student's t (the two-group ANOVA F is its square), two-sided. It is chosen over the F
/// test of the variance ratio because that test's level depends on the kurtosis of the
/// replicas (replica flows of short runs are not normal), while the median-centred
/// deviations keep the level close to nominal for skewed and heavy-tailed samples. It is
/// rejection-only: it never enters the power gate.
///
/// # Errors
/// [`Error::Data`] for fewer than [`MIN_REPLICAS`] replicas in a sample or a non-finite
/// flow; [`Error::OutOfRange`] for `alpha` outside (0, 1) or `max_bias` not positive.
pub fn welch(
    samples: &[(String, Vec<f64>, Vec<f64>)],
    alpha: f64,
    max_bias: f64,
) -> Result<TwoSampleCertificate, Error> {
    use super::stats::{noncentrality_for_power, t_critical};
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(Error::out_of_range("alpha", alpha, "(0, 1)"));
    }
    if !(max_bias > 0.0 && max_bias.is_finite()) {
        return Err(Error::out_of_range("max_bias", max_bias, "(0, inf)"));
    }
    let tests = (2 * samples.len()).max(1) as f64;
    let mut results = Vec::new();
    for (label, a, b) in samples {
        if a.len() < MIN_REPLICAS || b.len() < MIN_REPLICAS {
            return Err(Error::Data {
                reason: format!(
                    "{label}: {} and {} replicas given, at least {MIN_REPLICAS} each needed",
                    a.len(),
                    b.len()
                ),
            });
        }
        if let Some(v) = a.iter().chain(b).find(|v| !v.is_finite()) {
            return Err(Error::Data {
                reason: format!("{label}: replica flow {v} is not finite"),
            });
        }
        let (ma, va) = mean_var(a);
        let (mb, vb) = mean_var(b);
        let (na, nb) = (a.len() as f64, b.len() as f64);
        let (sa, sb) = (va / na, vb / nb);
        let se = (sa + sb).sqrt();
        let (t, df, p_value, detectable) = if se > 0.0 {
            let df = (sa + sb).powi(2) / (sa * sa / (na - 1.0) + sb * sb / (nb - 1.0));
            let dist = StudentsT::new(0.0, 1.0, df).expect("df > 0");
            let t = (ma - mb) / se;
            let p = (2.0 * dist.sf(t.abs())).min(1.0);
            let delta = noncentrality_for_power(df, t_critical(df, alpha / tests), POWER);
            (t, df, p, delta * se / mb.abs())
        } else {
            let p = if ma == mb { 1.0 } else { 0.0 };
            (0.0, na + nb - 2.0, p, 0.0)
        };
        results.push(TwoSampleResult {
            label: label.clone(),
            replicas: (a.len(), b.len()),
            means: (ma, mb),
            std_error: se,
            t,
            df,
            p_value,
            threshold: 0.0,
            detectable_relative_bias: detectable,
            max_bias,
            variance_ratio: if vb > 0.0 {
                va / vb
            } else if va > 0.0 {
                f64::INFINITY
            } else {
                1.0
            },
            scale_p_value: super::stats::brown_forsythe(a, b),
            scale_threshold: 0.0,
            verdict: Verdict::Certified,
        });
    }
    let p: Vec<f64> = results
        .iter()
        .flat_map(|r| [r.p_value, r.scale_p_value])
        .collect();
    let decided = holm(&p, alpha);
    for (k, r) in results.iter_mut().enumerate() {
        let (mean, scale) = (decided[2 * k], decided[2 * k + 1]);
        r.threshold = mean.0;
        r.scale_threshold = scale.0;
        r.verdict = if mean.1 || scale.1 {
            Verdict::Rejected
        } else if r.detectable_relative_bias > max_bias {
            Verdict::Inconclusive
        } else {
            Verdict::Certified
        };
    }
    Ok(TwoSampleCertificate {
        alpha,
        pedigree: REFERENCE_PEDIGREE,
        results,
    })
}

/// Certifies `simulator` at (large-ring) `points` against the reference lattice: both
/// run `budget` (the reference's replicas with seeds from `master_seed ^
/// REFERENCE_SALT`), then [`welch`].
///
/// # Errors
/// As [`replica_flows`] and [`welch`].
pub fn certify_two_sample<S: NaschSimulator>(
    simulator: &mut S,
    points: &[NaschPoint],
    budget: &Budget,
    master_seed: u64,
    alpha: f64,
) -> Result<TwoSampleCertificate, Error> {
    let mut samples = Vec::new();
    for point in points {
        let a = replica_flows(simulator, point, budget, master_seed)?;
        let b = replica_flows(
            &mut NaschReference,
            point,
            budget,
            master_seed ^ REFERENCE_SALT,
        )?;
        samples.push((point.label(), a, b));
    }
    welch(&samples, alpha, budget.max_bias)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certify::Velocity;

    fn rule(vmax: u64, p_brake: &str) -> NaschExact {
        NaschExact::parse(vmax, p_brake, None).unwrap()
    }

    fn err_text<T: std::fmt::Debug>(r: Result<T, Error>) -> String {
        r.unwrap_err().to_string()
    }

    /// Flows in thousandths: a candidate sample with 6 times the reference's variance
    /// and nearly its mean.
    fn a() -> Vec<f64> {
        [301, 305, 298, 310, 303, 299, 307, 302, 296, 304]
            .map(|k| k as f64 / 1000.0)
            .to_vec()
    }
    fn b() -> Vec<f64> {
        [300, 301, 299, 302, 298, 300, 303, 297, 301, 300, 299, 302]
            .map(|k| k as f64 / 1000.0)
            .to_vec()
    }

    fn close(x: f64, y: f64, rel: f64) -> bool {
        (x - y).abs() <= rel * y.abs()
    }

    #[test]
    fn welch_gives_the_two_sample_statistics_and_decides_by_holm() {
        // References: mpmath 1.3.0 at 40 digits (the decimal flows exactly): means, sample
        // variances, se = sqrt(va/na + vb/nb), Welch-Satterthwaite df, t, the two-sided
        // p = I_{df/(df+t^2)}(df/2, 1/2) (regularized incomplete beta); Brown-Forsythe:
        // the pooled two-sample t on |x - median| with na + nb - 2 = 20 df; the
        // detectable bias delta se / |mean_b|, delta solving the noncentral-t power
        // E_U[Phi(delta - c U) + Phi(-delta - c U)] = 0.9 (quadrature of U's density,
        // c the two-sided t quantile at alpha / 6: three points, six tests).
        // Dyadic constants: their sums and means are exact, the sample variance 0.
        let c = vec![0.25; 10];
        let d = vec![0.375; 10];
        let samples = vec![
            ("ab".to_string(), a(), b()),
            ("cc".to_string(), c.clone(), c.clone()),
            ("cd".to_string(), c, d),
        ];
        let cert = welch(&samples, 0.01, 0.05).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.replicas, (10, 12));
        assert!(
            close(r.means.0, 0.3025, 1e-14) && close(r.means.1, 0.300_166_666_666_666_7, 1e-14)
        );
        assert!(
            close(r.std_error, 1.435_481_125_130_546_7e-3, 1e-12),
            "{}",
            r.std_error
        );
        assert!(close(r.df, 11.533_940_220_643_453, 1e-12), "{}", r.df);
        assert!(close(r.t, 1.625_471_274_044_884, 1e-12), "{}", r.t);
        assert!(
            close(r.p_value, 0.131_053_042_977_020_64, 1e-9),
            "{}",
            r.p_value
        );
        assert!(
            close(r.variance_ratio, 5.899_339_933_993_399, 1e-12),
            "{}",
            r.variance_ratio
        );
        assert!(
            close(r.scale_p_value, 0.020_199_265_277_645_644, 1e-9),
            "{}",
            r.scale_p_value
        );
        // The noncentral-t solver's documented accuracy is 1e-9 relative in delta.
        assert!(
            close(r.detectable_relative_bias, 0.027_111_762_455_151_817, 1e-7),
            "{}",
            r.detectable_relative_bias
        );
        // Holm over the six p-values [0.131, 0.0202, 1, 1, 0, 1], smallest first: 0 at
        // alpha/6 (rejects), 0.0202 at alpha/5 = 0.002 (stops); then 0.131 at alpha/4, the
        // three 1s (in order) at alpha/3, alpha/2, alpha.
        assert_eq!((r.threshold, r.scale_threshold), (0.01 / 4.0, 0.01 / 5.0));
        assert_eq!(r.verdict, Verdict::Certified, "{}", cert.summary());
        // Two equal constant samples: no spread, certified (the deterministic rule).
        let r = &cert.results[1];
        assert_eq!(
            (
                r.std_error,
                r.t,
                r.df,
                r.p_value,
                r.detectable_relative_bias,
                r.variance_ratio,
                r.scale_p_value
            ),
            (0.0, 0.0, 18.0, 1.0, 0.0, 1.0, 1.0)
        );
        assert_eq!((r.threshold, r.scale_threshold), (0.01 / 3.0, 0.01 / 2.0));
        assert_eq!(r.verdict, Verdict::Certified);
        // Two constant samples that differ: rejected whatever alpha.
        let r = &cert.results[2];
        assert_eq!(
            (r.p_value, r.threshold, r.scale_threshold),
            (0.0, 0.01 / 6.0, 0.01)
        );
        assert_eq!(r.verdict, Verdict::Rejected);
        assert_eq!(cert.verdict(), Verdict::Rejected);
        assert!(!cert.certified());
        let s = cert.summary();
        assert!(
            s.starts_with("two-sample (Welch) at alpha = 1e-2; reference lattice"),
            "{s}"
        );
        assert!(s.contains("ab: certified (candidate 3.025000e-1, reference 3.001667e-1, t = 1.625, df = 11.5, p = 1.311e-1, detectable bias 2.71e-2 (max_bias 5e-2); variance ratio 5.899, Brown-Forsythe p = 2.020e-2)"), "{s}");
        assert!(s.contains("cd: rejected"), "{s}");
        // A max_bias below the detectable 2.7%: inconclusive. At alpha = 0.2 Holm goes
        // on to 0.0202 <= 0.2/5 = 0.04 and rejects "ab" by its spread (the means agree,
        // p = 0.131 > 0.2/4).
        let cert = welch(&samples[..2], 0.01, 0.02).unwrap();
        assert_eq!(cert.results[0].verdict, Verdict::Inconclusive);
        assert_eq!(cert.verdict(), Verdict::Inconclusive);
        // The gate's edge: certified when the detectable bias equals max_bias (the
        // documented "could have detected a relative bias of max_bias"), inconclusive one
        // ulp below it. The detectable bias does not depend on max_bias.
        let d = cert.results[0].detectable_relative_bias;
        let at = welch(&samples[..2], 0.01, d).unwrap();
        assert_eq!(at.results[0].detectable_relative_bias, d);
        assert_eq!(at.results[0].verdict, Verdict::Certified);
        let below = welch(&samples[..2], 0.01, d.next_down()).unwrap();
        assert_eq!(below.results[0].verdict, Verdict::Inconclusive);
        let cert = welch(&samples, 0.2, 0.05).unwrap();
        let r = &cert.results[0];
        assert!(r.scale_p_value <= r.scale_threshold && r.p_value > r.threshold);
        assert_eq!(r.verdict, Verdict::Rejected);
        // Only the candidate varies: the Welch-Satterthwaite df is na - 1 = 9 and the
        // variance ratio infinite.
        let cert = welch(&[("ac".to_string(), a(), vec![0.25; 10])], 0.01, 0.05).unwrap();
        let r = &cert.results[0];
        assert!(
            close(r.df, 9.0, 1e-12) && r.variance_ratio == f64::INFINITY,
            "{r:?}"
        );
        // mpmath: se = sqrt(va / 10) = 1.3437096247164249e-3, t = 0.0525 / se = 39.07094.
        assert!(
            close(r.std_error, 1.343_709_624_716_425e-3, 1e-12),
            "{}",
            r.std_error
        );
        assert!(close(r.t, 39.070_941_395_600_66, 1e-12), "{}", r.t);
        // The two equal constant samples alone: certified.
        assert!(welch(&samples[1..2], 0.01, 0.05).unwrap().certified());
        // No points: nothing rejected.
        assert_eq!(
            welch(&[], 0.01, 0.05).unwrap().verdict(),
            Verdict::Certified
        );
    }

    #[test]
    fn welch_refuses_small_samples_non_finite_flows_and_bad_levels() {
        let short = vec![0.3; 9];
        let e = err_text(welch(&[("p".into(), short.clone(), b())], 0.01, 0.01));
        assert!(
            e.contains("p: 9 and 12 replicas given, at least 10 each needed"),
            "{e}"
        );
        let e = err_text(welch(&[("p".into(), a(), short)], 0.01, 0.01));
        assert!(e.contains("p: 10 and 9 replicas given"), "{e}");
        let mut nan = b();
        nan[11] = f64::NAN;
        let e = err_text(welch(&[("p".into(), a(), nan)], 0.01, 0.01));
        assert!(e.contains("p: replica flow NaN is not finite"), "{e}");
        for alpha in [0.0, 1.0, -1.0, f64::NAN] {
            let e = err_text(welch(&[("p".into(), a(), b())], alpha, 0.01));
            assert!(
                e.contains(&format!("alpha = {alpha} is outside (0, 1)")),
                "{e}"
            );
        }
        for max_bias in [0.0, -0.1, f64::INFINITY, f64::NAN] {
            let e = err_text(welch(&[("p".into(), a(), b())], 0.01, max_bias));
            assert!(
                e.contains(&format!("max_bias = {max_bias} is outside (0, inf)")),
                "{e}"
            );
        }
    }

    #[test]
    fn a_point_has_its_label_exact_flow_range_and_variance_reference() {
        // vmax = 5, p_brake = 0: every car at min(vmax, gap), J = min(vmax N, L - N) / L
        // (DESIGN.md 2.9): L = 10, N = 3 gives min(15, 7) / 10 = 7/10 (gap-limited);
        // L = 100, N = 10 gives min(50, 90) / 100 = 1/2 (free flow); L = 1000 is far
        // beyond the exact chain.
        let det = rule(5, "0");
        let p = NaschPoint::new(det.clone(), 10, 3).unwrap();
        assert_eq!(p.label(), "nasch vmax=5 p_brake=0 L=10 N=3");
        assert_eq!(p.exact_flow().unwrap(), Rational::from((7, 10)));
        assert_eq!(p.range(), (0.0, 0.7));
        let free = NaschPoint::new(det.clone(), 100, 10).unwrap();
        assert_eq!(free.exact_flow().unwrap(), Rational::from((1, 2)));
        assert_eq!(free.range(), (0.0, 0.5));
        assert_eq!(
            NaschPoint::new(det, 1000, 300)
                .unwrap()
                .exact_flow()
                .unwrap(),
            Rational::from((7, 10))
        );
        let c = p.checkpoint(vec![0.7; 3]).unwrap();
        assert_eq!(
            (c.method, c.target, c.range),
            (Method::ExactEquality, 0.7, (0.0, 0.7))
        );
        assert!(
            matches!(p.hop_variance(100).unwrap(), VarianceReference::Skipped(s) if s == "deterministic rule")
        );
        // vmax = 1 is the parallel rule at p = 1 - p_brake (DESIGN.md 2.9): the exact
        // chain's flow equals the parallel ring's exact flow from the ring solver
        // (src/ring/), L = 9, N = 4, p = 3/4.
        let one = NaschPoint::new(rule(1, "1/4"), 9, 4).unwrap();
        let parallel =
            crate::certify::RingPoint::new(crate::RingRule::Parallel, 9, 4, (3, 4)).unwrap();
        let j = one.exact_flow().unwrap();
        assert_eq!(nearest_f64(&j), parallel.exact_flow().unwrap());
        let c = one.checkpoint(vec![0.3; 10]).unwrap();
        assert_eq!((c.method, c.target), (Method::StudentT, nearest_f64(&j)));
        // Range: at most min(vmax N, L - N) = 4 of 9 cells a step... min(4, 5) / 9.
        assert_eq!(one.range(), (0.0, 4.0 / 9.0));
        // The exact chain's largest ring, L = 32, with one car (vmax = 2, p_brake = 1/4):
        // never blocked, its velocity after a step is 2 with 3/4 and 1 with 1/4 from any
        // v >= 1 (v = 0 is left at once), so E v = 1/4 + 2 * 3/4 = 7/4 and J = E v / L =
        // 7/128 (by hand).
        let edge = NaschPoint::new(rule(2, "1/4"), 32, 1).unwrap();
        assert_eq!(edge.exact_flow().unwrap(), Rational::from((7, 128)));
        // Its hops are independent from step to step (the next velocity does not depend
        // on the current one >= 1): 2 with 3/4, 1 with 1/4, variance 3/16 a step, so over
        // T = 1000 steps Var S_T = 187.5 and Var J_r = 187.5 / (32 * 1000)^2 =
        // 1.8310546875e-7; the fourth cumulant of a step is pq (1 - 6 pq) = -3/128, the
        // excess kurtosis of the sum (-3/128) / (T (3/16)^2) = -2 / (3 T) (by hand).
        let VarianceReference::Exact {
            variance,
            excess_kurtosis,
            ..
        } = edge.hop_variance(1000).unwrap()
        else {
            panic!("L = 32 is within the exact chain");
        };
        assert!(close(variance, 1.831_054_687_5e-7, 1e-9), "{variance}");
        assert!(
            close(excess_kurtosis, -2.0 / 3000.0, 1e-6),
            "{excess_kurtosis}"
        );
        // Beyond the exact chain (L > 32) a random rule has no exact flow nor variance.
        let big = NaschPoint::new(rule(2, "1/4"), 33, 5).unwrap();
        let e = err_text(big.exact_flow());
        assert!(
            e.contains("nasch vmax=2 p_brake=0.25 L=33 N=5: no exact flow for L > 32"),
            "{e}"
        );
        assert!(
            matches!(big.hop_variance(100).unwrap(), VarianceReference::Skipped(s) if s.contains("L > 32"))
        );
        // Nothing moves at N = 0 or N = L; N > L is no ring.
        for n in [0, 10] {
            let e = err_text(NaschPoint::new(rule(2, "1/4"), 10, n));
            assert!(
                e.contains(&format!("N = {n} on L = 10: nothing moves")),
                "{e}"
            );
        }
        assert!(err_text(NaschPoint::new(rule(2, "1/4"), 10, 11)).contains("11"));
    }

    #[test]
    fn replica_flows_seed_each_replica_and_divide_its_hops_by_l_t() {
        // A simulator that records what it is asked and returns index + 1 hops.
        let point = NaschPoint::new(rule(2, "1/4"), 10, 3).unwrap();
        let mut asked = Vec::new();
        let mut sim = |r: &NaschReplica<'_>| {
            asked.push((r.index, r.seed, r.burn_in, r.steps, r.rule));
            r.index as u64 + 1
        };
        let budget = Budget {
            replicas: 4,
            steps: 300,
            burn_in: None,
            max_bias: 0.01,
        };
        let flows = replica_flows(&mut sim, &point, &budget, 77).unwrap();
        // hops / (L T) = (i + 1) / 3000, rounded once.
        assert_eq!(
            flows,
            [1.0 / 3000.0, 2.0 / 3000.0, 3.0 / 3000.0, 4.0 / 3000.0]
        );
        // The default burn-in of L = 10: ceil(10^1.5) + 10 L = 32 + 100 = 132.
        let rule_f64 = point.rule.to_f64();
        let expected: Vec<_> = (0..4)
            .map(|i| (i, replica_seed(77, i as u64), 132, 300, rule_f64))
            .collect();
        assert_eq!(asked, expected);
        let budget = Budget {
            burn_in: Some(7),
            ..budget
        };
        let mut burn = Vec::new();
        replica_flows(
            &mut |r: &NaschReplica<'_>| {
                burn.push(r.burn_in);
                0
            },
            &point,
            &budget,
            77,
        )
        .unwrap();
        assert_eq!(burn, [7; 4]);
        let e = err_text(replica_flows(
            &mut sim_zero(),
            &point,
            &Budget { steps: 0, ..budget },
            1,
        ));
        assert!(e.contains("steps = 0 is outside [1, inf)"), "{e}");
        // The reference lattice refuses a replica it cannot run, with its reason.
        let jammed = NaschPoint {
            n: 11,
            ..point.clone()
        };
        let e = err_text(replica_flows(&mut NaschReference, &jammed, &budget, 1));
        assert!(e.contains("11"), "{e}");
    }

    #[test]
    fn the_reference_sample_is_drawn_with_the_salted_seeds_not_the_candidates() {
        // certify_two_sample's contract: the candidate's replicas are seeded from
        // master_seed, the reference lattice's from master_seed ^ REFERENCE_SALT, so the
        // two samples are independent (Welch's assumption). The reference lattice as the
        // candidate makes this visible: with the same seeds its sample would be the
        // reference sample itself (t = 0 exactly). Checked at the master seeds where
        // `|` (REFERENCE_SALT) or `&` (0) in place of `^` would reuse the seeds.
        let point = NaschPoint::new(rule(2, "1/4"), 20, 6).unwrap();
        let budget = Budget {
            replicas: 10,
            steps: 400,
            burn_in: None,
            max_bias: 0.5,
        };
        for master in [0, REFERENCE_SALT, 12345] {
            let cert = certify_two_sample(
                &mut NaschReference,
                std::slice::from_ref(&point),
                &budget,
                master,
                0.01,
            )
            .unwrap();
            let r = &cert.results[0];
            let own = |seed| {
                mean_var(&replica_flows(&mut NaschReference, &point, &budget, seed).unwrap()).0
            };
            assert_eq!(
                r.means,
                (own(master), own(master ^ REFERENCE_SALT)),
                "{master}"
            );
            assert_ne!(r.means.0, r.means.1, "{master}: the two samples are one");
            // The reference lattice against itself is certified.
            assert_eq!(r.verdict, Verdict::Certified, "{master}: {r:?}");
        }
    }

    fn sim_zero() -> impl FnMut(&NaschReplica<'_>) -> u64 {
        |_| 0
    }

    #[test]
    fn one_hop_off_in_every_replica_is_rejected_by_the_deterministic_rule() {
        // vmax = 5, p_brake = 0, L = 10, N = 3: J = 7/10, so T = 100 counted steps make
        // exactly 700 hops (after the transient). A simulator one hop short in every
        // replica (699) is within the physical range but not within half a hop
        // (1 / (2 L T) = 5e-4) of J: rejected; 700 certified.
        let point = NaschPoint::new(rule(5, "0"), 10, 3).unwrap();
        let budget = Budget {
            replicas: 3,
            steps: 100,
            burn_in: Some(50),
            max_bias: 0.01,
        };
        let cert = certify(
            &mut |_: &NaschReplica<'_>| 700u64,
            std::slice::from_ref(&point),
            &budget,
            1,
            1e-6,
        )
        .unwrap();
        cert.assert_certified();
        let r = &cert.results[0];
        assert!((r.estimate - 0.7).abs() < 1e-15, "{}", r.estimate);
        assert_eq!((r.method, r.target), (Method::ExactEquality, 0.7));
        // Velocity J L / N = 7/3 (DESIGN.md 2.1: v = J / rho).
        assert!(matches!(r.velocity, Velocity { exact, .. } if (exact - 7.0 / 3.0).abs() < 1e-15));
        let cert = certify(
            &mut |_: &NaschReplica<'_>| 699u64,
            std::slice::from_ref(&point),
            &budget,
            1,
            1e-6,
        )
        .unwrap();
        assert_eq!(cert.verdict(), Verdict::Rejected, "{}", cert.summary());
        // One hop above the physical bound: rejected (not an error).
        let cert = certify(
            &mut |_: &NaschReplica<'_>| 701u64,
            &[point],
            &budget,
            1,
            1e-6,
        )
        .unwrap();
        assert_eq!(cert.verdict(), Verdict::Rejected, "{}", cert.summary());
    }

    #[test]
    fn the_small_ring_certificate_carries_the_budget_and_the_exact_variance() {
        // vmax = 2, p_brake = 1/4, L = 8, N = 3 (exact chain): the checkpoint is judged
        // with the budget's max_bias, T and the exact variance of a T-step replica.
        let point = NaschPoint::new(rule(2, "1/4"), 8, 3).unwrap();
        let budget = Budget {
            replicas: 16,
            steps: 2000,
            burn_in: None,
            max_bias: 0.5,
        };
        let cert = certify(
            &mut NaschReference,
            std::slice::from_ref(&point),
            &budget,
            3,
            1e-6,
        )
        .unwrap();
        let r = &cert.results[0];
        assert_eq!(r.max_bias, 0.5);
        let v = r.variance_test.as_ref().expect("exact variance at L = 8");
        assert!(
            v.source.contains("exact NaSch chain, T = 2000"),
            "{}",
            v.source
        );
        assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
    }
}
