//! Topological improvement of tetrahedra below the floor by flips, which keep every particle and
//! the boundary (Shewchuk, "Two discrete optimization algorithms for the topological improvement
//! of tetrahedral meshes", 2002; Klingner & Shewchuk 2007):
//! - **edge removal**: the `n` tetrahedra `(a, b, r_i, r_{i+1})` around an interior edge `ab`
//!   are replaced by the `2(n − 2)` tetrahedra `(r_i, r_j, r_k, b)`, `(r_i, r_k, r_j, a)` over a
//!   triangulation of the ring `r_0 … r_{n−1}`, the one that maximises the smallest score
//!   (dynamic programming over the polygon, `O(n³)`); `n = 3` is the 3-2 flip;
//! - **face removal** (2-3 flip): the two tetrahedra `(p, q, r, u)`, `(p, q, r, w)` on an
//!   interior face become the three around the edge `uw`.
//!
//! A flip is valid when every new tetrahedron is positively oriented; it is made when the
//! smallest score ([`Floor::score`]) of the new tetrahedra exceeds that of the old ones. When no
//! single flip of a tetrahedron below the floor improves it, pairs are tried: a valid flip of
//! it followed by a flip of one of the tetrahedra just made (the 4-4 flip is such a pair, and a
//! flat sliver between two lattice cubes that split their shared square differently needs one),
//! made when the tetrahedra of the pair's result beat the old ones they replace. The new ones
//! fill the same region with the same boundary faces, so a flip keeps the mesh conforming and
//! changes no volume. Every step raises the sorted vector of scores lexicographically, so the
//! improvement terminates.

use super::floor::Floor;
use super::geometry::quality;
use super::tet_mesh::{TetMesh, edges, faces, is_even};

/// Rings of more tetrahedra than this around an edge are not removed (the dynamic programme is
/// `O(n³)`, and edges of a Delaunay tetrahedralisation of evenly spaced points have 4 to 7).
const MAX_RING: usize = 10;
/// A new tetrahedron must have at least this quality: a floating-point signed volume of `O(ℓ³)`
/// terms is exact to about `1e-15 ℓ³`, so `q > 1e-9` is decided without doubt (and no flip ever
/// needs to create a worse cell than that).
const ROBUST_QUALITY: f64 = 1e-9;
/// Passes over the tetrahedra below the floor; a pass that flips nothing ends the improvement.
const MAX_PASSES: usize = 8;

/// A valid flip: the tetrahedra it removes (ids) and those it adds, the smallest score of the
/// added ones and of the removed ones.
#[derive(Debug, Clone)]
struct Flip {
    remove: Vec<usize>,
    add: Vec<[usize; 4]>,
    score: f64,
    old: f64,
}

/// The smallest score of the tetrahedra `tets`, `−∞` if one of them is not robustly positive.
fn min_score(m: &TetMesh, floor: &Floor, tets: &[[usize; 4]]) -> f64 {
    let mut s = f64::INFINITY;
    for &t in tets {
        let x = m.corners(t);
        if quality(x).is_nan() || quality(x) <= ROBUST_QUALITY {
            return f64::NEG_INFINITY;
        }
        s = s.min(floor.score(x));
    }
    s
}

fn old_score(m: &TetMesh, floor: &Floor, ids: &[usize]) -> f64 {
    ids.iter().map(|&t| floor.score(m.corners(m.tet(t)))).fold(f64::INFINITY, f64::min)
}

/// The edge removal of `ab` with the best triangulation of its ring, if the edge is interior (its
/// ring closes) and that triangulation is valid.
fn edge_removal(m: &TetMesh, floor: &Floor, a: usize, b: usize) -> Option<Flip> {
    let around = m.around_edge(a, b);
    let n = around.len();
    if !(3..=MAX_RING).contains(&n) {
        return None;
    }
    // Each tetrahedron (a, b, p, q), positively oriented, links p to q in the ring.
    let mut next = Vec::with_capacity(n);
    for &id in &around {
        let t = m.tet(id);
        let mut others = t.iter().copied().filter(|&v| v != a && v != b);
        let (p, q) = (others.next()?, others.next()?);
        next.push(if is_even(t, [a, b, p, q]) { (p, q) } else { (q, p) });
    }
    let mut ring = vec![next[0].0];
    while ring.len() < n {
        let last = *ring.last().expect("non-empty");
        let &(_, q) = next.iter().find(|e| e.0 == last)?;
        ring.push(q);
    }
    let closes = next.iter().any(|e| e == &(ring[n - 1], ring[0]));
    let distinct = {
        let mut r = ring.clone();
        r.sort_unstable();
        r.dedup();
        r.len() == n
    };
    if !closes || !distinct {
        return None;
    }
    let old = old_score(m, floor, &around);
    // best[i][k]: the best smallest score of the ring polygon r_i … r_k; split[i][k] its apex.
    let mut best = vec![vec![f64::INFINITY; n]; n];
    let mut split = vec![vec![usize::MAX; n]; n];
    let pair = |i: usize, j: usize, k: usize| [[ring[i], ring[j], ring[k], b], [ring[i], ring[k], ring[j], a]];
    for len in 2..n {
        for i in 0..n - len {
            let k = i + len;
            best[i][k] = f64::NEG_INFINITY;
            for j in i + 1..k {
                let s = best[i][j].min(best[j][k]).min(min_score(m, floor, &pair(i, j, k)));
                if s > best[i][k] {
                    best[i][k] = s;
                    split[i][k] = j;
                }
            }
        }
    }
    let score = best[0][n - 1];
    if score == f64::NEG_INFINITY {
        return None;
    }
    let mut add = Vec::with_capacity(2 * (n - 2));
    let mut stack = vec![(0, n - 1)];
    while let Some((i, k)) = stack.pop() {
        if k - i < 2 {
            continue;
        }
        let j = split[i][k];
        add.extend(pair(i, j, k));
        stack.push((i, j));
        stack.push((j, k));
    }
    Some(Flip { remove: around, add, score, old })
}

/// The 2-3 flip of face `f`, if the face is interior and the flip is valid.
fn face_removal(m: &TetMesh, floor: &Floor, f: [usize; 3]) -> Option<Flip> {
    let &[t1, t2] = m.across(f) else { return None };
    let apex = |t: usize| m.tet(t).into_iter().find(|v| !f.contains(v)).expect("a tetrahedron has an apex");
    let (u, w) = (apex(t1), apex(t2));
    let [p, q, r] = if is_even(m.tet(t1), [f[0], f[1], f[2], u]) { f } else { [f[1], f[0], f[2]] };
    let add = vec![[p, q, w, u], [q, r, w, u], [r, p, w, u]];
    let score = min_score(m, floor, &add);
    let old = old_score(m, floor, &[t1, t2]);
    (score > f64::NEG_INFINITY).then_some(Flip { remove: vec![t1, t2], add, score, old })
}

/// The valid flips of the edges and faces of tetrahedron `id`.
fn candidates(m: &TetMesh, floor: &Floor, id: usize) -> Vec<Flip> {
    let t = m.tet(id);
    let by_edge = edges(t).into_iter().filter_map(|[a, b]| edge_removal(m, floor, a, b));
    by_edge.chain(faces(t).into_iter().filter_map(|f| face_removal(m, floor, f))).collect()
}

/// Makes the flip; returns the ids of the tetrahedra added.
fn apply(m: &mut TetMesh, flip: &Flip) -> Vec<usize> {
    flip.remove.iter().for_each(|&t| m.remove(t));
    flip.add.iter().map(|&t| m.add(t)).collect()
}

/// Undoes [`apply`]: removes the tetrahedra added and revives those removed.
fn undo(m: &mut TetMesh, flip: &Flip, added: &[usize]) {
    added.iter().for_each(|&t| m.remove(t));
    flip.remove.iter().for_each(|&t| m.revive(t));
}

/// The best improving pair of flips starting at tetrahedron `id`: a valid first flip, then a flip
/// of one of the tetrahedra it added, such that the smallest score of the result exceeds that
/// of the old tetrahedra replaced. Returns the first flip and the index, among the tetrahedra the
/// first adds, of the one whose flip follows, and that second flip's result, or `None`.
fn best_pair(m: &mut TetMesh, floor: &Floor, id: usize) -> Option<(Flip, usize, Vec<[usize; 4]>)> {
    let mut best: Option<(f64, Flip, usize, Vec<[usize; 4]>)> = None;
    for first in candidates(m, floor, id) {
        let added = apply(m, &first);
        for (k, &t) in added.iter().enumerate() {
            for second in candidates(m, floor, t) {
                let original = second.remove.iter().filter(|r| !added.contains(r));
                let old = original.map(|&r| floor.score(m.corners(m.tet(r)))).fold(first.old, f64::min);
                let kept = added.iter().filter(|a| !second.remove.contains(a));
                let new = kept.map(|&a| floor.score(m.corners(m.tet(a)))).fold(second.score, f64::min);
                if new > old && best.as_ref().is_none_or(|b| new - old > b.0) {
                    best = Some((new - old, first.clone(), k, second.add.clone()));
                }
            }
        }
        undo(m, &first, &added);
    }
    best.map(|(_, first, k, add)| (first, k, add))
}

/// Improves tetrahedron `id` by the best improving single flip, else the best improving pair.
/// Returns whether it flipped.
fn improve_one(m: &mut TetMesh, floor: &Floor, id: usize) -> bool {
    let single = candidates(m, floor, id).into_iter().filter(|f| f.score > f.old);
    if let Some(flip) = single.max_by(|x, y| (x.score - x.old).total_cmp(&(y.score - y.old))) {
        apply(m, &flip);
        return true;
    }
    let Some((first, k, add)) = best_pair(m, floor, id) else { return false };
    let added = apply(m, &first);
    let second = candidates(m, floor, added[k]).into_iter().find(|f| f.add == add);
    match second {
        Some(second) => {
            apply(m, &second);
        }
        None => undo(m, &first, &added),
    }
    true
}

/// Flips the tetrahedra that the floor rejects until no flip or pair of flips improves them (at
/// most [`MAX_PASSES`] passes). Returns the number of improvements made.
pub fn improve(m: &mut TetMesh, floor: &Floor) -> usize {
    let mut flips = 0;
    for _ in 0..MAX_PASSES {
        let bad: Vec<usize> = m.alive_ids().into_iter().filter(|&t| !floor.accepts(m.corners(m.tet(t)))).collect();
        let mut made = 0;
        for id in bad {
            if m.is_alive(id) && improve_one(m, floor, id) {
                made += 1;
            }
        }
        flips += made;
        if made == 0 {
            break;
        }
    }
    flips
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remesh3d::alpha_shape::domain_filter;
    use crate::remesh3d::delaunay::delaunay;
    use crate::remesh3d::geometry::signed_volume;
    use crate::remesh3d::settings::DomainRule;
    use crate::remesh3d::tet_mesh::face_key;
    use nalgebra::Vector3;
    use std::collections::HashMap;

    /// A 5³ lattice perturbed by 1e-9 of its spacing: the alpha shape of its Delaunay
    /// tetrahedralisation has flat
    /// slivers; the flips lift most of those inside, keep the volume (the sum of O(500) volumes: 1e-12
    /// is round-off) and leave a conforming mesh (every face in one or two tetrahedra, the hull
    /// faces unchanged, every tetrahedron positive).
    #[test]
    fn flips_lift_slivers_and_keep_the_mesh() {
        let mut seed = 12345u64;
        let mut x = Vec::new();
        for k in 0..5 {
            for j in 0..5 {
                for i in 0..5 {
                    let mut p = Vector3::new(i as f64, j as f64, k as f64);
                    for a in 0..3 {
                        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                        p[a] += 1e-9 * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
                    }
                    x.push(p);
                }
            }
        }
        // The alpha shape first, as in a remesh: it drops the hull's flat tetrahedra (R = ∞).
        let all = delaunay(&x, &(0..x.len()).collect::<Vec<_>>()).unwrap();
        let tets = domain_filter(&x, &all, 1.3, DomainRule::Alpha, |_| false);
        let floor = Floor { quality: 0.1, dihedral: 5f64.to_radians() };
        // Inside: the hull's flat slivers are for the peeling (slivers.rs), no flip touches them.
        let bad = |m: &TetMesh| {
            m.alive_ids().into_iter().filter(|&t| !floor.accepts(m.corners(m.tet(t))) && !m.touches_boundary(t)).count()
        };
        let volume = |m: &TetMesh| m.alive_tets().iter().map(|t| signed_volume(m.corners(*t))).sum::<f64>();
        let hull = |m: &TetMesh| {
            let mut uses: HashMap<[usize; 3], usize> = HashMap::new();
            for t in m.alive_tets() {
                for f in faces(t) {
                    *uses.entry(face_key(f)).or_default() += 1;
                }
            }
            assert!(uses.values().all(|&n| n <= 2), "a face is in three tetrahedra");
            let mut h: Vec<[usize; 3]> = uses.into_iter().filter(|e| e.1 == 1).map(|e| e.0).collect();
            h.sort_unstable();
            h
        };
        let mut m = TetMesh::new(&x, &tets);
        let (bad0, v0, hull0) = (bad(&m), volume(&m), hull(&m));
        let flips = improve(&mut m, &floor);
        assert!(flips > 0 && bad(&m) * 4 < bad0, "{bad0} below the floor, {} after {flips} flips", bad(&m));
        assert!((volume(&m) - v0).abs() < 1e-12);
        assert_eq!(hull(&m), hull0);
        assert!(m.alive_tets().iter().all(|t| signed_volume(m.corners(*t)) > 0.0));
    }
}
