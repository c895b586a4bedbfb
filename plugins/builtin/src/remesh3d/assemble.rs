//! The new mesh and its provenance from the kept tetrahedra (over the particles of
//! `insertion.rs`: the old nodes, then the inserted ones): compaction of the particles that are
//! vertices of new cells, `node_source` (old nodes) and `node_parents` (inserted), `cell_source` and
//! blocks by point location of the cell centroids in the old mesh (`locate.rs`), the named sets
//! (`sets.rs`) and the quality and volume report.

use super::geometry::{centroid, signed_volume};
use super::insertion::Insertion;
use super::locate::SourceLocator;
use super::sets::rebuild_sets;
use strata::mesh::{Mesh, boundary_facets};
use strata::plugin::{RemeshReport, Remeshed};

/// Builds the [`Remeshed`] result. Particles in no tetrahedron are dropped; the kept ones keep
/// their relative order (old nodes first: `node_source = Some(old)`, empty `node_parents`; then
/// the inserted ones: `None` and their two parents). Errors if there is no tetrahedron or one is
/// not positively oriented.
pub fn assemble(
    old: &Mesh,
    points: &Insertion,
    tets: &[[usize; 4]],
    locator: &SourceLocator,
) -> Result<Remeshed, String> {
    if tets.is_empty() {
        return Err("the remeshed domain has no cells".into());
    }
    let x = &points.points;
    let mut new_index = vec![None; x.len()];
    tets.iter().flatten().for_each(|&n| new_index[n] = Some(0));
    let mut particle = Vec::new();
    for (p, index) in new_index.iter_mut().enumerate() {
        if index.is_some() {
            *index = Some(particle.len());
            particle.push(p);
        }
    }
    let nodes: Vec<_> = particle.iter().map(|&p| x[p]).collect();
    let node_source: Vec<_> = particle.iter().map(|&p| (p < points.n_old).then_some(p)).collect();
    let node_parents = particle
        .iter()
        .map(|&p| p.checked_sub(points.n_old).map_or(Vec::new(), |i| points.parents[i].to_vec()))
        .collect();
    let mut cells = Vec::with_capacity(4 * tets.len());
    let mut cell_source = Vec::with_capacity(tets.len());
    let mut cell_block = Vec::with_capacity(tets.len());
    for t in tets {
        let corners = t.map(|n| x[n]);
        let volume = signed_volume(corners);
        if volume.is_nan() || volume <= 0.0 {
            return Err(format!("the tetrahedralisation produced a cell of volume {volume:e} at {corners:?}"));
        }
        let source = locator.source_cell(centroid(corners));
        cells.extend(t.iter().map(|&n| new_index[n].expect("every vertex of a cell is numbered")));
        cell_source.push(Some(source));
        cell_block.push(old.cell_block[source]);
    }
    let boundary = boundary_facets(3, &cells, &nodes);
    let (node_sets, facet_sets) = rebuild_sets(points, &particle, &boundary);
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
    let report = RemeshReport::between(old, &mesh);
    Ok(Remeshed { mesh, node_source, node_parents, cell_source, report })
}
