//! Accuracy measurement (DESIGN.md section 3, "Accuracy contract"): the error in ulps of
//! the correctly rounded result, of every built-in formula, in `f32` and `f64`, in three
//! forms, against MPFR.
//!
//! # Method
//! - **Reference.** The stable generic formula ([`Quantity::eval`]) evaluated in
//!   [`Mpfr`] at [`REFERENCE_BITS`] bits (more than twice the 53 bits of `f64`) at the
//!   exact floating-point inputs. The stable form matters: a naive form is wrong even at
//!   256 bits for rho near 1e-300 (DESIGN.md section 3).
//! - **Error.** `|computed - exact| / ulp(e)`, where `e` is the exact value correctly
//!   rounded to the type (subnormals included; a value beyond the type's range rounds to
//!   `+inf`), and `ulp(e)` is the spacing of the type's numbers at `e` (the smallest
//!   subnormal at and below the smallest normal). A NaN, or an infinity where `e` is finite
//!   (or the converse), counts as an infinite error.
//! - **Forms.** [`Form::Naive`]: the textbook formula in plain `f32`/`f64`
//!   ([`Model::flow_naive`], `rho_ca = rho f(rho)`, `1 - rho_ca`, `1 - sqrt(1 - x)`,
//!   velocities as flow / rho). [`Form::Stable`]: the stable generic formula in plain
//!   `f32`/`f64`. [`Form::Shipped`]: what the library returns ([`flow::shipped`]:
//!   the stable formula in [`crate::scalar::Wide`], rounded once).
//! - **Inputs** ([`inputs`]): adversarial points (each with its neighbours a few ulps
//!   away) crossed with adversarial hop probabilities, then random points from a seeded
//!   PCG generator: uniform in rho and p, and log-uniform towards 0 (down to the
//!   smallest subnormal) and towards 1.
//! - **Tolerance** ([`tolerance`]): the one table of allowed errors.
//!
//! # Examples
//! ```
//! use asep_oracle::accuracy::{inputs, measure, Form, Formula};
//! use asep_oracle::{Calibration, Model, Quantity};
//! let formula = Formula::new(Quantity::FlowCal, Model::Parallel, Calibration::Linear);
//! let points = inputs::<f64>(&formula, 200, 7);
//! let [naive, stable, shipped] = measure(&formula, &points, 1);
//! assert_eq!(shipped.form, Form::Shipped);
//! assert!(shipped.max_ulp <= 1.0);
//! assert!(naive.max_ulp > 1e6, "textbook parallel flow cancels at rho -> 0");
//! # let _ = stable;
//! ```

use crate::calibration::{Calibration, CalibrationFunction};
use crate::flow::{self, Quantity};
use crate::format::hex_float;
use crate::models::Model;
use crate::scalar::{Ieee, Mpfr, Real};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use rug::float::Round;
use rug::Float;
use std::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use std::sync::Mutex;

/// The precision of the MPFR reference, in bits: more than twice the 53 of `f64`.
pub const REFERENCE_BITS: u32 = 160;

/// How many inputs beyond the tolerance a [`Measurement`] keeps for its report.
pub const KEPT_FAILURES: usize = 8;

/// One formula: a [`Quantity`] of a model and a calibration.
///
/// Quantities that do not use one of them carry a fixed placeholder
/// ([`Calibration::Identity`] for the uncalibrated columns, [`Model::RandomSequential`]
/// for `rho_ca` and `rho_rw`), so that equal formulas compare equal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Formula {
    /// The column.
    pub quantity: Quantity,
    /// The update rule (ignored by `rho_ca`, `rho_rw`).
    pub model: Model,
    /// The calibration (ignored by `flow_uncal`, `velocity_uncal`).
    pub calibration: Calibration,
}

impl Formula {
    /// The formula, with the unused parts replaced by their placeholders.
    pub fn new(quantity: Quantity, model: Model, calibration: Calibration) -> Formula {
        let model = if quantity.uses_model() {
            model
        } else {
            Model::RandomSequential
        };
        let calibration = match quantity {
            Quantity::FlowUncal | Quantity::VelocityUncal => Calibration::Identity,
            _ => calibration,
        };
        Formula {
            quantity,
            model,
            calibration,
        }
    }

    /// Every built-in formula: per model `flow_uncal`, `velocity_uncal`, and `flow_cal`,
    /// `velocity_cal` for each calibration; then `rho_ca` and `rho_rw` for each
    /// calibration.
    pub fn all() -> Vec<Formula> {
        let mut all = Vec::new();
        for &model in Model::ALL {
            for q in [Quantity::FlowUncal, Quantity::VelocityUncal] {
                all.push(Formula::new(q, model, Calibration::Identity));
            }
            for q in [Quantity::FlowCal, Quantity::VelocityCal] {
                for c in Calibration::ALL {
                    all.push(Formula::new(q, model, c));
                }
            }
        }
        for q in [Quantity::RhoCa, Quantity::RhoRw] {
            for c in Calibration::ALL {
                all.push(Formula::new(q, Model::RandomSequential, c));
            }
        }
        all
    }

    /// The report name: `parallel/flow_uncal`, `parallel/flow_cal/linear`,
    /// `rho_ca/linear`.
    pub fn name(&self) -> String {
        match self.quantity {
            Quantity::FlowUncal | Quantity::VelocityUncal => {
                format!("{}/{}", self.model.cli_name(), self.quantity.column())
            }
            Quantity::FlowCal | Quantity::VelocityCal => format!(
                "{}/{}/{}",
                self.model.cli_name(),
                self.quantity.column(),
                self.calibration.cli_name()
            ),
            Quantity::RhoCa | Quantity::RhoRw => {
                format!("{}/{}", self.quantity.column(), self.calibration.cli_name())
            }
        }
    }

    /// `true` when the formula depends on `p` (rule-184 takes only `p = 1`).
    pub fn uses_p(&self) -> bool {
        self.quantity.uses_model() && self.model != Model::Rule184
    }

    /// `false` where the formula is not defined: `rho_rw` for `max` at `rho_ca = 1`
    /// (every rho in [1/2, 1] maps there).
    pub fn is_defined_at(&self, rho: f64) -> bool {
        !(self.quantity == Quantity::RhoRw && self.calibration == Calibration::Max && rho == 1.0)
    }
}

/// How a formula is evaluated in `f32`/`f64`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Form {
    /// The textbook formula in plain `f32`/`f64`.
    Naive,
    /// The stable generic formula in plain `f32`/`f64`.
    Stable,
    /// What the library returns ([`flow::shipped`]).
    Shipped,
}

impl Form {
    /// The three forms, in report order.
    pub const ALL: [Form; 3] = [Form::Naive, Form::Stable, Form::Shipped];

    /// The report name.
    pub fn name(self) -> &'static str {
        match self {
            Form::Naive => "naive",
            Form::Stable => "stable",
            Form::Shipped => "shipped",
        }
    }
}

/// The largest error, in ulps, that `form` of `formula` may show in the type `ty`
/// (`"f32"` or `"f64"`); `None` where nothing is promised (the value is only measured).
///
/// This is the one tolerance table of the crate (in the manner of libm-test); every
/// entry other than the contract's 1 ulp says why.
pub fn tolerance(formula: &Formula, ty: &str, form: Form) -> Option<f64> {
    use Calibration::{Identity, Max};
    use Quantity::{RhoCa, RhoRw};
    match (form, formula.quantity, formula.calibration, ty) {
        // Textbook forms cancel: the parallel flow loses every digit as rho -> 0
        // (DESIGN.md section 3). Measured to show it, never promised.
        (Form::Naive, _, _, _) => None,
        // Rewriting alone leaves composite formulas a few roundings off (DESIGN.md
        // section 3: about 6 ulp): measured, not promised.
        (Form::Stable, _, _, _) => None,
        // Exact by construction: the input itself.
        (Form::Shipped, RhoCa | RhoRw, Identity, _) => Some(0.0),
        // Exact by construction: min(2 rho, 1) needs no rounding for rho in [0, 1].
        (Form::Shipped, RhoCa, Max, _) => Some(0.0),
        // The accuracy contract (DESIGN.md section 3, issue 2 item 7).
        (Form::Shipped, _, _, "f32" | "f64") => Some(1.0),
        (Form::Shipped, _, _, _) => None,
    }
}

/// The naive calibration: only `f` is given, so `rho_ca = rho * f(rho)` and
/// `1 - rho_ca` come from the trait's textbook defaults.
struct Textbook(Calibration);

impl CalibrationFunction for Textbook {
    fn name(&self) -> String {
        format!("textbook {}", self.0.cli_name())
    }
    fn f<T: Real>(&self, rho: &T) -> T {
        self.0.f(rho)
    }
}

/// The textbook form of `formula`, generic over the scalar type.
///
/// # Formula
/// `rho_ca = rho f(rho)`; `rho_rw = 1 - sqrt(1 - x)` (linear), `x` (identity), `x / 2`
/// (max); `J` = [`Model::flow_naive`] at `rho` or at `rho_ca`; velocities = flow / rho
/// (so `0/0` at rho = 0).
pub fn naive<T: Real>(formula: &Formula, rho: &T, p: &T) -> T {
    let model = formula.model;
    let textbook = Textbook(formula.calibration);
    let one = rho.one_like();
    match formula.quantity {
        Quantity::RhoCa => textbook.density(rho).r,
        Quantity::RhoRw => match formula.calibration {
            Calibration::Linear => one.clone() - &(one - rho).sqrt(),
            Calibration::Identity => rho.clone(),
            Calibration::Max => rho.clone() / &rho.int(2),
        },
        Quantity::FlowUncal => model.flow_naive(rho, p),
        Quantity::VelocityUncal => model.flow_naive(rho, p) / rho,
        Quantity::FlowCal => model.flow_naive(&textbook.density(rho).r, p),
        Quantity::VelocityCal => model.flow_naive(&textbook.density(rho).r, p) / rho,
    }
}

/// `formula` in `form`, in the type `F`. A shipped error (an input outside the domain)
/// gives NaN.
pub fn evaluate<F: Ieee>(formula: &Formula, form: Form, rho: F, p: F) -> F {
    match form {
        Form::Naive => naive(formula, &rho, &p),
        Form::Stable => formula
            .quantity
            .eval(formula.model, &formula.calibration, &rho, &p),
        Form::Shipped => {
            flow::shipped(formula.quantity, formula.model, formula.calibration, rho, p)
                .unwrap_or_else(|_| <F as num_traits::Float>::nan())
        }
    }
}

/// The reference: the stable generic formula in MPFR at [`REFERENCE_BITS`] bits, at the
/// exact inputs.
pub fn reference(formula: &Formula, rho: f64, p: f64) -> Float {
    let rho = Mpfr::from_f64(REFERENCE_BITS, rho);
    let p = Mpfr::from_f64(REFERENCE_BITS, p);
    formula
        .quantity
        .eval(formula.model, &formula.calibration, &rho, &p)
        .0
}

/// `x` correctly rounded to `F` (ties to even, subnormals, `inf` beyond the range), as
/// an `f64` (exact).
pub fn correctly_rounded<F: Ieee>(x: &Float) -> f64 {
    let (mut f, o) = Float::with_val_round(F::MANTISSA_BITS, x, Round::Nearest);
    f.subnormalize_ieee_round(o, Round::Nearest);
    if F::MANTISSA_BITS == f32::MANTISSA_DIGITS {
        f.to_f32() as f64
    } else {
        f.to_f64()
    }
}

/// The spacing of `F`'s numbers at the finite `F` value `e` (given as an `f64`): the
/// smallest subnormal of `F` at and below its smallest normal.
pub fn ulp<F: Ieee>(e: f64) -> f64 {
    let (min_exp, digits) = if F::MANTISSA_BITS == f32::MANTISSA_DIGITS {
        (f32::MIN_EXP - 1, f32::MANTISSA_DIGITS as i32)
    } else {
        (f64::MIN_EXP - 1, f64::MANTISSA_DIGITS as i32)
    };
    let a = e.abs();
    let exponent = if a < pow2(min_exp) {
        min_exp
    } else {
        // a is a normal f64 here (F's normals are f64 normals).
        ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023
    };
    pow2(exponent - (digits - 1))
}

/// `2^k` exactly, for `-1074 <= k <= 1023` (`powi` would overflow `2^1074` on the way
/// to `2^-1074`).
fn pow2(k: i32) -> f64 {
    assert!((-1074..=1023).contains(&k), "2^{k} is not an f64");
    if k >= -1022 {
        f64::from_bits(((k + 1023) as u64) << 52)
    } else {
        f64::from_bits(1u64 << (k + 1074))
    }
}

/// The error of `computed` in ulps of the correctly rounded `exact` (see the module
/// docs); infinite for NaN and for an infinity that is not the correctly rounded value.
pub fn ulp_error<F: Ieee>(computed: F, exact: &Float) -> f64 {
    let c = computed.to_f64_exact();
    let expected = correctly_rounded::<F>(exact);
    if c.is_nan() || expected.is_nan() {
        return if c.is_nan() && expected.is_nan() {
            0.0
        } else {
            f64::INFINITY
        };
    }
    if c.is_infinite() || expected.is_infinite() {
        return if c == expected { 0.0 } else { f64::INFINITY };
    }
    let mut diff = Float::with_val(exact.prec() + 64, c);
    diff -= exact;
    diff.abs_mut();
    diff /= ulp::<F>(expected);
    diff.to_f64()
}

/// One evaluated input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// `rho` (`rho_ca` for `rho_rw`), exactly.
    pub rho: f64,
    /// `p`, exactly.
    pub p: f64,
    /// The exact value correctly rounded to the type.
    pub expected: f64,
    /// The form's value.
    pub actual: f64,
    /// The error in ulps.
    pub ulp: f64,
}

impl Sample {
    /// The input, expected and actual values in decimal and hex float, in libm-test's
    /// manner (one field a line, indented).
    pub fn describe(&self) -> String {
        let both = |x: f64| format!("{x:e} ({})", hex_float(x));
        format!(
            "    rho:      {}\n    p:        {}\n    expected: {}\n    actual:   {}\n    error:    {} ulp",
            both(self.rho),
            both(self.p),
            both(self.expected),
            both(self.actual),
            format_ulp(self.ulp)
        )
    }
}

/// The errors of one form of one formula in one type.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// What was measured.
    pub formula: Formula,
    /// `"f32"` or `"f64"`.
    pub ty: &'static str,
    /// How it was evaluated.
    pub form: Form,
    /// The number of inputs.
    pub samples: usize,
    /// The largest error in ulps (infinite when a value was NaN or a wrong infinity).
    pub max_ulp: f64,
    /// The root mean square error in ulps over every input (infinite as `max_ulp`).
    pub rms_ulp: f64,
    /// The number of inputs with an infinite error.
    pub nonfinite: usize,
    /// The largest finite error.
    pub max_finite_ulp: f64,
    /// The root mean square over the inputs with a finite error.
    pub rms_finite_ulp: f64,
    /// The first input with the largest error.
    pub worst: Sample,
    /// [`tolerance`] of this formula, type and form.
    pub tolerance: Option<f64>,
    /// How many inputs exceed the tolerance.
    pub failures: usize,
    /// The first [`KEPT_FAILURES`] of them.
    pub failing: Vec<Sample>,
}

/// A sum of squares kept as `scale^2 * ssq` (LAPACK's `dnrm2`), so that errors of
/// 1e300 ulp do not overflow the RMS.
#[derive(Clone, Copy, Default)]
struct ScaledSum {
    scale: f64,
    ssq: f64,
}

impl ScaledSum {
    fn add(&mut self, x: f64) {
        self.merge(ScaledSum { scale: x, ssq: 1.0 });
    }
    fn merge(&mut self, other: ScaledSum) {
        if other.scale == 0.0 {
            return;
        }
        if other.scale > self.scale {
            let r = self.scale / other.scale;
            self.ssq = other.ssq + self.ssq * r * r;
            self.scale = other.scale;
        } else {
            let r = other.scale / self.scale;
            self.ssq += other.ssq * r * r;
        }
    }
    fn rms(&self, n: usize) -> f64 {
        self.scale * (self.ssq / n as f64).sqrt()
    }
}

#[derive(Default)]
struct Accumulator {
    samples: usize,
    nonfinite: usize,
    max_finite: f64,
    squares: ScaledSum,
    worst: Option<Sample>,
    failures: usize,
    failing: Vec<Sample>,
}

impl Accumulator {
    fn add(&mut self, s: Sample, tolerance: Option<f64>) {
        self.samples += 1;
        if s.ulp.is_finite() {
            self.max_finite = self.max_finite.max(s.ulp);
            self.squares.add(s.ulp);
        } else {
            self.nonfinite += 1;
        }
        if self.worst.is_none_or(|w| s.ulp > w.ulp) {
            self.worst = Some(s);
        }
        if tolerance.is_some_and(|t| s.ulp.is_nan() || s.ulp > t) {
            self.failures += 1;
            if self.failing.len() < KEPT_FAILURES {
                self.failing.push(s);
            }
        }
    }

    fn finish(self, formula: &Formula, ty: &'static str, form: Form) -> Measurement {
        let finite = self.samples - self.nonfinite;
        let rms_finite = if finite > 0 {
            self.squares.rms(finite)
        } else {
            0.0
        };
        let (max_ulp, rms_ulp) = if self.nonfinite > 0 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (self.max_finite, rms_finite)
        };
        Measurement {
            formula: *formula,
            ty,
            form,
            samples: self.samples,
            max_ulp,
            rms_ulp,
            nonfinite: self.nonfinite,
            max_finite_ulp: self.max_finite,
            rms_finite_ulp: rms_finite,
            worst: self.worst.unwrap_or(Sample {
                rho: f64::NAN,
                p: f64::NAN,
                expected: f64::NAN,
                actual: f64::NAN,
                ulp: 0.0,
            }),
            tolerance: tolerance(formula, ty, form),
            failures: self.failures,
            failing: self.failing,
        }
    }
}

/// Measures the three forms of `formula` at `points` (inputs where the formula is not
/// defined are skipped), with `threads` worker threads (at least 1).
pub fn measure<F: Ieee>(formula: &Formula, points: &[(F, F)], threads: usize) -> [Measurement; 3] {
    let threads = threads.max(1).min(points.len().max(1));
    let chunk = points.len().div_ceil(threads).max(1);
    let parts: Vec<[Accumulator; 3]> = std::thread::scope(|scope| {
        let handles: Vec<_> = points
            .chunks(chunk)
            .map(|part| scope.spawn(move || measure_part(formula, part)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("measurement thread"))
            .collect()
    });
    let mut total: [Accumulator; 3] = Default::default();
    for part in parts {
        for (t, a) in total.iter_mut().zip(part) {
            t.merge(a);
        }
    }
    let [a, b, c] = total;
    [
        a.finish(formula, F::NAME, Form::Naive),
        b.finish(formula, F::NAME, Form::Stable),
        c.finish(formula, F::NAME, Form::Shipped),
    ]
}

impl Accumulator {
    /// Appends `other`, which covers later inputs (so "first worst" stays first).
    fn merge(&mut self, other: Accumulator) {
        self.samples += other.samples;
        self.nonfinite += other.nonfinite;
        self.max_finite = self.max_finite.max(other.max_finite);
        self.squares.merge(other.squares);
        if let Some(w) = other.worst {
            if self.worst.is_none_or(|s| w.ulp > s.ulp) {
                self.worst = Some(w);
            }
        }
        self.failures += other.failures;
        for s in other.failing {
            if self.failing.len() < KEPT_FAILURES {
                self.failing.push(s);
            }
        }
    }
}

fn measure_part<F: Ieee>(formula: &Formula, points: &[(F, F)]) -> [Accumulator; 3] {
    let mut acc: [Accumulator; 3] = Default::default();
    let tolerances = Form::ALL.map(|form| tolerance(formula, F::NAME, form));
    for &(rho, p) in points {
        let (rho64, p64) = (rho.to_f64_exact(), p.to_f64_exact());
        if !formula.is_defined_at(rho64) {
            continue;
        }
        let exact = reference(formula, rho64, p64);
        let expected = correctly_rounded::<F>(&exact);
        for (i, form) in Form::ALL.into_iter().enumerate() {
            let actual = evaluate(formula, form, rho, p);
            let sample = Sample {
                rho: rho64,
                p: p64,
                expected,
                actual: actual.to_f64_exact(),
                ulp: ulp_error(actual, &exact),
            };
            acc[i].add(sample, tolerances[i]);
        }
    }
    acc
}

/// The `f64` `x` rounded to `F`.
fn to_type<F: Ieee>(x: f64) -> F {
    <F as num_traits::NumCast>::from(x).expect("every f64 converts to f32/f64")
}

/// The neighbour of the non-negative `x` one step up or down in `F` (`x` itself at 0
/// going down).
fn step<F: Ieee>(x: F, up: bool) -> F {
    let v = x.to_f64_exact();
    if v == 0.0 && !up {
        return x;
    }
    let next = if F::MANTISSA_BITS == f32::MANTISSA_DIGITS {
        let b = (v as f32).to_bits();
        f32::from_bits(if up { b + 1 } else { b - 1 }) as f64
    } else {
        let b = v.to_bits();
        f64::from_bits(if up { b + 1 } else { b - 1 })
    };
    to_type(next)
}

/// `x` and its `k` neighbours on each side, kept inside [0, 1].
fn with_neighbours<F: Ieee>(x: F, k: usize, out: &mut Vec<F>) {
    out.push(x);
    let (mut up, mut down) = (x, x);
    for _ in 0..k {
        up = step(up, true);
        down = step(down, false);
        for y in [up, down] {
            let v = y.to_f64_exact();
            if (0.0..=1.0).contains(&v) {
                out.push(y);
            }
        }
    }
}

fn dedup<F: Ieee>(v: &mut Vec<F>) {
    v.sort_by(|a, b| a.to_f64_exact().total_cmp(&b.to_f64_exact()));
    v.dedup_by(|a, b| a.to_f64_exact() == b.to_f64_exact());
}

/// Fixed adversarial densities (before rounding to the type): the endpoints, 1/2 (the
/// symmetric maxima and the rule-184 kink), rho* = 1 - 1/sqrt 2 (its calibrated image),
/// 1/4 (the image of 1/2 under `max`), and points towards 0 (down to the smallest
/// subnormals of `f64` and `f32`) and towards 1.
const RHO_CENTERS: [f64; 34] = [
    0.0,
    1.0,
    0.5,
    0.25,
    0.75,
    1.0 - core::f64::consts::FRAC_1_SQRT_2,
    0.1,
    0.9,
    0.99,
    1e-4,
    1e-8,
    1e-10,
    1.1102230246251565e-16, // 2^-53
    1e-20,
    1e-30,
    1e-38,
    1.1754943508222875e-38, // f32::MIN_POSITIVE
    1.401298464324817e-45,  // 2^-149, the smallest f32 subnormal
    1e-100,
    1e-200,
    1e-300,
    9.332636185032189e-302,  // 2^-1000
    2.2250738585072014e-308, // f64::MIN_POSITIVE
    1e-310,
    1e-323, // 2^-1073
    5e-324, // 2^-1074, the smallest f64 subnormal
    0.9999,
    0.99999999,
    0.9999999403953552, // 1 - 2^-24
    0.9999999990686774, // 1 - 2^-30
    0.9999999999999999, // 1 - 2^-53
    core::f64::consts::FRAC_1_SQRT_2,
    0.4999999999999999, // just below 1/2
    0.5000000000000001, // just above 1/2
];

/// Adversarial hop probabilities (before rounding to the type): 1 and just below,
/// moderate values, and p -> 0 down to the smallest subnormals.
const P_CENTERS: [f64; 19] = [
    1.0,
    0.9999999999999999, // 1 - 2^-53
    0.9999999403953552, // 1 - 2^-24
    0.99999999,
    0.999,
    0.9,
    0.5,
    0.1,
    1e-3,
    1e-8,
    5.960464477539063e-8, // 2^-24
    1e-16,
    1e-30,
    1e-45,
    1e-100,
    1e-300,
    2.2250738585072014e-308,
    5e-324, // 2^-1074
    0.25,
];

/// The adversarial inputs of `formula` in `F`: every adversarial p (with neighbours of
/// 1 and 1/2), crossed with the fixed densities and, for that p, the rule's maximum
/// `r*` and its preimages under `linear` and `max`, each with 3 neighbours per side.
pub fn adversarial<F: Ieee>(formula: &Formula) -> Vec<(F, F)> {
    let mut ps: Vec<F> = Vec::new();
    if formula.uses_p() {
        for &p in &P_CENTERS {
            let p = to_type::<F>(p);
            if p.to_f64_exact() > 0.0 {
                let k = if p.to_f64_exact() == 1.0 || p.to_f64_exact() == 0.5 {
                    2
                } else {
                    0
                };
                with_neighbours(p, k, &mut ps);
            }
        }
        ps.retain(|p| p.to_f64_exact() > 0.0);
    } else {
        ps.push(to_type(1.0));
    }
    dedup(&mut ps);
    let mut out = Vec::new();
    for &p in &ps {
        let mut centers: Vec<f64> = RHO_CENTERS.to_vec();
        if formula.quantity.uses_model() {
            let r_star = formula.model.maximum(&p.to_f64_exact()).at.r;
            centers.push(r_star);
            centers.push(r_star / (1.0 + (1.0 - r_star).sqrt()));
            centers.push(r_star / 2.0);
        }
        let mut rhos = Vec::new();
        for c in centers {
            if (0.0..=1.0).contains(&c) {
                with_neighbours(to_type::<F>(c), 3, &mut rhos);
            }
        }
        dedup(&mut rhos);
        out.extend(rhos.into_iter().map(|rho| (rho, p)));
    }
    out
}

/// A uniform `f64` in [0, 1) from the top 53 bits of one PCG output (portable: no
/// dependence on `rand`'s distribution code).
fn unit(g: &mut Pcg64) -> f64 {
    (g.next_u64() >> 11) as f64 * 2f64.powi(-53)
}

/// A random value in [0, 1]: uniform, log-uniform towards 0 (down to `2^-emax`) or
/// log-uniform towards 1 (`1 - 2^-u`, `u` up to `near_one` bits), one third each.
fn draw(g: &mut Pcg64, emax: f64, near_one: f64) -> f64 {
    match g.next_u64() % 3 {
        0 => unit(g),
        1 => (-unit(g) * emax).exp2(),
        _ => 1.0 - (-unit(g) * near_one).exp2(),
    }
}

/// A 64-bit FNV-1a hash: a stable per-formula seed offset.
fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The inputs of `formula` in `F`: [`adversarial`], then `random` points from
/// `Pcg64::seed_from_u64(seed ^ fnv1a(name/type))`: rho and p each uniform, log-uniform
/// towards 0 (down to the smallest subnormal of `F`) or towards 1 (p also exactly 1 a
/// quarter of the time; p = 0 after rounding becomes the smallest subnormal). Points
/// where the formula is not defined ([`Formula::is_defined_at`]) are drawn again.
pub fn inputs<F: Ieee>(formula: &Formula, random: usize, seed: u64) -> Vec<(F, F)> {
    let mut out = adversarial::<F>(formula);
    let mut g = Pcg64::seed_from_u64(seed ^ fnv1a(&format!("{}/{}", formula.name(), F::NAME)));
    let emax = if F::MANTISSA_BITS == f32::MANTISSA_DIGITS {
        149.0
    } else {
        1074.0
    };
    let near_one = F::MANTISSA_BITS as f64 + 2.0;
    let tiniest = step(to_type::<F>(0.0), true);
    let mut drawn = 0;
    while drawn < random {
        let rho = to_type::<F>(draw(&mut g, emax, near_one));
        let p = if !formula.uses_p() || g.next_u64() % 4 == 0 {
            to_type::<F>(1.0)
        } else {
            // 1 - unit is in (0, 1]: uniform p excludes 0.
            let x = match g.next_u64() % 3 {
                0 => 1.0 - unit(&mut g),
                _ => draw(&mut g, emax, near_one),
            };
            let p = to_type::<F>(x);
            if p.to_f64_exact() == 0.0 {
                tiniest
            } else {
                p
            }
        };
        if formula.is_defined_at(rho.to_f64_exact()) {
            out.push((rho, p));
            drawn += 1;
        }
    }
    out
}

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Random inputs per formula and type (the adversarial ones come on top).
    pub random_samples: usize,
    /// The seed of the PCG generator.
    pub seed: u64,
    /// Worker threads (at least 1).
    pub threads: usize,
    /// The formulas ([`Formula::all`] for the full report).
    pub formulas: Vec<Formula>,
}

impl Config {
    /// Every built-in formula, with the given sample count, seed and threads.
    pub fn all(random_samples: usize, seed: u64, threads: usize) -> Config {
        Config {
            random_samples,
            seed,
            threads,
            formulas: Formula::all(),
        }
    }
}

/// Measures every formula of `config` in `f64` and `f32`, all three forms: the rows of
/// the report, ordered by formula, then type (`f64` first), then form. The work is
/// shared among `config.threads` threads, one (formula, type) job at a time.
pub fn run(config: &Config) -> Vec<Measurement> {
    let jobs: Vec<(usize, bool)> = (0..config.formulas.len())
        .flat_map(|i| [(i, true), (i, false)])
        .collect();
    let results: Mutex<Vec<Option<[Measurement; 3]>>> = Mutex::new(vec![None; jobs.len()]);
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..config.threads.max(1) {
            scope.spawn(|| loop {
                let j = next.fetch_add(1, AtomicOrdering::Relaxed);
                let Some(&(i, is_f64)) = jobs.get(j) else {
                    break;
                };
                let formula = &config.formulas[i];
                let m = if is_f64 {
                    measure(
                        formula,
                        &inputs::<f64>(formula, config.random_samples, config.seed),
                        1,
                    )
                } else {
                    measure(
                        formula,
                        &inputs::<f32>(formula, config.random_samples, config.seed),
                        1,
                    )
                };
                results.lock().expect("no thread panicked")[j] = Some(m);
            });
        }
    });
    results
        .into_inner()
        .expect("no thread panicked")
        .into_iter()
        .flat_map(|m| m.expect("every job ran"))
        .collect()
}

/// An error in ulps for reports: `0`, 2 significant digits below 1000 (`0.5`, `1.2`,
/// `37`), scientific above (`4.5e15`), `inf`.
pub fn format_ulp(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.is_infinite() {
        "inf".into()
    } else if x < 1000.0 {
        let digits = (1 - x.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.1e}")
    }
}

/// The CSV columns of the report.
pub const COLUMNS: [&str; 8] = [
    "formula",
    "type",
    "form",
    "samples",
    "max_ulp",
    "rms_ulp",
    "worst_rho",
    "worst_p",
];

/// One report row, in [`COLUMNS`] order.
pub fn row(m: &Measurement) -> Vec<String> {
    vec![
        m.formula.name(),
        m.ty.to_string(),
        m.form.name().to_string(),
        m.samples.to_string(),
        format_ulp(m.max_ulp),
        format_ulp(m.rms_ulp),
        hex_float(m.worst.rho),
        hex_float(m.worst.p),
    ]
}

fn cell(m: &Measurement) -> String {
    let mut s = format!(
        "Max = {} ulp (RMS = {} ulp)",
        format_ulp(m.max_ulp),
        format_ulp(m.rms_ulp)
    );
    if m.nonfinite > 0 {
        s.push_str(&format!(
            "; NaN or wrong inf at {} inputs; finite: Max = {} ulp (RMS = {} ulp)",
            m.nonfinite,
            format_ulp(m.max_finite_ulp),
            format_ulp(m.rms_finite_ulp)
        ));
    }
    s
}

/// The report as Markdown tables in Boost.Math's manner: one table per type, one row per
/// formula, naive, stable and shipped side by side, then the worst inputs of the
/// shipped forms. `command` is the line that regenerates it.
pub fn markdown(measurements: &[Measurement], config: &Config, command: &str) -> String {
    let mut out = String::new();
    out.push_str("# Accuracy of the f32/f64 formulas\n\n");
    out.push_str(&format!(
        "Generated by `{command}`; do not edit by hand.\n\n"
    ));
    out.push_str(&format!(
        "Error in ulps of the correctly rounded result, against MPFR at {REFERENCE_BITS} bits \
evaluating the stable form at the exact floating-point inputs (`src/accuracy.rs`). \
Per formula and type: {} random inputs (seed {}; uniform, and log-uniform towards 0 down \
to the smallest subnormal and towards 1, in rho and in p) plus the adversarial points \
(endpoints, 1/2, rho* = 1 - 1/sqrt 2 and each rule's maximum and its calibrated preimages, \
each with neighbours a few ulps away; p near 0 (down to 1e-300 and the smallest subnormal) \
and near 1).\n\n",
        config.random_samples, config.seed
    ));
    out.push_str(
        "- **naive**: the textbook formula in plain f32/f64 (`1 - sqrt(1 - 4 p r (1-r))`, \
`rho (2 - rho)`, `1 - rho_ca`, `1 - sqrt(1 - x)`, velocity = flow / rho).\n\
- **stable**: the stable rewriting (DESIGN.md 2.3, 3) evaluated in plain f32/f64.\n\
- **shipped**: what the library returns (`asep_oracle::flow::shipped`): the stable form in \
the scaled double-double `Wide`, rounded once. Contract: Max <= 1 ulp \
(`tests/accuracy_contract.rs`). `Wide` rounds to nearest in the normal range and twice \
(first to 53 bits, then to the subnormal grid; faithful) for a subnormal result, and f32 \
results go through f64: shipped errors above 0.5 ulp come from those double roundings.\n\n\
A velocity's naive form is 0/0 = NaN at rho = 0; such inputs make Max infinite and are \
counted, with the finite maximum beside them.\n\n",
    );
    for ty in ["f64", "f32"] {
        out.push_str(&format!("## {ty}\n\n"));
        out.push_str("| formula | samples | naive | stable | shipped |\n|---|---|---|---|---|\n");
        for f in &config.formulas {
            let pick = |form: Form| {
                measurements
                    .iter()
                    .find(|m| m.formula == *f && m.ty == ty && m.form == form)
            };
            if let (Some(n), Some(s), Some(sh)) =
                (pick(Form::Naive), pick(Form::Stable), pick(Form::Shipped))
            {
                out.push_str(&format!(
                    "| `{}` | {} | {} | {} | {} |\n",
                    f.name(),
                    sh.samples,
                    cell(n),
                    cell(s),
                    cell(sh)
                ));
            }
        }
        out.push('\n');
    }
    out.push_str("## Worst inputs of the shipped forms\n\n");
    out.push_str(
        "Hex floats (C99 `%a`, Python `float.fromhex`); p = 1 where the formula does not use p. \
Every form's worst input is in the CSV (`asep-oracle accuracy`).\n\n",
    );
    out.push_str(
        "| formula | type | form | max ulp | worst rho | worst p |\n|---|---|---|---|---|---|\n",
    );
    for m in measurements.iter().filter(|m| m.form == Form::Shipped) {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | `{}` | `{}` |\n",
            m.formula.name(),
            m.ty,
            m.form.name(),
            format_ulp(m.max_ulp),
            hex_float(m.worst.rho),
            hex_float(m.worst.p)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ulps_of_both_types_at_their_edges() {
        assert_eq!(ulp::<f64>(1.0), f64::EPSILON);
        assert_eq!(ulp::<f64>(0.0), f64::from_bits(1));
        assert_eq!(ulp::<f64>(f64::MIN_POSITIVE), f64::from_bits(1));
        assert_eq!(ulp::<f32>(1.0), f32::EPSILON as f64);
        assert_eq!(ulp::<f32>(0.0), f32::from_bits(1) as f64);
        assert_eq!(ulp::<f32>(0.75), f32::EPSILON as f64 / 2.0);
        // Deep in the normal range, where 2f64.powi(-1062) would give 0.
        assert_eq!(ulp::<f64>(1e-305), f64::from_bits(1) * 256.0);
        assert_eq!(pow2(-1074), f64::from_bits(1));
    }

    #[test]
    fn errors_are_measured_against_the_correct_rounding() {
        let third = Float::with_val(REFERENCE_BITS, 1) / 3u32;
        let near = 1.0f64 / 3.0;
        // 1/3 in f64 is 1/3 - 2^-54/3: a third of an ulp of 2^-2 ... (ulp 2^-54).
        let e = ulp_error(near, &third);
        assert!((e - 1.0 / 3.0).abs() < 1e-12, "{e}");
        let next = f64::from_bits(near.to_bits() + 1);
        assert!((ulp_error(next, &third) - 2.0 / 3.0).abs() < 1e-12);
        // Beyond the range: the correct rounding is inf.
        let huge = Float::with_val(REFERENCE_BITS, 2) * Float::with_val(REFERENCE_BITS, f64::MAX);
        assert_eq!(ulp_error(f64::INFINITY, &huge), 0.0);
        assert_eq!(ulp_error(f64::MAX, &huge), f64::INFINITY);
        assert_eq!(
            ulp_error(f32::INFINITY, &Float::with_val(REFERENCE_BITS, 1e39)),
            0.0
        );
        assert_eq!(ulp_error(f64::NAN, &third), f64::INFINITY);
        // A true value far below the smallest subnormal: 0 is half an ulp... or less.
        let tiny = Float::with_val(REFERENCE_BITS, f64::from_bits(1)) / 4u32;
        assert_eq!(ulp_error(0.0f64, &tiny), 0.25);
    }

    #[test]
    fn the_formula_list_covers_every_model_and_calibration() {
        let all = Formula::all();
        assert_eq!(all.len(), Model::ALL.len() * 8 + 6);
        let names: std::collections::HashSet<_> = all.iter().map(|f| f.name()).collect();
        assert_eq!(names.len(), all.len());
        assert!(names.contains("parallel/flow_cal/linear"));
        assert!(names.contains("rho_rw/max"));
    }

    #[test]
    fn formats() {
        assert_eq!(format_ulp(0.0), "0");
        assert_eq!(format_ulp(0.5), "0.5");
        assert_eq!(format_ulp(0.123), "0.12");
        assert_eq!(format_ulp(6.04), "6");
        assert_eq!(format_ulp(37.2), "37");
        assert_eq!(format_ulp(4.5e15), "4.5e15");
        assert_eq!(format_ulp(f64::INFINITY), "inf");
    }

    #[test]
    fn rms_of_huge_errors_does_not_overflow() {
        let mut sum = ScaledSum::default();
        for x in [1e300, 0.0, 3e300, 2.0] {
            sum.add(x);
        }
        let rms = sum.rms(4);
        let want = (1e300f64 / 2.0) * (1.0f64 + 9.0).sqrt();
        assert!((rms / want - 1.0).abs() < 1e-14, "{rms:e}");
    }
}
