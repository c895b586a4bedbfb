//! Boundary extraction: the facets that belong to exactly one cell, oriented outward.

use super::FacetSet;
use nalgebra::Vector3;
use std::collections::HashMap;

/// Boundary facets of a simplex mesh (faces used by exactly one cell), each oriented with its
/// outward normal: for a 2D segment `(p, q)` the normal `(q_y - p_y, p_x - q_x)`, for a 3D triangle
/// `(p, q, r)` the normal `(q - p) × (r - p)`, both pointing away from the cell's opposite vertex.
pub fn boundary_facets(dim: usize, cells: &[usize], nodes: &[Vector3<f64>]) -> FacetSet {
    let npc = dim + 1;
    let mut count: HashMap<[usize; 3], (usize, [usize; 3], usize)> = HashMap::new();
    for cell in cells.chunks_exact(npc) {
        for skip in 0..npc {
            let mut face = [usize::MAX; 3];
            let mut k = 0;
            for (i, &n) in cell.iter().enumerate() {
                if i != skip {
                    face[k] = n;
                    k += 1;
                }
            }
            let mut key = face;
            key[..dim].sort_unstable();
            count.entry(key).and_modify(|e| e.0 += 1).or_insert((1, face, cell[skip]));
        }
    }
    let mut facets: Vec<([usize; 3], usize)> =
        count.into_values().filter(|(n, _, _)| *n == 1).map(|(_, f, opposite)| (f, opposite)).collect();
    facets.sort_unstable();
    let mut set = FacetSet::new(dim);
    for (mut f, opposite) in facets {
        orient_outward(dim, &mut f, opposite, nodes);
        set.facets.extend_from_slice(&f[..dim]);
    }
    set
}

/// Outward (unnormalised) normal of a facet: length = facet measure × (1 in 2D, 2 in 3D).
pub fn facet_normal(dim: usize, facet: &[usize], nodes: &[Vector3<f64>]) -> Vector3<f64> {
    let p = nodes[facet[0]];
    let d = nodes[facet[1]] - p;
    if dim == 2 { Vector3::new(d.y, -d.x, 0.0) } else { d.cross(&(nodes[facet[2]] - p)) }
}

/// Measure of a facet: its length in 2D, its area in 3D.
pub fn facet_measure(dim: usize, facet: &[usize], nodes: &[Vector3<f64>]) -> f64 {
    let n = facet_normal(dim, facet, nodes).norm();
    if dim == 2 { n } else { 0.5 * n }
}

/// Orients `facet` so that its normal points away from `opposite`.
pub fn orient_outward(dim: usize, facet: &mut [usize; 3], opposite: usize, nodes: &[Vector3<f64>]) {
    let n = facet_normal(dim, &facet[..dim], nodes);
    if n.dot(&(nodes[opposite] - nodes[facet[0]])) > 0.0 {
        facet.swap(0, 1);
    }
}
