//! The Nagel-Schreckenberg family on a ring (DESIGN.md section 2.9): cars of velocity
//! `0..=vmax`, all updated in parallel, with optional slow-to-start.
//!
//! # Formula
//! Each time step, every car, from the state at the start of the step:
//! 1. accelerates, `v = min(v + 1, vmax)`;
//! 2. brakes to the gap, `v = min(v, gap)` (`gap` = empty cells ahead);
//! 3. with probability `p_brake` (or `p0` when its velocity was 0 at the start of the
//!    step: slow-to-start, Barlovic, Rajewsky, Schadschneider, Schreckenberg, Eur. Phys.
//!    J. B 5 (1998) 793) slows down, `v = max(v - 1, 0)`;
//! 4. moves `x += v`.
//!
//! The hop count of a step is `sum v` (cells advanced); flow `J = E[sum v] / L` per step
//! per cell, velocity `J L / N` (Nagel and Schreckenberg, J. Phys. I 2 (1992) 2221).
//!
//! Known exactly:
//! - `vmax = 1` with `p0 = p_brake` is the [`parallel`](super::parallel) rule with hop
//!   probability `p = 1 - p_brake` (checked exactly in `tests/nasch_exact.rs`).
//! - `p_brake = 0` (and `p0 = 0`) is deterministic; after a finite transient every step
//!   makes [`deterministic_hops`] `= min(vmax N, L - N)` hops (checked from every start of
//!   the rings L <= 6 and every start at rest of L <= 12 in `tests/nasch_exact.rs`, which
//!   also measures the transient: at most `L - 2` steps there; a measured bound, not a
//!   proved one).
//! - Otherwise there is no closed form: the exact chain of small rings
//!   ([`exact`], feature `mpfr`) and the reference lattice ([`NaschRing`]) are the
//!   oracle.
//!
//! The state is not one bit per cell, so the rule has its own state type ([`NaschRing`]:
//! positions and velocities) and does not implement [`RingLaw`](super::RingLaw).
//!
//! # Random numbers (value-stable)
//! One step draws, for the cars in index order (car 0 is the car placed first, in the
//! lowest cell; indices follow the cars, which never overtake), one `next_u64` per car
//! whose velocity after step 2 is positive and whose brake probability is positive: it
//! slows down when the draw is below `q 2^64` ([`BrakeCoin`]). Nothing else is drawn.
//!
//! # Examples
//! ```
//! use asep_oracle::models::nasch::{Nasch, NaschRing};
//! use asep_oracle::lattice::replica_rng;
//! let rule = Nasch::new(5, 0.25, None).unwrap();
//! let mut ring = NaschRing::megajam(100, 20).unwrap();
//! let mut rng = replica_rng(1);
//! let hops: u64 = (0..1000).map(|_| ring.step(&rule, &mut rng)).sum();
//! assert!(hops <= 1000 * 80); // at most L - N cells per step
//! ```

use crate::error::Error;
use crate::lattice::{uniform_below, MAX_CELLS};
use rand::Rng;

#[cfg(feature = "mpfr")]
pub mod exact;

/// The largest `vmax` accepted (velocities are `u32`; on a ring of `L` cells a car never
/// exceeds `L - 1`, so a larger `vmax` acts as `L - 1`).
pub const MAX_VMAX: u32 = u32::MAX;

fn reducible_note(what: &str) -> String {
    format!("[0, 1) (at {what} = 1 a stopped car never restarts: the chain is reducible)")
}

/// Checks `vmax` in `1..=MAX_VMAX`.
///
/// # Errors
/// [`Error::OutOfRange`] naming the value (`vmax = 0` has no motion).
pub fn check_vmax(vmax: u64) -> Result<u32, Error> {
    if vmax == 0 || vmax > MAX_VMAX as u64 {
        return Err(Error::out_of_range(
            "vmax",
            vmax,
            &format!("[1, {MAX_VMAX}] (vmax = 0: no car ever moves)"),
        ));
    }
    Ok(vmax as u32)
}

/// The parameters of a Nagel-Schreckenberg rule, with `f64` probabilities (the lattice's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nasch {
    vmax: u32,
    p_brake: f64,
    p0: Option<f64>,
}

impl Nasch {
    /// The rule with `vmax >= 1`, `p_brake` in `[0, 1)` and, for slow-to-start, `p0` in
    /// `[0, 1)` (`None`: every car brakes with `p_brake`).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the value: `vmax = 0`, a probability that is NaN,
    /// negative, or 1 or more.
    pub fn new(vmax: u64, p_brake: f64, p0: Option<f64>) -> Result<Nasch, Error> {
        let vmax = check_vmax(vmax)?;
        let ok = |x: f64| (0.0..1.0).contains(&x);
        if !ok(p_brake) {
            return Err(Error::out_of_range(
                "p_brake",
                p_brake,
                &reducible_note("p_brake"),
            ));
        }
        if let Some(q) = p0 {
            if !ok(q) {
                return Err(Error::out_of_range("p0", q, &reducible_note("p0")));
            }
        }
        Ok(Nasch { vmax, p_brake, p0 })
    }
    /// `vmax`.
    pub fn vmax(&self) -> u32 {
        self.vmax
    }
    /// `p_brake`.
    pub fn p_brake(&self) -> f64 {
        self.p_brake
    }
    /// `p0` as given (`None` without slow-to-start).
    pub fn p0(&self) -> Option<f64> {
        self.p0
    }
    /// The brake probability of a car whose velocity was `v_start` at the start of the
    /// step: `p0` when `v_start = 0` and slow-to-start is on, `p_brake` otherwise.
    pub fn brake_probability(&self, v_start: u32) -> f64 {
        match self.p0 {
            Some(q) if v_start == 0 => q,
            _ => self.p_brake,
        }
    }
    /// `true` when no coin is ever tossed (`p_brake = 0` and `p0` absent or 0).
    pub fn is_deterministic(&self) -> bool {
        self.p_brake == 0.0 && self.p0.unwrap_or(0.0) == 0.0
    }
}

/// `min(vmax N, L - N)`: the hops of every step of the deterministic rule
/// (`p_brake = p0 = 0`) after its transient.
///
/// # Formula
/// `J = min(vmax N, L - N) / L` (DESIGN.md 2.9): free flow (every car at `vmax`) when
/// the gaps allow it, otherwise every empty cell is crossed once per step (`sum v =
/// sum gap`). Each step makes at most this many hops from any state (`v <= vmax`,
/// `v <= gap`, `sum gap = L - N`), so it is also the physical bound of a replica flow.
pub fn deterministic_hops(vmax: u32, l: u64, n: u64) -> u64 {
    (vmax as u64).saturating_mul(n).min(l.saturating_sub(n))
}

/// The default burn-in of a lattice replica started from [`NaschRing::megajam`]:
/// `ceil(L^1.5) + 10 L` steps.
///
/// # Formula
/// There is no exact stationary sampler, so every replica relaxes first. Measured with
/// `examples/nasch_relaxation.rs` (400 replicas from the megajam, vmax = 5, p_brake =
/// 1/4, windows of `L` steps, "relaxed" = every later window mean within 4 standard
/// errors, about 0.2% of J, of the late mean): relaxed after `1 L` at the jam density
/// `N = L/6` for L = 100, 200, 400 and at N = L/10, after `3 L` above it (L = 200,
/// N = 60). The rule takes ten times the slowest of these, plus one KPZ time `L^1.5`
/// (DESIGN.md 2.4, "Relaxation") for the slow modes the windows cannot resolve; it also
/// covers the deterministic transient (measured at most `L - 2` on the small rings,
/// `tests/nasch_exact.rs`; not proved).
pub fn default_burn_in(l: u64) -> u64 {
    (l as f64).powf(1.5).ceil() as u64 + 10 * l
}

/// A coin of probability `q` in `[0, 1)`: `toss` is `next_u64() < q 2^64`, and draws
/// nothing at `q = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BrakeCoin {
    threshold: Option<u64>,
}

impl BrakeCoin {
    /// The coin of probability `q` (`0 <= q < 1`, checked by [`Nasch::new`]).
    pub fn new(q: f64) -> BrakeCoin {
        debug_assert!((0.0..1.0).contains(&q));
        BrakeCoin {
            threshold: (q > 0.0).then_some((q * 18_446_744_073_709_551_616.0) as u64),
        }
    }
    /// `true` when a toss can come up heads.
    pub fn is_live(&self) -> bool {
        self.threshold.is_some()
    }
    /// One toss.
    #[inline]
    pub fn toss<R: Rng + ?Sized>(&self, rng: &mut R) -> bool {
        match self.threshold {
            None => false,
            Some(t) => rng.next_u64() < t,
        }
    }
}

/// A ring of `L` cells with `N` cars: positions (distinct cells) and velocities, cars in
/// index order around the ring (the car after car `i` is its leader, car `N - 1`'s leader
/// is car 0).
///
/// # Memory
/// 8 bytes per car; nothing is allocated per step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NaschRing {
    l: u32,
    positions: Vec<u32>,
    velocities: Vec<u32>,
}

impl NaschRing {
    /// Checks `1 <= L <= MAX_CELLS`, `N <= L`.
    ///
    /// # Errors
    /// [`Error::BadRing`] naming the values.
    pub fn check(l: u64, n: u64) -> Result<(), Error> {
        crate::lattice::Ring::check(l, n)?;
        debug_assert!(l <= MAX_CELLS);
        Ok(())
    }

    /// The cars at the given cells with the given velocities: positions increasing
    /// (the car order), velocities at most `vmax`.
    ///
    /// # Errors
    /// [`Error::BadRing`] for a position outside the ring, positions not strictly
    /// increasing, lengths that differ, or a velocity above `vmax`.
    pub fn new(
        l: u64,
        positions: Vec<u32>,
        velocities: Vec<u32>,
        vmax: u32,
    ) -> Result<NaschRing, Error> {
        NaschRing::check(l, positions.len() as u64)?;
        let bad = |reason: String| Err(Error::BadRing { reason });
        if positions.len() != velocities.len() {
            return bad(format!(
                "{} positions and {} velocities",
                positions.len(),
                velocities.len()
            ));
        }
        if let Some(&x) = positions.iter().find(|&&x| x as u64 >= l) {
            return bad(format!("position {x} is outside the ring of L = {l} cells"));
        }
        if positions.windows(2).any(|w| w[0] >= w[1]) {
            return bad("positions must be strictly increasing".into());
        }
        if let Some(&v) = velocities.iter().find(|&&v| v > vmax) {
            return bad(format!("velocity {v} exceeds vmax = {vmax}"));
        }
        Ok(NaschRing {
            l: l as u32,
            positions,
            velocities,
        })
    }

    /// The megajam: cars in cells `0..N`, all at rest.
    ///
    /// # Errors
    /// As [`NaschRing::check`].
    pub fn megajam(l: u64, n: u64) -> Result<NaschRing, Error> {
        NaschRing::check(l, n)?;
        Ok(NaschRing {
            l: l as u32,
            positions: (0..n as u32).collect(),
            velocities: vec![0; n as usize],
        })
    }

    /// Places `n` cars at rest uniformly at random (selection sampling, one
    /// [`uniform_below`] per cell in increasing order).
    ///
    /// # Errors
    /// As [`NaschRing::check`].
    pub fn uniform_at_rest<R: Rng + ?Sized>(
        l: u64,
        n: u64,
        rng: &mut R,
    ) -> Result<NaschRing, Error> {
        NaschRing::check(l, n)?;
        let mut positions = Vec::with_capacity(n as usize);
        let mut needed = n;
        for j in 0..l {
            if needed > 0 && uniform_below(rng, l - j) < needed {
                positions.push(j as u32);
                needed -= 1;
            }
        }
        Ok(NaschRing {
            l: l as u32,
            velocities: vec![0; n as usize],
            positions,
        })
    }

    /// `L`.
    pub fn len(&self) -> u64 {
        self.l as u64
    }
    /// `true` for `L = 0` (never: the constructors refuse it).
    pub fn is_empty(&self) -> bool {
        self.l == 0
    }
    /// `N`.
    pub fn cars(&self) -> usize {
        self.positions.len()
    }
    /// The cars' cells, in car order.
    pub fn positions(&self) -> &[u32] {
        &self.positions
    }
    /// The cars' velocities, in car order.
    pub fn velocities(&self) -> &[u32] {
        &self.velocities
    }
    /// The cells: 0 for an empty cell, `v + 1` for a car of velocity `v`.
    pub fn cells(&self) -> Vec<u32> {
        let mut c = vec![0; self.l as usize];
        for (&x, &v) in self.positions.iter().zip(&self.velocities) {
            c[x as usize] = v + 1;
        }
        c
    }

    /// One parallel time step of `rule`; returns the hops (cells advanced, `sum v`).
    ///
    /// # Formula
    /// See the module docs; the gaps are those at the start of the step (car `i` reads
    /// its leader's start position: the leader is updated after it, and car `N - 1`'s
    /// leader, car 0, from a saved copy). Coins as in "Random numbers".
    pub fn step<R: Rng + ?Sized>(&mut self, rule: &Nasch, rng: &mut R) -> u64 {
        let n = self.positions.len();
        if n == 0 {
            return 0;
        }
        let l = self.l as u64;
        let vmax = rule.vmax;
        let moving = BrakeCoin::new(rule.p_brake);
        let resting = BrakeCoin::new(rule.brake_probability(0));
        let start0 = self.positions[0] as u64;
        let mut hops = 0u64;
        for i in 0..n {
            let x = self.positions[i] as u64;
            let ahead = if i + 1 < n {
                self.positions[i + 1] as u64
            } else {
                start0
            };
            let mut gap = ahead + l - x - 1;
            if gap >= l {
                gap -= l;
            }
            let v0 = self.velocities[i];
            let mut v = (v0 as u64 + 1).min(vmax as u64).min(gap);
            if v > 0 {
                let coin = if v0 == 0 { &resting } else { &moving };
                if coin.toss(rng) {
                    v -= 1;
                }
            }
            let mut y = x + v;
            if y >= l {
                y -= l;
            }
            self.positions[i] = y as u32;
            self.velocities[i] = v as u32;
            hops += v;
        }
        hops
    }
}

/// One independent replica on the reference lattice: the megajam, `burn_in` uncounted
/// steps, then the hops of `steps` steps, all from
/// [`replica_rng`](crate::lattice::replica_rng)`(seed)`.
///
/// # Errors
/// As [`NaschRing::check`].
pub fn run_replica(
    rule: &Nasch,
    l: u64,
    n: u64,
    steps: u64,
    burn_in: u64,
    seed: u64,
) -> Result<u128, Error> {
    let mut ring = NaschRing::megajam(l, n)?;
    let mut rng = crate::lattice::replica_rng(seed);
    for _ in 0..burn_in {
        ring.step(rule, &mut rng);
    }
    let mut hops = 0u128;
    for _ in 0..steps {
        hops += ring.step(rule, &mut rng) as u128;
    }
    Ok(hops)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::replica_rng;

    #[test]
    fn parameters_are_checked() {
        assert!(Nasch::new(0, 0.5, None).is_err());
        assert!(Nasch::new(1, 1.0, None).is_err());
        assert!(Nasch::new(1, f64::NAN, None).is_err());
        assert!(Nasch::new(1, -0.0, None).is_ok());
        assert!(Nasch::new(3, 0.5, Some(1.0)).is_err());
        assert!(Nasch::new(3, 0.0, Some(0.0)).unwrap().is_deterministic());
        let e = Nasch::new(2, 1.0, None).unwrap_err().to_string();
        assert!(e.contains("p_brake = 1"), "{e}");
    }

    #[test]
    fn deterministic_step_from_the_megajam() {
        // vmax = 2, L = 6, N = 2, no braking: the front car (car 1, cell 1) accelerates
        // to 1; car 0 has gap 0. Worked by hand.
        let rule = Nasch::new(2, 0.0, None).unwrap();
        let mut ring = NaschRing::megajam(6, 2).unwrap();
        let mut rng = replica_rng(0);
        assert_eq!(ring.step(&rule, &mut rng), 1);
        assert_eq!(ring.positions(), &[0, 2]);
        assert_eq!(ring.velocities(), &[0, 1]);
        // Car 0: gap 1, v = 1; car 1: gap 3 (cells 3, 4, 5), v = 2 -> cell 4.
        assert_eq!(ring.step(&rule, &mut rng), 3);
        assert_eq!(ring.positions(), &[1, 4]);
        assert_eq!(ring.velocities(), &[1, 2]);
        // Car 0: gap 2, v = 2 -> 3; car 1: gap (1 + 6 - 4 - 1) = 2, v = 2 -> 0.
        assert_eq!(ring.step(&rule, &mut rng), 4);
        assert_eq!(ring.positions(), &[3, 0]);
        assert_eq!(deterministic_hops(2, 6, 2), 4);
    }

    #[test]
    fn a_lone_car_sees_the_whole_ring() {
        let rule = Nasch::new(10, 0.0, None).unwrap();
        let mut ring = NaschRing::megajam(4, 1).unwrap();
        let mut rng = replica_rng(0);
        let hops: Vec<u64> = (0..5).map(|_| ring.step(&rule, &mut rng)).collect();
        assert_eq!(hops, vec![1, 2, 3, 3, 3]);
    }

    #[test]
    fn a_refused_parameter_is_named_with_its_reason_and_the_limits_are_accepted() {
        // The docs of check_vmax and Nasch::new: vmax in 1..=MAX_VMAX; p_brake and p0 in
        // [0, 1), refused at 1 because a stopped car would never restart (the message
        // says so: the chain is reducible).
        assert_eq!(check_vmax(1).unwrap(), 1);
        assert_eq!(check_vmax(u64::from(MAX_VMAX)).unwrap(), MAX_VMAX);
        for bad in [0, u64::from(MAX_VMAX) + 1, u64::MAX] {
            let e = check_vmax(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("vmax = {bad}")), "{e}");
        }
        let e = Nasch::new(2, 1.0, None).unwrap_err().to_string();
        assert!(e.contains("p_brake = 1") && e.contains("reducible"), "{e}");
        let e = Nasch::new(2, 0.5, Some(1.0)).unwrap_err().to_string();
        assert!(e.contains("p0 = 1") && e.contains("reducible"), "{e}");
    }

    #[test]
    fn the_rule_reports_its_parameters_and_the_brake_probability_of_each_car() {
        // Nasch's accessors return the values given; brake_probability is p0 for a car
        // at rest at the start of the step when slow-to-start is on, p_brake otherwise.
        let s2s = Nasch::new(3, 0.25, Some(0.5)).unwrap();
        assert_eq!((s2s.vmax(), s2s.p_brake(), s2s.p0()), (3, 0.25, Some(0.5)));
        assert_eq!(s2s.brake_probability(0), 0.5);
        assert_eq!(s2s.brake_probability(1), 0.25);
        assert_eq!(s2s.brake_probability(3), 0.25);
        let plain = Nasch::new(7, 0.125, None).unwrap();
        assert_eq!(
            (plain.vmax(), plain.p_brake(), plain.p0()),
            (7, 0.125, None)
        );
        assert_eq!(plain.brake_probability(0), 0.125);
        // Deterministic exactly when no coin can come up heads.
        for (p_brake, p0, deterministic) in [
            (0.0, None, true),
            (0.0, Some(0.0), true),
            (0.0, Some(0.5), false),
            (0.25, None, false),
            (0.25, Some(0.0), false),
        ] {
            let rule = Nasch::new(2, p_brake, p0).unwrap();
            assert_eq!(rule.is_deterministic(), deterministic, "{p_brake}, {p0:?}");
        }
    }

    #[test]
    fn a_brake_coin_of_probability_zero_draws_nothing_and_others_come_up_at_their_rate() {
        // BrakeCoin's doc: toss is next_u64() < q 2^64 and draws nothing at q = 0.
        let dead = BrakeCoin::new(0.0);
        assert!(!dead.is_live());
        let (mut a, mut b) = (replica_rng(7), replica_rng(7));
        assert!((0..100).all(|_| !dead.toss(&mut a)));
        assert_eq!(a.next_u64(), b.next_u64(), "a toss at q = 0 drew a number");
        // q = 1/4: heads exactly when the draw is below 2^62, i.e. its top two bits are 0.
        let quarter = BrakeCoin::new(0.25);
        assert!(quarter.is_live());
        let (mut a, mut b) = (replica_rng(9), replica_rng(9));
        for _ in 0..1000 {
            assert_eq!(quarter.toss(&mut a), b.next_u64() >> 62 == 0);
        }
    }

    #[test]
    fn a_ring_reports_its_size_its_cars_and_its_cells() {
        // NaschRing's accessors: L, N, never empty (the constructors refuse L = 0), and
        // the cells, 0 for an empty cell and v + 1 for a car of velocity v (by hand).
        let ring = NaschRing::new(7, vec![1, 4, 5], vec![2, 0, 1], 2).unwrap();
        assert_eq!((ring.len(), ring.cars(), ring.is_empty()), (7, 3, false));
        assert_eq!(ring.cells(), vec![0, 3, 0, 0, 1, 2, 0]);
        let lone = NaschRing::megajam(1, 1).unwrap();
        assert_eq!((lone.len(), lone.cars(), lone.is_empty()), (1, 1, false));
    }

    #[test]
    fn the_default_burn_in_is_its_formula() {
        // ceil(L^1.5) + 10 L, by hand: L = 100: 1000 + 1000; L = 7: ceil(18.52) + 70.
        assert_eq!(default_burn_in(100), 2000);
        assert_eq!(default_burn_in(7), 89);
        assert_eq!(default_burn_in(1), 11);
    }
}
