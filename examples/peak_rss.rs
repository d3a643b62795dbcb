//! Peak resident memory (VmHWM from /proc/self/status) of one workload, for the memory
//! targets of issue 3. Run each workload in its own process:
//! `cargo run --release --example peak_rss -- lattice|ring|solver`
//! - lattice: L = 10^8, rho = 0.3, parallel p = 0.9: exact stationary sample + 5 steps,
//!   then shuffled (positions list) on the same ring size;
//! - ring: the 40-digit parallel flow at L = 10^7, N = 3 10^6, p = 0.9;
//! - solver: the exact shuffled solution at L = 10, N = 5, p = 2/5.
use asep_oracle::lattice::{replica_rng, Coin, Ring};
use asep_oracle::models::RingRule;
use rug::Rational;

fn peak_kb() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

fn main() {
    let what = std::env::args().nth(1).unwrap_or_else(|| "lattice".into());
    let t = std::time::Instant::now();
    match what.as_str() {
        "lattice" | "lattice-shuffled" => {
            let rule = if what == "lattice" {
                RingRule::Parallel
            } else {
                RingRule::Shuffled
            };
            let l = 100_000_000u64;
            let n = 30_000_000usize;
            let mut rng = replica_rng(1);
            let mut ring = Ring::empty(l).unwrap();
            rule.sample(&mut ring, n, 0.9, &mut rng);
            let coin = Coin::new(0.9).unwrap();
            let mut hops = 0;
            for _ in 0..5 {
                hops += rule.step(&mut ring, &coin, &mut rng);
            }
            println!(
                "{what}: L = {l}, N = {n}, 5 steps, flow {:.5}",
                hops as f64 / (5.0 * l as f64)
            );
        }
        "ring" => {
            let d = asep_oracle::ring::flow_decimal(
                RingRule::Parallel,
                10_000_000,
                3_000_000,
                &Rational::from((9, 10)),
                40,
            )
            .unwrap()
            .unwrap();
            println!("ring: parallel L = 10^7, N = 3 10^6, p = 9/10: J = {d}");
        }
        "solver" => {
            let s = asep_oracle::ring::solver::solve(
                RingRule::Shuffled,
                10,
                5,
                &Rational::from((2, 5)),
            )
            .unwrap();
            println!(
                "solver: shuffled L = 10, N = 5, p = 2/5: J = {:.12}",
                s.flow().unwrap().to_f64()
            );
        }
        _ => panic!("unknown workload {what}"),
    }
    println!(
        "peak RSS (VmHWM) = {} kB, time {:.2?}",
        peak_kb(),
        t.elapsed()
    );
}
