//! The buckling mode at a loss of stability: the eigenvector of the tangent's displacement
//! Schur complement closest to zero, by inverse iteration with the last factorization.
//!
//! The mixed tangent `K = [[K_uu, K_up], [K_pu, −C]]` is factorized by the Newton iteration. A
//! solve with a right-hand side `[b; 0]` returns `x = S⁻¹ b` in its displacement part, with
//! `S = K_uu + K_up C⁻¹ K_pu` the stiffness of the structure with the pressure eliminated (its
//! negative eigenvalues are the negative pivots beyond the pressure equations that the stability
//! check counts). Inverse iteration
//!
//! `x_{k+1} = S⁻¹ x_k / ‖S⁻¹ x_k‖`
//!
//! converges to the eigenvector of `S` whose eigenvalue is closest to zero, at the rate
//! `|λ₁/λ₂|` per iteration: at a loss of stability `λ₁` has just crossed zero, so the rate is
//! fast. The eigenvalue estimate is the Rayleigh quotient of `S⁻¹`, `λ ≈ xᵀx / xᵀS⁻¹x` (N/m, the
//! unit of a stiffness), negative when the mode is unstable.

use super::simulation::Simulation;
use nalgebra::Vector3;
use serde::Serialize;

/// Inverse iterations at most.
const MAX_ITERATIONS: usize = 50;
/// Converged when successive normalised iterates differ by less than this (`‖x_{k+1} ∓ x_k‖`,
/// both of norm 1): the shape is then drawn to better than plotting accuracy.
const TOLERANCE: f64 = 1e-8;

/// The estimated buckling mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BucklingMode {
    /// Eigenvalue estimate of the displacement Schur complement, N/m (N per unit depth in 2D).
    pub eigenvalue: f64,
    /// Inverse iterations done.
    pub iterations: usize,
    /// `‖x_k − x_{k−1}‖` of the last iteration (both of norm 1, signs aligned).
    pub change: f64,
    /// The mode per node, scaled to a largest nodal length of 1 (zero where a Dirichlet
    /// condition holds the node); written to the VTU files as `buckling_mode`.
    #[serde(skip)]
    pub shape: Vec<Vector3<f64>>,
}

impl Simulation {
    /// The buckling mode from the linear solver's last factorization (call it right after the
    /// accepted step whose tangent lost stability). An error when the solver fails or there is
    /// no displacement unknown.
    pub(crate) fn buckling_mode(&mut self) -> Result<BucklingMode, String> {
        let system = self.attempt.system.as_ref().ok_or("no linear system has been built")?;
        let dofs = &system.dofs;
        let displacement: Vec<usize> =
            (0..dofs.n_dofs()).filter_map(|d| if dofs.is_pressure(d) { None } else { dofs.equation[d] }).collect();
        if displacement.is_empty() {
            return Err("the structure has no free displacement".into());
        }
        let n = dofs.n_equations;
        // A deterministic start with a component along every mode: 1 + ½ sin k on the k-th
        // displacement equation.
        let mut x = vec![0.0; n];
        for (k, &e) in displacement.iter().enumerate() {
            x[e] = 1.0 + 0.5 * (k as f64).sin();
        }
        normalise(&mut x);
        let (mut iterations, mut change, mut rayleigh) = (0, f64::INFINITY, 0.0);
        let mut y = vec![0.0; n];
        while iterations < MAX_ITERATIONS && change > TOLERANCE {
            y.iter_mut().for_each(|v| *v = 0.0);
            for &e in &displacement {
                y[e] = x[e];
            }
            self.plugins.linear_solver.solve(&mut y)?;
            let mut next = vec![0.0; n];
            for &e in &displacement {
                next[e] = y[e];
            }
            let x_s_inv_x: f64 = displacement.iter().map(|&e| x[e] * next[e]).sum();
            rayleigh = 1.0 / x_s_inv_x;
            normalise(&mut next);
            let sign = if displacement.iter().map(|&e| x[e] * next[e]).sum::<f64>() < 0.0 { -1.0 } else { 1.0 };
            change = displacement.iter().map(|&e| (next[e] - sign * x[e]).powi(2)).sum::<f64>().sqrt();
            x = next;
            iterations += 1;
        }
        let condensation = self.attempt.condensation.as_ref();
        let dim = self.model.mesh.dim;
        let value = |d: usize| match condensation {
            Some(c) => c.expand(d, dofs).iter().map(|&(e, w)| w * x[e]).sum(),
            None => dofs.equation[d].map_or(0.0, |e| x[e]),
        };
        let mut shape: Vec<Vector3<f64>> = (0..dofs.n_nodes)
            .map(|a| {
                let mut v = Vector3::zeros();
                (0..dim).for_each(|i| v[i] = value(dofs.dof(a, i)));
                v
            })
            .collect();
        let largest = shape.iter().map(|v| v.norm()).fold(0.0, f64::max);
        if largest > 0.0 {
            shape.iter_mut().for_each(|v| *v /= largest);
        }
        Ok(BucklingMode { eigenvalue: rayleigh, iterations, change, shape })
    }
}

fn normalise(x: &mut [f64]) {
    let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 0.0 {
        x.iter_mut().for_each(|v| *v /= norm);
    }
}
