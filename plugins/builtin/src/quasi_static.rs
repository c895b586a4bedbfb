//! Quasi-static time integration: no inertia, `v_{n+1} = Δu / Δt`, `a = 0`.

use strata::plugin::TimeIntegrator;

/// Quasi-static stepping (structural-scale runs, numerics §9).
#[derive(Debug, Clone, Copy, Default)]
pub struct QuasiStatic;

impl TimeIntegrator for QuasiStatic {
    fn name(&self) -> &str {
        "quasi_static"
    }
    fn has_inertia(&self) -> bool {
        false
    }
    fn predict(&self, _dt: f64, _v: &[f64], _a: &[f64], du: &mut [f64]) {
        du.iter_mut().for_each(|x| *x = 0.0);
    }
    fn mass_coefficient(&self, _dt: f64) -> f64 {
        0.0
    }
    fn correct(
        &self,
        dt: f64,
        du: &[f64],
        _v_n: &[f64],
        _a_n: &[f64],
        v: &mut [f64],
        a: &mut [f64],
        a_int: &mut [f64],
    ) {
        for k in 0..du.len() {
            v[k] = du[k] / dt;
            a[k] = 0.0;
            a_int[k] = 0.0;
        }
    }
}
