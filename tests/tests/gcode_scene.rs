//! A 2D print whose nozzle follows a G-code toolpath (`nozzle.path = "path.gcode"`) runs as the
//! same print with the equivalent rhai path (`tests/data/inlet_speed/`: 0.1 m at 5 cm/s, a 0.5 s
//! dwell, 0.12 m at 10 cm/s). With the rate following the nozzle's speed the two runs do the
//! same arithmetic: the particles end where the rhai run puts them, exactly, through the dwell.
//! With the rate from the file's E axis (`nozzle.rate = "path.gcode"`, `volume_per_e = h · 1 mm`,
//! the same `Q = k_Q v h` computed as `ΔE/Δt` per move) the rate per step differs by round-off:
//! the particles agree to round-off until a remesh decision flips on it (measured: 1e-16 m at
//! 1 s, 6e-5 m from about 2 s on: one particle placed differently), so they are compared at 1 s and
//! what entered, `∫ Q dt`, through the dwell. The scene keys of G-code paths are checked.

use std::path::Path;
use strata::engine::{Simulation, run};
use strata::scene::{build, load_scene};

const SCENE: &str = "data/inlet_speed/scene.toml";
/// Through the dwell (2.0–2.5 s) and into the fast stretch.
const END: f64 = 2.7;
/// Before any remesh decision has flipped on round-off (see the module).
const EARLY: f64 = 1.0;
/// Round-off of positions of order 0.1 m after 50 steps (measured 1e-16 m), m.
const ROUND_OFF: f64 = 1e-14;

fn registry() -> strata::plugin::Registry {
    let mut registry = strata_builtin::builtin_registry();
    registry.set_process_scripts(std::sync::Arc::new(strata_script::RhaiProcessScripts));
    registry
}

fn simulation(overrides: &[&str], end: f64) -> Result<Simulation, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(SCENE);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let parsed = load_scene(&path, &overrides).map_err(|e| e.to_string())?;
    let b = build(&parsed, SCENE, path.parent().expect("scene directory"), &registry()).map_err(|e| e.to_string())?;
    let mut control = b.control;
    control.end_time = end;
    let mut sim = Simulation::new(b.model, b.plugins, b.settings).map_err(|e| e.to_string())?;
    run(&mut sim, control, &mut ()).map_err(|e| e.to_string())?;
    Ok(sim)
}

fn largest_distance(a: &Simulation, b: &Simulation) -> f64 {
    let (na, nb) = (&a.model.mesh.nodes, &b.model.mesh.nodes);
    assert_eq!(na.len(), nb.len(), "the same number of particles");
    na.iter().zip(nb).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

#[test]
fn gcode_print_equals_the_rhai_print() {
    let run = |overrides: &[&str], end: f64| simulation(overrides, end).unwrap_or_else(|e| panic!("{e}"));
    let gcode = "nozzle.path=\"path.gcode\"";
    let from_e = [gcode, "nozzle.rate=\"path.gcode\"", "nozzle.volume_per_e=2e-5"];

    let rhai = run(&[], END);
    let speed = run(&[gcode], END);
    let d = largest_distance(&rhai, &speed);
    println!("G-code, speed-following rate, {END} s: largest particle distance from the rhai run {d:.2e} m");
    assert_eq!(d, 0.0, "speed-following rate: particles {d:e} m from the rhai run's");

    let e = run(&from_e, END);
    let (a, b) = (e.measure_balance.extruded, rhai.measure_balance.extruded);
    println!("G-code, rate from E, {END} s: ∫Q dt = {a:e} m², rhai {b:e} m²");
    assert!((a - b).abs() <= 1e-15 * b, "∫Q dt {a:e} against {b:e} m²");
    assert_eq!(e.counters.inlet_rows, rhai.counters.inlet_rows, "rows created");

    let (rhai, e) = (run(&[], EARLY), run(&from_e, EARLY));
    let d = largest_distance(&rhai, &e);
    println!("G-code, rate from E, {EARLY} s: largest particle distance from the rhai run {d:.2e} m");
    assert!(d <= ROUND_OFF, "rate from E: particles {d:e} m from the rhai run's");
}

#[test]
fn gcode_scene_keys_are_checked() {
    let error = |overrides: &[&str]| match simulation(overrides, 0.0) {
        Err(e) => e,
        Ok(_) => panic!("{overrides:?}: expected an error"),
    };
    let gcode = "nozzle.path=\"path.gcode\"";
    for (overrides, says) in [
        (vec![gcode, "nozzle.speed=0.05"], "a G-code toolpath has its own feed rates"),
        (vec![gcode, "nozzle.rate=\"path.gcode\""], "`nozzle.volume_per_e` (m² per unit of E"),
        (vec![gcode, "nozzle.volume_per_e=2e-5"], "`nozzle.volume_per_e` = 0.00002 is used only with the rate from E"),
        (vec![gcode, "nozzle.gcode_units=\"ft\""], "`nozzle.gcode_units` = \"ft\": allowed are mm, cm, m, in"),
        (
            vec![gcode, "nozzle.origin=[0.0, 0.03]"],
            "`nozzle.origin` = [0.0, 0.03], but the path of path.gcode starts at [0.0, 0.02]",
        ),
        (vec!["nozzle.gcode_units=\"mm\""], "`nozzle.gcode_units` is for a G-code toolpath"),
        (vec!["nozzle.rate=\"path.gcode\""], "a G-code file gives the rate only together with its path"),
        (vec!["nozzle.path=\"missing.gcode\""], "missing.gcode: cannot read"),
    ] {
        let e = error(&overrides);
        assert!(e.contains(says), "{overrides:?}: {e}");
    }
}

/// A box wall swept along a G-code toolpath (`mesh.sweep.path = "box.gcode"`: 3 layers of a
/// 0.4 × 0.3 m rectangle at 1 cm/s, 2 cm apart, a 30 s move up between them) is the mesh swept
/// along the equivalent rhai path (`layers(polyline(...), 3, 0.02, 30.0)`): the same nodes and
/// activation times, to round-off.
#[test]
fn swept_mesh_along_gcode_equals_the_rhai_one() {
    let dir = std::env::temp_dir().join(format!("strata-gcode-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/03_box_collapse/scene.toml");
    std::fs::copy(&scene, dir.join("scene.toml")).expect("copy example 03");
    let mut gcode = String::from("; 3 layers of a 0.4 x 0.3 m rectangle, mm\nG0 X0 Y0 Z20 F600\nM83\n");
    for k in 0..3 {
        if k > 0 {
            gcode += &format!("G0 Z{} F40 ; 20 mm up at 40 mm/min: 30 s\n", 20 * (k + 1));
        }
        gcode += "G1 X400 E1 F600\nG1 Y300 E1\nG1 X0 E1\nG1 Y0 E1\n";
    }
    std::fs::write(dir.join("box.gcode"), gcode).expect("write the G-code");
    std::fs::write(
        dir.join("box.rhai"),
        "let one = polyline([[0.0, 0.0, 0.02], [0.4, 0.0, 0.02], [0.4, 0.3, 0.02], [0.0, 0.3, 0.02], [0.0, 0.0, 0.02]], 0.01);\n\
         let path = layers(one, 3, 0.02, 30.0);\n",
    )
    .expect("write the script");
    let built = |path: &str| {
        let file = dir.join("scene.toml");
        let overrides = vec![format!("mesh.sweep.path=\"{path}\""), "mesh.sweep.layers=3".to_string()];
        let parsed = load_scene(&file, &overrides).unwrap_or_else(|e| panic!("{e}"));
        build(&parsed, "scene.toml", &dir, &registry()).unwrap_or_else(|e| panic!("{path}: {e}"))
    };
    let (g, r) = (built("box.gcode"), built("box.rhai"));
    let (ng, nr) = (&g.model.mesh.nodes, &r.model.mesh.nodes);
    assert_eq!(ng.len(), nr.len(), "node count");
    let d = ng.iter().zip(nr).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    assert!(d < 1e-12, "nodes differ by {d:e} m");
    let (ag, ar) = (&g.model.activation, &r.model.activation);
    let (tg, tr) = (&ag.as_ref().expect("activation").cell_time, &ar.as_ref().expect("activation").cell_time);
    let dt = tg.iter().zip(tr).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!(
        "swept along G-code: {} nodes, {} cells, largest node distance {d:.1e} m, activation times {dt:.1e} s",
        ng.len(),
        tg.len()
    );
    assert!(dt < 1e-9, "activation times differ by {dt:e} s");
    std::fs::remove_dir_all(&dir).ok();
}
