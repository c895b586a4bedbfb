//! Sparse direct solution through faer's supernodal LU with partial pivoting.
//!
//! LU rather than Cholesky/LDLᵀ because the mixed u–p effective matrix is indefinite (saddle
//! point) and, with follower loads or non-associative flow, unsymmetric. The symbolic analysis
//! (fill-reducing ordering and elimination structure) is computed once per pattern and shared
//! by every numeric factorization on that pattern.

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
    stats: LinearSolverStats,
}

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
        let structure = SymbolicSparseColMat::new_checked(
            pattern.n,
            pattern.n,
            pattern.col_ptr.clone(),
            None,
            pattern.row_idx.clone(),
        );
        let symbolic =
            SymbolicLu::try_new(structure.as_ref()).map_err(|e| format!("symbolic LU analysis failed: {e:?}"))?;
        self.structure = Some(structure);
        self.symbolic = Some(symbolic);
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
        let column = faer::ColMut::from_slice_mut(rhs);
        lu.solve_in_place(column.as_mat_mut());
        self.stats.solves += 1;
        self.stats.solve_seconds += start.elapsed().as_secs_f64();
        if rhs.iter().any(|v| !v.is_finite()) {
            return Err(format!("linear solve produced non-finite values ({n} unknowns): the matrix is singular"));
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
