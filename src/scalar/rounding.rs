//! Correctly rounded `f32`/`f64` values of a generic formula: Ziv's strategy with a fast
//! path, as CORE-MATH does for elementary functions (DESIGN.md section 3, "Correct
//! rounding").
//!
//! The formula is evaluated at the exact inputs in a sequence of levels, each with a
//! proved error bound; the first level whose bound decides the rounding returns:
//!
//! | level | evaluation | decides when |
//! |---|---|---|
//! | [`Level::Plain`] (`f32` only) | [`Ball<f64>`](Ball): plain `f64`, each operation's rounding error (`u = 2^-53` relative) propagated as a radius | the ball lies strictly between the `f32` midpoints around the candidate |
//! | [`Level::DoubleDouble`] | [`Ball<Dd>`](Ball): double-double, `16 u^2` per operation | the ball lies strictly between the target's midpoints |
//! | [`Level::Mpfr`] (feature `mpfr`) | MPFR [`Interval`](super::Interval) at 128 bits, doubling | both ends round to the same value |
//! | [`Level::Exact`] (feature `mpfr`) | exact rational ([`Exact`](super::Exact)), tried after 128 bits | always, for a rational value (exact ties and representable values included) |
//! | [`Level::Faithful`] | scaled double-double [`super::Wide`], rounded once | never needed with `mpfr`; without it, the last resort (within 1 ulp, not proved correct) |
//!
//! For `f64` there is no plain level: a plain `f64` ball of a formula with a rounding
//! has a radius of about `u |x|` or more, as wide as the half-ulp gap the decision needs,
//! so it would almost never decide.
//! A value on a rounding boundary (an exact tie) never lies strictly inside, so no ball
//! decides it; an MPFR interval decides it only when the interval is the exact point
//! (MPFR rounds it, ties to even), otherwise the exact level does. An irrational value is
//! not a tie, so the interval loop ends for it.
//!
//! The `f32` result is rounded from the real value directly (the candidate is checked
//! against the `f32` midpoints), never through `f64`: no double rounding.

use super::ball::{Ball, Dd, SLACK, U};
use super::{Ieee, Real, Wide};

/// A real function of up to [`MAX_ARGS`] real arguments, written once generically.
pub trait RealFn {
    /// The value at `args` in `T`; `None` where the function is not defined.
    fn eval<T: Real>(&self, args: &[T]) -> Option<T>;
}

/// The largest number of arguments of a [`RealFn`].
pub const MAX_ARGS: usize = 3;

/// The level that decided a correctly rounded value ([`round_correctly`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Level {
    /// The plain `f64` ball (for `f32` results).
    Plain,
    /// The double-double ball.
    DoubleDouble,
    /// An MPFR interval.
    Mpfr,
    /// The exact rational value.
    Exact,
    /// The faithful scaled double-double (no proof of correct rounding).
    Faithful,
}

impl Level {
    /// Every level, in order.
    pub const ALL: [Level; 5] = [
        Level::Plain,
        Level::DoubleDouble,
        Level::Mpfr,
        Level::Exact,
        Level::Faithful,
    ];
    /// The report name.
    pub fn name(self) -> &'static str {
        match self {
            Level::Plain => "plain",
            Level::DoubleDouble => "double-double",
            Level::Mpfr => "mpfr",
            Level::Exact => "exact",
            Level::Faithful => "faithful",
        }
    }
}

/// The arguments lifted into `T` (unused slots hold the first lifted value).
#[inline]
fn lift<F: Ieee, T: Real>(args: &[F], to: impl Fn(f64) -> T) -> [T; MAX_ARGS] {
    core::array::from_fn(|i| {
        to(args
            .get(i)
            .or(args.first())
            .map_or(0.0, |a| a.to_f64_exact()))
    })
}

/// The value of `g` at `args`, rounded to nearest (ties to even) in `F`, and the level
/// that decided it; `None` where `g` is not defined, for a NaN or infinite argument, or
/// for more than [`MAX_ARGS`] arguments.
#[inline]
pub fn round_correctly<F: Ieee, G: RealFn>(g: &G, args: &[F]) -> Option<(F, Level)> {
    if args.len() > MAX_ARGS || args.iter().any(|a| !a.is_finite()) {
        return None;
    }
    let n = args.len();
    if F::PLAIN_LEVEL {
        let x = lift(args, Ball::<f64>::exact);
        if let Some(y) = F::decide_plain(&g.eval(&x[..n])?) {
            return Some((y, Level::Plain));
        }
    }
    let x = lift(args, Ball::<Dd>::exact);
    if let Some(y) = F::decide_dd(&g.eval(&x[..n])?) {
        return Some((y, Level::DoubleDouble));
    }
    slow_levels(g, args)
}

#[cfg(feature = "mpfr")]
#[cold]
fn slow_levels<F: Ieee, G: RealFn>(g: &G, args: &[F]) -> Option<(F, Level)> {
    use super::{Exact, Interval};
    let n = args.len();
    let mut tried_exact = false;
    // 128, 256, ..., 65536 bits: each level doubles the precision.
    for bits in (7..=16).map(|k| 1u32 << k) {
        let x = lift(args, |v| Interval::from_f64(bits, v));
        let iv = g.eval(&x[..n])?;
        if iv.is_valid() {
            let (a, b) = (F::nearest_float(iv.lo()), F::nearest_float(iv.hi()));
            if a == b {
                return Some((a, Level::Mpfr));
            }
        }
        if !tried_exact {
            tried_exact = true;
            // Finite inputs (checked by `round_correctly`) are exact rationals.
            let x = lift(args, |v| {
                Exact::new(rug::Rational::from_f64(v).unwrap_or_default())
            });
            match g.eval(&x[..n])? {
                Exact::Rational(q) => return Some((F::nearest_rational(&q), Level::Exact)),
                Exact::Infinite(positive) => {
                    let inf = F::infinity();
                    return Some((if positive { inf } else { -inf }, Level::Exact));
                }
                Exact::Undefined => return None,
                Exact::Irrational => {}
            }
        }
    }
    faithful(g, args)
}

#[cfg(not(feature = "mpfr"))]
#[cold]
fn slow_levels<F: Ieee, G: RealFn>(g: &G, args: &[F]) -> Option<(F, Level)> {
    faithful(g, args)
}

/// The scaled double-double value rounded once ([`Ieee::from_wide`]): within 1 ulp.
fn faithful<F: Ieee, G: RealFn>(g: &G, args: &[F]) -> Option<(F, Level)> {
    let x = lift(args, Wide::from_f64);
    let w = g.eval(&x[..args.len()])?;
    Some((F::from_wide(&w), Level::Faithful))
}

/// `z - y` lies strictly inside `(-dn, up)` for every `z` in `s +- t` (`s`, `t` as
/// computed, the true offset within them): `fl(s + t) < up` implies `s + t < up` since
/// rounding is monotone and `up` is a double, and likewise below. NaN or infinite `t`:
/// never inside.
#[inline]
fn strictly_inside(s: f64, t: f64, dn: f64, up: f64) -> bool {
    s + t < up && s - t > -dn
}

/// The `f64` nearest to the ball's value, when the ball decides it.
///
/// With `z = hi + lo` the midpoint and `|x - z| <= rad`, the value is `x = hi + lo + d`,
/// and `RN(x) = hi` whenever `lo + d` lies strictly between the half-gaps to `hi`'s
/// neighbours (exact `f64` values in the ball's range). A zero midpoint decides only
/// with radius 0 (the exact zero).
#[inline]
pub fn decide_dd_f64(b: &Ball<Dd>) -> Option<f64> {
    let (rad, Dd { hi, lo }) = (b.rad(), b.mid());
    if hi == 0.0 || !hi.is_finite() {
        return (hi == 0.0 && rad == 0.0).then_some(0.0);
    }
    let up = (hi.next_up() - hi) / 2.0;
    let dn = (hi - hi.next_down()) / 2.0;
    strictly_inside(lo, rad, dn, up).then_some(hi)
}

/// The offset `z - y` of a candidate `f32` `y`, and the `f32` half-gaps around it.
#[inline]
fn f32_gaps(y: f32) -> (f64, f64) {
    let yd = y as f64;
    (
        (yd - y.next_down() as f64) / 2.0,
        (y.next_up() as f64 - yd) / 2.0,
    )
}

/// The `f32` nearest to the plain ball's value, when the ball decides it: the candidate
/// `y = RN32(z)`; `z - y` is exact (Sterbenz: `y/2 <= z <= 2y`, or `y = 0`).
#[inline]
pub fn decide_f64_f32(b: &Ball<f64>) -> Option<f32> {
    let (rad, z) = (b.rad(), b.mid());
    if z == 0.0 || !z.is_finite() {
        return (z == 0.0 && rad == 0.0).then_some(0.0);
    }
    let y = z as f32;
    if !y.is_finite() {
        return None;
    }
    let (dn, up) = f32_gaps(y);
    strictly_inside(z - y as f64, rad, dn, up).then_some(y)
}

/// The `f32` nearest to the double-double ball's value, when the ball decides it: the
/// candidate `y = RN32(hi)` is checked against the value itself (`hi - y` exact, then
/// `s = fl((hi - y) + lo)` with error at most `2u |s|`), so a double rounding through
/// `hi` is never returned.
#[inline]
pub fn decide_dd_f32(b: &Ball<Dd>) -> Option<f32> {
    let (rad, Dd { hi, lo }) = (b.rad(), b.mid());
    if hi == 0.0 || !hi.is_finite() {
        return (hi == 0.0 && rad == 0.0).then_some(0.0);
    }
    let y = hi as f32;
    if !y.is_finite() {
        return None;
    }
    let (dn, up) = f32_gaps(y);
    let s = (hi - y as f64) + lo;
    let t = (rad + 2.0 * U * s.abs()) * SLACK;
    strictly_inside(s, t, dn, up).then_some(y)
}

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::*;

    /// `a + b` with both terms given as `f64` constants, whatever the arguments.
    struct Sum(f64, f64);
    impl RealFn for Sum {
        fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
            let x = args.first()?;
            Some(x.f64_like(self.0) + &x.f64_like(self.1))
        }
    }

    /// The f32 midpoint between 1 and its successor `1 + 2^-23`: `1 + 2^-24`.
    const MID32: f64 = 1.0 + 1.0 / 16_777_216.0;

    #[test]
    fn a_value_just_above_an_f32_midpoint_is_not_double_rounded() {
        // z = (1 + 2^-24) + 2^-80: RN64(z) = 1 + 2^-24 (the f32 midpoint), and rounding
        // that to f32 (ties to even) gives 1.0, but z itself is above the midpoint, so
        // RN32(z) = 1 + 2^-23. The double-double ball must not decide on its candidate
        // 1.0; the correctly rounded value comes from a later level.
        let tiny = 2f64.powi(-80);
        let z = Ball::<Dd>::exact(MID32) + Ball::exact(tiny);
        assert_eq!((z.mid().hi, z.mid().lo), (MID32, tiny));
        assert_eq!(decide_dd_f32(&z), None);
        assert_eq!(MID32 as f32, 1.0, "the double rounding this guards against");
        let (y, level) = round_correctly(&Sum(MID32, tiny), &[0.0f32]).unwrap();
        assert_eq!(y, 1.0 + f32::EPSILON);
        assert!(level >= Level::Mpfr, "{level:?}");
        // Just below the midpoint: 1.0.
        let (y, _) = round_correctly(&Sum(MID32, -tiny), &[0.0f32]).unwrap();
        assert_eq!(y, 1.0);
    }

    #[test]
    fn the_low_part_decides_an_f32_value_next_to_a_midpoint() {
        // (1 + 2^-24) - 2^-60: the double-double's high part is the f32 midpoint itself,
        // and only its low part -2^-60 puts the value below it, so RN32 = 1. The plain
        // f64 ball (radius about 2^-53) cannot tell; the double-double ball can: the
        // offset s = 2^-24 - 2^-60 with its rounding allowance 2u |s| (about 2^-77)
        // stays below the half-gap 2^-24. Just above the midpoint the value is
        // 1 + 2^-23, which the double-double level must not claim (its candidate,
        // RN32(hi) = 1, is wrong there).
        let off = 2f64.powi(-60);
        let (y, level) = round_correctly(&Sum(MID32, -off), &[0.0f32]).unwrap();
        assert_eq!((y, level), (1.0, Level::DoubleDouble));
        let (y, level) = round_correctly(&Sum(MID32, off), &[0.0f32]).unwrap();
        assert_eq!(y, 1.0 + f32::EPSILON);
        assert!(level >= Level::Mpfr, "{level:?}");
    }

    #[test]
    fn exact_ties_go_to_even_through_the_exact_level() {
        // 1 + 2^-24 exactly is an f32 tie between 1 (even) and 1 + 2^-23: ties to even
        // gives 1. No ball decides it; the MPFR interval of an exact sum is the point
        // itself (rounded by MPFR, ties to even), or the exact rational decides.
        let (y, level) = round_correctly(&Sum(1.0, 1.0 / 16_777_216.0), &[0.0f32]).unwrap();
        assert_eq!(y, 1.0);
        assert!(level >= Level::Mpfr, "{level:?}");
        // 1 + 3 2^-24 is the tie between 1 + 2^-23 (odd) and 1 + 2^-22 (even).
        let (y, level) = round_correctly(&Sum(1.0, 3.0 / 16_777_216.0), &[0.0f32]).unwrap();
        assert_eq!(y, 1.0 + 2.0 * f32::EPSILON);
        assert!(level >= Level::Mpfr, "{level:?}");
        // The f64 tie 1 + 2^-53 goes to 1; 0.1 + 0.2 (the doubles) is the tie between
        // 0.29999999999999998890 and 0.30000000000000004441 (by hand: both 2^-55 away),
        // whose even side is the larger.
        let (y, level) = round_correctly(&Sum(1.0, 2f64.powi(-53)), &[0.0f64]).unwrap();
        assert_eq!(y, 1.0);
        assert!(level >= Level::Mpfr, "{level:?}");
        let (y, _) = round_correctly(&Sum(0.1, 0.2), &[0.0f64]).unwrap();
        assert_eq!(y, 0.30000000000000004);
    }

    /// `((a + b) / 7) 7`, exactly `a + b`, but no interval of it is a point: the
    /// quotient by 7 of the sums below is not a binary fraction (`2^53 + 1` and
    /// `2^24 + 1` are not multiples of 7; 3 would not do: `2^53 + 1 = 3 x 3002399751580331`)
    /// and rounds outward.
    struct SumSevenths(f64, f64);
    impl RealFn for SumSevenths {
        fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
            let x = args.first()?;
            let seven = x.int(7);
            Some((x.f64_like(self.0) + &x.f64_like(self.1)) / &seven * &seven)
        }
    }

    #[test]
    fn a_tie_that_no_interval_pins_is_decided_by_the_exact_rational() {
        // ((1 + 2^-53) / 7) 7 = 1 + 2^-53, the f64 tie between 1 and 1 + 2^-52: its
        // intervals always straddle the midpoint (the division by 7 rounds outward), so
        // only the exact level decides it, ties to even, giving 1.
        let (y, level) = round_correctly(&SumSevenths(1.0, 2f64.powi(-53)), &[0.0f64]).unwrap();
        assert_eq!((y, level), (1.0, Level::Exact));
        // The f32 tie 1 + 2^-24 likewise.
        let (y, level) = round_correctly(&SumSevenths(1.0, 2f64.powi(-24)), &[0.0f32]).unwrap();
        assert_eq!((y, level), (1.0, Level::Exact));
    }

    #[test]
    fn the_double_double_ball_decides_f32_values_the_plain_ball_cannot() {
        // ((1 + 2^-24 + 2^-52) / 7) 7: 2^-52 above the f32 midpoint 1 + 2^-24, less than
        // the plain ball's radius of a few u, far more than the double-double ball's; so
        // the f32 value 1 + 2^-23 is decided at the double-double level.
        let (y, level) = round_correctly(&SumSevenths(MID32, 2f64.powi(-52)), &[0.0f32]).unwrap();
        assert_eq!((y, level), (1.0 + f32::EPSILON, Level::DoubleDouble));
    }

    #[test]
    fn exact_zeros_are_decided_by_the_fast_levels() {
        // 0.25 - 0.25 is exactly 0 (radius 0): the fast levels return it without the
        // MPFR or exact levels, in both types, and the double-double deciders also take
        // the exact 0 directly (half of 2^-1074 rounds to 0 in f64, so without that
        // early return both half-gaps around 0 would be 0 and the zero refused).
        let (y, level) = round_correctly(&Sum(0.25, -0.25), &[0.0f64]).unwrap();
        assert_eq!((y, level), (0.0, Level::DoubleDouble));
        let (y, level) = round_correctly(&Sum(0.25, -0.25), &[0.0f32]).unwrap();
        assert_eq!((y, level), (0.0, Level::Plain));
        let zero = Ball::<Dd>::exact(0.25) - Ball::exact(0.25);
        assert_eq!((zero.mid().hi, zero.rad()), (0.0, 0.0));
        assert_eq!(decide_dd_f64(&zero), Some(0.0));
        assert_eq!(decide_dd_f32(&zero), Some(0.0));
        // The exact zero is +0 whatever the midpoint's sign (the golden tables print the
        // bits: -0x0p+0 is not 0x0p+0).
        let minus = Ball::<Dd>::exact(-0.0);
        assert_eq!(decide_dd_f64(&minus).map(f64::to_bits), Some(0));
        assert_eq!(decide_dd_f32(&minus).map(f32::to_bits), Some(0));
        assert_eq!(
            decide_f64_f32(&Ball::exact(-0.0)).map(f32::to_bits),
            Some(0)
        );
    }

    /// `sqrt(x)` of the first argument.
    struct Root;
    impl RealFn for Root {
        fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
            Some(args.first()?.clone().sqrt())
        }
    }

    /// `a / ((x / 7) 7 - x)`: exactly `a / 0`, but no interval of the divisor is the
    /// point 0 (1/7 is not a binary fraction), so only the exact level sees it.
    struct OverZero(f64);
    impl RealFn for OverZero {
        fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
            let x = args.first()?;
            let seven = x.int(7);
            Some(x.f64_like(self.0) / &(x.clone() / &seven * &seven - x))
        }
    }

    #[test]
    fn values_below_the_balls_ranges_are_decided_by_mpfr() {
        // The double-double ball refuses inputs below 2^-900, and sqrt(2 10^-300) is
        // irrational, so the exact level cannot decide it: the 128-bit MPFR interval
        // must. IEEE's sqrt is correctly rounded: the reference. (No f32 input is
        // below the plain f64 ball's range, 2^-960.)
        let (y, level) = round_correctly(&Root, &[2e-300f64]).unwrap();
        assert_eq!((y, level), (f64::sqrt(2e-300), Level::Mpfr));
    }

    #[test]
    fn exact_infinities_keep_their_sign() {
        // a / 0 is exactly infinite with the sign of a, decided by the exact level (no
        // ball or interval of the divisor excludes 0 or is the point 0); 0 / 0 has no
        // value.
        for (a, want) in [(1.0, f64::INFINITY), (-2.0, f64::NEG_INFINITY)] {
            let (y, level) = round_correctly(&OverZero(a), &[1.0f64]).unwrap();
            assert_eq!((y, level), (want, Level::Exact), "{a} / 0");
            let (y, level) = round_correctly(&OverZero(a), &[1.0f32]).unwrap();
            assert_eq!((y as f64, level), (want, Level::Exact), "{a} / 0 in f32");
        }
        assert_eq!(round_correctly(&OverZero(0.0), &[1.0f64]), None);
    }

    #[test]
    fn a_ball_touching_a_midpoint_decides_nothing() {
        // The offset s +- t must lie strictly inside (-dn, up): a ball whose edge is
        // exactly on the half-gap may hold the midpoint itself, where ties to even can
        // pick the other neighbour.
        assert!(strictly_inside(0.0, 0.5, 1.0, 1.0));
        assert!(!strictly_inside(0.0, 1.0, 1.0, 2.0), "lower edge on -dn");
        assert!(!strictly_inside(0.0, 1.0, 2.0, 1.0), "upper edge on up");
        assert!(!strictly_inside(0.0, f64::NAN, 1.0, 1.0));
        assert!(!strictly_inside(0.0, f64::INFINITY, 1.0, 1.0));
    }

    #[test]
    fn a_double_double_ball_across_either_midpoint_decides_nothing() {
        // Around hi = 1 + 2^-52 (gaps of 2^-52 on both sides): a ball a quarter ulp off
        // hi with a half-ulp radius reaches past the midpoint on that side, so RN(x) may
        // be a neighbour; with a tiny radius it is hi. At hi = 1 the lower gap is half
        // as wide (2^-53): three quarters of it below, with a radius of half of it,
        // crosses the lower midpoint 1 - 2^-54.
        let ulp = 2f64.powi(-52);
        let hi = 1.0 + ulp;
        for lo in [-ulp / 4.0, ulp / 4.0] {
            let b = Ball::<Dd>::exact(hi) + Ball::exact(lo);
            assert_eq!((b.mid().hi, b.mid().lo), (hi, lo));
            assert_eq!(decide_dd_f64(&b), Some(hi), "{b:?}");
            let wide = Ball::with_radius(b.mid(), ulp / 2.0);
            assert_eq!(decide_dd_f64(&wide), None, "{wide:?}");
        }
        let b = Ball::<Dd>::exact(1.0) + Ball::exact(-0.75 * 2f64.powi(-54));
        assert_eq!((b.mid().hi, decide_dd_f64(&b)), (1.0, Some(1.0)), "{b:?}");
        let wide = Ball::with_radius(b.mid(), 2f64.powi(-55));
        assert_eq!(decide_dd_f64(&wide), None, "{wide:?}");
    }

    /// The sum of all the arguments.
    struct SumAll;
    impl RealFn for SumAll {
        fn eval<T: Real>(&self, args: &[T]) -> Option<T> {
            let (first, rest) = args.split_first()?;
            Some(rest.iter().fold(first.clone(), |acc, a| acc + a))
        }
    }

    #[test]
    fn up_to_max_args_arguments_are_taken() {
        // 0.5 + 0.25 + 0.125 with MAX_ARGS = 3 arguments: exact, decided by the first
        // level of each type; a fourth argument is refused (the lift holds MAX_ARGS).
        assert_eq!(MAX_ARGS, 3);
        let args = [0.5f64, 0.25, 0.125];
        assert_eq!(
            round_correctly(&SumAll, &args),
            Some((0.875, Level::DoubleDouble))
        );
        assert_eq!(round_correctly(&SumAll, &[0.5f64, 0.25, 0.125, 1.0]), None);
        let args = [0.5f32, 0.25, 0.125];
        assert_eq!(round_correctly(&SumAll, &args), Some((0.875, Level::Plain)));
    }

    #[test]
    fn the_level_names_are_the_report_columns() {
        // docs/rounding.md's columns, in the order of Level::ALL.
        let names: Vec<&str> = Level::ALL.iter().map(|l| l.name()).collect();
        assert_eq!(
            names,
            ["plain", "double-double", "mpfr", "exact", "faithful"]
        );
    }

    #[test]
    fn the_fast_levels_decide_ordinary_values_and_refuse_midpoints() {
        // 0.1 + 0.7 (the doubles; exact sum 0.79999999999999998889776975374843..., by
        // MPFR at 200 bits): decided by the double-double ball.
        let exact: rug::Float = rug::Float::with_val(200, 0.1) + 0.7;
        let (y, level) = round_correctly(&Sum(0.1, 0.7), &[0.0f64]).unwrap();
        assert_eq!((y, level), (exact.to_f64(), Level::DoubleDouble));
        // In f32, by the plain f64 ball: RN32 of the exact sum, 0.8f32.
        let (y, level) = round_correctly(&Sum(0.1, 0.7), &[0.0f32]).unwrap();
        assert_eq!((y, level), (0.8f32, Level::Plain));
        // A ball exactly on an f64 midpoint (1 + 2^-53, exact) is never decided by the
        // fast path.
        let b = Ball::<Dd>::exact(1.0) + Ball::exact(2f64.powi(-53));
        assert_eq!(decide_dd_f64(&b), None);
        // A ball whose midpoint is 0 but whose radius is not (an inexact cancellation,
        // 3 fl(1/3) - 1 in f64 = 0) decides nothing: the value may be a tiny non-zero.
        let third = Ball::<f64>::exact(1.0) / Ball::exact(3.0);
        let zero = third * Ball::exact(3.0) - Ball::exact(1.0);
        assert!(zero.mid() == 0.0 && zero.rad() > 0.0, "{zero:?}");
        assert_eq!(decide_f64_f32(&zero), None);
        let third = Ball::<Dd>::exact(1.0) / Ball::exact(3.0);
        let zero = third * Ball::exact(3.0) - Ball::exact(1.0);
        if zero.mid().hi == 0.0 {
            assert_eq!(decide_dd_f64(&zero), None);
            assert_eq!(decide_dd_f32(&zero), None);
        }
        // Non-finite arguments have no value.
        assert_eq!(round_correctly(&Sum(0.1, 0.7), &[f64::NAN]), None);
        assert_eq!(round_correctly(&Sum(0.1, 0.7), &[f32::INFINITY]), None);
        // Undecided balls (infinite radius) decide nothing.
        let tiny = Ball::<Dd>::exact(1e-300);
        assert_eq!(decide_dd_f64(&tiny), None);
        assert_eq!(decide_dd_f32(&tiny), None);
    }
}
