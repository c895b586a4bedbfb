//! The Delaunay tetrahedralisation of the particles (`axiolid-tetrahedralize`, MPL-2.0): exact
//! `orient3d`/`insphere` with a symbolic perturbation for ties (the cospherical points of a
//! lattice), so every tetrahedron is positively oriented and the result does not depend on the
//! insertion order.

use axiolid_core::Point3;
use axiolid_tetrahedralize::{Delaunay3, Delaunay3Error, MIN_COORDINATE};
use nalgebra::Vector3;

/// Coordinates of magnitude below the crate's smallest accepted one (`2⁻¹⁰⁰ ≈ 7.9e-31`, where
/// its exact predicates would leave binary64's normal range) are triangulated as 0: a particle
/// moves by at most `7.9e-31 m` for the predicates, far below any length a scene resolves. Every
/// kept cell is checked at the true positions afterwards (a cell that the snap flattened has
/// `q ≤ 0`, below any quality floor: `quality.rs`).
fn snapped(x: &Vector3<f64>) -> Point3 {
    let s = |v: f64| if v.abs() < MIN_COORDINATE { 0.0 } else { v };
    Point3::new(s(x.x), s(x.y), s(x.z))
}

/// The Delaunay tetrahedra of `points[k]` for `k` in `index` (four indices into `index` each,
/// positively oriented). A point that exactly repeats an earlier one is in no tetrahedron.
/// Errors name the point (non-finite or out of range) or say that the points span no volume.
pub fn delaunay(points: &[Vector3<f64>], index: &[usize]) -> Result<Vec<[usize; 4]>, String> {
    let cloud: Vec<Point3> = index.iter().map(|&k| snapped(&points[k])).collect();
    let dt = Delaunay3::from_points(&cloud).map_err(|e| match e {
        Delaunay3Error::NotFullDimensional { dimension } => format!(
            "the {} particles span no volume (affine dimension {}): nothing to tetrahedralise",
            index.len(),
            dimension.map_or("none".to_string(), |d| d.to_string())
        ),
        Delaunay3Error::NonFinite { index: i } | Delaunay3Error::OutOfRange { index: i } => {
            let x = points[index[i]];
            format!("particle {} at ({}, {}, {}) cannot be tetrahedralised: {e}", index[i], x.x, x.y, x.z)
        }
        other => format!("the tetrahedralisation failed: {other}"),
    })?;
    Ok(dt.tetrahedra().tetrahedra)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remesh3d::geometry::signed_volume;

    /// The 27 nodes of two-by-two-by-two unit cubes (cospherical in every cube): the
    /// tetrahedra fill the volume 8 exactly (every lattice tetrahedron has a volume that is a
    /// multiple of 1/6, so the sum is exact in floating point) and are all positively oriented.
    #[test]
    fn lattice_is_filled() {
        let mut points = Vec::new();
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    points.push(Vector3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        let index: Vec<usize> = (0..points.len()).collect();
        let tets = delaunay(&points, &index).unwrap();
        let volumes: Vec<f64> = tets.iter().map(|t| signed_volume(t.map(|k| points[k]))).collect();
        assert!(volumes.iter().all(|&v| v > 0.0));
        assert!((volumes.iter().sum::<f64>() - 8.0).abs() < 1e-13);
    }

    /// Coplanar particles span no volume: the error says so.
    #[test]
    fn coplanar_is_refused() {
        let points: Vec<Vector3<f64>> = (0..9).map(|i| Vector3::new((i % 3) as f64, (i / 3) as f64, 0.0)).collect();
        let e = delaunay(&points, &(0..9).collect::<Vec<_>>()).unwrap_err();
        assert!(e.contains("span no volume (affine dimension 2)"), "{e}");
    }
}
