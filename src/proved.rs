//! Proved digits (DESIGN.md section 3): evaluate a generic formula exactly when it is
//! rational, otherwise in [`Interval`] arithmetic at rising precision until both ends of
//! the enclosure round to the same decimal digits and the same `f64` (Ziv's strategy).
//! A value on a rounding boundary is always caught by the exact evaluation, so the loop
//! only ever runs for irrational values, for which it terminates.

use crate::calibration::Calibration;
use crate::error::Error;
use crate::flow::Quantity;
use crate::format::{decimal_from_digits, exact_rational, round_significant, terminating_digits};
use crate::models::Model;
use crate::scalar::{Exact, FixedBall, FixedInterval, Interval, Real, SmallExact};
use core::sync::atomic::{AtomicUsize, Ordering as AtomicOrdering};
use rug::float::Round;
use rug::{Float, Rational};

/// The largest number of significant digits the crate will prove.
pub const MAX_DIGITS: usize = 1000;
/// The precision at which the Ziv loop gives up (never reached for the built-in
/// formulas at up to [`MAX_DIGITS`] digits).
pub const MAX_BITS: u32 = 1 << 18;

/// A formula of rational inputs, generic over the scalar type.
pub trait Formula {
    /// Evaluates the formula in `T`, with `lift` turning each exact input into `T`.
    fn eval<T: Real>(&self, lift: &dyn Fn(&Rational) -> T) -> T;
}

/// A proved value.
#[derive(Clone, Debug, PartialEq)]
pub struct Proved {
    /// The value to the requested significant digits, every digit proved; exact values
    /// that terminate within those digits are printed exactly (trailing zeros dropped);
    /// `0` for zero, `inf` for `+inf`.
    pub decimal: String,
    /// The correctly rounded `f64`.
    pub nearest_f64: f64,
    /// `true` when the value was computed exactly (a rational or an infinity).
    pub exact: bool,
    /// The exact rational value, when there is one.
    pub rational: Option<Rational>,
    /// The interval precision that decided the value (0 when exact).
    pub bits: u32,
}

pub use crate::scalar::{nearest_f32, nearest_f64};

/// Checks a requested number of digits.
///
/// # Errors
/// [`Error::OutOfRange`] unless `1 <= digits <= MAX_DIGITS`.
pub fn check_digits(digits: usize) -> Result<(), Error> {
    if !(1..=MAX_DIGITS).contains(&digits) {
        return Err(Error::out_of_range(
            "digits",
            digits,
            &format!("[1, {MAX_DIGITS}]"),
        ));
    }
    Ok(())
}

/// The [`Proved`] form of an exact rational: exact decimal when it terminates within
/// `digits`, else rounded to `digits` significant digits (ties to even); nearest `f64`.
pub fn from_exact_rational(q: Rational, digits: usize) -> Proved {
    Proved {
        decimal: decimal_of_rational(&q, digits),
        nearest_f64: nearest_f64(&q),
        exact: true,
        rational: Some(q),
        bits: 0,
    }
}

/// The decimal of [`from_exact_rational`] alone.
fn decimal_of_rational(q: &Rational, digits: usize) -> String {
    if *q == 0 {
        return "0".to_string();
    }
    match terminating_digits(q) {
        Some((neg, s, exp)) if s.len() <= digits => decimal_from_digits(neg, &s, exp),
        _ => {
            let (neg, s, exp) = round_significant(q, digits);
            decimal_from_digits(neg, &s, exp)
        }
    }
}

fn digits_of(x: &Float, digits: usize) -> Option<(bool, String, i32)> {
    let (neg, s, exp) = x.to_sign_string_exp_round(10, Some(digits), Round::Nearest);
    exp.map(|e| (neg, s, e))
}

/// Proves `digits` significant digits and the correctly rounded `f64` of `formula`.
///
/// # Errors
/// [`Error::OutOfRange`] for `digits`; [`Error::Unsupported`] when the value is
/// undefined (0/0) or not decided by [`MAX_BITS`].
pub fn prove<F: Formula>(formula: &F, digits: usize) -> Result<Proved, Error> {
    check_digits(digits)?;
    if let Some(exact) = prove_exactly(formula, digits)? {
        return Ok(exact);
    }
    ziv(digits, start_bits(digits), |bits| {
        let iv = formula.eval(&|q: &Rational| Interval::from_rational(bits, q));
        if iv.is_valid() {
            (iv.lo().clone(), iv.hi().clone())
        } else {
            let nan = Float::with_val(bits, rug::float::Special::Nan);
            (nan.clone(), nan)
        }
    })
}

/// Ziv's strategy over any enclosure: `enclose(bits)` must return `[lo, hi]` containing
/// the value (NaN ends for "not decided"); the precision doubles from `start_bits` until
/// both ends round to the same `digits` significant digits and the same `f64`. The value
/// must not be exactly 0 or a rounding boundary (catch those exactly first).
///
/// # Errors
/// [`Error::Unsupported`] when not decided by [`MAX_BITS`].
pub fn ziv(
    digits: usize,
    start_bits: u32,
    enclose: impl FnMut(u32) -> (Float, Float),
) -> Result<Proved, Error> {
    ziv_until(digits, start_bits, MAX_BITS, enclose)?.ok_or_else(|| Error::Unsupported {
        reason: format!("the value was not decided at {MAX_BITS} bits"),
    })
}

/// [`ziv`] with its own precision ceiling: `None` when `max_bits` did not decide (the
/// value then lies within about `2^-max_bits` of a rounding boundary, which the caller
/// settles exactly or reports).
///
/// # Errors
/// [`Error::OutOfRange`] for `digits`.
pub fn ziv_until(
    digits: usize,
    start_bits: u32,
    max_bits: u32,
    mut enclose: impl FnMut(u32) -> (Float, Float),
) -> Result<Option<Proved>, Error> {
    check_digits(digits)?;
    Ok(precision_loop(start_bits, max_bits, |bits| {
        let (lo, hi) = enclose(bits);
        let (dlo, dhi) = (digits_of(&lo, digits), digits_of(&hi, digits));
        let (flo, fhi) = (lo.to_f64(), hi.to_f64());
        match (dlo.clone(), dlo == dhi && flo == fhi) {
            (Some((neg, s, exp)), true) => Some(Proved {
                decimal: decimal_from_digits(neg, &s, exp as i64),
                nearest_f64: flo,
                exact: false,
                rational: None,
                bits,
            }),
            _ => None,
        }
    }))
}

/// The precision-doubling loop of Ziv's strategy, for any decision: `attempt(bits)` is
/// called at `start_bits` (at least 64), then at twice the precision, and so on up to
/// `max_bits`, until it returns `Some` (decided); `None` when nothing decided. [`ziv`],
/// [`ziv_until`] and [`decide`] are this loop.
pub fn precision_loop<T>(
    start_bits: u32,
    max_bits: u32,
    mut attempt: impl FnMut(u32) -> Option<T>,
) -> Option<T> {
    let mut bits = start_bits.max(64);
    while bits <= max_bits {
        if let Some(decided) = attempt(bits) {
            return Some(decided);
        }
        bits *= 2;
    }
    None
}

/// [`precision_loop`] up to [`MAX_BITS`] for any decision.
///
/// # Errors
/// [`Error::Unsupported`] when not decided by [`MAX_BITS`].
pub fn decide<T>(start_bits: u32, attempt: impl FnMut(u32) -> Option<T>) -> Result<T, Error> {
    precision_loop(start_bits, MAX_BITS, attempt).ok_or_else(|| Error::Unsupported {
        reason: format!("the value was not decided at {MAX_BITS} bits"),
    })
}

/// The exact evaluation of `formula`: `Some` when its value is rational or infinite,
/// `None` when it is irrational.
fn prove_exactly<F: Formula>(formula: &F, digits: usize) -> Result<Option<Proved>, Error> {
    match formula.eval(&|q: &Rational| Exact::new(q.clone())) {
        Exact::Rational(q) => Ok(Some(from_exact_rational(q, digits))),
        Exact::Infinite(positive) => Ok(Some(Proved {
            decimal: if positive { "inf" } else { "-inf" }.into(),
            nearest_f64: if positive {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            exact: true,
            rational: None,
            bits: 0,
        })),
        Exact::Undefined => Err(Error::Unsupported {
            reason: "the value is undefined (0/0) at these inputs".into(),
        }),
        Exact::Irrational => Ok(None),
    }
}

/// The first precision of the Ziv loop for `digits` digits.
fn start_bits(digits: usize) -> u32 {
    (((digits as f64) * core::f64::consts::LOG2_10) as u32 + 32).max(64)
}

/// The decimal of [`prove`] alone, without the exactness flag, the `f64` or the
/// rational: the same string, found faster (issue 17 item 5). The cheapest proof first:
/// up to 48 digits, one evaluation in the pure-Rust [`FixedBall`] (a 192-bit midpoint
/// and a proved `f64` radius), accepted when [`FixedBall::decimal_digits`] proves the
/// digits (the whole ball strictly inside one half of one cell of the `digits`-digit
/// decimal grid: every value in it rounds to them, and none is a decimal that
/// terminates within `digits` digits, which [`prove`] would print shorter); where the
/// ball is decided but does not settle them, the exact value in [`SmallExact`] or with
/// GMP; otherwise [`prove_decimal_mpfr`], the MPFR path.
///
/// # Errors
/// As [`prove`].
pub fn prove_decimal<F: Formula>(formula: &F, digits: usize) -> Result<String, Error> {
    prove_decimal_with_path(formula, digits).map(|(decimal, _)| decimal)
}

/// Which proof settled a decimal of [`prove_decimal_with_path`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DecimalPath {
    /// One [`FixedBall`] evaluation.
    Ball,
    /// The exact value in [`SmallExact`] (128-bit rationals).
    SmallExact,
    /// The exact rational value with GMP.
    Exact,
    /// An MPFR enclosure ([`prove_decimal_mpfr`]), or [`prove`]'s Ziv loop for an
    /// irrational value the ball did not settle.
    Mpfr,
}

/// [`prove_decimal`] and the proof that settled the digits (the fast path's hit rate).
///
/// # Errors
/// As [`prove`].
pub fn prove_decimal_with_path<F: Formula>(
    formula: &F,
    digits: usize,
) -> Result<(String, DecimalPath), Error> {
    check_digits(digits)?;
    let fast = match digits {
        0..=FIXED_MAX_DIGITS => fixed_decimal::<3, F>(formula, digits),
        _ => None,
    };
    settle_decimal(formula, digits, fast)
}

/// The most digits [`prove_decimal`] tries the 192-bit ball for (it carries about 57
/// digits; beyond 48 the ball's radius seldom settles them).
const FIXED_MAX_DIGITS: usize = 48;

/// [`prove_decimal`] after its ball: `fast` is the ball's verdict (see
/// [`fixed_decimal`]).
fn settle_decimal<F: Formula>(
    formula: &F,
    digits: usize,
    fast: Option<Result<String, ()>>,
) -> Result<(String, DecimalPath), Error> {
    match fast {
        Some(Ok(decimal)) => Ok((decimal, DecimalPath::Ball)),
        // A decided enclosure that did not settle the digits: the value is on or near a
        // decimal of at most `digits` digits or a tie, so the exact evaluation first
        // (what the MPFR enclosure would also have come to): in 128-bit integers when
        // the value terminates within `digits` digits there, else with GMP.
        Some(Err(())) => match formula
            .eval(&|q: &Rational| small_of_rational(q))
            .terminating_digits()
        {
            Some((neg, s, exp)) if s.len() <= digits => Ok((
                if s == "0" {
                    "0".to_string()
                } else {
                    decimal_from_digits(neg, &s, exp)
                },
                DecimalPath::SmallExact,
            )),
            _ => exact_decimal(formula, digits),
        },
        None => Ok((prove_decimal_mpfr(formula, digits)?, DecimalPath::Mpfr)),
    }
}

/// The decimal of [`prove`] from the exact evaluation first.
fn exact_decimal<F: Formula>(formula: &F, digits: usize) -> Result<(String, DecimalPath), Error> {
    match formula.eval(&|q: &Rational| Exact::new(q.clone())) {
        Exact::Rational(q) => Ok((decimal_of_rational(&q, digits), DecimalPath::Exact)),
        Exact::Irrational => Ok((prove(formula, digits)?.decimal, DecimalPath::Mpfr)),
        Exact::Infinite(_) | Exact::Undefined => {
            Ok((prove_decimal_mpfr(formula, digits)?, DecimalPath::Mpfr))
        }
    }
}

/// The [`SmallExact`] value of `q`: undecided unless its numerator and denominator fit
/// in 128 bits.
fn small_of_rational(q: &Rational) -> SmallExact {
    match (q.numer().to_i128(), q.denom().to_u128()) {
        (Some(n), Some(d)) => SmallExact::new(n < 0, n.unsigned_abs(), d),
        _ => SmallExact::undecided(),
    }
}

/// The digits of `formula` from one [`FixedBall`] evaluation with an `N`-limb midpoint:
/// `Some(Ok)` when it settles them (see [`prove_decimal`]), `Some(Err)` when the
/// ball is decided but does not settle them, `None` when it is undecided.
fn fixed_decimal<const N: usize, F: Formula>(
    formula: &F,
    digits: usize,
) -> Option<Result<String, ()>> {
    ball_decimal(
        &formula.eval(&|q: &Rational| fixed_ball_of_rational::<N>(q)),
        digits,
    )
}

/// The digits of a ball as [`fixed_decimal`] reports them.
fn ball_decimal<const N: usize>(ball: &FixedBall<N>, digits: usize) -> Option<Result<String, ()>> {
    if !ball.rad().is_finite() {
        return None;
    }
    Some(ball.decimal(digits).ok_or(()))
}

/// The [`FixedInterval`] enclosure of `q`: undecided unless its numerator fits in an
/// `i128` and its denominator in a `u128`.
pub fn fixed_of_rational<const N: usize>(q: &Rational) -> FixedInterval<N> {
    match (q.numer().to_i128(), q.denom().to_u128()) {
        (Some(n), Some(d)) => FixedInterval::from_ratio(n < 0, n.unsigned_abs(), d),
        _ => FixedInterval::undecided(),
    }
}

/// The [`FixedBall`] of `q` (what [`prove_decimal`] evaluates first): undecided unless
/// its numerator fits in an `i128` and its denominator in a `u128`.
pub fn fixed_ball_of_rational<const N: usize>(q: &Rational) -> FixedBall<N> {
    match (q.numer().to_i128(), q.denom().to_u128()) {
        (Some(n), Some(d)) => FixedBall::from_ratio(n < 0, n.unsigned_abs(), d),
        _ => FixedBall::undecided(),
    }
}

/// [`prove_decimal`]'s MPFR path (the whole of it before issue 17 item 5). One
/// enclosure at the starting precision is enough when both ends round to the same
/// digits and the last digit is not 0 (an exact value that terminates within `digits`
/// digits would print with fewer digits, and one with exactly `digits` digits prints the
/// same either way); otherwise the exact evaluation decides, and only an irrational
/// value that one enclosure did not settle goes on to [`prove`]'s Ziv loop.
///
/// # Errors
/// As [`prove`].
pub fn prove_decimal_mpfr<F: Formula>(formula: &F, digits: usize) -> Result<String, Error> {
    check_digits(digits)?;
    let iv = formula.eval(&|q: &Rational| Interval::from_rational(start_bits(digits), q));
    if iv.is_valid() {
        if let Some((neg, s, exp)) = digits_of(iv.lo(), digits) {
            if !s.ends_with('0')
                && digits_of(iv.hi(), digits).as_ref() == Some(&(neg, s.clone(), exp))
            {
                return Ok(decimal_from_digits(neg, &s, exp as i64));
            }
        }
    }
    prove(formula, digits).map(|p| p.decimal)
}

/// `f` over `items` on all available cores, in order; the first error (in the order
/// of `items`) wins. The calling thread works too, and the items are handed out in
/// chunks of [`PARALLEL_CHUNK`] from a shared counter, so a core that runs slowly (a
/// busy or shared one) takes fewer chunks instead of holding up a fixed half.
fn parallel_map<F: Sync, T: Send>(
    items: &[F],
    f: impl Fn(&F) -> Result<T, Error> + Sync,
) -> Result<Vec<T>, Error> {
    let workers = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(items.len().div_ceil(PARALLEL_CHUNK));
    if workers <= 1 {
        return items.iter().map(&f).collect();
    }
    let next = AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let start = next.fetch_add(PARALLEL_CHUNK, AtomicOrdering::Relaxed);
            if start >= items.len() {
                return done;
            }
            let end = (start + PARALLEL_CHUNK).min(items.len());
            done.push((start, items[start..end].iter().map(&f).collect::<Vec<_>>()));
        }
    };
    let mut parts = std::thread::scope(|s| {
        let handles: Vec<_> = (1..workers).map(|_| s.spawn(work)).collect();
        let mut parts = work();
        for h in handles {
            parts.extend(h.join().expect("a proving thread panicked"));
        }
        parts
    });
    parts.sort_unstable_by_key(|(start, _)| *start);
    let mut out = Vec::with_capacity(items.len());
    for v in parts.into_iter().flat_map(|(_, chunk)| chunk) {
        out.push(v?);
    }
    Ok(out)
}

/// The items [`parallel_map`] hands out at a time.
const PARALLEL_CHUNK: usize = 8;

/// Proves every formula of `formulas` (see [`prove`]), on all available cores, in order.
///
/// # Errors
/// The first error of any formula.
pub fn prove_many<F: Formula + Sync>(formulas: &[F], digits: usize) -> Result<Vec<Proved>, Error> {
    parallel_map(formulas, |f| prove(f, digits))
}

/// [`prove_decimal`] of every formula, on all available cores, in order.
///
/// # Errors
/// The first error of any formula.
pub fn prove_many_decimals<F: Formula + Sync>(
    formulas: &[F],
    digits: usize,
) -> Result<Vec<String>, Error> {
    parallel_map(formulas, |f| prove_decimal(f, digits))
}

/// [`prove_decimal_mpfr`] of every formula, on all available cores, in order (the
/// table's path before issue 17 item 5, kept for the side-by-side benchmark).
///
/// # Errors
/// The first error of any formula.
pub fn prove_many_decimals_mpfr<F: Formula + Sync>(
    formulas: &[F],
    digits: usize,
) -> Result<Vec<String>, Error> {
    parallel_map(formulas, |f| prove_decimal_mpfr(f, digits))
}

/// One cell of a flow table: a [`Quantity`] of a model and calibration at exact
/// `(rho, p)`.
#[derive(Clone, Debug)]
pub struct QuantityAt {
    /// The column.
    pub quantity: Quantity,
    /// The update rule.
    pub model: Model,
    /// The calibration.
    pub calibration: Calibration,
    /// `rho` (or `rho_ca` for [`Quantity::RhoRw`]), exactly.
    pub rho: Rational,
    /// `p`, exactly.
    pub p: Rational,
}

impl Formula for QuantityAt {
    fn eval<T: Real>(&self, lift: &dyn Fn(&Rational) -> T) -> T {
        self.quantity.eval(
            self.model,
            &self.calibration,
            &lift(&self.rho),
            &lift(&self.p),
        )
    }
}

/// One row of a flow table: the columns [`Quantity::TABLE`] of a model and calibration
/// at exact `(rho, p)`.
#[derive(Clone, Debug)]
pub struct RowAt {
    /// The update rule.
    pub model: Model,
    /// The calibration.
    pub calibration: Calibration,
    /// `rho`, exactly.
    pub rho: Rational,
    /// `p`, exactly.
    pub p: Rational,
}

impl RowAt {
    /// The row's cell in column `quantity`.
    pub fn cell(&self, quantity: Quantity) -> QuantityAt {
        QuantityAt {
            quantity,
            model: self.model,
            calibration: self.calibration,
            rho: self.rho.clone(),
            p: self.p.clone(),
        }
    }
}

/// The decimals of a row's cells, in the order of [`Quantity::TABLE`]: each the string
/// [`prove_decimal`] gives for that cell ([`RowAt::cell`]), by the same path, with its
/// first step shared: one [`FixedBall`] evaluation of the whole row
/// ([`Quantity::eval_table_row`]: `rho` and `p` lifted once, the calibrated density and
/// each density's denominator formed once; each cell's ball is the one
/// [`prove_decimal`] computes for the cell alone, operation for operation). A cell the
/// ball does not settle goes on alone, as in [`prove_decimal`].
///
/// # Errors
/// As [`prove`].
pub fn prove_row_decimals(row: &RowAt, digits: usize) -> Result<[String; 5], Error> {
    Ok(prove_row_decimals_with_paths(row, digits)?.map(|(decimal, _)| decimal))
}

/// [`prove_row_decimals`] and, per cell, the proof that settled it (the same as
/// [`prove_decimal_with_path`] of the cell alone).
///
/// # Errors
/// As [`prove`].
pub fn prove_row_decimals_with_paths(
    row: &RowAt,
    digits: usize,
) -> Result<[(String, DecimalPath); 5], Error> {
    check_digits(digits)?;
    let balls = (digits <= FIXED_MAX_DIGITS).then(|| {
        let (rho, p) = (
            fixed_ball_of_rational::<3>(&row.rho),
            fixed_ball_of_rational::<3>(&row.p),
        );
        Quantity::eval_table_row(row.model, &row.calibration, &rho, &p)
    });
    let [a, b, c, d, e] =
        core::array::from_fn(
            |i| match balls.as_ref().and_then(|b| ball_decimal(&b[i], digits)) {
                Some(Ok(decimal)) => Ok((decimal, DecimalPath::Ball)),
                fast => settle_decimal(&row.cell(Quantity::TABLE[i]), digits, fast),
            },
        );
    Ok([a?, b?, c?, d?, e?])
}

/// [`prove_row_decimals`] of every row, on all available cores, in order (what `table`
/// runs).
///
/// # Errors
/// The first error of any row.
pub fn prove_many_row_decimals(rows: &[RowAt], digits: usize) -> Result<Vec<[String; 5]>, Error> {
    parallel_map(rows, |row| prove_row_decimals(row, digits))
}

/// Which value of the closed-form maximum ([`crate::extrema::closed_form`]) to prove.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExtremumValue {
    /// The maximising density `rho*`.
    RhoStar,
    /// The maximum flow (the supremum when not attained).
    FlowMax,
}

/// The closed-form maximum of the calibrated flow of a model at exact `p`, as a formula
/// for proved digits.
#[derive(Clone, Debug)]
pub struct ExtremumAt {
    /// The update rule.
    pub model: Model,
    /// The calibration.
    pub calibration: Calibration,
    /// `p`, exactly.
    pub p: Rational,
    /// `rho*` or the maximum flow.
    pub value: ExtremumValue,
}

impl Formula for ExtremumAt {
    fn eval<T: Real>(&self, lift: &dyn Fn(&Rational) -> T) -> T {
        let e = crate::extrema::closed_form(self.model, &self.calibration, &lift(&self.p));
        match self.value {
            ExtremumValue::RhoStar => e.rho_star,
            ExtremumValue::FlowMax => e.flow_max,
        }
    }
}

/// Checks exact inputs of the flow formulas: `rho` in [0, 1], `p` in (0, 1], `p = 1`
/// for rule-184.
///
/// # Errors
/// [`Error::OutOfRange`] or [`Error::RuleCondition`], naming the value exactly.
pub fn check_exact_inputs(model: Model, rho: &Rational, p: &Rational) -> Result<(), Error> {
    if *rho < 0 || *rho > 1 {
        return Err(Error::out_of_range("rho", exact_rational(rho), "[0, 1]"));
    }
    check_exact_p(model, p)
}

/// Checks an exact `p`: in (0, 1], and the rule's own condition ([`Model::check_exact_p`]).
///
/// # Errors
/// [`Error::OutOfRange`] or [`Error::RuleCondition`], naming the value exactly.
pub fn check_exact_p(model: Model, p: &Rational) -> Result<(), Error> {
    model.check_exact_p(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_map_keeps_the_order_and_reports_the_first_error_in_it() {
        // 1001 items: more chunks than cores on any machine this runs on, and a last
        // chunk that is not full.
        let items: Vec<u64> = (0..1001).collect();
        let squares = parallel_map(&items, |&i| Ok(i * i)).expect("no error");
        assert_eq!(squares, items.iter().map(|i| i * i).collect::<Vec<_>>());
        // Errors at items 700 and 300: the one at 300 is reported, whichever thread
        // met it first.
        let err = parallel_map(&items, |&i| match i {
            300 | 700 => Err(Error::Unsupported {
                reason: format!("item {i}"),
            }),
            _ => Ok(i),
        })
        .unwrap_err();
        assert!(err.to_string().contains("item 300"), "{err}");
        assert_eq!(
            parallel_map(&items[..0], |&i| Ok(i)).expect("empty"),
            Vec::<u64>::new()
        );
    }
}
