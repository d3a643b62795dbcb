//! Sublattice-parallel update (L even): all bonds `(2j, 2j+1)` in parallel, then all
//! bonds `(2j+1, 2j+2)`; the flow counts the hops of the full step.
//!
//! # Formula
//! `J(r) = (2 - p - sqrt((2-p)^2 - 4 p^2 r (1-r))) / p`, computed as
//! `J = 4 p r h / (2 - p + sqrt(4 (1-p) + p^2 (1-2r)^2))`; `v = 4 p h / (...)`.
//! Maximum `(1-s)^2 / p = p / (1+s)^2` at `r = 1/2`, `s = sqrt(1-p)`; at `p = 1`,
//! `J = 2 min(r, 1-r)` (Rajewsky et al., J. Stat. Phys. 92 (1998) 151).

use super::{s_of, LimitLaw, Maximum};
use crate::density::Density;
use crate::scalar::Real;

/// The sublattice-parallel rule.
pub struct SublatticeParallel;

/// `2 - p + sqrt(4 (1-p) + p^2 (h - r)^2)`.
fn denominator<T: Real>(d: &Density<T>, p: &T) -> T {
    let q = p.one_like() - p;
    let diff = d.h.clone() - &d.r;
    let disc = q * &p.int(4) + &(p.clone().square() * &diff.square());
    (p.int(2) - p) + &disc.sqrt()
}

/// `J = 4 p r h / den`, the denominator given.
fn flow_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.r * &d.h * &p.int(4) / den
}

/// `v = 4 p h / den`, the denominator given.
fn velocity_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.h * &p.int(4) / den
}

impl LimitLaw for SublatticeParallel {
    const TAKES_P: bool = true;
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        flow_over(d, p, &denominator(d, p))
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        velocity_over(d, p, &denominator(d, p))
    }
    fn flow_and_velocity<T: Real>(d: &Density<T>, p: &T) -> (T, T) {
        let den = denominator(d, p);
        (flow_over(d, p, &den), velocity_over(d, p, &den))
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        let two_minus_p = r.int(2) - p;
        let disc = two_minus_p.clone().square()
            - &(p.clone().square() * r * &(r.one_like() - r) * &r.int(4));
        (two_minus_p - &disc.sqrt()) / p
    }
    fn jumps(_p: f64) -> Vec<f64> {
        // Continuous on [0, 1] for every p (2 min(r, 1 - r) at p = 1).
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
            flow: p.clone() / &(p.one_like() + &s).square(),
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
use crate::lattice::{sample_log_concave, Coin, Ring};
use crate::scalar::{Coins, Weight};
use crate::series::{CoinWeight, FiniteFlow, Series, Term};
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// The ratio `d_i / d_{i-1}` of the weights `d_i = C(m,k) C(m,N-k) (1-p)^i`,
/// `k = K - i`, `K = min(m, N)`: `(1-p) k (m-N+k) / ((m-k+1)(N-k+1))`, `k = K - i + 1`.
fn even_count_ratio(m: u64, n: u64, q: f64, i: u64) -> f64 {
    let k = (m.min(n) - i + 1) as f64;
    let (m, n) = (m as f64, n as f64);
    q * k * (m - n + k) / ((m - k + 1.0) * (n - k + 1.0))
}

/// One half-step: every bond `(i, i+1)` with `i = parity mod 2` in parallel.
fn half_step<R: Rng + ?Sized>(cells: &mut [u8], parity: usize, coin: &Coin, rng: &mut R) -> u64 {
    let l = cells.len();
    let mut hops = 0;
    let mut i = parity;
    while i < l {
        let j = if i + 1 == l { 0 } else { i + 1 };
        if cells[i] == 1 && cells[j] == 0 && coin.toss(rng) {
            cells[i] = 0;
            cells[j] = 1;
            hops += 1;
        }
        i += 2;
    }
    hops
}

fn half_kernel<W: Weight>(l: u32, from: &Outcomes<W>, parity: u32, c: &Coins<W>) -> Outcomes<W> {
    let mut out = Outcomes::default();
    for (cfg, hops, prob) in from.iter() {
        let bonds: Vec<u32> = (0..l)
            .filter(|&i| i % 2 == parity && occupied(cfg, i) && !occupied(cfg, next_cell(i, l)))
            .collect();
        for subset in 0u32..(1 << bonds.len()) {
            let mut next = cfg;
            for (b, &i) in bonds.iter().enumerate() {
                if (subset >> b) & 1 == 1 {
                    next = (next & !(1 << i)) | (1 << next_cell(i, l));
                }
            }
            let k = subset.count_ones();
            let pr = c.p.pow(k).times(&c.q.pow(bonds.len() as u32 - k));
            out.add(next, hops + k, prob.times(&pr));
        }
    }
    out
}

/// Finite rings (DESIGN.md 2.4), `L` even, measured just before the even half-step.
///
/// # Formula
/// Stationary weight `(1-p)^{-n_even}` (rescaled here to `(1-p)^{K - n_even}`,
/// `K = min(m, N)`, so that `p = 1` stays finite), `m = L/2`, `y = 1/(1-p)`:
/// `J = p sum_k C(m-1,k-1) C(m-1,N-k) y^k / sum_k C(m,k) C(m,N-k) y^k` per full step;
/// summed from `k = K` down, the leading terms' ratio is `min(N, L-N) / m`.
///
/// Sampler: `k` (particles on even cells) with probability proportional to
/// `C(m,k) C(m,N-k) y^k`, then `k` uniform even cells and `N-k` uniform odd cells.
impl RingLaw for SublatticeParallel {
    fn check_p(_p_is_one: bool, _p_text: &dyn Fn() -> String) -> Result<(), Error> {
        Ok(())
    }
    /// `min(N, L-N)` per half step, two half steps.
    fn max_hops_per_step(l: u64, n: u64) -> u64 {
        n.min(l.saturating_sub(n)).saturating_mul(2)
    }
    /// At `p = 1`, `2 min(N, L-N)` hops per full step after the transient.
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
    /// Bonds `(2j, 2j+1)` and `(2j+1, 2j+2)` alternate: `L` even.
    fn requires_even_l() -> bool {
        true
    }
    fn finite_flow<W: Weight>(l: u64, n: u64, c: &Coins<W>) -> Option<FiniteFlow<'static, W>> {
        let m = l / 2;
        let big_k = m.min(n);
        let den = Series {
            n: big_k - (n.saturating_sub(m)),
            ratio: Box::new(move |i| {
                let k = big_k - i + 1;
                Term::new(CoinWeight::Q, (k, m + k - n), (m - k + 1, n - k + 1))
            }),
            c0: 1,
            slope: 0,
            coins: c.clone(),
        };
        let num = Series {
            n: big_k - (n + 1).saturating_sub(m).max(1),
            ratio: Box::new(move |i| {
                let k = big_k - i + 1;
                Term::new(
                    CoinWeight::Q,
                    (k - 1, m + k - 1 - n),
                    (m - k + 1, n - k + 1),
                )
            }),
            c0: 1,
            slope: 0,
            coins: c.clone(),
        };
        Some(FiniteFlow::Ratio {
            factor: c.p.times(&W::frac(n.min(l - n), m)),
            num,
            den,
        })
    }
    #[cfg(feature = "mpfr")]
    fn stationary_weight(l: u32, config: u32, p: &Rational) -> Option<Rational> {
        let n = config.count_ones();
        let n_even = (0..l)
            .filter(|&i| i % 2 == 0 && occupied(config, i))
            .count() as u32;
        Some(rpow(&(1 - p.clone()), (l / 2).min(n) - n_even))
    }
    fn kernel<W: Weight>(l: u32, config: u32, c: &Coins<W>) -> Vec<Transition<W>> {
        let even = half_kernel(l, &Outcomes::start(config), 0, c);
        half_kernel(l, &even, 1, c).into_transitions()
    }
    fn step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
        half_step(&mut ring.cells, 0, coin, rng) + half_step(&mut ring.cells, 1, coin, rng)
    }
    fn sample<R: Rng + ?Sized>(ring: &mut Ring, n: usize, p: f64, rng: &mut R) -> bool {
        let l = ring.cells.len();
        let m = l / 2;
        let (mu, nu) = (m as u64, n as u64);
        let big_k = mu.min(nu);
        let low = nu.saturating_sub(mu);
        let q = 1.0 - p;
        let k = if n == 0 || n == l {
            big_k
        } else {
            big_k - sample_log_concave(big_k - low, |i| even_count_ratio(mu, nu, q, i), rng)
        } as usize;
        ring.place_uniform_among(0, 2, m, k, rng);
        ring.place_uniform_among(1, 2, m, n - k, rng);
        true
    }
}

/// Open chains (DESIGN.md 2.8).
pub mod open;

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::*;
    use crate::kernel::configurations;
    use crate::scalar::Exact;
    use std::collections::BTreeMap;

    fn q(a: i64, b: i64) -> Rational {
        Rational::from((a, b))
    }

    fn ex((a, b): (i64, i64)) -> Exact {
        Exact::new(q(a, b))
    }

    /// `(p, r, J, v)` at points where `4 (1-p) + p^2 (1-2r)^2` is the square of a rational
    /// (`p = 3/4`: `1 + (3/4)^2 (1-2r)^2`, a Pythagorean triple at `1 - 2r = 5/9`; `p = 8/9`:
    /// `(2/3)^2 (1 + (4/3)^2 (1-2r)^2)` at `1 - 2r = 9/16`; `p = 1`: `(1-2r)^2`), so that
    /// both forms are exact rationals. `J` from DESIGN.md 2.3's textbook form
    /// `(2 - p - sqrt((2-p)^2 - 4 p^2 r (1-r))) / p` in exact fractions (Python's
    /// `fractions.Fraction`, by hand at `r = 1/2`: `p / (1+s)^2`, `s = sqrt(1-p)`, DESIGN.md
    /// 2.5; at `p = 1`: `2 min(r, 1-r)`), `v = J / r`.
    #[allow(clippy::type_complexity)]
    const EXACT_POINTS: [((i64, i64), (i64, i64), (i64, i64), (i64, i64)); 8] = [
        ((3, 4), (1, 2), (1, 3), (2, 3)),
        ((3, 4), (2, 9), (2, 9), (1, 1)),
        ((3, 4), (7, 9), (2, 9), (2, 7)),
        ((8, 9), (1, 2), (1, 2), (1, 1)),
        ((8, 9), (7, 32), (5, 16), (10, 7)),
        ((8, 9), (25, 32), (5, 16), (2, 5)),
        ((1, 1), (1, 4), (1, 2), (2, 1)),
        ((1, 1), (3, 4), (1, 2), (2, 3)),
    ];

    #[test]
    fn the_stable_and_textbook_flows_and_the_velocity_are_exact_at_rational_points() {
        for (p, r, j, v) in EXACT_POINTS {
            let (p, r, j, v) = (ex(p), ex(r), ex(j), ex(v));
            let d = Density::of(&r);
            let at = format!("p = {p:?}, r = {r:?}");
            assert_eq!(SublatticeParallel::flow(&d, &p), j, "{at}");
            assert_eq!(SublatticeParallel::velocity(&d, &p), v, "{at}");
            assert_eq!(
                SublatticeParallel::flow_and_velocity(&d, &p),
                (j.clone(), v),
                "{at}"
            );
            assert_eq!(SublatticeParallel::flow_naive(&r, &p), j, "{at}");
        }
    }

    #[test]
    fn the_flow_has_no_jump() {
        // DESIGN.md 2.3 "Endpoints": J(0) = J(1) = 0, and the flow tends to 0 at both ends
        // (J <= 4 p r (1-r) / (2 - p) from the stable form), so no density is a jump.
        for p in [(1, 2), (3, 4), (1, 1)] {
            let pe = ex(p);
            for r in [(0, 1), (1, 1)] {
                let zero = SublatticeParallel::flow(&Density::of(&ex(r)), &pe);
                assert_eq!(zero, ex((0, 1)), "p = {p:?}, r = {r:?}");
            }
            let pf = p.0 as f64 / p.1 as f64;
            for r in [1e-9, 1.0 - 1e-9] {
                let j = SublatticeParallel::flow(&Density::of(&r), &pf);
                assert!(
                    j > 0.0 && j <= 4.0 * pf * 1e-9 / (2.0 - pf),
                    "p = {pf}, r = {r}: {j}"
                );
            }
            assert!(SublatticeParallel::jumps(pf).is_empty(), "p = {pf}");
        }
    }

    #[test]
    fn one_particle_on_four_cells_moves_as_by_hand() {
        // By hand: from cell 0, the even bond (0,1) hops with prob p, then the odd bond
        // (1,2) with prob p: cell 0 (q), cell 1 (p q, 1 hop), cell 2 (p^2, 2 hops). From
        // cell 1, the even half-step cannot move it (bond (0,1) has it ahead), the odd
        // bond (1,2) hops with prob p.
        let p = q(2, 3);
        let c = Coins::exact(&p);
        let set = |t: Vec<Transition<Rational>>| -> BTreeMap<(u32, u32), Rational> {
            t.into_iter().map(|t| ((t.next, t.hops), t.prob)).collect()
        };
        let from0 = BTreeMap::from([
            ((0b0001, 0), q(1, 3)),
            ((0b0010, 1), q(2, 9)),
            ((0b0100, 2), q(4, 9)),
        ]);
        assert_eq!(set(SublatticeParallel::kernel(4, 0b0001, &c)), from0);
        let from1 = BTreeMap::from([((0b0010, 0), q(1, 3)), ((0b0100, 1), q(2, 3))]);
        assert_eq!(set(SublatticeParallel::kernel(4, 0b0010, &c)), from1);
        // From cell 3 the odd bond (3, 0) wraps around the ring: cell 0, one hop.
        let from3 = BTreeMap::from([((0b1000, 0), q(1, 3)), ((0b0001, 1), q(2, 3))]);
        assert_eq!(set(SublatticeParallel::kernel(4, 0b1000, &c)), from3);
    }

    /// The stationary weights of every configuration of `N` particles on `L` cells.
    fn weights(l: u32, n: u32, p: &Rational) -> BTreeMap<u32, Rational> {
        configurations(l, n)
            .unwrap()
            .into_iter()
            .map(|c| (c, SublatticeParallel::stationary_weight(l, c, p).unwrap()))
            .collect()
    }

    #[test]
    fn the_stationary_weight_is_invariant_under_the_exact_kernel_up_to_p_one() {
        // DESIGN.md 2.4: weight (1-p)^{-n_even}, rescaled to (1-p)^{K - n_even} so that
        // p = 1 stays finite; checked here against the kernel itself: sum_c w(c) K(c, c')
        // = w(c') for every c', and the weights are not all 0 (at p = 1 they sit on the
        // configurations with K particles on even cells, which the step maps onto
        // themselves).
        for l in [2u32, 4, 6, 8] {
            for n in 0..=l {
                for p in [q(1, 3), q(3, 4), q(1, 1)] {
                    let c = Coins::exact(&p);
                    let w = weights(l, n, &p);
                    let mut image: BTreeMap<u32, Rational> = BTreeMap::new();
                    for (&from, wf) in &w {
                        let out = SublatticeParallel::kernel(l, from, &c);
                        let total: Rational = out.iter().map(|t| &t.prob).sum();
                        assert_eq!(total, 1, "L = {l}, N = {n}, p = {p}: row {from:b}");
                        for t in out {
                            *image.entry(t.next).or_default() += t.prob * wf;
                        }
                    }
                    for (cfg, wc) in &w {
                        let got = image.get(cfg).cloned().unwrap_or_default();
                        assert_eq!(&got, wc, "L = {l}, N = {n}, p = {p}: {cfg:b}");
                    }
                    assert!(w.values().any(|x| *x != 0), "L = {l}, N = {n}, p = {p}");
                }
            }
        }
    }

    #[test]
    fn the_finite_flow_is_the_mean_hop_count_under_the_stationary_weight() {
        // J = sum_c w(c) E[hops | c] / (L sum_c w(c)), from the exact kernel and the weight
        // (invariant, test above), against the closed form of DESIGN.md 2.4.
        for l in [2u32, 4, 6, 8] {
            for n in 1..l {
                for p in [q(1, 3), q(3, 4), q(1, 1)] {
                    let c = Coins::exact(&p);
                    let (mut hops, mut z) = (Rational::new(), Rational::new());
                    for (from, wf) in weights(l, n, &p) {
                        for t in SublatticeParallel::kernel(l, from, &c) {
                            hops += Rational::from(&t.prob * &wf) * t.hops;
                        }
                        z += wf;
                    }
                    let mean = hops / z / l;
                    let closed = SublatticeParallel::finite_flow(l as u64, n as u64, &c)
                        .expect("sublattice-parallel has a closed form")
                        .exact();
                    assert_eq!(closed, mean, "L = {l}, N = {n}, p = {p}");
                }
            }
        }
    }
}
