//! The volume of a 3D simplex mesh's cells inside a slab `x_from ≤ x ≤ x_to` perpendicular to
//! the print path, every tetrahedron clipped exactly by the slab's two planes (the 3D analogue
//! of [`strip_area`](super::strip_area)):
//!
//! `V(slab) = Σ_c |T_c ∩ {x_from ≤ x ≤ x_to}| = Σ_c (B_c(x_to) − B_c(x_from))`,
//!
//! with `B_c(a) = |T_c ∩ {x ≤ a}|` the exact volume of the tetrahedron below the plane `x = a`.
//! With the vertices `p_i` and their distances `d_i = x_i − a`, `B` depends on how many vertices
//! lie below (`d < 0`; a vertex on the plane, `d = 0`, counts as above, where it contributes
//! nothing to the piece below, so either choice gives the same volume):
//!
//! - none: `B = 0`; all four: `B = |T|`;
//! - one, `p_0`: the corner tetrahedron `p_0, q_01, q_02, q_03` cut off at the points
//!   `q_ij = p_i + t_ij (p_j − p_i)`, `t_ij = d_i / (d_i − d_j)` on the edges from `p_0`, similar
//!   in its edge ratios to `T`: `B = |T| t_01 t_02 t_03`;
//! - three, all but `p_3`: `B = |T| − |T| t_30 t_31 t_32` (the corner above cut off);
//! - two, `p_0, p_1` below and `p_2, p_3` above: the piece below is the prism with the triangles
//!   `p_0 q_02 q_03` and `p_1 q_12 q_13` (in the faces `p_0 p_2 p_3` and `p_1 p_2 p_3`) and the
//!   planar quadrilaterals `p_0 p_1 q_12 q_02` (in the face `p_0 p_1 p_2`), `p_0 p_1 q_13 q_03`
//!   (in `p_0 p_1 p_3`) and `q_02 q_03 q_13 q_12` (in the plane `x = a`); a convex polyhedron
//!   with planar faces, it is exactly the three tetrahedra
//!   `(p_0, q_02, q_03, q_13)`, `(p_0, q_02, q_13, q_12)`, `(p_0, q_12, q_13, p_1)`,
//!   `B = Σ |det| / 6` of the three.
//!
//! `|T|` is the tetrahedron's signed volume `det[p_1 − p_0, p_2 − p_0, p_3 − p_0] / 6`, so a
//! negatively oriented cell gives a negative volume, as [`strip_area`](super::strip_area) does.
//! A layer's steady cross-section is then `A = V(x_from, x_to) / (x_to − x_from)`.

use crate::mesh::Mesh;
use nalgebra::Vector3;

/// Signed volume `det[b − a, c − a, d − a] / 6`.
fn volume(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>, d: &Vector3<f64>) -> f64 {
    (b - a).dot(&(c - a).cross(&(d - a))) / 6.0
}

/// The point of the edge `p_i → p_j` on the plane: `p_i + t (p_j − p_i)`, `t = d_i / (d_i − d_j)`,
/// with its `x` set to the plane's `a` exactly.
fn crossing(p: &[Vector3<f64>; 4], d: &[f64; 4], i: usize, j: usize, a: f64) -> Vector3<f64> {
    let t = d[i] / (d[i] - d[j]);
    let mut q = p[i] + (p[j] - p[i]) * t;
    q.x = a;
    q
}

/// `B(a)`: the signed volume of the tetrahedron `p` below the plane `x = a` (module doc).
pub fn tet_volume_below(p: [Vector3<f64>; 4], a: f64) -> f64 {
    let whole = volume(&p[0], &p[1], &p[2], &p[3]);
    let d = p.map(|q| q.x - a);
    let below: Vec<usize> = (0..4).filter(|&i| d[i] < 0.0).collect();
    let above: Vec<usize> = (0..4).filter(|&i| d[i] >= 0.0).collect();
    let ratio = |i: usize, j: usize| d[i] / (d[i] - d[j]);
    match below.len() {
        0 => 0.0,
        4 => whole,
        1 => {
            let i = below[0];
            whole * above.iter().map(|&j| ratio(i, j)).product::<f64>()
        }
        3 => {
            let i = above[0];
            // A vertex on the plane (d_i = 0) leaves no corner above: the product is 0.
            whole - whole * below.iter().map(|&j| ratio(i, j)).product::<f64>()
        }
        _ => {
            let (p0, p1, p2, p3) = (below[0], below[1], above[0], above[1]);
            let q02 = crossing(&p, &d, p0, p2, a);
            let q03 = crossing(&p, &d, p0, p3, a);
            let q12 = crossing(&p, &d, p1, p2, a);
            let q13 = crossing(&p, &d, p1, p3, a);
            let (a0, a1) = (p[p0], p[p1]);
            let parts = volume(&a0, &q02, &q03, &q13).abs()
                + volume(&a0, &q02, &q13, &q12).abs()
                + volume(&a0, &q12, &q13, &a1).abs();
            whole.signum() * parts
        }
    }
}

/// Signed volume of the tetrahedron `p` inside the slab `from ≤ x ≤ to`: `B(to) − B(from)`
/// (0 for an empty slab, `to ≤ from`). A tetrahedron wholly inside gives its volume unclipped,
/// one wholly outside 0, both exactly.
pub fn tet_slab_volume(p: [Vector3<f64>; 4], from: f64, to: f64) -> f64 {
    if to <= from {
        return 0.0;
    }
    let lo = p.iter().map(|q| q.x).fold(f64::INFINITY, f64::min);
    let hi = p.iter().map(|q| q.x).fold(f64::NEG_INFINITY, f64::max);
    if hi <= from || lo >= to {
        return 0.0;
    }
    let upper = if hi <= to { volume(&p[0], &p[1], &p[2], &p[3]) } else { tet_volume_below(p, to) };
    let lower = if lo >= from { 0.0 } else { tet_volume_below(p, from) };
    upper - lower
}

/// `V(slab)` of the cells `cells` of the 3D `mesh` at its current node positions, m³. An error
/// for a 2D mesh (whose strip is [`strip_area`](super::strip_area::strip_area)).
pub fn slab_volume(mesh: &Mesh, cells: impl IntoIterator<Item = usize>, from: f64, to: f64) -> Result<f64, String> {
    if mesh.dim != 3 {
        return Err(format!(
            "the volume of a layer in an x slab is defined for 3D meshes only (this mesh is {}D)",
            mesh.dim
        ));
    }
    Ok(cells
        .into_iter()
        .map(|c| {
            let n = mesh.cell(c);
            tet_slab_volume([0, 1, 2, 3].map(|a| mesh.nodes[n[a]]), from, to)
        })
        .sum())
}

#[cfg(test)]
mod tests {
    use super::super::strip_area::triangle_strip_area;
    use super::*;
    use crate::mesh::{box_mesh, quadrilateral_mesh, rectangle_mesh};

    /// Round-off of sums of a few thousand products of O(1) numbers (f64: 1.1e-16 per
    /// operation): far below any clipping error (a crossing misplaced by 1e-12 of a cell changes
    /// a volume by about that fraction).
    const ROUND_OFF: f64 = 1e-13;

    /// The corner tetrahedron `0, e_x, e_y, e_z`, volume 1/6, positively oriented.
    fn corner() -> [Vector3<f64>; 4] {
        [Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()]
    }

    /// The corner tetrahedron cut at `x = a`: the part `x ≥ a` is the tetrahedron similar to it
    /// at `e_x` with ratio `1 − a`, `(1 − a)³ / 6`; one vertex above the plane (three below) or,
    /// read the other way, three on the plane `x = 0`.
    #[test]
    fn the_corner_tetrahedron_cut_by_one_plane_and_through_its_vertices() {
        let above = |a: f64| (1.0 - a).powi(3) / 6.0;
        for a in [0.1, 0.5, 0.93] {
            let below = tet_volume_below(corner(), a);
            assert!((below - (1.0 / 6.0 - above(a))).abs() < ROUND_OFF, "x ≤ {a}: {below}");
            let slab = tet_slab_volume(corner(), a, 2.0);
            assert!((slab - above(a)).abs() < ROUND_OFF, "x ≥ {a}: {slab}");
        }
        // Planes through vertices: x = 0 holds three of them, x = 1 the fourth.
        assert_eq!(tet_volume_below(corner(), 0.0), 0.0);
        assert_eq!(tet_volume_below(corner(), 1.0), 1.0 / 6.0);
        assert_eq!(tet_slab_volume(corner(), 0.0, 1.0), 1.0 / 6.0, "touching both planes");
        assert_eq!(tet_slab_volume(corner(), 1.0, 3.0), 0.0, "touching from outside");
        assert_eq!(tet_slab_volume(corner(), 0.5, 0.5), 0.0, "an empty slab");
        assert_eq!(tet_slab_volume(corner(), 0.7, 0.2), 0.0, "a reversed slab");
        // The reversed orientation keeps its sign.
        let mut cw = corner();
        cw.swap(2, 3);
        assert!((tet_slab_volume(cw, 0.25, 0.75) + above(0.25) - above(0.75)).abs() < ROUND_OFF);
    }

    /// A plane through two vertices: the tetrahedron `(0,0,0), (2,0,0), (1,1,0), (1,0,1)`
    /// (`|T| = 1/3`) is mirror-symmetric about `x = 1`, which holds its two last vertices: half
    /// its volume lies on either side. Cut at `x = 1/2` instead (one vertex below), the corner
    /// at the origin keeps the fractions `1/4, 1/2, 1/2` of its three edges: `|T|/16`; the slab
    /// `[1/2, 3/2]` leaves the two mirrored corners, `|T| (1 − 2/16)`.
    #[test]
    fn a_symmetric_tetrahedron_cut_through_two_vertices() {
        let t =
            [Vector3::zeros(), Vector3::new(2.0, 0.0, 0.0), Vector3::new(1.0, 1.0, 0.0), Vector3::new(1.0, 0.0, 1.0)];
        let whole = volume(&t[0], &t[1], &t[2], &t[3]);
        assert!((whole.abs() - 1.0 / 3.0).abs() < ROUND_OFF, "{whole}");
        assert!((tet_volume_below(t, 1.0) - whole / 2.0).abs() < ROUND_OFF);
        assert!((tet_volume_below(t, 0.5) - whole / 16.0).abs() < ROUND_OFF);
        assert!((tet_slab_volume(t, 0.5, 1.5) - whole * 7.0 / 8.0).abs() < ROUND_OFF);
    }

    /// A deterministic pseudo-random number in [0, 1) (a 64-bit LCG; no test depends on its
    /// quality, only on its values being irregular).
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Random tetrahedra against a closed form that shares no step with the clipping: the
    /// fraction of a simplex below `x = a` is the cumulative distribution of the linear function
    /// `x` over it, for distinct vertex values
    /// `F(a) = 1 − Σ_i (x_i − a)₊³ / Π_{j≠i} (x_i − x_j)` (the divided difference of the truncated
    /// power, the cubic B-spline's integral). The vertices' x are drawn at least 0.1 apart in
    /// [0, 1], so the sum's cancellation costs at most `1/0.1³ = 10³` in round-off: tolerance
    /// [`SPLINE_ROUND_OFF`] = 1e-10 of `|T|`. Slabs that partition the line add up to `|T|`.
    #[test]
    fn random_tetrahedra_agree_with_the_spline_closed_form() {
        const SPLINE_ROUND_OFF: f64 = 1e-10;
        let mut state = 7u64;
        let mut tested = 0;
        while tested < 200 {
            let p: [Vector3<f64>; 4] =
                [(); 4].map(|_| Vector3::new(uniform(&mut state), uniform(&mut state), uniform(&mut state)));
            let x = p.map(|q| q.x);
            let separated = (0..4).all(|i| (0..4).all(|j| i == j || (x[i] - x[j]).abs() >= 0.1));
            let whole = volume(&p[0], &p[1], &p[2], &p[3]);
            if !separated || whole.abs() < 1e-3 {
                continue;
            }
            tested += 1;
            for a in [0.05, 0.3, 0.5, 0.77, 0.95] {
                let tail: f64 = (0..4)
                    .map(|i| {
                        let num = (x[i] - a).max(0.0).powi(3);
                        num / (0..4).filter(|&j| j != i).map(|j| x[i] - x[j]).product::<f64>()
                    })
                    .sum();
                let exact = whole * (1.0 - tail);
                let b = tet_volume_below(p, a);
                assert!((b - exact).abs() < SPLINE_ROUND_OFF * whole.abs(), "x ≤ {a}: {b} vs {exact} for {p:?}");
            }
            let cuts = [-1.0, 0.13, 0.4, 0.41, 0.66, 2.0];
            let sum: f64 = cuts.windows(2).map(|w| tet_slab_volume(p, w[0], w[1])).sum();
            assert!((sum - whole).abs() < ROUND_OFF, "partition: {sum} vs {whole}");
        }
    }

    /// The extruded prism: every triangle `T` of a skewed 2D mesh extruded over `0 ≤ z ≤ H`, the
    /// prism split into three tetrahedra, gives `H ×` [`triangle_strip_area`] in every slab (the
    /// slab's planes are perpendicular to the triangle's plane), whatever the split's cases.
    #[test]
    fn an_extruded_mesh_gives_its_strip_area_times_its_height() {
        let height = 0.37;
        let mesh = quadrilateral_mesh([[0.0, 0.0], [1.0, 0.1], [0.9, 0.7], [-0.1, 0.5]], [7, 3]).expect("mesh");
        for (from, to) in [(0.013, 0.2), (0.2, 0.2001), (-0.5, 0.47), (0.47, 2.0), (0.31, 0.77)] {
            let (mut volume3, mut area2) = (0.0, 0.0);
            for c in 0..mesh.n_cells() {
                let n = mesh.cell(c);
                let b: [Vector3<f64>; 3] = [0, 1, 2].map(|a| mesh.nodes[n[a]]);
                let t: [Vector3<f64>; 3] = b.map(|q| q + Vector3::z() * height);
                area2 += triangle_strip_area(b.map(|q| [q.x, q.y]), from, to);
                for tet in [[b[0], b[1], b[2], t[0]], [b[1], b[2], t[0], t[1]], [b[2], t[0], t[1], t[2]]] {
                    let v = tet_slab_volume(tet, from, to);
                    volume3 += v * volume(&tet[0], &tet[1], &tet[2], &tet[3]).signum();
                }
            }
            assert!((volume3 - height * area2).abs() < ROUND_OFF, "[{from}, {to}]: {volume3} vs {}", height * area2);
        }
    }

    /// The box `[−0.02, 0.22] × [0, 0.02] × [0, 0.015]` of Kuhn tetrahedra gives
    /// `A = V / (x_to − x_from) = 0.02 × 0.015` on any slab inside it, through lattice planes
    /// or between them, and only the cells asked for count.
    #[test]
    fn a_box_gives_its_cross_section() {
        let (w, h) = (0.02, 0.015);
        let mesh = box_mesh([-0.02, 0.0, 0.0], [0.24, w, h], [24, 3, 2]);
        for (from, to) in [(0.05, 0.15), (0.0123, 0.1987), (-0.02, 0.22), (0.0, 0.0051), (0.04, 0.06)] {
            let a = slab_volume(&mesh, 0..mesh.n_cells(), from, to).expect("3D") / (to - from);
            assert!((a / (w * h) - 1.0).abs() < ROUND_OFF, "[{from}, {to}]: {a}");
        }
        let left: Vec<usize> = (0..mesh.n_cells())
            .filter(|&c| mesh.cell(c).iter().map(|&n| mesh.nodes[n].x).sum::<f64>() / 4.0 < 0.1)
            .collect();
        let v = slab_volume(&mesh, left, 0.05, 0.15).expect("3D");
        assert!((v / (0.05 * w * h) - 1.0).abs() < ROUND_OFF, "half the cells: {v}");
        let square = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [1, 1]);
        assert!(slab_volume(&square, 0..square.n_cells(), 0.2, 0.8).expect_err("2D").contains("3D"));
    }
}
