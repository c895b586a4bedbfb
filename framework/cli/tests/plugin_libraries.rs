//! Run-time plugin libraries through the `strata` binary: scenes and material files that name
//! a C or Rust plugin library run, and give the same result as the built-in law they reimplement;
//! a missing library, a missing symbol or a wrong ABI version is invalid input (status 2, the
//! message naming the file); a plugin that returns a failure status makes the engine cut the
//! step until it gives up (status 1, with the plugin's message in the diagnosis).

use std::path::{Path, PathBuf};
mod common;

use common::{assert_status, stderr, strata};

use std::sync::OnceLock;
use strata_dylib::testing::{build_dir, cdylib, compile_c, library_file_name};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Builds `source` (relative to the repository) with `defines` into `dir/<name>`.
fn c_plugin(source: &str, defines: &[&str], dir: &Path, name: &str) -> PathBuf {
    compile_c(&[&repo().join(source)], defines, &dir.join(library_file_name(name))).expect("compile a C plugin")
}

/// A fresh directory holding the C example and the test plugins (built once per process) and a
/// copy of the Rust example's cdylib.
fn plugin_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = build_dir(&format!("cli-{}", std::process::id()));
        c_plugin("plugins/examples/c_abi_elastic/elastic.c", &[], &dir, "c_abi_elastic");
        let tests = "framework/dylib/tests/c/test_plugins.c";
        c_plugin(tests, &[], &dir, "test_plugins");
        c_plugin(tests, &["TEST_NO_SYMBOL"], &dir, "no_symbol");
        c_plugin(tests, &["TEST_WRONG_ABI"], &dir, "wrong_abi");
        let rust = cdylib("rust_abi_elastic").expect("the Rust example plugin");
        std::fs::copy(&rust, dir.join(library_file_name("rust_abi_elastic"))).expect("copy the Rust plugin");
        dir
    })
}

/// Writes `text` as `name` into the plugin directory (so `libraries` paths are plain file names).
fn write(name: &str, text: &str) -> PathBuf {
    let path = plugin_dir().join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The C example scene (`plugins/examples/c_abi_elastic/scene.toml`).
fn c_scene() -> String {
    std::fs::read_to_string(repo().join("plugins/examples/c_abi_elastic/scene.toml")).unwrap()
}

/// Runs `scene`, returning the last `top_settlement` of `history.csv`.
fn run_settlement(scene: &Path) -> f64 {
    let out = scene.with_extension("out");
    let o = strata(&["run".as_ref(), scene.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert_status(&o, 0);
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let last = history.lines().last().unwrap();
    last.rsplit(',').next().unwrap().parse().unwrap()
}

/// The C and the Rust plugin give the built-in law's settlement, to 1e-9 relative (the same
/// closed form with a different eigen-solver, through Newton converged to 1e-8 relative).
#[test]
fn scenes_with_c_and_rust_plugins_run_like_the_builtin_law() {
    let text = c_scene();
    let builtin = text
        .replace("libraries = [\"libc_abi_elastic.so\"]", "")
        .replace("\"c_log_strain_elastic\"", "\"log_strain_elastic\"");
    let reference = run_settlement(&write("builtin.toml", &builtin));
    assert!(reference < -1e-4, "the wall settles: {reference}");
    let c = run_settlement(&write("c.toml", &text));
    let rust = text
        .replace("libc_abi_elastic.so", &library_file_name("rust_abi_elastic"))
        .replace("\"c_log_strain_elastic\"", "\"rust_log_strain_elastic\"");
    let rust = run_settlement(&write("rust.toml", &rust));
    for value in [c, rust] {
        assert!(((value - reference) / reference).abs() < 1e-9, "{value} vs built-in {reference}");
    }
    let summary = std::fs::read_to_string(plugin_dir().join("c.out/summary.json")).unwrap();
    assert!(summary.contains("c_log_strain_elastic") && summary.contains("libc_abi_elastic.so"), "{summary}");
    // `check` loads the library too and prints the plan.
    let o = strata(&["check".as_ref(), plugin_dir().join("c.toml").as_os_str()]);
    assert_status(&o, 0);
}

/// A C aging law drives the built-in fresh-concrete law.
#[test]
fn a_c_aging_law_ages_the_builtin_material() {
    let text = c_scene()
        .replace("law = \"c_log_strain_elastic\"", "law = \"fresh_concrete\"")
        .replace("gravity = true\n", "gravity = true\naging = true\n")
        .replace("[effects]", "[materials.concrete.aging]\nplugin = \"c_exponential_aging\"\n\n[effects]");
    let o = strata(&[
        "run".as_ref(),
        write("aging.toml", &text).as_os_str(),
        "--out".as_ref(),
        plugin_dir().join("aging.out").as_os_str(),
    ]);
    assert_status(&o, 0);
}

#[test]
fn a_missing_library_is_invalid_input() {
    let scene = write("missing.toml", &c_scene().replace("libc_abi_elastic.so", "libnowhere.so"));
    let o = strata(&["check".as_ref(), scene.as_os_str()]);
    assert_status(&o, 2);
    let e = stderr(&o);
    let lib = plugin_dir().join("libnowhere.so");
    assert!(
        e.contains("`libraries[0]` = \"libnowhere.so\"") && e.contains(&format!("{}: no such file", lib.display())),
        "{e}"
    );
}

#[test]
fn a_missing_symbol_and_a_wrong_abi_version_are_invalid_input() {
    for (name, expected) in [
        ("no_symbol", "missing symbol `strata_plugin`"),
        ("wrong_abi", "wrong ABI version 999; this strata loads version 1 only"),
    ] {
        let file = library_file_name(name);
        let scene = write(&format!("{name}.toml"), &c_scene().replace("libc_abi_elastic.so", &file));
        let o = strata(&["run".as_ref(), scene.as_os_str()]);
        assert_status(&o, 2);
        let e = stderr(&o);
        assert!(e.contains(expected) && e.contains(&file), "{e}");
    }
}

/// An unknown law name lists what the loaded libraries export next to the built-ins.
#[test]
fn an_unknown_law_lists_the_library_laws() {
    let scene = write("unknown.toml", &c_scene().replace("\"c_log_strain_elastic\"", "\"c_log_strain\""));
    let o = strata(&["check".as_ref(), scene.as_os_str()]);
    assert_status(&o, 2);
    let e = stderr(&o);
    assert!(e.contains("no material plugin named `c_log_strain`") && e.contains("c_log_strain_elastic"), "{e}");
}

/// Every attempt fails in the plugin: the engine cuts `max_cuts` times, then stops (status 1)
/// with the plugin's message and suggested step factor in the diagnosis and in summary.json.
#[test]
fn a_failing_plugin_cuts_the_step_then_stops_the_run() {
    let text = c_scene()
        .replace("libc_abi_elastic.so", &library_file_name("test_plugins"))
        .replace("\"c_log_strain_elastic\"", "\"always_fails\"")
        .replace("[time]", "[solver]\nmax_cuts = 3\n\n[time]");
    let scene = write("fails.toml", &text);
    let out = plugin_dir().join("fails.out");
    let o = strata(&["run".as_ref(), scene.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    assert_status(&o, 1);
    let e = stderr(&o);
    assert!(e.contains("always_fails refuses to deform") && e.contains("suggested step factor 0.25"), "{e}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"failed\"") && summary.contains("\"cuts\": 3"), "{summary}");
    assert!(summary.contains("always_fails refuses to deform"), "{summary}");
}

/// The point driver loads the libraries of a material file.
#[test]
fn the_point_driver_loads_libraries() {
    let material = write(
        "material.toml",
        "law = \"c_log_strain_elastic\"\nlibraries = [\"libc_abi_elastic.so\"]\n\n[parameters]\n\
         bulk_modulus = 65.08e3\nshear_modulus = 30.04e3\ndensity = 2070.0\n",
    );
    let csv = plugin_dir().join("point.csv");
    let o = strata(&[
        "point".as_ref(),
        material.as_os_str(),
        "--path".as_ref(),
        "uniaxial".as_ref(),
        "--stretch".as_ref(),
        "1.1".as_ref(),
        "--duration".as_ref(),
        "1".as_ref(),
        "--steps".as_ref(),
        "4".as_ref(),
        "--out".as_ref(),
        csv.as_os_str(),
    ]);
    assert_status(&o, 0);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 5, "{text}");
    assert!(text.lines().next().unwrap().contains("elastic_left_cauchy_green"), "{text}");
}

/// `strata plugins --library FILE NAME` prints the schema the library declares.
#[test]
fn plugins_describes_a_library_law() {
    let lib = plugin_dir().join(library_file_name("c_abi_elastic"));
    let o = strata(&["plugins".as_ref(), "--library".as_ref(), lib.as_os_str(), "c_log_strain_elastic".as_ref()]);
    assert_status(&o, 0);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("c_log_strain_elastic (material, group c-abi-elastic (libc_abi_elastic.so))"), "{out}");
    assert!(out.contains("shear_modulus") && out.contains("> 0"), "{out}");
}
