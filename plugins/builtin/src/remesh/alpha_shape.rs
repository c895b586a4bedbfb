//! The alpha shape of a particle cloud (numerics §10): the Delaunay triangles whose circumradius
//! is below `α·h`, and the boundary edges between kept and dropped (or outer) triangles.

use super::geometry::{circumradius, signed_area};
use super::triangulate::spade_point;
use nalgebra::Vector2;
use spade::{DelaunayTriangulation, Triangulation};

/// The kept Delaunay triangles (indices into the point list, counter-clockwise) and the boundary
/// edges of their union, directed with the domain on their left (outward normal to the right).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AlphaShape {
    /// Triangles `[a, b, c]`, counter-clockwise.
    pub triangles: Vec<[usize; 3]>,
    /// Boundary edges `[p, q]`: edges of exactly one kept triangle, in that triangle's
    /// counter-clockwise order.
    pub boundary: Vec<[usize; 2]>,
}

impl AlphaShape {
    /// Area of the shape, `Σ A_t` over the kept triangles.
    pub fn area(&self, points: &[Vector2<f64>]) -> f64 {
        self.triangles.iter().map(|t| signed_area(points[t[0]], points[t[1]], points[t[2]])).sum()
    }
}

/// The alpha shape of `points` with circumradius bound `radius = α·h`: the Delaunay triangulation
/// of the points, keeping the triangles with `R < radius` (`R = abc / 4A`). Coincident points are
/// triangulated once, as the first of them. Errors if a point cannot be triangulated (not finite)
/// or no triangle is kept (all points collinear, or `α·h` below every circumradius).
pub fn alpha_shape(points: &[Vector2<f64>], radius: f64) -> Result<AlphaShape, String> {
    let (dt, owner) = delaunay(points)?;
    let mut kept = vec![false; dt.num_all_faces()];
    let mut shape = AlphaShape::default();
    for face in dt.inner_faces() {
        let [a, b, c] = face.vertices().map(|v| owner[v.fix().index()]);
        if circumradius(points[a], points[b], points[c]) < radius {
            kept[face.fix().index()] = true;
            shape.triangles.push([a, b, c]);
        }
    }
    if shape.triangles.is_empty() {
        return Err(format!(
            "the alpha shape of the {} particles is empty: no Delaunay triangle has a circumradius below alpha·spacing \
             = {radius:e} m (spacing too small for the particle distance, or the particles are collinear)",
            points.len()
        ));
    }
    for face in dt.inner_faces().filter(|f| kept[f.fix().index()]) {
        for edge in face.adjacent_edges() {
            let other = edge.rev().face();
            if other.is_outer() || !kept[other.fix().index()] {
                shape.boundary.push([owner[edge.from().fix().index()], owner[edge.to().fix().index()]]);
            }
        }
    }
    Ok(shape)
}

/// The Delaunay triangulation of the points and the point of every vertex handle: bulk loaded
/// (spade's stable variant keeps the order) unless points coincide, then inserted one by one with
/// each position triangulated once, as its first point.
fn delaunay(points: &[Vector2<f64>]) -> Result<(DelaunayTriangulation<spade::Point2<f64>>, Vec<usize>), String> {
    let error = |i: usize, e: spade::InsertionError| {
        format!("particle {i} at ({}, {}) cannot be triangulated: {e}", points[i].x, points[i].y)
    };
    if let Ok(dt) = DelaunayTriangulation::bulk_load_stable(points.iter().map(|&x| spade_point(x)).collect())
        && dt.num_vertices() == points.len()
    {
        return Ok((dt, (0..points.len()).collect()));
    }
    let mut dt = DelaunayTriangulation::new();
    let mut owner = Vec::with_capacity(points.len());
    for (i, &x) in points.iter().enumerate() {
        let handle = dt.insert(spade_point(x)).map_err(|e| error(i, e))?;
        if handle.index() == owner.len() {
            owner.push(i);
        }
    }
    Ok((dt, owner))
}
