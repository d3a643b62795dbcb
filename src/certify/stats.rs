//! The statistics of a checkpoint: mean and standard error, Student's t, the power
//! figure, and Holm's step-down over a family of tests.

use super::*;
use statrs::distribution::{ContinuousCDF, StudentsT};

fn mean_and_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x
        .iter()
        .map(|v| {
            let d = v - mean;
            d * d
        })
        .sum::<f64>()
        / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Holm's step-down procedure (Holm, Scand. J. Statist. 6 (1979) 65) at family-wise
/// `alpha` over `m = p_values.len()` hypotheses: sort the p-values increasingly,
/// `p_(1) <= ... <= p_(m)`; reject `H_(1), ..., H_(k)` for the largest `k` such that
/// `p_(j) <= alpha / (m - j + 1)` for every `j <= k`. Returns, in input order, each
/// hypothesis's threshold `alpha / (m - rank)` (rank from 0 in the sorted order) and
/// whether it is rejected. It controls the family-wise error rate at `alpha` under any
/// dependence, and rejects everything Bonferroni (`alpha / m`) rejects.
pub fn holm(p_values: &[f64], alpha: f64) -> Vec<(f64, bool)> {
    let m = p_values.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p_values[a].total_cmp(&p_values[b]));
    let mut out = vec![(alpha, false); m];
    let mut still_rejecting = true;
    for (rank, &i) in order.iter().enumerate() {
        let threshold = alpha / (m - rank) as f64;
        still_rejecting = still_rejecting && p_values[i] <= threshold;
        out[i] = (threshold, still_rejecting);
    }
    out
}

/// `P(|T'| > c)` for `T'` a noncentral t variable with `nu` degrees of freedom and
/// noncentrality `delta`: the power of the two-sided one-sample t test at critical value
/// `c` when the true mean is `delta` standard errors (of the true sigma) off.
///
/// # Formula
/// `T' = (Z + delta) / U` with `U = sqrt(chi2_nu / nu)` independent of `Z ~ N(0, 1)`, so
/// `P(|T'| > c) = E_U[Phi(-(c U - delta)) + Phi(-(c U + delta))]`, integrated over the
/// density `f(u) = 2 (nu/2)^{nu/2} / Gamma(nu/2) u^{nu-1} e^{-nu u^2 / 2}` by composite
/// Simpson on `[max(0, 1 - 14 w), 1 + 14 w]`, `w = 1 / sqrt(2 nu)` (about the sd of `U`),
/// 600 panels (the integrand is smooth on the scale of `w`).
///
/// The range loses at most about `2e-11` of probability, for every `nu >= 1`: by
/// Laurent and Massart (Ann. Statist. 28 (2000) 1302, Lemma 1),
/// `P(chi2_nu >= nu + 2 sqrt(nu x) + 2 x) <= e^-x` and
/// `P(chi2_nu <= nu - 2 sqrt(nu x)) <= e^-x`; `U > 1 + 14 w` is
/// `chi2_nu > nu + 14 sqrt(2 nu) + 98`, beyond the first bound at `x = 49` (`e^-49 < 1e-21`);
/// `U < 1 - 14 w` (only for `nu > 98`) is `chi2_nu < nu - 14 sqrt(2 nu) + 98`, within the
/// second at `x = 24.7` for `nu = 99` (`2e-11`) and at `x = 49` from `nu = 286` on.
///
/// Accuracy (against two independent mpmath quadratures,
/// `docs/references/noncentral_t_power.py`): within 1e-9 at `nu = 1` and at `nu >= 3` (the
/// tests: `nu` = 1, 9, 19, 31, 999, 1e5); at `nu = 2`, 2.1e-9; at a non-integer `nu`
/// between 1 and 2 (a Welch degrees of freedom of 2 or 3 replicas) the `u^{nu-1}` cusp
/// at 0 costs Simpson more, 2e-4 at `nu = 1.5` (measured for `delta = 3`, `c = 2`).
pub fn noncentral_t_power(nu: f64, delta: f64, c: f64) -> f64 {
    use statrs::distribution::Normal;
    use statrs::function::gamma::ln_gamma;
    let normal = Normal::new(0.0, 1.0).expect("standard normal");
    let w = 1.0 / (2.0 * nu).sqrt();
    let lo = (1.0 - 14.0 * w).max(0.0);
    let hi = 1.0 + 14.0 * w;
    let log_norm = std::f64::consts::LN_2 + nu / 2.0 * (nu / 2.0).ln() - ln_gamma(nu / 2.0);
    debug_assert!(log_norm.is_finite());
    let f = |u: f64| -> f64 {
        if u <= 0.0 {
            // The density at u = 0 is 0 for nu > 1, but 2 phi(0) = e^log_norm for nu = 1
            // (U = |Z|; the general form gives 0 ln 0 = NaN); the tails sum to 1 there.
            return if nu == 1.0 { log_norm.exp() } else { 0.0 };
        }
        let density = (log_norm + (nu - 1.0) * u.ln() - nu * u * u / 2.0).exp();
        density * (normal.sf(c * u - delta) + normal.cdf(-c * u - delta))
    };
    let panels = 600;
    let h = (hi - lo) / panels as f64;
    let mut acc = f(lo) + f(hi);
    for i in 1..panels {
        acc += f(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    (acc * h / 3.0).clamp(0.0, 1.0)
}

/// The noncentrality `delta >= 0` at which the two-sided t test with `nu` degrees of
/// freedom and critical value `c` has power `power` ([`noncentral_t_power`], increasing
/// in `delta`, solved to a relative 1e-9). For `nu > 1e6` it is the normal limit
/// `c + z_power` (relative error O(1/nu), about `c^2 / (4 nu)`: the estimated sd is
/// almost exact). The smallest detectable bias is then `delta sigma / sqrt(n)`.
///
/// The root is bracketed from `[c, c + 2 max(z_power, 1)]` (the power at `delta = c` is
/// about 1/2), doubling the upper end until the power reaches `power`, and then found by
/// the Illinois variant of regula falsi (Dowell and Jarratt, BIT 11 (1971) 168): a
/// regula-falsi step, and when the same end of the bracket is kept twice in a row its
/// function value is halved, which makes both ends converge (superlinearly, order 1.44)
/// instead of one end staying put. It returns the upper end `b` once
/// `b - a <= 1e-9 b`: the power at the result is at least `power`, and below it at
/// `delta (1 - 1e-9)`. Cost, measured in the tests at levels `a` of 1e-12 to 0.5
/// (`c = t_{nu, 1 - a/2}`): 11 or 12 power integrals from 100 replicas up
/// (`99 <= nu <= 1e6`), 8 to 33 below (the most at 2 replicas and level 1e-12, where the
/// integral's own 1e-9 accuracy is at the scale of the tolerance); plain regula falsi,
/// used before, took 28 to 47 on the same grid (median 45), a bisection of the bracket
/// about 34.
pub fn noncentrality_for_power(nu: f64, c: f64, power: f64) -> f64 {
    noncentrality_and_evaluations(nu, c, power).0
}

/// [`noncentrality_for_power`] and the number of power integrals it evaluated.
fn noncentrality_and_evaluations(nu: f64, c: f64, power: f64) -> (f64, u32) {
    use statrs::distribution::Normal;
    let z = Normal::new(0.0, 1.0)
        .expect("standard normal")
        .inverse_cdf(power);
    if nu > 1e6 {
        // The normal limit (the estimated sd is then exact to O(1/nu)); the far tail
        // Phi(-c - delta) is below 1e-9 for the levels used here.
        return (c + z, 0);
    }
    let mut evaluations = 0;
    let mut g = |d: f64| {
        evaluations += 1;
        noncentral_t_power(nu, d, c) - power
    };
    // Bracket [a, b] with g(a) < 0 <= g(b).
    let (mut a, mut b) = (c, c + z.max(1.0) * 2.0);
    let (mut ga, mut gb) = (g(a), g(b));
    for _ in 0..60 {
        if gb >= 0.0 {
            break;
        }
        (a, ga) = (b, gb);
        b *= 2.0;
        gb = g(b);
    }
    // Illinois: `kept` is the end the last step kept (-1 the lower, 1 the upper).
    let mut kept = 0;
    for _ in 0..100 {
        if b - a <= 1e-9 * b {
            break;
        }
        let mut x = (a * gb - b * ga) / (gb - ga);
        if !(x > a && x < b) {
            x = 0.5 * (a + b);
        }
        let gx = g(x);
        if gx < 0.0 {
            (a, ga) = (x, gx);
            if kept == 1 {
                gb *= 0.5;
            }
            kept = 1;
        } else {
            (b, gb) = (x, gx);
            if kept == -1 {
                ga *= 0.5;
            }
            kept = -1;
        }
    }
    (b, evaluations)
}

/// The critical value `t_{nu, 1 - a/2}` of the two-sided t test at level `a`: statrs's
/// inverse for `nu <= 1e4`; beyond, the Cornish-Fisher expansion
/// `z + (z^3 + z) / (4 nu) + (5 z^5 + 16 z^3 + 3 z) / (96 nu^2)` (Abramowitz and Stegun
/// 26.7.5), since statrs's incomplete-beta inverse slows down without bound as `nu`
/// grows. There `z = -Phi^-1(a / 2)`, from the lower tail (`Phi^-1(1 - a / 2)` would lose
/// the digits of a small `a` in rounding `1 - a / 2`: 1e-9 at `a = 1e-8`). The
/// expansion's error is about its next term `(3 z^7 + 19 z^5 + 17 z^3 - 15 z) / (384 nu^3)`:
/// at `nu = 1e4`, 1.3e-12 relative for `a = 0.05`, 1.4e-10 for `a = 1e-6`, 3.3e-10 for
/// `a = 1e-8` (mpmath, `docs/references/stats_references.py`).
pub fn t_critical(nu: f64, a: f64) -> f64 {
    if nu <= 1e4 {
        return StudentsT::new(0.0, 1.0, nu)
            .expect("nu > 0")
            .inverse_cdf(1.0 - a / 2.0);
    }
    use statrs::distribution::Normal;
    let z = -Normal::new(0.0, 1.0)
        .expect("standard normal")
        .inverse_cdf(a / 2.0);
    let z3 = z * z * z;
    z + (z3 + z) / (4.0 * nu) + (5.0 * z3 * z * z + 16.0 * z3 + 3.0 * z) / (96.0 * nu * nu)
}

/// The smallest detectable absolute bias of the mean of `n` replicas with standard
/// deviation `sd` at two-sided level `a` with power [`POWER`] (noncentral t).
pub fn detectable_bias(n: u64, sd: f64, a: f64) -> f64 {
    let nu = (n - 1) as f64;
    noncentrality_for_power(nu, t_critical(nu, a), POWER) * sd / (n as f64).sqrt()
}

/// The fewest replicas (at least `from`) whose mean detects an absolute bias `bias` at
/// level `a` with power [`POWER`], for replicas of standard deviation `sd`; `None` beyond
/// `1e9`.
///
/// # Method
/// The count `n` suffices when `detectable_bias(n) <= bias`, i.e. `n >= (delta(n) sd /
/// bias)^2` with `delta` the noncentrality of [`noncentrality_for_power`] at `nu = n - 1`.
/// Four steps of that fixed point give a guess (capped at `1e9`, since the first steps from a
/// small `from` overshoot), and [`least_from_guess`] finds the fewest count from it. From 100
/// replicas up the guess is within one of the answer and the whole search evaluates
/// `detectable_bias` 3 times (measured on a grid of 576 requests: `from` 2 to 1000, `sd`
/// 0.3 to 3, `a` 1e-12 to 0.05, `bias` 2e-6 to 2; below 100 replicas 3 to 11 times).
pub fn replicas_for_bias(from: u64, sd: f64, a: f64, bias: f64) -> Option<u64> {
    let from = from.max(2);
    let ok = |n: u64| detectable_bias(n, sd, a) <= bias;
    if ok(from) {
        return Some(from);
    }
    least_from_guess(from, replicas_guess(from, sd, a, bias)?, REPLICAS_LIMIT, ok)
}

/// The largest replica count [`replicas_for_bias`] advises.
const REPLICAS_LIMIT: u64 = 1_000_000_000;

/// The guess of [`replicas_for_bias`]: four steps of `n = ceil((delta(n) sd / bias)^2)` from
/// `from`, each kept in `[from, 1e9]`; `None` if a step is NaN.
fn replicas_guess(from: u64, sd: f64, a: f64, bias: f64) -> Option<u64> {
    let mut guess = from;
    for _ in 0..4 {
        let nu = (guess - 1) as f64;
        let delta = noncentrality_for_power(nu, t_critical(nu, a), POWER);
        let next = ((delta * sd / bias).powi(2)).ceil();
        if next.is_nan() {
            return None;
        }
        guess = (next.min(REPLICAS_LIMIT as f64) as u64).max(from);
    }
    Some(guess)
}

/// The least `n` in `(lo, limit]` with `ok(n)`, for `ok` false up to some count and true
/// from it on, given that `ok(lo)` is false; `None` when `ok(limit)` is false too.
///
/// # Method
/// Galloping from `guess` (clamped into `(lo, limit]`) with steps 1, 2, 4, ...: down while
/// `ok` holds, up while it does not, then bisecting the last step. For an answer `d` away
/// from the guess it evaluates `ok` at most `2 (floor(log2(d + 1)) + 1)` times, and no count
/// twice (up: `2 ceil(log2(d + 1))`, the gallop's `ceil(log2(d + 1))` probes and the
/// bisection's one fewer; down: `2 (floor(log2(d + 1)) + 1)`, the guess, the probes up to the
/// first failing one, and the bisection).
fn least_from_guess(
    lo: u64,
    guess: u64,
    limit: u64,
    mut ok: impl FnMut(u64) -> bool,
) -> Option<u64> {
    if lo >= limit {
        return None;
    }
    let guess = guess.clamp(lo + 1, limit);
    let (mut lo, mut hi) = (lo, guess);
    let mut step = 1u64;
    if ok(guess) {
        while hi - lo > step {
            if !ok(hi - step) {
                lo = hi - step;
                break;
            }
            hi -= step;
            step *= 2;
        }
    } else {
        lo = guess;
        loop {
            if lo == limit {
                return None;
            }
            let probe = lo.saturating_add(step).min(limit);
            if ok(probe) {
                hi = probe;
                break;
            }
            lo = probe;
            step *= 2;
        }
    }
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if ok(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The variance test of `n` replicas with sample variance `s2` against a reference
/// variance `sigma2` of one replica whose excess kurtosis is `kappa`, at two-sided level
/// `a`: returns `(degrees of freedom d, p-value, detectable ratios (below, above))`.
///
/// # Formula
/// `Var(s^2) / sigma^4 = 2 / (n - 1) + kappa / n` (exact for i.i.d. replicas; e.g.
/// Casella and Berger, ex. 5.8). The statistic `d s^2 / sigma^2` is referred to `chi2_d`
/// with `d = 2 / (2 / (n - 1) + kappa / n)`, the scaled chi-square matching the first two
/// moments of `s^2` (for normal replicas, `kappa = 0`, it is the exact `chi2_{n-1}` law).
/// The p-value is `2 min(P(chi2_d <= x), P(chi2_d >= x))`, both from statrs
/// (`cdf`/`sf`). The detectable ratios at power [`POWER`] are
/// `q_{a/2} / q_{0.9}` and `q_{1 - a/2} / q_{0.1}` (`q` the chi2_d quantiles).
pub fn variance_test(n: usize, s2: f64, sigma2: f64, kappa: f64, a: f64) -> (f64, f64, (f64, f64)) {
    use statrs::distribution::ChiSquared;
    let nf = n as f64;
    let d = 2.0 / (2.0 / (nf - 1.0) + kappa / nf);
    let chi = ChiSquared::new(d).expect("d > 0");
    let x = d * s2 / sigma2;
    let p = (2.0 * chi.cdf(x).min(chi.sf(x))).min(1.0);
    let q = |pr: f64| chi.inverse_cdf(pr);
    let detect = (q(a / 2.0) / q(POWER), q(1.0 - a / 2.0) / q(1.0 - POWER));
    (d, p, detect)
}

/// The variance test a checkpoint will run, or the note saying why none is run.
pub(super) enum PlannedVariance<'a> {
    /// Against an exact variance: (variance, excess kurtosis, source).
    Exact(f64, f64, String),
    /// Against reference replicas (Brown-Forsythe).
    Sample(&'a [f64], String),
}

/// The variance test a checkpoint will run, or the note saying why none is run.
pub(super) fn planned_variance_test(c: &Checkpoint) -> Result<PlannedVariance<'_>, String> {
    if c.method != Method::StudentT {
        return Err("no variance test: exact equality".into());
    }
    match &c.variance {
        VarianceReference::Skipped(why) => Err(format!("no variance test: {why}")),
        VarianceReference::ReferenceSample { replicas, source } => {
            if replicas.len() < 2 || replicas.iter().any(|v| !v.is_finite()) {
                Err("no variance test: fewer than 2 finite reference replicas".into())
            } else {
                Ok(PlannedVariance::Sample(replicas, source.clone()))
            }
        }
        VarianceReference::Exact {
            variance,
            excess_kurtosis,
            source,
        } => {
            if !(*variance > 0.0 && variance.is_finite()) {
                Err(format!("no variance test: reference variance {variance:e}"))
            } else if excess_kurtosis.abs().is_nan() || excess_kurtosis.abs() > MAX_EXCESS_KURTOSIS
            {
                Err(format!(
                    "no variance test: excess kurtosis {excess_kurtosis:.3} of a replica flow is beyond {MAX_EXCESS_KURTOSIS} (the scaled chi-square level is not trusted; use longer runs)"
                ))
            } else {
                Ok(PlannedVariance::Exact(
                    *variance,
                    *excess_kurtosis,
                    source.clone(),
                ))
            }
        }
    }
}

/// The sample variance.
fn sample_variance(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    // `d * d` rather than `(v - m) * (v - m)`: replacing one factor by `v + m` gives
    // sum(v^2 - m^2) = sum((v - m)^2) for the mean m, an equivalent mutant.
    x.iter()
        .map(|v| {
            let d = v - m;
            d * d
        })
        .sum::<f64>()
        / (n - 1.0)
}

/// The Brown-Forsythe test's two-sided p-value for equal spreads of `a` and `b` (Brown
/// and Forsythe, J. Am. Stat. Assoc. 69 (1974) 364): Student's t on the absolute
/// deviations from each sample's median (pooled variance, `n_a + n_b - 2` degrees of
/// freedom; the two-group ANOVA F is its square); 1 when every deviation is 0 in both, 0
/// when the deviations are constant within each sample but differ between them. Chosen
/// over the F test of the variance ratio because that test's level depends on the
/// kurtosis of the replicas, while the median-centred deviations keep it close to nominal
/// for skewed and heavy-tailed samples.
pub fn brown_forsythe(a: &[f64], b: &[f64]) -> f64 {
    fn median(x: &[f64]) -> f64 {
        let mut v = x.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        }
    }
    let dev = |x: &[f64]| -> Vec<f64> {
        let m = median(x);
        x.iter().map(|v| (v - m).abs()).collect()
    };
    let (da, db) = (dev(a), dev(b));
    let (na, nb) = (da.len() as f64, db.len() as f64);
    let (ma, mb) = (da.iter().sum::<f64>() / na, db.iter().sum::<f64>() / nb);
    let pooled =
        ((na - 1.0) * sample_variance(&da) + (nb - 1.0) * sample_variance(&db)) / (na + nb - 2.0);
    let se = (pooled * (1.0 / na + 1.0 / nb)).sqrt();
    if se == 0.0 {
        return if ma == mb { 1.0 } else { 0.0 };
    }
    let dist = StudentsT::new(0.0, 1.0, na + nb - 2.0).expect("df > 0");
    (2.0 * dist.sf(((ma - mb) / se).abs())).min(1.0)
}

pub(super) fn evaluate(c: &Checkpoint, bonferroni: f64) -> CheckpointResult {
    let mut r = evaluate_flow(c, bonferroni);
    r.outside_range = c
        .replicas
        .iter()
        .copied()
        .enumerate()
        .find(|&(_, v)| c.outside(v))
        .map(|(replica, flow)| OutsideRange { replica, flow });
    if r.outside_range.is_some() {
        r.p_value = 0.0;
        r.verdict = Verdict::Rejected;
    }
    match planned_variance_test(c) {
        Ok(PlannedVariance::Exact(sigma2, kappa, source)) => {
            let n = c.replicas.len();
            let s2 = sample_variance(&c.replicas);
            let (d, p, detect) = variance_test(n, s2, sigma2, kappa, bonferroni);
            r.variance_test = Some(VarianceTest {
                reference: sigma2,
                ratio: s2 / sigma2,
                excess_kurtosis: kappa,
                degrees_of_freedom: d,
                p_value: p,
                threshold: bonferroni,
                rejected: false,
                detectable_ratio: detect,
                source,
                method: VarianceMethod::ChiSquare,
            });
        }
        Ok(PlannedVariance::Sample(reference, source)) => {
            let s2 = sample_variance(&c.replicas);
            let s2_ref = sample_variance(reference);
            r.variance_test = Some(VarianceTest {
                reference: s2_ref,
                ratio: if s2_ref > 0.0 {
                    s2 / s2_ref
                } else if s2 > 0.0 {
                    f64::INFINITY
                } else {
                    1.0
                },
                excess_kurtosis: f64::NAN,
                degrees_of_freedom: (c.replicas.len() + reference.len()) as f64 - 2.0,
                p_value: brown_forsythe(&c.replicas, reference),
                threshold: bonferroni,
                rejected: false,
                detectable_ratio: (f64::NAN, f64::NAN),
                source,
                method: VarianceMethod::BrownForsythe,
            });
        }
        Err(note) => r.notes.push(note),
    }
    let k = c.velocity_scale;
    r.velocity = Velocity {
        exact: r.target * k,
        estimate: r.estimate * k,
        ci: (r.ci.0 * k, r.ci.1 * k),
    };
    r.velocity_real_world = c.real_world.map(|(ratio, units)| {
        let (ve, vm) = (r.velocity.exact * ratio, r.velocity.estimate * ratio);
        RealWorldVelocity {
            exact_vehicle_lengths_per_step: ve,
            estimate_vehicle_lengths_per_step: vm,
            exact_km_per_h: units.speed_km_per_h(ve),
            estimate_km_per_h: units.speed_km_per_h(vm),
        }
    });
    r
}

fn evaluate_flow(c: &Checkpoint, bonferroni: f64) -> CheckpointResult {
    let n = c.replicas.len();
    let (mean, se) = if n >= 2 {
        mean_and_se(&c.replicas)
    } else {
        (c.replicas[0], 0.0)
    };
    // Relative to the exact flow (absolute when the exact flow is 0).
    let relative = |x: f64| {
        if c.target != 0.0 {
            x / c.target.abs()
        } else {
            x
        }
    };
    let mut notes = Vec::new();
    // The point of [target - bound, target + bound] nearest to x (the exact flow is
    // somewhere in that interval: testing against its nearest point is conservative).
    let bound = c.target_bound.max(0.0);
    let nearest = |x: f64| x.clamp(c.target - bound, c.target + bound);
    if bound > 0.0 {
        notes.push(format!(
            "target: the exact flow lies within {bound:e} of {:e} (a proved enclosure, relative half-width {:e}); the mean is tested against the nearest point of that interval",
            c.target,
            if c.target != 0.0 { bound / c.target.abs() } else { bound }
        ));
    }
    let (t, p_value, threshold, ci, detectable_relative_bias) = match c.method {
        Method::ExactEquality => {
            // Within half a hop when T is known, else within the stated float tolerance.
            let (tol, how) = match c.resolution {
                Some(one_hop) => (0.5 * one_hop, "half a hop, 1/(2 L T)".to_string()),
                None => (
                    EXACT_EQUALITY_TOLERANCE * c.target.abs(),
                    format!("a relative {EXACT_EQUALITY_TOLERANCE:e}"),
                ),
            };
            let worst = c
                .replicas
                .iter()
                .map(|v| (v - nearest(*v)).abs())
                .fold(0.0, f64::max);
            let equal = worst <= tol;
            notes.push(format!(
                "exact equality: every one of the {n} replicas must equal the exact flow {:e} within {how} = {tol:e}; the largest deviation is {worst:e}",
                c.target
            ));
            (
                f64::NAN,
                if equal { 1.0 } else { 0.0 },
                0.0,
                (mean, mean),
                relative(tol),
            )
        }
        Method::StudentT => {
            let df = (n - 1) as f64;
            let dist = StudentsT::new(0.0, 1.0, df).expect("df >= 9");
            let goal = nearest(mean);
            let (t, p_value) = if se > 0.0 {
                let t = (mean - goal) / se;
                (t, (2.0 * dist.sf(t.abs())).min(1.0))
            } else if mean == goal
                || c.resolution
                    .is_some_and(|one_hop| (mean - goal).abs() < one_hop)
            {
                // Equal replicas on the exact flow, or within the one hop the sample
                // cannot resolve (see `Checkpoint::resolution`).
                (0.0, 1.0)
            } else {
                // All replicas equal and off target by a hop or more: wrong.
                (f64::INFINITY.copysign(mean - goal), 0.0)
            };
            let t_crit = dist.inverse_cdf(1.0 - bonferroni / 2.0);
            // Noncentral t (not t_crit + t_power, which overstates the power when the
            // standard error is itself estimated). With zero sample variance the run
            // resolves the flow to one hop at best.
            let smallest = if se > 0.0 {
                noncentrality_for_power(df, t_crit, POWER) * se
            } else {
                c.resolution.unwrap_or(f64::INFINITY)
            };
            let ci = (mean - t_crit * se, mean + t_crit * se);
            (t, p_value, bonferroni, ci, relative(smallest))
        }
    };
    CheckpointResult {
        label: c.label.clone(),
        method: c.method,
        replicas: n,
        target: c.target,
        estimate: mean,
        std_error: se,
        relative_error: relative(mean - c.target),
        t,
        p_value,
        threshold,
        ci,
        detectable_relative_bias,
        max_bias: c.max_bias,
        variance_test: None,
        notes,
        replicas_needed: None,
        steps_needed: None,
        // Holm's step-down over all tests decides the t tests' verdicts.
        verdict: if c.method == Method::ExactEquality && p_value == 0.0 {
            Verdict::Rejected
        } else {
            Verdict::Certified
        },
        outside_range: None,
        velocity: Velocity::default(),
        velocity_real_world: None,
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::cp;
    use super::*;

    #[test]
    fn noncentral_t_power_matches_mpmath() {
        // References: mpmath 1.3 (dps 30), quad of the same integral over [0, inf)
        // (/tmp/nct.py in the session that wrote this: t quantiles by findroot on
        // betainc). (nu, delta, c) = (19, 7, 5): 0.944933431295652750.
        assert!((noncentral_t_power(19.0, 7.0, 5.0) - 0.944_933_431_295_652_7).abs() < 1e-9);
        // The old power figure delta = t_{1-a/2} + t_{0.9} at a = 1e-6 has power 0.72896
        // at n = 10 and 0.85912 at n = 32, not 0.9 (issue 11's audit measured 70% and
        // 77-83% by simulation).
        for (nu, c, t9, power) in [
            (
                9.0,
                11.636_782_027_328_89,
                1.383_028_738_396_632,
                0.728_962_818_839_695,
            ),
            (
                31.0,
                6.071_975_924_718_399,
                1.309_463_549_494_645_5,
                0.859_119_412_618_345,
            ),
        ] {
            assert!((t_critical(nu, 1e-6) - c).abs() < 1e-6 * c, "{nu}");
            // The expansion beyond nu = 1e4 joins statrs's inverse.
            let exact = StudentsT::new(0.0, 1.0, 2e4)
                .unwrap()
                .inverse_cdf(1.0 - 5e-7);
            assert!((t_critical(2e4, 1e-6) / exact - 1.0).abs() < 1e-9);
            let got = noncentral_t_power(nu, c + t9, c);
            assert!((got - power).abs() < 1e-8, "{nu}: {got}");
            let delta = noncentrality_for_power(nu, c, POWER);
            assert!(delta > c + t9);
            assert!((noncentral_t_power(nu, delta, c) - POWER).abs() < 1e-9);
        }
    }

    #[test]
    fn noncentral_t_power_is_accurate_for_two_and_for_many_replicas() {
        // User-visible: the power figure (and from it the smallest detectable bias and
        // the replicas needed) for the smallest run, 2 replicas (nu = 1, where
        // `replicas_for_bias` starts), and for large runs, 1000 and 100001 replicas
        // (nu = 999, 1e5: the Simpson range is then narrow, [1 - 14 w, 1 + 14 w]).
        // References: docs/references/noncentral_t_power.py (mpmath 1.3, dps 40, two
        // independent integrals agreeing to 1e-35).
        for (nu, delta, c, reference) in [
            (1.0, 3.0, 2.0, 0.820_587_501_774_516_7),
            (999.0, 6.0, 5.0, 0.840_143_243_368_027),
            (1e5, 6.0, 5.0, 0.841_332_648_492_577_8),
        ] {
            let got = noncentral_t_power(nu, delta, c);
            assert!((got - reference).abs() < 1e-9, "nu = {nu}: {got}");
        }
    }

    #[test]
    fn replicas_for_bias_is_the_smallest_sufficient_count() {
        let (sd, a, bias) = (1.0, 1e-6, 0.5);
        let n = replicas_for_bias(10, sd, a, bias).unwrap();
        assert!(detectable_bias(n, sd, a) <= bias);
        assert!(detectable_bias(n - 1, sd, a) > bias);
    }

    #[test]
    fn variance_test_is_the_chi_square_test_for_normal_replicas() {
        // kappa = 0: d = n - 1 and the statistic (n-1) s^2 / sigma^2 ~ chi2_{n-1}.
        // At s^2 / sigma^2 = 2 with n = 21: P(chi2_20 >= 40) = 0.004995412,
        // from mpmath: gammainc(10, 20, inf, regularized=True) = 0.004995412308307587
        let (d, p, (lo, hi)) = variance_test(21, 2.0, 1.0, 0.0, 1e-6);
        assert_eq!(d, 20.0);
        assert!((p - 2.0 * 0.004_995_412_308_307_587).abs() < 1e-12, "{p}");
        assert!(lo < 1.0 && hi > 1.0);
        // Positive kurtosis widens the law of s^2: fewer degrees of freedom, larger p.
        let (d2, p2, _) = variance_test(21, 2.0, 1.0, 0.5, 1e-6);
        assert!(d2 < 20.0 && p2 > p);
    }

    #[test]
    fn p_value_matches_a_hand_computed_t_test() {
        // Replicas 0.1 + 0.01 * (i - 4.5), i = 0..10: mean 0.1, s = 0.0302765,
        // SE = 0.00957427; against 0.09, t = 1.0444659. Two-sided p with 9 df, from
        // mpmath (dps 30): betainc(9/2, 1/2, 0, 9/(9 + t^2), regularized=True)
        // = 0.3235109291662945.
        let reps: Vec<f64> = (0..10).map(|i| 0.1 + 0.01 * (i as f64 - 4.5)).collect();
        let c = certify_checkpoints(&[cp("a", 0.09, reps)], 0.05).unwrap();
        let r = &c.results[0];
        assert!((r.t - 1.044_465_9).abs() < 1e-6, "{}", r.t);
        assert!(
            (r.p_value - 0.323_510_929_166_294_5).abs() < 1e-12,
            "{}",
            r.p_value
        );
        assert_eq!(r.verdict, Verdict::Certified);
    }

    #[test]
    fn survival_function_keeps_tiny_p_values() {
        // t = 40 with 19 df: p ~ 1e-20, which 1 - cdf would report as 0.
        let reps: Vec<f64> = (0..20)
            .map(|i| 0.5 + 1e-4 * ((i % 2) as f64 - 0.5))
            .collect();
        let (mean, se) = mean_and_se(&reps);
        let target = mean - 40.0 * se;
        let c = certify_checkpoints(&[cp("tiny", target, reps)], 1e-6).unwrap();
        let p = c.results[0].p_value;
        assert!(p > 0.0 && p < 1e-15, "{p}");
        assert_eq!(c.results[0].verdict, Verdict::Rejected);
    }

    #[test]
    fn holm_steps_down() {
        // p-values 1e-9, 0.02, 0.9 at alpha = 0.05: Holm rejects the first
        // (1e-9 <= 0.05/3), then the second (0.02 <= 0.05/2), and stops at the third
        // (0.9 > 0.05). The targets are placed to give exactly those p-values.
        let base: Vec<f64> = (0..30)
            .map(|i| 0.3 + 1e-3 * ((i % 3) as f64 - 1.0))
            .collect();
        let (mean, se) = mean_and_se(&base);
        let df = StudentsT::new(0.0, 1.0, 29.0).unwrap();
        let t_for = |p: f64| df.inverse_cdf(1.0 - p / 2.0);
        let cps = [
            cp("a", mean - t_for(1e-9) * se, base.clone()),
            cp("b", mean - t_for(0.02) * se, base.clone()),
            cp("c", mean - t_for(0.9) * se, base.clone()),
        ];
        let c = certify_checkpoints(&cps, 0.05).unwrap();
        let v: Vec<Verdict> = c.results.iter().map(|r| r.verdict).collect();
        assert_eq!(
            v,
            [Verdict::Rejected, Verdict::Rejected, Verdict::Certified]
        );
        assert!((c.results[1].threshold - 0.025).abs() < 1e-15);
    }

    #[test]
    fn bad_input_is_named() {
        let err = certify_checkpoints(&[cp("few", 0.1, vec![0.1; 5])], 1e-6).unwrap_err();
        assert!(
            err.to_string().contains("5 replicas given, at least 10"),
            "{err}"
        );
        let mut reps = vec![0.1; 12];
        reps[3] = 1.5;
        let err = certify_checkpoints(&[cp("range", 0.1, reps)], 1e-6).unwrap_err();
        assert!(err.to_string().contains("replica 3 has flow 1.5"), "{err}");
        let err = certify_checkpoints(&[cp("alpha", 0.1, vec![0.1; 12])], 0.0).unwrap_err();
        assert!(err.to_string().contains("alpha = 0"), "{err}");
    }

    #[test]
    fn identical_replicas_are_judged_at_the_one_hop_resolution() {
        // 16 replicas of T = 4000 steps on L = 32 all made 12387 hops, while the exact
        // mean is 12387.1 hops (the case tests/certify.rs met for a site sweep at p = 1):
        // within one hop, so certified when the resolution is known.
        let (l, t) = (32.0, 4000.0);
        let flow = 12387.0 / (l * t);
        let mut c = cp("sweep", 12387.1 / (l * t), vec![flow; 16]);
        assert!(!certify_checkpoints(&[c.clone()], 1e-6).unwrap().certified());
        c.resolution = Some(1.0 / (l * t));
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        assert!(cert.certified());
        assert_eq!(cert.results[0].std_error, 0.0);
        // Two hops off is a rejection.
        c.target = 12389.0 / (l * t);
        assert!(!certify_checkpoints(&[c], 1e-6).unwrap().certified());
    }

    #[test]
    fn exact_equality_for_deterministic_rules() {
        let mut c = cp("rule-184", 0.3, vec![0.3; 3]);
        c.method = Method::ExactEquality;
        assert!(certify_checkpoints(&[c.clone()], 1e-6).unwrap().certified());
        // Float accumulation (np.mean of per-step flows gives 0.2999999999999999 for an
        // exact 0.3; a running sum 0.30000000000000004): within the tolerance.
        c.replicas[1] = 0.299_999_999_999_999_9;
        c.replicas[2] = 0.300_000_000_000_000_04;
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        assert!(cert.certified(), "{}", cert.summary());
        assert!(cert.summary().contains("exact equality within"));
        // Off by a relative 1e-9 (beyond EXACT_EQUALITY_TOLERANCE): rejected.
        c.replicas[1] = 0.3 * (1.0 + 1e-9);
        assert!(!certify_checkpoints(&[c.clone()], 1e-6).unwrap().certified());
        // With T known: half a hop. L = 10, T = 1000: one hop is 1e-4 of flow.
        c.resolution = Some(1e-4);
        assert!(certify_checkpoints(&[c.clone()], 1e-6).unwrap().certified());
        c.replicas[1] = 0.3 + 1e-4;
        assert!(!certify_checkpoints(&[c], 1e-6).unwrap().certified());
    }

    #[test]
    fn the_power_gate_makes_a_weak_run_inconclusive() {
        // 20 replicas with 10% relative spread around the exact 0.1: the t test does not
        // reject, but it could not see a 1% bias: inconclusive, with the replicas needed.
        let reps: Vec<f64> = (0..20)
            .map(|i| 0.1 * (1.0 + 0.1 * ((i % 5) as f64 - 2.0) / 1.414))
            .collect();
        let mut c = cp("weak", 0.1, reps);
        c.max_bias = 1e-2;
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.verdict, Verdict::Inconclusive, "{}", cert.summary());
        assert_eq!(cert.verdict(), Verdict::Inconclusive);
        let k = r.replicas_needed.unwrap();
        assert!(k > 20, "{k}");
        assert!(cert.summary().contains(&format!("about {k} replicas")));
        assert_eq!(cert.check().unwrap_err().verdict, Verdict::Inconclusive);
        // At that many replicas the same spread passes the gate (cycled replicas).
        let more: Vec<f64> = (0..k).map(|i| c.replicas[i as usize % 20]).collect();
        let mut big = c.clone();
        big.replicas = more;
        assert_eq!(
            certify_checkpoints(&[big], 1e-6).unwrap().verdict(),
            Verdict::Certified
        );
        // A loose gate certifies the original run.
        c.max_bias = 0.5;
        assert!(certify_checkpoints(&[c], 1e-6).unwrap().certified());
    }

    #[test]
    fn an_empty_list_is_an_error_not_a_certificate() {
        let err = certify_checkpoints(&[], 1e-6).unwrap_err();
        assert!(err.to_string().contains("no checkpoints"), "{err}");
    }

    #[test]
    fn a_flow_a_few_ulps_beyond_the_range_is_its_end() {
        let mut c = cp("edge", 0.3, vec![0.3; 3]);
        c.method = Method::ExactEquality;
        c.range = (0.0, 0.3);
        c.replicas[0] = 0.300_000_000_000_000_16;
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        assert!(cert.certified());
        assert!(
            cert.summary().contains("taken as its end"),
            "{}",
            cert.summary()
        );
        c.replicas[0] = 0.3 * (1.0 + 1e-11);
        let err = certify_checkpoints(&[c], 1e-6).unwrap_err();
        assert!(err.to_string().contains("replica 0"), "{err}");
    }

    #[test]
    fn the_variance_test_rejects_too_much_and_too_little_spread() {
        // Replicas 0.1 +- 0.001 (s^2 = 1.05e-6 for this pattern) against a reference
        // variance 1e-6: fine; against 1e-8 (too much spread) and 1e-4 (too little):
        // rejected, with the mean test not rejecting.
        let reps: Vec<f64> = (0..40)
            .map(|i| 0.1 + 1e-3 * ((i % 2) as f64 * 2.0 - 1.0))
            .collect();
        let mut c = cp("spread", 0.1, reps);
        for (sigma2, verdict) in [
            (1e-6, Verdict::Certified),
            (1e-8, Verdict::Rejected),
            (1e-4, Verdict::Rejected),
        ] {
            c.variance = VarianceReference::Exact {
                variance: sigma2,
                excess_kurtosis: 0.0,
                source: "unit test".into(),
            };
            let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
            assert_eq!(
                cert.results[0].verdict,
                verdict,
                "{sigma2}: {}",
                cert.summary()
            );
            assert!(cert.results[0].p_value > 0.5);
        }
    }

    #[test]
    fn t_critical_is_accurate_beyond_the_switch_to_the_expansion() {
        // User-visible: the critical value sets the confidence interval and the power
        // gate of every checkpoint with more than 10001 replicas. References: t_{nu, 1-a/2}
        // from mpmath (docs/references/stats_references.py, 40 digits). Each tolerance is
        // the expansion's truncation error there (printed by that script: the next term
        // of A&S 26.7.5, (3 z^7 + 19 z^5 + 17 z^3 - 15 z) / (384 nu^3)) with a margin of
        // about 1.5 to 4, far above f64 rounding (1e-15).
        for (nu, a, reference, tolerance) in [
            (10_001.0, 0.05, 1.960_201_216_164_641_1, 1e-11), // truncation 2.6e-12
            (10_001.0, 1e-6, 4.894_688_311_166_41, 1e-9),     // 6.7e-10
            (20_000.0, 1e-6, 4.893_163_131_925_962, 1.5e-10), // 8.3e-11
            (100_000.0, 1e-8, 5.731_213_741_203_782, 1e-11),  // 1.9e-12
        ] {
            let got = t_critical(nu, a);
            assert!(
                (got - reference).abs() < tolerance,
                "nu = {nu}, a = {a}: {got} against {reference}"
            );
        }
    }

    #[test]
    fn the_detectable_bias_is_the_noncentrality_of_the_power_in_units_of_the_mean() {
        // User-visible: the power gate's figure. 10 replicas (nu = 9) at a = 1e-6: the
        // noncentrality with power 0.9 is delta = 15.0825202146621988 (mpmath findroot
        // of the power integral, docs/references/stats_references.py), so a bias of
        // delta sd / sqrt(10) is detected with 90% power. 20 replicas at a = 1e-3:
        // delta = 5.3476235438733008. The noncentrality is solved to a relative 1e-9 and
        // the power integral is accurate to 1e-9 (slope d power / d delta about 0.2 to 0.3
        // here), so 1e-8 relative covers both.
        for (n, sd, a, delta) in [
            (10u64, 2.0, 1e-6, 15.082_520_214_662_2),
            (20, 0.25, 1e-3, 5.347_623_543_873_301),
        ] {
            let expected = delta * sd / (n as f64).sqrt();
            let got = detectable_bias(n, sd, a);
            assert!(
                (got / expected - 1.0).abs() < 1e-8,
                "n = {n}: {got} against {expected}"
            );
        }
    }

    #[test]
    fn beyond_a_million_degrees_of_freedom_the_noncentrality_is_the_normal_limit() {
        // The documented normal limit c + z_0.9 for nu > 1e6 (z_0.9 = 1.281551565544600467,
        // mpmath sqrt(2) erfinv(0.8)), used by replicas_for_bias up to 1e9 replicas: it
        // must join the noncentral-t iteration at nu = 1e6 to within its O(1/nu) (the
        // first-order effect of the estimated sd, about c^2 / (4 nu) relative; bound here
        // c^2 / nu, with the critical value of 1e6 + 2 replicas at a = 1e-6).
        let z9 = 1.281_551_565_544_600_5;
        let c = t_critical(1e6, 1e-6);
        let limit = noncentrality_for_power(1e6 + 1.0, c, POWER);
        assert!((limit - (c + z9)).abs() < 1e-12, "{limit}");
        let iterated = noncentrality_for_power(1e6, c, POWER);
        assert!(
            (limit / iterated - 1.0).abs() < c * c / 1e6,
            "{limit} against {iterated}"
        );
        // The iteration at nu = 1e6 is itself the noncentral-t root (power 0.9 within the
        // integral's 1e-9), not the limit.
        assert!((noncentral_t_power(1e6, iterated, c) - POWER).abs() < 1e-9);
    }

    #[test]
    fn variance_test_matches_the_scaled_chi_square_on_both_sides() {
        // References: docs/references/stats_references.py (mpmath, 40 digits: d from the
        // formula, p = 2 min(P(chi2_d <= x), P(chi2_d >= x)) by the regularized incomplete
        // gamma, the detectable ratios q_{a/2} / q_{0.9} and q_{1-a/2} / q_{0.1} by 300
        // bisections). Too much spread (upper tail), too little with positive kurtosis
        // (lower tail, non-integer d), and negative kurtosis (d above n - 1).
        for (n, s2, kappa, a, d_ref, p_ref, lo_ref, hi_ref) in [
            (
                21,
                2.0,
                0.0,
                1e-6,
                20.0,
                0.009_990_824_616_615_174,
                0.083_140_678_210_442_62,
                5.408_583_925_702_416,
            ),
            (
                21,
                0.5,
                0.5,
                1e-6,
                16.153_846_153_846_153,
                0.100_386_014_630_281_17,
                0.057_145_630_085_241_79,
                6.404_680_340_116_112,
            ),
            (
                40,
                1.3,
                -0.4,
                1e-3,
                48.447_204_968_944_1,
                0.156_612_017_329_056_3,
                0.365_062_107_622_941_5,
                2.407_803_820_741_507,
            ),
        ] {
            let (d, p, (lo, hi)) = variance_test(n, s2, 1.0, kappa, a);
            assert!((d / d_ref - 1.0).abs() < 1e-14, "n = {n}: d = {d}");
            assert!((p - p_ref).abs() < 1e-12, "n = {n}: p = {p}");
            assert!((lo / lo_ref - 1.0).abs() < 1e-9, "n = {n}: lo = {lo}");
            assert!((hi / hi_ref - 1.0).abs() < 1e-9, "n = {n}: hi = {hi}");
            // The statistic is d s^2 / sigma^2: the same ratio in other units (flows of
            // order 1e-4, variances 1e-8) is the same test.
            let (_, p_scaled, _) = variance_test(n, s2 * 1e-8, 1e-8, kappa, a);
            assert!((p_scaled / p - 1.0).abs() < 1e-10, "n = {n}: {p_scaled}");
        }
    }

    #[test]
    fn brown_forsythe_matches_a_hand_computation() {
        // References: docs/references/stats_references.py (mpmath, 40 digits, the test by
        // hand: median, absolute deviations, pooled two-sample t with n_a + n_b - 2 df).
        // a: 11 values (odd count, the median is the middle value), b: 14 and c: 12 (even
        // counts, the mean of the two middle values); b spreads twice as wide as a.
        let a: Vec<f64> = (0..11)
            .map(|i| 0.5 + (((7 * i) % 11) as f64 - 5.0) / 128.0)
            .collect();
        let b: Vec<f64> = (0..14)
            .map(|i| 0.5 + (((5 * i) % 14) as f64 - 6.5) / 64.0)
            .collect();
        let c: Vec<f64> = (0..12)
            .map(|i| 0.5 + (((3 * i) % 12) as f64 - 5.5) / 100.0)
            .collect();
        for (x, y, reference) in [
            (&a, &b, 0.003_954_041_186_735_669),
            (&b, &a, 0.003_954_041_186_735_669),
            (&a, &c, 0.165_879_428_162_475_65),
        ] {
            let p = brown_forsythe(x, y);
            assert!(
                (p / reference - 1.0).abs() < 1e-9,
                "{p} against {reference}"
            );
        }
        // Zero spread in both samples: nothing to tell apart (p = 1); constant deviations
        // within each sample that differ between them: a certain difference (p = 0).
        assert_eq!(brown_forsythe(&[0.3; 5], &[0.7; 6]), 1.0);
        assert_eq!(brown_forsythe(&[0.25, 0.75], &[0.5; 3]), 0.0);
    }

    #[test]
    fn the_interval_and_the_velocities_are_the_flows_in_every_unit() {
        // 20 replicas 0.25 + 1e-3 (i mod 5 - 2) (by hand: mean 0.25, sum of squared
        // deviations 40e-6, so SE = sqrt(40e-6 / 19 / 20)) against the exact 0.25, with
        // L / N = 2 (cp's velocity scale) and a calibrated road: d' / c = 0.8, vehicles
        // 7.5 m long, 1 s steps. One test in the family (no variance test), so the
        // interval is mean -+ t_{19, 1 - 5e-7} SE, t = 7.0691181870588322231 (mpmath,
        // findroot on the regularized incomplete beta: docs/references/stats_references.py's
        // t_quantile). Velocity 0.25 * 2 = 0.5 hops per particle per step, 0.4 vehicle
        // lengths per step, 3.6 * 0.4 * 7.5 = 10.8 km/h.
        let reps: Vec<f64> = (0..20)
            .map(|i| 0.25 + 1e-3 * ((i % 5) as f64 - 2.0))
            .collect();
        let mut c = cp("road", 0.25, reps);
        let units = crate::units::RealWorldUnits::new(7.5, 1.0).unwrap();
        c.real_world = Some((0.8, units));
        let cert = certify_checkpoints(&[c], 1e-6).unwrap();
        let r = &cert.results[0];
        let se = (40e-6_f64 / 19.0 / 20.0).sqrt();
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
        assert!(close(r.estimate, 0.25) && close(r.std_error, se), "{r:?}");
        let half = 7.069_118_187_058_832 * se;
        assert!(
            close(r.ci.0, 0.25 - half) && close(r.ci.1, 0.25 + half),
            "{:?}",
            r.ci
        );
        assert_eq!(r.velocity.exact, 0.5);
        assert!(close(r.velocity.estimate, 0.5));
        assert!(
            close(r.velocity.ci.0, 0.5 - 2.0 * half) && close(r.velocity.ci.1, 0.5 + 2.0 * half)
        );
        let rw = r.velocity_real_world.expect("a calibrated road");
        assert!(close(rw.exact_vehicle_lengths_per_step, 0.4));
        assert!(close(rw.estimate_vehicle_lengths_per_step, 0.4));
        assert!(
            close(rw.exact_km_per_h, 10.8) && close(rw.estimate_km_per_h, 10.8),
            "{rw:?}"
        );
    }

    #[test]
    fn the_variance_tests_report_the_ratio_and_degrees_of_freedom_they_tested() {
        // Replicas 0.1 -+ 1e-3 alternating, 40 of them (by hand: mean 0.1, every squared
        // deviation 1e-6, s^2 = 40e-6 / 39) against an exact variance 1e-6 with excess
        // kurtosis 0: ratio 40 / 39, d = n - 1 = 39, the p-value of variance_test.
        let reps: Vec<f64> = (0..40)
            .map(|i| 0.1 + 1e-3 * ((i % 2) as f64 * 2.0 - 1.0))
            .collect();
        let mut c = cp("spread", 0.1, reps.clone());
        c.variance = VarianceReference::Exact {
            variance: 1e-6,
            excess_kurtosis: 0.0,
            source: "unit test".into(),
        };
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        let v = cert.results[0].variance_test.as_ref().expect("planned");
        assert_eq!(v.method, VarianceMethod::ChiSquare);
        assert!((v.ratio - 40.0 / 39.0).abs() < 1e-12, "{}", v.ratio);
        assert_eq!(v.degrees_of_freedom, 39.0);
        let (_, p, detect) = variance_test(40, 40e-6 / 39.0, 1e-6, 0.0, 1e-6 / 2.0);
        assert!((v.p_value / p - 1.0).abs() < 1e-9 && v.detectable_ratio == detect);
        // Against reference-lattice replicas (Brown-Forsythe): 24 replicas 0.1 -+ 2e-3
        // (s_ref^2 = 96e-6 / 23 by hand): ratio (40 / 39) / (96 / 23), df 40 + 24 - 2.
        let reference: Vec<f64> = (0..24)
            .map(|i| 0.1 + 2e-3 * ((i % 2) as f64 * 2.0 - 1.0))
            .collect();
        c.variance = VarianceReference::ReferenceSample {
            replicas: reference.clone(),
            source: "unit test".into(),
        };
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        let v = cert.results[0].variance_test.as_ref().expect("planned");
        assert_eq!(v.method, VarianceMethod::BrownForsythe);
        assert!(
            (v.ratio / ((40.0 / 39.0) / (96.0 / 23.0)) - 1.0).abs() < 1e-9,
            "{}",
            v.ratio
        );
        assert_eq!(v.degrees_of_freedom, 62.0);
        assert_eq!(v.p_value, brown_forsythe(&reps, &reference));
        // A constant reference (0.125, so that its mean and deviations are exact):
        // infinitely more spread when the replicas vary, ratio 1 when they do not.
        c.variance = VarianceReference::ReferenceSample {
            replicas: vec![0.125; 24],
            source: "unit test".into(),
        };
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        assert_eq!(
            cert.results[0].variance_test.as_ref().unwrap().ratio,
            f64::INFINITY
        );
        c.replicas = vec![0.125; 40];
        let cert = certify_checkpoints(&[c], 1e-6).unwrap();
        assert_eq!(cert.results[0].variance_test.as_ref().unwrap().ratio, 1.0);
    }

    #[test]
    fn the_noncentrality_takes_at_most_its_documented_number_of_power_integrals() {
        // Each evaluation is a 600-panel Simpson integral: the cost of the power gate and
        // of the "replicas needed" advice. The doc's measured counts (11 or 12 from 100
        // replicas up, at most 33 below), with a margin of 2 and 7 for another platform's
        // libm: a bisection of the same bracket to 1e-9 takes about 34, the former plain
        // regula falsi 28 to 47 on this grid. The root meets the contract of the test
        // below at each point.
        const MOST_FROM_100_REPLICAS: u32 = 14;
        const MOST_BELOW: u32 = 40;
        for nu in [1.0, 2.0, 3.0, 9.0, 99.0, 999.0, 1e4, 1e5, 1e6] {
            for a in [1e-12, 1e-6, 1e-3, 0.05, 0.5] {
                let c = t_critical(nu, a);
                let (delta, evaluations) = noncentrality_and_evaluations(nu, c, POWER);
                let most = if nu >= 99.0 {
                    MOST_FROM_100_REPLICAS
                } else {
                    MOST_BELOW
                };
                // At least the bracket's two ends and one step (the first bracket is
                // wider than 1e-9 of its end).
                assert!(
                    (3..=most).contains(&evaluations),
                    "nu = {nu}, a = {a}: {evaluations} power integrals"
                );
                assert!(
                    noncentral_t_power(nu, delta, c) >= POWER
                        && noncentral_t_power(nu, delta * (1.0 - 1e-9), c) < POWER,
                    "nu = {nu}, a = {a}: {delta}"
                );
            }
        }
        // Beyond 10^6 the normal limit, without an integral.
        assert_eq!(noncentrality_and_evaluations(1e6 + 1.0, 3.0, POWER).1, 0);
    }

    #[test]
    fn the_noncentrality_is_the_root_of_the_power_to_a_relative_1e_9() {
        // The contract of noncentrality_for_power: the delta at which the power is POWER,
        // to a relative 1e-9, from above (the iteration returns the upper end of its
        // bracket): the power at delta is at least POWER, at delta (1 - 1e-9) below it.
        // From the smallest runs, 2 and 3 replicas (nu = 1, 2: replicas_for_bias starts
        // there, and the root lies far above the starting bracket [c, c + 2 z_0.9], about
        // 1.6 c at nu = 1), to 1e5 + 1 replicas. The power integral itself is checked
        // against mpmath at nu = 1 and 1e5 above.
        for nu in [1.0, 2.0, 9.0, 99.0, 999.0, 1e5] {
            for a in [1e-6, 1e-3] {
                let c = t_critical(nu, a);
                let delta = noncentrality_for_power(nu, c, POWER);
                let (at, below) = (
                    noncentral_t_power(nu, delta, c),
                    noncentral_t_power(nu, delta * (1.0 - 1e-9), c),
                );
                assert!(
                    at >= POWER && below < POWER,
                    "nu = {nu}, a = {a}: delta = {delta}, power {at}, just below {below}"
                );
            }
        }
    }

    #[test]
    fn the_mean_is_tested_against_the_nearest_point_of_the_proved_enclosure() {
        // Checkpoint::target_bound (the pure-Rust path's enclosure of the exact flow):
        // the exact flow is somewhere in [0.25 - 2e-4, 0.25 + 2e-4]; 20 replicas
        // 0.2503 + 1e-3 (i mod 5 - 2) (SE = sqrt(40e-6 / 19 / 20) by hand) are tested
        // against its nearest point 0.2502: t = 1e-4 / SE. A mean inside the interval
        // (0.2501) is its own nearest point: t = 0, p = 1. The note states the interval
        // and its relative half-width 2e-4 / 0.25 = 8e-4.
        let se = (40e-6_f64 / 19.0 / 20.0).sqrt();
        for (centre, t) in [(0.2503, 1e-4 / se), (0.2501, 0.0), (0.2497, -1e-4 / se)] {
            let reps: Vec<f64> = (0..20)
                .map(|i| centre + 1e-3 * ((i % 5) as f64 - 2.0))
                .collect();
            let mut c = cp("enclosure", 0.25, reps);
            c.target_bound = 2e-4;
            let cert = certify_checkpoints(&[c], 1e-6).unwrap();
            let r = &cert.results[0];
            assert!((r.t - t).abs() < 1e-9, "{centre}: t = {}", r.t);
            if t == 0.0 {
                assert_eq!(r.p_value, 1.0);
            }
            assert!(
                r.notes.iter().any(|n| n.contains("within 2e-4 of 2.5e-1")
                    && n.contains("relative half-width 8e-4")),
                "{:?}",
                r.notes
            );
            // The relative error is the estimate's, against the midpoint.
            assert!((r.relative_error - (centre - 0.25) / 0.25).abs() < 1e-12);
        }
        // Exact equality allows the enclosure on top of its tolerance (1e-10 * 0.3 =
        // 3e-11): with the exact flow within 1e-10 of 0.3, a replica 0.3 + 1.2e-10 is
        // 2e-11 beyond the interval (certified), 0.3 + 1.5e-10 is 5e-11 beyond (rejected).
        let mut c = cp("exact", 0.3, vec![0.3; 3]);
        c.method = Method::ExactEquality;
        c.target_bound = 1e-10;
        c.replicas[1] = 0.3 + 1.2e-10;
        assert!(certify_checkpoints(&[c.clone()], 1e-6).unwrap().certified());
        c.replicas[1] = 0.3 + 1.5e-10;
        assert!(!certify_checkpoints(&[c], 1e-6).unwrap().certified());
    }

    #[test]
    fn a_zero_exact_flow_has_absolute_error_figures() {
        // A jammed or empty ring has exact flow 0: the relative figures would divide by
        // 0, so they are absolute there ("relative to the exact flow, absolute when the
        // exact flow is 0", evaluate_flow).
        // 12 replicas all 0 with a known one-hop resolution 1e-4: certified, the
        // detectable bias is the one hop (1e-4, absolute), the relative error 0. With
        // one replica one hop up (1e-4 / 12 mean, SE > 0) the relative error is the mean.
        let mut c = cp("jammed", 0.0, vec![0.0; 12]);
        c.resolution = Some(1e-4);
        let cert = certify_checkpoints(&[c.clone()], 1e-6).unwrap();
        let r = &cert.results[0];
        assert_eq!(r.verdict, Verdict::Certified, "{}", cert.summary());
        assert_eq!(r.detectable_relative_bias, 1e-4);
        assert_eq!(r.relative_error, 0.0);
        c.replicas[0] = 1e-4;
        let cert = certify_checkpoints(&[c], 1e-6).unwrap();
        let r = &cert.results[0];
        assert!(
            (r.relative_error - 1e-4 / 12.0).abs() < 1e-18,
            "{}",
            r.relative_error
        );
        assert!(r.detectable_relative_bias.is_finite() && r.detectable_relative_bias > 0.0);
    }

    #[test]
    fn a_variance_reference_that_cannot_be_used_is_a_note_not_a_test() {
        // planned_variance_test's contract: the spread is tested only against at least 2
        // finite reference replicas, a positive finite exact variance, and an excess
        // kurtosis within MAX_EXCESS_KURTOSIS; otherwise the certificate says why, runs
        // no variance test, and the family has one test fewer.
        let reps: Vec<f64> = (0..20)
            .map(|i| 0.25 + 1e-3 * ((i % 5) as f64 - 2.0))
            .collect();
        let sample = |replicas: Vec<f64>| VarianceReference::ReferenceSample {
            replicas,
            source: "unit test".into(),
        };
        let exact = |variance: f64, excess_kurtosis: f64| VarianceReference::Exact {
            variance,
            excess_kurtosis,
            source: "unit test".into(),
        };
        for (variance, why) in [
            (sample(vec![0.25]), "fewer than 2 finite reference replicas"),
            (
                sample(vec![0.25, f64::NAN, 0.26]),
                "fewer than 2 finite reference replicas",
            ),
            (
                sample(vec![f64::INFINITY, 0.25]),
                "fewer than 2 finite reference replicas",
            ),
            (exact(0.0, 0.0), "reference variance 0e0"),
            (exact(-1e-6, 0.0), "reference variance -1e-6"),
            (exact(f64::INFINITY, 0.0), "reference variance inf"),
            (exact(f64::NAN, 0.0), "reference variance NaN"),
            (exact(1e-6, 1.5), "excess kurtosis 1.500"),
            (exact(1e-6, -1.5), "excess kurtosis -1.500"),
            (exact(1e-6, f64::NAN), "excess kurtosis NaN"),
        ] {
            let mut c = cp("reference", 0.25, reps.clone());
            c.variance = variance;
            let cert = certify_checkpoints(&[c], 1e-6).unwrap();
            let r = &cert.results[0];
            assert!(r.variance_test.is_none(), "{why}");
            assert!(
                r.notes
                    .iter()
                    .any(|n| n.starts_with("no variance test") && n.contains(why)),
                "{why}: {:?}",
                r.notes
            );
            // One test in the family: the mean test's threshold is alpha itself.
            assert_eq!(r.threshold, 1e-6, "{why}");
        }
        // The limits themselves are usable: 2 reference replicas, kurtosis exactly 1.
        for variance in [
            sample(vec![0.25, 0.26]),
            exact(1e-6, 1.0),
            exact(1e-6, -1.0),
        ] {
            let mut c = cp("reference", 0.25, reps.clone());
            c.variance = variance;
            let cert = certify_checkpoints(&[c], 1e-6).unwrap();
            assert!(
                cert.results[0].variance_test.is_some(),
                "{:?}",
                cert.results[0].notes
            );
        }
    }

    #[test]
    fn least_from_guess_finds_the_least_count_from_any_guess_at_its_documented_cost() {
        // The contract of least_from_guess for a threshold predicate ok(n) = n >= t: the
        // answer t (None beyond the limit), at most 2 (floor(log2(d + 1)) + 1) evaluations
        // for an answer d from the (clamped) guess, no count evaluated twice and none
        // outside (lo, limit]. Every threshold and guess around a small range (above lower
        // ends 0, 2 and 30), then answers up to 1e9 away (where a gallop without doubling
        // steps would take 1e5 evaluations and more).
        fn check(lo: u64, limit: u64, t: u64, guess: u64) {
            let mut seen = Vec::new();
            let found = least_from_guess(lo, guess, limit, |n| {
                seen.push(n);
                n >= t
            });
            let at = format!("lo {lo}, limit {limit}, t {t}, guess {guess}: {seen:?}");
            assert_eq!(found, (t <= limit).then_some(t), "{at}");
            let start = guess.clamp(lo + 1, limit);
            let d = t.min(limit).abs_diff(start);
            let most = 2 * ((d + 1).ilog2() + 1);
            assert!(seen.len() as u32 <= most, "{} > {most}; {at}", seen.len());
            assert!(seen.iter().all(|&n| lo < n && n <= limit), "{at}");
            let mut distinct = seen.clone();
            distinct.sort_unstable();
            distinct.dedup();
            assert_eq!(distinct.len(), seen.len(), "a count evaluated twice; {at}");
        }
        for lo in [0, 2, 30] {
            for t in lo + 1..=70 {
                for guess in 0..=70 {
                    check(lo, 64, t, guess);
                }
            }
        }
        let far = [
            3,
            4,
            1000,
            123_457,
            5e8 as u64,
            1e9 as u64 - 1,
            1e9 as u64,
            1e9 as u64 + 1,
        ];
        for t in far {
            for guess in far {
                check(2, 1e9 as u64, t, guess);
            }
        }
        // An empty range: nothing is evaluated.
        assert_eq!(least_from_guess(5, 5, 5, |_| panic!("evaluated")), None);
    }

    #[test]
    fn the_replicas_guess_is_within_one_of_the_answer_from_100_replicas_up() {
        // The doc of replicas_for_bias: from 100 replicas up its fixed point lands within
        // one of the fewest sufficient count, so the search costs 3 evaluations of
        // detectable_bias (least_from_guess's bound for d <= 1 with the check of `from`:
        // at most 5). Requests from the doc's grid, answers 118 to 3.7e8 (the answers as
        // the search found them on that grid; each is checked here by its definition).
        for (sd, a, bias) in [
            (0.3, 1e-6, 0.18),
            (3.0, 1e-6, 0.6),
            (1.0, 1e-3, 0.02),
            (0.3, 1e-12, 0.0162),
            (0.3, 1e-12, 1.312e-4),
        ] {
            let n = replicas_for_bias(2, sd, a, bias).unwrap();
            assert!(n >= 100, "{sd}, {a}, {bias}: {n}");
            assert!(detectable_bias(n, sd, a) <= bias && detectable_bias(n - 1, sd, a) > bias);
            let guess = replicas_guess(2, sd, a, bias).unwrap();
            assert!(
                guess.abs_diff(n) <= 1,
                "{sd}, {a}, {bias}: guess {guess}, answer {n}"
            );
        }
    }

    #[test]
    fn replicas_for_bias_is_the_fewest_sufficient_count_over_its_whole_range() {
        // The doc: the fewest replicas, at least `from` (and at least 2), whose mean
        // detects `bias`; None beyond 1e9. The answer n is checked by its definition:
        // detectable_bias(n) <= bias < detectable_bias(n - 1) (or n = max(from, 2)).
        // From the smallest run (2 replicas) to near the limit (about 9e8 replicas,
        // where the noncentrality is the normal limit), from below and at `from`.
        for (from, sd, a, bias) in [
            (0, 1.0, 1e-3, 5.0),     // 2 replicas suffice: n = 2, not 0 or 1
            (10, 1.0, 1e-6, 0.5),    // about 170
            (10, 3.0, 1e-6, 0.5),    // 9 times as many
            (2, 1.0, 1e-3, 0.02),    // about 1e5, the search from the first guess
            (50, 1.0, 1e-6, 2.1e-4), // about 9e8, the normal limit
            (400, 1.0, 1e-6, 0.5),   // `from` already suffices
            (2, 0.3, 1e-12, 0.6),    // 39: the guess 22 short, a gallop up and bisection
            (10, 1.0, 1e-6, 2.0),    // 20: the guess 14, the same
        ] {
            let n = replicas_for_bias(from, sd, a, bias)
                .unwrap_or_else(|| panic!("{from}, {sd}, {a}, {bias}: None below the limit"));
            assert!(n >= from.max(2), "{from}: {n}");
            assert!(detectable_bias(n, sd, a) <= bias, "{from}, {bias}: {n}");
            if n > from.max(2) {
                assert!(
                    detectable_bias(n - 1, sd, a) > bias,
                    "{from}, {bias}: {n} is not the fewest"
                );
            }
        }
        // Beyond 1e9 replicas: None (about 4e11 needed here), also when the guess is
        // already beyond it from the start.
        assert_eq!(replicas_for_bias(10, 1.0, 1e-6, 1e-5), None);
        assert_eq!(replicas_for_bias(10, 1.0, 1e-6, 1.9e-4), None);
    }

    #[test]
    fn an_exact_target_has_no_enclosure_note() {
        // target_bound 0 (an exact target, the default of Checkpoint::student_t): the
        // certificate mentions no enclosure (the note is for the pure-Rust path's
        // proved interval only).
        let reps: Vec<f64> = (0..20)
            .map(|i| 0.25 + 1e-3 * ((i % 5) as f64 - 2.0))
            .collect();
        let cert = certify_checkpoints(&[cp("exact", 0.25, reps)], 1e-6).unwrap();
        let notes = &cert.results[0].notes;
        assert!(notes.iter().all(|n| !n.starts_with("target:")), "{notes:?}");
    }

    #[test]
    fn identical_replicas_one_hop_or_more_off_are_rejected_with_the_sign_of_the_error() {
        // Checkpoint::resolution: identical replicas are certified within one hop of
        // the exact flow and rejected a hop or more off ("off target by a hop or more:
        // wrong"), with t infinite of the sign of estimate - target. One hop 2^-10 and
        // flows 0.25 + k 2^-11, all exact in binary, so "one hop" is exactly one hop.
        let hop = 2f64.powi(-10);
        for (k, certified, t) in [
            (1.0, true, 0.0),
            (-1.0, true, 0.0),
            (2.0, false, f64::INFINITY),
            (-2.0, false, f64::NEG_INFINITY),
            (-4.0, false, f64::NEG_INFINITY),
        ] {
            let mut c = cp("identical", 0.25, vec![0.25 + k * hop / 2.0; 12]);
            c.resolution = Some(hop);
            let cert = certify_checkpoints(&[c], 1e-6).unwrap();
            let r = &cert.results[0];
            assert_eq!(r.std_error, 0.0);
            assert_eq!(
                cert.certified(),
                certified,
                "{k} half hops: {}",
                cert.summary()
            );
            assert_eq!(r.t, t, "{k} half hops");
        }
    }
}
