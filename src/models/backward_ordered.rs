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
use crate::calibration::Density;
use crate::scalar::Real;

/// The backward-ordered rule.
pub struct BackwardOrdered;

/// `1 - p r`, as `(1-p) + p h`.
fn denominator<T: Real>(d: &Density<T>, p: &T) -> T {
    (p.one_like() - p) + &(p.clone() * &d.h)
}

impl LimitLaw for BackwardOrdered {
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.r * &d.h / &denominator(d, p)
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.h / &denominator(d, p)
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        let one = r.one_like();
        p.clone() * r * &(one.clone() - r) / &(one - &(p.clone() * r))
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
