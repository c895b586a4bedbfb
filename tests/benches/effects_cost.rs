//! What each effect costs on the default example (examples/01_elastic_wall, 3D, 1683 equations):
//! the example switched from the elastic law to the fresh-concrete law and then, one at a time,
//! viscoplasticity, aging, inertia and smoothed gradients. (`wolfs2018` aging brings its own, lower
//! yield stress, with which the wall collapses: `linear_moduli` keeps the scene's τ0.) Medians over repetitions of the wall
//! time of the run (output excluded: no writer) and per Newton iteration, with the effect phases.
//!
//! `cargo bench -p strata-tests --bench effects_cost` prints a markdown table (pasted into
//! docs/effects.md) and writes `target/bench/effects_cost.json`. `STRATA_BENCH_REPEATS` (default 5).

use std::path::Path;
use std::time::Instant;
use strata::engine::{Phase, Simulation, run};
use strata::scene::{build, load_scene, scene_dir};
use strata_tests::median;

fn main() {
    let repeats: usize = std::env::var("STRATA_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    let scene_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/01_elastic_wall/scene.toml");
    let fresh = "materials.concrete.law=\"fresh_concrete\"";
    // With the placeholder τ0 = 600 Pa the wall collapses under its weight (a limit point at 57 %
    // of gravity); 1.5 kPa lets the base yield and the run finish.
    let tau0 = "materials.concrete.parameters.yield_stress=1500.0";
    let variants: Vec<(&str, Vec<&str>)> = vec![
        ("log_strain_elastic, gravity (the example)", vec![]),
        ("fresh_concrete, no flow, no aging", vec![fresh, "effects.viscoplasticity=false"]),
        ("+ viscoplasticity (τ0 = 1.5 kPa: the base yields)", vec![fresh, "effects.viscoplasticity=true", tau0]),
        (
            "+ aging (linear_moduli, φ = 1 + t/s)",
            vec![
                fresh,
                "effects.viscoplasticity=true",
                tau0,
                "effects.aging=true",
                "materials.concrete.aging.plugin=\"linear_moduli\"",
                "materials.concrete.aging.parameters.rate=1.0",
            ],
        ),
        (
            "log_strain_elastic + inertia (alpha_bossak)",
            vec!["effects.inertia=true", "time.integrator=\"alpha_bossak\""],
        ),
        ("log_strain_elastic, smoothed gradients", vec!["formulation.gradient=\"smoothed\""]),
    ];
    let mut rows = Vec::new();
    let mut baseline = None;
    println!(
        "| variant | stress points | Newton iterations | run s (median) | s per Newton iteration | ratio | stress update s | loads s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, overrides) in &variants {
        let (mut wall, mut per_iteration, mut stress, mut loads) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut sizes = (0, 0);
        for _ in 0..repeats {
            let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
            let scene = load_scene(&scene_path, &overrides).expect("scene");
            let built = build(&scene, "scene.toml", &scene_dir(&scene_path), &strata_builtin::builtin_registry())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let mut sim = Simulation::new(built.model, built.plugins, built.settings).expect("model");
            let start = Instant::now();
            run(&mut sim, built.control, &mut ()).unwrap_or_else(|e| panic!("{name}: {e}"));
            wall.push(start.elapsed().as_secs_f64());
            let t = &sim.phase_times;
            let iterations = sim.counters.newton_iterations.max(1) as f64;
            per_iteration.push(
                (t.get(Phase::StressUpdate) + t.get(Phase::Assemble) + t.get(Phase::Loads) + t.get(Phase::Solve))
                    / iterations,
            );
            stress.push(t.get(Phase::StressUpdate));
            loads.push(t.get(Phase::Loads));
            sizes = (sim.stress_points().len(), sim.counters.newton_iterations);
        }
        let it = median(per_iteration);
        let base = *baseline.get_or_insert(it);
        println!(
            "| {name} | {} | {} | {:.3} | {:.4} | {:.2} | {:.3} | {:.4} |",
            sizes.0,
            sizes.1,
            median(wall.clone()),
            it,
            it / base,
            median(stress.clone()),
            median(loads.clone())
        );
        rows.push(serde_json::json!({
            "variant": name, "stress_points": sizes.0, "newton_iterations": sizes.1, "repeats": repeats,
            "median_run_seconds": median(wall), "median_seconds_per_newton_iteration": it,
            "median_stress_update_seconds": median(stress), "median_loads_seconds": median(loads),
        }));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench");
    std::fs::create_dir_all(&dir).expect("bench directory");
    let path = dir.join("effects_cost.json");
    std::fs::write(&path, serde_json::to_string_pretty(&rows).expect("json")).expect("write");
    println!("wrote {}", path.display());
}
