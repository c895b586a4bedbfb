//! Where the time goes in the PFEM printing example (`examples/02_single_layer_2d`, one layer
//! extruded through a moving slot nozzle, remeshed at every step): wall time per step split by
//! phase (remesh, assembly, solve, stress update, ...), steps, remeshes, created rows and the
//! accumulated area change, as medians over repetitions.
//!
//! `cargo bench -p strata-tests --bench pfem_print` prints a table and writes
//! `target/bench/pfem_print.json`. `STRATA_BENCH_REPEATS` (default 3) sets the repetitions.

use std::path::Path;
use std::time::Instant;
use strata::engine::{Phase, Simulation, run};
use strata::scene::{build, load_scene, scene_dir};
use strata_tests::median;

fn main() {
    let repeats: usize = std::env::var("STRATA_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(3);
    let scene_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/02_single_layer_2d/scene.toml");
    let mut registry = strata_builtin::builtin_registry();
    registry.set_process_scripts(std::sync::Arc::new(strata_script::RhaiProcessScripts));
    let mut wall = Vec::new();
    let mut phases: Vec<Vec<f64>> = vec![Vec::new(); Phase::ALL.len()];
    let mut last = None;
    for _ in 0..repeats {
        let scene = load_scene(&scene_path, &[]).expect("scene");
        let built = build(&scene, "scene.toml", &scene_dir(&scene_path), &registry).expect("valid scene");
        let mut sim = Simulation::new(built.model, built.plugins, built.settings).expect("model");
        let start = Instant::now();
        run(&mut sim, built.control, &mut ()).expect("run");
        let steps = sim.counters.steps as f64;
        wall.push(start.elapsed().as_secs_f64() / steps);
        for (k, p) in Phase::ALL.iter().enumerate() {
            phases[k].push(sim.phase_times.get(*p) / steps);
        }
        last = Some(sim);
    }
    let sim = last.expect("at least one repetition");
    let b = sim.measure_balance;
    let mesh = &sim.model.mesh;
    let area = mesh.total_measure(&mesh.nodes);
    println!(
        "{} steps, {} cuts, {} Newton iterations, {} remeshes, {} inlet rows, {} cells at the end",
        sim.counters.steps,
        sim.counters.cuts,
        sim.counters.newton_iterations,
        sim.counters.remeshes,
        sim.counters.inlet_rows,
        mesh.n_cells()
    );
    println!(
        "area: accumulated change by remeshing {:.3e} m², net (current − initial − created) {:.3e} m², mass change {:.3e} (relative)",
        b.remeshing,
        b.net_change(area),
        b.net_change(sim.stress_free_measure()) / (b.initial + b.created)
    );
    println!("wall time per step (median of {repeats}): {:.3} ms", 1e3 * median(wall.clone()));
    let split: Vec<(&str, f64)> = Phase::ALL.iter().zip(phases).map(|(p, v)| (p.name(), median(v))).collect();
    for (name, s) in &split {
        println!("  {name:>14}: {:8.3} ms/step", 1e3 * s);
    }
    let json = serde_json::json!({
        "scene": "examples/02_single_layer_2d/scene.toml",
        "repeats": repeats,
        "steps": sim.counters.steps,
        "cuts": sim.counters.cuts,
        "newton_iterations": sim.counters.newton_iterations,
        "remeshes": sim.counters.remeshes,
        "inlet_rows": sim.counters.inlet_rows,
        "cells": mesh.n_cells(),
        "seconds_per_step_median": median(wall),
        "phase_seconds_per_step_median": split.iter().map(|(n, s)| (n.to_string(), serde_json::Value::from(*s))).collect::<serde_json::Map<_, _>>(),
        "area_remeshing_change": b.remeshing,
        "area_net_change": b.net_change(area),
        "relative_mass_change": b.net_change(sim.stress_free_measure()) / (b.initial + b.created),
    });
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench");
    std::fs::create_dir_all(&dir).expect("bench directory");
    std::fs::write(dir.join("pfem_print.json"), serde_json::to_string_pretty(&json).expect("json")).expect("write");
}
