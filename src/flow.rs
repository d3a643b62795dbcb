//! The quantities of the tables, each one generic formula, and the shipped `f32`/`f64`
//! entry points that return its correctly rounded value.
//!
//! # Formula
//! With `r = rho_ca = rho f(rho)` (DESIGN.md section 2.2):
//! - `flow_uncal = J(rho)`, `velocity_uncal = v(rho) = J(rho)/rho` (the paper's dashed
//!   curves);
//! - `flow_cal = Q(rho) = J(rho f(rho))`, `velocity_cal = v_rw(rho) = v_ca(r) f(rho)` (solid
//!   curves), never `Q / rho` (at `rho = 2^-1074` that would give 2 instead of 1.8 for the
//!   random-sequential rule at p = 0.9).

use crate::calibration::{Calibration, CalibrationFunction, Density};
use crate::error::Error;
use crate::models::Model;
use crate::scalar::{round_correctly, Ieee, Level, Real, RealFn};

/// A column of the flow tables, as a function of `(rho, p)`; [`Quantity::RhoRw`] is
/// the inverse calibration and reads its first argument as `rho_ca`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Quantity {
    /// `rho_ca = rho f(rho)`.
    RhoCa,
    /// `rho_rw(rho_ca)`, the inverse calibration.
    RhoRw,
    /// `J(rho)`.
    FlowUncal,
    /// `J(rho) / rho`.
    VelocityUncal,
    /// `J(rho f(rho))`.
    FlowCal,
    /// `v_ca(rho f(rho)) f(rho)`.
    VelocityCal,
}

impl Quantity {
    /// The table columns, in order.
    pub const TABLE: [Quantity; 5] = [
        Quantity::RhoCa,
        Quantity::FlowUncal,
        Quantity::VelocityUncal,
        Quantity::FlowCal,
        Quantity::VelocityCal,
    ];
    /// Every quantity.
    pub const ALL: [Quantity; 6] = [
        Quantity::RhoCa,
        Quantity::RhoRw,
        Quantity::FlowUncal,
        Quantity::VelocityUncal,
        Quantity::FlowCal,
        Quantity::VelocityCal,
    ];

    /// The column name.
    pub fn column(self) -> &'static str {
        match self {
            Quantity::RhoCa => "rho_ca",
            Quantity::RhoRw => "rho_rw",
            Quantity::FlowUncal => "flow_uncal",
            Quantity::VelocityUncal => "velocity_uncal",
            Quantity::FlowCal => "flow_cal",
            Quantity::VelocityCal => "velocity_cal",
        }
    }

    /// `true` when the value depends on the model (and on p).
    pub fn uses_model(self) -> bool {
        !matches!(self, Quantity::RhoCa | Quantity::RhoRw)
    }

    /// Evaluates the quantity, in the type `T`, without checking the inputs.
    ///
    /// [`Quantity::RhoRw`] with a non-invertible calibration point gives NaN-like
    /// output of `T`; use [`shipped`] or check first for a typed error.
    pub fn eval<T: Real, C: CalibrationFunction>(
        self,
        model: Model,
        calibration: &C,
        rho: &T,
        p: &T,
    ) -> T {
        match self {
            Quantity::RhoCa => calibration.density(rho).r,
            Quantity::RhoRw => calibration
                .least_preimage(&Density::of(rho))
                .unwrap_or_else(|| rho.zero_like() / &rho.zero_like()),
            Quantity::FlowUncal => model.flow(&Density::of(rho), p),
            Quantity::VelocityUncal => model.velocity(&Density::of(rho), p),
            Quantity::FlowCal => model.flow(&calibration.density(rho), p),
            Quantity::VelocityCal => {
                model.velocity(&calibration.density(rho), p) * &calibration.f(rho)
            }
        }
    }

    /// Every column of [`Quantity::TABLE`] at once: the same values as
    /// [`Quantity::eval`] of each, formed operation for operation as there (so bit for
    /// bit the same in every `T`), with the calibrated density formed once and each
    /// density's flow and velocity together ([`Model::flow_and_velocity`]: a shared
    /// denominator once). The proved tables evaluate a row this way.
    pub fn eval_table_row<T: Real, C: CalibrationFunction>(
        model: Model,
        calibration: &C,
        rho: &T,
        p: &T,
    ) -> [T; 5] {
        let calibrated = calibration.density(rho);
        let (flow, velocity) = model.flow_and_velocity(&Density::of(rho), p);
        let (flow_cal, velocity_cal) = model.flow_and_velocity(&calibrated, p);
        [
            calibrated.r,
            flow,
            velocity,
            flow_cal,
            velocity_cal * &calibration.f(rho),
        ]
    }
}

/// Checks `rho` (in [0, 1]) and `p` (per [`Model::check_p`]).
///
/// # Errors
/// [`Error::OutOfRange`] or [`Error::RuleCondition`], naming the value.
pub fn check_inputs(model: Model, rho: f64, p: f64) -> Result<(), Error> {
    if rho.is_nan() || !(0.0..=1.0).contains(&rho) {
        return Err(Error::out_of_range("rho", rho, "[0, 1]"));
    }
    model.check_p(p)
}

/// A quantity of one model and calibration as a [`RealFn`] of `(rho, p)`: the generic
/// formula that [`shipped`] rounds correctly.
#[derive(Clone, Copy, Debug)]
pub struct QuantityFn {
    /// The column.
    pub quantity: Quantity,
    /// The update rule.
    pub model: Model,
    /// The calibration.
    pub calibration: Calibration,
}

impl RealFn for QuantityFn {
    #[inline]
    fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
        let (rho, p) = (args.first()?, args.get(1)?);
        Some(self.quantity.eval(self.model, &self.calibration, rho, p))
    }
}

/// A quantity in `f32` or `f64`, correctly rounded (to nearest, ties to even) from its
/// exact value at the given inputs, and the level that decided it
/// ([`crate::scalar::rounding`]: a proved-bound `f64` or double-double fast path, then
/// MPFR intervals and the exact rational; DESIGN.md section 3). Without the `mpfr`
/// feature, the inputs that the fast paths cannot decide (exact ties, values within
/// about `2^-85` relative of a rounding boundary, and inputs or intermediate results
/// below about `2^-900`, where double-double products are not exact) are rounded
/// faithfully instead
/// ([`Level::Faithful`]: within 1 ulp).
///
/// # Errors
/// Out-of-range or NaN inputs, and `RhoRw` for `max` at `rho_ca = 1`.
pub fn shipped_with_level<F: Ieee>(
    quantity: Quantity,
    model: Model,
    calibration: Calibration,
    rho: F,
    p: F,
) -> Result<(F, Level), Error> {
    check_inputs(model, rho.to_f64_exact(), p.to_f64_exact())?;
    if quantity == Quantity::RhoRw {
        // The one input without a value: a typed error, not a NaN.
        calibration.inverse(&Density::of(&rho.to_f64_exact()))?;
    }
    let g = QuantityFn {
        quantity,
        model,
        calibration,
    };
    round_correctly(&g, &[rho, p]).ok_or_else(|| Error::Unsupported {
        reason: format!("{} at rho = {rho}, p = {p}: undefined", quantity.column()),
    })
}

/// A quantity in `f32` or `f64`, correctly rounded ([`shipped_with_level`]).
///
/// # Errors
/// Out-of-range or NaN inputs, and `RhoRw` for `max` at `rho_ca = 1`.
#[inline]
pub fn shipped<F: Ieee>(
    quantity: Quantity,
    model: Model,
    calibration: Calibration,
    rho: F,
    p: F,
) -> Result<F, Error> {
    shipped_with_level(quantity, model, calibration, rho, p).map(|(v, _)| v)
}

/// `J(rho)`, the non-calibrated limit flow (hops per cell per time step), correctly rounded.
///
/// # Errors
/// `rho` outside [0, 1], `p` outside (0, 1], rule-184 with `p != 1`, NaN.
///
/// # Examples
/// ```
/// use asep_oracle::{flow_limit, Model};
/// // Random-sequential at rho = 1/2: p/4.
/// assert_eq!(flow_limit(Model::RandomSequential, 0.5, 1.0).unwrap(), 0.25);
/// assert!(flow_limit(Model::Parallel, 1.5, 0.9).is_err());
/// ```
pub fn flow_limit<F: Ieee>(model: Model, rho: F, p: F) -> Result<F, Error> {
    shipped(Quantity::FlowUncal, model, Calibration::Identity, rho, p)
}

/// `v(rho) = J(rho)/rho` (its limit at `rho = 0`), correctly rounded.
///
/// # Errors
/// As [`flow_limit`].
pub fn velocity_limit<F: Ieee>(model: Model, rho: F, p: F) -> Result<F, Error> {
    shipped(
        Quantity::VelocityUncal,
        model,
        Calibration::Identity,
        rho,
        p,
    )
}

/// The calibrated flow `Q(rho) = J(rho f(rho))`, correctly rounded.
///
/// # Errors
/// As [`flow_limit`].
///
/// # Examples
/// ```
/// use asep_oracle::{calibrated_flow, Calibration, Model};
/// // At rho* = 1 - 1/sqrt(2) the paper's calibration gives rho_ca = 1/2, so Q = p/4.
/// let rho_star = 1.0 - 1.0 / 2f64.sqrt();
/// let q = calibrated_flow(Model::RandomSequential, Calibration::Linear, rho_star, 1.0).unwrap();
/// assert!((q - 0.25).abs() < 1e-15);
/// ```
pub fn calibrated_flow<F: Ieee>(
    model: Model,
    calibration: Calibration,
    rho: F,
    p: F,
) -> Result<F, Error> {
    shipped(Quantity::FlowCal, model, calibration, rho, p)
}

/// The calibrated velocity `v_rw(rho) = v_ca(rho f(rho)) f(rho)` in vehicle lengths per
/// time step, correctly rounded.
///
/// # Errors
/// As [`flow_limit`].
pub fn calibrated_velocity<F: Ieee>(
    model: Model,
    calibration: Calibration,
    rho: F,
    p: F,
) -> Result<F, Error> {
    shipped(Quantity::VelocityCal, model, calibration, rho, p)
}

/// `rho_ca = rho f(rho)`, correctly rounded.
///
/// # Errors
/// `rho` outside [0, 1] or NaN.
pub fn rho_ca<F: Ieee>(calibration: Calibration, rho: F) -> Result<F, Error> {
    let one = F::one();
    shipped(
        Quantity::RhoCa,
        Model::RandomSequential,
        calibration,
        rho,
        one,
    )
}

/// The inverse calibration `rho_rw(rho_ca)`, correctly rounded.
///
/// # Errors
/// `rho_ca` outside [0, 1] or NaN; `max` at `rho_ca = 1`.
pub fn rho_rw<F: Ieee>(calibration: Calibration, rho_ca: F) -> Result<F, Error> {
    let one = F::one();
    shipped(
        Quantity::RhoRw,
        Model::RandomSequential,
        calibration,
        rho_ca,
        one,
    )
    .map_err(|e| match e {
        Error::OutOfRange { value, range, .. } => Error::OutOfRange {
            what: "rho_ca".into(),
            value,
            range,
        },
        other => other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::FnCalibration;

    #[test]
    fn a_table_row_is_its_columns_bit_for_bit() {
        // User-visible: the proved tables evaluate a row's columns together
        // (`eval_table_row`) and must print what each column's formula gives alone. The
        // shared parts are formed by the same operations, so in f64 and f32 every value
        // is the same bit for bit, for every rule and calibration, at the ends (where the
        // guards of `Model::flow` and `Model::velocity` answer), tiny densities and p = 1.
        fn each<T: Real + Copy + Into<f64>>(of: impl Fn(f64) -> T) {
            let rhos = [0.0, 1.0, 0.5, 0.3, 0.999, 1e-30, 1.0 - 1e-9, 0.0199, 0.75];
            for &model in Model::ALL {
                let ps: &[f64] = if model.takes_p() {
                    &[0.1, 0.5, 0.9, 1.0]
                } else {
                    &[1.0]
                };
                for calibration in Calibration::ALL {
                    for &p in ps {
                        for &rho in &rhos {
                            let (rho, p) = (of(rho), of(p));
                            let row = Quantity::eval_table_row(model, &calibration, &rho, &p);
                            for (q, v) in Quantity::TABLE.into_iter().zip(row) {
                                let alone: f64 = q.eval(model, &calibration, &rho, &p).into();
                                let v: f64 = v.into();
                                assert_eq!(
                                    v.to_bits(),
                                    alone.to_bits(),
                                    "{model:?} {calibration:?} {q:?} rho={} p={}: {v} vs {alone}",
                                    rho.into(),
                                    p.into()
                                );
                            }
                        }
                    }
                }
            }
        }
        each(|x| x);
        each(|x| x as f32);
        // The guards: at rho = 1 both are 0, at rho = 0 the flow is 0 and the velocity
        // the free-flow limit (parallel: 2p / (1 + sqrt(1)) = p; DESIGN.md 2.3).
        let one = Density::of(&1.0);
        assert_eq!(Model::Parallel.flow_and_velocity(&one, &0.9), (0.0, 0.0));
        let zero = Density::of(&0.0);
        assert_eq!(Model::Parallel.flow_and_velocity(&zero, &0.9), (0.0, 0.9));
    }

    #[test]
    fn densities_outside_zero_one_are_named_errors() {
        // User-visible: rho outside [0, 1], or NaN, is a typed error naming the value
        // (DESIGN.md section 6), for every shipped quantity; the ends themselves are valid.
        for rho in [-0.1, 1.5, f64::NAN, f64::INFINITY] {
            let err = flow_limit(Model::RandomSequential, rho, 0.5).unwrap_err();
            assert!(matches!(err, Error::OutOfRange { .. }), "{rho}: {err}");
            assert!(rho_ca(Calibration::Linear, rho).is_err(), "{rho}");
        }
        // J(0) = J(1) = 0 (DESIGN.md 2.3, by hand).
        assert_eq!(flow_limit(Model::RandomSequential, 0.0, 0.5).unwrap(), 0.0);
        assert_eq!(flow_limit(Model::RandomSequential, 1.0, 0.5).unwrap(), 0.0);
    }

    #[test]
    fn shipped_values_are_decided_by_the_fast_path_and_ties_beyond_it() {
        // User-visible: J(0.3) at p = 0.9 (parallel) is 0.253018219295430619409...
        // (`asep-oracle table`, 40 proved digits), whose nearest double is
        // 0.2530182192954306; the double-double ball decides it, in both feature sets.
        let (j, level) = shipped_with_level(
            Quantity::FlowUncal,
            Model::Parallel,
            Calibration::Identity,
            0.3f64,
            0.9,
        )
        .unwrap();
        assert_eq!((j, level), (0.2530182192954306, Level::DoubleDouble));
        // rho_ca = rho (2 - rho) at rho = 1 - 2^-27 is 1 - 2^-54 exactly (by hand), the
        // midpoint between 1 - 2^-53 and 1: ties to even gives 1. No ball decides a tie:
        // MPFR or the exact rational does, and without `mpfr` the faithful last resort
        // (which rounds this exact double-double to 1 as well).
        let rho = 1.0 - 2f64.powi(-27);
        let (v, level) = shipped_with_level(
            Quantity::RhoCa,
            Model::RandomSequential,
            Calibration::Linear,
            rho,
            1.0,
        )
        .unwrap();
        assert_eq!(v, 1.0);
        if cfg!(feature = "mpfr") {
            assert!(matches!(level, Level::Mpfr | Level::Exact), "{level:?}");
        } else {
            assert_eq!(level, Level::Faithful);
        }
    }

    #[test]
    fn rho_rw_of_a_users_calibration_is_nan_outside_its_range() {
        // User-visible: the `rho_rw` column of a user's calibration (the documented NaN of
        // `Quantity::eval`) where rho_ca has no preimage, and the preimage where it has
        // one: 0.5 (2 - 0.5) = 0.75, by hand.
        let paper = FnCalibration::new("paper", |rho: f64| 2.0 - rho);
        let v = Quantity::RhoRw.eval(Model::RandomSequential, &paper, &1.5f64, &1.0);
        assert!(v.is_nan(), "{v}");
        let v = Quantity::RhoRw.eval(Model::RandomSequential, &paper, &0.75f64, &1.0);
        assert!((v - 0.5).abs() <= 4.0 * f64::EPSILON, "{v}");
    }

    #[test]
    fn the_table_columns_and_which_depend_on_the_model() {
        // User-visible: the CSV header of the flow tables (DESIGN.md section 5) and that
        // rho_ca, rho_rw are the same for every model and p.
        let names: Vec<&str> = Quantity::ALL.iter().map(|q| q.column()).collect();
        assert_eq!(
            names,
            [
                "rho_ca",
                "rho_rw",
                "flow_uncal",
                "velocity_uncal",
                "flow_cal",
                "velocity_cal"
            ]
        );
        let uses: Vec<bool> = Quantity::ALL.iter().map(|q| q.uses_model()).collect();
        assert_eq!(uses, [false, false, true, true, true, true]);
    }
}
