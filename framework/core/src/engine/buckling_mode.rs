//! The buckling mode at a loss of stability: the unstable eigenvector of the tangent's
//! displacement Schur complement, by a Lanczos iteration on its inverse with the last
//! factorization, and the share of its deformation in yielded material.
//!
//! The mixed tangent `K = [[K_uu, K_up], [K_pu, −C]]` is factorized by the Newton iteration. A
//! solve with a right-hand side `[b; 0]` returns `x = S⁻¹ b` in its displacement part, with
//! `S = K_uu + K_up C⁻¹ K_pu` the stiffness of the structure with the pressure eliminated (its
//! negative eigenvalues are the negative pivots beyond the pressure equations that the stability
//! check counts).
//!
//! **Which eigenvector.** Plain inverse iteration converges to the eigenvalue of `S` closest to
//! zero, and that may be a small *positive* one while the negative pivot belongs to another mode
//! (measured on the 250 mm square of examples/07: `+1.5e-2 N/m` with one negative pivot). The
//! Lanczos iteration on `A = S⁻¹` (with full reorthogonalisation) converges to both ends of the
//! spectrum of `A` at once; the mode is the Ritz pair `(θ, y)` with the most negative `θ` — the
//! negative eigenvalue `λ = 1/θ` of `S` closest to zero, the mode that has just crossed — or,
//! when no Ritz value is negative, the largest `θ` (the positive `λ` closest to zero). It stops
//! when the Ritz residual `‖A y − θ y‖ = |β_j s_j|` (`β_j` the last Lanczos coefficient, `s_j`
//! the last component of the Ritz vector of the tridiagonal matrix) is below
//! [`TOLERANCE`]` · |θ|`.
//!
//! **Elastic or plastic.** The mode's deformation `ε(m) = sym ∇m` at each stress point, weighted
//! by its measure, gives the share `Σ_yielded V ‖ε(m)‖² / Σ V ‖ε(m)‖²` of the mode that deforms
//! yielded material. Above one half the instability is a plastic mechanism (the yielded region
//! gives way), below it an elastic bifurcation (buckling of the still elastic structure).

use super::simulation::Simulation;
use nalgebra::{DMatrix, Matrix3, SymmetricEigen, Vector3};
use serde::Serialize;

/// Lanczos steps at most (each one solve with the last factorization and one stored vector of
/// the displacement equations).
const MAX_ITERATIONS: usize = 80;
/// Converged when the Ritz residual `‖S⁻¹y − θy‖` of the unit Ritz vector is below this times
/// `|θ|`: the eigenvalue is then correct to about its square (Rayleigh quotient of a symmetric
/// operator) and the shape to better than plotting accuracy.
pub const TOLERANCE: f64 = 1e-8;
/// The mode is a plastic mechanism when more than this share of its deformation is in yielded
/// material (see the module doc).
pub const PLASTIC_SHARE: f64 = 0.5;

/// Elastic bifurcation or plastic mechanism, decided from where the mode deforms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mechanism {
    /// The mode deforms mostly elastic material: buckling.
    ElasticBuckling,
    /// The mode deforms mostly yielded material: plastic collapse by a mechanism.
    PlasticMechanism,
}

impl Mechanism {
    /// The name written to `summary.json` and printed.
    pub fn name(self) -> &'static str {
        match self {
            Self::ElasticBuckling => "elastic_buckling",
            Self::PlasticMechanism => "plastic_mechanism",
        }
    }
}

/// The estimated buckling mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BucklingMode {
    /// Eigenvalue estimate of the displacement Schur complement, N/m (N per unit depth in 2D);
    /// negative for an unstable mode.
    pub eigenvalue: f64,
    /// Lanczos steps done.
    pub iterations: usize,
    /// Relative Ritz residual `‖S⁻¹y − θy‖ / |θ|` of the last step.
    pub residual: f64,
    /// Share of the mode's deformation `Σ V ‖sym ∇m‖²` at yielded stress points.
    pub yielded_share: f64,
    /// Elastic buckling or plastic mechanism ([`PLASTIC_SHARE`]).
    pub mechanism: Mechanism,
    /// The mode per node, scaled to a largest nodal length of 1 (zero where a Dirichlet
    /// condition holds the node); written to the VTU files as `buckling_mode`.
    #[serde(skip)]
    pub shape: Vec<Vector3<f64>>,
}

/// An eigenpair of `S` from the Lanczos iteration on `S⁻¹`.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpair {
    /// `λ = 1/θ`.
    pub value: f64,
    /// The unit Ritz vector.
    pub vector: Vec<f64>,
    /// Lanczos steps done.
    pub iterations: usize,
    /// `‖S⁻¹y − θy‖ / |θ|`.
    pub residual: f64,
}

/// The unstable eigenpair of a symmetric `S` of which only `apply_inverse(x) = S⁻¹x` is known:
/// the Ritz pair of the Lanczos iteration from `start` with the most negative Ritz value of
/// `S⁻¹`, or its largest one when none is negative (module doc). With `negative_expected` (the
/// factorization counted an unstable mode) a converged positive pair does not stop the
/// iteration: the negative end of the spectrum may show only after more steps. An error when
/// `start` is zero or a solve fails.
pub fn unstable_eigenpair(
    start: &[f64],
    negative_expected: bool,
    mut apply_inverse: impl FnMut(&[f64]) -> Result<Vec<f64>, String>,
) -> Result<Eigenpair, String> {
    let n = start.len();
    let norm = dot(start, start).sqrt();
    if norm == 0.0 {
        return Err("the start vector of the Lanczos iteration is zero".into());
    }
    let mut basis: Vec<Vec<f64>> = vec![start.iter().map(|v| v / norm).collect()];
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    loop {
        let j = basis.len() - 1;
        let mut w = apply_inverse(&basis[j])?;
        alpha.push(dot(&w, &basis[j]));
        // Full reorthogonalisation, twice (Gram–Schmidt twice is enough), keeps the Ritz values
        // free of the spurious copies plain Lanczos produces in floating point.
        for _ in 0..2 {
            for q in &basis {
                let c = dot(&w, q);
                w.iter_mut().zip(q).for_each(|(w, q)| *w -= c * q);
            }
        }
        let b = dot(&w, &w).sqrt();
        let m = alpha.len();
        let tridiagonal = DMatrix::from_fn(m, m, |r, c| match r.abs_diff(c) {
            0 => alpha[r],
            1 => beta[r.min(c)],
            _ => 0.0,
        });
        let eigen = SymmetricEigen::new(tridiagonal);
        let values = eigen.eigenvalues.as_slice();
        let target = match (0..m).filter(|&i| values[i] < 0.0).min_by(|&a, &b| values[a].total_cmp(&values[b])) {
            Some(i) => i,
            None => (0..m).max_by(|&a, &b| values[a].total_cmp(&values[b])).expect("at least one Ritz value"),
        };
        let theta = values[target];
        let s = eigen.eigenvectors.column(target);
        let residual = (b * s[m - 1]).abs() / theta.abs();
        // An invariant subspace (β = 0 to working precision) or the whole space: exact Ritz pairs.
        let exhausted = b <= 1e-14 * theta.abs() || m == n;
        let converged = residual < TOLERANCE && (theta < 0.0 || !negative_expected);
        if converged || exhausted || m == MAX_ITERATIONS {
            let mut vector = vec![0.0; n];
            for (q, &c) in basis.iter().zip(s.iter()) {
                vector.iter_mut().zip(q).for_each(|(v, q)| *v += c * q);
            }
            let norm = dot(&vector, &vector).sqrt();
            vector.iter_mut().for_each(|v| *v /= norm);
            return Ok(Eigenpair {
                value: 1.0 / theta,
                vector,
                iterations: m,
                residual: if exhausted { 0.0 } else { residual },
            });
        }
        beta.push(b);
        basis.push(w.iter().map(|v| v / b).collect());
    }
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
        let start: Vec<f64> = (0..displacement.len()).map(|k| 1.0 + 0.5 * (k as f64).sin()).collect();
        let negative_expected = self.unstable_modes().is_some_and(|m| m > 0);
        let solver = &mut self.plugins.linear_solver;
        let mut rhs = vec![0.0; n];
        let pair = unstable_eigenpair(&start, negative_expected, |x| {
            rhs.iter_mut().for_each(|v| *v = 0.0);
            displacement.iter().zip(x).for_each(|(&e, &v)| rhs[e] = v);
            solver.solve(&mut rhs)?;
            Ok(displacement.iter().map(|&e| rhs[e]).collect())
        })?;
        let mut x = vec![0.0; n];
        displacement.iter().zip(&pair.vector).for_each(|(&e, &v)| x[e] = v);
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
        let yielded_share = self.yielded_share(&shape)?;
        let mechanism =
            if yielded_share > PLASTIC_SHARE { Mechanism::PlasticMechanism } else { Mechanism::ElasticBuckling };
        Ok(BucklingMode {
            eigenvalue: pair.value,
            iterations: pair.iterations,
            residual: pair.residual,
            yielded_share,
            mechanism,
            shape,
        })
    }

    /// `Σ_yielded V ‖sym ∇m‖² / Σ V ‖sym ∇m‖²` over the stress points for the nodal field `m`
    /// (gradients of the start of the step, current measures); 0 when `m` does not deform.
    fn yielded_share(&self, shape: &[Vector3<f64>]) -> Result<f64, String> {
        let yielded = self.yielded_points();
        let (mut in_yielded, mut total) = (0.0, 0.0);
        for (k, &is_yielded) in yielded.iter().enumerate() {
            let geometry = self.material.geometry.get(k).ok_or_else(|| {
                format!("stress point {k} of {} has no geometry for its measure", self.material.points.len())
            })?;
            let gradient: Matrix3<f64> = self
                .material
                .points
                .nodes(k)
                .iter()
                .zip(&geometry.gradients_n)
                .map(|(&a, g)| shape[a] * g.transpose())
                .sum();
            let strain = 0.5 * (gradient + gradient.transpose());
            let energy = geometry.reference_measure * self.jacobian[k] * strain.norm_squared();
            total += energy;
            if is_yielded {
                in_yielded += energy;
            }
        }
        Ok(if total > 0.0 { in_yielded / total } else { 0.0 })
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `S = R diag(d) Rᵀ` with a rotation `R` that mixes all coordinates, applied as `S⁻¹`.
    fn rotated_inverse(d: &[f64]) -> impl FnMut(&[f64]) -> Result<Vec<f64>, String> {
        let n = d.len();
        let r = DMatrix::from_fn(n, n, |i, j| ((i * n + j) as f64 * 0.7).sin() + if i == j { 2.0 } else { 0.0 });
        let q = r.qr().q();
        let inverse = &q
            * DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(n, d.iter().map(|v| 1.0 / v)))
            * q.transpose();
        move |x| Ok((&inverse * nalgebra::DVector::from_column_slice(x)).as_slice().to_vec())
    }

    /// The case plain inverse iteration gets wrong: a positive eigenvalue closer to zero than
    /// the negative one. The negative one comes out, to the tolerance.
    #[test]
    fn finds_the_negative_eigenvalue_behind_a_smaller_positive_one() {
        let d = [0.3, -2.0, 1.0, 3.0, 5.0, 7.0, 10.0, 40.0];
        let start = vec![1.0; d.len()];
        let pair = unstable_eigenpair(&start, true, rotated_inverse(&d)).expect("converges");
        assert!((pair.value + 2.0).abs() < 1e-7, "{pair:?}");
    }

    /// Two negative eigenvalues: the one closest to zero (the mode that crossed last).
    #[test]
    fn of_two_negative_eigenvalues_takes_the_one_closest_to_zero() {
        let d = [-5.0, 0.2, -0.5, 2.0, 3.0, 9.0];
        let pair = unstable_eigenpair(&[1.0, 0.5, -0.3, 0.2, 0.1, 0.7], true, rotated_inverse(&d)).expect("converges");
        assert!((pair.value + 0.5).abs() < 1e-7, "{pair:?}");
    }

    /// A positive definite `S`: its smallest eigenvalue (the mode closest to instability).
    #[test]
    fn a_positive_definite_operator_gives_its_smallest_eigenvalue() {
        let d: Vec<f64> = (1..=30).map(|k| k as f64 * 0.5).collect();
        let pair = unstable_eigenpair(&vec![1.0; 30], false, rotated_inverse(&d)).expect("converges");
        assert!((pair.value - 0.5).abs() < 1e-7, "{pair:?}");
        assert!(pair.residual < TOLERANCE || pair.iterations == 30, "{pair:?}");
    }

    #[test]
    fn a_zero_start_is_an_error() {
        assert!(unstable_eigenpair(&[0.0; 3], false, rotated_inverse(&[1.0, 2.0, 3.0])).is_err());
    }
}
