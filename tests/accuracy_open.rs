//! The open-chain limit formulas in the accuracy report (issue 14 item 3,
//! `src/accuracy/open.rs`): the shipped f32/f64 values are the correctly rounded values
//! of the proved reference (issue 17), and the naive forms show the cancellations the
//! stable forms remove (so the report can tell them apart).

// The accuracy report needs the proved reference (MPFR).
#![cfg(feature = "mpfr")]

use asep_oracle::accuracy::open::{measure_open, open_inputs, OpenFormula, OpenQuantity};
use asep_oracle::accuracy::rounding::audit_open;
use asep_oracle::models::open_law::OpenRule;

/// Random inputs per formula and type: the full report (docs/accuracy-open.md) uses
/// 20,000; this keeps the test to a few seconds.
const SAMPLES: usize = 300;

#[test]
fn shipped_open_limit_formulas_are_correctly_rounded() {
    for f in OpenFormula::all() {
        let m64 = measure_open::<f64>(&f, &open_inputs::<f64>(&f, SAMPLES, 7)).unwrap();
        let m32 = measure_open::<f32>(&f, &open_inputs::<f32>(&f, SAMPLES, 7)).unwrap();
        for m in [m64, m32] {
            assert!(m.samples > SAMPLES, "{}: {} inputs", f.name(), m.samples);
            // The tolerance table's entry: correctly rounded, at most half an ulp.
            let tol = asep_oracle::accuracy::open_tolerance(asep_oracle::accuracy::Form::Shipped);
            assert_eq!(tol, Some(0.5));
            assert!(
                m.max_ulp[2] <= 0.5,
                "{} {}: shipped {} ulp at {:?}",
                f.name(),
                m.ty,
                m.max_ulp[2],
                m.worst[2]
            );
        }
        // The value itself: every shipped value is the correctly rounded one (the audit
        // against the proved reference at the same inputs, other seed).
        for a in [
            audit_open::<f64>(&f, SAMPLES, 8, 2),
            audit_open::<f32>(&f, SAMPLES, 8, 2),
        ] {
            assert!(a.samples > SAMPLES, "{}: {} inputs", a.name, a.samples);
            assert_eq!(a.misrounded, 0, "{} {}: {:?}", a.name, a.ty, a.examples);
        }
    }
}

#[test]
fn naive_critical_rate_cancels_as_p_goes_to_zero_and_the_stable_one_does_not() {
    // alpha_c = 1 - sqrt(1 - p) loses every digit for small p in f64 (DESIGN.md 3: the
    // stable form is p / (1 + sqrt(1 - p))); at p = 2^-30 the naive f64 value is off by
    // about 2^-31 relative, i.e. millions of ulps.
    let f = OpenFormula {
        rule: OpenRule::Parallel,
        quantity: OpenQuantity::CriticalRate,
    };
    let (v, _) = f.judge(0.0f64, 2f64.powi(-30)).unwrap();
    assert!(v.errors[0] > 1e6, "naive: {}", v.errors[0]);
    assert!(v.errors[1] <= 2.0, "stable: {}", v.errors[1]);
    assert!(v.errors[2] <= 0.5, "shipped: {}", v.errors[2]);
}

#[test]
fn open_inputs_reach_the_critical_rate_and_stay_in_the_phase() {
    // The x -> alpha_c edge is sampled (a few ulps below alpha_c(p)) and every input of an
    // LD quantity lies strictly inside LD (decided exactly).
    let f = OpenFormula {
        rule: OpenRule::BackwardOrdered,
        quantity: OpenQuantity::LowDensityCurrent,
    };
    let pts = open_inputs::<f64>(&f, 50, 3);
    let near = pts.iter().filter(|(x, p)| {
        let ac = p / (1.0 + (1.0 - p).sqrt());
        (ac - x) / ac < 1e-14
    });
    assert!(near.count() >= 50, "points near alpha_c");
    assert!(pts.iter().all(|&(x, p)| f.defined_at(x, p)));
}
