//! Log-strain (Hencky) hyperelasticity, numerics §2 with `φ = 1`, in principal stretches.
//!
//! State: the elastic left Cauchy–Green tensor `b_e`. Update: `b_e^tr = f b_e,n fᵀ`,
//! `b_e^tr = Σ λ_A² n_A ⊗ n_A`, `ε_A = ln λ_A`, `τ_A = K Σ_B ε_B + 2G (dev ε)_A`,
//! `τ = Σ τ_A n_A ⊗ n_A`. Tangent (numerics §6, elastic): `a_AB = K + 2G (δ_AB - ⅓)`,
//! `c = Σ_AB (a_AB - 2 τ_A δ_AB) m_A ⊗ m_B + 2 Σ_{A≠B} c_AB m_AB ⊗ m_AB` with the gap-robust
//! `c_AB = G Δ coth Δ - ½ (τ_A + τ_B)`, `Δ = ε_B - ε_A`.

use crate::principal::{delta_coth_delta, spectral};
use nalgebra::Matrix3;
use strata::plugin::{MaterialFailure, MaterialLaw, Moduli, StateField, StressPointInput, StressUpdate};
use strata::tensor::{Tangent6, sym_dyad_mandel, to_mandel};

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
            reason: format!("trial b_e is not positive definite (det f = {:e})", f.determinant()),
        })?;
        let (k, g) = (self.bulk_modulus, self.shear_modulus);
        let eps = b.map(|x| 0.5 * x.ln());
        let vol = eps.sum();
        let tau_p = eps.map(|e| k * vol + 2.0 * g * (e - vol / 3.0));
        let mut tau = Matrix3::zeros();
        for a in 0..3 {
            tau += n.column(a) * n.column(a).transpose() * tau_p[a];
        }
        let tangent = want_tangent.then(|| {
            let m: [_; 3] = std::array::from_fn(|a| to_mandel(&(n.column(a) * n.column(a).transpose())));
            let mut c = Tangent6::zeros();
            for a in 0..3 {
                for bb in 0..3 {
                    let delta = if a == bb { 1.0 } else { 0.0 };
                    let a_ab = k + 2.0 * g * (delta - 1.0 / 3.0);
                    c += m[a] * m[bb].transpose() * (a_ab - 2.0 * tau_p[a] * delta);
                }
            }
            for a in 0..3 {
                for bb in 0..3 {
                    if a != bb {
                        let c_ab = g * delta_coth_delta(eps[bb] - eps[a]) - 0.5 * (tau_p[a] + tau_p[bb]);
                        let m_ab = sym_dyad_mandel(&n.column(a).into_owned(), &n.column(bb).into_owned());
                        c += m_ab * m_ab.transpose() * (2.0 * c_ab);
                    }
                }
            }
            c
        });
        Ok(StressUpdate { kirchhoff_stress: tau, tangent, state: trial })
    }

    fn moduli(&self, _state: &Matrix3<f64>, _age: f64) -> Moduli {
        Moduli { bulk: self.bulk_modulus, shear: self.shear_modulus }
    }

    fn density(&self) -> f64 {
        self.density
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
}
