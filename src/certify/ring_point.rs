//! Rings to certify at ([`RingPoint`]), the simulator interface ([`Simulator`],
//! [`Replica`], [`Budget`]) and [`certify`], which runs a simulator and certifies it
//! against the exact finite-ring flows: with feature `mpfr` the exact rationals, without
//! it (pure Rust, no GMP) their proved `f64` enclosures ([`crate::ring::pure`]), the
//! test made conservative with respect to the enclosure ([`Checkpoint::target_bound`]).

use super::*;
use crate::lattice::{replica_seed, Coin, Ring};
use crate::models::RingRule;
use crate::parse::{ExactInput, ExactNumber};
use crate::replica::run_replica;
use crate::scalar::{ExactProb, SmallRational};

/// A ring to certify at: rule, `L`, `N` and the exact `p`.
#[derive(Clone, Debug, PartialEq)]
pub struct RingPoint {
    /// The update rule.
    pub rule: RingRule,
    /// Cells.
    pub l: u64,
    /// Particles.
    pub n: u64,
    /// The hop probability, exactly (the simulator gets the nearest `f64`,
    /// [`RingPoint::p_f64`]): a `rug::Rational` with feature `mpfr`, a
    /// [`crate::scalar::SmallRational`] without ([`ExactNumber`]). Code that must build
    /// in both reads it through [`RingPoint::p_f64`] and [`RingPoint::p_text`].
    pub p: ExactNumber,
}

impl RingPoint {
    /// A checked ring point. `p` is exact in any form [`ExactInput`] takes: `(3, 4)`,
    /// `"0.75"`, `0.75_f64` (its exact binary value) or an [`ExactNumber`], so no `rug`
    /// is needed to name it.
    ///
    /// # Errors
    /// [`Error::Parse`] for a `p` that is not exact ([`ExactInput`]); [`Error::BadRing`]
    /// or [`Error::OutOfRange`] (`N > L`, `L = 0`, odd `L` for the sublattice rule, `p`
    /// outside (0, 1], rule-184 with `p != 1`), and `N = 0` or `N = L` (nothing moves:
    /// nothing to certify), and a `p` that rounds to 0 in `f64` (the simulator's coin).
    ///
    /// # Examples
    /// ```
    /// use asep_oracle::certify::RingPoint;
    /// use asep_oracle::RingRule;
    /// let a = RingPoint::new(RingRule::Parallel, 20, 6, (3, 4)).unwrap();
    /// assert_eq!(a, RingPoint::new(RingRule::Parallel, 20, 6, "0.75").unwrap());
    /// assert_eq!(a, RingPoint::new(RingRule::Parallel, 20, 6, 0.75).unwrap());
    /// assert!(RingPoint::new(RingRule::Parallel, 20, 6, "1.5").is_err());
    /// assert!(RingPoint::new(RingRule::Parallel, 20, 6, "1e-400").is_err());
    /// ```
    pub fn new(rule: RingRule, l: u64, n: u64, p: impl ExactInput) -> Result<RingPoint, Error> {
        let p = p.to_exact("p")?;
        let point = RingPoint { rule, l, n, p };
        point.validate()?;
        Ok(point)
    }

    /// The checks of [`RingPoint::new`], for a point built field by field: the ring
    /// ([`crate::ring::check`]), `0 < N < L`, and a `p` whose nearest `f64` (the
    /// simulator's coin) is positive ([`Coin::from_exact`]). [`certify`],
    /// [`replica_flows`] and the transition test call it before running anything.
    ///
    /// # Errors
    /// As [`RingPoint::new`].
    pub fn validate(&self) -> Result<(), Error> {
        let (l, n) = (self.l, self.n);
        crate::ring::check(self.rule, l, n, &self.p)?;
        if n == 0 || n == l {
            return Err(Error::BadRing {
                reason: format!("N = {n} on L = {l}: nothing moves, there is nothing to certify"),
            });
        }
        Coin::from_exact(&self.p)?;
        Ok(())
    }

    /// Every ring point of one `rule`, `L` and `p`: `N = 1 .. L - 1` (for a density
    /// sweep; `N = 0` and `N = L` move nothing).
    ///
    /// # Errors
    /// As [`RingPoint::new`].
    pub fn sweep(rule: RingRule, l: u64, p: impl ExactInput) -> Result<Vec<RingPoint>, Error> {
        let p = p.to_exact("p")?;
        // `&p`: a `rug::Rational` is not `Copy` (clippy's lint fires only for the pure
        // build's `Copy` number).
        #[allow(clippy::needless_borrows_for_generic_args)]
        (1..l).map(|n| RingPoint::new(rule, l, n, &p)).collect()
    }

    /// The ring points of one `rule`, `L` and `p` at the given densities: `N` the
    /// nearest integer to `rho L` (ties away from zero), in the order given, a repeated
    /// `N` kept once.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for a density outside (0, 1) or NaN, or one whose nearest
    /// `N` is 0 or `L` (naming it); as [`RingPoint::new`].
    pub fn at_densities(
        rule: RingRule,
        l: u64,
        p: impl ExactInput,
        densities: &[f64],
    ) -> Result<Vec<RingPoint>, Error> {
        let p = p.to_exact("p")?;
        let mut out: Vec<RingPoint> = Vec::with_capacity(densities.len());
        for &rho in densities {
            // One test covers the range and NaN: `rho L` (rounded once, monotone in rho) is
            // at most 0 for rho <= 0, at least L for rho >= 1, and NaN compares false; a
            // separate `0 < rho < 1` test before it could never decide alone
            // (docs/mutants.md).
            let n = (rho * l as f64).round();
            if !(n >= 1.0 && n < l as f64) {
                return Err(Error::out_of_range(
                    "density",
                    rho,
                    &format!("(0, 1) with 0 < round(rho L) < L = {l}"),
                ));
            }
            let n = n as u64;
            if !out.iter().any(|q| q.n == n) {
                #[allow(clippy::needless_borrows_for_generic_args)]
                out.push(RingPoint::new(rule, l, n, &p)?);
            }
        }
        Ok(out)
    }

    /// A label for reports: `parallel L=100 N=30 p=0.9`.
    pub fn label(&self) -> String {
        format!(
            "{} L={} N={} p={}",
            self.rule,
            self.l,
            self.n,
            self.p_text()
        )
    }

    /// `p` as the simulator gets it: the nearest `f64`.
    pub fn p_f64(&self) -> f64 {
        self.p.nearest_f64()
    }

    /// `p` exactly, as text (`0.75`, `1/3`).
    pub fn p_text(&self) -> String {
        self.p.text()
    }

    /// The exact finite-ring flow as an `f64` ([`RingPoint::target`]'s first value).
    ///
    /// # Errors
    /// As [`RingPoint::target`].
    pub fn exact_flow(&self) -> Result<f64, Error> {
        Ok(self.target()?.0)
    }

    /// The certification target `t` and a proved bound `b` on its distance to the exact
    /// finite-ring flow `J`, `|J - t| <= b`:
    /// - feature `mpfr`: `t` the `f64` nearest to `J` ([`crate::ring::flow`]: the rule's
    ///   closed form, or the exact small-ring solver), `b = 0` (the half-ulp rounding is
    ///   not counted, as for every exact target);
    /// - without it: the midpoint of the proved enclosure of `J`
    ///   ([`crate::ring::pure::flow_enclosure`]: the same closed forms, series and
    ///   kernels in outward-rounded `f64`) and its half-width, refused beyond
    ///   [`crate::ring::pure::PURE_MAX_RELATIVE_WIDTH`] (`1e-9` relative; measured widths
    ///   are below `1e-11`).
    ///
    /// # Errors
    /// [`Error::Unsupported`] for a rule without a closed form beyond
    /// [`crate::ring::SOLVED_MAX_L`], or (pure) an enclosure wider than the limit.
    pub fn target(&self) -> Result<(f64, f64), Error> {
        #[cfg(feature = "mpfr")]
        {
            Ok((
                crate::ring::flow(self.rule, self.l, self.n, &self.p)?.nearest_f64()?,
                0.0,
            ))
        }
        #[cfg(not(feature = "mpfr"))]
        {
            let e = crate::ring::pure::flow_enclosure(self.rule, self.l, self.n, &self.p)?;
            pure_target(&e, &self.label())
        }
    }

    /// A checkpoint of this ring with measured replica flows.
    ///
    /// # Errors
    /// As [`RingPoint::validate`] and [`RingPoint::exact_flow`].
    pub fn checkpoint(&self, replicas: Vec<f64>) -> Result<Checkpoint, Error> {
        self.validate()?;
        let (target, bound) = self.target()?;
        let mut c = Checkpoint::student_t(
            self.label(),
            target,
            (
                0.0,
                self.rule.max_hops_per_step(self.l, self.n)? as f64 / self.l as f64,
            ),
            replicas,
            self.l as f64 / self.n as f64,
            "the counted steps T are not known (give them to compute the exact variance)",
        );
        c.target_bound = bound;
        if self.rule.is_deterministic(self.p.is_one()) {
            c.method = Method::ExactEquality;
        }
        Ok(c)
    }

    /// A checkpoint of replicas that each counted `steps` time steps: as
    /// [`RingPoint::checkpoint`], plus the one-hop resolution `1 / (L T)`, the exact
    /// variance of a replica flow for the variance test ([`RingPoint::hop_variance`]) and
    /// the burn-in advice of the rule.
    ///
    /// # Errors
    /// As [`RingPoint::exact_flow`]; [`Error::OutOfRange`] for `steps = 0`.
    pub fn checkpoint_of_run(&self, replicas: Vec<f64>, steps: u64) -> Result<Checkpoint, Error> {
        if steps == 0 {
            return Err(Error::out_of_range("steps", 0, "[1, inf)"));
        }
        let mut c = self.checkpoint(replicas)?;
        c.resolution = Some(1.0 / (self.l as f64 * steps as f64));
        c.steps = Some(steps);
        if c.method == Method::StudentT {
            c.variance = self.hop_variance(steps, c.target)?;
        } else {
            c.variance = VarianceReference::Skipped("deterministic rule".into());
        }
        let burn = self.rule.uniform_start_burn_in(self.l, self.n)?;
        if burn > 0 {
            // The flow of a uniform start's first step, where the rule knows it
            // ([`RingRule::uniform_start_first_step_flow`]), bounds the transient's excess
            // and gives its sign; otherwise the physical range is used (a looser bound,
            // either sign).
            let scale = burn as f64 * self.l as f64;
            let excess_hops =
                match self
                    .rule
                    .uniform_start_first_step_flow(self.l, self.n, self.p_f64())
                {
                    Some(first) => {
                        let d = first - c.target;
                        (scale * d.min(0.0), scale * d.max(0.0))
                    }
                    None => (-scale * c.target, scale * (c.range.1 - c.target)),
                };
            c.burn_in_advice = Some(BurnInAdvice {
                steps: burn,
                excess_hops,
            });
        }
        Ok(c)
    }

    /// `true` when [`RingPoint::hop_variance`] has an exact reference for runs of `steps`
    /// steps at this size (the exact kernel, or the rule's closed-form rate for long
    /// runs), whatever it then decides (a chain with several closed classes, or hop counts
    /// with too few values, are skipped there); `false` when none is known, where
    /// [`certify`] compares the spread with reference-lattice replicas instead.
    pub fn exact_variance_known(&self, steps: u64) -> bool {
        let (l, n) = (self.l, self.n);
        let kernel = exact_kernel_size(l);
        let rate = self
            .rule
            .hop_variance_rate(l, n, self.p_f64(), 0.5)
            .is_some()
            && steps as f64 >= 10.0 * (l as f64).powf(1.5);
        kernel || rate
    }

    /// The spread reference of a point without an exact variance: `replicas` replicas of
    /// the reference lattice of `steps` counted steps each (its own exact sampler or
    /// burn-in, seeds `replica_seed(master_seed ^ REFERENCE_SALT, i)`, on all cores),
    /// compared with the simulator's by Brown-Forsythe
    /// ([`VarianceReference::ReferenceSample`]). Costs `replicas (steps + burn-in) L`
    /// cell updates.
    ///
    /// # Errors
    /// As [`replica_flows_parallel`].
    pub fn reference_spread(
        &self,
        replicas: usize,
        steps: u64,
        master_seed: u64,
    ) -> Result<VarianceReference, Error> {
        let budget = Budget {
            replicas,
            steps,
            burn_in: None,
            max_bias: DEFAULT_MAX_BIAS,
        };
        let reference = replica_flows_parallel(
            &ReferenceLattice,
            self,
            &budget,
            master_seed ^ REFERENCE_SALT,
        )?;
        Ok(VarianceReference::ReferenceSample {
            source: format!("{replicas} reference-lattice replicas of {steps} steps"),
            replicas: reference,
        })
    }

    /// The reference variance of one replica flow `J_r = S_T / (L T)` over `steps`
    /// counted steps from the stationary state, for the variance test:
    /// - rings of `L <= 12` cells ([`crate::ring::pure::MAX_L`], the exact solver's size:
    ///   at most `C(12, 6) = 924` configurations): exact, from the rule's
    ///   kernel by [`crate::markov::additive_functional`] (finite `T`; random-sequential
    ///   as `L T` elementary updates), with the excess kurtosis `T c_4 / Var(S_T)^2` from
    ///   the exact fourth-cumulant rate `c_4`;
    /// - random-sequential rings beyond that: Derrida-Evans-Mukamel's rate (DESIGN.md 2.6,
    ///   [`dem_variance_rate`]) times `T`, only for long runs `T >= 10 L^{3/2}` (the rate
    ///   is asymptotic), with the normal approximation (kurtosis 0);
    /// - otherwise no test ([`VarianceReference::Skipped`], with the reason).
    ///
    /// Also skipped: hop counts of variance below [`MIN_HOP_VARIANCE`], and chains with
    /// several closed classes.
    ///
    /// # Errors
    /// [`Error::Unsupported`] when the exact stationary law is not found.
    pub fn hop_variance(&self, steps: u64, exact_flow: f64) -> Result<VarianceReference, Error> {
        let (l, n) = (self.l, self.n);
        let per_step = self.rule.kernel_per_step(l.min(30) as u32) as u64;
        let cells_steps = l as f64 * steps as f64;
        let (hop_var, kurt, source) = if exact_kernel_size(l) {
            match exact_hop_cumulants(self.rule, l as u32, n as u32, &self.p, steps * per_step)? {
                Some((var, c4)) => (
                    var,
                    (steps * per_step) as f64 * c4 / (var * var),
                    format!("{KERNEL_SOURCE}, T = {steps}"),
                ),
                None => {
                    return Ok(VarianceReference::Skipped(
                        "the chain has several closed classes (the variance depends on the start)"
                            .into(),
                    ))
                }
            }
        } else if let Some(rate) = self.rule.hop_variance_rate(l, n, self.p_f64(), exact_flow) {
            let relax = 10.0 * (l as f64).powf(1.5);
            if (steps as f64) < relax {
                return Ok(VarianceReference::Skipped(format!(
                    "T = {steps} < 10 L^1.5 = {relax:.0}: the closed-form variance rate holds only for longer runs"
                )));
            }
            (
                rate * steps as f64,
                0.0,
                "closed-form variance rate (Derrida-Evans-Mukamel for random-sequential), normal approximation (T >= 10 L^1.5)".to_string(),
            )
        } else {
            return Ok(VarianceReference::Skipped(format!(
                "no exact variance for {} at L = {l} (the exact kernel takes L <= 12 cells, at most C(12, 6) = 924 states; a closed form exists for random-sequential only)",
                self.rule
            )));
        };
        Ok(hop_variance_reference(hop_var, kurt, cells_steps, source))
    }
}

/// The pure-Rust target of [`RingPoint::target`] from the proved enclosure `e` of the
/// exact flow of the point `label`: its midpoint `t` and `b` at least the distance from
/// `t` to either end (so `|J - t| <= b`); refused beyond
/// [`crate::ring::pure::PURE_MAX_RELATIVE_WIDTH`].
#[cfg(not(feature = "mpfr"))]
fn pure_target(e: &crate::scalar::Enclosure, label: &str) -> Result<(f64, f64), Error> {
    if e.relative_width() > crate::ring::pure::PURE_MAX_RELATIVE_WIDTH {
        return Err(Error::Unsupported {
            reason: format!(
                "{label}: the pure-Rust enclosure {e} of the exact flow is wider than {:e} relative (enable feature mpfr for the exact value)",
                crate::ring::pure::PURE_MAX_RELATIVE_WIDTH
            ),
        });
    }
    let t = e.mid();
    let b = (e.hi() - t).max(t - e.lo()).next_up();
    Ok((t, b))
}

/// Where the kernel-based variance comes from, for the report.
#[cfg(feature = "mpfr")]
const KERNEL_SOURCE: &str = "exact kernel";
/// Where the kernel-based variance comes from, for the report.
#[cfg(not(feature = "mpfr"))]
const KERNEL_SOURCE: &str = "kernel in proved f64 enclosures (pure Rust)";

/// The variance reference of a replica flow `S_T / (L T)` from the hop count's exact
/// variance and excess kurtosis (`cells_steps = L T`); skipped, with the reason, below
/// [`MIN_HOP_VARIANCE`].
pub(crate) fn hop_variance_reference(
    hop_var: f64,
    excess_kurtosis: f64,
    cells_steps: f64,
    source: String,
) -> VarianceReference {
    if hop_var < MIN_HOP_VARIANCE {
        return VarianceReference::Skipped(format!(
            "the hop count's exact variance {hop_var:.3} is below {MIN_HOP_VARIANCE} (too few distinct values for a chi-square level)"
        ));
    }
    VarianceReference::Exact {
        variance: hop_var / (cells_steps * cells_steps),
        excess_kurtosis,
        source,
    }
}

/// Whether the exact kernel's variance is computed for a ring of `l` cells: `L <= 12`
/// ([`crate::ring::pure::MAX_L`], the exact solver's limit). Every ring of that size has at
/// most `C(12, 6) = 924` configurations, so no separate count of the states is needed (a
/// former `C(L, N) <= 924` test beside it could never fail: docs/mutants.md).
fn exact_kernel_size(l: u64) -> bool {
    l <= u64::from(crate::ring::pure::MAX_L)
}

// The state bound of `exact_kernel_size` holds only up to L = 12 (C(14, 7) = 3432): a
// larger `MAX_L` needs the count of the states back.
const _: () = assert!(crate::ring::pure::MAX_L <= 12);

/// `Var(S_T)` and the fourth-cumulant rate of the hop count over `kernel_steps`
/// applications of the rule's kernel from stationarity, or `None` for a chain with
/// several closed classes: without feature `mpfr`, from the kernel in proved enclosures
/// and the verified stationary law ([`crate::markov::stationary_enclosure`]), both taken
/// to `f64` at their midpoints for the cumulants (as the exact path takes its exact
/// values to `f64`).
#[cfg(not(feature = "mpfr"))]
fn exact_hop_cumulants(
    rule: RingRule,
    l: u32,
    n: u32,
    p: &ExactNumber,
    kernel_steps: u64,
) -> Result<Option<(f64, f64)>, Error> {
    use crate::markov::{additive_functional, closed_classes, stationary_enclosure, RewardRow};
    let ch = crate::ring::pure::chain(rule, l, n, p)?;
    let classes = closed_classes(&ch.rows);
    if classes.len() != 1 {
        return Ok(None);
    }
    let class = &classes[0];
    let pi = stationary_enclosure(&ch.rows, class)?;
    let mut local = vec![usize::MAX; ch.states.len()];
    for (k, &i) in class.iter().enumerate() {
        local[i] = k;
    }
    let rows: Vec<RewardRow<f64>> = class
        .iter()
        .map(|&i| {
            ch.hop_rows[i]
                .iter()
                .map(|(j, h, q)| (local[*j], f64::from(*h), q.mid()))
                .collect()
        })
        .collect();
    let pi: Vec<f64> = pi.iter().map(|q| q.mid()).collect();
    let af = additive_functional(&rows, &pi, kernel_steps)?;
    Ok(Some((af.variance, af.fourth_cumulant_rate)))
}

#[cfg(feature = "mpfr")]
/// `Var(S_T)` and the fourth-cumulant rate of the hop count over `kernel_steps`
/// applications of the rule's exact kernel from stationarity, or `None` for a chain
/// with several closed classes.
fn exact_hop_cumulants(
    rule: RingRule,
    l: u32,
    n: u32,
    p: &rug::Rational,
    kernel_steps: u64,
) -> Result<Option<(f64, f64)>, Error> {
    use crate::markov::{additive_functional, closed_classes, stationary, RewardRow, Row};
    use rug::Rational;
    let states = crate::ring::configurations(l, n)?;
    let mut index = vec![usize::MAX; 1 << l];
    for (i, &c) in states.iter().enumerate() {
        index[c as usize] = i;
    }
    let mut plain: Vec<Row> = Vec::with_capacity(states.len());
    let mut rewards: Vec<Vec<(usize, u32, Rational)>> = Vec::with_capacity(states.len());
    for &c in &states {
        let mut row: Vec<(usize, Rational)> = Vec::new();
        let mut rrow = Vec::new();
        for t in rule.kernel(l, c, p) {
            let j = index[t.next as usize];
            match row.iter_mut().find(|(k, _)| *k == j) {
                Some((_, q)) => *q += &t.prob,
                None => row.push((j, t.prob.clone())),
            }
            rrow.push((j, t.hops, t.prob));
        }
        row.sort_by_key(|(j, _)| *j);
        plain.push(row);
        rewards.push(rrow);
    }
    let classes = closed_classes(&plain);
    if classes.len() != 1 {
        return Ok(None);
    }
    let class = &classes[0];
    let pi = stationary(&plain, class)?;
    let mut local = vec![usize::MAX; states.len()];
    for (k, &i) in class.iter().enumerate() {
        local[i] = k;
    }
    let rows: Vec<RewardRow<f64>> = class
        .iter()
        .map(|&i| {
            rewards[i]
                .iter()
                .map(|(j, h, q)| (local[*j], *h as f64, q.to_f64()))
                .collect()
        })
        .collect();
    let pi: Vec<f64> = pi.iter().map(|q| q.to_f64()).collect();
    let af = additive_functional(&rows, &pi, kernel_steps)?;
    Ok(Some((af.variance, af.fourth_cumulant_rate)))
}

/// Derrida-Evans-Mukamel's variance rate of random-sequential update
/// ([`crate::models::random_sequential::dem_variance_rate`], re-exported here where the
/// variance test uses it).
pub use crate::models::random_sequential::dem_variance_rate;

/// How much simulation a certification runs per checkpoint, and the power it must have.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Independent replicas (at least [`MIN_REPLICAS`]).
    pub replicas: usize,
    /// Counted time steps per replica.
    pub steps: u64,
    /// Uncounted steps before them; `None` for the rule's default
    /// ([`RingRule::burn_in`] for the reference lattice; a simulator
    /// that does not start from the exact stationary measure must ask for a burn-in
    /// of many `L^1.5` steps, DESIGN.md 2.4 "Relaxation").
    pub burn_in: Option<u64>,
    /// The largest relative bias the run must be able to detect (90% power at the
    /// Bonferroni level) for a checkpoint to be certified rather than inconclusive.
    pub max_bias: f64,
}

impl Budget {
    /// The default budget: 32 replicas of 20,000 counted steps. The smallest relative
    /// bias of the flow it detects with 90% power, measured in `tests/certify.rs`
    /// (`the_independent_simulator_is_certified_at_the_default_budget`: three
    /// checkpoints at family-wise alpha = 1e-6, so each at 3.3e-7; seeds fixed):
    /// 0.46% for parallel L = 20, N = 6, p = 3/4; 0.55% for random-sequential
    /// L = 50, N = 15, p = 3/4; 0.34% for backward-ordered L = 20, N = 6, p = 3/4
    /// (noncentral t; below the power gate's default 1%, so these are certified).
    /// A coin 1% too high (relative) is rejected on all three with p < 1e-19, and
    /// L - 1 elementary updates per random-sequential step (a 2% bias at L = 50)
    /// with p = 6e-24. The figure scales like `1 / sqrt(replicas * steps)`; the
    /// certificate reports it for each checkpoint.
    pub const DEFAULT: Budget = Budget {
        replicas: 32,
        steps: 20_000,
        burn_in: None,
        max_bias: DEFAULT_MAX_BIAS,
    };
}

impl Default for Budget {
    fn default() -> Self {
        Budget::DEFAULT
    }
}

/// What a simulator is asked to run for one replica.
#[derive(Clone, Debug, PartialEq)]
pub struct Replica<'a> {
    /// The ring.
    pub point: &'a RingPoint,
    /// The hop probability as an `f64` (the nearest to the exact `p`).
    pub p: f64,
    /// Uncounted steps to run first.
    pub burn_in: u64,
    /// Counted steps.
    pub steps: u64,
    /// The replica's seed: [`crate::lattice::replica_seed`]`(master, index)`.
    pub seed: u64,
    /// The replica's index.
    pub index: usize,
}

/// A simulator to certify: runs one independent replica and returns the hops it
/// counted over `replica.steps` time steps (after `replica.burn_in` uncounted ones), or
/// the reason it cannot, which [`certify`] passes on. Closures
/// `FnMut(&Replica) -> u64` implement it (they cannot fail).
pub trait Simulator {
    /// Runs one replica; returns its hop count.
    ///
    /// # Errors
    /// The simulator's reason for refusing the replica, naming the values.
    fn hops(&mut self, replica: &Replica<'_>) -> Result<u64, Error>;
    /// Whether the simulator can run `point` with `budget` at all (its own size limits,
    /// the memory it would need), asked by [`certify`] and [`replica_flows`] for every
    /// point before any replica runs; by default `Ok(())`.
    ///
    /// # Errors
    /// The simulator's reason, naming the values.
    fn check(&self, point: &RingPoint, budget: &Budget) -> Result<(), Error> {
        let _ = (point, budget);
        Ok(())
    }
    /// The burn-in a replica gets when [`Budget::burn_in`] is `None`: by default the
    /// rule's burn-in for a **uniform random start** ([`RingRule::uniform_start_burn_in`]), what a
    /// user's simulator needs unless it samples the exact stationary measure (then it
    /// may return 0); 0 for a point that fails [`RingPoint::validate`], which [`certify`]
    /// and [`replica_flows`] refuse before asking.
    fn default_burn_in(&self, point: &RingPoint) -> u64 {
        point
            .rule
            .uniform_start_burn_in(point.l, point.n)
            .unwrap_or(0)
    }
}

impl<F: FnMut(&Replica<'_>) -> u64> Simulator for F {
    fn hops(&mut self, replica: &Replica<'_>) -> Result<u64, Error> {
        Ok(self(replica))
    }
}

/// The crate's own reference lattice as a [`Simulator`] (starting from its exact
/// stationary samplers).
#[derive(Clone, Copy, Debug, Default)]
pub struct ReferenceLattice;

impl ReferenceLattice {
    /// The checks of [`Simulator::check`] for the reference lattice: the point
    /// ([`RingPoint::validate`]), `L <= MAX_CELLS` ([`Ring::check`]) and the memory of one
    /// ring ([`RingRule::lattice_bytes`]) within what the process may use
    /// ([`crate::memory::check_fits`]).
    ///
    /// # Errors
    /// As [`RingPoint::validate`], [`Ring::check`], [`crate::memory::check_fits`].
    pub fn check_point(point: &RingPoint) -> Result<(), Error> {
        point.validate()?;
        Ring::check(point.l, point.n)?;
        crate::memory::check_fits(
            &format!("a reference lattice of L = {} cells", point.l),
            point.rule.lattice_bytes(point.l, point.n),
        )
    }

    /// One replica as [`Simulator::hops`] runs it, with every input checked.
    ///
    /// # Errors
    /// As [`ReferenceLattice::check_point`]; [`Error::OutOfRange`] for a `p` outside
    /// (0, 1]; the hop count beyond `u64`.
    pub fn try_hops(r: &Replica<'_>) -> Result<u64, Error> {
        Self::check_point(r.point)?;
        let mut ring = Ring::empty(r.point.l)?;
        let coin = Coin::new(r.p)?;
        let hops = run_replica(
            r.point.rule,
            &mut ring,
            r.point.n as usize,
            &coin,
            r.steps,
            r.burn_in,
            r.seed,
        )?;
        u64::try_from(hops).map_err(|_| Error::Unsupported {
            reason: format!("{hops} hops do not fit in the u64 of Simulator::hops"),
        })
    }
}

impl Simulator for ReferenceLattice {
    /// The reference lattice starts from the exact stationary samplers where they exist
    /// ([`RingRule::burn_in`]); 0 for a point that fails [`RingPoint::validate`] (which
    /// [`certify`] and [`replica_flows`] refuse before asking).
    fn default_burn_in(&self, point: &RingPoint) -> u64 {
        point.rule.burn_in(point.l, point.n).unwrap_or(0)
    }

    fn check(&self, point: &RingPoint, _budget: &Budget) -> Result<(), Error> {
        Self::check_point(point)
    }

    /// [`ReferenceLattice::try_hops`]: every input checked, so a replica built by hand
    /// with a bad point or `p` gets an error, not a panic.
    fn hops(&mut self, r: &Replica<'_>) -> Result<u64, Error> {
        Self::try_hops(r)
    }
}

/// The replica flows [`certify`] measures at one ring point: replica `i` runs with
/// seed `replica_seed(master_seed, i)`, the budget's steps and burn-in (the
/// simulator's [`Simulator::default_burn_in`] when `None`), and its flow is `hops / (L T)` rounded once to
/// the nearest `f64`. Only the `replicas` flows are kept (memory O(replicas), the
/// simulator holds its own ring): no trajectory is stored. Use it to run points on
/// several threads and certify them together with [`certify_checkpoints`].
///
/// # Errors
/// [`Error::OutOfRange`] for zero steps.
pub fn replica_flows<S: Simulator + ?Sized>(
    simulator: &mut S,
    point: &RingPoint,
    budget: &Budget,
    master_seed: u64,
) -> Result<Vec<f64>, Error> {
    if budget.steps == 0 {
        return Err(Error::out_of_range("steps", 0, "[1, inf)"));
    }
    point.validate()?;
    simulator.check(point, budget)?;
    let burn_in = budget
        .burn_in
        .unwrap_or_else(|| simulator.default_burn_in(point));
    (0..budget.replicas)
        .map(|index| run_one(simulator, point, budget, burn_in, master_seed, index))
        .collect()
}

fn run_one<S: Simulator + ?Sized>(
    simulator: &mut S,
    point: &RingPoint,
    budget: &Budget,
    burn_in: u64,
    master_seed: u64,
    index: usize,
) -> Result<f64, Error> {
    let replica = Replica {
        point,
        p: point.p_f64(),
        burn_in,
        steps: budget.steps,
        seed: replica_seed(master_seed, index as u64),
        index,
    };
    let hops = simulator.hops(&replica)?;
    // hops / (L T), correctly rounded (128-bit integers hold L T and the hops exactly).
    let cells = u128::from(point.l) * u128::from(budget.steps);
    Ok(SmallRational::new(u128::from(hops), cells)
        .expect("L T > 0")
        .nearest_f64())
}

/// [`replica_flows`] on all cores: the replicas are split among
/// `std::thread::available_parallelism()` threads, each with its own clone of the
/// simulator. Replica `i` has the same seed as in the sequential order and the flows come
/// back in index order, so the result is identical to [`replica_flows`] for any simulator
/// whose replicas depend only on their [`Replica`] (a test checks it bit for bit).
///
/// # Errors
/// As [`replica_flows`].
pub fn replica_flows_parallel<S: Simulator + Clone + Send>(
    simulator: &S,
    point: &RingPoint,
    budget: &Budget,
    master_seed: u64,
) -> Result<Vec<f64>, Error> {
    if budget.steps == 0 {
        return Err(Error::out_of_range("steps", 0, "[1, inf)"));
    }
    point.validate()?;
    simulator.check(point, budget)?;
    let burn_in = budget
        .burn_in
        .unwrap_or_else(|| simulator.default_burn_in(point));
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(budget.replicas.max(1));
    let mut flows = vec![Ok(0.0); budget.replicas];
    let chunk = budget.replicas.div_ceil(threads.max(1)).max(1);
    std::thread::scope(|scope| {
        for (k, out) in flows.chunks_mut(chunk).enumerate() {
            let mut sim = simulator.clone();
            scope.spawn(move || {
                for (j, slot) in out.iter_mut().enumerate() {
                    *slot = run_one(&mut sim, point, budget, burn_in, master_seed, k * chunk + j);
                }
            });
        }
    });
    // The first error in index order, as the sequential run would report it.
    flows.into_iter().collect()
}

/// [`certify`] with the replicas of each point on all cores
/// ([`replica_flows_parallel`]): the same certificate as [`certify`].
///
/// # Errors
/// As [`certify`].
pub fn certify_parallel<S: Simulator + Clone + Send>(
    simulator: &S,
    points: &[RingPoint],
    budget: &Budget,
    master_seed: u64,
    alpha: f64,
) -> Result<Certificate, Error> {
    let mut checkpoints = plan_checkpoints(points, budget, alpha, master_seed, |p| {
        simulator.check(p, budget)
    })?;
    for (point, c) in points.iter().zip(&mut checkpoints) {
        c.replicas = replica_flows_parallel(simulator, point, budget, master_seed)?;
    }
    certify_checkpoints(&checkpoints, alpha)
}

/// Everything a certification needs that does not depend on the replicas, for every
/// point, before the first replica runs: the point's checks, the simulator's, the
/// budget's and alpha's, the exact flow and the exact variance (so that bad input is
/// refused at once, not after a long simulation).
fn plan_checkpoints(
    points: &[RingPoint],
    budget: &Budget,
    alpha: f64,
    master_seed: u64,
    mut check: impl FnMut(&RingPoint) -> Result<(), Error>,
) -> Result<Vec<Checkpoint>, Error> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(Error::out_of_range("alpha", alpha, "(0, 1)"));
    }
    if budget.replicas == 0 {
        return Err(Error::out_of_range("replicas", 0, "[1, inf)"));
    }
    if !(budget.max_bias > 0.0 && budget.max_bias.is_finite()) {
        return Err(Error::out_of_range("max_bias", budget.max_bias, "(0, inf)"));
    }
    if budget.steps == 0 {
        return Err(Error::out_of_range("steps", 0, "[1, inf)"));
    }
    let mut checkpoints = Vec::with_capacity(points.len());
    for point in points {
        point.validate()?;
        check(point)?;
        checkpoints.push(run_checkpoint(point, Vec::new(), budget, master_seed)?);
    }
    Ok(checkpoints)
}

fn run_checkpoint(
    point: &RingPoint,
    flows: Vec<f64>,
    budget: &Budget,
    master_seed: u64,
) -> Result<Checkpoint, Error> {
    let mut c = point.checkpoint_of_run(flows, budget.steps)?;
    // A simulator that makes more hops than the rule allows is wrong, not bad input.
    c.out_of_range = RangePolicy::Reject;
    c.max_bias = budget.max_bias;
    if c.method == Method::StudentT && !point.exact_variance_known(budget.steps) {
        c.variance = if budget.replicas >= super::MIN_SPREAD_REPLICAS {
            point.reference_spread(budget.replicas, budget.steps, master_seed)?
        } else {
            VarianceReference::Skipped(format!(
                "no exact variance at this size, and {} replicas are too few for the Brown-Forsythe test against the reference lattice (at least {})",
                budget.replicas,
                super::MIN_SPREAD_REPLICAS
            ))
        };
    }
    Ok(c)
}

/// The master-seed salt of the reference-lattice replicas that a checkpoint without an
/// exact variance is compared with ("RingRef").
pub const REFERENCE_SALT: u64 = 0x0052_696E_6752_6566;

/// Runs `simulator` for every ring point with `budget` and certifies the replica flows
/// against the exact finite-ring flows at family-wise `alpha` (Holm-Bonferroni).
/// Replica `i` of every point gets the seed `replica_seed(master_seed, i)`. The spread
/// is tested against the exact variance where it is known
/// ([`RingPoint::exact_variance_known`]); elsewhere the reference lattice runs as many
/// replicas of the same length (seeds from `master_seed ^ REFERENCE_SALT`, doubling the
/// cost of that point) and the Brown-Forsythe test compares the spreads.
///
/// # Errors
/// Too few replicas, zero steps, a flow outside its physical range, no exact flow.
///
/// # Examples
/// ```
/// use asep_oracle::certify::{certify, Budget, ReferenceLattice, RingPoint, DEFAULT_ALPHA};
/// use asep_oracle::RingRule;
/// let point = RingPoint::new(RingRule::Parallel, 20, 6, (3, 4)).unwrap();
/// let cert = certify(&mut ReferenceLattice, &[point.clone()], &Budget::DEFAULT, 7, DEFAULT_ALPHA).unwrap();
/// cert.assert_certified();
/// // A run too short to see a 1% bias is inconclusive, not certified.
/// let short = Budget { replicas: 10, steps: 200, ..Budget::DEFAULT };
/// let cert = certify(&mut ReferenceLattice, &[point], &short, 7, DEFAULT_ALPHA).unwrap();
/// assert_eq!(cert.check().unwrap_err().verdict, asep_oracle::certify::Verdict::Inconclusive);
/// ```
pub fn certify<S: Simulator>(
    simulator: &mut S,
    points: &[RingPoint],
    budget: &Budget,
    master_seed: u64,
    alpha: f64,
) -> Result<Certificate, Error> {
    let mut checkpoints = plan_checkpoints(points, budget, alpha, master_seed, |p| {
        simulator.check(p, budget)
    })?;
    for (point, c) in points.iter().zip(&mut checkpoints) {
        c.replicas = replica_flows(simulator, point, budget, master_seed)?;
    }
    certify_checkpoints(&checkpoints, alpha)
}

#[cfg(test)]
mod tests {
    //! Unit tests of the ring certification's plumbing against references written by
    //! hand (DESIGN.md section 4): the points refused, the checkpoint's range,
    //! resolution and burn-in advice, the exact variance of two-state chains by hand and by
    //! dynamic programming (independent of `markov::additive_functional`), where a variance
    //! test is known, and the seeds and order of the replicas.
    use super::*;
    use crate::certify::exact_parts as exact;

    /// The certification's family-wise level (DESIGN.md 4).
    const ALPHA: f64 = 1e-6;

    fn pt(rule: RingRule, l: u64, n: u64, p: (u64, u64)) -> RingPoint {
        RingPoint::new(rule, l, n, p).unwrap()
    }

    fn skipped(v: VarianceReference) -> String {
        match v {
            VarianceReference::Skipped(reason) => reason,
            other => panic!("not skipped: {other:?}"),
        }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn rings_where_nothing_moves_are_refused_naming_n_and_l() {
        // RingPoint::new's contract: N = 0 and N = L move nothing, so there is nothing to
        // certify (an empty or a full ring has flow 0 whatever the simulator does).
        for (l, n) in [(10, 0), (10, 10), (1, 1), (1, 0)] {
            for rule in [RingRule::Parallel, RingRule::RandomSequential] {
                let err = RingPoint::new(rule, l, n, (1, 2)).unwrap_err();
                assert!(
                    err.to_string()
                        .contains(&format!("N = {n} on L = {l}: nothing moves")),
                    "{rule} {l} {n}: {err}"
                );
            }
        }
        // A point built field by field is refused by validate, by the checkpoint and by
        // the reference lattice's check, before anything runs.
        let mut full = pt(RingRule::Parallel, 10, 3, (1, 2));
        full.n = 10;
        assert!(full.validate().is_err());
        assert!(full.checkpoint(vec![0.0; 10]).is_err());
        assert!(ReferenceLattice::check_point(&full).is_err());
        assert!(ReferenceLattice
            .check(&full, &Budget::DEFAULT)
            .unwrap_err()
            .to_string()
            .contains("nothing moves"));
        // Every N strictly between: N = 1 .. L - 1.
        let l3 = RingPoint::sweep(RingRule::Parallel, 3, (1, 2)).unwrap();
        assert_eq!(l3.iter().map(|q| q.n).collect::<Vec<_>>(), [1, 2]);
    }

    #[test]
    fn densities_round_to_the_nearest_n_and_are_refused_naming_the_density() {
        // N = round(rho L), ties away from zero: 0.375 * 4 = 1.5 (exact in binary) -> 2;
        // 0.3 * 20 = 6, 0.31 * 20 = 6.2 -> 6 (kept once), 0.1 * 20 = 2 (by hand).
        let q = RingPoint::at_densities(RingRule::Parallel, 4, (1, 2), &[0.375]).unwrap();
        assert_eq!(q.iter().map(|q| q.n).collect::<Vec<_>>(), [2]);
        let q = RingPoint::at_densities(RingRule::Parallel, 20, (1, 2), &[0.3, 0.31, 0.1]).unwrap();
        assert_eq!(q.iter().map(|q| q.n).collect::<Vec<_>>(), [6, 2]);
        assert_eq!(q[0], pt(RingRule::Parallel, 20, 6, (1, 2)));
        // Outside (0, 1), NaN, and densities whose nearest N is 0 (0.01 * 20 = 0.2) or
        // L (0.99 * 20 = 19.8 -> 20): refused, naming the density as given.
        for bad in [0.0, 1.0, -0.5, 1.5, f64::NAN, f64::INFINITY, 0.01, 0.99] {
            let err =
                RingPoint::at_densities(RingRule::Parallel, 20, (1, 2), &[0.5, bad]).unwrap_err();
            assert!(
                err.to_string()
                    .starts_with(&format!("density = {bad} is outside (0, 1)")),
                "{bad}: {err}"
            );
        }
    }

    #[test]
    fn a_point_names_its_rule_size_and_p_as_given() {
        let a = pt(RingRule::Parallel, 20, 6, (3, 4));
        assert_eq!(a.label(), "parallel L=20 N=6 p=0.75");
        assert_eq!(a.p_f64(), 0.75);
        let b = pt(RingRule::RandomSequential, 10, 4, (1, 3));
        assert_eq!(b.label(), "random-sequential L=10 N=4 p=1/3");
        assert_eq!(b.p_text(), "1/3");
        assert_eq!(b.p_f64(), 1.0 / 3.0);
    }

    #[test]
    fn the_target_is_the_exact_flow_written_by_hand() {
        // Random-sequential (DESIGN.md 2.4): J = p N (L - N) / (L (L - 1)); L = 10, N = 4,
        // p = 1/2: 12 / 90 = 2/15. Rule-184: J = min(N, L - N) / L = 3/10.
        let rs = pt(RingRule::RandomSequential, 10, 4, (1, 2));
        let r184 = pt(RingRule::Rule184, 10, 3, (1, 1));
        #[cfg(feature = "mpfr")]
        {
            // The f64 nearest to J, and no enclosure to allow for.
            assert_eq!(rs.target().unwrap(), (2.0 / 15.0, 0.0));
            assert_eq!(r184.target().unwrap(), (0.3, 0.0));
            assert_eq!(rs.checkpoint(vec![0.1; 10]).unwrap().target_bound, 0.0);
        }
        for (point, j) in [(&rs, 2.0 / 15.0), (&r184, 0.3)] {
            let (t, b) = point.target().unwrap();
            assert!((t - j).abs() <= b + 1e-16, "{point:?}: {t} +- {b}");
            assert!(b <= 1e-9 * j, "{b}");
            assert!((point.exact_flow().unwrap() - j).abs() <= 1e-16);
        }
    }

    #[cfg(not(feature = "mpfr"))]
    #[test]
    fn the_pure_target_covers_its_enclosure_and_refuses_a_wide_one() {
        // RingPoint::target without mpfr: the midpoint t and a b with [lo, hi] inside
        // [t - b, t + b], b about the half-width; an enclosure wider than
        // PURE_MAX_RELATIVE_WIDTH = 1e-9 relative is refused, naming the point.
        let e = crate::scalar::Enclosure::from_range(0.25, 0.25 * (1.0 + 1e-10));
        let (t, b) = pure_target(&e, "p").unwrap();
        assert!(t - b <= e.lo() && e.hi() <= t + b, "{t} {b}");
        assert!(b <= 0.25 * 0.6e-10, "{b}");
        let wide = crate::scalar::Enclosure::from_range(0.25, 0.25 * (1.0 + 1e-8));
        let err = pure_target(&wide, "parallel L=20 N=6 p=0.75").unwrap_err();
        assert!(
            err.to_string()
                .contains("parallel L=20 N=6 p=0.75: the pure-Rust enclosure"),
            "{err}"
        );
    }

    #[test]
    fn the_checkpoint_has_the_rules_range_resolution_and_method() {
        // Parallel L = 20, N = 6: at most min(N, L - N) = 6 hops a step, so a replica flow
        // lies in [0, 6/20]; the velocity of a flow is flow * L / N (DESIGN.md 2.1).
        let point = pt(RingRule::Parallel, 20, 6, (3, 4));
        let c = point.checkpoint(vec![0.2; 10]).unwrap();
        assert_eq!(c.range, (0.0, 0.3));
        assert_eq!(c.velocity_scale, 20.0 / 6.0);
        assert_eq!(c.method, Method::StudentT);
        assert_eq!(c.label, "parallel L=20 N=6 p=0.75");
        assert_eq!(c.resolution, None);
        // T counted steps: one hop is worth 1 / (L T) = 1 / 20000 of flow.
        let c = point.checkpoint_of_run(vec![0.2; 10], 1000).unwrap();
        assert_eq!(c.resolution, Some(1.0 / 20_000.0));
        assert_eq!(c.steps, Some(1000));
        assert!(point
            .checkpoint_of_run(vec![0.2; 10], 0)
            .unwrap_err()
            .to_string()
            .contains("steps = 0 is outside [1, inf)"));
        // Random-sequential: up to L hops a step (L elementary updates), range [0, 1].
        let rs = pt(RingRule::RandomSequential, 10, 4, (1, 2));
        assert_eq!(rs.checkpoint(vec![0.1; 10]).unwrap().range, (0.0, 1.0));
        // Deterministic at p = 1 (parallel's p = 1 is rule 184, DESIGN.md 2.4): exact
        // equality and no variance test; the same ring at p = 3/4 gets a t test.
        let det = pt(RingRule::Parallel, 10, 3, (1, 1));
        let c = det.checkpoint_of_run(vec![0.3], 100).unwrap();
        assert_eq!(c.method, Method::ExactEquality);
        assert_eq!(
            c.variance,
            VarianceReference::Skipped("deterministic rule".into())
        );
        let c = pt(RingRule::Parallel, 10, 3, (3, 4))
            .checkpoint_of_run(vec![0.3; 10], 1000)
            .unwrap();
        assert_eq!(c.method, Method::StudentT);
        assert!(exact(c.variance).2.contains("T = 1000"));
    }

    #[test]
    fn the_burn_in_advice_bounds_a_uniform_starts_transient() {
        // Parallel L = 20, N = 6, p = 3/4: its uniform start is not stationary; burn-in
        // 10 ceil(20^1.5) = 10 * 90 = 900 steps (by hand: 20^1.5 = 89.4). The first step
        // from a uniform start has flow p N (L - N) / (L (L - 1)) = 0.75 * 84 / 380 =
        // 63/380 (models/parallel.rs, by hand), below J: a transient lowers the hops, by
        // at most (burn-in) L (J - 63/380) per replica.
        let point = pt(RingRule::Parallel, 20, 6, (3, 4));
        let j = point.exact_flow().unwrap();
        let first = 63.0 / 380.0;
        assert!(first < j, "{first} {j}");
        let advice = point
            .checkpoint_of_run(vec![0.2; 10], 1000)
            .unwrap()
            .burn_in_advice
            .unwrap();
        assert_eq!(advice.steps, 900);
        let (lo, hi) = advice.excess_hops;
        assert!(close(lo, 900.0 * 20.0 * (first - j), 1e-12), "{lo}");
        assert_eq!(hi, 0.0);
        // Sublattice-parallel L = 10, N = 4 knows no first step: the physical range,
        // either sign: from -(320 L) J to 320 L (max flow - J), 320 = 10 ceil(10^1.5).
        let sub = pt(RingRule::SublatticeParallel, 10, 4, (1, 2));
        let c = sub.checkpoint_of_run(vec![0.2; 10], 1000).unwrap();
        let advice = c.burn_in_advice.unwrap();
        let js = sub.exact_flow().unwrap();
        assert_eq!(advice.steps, 320);
        assert!(close(advice.excess_hops.0, -3200.0 * js, 1e-12));
        assert!(close(
            advice.excess_hops.1,
            3200.0 * (c.range.1 - js),
            1e-12
        ));
        // Random-sequential's uniform start is stationary: no advice.
        let rs = pt(RingRule::RandomSequential, 10, 4, (1, 2));
        assert_eq!(
            rs.checkpoint_of_run(vec![0.1; 10], 1000)
                .unwrap()
                .burn_in_advice,
            None
        );
    }

    #[test]
    fn the_exact_variance_of_independent_hops_is_binomial() {
        // Random-sequential L = 2, N = 1: each elementary update picks the particle's bond
        // with probability 1/2 and hops with p, whatever the state, so the hops of the
        // L T = 2T updates of T steps are independent Bernoulli(p/2): S_T ~ Bin(2T, q),
        // q = p/2, Var = 2T q (1 - q), fourth cumulant 2T q (1 - q) (1 - 6 q (1 - q)) (by
        // hand). p = 1/2, T = 1000: Var = 2000 * 3/16 = 375, kappa_4 = 375 (1 - 18/16) =
        // -46.875, J_r = S_T / 2000.
        let point = pt(RingRule::RandomSequential, 2, 1, (1, 2));
        let j = point.exact_flow().unwrap();
        assert_eq!(j, 0.25);
        let (var, kurt, source) = exact(point.hop_variance(1000, j).unwrap());
        assert!(close(var, 375.0 / 2000.0_f64.powi(2), 1e-9), "{var}");
        assert!(close(kurt, -46.875 / 375.0_f64.powi(2), 1e-6), "{kurt}");
        assert_eq!(source, format!("{KERNEL_SOURCE}, T = 1000"));
        // Below MIN_HOP_VARIANCE = 100 hops^2 no test: T = 266 gives 532 * 3/16 = 99.75,
        // T = 267 gives 100.125 (by hand).
        let reason = skipped(point.hop_variance(266, j).unwrap());
        assert!(reason.contains("99.750 is below 100"), "{reason}");
        let (var, _, _) = exact(point.hop_variance(267, j).unwrap());
        assert!(close(var, 100.125 / 534.0_f64.powi(2), 1e-9), "{var}");
    }

    #[test]
    fn a_hop_variance_of_exactly_the_minimum_is_tested() {
        // MIN_HOP_VARIANCE's contract: only variances *below* it are skipped. Var(S_T) =
        // 100 hops^2 over L T = 20 cell-steps: Var J_r = 100 / 400 = 1/4.
        let (var, kurt, source) = exact(hop_variance_reference(
            MIN_HOP_VARIANCE,
            0.5,
            20.0,
            "by hand".into(),
        ));
        assert_eq!((var, kurt, source.as_str()), (0.25, 0.5, "by hand"));
        assert!(matches!(
            hop_variance_reference(99.999, 0.0, 20.0, String::new()),
            VarianceReference::Skipped(_)
        ));
    }

    /// The law of the hop count S_T of forward-sweep L = 2, N = 1 from its stationary
    /// law, by dynamic programming over (state, count), written out by hand: the sweep
    /// updates cell 0, then cell 1. State A (particle on cell 0): it hops to cell 1 with
    /// p, where the update of cell 1 moves it on to cell 0 with p: back to A with 0 hops
    /// (1 - p) or 2 hops (p^2), to B with 1 hop (p (1 - p)). State B (particle on cell
    /// 1): to A with 1 hop (p), stays (1 - p). Stationary: pi_A p (1 - p) = pi_B p, so
    /// pi_A = 1 / (2 - p). Returns the mean, variance and fourth cumulant of S_T.
    fn forward_sweep_l2_cumulants(p: f64, steps: usize) -> (f64, f64, f64) {
        let q = 1.0 - p;
        // dist[state][count]
        let mut a = vec![0.0; 2 * steps + 1];
        let mut b = vec![0.0; 2 * steps + 1];
        a[0] = 1.0 / (2.0 - p);
        b[0] = q / (2.0 - p);
        for _ in 0..steps {
            let mut na = vec![0.0; 2 * steps + 1];
            let mut nb = vec![0.0; 2 * steps + 1];
            for k in 0..=2 * steps {
                if a[k] != 0.0 {
                    na[k] += a[k] * q;
                    nb[k + 1] += a[k] * p * q;
                    na[k + 2] += a[k] * p * p;
                }
                if b[k] != 0.0 {
                    na[k + 1] += b[k] * p;
                    nb[k] += b[k] * q;
                }
            }
            (a, b) = (na, nb);
        }
        let prob: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + y).collect();
        let mean: f64 = prob.iter().enumerate().map(|(k, w)| k as f64 * w).sum();
        let moment = |e: i32| -> f64 {
            prob.iter()
                .enumerate()
                .map(|(k, w)| (k as f64 - mean).powi(e) * w)
                .sum()
        };
        let (m2, m4) = (moment(2), moment(4));
        (mean, m2, m4 - 3.0 * m2 * m2)
    }

    #[test]
    fn the_exact_variance_of_a_two_state_sweep_is_that_of_the_chain_by_hand() {
        // Forward-sweep L = 2, N = 1, p = 1/2 (the chain of forward_sweep_l2_cumulants):
        // two transitions from A lead back to A (with 0 and with 2 hops), so the kernel's
        // probabilities must be summed per next state for the stationary law; J = E[hops]
        // / L = (2p / (2 - p)) / 2 = 1/3 (by hand).
        let point = pt(RingRule::ForwardSweep, 2, 1, (1, 2));
        let j = point.exact_flow().unwrap();
        assert!((j - 1.0 / 3.0).abs() < 1e-15, "{j}");
        let t = 500usize;
        let (mean, var_s, k4) = forward_sweep_l2_cumulants(0.5, t);
        assert!(close(mean, 2.0 * t as f64 / 3.0, 1e-12), "{mean}");
        let (var, kurt, _) = exact(point.hop_variance(t as u64, j).unwrap());
        let cells = 2.0 * t as f64;
        assert!(
            close(var * cells * cells, var_s, 1e-9),
            "{} {var_s}",
            var * cells * cells
        );
        // The kurtosis T c_4 / Var(S_T)^2 from the fourth-cumulant rate c_4, here the
        // growth of the DP's kappa_4 from T to 2T per step (the constant term cancels).
        let (_, _, k4_2t) = forward_sweep_l2_cumulants(0.5, 2 * t);
        let rate = (k4_2t - k4) / t as f64;
        assert!(
            close(kurt, t as f64 * rate / (var_s * var_s), 1e-6),
            "{kurt} {}",
            t as f64 * rate / (var_s * var_s)
        );
    }

    #[test]
    fn an_exact_variance_is_known_up_to_l_12_and_for_long_random_sequential_runs() {
        // The kernel: every ring of L <= 12 cells (C(12, 6) = 924 states at most), whatever
        // the steps; not L = 13 or L = 40 with N = 1 (40 states, but beyond the kernel's L).
        for (l, n) in [(12, 6), (12, 1), (2, 1)] {
            assert!(pt(RingRule::Parallel, l, n, (3, 4)).exact_variance_known(1));
        }
        for (l, n) in [(13, 1), (40, 1), (50, 15)] {
            let p = pt(RingRule::Parallel, l, n, (3, 4));
            assert!(!p.exact_variance_known(1_000_000), "{l} {n}");
            let reason = skipped(p.hop_variance(1_000_000, 0.1).unwrap());
            assert!(
                reason.contains(&format!("no exact variance for parallel at L = {l}")),
                "{reason}"
            );
        }
        // Random-sequential beyond the kernel: DEM's rate for T >= 10 L^1.5 (L = 16:
        // 10 * 64 = 640 exactly; L = 50: 3535.5, by hand).
        for (l, n, relax) in [(16, 4, 640), (50, 15, 3536)] {
            let p = pt(RingRule::RandomSequential, l, n, (3, 4));
            assert!(p.exact_variance_known(relax), "{l} {relax}");
            assert!(!p.exact_variance_known(relax - 1), "{l} {relax}");
        }
        let rs = pt(RingRule::RandomSequential, 16, 4, (3, 4));
        assert!(rs.exact_variance_known(1_000_000));
        let reason = skipped(rs.hop_variance(639, 0.15).unwrap());
        assert!(reason.contains("T = 639 < 10 L^1.5 = 640"), "{reason}");
        // T = 10 L^1.5 itself is a long run (the documented `T >= 10 L^{3/2}`).
        let j = rs.exact_flow().unwrap();
        assert!(exact(rs.hop_variance(640, j).unwrap())
            .2
            .contains("Derrida-Evans-Mukamel"));
    }

    #[test]
    fn a_long_random_sequential_run_is_tested_against_dems_rate() {
        // DEM's variance rate (DESIGN.md 2.6; the function is checked against the exact
        // kernel in tests/certify.rs) times T, over (L T)^2 for the flow, kurtosis 0.
        let point = pt(RingRule::RandomSequential, 50, 15, (3, 4));
        let j = point.exact_flow().unwrap();
        // J = p N (L - N) / (L (L - 1)) = 0.75 * 15 * 35 / 2450 = 0.16071428... (by hand)
        assert!((j - 0.75 * 525.0 / 2450.0).abs() < 1e-16);
        let rate = dem_variance_rate(50, 15, 0.75, j);
        for t in [3536u64, 10_000] {
            let (var, kurt, source) = exact(point.hop_variance(t, j).unwrap());
            let cells = 50.0 * t as f64;
            assert!(close(var, rate * t as f64 / (cells * cells), 1e-12), "{t}");
            assert_eq!(kurt, 0.0);
            assert!(source.contains("Derrida-Evans-Mukamel"), "{source}");
        }
        let reason = skipped(point.hop_variance(3535, j).unwrap());
        assert!(reason.contains("T = 3535 < 10 L^1.5 = 3536"), "{reason}");
    }

    /// A simulator that returns hops from the replica's index and records what it was
    /// asked (`(index, seed, burn_in, steps, p)`).
    #[derive(Clone, Default)]
    struct Recorder(std::sync::Arc<std::sync::Mutex<Vec<Asked>>>);

    /// What one replica was asked: `(index, seed, burn_in, steps, p)`.
    type Asked = (usize, u64, u64, u64, f64);

    impl Simulator for Recorder {
        fn hops(&mut self, r: &Replica<'_>) -> Result<u64, Error> {
            self.0
                .lock()
                .unwrap()
                .push((r.index, r.seed, r.burn_in, r.steps, r.p));
            Ok(1000 + 7 * r.index as u64)
        }
    }

    #[test]
    fn replicas_get_their_seeds_burn_in_and_flow_hops_over_l_t() {
        // Parallel L = 20, N = 6: replica i gets seed replica_seed(master, i), the
        // budget's steps, p = 0.75 and, with no burn-in given, the default of a simulator
        // from a uniform start: 10 ceil(20^1.5) = 900 steps (by hand). Its flow is
        // hops / (L T), here (1000 + 7 i) / 20000.
        let point = pt(RingRule::Parallel, 20, 6, (3, 4));
        let budget = Budget {
            replicas: 13,
            steps: 1000,
            ..Budget::DEFAULT
        };
        let rec = Recorder::default();
        assert_eq!(rec.default_burn_in(&point), 900);
        let flows = replica_flows(&mut rec.clone(), &point, &budget, 42).unwrap();
        let want: Vec<f64> = (0..13).map(|i| (1000 + 7 * i) as f64 / 20_000.0).collect();
        assert_eq!(flows, want);
        let calls = rec.0.lock().unwrap().clone();
        let asked: Vec<_> = (0..13)
            .map(|i| (i, replica_seed(42, i as u64), 900, 1000, 0.75))
            .collect();
        assert_eq!(calls, asked);
        // On all cores: the same flows in index order, each replica run once.
        let par = Recorder::default();
        assert_eq!(
            replica_flows_parallel(&par, &point, &budget, 42).unwrap(),
            want
        );
        let mut calls = par.0.lock().unwrap().clone();
        calls.sort_by_key(|c| c.0);
        assert_eq!(calls, asked);
        // A burn-in given in the budget is what every replica gets.
        let rec = Recorder::default();
        let given = Budget {
            burn_in: Some(5),
            ..budget
        };
        replica_flows(&mut rec.clone(), &point, &given, 42).unwrap();
        assert!(rec.0.lock().unwrap().iter().all(|c| c.2 == 5));
        // Zero steps are refused by both, naming the value.
        let zero = Budget { steps: 0, ..budget };
        for err in [
            replica_flows(&mut Recorder::default(), &point, &zero, 1).unwrap_err(),
            replica_flows_parallel(&Recorder::default(), &point, &zero, 1).unwrap_err(),
        ] {
            assert!(
                err.to_string().contains("steps = 0 is outside [1, inf)"),
                "{err}"
            );
        }
    }

    #[test]
    fn the_reference_lattice_burns_in_only_without_an_exact_sampler() {
        // Parallel has an exact stationary sampler (no burn-in); shuffled has none: ten
        // KPZ relaxation times, 10 ceil(10^1.5) = 320 at L = 10 (by hand). A simulator of
        // the user's is assumed to start uniform: random-sequential's uniform start is
        // stationary (0), shuffled's is not (320).
        let par = pt(RingRule::Parallel, 10, 4, (1, 2));
        let shuf = pt(RingRule::Shuffled, 10, 4, (1, 2));
        let rs = pt(RingRule::RandomSequential, 10, 4, (1, 2));
        assert_eq!(ReferenceLattice.default_burn_in(&par), 0);
        assert_eq!(ReferenceLattice.default_burn_in(&shuf), 320);
        assert_eq!(Recorder::default().default_burn_in(&rs), 0);
        assert_eq!(Recorder::default().default_burn_in(&shuf), 320);
    }

    #[test]
    fn the_reference_lattice_counts_rule_184s_hops_and_refuses_what_it_cannot_hold() {
        // Rule-184, L = 10, N = 3: after its burn-in every step moves min(N, L - N) = 3
        // particles (DESIGN.md 2.4), so T = 100 steps make 300 hops, through the closure
        // interface and the reference lattice alike.
        let point = pt(RingRule::Rule184, 10, 3, (1, 1));
        let replica = Replica {
            point: &point,
            p: 1.0,
            burn_in: ReferenceLattice.default_burn_in(&point),
            steps: 100,
            seed: 9,
            index: 0,
        };
        assert_eq!(ReferenceLattice.hops(&replica).unwrap(), 300);
        assert_eq!(ReferenceLattice::try_hops(&replica).unwrap(), 300);
        let mut closure = |r: &Replica<'_>| 3 * r.steps;
        assert_eq!(closure.hops(&replica).unwrap(), 300);
        // A ring beyond the lattice's MAX_CELLS = 2^32 - 1 cells is refused by its check
        // before any replica runs (the point itself is valid).
        let huge = pt(RingRule::Parallel, 1 << 33, 1, (1, 2));
        let err = ReferenceLattice.check(&huge, &Budget::DEFAULT).unwrap_err();
        assert!(
            err.to_string()
                .contains("L = 8589934592 exceeds the lattice's limit"),
            "{err}"
        );
    }

    #[test]
    fn the_reference_spread_is_drawn_from_the_salted_master_seed() {
        // reference_spread's contract: `replicas` reference-lattice replicas with seeds
        // replica_seed(master ^ REFERENCE_SALT, i), the rule's own burn-in.
        let point = pt(RingRule::Parallel, 20, 6, (3, 4));
        let budget = Budget {
            replicas: 20,
            steps: 200,
            ..Budget::DEFAULT
        };
        let want =
            replica_flows(&mut ReferenceLattice, &point, &budget, 7 ^ REFERENCE_SALT).unwrap();
        assert_eq!(
            point.reference_spread(20, 200, 7).unwrap(),
            VarianceReference::ReferenceSample {
                source: "20 reference-lattice replicas of 200 steps".into(),
                replicas: want,
            }
        );
    }

    #[test]
    fn a_plan_tests_the_spread_against_the_reference_lattice_without_an_exact_variance() {
        let budget = |replicas| Budget {
            replicas,
            steps: 100,
            ..Budget::DEFAULT
        };
        // Parallel L = 30 has no exact variance: 20 replicas (MIN_SPREAD_REPLICAS) get a
        // reference sample of as many reference-lattice replicas, 19 get a reason.
        let far = pt(RingRule::Parallel, 30, 9, (3, 4));
        let plan = plan_checkpoints(
            std::slice::from_ref(&far),
            &budget(20),
            ALPHA,
            7,
            |_| Ok(()),
        )
        .unwrap();
        assert_eq!(plan.len(), 1);
        let c = &plan[0];
        assert_eq!(c.out_of_range, RangePolicy::Reject);
        assert_eq!(c.max_bias, DEFAULT_MAX_BIAS);
        assert_eq!(c.replicas, Vec::<f64>::new());
        match &c.variance {
            VarianceReference::ReferenceSample { replicas, .. } => assert_eq!(replicas.len(), 20),
            other => panic!("{other:?}"),
        }
        let plan = plan_checkpoints(
            std::slice::from_ref(&far),
            &budget(19),
            ALPHA,
            7,
            |_| Ok(()),
        )
        .unwrap();
        let reason = skipped(plan[0].variance.clone());
        assert!(reason.contains("19 replicas are too few"), "{reason}");
        // A ring with the exact kernel keeps its exact variance.
        let near = pt(RingRule::Parallel, 12, 4, (3, 4));
        let plan = plan_checkpoints(&[near], &budget(20), ALPHA, 7, |_| Ok(())).unwrap();
        assert!(exact(plan[0].variance.clone()).2.contains("T = 100"));
    }

    #[test]
    fn bad_budgets_and_alphas_are_refused_before_any_replica_runs() {
        // DESIGN.md 4 / plan_checkpoints: bad input is refused at once, naming it, not
        // after a long simulation: the simulator is never asked for a replica.
        let point = pt(RingRule::Parallel, 12, 4, (3, 4));
        let ok = Budget {
            replicas: 10,
            steps: 100,
            ..Budget::DEFAULT
        };
        let cases: Vec<(Budget, f64, &str)> = vec![
            (ok, 0.0, "alpha = 0 is outside (0, 1)"),
            (ok, 1.0, "alpha = 1 is outside (0, 1)"),
            (ok, f64::NAN, "alpha = NaN is outside (0, 1)"),
            (
                Budget { replicas: 0, ..ok },
                ALPHA,
                "replicas = 0 is outside",
            ),
            (Budget { steps: 0, ..ok }, ALPHA, "steps = 0 is outside"),
            (
                Budget {
                    max_bias: 0.0,
                    ..ok
                },
                ALPHA,
                "max_bias = 0 is outside",
            ),
            (
                Budget {
                    max_bias: f64::INFINITY,
                    ..ok
                },
                ALPHA,
                "max_bias = inf is outside",
            ),
            (
                Budget {
                    max_bias: f64::NAN,
                    ..ok
                },
                ALPHA,
                "max_bias = NaN is outside",
            ),
        ];
        for (budget, alpha, msg) in cases {
            let rec = Recorder::default();
            let err = certify(
                &mut rec.clone(),
                std::slice::from_ref(&point),
                &budget,
                1,
                alpha,
            )
            .unwrap_err();
            assert!(err.to_string().contains(msg), "{msg}: {err}");
            let err = certify_parallel(&rec, std::slice::from_ref(&point), &budget, 1, alpha)
                .unwrap_err();
            assert!(err.to_string().contains(msg), "{msg}: {err}");
            assert!(rec.0.lock().unwrap().is_empty(), "{msg}: a replica ran");
        }
        // The smallest good values pass: one replica... is refused later (fewer than
        // MIN_REPLICAS), but by the certification, after the plan accepted it.
        let plan = plan_checkpoints(
            std::slice::from_ref(&point),
            &Budget {
                replicas: 1,
                steps: 1,
                max_bias: 1e-300,
                ..ok
            },
            1e-300,
            1,
            |_| Ok(()),
        );
        assert!(plan.is_ok(), "{plan:?}");
    }

    #[test]
    fn a_correct_simulator_is_certified_and_a_biased_one_rejected() {
        // The reference lattice at parallel L = 12, N = 4, p = 3/4 is certified by both
        // entry points with the same certificate at the default budget (32 x 20,000); a simulator whose replicas carry one
        // hop in 50 extra (a 2% bias, above the gate's 1%) is rejected.
        let point = pt(RingRule::Parallel, 12, 4, (3, 4));
        let budget = Budget::DEFAULT;
        let a = certify(
            &mut ReferenceLattice,
            std::slice::from_ref(&point),
            &budget,
            3,
            ALPHA,
        )
        .unwrap();
        assert_eq!(a.verdict(), Verdict::Certified, "{}", a.summary());
        let b = certify_parallel(
            &ReferenceLattice,
            std::slice::from_ref(&point),
            &budget,
            3,
            ALPHA,
        )
        .unwrap();
        assert_eq!(a, b);
        let mut biased = |r: &Replica<'_>| {
            let h = ReferenceLattice::try_hops(r).unwrap();
            h + h / 50
        };
        let c = certify(&mut biased, &[point], &budget, 3, ALPHA).unwrap();
        assert_eq!(c.verdict(), Verdict::Rejected, "{}", c.summary());
    }
}
