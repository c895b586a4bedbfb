//! The spatial tangent of `log_strain_elastic` against central finite differences of the stress
//! update (numerics §6): `c : sym(H) = d/dε τ(b_e,n, (I + εH) f)|₀ - H τ - τ Hᵀ`, for random `H`,
//! at states with distinct, nearly repeated and exactly repeated principal stretches.

use nalgebra::{Matrix3, Rotation3, Vector3};
use strata::plugin::{MaterialLaw, StressPointInput};
use strata::tensor::{from_mandel, to_mandel};
use strata_builtin::log_strain_elastic::LogStrainElastic;

const LAW: LogStrainElastic = LogStrainElastic { bulk_modulus: 65.08e3, shear_modulus: 30.04e3, density: 2070.0 };

fn input(f: Matrix3<f64>) -> StressPointInput {
    StressPointInput { incremental_deformation_gradient: f, dt: 0.1, age_n: 0.0, age: 0.1 }
}

/// Deterministic pseudo-random numbers in [-1, 1] (a linear congruential generator).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// Largest relative error of the tangent over several random directions `H`.
fn tangent_error(b_n: &Matrix3<f64>, f: &Matrix3<f64>, seed: &mut u64) -> f64 {
    let update = LAW.update(&input(*f), b_n, true).unwrap();
    let c = update.tangent.unwrap();
    let tau = update.kirchhoff_stress;
    let mut worst: f64 = 0.0;
    for _ in 0..6 {
        let h = Matrix3::from_fn(|_, _| lcg(seed));
        let eps = 1e-6;
        let plus = LAW.update(&input((Matrix3::identity() + h * eps) * f), b_n, false).unwrap().kirchhoff_stress;
        let minus = LAW.update(&input((Matrix3::identity() - h * eps) * f), b_n, false).unwrap().kirchhoff_stress;
        let fd = (plus - minus) / (2.0 * eps) - h * tau - tau * h.transpose();
        let analytic = from_mandel(&(c * to_mandel(&(0.5 * (h + h.transpose())))));
        let scale = fd.norm().max(LAW.shear_modulus * h.norm());
        worst = worst.max((analytic - fd).norm() / scale);
    }
    worst
}

/// `b_e = Q diag(λ²) Qᵀ` with a fixed rotation `Q`.
fn left_cauchy_green(stretches: [f64; 3]) -> Matrix3<f64> {
    let q = Rotation3::from_scaled_axis(Vector3::new(0.3, -0.7, 0.5)).into_inner();
    q * Matrix3::from_diagonal(&Vector3::from(stretches.map(|l| l * l))) * q.transpose()
}

/// Central differences with step 1e-6 have truncation error ~1e-12 relative and round-off
/// ~1e-16/1e-6 = 1e-10 relative; 1e-8 leaves a margin of 100 over that floor while a wrong term
/// (e.g. the shear terms counted twice) gives errors of order 1.
const TOLERANCE: f64 = 1e-8;

#[test]
fn tangent_matches_finite_differences_for_distinct_stretches() {
    let mut seed = 7;
    let f = Matrix3::new(1.1, 0.05, -0.02, 0.03, 0.93, 0.04, -0.01, 0.02, 1.05);
    for b_n in [Matrix3::identity(), left_cauchy_green([1.2, 0.9, 1.05])] {
        let e = tangent_error(&b_n, &f, &mut seed);
        assert!(e < TOLERANCE, "relative tangent error {e:e}");
    }
}

/// The quotient `(τ_B b_A - τ_A b_B)/(b_B - b_A)` is unusable for near-equal eigenvalues; the
/// `Δ coth Δ` form must stay at the finite-difference floor at every gap, including exactly
/// double and triple eigenvalues.
#[test]
fn tangent_is_exact_at_repeated_eigenvalues() {
    let mut seed = 11;
    for gap in [0.0, 1e-14, 1e-10, 1e-8, 1e-6, 1e-3] {
        for stretches in [[1.1, 1.1 * (1.0 + gap), 0.95], [1.1, 1.1 * (1.0 + gap), 1.1 * (1.0 - gap)]] {
            let b_n = left_cauchy_green(stretches);
            let e = tangent_error(&b_n, &Matrix3::identity(), &mut seed);
            assert!(e < TOLERANCE, "gap {gap:e}, stretches {stretches:?}: relative tangent error {e:e}");
        }
    }
}

/// Closed form: for `b_e = diag(λ²)` the principal Kirchhoff stresses are
/// `τ_A = K Σ ln λ + 2G (ln λ_A - Σ ln λ / 3)`; and the update is objective: rotating `f` by `R`
/// rotates `τ` by `R`.
#[test]
fn stress_matches_closed_form_and_is_objective() {
    let (k, g) = (LAW.bulk_modulus, LAW.shear_modulus);
    let l = [1.3f64, 0.8, 1.1];
    let f = Matrix3::from_diagonal(&Vector3::from(l));
    let tau = LAW.update(&input(f), &Matrix3::identity(), false).unwrap().kirchhoff_stress;
    let vol: f64 = l.iter().map(|x| x.ln()).sum();
    for a in 0..3 {
        let expected = k * vol + 2.0 * g * (l[a].ln() - vol / 3.0);
        assert!((tau[(a, a)] - expected).abs() < 1e-10 * k, "{a}: {} vs {expected}", tau[(a, a)]);
    }
    let r = Rotation3::from_scaled_axis(Vector3::new(0.2, 1.1, -0.4)).into_inner();
    let rotated = LAW.update(&input(r * f), &Matrix3::identity(), false).unwrap().kirchhoff_stress;
    assert!((rotated - r * tau * r.transpose()).norm() < 1e-10 * k);
}
