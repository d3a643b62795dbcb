//! Random-sequential update: one time step is `L` elementary updates, each picking a
//! cell uniformly (with replacement); a particle there with an empty cell ahead hops
//! with probability `p`. Stationary measure: uniform.
//!
//! # Formula
//! `J(r) = p r (1 - r)`, `v = p (1 - r)`; maximum `p/4` at `r = 1/2`
//! (Rajewsky, Santen, Schadschneider, Schreckenberg, J. Stat. Phys. 92 (1998) 151).

use super::{LimitLaw, Maximum};
use crate::calibration::Density;
use crate::scalar::Real;

/// The random-sequential rule.
pub struct RandomSequential;

impl LimitLaw for RandomSequential {
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.r * &d.h
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.h
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        p.clone() * r * &(r.one_like() - r)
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
