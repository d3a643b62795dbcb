//! proptest properties of the limit laws and calibrations (shipped f64 path).

use asep_oracle::flow::{check_inputs, shipped};
use asep_oracle::{
    calibrated_flow, calibrated_velocity, flow_limit, rho_ca, rho_rw, velocity_limit, Calibration,
    Model, Quantity,
};
use proptest::prelude::*;

fn model() -> impl Strategy<Value = Model> {
    prop::sample::select(Model::ALL.to_vec())
}

fn symmetric_model() -> impl Strategy<Value = Model> {
    prop::sample::select(
        Model::ALL
            .iter()
            .copied()
            .filter(|m| m.is_particle_hole_symmetric())
            .collect::<Vec<_>>(),
    )
}

fn calibration() -> impl Strategy<Value = Calibration> {
    prop::sample::select(Calibration::ALL.to_vec())
}

/// p in (0, 1], with rule-184 forced to 1.
fn p_for(m: Model, p: f64) -> f64 {
    if m == Model::Rule184 {
        1.0
    } else {
        p
    }
}

fn ulp(x: f64) -> f64 {
    let x = x.abs();
    if x == 0.0 {
        f64::from_bits(1)
    } else {
        f64::from_bits(x.to_bits() + 1) - x
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// Never a panic, and an error exactly when the inputs are out of range.
    #[test]
    fn any_input_gives_a_value_or_a_typed_error(
        m in model(), c in calibration(), rho_bits in any::<u64>(), p_bits in any::<u64>(),
        q in prop::sample::select(Quantity::ALL.to_vec()),
    ) {
        let (rho, p) = (f64::from_bits(rho_bits), f64::from_bits(p_bits));
        let r = shipped(q, m, c, rho, p);
        let valid = check_inputs(m, rho, p).is_ok();
        if valid && !(q == Quantity::RhoRw && c == Calibration::Max && rho == 1.0) {
            let v = r.unwrap();
            prop_assert!(!v.is_nan(), "{m} {q:?} {c:?} rho={rho:e} p={p:e}");
        } else {
            prop_assert!(r.is_err());
        }
    }

    /// 0 <= J <= J_max, in shipped f64 (J_max from the closed form, 1 ulp of slack each).
    #[test]
    fn flow_lies_between_zero_and_the_maximum(m in model(), rho in 0.0..=1.0f64, p in 1e-12..=1.0f64) {
        let p = p_for(m, p);
        let j = flow_limit(m, rho, p).unwrap();
        let jmax = m.maximum(&asep_oracle::scalar::Wide::from_f64(p)).flow.to_f64();
        prop_assert!(j >= 0.0);
        prop_assert!(j <= jmax + ulp(jmax) + ulp(j), "{m} rho={rho} p={p}: {j} > {jmax}");
    }

    /// Particle-hole symmetry: J(r) = J(1-r) for the symmetric rules, and
    /// J_backward(r) = J_forward(1-r) for the ordered pair (DESIGN.md 2.3). 1 - rho is exact
    /// for rho in [1/2, 1] (Sterbenz), so both sides are evaluated at exact mirror points
    /// and each is within 1 ulp of the same exact value.
    #[test]
    fn particle_hole_symmetry(m in model(), rho in 0.5..=1.0f64, p in 1e-9..=1.0f64) {
        let p = p_for(m, p);
        let mirror = 1.0 - rho;
        let (a, b) = match m {
            Model::BackwardOrdered => (flow_limit(m, rho, p).unwrap(), flow_limit(Model::ForwardOrdered, mirror, p).unwrap()),
            Model::ForwardOrdered => (flow_limit(m, rho, p).unwrap(), flow_limit(Model::BackwardOrdered, mirror, p).unwrap()),
            _ => (flow_limit(m, rho, p).unwrap(), flow_limit(m, mirror, p).unwrap()),
        };
        // Endpoint exception: the ordered rules' limits jump at p = 1, J(0) = J(1) = 0 exactly.
        prop_assert!((a - b).abs() <= 2.0 * ulp(a.max(b)), "{m} rho={rho} p={p}: {a} vs {b}");
    }

    /// The calibration is monotone, and the inverse round trip holds within its
    /// conditioning: |rho_rw(rho_ca(rho)) - rho| <= 2 ulp(rho) + ulp(r) |d rho / d r|,
    /// with d rho / d r = 1 / (2 (1 - rho)) for the paper's f (ill-conditioned near 1).
    #[test]
    fn calibration_is_monotone_and_inverts(a in 0.0..=1.0f64, b in 0.0..=1.0f64) {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        for c in Calibration::ALL {
            prop_assert!(rho_ca(c, lo).unwrap() <= rho_ca(c, hi).unwrap());
        }
        let r = rho_ca(Calibration::Linear, a).unwrap();
        let back = rho_rw(Calibration::Linear, r).unwrap();
        let cond = if a < 1.0 { 1.0 / (2.0 * (1.0 - a)) } else { f64::INFINITY };
        let bound = 2.0 * ulp(a) + ulp(r) * cond;
        prop_assert!((back - a).abs() <= bound, "rho={a:e} r={r:e} back={back:e}");
    }

    /// With the paper's f, the symmetric rules' calibrated flow is maximal at rho*.
    #[test]
    fn calibrated_maximum_is_at_rho_star(m in symmetric_model(), rho in 0.0..=1.0f64, p in 1e-9..=1.0f64) {
        let p = p_for(m, p);
        let rho_star = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
        let at_star = calibrated_flow(m, Calibration::Linear, rho_star, p).unwrap();
        let q = calibrated_flow(m, Calibration::Linear, rho, p).unwrap();
        // rho_star is 1 ulp from the true maximiser, where Q is flat (second order), and
        // each value is within 1 ulp: 2 ulps of slack.
        prop_assert!(q <= at_star + 2.0 * ulp(at_star), "{m} p={p}: Q({rho}) = {q} > Q(rho*) = {at_star}");
    }

    /// `0 <= v_rw <= f(0) v_ca(0) = 2 v(0)`, and `v_rw = v_ca(rho f(rho)) f(rho)` is
    /// non-increasing in rho (both factors are), up to the 1 ulp of each value.
    #[test]
    fn calibrated_velocity_bounds(m in model(), a in 0.0..=1.0f64, b in 0.0..=1.0f64, p in 1e-9..=1.0f64) {
        let p = p_for(m, p);
        prop_assume!(!(m == Model::ForwardOrdered && p == 1.0)); // v(0) = inf there
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let v_lo = calibrated_velocity(m, Calibration::Linear, lo, p).unwrap();
        let v_hi = calibrated_velocity(m, Calibration::Linear, hi, p).unwrap();
        let v0 = velocity_limit(m, 0.0, p).unwrap();
        prop_assert!(v_hi >= 0.0);
        prop_assert!(v_lo <= 2.0 * v0 + ulp(2.0 * v0) + ulp(v_lo), "{m} rho={lo} p={p}: {v_lo} > 2 v(0) = {}", 2.0 * v0);
        prop_assert!(v_hi <= v_lo + ulp(v_lo) + ulp(v_hi), "{m} p={p}: v_rw({hi}) = {v_hi} > v_rw({lo}) = {v_lo}");
    }
}
