//! Cost of the C ABI: ns per stress update (one core, median of 7 repetitions of 100 000 calls)
//! of the built-in `log_strain_elastic` called directly, against the same law exported by the
//! Rust example plugin (`rust_log_strain_elastic`, which wraps the built-in code) and the C
//! example (`c_log_strain_elastic`, Jacobi eigen-solver), both called through the loader's
//! `MaterialLaw` wrapper, with and without the tangent.
//!
//! `cargo bench -p strata-dylib --bench c_abi` prints a table and writes
//! `target/bench/c_abi.json`.

use nalgebra::Matrix3;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;
use strata::plugin::{MaterialContext, MaterialLaw, Params, StressPointInput};
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_dylib::testing::{build_dir, cdylib, compile_c, library_file_name};

const CALLS: usize = 100_000;
const K: f64 = 65.08e3;
const G: f64 = 30.04e3;
const RHO: f64 = 2070.0;

/// ns per call of one repetition of `CALLS` updates from the initial state.
fn once<L: MaterialLaw>(law: &L, f: Matrix3<f64>, tangent: bool) -> f64 {
    let state = law.initial_state();
    let input = StressPointInput { incremental_deformation_gradient: f, dt: 0.1, age_n: 0.0, age: 0.1 };
    let start = Instant::now();
    for _ in 0..CALLS {
        let u = law.update(black_box(&input), black_box(&state), tangent).expect("update");
        black_box(u.kirchhoff_stress);
        black_box(u.tangent);
    }
    start.elapsed().as_secs_f64() * 1e9 / CALLS as f64
}

fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    let params = Params::default().with("bulk_modulus", K).with("shear_modulus", G).with("density", RHO);
    let c_source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plugins/examples/c_abi_elastic/elastic.c");
    let c_path = compile_c(&[&c_source], &[], &build_dir("bench").join(library_file_name("c_abi_elastic")))
        .expect("compile the C example plugin");
    let rust_path = cdylib("rust_abi_elastic").expect("the Rust example plugin");
    let load = |path: &Path, name: &str| {
        strata_dylib::open(path)
            .expect("load")
            .material(name)
            .expect("law")
            .configure(&params, &MaterialContext::default())
            .expect("configure")
    };
    let rust = load(&rust_path, "rust_log_strain_elastic");
    let c = load(&c_path, "c_log_strain_elastic");
    let direct = LogStrainElastic { bulk_modulus: K, shear_modulus: G, density: RHO };

    let f = Matrix3::new(1.001, 0.0005, 0.0, 0.0, 0.9995, 0.0002, 0.0, 0.0, 1.0);
    // The 7 repetitions of the three routes are interleaved, so that a busy machine slows all
    // of them alike; each route's median is reported.
    let mut rows = Vec::new();
    for tangent in [false, true] {
        let mut times = [Vec::new(), Vec::new(), Vec::new()];
        for _ in 0..7 {
            times[0].push(once(&direct, f, tangent));
            times[1].push(once(&rust, f, tangent));
            times[2].push(once(&c, f, tangent));
        }
        let [d, r, cc] = times.map(median);
        rows.push(("log_strain_elastic", "direct (built-in)", tangent, d));
        rows.push(("rust_log_strain_elastic", "C ABI, Rust cdylib", tangent, r));
        rows.push(("c_log_strain_elastic", "C ABI, C (gcc -O2)", tangent, cc));
    }
    println!("{:<24} {:<20} {:<8} ns/update (median of 7 × {CALLS})", "law", "route", "tangent");
    let mut json = Vec::new();
    for (law, route, tangent, ns) in &rows {
        println!("{law:<24} {route:<20} {:<8} {ns:.0}", if *tangent { "yes" } else { "no" });
        json.push(serde_json::json!({"law": law, "route": route, "tangent": tangent, "ns_per_update": ns}));
    }
    for tangent in [false, true] {
        let at = |law: &str| rows.iter().find(|r| r.0 == law && r.2 == tangent).expect("row").3;
        let overhead = at("rust_log_strain_elastic") - at("log_strain_elastic");
        println!("ABI overhead (same law), tangent {}: {overhead:.0} ns/update", if tangent { "yes" } else { "no" });
        json.push(serde_json::json!({"abi_overhead_ns_per_update": overhead, "tangent": tangent}));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/bench");
    std::fs::create_dir_all(&dir).expect("bench directory");
    let path = dir.join("c_abi.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json).expect("json")).expect("write");
    println!("wrote {}", path.display());
}
