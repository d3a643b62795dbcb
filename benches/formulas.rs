//! Criterion benchmarks (issue 6 item 3; DESIGN.md section 7: results are checked before
//! they are timed).
//!
//! - `f64/*`, `f32/*`: one formula (`parallel/flow_cal/linear`) over 1000 fixed inputs,
//!   naive vs stable vs shipped.
//! - `mpfr/*`: the same stable generic formula in MPFR at 64 .. 4096 bits; `interval/*`:
//!   the interval enclosure at 64, 256 and 4096 bits.
//! - `proved_table`: `proved::prove` over a 101-point table of all columns (parallel,
//!   p = 9/10, 40 digits): the stand-in for golden-table generation, and the in-process
//!   counterpart of benches/mpmath_compare.sh; `..._rows_*` is what `table` runs
//!   (`proved::prove_many_row_decimals`: `prove_decimal`'s path with a row's first ball
//!   evaluated once), `..._decimals_*` each cell alone (`proved::prove_decimal`, what
//!   `table` ran before), `..._decimals_mpfr_*` the MPFR path before issue 17 item 5
//!   (`proved::prove_decimal_mpfr`), timed side by side.
//!
//! Run: `cargo bench --bench formulas` (about half a minute); read `docs/benchmarks.md`.

use asep_oracle::accuracy::{enclosure, evaluate, judge, Form, Formula, REFERENCE_BITS};
use asep_oracle::proved::{
    prove, prove_decimal, prove_decimal_mpfr, prove_many, prove_many_decimals,
    prove_many_decimals_mpfr, prove_many_row_decimals, prove_row_decimals, QuantityAt, RowAt,
};
use asep_oracle::scalar::{Interval, Mpfr};
use asep_oracle::{Calibration, Model, Quantity};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rug::{Float, Rational};
use std::hint::black_box;
use std::time::Duration;

const INPUTS: usize = 1000;

fn formula() -> Formula {
    Formula::new(Quantity::FlowCal, Model::Parallel, Calibration::Linear)
}

/// 1000 fixed inputs: rho = (i + 0.5) / 1000, p = 0.9 (exact f64 values).
fn grid() -> Vec<(f64, f64)> {
    (0..INPUTS)
        .map(|i| ((i as f64 + 0.5) / INPUTS as f64, 0.9))
        .collect()
}

fn ieee(c: &mut Criterion) {
    let f = formula();
    let points = grid();
    // Checked first: the shipped value is the correctly rounded one at a hand-picked
    // point (at every point: tests/accuracy_contract.rs and docs/rounding.md).
    let shipped = evaluate(&f, Form::Shipped, 0.3f64, 0.9);
    let verdict = judge(&f, 0.3, 0.9, [shipped], [Some(0.5)]).expect("decided");
    assert_eq!(shipped, verdict.expected, "{} ulp", verdict.errors[0]);
    let mut group = c.benchmark_group("f64");
    group.throughput(Throughput::Elements(INPUTS as u64));
    for form in Form::ALL {
        group.bench_function(form.name(), |b| {
            b.iter(|| {
                let mut s = 0.0;
                for &(rho, p) in &points {
                    s += evaluate(&f, form, black_box(rho), black_box(p));
                }
                s
            })
        });
    }
    group.finish();
    let points32: Vec<(f32, f32)> = points.iter().map(|&(r, p)| (r as f32, p as f32)).collect();
    let mut group = c.benchmark_group("f32");
    group.throughput(Throughput::Elements(INPUTS as u64));
    for form in Form::ALL {
        group.bench_function(form.name(), |b| {
            b.iter(|| {
                let mut s = 0.0f32;
                for &(rho, p) in &points32 {
                    s += evaluate(&f, form, black_box(rho), black_box(p));
                }
                s
            })
        });
    }
    group.finish();
}

fn multiprecision(c: &mut Criterion) {
    let f = formula();
    let points: Vec<(f64, f64)> = grid().into_iter().step_by(10).collect();
    // The proved enclosure at the reference precision (its lower end stands for the value
    // in the relative-error checks: the enclosure is about 2^-150 wide).
    let reference = enclosure(&f, 0.3, 0.9, REFERENCE_BITS);
    let exact = reference.lo().clone();
    let mut group = c.benchmark_group("mpfr");
    group.throughput(Throughput::Elements(points.len() as u64));
    for bits in [64u32, 128, 256, 1024, 4096] {
        let eval = |rho: f64, p: f64| {
            f.quantity.eval(
                f.model,
                &f.calibration,
                &Mpfr::from_f64(bits, rho),
                &Mpfr::from_f64(bits, p),
            )
        };
        // Checked first: agrees with the 160-bit reference to about min(bits, 160) bits.
        let v = eval(0.3, 0.9).0;
        let rel = Float::with_val(200, &v - &exact).abs() / &exact;
        assert!(
            rel < 2f64.powi(-(bits.min(160) as i32) + 8),
            "{bits} bits: {rel}"
        );
        group.bench_function(bits.to_string(), |b| {
            b.iter(|| {
                for &(rho, p) in &points {
                    black_box(eval(black_box(rho), p));
                }
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("interval");
    group.throughput(Throughput::Elements(points.len() as u64));
    for bits in [64u32, 256, 4096] {
        let eval = |rho: f64, p: f64| {
            f.quantity.eval(
                f.model,
                &f.calibration,
                &Interval::from_f64(bits, rho),
                &Interval::from_f64(bits, p),
            )
        };
        // Checked first: below the reference's 160 bits the enclosure contains it; above,
        // both ends agree with it to about 150 bits.
        let iv = eval(0.3, 0.9);
        assert!(iv.is_valid(), "{bits} bits");
        if bits < 160 {
            // Both enclose the value, so they overlap.
            assert!(
                iv.lo() <= reference.hi() && reference.lo() <= iv.hi(),
                "{bits} bits"
            );
        } else {
            for end in [iv.lo(), iv.hi()] {
                let rel = Float::with_val(200, end - &exact).abs() / &exact;
                assert!(rel < 2f64.powi(-150), "{bits} bits: {rel}");
            }
        }
        group.bench_function(bits.to_string(), |b| {
            b.iter(|| {
                for &(rho, p) in &points {
                    black_box(eval(black_box(rho), p));
                }
            })
        });
    }
    group.finish();
}

fn proved_table(c: &mut Criterion) {
    let p = Rational::from((9, 10));
    let cells: Vec<QuantityAt> = (0..=100u64)
        .flat_map(|i| Quantity::TABLE.into_iter().map(move |q| (i, q)))
        .map(|(i, quantity)| QuantityAt {
            quantity,
            model: Model::Parallel,
            calibration: Calibration::Linear,
            rho: Rational::from((i, 100u64)),
            p: p.clone(),
        })
        .collect();
    // Checked first: rho = 1/100, flow_uncal, from `asep-oracle table --model parallel
    // --p 0.9 --points 101 --digits 40` (and benches/mpmath_table.py agrees).
    let check = prove(&cells[5 + 1], 40).expect("proved");
    assert_eq!(
        check.decimal,
        "0.008990835116084620348660537814495430247159"
    );
    let mut group = c.benchmark_group("proved_table");
    group.throughput(Throughput::Elements(cells.len() as u64));
    group.bench_function("parallel_p0.9_101x5_40digits", |b| {
        b.iter(|| {
            for cell in &cells {
                black_box(prove(black_box(cell), 40).expect("proved"));
            }
        })
    });
    // What `table` and `golden` run: the same cells on all cores.
    let many = prove_many(&cells, 40).expect("proved");
    assert_eq!(many[6].decimal, check.decimal);
    group.bench_function("parallel_p0.9_101x5_40digits_all_cores", |b| {
        b.iter(|| black_box(prove_many(black_box(&cells), 40).expect("proved")))
    });
    // What `table` ran before the rows: the decimals only (same strings, checked), each cell by
    // `prove_decimal` (issue 17 item 5: the pure-Rust `FixedInterval` enclosure first,
    // `SmallExact` for the cells whose digits could terminate, MPFR only where neither
    // settles).
    let decimals = prove_many_decimals(&cells, 40).expect("proved");
    assert!(decimals.iter().zip(&many).all(|(d, p)| *d == p.decimal));
    group.bench_function("parallel_p0.9_101x5_40digits_decimals_all_cores", |b| {
        b.iter(|| black_box(prove_many_decimals(black_box(&cells), 40).expect("proved")))
    });
    // What `table` runs now: the same strings (checked), a row's cells from one ball
    // evaluation of the row (`prove_many_row_decimals`).
    let rows: Vec<RowAt> = (0..=100u64)
        .map(|i| RowAt {
            model: Model::Parallel,
            calibration: Calibration::Linear,
            rho: Rational::from((i, 100u64)),
            p: p.clone(),
        })
        .collect();
    let by_rows = prove_many_row_decimals(&rows, 40).expect("proved");
    assert!(by_rows.iter().flatten().eq(decimals.iter()));
    group.bench_function("parallel_p0.9_101x5_40digits_rows_all_cores", |b| {
        b.iter(|| black_box(prove_many_row_decimals(black_box(&rows), 40).expect("proved")))
    });
    group.bench_function("parallel_p0.9_101x5_40digits_rows_one_thread", |b| {
        b.iter(|| {
            for row in &rows {
                black_box(prove_row_decimals(black_box(row), 40).expect("proved"));
            }
        })
    });
    group.bench_function("parallel_p0.9_101x5_40digits_decimals_one_thread", |b| {
        b.iter(|| {
            for cell in &cells {
                black_box(prove_decimal(black_box(cell), 40).expect("proved"));
            }
        })
    });
    // The "before" of issue 17 item 5, timed in the same run: `prove_decimal_mpfr`, the
    // MPFR path that `table` ran until then (same strings, checked).
    let before = prove_many_decimals_mpfr(&cells, 40).expect("proved");
    assert_eq!(before, decimals);
    group.bench_function(
        "parallel_p0.9_101x5_40digits_decimals_mpfr_all_cores",
        |b| b.iter(|| black_box(prove_many_decimals_mpfr(black_box(&cells), 40).expect("proved"))),
    );
    group.bench_function(
        "parallel_p0.9_101x5_40digits_decimals_mpfr_one_thread",
        |b| {
            b.iter(|| {
                for cell in &cells {
                    black_box(prove_decimal_mpfr(black_box(cell), 40).expect("proved"));
                }
            })
        },
    );
    group.finish();
}

fn golden_tables(c: &mut Criterion) {
    // Checked first: the generated files are the committed golden/ byte for byte.
    let files = asep_oracle::golden::generate().expect("golden tables");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("golden");
    assert_eq!(
        asep_oracle::golden::check(&dir, &files).expect("golden dir"),
        None
    );
    let mut group = c.benchmark_group("golden");
    group.throughput(Throughput::Elements(files.len() as u64));
    group.bench_function("generate_all_files", |b| {
        b.iter(|| black_box(asep_oracle::golden::generate().expect("golden tables")))
    });
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
}

criterion_group! {
    name = benches;
    config = config();
    targets = ieee, multiprecision, proved_table, golden_tables
}
criterion_main!(benches);
