//! The alpha shape of the particles (numerics §10): the Delaunay tetrahedra whose circumradius
//! is below `α·h`. Tetrahedra spanning a gap wider than about `2αh` (a detached particle, a
//! separating piece, a concave free surface) have a larger circumsphere and are left out; the
//! boundary of the kept ones is the new free surface.

use super::geometry::circumradius;
use nalgebra::Vector3;

/// The tetrahedra of `tets` (over the points `x`) with circumradius `R < radius` (`α·h`); a flat
/// tetrahedron (`R = ∞`) is never kept.
pub fn alpha_filter(x: &[Vector3<f64>], tets: &[[usize; 4]], radius: f64) -> Vec<[usize; 4]> {
    tets.iter().copied().filter(|t| circumradius(t.map(|k| x[k])) < radius).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The corner tetrahedron of the unit cube has `R = √3/2`: kept below a bound above it,
    /// dropped below; its flattened copy is never kept.
    #[test]
    fn circumradius_bound() {
        let x = [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z(), Vector3::new(1.0, 1.0, 0.0)];
        let t = [[0, 1, 2, 3]];
        assert_eq!(alpha_filter(&x, &t, 0.87).len(), 1);
        assert!(alpha_filter(&x, &t, 0.86).is_empty());
        assert!(alpha_filter(&x, &[[0, 1, 4, 2]], 1e9).is_empty());
    }
}
