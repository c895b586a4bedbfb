//! The example plugins (Rust cdylib and C, `plugins/examples/`) pass the same material
//! conformance suite as the built-in laws, through the loader and the C ABI; the C aging law
//! matches its closed form and the aging contract.
//!
//! Tolerances: the suite's own (tangent 1e-7 relative, see `strata::conformance::Options`), for
//! both plugins, including the repeated-eigenvalue cases (the C plugin uses a Jacobi
//! eigen-iteration). The cross-checks against the built-in law are to 1e-12 relative: both
//! compute the same closed form with different eigen-solvers (round-off ~1e-15 on the log
//! strains, amplified by at most the condition of the stress computation, ~10).

use std::path::Path;
use std::sync::{Arc, OnceLock};
use strata::conformance::Options;
use strata::plugin::{AgingLaw, MaterialContext, MaterialLaw, Params, StressPointInput};
use strata_builtin::log_strain_elastic::LogStrainElastic;
use strata_dylib::testing::{build_dir, cdylib, compile_c, library_file_name};
use strata_dylib::{PluginMaterial, check_aging_law, open};

const K: f64 = 65.08e3;
const G: f64 = 30.04e3;
const RHO: f64 = 2070.0;

/// The C example, compiled once per test process.
fn c_library() -> &'static Path {
    static PATH: OnceLock<std::path::PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plugins/examples/c_abi_elastic/elastic.c");
        let out = build_dir("conformance").join(library_file_name("c_abi_elastic"));
        compile_c(&[&source], &[], &out).expect("compile the C example plugin")
    })
}

fn rust_library() -> std::path::PathBuf {
    cdylib("rust_abi_elastic").expect("the Rust example plugin")
}

fn elastic_params() -> Params {
    Params::default().with("bulk_modulus", K).with("shear_modulus", G).with("density", RHO)
}

fn configure(library: &Path, law: &str) -> PluginMaterial {
    let lib = open(library).expect("load the plugin library");
    lib.material(law).expect("the law").configure(&elastic_params(), &MaterialContext::default()).expect("configure")
}

fn rust_law() -> PluginMaterial {
    configure(&rust_library(), "rust_log_strain_elastic")
}

fn c_law() -> PluginMaterial {
    configure(c_library(), "c_log_strain_elastic")
}

strata::material_conformance_tests!(rust_plugin, rust_law(), Options::for_shear_modulus(G));
strata::material_conformance_tests!(c_plugin, c_law(), Options::for_shear_modulus(G));

/// Stress and tangent of both plugins equal the built-in law's at random increments from a
/// stretched state with a double eigenvalue and from a generic one.
#[test]
fn plugins_match_the_builtin_law() {
    let builtin = LogStrainElastic { bulk_modulus: K, shear_modulus: G, density: RHO };
    let mut seed = 7u64;
    let mut random = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for law in [rust_law(), c_law()] {
        for stretches in [[1.02, 1.02, 0.97], [1.05, 0.98, 1.01]] {
            let q = nalgebra::Rotation3::from_scaled_axis(nalgebra::Vector3::new(0.3, -0.7, 0.5)).into_inner();
            let f0 = q * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(stretches)) * q.transpose();
            let input = |f| StressPointInput { incremental_deformation_gradient: f, dt: 0.0, age_n: 0.0, age: 0.0 };
            let reference = builtin.update(&input(f0), &builtin.initial_state(), false).unwrap().state;
            let state = law.update(&input(f0), &law.initial_state(), false).unwrap().state;
            for _ in 0..5 {
                let f = nalgebra::Matrix3::identity() + nalgebra::Matrix3::from_fn(|_, _| 0.1 * random());
                let a = builtin.update(&input(f), &reference, true).unwrap();
                let b = law.update(&input(f), &state, true).unwrap();
                let stress_error = (a.kirchhoff_stress - b.kirchhoff_stress).norm() / G;
                let tangent_error = (a.tangent.unwrap() - b.tangent.unwrap()).norm() / G;
                assert!(stress_error < 1e-12 && tangent_error < 1e-12, "{stress_error:e} {tangent_error:e} {law:?}");
                assert_eq!(law.moduli(&b.state, 0.0).shear, G);
                assert_eq!(law.density(), RHO);
            }
            // The host keeps the total deformation gradient F_{n+1} = f F_n.
            assert!((state.deformation_gradient - f0).norm() < 1e-15);
        }
        assert_eq!(law.state_fields()[0].name, "elastic_left_cauchy_green");
        let mut out = [0.0; 9];
        law.write_state(&law.initial_state(), &mut out);
        assert_eq!(out, [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    }
}

/// `c_exponential_aging`: the closed form `φ = 1 + a (1 - e^{-t/T})`,
/// `τ0 = τ_D + Δτ (1 - e^{-t/T})`, constant `η`, to 1e-14 relative, and the aging contract.
#[test]
fn c_aging_law_matches_its_closed_form() {
    let lib = open(c_library()).unwrap();
    let entry = lib.aging("c_exponential_aging").unwrap();
    let table: toml::Table = toml::from_str("modulus_gain = 3.0\ntime_constant = 200").unwrap();
    let info = strata::plugin::PluginInfo {
        name: entry.name,
        group: String::new(),
        description: entry.description,
        params: entry.params.clone(),
    };
    let params = info.validate(Some(&table), "aging.parameters").unwrap();
    let law = entry.configure(&params).unwrap();
    for t in [0.0, 1.0, 100.0, 1e4] {
        let growth = 1.0 - (-t / 200.0f64).exp();
        assert!((law.modulus_factor(t) - (1.0 + 3.0 * growth)).abs() < 1e-14 * 4.0);
        assert!((law.yield_stress(t).unwrap() - (600.0 + 2400.0 * growth)).abs() < 1e-14 * 3000.0);
        assert_eq!(law.viscosity(t), Some(50.0));
    }
    check_aging_law(&law, 1e6).unwrap();
    // Used by the built-in fresh-concrete law: the moduli grow with the age.
    let aging: Arc<dyn AgingLaw> = Arc::new(law);
    assert!(aging.modulus_factor(1e4) > 3.99);
}
