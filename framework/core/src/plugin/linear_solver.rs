//! The linear-solver extension point.

use crate::solver::SparsePattern;

/// Statistics a linear solver keeps over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct LinearSolverStats {
    /// Symbolic analyses (one per change of sparsity pattern).
    pub symbolic_factorizations: usize,
    /// Numeric factorizations.
    pub numeric_factorizations: usize,
    /// Solves.
    pub solves: usize,
    /// Seconds spent in symbolic analysis.
    pub symbolic_seconds: f64,
    /// Seconds spent in numeric factorization.
    pub numeric_seconds: f64,
    /// Seconds spent in triangular solves.
    pub solve_seconds: f64,
    /// Factorizations that fell back to a more general method (e.g. LDLᵀ → LU).
    pub lu_fallbacks: usize,
}

/// Inertia of a symmetric matrix: the numbers of positive, negative and zero eigenvalues, which by
/// Sylvester's law of inertia are those of the pivots `D` of any factorization `P A Pᵀ = L D Lᵀ`.
///
/// The mixed u–p matrix of a stable state is quasi-definite, with exactly as many negative
/// eigenvalues as pressure equations; more negative ones mean the displacement block (after the
/// Schur complement) has lost positive definiteness, i.e. a buckling or limit point was passed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Inertia {
    /// Pivots `d > 0` (not zero to working precision).
    pub positive: usize,
    /// Pivots `d < 0` (not zero to working precision).
    pub negative: usize,
    /// Pivots that are zero to working precision (each solver documents its test).
    pub zero: usize,
}

/// Solves `A x = b` for the (generally unsymmetric, indefinite) effective matrix of a Newton
/// iteration, stored in compressed sparse columns on a [`SparsePattern`].
///
/// Contract: `analyze` is called once per pattern (the engine calls it again only when the
/// connectivity or the constraint structure changes); `factorize` with new values on the same
/// pattern reuses the analysis; `solve` overwrites `rhs` with the solution.
pub trait LinearSolver: Send + Sync {
    /// Registry name.
    fn name(&self) -> &str;
    /// Symbolic analysis of a new pattern.
    fn analyze(&mut self, pattern: &SparsePattern) -> Result<(), String>;
    /// Numeric factorization of `values` (in the pattern's CSC order).
    fn factorize(&mut self, pattern: &SparsePattern, values: &[f64]) -> Result<(), String>;
    /// Solves with the last factorization, in place.
    fn solve(&mut self, rhs: &mut [f64]) -> Result<(), String>;
    /// Run statistics.
    fn stats(&self) -> LinearSolverStats;
    /// The inertia of the last factorized matrix, if the solver knows it (a symmetric
    /// factorization that completed); `None` otherwise, and by default.
    fn inertia(&self) -> Option<Inertia> {
        None
    }
}
