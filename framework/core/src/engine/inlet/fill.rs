//! The nozzle filled with fresh material at the start of a layer (engine/layers.rs): the new
//! layer's body, from the outlet up to the inlet level, at the nozzle's position after the jump.
//!
//! - **2D slot**: the `d × H` rectangle above the outlet line (`H` the inlet height), `n` cells
//!   across (as the inlet row has) and `m = round(H/s)` rows; area `d H`.
//! - **3D round nozzle**: the inlet disk's triangles (the boundary triangles of the disk's nodes,
//!   [`disk_triangles`]) moved with the nozzle, `x ↦ x − x_o⁻ + x_o⁺` horizontally (`x_o⁻`, `x_o⁺`
//!   the outlet before and after the jump), at the heights `z_o⁺ + j H/m`, `j = 0 … m`, and the
//!   prisms between consecutive copies cut into three tetrahedra each by the conforming rule of
//!   [`split_prism`]; volume `A H` (`A` the disk's area: every prism is a vertical translation of
//!   a planar triangle). The disk keeps its offsets from the nozzle's axis, so in the half model it
//!   stays on its side of the symmetry plane.
//!
//! The top row or disk (`j = m`) becomes the inlet.

use super::disk::disk_triangles;
use crate::mesh::{Mesh, rectangle_mesh, split_prism};
use nalgebra::Vector3;

/// The fresh material of a new layer: positions, cells (over these nodes, `dim + 1` per cell) and
/// the nodes of its top row or disk (the new inlet), all numbered from 0.
pub(crate) struct NozzleFill {
    pub nodes: Vec<Vector3<f64>>,
    pub cells: Vec<usize>,
    pub top: Vec<usize>,
}

/// The nozzle's bore (or slot) of width `d` at the outlet `outlet` filled up to `height` above it
/// in `rows` rows (see the module); `inlet_nodes` are the inlet's nodes in `mesh` with the
/// nozzle's outlet at `from` (their row or disk gives the cells across).
pub(crate) fn nozzle_fill(
    mesh: &Mesh,
    inlet_nodes: &[usize],
    from: Vector3<f64>,
    outlet: Vector3<f64>,
    d: f64,
    height: f64,
    rows: usize,
) -> Result<NozzleFill, String> {
    if mesh.dim == 2 {
        let across = inlet_nodes.len().saturating_sub(1).max(1);
        let slot = rectangle_mesh([outlet.x - d / 2.0, outlet.y], [d, height], [across, rows]);
        let top = slot.named_nodes("top").ok_or("the slot rectangle has no top row")?;
        return Ok(NozzleFill { nodes: slot.nodes, cells: slot.cells, top });
    }
    let mut member = vec![false; mesh.n_nodes()];
    inlet_nodes.iter().for_each(|&n| member[n] = true);
    let triangles = disk_triangles(mesh, &member);
    if triangles.is_empty() {
        return Err("the inlet disk has no boundary triangles".into());
    }
    let disk = inlet_nodes;
    let mut local = vec![usize::MAX; mesh.n_nodes()];
    disk.iter().enumerate().for_each(|(i, &n)| local[n] = i);
    let m = disk.len();
    let mut nodes = Vec::with_capacity((rows + 1) * m);
    for j in 0..=rows {
        let z = outlet.z + height * j as f64 / rows as f64;
        nodes.extend(disk.iter().map(|&n| {
            let x = mesh.nodes[n];
            Vector3::new(x.x - from.x + outlet.x, x.y - from.y + outlet.y, z)
        }));
    }
    let mut cells = Vec::with_capacity(12 * rows * triangles.len());
    for j in 0..rows {
        for t in &triangles {
            let lower = t.map(|n| j * m + local[n]);
            let upper = t.map(|n| (j + 1) * m + local[n]);
            cells.extend(split_prism(lower, upper, &nodes).iter().flatten());
        }
    }
    Ok(NozzleFill { nodes, cells, top: (rows * m..(rows + 1) * m).collect() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::simplex::signed_measure;
    use crate::mesh::{boundary_facets, facet_measure, half_cylinder_mesh};

    /// The 3D fill of a 2-ring half cylinder's top disk (`m` = 2 rows): every tetrahedron
    /// positive, the volume `A H` and the top disk's area `A` to round-off (1e-12 relative: sums of
    /// a few dozen positive terms), the top at the inlet level, every node within the bore at
    /// the new outlet and on the half model's side.
    #[test]
    fn the_round_nozzle_fill_is_a_positive_stack_of_the_disk() {
        let (radius, height) = (0.02, 0.02);
        let mesh = half_cylinder_mesh([0.3, 0.0, 0.02], radius, height, [2, 2]).expect("half cylinder");
        let disk = mesh.named_nodes("top").expect("top disk");
        let (from, outlet) = (Vector3::new(0.3, 0.0, 0.02), Vector3::new(0.0, 0.0, 0.04));
        let fill = nozzle_fill(&mesh, &disk, from, outlet, 2.0 * radius, height, 2).expect("fill");
        let mut member = vec![false; mesh.n_nodes()];
        disk.iter().for_each(|&n| member[n] = true);
        let area: f64 = disk_triangles(&mesh, &member).iter().map(|t| facet_measure(3, t, &mesh.nodes)).sum();
        let volumes: Vec<f64> = fill.cells.chunks_exact(4).map(|c| signed_measure(3, c, &fill.nodes)).collect();
        assert!(volumes.iter().all(|&v| v > 0.0), "a tetrahedron of the fill is not positive");
        let volume: f64 = volumes.iter().sum();
        assert!((volume / (area * height) - 1.0).abs() < 1e-12, "fill volume {volume:e} vs A H");
        let boundary = boundary_facets(3, &fill.cells, &fill.nodes);
        let top_area: f64 = (0..boundary.len())
            .map(|f| boundary.facet(f))
            .filter(|f| f.iter().all(|n| fill.top.contains(n)))
            .map(|f| facet_measure(3, f, &fill.nodes))
            .sum();
        assert!((top_area / area - 1.0).abs() < 1e-12, "top disk area {top_area:e} vs {area:e}");
        for (n, x) in fill.nodes.iter().enumerate() {
            let r = ((x.x - outlet.x).powi(2) + (x.y - outlet.y).powi(2)).sqrt();
            assert!(r <= radius * (1.0 + 1e-12) && x.y >= 0.0, "node {n} at {x:?} outside the half bore");
            assert!((outlet.z - 1e-12..=outlet.z + height + 1e-12).contains(&x.z));
        }
        assert!(fill.top.iter().all(|&n| (fill.nodes[n].z - (outlet.z + height)).abs() < 1e-12));
    }

    /// The 2D fill is the slot rectangle: `n` cells across as the row has, area `d H`.
    #[test]
    fn the_slot_fill_is_the_rectangle() {
        let mesh = rectangle_mesh([-0.02, 0.02], [0.04, 0.02], [8, 4]);
        let row = mesh.named_nodes("top").expect("top");
        let (from, outlet) = (Vector3::new(0.0, 0.02, 0.0), Vector3::new(0.2, 0.04, 0.0));
        let fill = nozzle_fill(&mesh, &row, from, outlet, 0.04, 0.02, 4).expect("fill");
        let area: f64 = fill.cells.chunks_exact(3).map(|c| signed_measure(2, c, &fill.nodes)).sum();
        assert!((area / (0.04 * 0.02) - 1.0).abs() < 1e-12);
        assert_eq!(fill.cells.len() / 3, 2 * 8 * 4);
        assert_eq!(fill.top.len(), 9);
    }
}
