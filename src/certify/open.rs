//! Certification of open-chain simulators through the crate's checkpoint API
//! ([`crate::certify::Checkpoint`], [`crate::certify::certify_checkpoints`]).
//!
//! # Method
//! Per replica: the current `exits / T` (`T` full steps; both half steps of
//! sublattice-parallel make one) and, when asked, the profile: the fraction of the `T`
//! integer times (after each counted step; sublattice-parallel: before the even half
//! step) at which site `i` was occupied. The current is one Student-t checkpoint against
//! the exact `J_L`; each site is one more checkpoint against the exact `<tau_i>`; Holm's
//! step-down runs over all of them at the family-wise alpha. Replica `i` gets the seed
//! [`crate::lattice::replica_seed`]`(master, i)`.
//!
//! The exact targets: `J_L` from [`crate::open::current_exact`] (DEHP or the exact chain),
//! the profile from the exact chain (`L <= `[`crate::open::solver::MAX_L`]).
//!
//! The certificate's velocity columns carry the current unscaled (an open chain has no
//! fixed particle number).
//!
//! # Variance test
//! The current checkpoint also tests the replicas' spread (as on the ring,
//! [`crate::certify::RingPoint::hop_variance`]): for `L <= `[`VARIANCE_MAX_L`]
//! the exact `Var(S_T)` of the exit count `S_T` over `T` counted steps from the stationary
//! law, from the rule's exact kernel over the `2^L` configurations with the exits as the
//! reward ([`crate::markov::additive_functional`]; random-sequential as `(L + 1) T`
//! elementary updates), and the excess kurtosis `T c_4 / Var(S_T)^2` from the exact
//! fourth-cumulant rate `c_4`; so `Var J_r = Var(S_T) / T^2`. Beyond `VARIANCE_MAX_L`,
//! for chains with several closed classes and for exit counts of variance below
//! [`crate::certify::MIN_HOP_VARIANCE`] the test is skipped with a note. Each profile site
//! is tested the same way ([`OpenPoint::site_variances`]: the occupation count of site `i`
//! over the `T` integer times as the additive functional, for
//! `L <= `[`PROFILE_VARIANCE_MAX_L`]; random-sequential's sites are skipped with a note, its
//! kernel being one elementary update of a step).

use crate::certify::{
    certify_checkpoints, Budget, Certificate, Checkpoint, Method, RangePolicy, VarianceReference,
    MIN_HOP_VARIANCE,
};
use crate::error::Error;
use crate::lattice::open::{OpenChain, OpenCoins, OpenRates};
use crate::lattice::replica_seed;
use crate::models::open_law::OpenRule;
use crate::open::lattice::{default_burn_in, run_replica, OpenRun};
use crate::proved::nearest_f64;
use rug::Rational;

/// The largest `L` of the exact variance of the open current: `2^L` states, a dense
/// fundamental matrix of `4^L` entries and `O(8^L)` work. Measured with
/// `examples/variance_probe` (`T = 200,000`, alpha = 1/3, beta = 3/5, p = 3/4, shared
/// machine): parallel 1.0 s at `L = 8` and 5.1 s at `L = 10`; backward-ordered 13.6 s and
/// random-sequential 23.7 s at `L = 10` (the exact stationary solve included).
pub const VARIANCE_MAX_L: u64 = 10;

/// The largest `L` of the exact variance of the profile's site densities: one
/// fundamental-matrix solve (`O(8^L)`) per site, so `L O(8^L)` work; `L = 8` is well under
/// a second, `L = 10` would be about ten times the current's 5 to 24 s.
pub const PROFILE_VARIANCE_MAX_L: u64 = 8;

/// An open chain to certify at.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenPoint {
    /// The update rule.
    pub rule: OpenRule,
    /// Sites.
    pub l: u64,
    /// The exact rates (the simulator gets the nearest `f64`s).
    pub rates: OpenRates,
}

impl OpenPoint {
    /// A checked open point.
    ///
    /// # Errors
    /// As [`crate::open::check`].
    pub fn new(rule: OpenRule, l: u64, rates: OpenRates) -> Result<OpenPoint, Error> {
        let point = OpenPoint { rule, l, rates };
        point.validate()?;
        Ok(point)
    }

    /// The checks of [`OpenPoint::new`] ([`crate::open::check`], and rates whose nearest
    /// `f64`, the simulator's coin, is positive), for a point built field by field.
    ///
    /// # Errors
    /// As [`crate::open::check`] and [`OpenCoins::from_exact`].
    pub fn validate(&self) -> Result<(), Error> {
        crate::open::check(self.rule, self.l, &self.rates)?;
        OpenCoins::from_exact(&self.rates.alpha, &self.rates.beta, &self.rates.p)?;
        Ok(())
    }

    /// The chain and its exact rates as printed in the certificate, e.g.
    /// `parallel open L=8 alpha=1/3 beta=0.5 p=0.75` (a terminating fraction as its exact
    /// decimal, [`crate::format::exact_rational`]).
    pub fn label(&self) -> String {
        use crate::format::exact_rational as x;
        format!(
            "{} open L={} alpha={} beta={} p={}",
            self.rule,
            self.l,
            x(&self.rates.alpha),
            x(&self.rates.beta),
            x(&self.rates.p)
        )
    }

    /// The `f64` rates `(alpha, beta, p)`, each the nearest to the exact one.
    ///
    /// # Errors
    /// As [`OpenCoins::from_exact`] (a rate that rounds to 0).
    pub fn coins(&self) -> Result<OpenCoins, Error> {
        OpenCoins::from_exact(&self.rates.alpha, &self.rates.beta, &self.rates.p)
    }

    /// The exact current as the nearest `f64`.
    ///
    /// # Errors
    /// [`Error::Unsupported`] beyond the exact range.
    pub fn exact_current(&self) -> Result<f64, Error> {
        match crate::open::current_exact(self.rule, self.l, &self.rates)? {
            Some(j) => Ok(nearest_f64(&j)),
            None => Err(Error::Unsupported {
                reason: format!("{}: no exact current at this L", self.label()),
            }),
        }
    }

    /// The stationary class of the exact kernel as `f64` rows `(local next, next
    /// configuration, exits, probability)` with its law, or the reason there is none
    /// (beyond `max_l`, several closed classes).
    ///
    /// # Errors
    /// As [`crate::open::solver::solve`].
    #[allow(clippy::type_complexity)]
    fn class_rows(
        &self,
        max_l: u64,
        what: &str,
    ) -> Result<Result<(Vec<Vec<(usize, u32, u32, f64)>>, Vec<f64>), String>, Error> {
        if self.l > max_l {
            return Ok(Err(format!(
                "no exact variance of the open {what} at L = {} (the exact kernel takes L <= {max_l})",
                self.l
            )));
        }
        let l = self.l as u32;
        let solution = crate::open::solver::solve(self.rule, l, &self.rates)?;
        let [class] = &solution.classes[..] else {
            return Ok(Err(
                "the chain has several closed classes (the variance depends on the start)".into(),
            ));
        };
        let mut local = vec![usize::MAX; 1 << l];
        for (k, &c) in class.states.iter().enumerate() {
            local[c as usize] = k;
        }
        let rows = class
            .states
            .iter()
            .map(|&c| {
                self.rule
                    .kernel(l, c, &self.rates)
                    .into_iter()
                    .map(|t| {
                        let j = local[t.next as usize];
                        debug_assert!(j != usize::MAX, "a closed class is closed");
                        (j, t.next, t.hops, t.prob.to_f64())
                    })
                    .collect()
            })
            .collect();
        let pi = class.measure.iter().map(Rational::to_f64).collect();
        Ok(Ok((rows, pi)))
    }

    /// The exact variance reference of `S_T / T` for the additive functional with
    /// `reward(next configuration, exits)` per kernel application, over
    /// `kernel_steps` applications.
    #[allow(clippy::type_complexity)]
    fn functional_variance(
        rows: &[Vec<(usize, u32, u32, f64)>],
        pi: &[f64],
        steps: u64,
        kernel_steps: u64,
        reward: &dyn Fn(u32, u32) -> f64,
        what: &str,
        source: String,
    ) -> Result<VarianceReference, Error> {
        use crate::markov::{additive_functional, RewardRow};
        let rows: Vec<RewardRow<f64>> = rows
            .iter()
            .map(|row| {
                row.iter()
                    .map(|&(j, next, hops, q)| (j, reward(next, hops), q))
                    .collect()
            })
            .collect();
        let af = additive_functional(&rows, pi, kernel_steps)?;
        let var = af.variance;
        if var.is_nan() || var < MIN_HOP_VARIANCE {
            return Ok(VarianceReference::Skipped(format!(
                "the {what}'s exact variance {var:.3} is below {MIN_HOP_VARIANCE} (too few distinct values for a chi-square level)"
            )));
        }
        let t = steps as f64;
        Ok(VarianceReference::Exact {
            variance: var / (t * t),
            excess_kurtosis: kernel_steps as f64 * af.fourth_cumulant_rate / (var * var),
            source,
        })
    }

    /// The reference variance of one replica current `J_r = S_T / T` over `steps`
    /// counted steps from the stationary law (module docs, "Variance test"), or the
    /// reason there is none.
    ///
    /// # Errors
    /// As [`crate::open::solver::solve`] and [`crate::markov::additive_functional`].
    pub fn exit_variance(&self, steps: u64) -> Result<VarianceReference, Error> {
        if steps == 0 {
            return Err(Error::out_of_range("steps", 0, "[1, inf)"));
        }
        let (rows, pi) = match self.class_rows(VARIANCE_MAX_L, "current")? {
            Ok(c) => c,
            Err(why) => return Ok(VarianceReference::Skipped(why)),
        };
        let l = self.l as u32;
        let kernel_steps = steps * self.rule.kernel_per_step(l) as u64;
        Self::functional_variance(
            &rows,
            &pi,
            steps,
            kernel_steps,
            &|_, hops| hops as f64,
            "exit count",
            format!("exact open kernel (2^{l} configurations), T = {steps}"),
        )
    }

    /// The reference variance of each site's replica density `N_i / T` (`N_i` the
    /// number of the `T` integer times after which site `i` was occupied) from the
    /// stationary law: the additive functional with reward `tau_i` of the configuration
    /// after each step ([`crate::markov::additive_functional`], kurtosis-corrected as the
    /// current's), for `L <= `[`PROFILE_VARIANCE_MAX_L`]. Skipped (one reason for every
    /// site) beyond it, for chains with several closed classes, and for random-sequential
    /// (its kernel is one elementary update of the `L + 1` of a step, while the profile is
    /// sampled once per step).
    ///
    /// # Errors
    /// As [`crate::open::solver::solve`] and [`crate::markov::additive_functional`].
    pub fn site_variances(&self, steps: u64) -> Result<Vec<VarianceReference>, Error> {
        if steps == 0 {
            return Err(Error::out_of_range("steps", 0, "[1, inf)"));
        }
        let l = self.l as u32;
        let skip_all = |why: String| Ok(vec![VarianceReference::Skipped(why); self.l as usize]);
        if self.rule.kernel_per_step(l) != 1 {
            return skip_all(format!(
                "no exact variance of a {} site density (the kernel is one elementary update; the profile is sampled once per step)",
                self.rule
            ));
        }
        let (rows, pi) = match self.class_rows(PROFILE_VARIANCE_MAX_L, "site density")? {
            Ok(c) => c,
            Err(why) => return skip_all(why),
        };
        (0..l)
            .map(|i| {
                Self::functional_variance(
                    &rows,
                    &pi,
                    steps,
                    steps,
                    &|next, _| ((next >> i) & 1) as f64,
                    "site occupation count",
                    format!(
                        "exact open kernel (2^{l} configurations), occupation of site {}, T = {steps}",
                        i + 1
                    ),
                )
            })
            .collect()
    }

    /// The current checkpoint and, with `profiles` (one vector of `L` site densities per
    /// replica), one checkpoint per site.
    ///
    /// # Errors
    /// As [`OpenPoint::exact_current`] and [`crate::open::profile_exact`];
    /// [`Error::Data`] for a profile of the wrong length.
    pub fn checkpoints(
        &self,
        currents: Vec<f64>,
        profiles: Option<&[Vec<f64>]>,
    ) -> Result<Vec<Checkpoint>, Error> {
        let base = |label: String, target: f64, range: (f64, f64), replicas: Vec<f64>| {
            Checkpoint {
            label,
            target,
            target_bound: 0.0,
            range,
            out_of_range: RangePolicy::BadInput,
            method: Method::StudentT,
            replicas,
            velocity_scale: 1.0,
            real_world: None,
            resolution: None,
            steps: None,
            max_bias: super::DEFAULT_MAX_BIAS,
            variance: VarianceReference::Skipped(
                "no variance reference for a site density (its exact variance needs the counted steps T: integer exits,steps columns)"
                    .into(),
            ),
            burn_in_advice: None,
        }
        };
        let mut out = vec![base(
            format!("{} current", self.label()),
            self.exact_current()?,
            (0.0, self.rule.max_exits_per_step(self.l) as f64),
            currents,
        )];
        if let Some(profiles) = profiles {
            let exact = crate::open::profile_exact(self.rule, self.l, &self.rates)?;
            if let Some((r, bad)) = profiles
                .iter()
                .enumerate()
                .find(|(_, v)| v.len() as u64 != self.l)
            {
                return Err(Error::Data {
                    reason: format!(
                        "{}: replica {r} has a profile of {} sites, expected L = {}",
                        self.label(),
                        bad.len(),
                        self.l
                    ),
                });
            }
            for (i, target) in exact.iter().enumerate() {
                out.push(base(
                    format!("{} site {} density", self.label(), i + 1),
                    nearest_f64(target),
                    (0.0, 1.0),
                    profiles.iter().map(|v| v[i]).collect(),
                ));
            }
        }
        Ok(out)
    }
}

/// What an open simulator is asked to run for one replica.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenReplica<'a> {
    /// The chain.
    pub point: &'a OpenPoint,
    /// `(alpha, beta, p)` as the nearest `f64`s.
    pub rates: (f64, f64, f64),
    /// Uncounted steps first.
    pub burn_in: u64,
    /// Counted steps `T`.
    pub steps: u64,
    /// `replica_seed(master, index)`.
    pub seed: u64,
    /// Whether the profile is asked for.
    pub profile: bool,
}

/// An open-chain simulator to certify: runs one replica and returns its exits over the
/// counted steps and, when `replica.profile`, the per-site occupation counts over the
/// `T` integer times ([`OpenRun`]), or the reason it cannot, which [`certify_open`]
/// passes on. Closures `FnMut(&OpenReplica) -> OpenRun` implement it (they cannot fail).
pub trait OpenSimulator {
    /// Runs one replica.
    ///
    /// # Errors
    /// The simulator's reason for refusing the replica, naming the values.
    fn run(&mut self, replica: &OpenReplica<'_>) -> Result<OpenRun, Error>;
}

impl<F: FnMut(&OpenReplica<'_>) -> OpenRun> OpenSimulator for F {
    fn run(&mut self, replica: &OpenReplica<'_>) -> Result<OpenRun, Error> {
        Ok(self(replica))
    }
}

/// The crate's open reference lattice as an [`OpenSimulator`].
#[derive(Clone, Copy, Debug, Default)]
pub struct OpenReferenceLattice;

impl OpenSimulator for OpenReferenceLattice {
    /// The chain and the rates checked ([`OpenChain::empty`], [`OpenCoins::new`]): a
    /// replica built by hand with a bad length or rate gets their error, not a panic.
    fn run(&mut self, r: &OpenReplica<'_>) -> Result<OpenRun, Error> {
        let mut chain = OpenChain::empty(r.point.l)?;
        let coins = OpenCoins::new(r.rates.0, r.rates.1, r.rates.2)?;
        Ok(run_replica(
            r.point.rule,
            &mut chain,
            &coins,
            r.steps,
            r.burn_in,
            r.seed,
            r.profile,
        ))
    }
}

/// Runs `simulator` at every point with `budget` (burn-in [`default_burn_in`] when
/// `None`) and certifies the currents (mean, and spread against
/// [`OpenPoint::exit_variance`]), and with `profile` the site densities, at family-wise
/// `alpha`.
///
/// # Errors
/// Zero steps, too few replicas, a replica with the wrong number of counted steps, no
/// exact target.
pub fn certify_open<S: OpenSimulator + ?Sized>(
    simulator: &mut S,
    points: &[OpenPoint],
    budget: &Budget,
    master_seed: u64,
    alpha: f64,
    profile: bool,
) -> Result<Certificate, Error> {
    if budget.steps == 0 {
        return Err(Error::out_of_range("steps", 0, "[1, inf)"));
    }
    // Every point is checked before the first replica runs.
    for point in points {
        point.validate()?;
        crate::lattice::open::check_chain_length(point.l)?;
    }
    let mut checkpoints = Vec::new();
    for point in points {
        let coins = (
            nearest_f64(&point.rates.alpha),
            nearest_f64(&point.rates.beta),
            nearest_f64(&point.rates.p),
        );
        let burn_in = budget.burn_in.unwrap_or_else(|| default_burn_in(point.l));
        let mut currents = Vec::with_capacity(budget.replicas);
        let mut profiles = Vec::with_capacity(budget.replicas);
        for index in 0..budget.replicas {
            let replica = OpenReplica {
                point,
                rates: coins,
                burn_in,
                steps: budget.steps,
                seed: replica_seed(master_seed, index as u64),
                profile,
            };
            let run = simulator.run(&replica)?;
            if run.steps != budget.steps {
                return Err(Error::Data {
                    reason: format!(
                        "{}: replica {index} counted {} steps, {} asked",
                        point.label(),
                        run.steps,
                        budget.steps
                    ),
                });
            }
            currents.push(nearest_f64(&Rational::from((run.exits, run.steps))));
            if profile {
                profiles.push(run.profile());
            }
        }
        let one = 1.0 / budget.steps as f64;
        let variance = point.exit_variance(budget.steps)?;
        let sites = if profile {
            point.site_variances(budget.steps)?
        } else {
            Vec::new()
        };
        for (k, mut c) in point
            .checkpoints(currents, profile.then_some(&profiles[..]))?
            .into_iter()
            .enumerate()
        {
            if k == 0 {
                c.variance = variance.clone();
            } else {
                c.variance = sites[k - 1].clone();
            }
            c.out_of_range = RangePolicy::Reject;
            c.resolution = Some(one);
            c.steps = Some(budget.steps);
            c.max_bias = budget.max_bias;
            checkpoints.push(c);
        }
    }
    certify_checkpoints(&checkpoints, alpha)
}

/// Replica currents read from CSV ([`read_open_currents`]).
#[derive(Clone, Debug, PartialEq)]
pub struct OpenCurrents {
    /// One current (exits per full step) per replica, in file order.
    pub currents: Vec<f64>,
    /// The counted steps `T` when every row gave the same integer `steps` (the
    /// `exits,steps` form); `None` for the `current` form or differing `T`.
    pub steps: Option<u64>,
}

/// Reads open-chain replica currents from CSV: a header with integer `exits` and `steps`
/// columns (current `exits / steps`, preferred when present: `T` is then known), or a
/// `current` column (exits per full step); other columns are ignored; one row per
/// independent replica (`simulate --boundary open` writes both forms).
///
/// # Errors
/// [`Error::Data`] naming the line and the cell as written: no header, neither form's
/// columns, no rows, a current that is not a finite number, exits or steps that are not
/// non-negative integers, zero steps.
pub fn read_open_currents<R: std::io::Read>(reader: R) -> Result<OpenCurrents, Error> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let bad = |reason: String| Error::Data { reason };
    let header = r
        .headers()
        .map_err(|e| bad(format!("cannot read the CSV header: {e}")))?
        .clone();
    let find = |name: &str| header.iter().position(|h| h == name);
    enum Form {
        Current(usize),
        Counts(usize, usize),
    }
    let form = match (find("current"), find("exits"), find("steps")) {
        (_, Some(e), Some(s)) => Form::Counts(e, s),
        (Some(c), _, _) => Form::Current(c),
        _ => {
            return Err(bad(format!(
                "expected a `current` column or `exits` and `steps` columns; the header is `{}`",
                header.iter().collect::<Vec<_>>().join(",")
            )))
        }
    };
    let mut currents = Vec::new();
    let mut all_steps: Option<Option<u64>> = None;
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| bad(format!("line {line}: {e}")))?;
        let cell = |k: usize, what: &str| {
            rec.get(k)
                .ok_or_else(|| bad(format!("line {line}: no `{what}` cell")))
        };
        match form {
            Form::Current(c) => {
                let text = cell(c, "current")?;
                let v: f64 = text
                    .parse()
                    .map_err(|_| bad(format!("line {line}: current {text:?} is not a number")))?;
                if !v.is_finite() {
                    return Err(bad(format!("line {line}: current {text:?} is not finite")));
                }
                currents.push(v);
            }
            Form::Counts(e, s) => {
                let int = |k: usize, what: &str| -> Result<u64, Error> {
                    let text = cell(k, what)?;
                    text.parse::<u64>().map_err(|_| {
                        bad(format!(
                            "line {line}: {what} {text:?} is not a non-negative integer"
                        ))
                    })
                };
                let (exits, steps) = (int(e, "exits")?, int(s, "steps")?);
                if steps == 0 {
                    return Err(bad(format!(
                        "line {line}: steps \"0\": at least one step is needed"
                    )));
                }
                currents.push(nearest_f64(&Rational::from((exits, steps))));
                all_steps = Some(match all_steps {
                    None => Some(steps),
                    Some(t) if t == Some(steps) => t,
                    Some(_) => None,
                });
            }
        }
    }
    if currents.is_empty() {
        return Err(bad("no replica rows after the header".into()));
    }
    Ok(OpenCurrents {
        currents,
        steps: all_steps.flatten(),
    })
}

/// Reads density profiles from CSV rows `replica,site,density` (a header naming those
/// three columns; other columns ignored): replica `0..replicas`, site `1..=l`, every pair
/// exactly once, density a finite number. Returns one vector of `l` densities per replica.
///
/// # Errors
/// [`Error::Data`] naming the line and the cell as written: missing columns, a replica or
/// site out of range, a pair given twice or missing, a density that is not a finite
/// number.
pub fn read_open_profiles<R: std::io::Read>(
    reader: R,
    l: u64,
    replicas: usize,
) -> Result<Vec<Vec<f64>>, Error> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let bad = |reason: String| Error::Data { reason };
    let header = r
        .headers()
        .map_err(|e| bad(format!("cannot read the profile CSV header: {e}")))?
        .clone();
    let col = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            bad(format!(
                "the profile needs `replica,site,density` columns; the header is `{}`",
                header.iter().collect::<Vec<_>>().join(",")
            ))
        })
    };
    let (cr, cs, cd) = (col("replica")?, col("site")?, col("density")?);
    let mut out: Vec<Vec<Option<f64>>> = vec![vec![None; l as usize]; replicas];
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| bad(format!("line {line}: {e}")))?;
        let cell = |k: usize, what: &str| {
            rec.get(k)
                .ok_or_else(|| bad(format!("line {line}: no `{what}` cell")))
        };
        let (rt, st, dt) = (
            cell(cr, "replica")?,
            cell(cs, "site")?,
            cell(cd, "density")?,
        );
        let replica: usize = rt
            .parse()
            .ok()
            .filter(|&x| x < replicas)
            .ok_or_else(|| {
                bad(format!(
                    "line {line}: replica {rt:?} is not one of 0..{replicas} (the replicas of the current file)"
                ))
            })?;
        let site: u64 = st
            .parse()
            .ok()
            .filter(|&x| (1..=l).contains(&x))
            .ok_or_else(|| bad(format!("line {line}: site {st:?} is not one of 1..={l}")))?;
        let density: f64 = dt
            .parse()
            .map_err(|_| bad(format!("line {line}: density {dt:?} is not a number")))?;
        if !density.is_finite() {
            return Err(bad(format!("line {line}: density {dt:?} is not finite")));
        }
        let slot = &mut out[replica][site as usize - 1];
        if slot.is_some() {
            return Err(bad(format!(
                "line {line}: replica {rt}, site {st} is given twice"
            )));
        }
        *slot = Some(density);
    }
    out.into_iter()
        .enumerate()
        .map(|(r, v)| {
            v.iter()
                .enumerate()
                .map(|(i, d)| {
                    d.ok_or_else(|| {
                        bad(format!(
                            "the profile has no row for replica {r}, site {}",
                            i + 1
                        ))
                    })
                })
                .collect()
        })
        .collect()
}

/// Certifies measured open-chain replicas (the `certify --boundary open` CLI): the
/// currents against the exact `J_L` (mean test, and with `T` known the variance test of
/// [`OpenPoint::exit_variance`] and the one-exit resolution `1/T`), and with `profiles`
/// every site density against the exact `<tau_i>` (with `T` known, also its spread against
/// [`OpenPoint::site_variances`]), in one Holm family at `alpha`, with
/// the power gate at `max_bias`. A current or density outside its physical range is bad
/// input.
///
/// # Errors
/// As [`OpenPoint::checkpoints`], [`OpenPoint::exit_variance`] and
/// [`certify_checkpoints`].
pub fn certify_open_replicas(
    point: &OpenPoint,
    currents: OpenCurrents,
    profiles: Option<&[Vec<f64>]>,
    alpha: f64,
    max_bias: f64,
) -> Result<Certificate, Error> {
    let variance = match currents.steps {
        Some(t) => point.exit_variance(t)?,
        None => VarianceReference::Skipped(
            "the counted steps T are not known (give integer exits,steps columns or --steps)"
                .into(),
        ),
    };
    let sites = match (currents.steps, profiles) {
        (Some(t), Some(_)) => point.site_variances(t)?,
        _ => Vec::new(),
    };
    let mut checkpoints = point.checkpoints(currents.currents, profiles)?;
    for (k, c) in checkpoints.iter_mut().enumerate() {
        if k == 0 {
            c.variance = variance.clone();
        } else if let Some(v) = sites.get(k - 1) {
            c.variance = v.clone();
        }
        if let Some(t) = currents.steps {
            c.resolution = Some(1.0 / t as f64);
            c.steps = Some(t);
        }
        c.max_bias = max_bias;
    }
    certify_checkpoints(&checkpoints, alpha)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certify::exact_parts as exact;
    use crate::certify::{Verdict, DEFAULT_MAX_BIAS};

    fn rates(a: (i64, i64), b: (i64, i64), p: (i64, i64)) -> OpenRates {
        OpenRates {
            alpha: Rational::from(a),
            beta: Rational::from(b),
            p: Rational::from(p),
        }
    }

    /// A chain written out by hand: `moves[x]` = `(next, exits, probability)`.
    type Moves = Vec<Vec<(usize, u32, f64)>>;

    /// The stationary law of `moves` by power iteration (the hand chains are aperiodic).
    fn stationary(moves: &Moves) -> Vec<f64> {
        let n = moves.len();
        let mut pi = vec![1.0 / n as f64; n];
        for _ in 0..20_000 {
            let mut next = vec![0.0; n];
            for (x, row) in moves.iter().enumerate() {
                for &(y, _, q) in row {
                    next[y] += pi[x] * q;
                }
            }
            pi = next;
        }
        pi
    }

    /// The exact law of `S_T = sum_t reward(next_t, exits_t)` over `t` steps from the
    /// stationary law, by dynamic programming over (configuration, S): its variance and
    /// fourth cumulant (the reference of [`OpenPoint::exit_variance`] and
    /// [`OpenPoint::site_variances`], independent of `markov::additive_functional`).
    fn cumulants(moves: &Moves, t: usize, reward: &dyn Fn(usize, u32) -> usize) -> (f64, f64) {
        let n = moves.len();
        let pi = stationary(moves);
        let mut dist = vec![vec![0.0; t + 1]; n];
        for x in 0..n {
            dist[x][0] = pi[x];
        }
        for _ in 0..t {
            let mut next = vec![vec![0.0; t + 1]; n];
            for (x, row) in moves.iter().enumerate() {
                for (s, &w) in dist[x].iter().enumerate() {
                    if w == 0.0 {
                        continue;
                    }
                    for &(y, e, q) in row {
                        next[y][s + reward(y, e)] += w * q;
                    }
                }
            }
            dist = next;
        }
        let law: Vec<f64> = (0..=t).map(|s| dist.iter().map(|d| d[s]).sum()).collect();
        let mean: f64 = law.iter().enumerate().map(|(s, w)| s as f64 * w).sum();
        let m = |k: i32| -> f64 {
            law.iter()
                .enumerate()
                .map(|(s, w)| (s as f64 - mean).powi(k) * w)
                .sum()
        };
        let (m2, m4) = (m(2), m(4));
        (m2, m4 - 3.0 * m2 * m2)
    }

    fn close(x: f64, want: f64, rel: f64) -> bool {
        (x - want).abs() <= rel * want.abs()
    }

    /// Parallel, L = 2, by hand (DESIGN.md 2.8: every move decided on the time-t
    /// configuration): configurations as bits (bit 0 = site 1), alpha = 1/3, beta = 3/5,
    /// p = 3/4.
    fn parallel_two_sites() -> Moves {
        let (a, b, p) = (1.0 / 3.0, 0.6, 0.75);
        vec![
            // 00: entry
            vec![(0b01, 0, a), (0b00, 0, 1.0 - a)],
            // site 1 occupied, 2 empty: the hop (the entry is blocked)
            vec![(0b10, 0, p), (0b01, 0, 1.0 - p)],
            // site 2 occupied, 1 empty: entry and exit independently
            vec![
                (0b01, 1, a * b),
                (0b11, 0, a * (1.0 - b)),
                (0b00, 1, (1.0 - a) * b),
                (0b10, 0, (1.0 - a) * (1.0 - b)),
            ],
            // both occupied: the exit only (the hop is blocked at time t)
            vec![(0b01, 1, b), (0b11, 0, 1.0 - b)],
        ]
    }

    #[test]
    fn the_exact_variances_are_those_of_the_chain_written_by_hand() {
        // exit_variance's doc: Var J_r = Var(S_T) / T^2 and the excess kurtosis
        // T c_4 / Var(S_T)^2, S_T the exits over T counted steps from the stationary law;
        // site_variances: the same for the occupation count of each site after each step.
        // Reference: the exact law of S_T by dynamic programming over the hand-written
        // chain (f64). The variance is exact at every T (1e-9 relative); the kurtosis uses
        // the fourth cumulant's rate c_4 (checked below against the DP's). T is large
        // enough that Var(S_T) is above MIN_HOP_VARIANCE (below it the test is skipped).
        let pt = OpenPoint::new(OpenRule::Parallel, 2, rates((1, 3), (3, 5), (3, 4))).unwrap();
        let moves = parallel_two_sites();
        for t in [2500usize, 4001] {
            let (var, _, source) = exact(pt.exit_variance(t as u64).unwrap());
            let (v, _) = cumulants(&moves, t, &|_, e| e as usize);
            let tt = (t * t) as f64;
            assert!(close(var * tt, v, 1e-9), "T = {t}: {} vs {v}", var * tt);
            assert!(source.contains(&format!("T = {t}")), "{source}");
            let sites = pt.site_variances(t as u64).unwrap();
            assert_eq!(sites.len(), 2);
            for (i, s) in sites.into_iter().enumerate() {
                let (var, _, source) = exact(s);
                let (v, _) = cumulants(&moves, t, &|y, _| (y >> i) & 1);
                assert!(close(var * tt, v, 1e-9), "site {}, T = {t}", i + 1);
                assert!(
                    source.contains(&format!("occupation of site {}", i + 1)),
                    "{source}"
                );
            }
        }
        // The kurtosis is T c_4 / Var(S_T)^2 with c_4 the fourth cumulant's rate: the
        // reference rate is the growth of kappa_4(S_T) from T to 2T, which cancels its
        // constant boundary term (kappa_4(S_T) = T c_4 + b + exponentially small).
        let t = 2500usize;
        for (what, reward) in [
            (
                "exits",
                &(|_: usize, e: u32| e as usize) as &dyn Fn(usize, u32) -> usize,
            ),
            ("site 2", &|y: usize, _: u32| (y >> 1) & 1),
        ] {
            let (_, k4_t) = cumulants(&moves, t, reward);
            let (_, k4_2t) = cumulants(&moves, 2 * t, reward);
            let want = (k4_2t - k4_t) / t as f64;
            let reference = if what == "exits" {
                pt.exit_variance(t as u64).unwrap()
            } else {
                pt.site_variances(t as u64).unwrap().remove(1)
            };
            let (var, kurt, _) = exact(reference);
            let var_s = var * (t * t) as f64;
            let c4 = kurt * var_s * var_s / t as f64;
            assert!(close(c4, want, 1e-6), "{what}: c_4 = {c4} vs {want}");
        }
    }

    #[test]
    fn the_exit_count_is_the_reward_even_when_the_site_stays_occupied() {
        // Backward-ordered, L = 1 (exit first, then the entry, module docs of its room):
        // an occupied site can lose its particle and take a new one in the same step, an
        // exit without a change of configuration. By hand, alpha = 1/3, beta = 3/5:
        let (a, b) = (1.0 / 3.0, 0.6);
        let moves: Moves = vec![
            vec![(1, 0, a), (0, 0, 1.0 - a)],
            vec![(1, 1, b * a), (1, 0, 1.0 - b), (0, 1, b * (1.0 - a))],
        ];
        let pt =
            OpenPoint::new(OpenRule::BackwardOrdered, 1, rates((1, 3), (3, 5), (3, 4))).unwrap();
        for t in [2500usize, 4001] {
            let (var, _, _) = exact(pt.exit_variance(t as u64).unwrap());
            let (v, _) = cumulants(&moves, t, &|_, e| e as usize);
            assert!(close(var * (t * t) as f64, v, 1e-9), "T = {t}");
        }
        // Random-sequential, L = 1 (DESIGN.md 2.8): a step is L + 1 = 2 elementary
        // updates, each picking the entry or the exit bond with probability 1/2; the
        // variance of the exits over T steps is that of 2 T elementary updates.
        let moves: Moves = vec![
            vec![(1, 0, a / 2.0), (0, 0, 1.0 - a / 2.0)],
            vec![(0, 1, b / 2.0), (1, 0, 1.0 - b / 2.0)],
        ];
        let pt =
            OpenPoint::new(OpenRule::RandomSequential, 1, rates((1, 3), (3, 5), (3, 4))).unwrap();
        for t in [2500usize, 4001] {
            let (var, _, _) = exact(pt.exit_variance(t as u64).unwrap());
            let (v, _) = cumulants(&moves, 2 * t, &|_, e| e as usize);
            assert!(close(var * (t * t) as f64, v, 1e-9), "T = {t}");
        }
        // Its profile is sampled once per step, its kernel is one update: no exact site
        // variance, one reason per site.
        let sites = pt.site_variances(4001).unwrap();
        assert_eq!(sites.len(), 1);
        assert!(
            matches!(&sites[0], VarianceReference::Skipped(why) if why.contains("elementary update")),
            "{sites:?}"
        );
    }

    #[test]
    fn checkpoints_are_labelled_with_the_chain_and_its_rates_as_given() {
        // The certificate's rows name the chain: rule, L and the exact rates printed
        // exactly (`format::exact_rational`: a terminating fraction as its decimal), then
        // what the row tests.
        let pt = OpenPoint::new(OpenRule::Parallel, 8, rates((1, 3), (1, 2), (3, 4))).unwrap();
        let name = "parallel open L=8 alpha=1/3 beta=0.5 p=0.75";
        assert_eq!(pt.label(), name);
        let profiles = vec![vec![0.5; 8]; 3];
        let cps = pt.checkpoints(vec![0.2; 3], Some(&profiles)).unwrap();
        assert_eq!(cps.len(), 9);
        assert_eq!(cps[0].label, format!("{name} current"));
        assert_eq!(cps[8].label, format!("{name} site 8 density"));
    }

    #[test]
    fn the_exact_variances_stop_at_their_documented_lengths() {
        // PROFILE_VARIANCE_MAX_L = 8: the site densities of a chain of 8 sites get their
        // exact variance, 9 sites are skipped naming the limit.
        let r = || rates((1, 3), (3, 5), (3, 4));
        let at = OpenPoint::new(OpenRule::Parallel, PROFILE_VARIANCE_MAX_L, r()).unwrap();
        let sites = at.site_variances(100_000).unwrap();
        assert_eq!(sites.len(), 8);
        for s in sites {
            assert!(matches!(s, VarianceReference::Exact { .. }), "{s:?}");
        }
        let beyond = OpenPoint::new(OpenRule::Parallel, PROFILE_VARIANCE_MAX_L + 1, r()).unwrap();
        let sites = beyond.site_variances(100_000).unwrap();
        assert_eq!(sites.len(), 9);
        for s in sites {
            match s {
                VarianceReference::Skipped(why) => assert!(why.contains("L <= 8"), "{why}"),
                other => panic!("expected a skip: {other:?}"),
            }
        }
    }

    /// Rule-184 (p = 1) with alpha = beta = 1 on two sites is deterministic: by hand, the
    /// closed class is the 2-cycle `site 1 occupied -> site 2 occupied (+ an entry) -> ...`
    /// with one exit every two steps, J = 1/2, and T = 1000 steps from either state give
    /// exactly 500 exits (exact variance 0: no variance test).
    fn deterministic_point() -> OpenPoint {
        OpenPoint::new(OpenRule::Rule184, 2, rates((1, 1), (1, 1), (1, 1))).unwrap()
    }

    #[test]
    fn identical_replicas_are_judged_at_the_one_exit_resolution() {
        // Checkpoint::resolution: identical replicas (standard error 0) are certified
        // within one exit (1/T) of the exact current and rejected beyond it. A simulator
        // two exits off in every replica must not be certified.
        let pt = deterministic_point();
        assert_eq!(pt.exact_current().unwrap(), 0.5);
        // A variance of 0 has no chi-square level: skipped, with the reason.
        match pt.exit_variance(1000).unwrap() {
            VarianceReference::Skipped(why) => assert!(why.contains("below"), "{why}"),
            other => panic!("expected a skip: {other:?}"),
        }
        let budget = Budget {
            replicas: 12,
            steps: 1000,
            burn_in: Some(0),
            max_bias: DEFAULT_MAX_BIAS,
        };
        let verdict = |exits: u64| {
            let mut sim = |r: &OpenReplica<'_>| OpenRun {
                exits,
                steps: r.steps,
                occupation: Vec::new(),
            };
            let cert =
                certify_open(&mut sim, std::slice::from_ref(&pt), &budget, 7, 1e-6, false).unwrap();
            cert.results[0].verdict
        };
        assert_eq!(verdict(500), Verdict::Certified);
        assert_eq!(verdict(502), Verdict::Rejected);
        assert_eq!(verdict(498), Verdict::Rejected);
        // The same through measured currents with T known (the CLI's path).
        let measured = |c: f64, steps: Option<u64>| {
            let currents = OpenCurrents {
                currents: vec![c; 12],
                steps,
            };
            certify_open_replicas(&pt, currents, None, 1e-6, DEFAULT_MAX_BIAS)
                .unwrap()
                .results[0]
                .verdict
        };
        assert_eq!(measured(0.5, Some(1000)), Verdict::Certified);
        assert_eq!(measured(0.502, Some(1000)), Verdict::Rejected);
    }

    #[test]
    fn read_errors_name_the_line_of_the_file() {
        // Line 1 is the header, so the second replica row is line 3.
        let err = read_open_currents("exits,steps\n5,10\n6,x\n".as_bytes())
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 3") && err.contains("\"x\""), "{err}");
        let err = read_open_currents("current\n0.5\n0.25\ninf\n".as_bytes())
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 4"), "{err}");
        // Rows with the same T give T; rows with different T give none (no variance
        // test), in either order.
        let same = read_open_currents("exits,steps\n5,10\n6,10\n".as_bytes()).unwrap();
        assert_eq!(same.steps, Some(10));
        assert_eq!(same.currents, vec![0.5, 0.6]);
        for text in [
            "exits,steps\n5,10\n6,20\n",
            "exits,steps\n5,10\n6,20\n7,10\n",
        ] {
            assert_eq!(
                read_open_currents(text.as_bytes()).unwrap().steps,
                None,
                "{text}"
            );
        }
        let err = read_open_profiles("replica,site,density\n0,1,0.5\n0,2,x\n".as_bytes(), 2, 1)
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 3"), "{err}");
    }

    #[test]
    fn profile_rows_must_name_a_replica_of_the_current_file_and_a_site_of_the_chain() {
        // Replicas 0..replicas and sites 1..=L (read_open_profiles' doc): the first
        // number beyond either end is refused naming it, not taken (or a panic).
        let read = |text: &str| read_open_profiles(text.as_bytes(), 2, 2);
        let ok = read("replica,site,density\n0,1,0.1\n0,2,0.2\n1,1,0.3\n1,2,0.4\n").unwrap();
        assert_eq!(ok, vec![vec![0.1, 0.2], vec![0.3, 0.4]]);
        for (text, needle) in [
            ("replica,site,density\n2,1,0.5\n", "replica \"2\""),
            ("replica,site,density\n0,3,0.5\n", "site \"3\""),
            ("replica,site,density\n0,0,0.5\n", "site \"0\""),
            ("replica,site,density\n0,1,0.5\n0,1,0.5\n", "given twice"),
            (
                "replica,site,density\n0,1,0.5\n0,2,0.5\n1,1,0.5\n",
                "replica 1, site 2",
            ),
        ] {
            let err = read(text).unwrap_err().to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
    }

    #[test]
    fn each_site_is_tested_against_its_own_exact_variance() {
        // certify_open_replicas with T known: the current row carries the exit count's
        // variance test, site i's row the occupation count of site i (its source names
        // the site). Measured values with some spread (not a real run: only the
        // assignment of the references is checked here).
        let pt = OpenPoint::new(OpenRule::Parallel, 3, rates((1, 3), (3, 5), (3, 4))).unwrap();
        let t = 4001;
        let currents = OpenCurrents {
            currents: (0..12).map(|i| 0.2 + 0.001 * (i % 3) as f64).collect(),
            steps: Some(t),
        };
        let profiles: Vec<Vec<f64>> = (0..12)
            .map(|i| {
                (1..=3)
                    .map(|s| 0.1 * s as f64 + 0.001 * (i % 2) as f64)
                    .collect()
            })
            .collect();
        let cert =
            certify_open_replicas(&pt, currents, Some(&profiles), 1e-6, DEFAULT_MAX_BIAS).unwrap();
        assert_eq!(cert.results.len(), 4);
        let source = |k: usize| {
            cert.results[k]
                .variance_test
                .as_ref()
                .unwrap_or_else(|| panic!("row {k}: no variance test"))
                .source
                .clone()
        };
        assert!(
            source(0).contains(&format!("configurations), T = {t}")),
            "{}",
            source(0)
        );
        for k in 1..=3 {
            assert!(
                source(k).contains(&format!("occupation of site {k}, T = {t}")),
                "{}",
                source(k)
            );
        }
    }
}
