//! Probe: times the exact solver on one ring and prints its flow and peak memory.
//! Usage: cargo run --release --example solver_probe -- MODEL L N P
use asep_oracle::models::RingRule;
use asep_oracle::ring::{flow_exact, solver};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let rule = RingRule::from_name(&a[1]).unwrap();
    let (l, n): (u32, u32) = (a[2].parse().unwrap(), a[3].parse().unwrap());
    let p = asep_oracle::parse::parse_exact("p", &a[4]).unwrap();
    let t = std::time::Instant::now();
    let s = solver::solve(rule, l, n, &p).unwrap();
    let el = t.elapsed();
    let cf = flow_exact(rule, l as u64, n as u64, &p).unwrap();
    let hwm = std::fs::read_to_string("/proc/self/status")
        .unwrap_or_default()
        .lines()
        .find(|x| x.starts_with("VmHWM"))
        .unwrap_or("")
        .to_string();
    println!(
        "classes {} flow {:?} closed-form {:?} time {:?} {}",
        s.classes.len(),
        s.flow().map(|f| f.to_string()),
        cf.map(|f| f.to_string()),
        el,
        hwm
    );
}
