//! The crate's own scalar trait, [`Real`], and its implementations.
//!
//! Every formula of the crate is written once, generic over [`Real`]. The trait asks
//! for by-value-left, by-reference-right operators (in the manner of
//! `num_traits::NumRef`), so that it can be implemented by types that are not `Copy`
//! (MPFR floats carry their precision in the value).
//!
//! | type | what it is | precision |
//! |---|---|---|
//! | `f32`, `f64` | IEEE binary32/binary64, plain | the type's |
//! | [`Wide`] | scaled double-double (`(hi + lo) 2^e`, about 106 bits, unbounded exponent) | the last, faithful level of the shipped f32/f64 formulas ([`rounding`]) |
//! | [`Ball`] | an `f64` or double-double midpoint with a proved radius | the fast paths of the correctly rounded formulas ([`rounding`]) |
//! | [`Dual`] | forward-mode derivative over any `Real` | that of its parts |
//! | `Mpfr` (feature `mpfr`) | MPFR float, rounded to nearest | chosen at run time |
//! | `Interval` (feature `mpfr`) | MPFR enclosure with outward (directed) rounding | chosen at run time |
//! | `Exact` (feature `mpfr`) | exact rationals; a square root only of a perfect square | exact |
//! | [`FixedInterval`] | pure-Rust enclosure with `64 N`-bit ends, outward rounding, no allocation; *undecided* where it cannot enclose (the fast path of proved tables, falling back to `Interval`) | `64 N` bits, within 1 ulp per operation, proved |
//! | [`SmallExact`] | exact rationals in 128-bit integers, no allocation; *undecided* on overflow or an irrational root (the exact cells of proved tables, falling back to `Exact`) | exact |
//! | [`Enclosure`] | pure-Rust proved `f64` enclosure of a non-negative real (outward rounding; not a [`Real`]: the [`Weight`] arithmetic of kernels and finite-ring flows) | about 1 ulp per operation, proved |

use core::cmp::Ordering;
use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

pub mod ball;
mod dual;
mod enclosure;
mod fixed;
mod ieee;
pub mod rounding;
mod small_exact;
mod wide;

#[cfg(feature = "mpfr")]
mod exact;
#[cfg(feature = "mpfr")]
mod interval;
#[cfg(feature = "mpfr")]
mod mpfr;

pub use ball::{Ball, Dd};
pub use dual::Dual;
pub use enclosure::{Coins, Enclosure, ExactProb, SmallRational, Weight};
pub use fixed::{DecimalDigits, FixedBall, FixedInterval, FixedMid};
pub use ieee::Ieee;
pub use rounding::{round_correctly, Level, RealFn};
pub use small_exact::SmallExact;
pub use wide::Wide;

#[cfg(all(test, feature = "mpfr"))]
pub(crate) use exact::ratio;
#[cfg(feature = "mpfr")]
pub use exact::Exact;
#[cfg(feature = "mpfr")]
pub use interval::Interval;
#[cfg(feature = "mpfr")]
pub use mpfr::{nearest_f32, nearest_f64, Mpfr};

/// A real scalar that every formula of the crate is generic over.
///
/// Constants are made from an existing value ([`Real::int`]) so that they take its
/// precision. Comparisons return `Option`: an interval that straddles a value, or a
/// NaN, gives `None`.
pub trait Real:
    Clone
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + for<'a> Add<&'a Self, Output = Self>
    + for<'a> Sub<&'a Self, Output = Self>
    + for<'a> Mul<&'a Self, Output = Self>
    + for<'a> Div<&'a Self, Output = Self>
{
    /// The integer `n`, exactly, at the precision of `self`.
    fn int(&self, n: i32) -> Self;
    /// The `f64` `x` at the precision of `self` (exact for 53 bits and more; rounded
    /// to nearest for `f32`).
    fn f64_like(&self, x: f64) -> Self;
    /// The square root (correctly rounded where the type rounds; an enclosure for intervals).
    fn sqrt(self) -> Self;
    /// The smaller of two values (an interval: the enclosure of the pointwise minimum).
    fn min(self, other: Self) -> Self;
    /// The larger of two values (an interval: the enclosure of the pointwise maximum).
    fn max(self, other: Self) -> Self;
    /// The sign of `self` when it is known: `Some(Less | Equal | Greater)`; `None` for
    /// NaN or an interval containing 0 that is not the point 0.
    fn sign(&self) -> Option<Ordering>;
    /// A nearby `f64` (nearest for points, the midpoint for intervals). For display and
    /// grids, never for a proved result.
    fn to_f64_approx(&self) -> f64;

    /// `true` when `self` is exactly zero (an interval: the point 0).
    fn is_exact_zero(&self) -> bool {
        self.sign() == Some(Ordering::Equal)
    }
    /// The zero of `self`'s precision.
    fn zero_like(&self) -> Self {
        self.int(0)
    }
    /// The one of `self`'s precision.
    fn one_like(&self) -> Self {
        self.int(1)
    }
    /// `self * self`.
    fn square(self) -> Self {
        let copy = self.clone();
        self * &copy
    }
    /// The sign of `self - other`, when known.
    fn cmp_real(&self, other: &Self) -> Option<Ordering> {
        (self.clone() - other).sign()
    }
}
