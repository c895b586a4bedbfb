//! The new mesh and its provenance from the triangulated work nodes: compaction of the nodes that
//! are vertices of new cells, `node_source`/`node_parents`, `cell_source` and blocks by point
//! location of the cell centroids in the old mesh, the named sets, and the quality report.

use super::geometry::{centroid, signed_area};
use super::locate::CellLocator;
use super::provenance::{Origin, Work};
use super::sets::rebuild_sets;
use nalgebra::Vector3;
use strata::mesh::Mesh;
use strata::plugin::{RemeshReport, Remeshed};

/// Builds the [`Remeshed`] result. Nodes used by no cell (outside the domain, merged duplicates)
/// are dropped; kept old nodes keep their relative order, inserted nodes follow. Errors if a cell
/// is not positively oriented or the triangulation is empty.
pub fn assemble(
    old: &Mesh,
    work: &Work,
    triangles: &[[usize; 3]],
    boundary: &[[usize; 2]],
    locator: &CellLocator,
) -> Result<Remeshed, String> {
    if triangles.is_empty() {
        return Err("the remeshed domain has no cells".into());
    }
    let mut used = vec![false; work.len()];
    for t in triangles {
        t.iter().for_each(|&n| used[n] = true);
    }
    let mut new_index = vec![None; work.len()];
    let mut nodes = Vec::new();
    let (mut node_source, mut node_parents) = (Vec::new(), Vec::new());
    for i in (0..work.len()).filter(|&i| used[i]) {
        new_index[i] = Some(nodes.len());
        nodes.push(Vector3::new(work.x[i].x, work.x[i].y, 0.0));
        match &work.origin[i] {
            Origin::Old(o) => {
                node_source.push(Some(*o));
                node_parents.push(Vec::new());
            }
            Origin::Inserted(p) => {
                node_source.push(None);
                node_parents.push(p.clone());
            }
        }
    }
    let mut cells = Vec::with_capacity(3 * triangles.len());
    let mut cell_source = Vec::with_capacity(triangles.len());
    let mut cell_block = Vec::with_capacity(triangles.len());
    for t in triangles {
        let [a, b, c] = t.map(|n| work.x[n]);
        let area = signed_area(a, b, c);
        if area.is_nan() || area <= 0.0 {
            return Err(format!(
                "the triangulation produced a cell of area {area:e} at ({}, {}), ({}, {}), ({}, {})",
                a.x, a.y, b.x, b.y, c.x, c.y
            ));
        }
        let source = locator.source_cell(centroid(a, b, c));
        cells.extend(t.iter().map(|&n| new_index[n].expect("every vertex of a cell is numbered")));
        cell_source.push(Some(source));
        cell_block.push(old.cell_block[source]);
    }
    let (node_sets, facet_sets) = rebuild_sets(old, work, &new_index, boundary);
    let mesh = Mesh {
        dim: 2,
        nodes,
        cells,
        cell_block,
        block_names: old.block_names.clone(),
        node_sets,
        facet_sets,
        topology_version: old.topology_version,
    };
    let report = RemeshReport::between(old, &mesh);
    Ok(Remeshed { mesh, node_source, node_parents, cell_source, report })
}
