//! The exact Markov chain of small Nagel-Schreckenberg rings (DESIGN.md 2.9): exact
//! rational parameters, the one-step kernel on (position, velocity) states, the states
//! reachable from the megajam, and the exact stationary flow through [`crate::markov`].
//!
//! # State
//! A state is the list of cells, packed 4 bits per cell into a `u128` ([`Cells`]): 0 for
//! an empty cell, `v + 1` for a car of velocity `v`; so `L <= 32` and `vmax <= 14`. The
//! kernel commutes with rotations of the ring and the hop count is rotation-invariant,
//! so [`solve`] works on the rotation classes (each state replaced by its least
//! rotation, [`canonical`]): the lumped chain is again Markov, its stationary law is the
//! image of the full one, and it has about `L` times fewer states. [`chain`] with
//! `reduced = false` builds the full chain (the check in `tests/nasch_exact.rs`).
//!
//! # Method
//! Breadth-first search from the megajam (cars in cells `0..N`, at rest) over the
//! states with positive probability; closed classes and their exact stationary laws
//! from [`crate::markov`]; `J = (1/L) sum pi(s) E[sum v | s]`. Every closed class
//! found from the megajam is reported; `tests/nasch_exact.rs` checks on small rings that
//! searching from every state finds no other.
//!
//! The kernel is built twice, independently: [`kernel`] as the product of the cars'
//! independent two-point laws, [`kernel_by_coins`] by enumerating every car's coin and
//! running a literal cell-by-cell step; the tests compare them exactly.
//!
//! The exact variance of the hop count (certification issue) plugs in here: it takes
//! the kernel with its hop counts ([`kernel`] on [`Chain::states`]) and the stationary
//! law, through the variance routine of [`crate::markov`] (built elsewhere): not written
//! here on purpose.
//!
//! # Limits
//! The stationary solve is dense (`O(s^3)` per prime, [`crate::markov::stationary`]) up
//! to [`DENSE_MAX`] states and sparse beyond (Wiedemann, `O(s nnz)` per prime,
//! [`crate::markov::stationary_sparse`]); [`MAX_STATES`] bounds it. Measured
//! (`examples/nasch_limits.rs`, p_brake = 1/4, vmax = 2, the largest chain over N, wall
//! time on 2 cores shared with other builds, load about 8): 270 rotation classes at L = 10
//! in 0.09 s, 604 at L = 11 in 0.7 s, 1,284 at L = 12 in 5.3 s, 2,942 at L = 13 in 126 s.
//! With the dense solve alone the same chains took 0.8-1.4 s, 10-15 s and 783 s. The
//! counts grow about 2.2 times per cell and barely depend on vmax once vmax >= 3
//! (`examples/nasch_counts.rs`; table in `docs/physics.md`).

use super::{check_vmax, Nasch};
use crate::error::Error;
use crate::format::exact_rational;
use crate::markov::{closed_classes, stationary, stationary_sparse, Row};
use crate::parse::{parse_exact_within, InputLimits};
use rug::Rational;
use std::collections::{BTreeMap, HashMap, VecDeque};

/// The largest ring of the exact chain (4 bits per cell in a `u128`).
pub const EXACT_MAX_L: u32 = 32;
/// The largest `vmax` of the exact chain (velocity `v` is stored as `v + 1 <= 15`).
pub const EXACT_MAX_VMAX: u32 = 14;
/// The most rotation classes [`solve`] accepts, so that it answers in seconds (L <= 12
/// for every vmax: see the module's Limits). [`chain`] and [`solve_chain`] take any
/// limit.
pub const MAX_STATES: usize = 1500;
/// The largest closed class solved densely ([`crate::markov::stationary`], `O(s^3)` per
/// prime); larger ones by Wiedemann's sparse method ([`crate::markov::stationary_sparse`],
/// `O(s nnz)` per prime; the lifted law is verified exactly either way).
pub const DENSE_MAX: usize = 256;

/// The parameters of a Nagel-Schreckenberg rule with exact rational probabilities.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NaschExact {
    vmax: u32,
    p_brake: Rational,
    p0: Option<Rational>,
}

fn prob_range(what: &str) -> String {
    format!("[0, 1) (at {what} = 1 a stopped car never restarts: the chain is reducible)")
}

impl NaschExact {
    /// The rule with `vmax >= 1`, `p_brake` in `[0, 1)` and optional slow-to-start `p0`
    /// in `[0, 1)`, each in any exact form ([`crate::parse::ExactInput`]: `(num, den)`, an
    /// exact decimal `&str`, an `f64` at its exact binary value, a `Rational`; both of the
    /// same type).
    ///
    /// # Errors
    /// [`Error::Parse`] for a value that is not exact; [`Error::OutOfRange`] naming the
    /// value exactly (`vmax = 0`, `p_brake = 1`, ...).
    pub fn new<P: crate::parse::ExactInput>(
        vmax: u64,
        p_brake: P,
        p0: Option<P>,
    ) -> Result<NaschExact, Error> {
        let p_brake = p_brake.to_exact("p_brake")?;
        let p0 = p0.map(|q| q.to_exact("p0")).transpose()?;
        let p0_text = p0.as_ref().map(exact_rational);
        NaschExact::checked(
            vmax,
            p_brake.clone(),
            &exact_rational(&p_brake),
            p0,
            p0_text,
        )
    }

    /// The rule from the text a user typed (`0.25`, `1/4`): errors name the text.
    ///
    /// # Errors
    /// [`Error::Parse`] for text that is not an exact number; [`Error::OutOfRange`]
    /// naming the text as typed.
    pub fn parse(vmax: u64, p_brake: &str, p0: Option<&str>) -> Result<NaschExact, Error> {
        NaschExact::parse_within(vmax, p_brake, p0, &InputLimits::DEFAULT)
    }

    /// [`NaschExact::parse`] with the given ceilings on the size of each exact input
    /// ([`crate::parse::parse_exact_within`]; the CLI's `--max-input-digits`).
    ///
    /// # Errors
    /// As [`NaschExact::parse`], and an input beyond `limits`, named as typed.
    pub fn parse_within(
        vmax: u64,
        p_brake: &str,
        p0: Option<&str>,
        limits: &InputLimits,
    ) -> Result<NaschExact, Error> {
        let pb = parse_exact_within("p_brake", p_brake, limits)?;
        let q0 = p0
            .map(|t| parse_exact_within("p0", t, limits))
            .transpose()?;
        NaschExact::checked(
            vmax,
            pb,
            p_brake.trim(),
            q0,
            p0.map(|t| t.trim().to_string()),
        )
    }

    fn checked(
        vmax: u64,
        p_brake: Rational,
        p_brake_text: &str,
        p0: Option<Rational>,
        p0_text: Option<String>,
    ) -> Result<NaschExact, Error> {
        let vmax = check_vmax(vmax)?;
        let ok = |q: &Rational| *q >= 0 && *q < 1;
        if !ok(&p_brake) {
            return Err(Error::out_of_range(
                "p_brake",
                p_brake_text,
                &prob_range("p_brake"),
            ));
        }
        if let Some(q) = &p0 {
            if !ok(q) {
                return Err(Error::out_of_range(
                    "p0",
                    p0_text.unwrap_or_default(),
                    &prob_range("p0"),
                ));
            }
        }
        Ok(NaschExact { vmax, p_brake, p0 })
    }

    /// `vmax`.
    pub fn vmax(&self) -> u32 {
        self.vmax
    }
    /// `p_brake`, exactly.
    pub fn p_brake(&self) -> &Rational {
        &self.p_brake
    }
    /// `p0` as given (`None` without slow-to-start).
    pub fn p0(&self) -> Option<&Rational> {
        self.p0.as_ref()
    }
    /// The brake probability of a car whose velocity was `v_start` at the start of the
    /// step (`p0` for `v_start = 0` with slow-to-start, else `p_brake`).
    pub fn brake_probability(&self, v_start: u32) -> &Rational {
        match &self.p0 {
            Some(q) if v_start == 0 => q,
            _ => &self.p_brake,
        }
    }
    /// `true` when no coin is ever tossed (`p_brake = 0` and `p0` absent or 0).
    pub fn is_deterministic(&self) -> bool {
        self.p_brake == 0 && self.p0.as_ref().is_none_or(|q| *q == 0)
    }
    /// The same rule with the nearest `f64` probabilities (the lattice's).
    pub fn to_f64(&self) -> Nasch {
        let f = |q: &Rational| crate::scalar::nearest_f64(q);
        Nasch::new(self.vmax as u64, f(&self.p_brake), self.p0.as_ref().map(f))
            .expect("nearest f64 of a probability in [0, 1) stays in [0, 1)")
    }
    /// `nasch vmax=5 p_brake=0.25` (and ` p0=0.5` with slow-to-start).
    pub fn label(&self) -> String {
        let mut s = format!(
            "nasch vmax={} p_brake={}",
            self.vmax,
            exact_rational(&self.p_brake)
        );
        if let Some(q) = &self.p0 {
            s += &format!(" p0={}", exact_rational(q));
        }
        s
    }
}

/// A state of a small ring: 4 bits per cell, 0 = empty, `v + 1` = a car of velocity `v`.
pub type Cells = u128;

/// Checks that a ring of `l` cells fits the packing: `1 <= l <= EXACT_MAX_L` (32 cells
/// of 4 bits in a `u128`).
///
/// # Errors
/// [`Error::BadRing`] naming `l`.
pub fn check_packed(l: u64) -> Result<(), Error> {
    if !(1..=EXACT_MAX_L as u64).contains(&l) {
        return Err(Error::BadRing {
            reason: format!(
                "a packed NaSch state holds 1 to {EXACT_MAX_L} cells; L = {l} was given"
            ),
        });
    }
    Ok(())
}

/// The packed state of `cells` (0 = empty, `v + 1` = car), `cells.len() <= 32`, each at
/// most 15.
///
/// # Errors
/// As [`check_packed`] for `L = cells.len()`; [`Error::BadRing`] for a cell above 15.
pub fn encode(cells: &[u32]) -> Result<Cells, Error> {
    check_packed(cells.len() as u64)?;
    if let Some((i, &c)) = cells.iter().enumerate().find(|(_, &c)| c > 15) {
        return Err(Error::BadRing {
            reason: format!("cell {i} holds {c}; a packed cell holds 0 to 15"),
        });
    }
    Ok(cells
        .iter()
        .enumerate()
        .fold(0, |acc, (i, &c)| acc | ((c as u128) << (4 * i))))
}

/// The cells of a packed state of a ring of `l` cells.
///
/// # Errors
/// As [`check_packed`].
pub fn decode(s: Cells, l: u32) -> Result<Vec<u32>, Error> {
    check_packed(l as u64)?;
    Ok(unpack(s, l))
}

/// [`decode`] for a checked `l`.
fn unpack(s: Cells, l: u32) -> Vec<u32> {
    (0..l).map(|i| ((s >> (4 * i)) & 15) as u32).collect()
}

/// The state rotated by `k` cells forward (cell `i` goes to `i + k mod l`).
fn rotate(s: Cells, l: u32, k: u32) -> Cells {
    if k.is_multiple_of(l) {
        return s;
    }
    let bits = 4 * l;
    let mask: u128 = if bits == 128 { !0 } else { (1u128 << bits) - 1 };
    let k = 4 * (k % l);
    ((s << k) | (s >> (bits - k))) & mask
}

/// The least rotation of a state (its rotation class's representative).
///
/// # Errors
/// As [`check_packed`].
pub fn canonical(s: Cells, l: u32) -> Result<Cells, Error> {
    check_packed(l as u64)?;
    Ok(least_rotation(s, l))
}

/// [`canonical`] for a checked `l` (`1 <= l <= 32`).
fn least_rotation(s: Cells, l: u32) -> Cells {
    (0..l).map(|k| rotate(s, l, k)).fold(s, Cells::min)
}

/// The megajam: cars in cells `0..n`, at rest.
///
/// # Errors
/// As [`check_packed`] for `L = n`.
pub fn megajam(n: u32) -> Result<Cells, Error> {
    check_packed(n as u64)?;
    Ok((0..n).fold(0, |acc, i| acc | (1u128 << (4 * i))))
}

/// One outcome of a step.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Transition {
    /// The state after the step.
    pub next: Cells,
    /// Cells advanced during the step (`sum v`).
    pub hops: u32,
    /// The probability, exactly.
    pub prob: Rational,
}

/// Checks a ring for the exact chain: `0 < N < L <= EXACT_MAX_L`, `vmax <=
/// EXACT_MAX_VMAX`.
///
/// # Errors
/// [`Error::BadRing`] naming the values.
pub fn check_ring(rule: &NaschExact, l: u64, n: u64) -> Result<(), Error> {
    crate::lattice::check_ring_size(l, n)?;
    if l > EXACT_MAX_L as u64 || n == 0 || n == l {
        return Err(Error::BadRing {
            reason: format!(
                "the exact NaSch chain takes 0 < N < L <= {EXACT_MAX_L}; L = {l}, N = {n}"
            ),
        });
    }
    if rule.vmax > EXACT_MAX_VMAX {
        return Err(Error::BadRing {
            reason: format!(
                "the exact NaSch chain takes vmax <= {EXACT_MAX_VMAX}; vmax = {} was given",
                rule.vmax
            ),
        });
    }
    Ok(())
}

/// The exact one-step kernel from state `s` of a ring of `l` cells, built as the product
/// of the cars' independent laws: car `i` at `x` with velocity `v` and `gap` empty cells
/// ahead reaches `w = min(v + 1, vmax, gap)`, then `w - 1` with probability `q` (its brake
/// probability, [`NaschExact::brake_probability`]`(v)`) when `w > 0`; it contributes
/// `w' + 1` at cell `x + w'` and `w'` hops. Outcomes with probability 0 are left out;
/// outcomes are sorted.
///
/// # Errors
/// As [`check_packed`].
pub fn kernel(rule: &NaschExact, l: u32, s: Cells) -> Result<Vec<Transition>, Error> {
    let cells = decode(s, l)?;
    let cars: Vec<u32> = (0..l).filter(|&i| cells[i as usize] != 0).collect();
    let n = cars.len();
    let mut out: Vec<(Cells, u32, Rational)> = vec![(0, 0, Rational::from(1))];
    for (k, &x) in cars.iter().enumerate() {
        let v = cells[x as usize] - 1;
        let ahead = cars[(k + 1) % n];
        let gap = (ahead + l - x - 1) % l;
        let gap = if n == 1 { l - 1 } else { gap };
        let w = (v + 1).min(rule.vmax).min(gap);
        let q = rule.brake_probability(v);
        let mut options: Vec<(u32, Rational)> = Vec::with_capacity(2);
        if w > 0 && *q != 0 {
            options.push((w, Rational::from(1) - q));
            options.push((w - 1, q.clone()));
        } else {
            options.push((w, Rational::from(1)));
        }
        let mut next = Vec::with_capacity(out.len() * options.len());
        for (state, hops, prob) in &out {
            for (w, pw) in &options {
                let cell = (x + w) % l;
                next.push((
                    state | (((w + 1) as u128) << (4 * cell)),
                    hops + w,
                    Rational::from(prob * pw),
                ));
            }
        }
        out = next;
    }
    let mut t: Vec<Transition> = out
        .into_iter()
        .map(|(next, hops, prob)| Transition { next, hops, prob })
        .collect();
    t.sort();
    Ok(t)
}

/// The same kernel built independently: every car's coin (heads = slow down) is
/// enumerated, `2^N` coin vectors with probability `prod q_k^{c_k} (1 - q_k)^{1 - c_k}`,
/// and each is run through a literal step on the cell array (gaps counted by scanning
/// the cells ahead); equal `(next, hops)` are merged and probability-0 outcomes dropped.
/// `N <= 16`.
///
/// # Errors
/// As [`check_packed`]; [`Error::BadRing`] for more than 16 cars.
pub fn kernel_by_coins(rule: &NaschExact, l: u32, s: Cells) -> Result<Vec<Transition>, Error> {
    let old = decode(s, l)?;
    let lu = l as usize;
    let cars: Vec<usize> = (0..lu).filter(|&i| old[i] != 0).collect();
    if cars.len() > 16 {
        return Err(Error::BadRing {
            reason: format!(
                "kernel_by_coins enumerates 2^N coin vectors: N = {} cars exceed 16",
                cars.len()
            ),
        });
    }
    let mut merged: BTreeMap<(Cells, u32), Rational> = BTreeMap::new();
    for coins in 0u32..(1 << cars.len()) {
        let mut prob = Rational::from(1);
        let mut new = vec![0u32; lu];
        let mut hops = 0;
        for (k, &i) in cars.iter().enumerate() {
            let v = old[i] - 1;
            let heads = (coins >> k) & 1 == 1;
            let q = rule.brake_probability(v);
            if heads {
                prob *= q;
            } else {
                prob *= Rational::from(1) - q;
            }
            // The empty cells ahead, up to the next car (the car's own cell ends the
            // scan on a ring it is alone on: gap = L - 1).
            let mut gap = 0;
            while old[(i + gap + 1) % lu] == 0 {
                gap += 1;
            }
            let mut u = (v + 1).min(rule.vmax).min(gap as u32);
            if heads && u > 0 {
                u -= 1;
            }
            new[(i + u as usize) % lu] = u + 1;
            hops += u;
        }
        if prob != 0 {
            *merged.entry((encode(&new)?, hops)).or_default() += prob;
        }
    }
    Ok(merged
        .into_iter()
        .map(|((next, hops), prob)| Transition { next, hops, prob })
        .collect())
}

/// The reachable chain of a small ring.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// Cells.
    pub l: u32,
    /// Cars.
    pub n: u32,
    /// `true`: states are rotation classes (least rotations).
    pub reduced: bool,
    /// The states reachable from the megajam, in the order found (the megajam first).
    pub states: Vec<Cells>,
    /// The exact kernel's rows on [`Chain::states`].
    pub rows: Vec<Row>,
    /// `E[sum v | state]`, exactly.
    pub mean_hops: Vec<Rational>,
}

/// The states reachable from the megajam and the exact kernel on them (rotation classes
/// when `reduced`).
///
/// # Errors
/// As [`check_ring`]; [`Error::Unsupported`] beyond `max_states` states.
pub fn chain(
    rule: &NaschExact,
    l: u32,
    n: u32,
    reduced: bool,
    max_states: usize,
) -> Result<Chain, Error> {
    check_ring(rule, l as u64, n as u64)?;
    let norm = |s: Cells| if reduced { least_rotation(s, l) } else { s };
    let start = norm(megajam(n)?);
    let mut index: HashMap<Cells, usize> = HashMap::new();
    let mut states = vec![start];
    index.insert(start, 0);
    let mut queue = VecDeque::from([0usize]);
    let mut rows: Vec<Row> = Vec::new();
    let mut mean_hops: Vec<Rational> = Vec::new();
    while let Some(i) = queue.pop_front() {
        debug_assert_eq!(i, rows.len());
        let mut row: BTreeMap<usize, Rational> = BTreeMap::new();
        let mut h = Rational::new();
        for t in kernel(rule, l, states[i])? {
            h += Rational::from(&t.prob * t.hops);
            let next = norm(t.next);
            let j = match index.get(&next) {
                Some(&j) => j,
                None => {
                    let j = states.len();
                    if j >= max_states {
                        return Err(Error::Unsupported {
                            reason: format!(
                                "{} on L = {l}, N = {n}: more than {max_states} reachable states",
                                rule.label()
                            ),
                        });
                    }
                    states.push(next);
                    index.insert(next, j);
                    queue.push_back(j);
                    j
                }
            };
            *row.entry(j).or_default() += t.prob;
        }
        rows.push(row.into_iter().collect());
        mean_hops.push(h);
    }
    Ok(Chain {
        l,
        n,
        reduced,
        states,
        rows,
        mean_hops,
    })
}

/// One closed class and its exact stationary law.
#[derive(Clone, Debug, PartialEq)]
pub struct ClassSolution {
    /// The class's states (as in [`Chain::states`]).
    pub states: Vec<Cells>,
    /// `pi`, exactly, in the same order.
    pub measure: Vec<Rational>,
    /// The exact stationary flow `E[sum v] / L`.
    pub flow: Rational,
}

/// The exact solution of a small ring.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Cells.
    pub l: u32,
    /// Cars.
    pub n: u32,
    /// How many states were reachable from the megajam.
    pub reachable: usize,
    /// Every closed class reachable from the megajam.
    pub classes: Vec<ClassSolution>,
}

impl Solution {
    /// The common flow of the closed classes.
    ///
    /// # Errors
    /// [`Error::Unsupported`] when the classes' flows differ (naming them).
    pub fn flow(&self) -> Result<Rational, Error> {
        let first = &self.classes[0].flow;
        if self.classes.iter().all(|c| &c.flow == first) {
            Ok(first.clone())
        } else {
            Err(Error::Unsupported {
                reason: format!(
                    "L = {}, N = {}: the closed classes have different flows: {}",
                    self.l,
                    self.n,
                    self.classes
                        .iter()
                        .map(|c| exact_rational(&c.flow))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
        }
    }
    /// The velocity `J L / N` (cells per car per step).
    ///
    /// # Errors
    /// As [`Solution::flow`].
    pub fn velocity(&self) -> Result<Rational, Error> {
        Ok(self.flow()? * Rational::from((self.l, self.n)))
    }
}

/// Solves a built chain: closed classes, exact stationary laws, flows.
///
/// # Errors
/// As [`crate::markov::stationary`].
pub fn solve_chain(c: &Chain) -> Result<Solution, Error> {
    let mut classes = Vec::new();
    for class in closed_classes(&c.rows) {
        let measure = if class.len() <= DENSE_MAX {
            stationary(&c.rows, &class)?
        } else {
            stationary_sparse(&c.rows, &class)?
        };
        let mut flow = Rational::new();
        for (k, &i) in class.iter().enumerate() {
            flow += Rational::from(&measure[k] * &c.mean_hops[i]);
        }
        flow /= c.l;
        classes.push(ClassSolution {
            states: class.iter().map(|&i| c.states[i]).collect(),
            measure,
            flow,
        });
    }
    Ok(Solution {
        l: c.l,
        n: c.n,
        reachable: c.states.len(),
        classes,
    })
}

/// The exact stationary flow of the ring of `l` cells and `n` cars: the rotation-reduced
/// chain from the megajam, solved exactly.
///
/// # Errors
/// As [`chain`] (at most [`MAX_STATES`] states) and [`solve_chain`].
///
/// # Examples
/// ```
/// use asep_oracle::models::nasch::exact::{solve, NaschExact};
/// use rug::Rational;
/// // vmax = 1 is the parallel rule with p = 1 - p_brake: L = 10, N = 5, p = 1/2 gives
/// // 535/3340 (DESIGN.md 2.3).
/// let rule = NaschExact::new(1, Rational::from((1, 2)), None).unwrap();
/// assert_eq!(solve(&rule, 10, 5).unwrap().flow().unwrap(), Rational::from((535, 3340)));
/// ```
pub fn solve(rule: &NaschExact, l: u32, n: u32) -> Result<Solution, Error> {
    solve_chain(&chain(rule, l, n, true, MAX_STATES)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoding_round_trips_and_rotates() {
        let c = vec![0, 3, 0, 1, 0];
        let s = encode(&c).unwrap();
        assert_eq!(decode(s, 5).unwrap(), c);
        assert_eq!(decode(rotate(s, 5, 1), 5).unwrap(), vec![0, 0, 3, 0, 1]);
        assert_eq!(decode(rotate(s, 5, 4), 5).unwrap(), vec![3, 0, 1, 0, 0]);
        assert_eq!(
            canonical(s, 5).unwrap(),
            canonical(rotate(s, 5, 2), 5).unwrap()
        );
        let full = encode(&[1; 32]).unwrap();
        assert_eq!(rotate(full, 32, 7), full);
    }

    #[test]
    fn the_packing_refuses_what_it_cannot_hold() {
        // 33 cells, a cell value of 16, an empty ring, and 17 cars for the coin kernel.
        let e = encode(&[0; 33]).unwrap_err().to_string();
        assert!(e.contains("L = 33"), "{e}");
        let e = encode(&[0, 16]).unwrap_err().to_string();
        assert!(e.contains("cell 1 holds 16"), "{e}");
        // 15 is the largest value a packed cell holds (4 bits), and it round-trips.
        assert_eq!(decode(encode(&[15, 0]).unwrap(), 2).unwrap(), vec![15, 0]);
        assert!(decode(0, 0).is_err() && decode(0, 33).is_err());
        assert!(canonical(0, 0).is_err() && megajam(33).is_err());
        let rule = NaschExact::new(2, (1, 4), None).unwrap();
        let e = kernel_by_coins(&rule, 20, megajam(17).unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("N = 17"), "{e}");
        assert!(kernel(&rule, 40, 0).is_err());
    }

    #[test]
    fn the_coin_kernel_takes_its_documented_sixteen_cars() {
        // N <= 16 cars: 16 cars at speed 1 on every other cell of L = 32, each with one
        // empty cell ahead, so each of the 2^16 coin vectors has its own outcome; the
        // enumeration equals the product construction. (17 cars are refused above.)
        let rule = NaschExact::new(2, (1, 4), None).unwrap();
        let cells: Vec<u32> = (0..32).map(|i| if i % 2 == 0 { 2 } else { 0 }).collect();
        let s = encode(&cells).unwrap();
        let by_coins = kernel_by_coins(&rule, 32, s).unwrap();
        assert_eq!(by_coins.len(), 1 << 16);
        assert_eq!(by_coins, kernel(&rule, 32, s).unwrap());
    }

    #[test]
    fn the_velocity_is_the_flow_times_l_over_n() {
        // vmax = 1 is the parallel rule with p = 1 - p_brake: L = 10, N = 5, p = 1/2 has
        // J = 535/3340 (DESIGN.md 2.3, as in `solve`'s example), so v = J L / N = 107/334.
        let rule = NaschExact::new(1, (1, 2), None).unwrap();
        let s = solve(&rule, 10, 5).unwrap();
        assert_eq!(s.flow().unwrap(), Rational::from((535, 3340)));
        assert_eq!(s.velocity().unwrap(), Rational::from((107, 334)));
        // Deterministic NaSch (p_brake = 0) below rho = 1/(vmax + 1) flows freely: every
        // car at vmax, v = 2 and J = rho vmax = 3/5 for L = 10, N = 3, vmax = 2.
        let rule = NaschExact::new(2, (0, 1), None).unwrap();
        let s = solve(&rule, 10, 3).unwrap();
        assert_eq!(s.velocity().unwrap(), 2);
        assert_eq!(s.flow().unwrap(), Rational::from((3, 5)));
    }

    #[test]
    fn parse_names_the_text_as_typed() {
        let e = NaschExact::parse(5, "1.0", None).unwrap_err().to_string();
        assert!(e.contains("p_brake = 1.0"), "{e}");
        // The error says which range is allowed and why 1 is not in it.
        assert!(e.contains("[0, 1)") && e.contains("never restarts"), "{e}");
        let e = NaschExact::parse(5, "0.25", Some("2/2"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("p0 = 2/2"), "{e}");
        let e = NaschExact::parse(0, "0.25", None).unwrap_err().to_string();
        assert!(e.contains("vmax = 0"), "{e}");
        assert!(NaschExact::parse(5, "-0.1", None).is_err());
        assert!(NaschExact::parse(5, "nan", None).is_err());
        assert_eq!(
            NaschExact::parse(5, "0.25", Some("1/2")).unwrap().label(),
            "nasch vmax=5 p_brake=0.25 p0=0.5"
        );
    }

    #[test]
    fn the_rule_reports_what_it_was_given() {
        // p0 as given; deterministic only when no coin is ever tossed (p_brake = 0 and
        // p0 absent or 0): slow-to-start with p0 = 1/2 tosses one at v = 0.
        let slow = NaschExact::parse(3, "0", Some("1/2")).unwrap();
        assert_eq!(slow.p0(), Some(&Rational::from((1, 2))));
        assert!(!slow.is_deterministic());
        let plain = NaschExact::parse(3, "0", None).unwrap();
        assert_eq!(plain.p0(), None);
        assert!(plain.is_deterministic());
        assert!(NaschExact::parse(3, "0", Some("0"))
            .unwrap()
            .is_deterministic());
        assert!(!NaschExact::parse(3, "1/4", None)
            .unwrap()
            .is_deterministic());
    }

    #[test]
    fn the_ring_check_takes_its_documented_largest_ring_and_vmax() {
        // EXACT_MAX_L = 32 cells of 4 bits fill the u128; EXACT_MAX_VMAX = 14 keeps v + 1
        // in a cell. Both edges are served, one past each is refused naming the value.
        let top = NaschExact::new(u64::from(EXACT_MAX_VMAX), (1, 4), None).unwrap();
        assert!(check_ring(&top, u64::from(EXACT_MAX_L), 1).is_ok());
        let e = check_ring(&top, u64::from(EXACT_MAX_L) + 1, 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("L = 33, N = 1"), "{e}");
        let past = NaschExact::new(u64::from(EXACT_MAX_VMAX) + 1, (1, 4), None).unwrap();
        let e = check_ring(&past, 10, 3).unwrap_err().to_string();
        assert!(e.contains("vmax = 15 was given"), "{e}");
    }
}
