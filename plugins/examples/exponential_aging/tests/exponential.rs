//! The compiled-in route: the `exponential` aging law meets its closed form and the aging
//! contract, `fresh_concrete` aged by it passes the material conformance suite, and the example
//! scene runs through the `strata-with-exponential` binary.

use exponential_aging::{ExponentialAging, registry};
use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use strata::conformance::Options;
use strata::plugin::{AgingLaw, PluginKind};
use strata_builtin::fresh_concrete::FreshConcrete;

fn law() -> ExponentialAging {
    ExponentialAging {
        modulus_gain: 4.0,
        time_constant: 600.0,
        initial_yield_stress: 600.0,
        yield_stress_gain: 2400.0,
        viscosity: 50.0,
    }
}

/// `φ(0) = 1`, `φ(T) = 1 + a (1 - 1/e)`, `φ → 1 + a`; the same for `τ0`; to round-off (1e-14
/// relative: one `exp_m1` and two flops).
#[test]
fn closed_form_and_contract() {
    let a = law();
    let e = 1.0 - (-1.0f64).exp();
    assert_eq!(a.modulus_factor(0.0), 1.0);
    assert_eq!(a.yield_stress(0.0), Some(600.0));
    assert!((a.modulus_factor(600.0) - (1.0 + 4.0 * e)).abs() < 1e-14 * 5.0);
    assert!((a.yield_stress(600.0).unwrap() - (600.0 + 2400.0 * e)).abs() < 1e-14 * 3000.0);
    assert!((a.modulus_factor(1e6) - 5.0).abs() < 1e-14 * 5.0);
    assert_eq!(a.viscosity(1e3), Some(50.0));
    assert_eq!(a.modulus_factor(-5.0), 1.0, "no aging before deposition");
    strata_dylib::check_aging_law(&a, 1e6).unwrap();
}

fn aged_concrete() -> FreshConcrete {
    FreshConcrete {
        bulk_modulus: 65.08e3,
        shear_modulus: 30.04e3,
        density: 2070.0,
        yield_stress: 600.0,
        viscosity: 50.0,
        friction: 0.0,
        dilatancy: 0.0,
        aging: Some(Arc::new(law())),
        viscoplastic: true,
    }
}

// At an age of 100 s, where φ and τ0 still grow fast.
strata::material_conformance_tests!(
    fresh_concrete_exponential,
    aged_concrete(),
    Options { age: 100.0, ..Options::for_shear_modulus(30.04e3) }
);

#[test]
fn the_registry_has_the_builtins_and_the_plugin() {
    let r = registry();
    let (info, _) = r.get(PluginKind::Aging, "exponential").unwrap();
    assert_eq!(info.group, "exponential-aging");
    assert!(r.get(PluginKind::Material, "fresh_concrete").is_ok());
    assert!(r.get(PluginKind::Aging, "bilinear_thixotropy").is_ok());
}

/// The example scene runs to its end with `strata-with-exponential`, and `plugins` lists the law.
#[test]
fn the_scene_runs_through_the_binary() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scene.toml");
    let out = std::env::temp_dir().join(format!("strata-exponential-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_strata-with-exponential"))
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"completed\"") && summary.contains("\"exponential\""), "{summary}");
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 12, "{history}");
    std::fs::remove_dir_all(&out).ok();

    let o =
        Command::new(env!("CARGO_BIN_EXE_strata-with-exponential")).args(["plugins", "exponential"]).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("exponential (aging, group exponential-aging)") && stdout.contains("time_constant"),
        "{stdout}"
    );
}
