//! `Real` for `f32` and `f64`, on top of `num_traits::Float`, and the [`Ieee`] trait
//! that ties each IEEE type to its wider working type.

use super::{Real, Wide};
use core::cmp::Ordering;
use num_traits::Float;

macro_rules! real_for_float {
    ($t:ty) => {
        impl Real for $t {
            fn int(&self, n: i32) -> Self {
                n as $t
            }
            fn f64_like(&self, x: f64) -> Self {
                x as $t
            }
            fn sqrt(self) -> Self {
                Float::sqrt(self)
            }
            fn min(self, other: Self) -> Self {
                // NaN-propagating, unlike Float::min.
                if self.is_nan() || other.is_nan() {
                    <$t>::NAN
                } else if self <= other {
                    self
                } else {
                    other
                }
            }
            fn max(self, other: Self) -> Self {
                if self.is_nan() || other.is_nan() {
                    <$t>::NAN
                } else if self >= other {
                    self
                } else {
                    other
                }
            }
            fn sign(&self) -> Option<Ordering> {
                self.partial_cmp(&0.0)
            }
            fn to_f64_approx(&self) -> f64 {
                *self as f64
            }
        }
    };
}
real_for_float!(f32);
real_for_float!(f64);

/// An IEEE binary type whose shipped formulas are evaluated in a wider working type
/// and rounded once (DESIGN.md section 3, "Working precision").
pub trait Ieee:
    Real + Float + core::fmt::Display + core::fmt::LowerExp + Send + Sync + 'static
{
    /// Name of the type (`"f32"`, `"f64"`).
    const NAME: &'static str;
    /// Significand bits including the implicit bit (24, 53).
    const MANTISSA_BITS: u32;
    /// The value, exactly, in the working type.
    fn to_wide(self) -> Wide;
    /// The working-type value rounded to this type (faithfully: within 1 ulp).
    fn from_wide(w: &Wide) -> Self;
    /// The value as an `f64`, exactly.
    fn to_f64_exact(self) -> f64;
}

impl Ieee for f64 {
    const NAME: &'static str = "f64";
    const MANTISSA_BITS: u32 = 53;
    fn to_wide(self) -> Wide {
        Wide::from_f64(self)
    }
    fn from_wide(w: &Wide) -> Self {
        w.to_f64()
    }
    fn to_f64_exact(self) -> f64 {
        self
    }
}

impl Ieee for f32 {
    const NAME: &'static str = "f32";
    const MANTISSA_BITS: u32 = 24;
    fn to_wide(self) -> Wide {
        Wide::from_f64(self as f64)
    }
    fn from_wide(w: &Wide) -> Self {
        // Round to f64 (error at most half an f64 ulp, or the f64 subnormal spacing,
        // which is far below f32's), then once to f32: faithful.
        w.to_f64() as f32
    }
    fn to_f64_exact(self) -> f64 {
        self as f64
    }
}
