//! Closed-form extrema against their independent numerical location (DESIGN.md 2.5).

#![cfg(feature = "mpfr")]

use asep_oracle::extrema::{closed_form, numeric};
use asep_oracle::scalar::Mpfr;
use asep_oracle::{Calibration, Model};
use rug::{Float, Rational};

/// |a - b| <= |b| 2^-(bits - 8), the agreement the issue asks for at 256 bits and more.
fn agree(a: &Float, b: &Float, bits: u32) -> bool {
    let diff = Float::with_val(bits, a - b).abs();
    let scale = Float::with_val(bits, b.abs_ref()).max(&Float::with_val(bits, 1e-300));
    diff <= scale >> (bits - 8)
}

fn ps(model: Model) -> Vec<Rational> {
    if model == Model::Rule184 {
        return vec![Rational::from(1)];
    }
    let mut v: Vec<Rational> = [(9, 10), (1, 2), (1, 10), (3, 4), (999, 1000)]
        .iter()
        .map(|&(n, d)| Rational::from((n, d)))
        .collect();
    // p down to 1e-30.
    v.push(asep_oracle::parse::parse_exact("p", "1e-30").unwrap());
    v.push(Rational::from((1, 1_000_000)));
    v
}

#[test]
fn numeric_location_agrees_with_the_closed_form() {
    for bits in [256u32, 1024] {
        for &model in Model::ALL {
            for cal in Calibration::ALL {
                for p in ps(model) {
                    let pm = Mpfr::from_rational(bits, &p);
                    let c = closed_form(model, &cal, &pm);
                    let n = numeric(model, &cal, &pm, bits);
                    assert!(c.attained, "{model} p={p}: attained for p < 1");
                    assert!(
                        agree(&n.rho_star.0, &c.rho_star.0, bits),
                        "{model} {cal:?} p={p} bits={bits}: rho* {} vs {}",
                        n.rho_star.0,
                        c.rho_star.0
                    );
                    assert!(
                        agree(&n.flow_max.0, &c.flow_max.0, bits),
                        "{model} {cal:?} p={p} bits={bits}: J* {} vs {}",
                        n.flow_max.0,
                        c.flow_max.0
                    );
                }
            }
        }
    }
}

#[test]
fn ordered_rules_at_p_one_report_an_unattained_supremum() {
    let bits = 256;
    let one = Mpfr::from_f64(bits, 1.0);
    for model in [Model::BackwardOrdered, Model::ForwardOrdered] {
        for cal in Calibration::ALL {
            let c = closed_form(model, &cal, &one);
            assert!(!c.attained, "{model}");
            assert_eq!(c.flow_max.0, 1, "{model}: supremum 1");
            let n = numeric(model, &cal, &one, bits);
            // The numerical search ends at the domain end where the supremum is approached;
            // near rho = 1 the slope loses half the digits (see extrema::numeric).
            let tol = Float::with_val(bits, 1) >> (bits / 2 - 8);
            let d = Float::with_val(bits, &n.rho_star.0 - &c.rho_star.0).abs();
            assert!(
                d <= tol,
                "{model} {cal:?}: {} vs {}",
                n.rho_star.0,
                c.rho_star.0
            );
            let d = Float::with_val(bits, &n.flow_max.0 - &c.flow_max.0).abs();
            assert!(d <= tol, "{model} {cal:?}: {} vs 1", n.flow_max.0);
        }
    }
    // Backward at p = 1: rho* is 1 with the paper's f, and 1/2 with f = min(2, 1/rho).
    let c = closed_form(Model::BackwardOrdered, &Calibration::Max, &one);
    assert_eq!(c.rho_star.0, 0.5);
    let c = closed_form(Model::ForwardOrdered, &Calibration::Linear, &one);
    assert_eq!(c.rho_star.0, 0);
}
