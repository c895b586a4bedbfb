//! The updated-Lagrangian mixed displacement–pressure cell kernel (equal-order linear `u`, `p`,
//! one gradient per cell), numerics §7.
//!
//! Unknowns per node: displacement increment `Δu` over the step and the nodal pressure `p`.
//! **Choice:** `p` is the Kirchhoff mean stress, so that `τ_mixed = dev τ + p I` and the Cauchy
//! stress is `σ = τ_mixed / J`. For the log-strain law `p = K ln J` exactly, which makes the
//! discrete equations the stationarity conditions of a potential (symmetric tangent). Integrals
//! are taken over the stress-free measure `dV_0 = dv / J` (with `J` the total volume ratio stored
//! per stress point), which makes the couplings `K_up` and `K_pu` transposes of each other:
//!
//! - momentum: `R_u,a = ∫ τ_mixed ∇N_a dV_0` (`∇` spatial),
//! - pressure law (incremental, weak): `R_p,a = ∫ N_a [ln det f - (p - p_n)/K] dV_0 - S(p - p_n)_a`,
//! - stabilisation (Dohrmann–Bochev polynomial pressure projection) of the pressure increment:
//!   `S(Δp, q) = ∫ (1/μ) (Δp - Π0 Δp)(q - Π0 q) dV_0`, `Π0` the cell mean. It acts on the
//!   increment, like the pressure law itself: on the total pressure it would add a spurious
//!   volume change `S(p_n)/μ` at every step (results would depend on the number of steps, and a
//!   point held at fixed load would creep, also while its moduli age).
//!
//! The tangent is the exact linearisation: `K_uu = ∫ B_aᵀ c_mixed B_b + (∇N_a · τ_mixed ∇N_b) I`
//! with `c_mixed = c - ⅓ I ⊗ (Iᵀc + 2τ) + (⅔ tr τ - 2p) 𝕀` (the Lie derivative of `dev τ + p I`),
//! `K_up = ∫ ∇N_a N_b dV_0 = K_puᵀ`, `K_pp = -∫ N_a N_b / K dV_0 - S`.

use super::simplex::mass_entry;
use crate::tensor::{Tangent6, identity_mandel, sym_dyad_mandel, to_mandel};
use nalgebra::{Matrix3, Vector3};

/// Largest number of local dofs: 4 nodes × (3 displacements + 1 pressure).
pub const MAX_CELL_DOFS: usize = 16;

/// Everything the kernel needs about one cell at the current Newton iterate.
#[derive(Debug, Clone, Copy)]
pub struct CellState<'a> {
    /// Spatial dimension.
    pub dim: usize,
    /// Spatial shape-function gradients in the current configuration.
    pub gradients: &'a [Vector3<f64>],
    /// Stress-free measure `V_0 = v / J` of the cell.
    pub reference_measure: f64,
    /// `ln det f` of the step.
    pub log_det_f: f64,
    /// Kirchhoff stress from the material law.
    pub kirchhoff_stress: &'a Matrix3<f64>,
    /// Spatial tangent of the law (Mandel).
    pub tangent: &'a Tangent6,
    /// Nodal pressures at the iterate.
    pub pressure: &'a [f64],
    /// Nodal pressures at the start of the step.
    pub pressure_n: &'a [f64],
    /// Bulk modulus `K` of the pressure law.
    pub bulk_modulus: f64,
    /// Shear modulus `μ` scaling the stabilisation; `None` switches it off.
    pub stabilization_modulus: Option<f64>,
}

/// Mean nodal pressure `p̄ = Σ p_a / (d+1)`, exact cell average of the linear pressure.
pub fn mean_pressure(pressure: &[f64]) -> f64 {
    pressure.iter().sum::<f64>() / pressure.len() as f64
}

/// Mixed Kirchhoff stress `τ_mixed = dev τ + p̄ I`.
pub fn mixed_kirchhoff(tau: &Matrix3<f64>, p_mean: f64) -> Matrix3<f64> {
    crate::tensor::deviator(tau) + Matrix3::identity() * p_mean
}

/// Local residual (and, if `tangent` is given, the local matrix, row-major
/// `n_local × n_local`) in the interleaved local ordering `a·(dim+1) + c`.
pub fn cell_residual(cell: &CellState<'_>, residual: &mut [f64], tangent: Option<&mut [f64]>) {
    let dim = cell.dim;
    let npc = dim + 1;
    let per = dim + 1;
    let n_local = npc * per;
    let v0 = cell.reference_measure;
    let p_mean = mean_pressure(cell.pressure);
    let tau_m = mixed_kirchhoff(cell.kirchhoff_stress, p_mean);

    residual[..n_local].iter_mut().for_each(|r| *r = 0.0);
    for a in 0..npc {
        let force = tau_m * cell.gradients[a] * v0;
        for i in 0..dim {
            residual[a * per + i] = force[i];
        }
    }
    let inv_k = 1.0 / cell.bulk_modulus;
    let stab = cell.stabilization_modulus.map(|mu| 1.0 / mu);
    let mean_weight = v0 / (npc * npc) as f64;
    for a in 0..npc {
        let mut r = v0 / npc as f64 * cell.log_det_f;
        for b in 0..npc {
            let m = mass_entry(dim, v0, a == b);
            r -= inv_k * m * (cell.pressure[b] - cell.pressure_n[b]);
            if let Some(s) = stab {
                r -= s * (m - mean_weight) * (cell.pressure[b] - cell.pressure_n[b]);
            }
        }
        residual[a * per + dim] = r;
    }

    let Some(k) = tangent else { return };
    k[..n_local * n_local].iter_mut().for_each(|x| *x = 0.0);
    // c_mixed = c - 1/3 i (cᵀ i + 2 τ)ᵀ + (2/3 tr τ - 2 p̄) 𝕀
    let i6 = identity_mandel();
    let tau6 = to_mandel(cell.kirchhoff_stress);
    let row = cell.tangent.transpose() * i6 + tau6 * 2.0;
    let mut c_mixed = cell.tangent - i6 * row.transpose() / 3.0;
    let shift = 2.0 / 3.0 * cell.kirchhoff_stress.trace() - 2.0 * p_mean;
    for d in 0..6 {
        c_mixed[(d, d)] += shift;
    }
    let mut b = [[nalgebra::SVector::<f64, 6>::zeros(); 3]; 4];
    let mut cb = b;
    for a in 0..npc {
        for i in 0..dim {
            b[a][i] = sym_dyad_mandel(&Vector3::ith(i, 1.0), &cell.gradients[a]);
            cb[a][i] = c_mixed * b[a][i];
        }
    }
    for a in 0..npc {
        for bb in 0..npc {
            let geometric = cell.gradients[a].dot(&(tau_m * cell.gradients[bb])) * v0;
            for i in 0..dim {
                let r = a * per + i;
                for kk in 0..dim {
                    let c = bb * per + kk;
                    let mut v = b[a][i].dot(&cb[bb][kk]) * v0;
                    if i == kk {
                        v += geometric;
                    }
                    k[r * n_local + c] = v;
                }
                // K_up: ∂R_u,a,i / ∂p_b = V0 ∂_i N_a / npc
                let coupling = v0 * cell.gradients[a][i] / npc as f64;
                k[r * n_local + bb * per + dim] = coupling;
                // K_pu: ∂R_p,b / ∂u_a,i = V0 / npc ∂_i N_a (δ ln det f = div δu)
                k[(bb * per + dim) * n_local + r] = coupling;
            }
            let m = mass_entry(dim, v0, a == bb);
            let mut kpp = -inv_k * m;
            if let Some(s) = stab {
                kpp -= s * (m - mean_weight);
            }
            k[(a * per + dim) * n_local + bb * per + dim] = kpp;
        }
    }
}
