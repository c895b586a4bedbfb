//! Finite elements: simplex geometry, degrees of freedom, stress points (cell or smoothed
//! gradients) and the mixed u–p kernel.

pub mod dofs;
pub mod mixed_up;
pub mod pressure_projection;
pub mod recovery;
pub mod simplex;
pub mod stress_points;

pub use dofs::DofMap;
