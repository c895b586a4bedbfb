//! The cut of a tetrahedral mesh by a plane: the cross-sections of printed layers (the seed
//! paper's Fig. 12–14, Reinold, Daadouch & Meschke 2024 §4.2).
//!
//! The plane is `n·(x − o) = 0` with the in-plane axes `e_u` (across, e.g. the layer's width) and
//! `e_v` (up, e.g. its height): a point `x` of the plane has the coordinates
//! `(u, v) = (e_u·(x − o), e_v·(x − o))`, and `(e_u, e_v, n)` is right-handed. A tetrahedron
//! whose vertices have signed distances `d_i = n·(x_i − o)` of both signs cuts the plane in a
//! convex triangle or quadrilateral whose corners are the points `x_a + d_a/(d_a − d_b)(x_b − x_a)`
//! of its edges with `d_a`, `d_b` of opposite signs. A vertex on the plane (`d = 0`) counts as on
//! the positive side, on the plane and off it at once for every cell that has it, so a face lying
//! in the plane belongs to the cut of the one tetrahedron below it, and the cuts of the cells
//! tile the section without overlap: the section's area is the sum of theirs.
//!
//! The **outline** of a region (a set of cells, e.g. one layer's body) is the cut of its
//! boundary faces (faces of exactly one of its cells): one segment per crossing boundary
//! triangle, by the same rule. Its segments close into the region's section outlines.

use super::Mesh;
use nalgebra::{Vector2, Vector3};
use std::collections::HashMap;

/// A cutting plane with its in-plane axes (unit vectors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlicePlane {
    /// A point of the plane, m.
    pub origin: Vector3<f64>,
    /// Unit normal `n`.
    pub normal: Vector3<f64>,
    /// In-plane axis `e_u = e_v × n` (across).
    pub across: Vector3<f64>,
    /// In-plane axis `e_v`: `up` of [`SlicePlane::new`] projected onto the plane.
    pub up: Vector3<f64>,
}

impl SlicePlane {
    /// The plane through `origin` with normal `normal` (any length) whose `v` axis is `up`
    /// projected onto it. Errors when the normal is zero or `up` is (nearly) along it.
    pub fn new(origin: Vector3<f64>, normal: Vector3<f64>, up: Vector3<f64>) -> Result<Self, String> {
        let n = normal.try_normalize(0.0).ok_or(format!("slice plane: the normal {normal:?} has no direction"))?;
        let v = up - n * n.dot(&up);
        // 1e-6 of |up|: `up` within 0.06° of the normal gives no usable in-plane direction.
        let v = v.try_normalize(1e-6 * up.norm()).ok_or(format!(
            "slice plane: the up direction {up:?} is along the normal {normal:?}; it must have a component in the plane"
        ))?;
        Ok(Self { origin, normal: n, across: v.cross(&n), up: v })
    }

    /// Signed distance `n·(x − o)`, m.
    pub fn distance(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(&(x - self.origin))
    }

    /// In-plane coordinates `(u, v)` of `x` (projected onto the plane), m.
    pub fn coordinates(&self, x: &Vector3<f64>) -> Vector2<f64> {
        let r = x - self.origin;
        Vector2::new(self.across.dot(&r), self.up.dot(&r))
    }
}

/// The cut of a region of a mesh by a plane, in the plane's coordinates (m).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlaneCut {
    /// Per cut cell: the cell and the corners of its convex cut polygon, counter-clockwise in
    /// `(u, v)`.
    pub polygons: Vec<(usize, Vec<Vector2<f64>>)>,
    /// The cut of the region's boundary faces: segments of the section's outline.
    pub outline: Vec<[Vector2<f64>; 2]>,
}

impl PlaneCut {
    /// Area of the section, `Σ` of the polygons' areas, m².
    pub fn area(&self) -> f64 {
        self.polygons.iter().map(|(_, p)| polygon_area(p)).sum()
    }

    /// `[u_min, u_max]` and `[v_min, v_max]` of the section (`None` when it is empty), m.
    pub fn extent(&self) -> Option<([f64; 2], [f64; 2])> {
        let mut points = self.polygons.iter().flat_map(|(_, p)| p.iter());
        let first = points.next()?;
        let init = ([first.x, first.x], [first.y, first.y]);
        Some(points.fold(init, |(u, v), p| ([u[0].min(p.x), u[1].max(p.x)], [v[0].min(p.y), v[1].max(p.y)])))
    }

    /// Total length of the outline, m.
    pub fn outline_length(&self) -> f64 {
        self.outline.iter().map(|[a, b]| (b - a).norm()).sum()
    }
}

/// Area of a simple polygon (shoelace formula, counter-clockwise positive), m².
fn polygon_area(p: &[Vector2<f64>]) -> f64 {
    let n = p.len();
    0.5 * (0..n).map(|i| p[i].perp(&p[(i + 1) % n])).sum::<f64>()
}

/// The points where the plane crosses the edges of a simplex with vertices `x` and signed
/// distances `d` (the module's rule: `d ≥ 0` is the positive side).
fn crossings(x: &[Vector3<f64>], d: &[f64]) -> Vec<Vector3<f64>> {
    let mut points = Vec::new();
    for a in 0..x.len() {
        for b in a + 1..x.len() {
            if (d[a] >= 0.0) != (d[b] >= 0.0) {
                let t = d[a] / (d[a] - d[b]);
                points.push(x[a] + (x[b] - x[a]) * t);
            }
        }
    }
    points
}

/// The cut by `plane` of the cells `c` of the 3D `mesh` for which `in_region(c)` holds.
pub fn slice(mesh: &Mesh, plane: &SlicePlane, in_region: impl Fn(usize) -> bool) -> Result<PlaneCut, String> {
    if mesh.dim != 3 {
        return Err(format!("slice: a plane cuts 3D meshes; this mesh is {}D", mesh.dim));
    }
    let d: Vec<f64> = mesh.nodes.iter().map(|x| plane.distance(x)).collect();
    let mut cut = PlaneCut::default();
    let mut faces: HashMap<[usize; 3], usize> = HashMap::new();
    for c in (0..mesh.n_cells()).filter(|&c| in_region(c)) {
        let t = mesh.cell(c);
        for skip in 0..4 {
            let mut f = [0; 3];
            let mut k = 0;
            for (i, &n) in t.iter().enumerate() {
                if i != skip {
                    f[k] = n;
                    k += 1;
                }
            }
            f.sort_unstable();
            *faces.entry(f).or_insert(0) += 1;
        }
        let x: Vec<Vector3<f64>> = t.iter().map(|&n| mesh.nodes[n]).collect();
        let dt: Vec<f64> = t.iter().map(|&n| d[n]).collect();
        let mut points = crossings(&x, &dt);
        // A cell touching the plane at a vertex or an edge from below gives repeated corners
        // (exactly: `t = 0` on every edge from that vertex) and no area.
        points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)).then(a.z.total_cmp(&b.z)));
        points.dedup();
        if points.len() < 3 {
            continue;
        }
        let mut p: Vec<Vector2<f64>> = points.iter().map(|x| plane.coordinates(x)).collect();
        let centre = p.iter().sum::<Vector2<f64>>() / p.len() as f64;
        p.sort_by(|a, b| (a.y - centre.y).atan2(a.x - centre.x).total_cmp(&(b.y - centre.y).atan2(b.x - centre.x)));
        cut.polygons.push((c, p));
    }
    let mut boundary: Vec<[usize; 3]> = faces.into_iter().filter(|&(_, n)| n == 1).map(|(f, _)| f).collect();
    boundary.sort_unstable();
    for f in boundary {
        let x = f.map(|n| mesh.nodes[n]);
        let points = crossings(&x, &f.map(|n| d[n]));
        if let [a, b] = points[..]
            && a != b
        {
            cut.outline.push([plane.coordinates(&a), plane.coordinates(&b)]);
        }
    }
    Ok(cut)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{box_mesh, cylinder_mesh};

    fn x_plane(x: f64) -> SlicePlane {
        SlicePlane::new(Vector3::new(x, 0.0, 0.0), Vector3::x(), Vector3::z()).unwrap()
    }

    /// The box `[0, 1] × [0, 2] × [0, 3]` cut across `x` between lattice planes and through one:
    /// its section is the `2 × 3` rectangle (area 6, outline 10, extents 2 and 3), to round-off
    /// (1e-12: sums of a hundred products of unit-size numbers), whether or not nodes lie on
    /// the plane; the axes are right-handed, `u` along `y` for `n = x`, `v = z`.
    #[test]
    fn box_sections_are_rectangles() {
        let mesh = box_mesh([0.0; 3], [1.0, 2.0, 3.0], [4, 3, 5]);
        for x in [0.37, 0.5] {
            let cut = slice(&mesh, &x_plane(x), |_| true).unwrap();
            assert!((cut.area() - 6.0).abs() < 1e-12, "x = {x}: area {}", cut.area());
            assert!((cut.outline_length() - 10.0).abs() < 1e-12, "x = {x}: outline {}", cut.outline_length());
            let (u, v) = cut.extent().unwrap();
            assert!(u[0].abs() < 1e-12 && (u[1] - 2.0).abs() < 1e-12, "{u:?}");
            assert!(v[0].abs() < 1e-12 && (v[1] - 3.0).abs() < 1e-12, "{v:?}");
            assert!(cut.polygons.iter().all(|(_, p)| polygon_area(p) > 0.0), "counter-clockwise polygons");
        }
        assert!(slice(&mesh, &x_plane(1.5), |_| true).unwrap().extent().is_none(), "a plane off the mesh");
    }

    /// The unit cube cut through its centre normal to `(1, 1, 1)`: the regular hexagon of side
    /// `√2/2`, area `3√3/4` and perimeter `3√2`, whatever the lattice.
    #[test]
    fn oblique_section_of_a_cube_is_the_hexagon() {
        let mesh = box_mesh([0.0; 3], [1.0; 3], [3, 4, 5]);
        let plane = SlicePlane::new(Vector3::repeat(0.5), Vector3::repeat(1.0), Vector3::z()).unwrap();
        let cut = slice(&mesh, &plane, |_| true).unwrap();
        assert!((cut.area() - 0.75 * 3f64.sqrt()).abs() < 1e-12, "area {}", cut.area());
        assert!((cut.outline_length() - 3.0 * 2f64.sqrt()).abs() < 1e-12, "outline {}", cut.outline_length());
    }

    /// A region: the cells of one block only. The cylinder mesh cut across its axis between two
    /// layers of nodes has the section of its polygonal cross-section, whose area is the mesh's
    /// volume over its height (the mesh is a prism of that polygon; to round-off).
    #[test]
    fn cylinder_section_is_its_polygon_and_regions_select_cells() {
        let mesh = cylinder_mesh([0.0; 3], 0.05, 0.1, [3, 6]).unwrap();
        let plane = SlicePlane::new(Vector3::new(0.0, 0.0, 0.031), Vector3::z(), Vector3::y()).unwrap();
        let cut = slice(&mesh, &plane, |_| true).unwrap();
        let polygon = mesh.total_measure(&mesh.nodes) / 0.1;
        assert!((cut.area() - polygon).abs() < 1e-12 * polygon.max(1.0), "area {} vs {polygon}", cut.area());
        let none = slice(&mesh, &plane, |_| false).unwrap();
        assert!(none.polygons.is_empty() && none.outline.is_empty());
    }

    /// Errors: a 2D mesh, a zero normal, `up` along the normal.
    #[test]
    fn bad_planes_and_meshes_are_refused() {
        let square = crate::mesh::rectangle_mesh([0.0, 0.0], [1.0, 1.0], [1, 1]);
        assert!(slice(&square, &x_plane(0.5), |_| true).unwrap_err().contains("2D"));
        assert!(SlicePlane::new(Vector3::zeros(), Vector3::zeros(), Vector3::z()).is_err());
        assert!(SlicePlane::new(Vector3::zeros(), Vector3::z(), Vector3::z() * 2.0).unwrap_err().contains("along"));
    }
}
