//! Cost of one stress update on one core, in ns per call (median of 7 repetitions of 100 000
//! calls), for the built-in laws: with and without the tangent, elastic and viscoplastic branch,
//! with and without aging.
//!
//! `cargo bench -p strata-builtin --bench stress_update` prints a table and writes
//! `target/bench/stress_update.json`.

use nalgebra::Matrix3;
use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;
use strata::plugin::{MaterialLaw, StressPointInput};
use strata_builtin::aging::bilinear_thixotropy::BilinearThixotropy;
use strata_builtin::fresh_concrete::FreshConcrete;
use strata_builtin::log_strain_elastic::LogStrainElastic;

const CALLS: usize = 100_000;

fn ns_per_call<L: MaterialLaw>(law: &L, f: Matrix3<f64>, dt: f64, age: f64, tangent: bool) -> f64 {
    let state = law.initial_state();
    let input = StressPointInput { incremental_deformation_gradient: f, dt, age_n: age - dt, age };
    let mut times = Vec::new();
    for _ in 0..7 {
        let start = Instant::now();
        for _ in 0..CALLS {
            let u = law.update(black_box(&input), black_box(&state), tangent).expect("update");
            black_box(u.kirchhoff_stress);
            black_box(u.tangent);
        }
        times.push(start.elapsed().as_secs_f64() * 1e9 / CALLS as f64);
    }
    times.sort_by(f64::total_cmp);
    times[3]
}

fn main() {
    let elastic = LogStrainElastic { bulk_modulus: 65.08e3, shear_modulus: 30.04e3, density: 2070.0 };
    let concrete = FreshConcrete::with_default_parameters();
    let aging =
        FreshConcrete { aging: Some(Arc::new(BilinearThixotropy::with_default_parameters())), ..concrete.clone() };
    let small = Matrix3::new(1.001, 0.0005, 0.0, 0.0, 0.9995, 0.0002, 0.0, 0.0, 1.0);
    let large = Matrix3::new(1.05, 0.03, 0.0, 0.01, 0.97, 0.02, 0.0, 0.0, 1.0);
    let mut rows = Vec::new();
    for tangent in [false, true] {
        rows.push(("log_strain_elastic", "elastic", tangent, ns_per_call(&elastic, small, 0.1, 0.1, tangent)));
        rows.push(("fresh_concrete", "elastic", tangent, ns_per_call(&concrete, small, 0.1, 0.1, tangent)));
        rows.push(("fresh_concrete", "viscoplastic", tangent, ns_per_call(&concrete, large, 0.1, 0.1, tangent)));
        rows.push(("fresh_concrete+aging", "viscoplastic", tangent, ns_per_call(&aging, large, 0.1, 100.0, tangent)));
    }
    println!("{:<22} {:<13} {:<8} ns/call (median of 7 × {CALLS})", "law", "branch", "tangent");
    let mut json = Vec::new();
    for (law, branch, tangent, ns) in &rows {
        println!("{law:<22} {branch:<13} {:<8} {ns:.0}", if *tangent { "yes" } else { "no" });
        json.push(serde_json::json!({"law": law, "branch": branch, "tangent": tangent, "ns_per_call": ns}));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/bench");
    std::fs::create_dir_all(&dir).expect("bench directory");
    let path = dir.join("stress_update.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json).expect("json")).expect("write");
    println!("wrote {}", path.display());
}
