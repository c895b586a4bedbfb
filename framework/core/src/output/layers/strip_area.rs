//! The area of a 2D simplex mesh's cells inside a vertical strip `x_from ≤ x ≤ x_to`, every
//! triangle clipped exactly by the strip's two lines:
//!
//! `A(strip) = Σ_c |T_c ∩ {x_from ≤ x ≤ x_to}|`,
//!
//! where each intersection is the convex polygon left by clipping the triangle `T_c` against the
//! half-planes `x ≥ x_from` and `x ≤ x_to` (Sutherland–Hodgman), its area by the shoelace formula.
//! For a layer that covers the strip, `A / (x_to − x_from)` is its mean thickness over the strip,
//! whatever the positions of its nodes.

use crate::mesh::Mesh;

/// A point `(x, y)` of the plane.
type Point = [f64; 2];

/// Signed area of the polygon `poly` (counter-clockwise positive), by the shoelace formula
/// `A = ½ Σ_i (x_i y_{i+1} − x_{i+1} y_i)` (indices mod the number of vertices).
pub fn shoelace(poly: &[Point]) -> f64 {
    let n = poly.len();
    0.5 * (0..n)
        .map(|i| {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
}

/// `poly` (convex) clipped to the half-plane `s (x − c) ≥ 0` (`s = ±1`): the vertices inside, and
/// on every edge `p → q` that crosses `x = c` its crossing `p + (q − p) d_p / (d_p − d_q)`, with
/// `d = s (x − c)`. The order, hence the orientation, is kept.
fn clip(poly: &[Point], c: f64, s: f64) -> Vec<Point> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    let n = poly.len();
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (dp, dq) = (s * (p[0] - c), s * (q[0] - c));
        if dp >= 0.0 {
            out.push(p);
        }
        if (dp > 0.0 && dq < 0.0) || (dp < 0.0 && dq > 0.0) {
            let t = dp / (dp - dq);
            // On the line itself, exactly: x = c.
            out.push([c, p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

/// Signed area of the triangle `tri` inside the strip `from ≤ x ≤ to` (0 for an empty strip,
/// `to ≤ from`). A triangle wholly inside gives its shoelace area unclipped, one wholly outside 0.
pub fn triangle_strip_area(tri: [Point; 3], from: f64, to: f64) -> f64 {
    if to <= from {
        return 0.0;
    }
    let lo = tri.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let hi = tri.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    if hi <= from || lo >= to {
        return 0.0;
    }
    if lo >= from && hi <= to {
        return shoelace(&tri);
    }
    let mut poly = tri.to_vec();
    if lo < from {
        poly = clip(&poly, from, 1.0);
    }
    if hi > to {
        poly = clip(&poly, to, -1.0);
    }
    if poly.len() < 3 { 0.0 } else { shoelace(&poly) }
}

/// `A(strip)` of the cells `cells` of the 2D mesh `mesh` at its current node positions
/// (positively oriented cells give a positive area). An error for a 3D mesh: the strip of a 3D
/// layer is a slab, [`slab_volume`](super::slab_volume::slab_volume).
pub fn strip_area(mesh: &Mesh, cells: impl IntoIterator<Item = usize>, from: f64, to: f64) -> Result<f64, String> {
    if mesh.dim != 2 {
        return Err(format!(
            "the area of a layer in an x strip is defined for 2D meshes only (this mesh is {}D)",
            mesh.dim
        ));
    }
    Ok(cells
        .into_iter()
        .map(|c| {
            let n = mesh.cell(c);
            let p = |a: usize| [mesh.nodes[n[a]].x, mesh.nodes[n[a]].y];
            triangle_strip_area([p(0), p(1), p(2)], from, to)
        })
        .sum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{box_mesh, quadrilateral_mesh, rectangle_mesh};

    /// Round-off of sums of a few hundred products of O(1) numbers: far above f64's 1.1e-16 per
    /// operation, far below any clipping error (an edge crossing misplaced by 1e-12 of a cell
    /// changes an area by about that fraction).
    const ROUND_OFF: f64 = 1e-13;

    /// The triangle `(0, 0), (2, 0), (0, 2)`, area 2, counter-clockwise.
    const TRI: [Point; 3] = [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]];

    #[test]
    fn shoelace_of_a_unit_square_and_its_reverse() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(shoelace(&square), 1.0);
        let reversed: Vec<Point> = square.iter().rev().copied().collect();
        assert_eq!(shoelace(&reversed), -1.0);
    }

    #[test]
    fn a_triangle_wholly_inside_or_outside() {
        assert_eq!(triangle_strip_area(TRI, -1.0, 3.0), 2.0);
        assert_eq!(triangle_strip_area(TRI, 0.0, 2.0), 2.0, "touching both lines");
        assert_eq!(triangle_strip_area(TRI, 2.0, 5.0), 0.0, "touching from outside");
        assert_eq!(triangle_strip_area(TRI, -3.0, -1.0), 0.0);
        assert_eq!(triangle_strip_area(TRI, 1.0, 1.0), 0.0, "an empty strip");
        assert_eq!(triangle_strip_area(TRI, 1.5, 0.5), 0.0, "a reversed strip");
    }

    /// Closed forms: the part of the triangle right of `x = a` is the similar triangle with legs
    /// `2 − a`, area `(2 − a)² / 2`; the strip `[a, b]` holds `((2 − a)² − (2 − b)²) / 2`.
    #[test]
    fn a_triangle_cut_by_one_line_and_by_both() {
        let right_of = |a: f64| (2.0 - a) * (2.0 - a) / 2.0;
        for a in [0.25, 1.0, 1.9] {
            let left = triangle_strip_area(TRI, -1.0, a);
            let right = triangle_strip_area(TRI, a, 3.0);
            assert!((right - right_of(a)).abs() < ROUND_OFF, "x ≥ {a}: {right}");
            assert!((left - (2.0 - right_of(a))).abs() < ROUND_OFF, "x ≤ {a}: {left}");
        }
        for (a, b) in [(0.5, 1.5), (0.1, 0.2), (1.0, 1.999)] {
            let strip = triangle_strip_area(TRI, a, b);
            let exact = right_of(a) - right_of(b);
            assert!((strip - exact).abs() < ROUND_OFF, "[{a}, {b}]: {strip} vs {exact}");
        }
        // Clockwise input keeps its sign.
        let cw = [TRI[0], TRI[2], TRI[1]];
        assert!((triangle_strip_area(cw, 0.5, 1.5) + right_of(0.5) - right_of(1.5)).abs() < ROUND_OFF);
    }

    /// Strips that partition the line add up to the mesh's area, whatever the cuts.
    #[test]
    fn strips_partition_the_area() {
        let mesh = quadrilateral_mesh([[0.0, 0.0], [1.0, 0.1], [0.9, 0.7], [-0.1, 0.5]], [7, 3]).expect("mesh");
        let total = mesh.total_measure(&mesh.nodes);
        let cuts = [-0.5, 0.013, 0.2, 0.2001, 0.47, 0.8, 2.0];
        let sum: f64 = cuts.windows(2).map(|w| strip_area(&mesh, 0..mesh.n_cells(), w[0], w[1]).expect("2D")).sum();
        assert!((sum / total - 1.0).abs() < ROUND_OFF, "{sum} vs {total}");
    }

    /// A rectangle of height `H` gives `A / (x_to − x_from) = H` on any strip inside it, cutting
    /// its cells anywhere.
    #[test]
    fn a_rectangle_gives_its_height() {
        let height = 0.02;
        let mesh = rectangle_mesh([-0.02, 0.0], [0.24, height], [48, 4]);
        for (from, to) in [(0.05, 0.15), (0.0123, 0.1987), (-0.02, 0.22), (0.0, 0.0051)] {
            let h = strip_area(&mesh, 0..mesh.n_cells(), from, to).expect("2D") / (to - from);
            assert!((h / height - 1.0).abs() < ROUND_OFF, "[{from}, {to}]: {h}");
        }
    }

    /// A sloped layer, the trapezoid under `y = h_0 + (h_L − h_0) x / L`, gives its mean height
    /// over the strip, `h_0 + (h_L − h_0)(x_from + x_to) / (2L)`.
    #[test]
    fn a_sloped_trapezoid_gives_its_mean_height() {
        let (length, h0, hl) = (0.2, 0.022, 0.018);
        let mesh = quadrilateral_mesh([[0.0, 0.0], [length, 0.0], [length, hl], [0.0, h0]], [40, 4]).expect("mesh");
        for (from, to) in [(0.05, 0.15), (0.0377, 0.1212), (0.0, 0.2)] {
            let h = strip_area(&mesh, 0..mesh.n_cells(), from, to).expect("2D") / (to - from);
            let exact = h0 + (hl - h0) * (from + to) / (2.0 * length);
            assert!((h / exact - 1.0).abs() < ROUND_OFF, "[{from}, {to}]: {h} vs {exact}");
        }
        // Only the cells asked for count: the left half of the cells (columns are consecutive
        // pairs of triangles per row, so select by centroid).
        let left: Vec<usize> = (0..mesh.n_cells())
            .filter(|&c| mesh.cell(c).iter().map(|&n| mesh.nodes[n].x).sum::<f64>() / 3.0 < length / 2.0)
            .collect();
        let a = strip_area(&mesh, left, 0.05, 0.15).expect("2D");
        let exact = 0.05 * (h0 + (hl - h0) * 0.15 / (2.0 * length));
        assert!((a / exact - 1.0).abs() < ROUND_OFF, "{a} vs {exact}");
    }

    #[test]
    fn a_3d_mesh_is_an_error() {
        let mesh = box_mesh([0.0; 3], [1.0; 3], [1, 1, 1]);
        let err = strip_area(&mesh, 0..mesh.n_cells(), 0.2, 0.8).expect_err("3D");
        assert!(err.contains("2D"), "{err}");
    }
}
