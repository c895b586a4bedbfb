//! Projection of the volume ratio of the stress points onto a new connectivity (numerics §10).
//!
//! After a remesh every new stress point has a *source*, the nearest old point of its source cell
//! ([`StressPoints::sources`]), from which it copies the deposition time and the material state
//! (the isochoric part `b̄_e` and all other history: nearest neighbour). The volumetric part, the
//! total volume ratio `J` (which gives the stress-free measure `V_0 = V/J`, hence the mass), is
//! projected *incrementally* by superconvergent patch recovery of `ln J`:
//!
//! `ln J_new = ln J_src + P(x_new) − P(x_src)`,
//!
//! where `P` is the continuous, piecewise-linear field recovered at the old nodes by
//! [`spr_nodal_values`] from the old points of the new point's block and interpolated in the old
//! cells of that block, `x_new` the new point and `x_src` its source point (both at the particle
//! positions of the remesh). Only the *increment* of the recovered field between the two
//! positions is transferred, on top of the nearest value:
//! - a linear `ln J` is transferred exactly (the recovery reproduces it), like the plain
//!   projection `ln J_new = P(x_new)`, and for a smooth field the error is second order in the
//!   mesh size, where the nearest value alone is first order;
//! - a point that the remesh does not move (a cell rebuilt from the same particles) keeps its `J`
//!   exactly, so a state at rest does not drift however often it is remeshed; the plain
//!   projection would smooth the field once more at every remesh (the recovery is not a
//!   projection: recovering the interpolated field again gives a different one);
//! - a uniform `J` is kept bit for bit (`P ≡ 0` on `ln(J/J_ref)`).
//!
//! The material state learns the new volumetric part through
//! [`crate::plugin::MaterialBlock::rescale_volume`] with the factor `J_new/J_src` (a law that
//! stores `b_e` scales it by `(J_new/J_src)^{2/3}`, keeping `b̄_e`), so the elastic volume ratio
//! `J_e` of the state moves with `J` while the inelastic part `J/J_e` (aging, dilatancy) stays
//! that of the source. Points without a source (new cells), and points whose source lies in
//! another block (their material state starts fresh), are not projected: fresh points get
//! `J = 1`, the others keep their source's `J`.
//!
//! **Mass.** Nothing rescales the projected `J` to keep the stress-free measure `Σ V/J`: what a
//! remesh changes of it (material the new boundary leaves out or takes in, and the projection
//! error) is reported as its own term, `MeasureBalance::remeshing_mass` (engine/remesh.rs). With
//! the volume state of engine/volume.rs, `J` is smooth and the projection error small (the
//! slumping block of tests/tests/pfem_remeshing.rs measures it).

use super::simulation::Simulation;
use crate::fem::recovery::{CellLocator, interpolate_at, spr_nodal_values};
use crate::fem::stress_points::StressPoints;
use crate::mesh::Mesh;
use nalgebra::Vector3;
use std::collections::BTreeMap;

/// The projected volume ratios of the new stress points and the factors `J_new/J_src` by which
/// the volume ratios of the copied material states change (1 where nothing is projected).
pub(super) struct ProjectedVolume {
    /// `J` of every new point.
    pub jacobian: Vec<f64>,
    /// `J_new / J_src` of every new point.
    pub ratio: Vec<f64>,
}

impl Simulation {
    /// The volume ratios of `new_points` (on `new_mesh`) from the current, old points by the
    /// incremental recovery of the module docs; `source` as from [`StressPoints::sources`].
    /// Errors if an old `J` is not positive and finite or the recovery fails.
    pub(super) fn project_volume(
        &self,
        new_mesh: &Mesh,
        new_points: &StressPoints,
        source: &[Option<usize>],
    ) -> Result<ProjectedVolume, String> {
        let (old_mesh, old_points) = (&self.model.mesh, &self.material.points);
        if let Some(k) = self.jacobian.iter().position(|j| !(j.is_finite() && *j > 0.0)) {
            return Err(format!(
                "projection after a remesh: J = {:e} at stress point {k}; volume ratios must be positive and finite",
                self.jacobian[k]
            ));
        }
        let mut jacobian: Vec<f64> = source.iter().map(|s| s.map_or(1.0, |old| self.jacobian[old])).collect();
        let mut ratio = vec![1.0; new_points.len()];
        // New points with a source in their own block, grouped by block.
        let mut by_block: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for (k, s) in source.iter().enumerate() {
            if let Some(old) = *s
                && old_points.block[old] == new_points.block[k]
            {
                by_block.entry(new_points.block[k]).or_default().push(k);
            }
        }
        for (block, new_in_block) in by_block {
            let field = BlockField::recover(old_mesh, old_points, &self.jacobian, block)?;
            let locator = CellLocator::new(&field.mesh)?;
            let recovered = |x: &Vector3<f64>, hint: Option<usize>| -> Result<(f64, usize), String> {
                let (values, location) = interpolate_at(&locator, &field.nodal, 1, x, hint)?;
                Ok((values[0], location.cell))
            };
            let mut hint = None;
            for k in new_in_block {
                let old = source[k].expect("grouped points have a source");
                let (p_new, cell) = recovered(&new_points.location(k, &new_mesh.nodes), hint)?;
                hint = Some(cell);
                let own_cell = field.local_cell[old_points.parts(old)[0].cell];
                let (p_src, _) = recovered(&old_points.location(old, &old_mesh.nodes), Some(own_cell))?;
                let increment = p_new - p_src;
                if increment != 0.0 {
                    ratio[k] = increment.exp();
                    jacobian[k] = self.jacobian[old] * ratio[k];
                }
            }
        }
        Ok(ProjectedVolume { jacobian, ratio })
    }

    /// Sets the projected volume ratios and tells the material states of the new layout (after
    /// `rebuild_blocks`) by which factor their volume ratio changed.
    pub(super) fn apply_projected_volume(&mut self, projected: ProjectedVolume) {
        for (block, points) in self.material.block_points.iter().enumerate() {
            let ratios: Vec<f64> = points.iter().map(|&k| projected.ratio[k]).collect();
            if ratios.iter().any(|&r| r != 1.0) {
                self.material.blocks[block].rescale_volume(&ratios);
            }
        }
        self.jacobian = projected.jacobian;
    }
}

/// The current measure of stress point `k`: its share `V_e / points_per_cell` of each of its cells.
pub(super) fn point_measure(mesh: &Mesh, points: &StressPoints, k: usize) -> f64 {
    points.parts(k).iter().map(|part| part_measure(mesh, points, part.cell)).sum()
}

/// Measure of one part of a stress point in cell `cell`: the cell's measure over the points that
/// share it.
pub(super) fn part_measure(mesh: &Mesh, points: &StressPoints, cell: usize) -> f64 {
    mesh.cell_measure(cell, &mesh.nodes) / points.points_per_cell() as f64
}

/// `P = ` the recovered `ln(J/J_ref)` over the old cells of one block (`J_ref` the first point's).
struct BlockField {
    /// The block's old cells on its own, compactly renumbered nodes.
    mesh: Mesh,
    /// Recovered nodal values of `ln(J/J_ref)` on `mesh`.
    nodal: Vec<f64>,
    /// Cell of `mesh` of every old cell of the block (`usize::MAX` for the other cells).
    local_cell: Vec<usize>,
}

impl BlockField {
    /// Recovers `ln(J/J_ref)` from the old points of `block` at the nodes of its old cells, with
    /// the patch of a node made of the block's points whose patch nodes contain it.
    fn recover(mesh: &Mesh, points: &StressPoints, jacobian: &[f64], block: usize) -> Result<Self, String> {
        let npc = mesh.nodes_per_cell();
        let mut local = vec![usize::MAX; mesh.n_nodes()];
        let mut nodes = Vec::new();
        let mut cells = Vec::new();
        let mut local_cell = vec![usize::MAX; mesh.n_cells()];
        for c in (0..mesh.n_cells()).filter(|&c| mesh.cell_block[c] == block) {
            local_cell[c] = cells.len() / npc;
            for &n in mesh.cell(c) {
                if local[n] == usize::MAX {
                    local[n] = nodes.len();
                    nodes.push(mesh.nodes[n]);
                }
                cells.push(local[n]);
            }
        }
        let in_block: Vec<usize> = (0..points.len()).filter(|&k| points.block[k] == block).collect();
        let Some(&first) = in_block.first() else {
            return Err(format!("projection after a remesh: block {block} has no old stress points"));
        };
        let reference = jacobian[first];
        let mut patches = vec![Vec::new(); nodes.len()];
        for (i, &k) in in_block.iter().enumerate() {
            // (A point's patch nodes are nodes of its own cells, which are in the block.)
            for &n in points.nodes(k).iter().filter(|&&n| local[n] != usize::MAX) {
                patches[local[n]].push(i);
            }
        }
        let positions: Vec<Vector3<f64>> = in_block.iter().map(|&k| points.location(k, &mesh.nodes)).collect();
        let logs: Vec<f64> = in_block.iter().map(|&k| (jacobian[k] / reference).ln()).collect();
        let nodal = spr_nodal_values(mesh.dim, &positions, &logs, 1, &nodes, &patches)?;
        let n_cells = cells.len() / npc;
        let block_mesh = Mesh {
            dim: mesh.dim,
            nodes,
            cells,
            cell_block: vec![0; n_cells],
            block_names: vec![mesh.block_names.get(block).cloned().unwrap_or_default()],
            node_sets: BTreeMap::new(),
            facet_sets: BTreeMap::new(),
            topology_version: 0,
        };
        Ok(Self { mesh: block_mesh, nodal, local_cell })
    }
}
