//! The remeshing extension point (PFEM): rebuild the connectivity from the particles.

use crate::mesh::Mesh;

/// Quality and volume bookkeeping of one remesh, written to the run log and summary.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RemeshReport {
    /// Smallest cell quality after remeshing (1 = equilateral, see [`crate::fem::simplex::quality`]).
    pub min_quality: f64,
    /// Mean cell quality after remeshing.
    pub mean_quality: f64,
    /// Domain measure (area/volume) before remeshing.
    pub measure_before: f64,
    /// Domain measure after remeshing.
    pub measure_after: f64,
}

impl RemeshReport {
    /// The report of a remesh from `old` to `new`: the smallest and mean quality of the new cells
    /// ([`crate::fem::simplex::quality`]; NaN mean without cells) and both domain measures.
    pub fn between(old: &Mesh, new: &Mesh) -> Self {
        let q: Vec<f64> =
            (0..new.n_cells()).map(|c| crate::fem::simplex::quality(new.dim, new.cell(c), &new.nodes)).collect();
        Self {
            min_quality: q.iter().copied().fold(f64::INFINITY, f64::min),
            mean_quality: q.iter().sum::<f64>() / q.len() as f64,
            measure_before: old.total_measure(&old.nodes),
            measure_after: new.total_measure(&new.nodes),
        }
    }
}

/// The outcome of a remesh: a new mesh over (a superset or subset of) the particles, with the
/// provenance the engine needs to carry nodal and stress-point data across.
#[derive(Debug, Clone)]
pub struct Remeshed {
    /// The new mesh (nodes, cells, blocks and boundary sets).
    pub mesh: Mesh,
    /// For every new node, the old node it is (`Some`), or `None` for an inserted node whose
    /// nodal values the engine interpolates from `node_parents`.
    pub node_source: Vec<Option<usize>>,
    /// For inserted nodes: old nodes and weights to interpolate from (empty for kept nodes).
    pub node_parents: Vec<Vec<(usize, f64)>>,
    /// For every new cell, the old cell whose stress-point state it takes (nearest neighbour),
    /// or `None` for a fresh, stress-free state.
    pub cell_source: Vec<Option<usize>>,
    /// Quality and volume report.
    pub report: RemeshReport,
}

/// Rebuilds the connectivity of a particle cloud.
///
/// Contract: `is_due` is cheap and called at every step when remeshing is enabled; `remesh` moves
/// no particle and returns a conforming, positively oriented mesh over (a subset of) them; where
/// it changes the domain (a new boundary from the particles, removed surface nodes or slivers),
/// the report's `measure_after − measure_before` says by how much.
pub trait Remesher: Send + Sync {
    /// Registry name.
    fn name(&self) -> &str;
    /// Whether a remesh is due at this step given the smallest current cell quality.
    fn is_due(&self, step: usize, min_quality: f64) -> bool;
    /// Rebuilds the mesh from the current particle positions (`mesh.nodes`).
    fn remesh(&mut self, mesh: &Mesh) -> Result<Remeshed, String>;
    /// A run resumed from a checkpoint taken after `remeshes` remeshes: a remesher whose
    /// behaviour depends on its history (e.g. the alpha shape on the first remesh only) sets it
    /// here. The default does nothing.
    fn resume(&mut self, _remeshes: usize) {}
    /// The mesh dimensions it remeshes (checked against the scene's mesh before a run). The
    /// default: 2 and 3.
    fn dimensions(&self) -> &'static [usize] {
        &[2, 3]
    }
}
