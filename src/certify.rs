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
//! Deterministic checkpoints (zero variance: rule-184, p = 1 after the transient) are
//! certified by exact equality instead and are not part of the t-test family.
//!
//! Each result reports the smallest relative bias the run could have detected with 90%
//! power at its Bonferroni level: `(t_{1 - a/2} + t_{0.9}) SE / |J|` with `a = alpha / m`
//! and `n - 1` degrees of freedom (the usual power approximation for the one-sample t test).

use crate::error::Error;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Default family-wise alpha.
pub const DEFAULT_ALPHA: f64 = 1e-6;
/// The fewest replicas a t-test checkpoint accepts.
pub const MIN_REPLICAS: usize = 10;
/// The power at which [`CheckpointResult::detectable_relative_bias`] is quoted.
pub const POWER: f64 = 0.9;

/// How a checkpoint is decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Method {
    /// Student's t on the replica means, Holm-Bonferroni across checkpoints.
    StudentT,
    /// Zero-variance dynamics: every replica must equal the target as an `f64`.
    ExactEquality,
}

/// One checkpoint: a ring, its exact flow, and the measured replica flows.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// What was measured (model, L, N, p, calibration...), for the report.
    pub label: String,
    /// The exact finite-ring flow (the f64 nearest it).
    pub target: f64,
    /// The physical range of a replica flow for this rule and ring; a replica outside it
    /// is bad input, not a rejection.
    pub range: (f64, f64),
    /// Test method.
    pub method: Method,
    /// Independent replica means.
    pub replicas: Vec<f64>,
}

/// Accept or reject.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Consistent with the exact flow.
    Certified,
    /// Inconsistent with the exact flow.
    Rejected,
}

impl core::fmt::Display for Verdict {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Verdict::Certified => "certified",
            Verdict::Rejected => "rejected",
        })
    }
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
    /// The smallest relative bias this run detects with 90% power at `alpha/m`.
    pub detectable_relative_bias: f64,
    /// The verdict.
    pub verdict: Verdict,
}

/// A certificate: every checkpoint's result under one family-wise alpha.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// Family-wise alpha.
    pub alpha: f64,
    /// One result per checkpoint, in input order.
    pub results: Vec<CheckpointResult>,
}

impl Certificate {
    /// `true` when every checkpoint is certified.
    pub fn certified(&self) -> bool {
        self.results.iter().all(|r| r.verdict == Verdict::Certified)
    }

    /// Panics, naming each failing checkpoint and by how much, unless certified: the
    /// `assert!`-style helper for a downstream `cargo test`.
    pub fn assert_certified(&self) {
        if self.certified() {
            return;
        }
        let lines: Vec<String> = self
            .results
            .iter()
            .filter(|r| r.verdict == Verdict::Rejected)
            .map(|r| {
                format!(
                    "  {}: estimate {:.10e} vs exact {:.10e} (relative error {:+.3e}, {:.1} standard errors, p = {:.3e} < {:.3e})",
                    r.label,
                    r.estimate,
                    r.target,
                    r.relative_error,
                    if r.std_error > 0.0 { (r.estimate - r.target) / r.std_error } else { f64::INFINITY },
                    r.p_value,
                    r.threshold
                )
            })
            .collect();
        panic!(
            "simulator not certified at family-wise alpha = {:e}: {} of {} checkpoints rejected\n{}",
            self.alpha,
            lines.len(),
            self.results.len(),
            lines.join("\n")
        );
    }

    /// The certificate as CSV (header plus one row per checkpoint).
    pub fn to_csv(&self) -> String {
        let mut w = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        w.write_record(CERTIFICATE_COLUMNS).expect("in-memory");
        for r in &self.results {
            w.write_record(r.cells()).expect("in-memory");
        }
        String::from_utf8(w.into_inner().expect("in-memory")).expect("utf-8")
    }

    /// A readable summary (for stderr).
    pub fn summary(&self) -> String {
        let rejected = self
            .results
            .iter()
            .filter(|r| r.verdict == Verdict::Rejected)
            .count();
        let mut s = format!(
            "{} checkpoints at family-wise alpha = {:e} (Holm-Bonferroni): {}\n",
            self.results.len(),
            self.alpha,
            if rejected == 0 {
                "all certified".to_string()
            } else {
                format!("{rejected} rejected")
            }
        );
        for r in &self.results {
            s.push_str(&format!(
                "  {:<9} {}: {:.8e} vs exact {:.8e}, rel. error {:+.2e}, p = {:.2e}, detects {:.2e} relative bias\n",
                r.verdict.to_string(),
                r.label,
                r.estimate,
                r.target,
                r.relative_error,
                r.p_value,
                r.detectable_relative_bias
            ));
        }
        s
    }
}

/// The columns of [`Certificate::to_csv`].
pub const CERTIFICATE_COLUMNS: [&str; 14] = [
    "checkpoint",
    "method",
    "replicas",
    "exact",
    "estimate",
    "std_error",
    "relative_error",
    "t",
    "p_value",
    "threshold",
    "ci_low",
    "ci_high",
    "detectable_relative_bias",
    "verdict",
];

impl CheckpointResult {
    /// The CSV cells, in [`CERTIFICATE_COLUMNS`] order.
    pub fn cells(&self) -> Vec<String> {
        vec![
            self.label.clone(),
            match self.method {
                Method::StudentT => "student-t".into(),
                Method::ExactEquality => "exact-equality".into(),
            },
            self.replicas.to_string(),
            format!("{:e}", self.target),
            format!("{:e}", self.estimate),
            format!("{:e}", self.std_error),
            format!("{:e}", self.relative_error),
            format!("{:e}", self.t),
            format!("{:e}", self.p_value),
            format!("{:e}", self.threshold),
            format!("{:e}", self.ci.0),
            format!("{:e}", self.ci.1),
            format!("{:e}", self.detectable_relative_bias),
            self.verdict.to_string(),
        ]
    }
}

fn mean_and_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Certifies `checkpoints` at family-wise `alpha`.
///
/// # Errors
/// [`Error::OutOfRange`] for `alpha` outside (0, 1); [`Error::Data`] for a checkpoint
/// with fewer than [`MIN_REPLICAS`] replicas (t test) or none (exact), a non-finite
/// replica, or a replica outside the checkpoint's physical range (each naming the value).
pub fn certify_checkpoints(checkpoints: &[Checkpoint], alpha: f64) -> Result<Certificate, Error> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(Error::out_of_range("alpha", alpha, "(0, 1)"));
    }
    for c in checkpoints {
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
        if let Some((i, v)) = c
            .replicas
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite() || **v < c.range.0 || **v > c.range.1)
        {
            return Err(Error::Data {
                reason: format!(
                    "{}: replica {} has flow {v}, outside the physical range [{}, {}] of this rule and ring",
                    c.label, i, c.range.0, c.range.1
                ),
            });
        }
    }
    let m = checkpoints
        .iter()
        .filter(|c| c.method == Method::StudentT)
        .count()
        .max(1);
    let bonferroni = alpha / m as f64;
    let mut results: Vec<CheckpointResult> = checkpoints
        .iter()
        .map(|c| evaluate(c, bonferroni))
        .collect();
    // Holm step-down over the t-test checkpoints.
    let mut order: Vec<usize> = (0..results.len())
        .filter(|&i| results[i].method == Method::StudentT)
        .collect();
    order.sort_by(|&a, &b| results[a].p_value.total_cmp(&results[b].p_value));
    let mut still_rejecting = true;
    for (rank, &i) in order.iter().enumerate() {
        let threshold = alpha / (m - rank) as f64;
        results[i].threshold = threshold;
        still_rejecting = still_rejecting && results[i].p_value <= threshold;
        results[i].verdict = if still_rejecting {
            Verdict::Rejected
        } else {
            Verdict::Certified
        };
    }
    Ok(Certificate { alpha, results })
}

fn evaluate(c: &Checkpoint, bonferroni: f64) -> CheckpointResult {
    let n = c.replicas.len();
    let (mean, se) = if n >= 2 {
        mean_and_se(&c.replicas)
    } else {
        (c.replicas[0], 0.0)
    };
    let relative_error = if c.target != 0.0 {
        (mean - c.target) / c.target.abs()
    } else {
        mean - c.target
    };
    match c.method {
        Method::ExactEquality => {
            let equal = c.replicas.iter().all(|&v| v == c.target);
            CheckpointResult {
                label: c.label.clone(),
                method: c.method,
                replicas: n,
                target: c.target,
                estimate: mean,
                std_error: se,
                relative_error,
                t: 0.0,
                p_value: if equal { 1.0 } else { 0.0 },
                threshold: 0.0,
                ci: (mean, mean),
                detectable_relative_bias: 0.0,
                verdict: if equal {
                    Verdict::Certified
                } else {
                    Verdict::Rejected
                },
            }
        }
        Method::StudentT => {
            let df = (n - 1) as f64;
            let dist = StudentsT::new(0.0, 1.0, df).expect("df >= 9");
            let (t, p_value) = if se > 0.0 {
                let t = (mean - c.target) / se;
                (t, (2.0 * dist.sf(t.abs())).min(1.0))
            } else if mean == c.target {
                (0.0, 1.0)
            } else {
                // All replicas equal and off target: certainly wrong.
                (f64::INFINITY.copysign(mean - c.target), 0.0)
            };
            let t_crit = dist.inverse_cdf(1.0 - bonferroni / 2.0);
            let t_power = dist.inverse_cdf(POWER);
            let detect = if c.target != 0.0 {
                (t_crit + t_power) * se / c.target.abs()
            } else {
                (t_crit + t_power) * se
            };
            CheckpointResult {
                label: c.label.clone(),
                method: c.method,
                replicas: n,
                target: c.target,
                estimate: mean,
                std_error: se,
                relative_error,
                t,
                p_value,
                threshold: bonferroni,
                ci: (mean - t_crit * se, mean + t_crit * se),
                detectable_relative_bias: detect,
                verdict: Verdict::Certified,
            }
        }
    }
}

/// Reads replica flows from CSV: a header row with a `flow` column (other columns are
/// ignored), then one row per independent replica.
///
/// # Errors
/// [`Error::Data`] naming the problem and its line: unreadable CSV, no header, no `flow`
/// column, no rows, a cell that is not a finite decimal number.
pub fn read_replica_flows<R: std::io::Read>(reader: R) -> Result<Vec<f64>, Error> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let bad = |reason: String| Error::Data { reason };
    let header = r
        .headers()
        .map_err(|e| bad(format!("cannot read the CSV header: {e}")))?
        .clone();
    if header.is_empty() || header.iter().all(|h| h.is_empty()) {
        return Err(bad(
            "the file is empty (expected a header with a `flow` column)".into(),
        ));
    }
    let col = header.iter().position(|h| h == "flow").ok_or_else(|| {
        bad(format!(
            "no `flow` column in the header ({})",
            header.iter().collect::<Vec<_>>().join(",")
        ))
    })?;
    let mut flows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| bad(format!("line {line}: {e}")))?;
        let cell = rec
            .get(col)
            .ok_or_else(|| bad(format!("line {line}: no `flow` cell")))?;
        let v: f64 = cell
            .parse()
            .map_err(|_| bad(format!("line {line}: flow {cell:?} is not a number")))?;
        if !v.is_finite() {
            return Err(bad(format!("line {line}: flow {cell:?} is not finite")));
        }
        flows.push(v);
    }
    if flows.is_empty() {
        return Err(bad("no replica rows after the header".into()));
    }
    Ok(flows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cp(label: &str, target: f64, replicas: Vec<f64>) -> Checkpoint {
        Checkpoint {
            label: label.into(),
            target,
            range: (0.0, 1.0),
            method: Method::StudentT,
            replicas,
        }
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
    fn csv_reader_takes_the_flow_column_and_names_bad_cells() {
        let ok = "replica,seed,steps,hops,flow\n0,1,10,30,0.3\n1,2,10,31, 0.31\n";
        assert_eq!(read_replica_flows(ok.as_bytes()).unwrap(), vec![0.3, 0.31]);
        let cases = [
            ("", "empty"),
            ("flow\n", "no replica rows"),
            ("hops\n3\n", "no `flow` column"),
            ("flow\n0.3\nabc\n", "line 3: flow \"abc\" is not a number"),
            ("flow\n0.3\nNaN\n", "line 3: flow \"NaN\" is not finite"),
            ("flow\n0.3\ninf\n", "not finite"),
            ("a,flow\n1\n", "line 2"),
        ];
        for (text, needle) in cases {
            let err = read_replica_flows(text.as_bytes()).unwrap_err().to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
    }

    proptest::proptest! {
        /// Arbitrary bytes never panic the reader: a value list or a typed error.
        #[test]
        fn csv_reader_never_panics(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..200)) {
            let _ = read_replica_flows(&bytes[..]);
        }

        /// Any list of finite flows written as CSV reads back exactly.
        #[test]
        fn csv_reader_round_trips(flows in proptest::collection::vec(-1e300..1e300f64, 1..50)) {
            let mut text = String::from("flow\n");
            for f in &flows {
                text.push_str(&format!("{f:?}\n"));
            }
            proptest::prop_assert_eq!(read_replica_flows(text.as_bytes()).unwrap(), flows);
        }
    }

    #[test]
    fn exact_equality_for_deterministic_rules() {
        let mut c = cp("rule-184", 0.3, vec![0.3; 3]);
        c.method = Method::ExactEquality;
        assert!(certify_checkpoints(&[c.clone()], 1e-6).unwrap().certified());
        c.replicas[1] = 0.3 + f64::EPSILON;
        assert!(!certify_checkpoints(&[c], 1e-6).unwrap().certified());
    }
}
