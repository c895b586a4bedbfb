//! Remeshing within a step: call the remesher when it is due and carry the nodal and
//! stress-point data over to the new mesh.

use super::bodies::{PfemBody, body_mesh, merge, unchanged};
use super::simulation::Simulation;
use super::stats::Phase;
use crate::fem::stress_points::StressPoints;
use crate::mesh::facet_measure;
use crate::model::Neumann;
use crate::plugin::RemeshReport;
use nalgebra::Vector3;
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
        let report = remeshed.report;
        let mesh = &self.model.mesh;
        let mut new_index = vec![None; mesh.n_nodes()];
        for (new, old) in remeshed.node_source.iter().enumerate() {
            if let Some(old) = old.filter(|&o| o < new_index.len()) {
                new_index[old] = Some(new);
            }
        }
        let mass_before = self.stress_free_measure();
        self.apply_remesh(remeshed, None)?;
        self.measure_balance.remeshing_mass += self.stress_free_measure() - mass_before;
        self.renumber_contacts(&new_index);
        self.counters.remeshes += 1;
        self.phase_times.add(Phase::Remesh, start);
        Ok(Some(report))
    }

    /// The remesh of the bodies that are due, each from its own particles, composed into one
    /// (engine/bodies.rs); `None` when no body is due. A single unnamed body is the whole mesh,
    /// given to its remesher as it is.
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
        let mut parts = Vec::with_capacity(self.plugins.bodies.len());
        let mut any = false;
        for (k, body) in self.plugins.bodies.iter_mut().enumerate() {
            let in_body: Vec<bool> = (0..n_blocks).map(|b| self.block_body[b] == k).collect();
            let part = body_mesh(mesh, &in_body, &surfaces);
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

    /// Carries nodal and stress-point data over to a new mesh. Stress points without a source
    /// start fresh, deposited at `fresh_time[c]` of their (first) cell `c`, or now.
    pub(crate) fn apply_remesh(
        &mut self,
        r: crate::plugin::Remeshed,
        fresh_time: Option<&[f64]>,
    ) -> Result<(), String> {
        let dim = self.dim();
        let n_new = r.mesh.n_nodes();
        if r.node_source.len() != n_new || r.node_parents.len() != n_new || r.cell_source.len() != r.mesh.n_cells() {
            return Err("remesher returned inconsistent provenance".into());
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
        let points = StressPoints::new(&mesh, self.points.kind);
        let source = points.sources(&mesh.nodes, &self.points, &self.model.mesh.nodes, &r.cell_source);
        let projected = self.project_volume(&mesh, &points, &source)?;
        self.deposition_time = source
            .iter()
            .enumerate()
            .map(|(k, s)| match s {
                Some(old) => self.deposition_time[*old],
                None => fresh_time.map_or(self.time, |t| t[points.parts(k)[0].cell]),
            })
            .collect();
        self.points = points;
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
