//! Sparse symmetric LDLᵀ through faer, for the (symmetric quasi-definite) mixed u–p matrix,
//! with an automatic LU fallback.
//!
//! For hyperelastic laws, associative flow, gravity, dead loads and inertia, the effective
//! matrix is symmetric with a positive-definite displacement block and a negative-definite
//! pressure block (`K_pp = -(M/K + S)`): it is *quasi-definite*, so LDLᵀ without pivoting exists
//! for any symmetric ordering (Vanderbei 1995) and the fill-reducing AMD ordering can be used
//! freely. That is several times cheaper than LU (measured: `cargo bench -p strata-tests --bench
//! example_phases`). Where the assumptions fail — an unsymmetric matrix (follower pressure,
//! non-associative flow), a factorization error, or an inaccurate solve (a wrong-signed pivot
//! near a limit point) — the factorization is redone with LU on the same values, so Newton keeps
//! an exact linear solve; `stats().lu_fallbacks` counts those.

use super::FaerLu;
use crate::plugin::linear_solver::{LinearSolver, LinearSolverStats};
use crate::solver::SparsePattern;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{LdltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Side};
use std::time::Instant;

/// Relative asymmetry `max |A_ij - A_ji| / max |A|` above which the LU fallback is used.
const SYMMETRY_TOLERANCE: f64 = 1e-12;
/// Largest relative residual `|A x - b| / |b|` accepted from an LDLᵀ solve before the LU fallback.
const SOLVE_RESIDUAL_LIMIT: f64 = 1e-8;

/// faer sparse LDLᵀ with symbolic reuse and LU fallback.
#[derive(Default)]
pub struct FaerLdlt {
    structure: Option<SymbolicSparseColMat<usize>>,
    symbolic: Option<SymbolicCholesky<usize>>,
    pattern: Option<SparsePattern>,
    /// Position of entry `(j, i)` for the entry `(i, j)` at every value position.
    transpose: Vec<usize>,
    factor: Vec<f64>,
    values: Vec<f64>,
    lu: FaerLu,
    lu_analysed: bool,
    using_lu: bool,
    stats: LinearSolverStats,
}

impl FaerLdlt {
    /// A solver with no analysis yet.
    pub fn new() -> Self {
        Self::default()
    }

    fn fall_back_to_lu(&mut self) -> Result<(), String> {
        let pattern = self.pattern.as_ref().expect("analysed");
        if !self.lu_analysed {
            self.lu.analyze(pattern)?;
            self.lu_analysed = true;
        }
        self.lu.factorize(pattern, &self.values)?;
        self.using_lu = true;
        self.stats.lu_fallbacks += 1;
        Ok(())
    }
}

impl LinearSolver for FaerLdlt {
    fn name(&self) -> &str {
        "faer_ldlt"
    }

    fn analyze(&mut self, pattern: &SparsePattern) -> Result<(), String> {
        let start = Instant::now();
        let structure = pattern.to_faer();
        let symbolic =
            factorize_symbolic_cholesky(structure.as_ref(), Side::Lower, SymmetricOrdering::Amd, Default::default())
                .map_err(|e| format!("symbolic LDLT analysis failed: {e:?}"))?;
        self.transpose = (0..pattern.n)
            .flat_map(|col| (pattern.col_ptr[col]..pattern.col_ptr[col + 1]).map(move |k| (k, col)))
            .map(|(k, col)| {
                pattern.position(col, pattern.row_idx[k]).ok_or("the pattern is not structurally symmetric")
            })
            .collect::<Result<_, _>>()?;
        self.factor = vec![0.0; symbolic.len_val()];
        self.structure = Some(structure);
        self.symbolic = Some(symbolic);
        self.pattern = Some(pattern.clone());
        self.lu_analysed = false;
        self.stats.symbolic_factorizations += 1;
        self.stats.symbolic_seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    fn factorize(&mut self, pattern: &SparsePattern, values: &[f64]) -> Result<(), String> {
        let (Some(structure), Some(symbolic)) = (&self.structure, &self.symbolic) else {
            return Err("factorize called before analyze".into());
        };
        if values.len() != pattern.nnz() || structure.compute_nnz() != pattern.nnz() {
            return Err("values do not match the analysed pattern".into());
        }
        let start = Instant::now();
        self.values.clear();
        self.values.extend_from_slice(values);
        self.stats.numeric_factorizations += 1;
        let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let asymmetry = values.iter().zip(&self.transpose).fold(0.0f64, |m, (v, &t)| m.max((v - values[t]).abs()));
        let result = if asymmetry > SYMMETRY_TOLERANCE * scale {
            self.fall_back_to_lu()
        } else {
            let par = faer::get_global_parallelism();
            let mut buffer = MemBuffer::new(symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()));
            let matrix = SparseColMatRef::new(structure.as_ref(), values);
            let outcome = symbolic.factorize_numeric_ldlt(
                &mut self.factor,
                matrix,
                Side::Lower,
                LdltRegularization::default(),
                par,
                MemStack::new(&mut buffer),
                Default::default(),
            );
            match outcome {
                Ok(_) => {
                    self.using_lu = false;
                    Ok(())
                }
                Err(_) => self.fall_back_to_lu(),
            }
        };
        self.stats.numeric_seconds += start.elapsed().as_secs_f64();
        result
    }

    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), String> {
        if self.using_lu {
            return self.lu.solve(rhs);
        }
        let (Some(symbolic), Some(pattern)) = (&self.symbolic, &self.pattern) else {
            return Err("solve called before factorize".into());
        };
        let start = Instant::now();
        let b = rhs.to_vec();
        let par = faer::get_global_parallelism();
        let mut buffer = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, par));
        let column = faer::ColMut::from_slice_mut(rhs);
        LdltRef::new(symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            column.as_mat_mut(),
            par,
            MemStack::new(&mut buffer),
        );
        self.stats.solves += 1;
        self.stats.solve_seconds += start.elapsed().as_secs_f64();
        if pattern.relative_residual(&self.values, rhs, &b) <= SOLVE_RESIDUAL_LIMIT {
            return Ok(());
        }
        // A wrong-signed or tiny pivot (not quasi-definite here): redo with LU.
        self.fall_back_to_lu()?;
        rhs.copy_from_slice(&b);
        self.lu.solve(rhs)
    }

    fn stats(&self) -> LinearSolverStats {
        let lu = self.lu.stats();
        LinearSolverStats {
            symbolic_factorizations: self.stats.symbolic_factorizations + lu.symbolic_factorizations,
            numeric_factorizations: self.stats.numeric_factorizations,
            solves: self.stats.solves + lu.solves,
            symbolic_seconds: self.stats.symbolic_seconds + lu.symbolic_seconds,
            numeric_seconds: self.stats.numeric_seconds,
            solve_seconds: self.stats.solve_seconds + lu.solve_seconds,
            lu_fallbacks: self.stats.lu_fallbacks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn system(dense: &[[f64; 3]; 3]) -> (SparsePattern, Vec<f64>) {
        let cells: [[Option<usize>; 3]; 1] = [[Some(0), Some(1), Some(2)]];
        let pattern = SparsePattern::from_cell_equations(3, cells.iter().map(|c| &c[..]));
        let mut values = vec![0.0; pattern.nnz()];
        for col in 0..3 {
            for k in pattern.col_ptr[col]..pattern.col_ptr[col + 1] {
                values[k] = dense[pattern.row_idx[k]][col];
            }
        }
        (pattern, values)
    }

    fn solve(dense: &[[f64; 3]; 3]) -> (Vec<f64>, LinearSolverStats) {
        let (pattern, values) = system(dense);
        let mut solver = FaerLdlt::new();
        solver.analyze(&pattern).unwrap();
        solver.factorize(&pattern, &values).unwrap();
        let x_true = [1.0, -2.0, 0.5];
        let mut b = vec![0.0; 3];
        pattern.multiply(&values, &x_true, &mut b);
        solver.solve(&mut b).unwrap();
        for i in 0..3 {
            // 1e-12: a 3x3 well-conditioned solve.
            assert!((b[i] - x_true[i]).abs() < 1e-12, "{b:?}");
        }
        (b, solver.stats())
    }

    /// A quasi-definite matrix (2x2 positive block, 1x1 negative block) is solved by LDLᵀ.
    #[test]
    fn solves_quasi_definite_system_without_fallback() {
        let (_, stats) = solve(&[[4.0, 1.0, 1.0], [1.0, 3.0, 0.5], [1.0, 0.5, -2.0]]);
        assert_eq!(stats.lu_fallbacks, 0);
    }

    /// An unsymmetric matrix goes to LU.
    #[test]
    fn unsymmetric_matrix_falls_back_to_lu() {
        let (_, stats) = solve(&[[4.0, 1.0, 0.0], [2.0, 3.0, 0.5], [1.0, 0.5, -2.0]]);
        assert_eq!(stats.lu_fallbacks, 1);
    }
}
