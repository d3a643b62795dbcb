//! Spot values with their sources, in every scalar type.

#![cfg(feature = "mpfr")]

use asep_oracle::extrema::closed_form;
use asep_oracle::proved::{prove, QuantityAt};
use asep_oracle::scalar::{Interval, Mpfr, Real, Wide};
use asep_oracle::{calibrated_flow, flow_limit, Calibration, Model, Quantity};
use rug::{Float, Rational};

/// 1 - 1/sqrt(2) to 50 digits, from DESIGN.md section 2.5 (which checked it by brute
/// force); independently `mpmath.mp.dps = 60; 1 - 1/mp.sqrt(2)` gives the same digits.
const RHO_STAR_50: &str = "0.29289321881345247559915563789515096071516406231153";

fn digits50(x: &Float) -> String {
    let (neg, s, exp) = x.to_sign_string_exp(10, Some(50));
    asep_oracle::format::decimal_from_digits(neg, &s, exp.unwrap() as i64)
}

#[test]
fn rho_star_is_one_minus_one_over_sqrt_two_for_symmetric_models_at_every_p() {
    for &model in Model::ALL.iter().filter(|m| m.is_particle_hole_symmetric()) {
        let ps: &[(i64, i64)] = if model == Model::Rule184 {
            &[(1, 1)]
        } else {
            &[(1, 1), (9, 10), (1, 2), (1, 1000), (1, 3)]
        };
        for &(n, d) in ps {
            let p = Mpfr::from_rational(400, &Rational::from((n, d)));
            let e = closed_form(model, &Calibration::Linear, &p);
            assert_eq!(digits50(&e.rho_star.0), RHO_STAR_50, "{model} p = {n}/{d}");
        }
    }
}

#[test]
fn ordered_rules_rho_star_solves_rho_f_equal_r_star() {
    // DESIGN.md 2.5: r* = 1/(1+s) (backward), s/(1+s) (forward), s = sqrt(1-p);
    // rho* = 1 - sqrt(1 - r*) for the paper's f. At p = 3/4, s = 1/2: r* = 2/3 and 1/3.
    let p = Mpfr::from_rational(400, &Rational::from((3, 4)));
    let one = Float::with_val(400, 1);
    for (model, r_star) in [
        (Model::BackwardOrdered, Rational::from((2, 3))),
        (Model::ForwardOrdered, Rational::from((1, 3))),
    ] {
        let e = closed_form(model, &Calibration::Linear, &p);
        let expected = one.clone() - (one.clone() - Float::with_val(400, &r_star)).sqrt();
        assert_eq!(digits50(&e.rho_star.0), digits50(&expected), "{model}");
        // Maximum flow (1-s)/(1+s) = 1/3 at s = 1/2.
        assert_eq!(
            digits50(&e.flow_max.0),
            digits50(&(one.clone() / 3u32)),
            "{model}"
        );
    }
}

#[test]
fn maximum_flows_match_design_2_5() {
    // DESIGN.md 2.5: random-sequential p/4; parallel (1 - sqrt(1-p))/2; sublattice p/(1+s)^2.
    let prec = 300;
    for (n, d) in [(9, 10), (1, 2), (1, 7)] {
        let q = Rational::from((n, d));
        let p = Mpfr::from_rational(prec, &q);
        let pf = Float::with_val(prec, &q);
        let s = Float::with_val(prec, 1 - pf.clone()).sqrt();
        let cases = [
            (Model::RandomSequential, pf.clone() / 4u32),
            (Model::Parallel, Float::with_val(prec, 1 - &s) / 2u32),
            (
                Model::SublatticeParallel,
                pf.clone() / Float::with_val(prec, 1 + &s).square(),
            ),
        ];
        for (model, expected) in cases {
            let got = model.maximum(&p).flow.0;
            assert_eq!(digits50(&got), digits50(&expected), "{model} p = {n}/{d}");
        }
    }
}

#[test]
fn exact_values_are_printed_exactly() {
    // Random-sequential, rho = 1/2, p = 1/2: J = p/4 = 1/8 exactly; at 2 digits 0.125 is a
    // decimal tie, which intervals could never decide: the exact path prints it whole.
    let cell = QuantityAt {
        quantity: Quantity::FlowUncal,
        model: Model::RandomSequential,
        calibration: Calibration::Linear,
        rho: Rational::from((1, 2)),
        p: Rational::from((1, 2)),
    };
    let v = prove(&cell, 2).unwrap();
    assert!(v.exact);
    assert_eq!(v.decimal, "0.12");
    let v = prove(&cell, 3).unwrap();
    assert_eq!(v.decimal, "0.125");
    assert_eq!(v.nearest_f64, 0.125);
}

#[test]
fn shipped_f64_spot_values() {
    // p/4 at rho = 1/2 (DESIGN.md 2.5), exact in binary.
    assert_eq!(
        flow_limit(Model::RandomSequential, 0.5f64, 0.5).unwrap(),
        0.125
    );
    // Parallel at rho = 1/2, p = 3/4: (1 - sqrt(1/4))/2 = 1/4 exactly.
    assert_eq!(flow_limit(Model::Parallel, 0.5f64, 0.75).unwrap(), 0.25);
    // Rule 184 at the calibrated maximum: Q = 1/2 (rho_ca = 1/2 within an ulp).
    let rho_star = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
    let q = calibrated_flow(Model::Rule184, Calibration::Linear, rho_star, 1.0).unwrap();
    assert!((q - 0.5).abs() <= f64::EPSILON, "{q}");
    // Velocity at rho -> 0 is the free-flow speed; forward-ordered at p = 1 is infinite.
    assert_eq!(
        asep_oracle::velocity_limit(Model::Parallel, 0.0f64, 0.9).unwrap(),
        0.9
    );
    assert_eq!(
        asep_oracle::velocity_limit(Model::ForwardOrdered, 0.0f64, 1.0).unwrap(),
        f64::INFINITY
    );
    // Calibrated velocity at rho -> 0 tends to f(0) v_ca(0) = 2p (DESIGN.md 2.2).
    assert_eq!(
        asep_oracle::calibrated_velocity(Model::RandomSequential, Calibration::Linear, 0.0f64, 0.9)
            .unwrap(),
        1.8
    );
    // DESIGN.md 3: at rho = 2^-1074, v_rw must be 1.8 (Q / rho would give 2).
    assert_eq!(
        asep_oracle::calibrated_velocity(
            Model::RandomSequential,
            Calibration::Linear,
            f64::from_bits(1),
            0.9
        )
        .unwrap(),
        1.8
    );
    // Endpoints: full ring moves nothing; the ordered rules' jumps at p = 1.
    assert_eq!(
        flow_limit(Model::BackwardOrdered, 1.0f64, 1.0).unwrap(),
        0.0
    );
    assert_eq!(
        flow_limit(Model::BackwardOrdered, 0.999f64, 1.0).unwrap(),
        0.999
    );
    assert_eq!(flow_limit(Model::ForwardOrdered, 0.0f64, 1.0).unwrap(), 0.0);
}

#[test]
fn intervals_enclose_the_high_precision_value() {
    // The same generic formula in Interval at 80 bits must contain its MPFR value at 600.
    let rhos = [(1, 3), (1, 1000), (999, 1000), (2, 7), (1, 2)];
    let ps = [(9, 10), (1, 3), (1, 1)];
    for &model in Model::ALL {
        for &(pn, pd) in &ps {
            if model == Model::Rule184 && (pn, pd) != (1, 1) {
                continue;
            }
            let p = Rational::from((pn, pd));
            for &(rn, rd) in &rhos {
                let rho = Rational::from((rn, rd));
                for q in Quantity::ALL {
                    let iv: Interval = q.eval(
                        model,
                        &Calibration::Linear,
                        &Interval::from_rational(80, &rho),
                        &Interval::from_rational(80, &p),
                    );
                    let hi: Mpfr = q.eval(
                        model,
                        &Calibration::Linear,
                        &Mpfr::from_rational(600, &rho),
                        &Mpfr::from_rational(600, &p),
                    );
                    assert!(
                        iv.contains(&hi.0),
                        "{model} {q:?} rho={rho} p={p}: {iv:?} vs {}",
                        hi.0
                    );
                    // And the enclosure is tight. The inputs enter as enclosures of
                    // relative width 2^-80; at rho = 999/1000 the calibrated
                    // h = (1 - rho)^2 has condition number 2 rho / (1 - rho) ~ 2^11, so the
                    // result may be up to ~2^12 times wider than that: bound 2^-68.
                    let width = Float::with_val(80, iv.hi() - iv.lo());
                    let bound = Float::with_val(80, hi.0.abs_ref()) >> 68u32;
                    assert!(
                        width <= bound,
                        "{model} {q:?} rho={rho} p={p}: width {width}"
                    );
                }
            }
        }
    }
}

#[test]
fn one_generic_formula_agrees_in_every_type() {
    // Plain f32 and f64 (the stable form, a few roundings) within 8 epsilons relative,
    // Wide (the shipped working type) within one f64 epsilon, of MPFR at 300 bits; the
    // inputs are exactly representable in f32, so every type sees the same point.
    let rhos = [0.25f32, 0.3, 0.7, 0.01, 0.99];
    let p = 0.875f32;
    for &model in Model::ALL {
        let p = if model == Model::Rule184 { 1.0 } else { p };
        for &rho in &rhos {
            for q in Quantity::TABLE {
                let cal = Calibration::Linear;
                let exact: Mpfr = q.eval(
                    model,
                    &cal,
                    &Mpfr::from_f64(300, rho as f64),
                    &Mpfr::from_f64(300, p as f64),
                );
                let e = exact.0.to_f64();
                let v32: f32 = q.eval(model, &cal, &rho, &p);
                let v64: f64 = q.eval(model, &cal, &(rho as f64), &(p as f64));
                let vw = q.eval(
                    model,
                    &cal,
                    &Wide::from_f64(rho as f64),
                    &Wide::from_f64(p as f64),
                );
                let rel = |x: f64| ((x - e) / e).abs();
                assert!(
                    rel(v32 as f64) < 8.0 * f32::EPSILON as f64,
                    "{model} {q:?} f32 {v32} vs {e}"
                );
                assert!(
                    rel(v64) < 8.0 * f64::EPSILON,
                    "{model} {q:?} f64 {v64} vs {e}"
                );
                let w = Float::with_val(300, vw.to_f64_approx()) - &exact.0;
                assert!(
                    w.to_f64().abs() <= e.abs() * f64::EPSILON,
                    "{model} {q:?} wide"
                );
            }
        }
    }
}

#[test]
fn the_fast_decimal_path_prints_what_prove_prints() {
    // prove_decimal skips the exact evaluation when one enclosure settles the digits; it
    // must give the very string of prove, exact values and ties included.
    use asep_oracle::proved::{prove_decimal, QuantityAt};
    let rhos = [
        "0",
        "1",
        "1/2",
        "0.25",
        "0.1",
        "1/3",
        "0.29289321881345247559915563789515096071516406231153",
        "1e-30",
        "0.999",
    ];
    let ps = ["1", "0.5", "0.9", "3/4", "1e-9"];
    let mut checked = 0;
    for &model in Model::ALL {
        for p in ps {
            if model == Model::Rule184 && p != "1" {
                continue;
            }
            for rho in rhos {
                for quantity in Quantity::TABLE {
                    let cell = QuantityAt {
                        quantity,
                        model,
                        calibration: Calibration::Linear,
                        rho: asep_oracle::parse::parse_exact("rho", rho).unwrap(),
                        p: asep_oracle::parse::parse_exact("p", p).unwrap(),
                    };
                    for digits in [2, 3, 17, 40] {
                        assert_eq!(
                            prove_decimal(&cell, digits).unwrap(),
                            prove(&cell, digits).unwrap().decimal,
                            "{model} p={p} rho={rho} {quantity:?} digits={digits}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert_eq!(checked, 26 * 9 * 5 * 4);
}
