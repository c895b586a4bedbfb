//! Finite elements: simplex geometry, degrees of freedom and the mixed u–p cell kernel.

pub mod dofs;
pub mod mixed_up;
pub mod simplex;

pub use dofs::DofMap;
