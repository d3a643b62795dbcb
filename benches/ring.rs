//! Exact finite rings (criterion): the streamed 40-digit decimal against L (10^3 to 10^7),
//! the exact fraction at L = 10^4 (binary splitting), and the exact solver at L = 10.
//! Checked before timed: the decimals at L <= 10^4 are the rounding of the exact
//! fraction, and the one at L = 10^6 is the value `asep-oracle ring --model parallel
//! --L 1000000 --N 300000 --p 0.9 --digits 40` printed when this bench was written.
use asep_oracle::models::RingRule;
use asep_oracle::proved::from_exact_rational;
use asep_oracle::ring::{flow_decimal, flow_exact, solver};
use criterion::{criterion_group, criterion_main, Criterion};
use rug::Rational;

fn ring(c: &mut Criterion) {
    let p = Rational::from((9, 10));
    let mut g = c.benchmark_group("ring");
    g.sample_size(10);
    for l in [1_000u64, 10_000] {
        let exact = flow_exact(RingRule::Parallel, l, 3 * l / 10, &p)
            .unwrap()
            .unwrap();
        let decimal = flow_decimal(RingRule::Parallel, l, 3 * l / 10, &p, 40)
            .unwrap()
            .unwrap();
        assert_eq!(decimal, from_exact_rational(exact, 40).decimal, "L = {l}");
    }
    assert_eq!(
        flow_decimal(RingRule::Parallel, 1_000_000, 300_000, &p, 40)
            .unwrap()
            .unwrap(),
        "0.2530182967543822960067174742805988522812"
    );
    for l in [1_000u64, 10_000, 100_000, 1_000_000] {
        g.bench_function(
            format!("decimal40_against_L/parallel/L={l}/rho=0.3/p=0.9"),
            |b| b.iter(|| flow_decimal(RingRule::Parallel, l, 3 * l / 10, &p, 40).unwrap()),
        );
    }
    for rule in [
        RingRule::Parallel,
        RingRule::BackwardOrdered,
        RingRule::SublatticeParallel,
    ] {
        g.bench_function(format!("decimal40/{rule}/L=1e6/N=3e5/p=0.9"), |b| {
            b.iter(|| flow_decimal(rule, 1_000_000, 300_000, &p, 40).unwrap())
        });
    }
    g.bench_function("exact/parallel/L=1e4/N=3e3/p=0.9", |b| {
        b.iter(|| flow_exact(RingRule::Parallel, 10_000, 3_000, &p).unwrap())
    });
    g.bench_function("decimal40/parallel/L=1e7/N=5e6/p=0.9", |b| {
        b.iter(|| flow_decimal(RingRule::Parallel, 10_000_000, 5_000_000, &p, 40).unwrap())
    });
    let p = Rational::from((2, 5));
    for rule in [RingRule::Parallel, RingRule::Shuffled] {
        g.bench_function(format!("solver/{rule}/L=10/N=5/p=2/5"), |b| {
            b.iter(|| solver::solve(rule, 10, 5, &p).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, ring);
criterion_main!(benches);
