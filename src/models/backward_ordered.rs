//! Backward-ordered (cluster) update: each cluster of consecutive particles is processed
//! from its front; the front particle hops with probability `p` if the cell ahead is
//! empty, each particle behind hops with probability `p` only if the one directly ahead
//! hopped in this step; each particle moves at most once. Stationary measure: uniform.
//!
//! # Formula
//! `J(r) = p r (1-r) / (1 - p r)`, computed with the denominator `(1-p) + p (1-r)`;
//! `v = p h / ((1-p) + p h)`. Maximum `(1-s)/(1+s) = p / (1+s)^2` at `r* = 1/(1+s)`,
//! `s = sqrt(1-p)`. At `p = 1`, `J = r` for `r < 1` but `J(1) = 0`: the supremum 1 is
//! not attained (Rajewsky et al., J. Stat. Phys. 92 (1998) 151; Brankov, Papoyan,
//! Poghosyan, Priezzhev, Physica A (2006)).

use super::{s_of, LimitLaw, Maximum};
use crate::density::Density;
use crate::scalar::Real;

/// The backward-ordered rule.
pub struct BackwardOrdered;

/// `1 - p r`, as `(1-p) + p h`.
fn denominator<T: Real>(d: &Density<T>, p: &T) -> T {
    (p.one_like() - p) + &(p.clone() * &d.h)
}

/// `J = p r h / den`, the denominator given.
fn flow_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.r * &d.h / den
}

/// `v = p h / den`, the denominator given.
fn velocity_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.h / den
}

impl LimitLaw for BackwardOrdered {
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
        let one = r.one_like();
        p.clone() * r * &(one.clone() - r) / &(one - &(p.clone() * r))
    }
    fn jumps(p: f64) -> Vec<f64> {
        // At p = 1, J = r (1 - r) / (1 - r) -> 1 as r -> 1 but J(1) = 0 (DESIGN.md 2.3,
        // Endpoints); for p < 1 the denominator 1 - p r stays positive.
        if p == 1.0 {
            vec![1.0]
        } else {
            Vec::new()
        }
    }
    fn maximum<T: Real>(p: &T) -> Maximum<T> {
        let s = s_of(p);
        let one_plus_s = p.one_like() + &s;
        Maximum {
            at: Density {
                r: p.one_like() / &one_plus_s,
                h: s.clone() / &one_plus_s,
            },
            flow: p.clone() / &one_plus_s.square(),
            attained: !s.is_exact_zero(),
        }
    }
}

// ---------------------------------------------------------------- finite rings

use super::RingLaw;
use crate::error::Error;
use crate::kernel::{next_cell, occupied, Outcomes, Transition};
use crate::lattice::{Coin, Ring};
use crate::scalar::{Coins, Weight};
use crate::series::{CoinWeight, FiniteFlow, Series, Term};
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// `J_B(L, N) = sum_{k=1}^{N} p^k C(L-k-1, N-k) / C(L, N)` for `0 < N < L` (also the
/// forward-ordered flow, `J_F(L, N) = J_B(L, L-N)`).
///
/// Summed from `k = 1` (term `p N (L-N) / (L (L-1))`) with the ratio
/// `p (N-k) / (L-k-1)`; at `p = 1` the sum is `C(L-1, N-1) / C(L, N) = N / L`
/// (hockey-stick identity).
pub fn backward_finite_flow<W: Weight>(l: u64, n: u64, c: &Coins<W>) -> FiniteFlow<'static, W> {
    if c.q.is_zero() {
        return FiniteFlow::Closed(W::frac(n, l));
    }
    let first =
        c.p.times(&W::int(n))
            .times(&W::int(l - n))
            .over(&W::int(l).times(&W::int(l - 1)));
    FiniteFlow::Scaled {
        factor: first,
        sum: Series {
            n: n - 1,
            ratio: Box::new(move |i| Term::new(CoinWeight::P, (n - i, 1), (l - i - 1, 1))),
            c0: 1,
            slope: 0,
            coins: c.clone(),
        },
    }
}

/// Finite rings (DESIGN.md 2.4).
///
/// # Formula
/// Stationary measure uniform; `J_B(L, N) = sum_{k=1}^{N} p^k C(L-k-1, N-k) / C(L, N)`
/// (`backward_finite_flow`).
///
/// Kernel and step: the clusters are independent; in a cluster of `m` particles the
/// front `j` hop with probability `p^j (1-p)` for `j < m` and `p^m` for `j = m`.
impl RingLaw for BackwardOrdered {
    fn requires_even_l() -> bool {
        false
    }
    fn check_p(_p_is_one: bool, _p_text: &dyn Fn() -> String) -> Result<(), Error> {
        Ok(())
    }
    /// Each particle moves at most once.
    fn max_hops_per_step(_l: u64, n: u64) -> u64 {
        n
    }
    /// At `p = 1` every cluster moves as a whole: `N` hops per step.
    fn is_deterministic(p_is_one: bool) -> bool {
        p_is_one
    }
    /// Uniform placement is the exact stationary measure.
    fn burn_in(_l: u64, _n: u64) -> u64 {
        0
    }
    /// The uniform measure is stationary.
    fn uniform_start_burn_in(_l: u64, _n: u64) -> u64 {
        0
    }
    fn finite_flow<W: Weight>(l: u64, n: u64, c: &Coins<W>) -> Option<FiniteFlow<'static, W>> {
        Some(backward_finite_flow(l, n, c))
    }
    #[cfg(feature = "mpfr")]
    fn stationary_weight(_l: u32, _config: u32, _p: &Rational) -> Option<Rational> {
        Some(Rational::from(1))
    }
    fn kernel<W: Weight>(l: u32, config: u32, c: &Coins<W>) -> Vec<Transition<W>> {
        let mut out: Outcomes<W> = Outcomes::start(config);
        if config.count_ones() == l {
            return out.into_transitions();
        }
        // Cluster fronts: occupied cells with an empty cell ahead.
        for front in (0..l).filter(|&i| occupied(config, i) && !occupied(config, next_cell(i, l))) {
            let mut size = 0;
            let mut cell = front;
            while occupied(config, cell) {
                size += 1;
                cell = (cell + l - 1) % l;
            }
            let mut next = Outcomes::default();
            for (cfg, hops, prob) in out.iter() {
                // The front j particles move: cell front+1 fills, cell front-j+1 empties.
                for j in 0..=size {
                    let pj = if j < size {
                        c.p.pow(j).times(&c.q)
                    } else {
                        c.p.pow(j)
                    };
                    let mut c2 = cfg;
                    if j > 0 {
                        let vacated = (front + l + 1 - j) % l;
                        c2 = (c2 & !(1 << vacated)) | (1 << next_cell(front, l));
                    }
                    next.add(c2, hops + j, prob.times(&pj));
                }
            }
            out = next;
        }
        out.into_transitions()
    }
    fn step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
        let cells = &mut ring.cells;
        let l = cells.len();
        let Some(z) = cells.iter().position(|&c| c == 0) else {
            return 0;
        };
        // Walk backward from the empty cell z: `ahead` is what cell c+1 held at the start
        // of the step: empty (None), a particle that hopped (Some(true)) or stayed.
        let mut ahead: Option<bool> = None;
        let mut hops = 0;
        let mut c = z;
        for _ in 1..l {
            let next = c;
            c = if c == 0 { l - 1 } else { c - 1 };
            if cells[c] == 0 {
                ahead = None;
                continue;
            }
            let may_hop = ahead != Some(false);
            let hop = may_hop && coin.toss(rng);
            if hop {
                cells[c] = 0;
                cells[next] = 1;
                hops += 1;
            }
            ahead = Some(hop);
        }
        hops
    }
    fn sample<R: Rng + ?Sized>(ring: &mut Ring, n: usize, _p: f64, rng: &mut R) -> bool {
        ring.fill_uniform(n, rng);
        true
    }
}

/// Open chains (DESIGN.md 2.8).
pub mod open;

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::*;

    use crate::scalar::ratio as q;

    /// The limit law at a point where every factor differs, exactly: p = 1/2, r = 1/3.
    /// By hand from the module's formula: J = p r (1-r) / (1 - p r) = (1/9) / (5/6) =
    /// 2/15 and v = J / r = p (1-r) / (1 - p r) = (1/3) / (5/6) = 2/5.
    #[test]
    fn the_flow_and_velocity_are_the_formula_at_an_exact_point() {
        let (p, d) = (q(1, 2), Density::of(&q(1, 3)));
        assert_eq!(BackwardOrdered::flow(&d, &p), q(2, 15));
        assert_eq!(BackwardOrdered::velocity(&d, &p), q(2, 5));
        assert_eq!(
            BackwardOrdered::flow_and_velocity(&d, &p),
            (q(2, 15), q(2, 5))
        );
        assert_eq!(BackwardOrdered::flow_naive(&q(1, 3), &p), q(2, 15));
    }

    /// The maximum (module doc): at p = 3/4, s = sqrt(1/4) = 1/2, r* = 1/(1+s) = 2/3 and
    /// J(r*) = p / (1+s)^2 = (3/4) / (9/4) = 1/3 (by hand; the formula above gives
    /// J(2/3) = (3/4)(2/3)(1/3) / (1/2) = 1/3 too), attained; at p = 1, s = 0: the
    /// supremum 1 at r = 1, not attained.
    #[test]
    fn the_maximum_is_the_closed_form_and_is_attained_below_p_one() {
        let m = BackwardOrdered::maximum(&q(3, 4));
        assert_eq!(
            (m.at.r, m.at.h, m.flow, m.attained),
            (q(2, 3), q(1, 3), q(1, 3), true)
        );
        assert_eq!(
            BackwardOrdered::flow(&Density::of(&q(2, 3)), &q(3, 4)),
            q(1, 3)
        );
        let m = BackwardOrdered::maximum(&q(1, 1));
        assert_eq!(
            (m.at.r, m.at.h, m.flow, m.attained),
            (q(1, 1), q(0, 1), q(1, 1), false)
        );
    }

    /// The one jump (DESIGN.md 2.3, Endpoints): at p = 1, J -> 1 as r -> 1 but J(1) = 0;
    /// continuous for p < 1.
    #[test]
    fn the_flow_jumps_at_full_density_only_at_p_one() {
        assert_eq!(BackwardOrdered::jumps(1.0), vec![1.0]);
        assert_eq!(BackwardOrdered::jumps(0.5), Vec::<f64>::new());
    }
}
