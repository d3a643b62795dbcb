//! Certification of single long runs: per-step hop counts (issue 11 section 3,
//! DESIGN.md section 4 "Series input").
//!
//! # Method
//! For each run (a [`HopSeries`]):
//! 1. **Transient cut, MSER-5** (White, Cobb and Spratt, "A comparison of five
//!    steady-state truncation heuristics for simulation", Proc. Winter Simulation
//!    Conference 2000, pp. 755-760; the MSER rule of White, Simulation 69 (1997) 323).
//!    The series is averaged over consecutive blocks of [`MSER_BLOCK`] = 5 steps,
//!    `z_1 .. z_k` (a last partial block is dropped). For each truncation `d` (in blocks)
//!    `MSER(d) = sum_{j > d} (z_j - mean_{j > d} z)^2 / (k - d)^2`; the cut is the `d*`
//!    minimising it over `0 <= d <= k - MIN_TAIL_BLOCKS`. As usual with MSER, a `d*` in the second half
//!    of the run means the run is too short for its transient (or drifts): such a run is
//!    left out, with a note, and the certificate cannot be certified.
//! 2. **Batch means.** The rest of the run is cut into batches of `b` steps,
//!    `b >= 10 L^{3/2}` (a multiple of 5; on a ring the integrated current stays
//!    correlated for about `L^{3/2}` steps, DESIGN.md 2.4 "Relaxation", so such batches
//!    are nearly independent), the steps that do not fill a batch dropped next to the cut.
//!    Each batch's flow `hops / (L b)` is one "replica" of a [`Checkpoint`] of `b` steps,
//!    and the checkpoint is certified as replicas are ([`certify_checkpoints`]): Student t
//!    on the batch means (the batch-means standard error), the power gate at
//!    `max_bias`, and the variance test of the batch means against the exact variance of
//!    a `b`-step hop count where the crate has it ([`RingPoint::hop_variance`]: the
//!    exact kernel for small rings, Derrida-Evans-Mukamel for random-sequential; otherwise
//!    skipped with a note). Fewer than [`MIN_REPLICAS`] = 10 batches in all is
//!    inconclusive, with the steps that would do.
//! 3. **Effective sample size** `n gamma_0 / (b s_b^2)`: the `n` counted steps times the
//!    per-step variance of the hop count `gamma_0` (pooled within the runs that have
//!    counted steps, each spending one degree of freedom on its own mean) over the
//!    batch-means estimate of its
//!    asymptotic variance rate (`b` times the sample variance of the batch means of hops
//!    per step): the number of independent steps the run is worth.
//!
//! The requirements are those of replicas: every run is of the right ring (a correct
//! simulator), and batches separated by no gap are treated as independent (their
//! correlation is of order `L^{3/2} / b <= 1/10`; a run that is not stationary after its
//! cut biases the mean and is rejected).

use super::*;

/// Steps per block of the MSER-5 truncation rule.
pub const MSER_BLOCK: u64 = 5;
/// The fewest blocks MSER keeps after a cut (the statistic of fewer is meaningless).
pub const MIN_TAIL_BLOCKS: usize = 10;
/// The batch length of the batch means is at least `BATCH_RELAXATION_FACTOR L^{3/2}`
/// steps (issue 11 section 3).
pub const BATCH_RELAXATION_FACTOR: f64 = 10.0;
/// The most steps [`read_hop_series`] reads (all runs together): 10^8 steps take about
/// 320 MB of memory as 5-step block sums and sums of squares (16 bytes per block).
pub const MAX_SERIES_STEPS: u64 = 100_000_000;

/// One run's per-step hop counts, kept as sums (and sums of squares) over blocks of
/// [`MSER_BLOCK`] steps: memory `3.2` bytes per step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HopSeries {
    /// The run's name in reports (a `replica` cell, or its index).
    pub label: String,
    blocks: Vec<[u64; 2]>,
    partial: [u64; 2],
    in_partial: u64,
    max_hops: u64,
}

impl HopSeries {
    /// An empty series named `label`.
    pub fn new(label: impl Into<String>) -> HopSeries {
        HopSeries {
            label: label.into(),
            ..HopSeries::default()
        }
    }

    /// A series of the given per-step hop counts.
    pub fn from_hops(label: impl Into<String>, hops: &[u64]) -> HopSeries {
        let mut s = HopSeries::new(label);
        for &h in hops {
            s.push(h);
        }
        s
    }

    /// Appends the hop count of the next step.
    pub fn push(&mut self, hops: u64) {
        // Saturating: a count beyond any ring's bound is refused by `certify_series`.
        self.partial[0] = self.partial[0].saturating_add(hops);
        self.partial[1] = self.partial[1].saturating_add(hops.saturating_mul(hops));
        self.in_partial += 1;
        self.max_hops = self.max_hops.max(hops);
        if self.in_partial == MSER_BLOCK {
            self.blocks.push(self.partial);
            self.partial = [0, 0];
            self.in_partial = 0;
        }
    }

    /// The steps pushed.
    pub fn steps(&self) -> u64 {
        self.blocks.len() as u64 * MSER_BLOCK + self.in_partial
    }
}

/// Options of [`certify_series`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeriesOptions {
    /// The power gate's relative bias ([`DEFAULT_MAX_BIAS`]).
    pub max_bias: f64,
    /// The batch length in steps; `None` for the smallest allowed, `10 L^{3/2}` rounded
    /// up to a multiple of 5 ([`min_batch_steps`]). A longer one is rounded up to a
    /// multiple of 5.
    pub batch_steps: Option<u64>,
}

impl Default for SeriesOptions {
    fn default() -> Self {
        SeriesOptions {
            max_bias: DEFAULT_MAX_BIAS,
            batch_steps: None,
        }
    }
}

/// The shortest batch of the batch means: `10 L^{3/2}` steps rounded up to a multiple of
/// [`MSER_BLOCK`].
pub fn min_batch_steps(l: u64) -> u64 {
    let b = (BATCH_RELAXATION_FACTOR * (l as f64).powf(1.5)).ceil() as u64;
    b.div_ceil(MSER_BLOCK) * MSER_BLOCK
}

/// The MSER-5 truncation of one run: the cut `d*` in blocks, or `None` when the
/// run has fewer than `MIN_TAIL_BLOCKS + 1` blocks. Formula in the module docs.
pub fn mser5_cut(series: &HopSeries) -> Option<usize> {
    let k = series.blocks.len();
    if k <= MIN_TAIL_BLOCKS {
        return None;
    }
    // With y_j the block sums (integers), sum_{j > d} (z_j - mean)^2 = (m S2 - S1^2) / (25 m)
    // for m = k - d, S1 = sum y, S2 = sum y^2: the numerator is computed exactly in
    // integers (so a constant tail has MSER exactly 0 and ties are exact), then divided.
    let (mut s1, mut s2) = (0u128, 0u128);
    let mut best = (f64::INFINITY, 0usize);
    for d in (0..k).rev() {
        let y = u128::from(series.blocks[d][0]);
        s1 += y;
        s2 += y * y;
        let m = (k - d) as u128;
        if k - d >= MIN_TAIL_BLOCKS {
            let num = m * s2 - s1 * s1;
            let mf = m as f64;
            let mser = num as f64 / (25.0 * mf * mf * mf);
            // `<=`: among ties the smallest cut.
            if mser <= best.0 {
                best = (mser, d);
            }
        }
    }
    Some(best.1)
}

/// What happened to one run in [`certify_series`].
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesRun {
    /// The run's label.
    pub label: String,
    /// Its steps.
    pub steps: u64,
    /// The steps cut by MSER-5 (a multiple of 5; every step of a run left out).
    pub cut: u64,
    /// The steps after the cut that fill no batch (dropped next to the cut) plus the
    /// last partial block of fewer than 5 steps.
    pub unused: u64,
    /// Its batches.
    pub batches: usize,
    /// The MSER-5 cut fell in the second half of the run: the run was left out.
    pub cut_failed: bool,
}

/// The certificate of a hop series ([`certify_series`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesCertificate {
    /// The certificate of the one checkpoint whose "replicas" are the batch means (its
    /// `replicas` count is the batches; for an inconclusive result, `replicas_needed` is the
    /// batches and `steps_needed` the counted steps after the cuts that would reach
    /// `max_bias`).
    pub certificate: Certificate,
    /// The batch length `b` in steps.
    pub batch_steps: u64,
    /// The batches of all runs.
    pub batches: usize,
    /// The counted steps (in batches) of all runs.
    pub counted_steps: u64,
    /// The effective sample size in steps, `n gamma_0 / (b s_b^2)` (NaN with fewer than
    /// two batches, zero batch variance, or zero per-step variance `gamma_0`: every
    /// counted run constant).
    pub effective_sample_size: f64,
    /// One entry per run, in input order.
    pub runs: Vec<SeriesRun>,
}

impl SeriesCertificate {
    /// The verdict (that of [`SeriesCertificate::certificate`]).
    pub fn verdict(&self) -> Verdict {
        self.certificate.verdict()
    }

    /// [`Certificate::check`].
    ///
    /// # Errors
    /// As [`Certificate::check`].
    pub fn check(&self) -> Result<(), Rejection> {
        self.certificate.check()
    }

    /// Panics unless certified ([`Certificate::assert_certified`]).
    #[track_caller]
    pub fn assert_certified(&self) {
        if let Err(e) = self.check() {
            panic!("{e}");
        }
    }

    /// [`Certificate::summary`] (which includes the series notes).
    pub fn summary(&self) -> String {
        self.certificate.summary()
    }
}

/// Certifies per-step hop counts of one or several runs at `point` (method in the
/// module docs) at family-wise `alpha`.
///
/// # Errors
/// [`Error::OutOfRange`] for `alpha` outside (0, 1), `max_bias` outside (0, inf), a
/// batch length below [`min_batch_steps`]; [`Error::Data`] for no runs, an empty run,
/// or a step with more hops than the rule allows on this ring (naming the run); as
/// [`RingPoint::exact_flow`].
///
/// # Examples
/// ```
/// use asep_oracle::certify::{certify_series, HopSeries, RingPoint, SeriesOptions, Verdict};
/// use asep_oracle::RingRule;
/// // Rule-184, L = 10, N = 3: after the transient every step moves 3 particles.
/// let point = RingPoint::new(RingRule::Rule184, 10, 3, 1).unwrap();
/// let mut hops = vec![1, 2];
/// hops.extend(std::iter::repeat(3).take(20_000));
/// let run = HopSeries::from_hops("0", &hops);
/// let cert = certify_series(&point, &[run], &SeriesOptions::default(), 1e-6).unwrap();
/// assert_eq!(cert.verdict(), Verdict::Certified);
/// assert_eq!(cert.runs[0].cut, 5); // MSER-5 cut the first block
/// ```
pub fn certify_series(
    point: &RingPoint,
    runs: &[HopSeries],
    options: &SeriesOptions,
    alpha: f64,
) -> Result<SeriesCertificate, Error> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(Error::out_of_range("alpha", alpha, "(0, 1)"));
    }
    if !(options.max_bias > 0.0 && options.max_bias.is_finite()) {
        return Err(Error::out_of_range(
            "max_bias",
            options.max_bias,
            "(0, inf)",
        ));
    }
    if runs.is_empty() {
        return Err(Error::Data {
            reason: "no runs: there is nothing to certify".into(),
        });
    }
    let min_b = min_batch_steps(point.l);
    let b = match options.batch_steps {
        None => min_b,
        Some(b) if b >= min_b => b.div_ceil(MSER_BLOCK) * MSER_BLOCK,
        Some(b) => {
            return Err(Error::out_of_range(
                "batch steps",
                b,
                &format!("[10 L^1.5 = {min_b}, inf)"),
            ))
        }
    };
    let max_per_step = point.rule.max_hops_per_step(point.l, point.n)?;
    for run in runs {
        if run.steps() == 0 {
            return Err(Error::Data {
                reason: format!("run {}: no steps", run.label),
            });
        }
        if run.max_hops > max_per_step {
            return Err(Error::Data {
                reason: format!(
                    "run {}: a step with {} hops, more than the {max_per_step} this rule allows on L = {}, N = {}",
                    run.label, run.max_hops, point.l, point.n
                ),
            });
        }
    }
    let per_batch = (b / MSER_BLOCK) as usize;
    let mut batch_flows = Vec::new();
    let mut batch_hops: Vec<u64> = Vec::new();
    let mut summaries = Vec::with_capacity(runs.len());
    // Pooled within-run per-step moments of the counted steps.
    let (mut n_steps, mut within_ss) = (0u64, 0.0f64);
    // The runs with counted steps: each spends one degree of freedom on its own mean.
    let mut counted_runs = 0u64;
    let mut notes = Vec::new();
    for run in runs {
        let k = run.blocks.len();
        let cut = mser5_cut(run);
        let cut_failed = cut.is_some_and(|d| d > k / 2);
        let d = match cut {
            Some(d) if !cut_failed => d,
            _ => k, // too short for MSER, or failed: nothing counted
        };
        let usable = k - d;
        let nb = usable / per_batch;
        let first = d + (usable - nb * per_batch);
        let (mut sum, mut sq) = (0u64, 0u128);
        for i in 0..nb {
            let batch = &run.blocks[first + i * per_batch..first + (i + 1) * per_batch];
            let hops: u64 = batch.iter().map(|x| x[0]).sum();
            batch_flows.push(exact_flow_of_counts(hops, point.l, b)?);
            batch_hops.push(hops);
            sum += hops;
            sq += batch.iter().map(|x| u128::from(x[1])).sum::<u128>();
        }
        let counted = nb as u64 * b;
        if counted > 0 {
            // sum (h - mean)^2 = (n sum h^2 - (sum h)^2) / n, the numerator in integers.
            let c = u128::from(counted);
            let s = u128::from(sum);
            within_ss += (c * sq - s * s) as f64 / counted as f64;
            n_steps += counted;
            counted_runs += 1;
        }
        if let (true, Some(d_star)) = (cut_failed, cut) {
            // MSER-5's own point d*, not `d` (which is the whole run once it is left out).
            notes.push(format!(
                "run {}: the MSER-5 truncation point ({} of {} steps) lies in the second half of the run: the run is too short for its transient, or it drifts; it was left out",
                run.label,
                d_star as u64 * MSER_BLOCK,
                run.steps()
            ));
        } else if cut.is_none() {
            notes.push(format!(
                "run {}: {} steps, too short for MSER-5 (at least {} needed); left out",
                run.label,
                run.steps(),
                (MIN_TAIL_BLOCKS as u64 + 1) * MSER_BLOCK
            ));
        }
        summaries.push(SeriesRun {
            label: run.label.clone(),
            steps: run.steps(),
            cut: if cut_failed || cut.is_none() {
                run.steps()
            } else {
                d as u64 * MSER_BLOCK
            },
            unused: if cut_failed || cut.is_none() {
                0
            } else {
                (first - d) as u64 * MSER_BLOCK + run.in_partial
            },
            batches: nb,
            cut_failed: cut_failed || cut.is_none(),
        });
    }
    let batches = batch_flows.len();
    let label = format!("{} series", point.label());
    let mut certificate = if batches >= MIN_REPLICAS {
        let mut c = point.checkpoint_of_run(batch_flows.clone(), b)?;
        c.label = label;
        c.max_bias = options.max_bias;
        c.burn_in_advice = None;
        certify_checkpoints(&[c], alpha)?
    } else {
        too_few_batches(point, &label, &batch_flows, b, options.max_bias, alpha)?
    };
    // Effective sample size: n gamma_0 / (b s_b^2), s_b^2 the batch means' variance in
    // hops per step (the flow's times L).
    let ess = {
        let nb = batch_hops.len() as f64;
        let mean = batch_hops.iter().map(|&h| h as f64).sum::<f64>() / nb;
        // Sample variance of the batch means in hops per step.
        let s2_batch = batch_hops
            .iter()
            .map(|&h| (h as f64 - mean).powi(2))
            .sum::<f64>()
            / (nb - 1.0)
            / (b as f64 * b as f64);
        let gamma0 = within_ss / (n_steps as f64 - counted_runs as f64).max(1.0);
        if batches >= 2 && s2_batch > 0.0 && gamma0 > 0.0 {
            n_steps as f64 * gamma0 / (b as f64 * s2_batch)
        } else {
            f64::NAN
        }
    };
    let r = &mut certificate.results[0];
    if r.verdict == Verdict::Inconclusive && batches >= MIN_REPLICAS {
        // The replica advice of certify_checkpoints, in batches and steps.
        r.notes.retain(|n| !n.starts_with("inconclusive:"));
        let more = match r.replicas_needed {
            Some(k) => {
                r.steps_needed = Some(k * b);
                format!(
                    "about {k} batches of {b} steps ({} counted steps after the cut) would reach it",
                    k * b
                )
            }
            None => "far more steps would be needed".to_string(),
        };
        r.notes.push(format!(
            "inconclusive: this run detects only a relative bias of {:.2e} with 90% power, above max_bias = {:e}; at the measured batch variance {more}",
            r.detectable_relative_bias, r.max_bias
        ));
    }
    let cuts: Vec<String> = summaries
        .iter()
        .map(|s| {
            if s.cut_failed {
                format!("run {}: left out", s.label)
            } else {
                format!(
                    "run {}: cut {} of {} steps, {} batches",
                    s.label, s.cut, s.steps, s.batches
                )
            }
        })
        .collect();
    r.notes.push(format!(
        "series: {} run(s), transient cut by MSER-5 (White, Cobb and Spratt, WSC 2000); {}; batch means of {b} steps (>= 10 L^1.5 = {:.0}): {batches} batches, {} counted steps, effective sample size {:.4e} steps",
        runs.len(),
        cuts.join("; "),
        BATCH_RELAXATION_FACTOR * (point.l as f64).powf(1.5),
        n_steps,
        ess
    ));
    r.notes.extend(notes);
    if summaries.iter().any(|s| s.cut_failed) && r.verdict == Verdict::Certified {
        r.verdict = Verdict::Inconclusive;
        r.notes
            .push("inconclusive: a run was left out (see above); certify longer runs".to_string());
    }
    Ok(SeriesCertificate {
        certificate,
        batch_steps: b,
        batches,
        counted_steps: n_steps,
        effective_sample_size: ess,
        runs: summaries,
    })
}

/// The inconclusive certificate of a series with fewer than [`MIN_REPLICAS`] batches.
fn too_few_batches(
    point: &RingPoint,
    label: &str,
    flows: &[f64],
    b: u64,
    max_bias: f64,
    alpha: f64,
) -> Result<Certificate, Error> {
    let target = point.exact_flow()?;
    let estimate = if flows.is_empty() {
        f64::NAN
    } else {
        flows.iter().sum::<f64>() / flows.len() as f64
    };
    let scale = point.l as f64 / point.n as f64;
    let needed = MIN_REPLICAS as u64 * b;
    let result = CheckpointResult {
        label: label.to_string(),
        method: if point.rule.is_deterministic(crate::scalar::ExactProb::is_one(&point.p)) {
            Method::ExactEquality
        } else {
            Method::StudentT
        },
        replicas: flows.len(),
        target,
        estimate,
        std_error: f64::NAN,
        relative_error: if target != 0.0 {
            (estimate - target) / target.abs()
        } else {
            // The absolute error `estimate - 0` (as certify_checkpoints does).
            estimate
        },
        t: f64::NAN,
        p_value: f64::NAN,
        threshold: alpha,
        ci: (f64::NAN, f64::NAN),
        detectable_relative_bias: f64::NAN,
        max_bias,
        variance_test: None,
        notes: vec![format!(
            "inconclusive: {} batches of {b} steps after the cuts, fewer than the {MIN_REPLICAS} the batch means need; at least {needed} counted steps after the transient (10 batches of 10 L^1.5 steps) are needed, more for the power gate",
            flows.len()
        )],
        replicas_needed: Some(MIN_REPLICAS as u64),
        steps_needed: Some(needed),
        verdict: Verdict::Inconclusive,
        outside_range: None,
        velocity: Velocity {
            exact: target * scale,
            estimate: estimate * scale,
            ci: (f64::NAN, f64::NAN),
        },
        velocity_real_world: None,
    };
    Ok(Certificate {
        alpha,
        results: vec![result],
    })
}

/// Reads per-step hop counts from CSV (issue 11 section 3): a header with a `hops`
/// column, optionally `replica` (several runs, whose rows may interleave) and `step`
/// (checked consecutive within a run); other columns are ignored. One row per step.
/// With `max_hops`, a step with more hops is an error naming its line. The input guard
/// of [`read_replicas`] applies (line and file caps, blank lines, duplicate columns), and
/// at most [`MAX_SERIES_STEPS`] steps are read.
///
/// # Errors
/// [`Error::Data`] naming the line and the cell as written: no `hops` column, a hop
/// count that is not a non-negative integer or above `max_hops`, a `step` that does not
/// follow the run's previous one, no rows, too many rows.
pub fn read_hop_series<R: std::io::Read>(
    reader: R,
    max_hops: Option<u64>,
) -> Result<Vec<HopSeries>, Error> {
    read_series_with(reader, max_hops, input::LIMITS, MAX_SERIES_STEPS)
}

fn read_series_with<R: std::io::Read>(
    reader: R,
    max_hops: Option<u64>,
    limits: input::Limits,
    max_steps: u64,
) -> Result<Vec<HopSeries>, Error> {
    let bad = |reason: String| Error::Data { reason };
    let mut r = input::csv_reader(reader, limits);
    let header = input::checked_header(&mut r, "a `hops` column")?;
    let find = |name: &str| header.iter().position(|h| h == name);
    let hops_col = find("hops").ok_or_else(|| {
        bad(format!(
            "no `hops` column in the header ({}); a series has one row per step: `hops`, or `replica,step,hops`",
            header.join(",")
        ))
    })?;
    let (replica_col, step_col) = (find("replica"), find("step"));
    let mut runs: Vec<HopSeries> = Vec::new();
    let mut last_step: Vec<Option<(i128, u64)>> = Vec::new();
    let mut index = std::collections::HashMap::new();
    for (total, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| bad(input::record_reason(&e)))?;
        let line = rec.position().map_or(0, |p| p.line());
        if total as u64 == max_steps {
            return Err(bad(format!(
                "line {line}: more than {max_steps} steps (the reader's cap)"
            )));
        }
        let cell = |col: usize, name: &str| {
            rec.get(col)
                .ok_or_else(|| bad(format!("line {line}: no `{name}` cell")))
        };
        let name = match replica_col {
            Some(c) => cell(c, "replica")?.to_string(),
            None => "0".to_string(),
        };
        let i = *index.entry(name.clone()).or_insert_with(|| {
            runs.push(HopSeries::new(name.clone()));
            last_step.push(None);
            runs.len() - 1
        });
        if let Some(c) = step_col {
            let text = cell(c, "step")?;
            let s: i128 = text
                .parse()
                .map_err(|_| bad(format!("line {line}: step {text:?} is not an integer")))?;
            if let Some((prev, prev_line)) = last_step[i] {
                if s != prev + 1 {
                    return Err(bad(format!(
                        "line {line}: step {text} of run {name} does not follow step {prev} (line {prev_line}): steps must be consecutive"
                    )));
                }
            }
            last_step[i] = Some((s, line));
        }
        let text = cell(hops_col, "hops")?;
        let h = input::parse_count(text, "hops", line)?;
        if let Some(m) = max_hops {
            if h > m {
                return Err(bad(format!(
                    "line {line}: hops {text} in one step, more than the {m} this rule allows on this ring"
                )));
            }
        }
        runs[i].push(h);
    }
    if runs.is_empty() {
        return Err(bad("no steps after the header".into()));
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mser5_cuts_a_level_shift() {
        // 100 steps at 10 hops then 1000 steps alternating 20, 21 (block means 20.4 or
        // 20.6): the first 20 blocks are the transient. Hand computation: cutting
        // d = 20 blocks leaves 200 block means with variance 0.01, MSER = 0.01 / 200;
        // any d < 20 keeps some 10s (far larger), any d > 20 divides by fewer blocks.
        let mut hops = vec![10u64; 100];
        hops.extend((0..1000).map(|i| 20 + (i % 2)));
        let s = HopSeries::from_hops("a", &hops);
        assert_eq!(s.steps(), 1100);
        assert_eq!(mser5_cut(&s), Some(20));
        // A stationary alternating series: no cut.
        let s = HopSeries::from_hops("b", &hops[100..]);
        assert_eq!(mser5_cut(&s), Some(0));
        // Too short: fewer than 11 blocks.
        assert_eq!(mser5_cut(&HopSeries::from_hops("c", &[1; 54])), None);
    }

    #[test]
    fn the_batch_length_is_ten_l_to_the_three_halves() {
        // 10 * 12^1.5 = 415.69 -> 416 -> 420; 10 * 100^1.5 = 10000.
        assert_eq!(min_batch_steps(12), 420);
        assert_eq!(min_batch_steps(100), 10_000);
    }

    #[test]
    fn the_series_reader_checks_runs_steps_and_hops() {
        let runs = read_hop_series("hops\n1\n2\n3\n".as_bytes(), Some(3)).unwrap();
        assert_eq!(runs.len(), 1);
        assert_eq!(runs[0].steps(), 3);
        let text = "replica,step,hops\na,0,1\nb,5,2\na,1,1\nb,6,0\na,2,3\n";
        let runs = read_hop_series(text.as_bytes(), None).unwrap();
        assert_eq!(
            runs.iter()
                .map(|r| (r.label.as_str(), r.steps()))
                .collect::<Vec<_>>(),
            [("a", 3), ("b", 2)]
        );
        let cases = [
            ("flow\n0.3\n", "no `hops` column"),
            ("hops\n", "no steps"),
            (
                "hops\n1\n-2\n",
                "line 3: hops \"-2\" is not a non-negative integer",
            ),
            (
                "hops\n1\n4\n",
                "line 3: hops 4 in one step, more than the 3",
            ),
            (
                "step,hops\n1,1\n3,1\n",
                "line 3: step 3 of run 0 does not follow step 1 (line 2)",
            ),
            ("step,hops\nx,1\n", "line 2: step \"x\" is not an integer"),
            ("hops\n1\n\n2\n", "line 3 is blank"),
            ("hops,hops\n1,1\n", "appears twice"),
        ];
        for (text, needle) in cases {
            let err = read_hop_series(text.as_bytes(), Some(3))
                .unwrap_err()
                .to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
        let err = read_series_with("hops\n1\n1\n1\n".as_bytes(), None, input::LIMITS, 2)
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 4: more than 2 steps"), "{err}");
        let err = read_hop_series(std::io::repeat(b'7'), None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("longer than"), "{err}");
    }

    /// Rule-184, L = 10, N = 3: after the transient every step moves exactly
    /// `min(N, L - N) = 3` cars (DESIGN.md 2.4), so the exact flow is J = 3/10, judged by
    /// exact equality. Batches of 320 steps (`10 * 10^1.5 = 316.2`, rounded up to a
    /// multiple of 5).
    fn rule184() -> RingPoint {
        RingPoint::new(crate::RingRule::Rule184, 10, 3, 1).unwrap()
    }

    /// Parallel L = 4, N = 2, p = 3/4: batches of `10 * 4^1.5 = 80` steps.
    fn parallel4() -> RingPoint {
        RingPoint::new(crate::RingRule::Parallel, 4, 2, (3, 4)).unwrap()
    }

    /// One batch of 80 steps: 16 blocks of 5 equal steps, each block all 2s (H) or all
    /// 0s (L). `x`: (H L) x 7, H, H (9 H: 90 hops, flow 90 / (4 * 80) = 9/32); else
    /// (H L) x 7, L, L (70 hops, flow 7/32).
    fn batch(x: bool) -> Vec<u64> {
        let (h, l) = ([2u64; 5], [0u64; 5]);
        let mut out: Vec<u64> = (0..7).flat_map(|_| h.into_iter().chain(l)).collect();
        let last = if x { h } else { l };
        out.extend(last.into_iter().chain(last));
        out
    }

    /// `batches` batches alternating X, Y (starting with X when `x_first`).
    fn batches(n: usize, x_first: bool) -> Vec<u64> {
        (0..n)
            .flat_map(|i| batch((i % 2 == 0) == x_first))
            .collect()
    }

    fn err_text<T: std::fmt::Debug>(r: Result<T, Error>) -> String {
        r.unwrap_err().to_string()
    }

    #[test]
    fn mser5_takes_the_argmin_of_its_statistic_even_where_two_cuts_nearly_tie() {
        // Block sums 5, then 0, 4 alternating (ten blocks); block means z = 1, then 0,
        // 0.8, ... 11 blocks, so the cut is d = 0 or d = 1 (ten must remain). By hand:
        // d = 0: mean 5/11, sum z^2 = 1 + 5 * 0.64 = 4.2, squared deviations
        // 4.2 - 11 (5/11)^2 = 21.2/11, MSER(0) = (21.2/11) / 11^2 = 21.2/1331 = 0.015928;
        // d = 1: mean 0.4, deviations +-0.4, MSER(1) = 1.6 / 10^2 = 0.016. No cut
        // (MSER(0) is below by 0.45%).
        let tail: Vec<u64> = (0..10)
            .flat_map(|i| {
                if i % 2 == 0 {
                    [0, 0, 0, 0, 0]
                } else {
                    [1, 1, 1, 1, 0]
                }
            })
            .collect();
        let mut hops = vec![1u64; 5];
        hops.extend(&tail);
        assert_eq!(mser5_cut(&HopSeries::from_hops("near tie", &hops)), Some(0));
        // A first block of sum 6 (z = 1.2): mean 5.2/11, sum z^2 = 1.44 + 3.2 = 4.64,
        // deviations 4.64 - 5.2^2 / 11 = 24/11, MSER(0) = 24/1331 = 0.01803 > 0.016: cut
        // the first block.
        let mut hops = vec![2u64, 1, 1, 1, 1];
        hops.extend(&tail);
        assert_eq!(mser5_cut(&HopSeries::from_hops("cut", &hops)), Some(1));
    }

    #[test]
    fn a_cut_at_half_the_run_is_kept_and_one_block_later_the_run_is_left_out() {
        // Rule-184 L = 10, N = 3 (module docs: "a d* in the second half of the run" is
        // left out): 3200 steps at 1 hop, then 3200 steps at 3 (ten batches of 320, all
        // exactly J = 3/10). MSER-5 is 0 exactly from d = 640 of k = 1280 blocks on and
        // above 0 before: the cut is half the run, kept, and the run is certified.
        let point = rule184();
        let opts = SeriesOptions::default();
        let mut hops = vec![1u64; 3200];
        hops.extend([3u64; 3200]);
        let run = HopSeries::from_hops("half", &hops);
        let cert = certify_series(&point, &[run], &opts, 1e-6).unwrap();
        assert_eq!(
            cert.runs[0],
            SeriesRun {
                label: "half".into(),
                steps: 6400,
                cut: 3200,
                unused: 0,
                batches: 10,
                cut_failed: false,
            }
        );
        assert_eq!(cert.batch_steps, 320);
        assert_eq!(cert.verdict(), Verdict::Certified, "{}", cert.summary());
        cert.assert_certified();
        // One block more at 1 hop (and a last partial block of 2 steps): d = 641 of 1281
        // blocks, past the half: left out, every step of it cut (`SeriesRun::cut`), none
        // unused (so steps = cut + unused + batches b for every run).
        let mut hops = vec![1u64; 3205];
        hops.extend([3u64; 3202]);
        let run = HopSeries::from_hops("late", &hops);
        let cert = certify_series(&point, &[run], &opts, 1e-6).unwrap();
        assert!(cert.runs[0].cut_failed, "{:?}", cert.runs);
        let r = &cert.runs[0];
        assert_eq!((r.steps, r.cut, r.unused, r.batches), (6407, 6407, 0, 0));
        assert_eq!(cert.verdict(), Verdict::Inconclusive);
        assert!(
            cert.summary()
                .contains("run late: the MSER-5 truncation point (3205 of 6407 steps) lies in the second half"),
            "{}",
            cert.summary()
        );
    }

    #[test]
    fn the_batches_the_drop_and_the_effective_sample_size_are_as_documented() {
        // Parallel L = 4, N = 2: run "a" is one block of 1s, ten batches X Y X Y ...
        // and two steps; run "b" ten batches Y X Y X ... (MSER-5 cuts neither: by exact
        // rational arithmetic over all cuts, the smallest statistic is at d = 0 in both).
        // Run a: 161 whole blocks, 10 batches of 16 blocks; the block that fills no batch
        // is dropped next to the cut (the first), with the partial block of 2 steps: 7
        // unused steps.
        let point = parallel4();
        let mut a = vec![1u64; 5];
        a.extend(batches(10, true));
        a.extend([1, 1]);
        let b = batches(10, false);
        let runs = [HopSeries::from_hops("a", &a), HopSeries::from_hops("b", &b)];
        let cert = certify_series(&point, &runs, &SeriesOptions::default(), 1e-6).unwrap();
        assert_eq!(cert.batch_steps, 80);
        assert_eq!(
            cert.runs,
            [
                SeriesRun {
                    label: "a".into(),
                    steps: 807,
                    cut: 0,
                    unused: 7,
                    batches: 10,
                    cut_failed: false
                },
                SeriesRun {
                    label: "b".into(),
                    steps: 800,
                    cut: 0,
                    unused: 0,
                    batches: 10,
                    cut_failed: false
                }
            ]
        );
        assert_eq!((cert.batches, cert.counted_steps), (20, 1600));
        // The 20 batch flows are 9/32 and 7/32, ten each: mean 1/4 exactly.
        let r = &cert.certificate.results[0];
        assert_eq!((r.replicas, r.estimate), (20, 0.25));
        // Effective sample size n gamma_0 / (b s_b^2), by hand: every counted step is 0
        // or 2 and each run's mean is 1, so the pooled per-step variance (n - 2 degrees
        // of freedom for two runs) is gamma_0 = 1600 / 1598 = 800/799; the batch means
        // are 9/8 and 7/8 hops per step, ten each, s_b^2 = 20 (1/8)^2 / 19 = 5/304; ESS
        // = 1600 (800/799) / (80 * 5/304) = 972800/799 = 1217.52.
        let ess = 972_800.0 / 799.0;
        assert!(
            (cert.effective_sample_size - ess).abs() <= 1e-12 * ess,
            "{}",
            cert.effective_sample_size
        );
        assert!(
            cert.summary().contains(
                "run a: cut 0 of 807 steps, 10 batches; run b: cut 0 of 800 steps, 10 batches; batch means of 80 steps (>= 10 L^1.5 = 80): 20 batches, 1600 counted steps, effective sample size 1.2175e3 steps"
            ),
            "{}",
            cert.summary()
        );
        // Run a alone: one run, gamma_0 = 800/799 (n - 1), s_b^2 = 10 (1/8)^2 / 9 =
        // 5/288, ESS = 800 (800/799) / (80 * 5/288) = 460800/799 = 576.72.
        let cert = certify_series(&point, &runs[..1], &SeriesOptions::default(), 1e-6).unwrap();
        let ess = 460_800.0 / 799.0;
        assert!(
            (cert.effective_sample_size - ess).abs() <= 1e-12 * ess,
            "{}",
            cert.effective_sample_size
        );
        // A second run too short for MSER-5 (42 steps) is left out: it counts no step
        // and spends no degree of freedom, so the size is run a's alone.
        let short = HopSeries::from_hops("short", &[1; 42]);
        let cert = certify_series(
            &point,
            &[runs[0].clone(), short],
            &SeriesOptions::default(),
            1e-6,
        )
        .unwrap();
        assert_eq!((cert.batches, cert.counted_steps), (10, 800));
        let s = &cert.runs[1];
        assert_eq!((s.cut, s.unused, s.batches, s.cut_failed), (42, 0, 0, true));
        assert!(
            (cert.effective_sample_size - ess).abs() <= 1e-12 * ess,
            "{}",
            cert.effective_sample_size
        );
        // Two constant runs at different levels (1 and 2 hops every step): the batch
        // means vary but no step varies within its run, gamma_0 = 0: no size.
        let cert = certify_series(
            &point,
            &[
                HopSeries::from_hops("ones", &[1; 800]),
                HopSeries::from_hops("twos", &[2; 800]),
            ],
            &SeriesOptions::default(),
            1e-6,
        )
        .unwrap();
        assert_eq!(cert.batches, 20);
        assert!(
            cert.effective_sample_size.is_nan(),
            "{}",
            cert.effective_sample_size
        );
        // Identical batches: no batch variance, no effective sample size.
        let cert = certify_series(
            &point,
            &[HopSeries::from_hops("c", &batch(true).repeat(10))],
            &SeriesOptions::default(),
            1e-6,
        )
        .unwrap();
        assert!(cert.effective_sample_size.is_nan());
    }

    #[test]
    fn fewer_than_ten_batches_give_an_inconclusive_certificate_with_the_measured_mean() {
        // Rule-184 L = 10, N = 3, every step 2 hops (a broken simulator): 1600 steps are
        // 5 batches of 320. J = 3/10; the estimate 2 / 10 = 0.2, relative error
        // (0.2 - 0.3) / 0.3 = -1/3; velocities J L / N = 1 and 2/3 (DESIGN.md 2.1: v = J / rho).
        let point = rule184();
        let cert = certify_series(
            &point,
            &[HopSeries::from_hops("0", &[2; 1600])],
            &SeriesOptions::default(),
            1e-6,
        )
        .unwrap();
        assert_eq!(cert.verdict(), Verdict::Inconclusive);
        assert!(cert.check().is_err());
        let r = &cert.certificate.results[0];
        assert_eq!(r.label, format!("{} series", point.label()));
        assert_eq!(r.method, Method::ExactEquality);
        assert_eq!((r.replicas, r.target, r.estimate), (5, 0.3, 0.2));
        assert!(
            (r.relative_error + 1.0 / 3.0).abs() < 1e-15,
            "{}",
            r.relative_error
        );
        assert!((r.velocity.exact - 1.0).abs() < 1e-15, "{:?}", r.velocity);
        assert!(
            (r.velocity.estimate - 2.0 / 3.0).abs() < 1e-15,
            "{:?}",
            r.velocity
        );
        assert_eq!((r.replicas_needed, r.steps_needed), (Some(10), Some(3200)));
        assert!(
            r.notes[0].contains("5 batches of 320 steps after the cuts, fewer than the 10"),
            "{:?}",
            r.notes
        );
        // A random rule is t-tested: five batches X Y X Y X of parallel L = 4, mean flow
        // (3 * 9/32 + 2 * 7/32) / 5 = 41/160.
        let cert = certify_series(
            &parallel4(),
            &[HopSeries::from_hops("0", &batches(5, true))],
            &SeriesOptions::default(),
            1e-6,
        )
        .unwrap();
        let r = &cert.certificate.results[0];
        assert_eq!((r.method, r.replicas), (Method::StudentT, 5));
        assert!((r.estimate - 41.0 / 160.0).abs() < 1e-15, "{}", r.estimate);
        // No batch at all: no estimate.
        let cert = certify_series(
            &point,
            &[HopSeries::from_hops("0", &[3; 100])],
            &SeriesOptions::default(),
            1e-6,
        )
        .unwrap();
        assert!(cert.certificate.results[0].estimate.is_nan());
    }

    #[test]
    fn a_broken_run_fails_assert_certified() {
        // Rule-184 L = 10, N = 3 at 2 hops every step for ten batches: the flow 0.2 is not
        // J = 3/10, rejected by exact equality; `assert_certified` (the cargo-test
        // helper) must panic with the rejection.
        let point = rule184();
        let cert = certify_series(
            &point,
            &[HopSeries::from_hops("0", &[2; 3200])],
            &SeriesOptions::default(),
            1e-6,
        )
        .unwrap();
        assert_eq!(cert.verdict(), Verdict::Rejected, "{}", cert.summary());
        let panic = std::panic::catch_unwind(|| cert.assert_certified()).unwrap_err();
        let text = panic.downcast_ref::<String>().unwrap();
        assert!(text.contains("series"), "{text}");
    }

    #[test]
    fn bad_options_and_runs_are_refused_naming_the_value() {
        let point = rule184();
        let run = [HopSeries::from_hops("0", &[3; 3200])];
        let opts = SeriesOptions::default();
        // Ten batches (which reach the replica test) and three (which do not): refused
        // either way, before anything is computed.
        let short = [HopSeries::from_hops("0", &[3; 960])];
        for runs in [&run, &short] {
            for alpha in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
                let e = err_text(certify_series(&point, runs, &opts, alpha));
                assert!(
                    e.contains(&format!("alpha = {alpha} is outside (0, 1)")),
                    "{e}"
                );
            }
            for max_bias in [0.0, -0.01, f64::INFINITY, f64::NAN] {
                let o = SeriesOptions { max_bias, ..opts };
                let e = err_text(certify_series(&point, runs, &o, 1e-6));
                assert!(
                    e.contains(&format!("max_bias = {max_bias} is outside (0, inf)")),
                    "{e}"
                );
            }
        }
        // Batches of at least 10 L^1.5 = 316.2, rounded up to 320; a longer one rounded
        // up to a multiple of 5.
        let e = err_text(certify_series(
            &point,
            &run,
            &SeriesOptions {
                batch_steps: Some(319),
                ..opts
            },
            1e-6,
        ));
        assert!(
            e.contains("batch steps = 319 is outside [10 L^1.5 = 320, inf)"),
            "{e}"
        );
        for (asked, used) in [(320, 320), (321, 325), (325, 325), (1000, 1000)] {
            let o = SeriesOptions {
                batch_steps: Some(asked),
                ..opts
            };
            assert_eq!(
                certify_series(&point, &run, &o, 1e-6).unwrap().batch_steps,
                used
            );
        }
        let e = err_text(certify_series(
            &point,
            &[run[0].clone(), HopSeries::new("empty")],
            &opts,
            1e-6,
        ));
        assert!(e.contains("run empty: no steps"), "{e}");
    }
}
