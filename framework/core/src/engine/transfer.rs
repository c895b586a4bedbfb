//! The transfer of the state to a new connectivity: after a remesh (`remesh.rs`), a new inlet
//! strip (`inlet.rs`), the start of a layer (`layers.rs`) or element (de)activation
//! (`activation.rs`). Each of them hands over a [`MeshChange`] (the new mesh and, per new node and
//! cell, where its data comes from) and reports its own measure change itself; the transfer only
//! carries the data:
//! - nodal values `v` (velocity, acceleration, pressure, displacement, initial position): a kept
//!   node takes its old value, an inserted one `v = Σ_i w_i v_i` over its parents;
//! - stress points: each inherits the state of the nearest old point of its source cell
//!   (deposition time, material state), its volume ratio `J` is projected by patch recovery
//!   (engine/projection.rs; the change of `Σ V/J` this makes is the remesh's reported mass
//!   term, not rescaled away); a point of a cell without a source starts fresh;
//! - the model's sets: Dirichlet nodes follow their particles, loads take the facets of the new
//!   boundary sets, the PFEM bodies' surface sets are rebuilt.

use super::simulation::Simulation;
use crate::fem::stress_points::StressPoints;
use crate::mesh::{Mesh, facet_measure};
use crate::model::Neumann;
use crate::plugin::{RemeshReport, Remeshed};
use nalgebra::Vector3;

/// A new connectivity and the provenance of its data.
#[derive(Debug, Clone)]
pub(crate) struct MeshChange {
    /// The new mesh (nodes, cells, blocks and boundary sets).
    pub mesh: Mesh,
    /// For every new node, the old node it is, or `None` for an inserted node (interpolated from
    /// `node_parents`).
    pub node_source: Vec<Option<usize>>,
    /// For inserted nodes: old nodes and weights `w_i` (empty for kept nodes).
    pub node_parents: Vec<Vec<(usize, f64)>>,
    /// For every new cell, the old cell whose stress-point state it takes, or `None` (fresh).
    pub cell_source: Vec<Option<usize>>,
}

impl MeshChange {
    /// The change a remesher made, and its report.
    pub fn of_remesh(r: Remeshed) -> (Self, RemeshReport) {
        let Remeshed { mesh, node_source, node_parents, cell_source, report } = r;
        (Self { mesh, node_source, node_parents, cell_source }, report)
    }

    /// A mesh whose nodes are the old ones, numbered as before, with the first `kept_cells` cells
    /// the old ones and the others new (element activation adds cells at the end; deactivation
    /// keeps a prefix).
    pub fn same_nodes(mesh: Mesh, kept_cells: usize) -> Self {
        let (n_nodes, n_cells) = (mesh.n_nodes(), mesh.n_cells());
        Self {
            node_source: (0..n_nodes).map(Some).collect(),
            node_parents: vec![Vec::new(); n_nodes],
            cell_source: (0..n_cells).map(|c| (c < kept_cells).then_some(c)).collect(),
            mesh,
        }
    }
}

impl Simulation {
    /// Carries the nodal and stress-point data over to the connectivity of `r` (module docs).
    /// Stress points without a source start fresh, deposited at `fresh_time[c]` of their (first)
    /// cell `c`, or now.
    pub(crate) fn transfer_state(&mut self, r: MeshChange, fresh_time: Option<&[f64]>) -> Result<(), String> {
        let dim = self.dim();
        let n_new = r.mesh.n_nodes();
        if r.node_source.len() != n_new || r.node_parents.len() != n_new || r.cell_source.len() != r.mesh.n_cells() {
            return Err("the new connectivity has inconsistent provenance".into());
        }
        r.mesh.validate()?;
        let pick = |values: &[f64], per: usize| -> Vec<f64> {
            let mut out = vec![0.0; n_new * per];
            for node in 0..n_new {
                for k in 0..per {
                    out[node * per + k] = match r.node_source[node] {
                        Some(old) => values[old * per + k],
                        None => r.node_parents[node].iter().map(|(old, w)| w * values[old * per + k]).sum(),
                    };
                }
            }
            out
        };
        let flat = |v: &[Vector3<f64>]| -> Vec<f64> { v.iter().flat_map(|x| [x.x, x.y, x.z]).collect() };
        let unflat =
            |v: Vec<f64>| -> Vec<Vector3<f64>> { v.chunks(3).map(|c| Vector3::new(c[0], c[1], c[2])).collect() };
        self.velocity = pick(&self.velocity, dim);
        self.acceleration = pick(&self.acceleration, dim);
        self.pressure = pick(&self.pressure, 1);
        self.displacement = unflat(pick(&flat(&self.displacement), 3));
        self.initial_positions = unflat(pick(&flat(&self.initial_positions), 3));
        let mut mesh = r.mesh;
        mesh.topology_version = self.model.mesh.topology_version + 1;
        super::bodies::refresh_surfaces(&mut mesh, &self.plugins.bodies, &self.block_body);
        // Dirichlet nodes follow their particles and take the new mesh's nodes of their set;
        // loads take the facets of the new boundary sets.
        let mut new_index = vec![None; self.model.mesh.n_nodes()];
        for (new, old) in r.node_source.iter().enumerate() {
            if let Some(old) = old {
                new_index[*old] = Some(new);
            }
        }
        for d in &mut self.model.dirichlet {
            d.nodes = dirichlet_nodes(&d.nodes, &new_index, mesh.named_nodes(&d.set));
        }
        for load in &mut self.model.neumann {
            let (Neumann::Traction { set, facets, .. } | Neumann::Pressure { set, facets, .. }) = load;
            *facets =
                mesh.facet_sets.get(set.as_str()).cloned().ok_or(format!("the remesher dropped facet set `{set}`"))?;
            if let Neumann::Traction { facets, initial_measure, .. } = load {
                // A dead load acts per unit *initial* measure: the measure of each facet in the
                // initial positions of its nodes (carried for kept particles, interpolated for
                // inserted ones), so a kept facet keeps its measure exactly and the pieces of a
                // split facet add up to it.
                *initial_measure =
                    (0..facets.len()).map(|f| facet_measure(dim, facets.facet(f), &self.initial_positions)).collect();
            }
        }
        // Stress points of the new connectivity inherit from the nearest old point of their
        // source cell (deposition time, material state); their volume ratio `J` is projected
        // (engine/projection.rs). Points in new cells start fresh.
        let points = StressPoints::new(&mesh, self.material.points.kind);
        let source = points.sources(&mesh.nodes, &self.material.points, &self.model.mesh.nodes, &r.cell_source);
        let projected = self.project_volume(&mesh, &points, &source)?;
        self.deposition_time = source
            .iter()
            .enumerate()
            .map(|(k, s)| match s {
                Some(old) => self.deposition_time[*old],
                None => fresh_time.map_or(self.time, |t| t[points.parts(k)[0].cell]),
            })
            .collect();
        self.material.points = points;
        self.model.mesh = mesh;
        self.rebuild_blocks(Some(&source))?;
        self.apply_projected_volume(projected);
        Ok(())
    }
}

/// The nodes of a Dirichlet condition on the new mesh: its old nodes that are still particles
/// (`new_index` maps old to new nodes), together with the nodes of the new mesh's set of the
/// same name, if there is one (nodes the remesher inserted on an edge of the set, see
/// plugins/builtin/src/remesh/sets.rs). The old particles are kept even when the new set lost
/// them (a facet set drops edges that left the boundary; element activation's facet sets hold
/// only active facets): a prescribed particle stays prescribed. Sorted, without duplicates.
fn dirichlet_nodes(old: &[usize], new_index: &[Option<usize>], set: Option<Vec<usize>>) -> Vec<usize> {
    let mut nodes: Vec<usize> = old.iter().filter_map(|&n| new_index[n]).collect();
    nodes.extend(set.unwrap_or_default());
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}
