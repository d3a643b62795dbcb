//! The limit phase diagram of open chains as proved decimals: the phase decided exactly
//! from the rational inputs ([`phase_exact`]), then the phase's current, bulk density,
//! calibrated bulk density and the critical rate evaluated through the one generic code
//! path ([`crate::models::open_law::limit_in`]) in interval arithmetic (Ziv's loop).
//!
//! The calibrated bulk density is the ring calibration applied to the bulk
//! (`rho_ca = rho_rw f(rho_rw)` solved for `rho_rw`): the paper gives no open-chain
//! calibration.

use crate::calibration::Calibration;
use crate::error::Error;
use crate::lattice::open::OpenRates;
use crate::models::open_law::{OpenRule, Phase};
use crate::proved::{prove, Formula, Proved};
use crate::scalar::{round_correctly, Exact, Level, Real, RealFn};
use rug::Rational;

/// The phase at exact `(alpha, beta, p)`; `None` for a rule without a limit law.
pub fn phase_exact(rule: OpenRule, rates: &OpenRates) -> Option<Phase> {
    let e = |q: &Rational| Exact::new(q.clone());
    rule.phase(&e(&rates.alpha), &e(&rates.beta), &e(&rates.p))
}

/// Which value of the limit law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitValue {
    /// `lim J_L`.
    Current,
    /// The bulk CA density.
    BulkDensity,
    /// The bulk density as a real-world density under a calibration.
    CalibratedBulkDensity(Calibration),
    /// `alpha_c(p)`.
    CriticalRate,
    /// `J_L - lim J_L` for the exact `J_L` given.
    Difference,
}

/// One value of the limit law at exact inputs in a decided phase, as a [`Formula`].
#[derive(Clone, Debug)]
pub struct LimitAt {
    /// The rule.
    pub rule: OpenRule,
    /// The exact rates.
    pub rates: OpenRates,
    /// The phase (from [`phase_exact`]).
    pub phase: Phase,
    /// What to evaluate.
    pub value: LimitValue,
    /// The exact finite-`L` current, for [`LimitValue::Difference`].
    pub finite: Option<Rational>,
}

impl Formula for LimitAt {
    fn eval<T: Real>(&self, lift: &dyn Fn(&Rational) -> T) -> T {
        let (a, b, p) = (
            lift(&self.rates.alpha),
            lift(&self.rates.beta),
            lift(&self.rates.p),
        );
        let nan = || p.f64_like(f64::NAN);
        if self.value == LimitValue::CriticalRate {
            return self.rule.critical_rate(&p).unwrap_or_else(nan);
        }
        let Some(lim) = self.rule.limit_in(self.phase, &a, &b, &p) else {
            return nan();
        };
        match self.value {
            LimitValue::Current => lim.current,
            LimitValue::BulkDensity => lim.bulk.r,
            LimitValue::CalibratedBulkDensity(c) => {
                lim.calibrated_density(c).unwrap_or_else(|_| nan())
            }
            LimitValue::Difference => match &self.finite {
                Some(j) => lift(j) - &lim.current,
                None => nan(),
            },
            LimitValue::CriticalRate => unreachable!("handled above"),
        }
    }
}

/// Proves one value of the limit law at `digits` digits; `None` for a rule without a
/// limit law.
///
/// # Errors
/// As [`OpenRule::check_exact_rates`] and [`prove`].
pub fn prove_limit(
    rule: OpenRule,
    rates: &OpenRates,
    value: LimitValue,
    finite: Option<Rational>,
    digits: usize,
) -> Result<Option<Proved>, Error> {
    rule.check_exact_rates(rates)?;
    let Some(phase) = phase_exact(rule, rates) else {
        return Ok(None);
    };
    let f = LimitAt {
        rule,
        rates: rates.clone(),
        phase,
        value,
        finite,
    };
    prove(&f, digits).map(Some)
}

/// One row of the `open` table: the exact current, its proved decimal, the limit current,
/// their difference and the phase.
#[derive(Clone, Debug, PartialEq)]
pub struct CurrentRow {
    /// `J_L` exactly, when it is known exactly (DEHP to `L = 10^4`, the exact chain to
    /// `L = 14`).
    pub exact: Option<Rational>,
    /// `J_L` to the requested proved digits.
    pub decimal: String,
    /// `lim J_L` proved, for a rule with a limit law.
    pub limit: Option<String>,
    /// `J_L - lim J_L` proved; `None` without a limit law, or when the difference is
    /// too small to be decided within [`DIFFERENCE_MAX_BITS`] (deep in LD/HD at large
    /// `L` it is exponentially small).
    pub difference: Option<String>,
    /// The phase of the limit law.
    pub phase: Option<Phase>,
}

/// The precision at which the difference of the decimal-only path gives up.
pub const DIFFERENCE_MAX_BITS: u32 = 1 << 14;

/// The `open` row at `digits` proved digits.
///
/// # Errors
/// As [`crate::open::current_decimal`]; [`Error::Unsupported`] when no exact current is
/// available (a rule without a closed form beyond the exact chain's `L`).
pub fn current_row(
    rule: OpenRule,
    l: u64,
    rates: &OpenRates,
    digits: usize,
) -> Result<CurrentRow, Error> {
    let exact = crate::open::current_exact(rule, l, rates)?;
    let decimal = match &exact {
        Some(j) => crate::proved::from_exact_rational(j.clone(), digits).decimal,
        None => match crate::open::current_decimal(rule, l, rates, digits)? {
            Some(p) => p.decimal,
            None => {
                return Err(Error::Unsupported {
                    reason: format!(
                        "{rule}'s exact current comes from its finite-L closed form, L <= {}, or the exact chain, L <= {}, and L = {l} was given",
                        rule.closed_form_max_l(),
                        crate::open::solver::MAX_L
                    ),
                })
            }
        },
    };
    let phase = phase_exact(rule, rates);
    let limit = prove_limit(rule, rates, LimitValue::Current, None, digits)?.map(|p| p.decimal);
    let difference = match (&phase, &exact) {
        (None, _) => None,
        (Some(_), Some(j)) => {
            prove_limit(rule, rates, LimitValue::Difference, Some(j.clone()), digits)?
                .map(|p| p.decimal)
        }
        (Some(ph), None) => difference_by_enclosure(rule, l, rates, *ph, digits),
    };
    Ok(CurrentRow {
        exact,
        decimal,
        limit,
        difference,
        phase,
    })
}

/// `J_L - lim J_L` from the room's closed-form enclosure ([`OpenRule::current_enclosure`]: DEHP for
/// random-sequential) minus the limit's interval, doubling the
/// precision up to [`DIFFERENCE_MAX_BITS`].
fn difference_by_enclosure(
    rule: OpenRule,
    l: u64,
    rates: &OpenRates,
    phase: Phase,
    digits: usize,
) -> Option<String> {
    use crate::scalar::Interval;
    use rug::float::Round;
    use rug::Float;
    let start = crate::ring::start_bits(digits, l);
    for bits in (0..)
        .map(|k| start << k)
        .take_while(|&b| b <= DIFFERENCE_MAX_BITS)
    {
        let (lo, hi) = rule.current_enclosure(l, rates, bits)?;
        let iv = |q: &Rational| Interval::from_rational(bits, q);
        let lim = rule.limit_in(phase, &iv(&rates.alpha), &iv(&rates.beta), &iv(&rates.p))?;
        let d_lo = Float::with_val_round(bits, &lo - lim.current.hi(), Round::Down).0;
        let d_hi = Float::with_val_round(bits, &hi - lim.current.lo(), Round::Up).0;
        let round = |x: &Float| x.to_sign_string_exp_round(10, Some(digits), Round::Nearest);
        let (a, b) = (round(&d_lo), round(&d_hi));
        if a == b && a.2.is_some() && d_lo.to_f64() == d_hi.to_f64() {
            let (neg, s, exp) = a;
            return Some(crate::format::decimal_from_digits(
                neg,
                &s,
                exp.expect("finite") as i64,
            ));
        }
    }
    None
}

/// One value of the limit law of a phase, as a [`RealFn`] of `(alpha, beta, p)`.
#[derive(Clone, Copy, Debug)]
struct PhaseValue {
    rule: OpenRule,
    phase: Phase,
    /// 0 current, 1 bulk density, 2 bulk hole density, 3 and 4 the two densities.
    field: u8,
}

impl RealFn for PhaseValue {
    fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
        let w = self
            .rule
            .limit_in(self.phase, args.first()?, args.get(1)?, args.get(2)?)?;
        Some(match self.field {
            0 => w.current,
            1 => w.bulk.r,
            2 => w.bulk.h,
            3 => w.densities.0,
            _ => w.densities.1,
        })
    }
}

/// `alpha_c(p)` as a [`RealFn`] of `(p)`.
#[derive(Clone, Copy, Debug)]
struct CriticalRate(OpenRule);

impl RealFn for CriticalRate {
    fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
        self.0.critical_rate(args.first()?)
    }
}

/// The limit law of `phase` at floating-point `(alpha, beta, p)` in `F` (`f32`, `f64`):
/// the rule's generic formulas ([`OpenRule::limit_in`]), each value correctly rounded
/// (to nearest, ties to even) from its exact value at the inputs by
/// [`crate::scalar::round_correctly`], as the ring laws' shipped path
/// ([`crate::flow::shipped`], DESIGN.md section 3). Audited against MPFR in the accuracy
/// report (`accuracy --open`, `docs/accuracy-open.md`). `None` when the rule has no limit
/// law.
pub fn limit_rounded<F: crate::scalar::Ieee>(
    rule: OpenRule,
    phase: Phase,
    alpha: F,
    beta: F,
    p: F,
) -> Option<crate::models::open_law::OpenLimit<F>> {
    use crate::calibration::Density;
    let value = |field: u8| {
        round_correctly(&PhaseValue { rule, phase, field }, &[alpha, beta, p]).map(|(v, _)| v)
    };
    Some(crate::models::open_law::OpenLimit {
        phase,
        current: value(0)?,
        bulk: Density {
            r: value(1)?,
            h: value(2)?,
        },
        densities: (value(3)?, value(4)?),
    })
}

/// One value of [`limit_rounded`] (`field`: 0 current, 1 bulk density, 2 bulk hole
/// density, 3 and 4 the two densities), correctly rounded, and the level that decided it
/// ([`crate::scalar::rounding`]); `None` when the rule has no limit law.
pub fn limit_value_with_level<F: crate::scalar::Ieee>(
    rule: OpenRule,
    phase: Phase,
    field: u8,
    alpha: F,
    beta: F,
    p: F,
) -> Option<(F, Level)> {
    round_correctly(&PhaseValue { rule, phase, field }, &[alpha, beta, p])
}

/// `alpha_c(p)` in `F`, correctly rounded (as [`limit_rounded`]); `None` when the rule
/// has no limit law.
pub fn critical_rate_rounded<F: crate::scalar::Ieee>(rule: OpenRule, p: F) -> Option<F> {
    critical_rate_with_level(rule, p).map(|(v, _)| v)
}

/// `alpha_c(p)` in `F`, correctly rounded, and the level that decided it.
pub fn critical_rate_with_level<F: crate::scalar::Ieee>(
    rule: OpenRule,
    p: F,
) -> Option<(F, Level)> {
    round_correctly(&CriticalRate(rule), &[p])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::open::current_exact;

    #[test]
    fn the_shipped_limit_law_is_the_exact_one_where_it_is_representable() {
        // Random-sequential at p = 1 (DESIGN.md section 2.8): LD at alpha = 1/4 < beta
        // = 3/4 has J = alpha (1 - alpha) = 3/16 and the bulk density alpha = 1/4 (holes
        // 3/4); coexistence at alpha = beta = 1/4 has the same J, the densities (1/4,
        // 3/4) and their mean 1/2 in the bulk. Every value is a dyadic rational, so the
        // correctly rounded f32 and f64 are the values themselves.
        let rule = OpenRule::RandomSequential;
        let cases = [
            (Phase::LowDensity, 0.75, [0.1875, 0.25, 0.75, 0.25, 0.25]),
            (Phase::Coexistence, 0.25, [0.1875, 0.5, 0.5, 0.25, 0.75]),
        ];
        for (phase, beta, want) in cases {
            let l = limit_rounded(rule, phase, 0.25f64, beta, 1.0).unwrap();
            let got = [l.current, l.bulk.r, l.bulk.h, l.densities.0, l.densities.1];
            assert_eq!((l.phase, got), (phase, want));
            let l32 = limit_rounded(rule, phase, 0.25f32, beta as f32, 1.0).unwrap();
            assert_eq!(l32.current, 0.1875f32);
            assert_eq!(l32.densities, (want[3] as f32, want[4] as f32));
            for (field, &w) in want.iter().enumerate() {
                let (v, _) =
                    limit_value_with_level(rule, phase, field as u8, 0.25, beta, 1.0).unwrap();
                assert_eq!(v, w, "{phase:?} field {field}");
            }
        }
    }

    #[test]
    fn the_difference_from_the_enclosure_equals_the_one_from_the_exact_current() {
        // The decimal-only path (DEHP's enclosure minus the limit's interval, for L past
        // the exact fraction) against the exact path (the exact J_L minus the limit,
        // proved), at L where both exist: maximal current (a difference of order 1 / L)
        // and low density (exponentially small, about (4 alpha (1 - alpha))^L = 10^-25 at
        // L = 200, so the first precision cannot resolve it and the precision must
        // double). Off the product line alpha + beta = p, where J_L = alpha beta / p
        // exactly and the difference is an exact 0, which no enclosure decides.
        let rule = OpenRule::RandomSequential;
        let cases = [
            (OpenRates::new("3/4", "3/4", "1").unwrap(), 100),
            (OpenRates::new("1/4", "3/5", "1").unwrap(), 200),
        ];
        for (rates, l) in cases {
            let phase = phase_exact(rule, &rates).unwrap();
            let j = current_exact(rule, l, &rates).unwrap().unwrap();
            for digits in [5, 20, 40] {
                let exact = prove_limit(
                    rule,
                    &rates,
                    LimitValue::Difference,
                    Some(j.clone()),
                    digits,
                )
                .unwrap()
                .unwrap()
                .decimal;
                let by_enclosure = difference_by_enclosure(rule, l, &rates, phase, digits);
                assert_eq!(
                    by_enclosure.as_deref(),
                    Some(exact.as_str()),
                    "{phase:?} L = {l}, {digits} digits"
                );
            }
        }
    }
}
