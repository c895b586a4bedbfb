//! An elastic problem is path independent: the example wall settled under its full weight in one
//! step or in ten must end in the same state (to the Newton tolerance), and holding the load for
//! further steps must not move it. Guards the incremental pressure equation and its
//! stabilisation against per-step drift (a stabilisation acting on the total pressure adds a
//! volume change at every step; measured before the fix: 4e-5 relative per hour-long hold).

use std::path::Path;
use strata::engine::{RunControl, Simulation, run};
use strata::scene::{build, load_scene, scene_dir};

fn wall(dt: f64) -> Simulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/01_elastic_wall/scene.toml");
    let overrides = ["mesh.divisions=[8,2,4]".to_string(), format!("time.dt={dt}")];
    let scene = load_scene(&path, &overrides).unwrap();
    let built = build(&scene, "scene.toml", &scene_dir(&path), &strata_builtin::builtin_registry()).unwrap();
    let mut sim = Simulation::new(built.model, built.plugins, built.settings).unwrap();
    run(&mut sim, built.control, &mut ()).unwrap();
    sim
}

fn flat(sim: &Simulation) -> Vec<f64> {
    sim.displacement.iter().flat_map(|u| [u.x, u.y, u.z]).collect()
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn result_does_not_depend_on_the_number_of_steps() {
    // The scene ramps gravity in over [0, 1] s; one step applies it at once.
    let mut one = wall(1.0);
    let ten = wall(0.1);
    let (a, b) = (flat(&one), flat(&ten));
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    // 1e-7: Newton stops at relative corrections of 1e-8 of the step's solution, on two different
    // paths; any per-step drift of the formulation would show at 1e-5 or above.
    assert!(max_difference(&a, &b) < 1e-7 * scale, "1 vs 10 steps: {:e} of {scale:e}", max_difference(&a, &b));
    // Holding the full load for 10 more steps does not move the wall.
    run(&mut one, RunControl { end_time: 11.0, dt: 1.0 }, &mut ()).unwrap();
    let held = flat(&one);
    assert!(max_difference(&a, &held) < 1e-9 * scale, "hold moved the wall by {:e}", max_difference(&a, &held));
}
