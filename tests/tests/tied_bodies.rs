//! Two fresh layers as two PFEM bodies, each remeshed on its own at every step, the upper one
//! tied to the lower one by the transmission matrix (numerics §11): the scene
//! tests/data/tied_layers/scene.toml (a 10 × 2 cm layer on a no-slip bed, an 8 × 2 cm layer on
//! it with a non-matching mesh, Bingham material at a yield stress low enough that both flow).
//!
//! What each test can see fail:
//! - continuity: after every step (20 remeshes of both bodies) the tied nodes lie on the lower
//!   body's surface, no node of the upper body lies inside the lower one, and the tied length
//!   never falls below the upper body's initial base (a gap opening would untie nodes);
//! - equilibrium (quasi-static): the bed carries the weight of both bodies, and the traction the
//!   lower body exerts on the upper one, integrated over the interface (`Σ_a t_a D_aa`), carries
//!   the weight of the upper body alone, which tests the traction output the layer
//!   post-processing uses;
//! - mass: each body keeps its stress-free measure `Σ V/J` through 20 remeshes within 1e-3, which a
//!   single cell lost or given to the other body would exceed;
//! - tied vs merged: the same layers joined by `merge_coincident` (collocation, the nodes on the
//!   lower surface) flow the same way.

use nalgebra::Vector3;
use strata::engine::Simulation;
use strata_tests::scene_simulation;

/// The scene's density and gravity, kg/m³ and m/s².
const DENSITY: f64 = 2070.0;
const GRAVITY: f64 = 9.81;
/// The scene's particle spacing, m.
const SPACING: f64 = 0.005;

fn simulation(overrides: &[&str]) -> Simulation {
    scene_simulation("data/tied_layers/scene.toml", overrides).0
}

/// Distance from `x` to the polyline of the 2D facet set `set`.
fn distance_to_surface(sim: &Simulation, set: &str, x: &Vector3<f64>) -> f64 {
    let mesh = &sim.model.mesh;
    mesh.facet_sets[set]
        .facets
        .chunks_exact(2)
        .map(|f| {
            let (a, b) = (mesh.nodes[f[0]], mesh.nodes[f[1]]);
            let t = ((x - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            (x - (a + (b - a) * t)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The depth by which `x` lies inside a cell of body `body` (its distance to the body's surface),
/// or 0 outside.
fn depth_inside(sim: &Simulation, body: usize, cells: &[usize], x: &Vector3<f64>) -> f64 {
    let mesh = &sim.model.mesh;
    let inside = (0..mesh.n_cells()).filter(|&c| cells[c] == body).any(|c| {
        let p = mesh.cell(c).iter().map(|&n| mesh.nodes[n]).collect::<Vec<_>>();
        let cross = |a: Vector3<f64>, b: Vector3<f64>| (b - a).x * (x - a).y - (b - a).y * (x - a).x;
        cross(p[0], p[1]) > 0.0 && cross(p[1], p[2]) > 0.0 && cross(p[2], p[0]) > 0.0
    });
    if inside { distance_to_surface(sim, "lower.surface", x) } else { 0.0 }
}

/// What one accepted step shows at the interface.
#[derive(Debug)]
struct Interface {
    /// Largest distance of a tied node from the lower surface, m.
    gap: f64,
    /// Largest depth of an upper node inside the lower body, m.
    overlap: f64,
    /// Σ D_aa over the tied nodes, m.
    tied_length: f64,
    /// Σ t_a D_aa, N/m: the force of the lower body on the upper one.
    force: Vector3<f64>,
}

fn interface(sim: &Simulation) -> Interface {
    let (cells, nodes) = sim.bodies_of_cells_and_nodes().expect("named bodies");
    let tractions = sim.interface_tractions();
    let x = &sim.model.mesh.nodes;
    let gap = tractions.iter().map(|t| distance_to_surface(sim, "lower.surface", &x[t.node])).fold(0.0, f64::max);
    let overlap =
        (0..x.len()).filter(|&n| nodes[n] == 1).map(|n| depth_inside(sim, 0, &cells, &x[n])).fold(0.0, f64::max);
    let tied_length = tractions.iter().map(|t| t.area).sum();
    let force = tractions.iter().map(|t| t.traction * t.area).sum();
    Interface { gap, overlap, tied_length, force }
}

/// The upper layer's base, m, and its facet size, m.
const BASE: f64 = 0.08;
const UPPER_FACET: f64 = 0.08 / 12.0;
/// Steps of 0.02 s of the scene (0.4 s: the lower layer spreads by 5 mm on each side).
const STEPS: usize = 20;

#[test]
fn tied_layers_stay_in_contact_and_carry_the_weight_through_remeshes() {
    let mut sim = simulation(&[]);
    let initial = sim.body_stress_free_measures();
    for _ in 0..STEPS {
        sim.advance(0.02).expect("the step converges");
        let i = interface(&sim);
        let masses = sim.body_stress_free_measures();
        let weight_upper = DENSITY * GRAVITY * masses[1];
        let weight = DENSITY * GRAVITY * (masses[0] + masses[1]);
        let bed: Vector3<f64> = sim.obstacle_forces().iter().sum();
        let t = sim.time;
        eprintln!(
            "t = {t:.2} s: gap {:.2e} m, overlap {:.2e} m, tied {:.4} m, F_lower→upper / W_upper = {:.12}, bed / W = {:.12}",
            i.gap,
            i.overlap,
            i.tied_length,
            i.force.y / weight_upper,
            bed.y / weight
        );
        // Continuity. Measured: the tied nodes sink into the lower body by up to 1.9e-4 m = 0.037 h
        // (h = 5 mm), growing over the first 0.3 s and then constant: the standard multiplier's
        // row at the rim of the base averages u_S over a one-sided patch, an O(h |∇u_S|) error of
        // every increment that no gap correction takes back (ties act on increments). 0.05 h
        // bounds it; a node that lost its tie sinks or lifts by its own motion, ~1e-3 m per step.
        assert!(i.gap <= 0.05 * SPACING && i.overlap <= 0.05 * SPACING, "t = {t}: {i:?}");
        // The base stays tied: measured at least BASE − 0.0038 m (a rim node of the base out of
        // contact at one step), growing to 0.091 m as the base spreads; a gap would untie more.
        assert!(i.tied_length >= BASE - UPPER_FACET, "t = {t}: {i:?}");
        // Equilibrium (quasi-static): both to the Newton tolerance (relative 1e-8 of the first
        // residual, which is of the order of the weights); measured 2e-15.
        assert!((i.force.y / weight_upper - 1.0).abs() < 1e-6, "t = {t}: {i:?}, W_upper {weight_upper}");
        assert!((bed.y / weight - 1.0).abs() < 1e-6, "t = {t}: bed {bed:?}, W {weight}");
        assert!(i.force.x.abs() < 1e-6 * weight_upper, "the symmetric stack has no net shear: {i:?}");
    }
    // Mass of each body after 20 remeshes of both: the steps keep Σ V/J by construction
    // (engine/volume.rs), so this bounds what the remeshes of each body lose or gain. Measured
    // −3.7e-5 and −4.7e-5 of the initial measures (boundary nodes removed between nearly
    // collinear edges); 1e-3 sees a single cell lost or doubled (√3 h²/4 = 1.1e-5 m², 0.5–0.7 % of
    // a body), e.g. a remesh that gave a cell to the wrong body or dropped it at the interface.
    let masses = sim.body_stress_free_measures();
    for (m, m0) in masses.iter().zip(&initial) {
        assert!((m / m0 - 1.0).abs() < 1e-3, "{masses:?} from {initial:?}");
    }
}

/// The front of the lower layer on the bed (largest x of its nodes) and the top of the upper
/// layer (largest y of its nodes), m.
fn shape(sim: &Simulation) -> (f64, f64) {
    let (_, nodes) = sim.bodies_of_cells_and_nodes().expect("named bodies");
    let x = &sim.model.mesh.nodes;
    let max = |body: usize, f: fn(&Vector3<f64>) -> f64| {
        (0..x.len()).filter(|&n| nodes[n] == body).map(|n| f(&x[n])).fold(f64::NEG_INFINITY, f64::max)
    };
    (max(0, |p| p.x), max(1, |p| p.y))
}

/// Tied by the transmission matrix or merged by collocation (`merge_coincident`: every tied node
/// at its projection onto the lower surface, the pressure shared), the two layers flow alike.
#[test]
fn transmission_matrix_and_merged_bodies_flow_alike() {
    let run = |overrides: &[&str]| {
        let mut sim = simulation(overrides);
        for _ in 0..STEPS {
            sim.advance(0.02).expect("the step converges");
        }
        shape(&sim)
    };
    let tied = run(&[]);
    let merged = run(&["tying.plugin=\"merge_coincident\""]);
    eprintln!("front, top: tied {tied:?}, merged {merged:?}");
    // Over the run the lower front moves by 6.5 mm and the top sinks by 3.3 mm; the two ties
    // differ in the rim rows and in the pressure tie. Measured: fronts 8e-5 m (0.016 h) apart,
    // tops 5e-7 m; a tenth of a spacing bounds both and is far below the motion.
    assert!((tied.0 - merged.0).abs() < 0.1 * SPACING, "fronts {tied:?} {merged:?}");
    assert!((tied.1 - merged.1).abs() < 0.1 * SPACING, "tops {tied:?} {merged:?}");
}
