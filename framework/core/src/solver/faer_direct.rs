//! Sparse direct solution through faer's supernodal LU with partial pivoting.
//!
//! LU rather than Cholesky/LDLᵀ because the mixed u–p effective matrix is indefinite (saddle
//! point) and, with follower loads or non-associative flow, unsymmetric. The symbolic analysis
//! (fill-reducing ordering and elimination structure) is computed once per pattern and shared
//! by every numeric factorization on that pattern.
//!
//! Partial pivoting does not stop on a singular matrix (a rigid-body mode left free by the
//! boundary conditions gives a tiny pivot and a huge but finite solution), so every solve checks
//! its residual `|A x - b| ≤ 1e-6 |b|` (one sparse product, cheap next to the factorization) and
//! reports a singular matrix otherwise.

use crate::plugin::linear_solver::{LinearSolver, LinearSolverStats};
use crate::solver::SparsePattern;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use std::time::Instant;

/// faer sparse LU with symbolic reuse.
#[derive(Default)]
pub struct FaerLu {
    structure: Option<SymbolicSparseColMat<usize>>,
    symbolic: Option<SymbolicLu<usize>>,
    factor: Option<Lu<usize, f64>>,
    pattern: Option<SparsePattern>,
    values: Vec<f64>,
    stats: LinearSolverStats,
}

/// Largest relative residual `|A x - b| / |b|` accepted from a solve.
const SOLVE_RESIDUAL_LIMIT: f64 = 1e-6;

impl FaerLu {
    /// A solver with no analysis yet.
    pub fn new() -> Self {
        Self::default()
    }
}

impl LinearSolver for FaerLu {
    fn name(&self) -> &str {
        "faer_lu"
    }

    fn analyze(&mut self, pattern: &SparsePattern) -> Result<(), String> {
        let start = Instant::now();
        let structure = pattern.to_faer();
        let symbolic =
            SymbolicLu::try_new(structure.as_ref()).map_err(|e| format!("symbolic LU analysis failed: {e:?}"))?;
        self.structure = Some(structure);
        self.symbolic = Some(symbolic);
        self.pattern = Some(pattern.clone());
        self.factor = None;
        self.stats.symbolic_factorizations += 1;
        self.stats.symbolic_seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    fn factorize(&mut self, pattern: &SparsePattern, values: &[f64]) -> Result<(), String> {
        let (Some(structure), Some(symbolic)) = (&self.structure, &self.symbolic) else {
            return Err("factorize called before analyze".into());
        };
        if structure.compute_nnz() != pattern.nnz() || values.len() != pattern.nnz() {
            return Err("values do not match the analysed pattern".into());
        }
        let start = Instant::now();
        let matrix = SparseColMatRef::new(structure.as_ref(), values);
        let lu = Lu::try_new_with_symbolic(symbolic.clone(), matrix)
            .map_err(|e| format!("numeric LU factorization failed (singular matrix?): {e:?}"))?;
        self.factor = Some(lu);
        self.values.clear();
        self.values.extend_from_slice(values);
        self.stats.numeric_factorizations += 1;
        self.stats.numeric_seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), String> {
        let Some(lu) = &self.factor else {
            return Err("solve called before factorize".into());
        };
        let start = Instant::now();
        let n = rhs.len();
        let b = rhs.to_vec();
        let column = faer::ColMut::from_slice_mut(rhs);
        lu.solve_in_place(column.as_mat_mut());
        self.stats.solves += 1;
        self.stats.solve_seconds += start.elapsed().as_secs_f64();
        let residual = self.pattern.as_ref().expect("analysed").relative_residual(&self.values, rhs, &b);
        if residual > SOLVE_RESIDUAL_LIMIT {
            return Err(format!(
                "the matrix is singular ({n} equations; relative residual of the solve {residual:.1e})"
            ));
        }
        Ok(())
    }

    fn stats(&self) -> LinearSolverStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A singular matrix (two equal rows) is reported, not solved.
    #[test]
    fn reports_singular_matrix() {
        let cells: [[Option<usize>; 2]; 1] = [[Some(0), Some(1)]];
        let pattern = SparsePattern::from_cell_equations(2, cells.iter().map(|c| &c[..]));
        let values = vec![1.0, 1.0, 1.0, 1.0];
        let mut solver = FaerLu::new();
        solver.analyze(&pattern).unwrap();
        let result = solver.factorize(&pattern, &values).and_then(|()| solver.solve(&mut [1.0, 2.0]));
        assert!(result.unwrap_err().contains("singular"));
    }

    /// A small unsymmetric, indefinite system solved twice on one analysis.
    #[test]
    fn solves_indefinite_system_with_symbolic_reuse() {
        // [[2, 1, 0], [1, 0, 1], [0, 3, -1]] in CSC on the full pattern of a 3-cell chain.
        let cells: [[Option<usize>; 3]; 1] = [[Some(0), Some(1), Some(2)]];
        let pattern = SparsePattern::from_cell_equations(3, cells.iter().map(|c| &c[..]));
        let dense = [[2.0, 1.0, 0.0], [1.0, 0.0, 1.0], [0.0, 3.0, -1.0]];
        let mut values = vec![0.0; pattern.nnz()];
        for (col, column) in (0..3).map(|c| (c, pattern.col_ptr[c]..pattern.col_ptr[c + 1])) {
            for k in column {
                values[k] = dense[pattern.row_idx[k]][col];
            }
        }
        let mut solver = FaerLu::new();
        solver.analyze(&pattern).unwrap();
        for scale in [1.0, 3.0] {
            let v: Vec<f64> = values.iter().map(|x| x * scale).collect();
            solver.factorize(&pattern, &v).unwrap();
            let x_true = [1.0, -2.0, 0.5];
            let mut b = vec![0.0; 3];
            pattern.multiply(&v, &x_true, &mut b);
            solver.solve(&mut b).unwrap();
            for i in 0..3 {
                // 1e-12: a 3x3 well-conditioned solve.
                assert!((b[i] - x_true[i]).abs() < 1e-12);
            }
        }
        assert_eq!(solver.stats().symbolic_factorizations, 1);
        assert_eq!(solver.stats().numeric_factorizations, 2);
    }
}
