//! Exact finite rings (criterion): the streamed 40-digit decimal at L = 10^6, the exact
//! fraction at L = 10^4 (binary splitting), and the exact solver at L = 10.
use asep_oracle::models::RingRule;
use asep_oracle::ring::{flow_decimal, flow_exact, solver};
use criterion::{criterion_group, criterion_main, Criterion};
use rug::Rational;

fn ring(c: &mut Criterion) {
    let p = Rational::from((9, 10));
    let mut g = c.benchmark_group("ring");
    g.sample_size(10);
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
