//! Rule 184: the parallel rule at `p = 1`, deterministic.
//!
//! # Formula
//! `J(r) = min(r, 1 - r)`, `v = min(1, (1 - r)/r)`; maximum `1/2` at `r = 1/2`, a kink
//! (first-order transition). The calibrated velocity is `min(2 - rho, (1-rho)^2/rho)`.

use super::{LimitLaw, Maximum};
use crate::calibration::Density;
use crate::scalar::Real;

/// Rule 184.
pub struct Rule184;

impl LimitLaw for Rule184 {
    fn flow<T: Real>(d: &Density<T>, _p: &T) -> T {
        d.r.clone().min(d.h.clone())
    }
    fn velocity<T: Real>(d: &Density<T>, _p: &T) -> T {
        // h / r is +inf at r = 0, so the minimum is the free-flow speed 1 there.
        d.r.one_like().min(d.h.clone() / &d.r)
    }
    fn flow_naive<T: Real>(r: &T, _p: &T) -> T {
        r.clone().min(r.one_like() - r)
    }
    fn maximum<T: Real>(p: &T) -> Maximum<T> {
        let half = p.one_like() / &p.int(2);
        Maximum {
            at: Density {
                r: half.clone(),
                h: half.clone(),
            },
            flow: half,
            attained: true,
        }
    }
}
