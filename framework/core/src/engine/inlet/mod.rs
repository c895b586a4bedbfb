//! The extrusion inlet of a nozzle (numerics §12): the inlet's prescribed motion and the creation
//! of new cells, shared by the 2D slot (`strip.rs`) and the 3D round nozzle (`disk.rs`).
//!
//! The inlet (a row of nodes across the slot in 2D, a disk of nodes across the bore in 3D) moves
//! with the nozzle and, relative to it, downwards (along `−e_up`, `e_up` = `e_y` in 2D, `e_z` in
//! 3D) with `v_in = Q/A` (`A` = [`Inlet::area`]: `d` per unit depth in 2D, the inlet disk's area
//! in 3D): over an attempt from `t_n` to `t` its nodes move by `Δx = x_o(t) − x_o(t_n)` (the
//! outlet motion) plus `−δ e_up`, `δ = ∫_{t_n}^{t} Q dt / A`
//! ([`InletRate::extruded`](crate::process::InletRate::extruded): exact for a rate schedule and
//! for the rate that follows a segment path, whose kinks, dwells and speed changes may fall inside
//! a step; the trapezoidal rule for a scripted function). The measure extruded through the inlet,
//! `A · Σ δ`, is accumulated at every accepted step. When the inlet has moved `s` (the spacing)
//! below the inlet level, a copy of its nodes is created `s` above it and the cells between them
//! (a strip of triangles, a layer of tetrahedra) are new material of age zero; this repeats while
//! a whole strip or layer fits, so every one is exactly `s` tall and the inlet stays less than `s`
//! below the level.

mod disk;
mod fill;
mod strip;

pub(crate) use disk::disk_triangles;
pub(crate) use fill::nozzle_fill;

use super::simulation::Simulation;
use super::transfer::MeshChange;
use nalgebra::Vector3;

/// Relative slack on the spacing when deciding whether a strip or layer fits (round-off of the
/// accumulated increments).
const STRIP_SLACK: f64 = 1e-9;

/// New cells of the inlet: copies of inlet nodes and the cells between the inlet and its copy.
pub(super) struct FreshCells {
    /// Positions of the new nodes (numbered after the mesh's nodes).
    pub nodes: Vec<Vector3<f64>>,
    /// The inlet node each new node copies (its state is taken from it).
    pub copy_of: Vec<usize>,
    /// Connectivity of the new cells (over the old and the new nodes).
    pub cells: Vec<usize>,
}

impl Simulation {
    /// Nodes of the inlet, sorted along x (across the 2D slot), or an empty list without an inlet.
    pub(crate) fn inlet_nodes(&self) -> Vec<usize> {
        let Some(inlet) = &self.model.process.inlet else { return Vec::new() };
        let mesh = &self.model.mesh;
        let mut nodes = mesh.node_sets.get(&inlet.set).cloned().unwrap_or_default();
        nodes.sort_by(|&a, &b| mesh.nodes[a].x.total_cmp(&mesh.nodes[b].x));
        nodes
    }

    /// The inlet's increments over the attempt from `t_n` to `t`: the outlet motion `Δx` of every
    /// inlet node, and the relative downward motion `δ = ∫ Q dt / A` (see the module).
    pub(crate) fn inlet_increment(&self, t: f64) -> Result<Option<(Vector3<f64>, f64)>, String> {
        let Some(inlet) = &self.model.process.inlet else { return Ok(None) };
        let motion = inlet.motion.position_before(t)? - inlet.motion.position(self.time)?;
        let extruded = inlet.rate.extruded(self.time, t)?;
        if !(extruded.is_finite() && extruded >= 0.0) {
            return Err(format!(
                "inlet: ∫ Q dt from t = {:e} s to {t:e} s is {extruded}: expected a finite measure >= 0 (m² per unit \
                 depth in 2D, m³ in 3D)",
                self.time
            ));
        }
        Ok(Some((motion, extruded / inlet.area)))
    }

    /// Creates the strips (2D) or layers (3D) of cells that are due at the start of a step (see
    /// the module); returns how many were created.
    pub(crate) fn extrude_due(&mut self) -> Result<usize, String> {
        let Some(inlet) = self.model.process.inlet.clone() else { return Ok(0) };
        let up = self.dim() - 1;
        let mut rows = 0;
        loop {
            let nodes = self.inlet_nodes();
            let Some(&first) = nodes.first() else {
                return Err(format!("the inlet (node set `{}`) has no nodes", inlet.set));
            };
            let level = inlet.motion.position(self.time)?[up] + inlet.inlet_height;
            let height = self.model.mesh.nodes[first][up];
            if level - height < inlet.spacing * (1.0 - STRIP_SLACK) {
                return Ok(rows);
            }
            let block = self.printing_block(&inlet)?;
            let fresh = if up == 1 {
                strip::strip_above(&self.model.mesh, &nodes, height + inlet.spacing, &inlet.set)?
            } else {
                disk::layer_above(&self.model.mesh, &nodes, inlet.spacing, &inlet)?
            };
            self.add_fresh_cells(fresh, block, &inlet.set)?;
            rows += 1;
        }
    }

    /// Appends the new nodes and cells of `fresh` (cells of `block`); the new nodes become the
    /// inlet's node set `set`. The new particles start at rest relative to the inlet they copy,
    /// with its nodal state; the new material enters compressed to the inlet's pressure
    /// ([`compress_fresh_points`](Self::compress_fresh_points)). The measure balance gets the
    /// measure added and the stress-free measure `Σ V/J` of the new points.
    fn add_fresh_cells(&mut self, fresh: FreshCells, block: usize, set: &str) -> Result<(), String> {
        let old = &self.model.mesh;
        let mut mesh = old.clone();
        let first_new = mesh.n_nodes();
        let new_nodes: Vec<usize> = (first_new..first_new + fresh.nodes.len()).collect();
        mesh.nodes.extend_from_slice(&fresh.nodes);
        mesh.cells.extend_from_slice(&fresh.cells);
        let n_new_cells = fresh.cells.len() / (mesh.dim + 1);
        mesh.cell_block.extend(std::iter::repeat_n(block, n_new_cells));
        mesh.node_sets.insert(set.to_string(), new_nodes);
        let measure_before = old.total_measure(&old.nodes);
        let measure_after = mesh.total_measure(&mesh.nodes);
        let n_old_cells = old.n_cells();
        let n_cells = mesh.n_cells();
        let mut node_parents = vec![Vec::new(); mesh.n_nodes()];
        for (i, &n) in fresh.copy_of.iter().enumerate() {
            node_parents[first_new + i] = vec![(n, 1.0)];
        }
        let change = MeshChange {
            node_source: (0..mesh.n_nodes()).map(|n| (n < first_new).then_some(n)).collect(),
            node_parents,
            cell_source: (0..n_cells).map(|c| (c < n_old_cells).then_some(c)).collect(),
            mesh,
        };
        self.transfer_state(change, None)?;
        // New material starts here, at rest relative to the inlet below it.
        for n in first_new..self.model.mesh.n_nodes() {
            self.initial_positions[n] = self.model.mesh.nodes[n];
            self.displacement[n] = Vector3::zeros();
        }
        let created_mass = self.compress_fresh_points(n_old_cells)?;
        self.counters.inlet_rows += 1;
        self.measure_balance.created += measure_after - measure_before;
        self.measure_balance.created_mass += created_mass;
        Ok(())
    }

    /// The material of the new cells (index `≥ first_cell`) enters at the pressure of the inlet,
    /// whose values its nodes took: its volume state is the one the pressure law gives,
    /// `J = exp(p̄/K)` (`p̄` the mean of the point's nodal pressures, `K` the law's bulk modulus
    /// of the fresh state), not the stress-free `J = 1`; the law's `J_e` follows
    /// (`rescale_volume`). With `J = 1` the material entered "pre-compressed" in the pressure but
    /// not in its volume state, and swelled by up to `|p̄|/K` once it left the nozzle. Returns the
    /// stress-free measure `Σ V/J` created, the mass over the reference density.
    fn compress_fresh_points(&mut self, first_cell: usize) -> Result<f64, String> {
        let mesh = &self.model.mesh;
        let mut ratios: Vec<Vec<f64>> = self.material.block_points.iter().map(|p| vec![1.0; p.len()]).collect();
        let mut created = 0.0;
        for k in 0..self.material.points.len() {
            if self.material.points.parts(k)[0].cell < first_cell {
                continue;
            }
            let (block, slot) = (self.material.points.block[k], self.material.slots[k]);
            let nodes = self.material.points.nodes(k);
            let p_mean = nodes.iter().map(|&n| self.pressure[n]).sum::<f64>() / nodes.len() as f64;
            let bulk = self.material.blocks[block].moduli(slot, 0.0).bulk;
            let jacobian = (p_mean / bulk).exp();
            if !(jacobian.is_finite() && jacobian > 0.0) {
                return Err(format!(
                    "inlet: the new material at pressure {p_mean:e} Pa with bulk modulus {bulk:e} Pa has no \
                     volume ratio"
                ));
            }
            self.jacobian[k] = jacobian;
            ratios[block][slot] = jacobian;
            created += super::projection::point_measure(mesh, &self.material.points, k) / jacobian;
        }
        for (block, r) in ratios.iter().enumerate() {
            if r.iter().any(|&x| x != 1.0) {
                self.material.blocks[block].rescale_volume(r);
            }
        }
        Ok(created)
    }
}
