//! Old cells kept where the tetrahedralisation is a tie: particles at rest keep their cells.
//!
//! The Delaunay tetrahedralisation of nearly cospherical particles (the eight corners of a lattice
//! cube, box or sheared box) is decided by round-off-sized differences of their positions, so a
//! remesh of particles that did not move re-splits such cubes differently at every step, and an
//! interior sliver that no flip lifts leaves a void (`slivers.rs`). A void inside a loaded body is
//! a crack with the pressure acting on its faces: measured on the 3D column at rest
//! (tests/tests/pfem_3d.rs), the remeshes ran without voids for nine steps, converging to rest
//! (interior pressure 15 Pa off the closed form, first Newton residual 1e-2 N), then 2 to 9 interior
//! slivers were removed at every remesh, the first residual jumped to 1–2 N (half the weight's)
//! and the column settled to four times its closed-form settlement.
//!
//! **The rule.** The new tetrahedra and the old cells (over the same particles) differ in
//! *clusters*: sets of new-only and old-only tetrahedra joined across their faces, where a face
//! joins two tetrahedra of one mesh only if the other mesh does not have it (a face both meshes
//! have separates two clusters), and a new-only and an old-only tetrahedron on the same side of
//! a face are joined. A cluster's old tetrahedra `B` replace its new ones `A` when
//! 1. `∂B = ∂A` as oriented faces (each boundary face with the side its tetrahedron is on), and
//!    `A` and `B` have the same vertices;
//! 2. every tetrahedron of `B` passes the floor and the alpha criterion `R < α h`;
//! 3. every tetrahedron of `B` is Delaunay up to [`TIE`]: for each of its faces, the vertex
//!    opposite across it (in `B`, or in the mesh around the cluster) is not inside its
//!    circumsphere by more than `TIE R²`, `R² − |p − o|² ≤ TIE R²`.
//!
//! (1) makes the exchange valid in general: the mesh after it has the same oriented boundary as
//! before, and for positively oriented tetrahedra the number of cells covering a point is the
//! winding number of the boundary around it, so the new mesh covers the same region once, is
//! conforming (every face of `B` on `∂B` meets the tetrahedron `A` had there) and keeps every
//! particle. (2) keeps the remesher's guarantees. (3) confines the exchange to ties: where the
//! particles moved so that an old cell is clearly not Delaunay any more, the Delaunay cells stay.
//!
//! Only cells at rest since the last remesh take part ([`resting_cells`], [`REST`]): the rule is
//! for particles that did not move, and a flow keeps the Delaunay cells it had before.
//!
//! Applied before the boundary slivers are peeled (a flat sliver on a top square whose upper
//! faces carry the old diagonal closes a cluster's boundary as the old cells had it) and again
//! after (where the sliver's lower faces do).

use super::floor::Floor;
use super::geometry::{centroid, circumcentre, circumradius};
use super::tet_mesh::{TetMesh, face_key, faces, is_even};
use nalgebra::Vector3;
use std::collections::{HashMap, HashSet};
use strata::mesh::Mesh;

/// A cluster of the re-split: the new tetrahedra (their ids) and the old cells over the same
/// particles.
type Cluster = (Vec<usize>, Vec<[usize; 4]>);

/// Largest motion of a vertex relative to its cell's centroid since the last remesh, over the
/// cell's circumradius, for the cell to be at rest: `max_i |Δx_i − Δx̄| ≤ REST R`. Measured on the
/// 3D column: its cells deform by at most 2.5e-4 R in the step after the first remesh, while it
/// settles, 5e-5 R in the next and 5e-6 R by step 12 (with 1e-4 the second remesh kept nothing, a
/// void appeared at the eighth and the creep came back). A flow whose cells deform by more than
/// this in a step keeps its Delaunay cells. Open: the 3D dam break (tests/tests/dam_break_3d.rs)
/// loses 2.29e-2 of its mass to the remeshes by `T = 3.2` with the reuse (1.85e-2 without; the
/// tie alone, without this gate, gave 2.3e-2 at `TIE` = 1e-3 and 2.9e-2 at 1e-4), above its
/// bound 2e-2, while its arrivals hold.
pub const REST: f64 = 1.0e-3;

/// The cells of `mesh` at rest since the last remesh ([`REST`]), given the positions of its
/// nodes then; none without them.
pub fn resting_cells(mesh: &Mesh, before: Option<&[Vector3<f64>]>) -> Vec<[usize; 4]> {
    let Some(before) = before.filter(|b| b.len() == mesh.n_nodes()) else { return Vec::new() };
    mesh.cells
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .filter(|t| {
            let x = t.map(|k| mesh.nodes[k]);
            let d = t.map(|k| mesh.nodes[k] - before[k]);
            let mean = centroid(d);
            let r = circumradius(x);
            d.iter().all(|di| (di - mean).norm() <= REST * r)
        })
        .collect()
}

/// Relative depth `(R² − |p − o|²)/R²` to which a particle may lie inside an old cell's
/// circumsphere for the cell to count as Delaunay: a tie between splits. A point at depth `δ`
/// lies within about `δ R/2` of the sphere, so `TIE` is a relative motion of `~5e-4 R` away from
/// cosphericity. Measured on the 3D column at rest: the old cells of its settled lattice (its
/// particles off the lattice by the discretisation's lateral displacements) lie up to 6e-5
/// deep, above a tolerance of round-off size (with 1e-6, 35 of 42 clusters were refused at
/// the second remesh and the voids came back), 16 times below this one. A flow that strains a
/// cell by more than about `TIE` away from a tie gets its Delaunay cells.
pub const TIE: f64 = 1.0e-3;

/// Oriented face key: the sorted vertices and the side of its tetrahedron, `+1` or `−1` (the two
/// tetrahedra of an interior face have opposite signs).
fn oriented_faces(t: [usize; 4]) -> [([usize; 3], i32); 4] {
    let f = faces(t);
    std::array::from_fn(|i| {
        let s = face_key(f[i]);
        (s, if is_even(t, [t[i], s[0], s[1], s[2]]) { 1 } else { -1 })
    })
}

/// Sorted vertices of a tetrahedron (the key both meshes share).
fn tet_key(mut t: [usize; 4]) -> [usize; 4] {
    t.sort_unstable();
    t
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// The signed boundary `face → ±1` of a set of tetrahedra; `None` if a face is on the same side
/// of two of them (overlapping tetrahedra).
fn boundary(tets: &[[usize; 4]]) -> Option<HashMap<[usize; 3], i32>> {
    let mut sum: HashMap<[usize; 3], i32> = HashMap::new();
    for &t in tets {
        for (f, s) in oriented_faces(t) {
            *sum.entry(f).or_default() += s;
        }
    }
    sum.retain(|_, s| *s != 0);
    sum.values().all(|s| s.abs() == 1).then_some(sum)
}

/// Replaces the clusters of `m` that differ from the `old` tetrahedra (over the same point indices;
/// an old tetrahedron with a vertex that is no point of `m`'s particles, `alive[v] = false`,
/// cannot come back) by their old tetrahedra where the rule of the module docs allows. Returns
/// the number of old tetrahedra put back.
pub fn reuse_old_cells(m: &mut TetMesh, old: &[[usize; 4]], alive: &[bool], floor: &Floor, radius: f64) -> usize {
    let new_ids = m.alive_ids();
    let new_keys: HashSet<[usize; 4]> = new_ids.iter().map(|&t| tet_key(m.tet(t))).collect();
    let old_keys: HashSet<[usize; 4]> = old.iter().map(|&t| tet_key(t)).collect();
    let a: Vec<usize> = new_ids.into_iter().filter(|&t| !old_keys.contains(&tet_key(m.tet(t)))).collect();
    let b: Vec<[usize; 4]> = old
        .iter()
        .copied()
        .filter(|t| !new_keys.contains(&tet_key(*t)) && t.iter().all(|&v| alive.get(v) == Some(&true)))
        .collect();
    // Faces of the new and the old mesh (to tell which faces separate clusters).
    let face_set = |tets: &mut dyn Iterator<Item = [usize; 4]>| -> HashSet<[usize; 3]> {
        tets.flat_map(|t| faces(t).map(face_key)).collect()
    };
    let new_faces = face_set(&mut m.alive_ids().into_iter().map(|t| m.tet(t)));
    let old_faces = face_set(&mut old.iter().copied());
    // Items: 0..a.len() the new-only tetrahedra, then the old-only ones.
    let tet_of = |i: usize| if i < a.len() { m.tet(a[i]) } else { b[i - a.len()] };
    let n = a.len() + b.len();
    let mut parent: Vec<usize> = (0..n).collect();
    let mut by_face: HashMap<[usize; 3], Vec<(usize, i32)>> = HashMap::new();
    for i in 0..n {
        for (f, s) in oriented_faces(tet_of(i)) {
            by_face.entry(f).or_default().push((i, s));
        }
    }
    for (f, items) in &by_face {
        for (k, &(i, si)) in items.iter().enumerate() {
            for &(j, sj) in &items[k + 1..] {
                let same_mesh = (i < a.len()) == (j < a.len());
                let other_has = if i < a.len() { old_faces.contains(f) } else { new_faces.contains(f) };
                if (same_mesh && !other_has) || (!same_mesh && si == sj) {
                    let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                    parent[ri] = rj;
                }
            }
        }
    }
    let mut clusters: HashMap<usize, Cluster> = HashMap::new();
    let mut first = vec![usize::MAX; n];
    for i in 0..n {
        let r = find(&mut parent, i);
        first[r] = first[r].min(i);
        let entry = clusters.entry(r).or_default();
        if i < a.len() { entry.0.push(a[i]) } else { entry.1.push(b[i - a.len()]) }
    }
    // In the order of their first item (the union-find's roots depend on the order the hash map
    // visits the faces, which differs between runs; the clusters change `m` in turn, so their
    // order must not).
    let mut clusters: Vec<(usize, Cluster)> = clusters.into_iter().collect();
    clusters.sort_unstable_by_key(|(r, _)| first[*r]);
    let mut reused = 0;
    for (_, (ids, olds)) in &clusters {
        if ids.is_empty() || olds.is_empty() {
            continue;
        }
        let news: Vec<[usize; 4]> = ids.iter().map(|&t| m.tet(t)).collect();
        let vertices = |tets: &[[usize; 4]]| tets.iter().flatten().copied().collect::<HashSet<usize>>();
        let same_boundary = matches!((boundary(&news), boundary(olds)), (Some(x), Some(y)) if x == y);
        if !same_boundary || vertices(&news) != vertices(olds) {
            continue;
        }
        if !olds.iter().all(|&t| floor.accepts(m.corners(t)) && circumradius(m.corners(t)) < radius) {
            continue;
        }
        // The vertex across every face of an old tetrahedron: in the cluster's old tetrahedra, or
        // in the mesh around the cluster (the cluster's new ones excepted).
        let opposite = |f: [usize; 3], t: [usize; 4]| -> Option<usize> {
            let apex = |u: [usize; 4]| u.into_iter().find(|v| !f.contains(v));
            let inside = olds.iter().find(|&&u| u != t && faces(u).iter().any(|&g| face_key(g) == f));
            match inside {
                Some(&u) => apex(u),
                None => m.across(f).iter().find(|id| !ids.contains(id)).and_then(|&id| apex(m.tet(id))),
            }
        };
        let delaunay = olds.iter().all(|&t| {
            let (Some(o), r) = (circumcentre(m.corners(t)), circumradius(m.corners(t))) else { return false };
            faces(t).into_iter().filter_map(|f| opposite(face_key(f), t)).all(|p| {
                let depth = (r * r - (m.x[p] - o).norm_squared()) / (r * r);
                depth <= TIE
            })
        });
        if !delaunay {
            continue;
        }
        ids.iter().for_each(|&t| m.remove(t));
        olds.iter().for_each(|&t| {
            m.add(t);
        });
        reused += olds.len();
    }
    reused
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remesh3d::geometry::signed_volume;
    use nalgebra::Vector3;

    type Cells = Vec<[usize; 4]>;

    /// Five cospherical points: a triangle on the equator of the unit sphere and the two poles.
    /// The two tetrahedra sharing the equator triangle and the three around the polar axis tile the
    /// same bipyramid, and both are Delaunay (a tie).
    fn bipyramid(shift: f64) -> (Vec<Vector3<f64>>, Cells, Cells) {
        let at = |k: f64| {
            Vector3::new(
                (k * 2.0 * std::f64::consts::PI / 3.0).cos(),
                (k * 2.0 * std::f64::consts::PI / 3.0).sin(),
                0.0,
            )
        };
        let x = vec![at(0.0) * (1.0 + shift), at(1.0), at(2.0), Vector3::z(), -Vector3::z()];
        let positive = |t: [usize; 4]| if signed_volume(t.map(|k| x[k])) > 0.0 { t } else { [t[1], t[0], t[2], t[3]] };
        let two = vec![positive([0, 1, 2, 3]), positive([0, 1, 2, 4])];
        let three = vec![positive([3, 4, 0, 1]), positive([3, 4, 1, 2]), positive([3, 4, 2, 0])];
        (x, two, three)
    }

    const FLOOR: Floor = Floor { quality: 0.1, dihedral: 0.0 };

    /// A tie: the old split comes back, over the same region (the volume is unchanged).
    #[test]
    fn a_tie_keeps_the_old_cells() {
        let (x, two, three) = bipyramid(0.0);
        let mut m = TetMesh::new(&x, &two);
        assert_eq!(reuse_old_cells(&mut m, &three, &[true; 5], &FLOOR, 10.0), 3);
        let mut kept: Vec<[usize; 4]> = m.alive_tets().into_iter().map(tet_key).collect();
        kept.sort_unstable();
        let mut expected: Vec<[usize; 4]> = three.iter().copied().map(tet_key).collect();
        expected.sort_unstable();
        assert_eq!(kept, expected);
        let volume = |t: &[[usize; 4]]| t.iter().map(|t| signed_volume(t.map(|k| x[k]))).sum::<f64>();
        // Round-off of the volumes of unit-sized tetrahedra.
        assert!((volume(&m.alive_tets()) - volume(&two)).abs() < 1e-14);
    }

    /// No tie (an equator point moved in by 1 %, so it lies `1 − 0.99² = 2e-2` deep in the unit
    /// sphere, the circumsphere of the old cell over the other equator points and the poles), an old cell below the floor, a particle that is gone, or an
    /// old region that differs from the new one: the new cells stay.
    #[test]
    fn the_new_cells_stay_otherwise() {
        let (x, two, three) = bipyramid(-0.01);
        let mut m = TetMesh::new(&x, &two);
        assert_eq!(reuse_old_cells(&mut m, &three, &[true; 5], &FLOOR, 10.0), 0);
        let (x, two, three) = bipyramid(0.0);
        let mut m = TetMesh::new(&x, &two);
        assert_eq!(reuse_old_cells(&mut m, &three, &[true; 5], &Floor { quality: 0.9, dihedral: 0.0 }, 10.0), 0);
        assert_eq!(reuse_old_cells(&mut m, &three, &[true; 5], &FLOOR, 0.5), 0, "alpha: R = 1");
        assert_eq!(reuse_old_cells(&mut m, &three, &[true, true, true, true, false], &FLOOR, 10.0), 0);
        let mut m = TetMesh::new(&x, &two[..1]);
        assert_eq!(reuse_old_cells(&mut m, &three, &[true; 5], &FLOOR, 10.0), 0, "the old cells cover more");
        assert_eq!(m.alive_tets(), two[..1].to_vec());
    }

    /// A rigid translation keeps every cell at rest; a particle moved by 1e-2 of the spacing
    /// takes its cells out (their circumradius is `√3/2 h`, the motion relative to the centroid
    /// `3/4 · 1e-2 h`, above `REST R`); without the earlier positions nothing is known at rest.
    #[test]
    fn cells_at_rest() {
        let mesh = strata::mesh::box_mesh([0.0; 3], [1.0; 3], [2, 2, 2]);
        let mut moved = mesh.clone();
        moved.nodes.iter_mut().for_each(|x| *x += Vector3::new(0.3, -0.2, 0.1));
        assert_eq!(resting_cells(&moved, Some(&mesh.nodes)).len(), mesh.n_cells());
        assert!(resting_cells(&moved, None).is_empty());
        moved.nodes[13].x += 0.5e-2;
        let of_13 = (0..mesh.n_cells()).filter(|&c| mesh.cell(c).contains(&13)).count();
        assert_eq!(resting_cells(&moved, Some(&mesh.nodes)).len(), mesh.n_cells() - of_13);
    }
}
