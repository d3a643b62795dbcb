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
use crate::calibration::Density;
use crate::scalar::Real;

/// The forward-ordered rule.
pub struct ForwardOrdered;

/// `1 - p (1-r)`, as `(1-p) + p r`.
fn denominator<T: Real>(d: &Density<T>, p: &T) -> T {
    (p.one_like() - p) + &(p.clone() * &d.r)
}

impl LimitLaw for ForwardOrdered {
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.r * &d.h / &denominator(d, p)
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.h / &denominator(d, p)
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        let one = r.one_like();
        let h = one.clone() - r;
        p.clone() * r * &h / &(one - &(p.clone() * &h))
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
