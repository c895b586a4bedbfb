//! Named node and facet sets on the new mesh, by the rule of the 2D remesher
//! (`remesh/sets.rs`): a new node belongs to a set when it is an old node of the set (the 3D
//! remesher inserts no node); a facet set is rebuilt as the new boundary triangles whose three
//! nodes all belong to it, the set's nodes being the nodes of its old facets, oriented with the
//! outward normal. On a boundary the alpha shape keeps (a flat `bottom` of a box, a symmetry
//! plane) this gives the set's triangles again, re-split if the Delaunay tetrahedralisation split
//! the plane otherwise, so the set covers the same area; where the boundary changed, a set can
//! also pick up a new boundary triangle joining three of its nodes, or lose triangles that left
//! the boundary.

use std::collections::BTreeMap;
use strata::mesh::{FacetSet, Mesh};

/// The flags of the new nodes whose old node (`node_source`) is one of `members`.
fn flags(n_old: usize, members: impl IntoIterator<Item = usize>, node_source: &[Option<usize>]) -> Vec<bool> {
    let mut old = vec![false; n_old];
    members.into_iter().filter(|&n| n < n_old).for_each(|n| old[n] = true);
    node_source.iter().map(|s| s.is_some_and(|o| old[o])).collect()
}

/// The node and facet sets of `old` on the new mesh, whose nodes come from `node_source` and
/// whose boundary triangles (outward) are `boundary`.
pub fn rebuild_sets(
    old: &Mesh,
    node_source: &[Option<usize>],
    boundary: &FacetSet,
) -> (BTreeMap<String, Vec<usize>>, BTreeMap<String, FacetSet>) {
    let n_old = old.n_nodes();
    let node_sets = old
        .node_sets
        .iter()
        .map(|(name, nodes)| {
            let member = flags(n_old, nodes.iter().copied(), node_source);
            (name.clone(), (0..member.len()).filter(|&n| member[n]).collect())
        })
        .collect();
    let facet_sets = old
        .facet_sets
        .iter()
        .map(|(name, set)| {
            let member = flags(n_old, set.facets.iter().copied(), node_source);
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
