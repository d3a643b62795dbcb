//! Beyond the mean (DESIGN.md section 4): a one-step transition test against the exact
//! kernel on a small ring.
//!
//! A flow test compares one number, the mean hops per step. A simulator can get that
//! number right and still be wrong: any error that leaves the stationary hop process
//! unchanged in law passes every flow test. (Example, in `tests/certify.rs`: a parallel
//! update that writes its new configuration shifted by one cell. The hop count of each
//! step is right, and because the exact kernel commutes with rotations, the rotated chain
//! has the same translation-invariant stationary measure and exactly the same flow; but
//! every particle ends one cell further than it should.) A simulator that can start
//! from a given configuration can be checked much more closely: run one time step from
//! a fixed start many times and compare the frequencies of the outcomes
//! `(next configuration, hops)` with the exact law of one step.
//!
//! # Method
//! - The exact law of one time step from `start` is [`step_kernel`]: the rule's exact
//!   kernel ([`crate::models::RingRule::kernel`]) applied
//!   [`crate::models::RingRule::kernel_per_step`] times, exactly (rational arithmetic),
//!   summing the hops. For random-sequential the kernel is one elementary update and a
//!   time step is `L` of them: the test composes all `L` exactly and tests the whole
//!   time step, as the simulator under test runs it (testing a single elementary update
//!   would need a hook into the simulator's inner loop, and would miss a wrong number of
//!   updates per step).
//! - For each start, the simulator runs `samples` independent steps, each from a fresh
//!   copy of the start and its own seed; the counts are compared with the exact law by
//!   Pearson's chi-square test ([`chi_square_test`]), after pooling the outcomes whose
//!   expected count is below [`MIN_EXPECTED`]. An outcome the exact law gives
//!   probability zero fails at once (p-value 0).
//! - Across the starts, Holm's step-down ([`super::holm`]) at family-wise `alpha`.
//!
//! The chi-square approximation needs every tested cell to have an expected count of at
//! least [`MIN_EXPECTED`] (Cochran's rule); the pooling guarantees it.

use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::collections::BTreeMap;

/// The smallest expected count of a chi-square cell: outcomes expected fewer times are
/// pooled (Cochran's rule of thumb, 5).
pub const MIN_EXPECTED: f64 = 5.0;

/// A cell of a chi-square test: one outcome, or the pool of rare outcomes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Cell<K> {
    /// A single outcome.
    One(K),
    /// The pooled outcomes (how many), each expected fewer than `min_expected` times.
    Pooled(usize),
}

/// The cell of a chi-square test that contributes most to the statistic.
#[derive(Clone, Debug, PartialEq)]
pub struct WorstCell<K> {
    /// Which cell.
    pub cell: Cell<K>,
    /// Observed count.
    pub observed: f64,
    /// Expected count.
    pub expected: f64,
    /// `(observed - expected)^2 / expected`.
    pub contribution: f64,
}

/// The outcome of [`chi_square_test`].
#[derive(Clone, Debug, PartialEq)]
pub struct ChiSquare<K> {
    /// Pearson's statistic `sum (O - E)^2 / E` over the tested cells (infinite when an
    /// impossible outcome was observed).
    pub statistic: f64,
    /// Degrees of freedom: tested cells minus one.
    pub degrees_of_freedom: usize,
    /// `P(chi2_df >= statistic)` from the survival function (never `1 - cdf`); 0 when an
    /// impossible outcome was observed.
    pub p_value: f64,
    /// The cell with the largest contribution, the first in key order (the pool last)
    /// among equal ones (`None` with fewer than two cells).
    pub worst: Option<WorstCell<K>>,
    /// An observed outcome whose exact probability is zero, with its count.
    pub impossible: Option<(K, u64)>,
}

/// Pearson's chi-square goodness-of-fit test of `observed` counts (out of `total`)
/// against exact probabilities `expected` (keyed alike; probabilities sum to 1).
///
/// Outcomes with expected count `total q < min_expected` are pooled into one cell; if
/// the pool's own expected count is still below `min_expected`, it is merged into the
/// smallest of the other cells. The statistic `X^2 = sum (O - E)^2 / E` is referred to
/// chi-square with `cells - 1` degrees of freedom (Pearson 1900; e.g. Agresti,
/// *Categorical Data Analysis*, 3rd ed., section 1.5); the p-value is `sf(X^2)`. An
/// observed outcome absent from `expected` (probability zero) gives p-value 0. With fewer
/// than two cells there is nothing to test by chi-square and the p-value is 1 (the
/// caller decides whether that is acceptable: `transition_test` refuses it).
pub fn chi_square_test<K: Ord + Clone>(
    observed: &BTreeMap<K, u64>,
    expected: &BTreeMap<K, f64>,
    total: u64,
    min_expected: f64,
) -> ChiSquare<K> {
    if let Some((k, &count)) = observed
        .iter()
        .find(|(k, &c)| c > 0 && expected.get(*k).is_none_or(|&q| q <= 0.0))
    {
        return ChiSquare {
            statistic: f64::INFINITY,
            degrees_of_freedom: 0,
            p_value: 0.0,
            worst: None,
            impossible: Some((k.clone(), count)),
        };
    }
    let n = total as f64;
    // (cell, observed, expected)
    let mut cells: Vec<(Cell<K>, f64, f64)> = Vec::new();
    let (mut pool_o, mut pool_e, mut pooled) = (0.0, 0.0, 0usize);
    for (k, &q) in expected {
        let e = q * n;
        let o = *observed.get(k).unwrap_or(&0) as f64;
        if e < min_expected {
            pool_o += o;
            pool_e += e;
            pooled += 1;
        } else {
            cells.push((Cell::One(k.clone()), o, e));
        }
    }
    if pooled > 0 {
        if pool_e >= min_expected || cells.is_empty() {
            cells.push((Cell::Pooled(pooled), pool_o, pool_e));
        } else {
            let smallest = (0..cells.len())
                .min_by(|&a, &b| cells[a].2.total_cmp(&cells[b].2))
                .expect("non-empty");
            let (cell, o, e) = cells.swap_remove(smallest);
            let count = match cell {
                Cell::One(_) => 1,
                Cell::Pooled(c) => c,
            };
            cells.push((Cell::Pooled(pooled + count), o + pool_o, e + pool_e));
        }
    }
    if cells.len() < 2 {
        return ChiSquare {
            statistic: 0.0,
            degrees_of_freedom: 0,
            p_value: 1.0,
            worst: None,
            impossible: None,
        };
    }
    let mut statistic = 0.0;
    let mut worst: Option<WorstCell<K>> = None;
    for (cell, o, e) in cells.iter() {
        let contribution = (o - e) * (o - e) / e;
        statistic += contribution;
        if worst.as_ref().is_none_or(|w| contribution > w.contribution) {
            worst = Some(WorstCell {
                cell: cell.clone(),
                observed: *o,
                expected: *e,
                contribution,
            });
        }
    }
    let degrees_of_freedom = cells.len() - 1;
    let p_value = ChiSquared::new(degrees_of_freedom as f64)
        .expect("df >= 1")
        .sf(statistic);
    ChiSquare {
        statistic,
        degrees_of_freedom,
        p_value,
        worst,
        impossible: None,
    }
}

pub use kernel_test::*;

mod kernel_test {
    use super::*;
    use crate::certify::{holm, ReferenceLattice, RingPoint, Verdict};
    use crate::error::Error;
    use crate::kernel::DefaultWeight;
    use crate::lattice::{replica_rng, replica_seed, Coin, Ring};
    use crate::models::RingRule;
    use crate::parse::ExactNumber;
    use crate::ring::{configurations, Outcomes, Transition};
    use crate::scalar::{Coins, ExactProb, Weight};

    /// The largest ring [`transition_test`] takes (the exact step law is enumerated).
    pub const MAX_TRANSITION_CELLS: u64 = 12;

    /// A simulator that can run one time step from a given configuration.
    ///
    /// `cells` holds the configuration (`cells[i]` is 1 when cell `i` is occupied,
    /// particles hop from `i` to `i + 1 mod L`); `step_from` runs one time step of `rule`
    /// with hop probability `p` on it in place, drawing its randomness from `seed` only,
    /// and returns the hops made. Closures `FnMut(RingRule, &mut [u8], f64, u64) -> u64`
    /// implement it.
    pub trait StepSimulator {
        /// One time step from `cells`; returns the hops.
        ///
        /// # Errors
        /// The simulator's reason for refusing the step, naming the values.
        fn step_from(
            &mut self,
            rule: RingRule,
            cells: &mut [u8],
            p: f64,
            seed: u64,
        ) -> Result<u64, Error>;
    }

    impl<F: FnMut(RingRule, &mut [u8], f64, u64) -> u64> StepSimulator for F {
        fn step_from(
            &mut self,
            rule: RingRule,
            cells: &mut [u8],
            p: f64,
            seed: u64,
        ) -> Result<u64, Error> {
            Ok(self(rule, cells, p, seed))
        }
    }

    /// The reference lattice's step ([`RingRule::step`]) with
    /// [`crate::lattice::replica_rng`]`(seed)`, every input checked: an empty ring, a cell
    /// other than 0 or 1, a `p` outside (0, 1] or an odd sublattice ring is an error.
    impl StepSimulator for ReferenceLattice {
        fn step_from(
            &mut self,
            rule: RingRule,
            cells: &mut [u8],
            p: f64,
            seed: u64,
        ) -> Result<u64, Error> {
            let mut ring = Ring::from_cells(cells)?;
            rule.check_ring(ring.cells.len() as u64, ring.particles() as u64)?;
            let coin = Coin::new(p)?;
            let hops = rule.step(&mut ring, &coin, &mut replica_rng(seed));
            cells.copy_from_slice(&ring.cells);
            Ok(hops)
        }
    }

    /// The law of one time step of `rule` from `start` (bit `i` = cell `i`) on a ring of
    /// `l <= 30` cells in the weight arithmetic `W`: the rule's kernel applied
    /// `kernel_per_step(l)` times (random-sequential: `L` elementary updates), hops
    /// summed, equal `(next, hops)` outcomes merged.
    pub fn step_kernel_in<W: Weight>(
        rule: RingRule,
        l: u32,
        start: u32,
        coins: &Coins<W>,
    ) -> Vec<Transition<W>> {
        let mut law: Outcomes<W> = Outcomes::start(start);
        let mut cache: BTreeMap<u32, Vec<Transition<W>>> = BTreeMap::new();
        for _ in 0..rule.kernel_per_step(l) {
            let mut next = Outcomes::default();
            for (config, hops, prob) in law.iter() {
                let k = cache
                    .entry(config)
                    .or_insert_with(|| rule.kernel_in(l, config, coins));
                for t in k.iter() {
                    next.add(t.next, hops + t.hops, prob.times(&t.prob));
                }
            }
            law = next;
        }
        law.into_transitions()
    }

    /// [`step_kernel_in`] at the exact `p`: exact rational probabilities summing to 1
    /// with feature `mpfr`, proved enclosures of them without (the chi-square test takes
    /// their midpoints, within about `1e-14` relative of the exact values: far below what
    /// any sample the test can draw resolves).
    pub fn step_kernel(rule: RingRule, l: u32, start: u32, p: &ExactNumber) -> Vec<Transition> {
        #[cfg(feature = "mpfr")]
        let coins = Coins::exact(p);
        #[cfg(not(feature = "mpfr"))]
        let coins = p.coins();
        step_kernel_in(rule, l, start, &coins)
    }

    /// A probability of [`step_kernel`] as an `f64`.
    fn prob_f64(q: &DefaultWeight) -> f64 {
        #[cfg(feature = "mpfr")]
        {
            q.to_f64()
        }
        #[cfg(not(feature = "mpfr"))]
        {
            q.mid()
        }
    }

    /// `count` start configurations of `n` particles on `l` cells, spread over the
    /// increasing list of all `C(l, n)` ([`configurations`]): indices
    /// `floor(i C / count)`, `i = 0..count` (all of them when `count >= C`).
    ///
    /// # Errors
    /// As [`configurations`].
    pub fn spread_starts(l: u32, n: u32, count: usize) -> Result<Vec<u32>, Error> {
        let all = configurations(l, n)?;
        let c = all.len();
        if count >= c {
            return Ok(all);
        }
        Ok((0..count).map(|i| all[i * c / count]).collect())
    }

    /// One start configuration's test.
    #[derive(Clone, Debug, PartialEq)]
    pub struct StartResult {
        /// The start (bit `i` = cell `i`).
        pub start: u32,
        /// Steps sampled from it.
        pub samples: usize,
        /// Outcomes `(next, hops)` with non-zero exact probability.
        pub outcomes: usize,
        /// The chi-square test (keys `(next, hops)`).
        pub chi_square: ChiSquare<(u32, u32)>,
        /// The Holm threshold the p-value was compared with.
        pub threshold: f64,
        /// The verdict.
        pub verdict: Verdict,
    }

    /// The report of [`transition_test`].
    #[derive(Clone, Debug, PartialEq)]
    pub struct TransitionReport {
        /// The ring tested.
        pub point: RingPoint,
        /// Family-wise alpha (Holm over the starts).
        pub alpha: f64,
        /// One result per start, in the order given.
        pub starts: Vec<StartResult>,
    }

    /// A configuration as a row of cells: `#` occupied, `.` empty (cell 0 first).
    pub fn cells_string(l: u32, config: u32) -> String {
        (0..l)
            .map(|i| if (config >> i) & 1 == 1 { '#' } else { '.' })
            .collect()
    }

    impl TransitionReport {
        /// `true` when no start is rejected.
        pub fn passed(&self) -> bool {
            self.starts.iter().all(|s| s.verdict == Verdict::Certified)
        }

        /// The start with the smallest p-value (its chi-square result holds the worst cell).
        pub fn worst(&self) -> Option<&StartResult> {
            self.starts
                .iter()
                .min_by(|a, b| a.chi_square.p_value.total_cmp(&b.chi_square.p_value))
        }

        /// A readable summary: one line per start with its p-value and worst cell.
        pub fn summary(&self) -> String {
            let l = self.point.l as u32;
            let mut s = format!(
                "one-step transition test, {}: {} starts at family-wise alpha = {:e} (Holm): {}\n",
                self.point.label(),
                self.starts.len(),
                self.alpha,
                if self.passed() { "passed" } else { "REJECTED" }
            );
            for r in &self.starts {
                let c = &r.chi_square;
                let worst = if let Some((next, hops)) = c.impossible.as_ref().map(|x| x.0) {
                    format!(
                        "impossible outcome {} with {hops} hops seen {} times",
                        cells_string(l, next),
                        c.impossible.as_ref().map_or(0, |x| x.1)
                    )
                } else if let Some(w) = &c.worst {
                    let what = match &w.cell {
                        Cell::One((next, hops)) => {
                            format!("{} with {hops} hops", cells_string(l, *next))
                        }
                        Cell::Pooled(k) => format!("{k} pooled rare outcomes"),
                    };
                    format!(
                        "worst cell {what}: observed {} vs expected {:.1}",
                        w.observed, w.expected
                    )
                } else {
                    "single outcome".into()
                };
                s.push_str(&format!(
                    "  {:<9} start {}: chi2 = {:.2} on {} df, p = {:.2e}; {worst}\n",
                    r.verdict.to_string(),
                    cells_string(l, r.start),
                    c.statistic,
                    c.degrees_of_freedom,
                    c.p_value
                ));
            }
            s
        }

        /// Panics with the [`TransitionReport::summary`] unless the test passed (the
        /// panic points at the caller).
        #[track_caller]
        pub fn assert_passed(&self) {
            assert!(self.passed(), "{}", self.summary());
        }
    }

    /// The one-step transition test: from each of `starts` (bit `i` = cell `i`, each with
    /// `point.n` particles), runs `samples_per_start` single time steps of `simulator`
    /// (sample `k` of start `j` with seed `replica_seed(replica_seed(master_seed, j), k)`
    /// and the `f64` nearest to `point.p`) and compares the frequencies of
    /// `(next configuration, hops)` with the exact law [`step_kernel`] by a chi-square
    /// test ([`chi_square_test`], cells pooled below [`MIN_EXPECTED`]); Holm over the
    /// starts at family-wise `alpha`.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for `L > MAX_TRANSITION_CELLS`; [`Error::BadRing`] for a
    /// start that is not a configuration of `N` particles on `L` cells;
    /// [`Error::OutOfRange`] for `alpha` outside (0, 1) or no starts; [`Error::Data`] when
    /// `samples_per_start` is too small to test a start with more than one outcome (every
    /// outcome pooled into one cell) or the simulator changes the particle number or
    /// writes a cell other than 0 or 1.
    ///
    /// # Examples
    /// ```
    /// use asep_oracle::certify::{spread_starts, transition_test, ReferenceLattice, RingPoint};
    /// use asep_oracle::RingRule;
    /// let point = RingPoint::new(RingRule::Parallel, 8, 3, (1, 2)).unwrap();
    /// let starts = spread_starts(8, 3, 3).unwrap();
    /// let report = transition_test(&mut ReferenceLattice, &point, &starts, 5000, 1, 1e-6).unwrap();
    /// report.assert_passed();
    /// ```
    pub fn transition_test<S: StepSimulator + ?Sized>(
        simulator: &mut S,
        point: &RingPoint,
        starts: &[u32],
        samples_per_start: usize,
        master_seed: u64,
        alpha: f64,
    ) -> Result<TransitionReport, Error> {
        if !(alpha > 0.0 && alpha < 1.0) {
            return Err(Error::out_of_range("alpha", alpha, "(0, 1)"));
        }
        if starts.is_empty() {
            return Err(Error::out_of_range("number of starts", 0, "[1, inf)"));
        }
        if point.l > MAX_TRANSITION_CELLS {
            return Err(Error::Unsupported {
                reason: format!(
                    "the transition test enumerates the exact step law: L = {} exceeds {MAX_TRANSITION_CELLS}",
                    point.l
                ),
            });
        }
        let l = point.l as u32;
        let p = point.p.nearest_f64();
        let mut results = Vec::with_capacity(starts.len());
        for (j, &start) in starts.iter().enumerate() {
            if start >> l != 0 || start.count_ones() as u64 != point.n {
                return Err(Error::BadRing {
                    reason: format!(
                        "start {start:#b} is not a configuration of N = {} particles on L = {l} cells",
                        point.n
                    ),
                });
            }
            let law = step_kernel(point.rule, l, start, &point.p);
            let expected: BTreeMap<(u32, u32), f64> = law
                .iter()
                .map(|t| ((t.next, t.hops), prob_f64(&t.prob)))
                .collect();
            let start_cells = Ring::from_bits(l, start as u64)?.cells;
            let mut cells = start_cells.clone();
            let mut observed: BTreeMap<(u32, u32), u64> = BTreeMap::new();
            let start_seed = replica_seed(master_seed, j as u64);
            for k in 0..samples_per_start {
                cells.copy_from_slice(&start_cells);
                let hops = simulator.step_from(
                    point.rule,
                    &mut cells,
                    p,
                    replica_seed(start_seed, k as u64),
                )?;
                if cells.iter().any(|&c| c > 1)
                    || cells.iter().map(|&c| c as u64).sum::<u64>() != point.n
                {
                    return Err(Error::Data {
                        reason: format!(
                            "{}: from start {} the simulator returned cells {:?} (not {} particles in cells of 0 or 1)",
                            point.label(),
                            cells_string(l, start),
                            cells,
                            point.n
                        ),
                    });
                }
                let next = cells
                    .iter()
                    .enumerate()
                    // The bits are distinct, so the sum is their union.
                    .fold(0u32, |acc, (i, &c)| acc + ((c as u32) << i));
                let hops = u32::try_from(hops).unwrap_or(u32::MAX);
                *observed.entry((next, hops)).or_insert(0) += 1;
            }
            let chi_square =
                chi_square_test(&observed, &expected, samples_per_start as u64, MIN_EXPECTED);
            if law.len() > 1
                && chi_square.impossible.is_none()
                && chi_square.degrees_of_freedom == 0
            {
                return Err(Error::Data {
                    reason: format!(
                        "{}: {samples_per_start} samples per start are too few to test start {} ({} outcomes, all expected fewer than {MIN_EXPECTED} times)",
                        point.label(),
                        cells_string(l, start),
                        law.len()
                    ),
                });
            }
            results.push(StartResult {
                start,
                samples: samples_per_start,
                outcomes: law.len(),
                chi_square,
                threshold: alpha,
                verdict: Verdict::Certified,
            });
        }
        let p_values: Vec<f64> = results.iter().map(|r| r.chi_square.p_value).collect();
        for (r, (threshold, rejected)) in results.iter_mut().zip(holm(&p_values, alpha)) {
            r.threshold = threshold;
            if rejected {
                r.verdict = Verdict::Rejected;
            }
        }
        Ok(TransitionReport {
            point: point.clone(),
            alpha,
            starts: results,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certify::{ReferenceLattice, RingPoint, Verdict};
    use crate::error::Error;
    use crate::models::RingRule;

    #[test]
    fn chi_square_matches_a_hand_computation() {
        // Counts 30, 50, 20 against 1/4, 1/2, 1/4 of 100: X^2 = 1 + 0 + 1 = 2 on 2 df;
        // sf = exp(-1) = 0.36787944117144233 (chi-square with 2 df is exponential, mean 2).
        let o: BTreeMap<u8, u64> = [(0, 30), (1, 50), (2, 20)].into();
        let e: BTreeMap<u8, f64> = [(0, 0.25), (1, 0.5), (2, 0.25)].into();
        let c = chi_square_test(&o, &e, 100, MIN_EXPECTED);
        assert_eq!(c.degrees_of_freedom, 2);
        assert!((c.statistic - 2.0).abs() < 1e-12);
        assert!((c.p_value - (-1.0f64).exp()).abs() < 1e-12, "{}", c.p_value);
        assert!(c.impossible.is_none());
    }

    #[test]
    fn rare_outcomes_are_pooled_and_impossible_ones_fail() {
        // Expected 60, 36, 3, 1 of 100: the last two (4 < 5) pool, and the pool merges
        // into the smallest cell (36): cells 60 and 40, 1 df.
        let e: BTreeMap<u8, f64> = [(0, 0.6), (1, 0.36), (2, 0.03), (3, 0.01)].into();
        let o: BTreeMap<u8, u64> = [(0, 60), (1, 36), (2, 3), (3, 1)].into();
        let c = chi_square_test(&o, &e, 100, MIN_EXPECTED);
        assert_eq!(c.degrees_of_freedom, 1);
        assert!(c.statistic.abs() < 1e-12);
        let o: BTreeMap<u8, u64> = [(0, 59), (1, 36), (2, 3), (4, 2)].into();
        let c = chi_square_test(&o, &e, 100, MIN_EXPECTED);
        assert_eq!(c.p_value, 0.0);
        assert_eq!(c.impossible, Some((4, 2)));
    }

    #[test]
    fn zero_counts_are_not_observations() {
        // A histogram may list outcomes it never saw: a count of 0 for an outcome of
        // probability zero is not an impossible outcome observed.
        let o: BTreeMap<u8, u64> = [(0, 60), (1, 40), (9, 0)].into();
        let e: BTreeMap<u8, f64> = [(0, 0.6), (1, 0.4)].into();
        let c = chi_square_test(&o, &e, 100, MIN_EXPECTED);
        assert_eq!(c.impossible, None);
        assert_eq!((c.degrees_of_freedom, c.p_value), (1, 1.0));
    }

    #[test]
    fn an_expected_count_of_exactly_five_is_its_own_cell() {
        // Cochran's rule: cells expected at least MIN_EXPECTED = 5 times are tested on
        // their own. 1/4, 1/4, 1/2 of 20: expected 5, 5, 10, three cells, 2 df.
        let e: BTreeMap<u8, f64> = [(0, 0.25), (1, 0.25), (2, 0.5)].into();
        let o: BTreeMap<u8, u64> = [(0, 5), (1, 5), (2, 10)].into();
        let c = chi_square_test(&o, &e, 20, MIN_EXPECTED);
        assert_eq!(c.degrees_of_freedom, 2);
        assert_eq!(c.worst.unwrap().cell, Cell::One(0));
    }

    #[test]
    fn rare_outcomes_form_their_own_cell_when_together_they_are_expected_often_enough() {
        // Of 60: 0.5 and 0.3 give 30 and 18; four outcomes of 0.05 give 3 each (pooled),
        // 12 together (>= 5): their own cell, three cells, 2 df. Observed 12 in the pool
        // where 12 are expected: the pool contributes 0. Now 18, 22 and 20 in the pool: by
        // hand, X^2 = (18 - 30)^2 / 30 + (22 - 18)^2 / 18 + (20 - 12)^2 / 12 and the worst
        // cell is the pool of 4, observed 20 against 12 (contribution 16/3 > 4.8).
        let e: BTreeMap<u8, f64> = [
            (0, 0.5),
            (1, 0.3),
            (2, 0.05),
            (3, 0.05),
            (4, 0.05),
            (5, 0.05),
        ]
        .into();
        let o: BTreeMap<u8, u64> = [(0, 30), (1, 18), (2, 3), (3, 3), (4, 3), (5, 3)].into();
        let c = chi_square_test(&o, &e, 60, MIN_EXPECTED);
        assert_eq!(c.degrees_of_freedom, 2);
        assert!(c.statistic.abs() < 1e-12, "{}", c.statistic);
        let o: BTreeMap<u8, u64> = [(0, 18), (1, 22), (2, 20)].into();
        let c = chi_square_test(&o, &e, 60, MIN_EXPECTED);
        let want = 144.0 / 30.0 + 16.0 / 18.0 + 64.0 / 12.0;
        assert!((c.statistic - want).abs() < 1e-12, "{}", c.statistic);
        let w = c.worst.unwrap();
        assert_eq!(w.cell, Cell::Pooled(4));
        assert_eq!((w.observed, w.expected), (20.0, 12.0));
        assert!((w.contribution - 16.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn the_worst_cell_is_the_largest_contribution_first_in_key_order() {
        // Counts 25, 45, 30 against 1/4, 1/2, 1/4 of 100: contributions (O - E)^2 / E =
        // 0, 0.5, 1 (by hand): the worst cell is the last. Counts 30, 50, 20: 1, 0, 1, a
        // tie, and the first in key order is reported. When nothing is pooled, every
        // cell is a single outcome.
        let e: BTreeMap<u8, f64> = [(0, 0.25), (1, 0.5), (2, 0.25)].into();
        let o: BTreeMap<u8, u64> = [(0, 25), (1, 45), (2, 30)].into();
        let w = chi_square_test(&o, &e, 100, MIN_EXPECTED).worst.unwrap();
        assert_eq!(w.cell, Cell::One(2));
        assert!((w.contribution - 1.0).abs() < 1e-12, "{}", w.contribution);
        let o: BTreeMap<u8, u64> = [(0, 30), (1, 50), (2, 20)].into();
        let w = chi_square_test(&o, &e, 100, MIN_EXPECTED).worst.unwrap();
        assert_eq!(w.cell, Cell::One(0));
        // The pooled case of rare_outcomes_are_pooled_and_impossible_ones_fail, with the
        // merged cell off: 60, 36, 3, 1 expected; observed 50, 36, 10, 4. Cells: 60 vs 50
        // (contribution 100/60) and the pool of 2 merged with the 36-cell, 3 outcomes,
        // 50 vs 40 (100/40, the worst).
        let e: BTreeMap<u8, f64> = [(0, 0.6), (1, 0.36), (2, 0.03), (3, 0.01)].into();
        let o: BTreeMap<u8, u64> = [(0, 50), (1, 36), (2, 10), (3, 4)].into();
        let w = chi_square_test(&o, &e, 100, MIN_EXPECTED).worst.unwrap();
        assert_eq!(w.cell, Cell::Pooled(3));
        assert_eq!((w.observed, w.expected), (50.0, 40.0));
    }

    /// Parallel update, L = 4, N = 2, p = 1/2, from `#.#.` (cells 0 and 2): each particle
    /// has an empty cell ahead and hops with probability 1/2, independently (by hand):
    /// `#.#.` with 0 hops, `.##.` and `#..#` with 1, `.#.#` with 2, each 1/4.
    fn parallel_4_2() -> (RingPoint, u32, [(u32, u32); 4]) {
        let point = RingPoint::new(RingRule::Parallel, 4, 2, (1, 2)).unwrap();
        (
            point,
            0b0101,
            [(0b0101, 0), (0b0110, 1), (0b1001, 1), (0b1010, 2)],
        )
    }

    #[test]
    fn the_exact_step_law_is_the_hand_computed_one() {
        let (point, start, outcomes) = parallel_4_2();
        let law = step_kernel(point.rule, 4, start, &point.p);
        let mut got: Vec<(u32, u32)> = law.iter().map(|t| (t.next, t.hops)).collect();
        got.sort();
        assert_eq!(got, outcomes);
        #[cfg(feature = "mpfr")]
        for t in &law {
            assert_eq!(t.prob, rug::Rational::from((1, 4)));
        }
        assert_eq!(cells_string(4, start), "#.#.");
        assert_eq!(cells_string(4, 0b1010), ".#.#");
    }

    #[test]
    fn spread_starts_takes_evenly_spaced_configurations() {
        // The 6 configurations of 2 particles on 4 cells, increasing: 0b0011, 0b0101,
        // 0b0110, 0b1001, 0b1010, 0b1100. Three of them: indices 0, 2, 4.
        let all = vec![0b0011, 0b0101, 0b0110, 0b1001, 0b1010, 0b1100];
        assert_eq!(
            spread_starts(4, 2, 3).unwrap(),
            vec![0b0011, 0b0110, 0b1010]
        );
        assert_eq!(
            spread_starts(4, 2, 5).unwrap(),
            vec![0b0011, 0b0101, 0b0110, 0b1001, 0b1010]
        );
        assert_eq!(spread_starts(4, 2, 6).unwrap(), all);
        assert_eq!(spread_starts(4, 2, 100).unwrap(), all);
    }

    #[test]
    fn the_transition_test_passes_the_right_step_and_rejects_a_wrong_one() {
        // The reference lattice, directly and through a closure, passes at the hand
        // computed law above (4000 samples, alpha 1e-6); a simulator that never moves a
        // particle, and one that moves the right particles but reports one hop too few,
        // are rejected, and the report names the verdict and the worst start.
        let (point, start, _) = parallel_4_2();
        let starts = [start, 0b0011];
        let report =
            transition_test(&mut ReferenceLattice, &point, &starts, 4000, 7, 1e-6).unwrap();
        assert!(report.passed(), "{}", report.summary());
        report.assert_passed();
        assert_eq!(report.starts[0].outcomes, 4);
        assert_eq!(report.starts[0].chi_square.degrees_of_freedom, 3);
        assert!(
            report.summary().contains(": passed"),
            "{}",
            report.summary()
        );
        let mut via_closure = |rule: RingRule, cells: &mut [u8], p: f64, seed: u64| {
            ReferenceLattice.step_from(rule, cells, p, seed).unwrap()
        };
        let report = transition_test(&mut via_closure, &point, &starts, 4000, 7, 1e-6).unwrap();
        assert!(report.passed(), "{}", report.summary());
        let mut frozen = |_rule: RingRule, _cells: &mut [u8], _p: f64, _seed: u64| 0u64;
        let report = transition_test(&mut frozen, &point, &starts, 4000, 7, 1e-6).unwrap();
        assert!(!report.passed());
        assert!(report.starts.iter().all(|s| s.verdict == Verdict::Rejected));
        assert!(
            report.summary().contains("REJECTED"),
            "{}",
            report.summary()
        );
        // assert_passed panics on a rejected report, with the summary as its message.
        let panic =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| report.assert_passed()))
                .unwrap_err();
        let message = panic.downcast_ref::<String>().cloned().unwrap_or_default();
        assert!(message.contains("REJECTED"), "{message}");
        let mut short = |rule: RingRule, cells: &mut [u8], p: f64, seed: u64| {
            ReferenceLattice
                .step_from(rule, cells, p, seed)
                .unwrap()
                .saturating_sub(1)
        };
        let report = transition_test(&mut short, &point, &starts, 4000, 7, 1e-6).unwrap();
        assert!(!report.passed());
        // From `#.#.`, `.##.` is reached by exactly one hop: with 0 hops it is an
        // impossible outcome (the first in key order), named in the summary.
        let s = &report.starts[0];
        assert_eq!(s.chi_square.p_value, 0.0);
        assert_eq!(s.chi_square.impossible.map(|x| x.0), Some((0b0110, 0)));
        assert!(
            report
                .summary()
                .contains("impossible outcome .##. with 0 hops seen"),
            "{}",
            report.summary()
        );
        assert_eq!(report.worst().unwrap().chi_square.p_value, 0.0);
    }

    #[test]
    fn the_transition_test_refuses_bad_arguments_and_bad_simulators_naming_them() {
        // The doc of transition_test, # Errors, one case each.
        let (point, start, _) = parallel_4_2();
        let lattice = &mut ReferenceLattice;
        let err = |r: Result<TransitionReport, Error>| r.unwrap_err().to_string();
        for alpha in [0.0, 1.0, f64::NAN] {
            let e = err(transition_test(lattice, &point, &[start], 100, 1, alpha));
            assert!(
                e.contains(&format!("alpha = {alpha} is outside (0, 1)")),
                "{e}"
            );
        }
        let e = err(transition_test(lattice, &point, &[], 100, 1, 1e-6));
        assert!(e.contains("number of starts = 0"), "{e}");
        // MAX_TRANSITION_CELLS = 12: L = 12 is tested, L = 13 refused.
        let edge = RingPoint::new(RingRule::Parallel, 12, 2, (1, 2)).unwrap();
        assert!(transition_test(lattice, &edge, &[0b101], 400, 1, 1e-6)
            .unwrap()
            .passed());
        let big = RingPoint::new(RingRule::Parallel, 13, 2, (1, 2)).unwrap();
        let e = err(transition_test(lattice, &big, &[0b101], 100, 1, 1e-6));
        assert!(e.contains("L = 13 exceeds 12"), "{e}");
        // A start with the wrong number of particles, or a particle beyond cell L - 1.
        for bad in [0b0111u32, 0b0001, 0b10001] {
            let e = err(transition_test(lattice, &point, &[bad], 100, 1, 1e-6));
            assert!(
                e.contains(&format!(
                    "start {bad:#b} is not a configuration of N = 2 particles on L = 4 cells"
                )),
                "{e}"
            );
        }
        // A simulator that loses a particle, or writes a 2 (the particle count kept).
        let mut loses = |_rule: RingRule, cells: &mut [u8], _p: f64, _seed: u64| {
            cells.fill(0);
            0u64
        };
        let e = err(transition_test(&mut loses, &point, &[start], 100, 1, 1e-6));
        assert!(
            e.contains("the simulator returned cells [0, 0, 0, 0]"),
            "{e}"
        );
        let mut doubles = |_rule: RingRule, cells: &mut [u8], _p: f64, _seed: u64| {
            cells.copy_from_slice(&[2, 0, 0, 0]);
            0u64
        };
        let e = err(transition_test(
            &mut doubles,
            &point,
            &[start],
            100,
            1,
            1e-6,
        ));
        assert!(
            e.contains("the simulator returned cells [2, 0, 0, 0]"),
            "{e}"
        );
        // 10 samples of 4 outcomes of probability 1/4: each expected 2.5 < 5 times, all
        // pooled into one cell, nothing to test.
        let e = err(transition_test(lattice, &point, &[start], 10, 1, 1e-6));
        assert!(
            e.contains("10 samples per start are too few to test start #.#. (4 outcomes"),
            "{e}"
        );
        // A deterministic step (rule-184 at p = 1) has one outcome: nothing to pool, and
        // 10 samples suffice.
        let det = RingPoint::new(RingRule::Rule184, 4, 2, (1, 1)).unwrap();
        let report = transition_test(lattice, &det, &[start], 10, 1, 1e-6).unwrap();
        assert!(report.passed(), "{}", report.summary());
        assert_eq!(report.starts[0].outcomes, 1);
    }

    #[test]
    fn holm_orders_the_starts_by_p_value() {
        // Holm over the starts: the smallest p-value is compared with alpha / m, the next
        // with alpha / (m - 1) (here m = 2: 0.5e-6 and 1e-6), each start keeps its place.
        let (point, start, _) = parallel_4_2();
        let report = transition_test(
            &mut ReferenceLattice,
            &point,
            &[start, 0b0011],
            4000,
            7,
            1e-6,
        )
        .unwrap();
        let (a, b) = (&report.starts[0], &report.starts[1]);
        assert_eq!((a.start, b.start), (start, 0b0011));
        assert_eq!((a.samples, b.samples), (4000, 4000));
        let (low, high) = if a.chi_square.p_value <= b.chi_square.p_value {
            (a, b)
        } else {
            (b, a)
        };
        assert!((low.threshold - 0.5e-6).abs() < 1e-18, "{}", low.threshold);
        assert!((high.threshold - 1e-6).abs() < 1e-18, "{}", high.threshold);
        assert_eq!(report.worst().unwrap().start, low.start);
    }
}
