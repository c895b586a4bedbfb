//! The linear system of a step, set up once per step before its attempts (and again when a
//! contact pass or a cut changes the contact set or the active cells): the tying constraint of
//! every pair combined (`tying_pairs.rs`, `condensation.rs`), the start-of-step geometry of the
//! stress points, and the sparse pattern with its symbolic analysis when the connectivity or the
//! structure of the constraint changed.

use super::condensation::Condensation;
use super::simulation::Simulation;
use super::stats::Phase;
use super::system::LinearSystem;
use std::time::Instant;

impl Simulation {
    /// Once per step, before the attempts: the tying constraint, the start-of-step geometry and
    /// (if the connectivity or the structure of the constraint changed) the linear system and its
    /// symbolic analysis.
    pub(crate) fn prepare_system(&mut self) -> Result<(), String> {
        let prescribed = self.constrained_dofs();
        self.attempt.condensation = None;
        if !self.plugins.tying.is_empty() {
            let start = Instant::now();
            let per_node = self.model.mesh.dim + 1;
            let mut parts = Vec::with_capacity(self.plugins.tying.len());
            for (k, tying) in self.plugins.tying.iter_mut().enumerate() {
                let part = tying
                    .build(&self.model.mesh, per_node)
                    .map_err(|e| format!("tying[{k}] `{}`: {e}", tying.name()))?;
                parts.push(part);
            }
            let constraints = super::tying_pairs::combine(parts).map_err(|e| format!("tying: {e}"))?;
            let (condensation, dropped) =
                Condensation::new(constraints, &prescribed, per_node).map_err(|e| format!("tying: {e}"))?;
            self.attempt.condensation = condensation;
            self.counters.tying_builds += 1;
            self.counters.tied_dofs = self.attempt.condensation.as_ref().map_or(0, |c| c.constraints.tied.len());
            self.counters.prescribed_ties_dropped = dropped;
            self.phase_times.add(Phase::Tying, start);
        }
        self.update_geometry()?;
        let key = self.model.mesh.topology_version;
        let signature = self.attempt.condensation.as_ref().map(Condensation::signature).unwrap_or_default();
        match self.attempt.system.as_mut() {
            Some(system) if system.key == key && system.signature == signature && system.prescribed == prescribed => {
                system.set_tied_entries(&self.material.points, self.attempt.condensation.as_ref());
            }
            _ => {
                let start = Instant::now();
                let system = LinearSystem::build(
                    &self.model.mesh,
                    &self.material.points,
                    &prescribed,
                    self.attempt.condensation.as_ref(),
                    key,
                );
                // A new connectivity can have the analysed pattern (a remesh that changed no
                // edge, numbering included): the symbolic analysis, a function of the pattern
                // only, is then the one the solver holds.
                if self.attempt.system.as_ref().is_none_or(|old| old.pattern != system.pattern) {
                    self.plugins.linear_solver.analyze(&system.pattern)?;
                }
                self.attempt.system = Some(system);
                self.counters.pattern_builds += 1;
                self.phase_times.add(Phase::Pattern, start);
            }
        }
        Ok(())
    }
}
