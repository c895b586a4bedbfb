//! The extrusion inlet of the 2D slot nozzle (numerics §12: `Q = k_Q v h` per unit depth, inlet
//! velocity `Q/d`), checked on the mesh against closed forms:
//!
//! 1. **The rate follows the nozzle's speed** (`tests/data/inlet_speed/`: no rate script, the path
//!    moves 0.1 m at 5 cm/s, rests 0.5 s, then moves 0.12 m at 10 cm/s; `d = 4 cm`, `h = 2 cm`,
//!    `k_Q = 1`): the layer carries the area `k_Q h` per unit length on both stretches (the rate
//!    frozen at the first speed would put `h/2` on the fast one), nothing enters during the dwell,
//!    and the inlet row has moved `∫ Q dt / d = k_Q h L / d` (`L` the length travelled).
//! 2. **The example** `examples/02_single_layer_2d` (scripted rate `ramp(0, 4.8, 0.2, Q)`,
//!    `Q = k_Q v h` at `v = 5 cm/s`, so `∫_0^t Q dt = Q (t − 0.1 s)` for `0.2 ≤ t < 4.8`), run to
//!    4.6 s: the inlet row's position, the layer's area per unit length and height, the mesh area.
//! 3. Ambiguous nozzle settings are errors naming the keys.
//!
//! Two measures of "what entered": the inlet row's position in the mesh (it moves down by
//! `∫ Q dt / d` relative to the nozzle and a strip of cells `s` high is created each time it is
//! `s` below the inlet level, so `∫ Q dt = d (rows · s + gap)` with `gap` the row's distance below
//! the level), and the mesh's area, which also holds the material's elastic volume change.

use strata::engine::{Observer, RunControl, Simulation, StepReport, run};

const EXAMPLE: &str = "../examples/02_single_layer_2d/scene.toml";
const SPEED_SCENE: &str = "data/inlet_speed/scene.toml";
/// Slot width `d`, standoff `h` and row spacing `s` of both scenes, m.
const D: f64 = 0.04;
const H: f64 = 0.02;
const SPACING: f64 = 0.005;
/// Inlet level: outlet height + inlet height (both paths keep y = h), m.
const LEVEL: f64 = 0.04;
/// Bulk modulus at deposition `K0` and density of the fresh concrete of both scenes (its moduli
/// only grow with age), Pa and kg/m³.
const BULK_MODULUS: f64 = 65.08e3;
const DENSITY: f64 = 2070.0;
/// Layer area per unit length: 1 %. The layer's elastic volume change under its own weight is at
/// most `ρ g h / K0` = 0.62 %, and the material relaxing from the slot's pressure when it leaves the
/// nozzle adds what is measured (+0.5 % at most, printed); a wrong rate (−50 % on the fast stretch
/// with the rate frozen at the first speed) or a lost surface particle (a cell `√3 s²/4` ≈
/// 1.1e-5 m², 1.4 % of a 4 cm window's 8e-4 m²) exceeds it.
const AREA_PER_LENGTH_TOLERANCE: f64 = 0.01;
/// Round-off of a sum of a few hundred increments of one sign (relative).
const ROUNDING: f64 = 1e-9;

/// The scene at `scene` (relative to this crate) with `overrides`, built, or its error.
fn simulation(scene: &str, overrides: &[&str]) -> Result<(Simulation, RunControl), String> {
    strata_tests::try_scene_simulation(scene, overrides)
}

/// Distance of the inlet row below the inlet level, m.
fn gap(sim: &Simulation) -> f64 {
    let mesh = &sim.model.mesh;
    LEVEL - mesh.nodes[mesh.node_sets["inlet"][0]].y
}

/// The mesh's area, m² per unit depth.
fn area(sim: &Simulation) -> f64 {
    sim.model.mesh.total_measure(&sim.model.mesh.nodes)
}

/// Area of the triangle `abc` between the vertical lines `x = lo` and `x = hi` (the triangle
/// clipped by both half-planes, Sutherland–Hodgman, then the shoelace formula).
fn clipped_area(triangle: [[f64; 2]; 3], lo: f64, hi: f64) -> f64 {
    let mut polygon = triangle.to_vec();
    for (bound, below) in [(lo, false), (hi, true)] {
        let inside = |p: &[f64; 2]| if below { p[0] <= bound } else { p[0] >= bound };
        let mut clipped = Vec::new();
        for i in 0..polygon.len() {
            let (p, q) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            if inside(&p) {
                clipped.push(p);
            }
            if inside(&p) != inside(&q) {
                let s = (bound - p[0]) / (q[0] - p[0]);
                clipped.push([bound, p[1] + s * (q[1] - p[1])]);
            }
        }
        polygon = clipped;
    }
    let n = polygon.len();
    0.5 * (0..n).map(|i| polygon[i][0] * polygon[(i + 1) % n][1] - polygon[(i + 1) % n][0] * polygon[i][1]).sum::<f64>()
}

/// Area of material per unit length between `x = lo` and `x = hi`, m²/m.
fn area_per_length(sim: &Simulation, lo: f64, hi: f64) -> f64 {
    let mesh = &sim.model.mesh;
    let total: f64 = (0..mesh.n_cells())
        .map(|c| {
            let n = mesh.cell(c);
            let x = |k: usize| [mesh.nodes[n[k]].x, mesh.nodes[n[k]].y];
            clipped_area([x(0), x(1), x(2)], lo, hi)
        })
        .sum();
    total / (hi - lo)
}

/// Checks `∫ Q dt` (closed form `entered`) against the inlet row and the mesh area, and returns
/// the relative deviation of the mesh area from the balance.
fn check_balance(sim: &Simulation, entered: f64) -> f64 {
    let gap = gap(sim);
    // A strip is created at the start of the step after the row reaches one spacing down.
    assert!((0.0..=SPACING * (1.0 + ROUNDING)).contains(&gap), "the inlet row is {gap} m below the inlet level");
    let from_row = D * (sim.counters.inlet_rows as f64 * SPACING + gap);
    println!(
        "t = {:.2} s: ∫Q dt = {entered:.6e} m², from the inlet row d (rows s + gap) = {from_row:.6e}, engine's {:.6e}",
        sim.time, sim.measure_balance.extruded
    );
    // The row's nodes are prescribed: its position is the sum of the increments, to round-off.
    assert!((from_row - entered).abs() <= ROUNDING * entered, "row: {from_row:e} vs ∫Q dt {entered:e}");
    // Mesh area against the balance A0 + ∫Q dt − d·gap: they differ by the elastic volume change,
    // |ln J_e| = |p|/K ≤ max|p|/K0 everywhere (the pressure in the slot reaches several kPa, so
    // this bound is loose; the area per length of the layer is the sharp check).
    let expected = sim.measure_balance.initial + entered - D * gap;
    let a = area(sim);
    let deviation = a / expected - 1.0;
    let bound = sim.pressure.iter().fold(0.0f64, |m, p| m.max(p.abs())) / BULK_MODULUS;
    println!(
        "mesh area {a:.6e} m², A0 + ∫Q dt − d·gap = {expected:.6e}: {deviation:+.3e} (bound max|p|/K0 = {bound:.3e})"
    );
    assert!(deviation.abs() <= bound, "mesh area off the balance by {deviation:e}, beyond max|p|/K0 = {bound:e}");
    deviation
}

/// The measures of the run at each accepted step.
#[derive(Default)]
struct Trace {
    /// `(t, engine's ∫Q dt, rows created, mesh area + d·gap)`.
    steps: Vec<(f64, f64, usize, f64)>,
}

impl Observer for Trace {
    fn step_done(&mut self, sim: &Simulation, _report: &StepReport) -> Result<(), String> {
        self.steps.push((sim.time, sim.measure_balance.extruded, sim.counters.inlet_rows, area(sim) + D * gap(sim)));
        Ok(())
    }
}

#[test]
fn rate_follows_the_nozzle_speed_through_a_dwell_and_a_speed_change() {
    let (mut sim, control) = simulation(SPEED_SCENE, &[]).expect("scene builds");
    let mut trace = Trace::default();
    run(&mut sim, control, &mut trace).unwrap_or_else(|e| panic!("{e}"));
    let kh = 1.0 * H;
    assert!((sim.time - 3.7).abs() < 1e-9, "the run reaches the end of the path");

    // The dwell, 2.0–2.5 s: the strip due from the last moving step is created at its first step
    // (the row was a whole spacing down); after that nothing enters. A rate that did not follow
    // the speed would add Q · 0.5 s = 5e-4 m² (2.5 strips); the material's creep at rest is what
    // remains, so a tenth of a strip bounds the growth.
    let dwell: Vec<_> = trace.steps.iter().filter(|s| s.0 > 2.0 + 0.01 && s.0 < 2.5 + 1e-9).collect();
    let (first, last) = (dwell[0], dwell[dwell.len() - 1]);
    println!(
        "dwell {:.2}–{:.2} s: engine's ∫Q dt {:.6e} → {:.6e}, rows {} → {}, area + d·gap {:.6e} → {:.6e} m²",
        first.0, last.0, first.1, last.1, first.2, last.2, first.3, last.3
    );
    // The step times are sums of dt: a dwell edge may be missed by a few ulp of time.
    let start = trace.steps.iter().find(|s| (s.0 - 2.0).abs() < 1e-9).expect("a step ending at 2 s").1;
    let entered = dwell.iter().map(|s| (s.1 - start).abs()).fold(0.0, f64::max);
    assert!(entered <= ROUNDING * kh * 0.22, "∫Q dt grows by {entered:e} m² during the dwell");
    assert!(dwell.iter().all(|s| s.2 == first.2), "a strip is created during the dwell");
    let growth = dwell.iter().map(|s| s.3 - first.3).fold(f64::NEG_INFINITY, f64::max);
    assert!(growth < 0.1 * D * SPACING, "the deposited area grows by {growth:e} m² during the dwell");
    // Before and after the dwell it does grow, at k_Q h v.
    let at = |t: f64| trace.steps.iter().find(|s| (s.0 - t).abs() < 1e-9).expect("a step at t").1;
    assert!(((at(1.9) - at(1.0)) - kh * 0.05 * 0.9).abs() <= ROUNDING * kh, "∫Q dt over the first stretch");
    assert!(((at(3.5) - at(2.6)) - kh * 0.1 * 0.9).abs() <= ROUNDING * kh, "∫Q dt over the second stretch");

    // The whole path, 0.22 m: ∫Q dt = k_Q h L.
    let deviation = check_balance(&sim, kh * 0.22);
    println!("mesh area vs balance: {:+.2}%", 100.0 * deviation);

    // Area per unit length, 4 cm windows: laid at 5 cm/s (nozzle at 0.03–0.07 m) and at 10 cm/s
    // (nozzle at 0.14–0.18 m; at the end the rear wall covers 0.16–0.20 m).
    for (name, lo, hi) in [("5 cm/s", 0.01, 0.05), ("10 cm/s", 0.12, 0.16)] {
        let a = area_per_length(&sim, lo, hi);
        println!(
            "layer laid at {name}, x in [{lo}, {hi}] m: area per length {a:.5e} m (k_Q h = {kh}), {:+.2}%",
            100.0 * (a / kh - 1.0)
        );
        assert!((a / kh - 1.0).abs() <= AREA_PER_LENGTH_TOLERANCE, "area per length at {name}: {a:e} vs {kh}");
    }
}

#[test]
fn example_inlet_balance_and_layer() {
    let (mut sim, mut control) = simulation(EXAMPLE, &[]).expect("scene builds");
    control.end_time = 4.6;
    run(&mut sim, control, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    let q = 1.0 * 0.05 * H;
    check_balance(&sim, q * (sim.time - 0.1));

    // Behind the nozzle (it started at x = 0 and is at 0.2 m, its rear wall reaches back to
    // 0.14 m), the layer carries Q / v = k_Q h per unit length, ...
    let a = area_per_length(&sim, 0.05, 0.13);
    println!("layer, x in [0.05, 0.13] m: area per length {a:.5e} m (k_Q h = {H}), {:+.2}%", 100.0 * (a / H - 1.0));
    assert!((a / H - 1.0).abs() <= AREA_PER_LENGTH_TOLERANCE, "area per length {a:e} vs {H}");
    // ... and its top is at h: shaped under the rear wall (y = h), then standing (ρ g h = 406 Pa
    // is below the yield stress); the top bins see the free-surface particles' offset from the
    // wall's face besides the area (a fraction of the Newton increment): 5 %.
    let mesh = &sim.model.mesh;
    let mut worst: f64 = 0.0;
    for k in 0..8 {
        let (lo, hi) = (0.05 + 0.01 * k as f64, 0.06 + 0.01 * k as f64);
        let top = mesh.nodes.iter().filter(|x| x.x >= lo && x.x < hi).map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
        worst = worst.max((top - H).abs() / H);
    }
    println!(
        "largest deviation of the layer top from h: {:.2}% (ρ g h / K0 = {:.2}%)",
        100.0 * worst,
        100.0 * DENSITY * 9.81 * H / BULK_MODULUS
    );
    assert!(worst < 0.05, "layer height off by {:.1}%", 100.0 * worst);
}

#[test]
fn ambiguous_nozzle_settings_are_errors() {
    let error = |overrides: &[&str]| simulation(SPEED_SCENE, overrides).err().expect("an error");
    let e = error(&["nozzle.speed=0.05"]);
    assert!(e.contains("`nozzle.speed` = 0.05") && e.contains("has its own speed"), "{e}");
    let e = error(&["nozzle.path=\"path_and_rate.rhai\""]);
    assert!(e.contains("also defines a rate") && e.contains("`nozzle.rate` = \"path_and_rate.rhai\""), "{e}");
    let e = error(&["nozzle.rate=\"path_and_rate.rhai\""]);
    assert!(e.contains("also defines a path") && e.contains("`nozzle.path` = \"path.rhai\""), "{e}");
    let e = error(&["nozzle.rate=\"path_and_rate.rhai\"", "nozzle.flow_factor=1.2"]);
    assert!(e.contains("leave out `nozzle.flow_factor` and `nozzle.ramp_time`"), "{e}");
    let e = error(&["nozzle.ramp_time=-1.0"]);
    assert!(e.contains("`nozzle.ramp_time` = -1"), "{e}");
    // Path and rate from one script: accepted.
    simulation(SPEED_SCENE, &["nozzle.path=\"path_and_rate.rhai\"", "nozzle.rate=\"path_and_rate.rhai\""])
        .unwrap_or_else(|e| panic!("{e}"));
}
