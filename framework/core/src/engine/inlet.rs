//! The extrusion inlet of a 2D slot nozzle (numerics §12): the inlet row's prescribed motion and
//! the creation of new rows of cells.
//!
//! The inlet row moves with the nozzle and, relative to it, downwards with `v_in = Q/d`: over an
//! attempt from `t_n` to `t` its nodes move by `Δx = x_o(t) − x_o(t_n)` (the outlet motion) plus
//! `Δy = −∫_{t_n}^{t} Q dt / d` ([`InletRate::extruded`](crate::process::InletRate::extruded):
//! exact for a rate schedule and for the rate that follows a segment path, whose kinks, dwells
//! and speed changes may fall inside a step; the trapezoidal rule for a scripted function). The
//! area extruded through the inlet, `d · Σ Δy_rel`, is accumulated at every accepted step. When the row has moved `s` (the row spacing) below the
//! inlet level, a new row of nodes is created `s` above it and the strip between the rows becomes
//! `2 n` new triangles (`n` cells across the slot) of age zero; this repeats while a whole strip
//! fits, so every strip is exactly `s` tall and the row stays less than `s` below the level.

use super::simulation::Simulation;
use super::transfer::MeshChange;
use nalgebra::Vector3;

/// Relative slack on the row spacing when deciding whether a strip fits (round-off of the
/// accumulated increments).
const STRIP_SLACK: f64 = 1e-9;

impl Simulation {
    /// Nodes of the inlet row, sorted along the slot (x), or an empty list without an inlet.
    pub(crate) fn inlet_row(&self) -> Vec<usize> {
        let Some(inlet) = &self.model.process.inlet else { return Vec::new() };
        let mesh = &self.model.mesh;
        let mut row = mesh.node_sets.get(&inlet.set).cloned().unwrap_or_default();
        row.sort_by(|&a, &b| mesh.nodes[a].x.total_cmp(&mesh.nodes[b].x));
        row
    }

    /// The inlet's increments over the attempt from `t_n` to `t`: `(along x, along y)` of every
    /// inlet node, and the relative downward motion `δ = ∫ Q dt / d` (see the module).
    pub(crate) fn inlet_increment(&self, t: f64) -> Result<Option<(Vector3<f64>, f64)>, String> {
        let Some(inlet) = &self.model.process.inlet else { return Ok(None) };
        let motion = inlet.motion.position_before(t)? - inlet.motion.position(self.time)?;
        let extruded = inlet.rate.extruded(self.time, t)?;
        if !(extruded.is_finite() && extruded >= 0.0) {
            return Err(format!(
                "inlet: ∫ Q dt from t = {:e} s to {t:e} s is {extruded}: expected a finite area >= 0 (m²)",
                self.time
            ));
        }
        Ok(Some((motion, extruded / inlet.width)))
    }

    /// Creates the rows of cells that are due at the start of a step (see the module); returns how
    /// many rows were created.
    pub(crate) fn extrude_due(&mut self) -> Result<usize, String> {
        let Some(inlet) = self.model.process.inlet.clone() else { return Ok(0) };
        let mut rows = 0;
        loop {
            let row = self.inlet_row();
            if row.len() < 2 {
                return Err(format!(
                    "the inlet row (node set `{}`) has {} nodes; it needs at least 2 across the slot",
                    inlet.set,
                    row.len()
                ));
            }
            let level = inlet.motion.position(self.time)?.y + inlet.inlet_height;
            let row_y = self.model.mesh.nodes[row[0]].y;
            if level - row_y < inlet.spacing * (1.0 - STRIP_SLACK) {
                return Ok(rows);
            }
            let block = self.printing_block(&inlet)?;
            self.add_strip(&row, row_y + inlet.spacing, block, &inlet.set)?;
            rows += 1;
        }
    }

    /// Appends a row of nodes at height `y` above `row` (same x positions) and the strip of
    /// triangles between them; the new row becomes node set `set`.
    fn add_strip(&mut self, row: &[usize], y: f64, block: usize, set: &str) -> Result<(), String> {
        let old = &self.model.mesh;
        let mut mesh = old.clone();
        let first_new = mesh.n_nodes();
        let new_row: Vec<usize> = (0..row.len()).map(|i| first_new + i).collect();
        for &n in row {
            mesh.nodes.push(Vector3::new(old.nodes[n].x, y, 0.0));
        }
        for i in 0..row.len() - 1 {
            // Quad (o_i, o_{i+1}, n_{i+1}, n_i), counter-clockwise with the new row above.
            mesh.cells.extend_from_slice(&[row[i], row[i + 1], new_row[i + 1]]);
            mesh.cells.extend_from_slice(&[row[i], new_row[i + 1], new_row[i]]);
            mesh.cell_block.extend_from_slice(&[block, block]);
        }
        mesh.node_sets.insert(set.to_string(), new_row.clone());
        let measure_before = old.total_measure(&old.nodes);
        let measure_after = mesh.total_measure(&mesh.nodes);
        let n_old_cells = old.n_cells();
        let n_cells = mesh.n_cells();
        let mut node_parents = vec![Vec::new(); mesh.n_nodes()];
        for (i, &n) in row.iter().enumerate() {
            node_parents[first_new + i] = vec![(n, 1.0)];
        }
        let change = MeshChange {
            node_source: (0..mesh.n_nodes()).map(|n| (n < first_new).then_some(n)).collect(),
            node_parents,
            cell_source: (0..n_cells).map(|c| (c < n_old_cells).then_some(c)).collect(),
            mesh,
        };
        self.transfer_state(change, None)?;
        // New material starts here, at rest relative to the inlet row below it.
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

    /// The material of the new cells (index `≥ first_cell`) enters at the pressure of the inlet
    /// row, whose values its nodes took: its volume state is the one the pressure law gives,
    /// `J = exp(p̄/K)` (`p̄` the mean of the point's nodal pressures, `K` the law's bulk modulus
    /// of the fresh state), not the stress-free `J = 1`; the law's `J_e` follows
    /// (`rescale_volume`). With `J = 1` the material entered "pre-compressed" in the pressure but
    /// not in its volume state, and swelled by up to `|p̄|/K` once it left the slot. Returns the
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
