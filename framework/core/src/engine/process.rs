//! The Dirichlet conditions a printing process adds to a step: the contact set of the rigid
//! obstacles (`contact.rs`) and the inlet row (`inlet.rs`). Both change from step to step, so
//! they are kept apart from the model's fixed conditions.

use super::simulation::Simulation;

/// What the process prescribes over one attempt.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct ProcessIncrements {
    /// `(dof, increment)` of every process dof.
    pub dofs: Vec<(usize, f64)>,
    /// `(dof, c)`: the constant of every tied contact row (engine/contact.rs), an increment of a
    /// dof that is tied, not prescribed.
    pub offsets: Vec<(usize, f64)>,
    /// The inlet's downward motion relative to the nozzle, `∫ Q dt / A`, m (0 without an
    /// inlet); the measure extruded by the attempt is `A` times it (`A` = `Inlet::area`).
    pub inlet_advance: f64,
}

impl Simulation {
    /// The dofs the process prescribes in this step: the Dirichlet contact dofs, then every
    /// component of every inlet node (an inlet node is never a contact node).
    pub(crate) fn process_dofs(&self) -> Vec<usize> {
        let per = self.dim() + 1;
        let mut dofs: Vec<usize> = self.contact_dofs();
        for n in self.inlet_nodes() {
            dofs.extend((0..self.dim()).map(|k| n * per + k));
        }
        dofs
    }

    /// The increments the process prescribes over the attempt from `t_n` to `t`: contact
    /// increments from the obstacles' positions at `t`, inlet increments from the nozzle motion
    /// and the inlet rate.
    pub(crate) fn process_increments(&self, t: f64) -> Result<ProcessIncrements, String> {
        let per = self.dim() + 1;
        let contact = self.contact_increments(t)?;
        let mut dofs = contact.dofs;
        let mut inlet_advance = 0.0;
        if let Some((motion, relative)) = self.inlet_increment(t)? {
            let up = self.dim() - 1;
            for n in self.inlet_nodes() {
                for k in 0..self.dim() {
                    dofs.push((n * per + k, if k == up { motion[k] - relative } else { motion[k] }));
                }
            }
            inlet_advance = relative;
        }
        Ok(ProcessIncrements { dofs, offsets: contact.offsets, inlet_advance })
    }

    /// The force the inlet exerts on the material at the last accepted step (the reactions
    /// `R = f_int − f_ext` at its prescribed dofs), N (per unit depth in 2D); zero without an
    /// inlet or before the first step.
    pub fn inlet_force(&self) -> nalgebra::Vector3<f64> {
        let per = self.dim() + 1;
        let mut force = nalgebra::Vector3::zeros();
        if self.reactions.supports.len() != self.model.mesh.n_nodes() * per {
            return force;
        }
        for n in self.inlet_nodes() {
            for k in 0..self.dim() {
                force[k] += self.reactions.supports[n * per + k];
            }
        }
        force
    }
}
