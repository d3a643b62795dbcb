//! The site sweeps with a **random start each step**, generic over the sweep's direction:
//! every step draws a first cell `s` uniformly from `0..L`, then updates the `L` cells in the
//! direction's order from `s`, one at a time on the current configuration: a particle in the
//! cell hops with probability `p` if the cell ahead is empty now (so a particle can move
//! again when its new cell comes up later in the same sweep). The rooms
//! [`backward_sweep_random`](super::backward_sweep_random) and
//! [`forward_sweep_random`](super::forward_sweep_random) each give a direction
//! ([`SweepOrder`]) and their own exact values; everything else they share is here.
//!
//! # Formula
//! No closed form is known: the exact flow of small rings comes from the exact solver,
//! whose kernel is the average over `s` of the fixed-start sweep kernels. No limit law is
//! proved (the fixed-start sweeps' are the ordered rules'), so there is none here.
//!
//! Sampler: none exact (the stationary measure is not uniform); the lattice starts
//! uniform and burns in for ten KPZ relaxation times.

use super::RingLaw;
use crate::error::Error;
use crate::kernel::Transition;
use crate::lattice::{uniform_below, Coin, Ring};
use crate::scalar::{Coins, Weight};
use crate::series::FiniteFlow;
use core::marker::PhantomData;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// The direction of a sweep: the order of the cells from the first one.
pub trait SweepOrder {
    /// The `k`-th cell (`0 <= k < l`) of a sweep of `l` cells starting at `s`.
    fn cell(s: usize, k: usize, l: usize) -> usize;
}

/// A site sweep in direction `O` from a uniformly random start each step.
pub struct RandomStartSweep<O>(PhantomData<O>);

fn order<O: SweepOrder>(s: usize, l: usize) -> impl Iterator<Item = usize> {
    (0..l).map(move |k| O::cell(s, k, l))
}

impl<O: SweepOrder> RingLaw for RandomStartSweep<O> {
    fn requires_even_l() -> bool {
        false
    }
    fn check_p(_p_is_one: bool, _p_text: &dyn Fn() -> String) -> Result<(), Error> {
        Ok(())
    }
    /// `L` cell updates, each at most one hop.
    fn max_hops_per_step(l: u64, _n: u64) -> u64 {
        l
    }
    /// The random start remains at `p = 1`.
    fn is_deterministic(_p_is_one: bool) -> bool {
        false
    }
    /// No exact sampler: ten KPZ relaxation times from the uniform start.
    fn burn_in(l: u64, _n: u64) -> u64 {
        super::kpz_burn_in(l)
    }
    /// The stationary measure is not uniform.
    fn uniform_start_burn_in(l: u64, _n: u64) -> u64 {
        super::kpz_burn_in(l)
    }
    fn finite_flow<W: Weight>(_l: u64, _n: u64, _c: &Coins<W>) -> Option<FiniteFlow<'static, W>> {
        None
    }
    #[cfg(feature = "mpfr")]
    fn stationary_weight(_l: u32, _config: u32, _p: &Rational) -> Option<Rational> {
        None
    }
    fn kernel<W: Weight>(l: u32, config: u32, c: &Coins<W>) -> Vec<Transition<W>> {
        super::forward_sweep::random_start_sweep_kernel(l, config, c, |s| {
            order::<O>(s as usize, l as usize).map(|i| i as u32)
        })
    }
    /// Draws `s` (one uniform integer below `L`), then sweeps.
    fn step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
        let l = ring.cells.len();
        let s = uniform_below(rng, l as u64) as usize;
        super::forward_sweep::sweep_step(ring, coin, rng, order::<O>(s, l))
    }
    fn sample<R: Rng + ?Sized>(ring: &mut Ring, n: usize, _p: f64, rng: &mut R) -> bool {
        ring.fill_uniform(n, rng);
        false
    }
}

#[cfg(test)]
mod tests {
    use super::super::backward_sweep_random::Backward;
    use super::super::forward_sweep_random::Forward;
    use super::*;

    #[test]
    fn each_direction_visits_every_cell_once_in_its_order() {
        // Backward from s: s, s-1, ..., s+1; forward: s, s+1, ..., s-1 (mod L).
        for l in 1..=7usize {
            for s in 0..l {
                let back: Vec<usize> = order::<Backward>(s, l).collect();
                let fwd: Vec<usize> = order::<Forward>(s, l).collect();
                let expect_back: Vec<usize> = (0..l).map(|k| (s + l - k) % l).collect();
                let expect_fwd: Vec<usize> = (0..l).map(|k| (s + k) % l).collect();
                assert_eq!(back, expect_back, "L = {l}, s = {s}");
                assert_eq!(fwd, expect_fwd, "L = {l}, s = {s}");
                let mut sorted = back.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..l).collect::<Vec<_>>());
            }
        }
        // The two directions are reverses of each other after the first cell.
        assert_eq!(order::<Backward>(2, 5).collect::<Vec<_>>(), [2, 1, 0, 4, 3]);
        assert_eq!(order::<Forward>(2, 5).collect::<Vec<_>>(), [2, 3, 4, 0, 1]);
    }

    #[test]
    fn without_an_exact_sampler_both_burn_ins_are_ten_kpz_relaxation_times() {
        // No exact sampler (the measure is not uniform): the lattice and a simulator
        // both start uniform and burn in 10 ceil(L^1.5) steps (DESIGN.md 2.4,
        // "Relaxation"). By hand: L = 10, 10 ceil(31.62) = 320; L = 50,
        // 10 ceil(353.55) = 3540.
        use crate::models::RingRule;
        for rule in [RingRule::BackwardSweepRandom, RingRule::ForwardSweepRandom] {
            for (l, n, steps) in [(10, 3, 320), (50, 20, 3540)] {
                assert_eq!(rule.burn_in(l, n).unwrap(), steps, "{rule} L = {l}");
                assert_eq!(
                    rule.uniform_start_burn_in(l, n).unwrap(),
                    steps,
                    "{rule} L = {l}"
                );
            }
        }
    }
}
