//! The extrusion inlet through the example `examples/02_single_layer_2d` (a slot nozzle of width
//! `d = 4 cm` at standoff `h = 2 cm` printing one layer at `v = 5 cm/s`, `k_Q = 1`, scripted path
//! and rate), run to 4.6 s (~4 s wall):
//!
//! 1. **Inlet mass balance**: the inlet row is pushed down at `v_in = Q/d`, so the area that
//!    entered is `∫ Q dt`; the rate script ramps `Q = k_Q v h` up over 0.2 s and closes at
//!    4.8 s, so `∫_0^t Q dt = Q (t − 0.1 s)` for `0.2 ≤ t < 4.8` (closed form; the run stops at
//!    4.6 s, before the inlet closes, while the nozzle still moves). The engine's
//!    trapezoidal rule is exact for it when the ramp's end falls on a step time. The material's
//!    mass (its stress-free area `Σ V/J`: elastic compression does not change it) must equal the
//!    initial area plus what entered, minus the part still above the inlet row
//!    (`d · (y_level − y_row)`, less than one row `d · s`).
//! 2. **Layer height at `k_Q = 1`**: behind the nozzle, away from the start and from the nozzle,
//!    the layer's top equals the geometric value `h` (the layer carries `Q / v = h` of area per
//!    unit length).

use std::path::Path;
use strata::engine::{Simulation, run};
use strata::scene::{build, load_scene};

const SCENE: &str = "../examples/02_single_layer_2d/scene.toml";
const D: f64 = 0.04;
const H: f64 = 0.02;
const V: f64 = 0.05;
const SPACING: f64 = 0.005;

fn registry() -> strata::plugin::Registry {
    let mut registry = strata_builtin::builtin_registry();
    registry.set_process_scripts(std::sync::Arc::new(strata_script::RhaiProcessScripts));
    registry
}

/// The example run to `end` (s).
fn example(end: f64) -> Simulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(SCENE);
    let scene = load_scene(&path, &[format!("time.end={end}")]).expect("scene parses");
    let dir = path.parent().expect("scene directory");
    let b = build(&scene, SCENE, dir, &registry()).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(b.model, b.plugins, b.settings).expect("simulation");
    run(&mut sim, b.control, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    sim
}

#[test]
fn inlet_mass_balance_and_layer_height() {
    let sim = example(4.6);
    let t = sim.time;
    let q = 1.0 * V * H;
    let entered = q * (t - 0.1);
    let extruded = sim.measure_balance.extruded;
    println!("t = {t} s, ∫Q dt = {entered:.6e} m², engine's extruded area {extruded:.6e}");
    // Trapezoidal rule on a piecewise linear rate whose kinks fall on step times: round-off.
    assert!((extruded - entered).abs() < 1e-9 * entered, "extruded {extruded:e} vs ∫Q dt {entered:e}");

    let mesh = &sim.model.mesh;
    let row = &mesh.node_sets["inlet"];
    let level = 0.02 + 0.02; // outlet height + inlet height (the path keeps y = h)
    let gap = level - mesh.nodes[row[0]].y;
    assert!((0.0..SPACING).contains(&gap), "the inlet row is {gap} m below the inlet level, less than one row");
    let initial = sim.measure_balance.initial;
    let mass = sim.stress_free_measure();
    let expected = initial + entered - D * gap;
    let error = (mass - expected).abs() / entered;
    println!(
        "stress-free area {mass:.6e} m², expected A0 + ∫Q dt − d·gap = {expected:.6e}: relative error {error:.2e}; \
         geometric area {:.6e} (elastic compression {:.2}%)",
        mesh.total_measure(&mesh.nodes),
        100.0 * (1.0 - mesh.total_measure(&mesh.nodes) / mass)
    );
    // Steps keep Σ V/J exactly (V and J both scale by det f), remeshes repair it to round-off
    // (engine/projection.rs): what is left is the Newton tolerance on the increments, far
    // below 1e-6.
    assert!(error < 1e-6, "mass balance error {error:e}");

    // Layer height: the top of the layer in bins of 1 cm between x = 0.05 m and 0.15 m (the
    // nozzle started at x = 0 and is at x = 0.2 m, its rear wall reaches back to x = 0.14 m).
    let mut worst: f64 = 0.0;
    for k in 0..8 {
        let (a, b) = (0.05 + 0.01 * k as f64, 0.06 + 0.01 * k as f64);
        let top = mesh.nodes.iter().filter(|x| x.x >= a && x.x < b).map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
        println!("x in [{a:.2}, {b:.2}): layer top {top:.5} m");
        worst = worst.max((top - H).abs() / H);
    }
    println!("largest deviation of the layer height from h: {:.2}%", 100.0 * worst);
    // The layer is shaped under the nozzle's rear wall (y = h) and then stands: its top is h up
    // to its elastic volume change (the geometric area exceeds the stress-free one by 2.8 %,
    // printed above) and the free-surface particles' offset from the wall's face when they
    // leave it (a fraction of the Newton increment); 5 % bounds both.
    assert!(worst < 0.05, "layer height off by {:.1}%", 100.0 * worst);
}
