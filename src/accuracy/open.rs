//! The open-chain limit formulas in the accuracy report (DESIGN.md 2.8 and 3; issue 14
//! item 3): `alpha_c(p)`, the maximal current, the low-density current and bulk density
//! at entry rate `x = alpha`, the high-density bulk density at exit rate `x = beta`, and
//! the coexistence bulk density at `alpha = beta = x` (the `alpha = beta` line),
//! for every rule with a limit law, each in three forms against the proved reference
//! ([`super::judge_with`]: the stable generic formula in MPFR intervals, or the exact
//! rational).
//!
//! # Forms and where they cancel
//! - **naive**: as the formulas are usually written: `alpha_c = 1 - sqrt(1 - p)` and the
//!   parallel MC current `(1 - sqrt(1 - p)) / 2`, the ordered MC current
//!   `(1 - s)/(1 + s)` (all cancel as `p -> 0`); the parallel LD bulk density as the
//!   root of the ring law below 1/2, `(1 - sqrt(1 - 4 J (1 - J) / p)) / 2` (cancels as
//!   `alpha -> 0`, and its square root's argument cancels as `alpha -> alpha_c`, where
//!   the two roots meet); the ordered LD current from the ring law at `rho = alpha/p`,
//!   `p rho (1 - rho) / (1 - p rho)`; the HD density as `1 - (hole density)`; elsewhere
//!   (the random-sequential currents, the other LD densities) the textbook form is the
//!   room's own, and naive equals stable.
//! - **stable**: the rule's room formulas ([`crate::models::open_law::OpenLaw`]:
//!   `alpha_c = p / (1 + s)`, ...) in plain `f32`/`f64`.
//! - **shipped**: [`crate::open::phase::limit_rounded`] and
//!   [`crate::open::phase::critical_rate_rounded`]: the stable form's exact value,
//!   correctly rounded ([`crate::scalar::rounding`]).
//!
//! # Inputs
//! `p` uniform in (0, 1], log-uniform towards 0 and towards 1, plus `p` in
//! {1, 1/2, 3/4, 2^-30, 1 - 2^-30}; `x` uniform in `(0, alpha_c(p))` and log-uniform
//! towards 0, plus `x` a few ulps below `alpha_c(p)` (the `alpha -> alpha_c` edge,
//! computed in MPFR and rounded down) and `x = p/4`. The LD/HD formulas are only
//! defined for `x < alpha_c(p)`: inputs at or beyond it (decided exactly) are skipped.

use super::catalogue::Form;
use super::inputs::{draw, unit};
use super::reference::{judge_with, Verdict};
use super::tolerance::open_tolerance;
use crate::models::open_law::{OpenRule, Phase};
use crate::open::phase::{critical_rate_rounded, critical_rate_with_level, limit_value_with_level};
use crate::scalar::{Exact, Ieee, Interval, Level, Real};
use rug::Rational;

/// One open-chain limit quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OpenQuantity {
    /// `alpha_c(p)`.
    CriticalRate,
    /// The MC current `J_MC(p)`.
    MaximalCurrent,
    /// The LD current `J_LD(alpha, p)`.
    LowDensityCurrent,
    /// The LD bulk density `rho_LD(alpha, p)`.
    LowDensityBulk,
    /// The HD bulk density `rho_HD(beta, p)`.
    HighDensityBulk,
    /// The coexistence bulk density at `alpha = beta = x`, `(rho_LD(x) + rho_HD(x)) / 2`.
    CoexistenceBulk,
}

impl OpenQuantity {
    /// Every quantity, in report order.
    pub const ALL: [OpenQuantity; 6] = [
        OpenQuantity::CriticalRate,
        OpenQuantity::MaximalCurrent,
        OpenQuantity::LowDensityCurrent,
        OpenQuantity::LowDensityBulk,
        OpenQuantity::HighDensityBulk,
        OpenQuantity::CoexistenceBulk,
    ];
    /// The report name.
    pub fn name(self) -> &'static str {
        match self {
            OpenQuantity::CriticalRate => "alpha_c",
            OpenQuantity::MaximalCurrent => "current_mc",
            OpenQuantity::LowDensityCurrent => "current_ld",
            OpenQuantity::LowDensityBulk => "bulk_ld",
            OpenQuantity::HighDensityBulk => "bulk_hd",
            OpenQuantity::CoexistenceBulk => "bulk_coexistence",
        }
    }
    /// `true` when the quantity depends on the rate `x` as well as `p`.
    pub fn takes_rate(self) -> bool {
        !matches!(
            self,
            OpenQuantity::CriticalRate | OpenQuantity::MaximalCurrent
        )
    }
}

/// One open-chain formula: a rule (with a limit law) and a quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OpenFormula {
    /// The rule.
    pub rule: OpenRule,
    /// The quantity.
    pub quantity: OpenQuantity,
}

impl OpenFormula {
    /// Every formula: each rule with a limit law except rule-184 (the parallel law at
    /// `p = 1`, measured there), each quantity.
    pub fn all() -> Vec<OpenFormula> {
        let mut out = Vec::new();
        for &rule in OpenRule::ALL {
            if !rule.has_limit() || rule == OpenRule::Rule184 {
                continue;
            }
            for quantity in OpenQuantity::ALL {
                out.push(OpenFormula { rule, quantity });
            }
        }
        out
    }

    /// The report name: `open/parallel/alpha_c`.
    pub fn name(&self) -> String {
        format!("open/{}/{}", self.rule.cli_name(), self.quantity.name())
    }

    /// The stable generic formula (the room's) at rate `x` and `p`; `None` outside the
    /// rule's limit law.
    pub fn stable<T: Real>(&self, x: &T, p: &T) -> Option<T> {
        let one = p.one_like();
        Some(match self.quantity {
            OpenQuantity::CriticalRate => self.rule.critical_rate(p)?,
            OpenQuantity::MaximalCurrent => {
                self.rule
                    .limit_in(Phase::MaximalCurrent, &one, &one, p)?
                    .current
            }
            OpenQuantity::LowDensityCurrent => {
                self.rule.limit_in(Phase::LowDensity, x, &one, p)?.current
            }
            OpenQuantity::LowDensityBulk => {
                self.rule.limit_in(Phase::LowDensity, x, &one, p)?.bulk.r
            }
            OpenQuantity::HighDensityBulk => {
                self.rule.limit_in(Phase::HighDensity, &one, x, p)?.bulk.r
            }
            OpenQuantity::CoexistenceBulk => {
                self.rule.limit_in(Phase::Coexistence, x, x, p)?.bulk.r
            }
        })
    }

    /// The naive form (module docs) at rate `x` and `p`.
    pub fn naive<T: Real>(&self, x: &T, p: &T) -> Option<T> {
        use OpenRule::*;
        let one = p.one_like();
        let two = p.int(2);
        let s = (one.clone() - p).sqrt();
        let ordered_ld = |x: &T| {
            // The ring law p rho (1 - rho) / (1 - p rho) at rho = x / p.
            let rho = x.clone() / p;
            p.clone() * &rho * &(one.clone() - &rho) / &(one.clone() - &(p.clone() * &rho))
        };
        Some(match (self.quantity, self.rule) {
            (OpenQuantity::CriticalRate, RandomSequential) => p.clone() / &two,
            (OpenQuantity::CriticalRate, _) => one.clone() - &s,
            (OpenQuantity::MaximalCurrent, RandomSequential) => p.clone() / &p.int(4),
            (OpenQuantity::MaximalCurrent, Parallel) => (one.clone() - &s) / &two,
            (OpenQuantity::MaximalCurrent, _) => (one.clone() - &s) / &(one.clone() + &s),
            (OpenQuantity::LowDensityCurrent, RandomSequential) => {
                x.clone() * &(one.clone() - &(x.clone() / p))
            }
            (OpenQuantity::LowDensityCurrent, Parallel) => {
                x.clone() * &(p.clone() - x) / &(p.clone() - &x.clone().square())
            }
            (OpenQuantity::LowDensityCurrent, _) => ordered_ld(x),
            (OpenQuantity::LowDensityBulk, Parallel) => {
                // The root below 1/2 of rho (1 - rho) = J (1 - J) / p.
                let j = x.clone() * &(p.clone() - x) / &(p.clone() - &x.clone().square());
                let disc = one.clone() - &(p.int(4) * &j * &(one.clone() - &j) / p);
                (one.clone() - &disc.sqrt()) / &two
            }
            // The textbook LD bulk densities of the other rules are the rooms' own.
            (OpenQuantity::LowDensityBulk, _) => self.stable(x, p)?,
            // The coexistence bulk as the mean of the two densities, each as above.
            (OpenQuantity::CoexistenceBulk, _) => {
                let ld = self.rule.limit_in(Phase::LowDensity, x, &one, p)?.bulk.r;
                let hd = one.clone() - &self.rule.limit_in(Phase::HighDensity, &one, x, p)?.bulk.h;
                (ld + &hd) / &two
            }
            // The HD density as the complement of its hole density.
            (OpenQuantity::HighDensityBulk, _) => {
                one.clone() - &self.rule.limit_in(Phase::HighDensity, &one, x, p)?.bulk.h
            }
        })
    }

    /// The shipped value in `F` ([`limit_rounded`](crate::open::phase::limit_rounded), [`critical_rate_rounded`]).
    pub fn shipped<F: Ieee>(&self, x: F, p: F) -> Option<F> {
        self.shipped_with_level(x, p).map(|(v, _)| v)
    }

    /// The shipped value in `F` and the level of [`crate::scalar::rounding`] that
    /// decided it: one value of [`limit_rounded`](crate::open::phase::limit_rounded), or [`critical_rate_rounded`].
    pub fn shipped_with_level<F: Ieee>(&self, x: F, p: F) -> Option<(F, Level)> {
        let one = p.one_like();
        let (phase, field, alpha, beta) = match self.quantity {
            OpenQuantity::CriticalRate => return critical_rate_with_level(self.rule, p),
            OpenQuantity::MaximalCurrent => (Phase::MaximalCurrent, 0, one, one),
            OpenQuantity::LowDensityCurrent => (Phase::LowDensity, 0, x, one),
            OpenQuantity::LowDensityBulk => (Phase::LowDensity, 1, x, one),
            OpenQuantity::HighDensityBulk => (Phase::HighDensity, 1, one, x),
            OpenQuantity::CoexistenceBulk => (Phase::Coexistence, 1, x, x),
        };
        limit_value_with_level(self.rule, phase, field, alpha, beta, p)
    }

    /// `true` where the formula is defined at the exact inputs: `0 < p <= 1`, and for the
    /// LD/HD quantities `0 < x` with `x < alpha_c(p)` (decided exactly).
    pub fn defined_at(&self, x: f64, p: f64) -> bool {
        if !(p > 0.0 && p <= 1.0) {
            return false;
        }
        if !self.quantity.takes_rate() {
            return true;
        }
        if x.is_nan() || x <= 0.0 {
            return false;
        }
        let e = |v: f64| Exact::new(Rational::from_f64(v).expect("finite"));
        // LD at (x, beta = 1) holds exactly when x < alpha_c(p) (and x < 1).
        self.rule.ring_rule().check_p(p).is_ok()
            && self.rule.phase(&e(x), &e(1.0), &e(p)) == Some(Phase::LowDensity)
    }

    /// The proved verdict on the three forms at `(x, p)` in `F`.
    ///
    /// # Errors
    /// As [`judge_with`].
    pub fn judge<F: Ieee>(&self, x: F, p: F) -> Result<(Verdict<3>, [F; 3]), crate::Error> {
        let nan = <F as num_traits::Float>::nan();
        let computed = [
            self.naive(&x, &p).unwrap_or(nan),
            self.stable(&x, &p).unwrap_or(nan),
            self.shipped(x, p).unwrap_or(nan),
        ];
        let (xe, pe) = (x.to_f64_exact(), p.to_f64_exact());
        let v = judge_with::<F, 3>(
            &|bits| {
                let iv = |v: f64| Interval::from_f64(bits, v);
                self.stable(&iv(xe), &iv(pe))
                    .expect("defined: checked by the caller")
            },
            &|| {
                let e = |v: f64| Exact::new(Rational::from_f64(v).expect("finite"));
                self.stable(&e(xe), &e(pe)).expect("defined")
            },
            computed,
            Form::ALL.map(open_tolerance),
        )?;
        Ok((v, computed))
    }
}

/// The measured errors of one formula in one type: `(max, rms)` in ulps per form
/// (naive, stable, shipped), the inputs, and the worst input of each form.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenMeasurement {
    /// The formula.
    pub formula: OpenFormula,
    /// `f64` or `f32`.
    pub ty: super::FloatType,
    /// The inputs judged.
    pub samples: usize,
    /// The largest error per form (infinite for a NaN or a wrong infinity).
    pub max_ulp: [f64; 3],
    /// The root mean square error per form.
    pub rms_ulp: [f64; 3],
    /// The `(x, p)` of each form's largest error.
    pub worst: [(f64, f64); 3],
}

/// The inputs of `formula` (module docs): `n` random pairs from the PCG stream of `seed`
/// plus the adversarial ones, each defined at the exact inputs.
pub fn open_inputs<F: Ieee>(formula: &OpenFormula, n: usize, seed: u64) -> Vec<(F, F)> {
    use rand::SeedableRng;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let from = |v: f64| super::inputs::to_type::<F>(v);
    let mut ps: Vec<f64> = vec![1.0, 0.5, 0.75, 2f64.powi(-30), 1.0 - 2f64.powi(-30)];
    let mut out = Vec::new();
    let rate_points = |p: f64, out: &mut Vec<(F, F)>, rng: &mut rand_pcg::Pcg64| {
        let pf = from(p);
        let pe = pf.to_f64_exact();
        // alpha_c(p) in f64 from the shipped path (correctly rounded); step below it.
        let ac = critical_rate_rounded(formula.rule, pe).unwrap_or(0.0);
        let mut xs = vec![pe / 4.0, ac * 0.5];
        let mut below = from(ac);
        for _ in 0..4 {
            below = super::inputs::step(below, false);
            xs.push(below.to_f64_exact());
        }
        xs.push(ac * unit(rng));
        xs.push(ac * (-unit(rng) * 60.0).exp2());
        for x in xs {
            let xf = from(x);
            if formula.defined_at(xf.to_f64_exact(), pe) {
                out.push((xf, pf));
            }
        }
    };
    for _ in 0..n {
        // Uniform, log-uniform towards 0 (to 2^-60) or towards 1; p = 0 is redrawn.
        let mut p = 0.0;
        while p == 0.0 {
            p = draw(&mut rng, 60.0, 52.0);
        }
        ps.push(p);
    }
    for &p in &ps {
        if !formula.quantity.takes_rate() {
            let pf = from(p);
            if formula.defined_at(0.0, pf.to_f64_exact()) {
                out.push((pf.zero_like(), pf));
            }
            continue;
        }
        rate_points(p, &mut out, &mut rng);
    }
    out
}

/// Measures `formula` in `F` over `points` (each must be defined).
///
/// # Errors
/// As [`judge_with`] (an input the reference does not decide).
pub fn measure_open<F: Ieee>(
    formula: &OpenFormula,
    points: &[(F, F)],
) -> Result<OpenMeasurement, crate::Error> {
    let mut max = [0.0f64; 3];
    let mut sq = [0.0f64; 3];
    let mut worst = [(f64::NAN, f64::NAN); 3];
    for &(x, p) in points {
        let (v, _) = formula.judge(x, p)?;
        for k in 0..3 {
            // An infinite error (NaN or a wrong infinity) is the largest.
            let e = v.errors[k];
            if worst[k].0.is_nan() || e > max[k] {
                max[k] = e;
                worst[k] = (x.to_f64_exact(), p.to_f64_exact());
            }
            sq[k] += e * e;
        }
    }
    let n = points.len().max(1) as f64;
    Ok(OpenMeasurement {
        formula: *formula,
        ty: super::FloatType::of::<F>(),
        samples: points.len(),
        max_ulp: max,
        rms_ulp: sq.map(|s| (s / n).sqrt()),
        worst,
    })
}

/// The Markdown table of `measurements` (one row per formula and type).
pub fn open_markdown(measurements: &[OpenMeasurement], samples: usize, seed: u64) -> String {
    // As [`super::format_ulp`], with proved bounds below 1e-3 ulp in scientific notation
    // (an exact value such as 1/2 is enclosed, not hit: its bound is tiny, not 0).
    let format_ulp = |x: f64| {
        if x > 0.0 && x < 1e-3 {
            format!("{x:.1e}")
        } else {
            super::format_ulp(x)
        }
    };
    let mut s = String::new();
    s.push_str("# Accuracy of the open-chain limit formulas\n\n");
    s.push_str(&format!(
        "Generated by `cargo run --release -- accuracy --open --samples {samples} --seed {seed} --format md > docs/accuracy-open.md`; do not edit by hand.\n\n"
    ));
    s.push_str("Error in ulps of the correctly rounded result against the proved reference (the room's stable formula in MPFR intervals from 160 bits up, or the exact rational), as in `docs/accuracy.md`. Forms (`src/accuracy/open.rs`): **naive** as the formulas are usually written (`alpha_c = 1 - sqrt(1-p)`, MC currents through `1 - sqrt(1-p)`, the parallel LD bulk as the root of the ring law, the ordered LD current from the ring law at `rho = alpha/p`, HD densities as the complement of the hole density, the coexistence density (alpha = beta) as the mean of those; elsewhere the textbook form is the room's own); **stable** the room's formula in plain f32/f64; **shipped** `open::phase::limit_rounded` / `critical_rate_rounded` (the stable form's exact value correctly rounded, `asep_oracle::scalar::rounding`; promised correctly rounded, so at most 0.5 ulp, `accuracy::open_tolerance`, asserted value by value in `tests/accuracy_open.rs` and audited on 10^6 inputs in `docs/rounding.md`). The rate `x` (alpha for LD, beta for HD) is drawn in `(0, alpha_c(p))`, uniformly, log-uniformly towards 0, and a few ulps below `alpha_c(p)`; `p` uniformly and log-uniformly towards 0 and 1, with 1, 1/2, 3/4, 2^-30, 1 - 2^-30.\n\n");
    for ty in super::FloatType::ALL {
        s.push_str(&format!(
            "## {ty}\n\n| formula | samples | naive | stable | shipped | shipped worst (x, p) |\n|---|---|---|---|---|---|\n"
        ));
        for m in measurements.iter().filter(|m| m.ty == ty) {
            s.push_str(&format!(
                "| `{}` | {} | Max = {} ulp (RMS = {} ulp) | Max = {} ulp (RMS = {} ulp) | Max = {} ulp (RMS = {} ulp) | ({:e}, {:e}) |\n",
                m.formula.name(),
                m.samples,
                format_ulp(m.max_ulp[0]),
                format_ulp(m.rms_ulp[0]),
                format_ulp(m.max_ulp[1]),
                format_ulp(m.rms_ulp[1]),
                format_ulp(m.max_ulp[2]),
                format_ulp(m.rms_ulp[2]),
                m.worst[2].0,
                m.worst[2].1,
            ));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use rug::Float;

    fn q(n: i64, d: i64) -> Exact {
        Exact::new(Rational::from((n, d)))
    }

    /// `(x, p)` where `sqrt(1 - p)` is rational and `x` is below every rule's `alpha_c(p)`
    /// (`p / 2` for random-sequential, `1 - sqrt(1 - p)` otherwise), so every form is a
    /// rational function of rationals and exact.
    const POINTS: [((i64, i64), (i64, i64)); 3] =
        [((1, 8), (3, 4)), ((1, 4), (3, 4)), ((1, 9), (8, 9))];

    #[test]
    fn the_formulas_are_named_for_the_report_and_know_which_take_a_rate() {
        let names: Vec<String> = OpenFormula::all().iter().map(OpenFormula::name).collect();
        // Five rules have a limit law besides rule-184 (random-sequential, parallel, both
        // ordered sequential updates, sublattice-parallel), each with every quantity.
        assert_eq!(names.len(), 5 * OpenQuantity::ALL.len(), "{names:?}");
        assert_eq!(
            names[6..8],
            ["open/parallel/alpha_c", "open/parallel/current_mc"]
        );
        assert!(
            names.contains(&"open/parallel/alpha_c".to_string()),
            "{names:?}"
        );
        assert!(
            !names.iter().any(|n| n.starts_with("open/rule-184/")),
            "{names:?}"
        );
        let quantities: Vec<(&str, bool)> = OpenQuantity::ALL
            .iter()
            .map(|q| (q.name(), q.takes_rate()))
            .collect();
        assert_eq!(
            quantities,
            [
                ("alpha_c", false),
                ("current_mc", false),
                ("current_ld", true),
                ("bulk_ld", true),
                ("bulk_hd", true),
                ("bulk_coexistence", true),
            ]
        );
    }

    #[test]
    fn the_naive_forms_are_the_stable_ones_rewritten_and_shipped_rounds_them() {
        // In exact arithmetic the naive forms equal the rooms' stable ones (the module
        // docs: only their rounding differs), and where the inputs are exact f64 and f32
        // values the shipped ones are the stable exact value rounded to nearest, each
        // type straight from the exact value (53 and 24 bits, no double rounding).
        for f in OpenFormula::all() {
            for ((xn, xd), (pn, pd)) in POINTS {
                let (x, p) = (q(xn, xd), q(pn, pd));
                let stable = f.stable(&x, &p).unwrap();
                let naive = f.naive(&x, &p).unwrap();
                let name = f.name();
                let exact = stable
                    .as_rational()
                    .unwrap_or_else(|| panic!("{name}: {stable:?}"));
                assert_eq!(
                    naive.as_rational(),
                    Some(exact),
                    "{name} at {xn}/{xd}, {pn}/{pd}"
                );
                let (xf, pf) = (xn as f64 / xd as f64, pn as f64 / pd as f64);
                let is_exact =
                    |v: f64, e: &Exact| Rational::from_f64(v).as_ref() == e.as_rational();
                if !(is_exact(xf, &x) && is_exact(pf, &p)) {
                    continue; // 1/9 and 8/9: no f64 input is the exact point
                }
                let nearest = Float::with_val(53, exact).to_f64();
                let nearest32 = Float::with_val(24, exact).to_f32();
                assert_eq!(f.shipped(xf, pf), Some(nearest), "{name}");
                assert_eq!(f.shipped(xf as f32, pf as f32), Some(nearest32), "{name}");
            }
        }
    }

    #[test]
    fn a_formula_is_defined_for_p_in_its_range_and_rates_below_alpha_c() {
        let ld = OpenFormula {
            rule: OpenRule::Parallel,
            quantity: OpenQuantity::LowDensityCurrent,
        };
        let mc = OpenFormula {
            rule: OpenRule::Parallel,
            quantity: OpenQuantity::MaximalCurrent,
        };
        // alpha_c(3/4) = 1/2 exactly for parallel.
        for (x, p, want_ld, want_mc) in [
            (0.25, 0.75, true, true),
            (0.5f64.next_down(), 0.75, true, true),
            (0.5, 0.75, false, true),
            (0.0, 0.75, false, true),
            (-0.25, 0.75, false, true),
            (f64::NAN, 0.75, false, true),
            (0.25, 1.0, true, true),
            (0.25, 1.0f64.next_up(), false, false),
            (0.25, 0.0, false, false),
            (0.25, f64::NAN, false, false),
        ] {
            assert_eq!(ld.defined_at(x, p), want_ld, "LD at ({x}, {p})");
            assert_eq!(mc.defined_at(x, p), want_mc, "MC at ({x}, {p})");
        }
    }

    #[test]
    fn the_random_rates_are_uniform_and_log_uniform_below_alpha_c() {
        // Per random p: one x uniform in (0, alpha_c) and one log-uniform down to
        // 2^-60 alpha_c (module docs), besides the fixed points p/4, alpha_c/2 and four
        // steps below alpha_c. So of 400 draws about 200 uniform ones lie in the upper
        // half (the fixed points do not: p/4 <= alpha_c/2 for parallel; alpha_c/2 is
        // left out with a margin for the rounding of alpha_c), and about 2/3
        // of the log-uniform ones (60 u > 20) below 2^-20 alpha_c.
        let f = OpenFormula {
            rule: OpenRule::Parallel,
            quantity: OpenQuantity::LowDensityBulk,
        };
        let pts = open_inputs::<f64>(&f, 400, 11);
        let ratio = |&(x, p): &(f64, f64)| x / (p / (1.0 + (1.0 - p).sqrt()));
        let upper = pts
            .iter()
            .map(ratio)
            .filter(|r| *r > 0.5 + 1e-9 && *r < 1.0 - 1e-12)
            .count();
        let tiny = pts
            .iter()
            .map(ratio)
            .filter(|r| *r < 2f64.powi(-20))
            .count();
        assert!((150..=250).contains(&upper), "{upper} in the upper half");
        assert!((220..=320).contains(&tiny), "{tiny} below 2^-20 alpha_c");
        assert!(pts.iter().all(|&(x, p)| f.defined_at(x, p)));
    }

    #[test]
    fn a_measurement_reports_the_largest_error_its_input_and_the_rms() {
        let f = OpenFormula {
            rule: OpenRule::Parallel,
            quantity: OpenQuantity::CriticalRate,
        };
        // The naive form's error grows as p -> 0 (cancellation in 1 - sqrt(1 - p)). At
        // p = 3/4 and 1, alpha_c = 1/2 and 1 are exact: error 0 for every form, a tie
        // that leaves the first of them as the worst input of the exact forms.
        let points = [
            (0.0, 0.75),
            (0.0, 0.5),
            (0.0, 2f64.powi(-30)),
            (0.0, 1.0),
            (0.0, 2f64.powi(-10)),
        ];
        let errors: Vec<[f64; 3]> = points
            .iter()
            .map(|&(x, p)| f.judge(x, p).unwrap().0.errors)
            .collect();
        assert_eq!((errors[0], errors[3]), ([0.0; 3], [0.0; 3]));
        let m = measure_open::<f64>(&f, &points).unwrap();
        assert_eq!((m.samples, m.ty), (5, crate::accuracy::FloatType::F64));
        for k in 0..3 {
            let max = errors.iter().map(|e| e[k]).fold(0.0, f64::max);
            let at = errors.iter().position(|e| e[k] == max).unwrap();
            assert_eq!((m.max_ulp[k], m.worst[k]), (max, points[at]), "form {k}");
            let rms = (errors.iter().map(|e| e[k] * e[k]).sum::<f64>() / 5.0).sqrt();
            assert_eq!(m.rms_ulp[k], rms, "form {k}");
        }
        assert_eq!(m.worst[0], (0.0, 2f64.powi(-30)));
        // Where every error ties (both exact points), the first input is the worst.
        let exact = measure_open::<f64>(&f, &[points[0], points[3]]).unwrap();
        assert_eq!((exact.max_ulp, exact.worst), ([0.0; 3], [points[0]; 3]));
        let none = measure_open::<f64>(&f, &[]).unwrap();
        assert_eq!(
            (none.samples, none.max_ulp, none.rms_ulp),
            (0, [0.0; 3], [0.0; 3])
        );
    }

    #[test]
    fn the_open_report_has_one_row_per_formula_and_type() {
        let f = OpenFormula {
            rule: OpenRule::RandomSequential,
            quantity: OpenQuantity::MaximalCurrent,
        };
        let m = |ty, max: [f64; 3]| OpenMeasurement {
            formula: f,
            ty,
            samples: 12,
            max_ulp: max,
            rms_ulp: [0.25, 0.0005, 0.001],
            worst: [(0.0, 0.5), (0.0, 0.25), (0.0, 0.125)],
        };
        let text = open_markdown(
            &[
                m(crate::accuracy::FloatType::F64, [3.0, 0.5, 0.0]),
                m(crate::accuracy::FloatType::F32, [1e9, 0.0002, 0.0]),
            ],
            20_000,
            7,
        );
        assert!(
            text.contains("--samples 20000 --seed 7 --format md"),
            "{text}"
        );
        let row64 = "| `open/random-sequential/current_mc` | 12 | Max = 3 ulp (RMS = 0.25 ulp) | Max = 0.5 ulp (RMS = 5.0e-4 ulp) | Max = 0 ulp (RMS = 0.001 ulp) | (0e0, 1.25e-1) |";
        let row32 = "| `open/random-sequential/current_mc` | 12 | Max = 1.0e9 ulp (RMS = 0.25 ulp) | Max = 2.0e-4 ulp (RMS = 5.0e-4 ulp) | Max = 0 ulp (RMS = 0.001 ulp) | (0e0, 1.25e-1) |";
        let (a, b) = (text.find(row64), text.find(row32));
        assert!(a.is_some() && b.is_some(), "{text}");
        assert!(text.find("## f64") < a && a < text.find("## f32") && text.find("## f32") < b);
    }
}
