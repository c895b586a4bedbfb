//! Several printed layers, each its own PFEM body (seed paper §4: "fresh on fresh", every layer
//! tied to its substrate by the transmission matrix, numerics §11).
//!
//! A nozzle (the 2D slot or the 3D round nozzle) prints layer `k` from the instant its path jumps
//! to that layer ([`crate::process::NozzleMotion::layer_changes`]; the run lands a step on every
//! such instant, so the jump falls between two steps). At the start of the first step of layer
//! `k`:
//! 1. **cut**: the material of layer `k − 1` inside the nozzle it leaves (above the outlet line
//!    or plane `x_up = x_o,up`, inside the slot `|x − x_o| < d/2` or the bore `r ≤ d/2`, at the
//!    position before the jump) is cut off flat along the outlet, as the real nozzle tears the
//!    strand off: cells with every node above it are removed, the other nodes above it are moved
//!    down onto it; the measure and stress-free measure the layer loses are reported
//!    (`MeasureBalance::cut`, `cut_mass`), never hidden;
//! 2. **new body**: the nozzle at the new position is filled with fresh, stress-free material of
//!    layer `k`'s block, from the outlet to the inlet level (engine/inlet/fill.rs: in 2D a
//!    `d × inlet_height` rectangle of `n × m` cells, `n` across as the inlet row had; in 3D the
//!    inlet disk's triangles stacked in `m` rows of prisms), `m` rows of about the inlet's
//!    spacing, deposited now, at rest; its top row or disk becomes the inlet. Its nodes are new
//!    particles of body `layer_k`.
//!
//! Everything else (extrusion, remeshing of every body, tying of layer `k` to `k − 1`, contact
//! with the bed and the nozzle walls) is the ordinary step.

use super::inlet::nozzle_fill;
use super::simulation::Simulation;
use super::transfer::MeshChange;
use crate::fem::simplex::signed_measure;
use crate::model::Inlet;
use nalgebra::Vector3;

/// The layers of a print: the block of every layer's body and the instants its path changes layer.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerPlan {
    /// Block of layer `k` (0-based): layer 0 is the slot material of the initial mesh.
    pub blocks: Vec<usize>,
    /// The instant layer `k + 1` starts, s (increasing, one fewer than `blocks`).
    pub changes: Vec<f64>,
}

/// What starting a layer did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LayerStart {
    /// The layer started (0-based).
    pub layer: usize,
    /// Measure of the cells cut from the layer below, m² (per unit depth).
    pub cut: f64,
    /// Their stress-free measure `Σ V/J`, m².
    pub cut_mass: f64,
    /// Measure of the new body, m².
    pub created: f64,
}

impl Simulation {
    /// The layer the inlet row prints now (the layer of the block of its cells), `None` without a
    /// layer plan.
    fn printing_layer(&self, plan: &LayerPlan) -> Option<usize> {
        let row = self.inlet_nodes();
        let mesh = &self.model.mesh;
        let block =
            (0..mesh.n_cells()).find(|&c| mesh.cell(c).iter().any(|n| row.contains(n))).map(|c| mesh.cell_block[c]);
        block.and_then(|b| plan.blocks.iter().position(|&l| l == b))
    }

    /// The block new inlet cells join: the printing layer's (with a layer plan), else the inlet's.
    pub(crate) fn printing_block(&self, inlet: &Inlet) -> Result<usize, String> {
        let Some(plan) = &inlet.layers else { return Ok(inlet.block) };
        let layer = self.printing_layer(plan).ok_or("layered print: the inlet row's cells belong to no layer block")?;
        Ok(plan.blocks[layer])
    }

    /// Starts every layer due at the start of the step (see the module); returns what was done.
    pub(crate) fn start_due_layers(&mut self) -> Result<Vec<LayerStart>, String> {
        let Some(inlet) = self.model.process.inlet.clone() else { return Ok(Vec::new()) };
        let Some(plan) = inlet.layers.clone() else { return Ok(Vec::new()) };
        // The run lands on the change times up to round-off of the accumulated steps.
        let eps = 1e-9 * self.scales_time();
        let due = plan.changes.iter().filter(|&&t| t <= self.time + eps).count();
        let mut started = Vec::new();
        loop {
            let current = self
                .printing_layer(&plan)
                .ok_or_else(|| "layered print: the inlet row's cells belong to no layer block".to_string())?;
            if current >= due {
                return Ok(started);
            }
            started.push(self.start_layer(&inlet, current + 1, plan.blocks[current], plan.blocks[current + 1])?);
        }
    }

    /// `h` shortened so that the step ends on the next change of layer within it (the jump then
    /// falls between two steps); `h` when none lies in `(t, t + h + eps)`.
    pub(crate) fn land_on_layer_change(&self, h: f64, eps: f64) -> f64 {
        let Some(plan) = self.model.process.inlet.as_ref().and_then(|i| i.layers.as_ref()) else { return h };
        plan.changes.iter().map(|&t| t - self.time).find(|&d| d > eps && d < h + eps).map_or(h, |d| d)
    }

    /// The change of layer strictly inside the step `(t, t + h)` beyond the landing tolerance, if
    /// any: a step that crossed it would carry the inlet row and the nozzle walls through the jump.
    pub(crate) fn layer_change_within(&self, h: f64) -> Option<f64> {
        let plan = self.model.process.inlet.as_ref().and_then(|i| i.layers.as_ref())?;
        let eps = 1e-9 * self.scales_time();
        plan.changes.iter().copied().find(|&t| t > self.time + eps && t < self.time + h - eps)
    }

    /// A time scale for the landing tolerance: the largest change time, at least 1 s.
    fn scales_time(&self) -> f64 {
        let plan = self.model.process.inlet.as_ref().and_then(|i| i.layers.as_ref());
        plan.and_then(|p| p.changes.last().copied()).unwrap_or(1.0).abs().max(1.0)
    }

    /// Cuts the nozzle's material of the layer below (block `below`) and fills the nozzle with
    /// layer `layer` (block `block`).
    fn start_layer(&mut self, inlet: &Inlet, layer: usize, below: usize, block: usize) -> Result<LayerStart, String> {
        let left = inlet.motion.position_before(self.time)?;
        let outlet = inlet.motion.position(self.time)?;
        let old = &self.model.mesh;
        let up = old.dim - 1;
        let in_nozzle = self.inside_nozzle(inlet.width, left);
        // The cut along the outlet plane `x_up = x_o,up` across the nozzle: cells of the layer
        // below with every node on or above it are removed, and the nodes of its other cells that
        // lie above it are moved down onto it (a flat cut, where removing whole cells would leave
        // a saw-tooth of the cells straddling the plane).
        let tolerance = 1e-9 * inlet.spacing;
        let in_slot = |x: &Vector3<f64>| in_nozzle(x) && x[up] > left[up] - tolerance;
        let above = |c: usize| old.cell_block[c] == below && old.cell(c).iter().all(|&n| in_slot(&old.nodes[n]));
        let layer_cells: Vec<usize> = (0..old.n_cells()).filter(|&c| old.cell_block[c] == below).collect();
        let (measure_before, mass_before) = self.measures_of_cells(&layer_cells);
        let mut of_layer = vec![false; old.n_nodes()];
        layer_cells.iter().for_each(|&c| old.cell(c).iter().for_each(|&n| of_layer[n] = true));
        let lowered: Vec<bool> =
            (0..old.n_nodes()).map(|n| of_layer[n] && in_slot(&old.nodes[n]) && old.nodes[n][up] > left[up]).collect();
        let position = |n: usize| {
            let mut x = old.nodes[n];
            if lowered[n] {
                x[up] = left[up];
            }
            x
        };
        // A cell the lowering flattens or folds (a sliver across the plane) goes with the cut.
        let min_measure = 1e-6 * inlet.spacing.powi(old.dim as i32);
        let flattened = |c: usize| {
            let x: Vec<Vector3<f64>> = old.cell(c).iter().map(|&n| position(n)).collect();
            let nodes: Vec<usize> = (0..x.len()).collect();
            signed_measure(old.dim, &nodes, &x) <= min_measure
        };
        let kept: Vec<usize> =
            (0..old.n_cells()).filter(|&c| old.cell_block[c] != below || !(above(c) || flattened(c))).collect();
        let mut used = vec![false; old.n_nodes()];
        kept.iter().for_each(|&c| old.cell(c).iter().for_each(|&n| used[n] = true));
        let kept_nodes: Vec<usize> = (0..old.n_nodes()).filter(|&n| used[n]).collect();
        let mut index = vec![usize::MAX; old.n_nodes()];
        kept_nodes.iter().enumerate().for_each(|(i, &n)| index[n] = i);

        let rows = ((inlet.inlet_height / inlet.spacing).round() as usize).max(1);
        let slot = nozzle_fill(old, &self.inlet_nodes(), left, outlet, inlet.width, inlet.inlet_height, rows)
            .map_err(|e| format!("layer {}: filling the nozzle (inlet set `{}`): {e}", layer + 1, inlet.set))?;
        let offset = kept_nodes.len();
        let mut mesh = old.clone();
        let slot_cells = slot.cells.len() / (old.dim + 1);
        mesh.nodes = kept_nodes.iter().map(|&n| position(n)).chain(slot.nodes.iter().copied()).collect();
        mesh.cells = kept.iter().flat_map(|&c| old.cell(c).iter().map(|&n| index[n])).collect();
        mesh.cells.extend(slot.cells.iter().map(|&n| n + offset));
        mesh.cell_block = kept.iter().map(|&c| old.cell_block[c]).collect();
        mesh.cell_block.extend(std::iter::repeat_n(block, slot_cells));
        for (name, set) in &mut mesh.node_sets {
            *set = set.iter().filter(|&&n| used[n]).map(|&n| index[n]).collect();
            if *name == inlet.set {
                *set = slot.top.iter().map(|&n| n + offset).collect();
            }
        }
        for set in mesh.facet_sets.values_mut() {
            let facets: Vec<usize> = set.facets.clone();
            set.facets = facets
                .chunks_exact(mesh.dim)
                .filter(|f| f.iter().all(|&n| used[n]))
                .flat_map(|f| f.iter().map(|&n| index[n]).collect::<Vec<_>>())
                .collect();
        }
        let old_up: Vec<f64> = kept_nodes.iter().map(|&n| old.nodes[n][up]).collect();
        let n_new = mesh.n_nodes();
        let created: f64 = slot.cells.chunks_exact(old.dim + 1).map(|c| signed_measure(old.dim, c, &slot.nodes)).sum();
        let change = MeshChange {
            node_source: (0..n_new).map(|n| kept_nodes.get(n).copied()).collect(),
            node_parents: vec![Vec::new(); n_new],
            cell_source: kept.iter().map(|&c| Some(c)).chain(std::iter::repeat_n(None, slot_cells)).collect(),
            mesh,
        };
        let renumber: Vec<Option<usize>> = (0..old.n_nodes()).map(|n| used[n].then(|| index[n])).collect();
        self.transfer_state(change, None)?;
        self.renumber_contacts(&renumber);
        // The lowered particles moved with the cut: their displacement `x − X` follows.
        for (i, &n) in kept_nodes.iter().enumerate() {
            if lowered[n] {
                self.displacement[i][up] += left[up] - old_up[i];
            }
        }
        let layer_cells: Vec<usize> =
            (0..self.model.mesh.n_cells()).filter(|&c| self.model.mesh.cell_block[c] == below).collect();
        let (measure_after, mass_after) = self.measures_of_cells(&layer_cells);
        let (cut, cut_mass) = (measure_before - measure_after, mass_before - mass_after);
        // New material starts here, at rest and stress-free.
        for n in offset..self.model.mesh.n_nodes() {
            self.initial_positions[n] = self.model.mesh.nodes[n];
            self.displacement[n] = Vector3::zeros();
        }
        self.measure_balance.cut += cut;
        self.measure_balance.cut_mass += cut_mass;
        self.measure_balance.created += created;
        self.measure_balance.created_mass += created;
        self.counters.layers_started += 1;
        Ok(LayerStart { layer, cut, cut_mass, created })
    }

    /// Whether a point lies inside the nozzle of width `d` whose outlet is at `outlet` (at any
    /// height): in 2D strictly inside the slot, `|x − x_o| < d/2`; in 3D within the bore,
    /// `√((x − x_o)² + (y − y_o)²) ≤ d/2 + δ`, `δ` the contact's penetration tolerance (a node the
    /// contact holds on the bore, or lets lie that deep in its wall, is material in the nozzle).
    fn inside_nozzle(&self, d: f64, outlet: Vector3<f64>) -> impl Fn(&Vector3<f64>) -> bool + use<> {
        let three_d = self.dim() == 3;
        let reach = d / 2.0 + self.penetration_tolerance();
        move |x: &Vector3<f64>| {
            if three_d { (x.x - outlet.x).hypot(x.y - outlet.y) <= reach } else { (x.x - outlet.x).abs() < d / 2.0 }
        }
    }

    /// Measure and stress-free measure `Σ V/J` of the stress points of `cells`.
    fn measures_of_cells(&self, cells: &[usize]) -> (f64, f64) {
        let mesh = &self.model.mesh;
        let mut flag = vec![false; mesh.n_cells()];
        cells.iter().for_each(|&c| flag[c] = true);
        let (mut measure, mut mass) = (0.0, 0.0);
        for k in 0..self.material.points.len() {
            for part in self.material.points.parts(k) {
                if flag[part.cell] {
                    let v = super::projection::part_measure(mesh, &self.material.points, part.cell);
                    measure += v;
                    mass += v / self.jacobian[k];
                }
            }
        }
        (measure, mass)
    }
}
