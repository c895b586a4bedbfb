//! A tetrahedral mesh of a circular cylinder standing on a plane `z = z0`.
//!
//! The disc of radius `R` is meshed by `n` concentric rings: ring `k` (`1 ≤ k ≤ n`) has `6k`
//! nodes at radius `r_k = k R / n`, at the angles `2π j / (6k)`, around one node at the centre;
//! between rings `k − 1` and `k` the `6(k − 1) + 6k` triangles join the two rings in the order of
//! their angles (the hexagonal disc mesh: `6n²` nearly equilateral triangles, edges about
//! `R/n`). Its boundary is the inscribed polygon of `6n` sides, whose area
//! `3 n R² sin(2π/(6n)) = πR² (1 − π²/(54 n²) + O(n⁻⁴))` converges to `πR²` at second order.
//! The disc is extruded in `m` layers of height `H/m`, and every prism cut into three
//! tetrahedra by the global rule that the diagonal of a side face joins the lower node of its
//! smaller-index vertex to the upper node of the other (conforming between prisms).
//!
//! Facet sets: `bottom` (`z = z0`), `top` (`z = z0 + H`), `side` (`r = R`); one block `domain`.
//!
//! **Half cylinder** (the half model of a print cut by a symmetry plane through the nozzle axis):
//! the triangles of the disc with every node at `y ≥ y0` (`y0` the centre's y). The rings have
//! nodes at the angles 0 and π and the triangles between two rings span the angles between
//! consecutive nodes, so no triangle straddles the line `y = y0`: the half disc is exactly half of
//! the polygon, of area `(3/2) n R² sin(2π/(6n))`, and the extra facet set `symmetry` is the
//! rectangle `y = y0` (outward normal `−y`).

use super::Mesh;
use super::structured::finish;
use nalgebra::Vector3;

/// The cylinder of `radius` and `height` whose bottom face is centred on `centre`, with
/// `[rings, layers]` divisions (module doc). Errors on a non-positive or non-finite size or
/// centre, or a zero division.
pub fn cylinder_mesh(centre: [f64; 3], radius: f64, height: f64, divisions: [usize; 2]) -> Result<Mesh, String> {
    cylinder(centre, radius, height, divisions, false)
}

/// The half `y ≥ centre[1]` of [`cylinder_mesh`] (module doc), with the facet set `symmetry`.
pub fn half_cylinder_mesh(centre: [f64; 3], radius: f64, height: f64, divisions: [usize; 2]) -> Result<Mesh, String> {
    cylinder(centre, radius, height, divisions, true)
}

fn cylinder(centre: [f64; 3], radius: f64, height: f64, divisions: [usize; 2], half: bool) -> Result<Mesh, String> {
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(format!("radius = {radius}: must be > 0 and finite (m)"));
    }
    if !(height > 0.0 && height.is_finite()) {
        return Err(format!("height = {height}: must be > 0 and finite (m)"));
    }
    if centre.iter().any(|x| !x.is_finite()) {
        return Err(format!("centre = {centre:?}: every coordinate must be finite (m)"));
    }
    let [rings, layers] = divisions;
    if rings == 0 || layers == 0 {
        return Err(format!("divisions = {divisions:?}: rings and layers must each be >= 1"));
    }
    let (disc, triangles) = if half { upper_half(radius, disc(radius, rings)) } else { disc(radius, rings) };
    let per_layer = disc.len();
    let mut nodes = Vec::with_capacity(per_layer * (layers + 1));
    for l in 0..=layers {
        let z = centre[2] + height * l as f64 / layers as f64;
        nodes.extend(disc.iter().map(|p| Vector3::new(centre[0] + p[0], centre[1] + p[1], z)));
    }
    let mut cells = Vec::with_capacity(12 * triangles.len() * layers);
    for l in 0..layers {
        let (lower, upper) = (l * per_layer, (l + 1) * per_layer);
        for t in &triangles {
            let tets = super::prism::split_prism(t.map(|n| lower + n), t.map(|n| upper + n), &nodes);
            cells.extend(tets.iter().flatten());
        }
    }
    let top = centre[2] + height;
    let mut planes = vec![("bottom", 2, centre[2]), ("top", 2, top)];
    if half {
        planes.push(("symmetry", 1, centre[1]));
    }
    let mut mesh = finish(3, nodes, cells, &planes);
    let scale = radius.max(height).max(centre.iter().fold(0.0, |m, x| m.max(x.abs())));
    let on_side = |n: usize| {
        let x = mesh.nodes[n];
        ((x.x - centre[0]).hypot(x.y - centre[1]) - radius).abs() <= 1e-12 * scale
    };
    let boundary = super::boundary_facets(3, &mesh.cells, &mesh.nodes);
    let mut side = super::FacetSet::new(3);
    for f in 0..boundary.len() {
        let facet = boundary.facet(f);
        if facet.iter().all(|&n| on_side(n)) {
            side.facets.extend_from_slice(facet);
        }
    }
    mesh.facet_sets.insert("side".into(), side);
    Ok(mesh)
}

/// The triangles of a disc mesh of `radius` with every node at `y ≥ 0`, the points renumbered
/// (module doc). The nodes at the angle π have `|y|` of a few ulp of the radius (`sin` of the
/// rounded angle): within `1e-12 R` of the line they count as on it and are put exactly on it.
fn upper_half(radius: f64, (points, triangles): (Vec<[f64; 2]>, Vec<[usize; 3]>)) -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    let on_line = |p: &[f64; 2]| p[1].abs() <= 1e-12 * radius;
    let kept: Vec<[usize; 3]> =
        triangles.into_iter().filter(|t| t.iter().all(|&n| points[n][1] >= 0.0 || on_line(&points[n]))).collect();
    let mut index = vec![usize::MAX; points.len()];
    let mut half = Vec::new();
    for &n in kept.iter().flatten() {
        if index[n] == usize::MAX {
            index[n] = half.len();
            let p = points[n];
            half.push(if on_line(&p) { [p[0], 0.0] } else { p });
        }
    }
    (half, kept.into_iter().map(|t| t.map(|n| index[n])).collect())
}

/// The hexagonal disc mesh of `rings` rings (module doc): the points `(x, y)` relative to the
/// centre and the triangles (counter-clockwise).
fn disc(radius: f64, rings: usize) -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    let mut points = vec![[0.0, 0.0]];
    let mut triangles = Vec::with_capacity(6 * rings * rings);
    // First node and node count of the previous ring (the centre: 1 node).
    let (mut inner_start, mut inner_count) = (0, 1);
    for k in 1..=rings {
        let (outer_start, outer_count) = (points.len(), 6 * k);
        let r = radius * k as f64 / rings as f64;
        for j in 0..outer_count {
            let angle = std::f64::consts::TAU * j as f64 / outer_count as f64;
            points.push([r * angle.cos(), r * angle.sin()]);
        }
        let inner = |i: usize| inner_start + i % inner_count;
        let outer = |j: usize| outer_start + j % outer_count;
        if k == 1 {
            triangles.extend((0..outer_count).map(|j| [0, outer(j), outer(j + 1)]));
        } else {
            // Walk both rings by angle: advance the ring whose next node comes first
            // (`(i+1)/m < (j+1)/n`, compared exactly in integers).
            let (mut i, mut j) = (0, 0);
            while i < inner_count || j < outer_count {
                if j == outer_count || (i < inner_count && (i + 1) * outer_count < (j + 1) * inner_count) {
                    triangles.push([inner(i), outer(j), inner(i + 1)]);
                    i += 1;
                } else {
                    triangles.push([inner(i), outer(j), outer(j + 1)]);
                    j += 1;
                }
            }
        }
        (inner_start, inner_count) = (outer_start, outer_count);
    }
    (points, triangles)
}

#[cfg(test)]
mod tests {
    use super::super::facet_measure;
    use super::*;
    use crate::fem::simplex::quality;
    use std::f64::consts::PI;

    const R: f64 = 0.05;
    const H: f64 = 0.1;

    /// Total measure of a facet set.
    fn area(mesh: &Mesh, set: &str) -> f64 {
        let s = &mesh.facet_sets[set];
        (0..s.len()).map(|f| facet_measure(3, s.facet(f), &mesh.nodes)).sum()
    }

    /// Every tetrahedron positive (`validate`); the volume is the inscribed polygon's prism
    /// (module doc) and converges to `πR²H` at second order (errors 4.5e-2, 1.1e-2, 2.9e-3,
    /// 7.1e-4 for 2 to 16 rings; observed orders 1.985, 1.996, 1.999: the `x⁴/120` term of the
    /// sine's series makes the first pair 0.015 short of 2, bound 0.02); the mesh conforms (its
    /// boundary is exactly the three sets, whose areas are the polygon's and the prism's side
    /// `6n · 2R sin(π/(6n)) H`).
    #[test]
    fn cylinder_converges_to_its_volume_at_second_order() {
        let mut errors = Vec::new();
        for rings in [2, 4, 8, 16] {
            let mesh = cylinder_mesh([0.3, -0.2, 0.01], R, H, [rings, 2 * rings]).unwrap();
            mesh.validate().unwrap();
            assert_eq!(mesh.n_cells(), 3 * 6 * rings * rings * 2 * rings);
            let volume = mesh.total_measure(&mesh.nodes);
            let polygon = 3.0 * rings as f64 * R * R * (2.0 * PI / (6.0 * rings as f64)).sin();
            assert!((volume / (polygon * H) - 1.0).abs() < 1e-12, "{rings} rings: the prism's volume");
            errors.push(1.0 - volume / (PI * R * R * H));
            let perimeter = 12.0 * rings as f64 * R * (PI / (6.0 * rings as f64)).sin();
            for (set, expected) in [("bottom", polygon), ("top", polygon), ("side", perimeter * H)] {
                assert!((area(&mesh, set) / expected - 1.0).abs() < 1e-12, "{set}: {}", area(&mesh, set));
            }
            let boundary = super::super::boundary_facets(3, &mesh.cells, &mesh.nodes);
            let in_sets: usize = mesh.facet_sets.values().map(|s| s.len()).sum();
            assert_eq!(boundary.len(), in_sets, "every boundary facet in exactly one set");
        }
        let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
        eprintln!("volume errors {errors:?}, observed orders {orders:?}");
        assert!(orders.iter().all(|p| (p - 2.0).abs() < 0.02), "orders {orders:?}");
    }

    /// The sets lie on their surfaces with outward normals: `bottom` at `z0` facing `−z`, `top`
    /// at `z0 + H` facing `+z`, `side` at `r = R` facing outward (`n · r̂ > 0.99`: a facet of
    /// the polygon of 48 sides tilts by at most `π/48` from the radial direction at its
    /// vertices).
    #[test]
    fn sets_are_on_their_surfaces_and_face_outward() {
        let c = [0.3, -0.2, 0.01];
        let mesh = cylinder_mesh(c, R, H, [8, 16]).unwrap();
        for (set, z, nz) in [("bottom", c[2], -1.0), ("top", c[2] + H, 1.0)] {
            let s = &mesh.facet_sets[set];
            assert_eq!(s.len(), 6 * 8 * 8, "{set}");
            for f in 0..s.len() {
                assert!(s.facet(f).iter().all(|&n| (mesh.nodes[n].z - z).abs() < 1e-15), "{set}");
                let n = super::super::facet_normal(3, s.facet(f), &mesh.nodes).normalize();
                assert!((n.z - nz).abs() < 1e-12, "{set}: normal {n:?}");
            }
        }
        let side = &mesh.facet_sets["side"];
        assert_eq!(side.len(), 2 * 6 * 8 * 16);
        for f in 0..side.len() {
            let facet = side.facet(f);
            let centroid = facet.iter().map(|&n| mesh.nodes[n]).sum::<Vector3<f64>>() / 3.0;
            let radial = Vector3::new(centroid.x - c[0], centroid.y - c[1], 0.0).normalize();
            assert!(super::super::facet_normal(3, facet, &mesh.nodes).normalize().dot(&radial) > 0.99);
        }
    }

    /// Quality (`fem::simplex::quality`, 1 for the regular tetrahedron) with layers as high as
    /// the rings are wide: measured 0.384 on every mesh (independent of the refinement, as a
    /// mapped structured mesh is; the Kuhn tetrahedra of `box_mesh` have 0.66), bound 0.35,
    /// above the `pfem_3d` quality floor 0.1.
    #[test]
    fn cylinder_cells_have_a_decent_quality() {
        for rings in [2, 4, 8] {
            let mesh = cylinder_mesh([0.0; 3], R, H, [rings, 2 * rings]).unwrap();
            let worst = (0..mesh.n_cells()).map(|c| quality(3, mesh.cell(c), &mesh.nodes)).fold(1.0, f64::min);
            eprintln!("{rings} rings: worst quality {worst:.3}");
            assert!(worst > 0.35, "{rings} rings: worst quality {worst}");
        }
    }

    /// The half cylinder is exactly half of the full one (its disc is half of the polygon, module
    /// doc): volume `(3/2) n R² sin(2π/(6n)) H` to round-off (1e-12), every tetrahedron positive,
    /// the boundary exactly the four sets, `symmetry` on `y = y0` of area `2R H` facing `−y`,
    /// `top` half of the full cylinder's.
    #[test]
    fn half_cylinder_is_half_of_the_full_one() {
        let c = [0.3, -0.2, 0.01];
        for rings in [1, 2, 3, 8] {
            let mesh = half_cylinder_mesh(c, R, H, [rings, 2]).unwrap();
            mesh.validate().unwrap();
            assert!(mesh.nodes.iter().all(|x| x.y >= c[1]), "{rings} rings: a node below y0");
            let polygon = 3.0 * rings as f64 * R * R * (2.0 * PI / (6.0 * rings as f64)).sin();
            let volume = mesh.total_measure(&mesh.nodes);
            assert!((volume / (polygon * H / 2.0) - 1.0).abs() < 1e-12, "{rings} rings: volume {volume:e}");
            assert!((area(&mesh, "top") / (polygon / 2.0) - 1.0).abs() < 1e-12, "{rings} rings: top");
            assert!((area(&mesh, "symmetry") / (2.0 * R * H) - 1.0).abs() < 1e-12, "{rings} rings: symmetry");
            let s = &mesh.facet_sets["symmetry"];
            for f in 0..s.len() {
                let n = super::super::facet_normal(3, s.facet(f), &mesh.nodes).normalize();
                assert!((n.y + 1.0).abs() < 1e-12, "symmetry normal {n:?}");
            }
            let boundary = super::super::boundary_facets(3, &mesh.cells, &mesh.nodes);
            let in_sets: usize = mesh.facet_sets.values().map(|s| s.len()).sum();
            assert_eq!(boundary.len(), in_sets, "{rings} rings: every boundary facet in exactly one set");
        }
    }

    #[test]
    fn bad_sizes_are_refused_by_name() {
        assert!(cylinder_mesh([0.0; 3], 0.0, H, [2, 2]).unwrap_err().contains("radius"));
        assert!(cylinder_mesh([0.0; 3], R, -1.0, [2, 2]).unwrap_err().contains("height"));
        assert!(cylinder_mesh([0.0; 3], R, f64::NAN, [2, 2]).unwrap_err().contains("height"));
        assert!(cylinder_mesh([0.0; 3], R, H, [0, 2]).unwrap_err().contains("divisions"));
        assert!(cylinder_mesh([f64::INFINITY, 0.0, 0.0], R, H, [2, 2]).unwrap_err().contains("centre"));
    }
}
