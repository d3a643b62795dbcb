//! Sublattice-parallel update (L even): all bonds `(2j, 2j+1)` in parallel, then all
//! bonds `(2j+1, 2j+2)`; the flow counts the hops of the full step.
//!
//! # Formula
//! `J(r) = (2 - p - sqrt((2-p)^2 - 4 p^2 r (1-r))) / p`, computed as
//! `J = 4 p r h / (2 - p + sqrt(4 (1-p) + p^2 (1-2r)^2))`; `v = 4 p h / (...)`.
//! Maximum `(1-s)^2 / p = p / (1+s)^2` at `r = 1/2`, `s = sqrt(1-p)`; at `p = 1`,
//! `J = 2 min(r, 1-r)` (Rajewsky et al., J. Stat. Phys. 92 (1998) 151).

use super::{s_of, LimitLaw, Maximum};
use crate::calibration::Density;
use crate::scalar::Real;

/// The sublattice-parallel rule.
pub struct SublatticeParallel;

/// `2 - p + sqrt(4 (1-p) + p^2 (h - r)^2)`.
fn denominator<T: Real>(d: &Density<T>, p: &T) -> T {
    let q = p.one_like() - p;
    let diff = d.h.clone() - &d.r;
    let disc = q * &p.int(4) + &(p.clone().square() * &diff.square());
    (p.int(2) - p) + &disc.sqrt()
}

impl LimitLaw for SublatticeParallel {
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.r * &d.h * &p.int(4) / &denominator(d, p)
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.h * &p.int(4) / &denominator(d, p)
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        let two_minus_p = r.int(2) - p;
        let disc = two_minus_p.clone().square()
            - &(p.clone().square() * r * &(r.one_like() - r) * &r.int(4));
        (two_minus_p - &disc.sqrt()) / p
    }
    fn maximum<T: Real>(p: &T) -> Maximum<T> {
        let half = p.one_like() / &p.int(2);
        let s = s_of(p);
        Maximum {
            at: Density {
                r: half.clone(),
                h: half,
            },
            flow: p.clone() / &(p.one_like() + &s).square(),
            attained: true,
        }
    }
}
