//! What the layer post-processing reads from one accepted step of a layered print: where the
//! nozzle is, which layer it prints, the vertical contact tractions under that layer, the top of
//! every layer, its area (2D) or volume (3D) inside its steady-state window, its cross-sections
//! (3D) and the state of every layer's material. The vertical axis is the mesh's last, `y` in 2D
//! and `z` in 3D (`dim − 1`).

use crate::engine::{LayerPlan, Simulation};
use crate::mesh::facet_measure;
use crate::model::{ContactKind, Shape};

/// Relative tolerance on times: the run lands a step on every layer change up to round-off.
const TIME_TOLERANCE: f64 = 1e-9;

/// Relative tolerance (of the bed's size) within which a node lies on the bed's top face.
const ON_BED: f64 = 1e-9;

/// Deviation of a unit normal from `+e_y` within which a fixed half-space is the symmetry plane
/// of the half model: the scene builds it with the normal `+e_y` exactly
/// (scene/round_nozzle.rs), so anything above round-off is another plane.
const SYMMETRY_NORMAL: f64 = 1e-9;

/// Whether `t` is the instant `change` (up to the round-off of accumulated steps).
pub fn at_instant(t: f64, change: f64) -> bool {
    (t - change).abs() <= TIME_TOLERANCE * change.abs().max(1.0)
}

/// The layer (0-based) printed by the step that ended at `t`: the number of layer changes
/// strictly before `t` (a step that ends on a change still belongs to the layer left, which the
/// next step cuts).
pub fn printing_layer(plan: &LayerPlan, t: f64) -> usize {
    plan.changes.iter().filter(|&&c| c < t && !at_instant(t, c)).count()
}

/// The PFEM body (index into `plugins.bodies`) of every layer of the plan.
pub fn layer_bodies(sim: &Simulation, plan: &LayerPlan) -> Vec<usize> {
    plan.blocks.iter().map(|&b| sim.block_body[b]).collect()
}

/// One vertical contact traction sample: a node of the upper body of a pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionSample {
    /// Horizontal position of the node, m.
    pub x: f64,
    /// Lumped contact length (2D: area per unit depth, m) or area (3D, m²) of the node.
    pub length: f64,
    /// Vertical traction on the upper body (compression < 0), Pa: minus the vertical component
    /// (`y` in 2D, `z` in 3D) of the traction the substrate exerts.
    pub traction: f64,
}

/// The bed: the highest fixed box whose top lies at or below the lowest node of the first
/// layer's initial material; `(index, top, x range)`, the top its upper face along the vertical
/// axis (`y` in 2D, `z` in 3D).
pub fn bed(sim: &Simulation) -> Option<(usize, f64, (f64, f64))> {
    let up = sim.dim() - 1;
    let lowest = sim.initial_positions.iter().map(|x| x[up]).fold(f64::INFINITY, f64::min);
    sim.model
        .process
        .obstacles
        .iter()
        .enumerate()
        .filter(|(_, o)| o.motion.is_none())
        .filter_map(|(i, o)| o.as_box().map(|(lower, upper)| (i, lower, upper)))
        .filter(|(_, lower, upper)| upper[up] <= lowest + ON_BED * (upper - lower).norm())
        .max_by(|a, b| a.2[up].total_cmp(&b.2[up]))
        .map(|(i, lower, upper)| (i, upper[up], (lower.x, upper.x)))
}

/// The symmetry plane of a 3D half model (`nozzle.symmetry = "y"`, the material at `y ≥ y_s`):
/// `y_s` of a fixed half-space obstacle with the `symmetry` contact whose outward normal (into the
/// material) is `+e_y` (the `symmetry_plane` of scene/round_nozzle.rs; a frictionless wall of the
/// same orientation is not a symmetry plane); `None` in 2D or for a whole model.
pub fn symmetry_plane(sim: &Simulation) -> Option<f64> {
    if sim.dim() != 3 {
        return None;
    }
    let mirrors = |o: &&crate::model::RigidObstacle| o.motion.is_none() && o.contact == ContactKind::Symmetry;
    sim.model.process.obstacles.iter().filter(mirrors).find_map(|o| match o.shape {
        Shape::HalfSpace { point, normal } if (normal - nalgebra::Vector3::y()).norm() <= SYMMETRY_NORMAL => {
            Some(point.y)
        }
        _ => None,
    })
}

/// The vertical tractions between layer 1 (body `body`) and the bed: at every node of the body
/// on the bed's top face, the vertical force the bed exerts (the reaction of its contact dof,
/// [`Simulation::support_force`]) over the node's lumped contact measure `D_a = Σ |f| / n_f`
/// over the body's surface facets (`<body>.surface`) with all their `n_f` nodes on the bed: in
/// 2D the length `Σ ℓ_f / 2` of segments, in 3D the area `Σ A_f / 3` of triangles. A node on the
/// bed without such a facet (a point or an edge touching) has no measure and gives no sample.
pub fn bed_tractions(sim: &Simulation, body: usize) -> Vec<TractionSample> {
    let Some((_, top, (x0, x1))) = bed(sim) else { return Vec::new() };
    let mesh = &sim.model.mesh;
    let Some((_, node_body)) = sim.bodies_of_cells_and_nodes() else { return Vec::new() };
    let tol = ON_BED * (x1 - x0).abs().max(1.0);
    let axis = mesh.dim - 1;
    let on_bed = |n: usize| node_body[n] == body && (mesh.nodes[n][axis] - top).abs() <= tol;
    let Some(name) = sim.plugins.bodies[body].name.as_deref() else { return Vec::new() };
    let Some(surface) = mesh.facet_sets.get(&crate::engine::surface_set_name(name)) else { return Vec::new() };
    let mut length = vec![0.0; mesh.n_nodes()];
    for f in 0..surface.len() {
        let facet = surface.facet(f);
        if facet.iter().all(|&n| on_bed(n)) {
            let share = facet_measure(mesh.dim, facet, &mesh.nodes) / facet.len() as f64;
            facet.iter().for_each(|&n| length[n] += share);
        }
    }
    (0..mesh.n_nodes())
        .filter(|&n| length[n] > 0.0)
        .map(|n| TractionSample {
            x: mesh.nodes[n].x,
            length: length[n],
            traction: -sim.support_force(n)[axis] / length[n],
        })
        .collect()
}

/// The vertical tractions on the tied interface of tying pair `pair` (the upper layer's surface
/// is the target): minus the vertical component of [`Simulation::interface_tractions`] at every
/// tied node, with its lumped target measure `D_aa` (length in 2D, area in 3D).
pub fn tied_tractions(sim: &Simulation, pair: usize) -> Vec<TractionSample> {
    let axis = sim.dim() - 1;
    sim.interface_tractions()
        .iter()
        .filter(|t| t.pair == pair)
        .map(|t| TractionSample { x: sim.model.mesh.nodes[t.node].x, length: t.area, traction: -t.traction[axis] })
        .collect()
}

/// The state of one layer's material at a step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LayerState {
    /// Measure of its stress points, `Σ V`: m² per unit depth in 2D, m³ in 3D.
    pub measure: f64,
    /// Measure of its stress points whose law's `yielded` state field is positive (m², m³).
    pub yielded: f64,
    /// `Σ V τ0` over its stress points within `|x − x_nozzle| ≤ d/2` (the law's `yield_stress`
    /// state field: `τ0` at the point's current age), Pa·m² (2D), Pa·m³ (3D); in 3D the region
    /// is the slab `|x − x_nozzle| ≤ d/2` across the width.
    pub under_nozzle_yield_stress: f64,
    /// `Σ V` of the stress points within `|x − x_nozzle| ≤ d/2` that have a `yield_stress` field (m², m³).
    pub under_nozzle_measure: f64,
}

impl LayerState {
    /// Yielded fraction `Σ_yielded V / Σ V` (0 for an empty layer).
    pub fn yielded_fraction(&self) -> f64 {
        if self.measure > 0.0 { self.yielded / self.measure } else { 0.0 }
    }

    /// Mean yield stress under the nozzle, Pa (`None`: no point there has one).
    pub fn yield_stress_under_nozzle(&self) -> Option<f64> {
        (self.under_nozzle_measure > 0.0).then(|| self.under_nozzle_yield_stress / self.under_nozzle_measure)
    }
}

/// The state of every layer (`bodies[l]` the body of layer `l`) with the nozzle at `x_nozzle`
/// and slot width `width`: measure-weighted over the stress points (`V = V_0 J`, as the
/// structure monitor of engine/failure.rs weights its yielded fraction).
pub fn layer_states(sim: &Simulation, bodies: &[usize], x_nozzle: f64, width: f64) -> Vec<LayerState> {
    let mut out = vec![LayerState::default(); bodies.len()];
    let blocks = sim.material_blocks();
    let offsets: Vec<(Option<usize>, Option<usize>, usize)> = blocks
        .iter()
        .map(|b| {
            let fields = b.state_fields();
            let offset = |name: &str| {
                fields.iter().position(|f| f.name == name).map(|i| fields[..i].iter().map(|f| f.components).sum())
            };
            (offset("yielded"), offset("yield_stress"), fields.iter().map(|f| f.components).sum())
        })
        .collect();
    let points = sim.stress_points();
    let mesh = &sim.model.mesh;
    let mut buffer = Vec::new();
    for k in 0..points.len() {
        let block = points.block[k];
        let Some(layer) = bodies.iter().position(|&b| b == sim.block_body[block]) else { continue };
        let Some(geometry) = sim.material.geometry.get(k) else { continue };
        let measure = geometry.reference_measure * sim.jacobian[k];
        let state = &mut out[layer];
        state.measure += measure;
        let (yielded, tau0, len) = offsets[block];
        buffer.resize(len, 0.0);
        blocks[block].write_state(sim.point_slot(k), &mut buffer);
        if yielded.is_some_and(|i| buffer[i] > 0.0) {
            state.yielded += measure;
        }
        if let Some(i) = tau0
            && (points.location(k, &mesh.nodes).x - x_nozzle).abs() <= width / 2.0
        {
            state.under_nozzle_yield_stress += measure * buffer[i];
            state.under_nozzle_measure += measure;
        }
    }
    out
}

/// The top of every layer along x: per bin of `width` (bin `i` = `[i·w, (i + 1)·w)`), the largest
/// vertical coordinate (`y` in 2D, `z` in 3D) of the layer's nodes in it; `tops[l]` maps bin
/// index → top, m.
pub fn layer_tops(sim: &Simulation, bodies: &[usize], width: f64) -> Vec<std::collections::BTreeMap<i64, f64>> {
    let Some((_, node_body)) = sim.bodies_of_cells_and_nodes() else { return vec![Default::default(); bodies.len()] };
    let mesh = &sim.model.mesh;
    let up = mesh.dim - 1;
    let mut used = vec![false; mesh.n_nodes()];
    mesh.cells.iter().for_each(|&n| used[n] = true);
    bodies
        .iter()
        .map(|&body| {
            let nodes = (0..mesh.n_nodes()).filter(|&n| used[n] && node_body[n] == body);
            super::bins::bin_maxima(width, nodes.map(|n| (mesh.nodes[n].x, mesh.nodes[n][up])))
        })
        .collect()
}

/// The measure of every layer inside its x window `windows[l] = (x_from, x_to)`, the cells of body
/// `bodies[l]` at the current configuration clipped exactly: in 2D the area
/// [`strip_area`](super::strip_area::strip_area), m² per unit depth; in 3D the volume
/// [`slab_volume`](super::slab_volume::slab_volume), m³ (of the modelled half in the half
/// model). An error for a mesh whose cells have no named bodies.
pub fn window_measures(sim: &Simulation, bodies: &[usize], windows: &[(f64, f64)]) -> Result<Vec<f64>, String> {
    let (cell_body, _) = sim.bodies_of_cells_and_nodes().ok_or("layer heights need named PFEM bodies")?;
    let mesh = &sim.model.mesh;
    bodies
        .iter()
        .zip(windows)
        .map(|(&body, &(from, to))| {
            let cells = (0..mesh.n_cells()).filter(|&c| cell_body[c] == body);
            if mesh.dim == 3 {
                super::slab_volume::slab_volume(mesh, cells, from, to)
            } else {
                super::strip_area::strip_area(mesh, cells, from, to)
            }
        })
        .collect()
}

/// The cross-sections of every layer at the planes of its window (3D; module
/// [`sections`](super::sections)), `symmetry` the half model's plane `y_s`.
pub fn layer_sections(
    sim: &Simulation,
    bodies: &[usize],
    windows: &[(f64, f64)],
    symmetry: Option<f64>,
) -> Result<Vec<super::sections::LayerSections>, String> {
    let (cell_body, _) = sim.bodies_of_cells_and_nodes().ok_or("layer sections need named PFEM bodies")?;
    let mesh = &sim.model.mesh;
    bodies
        .iter()
        .zip(windows)
        .map(|(&body, &window)| super::sections::layer_sections(mesh, |c| cell_body[c] == body, window, symmetry))
        .collect()
}
