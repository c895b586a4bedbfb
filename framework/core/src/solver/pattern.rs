//! Compressed-sparse-column patterns built from cell connectivity.

/// The sparsity pattern of a square matrix in compressed sparse columns, rows sorted per column.
///
/// Built from the equation numbers of every cell's dofs; rebuilt by the engine only when the
/// connectivity (remeshing, activation) or the set of equations (constraints) changes.
#[derive(Debug, Clone, PartialEq)]
pub struct SparsePattern {
    /// Number of rows and columns.
    pub n: usize,
    /// Column pointers, `n + 1` entries.
    pub col_ptr: Vec<usize>,
    /// Row indices, sorted within each column.
    pub row_idx: Vec<usize>,
}

impl SparsePattern {
    /// Pattern of `Σ_cells` dense blocks over the cells' equations (`None` = no equation, e.g. a
    /// Dirichlet dof). Every diagonal entry is present.
    pub fn from_cell_equations<'a>(n: usize, cells: impl Iterator<Item = &'a [Option<usize>]>) -> Self {
        let mut columns: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
        for eqs in cells {
            for &c in eqs.iter().flatten() {
                columns[c].extend(eqs.iter().flatten());
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for col in &mut columns {
            col.sort_unstable();
            col.dedup();
            row_idx.extend_from_slice(col);
            col_ptr.push(row_idx.len());
        }
        Self { n, col_ptr, row_idx }
    }

    /// The pattern as faer's symbolic CSC structure.
    pub fn to_faer(&self) -> faer::sparse::SymbolicSparseColMat<usize> {
        faer::sparse::SymbolicSparseColMat::new_checked(
            self.n,
            self.n,
            self.col_ptr.clone(),
            None,
            self.row_idx.clone(),
        )
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Position of entry `(row, col)` in the value array, if it is in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let start = self.col_ptr[col];
        let rows = &self.row_idx[start..self.col_ptr[col + 1]];
        rows.binary_search(&row).ok().map(|k| start + k)
    }

    /// Relative residual `|A x - b| / |b|` of a solution `x` (0 for `b = 0` and `A x = 0`), or
    /// infinity if `x` is not finite: the accuracy check of the direct solvers.
    pub fn relative_residual(&self, values: &[f64], x: &[f64], b: &[f64]) -> f64 {
        if x.iter().any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        let mut ax = vec![0.0; self.n];
        self.multiply(values, x, &mut ax);
        let r = ax.iter().zip(b).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        if r == 0.0 { 0.0 } else { r / b_norm }
    }

    /// `y = A x` for values on this pattern.
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for col in 0..self.n {
            for k in self.col_ptr[col]..self.col_ptr[col + 1] {
                y[self.row_idx[k]] += values[k] * x[col];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_of_two_overlapping_cells() {
        let a = [Some(0), Some(1), None];
        let b = [Some(1), Some(2)];
        let p = SparsePattern::from_cell_equations(3, [&a[..], &b[..]].into_iter());
        assert_eq!(p.col_ptr, vec![0, 2, 5, 7]);
        assert_eq!(p.row_idx, vec![0, 1, 0, 1, 2, 1, 2]);
        assert_eq!(p.position(2, 1), Some(4));
        assert_eq!(p.position(2, 0), None);
    }
}
