//! Parallel update (Nagel-Schreckenberg with vmax = 1): every particle whose cell ahead
//! is empty at the start of the step hops, independently, with probability `p`.
//!
//! # Formula
//! `J(r) = (1 - sqrt(1 - 4 p r (1-r))) / 2`, computed as
//! `J = 2 p r h / (1 + sqrt(D))`, `D = (1 - 2r)^2 + 4 (1-p) r h`, `h = 1 - r`;
//! `v = 2 p h / (1 + sqrt(D))`. Maximum `(1 - s)/2 = p / (2 (1 + s))` at `r = 1/2`,
//! `s = sqrt(1 - p)` (Schadschneider and Schreckenberg, J. Phys. A 26 (1993) L679).

use super::{s_of, LimitLaw, Maximum};
use crate::calibration::Density;
use crate::scalar::Real;

/// The parallel rule.
pub struct Parallel;

/// `1 + sqrt(D)`, `D = (h - r)^2 + 4 (1-p) r h`: a sum of non-negative terms.
fn one_plus_sqrt_discriminant<T: Real>(d: &Density<T>, p: &T) -> T {
    let q = p.one_like() - p;
    let diff = d.h.clone() - &d.r;
    let disc = diff.square() + &(q * &d.r * &d.h * &p.int(4));
    p.one_like() + &disc.sqrt()
}

impl LimitLaw for Parallel {
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.r * &d.h * &p.int(2) / &one_plus_sqrt_discriminant(d, p)
    }
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T {
        p.clone() * &d.h * &p.int(2) / &one_plus_sqrt_discriminant(d, p)
    }
    fn flow_naive<T: Real>(r: &T, p: &T) -> T {
        let one = r.one_like();
        let x = p.clone() * r * &(one.clone() - r) * &r.int(4);
        (one.clone() - &(one - &x).sqrt()) / &r.int(2)
    }
    fn maximum<T: Real>(p: &T) -> Maximum<T> {
        let half = p.one_like() / &p.int(2);
        let s = s_of(p);
        Maximum {
            at: Density {
                r: half.clone(),
                h: half,
            },
            flow: p.clone() / &((p.one_like() + &s) * &p.int(2)),
            attained: true,
        }
    }
}
