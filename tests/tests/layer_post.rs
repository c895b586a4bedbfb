//! The seed paper's post-processing of a layered print (framework/core/src/output/layers/),
//! on example 04 (examples/04_three_layers_2d). What can fail:
//!
//! - the time-averaged contact traction of every pair, integrated over the distance bins
//!   (`Σ_b t̄_b ℓ̄_b`), against the quasi-static balance of the upper layer computed here from
//!   other accessors: the weight of the upper layer less what the inlet row and the nozzle
//!   walls carry (the walls' lower faces hold material down at the outlet), and for the bed its
//!   total contact force (a traction lost by the binning, a wrong sign or a wrong contact length);
//! - the averaged traction behind the nozzle against the hydrostatic `−ρ g h` of the upper
//!   layer's steady height (the profile), and the steady height against the steady mass flux
//!   `h v = Q` (the nominal `k_Q h` = 2 cm); the area under every layer's thickness profile
//!   against the layer's measure;
//! - the steady height from the layer's area per length (`h̄ = A(window) / length`): its clipped
//!   area over the whole layer against the layer's cells and stress points to round-off, and in
//!   the window its mass per length `h̄ / J̄` (`J̄` the layer's volume ratio there), which the
//!   layers printed later hardly change;
//! - the simplified yield check (Eq. 38 of the seed paper) switching with the substrate's yield
//!   stress on a shortened two-layer print, next to the yielded fraction the law computed;
//! - `RunWriter` writing `layers/` for a layered print and not otherwise.

use std::path::Path;
use strata::engine::{Observer, Simulation, StepReport, run};
use strata::output::layers::strip_area::strip_area;
use strata::output::layers::{LayerPost, LayersSummary};
use strata::scene::{build, load_scene, scene_dir};
use strata_tests::scene_simulation;

const DENSITY: f64 = 2070.0;
const GRAVITY: f64 = 9.81;
/// Example 04's rate `Q = k_Q v h` and printing speed `v`.
const RATE: f64 = 1.0 * 0.05 * 0.02;
const SPEED: f64 = 0.05;
/// Relative round-off of sums over the ~400 cells of a layer (f64: 1.1e-16 per operation).
const ROUND_OFF: f64 = 1e-12;
/// Relative difference between `Σ V_0 J` and the cells' area a step's volume-ratio smoothing
/// leaves (argued where it is asserted).
const STEP_SMOOTHING: f64 = 1e-4;
/// Relative change of a layer's mass per length in its window while the layers above are
/// printed (argued where it is asserted).
const WINDOW_MASS: f64 = 0.01;

/// The post-processing, per pair `∫ (W_upper − F_inlet,y − F_walls,y) dt`, `∫ F_bed,y dt`
/// and `T`, and the layers at every instant a layer is printed (the layer changes and the end).
struct Record {
    post: LayerPost,
    balance: Vec<(f64, f64, f64)>,
    instants: Vec<Snapshot>,
}

/// Every layer of an instant, read from the simulation's public state (not the post-processing's).
struct Snapshot {
    /// Per layer: the area of its cells clipped to the whole line `−∞ < x < ∞`, and `Σ_c |T_c|`.
    whole_strip: Vec<f64>,
    cells: Vec<f64>,
    /// Per layer, per stress point: `(x, V, V / J)`, its location, measure (shares of its cells)
    /// and stress-free measure.
    points: Vec<Vec<(f64, f64, f64)>>,
}

impl Snapshot {
    /// The layers (bodies `layer_1` … in `plugins.bodies`) of `sim` now.
    fn of(sim: &Simulation) -> Self {
        let mesh = &sim.model.mesh;
        let (cell_body, _) = sim.bodies_of_cells_and_nodes().expect("named bodies");
        let layers: Vec<usize> = (1..)
            .map_while(|k| sim.plugins.bodies.iter().position(|b| b.name.as_deref() == Some(&format!("layer_{k}"))))
            .collect();
        let cell_body = &cell_body;
        let cells_of = |body: usize| (0..mesh.n_cells()).filter(move |&c| cell_body[c] == body);
        let points = sim.stress_points();
        let per_cell = points.points_per_cell() as f64;
        Snapshot {
            whole_strip: layers
                .iter()
                .map(|&b| strip_area(mesh, cells_of(b), f64::NEG_INFINITY, f64::INFINITY).expect("2D"))
                .collect(),
            cells: layers.iter().map(|&b| cells_of(b).map(|c| mesh.cell_measure(c, &mesh.nodes)).sum()).collect(),
            points: layers
                .iter()
                .map(|&b| {
                    (0..points.len())
                        .filter(|&k| cell_body[points.parts(k)[0].cell] == b)
                        .map(|k| {
                            let v: f64 =
                                points.parts(k).iter().map(|p| mesh.cell_measure(p.cell, &mesh.nodes) / per_cell).sum();
                            (points.location(k, &mesh.nodes).x, v, v / sim.jacobian[k])
                        })
                        .collect()
                })
                .collect(),
        }
    }
}

impl Observer for Record {
    fn step_done(&mut self, sim: &Simulation, report: &StepReport) -> Result<(), String> {
        self.post.record(sim, report.dt)?;
        let plan = sim.model.process.inlet.as_ref().and_then(|i| i.layers.as_ref()).expect("layer plan");
        let layer = plan.changes.iter().filter(|&&c| c < sim.time - 1e-9).count();
        let masses = sim.body_stress_free_measures();
        let weight = DENSITY * GRAVITY * masses[layer];
        let forces = sim.obstacle_forces();
        let (bed, walls) = (forces[0].y, forces[1..].iter().map(|f| f.y).sum::<f64>());
        if self.balance.len() <= layer {
            self.balance.resize(layer + 1, (0.0, 0.0, 0.0));
        }
        let b = &mut self.balance[layer];
        b.0 += (weight - sim.inlet_force().y - walls) * report.dt;
        b.1 += bed * report.dt;
        b.2 += report.dt;
        if plan.changes.iter().any(|&c| (sim.time - c).abs() < 1e-9) {
            self.instants.push(Snapshot::of(sim));
        }
        Ok(())
    }
}

fn print(overrides: &[&str]) -> (LayersSummary, Record) {
    print_scene("../examples/04_three_layers_2d/scene.toml", overrides)
}

/// [`print`] of the scene `path` (relative to the crate).
fn print_scene(path: &str, overrides: &[&str]) -> (LayersSummary, Record) {
    let (mut sim, control) = scene_simulation(path, overrides);
    let post = LayerPost::new(&sim).expect("nozzle path").expect("a layered print");
    let mut record = Record { post, balance: Vec::new(), instants: Vec::new() };
    run(&mut sim, control, &mut record).expect("example 04 runs");
    record.post.finish(&sim).expect("end instant");
    if record.post.summary().instants.len() > record.instants.len() {
        record.instants.push(Snapshot::of(&sim));
    }
    // One folder per call: tests run in parallel threads of one process.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("strata_layer_post_{}_{call}", std::process::id()));
    record.post.write(&dir).expect("writes layers/");
    for name in ["summary.json", "traction_0.csv", "traction_1.csv", "profile_1.csv", "profile_2.csv"] {
        assert!(dir.join("layers").join(name).is_file(), "layers/{name} written");
    }
    let header = std::fs::read_to_string(dir.join("layers/traction_1.csv")).expect("reads");
    assert!(header.starts_with("distance_m,mean_traction_pa,contact_length_m,samples\n"));
    std::fs::remove_dir_all(&dir).ok();
    (record.post.summary(), record)
}

/// Example 04 to its end (15 s in the test profile): tractions against the balance and the
/// profile, heights against the rate and the layers' measures. Prints the numbers quoted in
/// examples/04_three_layers_2d/README.md.
#[test]
fn example_04_tractions_balance_the_layers_and_heights_match_the_rate() {
    let (summary, record) = print(&[]);
    eprintln!("{}", serde_json::to_string_pretty(&summary).expect("json"));
    assert_eq!(summary.instants.iter().map(|i| i.layers).collect::<Vec<_>>(), vec![1, 2, 3]);
    assert_eq!(summary.pairs.len(), 3);
    let last = &summary.instants[2];
    for (k, pair) in summary.pairs.iter().enumerate() {
        let (weight, bed, time) = record.balance[k];
        assert!((pair.duration_s - time).abs() < 1e-9, "pair {k}: T = {} vs {time}", pair.duration_s);
        // Quasi-static balance of the upper layer: the interface carries its weight less the
        // shares of the inlet and the walls. Equilibrium holds to 1e-6 per step
        // (layered_print.rs); the binning sums every traction sample, so only contacts without a
        // contact length escape it (measured: equal to 1e-12).
        let expected = -weight / time;
        eprintln!("pair {k}: Σ t̄ ℓ̄ = {:.4} N/m, −(W − F_inlet − F_walls) = {expected:.4} N/m", pair.mean_force_n_per_m);
        let force = pair.mean_force_n_per_m;
        assert!((force / expected - 1.0).abs() < 1e-6, "pair {k}: {force} vs {expected}");
        if k == 0 {
            assert!((force / (-bed / time) - 1.0).abs() < 1e-6, "pair 0: {force} vs the bed's {}", -bed / time);
        }
        // Behind the nozzle (ξ ∈ [−0.15, −0.05] m, more than one slot width behind it) the upper
        // layer rests on its substrate: t̄ = −ρ g h_upper with the steady height of the profile,
        // within 10 %: the stress-free measure of extruded material exceeds its measure by
        // |p_inlet|/K (a few %), and on the sticking bed the heavier start of the layer and the
        // extrusion pressure spread sideways. Measured +8.8 % (bed), −4.8 %, +0.0 %.
        let rows = record.post.tractions(k);
        for r in &rows {
            eprintln!(
                "pair {k}: ξ = {:+.4} m  t̄ = {:9.1} Pa  ℓ̄ = {:.5} m  n = {}",
                r.distance_m, r.mean_traction_pa, r.contact_length_m, r.samples
            );
        }
        let behind: Vec<f64> =
            rows.iter().filter(|r| (-0.15..=-0.05).contains(&r.distance_m)).map(|r| r.mean_traction_pa).collect();
        let mean = behind.iter().sum::<f64>() / behind.len() as f64;
        let h = summary.instants[k].steady_heights_m[k].expect("steady height");
        let hydrostatic = -DENSITY * GRAVITY * h;
        eprintln!("pair {k}: t̄ behind = {mean:.1} Pa, −ρ g h = {hydrostatic:.1} Pa, peak {:?}", pair.peak_traction_pa);
        assert!((mean / hydrostatic - 1.0).abs() < 0.1, "pair {k}: {mean} vs {hydrostatic}");
        assert!(pair.peak_traction_pa.expect("peak") < mean, "the traction peaks under the nozzle");
    }
    for i in &summary.instants {
        for (l, (&profile, &area)) in i.profile_areas_m2.iter().zip(&i.areas_m2).enumerate() {
            // The profile's area against the layer's measure: the bins' largest node y is the top
            // of a cell edge, its bins partial at the ends (one bin × the height: 2.5 %).
            eprintln!("n = {}: layer {} profile area {profile:.4e} m², Σ V = {area:.4e} m²", i.layers, l + 1);
            assert!((profile / area - 1.0).abs() < 0.05, "n = {}, layer {}: {profile} vs {area}", i.layers, l + 1);
        }
    }
    // The area heights, from the simulation's cells and stress points (not the post-processing).
    // Over the whole line no cell is cut, so the clipped area of a layer is the sum of its cells'
    // areas, and the sum of its stress points' shares of them, to round-off. The summary's
    // `areas_m2` is `Σ V_0 J` with the step's smoothed volume ratio `r̄` (engine/volume.rs) in
    // place of the cells' own `r`: the smoothing keeps `Σ V/J`, so `Σ V_0 (r̄ − r)` is second
    // order, `~ (r̄ − r)(r̄ − 1)` of one step, within `STEP_SMOOTHING` (measured ≤ 4.4e-6).
    assert_eq!(record.instants.len(), summary.instants.len());
    for (i, snap) in summary.instants.iter().zip(&record.instants) {
        for l in 0..i.layers {
            let (whole, cells) = (snap.whole_strip[l], snap.cells[l]);
            let points: f64 = snap.points[l].iter().map(|p| p.1).sum();
            eprintln!(
                "n = {}: layer {} clipped area {whole:.6e} m², Σ|T| {cells:.6e}, Σ V {points:.6e}, areas_m2 {:.6e} ({:+.1e})",
                i.layers,
                l + 1,
                i.areas_m2[l],
                i.areas_m2[l] / cells - 1.0
            );
            assert!((whole / cells - 1.0).abs() < ROUND_OFF, "n = {}, layer {}: {whole} vs {cells}", i.layers, l + 1);
            assert!((points / cells - 1.0).abs() < ROUND_OFF, "n = {}, layer {}: {points} vs {cells}", i.layers, l + 1);
            let area = i.areas_m2[l];
            assert!(
                (area / cells - 1.0).abs() < STEP_SMOOTHING,
                "n = {}, layer {}: {area} vs {cells}",
                i.layers,
                l + 1
            );
        }
    }
    // Mass in the window. `h̄ / J̄` (`J̄ = Σ V / Σ (V/J)` over the layer's stress points in the
    // window) is the layer's stress-free area per length there, its mass per length over the
    // reference density; the layers printed on it later change it only by the remeshes' mass
    // change and by material squeezed along x out of the window, so the height change is the
    // compression `J̄(n) / J̄(l)` and that. Measured: layer 1 −0.34 % with the second layer and
    // −0.38 % with the third, layer 2 −0.35 % with the third; the remeshes report −0.14 % of all
    // the material over each layer's time, more where they reshape the tied surfaces. Within
    // `WINDOW_MASS`, three times that: a height from cells outside the window fails it (the whole
    // layer's area over the window's length drops by 13 % from n = 1 to 2, where the cut takes
    // the slot's material), and so would a remesh or a projection that lost the window's material.
    let window = |n: usize, l: usize| {
        let (i, snap) = (&summary.instants[n], &record.instants[n]);
        let [from, to] = i.windows_m[l];
        let (v, v0) = snap.points[l]
            .iter()
            .filter(|p| (from..=to).contains(&p.0))
            .fold((0.0, 0.0), |(a, b), p| (a + p.1, b + p.2));
        let h = i.steady_heights_m[l].expect("area height");
        (h, v / v0, h / (v / v0))
    };
    for l in 0..2 {
        let (h_l, j_l, mass_l) = window(l, l);
        for n in l + 1..3 {
            let (h, j, mass) = window(n, l);
            eprintln!(
                "layer {} at n = {}: h̄ {:.4} mm ({:+.3} %), J̄ {j:.5} ({:+.3} %), h̄/J̄ {:.4} mm ({:+.3} %)",
                l + 1,
                n + 1,
                h * 1e3,
                (h / h_l - 1.0) * 100.0,
                (j / j_l - 1.0) * 100.0,
                mass * 1e3,
                (mass / mass_l - 1.0) * 100.0
            );
            assert!((mass / mass_l - 1.0).abs() < WINDOW_MASS, "layer {} at n = {}: {mass} vs {mass_l}", l + 1, n + 1);
        }
    }
    // Steady mass flux: h v = Q (k_Q = 1), within 5 % (the compression of the layers).
    for (l, h) in last.steady_heights_m.iter().enumerate() {
        let h = h.expect("steady height");
        assert!((h * SPEED / RATE - 1.0).abs() < 0.05, "layer {}: h = {h}", l + 1);
    }
    // Eq. (38) at example 04's yield stress: the peak traction under the nozzle (the extrusion
    // pressure) exceeds √3 τ0 of the substrate, which the law finds yielding too (6 % of layer 1
    // and of layer 2 on average while the next layer passes over them).
    for pair in &summary.pairs[1..] {
        assert_eq!(pair.plastic_expected, Some(true), "pair {}", pair.pair);
        assert!(pair.substrate_yielded_fraction_mean.expect("yielded") > 0.01, "pair {}", pair.pair);
    }
    let change = last.lowest_layer_relative_height_change.expect("relative change");
    assert!(change < 0.0, "the layers above compress the first: {change}");
}

/// Two layers, the run ending 2 s after the second starts: the summary of pair 1 (layer 2 on
/// layer 1) at the re-flocculation rate `rate` (Pa/s) of the aging law.
fn two_layers(rate: f64) -> strata::output::layers::PairSummary {
    let rate = format!("materials.concrete.aging.parameters.reflocculation_rate={rate}");
    let (summary, _) = print(&[&rate, "time.end=6.8"]);
    summary.pairs.into_iter().find(|p| p.pair == 1).expect("pair 1 averaged")
}

/// Eq. (38) switching: on two layers (the run ending 2 s into the second, 9 s in the test
/// profile each), the substrate's yield stress at its age under the nozzle (`τ0 = τ_D + R_thix t`,
/// t ≈ 5 s) is raised past the peak traction by the re-flocculation rate `R_thix`: at 5 Pa/s
/// (example 04) `|t̄_max|` = 2.05 kPa ≈ 1.9 √3 τ0 and plastic deformation of the substrate is
/// expected; at 500 Pa/s `√3 τ0` = 5.34 kPa exceeds the peak, 3.04 kPa, and it is not. The law's
/// own yielded fraction of the substrate follows: measured 4.4 % and 0.006 % (mean over the
/// second layer). Raising `τ_D` instead hardly switches the check: the inlet's extrusion pressure
/// under the nozzle grows with the fresh material's yield stress, `|t̄_max| / √3 τ0` = 2.63, 1.90,
/// 1.47, 1.20, 1.06, 0.998 for `τ_D` = 300, 600, 1200, 2000, 3500, 5000 Pa (measured), and the
/// law still yields 0.4 % of the substrate at 5000 Pa.
#[test]
fn simplified_yield_check_switches_with_the_substrate_yield_stress() {
    let soft = two_layers(5.0);
    let aged = two_layers(500.0);
    for (name, p) in [("R_thix = 5 Pa/s", &soft), ("R_thix = 500 Pa/s", &aged)] {
        eprintln!(
            "{name}: peak {:?} Pa, τ0 {:?} Pa, √3 τ0 {:?} Pa, plastic {:?}, yielded mean {:?} max {:?}",
            p.peak_traction_pa,
            p.substrate_yield_stress_pa,
            p.yield_limit_pa,
            p.plastic_expected,
            p.substrate_yielded_fraction_mean,
            p.substrate_yielded_fraction_max
        );
        let (peak, limit) = (p.peak_traction_pa.expect("peak"), p.yield_limit_pa.expect("limit"));
        assert_eq!(p.plastic_expected, Some(peak.abs() >= limit), "{name}: Eq. (38)");
    }
    // τ0 of the substrate at its age, against the aging law τ_D + R_thix t: the substrate under
    // the nozzle left the inlet one layer's print time (4 s) plus its residence in the slot
    // (d · inlet height / Q = 0.8 s) before: t ≈ 5 s (measured 4.97 s), asserted within 3–7 s.
    for (p, rate) in [(&soft, 5.0), (&aged, 500.0)] {
        let tau0 = p.substrate_yield_stress_pa.expect("τ0");
        assert!((600.0 + 3.0 * rate..=600.0 + 7.0 * rate).contains(&tau0), "τ0 = {tau0} at R = {rate}");
    }
    assert_eq!(soft.plastic_expected, Some(true));
    assert_eq!(aged.plastic_expected, Some(false));
    let (soft_yielded, aged_yielded) = (
        soft.substrate_yielded_fraction_mean.expect("yielded"),
        aged.substrate_yielded_fraction_mean.expect("yielded"),
    );
    assert!(soft_yielded > 0.01, "the substrate the check says yields does: {soft_yielded}");
    assert!(aged_yielded < 0.01 * soft_yielded, "the aged substrate hardly yields: {aged_yielded} vs {soft_yielded}");
}

/// `strata run`'s writer writes `layers/` for a layered print (example 04 cut to its first
/// second: one instant, pair 0 only) and none for a print without layer bodies (example 02).
/// The named instant `output.at = [0.51]`, off the 0.02 s step grid, gets a step that ends on it,
/// a VTU frame and, in the layered print, `profile_at_1.csv` with its entry in `named_instants`.
#[test]
fn run_writer_writes_layers_only_for_layered_prints() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for (example, layered) in [("04_three_layers_2d", true), ("02_single_layer_2d", false)] {
        let path = root.join("examples").join(example).join("scene.toml");
        let overrides = ["time.end=1.0", "output.every=0", "output.at=[0.51]"].map(String::from);
        let scene = load_scene(&path, &overrides).expect("loads");
        let mut registry = strata_builtin::builtin_registry();
        registry.set_process_scripts(std::sync::Arc::new(strata_script::RhaiProcessScripts));
        let b = build(&scene, "scene.toml", &scene_dir(&path), &registry).expect("builds");
        let dir = std::env::temp_dir().join(format!("strata_layer_writer_{}_{example}", std::process::id()));
        let mut writer =
            strata::output::RunWriter::new(&dir, 0, b.probes, b.effects, b.plugin_names).with_instants(&b.output_at);
        let mut sim = Simulation::new(b.model, b.plugins, b.settings).expect("valid model");
        run(&mut sim, b.control, &mut writer).expect("runs");
        let pvd = std::fs::read_to_string(dir.join("result.pvd")).expect("result.pvd");
        let frames: Vec<f64> =
            pvd.split("timestep=\"").skip(1).map(|t| t[..t.find('"').unwrap()].parse().unwrap()).collect();
        assert!(frames.iter().any(|t| (t - 0.51).abs() < 1e-9), "{example}: a frame at the named instant: {frames:?}");
        let layers = dir.join("layers");
        assert_eq!(layers.is_dir(), layered, "{example}: layers/");
        if layered {
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(layers.join("summary.json")).expect("summary"))
                    .expect("json");
            assert_eq!(json["instants"][0]["layers"], 1);
            assert_eq!(json["pairs"][0]["substrate"], "bed");
            assert!(json["pairs"][0]["peak_traction_pa"].as_f64().expect("a peak") < 0.0);
            let profile = std::fs::read_to_string(layers.join("profile_1.csv")).expect("profile");
            assert!(profile.starts_with("x_m,top_layer_1_m,height_layer_1_m\n"), "{profile}");
            let traction = std::fs::read_to_string(layers.join("traction_0.csv")).expect("traction");
            assert!(traction.lines().count() > 2, "{traction}");
            assert!(!layers.join("traction_1.csv").exists());
            let named = &json["named_instants"][0];
            assert_eq!(named["output_at"], 1);
            assert!((named["time_s"].as_f64().expect("a time") - 0.51).abs() < 1e-9, "{named}");
            let profile = std::fs::read_to_string(layers.join("profile_at_1.csv")).expect("the named profile");
            assert!(profile.starts_with("x_m,top_layer_1_m,height_layer_1_m\n"), "{profile}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// The second layer of `study_base.toml` (two layers of 0.1 m) printed with no time gap and
/// after a gap of `gap` s: the summary of the layer post-processing.
fn two_layers_after_gap(gap: f64) -> LayersSummary {
    let end = format!("time.end={}", 2.0 * 0.1 / SPEED + gap);
    let gap = format!("nozzle.time_gap={gap}");
    let overrides = ["nozzle.layers=2", "nozzle.length=0.1", &gap, &end];
    print_scene("../examples/04_three_layers_2d/study_base.toml", &overrides).0
}

/// The seed paper's time-gap family (§4.4, Fig. 15): the substrate ages during a gap, so the
/// second layer deforms it less, and the simplified yield check says when it stops yielding. With
/// example 02's bilinear thixotropy (600 Pa + 5 Pa/s for 120 s, then 0.5 Pa/s: PLACEHOLDER rates of
/// shared/reference/parameters.md) the substrate under the nozzle is ~4 s old without a gap
/// (τ0 ≈ 620 Pa) and ~184 s old after a 3-minute gap (τ0 ≈ 1230 Pa). Measured: the lowest layer's
/// height change with the second layer −3.70 % without a gap and −0.57 % after it (−8.35 % and
/// −1.05 % from the mean of the bins; these layers are 0.1 m long, so the steady window is close
/// to their ends), τ0 614 → 1231 Pa, the yielded fraction of the substrate 23 % → 4.3 %; Eq. 38
/// still says plastic after the gap (peak 2439 Pa against √3 τ0 = 2133 Pa), the seed paper's
/// "almost constant" deformation needs a longer gap with these rates. Ignored (9000 steps of the gap; 32 s in the release profile, 33 s in the test
/// profile):
/// `cargo test --release -p strata-tests --test layer_post time_gap -- --ignored --nocapture`.
#[test]
#[ignore]
fn a_time_gap_lets_the_substrate_age_and_deform_less() {
    let fresh = two_layers_after_gap(0.0);
    let aged = two_layers_after_gap(180.0);
    let change = |s: &LayersSummary| {
        s.instants.iter().find(|i| i.layers == 2).and_then(|i| i.lowest_layer_relative_height_change).expect("ε_2")
    };
    let pair = |s: &LayersSummary| s.pairs.iter().find(|p| p.upper_layer == 2).cloned().expect("pair 1");
    for (name, s) in [("no gap", &fresh), ("180 s gap", &aged)] {
        let p = pair(s);
        eprintln!(
            "{name}: ε_2 = {:.4e}, peak {:?} Pa, τ0 {:?} Pa, √3 τ0 {:?} Pa, plastic {:?}, yielded {:?}",
            change(s),
            p.peak_traction_pa,
            p.substrate_yield_stress_pa,
            p.yield_limit_pa,
            p.plastic_expected,
            p.substrate_yielded_fraction_mean
        );
    }
    assert!(change(&aged).abs() < change(&fresh).abs(), "the aged substrate deforms less");
    let (p0, p1) = (pair(&fresh), pair(&aged));
    assert!(p1.substrate_yield_stress_pa > p0.substrate_yield_stress_pa, "τ0 grows with the gap");
    assert!(
        p1.substrate_yielded_fraction_mean < p0.substrate_yielded_fraction_mean,
        "less of the aged substrate yields"
    );
}
