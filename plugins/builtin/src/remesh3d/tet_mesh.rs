//! A tetrahedral mesh under modification (flips, removals): the tetrahedra with an alive flag,
//! the tetrahedra of every face and of every vertex, so that the neighbours of a face and the
//! ring of tetrahedra around an edge are found without a search.

use nalgebra::Vector3;
use std::collections::HashMap;

/// The four faces of a tetrahedron `[t0, t1, t2, t3]`, face `i` opposite vertex `i`.
pub fn faces(t: [usize; 4]) -> [[usize; 3]; 4] {
    [[t[1], t[2], t[3]], [t[0], t[2], t[3]], [t[0], t[1], t[3]], [t[0], t[1], t[2]]]
}

/// The six edges of a tetrahedron.
pub fn edges(t: [usize; 4]) -> [[usize; 2]; 6] {
    [[t[0], t[1]], [t[0], t[2]], [t[0], t[3]], [t[1], t[2]], [t[1], t[3]], [t[2], t[3]]]
}

/// A face as a key: its vertices sorted.
pub fn face_key(mut f: [usize; 3]) -> [usize; 3] {
    f.sort_unstable();
    f
}

/// Whether `[p, q, r, s]` (a permutation of the vertices of the positively oriented `t`) is an
/// even permutation of `t`, i.e. positively oriented too.
pub fn is_even(t: [usize; 4], order: [usize; 4]) -> bool {
    let pos = order.map(|v| t.iter().position(|&w| w == v).expect("a vertex of the tetrahedron"));
    let inversions = (0..4).flat_map(|i| (i + 1..4).map(move |j| (i, j))).filter(|&(i, j)| pos[i] > pos[j]).count();
    inversions % 2 == 0
}

/// Tetrahedra (positively oriented vertex quadruples) over fixed points, with incidences.
#[derive(Debug, Clone)]
pub struct TetMesh<'a> {
    /// The points the vertex indices refer to.
    pub x: &'a [Vector3<f64>],
    tets: Vec<[usize; 4]>,
    alive: Vec<bool>,
    /// Per face key, the alive tetrahedra having it (one on the boundary, two inside).
    face_tets: HashMap<[usize; 3], Vec<usize>>,
    /// Per vertex, the tetrahedra that have or had it (dead ones are skipped on reading).
    vertex_tets: Vec<Vec<usize>>,
}

impl<'a> TetMesh<'a> {
    /// The mesh of the tetrahedra `tets` over the points `x`.
    pub fn new(x: &'a [Vector3<f64>], tets: &[[usize; 4]]) -> Self {
        let mut m = Self {
            x,
            tets: Vec::with_capacity(tets.len()),
            alive: Vec::with_capacity(tets.len()),
            face_tets: HashMap::with_capacity(2 * tets.len()),
            vertex_tets: vec![Vec::new(); x.len()],
        };
        tets.iter().for_each(|&t| {
            m.add(t);
        });
        m
    }

    /// The positions of the vertices of `t`.
    pub fn corners(&self, t: [usize; 4]) -> [Vector3<f64>; 4] {
        t.map(|k| self.x[k])
    }

    /// The vertices of tetrahedron `id` (alive or not).
    pub fn tet(&self, id: usize) -> [usize; 4] {
        self.tets[id]
    }

    /// Whether tetrahedron `id` is still part of the mesh.
    pub fn is_alive(&self, id: usize) -> bool {
        self.alive[id]
    }

    /// The ids of the alive tetrahedra, in id order.
    pub fn alive_ids(&self) -> Vec<usize> {
        (0..self.tets.len()).filter(|&t| self.alive[t]).collect()
    }

    /// The alive tetrahedra, in id order.
    pub fn alive_tets(&self) -> Vec<[usize; 4]> {
        self.alive_ids().into_iter().map(|t| self.tets[t]).collect()
    }

    /// Adds a tetrahedron; returns its id.
    pub fn add(&mut self, t: [usize; 4]) -> usize {
        let id = self.tets.len();
        self.tets.push(t);
        self.alive.push(true);
        for f in faces(t) {
            self.face_tets.entry(face_key(f)).or_default().push(id);
        }
        t.iter().for_each(|&v| self.vertex_tets[v].push(id));
        id
    }

    /// Removes tetrahedron `id` from the mesh.
    pub fn remove(&mut self, id: usize) {
        if !std::mem::replace(&mut self.alive[id], false) {
            return;
        }
        for f in faces(self.tets[id]) {
            let key = face_key(f);
            if let Some(list) = self.face_tets.get_mut(&key) {
                list.retain(|&t| t != id);
                if list.is_empty() {
                    self.face_tets.remove(&key);
                }
            }
        }
    }

    /// Puts the removed tetrahedron `id` back (undoing [`TetMesh::remove`]).
    pub fn revive(&mut self, id: usize) {
        if std::mem::replace(&mut self.alive[id], true) {
            return;
        }
        for f in faces(self.tets[id]) {
            self.face_tets.entry(face_key(f)).or_default().push(id);
        }
    }

    /// The alive tetrahedra having the face (in any vertex order).
    pub fn across(&self, f: [usize; 3]) -> &[usize] {
        self.face_tets.get(&face_key(f)).map_or(&[], Vec::as_slice)
    }

    /// Whether the face is on the boundary (a face of exactly one alive tetrahedron).
    pub fn is_boundary_face(&self, f: [usize; 3]) -> bool {
        self.across(f).len() == 1
    }

    /// Whether tetrahedron `id` has a face on the boundary.
    pub fn touches_boundary(&self, id: usize) -> bool {
        faces(self.tets[id]).into_iter().any(|f| self.is_boundary_face(f))
    }

    /// Per point of `x`, whether it is a vertex of a boundary face.
    pub fn boundary_vertices(&self) -> Vec<bool> {
        let mut on = vec![false; self.x.len()];
        self.face_tets.iter().filter(|(_, t)| t.len() == 1).for_each(|(f, _)| f.iter().for_each(|&v| on[v] = true));
        on
    }

    /// The alive tetrahedra having both vertices `a` and `b`.
    pub fn around_edge(&self, a: usize, b: usize) -> Vec<usize> {
        let mut ids: Vec<usize> =
            self.vertex_tets[a].iter().copied().filter(|&t| self.alive[t] && self.tets[t].contains(&b)).collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two tetrahedra sharing a face: that face is inside, the six others on the boundary;
    /// removing one puts the shared face on the boundary.
    #[test]
    fn incidences() {
        let x = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, 0.0, -1.0),
        ];
        let mut m = TetMesh::new(&x, &[[0, 1, 2, 3], [0, 2, 1, 4]]);
        assert_eq!(m.across([2, 1, 0]).len(), 2);
        assert!(!m.is_boundary_face([0, 1, 2]) && m.is_boundary_face([0, 1, 3]));
        assert_eq!(m.around_edge(0, 1), vec![0, 1]);
        m.remove(1);
        assert!(m.is_boundary_face([0, 1, 2]));
        assert_eq!(m.alive_tets(), vec![[0, 1, 2, 3]]);
        m.revive(1);
        assert_eq!(m.across([0, 1, 2]).len(), 2);
        assert!(is_even([0, 1, 2, 3], [1, 0, 3, 2]) && !is_even([0, 1, 2, 3], [1, 0, 2, 3]));
    }
}
