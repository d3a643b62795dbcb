//! Throughput of the reference lattice (benchmark driver helper, not a test).
//!
//! `cargo run --release --example lattice_throughput -- RULE L RHO P STEPS` prints the
//! site updates per second (L per step; for random-sequential these are elementary
//! updates) from an exact stationary start.
use asep_oracle::lattice::{replica_rng, Coin, Ring};
use asep_oracle::models::RingRule;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let rule = RingRule::from_name(a.get(1).map_or("parallel", |s| s)).unwrap();
    let l: u64 = a.get(2).map_or(1_000_000, |s| s.parse().unwrap());
    let rho: f64 = a.get(3).map_or(0.3, |s| s.parse().unwrap());
    let p: f64 = a.get(4).map_or(0.9, |s| s.parse().unwrap());
    let steps: u64 = a.get(5).map_or(200, |s| s.parse().unwrap());
    let n = (rho * l as f64).round() as usize;
    let mut rng = replica_rng(1);
    let mut ring = Ring::empty(l).unwrap();
    rule.sample(&mut ring, n, p, &mut rng);
    let coin = Coin::new(p).unwrap();
    let t = Instant::now();
    let mut hops = 0u64;
    for _ in 0..steps {
        hops += rule.step(&mut ring, &coin, &mut rng);
    }
    let el = t.elapsed().as_secs_f64();
    println!(
        "rust_{} L={l} steps={steps} flow={:.5} site_updates_per_s={:.4e}",
        rule.cli_name(),
        hops as f64 / (l * steps) as f64,
        (l * steps) as f64 / el
    );
}
