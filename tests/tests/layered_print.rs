//! Example 04 (examples/04_three_layers_2d): three layers printed one on the other, each its own
//! PFEM body tied to the layer below (engine/layers.rs), run to its end (15 s in the test
//! profile). What can fail: the force balance of every step (bed, walls and inlet against the
//! weight of all layers: a tie that leaked force or a layer outside the gravity sum), the mass
//! of every layer against the inlet integral of the rate script (a lost or doubled row, material
//! cut or created twice), the mass of a layer once left (a remesh or cut that eats the layer
//! below), and the sign of the substrate's deformation.

use strata::engine::{Observer, RunControl, Simulation, StepReport, run};
use strata_tests::scene_simulation;

const DENSITY: f64 = 2070.0;
const GRAVITY: f64 = 9.81;

fn simulation(overrides: &[&str]) -> (Simulation, RunControl) {
    scene_simulation("../examples/04_three_layers_2d/scene.toml", overrides)
}

/// Example 04's slot (d × inlet height), its row spacing, the rate `Q = k_Q v h` and its ramp.
const SLOT_AREA: f64 = 0.04 * 0.02;
const SLOT_WIDTH: f64 = 0.04;
const ROW_SPACING: f64 = 0.005;
const RATE: f64 = 1.0 * 0.05 * 0.02;
const RAMP: f64 = 0.2;
/// The instants the nozzle changes layer and the end of the print, s.
const CHANGES: [f64; 2] = [4.8, 8.8];
const END: f64 = 12.8;

/// `∫_0^t Q dt` of example 04's rate (rate.rhai: ramped linearly over 0.2 s), m².
fn extruded(t: f64) -> f64 {
    if t <= RAMP { RATE * t * t / (2.0 * RAMP) } else { RATE * (t - RAMP / 2.0) }
}

/// Height of body `body`'s top at `x` (largest y of its nodes within 3 mm of x), m.
fn height(sim: &Simulation, body: usize, x: f64) -> f64 {
    let (_, nodes) = sim.bodies_of_cells_and_nodes().expect("layer bodies");
    let p = &sim.model.mesh.nodes;
    (0..p.len()).filter(|&n| nodes[n] == body && (p[n].x - x).abs() < 0.003).map(|n| p[n].y).fold(f64::NAN, f64::max)
}

/// Per accepted step: the time, the vertical force balance `(obstacles + inlet)_y / W`, the
/// bodies' stress-free measures and the height of layer 1 at mid-length.
#[derive(Default)]
struct Record {
    rows: Vec<(f64, f64, Vec<f64>, f64)>,
}

impl Observer for Record {
    fn step_done(&mut self, sim: &Simulation, _: &StepReport) -> Result<(), String> {
        let (balance, masses) = strata_tests::vertical_balance(sim, DENSITY, GRAVITY);
        self.rows.push((sim.time, balance, masses, height(sim, 0, 0.1)));
        Ok(())
    }
}

/// The state of the last step ending at or before `t`.
fn at(rows: &[(f64, f64, Vec<f64>, f64)], t: f64) -> &(f64, f64, Vec<f64>, f64) {
    rows.iter().rev().find(|r| r.0 <= t + 1e-9).expect("a step before t")
}

fn print(overrides: &[&str]) -> Record {
    let (mut sim, control) = simulation(overrides);
    let mut record = Record::default();
    run(&mut sim, control, &mut record).expect("example 04 runs to its end");
    record
}

/// Equilibrium, mass and the substrate's deformation of the three-layer print.
#[test]
fn three_layers_balance_their_weight_and_mass_and_settle_the_first_layer() {
    let record = print(&[]);
    let rows = &record.rows;
    // Equilibrium (quasi-static) at every step: the bed, the nozzle walls and the inlet row carry
    // the weight of all layers, through the ties. A converged step satisfies this whenever every
    // body's gravity, every support and every tie row (rows of T summing to 1) enter the sums, so
    // it checks that bookkeeping (a body left out of the gravity or the supports, a tie that loses
    // force), not the physics. Newton's tolerance (relative 1e-8 of residuals of the order of the
    // weight); measured 1e-15.
    for (t, ratio, masses, _) in rows {
        assert!((ratio - 1.0).abs() < 1e-6, "t = {t}: (obstacles + inlet)_y / W = {ratio}, masses {masses:?}");
    }
    // Mass of every layer when the nozzle leaves it, against the slot's initial material plus
    // the inlet integral over the layer's span, ∫ Q dt (rate.rhai, in closed form). The two
    // differ by the inlet row's partial strip (below d·s, not yet cells) and the inlet's
    // compression, which makes the stress-free measure of new cells larger by |p|/K ≈ 1 % (p ≈
    // −ρ g 4 cm at the inlet, K = 65 kPa), and by the remeshes (−4e-5 over the print).
    let spans = [(0.0, CHANGES[0]), (CHANGES[0], CHANGES[1]), (CHANGES[1], END)];
    for (k, &(from, to)) in spans.iter().enumerate() {
        let mass = at(rows, to - 1e-6).2[k];
        let expected = SLOT_AREA + extruded(to) - extruded(from);
        eprintln!("layer {}: Σ V/J = {mass:.6e} m², slot + ∫Q dt = {expected:.6e} m²", k + 1);
        assert!((mass - expected).abs() <= SLOT_WIDTH * ROW_SPACING + 0.015 * expected, "layer {}", k + 1);
    }
    // The layers below keep their mass once left (the cut is the only loss, at the change).
    let (after_cut, end) = (at(rows, CHANGES[0] + 0.03).2[0], at(rows, END).2[0]);
    assert!((end / after_cut - 1.0).abs() < 1e-3, "layer 1: {after_cut} after its cut, {end} at the end");
    // The first layer at mid-length (x = 0.1 m) once one, two and three layers are printed: the
    // layers above compress it. Measured: 20.07, 20.00 and 19.94 mm (the substrate yields in part
    // under the nozzle: tests/tests/layer_post.rs).
    let [h1, h2, h3] = [CHANGES[0] - 1e-6, CHANGES[1] - 1e-6, END].map(|t| at(rows, t).3);
    eprintln!("layer 1 at x = 0.1 m: {h1:.5} m, {h2:.5} m, {h3:.5} m after 1, 2, 3 layers");
    assert!(h2 < h1 && h3 < h2, "heights {h1} {h2} {h3}");
}

/// The layer change of `study_base.toml` (the built-in straight path) falls on a step boundary,
/// t = 4.0 s = 200 steps of 0.02 s. The wall velocity after the first step of layer 2 was taken
/// from `t_{n+1} − h`, which round-off put just before the jump: the walls seemed to move the
/// whole jump back (−9.95 m/s), the contact nodes took that velocity, and the next step inverted
/// the new layer's cells at every step size (3 cuts, then a numerical failure at 4.0225 s).
#[test]
fn a_layer_change_on_a_step_boundary_starts_the_next_layer_cleanly() {
    let (mut sim, control) = scene_simulation("../examples/04_three_layers_2d/study_base.toml", &["time.end=4.5"]);
    run(&mut sim, control, &mut ()).expect("the print runs into its second layer");
    assert_eq!(sim.counters.cuts, 0, "no step needed a cut");
    assert_eq!(sim.counters.layers_started, 1);
}

/// The state of a two-layer print at its end: each layer's stress-free measure, the top of each
/// layer at mid-length, and the bed's vertical reaction over the weight.
struct PrintEnd {
    masses: Vec<f64>,
    tops: [f64; 2],
    bed_over_weight: f64,
}

/// Two 0.1 m layers of `study_base.toml` (4 s; 6 s in the test profile) with the layers tied by
/// `tying`.
fn two_layers_tied_by(tying: &str) -> PrintEnd {
    let tying = format!("nozzle.layer_bodies.tying={tying}");
    let overrides = ["nozzle.layers=2", "nozzle.length=0.1", "time.end=4.0", &tying];
    let (mut sim, control) = scene_simulation("../examples/04_three_layers_2d/study_base.toml", &overrides);
    run(&mut sim, control, &mut ()).expect("two layers print");
    let masses = sim.body_stress_free_measures();
    let weight = DENSITY * GRAVITY * masses.iter().sum::<f64>();
    let bed = sim.obstacle_forces()[0].y;
    PrintEnd { tops: [height(&sim, 0, 0.05), height(&sim, 1, 0.05)], masses, bed_over_weight: bed / weight }
}

/// Tied vs merged layers (the "agreeing where they should"): the transmission matrix
/// (weak continuity, numerics §11) and `merge_coincident` (pointwise collocation of the upper
/// layer's surface nodes on the lower surface) impose the same no-slip interface and differ only
/// between the nodes of the interface. What must agree:
/// - each layer's stress-free measure: the inlet and the cut are the same, and a tie moves no
///   material; they may differ by what the remeshes of two slightly different shapes report,
///   below 0.5 % (a cell of 5 mm × 2.5 mm in a layer of 2.4e-3 m² is 0.5 %);
/// - the tops of both layers at mid-length, within a tenth of the row spacing (0.5 mm): the shapes
///   differ by the interface's position between its nodes, which tests/tests/tied_bodies.rs
///   measured to drift 0.037 h at most.
///
/// Measured: measures 7e-5 apart, tops 0.06 and 0.07 mm. Not compared: the bed's reaction at the
/// end, 1.136 and 1.150 times the weight. Beyond the weight it holds the extrusion push under
/// the nozzle, which depends on the flow within a cell of the interface, and nothing independent
/// bounds that difference (both balance their weight at every step:
/// `three_layers_balance_their_weight_and_mass_and_settle_the_first_layer`).
#[test]
fn tied_and_merged_layers_print_alike() {
    let tied = two_layers_tied_by("transmission_matrix");
    let merged = two_layers_tied_by("merge_coincident");
    for (name, p) in [("transmission_matrix", &tied), ("merge_coincident", &merged)] {
        eprintln!(
            "{name}: Σ V/J = {:.5e} {:.5e} m², tops at x = 0.05 m {:.5} {:.5} m, bed / weight {:.4}",
            p.masses[0], p.masses[1], p.tops[0], p.tops[1], p.bed_over_weight
        );
    }
    for k in 0..2 {
        let change = merged.masses[k] / tied.masses[k] - 1.0;
        assert!(change.abs() < 5e-3, "layer {}: measure differs by {change:e}", k + 1);
        let gap = merged.tops[k] - tied.tops[k];
        assert!(gap.abs() < 0.1 * ROW_SPACING, "layer {}: top differs by {gap:e} m", k + 1);
    }
}
