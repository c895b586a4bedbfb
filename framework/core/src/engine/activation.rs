//! Element activation (numerics §14): the active part of a structure's mesh, and the cells the
//! nozzle has passed entering it.
//!
//! The simulation's mesh holds every node of the structure but only the active cells. A node that
//! no active cell uses carries no unknowns (see [`Simulation::constrained_dofs`]), so inactive
//! material adds nothing to the system — no stiffness, no weight, no "soft" elements. When cells
//! become due, their nodes that were not yet active are placed on the deformed state: they take
//! the displacement of the nearest active node (in the initial configuration), i.e. the new layer
//! is laid onto the deformed layer below it, translated with it; the new cells then start
//! stress-free in that configuration (fresh material state, `J = 1`) and age from their
//! activation time.

use super::simulation::Simulation;
use super::transfer::MeshChange;
use crate::mesh::{FacetSet, Mesh};
use crate::model::Activation;
use nalgebra::Vector3;
use std::collections::HashSet;

/// The whole structure and which of its cells are active.
#[derive(Debug, Clone)]
pub(crate) struct ActivationState {
    /// The structure's mesh (connectivity, blocks and sets; its positions are not used).
    full: Mesh,
    /// When each cell is activated, and its layer.
    pub(crate) schedule: Activation,
    /// The full-mesh cell of every cell of the active mesh, in the active mesh's order.
    pub(crate) active_cells: Vec<usize>,
    active: Vec<bool>,
    node_active: Vec<bool>,
}

impl ActivationState {
    /// The state at `time`: active are the cells whose activation time is at most `time`, or, if
    /// there are none, the earliest cells (a structure needs material to start from).
    pub(crate) fn new(full: Mesh, schedule: Activation, time: f64) -> Result<Self, String> {
        schedule.validate(full.n_cells())?;
        let first = schedule.cell_time.iter().copied().fold(f64::INFINITY, f64::min);
        let start = time.max(first);
        let mut state = Self {
            active: vec![false; full.n_cells()],
            node_active: vec![false; full.n_nodes()],
            active_cells: Vec::new(),
            full,
            schedule,
        };
        let due = state.due(start);
        state.mark_active(&due);
        Ok(state)
    }

    /// Inactive cells whose activation time is at most `time`, earliest first.
    pub(crate) fn due(&self, time: f64) -> Vec<usize> {
        let mut due: Vec<usize> =
            (0..self.active.len()).filter(|&c| !self.active[c] && self.schedule.cell_time[c] <= time).collect();
        due.sort_by(|&a, &b| self.schedule.cell_time[a].total_cmp(&self.schedule.cell_time[b]).then(a.cmp(&b)));
        due
    }

    /// Marks `cells` active (appended to the active order); returns their nodes that were not
    /// active before.
    fn mark_active(&mut self, cells: &[usize]) -> Vec<usize> {
        let mut new_nodes = Vec::new();
        for &c in cells {
            self.active[c] = true;
            self.active_cells.push(c);
            for &n in self.full.cell(c) {
                if !self.node_active[n] {
                    self.node_active[n] = true;
                    new_nodes.push(n);
                }
            }
        }
        new_nodes
    }

    /// Deactivates the cells activated last whose activation time is after `time`, keeping the
    /// first `keep` active cells; returns how many cells were deactivated. Cells enter the active
    /// order by activation time ([`ActivationState::due`]), so those are a suffix of it.
    fn deactivate_after(&mut self, time: f64, keep: usize) -> usize {
        let mut n = self.active_cells.len();
        while n > keep && self.schedule.cell_time[self.active_cells[n - 1]] > time {
            n -= 1;
        }
        let removed = self.active_cells.len() - n;
        if removed > 0 {
            for c in self.active_cells.drain(n..) {
                self.active[c] = false;
            }
            self.node_active.iter_mut().for_each(|a| *a = false);
            for &c in &self.active_cells {
                for &node in self.full.cell(c) {
                    self.node_active[node] = true;
                }
            }
        }
        removed
    }

    /// Whether any active cell uses `node`.
    pub(crate) fn node_is_active(&self, node: usize) -> bool {
        self.node_active[node]
    }

    /// Layer of cell `c` of the active mesh.
    pub(crate) fn layer(&self, c: usize) -> usize {
        self.schedule.cell_layer[self.active_cells[c]]
    }

    /// Activation time of cell `c` of the active mesh.
    pub(crate) fn time(&self, c: usize) -> f64 {
        self.schedule.cell_time[self.active_cells[c]]
    }

    /// Number of active cells.
    pub(crate) fn n_active(&self) -> usize {
        self.active_cells.len()
    }

    /// Highest layer with an active cell.
    pub(crate) fn top_layer(&self) -> usize {
        self.active_cells.iter().map(|&c| self.schedule.cell_layer[c]).max().unwrap_or(0)
    }

    /// Number of layers.
    pub(crate) fn n_layers(&self) -> usize {
        self.schedule.n_layers()
    }

    /// The mesh of the active cells at node positions `nodes`: every node of the structure, the
    /// active cells in activation order, the node sets of the structure and, of every facet set,
    /// the facets that are faces of active cells.
    pub(crate) fn active_mesh(&self, nodes: &[Vector3<f64>], topology_version: u64) -> Mesh {
        let npc = self.full.nodes_per_cell();
        let mut cells = Vec::with_capacity(self.active_cells.len() * npc);
        let mut faces = HashSet::new();
        for &c in &self.active_cells {
            let cell = self.full.cell(c);
            cells.extend_from_slice(cell);
            for skip in 0..npc {
                faces.insert(sorted_face(cell.iter().enumerate().filter(|(m, _)| *m != skip).map(|(_, &n)| n)));
            }
        }
        let facet_sets = self
            .full
            .facet_sets
            .iter()
            .map(|(name, set)| {
                let mut kept = FacetSet::new(set.nodes_per_facet);
                for f in 0..set.len() {
                    if faces.contains(&sorted_face(set.facet(f).iter().copied())) {
                        kept.facets.extend_from_slice(set.facet(f));
                    }
                }
                (name.clone(), kept)
            })
            .collect();
        Mesh {
            dim: self.full.dim,
            nodes: nodes.to_vec(),
            cells,
            cell_block: self.active_cells.iter().map(|&c| self.full.cell_block[c]).collect(),
            block_names: self.full.block_names.clone(),
            node_sets: self.full.node_sets.clone(),
            facet_sets,
            topology_version,
        }
    }

    /// Restores the active set from a mesh of active cells (a checkpoint): every cell of `mesh`
    /// must be a cell of the structure.
    pub(crate) fn restore(&mut self, mesh: &Mesh) -> Result<(), String> {
        let index: std::collections::HashMap<[usize; 4], usize> =
            (0..self.full.n_cells()).map(|c| (sorted_face(self.full.cell(c).iter().copied()), c)).collect();
        self.active.iter_mut().for_each(|a| *a = false);
        self.node_active.iter_mut().for_each(|a| *a = false);
        self.active_cells.clear();
        let mut cells = Vec::with_capacity(mesh.n_cells());
        for c in 0..mesh.n_cells() {
            let key = sorted_face(mesh.cell(c).iter().copied());
            let full = index.get(&key).ok_or(format!("checkpoint cell {c} is not a cell of the structure"))?;
            cells.push(*full);
        }
        self.mark_active(&cells);
        Ok(())
    }
}

/// The nodes of a face or cell, sorted, padded with `usize::MAX` (a hash key).
fn sorted_face(nodes: impl Iterator<Item = usize>) -> [usize; 4] {
    let mut key = [usize::MAX; 4];
    for (slot, n) in key.iter_mut().zip(nodes) {
        *slot = n;
    }
    key.sort_unstable();
    key
}

impl Simulation {
    /// Activates the cells due by `time` (the end of the coming step): places their new nodes
    /// on the deformed state and adds them to the mesh with a fresh, stress-free state that ages
    /// from each cell's activation time. Returns the number of cells activated.
    pub(crate) fn activate_due(&mut self, time: f64) -> Result<usize, String> {
        let Some(state) = self.activation.as_mut() else { return Ok(0) };
        let due = state.due(time);
        if due.is_empty() {
            return Ok(0);
        }
        let placed_on: Vec<usize> = (0..self.model.mesh.n_nodes()).filter(|&n| state.node_is_active(n)).collect();
        let n_old = state.active_cells.len();
        let new_nodes = state.mark_active(&due);
        for &n in &new_nodes {
            let x0 = self.initial_positions[n];
            let nearest = placed_on.iter().copied().min_by(|&a, &b| {
                (self.initial_positions[a] - x0)
                    .norm_squared()
                    .total_cmp(&(self.initial_positions[b] - x0).norm_squared())
            });
            if let Some(m) = nearest {
                self.displacement[n] = self.displacement[m];
                self.model.mesh.nodes[n] = x0 + self.displacement[m];
            }
        }
        let mesh = state.active_mesh(&self.model.mesh.nodes, self.model.mesh.topology_version);
        let old = &self.model.mesh;
        let added = mesh.total_measure(&mesh.nodes) - old.total_measure(&old.nodes);
        // Activated cells are stress-free (`J = 1`): their mass is their measure.
        self.measure_balance.created += added;
        self.measure_balance.created_mass += added;
        let n_cells = mesh.n_cells();
        let fresh_time: Vec<f64> = (0..n_cells).map(|c| state.time(c)).collect();
        self.transfer_state(MeshChange::same_nodes(mesh, n_old), Some(&fresh_time))?;
        self.counters.activated_cells += due.len();
        Ok(due.len())
    }

    /// Undoes the activation of the cells activated after `time` in the current step (a cut
    /// attempt that ends before their activation time, or a failed step): the cells leave the
    /// mesh, the others keep their state (they are carried over unchanged, the nodes keep their
    /// numbers), and the measure bookkeeping and the activation counter are reduced by them.
    /// The first `keep` active cells (those active at the start of the step) are never
    /// deactivated. Returns the number of cells deactivated; an error when the step also remeshed
    /// (the active cells are then no longer those of the structure's mesh).
    pub(crate) fn deactivate_after(&mut self, time: f64, keep: usize, remeshed: bool) -> Result<usize, String> {
        let Some(state) = self.activation.as_mut() else { return Ok(0) };
        let removed = state.deactivate_after(time, keep);
        if removed == 0 {
            return Ok(0);
        }
        if remeshed {
            return Err(format!(
                "{removed} cells activated in a step that also remeshed cannot be deactivated for a shorter attempt"
            ));
        }
        let mesh = state.active_mesh(&self.model.mesh.nodes, self.model.mesh.topology_version);
        let old = &self.model.mesh;
        let removed_measure = old.total_measure(&old.nodes) - mesh.total_measure(&mesh.nodes);
        self.measure_balance.created -= removed_measure;
        self.measure_balance.created_mass -= removed_measure;
        let n_cells = mesh.n_cells();
        self.transfer_state(MeshChange::same_nodes(mesh, n_cells), None)?;
        self.counters.activated_cells -= removed;
        Ok(removed)
    }
}
