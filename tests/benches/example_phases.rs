//! Where the time goes in the default example (3D), at two mesh sizes and for both gradient
//! choices (`cell`, `smoothed`): wall time per step and per Newton iteration, split by phase, as
//! medians over repetitions, and the cost ratio smoothed/cell per Newton iteration.
//!
//! `cargo bench -p strata-tests --bench example_phases` prints a table and writes
//! `target/bench/example_phases.json`. Set `STRATA_BENCH_REPEATS` (default 5) to change the number
//! of repetitions.

use std::path::Path;
use std::time::Instant;
use strata::engine::{Phase, Simulation, run};
use strata::scene::{build, load_scene, scene_dir};
use strata_tests::median;

fn main() {
    let repeats: usize = std::env::var("STRATA_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    let scene_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/01_elastic_wall/scene.toml");
    let mut cases = Vec::new();
    let mut per_iteration_by_case = Vec::new();
    for (divisions, gradient) in
        [("[16,2,8]", "cell"), ("[16,2,8]", "smoothed"), ("[32,4,16]", "cell"), ("[32,4,16]", "smoothed")]
    {
        let mut per_step = Vec::new();
        let mut per_iteration = Vec::new();
        let mut phases: Vec<Vec<f64>> = vec![Vec::new(); Phase::ALL.len()];
        let mut wall = Vec::new();
        let mut sizes = (0, 0, 0, 0);
        for _ in 0..repeats {
            let overrides = [format!("mesh.divisions={divisions}"), format!("formulation.gradient=\"{gradient}\"")];
            let scene = load_scene(&scene_path, &overrides).expect("scene");
            let built = build(&scene, "scene.toml", &scene_dir(&scene_path), &strata_builtin::builtin_registry())
                .expect("valid scene");
            let mut sim = Simulation::new(built.model, built.plugins, built.settings).expect("model");
            let start = Instant::now();
            run(&mut sim, built.control, &mut ()).expect("run");
            wall.push(start.elapsed().as_secs_f64());
            let steps = sim.counters.steps as f64;
            let iterations = sim.counters.newton_iterations as f64;
            per_step.push(sim.phase_times.total() / steps);
            let newton = [Phase::StressUpdate, Phase::Assemble, Phase::Loads, Phase::Solve]
                .iter()
                .map(|p| sim.phase_times.get(*p))
                .sum::<f64>();
            per_iteration.push(newton / iterations);
            for (k, p) in Phase::ALL.iter().enumerate() {
                phases[k].push(sim.phase_times.get(*p) / iterations);
            }
            sizes = (sim.model.mesh.n_cells(), sim.n_equations(), sim.counters.steps, sim.counters.newton_iterations);
        }
        let phase_medians: Vec<(&str, f64)> =
            Phase::ALL.iter().zip(phases).map(|(p, v)| (p.name(), median(v))).collect();
        println!(
            "divisions {divisions}, {gradient} gradients: {} cells, {} equations, {} steps, {} Newton iterations",
            sizes.0, sizes.1, sizes.2, sizes.3
        );
        per_iteration_by_case.push(median(per_iteration.clone()));
        println!(
            "  median over {repeats}: run {:.3} s, per step {:.4} s, per Newton iteration {:.4} s",
            median(wall.clone()),
            median(per_step.clone()),
            median(per_iteration.clone())
        );
        for (name, v) in &phase_medians {
            if *v > 0.0 {
                println!("    {name:<14} {:.5} s per Newton iteration", v);
            }
        }
        cases.push(serde_json::json!({
            "divisions": divisions,
            "gradient": gradient,
            "cells": sizes.0,
            "equations": sizes.1,
            "steps": sizes.2,
            "newton_iterations": sizes.3,
            "repeats": repeats,
            "median_run_seconds": median(wall),
            "median_seconds_per_step": median(per_step),
            "median_seconds_per_newton_iteration": median(per_iteration),
            "median_phase_seconds_per_newton_iteration": phase_medians.iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
        }));
    }
    for (k, divisions) in ["[16,2,8]", "[32,4,16]"].iter().enumerate() {
        let ratio = per_iteration_by_case[2 * k + 1] / per_iteration_by_case[2 * k];
        println!("divisions {divisions}: smoothed/cell time per Newton iteration = {ratio:.2}");
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench");
    std::fs::create_dir_all(&dir).expect("bench directory");
    let path = dir.join("example_phases.json");
    std::fs::write(&path, serde_json::to_string_pretty(&cases).expect("json")).expect("write");
    println!("wrote {}", path.display());
}
