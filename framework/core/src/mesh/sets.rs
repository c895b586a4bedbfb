//! Named boundary facet sets.

/// Boundary facets (segments in 2D, triangles in 3D), stored flat.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FacetSet {
    /// Nodes per facet: 2 in 2D, 3 in 3D.
    pub nodes_per_facet: usize,
    /// Flat node indices, `nodes_per_facet` per facet, oriented with the outward normal
    /// (counter-clockwise seen from outside in 3D; domain on the left in 2D).
    pub facets: Vec<usize>,
}

impl FacetSet {
    /// An empty set of facets with `nodes_per_facet` nodes each.
    pub fn new(nodes_per_facet: usize) -> Self {
        Self { nodes_per_facet, facets: Vec::new() }
    }

    /// Number of facets.
    pub fn len(&self) -> usize {
        self.facets.len() / self.nodes_per_facet.max(1)
    }

    /// Whether the set has no facets.
    pub fn is_empty(&self) -> bool {
        self.facets.is_empty()
    }

    /// Node indices of facet `f`.
    pub fn facet(&self, f: usize) -> &[usize] {
        &self.facets[f * self.nodes_per_facet..(f + 1) * self.nodes_per_facet]
    }

    /// Sorted unique nodes touched by the facets.
    pub fn nodes(&self) -> Vec<usize> {
        let mut n = self.facets.clone();
        n.sort_unstable();
        n.dedup();
        n
    }
}
