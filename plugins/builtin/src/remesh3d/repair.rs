//! Repair of the interior slivers that no flip lifts to the floor, as `pfem_2d` repairs its
//! interior cells: one free vertex of each is removed and the particles are tetrahedralised
//! again. Removing a vertex changes the Delaunay tetrahedralisation only inside its star (the
//! tetrahedra having it), whose cavity the remaining particles fill, so a vertex of no boundary
//! face leaves the domain's boundary where it is and the volume of the alpha shape unchanged
//! unless a tetrahedron of the cavity fails the alpha criterion. The caller keeps a round only
//! when it keeps more volume than the one before (see `pfem_3d`): otherwise the slivers are
//! removed as voids, as without the repair.
//!
//! A vertex is **free** when it is on no boundary face and in no named node or facet set
//! (`protected`). Of the free vertices of a sliver, the one with the shortest edges in it (the
//! sum of its three edge lengths) is removed: a sliver is four nearly cospherical particles, and
//! removing the most crowded one leaves the others the most room.

use super::floor::Floor;
use super::tet_mesh::TetMesh;

/// The vertex to remove from each interior tetrahedron of `m` below the floor (ascending, no
/// repeats); slivers without a free vertex give none.
pub fn vertices_to_remove(m: &TetMesh, floor: &Floor, protected: &[bool]) -> Vec<usize> {
    let boundary = m.boundary_vertices();
    let free = |v: usize| !boundary[v] && !protected.get(v).copied().unwrap_or(false);
    let mut remove: Vec<usize> = m
        .alive_ids()
        .into_iter()
        .map(|t| m.tet(t))
        .filter(|&t| !floor.accepts(m.corners(t)))
        .filter_map(|t| {
            let crowding = |v: usize| t.iter().map(|&w| (m.x[w] - m.x[v]).norm()).sum::<f64>();
            t.into_iter().filter(|&v| free(v)).min_by(|&a, &b| crowding(a).total_cmp(&crowding(b)))
        })
        .collect();
    remove.sort_unstable();
    remove.dedup();
    remove
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A flat tetrahedron inside a cube of good ones has its free vertices considered, the
    /// boundary ones never: in the star of an interior point `c` of a unit cube's 8 corners,
    /// only `c` is free, so it is the vertex removed from a flat tetrahedron at it.
    #[test]
    fn only_free_vertices_are_removed() {
        let mut x: Vec<Vector3<f64>> =
            (0..8).map(|i| Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)).collect();
        x.push(Vector3::new(0.5, 0.5, 0.5));
        // The cube split into 12 pyramids' halves around the centre: every face of the cube
        // (two triangles) joined to the centre, positively oriented.
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut tets = Vec::new();
        for q in quads {
            for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
                let t = [tri[0], tri[1], tri[2], 8];
                let v = super::super::geometry::signed_volume(t.map(|k| x[k]));
                tets.push(if v > 0.0 { t } else { [tri[1], tri[0], tri[2], 8] });
            }
        }
        let m = TetMesh::new(&x, &tets);
        // A floor no tetrahedron of the star passes: all of them are "slivers".
        let floor = Floor { quality: 2.0, dihedral: 0.0 };
        assert_eq!(vertices_to_remove(&m, &floor, &[false; 9]), vec![8]);
        let mut protected = [false; 9];
        protected[8] = true;
        assert!(vertices_to_remove(&m, &floor, &protected).is_empty(), "a protected vertex stays");
        assert!(vertices_to_remove(&m, &Floor { quality: 0.01, dihedral: 0.0 }, &[false; 9]).is_empty());
    }
}
