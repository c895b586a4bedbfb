//! The α-Bossak scheme (Wood, Bossak & Zienkiewicz 1980), numerics §9.
//!
//! `M a_{n+1-α} + f_int(u_{n+1}) = f_ext` with `a_{n+1-α} = (1-α) a_{n+1} + α a_n` and the Newmark
//! relations, `β = (1-α)²/4`, `γ = ½ - α`:
//! `a_{n+1} = (Δu - Δt v_n)/(β Δt²) - (1/(2β) - 1) a_n`,
//! `v_{n+1} = v_n + Δt [(1-γ) a_n + γ a_{n+1}]`.
//! Second-order accurate and unconditionally stable for `α ∈ [-⅓, 0]`; `α < 0` damps the high
//! frequencies.

use strata::plugin::TimeIntegrator;

/// α-Bossak with parameter `alpha`.
#[derive(Debug, Clone, Copy)]
pub struct AlphaBossak {
    alpha: f64,
    beta: f64,
    gamma: f64,
}

impl AlphaBossak {
    /// The scheme for `alpha ∈ [-1/3, 0]` (checked by the registry schema).
    pub fn new(alpha: f64) -> Self {
        Self { alpha, beta: (1.0 - alpha).powi(2) / 4.0, gamma: 0.5 - alpha }
    }
}

impl TimeIntegrator for AlphaBossak {
    fn name(&self) -> &str {
        "alpha_bossak"
    }
    fn has_inertia(&self) -> bool {
        true
    }
    fn predict(&self, _dt: f64, _v: &[f64], _a: &[f64], du: &mut [f64]) {
        du.iter_mut().for_each(|x| *x = 0.0);
    }
    fn mass_coefficient(&self, dt: f64) -> f64 {
        (1.0 - self.alpha) / (self.beta * dt * dt)
    }
    fn correct(&self, dt: f64, du: &[f64], v_n: &[f64], a_n: &[f64], v: &mut [f64], a: &mut [f64], a_int: &mut [f64]) {
        let (al, be, ga) = (self.alpha, self.beta, self.gamma);
        for k in 0..du.len() {
            a[k] = (du[k] - dt * v_n[k]) / (be * dt * dt) - (0.5 / be - 1.0) * a_n[k];
            v[k] = v_n[k] + dt * ((1.0 - ga) * a_n[k] + ga * a[k]);
            a_int[k] = (1.0 - al) * a[k] + al * a_n[k];
        }
    }
}
