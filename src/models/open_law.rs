//! Open chains as a geometry of the existing rules (DESIGN.md section 2.8): the trait
//! [`OpenLaw`] that each rule's room implements in its child module
//! `src/models/<rule>/open.rs`, and its registry [`OpenRule`].
//!
//! An open chain has sites `1..L`; per time step a particle enters site 1 (if empty) with
//! probability `alpha`, leaves site `L` (if occupied) with probability `beta` and hops
//! `i -> i+1` in the bulk with probability `p`, in the rule's order. The **current**
//! `J_L(alpha, beta, p)` is the stationary expected number of exits per time step.
//!
//! # Phase diagram
//! For a rule with a known limit law ([`OpenLaw::HAS_LIMIT`]), with `alpha_c(p)` its
//! critical rate: low density (LD) when `alpha < beta` and `alpha < alpha_c`, high
//! density (HD) when `beta < alpha` and `beta < beta_c`, coexistence on
//! `alpha = beta < alpha_c` (a domain wall between the LD and HD densities, free to move
//! along the whole chain), maximal current (MC) when `alpha >= alpha_c` and
//! `beta >= beta_c`. The classification ([`classify`]) is generic over [`Real`]: the
//! conditions are polynomial in `(alpha, beta, p)`, so exact rationals decide them exactly
//! and an interval that straddles a phase boundary answers `None`.
//!
//! # Calibration
//! The paper gives no open-chain calibration. [`OpenLimit::calibrated_density`] is the
//! ring calibration applied to the bulk density of a phase (`rho_ca = rho_rw f(rho_rw)`
//! solved for `rho_rw`): a view, not a new result.

use crate::calibration::{Calibration, Density};
use crate::error::Error;
#[cfg(feature = "mpfr")]
use crate::kernel::Transition;
#[cfg(feature = "mpfr")]
use crate::lattice::open::OpenRates;
use crate::lattice::open::{OpenChain, OpenCoins};
use crate::scalar::Real;
use core::cmp::Ordering;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::{Float, Rational};

/// A phase of the open chain in the limit `L -> infinity`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Entry-limited: `alpha < beta`, `alpha < alpha_c`.
    LowDensity,
    /// Exit-limited: `beta < alpha`, `beta < beta_c`.
    HighDensity,
    /// Bulk-limited: `alpha >= alpha_c`, `beta >= beta_c`.
    MaximalCurrent,
    /// `alpha = beta < alpha_c`: LD and HD coexist, separated by a delocalised domain wall.
    Coexistence,
}

impl Phase {
    /// The CLI name: `low-density`, `high-density`, `maximal-current`, `coexistence`.
    pub fn cli_name(self) -> &'static str {
        match self {
            Phase::LowDensity => "low-density",
            Phase::HighDensity => "high-density",
            Phase::MaximalCurrent => "maximal-current",
            Phase::Coexistence => "coexistence",
        }
    }
}

impl core::fmt::Display for Phase {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.cli_name())
    }
}

/// The limit law of an open chain at one `(alpha, beta, p)`.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenLimit<T> {
    /// The phase.
    pub phase: Phase,
    /// `lim J_L`, exits per time step.
    pub current: T,
    /// The bulk density (and its complement, stably): in coexistence the average over
    /// the chain of the uniformly distributed domain wall, `(rho_LD + rho_HD) / 2`.
    pub bulk: Density<T>,
    /// The two coexisting densities `(rho_LD(alpha), rho_HD(beta))` in coexistence;
    /// otherwise both equal to the bulk density.
    pub densities: (T, T),
}

impl<T: Real> OpenLimit<T> {
    /// The bulk density as a real-world density: the ring calibration's inverse applied
    /// to the bulk CA density (the paper gives no open-chain calibration).
    ///
    /// # Errors
    /// As [`Calibration::inverse`].
    pub fn calibrated_density(&self, c: Calibration) -> Result<T, Error> {
        c.inverse(&self.bulk)
    }
}

/// Everything a rule knows about open chains. Every method with `l` is called with a
/// length accepted by [`OpenLaw::check_open`].
pub trait OpenLaw {
    /// `true` when the rule has a known limit law (phase diagram).
    const HAS_LIMIT: bool = false;

    /// The rule's own conditions on the chain (sublattice-parallel: `L` even).
    ///
    /// # Errors
    /// [`Error::BadRing`] naming the value.
    fn check_open(_l: u64) -> Result<(), Error> {
        Ok(())
    }

    /// The exact one-step kernel from `config` (bit `i - 1` = site `i`, `l <= 30`); the
    /// `hops` of a transition count exits.
    #[cfg(feature = "mpfr")]
    fn kernel(l: u32, config: u32, rates: &OpenRates) -> Vec<Transition>;

    /// The exact finite-`L` current from the room's closed form, where it has one and
    /// `l` lies in its exact range; `None` otherwise (the exact chain then gives it on
    /// small chains). Optional knowledge: the default `None` never decides wrongly.
    #[cfg(feature = "mpfr")]
    fn closed_form_current(_l: u64, _rates: &OpenRates) -> Option<Rational> {
        None
    }

    /// The exact density profile `<tau_i>`, `i = 1..=L`, at integer times from the room's
    /// closed form, where it has one and `l` lies in its range; `None` otherwise (the
    /// exact chain then gives it). Optional knowledge, as [`OpenLaw::closed_form_current`].
    #[cfg(feature = "mpfr")]
    fn closed_form_profile(_l: u64, _rates: &OpenRates) -> Option<Vec<Rational>> {
        None
    }

    /// The largest `L` at which [`OpenLaw::closed_form_profile`] answers; 0 without one.
    const PROFILE_MAX_L: u64 = 0;

    /// The largest `L` at which [`OpenLaw::closed_form_current`] answers at every rate
    /// (it may answer beyond, as random-sequential does on its product-measure line); 0
    /// when the room has no finite-`L` closed form.
    const CLOSED_FORM_MAX_L: u64 = 0;

    /// The largest `L` of [`OpenLaw::current_enclosure`]; 0 when the room has no
    /// closed-form enclosure of the finite-`L` current.
    const ENCLOSURE_MAX_L: u64 = 0;

    /// A proved enclosure `[lo, hi]` of the finite-`L` current at `bits` bits from the
    /// room's closed form, for `1 <= l <= ENCLOSURE_MAX_L`; `None` outside that range.
    #[cfg(feature = "mpfr")]
    fn current_enclosure(_l: u64, _rates: &OpenRates, _bits: u32) -> Option<(Float, Float)> {
        None
    }

    /// How many kernel applications make one time step (random-sequential: `L + 1`
    /// elementary updates; same stationary law).
    fn kernel_per_step(_l: u32) -> u32 {
        1
    }

    /// One time step of the open reference lattice; returns the exits.
    fn step<R: Rng + ?Sized>(chain: &mut OpenChain, coins: &OpenCoins, rng: &mut R) -> u64;

    /// The most exits one time step can make on `l` sites.
    fn max_exits_per_step(_l: u64) -> u64 {
        1
    }

    /// `alpha_c(p)`: the entry rate above which the chain is bulk-limited.
    fn critical_rate<T: Real>(p: &T) -> Option<T> {
        let _ = p;
        None
    }
    /// `beta_c(p)` (the particle-hole mirror of `alpha_c`; equal to it by default).
    fn critical_exit_rate<T: Real>(p: &T) -> Option<T> {
        Self::critical_rate(p)
    }
    /// Is `alpha < alpha_c(p)`? Written as a polynomial condition, so that exact inputs
    /// decide it exactly; `None` when undecided (an interval on the boundary) or when
    /// the rule has no limit law.
    fn entry_limited<T: Real>(alpha: &T, p: &T) -> Option<bool> {
        let _ = (alpha, p);
        None
    }
    /// Is `beta < beta_c(p)`? (Equal to [`OpenLaw::entry_limited`] by default.)
    fn exit_limited<T: Real>(beta: &T, p: &T) -> Option<bool> {
        Self::entry_limited(beta, p)
    }
    /// The LD current and bulk density at entry rate `alpha`.
    fn low_density<T: Real>(alpha: &T, p: &T) -> Option<(T, Density<T>)> {
        let _ = (alpha, p);
        None
    }
    /// The HD current and bulk density at exit rate `beta`; by default the particle-hole
    /// mirror of [`OpenLaw::low_density`] (`J_HD(beta) = J_LD(beta)`,
    /// `rho_HD = 1 - rho_LD(beta)`).
    fn high_density<T: Real>(beta: &T, p: &T) -> Option<(T, Density<T>)> {
        Self::low_density(beta, p).map(|(j, d)| (j, Density { r: d.h, h: d.r }))
    }
    /// The MC current and bulk density.
    fn maximal_current<T: Real>(p: &T) -> Option<(T, Density<T>)> {
        let _ = p;
        None
    }
}

/// The phase at `(alpha, beta, p)` from the rule's polynomial conditions: `None` when a
/// condition is undecided or the rule has no limit law.
pub fn classify<L: OpenLaw, T: Real>(alpha: &T, beta: &T, p: &T) -> Option<Phase> {
    let a = L::entry_limited(alpha, p)?;
    let b = L::exit_limited(beta, p)?;
    Some(match (a, b) {
        (true, true) => match alpha.cmp_real(beta)? {
            Ordering::Less => Phase::LowDensity,
            Ordering::Greater => Phase::HighDensity,
            Ordering::Equal => Phase::Coexistence,
        },
        (true, false) => Phase::LowDensity,
        (false, true) => Phase::HighDensity,
        (false, false) => Phase::MaximalCurrent,
    })
}

/// The limit law at `(alpha, beta, p)`: phase, current, bulk density.
pub fn limit<L: OpenLaw, T: Real>(alpha: &T, beta: &T, p: &T) -> Option<OpenLimit<T>> {
    limit_in::<L, T>(classify::<L, T>(alpha, beta, p)?, alpha, beta, p)
}

/// The limit law of `phase` at `(alpha, beta, p)`, without classifying: for interval
/// and high-precision evaluation after the phase was decided exactly (an interval
/// enclosure of `alpha = 1/3` cannot decide `2 alpha < p` at `p = 2/3`).
pub fn limit_in<L: OpenLaw, T: Real>(
    phase: Phase,
    alpha: &T,
    beta: &T,
    p: &T,
) -> Option<OpenLimit<T>> {
    let same = |(j, d): (T, Density<T>)| OpenLimit {
        phase,
        current: j,
        densities: (d.r.clone(), d.r.clone()),
        bulk: d,
    };
    Some(match phase {
        Phase::LowDensity => same(L::low_density(alpha, p)?),
        Phase::HighDensity => same(L::high_density(beta, p)?),
        Phase::MaximalCurrent => same(L::maximal_current(p)?),
        Phase::Coexistence => {
            let (j, lo) = L::low_density(alpha, p)?;
            let (_, hi) = L::high_density(beta, p)?;
            let two = j.int(2);
            let r = (lo.r.clone() + &hi.r) / &two;
            let h = (lo.h.clone() + &hi.h) / &two;
            OpenLimit {
                phase,
                current: j,
                bulk: Density { r, h },
                densities: (lo.r, hi.r),
            }
        }
    })
}

macro_rules! open_registry {
    ($($variant:ident => $module:ident :: $rule:ident, $name:literal;)*) => {
        /// Every update rule on an open chain. The literal site sweeps are the ordered
        /// rules there ([`OpenRule::from_name`] accepts `backward-sweep` and
        /// `forward-sweep` as aliases); rule-184 is parallel at `p = 1`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[non_exhaustive]
        pub enum OpenRule {
            $(
                #[doc = concat!("`", $name, "`: see [`super::", stringify!($module), "::open`].")]
                $variant,
            )*
        }

        impl OpenRule {
            /// Every rule, in the CLI's order.
            pub const ALL: &'static [OpenRule] = &[$(OpenRule::$variant),*];

            /// The CLI name.
            pub fn cli_name(self) -> &'static str {
                match self { $(OpenRule::$variant => $name,)* }
            }
            /// The same rule on a ring (same room, same CLI name).
            pub fn ring_rule(self) -> super::RingRule {
                match self { $(OpenRule::$variant => super::RingRule::$variant,)* }
            }
            /// [`OpenLaw::HAS_LIMIT`].
            pub fn has_limit(self) -> bool {
                match self { $(OpenRule::$variant => <super::$module::$rule as OpenLaw>::HAS_LIMIT,)* }
            }
            /// [`OpenLaw::check_open`].
            ///
            /// # Errors
            /// [`Error::BadRing`] naming the value.
            pub fn check_open(self, l: u64) -> Result<(), Error> {
                match self { $(OpenRule::$variant => super::$module::$rule::check_open(l),)* }
            }
            /// [`OpenLaw::kernel`].
            #[cfg(feature = "mpfr")]
            pub fn kernel(self, l: u32, config: u32, rates: &OpenRates) -> Vec<Transition> {
                match self { $(OpenRule::$variant => super::$module::$rule::kernel(l, config, rates),)* }
            }
            /// [`OpenLaw::closed_form_current`].
            #[cfg(feature = "mpfr")]
            pub fn closed_form_current(self, l: u64, rates: &OpenRates) -> Option<Rational> {
                match self { $(OpenRule::$variant => super::$module::$rule::closed_form_current(l, rates),)* }
            }
            /// [`OpenLaw::closed_form_profile`].
            #[cfg(feature = "mpfr")]
            pub fn closed_form_profile(self, l: u64, rates: &OpenRates) -> Option<Vec<Rational>> {
                match self { $(OpenRule::$variant => super::$module::$rule::closed_form_profile(l, rates),)* }
            }
            /// [`OpenLaw::PROFILE_MAX_L`].
            pub fn profile_max_l(self) -> u64 {
                match self { $(OpenRule::$variant => <super::$module::$rule as OpenLaw>::PROFILE_MAX_L,)* }
            }
            /// [`OpenLaw::CLOSED_FORM_MAX_L`].
            pub fn closed_form_max_l(self) -> u64 {
                match self { $(OpenRule::$variant => <super::$module::$rule as OpenLaw>::CLOSED_FORM_MAX_L,)* }
            }
            /// [`OpenLaw::ENCLOSURE_MAX_L`].
            pub fn enclosure_max_l(self) -> u64 {
                match self { $(OpenRule::$variant => <super::$module::$rule as OpenLaw>::ENCLOSURE_MAX_L,)* }
            }
            /// [`OpenLaw::current_enclosure`].
            #[cfg(feature = "mpfr")]
            pub fn current_enclosure(self, l: u64, rates: &OpenRates, bits: u32) -> Option<(Float, Float)> {
                match self { $(OpenRule::$variant => super::$module::$rule::current_enclosure(l, rates, bits),)* }
            }
            /// [`OpenLaw::kernel_per_step`].
            pub fn kernel_per_step(self, l: u32) -> u32 {
                match self { $(OpenRule::$variant => super::$module::$rule::kernel_per_step(l),)* }
            }
            /// [`OpenLaw::step`].
            pub fn step<R: Rng + ?Sized>(self, chain: &mut OpenChain, coins: &OpenCoins, rng: &mut R) -> u64 {
                match self { $(OpenRule::$variant => super::$module::$rule::step(chain, coins, rng),)* }
            }
            /// [`OpenLaw::max_exits_per_step`].
            pub fn max_exits_per_step(self, l: u64) -> u64 {
                match self { $(OpenRule::$variant => super::$module::$rule::max_exits_per_step(l),)* }
            }
            /// [`OpenLaw::critical_rate`].
            pub fn critical_rate<T: Real>(self, p: &T) -> Option<T> {
                match self { $(OpenRule::$variant => super::$module::$rule::critical_rate(p),)* }
            }
            /// [`OpenLaw::critical_exit_rate`].
            pub fn critical_exit_rate<T: Real>(self, p: &T) -> Option<T> {
                match self { $(OpenRule::$variant => super::$module::$rule::critical_exit_rate(p),)* }
            }
            /// The phase ([`classify`]).
            pub fn phase<T: Real>(self, alpha: &T, beta: &T, p: &T) -> Option<Phase> {
                match self { $(OpenRule::$variant => classify::<super::$module::$rule, T>(alpha, beta, p),)* }
            }
            /// The limit law of a given phase ([`limit_in`]).
            pub fn limit_in<T: Real>(self, phase: Phase, alpha: &T, beta: &T, p: &T) -> Option<OpenLimit<T>> {
                match self { $(OpenRule::$variant => limit_in::<super::$module::$rule, T>(phase, alpha, beta, p),)* }
            }
            /// The limit law ([`limit`]).
            pub fn limit<T: Real>(self, alpha: &T, beta: &T, p: &T) -> Option<OpenLimit<T>> {
                match self { $(OpenRule::$variant => limit::<super::$module::$rule, T>(alpha, beta, p),)* }
            }
        }
    };
}

open_registry! {
    RandomSequential => random_sequential::RandomSequential, "random-sequential";
    Parallel => parallel::Parallel, "parallel";
    Rule184 => rule_184::Rule184, "rule-184";
    BackwardOrdered => backward_ordered::BackwardOrdered, "backward-ordered";
    ForwardOrdered => forward_ordered::ForwardOrdered, "forward-ordered";
    SublatticeParallel => sublattice_parallel::SublatticeParallel, "sublattice-parallel";
}

impl OpenRule {
    /// Parses a CLI name; `backward-sweep` and `forward-sweep` are the ordered rules on
    /// an open chain (a site sweep from `L` down to 1 is the backward-ordered update, one
    /// from 1 up to `L` the forward-ordered one).
    ///
    /// # Errors
    /// [`Error::Unknown`] naming the bad name and listing the good ones.
    pub fn from_name(name: &str) -> Result<OpenRule, Error> {
        match name {
            "backward-sweep" => Ok(OpenRule::BackwardOrdered),
            "forward-sweep" => Ok(OpenRule::ForwardOrdered),
            _ => Error::find_by_name("model", OpenRule::ALL, name, OpenRule::cli_name),
        }
    }

    /// Checks `(alpha, beta, p)`, each in (0, 1], and the rule's own condition on `p`.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] or [`Error::RuleCondition`] naming the value.
    pub fn check_rates(self, alpha: f64, beta: f64, p: f64) -> Result<(), Error> {
        for (what, x) in [("alpha", alpha), ("beta", beta), ("p", p)] {
            if !(x > 0.0 && x <= 1.0) {
                return Err(Error::out_of_range(what, x, "(0, 1]"));
            }
        }
        self.ring_rule().check_p(p)
    }

    /// Checks exact `(alpha, beta, p)`, each in (0, 1], and the rule's own condition on `p`.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] or [`Error::RuleCondition`] naming the value exactly.
    #[cfg(feature = "mpfr")]
    pub fn check_exact_rates(self, rates: &OpenRates) -> Result<(), Error> {
        use crate::format::exact_rational;
        for (what, x) in [
            ("alpha", &rates.alpha),
            ("beta", &rates.beta),
            ("p", &rates.p),
        ] {
            if *x <= 0 || *x > 1 {
                return Err(Error::out_of_range(what, exact_rational(x), "(0, 1]"));
            }
        }
        self.ring_rule().check_exact_p(&rates.p)
    }
}

impl core::fmt::Display for OpenRule {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.cli_name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "mpfr")]
    use crate::scalar::ratio as q;

    /// A room that supplies only the required items (kernel, step): what a new rule's
    /// room inherits before it adds any knowledge.
    struct Bare;

    impl OpenLaw for Bare {
        #[cfg(feature = "mpfr")]
        fn kernel(_l: u32, _config: u32, _rates: &OpenRates) -> Vec<Transition> {
            Vec::new()
        }
        fn step<R: Rng + ?Sized>(_chain: &mut OpenChain, _coins: &OpenCoins, _rng: &mut R) -> u64 {
            0
        }
    }

    #[test]
    fn a_room_without_open_knowledge_claims_no_phase_no_limit_and_no_closed_form() {
        // The trait's documented defaults: no limit law (every condition and phase value
        // `None`, so `classify` and `limit` answer `None` rather than a phase), no
        // finite-L closed form, profile or enclosure ("the default `None` never decides
        // wrongly"), one kernel application per step and at most one exit per step.
        const { assert!(!Bare::HAS_LIMIT) };
        assert_eq!(Bare::check_open(7), Ok(()));
        let p = 0.75f64;
        assert_eq!(Bare::critical_rate(&p), None);
        assert_eq!(Bare::critical_exit_rate(&p), None);
        assert_eq!(Bare::entry_limited(&0.25, &p), None);
        assert_eq!(Bare::exit_limited(&0.25, &p), None);
        assert!(Bare::low_density(&0.25, &p).is_none());
        assert!(Bare::high_density(&0.25, &p).is_none());
        assert!(Bare::maximal_current(&p).is_none());
        assert_eq!(classify::<Bare, f64>(&0.25, &0.5, &p), None);
        assert_eq!(limit::<Bare, f64>(&0.25, &0.5, &p), None);
        for phase in [
            Phase::LowDensity,
            Phase::HighDensity,
            Phase::MaximalCurrent,
            Phase::Coexistence,
        ] {
            assert_eq!(limit_in::<Bare, f64>(phase, &0.25, &0.25, &p), None);
        }
        assert_eq!(Bare::kernel_per_step(5), 1);
        assert_eq!(Bare::max_exits_per_step(5), 1);
        assert_eq!(
            (
                Bare::PROFILE_MAX_L,
                Bare::CLOSED_FORM_MAX_L,
                Bare::ENCLOSURE_MAX_L
            ),
            (0, 0, 0)
        );
        #[cfg(feature = "mpfr")]
        {
            let rates = OpenRates {
                alpha: Rational::from((1, 3)),
                beta: Rational::from((1, 2)),
                p: Rational::from((3, 4)),
            };
            assert_eq!(Bare::closed_form_current(3, &rates), None);
            assert_eq!(Bare::closed_form_profile(3, &rates), None);
            assert_eq!(Bare::current_enclosure(3, &rates, 64), None);
        }
    }

    #[test]
    fn phases_and_rules_print_their_cli_names() {
        // `open phase` prints the phase's CLI name (Phase::cli_name's doc); Display is the
        // same name, and the four are distinct.
        let phases = [
            (Phase::LowDensity, "low-density"),
            (Phase::HighDensity, "high-density"),
            (Phase::MaximalCurrent, "maximal-current"),
            (Phase::Coexistence, "coexistence"),
        ];
        for (phase, name) in phases {
            assert_eq!(phase.cli_name(), name);
            assert_eq!(phase.to_string(), name);
        }
        for &rule in OpenRule::ALL {
            assert_eq!(rule.to_string(), rule.cli_name());
            assert_eq!(OpenRule::from_name(rule.cli_name()), Ok(rule));
        }
        // The literal site sweeps are the ordered rules (OpenRule::from_name's doc).
        assert_eq!(
            OpenRule::from_name("backward-sweep"),
            Ok(OpenRule::BackwardOrdered)
        );
        assert_eq!(
            OpenRule::from_name("forward-sweep"),
            Ok(OpenRule::ForwardOrdered)
        );
        let err = OpenRule::from_name("shuffled").unwrap_err().to_string();
        assert!(err.contains("shuffled"), "{err}");
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn the_exit_critical_rate_is_the_entry_one_and_bounds_the_high_density_phase() {
        // DESIGN.md 2.8: beta_c(p) = alpha_c(p) for every rule (the particle-hole mirror),
        // alpha_c = p/2 for random-sequential and 1 - sqrt(1 - p) for the others; at
        // p = 3/4 by hand: 3/8 and 1 - sqrt(1/4) = 1/2 (both exact in f64); rule-184
        // (p = 1): 1 - sqrt(0) = 1.
        for &rule in OpenRule::ALL {
            let p = if rule == OpenRule::Rule184 { 1.0 } else { 0.75 };
            let want = match rule {
                OpenRule::RandomSequential => 0.375,
                OpenRule::Rule184 => 1.0,
                _ => 0.5,
            };
            assert_eq!(rule.critical_rate(&p), Some(want), "{rule}");
            assert_eq!(rule.critical_exit_rate(&p), Some(want), "{rule}");
        }
        // The HD phase ends exactly at beta_c (exact rationals decide it): at alpha = 1,
        // beta just below beta_c is high density, beta = beta_c maximal current.
        for (rule, bc) in [
            (OpenRule::RandomSequential, q(3, 8)),
            (OpenRule::Parallel, q(1, 2)),
            (OpenRule::BackwardOrdered, q(1, 2)),
            (OpenRule::SublatticeParallel, q(1, 2)),
        ] {
            let (one, p) = (q(1, 1), q(3, 4));
            let below = bc.clone() - &q(1, 100);
            assert_eq!(
                rule.phase(&one, &below, &p),
                Some(Phase::HighDensity),
                "{rule}"
            );
            assert_eq!(
                rule.phase(&one, &bc, &p),
                Some(Phase::MaximalCurrent),
                "{rule}"
            );
        }
    }

    #[cfg(feature = "mpfr")]
    #[test]
    fn coexistence_carries_both_densities_and_their_mean_as_the_bulk() {
        // backward-ordered, alpha = beta = 1/5 < alpha_c = 1/2 at p = 3/4 (the room's
        // formulas, src/models/backward_ordered/open.rs, by hand): J = alpha (p - alpha) /
        // (p (1 - alpha)) = 11/60; rho_LD = alpha/p = 4/15 (holes 11/15); rho_HD =
        // (p - beta)/(p (1 - beta)) = 11/12 (holes beta (1-p)/(p (1 - beta)) = 1/12). The
        // delocalised wall averages them: rho = (4/15 + 11/12)/2 = 71/120, holes
        // (11/15 + 1/12)/2 = 49/120. Not 1/2: this rule is not particle-hole symmetric.
        let (a, p) = (q(1, 5), q(3, 4));
        let lim = OpenRule::BackwardOrdered.limit(&a, &a, &p).unwrap();
        assert_eq!(lim.phase, Phase::Coexistence);
        assert_eq!(lim.current, q(11, 60));
        assert_eq!(lim.densities, (q(4, 15), q(11, 12)));
        assert_eq!(lim.bulk.r, q(71, 120));
        assert_eq!(lim.bulk.h, q(49, 120));
        // random-sequential (DESIGN.md 2.8), alpha = beta = 1/4, p = 3/4: J = alpha (1 -
        // alpha/p) = 1/6, rho_LD = alpha/p = 1/3, rho_HD = 1 - beta/p = 2/3, mean 1/2.
        let (a, p) = (q(1, 4), q(3, 4));
        let lim = OpenRule::RandomSequential.limit(&a, &a, &p).unwrap();
        assert_eq!(lim.phase, Phase::Coexistence);
        assert_eq!(lim.current, q(1, 6));
        assert_eq!(lim.densities, (q(1, 3), q(2, 3)));
        assert_eq!((lim.bulk.r, lim.bulk.h), (q(1, 2), q(1, 2)));
        // Outside coexistence both densities are the bulk: random-sequential LD at
        // alpha = 1/4, beta = 1/2, p = 3/4: rho = alpha/p = 1/3.
        let lim = OpenRule::RandomSequential
            .limit(&q(1, 4), &q(1, 2), &q(3, 4))
            .unwrap();
        assert_eq!(lim.phase, Phase::LowDensity);
        assert_eq!(lim.densities, (q(1, 3), q(1, 3)));
        assert_eq!(lim.bulk.h, q(2, 3));
    }

    #[test]
    fn rates_are_accepted_on_zero_one_closed_at_one_and_refused_naming_the_value() {
        // check_rates' doc: each of alpha, beta, p in (0, 1].
        let rule = OpenRule::Parallel;
        assert_eq!(rule.check_rates(1.0, 1.0, 1.0), Ok(()));
        assert_eq!(rule.check_rates(1e-300, 0.5, 0.75), Ok(()));
        for (a, b, p, name) in [
            (0.0, 0.5, 0.75, "alpha = 0"),
            (0.5, 1.0 + f64::EPSILON, 0.75, "beta = 1.0000000000000002"),
            (0.5, 0.5, -0.25, "p = -0.25"),
            (f64::NAN, 0.5, 0.75, "alpha = NaN"),
        ] {
            let err = rule.check_rates(a, b, p).unwrap_err().to_string();
            assert!(err.contains(name), "{err}");
        }
        #[cfg(feature = "mpfr")]
        {
            let r = |a: (i64, i64), b: (i64, i64), p: (i64, i64)| OpenRates {
                alpha: Rational::from(a),
                beta: Rational::from(b),
                p: Rational::from(p),
            };
            assert_eq!(rule.check_exact_rates(&r((1, 1), (1, 1), (1, 1))), Ok(()));
            assert_eq!(rule.check_exact_rates(&r((1, 3), (1, 2), (3, 4))), Ok(()));
            for (rates, name) in [
                (r((0, 1), (1, 2), (3, 4)), "alpha = 0"),
                (r((1, 3), (4, 3), (3, 4)), "beta = 4/3"),
                (r((1, 3), (1, 2), (-1, 3)), "p = -1/3"),
            ] {
                let err = rule.check_exact_rates(&rates).unwrap_err().to_string();
                assert!(err.contains(name), "{err}");
            }
        }
    }
}
