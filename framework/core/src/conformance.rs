//! A conformance suite for any [`MaterialLaw`]: plugin authors run it on their own law, either
//! by calling [`check_all`] or with the [`material_conformance_tests!`](crate::material_conformance_tests)
//! macro, which expands to one `#[test]` per property (in the spirit of fenris' finite-difference
//! conformance macros):
//!
//! ```ignore
//! strata::material_conformance_tests!(my_law, MyLaw::new(), strata::conformance::Options::for_shear_modulus(3e4));
//! ```
//!
//! Properties:
//! - **tangent**: `c : sym(H)` equals the central difference
//!   `[τ((I + εH) f) - τ((I - εH) f)] / 2ε - H τ - τ Hᵀ` (numerics §6), at random `H`, for small
//!   (elastic) and large (inelastic) increments from several committed states;
//! - **repeated eigenvalues**: the same at committed states with principal stretches that are
//!   exactly and nearly equal (gaps 0, 1e-14, 1e-10, 1e-8, 1e-6, 1e-3, double and triple);
//! - **objectivity**: a superposed rotation `Q f` gives `Q τ Qᵀ`;
//! - **zero deformation**: `f = I`, `Δt = 0` returns the committed stress;
//! - **repeatability**: updating twice from the same committed state is bit-identical;
//! - **dissipation**: along random closed deformation cycles the Kirchhoff work `∮ τ : d` is not
//!   negative (beyond the quadrature error of the cycle);
//! - **robustness**: finite output or a clean [`MaterialFailure`] for any finite `f` with
//!   `det f > 0`, and a [`MaterialFailure`] for `det f ≤ 0`.

use crate::plugin::{MaterialFailure, MaterialLaw, StressPointInput, StressUpdate};
use crate::tensor::{from_mandel, to_mandel};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Settings of the suite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Stress scale of the law (e.g. its shear modulus), Pa: tangent errors are relative to it.
    pub stress_scale: f64,
    /// Relative tolerance of the tangent check. Central differences with step `ε` have truncation
    /// error `O(ε²)` ≈ 1e-12 and round-off ≈ 1e-16/ε ≈ 1e-10 relative for `ε = 1e-6`; the default
    /// 1e-7 leaves a margin of 1000 for laws with a few more operations, while a wrong term gives
    /// errors of order 1e-2 to 1.
    pub tangent_tolerance: f64,
    /// Finite-difference step `ε`.
    pub step: f64,
    /// Time step of the updates, s.
    pub dt: f64,
    /// Age at the start of the updates, s.
    pub age: f64,
    /// Size of the "large" (inelastic) random increments, as a strain.
    pub large_strain: f64,
}

impl Options {
    /// Defaults for a law of shear modulus `g`: `Δt = 0.1 s`, age 0, 10 % large increments.
    pub fn for_shear_modulus(g: f64) -> Self {
        Self { stress_scale: g, tangent_tolerance: 1e-7, step: 1e-6, dt: 0.1, age: 0.0, large_strain: 0.1 }
    }
}

/// Deterministic pseudo-random numbers in [-1, 1] (a linear congruential generator).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn random_matrix(seed: &mut u64, scale: f64) -> Matrix3<f64> {
    Matrix3::from_fn(|_, _| scale * lcg(seed))
}

fn input(f: Matrix3<f64>, o: &Options) -> StressPointInput {
    StressPointInput { incremental_deformation_gradient: f, dt: o.dt, age_n: o.age, age: o.age + o.dt }
}

fn update<L: MaterialLaw>(
    law: &L,
    f: Matrix3<f64>,
    state: &L::State,
    o: &Options,
    tangent: bool,
) -> Result<StressUpdate<L::State>, String> {
    law.update(&input(f, o), state, tangent).map_err(|e| format!("update failed at f = {f}: {}", e.reason))
}

/// A committed state reached from the initial state by the stretch `Q diag(λ) Qᵀ` in one update
/// with `Δt = 0` (no flow, no aging), and its stress.
pub fn stretched_state<L: MaterialLaw>(
    law: &L,
    stretches: [f64; 3],
    o: &Options,
) -> Result<(L::State, Matrix3<f64>), String> {
    let q = Rotation3::from_scaled_axis(Vector3::new(0.3, -0.7, 0.5)).into_inner();
    let f = q * Matrix3::from_diagonal(&Vector3::from(stretches)) * q.transpose();
    let zero_dt = Options { dt: 0.0, ..*o };
    let u = update(law, f, &law.initial_state(), &zero_dt, false)?;
    Ok((u.state, u.kirchhoff_stress))
}

/// Largest relative tangent error over six random directions at `(state, f)`.
pub fn tangent_error<L: MaterialLaw>(
    law: &L,
    state: &L::State,
    f: &Matrix3<f64>,
    o: &Options,
    seed: &mut u64,
) -> Result<f64, String> {
    let u = update(law, *f, state, o, true)?;
    let c = u.tangent.ok_or("the law returned no tangent although one was requested")?;
    let tau = u.kirchhoff_stress;
    let mut worst: f64 = 0.0;
    for _ in 0..6 {
        let h = random_matrix(seed, 1.0);
        let plus = update(law, (Matrix3::identity() + h * o.step) * f, state, o, false)?.kirchhoff_stress;
        let minus = update(law, (Matrix3::identity() - h * o.step) * f, state, o, false)?.kirchhoff_stress;
        let fd = (plus - minus) / (2.0 * o.step) - h * tau - tau * h.transpose();
        let analytic = from_mandel(&(c * to_mandel(&(0.5 * (h + h.transpose())))));
        worst = worst.max((analytic - fd).norm() / (o.stress_scale * h.norm()));
    }
    Ok(worst)
}

/// Tangent against finite differences for small and large random increments from the initial
/// state and from stretched states.
pub fn check_tangent<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    let mut seed = 1;
    let states = [(law.initial_state(), "initial"), (stretched_state(law, [1.05, 0.97, 1.01], o)?.0, "stretched")];
    for (state, name) in &states {
        for scale in [1e-3, o.large_strain] {
            for _ in 0..3 {
                let f = Matrix3::identity() + random_matrix(&mut seed, scale);
                let e = tangent_error(law, state, &f, o, &mut seed)?;
                if e > o.tangent_tolerance {
                    return Err(format!(
                        "tangent error {e:e} > {:e} from the {name} state at f = {f}",
                        o.tangent_tolerance
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Tangent at committed states with exactly and nearly repeated principal stretches.
pub fn check_repeated_eigenvalues<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    let mut seed = 2;
    for gap in [0.0, 1e-14, 1e-10, 1e-8, 1e-6, 1e-3] {
        for stretches in [[1.02, 1.02 * (1.0 + gap), 0.99], [1.02, 1.02 * (1.0 + gap), 1.02 * (1.0 - gap)]] {
            let (state, _) = stretched_state(law, stretches, o)?;
            for f in [Matrix3::identity(), Matrix3::identity() + random_matrix(&mut seed, o.large_strain)] {
                let e = tangent_error(law, &state, &f, o, &mut seed)?;
                if e > o.tangent_tolerance {
                    return Err(format!("tangent error {e:e} at stretches {stretches:?} (gap {gap:e}), f = {f}"));
                }
            }
        }
    }
    Ok(())
}

/// `τ(Q f) = Q τ(f) Qᵀ` for random rotations `Q`, to 1e-10 of the stress scale.
pub fn check_objectivity<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    let mut seed = 3;
    let (state, _) = stretched_state(law, [1.04, 0.98, 1.0], o)?;
    for _ in 0..5 {
        let f = Matrix3::identity() + random_matrix(&mut seed, o.large_strain);
        let q = Rotation3::from_scaled_axis(Vector3::new(lcg(&mut seed), lcg(&mut seed), lcg(&mut seed)) * 2.0)
            .into_inner();
        let tau = update(law, f, &state, o, false)?.kirchhoff_stress;
        let rotated = update(law, q * f, &state, o, false)?.kirchhoff_stress;
        let e = (rotated - q * tau * q.transpose()).norm() / o.stress_scale;
        if e > 1e-10 {
            return Err(format!("not objective: |τ(Qf) - Q τ(f) Qᵀ| = {e:e} (relative)"));
        }
    }
    Ok(())
}

/// `f = I`, `Δt = 0` returns the committed stress (to 1e-12 of the stress scale).
pub fn check_zero_deformation<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    let (state, tau) = stretched_state(law, [1.06, 0.95, 1.02], o)?;
    let zero_dt = Options { dt: 0.0, ..*o };
    let again = update(law, Matrix3::identity(), &state, &zero_dt, false)?.kirchhoff_stress;
    let e = (again - tau).norm() / o.stress_scale;
    if e > 1e-12 {
        return Err(format!("f = I changed the stress by {e:e} (relative)"));
    }
    Ok(())
}

/// Two updates from the same committed state are bit-identical (Newton re-enters the update
/// from the committed state at every iteration).
pub fn check_repeatable<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    let mut seed = 4;
    let (state, _) = stretched_state(law, [1.03, 1.0, 0.98], o)?;
    let f = Matrix3::identity() + random_matrix(&mut seed, o.large_strain);
    let a = update(law, f, &state, o, true)?;
    let b = update(law, f, &state, o, true)?;
    if a.kirchhoff_stress != b.kirchhoff_stress || a.tangent != b.tangent {
        return Err("two updates from the same committed state differ".into());
    }
    Ok(())
}

/// Along random closed cycles `F(s) = I + s H` (s: 0 → 1 → 0, 40 steps each way), the work
/// `W = Σ ½(τ_n + τ_{n+1}) : sym(ΔF F_mid⁻¹)` per unit reference volume is not below
/// `-1e-3 × stress_scale × |H|²` (the trapezoidal rule's error on an elastic cycle is
/// `O(|H|²/N²)`; a law that creates energy on a cycle fails).
pub fn check_dissipation<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    let mut seed = 5;
    let n = 40;
    for cycle in 0..8 {
        let h = random_matrix(&mut seed, o.large_strain);
        let path: Vec<Matrix3<f64>> =
            (0..=2 * n).map(|k| Matrix3::identity() + h * (1.0 - (k as f64 / n as f64 - 1.0).abs())).collect();
        let mut state = law.initial_state();
        let mut tau = Matrix3::zeros();
        let mut work = 0.0;
        for k in 1..path.len() {
            let f = path[k] * path[k - 1].try_inverse().ok_or("singular path")?;
            let u = update(law, f, &state, o, false)?;
            let mid = (path[k] + path[k - 1]) * 0.5;
            let d = (path[k] - path[k - 1]) * mid.try_inverse().ok_or("singular path")?;
            let d = (d + d.transpose()) * 0.5;
            work += ((tau + u.kirchhoff_stress) * 0.5).component_mul(&d).sum();
            tau = u.kirchhoff_stress;
            state = u.state;
        }
        let bound = -1e-3 * o.stress_scale * h.norm_squared();
        if work < bound {
            return Err(format!("cycle {cycle}: work {work:e} < {bound:e}: the law creates energy on a closed cycle"));
        }
    }
    Ok(())
}

/// Finite output (or a clean failure) for finite `f` with `det f > 0`; a failure for
/// `det f ≤ 0`.
pub fn check_robustness<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    let mut seed = 6;
    for _ in 0..50 {
        let f = Matrix3::identity() + random_matrix(&mut seed, 0.8);
        let det = f.determinant();
        match law.update(&input(f, o), &law.initial_state(), true) {
            Ok(u) if det <= 0.0 => {
                return Err(format!("det f = {det:e} <= 0 was accepted (stress {})", u.kirchhoff_stress));
            }
            Ok(u) => {
                let finite = u.kirchhoff_stress.iter().all(|x| x.is_finite())
                    && u.tangent.is_none_or(|c| c.iter().all(|x| x.is_finite()));
                if !finite {
                    return Err(format!("non-finite output for f = {f}"));
                }
            }
            Err(MaterialFailure { reason }) if reason.is_empty() => return Err("a failure without a reason".into()),
            Err(_) => {}
        }
    }
    let mirror = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
    if law.update(&input(mirror, o), &law.initial_state(), false).is_ok() {
        return Err("a reflection (det f = -1) was accepted".into());
    }
    Ok(())
}

/// Every check, stopping at the first failure.
pub fn check_all<L: MaterialLaw>(law: &L, o: &Options) -> Result<(), String> {
    check_tangent(law, o)?;
    check_repeated_eigenvalues(law, o)?;
    check_objectivity(law, o)?;
    check_zero_deformation(law, o)?;
    check_repeatable(law, o)?;
    check_dissipation(law, o)?;
    check_robustness(law, o)
}

/// Expands to a module `$name` with one `#[test]` per conformance property of the law `$law`
/// (an expression) with options `$options` ([`Options`]).
#[macro_export]
macro_rules! material_conformance_tests {
    ($name:ident, $law:expr, $options:expr) => {
        mod $name {
            #[allow(unused_imports)]
            use super::*;
            #[test]
            fn tangent() {
                $crate::conformance::check_tangent(&$law, &$options).unwrap();
            }
            #[test]
            fn repeated_eigenvalues() {
                $crate::conformance::check_repeated_eigenvalues(&$law, &$options).unwrap();
            }
            #[test]
            fn objectivity() {
                $crate::conformance::check_objectivity(&$law, &$options).unwrap();
            }
            #[test]
            fn zero_deformation() {
                $crate::conformance::check_zero_deformation(&$law, &$options).unwrap();
            }
            #[test]
            fn repeatable() {
                $crate::conformance::check_repeatable(&$law, &$options).unwrap();
            }
            #[test]
            fn dissipation() {
                $crate::conformance::check_dissipation(&$law, &$options).unwrap();
            }
            #[test]
            fn robustness() {
                $crate::conformance::check_robustness(&$law, &$options).unwrap();
            }
        }
    };
}
