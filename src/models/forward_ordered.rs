//! Forward-ordered update: each particle advances `min(G, gap)` cells, `gap` the empty
//! cells ahead at the start of the step, `G` geometric with `P(G >= k) = p^k` (the
//! backward rule seen from the holes). Stationary measure: uniform.
//!
//! # Formula
//! `J(r) = p r (1-r) / (1 - p (1-r))`, computed with the denominator `(1-p) + p r`;
//! `v = p h / ((1-p) + p r)`, which is `+inf` at `r = 0` when `p = 1` (a lone particle
//! crosses its whole gap). Maximum `p / (1+s)^2` at `r* = s/(1+s)`, `s = sqrt(1-p)`; at
//! `p = 1`, `J = 1 - r` for `r > 0` but `J(0) = 0`: the supremum 1 is not attained.

use super::{s_of, LimitLaw, Maximum};
use crate::density::Density;
use crate::scalar::Real;

/// The forward-ordered rule.
pub struct ForwardOrdered;

/// `1 - p (1-r)`, as `(1-p) + p r`.
fn denominator<T: Real>(d: &Density<T>, p: &T) -> T {
    (p.one_like() - p) + &(p.clone() * &d.r)
}

/// `J = p r h / den`, the denominator given.
fn flow_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.r * &d.h / den
}

/// `v = p h / den`, the denominator given.
fn velocity_over<T: Real>(d: &Density<T>, p: &T, den: &T) -> T {
    p.clone() * &d.h / den
}

impl LimitLaw for ForwardOrdered {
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
        let h = one.clone() - r;
        p.clone() * r * &h / &(one - &(p.clone() * &h))
    }
    fn jumps(p: f64) -> Vec<f64> {
        // At p = 1, J = r h / (1 - h) -> 1 as r -> 0 but J(0) = 0 (DESIGN.md 2.3,
        // Endpoints); for p < 1 the denominator 1 - p h stays positive.
        if p == 1.0 {
            vec![0.0]
        } else {
            Vec::new()
        }
    }
    fn maximum<T: Real>(p: &T) -> Maximum<T> {
        let s = s_of(p);
        let one_plus_s = p.one_like() + &s;
        Maximum {
            at: Density {
                r: s.clone() / &one_plus_s,
                h: p.one_like() / &one_plus_s,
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
use crate::series::FiniteFlow;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// Finite rings (DESIGN.md 2.4).
///
/// # Formula
/// Stationary measure uniform; `J_F(L, N) = J_B(L, L-N)`
/// (`super::backward_ordered::backward_finite_flow`).
///
/// Kernel and step: each particle independently advances `d = min(G, gap)` cells,
/// `gap` = empty cells ahead at the start of the step, `P(d >= k) = p^k` for
/// `k <= gap`; hops count cells moved.
impl RingLaw for ForwardOrdered {
    fn requires_even_l() -> bool {
        false
    }
    fn check_p(_p_is_one: bool, _p_text: &dyn Fn() -> String) -> Result<(), Error> {
        Ok(())
    }
    /// At most every gap crossed: `L - N`.
    fn max_hops_per_step(l: u64, n: u64) -> u64 {
        l.saturating_sub(n)
    }
    /// At `p = 1` every gap is crossed: `L - N` hops per step.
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
        Some(super::backward_ordered::backward_finite_flow(l, l - n, c))
    }
    #[cfg(feature = "mpfr")]
    fn stationary_weight(_l: u32, _config: u32, _p: &Rational) -> Option<Rational> {
        Some(Rational::from(1))
    }
    fn kernel<W: Weight>(l: u32, config: u32, c: &Coins<W>) -> Vec<Transition<W>> {
        // Outcomes over the new occupation built particle by particle from 0.
        let mut out: Outcomes<W> = Outcomes::start(0);
        for x in (0..l).filter(|&i| occupied(config, i)) {
            // The gap ends at the next particle, at the latest at x itself (gap L - 1).
            let mut gap = 0;
            let mut y = next_cell(x, l);
            while !occupied(config, y) {
                gap += 1;
                y = next_cell(y, l);
            }
            let mut next = Outcomes::default();
            for (cfg, hops, prob) in out.iter() {
                for d in 0..=gap {
                    let pd = if d < gap {
                        c.p.pow(d).times(&c.q)
                    } else {
                        c.p.pow(d)
                    };
                    next.add(cfg | (1 << ((x + d) % l)), hops + d, prob.times(&pd));
                }
            }
            out = next;
        }
        out.into_transitions()
    }
    fn step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
        let l = ring.cells.len();
        let n = ring.particles();
        if n == 0 || n == l {
            return 0;
        }
        let cells = &mut ring.cells;
        let first = cells.iter().position(|&c| c == 1).expect("n > 0");
        let next = |i: usize| if i + 1 == l { 0 } else { i + 1 };
        // Particles in cyclic order from `first`; each gap is read before the particle
        // ahead moves, except the last one's, which is fixed from first's start cell.
        let mut x = first;
        let mut hops = 0u64;
        for j in 0..n {
            let limit = if j + 1 == n {
                (first + l - x - 1) % l
            } else {
                l
            };
            let mut gap = 0;
            let mut y = next(x);
            while gap < limit && cells[y] == 0 {
                gap += 1;
                y = next(y);
            }
            let mut d = 0;
            while d < gap && coin.toss(rng) {
                d += 1;
            }
            // (d = 0 writes the particle back where it is.)
            cells[x] = 0;
            cells[(x + d) % l] = 1;
            hops += d as u64;
            x = y;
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
    /// By hand from the module's formula: J = p r (1-r) / (1 - p (1-r)) = (1/9) / (2/3) =
    /// 1/6 and v = J / r = p (1-r) / (1 - p (1-r)) = (1/3) / (2/3) = 1/2.
    #[test]
    fn the_flow_and_velocity_are_the_formula_at_an_exact_point() {
        let (p, d) = (q(1, 2), Density::of(&q(1, 3)));
        assert_eq!(ForwardOrdered::flow(&d, &p), q(1, 6));
        assert_eq!(ForwardOrdered::velocity(&d, &p), q(1, 2));
        assert_eq!(
            ForwardOrdered::flow_and_velocity(&d, &p),
            (q(1, 6), q(1, 2))
        );
        assert_eq!(ForwardOrdered::flow_naive(&q(1, 3), &p), q(1, 6));
    }

    /// The maximum (module doc): at p = 3/4, s = sqrt(1/4) = 1/2, r* = s/(1+s) = 1/3 and
    /// J(r*) = p / (1+s)^2 = (3/4) / (9/4) = 1/3 (by hand; the formula above gives
    /// J(1/3) = (3/4)(1/3)(2/3) / (1/2) = 1/3 too), attained; at p = 1, s = 0: the
    /// supremum 1 at r = 0, not attained.
    #[test]
    fn the_maximum_is_the_closed_form_and_is_attained_below_p_one() {
        let m = ForwardOrdered::maximum(&q(3, 4));
        assert_eq!(
            (m.at.r, m.at.h, m.flow, m.attained),
            (q(1, 3), q(2, 3), q(1, 3), true)
        );
        assert_eq!(
            ForwardOrdered::flow(&Density::of(&q(1, 3)), &q(3, 4)),
            q(1, 3)
        );
        let m = ForwardOrdered::maximum(&q(1, 1));
        assert_eq!(
            (m.at.r, m.at.h, m.flow, m.attained),
            (q(0, 1), q(1, 1), q(1, 1), false)
        );
    }

    /// The one jump (DESIGN.md 2.3, Endpoints): at p = 1, J -> 1 as r -> 0 but J(0) = 0;
    /// continuous for p < 1.
    #[test]
    fn the_flow_jumps_at_zero_density_only_at_p_one() {
        assert_eq!(ForwardOrdered::jumps(1.0), vec![0.0]);
        assert_eq!(ForwardOrdered::jumps(0.5), Vec::<f64>::new());
    }
}
