//! Sparse patterns and the built-in linear solvers.

mod faer_direct;
mod faer_ldlt;
mod pattern;

pub use faer_direct::FaerLu;
pub use faer_ldlt::FaerLdlt;
pub use pattern::SparsePattern;
