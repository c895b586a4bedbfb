//! Spacing control by insertion, before the tetrahedralisation: every edge of the current mesh
//! longer than `insert_factor·h` is split into `k = ⌈ℓ/(insert_factor·h)⌉` equal parts, a new
//! particle at each inner division point. An edge of the current mesh lies in the current domain,
//! so the insertion alone does not change the domain; the particles fill the gaps that a
//! spreading flow opens, where the alpha shape of the old particles alone drops the stretched
//! tetrahedra. Every piece is at most `insert_factor·h` long and longer than
//! `insert_factor·h/2` (`k − 1` parts would be longer than `insert_factor·h`).
//!
//! **Provenance**: the particle at `a + s (b − a)` has `node_parents = [(a, 1 − s), (b, s)]`,
//! linear interpolation along the edge (weights sum to 1, exact for nodal fields linear in
//! space, as the finite element fields are on the old edge).
//!
//! **Sets**: a point of an edge whose two ends are members of a named set lies on the set's
//! surface when the edge is an edge of one of the set's triangles (a facet set's facets; for a
//! node set, the old boundary triangles whose three nodes are members): the new particle joins
//! the set. Any other edge with both ends in one set (a chord through the body, an edge along a
//! set of separate nodes) is not split, so a set never gains a particle off its surface.

use nalgebra::Vector3;
use std::collections::{BTreeMap, BTreeSet};
use strata::mesh::{Mesh, boundary_facets};

/// The old particles followed by the inserted ones, with provenance and set membership.
#[derive(Debug, Clone, PartialEq)]
pub struct Insertion {
    /// Old nodes (`0..n_old`), then the inserted particles.
    pub points: Vec<Vector3<f64>>,
    /// Number of old nodes.
    pub n_old: usize,
    /// `node_parents` of every inserted particle (index `n_old + i`), over the old nodes.
    pub parents: Vec<[(usize, f64); 2]>,
    /// Membership of every point in each named node set.
    pub node_sets: BTreeMap<String, Vec<bool>>,
    /// Membership of every point in the nodes of each named facet set.
    pub facet_sets: BTreeMap<String, Vec<bool>>,
}

/// A named set's old members and the edges of its surface triangles.
struct SetSurface {
    member: Vec<bool>,
    edges: BTreeSet<[usize; 2]>,
}

impl SetSurface {
    fn new(n: usize, members: impl IntoIterator<Item = usize>, triangles: &[usize], all: bool) -> Self {
        let mut member = vec![false; n];
        members.into_iter().filter(|&k| k < n).for_each(|k| member[k] = true);
        let edges = triangles
            .chunks_exact(3)
            .filter(|t| !all || t.iter().all(|&k| member[k]))
            .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
            .map(sorted)
            .collect();
        Self { member, edges }
    }

    /// `Some(joins)` when an edge `e` may be split (`joins`: its points join the set), `None`
    /// when it joins two members off the set's surface.
    fn admits(&self, e: [usize; 2]) -> Option<bool> {
        if !(self.member[e[0]] && self.member[e[1]]) {
            Some(false)
        } else if self.edges.contains(&e) {
            Some(true)
        } else {
            None
        }
    }
}

fn sorted([a, b]: [usize; 2]) -> [usize; 2] {
    if a < b { [a, b] } else { [b, a] }
}

/// The edges of the tetrahedra of `mesh`, each once, in increasing order.
fn edges(mesh: &Mesh) -> BTreeSet<[usize; 2]> {
    let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    (0..mesh.n_cells()).flat_map(|c| pairs.map(|(i, j)| sorted([mesh.cell(c)[i], mesh.cell(c)[j]]))).collect()
}

/// Splits the edges of the 3D `mesh` longer than `max_edge` (module doc).
pub fn insert_on_long_edges(mesh: &Mesh, max_edge: f64) -> Insertion {
    let n = mesh.n_nodes();
    let boundary = boundary_facets(3, &mesh.cells, &mesh.nodes);
    let node_sets: Vec<(&String, SetSurface)> = mesh
        .node_sets
        .iter()
        .map(|(name, s)| (name, SetSurface::new(n, s.iter().copied(), &boundary.facets, true)))
        .collect();
    let facet_sets: Vec<(&String, SetSurface)> = mesh
        .facet_sets
        .iter()
        .map(|(name, s)| (name, SetSurface::new(n, s.facets.iter().copied(), &s.facets, false)))
        .collect();
    let mut out = Insertion {
        points: mesh.nodes.clone(),
        n_old: n,
        parents: Vec::new(),
        node_sets: node_sets.iter().map(|(name, s)| ((*name).clone(), s.member.clone())).collect(),
        facet_sets: facet_sets.iter().map(|(name, s)| ((*name).clone(), s.member.clone())).collect(),
    };
    for e in edges(mesh) {
        let (a, b) = (mesh.nodes[e[0]], mesh.nodes[e[1]]);
        let length = (b - a).norm();
        if !(max_edge > 0.0 && length > max_edge) {
            continue;
        }
        let joins = |sets: &[(&String, SetSurface)]| sets.iter().map(|(_, s)| s.admits(e)).collect::<Option<Vec<_>>>();
        let (Some(in_node_sets), Some(in_facet_sets)) = (joins(&node_sets), joins(&facet_sets)) else {
            continue;
        };
        let parts = (length / max_edge).ceil() as usize;
        for i in 1..parts {
            let s = i as f64 / parts as f64;
            out.points.push(a + s * (b - a));
            out.parents.push([(e[0], 1.0 - s), (e[1], s)]);
            out.node_sets.values_mut().zip(&in_node_sets).for_each(|(m, &j)| m.push(j));
            out.facet_sets.values_mut().zip(&in_facet_sets).for_each(|(m, &j)| m.push(j));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata::mesh::box_mesh;

    /// The mesh of one tetrahedron `0, 1, 2, 3` (no sets).
    fn tetrahedron(nodes: Vec<Vector3<f64>>) -> Mesh {
        let empty =
            Mesh { node_sets: BTreeMap::new(), facet_sets: BTreeMap::new(), ..box_mesh([0.0; 3], [1.0; 3], [1; 3]) };
        Mesh { nodes, cells: vec![0, 1, 2, 3], cell_block: vec![0], ..empty }
    }

    /// The tetrahedron `0, 3x, y, z` (spacing 1, split above 2): the three edges at `3x` (3,
    /// √10, √10) get their midpoints, the others (1, 1, √2) nothing; the parents' weights sum to
    /// 1 and reproduce a linear field at the inserted points (round-off of three terms of O(10):
    /// 1e-14).
    #[test]
    fn long_edges_of_a_stretched_tetrahedron_get_midpoints() {
        let mesh = tetrahedron(vec![Vector3::zeros(), 3.0 * Vector3::x(), Vector3::y(), Vector3::z()]);
        let out = insert_on_long_edges(&mesh, 2.0);
        assert_eq!(out.n_old, 4);
        assert_eq!(out.points[..4], mesh.nodes[..]);
        let mut ends: Vec<[usize; 2]> = out.parents.iter().map(|p| [p[0].0, p[1].0]).collect();
        ends.sort();
        assert_eq!(ends, [[0, 1], [1, 2], [1, 3]]);
        let field = |x: Vector3<f64>| 0.7 + x.dot(&Vector3::new(1.5, -2.0, 3.25));
        for (p, parents) in out.points[4..].iter().zip(&out.parents) {
            assert_eq!(parents.map(|(_, w)| w), [0.5, 0.5]);
            let interpolated: f64 = parents.iter().map(|&(n, w)| w * field(mesh.nodes[n])).sum();
            assert!((interpolated - field(*p)).abs() < 1e-14);
        }
    }

    /// An edge of 4.5 (split above 2) is cut into three parts of 1.5 (`⌈4.5/2⌉ = 3`), the points
    /// at 1/3 and 2/3 with weights `(2/3, 1/3)` and `(1/3, 2/3)`.
    #[test]
    fn a_long_edge_is_split_into_equal_parts() {
        let mesh = tetrahedron(vec![Vector3::zeros(), 4.5 * Vector3::x(), Vector3::y(), Vector3::z()]);
        let out = insert_on_long_edges(&mesh, 2.0);
        let on_x: Vec<_> =
            out.parents.iter().zip(&out.points[4..]).filter(|(p, _)| p[1].0 == 1 && p[0].0 == 0).collect();
        assert_eq!(on_x.len(), 2);
        for (k, (p, x)) in on_x.iter().enumerate() {
            let s = (k + 1) as f64 / 3.0;
            assert!((p[0].1 - (1.0 - s)).abs() < 1e-15 && (p[1].1 - s).abs() < 1e-15);
            assert!((x.x - 1.5 * (k + 1) as f64).abs() < 1e-14);
        }
    }

    /// The box `[0, 6] × [0, 1] × [0, 1]` of 2 cubes of `3 × 1 × 1` (`box_mesh`, facet sets per
    /// face; a node set `bottom_nodes` = the bottom's nodes), split above 2: the new particles on
    /// the bottom's triangle edges join `bottom` and `bottom_nodes`, those inside or on other faces
    /// do not; every split edge is longer than 2 and no edge of length ≤ 2 is split.
    #[test]
    fn inserted_particles_join_the_sets_on_whose_surface_they_lie() {
        let mut mesh = box_mesh([0.0; 3], [6.0, 1.0, 1.0], [2, 1, 1]);
        let bottom = mesh.facet_sets["bottom"].nodes();
        mesh.node_sets.insert("bottom_nodes".into(), bottom);
        let out = insert_on_long_edges(&mesh, 2.0);
        assert!(!out.parents.is_empty());
        for (i, p) in out.parents.iter().enumerate() {
            let (a, b) = (mesh.nodes[p[0].0], mesh.nodes[p[1].0]);
            assert!((b - a).norm() > 2.0);
            let x = out.points[4 * 3 + i];
            let on_bottom = x.z == 0.0;
            assert_eq!(out.facet_sets["bottom"][12 + i], on_bottom, "{x:?}");
            assert_eq!(out.node_sets["bottom_nodes"][12 + i], on_bottom, "{x:?}");
            assert_eq!(out.facet_sets["top"][12 + i], x.z == 1.0, "{x:?}");
        }
        let split: BTreeSet<[usize; 2]> = out.parents.iter().map(|p| [p[0].0, p[1].0]).collect();
        for e in edges(&mesh) {
            let long = (mesh.nodes[e[1]] - mesh.nodes[e[0]]).norm() > 2.0;
            assert_eq!(split.contains(&e), long, "edge {e:?}");
        }
    }

    /// A node set of two nodes joined by an interior diagonal (not on a boundary triangle whose
    /// nodes are all in the set): that edge is not split, the set gains nothing.
    #[test]
    fn a_chord_between_set_members_is_not_split() {
        let mut mesh = box_mesh([0.0; 3], [3.0, 3.0, 3.0], [1, 1, 1]);
        let (lo, hi) = (0, 7);
        assert_eq!((mesh.nodes[lo], mesh.nodes[hi]), (Vector3::zeros(), Vector3::repeat(3.0)));
        mesh.node_sets.insert("ends".into(), vec![lo, hi]);
        let out = insert_on_long_edges(&mesh, 2.0);
        assert!(!out.parents.iter().any(|p| [p[0].0, p[1].0] == [lo, hi]));
        assert!(out.node_sets["ends"][8..].iter().all(|&m| !m));
        assert!(!out.parents.is_empty(), "the other long edges are split");
    }
}
