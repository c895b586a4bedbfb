//! Solid geometry of the 3D remesher: signed volumes, circumspheres, dihedral angles and the
//! shape quality of tetrahedra `(a, b, c, d)`, points `x ∈ ℝ³`.

use nalgebra::{Matrix3, Vector3};

/// Signed volume `V = (b − a)·((c − a) × (d − a)) / 6`, positive for a positively oriented
/// tetrahedron (the orientation of `strata::fem::simplex::signed_measure` and of the Delaunay
/// crate).
pub fn signed_volume(t: [Vector3<f64>; 4]) -> f64 {
    let [a, b, c, d] = t;
    (b - a).dot(&(c - a).cross(&(d - a))) / 6.0
}

/// Circumcentre `o` of the tetrahedron: the solution of `2 (x_i − a)·o' = |x_i − a|²`,
/// `i ∈ {b, c, d}`, `o = a + o'`; `None` when it is flat (the system is singular).
pub fn circumcentre(t: [Vector3<f64>; 4]) -> Option<Vector3<f64>> {
    let [a, b, c, d] = t;
    let (u, v, w) = (b - a, c - a, d - a);
    let m = Matrix3::from_rows(&[u.transpose(), v.transpose(), w.transpose()]) * 2.0;
    let rhs = Vector3::new(u.norm_squared(), v.norm_squared(), w.norm_squared());
    let o = m.try_inverse()? * rhs;
    o.iter().all(|x| x.is_finite()).then_some(a + o)
}

/// Circumradius `R = |o − a|`; `+∞` for a flat tetrahedron (its circumsphere is not bounded).
pub fn circumradius(t: [Vector3<f64>; 4]) -> f64 {
    circumcentre(t).map_or(f64::INFINITY, |o| (o - t[0]).norm())
}

/// Centroid `(a + b + c + d) / 4`.
pub fn centroid(t: [Vector3<f64>; 4]) -> Vector3<f64> {
    (t[0] + t[1] + t[2] + t[3]) / 4.0
}

/// The smallest of the six dihedral angles (radians), `θ_ij` at the edge opposite the face pair
/// `(i, j)`: `cos θ_ij = −n_i·n_j` with `n_i` the outward unit normal of the face opposite
/// vertex `i`. A sliver (four nearly coplanar points, edges all near the spacing) has a dihedral
/// angle near 0 (and one near π) although no edge is short. 0 for a degenerate tetrahedron.
pub fn min_dihedral(t: [Vector3<f64>; 4]) -> f64 {
    // Face opposite vertex i (its other vertices in ascending order), and an outward normal of it
    // (pointing away from vertex i); no normal for a degenerate face.
    let normal = |i: usize| -> Option<Vector3<f64>> {
        let [a, b, c] = [0, 1, 2].map(|k| t[if k < i { k } else { k + 1 }]);
        let n = (b - a).cross(&(c - a));
        let n = if n.dot(&(t[i] - a)) > 0.0 { -n } else { n };
        let len = n.norm();
        (len > 0.0 && len.is_finite()).then(|| n / len)
    };
    let (Some(n0), Some(n1), Some(n2), Some(n3)) = (normal(0), normal(1), normal(2), normal(3)) else { return 0.0 };
    let n = [n0, n1, n2, n3];
    // `acos` decreases, so the smallest angle is the one of the largest cosine `−n_i·n_j`: one
    // `acos` instead of six (this is the floor's test of every candidate of every flip).
    let mut largest_cosine = -1.0_f64;
    for i in 0..4 {
        for j in i + 1..4 {
            largest_cosine = largest_cosine.max(-n[i].dot(&n[j]));
        }
    }
    largest_cosine.clamp(-1.0, 1.0).acos()
}

/// Shape quality `q = V / (ℓ³/(6√2))` with `ℓ² = Σ|e|²/6` over the six edges
/// (`strata::fem::simplex::quality`, the one the engine's `min_quality` trigger uses): 1 for the
/// regular tetrahedron, 0 for a flat one (a sliver included: its volume vanishes while its edges
/// do not), negative when inverted. Since `sin θ = 6V/(ℓ_e h₁ h₂)` at every edge `e` (`h₁`, `h₂`
/// the heights of the two faces over it) and every length is at most `ℓ_max ≤ √6 ℓ`, the
/// smallest dihedral angle satisfies `sin θ_min ≥ q / (12√3)`: a quality floor is also a (weak)
/// dihedral bound.
pub fn quality(t: [Vector3<f64>; 4]) -> f64 {
    strata::fem::simplex::quality(3, &[0, 1, 2, 3], &t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn regular() -> [Vector3<f64>; 4] {
        [
            Vector3::new(1.0, 1.0, 1.0),
            Vector3::new(-1.0, 1.0, -1.0),
            Vector3::new(1.0, -1.0, -1.0),
            Vector3::new(-1.0, -1.0, 1.0),
        ]
    }

    /// The regular tetrahedron: quality 1, circumradius √3 (its vertices are at distance √3 from
    /// the origin), every dihedral angle arccos(1/3) ≈ 70.53°; swapping two vertices inverts it.
    #[test]
    fn regular_tetrahedron() {
        let t = regular();
        // Round-off of O(10) operations on O(1) numbers.
        let tol = 1e-14;
        assert!(signed_volume(t) > 0.0);
        assert!((quality(t) - 1.0).abs() < tol, "{}", quality(t));
        assert!((circumradius(t) - 3f64.sqrt()).abs() < tol);
        assert!((min_dihedral(t) - (1.0f64 / 3.0).acos()).abs() < tol);
        assert!((quality([t[1], t[0], t[2], t[3]]) + 1.0).abs() < tol);
        assert!(centroid(t).norm() < tol);
    }

    /// A sliver: the four corners of a unit square lifted by ±ε alternately. Its edges are all
    /// of order 1 and its smallest dihedral angle, quality and volume are of order ε; the
    /// quality bound `sin θ_min ≥ q/(12√3)` holds.
    #[test]
    fn sliver_has_small_angle_and_quality() {
        let e = 1e-3;
        let t = [
            Vector3::new(0.0, 0.0, e),
            Vector3::new(1.0, 0.0, -e),
            Vector3::new(1.0, 1.0, e),
            Vector3::new(0.0, 1.0, -e),
        ];
        let t = if signed_volume(t) < 0.0 { [t[1], t[0], t[2], t[3]] } else { t };
        let (q, theta) = (quality(t), min_dihedral(t));
        assert!(q > 0.0 && q < 10.0 * e, "q = {q}");
        assert!(theta < 10.0 * e, "θ = {theta}");
        assert!(theta.sin() >= q / (12.0 * 3f64.sqrt()));
        // A flat one: all four corners in the plane.
        let flat = t.map(|x| Vector3::new(x.x, x.y, 0.0));
        assert_eq!(circumradius(flat), f64::INFINITY);
        assert_eq!(min_dihedral(flat), 0.0);
    }

    /// The circumcentre is equidistant from the four vertices.
    #[test]
    fn circumcentre_is_equidistant() {
        let t = [
            Vector3::new(0.1, 0.0, 0.2),
            Vector3::new(1.2, 0.1, 0.0),
            Vector3::new(0.3, 0.9, 0.1),
            Vector3::new(0.2, 0.3, 1.1),
        ];
        let o = circumcentre(t).unwrap();
        let r = circumradius(t);
        for p in t {
            // Round-off of a 3×3 solve on O(1) numbers.
            assert!(((p - o).norm() - r).abs() < 1e-14);
        }
    }
}
