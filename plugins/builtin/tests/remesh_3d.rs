//! The 3D PFEM remesher `pfem_3d`: a lattice fills its cube, the alpha shape leaves a detached
//! particle out, the quality bound after remeshing jittered and near-degenerate lattices, named
//! sets, provenance, merging, the volume report, and the refusal of 2D meshes.
//!
//! Every check compares with an independent computation: the cube's volume, dihedral angles
//! from the edge-perpendicular projection (not the face normals the plugin uses), barycentric
//! coordinates from sub-volumes, the area of the bottom face.

use nalgebra::Vector3;
use strata::fem::simplex::{quality, signed_measure};
use strata::mesh::{Mesh, box_mesh, facet_measure, facet_normal, rectangle_mesh};
use strata::plugin::{Remeshed, Remesher};
use strata_builtin::remesh3d::pfem_3d::Pfem3d;
use strata_builtin::remesh3d::settings::{DomainRule, Pfem3dSettings};

/// Volumes are sums of O(n) cell volumes of O(h³): relative round-off ~n·ε ≈ 1e-13 for the
/// meshes here; 1e-12 leaves a margin and is far below one removed sliver of a jittered lattice
/// (~1e-6 of the volume).
const VOLUME_TOL: f64 = 1e-12;

/// Deterministic numbers in [-1, 1] (linear congruential generator).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// The unit cube of `n³` lattice cubes (`box_mesh`, sets `bottom`, `top`, ...), every node moved
/// by up to `jitter·h` per coordinate (`h = 1/n`) within the cube's faces: a node on a face
/// moves only within it, so the faces stay planar.
fn jittered_cube(n: usize, jitter: f64, seed: u64) -> Mesh {
    let mut mesh = box_mesh([0.0; 3], [1.0; 3], [n, n, n]);
    let h = 1.0 / n as f64;
    let mut seed = seed;
    for x in &mut mesh.nodes {
        for a in 0..3 {
            let d = jitter * h * lcg(&mut seed);
            if x[a] > 0.0 && x[a] < 1.0 {
                x[a] += d;
            }
        }
    }
    mesh
}

fn remesher(h: f64) -> Pfem3d {
    Pfem3d::new(Pfem3dSettings::new(h)).unwrap()
}

fn volume(mesh: &Mesh) -> f64 {
    mesh.total_measure(&mesh.nodes)
}

fn corners(mesh: &Mesh, c: usize) -> [Vector3<f64>; 4] {
    let t = mesh.cell(c);
    [t[0], t[1], t[2], t[3]].map(|n| mesh.nodes[n])
}

/// The six dihedral angles of a tetrahedron, each from the two vertices off its edge projected
/// onto the plane perpendicular to the edge (the angle between the projections).
fn dihedral_angles(x: [Vector3<f64>; 4]) -> Vec<f64> {
    let mut angles = Vec::new();
    for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        let e = (x[j] - x[i]).normalize();
        let others: Vec<usize> = (0..4).filter(|&k| k != i && k != j).collect();
        let project = |k: usize| {
            let d = x[k] - x[i];
            d - e * d.dot(&e)
        };
        let (u, v) = (project(others[0]), project(others[1]));
        angles.push((u.dot(&v) / (u.norm() * v.norm())).clamp(-1.0, 1.0).acos());
    }
    angles
}

/// Every cell is positive and meets the quality floor and the dihedral bound of the settings.
fn assert_floor(r: &Remeshed, s: &Pfem3dSettings) {
    let mesh = &r.mesh;
    for c in 0..mesh.n_cells() {
        assert!(signed_measure(3, mesh.cell(c), &mesh.nodes) > 0.0, "cell {c} is not positive");
        let q = quality(3, mesh.cell(c), &mesh.nodes);
        assert!(q >= s.quality_floor, "cell {c}: q = {q} < {}", s.quality_floor);
        let theta = dihedral_angles(corners(mesh, c)).into_iter().fold(f64::INFINITY, f64::min).to_degrees();
        // The plugin's angles come from face normals; the two formulas agree to ~1e-12 rad.
        assert!(theta >= s.min_dihedral - 1e-9, "cell {c}: θ_min = {theta}° < {}°", s.min_dihedral);
    }
    assert!(r.report.min_quality >= s.quality_floor);
}

/// (a) A regular lattice of the unit cube: the remeshed volume is 1 to round-off, every
/// tetrahedron is positively oriented and above the floor, every particle is kept.
#[test]
fn lattice_fills_the_cube() {
    let mesh = box_mesh([0.0; 3], [1.0; 3], [8, 8, 8]);
    let mut r = remesher(1.0 / 8.0);
    let out = r.remesh(&mesh).unwrap();
    assert!((volume(&out.mesh) - 1.0).abs() < VOLUME_TOL, "volume {}", volume(&out.mesh));
    assert!(
        (out.report.measure_after - 1.0).abs() < VOLUME_TOL && (out.report.measure_before - 1.0).abs() < VOLUME_TOL
    );
    assert_floor(&out, r.settings());
    assert_eq!(out.node_source, (0..mesh.n_nodes()).map(Some).collect::<Vec<_>>());
    assert!(out.node_parents.iter().all(Vec::is_empty));
    out.mesh.validate().unwrap();
    println!("lattice 8³: {} cells, counts {:?}, report {:?}", out.mesh.n_cells(), r.last_counts(), out.report);
}

/// (b) A particle detached from the cube (three spacings above its top face) is in no
/// tetrahedron (every one reaching it has `R ≥ 1.5 h > α h`), so it is not a node of the new
/// mesh, and the volume is the cube's.
#[test]
fn detached_particle_is_not_meshed() {
    let mut mesh = box_mesh([0.0; 3], [1.0; 3], [6, 6, 6]);
    let detached = mesh.n_nodes();
    mesh.nodes.push(Vector3::new(0.5, 0.5, 1.0 + 3.0 / 6.0));
    let out = remesher(1.0 / 6.0).remesh(&mesh).unwrap();
    assert!(!out.node_source.contains(&Some(detached)));
    assert_eq!(out.mesh.n_nodes(), detached);
    assert!((volume(&out.mesh) - 1.0).abs() < VOLUME_TOL, "volume {}", volume(&out.mesh));
}

/// The report's volume change equals the counted changes (alpha shape, peeled boundary slivers,
/// slivers left) and the volume of the new mesh.
fn assert_volume_accounted(mesh: &Mesh, out: &Remeshed, r: &Pfem3d) {
    let c = r.last_counts().unwrap();
    let change = out.report.measure_after - out.report.measure_before;
    assert!((out.report.measure_after - volume(&out.mesh)).abs() < VOLUME_TOL);
    assert!((out.report.measure_before - volume(mesh)).abs() < VOLUME_TOL);
    let counted = c.volume_shape + c.volume_boundary_slivers + c.volume_slivers_left;
    assert!((change - counted).abs() < VOLUME_TOL, "change {change:e} vs counted {counted:e} ({c:?})");
    assert!(c.volume_boundary_slivers <= 0.0 && c.volume_slivers_left <= 0.0);
}

/// (c) The quality bound after remeshing a jittered lattice (jitter 0.2 h and 0.25 h) and lattices
/// with nearly coplanar points (jitter 1e-9 h: a flat sliver on nearly every lattice square;
/// and `box_mesh`'s own coordinates, cospherical to round-off):
/// every tetrahedron has `q ≥ quality_floor` and `θ_min ≥ min_dihedral`, and the volume change
/// is what the counts say. The volume removed stays below 1 % (a sliver has a volume of at most
/// `q_min ℓ³/(6√2) ≈ 0.01 h³`, and the counts below are a few per cent of the cells).
#[test]
fn quality_bound_after_jittered_and_near_degenerate_lattices() {
    for (n, jitter, seed) in [(8, 0.2, 1), (8, 0.25, 2), (8, 1e-9, 3), (10, 0.0, 4)] {
        let mesh = jittered_cube(n, jitter, seed);
        let mut r = remesher(1.0 / n as f64);
        let out = r.remesh(&mesh).unwrap();
        assert_floor(&out, r.settings());
        assert_volume_accounted(&mesh, &out, &r);
        let change = out.report.measure_after - out.report.measure_before;
        assert!(change.abs() < 0.01, "jitter {jitter}: volume change {change:e}");
        out.mesh.validate().unwrap();
        println!(
            "n = {n}, jitter {jitter}: {} cells, volume change {change:e}, q_min {:.3}, q_mean {:.3}, {:?}",
            out.mesh.n_cells(),
            out.report.min_quality,
            out.report.mean_quality,
            r.last_counts().unwrap()
        );
    }
}

/// The area of a facet set and whether every facet lies in `z = 0` with the outward normal −z.
fn bottom_area(mesh: &Mesh, name: &str) -> f64 {
    let set = &mesh.facet_sets[name];
    for f in 0..set.len() {
        let facet = set.facet(f);
        assert!(facet.iter().all(|&n| mesh.nodes[n].z == 0.0), "facet {facet:?} leaves z = 0");
        assert!(facet_normal(3, facet, &mesh.nodes).z < 0.0, "facet {facet:?} is not oriented outward");
    }
    (0..set.len()).map(|f| facet_measure(3, set.facet(f), &mesh.nodes)).sum()
}

/// (d) The `bottom` facet set on `z = 0` of a jittered cube survives two remeshes with the same
/// area, 1, outward; the node set made of its nodes is kept whole.
#[test]
fn bottom_set_survives_remeshes() {
    let mut mesh = jittered_cube(6, 0.2, 7);
    let bottom_nodes = mesh.facet_sets["bottom"].nodes();
    mesh.node_sets.insert("bed".into(), bottom_nodes.clone());
    let mut r = remesher(1.0 / 6.0);
    for _ in 0..2 {
        let out = r.remesh(&mesh).unwrap();
        let area = bottom_area(&out.mesh, "bottom");
        assert!((area - 1.0).abs() < VOLUME_TOL, "bottom area {area}");
        let kept: Vec<usize> = out.mesh.node_sets["bed"].iter().map(|&n| out.node_source[n].unwrap()).collect();
        assert_eq!(kept, bottom_nodes);
        mesh = out.mesh;
    }
}

/// Barycentric coordinates of `x` from sub-volumes.
fn barycentric(t: [Vector3<f64>; 4], x: Vector3<f64>) -> [f64; 4] {
    let v = |p: [Vector3<f64>; 4]| (p[1] - p[0]).dot(&(p[2] - p[0]).cross(&(p[3] - p[0])));
    let total = v(t);
    [0, 1, 2, 3].map(|i| {
        let mut s = t;
        s[i] = x;
        v(s) / total
    })
}

/// Provenance: every new cell's centroid lies in its source cell (all barycentric coordinates
/// ≥ −1e-12: round-off of sub-volume ratios, as the locator's tolerance), and takes its block:
/// a cube of two blocks (below and above z = 0.5) keeps the split.
#[test]
fn cells_take_state_and_block_from_the_cell_containing_their_centroid() {
    let mut mesh = jittered_cube(6, 0.25, 11);
    mesh.block_names = vec!["lower".into(), "upper".into()];
    mesh.cell_block = (0..mesh.n_cells())
        .map(|c| usize::from(corners(&mesh, c).iter().map(|x| x.z).sum::<f64>() / 4.0 > 0.5))
        .collect();
    let out = remesher(1.0 / 6.0).remesh(&mesh).unwrap();
    for c in 0..out.mesh.n_cells() {
        let centroid = corners(&out.mesh, c).iter().sum::<Vector3<f64>>() / 4.0;
        let source = out.cell_source[c].unwrap();
        let l = barycentric(corners(&mesh, source), centroid);
        assert!(l.iter().all(|&v| v >= -1e-12), "cell {c}: centroid outside its source {source}: {l:?}");
        assert_eq!(out.mesh.cell_block[c], mesh.cell_block[source]);
    }
    assert_provenance(&mesh, &out);
}

/// Kept particles do not move (`node_source = Some(old)`, no parents); an inserted one
/// (`None`) lies where its two parents' weights (summing to 1 to round-off, 1e-15) put it
/// (round-off of two terms of O(1): 1e-14).
fn assert_provenance(mesh: &Mesh, out: &Remeshed) {
    for (n, parents) in out.node_parents.iter().enumerate() {
        match out.node_source[n] {
            Some(old) => assert!(parents.is_empty() && out.mesh.nodes[n] == mesh.nodes[old], "node {n} moved"),
            None => {
                assert_eq!(parents.len(), 2);
                assert!((parents.iter().map(|p| p.1).sum::<f64>() - 1.0).abs() < 1e-15);
                let x: Vector3<f64> = parents.iter().map(|&(p, w)| w * mesh.nodes[p]).sum();
                assert!((x - out.mesh.nodes[n]).norm() < 1e-14, "node {n} off its edge");
            }
        }
    }
}

/// Two particles closer than `merge_factor·h`: one is merged away; a particle of a named set
/// next to another is kept.
#[test]
fn close_particles_merge_but_set_particles_stay() {
    let mut mesh = box_mesh([0.0; 3], [1.0; 3], [4, 4, 4]);
    let h = 0.25;
    mesh.node_sets.clear();
    mesh.facet_sets.clear();
    let centre = mesh.nodes.iter().position(|x| (x - Vector3::repeat(0.5)).norm() < 1e-12).unwrap();
    let extra = mesh.n_nodes();
    mesh.nodes.push(Vector3::repeat(0.5) + Vector3::new(0.05, 0.0, 0.0) * h);
    let mut r = remesher(h);
    let out = r.remesh(&mesh).unwrap();
    assert_eq!(r.last_counts().unwrap().merged, 1);
    assert!(out.node_source.contains(&Some(centre)) && !out.node_source.contains(&Some(extra)));
    mesh.node_sets.insert("probe".into(), vec![extra]);
    let out = r.remesh(&mesh).unwrap();
    assert!(out.node_source.contains(&Some(extra)), "a particle of a named set is never merged away");
    assert!(out.mesh.node_sets["probe"].len() == 1);
}

/// `pfem_3d` refuses a 2D mesh with a message naming both dimensions; `is_due` follows `every`
/// and `min_quality`.
#[test]
fn refuses_2d_and_is_due() {
    let e = remesher(0.1).remesh(&rectangle_mesh([0.0; 2], [1.0; 2], [4, 4])).unwrap_err();
    assert!(e.contains("pfem_3d remeshes 3D meshes; this mesh is 2D"), "{e}");
    assert_eq!(remesher(0.1).dimensions(), &[3]);
    let mut s = Pfem3dSettings::new(0.1);
    s.every = 3;
    s.min_quality = 0.2;
    let r = Pfem3d::new(s).unwrap();
    assert!(!r.is_due(0, 1.0) && r.is_due(3, 1.0) && !r.is_due(4, 1.0) && r.is_due(4, 0.1));
    s.every = 0;
    s.min_quality = 0.0;
    assert!(Pfem3d::new(s).unwrap_err().contains("would never run"));
}

/// Tetrahedralisation and remesh times of jittered lattices of about 10k and 50k particles
/// (ignored: a measurement, quoted in docs/performance.md).
#[test]
#[ignore]
fn remesh_time() {
    for n in [21, 36] {
        let mesh = jittered_cube(n, 0.2, 5);
        let mut r = remesher(1.0 / n as f64);
        let start = std::time::Instant::now();
        let out = r.remesh(&mesh).unwrap();
        println!(
            "{} particles: remesh {:.2} s, {} cells, {:?}",
            mesh.n_nodes(),
            start.elapsed().as_secs_f64(),
            out.mesh.n_cells(),
            r.last_counts().unwrap()
        );
    }
}

/// (h) Spacing control: the box `[0, 4.4] × [0, 2] × [0, 2]` (`h = 1`) of `2 × 2 × 2` cells of
/// `2.2 × 1 × 1` (a lattice stretched along `x` by a flow). Every cell of it has `R ≥ 1.31 h`,
/// above `α h = 1.3 h`: without insertion (`insert_factor` 10) the alpha shape alone (`domain =
/// alpha`) keeps nothing of it, while the default `domain = current` keeps it whole (every
/// Delaunay tetrahedron of the box's particles has its centroid in the box). With the default
/// `insert_factor` 2 the edges along `x` (2.2) and the diagonals through them are split; the new
/// particles lie in the old (convex) domain, which is their convex hull too, so the remesh keeps
/// the volume to round-off ([`VOLUME_TOL`]) and every new node is an old one or interpolated from
/// the two ends of its edge (weights summing to 1).
#[test]
fn insertion_keeps_a_stretched_lattice() {
    let mesh = box_mesh([0.0; 3], [4.4, 2.0, 2.0], [2, 2, 2]);
    let unsplit = |domain| Pfem3d::new(Pfem3dSettings { insert_factor: 10.0, domain, ..Pfem3dSettings::new(1.0) });
    assert!(
        unsplit(DomainRule::Alpha).unwrap().remesh(&mesh).is_err_and(|e| e.contains("domain")),
        "no cell of the stretched lattice is in the alpha shape"
    );
    let kept = unsplit(DomainRule::Current).unwrap().remesh(&mesh).unwrap();
    assert!((volume(&kept.mesh) - volume(&mesh)).abs() < VOLUME_TOL, "the current domain keeps the stretched box");
    let mut r = remesher(1.0);
    let out = r.remesh(&mesh).unwrap();
    let counts = r.last_counts().unwrap();
    assert!(counts.inserted > 0, "{counts:?}");
    assert!(
        (volume(&out.mesh) - volume(&mesh)).abs() < VOLUME_TOL,
        "volume {} of {}",
        volume(&out.mesh),
        volume(&mesh)
    );
    assert_volume_accounted(&mesh, &out, &r);
    assert_floor(&out, r.settings());
    assert_provenance(&mesh, &out);
    out.mesh.validate().unwrap();
    println!("stretched lattice: {} cells, counts {counts:?}", out.mesh.n_cells());
}

/// Merging with inserted particles: an old particle of a named set placed 0.05 h from the
/// midpoint of a split edge of the stretched lattice of [`insertion_keeps_a_stretched_lattice`]
/// stays (with its set), the midpoint is merged away (one particle fewer inserted, no old one
/// merged), and no two nodes of the new mesh are closer than `merge_factor·h`.
#[test]
fn an_inserted_particle_never_removes_a_set_particle() {
    let mut mesh = box_mesh([0.0; 3], [4.4, 2.0, 2.0], [2, 2, 2]);
    let mut r = remesher(1.0);
    r.remesh(&mesh).unwrap();
    let alone = r.last_counts().unwrap().inserted;
    let probe = mesh.n_nodes();
    mesh.nodes.push(Vector3::new(1.1, 1.05, 1.0));
    mesh.node_sets.insert("probe".into(), vec![probe]);
    let out = r.remesh(&mesh).unwrap();
    let counts = r.last_counts().unwrap();
    assert_eq!((counts.merged, counts.inserted), (0, alone - 1), "{counts:?}");
    let kept = out.node_source.iter().position(|&s| s == Some(probe)).expect("the set particle is kept");
    assert_eq!(out.mesh.node_sets["probe"], [kept]);
    let x = &out.mesh.nodes;
    for i in 0..x.len() {
        for j in 0..i {
            assert!(
                (x[i] - x[j]).norm() >= r.settings().merge_factor,
                "nodes {i} and {j} closer than the merge distance"
            );
        }
    }
}
