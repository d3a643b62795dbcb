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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Calibration, Model, Quantity};

    fn point(v: f64) -> Interval {
        Interval::from_f64(AUDIT_BITS, v)
    }

    /// `[a, b]` at the audit's precision, `a` and `b` given as `f64` sums `a0 + a1`.
    fn range(a: (f64, f64), b: (f64, f64)) -> Interval {
        let end = |(x, y): (f64, f64)| {
            let mut f = Float::with_val(AUDIT_BITS, x);
            f += y;
            f
        };
        Interval::new(end(a), end(b)).unwrap()
    }

    #[test]
    fn the_midpoints_are_halfway_to_each_neighbour_in_the_values_type() {
        let f = |x: f64| Float::with_val(AUDIT_BITS, x);
        let pair = |(a, b): (Float, Float)| (a.to_f64(), b.to_f64());
        // 1 has the gap 2^-53 below and 2^-52 above in f64, 2^-24 and 2^-23 in f32.
        assert_eq!(
            pair(midpoints(1.0f64)),
            (1.0 - 2f64.powi(-54), 1.0 + 2f64.powi(-53))
        );
        assert_eq!(
            pair(midpoints(1.0f32)),
            (1.0 - 2f64.powi(-25), 1.0 + 2f64.powi(-24))
        );
        // The least subnormals: the midpoints 2^-1075 and 3 2^-1075 are not f64s, but
        // exact at 128 bits; and about 0, symmetric.
        let tiny = f64::from_bits(1);
        let (below, above) = midpoints(tiny);
        assert_eq!((below, above), (f(tiny) / 2, f(tiny) * 3 / 2));
        let (below, above) = midpoints(f32::from_bits(1));
        let t32 = f64::from(f32::from_bits(1));
        assert_eq!((below, above), (f(t32) / 2, f(t32) * 3 / 2));
        assert_eq!(midpoints(0.0f64), (-f(tiny) / 2, f(tiny) / 2));
    }

    #[test]
    fn an_enclosure_proves_a_value_right_wrong_or_decides_nothing() {
        let up = 1.0f64.next_up();
        let eps = 2f64.powi(-60);
        // Strictly inside 1's midpoints: proved right; around its neighbour: wrong.
        assert_eq!(
            decide_by_enclosure(&range((1.0, -eps), (1.0, eps)), 1.0),
            Some(true)
        );
        assert_eq!(decide_by_enclosure(&point(up), 1.0), Some(false));
        assert_eq!(decide_by_enclosure(&point(1.0), up), Some(false));
        // Below 1's lower midpoint too (1 - 2^-54 - 2^-60 rounds to 1 - 2^-53).
        let low = range(
            (1.0, -2f64.powi(-54) - 2.0 * eps),
            (1.0, -2f64.powi(-54) - eps),
        );
        assert_eq!(decide_by_enclosure(&low, 1.0), Some(false));
        // On a midpoint (an exact tie), or across one: nothing.
        let tie = 2f64.powi(-53);
        assert_eq!(
            decide_by_enclosure(&range((1.0, tie), (1.0, tie)), 1.0),
            None
        );
        assert_eq!(
            decide_by_enclosure(&range((1.0, tie), (1.0, tie)), up),
            None
        );
        assert_eq!(
            decide_by_enclosure(&range((1.0, 0.0), (1.0, 2.0 * tie)), 1.0),
            None
        );
        assert_eq!(
            decide_by_enclosure(&range((1.0, -tie), (1.0, 0.0)), 1.0),
            None
        );
        // A non-finite value or an enclosure with a NaN end: nothing.
        assert_eq!(decide_by_enclosure(&point(1.0), f64::INFINITY), None);
        assert_eq!(decide_by_enclosure(&point(f64::NAN), 1.0), None);
        // f32 midpoints for an f32 value: 1 + 2^-30 is inside f32's, 1 + 2^-23 is not.
        assert_eq!(
            decide_by_enclosure(&point(1.0 + 2f64.powi(-30)), 1.0f32),
            Some(true)
        );
        assert_eq!(
            decide_by_enclosure(&point(1.0 + 2f64.powi(-23)), 1.0f32),
            Some(false)
        );
    }

    #[test]
    fn values_are_the_same_when_equal_with_either_zero() {
        assert!(same_value(0.0, -0.0) && same_value(-0.0, 0.0) && same_value(0.5, 0.5));
        assert!(!same_value(0.0, 0.5) && !same_value(0.5, 0.0) && !same_value(-0.0, 1.0));
        assert!(!same_value(0.5, 0.5f64.next_up()));
    }

    #[test]
    fn a_wrong_value_is_counted_with_its_example_and_a_tie_goes_to_the_reference() {
        let mut a = RoundingAudit::empty("t".into(), FloatType::F64);
        let up = 1.0f64.next_up();
        let tie = range((1.0, 2f64.powi(-53)), (1.0, 2f64.powi(-53)));
        // Proved right by the enclosure: the reference is not asked.
        a.record((0.5, 0.25), (1.0, Level::DoubleDouble), &point(1.0), || {
            panic!("not needed")
        });
        // Proved wrong: counted, with the reference's value in the example.
        a.record((0.5, 0.75), (up, Level::Mpfr), &point(1.0), || Some(1.0));
        // A tie: the reference decides (1 is even), both ways; undecided is wrong.
        a.record((0.125, 0.5), (1.0, Level::Exact), &tie, || Some(1.0));
        a.record((0.25, 0.5), (up, Level::Exact), &tie, || Some(1.0));
        a.record((0.375, 0.5), (1.0, Level::Faithful), &tie, || None);
        assert_eq!((a.samples, a.misrounded, a.near_ties), (5, 3, 3));
        assert_eq!(a.levels, [0, 1, 1, 2, 1]);
        // (The third example's expected value is NaN: undecided.)
        assert_eq!(
            a.examples[..2],
            [(0.5, 0.75, up, 1.0), (0.25, 0.5, up, 1.0)]
        );
        assert_eq!(a.examples.len(), 3);
        assert_eq!(a.examples[2].0..a.examples[2].2, 0.375..1.0);
        assert!(a.examples[2].3.is_nan());
        // Left the fast path: MPFR, exact and faithful, 4 of 5.
        assert_eq!(a.slow_fraction(), 0.8);
        // At most 10 examples are kept, also across a merge.
        let mut b = a.clone();
        for _ in 0..12 {
            b.record((0.5, 0.5), (up, Level::Plain), &point(1.0), || Some(1.0));
        }
        assert_eq!((b.misrounded, b.examples.len(), b.levels[0]), (15, 10, 12));
        let mut c = a.clone();
        c.merge(b.clone());
        assert_eq!(
            (c.samples, c.misrounded, c.near_ties, c.levels),
            (22, 18, 6, [12, 2, 2, 4, 2])
        );
        assert_eq!(c.examples.len(), 10);
        assert_eq!(c.examples[..2], a.examples[..2]);
        // a's three, then b's first seven: a's three again and four of the new ones.
        assert_eq!(c.examples[3], (0.5, 0.75, up, 1.0));
        assert_eq!(c.examples[6..], [(0.5, 0.5, up, 1.0); 4]);
    }

    #[test]
    fn the_audit_is_the_same_on_any_number_of_threads_and_skips_undefined_inputs() {
        let flow = Formula::new(Quantity::FlowCal, Model::Parallel, Calibration::Linear);
        let one = audit::<f64>(&flow, 40, 7, 1);
        assert!(one.samples >= 40 && one.misrounded == 0, "{one:?}");
        assert_eq!(one.levels.iter().sum::<usize>(), one.samples);
        for threads in [2, 3, 1000] {
            assert_eq!(
                audit::<f64>(&flow, 40, 7, threads),
                one,
                "{threads} threads"
            );
        }
        // rho_rw of `max` is not defined at rho_ca = 1: skipped, not counted.
        let rw = Formula::new(Quantity::RhoRw, Model::RandomSequential, Calibration::Max);
        let a = audit_points::<f32>(&rw, &[(0.5, 0.5), (1.0, 0.5), (0.25, 0.5)]);
        assert_eq!((a.samples, a.misrounded, a.ty), (2, 0, FloatType::F32));
        assert_eq!(audit_points::<f64>(&rw, &[]).samples, 0);
    }

    #[test]
    fn the_open_audit_skips_rates_outside_the_low_density_phase() {
        // Parallel at p = 3/4: alpha_c = 1/2. The rates 1/8 and 1/4 are audited, 1/2 and
        // 3/4 (not low density) and p = 0 (out of range) are not.
        let f = OpenFormula {
            rule: crate::models::open_law::OpenRule::Parallel,
            quantity: super::super::open::OpenQuantity::LowDensityCurrent,
        };
        let a = audit_open_points::<f64>(
            &f,
            &[
                (0.125, 0.75),
                (0.5, 0.75),
                (0.25, 0.75),
                (0.75, 0.75),
                (0.25, 0.0),
            ],
        );
        assert_eq!((a.samples, a.misrounded), (2, 0));
        assert_eq!(a.name, "open/parallel/current_ld");
    }

    #[test]
    fn the_full_audit_covers_every_formula_in_both_types() {
        let all = audit_all(1, 3, 2);
        let want = 2 * (Formula::all().len() + OpenFormula::all().len());
        assert_eq!(all.len(), want);
        assert_eq!((all[0].ty, all[1].ty), (FloatType::F64, FloatType::F32));
        assert_eq!(all[0].name, Formula::all()[0].name());
        assert_eq!(
            all[want - 1].name,
            OpenFormula::all().last().unwrap().name()
        );
        assert!(all.iter().all(|a| a.samples > 0 && a.misrounded == 0));
    }

    #[test]
    fn the_report_says_all_correct_only_when_no_value_is_misrounded() {
        let mut good = RoundingAudit::empty("parallel/flow".into(), FloatType::F64);
        good.samples = 7;
        good.levels = [0, 6, 1, 0, 0];
        let mut bad = RoundingAudit::empty("rho_ca".into(), FloatType::F32);
        bad.samples = 5;
        bad.misrounded = 1;
        bad.levels = [5, 0, 0, 0, 0];
        bad.examples.push((0.5, 0.25, 1.0, 0.75));
        let ok = rounding_markdown(&[good.clone()], "cmd");
        assert!(ok.contains("Generated by `cmd`"), "{ok}");
        assert!(
            ok.contains("**Correctly rounded in all 7 cases** (1 formula and type pairs, at least 7 inputs each)"),
            "{ok}"
        );
        assert!(
            ok.contains("| `parallel/flow` | 7 | 0 | 0 | 6 | 1 | 0 | 0 | 1.43e-1 |"),
            "{ok}"
        );
        assert!(!ok.contains("Misrounded examples"), "{ok}");
        let no = rounding_markdown(&[good, bad], "cmd");
        assert!(
            no.contains("**1 of 12 values are NOT correctly rounded**"),
            "{no}"
        );
        assert!(!no.contains("Correctly rounded in all"), "{no}");
        assert!(
            no.contains("| `rho_ca` | 5 | 1 | 5 | 0 | 0 | 0 | 0 | 0.00e0 |"),
            "{no}"
        );
        assert!(
            no.contains("| `rho_ca` | f32 | 0x1p-1 | 0x1p-2 | 0x1p+0 | 0x1.8p-1 |"),
            "{no}"
        );
        // The f32 row sits under the f32 heading, after the f64 one.
        assert!(no.find("## f64").unwrap() < no.find("`parallel/flow` | 7").unwrap());
        assert!(no.find("## f32").unwrap() < no.find("`rho_ca` | 5").unwrap());
    }
}
