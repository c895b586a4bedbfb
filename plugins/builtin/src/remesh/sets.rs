//! Named node and facet sets on the new mesh.
//!
//! Membership rule: a new node belongs to a set if it is an old node of the set, or a node
//! inserted on a boundary edge whose two ends both belong to it. A facet set is rebuilt as the
//! new boundary edges whose two end nodes both belong to it (with the set's nodes being the
//! nodes of its old facets), oriented with the outward normal. On a kept boundary this gives the
//! old facets, split where nodes were inserted, so the set covers the same length (its nodes are
//! never removed). When the alpha shape changes the boundary, the rule can also pick up a new
//! boundary edge joining two nodes of a set, or lose facets that are no longer on the boundary.

use super::provenance::{Origin, Work};
use std::collections::BTreeMap;
use strata::mesh::{FacetSet, Mesh};

/// Whether work node `i` belongs to the set whose old nodes are flagged in `member`.
fn belongs(work: &Work, i: usize, member: &[bool]) -> bool {
    match &work.origin[i] {
        Origin::Old(o) => member[*o],
        Origin::Inserted(parents) => {
            work.on_boundary[i] && !parents.is_empty() && parents.iter().all(|&(o, _)| member[o])
        }
    }
}

fn flags(n: usize, nodes: impl IntoIterator<Item = usize>) -> Vec<bool> {
    let mut f = vec![false; n];
    nodes.into_iter().for_each(|i| f[i] = true);
    f
}

/// The node sets and facet sets of `old` on the new mesh; `new_index` maps work nodes to new
/// nodes, `boundary` holds the new boundary edges as work nodes (domain on the left).
pub fn rebuild_sets(
    old: &Mesh,
    work: &Work,
    new_index: &[Option<usize>],
    boundary: &[[usize; 2]],
) -> (BTreeMap<String, Vec<usize>>, BTreeMap<String, FacetSet>) {
    let n_old = old.n_nodes();
    let node_sets = old
        .node_sets
        .iter()
        .map(|(name, nodes)| {
            let member = flags(n_old, nodes.iter().copied());
            let mut new: Vec<usize> =
                (0..work.len()).filter(|&i| belongs(work, i, &member)).filter_map(|i| new_index[i]).collect();
            new.sort_unstable();
            new.dedup();
            (name.clone(), new)
        })
        .collect();
    let facet_sets = old
        .facet_sets
        .iter()
        .map(|(name, set)| {
            let member = flags(n_old, set.facets.iter().copied());
            let mut new = FacetSet::new(2);
            for &[p, q] in boundary {
                if belongs(work, p, &member)
                    && belongs(work, q, &member)
                    && let (Some(a), Some(b)) = (new_index[p], new_index[q])
                {
                    new.facets.extend_from_slice(&[a, b]);
                }
            }
            (name.clone(), new)
        })
        .collect();
    (node_sets, facet_sets)
}
