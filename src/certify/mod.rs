//! Statistical certification (DESIGN.md section 4): do measured replica flows match the
//! exact finite-ring flow?
//!
//! # Method
//! Each checkpoint holds independent replica means `J_r = hops / (L T)` and the exact
//! finite-ring flow `J` (not the `L -> infinity` limit, whose O(1/L) bias would fail a
//! precise test). The test is Student's t on the replica means against `J`, two-sided,
//! with the p-value from the survival function (`2 sf(|t|)`, never `1 - cdf`, which is
//! 0 below about 1e-16). Across checkpoints, Holm-Bonferroni controls the family-wise
//! error rate at `alpha` (default [`DEFAULT_ALPHA`] = 1e-6: with fixed seeds a verdict is
//! deterministic, and so small an alpha makes it the verdict almost every seed would give).
//! Without feature `mpfr` the exact flow is known as a proved `f64` enclosure
//! ([`crate::ring::pure`]) and the test is made conservative with respect to it
//! ([`Checkpoint::target_bound`]).
//! Deterministic checkpoints (zero variance: rule-184, p = 1 after the transient) are
//! certified by exact equality instead and are not part of the t-test family.
//!
//! Each result reports the smallest relative bias the run could have detected with 90%
//! power at its Bonferroni level: `(t_{1 - a/2} + t_{0.9}) SE / |J|` with `a = alpha / m`
//! and `n - 1` degrees of freedom (the usual power approximation for the one-sample t test).
//!
//! Beyond the mean, `transition_test` checks one time step of a simulator that can start
//! from a given configuration against the exact step law (chi-square).
//!
//! Inputs in the units a simulator has: [`read_replicas`] takes `hops,steps` counts, flows
//! or velocities (with checks between them and caps on the input); `certify_series`
//! takes per-step hop counts of single long runs (MSER-5 transient cut,
//! batch means: the `series` module's docs).

mod input;
#[cfg(feature = "mpfr")]
pub mod nasch;
#[cfg(feature = "mpfr")]
pub mod open;
mod report;
mod ring_point;
mod series;
mod stats;
mod transition;
/// The exact-value conversion [`RingPoint::new`] takes (`(3, 4)`, `"0.75"`, `0.75`).
pub use crate::parse::ExactInput;
pub use input::*;
pub use report::*;
pub use ring_point::*;
pub use series::*;
use stats::evaluate;
pub use stats::holm;
pub use transition::*;

use crate::error::Error;

/// Default family-wise alpha.
pub const DEFAULT_ALPHA: f64 = 1e-6;
/// The fewest replicas a t-test checkpoint accepts.
pub const MIN_REPLICAS: usize = 10;
/// The power at which [`CheckpointResult::detectable_relative_bias`] is quoted.
pub const POWER: f64 = 0.9;
/// The default largest relative bias a certificate must be able to detect (with
/// [`POWER`] at its Bonferroni level) for a checkpoint to be certified (issue 11: the power
/// gate). A checkpoint whose run could not detect it is [`Verdict::Inconclusive`].
pub const DEFAULT_MAX_BIAS: f64 = 1e-2;
/// Relative tolerance of exact-equality checkpoints (p = 1 deterministic rules) when the
/// counted steps are unknown. Reason: a correct simulator that accumulates per-step flows
/// in `f64` (`np.mean`, a running sum) is off the exact value by rounding only, about
/// `log2(T)` to `T` ulps; `1e-10` admits `T` up to about `4.5e5` naive steps. A wrong
/// deterministic simulator is off by at least one hop in `L T`, `1 / (J L T)` relative,
/// larger than `1e-10` whenever `J L T < 1e10`. With `T` known the tolerance is half a
/// hop, `1 / (2 L T)`, which separates the two for every `T`.
pub const EXACT_EQUALITY_TOLERANCE: f64 = 1e-10;
/// Relative tolerance at the ends of the physical range. Reason: a correct simulator
/// summing per-step flows in `f64` can print `0.30000000000000016` where the range ends at
/// `0.3` (a few ulps, about 5e-16 relative); such a value is accepted as the range's end,
/// with a note. Beyond it the value is outside the range (bad input, naming the row).
pub const RANGE_TOLERANCE: f64 = 1e-12;
/// The smallest exact variance of a replica's hop count (hops squared) at which the
/// variance test is run: below it the hop counts take a handful of values (the site
/// sweeps at `p = 1`), the sample variance is lattice-valued and no chi-square level holds.
pub const MIN_HOP_VARIANCE: f64 = 100.0;
/// The fewest replicas in each sample for the Brown-Forsythe spread test against the
/// reference lattice: below it the t approximation of the test's null distribution is
/// not trusted at the small levels used here, and the spread is not tested (a note says
/// so).
pub const MIN_SPREAD_REPLICAS: usize = 20;
/// The largest excess kurtosis of a replica flow at which the kurtosis-corrected variance
/// test is run (the scaled chi-square of the variance test matches the first two
/// moments of `s^2`; beyond 1 its tail at the levels used here is not trusted).
pub const MAX_EXCESS_KURTOSIS: f64 = 1.0;

/// How a checkpoint is decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Method {
    /// Student's t on the replica means, Holm-Bonferroni across checkpoints.
    ///
    /// It assumes replica means that vary enough to estimate their spread. When every
    /// replica is equal (standard error 0), as for the site sweeps at `p = 1` whose hops
    /// over `T` steps take one or two adjacent values, the checkpoint is judged at the
    /// one-hop resolution [`Checkpoint::resolution`] when that is known (`certify`
    /// knows it; the CLI with `--steps`), and rejected when it differs from the target
    /// otherwise.
    StudentT,
    /// Zero-variance dynamics: every replica must equal the target as an `f64`.
    ExactEquality,
}

/// One checkpoint: a ring, its exact flow, and the measured replica flows.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// What was measured (model, L, N, p, calibration...), for the report.
    pub label: String,
    /// The exact finite-ring flow (the f64 nearest it), or the midpoint of its proved
    /// enclosure on the pure-Rust path.
    pub target: f64,
    /// A proved bound on `|exact flow - target|`: 0 for an exact target, the half-width of
    /// the enclosure on the pure-Rust path ([`RingPoint::target`]). The test is
    /// conservative with respect to it: the mean is compared with the point of
    /// `[target - target_bound, target + target_bound]` nearest to it (so a rejection
    /// holds for every value the exact flow may have), exact equality allows it on top of
    /// its tolerance.
    pub target_bound: f64,
    /// The physical range of a replica flow for this rule and ring.
    pub range: (f64, f64),
    /// What a replica outside [`Checkpoint::range`] means.
    pub out_of_range: RangePolicy,
    /// Test method.
    pub method: Method,
    /// Independent replica means.
    pub replicas: Vec<f64>,
    /// `L / N`: a flow times this is the velocity in hops per particle per time step.
    pub velocity_scale: f64,
    /// For a calibrated lattice of a real road: `d' / c` (realised cell size over vehicle
    /// length, DESIGN.md 2.7) and the units, so that velocities are also reported in
    /// vehicle lengths per time step and km/h.
    pub real_world: Option<(f64, crate::units::RealWorldUnits)>,
    /// The flow worth of one hop in one replica, `1 / (L T)`, when the counted steps `T`
    /// are known. Replica flows are whole numbers of hops over `L T`: when every replica
    /// reports the same count (zero sample variance, as the site sweeps at p = 1 can), the
    /// t statistic is undefined and the sample cannot resolve the mean finer than one hop,
    /// so such a checkpoint is certified when it lies within one hop of the exact flow and
    /// rejected otherwise. Without it, identical replicas off the exact flow are rejected.
    pub resolution: Option<f64>,
    /// The counted steps `T` of every replica, when known (for the "steps needed" advice;
    /// `certify` and the CLI with `--steps` set it).
    pub steps: Option<u64>,
    /// The largest relative bias the run must be able to detect (with [`POWER`] at the
    /// Bonferroni level) for the checkpoint to be certified ([`DEFAULT_MAX_BIAS`]).
    pub max_bias: f64,
    /// What the replicas' spread is tested against.
    pub variance: VarianceReference,
    /// Advice printed when the mean test rejects with a positive bias that a transient
    /// from an unrelaxed start would cause (set by [`RingPoint::checkpoint`] for rules
    /// whose uniform start is not stationary).
    pub burn_in_advice: Option<BurnInAdvice>,
}

/// What a checkpoint's variance test compares the replicas' sample variance with.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum VarianceReference {
    /// The exact variance of one replica flow and its excess kurtosis (both from the
    /// rule's exact kernel, or the variance from a closed form with the kurtosis taken as
    /// 0 for long runs), and where they came from.
    Exact {
        /// `Var J_r = Var(S_T) / (L T)^2`.
        variance: f64,
        /// The excess kurtosis of `J_r`, `kappa_4(S_T) / Var(S_T)^2`.
        excess_kurtosis: f64,
        /// Where the figures came from, for the report.
        source: String,
    },
    /// No exact variance is known: the replicas' spread is compared with that of
    /// independent reference-lattice replicas of the same point and length by the
    /// Brown-Forsythe test (two-sample, robust to non-normal replicas; rejection-only).
    ReferenceSample {
        /// The reference lattice's replica flows.
        replicas: Vec<f64>,
        /// Where they came from, for the report.
        source: String,
    },
    /// No variance test, and why (reported in the certificate).
    Skipped(String),
}

/// `(variance of J_r, excess kurtosis, source)` of an exact reference, or a panic (the
/// unit tests' reading of a checkpoint's reference).
#[cfg(test)]
pub(crate) fn exact_parts(v: VarianceReference) -> (f64, f64, String) {
    match v {
        VarianceReference::Exact {
            variance,
            excess_kurtosis,
            source,
        } => (variance, excess_kurtosis, source),
        other => panic!("not an exact variance: {other:?}"),
    }
}

/// The burn-in advice of a checkpoint: the rule's own relaxation estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct BurnInAdvice {
    /// Steps of burn-in that remove the transient of a uniform start.
    pub steps: u64,
    /// The interval of hop excess per replica (estimate minus exact, in hops) such a
    /// transient can cause: `burn-in * L * (J_0 - J)` towards the side of the flow `J_0`
    /// of a uniform start's first step where that is known, else the whole physical
    /// range; outside it the bias is not explained by a transient.
    pub excess_hops: (f64, f64),
}

/// What a replica flow outside the physical range means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RangePolicy {
    /// Bad input ([`certify_checkpoints`] returns [`Error::Data`]): for flows read from a
    /// file, where it is most likely a units mistake (hops not divided by `L T`).
    BadInput,
    /// A rejection of the checkpoint (p-value 0): for flows measured by `certify` from
    /// a simulator, which made more hops than the rule allows.
    Reject,
}

/// The verdict of a checkpoint or certificate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    /// Consistent with the exact flow, and the run had the power to see a relative bias
    /// of `max_bias`.
    Certified,
    /// No test rejected, but the run could not have detected a relative bias of
    /// `max_bias` with 90% power: no certificate (CLI exit 3).
    Inconclusive,
    /// A test rejected (mean or spread), or a replica is outside the physical range.
    Rejected,
}

impl core::fmt::Display for Verdict {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Verdict::Certified => "certified",
            Verdict::Inconclusive => "inconclusive",
            Verdict::Rejected => "rejected",
        })
    }
}

/// The outcome of a checkpoint's variance test.
#[derive(Clone, Debug, PartialEq)]
pub struct VarianceTest {
    /// The reference variance of one replica flow.
    pub reference: f64,
    /// `s^2 / reference`.
    pub ratio: f64,
    /// The excess kurtosis used in the correction.
    pub excess_kurtosis: f64,
    /// The degrees of freedom `d` of the scaled chi-square `d s^2 / sigma^2 ~ chi2_d`:
    /// `d = 2 / (2 / (n - 1) + kappa / n)` (`n - 1` for normal replicas).
    pub degrees_of_freedom: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// Its Holm threshold.
    pub threshold: f64,
    /// Rejected by Holm.
    pub rejected: bool,
    /// The variance ratios below and above 1 that the test detects with 90% power at the
    /// Bonferroni level.
    pub detectable_ratio: (f64, f64),
    /// Where the reference came from.
    pub source: String,
    /// The test: the kurtosis-corrected chi-square against an exact variance, or
    /// Brown-Forsythe against reference-lattice replicas (then `reference` is their sample
    /// variance, `degrees_of_freedom` is `n + m - 2`, and the kurtosis and detectable ratios
    /// are NaN: the test has no closed-form power).
    pub method: VarianceMethod,
}

/// How a checkpoint's spread was tested.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarianceMethod {
    /// `d s^2 / sigma^2 ~ chi2_d` against the exact variance, kurtosis-corrected.
    ChiSquare,
    /// Brown and Forsythe (J. Am. Stat. Assoc. 69 (1974) 364): Student's t on the absolute
    /// deviations from each sample's median, against reference-lattice replicas.
    BrownForsythe,
}

/// The outcome of one checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckpointResult {
    /// The checkpoint's label.
    pub label: String,
    /// How it was decided.
    pub method: Method,
    /// Number of replicas.
    pub replicas: usize,
    /// The exact flow.
    pub target: f64,
    /// The mean of the replica flows.
    pub estimate: f64,
    /// The standard error of the mean, `s / sqrt(n)`.
    pub std_error: f64,
    /// `estimate - target`, relative to `target`.
    pub relative_error: f64,
    /// The t statistic (0 for exact equality).
    pub t: f64,
    /// The two-sided p-value (1 or 0 for exact equality).
    pub p_value: f64,
    /// The Holm threshold this p-value was compared with (`alpha / (m - rank)`).
    pub threshold: f64,
    /// Confidence interval for the mean at the Bonferroni level `1 - alpha/m`.
    pub ci: (f64, f64),
    /// The smallest relative bias this run detects with 90% power at `alpha/m`
    /// (noncentral t at the measured standard deviation).
    pub detectable_relative_bias: f64,
    /// The power gate's bound ([`Checkpoint::max_bias`]).
    pub max_bias: f64,
    /// The variance test, when one was run.
    pub variance_test: Option<VarianceTest>,
    /// Notes: why a variance test was skipped, what exact equality checked, values
    /// accepted at the range's end, the replicas or steps an inconclusive run needs, the
    /// burn-in advice of a rejection.
    pub notes: Vec<String>,
    /// For an inconclusive checkpoint: the replicas (at these steps) that would reach
    /// `max_bias` at the measured variance.
    pub replicas_needed: Option<u64>,
    /// For an inconclusive checkpoint with known steps: the counted steps per replica
    /// (at these replicas) that would reach it (standard error `~ T^{-1/2}`).
    pub steps_needed: Option<u64>,
    /// The verdict.
    pub verdict: Verdict,
    /// The first replica outside the physical range (index and flow), which rejects the
    /// checkpoint under [`RangePolicy::Reject`].
    pub outside_range: Option<OutsideRange>,
    /// The velocity (hops per particle per step): exact, estimate, confidence interval
    /// (the flow's, scaled by `L / N`: the same test).
    pub velocity: Velocity,
    /// The velocity in calibrated real-world units, when the checkpoint has them:
    /// `(exact, estimate)` in vehicle lengths per step and `(exact, estimate)` in km/h.
    pub velocity_real_world: Option<RealWorldVelocity>,
}

/// A replica flow outside the physical range of its rule and ring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutsideRange {
    /// The replica's index (from 0, in input order).
    pub replica: usize,
    /// Its flow.
    pub flow: f64,
}

/// The velocity `v = J L / N` (hops per particle per time step) of a checkpoint: the
/// flow's figures scaled by `L / N` (the same test).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Velocity {
    /// The exact velocity.
    pub exact: f64,
    /// The mean of the replicas.
    pub estimate: f64,
    /// The confidence interval (the flow's, scaled).
    pub ci: (f64, f64),
}

/// The velocity in calibrated real-world units (DESIGN.md 2.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealWorldVelocity {
    /// Exact, in vehicle lengths per time step.
    pub exact_vehicle_lengths_per_step: f64,
    /// Measured, in vehicle lengths per time step.
    pub estimate_vehicle_lengths_per_step: f64,
    /// Exact, in km/h.
    pub exact_km_per_h: f64,
    /// Measured, in km/h.
    pub estimate_km_per_h: f64,
}

/// A certificate: every checkpoint's result under one family-wise alpha.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// Family-wise alpha.
    pub alpha: f64,
    /// One result per checkpoint, in input order.
    pub results: Vec<CheckpointResult>,
}

/// Certifies `checkpoints` at family-wise `alpha`.
///
/// Every checkpoint's mean test (Student t; exact equality for deterministic rules) and
/// variance test (where a reference variance exists: [`VarianceReference`]) form one
/// Holm family of `m` tests at `alpha`. A checkpoint is [`Verdict::Rejected`] when one of
/// its tests is rejected or a replica lies outside the physical range;
/// [`Verdict::Inconclusive`] when none is but its run could not have detected a relative
/// bias of [`Checkpoint::max_bias`] with 90% power at `alpha / m` (noncentral t: the power
/// gate); [`Verdict::Certified`] otherwise. The variance test only rejects: it is not in
/// the power gate, and the result states the variance ratios it could detect.
///
/// Two requirements of the test: the replicas are **independent** (their own seeds), and
/// each starts **stationary** (an exact stationary sample, or after a burn-in long enough
/// to forget its start). Shared seeds give too little spread (the variance test rejects);
/// an unrelaxed start gives a bias (the mean test rejects, with burn-in advice where the
/// rule's relaxation explains the bias).
///
/// # Errors
/// [`Error::OutOfRange`] for `alpha` outside (0, 1) or `max_bias` not in (0, inf);
/// [`Error::Data`] for an empty list, a checkpoint with fewer than [`MIN_REPLICAS`]
/// replicas (t test) or none (exact), a non-finite replica, or (under
/// [`RangePolicy::BadInput`]) a replica beyond the checkpoint's physical range by more
/// than [`RANGE_TOLERANCE`] (each naming the value).
pub fn certify_checkpoints(checkpoints: &[Checkpoint], alpha: f64) -> Result<Certificate, Error> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(Error::out_of_range("alpha", alpha, "(0, 1)"));
    }
    if checkpoints.is_empty() {
        return Err(Error::Data {
            reason: "no checkpoints: there is nothing to certify".into(),
        });
    }
    let mut prepared = Vec::with_capacity(checkpoints.len());
    let mut range_notes = Vec::with_capacity(checkpoints.len());
    for c in checkpoints {
        if !(c.max_bias > 0.0 && c.max_bias.is_finite()) {
            return Err(Error::out_of_range("max_bias", c.max_bias, "(0, inf)"));
        }
        let min = match c.method {
            Method::StudentT => MIN_REPLICAS,
            Method::ExactEquality => 1,
        };
        if c.replicas.len() < min {
            return Err(Error::Data {
                reason: format!(
                    "{}: {} replicas given, at least {min} needed",
                    c.label,
                    c.replicas.len()
                ),
            });
        }
        if let Some((i, v)) = c.replicas.iter().enumerate().find(|(_, v)| {
            !v.is_finite() || (c.out_of_range == RangePolicy::BadInput && c.outside(**v))
        }) {
            return Err(Error::Data {
                reason: format!(
                    "{}: replica {} has flow {v}, outside the physical range [{}, {}] of this rule and ring (tolerance {RANGE_TOLERANCE:e} relative)",
                    c.label, i, c.range.0, c.range.1
                ),
            });
        }
        // Values beyond the range's end by rounding only are taken as the end.
        let mut c = c.clone();
        let mut clamped = 0usize;
        for i in 0..c.replicas.len() {
            let v = c.replicas[i];
            if !c.outside(v) && (v < c.range.0 || v > c.range.1) {
                c.replicas[i] = v.clamp(c.range.0, c.range.1);
                clamped += 1;
            }
        }
        range_notes.push((clamped > 0).then(|| {
            format!(
                "{clamped} replica flows beyond the physical range [{:e}, {:e}] by at most {RANGE_TOLERANCE:e} relative (floating-point accumulation) were taken as its end",
                c.range.0, c.range.1
            )
        }));
        prepared.push(c);
    }
    let m = prepared
        .iter()
        .map(|c| {
            usize::from(c.method == Method::StudentT)
                + usize::from(stats::planned_variance_test(c).is_ok())
        })
        .sum::<usize>()
        .max(1);
    let bonferroni = alpha / m as f64;
    let mut results: Vec<CheckpointResult> =
        prepared.iter().map(|c| evaluate(c, bonferroni)).collect();
    // Holm step-down over every test of the family: (result, is the variance test).
    let mut family: Vec<(usize, bool)> = Vec::new();
    for (i, r) in results.iter().enumerate() {
        if r.method == Method::StudentT {
            family.push((i, false));
        }
        if r.variance_test.is_some() {
            family.push((i, true));
        }
    }
    let p_values: Vec<f64> = family
        .iter()
        .map(|&(i, var)| match var {
            false => results[i].p_value,
            true => results[i].variance_test.as_ref().expect("planned").p_value,
        })
        .collect();
    let mut mean_rejected = vec![false; results.len()];
    for (&(i, var), (threshold, rejected)) in family.iter().zip(holm(&p_values, alpha)) {
        if var {
            let v = results[i].variance_test.as_mut().expect("planned");
            v.threshold = threshold;
            v.rejected = rejected;
        } else {
            results[i].threshold = threshold;
            mean_rejected[i] = rejected;
        }
    }
    for (i, (r, c)) in results.iter_mut().zip(&prepared).enumerate() {
        if let Some(note) = range_notes[i].take() {
            r.notes.push(note);
        }
        let variance_rejected = r.variance_test.as_ref().is_some_and(|v| v.rejected);
        if r.method == Method::StudentT {
            r.verdict = if mean_rejected[i] || variance_rejected || r.outside_range.is_some() {
                Verdict::Rejected
            } else if r.detectable_relative_bias.is_nan() || r.detectable_relative_bias > c.max_bias
            {
                Verdict::Inconclusive
            } else {
                Verdict::Certified
            };
        } else if variance_rejected {
            r.verdict = Verdict::Rejected;
        }
        if let Some(v) = &r.variance_test {
            let outcome = if v.rejected {
                format!(
                    "p = {:.2e} <= {:.2e}: rejected ({} spread)",
                    v.p_value,
                    v.threshold,
                    if v.ratio > 1.0 {
                        "too much"
                    } else {
                        "too little"
                    }
                )
            } else {
                format!("p = {:.2e}", v.p_value)
            };
            r.notes.push(match v.method {
                VarianceMethod::BrownForsythe => format!(
                    "variance test ({}): s^2 / s_ref^2 = {:.4}, {outcome} (Brown-Forsythe, two-sided, {:.0} df; rejection-only)",
                    v.source, v.ratio, v.degrees_of_freedom
                ),
                VarianceMethod::ChiSquare => format!(
                    "variance test ({}): s^2 / sigma^2 = {:.4}, {outcome} (kurtosis-corrected chi-square, {:.1} df, excess kurtosis {:.2e}); detects ratios below {:.3} or above {:.3}",
                    v.source,
                    v.ratio,
                    v.degrees_of_freedom,
                    v.excess_kurtosis,
                    v.detectable_ratio.0,
                    v.detectable_ratio.1
                ),
            });
        }
        if r.verdict == Verdict::Inconclusive {
            inconclusive_advice(r, c, bonferroni);
        }
        if r.verdict == Verdict::Rejected && mean_rejected[i] {
            if let (Some(advice), Some(steps)) = (&c.burn_in_advice, c.steps) {
                let excess_hops = (r.estimate - r.target) / c.resolution.unwrap_or(f64::NAN);
                if excess_hops != 0.0
                    && excess_hops >= advice.excess_hops.0
                    && excess_hops <= advice.excess_hops.1
                {
                    r.notes.push(format!(
                        "burn-in: the estimate is {:.1} hops per replica {} the exact flow (relative {:+.2e} over T = {steps} steps), of the sign and size a transient from an unrelaxed (uniform) start causes; if the replicas were not started stationary, burn in at least {} steps (the rule's relaxation estimate) before counting",
                        excess_hops.abs(),
                        if excess_hops > 0.0 { "above" } else { "below" },
                        r.relative_error,
                        advice.steps
                    ));
                }
            }
        }
    }
    Ok(Certificate { alpha, results })
}

/// The replicas (and steps, when known) an inconclusive checkpoint would need.
fn inconclusive_advice(r: &mut CheckpointResult, c: &Checkpoint, a: f64) {
    let n = r.replicas as u64;
    let sd = r.std_error * (n as f64).sqrt();
    let bias = c.max_bias * if r.target != 0.0 { r.target.abs() } else { 1.0 };
    if sd > 0.0 {
        r.replicas_needed = stats::replicas_for_bias(n, sd, a, bias);
    }
    if let Some(t) = c.steps {
        let ratio = r.detectable_relative_bias / c.max_bias;
        if ratio.is_finite() {
            r.steps_needed = Some((t as f64 * ratio * ratio).ceil() as u64);
        }
    }
    let replicas = match r.replicas_needed {
        Some(k) => format!("about {k} replicas of the same length"),
        None => "more replicas".into(),
    };
    let steps = match r.steps_needed {
        Some(t) => format!(", or about {t} counted steps per replica with these {n} replicas (standard error ~ T^-1/2, for runs much longer than the relaxation time)"),
        None => String::new(),
    };
    r.notes.push(format!(
        "inconclusive: this run detects only a relative bias of {:.2e} with 90% power at alpha/m = {a:.2e}, above max_bias = {:e}; at the measured variance {replicas}{steps} would reach max_bias",
        r.detectable_relative_bias, c.max_bias
    ));
}

impl Checkpoint {
    /// A Student-t checkpoint of flows read from a file ([`RangePolicy::BadInput`]) with
    /// the defaults: an exact target (`target_bound` 0), no real-world units, no one-hop resolution, `T` unknown,
    /// [`DEFAULT_MAX_BIAS`], no burn-in advice, and no variance test (for the reason
    /// given; set [`Checkpoint::variance`] where a reference is known). Set the fields
    /// that differ afterwards.
    pub fn student_t(
        label: String,
        target: f64,
        range: (f64, f64),
        replicas: Vec<f64>,
        velocity_scale: f64,
        no_variance_test_because: &str,
    ) -> Checkpoint {
        Checkpoint {
            label,
            target,
            target_bound: 0.0,
            range,
            out_of_range: RangePolicy::BadInput,
            method: Method::StudentT,
            replicas,
            velocity_scale,
            real_world: None,
            resolution: None,
            steps: None,
            max_bias: DEFAULT_MAX_BIAS,
            variance: VarianceReference::Skipped(no_variance_test_because.into()),
            burn_in_advice: None,
        }
    }

    /// Outside the physical range by more than [`RANGE_TOLERANCE`] (relative to the
    /// range's width).
    fn outside(&self, v: f64) -> bool {
        let tol = RANGE_TOLERANCE * (self.range.1 - self.range.0).abs().max(f64::MIN_POSITIVE);
        v < self.range.0 - tol || v > self.range.1 + tol
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn cp(label: &str, target: f64, replicas: Vec<f64>) -> Checkpoint {
        Checkpoint {
            max_bias: 1.0,
            ..Checkpoint::student_t(label.into(), target, (0.0, 1.0), replicas, 2.0, "unit test")
        }
    }

    /// 20 replicas `centre + 1e-3 (i mod 5 - 2)`: mean `centre`, sample sd 1.45e-3
    /// (by hand: the deviations -2..2 repeat 4 times, sum of squares 40e-6 over 19).
    fn spread(centre: f64) -> Vec<f64> {
        (0..20)
            .map(|i| centre + 1e-3 * ((i % 5) as f64 - 2.0))
            .collect()
    }

    #[test]
    fn alpha_and_max_bias_outside_their_ranges_are_named_errors() {
        // DESIGN.md 4 / the doc of certify_checkpoints: alpha in (0, 1), max_bias in
        // (0, inf); each refusal names the value as given. Both ends of each range are
        // refused (alpha = 1 would make every test reject; max_bias = 0 or inf would make
        // the power gate meaningless).
        let ok = cp("a", 0.5, spread(0.5));
        for alpha in [0.0, 1.0, -1e-6, 1.5, f64::NAN] {
            let err = certify_checkpoints(std::slice::from_ref(&ok), alpha).unwrap_err();
            assert!(
                err.to_string()
                    .contains(&format!("alpha = {alpha} is outside (0, 1)")),
                "{alpha}: {err}"
            );
        }
        for max_bias in [0.0, -0.01, f64::INFINITY, f64::NAN] {
            let c = Checkpoint {
                max_bias,
                ..ok.clone()
            };
            let err = certify_checkpoints(&[c], 1e-6).unwrap_err();
            assert!(
                err.to_string()
                    .contains(&format!("max_bias = {max_bias} is outside (0, inf)")),
                "{max_bias}: {err}"
            );
        }
        // The smallest and largest admissible values are accepted.
        assert!(certify_checkpoints(std::slice::from_ref(&ok), 1.0 - 1e-12).is_ok());
        let tiny = Checkpoint {
            max_bias: f64::MIN_POSITIVE,
            ..ok
        };
        assert!(certify_checkpoints(&[tiny], 1e-6).is_ok());
    }

    #[test]
    fn flows_a_few_ulps_beyond_either_end_are_taken_as_that_end_and_counted() {
        // RANGE_TOLERANCE: beyond the range by floating-point accumulation only (here
        // 1e-16 on a range of width 0.2, far inside 1e-12 of it) is the range's end,
        // with a note counting such replicas. A value inside the range or exactly at an
        // end is not touched and not counted.
        let mut reps = spread(0.2);
        reps[0] = 0.1;
        reps[1] = 0.3;
        let mut c = cp("ends", 0.2, reps.clone());
        c.range = (0.1, 0.3);
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        assert!(
            cert.results[0]
                .notes
                .iter()
                .all(|n| !n.contains("taken as its end")),
            "{:?}",
            cert.results[0].notes
        );
        let inside = cert.results[0].estimate;
        // Now one replica just below the lower end and one just above the upper end:
        // both taken as the ends, so the estimate is the same as above (exact ends).
        c.replicas[0] = 0.1 - 1e-16;
        c.replicas[1] = 0.3 + 1e-16;
        assert!(c.replicas[0] < 0.1 && c.replicas[1] > 0.3);
        let cert = certify_checkpoints(&[c], 1e-6).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.estimate, inside);
        assert_eq!(r.outside_range, None);
        let notes: Vec<&String> = r
            .notes
            .iter()
            .filter(|n| n.contains("taken as its end"))
            .collect();
        assert_eq!(notes.len(), 1, "{:?}", r.notes);
        assert!(
            notes[0].starts_with("2 replica flows beyond"),
            "{}",
            notes[0]
        );
    }

    #[test]
    fn a_simulated_replica_beyond_the_range_rejects_its_checkpoint() {
        // RangePolicy::Reject (flows measured by `certify` from a simulator): a replica
        // with more hops than the rule allows is a rejection naming the replica, however
        // well the mean agrees otherwise; it is not taken as the range's end. Here 1.5
        // on the range [0, 1], far beyond RANGE_TOLERANCE.
        let mut reps = spread(0.5);
        reps[3] = 1.5;
        let mut c = cp("simulated", 0.5, reps);
        c.out_of_range = RangePolicy::Reject;
        let cert = certify_checkpoints(&[c], 1e-6).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.verdict, Verdict::Rejected, "{}", cert.summary());
        assert_eq!(
            r.outside_range,
            Some(OutsideRange {
                replica: 3,
                flow: 1.5
            })
        );
        assert_eq!(r.p_value, 0.0);
    }

    #[test]
    fn non_finite_replicas_are_named_errors_under_either_policy() {
        // The doc of certify_checkpoints: a non-finite replica is bad input whatever the
        // range policy (a NaN compares false with every end, so no range test sees it).
        for policy in [RangePolicy::BadInput, RangePolicy::Reject] {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut c = cp("nan", 0.5, spread(0.5));
                c.out_of_range = policy;
                c.replicas[7] = bad;
                let err = certify_checkpoints(&[c], 1e-6).unwrap_err();
                assert!(
                    err.to_string()
                        .contains(&format!("replica 7 has flow {bad}")),
                    "{policy:?} {bad}: {err}"
                );
            }
        }
    }

    #[test]
    fn the_range_tolerance_is_relative_to_the_width_and_inclusive() {
        // RANGE_TOLERANCE = 1e-12 of the range's width: on [0.1, 0.3] (width 0.2) a flow
        // 1e-13 above the end (half the tolerance) is the end, 3e-13 above it (1.5 times)
        // is outside (bad input naming the replica). "By more than" the tolerance: on
        // [0, 1] (width exactly 1, so the tolerance is exactly 1e-12 and both sides of
        // the comparison round the same way) flows at exactly -1e-12 and 1 + 1e-12 are
        // still the ends.
        let mut c = cp("width", 0.2, spread(0.2));
        c.range = (0.1, 0.3);
        c.replicas[0] = 0.3 + 1e-13;
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        assert!(
            cert.summary().contains("1 replica flows beyond"),
            "{}",
            cert.summary()
        );
        c.replicas[0] = 0.3 + 3e-13;
        let err = certify_checkpoints(&[c.clone()], 1e-6).unwrap_err();
        assert!(err.to_string().contains("replica 0 has flow"), "{err}");
        c.replicas[0] = 0.1 - 3e-13;
        let err = certify_checkpoints(&[c], 1e-6).unwrap_err();
        assert!(err.to_string().contains("replica 0 has flow"), "{err}");
        let mut c = cp("edges", 0.5, spread(0.5));
        c.replicas[0] = -1e-12;
        c.replicas[1] = 1.0 + 1e-12;
        let cert = certify_checkpoints(&[c], 1e-6).unwrap();
        assert!(
            cert.summary().contains("2 replica flows beyond"),
            "{}",
            cert.summary()
        );
    }

    #[test]
    fn the_bonferroni_level_counts_every_test_of_the_family() {
        // m = the Student-t mean tests plus the planned variance tests (exact-equality
        // checkpoints are not in the family): here a t checkpoint with an exact variance
        // (2 tests), one without (1) and an exact-equality one (0), so m = 3 and at
        // alpha = 0.03 each confidence interval is at the level 1 - 0.01:
        // mean +- t_{19, 0.995} SE, with t_{19, 0.995} = 2.860934606464979 (mpmath 1.3,
        // dps 30: the root of the regularized incomplete beta form of the t cdf).
        let mut with_var = cp("with variance", 0.5, spread(0.5));
        with_var.variance = VarianceReference::Exact {
            variance: 2.1e-6, // the spread's s^2 = 40e-6 / 19, so not rejected
            excess_kurtosis: 0.0,
            source: "unit test".into(),
        };
        let without = cp("without", 0.25, spread(0.25));
        let mut exact = cp("exact", 0.3, vec![0.3; 3]);
        exact.method = Method::ExactEquality;
        let cert = certify_checkpoints(&[with_var, without, exact], 0.03).unwrap();
        for r in &cert.results[..2] {
            let half = (r.ci.1 - r.ci.0) / (2.0 * r.std_error);
            assert!(
                (half - 2.860_934_606_464_979).abs() < 1e-8,
                "{}: {half}",
                r.label
            );
        }
        assert!(cert.results[0].variance_test.is_some());
        assert!(cert.certified(), "{}", cert.summary());
    }

    #[test]
    fn a_run_that_detects_exactly_max_bias_passes_the_power_gate() {
        // Certified when the run can detect a relative bias of max_bias with 90% power
        // (the doc of certify_checkpoints: inconclusive only when it could not): with
        // max_bias set to the run's own detectable bias the gate passes; a hair below it,
        // it does not.
        let mut c = cp("gate", 0.5, spread(0.5));
        let d =
            certify_checkpoints(&[c.clone()], 1e-6).unwrap().results[0].detectable_relative_bias;
        assert!(d > 0.0 && d < 1.0, "{d}");
        c.max_bias = d;
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        assert_eq!(cert.results[0].detectable_relative_bias, d);
        assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
        c.max_bias = d * (1.0 - 1e-12);
        let cert = certify_checkpoints(&[c], 1e-6).unwrap();
        assert_eq!(cert.verdict(), Verdict::Inconclusive, "{}", cert.summary());
    }

    #[test]
    fn the_advice_of_an_inconclusive_run_is_what_would_pass_the_gate() {
        // An inconclusive run says how many replicas, or how many counted steps per
        // replica (standard error ~ T^-1/2), would reach max_bias. Checked by doing what
        // it says: with the steps advised (simulated by shrinking every replica's
        // deviation from the mean by sqrt(T / T_needed), which is what T_needed steps do
        // to the standard error) the run is certified; with 2% fewer steps it is not.
        let mut c = cp("weak", 0.5, spread(0.5));
        c.max_bias = 1e-3;
        c.steps = Some(1000);
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.verdict, Verdict::Inconclusive, "{}", cert.summary());
        let t_needed = r.steps_needed.unwrap();
        assert!(t_needed > 1000, "{t_needed}");
        assert!(
            cert.summary()
                .contains(&format!("about {t_needed} counted steps per replica")),
            "{}",
            cert.summary()
        );
        let mean = r.estimate;
        let at = |steps: f64| {
            let shrink = (1000.0 / steps).sqrt();
            let mut longer = c.clone();
            longer.replicas = c
                .replicas
                .iter()
                .map(|v| mean + (v - mean) * shrink)
                .collect();
            longer.steps = Some(steps as u64);
            certify_checkpoints(&[longer], 1e-6).unwrap().verdict()
        };
        assert_eq!(at(t_needed as f64), Verdict::Certified);
        assert_eq!(at(0.98 * t_needed as f64), Verdict::Inconclusive);
        // Identical replicas (zero sample variance) resolve the flow to one hop at best:
        // no count of replicas of the same length is advised, and certainly not the
        // run's own 16 (L = 32, T = 4000: one hop is 1/(L T) = 7.8e-6 of flow, 8e-5
        // relative to 12387 / (L T), above max_bias = 1e-5).
        let (l, t) = (32.0, 4000.0);
        let mut same = cp("sweep", 12387.0 / (l * t), vec![12387.0 / (l * t); 16]);
        same.resolution = Some(1.0 / (l * t));
        same.max_bias = 1e-5;
        let cert = certify_checkpoints(&[same], 1e-6).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.verdict, Verdict::Inconclusive, "{}", cert.summary());
        assert_eq!(r.replicas_needed, None);
        assert!(
            cert.summary().contains("more replicas"),
            "{}",
            cert.summary()
        );
    }

    #[test]
    fn burn_in_advice_only_for_a_mean_rejection_a_transient_explains() {
        // L = 10, T = 1000 (one hop 1e-4 of flow): replicas 0.005 below the exact 0.3
        // are 50 hops per replica below it (t = -15 with 19 df: rejected at 1e-6). The
        // advice is given when that excess lies in the rule's transient interval, and
        // names the size, the side and the burn-in; not for an excess of the other sign
        // or beyond the interval, and not when only the variance test rejected.
        let mut c = cp("transient", 0.3, spread(0.295));
        c.resolution = Some(1e-4);
        c.steps = Some(1000);
        let with = |c: &Checkpoint, interval: (f64, f64)| {
            let mut c = c.clone();
            c.burn_in_advice = Some(BurnInAdvice {
                steps: 200,
                excess_hops: interval,
            });
            let cert = certify_checkpoints(&[c], 1e-6).unwrap();
            assert_eq!(cert.verdict(), Verdict::Rejected, "{}", cert.summary());
            cert.results[0]
                .notes
                .iter()
                .find(|n| n.starts_with("burn-in:"))
                .cloned()
        };
        let note = with(&c, (-100.0, 0.0)).expect("advice");
        assert!(
            note.contains("the estimate is 50.0 hops per replica below the exact flow"),
            "{note}"
        );
        assert!(note.contains("burn in at least 200 steps"), "{note}");
        assert_eq!(with(&c, (0.0, 100.0)), None);
        assert_eq!(with(&c, (-100.0, -60.0)), None);
        assert_eq!(with(&c, (-40.0, 0.0)), None);
        // Above the exact flow: "above".
        let mut up = c.clone();
        up.replicas = spread(0.305);
        let note = with(&up, (0.0, 100.0)).expect("advice");
        assert!(note.contains("50.0 hops per replica above"), "{note}");
        // Only the spread rejected (one hop low, t = -0.3; reference variance 1e-8
        // against s^2 = 2.1e-6): no advice, whatever the interval.
        let mut spread_only = cp("spread", 0.3, spread(0.2999));
        spread_only.resolution = Some(1e-4);
        spread_only.steps = Some(1000);
        spread_only.variance = VarianceReference::Exact {
            variance: 1e-8,
            excess_kurtosis: 0.0,
            source: "unit test".into(),
        };
        assert_eq!(with(&spread_only, (-100.0, 100.0)), None);
    }
}
