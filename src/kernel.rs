//! Small-lattice configurations and exact one-step kernels: bit helpers (bit `i` set =
//! cell `i` occupied), the outcomes of one step ([`Transition`], [`Outcomes`]) and
//! the enumeration of configurations. Every rule room states its exact kernel with these,
//! once, generic over the weight arithmetic ([`Weight`]): exact rationals under feature
//! `mpfr`, proved enclosures ([`crate::scalar::Enclosure`]) in pure Rust.

use crate::error::Error;
pub use crate::scalar::{Coins, Weight};
use std::collections::BTreeMap;

/// The weight type a kernel's probabilities have by default: `rug::Rational` (exact)
/// with feature `mpfr`, [`crate::scalar::Enclosure`] (proved enclosures) without.
#[cfg(feature = "mpfr")]
pub type DefaultWeight = rug::Rational;
/// The weight type a kernel's probabilities have by default: `rug::Rational` (exact)
/// with feature `mpfr`, [`crate::scalar::Enclosure`] (proved enclosures) without.
#[cfg(not(feature = "mpfr"))]
pub type DefaultWeight = crate::scalar::Enclosure;

/// One outcome of a one-step kernel: the next configuration, the hops made, and the
/// probability (exact, or a proved enclosure: the weight `W`).
#[derive(Clone, Debug, PartialEq)]
pub struct Transition<W = DefaultWeight> {
    /// The configuration after the step (bit `i` = cell `i`).
    pub next: u32,
    /// Hops (cells moved, summed over particles) during the step.
    pub hops: u32,
    /// The probability.
    pub prob: W,
}

/// Outcomes being accumulated: equal `(next, hops)` pairs are merged.
#[derive(Clone, Debug)]
pub struct Outcomes<W = DefaultWeight> {
    map: BTreeMap<(u32, u32), W>,
}

impl<W> Default for Outcomes<W> {
    fn default() -> Self {
        Outcomes {
            map: BTreeMap::new(),
        }
    }
}

impl<W: Weight> Outcomes<W> {
    /// The point mass at `(config, 0)`.
    pub fn start(config: u32) -> Outcomes<W> {
        let mut o = Outcomes::default();
        o.add(config, 0, W::one());
        o
    }
    /// Adds `prob` to the outcome `(next, hops)` (zero probabilities are dropped).
    pub fn add(&mut self, next: u32, hops: u32, prob: W) {
        if prob.is_zero() {
            return;
        }
        match self.map.entry((next, hops)) {
            std::collections::btree_map::Entry::Vacant(e) => {
                e.insert(prob);
            }
            std::collections::btree_map::Entry::Occupied(mut e) => e.get_mut().accumulate(&prob),
        }
    }
    /// The outcomes so far.
    pub fn iter(&self) -> impl Iterator<Item = (u32, u32, &W)> {
        self.map.iter().map(|(&(c, h), q)| (c, h, q))
    }
    /// The sorted list of transitions.
    pub fn into_transitions(self) -> Vec<Transition<W>> {
        self.map
            .into_iter()
            .map(|((next, hops), prob)| Transition { next, hops, prob })
            .collect()
    }
}

/// `true` when cell `i` of `config` is occupied.
#[inline]
pub fn occupied(config: u32, i: u32) -> bool {
    (config >> i) & 1 == 1
}

/// The cell after `i` on a ring of `l` cells.
#[inline]
pub fn next_cell(i: u32, l: u32) -> u32 {
    if i + 1 == l {
        0
    } else {
        i + 1
    }
}

/// `config` with the particle at `i` moved to `j` (`i` occupied, `j` empty).
#[inline]
pub fn moved(config: u32, i: u32, j: u32) -> u32 {
    debug_assert!(occupied(config, i) && !occupied(config, j));
    (config & !(1 << i)) | (1 << j)
}

/// The largest ring [`configurations`] enumerates (bit `i` of a `u32` is cell `i`).
pub const CONFIGURATIONS_MAX_L: u32 = 30;

/// Every configuration of `n` particles on `l <= 30` cells, increasing (Gosper's hack).
///
/// # Errors
/// [`Error::BadRing`] for `l > 30` or `n > l`; [`Error::Unsupported`] when the
/// `C(l, n)` configurations (4 bytes each) do not fit in the memory the process may use
/// ([`crate::memory::check_fits`]).
pub fn configurations(l: u32, n: u32) -> Result<Vec<u32>, Error> {
    configurations_within(l, n, crate::memory::available_bytes())
}

/// [`configurations`] against a given memory limit (`None`: no limit known).
fn configurations_within(
    l: u32,
    n: u32,
    limit: Option<crate::memory::Limit>,
) -> Result<Vec<u32>, Error> {
    if l > CONFIGURATIONS_MAX_L || n > l {
        return Err(Error::BadRing {
            reason: format!(
                "configurations: L = {l}, N = {n}; the enumeration takes N <= L <= {CONFIGURATIONS_MAX_L}"
            ),
        });
    }
    let count = (0..n).fold(1u64, |acc, i| acc * u64::from(l - i) / u64::from(i + 1));
    crate::memory::check_fits_within(
        &format!("the C({l}, {n}) = {count} configurations"),
        count.saturating_mul(4),
        limit,
    )?;
    if n == 0 {
        return Ok(vec![0]);
    }
    let mut out = Vec::new();
    let mut c: u32 = (1u32 << n) - 1;
    while c < (1u32 << l) {
        out.push(c);
        let u = c & c.wrapping_neg();
        let v = c + u;
        c = v | (((v ^ c) / u) >> 2);
    }
    Ok(out)
}

/// `p^k`.
pub fn rpow<W: Weight>(p: &W, k: u32) -> W {
    p.pow(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configurations_are_all_subsets_of_size_n() {
        assert_eq!(
            configurations(4, 2).unwrap(),
            vec![0b0011, 0b0101, 0b0110, 0b1001, 0b1010, 0b1100]
        );
        assert_eq!(configurations(10, 5).unwrap().len(), 252);
        assert!(configurations(31, 2).is_err() && configurations(5, 6).is_err());
        assert_eq!(configurations(3, 0).unwrap(), vec![0]);
        assert_eq!(configurations(3, 3).unwrap(), vec![0b111]);
    }

    #[test]
    fn the_enumeration_takes_its_documented_largest_ring_and_states_its_cost() {
        // L = 30 is served (bit 29 is the last cell), L = 31 refused naming it.
        let one = configurations(30, 1).unwrap();
        assert_eq!(one.len(), 30);
        assert_eq!((one[0], one[29]), (1, 1 << 29));
        assert_eq!(configurations(30, 29).unwrap().len(), 30);
        assert!(configurations(31, 1)
            .unwrap_err()
            .to_string()
            .contains("L = 31"));
        // The estimate before allocating: C(30, 15) = 155117520 (by hand: 30! / (15!)^2),
        // 4 bytes each, against a limit of 1 MB.
        let small = || {
            Some(crate::memory::Limit {
                bytes: 1_000_000,
                source: "a test",
            })
        };
        let e = configurations_within(30, 15, small())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("C(30, 15) = 155117520 configurations") && e.contains("(620470080 bytes)"),
            "{e}"
        );
        let e = configurations_within(24, 12, small())
            .unwrap_err()
            .to_string();
        assert!(e.contains("C(24, 12) = 2704156 configurations"), "{e}");
        assert_eq!(configurations_within(20, 3, small()).unwrap().len(), 1140);
    }
}
