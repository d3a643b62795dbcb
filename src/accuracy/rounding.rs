//! The correct-rounding audit (issue 17 item 3): every shipped `f32`/`f64` value checked
//! against the proved reference, with the level of [`crate::scalar::rounding`] that
//! decided it, so that the report says "correctly rounded in all N cases" and how often
//! the fast path was left.
//!
//! # The check
//! A shipped value `y` is the correctly rounded one exactly when the exact value lies
//! strictly between the midpoints `y - dn` and `y + up` to `y`'s neighbours in its type
//! (or on one of them with `y` even). The audit encloses the exact value in
//! [`Interval`] arithmetic at [`AUDIT_BITS`] bits (the stable generic formula, the same
//! reference as [`super::judge`]) and compares with the midpoints, which are exact at
//! that precision: strictly inside proves `y` correct, strictly outside proves it wrong;
//! an enclosure that touches a midpoint (a tie, or a value within `2^-120` of one) is
//! passed to [`super::judge`], which decides it at rising precision or exactly.

use super::catalogue::{FloatType, Formula};
use super::inputs::inputs;
use super::open::{open_inputs, OpenFormula};
use super::reference::{enclosure, judge};
use crate::flow::shipped_with_level;
use crate::scalar::{Ieee, Interval, Level};
use rug::Float;

/// The precision of the audit's first enclosure.
pub const AUDIT_BITS: u32 = 128;

/// The audit of one formula in one type.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundingAudit {
    /// The formula's report name.
    pub name: String,
    /// The type.
    pub ty: FloatType,
    /// The inputs checked (where the formula is defined).
    pub samples: usize,
    /// The inputs whose shipped value is not the correctly rounded one.
    pub misrounded: usize,
    /// The first misrounded inputs `(rho or x, p, shipped, expected)`, at most 10.
    pub examples: Vec<(f64, f64, f64, f64)>,
    /// How many values each [`Level`] decided, in the order of [`Level::ALL`].
    pub levels: [usize; 5],
    /// The inputs that the audit's enclosure alone did not decide (ties and near-ties,
    /// decided by the proved reference at rising precision or exactly).
    pub near_ties: usize,
}

impl RoundingAudit {
    fn empty(name: String, ty: FloatType) -> RoundingAudit {
        RoundingAudit {
            name,
            ty,
            samples: 0,
            misrounded: 0,
            examples: Vec::new(),
            levels: [0; 5],
            near_ties: 0,
        }
    }

    /// The fraction of calls that left the fast path (decided beyond the plain and
    /// double-double levels).
    pub fn slow_fraction(&self) -> f64 {
        let slow: usize = self.levels[2..].iter().sum();
        slow as f64 / self.samples.max(1) as f64
    }

    /// Records one input: the shipped value `y` and its level, checked by the enclosure
    /// at [`AUDIT_BITS`] and, where that touches a midpoint, by `expected` (the proved
    /// correctly rounded value as an `f64`; `None`, undecided, counts as misrounded).
    fn record<F: Ieee>(
        &mut self,
        input: (f64, f64),
        (y, level): (F, Level),
        enclosure: &Interval,
        expected: impl Fn() -> Option<f64>,
    ) {
        self.samples += 1;
        self.levels[Level::ALL
            .iter()
            .position(|&l| l == level)
            .expect("a level")] += 1;
        let correct = match decide_by_enclosure(enclosure, y) {
            Some(verdict) => verdict,
            None => {
                self.near_ties += 1;
                expected().is_some_and(|e| same_value(e, y.to_f64_exact()))
            }
        };
        if !correct {
            self.misrounded += 1;
            if self.examples.len() < 10 {
                let e = expected().unwrap_or(f64::NAN);
                self.examples.push((input.0, input.1, y.to_f64_exact(), e));
            }
        }
    }

    fn merge(&mut self, part: RoundingAudit) {
        self.samples += part.samples;
        self.misrounded += part.misrounded;
        self.near_ties += part.near_ties;
        for (t, l) in self.levels.iter_mut().zip(part.levels) {
            *t += l;
        }
        for e in part.examples {
            if self.examples.len() < 10 {
                self.examples.push(e);
            }
        }
    }
}

/// Equal values, `0 == -0` (the formulas' zeros are exact zeros, whose sign the
/// contract leaves open).
fn same_value(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0)
}

/// `Some(true)` when the enclosure proves `y` correctly rounded, `Some(false)` when it
/// proves it wrong, `None` when it touches a midpoint (or is not valid).
fn decide_by_enclosure<F: Ieee>(iv: &Interval, y: F) -> Option<bool> {
    if !y.is_finite() || !iv.is_valid() {
        return None;
    }
    let (below, above) = midpoints(y);
    if *iv.lo() > below && *iv.hi() < above {
        Some(true)
    } else if *iv.hi() < below || *iv.lo() > above {
        Some(false)
    } else {
        None
    }
}

/// The exact midpoints below and above `y` in `F`, as MPFR floats: `(y + n) / 2` for
/// each neighbour `n`, exact at 128 bits (adjacent numbers of one type: their sum has
/// at most 55 significant bits, subnormals included).
fn midpoints<F: Ieee>(y: F) -> (Float, Float) {
    let v = y.to_f64_exact();
    let (below, above) = if F::MANTISSA_BITS == 24 {
        let y32 = v as f32;
        (y32.next_down() as f64, y32.next_up() as f64)
    } else {
        (v.next_down(), v.next_up())
    };
    let mid = |n: f64| {
        let mut m = Float::with_val(128, v);
        m += n;
        m /= 2;
        m
    };
    (mid(below), mid(above))
}

/// Audits `points` of `formula` in `F` (inputs where it is not defined are skipped).
pub fn audit_points<F: Ieee>(formula: &Formula, points: &[(F, F)]) -> RoundingAudit {
    let mut a = RoundingAudit::empty(formula.name(), FloatType::of::<F>());
    for &(rho, p) in points {
        let (rho64, p64) = (rho.to_f64_exact(), p.to_f64_exact());
        if !formula.is_defined_at(rho64) {
            continue;
        }
        let Ok(shipped) =
            shipped_with_level(formula.quantity, formula.model, formula.calibration, rho, p)
        else {
            continue;
        };
        let iv = enclosure(formula, rho64, p64, AUDIT_BITS);
        a.record((rho64, p64), shipped, &iv, || {
            judge::<F, 0>(formula, rho, p, [], [])
                .ok()
                .map(|v| v.expected)
        });
    }
    a
}

/// Audits `points` `(x, p)` of the open-chain limit formula in `F` (inputs where it is
/// not defined are skipped).
pub fn audit_open_points<F: Ieee>(formula: &OpenFormula, points: &[(F, F)]) -> RoundingAudit {
    let mut a = RoundingAudit::empty(formula.name(), FloatType::of::<F>());
    for &(x, p) in points {
        let (xe, pe) = (x.to_f64_exact(), p.to_f64_exact());
        if !formula.defined_at(xe, pe) {
            continue;
        }
        let Some(shipped) = formula.shipped_with_level(x, p) else {
            continue;
        };
        let lift = |v: f64| Interval::from_f64(AUDIT_BITS, v);
        let Some(iv) = formula.stable(&lift(xe), &lift(pe)) else {
            continue;
        };
        a.record((xe, pe), shipped, &iv, || {
            formula.judge::<F>(x, p).ok().map(|(v, _)| v.expected)
        });
    }
    a
}

/// `points` split over `threads` threads, each part audited by `each`, merged.
fn in_threads<P: Sync>(
    points: &[P],
    threads: usize,
    empty: RoundingAudit,
    each: impl Fn(&[P]) -> RoundingAudit + Sync,
) -> RoundingAudit {
    let threads = threads.max(1).min(points.len().max(1));
    let chunk = points.len().div_ceil(threads).max(1);
    let each = &each;
    let parts: Vec<RoundingAudit> = std::thread::scope(|scope| {
        let handles: Vec<_> = points
            .chunks(chunk)
            .map(|part| scope.spawn(move || each(part)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("audit thread"))
            .collect()
    });
    let mut total = empty;
    for part in parts {
        total.merge(part);
    }
    total
}

/// Audits `formula` in `F` at the accuracy inputs ([`inputs`]: the adversarial points
/// and `random` seeded random ones), on `threads` threads.
pub fn audit<F: Ieee>(
    formula: &Formula,
    random: usize,
    seed: u64,
    threads: usize,
) -> RoundingAudit {
    let points = inputs::<F>(formula, random, seed);
    let empty = RoundingAudit::empty(formula.name(), FloatType::of::<F>());
    in_threads(&points, threads, empty, |part| audit_points(formula, part))
}

/// Audits the open-chain formula in `F` at the inputs of `accuracy --open`
/// ([`open_inputs`]: `random` random values of `p`, several rates each, and the
/// adversarial ones), on `threads` threads.
pub fn audit_open<F: Ieee>(
    formula: &OpenFormula,
    random: usize,
    seed: u64,
    threads: usize,
) -> RoundingAudit {
    let points = open_inputs::<F>(formula, random, seed);
    let empty = RoundingAudit::empty(formula.name(), FloatType::of::<F>());
    in_threads(&points, threads, empty, |part| {
        audit_open_points(formula, part)
    })
}

/// Every audit of the report: each ring formula ([`Formula::all`]) and each open-chain
/// formula ([`OpenFormula::all`]) in `f64` and `f32`, with `samples` inputs or more per
/// formula and type (the open rate formulas draw `samples / 8` values of `p`, with about
/// 8 rates each), on `threads` threads.
pub fn audit_all(samples: usize, seed: u64, threads: usize) -> Vec<RoundingAudit> {
    let mut out = Vec::new();
    for f in Formula::all() {
        out.push(audit::<f64>(&f, samples, seed, threads));
        out.push(audit::<f32>(&f, samples, seed, threads));
    }
    for f in OpenFormula::all() {
        let n = if f.quantity.takes_rate() {
            samples.div_ceil(8)
        } else {
            samples
        };
        out.push(audit_open::<f64>(&f, n, seed, threads));
        out.push(audit_open::<f32>(&f, n, seed, threads));
    }
    out
}

/// The Markdown report of the audits (docs/rounding.md), generated by `command`.
pub fn rounding_markdown(audits: &[RoundingAudit], command: &str) -> String {
    let total: usize = audits.iter().map(|a| a.samples).sum();
    let wrong: usize = audits.iter().map(|a| a.misrounded).sum();
    let fewest = audits.iter().map(|a| a.samples).min().unwrap_or(0);
    let mut s = String::from("# Correct rounding of the shipped f32/f64 formulas\n\n");
    s.push_str(&format!(
        "Generated by `{command}`; do not edit by hand.\n\n"
    ));
    if wrong == 0 {
        s.push_str(&format!(
            "**Correctly rounded in all {total} cases** ({} formula and type pairs, at least \
{fewest} inputs each).\n\n",
            audits.len()
        ));
    } else {
        s.push_str(&format!(
            "**{wrong} of {total} values are NOT correctly rounded** (see the examples).\n\n"
        ));
    }
    s.push_str(
        "Each shipped value (`asep_oracle::flow::shipped`, `open::phase::limit_rounded`, \
`critical_rate_rounded`) is checked against the proved reference: the stable formula in MPFR \
interval arithmetic at 128 bits must lie strictly between the exact midpoints to the value's \
neighbours in its type; where the enclosure touches a midpoint (a tie or a near-tie), the \
reference of `docs/accuracy.md` decides at rising precision or exactly, ties to even \
(`src/accuracy/rounding.rs`). Inputs: the adversarial and seeded random inputs of \
`docs/accuracy.md` and `docs/accuracy-open.md`. The level columns say which level of \
`asep_oracle::scalar::rounding` decided each value: the plain `f64` ball (f32 only), the \
double-double ball (the fast paths), an MPFR interval, the exact rational, or the faithful \
last resort (never used with `mpfr`). *Left fast path* is the fraction decided by MPFR or \
exactly: on these inputs mostly inputs or intermediate products below the balls' ranges \
(2^-900 for the double-double ball, 2^-960 for the plain ball), which the log-uniform \
sampling draws on purpose, then cancellations in the stable forms that a ball's radius \
exposes, near-ties and exact ties (docs/benchmarks.md counts them for three formulas).\n\n",
    );
    for ty in FloatType::ALL {
        s.push_str(&format!("## {ty}\n\n"));
        let levels: Vec<&str> = Level::ALL.iter().map(|l| l.name()).collect();
        s.push_str(&format!(
            "| formula | inputs | misrounded | {} | left fast path |\n|{}\n",
            levels.join(" | "),
            "---|".repeat(levels.len() + 4)
        ));
        for a in audits.iter().filter(|a| a.ty == ty) {
            let l = a.levels;
            s.push_str(&format!(
                "| `{}` | {} | {} | {} | {} | {} | {} | {} | {:.2e} |\n",
                a.name,
                a.samples,
                a.misrounded,
                l[0],
                l[1],
                l[2],
                l[3],
                l[4],
                a.slow_fraction()
            ));
        }
        s.push('\n');
    }
    let bad: Vec<&RoundingAudit> = audits.iter().filter(|a| a.misrounded > 0).collect();
    if !bad.is_empty() {
        s.push_str("## Misrounded examples\n\n| formula | type | rho or x | p | shipped | expected |\n|---|---|---|---|---|---|\n");
        for a in bad {
            for &(x, p, y, e) in &a.examples {
                s.push_str(&format!(
                    "| `{}` | {} | {} | {} | {} | {} |\n",
                    a.name,
                    a.ty,
                    crate::format::hex_float(x),
                    crate::format::hex_float(p),
                    crate::format::hex_float(y),
                    crate::format::hex_float(e)
                ));
            }
        }
    }
    s
}
