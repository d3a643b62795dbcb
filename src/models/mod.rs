//! The update rules, one module ("room") each, and their registry [`Model`].
//!
//! Each rule module holds everything the crate knows about that rule. This file only
//! lists them and dispatches. Conventions: `r = rho_ca`, `h = 1 - r` (computed stably by
//! [`Density`]), `p` the hop probability; flows are per time step of the rule's own kind
//! (DESIGN.md section 2.3).

use crate::density::Density;
use crate::error::Error;
use crate::kernel::Transition;
use crate::lattice::{Coin, Ring};
use crate::scalar::{Coins, ExactProb, Real, Weight};
use crate::series::FiniteFlow;
use rand::Rng;
#[cfg(feature = "mpfr")]
use rug::Rational;

pub mod backward_ordered;
pub mod backward_sweep;
pub mod backward_sweep_random;
pub mod forward_ordered;
pub mod forward_sweep;
pub mod forward_sweep_random;
pub mod nasch;
pub mod open_law;
pub mod parallel;
pub mod random_sequential;
pub mod random_start_sweep;
pub mod rule_184;
pub mod shuffled;
pub mod sublattice_parallel;

/// The flow maximum of a rule in the thermodynamic limit.
#[derive(Clone, Debug)]
pub struct Maximum<T> {
    /// Where: `r*` and `1 - r*`.
    pub at: Density<T>,
    /// `J(r*)`, or the supremum when it is not attained.
    pub flow: T,
    /// `false` when the supremum is only approached (ordered rules at p = 1).
    pub attained: bool,
}

/// The thermodynamic-limit flow-density law of an update rule.
///
/// `flow` and `velocity` are called by [`Model`] only for `0 < r < 1` (flow) and
/// `r < 1` (velocity): the endpoints are handled once, in [`Model::flow`] and
/// [`Model::velocity`].
pub trait LimitLaw {
    /// `false` when the law is defined at one `p` only and ignores it (rule-184: `p = 1`).
    const TAKES_P: bool;
    /// `J(r)`, in the numerically stable form.
    fn flow<T: Real>(d: &Density<T>, p: &T) -> T;
    /// `v(r) = J(r) / r`, written without the division (so that `r -> 0` gives the limit).
    fn velocity<T: Real>(d: &Density<T>, p: &T) -> T;
    /// `(J(r), v(r))` together, each formed operation for operation as by
    /// [`LimitLaw::flow`] and [`LimitLaw::velocity`] (so bit for bit the same in every
    /// `T`); a rule whose two forms share a denominator forms it once (the proved tables
    /// evaluate a row's columns together).
    fn flow_and_velocity<T: Real>(d: &Density<T>, p: &T) -> (T, T) {
        (Self::flow(d, p), Self::velocity(d, p))
    }
    /// The textbook form of `J(r)`, for the precision benchmarks only.
    fn flow_naive<T: Real>(r: &T, p: &T) -> T;
    /// The closed-form maximum (DESIGN.md section 2.5).
    fn maximum<T: Real>(p: &T) -> Maximum<T>;
    /// The densities `r` in `[0, 1]` where `J` jumps at this `p`: where its value differs
    /// from its limit (DESIGN.md 2.3, "Endpoints"; only the ordered rules at `p = 1`).
    /// The velocity jumps at the same points except `r = 0`, where it is the limit.
    fn jumps(p: f64) -> Vec<f64>;
}

macro_rules! registry {
    ($($variant:ident => $module:ident :: $rule:ident, $name:literal;)*) => {
        /// The update rules with an exact thermodynamic-limit flow.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[non_exhaustive]
        pub enum Model {
            $(
                #[doc = concat!("`", $name, "`: see [`", stringify!($module), "`].")]
                $variant,
            )*
        }

        impl Model {
            /// Every model, in the CLI's order.
            pub const ALL: &'static [Model] = &[$(Model::$variant),*];

            /// The CLI name.
            pub fn cli_name(self) -> &'static str {
                match self { $(Model::$variant => $name,)* }
            }

            fn dispatch_flow<T: Real>(self, d: &Density<T>, p: &T) -> T {
                match self { $(Model::$variant => $module::$rule::flow(d, p),)* }
            }
            fn dispatch_velocity<T: Real>(self, d: &Density<T>, p: &T) -> T {
                match self { $(Model::$variant => $module::$rule::velocity(d, p),)* }
            }
            fn dispatch_flow_and_velocity<T: Real>(self, d: &Density<T>, p: &T) -> (T, T) {
                match self { $(Model::$variant => $module::$rule::flow_and_velocity(d, p),)* }
            }
            /// The textbook form of `J(r)` (benchmarks only: it cancels badly).
            pub fn flow_naive<T: Real>(self, r: &T, p: &T) -> T {
                match self { $(Model::$variant => $module::$rule::flow_naive(r, p),)* }
            }
            /// The closed-form maximum of `J` over `r` (DESIGN.md section 2.5).
            pub fn maximum<T: Real>(self, p: &T) -> Maximum<T> {
                match self { $(Model::$variant => $module::$rule::maximum(p),)* }
            }
            /// [`LimitLaw::TAKES_P`].
            pub fn takes_p(self) -> bool {
                match self { $(Model::$variant => <$module::$rule as LimitLaw>::TAKES_P,)* }
            }
            /// The finite-ring rule of this model (same room, same CLI name).
            pub fn ring_rule(self) -> RingRule {
                match self { $(Model::$variant => RingRule::$variant,)* }
            }
            /// The densities `r` where `J` jumps at `p` ([`LimitLaw::jumps`]).
            pub fn jumps(self, p: f64) -> Vec<f64> {
                match self { $(Model::$variant => $module::$rule::jumps(p),)* }
            }
        }
    };
}

registry! {
    RandomSequential => random_sequential::RandomSequential, "random-sequential";
    Parallel => parallel::Parallel, "parallel";
    Rule184 => rule_184::Rule184, "rule-184";
    BackwardOrdered => backward_ordered::BackwardOrdered, "backward-ordered";
    ForwardOrdered => forward_ordered::ForwardOrdered, "forward-ordered";
    SublatticeParallel => sublattice_parallel::SublatticeParallel, "sublattice-parallel";
}

/// Everything a rule knows about finite rings: its exact flow, its stationary measure,
/// its exact one-step kernel, its simulation step and its stationary sampler
/// (DESIGN.md section 2.4). Every method is called with `0 < N < L` unless it says
/// otherwise.
pub trait RingLaw {
    /// `true` when the rule needs an even number of cells (sublattice-parallel: its two
    /// sublattices of bonds).
    fn requires_even_l() -> bool;
    /// The rule's own condition on `p` beyond `0 < p <= 1` (rule-184: `p = 1`), decided
    /// on the exact input (`p_is_one`) and worded by the rule with `p` as the user gave
    /// it (`p_text`).
    ///
    /// # Errors
    /// [`Error::RuleCondition`] naming the value.
    fn check_p(p_is_one: bool, p_text: &dyn Fn() -> String) -> Result<(), Error>;
    /// The most hops one time step can make on a ring of `l` cells and `n` particles
    /// (`n <= l`); a replica flow lies in `[0, max_hops_per_step / L]`.
    fn max_hops_per_step(l: u64, n: u64) -> u64;
    /// `true` when, at this `p`, every step after the transient makes exactly `J L` hops
    /// (zero variance: certified by exact equality, DESIGN.md section 4).
    fn is_deterministic(p_is_one: bool) -> bool;
    /// The reference lattice's burn-in after its own start ([`RingLaw::sample`]): 0 after
    /// an exact stationary sample, otherwise enough steps to relax.
    fn burn_in(l: u64, n: u64) -> u64;
    /// The burn-in a simulator needs from a **uniform** random start (0 where the uniform
    /// measure is stationary).
    fn uniform_start_burn_in(l: u64, n: u64) -> u64;
    /// The exact flow `J(L, N, p)` as a closed form or series in the weight arithmetic
    /// `W` (exact rationals, or proved enclosures in pure Rust), written without
    /// subtraction (`1 - p` is `coins.q`); `None` when there is none (the solver then
    /// gives it on small rings).
    fn finite_flow<W: Weight>(l: u64, n: u64, coins: &Coins<W>) -> Option<FiniteFlow<'static, W>>;
    /// The unnormalised stationary weight of a configuration of a small ring, when the
    /// measure is known in closed form.
    #[cfg(feature = "mpfr")]
    fn stationary_weight(l: u32, config: u32, p: &Rational) -> Option<Rational>;
    /// The exact one-step kernel from `config` (bit `i` = cell `i`), `l <= 30`, in the
    /// weight arithmetic `W` (sums and products of `coins.p`, `coins.q` and `1/k`).
    fn kernel<W: Weight>(l: u32, config: u32, coins: &Coins<W>) -> Vec<Transition<W>>;
    /// How many kernel applications make one time step: 1, except random-sequential,
    /// whose kernel is one elementary update (`L` per step; same stationary measure).
    fn kernel_per_step(_l: u32) -> u32 {
        1
    }
    /// The bytes the reference lattice holds for a ring of `l` cells and `n` particles:
    /// one byte per cell ([`Ring::cells`]); a rule that keeps more state says so.
    fn lattice_bytes(l: u64, _n: u64) -> u64 {
        l
    }
    /// The asymptotic variance rate of the hop count per time step from stationarity,
    /// `lim Var(S_T) / T`, in closed form, given the exact flow per cell `flow`; `None`
    /// when the rule knows none (the variance test then needs the exact kernel). Optional
    /// knowledge: the default `None` makes callers skip a check, never decide wrongly.
    fn hop_variance_rate(_l: u64, _n: u64, _p: f64, _flow: f64) -> Option<f64> {
        None
    }
    /// The expected flow per cell of the first step from a **uniform** random start, in
    /// closed form; `None` when the rule knows none (the burn-in advice then bounds a
    /// transient's excess by the physical range). Optional knowledge, as above.
    fn uniform_start_first_step_flow(_l: u64, _n: u64, _p: f64) -> Option<f64> {
        None
    }
    /// One time step of the reference lattice; returns the hops made.
    fn step<R: Rng + ?Sized>(ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64;
    /// Fills `ring` with `n` particles drawn from the exact stationary measure and
    /// returns `true`; a rule without an exact sampler places them uniformly and returns
    /// `false` (the caller then needs [`RingLaw::burn_in`]).
    fn sample<R: Rng + ?Sized>(ring: &mut Ring, n: usize, p: f64, rng: &mut R) -> bool;
}

macro_rules! ring_registry {
    ($($variant:ident => $module:ident :: $rule:ident, $name:literal, $limit:expr;)*) => {
        /// Every update rule with finite-ring support: the six limit-law [`Model`]s, the
        /// literal site sweeps and shuffled (DESIGN.md sections 2.3, 2.4).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[non_exhaustive]
        pub enum RingRule {
            $(
                #[doc = concat!("`", $name, "`: see [`", stringify!($module), "`].")]
                $variant,
            )*
        }

        impl RingRule {
            /// Every rule, in the CLI's order.
            pub const ALL: &'static [RingRule] = &[$(RingRule::$variant),*];

            /// The CLI name.
            pub fn cli_name(self) -> &'static str {
                match self { $(RingRule::$variant => $name,)* }
            }

            /// The limit-law model with the same `L -> infinity` flow (the sweeps'
            /// limits are the cluster rules'); `None` for shuffled.
            pub fn limit_model(self) -> Option<Model> {
                match self { $(RingRule::$variant => $limit,)* }
            }

            /// [`RingLaw::requires_even_l`].
            pub fn requires_even_l(self) -> bool {
                match self { $(RingRule::$variant => $module::$rule::requires_even_l(),)* }
            }
            fn check_p_condition(self, p_is_one: bool, p_text: &dyn Fn() -> String) -> Result<(), Error> {
                match self { $(RingRule::$variant => $module::$rule::check_p(p_is_one, p_text),)* }
            }
            /// [`RingLaw::max_hops_per_step`].
            ///
            /// # Errors
            /// [`Error::BadRing`] unless `1 <= L` and `N <= L`.
            pub fn max_hops_per_step(self, l: u64, n: u64) -> Result<u64, Error> {
                crate::lattice::check_ring_size(l, n)?;
                Ok(match self { $(RingRule::$variant => $module::$rule::max_hops_per_step(l, n),)* })
            }
            /// [`RingLaw::is_deterministic`].
            pub fn is_deterministic(self, p_is_one: bool) -> bool {
                match self { $(RingRule::$variant => $module::$rule::is_deterministic(p_is_one),)* }
            }
            /// [`RingLaw::burn_in`].
            ///
            /// # Errors
            /// [`Error::BadRing`] unless `1 <= L` and `N <= L`.
            pub fn burn_in(self, l: u64, n: u64) -> Result<u64, Error> {
                crate::lattice::check_ring_size(l, n)?;
                Ok(match self { $(RingRule::$variant => $module::$rule::burn_in(l, n),)* })
            }
            /// [`RingLaw::uniform_start_burn_in`].
            ///
            /// # Errors
            /// [`Error::BadRing`] unless `1 <= L` and `N <= L`.
            pub fn uniform_start_burn_in(self, l: u64, n: u64) -> Result<u64, Error> {
                crate::lattice::check_ring_size(l, n)?;
                Ok(match self { $(RingRule::$variant => $module::$rule::uniform_start_burn_in(l, n),)* })
            }
            /// [`RingLaw::finite_flow`] in the weight arithmetic `W`.
            pub fn finite_flow_in<W: Weight>(self, l: u64, n: u64, coins: &Coins<W>) -> Option<FiniteFlow<'static, W>> {
                match self { $(RingRule::$variant => $module::$rule::finite_flow(l, n, coins),)* }
            }
            /// [`RingLaw::finite_flow`], exactly (feature `mpfr`).
            #[cfg(feature = "mpfr")]
            pub fn finite_flow(self, l: u64, n: u64, p: &Rational) -> Option<FiniteFlow<'static, Rational>> {
                self.finite_flow_in(l, n, &Coins::exact(p))
            }
            /// [`RingLaw::stationary_weight`].
            #[cfg(feature = "mpfr")]
            pub fn stationary_weight(self, l: u32, config: u32, p: &Rational) -> Option<Rational> {
                match self { $(RingRule::$variant => $module::$rule::stationary_weight(l, config, p),)* }
            }
            /// [`RingLaw::kernel`] in the weight arithmetic `W`.
            pub fn kernel_in<W: Weight>(self, l: u32, config: u32, coins: &Coins<W>) -> Vec<Transition<W>> {
                match self { $(RingRule::$variant => $module::$rule::kernel(l, config, coins),)* }
            }
            /// [`RingLaw::kernel`], exactly (feature `mpfr`).
            #[cfg(feature = "mpfr")]
            pub fn kernel(self, l: u32, config: u32, p: &Rational) -> Vec<Transition<Rational>> {
                self.kernel_in(l, config, &Coins::exact(p))
            }
            /// [`RingLaw::kernel_per_step`].
            pub fn kernel_per_step(self, l: u32) -> u32 {
                match self { $(RingRule::$variant => $module::$rule::kernel_per_step(l),)* }
            }
            /// [`RingLaw::lattice_bytes`].
            pub fn lattice_bytes(self, l: u64, n: u64) -> u64 {
                match self { $(RingRule::$variant => $module::$rule::lattice_bytes(l, n),)* }
            }
            /// [`RingLaw::hop_variance_rate`] (`0 < n < l`).
            pub fn hop_variance_rate(self, l: u64, n: u64, p: f64, flow: f64) -> Option<f64> {
                match self { $(RingRule::$variant => $module::$rule::hop_variance_rate(l, n, p, flow),)* }
            }
            /// [`RingLaw::uniform_start_first_step_flow`] (`0 < n < l`).
            pub fn uniform_start_first_step_flow(self, l: u64, n: u64, p: f64) -> Option<f64> {
                match self { $(RingRule::$variant => $module::$rule::uniform_start_first_step_flow(l, n, p),)* }
            }
            /// [`RingLaw::step`].
            pub fn step<R: Rng + ?Sized>(self, ring: &mut Ring, coin: &Coin, rng: &mut R) -> u64 {
                match self { $(RingRule::$variant => $module::$rule::step(ring, coin, rng),)* }
            }
            /// [`RingLaw::sample`].
            pub fn sample<R: Rng + ?Sized>(self, ring: &mut Ring, n: usize, p: f64, rng: &mut R) -> bool {
                match self { $(RingRule::$variant => $module::$rule::sample(ring, n, p, rng),)* }
            }
        }
    };
}

ring_registry! {
    RandomSequential => random_sequential::RandomSequential, "random-sequential", Some(Model::RandomSequential);
    Parallel => parallel::Parallel, "parallel", Some(Model::Parallel);
    Rule184 => rule_184::Rule184, "rule-184", Some(Model::Rule184);
    BackwardOrdered => backward_ordered::BackwardOrdered, "backward-ordered", Some(Model::BackwardOrdered);
    ForwardOrdered => forward_ordered::ForwardOrdered, "forward-ordered", Some(Model::ForwardOrdered);
    SublatticeParallel => sublattice_parallel::SublatticeParallel, "sublattice-parallel", Some(Model::SublatticeParallel);
    BackwardSweep => backward_sweep::BackwardSweep, "backward-sweep", Some(Model::BackwardOrdered);
    ForwardSweep => forward_sweep::ForwardSweep, "forward-sweep", Some(Model::ForwardOrdered);
    Shuffled => shuffled::Shuffled, "shuffled", None;
    BackwardSweepRandom => backward_sweep_random::BackwardSweepRandom, "backward-sweep-random", None;
    ForwardSweepRandom => forward_sweep_random::ForwardSweepRandom, "forward-sweep-random", None;
}

impl RingRule {
    /// Parses a CLI name.
    ///
    /// # Errors
    /// [`Error::Unknown`] naming the bad name and listing the good ones.
    pub fn from_name(name: &str) -> Result<RingRule, Error> {
        Error::find_by_name("model", RingRule::ALL, name, RingRule::cli_name)
    }

    /// The rule's own conditions on the ring beyond `1 <= L`, `N <= L`: an even `L` where
    /// [`RingLaw::requires_even_l`].
    ///
    /// # Errors
    /// [`Error::BadRing`] naming the value.
    pub fn check_ring(self, l: u64, _n: u64) -> Result<(), Error> {
        if self.requires_even_l() && l % 2 == 1 {
            return Err(Error::BadRing {
                reason: format!("{self} needs an even L; L = {l} was given"),
            });
        }
        Ok(())
    }

    /// Checks an exact `p` (a `rug::Rational` or a [`crate::scalar::SmallRational`]): in
    /// (0, 1], and the rule's own condition ([`RingLaw::check_p`]).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] or [`Error::RuleCondition`], naming the value exactly.
    pub fn check_exact_p<P: ExactProb + ?Sized>(self, p: &P) -> Result<(), Error> {
        if !p.in_unit_interval() {
            return Err(Error::out_of_range("p", p.text(), "(0, 1]"));
        }
        // The text is formatted only for an error message (as in `check_p`).
        self.check_p_condition(p.is_one(), &|| p.text())
    }

    /// Checks an `f64` `p`: in (0, 1], and the rule's own condition
    /// ([`RingLaw::check_p`]).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] or [`Error::RuleCondition`], naming `p`.
    pub fn check_p(self, p: f64) -> Result<(), Error> {
        if p.is_nan() || p <= 0.0 || p > 1.0 {
            return Err(Error::out_of_range("p", p, "(0, 1]"));
        }
        // The text is formatted only for an error message (formatting costs more than the
        // shipped formulas themselves).
        self.check_p_condition(p == 1.0, &|| p.to_string())
    }
}

impl From<Model> for RingRule {
    /// The finite-ring rule of a limit-law model ([`Model::ring_rule`]).
    fn from(m: Model) -> RingRule {
        m.ring_rule()
    }
}

impl core::fmt::Display for RingRule {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.cli_name())
    }
}

impl Model {
    /// Parses a CLI name.
    ///
    /// # Errors
    /// [`Error::Unknown`] naming the bad name and listing the good ones.
    pub fn from_name(name: &str) -> Result<Model, Error> {
        Error::find_by_name("model", Model::ALL, name, Model::cli_name)
    }

    /// `true` for the rules whose `J` is symmetric under `r <-> 1 - r`.
    pub fn is_particle_hole_symmetric(self) -> bool {
        !matches!(self, Model::BackwardOrdered | Model::ForwardOrdered)
    }

    /// The limit flow `J(r)` at the CA density `d`.
    ///
    /// # Formula
    /// The rule's stable form (see its module); `J = 0` at `r = 0` and at `r = 1`
    /// exactly, even where the limit `r -> 0` or `r -> 1` is not 0 (ordered rules at
    /// p = 1: DESIGN.md section 2.3, "Endpoints").
    pub fn flow<T: Real>(self, d: &Density<T>, p: &T) -> T {
        if d.r.is_exact_zero() || d.h.is_exact_zero() {
            return d.r.zero_like();
        }
        self.dispatch_flow(d, p)
    }

    /// The velocity `v = J / r` (hops per particle per time step).
    ///
    /// # Formula
    /// The rule's form without division by `r`; at `r = 0` the free-flow limit of
    /// `J / r` (`+inf` for forward-ordered at p = 1); `v = 0` at `r = 1`.
    pub fn velocity<T: Real>(self, d: &Density<T>, p: &T) -> T {
        if d.h.is_exact_zero() {
            return d.r.zero_like();
        }
        self.dispatch_velocity(d, p)
    }

    /// `(self.flow(d, p), self.velocity(d, p))`, the same values bit for bit, with a
    /// denominator the two share formed once ([`LimitLaw::flow_and_velocity`]).
    pub fn flow_and_velocity<T: Real>(self, d: &Density<T>, p: &T) -> (T, T) {
        // At an end, the guards of `flow` and `velocity` decide (written once, there).
        if d.r.is_exact_zero() || d.h.is_exact_zero() {
            return (self.flow(d, p), self.velocity(d, p));
        }
        self.dispatch_flow_and_velocity(d, p)
    }

    /// Checks `p` for this model: `0 < p <= 1` and the rule's own condition.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] or [`Error::RuleCondition`], naming `p`.
    pub fn check_p(self, p: f64) -> Result<(), Error> {
        self.ring_rule().check_p(p)
    }

    /// Checks an exact `p` for this model: `0 < p <= 1` and the rule's own condition.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] or [`Error::RuleCondition`], naming the value exactly.
    #[cfg(feature = "mpfr")]
    pub fn check_exact_p(self, p: &Rational) -> Result<(), Error> {
        self.ring_rule().check_exact_p(p)
    }
}

impl core::fmt::Display for Model {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.cli_name())
    }
}

/// The burn-in of a start far from stationarity: ten KPZ relaxation times,
/// `10 ceil(L^1.5)` steps (DESIGN.md 2.4 "Relaxation"), saturating.
pub(crate) fn kpz_burn_in(l: u64) -> u64 {
    let t = (l as f64).powf(1.5).ceil() * 10.0;
    if t >= u64::MAX as f64 {
        u64::MAX
    } else {
        t as u64
    }
}

/// `sqrt(1 - p)`, the quantity of every closed-form maximum.
pub(crate) fn s_of<T: Real>(p: &T) -> T {
    (p.one_like() - p).sqrt()
}
