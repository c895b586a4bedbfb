//! Removal of the tetrahedra the flips could not lift to the floor ([`Floor`]). A tetrahedron
//! below the floor with a face on the boundary is a **boundary sliver** (four nearly coplanar
//! particles of a free surface or of the alpha shape's hull) and is peeled; a removal exposes the
//! tetrahedra behind, so peeling repeats until none is left. A tetrahedron below the floor
//! inside (an interior sliver no flip improves: particles nearly on a lattice, whose Delaunay
//! tetrahedralisation fills the gap between two differently split squares with a flat one) is
//! removed too; it leaves a void of its volume, at most `q_min ℓ³/(6√2)`, whose faces are
//! boundary faces of the new mesh (the mesh stays conforming: every face it keeps is a face of
//! one or two tetrahedra). Both changes of the volume are returned so that the report states
//! them.

use super::floor::Floor;
use super::geometry::signed_volume;
use super::tet_mesh::TetMesh;

/// Peels the tetrahedra below the floor that have a boundary face, until none is left. Returns
/// the number removed and their total volume.
pub fn peel_boundary_slivers(m: &mut TetMesh, floor: &Floor) -> (usize, f64) {
    let (mut removed, mut volume) = (0, 0.0);
    loop {
        let peel: Vec<usize> = m
            .alive_ids()
            .into_iter()
            .filter(|&t| !floor.accepts(m.corners(m.tet(t))) && m.touches_boundary(t))
            .collect();
        if peel.is_empty() {
            return (removed, volume);
        }
        for t in peel {
            volume += signed_volume(m.corners(m.tet(t)));
            m.remove(t);
            removed += 1;
        }
    }
}

/// The alive tetrahedra below the floor.
fn below_floor(m: &TetMesh, floor: &Floor) -> Vec<usize> {
    m.alive_ids().into_iter().filter(|&t| !floor.accepts(m.corners(m.tet(t)))).collect()
}

/// The total (signed) volume of the tetrahedra below the floor, m³.
pub fn below_floor_volume(m: &TetMesh, floor: &Floor) -> f64 {
    below_floor(m, floor).into_iter().map(|t| signed_volume(m.corners(m.tet(t)))).sum()
}

/// Removes every tetrahedron still below the floor. Returns the number removed and their total
/// (signed) volume.
pub fn remove_below_floor(m: &mut TetMesh, floor: &Floor) -> (usize, f64) {
    let bad = below_floor(m, floor);
    let volume = bad.iter().map(|&t| signed_volume(m.corners(m.tet(t)))).sum();
    bad.iter().for_each(|&t| m.remove(t));
    (bad.len(), volume)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A good tetrahedron with a sliver under its bottom face: the sliver is peeled, the good one
    /// stays, and the volume removed is the sliver's.
    #[test]
    fn slivers_are_peeled() {
        let e = 1e-4;
        let x = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.3, 0.3, 1.0),
            // Nearly in the plane z = 0, beyond the edge (1,0,0)–(0,1,0).
            Vector3::new(0.9, 0.9, -e),
        ];
        let sliver = [1, 2, 4, 0];
        let sliver = if signed_volume(sliver.map(|k| x[k])) > 0.0 { sliver } else { [2, 1, 4, 0] };
        let mut m = TetMesh::new(&x, &[[0, 1, 2, 3], sliver]);
        let floor = Floor { quality: 0.1, dihedral: 0.0 };
        let (n, v) = peel_boundary_slivers(&mut m, &floor);
        assert_eq!(n, 1);
        assert!((v - signed_volume(sliver.map(|k| x[k]))).abs() < 1e-18);
        assert_eq!(m.alive_tets(), vec![[0, 1, 2, 3]]);
        assert_eq!(remove_below_floor(&mut m, &floor).0, 0);
    }
}
