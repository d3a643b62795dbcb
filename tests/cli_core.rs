//! The `table` and `extrema` subcommands, run as a user runs them.

#![cfg(feature = "cli")]

use asep_oracle::scalar::Mpfr;
use asep_oracle::{Calibration, Model, Quantity};
use rug::{Float, Rational};

mod common;
use common::oracle;

fn csv_rows(s: &str) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_reader(s.as_bytes());
    r.records()
        .map(|x| x.unwrap().iter().map(|c| c.to_string()).collect())
        .collect()
}

/// The textbook (naive) forms at 2000 bits: algebraically independent of the shipped
/// stable forms, and at that precision the cancellation they suffer (at most ~300 bits for
/// the inputs below) leaves far more than 40 correct digits.
fn independent(q: Quantity, model: Model, rho: &Rational, p: &Rational) -> Float {
    let prec = 2000;
    let rho = Mpfr::from_rational(prec, rho);
    let p = Mpfr::from_rational(prec, p);
    let two = Float::with_val(prec, 2);
    let naive = |r: &Float| model.flow_naive(&Mpfr(r.clone()), &p).0;
    let r_cal = Float::with_val(prec, &rho.0 * (two.clone() - &rho.0));
    let value = match q {
        Quantity::RhoCa => r_cal.clone(),
        Quantity::FlowUncal => naive(&rho.0),
        Quantity::VelocityUncal => naive(&rho.0) / &rho.0,
        Quantity::FlowCal => naive(&r_cal),
        Quantity::VelocityCal => naive(&r_cal) / &rho.0,
        _ => unreachable!("not a table column"),
    };
    value
}

#[test]
fn table_prints_40_correct_digits_for_every_model() {
    let rhos = "1/3,0.29289321881345247559915563789515096071516406231153,0.001,0.5,0.75,0.999999";
    for &model in Model::ALL {
        let p = if model == Model::Rule184 { "1" } else { "0.9" };
        let (code, out, err) = oracle(&[
            "table",
            "--model",
            model.cli_name(),
            "--p",
            p,
            "--rho",
            rhos,
            "--digits",
            "40",
        ]);
        assert_eq!(code, 0, "{err}");
        let rows = csv_rows(&out);
        assert_eq!(rows.len(), 6);
        let p_q = asep_oracle::parse::parse_exact("p", p).unwrap();
        for (row, rho_text) in rows.iter().zip(rhos.split(',')) {
            let rho = asep_oracle::parse::parse_exact("rho", rho_text).unwrap();
            for (i, q) in Quantity::TABLE.iter().enumerate() {
                let printed = &row[3 + i];
                let digits = printed
                    .split('e')
                    .next()
                    .unwrap()
                    .chars()
                    .filter(|c| c.is_ascii_digit())
                    .collect::<String>()
                    .trim_start_matches('0')
                    .len();
                let got = asep_oracle::parse::parse_exact("cell", printed).unwrap();
                let truth = independent(*q, model, &rho, &p_q);
                // |printed - truth| <= half a unit in the 40th significant digit
                // (or the printed value is exact with fewer digits).
                let err = Float::with_val(2000, &got - &truth).abs();
                let unit = Float::with_val(2000, truth.abs_ref())
                    * Float::with_val(2000, Float::i_pow_u(10, 39)).recip();
                let half_unit = unit / 2u32 * Float::with_val(2000, 1.0 + 1e-30);
                assert!(
                    err <= half_unit,
                    "{model} {q:?} rho={rho_text}: printed {printed}, truth {}",
                    truth.to_string_radix(10, Some(45))
                );
                // Fewer than 40 digits claims an exact value: then it must agree with the
                // 2000-bit evaluation to that evaluation's own accuracy (~2^-1900).
                let tiny = Float::with_val(2000, truth.abs_ref()) >> 1900u32;
                assert!(digits == 40 || err <= tiny, "{model} {q:?}: {printed}");
            }
        }
    }
}

#[test]
fn scalar_f64_and_f32_print_the_shipped_values() {
    let (code, out, _) = oracle(&[
        "table",
        "--model",
        "parallel",
        "--p",
        "0.9",
        "--rho",
        "0.3,1e-300",
        "--scalar",
        "f64",
    ]);
    assert_eq!(code, 0);
    let rows = csv_rows(&out);
    let j: f64 = rows[0][4].parse().unwrap();
    assert_eq!(
        j,
        asep_oracle::flow_limit(Model::Parallel, 0.3f64, 0.9).unwrap()
    );
    let q: f64 = rows[1][6].parse().unwrap();
    assert_eq!(
        q,
        asep_oracle::calibrated_flow(Model::Parallel, Calibration::Linear, 1e-300f64, 0.9).unwrap()
    );
    let (code, out, _) = oracle(&[
        "table", "--model", "parallel", "--p", "0.9", "--rho", "0.3", "--scalar", "f32",
    ]);
    assert_eq!(code, 0);
    let rows = csv_rows(&out);
    let j: f32 = rows[0][4].parse().unwrap();
    assert_eq!(
        j,
        asep_oracle::flow_limit(Model::Parallel, 0.3f32, 0.9).unwrap()
    );
}

#[test]
fn json_output_has_the_same_cells() {
    let (_, csv_out, _) = oracle(&["table", "--model", "rule-184", "--points", "3"]);
    let (code, json_out, _) = oracle(&[
        "table", "--model", "rule-184", "--points", "3", "--format", "json",
    ]);
    assert_eq!(code, 0);
    let rows: Vec<serde_json::Map<String, serde_json::Value>> =
        serde_json::from_str(&json_out).unwrap();
    let csv_rows = csv_rows(&csv_out);
    assert_eq!(rows.len(), csv_rows.len());
    assert_eq!(rows[1]["flow_cal"], csv_rows[1][6]);
}

#[test]
fn extrema_reports_rho_star_and_the_unattained_supremum() {
    let (code, out, _) = oracle(&[
        "extrema", "--model", "parallel", "--p", "0.9", "--digits", "50",
    ]);
    assert_eq!(code, 0);
    let rows = csv_rows(&out);
    // DESIGN.md 2.5.
    assert_eq!(
        rows[0][3],
        "0.29289321881345247559915563789515096071516406231153"
    );
    assert_eq!(rows[0][9], "true");
    let (code, out, err) = oracle(&["extrema", "--model", "backward-ordered", "--p", "1"]);
    assert_eq!(code, 0);
    let rows = csv_rows(&out);
    assert_eq!(rows[0][9], "false");
    assert!(err.contains("not attained"), "{err}");
}

#[test]
fn bad_input_exits_2_with_a_message_and_no_output() {
    let cases: &[(&[&str], &str)] = &[
        (&["table", "--model", "parallel", "--p", "0"], "p = 0"),
        (&["table", "--model", "parallel", "--p", "1.5"], "p = 1.5"),
        (&["table", "--model", "parallel", "--p", "nan"], "\"nan\""),
        (&["table", "--model", "parallel", "--p", "abc"], "\"abc\""),
        (&["table", "--model", "rule-184", "--p", "0.9"], "p = 0.9"),
        (
            &["table", "--model", "parallel", "--rho", "0.5,1.2"],
            "rho = 1.2",
        ),
        (
            &["table", "--model", "parallel", "--rho", "-0.1"],
            "rho = -0.1",
        ),
        (&["table", "--model", "parallel", "--rho", "0.5,"], "\"\""),
        (&["table", "--model", "nasch"], "\"nasch\""),
        (
            &["table", "--model", "parallel", "--calibration", "cubic"],
            "\"cubic\"",
        ),
        (
            &["table", "--model", "parallel", "--digits", "0"],
            "digits = 0",
        ),
        (
            &["table", "--model", "parallel", "--digits", "5000"],
            "digits = 5000",
        ),
        (
            &["table", "--model", "parallel", "--points", "1"],
            "points = 1",
        ),
        (&["extrema", "--model", "parallel", "--p", "2"], "p = 2"),
        (
            &["extrema", "--model", "parallel", "--digits", "0"],
            "digits = 0",
        ),
        (&["table"], "--model"),
    ];
    for (args, needle) in cases {
        let (code, out, err) = oracle(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?} printed {out}");
        assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    }
}
