//! State projection after a remesh (strata::fem::recovery): superconvergent patch recovery of
//! stress-point values, point location and the isochoric/volumetric split of `b_e`.

use nalgebra::{Matrix3, Vector3};
use strata::fem::recovery::{
    CellLocator, INSIDE_TOLERANCE, join_isochoric, patches_from_cells, project_jacobian_spr, project_scalar_spr,
    project_spr, split_isochoric, spr_nodal_values,
};
use strata::fem::stress_points::{GradientKind, StressPoints};
use strata::mesh::{Mesh, box_mesh, rectangle_mesh};

/// Round-off tolerance for fields that the method reproduces exactly (linear ones): the normal
/// equations of a shape-regular patch have a condition number of 10–10³, so the recovered values
/// carry errors of a few 1e-14 relative to the field's range; 1e-12 leaves margin and still
/// catches any approximation error (those are ≥ 1e-4 on these meshes). Absolute errors are
/// compared with `EXACT · FIELD_SCALE`, the size of the linear test fields' values.
const EXACT: f64 = 1e-12;

/// Magnitude of the values of [`linear`] on the unit square/cube (at most about 5).
const FIELD_SCALE: f64 = 5.0;

/// xorshift64*: deterministic pseudo-random numbers in [0, 1).
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn symmetric(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

fn centroids(mesh: &Mesh) -> Vec<Vector3<f64>> {
    let points = StressPoints::new(mesh, GradientKind::Cell);
    (0..points.len()).map(|k| points.location(k, &mesh.nodes)).collect()
}

/// Moves the interior nodes of a structured mesh by up to `amount·h` per coordinate (boundary
/// nodes stay, so the domain is unchanged).
fn jitter(mesh: &mut Mesh, lo: [f64; 3], hi: [f64; 3], h: f64, amount: f64, seed: u64) {
    let mut random = Random(seed);
    let dim = mesh.dim;
    for x in &mut mesh.nodes {
        let boundary = (0..dim).any(|a| (x[a] - lo[a]).abs() < 1e-9 || (x[a] - hi[a]).abs() < 1e-9);
        if !boundary {
            for a in 0..dim {
                x[a] += amount * h * random.symmetric();
            }
        }
    }
}

/// The same nodes with the other diagonal in every square of `rectangle_mesh` (whose cells come in
/// pairs sharing a diagonal): each pair `(a, b, c), (a, c, d)` becomes the two triangles on the
/// other diagonal, oriented positively.
fn flip_diagonals(mesh: &Mesh) -> Mesh {
    let mut flipped = mesh.clone();
    let mut cells = Vec::with_capacity(mesh.cells.len());
    for pair in 0..mesh.n_cells() / 2 {
        let (t, u) = (mesh.cell(2 * pair), mesh.cell(2 * pair + 1));
        let shared: Vec<usize> = t.iter().copied().filter(|n| u.contains(n)).collect();
        assert_eq!(shared.len(), 2, "cells {} and {} do not share a diagonal", 2 * pair, 2 * pair + 1);
        let o1 = *t.iter().find(|n| !shared.contains(n)).unwrap();
        let o2 = *u.iter().find(|n| !shared.contains(n)).unwrap();
        for s in shared {
            let mut tri = [o1, o2, s];
            if strata::fem::simplex::signed_measure(2, &tri, &mesh.nodes) < 0.0 {
                tri.swap(0, 1);
            }
            cells.extend_from_slice(&tri);
        }
    }
    flipped.cells = cells;
    flipped.connectivity_changed();
    flipped.validate().expect("flipped mesh is valid");
    flipped
}

/// The same nodes tetrahedralised around the other main diagonal of every hexahedron: the Kuhn
/// mesh of `box_mesh` mirrored in x (node `(i, j, k)` ↦ `(n_x − i, j, k)`), reoriented.
fn mirror_box(mesh: &Mesh, n: [usize; 3]) -> Mesh {
    let mut mirrored = mesh.clone();
    let id = |i: usize, j: usize, k: usize| (k * (n[1] + 1) + j) * (n[0] + 1) + i;
    let mirror = |node: usize| {
        let i = node % (n[0] + 1);
        let rest = node / (n[0] + 1);
        id(n[0] - i, rest % (n[1] + 1), rest / (n[1] + 1))
    };
    for tet in mirrored.cells.chunks_mut(4) {
        for node in tet.iter_mut() {
            *node = mirror(*node);
        }
        if strata::fem::simplex::signed_measure(3, tet, &mesh.nodes) < 0.0 {
            tet.swap(2, 3);
        }
    }
    mirrored.connectivity_changed();
    mirrored.validate().expect("mirrored mesh is valid");
    mirrored
}

fn square(n: usize, jittered: bool) -> Mesh {
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [n, n]);
    if jittered {
        jitter(&mut mesh, [0.0; 3], [1.0, 1.0, 0.0], 1.0 / n as f64, 0.2, 7 + n as u64);
    }
    mesh
}

fn cube(n: usize, jittered: bool) -> Mesh {
    let mut mesh = box_mesh([0.0; 3], [1.0, 1.0, 1.0], [n, n, n]);
    if jittered {
        jitter(&mut mesh, [0.0; 3], [1.0; 3], 1.0 / n as f64, 0.1, 11 + n as u64);
    }
    mesh
}

/// (old mesh, new mesh on the same nodes) in 2D and 3D.
fn mesh_pairs(n2: usize, n3: usize, jittered: bool) -> Vec<(Mesh, Mesh)> {
    let s = square(n2, jittered);
    let c = cube(n3, jittered);
    let flipped = flip_diagonals(&s);
    let mirrored = mirror_box(&c, [n3; 3]);
    vec![(s, flipped), (c, mirrored)]
}

fn linear(x: &Vector3<f64>, component: usize) -> f64 {
    match component {
        0 => 2.5 + 0.7 * x.x - 1.3 * x.y + 0.4 * x.z,
        _ => -1.0 - 3.0 * x.x + 0.25 * x.y + 2.0 * x.z,
    }
}

/// A linear field (two components) sampled at the cell centroids is recovered exactly at every
/// node, interior and boundary (including the 3D corners whose own patch has only two cells and
/// must be enlarged), and at the new stress points of a different mesh of the same nodes.
#[test]
fn linear_fields_are_recovered_exactly() {
    for jittered in [false, true] {
        for (old, new) in mesh_pairs(6, 3, jittered) {
            let dim = old.dim;
            let points = centroids(&old);
            let values: Vec<f64> = points.iter().flat_map(|x| [linear(x, 0), linear(x, 1)]).collect();
            let patches = patches_from_cells(&old);
            // The test exercises enlargement: some boundary node's own patch is too small to fit.
            assert!(patches.iter().any(|p| p.len() < dim + 1), "{dim}D: every patch is large enough");
            let nodal = spr_nodal_values(dim, &points, &values, 2, &old.nodes, &patches).unwrap();
            for (n, x) in old.nodes.iter().enumerate() {
                for c in 0..2 {
                    let err = (nodal[2 * n + c] - linear(x, c)).abs();
                    assert!(
                        err < EXACT * FIELD_SCALE,
                        "{dim}D node {n} (patch {:?}) component {c}: error {err:e}",
                        patches[n]
                    );
                }
            }
            let new_points = centroids(&new);
            let projected = project_spr(&old, &points, &values, 2, &patches, &new_points).unwrap();
            for (k, x) in new_points.iter().enumerate() {
                for c in 0..2 {
                    let err = (projected[2 * k + c] - linear(x, c)).abs();
                    assert!(err < EXACT * FIELD_SCALE, "{dim}D new point {k} component {c}: error {err:e}");
                }
            }
        }
    }
}

/// `ln J` is recovered linearly, so `J = exp(a + b·x)` is reproduced exactly (relative EXACT).
#[test]
fn exponential_jacobian_is_recovered_exactly() {
    for (old, new) in mesh_pairs(6, 3, true) {
        let points = centroids(&old);
        let j = |x: &Vector3<f64>| (0.2 - 0.5 * x.x + 0.3 * x.y - 0.1 * x.z).exp();
        let old_j: Vec<f64> = points.iter().map(j).collect();
        let new_points = centroids(&new);
        let projected = project_jacobian_spr(&old, &points, &old_j, &patches_from_cells(&old), &new_points).unwrap();
        for (x, p) in new_points.iter().zip(&projected) {
            assert!((p / j(x) - 1.0).abs() < EXACT, "{}D: J = {p} vs {}", old.dim, j(x));
        }
    }
}

fn smooth(x: &Vector3<f64>) -> f64 {
    use std::f64::consts::PI;
    (PI * x.x).sin() * (PI * x.y).cos() * (0.5 * PI * x.z).cos()
}

/// Observed order `log2(e_h / e_{h/2})` of the max error at the new points, for SPR and for
/// nearest neighbour (the engine's `StressPoints::sources`: the value of the old point in the
/// old cell containing the new point).
fn errors(n: usize, dim: usize, jittered: bool) -> (f64, f64) {
    let (old, new) = if dim == 2 {
        let s = square(n, jittered);
        let f = flip_diagonals(&s);
        (s, f)
    } else {
        let c = cube(n, jittered);
        let m = mirror_box(&c, [n; 3]);
        (c, m)
    };
    let old_points = centroids(&old);
    let values: Vec<f64> = old_points.iter().map(smooth).collect();
    let new_points = centroids(&new);
    let projected = project_scalar_spr(&old, &old_points, &values, &new_points).unwrap();
    let spr = new_points.iter().zip(&projected).map(|(x, p)| (p - smooth(x)).abs()).fold(0.0, f64::max);
    let locator = CellLocator::new(&old).unwrap();
    let cell_source: Vec<Option<usize>> = new_points.iter().map(|x| Some(locator.locate(x, None).cell)).collect();
    let source = StressPoints::new(&new, GradientKind::Cell).sources(
        &new.nodes,
        &StressPoints::new(&old, GradientKind::Cell),
        &old.nodes,
        &cell_source,
    );
    let nearest = new_points
        .iter()
        .zip(&source)
        .map(|(x, s)| (values[s.expect("every new cell has a source")] - smooth(x)).abs())
        .fold(0.0, f64::max);
    (spr, nearest)
}

/// A smooth field sampled at the centroids, projected to the centroids of another mesh of the same
/// nodes (flipped diagonals in 2D, mirrored Kuhn tetrahedra in 3D; regular and jittered nodes), at
/// h, h/2, h/4 (n = 8, 16, 32; in 3D n = 4 → 8 is still pre-asymptotic, 1.79 with this field).
/// SPR is second order (the nodal values of a linear least-squares fit to samples of
/// a smooth field are O(h²) accurate, boundary nodes included since the fit is extrapolated only
/// O(h), and linear interpolation adds O(h²)); the test asks ≥ 1.8 for both refinements, leaving
/// 0.2 for pre-asymptotic behaviour in the max norm on these coarse meshes. Nearest neighbour
/// must come out first order (0.7–1.3), which shows the new points are O(h) away from the old
/// ones, i.e. that the test measures a real projection.
#[test]
fn spr_is_second_order_and_nearest_neighbour_first_order() {
    // 3D on the jittered nodes only (the harder case; the regular one measured 1.86 and 1.97), to
    // keep the test fast.
    let sizes = [8, 16, 32];
    for (dim, jittered) in [(2, false), (2, true), (3, true)] {
        let e: Vec<(f64, f64)> = sizes.iter().map(|&n| errors(n, dim, jittered)).collect();
        for (n, (spr, nearest)) in sizes.iter().zip(&e) {
            println!("{dim}D jittered={jittered} n={n:3}: max error SPR {spr:.3e}, nearest {nearest:.3e}");
        }
        for i in 0..2 {
            let spr_order = (e[i].0 / e[i + 1].0).log2();
            let nn_order = (e[i].1 / e[i + 1].1).log2();
            println!(
                "{dim}D jittered={jittered} orders n={}→{}: SPR {spr_order:.2}, nearest {nn_order:.2}",
                sizes[i],
                sizes[i + 1]
            );
            assert!(spr_order >= 1.8, "{dim}D jittered={jittered}: SPR order {spr_order:.2}");
            assert!((0.7..=1.3).contains(&nn_order), "{dim}D jittered={jittered}: nearest order {nn_order:.2}");
        }
        // The payoff: on the finest mesh SPR is at least twice as accurate (its advantage doubles
        // with every refinement; measured 0.15 in 2D, 0.16 in 3D).
        assert!(e[2].0 < 0.5 * e[2].1, "{dim}D: SPR {:e} should beat nearest {:e} clearly", e[2].0, e[2].1);
    }
}

/// A uniform state is kept bit-exactly by SPR (nodes and new points, points outside the old mesh
/// included), by the ln-J projection and by nearest neighbour.
#[test]
fn uniform_state_is_kept_exactly() {
    let c = 0.1 + 0.2; // not a short binary fraction
    for (old, new) in mesh_pairs(5, 3, true) {
        let dim = old.dim;
        let points = centroids(&old);
        let values = vec![c; points.len()];
        let patches = patches_from_cells(&old);
        let nodal = spr_nodal_values(dim, &points, &values, 1, &old.nodes, &patches).unwrap();
        assert!(nodal.iter().all(|&v| v == c), "{dim}D nodal");
        let mut new_points = centroids(&new);
        new_points.push(Vector3::new(1.3, -0.2, if dim == 3 { 0.5 } else { 0.0 }));
        let projected = project_scalar_spr(&old, &points, &values, &new_points).unwrap();
        assert!(projected.iter().all(|&v| v == c), "{dim}D projected");
        let j = project_jacobian_spr(&old, &points, &vec![1.37; points.len()], &patches, &new_points).unwrap();
        assert!(j.iter().all(|&v| v == 1.37), "{dim}D J");
        let source = StressPoints::new(&new, GradientKind::Cell).sources(
            &new.nodes,
            &StressPoints::new(&old, GradientKind::Cell),
            &old.nodes,
            &(0..new.n_cells()).map(|k| Some(k % old.n_cells())).collect::<Vec<_>>(),
        );
        assert!(source.iter().all(|s| s.is_some_and(|k| values[k] == c)), "{dim}D nearest");
    }
}

/// Located points reproduce themselves from their barycentrics; points outside the mesh get the
/// nearest cell and the closest point, which for the unit square/cube is the clamped point, so a
/// linear field is extended by its value there.
#[test]
fn point_location_inside_and_outside() {
    let mut random = Random(3);
    for (old, _) in mesh_pairs(7, 3, true) {
        let dim = old.dim;
        let locator = CellLocator::new(&old).unwrap();
        let nodal: Vec<f64> = old.nodes.iter().map(|x| linear(x, 0)).collect();
        let mut hint = None;
        for _ in 0..500 {
            let mut x = Vector3::zeros();
            for a in 0..dim {
                x[a] = 1.6 * random.next() - 0.3; // [-0.3, 1.3): about half outside
            }
            let (v, location) = strata::fem::recovery::interpolate_at(&locator, &nodal, 1, &x, hint).unwrap();
            hint = Some(location.cell);
            let clamped = x.map(|t| t.clamp(0.0, 1.0));
            let cell = old.cell(location.cell);
            let rebuilt: Vector3<f64> = (0..=dim).map(|a| old.nodes[cell[a]] * location.barycentric[a]).sum();
            let lambda = &location.barycentric[..=dim];
            assert!((lambda.iter().sum::<f64>() - 1.0).abs() < EXACT);
            assert!(lambda.iter().all(|&l| l >= -INSIDE_TOLERANCE), "{dim}D: {lambda:?}");
            assert!((rebuilt - clamped).norm() < EXACT, "{dim}D: {x} located at {rebuilt}, closest {clamped}");
            assert!((location.distance - (x - clamped).norm()).abs() < EXACT);
            assert!((v[0] - linear(&clamped, 0)).abs() < EXACT * FIELD_SCALE);
        }
    }
}

/// Degenerate patches do not panic and give the documented fallbacks: the mean of the node's own
/// patch when even the enlarged patch cannot be fitted, the enlarged fit when it can, and the
/// nearest point for a node without a patch.
#[test]
fn degenerate_patches_fall_back_as_documented() {
    // One triangle: one point, every patch {0}: the value itself.
    let mut one = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [1, 1]);
    one.cells.truncate(3);
    one.cell_block.truncate(1);
    let p = centroids(&one);
    let nodal = spr_nodal_values(2, &p, &[4.2], 1, &one.nodes, &patches_from_cells(&one)).unwrap();
    assert_eq!(&nodal[..3], &[4.2; 3]);
    // The fourth node of the square is in no cell: it takes the nearest (only) point's value.
    assert_eq!(nodal[3], 4.2);
    assert_eq!(project_scalar_spr(&one, &p, &[4.2], &[Vector3::new(0.9, 0.1, 0.0)]).unwrap(), vec![4.2]);

    // Two triangles: at most two points, never enough for a plane: each node gets its own mean.
    let two = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [1, 1]);
    let p = centroids(&two);
    let patches = patches_from_cells(&two);
    let values = [1.0, 3.0];
    let nodal = spr_nodal_values(2, &p, &values, 1, &two.nodes, &patches).unwrap();
    for (n, patch) in patches.iter().enumerate() {
        let mean = patch.iter().map(|&k| values[k]).sum::<f64>() / patch.len() as f64;
        assert_eq!(nodal[n], mean, "node {n}, patch {patch:?}");
    }

    // Collinear points (a rank-deficient normal matrix, more points than unknowns): the mean.
    let line: Vec<Vector3<f64>> = (0..5).map(|i| Vector3::new(0.2 * i as f64, 0.5, 0.0)).collect();
    let values: Vec<f64> = line.iter().map(|x| linear(x, 0)).collect();
    let origin = [Vector3::zeros()];
    let nodal = spr_nodal_values(2, &line, &values, 1, &origin, &[vec![0, 1, 2, 3, 4]]).unwrap();
    let mean = values.iter().sum::<f64>() / 5.0;
    assert!((nodal[0] - mean).abs() < EXACT, "{} vs mean {mean}", nodal[0]);
    // A near-sliver (rcond ~ 1e-18) is treated as degenerate; a fat triangle is fitted exactly.
    for (offset, degenerate) in [(1e-9, true), (0.5, false)] {
        let pts = [Vector3::new(0.0, 0.3, 0.0), Vector3::new(1.0, 0.3, 0.0), Vector3::new(0.5, 0.3 + offset, 0.0)];
        let v: Vec<f64> = pts.iter().map(|x| linear(x, 0)).collect();
        let nodal = spr_nodal_values(2, &pts, &v, 1, &origin, &[vec![0, 1, 2]]).unwrap();
        let expect = if degenerate { v.iter().sum::<f64>() / 3.0 } else { linear(&origin[0], 0) };
        assert!((nodal[0] - expect).abs() < EXACT, "offset {offset}: {} vs {expect}", nodal[0]);
    }
    // Enlargement: node 0 sees two points, node 1 shares one of them and sees two more; node 0's
    // enlarged patch {0, 1, 2, 3} is well posed and reproduces the linear field at node 0.
    let pts = [
        Vector3::new(0.1, 0.1, 0.0),
        Vector3::new(0.3, 0.0, 0.0),
        Vector3::new(0.5, 0.4, 0.0),
        Vector3::new(0.2, 0.6, 0.0),
    ];
    let v: Vec<f64> = pts.iter().map(|x| linear(x, 0)).collect();
    let nodes = [Vector3::zeros(), Vector3::new(0.4, 0.3, 0.0)];
    let nodal = spr_nodal_values(2, &pts, &v, 1, &nodes, &[vec![0, 1], vec![1, 2, 3]]).unwrap();
    for n in 0..2 {
        assert!((nodal[n] - linear(&nodes[n], 0)).abs() < EXACT, "node {n}");
    }
}

/// Recovering `ln J` keeps `J` positive where recovering `J` itself undershoots below zero: a thin
/// bottom layer (the lower triangles of the first row of squares) has J = 0.01, the rest J = 1, so
/// the one-sided fit at the bottom nodes extrapolates the jump to y = 0 (checked: the direct
/// projection does go negative).
#[test]
fn log_recovery_keeps_jacobian_positive() {
    let old = square(8, false);
    let new = flip_diagonals(&old);
    let points = centroids(&old);
    let j: Vec<f64> = points.iter().map(|x| if x.y < 0.5 / 8.0 { 0.01 } else { 1.0 }).collect();
    let new_points = centroids(&new);
    let direct = project_scalar_spr(&old, &points, &j, &new_points).unwrap();
    let logarithmic = project_jacobian_spr(&old, &points, &j, &patches_from_cells(&old), &new_points).unwrap();
    let direct_min = direct.iter().copied().fold(f64::INFINITY, f64::min);
    let log_min = logarithmic.iter().copied().fold(f64::INFINITY, f64::min);
    println!("min J at the new points: direct SPR {direct_min:.4e}, SPR of ln J {log_min:.4e}");
    assert!(direct_min < 0.0, "the step should make the direct recovery undershoot ({direct_min})");
    assert!(log_min > 0.0 && logarithmic.iter().all(|v| v.is_finite()), "ln-J recovery: {log_min}");
}

/// `b_e = F Fᵀ` for random `F` (3D, and plane strain with `F_13 = F_23 = F_31 = F_32 = 0`,
/// `F_33 ≠ 1`): `J_e = det F`, `det b̄_e = 1` and `join(split(b_e)) = b_e` to round-off (1e-14
/// relative on O(1) entries: a cube root, a square root and a few products).
#[test]
fn isochoric_split_round_trip() {
    let mut random = Random(5);
    for case in 0..40 {
        let mut f = Matrix3::identity() + Matrix3::from_fn(|_, _| 0.3 * random.symmetric());
        if case % 2 == 1 {
            f[(0, 2)] = 0.0;
            f[(1, 2)] = 0.0;
            f[(2, 0)] = 0.0;
            f[(2, 1)] = 0.0;
            f[(2, 2)] = 0.8 + 0.4 * random.next();
        }
        if f.determinant() < 0.0 {
            f.column_mut(0).neg_mut();
        }
        let b = f * f.transpose();
        let (b_bar, j) = split_isochoric(&b).unwrap();
        assert!(j > 0.0 && (j - f.determinant()).abs() < 1e-14 * j, "J {j} vs det F {}", f.determinant());
        assert!((b_bar.determinant() - 1.0).abs() < 1e-14, "det b̄ = {}", b_bar.determinant());
        let back = join_isochoric(&b_bar, j).unwrap();
        assert!((back - b).norm() < 1e-14 * b.norm(), "round trip {back} vs {b}");
    }
    assert!(split_isochoric(&Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0))).is_err());
    assert!(split_isochoric(&Matrix3::zeros()).is_err());
    assert!(join_isochoric(&Matrix3::identity(), 0.0).is_err());
    assert!(join_isochoric(&Matrix3::identity(), f64::NAN).is_err());
}

/// Inconsistent input is an error naming what is wrong, never a panic.
#[test]
fn bad_input_is_reported() {
    let mesh = square(2, false);
    let points = centroids(&mesh);
    let patches = patches_from_cells(&mesh);
    let nodes = &mesh.nodes;
    let err = spr_nodal_values(2, &points, &[1.0; 3], 1, nodes, &patches).unwrap_err();
    assert!(err.contains("values"), "{err}");
    let err = spr_nodal_values(2, &points, &vec![1.0; points.len()], 1, nodes, &patches[1..]).unwrap_err();
    assert!(err.contains("patches"), "{err}");
    let mut bad = patches.clone();
    bad[0].push(points.len());
    assert!(spr_nodal_values(2, &points, &vec![1.0; points.len()], 1, nodes, &bad).unwrap_err().contains("node 0"));
    let mut nan = vec![1.0; points.len()];
    nan[3] = f64::NAN;
    assert!(spr_nodal_values(2, &points, &nan, 1, nodes, &patches).unwrap_err().contains("point 3"));
    assert!(spr_nodal_values(4, &points, &vec![1.0; points.len()], 1, nodes, &patches).is_err());
    assert!(project_scalar_spr(&mesh, &points[1..], &vec![1.0; points.len() - 1], &points).is_err());
    let mut j = vec![1.0; points.len()];
    j[2] = -0.5;
    let err = project_jacobian_spr(&mesh, &points, &j, &patches, &points).unwrap_err();
    assert!(err.contains("point 2"), "{err}");
    let locator = CellLocator::new(&mesh).unwrap();
    assert!(strata::fem::recovery::interpolate_at(&locator, &[0.0; 2], 1, &points[0], None).is_err());
    let nodal = vec![0.0; mesh.n_nodes()];
    let nan = Vector3::new(f64::NAN, 0.5, 0.0);
    assert!(strata::fem::recovery::interpolate_at(&locator, &nodal, 1, &nan, None).unwrap_err().contains("non-finite"));
}

/// Smoothed gradients (one point per edge/face, at the facet centroid) work through
/// `project_spr` with the patches "points whose patch nodes contain the node": a linear field is
/// reproduced exactly at the new cell centroids.
#[test]
fn smoothed_points_recover_linear_fields() {
    for (old, new) in mesh_pairs(5, 3, true) {
        let points = StressPoints::new(&old, GradientKind::Smoothed);
        let positions: Vec<Vector3<f64>> = (0..points.len()).map(|k| points.location(k, &old.nodes)).collect();
        let mut patches = vec![Vec::new(); old.n_nodes()];
        for k in 0..points.len() {
            for &n in points.nodes(k) {
                patches[n].push(k);
            }
        }
        let values: Vec<f64> = positions.iter().map(|x| linear(x, 1)).collect();
        let new_points = centroids(&new);
        let projected = project_spr(&old, &positions, &values, 1, &patches, &new_points).unwrap();
        for (x, p) in new_points.iter().zip(&projected) {
            assert!((p - linear(x, 1)).abs() < EXACT * FIELD_SCALE, "{}D: {p} vs {}", old.dim, linear(x, 1));
        }
    }
}

/// Distance from `x` to triangle `t` of a 2D mesh: 0 inside, otherwise the smallest distance to
/// its edges (independent of the locator's closest-point code).
fn triangle_distance(mesh: &Mesh, t: usize, x: &Vector3<f64>) -> f64 {
    let v: Vec<Vector3<f64>> = mesh.cell(t).iter().map(|&n| mesh.nodes[n]).collect();
    let side = |a: &Vector3<f64>, b: &Vector3<f64>| (b - a).cross(&(x - a)).z;
    if (0..3).all(|i| side(&v[i], &v[(i + 1) % 3]) >= 0.0) {
        return 0.0;
    }
    (0..3)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % 3]);
            let t = ((x - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            (x - (a + (b - a) * t)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The jittered unit square of 10 × 10 cells without its upper right quarter (non-convex).
fn l_shape() -> Mesh {
    let mut mesh = square(10, true);
    let keep: Vec<usize> = (0..mesh.n_cells())
        .filter(|&c| {
            let x = centroids(&mesh)[c];
            !(x.x > 0.5 && x.y > 0.5)
        })
        .collect();
    mesh.cells = keep.iter().flat_map(|&c| mesh.cell(c).to_vec()).collect();
    mesh.cell_block = vec![0; keep.len()];
    mesh.validate().unwrap();
    mesh
}

/// On a non-convex (L-shaped, jittered) mesh the ring search returns the truly nearest cell: its
/// distance equals the brute-force minimum over all cells (round-off tolerance EXACT on O(1)).
#[test]
fn nearest_cell_on_a_non_convex_mesh() {
    let mesh = l_shape();
    let locator = CellLocator::new(&mesh).unwrap();
    let mut random = Random(17);
    for _ in 0..400 {
        let x = Vector3::new(1.6 * random.next() - 0.3, 1.6 * random.next() - 0.3, 0.0);
        let location = locator.locate(&x, None);
        let brute = (0..mesh.n_cells()).map(|t| triangle_distance(&mesh, t, &x)).fold(f64::INFINITY, f64::min);
        assert!((location.distance - brute).abs() < EXACT, "{x}: locator {} vs brute force {brute}", location.distance);
        assert!((triangle_distance(&mesh, location.cell, &x) - brute).abs() < EXACT);
    }
}

/// `containing` answers "is `x` in the mesh" as the brute force over all cells does (the point in
/// some cell within the barycentric tolerance), on the non-convex L-shaped mesh and on points
/// inside, outside and beyond the grid's box; where it finds a cell, that cell holds `x` and
/// `locate` agrees (distance 0).
#[test]
fn containing_finds_exactly_the_points_in_the_mesh() {
    let mesh = l_shape();
    let locator = CellLocator::new(&mesh).unwrap();
    let mut random = Random(29);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..400 {
        let x = Vector3::new(1.6 * random.next() - 0.3, 1.6 * random.next() - 0.3, 0.0);
        let brute = (0..mesh.n_cells()).any(|t| triangle_distance(&mesh, t, &x) == 0.0);
        let found = locator.containing(&x, None);
        assert_eq!(found.is_some(), brute, "{x}: containing {found:?}, brute force inside = {brute}");
        if let Some(location) = found {
            assert_eq!(triangle_distance(&mesh, location.cell, &x), 0.0, "{x}: cell {}", location.cell);
            assert_eq!(locator.locate(&x, None).distance, 0.0);
            inside += 1;
        } else {
            assert!(locator.locate(&x, None).distance > 0.0);
            outside += 1;
        }
    }
    assert!(inside > 100 && outside > 100, "{inside} inside, {outside} outside: both kinds tried");
}

/// The ring search does not stop at the first cells it meets: of four small separate squares, one
/// straight to the right of the query point (distance 1) is met by the rings after one
/// diagonally up-right (distance 1.06, met first since the rings are square), and must win.
#[test]
fn nearest_cell_is_not_the_first_met() {
    let mut mesh = rectangle_mesh([1.0, -0.05], [0.1, 0.1], [10, 10]);
    for origin in [[0.75, 0.75], [-1.5, -1.5], [1.5, 1.5]] {
        let piece = rectangle_mesh(origin, [0.1, 0.1], [10, 10]);
        let offset = mesh.n_nodes();
        mesh.nodes.extend_from_slice(&piece.nodes);
        mesh.cells.extend(piece.cells.iter().map(|n| n + offset));
        mesh.cell_block.extend_from_slice(&piece.cell_block);
    }
    mesh.validate().unwrap();
    let locator = CellLocator::new(&mesh).unwrap();
    let x = Vector3::zeros();
    let location = locator.locate(&x, None);
    let brute = (0..mesh.n_cells()).map(|t| triangle_distance(&mesh, t, &x)).fold(f64::INFINITY, f64::min);
    assert!((brute - 1.0).abs() < EXACT && (location.distance - brute).abs() < EXACT, "{location:?} vs {brute}");
}
