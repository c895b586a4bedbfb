//! The conforming split of a triangular prism into three tetrahedra.
//!
//! A prism joins a triangle `(a, b, c)` to its copy `(a', b', c')` (the upper nodes). Each of its
//! three quadrilateral side faces is cut by one diagonal, and the rule that picks it is global:
//! the diagonal of the side face over the edge `(p, q)` joins the lower node of the vertex of
//! smaller global index to the upper node of the other. Two prisms that share an edge `(p, q)`
//! (neighbours in a layer) therefore cut their common side face by the same diagonal, so the
//! tetrahedra conform. With the vertices sorted by index, `a < b < c`, the three diagonals are
//! `a–b'`, `a–c'`, `b–c'`, and the prism is
//!
//! `(a, b, c, c')`, `(a, b, b', c')`, `(a, a', b', c')`,
//!
//! (the staircase split; every choice of the diagonals by a vertex order is of this form). Each
//! tetrahedron is oriented positively by swapping its last two nodes where its signed volume is
//! negative. The three volumes sum to the prism's: for a translated copy, `A·s` (the triangle's
//! area `A` times the translation's component `s` along its normal).

use crate::fem::simplex::signed_measure;
use nalgebra::Vector3;

/// The three positively oriented tetrahedra of the prism between the triangle `lower` and its
/// copy `upper` (`upper[i]` the copy of `lower[i]`), by the global rule of the module on the
/// node indices of `lower`. `nodes` holds the positions of all of them.
pub fn split_prism(lower: [usize; 3], upper: [usize; 3], nodes: &[Vector3<f64>]) -> [[usize; 4]; 3] {
    let mut order = [0, 1, 2];
    order.sort_unstable_by_key(|&i| lower[i]);
    let [a, b, c] = order.map(|i| lower[i]);
    let [a1, b1, c1] = order.map(|i| upper[i]);
    let mut tets = [[a, b, c, c1], [a, b, b1, c1], [a, a1, b1, c1]];
    for tet in &mut tets {
        if signed_measure(3, tet, nodes) < 0.0 {
            tet.swap(2, 3);
        }
    }
    tets
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prism over the triangle (0,0,0), (1,0,0), (0,1,0), raised by 0.5: three positive
    /// tetrahedra of total volume `A s = 0.5 · 0.5`, for every order of the lower nodes'
    /// indices; the side faces' diagonals start at the lower node of the smaller index.
    #[test]
    fn any_index_order_gives_three_positive_tetrahedra_of_the_prism_volume() {
        let base = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)];
        for perm in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
            let mut nodes = vec![Vector3::zeros(); 6];
            for (i, &p) in perm.iter().enumerate() {
                nodes[p] = base[i];
                nodes[p + 3] = base[i] + Vector3::new(0.0, 0.0, 0.5);
            }
            let lower = perm;
            let upper = perm.map(|p| p + 3);
            let tets = split_prism(lower, upper, &nodes);
            let volumes: Vec<f64> = tets.iter().map(|t| signed_measure(3, t, &nodes)).collect();
            assert!(volumes.iter().all(|&v| v > 0.0), "{perm:?}: {volumes:?}");
            assert!((volumes.iter().sum::<f64>() - 0.25).abs() < 1e-15, "{perm:?}: {volumes:?}");
            // The diagonal of the side face over (p, q), p < q: lower p to upper q, in some tet.
            for (p, q) in [(0, 1), (0, 2), (1, 2)] {
                assert!(tets.iter().any(|t| t.contains(&p) && t.contains(&(q + 3))), "{perm:?}: {p}–{q}'");
                assert!(!tets.iter().any(|t| t.contains(&q) && t.contains(&(p + 3))), "{perm:?}: {q}–{p}'");
            }
        }
    }
}
