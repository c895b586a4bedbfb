//! Named node and facet sets on the new mesh, by the rule of the 2D remesher
//! (`remesh/sets.rs`): a new node belongs to a set when its particle does (an old node of the
//! set, or a particle inserted on the set's surface, `insertion.rs`); a facet set is rebuilt as
//! the new boundary triangles whose three nodes all belong to it, the set's nodes being the nodes
//! of its old facets and those inserted on their edges, oriented with the outward normal. On a
//! boundary the alpha shape keeps (a flat `bottom` of a box, a symmetry plane) this gives the
//! set's triangles again, re-split if the Delaunay tetrahedralisation split the plane otherwise,
//! so the set covers the same area; where the boundary changed, a set can also pick up a new
//! boundary triangle joining three of its nodes, or lose triangles that left the boundary.

use super::insertion::Insertion;
use std::collections::BTreeMap;
use strata::mesh::FacetSet;

/// The node and facet sets on the new mesh, whose node `k` is the particle `particle[k]` of
/// `points` and whose boundary triangles (outward) are `boundary`.
pub fn rebuild_sets(
    points: &Insertion,
    particle: &[usize],
    boundary: &FacetSet,
) -> (BTreeMap<String, Vec<usize>>, BTreeMap<String, FacetSet>) {
    let on_new = |member: &[bool]| -> Vec<bool> { particle.iter().map(|&p| member[p]).collect() };
    let node_sets = points
        .node_sets
        .iter()
        .map(|(name, member)| {
            let member = on_new(member);
            (name.clone(), (0..member.len()).filter(|&n| member[n]).collect())
        })
        .collect();
    let facet_sets = points
        .facet_sets
        .iter()
        .map(|(name, member)| {
            let member = on_new(member);
            let mut new = FacetSet::new(3);
            for f in 0..boundary.len() {
                let facet = boundary.facet(f);
                if facet.iter().all(|&n| member[n]) {
                    new.facets.extend_from_slice(facet);
                }
            }
            (name.clone(), new)
        })
        .collect();
    (node_sets, facet_sets)
}
