//! Sparse patterns and the built-in linear solvers.

mod faer_direct;
mod pattern;

pub use faer_direct::FaerLu;
pub use pattern::SparsePattern;
