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
//! **Local or structural.** The participation ratio of the nodal mode `m_a`,
//! `P = (Σ_a |m_a|²)² / (N Σ_a |m_a|⁴)` over the `N` nodes with unknowns, is the fraction of the
//! nodes that move (1 for a uniform field, `1/N` for one node). `P·N` is the number of nodes that
//! take part. Below [`LOCAL_PARTICIPATION`] the mode is a local instability of a few nodes, not a
//! failure of the structure: measured on the Suiker squares of examples/07, 3 and 17 nodes of
//! 5.8k and 14k (`P` = 6e-4 and 1.2e-3) at the start of a corner arc and at the inside of a
//! corner, in yielded material under compression (probably a material instability of the
//! perfectly plastic law at finite strain; both sit where the swept mesh has short cells, at the
//! corners); a buckled or collapsing
//! structure moves a large part of its nodes (the Greenhill wall of tests/tests/activation_scene.rs:
//! `P` = 0.43).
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
/// A mode whose participation ratio is below this moves less than 1 % of the nodes: a local
/// instability (module doc). The measured local modes are 8–17× below it, the Greenhill wall's
/// buckling mode 43× above.
pub const LOCAL_PARTICIPATION: f64 = 0.01;

/// Local instability, elastic bifurcation or plastic mechanism, decided from how many nodes the
/// mode moves and where it deforms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mechanism {
    /// The mode moves a few nodes ([`LOCAL_PARTICIPATION`]): not a failure of the structure.
    LocalInstability,
    /// The mode deforms mostly elastic material: buckling.
    ElasticBuckling,
    /// The mode deforms mostly yielded material: plastic collapse by a mechanism.
    PlasticMechanism,
}

impl Mechanism {
    /// The name written to `summary.json` and printed.
    pub fn name(self) -> &'static str {
        match self {
            Self::LocalInstability => "local_instability",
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
    /// Participation ratio `P` of the nodal mode (module doc).
    pub participation: f64,
    /// `P·N`: how many nodes take part.
    pub participating_nodes: f64,
    /// Position (m, current configuration) of the node that moves most.
    pub location: [f64; 3],
    /// Share of the mode's deformation `Σ V ‖sym ∇m‖²` at yielded stress points.
    pub yielded_share: f64,
    /// Local instability, elastic buckling or plastic mechanism ([`LOCAL_PARTICIPATION`],
    /// [`PLASTIC_SHARE`]).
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

/// The unstable eigenpairs of a symmetric `S` of which only `apply_inverse(x) = S⁻¹x` is known,
/// by the Lanczos iteration from `start` (module doc): the `wanted` Ritz pairs with the most
/// negative Ritz values of `S⁻¹` (the negative eigenvalues of `S` closest to zero first), fewer
/// when the iteration ends (exhausted space, [`MAX_ITERATIONS`]) before as many converge; with
/// `wanted = 0`, or when no Ritz value is negative, the one pair with the largest Ritz value (the
/// positive eigenvalue closest to zero). An error when `start` is zero or a solve fails.
pub fn unstable_eigenpairs(
    start: &[f64],
    wanted: usize,
    mut apply_inverse: impl FnMut(&[f64]) -> Result<Vec<f64>, String>,
) -> Result<Vec<Eigenpair>, String> {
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
        let mut negative: Vec<usize> = (0..m).filter(|&i| values[i] < 0.0).collect();
        negative.sort_by(|&a, &c| values[a].total_cmp(&values[c]));
        let targets: Vec<usize> = if wanted == 0 || negative.is_empty() {
            vec![(0..m).max_by(|&a, &c| values[a].total_cmp(&values[c])).expect("at least one Ritz value")]
        } else {
            negative.into_iter().take(wanted).collect()
        };
        let residual = |i: usize| (b * eigen.eigenvectors[(m - 1, i)]).abs() / values[i].abs();
        // An invariant subspace (β = 0 to working precision) or the whole space: exact Ritz pairs.
        let exhausted = b <= 1e-14 * values[targets[0]].abs() || m == n;
        let enough = wanted == 0 || (targets.len() == wanted && values[targets[0]] < 0.0);
        let converged = enough && targets.iter().all(|&i| residual(i) < TOLERANCE);
        if converged || exhausted || m == MAX_ITERATIONS {
            return Ok(targets
                .into_iter()
                .map(|i| {
                    let mut vector = vec![0.0; n];
                    for (q, &c) in basis.iter().zip(eigen.eigenvectors.column(i).iter()) {
                        vector.iter_mut().zip(q).for_each(|(v, q)| *v += c * q);
                    }
                    let norm = dot(&vector, &vector).sqrt();
                    vector.iter_mut().for_each(|v| *v /= norm);
                    Eigenpair {
                        value: 1.0 / values[i],
                        vector,
                        iterations: m,
                        residual: if exhausted { 0.0 } else { residual(i) },
                    }
                })
                .collect());
        }
        beta.push(b);
        basis.push(w.iter().map(|v| v / b).collect());
    }
}

impl Simulation {
    /// The `wanted` unstable modes from the linear solver's last factorization (call it right
    /// after the accepted step whose tangent lost stability), the negative eigenvalues closest to
    /// zero first (fewer when the iteration does not resolve them all; [`unstable_eigenpairs`]),
    /// each classified (module doc). An error when the solver fails or there is no displacement
    /// unknown.
    pub(crate) fn buckling_modes(&mut self, wanted: usize) -> Result<Vec<BucklingMode>, String> {
        let system = self.attempt.system.as_ref().ok_or("no linear system has been built")?;
        let dofs = &system.dofs;
        let displacement: Vec<usize> =
            (0..dofs.n_dofs()).filter_map(|d| if dofs.is_pressure(d) { None } else { dofs.equation[d] }).collect();
        if displacement.is_empty() {
            return Err("the structure has no free displacement".into());
        }
        let n = dofs.n_equations;
        let dim = self.model.mesh.dim;
        let free_nodes =
            (0..dofs.n_nodes).filter(|&a| (0..dim).any(|i| dofs.equation[dofs.dof(a, i)].is_some())).count();
        // A deterministic start with a component along every mode: 1 + ½ sin k on the k-th
        // displacement equation.
        let start: Vec<f64> = (0..displacement.len()).map(|k| 1.0 + 0.5 * (k as f64).sin()).collect();
        let solver = &mut self.plugins.linear_solver;
        let mut rhs = vec![0.0; n];
        let pairs = unstable_eigenpairs(&start, wanted, |x| {
            rhs.iter_mut().for_each(|v| *v = 0.0);
            displacement.iter().zip(x).for_each(|(&e, &v)| rhs[e] = v);
            solver.solve(&mut rhs)?;
            Ok(displacement.iter().map(|&e| rhs[e]).collect())
        })?;
        let condensation = self.attempt.condensation.as_ref();
        let mut modes = Vec::with_capacity(pairs.len());
        for pair in pairs {
            let mut x = vec![0.0; n];
            displacement.iter().zip(&pair.vector).for_each(|(&e, &v)| x[e] = v);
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
            let (largest, at) = shape
                .iter()
                .enumerate()
                .map(|(a, v)| (v.norm(), a))
                .fold((0.0, 0), |m, v| if v.0 > m.0 { v } else { m });
            if largest > 0.0 {
                shape.iter_mut().for_each(|v| *v /= largest);
            }
            let participation = participation_ratio(&shape, free_nodes);
            let yielded_share = self.yielded_share(&shape)?;
            let mechanism = if participation < LOCAL_PARTICIPATION {
                Mechanism::LocalInstability
            } else if yielded_share > PLASTIC_SHARE {
                Mechanism::PlasticMechanism
            } else {
                Mechanism::ElasticBuckling
            };
            let position = self.model.mesh.nodes[at];
            modes.push(BucklingMode {
                eigenvalue: pair.value,
                iterations: pair.iterations,
                residual: pair.residual,
                participation,
                participating_nodes: participation * free_nodes as f64,
                location: [position.x, position.y, position.z],
                yielded_share,
                mechanism,
                shape,
            });
        }
        Ok(modes)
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

/// `P = (Σ_a |m_a|²)² / (N Σ_a |m_a|⁴)` over `n_nodes` nodes (the others hold zero); 0 for a zero
/// field.
pub fn participation_ratio(shape: &[Vector3<f64>], n_nodes: usize) -> f64 {
    let (second, fourth) = shape.iter().fold((0.0, 0.0), |(s, f), v| {
        let q = v.norm_squared();
        (s + q, f + q * q)
    });
    if fourth > 0.0 { second * second / (n_nodes as f64 * fourth) } else { 0.0 }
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
        let pairs = unstable_eigenpairs(&start, 1, rotated_inverse(&d)).expect("converges");
        assert!(pairs.len() == 1 && (pairs[0].value + 2.0).abs() < 1e-7, "{pairs:?}");
    }

    /// Two negative eigenvalues: the one closest to zero first, and both when both are wanted.
    #[test]
    fn negative_eigenvalues_come_closest_to_zero_first() {
        let d = [-5.0, 0.2, -0.5, 2.0, 3.0, 9.0, 12.0, 15.0];
        let start = [1.0, 0.5, -0.3, 0.2, 0.1, 0.7, 0.4, -0.2];
        let one = unstable_eigenpairs(&start, 1, rotated_inverse(&d)).expect("converges");
        assert!(one.len() == 1 && (one[0].value + 0.5).abs() < 1e-7, "{one:?}");
        let two = unstable_eigenpairs(&start, 2, rotated_inverse(&d)).expect("converges");
        assert!(two.len() == 2 && (two[0].value + 0.5).abs() < 1e-7 && (two[1].value + 5.0).abs() < 1e-7, "{two:?}");
    }

    /// A positive definite `S`: its smallest eigenvalue (the mode closest to instability).
    #[test]
    fn a_positive_definite_operator_gives_its_smallest_eigenvalue() {
        let d: Vec<f64> = (1..=30).map(|k| k as f64 * 0.5).collect();
        let pairs = unstable_eigenpairs(&vec![1.0; 30], 0, rotated_inverse(&d)).expect("converges");
        assert!(pairs.len() == 1 && (pairs[0].value - 0.5).abs() < 1e-7, "{pairs:?}");
        assert!(pairs[0].residual < TOLERANCE || pairs[0].iterations == 30, "{pairs:?}");
    }

    #[test]
    fn a_zero_start_is_an_error() {
        assert!(unstable_eigenpairs(&[0.0; 3], 0, rotated_inverse(&[1.0, 2.0, 3.0])).is_err());
    }

    /// The participation ratio: 1 for a uniform field, `1/N` for one moving node, `k/N` for `k`
    /// equal nodes; the nodes held at zero count in `N`.
    #[test]
    fn participation_counts_the_moving_nodes() {
        let uniform = vec![Vector3::new(0.0, 1.0, 0.0); 50];
        assert!((participation_ratio(&uniform, 50) - 1.0).abs() < 1e-12);
        let mut local = vec![Vector3::zeros(); 1000];
        local[7] = Vector3::new(0.3, 0.0, 0.4);
        assert!((participation_ratio(&local, 1000) - 1e-3).abs() < 1e-15);
        (10..15).for_each(|a| local[a] = Vector3::new(0.0, 0.0, 0.5));
        assert!((participation_ratio(&local, 1000) - 6e-3).abs() < 1e-15);
        assert_eq!(participation_ratio(&[Vector3::zeros(); 4], 4), 0.0);
    }
}
