//! The new layer of the 3D round nozzle's inlet disk (numerics §12): the disk's copy `s` above
//! it and the tetrahedra between them.
//!
//! The disk is the set of boundary triangles whose three nodes are inlet nodes (the material's
//! free surface across the bore, facing `+z`; after a remesh the alpha shape's triangles over the
//! same planar nodes). Every triangle and its copy form a prism, cut into three tetrahedra by the
//! conforming rule of [`split_prism`] (the diagonal of a side face from the lower node of the
//! smaller global index), so neighbouring prisms share their side faces' diagonals. The layer's
//! volume is `A_h · s` exactly (a vertical translation of the planar disk of area `A_h`).

use super::FreshCells;
use crate::mesh::{Mesh, boundary_facets, facet_measure, split_prism};
use crate::model::Inlet;
use nalgebra::Vector3;

/// Relative tolerance between the disk's triangles' area and the inlet's area `A`: the same
/// planar triangles, summed in another order or re-split by a remesh (round-off).
const DISK_AREA_TOLERANCE: f64 = 1e-9;

/// The inlet disk's triangles: the boundary triangles of `mesh` with every node in `member`.
pub(crate) fn disk_triangles(mesh: &Mesh, member: &[bool]) -> Vec<[usize; 3]> {
    let boundary = boundary_facets(3, &mesh.cells, &mesh.nodes);
    (0..boundary.len())
        .map(|f| boundary.facet(f))
        .filter(|f| f.iter().all(|&n| member[n]))
        .map(|f| [f[0], f[1], f[2]])
        .collect()
}

/// The copy of the inlet disk `disk` (its nodes) raised by `spacing` along `z` and the layer of
/// tetrahedra between them (module doc). Errors when the disk's triangles do not cover the
/// inlet's area `A` (a remesh that broke the disk: the volume balance would be off) or leave an
/// inlet node out.
pub(super) fn layer_above(mesh: &Mesh, disk: &[usize], spacing: f64, inlet: &Inlet) -> Result<FreshCells, String> {
    let mut member = vec![false; mesh.n_nodes()];
    disk.iter().for_each(|&n| member[n] = true);
    let triangles = disk_triangles(mesh, &member);
    let area: f64 = triangles.iter().map(|t| facet_measure(3, t, &mesh.nodes)).sum();
    if (area - inlet.area).abs() > DISK_AREA_TOLERANCE * inlet.area {
        return Err(format!(
            "the inlet disk (node set `{}`) is covered by {} boundary triangles of area {area:e} m², but the inlet's \
             area is {:e} m²: the disk is no longer whole",
            inlet.set,
            triangles.len(),
            inlet.area
        ));
    }
    let mut in_triangle = vec![false; mesh.n_nodes()];
    triangles.iter().flatten().for_each(|&n| in_triangle[n] = true);
    if let Some(&n) = disk.iter().find(|&&n| !in_triangle[n]) {
        return Err(format!(
            "the inlet disk (node set `{}`): node {n} at {:?} is on none of its triangles",
            inlet.set,
            mesh.nodes[n].as_slice()
        ));
    }
    let first_new = mesh.n_nodes();
    let mut copy = vec![usize::MAX; mesh.n_nodes()];
    disk.iter().enumerate().for_each(|(i, &n)| copy[n] = first_new + i);
    let raised: Vec<Vector3<f64>> = disk.iter().map(|&n| mesh.nodes[n] + Vector3::new(0.0, 0.0, spacing)).collect();
    let mut positions = mesh.nodes.clone();
    positions.extend_from_slice(&raised);
    let mut cells = Vec::with_capacity(12 * triangles.len());
    for t in &triangles {
        let tets = split_prism(*t, t.map(|n| copy[n]), &positions);
        cells.extend(tets.iter().flatten());
    }
    Ok(FreshCells { nodes: raised, copy_of: disk.to_vec(), cells })
}
