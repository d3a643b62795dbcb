//! Backward-ordered update on an open chain: in one step the exit first, then the bonds
//! `L-1, ..., 1`, then the entry, each on the current configuration (so a particle moves
//! at most once, and a particle that enters does not hop in the same step). The literal
//! backward site sweep from site `L` down to site 1 is the same rule (`backward-sweep` is
//! accepted as an alias).
//!
//! # Limit law
//! With `s = sqrt(1 - p)` and `alpha_c = beta_c = 1 - s = p / (1 + s)`:
//! - LD (`alpha < beta`, `alpha < alpha_c`): `J = alpha (p - alpha) / (p (1 - alpha))`,
//!   bulk density `alpha / p`;
//! - HD (`beta < alpha`, `beta < beta_c`): `J = beta (p - beta) / (p (1 - beta))`, bulk
//!   density `(p - beta) / (p (1 - beta))` (hole density `beta (1 - p) / (p (1 - beta))`);
//! - MC: `J = p / (1 + s)^2 = (1 - s) / (1 + s)`, the ring maximum
//!   ([`crate::models::backward_ordered`]), bulk density `1 / (1 + s)`, the ring's
//!   maximising density.
//!
//! # Source and check
//! The phase structure (`alpha_c = 1 - sqrt(1 - p)`, the MC current the maximum of the
//! ring law) is the one Rajewsky, Santen, Schadschneider, Schreckenberg, J. Stat. Phys.
//! 92 (1998) 151 report for the ordered-sequential update, whose matrix algebra
//! Rajewsky, Schadschneider, Schreckenberg (J. Phys. A 29 (1996) L305) map onto DEHP's.
//! Their equations were not available here, so the LD and HD values above are stated as
//! derived here, by matching each boundary to the ring's product measure: the entry acts last in the step, after bond 1, exactly like a hop from a
//! virtual site 0 of density `rho` (probability `p rho`), so `alpha = p rho`; the exit
//! acts first, like a hop into a virtual site `L + 1` that is empty after its own update
//! with probability `(1 - rho) / (1 - p rho)` (the ring's `J / (p rho)`), so
//! `beta = p (1 - rho) / (1 - p rho)`. Each current is the ring law
//! `p rho (1 - rho) / (1 - p rho)` at that bulk density. All of it is checked against the
//! exact open chain (`tests/open_limits.rs`: LD/HD to 10 digits at `L = 10`, exponential
//! convergence; MC like `1/L`), and the densities against the chain's profile.
//!
//! The conditions are polynomial: `alpha < alpha_c` iff `(1 - alpha)^2 > 1 - p`, as for
//! the parallel rule. The LD denominator `1 - alpha` stays above `s >= 0` in LD, so it
//! never vanishes (at `p = 1`, `J_LD = alpha`).

use super::BackwardOrdered;
use crate::calibration::Density;
#[cfg(feature = "mpfr")]
use crate::kernel::Transition;
#[cfg(feature = "mpfr")]
use crate::lattice::open::{sequential_kernel, OpenRates};
use crate::lattice::open::{OpenChain, OpenCoins};
use crate::models::open_law::OpenLaw;
use crate::models::parallel::Parallel;
use crate::scalar::Real;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

/// The ordered-update current at an entry (or exit) rate `x < 1 - sqrt(1 - p)`:
/// `x (p - x) / (p (1 - x))` (module docs). Shared by the forward-ordered and
/// sublattice-parallel rooms, whose LD/HD currents are the same function.
pub(crate) fn ordered_boundary_current<T: Real>(x: &T, p: &T) -> T {
    // x (((p - x) / p) / (1 - x)): the product x (p - x) underflows in f32 for tiny
    // rates (measured: 1.7e7 ulp, docs/accuracy-open.md); the ratios do not.
    x.clone() * &((p.clone() - x) / p / &(x.one_like() - x))
}

/// `(rho, 1 - rho)` of the backward-ordered LD bulk at entry rate `alpha`:
/// `(alpha / p, (p - alpha) / p)`.
pub(crate) fn backward_ld_density<T: Real>(alpha: &T, p: &T) -> Density<T> {
    Density {
        r: alpha.clone() / p,
        h: (p.clone() - alpha) / p,
    }
}

/// `(rho, 1 - rho)` of the backward-ordered HD bulk at exit rate `beta`:
/// `((p - beta) / (p (1 - beta)), beta (1 - p) / (p (1 - beta)))`.
pub(crate) fn backward_hd_density<T: Real>(beta: &T, p: &T) -> Density<T> {
    let one = p.one_like();
    let den = p.clone() * &(one.clone() - beta);
    Density {
        r: (p.clone() - beta) / &den,
        h: beta.clone() * &(one - p) / &den,
    }
}

/// The MC current `p / (1 + s)^2` and the backward-ordered MC bulk
/// `(1 / (1 + s), s / (1 + s))`, `s = sqrt(1 - p)`.
pub(crate) fn backward_mc<T: Real>(p: &T) -> (T, Density<T>) {
    let s = (p.one_like() - p).sqrt();
    let one_plus_s = s.clone() + &p.one_like();
    (
        p.clone() / &one_plus_s.clone().square(),
        Density {
            r: p.one_like() / &one_plus_s,
            h: s / &one_plus_s,
        },
    )
}

impl OpenLaw for BackwardOrdered {
    const HAS_LIMIT: bool = true;

    /// The matrix-product recursion [`ordered_current_exact`] (derived here, checked
    /// against the exact chain).
    #[cfg(feature = "mpfr")]
    fn closed_form_current(l: u64, rates: &OpenRates) -> Option<Rational> {
        ordered_current_exact(l, rates).ok()
    }
    const CLOSED_FORM_MAX_L: u64 = ORDERED_EXACT_MAX_L;
    const PROFILE_MAX_L: u64 = ORDERED_PROFILE_MAX_L;
    /// [`ordered_profile_exact`] (derived here, checked against the exact chain).
    #[cfg(feature = "mpfr")]
    fn closed_form_profile(l: u64, rates: &OpenRates) -> Option<Vec<Rational>> {
        ordered_profile_exact(l, rates).ok()
    }

    #[cfg(feature = "mpfr")]
    fn kernel(l: u32, config: u32, rates: &OpenRates) -> Vec<Transition> {
        sequential_kernel(config, l, (0..=l).rev(), rates).into_transitions()
    }
    fn step<R: Rng + ?Sized>(chain: &mut OpenChain, coins: &OpenCoins, rng: &mut R) -> u64 {
        let mut exits = 0;
        for b in (0..=chain.len()).rev() {
            exits += chain.bond(b, coins, rng);
        }
        exits
    }
    /// `alpha_c = 1 - sqrt(1 - p) = p / (1 + sqrt(1 - p))`, as for the parallel rule.
    fn critical_rate<T: Real>(p: &T) -> Option<T> {
        Parallel::critical_rate(p)
    }
    /// `(1 - alpha)^2 > 1 - p`, as for the parallel rule.
    fn entry_limited<T: Real>(alpha: &T, p: &T) -> Option<bool> {
        Parallel::entry_limited(alpha, p)
    }
    fn low_density<T: Real>(alpha: &T, p: &T) -> Option<(T, Density<T>)> {
        Some((
            ordered_boundary_current(alpha, p),
            backward_ld_density(alpha, p),
        ))
    }
    /// Not the particle-hole mirror of LD (the mirror of backward-ordered is
    /// forward-ordered): see the module docs.
    fn high_density<T: Real>(beta: &T, p: &T) -> Option<(T, Density<T>)> {
        Some((
            ordered_boundary_current(beta, p),
            backward_hd_density(beta, p),
        ))
    }
    fn maximal_current<T: Real>(p: &T) -> Option<(T, Density<T>)> {
        Some(backward_mc(p))
    }
}

/// The largest `L` of the exact ordered-chain fraction (`ordered_current_exact`, feature
/// `mpfr`): the recursion costs `O(L^2)` multiplications of integers of `O(L)` digits
/// (`L = 2000`: about 2 s, docs/physics.md).
pub const ORDERED_EXACT_MAX_L: u64 = 2_000;

/// The largest `L` of the exact ordered-chain profile (`ordered_profile_exact`, feature
/// `mpfr`): `O(L^3)` big-integer steps (one recursion per site).
pub const ORDERED_PROFILE_MAX_L: u64 = 200;

#[cfg(feature = "mpfr")]
pub use mpa::*;

/// The finite-`L` current of the ordered open chains from a matrix product (derived
/// here; see [`ordered_current_exact`]).
#[cfg(feature = "mpfr")]
mod mpa {
    use super::ORDERED_EXACT_MAX_L;
    use crate::error::Error;
    use crate::lattice::open::OpenRates;
    use rug::{Integer, Rational};

    /// The three rates over one positive denominator: `(a, b, P, D)` with
    /// `alpha = a / D`, `beta = b / D`, `p = P / D`.
    fn common(r: &OpenRates) -> (Integer, Integer, Integer, Integer) {
        let d = Integer::from(r.alpha.denom().lcm_ref(r.beta.denom()));
        let d = d.lcm(r.p.denom());
        let over = |x: &Rational| x.numer() * Integer::from(&d / x.denom());
        (over(&r.alpha), over(&r.beta), over(&r.p), d)
    }

    /// The transfer recursion of [`ordered_current_exact`]'s method over one common
    /// denominator: its coefficients times `D a` (`(2D - P) a`, `D a`, `(D - P) a`,
    /// `(P - a) D`) and the weights `u = P - b`, `b` of `S_k = sum_n g_k(n) u^n b^(k-n)`.
    struct Transfer {
        stay: Integer,
        up: Integer,
        down: Integer,
        wall: Integer,
        u: Integer,
        b: Integer,
    }

    impl Transfer {
        fn new(a: &Integer, b: &Integer, big_p: &Integer, d: &Integer) -> Transfer {
            Transfer {
                stay: (Integer::from(d * 2u32) - big_p) * a,
                up: Integer::from(d * a),
                down: Integer::from(d - big_p) * a,
                wall: Integer::from(big_p - a) * d,
                u: Integer::from(big_p - b),
                b: b.clone(),
            }
        }

        /// One `C` step: `g_{k+1}(n) = stay g_k(n) + up g_k(n-1) + down g_k(n+1)`, plus
        /// `wall g_k(0)` at `n = 0`.
        fn step(&self, g: &[Integer]) -> Vec<Integer> {
            let mut next = vec![Integer::new(); g.len() + 1];
            for (n, x) in g.iter().enumerate() {
                next[n] += Integer::from(x * &self.stay);
                next[n + 1] += Integer::from(x * &self.up);
                if n > 0 {
                    next[n - 1] += Integer::from(x * &self.down);
                } else {
                    next[0] += Integer::from(x * &self.wall);
                }
            }
            next
        }

        /// `sum_n g(n) u^n b^(k - n)` for words of `k` letters (`g` has `k + 1` entries),
        /// by Horner's rule from `n = k` down.
        fn weigh(&self, g: &[Integer]) -> Integer {
            let mut acc = Integer::new();
            let mut w = Integer::from(1);
            for x in g.iter().rev() {
                acc *= &self.u;
                acc += Integer::from(x * &w);
                w *= &self.b;
            }
            acc
        }
    }

    /// `(S_{L-1}, S_L, P a b)` with `J_L = P a b S_{L-1} / S_L` for the backward-ordered
    /// chain ([`ordered_current_exact`]'s method), for `L >= 1`.
    pub(crate) fn ordered_sums(l: u64, r: &OpenRates) -> (Integer, Integer, Integer) {
        let (a, b, big_p, d) = common(r);
        let t = Transfer::new(&a, &b, &big_p, &d);
        let mut g = vec![Integer::from(1)]; // g_0: S_0 = 1
        for _ in 1..l {
            g = t.step(&g);
        }
        let previous = t.weigh(&g); // S_{L-1}
        let last = t.weigh(&t.step(&g)); // S_L
        (previous, last, big_p * a * b)
    }

    /// The exact current of the backward-ordered open chain, `J_L = Z_{L-1} / Z_L`
    /// (exits per step), for `1 <= L <= ORDERED_EXACT_MAX_L`.
    ///
    /// # Derivation (here, not quoted)
    /// The stationary law, taken at the start of a step (before the exit), is the matrix
    /// product `P(tau) ∝ <W| prod_i (tau_i D + (1 - tau_i) E) |V>` with
    /// `p D E = (1 - p) D + E`, `D|V> = |V> / beta`, `<W|E = ((1 - alpha) / alpha) <W|`:
    /// with the hatted matrices `Ê = E + 1`, `D̂ = D - 1`, the exit turns the last `X` into
    /// `X̂` (`T_exit X|V> = X̂|V>`), each bond moves the hat one site left
    /// (`T_{i,i+1} (X ⊗ X̂) = X̂ ⊗ X`, which is the algebra), and the entry absorbs it
    /// (`<W| T_entry X̂ = <W| X`), so the step maps the product onto itself. This is the
    /// cancellation mechanism of Rajewsky, Schadschneider, Schreckenberg (J. Phys. A 29
    /// (1996) L305) and Hinrichsen (J. Phys. A 29 (1996) 3659), whose own equations were not
    /// available here; the algebra above was derived here. The exit acts first on an
    /// occupied site `L`, so `J_L = beta <W| C^{L-1} D |V> / Z_L = Z_{L-1} / Z_L` with
    /// `C = D + E`, `Z_L = <W| C^L |V>`, `<W|V> = 1`.
    ///
    /// In the representation `D = (1 + d) / p`, `E = (1 - p)(1 + e) / p` with `d e = 1`
    /// (DEHP's shift operators, J. Phys. A 26 (1993) 1493), `p C = (2 - p) + d' + e'` with
    /// `d' = d`, `e' = (1 - p) e`, `d' e' = 1 - p`, `<W| e' = A <W|`, `d' |V> = B |V>`,
    /// `A = (p - alpha) / alpha`, `B = (p - beta) / beta`. Counting the words in `d'`, `e'`
    /// (a matched pair `d' ... e'` gives `1 - p`, an unmatched `e'` gives `A`, an
    /// unmatched `d'` gives `B`; there are `binom(k, r) - binom(k, r - 1)` words of
    /// length `k` with `r` matched pairs for each split of the rest) gives the closed form
    /// `p^L Z_L = sum_k binom(L, k) (2 - p)^(L-k) sum_r (binom(k, r) - binom(k, r-1))
    /// (1 - p)^r h_{k-2r}(A, B)`, `h_j(A, B) = sum_{m+n=j} A^m B^n`,
    /// symmetric in `alpha <-> beta`; at `L = 1`, `1 / J_1 = 1/alpha + 1/beta - 1`
    /// (checked by hand).
    ///
    /// # Method
    /// The same sum as a transfer matrix over the number `n` of unmatched `d'`:
    /// `<W| (pC)^k = sum_n f_k(n) <W| d'^n` with `f_{k+1}(n) = (2 - p) f_k(n) + f_k(n-1) +
    /// (1 - p) f_k(n+1)`, plus `A f_k(0)` at `n = 0`, and `p^k Z_k = sum_n f_k(n) B^n`. With
    /// `alpha = a/D`, `beta = b/D`, `p = P/D`, the integers `g_k(n) = (D a)^k f_k(n)` obey
    /// the same recursion with the coefficients `(2D - P) a`, `D a`, `(D - P) a`,
    /// `(P - a) D`, and `S_k = sum_n g_k(n) (P - b)^n b^(k-n) = (D a b)^k p^k Z_k`, so
    /// `J_L = P a b S_{L-1} / S_L`. Nothing is divided before the last step, and `p = 1`
    /// (the matrices above degenerate) is the polynomial's value there, checked like
    /// every other point.
    ///
    /// # Checked
    /// Against the exact open chain, exact equality of rationals, for every `L <= 10` on a
    /// rational grid with `alpha = beta` and `p = 1` (`tests/open_exact.rs`,
    /// `ordered_closed_forms_equal_the_exact_chain`), for backward-ordered, forward-ordered
    /// (its particle-hole mirror: `J_F(alpha, beta) = J_B(beta, alpha)`, and `J_B` is
    /// symmetric) and sublattice-parallel (every even `L`).
    ///
    /// # Errors
    /// [`Error::BadRing`] for `L` outside `1..=ORDERED_EXACT_MAX_L` or a rate that is not
    /// positive.
    pub fn ordered_current_exact(l: u64, r: &OpenRates) -> Result<Rational, Error> {
        check(l, r)?;
        let (s_m, s_l, scale) = ordered_sums(l, r);
        Ok(Rational::from((s_m * scale, s_l)))
    }

    /// The exact density profile `<tau_i>`, `i = 1..=L`, of the backward-ordered chain at
    /// integer times (the start of a step), for `1 <= L <= ORDERED_PROFILE_MAX_L`, from the
    /// same matrix product ([`ordered_current_exact`], derived here):
    /// `<tau_i> = <W| C^{i-1} D C^{L-i} |V> / Z_L`, with `p D = 1 + d'` in the
    /// representation there, so the site's numerator is the transfer recursion with one
    /// step `f(n) + f(n-1)` (an unscaled `D`) in place of a `C` step:
    /// `<tau_i> = D a N_i / S_L` with `N_i` that integer sum. Checked against the exact
    /// chain's profile exactly for every `L <= 10` on the grid of
    /// `tests/open_exact.rs` (forward-ordered through its mirror
    /// `rho_F,i(alpha, beta) = 1 - rho_B,L+1-i(beta, alpha)`).
    ///
    /// # Errors
    /// [`Error::BadRing`] for `L` outside `1..=ORDERED_PROFILE_MAX_L` or a rate that is not
    /// positive.
    pub fn ordered_profile_exact(l: u64, r: &OpenRates) -> Result<Vec<Rational>, Error> {
        check(l, r)?;
        if l > super::ORDERED_PROFILE_MAX_L {
            return Err(Error::BadRing {
                reason: format!(
                    "the ordered chains' exact profile takes L <= {}; L = {l} was given",
                    super::ORDERED_PROFILE_MAX_L
                ),
            });
        }
        let (a, b, big_p, d) = common(r);
        let t = Transfer::new(&a, &b, &big_p, &d);
        // Every numerator is a word of L letters: L + 1 entries, as S_L's.
        let mut prefix = vec![vec![Integer::from(1)]];
        for k in 0..l as usize {
            let next = t.step(&prefix[k]);
            prefix.push(next);
        }
        let s_l = t.weigh(&prefix[l as usize]);
        let da = Integer::from(&d * &a);
        (1..=l as usize)
            .map(|i| {
                let f = &prefix[i - 1];
                let mut g = vec![Integer::new(); f.len() + 1];
                for (n, x) in f.iter().enumerate() {
                    g[n] += x;
                    g[n + 1] += x;
                }
                for _ in i..l as usize {
                    g = t.step(&g);
                }
                Ok(Rational::from((
                    Integer::from(&da * &t.weigh(&g)),
                    s_l.clone(),
                )))
            })
            .collect()
    }

    /// `(S_{L-1}, S_L, P a b)` of [`ordered_current_exact`]'s method after its checks
    /// (for the parallel room's map).
    pub(crate) fn mpa_sums(l: u64, r: &OpenRates) -> Result<(Integer, Integer, Integer), Error> {
        check(l, r)?;
        Ok(ordered_sums(l, r))
    }

    /// The range and rates [`ordered_current_exact`] takes.
    pub(crate) fn check(l: u64, r: &OpenRates) -> Result<(), Error> {
        if !(1..=ORDERED_EXACT_MAX_L).contains(&l) {
            return Err(Error::BadRing {
                reason: format!(
                    "the ordered chains' exact current takes 1 <= L <= {ORDERED_EXACT_MAX_L}; L = {l} was given"
                ),
            });
        }
        if r.alpha <= 0 || r.beta <= 0 || r.p <= 0 {
            return Err(Error::BadRing {
                reason: "the ordered chains' exact current needs alpha, beta, p > 0".into(),
            });
        }
        Ok(())
    }
}

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::{ordered_current_exact, ordered_profile_exact};
    use crate::lattice::open::OpenRates;
    use crate::models::parallel::open::parallel_current_exact;

    #[test]
    fn a_zero_rate_is_refused_by_the_exact_current_and_profile() {
        // OpenRates::new takes any exact value (the ranges are the chain's check), so the
        // closed forms check their own rates: each rate zero alone, the others 1/2.
        let half = "1/2";
        for (which, rates) in [
            ("alpha", OpenRates::new(0, half, half)),
            ("beta", OpenRates::new(half, 0, half)),
            ("p", OpenRates::new(half, half, 0)),
        ] {
            let r = rates.unwrap();
            for (what, err) in [
                ("current", ordered_current_exact(3, &r).err()),
                ("profile", ordered_profile_exact(3, &r).err()),
                ("parallel current", parallel_current_exact(3, &r).err()),
            ] {
                let err = err.unwrap_or_else(|| panic!("{what} at {which} = 0 was not refused"));
                assert!(
                    err.to_string().contains("needs alpha, beta, p > 0"),
                    "{what} at {which} = 0: {err}"
                );
            }
        }
        // The same call at positive rates is served: 1 / J_1 = 1/alpha + 1/beta - 1 (the
        // module docs), J_1 = 1/3 at alpha = beta = 1/2.
        let r = OpenRates::new(half, half, half).unwrap();
        assert_eq!(
            ordered_current_exact(1, &r).unwrap(),
            rug::Rational::from((1, 3))
        );
    }
}
