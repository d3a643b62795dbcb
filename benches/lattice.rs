//! Reference-lattice throughput (criterion). Throughput is in cells per step: site
//! updates for parallel, elementary updates for random-sequential (L per step).
//! The numpy comparison runs in `benches/run_lattice_baseline.sh` (same session).
use asep_oracle::lattice::{replica_rng, Coin, Ring};
use asep_oracle::models::RingRule;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn lattice(c: &mut Criterion) {
    let mut g = c.benchmark_group("lattice_step");
    g.sample_size(20);
    for (rule, l) in [
        (RingRule::Parallel, 1_000_000u64),
        (RingRule::RandomSequential, 1_000_000),
        (RingRule::RandomSequential, 10_000),
    ] {
        let (rho, p) = (0.3, 0.9);
        let mut rng = replica_rng(1);
        let mut ring = Ring::empty(l).unwrap();
        rule.sample(&mut ring, (rho * l as f64) as usize, p, &mut rng);
        let coin = Coin::new(p).unwrap();
        g.throughput(Throughput::Elements(l));
        g.bench_function(format!("{rule}/L={l}/rho=0.3/p=0.9"), |b| {
            b.iter(|| rule.step(&mut ring, &coin, &mut rng))
        });
    }
    g.finish();
}

criterion_group!(benches, lattice);
criterion_main!(benches);
