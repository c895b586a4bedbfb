//! The 2D PFEM remesher `pfem_2d`: alpha shape, kept boundary, free-surface refinement, interior
//! spacing, provenance, named sets, `is_due`, registration, and one run through the engine.
//!
//! Every check compares with an independent computation: areas of the input domain, positions of
//! the old boundary polyline, a linear field evaluated directly, a run without remeshing.

use nalgebra::{Matrix3, Vector2, Vector3};
use std::sync::Arc;
use strata::engine::{NewtonSettings, PfemBody, Plugins, Simulation};
use strata::fem::simplex::quality;
use strata::mesh::{Mesh, boundary_facets, facet_measure, rectangle_mesh};
use strata::model::{Dirichlet, Model, Prescribed};
use strata::plugin::{NamedLaw, Remeshed, Remesher};
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_builtin::quasi_static::QuasiStatic;
use strata_builtin::remesh::alpha_shape::alpha_shape;
use strata_builtin::remesh::pfem_2d::Pfem2d;
use strata_builtin::remesh::settings::{AlphaShapeUse, Pfem2dSettings};

/// Areas are sums of O(n) cell areas of O(h²): relative round-off ~n·ε ≈ 1e-13 for the meshes
/// here; 1e-12 leaves a margin and is far below any real change (one removed or added sliver of a
/// jittered mesh is ~1e-4 of the area).
const AREA_TOL: f64 = 1e-12;

/// Deterministic numbers in [-1, 1] (linear congruential generator).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn xy(x: &Vector3<f64>) -> Vector2<f64> {
    Vector2::new(x.x, x.y)
}

fn area(mesh: &Mesh) -> f64 {
    mesh.total_measure(&mesh.nodes)
}

fn min_quality(mesh: &Mesh) -> f64 {
    (0..mesh.n_cells()).map(|c| quality(2, mesh.cell(c), &mesh.nodes)).fold(f64::INFINITY, f64::min)
}

/// A unit square of `n × n` squares (`n + 1` nodes a side) whose interior nodes moved by up to
/// `jitter·a` per coordinate (`a = 1/n`); the boundary nodes stay on the square.
fn jittered_square(n: usize, jitter: f64, seed: u64) -> Mesh {
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [n, n]);
    let a = 1.0 / n as f64;
    let mut seed = seed;
    for x in &mut mesh.nodes {
        let interior = x.x > 0.0 && x.x < 1.0 && x.y > 0.0 && x.y < 1.0;
        if interior {
            x.x += jitter * a * lcg(&mut seed);
            x.y += jitter * a * lcg(&mut seed);
        }
    }
    mesh.validate().expect("the jitter keeps the cells positive");
    mesh
}

/// The spacing `h` of equilateral cells with the node density of a square lattice of spacing `a`:
/// `(2/√3)/h² = 1/a²`.
fn equal_density_spacing(a: f64) -> f64 {
    a * (2.0 / 3f64.sqrt()).sqrt()
}

fn remesher(spacing: f64, alpha_shape: AlphaShapeUse) -> Pfem2d {
    Pfem2d::new(Pfem2dSettings { alpha_shape, ..Pfem2dSettings::new(spacing) }).unwrap()
}

/// The largest distance of a new boundary node to the old boundary polyline: zero (to round-off)
/// when the surface did not move.
fn surface_deviation(old: &Mesh, new: &Mesh) -> f64 {
    let old_edges = boundary_facets(2, &old.cells, &old.nodes);
    let new_edges = boundary_facets(2, &new.cells, &new.nodes);
    new_edges
        .nodes()
        .iter()
        .map(|&n| {
            let x = xy(&new.nodes[n]);
            old_edges
                .facets
                .chunks(2)
                .map(|e| {
                    let (p, q) = (xy(&old.nodes[e[0]]), xy(&old.nodes[e[1]]));
                    let t = ((x - p).dot(&(q - p)) / (q - p).norm_squared()).clamp(0.0, 1.0);
                    (p + (q - p) * t - x).norm()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

fn boundary_edge_lengths(mesh: &Mesh) -> Vec<f64> {
    let b = boundary_facets(2, &mesh.cells, &mesh.nodes);
    (0..b.len()).map(|f| facet_measure(2, b.facet(f), &mesh.nodes)).collect()
}

/// Checks the result the engine relies on: valid mesh, provenance lengths, kept nodes unmoved.
fn check_contract(old: &Mesh, r: &Remeshed) {
    r.mesh.validate().unwrap();
    assert_eq!(r.node_source.len(), r.mesh.n_nodes());
    assert_eq!(r.node_parents.len(), r.mesh.n_nodes());
    assert_eq!(r.cell_source.len(), r.mesh.n_cells());
    for (n, s) in r.node_source.iter().enumerate() {
        match s {
            // A kept particle does not move at all.
            Some(o) => assert_eq!(r.mesh.nodes[n], old.nodes[*o], "kept node {n} moved"),
            None => {
                let w: f64 = r.node_parents[n].iter().map(|p| p.1).sum();
                // Weights are sums of ≤ 3 rounded barycentric coordinates.
                assert!((w - 1.0).abs() < 1e-12, "weights of node {n} sum to {w}");
            }
        }
    }
    assert!((r.report.measure_before - area(old)).abs() <= AREA_TOL * area(old));
    assert!((r.report.measure_after - area(&r.mesh)).abs() <= AREA_TOL * area(&r.mesh));
    assert!((r.report.min_quality - min_quality(&r.mesh)).abs() < 1e-15);
}

/// An L-shape `[0, 2]² \ (1, 2]²` filled by a lattice of spacing `h` (nodes on its boundary too):
/// every lattice square's triangles have `R = h/√2 < 1.3 h`, so the alpha shape contains the L
/// (area ≥ 3); it can add only triangles spanning the re-entrant notch, whose circumcircle
/// contains two notch points at distances `a`, `b` from the corner, so `√(a² + b²) < 2αh`: they lie
/// within `2αh` of the corner. Hence `3 ≤ A ≤ 3 + π(2αh)²/4`, well within one boundary row (8h).
#[test]
fn alpha_shape_recovers_an_l_shape() {
    let n = 10;
    let h = 1.0 / n as f64;
    let alpha = 1.3;
    let mut points = Vec::new();
    for j in 0..=2 * n {
        for i in 0..=2 * n {
            if i <= n || j <= n {
                points.push(Vector2::new(i as f64 * h, j as f64 * h));
            }
        }
    }
    let shape = alpha_shape(&points, alpha * h).unwrap();
    let a = shape.area(&points);
    let corner = Vector2::new(1.0, 1.0);
    let notch_bound = std::f64::consts::PI * (2.0 * alpha * h).powi(2) / 4.0;
    assert!(a >= 3.0 * (1.0 - AREA_TOL), "alpha shape lost part of the L: area {a}");
    assert!(a <= 3.0 + notch_bound, "alpha shape area {a} exceeds 3 + {notch_bound}");
    assert!(a - 3.0 < 8.0 * h, "more than one boundary row");
    for t in &shape.triangles {
        let c = (points[t[0]] + points[t[1]] + points[t[2]]) / 3.0;
        if c.x > 1.0 && c.y > 1.0 {
            for &v in t {
                assert!((points[v] - corner).norm() <= 2.0 * alpha * h + 1e-12, "a notch triangle far from the corner");
            }
        }
    }
    // The boundary is closed: every node has as many boundary edges in as out.
    let mut balance = vec![0i64; points.len()];
    for &[p, q] in &shape.boundary {
        balance[p] += 1;
        balance[q] -= 1;
    }
    assert!(balance.iter().all(|&b| b == 0));
    println!("L-shape alpha area {a:.6} (exact 3, notch bound {notch_bound:.4})");
}

/// Two square lattices with a gap of 2.1·αh: a triangle bridging them has a circumradius of at
/// least half the gap, `> αh`, so no kept triangle joins them and each square is recovered
/// exactly (convex lattice: the alpha shape is its triangulation).
#[test]
fn separated_blobs_stay_separate() {
    let (n, h, alpha) = (6usize, 0.1, 1.3);
    let gap = 2.1 * alpha * h;
    let side = n as f64 * h;
    let mut points = Vec::new();
    for offset in [0.0, side + gap] {
        for j in 0..=n {
            for i in 0..=n {
                points.push(Vector2::new(offset + i as f64 * h, j as f64 * h));
            }
        }
    }
    let per_blob = (n + 1) * (n + 1);
    let shape = alpha_shape(&points, alpha * h).unwrap();
    for t in &shape.triangles {
        let blobs: Vec<bool> = t.iter().map(|&v| v < per_blob).collect();
        assert!(blobs.iter().all(|&b| b == blobs[0]), "triangle {t:?} bridges the gap");
    }
    let a = shape.area(&points);
    assert!((a - 2.0 * side * side).abs() <= AREA_TOL * a, "area {a} vs {}", 2.0 * side * side);
    // Through the plugin: the first remesh of a mesh joining the blobs by one band of cells takes
    // the alpha shape and separates them (the band's cells have R ≥ gap/2 > αh).
    let mesh = two_blobs_joined(n, h, gap);
    let mut r = Pfem2d::new(Pfem2dSettings { alpha, ..Pfem2dSettings::new(h) }).unwrap();
    let out = r.remesh(&mesh).unwrap();
    check_contract(&mesh, &out);
    assert!(r.last_counts().unwrap().alpha_shape.is_some());
    assert!((area(&out.mesh) - 2.0 * side * side).abs() <= AREA_TOL * area(&out.mesh));
    for c in 0..out.mesh.n_cells() {
        let x: Vec<f64> = out.mesh.cell(c).iter().map(|&v| out.mesh.nodes[v].x).collect();
        let left = x.iter().map(|&v| v <= side + 1e-12).collect::<Vec<_>>();
        assert!(left.iter().all(|&b| b == left[0]), "new cell {c} bridges the gap");
    }
}

/// Two separate meshed squares `h/2` apart: keeping the current boundary keeps them apart, while
/// the alpha shape at every remesh detects the contact (the band's triangles have `R ≈ 0.56 h <
/// αh`) and joins them, adding exactly the band's area `gap × side`.
#[test]
fn alpha_shape_every_remesh_detects_contact() {
    let (n, h) = (6usize, 0.1);
    let gap = 0.5 * h;
    let side = n as f64 * h;
    let mut mesh = two_blobs_joined(n, h, gap);
    let keep: Vec<usize> = (0..mesh.n_cells())
        .filter(|&c| {
            let x: Vec<f64> = mesh.cell(c).iter().map(|&v| mesh.nodes[v].x).collect();
            x.iter().all(|&v| v <= side + 1e-12) || x.iter().all(|&v| v >= side + gap - 1e-12)
        })
        .collect();
    mesh.cells = keep.iter().flat_map(|&c| mesh.cell(c).to_vec()).collect();
    mesh.cell_block = vec![0; keep.len()];
    mesh.validate().unwrap();
    let two = 2.0 * side * side;
    let apart = remesher(h, AlphaShapeUse::Never).remesh(&mesh).unwrap();
    check_contract(&mesh, &apart);
    assert!((area(&apart.mesh) - two).abs() <= AREA_TOL * two);
    let mut every = remesher(h, AlphaShapeUse::Every);
    let joined = every.remesh(&mesh).unwrap();
    check_contract(&mesh, &joined);
    let band = two + gap * side;
    assert!((area(&joined.mesh) - band).abs() <= AREA_TOL * band, "area {} vs {band}", area(&joined.mesh));
    assert!((joined.report.measure_after - joined.report.measure_before - gap * side).abs() <= AREA_TOL * band);
    assert!(every.last_counts().unwrap().alpha_shape.is_some());
    let again = every.remesh(&joined.mesh).unwrap();
    assert!(every.last_counts().unwrap().alpha_shape.is_some(), "`every` takes the alpha shape on every remesh");
    check_contract(&joined.mesh, &again);
}

/// Two `n × n` lattice squares of spacing `h`, `gap` apart in x, meshed as one rectangle whose
/// middle column of squares is the gap.
fn two_blobs_joined(n: usize, h: f64, gap: f64) -> Mesh {
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [2 * n + 1, n]);
    let side = n as f64 * h;
    for x in &mut mesh.nodes {
        let i = (x.x * (2 * n + 1) as f64).round() as usize;
        let j = (x.y * n as f64).round() as usize;
        x.x = if i <= n { i as f64 * h } else { side + gap + (i - n - 1) as f64 * h };
        x.y = j as f64 * h;
    }
    mesh.facet_sets.clear();
    mesh.validate().unwrap();
    mesh
}

/// A 40 × 40-node square with jittered interior: the boundary is kept (area to 1e-12), the
/// smallest quality improves, and the node count stays within 10 % of the equilateral density
/// `(A/h²)(2/√3)` for the equal-density spacing. A second remesh (current boundary) too.
#[test]
fn jittered_square_keeps_its_area_and_gains_quality() {
    let n = 39;
    let mesh = jittered_square(n, 0.3, 7);
    let h = equal_density_spacing(1.0 / n as f64);
    let mut r = Pfem2d::new(Pfem2dSettings::new(h)).unwrap();
    let start = std::time::Instant::now();
    let out = r.remesh(&mesh).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    check_contract(&mesh, &out);
    let counts = r.last_counts().unwrap();
    assert!(counts.alpha_shape.is_some(), "the first remesh takes the alpha shape");
    assert!(counts.interior_removed > 0, "the jitter brings some nodes closer than h/2: {counts:?}");
    let (a0, a1) = (area(&mesh), area(&out.mesh));
    assert!((a1 - a0).abs() <= AREA_TOL * a0, "area {a0} → {a1}");
    let (q0, q1) = (min_quality(&mesh), min_quality(&out.mesh));
    assert!(q1 > q0, "min quality {q0} → {q1}");
    let target = a0 / (h * h) * 2.0 / 3f64.sqrt();
    let nodes = out.mesh.n_nodes() as f64;
    assert!((nodes / target - 1.0).abs() <= 0.10, "{nodes} nodes vs {target:.0}");
    assert!(surface_deviation(&mesh, &out.mesh) < 1e-15);
    let again = r.remesh(&out.mesh).unwrap();
    check_contract(&out.mesh, &again);
    assert!(r.last_counts().unwrap().alpha_shape.is_none(), "later remeshes keep the current boundary");
    assert!((area(&again.mesh) - a1).abs() <= AREA_TOL * a1);
    println!(
        "jittered square: {} → {} nodes (target {target:.0}), min quality {q0:.3} → {q1:.3}, mean {:.3}, {counts:?}, \
         {seconds:.4} s",
        mesh.n_nodes(),
        out.mesh.n_nodes(),
        out.report.mean_quality
    );
}

/// A rectangle stretched so that its top edges are 2h and its right side slanted (edges ≈ 4h):
/// after the remesh every boundary edge is ≤ max_edge_factor·h, the area is unchanged (nodes
/// inserted on straight edges), the surface did not move, the named sets follow and the
/// facet sets cover the same length.
#[test]
fn long_boundary_edges_are_split_without_moving_the_surface() {
    let h = 0.25;
    let mut mesh = rectangle_mesh([0.0, 0.0], [4.0, 1.0], [16, 4]);
    for x in &mut mesh.nodes {
        x.x *= 1.0 + x.y;
    }
    let bed: Vec<usize> = (0..mesh.n_nodes()).filter(|&i| mesh.nodes[i].y == 0.0).collect();
    mesh.node_sets.insert("bed".into(), bed.clone());
    let mut r = remesher(h, AlphaShapeUse::Never);
    let out = r.remesh(&mesh).unwrap();
    check_contract(&mesh, &out);
    let counts = r.last_counts().unwrap();
    assert!(counts.boundary_inserted > 0);
    assert_eq!(counts.boundary_removed, 0, "every boundary node is in a facet set");
    let longest = boundary_edge_lengths(&out.mesh).into_iter().fold(0.0, f64::max);
    // 1e-12: lengths of edges split by rounded points.
    assert!(longest <= 1.5 * h * (1.0 + 1e-12), "longest boundary edge {longest} > 1.5 h");
    assert!((area(&out.mesh) - area(&mesh)).abs() <= AREA_TOL * area(&mesh));
    // Inserted points lie on the straight edges up to the round-off of x_p + t (x_q - x_p).
    assert!(surface_deviation(&mesh, &out.mesh) < 1e-14);
    // The bed keeps its particles (mapped) and gains none: its edges are h long.
    let old_bed: Vec<[u64; 2]> = bed.iter().map(|&n| [mesh.nodes[n].x.to_bits(), mesh.nodes[n].y.to_bits()]).collect();
    let mut new_bed: Vec<[u64; 2]> = out.mesh.node_sets["bed"]
        .iter()
        .map(|&n| [out.mesh.nodes[n].x.to_bits(), out.mesh.nodes[n].y.to_bits()])
        .collect();
    new_bed.sort_unstable_by(|a, b| f64::from_bits(a[0]).total_cmp(&f64::from_bits(b[0])));
    assert_eq!(old_bed, new_bed);
    for &n in &out.mesh.node_sets["bed"] {
        assert_eq!(out.mesh.nodes[n], mesh.nodes[out.node_source[n].expect("bed nodes are kept particles")]);
    }
    for (name, set) in &mesh.facet_sets {
        let new = &out.mesh.facet_sets[name];
        let length = |m: &Mesh, s: &strata::mesh::FacetSet| -> f64 {
            (0..s.len()).map(|f| facet_measure(2, s.facet(f), &m.nodes)).sum()
        };
        let (l0, l1) = (length(&mesh, set), length(&out.mesh, new));
        // Sums of ≤ 20 lengths of O(1): round-off ~1e-15.
        assert!((l0 - l1).abs() <= 1e-12 * l0, "facet set {name}: length {l0} → {l1}");
        // Outward orientation: the normal (q_y − p_y, p_x − q_x) points away from the centroid.
        let centre = Vector2::new(3.0, 0.5);
        for f in 0..new.len() {
            let (p, q) = (xy(&out.mesh.nodes[new.facet(f)[0]]), xy(&out.mesh.nodes[new.facet(f)[1]]));
            let normal = Vector2::new(q.y - p.y, p.x - q.x);
            assert!(normal.dot(&((p + q) / 2.0 - centre)) > 0.0, "facet {f} of {name} points inward");
        }
    }
    assert!(out.mesh.facet_sets["top"].len() > mesh.facet_sets["top"].len(), "the top edges were split");
}

/// A strip with boundary edges of 0.4h along a top that is straight except for one kink of
/// 2·atan(0.05) ≈ 5.7° > collinear_angle: collinear top nodes are removed, the kink stays, the
/// area does not change and the protected bed keeps all its nodes.
#[test]
fn short_collinear_boundary_edges_lose_nodes_and_keep_the_area() {
    let h = 0.25;
    let mut mesh = rectangle_mesh([0.0, 0.0], [2.0, 1.0], [20, 4]);
    let kink = Vector3::new(1.0, 1.05, 0.0);
    for x in &mut mesh.nodes {
        // A tent on the top row: y = 1 + 0.05 (1 − |x − 1|), applied by height fraction.
        x.y *= 1.0 + 0.05 * (1.0 - (x.x - 1.0).abs());
    }
    let bottom = mesh.facet_sets["bottom"].clone();
    mesh.facet_sets.clear();
    mesh.facet_sets.insert("bed".into(), bottom.clone());
    let mut r = remesher(h, AlphaShapeUse::Never);
    let out = r.remesh(&mesh).unwrap();
    check_contract(&mesh, &out);
    let counts = r.last_counts().unwrap();
    assert!(counts.boundary_removed >= 10, "{counts:?}");
    // Removed nodes were collinear up to the rounding of the tent formula (area ~1e-17 each).
    assert!((area(&out.mesh) - area(&mesh)).abs() <= AREA_TOL * area(&mesh));
    assert!(surface_deviation(&mesh, &out.mesh) < 1e-15);
    assert!(out.mesh.nodes.iter().any(|x| (x - kink).norm() < 1e-15), "the kink node was removed");
    let bed_length: f64 = (0..out.mesh.facet_sets["bed"].len())
        .map(|f| facet_measure(2, out.mesh.facet_sets["bed"].facet(f), &out.mesh.nodes))
        .sum();
    assert!((bed_length - 2.0).abs() < 1e-12);
    assert_eq!(out.mesh.facet_sets["bed"].len(), bottom.len(), "bed nodes are protected");
    let shortest_top = boundary_edge_lengths(&out.mesh).into_iter().fold(f64::INFINITY, f64::min);
    println!("strip: {counts:?}, shortest boundary edge {shortest_top:.3} (h = {h})");
}

/// A coarse mesh (a = 2.5 h) refined to spacing h: boundary edges split, interior nodes inserted.
/// A linear field carried through node_source / node_parents equals the field at the new nodes
/// (barycentric and edge weights reproduce linear fields), and every cell_source contains its new
/// cell's centroid.
#[test]
fn provenance_reproduces_linear_fields() {
    let h = 0.1;
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [4, 4]);
    mesh.nodes[12].x += 0.03; // an interior node off the lattice
    let mut r = remesher(h, AlphaShapeUse::Never);
    let out = r.remesh(&mesh).unwrap();
    check_contract(&mesh, &out);
    let counts = r.last_counts().unwrap();
    assert!(counts.boundary_inserted > 0 && counts.interior_inserted > 0, "{counts:?}");
    let field = |x: &Vector3<f64>| 1.0 + 2.0 * x.x - 3.0 * x.y;
    for n in 0..out.mesh.n_nodes() {
        let value = match out.node_source[n] {
            Some(o) => field(&mesh.nodes[o]),
            None => out.node_parents[n].iter().map(|&(o, w)| w * field(&mesh.nodes[o])).sum(),
        };
        // O(1) values, a few products: round-off ~1e-15.
        assert!(
            (value - field(&out.mesh.nodes[n])).abs() < 1e-12,
            "node {n}: {value} vs {}",
            field(&out.mesh.nodes[n])
        );
    }
    for c in 0..out.mesh.n_cells() {
        let centroid: Vector2<f64> =
            out.mesh.cell(c).iter().map(|&v| xy(&out.mesh.nodes[v])).sum::<Vector2<f64>>() / 3.0;
        let old = mesh.cell(out.cell_source[c].expect("every new cell has a source"));
        let [a, b, d] = [0, 1, 2].map(|k| xy(&mesh.nodes[old[k]]));
        let area = |p: Vector2<f64>, q: Vector2<f64>, s: Vector2<f64>| 0.5 * (q - p).perp(&(s - p));
        let total = area(a, b, d);
        let l = [area(centroid, b, d) / total, area(a, centroid, d) / total, area(a, b, centroid) / total];
        // Containment up to the round-off of barycentric coordinates.
        assert!(l.iter().all(|&v| v >= -1e-12), "cell {c}: source does not contain the centroid ({l:?})");
    }
    let target = area(&mesh) / (h * h) * 2.0 / 3f64.sqrt();
    println!(
        "refined: {} → {} nodes (equilateral density {target:.0}), min quality {:.3}, mean {:.3}, {counts:?}",
        mesh.n_nodes(),
        out.mesh.n_nodes(),
        out.report.min_quality,
        out.report.mean_quality
    );
    assert!(out.report.min_quality > 0.3, "refinement by circumcentres keeps the quality reasonable");
}

/// `is_due`: interval (not at step 0) and quality threshold; both disabled is rejected.
#[test]
fn is_due_by_interval_and_quality() {
    let by_interval = Pfem2d::new(Pfem2dSettings { every: 3, ..Pfem2dSettings::new(0.1) }).unwrap();
    assert!(
        [0, 1, 2, 3, 4, 5, 6].map(|s| by_interval.is_due(s, 1.0)) == [false, false, false, true, false, false, true]
    );
    let by_quality = Pfem2d::new(Pfem2dSettings { every: 0, min_quality: 0.2, ..Pfem2dSettings::new(0.1) }).unwrap();
    assert!(by_quality.is_due(5, 0.19));
    assert!(!by_quality.is_due(6, 0.2));
    assert!(!by_quality.is_due(0, 0.9));
    let never = Pfem2d::new(Pfem2dSettings { every: 0, min_quality: 0.0, ..Pfem2dSettings::new(0.1) });
    assert!(never.unwrap_err().contains("would never run"));
}

/// The built-in registry builds `pfem_2d` from a scene table and rejects bad parameters.
#[test]
fn registered_with_its_schema() {
    let registry = strata_builtin::builtin_registry();
    let (info, _) = registry.get(strata::plugin::PluginKind::Remesher, "pfem_2d").unwrap();
    let table: toml::Table = toml::from_str("spacing = 0.01\nevery = 5\nalpha_shape = \"every\"").unwrap();
    let params = info.validate(Some(&table), "remeshing.parameters").unwrap();
    let r = registry.remesher("pfem_2d", &params).unwrap();
    assert_eq!(r.name(), "pfem_2d");
    assert!(r.is_due(5, 1.0) && !r.is_due(4, 1.0));
    let fractional: toml::Table = toml::from_str("spacing = 0.01\nevery = 2.5").unwrap();
    let params = info.validate(Some(&fractional), "remeshing.parameters").unwrap();
    assert!(registry.remesher("pfem_2d", &params).err().unwrap().contains("whole number"));
    let missing: toml::Table = toml::from_str("every = 2").unwrap();
    assert!(info.validate(Some(&missing), "remeshing.parameters").unwrap_err().contains("spacing"));
}

/// Errors name the cause: alpha shape of particles far apart, a 3D mesh, a runaway spacing.
#[test]
fn errors_name_the_cause() {
    let mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [4, 4]);
    let e = remesher(0.01, AlphaShapeUse::First).remesh(&mesh).unwrap_err();
    assert!(e.contains("unit of the spacing"), "{e}");
    let e = remesher(0.1, AlphaShapeUse::First).remesh(&mesh).unwrap_err();
    assert!(e.contains("alpha shape") && e.contains("empty"), "{e}");
    let e = remesher(0.1, AlphaShapeUse::Never).remesh(&strata::mesh::box_mesh([0.0; 3], [1.0; 3], [1, 1, 1]));
    assert!(e.unwrap_err().contains("2D"));
    // Two squares meshed separately, side by side with coincident interface nodes (as for
    // merge_coincident tying): keeping their boundaries would merge them.
    let mut pair = mesh.clone();
    let shift = pair.n_nodes();
    pair.nodes.extend(mesh.nodes.iter().map(|x| x + Vector3::new(1.0, 0.0, 0.0)));
    pair.cells.extend(mesh.cells.iter().map(|&n| n + shift));
    pair.cell_block.extend(mesh.cell_block.iter().copied());
    let e = remesher(0.25, AlphaShapeUse::Never).remesh(&pair).unwrap_err();
    assert!(e.contains("coincide"), "{e}");
}

/// Through the engine: a homogeneous deformation prescribed on the boundary of a jittered square,
/// remeshed every step with nodes removed and inserted. Linear displacements and uniform states
/// carry over exactly, so every cell ends on the stress of the same run without remeshing.
#[test]
fn engine_run_with_remeshing_keeps_a_homogeneous_state() {
    let n = 8;
    let mesh = jittered_square(n, 0.3, 11);
    let law = LogStrainElastic { bulk_modulus: 3.0e4, shear_modulus: 1.0e4, density: 2000.0 };
    let gradient = Matrix3::new(0.10, 0.05, 0.0, -0.03, 0.08, 0.0, 0.0, 0.0, 0.0);
    let run = |remesher: Option<Box<dyn Remesher>>| {
        let mut model =
            Model::new(mesh.clone(), Arc::new(NamedLaw { name: "log_strain_elastic".into(), law: Arc::new(law) }));
        let mut nodes: Vec<usize> = mesh.facet_sets.values().flat_map(|s| s.nodes()).collect();
        nodes.sort_unstable();
        nodes.dedup();
        for c in 0..2 {
            model.dirichlet.push(Dirichlet {
                set: "boundary".into(),
                nodes: nodes.clone(),
                component: c,
                value: Prescribed::Field(Arc::new(move |t, x| (gradient * x * t / 4.0)[c])),
            });
        }
        let plugins = Plugins {
            integrator: Box::new(QuasiStatic),
            linear_solver: Box::new(strata::solver::FaerLu::new()),
            bodies: remesher.into_iter().map(PfemBody::whole).collect(),
            tying: Vec::new(),
        };
        let mut sim = Simulation::new(model, plugins, NewtonSettings::default()).unwrap();
        let reports: Vec<_> = (0..4).map(|_| sim.advance(1.0).unwrap()).collect();
        (sim, reports)
    };
    // h = 0.8 a: cells are large enough to get nodes, jittered pairs close enough to lose them.
    let h = 0.8 / n as f64;
    let (plain, _) = run(None);
    let (remeshed, reports) = run(Some(Box::new(Pfem2d::new(Pfem2dSettings::new(h)).unwrap())));
    assert_eq!(remeshed.counters.remeshes, 3, "remeshed before steps 1, 2, 3");
    assert_ne!(remeshed.model.mesh.n_nodes(), mesh.n_nodes(), "nodes were inserted or removed");
    for r in reports.iter().filter_map(|r| r.remesh) {
        assert!((r.measure_after - r.measure_before).abs() <= AREA_TOL * r.measure_before);
    }
    let expected = plain.cauchy_stress()[0];
    for s in remeshed.cauchy_stress() {
        // 1e-9: the Newton tolerance (1e-8 relative residual) on a homogeneous state; a state or
        // displacement carried over wrongly would be off by O(1) of the stress.
        assert!((s - expected).norm() < 1e-9 * expected.norm(), "{s} vs {expected}");
    }
}

/// A particle cloud that flows: 20 steps of a stretch (x × 1.05, y × 0.95 per step, so the top
/// and bottom grow and the sides shrink) plus interior noise of 0.05 h, remeshed after each step
/// with the alpha shape every time and with the kept boundary. Every remesh satisfies the
/// engine's contract; with the kept boundary the sides stay straight, so the area is unchanged by
/// every remesh after the first, nodes are inserted on the growing sides and removed on the
/// shrinking ones, and the spacing stays near h.
#[test]
fn repeated_remeshes_of_a_stretching_cloud() {
    for alpha_shape in [AlphaShapeUse::Every, AlphaShapeUse::First] {
        let n = 16;
        let mut mesh = jittered_square(n, 0.25, 5);
        mesh.facet_sets.clear();
        let h = equal_density_spacing(1.0 / n as f64);
        let mut r = remesher(h, alpha_shape);
        let mut seed = 99u64;
        let (mut inserted, mut removed) = (0, 0);
        for step in 0..20 {
            let mut on_boundary = vec![false; mesh.n_nodes()];
            boundary_facets(2, &mesh.cells, &mesh.nodes).nodes().into_iter().for_each(|b| on_boundary[b] = true);
            let before = mesh.nodes.clone();
            for (k, x) in mesh.nodes.iter_mut().enumerate() {
                x.x *= 1.05;
                x.y *= 0.95;
                if !on_boundary[k] {
                    x.x += 0.05 * h * lcg(&mut seed);
                    x.y += 0.05 * h * lcg(&mut seed);
                }
            }
            if mesh.validate().is_err() {
                mesh.nodes = before;
            }
            let out = r.remesh(&mesh).unwrap_or_else(|e| panic!("{alpha_shape:?} step {step}: {e}"));
            check_contract(&mesh, &out);
            let c = r.last_counts().unwrap();
            (inserted, removed) = (inserted + c.boundary_inserted, removed + c.boundary_removed);
            if alpha_shape == AlphaShapeUse::First && step > 0 {
                let (a0, a1) = (area(&mesh), area(&out.mesh));
                // Removed side nodes are collinear up to the rounding of x·1.05, y·0.95.
                assert!((a1 - a0).abs() <= AREA_TOL * a0, "step {step}: area {a0} → {a1}");
                assert!(surface_deviation(&mesh, &out.mesh) < 1e-14);
            }
            mesh = out.mesh;
        }
        let target = area(&mesh) / (h * h) * 2.0 / 3f64.sqrt();
        let q = min_quality(&mesh);
        println!(
            "{alpha_shape:?}: {} nodes (target {target:.0}), min quality {q:.3}, boundary +{inserted} −{removed}",
            mesh.n_nodes()
        );
        assert!(inserted > 0 && removed > 0, "the sides were refined and coarsened");
        assert!((mesh.n_nodes() as f64 / target - 1.0).abs() < 0.15, "{} nodes vs {target:.0}", mesh.n_nodes());
        assert!(q > 0.3, "min quality {q}");
    }
}

// ---------------------------------------------------------------------------------------------
// Free-surface flows (issue [pfem-trust] item 1): folds, contact, separation, particles on a
// no-slip floor, and the quality floor. Each runs the default settings on a remesher that has
// already remeshed once (`resume(1)`), i.e. a later remesh of a run, where the current boundary
// would be kept if it were sound.

/// The documented default quality floor (`quality_floor`): every cell after a remesh has `q` at
/// least this.
const QUALITY_FLOOR: f64 = 0.15;

/// The default remesher for spacing `h`, as on a later remesh of a run.
fn later_remesher(h: f64) -> Pfem2d {
    let mut r = Pfem2d::new(Pfem2dSettings::new(h)).unwrap();
    r.resume(1);
    r
}

/// The report's area change is the sum of the changes the counts name: the boundary taken, the
/// free-surface node removals and the removed slivers (the engine reports it as its own term).
fn check_area_accounting(out: &Remeshed, r: &Pfem2d) {
    let c = r.last_counts().unwrap();
    let change = out.report.measure_after - out.report.measure_before;
    let named = c.area_shape + c.area_surface + c.area_slivers;
    // Enclosed areas `½ Σ p × q` and cell sums of O(100) terms of O(h²): round-off ~1e-15.
    assert!((change - named).abs() <= 1e-12 * out.report.measure_before.abs(), "{change} vs {named}: {c:?}");
    assert!(c.area_slivers <= 0.0, "slivers only remove area: {c:?}");
}

/// Whether the cells form one piece (connected through shared edges).
fn pieces(mesh: &Mesh) -> usize {
    let n = mesh.n_cells();
    let mut by_edge: std::collections::HashMap<(usize, usize), Vec<usize>> = Default::default();
    for c in 0..n {
        let t = mesh.cell(c);
        for k in 0..3 {
            let (p, q) = (t[k], t[(k + 1) % 3]);
            by_edge.entry((p.min(q), p.max(q))).or_default().push(c);
        }
    }
    let mut piece = vec![usize::MAX; n];
    let mut count = 0;
    for start in 0..n {
        if piece[start] != usize::MAX {
            continue;
        }
        let mut stack = vec![start];
        while let Some(c) = stack.pop() {
            if piece[c] != usize::MAX {
                continue;
            }
            piece[c] = count;
            let t = mesh.cell(c);
            for k in 0..3 {
                let (p, q) = (t[k], t[(k + 1) % 3]);
                stack.extend(by_edge[&(p.min(q), p.max(q))].iter().filter(|&&o| piece[o] == usize::MAX));
            }
        }
        count += 1;
    }
    count
}

/// A folding front: a strip of width `w = 4h` wound around a circle of radius `r0` by
/// `2π + 0.6` rad, so that its end lies on top of its start (the top of a collapsing front that
/// overtook its stuck bottom: material overlapping material). The current boundary crosses
/// itself and cannot be kept; the remesh takes the particles' alpha shape instead and gives a
/// valid mesh of the union, the annulus `π((r0 + w)² − r0²)`: the overlap (9 % of the old
/// cells' area) is gone. 1 %: the polygonal boundary cuts or adds circular segments of
/// `h³/(12 r)` per edge, `πh²/6` per circle, 0.3 % of the annulus together.
#[test]
fn a_folded_front_is_remeshed_as_the_union_of_the_material() {
    let (h, r0) = (0.025, 0.3);
    let w = 4.0 * h;
    let turn = 2.0 * std::f64::consts::PI + 0.6;
    let nu = ((r0 + w / 2.0) * turn / h).round() as usize;
    let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [nu, 4]);
    mesh.facet_sets.clear();
    for x in &mut mesh.nodes {
        let (theta, r) = (-x.x * turn, r0 + x.y * w);
        *x = Vector3::new(r * theta.cos(), r * theta.sin(), 0.0);
    }
    mesh.validate().unwrap();
    let annulus = std::f64::consts::PI * ((r0 + w).powi(2) - r0 * r0);
    assert!(area(&mesh) > 1.08 * annulus, "the old cells overlap: {} vs {annulus}", area(&mesh));
    let mut r = later_remesher(h);
    let out = r.remesh(&mesh).unwrap();
    check_contract(&mesh, &out);
    check_area_accounting(&out, &r);
    let c = r.last_counts().unwrap();
    assert!(matches!(c.alpha_shape, Some(strata_builtin::remesh::soundness::AlphaReason::Contact { .. })), "{c:?}");
    let a = area(&out.mesh);
    assert!((a / annulus - 1.0).abs() < 0.01, "area {a} vs the annulus {annulus}");
    assert!(min_quality(&out.mesh) >= QUALITY_FLOOR, "min quality {}", min_quality(&out.mesh));
    assert_eq!(pieces(&out.mesh), 1);
    println!("fold: area {:.5} → {a:.5} (annulus {annulus:.5}), {c:?}", area(&mesh));
}

/// Two surfaces 0.3 h apart (two squares of one scene approaching each other): they are in
/// contact, so the remesh joins them, adding exactly the gap's band `0.3 h × side` (the alpha
/// shape of two lattices fills the band with right triangles of legs h and 0.3 h, `q = 0.48`).
/// Kept apart, the next step would push one surface through the other.
#[test]
fn surfaces_closer_than_the_contact_distance_are_joined() {
    let (n, h) = (6usize, 0.1);
    let gap = 0.3 * h;
    let side = n as f64 * h;
    let mut mesh = two_blobs_joined(n, h, gap);
    let keep: Vec<usize> = (0..mesh.n_cells())
        .filter(|&c| {
            let x: Vec<f64> = mesh.cell(c).iter().map(|&v| mesh.nodes[v].x).collect();
            x.iter().all(|&v| v <= side + 1e-12) || x.iter().all(|&v| v >= side + gap - 1e-12)
        })
        .collect();
    mesh.cells = keep.iter().flat_map(|&c| mesh.cell(c).to_vec()).collect();
    mesh.cell_block = vec![0; keep.len()];
    mesh.validate().unwrap();
    assert_eq!(pieces(&mesh), 2);
    let mut r = later_remesher(h);
    let out = r.remesh(&mesh).unwrap();
    check_contract(&mesh, &out);
    check_area_accounting(&out, &r);
    let c = r.last_counts().unwrap();
    assert!(matches!(c.alpha_shape, Some(strata_builtin::remesh::soundness::AlphaReason::Contact { .. })), "{c:?}");
    let joined = 2.0 * side * side + gap * side;
    assert!((area(&out.mesh) - joined).abs() <= AREA_TOL * joined, "area {} vs {joined}", area(&out.mesh));
    assert_eq!(pieces(&out.mesh), 1);
    assert!(min_quality(&out.mesh) >= QUALITY_FLOOR);
}

/// A piece pulled away from the body: the cells still joining them span a gap of 3αh (circumradius
/// ≥ 1.5αh, cells the alpha criterion rejects). The remesh separates them: two pieces, each
/// square recovered exactly, no cell across the gap.
#[test]
fn a_piece_pulled_away_separates() {
    let (n, h) = (6usize, 0.1);
    let gap = 3.0 * 1.3 * h;
    let side = n as f64 * h;
    let mesh = two_blobs_joined(n, h, gap);
    assert_eq!(pieces(&mesh), 1);
    let mut r = later_remesher(h);
    let out = r.remesh(&mesh).unwrap();
    check_contract(&mesh, &out);
    check_area_accounting(&out, &r);
    let c = r.last_counts().unwrap();
    assert!(matches!(c.alpha_shape, Some(strata_builtin::remesh::soundness::AlphaReason::Stretched { .. })), "{c:?}");
    assert_eq!(pieces(&out.mesh), 2);
    let two = 2.0 * side * side;
    assert!((area(&out.mesh) - two).abs() <= AREA_TOL * two, "area {} vs {two}", area(&out.mesh));
    for cell in 0..out.mesh.n_cells() {
        let x: Vec<f64> = out.mesh.cell(cell).iter().map(|&v| out.mesh.nodes[v].x).collect();
        assert!(x.iter().all(|&v| v <= side + 1e-12) || x.iter().all(|&v| v >= side + gap - 1e-12));
    }
}

/// The toe of a collapsing block on a no-slip floor: the bottom corner particle `C = (W, 0)` is
/// stuck, and the front particle above it arrived at `C + (0.1 h, 0.005 h)`, 0.1 h away (the
/// cell between them has `q ≈ 0.09`). The pair is merged (one particle removed; with `C` in a
/// named set it is the arriving one), no cell is below the floor, and the area changes by at
/// most the triangle the removed particle spanned (≤ ½ · 0.1 h · 2 h).
#[test]
fn particles_at_nearly_the_same_place_on_a_no_slip_floor_are_merged() {
    for stuck_in_set in [false, true] {
        let (nx, ny) = (12usize, 6usize);
        let h = 1.0 / nx as f64;
        let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, ny as f64 * h], [nx, ny]);
        mesh.facet_sets.clear();
        let corner = nx; // (W, 0)
        let arrived = 2 * nx + 1; // (W, h), now next to the corner
        mesh.nodes[arrived] = Vector3::new(1.0 + 0.1 * h, 0.005 * h, 0.0);
        if stuck_in_set {
            mesh.node_sets.insert("floor".into(), (0..=nx).collect());
        }
        mesh.validate().unwrap();
        assert!(min_quality(&mesh) < 0.1, "the toe cell is a sliver: {}", min_quality(&mesh));
        let mut r = later_remesher(h);
        let out = r.remesh(&mesh).unwrap();
        check_contract(&mesh, &out);
        check_area_accounting(&out, &r);
        let q = min_quality(&out.mesh);
        assert!(q >= QUALITY_FLOOR, "stuck in a set: {stuck_in_set}: min quality {q}");
        let survivors: Vec<Option<usize>> = out.node_source.clone();
        let has = |old: usize| survivors.contains(&Some(old));
        assert!(!(has(corner) && has(arrived)), "both particles of the pair survived");
        if stuck_in_set {
            assert!(has(corner), "the floor particle is in a named set and stays");
            let floor: Vec<usize> = out.mesh.node_sets["floor"].clone();
            assert_eq!(floor.len(), nx + 1, "every floor particle stays in the set");
        }
        let change = (area(&out.mesh) - area(&mesh)).abs();
        assert!(change <= 0.1 * h * h * (1.0 + 1e-9), "area change {change} (h² = {})", h * h);
        println!("toe (set: {stuck_in_set}): min quality {:.3} → {q:.3}, {:?}", min_quality(&mesh), r.last_counts());
    }
}

/// The quality floor over many random clouds: 40 squares whose nodes, boundary included, are
/// moved by up to 0.2 a per coordinate (rough surfaces), then 8 steps of random motion of up to
/// 0.3 a each (a step that would invert a cell is skipped), remeshed after every step with the
/// default settings. After every remesh every cell has `q ≥ quality_floor` and the contract holds.
#[test]
fn every_remesh_meets_the_quality_floor() {
    let n = 10;
    let a = 1.0 / n as f64;
    let h = equal_density_spacing(a);
    let mut worst = f64::INFINITY;
    let mut seed = 2024u64;
    for case in 0..40 {
        let mut mesh = rectangle_mesh([0.0, 0.0], [1.0, 1.0], [n, n]);
        mesh.facet_sets.clear();
        for x in &mut mesh.nodes {
            x.x += 0.2 * a * lcg(&mut seed);
            x.y += 0.2 * a * lcg(&mut seed);
        }
        mesh.validate().unwrap();
        let mut r = Pfem2d::new(Pfem2dSettings::new(h)).unwrap();
        for step in 0..8 {
            let before = mesh.nodes.clone();
            for x in &mut mesh.nodes {
                x.x += 0.3 * a * lcg(&mut seed);
                x.y += 0.3 * a * lcg(&mut seed);
            }
            if mesh.validate().is_err() {
                mesh.nodes = before;
            }
            let out = r.remesh(&mesh).unwrap_or_else(|e| panic!("case {case} step {step}: {e}"));
            check_contract(&mesh, &out);
            check_area_accounting(&out, &r);
            let q = min_quality(&out.mesh);
            assert!(q >= QUALITY_FLOOR, "case {case} step {step}: min quality {q}, {:?}", r.last_counts());
            worst = worst.min(q);
            mesh = out.mesh;
        }
    }
    println!("worst quality after 320 remeshes: {worst:.3}");
}

/// docs/scenes.md documents every parameter of the schema, with the schema's default.
#[test]
fn the_scene_docs_list_every_parameter() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/scenes.md")).unwrap();
    let table: Vec<&str> = docs
        .split("Remesher: `pfem_2d`")
        .nth(1)
        .expect("the pfem_2d section")
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .collect();
    let defaults = Pfem2dSettings::new(1.0);
    for spec in strata_builtin::remesh::settings::params() {
        let row = table.iter().find(|l| l.contains(&format!("`{}`", spec.name)));
        assert!(row.is_some(), "docs/scenes.md lacks `{}`", spec.name);
    }
    let row = |key: &str| *table.iter().find(|l| l.contains(&format!("`{key}`"))).unwrap();
    for (key, value) in [
        ("merge_factor", defaults.merge_factor),
        ("contact_factor", defaults.contact_factor),
        ("quality_floor", defaults.quality_floor),
        ("alpha", defaults.alpha),
    ] {
        assert!(row(key).contains(&format!("| {value} |")), "docs default of `{key}` is not {value}");
    }
    assert!(row("alpha_shape").contains("`auto`") && defaults.alpha_shape == AlphaShapeUse::Auto);
}
