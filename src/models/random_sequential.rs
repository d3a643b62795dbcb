//! Random-sequential update: one time step is `L` elementary updates, each picking a
//! cell uniformly (with replacement); a particle there with an empty cell ahead hops
//! with probability `p`. Stationary measure: uniform.
//!
//! # Formula
//! `J(r) = p r (1 - r)`, `v = p (1 - r)`; maximum `p/4` at `r = 1/2`
//! (Rajewsky, Santen, Schadschneider, Schreckenberg, J. Stat. Phys. 92 (1998) 151).

use super::{LimitLaw, Maximum};
use crate::density::Density;
use crate::scalar::Real;

/// The random-sequential rule.
pub struct RandomSequential;

impl LimitLaw for RandomSequential {
    const TAKES_P: bool = true;
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.r * &d.h
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.h
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        p.clone() * r * &(r.one_like() - r)
    }
    fn jumps(_p: f64) -> Vec<f64> {
        // p r (1 - r) is continuous on [0, 1] for every p.
        Vec::new()
    }
    fn maximum<T: Real>(p: &T) -> Maximum<T> {
        let half = p.one_like() / &p.int(2);
        Maximum {
            at: Density {
                r: half.clone(),
                h: half,
            },
            flow: p.clone() / &p.int(4),
            attained: true,
        }
    }
}

// ---------------------------------------------------------------- finite rings

use super::RingLaw;
use crate::error::Error;
use crate::kernel::{moved, next_cell, occupied, Outcomes, Transition};
use crate::lattice::{uniform_below, Coin, Ring};
use crate::scalar::{Coins, Weight};
use crate::series::FiniteFlow;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// One elementary update: a uniformly chosen cell; a particle there with an empty cell
/// ahead hops with probability `p`. Returns the hops (0 or 1).
#[inline]
pub fn elementary_update<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
    let l = ring.cells.len();
    let i = uniform_below(rng, l as u64) as usize;
    if ring.cells[i] == 1 {
        let j = if i + 1 == l { 0 } else { i + 1 };
        if ring.cells[j] == 0 && coin.toss(rng) {
            ring.cells[i] = 0;
            ring.cells[j] = 1;
            return 1;
        }
    }
    0
}

/// Derrida-Evans-Mukamel's variance rate of the hop count per time step of
/// random-sequential update (DESIGN.md 2.6): the continuous-time rate
/// `p (2L / (L-1)) sum_{i>=1} i^2 r_i` with `r_i = C(L,N+i) C(L,N-i) / C(L,N)^2`, minus
/// `L J^2` (the discrete-time correction of `L` elementary updates per step; `J` the exact
/// flow per cell), for `0 < N < L`.
///
/// The ratios follow from `r_0 = 1` by the exact recurrence
/// `r_i = r_{i-1} (N-i+1) (L-N-i+1) / ((N+i) (L-N+i))`, in `f64`, until a term falls below
/// `1e-18` of the sum. Each `r_i` carries at most `4i` roundings, so the relative error is
/// below about `4 i_max 2^-53`, with `i_max` the last term summed (457 at
/// `L = 2 10^4`, `N = L/2`: `2.0e-13`); measured against exact rationals in the tests: at
/// most `9e-16`. (Log-gamma binomials, used before, lost `ln C(L,N) 2^-53` in each
/// exponent: `3.5e-11` at `L = 10^4`, `N = 1`.) Checked against the exact kernel for small
/// `L` in the certify tests.
pub fn dem_variance_rate(l: u64, n: u64, p: f64, flow: f64) -> f64 {
    let (nf, hf) = (n as f64, (l - n) as f64);
    let mut ratio = 1.0;
    let mut sum = 0.0;
    for i in 1..=n.min(l - n) {
        let k = i as f64;
        ratio *= (nf - k + 1.0) * (hf - k + 1.0) / ((nf + k) * (hf + k));
        let term = k * k * ratio;
        sum += term;
        if term < 1e-18 * sum {
            break;
        }
    }
    p * (2.0 * l as f64 / (l as f64 - 1.0)) * sum - l as f64 * flow * flow
}

/// Finite rings (DESIGN.md 2.4).
///
/// # Formula
/// Stationary measure uniform; `J(L, N) = p N (L-N) / (L (L-1))`. The kernel is one
/// elementary update (a time step is `L` of them, [`RingLaw::kernel_per_step`]).
impl RingLaw for RandomSequential {
    fn requires_even_l() -> bool {
        false
    }
    fn check_p(_p_is_one: bool, _p_text: &dyn Fn() -> String) -> Result<(), Error> {
        Ok(())
    }
    /// `L` elementary updates, each at most one hop.
    fn max_hops_per_step(l: u64, _n: u64) -> u64 {
        l
    }
    /// The random order of the updates remains at `p = 1`.
    fn is_deterministic(_p_is_one: bool) -> bool {
        false
    }
    /// Uniform placement is the exact stationary measure.
    fn burn_in(_l: u64, _n: u64) -> u64 {
        0
    }
    /// The uniform measure is stationary.
    fn uniform_start_burn_in(_l: u64, _n: u64) -> u64 {
        0
    }
    /// [`dem_variance_rate`].
    fn hop_variance_rate(l: u64, n: u64, p: f64, flow: f64) -> Option<f64> {
        Some(dem_variance_rate(l, n, p, flow))
    }
    fn finite_flow<W: Weight>(l: u64, n: u64, c: &Coins<W>) -> Option<FiniteFlow<'static, W>> {
        let num = c.p.times(&W::int(n)).times(&W::int(l - n));
        Some(FiniteFlow::Closed(
            num.over(&W::int(l).times(&W::int(l - 1))),
        ))
    }
    #[cfg(feature = "mpfr")]
    fn stationary_weight(_l: u32, _config: u32, _p: &Rational) -> Option<Rational> {
        Some(Rational::from(1))
    }
    fn kernel<W: Weight>(l: u32, config: u32, c: &Coins<W>) -> Vec<Transition<W>> {
        let pick = W::frac(1, u64::from(l));
        let mut out = Outcomes::default();
        for i in 0..l {
            let j = next_cell(i, l);
            if occupied(config, i) && !occupied(config, j) {
                out.add(moved(config, i, j), 1, pick.times(&c.p));
                out.add(config, 0, pick.times(&c.q));
            } else {
                out.add(config, 0, pick.clone());
            }
        }
        out.into_transitions()
    }
    fn kernel_per_step(l: u32) -> u32 {
        l
    }
    fn step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
        let mut hops = 0;
        for _ in 0..ring.cells.len() {
            hops += elementary_update(ring, coin, rng);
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

#[cfg(test)]
mod tests {
    use super::dem_variance_rate;

    /// [`dem_variance_rate`]'s a-priori bound (its doc: `4 i_max 2^-53`, 2.0e-13 at
    /// the largest row, L = 2 10^4, N = L/2; measured at most 9e-16).
    const DEM_RELATIVE_ACCURACY: f64 = 3e-13;

    #[test]
    fn dem_variance_rate_is_its_formula_evaluated_exactly() {
        // (L, N, p, J, rate): J = p N (L - N) / (L (L - 1)) and the rate
        // p (2L / (L-1)) sum_{i>=1} i^2 C(L,N+i) C(L,N-i) / C(L,N)^2 - L J^2 (the doc's
        // formula), both in exact rationals (Python's fractions.Fraction and math.comb)
        // rounded to f64 at the end. N = 1 is the one-term sum; L = 10^4 the log-gamma
        // regime. The certify tests check the formula itself against the exact kernel.
        let rows: [(u64, u64, f64, f64, f64); 7] = [
            (10, 5, 0.5, 0.1388888888888889, 1.9338239410990734),
            (7, 2, 0.9, 0.21428571428571427, 1.5119047619047619),
            (1000, 300, 0.5, 0.10510510510510511, 1340.091270672242),
            (10000, 5000, 0.9, 0.22502250225022502, 99212.87407338718),
            (10000, 1, 0.1, 1e-05, 0.099999),
            (10000, 30, 0.5, 0.0014956495649564956, 72.77475137788649),
            (20000, 10000, 0.5, 0.12500625031251564, 156366.4241204445),
        ];
        for (l, n, p, j, exact) in rows {
            let rate = dem_variance_rate(l, n, p, j);
            assert!(
                (rate / exact - 1.0).abs() < DEM_RELATIVE_ACCURACY,
                "L = {l}, N = {n}, p = {p}: {rate} against {exact}"
            );
        }
    }
}
