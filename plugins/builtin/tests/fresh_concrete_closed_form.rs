//! Closed-form checks of the `fresh_concrete` law at one material point.

use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;
use strata::plugin::{MaterialLaw, StressPointInput};
use strata_builtin::aging::linear_moduli::LinearModuli;
use strata_builtin::fresh_concrete::{FreshConcrete, FreshConcreteState};

const G0: f64 = 30.04e3;
const K0: f64 = 65.08e3;
const TAU0: f64 = 600.0;
const ETA: f64 = 50.0;

fn law() -> FreshConcrete {
    FreshConcrete {
        bulk_modulus: K0,
        shear_modulus: G0,
        density: 2070.0,
        yield_stress: TAU0,
        viscosity: ETA,
        friction: 0.0,
        dilatancy: 0.0,
        aging: None,
        viscoplastic: true,
    }
}

fn step(
    law: &FreshConcrete,
    f: Matrix3<f64>,
    state: &FreshConcreteState,
    dt: f64,
    age: f64,
) -> (Matrix3<f64>, FreshConcreteState) {
    let input = StressPointInput { incremental_deformation_gradient: f, dt, age_n: age - dt, age };
    let u = law.update(&input, state, false).expect("update");
    (u.kirchhoff_stress, u.state)
}

fn shear(gamma: f64) -> Matrix3<f64> {
    let mut f = Matrix3::identity();
    f[(0, 1)] = gamma;
    f
}

fn q_of(tau: &Matrix3<f64>) -> f64 {
    strata::tensor::von_mises(tau)
}

/// Steady simple shear at rate γ̇ reproduces Bingham's law `τ_12 = τ0 + η γ̇` above the yield
/// stress. Tolerance 1e-3: the finite elastic strain contributes ≈ 0.6 (τ/G)² ≈ 3e-4 and the
/// step O((γ̇Δt)²) ≤ 6.4e-5 at the fastest rate (numerics §4).
#[test]
fn steady_simple_shear_is_bingham() {
    let law = law();
    for rate in [0.5, 2.0, 8.0] {
        let dt = 1e-3;
        let mut state = law.initial_state();
        let mut tau = Matrix3::zeros();
        // 0.5 s: many relaxation times T = η/G ≈ 1.7 ms; the increment of F = I + γ e1⊗e2 is f = I + γ̇Δt e1⊗e2 pushed forward.
        let mut gamma = 0.0;
        for k in 1..=500 {
            let (f_prev, f_next) = (shear(gamma), shear(gamma + rate * dt));
            gamma += rate * dt;
            let f = f_next * f_prev.try_inverse().unwrap();
            (tau, state) = step(&law, f, &state, dt, k as f64 * dt);
        }
        let expected = TAU0 + ETA * rate;
        let rel = (tau[(0, 1)] - expected).abs() / expected;
        assert!(rel < 1e-3, "rate {rate}: τ12 = {} vs Bingham {expected} (rel {rel:e})", tau[(0, 1)]);
        assert!(state.yielded && state.viscoplastic_strain > 0.0);
    }
}

/// Below the yield stress there is no flow: an elastic shear up to τ12 ≈ 0.8 τ0 leaves the
/// viscoplastic strain exactly zero and the stress equal to the hyperelastic one.
#[test]
fn no_flow_below_yield() {
    let law = law();
    let gamma = 0.8 * TAU0 / G0;
    let mut state = law.initial_state();
    let mut tau = Matrix3::zeros();
    for k in 1..=100 {
        let f = shear(gamma * k as f64 / 100.0) * shear(gamma * (k - 1) as f64 / 100.0).try_inverse().unwrap();
        (tau, state) = step(&law, f, &state, 0.01, k as f64 * 0.01);
    }
    assert_eq!(state.viscoplastic_strain, 0.0);
    assert!(!state.yielded);
    let elastic = FreshConcrete { viscoplastic: false, ..law };
    let (tau_e, _) = step(&elastic, shear(gamma), &elastic.initial_state(), 1.0, 1.0);
    assert!((tau - tau_e).norm() < 1e-9 * G0);
}

/// Relaxation at fixed deformation: after a jump beyond yield (Δt = 0, elastic), holding F fixed
/// the overstress `f = q - √3 τ0` decays as backward Euler exactly, `f_{n+1} = f_n/(1 + Δt/T)`,
/// `T = η'/(3G) = η/G` (to round-off), and the discrete history converges to `exp(-t/T)`.
#[test]
fn relaxation_follows_the_closed_form() {
    let law = law();
    let t_relax = ETA / G0;
    let (tau, jumped) = step(&law, shear(0.1), &law.initial_state(), 0.0, 0.0);
    let f0 = q_of(&tau) - 3f64.sqrt() * TAU0;
    assert!(f0 > 0.0);
    for (dt, tolerance) in [(t_relax / 10.0, 0.05), (t_relax / 100.0, 0.005)] {
        let mut state = jumped;
        let mut f_n = f0;
        let mut t = 0.0;
        while t < 3.0 * t_relax - 1e-15 {
            let (tau, s) = step(&law, Matrix3::identity(), &state, dt, t + dt);
            state = s;
            t += dt;
            let f = q_of(&tau) - 3f64.sqrt() * TAU0;
            // Round-off: q ~ 1e3 Pa, a handful of eigen-decompositions.
            assert!((f - f_n / (1.0 + dt / t_relax)).abs() < 1e-9 * f0, "discrete decay at t = {t}");
            f_n = f;
        }
        // Backward Euler's error vs exp(-t/T) at t = 3T is about (3/2)(Δt/T)·e^{-3}·3 relative to f0.
        let exact = f0 * (-t / t_relax).exp();
        assert!((f_n - exact).abs() < tolerance * f0, "dt = {dt}: {f_n} vs {exact}");
    }
}

/// As η → 0 the update converges to the rate-independent von Mises radial return: after a large
/// step the stress lies on the yield surface `q = √3 τ0`, with an error proportional to η.
#[test]
fn vanishing_viscosity_gives_radial_return() {
    let mut errors = Vec::new();
    for eta in [1e-2, 1e-4, 1e-6] {
        let law = FreshConcrete { viscosity: eta, ..law() };
        let (tau, _) = step(&law, shear(0.2), &law.initial_state(), 0.1, 0.1);
        errors.push((q_of(&tau) - 3f64.sqrt() * TAU0) / (3f64.sqrt() * TAU0));
    }
    // q - √3τ0 = f_tr η'/Δt / (3G + η'/Δt) ≈ f_tr η'/(3G Δt): linear in η.
    assert!(errors[2] < 1e-8 && errors[2] > 0.0, "{errors:?}");
    assert!((errors[0] / errors[1] - 100.0).abs() < 1e-2 * 100.0, "{errors:?}");
}

/// A large uniaxial elastic stretch (λ = 1.5) matches the log-strain closed form
/// `τ_11 = K ln λ + (4/3) G ln λ`, `τ_22 = τ_33 = K ln λ - (2/3) G ln λ`.
#[test]
fn large_uniaxial_stretch_matches_log_strain() {
    let law = FreshConcrete { viscoplastic: false, ..law() };
    let l = 1.5f64;
    let (tau, _) = step(&law, Matrix3::from_diagonal(&Vector3::new(l, 1.0, 1.0)), &law.initial_state(), 1.0, 1.0);
    let e = l.ln();
    assert!((tau[(0, 0)] - (K0 + 4.0 / 3.0 * G0) * e).abs() < 1e-10 * K0);
    assert!((tau[(1, 1)] - (K0 - 2.0 / 3.0 * G0) * e).abs() < 1e-10 * K0);
    assert!(tau[(0, 1)].abs() < 1e-10 * K0);
}

/// Holding a strained point while its moduli grow keeps the stress constant to round-off (the
/// aging condition, numerics §3), and a later small strain increment is resisted by the aged
/// modulus: for an increment coaxial with the pre-strain (both diagonal), the stress increment
/// is exactly `φ(t)` times the one of a point strained the same way at deposition (in principal
/// log strains the response is linear with moduli `φ K0`, `φ G0`).
#[test]
fn aging_at_fixed_deformation_keeps_the_stress() {
    let aging = Arc::new(LinearModuli { rate: 1.0 / 100.0 });
    let law = FreshConcrete { aging: Some(aging), viscoplastic: false, ..law() };
    let pre = Matrix3::from_diagonal(&Vector3::new(1.02, 0.99, 1.01));
    let (tau0, mut state) = step(&law, pre, &law.initial_state(), 0.0, 0.0);
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        t += 4.0;
        let (tau, s) = step(&law, Matrix3::identity(), &state, 4.0, t);
        state = s;
        worst = worst.max((tau - tau0).norm() / tau0.norm());
    }
    eprintln!("largest relative stress change while aging: {worst:e}");
    // Round-off only: `ε = ½ ln b` loses digits in proportion to 1/|ε| (|ε| ≈ 1e-2 here), so each
    // step costs ~1e-14 relative; 50 steps stay below 1e-11. A missing aging update (b_e not
    // scaled by φ_n/φ) would change the stress by the factor φ, i.e. by 200 %.
    assert!(worst < 1e-11, "stress changed while aging by {worst:e}");
    assert!((state.modulus_factor - 3.0).abs() < 1e-12, "φ(200 s) = 1 + 200/100");
    let increment = Matrix3::from_diagonal(&Vector3::new(1.0 + 1e-6, 1.0 - 2e-6, 1.0));
    let (aged, _) = step(&law, increment, &state, 0.0, t);
    let fresh_law = FreshConcrete { aging: None, ..law.clone() };
    let (fresh_before, fresh_state) = step(&fresh_law, pre, &fresh_law.initial_state(), 0.0, 0.0);
    let (fresh, _) = step(&fresh_law, increment, &fresh_state, 0.0, 0.0);
    let ratio = (aged - tau0).norm() / (fresh - fresh_before).norm();
    // 1e-6: the increments (~1e-6 G) are differences of stresses ~1e-2 G, which costs ~1e-10.
    assert!((ratio - 3.0).abs() < 1e-6 * 3.0, "stiffness ratio {ratio}");
}

/// The Drucker–Prager return satisfies its own consistency condition: the final overstress
/// `q + α p - √3 τ0` equals `η' Δγ / Δt` and the stress moved along `2G N + β K I`.
#[test]
fn drucker_prager_return_is_consistent() {
    let (alpha, beta) = (0.2, 0.1);
    let law = FreshConcrete { friction: alpha, dilatancy: beta, yield_stress: 3000.0, ..law() };
    let f = Matrix3::new(1.08, 0.05, 0.0, 0.02, 0.95, 0.0, 0.0, 0.0, 0.99);
    let dt = 0.05;
    let (tau, state) = step(&law, f, &law.initial_state(), dt, dt);
    assert!(state.yielded);
    let dgamma = state.viscoplastic_strain;
    let p = tau.trace() / 3.0;
    let overstress = q_of(&tau) + alpha * p - 3f64.sqrt() * 3000.0;
    let expected = 3.0 * ETA * dgamma / dt;
    assert!((overstress - expected).abs() < 1e-9 * G0, "{overstress} vs {expected}");
    // Volumetric plastic strain β Δγ: the pressure dropped by K β Δγ from the trial one.
    let elastic = FreshConcrete { viscoplastic: false, ..law.clone() };
    let (trial, _) = step(&elastic, f, &elastic.initial_state(), dt, dt);
    assert!(((trial.trace() / 3.0 - p) - K0 * beta * dgamma).abs() < 1e-9 * K0);
}
