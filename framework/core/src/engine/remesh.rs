//! Remeshing within a step: call the remesher of every PFEM body that is due, remove the new
//! cells in the obstacles (`remesh_obstacles.rs`) and hand the new connectivity to the state
//! transfer (`transfer.rs`).

use super::bodies::{PfemBody, body_mesh, merge, unchanged};
use super::simulation::Simulation;
use super::stats::Phase;
use super::transfer::MeshChange;
use crate::model::Neumann;
use crate::plugin::RemeshReport;
use std::time::Instant;

impl Simulation {
    /// Remeshes every PFEM body whose remesher is due (engine/bodies.rs); applies the result.
    /// Returns the report of the bodies remeshed, `None` when none was due.
    pub(crate) fn remesh_if_due(&mut self) -> Result<Option<RemeshReport>, String> {
        if !self.plugins.remeshing() {
            return Ok(None);
        }
        let start = Instant::now();
        let remeshed = self.remesh_bodies();
        let remeshed = match remeshed {
            Ok(Some(r)) => r,
            other => {
                self.phase_times.add(Phase::Remesh, start);
                return other.map(|_| None);
            }
        };
        let mesh = &self.model.mesh;
        let mut new_index = vec![None; mesh.n_nodes()];
        for (new, old) in remeshed.node_source.iter().enumerate() {
            if let Some(old) = old.filter(|&o| o < new_index.len()) {
                new_index[old] = Some(new);
            }
        }
        let (remeshed, removed) = self.remove_cells_in_obstacles(remeshed)?;
        self.counters.cells_in_obstacles += removed;
        let mass_before = self.stress_free_measure();
        let (change, report) = MeshChange::of_remesh(remeshed);
        self.transfer_state(change, None)?;
        self.measure_balance.remeshing_mass += self.stress_free_measure() - mass_before;
        self.renumber_contacts(&new_index);
        self.counters.remeshes += 1;
        self.phase_times.add(Phase::Remesh, start);
        Ok(Some(report))
    }

    /// The remesh of the bodies that are due, each from its own particles, composed into one
    /// (engine/bodies.rs); `None` when no body is due. A single unnamed body is the whole mesh,
    /// given to its remesher as it is, particles of no cell included (a cell removed in an
    /// obstacle, `remesh_obstacles.rs`, leaves its nodes as particles that the next remesh
    /// triangulates again). With named bodies, a particle of no cell has no body to go to but the
    /// inlet's (its node set, which the nozzle prescribes, goes to the printing layer's body); any
    /// other one is left out of the remesh, and its share of the removed cells stays in the
    /// remeshes' reported volume change.
    fn remesh_bodies(&mut self) -> Result<Option<crate::plugin::Remeshed>, String> {
        let mesh = &self.model.mesh;
        let quality = |c: usize| crate::fem::simplex::quality(mesh.dim, mesh.cell(c), &mesh.nodes);
        let step = self.step;
        if let [body] = self.plugins.bodies.as_mut_slice()
            && body.name.is_none()
        {
            let min_quality = (0..mesh.n_cells()).map(quality).fold(f64::INFINITY, f64::min);
            return if body.remesher.is_due(step, min_quality) {
                body.remesher.remesh(mesh).map(Some)
            } else {
                Ok(None)
            };
        }
        let surfaces: Vec<String> = self.plugins.bodies.iter().filter_map(PfemBody::surface_set).collect();
        let n_blocks = mesh.block_names.len();
        let (inlet_body, inlet_particles) = self.inlet_particles()?;
        let mut parts = Vec::with_capacity(self.plugins.bodies.len());
        let mut any = false;
        for (k, body) in self.plugins.bodies.iter_mut().enumerate() {
            let in_body: Vec<bool> = (0..n_blocks).map(|b| self.block_body[b] == k).collect();
            let particles: &[usize] = if inlet_body == Some(k) { &inlet_particles } else { &[] };
            let part = body_mesh(mesh, &in_body, particles, &surfaces);
            let min_quality = part.cells.iter().map(|&c| quality(c)).fold(f64::INFINITY, f64::min);
            if part.cells.is_empty() || !body.remesher.is_due(step, min_quality) {
                parts.push(unchanged(part));
                continue;
            }
            let name = body.name.as_deref().unwrap_or("");
            let remeshed = body.remesher.remesh(&part.mesh).map_err(|e| format!("body `{name}`: {e}"))?;
            parts.push((remeshed, part));
            any = true;
        }
        Ok(any.then(|| merge(mesh, parts)))
    }

    /// The body of the layer the inlet prints and the inlet's nodes that are in no cell (see
    /// [`Self::remesh_bodies`]); `(None, [])` without an inlet or without such nodes.
    fn inlet_particles(&self) -> Result<(Option<usize>, Vec<usize>), String> {
        let Some(inlet) = &self.model.process.inlet else { return Ok((None, Vec::new())) };
        let mesh = &self.model.mesh;
        let mut used = vec![false; mesh.n_nodes()];
        mesh.cells.iter().for_each(|&n| used[n] = true);
        let free: Vec<usize> = self.inlet_nodes().into_iter().filter(|&n| !used[n]).collect();
        if free.is_empty() {
            return Ok((None, free));
        }
        Ok((Some(self.block_body[self.printing_block(inlet)?]), free))
    }

    /// Drops the mesh's named node and facet sets that no Dirichlet condition, load or the inlet
    /// refers to (called once, when a remesher is configured). A remesher keeps every particle of
    /// a named set (it neither removes nor merges them: a set is a boundary condition's support),
    /// so the sets a mesh generator adds on its own (`left`, `right`, `bottom`, `top` of a
    /// rectangle) would pin every initial boundary particle, and two of them could then come
    /// arbitrarily close on a no-slip floor (a zero-area cell at the front of a collapsing block).
    pub(crate) fn drop_unused_sets(&mut self) {
        let model = &self.model;
        let mut used: Vec<&str> = model.dirichlet.iter().map(|d| d.set.as_str()).collect();
        used.extend(model.neumann.iter().map(|load| {
            let (Neumann::Traction { set, .. } | Neumann::Pressure { set, .. }) = load;
            set.as_str()
        }));
        used.extend(model.process.inlet.iter().map(|inlet| inlet.set.as_str()));
        let used: Vec<String> = used.into_iter().map(str::to_string).collect();
        let mesh = &mut self.model.mesh;
        mesh.node_sets.retain(|name, _| used.contains(name));
        mesh.facet_sets.retain(|name, _| used.contains(name));
    }
}
