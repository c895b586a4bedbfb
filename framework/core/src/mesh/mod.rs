//! Simplex meshes in 2D (plane-strain triangles) and 3D (tetrahedra).
//!
//! Coordinates are always stored as 3-vectors; a 2D mesh has `z = 0` and its elements are
//! triangles. The connectivity is stored flat (`nodes_per_cell = dim + 1` indices per cell) so that
//! a remesher can replace it wholesale; [`Mesh::topology_version`] changes whenever it does, which
//! is what tells the assembly to rebuild its sparse pattern.

mod boundary;
mod combine;
mod cylinder;
mod gmsh;
mod prism;
mod section;
mod sets;
mod slice;
mod structured;
mod swept;

pub use boundary::{boundary_facets, facet_measure, facet_normal};
pub use cylinder::{cylinder_mesh, half_cylinder_mesh};
pub use gmsh::{GmshError, parse_gmsh, read_gmsh};
pub use prism::split_prism;
pub use section::Section;
pub use sets::FacetSet;
pub use slice::{PlaneCut, SlicePlane, slice};
pub use structured::{box_mesh, quadrilateral_mesh, rectangle_mesh};
pub use swept::{
    SweepLayer, SweepStation, SweptMesh, WALL_BLOCK, stack_sections_2d, straight_wall_2d_longitudinal, sweep,
};

use nalgebra::Vector3;
use std::collections::BTreeMap;

/// A conforming simplex mesh with named blocks (cell groups), node sets and facet sets.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Spatial dimension, 2 or 3.
    pub dim: usize,
    /// Node coordinates (z = 0 in 2D).
    pub nodes: Vec<Vector3<f64>>,
    /// Cell connectivity, `dim + 1` node indices per cell, positively oriented.
    pub cells: Vec<usize>,
    /// Block index of every cell (index into `block_names`).
    pub cell_block: Vec<usize>,
    /// Names of the blocks (cell groups), e.g. Gmsh physical volumes.
    pub block_names: Vec<String>,
    /// Named node sets (sorted, unique node indices).
    pub node_sets: BTreeMap<String, Vec<usize>>,
    /// Named boundary facet sets (segments in 2D, triangles in 3D).
    pub facet_sets: BTreeMap<String, FacetSet>,
    /// Incremented whenever `cells` changes; sparse patterns are keyed on it.
    pub topology_version: u64,
}

impl Mesh {
    /// Number of nodes of one cell (`dim + 1`).
    pub fn nodes_per_cell(&self) -> usize {
        self.dim + 1
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.cells.len() / self.nodes_per_cell()
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Node indices of cell `c`.
    pub fn cell(&self, c: usize) -> &[usize] {
        let n = self.nodes_per_cell();
        &self.cells[c * n..(c + 1) * n]
    }

    /// Signed measure (area in 2D, volume in 3D) of cell `c` at the given coordinates.
    pub fn cell_measure(&self, c: usize, coords: &[Vector3<f64>]) -> f64 {
        crate::fem::simplex::signed_measure(self.dim, self.cell(c), coords)
    }

    /// Total measure of the domain at the given coordinates.
    pub fn total_measure(&self, coords: &[Vector3<f64>]) -> f64 {
        (0..self.n_cells()).map(|c| self.cell_measure(c, coords)).sum()
    }

    /// Index of a block by name.
    pub fn block_index(&self, name: &str) -> Option<usize> {
        self.block_names.iter().position(|b| b == name)
    }

    /// Nodes of a named set: a node set, or the nodes of a facet set of that name.
    pub fn named_nodes(&self, name: &str) -> Option<Vec<usize>> {
        if let Some(n) = self.node_sets.get(name) {
            return Some(n.clone());
        }
        self.facet_sets.get(name).map(|f| f.nodes())
    }

    /// All set names (node sets and facet sets), for error messages.
    pub fn set_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.node_sets.keys().chain(self.facet_sets.keys()).cloned().collect();
        v.sort();
        v.dedup();
        v
    }

    /// Marks the connectivity as changed (call after replacing `cells`).
    pub fn connectivity_changed(&mut self) {
        self.topology_version += 1;
    }

    /// Checks the invariants every solver relies on: dimension, index bounds (of the cells and the
    /// node and facet sets), finite coordinates, positive and finite cell measures and a block for
    /// every cell.
    pub fn validate(&self) -> Result<(), String> {
        if self.dim != 2 && self.dim != 3 {
            return Err(format!("mesh dimension must be 2 or 3, got {}", self.dim));
        }
        let npc = self.nodes_per_cell();
        if !self.cells.len().is_multiple_of(npc) {
            return Err("cell connectivity length is not a multiple of dim + 1".into());
        }
        if self.cell_block.len() != self.n_cells() {
            return Err("every cell needs a block".into());
        }
        if self.n_cells() == 0 {
            return Err("the mesh has no cells".into());
        }
        if let Some(&bad) = self.cells.iter().find(|&&n| n >= self.nodes.len()) {
            return Err(format!("cell refers to node {bad}, but the mesh has {} nodes", self.nodes.len()));
        }
        if let Some(n) = self.nodes.iter().position(|x| !(x.x.is_finite() && x.y.is_finite() && x.z.is_finite())) {
            let x = self.nodes[n];
            return Err(format!("node {n} has a non-finite coordinate ({}, {}, {})", x.x, x.y, x.z));
        }
        for c in 0..self.n_cells() {
            let m = self.cell_measure(c, &self.nodes);
            if m.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(format!("cell {c} is degenerate or inverted (measure {m:e})"));
            }
            if !m.is_finite() {
                return Err(format!("cell {c} has a non-finite measure ({m}): the coordinates are too large"));
            }
        }
        for (name, set) in &self.facet_sets {
            if set.nodes_per_facet != self.dim {
                return Err(format!(
                    "facet set `{name}` has {}-node facets in a {}D mesh",
                    set.nodes_per_facet, self.dim
                ));
            }
        }
        let n = self.n_nodes();
        let sets = self.node_sets.iter().map(|(name, nodes)| ("node", name, nodes.as_slice()));
        let facets = self.facet_sets.iter().map(|(name, set)| ("facet", name, set.facets.as_slice()));
        for (kind, name, nodes) in sets.chain(facets) {
            if let Some(&bad) = nodes.iter().find(|&&k| k >= n) {
                return Err(format!("{kind} set `{name}` refers to node {bad} of a mesh of {n} nodes"));
            }
        }
        Ok(())
    }
}
