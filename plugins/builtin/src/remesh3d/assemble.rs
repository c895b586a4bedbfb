//! The new mesh and its provenance from the kept tetrahedra (over the old node indices):
//! compaction of the nodes that are vertices of new cells, `node_source`, `cell_source` and
//! blocks by point location of the cell centroids in the old mesh (`locate.rs`), the named sets
//! (`sets.rs`) and the quality and volume report.

use super::geometry::{centroid, signed_volume};
use super::locate::SourceLocator;
use super::sets::rebuild_sets;
use strata::fem::simplex::quality;
use strata::mesh::{Mesh, boundary_facets};
use strata::plugin::{RemeshReport, Remeshed};

/// Builds the [`Remeshed`] result. Old nodes in no tetrahedron are dropped; the kept ones keep
/// their relative order (no node is inserted, so every `node_parents` entry is empty). Errors if
/// there is no tetrahedron or one is not positively oriented.
pub fn assemble(old: &Mesh, tets: &[[usize; 4]], locator: &SourceLocator) -> Result<Remeshed, String> {
    if tets.is_empty() {
        return Err("the remeshed domain has no cells".into());
    }
    let mut new_index = vec![None; old.n_nodes()];
    tets.iter().flatten().for_each(|&n| new_index[n] = Some(0));
    let mut nodes = Vec::new();
    let mut node_source = Vec::new();
    for n in 0..old.n_nodes() {
        if new_index[n].is_some() {
            new_index[n] = Some(nodes.len());
            nodes.push(old.nodes[n]);
            node_source.push(Some(n));
        }
    }
    let mut cells = Vec::with_capacity(4 * tets.len());
    let mut cell_source = Vec::with_capacity(tets.len());
    let mut cell_block = Vec::with_capacity(tets.len());
    for t in tets {
        let x = t.map(|n| old.nodes[n]);
        let volume = signed_volume(x);
        if volume.is_nan() || volume <= 0.0 {
            return Err(format!("the tetrahedralisation produced a cell of volume {volume:e} at {x:?}"));
        }
        let source = locator.source_cell(centroid(x));
        cells.extend(t.iter().map(|&n| new_index[n].expect("every vertex of a cell is numbered")));
        cell_source.push(Some(source));
        cell_block.push(old.cell_block[source]);
    }
    let boundary = boundary_facets(3, &cells, &nodes);
    let (node_sets, facet_sets) = rebuild_sets(old, &node_source, &boundary);
    let n_new = nodes.len();
    let mesh = Mesh {
        dim: 3,
        nodes,
        cells,
        cell_block,
        block_names: old.block_names.clone(),
        node_sets,
        facet_sets,
        topology_version: old.topology_version,
    };
    let q: Vec<f64> = (0..mesh.n_cells()).map(|c| quality(3, mesh.cell(c), &mesh.nodes)).collect();
    let report = RemeshReport {
        min_quality: q.iter().copied().fold(f64::INFINITY, f64::min),
        mean_quality: q.iter().sum::<f64>() / q.len() as f64,
        measure_before: old.total_measure(&old.nodes),
        measure_after: mesh.total_measure(&mesh.nodes),
    };
    Ok(Remeshed { mesh, node_source, node_parents: vec![Vec::new(); n_new], cell_source, report })
}
