//! The tying extension point: glue non-matching meshes by linear constraints.

use crate::mesh::Mesh;

/// One tied (slave) degree of freedom: `u_dof = Σ_m w_m u_m` over its masters.
#[derive(Debug, Clone, PartialEq)]
pub struct TiedDof {
    /// Global dof index of the tied dof (see [`crate::fem::DofMap::dof`]).
    pub dof: usize,
    /// Master dofs and weights (one row of the transmission matrix `T = D^{-1} M`).
    pub masters: Vec<(usize, f64)>,
}

/// The constraint of one step: the rows of the modified transmission matrix `T̂` that differ from
/// the identity. Empty means nothing is tied this step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinearConstraints {
    /// Tied dofs; a master must not itself be tied.
    pub tied: Vec<TiedDof>,
}

/// Builds the tying constraint once per step, before the Newton iterations.
///
/// Contract: called once per step with the mesh at the start of the step; the constraint is kept
/// through all Newton iterations of that step; the engine condenses the linear system as
/// `T̂ᵀ K T̂ Δu_c = -T̂ᵀ R` and expands `Δu = T̂ Δu_c`.
pub trait Tying: Send + Sync {
    /// Registry name.
    fn name(&self) -> &str;
    /// The constraint for the coming step. `dofs_per_node` is `dim + 1` (displacements, pressure).
    fn build(&mut self, mesh: &Mesh, dofs_per_node: usize) -> Result<LinearConstraints, String>;
}
