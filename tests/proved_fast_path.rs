//! Issue 17 item 5: `proved::prove_decimal` (the pure-Rust `FixedInterval` enclosure
//! first, `SmallExact` for digits that could terminate, MPFR where neither settles)
//! prints exactly the strings of the former MPFR path (`prove_decimal_mpfr`) and of the
//! full `prove`, on every model, calibration and column, at random and adversarial exact
//! inputs and several digit counts. The reference is `prove` itself: the exact
//! evaluation first, then Ziv's loop in MPFR intervals (DESIGN.md section 3).

#![cfg(feature = "mpfr")]
// `x + &y` as the generic formulas write it (their by-reference operators are tested).
#![allow(clippy::op_ref)]

use asep_oracle::proved::{
    fixed_ball_of_rational, fixed_of_rational, prove, prove_decimal, prove_decimal_mpfr, Formula,
};
use asep_oracle::proved::{prove_decimal_with_path, prove_row_decimals_with_paths, DecimalPath};
use asep_oracle::proved::{prove_many_decimals, prove_many_decimals_mpfr};
use asep_oracle::proved::{prove_many_row_decimals, prove_row_decimals, RowAt};
use asep_oracle::proved::{ExtremumAt, ExtremumValue, QuantityAt};
use asep_oracle::scalar::{FixedInterval, Real, SmallExact};
use asep_oracle::{Calibration, Model, Quantity};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rug::Rational;

fn ps(model: Model) -> Vec<Rational> {
    if model == Model::Rule184 {
        vec![Rational::from(1)]
    } else {
        vec![
            Rational::from((9, 10)),
            Rational::from(1),
            Rational::from((1, 3)),
            Rational::from((1, 2)),
            Rational::from((123_456_789, 1_000_000_000)),
        ]
    }
}

/// Densities that stress the decision: the ends, exact binary and decimal values, values
/// near 0 and 1, fractions, and a numerator too large for 128 bits (the MPFR fallback).
fn adversarial_rhos() -> Vec<Rational> {
    let mut v: Vec<Rational> = [
        (0, 1),
        (1, 1),
        (1, 2),
        (1, 4),
        (3, 4),
        (1, 100),
        (1, 7),
        (2, 3),
        (999_999_999, 1_000_000_000),
        (1, 10_000_000),
        (1, 16),
    ]
    .iter()
    .map(|&(n, d)| Rational::from((n, d)))
    .collect();
    v.push(Rational::from((
        1,
        rug::Integer::from(rug::Integer::u_pow_u(10, 30)),
    )));
    v.push(Rational::from((
        1,
        rug::Integer::from(rug::Integer::u_pow_u(3, 90)),
    )));
    v
}

/// Checks one cell; returns (eligible, settled): eligible when the value is irrational,
/// at most 48 digits are asked and the inputs fit the fixed type (the cells the fast path
/// is for), settled when the `FixedInterval` enclosure alone decided the digits.
fn check(cell: &QuantityAt, digits: usize) -> (usize, usize) {
    let fast = prove_decimal(cell, digits);
    let before = prove_decimal_mpfr(cell, digits);
    let full = prove(cell, digits);
    assert_eq!(fast, before, "{cell:?} at {digits} digits");
    assert_eq!(
        fast,
        full.clone().map(|p| p.decimal),
        "{cell:?} at {digits} digits"
    );
    // What `prove_decimal` evaluates first: the ball with a 192-bit midpoint.
    let ball = cell.eval(&|q: &Rational| fixed_ball_of_rational::<3>(q));
    let eligible = digits <= 48
        && fixed_of_rational::<3>(&cell.rho).is_valid()
        && full.is_ok_and(|p| !p.exact);
    let settled = digits <= 48 && ball.decimal_digits(digits).is_some();
    // `prove_decimal` takes the ball's digits exactly where the ball settles them (its
    // fast path, not only its strings: a fallback would print the same digits, slower);
    // beyond 48 digits the ball is not tried and MPFR decides.
    if let Ok((_, path)) = prove_decimal_with_path(cell, digits) {
        assert_eq!(
            path == DecimalPath::Ball,
            settled,
            "{cell:?} at {digits} digits: {path:?}"
        );
        if digits > 48 {
            assert_eq!(path, DecimalPath::Mpfr, "{cell:?} at {digits} digits");
        }
    }
    // The ball's digits, when it settles them, are the interval enclosure's when that
    // settles them too (the same contract, two evaluations).
    let iv = cell.eval(&|q: &Rational| fixed_of_rational::<3>(q));
    if let (Some(b), Some(i)) = (ball.decimal_digits(digits), iv.decimal_digits(digits)) {
        assert_eq!(b, i, "{cell:?} at {digits} digits");
    }
    assert!(!settled || full_is_irrational_or_long(cell, digits));
    (usize::from(eligible), usize::from(eligible && settled))
}

/// A settled cell is never an exact decimal of `digits` or fewer digits.
fn full_is_irrational_or_long(cell: &QuantityAt, digits: usize) -> bool {
    let p = prove(cell, digits).expect("proved");
    !p.exact
        || p.decimal
            .trim_start_matches(['-', '0', '.'])
            .replace('.', "")
            .len()
            >= digits
}

#[test]
fn every_model_calibration_and_column_prints_the_same_strings_as_before() {
    let mut rng = Pcg64::seed_from_u64(20_261_217);
    let (mut cells, mut eligible, mut settled) = (0usize, 0usize, 0usize);
    for &model in Model::ALL {
        for calibration in Calibration::ALL {
            for p in ps(model) {
                let mut rhos: Vec<(Rational, bool)> =
                    adversarial_rhos().into_iter().map(|r| (r, false)).collect();
                for _ in 0..6 {
                    let d: u64 = rng.random_range(1..1_000_000);
                    rhos.push((Rational::from((rng.random_range(0..=d), d)), true));
                }
                for (rho, random) in rhos {
                    for quantity in Quantity::TABLE {
                        let cell = QuantityAt {
                            quantity,
                            model,
                            calibration,
                            rho: rho.clone(),
                            p: p.clone(),
                        };
                        for digits in [5, 17, 40, 48, 60] {
                            let (e, s) = check(&cell, digits);
                            if random {
                                eligible += e;
                                settled += s;
                            }
                            cells += 1;
                        }
                    }
                }
            }
        }
    }
    // 6 models (rule-184: one p) x 3 calibrations x (5 or 1) p x 19 rhos x 5 columns x 5.
    assert_eq!(cells, (5 * 5 + 1) * 3 * 19 * 5 * 5);
    // At the random densities the fast path settles nearly every irrational cell it is
    // for: the exceptions are values within about 2^-150 (relative) of a digit boundary,
    // rare there (the adversarial densities make many on purpose: rho = 1e-30 puts
    // velocity_uncal at 0.8999...9991 + O(1e-61), a hair above a 40-digit grid point).
    // A regression guard on the decision rule, not a speed claim.
    eprintln!(
        "{settled} of {eligible} eligible random cells ({cells} in all) settled by FixedBall"
    );
    assert!(settled * 100 >= eligible * 99, "{settled} of {eligible}");
}

#[test]
fn the_mpfr_fallback_serves_what_the_fixed_path_cannot() {
    // rho = 1/3^90: the denominator does not fit in 128 bits, so the enclosure is
    // undecided and the MPFR path decides; the strings agree all the same.
    let rho = Rational::from((1, rug::Integer::from(rug::Integer::u_pow_u(3, 90))));
    let cell = QuantityAt {
        quantity: Quantity::FlowCal,
        model: Model::Parallel,
        calibration: Calibration::Linear,
        rho: rho.clone(),
        p: Rational::from((9, 10)),
    };
    assert!(!fixed_of_rational::<3>(&rho).is_valid());
    check(&cell, 40);
    // Max calibration at rho = 0: f = min(2, 1/0) divides by an exact zero, undecided
    // in the fixed type; MPFR's infinity gives min(2, inf) = 2.
    let cell = QuantityAt {
        quantity: Quantity::VelocityCal,
        model: Model::Parallel,
        calibration: Calibration::Max,
        rho: Rational::new(),
        p: Rational::from((9, 10)),
    };
    assert!(!cell
        .eval(&|q: &Rational| fixed_of_rational::<3>(q))
        .is_valid());
    check(&cell, 40);
    // More than 48 digits: the fixed type is not tried; 100 digits as before.
    let cell = QuantityAt {
        quantity: Quantity::FlowUncal,
        model: Model::RandomSequential,
        calibration: Calibration::Linear,
        rho: Rational::from((3, 10)),
        p: Rational::from((9, 10)),
    };
    check(&cell, 100);
}

#[test]
fn closed_form_maxima_agree_too() {
    for &model in Model::ALL {
        for calibration in Calibration::ALL {
            for p in ps(model) {
                for value in [ExtremumValue::RhoStar, ExtremumValue::FlowMax] {
                    let f = ExtremumAt {
                        model,
                        calibration,
                        p: p.clone(),
                        value,
                    };
                    for digits in [10, 40] {
                        let fast = prove_decimal(&f, digits);
                        assert_eq!(fast, prove_decimal_mpfr(&f, digits), "{f:?}");
                        assert_eq!(fast, prove(&f, digits).map(|p| p.decimal), "{f:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn decimal_digits_refuses_grid_points_ties_and_wide_enclosures() {
    type F3 = FixedInterval<3>;
    // 0.0199 exactly (rho_ca at rho = 1/100) lies on the 40-digit grid: not settled.
    let x = F3::from_ratio(false, 199, 10_000);
    assert_eq!(x.decimal_digits(40), None);
    // 0.125 to 2 digits is a tie (0.12|5): not settled. To 3 digits it is on the grid.
    let eighth = F3::from_ratio(false, 1, 8);
    assert_eq!(eighth.decimal_digits(2), None);
    assert_eq!(eighth.decimal_digits(3), None);
    // 1/3 settles: 0.333...3 (40 threes), 0.DIGITS x 10^0; -1/3 with the sign.
    let third = F3::from_ratio(false, 1, 3)
        .decimal_digits(40)
        .expect("settled");
    assert_eq!(third.digits, "3".repeat(40));
    assert_eq!((third.negative, third.exp), (false, 0));
    let minus = F3::from_ratio(true, 1, 3)
        .decimal_digits(40)
        .expect("settled");
    assert!(minus.negative);
    // 2/3 rounds up: 0.666...67.
    let two_thirds = F3::from_ratio(false, 2, 3)
        .decimal_digits(40)
        .expect("settled");
    assert_eq!(two_thirds.digits, format!("{}7", "6".repeat(39)));
    // 0.99999...: rounding up would carry into a new decade: refused (MPFR decides).
    let near_one = F3::from_ratio(false, 10u128.pow(30) - 1, 10u128.pow(30));
    assert_eq!(near_one.decimal_digits(20), None);
    // An enclosure about 2^-42 wide around 1/3 (the spread of 1/3 - 1/3, scaled up):
    // it settles 10 digits but not 40.
    let third = F3::from_ratio(false, 1, 3);
    let spread = (third - &third) * &F3::from_f64(2f64.powi(150));
    assert_eq!(spread.sign(), None, "straddles 0");
    let wide = third + &spread;
    assert_eq!(
        wide.decimal_digits(10).map(|d| d.digits),
        Some("3333333333".to_string())
    );
    assert_eq!(wide.decimal_digits(40), None);
    assert_eq!(spread.decimal_digits(5), None, "an interval across 0");
    // Zero and an undecided enclosure never settle digits.
    assert_eq!(F3::from_f64(0.0).decimal_digits(10), None);
    assert_eq!(F3::undecided().decimal_digits(10), None);
}

#[test]
fn small_exact_agrees_with_gmp_rationals_and_gives_up_on_overflow() {
    let mut rng = Pcg64::seed_from_u64(7);
    let small = |q: &Rational| match (q.numer().to_i128(), q.denom().to_u128()) {
        (Some(n), Some(d)) => SmallExact::new(n < 0, n.unsigned_abs(), d),
        _ => SmallExact::undecided(),
    };
    let back = |x: &SmallExact| {
        x.value().map(|(neg, n, d)| {
            let q = Rational::from((rug::Integer::from(n), rug::Integer::from(d)));
            if neg {
                -q
            } else {
                q
            }
        })
    };
    for _ in 0..20_000 {
        let mut r = || {
            let d: i64 = rng.random_range(1..10_000);
            Rational::from((rng.random_range(-20_000..20_000i64), d))
        };
        let (a, b) = (r(), r());
        let (x, y) = (small(&a), small(&b));
        assert_eq!(back(&(x + &y)), Some(Rational::from(&a + &b)));
        assert_eq!(back(&(x - &y)), Some(Rational::from(&a - &b)));
        assert_eq!(back(&(x * &y)), Some(Rational::from(&a * &b)));
        if b != 0 {
            assert_eq!(back(&(x / &y)), Some(Rational::from(&a / &b)));
        } else {
            assert_eq!((x / &y).value(), None, "division by zero gives up");
        }
        let sq = Rational::from(a.square_ref());
        assert_eq!(back(&small(&sq).sqrt()), Some(Rational::from(a.abs_ref())));
        assert_eq!(x.cmp_real(&y), Some(a.cmp(&b)));
    }
    // A non-square root, a negative root and a 128-bit overflow give up.
    assert_eq!(SmallExact::new(false, 2, 1).sqrt().value(), None);
    assert_eq!(SmallExact::new(true, 4, 1).sqrt().value(), None);
    let big = SmallExact::new(false, u128::MAX / 3, 1);
    assert_eq!((big * &big).value(), None);
    assert_eq!((big + &big + &big + &big).value(), None);
    // Terminating decimals in the form of `format::terminating_digits`.
    assert_eq!(
        SmallExact::new(false, 199, 10_000).terminating_digits(),
        Some((false, "199".into(), -1))
    );
    assert_eq!(
        SmallExact::new(true, 5, 2).terminating_digits(),
        Some((true, "25".into(), 1))
    );
    assert_eq!(SmallExact::new(false, 1, 3).terminating_digits(), None);
    assert_eq!(
        SmallExact::new(false, 0, 3).terminating_digits(),
        Some((false, "0".into(), 1))
    );
}

/// `x^3` of one exact input: keeps its sign, so negative inputs reach both fast paths.
struct Cube(Rational);

impl Formula for Cube {
    fn eval<T: Real>(&self, lift: &dyn Fn(&Rational) -> T) -> T {
        let x = lift(&self.0);
        x.clone() * &x * &x
    }
}

#[test]
fn negative_inputs_keep_their_sign_on_both_fast_paths() {
    // (-1/8)^3 = -1/512 = -0.001953125 exactly (SmallExact: it terminates), by hand;
    // (-1/3)^3 = -1/27 to 40 digits (FixedInterval settles it), from Python's
    // `decimal` at prec 40: Decimal(-1) / Decimal(27).
    let exact = Cube(Rational::from((-1, 8)));
    assert_eq!(prove_decimal(&exact, 40).as_deref(), Ok("-0.001953125"));
    let repeating = Cube(Rational::from((-1, 3)));
    assert_eq!(
        prove_decimal(&repeating, 40).as_deref(),
        Ok("-0.03703703703703703703703703703703703703704")
    );
    for f in [exact, repeating] {
        assert_eq!(prove_decimal(&f, 40), prove(&f, 40).map(|p| p.decimal));
        assert_eq!(prove_decimal(&f, 40), prove_decimal_mpfr(&f, 40));
    }
}

#[test]
fn a_row_proved_together_prints_each_cells_own_string() {
    // `table` proves a row's cells from one ball evaluation of the whole row
    // (`prove_row_decimals`); each string must be the one `prove_decimal` gives the cell
    // alone (which the test above ties to `prove`), on every model and calibration, at
    // adversarial and random densities, with and without the ball (more than 48 digits),
    // and on many cores (`prove_many_row_decimals`) in order.
    let mut rng = Pcg64::seed_from_u64(20_261_218);
    let mut rows = Vec::new();
    for &model in Model::ALL {
        for calibration in Calibration::ALL {
            for p in ps(model) {
                let mut rhos = adversarial_rhos();
                for _ in 0..3 {
                    let d: u64 = rng.random_range(1..1_000_000);
                    rhos.push(Rational::from((rng.random_range(0..=d), d)));
                }
                for rho in rhos {
                    rows.push(RowAt {
                        model,
                        calibration,
                        rho,
                        p: p.clone(),
                    });
                }
            }
        }
    }
    for digits in [3, 17, 40, 48, 49] {
        let mut balls = 0;
        let together = prove_many_row_decimals(&rows, digits).expect("proved");
        assert_eq!(together.len(), rows.len());
        for (row, decimals) in rows.iter().zip(&together) {
            let paths = prove_row_decimals_with_paths(row, digits).expect("proved");
            for ((quantity, decimal), (_, path)) in
                Quantity::TABLE.into_iter().zip(decimals).zip(paths)
            {
                // The same string by the same proof as the cell alone (the row's shared
                // ball is the cell's own, so it settles the same cells).
                let alone = prove_decimal_with_path(&row.cell(quantity), digits).expect("proved");
                assert_eq!(
                    (decimal.clone(), path),
                    alone,
                    "{row:?} {quantity:?} {digits}"
                );
                balls += usize::from(path == DecimalPath::Ball);
            }
        }
        eprintln!(
            "{digits} digits: {balls} of {} cells by the ball",
            5 * rows.len()
        );
        if digits > 48 {
            assert_eq!(balls, 0, "the ball is not tried beyond 48 digits");
        } else {
            assert!(
                balls > 2 * rows.len(),
                "{balls} of {} cells by the ball",
                5 * rows.len()
            );
        }
    }
    // A bad digit count is the same named error as for one cell.
    let row = &rows[0];
    for digits in [0, asep_oracle::proved::MAX_DIGITS + 1] {
        assert_eq!(
            prove_row_decimals(row, digits).unwrap_err().to_string(),
            prove_decimal(&row.cell(Quantity::FlowUncal), digits)
                .unwrap_err()
                .to_string()
        );
    }
}

#[test]
fn the_many_cell_forms_agree_cell_by_cell() {
    let cells: Vec<QuantityAt> = (0..=20u64)
        .flat_map(|i| {
            Quantity::TABLE.into_iter().map(move |quantity| QuantityAt {
                quantity,
                model: Model::Parallel,
                calibration: Calibration::Linear,
                rho: Rational::from((i, 20u64)),
                p: Rational::from((9, 10)),
            })
        })
        .collect();
    let fast = prove_many_decimals(&cells, 40).expect("proved");
    let before = prove_many_decimals_mpfr(&cells, 40).expect("proved");
    assert_eq!(fast.len(), cells.len());
    assert_eq!(fast, before);
    for (cell, d) in cells.iter().zip(&fast) {
        assert_eq!(*d, prove(cell, 40).expect("proved").decimal, "{cell:?}");
    }
}

#[test]
fn each_proof_is_reported_where_it_settles_the_cell() {
    let row = |rho: Rational| RowAt {
        model: Model::Parallel,
        calibration: Calibration::Linear,
        rho,
        p: Rational::from((9, 10)),
    };
    // rho = 1/100: rho_ca = 0.01 x 1.99 = 0.0199 exactly (by hand), an exact decimal no
    // ball settles, in 128-bit rationals; J(1/100) by the ball (the digits of `asep-oracle
    // table --model parallel --p 0.9 --points 101 --digits 40`).
    let cells = prove_row_decimals_with_paths(&row(Rational::from((1, 100))), 40).unwrap();
    assert_eq!(cells[0], ("0.0199".to_string(), DecimalPath::SmallExact));
    assert_eq!(
        cells[1],
        (
            "0.008990835116084620348660537814495430247159".to_string(),
            DecimalPath::Ball
        )
    );
    // rho = 10^-30: rho_ca = 2 10^-30 - 10^-60 exactly (by hand), 31 digits, whose
    // denominator 10^60 is beyond 128 bits: GMP's exact value.
    let tiny = Rational::from((1, rug::Integer::from(rug::Integer::u_pow_u(10, 30))));
    let cells = prove_row_decimals_with_paths(&row(tiny), 40).unwrap();
    assert_eq!(
        cells[0],
        (format!("1.{}e-30", "9".repeat(30)), DecimalPath::Exact)
    );
    // rho = 3^-90: its denominator is beyond 128 bits, so no ball is formed: MPFR.
    let beyond = Rational::from((1, rug::Integer::from(rug::Integer::u_pow_u(3, 90))));
    let cells = prove_row_decimals_with_paths(&row(beyond), 40).unwrap();
    assert!(
        cells.iter().all(|(_, path)| *path == DecimalPath::Mpfr),
        "{cells:?}"
    );
}
