//! Swept layer meshes (strata::mesh::sweep and the 2D stacks): volumes against closed forms and
//! independent polygon constructions, conformity and closed boundaries, layers, activation times,
//! sets, the oval section and the errors of bad sections and paths.

use nalgebra::Vector3;
use std::collections::HashMap;
use strata::mesh::{
    Mesh, Section, SweepLayer, SweepStation, SweptMesh, WALL_BLOCK, facet_measure, facet_normal, stack_sections_2d,
    straight_wall_2d_longitudinal, sweep,
};

/// Relative tolerance of volumes and areas that are exact up to rounding (a few hundred to a few
/// thousand terms of size ~1e-8, each with relative rounding ~1e-16).
const EXACT: f64 = 1e-12;
const WIDTH: f64 = 0.04;
const HEIGHT: f64 = 0.02;
const SPEED: f64 = 0.05;

fn oval_path() -> String {
    format!("{}/../../examples/sections/oval.csv", env!("CARGO_MANIFEST_DIR"))
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// One layer along the plan polyline (`closed`: the plan's first point is appended again), at
/// height `z`, printed from `t0` at `SPEED`; arc length = cumulative chord length, tangent = the
/// normalised sum of the adjacent chord directions.
fn layer(plan: &[[f64; 2]], closed: bool, z: f64, t0: f64) -> SweepLayer {
    let mut p: Vec<Vector3<f64>> = plan.iter().map(|q| Vector3::new(q[0], q[1], z)).collect();
    if closed {
        p.push(p[0]);
    }
    let n = p.len();
    let chord = |j: usize| (p[j + 1] - p[j]).normalize();
    let mut s = 0.0;
    let mut stations = Vec::with_capacity(n);
    for i in 0..n {
        if i > 0 {
            s += (p[i] - p[i - 1]).norm();
        }
        let mut t = Vector3::zeros();
        if i > 0 {
            t += chord(i - 1);
        } else if closed {
            t += chord(n - 2);
        }
        if i < n - 1 {
            t += chord(i);
        } else if closed {
            t += chord(0);
        }
        stations.push(SweepStation { position: p[i], tangent: t.normalize(), time: t0 + s / SPEED, arc_length: s });
    }
    SweepLayer { stations, closed }
}

/// `n` layers on `z0 + k·HEIGHT`, each started `pause` after the previous one ends.
fn layers(plan: &[[f64; 2]], closed: bool, n: usize, z0: f64, pause: f64) -> Vec<SweepLayer> {
    let mut out: Vec<SweepLayer> = Vec::new();
    for k in 0..n {
        let t0 = out.last().map_or(0.0, |l| l.stations.last().map_or(0.0, |s| s.time) + pause);
        out.push(layer(plan, closed, z0 + k as f64 * HEIGHT, t0));
    }
    out
}

/// Checks conformity and the boundary of a simplex mesh: no face (edge in 2D) in more than two
/// cells; the facet sets disjoint, with the boundary faces (those of one cell) as their union;
/// the boundary closed and consistently oriented: in 3D every directed edge of the outward
/// boundary triangles once and its reverse once (so each boundary edge is in exactly two boundary
/// faces), in 2D every boundary node once as a segment start and once as an end. Returns the
/// Euler characteristic (3D: `V − E + F` of the boundary surface, 2 for a ball, 0 for a solid
/// torus; 2D: `V − E + F` of the mesh, 1 for a disc) and the measure by the divergence theorem,
/// `V = Σ_f x_p · ((x_q − x_p) × (x_r − x_p)) / 6` (2D: `A = Σ ½ (x_p × x_q)_z`) over the facets.
fn check_conforming(mesh: &Mesh) -> (i64, f64) {
    let d = mesh.dim;
    let mut faces: HashMap<Vec<usize>, usize> = HashMap::new();
    for c in 0..mesh.n_cells() {
        let cell = mesh.cell(c);
        for skip in 0..=d {
            let mut f: Vec<usize> = (0..=d).filter(|&i| i != skip).map(|i| cell[i]).collect();
            f.sort_unstable();
            *faces.entry(f).or_default() += 1;
        }
    }
    assert!(faces.values().all(|&c| c <= 2), "a face is shared by more than two cells");
    let mut boundary: Vec<Vec<usize>> = faces.iter().filter(|(_, c)| **c == 1).map(|(f, _)| f.clone()).collect();
    boundary.sort();
    let mut in_sets: Vec<Vec<usize>> = Vec::new();
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    let mut ends: HashMap<usize, [usize; 2]> = HashMap::new();
    let mut measure = 0.0;
    for set in mesh.facet_sets.values() {
        for f in 0..set.len() {
            let facet = set.facet(f);
            let mut s = facet.to_vec();
            s.sort_unstable();
            in_sets.push(s);
            let x = |i: usize| mesh.nodes[facet[i]];
            if d == 3 {
                for k in 0..3 {
                    *directed.entry((facet[k], facet[(k + 1) % 3])).or_default() += 1;
                }
                measure += x(0).dot(&(x(1) - x(0)).cross(&(x(2) - x(0)))) / 6.0;
            } else {
                ends.entry(facet[0]).or_default()[0] += 1;
                ends.entry(facet[1]).or_default()[1] += 1;
                measure += 0.5 * x(0).cross(&x(1)).z;
            }
        }
    }
    in_sets.sort();
    assert_eq!(in_sets, boundary, "the facet sets are not exactly the boundary");
    if d == 2 {
        assert!(ends.values().all(|&e| e == [1, 1]), "the boundary curve is not closed and oriented");
        return (mesh.n_nodes() as i64 - faces.len() as i64 + mesh.n_cells() as i64, measure);
    }
    assert!(directed.values().all(|&c| c == 1), "a directed boundary edge appears twice: inconsistent orientation");
    assert!(directed.keys().all(|&(a, b)| directed.contains_key(&(b, a))), "the boundary surface is not closed");
    let mut boundary_nodes: Vec<usize> = boundary.iter().flatten().copied().collect();
    boundary_nodes.sort_unstable();
    boundary_nodes.dedup();
    (boundary_nodes.len() as i64 - directed.len() as i64 / 2 + boundary.len() as i64, measure)
}

/// No two nodes within `tol` of each other (an `O(n²)` check on meshes of a few thousand nodes).
fn assert_no_duplicate_nodes(mesh: &Mesh, tol: f64) {
    let mut order: Vec<usize> = (0..mesh.n_nodes()).collect();
    order.sort_by(|&a, &b| mesh.nodes[a].x.total_cmp(&mesh.nodes[b].x));
    for (i, &a) in order.iter().enumerate() {
        for &b in order[i + 1..].iter().take_while(|&&b| mesh.nodes[b].x - mesh.nodes[a].x <= tol) {
            assert!((mesh.nodes[a] - mesh.nodes[b]).norm() > tol, "nodes {a} and {b} coincide");
        }
    }
}

fn set_measure(mesh: &Mesh, name: &str) -> f64 {
    let set = &mesh.facet_sets[name];
    (0..set.len()).map(|f| facet_measure(mesh.dim, set.facet(f), &mesh.nodes)).sum()
}

fn centroid(mesh: &Mesh, c: usize) -> Vector3<f64> {
    let cell = mesh.cell(c);
    cell.iter().map(|&n| mesh.nodes[n]).sum::<Vector3<f64>>() / cell.len() as f64
}

/// Layer `k` cells have their centroid inside `[z0 + k h, z0 + (k+1) h]` (`axis` = 2 in 3D, 1 in 2D).
fn assert_layers(swept: &SweptMesh, z0: f64, axis: usize) {
    for c in 0..swept.mesh.n_cells() {
        let z = centroid(&swept.mesh, c)[axis] - z0;
        let k = swept.cell_layer[c] as f64;
        assert!(z > k * HEIGHT && z < (k + 1.0) * HEIGHT, "cell {c} of layer {k} has its centroid at z = {z}");
    }
    for (n, x) in swept.mesh.nodes.iter().enumerate() {
        // Lowest layer containing the node: an interface node at z = k h belongs to layer k − 1.
        let z = (x[axis] - z0) / HEIGHT;
        let expected = if z < 1e-9 { 0 } else { (z - 1e-9).ceil() as usize - 1 };
        assert_eq!(swept.node_layer[n], expected, "node {n} at relative height {z}");
    }
}

/// Activation times: within a layer they grow with the path coordinate, and every cell of layer
/// `k + 1` is activated no earlier than every cell of layer `k`.
fn assert_times_increase(swept: &SweptMesh) {
    let n_layers = swept.cell_layer.iter().max().map_or(0, |k| k + 1);
    let mut last_end = f64::NEG_INFINITY;
    for k in 0..n_layers {
        let mut cells: Vec<usize> = (0..swept.cell_layer.len()).filter(|&c| swept.cell_layer[c] == k).collect();
        cells.sort_by(|&a, &b| swept.cell_path_coordinate[a].total_cmp(&swept.cell_path_coordinate[b]));
        let times: Vec<f64> = cells.iter().map(|&c| swept.cell_activation_time[c]).collect();
        // Rounding: time and path coordinate are both interpolated with the same λ per cell.
        if let Some(t) = times.windows(2).find(|t| t[1] < t[0] - 1e-9) {
            panic!("layer {k}: times do not grow along the path: {} then {}", t[0], t[1]);
        }
        assert!(times[0] >= last_end, "layer {k} starts before layer {} ends", k.max(1) - 1);
        last_end = times[times.len() - 1];
    }
}

/// A straight wall, 1.2 m long at 30° in plan, 10 chords, 3 rectangular layers on z0 = 0.05:
/// volume `3 A L`, closed genus-0 boundary (χ = 2), the set areas (bed = top = W L, start = end
/// = 3 A, surface = 2 · 3 h L), node count `R (P + 2 (P − n_b))`, centroid path coordinates and
/// activation times `t_k + s/v` from the centroid's projection.
#[test]
fn straight_wall_volume_sets_layers_and_times() {
    let section = Section::rectangle(WIDTH, HEIGHT, 3, 2).unwrap();
    let (length, z0, pause) = (1.2, 0.05, 7.0);
    let dir = [30f64.to_radians().cos(), 30f64.to_radians().sin()];
    let plan: Vec<[f64; 2]> =
        (0..=10).map(|i| [0.3 + length * dir[0] * i as f64 / 10.0, -0.1 + length * dir[1] * i as f64 / 10.0]).collect();
    let path = layers(&plan, false, 3, z0, pause);
    let swept = sweep(&section, &path, HEIGHT).unwrap();
    let mesh = &swept.mesh;
    let area = WIDTH * HEIGHT;
    let volume = mesh.total_measure(&mesh.nodes);
    assert!(rel(volume, 3.0 * area * length) < EXACT, "volume {volume}");
    let (chi, divergence) = check_conforming(mesh);
    assert_eq!(chi, 2);
    assert!(rel(divergence, volume) < EXACT);
    assert_eq!(mesh.block_names, [WALL_BLOCK]);
    assert_eq!(mesh.n_nodes(), 11 * (12 + 2 * (12 - 4)));
    assert_eq!(mesh.n_cells(), 3 * 10 * section.triangles().len() * 3);
    for (name, expected) in [
        ("bed", WIDTH * length),
        ("top", WIDTH * length),
        ("start", 3.0 * area),
        ("end", 3.0 * area),
        ("surface", 2.0 * 3.0 * HEIGHT * length),
    ] {
        assert!(rel(set_measure(mesh, name), expected) < EXACT, "{name}: {}", set_measure(mesh, name));
    }
    let bed = &mesh.facet_sets["bed"];
    assert!((0..bed.len()).all(|f| facet_normal(3, bed.facet(f), &mesh.nodes).normalize().z < -1.0 + 1e-12));
    assert!(mesh.node_sets["bed"].iter().all(|&n| (mesh.nodes[n].z - z0).abs() < 1e-15));
    assert_eq!(mesh.node_sets["bed"].len(), 11 * 4);
    assert_layers(&swept, z0, 2);
    assert_times_increase(&swept);
    let d = Vector3::new(dir[0], dir[1], 0.0);
    let origin = Vector3::new(plan[0][0], plan[0][1], 0.0);
    for c in 0..mesh.n_cells() {
        let s = (centroid(mesh, c) - origin).dot(&d);
        let k = swept.cell_layer[c];
        let t0 = k as f64 * (length / SPEED + pause);
        // Arc length and time are linear along a straight path: exact up to rounding of ~1 m values.
        assert!((swept.cell_path_coordinate[c] - s).abs() < 1e-12, "cell {c}");
        assert!((swept.cell_activation_time[c] - (t0 + s / SPEED)).abs() < 1e-9, "cell {c}");
    }
}

/// The exact volume of a wall of section `w ∈ [w_lo, w_hi]` (left of the path) along a closed
/// counter-clockwise convex plan polygon with mitered corners, built independently of the
/// generator: the offset polygon at distance `w` (each edge line moved by `w` to its left, the
/// consecutive lines intersected) has the shoelace area `S(w)`, and the volume of `n` layers is
/// `n h (S(w_lo) − S(w_hi))`.
fn mitered_wall_volume(plan: &[[f64; 2]], w_lo: f64, w_hi: f64, n_layers: usize) -> f64 {
    let offset_area = |w: f64| {
        let n = plan.len();
        let line = |j: usize| {
            let (p, q) = (plan[j], plan[(j + 1) % n]);
            let len = (q[0] - p[0]).hypot(q[1] - p[1]);
            let (dx, dy) = ((q[0] - p[0]) / len, (q[1] - p[1]) / len);
            ([p[0] - w * dy, p[1] + w * dx], [dx, dy])
        };
        let corners: Vec<[f64; 2]> = (0..n)
            .map(|j| {
                let ((a, u), (b, v)) = (line((j + n - 1) % n), line(j));
                // a + s u = b + t v  →  s = ((b − a) × v) / (u × v); collinear chords: b itself.
                let cross = u[0] * v[1] - u[1] * v[0];
                if cross.abs() < 1e-12 {
                    return b;
                }
                let s = ((b[0] - a[0]) * v[1] - (b[1] - a[1]) * v[0]) / cross;
                [a[0] + s * u[0], a[1] + s * u[1]]
            })
            .collect();
        0.5 * (0..n)
            .map(|i| corners[i][0] * corners[(i + 1) % n][1] - corners[(i + 1) % n][0] * corners[i][1])
            .sum::<f64>()
    };
    n_layers as f64 * HEIGHT * (offset_area(w_lo) - offset_area(w_hi))
}

/// A rectangle section `[w_lo, w_lo + W] × [0, h]` with `n` bottom and top divisions, off the path.
fn offset_rectangle(w_lo: f64, n: usize) -> Section {
    let mut polygon: Vec<[f64; 2]> = (0..=n).map(|i| [w_lo + WIDTH * i as f64 / n as f64, 0.0]).collect();
    polygon.extend((0..=n).rev().map(|i| [w_lo + WIDTH * i as f64 / n as f64, HEIGHT]));
    Section::from_polygon(&polygon).unwrap()
}

/// A circle of radius 0.5 in 48 chords, 3 layers of an off-centre rectangle (`w ∈ [−0.01, 0.03]`,
/// centroid 1 cm inside): volume = the mitered 48-gon annulus exactly, and within the chord error
/// `(π/N)²/2` of the circle by Pappus; closed seam without duplicate nodes (torus: χ = 0); cells
/// between the radial planes of their chord have their path coordinate on that chord.
#[test]
fn circle_is_closed_and_has_the_polygonal_volume() {
    let (radius, n) = (0.5, 48);
    let section = offset_rectangle(-0.01, 2);
    let plan: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            [radius * a.cos(), radius * a.sin()]
        })
        .collect();
    let path = layers(&plan, true, 3, 0.0, 0.0);
    let swept = sweep(&section, &path, HEIGHT).unwrap();
    let mesh = &swept.mesh;
    let volume = mesh.total_measure(&mesh.nodes);
    let exact = mitered_wall_volume(&plan, -0.01, 0.03, 3);
    assert!(rel(volume, exact) < EXACT, "volume {volume}, mitered polygon {exact}");
    let x = std::f64::consts::PI / n as f64;
    let circle = 3.0 * section.area() * 2.0 * std::f64::consts::PI * (radius - section.centroid_w());
    assert!(rel(volume, circle) < x * x / 2.0, "volume {volume}, circle {circle}");
    assert!(rel(section.centroid_w(), 0.01) < EXACT);
    let (chi, divergence) = check_conforming(mesh);
    assert_eq!(chi, 0);
    assert!(rel(divergence, volume) < EXACT);
    assert!(!mesh.facet_sets.contains_key("start") && !mesh.facet_sets.contains_key("end"));
    let p = section.points().len();
    let nb = section.bottom().len();
    assert_eq!(mesh.n_nodes(), n * (p + 2 * (p - nb)));
    assert_no_duplicate_nodes(mesh, 1e-9);
    assert_layers(&swept, 0.0, 2);
    assert_times_increase(&swept);
    let stations = &path[0].stations;
    for c in 0..mesh.n_cells() {
        let p = centroid(mesh, c);
        let j = (p.y.atan2(p.x).rem_euclid(2.0 * std::f64::consts::PI) / (2.0 * x)) as usize;
        let s = swept.cell_path_coordinate[c];
        assert!(s >= stations[j].arc_length && s <= stations[j + 1].arc_length, "cell {c}: s = {s}, chord {j}");
    }
}

/// The plan of a rounded rectangle: straight sides `lx`, `ly` between the arcs (each cut into
/// `q` chords), corner radius `r`, `m` chords per quarter circle; counter-clockwise.
fn rounded_rectangle(lx: f64, ly: f64, r: f64, m: usize, q: usize) -> Vec<[f64; 2]> {
    let centres = [[lx / 2.0, -ly / 2.0], [lx / 2.0, ly / 2.0], [-lx / 2.0, ly / 2.0], [-lx / 2.0, -ly / 2.0]];
    let mut plan = Vec::new();
    for (c, centre) in centres.iter().enumerate() {
        let a0 = -std::f64::consts::FRAC_PI_2 + c as f64 * std::f64::consts::FRAC_PI_2;
        let arc: Vec<[f64; 2]> = (0..=m)
            .map(|i| {
                let a = a0 + std::f64::consts::FRAC_PI_2 * i as f64 / m as f64;
                [centre[0] + r * a.cos(), centre[1] + r * a.sin()]
            })
            .collect();
        plan.extend_from_slice(&arc[..m]);
        let (from, to) = (arc[m], {
            let next = centres[(c + 1) % 4];
            let a = a0 + std::f64::consts::FRAC_PI_2;
            [next[0] + r * a.cos(), next[1] + r * a.sin()]
        });
        plan.extend((0..q).map(|i| {
            let t = i as f64 / q as f64;
            [from[0] + t * (to[0] - from[0]), from[1] + t * (to[1] - from[1])]
        }));
    }
    plan
}

/// A rounded rectangle (2 m × 1 m straights, r = 0.3 m, 6 chords a quarter, 4 per straight),
/// 2 layers of an off-centre rectangle: the mitered polygonal volume exactly, and within the
/// chord error `(π/4m)²/2` of the smooth rounded rectangle `A (2 lx + 2 ly + 2π (r − w̄))`;
/// torus boundary. A corner radius below the distance to the inner face folds the wall: error.
#[test]
fn rounded_rectangle_volume_and_tight_corner_error() {
    let (lx, ly, r, m) = (2.0, 1.0, 0.3, 6);
    let section = offset_rectangle(-0.015, 3);
    let plan = rounded_rectangle(lx, ly, r, m, 4);
    let swept = sweep(&section, &layers(&plan, true, 2, 0.0, 3.0), HEIGHT).unwrap();
    let mesh = &swept.mesh;
    let volume = mesh.total_measure(&mesh.nodes);
    let exact = mitered_wall_volume(&plan, -0.015, 0.025, 2);
    assert!(rel(volume, exact) < EXACT, "volume {volume}, mitered polygon {exact}");
    let wbar = section.centroid_w();
    let smooth = 2.0 * section.area() * (2.0 * lx + 2.0 * ly + 2.0 * std::f64::consts::PI * (r - wbar));
    let x = std::f64::consts::PI / (4 * m) as f64;
    assert!(rel(volume, smooth) < x * x / 2.0, "volume {volume}, smooth {smooth}");
    let (chi, _) = check_conforming(mesh);
    assert_eq!(chi, 0);
    assert_no_duplicate_nodes(mesh, 1e-9);
    assert_times_increase(&swept);
    // Inner face at w = 0.025 from the path, corner radius 0.02: the inner side would fold.
    let tight = rounded_rectangle(lx, ly, 0.02, m, 4);
    let e = sweep(&section, &layers(&tight, true, 1, 0.0, 0.0), HEIGHT).unwrap_err();
    assert!(e.contains("folds the wall") && e.contains("corner radius"), "{e}");
}

/// The oval CSV: its area is the documented polygon's, `c h + a b n sin(π/n)` (n = 8 chords per
/// half-ellipse), its bottom and top carry the same 7 points, it is symmetric (w̄ = 0), its
/// triangles keep a smallest angle ≥ 20° (Delaunay refinement to 25° away from the boundary); 3 stacked ovals swept straight are conforming with
/// volume `3 A L` and the bed has the contact width `c`; 4 stacked ovals in 2D have area `4 A`.
#[test]
fn oval_section_loads_and_stacks_conformingly() {
    let section = Section::from_csv(oval_path()).unwrap();
    let (c, a, b, n) = (0.6 * WIDTH, 0.2 * WIDTH, HEIGHT / 2.0, 8.0);
    let area = c * HEIGHT + a * b * n * (std::f64::consts::PI / n).sin();
    assert!(rel(section.area(), area) < EXACT, "area {}", section.area());
    assert!(rel(section.height(), HEIGHT) < EXACT);
    assert_eq!(section.w_range(), [-WIDTH / 2.0, WIDTH / 2.0]);
    assert!(section.centroid_w().abs() < EXACT * WIDTH);
    assert!(section.min_angle_degrees() >= 20.0, "min angle {}", section.min_angle_degrees());
    let bottom: Vec<f64> = section.bottom().iter().map(|&i| section.points()[i][0]).collect();
    let top: Vec<f64> = section.top().iter().map(|&i| section.points()[i][0]).collect();
    assert_eq!(bottom.len(), 7);
    assert_eq!(bottom, top);
    assert!(section.top().iter().all(|&i| section.points()[i][1] == HEIGHT));

    let plan = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]];
    let swept = sweep(&section, &layers(&plan, false, 3, 0.0, 0.0), HEIGHT).unwrap();
    let volume = swept.mesh.total_measure(&swept.mesh.nodes);
    assert!(rel(volume, 3.0 * section.area()) < EXACT, "volume {volume}");
    let (chi, _) = check_conforming(&swept.mesh);
    assert_eq!(chi, 2);
    assert!(rel(set_measure(&swept.mesh, "bed"), c * 1.0) < EXACT);
    assert!(rel(set_measure(&swept.mesh, "top"), c * 1.0) < EXACT);
    assert_layers(&swept, 0.0, 2);

    let times = [0.0, 60.0, 120.0, 180.0];
    let stack = stack_sections_2d(&section, 4, HEIGHT, &times).unwrap();
    let mesh = &stack.mesh;
    assert_eq!(mesh.dim, 2);
    assert!(rel(mesh.total_measure(&mesh.nodes), 4.0 * section.area()) < EXACT);
    let (chi, divergence) = check_conforming(mesh);
    assert_eq!(chi, 1, "a stack of sections is a disc");
    assert!(rel(divergence, 4.0 * section.area()) < EXACT);
    assert!(mesh.node_sets["bed"].iter().all(|&n| mesh.nodes[n].y == 0.0));
    assert!(rel(set_measure(mesh, "bed"), c) < EXACT);
    assert!(rel(set_measure(mesh, "top"), c) < EXACT);
    assert!(mesh.facet_sets["top"].nodes().iter().all(|&n| rel(mesh.nodes[n].y, 4.0 * HEIGHT) < EXACT));
    assert_layers(&stack, 0.0, 1);
    for c in 0..mesh.n_cells() {
        assert_eq!(stack.cell_activation_time[c], times[stack.cell_layer[c]]);
        assert_eq!(stack.cell_path_coordinate[c], 0.0);
    }
}

/// The 2D stack of rectangles: area `n W h`, every cell positive (validate), bed at y = 0 of
/// length W, sides of length `2 n h`; unequal layer-time lists are rejected.
#[test]
fn rectangle_stack_2d() {
    let section = Section::rectangle(WIDTH, HEIGHT, 4, 2).unwrap();
    let stack = stack_sections_2d(&section, 5, HEIGHT, &[0.0, 1.0, 2.0, 3.0, 4.0]).unwrap();
    let mesh = &stack.mesh;
    mesh.validate().unwrap();
    assert!(rel(mesh.total_measure(&mesh.nodes), 5.0 * WIDTH * HEIGHT) < EXACT);
    assert!(rel(set_measure(mesh, "bed"), WIDTH) < EXACT);
    assert!(rel(set_measure(mesh, "surface"), 10.0 * HEIGHT) < EXACT);
    assert_eq!(mesh.n_nodes(), 15 + 4 * (15 - 5));
    assert_eq!(check_conforming(mesh).0, 1);
    let e = stack_sections_2d(&section, 5, HEIGHT, &[0.0, 1.0]).unwrap_err();
    assert!(e.contains("5 layers need as many layer times"), "{e}");
    let e = stack_sections_2d(&section, 2, HEIGHT, &[1.0, 0.0]).unwrap_err();
    assert!(e.contains("before the previous layer"), "{e}");
    let e = stack_sections_2d(&section, 2, 0.03, &[0.0, 1.0]).unwrap_err();
    assert!(e.contains("layer height is 0.03") && e.contains("0.02 tall"), "{e}");
}

/// The longitudinal section of a straight wall, 1 m, 3 layers, v = 0.05 m/s (20 s a layer), one
/// layer every 30 s: area `L n h`, activation `30 k + x_c/v`, bed and start lengths; a layer
/// interval of 10 s (shorter than a layer's 20 s) is rejected.
#[test]
fn longitudinal_wall_2d() {
    let swept = straight_wall_2d_longitudinal(1.0, HEIGHT, 3, [20, 2], SPEED, 30.0).unwrap();
    let mesh = &swept.mesh;
    assert!(rel(mesh.total_measure(&mesh.nodes), 3.0 * HEIGHT) < EXACT);
    assert_eq!(check_conforming(mesh).0, 1);
    assert!(rel(set_measure(mesh, "bed"), 1.0) < EXACT && rel(set_measure(mesh, "start"), 3.0 * HEIGHT) < EXACT);
    assert_layers(&swept, 0.0, 1);
    for c in 0..mesh.n_cells() {
        let x = centroid(mesh, c).x;
        let expected = 30.0 * swept.cell_layer[c] as f64 + x / SPEED;
        assert!((swept.cell_activation_time[c] - expected).abs() < 1e-12);
    }
    assert_times_increase(&swept);
    let e = straight_wall_2d_longitudinal(1.0, HEIGHT, 3, [20, 2], SPEED, 10.0).unwrap_err();
    assert!(e.contains("shorter than the time to print one layer"), "{e}");
}

/// Writes `text` to a temporary CSV named after the test and loads it.
fn load(name: &str, text: &str) -> (Result<Section, String>, String) {
    let path = std::env::temp_dir().join(format!("strata_swept_{}_{name}.csv", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let result = Section::from_csv(&path);
    std::fs::remove_file(&path).unwrap();
    (result, path.display().to_string())
}

/// A clockwise CSV with a header, comments and a repeated closing point loads counter-clockwise;
/// bad sections give errors that name the file and the line.
#[test]
fn csv_orientation_and_bad_sections() {
    let (ok, _) = load("clockwise", "# a rectangle, clockwise\nw,z\n0,0\n0,1\n1,1\n2,1\n2,0\n1,0\n0,0\n");
    let s = ok.unwrap();
    assert!(rel(s.area(), 2.0) < EXACT);
    assert_eq!(s.bottom().len(), 3);
    assert_eq!(s.boundary().len(), 6);
    let cases: [(&str, &str, &[&str]); 8] = [
        (
            "trapezoid",
            "0,0\n4,0\n3,2\n1,2\n",
            &["bottom edge (z = 0) has points at w = [0.0, 4.0]", "top edge (z = 2)"],
        ),
        ("distribution", "0,0\n1,0\n2,0\n2,1\n0,1\n", &["bottom edge", "top edge", "same points"]),
        ("crossing", "0,0\n4,0\n4,2\n0,2\n2,-1\n", &["intersects itself", ":4", ":5"]),
        ("two_points", "w,z\n0,0\n1,0\n", &["at least 3 points, got 2"]),
        ("nan", "0,0\n1,0\nNaN,1\n0,1\n", &[":3", "not finite"]),
        ("garbage", "0,0\n1,0\nx,y\n", &[":3", "expected two numbers"]),
        ("floating", "0,1\n1,1\n1,2\n0,2\n", &["must rest on z = 0", ":1"]),
        ("pointed", "0,0\n1,1\n0,2\n-1,1\n", &["single point"]),
    ];
    for (name, text, needles) in cases {
        let (result, path) = load(name, text);
        let e = result.expect_err(name);
        assert!(e.contains(&path), "{name}: {e}");
        for needle in needles {
            assert!(e.contains(needle), "{name}: `{needle}` not in: {e}");
        }
    }
    let e = Section::from_csv("/nonexistent/section.csv").unwrap_err();
    assert!(e.contains("cannot read section /nonexistent/section.csv"), "{e}");
    assert!(Section::rectangle(0.0, 1.0, 1, 1).unwrap_err().contains("positive"));
    assert!(Section::rectangle(1.0, 1.0, 0, 1).unwrap_err().contains("division"));
}

/// Paths the generator must refuse: a layer not on the one below, plan positions that differ
/// between layers, a closed layer that does not close, stations in the wrong order.
#[test]
fn inconsistent_paths_are_rejected() {
    let section = Section::rectangle(WIDTH, HEIGHT, 2, 1).unwrap();
    let plan = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.2]];
    let mut path = layers(&plan, false, 2, 0.0, 0.0);
    for s in &mut path[1].stations {
        s.position.z += 1e-6;
    }
    let e = sweep(&section, &path, HEIGHT).unwrap_err();
    assert!(e.contains("layer 1 rests on z = 0.0200") && e.contains("top of layer 0"), "{e}");
    let mut path = layers(&plan, false, 2, 0.0, 0.0);
    path[1].stations[1].position.x += 1e-3;
    let e = sweep(&section, &path, HEIGHT).unwrap_err();
    assert!(e.contains("layer 1, station 1") && e.contains("plan positions"), "{e}");
    let mut path = layers(&plan, false, 1, 0.0, 0.0);
    path[0].closed = true;
    let again = path[0].stations[1];
    path[0].stations.push(again);
    let e = sweep(&section, &path, HEIGHT).unwrap_err();
    assert!(e.contains("arc length"), "{e}");
    let mut path = layers(&[[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0]], false, 1, 0.0, 0.0);
    path[0].closed = true;
    let e = sweep(&section, &path, HEIGHT).unwrap_err();
    assert!(e.contains("closed but its last station"), "{e}");
    let mut path = layers(&plan, false, 1, 0.0, 0.0);
    for s in &mut path[0].stations {
        s.tangent = -s.tangent;
    }
    let e = sweep(&section, &path, HEIGHT).unwrap_err();
    assert!(e.contains("points against the path"), "{e}");
    let e = sweep(&section, &[], HEIGHT).unwrap_err();
    assert!(e.contains("at least one layer"), "{e}");
}

/// Back-and-forth printing and staggered seams: a straight oval wall whose middle layer runs
/// backwards (volume `3 A L`, χ = 2, that layer's cells activated at `t_1 + (L − x_c)/v`), and a
/// circle whose layer 1 starts 5 stations later and layer 2 runs backwards from station 11
/// (the mitered annulus volume, χ = 0, no duplicate nodes). Reversing a layer mirrors the section
/// in the plan, so an off-centre section is refused then.
#[test]
fn reversed_and_staggered_layers_conform() {
    let oval = Section::from_csv(oval_path()).unwrap();
    let length = 0.8;
    let plan: Vec<[f64; 2]> = (0..=8).map(|i| [length * i as f64 / 8.0, 0.0]).collect();
    let back: Vec<[f64; 2]> = plan.iter().rev().copied().collect();
    let t_layer = length / SPEED;
    let path = vec![
        layer(&plan, false, 0.0, 0.0),
        layer(&back, false, HEIGHT, t_layer),
        layer(&plan, false, 2.0 * HEIGHT, 2.0 * t_layer),
    ];
    let swept = sweep(&oval, &path, HEIGHT).unwrap();
    let mesh = &swept.mesh;
    assert!(rel(mesh.total_measure(&mesh.nodes), 3.0 * oval.area() * length) < EXACT);
    assert_eq!(check_conforming(mesh).0, 2);
    assert_layers(&swept, 0.0, 2);
    for c in (0..mesh.n_cells()).filter(|&c| swept.cell_layer[c] == 1) {
        let x = centroid(mesh, c).x;
        // Times ~40 s from coordinates ~1 m: rounding well below 1e-9 s.
        assert!((swept.cell_activation_time[c] - (t_layer + (length - x) / SPEED)).abs() < 1e-9, "cell {c}");
        assert!((swept.cell_path_coordinate[c] - (length - x)).abs() < 1e-12, "cell {c}");
    }
    assert_times_increase(&swept);

    let n = 24;
    let circle: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            [0.4 * a.cos(), 0.4 * a.sin()]
        })
        .collect();
    let rotated = |start: usize, backwards: bool| -> Vec<[f64; 2]> {
        (0..n).map(|i| circle[if backwards { (start + n - i) % n } else { (start + i) % n }]).collect()
    };
    let rect = Section::rectangle(WIDTH, HEIGHT, 2, 2).unwrap();
    let mut path = vec![layer(&circle, true, 0.0, 0.0)];
    for (k, (start, backwards)) in [(5, false), (11, true)].into_iter().enumerate() {
        let t0 = path[k].stations.last().map_or(0.0, |s| s.time);
        path.push(layer(&rotated(start, backwards), true, (k + 1) as f64 * HEIGHT, t0));
    }
    let swept = sweep(&rect, &path, HEIGHT).unwrap();
    let mesh = &swept.mesh;
    let exact = mitered_wall_volume(&circle, -WIDTH / 2.0, WIDTH / 2.0, 3);
    assert!(rel(mesh.total_measure(&mesh.nodes), exact) < EXACT);
    assert_eq!(check_conforming(mesh).0, 0);
    assert_no_duplicate_nodes(mesh, 1e-9);
    assert_eq!(mesh.n_nodes(), n * (9 + 2 * 6));
    assert_times_increase(&swept);

    let off = offset_rectangle(-0.01, 2);
    let e = sweep(&off, &[layer(&plan, false, 0.0, 0.0), layer(&back, false, HEIGHT, t_layer)], HEIGHT).unwrap_err();
    assert!(e.contains("layer 1 runs against layer 0") && e.contains("symmetric about w = 0"), "{e}");
}
