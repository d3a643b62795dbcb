//! Parallel update (Nagel-Schreckenberg with vmax = 1): every particle whose cell ahead
//! is empty at the start of the step hops, independently, with probability `p`.
//!
//! # Formula
//! `J(r) = (1 - sqrt(1 - 4 p r (1-r))) / 2`, computed as
//! `J = 2 p r h / (1 + sqrt(D))`, `D = (1 - 2r)^2 + 4 (1-p) r h`, `h = 1 - r`;
//! `v = 2 p h / (1 + sqrt(D))`. Maximum `(1 - s)/2 = p / (2 (1 + s))` at `r = 1/2`,
//! `s = sqrt(1 - p)` (Schadschneider and Schreckenberg, J. Phys. A 26 (1993) L679).

use super::{s_of, LimitLaw, Maximum};
use crate::density::Density;
use crate::scalar::Real;

/// The parallel rule.
pub struct Parallel;

/// `1 + sqrt(D)`, `D = (h - r)^2 + 4 (1-p) r h`: a sum of non-negative terms.
fn one_plus_sqrt_discriminant<T: Real>(d: &Density<T>, p: &T) -> T {
    let q = p.one_like() - p;
    let diff = d.h.clone() - &d.r;
    let disc = diff.square() + &(q * &d.r * &d.h * &p.int(4));
    p.one_like() + &disc.sqrt()
}

/// `J = 2 p r h / den`, the denominator given.
fn flow_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.r * &d.h * &p.int(2) / den
}

/// `v = 2 p h / den`, the denominator given.
fn velocity_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.h * &p.int(2) / den
}

impl LimitLaw for Parallel {
    const TAKES_P: bool = true;
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        flow_over(d, p, &one_plus_sqrt_discriminant(d, p))
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        velocity_over(d, p, &one_plus_sqrt_discriminant(d, p))
    }
    fn flow_and_velocity<T: Real>(d: &Density<T>, p: &T) -> (T, T) {
        let den = one_plus_sqrt_discriminant(d, p);
        (flow_over(d, p, &den), velocity_over(d, p, &den))
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        let one = r.one_like();
        let x = p.clone() * r * &(one.clone() - r) * &r.int(4);
        (one.clone() - &(one - &x).sqrt()) / &r.int(2)
    }
    fn jumps(_p: f64) -> Vec<f64> {
        // Continuous on [0, 1] for every p (min(r, 1 - r) at p = 1).
        Vec::new()
    }
    fn maximum<T: Real>(p: &T) -> Maximum<T> {
        let half = p.one_like() / &p.int(2);
        let s = s_of(p);
        Maximum {
            at: Density {
                r: half.clone(),
                h: half,
            },
            flow: p.clone() / &((p.one_like() + &s) * &p.int(2)),
            attained: true,
        }
    }
}

// ---------------------------------------------------------------- finite rings

use super::RingLaw;
use crate::error::Error;
#[cfg(feature = "mpfr")]
use crate::kernel::rpow;
use crate::kernel::{next_cell, occupied, Outcomes, Transition};
use crate::lattice::{sample_log_concave, uniform_below, Coin, Ring};
use crate::scalar::{Coins, Weight};
use crate::series::{CoinWeight, FiniteFlow, Series, Term};
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// The ratio `b_i / b_{i-1}` of the parallel weights `b_i = a_k (1-p)^i`, `k = kmax - i`,
/// `a_k = C(N,k) C(M-1,k-1)`: `(1-p) k (k-1) / ((N-k+1)(M-k+1))` with `k = kmax - i + 1`.
fn weight_ratio(n: u64, m: u64, q: f64, i: u64) -> f64 {
    let k = (n.min(m) - i + 1) as f64;
    q * k * (k - 1.0) / ((n as f64 - k + 1.0) * (m as f64 - k + 1.0))
}

/// The exact one-step kernel of the parallel rule: every movable particle (empty cell
/// ahead at the start of the step) hops independently with probability `p`.
pub fn parallel_kernel<W: Weight>(l: u32, config: u32, c: &Coins<W>) -> Vec<Transition<W>> {
    let movable: Vec<u32> = (0..l)
        .filter(|&i| occupied(config, i) && !occupied(config, next_cell(i, l)))
        .collect();
    let mut out = Outcomes::default();
    for subset in 0u32..(1 << movable.len()) {
        let mut next = config;
        for (b, &i) in movable.iter().enumerate() {
            if (subset >> b) & 1 == 1 {
                next = (next & !(1 << i)) | (1 << next_cell(i, l));
            }
        }
        let k = subset.count_ones();
        let prob = c.p.pow(k).times(&c.q.pow(movable.len() as u32 - k));
        out.add(next, k, prob);
    }
    out.into_transitions()
}

/// The parallel step, written plainly (the reference for [`parallel_step`]): left to
/// right, a particle whose cell ahead was empty at the start of the step hops with
/// probability `p`; a particle that just hopped is skipped; cell 0's start state is
/// remembered for the particle in cell `L-1`. Coins are drawn for the movable particles
/// in increasing cell order.
pub fn parallel_step_plain<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
    let l = ring.cells.len();
    if l < 2 {
        return 0;
    }
    let cell0_at_start = ring.cells[0];
    plain_from(&mut ring.cells, 0, cell0_at_start, coin, rng)
}

/// The plain loop from cell `i` to the end (cell `i` is known to hold its start state).
fn plain_from<R: Rng + ?Sized>(
    cells: &mut [u8],
    mut i: usize,
    cell0_at_start: u8,
    coin: &Coin,
    rng: &mut R,
) -> u64 {
    let l = cells.len();
    let mut hops = 0;
    while i < l {
        if cells[i] == 1 {
            let (j, ahead_empty) = if i + 1 == l {
                (0, cell0_at_start == 0)
            } else {
                (i + 1, cells[i + 1] == 0)
            };
            if ahead_empty && coin.toss(rng) {
                cells[i] = 0;
                cells[j] = 1;
                hops += 1;
                i += 2;
                continue;
            }
        }
        i += 1;
    }
    hops
}

/// Bit `j` = byte `j` of 8 bytes that are each 0 or 1 (the multiply places byte `j` at
/// bit `56 + j` with no carries: every partial product is a distinct power of two).
#[inline]
fn pack8(b: &[u8]) -> u64 {
    let x = u64::from_le_bytes(b.try_into().expect("8 bytes"));
    x.wrapping_mul(0x0102_0408_1020_4080) >> 56
}

/// The parallel step on the lattice (also rule-184's, with `p = 1`), the same as
/// [`parallel_step_plain`] draw for draw (tested), 64 cells at a time: the start-state
/// occupation of a block is packed into a word, the movable particles are
/// `occ & !ahead`, coins are drawn for them in increasing order, and only the cells that
/// change are written. A particle that moved into the next block's first cell is masked
/// out of that block's start state.
pub fn parallel_step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
    let cells = &mut ring.cells;
    let l = cells.len();
    if l < 128 {
        return parallel_step_plain(ring, coin, rng);
    }
    let cell0_at_start = cells[0];
    let blocks = l / 64;
    let mut moved_in = false;
    let mut hops = 0u64;
    for b in 0..blocks {
        let base = 64 * b;
        let block = &cells[base..base + 64];
        let mut occ = 0u64;
        for k in 0..8 {
            occ |= pack8(&block[8 * k..8 * k + 8]) << (8 * k);
        }
        if moved_in {
            occ &= !1;
        }
        let next_first = if base + 64 < l {
            cells[base + 64]
        } else {
            cell0_at_start
        };
        let ahead = (occ >> 1) | ((next_first as u64) << 63);
        let mut movable = occ & !ahead;
        let mut hop = 0u64;
        while movable != 0 {
            let t = movable.trailing_zeros();
            movable &= movable - 1;
            if coin.toss(rng) {
                hop |= 1 << t;
            }
        }
        moved_in = hop >> 63 == 1;
        hops += hop.count_ones() as u64;
        while hop != 0 {
            let t = hop.trailing_zeros() as usize;
            hop &= hop - 1;
            cells[base + t] = 0;
            let j = base + t + 1;
            cells[if j == l { 0 } else { j }] = 1;
        }
    }
    let start = 64 * blocks + moved_in as usize;
    hops + plain_from(cells, start, cell0_at_start, coin, rng)
}

/// Finite rings (DESIGN.md 2.4).
///
/// # Formula
/// Stationary weight `(1-p)^{n0}`, `n0` = particles whose cell ahead is occupied. With
/// `M = L - N`, `kmax = min(N, M)`, `a_k = C(N,k) C(M-1,k-1)`, `w_k = (1-p)^(kmax-k)`:
/// `J = (p/L) sum_k k a_k w_k / sum_k a_k w_k`, `k = 1..kmax` (at `p = 1`: `kmax / L`).
/// Summed from `k = kmax` down with the term ratio
/// `(1-p) k (k-1) / ((N-k+1)(M-k+1))`.
///
/// Sampler: `k` with probability proportional to `a_k w_k`, then which `k` particles
/// have non-zero gaps (uniform), a uniform composition of `M` into `k` positive gaps,
/// and one uniform offset in `0..L` for every position.
impl RingLaw for Parallel {
    fn requires_even_l() -> bool {
        false
    }
    fn check_p(_p_is_one: bool, _p_text: &dyn Fn() -> String) -> Result<(), Error> {
        Ok(())
    }
    /// Each hop needs a particle and the empty cell ahead: at most `min(N, L-N)`.
    fn max_hops_per_step(l: u64, n: u64) -> u64 {
        n.min(l.saturating_sub(n))
    }
    /// At `p = 1` (rule 184) every step after the transient moves `min(N, L-N)`.
    fn is_deterministic(p_is_one: bool) -> bool {
        p_is_one
    }
    /// The sampler is exact.
    fn burn_in(_l: u64, _n: u64) -> u64 {
        0
    }
    /// The stationary measure is not uniform: ten KPZ relaxation times.
    fn uniform_start_burn_in(l: u64, _n: u64) -> u64 {
        super::kpz_burn_in(l)
    }
    /// `p N (L - N) / (L (L - 1))`: a particle of a uniform configuration has an empty
    /// front cell with probability `(L - N) / (L - 1)`. It lies below the stationary flow
    /// (parallel's stationary state is less jammed than a uniform one), so a transient from
    /// a uniform start biases the flow down.
    fn uniform_start_first_step_flow(l: u64, n: u64, p: f64) -> Option<f64> {
        let (l, n) = (l as f64, n as f64);
        Some(p * n * (l - n) / (l * (l - 1.0)))
    }
    fn finite_flow<W: Weight>(l: u64, n: u64, c: &Coins<W>) -> Option<FiniteFlow<'static, W>> {
        let m = l - n;
        let kmax = n.min(m);
        let ratio = move |i: u64| {
            let k = kmax - i + 1;
            Term::new(CoinWeight::Q, (k, k - 1), (n - k + 1, m - k + 1))
        };
        let series = |c0: i64, slope: i64| Series {
            n: kmax - 1,
            ratio: Box::new(ratio),
            c0,
            slope,
            coins: c.clone(),
        };
        Some(FiniteFlow::Ratio {
            factor: c.p.over(&W::int(l)),
            num: series(kmax as i64, -1),
            den: series(1, 0),
        })
    }
    #[cfg(feature = "mpfr")]
    fn stationary_weight(l: u32, config: u32, p: &Rational) -> Option<Rational> {
        let n0 = (0..l)
            .filter(|&i| occupied(config, i) && occupied(config, next_cell(i, l)))
            .count() as u32;
        Some(rpow(&(1 - p.clone()), n0))
    }
    fn kernel<W: Weight>(l: u32, config: u32, c: &Coins<W>) -> Vec<Transition<W>> {
        parallel_kernel(l, config, c)
    }
    fn step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
        parallel_step(ring, coin, rng)
    }
    fn sample<R: Rng + ?Sized>(ring: &mut Ring, n: usize, p: f64, rng: &mut R) -> bool {
        let l = ring.cells.len();
        ring.cells.fill(0);
        let (nn, m) = (n as u64, (l - n) as u64);
        let kmax = nn.min(m);
        if kmax == 0 {
            // N = 0 or N = L: the one configuration (the draw below needs k >= 1).
            ring.cells.fill((n == l) as u8);
            ring.recount();
            return true;
        }
        let q = 1.0 - p;
        let k = kmax - sample_log_concave(kmax - 1, |i| weight_ratio(nn, m, q, i), rng);
        // Walk the particles in gap order: particle j has a non-zero gap with the
        // sequential-selection probability (needed / left); a non-zero gap's length is
        // read off k - 1 cut points chosen the same way among the M - 1 slots.
        let offset = uniform_below(rng, l as u64) as usize;
        let (mut gaps_needed, mut cuts_needed, mut slots_left) = (k, k - 1, m - 1);
        let mut pos = offset;
        for j in 0..nn {
            ring.cells[pos] = 1;
            let has_gap = gaps_needed > 0 && uniform_below(rng, nn - j) < gaps_needed;
            let mut gap = 0usize;
            if has_gap {
                gaps_needed -= 1;
                gap = 1;
                loop {
                    if slots_left == 0 {
                        break;
                    }
                    let cut = cuts_needed > 0 && uniform_below(rng, slots_left) < cuts_needed;
                    slots_left -= 1;
                    if cut {
                        cuts_needed -= 1;
                        break;
                    }
                    gap += 1;
                }
            }
            pos = (pos + 1 + gap) % l;
        }
        ring.recount();
        true
    }
}

/// Open chains (DESIGN.md 2.8).
pub mod open;

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::*;
    use crate::kernel::configurations;

    #[test]
    fn the_first_step_flow_of_a_uniform_start_is_the_kernel_average() {
        // E[hops of one step] over the uniform measure on the C(L, N) configurations,
        // from the exact kernel, must be L times the closed form p N (L-N) / (L (L-1)).
        let p = Rational::from((3, 5));
        for l in 3..=9u32 {
            for n in 1..l {
                let configs = configurations(l, n).unwrap();
                let mut hops = Rational::new();
                for &c in &configs {
                    for t in Parallel::kernel(l, c, &Coins::exact(&p)) {
                        hops += Rational::from(&t.prob * t.hops);
                    }
                }
                let exact = hops / configs.len() as u32 / l;
                let closed = Parallel::uniform_start_first_step_flow(l as u64, n as u64, 0.6)
                    .expect("parallel knows it");
                assert!(
                    (closed - exact.to_f64()).abs() <= 1e-15,
                    "L = {l}, N = {n}: {closed} vs {}",
                    exact.to_f64()
                );
            }
        }
    }
}
