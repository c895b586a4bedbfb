//! The loader's checks and error paths: a missing library, a file that is not a library, a
//! missing symbol, a wrong ABI version, a struct size mismatch, a malformed table, a name that
//! collides with a built-in, parameters rejected by the plugin's `check`, a failure status and a
//! caught panic (both a `MaterialFailure`, which the engine answers with a step cut), and the
//! inputs the host passes (total deformation gradient, time, aging values, viscoplasticity).

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};
use strata::plugin::{MaterialContext, MaterialLaw, Params, StressPointInput};
use strata_builtin::aging::bilinear_thixotropy::BilinearThixotropy;
use strata_dylib::testing::{build_dir, cdylib, compile_c, library_file_name};
use strata_dylib::{LoadError, open, register_library};

fn source() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/test_plugins.c")
}

/// The test library built with `define` (empty: the default variant), once per process.
fn variant(define: &'static str) -> PathBuf {
    static BUILT: OnceLock<std::sync::Mutex<Vec<(&'static str, PathBuf)>>> = OnceLock::new();
    let built = BUILT.get_or_init(Default::default);
    let mut built = built.lock().unwrap();
    if let Some((_, p)) = built.iter().find(|(d, _)| *d == define) {
        return p.clone();
    }
    let name = if define.is_empty() { "test_plugins".to_string() } else { format!("test_{}", define.to_lowercase()) };
    let out = build_dir("errors").join(library_file_name(&name));
    let defines: Vec<&str> = if define.is_empty() { vec![] } else { vec![define] };
    let path = compile_c(&[&source()], &defines, &out).expect("compile the test plugin");
    built.push((define, path.clone()));
    path
}

fn input(f: nalgebra::Matrix3<f64>) -> StressPointInput {
    StressPointInput { incremental_deformation_gradient: f, dt: 0.5, age_n: 10.0, age: 10.5 }
}

fn params() -> Params {
    Params::default().with("bulk_modulus", 3e4).with("shear_modulus", 1e4).with("density", 2000.0).with("reject", 0.0)
}

#[test]
fn a_missing_library_names_the_file() {
    let e = open(Path::new("/nonexistent/libnothing.so")).unwrap_err();
    assert!(matches!(e, LoadError::Missing(_)));
    assert_eq!(e.to_string(), "plugin library /nonexistent/libnothing.so: no such file");
}

#[test]
fn a_file_that_is_not_a_library_is_refused() {
    let path = build_dir("errors").join("libjunk.so");
    std::fs::write(&path, "not an ELF file").unwrap();
    let e = open(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("plugin library {}: cannot be loaded:", path.canonicalize().unwrap().display())),
        "{e}"
    );
}

#[test]
fn a_missing_symbol_is_reported() {
    let e = open(&variant("TEST_NO_SYMBOL")).unwrap_err();
    assert!(matches!(e, LoadError::MissingSymbol(_)), "{e}");
    let text = e.to_string();
    assert!(text.contains("test_test_no_symbol") && text.contains("missing symbol `strata_plugin`"), "{text}");
}

#[test]
fn a_wrong_abi_version_is_refused() {
    let e = open(&variant("TEST_WRONG_ABI")).unwrap_err();
    assert!(matches!(e, LoadError::AbiVersion { found: 999, .. }), "{e}");
    assert!(e.to_string().contains("wrong ABI version 999; this strata loads version 1 only"), "{e}");
}

#[test]
fn a_struct_size_mismatch_is_refused() {
    let e = open(&variant("TEST_BAD_SIZE")).unwrap_err();
    assert!(matches!(e, LoadError::Size { what: "StrataMaterial", found: 80, expected: 88, .. }), "{e}");
    assert!(e.to_string().contains("sizeof(StrataMaterial) is 80 bytes in the plugin and 88 in strata"), "{e}");
}

#[test]
fn a_malformed_name_is_refused() {
    let e = open(&variant("TEST_BAD_NAME")).unwrap_err().to_string();
    assert!(e.contains("materials[0]: `Bad Name` is not a valid name"), "{e}");
}

#[test]
fn a_library_cannot_replace_a_builtin_law() {
    let mut registry = strata_builtin::builtin_registry();
    let e = register_library(&mut registry, &variant("TEST_COLLISION")).unwrap_err();
    assert!(e.contains("material law `log_strain_elastic` is already registered by `strata-builtin`"), "{e}");
}

/// The declared properties become the parameter schema, with units, ranges and defaults.
#[test]
fn properties_become_the_parameter_schema() {
    let mut registry = strata_builtin::builtin_registry();
    register_library(&mut registry, &variant("")).unwrap();
    let (info, _) = registry.get(strata::plugin::PluginKind::Material, "aging_probe").unwrap();
    assert!(info.group.starts_with("test-plugins (libtest_plugins"), "{}", info.group);
    let names: Vec<&str> = info.params.iter().map(|p| p.name).collect();
    assert_eq!(names, ["bulk_modulus", "shear_modulus", "density", "reject"]);
    assert_eq!(info.params[0].allowed(), "> 0");
    assert_eq!(info.params[3].allowed(), "in [0, 1]");
    assert_eq!(info.params[2].default_text(), "2000");
    let table: toml::Table = toml::from_str("bulk_modulus = -1.0\nshear_modulus = 1.0").unwrap();
    let e = info.validate(Some(&table), "materials.m.parameters").unwrap_err();
    assert!(e.contains("materials.m.parameters.bulk_modulus") && e.contains("> 0"), "{e}");
}

#[test]
fn the_plugins_check_rejects_parameters() {
    let lib = open(&variant("")).unwrap();
    let e = lib
        .material("aging_probe")
        .unwrap()
        .configure(&params().with("reject", 1.0), &MaterialContext::default())
        .unwrap_err();
    assert_eq!(e, "`aging_probe` rejects its parameters: reject = 1: told to reject");
    let e = lib.material("nope").unwrap_err();
    assert!(e.contains("exports no material law `nope`; it has: always_fails, aging_probe"), "{e}");
    // A law without STRATA_MATERIAL_TAKES_AGING refuses an aging law.
    let context = MaterialContext { aging: Some(Arc::new(strata::plugin::NoAging)), viscoplasticity: false };
    let e = lib.material("always_fails").unwrap().configure(&params(), &context).unwrap_err();
    assert!(e.contains("takes no aging law"), "{e}");
}

/// A failure status becomes a `MaterialFailure` quoting the plugin's message and its suggested
/// step factor; `f = I` succeeds.
#[test]
fn a_failure_status_is_a_material_failure() {
    let lib = open(&variant("")).unwrap();
    let law = lib.material("always_fails").unwrap().configure(&params(), &MaterialContext::default()).unwrap();
    assert!(law.update(&input(nalgebra::Matrix3::identity()), &law.initial_state(), true).is_ok());
    let f = nalgebra::Matrix3::new(1.01, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    let e = law.update(&input(f), &law.initial_state(), true).unwrap_err();
    assert!(e.reason.starts_with("plugin law `always_fails` (libtest_plugins.so): status 1"), "{}", e.reason);
    assert!(
        e.reason.contains("suggested step factor 0.25: always_fails refuses to deform (dt = 0.5 s)"),
        "{}",
        e.reason
    );
    // det f <= 0 never reaches the plugin.
    let e = law.update(&input(-nalgebra::Matrix3::identity()), &law.initial_state(), false).unwrap_err();
    assert!(e.reason.contains("det f"), "{}", e.reason);
}

/// A panic inside a Rust plugin is caught there and reported as a failure (no abort).
#[test]
fn a_panic_in_a_rust_plugin_is_a_material_failure() {
    let lib = open(&cdylib("rust_abi_elastic").unwrap()).unwrap();
    let p = params().with("max_volume_ratio", 1.05);
    let law = lib.material("rust_panic_demo").unwrap().configure(&p, &MaterialContext::default()).unwrap();
    let small = nalgebra::Matrix3::from_diagonal_element(1.01);
    assert!(law.update(&input(small), &law.initial_state(), true).is_ok());
    let large = nalgebra::Matrix3::from_diagonal_element(1.1);
    let e = law.update(&input(large), &law.initial_state(), true).unwrap_err();
    assert!(e.reason.contains("status 3") && e.reason.contains("rust_panic_demo panicked (caught)"), "{}", e.reason);
}

/// The host passes `F_{n+1} = f F_n`, the time (the age), the aging law's values at both ages and
/// the viscoplasticity switch; the state fields are read from the plugin's state.
#[test]
fn the_host_passes_its_inputs() {
    let lib = open(&variant("")).unwrap();
    let aging = Arc::new(BilinearThixotropy {
        dynamic_yield_stress: 600.0,
        reflocculation_rate: 5.0,
        switch_time: 120.0,
        structuration_rate: 0.5,
        modulus_rate: 0.01,
        viscosity: 50.0,
    });
    let context = MaterialContext { aging: Some(aging.clone()), viscoplasticity: true };
    let law = lib.material("aging_probe").unwrap().configure(&params(), &context).unwrap();
    assert!(law.ages() && law.flows());
    let f1 = nalgebra::Matrix3::new(1.1, 0.2, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0);
    let f2 = nalgebra::Matrix3::new(1.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 1.05);
    let s1 = law.update(&input(f1), &law.initial_state(), false).unwrap().state;
    let s2 = law.update(&input(f2), &s1, false).unwrap().state;
    let total = nalgebra::Matrix3::from_row_slice(&s2.values[..9]);
    assert!((total - f2 * f1).norm() < 1e-15 && (s2.deformation_gradient - f2 * f1).norm() < 1e-15);
    assert_eq!(s2.values[9], 10.5);
    assert_eq!(s2.values[10], 1.0 + 0.01 * 10.0);
    assert_eq!(s2.values[11], 1.0 + 0.01 * 10.5);
    assert_eq!(s2.values[12], 600.0 + 5.0 * 10.5);
    assert_eq!(s2.values[13], 1.0);
    assert_eq!(s2.values[14], 1.0);
    // Moduli get the modulus factor of the age.
    assert_eq!(law.moduli(&s2, 100.0).shear, 1e4 * 2.0);
    let fields: Vec<(&str, usize)> = law.state_fields().iter().map(|f| (f.name, f.components)).collect();
    assert_eq!(fields, [("deformation_gradient", 9), ("probe", 6)]);
}
