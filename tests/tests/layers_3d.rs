//! Layers printed one on the other through the 3D round nozzle, each its own PFEM body tied to
//! the layer below (engine/layers.rs, engine/inlet/fill.rs; the seed paper's section 4), on the
//! half model. Two short layers (`tests/data/layers_3d/two_layers.toml`: 0.08 m each, v = 5 cm/s,
//! d = 4 cm, h = 2 cm, `Q = k_Q v h d/2`; 12 s in the test profile) in the default tier;
//! example 06's three layers in the ignored tier. What can fail:
//!
//! - the force balance of every step: bed, nozzle wall and inlet disk against the weight of all
//!   layers (a tie that leaks force in 3D, a layer left out of gravity);
//! - the mass of every layer against the nozzle's fill plus the inlet integral `∫ Q dt` over the
//!   layer's span (a lost or doubled disk layer, a fill at the wrong place, material cut twice);
//! - the cut: the layer left loses at most the material inside the bore, `A H` (the fill's
//!   volume), and keeps its mass afterwards within the remeshing share;
//! - the new layer starts at the nozzle's new position (its first cells inside the bore there);
//! - the cross-section of every layer behind the nozzle against `Q/v = k_Q h d/2`;
//! - tied vs merged layers (`merge_coincident`): the same masses and layer tops;
//! - the half model against the whole print (`two_layers_full.toml`): half the masses, the same
//!   layer tops.

use nalgebra::Vector3;
use strata::engine::{Observer, RunControl, Simulation, StepReport, run};
use strata_tests::scene_simulation;

const TWO_LAYERS: &str = "data/layers_3d/two_layers.toml";
const TWO_LAYERS_WHOLE: &str = "data/layers_3d/two_layers_full.toml";
const DENSITY: f64 = 2070.0;
const GRAVITY: f64 = 9.81;
/// The half model's rate `Q = k_Q v h d/2` (m³/s), speed `v` (m/s), and the start of the path.
const RATE: f64 = 1.0 * 0.05 * 0.02 * 0.04 / 2.0;
const SPEED: f64 = 0.05;
const START: f64 = 0.6;
/// Layer length of the two-layer scene (m), its change of layer and its end (s).
const LENGTH: f64 = 0.08;
const CHANGE: f64 = START + LENGTH / SPEED;
const END: f64 = START + 2.0 * LENGTH / SPEED;
/// The half disk of the 2-ring `cylinder` mesh (half the inscribed 12-gon `3 R²`), the inlet
/// height `H` and the disk layer's spacing `s`: the fill is `A H`, one disk layer `A s`.
const DISK_AREA: f64 = 3.0 * 0.02 * 0.02 / 2.0;
const INLET_HEIGHT: f64 = 0.02;
const SPACING: f64 = 0.01;
/// The bound on the share of the material the remeshes may change: a regression bound, not an
/// accuracy claim. Most of it is the lip cells removed in the nozzle's wall after every remesh
/// (engine/remesh_obstacles.rs). Measured: 3.2 % on one 0.12 m strand (tests/tests/inlet_3d.rs),
/// 3.9 % on example 06 (three 0.2 m layers, Δt = 0.01 s) and 6.9 % on these two 0.08 m layers at
/// Δt = 0.02 s, whose layer starts and ends are a larger part of the material. The entry
/// compression: new material enters at the inlet's pressure, `|p|/K` ≈ ρ g 4 cm / 65 kPa = 1.2 %
/// (1.6 % measured on the strand).
const REMESHING_SHARE: f64 = 0.08;
const ENTRY_COMPRESSION: f64 = 0.02;

/// Per accepted step: time, `(obstacles + inlet)_z / W`, the layers' stress-free measures and the
/// global remeshing change of the stress-free measure so far.
#[derive(Default)]
struct Record {
    rows: Vec<(f64, f64, Vec<f64>, f64)>,
    /// Per step: the volume extruded that is not yet cells, `A · (level − z_disk)` (the inlet
    /// disk's distance below the inlet level times its area), m³.
    partial_disk: Vec<f64>,
    /// The cells of the new layer right after it started: their centroids.
    new_layer: Vec<Vector3<f64>>,
    layers_started: usize,
}

impl Observer for Record {
    fn step_done(&mut self, sim: &Simulation, _: &StepReport) -> Result<(), String> {
        let (balance, masses) = strata_tests::vertical_balance(sim, DENSITY, GRAVITY);
        self.rows.push((sim.time, balance, masses, sim.measure_balance.remeshing_mass));
        let nozzle = sim.model.process.inlet.as_ref().expect("an inlet");
        let level = nozzle.motion.position_before(sim.time)?.z + INLET_HEIGHT;
        let disk = &sim.model.mesh.node_sets[&nozzle.set];
        let z_disk = disk.iter().map(|&n| sim.model.mesh.nodes[n].z).sum::<f64>() / disk.len() as f64;
        self.partial_disk.push(DISK_AREA * (level - z_disk));
        if sim.counters.layers_started > self.layers_started {
            self.layers_started = sim.counters.layers_started;
            let mesh = &sim.model.mesh;
            let (cells, _) = sim.bodies_of_cells_and_nodes().expect("layer bodies");
            self.new_layer = (0..mesh.n_cells())
                .filter(|&c| cells[c] == self.layers_started)
                .map(|c| mesh.cell(c).iter().map(|&n| mesh.nodes[n]).sum::<Vector3<f64>>() / 4.0)
                .collect();
        }
        Ok(())
    }
}

/// The state of the last step ending at or before `t`.
fn at(rows: &[(f64, f64, Vec<f64>, f64)], t: f64) -> &(f64, f64, Vec<f64>, f64) {
    rows.iter().rev().find(|r| r.0 <= t + 1e-9).expect("a step before t")
}

fn print(scene: &str, overrides: &[&str]) -> (Simulation, Record) {
    let (mut sim, control): (Simulation, RunControl) = scene_simulation(scene, overrides);
    let mut record = Record::default();
    run(&mut sim, control, &mut record).unwrap_or_else(|e| panic!("{scene} runs to its end: {e}"));
    (sim, record)
}

/// Top of body `body` at `x` on the layers' centre line (largest z of its nodes within 5 mm of x
/// and of the plane y = 0), m.
fn top(sim: &Simulation, body: usize, x: f64) -> f64 {
    let (_, nodes) = sim.bodies_of_cells_and_nodes().expect("layer bodies");
    let p = &sim.model.mesh.nodes;
    (0..p.len())
        .filter(|&n| nodes[n] == body && (p[n].x - x).abs() < 0.005 && p[n].y.abs() < 0.005)
        .map(|n| p[n].z)
        .fold(f64::NAN, f64::max)
}

/// Equilibrium, mass per layer, the cut and the new layer's start of the two-layer print.
#[test]
fn two_layers_balance_their_weight_and_mass_and_start_in_the_nozzle() {
    let (sim, record) = print(TWO_LAYERS, &[]);
    let rows = &record.rows;
    assert_eq!(sim.counters.layers_started, 1, "one change of layer");
    // Equilibrium (quasi-static) at every step: the bed, the nozzle wall (its vertical share: the
    // outlet's annulus and the bore's tangent planes) and the inlet disk carry the weight of both
    // layers through the ties. It holds whenever every body's gravity, every support and every
    // tie row (3D rows of T summing to 1) enter the sums, so it checks that bookkeeping, not the
    // physics; Newton's relative tolerance 1e-8 of residuals of the order of the weight.
    for (t, ratio, masses, _) in rows {
        assert!((ratio - 1.0).abs() < 1e-6, "t = {t}: (obstacles + inlet)_z / W = {ratio}, masses {masses:?}");
    }
    // Mass of every layer when the nozzle leaves it, against its fill (the initial half cylinder
    // for layer 1, the fill of the bore for layer 2: `A H` each) plus `∫ Q dt` over its span, less
    // what was extruded but is not yet cells (the inlet disk's distance below the inlet level times
    // `A`, between 0 and `A s`). They differ by the entry compression and the remeshes' share
    // (bounded above; the global remeshing change is asserted within it too).
    let spans = [(0.0, CHANGE), (CHANGE, END)];
    let remeshing = at(rows, END).3;
    for (k, &(from, to)) in spans.iter().enumerate() {
        let step = rows.iter().rposition(|r| r.0 <= to - 1e-6 + 1e-9).expect("a step before the end of the layer");
        let (mass, partial) = (rows[step].2[k], record.partial_disk[step]);
        assert!((-1e-9..=DISK_AREA * SPACING * (1.0 + 1e-9)).contains(&partial), "the disk is {partial:e} m³ below");
        let expected = DISK_AREA * INLET_HEIGHT + RATE * (to - from) - partial;
        let budget = (ENTRY_COMPRESSION + REMESHING_SHARE) * expected;
        eprintln!(
            "layer {}: Σ V/J = {mass:.5e} m³, fill + ∫Q dt − A·gap = {expected:.5e} m³ ({:+.2} %; A·gap = {partial:.2e}), \
             budget ±{budget:.2e}",
            k + 1,
            100.0 * (mass / expected - 1.0)
        );
        assert!((mass - expected).abs() <= budget, "layer {}: {mass:e} vs {expected:e}", k + 1);
    }
    let total: f64 = at(rows, END).2.iter().sum();
    eprintln!("remeshing changed the stress-free volume by {remeshing:.3e} m³ ({:+.2} %)", 100.0 * remeshing / total);
    assert!(remeshing.abs() <= REMESHING_SHARE * total, "remeshing {remeshing:e} of {total:e}");
    // The cut takes from layer 1 only material inside the bore above the outlet: cells with every
    // node in the half cylinder `r ≤ R + δ` between the outlet and the inlet level (convex, so the
    // cells lie in it), at most `π (R + δ)² H / 2` (`δ` the contact's penetration tolerance,
    // 1e-3 of the mean cell size ≈ 1e-5 m, taken as 1e-4 m); and layer 1 keeps its mass afterwards
    // up to what the remeshes change in it (the layer below is remeshed at every step too).
    let (before, after, end) = (at(rows, CHANGE - 1e-6).2[0], at(rows, CHANGE + 0.03).2[0], at(rows, END).2[0]);
    let cut = before - after;
    eprintln!("layer 1: {before:.5e} before the change, {after:.5e} after its cut, {end:.5e} at the end");
    let bore = std::f64::consts::PI * (0.02f64 + 1e-4).powi(2) * INLET_HEIGHT / 2.0;
    assert!((0.0..=bore).contains(&cut), "the cut took {cut:e} m³ of the bore's {bore:e}");
    assert!((end / after - 1.0).abs() < REMESHING_SHARE, "layer 1 changed by {:e} after its cut", end / after - 1.0);
    // Layer 2 starts in the bore at its start, x = 0, 2 cm higher: every centroid of its first
    // cells within the bore r ≤ d/2 and between the new outlet z = 2h and the inlet level.
    assert!(!record.new_layer.is_empty());
    for c in &record.new_layer {
        let r = c.x.hypot(c.y);
        assert!(r <= 0.02 && (0.04 - 0.01..=0.06).contains(&c.z), "a cell of the new layer at {c:?}");
    }
}

/// Tied vs merged layers: the transmission matrix (weak continuity, numerics §11) and
/// `merge_coincident` (the upper layer's surface nodes collocated on the lower surface) impose the
/// same no-slip interface and differ between its nodes. Each layer's stress-free measure must
/// agree within what the remeshes of two slightly different shapes may change
/// ([`REMESHING_SHARE`]; measured 0.07 % and 0.4 %), and the tops of both layers at mid-length on
/// the symmetry plane within a fifth of the spacing (2 mm; measured 0.7 and 0.07 mm).
#[test]
fn tied_and_merged_layers_print_alike_in_3d() {
    let (tied, _) = print(TWO_LAYERS, &[]);
    let (merged, _) = print(TWO_LAYERS, &["nozzle.layer_bodies.tying=\"merge_coincident\""]);
    let (mt, mm) = (tied.body_stress_free_measures(), merged.body_stress_free_measures());
    for k in 0..2 {
        let (a, b) = (top(&tied, k, LENGTH / 2.0), top(&merged, k, LENGTH / 2.0));
        eprintln!("layer {}: Σ V/J {:.5e} vs {:.5e} m³, top at x = L/2 {a:.5} vs {b:.5} m", k + 1, mt[k], mm[k]);
        assert!((mm[k] / mt[k] - 1.0).abs() < REMESHING_SHARE, "layer {}: measures {} vs {}", k + 1, mt[k], mm[k]);
        assert!((a - b).abs() < 0.2 * SPACING, "layer {}: tops {a} vs {b}", k + 1);
    }
}

/// The half model against the whole print: the symmetry plane (contact `symmetry`) stands for the
/// mirror half. Each model's inlet sets most of its layers' mass (`∫ Q dt` with its own `Q`), so
/// the mass check mainly catches material lost through the plane, or cut or remeshed away
/// differently: every layer of the whole print has twice the half model's stress-free measure
/// within [`REMESHING_SHARE`] (the regression bound of tied vs merged; measured 0.04 % and
/// 0.5 %). The shape check is the tops at mid-length on the centre line, the same within a fifth
/// of the spacing (2 mm; measured 0.9 and 0.07 mm): a plane that let go or pushed would move them.
#[test]
fn the_half_model_prints_half_of_the_whole_print() {
    let (half, _) = print(TWO_LAYERS, &[]);
    let (whole, _) = print(TWO_LAYERS_WHOLE, &[]);
    let (mh, mw) = (half.body_stress_free_measures(), whole.body_stress_free_measures());
    for k in 0..2 {
        let (a, b) = (top(&half, k, LENGTH / 2.0), top(&whole, k, LENGTH / 2.0));
        eprintln!(
            "layer {}: 2 Σ V/J {:.5e} (half) vs {:.5e} m³ (whole), top {a:.5} vs {b:.5} m",
            k + 1,
            2.0 * mh[k],
            mw[k]
        );
        assert!((mw[k] / (2.0 * mh[k]) - 1.0).abs() < REMESHING_SHARE, "layer {}: {} vs 2 × {}", k + 1, mw[k], mh[k]);
        assert!((a - b).abs() < 0.2 * SPACING, "layer {}: tops {a} vs {b}", k + 1);
    }
}

/// Example 06, the reference scene of the seed paper's section 4 (three 0.2 m layers, half
/// model), run to its end (ignored: about 5 min; `cargo test --release -p strata-tests --test
/// layers_3d example -- --ignored --nocapture`). Behind the nozzle the strand of every layer has
/// the cross-section `Q/v = k_Q h d/2` = 4e-4 m² (mass conservation along a steady strand: what
/// leaves the nozzle per length of path), at three planes `x` = 0.08, 0.10, 0.12 m in the middle
/// of the layers, within the remeshing share and the entry compression (the budget of the first
/// test). Printed: the section of every layer at each plane, its width (full print: twice the
/// half model's extent in y) and height, and the lowest layer's width once three layers stand.
#[test]
#[ignore]
fn example_06_layers_have_the_cross_section_q_over_v() {
    let (sim, record) = print("../examples/06_three_layers_3d/scene.toml", &[]);
    assert_eq!(sim.counters.layers_started, 2, "three layers");
    let (cells, _) = sim.bodies_of_cells_and_nodes().expect("layer bodies");
    let expected = RATE / SPEED;
    let remeshing = at(&record.rows, f64::INFINITY).3;
    eprintln!("remeshing changed the stress-free volume by {remeshing:.3e} m³");
    for x in [0.08, 0.1, 0.12] {
        let plane = strata::mesh::SlicePlane::new(Vector3::new(x, 0.0, 0.0), Vector3::x(), Vector3::z())
            .expect("a plane across the path");
        for layer in 0..3 {
            let cut = strata::mesh::slice(&sim.model.mesh, &plane, |c| cells[c] == layer).expect("the cut");
            let area = cut.area();
            let ([_, y_max], [z_min, z_max]) = cut.extent().expect("the layer crosses the plane");
            eprintln!(
                "x = {x} m, layer {}: section {area:.4e} m² ({:+.2} % of Q/v), width {:.4} m, height {:.4} m",
                layer + 1,
                100.0 * (area / expected - 1.0),
                2.0 * y_max,
                z_max - z_min
            );
            let budget = ENTRY_COMPRESSION + REMESHING_SHARE;
            assert!((area / expected - 1.0).abs() < budget, "layer {} at x = {x}: {area:e} vs Q/v", layer + 1);
        }
    }
}
