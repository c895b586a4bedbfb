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
//! 3. **Deposition** of a strand (`tests/data/inlet_3d/deposition.toml`, the half model: a
//!    sticking bed, `pfem_3d` at every step, the nozzle moving along +x at `v`): the strand behind
//!    the nozzle has the cross-section `Q/v = k_Q h d/2` within the share of material the run
//!    changed by remeshing and entry compression; the inlet and mass balances hold to round-off;
//!    no cell reaches into the moving wall further than a step's relative motion (the full run is
//!    ignored, 50 s; a 0.8 s run checks the wall in the default tier, and that the half model
//!    is half the full one, `deposition_full.toml`).
//! 4. **Bad input** for the round nozzle: a disk off the inlet level, outside the bore, on the
//!    wrong side of the symmetry plane or short of the hexagon's share of the disk,
//!    `[nozzle.layer_bodies]` on a path of one layer, an unknown `nozzle.symmetry`.

use std::collections::HashMap;
use strata::engine::{Observer, RunControl, Simulation, StepReport, run};
use strata::fem::simplex::signed_measure;
use strata::mesh::{Mesh, boundary_facets, facet_measure};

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

/// The scene at `scene` (relative to this crate) with `overrides`, built, or its error.
fn simulation(scene: &str, overrides: &[&str]) -> Result<(Simulation, RunControl), String> {
    strata_tests::try_scene_simulation(scene, overrides)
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
/// The same deposition, full model.
const FULL_DEPOSITION_SCENE: &str = "data/inlet_3d/deposition_full.toml";

/// Half model of the deposition: rate `Q = k_Q v h d/2` (m³/s), nozzle speed `v` (m/s), standoff
/// `h` (the outlet's height, m), and the half disk's area `A = 3 R²/2` (half the 2-ring 12-gon,
/// [`DISK_AREA`]), m².
const HALF_RATE: f64 = 1.0 * SPEED * STANDOFF * 2.0 * RADIUS / 2.0;
const SPEED: f64 = 0.05;
const STANDOFF: f64 = 0.02;
const HALF_DISK_AREA: f64 = DISK_AREA / 2.0;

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

/// Deposition (module item 3; the half model, `pfem_3d` at every step at the spacing `s = R/2`
/// = 1 cm, `tests/data/inlet_3d/deposition.toml`) over 3 s: the nozzle lays 0.12 m of strand at
/// `v` = 5 cm/s after waiting 0.6 s, with `Q = k_Q v h d/2` = 2e-5 m³/s all the time.
///
/// - **Inlet balance**: `extruded = ∫ Q dt = Q T` = 6e-5 m³ and `created + A·gap = extruded` to
///   round-off (as in item 2).
/// - **Mass balance**: the stress-free measure of the final mesh equals `initial + created_mass
///   + remeshing_mass` to round-off (no other process makes or destroys material: the flow is
///   isochoric, `V/J` is kept by the deformation); the remeshing term is reported, not removed.
/// - **The strand's cross-section** behind the nozzle, `∫ A(x) dx / L` over the window
///   `x ∈ [0.04, 0.08]` (one spacing past the start pile, which reaches `R + w` = 3 cm, to one
///   spacing behind the rear wall at `t = T`, `x = 0.12 − R − w` = 0.09) and its 2 cm halves, is
///   `Q/v = k_Q h d/2` = 4e-4 m² within the share of the material that the run did not carry at
///   its entry volume: `|remeshing| / extruded` (cells the remesher added or removed, among them
///   the cells across the nozzle's lip, engine/remesh_obstacles.rs) plus `|created_mass /
///   created − 1|` (the inlet's material enters compressed by its entry pressure and expands in
///   the strand). The polygonal disk adds nothing (`v_in = Q/A` with `A` the polygon's area).
///   This bounds the strand's deviation if the changes spread evenly over the material; a change
///   concentrated in the window could exceed it, which the test would report. Since this
///   tolerance grows with the run's own losses, the remeshing share is itself held below
///   [`REMESHING_SHARE_BOUND`]: a remesher that lost or made material wholesale would otherwise
///   widen the check until it passed.
///
/// Measured (`cargo test -p strata-tests --test inlet_3d deposited -- --ignored --nocapture`,
/// 49 s in the test profile before the remesh speed-ups of docs/performance.md, 10.5 s after
/// them): remeshing −1.93e-6 m³ (−3.2 % of `extruded`, bound 5 %), created_mass / created − 1 = +1.6 %, tolerance 4.8 %; cross-section +2.44 % on
/// [0.04, 0.06], −1.35 % on [0.06, 0.08], +0.55 % on [0.04, 0.08] (and +2.05 % on [0.02, 0.04],
/// in the start's reach); the strand's top behind the nozzle at most 2 mm above the outlet face.
/// Without the removal of the cells across the lip the run failed at `t` = 2.26 s on a cell
/// inverted inside the wall; removing only the cells whose centroid was in the wall, the
/// remesher split the edges of the others into the wall: the strand rose to `z` = 3.8 cm behind
/// the nozzle (the outlet face is at 2 cm), the remeshing term was +1.2e-5 m³ (+20 %) and the
/// cross-section on [0.03, 0.08] +40 %.
/// Largest `|remeshing| / extruded` of the deposition (relative). Not derived: the 3D dam
/// break's remeshes keep their volume within 2e-2 (tests/dam_break_3d.rs) and this run measures
/// 3.2e-2, most of it the cells across the nozzle's lip removed at every remesh; 5e-2 is that
/// measurement with a margin of a half. The failure it is there for is of another size: removing
/// only the cells whose centroid was in the wall made the remeshing term +20 %.
const REMESHING_SHARE_BOUND: f64 = 0.05;

#[test]
#[ignore = "about 10–50 s: cargo test -p strata-tests --test inlet_3d deposited -- --ignored --nocapture"]
fn deposited_strand_has_the_cross_section_q_over_v() {
    let start = std::time::Instant::now();
    let (mut sim, control) = simulation(DEPOSITION_SCENE, &[]).expect("scene builds");
    let mut wall = WallDepth::default();
    run(&mut sim, control, &mut wall).unwrap_or_else(|e| panic!("{e}"));
    assert!((sim.time - 3.0).abs() < 1e-9, "the run reaches its end");
    let b = &sim.measure_balance;
    let volume = sim.model.mesh.total_measure(&sim.model.mesh.nodes);
    let mass = sim.stress_free_measure();
    println!(
        "t = {:.2} s in {:.1} s: {} cells, {} layers, {} cells removed in the obstacles; volume {volume:.4e} m³, \
         initial {:.4e} + created {:.4e} (mass {:.4e}), extruded {:.4e}, remeshing {:+.3e} (mass {:+.3e}); \
         stress-free {mass:.6e}; wall depth {:.2e} m (bound {:.2e})",
        sim.time,
        start.elapsed().as_secs_f64(),
        sim.model.mesh.n_cells(),
        sim.counters.inlet_rows,
        sim.counters.cells_in_obstacles,
        b.initial,
        b.created,
        b.created_mass,
        b.extruded,
        b.remeshing,
        b.remeshing_mass,
        wall.deepest,
        wall.bound,
    );
    let entered = HALF_RATE * sim.time;
    assert!((b.extruded / entered - 1.0).abs() < ROUNDING, "extruded {:e} vs ∫Q dt {entered:e}", b.extruded);
    let level = STANDOFF + INLET_HEIGHT;
    let gap = level - sim.model.mesh.nodes[sim.model.mesh.node_sets["inlet"][0]].z;
    assert!((0.0..SPACING).contains(&gap), "the disk is {gap} m below the level");
    assert!(((b.created + HALF_DISK_AREA * gap) / entered - 1.0).abs() < ROUNDING, "created + A gap vs ∫Q dt");
    let books = b.initial + b.created_mass + b.remeshing_mass;
    assert!((mass / books - 1.0).abs() < ROUNDING, "stress-free measure {mass:e} vs the balance's {books:e}");
    assert!(wall.deepest <= wall.bound, "a cell {:e} m deep in the wall (bound {:e})", wall.deepest, wall.bound);
    let remeshing_share = b.remeshing.abs() / b.extruded;
    assert!(
        remeshing_share <= REMESHING_SHARE_BOUND,
        "the remeshes changed {remeshing_share:.3} of the extruded volume"
    );
    let tolerance = remeshing_share + (b.created_mass / b.created - 1.0).abs();
    let q_over_v = HALF_RATE / SPEED;
    for (lo, hi) in [(0.02, 0.04), (0.04, 0.06), (0.06, 0.08), (0.04, 0.08)] {
        let deviation = cross_section(&sim.model.mesh, lo, hi) / q_over_v - 1.0;
        println!(
            "x in [{lo}, {hi}] m: cross-section / (Q/v) − 1 = {:+.2}% (tolerance {:.2}%)",
            100.0 * deviation,
            100.0 * tolerance
        );
        if lo >= 0.04 {
            assert!(deviation.abs() <= tolerance, "x in [{lo}, {hi}]: cross-section off Q/v by {deviation:+.4}");
        }
    }
}

/// The deepest point of a cell in the nozzle wall after any step (its centroid and edge
/// midpoints), and the largest bound it may have: a remesh leaves no such point deeper than the
/// penetration tolerance `1e-3 h` (engine/remesh_obstacles.rs; `h` the mean cell size, below
/// the spacing `s`), and in the step after it a point moves by at most `Δt max_n |v_n|` and the
/// wall by `Δt v`, so it ends at most `1e-3 s + Δt (v + max_n |v_n|)` deep (the depth is
/// 1-Lipschitz in the position).
#[derive(Default)]
struct WallDepth {
    deepest: f64,
    bound: f64,
    /// The time of the last step's end.
    time: f64,
}

impl Observer for WallDepth {
    fn step_done(&mut self, sim: &Simulation, _report: &StepReport) -> Result<(), String> {
        let wall = sim.model.process.obstacles.iter().find(|o| o.name == "nozzle_wall").ok_or("no nozzle wall")?;
        let offset = wall.offset(sim.time)?;
        let mesh = &sim.model.mesh;
        let mut deepest = f64::NEG_INFINITY;
        for c in 0..mesh.n_cells() {
            let x = mesh.cell(c).iter().map(|&n| mesh.nodes[n]).collect::<Vec<_>>();
            let mut samples = vec![(x[0] + x[1] + x[2] + x[3]) / 4.0];
            (0..4).for_each(|i| samples.extend((i + 1..4).map(|j| (x[i] + x[j]) / 2.0)));
            for p in samples {
                deepest = deepest.max(wall.shape.nearest_face(&(p - offset), 3).depth);
            }
        }
        let speed =
            sim.velocity.chunks(3).map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(0.0, f64::max);
        let bound = 1e-3 * SPACING + (sim.time - self.time) * (SPEED + speed);
        if deepest > self.deepest {
            (self.deepest, self.bound) = (deepest, bound);
        }
        if deepest > bound {
            return Err(format!("t = {}: a cell {deepest:e} m deep in the wall, bound {bound:e}", sim.time));
        }
        self.time = sim.time;
        Ok(())
    }
}

/// The default-tier part of item 3: the deposition until the nozzle has moved 1 cm (`t` = 0.8 s,
/// where the material has reached the bed and flows out round the lip), in the half model and
/// the full one (`deposition_full.toml`: the whole cylinder, no symmetry plane, `Q = k_Q v h d`).
///
/// - No cell reaches into the wall deeper than [`WallDepth`]'s bound after any step (half model).
///   Before the cells across the lip were removed, the depth grew with the nozzle's travel:
///   1.75e-3 m at 0.7 s, 3.4e-3 m at 0.8 s (bound about 1.1e-3 m).
/// - The half model is half the full one: it creates half the volume to round-off (the same
///   rows, each of half the area), and the stress-free volume of what it created (the entry
///   compression `∫ p/K`) is half the full model's within the difference of the two runs'
///   remeshing terms of the stress-free volume (the remeshes of the two meshes are not mirror
///   images of each other, and they change the flow the inlet pushes against). A half model that
///   extruded through the whole disk's area, or at the whole rate, would be off by `created`.
///
/// Measured (`cargo test -p strata-tests --test inlet_3d the_nozzle_wall -- --nocapture`, 15 s):
/// deepest point in the wall 1.09e-4 m (bound 1.11e-3 m), 329 cells removed in the obstacles
/// (470 in the full model); half − full/2: created_mass −4.9e-9 m³ against the bound 1.59e-7 m³;
/// the volumes 2.191e-5 and 2.208e-5 m³ (the remeshing terms −1.82e-6 and −1.66e-6); the bed's
/// vertical force 0.934 and 0.932 N, the wall's drag along x 0.277 and 0.280 N (not asserted).
#[test]
fn the_nozzle_wall_stays_out_of_the_cells_and_the_half_model_is_half_the_full_one() {
    let short = |scene: &str, wall: &mut WallDepth| {
        let (mut sim, control) = simulation(scene, &["time.end=0.8"]).expect("scene builds");
        run(&mut sim, control, wall).unwrap_or_else(|e| panic!("{e}"));
        assert!((sim.time - 0.8).abs() < 1e-9, "the run reaches its end");
        let b = &sim.measure_balance;
        let volume = sim.model.mesh.total_measure(&sim.model.mesh.nodes);
        println!(
            "{scene}: {} cells removed in the obstacles; deepest point in the wall {:.2e} m (bound then {:.2e}); \
             volume {volume:.4e}, created {:.4e} (mass {:.6e}), remeshing {:+.3e} (mass {:+.3e}), bed force {:?}, \
             wall force {:?}",
            sim.counters.cells_in_obstacles,
            wall.deepest,
            wall.bound,
            b.created,
            b.created_mass,
            b.remeshing,
            b.remeshing_mass,
            sim.obstacle_forces()[0].as_slice(),
            sim.obstacle_forces()[1].as_slice()
        );
        assert!(sim.counters.cells_in_obstacles > 0, "no cell across the lip: the case tests nothing");
        sim
    };
    let half = short(DEPOSITION_SCENE, &mut WallDepth::default());
    let (h, f) = (&half.measure_balance, &short(FULL_DEPOSITION_SCENE, &mut WallDepth::default()).measure_balance);
    assert!((h.extruded / (HALF_RATE * half.time) - 1.0).abs() < ROUNDING, "extruded {:e}", h.extruded);
    assert!(
        (h.created / (f.created / 2.0) - 1.0).abs() < ROUNDING,
        "created {:e} vs full/2 {:e}",
        h.created,
        f.created / 2.0
    );
    let entry = h.created_mass - f.created_mass / 2.0;
    let bound = (h.remeshing_mass - f.remeshing_mass / 2.0).abs();
    println!("half − full/2: created_mass {entry:+.2e} m³, bound {bound:.2e}");
    assert!(entry.abs() <= bound, "created_mass: half − full/2 = {entry:e}, remeshing terms differ by {bound:e}");
}

/// Bad input for the 3D nozzle (module item 4), on the deposition scene with one override each:
/// every message names the key and what is allowed.
#[test]
fn bad_round_nozzle_settings_are_errors() {
    let error = |overrides: &[&str]| simulation(DEPOSITION_SCENE, overrides).err().expect("an error");
    // The disk 5 mm below the inlet level z = 0.02 + 0.015.
    let e = error(&["nozzle.inlet_height=0.015"]);
    assert!(e.contains("`nozzle.inlet_set` = \"top\"") && e.contains("inlet_height = 0.035"), "{e}");
    // A disk of radius 2.5 cm in the bore of radius 2 cm.
    let e = error(&["mesh.radius=0.025"]);
    assert!(e.contains("`nozzle.inlet_set`") && e.contains("within the bore r ≤ d/2 = 0.02"), "{e}");
    // The whole disk in the half model: nodes at y < 0.
    let e = error(&["mesh.half=false"]);
    assert!(e.contains("`nozzle.inlet_set`") && e.contains("and y ≥ origin[1]"), "{e}");
    // A disk of radius 1.5 cm: 3 (1.5 cm)²/2 = 3.375e-4 m² over π (2 cm)²/2 = 6.283e-4 m², 0.537 of the
    // half disk.
    let e = error(&["mesh.radius=0.015"]);
    assert!(e.contains("0.537 of the half disk") && e.contains("at least the inscribed hexagon's 0.827"), "{e}");
    // Layer bodies (with the tying they need) on a path of one layer.
    let e = error(&["effects.tying=true", "nozzle.layer_bodies={tying=\"transmission_matrix\"}"]);
    assert!(e.contains("`nozzle.layer_bodies`") && e.contains("the nozzle path has one layer"), "{e}");
    let e = error(&["nozzle.symmetry=\"x\""]);
    assert!(e.contains("`nozzle.symmetry` = \"x\"") && e.contains("allowed is \"y\""), "{e}");
}
