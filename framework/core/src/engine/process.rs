//! The Dirichlet conditions a printing process adds to a step: the contact set of the rigid
//! obstacles (`contact.rs`) and the inlet row (`inlet.rs`). Both change from step to step, so
//! they are kept apart from the model's fixed conditions.

use super::simulation::Simulation;

impl Simulation {
    /// The dofs the process prescribes in this step: the contact dofs, then both components of
    /// every inlet node (an inlet node is never a contact node).
    pub(crate) fn process_dofs(&self) -> Vec<usize> {
        let per = self.dim() + 1;
        let mut dofs: Vec<usize> = self.contact_dofs().into_iter().map(|(d, _)| d).collect();
        for n in self.inlet_row() {
            dofs.extend((0..self.dim()).map(|k| n * per + k));
        }
        dofs
    }

    /// `(dof, increment)` of every process dof over the attempt from `t_n` to `t` (contact
    /// increments from the obstacles' positions at `t`, inlet increments from the nozzle motion
    /// and the inlet rate); remembers the inlet's relative advance for the commit.
    pub(crate) fn process_increments(&mut self, t: f64) -> Result<Vec<(usize, f64)>, String> {
        let per = self.dim() + 1;
        let mut out = self.contact_increments(t)?;
        self.inlet_advance = 0.0;
        if let Some((motion, relative)) = self.inlet_increment(t)? {
            for n in self.inlet_row() {
                out.push((n * per, motion.x));
                out.push((n * per + 1, motion.y - relative));
            }
            self.inlet_advance = relative;
        }
        Ok(out)
    }

    /// The force the inlet row exerts on the material at the last accepted step (the reactions
    /// `R = f_int − f_ext` at its prescribed dofs), N (per unit depth in 2D); zero without an
    /// inlet or before the first step.
    pub fn inlet_force(&self) -> nalgebra::Vector3<f64> {
        let per = self.dim() + 1;
        let mut force = nalgebra::Vector3::zeros();
        if self.support_forces.len() != self.model.mesh.n_nodes() * per {
            return force;
        }
        for n in self.inlet_row() {
            for k in 0..self.dim() {
                force[k] += self.support_forces[n * per + k];
            }
        }
        force
    }
}
