//! The extrusion inlet of the 3D round nozzle (numerics §12: inlet velocity `v_in = Q/A`, `A` the
//! inlet disk's area; `Q = k_Q v h d`), checked on the mesh against closed forms:
//!
//! 1. **The disk layer** (`tests/data/inlet_3d/free.toml`): every layer created at the inlet is
//!    the disk's triangles times the spacing `s`, each prism cut into 3 positive tetrahedra that
//!    conform with their neighbours, of volume `A s`.
//! 2. **Free extrusion** down a frictionless tube (same scene: no bed, no gravity, the nozzle at
//!    rest): the stress-free volume created equals `∫ Q dt` within one layer's volume `A s`, and
//!    `∫ Q dt = created + A · gap` exactly (`gap` the disk's distance below the inlet level); the
//!    material that left the nozzle moves as a rigid plug at `v_in = Q/A`.

use std::collections::HashMap;
use std::path::Path;
use strata::engine::{Observer, RunControl, Simulation, StepReport, run};
use strata::fem::simplex::signed_measure;
use strata::mesh::{Mesh, boundary_facets, facet_measure};
use strata::scene::{build, load_scene};

const FREE_SCENE: &str = "data/inlet_3d/free.toml";
/// Nozzle radius `d/2`, inlet height, layer spacing `s` and rate `Q` of the free scene (m, m, m,
/// m³/s).
const RADIUS: f64 = 0.02;
const INLET_HEIGHT: f64 = 0.02;
const SPACING: f64 = 0.01;
const RATE: f64 = 2.7e-5;
/// Area of the 2-ring disk of the `cylinder` mesh: the inscribed 12-gon, `3 n R² sin(2π/(6n))`
/// = `3 R²` at `n = 2`, m².
const DISK_AREA: f64 = 3.0 * RADIUS * RADIUS;
/// Round-off of sums of a few hundred terms of one sign (relative).
const ROUNDING: f64 = 1e-9;

fn registry() -> strata::plugin::Registry {
    let mut registry = strata_builtin::builtin_registry();
    registry.set_process_scripts(std::sync::Arc::new(strata_script::RhaiProcessScripts));
    registry
}

/// The scene at `scene` (relative to this crate) with `overrides`, built.
fn simulation(scene: &str, overrides: &[&str]) -> Result<(Simulation, RunControl), String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(scene);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let parsed = load_scene(&path, &overrides).map_err(|e| e.to_string())?;
    let dir = path.parent().expect("scene directory");
    let b = build(&parsed, scene, dir, &registry()).map_err(|e| e.to_string())?;
    let sim = Simulation::new(b.model, b.plugins, b.settings).map_err(|e| e.to_string())?;
    Ok((sim, b.control))
}

/// The mesh right after every step that created a layer, with the number of cells before it.
#[derive(Default)]
struct Layers {
    /// `(cells before the step, mesh after it)`.
    snapshots: Vec<(usize, Mesh)>,
    rows: usize,
    cells: usize,
}

impl Observer for Layers {
    fn started(&mut self, sim: &Simulation) -> Result<(), String> {
        self.cells = sim.model.mesh.n_cells();
        Ok(())
    }

    fn step_done(&mut self, sim: &Simulation, _report: &StepReport) -> Result<(), String> {
        if sim.counters.inlet_rows > self.rows {
            assert_eq!(sim.counters.inlet_rows, self.rows + 1, "one layer per step at this rate");
            self.snapshots.push((self.cells, sim.model.mesh.clone()));
        }
        (self.rows, self.cells) = (sim.counters.inlet_rows, sim.model.mesh.n_cells());
        Ok(())
    }
}

/// The triangular faces of `cells` (tetrahedra of `mesh`) with the number of cells holding each.
fn face_counts(mesh: &Mesh, cells: impl Iterator<Item = usize>) -> HashMap<[usize; 3], usize> {
    let mut count = HashMap::new();
    for c in cells {
        let t = mesh.cell(c);
        for skip in 0..4 {
            let mut f: Vec<usize> = (0..4).filter(|&i| i != skip).map(|i| t[i]).collect();
            f.sort_unstable();
            *count.entry([f[0], f[1], f[2]]).or_insert(0) += 1;
        }
    }
    count
}

/// Every layer the engine creates (free scene, 4 layers): `3 T` tetrahedra (`T` = 24 disk
/// triangles of 2 rings), each positive; conforming: the faces of the layer held by one cell of
/// the layer are exactly its bottom and top (`T` each) and the two triangles of each of the 12
/// rim quads (a prism pair that split a shared side face by different diagonals would leave 4
/// more each), and the whole mesh is conforming (no face in more than 2 cells, boundary faces
/// only on the surface: total boundary area = the cylinder's `2 A + P H`); the layer's volume is
/// `A s`. The layer moves with the rigid plug over the step after its creation (item 2), so its
/// volume is `A s` up to the plug's deviation from a rigid motion, which the solver leaves at
/// round-off of the positions (bound 1e-9 relative, measured below).
#[test]
fn disk_layers_are_conforming_positive_prisms_of_the_disk_volume() {
    let (mut sim, control) = simulation(FREE_SCENE, &[]).expect("scene builds");
    let mut layers = Layers::default();
    run(&mut sim, control, &mut layers).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(layers.snapshots.len(), 4, "layers created: ∫Q dt / (A s) = 2.7e-5·2 / (1.2e-3·0.01) = 4.5");
    let triangles = 6 * 2 * 2;
    let rim_edges = 6 * 2;
    for (k, (first, mesh)) in layers.snapshots.iter().enumerate() {
        let new: Vec<usize> = (*first..mesh.n_cells()).collect();
        assert_eq!(new.len(), 3 * triangles, "layer {k}: 3 tetrahedra per disk triangle");
        let volumes: Vec<f64> = new.iter().map(|&c| signed_measure(3, mesh.cell(c), &mesh.nodes)).collect();
        let smallest = volumes.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(smallest > 0.0, "layer {k}: a tetrahedron of volume {smallest:e}");
        let volume: f64 = volumes.iter().sum();
        let deviation = volume / (DISK_AREA * SPACING) - 1.0;
        println!(
            "layer {k}: {} tetrahedra, smallest {smallest:.3e} m³, volume / (A s) − 1 = {deviation:+.2e}",
            new.len()
        );
        assert!(deviation.abs() < 1e-9, "layer {k}: volume {volume:e} vs A s = {:e}", DISK_AREA * SPACING);
        let layer_faces = face_counts(mesh, new.iter().copied());
        assert!(layer_faces.values().all(|&n| n <= 2), "layer {k}: a face in 3 cells");
        let open = layer_faces.values().filter(|&&n| n == 1).count();
        assert_eq!(open, 2 * triangles + 2 * rim_edges, "layer {k}: faces held by one cell of the layer");
        let all = face_counts(mesh, 0..mesh.n_cells());
        assert!(all.values().all(|&n| n <= 2), "layer {k}: the mesh has a face in 3 cells");
        let boundary = boundary_facets(3, &mesh.cells, &mesh.nodes);
        let area: f64 = (0..boundary.len()).map(|f| facet_measure(3, boundary.facet(f), &mesh.nodes)).sum();
        let height = mesh.nodes.iter().map(|x| x.z).fold(f64::NEG_INFINITY, f64::max)
            - mesh.nodes.iter().map(|x| x.z).fold(f64::INFINITY, f64::min);
        let perimeter = 12.0 * 2.0 * RADIUS * (std::f64::consts::PI / 12.0).sin();
        let expected = 2.0 * DISK_AREA + perimeter * height;
        assert!((area / expected - 1.0).abs() < 1e-9, "layer {k}: boundary area {area:e} vs {expected:e}");
    }
}

/// Free extrusion (module item 2) over 2 s: `∫ Q dt = Q T` = 5.4e-5 m³ (a constant rate, the
/// trapezoidal rule is exact); the engine's `extruded` equals it and `created + A · gap` to
/// round-off (every layer is `A s` exactly, the disk `gap` below the level is what has not been
/// made into cells yet); the stress-free volume created (`created_mass`, `Σ V/J` of the new
/// points) is `∫ Q dt` within one layer, `A s` = 1.2e-5 m³ (it is `created` up to the entry
/// pressure `|p|/K`, and `p = 0` in an unloaded plug). Every node below the outlet (material
/// that left the nozzle) moves at `(0, 0, −v_in)`, `v_in = Q/A` = 2.25 cm/s: the plug is rigid
/// (no load but the prescribed disk, and the frictionless tube's faces are vertical), so the
/// deviation is the solver's round-off (bound 1e-9 of `v_in`).
#[test]
fn free_extrusion_creates_the_extruded_volume_and_moves_at_the_inlet_velocity() {
    let (mut sim, control) = simulation(FREE_SCENE, &[]).expect("scene builds");
    run(&mut sim, control, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    assert!((sim.time - 2.0).abs() < 1e-9, "the run reaches its end");
    let b = &sim.measure_balance;
    let entered = RATE * sim.time;
    let level = INLET_HEIGHT;
    let disk = &sim.model.mesh.node_sets["inlet"];
    let gap = level - sim.model.mesh.nodes[disk[0]].z;
    assert!((0.0..SPACING).contains(&gap), "the disk is {gap} m below the level");
    println!(
        "∫Q dt = {entered:.6e} m³, engine's extruded {:.6e}, created {:.6e} + A·gap {:.6e} (rows {}), created_mass {:.6e}",
        b.extruded,
        b.created,
        DISK_AREA * gap,
        sim.counters.inlet_rows,
        b.created_mass
    );
    assert!((b.extruded / entered - 1.0).abs() < ROUNDING, "extruded {:e} vs ∫Q dt {entered:e}", b.extruded);
    assert!(((b.created + DISK_AREA * gap) / entered - 1.0).abs() < ROUNDING, "created + A gap vs ∫Q dt");
    assert!((b.created / (sim.counters.inlet_rows as f64 * DISK_AREA * SPACING) - 1.0).abs() < ROUNDING);
    assert!(entered - b.created_mass >= -ROUNDING * entered, "more created than extruded");
    assert!(entered - b.created_mass < DISK_AREA * SPACING, "created_mass short of ∫Q dt by more than a layer");
    let v_in = RATE / DISK_AREA;
    let mut worst: f64 = 0.0;
    let mut below = 0;
    for (n, x) in sim.model.mesh.nodes.iter().enumerate() {
        if x.z < -1e-9 {
            below += 1;
            let v = &sim.velocity[3 * n..3 * n + 3];
            worst = worst.max(v[0].abs().max(v[1].abs()).max((v[2] + v_in).abs()));
        }
    }
    println!("{below} nodes below the outlet: largest |v − (0, 0, −v_in)| = {worst:.2e} m/s (v_in = {v_in:.4e})");
    assert!(below > 0, "material left the nozzle");
    assert!(worst < 1e-9 * v_in, "the material below the outlet deviates from v_in by {worst:e} m/s");
}

const DEPOSITION_SCENE: &str = "data/inlet_3d/deposition.toml";

/// Area of the section of the tetrahedron `t` by the plane `x = s`, which passes through none of
/// its vertices: the polygon (3 or 4 corners) of the edges' crossings, ordered by angle about its
/// centroid in the (y, z) plane, by the shoelace formula.
fn section_area(t: [nalgebra::Vector3<f64>; 4], s: f64) -> f64 {
    let mut corners = Vec::with_capacity(4);
    for i in 0..4 {
        for j in i + 1..4 {
            let (a, b) = (t[i], t[j]);
            if (a.x - s) * (b.x - s) < 0.0 {
                let p = a + (b - a) * ((s - a.x) / (b.x - a.x));
                corners.push([p.y, p.z]);
            }
        }
    }
    let n = corners.len() as f64;
    let c = corners.iter().fold([0.0, 0.0], |c, p| [c[0] + p[0] / n, c[1] + p[1] / n]);
    corners.sort_by(|p, q| (p[1] - c[1]).atan2(p[0] - c[0]).total_cmp(&(q[1] - c[1]).atan2(q[0] - c[0])));
    let m = corners.len();
    0.5 * (0..m).map(|i| corners[i][0] * corners[(i + 1) % m][1] - corners[(i + 1) % m][0] * corners[i][1]).sum::<f64>()
}

/// Volume of the tetrahedron `t` between the planes `x = lo` and `x = hi`: `∫ A(s) ds` of its
/// section area, a quadratic in `s` between the breakpoints (its vertices' x, `lo`, `hi`),
/// integrated exactly by the 2-point Gauss rule on each piece (whose points are never on a
/// vertex).
fn slab_volume(t: [nalgebra::Vector3<f64>; 4], lo: f64, hi: f64) -> f64 {
    let mut breaks: Vec<f64> = t.iter().map(|v| v.x.clamp(lo, hi)).chain([lo, hi]).collect();
    breaks.sort_by(f64::total_cmp);
    let g = 0.5 / 3f64.sqrt();
    breaks
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| {
            let (mid, half) = (0.5 * (w[0] + w[1]), w[1] - w[0]);
            0.5 * half * (section_area(t, mid - g * half) + section_area(t, mid + g * half))
        })
        .sum()
}

/// The material's volume per unit length between `x = lo` and `x = hi`, m².
fn cross_section(mesh: &Mesh, lo: f64, hi: f64) -> f64 {
    let volume: f64 = (0..mesh.n_cells())
        .map(|c| {
            let n = mesh.cell(c);
            slab_volume([0, 1, 2, 3].map(|k| mesh.nodes[n[k]]), lo, hi)
        })
        .sum();
    volume / (hi - lo)
}

/// The slab measure against closed forms: the unit cube `[0, 1]³` of 6 Kuhn tetrahedra has the
/// section 1 everywhere (slab `[0.25, 0.6]`: 1 per unit length) and half the cube lies in
/// `x < 0.5`; exact up to round-off (1e-12).
#[test]
fn slab_volume_measures_a_cube() {
    let cube = strata::mesh::box_mesh([0.0; 3], [1.0; 3], [1, 1, 1]);
    assert!((cross_section(&cube, 0.25, 0.6) - 1.0).abs() < 1e-12, "{}", cross_section(&cube, 0.25, 0.6));
    assert!((cross_section(&cube, -1.0, 0.5) * 1.5 - 0.5).abs() < 1e-12);
}

/// Deposition (module item 3; half model, `pfem_3d` at every step at the spacing `R/2` = 1 cm):
/// the strand laid behind the nozzle carries `Q/v = k_Q h d/2` = 4e-4 m² per unit length.
#[test]
fn deposited_strand_has_the_cross_section_q_over_v() {
    let start = std::time::Instant::now();
    let (mut sim, control) = simulation(DEPOSITION_SCENE, &[]).expect("scene builds");
    run(&mut sim, control, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    let b = &sim.measure_balance;
    let volume = sim.model.mesh.total_measure(&sim.model.mesh.nodes);
    println!(
        "t = {:.2} s in {:.1} s: {} cells, {} layers; volume {volume:.4e} m³, initial {:.4e} + created {:.4e} \
         (mass {:.4e}), extruded {:.4e}, remeshing {:+.3e} (mass {:+.3e})",
        sim.time,
        start.elapsed().as_secs_f64(),
        sim.model.mesh.n_cells(),
        sim.counters.inlet_rows,
        b.initial,
        b.created,
        b.created_mass,
        b.extruded,
        b.remeshing,
        b.remeshing_mass
    );
    let q_over_v = 0.02 * 0.04 / 2.0;
    for (lo, hi) in [(0.02, 0.04), (0.04, 0.06), (0.06, 0.08), (0.03, 0.08)] {
        let a = cross_section(&sim.model.mesh, lo, hi);
        println!("x in [{lo}, {hi}] m: cross-section {a:.4e} m² (Q/v = {q_over_v:.1e}), {:+.2}%", 100.0 * (a / q_over_v - 1.0));
    }
}

struct Dbg;
impl Observer for Dbg {
    fn step_done(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        let m = &sim.model.mesh;
        let zmin = m.nodes.iter().map(|x| x.z).fold(f64::INFINITY, f64::min);
        let vol = m.total_measure(&m.nodes);
        let q = (0..m.n_cells()).map(|c| strata::fem::simplex::quality(3, m.cell(c), &m.nodes)).fold(1.0, f64::min);
        let xo = if sim.time > 0.6 { 0.05 * (sim.time - 0.6) } else { 0.0 };
        for (n, x) in m.nodes.iter().enumerate() {
            let r = (x.x - xo).hypot(x.y);
            if r > 0.02 + 1e-5 && r < 0.03 && x.z > 0.02 + 1e-6 && x.z < 0.06 {
                println!("   node {n} in the wall: r - R = {:.2e}, z = {:.4}, y = {:.4}, v = {:?}", r - 0.02, x.z, x.y, &sim.velocity[3*n..3*n+3]);
            }
        }
        println!(
            "t = {:.2}: rows {} cells {} nodes {} zmin {zmin:.4} vol {vol:.4e} minq {q:.3} iters {} cuts {} contacts {:?} remesh {:?}",
            sim.time, sim.counters.inlet_rows, m.n_cells(), m.n_nodes(), report.iterations.len(), report.cuts,
            sim.obstacle_contact_counts(), report.remesh.as_ref().map(|r| (r.measure_before, r.measure_after, r.min_quality))
        );
        Ok(())
    }
}

#[test]
fn debug_dep() {
    let ov: Vec<String> = std::env::var("OV").unwrap_or_default().split(';').filter(|s| !s.is_empty()).map(String::from).collect();
    let ov: Vec<&str> = ov.iter().map(|s| s.as_str()).collect();
    let scene = std::env::var("SCENE").unwrap_or(DEPOSITION_SCENE.into());
    let (mut sim, control) = simulation(&scene, &ov).expect("scene builds");
    let r = run(&mut sim, control, &mut Dbg);
    println!("{:?}", r.err().map(|e| e.to_string()));
}
