//! Several printed layers, each its own PFEM body (seed paper §4: "fresh on fresh", every layer
//! tied to its substrate by the transmission matrix, numerics §11).
//!
//! A 2D slot nozzle prints layer `k` from the instant its path jumps to that layer
//! ([`crate::process::NozzleMotion::layer_changes`]; the run lands a step on every such instant,
//! so the jump falls between two steps). At the start of the first step of layer `k`:
//! 1. **cut**: the material of layer `k − 1` inside the slot it leaves (above the outlet line
//!    `y = y_o`, `|x − x_o| < d/2`, at the position before the jump) is cut off flat along the
//!    outlet line, as the real nozzle tears the strand off: cells with every node above the line
//!    are removed, the other nodes above it are moved down onto it; the measure and stress-free
//!    measure the layer loses are reported (`MeasureBalance::cut`, `cut_mass`), never hidden;
//! 2. **new body**: the slot at the new position is filled with fresh, stress-free material of
//!    layer `k`'s block: a `d × inlet_height` rectangle of `n × m` cells (`n` cells across, as the
//!    inlet row had; rows of the inlet's spacing), deposited now, at rest; its top row becomes the
//!    inlet row. Its nodes are new particles of body `layer_k`.
//!
//! Everything else (extrusion, remeshing of every body, tying of layer `k` to `k − 1`, contact
//! with the bed and the nozzle walls) is the ordinary step.

use super::simulation::Simulation;
use super::transfer::MeshChange;
use crate::mesh::rectangle_mesh;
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

    /// Cuts the slot material of the layer below (block `below`) and fills the slot with layer
    /// `layer` (block `block`).
    fn start_layer(&mut self, inlet: &Inlet, layer: usize, below: usize, block: usize) -> Result<LayerStart, String> {
        let left = inlet.motion.position_before(self.time)?;
        let outlet = inlet.motion.position(self.time)?;
        let d = inlet.width;
        let old = &self.model.mesh;
        let row = self.inlet_nodes();
        let across = row.len().saturating_sub(1).max(1);
        let rows = ((inlet.inlet_height / inlet.spacing).round() as usize).max(1);
        // The cut along the outlet line `y = y_o` across the slot: cells of the layer below with
        // every node on or above it are removed, and the nodes of its other cells that lie above
        // it are moved down onto it (a flat cut, where removing whole cells would leave a
        // saw-tooth of the cells straddling the line).
        let tolerance = 1e-9 * inlet.spacing;
        let in_slot = |x: &Vector3<f64>| (x.x - left.x).abs() < d / 2.0 && x.y > left.y - tolerance;
        let above = |c: usize| old.cell_block[c] == below && old.cell(c).iter().all(|&n| in_slot(&old.nodes[n]));
        let layer_cells: Vec<usize> = (0..old.n_cells()).filter(|&c| old.cell_block[c] == below).collect();
        let (measure_before, mass_before) = self.measures_of_cells(&layer_cells);
        let mut of_layer = vec![false; old.n_nodes()];
        layer_cells.iter().for_each(|&c| old.cell(c).iter().for_each(|&n| of_layer[n] = true));
        let lowered: Vec<bool> =
            (0..old.n_nodes()).map(|n| of_layer[n] && in_slot(&old.nodes[n]) && old.nodes[n].y > left.y).collect();
        let position = |n: usize| if lowered[n] { Vector3::new(old.nodes[n].x, left.y, 0.0) } else { old.nodes[n] };
        // A cell the lowering flattens or folds (a sliver across the line) goes with the cut.
        let min_area = 1e-6 * inlet.spacing * inlet.spacing;
        let flattened = |c: usize| {
            let [a, b, p] = [0, 1, 2].map(|i| position(old.cell(c)[i]));
            ((b - a).x * (p - a).y - (b - a).y * (p - a).x) / 2.0 <= min_area
        };
        let kept: Vec<usize> =
            (0..old.n_cells()).filter(|&c| old.cell_block[c] != below || !(above(c) || flattened(c))).collect();
        let mut used = vec![false; old.n_nodes()];
        kept.iter().for_each(|&c| old.cell(c).iter().for_each(|&n| used[n] = true));
        let kept_nodes: Vec<usize> = (0..old.n_nodes()).filter(|&n| used[n]).collect();
        let mut index = vec![usize::MAX; old.n_nodes()];
        kept_nodes.iter().enumerate().for_each(|(i, &n)| index[n] = i);

        let slot = rectangle_mesh([outlet.x - d / 2.0, outlet.y], [d, inlet.inlet_height], [across, rows]);
        let offset = kept_nodes.len();
        let mut mesh = old.clone();
        mesh.nodes = kept_nodes.iter().map(|&n| position(n)).chain(slot.nodes.iter().copied()).collect();
        mesh.cells = kept.iter().flat_map(|&c| old.cell(c).iter().map(|&n| index[n])).collect();
        mesh.cells.extend(slot.cells.iter().map(|&n| n + offset));
        mesh.cell_block = kept.iter().map(|&c| old.cell_block[c]).collect();
        mesh.cell_block.extend(std::iter::repeat_n(block, slot.n_cells()));
        let top = slot.named_nodes("top").ok_or("the slot rectangle has no top row")?;
        for (name, set) in &mut mesh.node_sets {
            *set = set.iter().filter(|&&n| used[n]).map(|&n| index[n]).collect();
            if *name == inlet.set {
                *set = top.iter().map(|&n| n + offset).collect();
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
        let old_y: Vec<f64> = kept_nodes.iter().map(|&n| old.nodes[n].y).collect();
        let n_new = mesh.n_nodes();
        let created = slot.total_measure(&slot.nodes);
        let change = MeshChange {
            node_source: (0..n_new).map(|n| kept_nodes.get(n).copied()).collect(),
            node_parents: vec![Vec::new(); n_new],
            cell_source: kept.iter().map(|&c| Some(c)).chain(std::iter::repeat_n(None, slot.n_cells())).collect(),
            mesh,
        };
        let renumber: Vec<Option<usize>> = (0..old.n_nodes()).map(|n| used[n].then(|| index[n])).collect();
        self.transfer_state(change, None)?;
        self.renumber_contacts(&renumber);
        // The lowered particles moved with the cut: their displacement `x − X` follows.
        for (i, &n) in kept_nodes.iter().enumerate() {
            if lowered[n] {
                self.displacement[i].y += left.y - old_y[i];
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
