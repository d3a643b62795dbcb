//! Certify a simulator of your own through the Rust API.
//!
//! The simulator below is a minimal parallel-update (Nagel-Schreckenberg, vmax = 1)
//! ring written from the definition (DESIGN.md 2.3), with its own cells and its own
//! generator: it shares no code with the crate's reference lattice. It starts from a
//! uniform placement, so it runs its own burn-in of `10 L^1.5` steps (DESIGN.md 2.4,
//! "Relaxation") before counting hops.
//!
//! Run: `cargo run --release --example certify_own_simulator`

use asep_oracle::certify::{certify, Budget, Replica, RingPoint, DEFAULT_ALPHA};
use asep_oracle::RingRule;
use rand::Rng;
use rand_pcg::Pcg64;
use rug::Rational;

/// One replica: uniform start, burn-in, then the hops of `r.steps` parallel steps.
fn my_parallel_simulator(r: &Replica<'_>) -> u64 {
    let (l, n) = (r.point.l as usize, r.point.n as usize);
    let mut rng = Pcg64::new(r.seed as u128, 0xDA3E_39CB_94B9_5BDB);
    let uniform = |rng: &mut Pcg64| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    // Uniform placement: shuffle n ones into l cells (Fisher-Yates).
    let mut cells: Vec<u8> = (0..l).map(|i| (i < n) as u8).collect();
    for i in (1..l).rev() {
        let j = ((rng.next_u64() as u128 * (i as u128 + 1)) >> 64) as usize;
        cells.swap(i, j);
    }
    let mut next = cells.clone();
    let mut step = |cells: &mut Vec<u8>, next: &mut Vec<u8>| {
        next.copy_from_slice(cells);
        let mut hops = 0;
        for i in 0..l {
            let ahead = (i + 1) % l;
            if cells[i] == 1 && cells[ahead] == 0 && uniform(&mut rng) < r.p {
                next[i] = 0;
                next[ahead] = 1;
                hops += 1;
            }
        }
        std::mem::swap(cells, next);
        hops
    };
    let burn_in = 10 * (l as f64).powf(1.5).ceil() as u64;
    for _ in 0..burn_in.max(r.burn_in) {
        step(&mut cells, &mut next);
    }
    (0..r.steps).map(|_| step(&mut cells, &mut next)).sum()
}

fn main() {
    let points = [
        RingPoint::new(RingRule::Parallel, 20, 6, Rational::from((3, 4))).unwrap(),
        RingPoint::new(RingRule::Parallel, 30, 15, Rational::from((1, 2))).unwrap(),
    ];
    let mut simulator = my_parallel_simulator;
    let cert = certify(
        &mut simulator,
        &points,
        &Budget::DEFAULT,
        2024,
        DEFAULT_ALPHA,
    )
    .expect("valid points and budget");
    print!("{}", cert.summary());
    cert.assert_certified();
    println!("my simulator is certified");
}
