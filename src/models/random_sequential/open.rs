//! Random-sequential update on an open chain: a time step is `L + 1` elementary updates,
//! each picking one of the bonds `0 ..= L` uniformly (bond 0 the entry, bond `L` the
//! exit); the stationary law is that of the continuous-time chain with rates
//! `(alpha, p, beta)`.
//!
//! # Formula
//! Finite `L` (Derrida, Evans, Hakim, Pasquier, J. Phys. A 26 (1993) 1493, eq. (39)-(40)
//! in the notation `x = p/alpha`, `y = p/beta`):
//! `J_L = p Z_{L-1} / Z_L`, `Z_0 = 1`,
//! `Z_L = sum_{k=1}^{L} c_{L,k} h_k(x, y)`, `c_{L,k} = k (2L-1-k)! / (L! (L-k)!)`,
//! `h_k = sum_{j=0}^{k} x^j y^(k-j)`, which is DEHP's `(x^{k+1} - y^{k+1}) / (x - y)`
//! written as a sum of positive terms, so `alpha = beta` needs no special case and
//! nothing cancels. Checked exactly against the exact open chain (`tests/open_exact.rs`,
//! all `L <= 10` on a rational grid including `alpha = beta` and `p = 1`).
//!
//! Limits (DEHP 1993; Schuetz, Domany, J. Stat. Phys. 72 (1993) 277), `alpha_c = p/2`:
//! LD `J = alpha (p - alpha) / p`, bulk `alpha / p`; HD the mirror in `beta`;
//! MC `J = p / 4`, bulk `1/2`. In MC, `J_L = (p/4) (1 + 3/(2L) + O(1/L^2))` (DEHP 1993).
//!
//! On the line `alpha + beta = p` the stationary law is the Bernoulli product measure of
//! density `alpha / p` (DEHP 1993: one-dimensional representation of the algebra), so
//! `J_L = alpha beta / p` exactly for every `L` (`product_line_current`; checked against
//! the exact chain for `L <= 10`). That value can be a rounding boundary (`1/4` at
//! `alpha = beta = 1/2`, `p = 1`), so it is returned exactly rather than enclosed.

use super::RandomSequential;
use crate::calibration::Density;
#[cfg(feature = "mpfr")]
use crate::kernel::Transition;
#[cfg(feature = "mpfr")]
use crate::lattice::open::{elementary_kernel, OpenRates};
use crate::lattice::open::{OpenChain, OpenCoins};
use crate::models::open_law::OpenLaw;
use crate::scalar::Real;
use core::cmp::Ordering;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::{Float, Rational};

/// The largest `L` of the exact DEHP fraction (`O(L^2)` word operations: about 0.1 s at
/// `L = 10^4`).
pub const EXACT_MAX_L: u64 = 10_000;
/// The largest `L` of the DEHP decimal path (the enclosure costs `O(L)` per precision).
pub const DECIMAL_MAX_L: u64 = 10_000_000;

impl OpenLaw for RandomSequential {
    const HAS_LIMIT: bool = true;

    /// On the product line `alpha + beta = p`, `alpha beta / p` for every `L`; else DEHP's
    /// exact fraction up to [`EXACT_MAX_L`].
    #[cfg(feature = "mpfr")]
    fn closed_form_current(l: u64, rates: &OpenRates) -> Option<Rational> {
        // `current_exact` refuses only L = 0, L >= 2^31 or a zero rate, which the open
        // chain's checks exclude before this is asked.
        product_line_current(rates).or_else(|| {
            (l <= EXACT_MAX_L)
                .then(|| current_exact(l, rates).ok())
                .flatten()
        })
    }
    const CLOSED_FORM_MAX_L: u64 = EXACT_MAX_L;
    const ENCLOSURE_MAX_L: u64 = DECIMAL_MAX_L;
    /// DEHP's streamed enclosure up to [`DECIMAL_MAX_L`].
    #[cfg(feature = "mpfr")]
    fn current_enclosure(l: u64, rates: &OpenRates, bits: u32) -> Option<(Float, Float)> {
        (l <= DECIMAL_MAX_L).then(|| current_enclosure(l, rates, bits))
    }

    #[cfg(feature = "mpfr")]
    fn kernel(l: u32, config: u32, rates: &OpenRates) -> Vec<Transition> {
        elementary_kernel(config, l, rates).into_transitions()
    }
    fn kernel_per_step(l: u32) -> u32 {
        l + 1
    }
    fn step<R: Rng + ?Sized>(chain: &mut OpenChain, coins: &OpenCoins, rng: &mut R) -> u64 {
        let mut exits = 0;
        for _ in 0..=chain.len() {
            exits += chain.elementary_update(coins, rng);
        }
        exits
    }
    /// The largest `k` with `k (k + 1) / 2 <= L + 1`: particles keep their order, so the
    /// `j`-th to leave in a step (from 0) starts at site `L - j` or farther back and needs
    /// `j` hops before its exit, `k (k + 1) / 2` of the step's `L + 1` updates in all; a
    /// full block at the exit makes it (exit, one hop, exit, two hops, exit, ...).
    fn max_exits_per_step(l: u64) -> u64 {
        ((8 * (u128::from(l) + 1) + 1).isqrt() as u64 - 1) / 2
    }
    fn critical_rate<T: Real>(p: &T) -> Option<T> {
        Some(p.clone() / &p.int(2))
    }
    fn entry_limited<T: Real>(alpha: &T, p: &T) -> Option<bool> {
        Some((alpha.clone() * &alpha.int(2)).cmp_real(p)? == Ordering::Less)
    }
    fn low_density<T: Real>(alpha: &T, p: &T) -> Option<(T, Density<T>)> {
        let h = p.clone() - alpha;
        // alpha ((p - alpha) / p): the product alpha (p - alpha) underflows in f32 for
        // tiny rates (measured: 1.7e7 ulp, docs/accuracy-open.md); the ratio does not.
        let j = alpha.clone() * &(h.clone() / p);
        Some((
            j,
            Density {
                r: alpha.clone() / p,
                h: h / p,
            },
        ))
    }
    fn maximal_current<T: Real>(p: &T) -> Option<(T, Density<T>)> {
        let half = p.one_like() / &p.int(2);
        Some((
            p.clone() / &p.int(4),
            Density {
                r: half.clone(),
                h: half,
            },
        ))
    }
}

#[cfg(feature = "mpfr")]
pub use dehp::*;

#[cfg(feature = "mpfr")]
mod dehp {
    use crate::error::Error;
    use crate::lattice::open::OpenRates;
    use rug::float::Round;
    use rug::ops::{AddAssignRound, DivAssignRound, MulAssignRound};
    use rug::{Float, Integer, Rational};

    /// `J_L = alpha beta / p` on the product-measure line `alpha + beta = p`, for every
    /// `L`; `None` off the line.
    pub fn product_line_current(r: &OpenRates) -> Option<Rational> {
        (Rational::from(&r.alpha + &r.beta) == r.p)
            .then(|| Rational::from(&r.alpha * &r.beta) / &r.p)
    }

    /// `c_{L,1} = (2L-2)! / (L! (L-1)!)`, the Catalan number `C_{L-1}`.
    fn catalan(l: u64) -> Integer {
        Integer::from(Integer::binomial_u(2 * (l as u32) - 2, l as u32 - 1)) / l
    }

    /// The exact DEHP current `J_L = p Z_{L-1} / Z_L` for `L >= 1` (module docs).
    ///
    /// # Method
    /// With `x = X/D`, `y = Y/D` over one denominator, `H_k = D^k h_k` is an integer
    /// (`H_k = Y H_{k-1} + X^k`) and `S_L = D^L Z_L = sum_k c_{L,k} H_k D^{L-k}` is
    /// summed by Horner's rule in `D`, `S_L` and `S_{L-1}` in one pass over `k`; then
    /// `J = p D S_{L-1} / S_L`. The cost is `O(L^2)` word operations (the integers have
    /// `O(L)` digits): about 0.1 s at `L = 10^4` (`tests/open_exact.rs`).
    ///
    /// # Errors
    /// [`Error::BadRing`] for `L` outside `1..=2^31 - 1` (the Catalan numbers take
    /// `2L - 2` in a `u32`), or an entry or exit rate that is not positive.
    pub fn current_exact(l: u64, r: &OpenRates) -> Result<Rational, Error> {
        if !(1..=u32::MAX as u64 / 2).contains(&l) {
            return Err(Error::BadRing {
                reason: format!(
                    "DEHP's exact current takes 1 <= L <= {}; L = {l} was given",
                    u32::MAX / 2
                ),
            });
        }
        if r.alpha <= 0 || r.beta <= 0 {
            return Err(Error::BadRing {
                reason: "DEHP's exact current needs alpha > 0 and beta > 0".into(),
            });
        }
        let x = Rational::from(&r.p / &r.alpha);
        let y = Rational::from(&r.p / &r.beta);
        let d = Integer::from(x.denom() * y.denom());
        let big_x = Integer::from(x.numer() * y.denom());
        let big_y = Integer::from(y.numer() * x.denom());
        let mut h = Integer::from(1); // H_0
        let mut x_pow = Integer::from(1);
        let mut c_l = catalan(l); // c_{L,1}
        let mut c_m = if l >= 2 {
            catalan(l - 1)
        } else {
            Integer::new()
        }; // c_{L-1,1}
        let mut s_l = Integer::new();
        let mut s_m = Integer::new();
        for k in 1..=l {
            x_pow *= &big_x;
            h = Integer::from(&h * &big_y) + &x_pow;
            s_l = s_l * &d + Integer::from(&c_l * &h);
            if k < l {
                s_m = s_m * &d + Integer::from(&c_m * &h);
            }
            if k < l {
                c_l = ratio_step(c_l, l, k);
            }
            if k + 1 < l {
                c_m = ratio_step(c_m, l - 1, k);
            }
        }
        if l == 1 {
            s_m = Integer::from(1); // S_0 = Z_0 = 1
        }
        Ok(Rational::from((s_m * d, s_l)) * &r.p)
    }

    /// `c_{L,k+1} = c_{L,k} (k+1)(L-k) / (k (2L-1-k))`, an exact division.
    fn ratio_step(c: Integer, l: u64, k: u64) -> Integer {
        let num = Integer::from(k + 1) * (l - k);
        let den = Integer::from(k) * (2 * l - 1 - k);
        (c * num).div_exact(&den)
    }

    /// A proved enclosure `[lo, hi]` of `J_L` at `bits` bits, streamed over `k` (O(1)
    /// memory): every term is positive, so lower and upper sums are accumulated with
    /// downward and upward rounding.
    pub fn current_enclosure(l: u64, r: &OpenRates, bits: u32) -> (Float, Float) {
        let lo = one_side(l, r, bits, Round::Down, Round::Up);
        let hi = one_side(l, r, bits, Round::Up, Round::Down);
        (lo, hi)
    }

    /// `p Z_{L-1} / Z_L` with `Z_{L-1}` (and `p`) rounded `up`... as `dir`, `Z_L` the other way.
    fn one_side(l: u64, r: &OpenRates, bits: u32, dir: Round, other: Round) -> Float {
        let x = Float::with_val_round(bits, Rational::from(&r.p / &r.alpha), dir).0;
        let y = Float::with_val_round(bits, Rational::from(&r.p / &r.beta), dir).0;
        let xo = Float::with_val_round(bits, Rational::from(&r.p / &r.alpha), other).0;
        let yo = Float::with_val_round(bits, Rational::from(&r.p / &r.beta), other).0;
        // Z_{L-1} rounded `dir` (numerator), Z_L rounded `other` (denominator).
        let z_m = z_sum(l - 1, &x, &y, bits, dir);
        let z_l = z_sum(l, &xo, &yo, bits, other);
        let mut j = Float::with_val_round(bits, &r.p, dir).0;
        j.mul_assign_round(&z_m, dir);
        j.div_assign_round(&z_l, dir);
        j
    }

    /// `Z_n` rounded in direction `dir` (every operation on positive values).
    fn z_sum(n: u64, x: &Float, y: &Float, bits: u32, dir: Round) -> Float {
        let mut z = Float::with_val(bits, 0);
        if n == 0 {
            z += 1;
            return z;
        }
        let mut c = Float::with_val_round(bits, catalan(n), dir).0;
        let mut h = Float::with_val(bits, 1);
        let mut x_pow = Float::with_val(bits, 1);
        let mut t = Float::new(bits);
        for k in 1..=n {
            x_pow.mul_assign_round(x, dir);
            h.mul_assign_round(y, dir);
            h.add_assign_round(&x_pow, dir);
            t.assign_round_product(&c, &h, dir);
            z.add_assign_round(&t, dir);
            if k < n {
                c.mul_assign_round((k + 1) * (n - k), dir);
                c.div_assign_round(k * (2 * n - 1 - k), dir);
            }
        }
        z
    }

    trait AssignProduct {
        fn assign_round_product(&mut self, a: &Float, b: &Float, dir: Round);
    }
    impl AssignProduct for Float {
        fn assign_round_product(&mut self, a: &Float, b: &Float, dir: Round) {
            use rug::Assign;
            self.assign(a);
            self.mul_assign_round(b, dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::RandomSequential;
    use crate::models::open_law::OpenLaw;

    /// The most exits one step of `L + 1` elementary updates can make, by dynamic
    /// programming over every configuration (bit `i` is site `i + 1`): each update takes
    /// any bond `0 ..= L` with every move allowed by exclusion succeeding, or none.
    fn most_exits_by_search(l: u32) -> u64 {
        let mut best = vec![Some(0u64); 1 << l]; // every start configuration
        for _ in 0..=l {
            let mut next = best.clone(); // an update that moves nothing
            for (c, e) in best.iter().enumerate() {
                let Some(e) = *e else { continue };
                let mut reach = |to: usize, gain: u64| {
                    next[to] = next[to].max(Some(e + gain));
                };
                if c & 1 == 0 {
                    reach(c | 1, 0); // entry into site 1
                }
                if (c >> (l - 1)) & 1 == 1 {
                    reach(c & !(1 << (l - 1)), 1); // exit from site L
                }
                for i in 0..l as usize - 1 {
                    if (c >> i) & 3 == 1 {
                        reach(c ^ (3 << i), 0); // hop from site i + 1 to i + 2
                    }
                }
            }
            best = next;
        }
        best.into_iter().flatten().max().unwrap()
    }

    #[test]
    fn max_exits_per_step_is_the_most_one_step_can_make() {
        for l in 1..=12u32 {
            assert_eq!(
                RandomSequential::max_exits_per_step(u64::from(l)),
                most_exits_by_search(l),
                "L = {l}"
            );
        }
        // k (k + 1) / 2 <= L + 1 by hand: L = 2 allows 2 (3 updates), L = 5 allows 3 (6),
        // L = 9 allows 4 (10), L = 12 still 4 (15 > 13).
        let by_hand = [
            (1, 1),
            (2, 2),
            (4, 2),
            (5, 3),
            (9, 4),
            (12, 4),
            (13, 4),
            (14, 5),
        ];
        for (l, k) in by_hand {
            assert_eq!(RandomSequential::max_exits_per_step(l), k, "L = {l}");
        }
        // At L = 2^32 - 1, without overflow: k about sqrt(2 L).
        let big = RandomSequential::max_exits_per_step(u64::from(u32::MAX));
        assert!(big * (big + 1) / 2 <= u64::from(u32::MAX) + 1);
        assert!((big + 1) * (big + 2) / 2 > u64::from(u32::MAX) + 1);
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn the_dehp_current_refuses_what_it_cannot_take_naming_it() {
        use super::current_exact;
        use crate::lattice::open::OpenRates;
        let half = "1/2";
        let r = OpenRates::new(half, half, half).unwrap();
        // One site: J_1 = p / (x + y) = alpha beta / (alpha + beta) = 1/4 (module docs).
        assert_eq!(current_exact(1, &r).unwrap(), rug::Rational::from((1, 4)));
        // The streamed enclosure brackets the exact value, from L = 1 (Z_0 = 1) on.
        for l in 1..=4 {
            let exact = current_exact(l, &r).unwrap();
            let (lo, hi) = super::current_enclosure(l, &r, 64);
            assert!(
                lo <= exact && exact <= hi && lo > 0,
                "L = {l}: [{lo}, {hi}]"
            );
            // Width: a 64-bit enclosure of J < 1 from O(L) roundings of 2^-64 relative
            // each is of order 1e-18 wide or less; 1e-15 leaves a factor 1000 for the direction
            // changes and still fails for a missing or doubled term (of order J itself).
            assert!(hi - lo < rug::Float::with_val(64, 1e-15), "L = {l}");
        }
        // The Catalan numbers take 2L - 2 in a u32: L <= 2^31 - 1.
        for l in [0, u64::from(u32::MAX / 2) + 1] {
            let e = current_exact(l, &r).unwrap_err().to_string();
            assert!(e.contains(&format!("L = {l} was given")), "L = {l}: {e}");
        }
        // OpenRates::new takes any exact value; a zero entry or exit rate alone is refused.
        for (a, b) in [("0", half), (half, "0")] {
            let r = OpenRates::new(a, b, half).unwrap();
            let e = current_exact(3, &r).unwrap_err().to_string();
            assert!(e.contains("needs alpha > 0 and beta > 0"), "{a}, {b}: {e}");
        }
    }
}
