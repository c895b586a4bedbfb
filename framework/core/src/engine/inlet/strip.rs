//! The new strip of the 2D slot's inlet row (numerics §12): the row's copy `s` above it and the
//! `2 n` triangles between them (`n` cells across the slot), of area `d · s`.

use super::FreshCells;
use crate::mesh::Mesh;
use nalgebra::Vector3;

/// The row of nodes at height `y` above `row` (the inlet row sorted along the slot, same x
/// positions) and the strip of triangles between them, counter-clockwise. Errors when the row has
/// fewer than 2 nodes (node set `set`).
pub(super) fn strip_above(mesh: &Mesh, row: &[usize], y: f64, set: &str) -> Result<FreshCells, String> {
    if row.len() < 2 {
        return Err(format!(
            "the inlet row (node set `{set}`) has {} nodes; it needs at least 2 across the slot",
            row.len()
        ));
    }
    let first_new = mesh.n_nodes();
    let new_row: Vec<usize> = (0..row.len()).map(|i| first_new + i).collect();
    let nodes = row.iter().map(|&n| Vector3::new(mesh.nodes[n].x, y, 0.0)).collect();
    let mut cells = Vec::with_capacity(6 * (row.len() - 1));
    for i in 0..row.len() - 1 {
        // Quad (o_i, o_{i+1}, n_{i+1}, n_i), counter-clockwise with the new row above.
        cells.extend_from_slice(&[row[i], row[i + 1], new_row[i + 1]]);
        cells.extend_from_slice(&[row[i], new_row[i + 1], new_row[i]]);
    }
    Ok(FreshCells { nodes, copy_of: row.to_vec(), cells })
}
