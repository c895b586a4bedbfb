//! Log-strain (Hencky) hyperelasticity, numerics §2 with `φ = 1`, in principal stretches.
//!
//! State: the elastic left Cauchy–Green tensor `b_e`. Update: `b_e^tr = f b_e,n fᵀ`,
//! `b_e^tr = Σ λ_A² n_A ⊗ n_A`, `ε_A = ln λ_A`, `τ_A = K Σ_B ε_B + 2G (dev ε)_A`,
//! `τ = Σ τ_A n_A ⊗ n_A`. Tangent (numerics §6, elastic): `a_AB = K + 2G (δ_AB - ⅓)`,
//! `c = Σ_AB (a_AB - 2 τ_A δ_AB) m_A ⊗ m_B + 2 Σ_{A≠B} c_AB m_AB ⊗ m_AB` with the gap-robust
//! `c_AB = G Δ coth Δ - ½ (τ_A + τ_B)`, `Δ = ε_B - ε_A`.

use crate::principal::{from_principal, spatial_tangent, spectral};
use nalgebra::Matrix3;
use strata::plugin::{MaterialFailure, MaterialLaw, Moduli, StateField, StressPointInput, StressUpdate};

/// Hencky hyperelasticity with constant moduli.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogStrainElastic {
    /// Bulk modulus `K` in Pa.
    pub bulk_modulus: f64,
    /// Shear modulus `G` in Pa.
    pub shear_modulus: f64,
    /// Density in kg/m³.
    pub density: f64,
}

impl MaterialLaw for LogStrainElastic {
    type State = Matrix3<f64>;

    fn initial_state(&self) -> Matrix3<f64> {
        Matrix3::identity()
    }

    fn update(
        &self,
        input: &StressPointInput,
        committed: &Matrix3<f64>,
        want_tangent: bool,
    ) -> Result<StressUpdate<Matrix3<f64>>, MaterialFailure> {
        let f = &input.incremental_deformation_gradient;
        let det_f = f.determinant();
        if det_f.is_nan() || det_f <= 0.0 {
            return Err(MaterialFailure { reason: format!("det f = {det_f:e} <= 0") });
        }
        let trial = f * committed * f.transpose();
        let (b, n) = spectral(&trial).ok_or_else(|| MaterialFailure {
            reason: format!("trial b_e is not positive definite (det f = {det_f:e})"),
        })?;
        let (k, g) = (self.bulk_modulus, self.shear_modulus);
        let eps = b.map(|x| 0.5 * x.ln());
        let vol = eps.sum();
        let tau_p = eps.map(|e| k * vol + 2.0 * g * (e - vol / 3.0));
        let tau = from_principal(&tau_p, &n);
        let tangent = want_tangent.then(|| {
            let a = Matrix3::from_fn(|i, j| k + 2.0 * g * (if i == j { 1.0 } else { 0.0 } - 1.0 / 3.0));
            spatial_tangent(&n, &eps, &tau_p, &a, g)
        });
        Ok(StressUpdate { kirchhoff_stress: tau, tangent, state: trial })
    }

    fn moduli(&self, _state: &Matrix3<f64>, _age: f64) -> Moduli {
        Moduli { bulk: self.bulk_modulus, shear: self.shear_modulus }
    }

    fn density(&self) -> f64 {
        self.density
    }

    /// `b_e ← ratio^{2/3} b_e`: the elastic volume ratio `J_e = √det b_e` scales by `ratio`,
    /// `b̄_e` is kept (every other internal variable is history carried by nearest neighbour).
    fn rescale_volume(&self, state: &mut Matrix3<f64>, ratio: f64) {
        *state *= (ratio * ratio).cbrt();
    }

    fn state_fields(&self) -> &'static [StateField] {
        &[StateField { name: "elastic_left_cauchy_green", components: 9 }]
    }

    fn write_state(&self, state: &Matrix3<f64>, out: &mut [f64]) {
        for i in 0..3 {
            for j in 0..3 {
                out[3 * i + j] = state[(i, j)];
            }
        }
    }

    /// The whole state is `b_e`, the 9 components of the output field (row-major).
    fn save_state(&self, state: &Matrix3<f64>, out: &mut Vec<f64>) -> Result<(), String> {
        let at = out.len();
        out.resize(at + 9, 0.0);
        self.write_state(state, &mut out[at..]);
        Ok(())
    }

    /// `b_e` from its 9 row-major components.
    fn read_state(&self, values: &[f64]) -> Result<Matrix3<f64>, String> {
        if values.len() != 9 {
            return Err(format!("a checkpointed state has 9 values (b_e), got {}", values.len()));
        }
        Ok(Matrix3::from_row_slice(values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A checkpointed `b_e` reads back bit for bit, also for values that decimal text would round.
    #[test]
    fn state_round_trips_exactly() {
        let law = LogStrainElastic { bulk_modulus: 65.08e3, shear_modulus: 30.04e3, density: 2070.0 };
        let b_e = Matrix3::new(1.0 + 1e-17, 0.1 + 0.2, -0.0, 0.1 + 0.2, 1.0 / 3.0, 5e-324, -0.0, 5e-324, 2.0f64.sqrt());
        let mut values = Vec::new();
        law.save_state(&b_e, &mut values).unwrap();
        let back = law.read_state(&values).unwrap();
        assert!(b_e.iter().zip(back.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "{b_e} vs {back}");
        assert!(law.read_state(&values[..8]).unwrap_err().contains("9 values"));
    }
}
