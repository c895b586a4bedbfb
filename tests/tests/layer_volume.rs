//! The printed layer of example 02 is compressed by its weight and by the nozzle, so it must end
//! *smaller* than its stress-free measure, by what its pressure says: for the log-strain law
//! `p = K ln J_e`, so the area of the layer against its stress-free area (the mass over `ρ0`,
//! which the volume state carries) is `ln(A / A_0) ≈ ⟨p/K⟩`, the area mean of the nodal pressure
//! over the bulk modulus. The two sides are independent quantities: `A_0 = Σ_c A_c/J_c` comes
//! from the volume state that the steps and remeshes carry (engine/volume.rs, projection.rs),
//! `⟨p⟩` from the momentum balance; before the total pressure law (fem/mixed_up.rs) they
//! disagreed in sign (+0.13 % against −1.3 %).
//!
//! A stiffer `K` (ten times) keeps the pressure (the weight and the nozzle set it) and divides the
//! volume change by ten: the size scales as `1/K`, which the test also checks.

use std::path::Path;
use strata::engine::{Simulation, run};
use strata::scene::{build, load_scene, scene_dir};

/// Example 02's bulk modulus at deposition, Pa.
const K0: f64 = 65.08e3;
/// Example 02's shear modulus at deposition, Pa.
const G0: f64 = 30.04e3;
/// Example 02's density, kg/m³.
const DENSITY: f64 = 2070.0;
/// Example 02's particle spacing, m.
const SPACING: f64 = 0.005;

/// Example 02's layer at its end, for the bulk modulus `k`: `ln(A/A_0)`, the area mean `⟨ln J⟩`
/// and the pressure's prediction `⟨p/K⟩`.
fn layer_volume_change(k: f64) -> (f64, f64, f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/02_single_layer_2d/scene.toml");
    let overrides = [format!("materials.concrete.parameters.bulk_modulus={k}"), "output.every=0".to_string()];
    let scene = load_scene(&path, &overrides).expect("example 02 loads");
    let mut registry = strata_builtin::builtin_registry();
    registry.set_process_scripts(std::sync::Arc::new(strata_script::RhaiProcessScripts));
    let built = build(&scene, "scene.toml", &scene_dir(&path), &registry).expect("builds");
    let mut sim = Simulation::new(built.model, built.plugins, built.settings).expect("valid model");
    run(&mut sim, built.control, &mut ()).expect("example 02 runs to its end");
    let mesh = &sim.model.mesh;
    let (mut area, mut stress_free, mut log_j, mut pressure_over_k) = (0.0, 0.0, 0.0, 0.0);
    for c in 0..mesh.n_cells() {
        let a = mesh.cell_measure(c, &mesh.nodes);
        let p = mesh.cell(c).iter().map(|&n| sim.pressure[n]).sum::<f64>() / mesh.cell(c).len() as f64;
        area += a;
        stress_free += a / sim.jacobian[c];
        log_j += a * sim.jacobian[c].ln();
        pressure_over_k += a * p / k;
    }
    ((area / stress_free).ln(), log_j / area, pressure_over_k / area)
}

#[test]
fn the_compressed_layer_loses_the_volume_its_pressure_says() {
    for k in [K0, 10.0 * K0] {
        let (change, log_j, predicted) = layer_volume_change(k);
        eprintln!("K = {k:.4e} Pa: ln(A/A0) = {change:.4e}, <ln J> = {log_j:.4e}, <p/K> = {predicted:.4e}");
        // Compressed: the layer is smaller than its stress-free measure.
        assert!(predicted < 0.0 && change < 0.0, "K = {k}: ln(A/A0) = {change:e}, <p/K> = {predicted:e}");
        // The size: the law holds in the weak nodal sense up to the stabilisation's volume
        // offset, of the pressure's departure from linear across a cell over G (at most
        // `ρ0 g h / G = 3.4e-3` here), which sums to zero with the nodal weights of the pressure
        // law but not exactly with the area weights of the cells. That part does not shrink with
        // K. Bound: 1 % of the value (the aging of K over the 4.8 s, modulus rate 2.6e-4/s, is
        // 0.13 %) plus 5 % of the offset scale (1.7e-4). Measured 8.7e-5 (K0, 0.8 % of the value)
        // and 6.5e-5 (10 K0, 8 % of it); 1.45e-4 and 7.9e-5 before the stabilisation was made
        // consistent.
        let offset_scale = DENSITY * 9.81 * SPACING / G0;
        let bound = 0.01 * predicted.abs() + 0.05 * offset_scale;
        assert!(
            (log_j - predicted).abs() < bound,
            "K = {k}: <ln J> = {log_j:e} against <p/K> = {predicted:e} (bound {bound:e})"
        );
    }
}
